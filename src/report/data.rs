//! The report's loader: reads a results directory's CSV files and manifest
//! into plain structs, which the charts and the report pages draw from.
//! Nothing past this module reads a file.
//!
//! Columns are found by name, so files may carry extra columns (a later
//! version's, or another study's) and the optional column groups may be
//! absent. A missing or garbled required file is [`BadInput`] naming the
//! file, line and column.

use super::{layout, outputs};
use crate::error::BadInput;
use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

/// The group tags in report order (defined in [`crate::scene::group`]).
pub const GROUP_TAGS: &[&str] = crate::scene::group::GROUPS;

/// The group of a scene with none of [`GROUP_TAGS`] among its tags, or
/// of a row written without summary.csv's `group` column.
pub const OTHER_GROUP: &str = crate::scene::group::OTHER;

/// Everything the report shows, read from one results directory.
#[derive(Clone, Debug)]
pub struct Results {
    /// The results directory.
    pub dir: PathBuf,
    /// manifest.json, as written (its schema may grow; nothing here
    /// depends on fields beyond the experiment name).
    pub manifest: serde_json::Value,
    /// One per summary.csv row, in file order, with its timing.csv row.
    pub cells: Vec<Cell>,
    /// references.csv.
    pub references: Vec<Reference>,
    /// Per-trial view-ray samples from trial-errors.csv, by cell id.
    pub trials: HashMap<String, CellTrials>,
    /// Rows in trial-errors.csv.
    pub trial_rows: usize,
    /// True when summary.csv has the sweep columns.
    pub has_sweeps: bool,
    /// coverage.csv, when present.
    pub coverage: Option<Vec<CoverageRow>>,
    /// stoprule.csv, when present.
    pub stoprule: Option<Vec<StopRuleRow>>,
    /// compare.csv, when present.
    pub compare: Option<Vec<CompareRow>>,
    /// stability.csv (stability suites), when present.
    pub stability: Option<Vec<StabilityRow>>,
    /// canonical.csv (the canonical transmittance study), when present,
    /// with canonical-timing.csv's ns per estimate.
    pub canonical: Option<Vec<CanonicalRow>>,
}

/// One canonical.csv row (docs/canonical.md), with its timing.
#[derive(Clone, Debug, PartialEq)]
pub struct CanonicalRow {
    pub profile: String,
    pub estimator: String,
    pub mode: String,
    pub row: u64,
    pub col: u64,
    pub t_target: f64,
    pub r: f64,
    /// The estimator is unbiased by construction.
    pub unbiased: bool,
    pub majorant: Option<f64>,
    /// μ̄ bounds μ.
    pub bounds: bool,
    pub truth: f64,
    pub estimates: u64,
    pub mean: Option<f64>,
    pub variance: Option<f64>,
    pub se: Option<f64>,
    pub lookups_per_estimate: Option<f64>,
    pub var_lookups: Option<f64>,
    pub z: Option<f64>,
    pub budget_hits: u64,
    /// From canonical-timing.csv, when present.
    pub ns_per_estimate: Option<f64>,
}

/// A cell's status in summary.csv.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Status {
    /// It ran.
    Ok,
    /// The profile rejects the configuration on this scene.
    Rejected,
    /// Anything else (e.g. `failed`), as written.
    Other(String),
}

/// The sweep a configuration belongs to.
#[derive(Clone, Debug, PartialEq)]
pub struct Sweep {
    /// The sweep's label.
    pub id: String,
    /// The keyword it varies.
    pub keyword: String,
    /// The value in this configuration, as written.
    pub value: String,
}

impl Sweep {
    /// A number to order the sweep's points by: the first number in the
    /// value (`2,16` → 2), when there is one.
    pub fn order(&self) -> Option<f64> {
        self.value.split(',').next()?.trim().parse().ok()
    }
}

/// One summary.csv row (with its timing.csv row).
#[derive(Clone, Debug, PartialEq)]
pub struct Cell {
    /// scene/label.
    pub cell: String,
    /// Scene name.
    pub scene: String,
    /// The scene's group, summary.csv's `group` column: the first of
    /// [`GROUP_TAGS`] among the scene's own tags.
    pub group: String,
    /// Configuration label.
    pub config: String,
    /// The sampling keywords the configuration sets (summary.csv's
    /// `settings`), when the file has that column.
    pub settings: Option<String>,
    /// The sweep, for a swept configuration.
    pub sweep: Option<Sweep>,
    /// Behaviour profile.
    pub profile: String,
    /// The scene's `#version`, as written (`none` when absent).
    pub pov_version: String,
    /// The method value (1 to 8); none when rejected.
    pub method: Option<u8>,
    /// ok, rejected, …
    pub status: Status,
    /// The message of a rejected cell.
    pub message: String,
    /// Trials run.
    pub trials: u64,
    /// Trials with a non-finite result.
    pub nonfinite: u64,
    /// Reference value per channel.
    pub truth: [Option<f64>; 3],
    /// Relative bias per channel (empty where the truth is 0).
    pub rel_bias_rgb: [Option<f64>; 3],
    /// Half-width of the bias's 95% interval per channel (radiance).
    pub bias_ci95: [Option<f64>; 3],
    /// Mean over channels of |relative bias|.
    pub rel_bias: Option<f64>,
    /// Relative RMSE per channel (empty where the truth is 0).
    pub rel_rmse_rgb: [Option<f64>; 3],
    /// Mean over channels of the relative RMSE.
    pub rel_rmse: Option<f64>,
    /// Mean view-ray samples per ray.
    pub samples_mean: Option<f64>,
    /// Median samples per ray.
    pub samples_p50: Option<f64>,
    /// 95th percentile of samples per ray.
    pub samples_p95: Option<f64>,
    /// Largest samples per ray.
    pub samples_max: Option<f64>,
    /// Share of stop events that ended at the cap (stop rule only).
    pub stop_capped_share: Option<f64>,
    /// The cell's timing.csv row, when it ran.
    pub timing: Option<Timing>,
}

impl Cell {
    /// The relative bias of the channel with the largest |relative bias|,
    /// with the half-width of its 95% interval relative to that channel's
    /// truth.
    pub fn worst_rel_bias(&self) -> Option<(f64, f64)> {
        let mut best: Option<(f64, f64)> = None;
        for c in 0..3 {
            let (Some(b), Some(t)) = (self.rel_bias_rgb[c], self.truth[c]) else {
                continue;
            };
            if !b.is_finite() || t == 0.0 {
                continue;
            }
            let ci = self.bias_ci95[c].map(|h| (h / t).abs()).unwrap_or(0.0);
            if best.is_none_or(|(x, _)| b.abs() > x.abs()) {
                best = Some((b, ci));
            }
        }
        best
    }

    /// True when the configuration runs a profile's defaults: it sets no
    /// sampling keyword but `method` (false when unknown).
    pub fn defaults(&self) -> bool {
        self.settings
            .as_ref()
            .is_some_and(|s| s.split_whitespace().all(|kv| kv.starts_with("method=")))
    }

    /// True when the cell ran (status ok).
    pub fn ran(&self) -> bool {
        self.status == Status::Ok
    }
}

/// One timing.csv row.
#[derive(Clone, Debug, PartialEq)]
pub struct Timing {
    /// Mean time per ray (ns).
    pub ns_per_ray: f64,
    /// Median over batches (ns).
    pub ns_per_ray_median: Option<f64>,
    /// 1/(relative MSE × ns per ray), where defined.
    pub efficiency: Option<f64>,
}

/// One references.csv row.
#[derive(Clone, Debug, PartialEq)]
pub struct Reference {
    /// Scene name.
    pub scene: String,
    /// The physics switches the truth depends on.
    pub physics: String,
    /// Reference value per channel.
    pub truth: [f64; 3],
    /// Bound on its absolute error per channel.
    pub error: [f64; 3],
    /// closed form, quadrature or Monte Carlo.
    pub how: String,
}

/// The trials of one cell, from trial-errors.csv.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CellTrials {
    /// View-ray samples per trial as a histogram (count → trials), so that
    /// memory grows with the distinct counts, never with the trials.
    pub samples: std::collections::BTreeMap<u64, u64>,
    /// Trials read.
    pub trials: u64,
    /// Trials whose squared errors are empty (non-finite estimates).
    pub nonfinite: u64,
    /// Trials whose three squared errors are all finite: the trials the
    /// moments below sum over.
    pub sq_n: u64,
    /// Σ sq_err per channel over those trials.
    pub sq_sum: [f64; 3],
    /// Σ sq_err_k · sq_err_j over those trials, so that the variance of
    /// any weighted sum of the channels' squared errors (the RMSE
    /// interval's) follows without keeping the trials.
    pub sq_cross: [[f64; 3]; 3],
}

/// One coverage.csv row (docs/coverage.md).
#[derive(Clone, Debug, PartialEq)]
pub struct CoverageRow {
    /// scene/label.
    pub cell: String,
    /// Scene name.
    pub scene: String,
    /// Configuration label.
    pub config: String,
    /// Behaviour profile.
    pub profile: String,
    /// Method.
    pub method: String,
    /// Nominal confidence.
    pub confidence: f64,
    /// `variance` or `interval`.
    pub measure: String,
    /// `r`, `g`, `b` or `joint`.
    pub channel: String,
    /// Events counted.
    pub events: f64,
    /// Events covered.
    pub covered: f64,
    /// covered / events.
    pub rate: Option<f64>,
    /// Wilson interval, low end.
    pub wilson_lo: Option<f64>,
    /// Wilson interval, high end.
    pub wilson_hi: Option<f64>,
}

/// One stoprule.csv row (the stop-rule isolation study).
#[derive(Clone, Debug, PartialEq)]
pub struct StopRuleRow {
    /// The distribution family.
    pub family: String,
    /// The optimal sample count, as written.
    pub n_opt: String,
    /// Min samples, as written.
    pub min: String,
    /// Max samples, as written.
    pub max: String,
    /// Nominal confidence.
    pub confidence: f64,
    /// The stop rule.
    pub rule: String,
    /// Trials (one stop event each), when written.
    pub trials: Option<f64>,
    /// Trials that kept the promise, when written.
    pub covered: Option<f64>,
    /// What was measured.
    pub measure: String,
    /// Empirical coverage.
    pub rate: Option<f64>,
    /// Wilson interval, low end.
    pub wilson_lo: Option<f64>,
    /// Wilson interval, high end.
    pub wilson_hi: Option<f64>,
    /// Mean samples spent.
    pub samples_mean: Option<f64>,
    /// True when the row is capped ([`crate::coverage::capped`]: n_opt >
    /// max/2), from its n_opt and max; from its `flag` column when those
    /// are not numbers.
    pub capped: bool,
}

impl StopRuleRow {
    /// The row's setting, e.g. `n_opt 20, samples 5,100`.
    pub fn setting(&self) -> String {
        format!("n_opt {}, samples {},{}", self.n_opt, self.min, self.max)
    }
}

/// One stability.csv row (a stability suite's verdict on a cell).
#[derive(Clone, Debug, PartialEq)]
pub struct StabilityRow {
    /// scene/label.
    pub cell: String,
    /// What went wrong: nonfinite, negative, transmittance, va-nonfinite,
    /// large-error.
    pub issues: Vec<String>,
    /// ok, faithful, method-limit or harness-defect.
    pub verdict: String,
    /// The note that explains it, if any.
    pub behaviour: String,
}

/// One compare.csv row (`mediabench compare`, docs/compare.md).
#[derive(Clone, Debug, PartialEq)]
pub struct CompareRow {
    /// scene/label.
    pub cell: String,
    /// The metric compared.
    pub metric: String,
    /// Baseline value, as written.
    pub base: String,
    /// Candidate value, as written.
    pub cand: String,
    /// The change, as written.
    pub change: String,
    /// p-value, as written.
    pub p_value: String,
    /// Adjusted p-value, as written.
    pub p_adjusted: String,
    /// improved, regressed, unchanged, only-base or only-cand.
    pub verdict: String,
}

/// What a row needs of its file: the path (for messages) and the column
/// index.
struct Meta {
    path: PathBuf,
    index: HashMap<String, usize>,
}

/// A CSV file opened for reading by column name.
struct Table {
    meta: Meta,
    reader: csv::Reader<std::fs::File>,
}

/// One record of a [`Table`], with its line for messages.
struct Row<'a> {
    table: &'a Meta,
    rec: &'a csv::StringRecord,
    line: u64,
}

fn bad(msg: String) -> BadInput {
    BadInput(msg)
}

impl Table {
    /// Opens `path`, checking that the header has `required`.
    fn open(path: &Path, required: &[&str]) -> Result<Table, BadInput> {
        let mut reader = csv::ReaderBuilder::new()
            .from_path(path)
            .map_err(|e| bad(format!("{}: cannot read: {e}", path.display())))?;
        let header = reader
            .headers()
            .map_err(|e| bad(format!("{}: line 1: {e}", path.display())))?
            .clone();
        let index: HashMap<String, usize> = header
            .iter()
            .enumerate()
            .map(|(i, h)| (h.to_string(), i))
            .collect();
        for r in required {
            if !index.contains_key(*r) {
                return Err(bad(format!(
                    "{}: line 1: no column `{r}` (the header has {})",
                    path.display(),
                    header.iter().collect::<Vec<_>>().join(",")
                )));
            }
        }
        Ok(Table {
            meta: Meta {
                path: path.to_path_buf(),
                index,
            },
            reader,
        })
    }

    /// The position of column `col`, when the file has it.
    fn column(&self, col: &str) -> Option<usize> {
        self.meta.index.get(col).copied()
    }

    fn has(&self, col: &str) -> bool {
        self.meta.index.contains_key(col)
    }

    /// Calls `f` on every record.
    fn each(&mut self, mut f: impl FnMut(&Row) -> Result<(), BadInput>) -> Result<(), BadInput> {
        let mut rec = csv::StringRecord::new();
        loop {
            let more = self.reader.read_record(&mut rec).map_err(|e| {
                let line = e
                    .position()
                    .map(|p| format!("line {}: ", p.line()))
                    .unwrap_or_default();
                bad(format!("{}: {line}{e}", self.meta.path.display()))
            })?;
            if !more {
                return Ok(());
            }
            let line = rec.position().map(|p| p.line()).unwrap_or(0);
            f(&Row {
                table: &self.meta,
                rec: &rec,
                line,
            })?;
        }
    }
}

impl Row<'_> {
    fn err(&self, col: &str, what: &str) -> BadInput {
        bad(format!(
            "{}: line {}: column `{col}`: {what}",
            self.table.path.display(),
            self.line
        ))
    }

    /// The text of `col` (empty when the file has no such column).
    fn text(&self, col: &str) -> &str {
        self.table
            .index
            .get(col)
            .and_then(|&i| self.rec.get(i))
            .unwrap_or("")
    }

    /// The text of a required, non-empty column.
    fn req(&self, col: &str) -> Result<String, BadInput> {
        let s = self.text(col);
        if s.is_empty() {
            return Err(self.err(col, "empty, but required"));
        }
        Ok(s.to_string())
    }

    /// A number, or none when empty (`nan` and `inf` are numbers).
    fn f64(&self, col: &str) -> Result<Option<f64>, BadInput> {
        let s = self.text(col).trim();
        if s.is_empty() {
            return Ok(None);
        }
        s.parse::<f64>()
            .map(Some)
            .map_err(|_| self.err(col, &format!("`{s}` is not a number")))
    }

    /// A required number.
    fn req_f64(&self, col: &str) -> Result<f64, BadInput> {
        self.f64(col)?
            .ok_or_else(|| self.err(col, "empty, but required"))
    }

    /// A count, zero when empty.
    fn count(&self, col: &str) -> Result<u64, BadInput> {
        let s = self.text(col).trim();
        if s.is_empty() {
            return Ok(0);
        }
        s.parse::<u64>()
            .map_err(|_| self.err(col, &format!("`{s}` is not a count")))
    }

    /// The text of column `i` as found by [`Table::column`] (empty when
    /// absent): for the per-trial file, whose rows are many.
    fn text_at(&self, i: Option<usize>) -> &str {
        i.and_then(|i| self.rec.get(i)).unwrap_or("")
    }

    /// A number of column `i` named `col`, or none when empty.
    fn f64_at(&self, i: Option<usize>, col: &str) -> Result<Option<f64>, BadInput> {
        let s = self.text_at(i).trim();
        if s.is_empty() {
            return Ok(None);
        }
        s.parse::<f64>()
            .map(Some)
            .map_err(|_| self.err(col, &format!("`{s}` is not a number")))
    }

    /// A required count of column `i` named `col`.
    fn req_count_at(&self, i: Option<usize>, col: &str) -> Result<u64, BadInput> {
        let s = self.text_at(i).trim();
        if s.is_empty() {
            return Err(self.err(col, "empty, but required"));
        }
        s.parse::<u64>()
            .map_err(|_| self.err(col, &format!("`{s}` is not a count")))
    }

    fn rgb(&self, prefix: &str) -> Result<[Option<f64>; 3], BadInput> {
        Ok([
            self.f64(&format!("{prefix}_r"))?,
            self.f64(&format!("{prefix}_g"))?,
            self.f64(&format!("{prefix}_b"))?,
        ])
    }
}

/// The path of a required file, or bad input when it is missing.
fn required(dir: &Path, file: &str) -> Result<PathBuf, BadInput> {
    let p = dir.join(file);
    if !p.is_file() {
        return Err(bad(format!(
            "{}: missing; is {} a results directory written by `mediabench run`?",
            p.display(),
            dir.display()
        )));
    }
    Ok(p)
}

/// Reads the results directory `dir`: a run's (summary, timing,
/// references, trial-errors and manifest required) or an isolation
/// study's (stoprule.csv and manifest).
pub fn load(dir: &Path) -> Result<Results, BadInput> {
    if !dir.is_dir() {
        return Err(bad(format!("{}: not a directory", dir.display())));
    }
    let manifest_path = required(dir, layout::MANIFEST)?;
    let text = std::fs::read_to_string(&manifest_path)
        .map_err(|e| bad(format!("{}: cannot read: {e}", manifest_path.display())))?;
    let manifest: serde_json::Value = serde_json::from_str(&text).map_err(|e| {
        bad(format!(
            "{}: line {}: not JSON: {e}",
            manifest_path.display(),
            e.line()
        ))
    })?;
    if !manifest.is_object() {
        return Err(bad(format!(
            "{}: not a JSON object",
            manifest_path.display()
        )));
    }

    let optional = |file: &str| Some(dir.join(file)).filter(|p| p.is_file());
    // An isolation study's directory has its stoprule.csv and manifest only.
    let study = optional(layout::SUMMARY).is_none() && optional(layout::STOPRULE).is_some();
    let canonical = optional(layout::SUMMARY).is_none() && optional(layout::CANONICAL).is_some();
    // Every file the registry says the report needs for this kind of
    // directory must be there.
    let kind = outputs::RunKind {
        study,
        canonical,
        ..Default::default()
    };
    for f in outputs::FILES {
        if f.report == outputs::Need::Required && f.written.applies(&kind) {
            required(dir, f.name)?;
        }
    }
    let study = study || canonical;
    let (mut cells, has_sweeps, references, trials, trial_rows) = if study {
        (Vec::new(), false, Vec::new(), HashMap::new(), 0)
    } else {
        let timing = load_timing(&required(dir, layout::TIMING)?)?;
        let (mut cells, has_sweeps) = load_summary(&required(dir, layout::SUMMARY)?)?;
        for c in &mut cells {
            c.timing = timing.get(&c.cell).cloned();
        }
        let references = load_references(&required(dir, layout::REFERENCES)?)?;
        let (trials, rows) = load_trial_errors(&required(dir, layout::TRIAL_ERRORS)?)?;
        (cells, has_sweeps, references, trials, rows)
    };
    cells.shrink_to_fit();
    Ok(Results {
        dir: dir.to_path_buf(),
        manifest,
        cells,
        references,
        trials,
        trial_rows,
        has_sweeps,
        coverage: optional(layout::COVERAGE)
            .map(|p| load_coverage(&p))
            .transpose()?,
        stoprule: optional(layout::STOPRULE)
            .map(|p| load_stoprule(&p))
            .transpose()?,
        compare: optional(layout::COMPARE)
            .map(|p| load_compare(&p))
            .transpose()?,
        stability: optional(layout::STABILITY)
            .map(|p| load_stability(&p))
            .transpose()?,
        canonical: optional(layout::CANONICAL)
            .map(|p| load_canonical(&p, optional(layout::CANONICAL_TIMING).as_deref()))
            .transpose()?,
    })
}

fn load_summary(path: &Path) -> Result<(Vec<Cell>, bool), BadInput> {
    let mut t = Table::open(path, &["cell", "scene", "config", "status"])?;
    let has_sweeps = t.has("sweep_id");
    let has_settings = t.has("settings");
    let mut cells = Vec::new();
    t.each(|r| {
        let scene = r.req("scene")?;
        // The group comes from the scene's own tags, as the run wrote it;
        // never from a catalogue scene of the same name.
        let group = match r.text("group") {
            "" => OTHER_GROUP.to_string(),
            g => g.to_string(),
        };
        let sweep = Some(r.text("sweep_id"))
            .filter(|s| !s.is_empty())
            .map(|id| Sweep {
                id: id.to_string(),
                keyword: r.text("sweep_keyword").to_string(),
                value: r.text("sweep_value").to_string(),
            });
        let status = match r.text("status") {
            "ok" => Status::Ok,
            "rejected" => Status::Rejected,
            "" => return Err(r.err("status", "empty, but required")),
            s => Status::Other(s.to_string()),
        };
        let method = match r.text("method").trim() {
            "" => None,
            s => Some(
                s.parse::<u8>()
                    .ok()
                    .filter(|&m| crate::sampling::Method::from_number(m as i64).is_some())
                    .ok_or_else(|| {
                        r.err(
                            "method",
                            &format!(
                                "`{s}` is not a method value (1 to {})",
                                crate::sampling::Method::ALL.len()
                            ),
                        )
                    })?,
            ),
        };
        cells.push(Cell {
            cell: r.req("cell")?,
            scene,
            group,
            config: r.req("config")?,
            settings: has_settings.then(|| r.text("settings").to_string()),
            sweep,
            profile: r.text("profile").to_string(),
            pov_version: match r.text("pov_version") {
                "" => "none".to_string(),
                v => v.to_string(),
            },
            method,
            status,
            message: r.text("message").to_string(),
            trials: r.count("trials")?,
            nonfinite: r.count("nonfinite")?,
            truth: r.rgb("truth")?,
            rel_bias_rgb: r.rgb("rel_bias")?,
            bias_ci95: r.rgb("bias_ci95")?,
            rel_bias: r.f64("rel_bias")?,
            rel_rmse_rgb: r.rgb("rel_rmse")?,
            rel_rmse: r.f64("rel_rmse")?,
            samples_mean: r.f64("samples_mean")?,
            samples_p50: r.f64("samples_p50")?,
            samples_p95: r.f64("samples_p95")?,
            samples_max: r.f64("samples_max")?,
            stop_capped_share: r.f64("stop_capped_share")?,
            timing: None,
        });
        Ok(())
    })?;
    Ok((cells, has_sweeps))
}

fn load_timing(path: &Path) -> Result<HashMap<String, Timing>, BadInput> {
    let mut t = Table::open(path, &["cell", "ns_per_ray"])?;
    let mut out = HashMap::new();
    t.each(|r| {
        // A row without times (a run with timing_budget = 0) still names
        // its cell's cost; the report has no time for it.
        let Some(ns_per_ray) = r.f64("ns_per_ray")? else {
            return Ok(());
        };
        out.insert(
            r.req("cell")?,
            Timing {
                ns_per_ray,
                ns_per_ray_median: r.f64("ns_per_ray_median")?,
                efficiency: r.f64("efficiency")?,
            },
        );
        Ok(())
    })?;
    Ok(out)
}

fn load_references(path: &Path) -> Result<Vec<Reference>, BadInput> {
    let mut t = Table::open(path, &["scene", "truth_r", "truth_g", "truth_b"])?;
    let mut out = Vec::new();
    t.each(|r| {
        let three = |p: &str| -> Result<[f64; 3], BadInput> {
            let v = r.rgb(p)?;
            Ok([
                v[0].unwrap_or(f64::NAN),
                v[1].unwrap_or(f64::NAN),
                v[2].unwrap_or(f64::NAN),
            ])
        };
        out.push(Reference {
            scene: r.req("scene")?,
            physics: r.text("physics").to_string(),
            truth: three("truth")?,
            error: three("error")?,
            how: r.text("how").to_string(),
        });
        Ok(())
    })?;
    Ok(out)
}

fn load_trial_errors(path: &Path) -> Result<(HashMap<String, CellTrials>, usize), BadInput> {
    let mut t = Table::open(path, &["cell", "trial", "samples"])?;
    let mut out: HashMap<String, CellTrials> = HashMap::new();
    let mut rows = 0;
    // Rows come in cell order: keep the current cell's entry at hand.
    let mut current: Option<(String, CellTrials)> = None;
    // Columns by position: the rows are many.
    let (cell_at, trial_at, samples_at) =
        (t.column("cell"), t.column("trial"), t.column("samples"));
    const SQ: [&str; 3] = ["sq_err_r", "sq_err_g", "sq_err_b"];
    let sq_at = SQ.map(|c| t.column(c));
    t.each(|r| {
        rows += 1;
        let cell = r.text_at(cell_at);
        if cell.is_empty() {
            return Err(r.err("cell", "empty, but required"));
        }
        if !r.text_at(trial_at).trim().is_empty() {
            r.req_count_at(trial_at, "trial")?;
        }
        // Empty for an engine's pixel (POV-Ray counts samples per image).
        let samples = if r.text_at(samples_at).trim().is_empty() {
            None
        } else {
            Some(r.req_count_at(samples_at, "samples")?)
        };
        let mut sq = [None; 3];
        for c in 0..3 {
            sq[c] = r.f64_at(sq_at[c], SQ[c])?;
        }
        if current.as_ref().is_none_or(|(c, _)| c != cell) {
            if let Some((c, v)) = current.take() {
                out.entry(c).or_default().merge(v);
            }
            current = Some((cell.to_string(), CellTrials::default()));
        }
        let (_, cur) = current.as_mut().expect("set above");
        if let Some(n) = samples {
            *cur.samples.entry(n).or_insert(0) += 1;
        }
        cur.trials += 1;
        if sq.iter().all(Option::is_none) {
            cur.nonfinite += 1;
        }
        if let [Some(a), Some(b), Some(c)] = sq {
            let v = [a, b, c];
            if v.iter().all(|x| x.is_finite()) {
                cur.sq_n += 1;
                for k in 0..3 {
                    cur.sq_sum[k] += v[k];
                    for j in 0..3 {
                        cur.sq_cross[k][j] += v[k] * v[j];
                    }
                }
            }
        }
        Ok(())
    })?;
    if let Some((c, v)) = current.take() {
        out.entry(c).or_default().merge(v);
    }
    Ok((out, rows))
}

impl CellTrials {
    fn merge(&mut self, other: CellTrials) {
        for (v, n) in other.samples {
            *self.samples.entry(v).or_insert(0) += n;
        }
        self.trials += other.trials;
        self.nonfinite += other.nonfinite;
        self.sq_n += other.sq_n;
        for k in 0..3 {
            self.sq_sum[k] += other.sq_sum[k];
            for j in 0..3 {
                self.sq_cross[k][j] += other.sq_cross[k][j];
            }
        }
    }
}

fn load_coverage(path: &Path) -> Result<Vec<CoverageRow>, BadInput> {
    let mut t = Table::open(
        path,
        &["config", "confidence", "measure", "channel", "rate"],
    )?;
    let mut out = Vec::new();
    t.each(|r| {
        out.push(CoverageRow {
            cell: r.text("cell").to_string(),
            scene: r.text("scene").to_string(),
            config: r.req("config")?,
            profile: r.text("profile").to_string(),
            method: r.text("method").to_string(),
            confidence: r.req_f64("confidence")?,
            measure: r.req("measure")?,
            channel: r.req("channel")?,
            events: r.f64("events")?.unwrap_or(0.0),
            covered: r.f64("covered")?.unwrap_or(0.0),
            rate: r.f64("rate")?,
            wilson_lo: r.f64("wilson_lo")?,
            wilson_hi: r.f64("wilson_hi")?,
        });
        Ok(())
    })?;
    Ok(out)
}

fn load_stoprule(path: &Path) -> Result<Vec<StopRuleRow>, BadInput> {
    let mut t = Table::open(path, &["family", "confidence", "rule", "rate"])?;
    let mut out = Vec::new();
    t.each(|r| {
        let capped = match (
            r.text("n_opt").trim().parse::<f64>(),
            r.text("max").trim().parse::<u32>(),
        ) {
            (Ok(n_opt), Ok(max)) => crate::coverage::capped(n_opt, max),
            _ => r.text("flag") == "capped",
        };
        out.push(StopRuleRow {
            capped,
            family: r.req("family")?,
            n_opt: r.text("n_opt").to_string(),
            min: r.text("min").to_string(),
            max: r.text("max").to_string(),
            confidence: r.req_f64("confidence")?,
            rule: r.req("rule")?,
            trials: r.f64("trials")?,
            covered: r.f64("covered")?,
            measure: r.text("measure").to_string(),
            rate: r.f64("rate")?,
            wilson_lo: r.f64("wilson_lo")?,
            wilson_hi: r.f64("wilson_hi")?,
            samples_mean: r.f64("samples_mean")?,
        });
        Ok(())
    })?;
    Ok(out)
}

fn load_canonical(path: &Path, timing: Option<&Path>) -> Result<Vec<CanonicalRow>, BadInput> {
    let key = |r: &Row| -> String {
        [
            "profile",
            "estimator",
            "mode",
            "row",
            "col",
            "t_target",
            "r",
        ]
        .map(|c| r.text(c))
        .join("/")
    };
    let mut ns: HashMap<String, Option<f64>> = HashMap::new();
    if let Some(tp) = timing {
        let mut t = Table::open(tp, &["profile", "estimator", "mode", "ns_per_estimate"])?;
        t.each(|r| {
            ns.insert(key(r), r.f64("ns_per_estimate")?);
            Ok(())
        })?;
    }
    let mut t = Table::open(
        path,
        &[
            "profile",
            "estimator",
            "mode",
            "t_target",
            "r",
            "truth",
            "var_lookups",
        ],
    )?;
    let mut out = Vec::new();
    t.each(|r| {
        out.push(CanonicalRow {
            profile: r.req("profile")?,
            estimator: r.req("estimator")?,
            mode: r.req("mode")?,
            row: r.count("row")?,
            col: r.count("col")?,
            t_target: r.req_f64("t_target")?,
            r: r.req_f64("r")?,
            unbiased: r.text("unbiased") == "yes",
            majorant: r.f64("majorant")?,
            bounds: r.text("bounds") == "yes",
            truth: r.req_f64("truth")?,
            estimates: r.count("estimates")?,
            mean: r.f64("mean")?,
            variance: r.f64("variance")?,
            se: r.f64("se")?,
            lookups_per_estimate: r.f64("lookups_per_estimate")?,
            var_lookups: r.f64("var_lookups")?,
            z: r.f64("z")?,
            budget_hits: r.count("budget_hits")?,
            ns_per_estimate: ns.get(&key(r)).copied().flatten(),
        });
        Ok(())
    })?;
    Ok(out)
}

fn load_stability(path: &Path) -> Result<Vec<StabilityRow>, BadInput> {
    let mut t = Table::open(path, &["cell", "issues", "verdict"])?;
    let mut out = Vec::new();
    t.each(|r| {
        out.push(StabilityRow {
            cell: r.req("cell")?,
            issues: r
                .text("issues")
                .split(';')
                .filter(|s| !s.is_empty())
                .map(str::to_string)
                .collect(),
            verdict: r.text("verdict").to_string(),
            behaviour: r.text("behaviour").to_string(),
        });
        Ok(())
    })?;
    Ok(out)
}

fn load_compare(path: &Path) -> Result<Vec<CompareRow>, BadInput> {
    let mut t = Table::open(path, &["cell", "metric", "verdict"])?;
    let mut out = Vec::new();
    t.each(|r| {
        out.push(CompareRow {
            cell: r.req("cell")?,
            metric: r.req("metric")?,
            base: r.text("base").to_string(),
            cand: r.text("cand").to_string(),
            change: r.text("change").to_string(),
            p_value: r.text("p_value").to_string(),
            p_adjusted: r.text("p_adjusted").to_string(),
            verdict: r.req("verdict")?,
        });
        Ok(())
    })?;
    Ok(out)
}

impl Results {
    /// The experiment's name (from the manifest, else the directory's).
    pub fn experiment(&self) -> String {
        self.manifest
            .get("experiment")
            .and_then(|v| v.as_str())
            .map(str::to_string)
            .unwrap_or_else(|| {
                self.dir
                    .file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_default()
            })
    }

    /// Scene names in first-seen order.
    pub fn scenes(&self) -> Vec<String> {
        unique(self.cells.iter().map(|c| c.scene.clone()))
    }

    /// Configuration labels in first-seen order.
    pub fn configs(&self) -> Vec<String> {
        unique(self.cells.iter().map(|c| c.config.clone()))
    }

    /// Scene groups in [`GROUP_TAGS`] order (then `other`), each with its
    /// scenes in first-seen order.
    pub fn groups(&self) -> Vec<(String, Vec<String>)> {
        let mut by: BTreeMap<(usize, String), (String, Vec<String>)> = BTreeMap::new();
        for c in &self.cells {
            let rank = crate::scene::group::rank(&c.group);
            let e = by
                .entry((rank, c.group.clone()))
                .or_insert_with(|| (c.group.clone(), Vec::new()));
            if !e.1.contains(&c.scene) {
                e.1.push(c.scene.clone());
            }
        }
        by.into_values().collect()
    }
}

/// The distinct items of `it`, in first-seen order.
pub fn unique(it: impl Iterator<Item = String>) -> Vec<String> {
    let mut seen = std::collections::HashSet::new();
    it.filter(|s| seen.insert(s.clone())).collect()
}
