//! The runner: trials of every cell, in parallel over cells with rayon,
//! each cell's trials in trial order on one thread, so results never
//! depend on the thread count or scheduling.
//!
//! Cells are processed in chunks; each finished chunk hands its per-trial
//! rows to the sink in (cell, trial) order and keeps only the compact
//! per-cell accumulators, so memory is bounded by cells, not trials.
//! Times are measured over batches of trials (at least the experiment's
//! `batches`, 10 by default) around the estimates alone.
//!
//! Cells with a stop rule also score their stop events for coverage.csv
//! (`crate::coverage`). Inside the timed loop the only extra work is
//! copying each estimate's few `StopEvent`s into a reusable per-batch
//! buffer; they are scored after the batch's clock stops.

use super::plan::{CellPlan, RunPlan};
use super::seed::trial_seed;
use crate::coverage::{CellTruth, CoverageAccumulator};
use crate::sampling::{Estimate, Seeded, StopEvent, Workspace};
use crate::stats::CellAccumulator;
use std::time::Instant;

/// One trial's row for trial-errors.csv (and trials.csv with `--raw`).
#[derive(Clone, Debug, PartialEq)]
pub struct TrialRow {
    pub trial: u64,
    pub seed: u64,
    pub estimate: Estimate,
    pub sq_err: [f64; 3],
}

/// What one cell's trials produced.
#[derive(Clone, Debug, Default)]
pub struct CellResult {
    pub acc: CellAccumulator,
    /// Nanoseconds per ray of each timing batch.
    pub batch_ns_per_ray: Vec<f64>,
    /// Trials per batch.
    pub batch_trials: Vec<u64>,
    /// Coverage of the stop rule, for cells that have one.
    pub coverage: Option<CoverageAccumulator>,
}

/// Receives per-trial rows, in (cell, trial) order.
pub trait TrialSink {
    /// The rows of one cell, in trial order.
    fn cell(&mut self, cell: &CellPlan, rows: &[TrialRow]) -> std::io::Result<()>;
}

/// Options of a run.
#[derive(Clone, Copy, Debug)]
pub struct RunOptions {
    pub threads: usize,
    /// Show a progress bar (only on a terminal).
    pub progress: bool,
}

/// Everything a cell needs besides its plan.
pub struct CellInputs {
    /// The truth per channel.
    pub truth: [f64; 3],
    /// The per-interval truths of the stop events, for cells with a stop
    /// rule.
    pub coverage: Option<CellTruth>,
}

/// Untimed estimates before a cell's first timing batch.
const WARM_UP: u64 = 4;

/// Runs the trials of one cell.
fn run_cell(plan: &RunPlan, cell: &CellPlan, inputs: &CellInputs) -> (CellResult, Vec<TrialRow>) {
    let mut result = CellResult::default();
    let mut rows = Vec::new();
    let Some(p) = cell.plan() else {
        return (result, rows);
    };
    let trials = plan.experiment.trials as u64;
    let batches = (plan.experiment.batches as u64).min(trials).max(1);
    let mut ws = Workspace::new();
    let mut estimates: Vec<Estimate> = Vec::new();
    let mut events: Vec<StopEvent> = Vec::new();
    result.coverage = inputs.coverage.as_ref().map(CellTruth::accumulator);
    let scoring = result.coverage.is_some();
    // Warm caches and the workspace before timing; these estimates use
    // their own seeds and are discarded, so the data do not depend on them.
    for k in 0..WARM_UP.min(trials) {
        p.estimate(Seeded::new(trial_seed(!cell.seed, k)), &mut ws);
    }
    rows.reserve(trials as usize);
    for b in 0..batches {
        let lo = trials * b / batches;
        let hi = trials * (b + 1) / batches;
        estimates.clear();
        events.clear();
        let start = Instant::now();
        for t in lo..hi {
            estimates.push(p.estimate(Seeded::new(trial_seed(cell.seed, t)), &mut ws));
            if scoring {
                events.extend_from_slice(ws.stop_events());
            }
        }
        let ns = start.elapsed().as_nanos() as f64;
        result.batch_ns_per_ray.push(ns / (hi - lo) as f64);
        result.batch_trials.push(hi - lo);
        let mut next = 0;
        for (k, e) in estimates.iter().enumerate() {
            let t = lo + k as u64;
            let sq_err = result.acc.add(e, inputs.truth);
            if let (Some(acc), Some(truth)) = (result.coverage.as_mut(), inputs.coverage.as_ref()) {
                let m = e.counters.stop_events as usize;
                for ev in &events[next..next + m] {
                    truth.score(ev, acc);
                }
                next += m;
            }
            rows.push(TrialRow {
                trial: t,
                seed: trial_seed(cell.seed, t),
                estimate: *e,
                sq_err,
            });
        }
    }
    (result, rows)
}

/// Runs every cell of `plan`. `inputs(cell)` gives a cell's truths;
/// `sink` receives the per-trial rows in (cell, trial) order.
pub fn run(
    plan: &RunPlan,
    inputs: &(dyn Fn(&CellPlan) -> CellInputs + Sync),
    opts: RunOptions,
    sink: &mut dyn TrialSink,
) -> std::io::Result<Vec<CellResult>> {
    use rayon::prelude::*;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads.max(1))
        .build()
        .map_err(std::io::Error::other)?;
    let total_trials = plan.cells.iter().filter(|c| c.plan().is_some()).count() as u64
        * plan.experiment.trials as u64;
    let bar = if opts.progress && std::io::IsTerminal::is_terminal(&std::io::stderr()) {
        let b = indicatif::ProgressBar::new(total_trials);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{elapsed_precise} [{bar:40}] {pos}/{len} trials {msg}",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b
    } else {
        indicatif::ProgressBar::hidden()
    };
    let chunk = (32 * opts.threads.max(1)).max(256);
    let mut results = Vec::with_capacity(plan.cells.len());
    for cells in plan.cells.chunks(chunk) {
        let done: Vec<(CellResult, Vec<TrialRow>)> = pool.install(|| {
            cells
                .par_iter()
                .map(|cell| {
                    let r = run_cell(plan, cell, &inputs(cell));
                    bar.inc(r.1.len() as u64);
                    r
                })
                .collect()
        });
        for (cell, (result, rows)) in cells.iter().zip(done) {
            sink.cell(cell, &rows)?;
            results.push(result);
        }
    }
    bar.finish_and_clear();
    Ok(results)
}
