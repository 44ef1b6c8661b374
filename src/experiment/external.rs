//! Trials from outside the model (docs/engine.md §5): a renderer binary's
//! image read back one pixel per trial. The driver renders an engine
//! cell and hands its pixels to the runner as ready estimates
//! ([`super::runner::CellInputs::given`]), so they flow through the same
//! accumulators, tables, report and compare as the model's trials, while
//! the sampling core never hears of engines.

use crate::sampling::{Counters, Estimate};

/// The error bound of a 16-bit code per pixel: rounding to the nearest of
/// 65535 steps errs by at most half a step, 1/131070.
pub const QUANT_BOUND: f64 = 1.0 / 131070.0;

/// What an engine cell's data render was, beside its pixels.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ExternalInfo {
    /// The engine that rendered it (`povray`).
    pub engine: String,
    pub width: usize,
    pub height: usize,
    /// "Media Samples": every media draw of the image, shadow rays
    /// included (one total per image).
    pub media_samples: u64,
    /// Trials (pixels) whose draws reuse entries of POV-Ray's media random
    /// table already used by an earlier pixel of the image (0 when the
    /// image stays within one pass over the table).
    pub shared_trials: u64,
    /// How the binary exited, when it exited abnormally after writing the
    /// image and its statistics.
    pub exit_note: Option<String>,
    /// The timing renders' figures, when they ran.
    pub timing: Option<ExternalTiming>,
}

impl ExternalInfo {
    /// Pixels of the data render: the cell's trials.
    pub fn pixels(&self) -> u64 {
        (self.width * self.height) as u64
    }

    /// Media draws per pixel (view and shadow rays together).
    pub fn draws_per_pixel(&self) -> f64 {
        self.media_samples as f64 / self.pixels().max(1) as f64
    }
}

/// An engine cell's times from its timing renders, whose values are
/// discarded (docs/engine.md §6).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ExternalTiming {
    /// Pixels of the small and the large timing render.
    pub pixels: [u64; 2],
    /// POV-Ray's "Trace Time" of each, seconds (1 ms resolution).
    pub trace_s: [f64; 2],
    /// Wall time of each render process, seconds.
    pub wall_s: [f64; 2],
    /// Start-up and shutdown: wall time less trace time, the mean over
    /// the two renders, seconds.
    pub startup_s: f64,
    /// Trace time per ray from the two sizes, start-up removed:
    /// (trace_large − trace_small) / (pixels_large − pixels_small), ns.
    pub ns_per_ray: f64,
    /// The harness's own time for the cell's timing renders: export,
    /// files, PNG decoding and bookkeeping, seconds.
    pub harness_s: f64,
}

impl ExternalTiming {
    /// The harness's own time as a fraction of POV-Ray's trace time over
    /// the timing renders.
    pub fn harness_share(&self) -> f64 {
        self.harness_s / (self.trace_s[0] + self.trace_s[1])
    }
}

/// An engine cell's pixels as estimates: each channel's 16-bit code over
/// 65535 is the radiance. A render shows no transmittance and no
/// per-pixel counts, so the transmittance is 1 (unobserved; trials.csv
/// leaves it empty) and the counters are zero (trial-errors.csv leaves
/// the samples empty).
pub fn estimates(codes: &[[u16; 3]]) -> Vec<Estimate> {
    codes
        .iter()
        .map(|c| Estimate {
            radiance: [0, 1, 2].map(|k| c[k] as f64 / 65535.0),
            transmittance: [1.0; 3],
            counters: Counters::default(),
        })
        .collect()
}
