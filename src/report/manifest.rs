//! manifest.json: what produced a results directory, and when.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Timings of a run's phases, in seconds.
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct Phases {
    pub plan: f64,
    pub references: f64,
    pub trials: f64,
    pub outputs: f64,
    pub report: f64,
    /// The timing phase (`crate::experiment::timing`), counting pass
    /// included.
    #[serde(default)]
    pub timing: f64,
    /// The engine cells' data renders (docs/engine.md §5).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub engine: f64,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

/// How a run measured time (`crate::experiment::timing`,
/// docs/compare.md "How time is measured").
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct TimingInfo {
    /// CPU seconds the timed batches may take (0: no time measured).
    pub budget_seconds: f64,
    /// Timing batches per cell.
    pub batches_per_cell: usize,
    /// The CPU time a cell's batch aimed at, in ns.
    pub target_batch_ns: f64,
    /// Estimates in each cell's timing stream (its work is the cost).
    pub cost_rays: u64,
    /// Units of the reference workload before each batch.
    pub reference_units: u64,
    /// CPU ns per reference unit, median over the run's batches.
    pub reference_ns_per_unit: f64,
    /// The clock: the thread's CPU time.
    pub clock: String,
    /// The test-only slowdown (`run --test-spin METHOD=FRACTION`), when
    /// it was on: the run's times are not the code's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub test_spin: Option<String>,
}

/// The manifest of one results directory.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Manifest {
    pub mediabench_version: String,
    /// The commit the binary was built from, embedded at compile time
    /// ("unknown" outside a git checkout); see [`GIT_COMMIT`].
    pub git_commit: Option<String>,
    /// Whether the sources compiled into the binary differed from that
    /// commit: yes, no or unknown ([`GIT_DIRTY`]).
    #[serde(default)]
    pub git_dirty: Option<String>,
    /// The compiler that built the binary ([`RUSTC_VERSION`]).
    #[serde(default)]
    pub rustc_version: Option<String>,
    /// A hash of the executable that ran (see [`build_id`]): shards merge
    /// only when they ran the same build.
    #[serde(default)]
    pub build_id: Option<String>,
    pub experiment: String,
    pub experiment_source: String,
    pub experiment_hash: String,
    /// A hash of the experiment as run, after command-line overrides
    /// (`--profile`, `--scenes`, `--trials`, `--seed`): shards merge only
    /// when they ran the same cells.
    #[serde(default)]
    pub plan_hash: Option<String>,
    /// Every command-line override of the experiment, flag → value
    /// (`--profile`, `--seed`, `--trials`, `--scenes`, `--tags`); empty
    /// when the experiment ran as written. Part of the result's identity.
    #[serde(default)]
    pub overrides: BTreeMap<String, String>,
    /// The other options given on the command line, flag → value
    /// (`--threads`, `--raw`, `--shard`, `--out`, `--baseline`, …): how
    /// it ran, not what.
    #[serde(default)]
    pub run_options: BTreeMap<String, String>,
    /// The configurations that ran, in the experiment's order (after the
    /// overrides; a one-off run's generated ones); absent for studies.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub configs: Vec<ConfigRecord>,
    pub master_seed: u64,
    pub trials_per_cell: usize,
    pub batches_per_cell: usize,
    pub cells: usize,
    pub cells_total: usize,
    pub shard: Option<String>,
    pub threads: usize,
    pub host: String,
    pub raw: bool,
    pub start_unix: f64,
    pub end_unix: f64,
    pub wall_seconds: f64,
    pub phases: Phases,
    /// Peak resident set size of the process, in bytes, when known.
    pub peak_rss_bytes: Option<u64>,
    /// Values POV-Ray accepts but that cannot be meant, run as POV-Ray
    /// runs them (`experiment::warnings`); absent when there are none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<String>,
    /// How time was measured; absent for the studies, which have no
    /// timing phase.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub timing: Option<TimingInfo>,
    /// The renderer binaries the run's engine cells used (docs/engine.md
    /// §5); absent when no configuration names an engine.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub engines: Vec<EngineRecord>,
}

/// One renderer binary an engine configuration used.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct EngineRecord {
    /// The engine (`povray`).
    pub engine: String,
    /// The binary as the experiment or `--engine` named it.
    pub given: String,
    /// The file that ran.
    pub path: String,
    /// Its version line (`povray --version`).
    pub version: String,
    /// FNV-1a (64-bit) of its bytes.
    pub checksum: String,
    /// The configurations it rendered.
    pub configs: Vec<String>,
    /// POV-Ray's trace time over its cells' timing renders, seconds
    /// (absent without timing renders).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub timing_trace_seconds: Option<f64>,
    /// The harness's own time over its cells (export, files, PNG
    /// decoding, bookkeeping), seconds.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub harness_seconds: Option<f64>,
}

/// One configuration as the manifest records it.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct ConfigRecord {
    /// The cell label's configuration part, `BASE@PROFILE`.
    pub label: String,
    pub profile: String,
    /// The scenes' `#version` (`none` when undeclared).
    pub pov_version: String,
    /// The keywords it sets, as summary.csv's `settings` writes them.
    pub settings: String,
    /// Its switch overrides, name → value.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub switches: BTreeMap<String, String>,
    /// The scenes it is restricted to, when it is.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scenes: Option<Vec<String>>,
    /// The engine that renders its cells (`povray`), when not the model.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub engine: Option<String>,
}

/// The configurations of `e`, as the manifest records them.
pub fn configs(e: &crate::experiment::Experiment) -> Vec<ConfigRecord> {
    e.configs
        .iter()
        .map(|c| ConfigRecord {
            label: c.label.clone(),
            profile: c.method.profile.name().to_string(),
            pov_version: c.method.pov_version.to_string(),
            settings: super::tables::settings_text(&c.method.settings),
            switches: c.method.switches.clone(),
            scenes: c.scenes.clone(),
            engine: c.engine.as_ref().map(|e| e.name.clone()),
        })
        .collect()
}

/// Seconds since the Unix epoch.
pub fn now_unix() -> f64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs_f64())
        .unwrap_or(0.0)
}

/// The commit the binary was built from (build.rs), or "unknown".
pub const GIT_COMMIT: &str = env!("MEDIABENCH_GIT_COMMIT");

/// Whether the compiled sources differed from [`GIT_COMMIT`] (build.rs):
/// "yes", "no" or "unknown".
pub const GIT_DIRTY: &str = env!("MEDIABENCH_GIT_DIRTY");

/// `rustc -V` of the compiler that built the binary (build.rs).
pub const RUSTC_VERSION: &str = env!("MEDIABENCH_RUSTC_VERSION");

/// The git commit of the binary, as the manifest records it.
pub fn git_commit() -> Option<String> {
    Some(GIT_COMMIT.to_string())
}

pub use crate::fsutil::build_id;

/// The host name.
pub fn host() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|s| s.trim().to_string())
        .or_else(|_| std::env::var("HOSTNAME"))
        .unwrap_or_else(|_| "unknown".into())
}

/// Peak RSS of this process from /proc/self/status (VmHWM), in bytes.
pub fn peak_rss_bytes() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}
