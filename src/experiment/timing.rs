//! The timing phase: time per ray measured apart from the data
//! (docs/compare.md, "How time is measured").
//!
//! The data trials are never timed. Every cell instead has a timing
//! stream of its own: [`COST_RAYS`] estimates on seeds from (a fixed
//! timing seed, the scene, the cell's base label), independent of the
//! master seed, whose values are discarded. Two runs of the same code
//! therefore time the same work, whatever their `--seed`.
//!
//! 1. The reference workload (a fixed arithmetic loop that shares no code
//!    with the sampler) is timed once to size its batches.
//! 2. A first pass over every cell's timing stream counts the stream's
//!    work — view-ray samples, density, light and shadow evaluations, a
//!    deterministic function of the code — and times it to size the
//!    cell's batches: [`target_batch_ns`] splits the run's timing budget
//!    over cells × batches (criterion's measurement-time idea), at most
//!    [`MAX_BATCH_NS`] per batch.
//! 3. Pass b times batch b of every cell, so that each cell is timed at
//!    moments spread over the phase. A batch alternates [`SUB_BATCHES`]
//!    times between a share of the reference work and a share of the
//!    cell's rays (its stream in cyclic order), on one thread; each
//!    sub-batch's time per ray divided by its reference's time per unit,
//!    and the median of those over the batch, is the batch's time in
//!    reference units, in which a change of the machine's speed cancels.
//!
//! Times are the thread's CPU time (`CLOCK_THREAD_CPUTIME_ID`), so that
//! moments when other processes hold the core do not count.
//!
//! A test-only switch ([`Spin`], the hidden `run --test-spin METHOD=F`)
//! spins after every timed estimate of one method's cells for F times the
//! estimate's measured cost, without counted work: the slowdown the time
//! check must see and the exact cost check cannot.

use super::plan::{CellPlan, RunPlan};
use super::seed::{cell_seed, trial_seed};
use crate::sampling::{Plan, Seeded, Workspace};

/// Estimates in a cell's timing stream: the work its cost counts and its
/// batches cycle through.
pub const COST_RAYS: u64 = 64;

/// The master seed of every timing stream (never a run's `--seed`).
pub const TIMING_SEED: u64 = 0x7469_6D69_6E67;

/// The longest timing batch (2 ms of CPU time): small experiments spend
/// less than the budget.
pub const MAX_BATCH_NS: f64 = 2e6;

/// The reference work's length as a share of the cell's batch.
pub const REFERENCE_SHARE: f64 = 0.25;

/// Alternations of reference and rays within one batch.
pub const SUB_BATCHES: u64 = 8;

/// The largest pad that shifts a batch's copy of the plan in memory.
const PAD_BYTES: u64 = 1 << 16;

/// The default timing budget of a run, in seconds of CPU time.
pub const DEFAULT_BUDGET_S: f64 = 2.0;

/// The test-only slowdown: after every timed estimate of a cell of
/// `method`, spin for `fraction` of the estimate's cost (measured in the
/// counting pass), doing no counted work.
#[derive(Clone, Debug, PartialEq)]
pub struct Spin {
    /// The method's keyword value (`1`, `2`, `3`).
    pub method: String,
    pub fraction: f64,
}

impl Spin {
    /// Parses `METHOD=FRACTION`, e.g. `1=0.25`.
    pub fn parse(text: &str) -> Result<Spin, String> {
        let (m, f) = text
            .split_once('=')
            .ok_or_else(|| format!("--test-spin {text}: expected METHOD=FRACTION, e.g. 1=0.25"))?;
        let fraction: f64 = f
            .trim()
            .parse()
            .map_err(|_| format!("--test-spin {text}: `{f}` is not a number"))?;
        if !(fraction.is_finite() && fraction > 0.0 && fraction <= 10.0) {
            return Err(format!(
                "--test-spin {text}: the fraction must be in (0, 10], e.g. 0.25"
            ));
        }
        let method = m.trim().to_string();
        if !matches!(method.as_str(), "1" | "2" | "3") {
            return Err(format!(
                "--test-spin {text}: `{m}` is not a method (1, 2 or 3)"
            ));
        }
        Ok(Spin { method, fraction })
    }
}

/// How to time.
#[derive(Clone, Debug, PartialEq)]
pub struct TimingOptions {
    /// CPU seconds the timed batches may take over the whole run (the
    /// reference batches included); 0 times nothing.
    pub budget_s: f64,
    /// Batches per cell.
    pub batches: usize,
    pub threads: usize,
    /// The test-only slowdown, when asked for.
    pub spin: Option<Spin>,
}

/// The work of a cell's timing stream, counted in the first pass: exact
/// and deterministic, the same in every run of the same code.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Cost {
    pub rays: u64,
    pub samples: u64,
    pub density_evals: u64,
    pub light_evals: u64,
    pub shadow_evals: u64,
}

/// One cell's times.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CellTiming {
    /// Rays timed in each batch.
    pub batch_rays: Vec<u64>,
    /// CPU nanoseconds per ray of each batch.
    pub batch_ns_per_ray: Vec<f64>,
    /// CPU nanoseconds per unit of each batch's reference work.
    pub batch_ref_ns: Vec<f64>,
    /// Each batch's time per ray in reference units: the median over its
    /// sub-batches of (ns per ray / ns per reference unit).
    pub batch_ref_per_ray: Vec<f64>,
    /// The work of the timing stream (`None` for cells that did not run).
    pub cost: Option<Cost>,
}

/// What the phase did, for the manifest.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TimingSummary {
    pub budget_s: f64,
    /// The cell batch length aimed at (CPU ns).
    pub target_batch_ns: f64,
    /// Reference units per reference batch.
    pub reference_units: u64,
    /// CPU ns per reference unit, median over every batch of the run.
    pub reference_ns_per_unit: f64,
    /// Wall seconds of the whole phase (counting pass included).
    pub seconds: f64,
    pub spin: Option<Spin>,
}

/// The thread's CPU time in nanoseconds.
pub fn thread_cpu_ns() -> u64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes one timespec through a valid pointer.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    if rc != 0 {
        // No thread clock: fall back to a monotonic one.
        static START: std::sync::OnceLock<std::time::Instant> = std::sync::OnceLock::new();
        return START
            .get_or_init(std::time::Instant::now)
            .elapsed()
            .as_nanos() as u64;
    }
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

/// One unit of the reference workload: a fixed loop of square roots,
/// exponentials, multiplies and adds on a small state, sharing no code
/// with the sampler, so that a change to the sampler never changes it.
#[inline(never)]
pub fn reference_units(units: u64) -> f64 {
    let mut s = std::hint::black_box([0.5f64, 0.25, 0.125, 0.75, 0.6, 0.3, 0.9, 0.1]);
    for _ in 0..units {
        for i in 0..64usize {
            let k = i & 7;
            let x = s[k] * 0.999_999 + 1e-3;
            s[k] = x.sqrt() * 0.5 + (-s[(k + 3) & 7]).exp() * 0.5;
        }
        s = std::hint::black_box(s);
    }
    s.iter().sum()
}

/// The spin of [`Spin`]: `iters` steps of an integer mix, no counted work.
#[inline(never)]
fn spin(iters: u64) -> u64 {
    let mut x = std::hint::black_box(0x9E37_79B9_7F4A_7C15u64);
    for _ in 0..iters {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
    }
    std::hint::black_box(x)
}

/// CPU ns per call of `f(n)`, the median of 5 timings.
fn calibrate(n: u64, f: impl Fn(u64)) -> f64 {
    f(n);
    let mut v: Vec<f64> = (0..5)
        .map(|_| {
            let t = thread_cpu_ns();
            f(n);
            (thread_cpu_ns() - t) as f64 / n as f64
        })
        .collect();
    v.sort_by(f64::total_cmp);
    v[2].max(1e-3)
}

/// The length of a cell's timing batch: the budget over `cells` ×
/// `batches` batches, each followed by its reference batch, at most
/// [`MAX_BATCH_NS`].
pub fn target_batch_ns(budget_s: f64, cells: usize, batches: usize) -> f64 {
    let n = (cells.max(1) * batches.max(1)) as f64 * (1.0 + REFERENCE_SHARE);
    (budget_s * 1e9 / n).min(MAX_BATCH_NS)
}

/// A cell being timed.
struct CellRun<'a> {
    plan: &'a Plan,
    seed: u64,
    ws: Workspace,
    /// Rays per batch.
    rays: u64,
    /// Spin iterations per ray (0 without the test switch).
    spin_iters: u64,
    /// The next ray of the stream.
    next: u64,
    out: CellTiming,
}

impl CellRun<'_> {
    /// The counting pass: the stream's work, and its CPU ns per ray.
    fn count(&mut self) -> (Cost, f64) {
        let mut c = Cost::default();
        let t = thread_cpu_ns();
        for k in 0..COST_RAYS {
            let e = self
                .plan
                .estimate(Seeded::new(trial_seed(self.seed, k)), &mut self.ws);
            let n = e.counters;
            c.rays += 1;
            c.samples += n.samples;
            c.density_evals += n.density_evals;
            c.light_evals += n.light_evals;
            c.shadow_evals += n.shadow_evals;
        }
        let ns = (thread_cpu_ns() - t) as f64 / COST_RAYS as f64;
        (c, ns)
    }

    /// One batch: [`SUB_BATCHES`] alternations of a share of the
    /// reference and a share of the cell's rays, on one thread. The
    /// batch's time in reference units is the median over its
    /// sub-batches of each one's ratio, so that a change of the core's
    /// speed between a reference and the rays after it (the thread moved
    /// to another core, a neighbour started) spoils one sub-batch, not
    /// the batch.
    fn batch(&mut self, reference: u64, pass: u64) {
        // A copy of the plan and a fresh workspace at an address shifted
        // by a pass-dependent pad: where a run's allocations happen to
        // fall (cache sets, 4K aliasing) can change a cell's speed from
        // one process to the next, and moving them every batch turns
        // that between-run difference into spread within the run, which
        // the rank test sees, instead of a shift it takes for a change.
        let pad: Vec<u8> = std::hint::black_box(vec![
            1u8;
            (trial_seed(self.seed, !pass) % PAD_BYTES)
                as usize
        ]);
        let plan = self.plan.clone();
        let mut ws = Workspace::new();
        std::hint::black_box(plan.estimate(Seeded::new(trial_seed(self.seed, 0)), &mut ws));
        let subs = SUB_BATCHES.min(self.rays).max(1);
        let (mut ref_ns, mut ray_ns) = (0u64, 0u64);
        let mut ratios = Vec::with_capacity(subs as usize);
        for j in 0..subs {
            let units = (reference * (j + 1) / subs - reference * j / subs).max(1);
            let rays = self.rays * (j + 1) / subs - self.rays * j / subs;
            let t0 = thread_cpu_ns();
            std::hint::black_box(reference_units(units));
            let t1 = thread_cpu_ns();
            for _ in 0..rays {
                let k = self.next % COST_RAYS;
                self.next += 1;
                std::hint::black_box(plan.estimate(Seeded::new(trial_seed(self.seed, k)), &mut ws));
                if self.spin_iters > 0 {
                    spin(self.spin_iters);
                }
            }
            let t2 = thread_cpu_ns();
            ref_ns += t1 - t0;
            ray_ns += t2 - t1;
            let per_unit = ((t1 - t0) as f64 / units as f64).max(1e-3);
            ratios.push((t2 - t1) as f64 / rays.max(1) as f64 / per_unit);
        }
        ratios.sort_by(f64::total_cmp);
        let m = ratios.len();
        let median = if m % 2 == 1 {
            ratios[m / 2]
        } else {
            0.5 * (ratios[m / 2 - 1] + ratios[m / 2])
        };
        self.out.batch_rays.push(self.rays);
        self.out
            .batch_ns_per_ray
            .push(ray_ns as f64 / self.rays as f64);
        self.out
            .batch_ref_ns
            .push((ref_ns as f64 / reference as f64).max(1e-3));
        self.out.batch_ref_per_ray.push(median);
        drop(pad);
    }
}

/// Times every model cell of `plan` that ran: one [`CellTiming`] per
/// cell, in plan order (empty for rejected and engine cells; with a budget of 0, the cost
/// only).
pub fn run(
    plan: &RunPlan,
    opts: &TimingOptions,
) -> std::io::Result<(Vec<CellTiming>, TimingSummary)> {
    use rayon::prelude::*;
    let start = std::time::Instant::now();
    let mut summary = TimingSummary {
        budget_s: opts.budget_s,
        spin: opts.spin.clone(),
        ..TimingSummary::default()
    };
    let mut runs: Vec<Option<CellRun>> = plan
        .cells
        .iter()
        .map(|cell: &CellPlan| {
            let p = cell.plan()?;
            let cfg = &plan.experiment.configs[cell.config];
            // An engine cell is timed by its own timing renders
            // (docs/engine.md §6), never by the model's stream.
            if cfg.engine.is_some() {
                return None;
            }
            let scene = &plan.experiment.scenes[cell.scene].name;
            Some(CellRun {
                plan: p,
                seed: cell_seed(TIMING_SEED, scene, cfg.seed_label()),
                ws: Workspace::new(),
                rays: 1,
                spin_iters: 0,
                next: 0,
                out: CellTiming::default(),
            })
        })
        .collect();
    let timed = runs.iter().flatten().count();
    let pool = super::runner::pool(opts.threads)?;
    // With a budget of 0 only the cost is counted.
    let timing = opts.budget_s > 0.0 && timed > 0;
    let target = target_batch_ns(opts.budget_s, timed, opts.batches);
    let (ref_unit, spin_iter) = if timing {
        (
            calibrate(64, |n| {
                std::hint::black_box(reference_units(n));
            }),
            calibrate(1 << 14, |n| {
                std::hint::black_box(spin(n));
            }),
        )
    } else {
        (1.0, 1.0)
    };
    let reference = ((REFERENCE_SHARE * target / ref_unit).round() as u64).max(1);
    if timing {
        summary.target_batch_ns = target;
        summary.reference_units = reference;
    }
    pool.install(|| {
        runs.par_iter_mut().flatten().for_each(|r| {
            let (cost, ns) = r.count();
            r.out.cost = Some(cost);
            r.rays = ((target / ns.max(1.0)).round() as u64).max(1);
            if let Some(s) = &opts.spin {
                if r.plan.control().method.to_string() == s.method {
                    r.spin_iters = ((s.fraction * ns / spin_iter).round() as u64).max(1);
                }
            }
        });
        if timing {
            for b in 0..opts.batches as u64 {
                runs.par_iter_mut()
                    .flatten()
                    .for_each(|r| r.batch(reference, b));
            }
        }
    });
    let mut refs: Vec<f64> = runs
        .iter()
        .flatten()
        .flat_map(|r| r.out.batch_ref_ns.iter().copied())
        .collect();
    refs.sort_by(f64::total_cmp);
    summary.reference_ns_per_unit = refs.get(refs.len() / 2).copied().unwrap_or(0.0);
    summary.seconds = start.elapsed().as_secs_f64();
    let out = runs
        .into_iter()
        .map(|r| r.map(|r| r.out).unwrap_or_default())
        .collect();
    Ok((out, summary))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spin_switch_parses_and_refuses_bad_values() {
        assert_eq!(
            Spin::parse("1=0.25").unwrap(),
            Spin {
                method: "1".into(),
                fraction: 0.25
            }
        );
        for bad in ["1", "4=0.25", "1=x", "1=0", "1=-1", "2=inf"] {
            assert!(Spin::parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn the_budget_is_split_over_cells_and_batches_with_a_cap() {
        // 120 cells × 10 batches × 1.25 in 2 s: 1.33 ms per batch.
        let t = target_batch_ns(2.0, 120, 10);
        assert!((t - 2e9 / 1500.0).abs() < 1e-6, "{t}");
        // A 4-cell experiment is capped at MAX_BATCH_NS.
        assert_eq!(target_batch_ns(2.0, 4, 10), MAX_BATCH_NS);
    }

    #[test]
    fn the_thread_clock_counts_work_not_sleep() {
        let t = thread_cpu_ns();
        std::thread::sleep(std::time::Duration::from_millis(30));
        let slept = thread_cpu_ns() - t;
        assert!(slept < 10_000_000, "sleeping 30 ms cost {slept} ns of CPU");
        let t = thread_cpu_ns();
        std::hint::black_box(reference_units(20_000));
        assert!(thread_cpu_ns() > t);
    }
}
