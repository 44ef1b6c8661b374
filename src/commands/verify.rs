//! `mediabench verify`: every scene × method rendered by a POV-Ray binary
//! and replayed by the model (docs/engine.md §3); verify.csv and
//! verify.html with reference / new / diff images of differing cells.

use crate::cli::VerifyArgs;
use anyhow::{Context, Result};
use mediabench::engine::verify::{verify, write_images, VerifyError};
use mediabench::engine::{checksum, find_binary, version};
use mediabench::error::BadInput;
use mediabench::sampling::MethodConfig;
use mediabench::scene::catalogue;
use std::fmt::Write as _;
use std::path::PathBuf;

/// `povray` or `povray=/path`: the binary's path.
pub fn engine_binary(spec: &str) -> Result<PathBuf, BadInput> {
    let name = match spec.split_once('=') {
        Some(("povray", path)) if !path.is_empty() => path,
        None if spec == "povray" => "povray",
        _ => {
            return Err(BadInput(format!(
                "--engine `{spec}`: expected povray or povray=/path/to/binary"
            )))
        }
    };
    find_binary(name).ok_or_else(|| {
        BadInput(format!(
            "--engine `{spec}`: no POV-Ray binary `{name}` (a file, or a name on PATH)"
        ))
    })
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\"").replace('\n', " "))
    } else {
        s.to_string()
    }
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

pub fn run(a: VerifyArgs) -> Result<u8> {
    let binary = engine_binary(&a.engine)?;
    let ver = version(&binary).map_err(|e| BadInput(e.to_string()))?;
    let sum = checksum(&binary).with_context(|| format!("cannot read {}", binary.display()))?;
    let methods: Vec<String> = a.methods.split(',').map(|m| m.trim().to_string()).collect();
    for m in &methods {
        if !["1", "2", "3"].contains(&m.as_str()) {
            return Err(BadInput(format!(
                "--methods `{}`: each method is 1, 2 or 3",
                a.methods
            ))
            .into());
        }
    }
    let scenes = if a.scenes.is_empty() {
        catalogue::all()?
    } else {
        a.scenes
            .iter()
            .map(|s| catalogue::resolve(s))
            .collect::<Result<Vec<_>, _>>()?
    };
    let mut cfgs = Vec::new();
    for m in &methods {
        let mut sets = a.set.clone();
        sets.push(format!("method={m}"));
        cfgs.push(
            MethodConfig::from_parts(&a.profile, &a.pov_version, &sets, &[]).map_err(BadInput)?,
        );
    }
    let cells = a.out.join("cells");
    std::fs::create_dir_all(&cells)
        .with_context(|| format!("cannot create {}", cells.display()))?;
    let mut csv = String::from(
        "scene,method,status,width,height,replay,max_code_diff,pixels_differing,draws_model,draws_povray,draws_agree,trace_s,startup_s,harness_s,model_s,reason\n",
    );
    let mut html = format!(
        "<!doctype html><meta charset=utf-8><title>mediabench verify</title>\n<h1>Model against binary</h1>\n\
         <p>engine {} ({}, {}), profile {}, #version {}, camera size {:e}{}</p>\n<table border=1 cellpadding=3>\n\
         <tr><th>scene<th>method<th>status<th>pixels<th>replay<th>max code diff<th>draws model / POV-Ray<th>reason\n",
        html_escape(&binary.display().to_string()),
        html_escape(&ver),
        sum,
        a.profile,
        a.pov_version,
        a.camera_size,
        if a.set.is_empty() {
            String::new()
        } else {
            format!(", --set {}", html_escape(&a.set.join(" ")))
        }
    );
    let mut images = String::new();
    let (mut trace_total, mut harness_total, mut startup_total) = (0.0, 0.0, 0.0);
    let (mut exact, mut differ, mut refused, mut failed) = (0, 0, 0, 0);
    for scene in &scenes {
        for (m, cfg) in methods.iter().zip(&cfgs) {
            let dir = cells.join(format!("{}__m{m}", scene.name));
            let r = verify(scene, cfg, &binary, &dir, a.camera_size);
            let (status, row, reason) = match &r {
                Ok(v) => {
                    let status = if v.bit_exact() {
                        "bit-exact"
                    } else {
                        "differs"
                    };
                    let row = format!(
                        "{},{},{},{},{},{},{},{},{:.3},{:.3},{:.6},{:.6}",
                        v.width,
                        v.height,
                        v.mode.name(),
                        v.max_code_diff,
                        v.pixels_differing,
                        v.model.media_samples,
                        v.render.media_samples,
                        v.draws_agree(),
                        v.render.trace.as_secs_f64(),
                        v.startup().as_secs_f64(),
                        v.harness_time.as_secs_f64(),
                        v.model_time.as_secs_f64()
                    );
                    trace_total += v.render.trace.as_secs_f64();
                    harness_total += v.harness_time.as_secs_f64();
                    startup_total += v.startup().as_secs_f64();
                    (status, row, v.render.exit_note.clone().unwrap_or_default())
                }
                Err(VerifyError::Refused(why)) => {
                    ("refused", ",,,,,,,,,,,".to_string(), why.reason.clone())
                }
                Err(e) => ("error", ",,,,,,,,,,,".to_string(), e.to_string()),
            };
            match status {
                "bit-exact" => exact += 1,
                "differs" => differ += 1,
                "refused" => refused += 1,
                _ => failed += 1,
            }
            let _ = writeln!(
                csv,
                "{},{m},{status},{row},{}",
                csv_field(&scene.name),
                csv_field(&reason)
            );
            let (px, mode, diff, draws) = match &r {
                Ok(v) => (
                    format!("{}x{}", v.width, v.height),
                    v.mode.name().to_string(),
                    v.max_code_diff.to_string(),
                    format!("{} / {}", v.model.media_samples, v.render.media_samples),
                ),
                _ => Default::default(),
            };
            let _ = writeln!(
                html,
                "<tr><td>{}<td>{m}<td>{status}<td>{px}<td>{mode}<td>{diff}<td>{draws}<td>{}",
                html_escape(&scene.name),
                html_escape(&reason)
            );
            println!(
                "{:<14} m{m}  {status:<9} {px:>6} {mode:<6} max diff {diff:>5}  draws {draws}{}",
                scene.name,
                if reason.is_empty() {
                    String::new()
                } else {
                    format!("  ({reason})")
                }
            );
            if let Ok(v) = &r {
                if !v.bit_exact() {
                    write_images(v, &dir)
                        .with_context(|| format!("cannot write images in {}", dir.display()))?;
                    let rel = format!("cells/{}__m{m}", scene.name);
                    let _ = writeln!(
                        images,
                        "<h3>{} m{m}: max code diff {}, {} pixels differ, draws {} (model) / {} (POV-Ray)</h3>\n\
                         <p>reference (model) <img src=\"{rel}/reference.png\" width=256> new (POV-Ray) \
                         <img src=\"{rel}/new.png\" width=256> diff ×4096 <img src=\"{rel}/diff.png\" width=256></p>",
                        html_escape(&scene.name),
                        v.max_code_diff,
                        v.pixels_differing,
                        v.model.media_samples,
                        v.render.media_samples
                    );
                }
            }
        }
    }
    let summary = format!(
        "{} cells: {exact} bit-exact, {differ} differing, {refused} not renderable by POV-Ray, {failed} failed",
        exact + differ + refused + failed
    );
    let timing = format!(
        "POV-Ray trace time {trace_total:.3} s, start-up and shutdown {startup_total:.3} s, harness {harness_total:.3} s \
         ({:.1}% of trace time); every render restarts POV-Ray's random table, so repeating a render repeats it exactly",
        if trace_total > 0.0 { 100.0 * harness_total / trace_total } else { 0.0 }
    );
    println!("{timing}");
    let _ = writeln!(
        html,
        "</table>\n<p>{summary}</p>\n<p>{}</p>\n<h2>Differing cells</h2>\n{images}",
        html_escape(&timing)
    );
    mediabench::fsutil::write_atomic(&a.out.join("verify.csv"), csv.as_bytes())?;
    mediabench::fsutil::write_atomic(&a.out.join("verify.html"), html.as_bytes())?;
    println!("{summary}");
    println!("wrote {}", a.out.join("verify.csv").display());
    Ok(if differ + failed == 0 { 0 } else { 1 })
}
