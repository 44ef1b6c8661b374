//! Coverage of the variance/confidence stop rule: what `variance` and
//! `confidence` really promise (docs/povray-media.md §1.4, §3.2;
//! definitions and formulas in docs/coverage.md).
//!
//! A **stop event** is one interval of one trial whose configuration has a
//! stop rule (methods 1 and 2 with max samples above min samples), whether
//! or not it took extra samples. Each event is scored on two promises,
//! per channel and jointly (all three channels at once):
//!
//! * **variance promise**: the true variance of the interval's estimate at
//!   its stopping n is at most `variance`. For method 1 that is Var\[x\]/n;
//!   for method 2, whose first `min` samples are stratified,
//!   (Σ_j Var\[x_j\] + (n − min)·Var\[x\])/n², with x_j the sample of stratum
//!   j (the extra samples are uniform, §4).
//! * **interval promise**: |interval estimate − E\[x\]| ≤ z·√variance, with z
//!   the two-sided normal quantile of `confidence`, Φ⁻¹((1 + c)/2).
//!
//! The truths E\[x\], Var\[x\] (and the strata's) come from
//! [`crate::reference::moments`], once per cell. Lit intervals whose sample
//! values carry a shadow-ray estimate (non-constant media with a shadow
//! test, [`crate::sampling::Plan::shadow_estimated`]) have no exact
//! moments there; their events are **excluded** and counted apart.
//!
//! Rates are reported with 95% Wilson intervals ([`wilson`]). The same
//! accumulator scores the isolation study ([`study`]), where the truths
//! are the families' closed-form moments.

pub mod study;

use crate::reference::model::Model;
use crate::reference::moments::{moments_on, sample_value};
use crate::reference::quadrature::Quadrature;
use crate::reference::{Physics, Settings};
use crate::sampling::intervals::IntervalSpec;
use crate::sampling::profile::JitterForm;
use crate::sampling::{Placement, Plan, StopEvent};
use crate::scene::Scene;
use statrs::distribution::{ContinuousCDF, Normal, StudentsT};
use std::collections::BTreeMap;

/// The 97.5% standard normal quantile, for the 95% Wilson intervals.
pub const Z95: f64 = 1.959_963_984_540_054;

/// z = Φ⁻¹((1 + c)/2): the half-width, in standard deviations, of the
/// two-sided normal interval with coverage `c` (0 for c ≤ 0, ∞ for c ≥ 1).
pub fn two_sided_z(confidence: f64) -> f64 {
    if confidence <= 0.0 {
        return 0.0;
    }
    if confidence >= 1.0 {
        return f64::INFINITY;
    }
    Normal::new(0.0, 1.0)
        .expect("standard normal")
        .inverse_cdf(0.5 + 0.5 * confidence)
}

/// The 95% Wilson score interval of `k` successes in `n` trials:
/// (p̂ + z²/2n ± z·√(p̂(1−p̂)/n + z²/4n²)) / (1 + z²/n), z = 1.96.
/// `None` for n = 0.
pub fn wilson(k: u64, n: u64) -> Option<(f64, f64)> {
    wilson_z(k, n, Z95)
}

/// The Wilson score interval at normal quantile `z`.
pub fn wilson_z(k: u64, n: u64, z: f64) -> Option<(f64, f64)> {
    if n == 0 {
        return None;
    }
    let (k, n) = (k as f64, n as f64);
    let p = k / n;
    let z2 = z * z;
    let denom = 1.0 + z2 / n;
    let centre = (p + z2 / (2.0 * n)) / denom;
    let half = z * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt() / denom;
    // At k = 0 and k = n the outer ends are exactly 0 and 1; the formula
    // reaches them only up to rounding.
    let lo = if k == 0.0 {
        0.0
    } else {
        (centre - half).max(0.0)
    };
    let hi = if k == n {
        1.0
    } else {
        (centre + half).min(1.0)
    };
    Some((lo, hi))
}

/// The two promises.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Measure {
    Variance,
    Interval,
}

impl Measure {
    pub const ALL: [Measure; 2] = [Measure::Variance, Measure::Interval];

    pub fn name(self) -> &'static str {
        match self {
            Measure::Variance => "variance",
            Measure::Interval => "interval",
        }
    }
}

/// Channel names in coverage.csv; `joint` is all three at once.
pub const CHANNELS: [&str; 4] = ["r", "g", "b", "joint"];

/// What one event is scored against.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EventTruth {
    /// E\[x\] of one uniform sample: the interval promise's centre.
    pub mean: [f64; 3],
    /// E\[estimate\] at the stopping n when n were fixed: E\[x\] for method 1;
    /// (Σ_j E\[x_j\] + (n − min)·E\[x\])/n for method 2. The stopping bias is
    /// measured against it.
    pub centre: [f64; 3],
    /// The true variance of the estimate at the stopping n.
    pub variance: [f64; 3],
}

/// One stop event, as the accumulator sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scored {
    pub n: u32,
    pub capped: bool,
    /// Stopped at n = min with Va = 0 (up to rounding) on every channel.
    pub degenerate: bool,
    pub estimate: [f64; 3],
}

/// The constants of one cell's (or study cell's) coverage.
#[derive(Clone, Debug, PartialEq)]
pub struct CoverageMeta {
    pub confidence: f64,
    pub variance: f64,
    /// z·√variance.
    pub half_width: f64,
    pub min: u32,
    pub max: u32,
    /// Largest bound on an E\[x\] error, relative to the half-width (0 for
    /// closed forms).
    pub truth_error: f64,
    /// The fixed n that would meet the variance promise: σ²/variance (the
    /// study), or the largest Var\[x\]/variance over intervals and channels
    /// (a cell). `None` when unknown.
    pub n_opt: Option<f64>,
    /// Anything a reader must know: excluded events, missing moments.
    pub note: String,
}

impl CoverageMeta {
    /// The constants for `confidence`, `variance` and samples min,max.
    pub fn new(confidence: f64, variance: f64, min: u32, max: u32) -> Self {
        CoverageMeta {
            confidence,
            variance,
            half_width: two_sided_z(confidence) * variance.sqrt(),
            min,
            max,
            truth_error: 0.0,
            n_opt: None,
            note: String::new(),
        }
    }

    /// True when the cell is [`capped`]: the promise cannot be kept with
    /// a margin within max samples, whatever the rule.
    pub fn capped(&self) -> bool {
        self.n_opt.is_some_and(|n| capped(n, self.max))
    }
}

/// The one rule for `capped` (docs/coverage.md §1): n_opt > max/2, where
/// n_opt is the fixed sample count that keeps the variance promise. No
/// rule can keep either promise with a margin within max samples there,
/// so coverage.csv, stoprule.csv, the calibration charts and the
/// report's headline all set such cells apart.
pub fn capped(n_opt: f64, max: u32) -> bool {
    n_opt > max as f64 / 2.0
}

/// Welford's running mean and M2.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Welford {
    n: u64,
    mean: f64,
    m2: f64,
}

impl Welford {
    fn add(&mut self, x: f64) {
        self.n += 1;
        let d = x - self.mean;
        self.mean += d / self.n as f64;
        self.m2 += d * (x - self.mean);
    }
}

/// Running coverage counts of one cell, in constant memory apart from a
/// histogram of the integer stopping n (at most max + 1 entries). Events
/// are added in trial order, so the result does not depend on threads.
#[derive(Clone, Debug, PartialEq)]
pub struct CoverageAccumulator {
    pub meta: CoverageMeta,
    /// Scored events.
    pub events: u64,
    /// Events left out (no exact moments for them).
    pub excluded: u64,
    /// covered\[measure\]\[channel\], channel 3 = joint.
    pub covered: [[u64; 4]; 2],
    /// Stopping n → events.
    pub n_hist: BTreeMap<u32, u64>,
    pub n_sum: u64,
    pub capped: u64,
    pub degenerate: u64,
    bias: [Welford; 3],
}

impl CoverageAccumulator {
    pub fn new(meta: CoverageMeta) -> Self {
        CoverageAccumulator {
            meta,
            events: 0,
            excluded: 0,
            covered: [[0; 4]; 2],
            n_hist: BTreeMap::new(),
            n_sum: 0,
            capped: 0,
            degenerate: 0,
            bias: [Welford::default(); 3],
        }
    }

    /// Scores one event against its truth (docs/coverage.md §1). A NaN
    /// estimate is covered by neither promise.
    pub fn add(&mut self, ev: &Scored, t: &EventTruth) {
        self.events += 1;
        let v = self.meta.variance;
        let h = self.meta.half_width;
        let mut joint = [true; 2];
        for c in 0..3 {
            let var_ok = t.variance[c] <= v;
            let int_ok = (ev.estimate[c] - t.mean[c]).abs() <= h;
            self.covered[0][c] += var_ok as u64;
            self.covered[1][c] += int_ok as u64;
            joint[0] &= var_ok;
            joint[1] &= int_ok;
            self.bias[c].add(ev.estimate[c] - t.centre[c]);
        }
        self.covered[0][3] += joint[0] as u64;
        self.covered[1][3] += joint[1] as u64;
        *self.n_hist.entry(ev.n).or_insert(0) += 1;
        self.n_sum += ev.n as u64;
        self.capped += ev.capped as u64;
        self.degenerate += ev.degenerate as u64;
    }

    /// Counts an event that has no exact truth.
    pub fn exclude(&mut self) {
        self.excluded += 1;
    }

    /// Covered events of `measure` on channel `ch` (0–2, 3 = joint).
    pub fn covered(&self, measure: Measure, ch: usize) -> u64 {
        self.covered[measure as usize][ch]
    }

    /// The empirical rate of `measure` on `ch`, with its 95% Wilson
    /// interval; `None` without events.
    pub fn rate(&self, measure: Measure, ch: usize) -> Option<(f64, f64, f64)> {
        let k = self.covered(measure, ch);
        let (lo, hi) = wilson(k, self.events)?;
        Some((k as f64 / self.events as f64, lo, hi))
    }

    /// The `q`-quantile of the stopping n, nearest rank.
    pub fn n_quantile(&self, q: f64) -> Option<u32> {
        if self.events == 0 {
            return None;
        }
        let rank = ((q * self.events as f64).ceil() as u64).clamp(1, self.events);
        let mut seen = 0;
        for (&n, &count) in &self.n_hist {
            seen += count;
            if seen >= rank {
                return Some(n);
            }
        }
        None
    }

    /// The largest stopping n.
    pub fn n_max(&self) -> Option<u32> {
        self.n_hist.keys().next_back().copied()
    }

    /// The mean stopping n.
    pub fn n_mean(&self) -> Option<f64> {
        (self.events > 0).then(|| self.n_sum as f64 / self.events as f64)
    }

    /// Share of events among `count`.
    pub fn share(&self, count: u64) -> Option<f64> {
        (self.events > 0).then(|| count as f64 / self.events as f64)
    }

    /// The stopping bias on channel `c`: the mean of (estimate − centre)
    /// and the half-width of its 95% interval, t(0.975, k−1)·sd/√k.
    pub fn bias(&self, c: usize) -> Option<(f64, Option<f64>)> {
        let w = &self.bias[c];
        if w.n == 0 {
            return None;
        }
        let ci = (w.n > 1).then(|| {
            let k = w.n as f64;
            let t = StudentsT::new(0.0, 1.0, k - 1.0)
                .map(|d| d.inverse_cdf(0.975))
                .unwrap_or(f64::NAN);
            t * (w.m2 / (k - 1.0) / k).sqrt()
        });
        Some((w.mean, ci))
    }
}

/// The truths of one interval for the events of a cell.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IntervalTruth {
    /// E\[x\] and Var\[x\] of one uniform sample (method 1, and the extra
    /// samples of either method).
    pub mean: [f64; 3],
    pub var1: [f64; 3],
    /// Σ over the `min` first samples of E\[x_j\] and Var\[x_j\] (for method 1
    /// min·E\[x\] and min·Var\[x\]).
    pub first_mean: [f64; 3],
    pub first_var: [f64; 3],
    pub min: u32,
}

impl IntervalTruth {
    /// The event truth at stopping n ≥ min.
    pub fn at(&self, n: u32) -> EventTruth {
        let extra = n.saturating_sub(self.min) as f64;
        let nf = n as f64;
        EventTruth {
            mean: self.mean,
            centre: std::array::from_fn(|c| (self.first_mean[c] + extra * self.mean[c]) / nf),
            variance: std::array::from_fn(|c| {
                (self.first_var[c] + extra * self.var1[c]) / (nf * nf)
            }),
        }
    }
}

/// Everything a cell's coverage needs, computed once per cell.
#[derive(Clone, Debug, PartialEq)]
pub struct CellTruth {
    pub meta: CoverageMeta,
    /// Per interval of the plan; `None` when its events are excluded.
    pub intervals: Vec<Option<IntervalTruth>>,
    /// Relative tolerance under which Va counts as 0 (rounding of
    /// Σx²/n − (Σx/n)² at channel precision).
    pub zero_tolerance: f64,
}

impl CellTruth {
    /// The coverage truths of a compiled cell, or `None` when the cell has
    /// no stop rule (method 3, or max samples ≤ min samples). When the
    /// moments cannot be computed, every event is excluded and the note
    /// says why.
    pub fn for_cell(scene: &Scene, plan: &Plan, settings: &Settings) -> Option<CellTruth> {
        let rule = plan.active_stop_rule()?;
        let ctl = plan.control();
        let mut meta = CoverageMeta::new(ctl.confidence, ctl.variance, ctl.samples_min, rule.max);
        let zero_tolerance = 16.0
            * if plan.switches().float32 {
                f32::EPSILON as f64
            } else {
                f64::EPSILON
            };
        let n = plan.intervals().len();
        if plan.switches().samples_length.is_some() {
            meta.note =
                "samples_length varies the first pass by interval; every event excluded".into();
            return Some(CellTruth {
                meta,
                intervals: vec![None; n],
                zero_tolerance,
            });
        }
        let physics = Physics::from_switches(plan.switches());
        let model = match Model::new(scene, &physics) {
            Ok(m) => m,
            Err(e) => {
                meta.note = format!("no exact moments ({e}); every event excluded");
                return Some(CellTruth {
                    meta,
                    intervals: vec![None; n],
                    zero_tolerance,
                });
            }
        };
        let q = Quadrature::new(&model, *settings);
        let shadowed = plan.shadow_estimated();
        let min = ctl.samples_min;
        let mut excluded = 0;
        let mut truth_error: f64 = 0.0;
        let mut var_max: f64 = 0.0;
        let intervals = plan
            .intervals()
            .iter()
            .enumerate()
            .map(|(i, spec)| {
                if spec.lit && shadowed {
                    excluded += 1;
                    return None;
                }
                let whole = moments_on(&q, i, spec, 0.0, 1.0);
                for c in 0..3 {
                    truth_error = truth_error.max(whole.mean_error[c]);
                    var_max = var_max.max(whole.variance[c]);
                }
                let (first_mean, first_var) = match ctl.method.placement() {
                    Placement::Strata => {
                        let mut fm = [0.0; 3];
                        let mut fv = [0.0; 3];
                        for j in 0..min {
                            let (m, v) = stratum_moments(
                                &q,
                                i,
                                spec,
                                j,
                                min,
                                ctl.jitter,
                                plan.switches().jitter,
                            );
                            for c in 0..3 {
                                fm[c] += m[c];
                                fv[c] += v[c];
                            }
                        }
                        (fm, fv)
                    }
                    Placement::Uniform | Placement::Adaptive => (
                        whole.mean.map(|m| m * min as f64),
                        whole.variance.map(|v| v * min as f64),
                    ),
                };
                Some(IntervalTruth {
                    mean: whole.mean,
                    var1: whole.variance,
                    first_mean,
                    first_var,
                    min,
                })
            })
            .collect();
        meta.truth_error = if meta.half_width > 0.0 {
            truth_error / meta.half_width
        } else if truth_error > 0.0 {
            f64::INFINITY
        } else {
            0.0
        };
        if excluded < n {
            meta.n_opt = Some(if ctl.variance > 0.0 {
                var_max / ctl.variance
            } else if var_max > 0.0 {
                f64::INFINITY
            } else {
                0.0
            });
        }
        if excluded > 0 {
            meta.note = format!(
                "{excluded} of {n} intervals excluded: lit, with sampled shadow rays (no exact moments)"
            );
        }
        Some(CellTruth {
            meta,
            intervals,
            zero_tolerance,
        })
    }

    /// A fresh accumulator for this cell.
    pub fn accumulator(&self) -> CoverageAccumulator {
        CoverageAccumulator::new(self.meta.clone())
    }

    /// Scores one of the sampler's stop events into `acc`.
    pub fn score(&self, ev: &StopEvent, acc: &mut CoverageAccumulator) {
        let Some(Some(t)) = self.intervals.get(ev.interval as usize) else {
            acc.exclude();
            return;
        };
        let degenerate = ev.n == self.meta.min
            && (0..3).all(|c| ev.va[c].abs() <= self.zero_tolerance * ev.mean[c] * ev.mean[c]);
        acc.add(
            &Scored {
                n: ev.n,
                capped: ev.capped,
                degenerate,
                estimate: ev.mean,
            },
            &t.at(ev.n),
        );
    }
}

/// E[x_j] and Var[x_j] of method 2's sample j of `min` (§4): its position
/// u = (j + 0.5)/min + r·jitter/min (forward) or
/// u = clamp((j + 0.5 + jitter·(r − 0.5))/min, j/min, (j+1)/min) (centred),
/// r ~ U[0, 1). Jitter 0 gives a fixed point (variance 0); centred jitter
/// above 1 puts point masses at the stratum's edges.
fn stratum_moments(
    q: &Quadrature<'_>,
    i: usize,
    spec: &IntervalSpec,
    j: u32,
    min: u32,
    jitter: f64,
    form: JitterForm,
) -> ([f64; 3], [f64; 3]) {
    let nf = min as f64;
    let jf = j as f64;
    let mut scratch = Vec::new();
    let point = |u: f64, scratch: &mut Vec<_>| sample_value(q, spec, u, scratch);
    if jitter == 0.0 {
        return (point((jf + 0.5) / nf, &mut scratch), [0.0; 3]);
    }
    match form {
        JitterForm::Forward => {
            let a = (jf + 0.5) / nf;
            let m = moments_on(q, i, spec, a, a + jitter / nf);
            (m.mean, m.variance)
        }
        JitterForm::Centred => {
            let a = (jf + 0.5 - 0.5 * jitter) / nf;
            let b = (jf + 0.5 + 0.5 * jitter) / nf;
            let (lo, hi) = (jf / nf, (jf + 1.0) / nf);
            let w = b - a;
            let p_lo = ((lo - a) / w).max(0.0);
            let p_hi = ((b - hi) / w).max(0.0);
            let p_u = 1.0 - p_lo - p_hi;
            let m = moments_on(q, i, spec, a.max(lo), b.min(hi));
            if p_lo == 0.0 && p_hi == 0.0 {
                return (m.mean, m.variance);
            }
            let xl = point(lo, &mut scratch);
            let xh = point(hi, &mut scratch);
            let mut mean = [0.0; 3];
            let mut var = [0.0; 3];
            for c in 0..3 {
                mean[c] = p_lo * xl[c] + p_hi * xh[c] + p_u * m.mean[c];
                // Var of the mixture: within plus between, about the mean.
                var[c] = p_u * (m.variance[c] + (m.mean[c] - mean[c]).powi(2))
                    + p_lo * (xl[c] - mean[c]).powi(2)
                    + p_hi * (xh[c] - mean[c]).powi(2);
            }
            (mean, var)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_sided_quantiles() {
        assert!((two_sided_z(0.9) - 1.6448536269514722).abs() < 1e-12);
        assert!((two_sided_z(0.99) - 2.5758293035489004).abs() < 1e-12);
        assert!((two_sided_z(0.95) - Z95).abs() < 1e-12);
        assert_eq!(two_sided_z(0.0), 0.0);
    }

    #[test]
    fn wilson_matches_a_textbook_case() {
        // 81 of 263 (Wilson 1927 style example): 0.2553 .. 0.3662.
        let (lo, hi) = wilson(81, 263).unwrap();
        assert!(
            (lo - 0.2553).abs() < 1e-4 && (hi - 0.3662).abs() < 1e-4,
            "{lo} {hi}"
        );
        assert_eq!(wilson(0, 0), None);
        let (lo, hi) = wilson(10, 10).unwrap();
        assert!(hi == 1.0 && (lo - 10.0 / (10.0 + Z95 * Z95)).abs() < 1e-12);
        assert_eq!(wilson(0, 10).unwrap().0, 0.0);
    }

    #[test]
    fn method_2_truth_recombines() {
        // Stratified first samples: Var of the estimate at n = min is
        // Σ Var_j / min², at larger n the extras add Var/n each.
        let t = IntervalTruth {
            mean: [1.0; 3],
            var1: [4.0; 3],
            first_mean: [2.2; 3],
            first_var: [0.5; 3],
            min: 2,
        };
        let e = t.at(2);
        assert!((e.centre[0] - 1.1).abs() < 1e-15);
        assert!((e.variance[0] - 0.125).abs() < 1e-15);
        let e = t.at(4);
        assert!((e.centre[0] - (2.2 + 2.0) / 4.0).abs() < 1e-15);
        assert!((e.variance[0] - (0.5 + 8.0) / 16.0).abs() < 1e-15);
    }
}
