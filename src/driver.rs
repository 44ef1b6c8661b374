//! The main job: an experiment run end to end, in one direction —
//! plan → references → trials → summaries → files → report — into a
//! staging directory that replaces the results directory in one rename.

use crate::experiment::runner::{self, CellInputs, CellResult, RunOptions};
use crate::experiment::timing;
use crate::experiment::truth::{physics_key, Truth};
use crate::experiment::{CellPlan, Experiment, RunPlan, Shard};
use crate::report::layout::{self, RunLayout};
use crate::report::manifest::{self, Manifest, Phases};
use crate::report::outputs::{self, RunKind};
use crate::report::tables;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Computes the truth of a scene under a configuration's switches.
pub trait TruthProvider: Sync {
    /// The reference of `scene` under the physics of `switches`.
    fn truth(
        &self,
        scene: &crate::scene::Scene,
        switches: &crate::sampling::Switches,
    ) -> Result<Truth, String>;
}

/// How to run.
#[derive(Clone, Debug)]
pub struct DriverOptions {
    pub threads: usize,
    pub out: PathBuf,
    pub raw: bool,
    pub progress: bool,
    pub shard: Option<Shard>,
    /// The command-line overrides already applied to the experiment,
    /// flag → value, for the manifest ([`crate::experiment::Overrides`]).
    pub overrides: BTreeMap<String, String>,
    /// The other command-line options, flag → value, for the manifest.
    pub run_options: BTreeMap<String, String>,
    /// `--timing-budget`: replaces the experiment's `timing_budget`.
    pub timing_budget: Option<f64>,
    /// The hidden, test-only `--test-spin` slowdown.
    pub test_spin: Option<crate::experiment::timing::Spin>,
}

/// What a run left behind.
#[derive(Clone, Debug)]
pub struct Outcome {
    pub dir: PathBuf,
    pub manifest: Manifest,
    pub rows: usize,
    pub rejected: usize,
    /// The report's headline figures, from the files written (the run's
    /// summary on stdout is made from them, [`crate::report::recap`]).
    pub headline: crate::report::headline::Headline,
}

/// A failure of the run itself (not of its input).
#[derive(Debug, thiserror::Error)]
pub enum DriverError {
    /// The output directory cannot be created or written at the start:
    /// bad input (exit 2), and nothing was written.
    #[error("cannot write results to {} (choose another --out)", path.display())]
    Unwritable {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("cannot write results to {}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("reference of scene {scene}: {message}")]
    Reference { scene: String, message: String },
    #[error("study: {message}")]
    Study { message: String },
    /// An engine configuration names a binary that is absent or not
    /// POV-Ray: bad input (exit 2), found before anything is written.
    #[error("engine binary")]
    Engine(#[source] crate::input::InputError),
    /// An engine's render failed (a runtime failure).
    #[error("engine cell {cell}: {message}")]
    Render { cell: String, message: String },
    /// The report of the files just written could not be made (a defect:
    /// the run's own files must read back).
    #[error("writing the report: {0}")]
    Report(String),
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> DriverError + '_ {
    move |source| DriverError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// The default number of worker threads: the machine's parallelism.
pub fn default_threads() -> usize {
    std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
}

/// Runs `experiment` and writes its results directory.
pub fn run(
    experiment: Experiment,
    truths: &dyn TruthProvider,
    opts: &DriverOptions,
) -> Result<Outcome, DriverError> {
    let start = Instant::now();
    let start_unix = manifest::now_unix();
    let mut phases = Phases::default();

    let t = Instant::now();
    // Over the whole experiment, so that every shard records the same.
    let warnings = crate::experiment::warnings::of_experiment(&experiment);
    for w in &warnings {
        eprintln!("warning: {w}");
    }
    let mut plan = RunPlan::new(experiment, opts.shard);
    phases.plan = t.elapsed().as_secs_f64();

    // Engine cells: their data renders, before anything is written; a
    // cell POV-Ray cannot render becomes a rejected row with the reason.
    let t = Instant::now();
    let engines = engine_phase(&mut plan, opts)?;
    phases.engine = t.elapsed().as_secs_f64();

    // References: one per (scene, physics), for the cells that will run.
    let t = Instant::now();
    let mut keys: BTreeMap<(usize, String), Truth> = BTreeMap::new();
    let mut order: Vec<(usize, String)> = Vec::new();
    let bar = if opts.progress {
        crate::progress::bar("references", plan.cells.len() as u64, "cells")
    } else {
        indicatif::ProgressBar::hidden()
    };
    for cell in &plan.cells {
        bar.inc(1);
        if cell.plan().is_none() {
            continue;
        }
        let sw = plan.switches(cell);
        let key = (cell.scene, physics_key(&sw));
        if keys.contains_key(&key) {
            continue;
        }
        let scene = &plan.experiment.scenes[cell.scene];
        let truth = truths
            .truth(scene, &sw)
            .map_err(|message| DriverError::Reference {
                scene: scene.name.clone(),
                message,
            })?;
        order.push(key.clone());
        keys.insert(key, truth);
    }
    bar.finish_and_clear();
    phases.references = t.elapsed().as_secs_f64();
    let truth_of = |cell: &CellPlan| -> Option<Truth> {
        cell.plan()?;
        keys.get(&(cell.scene, physics_key(&plan.switches(cell))))
            .cloned()
    };

    let layout = RunLayout::new(&opts.out);
    layout.prepare().map_err(|source| DriverError::Unwritable {
        path: layout.target.clone(),
        source,
    })?;
    // Which of the registry's files this run writes.
    let kind = RunKind {
        study: false,
        canonical: false,
        raw: opts.raw,
        stop_rule: plan.columns.stop_rule,
        stability: !plan.experiment.stability.is_empty(),
    };
    let mut records = engines.records.clone();
    let result = (|| -> Result<(Vec<CellResult>, f64, f64, timing::TimingSummary), DriverError> {
        let t = Instant::now();
        let raw = outputs::TRIALS.written.applies(&kind);
        let mut sink = tables::TrialFiles::create(&layout.staging, &plan.columns, raw)
            .map_err(io_err(&layout.staging))?;
        // Per-interval truths of the stop events: once per cell, in the
        // parallel phase, outside the timed batches.
        let moments = crate::reference::Settings::default();
        let inputs = |cell: &CellPlan| CellInputs {
            truth: truth_of(cell).map(|t| t.rgb).unwrap_or([f64::NAN; 3]),
            given: engines
                .data
                .get(&cell.index)
                .map(|d| std::sync::Arc::new(d.estimates.clone())),
            // An engine's pixels carry no stop events.
            coverage: cell
                .plan()
                .filter(|_| !engines.data.contains_key(&cell.index))
                .and_then(|p| {
                    crate::coverage::CellTruth::for_cell(
                        &plan.experiment.scenes[cell.scene],
                        p,
                        &moments,
                    )
                }),
        };
        let results = runner::run(
            &plan,
            &inputs,
            RunOptions {
                threads: opts.threads,
                progress: opts.progress,
            },
            &mut sink,
        )
        .map_err(io_err(&layout.staging))?;
        sink.finish().map_err(io_err(&layout.staging))?;
        let trials_s = t.elapsed().as_secs_f64();

        // Time, apart from the data: estimates of their own, discarded.
        let (times, timing_summary) = timing::run(
            &plan,
            &timing::TimingOptions {
                budget_s: opts.timing_budget.unwrap_or(plan.experiment.timing_budget),
                batches: plan.experiment.batches,
                threads: opts.threads,
                spin: opts.test_spin.clone(),
            },
        )
        .map_err(io_err(&layout.staging))?;
        let mut results = results;
        for (r, t) in results.iter_mut().zip(times) {
            r.timing = t;
        }
        // Engine cells: their render beside the trials, and, apart, their
        // timing renders (values discarded), one at a time.
        let budget = opts.timing_budget.unwrap_or(plan.experiment.timing_budget);
        let t_engine = Instant::now();
        for (cell, r) in plan.cells.iter().zip(results.iter_mut()) {
            let Some(d) = engines.data.get(&cell.index) else {
                continue;
            };
            let mut info = d.info.clone();
            if budget > 0.0 {
                let binary = &engines.binary_of[&cell.index];
                let t = crate::engine::cells::timing(
                    binary,
                    &d.scene_file,
                    d.estimates.len(),
                    d.trace,
                    d.harness,
                )
                .map_err(|e| DriverError::Render {
                    cell: cell.id.clone(),
                    message: e.to_string(),
                })?;
                info.timing = Some(t);
            }
            r.external = Some(info);
        }
        let engine_timing_s = t_engine.elapsed().as_secs_f64();
        for (cell, r) in plan.cells.iter().zip(&results) {
            let Some(t) = r.external.as_ref().and_then(|x| x.timing.as_ref()) else {
                continue;
            };
            let given = &plan.experiment.configs[cell.config]
                .engine
                .as_ref()
                .expect("an engine cell")
                .binary;
            if let Some(rec) = records.iter_mut().find(|e| &e.given == given) {
                *rec.timing_trace_seconds.get_or_insert(0.0) += t.trace_s[0] + t.trace_s[1];
                *rec.harness_seconds.get_or_insert(0.0) += t.harness_s;
            }
        }
        let timing_summary = timing::TimingSummary {
            seconds: timing_summary.seconds + engine_timing_s,
            ..timing_summary
        };

        let t = Instant::now();
        let p = layout.staged(layout::SUMMARY);
        tables::write_summary(&p, &plan, &results, &truth_of).map_err(io_err(&p))?;
        if outputs::COVERAGE.written.applies(&kind) {
            let p = layout.staged(layout::COVERAGE);
            tables::write_coverage(&p, &plan, &results).map_err(io_err(&p))?;
        }
        let p = layout.staged(layout::TIMING);
        tables::write_timing(&p, &plan, &results, &truth_of).map_err(io_err(&p))?;
        let rows: Vec<(String, String, Truth)> = order
            .iter()
            .map(|k| {
                (
                    plan.experiment.scenes[k.0].name.clone(),
                    k.1.clone(),
                    keys[k].clone(),
                )
            })
            .collect();
        let p = layout.staged(layout::REFERENCES);
        tables::write_references(&p, &rows, &plan.columns).map_err(io_err(&p))?;
        if outputs::STABILITY.written.applies(&kind) {
            let p = layout.staged(layout::STABILITY);
            crate::report::stability::write(&p, &plan, &results, &truth_of).map_err(io_err(&p))?;
        }
        Ok((results, trials_s, t.elapsed().as_secs_f64(), timing_summary))
    })();
    let (results, trials_s, outputs_s, timing_summary) = match result {
        Ok(r) => r,
        Err(e) => {
            layout.abandon();
            engines.remove_dir();
            return Err(e);
        }
    };
    engines.remove_dir();
    phases.trials = trials_s;
    phases.outputs = outputs_s;
    phases.timing = timing_summary.seconds;

    let end_unix = manifest::now_unix();
    let mut m = Manifest {
        mediabench_version: env!("CARGO_PKG_VERSION").to_string(),
        git_commit: manifest::git_commit(),
        git_dirty: Some(manifest::GIT_DIRTY.to_string()),
        rustc_version: Some(manifest::RUSTC_VERSION.to_string()),
        build_id: manifest::build_id(),
        overrides: opts.overrides.clone(),
        run_options: opts.run_options.clone(),
        configs: manifest::configs(&plan.experiment),
        experiment: plan.experiment.name.clone(),
        experiment_source: plan.experiment.source.clone(),
        experiment_hash: plan.experiment.file_hash.clone(),
        plan_hash: Some(plan.experiment.plan_hash()),
        master_seed: plan.experiment.seed,
        trials_per_cell: plan.experiment.trials,
        batches_per_cell: plan.experiment.batches,
        cells: plan.cells.len(),
        cells_total: plan.total_cells,
        shard: plan.shard.map(|s| format!("{}/{}", s.index, s.count)),
        threads: opts.threads,
        host: manifest::host(),
        raw: opts.raw,
        start_unix,
        end_unix,
        wall_seconds: start.elapsed().as_secs_f64(),
        phases,
        peak_rss_bytes: manifest::peak_rss_bytes(),
        warnings,
        timing: Some(manifest::TimingInfo {
            budget_seconds: timing_summary.budget_s,
            batches_per_cell: plan.experiment.batches,
            target_batch_ns: timing_summary.target_batch_ns,
            cost_rays: timing::COST_RAYS,
            reference_units: timing_summary.reference_units,
            reference_ns_per_unit: timing_summary.reference_ns_per_unit,
            clock: "thread CPU time (CLOCK_THREAD_CPUTIME_ID)".into(),
            test_spin: timing_summary
                .spin
                .as_ref()
                .map(|s| format!("method {} +{}", s.method, s.fraction)),
        }),
        engines: records,
    };
    let p = layout.staged(layout::MANIFEST);
    let json = serde_json::to_vec_pretty(&m).expect("manifest serialises");
    if let Err(e) = crate::fsutil::write_atomic(&p, &json) {
        layout.abandon();
        return Err(io_err(&p)(e));
    }
    let headline = report_into(&layout, &mut m, start)?;
    layout.commit().map_err(io_err(&layout.target))?;
    let rejected = plan.cells.iter().filter(|c| c.plan().is_none()).count();
    let _ = results;
    Ok(Outcome {
        dir: opts.out.clone(),
        manifest: m,
        rows: plan.cells.len(),
        rejected,
        headline,
    })
}

/// The engine cells' data renders ([`engine_phase`]).
struct Engines {
    /// Cell index → its data render.
    data: BTreeMap<usize, DataRender>,
    /// Cell index → the binary that renders it.
    binary_of: BTreeMap<usize, PathBuf>,
    /// The binaries, for the manifest.
    records: Vec<manifest::EngineRecord>,
    /// Where the exported scenes and renders are (removed at the end).
    dir: Option<PathBuf>,
}

impl Engines {
    fn remove_dir(&self) {
        if let Some(d) = &self.dir {
            let _ = std::fs::remove_dir_all(d);
        }
    }
}

/// An engine cell's data render, with the render's trace time.
struct DataRender {
    estimates: Vec<crate::sampling::Estimate>,
    info: crate::experiment::external::ExternalInfo,
    scene_file: PathBuf,
    trace: std::time::Duration,
    harness: std::time::Duration,
}

/// Resolves the engines' binaries (a missing or unusable one is bad
/// input, before anything is written), renders every engine cell's data
/// image in parallel, one POV-Ray process per cell with one thread each,
/// and turns cells POV-Ray cannot render into rejected rows ("not
/// renderable by POV-Ray: …").
fn engine_phase(plan: &mut RunPlan, opts: &DriverOptions) -> Result<Engines, DriverError> {
    use crate::engine::cells::{self, CellError};
    use rayon::prelude::*;
    let mut engines = Engines {
        data: BTreeMap::new(),
        binary_of: BTreeMap::new(),
        records: Vec::new(),
        dir: None,
    };
    let mut found: Vec<(crate::experiment::spec::EngineSpec, cells::Binary)> = Vec::new();
    for c in &plan.experiment.configs {
        let Some(spec) = &c.engine else { continue };
        let k = match found.iter().position(|(s, _)| s.binary == spec.binary) {
            Some(k) => k,
            None => {
                let b = cells::resolve(spec).map_err(DriverError::Engine)?;
                found.push((spec.clone(), b));
                found.len() - 1
            }
        };
        let b = &found[k].1;
        match engines.records.iter_mut().find(|r| r.given == b.given) {
            Some(r) => r.configs.push(c.label.clone()),
            None => engines.records.push(manifest::EngineRecord {
                engine: b.engine.clone(),
                given: b.given.clone(),
                path: b.path.display().to_string(),
                version: b.version.clone(),
                checksum: b.checksum.clone(),
                configs: vec![c.label.clone()],
                timing_trace_seconds: None,
                harness_seconds: None,
            }),
        }
    }
    let todo: Vec<(usize, PathBuf)> = plan
        .cells
        .iter()
        .enumerate()
        .filter_map(|(k, cell)| {
            cell.plan()?;
            let spec = plan.experiment.configs[cell.config].engine.as_ref()?;
            let b = &found.iter().find(|(s, _)| s.binary == spec.binary)?.1;
            Some((k, b.path.clone()))
        })
        .collect();
    if todo.is_empty() {
        return Ok(engines);
    }
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.subsec_nanos())
        .unwrap_or(0);
    let dir = std::env::temp_dir().join(format!(
        "mediabench-engine-{}-{nanos:09}",
        std::process::id()
    ));
    engines.dir = Some(dir.clone());
    let pool = runner::pool(opts.threads).map_err(io_err(&dir))?;
    let bar = if opts.progress {
        crate::progress::bar("renders", todo.len() as u64, "cells")
    } else {
        indicatif::ProgressBar::hidden()
    };
    let rendered: Vec<(usize, PathBuf, Result<cells::DataRender, CellError>)> =
        pool.install(|| {
            todo.par_iter()
                .map(|(k, binary)| {
                    let cell = &plan.cells[*k];
                    let cfg = &plan.experiment.configs[cell.config];
                    let scene = &plan.experiment.scenes[cell.scene];
                    let r = cells::data(
                        scene,
                        &cfg.method,
                        cell.plan().expect("ready"),
                        &cfg.engine.as_ref().expect("engine").name,
                        binary,
                        &dir.join(format!("cell{}", cell.index)),
                    );
                    bar.inc(1);
                    (*k, binary.clone(), r)
                })
                .collect()
        });
    bar.finish_and_clear();
    for (k, binary, r) in rendered {
        let cell = &mut plan.cells[k];
        match r {
            Ok(d) => {
                engines.binary_of.insert(cell.index, binary);
                engines.data.insert(
                    cell.index,
                    DataRender {
                        trace: d.trace,
                        estimates: d.estimates,
                        info: d.info,
                        scene_file: d.scene_file,
                        harness: d.harness,
                    },
                );
            }
            Err(CellError::Refused(reason)) => {
                cell.status = crate::experiment::CellStatus::Rejected(format!(
                    "not renderable by POV-Ray: {reason}"
                ));
            }
            Err(e) => {
                engines.remove_dir();
                return Err(DriverError::Render {
                    cell: cell.id.clone(),
                    message: e.to_string(),
                });
            }
        }
    }
    Ok(engines)
}

/// Writes the report (charts, report.html, report.md) from the staged
/// files, exactly as `mediabench report` makes it, then the manifest
/// again with the report's time (and the end and wall times that include
/// it), and returns the report's headline. On failure the staging
/// directory is abandoned.
fn report_into(
    layout: &RunLayout,
    m: &mut Manifest,
    start: Instant,
) -> Result<crate::report::headline::Headline, DriverError> {
    let t = Instant::now();
    let written = match crate::report::page::write(&layout.staging) {
        Ok(w) => w,
        Err(e) => {
            layout.abandon();
            return Err(DriverError::Report(e.to_string()));
        }
    };
    if let Err(e) = crate::compare::proposals::write(&layout.staging) {
        layout.abandon();
        return Err(DriverError::Report(e.to_string()));
    }
    m.phases.report = t.elapsed().as_secs_f64();
    m.end_unix = manifest::now_unix();
    m.wall_seconds = start.elapsed().as_secs_f64();
    let p = layout.staged(layout::MANIFEST);
    let json = serde_json::to_vec_pretty(&*m).expect("manifest serialises");
    if let Err(e) = crate::fsutil::write_atomic(&p, &json) {
        layout.abandon();
        return Err(io_err(&p)(e));
    }
    Ok(written.headline)
}

/// Runs an isolation study (an experiment with `[stoprule]`) and writes
/// its results directory: stoprule.csv and manifest.json, through a
/// staging directory like [`run`].
pub fn run_study(experiment: Experiment, opts: &DriverOptions) -> Result<Outcome, DriverError> {
    let start = Instant::now();
    let start_unix = manifest::now_unix();
    let spec = experiment
        .study
        .as_ref()
        .expect("run_study takes a [stoprule] experiment");
    let t = Instant::now();
    let results = crate::coverage::study::run(
        spec,
        experiment.seed,
        experiment.trials as u64,
        opts.threads,
    )
    .map_err(|message| DriverError::Study { message })?;
    let phases = Phases {
        trials: t.elapsed().as_secs_f64(),
        ..Default::default()
    };
    let write = |dir: &std::path::Path| {
        let p = dir.join(layout::STOPRULE);
        tables::write_stoprule(&p, &results).map_err(|e| io_err(&p)(e))
    };
    let (m, headline) = finish_study(
        &experiment,
        experiment.trials,
        results.len(),
        phases,
        start,
        start_unix,
        opts,
        write,
    )?;
    Ok(Outcome {
        dir: opts.out.clone(),
        manifest: m,
        rows: results.len(),
        rejected: 0,
        headline,
    })
}

/// Runs the canonical transmittance study (an experiment with
/// `[canonical]`, docs/canonical.md) and writes its results directory:
/// canonical.csv, canonical-timing.csv, manifest.json and the report,
/// through a staging directory like [`run`].
pub fn run_canonical(experiment: Experiment, opts: &DriverOptions) -> Result<Outcome, DriverError> {
    let start = Instant::now();
    let start_unix = manifest::now_unix();
    let spec = experiment
        .canonical
        .as_ref()
        .expect("run_canonical takes a [canonical] experiment");
    let t = Instant::now();
    let results = crate::canonical::study::run(spec, experiment.seed, opts.threads)
        .map_err(|message| DriverError::Study { message })?;
    let phases = Phases {
        trials: t.elapsed().as_secs_f64(),
        ..Default::default()
    };
    let write = |dir: &std::path::Path| {
        crate::report::canonical::write(dir, &results).map_err(|e| io_err(dir)(e))
    };
    let (m, headline) = finish_study(
        &experiment,
        spec.estimates as usize,
        results.len(),
        phases,
        start,
        start_unix,
        opts,
        write,
    )?;
    Ok(Outcome {
        dir: opts.out.clone(),
        manifest: m,
        rows: results.len(),
        rejected: 0,
        headline,
    })
}

/// Truths from [`crate::reference`], through its cache.
pub struct ReferenceTruths {
    cache: crate::reference::cache::Cache,
    settings: crate::reference::Settings,
}

impl ReferenceTruths {
    /// Truths at the target accuracy, cached in `dir`.
    pub fn new(dir: PathBuf) -> Self {
        ReferenceTruths {
            cache: crate::reference::cache::Cache::new(dir),
            settings: crate::reference::Settings::default(),
        }
    }
}

impl TruthProvider for ReferenceTruths {
    fn truth(
        &self,
        scene: &crate::scene::Scene,
        switches: &crate::sampling::Switches,
    ) -> Result<Truth, String> {
        let physics = crate::reference::Physics::from_switches(switches);
        let rep = crate::reference::describe(scene, &physics, &self.settings, Some(&self.cache))
            .map_err(|e| e.to_string())?;
        let r = rep.reference;
        Ok(Truth {
            rgb: r.value,
            error: r.error,
            transmittance: r.transmittance,
            how: r.how.to_string(),
        })
    }
}

/// The end of a study's run ([`run_study`], [`run_canonical`]): a staging
/// directory, the study's own files (`write`, into that directory, timed
/// as the outputs phase), its manifest (`rows` rows, `trials` values per
/// row), the report, and the staging directory swapped in.
#[allow(clippy::too_many_arguments)]
fn finish_study(
    experiment: &Experiment,
    trials: usize,
    rows: usize,
    mut phases: Phases,
    start: Instant,
    start_unix: f64,
    opts: &DriverOptions,
    write: impl FnOnce(&std::path::Path) -> Result<(), DriverError>,
) -> Result<(Manifest, crate::report::headline::Headline), DriverError> {
    let layout = RunLayout::new(&opts.out);
    layout.prepare().map_err(|source| DriverError::Unwritable {
        path: layout.target.clone(),
        source,
    })?;
    let t = Instant::now();
    if let Err(e) = write(&layout.staging) {
        layout.abandon();
        return Err(e);
    }
    phases.outputs = t.elapsed().as_secs_f64();
    let mut m = Manifest {
        mediabench_version: env!("CARGO_PKG_VERSION").to_string(),
        git_commit: manifest::git_commit(),
        git_dirty: Some(manifest::GIT_DIRTY.to_string()),
        rustc_version: Some(manifest::RUSTC_VERSION.to_string()),
        overrides: opts.overrides.clone(),
        run_options: opts.run_options.clone(),
        configs: Vec::new(),
        experiment: experiment.name.clone(),
        experiment_source: experiment.source.clone(),
        experiment_hash: experiment.file_hash.clone(),
        master_seed: experiment.seed,
        trials_per_cell: trials,
        batches_per_cell: 0,
        cells: rows,
        cells_total: rows,
        shard: None,
        threads: opts.threads,
        host: manifest::host(),
        raw: false,
        start_unix,
        end_unix: manifest::now_unix(),
        wall_seconds: start.elapsed().as_secs_f64(),
        phases,
        peak_rss_bytes: manifest::peak_rss_bytes(),
        build_id: manifest::build_id(),
        plan_hash: None,
        warnings: Vec::new(),
        timing: None,
        engines: Vec::new(),
    };
    let p = layout.staged(layout::MANIFEST);
    let json = serde_json::to_vec_pretty(&m).expect("manifest serialises");
    if let Err(e) = crate::fsutil::write_atomic(&p, &json) {
        layout.abandon();
        return Err(io_err(&p)(e));
    }
    let headline = report_into(&layout, &mut m, start)?;
    layout.commit().map_err(io_err(&layout.target))?;
    Ok((m, headline))
}
