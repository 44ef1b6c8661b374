//! The run plan: an experiment expanded into cells (scene × configuration
//! label), each compiled or rejected, with its seed, and the column set
//! the outputs will have.
//!
//! The column set is decided here, from the whole experiment, never from
//! the cells one shard happens to run, so shards merge into exactly the
//! single-machine tables.

use super::seed::cell_seed;
use super::spec::Experiment;
use crate::sampling::{Plan, Switches};

/// Whether a cell can run.
#[derive(Clone, Debug)]
pub enum CellStatus {
    /// Compiled and ready.
    Ready(Box<Plan>),
    /// The profile rejects the configuration on this scene, with
    /// POV-Ray's message (or the harness's cap).
    Rejected(String),
}

/// One cell of the plan.
#[derive(Clone, Debug)]
pub struct CellPlan {
    /// Position in the unsharded plan.
    pub index: usize,
    /// `scene/label`.
    pub id: String,
    pub scene: usize,
    pub config: usize,
    pub seed: u64,
    pub status: CellStatus,
}

impl CellPlan {
    /// The compiled plan, if ready.
    pub fn plan(&self) -> Option<&Plan> {
        match &self.status {
            CellStatus::Ready(p) => Some(p),
            CellStatus::Rejected(_) => None,
        }
    }
}

/// Which optional column groups the outputs carry.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Columns {
    /// Some scene has media-interacting lights: light and shadow work
    /// columns.
    pub lights: bool,
    /// Some configuration has a stop rule (method 1 or 2, max > min):
    /// stop-rule and coverage columns.
    pub stop_rule: bool,
    /// The experiment has sweeps: sweep id, keyword and value columns.
    pub sweeps: bool,
    /// Some configuration is rendered by an engine (`engine = "povray"`):
    /// the engine columns (draws per pixel, quantisation bound, start-up,
    /// trace and harness times).
    pub engine: bool,
}

/// A shard: the `i`-th (1-based) of `n` deterministic parts of the cells.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl std::str::FromStr for Shard {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || format!("--shard `{s}`: expected I/N with 1 <= I <= N, e.g. 2/4");
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let (i, n): (usize, usize) = (i.parse().map_err(|_| bad())?, n.parse().map_err(|_| bad())?);
        if n == 0 || i == 0 || i > n {
            return Err(bad());
        }
        Ok(Shard { index: i, count: n })
    }
}

impl Shard {
    /// True when cell `index` belongs to this shard (round robin, so shards
    /// get similar mixes of scenes).
    pub fn owns(&self, index: usize) -> bool {
        index % self.count == self.index - 1
    }
}

/// The expanded experiment.
#[derive(Clone, Debug)]
pub struct RunPlan {
    pub experiment: Experiment,
    /// The cells this run executes (all, or one shard's).
    pub cells: Vec<CellPlan>,
    /// How many cells the unsharded plan has.
    pub total_cells: usize,
    pub columns: Columns,
    pub shard: Option<Shard>,
}

impl RunPlan {
    /// Expands `experiment` (optionally one shard of it).
    pub fn new(experiment: Experiment, shard: Option<Shard>) -> RunPlan {
        let mut cells = Vec::new();
        let mut columns = Columns {
            sweeps: experiment.configs.iter().any(|c| c.sweep.is_some()),
            engine: experiment.configs.iter().any(|c| c.engine.is_some()),
            ..Default::default()
        };
        let mut index = 0;
        for (si, scene) in experiment.scenes.iter().enumerate() {
            let needs = scene.needs();
            columns.lights |= needs.media_lights > 0;
            for (ci, cfg) in experiment.configs.iter().enumerate() {
                if !cfg.runs_on(&scene.name) {
                    continue;
                }
                let compiled = Plan::new(scene, &cfg.method)
                    .map_err(|e| e.to_string())
                    .and_then(|p| match experiment.max_samples_per_ray {
                        Some(cap) => p.with_sample_budget(cap),
                        None => Ok(p),
                    });
                let status = match compiled {
                    Ok(p) => {
                        columns.stop_rule |= p.active_stop_rule().is_some();
                        CellStatus::Ready(Box::new(p))
                    }
                    Err(e) => CellStatus::Rejected(e),
                };
                let cell = CellPlan {
                    index,
                    id: format!("{}/{}", scene.name, cfg.label),
                    scene: si,
                    config: ci,
                    seed: cell_seed(experiment.seed, &scene.name, cfg.seed_label()),
                    status,
                };
                if shard.is_none_or(|s| s.owns(index)) {
                    cells.push(cell);
                }
                index += 1;
            }
        }
        RunPlan {
            experiment,
            cells,
            total_cells: index,
            columns,
            shard,
        }
    }

    /// The effective switches of a cell (the configuration's, whether or
    /// not the cell compiled).
    pub fn switches(&self, cell: &CellPlan) -> Switches {
        let method = &self.experiment.configs[cell.config].method;
        method
            .effective_switches()
            .unwrap_or_else(|_| method.profile.switches())
    }
}
