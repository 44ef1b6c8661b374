//! The CSV tables of a run: summary, timing, references, and the streamed
//! per-trial files. Column sets come from the plan ([`super::columns`]).

use super::columns::{self, header, Column};
use super::number::{num, opt, push_num};
use crate::experiment::runner::{CellResult, TrialRow, TrialSink};
use crate::experiment::truth::Truth;
use crate::experiment::{CellPlan, CellStatus, RunPlan};
use crate::fsutil::temp_path;
use crate::stats::CellSummary;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// A CSV file written to a temporary name and renamed into place when
/// finished.
pub struct CsvFile {
    path: PathBuf,
    tmp: PathBuf,
    w: csv::Writer<BufWriter<File>>,
    header: Vec<&'static str>,
    /// Every column the file declares (present in this plan or not).
    declared: &'static [Column],
}

impl CsvFile {
    /// Creates `path` (via its temporary) with the given columns.
    pub fn create(
        path: &Path,
        list: &'static [Column],
        cols: &crate::experiment::Columns,
    ) -> std::io::Result<CsvFile> {
        let tmp = temp_path(path);
        let mut w = csv::Writer::from_writer(BufWriter::new(File::create(&tmp)?));
        let header = header(list, cols);
        w.write_record(&header)?;
        Ok(CsvFile {
            path: path.to_path_buf(),
            tmp,
            w,
            header,
            declared: list,
        })
    }

    /// Writes one row given as column → value; missing columns are empty,
    /// and declared columns outside the plan's column set are left out. A
    /// column the file does not declare is refused: every column is
    /// declared once, in [`super::columns`] (and docs/columns.md).
    pub fn row(&mut self, values: &BTreeMap<&'static str, String>) -> std::io::Result<()> {
        if let Some(k) = values
            .keys()
            .find(|k| !self.declared.iter().any(|c| c.name == **k))
        {
            return Err(std::io::Error::new(
                std::io::ErrorKind::InvalidInput,
                format!(
                    "{}: column `{k}` is not declared for this file (src/report/columns.rs)",
                    self.path.display()
                ),
            ));
        }
        let rec: Vec<&str> = self
            .header
            .iter()
            .map(|h| values.get(h).map(String::as_str).unwrap_or(""))
            .collect();
        self.w.write_record(&rec)?;
        Ok(())
    }

    /// Flushes, syncs and renames into place.
    pub fn finish(self) -> std::io::Result<()> {
        let inner = self
            .w
            .into_inner()
            .map_err(|e| std::io::Error::other(e.to_string()))?;
        let file = inner.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()?;
        std::fs::rename(&self.tmp, &self.path)
    }
}

fn put3(row: &mut BTreeMap<&'static str, String>, names: [&'static str; 3], v: [f64; 3]) {
    for (n, x) in names.into_iter().zip(v) {
        row.insert(n, num(x));
    }
}

fn put3o(row: &mut BTreeMap<&'static str, String>, names: [&'static str; 3], v: [Option<f64>; 3]) {
    for (n, x) in names.into_iter().zip(v) {
        row.insert(n, opt(x));
    }
}

/// The identification columns of a cell's row.
fn ident(plan: &RunPlan, cell: &CellPlan) -> BTreeMap<&'static str, String> {
    let cfg = &plan.experiment.configs[cell.config];
    let mut row = BTreeMap::new();
    row.insert("cell", cell.id.clone());
    let scene = &plan.experiment.scenes[cell.scene];
    row.insert("scene", scene.name.clone());
    row.insert("config", cfg.label.clone());
    row.insert("config_base", cfg.base());
    if let Some(sw) = &cfg.sweep {
        row.insert("sweep_id", sw.id.clone());
        row.insert("sweep_keyword", sw.keyword.clone());
        row.insert("sweep_value", sw.value.clone());
    }
    row.insert("profile", cfg.method.profile.to_string());
    row.insert("pov_version", cfg.method.pov_version.to_string());
    row
}

/// The keywords a configuration sets, as `key=value` in POV-Ray's keyword
/// order, separated by spaces (empty when it sets none).
pub fn settings_text(s: &crate::sampling::MediaSettings) -> String {
    let mut v: Vec<String> = Vec::new();
    let mut int = |k: &str, x: Option<i64>| {
        if let Some(x) = x {
            v.push(format!("{k}={x}"));
        }
    };
    int("intervals", s.intervals);
    match (s.samples_min, s.samples_max) {
        (Some(a), Some(b)) if a != b => v.push(format!("samples={a},{b}")),
        (Some(a), _) => v.push(format!("samples={a}")),
        _ => {}
    }
    let mut int = |k: &str, x: Option<i64>| {
        if let Some(x) = x {
            v.push(format!("{k}={x}"));
        }
    };
    int("method", s.method);
    int("aa_level", s.aa_level);
    for (k, x) in [
        ("aa_threshold", s.aa_threshold),
        ("jitter", s.jitter),
        ("ratio", s.ratio),
        ("confidence", s.confidence),
        ("variance", s.variance),
    ] {
        if let Some(x) = x {
            v.push(format!("{k}={x}"));
        }
    }
    v.join(" ")
}

/// One summary row.
pub fn summary_row(
    plan: &RunPlan,
    cell: &CellPlan,
    result: &CellResult,
    truth: Option<&Truth>,
) -> BTreeMap<&'static str, String> {
    let mut row = ident(plan, cell);
    // summary.csv's own identification columns: the scene's group and the
    // keywords the configuration sets.
    let cfg = &plan.experiment.configs[cell.config];
    let scene = &plan.experiment.scenes[cell.scene];
    row.insert("group", crate::scene::group::of(&scene.tags).to_string());
    row.insert("settings", settings_text(&cfg.method.settings));
    match (&cell.status, truth) {
        (CellStatus::Rejected(msg), _) => {
            row.insert("status", "rejected".into());
            row.insert("message", msg.clone());
            if let Some(e) = &cfg.engine {
                row.insert("engine", e.name.clone());
            }
        }
        (CellStatus::Ready(p), Some(truth)) => {
            let s = CellSummary::new(&result.acc, truth.rgb);
            row.insert("method", p.control().method.to_string());
            row.insert("status", "ok".into());
            row.insert("trials", s.trials.to_string());
            row.insert("nonfinite", s.nonfinite.to_string());
            put3(&mut row, ["truth_r", "truth_g", "truth_b"], s.truth);
            if s.finite > 0 {
                put3(&mut row, ["mean_r", "mean_g", "mean_b"], s.mean);
                put3(&mut row, ["bias_r", "bias_g", "bias_b"], s.bias);
                put3o(
                    &mut row,
                    ["rel_bias_r", "rel_bias_g", "rel_bias_b"],
                    s.rel_bias,
                );
                row.insert("rel_bias", opt(s.rel_bias_mean));
                put3(&mut row, ["rmse_r", "rmse_g", "rmse_b"], s.rmse);
                put3o(
                    &mut row,
                    ["rel_rmse_r", "rel_rmse_g", "rel_rmse_b"],
                    s.rel_rmse,
                );
                row.insert("rel_rmse", opt(s.rel_rmse_mean));
            }
            if s.finite > 1 {
                put3(
                    &mut row,
                    ["bias_ci95_r", "bias_ci95_g", "bias_ci95_b"],
                    s.bias_ci,
                );
                put3(&mut row, ["std_r", "std_g", "std_b"], s.std);
            }
            if let Some(x) = &result.external {
                // An engine's render: one media-sample total per image,
                // no per-pixel counts.
                row.insert("engine", x.engine.clone());
                row.insert("image", format!("{}x{}", x.width, x.height));
                row.insert("draws_per_pixel", num(x.draws_per_pixel()));
                row.insert("shared_trials", x.shared_trials.to_string());
                row.insert("quant_bound", num(crate::experiment::external::QUANT_BOUND));
                if let Some(note) = &x.exit_note {
                    row.insert("message", note.clone());
                }
                return row;
            }
            row.insert("samples_mean", num(s.samples_mean));
            row.insert("samples_p50", s.samples_p50.to_string());
            row.insert("samples_p95", s.samples_p95.to_string());
            row.insert("samples_max", s.samples_max.to_string());
            row.insert("intervals_per_ray", num(s.intervals_per_ray));
            row.insert("density_evals_per_ray", num(s.density_evals_per_ray));
            if plan.experiment.scenes[cell.scene].needs().media_lights > 0 {
                row.insert("light_evals_per_ray", num(s.light_evals_per_ray));
                row.insert("shadow_evals_per_ray", num(s.shadow_evals_per_ray));
                row.insert("shadow_samples_per_ray", num(s.shadow_samples_per_ray));
            }
            if p.stop_rule().is_some() && result.acc.stop_events > 0 {
                row.insert(
                    "stop_capped_share",
                    num(result.acc.capped as f64 / result.acc.stop_events as f64),
                );
            }
            if let Some(cov) = &result.coverage {
                use crate::coverage::Measure;
                row.insert("cov_events", cov.events.to_string());
                for (m, names) in [
                    (
                        Measure::Interval,
                        ["cov_interval", "cov_interval_lo", "cov_interval_hi"],
                    ),
                    (
                        Measure::Variance,
                        ["cov_variance", "cov_variance_lo", "cov_variance_hi"],
                    ),
                ] {
                    if let Some((rate, lo, hi)) = cov.rate(m, 3) {
                        row.insert(names[0], num(rate));
                        row.insert(names[1], num(lo));
                        row.insert(names[2], num(hi));
                    }
                }
            }
        }
        (CellStatus::Ready(_), None) => {
            row.insert("status", "failed".into());
            row.insert("message", "no reference value".into());
        }
    }
    row
}

/// Writes summary.csv.
pub fn write_summary(
    path: &Path,
    plan: &RunPlan,
    results: &[CellResult],
    truth: &dyn Fn(&CellPlan) -> Option<Truth>,
) -> std::io::Result<()> {
    let mut f = CsvFile::create(path, columns::SUMMARY, &plan.columns)?;
    for (cell, r) in plan.cells.iter().zip(results) {
        f.row(&summary_row(plan, cell, r, truth(cell).as_ref()))?;
    }
    f.finish()
}

/// Writes coverage.csv: for every cell with a stop rule, one row per
/// (measure, channel), in cell order (docs/coverage.md).
pub fn write_coverage(path: &Path, plan: &RunPlan, results: &[CellResult]) -> std::io::Result<()> {
    use crate::coverage::{Measure, CHANNELS};
    let mut f = CsvFile::create(path, columns::COVERAGE, &plan.columns)?;
    for (cell, r) in plan.cells.iter().zip(results) {
        let (Some(cov), Some(p)) = (&r.coverage, cell.plan()) else {
            continue;
        };
        let base = {
            let mut row = ident(plan, cell);
            row.insert("method", p.control().method.to_string());
            row.insert("confidence", num(cov.meta.confidence));
            row.insert("variance", num(cov.meta.variance));
            row.insert("events", cov.events.to_string());
            row.insert("excluded_events", cov.excluded.to_string());
            row.insert("half_width", num(cov.meta.half_width));
            row.insert("n_mean", opt(cov.n_mean()));
            row.insert(
                "n_p50",
                cov.n_quantile(0.5)
                    .map(|n| n.to_string())
                    .unwrap_or_default(),
            );
            row.insert(
                "n_p95",
                cov.n_quantile(0.95)
                    .map(|n| n.to_string())
                    .unwrap_or_default(),
            );
            row.insert(
                "n_max",
                cov.n_max().map(|n| n.to_string()).unwrap_or_default(),
            );
            row.insert("capped_share", opt(cov.share(cov.capped)));
            row.insert("degenerate_share", opt(cov.share(cov.degenerate)));
            row.insert("truth_error", num(cov.meta.truth_error));
            row.insert("n_opt", opt(cov.meta.n_opt));
            if cov.meta.capped() {
                row.insert("flag", "capped".into());
            }
            row.insert("note", cov.meta.note.clone());
            row
        };
        for m in Measure::ALL {
            for (ch, name) in CHANNELS.iter().enumerate() {
                let mut row = base.clone();
                row.insert("measure", m.name().into());
                row.insert("channel", (*name).into());
                row.insert("covered", cov.covered(m, ch).to_string());
                if let Some((rate, lo, hi)) = cov.rate(m, ch) {
                    row.insert("rate", num(rate));
                    row.insert("wilson_lo", num(lo));
                    row.insert("wilson_hi", num(hi));
                }
                if ch < 3 {
                    if let Some((b, ci)) = cov.bias(ch) {
                        row.insert("bias", num(b));
                        row.insert("bias_ci95", opt(ci));
                    }
                }
                f.row(&row)?;
            }
        }
    }
    f.finish()
}

/// Writes stoprule.csv, the isolation study's table: one row per (cell,
/// measure), in cell order.
pub fn write_stoprule(
    path: &Path,
    results: &[crate::coverage::study::StudyResult],
) -> std::io::Result<()> {
    use crate::coverage::Measure;
    let cols = crate::experiment::Columns::default();
    let mut f = CsvFile::create(path, columns::STOPRULE, &cols)?;
    for r in results {
        let c = &r.cell;
        let a = &r.acc;
        for m in Measure::ALL {
            let mut row = BTreeMap::new();
            row.insert("family", c.family.to_string());
            row.insert("n_opt", num(c.n_opt));
            row.insert("min", c.min.to_string());
            row.insert("max", c.max.to_string());
            row.insert("confidence", num(c.confidence));
            row.insert("rule", r.rule.clone());
            row.insert("trials", a.events.to_string());
            row.insert("measure", m.name().into());
            row.insert("covered", a.covered(m, 3).to_string());
            if let Some((rate, lo, hi)) = a.rate(m, 3) {
                row.insert("rate", num(rate));
                row.insert("wilson_lo", num(lo));
                row.insert("wilson_hi", num(hi));
                row.insert("shortfall", num(c.confidence - rate));
            }
            row.insert("samples_mean", opt(a.n_mean()));
            row.insert("capped_share", opt(a.share(a.capped)));
            row.insert(
                "samples_p50",
                a.n_quantile(0.5).map(|n| n.to_string()).unwrap_or_default(),
            );
            row.insert(
                "samples_p95",
                a.n_quantile(0.95)
                    .map(|n| n.to_string())
                    .unwrap_or_default(),
            );
            row.insert(
                "samples_max",
                a.n_max().map(|n| n.to_string()).unwrap_or_default(),
            );
            row.insert("degenerate_share", opt(a.share(a.degenerate)));
            if let Some((b, ci)) = a.bias(0) {
                row.insert("bias", num(b));
                row.insert("bias_ci95", opt(ci));
            }
            row.insert("variance", num(c.variance()));
            if c.capped() {
                row.insert("flag", "capped".into());
            }
            f.row(&row)?;
        }
    }
    f.finish()
}

/// Writes timing.csv: one row per cell that ran.
pub fn write_timing(
    path: &Path,
    plan: &RunPlan,
    results: &[CellResult],
    truth: &dyn Fn(&CellPlan) -> Option<Truth>,
) -> std::io::Result<()> {
    let mut f = CsvFile::create(path, columns::TIMING, &plan.columns)?;
    let list = |v: &mut dyn Iterator<Item = String>| v.collect::<Vec<_>>().join(";");
    for (cell, r) in plan.cells.iter().zip(results) {
        if cell.plan().is_none() {
            continue;
        }
        let t = &r.timing;
        let mut row = BTreeMap::new();
        row.insert("cell", cell.id.clone());
        if let Some(c) = t.cost {
            row.insert("cost_rays", c.rays.to_string());
            row.insert("cost_samples", c.samples.to_string());
            row.insert("cost_density_evals", c.density_evals.to_string());
            row.insert("cost_light_evals", c.light_evals.to_string());
            row.insert("cost_shadow_evals", c.shadow_evals.to_string());
        }
        if let Some(x) = r.external.as_ref().and_then(|x| x.timing.as_ref()) {
            // An engine cell's timing renders: POV-Ray's own trace time.
            row.insert("batches", "0".into());
            row.insert("rays", (x.pixels[0] + x.pixels[1]).to_string());
            row.insert("ns_per_ray", num(x.ns_per_ray));
            if let Some(tr) = truth(cell) {
                row.insert(
                    "efficiency",
                    opt(CellSummary::new(&r.acc, tr.rgb).efficiency(x.ns_per_ray)),
                );
            }
            row.insert("engine_pixels", format!("{};{}", x.pixels[0], x.pixels[1]));
            row.insert(
                "engine_trace_s",
                format!("{};{}", num(x.trace_s[0]), num(x.trace_s[1])),
            );
            row.insert("engine_startup_s", num(x.startup_s));
            row.insert("engine_ns_per_ray", num(x.ns_per_ray));
            row.insert("engine_harness_s", num(x.harness_s));
            row.insert("engine_harness_share", num(x.harness_share()));
            f.row(&row)?;
            continue;
        }
        row.insert("batches", t.batch_ns_per_ray.len().to_string());
        let rays: u64 = t.batch_rays.iter().sum();
        row.insert("rays", rays.to_string());
        if !t.batch_ns_per_ray.is_empty() {
            let total: f64 = t
                .batch_ns_per_ray
                .iter()
                .zip(&t.batch_rays)
                .map(|(ns, n)| ns * *n as f64)
                .sum();
            let ns = total / rays as f64;
            let mut sorted = t.batch_ns_per_ray.clone();
            sorted.sort_by(f64::total_cmp);
            let median = if sorted.len() % 2 == 1 {
                sorted[sorted.len() / 2]
            } else {
                0.5 * (sorted[sorted.len() / 2 - 1] + sorted[sorted.len() / 2])
            };
            row.insert("ns_per_ray", num(ns));
            row.insert("ns_per_ray_median", num(median));
            row.insert("ns_per_ray_min", num(sorted[0]));
            if let Some(tr) = truth(cell) {
                row.insert(
                    "efficiency",
                    opt(CellSummary::new(&r.acc, tr.rgb).efficiency(ns)),
                );
            }
            row.insert(
                "batch_ns_per_ray",
                list(&mut t.batch_ns_per_ray.iter().map(|x| num(*x))),
            );
            row.insert(
                "batch_rays",
                list(&mut t.batch_rays.iter().map(u64::to_string)),
            );
            row.insert(
                "batch_ref_ns",
                list(&mut t.batch_ref_ns.iter().map(|x| num(*x))),
            );
            row.insert(
                "batch_ref_per_ray",
                list(&mut t.batch_ref_per_ray.iter().map(|x| num(*x))),
            );
        }
        f.row(&row)?;
    }
    f.finish()
}

/// Writes references.csv from (scene, physics, truth) rows, sorted by
/// (scene, physics) so that the shards of a run merge by sorted union.
pub fn write_references(
    path: &Path,
    rows: &[(String, String, Truth)],
    cols: &crate::experiment::Columns,
) -> std::io::Result<()> {
    let mut rows: Vec<&(String, String, Truth)> = rows.iter().collect();
    rows.sort_by(|a, b| (&a.0, &a.1).cmp(&(&b.0, &b.1)));
    let mut f = CsvFile::create(path, columns::REFERENCES, cols)?;
    for (scene, physics, t) in rows {
        let mut row = BTreeMap::new();
        row.insert("scene", scene.clone());
        row.insert("physics", physics.clone());
        put3(&mut row, ["truth_r", "truth_g", "truth_b"], t.rgb);
        put3(&mut row, ["error_r", "error_g", "error_b"], t.error);
        put3(
            &mut row,
            ["transmittance_r", "transmittance_g", "transmittance_b"],
            t.transmittance,
        );
        row.insert("how", t.how.clone());
        f.row(&row)?;
    }
    f.finish()
}

/// Streams trial-errors.csv (always) and trials.csv (with `--raw`).
pub struct TrialFiles {
    dir: PathBuf,
    errors: LineFile,
    raw: Option<LineFile>,
}

impl TrialFiles {
    /// Creates the files in `dir`.
    pub fn create(
        dir: &Path,
        cols: &crate::experiment::Columns,
        raw: bool,
    ) -> std::io::Result<TrialFiles> {
        Ok(TrialFiles {
            dir: dir.to_path_buf(),
            errors: LineFile::create(
                &dir.join(super::layout::TRIAL_ERRORS),
                columns::TRIAL_ERRORS,
                cols,
            )?,
            raw: if raw {
                Some(LineFile::create(
                    &dir.join(super::layout::TRIALS),
                    columns::TRIALS,
                    cols,
                )?)
            } else {
                None
            },
        })
    }

    /// Finishes both files.
    pub fn finish(self) -> std::io::Result<()> {
        self.errors.finish()?;
        if let Some(r) = self.raw {
            r.finish()?;
        }
        Ok(())
    }
}

/// A CSV file written line by line from pre-formatted text, to a
/// temporary name renamed into place when finished (the per-trial files).
pub struct LineFile {
    path: PathBuf,
    tmp: PathBuf,
    w: BufWriter<File>,
}

impl LineFile {
    /// Creates `path` (via its temporary) and writes the header.
    pub fn create(
        path: &Path,
        list: &[Column],
        cols: &crate::experiment::Columns,
    ) -> std::io::Result<LineFile> {
        use std::io::Write;
        let tmp = temp_path(path);
        let mut w = BufWriter::new(File::create(&tmp)?);
        writeln!(w, "{}", header(list, cols).join(","))?;
        Ok(LineFile {
            path: path.to_path_buf(),
            tmp,
            w,
        })
    }

    /// Appends whole lines (each ending in its newline).
    pub fn append(&mut self, lines: &[u8]) -> std::io::Result<()> {
        use std::io::Write;
        self.w.write_all(lines)
    }

    /// Flushes, syncs and renames into place.
    pub fn finish(self) -> std::io::Result<()> {
        let file = self.w.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()?;
        std::fs::rename(&self.tmp, &self.path)
    }
}

impl TrialSink for TrialFiles {
    fn format(&self, cell: &CellPlan, rows: &[TrialRow]) -> Vec<Vec<u8>> {
        use std::fmt::Write;
        // The per-trial files are the large ones: lines are formatted
        // straight into the cell's buffers, in the fixed column order of
        // TRIAL_ERRORS and TRIALS, instead of through per-row maps.
        let id = csv_field(&cell.id);
        let mut errors = String::with_capacity(64 * rows.len());
        let mut raw = String::with_capacity(if self.raw.is_some() {
            160 * rows.len()
        } else {
            0
        });
        for r in rows {
            let e = &r.estimate;
            let _ = write!(errors, "{id},{}", r.trial);
            for c in 0..3 {
                errors.push(',');
                if e.is_finite() {
                    push_num(&mut errors, r.sq_err[c]);
                }
            }
            if r.given {
                // An engine's pixel: POV-Ray counts samples per image.
                errors.push_str(",\n");
            } else {
                let _ = writeln!(errors, ",{}", e.counters.samples);
            }
            if self.raw.is_some() && r.given {
                let _ = write!(raw, "{id},{},", r.trial);
                for v in e.radiance {
                    raw.push(',');
                    push_num(&mut raw, v);
                }
                raw.push_str(",,,,,,,,,\n");
            } else if self.raw.is_some() {
                let _ = write!(raw, "{id},{},{}", r.trial, r.seed);
                for v in e.radiance.iter().chain(&e.transmittance) {
                    raw.push(',');
                    push_num(&mut raw, *v);
                }
                let c = &e.counters;
                let _ = writeln!(
                    raw,
                    ",{},{},{},{},{},{}",
                    c.samples,
                    c.shadow_samples,
                    c.density_evals,
                    c.light_evals,
                    c.shadow_evals,
                    c.draws
                );
            }
        }
        vec![errors.into_bytes(), raw.into_bytes()]
    }

    fn write(&mut self, formatted: Vec<Vec<u8>>) -> std::io::Result<()> {
        let mut parts = formatted.into_iter();
        self.errors.append(&parts.next().unwrap_or_default())?;
        if let Some(raw) = self.raw.as_mut() {
            raw.append(&parts.next().unwrap_or_default())?;
        }
        Ok(())
    }

    fn spill_dir(&self) -> Option<&Path> {
        Some(&self.dir)
    }
}

/// A value as one CSV field: quoted when it holds a comma, quote or line
/// break (as the csv crate writes it).
fn csv_field(v: &str) -> String {
    if v.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", v.replace('"', "\"\""))
    } else {
        v.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_csv_file_refuses_a_column_it_does_not_declare() {
        let dir = std::env::temp_dir().join(format!("mb-tables-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("timing.csv");
        let cols = crate::experiment::Columns::default();
        let mut f = CsvFile::create(&path, columns::TIMING, &cols).unwrap();
        let mut row = BTreeMap::new();
        row.insert("cell", "a/m1@pov-3.8".to_string());
        f.row(&row).unwrap();
        row.insert("config_base", "m1".to_string());
        let e = f.row(&row).unwrap_err();
        assert_eq!(e.kind(), std::io::ErrorKind::InvalidInput);
        assert!(e.to_string().contains("`config_base`"), "{e}");
        // A declared column outside the plan's set (sweeps here) is
        // left out, not refused.
        let mut f = CsvFile::create(&dir.join("summary.csv"), columns::SUMMARY, &cols).unwrap();
        let mut row = BTreeMap::new();
        row.insert("sweep_id", "s@pov-3.8".to_string());
        f.row(&row).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
