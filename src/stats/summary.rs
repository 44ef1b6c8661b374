//! A cell's summary: mean, bias with its 95% interval, standard deviation,
//! RMSE, relative metrics, samples and work per ray.
//!
//! Relative metrics divide by the truth of the channel; where a truth
//! channel is 0 they are undefined (`None`), and the mean over channels
//! averages only the defined ones.

use super::accum::CellAccumulator;
use statrs::distribution::{ContinuousCDF, StudentsT};

/// Per-channel values.
pub type Rgb3 = [f64; 3];

/// Summary statistics of one cell.
#[derive(Clone, Debug, PartialEq)]
pub struct CellSummary {
    pub trials: u64,
    pub finite: u64,
    pub nonfinite: u64,
    pub truth: Rgb3,
    pub mean: Rgb3,
    pub bias: Rgb3,
    /// Half-width of the 95% confidence interval of the bias (t-quantile).
    pub bias_ci: Rgb3,
    pub rel_bias: [Option<f64>; 3],
    pub std: Rgb3,
    pub rmse: Rgb3,
    pub rel_rmse: [Option<f64>; 3],
    /// Mean over channels of |relative bias|.
    pub rel_bias_mean: Option<f64>,
    /// Mean over channels of the relative RMSE.
    pub rel_rmse_mean: Option<f64>,
    /// Mean over channels of the relative MSE (for efficiency).
    pub rel_mse_mean: Option<f64>,
    pub samples_mean: f64,
    pub samples_p50: u64,
    pub samples_p95: u64,
    pub samples_max: u64,
    pub shadow_samples_per_ray: f64,
    pub density_evals_per_ray: f64,
    pub light_evals_per_ray: f64,
    pub shadow_evals_per_ray: f64,
    pub intervals_per_ray: f64,
}

/// Mean of the defined values, or None.
fn mean_defined(v: impl Iterator<Item = Option<f64>>) -> Option<f64> {
    let xs: Vec<f64> = v.flatten().collect();
    (!xs.is_empty()).then(|| xs.iter().sum::<f64>() / xs.len() as f64)
}

impl CellSummary {
    /// Summarises `acc` against `truth`.
    pub fn new(acc: &CellAccumulator, truth: Rgb3) -> CellSummary {
        let n = acc.finite as f64;
        let mean = acc.mean();
        let var = acc.variance();
        let mse = acc.mse();
        let t = if acc.finite > 1 {
            StudentsT::new(0.0, 1.0, n - 1.0)
                .map(|d| d.inverse_cdf(0.975))
                .unwrap_or(f64::NAN)
        } else {
            f64::NAN
        };
        let per = |f: &dyn Fn(usize) -> f64| [f(0), f(1), f(2)];
        let rel = |x: Rgb3| -> [Option<f64>; 3] {
            [0, 1, 2].map(|c| (truth[c] != 0.0 && x[c].is_finite()).then(|| x[c] / truth[c].abs()))
        };
        let bias = per(&|c| mean[c] - truth[c]);
        let rmse = per(&|c| mse[c].sqrt());
        let rel_bias = rel(bias);
        let rel_rmse = rel(rmse);
        let rel_mse_mean = mean_defined((0..3).map(|c| {
            (truth[c] != 0.0 && mse[c].is_finite()).then(|| mse[c] / (truth[c] * truth[c]))
        }));
        let per_ray = |v: u64| v as f64 / acc.n.max(1) as f64;
        CellSummary {
            trials: acc.n,
            finite: acc.finite,
            nonfinite: acc.nonfinite,
            truth,
            mean,
            bias,
            bias_ci: per(&|c| t * (var[c] / n).sqrt()),
            rel_bias,
            std: per(&|c| var[c].sqrt()),
            rmse,
            rel_rmse,
            rel_bias_mean: mean_defined(rel_bias.iter().map(|v| v.map(f64::abs))),
            rel_rmse_mean: mean_defined(rel_rmse.into_iter()),
            rel_mse_mean,
            samples_mean: per_ray(acc.total_samples),
            samples_p50: acc.samples_quantile(0.5),
            samples_p95: acc.samples_quantile(0.95),
            samples_max: acc.samples_max(),
            shadow_samples_per_ray: per_ray(acc.shadow_samples),
            density_evals_per_ray: per_ray(acc.density_evals),
            light_evals_per_ray: per_ray(acc.light_evals),
            shadow_evals_per_ray: per_ray(acc.shadow_evals),
            intervals_per_ray: per_ray(acc.intervals),
        }
    }

    /// Efficiency 1/(relative MSE × time per ray), with time in ns.
    pub fn efficiency(&self, ns_per_ray: f64) -> Option<f64> {
        self.rel_mse_mean
            .filter(|m| *m > 0.0 && ns_per_ray > 0.0)
            .map(|m| 1.0 / (m * ns_per_ray))
    }
}
