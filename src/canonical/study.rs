//! The canonical study's runner (docs/canonical.md): every (profile, grid
//! cell, estimator, mode) is one task with its own seeded stream; tasks
//! run in parallel and their results come back in task order, so the data
//! do not depend on the thread count. The time of each task is measured
//! and kept apart from the data ([`TaskResult::elapsed_ns`]).

use super::grid::{GridCell, GridSpec};
use super::profiles::{Profile, Scaled};
use crate::sampling::Seeded;
use crate::seed::cell_seed;
use crate::transmittance::{self, Budget, Piece, Problem};
use std::fmt;
use std::time::Instant;

/// How a cell's estimates are counted.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// A fixed number of independent estimates.
    OneSample,
    /// Estimates repeated until their lookups reach the equal-cost budget
    /// (the last may overshoot).
    EqualCost,
}

impl Mode {
    pub const ALL: [Mode; 2] = [Mode::OneSample, Mode::EqualCost];

    pub fn name(self) -> &'static str {
        match self {
            Mode::OneSample => "one-sample",
            Mode::EqualCost => "equal-cost",
        }
    }
}

impl fmt::Display for Mode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Mode {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Mode::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| format!("unknown mode `{s}`"))
    }
}

/// The `[canonical]` table, checked.
#[derive(Clone, Debug, PartialEq)]
pub struct CanonicalSpec {
    pub profiles: Vec<Profile>,
    /// Names of [`transmittance::REGISTRY`] rows.
    pub estimators: Vec<&'static str>,
    pub grid: GridSpec,
    pub modes: Vec<Mode>,
    /// Estimates per cell in one-sample mode.
    pub estimates: u64,
    /// Lookups per cell in equal-cost mode.
    pub lookups: u64,
    /// The lookup budget of one estimate.
    pub budget: u64,
}

impl Default for CanonicalSpec {
    fn default() -> Self {
        CanonicalSpec {
            profiles: Profile::ALL.to_vec(),
            estimators: transmittance::REGISTRY.iter().map(|e| e.name).collect(),
            grid: GridSpec::default(),
            modes: Mode::ALL.to_vec(),
            estimates: 1024,
            lookups: 16384,
            budget: Budget::default().0,
        }
    }
}

/// The most estimates of one equal-cost cell (for estimators that often
/// take no lookup, e.g. pseries_ratio at τ̄ ≪ 1).
pub const MAX_EQUAL_COST_ESTIMATES: u64 = 1 << 20;

/// One task.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Task {
    pub profile: Profile,
    pub cell: GridCell,
    /// Index into [`transmittance::REGISTRY`].
    pub estimator: usize,
    pub mode: Mode,
}

impl Task {
    /// The estimator's name.
    pub fn estimator_name(&self) -> &'static str {
        transmittance::REGISTRY[self.estimator].name
    }

    /// The key its seed is derived from.
    pub fn seed_key(&self) -> String {
        format!(
            "{}/{}/{}/{}/{}/{}/{}",
            self.profile,
            self.cell.row,
            self.cell.col,
            self.cell.t_target,
            self.cell.r,
            self.estimator_name(),
            self.mode
        )
    }

    /// The profile at this cell's τ.
    pub fn scaled(&self) -> Scaled {
        self.profile.at(-self.cell.t_target.ln())
    }
}

/// Running moments (Welford), in estimate order.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Moments {
    pub n: u64,
    pub mean: f64,
    m2: f64,
}

impl Moments {
    #[inline]
    pub fn add(&mut self, x: f64) {
        self.n += 1;
        let d = x - self.mean;
        self.mean += d / self.n as f64;
        self.m2 += d * (x - self.mean);
    }

    /// The sample variance of one estimate (n − 1 in the denominator).
    pub fn variance(&self) -> Option<f64> {
        (self.n >= 2).then(|| (self.m2 / (self.n - 1) as f64).max(0.0))
    }
}

/// What one task measured.
#[derive(Clone, Debug, PartialEq)]
pub struct TaskResult {
    pub task: Task,
    /// μ̄ = I/r.
    pub majorant: f64,
    /// μ̄ ≥ max μ.
    pub bounds: bool,
    /// e^{−I}.
    pub truth: f64,
    pub moments: Moments,
    /// Lookups over all estimates.
    pub lookups: u64,
    /// Estimates stopped by the budget.
    pub budget_hits: u64,
    /// Non-finite estimates (left out of the moments).
    pub nonfinite: u64,
    /// Measured wall time of the task's estimates (ns): not deterministic.
    pub elapsed_ns: f64,
}

impl TaskResult {
    /// Lookups per estimate.
    pub fn lookups_per_estimate(&self) -> Option<f64> {
        let n = self.moments.n + self.nonfinite;
        (n > 0).then(|| self.lookups as f64 / n as f64)
    }

    /// The standard error of the mean.
    pub fn se(&self) -> Option<f64> {
        self.moments
            .variance()
            .map(|v| (v / self.moments.n as f64).sqrt())
    }

    /// variance × lookups per estimate.
    pub fn var_lookups(&self) -> Option<f64> {
        Some(self.moments.variance()? * self.lookups_per_estimate()?)
    }

    /// z = (mean − truth)/SE; ±inf for a biased deterministic estimator,
    /// 0 when it is exact.
    pub fn z(&self) -> Option<f64> {
        let se = self.se()?;
        let d = self.moments.mean - self.truth;
        if se > 0.0 {
            Some(d / se)
        } else if d.abs() <= 1e-14 * self.truth.max(1e-300) {
            Some(0.0)
        } else {
            Some(d.signum() * f64::INFINITY)
        }
    }
}

/// Every task of `spec`, in output order: profile, mode, estimator, then
/// the grid's cells.
pub fn tasks(spec: &CanonicalSpec) -> Vec<Task> {
    let mut out = Vec::new();
    for &profile in &spec.profiles {
        let cells = spec.grid.cells(profile);
        for &mode in &spec.modes {
            for name in &spec.estimators {
                let estimator = transmittance::REGISTRY
                    .iter()
                    .position(|e| e.name == *name)
                    .expect("checked estimator name");
                for &cell in &cells {
                    out.push(Task {
                        profile,
                        cell,
                        estimator,
                        mode,
                    });
                }
            }
        }
    }
    out
}

/// Runs one task with stream `seed`.
pub fn run_task(task: &Task, spec: &CanonicalSpec, seed: u64) -> TaskResult {
    let scaled = task.scaled();
    let mu_bar = scaled.majorant(task.cell.r);
    let majorant = Piece::constant(0.0, 1.0, mu_bar);
    let minorant = Piece::constant(0.0, 1.0, scaled.min());
    let sigma = move |x: f64| scaled.mu(x);
    let problem = Problem {
        a: 0.0,
        b: 1.0,
        sigma: &sigma,
        majorant: &majorant,
        minorant: &minorant,
    };
    let est = (transmittance::REGISTRY[task.estimator].make)();
    let budget = Budget(spec.budget);
    let mut u = Seeded::new(seed);
    let mut moments = Moments::default();
    let (mut lookups, mut hits, mut nonfinite, mut n) = (0u64, 0u64, 0u64, 0u64);
    let start = Instant::now();
    loop {
        let done = match task.mode {
            Mode::OneSample => n >= spec.estimates,
            Mode::EqualCost => lookups >= spec.lookups || n >= MAX_EQUAL_COST_ESTIMATES,
        };
        if done {
            break;
        }
        let e = est.estimate(&problem, &mut u, budget);
        n += 1;
        lookups += e.lookups;
        hits += e.budget_hit as u64;
        if e.value.is_finite() {
            moments.add(e.value);
        } else {
            nonfinite += 1;
        }
    }
    let elapsed_ns = start.elapsed().as_nanos() as f64;
    TaskResult {
        task: *task,
        majorant: mu_bar,
        bounds: scaled.bounds(task.cell.r),
        truth: scaled.truth(),
        moments,
        lookups,
        budget_hits: hits,
        nonfinite,
        elapsed_ns,
    }
}

/// Runs every task of `spec` on `threads` threads; results in task order.
pub fn run(
    spec: &CanonicalSpec,
    master_seed: u64,
    threads: usize,
) -> Result<Vec<TaskResult>, String> {
    use rayon::prelude::*;
    let tasks = tasks(spec);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .build()
        .map_err(|e| e.to_string())?;
    let bar = crate::progress::bar("canonical", tasks.len() as u64, "tasks");
    let results = pool.install(|| {
        tasks
            .par_iter()
            .with_min_len(4)
            .map(|t| {
                let r = run_task(t, spec, cell_seed(master_seed, "canonical", &t.seed_key()));
                bar.inc(1);
                r
            })
            .collect()
    });
    bar.finish_and_clear();
    Ok(results)
}
