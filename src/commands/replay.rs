//! `mediabench replay`: POV-Ray 3.7's stream through the sampler, pixel by
//! pixel.

use super::method_config;
use crate::cli::ReplayArgs;
use anyhow::{Context, Result};
use mediabench::error::BadInput;
use mediabench::replay::{replay, replay_camera};
use mediabench::sampling::Plan;
use mediabench::scene::catalogue;

fn parse_pixels(s: &str) -> Result<(usize, usize), BadInput> {
    let bad = || {
        BadInput(format!(
            "--pixels `{s}`: expected WxH with positive integers, e.g. 64x64"
        ))
    };
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    let (w, h) = (
        w.parse::<usize>().map_err(|_| bad())?,
        h.parse::<usize>().map_err(|_| bad())?,
    );
    if w == 0 || h == 0 || w * h > 1 << 24 {
        return Err(bad());
    }
    Ok((w, h))
}

pub fn run(a: ReplayArgs) -> Result<u8> {
    let scene = catalogue::resolve(&a.scene)?;
    let cfg = method_config(&a.method)?;
    let (w, h) = parse_pixels(&a.pixels)?;
    for out in &a.out {
        match out.extension().and_then(|e| e.to_str()) {
            Some("png") | Some("csv") => {}
            _ => {
                return Err(BadInput(format!(
                    "--out {}: the file must end in .png or .csv",
                    out.display()
                ))
                .into())
            }
        }
    }
    let start = std::time::Instant::now();
    let img = match a.camera_size {
        None => {
            let plan =
                Plan::new(&scene, &cfg).map_err(|e| BadInput(format!("{}: {e}", scene.name)))?;
            replay(&plan, w, h)
        }
        Some(size) if size.is_finite() && size >= 0.0 => replay_camera(&scene, &cfg, w, h, size)
            .map_err(|e| BadInput(format!("{}: {e}", scene.name)))?,
        Some(size) => {
            return Err(
                BadInput(format!("--camera-size {size}: expected a finite size >= 0")).into(),
            )
        }
    };
    let traced = start.elapsed();
    for out in &a.out {
        let r = if out.extension().and_then(|e| e.to_str()) == Some("png") {
            img.write_png(out)
        } else {
            img.write_csv(out)
        };
        r.with_context(|| format!("cannot write {}", out.display()))?;
    }
    let n = img.pixels.len() as f64;
    let mut mean = [0.0; 3];
    for p in &img.pixels {
        for c in 0..3 {
            mean[c] += p[c] / n;
        }
    }
    println!("scene          {}", scene.name);
    println!(
        "profile        {} (#version {})",
        cfg.profile, cfg.pov_version
    );
    println!("pixels         {w}x{h}");
    println!("media samples  {}", img.media_samples);
    println!(
        "mean rgb       {:.9} {:.9} {:.9}",
        mean[0], mean[1], mean[2]
    );
    println!("trace seconds  {:.6}", traced.as_secs_f64());
    println!("ns per ray     {:.1}", traced.as_secs_f64() * 1e9 / n);
    Ok(0)
}
