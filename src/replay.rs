//! Replay: POV-Ray 3.7's own random stream through the sampler, pixel by
//! pixel, to reproduce a real render (docs/oracle.md §5, §6;
//! docs/povray-370-observed.md §2, §5).
//!
//! In an oracle render every pixel traces the same ray, and with one
//! render thread and one render block the pixels are traced in raster
//! order, each continuing the stream where the previous one stopped.
//! Replay does the same: one estimate per pixel, one [`PovStream`] carried
//! across all of them.

use crate::sampling::{MethodConfig, Plan, PlanError, PovStream, Workspace};
use crate::scene::{Scene, Vec3};
use std::io::Write;
use std::path::Path;

/// A replayed image.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    pub width: usize,
    pub height: usize,
    /// Radiance per pixel, raster order.
    pub pixels: Vec<[f64; 3]>,
    /// POV-Ray's "Media Samples": every media sample of every pixel,
    /// shadow rays included (one draw each).
    pub media_samples: u64,
}

/// Replays `plan` over a `width`×`height` image.
pub fn replay(plan: &Plan, width: usize, height: usize) -> Image {
    let mut stream = PovStream::new();
    let mut ws = Workspace::new();
    let mut pixels = Vec::with_capacity(width * height);
    let mut media_samples = 0;
    for _ in 0..width * height {
        let e = plan.estimate(&mut stream, &mut ws);
        media_samples += e.counters.media_samples();
        pixels.push(e.radiance);
    }
    Image {
        width,
        height,
        pixels,
        media_samples,
    }
}

/// Replays an oracle-style render whose orthographic camera is `size`
/// wide and high instead of a single ray: pixel (col, row) traces the
/// scene's ray moved by x0·size along the image's right and y0·size along
/// its up, with x0 = (col + 0.5)/w − 0.5 and y0 = ((h − 1) − (row − 0.5))/h
/// − 0.5 as POV-Ray's orthographic camera computes them. For a ray along
/// +z, right is +x and up is +y, as in the oracle's camera. This matters
/// only where a sample lands exactly on a hard light edge, where the
/// sub-nanometre offsets decide lit or unlit.
pub fn replay_camera(
    scene: &Scene,
    cfg: &MethodConfig,
    width: usize,
    height: usize,
    size: f64,
) -> Result<Image, PlanError> {
    let (right, up) = image_axes(scene.ray.direction);
    let mut stream = PovStream::new();
    let mut ws = Workspace::new();
    let mut pixels = Vec::with_capacity(width * height);
    let mut media_samples = 0;
    let mut s = scene.clone();
    for row in 0..height {
        for col in 0..width {
            let x0 = (col as f64 + 0.5) / width as f64 - 0.5;
            let y0 = ((height - 1) as f64 - (row as f64 - 0.5)) / height as f64 - 0.5;
            let o = scene.ray.origin;
            s.ray.origin = Vec3::new(
                o.x + x0 * size * right.x + y0 * size * up.x,
                o.y + x0 * size * right.y + y0 * size * up.y,
                o.z + x0 * size * right.z + y0 * size * up.z,
            );
            let plan = Plan::new(&s, cfg)?;
            let e = plan.estimate(&mut stream, &mut ws);
            media_samples += e.counters.media_samples();
            pixels.push(e.radiance);
        }
    }
    Ok(Image {
        width,
        height,
        pixels,
        media_samples,
    })
}

/// Image axes for a view direction: +x and +y for +z, otherwise an
/// orthonormal pair perpendicular to it.
pub fn image_axes(d: Vec3) -> (Vec3, Vec3) {
    if d.x == 0.0 && d.y == 0.0 {
        return (Vec3::new(1.0, 0.0, 0.0), Vec3::new(0.0, 1.0, 0.0));
    }
    let helper = if d.y.abs() < 0.9 {
        Vec3::new(0.0, 1.0, 0.0)
    } else {
        Vec3::new(1.0, 0.0, 0.0)
    };
    let right = Vec3::new(
        helper.y * d.z - helper.z * d.y,
        helper.z * d.x - helper.x * d.z,
        helper.x * d.y - helper.y * d.x,
    )
    .normalized();
    let up = Vec3::new(
        d.y * right.z - d.z * right.y,
        d.z * right.x - d.x * right.z,
        d.x * right.y - d.y * right.x,
    );
    (right, up)
}

/// POV-Ray's 16-bit encoding of a linear value (File_Gamma 1.0): in float,
/// floor(clip(x, 0, 1)·65535 + 0.5).
pub fn quantise16(v: f64) -> u16 {
    let x = (v as f32).clamp(0.0, 1.0);
    (x * 65535.0f32 + 0.5f32).floor() as u16
}

impl Image {
    /// The 16-bit codes of every pixel.
    pub fn codes(&self) -> Vec<[u16; 3]> {
        self.pixels
            .iter()
            .map(|p| [quantise16(p[0]), quantise16(p[1]), quantise16(p[2])])
            .collect()
    }

    /// Writes a 16-bit RGB PNG with gAMA 1.0.
    pub fn write_png(&self, path: &Path) -> std::io::Result<()> {
        let mut bytes = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut bytes, self.width as u32, self.height as u32);
            enc.set_color(png::ColorType::Rgb);
            enc.set_depth(png::BitDepth::Sixteen);
            enc.set_source_gamma(png::ScaledFloat::new(1.0));
            let mut w = enc.write_header().map_err(std::io::Error::other)?;
            let mut data = Vec::with_capacity(self.pixels.len() * 6);
            for c in self.codes() {
                for v in c {
                    data.extend_from_slice(&v.to_be_bytes());
                }
            }
            w.write_image_data(&data).map_err(std::io::Error::other)?;
        }
        crate::fsutil::write_atomic(path, &bytes)
    }

    /// Writes one row per pixel: index, row, column, the radiance and the
    /// 16-bit codes.
    pub fn write_csv(&self, path: &Path) -> std::io::Result<()> {
        let mut out = Vec::new();
        writeln!(out, "pixel,row,col,r,g,b,code_r,code_g,code_b")?;
        for (i, (p, c)) in self.pixels.iter().zip(self.codes()).enumerate() {
            writeln!(
                out,
                "{i},{},{},{:e},{:e},{:e},{},{},{}",
                i / self.width,
                i % self.width,
                p[0],
                p[1],
                p[2],
                c[0],
                c[1],
                c[2]
            )?;
        }
        crate::fsutil::write_atomic(path, &out)
    }
}

/// Reads a 16-bit RGB PNG (as POV-Ray writes them) into codes.
pub fn read_png16(path: &Path) -> std::io::Result<(usize, usize, Vec<[u16; 3]>)> {
    let file = std::fs::File::open(path)?;
    let dec = png::Decoder::new(std::io::BufReader::new(file));
    let mut reader = dec.read_info().map_err(std::io::Error::other)?;
    let info = reader.info().clone();
    if info.bit_depth != png::BitDepth::Sixteen || info.color_type != png::ColorType::Rgb {
        return Err(std::io::Error::other(format!(
            "{}: expected a 16-bit RGB PNG, found {:?} {:?}",
            path.display(),
            info.bit_depth,
            info.color_type
        )));
    }
    let mut buf = vec![0; reader.output_buffer_size().unwrap_or(0)];
    let frame = reader.next_frame(&mut buf).map_err(std::io::Error::other)?;
    let data = &buf[..frame.buffer_size()];
    let codes = data
        .chunks_exact(6)
        .map(|c| {
            [
                u16::from_be_bytes([c[0], c[1]]),
                u16::from_be_bytes([c[2], c[3]]),
                u16::from_be_bytes([c[4], c[5]]),
            ]
        })
        .collect();
    Ok((info.width as usize, info.height as usize, codes))
}

/// The oracle's `Declare=` names and the sampling keywords they set
/// (oracle.inc's `Sampling()` macro). `SMIN` and `SMAX` together form
/// `samples SMIN, SMAX`; `SMIN` alone is `samples SMIN`.
pub const DECLARES: &[(&str, &str)] = &[
    ("METHOD", "method"),
    ("INTERVALS", "intervals"),
    ("SMIN", "samples"),
    ("SMAX", "samples"),
    ("VARIANCE", "variance"),
    ("CONFIDENCE", "confidence"),
    ("RATIO", "ratio"),
    ("JITTER", "jitter"),
    ("AA_LEVEL", "aa_level"),
    ("AA_THRESH", "aa_threshold"),
];

/// Converts an oracle `declares` string (`Declare=METHOD=1 Declare=SMIN=2
/// …`) into `--set` pairs, in a fixed order.
pub fn declares_to_set(declares: &str) -> Result<Vec<(String, String)>, String> {
    let mut smin = None;
    let mut smax = None;
    let mut out = Vec::new();
    for item in declares.split_whitespace() {
        let Some(rest) = item.strip_prefix("Declare=") else {
            return Err(format!("`{item}` is not a Declare=NAME=VALUE option"));
        };
        let Some((name, value)) = rest.split_once('=') else {
            return Err(format!("`{item}` has no value"));
        };
        match name {
            "SMIN" => smin = Some(value.to_string()),
            "SMAX" => smax = Some(value.to_string()),
            "VER" | "CAM_SIZE" => {}
            _ => match DECLARES.iter().find(|(d, _)| *d == name) {
                Some((_, key)) => out.push((key.to_string(), value.to_string())),
                None => return Err(format!("unknown Declare= name `{name}`")),
            },
        }
    }
    match (smin, smax) {
        (Some(min), Some(max)) => out.push(("samples".into(), format!("{min},{max}"))),
        (Some(min), None) => out.push(("samples".into(), min)),
        (None, Some(_)) => return Err("SMAX without SMIN is ignored by oracle.inc".into()),
        (None, None) => {}
    }
    Ok(out)
}
