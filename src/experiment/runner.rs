//! The runner: trials of every cell, in parallel over cells with rayon,
//! each cell's trials in trial order on one thread, so results never
//! depend on the thread count or scheduling.
//!
//! Memory is bounded by the cells, never by the trials: a cell's trials
//! run in pieces of at most [`PIECE`] estimates, and the worker that ran a
//! piece formats its per-trial rows at once. A chunk of cells keeps those
//! rows in memory while they total at most [`BUFFER_ROWS`]; beyond that
//! each cell appends them to a spill file of its own beside the outputs.
//! When the chunk is done its rows go to the sink in (cell, trial) order,
//! read back from the spill files through a bounded buffer, and only the
//! compact per-cell accumulators stay.
//! The data trials are never timed: time per ray is measured apart, on
//! estimates of their own ([`super::timing`]), so that the data cannot
//! depend on the machine. A cell's trials run in `batches` parts (the
//! experiment's `batches`), part b of every cell of a chunk before part
//! b+1 of any.
//!
//! Cells with a stop rule also score their stop events for coverage.csv
//! (`crate::coverage`): each estimate's few `StopEvent`s are copied into a
//! reusable per-piece buffer and scored in trial order.

use super::plan::{CellPlan, RunPlan};
use super::seed::trial_seed;
use crate::coverage::{CellTruth, CoverageAccumulator};
use crate::sampling::{Estimate, Seeded, StopEvent, Workspace};
use crate::stats::CellAccumulator;
use std::path::{Path, PathBuf};

/// One trial's row for trial-errors.csv (and trials.csv with `--raw`).
#[derive(Clone, Debug, PartialEq)]
pub struct TrialRow {
    pub trial: u64,
    pub seed: u64,
    pub estimate: Estimate,
    pub sq_err: [f64; 3],
    /// The estimate was given ([`CellInputs::given`]: an engine's pixel),
    /// not computed: it has no seed and no per-trial counts.
    pub given: bool,
}

/// What one cell's trials produced.
#[derive(Clone, Debug, Default)]
pub struct CellResult {
    pub acc: CellAccumulator,
    /// An engine cell's render, beside its trials (the driver fills it).
    pub external: Option<super::external::ExternalInfo>,
    /// Its times, measured apart from the trials ([`super::timing`]);
    /// the driver fills them after the trials.
    pub timing: super::timing::CellTiming,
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
    /// Appends buffers from [`TrialSink::format`], the k-th to output
    /// file k (an empty buffer appends nothing). Called in (cell, trial)
    /// order, a cell's rows possibly in several calls.
    fn write(&mut self, formatted: Vec<Vec<u8>>) -> std::io::Result<()>;
    /// Where rows that do not fit in memory wait for their turn (a
    /// directory on the outputs' file system); `None` keeps them in
    /// memory.
    fn spill_dir(&self) -> Option<&std::path::Path> {
        None
    }
}

/// Options of a run.
#[derive(Clone, Copy, Debug)]
pub struct RunOptions {
    pub threads: usize,
    /// Show a progress bar (only on a terminal, when the binary enabled
    /// bars: [`crate::progress`]).
    pub progress: bool,
}

/// Everything a cell needs besides its plan.
pub struct CellInputs {
    /// The truth per channel.
    pub truth: [f64; 3],
    /// The per-interval truths of the stop events, for cells with a stop
    /// rule.
    pub coverage: Option<CellTruth>,
    /// The cell's trials, already made outside the model (an engine's
    /// pixels, [`super::external`]): the runner records them in order
    /// instead of estimating; their count replaces the experiment's
    /// trials.
    pub given: Option<std::sync::Arc<Vec<Estimate>>>,
}

/// Trial rows a chunk of cells keeps in memory (a few MB of formatted
/// text); a chunk with more spills them to disk (see [`run`]).
pub const BUFFER_ROWS: usize = 1 << 16;

/// Estimates a cell runs between two formatting steps: the most estimates
/// and rows held at once per running cell.
pub const PIECE: u64 = 4096;

/// Bytes read back from a spill file at a time.
const SPILL_READ: usize = 1 << 20;

/// One cell's trials in progress: its batches run one pass at a time
/// ([`run_in`]), its state carried from pass to pass.
struct CellRun<'a> {
    cell: &'a CellPlan,
    inputs: CellInputs,
    result: CellResult,
    rows: Rows,
    ws: Workspace,
}

/// Where a cell's formatted rows wait until the chunk hands them to the
/// sink.
enum Rows {
    /// In memory, one buffer per output file.
    Memory(Vec<Vec<u8>>),
    /// In spill files, one per output file, named from this stem.
    Spill { stem: PathBuf, files: usize },
}

impl Rows {
    fn spill_path(stem: &Path, k: usize) -> PathBuf {
        let mut name = stem.as_os_str().to_owned();
        name.push(format!(".{k}.tmp"));
        PathBuf::from(name)
    }

    /// Keeps one piece's formatted rows.
    fn keep(&mut self, formatted: Vec<Vec<u8>>) -> std::io::Result<()> {
        match self {
            Rows::Memory(bufs) => {
                if bufs.len() < formatted.len() {
                    bufs.resize(formatted.len(), Vec::new());
                }
                for (buf, part) in bufs.iter_mut().zip(formatted) {
                    buf.extend_from_slice(&part);
                }
            }
            Rows::Spill { stem, files } => {
                use std::io::Write;
                *files = (*files).max(formatted.len());
                for (k, part) in formatted.iter().enumerate() {
                    if part.is_empty() {
                        continue;
                    }
                    std::fs::OpenOptions::new()
                        .create(true)
                        .append(true)
                        .open(Self::spill_path(stem, k))?
                        .write_all(part)?;
                }
            }
        }
        Ok(())
    }

    /// Hands the rows to `sink`, through a bounded buffer when spilled,
    /// and removes the spill files.
    fn drain(self, sink: &mut dyn TrialSink) -> std::io::Result<()> {
        match self {
            Rows::Memory(bufs) => sink.write(bufs),
            Rows::Spill { stem, files } => {
                use std::io::Read;
                for k in 0..files {
                    let path = Self::spill_path(&stem, k);
                    let mut f = match std::fs::File::open(&path) {
                        Ok(f) => f,
                        Err(e) if e.kind() == std::io::ErrorKind::NotFound => continue,
                        Err(e) => return Err(e),
                    };
                    loop {
                        let mut block = Vec::with_capacity(SPILL_READ);
                        (&mut f).take(SPILL_READ as u64).read_to_end(&mut block)?;
                        if block.is_empty() {
                            break;
                        }
                        let mut parts = vec![Vec::new(); k + 1];
                        parts[k] = block;
                        sink.write(parts)?;
                    }
                    std::fs::remove_file(&path)?;
                }
                Ok(())
            }
        }
    }
}

impl<'a> CellRun<'a> {
    fn new(cell: &'a CellPlan, inputs: CellInputs, rows: Rows) -> Self {
        let result = CellResult {
            coverage: inputs.coverage.as_ref().map(CellTruth::accumulator),
            ..CellResult::default()
        };
        CellRun {
            cell,
            inputs,
            result,
            rows,
            ws: Workspace::new(),
        }
    }

    /// Runs part `b` of `batches` over `trials` trials, in pieces of at
    /// most [`PIECE`]: each piece's estimates, then scored in trial order
    /// and formatted by `sink`. Returns the trials run.
    fn batch(
        &mut self,
        b: u64,
        batches: u64,
        trials: u64,
        sink: &dyn TrialSink,
    ) -> std::io::Result<u64> {
        let Some(p) = self.cell.plan() else {
            return Ok(0);
        };
        let seed = self.cell.seed;
        let given = self.inputs.given.clone();
        let trials = given.as_ref().map_or(trials, |g| g.len() as u64);
        let scoring = self.result.coverage.is_some() && given.is_none();
        let lo = trials * b / batches;
        let hi = trials * (b + 1) / batches;
        // Buffers of one piece, dropped with the batch: only the cells
        // running at the moment hold any.
        let mut estimates: Vec<Estimate> = Vec::with_capacity((hi - lo).min(PIECE) as usize);
        let mut events: Vec<StopEvent> = Vec::new();
        let mut rows: Vec<TrialRow> = Vec::with_capacity((hi - lo).min(PIECE) as usize);
        let mut t0 = lo;
        while t0 < hi {
            let t1 = hi.min(t0 + PIECE);
            estimates.clear();
            events.clear();
            for t in t0..t1 {
                if let Some(g) = &given {
                    estimates.push(g[t as usize]);
                    continue;
                }
                estimates.push(p.estimate(Seeded::new(trial_seed(seed, t)), &mut self.ws));
                if scoring {
                    events.extend_from_slice(self.ws.stop_events());
                }
            }
            rows.clear();
            let mut next = 0;
            for (k, e) in estimates.iter().enumerate() {
                let t = t0 + k as u64;
                let sq_err = self.result.acc.add(e, self.inputs.truth);
                if let (Some(acc), Some(truth)) =
                    (self.result.coverage.as_mut(), self.inputs.coverage.as_ref())
                {
                    let m = e.counters.stop_events as usize;
                    for ev in &events[next..next + m] {
                        truth.score(ev, acc);
                    }
                    next += m;
                }
                rows.push(TrialRow {
                    trial: t,
                    seed: if given.is_some() {
                        0
                    } else {
                        trial_seed(seed, t)
                    },
                    estimate: *e,
                    sq_err,
                    given: given.is_some(),
                });
            }
            self.rows.keep(sink.format(self.cell, &rows))?;
            t0 = t1;
        }
        Ok(hi - lo)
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
    let bar = if opts.progress {
        crate::progress::bar("trials", total_trials, "trials")
    } else {
        indicatif::ProgressBar::hidden()
    };
    // A chunk keeps its rows in memory when they fit in BUFFER_ROWS and
    // spills them otherwise, so memory stays bounded whatever the trials,
    // while the chunk barriers, where a thread may idle behind the slowest
    // cell, stay few.
    let chunk = (BUFFER_ROWS / plan.experiment.trials.max(1)).max(32 * opts.threads.max(1));
    let mut results = Vec::with_capacity(plan.cells.len());
    let trials = plan.experiment.trials as u64;
    let batches = (plan.experiment.batches as u64).min(trials).max(1);
    for (c, cells) in plan.cells.chunks(chunk).enumerate() {
        let spill = sink
            .spill_dir()
            .filter(|_| cells.len() as u64 * trials > BUFFER_ROWS as u64)
            .map(Path::to_path_buf);
        let formatter: &dyn TrialSink = &*sink;
        let done: std::io::Result<Vec<CellRun>> = pool.install(|| {
            let mut runs: Vec<CellRun> = cells
                .par_iter()
                .enumerate()
                .map(|(k, cell)| {
                    let rows = match &spill {
                        None => Rows::Memory(Vec::new()),
                        Some(dir) => Rows::Spill {
                            stem: dir.join(format!(".spill-{}", c * chunk + k)),
                            files: 0,
                        },
                    };
                    CellRun::new(cell, inputs(cell), rows)
                })
                .collect();
            // Pass b runs part b of every cell.
            for b in 0..batches {
                runs.par_iter_mut().try_for_each(|r| {
                    let n = r.batch(b, batches, trials, formatter)?;
                    bar.inc(n);
                    Ok::<(), std::io::Error>(())
                })?;
            }
            Ok(runs)
        });
        for r in done? {
            r.rows.drain(sink)?;
            results.push(r.result);
        }
    }
    bar.finish_and_clear();
    Ok(results)
}
