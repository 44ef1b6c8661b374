//! Engine cells of a run (docs/engine.md §5, §6): a scene and a
//! configuration exported, rendered by a POV-Ray binary at a size whose
//! draws stay within POV-Ray's media random table, and its pixels handed
//! back as trials ([`crate::experiment::external`]); then, apart, timing
//! renders sized by duration whose values are discarded.
//!
//! Cells POV-Ray cannot render honestly are refused with the reason: a
//! pattern or method POV-Ray cannot express (the export's refusal), a
//! pixel that clips at 1, values within a few 16-bit codes of 0.

use super::export::{export, ExportOptions, CAMERA_SIZE};
use super::render::{render, RenderError};
use crate::experiment::external::{self, ExternalInfo, ExternalTiming};
use crate::experiment::spec::EngineSpec;
use crate::input::InputError;
use crate::sampling::{Estimate, MethodConfig, Plan};
use crate::scene::Scene;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// A cell's mean code (in its brightest channel) below which its values
/// are mostly quantisation: the cell is refused.
pub const MIN_MEAN_CODE: f64 = 4.0;

/// The fewest pixels a data render has: below this the draws would be
/// allowed to pass the table (and the shared trials are counted).
pub const MIN_PIXELS: usize = 16;

/// The large timing render's target trace time, seconds (POV-Ray's
/// "Trace Time" has 1 ms resolution); the small one has half its pixels.
pub const TIMING_TARGET_S: f64 = 0.2;

/// The largest timing render, pixels.
pub const MAX_TIMING_PIXELS: usize = 1 << 22;

/// A binary found, with what identifies it (manifest.json's `engines`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Binary {
    pub engine: String,
    /// As the configuration or `--engine` gave it.
    pub given: String,
    pub path: PathBuf,
    /// `povray --version`'s line naming POV-Ray.
    pub version: String,
    /// FNV-1a of the binary's bytes ([`super::render::checksum`]).
    pub checksum: String,
}

/// Finds the binary `spec` names and reads its version and checksum; a
/// binary that is absent or not POV-Ray is bad input, at the place that
/// named it.
pub fn resolve(spec: &EngineSpec) -> Result<Binary, InputError> {
    let path = super::render::find_binary(&spec.binary).ok_or_else(|| {
        spec.error(format!(
            "engine binary `{}` not found{}",
            spec.binary,
            if spec.binary.contains('/') {
                ""
            } else {
                " on PATH"
            }
        ))
    })?;
    let version = super::render::version(&path).map_err(|e| {
        spec.error(format!(
            "{} is not a usable POV-Ray binary: {e}",
            path.display()
        ))
    })?;
    let checksum = super::render::checksum(&path)
        .map_err(|e| spec.error(format!("cannot read {}: {e}", path.display())))?;
    Ok(Binary {
        engine: spec.name.clone(),
        given: spec.binary.clone(),
        path,
        version,
        checksum,
    })
}

/// Why an engine cell gave no trials.
#[derive(Debug, thiserror::Error)]
pub enum CellError {
    /// Not renderable by POV-Ray: the reason (a row, never a failure).
    #[error("not renderable by POV-Ray: {0}")]
    Refused(String),
    /// The render itself failed (a runtime failure of the run).
    #[error(transparent)]
    Render(#[from] RenderError),
    #[error("{0}")]
    Io(#[from] std::io::Error),
}

/// An engine cell's data render: its pixels as trials, what it was, and
/// the harness's own time on it.
#[derive(Clone, Debug)]
pub struct DataRender {
    pub estimates: Vec<Estimate>,
    pub info: ExternalInfo,
    /// The exported scene, for the timing renders.
    pub scene_file: PathBuf,
    /// POV-Ray's "Trace Time" of the data render.
    pub trace: Duration,
    /// Export, files, PNG decoding and bookkeeping.
    pub harness: Duration,
    /// The model's prediction of the draws (sizing the render).
    pub predict: Duration,
    /// The draws per pixel the model predicts (sizes the timing renders).
    pub predicted_draws_per_pixel: f64,
}

/// The data render's size: the largest of [`SIZES`](super::verify::SIZES) down to
/// [`MIN_PIXELS`] whose draws, as the model predicts them, stay within
/// one pass over the table (at most 32767: the first draw reads entry 1);
/// when none does, the smallest of those, and the trials that reuse
/// table entries (those whose draws start past the table, at the model's
/// mean draws per pixel).
pub fn data_size(plan: &Plan) -> ((usize, usize), u64, f64) {
    super::verify::sized(plan, MIN_PIXELS)
}

/// Exports `scene` under `cfg`, renders its data image with `binary` in
/// `dir` and reads the pixels back as trials.
pub fn data(
    scene: &Scene,
    cfg: &MethodConfig,
    plan: &Plan,
    engine: &str,
    binary: &Path,
    dir: &Path,
) -> Result<DataRender, CellError> {
    let start = Instant::now();
    let opts = ExportOptions {
        settings: cfg.settings,
        pov_version: cfg.pov_version,
        camera_size: CAMERA_SIZE,
    };
    let text = export(scene, &opts).map_err(|r| CellError::Refused(r.reason))?;
    std::fs::create_dir_all(dir)?;
    let pov = dir.join("scene.pov");
    // A scratch file of the run (removed at its end): no sync needed.
    std::fs::write(&pov, text.as_bytes())?;
    let t = Instant::now();
    let ((w, h), shared, per) = data_size(plan);
    let predict = t.elapsed();
    let r = render(binary, &pov, &dir.join("data.png"), w, h, &[])?;
    if let Some(why) = clipping(&r.codes, w, h) {
        return Err(CellError::Refused(why));
    }
    let mean_code = (0..3)
        .map(|c| r.codes.iter().map(|p| p[c] as f64).sum::<f64>() / r.codes.len() as f64)
        .fold(0.0, f64::max);
    if mean_code < MIN_MEAN_CODE {
        return Err(CellError::Refused(format!(
            "the mean value is {mean_code:.2} 16-bit codes (below {MIN_MEAN_CODE}): quantisation (1/131070 per pixel) dominates"
        )));
    }
    let estimates = external::estimates(&r.codes);
    let info = ExternalInfo {
        engine: engine.to_string(),
        width: w,
        height: h,
        media_samples: r.media_samples,
        shared_trials: shared,
        exit_note: r.exit_note.clone(),
        timing: None,
    };
    let harness = start
        .elapsed()
        .saturating_sub(r.wall)
        .saturating_sub(predict);
    Ok(DataRender {
        estimates,
        info,
        scene_file: pov,
        trace: r.trace,
        harness,
        predict,
        predicted_draws_per_pixel: per,
    })
}

/// Why a render of `w`×`h` pixels is refused because it clips: some
/// channel reads 65535, so the value would clip at 1 and the pixel says
/// only that the value is at least 1. `None` when nothing clips. Engine
/// cells and `verify` refuse such renders alike.
pub fn clipping(codes: &[[u16; 3]], w: usize, h: usize) -> Option<String> {
    let clipped = codes.iter().flatten().filter(|&&c| c == u16::MAX).count();
    (clipped > 0).then(|| {
        format!("{clipped} channel values of {w}x{h} pixels read 65535: the value would clip at 1")
    })
}

/// A timing render's size for `pixels` pixels: a 4:1-or-squarer image.
fn shape(pixels: usize) -> (usize, usize) {
    let pixels = pixels.clamp(1, MAX_TIMING_PIXELS);
    let w = (pixels as f64).sqrt().ceil() as usize;
    (w, pixels.div_ceil(w))
}

/// The timing renders of a cell whose data render traced `data_pixels`
/// in `data_trace`: the large one sized to trace for about
/// [`TIMING_TARGET_S`] (grown, at most three times, until it traces for
/// at least half of it), then the small one at half its pixels. Their
/// values are discarded. `harness` is the cell's harness time so far
/// (the data render's); the result's harness time adds this phase's.
pub fn timing(
    binary: &Path,
    scene_file: &Path,
    data_pixels: usize,
    data_trace: Duration,
    harness: Duration,
) -> Result<ExternalTiming, CellError> {
    let start = Instant::now();
    let mut process = Duration::ZERO;
    let dir = scene_file.parent().unwrap_or(Path::new("."));
    // Seconds per pixel: an upper bound when the trace read 0 ms.
    let mut per = data_trace.as_secs_f64().max(1e-3) / data_pixels.max(1) as f64;
    let mut out = ExternalTiming::default();
    let mut one = |pixels: usize, k: usize, out: &mut ExternalTiming| -> Result<f64, CellError> {
        let (w, h) = shape(pixels);
        let r = render(binary, scene_file, &dir.join("timing.png"), w, h, &[])?;
        process += r.wall;
        out.pixels[k] = (w * h) as u64;
        out.trace_s[k] = r.trace.as_secs_f64();
        out.wall_s[k] = r.wall.as_secs_f64();
        Ok(out.trace_s[k])
    };
    let mut pixels;
    let mut tries = 0;
    loop {
        pixels = ((TIMING_TARGET_S / per).ceil() as usize).clamp(2, MAX_TIMING_PIXELS);
        let trace = one(pixels, 1, &mut out)?;
        tries += 1;
        if trace >= TIMING_TARGET_S / 2.0 || tries >= 3 || pixels >= MAX_TIMING_PIXELS {
            break;
        }
        per = if trace > 0.0 {
            trace / out.pixels[1] as f64
        } else {
            per / 8.0
        };
    }
    one((out.pixels[1] as usize / 2).max(1), 0, &mut out)?;
    out.startup_s = (0..2).map(|k| out.wall_s[k] - out.trace_s[k]).sum::<f64>() / 2.0;
    let dp = out.pixels[1] as f64 - out.pixels[0] as f64;
    out.ns_per_ray = if dp > 0.0 {
        (out.trace_s[1] - out.trace_s[0]) / dp * 1e9
    } else {
        out.trace_s[1] / out.pixels[1].max(1) as f64 * 1e9
    };
    out.harness_s = (harness + start.elapsed().saturating_sub(process)).as_secs_f64();
    Ok(out)
}
