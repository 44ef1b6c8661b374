//! Model against binary (docs/engine.md §3): one cell, a scene and a
//! configuration, exported, rendered by the binary, and replayed by the
//! model with the matching profile; the largest 16-bit code difference
//! and whether the draw counts agree.

use super::export::{export, ExportOptions};
use super::render::{render, Render, RenderError};
use crate::replay::{replay, replay_camera, Image};
use crate::sampling::{MethodConfig, Plan, PlanError};
use crate::scene::Scene;
use std::path::Path;

/// POV-Ray's media random table: 32768 entries (docs/oracle.md §5).
pub const TABLE: u64 = 32768;

/// The image sizes tried for a data render, largest first: the largest
/// whose predicted draws stay within one pass over the table is used.
pub const SIZES: &[(usize, usize)] = &[
    (64, 64),
    (64, 32),
    (32, 32),
    (32, 16),
    (16, 16),
    (16, 8),
    (8, 8),
    (8, 4),
    (4, 4),
    (4, 2),
    (2, 2),
    (2, 1),
    (1, 1),
];

/// How the model traced the pixels it is compared with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReplayMode {
    /// Every pixel traces the scene's ray exactly.
    Ray,
    /// Each pixel's ray is offset as POV-Ray's orthographic camera offsets
    /// it (`replay --camera-size`): this decides samples on hard light edges.
    Camera,
}

impl ReplayMode {
    pub fn name(self) -> &'static str {
        match self {
            ReplayMode::Ray => "ray",
            ReplayMode::Camera => "camera",
        }
    }
}

/// One verified cell.
#[derive(Clone, Debug)]
pub struct Verified {
    pub width: usize,
    pub height: usize,
    /// The render by the binary.
    pub render: Render,
    /// The model's replay that matched best.
    pub model: Image,
    pub mode: ReplayMode,
    /// The largest code difference over every pixel and channel.
    pub max_code_diff: u16,
    /// Pixels with any channel different.
    pub pixels_differing: usize,
    /// The model's replays (size prediction and comparison).
    pub model_time: std::time::Duration,
    /// The harness's own time: export, file writing, PNG decoding and
    /// bookkeeping (the whole cell less the render process and the model).
    pub harness_time: std::time::Duration,
}

impl Verified {
    /// POV-Ray's start-up and shutdown: the render's wall time less its
    /// trace time.
    pub fn startup(&self) -> std::time::Duration {
        self.render.wall.saturating_sub(self.render.trace)
    }
}

impl Verified {
    /// True when the draw counts agree.
    pub fn draws_agree(&self) -> bool {
        self.model.media_samples == self.render.media_samples
    }

    /// True when every pixel and the draw count agree.
    pub fn bit_exact(&self) -> bool {
        self.max_code_diff == 0 && self.draws_agree()
    }
}

/// Why a cell could not be verified.
#[derive(Debug, thiserror::Error)]
pub enum VerifyError {
    #[error(transparent)]
    Refused(#[from] super::export::Refusal),
    #[error("{0}")]
    Plan(#[from] PlanError),
    #[error(transparent)]
    Render(#[from] RenderError),
    #[error("{0}")]
    Io(#[from] std::io::Error),
}

/// The largest image of [`SIZES`] whose draws the model predicts to stay
/// within one pass over the table (at most 32767 draws: the first draw
/// reads entry 1), or 1×1.
pub fn data_size(plan: &Plan) -> (usize, usize) {
    sized(plan, 1).0
}

/// The largest image of [`SIZES`] with at least `min_pixels` pixels whose
/// draws, as the model predicts them, stay within one pass over the
/// table; when none does, the smallest of those, and the trials that
/// reuse table entries (those whose draws start past the table, at the
/// model's mean draws per pixel). Returns (size, shared trials, draws per
/// pixel).
pub fn sized(plan: &Plan, min_pixels: usize) -> ((usize, usize), u64, f64) {
    let mut last = ((1, 1), 0u64);
    for &(w, h) in SIZES.iter().filter(|(w, h)| w * h >= min_pixels) {
        let draws = replay(plan, w, h).media_samples;
        last = ((w, h), draws);
        if draws < TABLE {
            return ((w, h), 0, draws as f64 / (w * h) as f64);
        }
    }
    let ((w, h), draws) = last;
    let pixels = (w * h) as u64;
    let per = draws as f64 / pixels as f64;
    // Pixels whose first draw lies within the first pass over the table.
    let within = (((TABLE - 1) as f64 / per).floor() as u64).min(pixels);
    ((w, h), pixels - within, per)
}

/// Largest code difference and differing pixels of two images.
pub fn code_diff(a: &[[u16; 3]], b: &[[u16; 3]]) -> (u16, usize) {
    let mut max = 0;
    let mut n = 0;
    for (p, q) in a.iter().zip(b) {
        let d = (0..3).map(|c| p[c].abs_diff(q[c])).max().unwrap_or(0);
        max = max.max(d);
        n += (d > 0) as usize;
    }
    if a.len() != b.len() {
        return (u16::MAX, a.len().max(b.len()));
    }
    (max, n)
}

/// Exports `scene` under `cfg` into `dir`, renders it with `binary` and
/// compares it with the model's replay. `camera_size` is the exported
/// camera's width; the model is compared tracing the exact ray and, where
/// that differs, with the camera emulated; the closer match is kept.
pub fn verify(
    scene: &Scene,
    cfg: &MethodConfig,
    binary: &Path,
    dir: &Path,
    camera_size: f64,
) -> Result<Verified, VerifyError> {
    let start = std::time::Instant::now();
    let opts = ExportOptions {
        settings: cfg.settings,
        pov_version: cfg.pov_version,
        camera_size,
    };
    let text = export(scene, &opts)?;
    let plan = Plan::new(scene, cfg)?;
    let t_model = std::time::Instant::now();
    let (w, h) = data_size(&plan);
    let mut model_time = t_model.elapsed();
    std::fs::create_dir_all(dir)?;
    let pov = dir.join("scene.pov");
    crate::fsutil::write_atomic(&pov, text.as_bytes())?;
    let out = dir.join("render.png");
    let r = render(binary, &pov, &out, w, h, &[])?;
    // A render that clips is refused as an engine cell of a run refuses
    // it (docs/engine.md §5): a clipped code says only "at least 1".
    if let Some(reason) = super::cells::clipping(&r.codes, w, h) {
        return Err(VerifyError::Refused(super::export::Refusal {
            scene: scene.name.clone(),
            reason,
        }));
    }
    let t_model = std::time::Instant::now();
    let model = replay(&plan, w, h);
    model_time += t_model.elapsed();
    let (d, n) = code_diff(&r.codes, &model.codes());
    let mut best = (model, ReplayMode::Ray, d, n);
    if d != 0 || best.0.media_samples != r.media_samples {
        let t_model = std::time::Instant::now();
        let cam = replay_camera(scene, cfg, w, h, camera_size)?;
        model_time += t_model.elapsed();
        let (d2, n2) = code_diff(&r.codes, &cam.codes());
        let agrees = cam.media_samples == r.media_samples;
        if (d2, !agrees) < (best.2, best.0.media_samples != r.media_samples) {
            best = (cam, ReplayMode::Camera, d2, n2);
        }
    }
    let (model, mode, max_code_diff, pixels_differing) = best;
    let harness_time = start
        .elapsed()
        .saturating_sub(r.wall)
        .saturating_sub(model_time);
    Ok(Verified {
        model_time,
        harness_time,
        width: w,
        height: h,
        render: r,
        model,
        mode,
        max_code_diff,
        pixels_differing,
    })
}

/// Writes the model's image, the render's and their difference (each
/// channel's |difference| times 4096, clipped) as 16-bit PNGs.
pub fn write_images(v: &Verified, dir: &Path) -> std::io::Result<[std::path::PathBuf; 3]> {
    let model = dir.join("reference.png");
    let new = dir.join("new.png");
    let diff = dir.join("diff.png");
    v.model.write_png(&model)?;
    let from_codes = |codes: &[[u16; 3]]| Image {
        width: v.width,
        height: v.height,
        pixels: codes
            .iter()
            .map(|c| {
                [
                    c[0] as f64 / 65535.0,
                    c[1] as f64 / 65535.0,
                    c[2] as f64 / 65535.0,
                ]
            })
            .collect(),
        media_samples: 0,
    };
    from_codes(&v.render.codes).write_png(&new)?;
    let d: Vec<[u16; 3]> = v
        .render
        .codes
        .iter()
        .zip(v.model.codes())
        .map(|(a, b)| {
            let f = |c: usize| (a[c].abs_diff(b[c]) as u32 * 4096).min(65535) as u16;
            [f(0), f(1), f(2)]
        })
        .collect();
    from_codes(&d).write_png(&diff)?;
    Ok([model, new, diff])
}
