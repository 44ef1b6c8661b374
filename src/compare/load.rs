//! Loading one results directory for a comparison.
//!
//! compare reads the files the registry ([`crate::report::outputs`])
//! marks for it: summary.csv, trial-errors.csv, timing.csv and, when
//! present, coverage.csv; nothing depends on `--raw` (trials.csv). A
//! manifest.json, when present, is read for the experiment name, the shard
//! and the host, and only to check that two directories belong together.

use super::CompareError;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// One row of coverage.csv: how often an interval covered the truth.
#[derive(Clone, Debug, PartialEq)]
pub struct CoverageRow {
    /// What was covered (the coverage table's `measure`).
    pub measure: String,
    /// The channel (`r`, `g`, `b` or as the table names it).
    pub channel: String,
    /// Events counted.
    pub events: u64,
    /// Events whose interval covered the truth.
    pub covered: u64,
    /// The nominal coverage (the table's `confidence`), when given.
    pub confidence: Option<f64>,
}

/// Everything compare needs of one cell.
#[derive(Clone, Debug, Default)]
pub struct CellData {
    /// `scene/label`.
    pub id: String,
    /// What the cell is matched on across runs: `scene/BASE`, its base
    /// label without the profile part (summary.csv's `config_base`, or
    /// `config` up to its `@`); the id when the table has neither.
    pub key: String,
    /// summary.csv's `profile` (empty when the table has none).
    pub profile: String,
    /// summary.csv's `method` (empty when rejected).
    pub method: String,
    /// `ok`, `rejected`, `failed`.
    pub status: String,
    /// summary.csv's `message`.
    pub message: String,
    /// summary.csv's `engine`: the engine that rendered the cell, empty
    /// for the model's cells.
    pub engine: String,
    /// Trials run.
    pub trials: u64,
    /// Trials with a non-finite estimate.
    pub nonfinite: u64,
    /// Truth per channel.
    pub truth: [Option<f64>; 3],
    /// Bias (mean − truth) per channel.
    pub bias: [Option<f64>; 3],
    /// Standard deviation of the estimates per channel.
    pub std: [Option<f64>; 3],
    /// Per finite trial: the squared error pooled over channels,
    /// mean over channels of sq_err/truth² (see [`CellData::relative`]).
    /// Empty until [`ResultsDir::with_trials`] reads the cell's trials.
    pub pooled_sq_err: Vec<f64>,
    /// True when [`CellData::pooled_sq_err`] is relative (some truth
    /// channel is non-zero); false when it is the absolute squared error
    /// averaged over channels (every truth channel is 0).
    pub relative: bool,
    /// View-ray media samples of every trial; empty until
    /// [`ResultsDir::with_trials`] reads the cell's trials.
    pub samples: Vec<u64>,
    /// Where the cell's rows of trial-errors.csv are: byte ranges, one per
    /// block of consecutive rows (one when the file is in cell order).
    pub trial_ranges: Vec<(u64, u64)>,
    /// timing.csv's `batch_ns_per_ray`, when the cell has a timing row.
    pub batch_ns: Option<Vec<f64>>,
    /// timing.csv's `batch_ref_per_ray` (time per ray in units of the
    /// reference workload), when the file has it.
    pub batch_ref: Option<Vec<f64>>,
    /// timing.csv's `batch_ref_ns` (the reference's CPU ns per unit).
    pub ref_ns: Option<Vec<f64>>,
    /// timing.csv's `engine_ns_per_ray`: an engine cell's time per ray,
    /// one estimate from its two timing renders (no batches).
    pub engine_ns: Option<f64>,
    /// The exact work of the cell's timing stream (timing.csv's cost
    /// columns), when the file has it.
    pub cost: Option<Cost>,
    /// coverage.csv's rows of this cell.
    pub coverage: Vec<CoverageRow>,
}

impl CellData {
    /// True when the cell ran (status `ok`).
    pub fn ran(&self) -> bool {
        self.status == "ok"
    }
}

/// The work of a cell's timing stream: counts over `rays` estimates
/// that every run of the same code repeats exactly.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Cost {
    pub rays: u64,
    pub samples: u64,
    pub density_evals: u64,
    pub light_evals: u64,
}

/// What manifest.json says, as far as compare cares.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ManifestInfo {
    pub experiment: Option<String>,
    pub shard: Option<String>,
    pub host: Option<String>,
    /// The run's command-line overrides, flag → value.
    pub overrides: std::collections::BTreeMap<String, String>,
}

/// One loaded results directory.
#[derive(Clone, Debug)]
pub struct ResultsDir {
    pub dir: PathBuf,
    /// Cells in summary.csv order.
    pub cells: Vec<CellData>,
    /// Cell id → position in `cells`.
    pub index: HashMap<String, usize>,
    /// True when the directory has a coverage.csv.
    pub has_coverage: bool,
    /// manifest.json, when present.
    pub manifest: Option<ManifestInfo>,
    /// trial-errors.csv's `samples` and `sq_err_*` columns.
    trial_cols: (usize, [usize; 3]),
}

impl ResultsDir {
    /// The run's command-line overrides (none without a manifest).
    pub fn overrides(&self) -> std::collections::BTreeMap<String, String> {
        self.manifest
            .as_ref()
            .map(|m| m.overrides.clone())
            .unwrap_or_default()
    }

    /// Cell `k` with its per-trial data read from trial-errors.csv: one
    /// cell's trials in memory at a time, whatever the run's size. The
    /// rows were checked when the directory was loaded.
    pub fn with_trials(&self, k: usize) -> Result<CellData, CompareError> {
        use std::io::{Read, Seek, SeekFrom};
        let mut d = self.cells[k].clone();
        let path = self.dir.join(TRIAL_ERRORS);
        let io = |e: std::io::Error| CompareError::Io {
            path: path.clone(),
            source: e,
        };
        let mut f = std::fs::File::open(&path).map_err(io)?;
        let (samples, sq) = self.trial_cols;
        // The cell's trials (summary.csv's count, and never more than its
        // rows could hold: a row has more than 8 bytes), not a doubling
        // vector's slack.
        let bytes: u64 = self.cells[k].trial_ranges.iter().map(|r| r.1 - r.0).sum();
        let rows = d.trials.min(bytes / 8) as usize;
        d.samples.reserve_exact(rows);
        d.pooled_sq_err
            .reserve_exact(rows.saturating_sub(d.nonfinite as usize));
        let mut rec = csv::StringRecord::new();
        for &(start, end) in &self.cells[k].trial_ranges {
            f.seek(SeekFrom::Start(start)).map_err(io)?;
            let mut rdr = csv::ReaderBuilder::new()
                .has_headers(false)
                .from_reader((&mut f).take(end - start));
            while rdr
                .read_record(&mut rec)
                .map_err(|e| bad(format!("{}: {e}", path.display())))?
            {
                let (s, e) = trial_fields(&path, 0, &rec, samples, sq)?;
                if let Some(s) = s {
                    d.samples.push(s);
                }
                if e.iter().all(Option::is_some) {
                    d.pooled_sq_err
                        .push(pool(&e.map(Option::unwrap), &d.truth, d.relative));
                }
            }
        }
        Ok(d)
    }

    /// The cell with id `id`.
    pub fn get(&self, id: &str) -> Option<&CellData> {
        self.index.get(id).map(|&i| &self.cells[i])
    }

    /// The position of cell `id`, named at `path:line` of a file read after
    /// summary.csv; an error when summary.csv does not list it.
    fn position(&self, path: &Path, line: u64, id: &str) -> Result<usize, CompareError> {
        self.index.get(id).copied().ok_or_else(|| {
            bad(format!(
                "{}:{line}: cell `{id}` is not in summary.csv",
                path.display()
            ))
        })
    }
}

use crate::report::outputs::{self, Need};

/// File names compare reads (the registry's entries with `compare` set).
pub const SUMMARY: &str = crate::report::layout::SUMMARY;
pub const TRIAL_ERRORS: &str = crate::report::layout::TRIAL_ERRORS;
pub const TIMING: &str = crate::report::layout::TIMING;
pub const COVERAGE: &str = crate::report::layout::COVERAGE;
pub const MANIFEST: &str = crate::report::layout::MANIFEST;

fn bad(msg: String) -> CompareError {
    CompareError::Input(msg)
}

/// A CSV table with named columns.
struct Table {
    path: PathBuf,
    headers: csv::StringRecord,
    reader: csv::Reader<std::fs::File>,
}

impl Table {
    fn open(path: &Path) -> Result<Table, CompareError> {
        let file = std::fs::File::open(path).map_err(|e| {
            if e.kind() == std::io::ErrorKind::NotFound {
                bad(format!("{}: no such file", path.display()))
            } else {
                CompareError::Io {
                    path: path.to_path_buf(),
                    source: e,
                }
            }
        })?;
        let mut reader = csv::Reader::from_reader(file);
        let headers = reader
            .headers()
            .map_err(|e| bad(format!("{}: cannot read the header: {e}", path.display())))?
            .clone();
        Ok(Table {
            path: path.to_path_buf(),
            headers,
            reader,
        })
    }

    /// The position of a required column.
    fn col(&self, name: &str) -> Result<usize, CompareError> {
        self.headers.iter().position(|h| h == name).ok_or_else(|| {
            bad(format!(
                "{}: no column `{name}` (not a mediabench results file?)",
                self.path.display()
            ))
        })
    }

    /// Every record, with its line number.
    fn records(&mut self) -> Result<Vec<(u64, csv::StringRecord)>, CompareError> {
        let mut out = Vec::new();
        for rec in self.reader.records() {
            let rec = rec.map_err(|e| bad(format!("{}: {e}", self.path.display())))?;
            let line = rec.position().map(|p| p.line()).unwrap_or(0);
            out.push((line, rec));
        }
        Ok(out)
    }
}

/// Parses an optional number (empty → None).
fn opt_num(path: &Path, line: u64, col: &str, text: &str) -> Result<Option<f64>, CompareError> {
    if text.is_empty() {
        return Ok(None);
    }
    text.parse::<f64>().map(Some).map_err(|_| {
        bad(format!(
            "{}:{line}: column `{col}`: `{text}` is not a number",
            path.display()
        ))
    })
}

/// Parses a required count.
fn count(path: &Path, line: u64, col: &str, text: &str) -> Result<u64, CompareError> {
    text.parse::<u64>().map_err(|_| {
        bad(format!(
            "{}:{line}: column `{col}`: `{text}` is not a count",
            path.display()
        ))
    })
}

const CH: [&str; 3] = ["r", "g", "b"];

/// Loads the results directory `dir`.
pub fn load(dir: &Path) -> Result<ResultsDir, CompareError> {
    if !dir.is_dir() {
        return Err(bad(format!("{}: no such results directory", dir.display())));
    }
    let mut out = ResultsDir {
        dir: dir.to_path_buf(),
        cells: Vec::new(),
        index: HashMap::new(),
        has_coverage: false,
        manifest: None,
        trial_cols: (0, [0; 3]),
    };
    // The files the registry says compare reads, in its order (summary.csv
    // first: the others name its cells).
    for f in outputs::FILES.iter().filter(|f| f.compare != Need::Unused) {
        let p = dir.join(f.name);
        if f.compare == Need::Optional && !p.exists() {
            continue;
        }
        match f.name {
            SUMMARY => read_summary(&p, &mut out)?,
            TRIAL_ERRORS => read_trial_errors(&p, &mut out)?,
            TIMING => read_timing(&p, &mut out)?,
            COVERAGE => {
                read_coverage(&p, &mut out)?;
                out.has_coverage = true;
            }
            MANIFEST => out.manifest = read_manifest(&p)?,
            other => {
                unreachable!("the registry has compare read {other}, which it has no reader for")
            }
        }
    }
    Ok(out)
}

fn read_manifest(path: &Path) -> Result<Option<ManifestInfo>, CompareError> {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => {
            return Err(CompareError::Io {
                path: path.to_path_buf(),
                source: e,
            })
        }
    };
    let v: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| bad(format!("{}: not JSON: {e}", path.display())))?;
    let s = |k: &str| v.get(k).and_then(|x| x.as_str()).map(str::to_string);
    Ok(Some(ManifestInfo {
        experiment: s("experiment"),
        shard: s("shard"),
        host: s("host"),
        overrides: v
            .get("overrides")
            .and_then(|o| o.as_object())
            .map(|o| {
                o.iter()
                    .map(|(k, x)| (k.clone(), x.as_str().unwrap_or_default().to_string()))
                    .collect()
            })
            .unwrap_or_default(),
    }))
}

fn read_summary(path: &Path, out: &mut ResultsDir) -> Result<(), CompareError> {
    let mut t = Table::open(path)?;
    let cell = t.col("cell")?;
    let status = t.col("status")?;
    let method = t.col("method")?;
    let message = t.col("message")?;
    let trials = t.col("trials")?;
    let nonfinite = t.col("nonfinite")?;
    let optional = |name: &str| t.headers.iter().position(|h| h == name);
    let (scene, config, config_base, profile) = (
        optional("scene"),
        optional("config"),
        optional("config_base"),
        optional("profile"),
    );
    let engine = optional("engine");
    let mut truth = [0; 3];
    let mut bias = [0; 3];
    let mut std = [0; 3];
    for c in 0..3 {
        truth[c] = t.col(&format!("truth_{}", CH[c]))?;
        bias[c] = t.col(&format!("bias_{}", CH[c]))?;
        std[c] = t.col(&format!("std_{}", CH[c]))?;
    }
    for (line, rec) in t.records()? {
        let get = |i: usize| rec.get(i).unwrap_or("");
        let id = get(cell).to_string();
        if out.index.contains_key(&id) {
            return Err(bad(format!(
                "{}:{line}: cell `{id}` appears twice",
                path.display()
            )));
        }
        let field = |i: Option<usize>| i.map(get).filter(|v| !v.is_empty());
        let base = field(config_base).map(str::to_string).or_else(|| {
            field(config).map(|c| {
                c.rsplit_once(crate::experiment::spec::PROFILE_SEPARATOR)
                    .map_or(c, |(b, _)| b)
                    .to_string()
            })
        });
        let engine = field(engine).unwrap_or_default().to_string();
        let key = match (field(scene), base) {
            // An engine's cell pairs only with the same engine's.
            (Some(sc), Some(b)) if !engine.is_empty() => format!("{sc}/{b}@{engine}"),
            (Some(sc), Some(b)) => format!("{sc}/{b}"),
            _ => id.clone(),
        };
        let mut d = CellData {
            id: id.clone(),
            key,
            profile: field(profile).unwrap_or_default().to_string(),
            method: get(method).to_string(),
            status: get(status).to_string(),
            message: get(message).to_string(),
            engine,
            ..Default::default()
        };
        if d.ran() {
            d.trials = count(path, line, "trials", get(trials))?;
            d.nonfinite = count(path, line, "nonfinite", get(nonfinite))?;
            for c in 0..3 {
                let name = |p: &str| format!("{p}_{}", CH[c]);
                d.truth[c] = opt_num(path, line, &name("truth"), get(truth[c]))?;
                d.bias[c] = opt_num(path, line, &name("bias"), get(bias[c]))?;
                d.std[c] = opt_num(path, line, &name("std"), get(std[c]))?;
            }
            if d.truth.iter().any(Option::is_none) {
                return Err(bad(format!(
                    "{}:{line}: cell `{id}` ran but has no truth",
                    path.display()
                )));
            }
            d.relative = d.truth.iter().flatten().any(|&x| x != 0.0);
        }
        out.index.insert(id, out.cells.len());
        out.cells.push(d);
    }
    Ok(())
}

/// One trial-errors.csv record's samples and squared errors.
fn trial_fields(
    path: &Path,
    line: u64,
    rec: &csv::StringRecord,
    samples: usize,
    sq: [usize; 3],
) -> Result<(Option<u64>, [Option<f64>; 3]), CompareError> {
    let get = |i: usize| rec.get(i).unwrap_or("");
    // Empty for an engine's pixel (POV-Ray counts samples per image).
    let n = match get(samples).trim() {
        "" => None,
        t => Some(count(path, line, "samples", t)?),
    };
    // The column names are constants: this runs once per trial and side.
    const SQ_ERR: [&str; 3] = ["sq_err_r", "sq_err_g", "sq_err_b"];
    let mut e = [None; 3];
    for c in 0..3 {
        e[c] = opt_num(path, line, SQ_ERR[c], get(sq[c]))?;
    }
    Ok((n, e))
}

/// Checks trial-errors.csv row by row and notes where each cell's rows
/// are, holding one record at a time; [`ResultsDir::with_trials`] reads a
/// cell's rows when its tests need them.
fn read_trial_errors(path: &Path, out: &mut ResultsDir) -> Result<(), CompareError> {
    let mut t = Table::open(path)?;
    let cell = t.col("cell")?;
    let samples = t.col("samples")?;
    let mut sq = [0; 3];
    for c in 0..3 {
        sq[c] = t.col(&format!("sq_err_{}", CH[c]))?;
    }
    out.trial_cols = (samples, sq);
    let mut counts = vec![0u64; out.cells.len()];
    // The cell of the block being read, and where the block starts.
    let mut open: Option<(usize, u64)> = None;
    let mut rec = csv::StringRecord::new();
    loop {
        let more = t
            .reader
            .read_record(&mut rec)
            .map_err(|e| bad(format!("{}: {e}", t.path.display())))?;
        let byte = rec.position().map(|p| p.byte()).unwrap_or(0);
        if !more {
            if let Some((k, start)) = open.take() {
                let end = t.reader.position().byte();
                out.cells[k].trial_ranges.push((start, end));
            }
            break;
        }
        let line = rec.position().map(|p| p.line()).unwrap_or(0);
        let id = rec.get(cell).unwrap_or("");
        // Rows come in blocks of one cell: look the id up when it changes.
        let k = match open {
            Some((j, _)) if out.cells[j].id == id => j,
            _ => out.position(path, line, id)?,
        };
        let d = &out.cells[k];
        if !d.ran() {
            return Err(bad(format!(
                "{}:{line}: cell `{id}` has trials but summary.csv says it is {}",
                path.display(),
                d.status
            )));
        }
        trial_fields(path, line, &rec, samples, sq)?;
        counts[k] += 1;
        match open {
            Some((j, _)) if j == k => {}
            _ => {
                if let Some((j, start)) = open.take() {
                    out.cells[j].trial_ranges.push((start, byte));
                }
                open = Some((k, byte));
            }
        }
    }
    for (d, &n) in out.cells.iter().zip(&counts) {
        if d.ran() && n != d.trials {
            return Err(bad(format!(
                "{}: cell `{}` has {} trials, summary.csv says {}",
                path.display(),
                d.id,
                n,
                d.trials
            )));
        }
    }
    Ok(())
}

/// One trial's squared error pooled over channels: the mean over channels
/// with a non-zero truth of sq_err/truth², or, when every truth channel is
/// 0, the mean absolute squared error.
pub fn pool(sq: &[f64; 3], truth: &[Option<f64>; 3], relative: bool) -> f64 {
    if !relative {
        return sq.iter().sum::<f64>() / 3.0;
    }
    let mut sum = 0.0;
    let mut k = 0;
    for c in 0..3 {
        let t = truth[c].unwrap_or(0.0);
        if t != 0.0 {
            sum += sq[c] / (t * t);
            k += 1;
        }
    }
    sum / k as f64
}

/// A `;`-separated list of finite values in column `col` (empty: none).
fn finite_list(path: &Path, line: u64, col: &str, text: &str) -> Result<Vec<f64>, CompareError> {
    if text.is_empty() {
        return Ok(Vec::new());
    }
    text.split(';')
        .map(|x| {
            opt_num(path, line, col, x)
                .map(|o| o.unwrap_or(f64::NAN))
                .and_then(|v| {
                    if v.is_finite() {
                        Ok(v)
                    } else {
                        Err(bad(format!(
                            "{}:{line}: column `{col}`: `{x}` is not a finite time",
                            path.display()
                        )))
                    }
                })
        })
        .collect()
}

fn read_timing(path: &Path, out: &mut ResultsDir) -> Result<(), CompareError> {
    let mut t = Table::open(path)?;
    let cell = t.col("cell")?;
    let batches = t.col("batch_ns_per_ray")?;
    // Files before the timing phase had neither.
    let optional = |name: &str| t.headers.iter().position(|h| h == name);
    let refs = optional("batch_ref_per_ray");
    let ref_ns = optional("batch_ref_ns");
    let engine_ns = optional("engine_ns_per_ray");
    let cost_cols = [
        optional("cost_rays"),
        optional("cost_samples"),
        optional("cost_density_evals"),
        optional("cost_light_evals"),
    ];
    for (line, rec) in t.records()? {
        let get = |i: usize| rec.get(i).unwrap_or("");
        let id = get(cell);
        let k = out.position(path, line, id)?;
        let d = &mut out.cells[k];
        d.batch_ns = Some(finite_list(path, line, "batch_ns_per_ray", get(batches))?);
        if let Some(i) = refs {
            d.batch_ref = Some(finite_list(path, line, "batch_ref_per_ray", get(i))?);
        }
        if let Some(i) = ref_ns {
            d.ref_ns = Some(finite_list(path, line, "batch_ref_ns", get(i))?);
        }
        if let Some(i) = engine_ns {
            d.engine_ns = match finite_list(path, line, "engine_ns_per_ray", get(i))?[..] {
                [] => None,
                [v] => Some(v),
                _ => {
                    return Err(bad(format!(
                        "{}:{line}: column `engine_ns_per_ray`: `{}` is not one time",
                        path.display(),
                        get(i)
                    )))
                }
            };
        }
        if let [Some(r), Some(s), Some(de), Some(l)] = cost_cols {
            if !get(r).is_empty() {
                let n = |i: usize, name: &str| count(path, line, name, get(i));
                d.cost = Some(Cost {
                    rays: n(r, "cost_rays")?,
                    samples: n(s, "cost_samples")?,
                    density_evals: n(de, "cost_density_evals")?,
                    light_evals: n(l, "cost_light_evals")?,
                });
            }
        }
    }
    Ok(())
}

fn read_coverage(path: &Path, out: &mut ResultsDir) -> Result<(), CompareError> {
    let mut t = Table::open(path)?;
    let cell = t.col("cell")?;
    let measure = t.col("measure")?;
    let channel = t.col("channel")?;
    let events = t.col("events")?;
    let covered = t.col("covered")?;
    let confidence = t.col("confidence")?;
    for (line, rec) in t.records()? {
        let get = |i: usize| rec.get(i).unwrap_or("");
        let id = get(cell);
        let k = out.position(path, line, id)?;
        // Empty counts mean the row does not apply to the cell.
        if get(events).is_empty() || get(covered).is_empty() {
            continue;
        }
        let row = CoverageRow {
            measure: get(measure).to_string(),
            channel: get(channel).to_string(),
            events: count(path, line, "events", get(events))?,
            covered: count(path, line, "covered", get(covered))?,
            confidence: opt_num(path, line, "confidence", get(confidence))?,
        };
        if row.covered > row.events {
            return Err(bad(format!(
                "{}:{line}: covered {} exceeds events {}",
                path.display(),
                row.covered,
                row.events
            )));
        }
        let d = &mut out.cells[k];
        if d.coverage
            .iter()
            .any(|r| r.measure == row.measure && r.channel == row.channel)
        {
            return Err(bad(format!(
                "{}:{line}: cell `{id}` has two rows for measure `{}` channel `{}`",
                path.display(),
                row.measure,
                row.channel
            )));
        }
        d.coverage.push(row);
    }
    Ok(())
}
