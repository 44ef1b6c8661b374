//! The runner: trials of every cell, in parallel over cells with rayon,
//! each cell's trials in trial order on one thread, so results never
//! depend on the thread count or scheduling.
//!
//! Cells are processed in chunks of about half a million trial rows; the
//! worker that ran a cell formats its per-trial rows, and each finished
//! chunk hands them to the sink in (cell, trial) order, keeping only the
//! compact per-cell accumulators, so memory is bounded by the chunk, not
//! by the run.
//! Times are measured over batches of trials (the experiment's `batches`,
//! 10 by default) around the estimates alone. Batch b of every cell of a
//! chunk runs before batch b+1 of any, so that each cell is timed at
//! moments spread over the run rather than in one burst.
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
///
/// It works in two steps so that the costly one scales with the threads:
/// [`TrialSink::format`] turns a cell's rows into bytes on the worker that
/// ran the cell, after its clock has stopped; [`TrialSink::write`] appends
/// those bytes to the files, serially and in cell order.
pub trait TrialSink: Sync {
    /// The rows of one cell, in trial order, as one byte buffer per output
    /// file.
    fn format(&self, cell: &CellPlan, rows: &[TrialRow]) -> Vec<Vec<u8>>;
    /// Appends one cell's buffers from [`TrialSink::format`].
    fn write(&mut self, formatted: Vec<Vec<u8>>) -> std::io::Result<()>;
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

/// Trial rows per chunk of cells (see [`run`]).
const CHUNK_ROWS: usize = 1 << 19;

/// Untimed estimates before each timing batch of a cell, with their own
/// seeds: the batch starts with warm caches although other cells ran since
/// the cell's previous batch.
const WARM_UP: u64 = 1;

/// One cell's trials in progress: its batches run one pass at a time
/// ([`run_in`]), its state carried from pass to pass.
struct CellRun<'a> {
    cell: &'a CellPlan,
    inputs: CellInputs,
    result: CellResult,
    rows: Vec<TrialRow>,
    ws: Workspace,
    estimates: Vec<Estimate>,
    events: Vec<StopEvent>,
}

impl<'a> CellRun<'a> {
    fn new(cell: &'a CellPlan, inputs: CellInputs, trials: u64) -> Self {
        let result = CellResult {
            coverage: inputs.coverage.as_ref().map(CellTruth::accumulator),
            ..CellResult::default()
        };
        CellRun {
            cell,
            inputs,
            result,
            rows: Vec::with_capacity(if cell.plan().is_some() {
                trials as usize
            } else {
                0
            }),
            ws: Workspace::new(),
            estimates: Vec::new(),
            events: Vec::new(),
        }
    }

    /// Runs batch `b` of `batches` over `trials` trials: its estimates
    /// timed, then scored in trial order. Returns the trials run.
    fn batch(&mut self, b: u64, batches: u64, trials: u64) -> u64 {
        let Some(p) = self.cell.plan() else {
            return 0;
        };
        let seed = self.cell.seed;
        let scoring = self.result.coverage.is_some();
        // The warm-up estimates use seeds of their own and are discarded,
        // so the data do not depend on them.
        for k in 0..WARM_UP {
            p.estimate(
                Seeded::new(trial_seed(!seed, b * WARM_UP + k)),
                &mut self.ws,
            );
        }
        let lo = trials * b / batches;
        let hi = trials * (b + 1) / batches;
        self.estimates.clear();
        self.events.clear();
        let start = Instant::now();
        for t in lo..hi {
            self.estimates
                .push(p.estimate(Seeded::new(trial_seed(seed, t)), &mut self.ws));
            if scoring {
                self.events.extend_from_slice(self.ws.stop_events());
            }
        }
        let ns = start.elapsed().as_nanos() as f64;
        self.result.batch_ns_per_ray.push(ns / (hi - lo) as f64);
        self.result.batch_trials.push(hi - lo);
        let mut next = 0;
        for (k, e) in self.estimates.iter().enumerate() {
            let t = lo + k as u64;
            let sq_err = self.result.acc.add(e, self.inputs.truth);
            if let (Some(acc), Some(truth)) =
                (self.result.coverage.as_mut(), self.inputs.coverage.as_ref())
            {
                let m = e.counters.stop_events as usize;
                for ev in &self.events[next..next + m] {
                    truth.score(ev, acc);
                }
                next += m;
            }
            self.rows.push(TrialRow {
                trial: t,
                seed: trial_seed(seed, t),
                estimate: *e,
                sq_err,
            });
        }
        hi - lo
    }
}

/// Runs every cell of `plan`. `inputs(cell)` gives a cell's truths;
/// `sink` receives the per-trial rows in (cell, trial) order.
pub fn run(
    plan: &RunPlan,
    inputs: &(dyn Fn(&CellPlan) -> CellInputs + Sync),
    opts: RunOptions,
    sink: &mut dyn TrialSink,
) -> std::io::Result<Vec<CellResult>> {
    run_in(&pool(opts.threads)?, plan, inputs, opts, sink)
}

/// A pool of `threads` workers (at least one) for [`run_in`].
pub fn pool(threads: usize) -> std::io::Result<rayon::ThreadPool> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .build()
        .map_err(std::io::Error::other)
}

/// [`run`] on an existing pool (`opts.threads` then only sizes chunks).
pub fn run_in(
    pool: &rayon::ThreadPool,
    plan: &RunPlan,
    inputs: &(dyn Fn(&CellPlan) -> CellInputs + Sync),
    opts: RunOptions,
    sink: &mut dyn TrialSink,
) -> std::io::Result<Vec<CellResult>> {
    use rayon::prelude::*;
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
    // A chunk holds about CHUNK_ROWS trial rows (a few tens of MB of
    // formatted text), so memory stays bounded while the chunk barriers,
    // where a thread may idle behind the slowest cell, stay few.
    let chunk = (CHUNK_ROWS / plan.experiment.trials.max(1)).max(32 * opts.threads.max(1));
    let mut results = Vec::with_capacity(plan.cells.len());
    let trials = plan.experiment.trials as u64;
    let batches = (plan.experiment.batches as u64).min(trials).max(1);
    for cells in plan.cells.chunks(chunk) {
        let formatter: &dyn TrialSink = &*sink;
        let done: Vec<(CellResult, Vec<Vec<u8>>)> = pool.install(|| {
            let mut runs: Vec<CellRun> = cells
                .par_iter()
                .map(|cell| CellRun::new(cell, inputs(cell), trials))
                .collect();
            // Pass b runs batch b of every cell, so a cell's batches are
            // timed at `batches` moments spread over the chunk: a change in
            // the machine's speed during the run lands in the spread of
            // each cell's batches, where the timing comparison sees it as
            // noise, instead of shifting all of one cell's batches at once.
            for b in 0..batches {
                runs.par_iter_mut().for_each(|r| {
                    let n = r.batch(b, batches, trials);
                    bar.inc(n);
                });
            }
            runs.into_par_iter()
                .map(|r| {
                    let formatted = formatter.format(r.cell, &r.rows);
                    (r.result, formatted)
                })
                .collect()
        });
        for (result, formatted) in done {
            sink.write(formatted)?;
            results.push(result);
        }
    }
    bar.finish_and_clear();
    Ok(results)
}
