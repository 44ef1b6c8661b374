//! The isolation study: the stop rule alone on i.i.d. sample values
//! (docs/coverage.md §3; experiments/stoprule.toml).
//!
//! Each study cell is (family, n_opt, min, max, confidence, rule). With
//! σ² the family's variance, `variance` is set to V = σ²/n_opt, so that a
//! fixed n_opt samples would meet both promises exactly for normal values.
//! A trial takes `min` values, then runs the sampler's own stop loop
//! ([`StopRule::drive`], built by [`StopRule::new`] from the rule's
//! profile and switches, so there is one implementation of each rule) on
//! further values, and scores the stop as one event with the same
//! accumulator as the driver's coverage.csv: the variance promise
//! σ²/n ≤ V, and the interval promise |x̄_n − μ| ≤ z·√V.
//!
//! Values are replicated into the three channels, so the rule sees one
//! channel three times and the joint figures equal the per-channel ones.
//! Sums are kept in double precision whatever the rule's profile says of
//! `float32` (the rule's thresholds, test, cap and minimum are its own).
//!
//! Seeds: trial t of a cell uses Xoshiro256++ seeded with
//! trial_seed(cell_seed(master, "stoprule", key), t), where the key names
//! every coordinate of the cell except the rule. The rules of one design
//! point therefore see the same values (common random numbers), and the
//! results do not depend on threads.

use super::{CoverageAccumulator, CoverageMeta, EventTruth, Scored};
use crate::color::Rgb;
use crate::sampling::stoprule::{variance_of_mean, StopRule, StopSums};
use crate::sampling::{MethodConfig, Switches};
use crate::seed::{cell_seed, trial_seed};
use rand::rngs::Xoshiro256PlusPlus;
use rand::SeedableRng;
use rand_distr::{Bernoulli, Distribution, Exp1, LogNormal, StandardNormal};
use std::fmt;
use std::str::FromStr;

/// The sample-value families.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Family {
    /// N(0, 1).
    Normal,
    /// Exponential with rate 1 (skewness 2).
    Exponential,
    /// exp(N(0, 1)) (skewness 6.18, excess kurtosis 110.9).
    LogNormal,
    /// Bernoulli(0.1): runs of zeros, like shadowed or unlit media.
    Bernoulli,
}

impl Family {
    pub const ALL: [Family; 4] = [
        Family::Normal,
        Family::Exponential,
        Family::LogNormal,
        Family::Bernoulli,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Family::Normal => "normal",
            Family::Exponential => "exponential",
            Family::LogNormal => "lognormal",
            Family::Bernoulli => "bernoulli",
        }
    }

    /// The family's mean and variance.
    pub fn moments(self) -> (f64, f64) {
        let e = std::f64::consts::E;
        match self {
            Family::Normal => (0.0, 1.0),
            Family::Exponential => (1.0, 1.0),
            Family::LogNormal => (e.sqrt(), (e - 1.0) * e),
            Family::Bernoulli => (0.1, 0.09),
        }
    }

    /// One value.
    #[inline]
    pub fn sample(self, rng: &mut Xoshiro256PlusPlus) -> f64 {
        match self {
            Family::Normal => StandardNormal.sample(rng),
            Family::Exponential => Exp1.sample(rng),
            Family::LogNormal => LogNormal::new(0.0, 1.0).expect("valid").sample(rng),
            Family::Bernoulli => {
                if Bernoulli::new(0.1).expect("valid").sample(rng) {
                    1.0
                } else {
                    0.0
                }
            }
        }
    }
}

impl fmt::Display for Family {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Family {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Family::ALL
            .into_iter()
            .find(|f| f.name() == s)
            .ok_or_else(|| format!("unknown family `{s}`"))
    }
}

/// One rule of the study: a label and the configuration whose stop-rule
/// switches it uses.
#[derive(Clone, Debug, PartialEq)]
pub struct StudyRule {
    pub label: String,
    pub method: MethodConfig,
}

impl StudyRule {
    /// The rule's effective switches.
    pub fn switches(&self) -> Switches {
        self.method
            .effective_switches()
            .unwrap_or_else(|_| self.method.profile.switches())
    }
}

/// The `[stoprule]` table of an experiment, checked.
#[derive(Clone, Debug, PartialEq)]
pub struct StudySpec {
    pub families: Vec<Family>,
    pub n_opt: Vec<f64>,
    /// (min, max) samples.
    pub samples: Vec<(u32, u32)>,
    pub confidence: Vec<f64>,
    pub rules: Vec<StudyRule>,
}

/// One design point and rule.
#[derive(Clone, Debug, PartialEq)]
pub struct StudyCell {
    pub family: Family,
    pub n_opt: f64,
    pub min: u32,
    pub max: u32,
    pub confidence: f64,
    /// Index into [`StudySpec::rules`].
    pub rule: usize,
}

impl StudyCell {
    /// V = σ²/n_opt.
    pub fn variance(&self) -> f64 {
        self.family.moments().1 / self.n_opt
    }

    /// True when the cell is [`super::capped`] (n_opt > max/2): no rule
    /// can reach the nominal coverage within max samples with a margin.
    pub fn capped(&self) -> bool {
        super::capped(self.n_opt, self.max)
    }

    /// The key the cell's seed is derived from (every coordinate but the
    /// rule).
    pub fn seed_key(&self) -> String {
        format!(
            "{}/{}/{},{}/{}",
            self.family, self.n_opt, self.min, self.max, self.confidence
        )
    }
}

impl StudySpec {
    /// Every cell, in file order: family, n_opt, samples, confidence, rule
    /// (the rule varies fastest).
    pub fn cells(&self) -> Vec<StudyCell> {
        let mut out = Vec::new();
        for &family in &self.families {
            for &n_opt in &self.n_opt {
                for &(min, max) in &self.samples {
                    for &confidence in &self.confidence {
                        for rule in 0..self.rules.len() {
                            out.push(StudyCell {
                                family,
                                n_opt,
                                min,
                                max,
                                confidence,
                                rule,
                            });
                        }
                    }
                }
            }
        }
        out
    }
}

/// A stream of i.i.d. values in the stop loop's view.
struct Iid<'r> {
    family: Family,
    rng: &'r mut Xoshiro256PlusPlus,
    te: Rgb<f64>,
    te2: Rgb<f64>,
    n: u32,
}

impl StopSums<f64> for Iid<'_> {
    #[inline]
    fn n(&self) -> u32 {
        self.n
    }

    #[inline]
    fn va(&self) -> Rgb<f64> {
        variance_of_mean(self.te, self.te2, self.n)
    }

    #[inline]
    fn take(&mut self) -> bool {
        let x = self.family.sample(self.rng);
        let v = Rgb::<f64>::splat(x);
        self.te += v;
        self.te2 += v * v;
        self.n += 1;
        true
    }
}

/// Runs `trials` trials of one cell under `rule` and returns its
/// accumulator. `seed` is the cell's seed.
pub fn run_cell(cell: &StudyCell, rule: &StopRule, trials: u64, seed: u64) -> CoverageAccumulator {
    let (mu, sigma2) = cell.family.moments();
    let v = cell.variance();
    let mut meta = CoverageMeta::new(cell.confidence, v, cell.min, cell.max);
    meta.n_opt = Some(cell.n_opt);
    let mut acc = CoverageAccumulator::new(meta);
    for t in 0..trials {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(trial_seed(seed, t));
        let mut s = Iid {
            family: cell.family,
            rng: &mut rng,
            te: Rgb::ZERO,
            te2: Rgb::ZERO,
            n: 0,
        };
        for _ in 0..cell.min {
            s.take();
        }
        let capped = rule.drive(&mut s);
        let n = s.n;
        let mean = s.te.scale(1.0 / n as f64);
        let va = variance_of_mean(s.te, s.te2, n);
        let m = mean.0[0];
        let degenerate = n == cell.min && va.0[0].abs() <= 16.0 * f64::EPSILON * m * m;
        acc.add(
            &Scored {
                n,
                capped,
                degenerate,
                estimate: mean.to_array(),
            },
            &EventTruth {
                mean: [mu; 3],
                centre: [mu; 3],
                variance: [sigma2 / n as f64; 3],
            },
        );
    }
    acc
}

/// One finished study cell.
#[derive(Clone, Debug)]
pub struct StudyResult {
    pub cell: StudyCell,
    pub rule: String,
    pub acc: CoverageAccumulator,
}

/// Runs every cell of `spec` with `trials` trials per cell, in parallel
/// over cells on `threads` threads. Results are in cell order.
pub fn run(
    spec: &StudySpec,
    master_seed: u64,
    trials: u64,
    threads: usize,
) -> Result<Vec<StudyResult>, String> {
    use rayon::prelude::*;
    let cells = spec.cells();
    // Build every rule first, so that a bad value fails before any work.
    let built: Vec<StopRule> = cells
        .iter()
        .map(|c| {
            StopRule::new(
                c.max,
                c.confidence,
                c.variance(),
                &spec.rules[c.rule].switches(),
            )
            .map_err(|e| format!("rule {}: {e}", spec.rules[c.rule].label))
        })
        .collect::<Result<_, _>>()?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .build()
        .map_err(|e| e.to_string())?;
    let bar = crate::progress::bar("study", cells.len() as u64 * trials, "trials");
    let accs: Vec<CoverageAccumulator> = pool.install(|| {
        cells
            .par_iter()
            .zip(built.par_iter())
            .map(|(c, r)| {
                let acc = run_cell(
                    c,
                    r,
                    trials,
                    cell_seed(master_seed, "stoprule", &c.seed_key()),
                );
                bar.inc(trials);
                acc
            })
            .collect()
    });
    bar.finish_and_clear();
    Ok(cells
        .into_iter()
        .zip(accs)
        .map(|(cell, acc)| StudyResult {
            rule: spec.rules[cell.rule].label.clone(),
            cell,
            acc,
        })
        .collect())
}
