//! stability.csv: for every cell of a stability suite, whether the
//! estimates stayed finite, non-negative and with transmittance in [0, 1],
//! how large the error was, and whether what went wrong is POV-Ray's own
//! behaviour (a `[[stability]]` note of the experiment says what POV-Ray
//! does there) or a defect of the harness.

use super::columns;
use super::number::{num, opt};
use super::tables::CsvFile;
use crate::experiment::runner::CellResult;
use crate::experiment::truth::Truth;
use crate::experiment::{CellPlan, CellStatus, RunPlan};
use crate::stats::CellSummary;
use std::collections::BTreeMap;
use std::path::Path;

/// Relative RMSE above which a cell's error counts as large.
pub const LARGE_ERROR: f64 = 0.5;

/// What went wrong in a cell.
pub fn issues(result: &CellResult, summary: &CellSummary) -> Vec<&'static str> {
    let a = &result.acc;
    let mut out = Vec::new();
    if a.nonfinite > 0 {
        out.push("nonfinite");
    }
    if a.negative > 0 {
        out.push("negative");
    }
    if a.transmittance_out > 0 {
        out.push("transmittance");
    }
    if a.va_nonfinite > 0 {
        out.push("va-nonfinite");
    }
    if summary.rel_rmse_mean.is_some_and(|e| e > LARGE_ERROR) {
        out.push("large-error");
    }
    out
}

/// Writes stability.csv.
pub fn write(
    path: &Path,
    plan: &RunPlan,
    results: &[CellResult],
    truth: &dyn Fn(&CellPlan) -> Option<Truth>,
) -> std::io::Result<()> {
    let mut f = CsvFile::create(path, columns::STABILITY, &plan.columns)?;
    for (cell, r) in plan.cells.iter().zip(results) {
        let cfg = &plan.experiment.configs[cell.config];
        let scene = &plan.experiment.scenes[cell.scene].name;
        let mut row = BTreeMap::new();
        row.insert("cell", cell.id.clone());
        row.insert("scene", scene.clone());
        row.insert("config", cfg.label.clone());
        row.insert("profile", cfg.method.profile.to_string());
        match (&cell.status, truth(cell)) {
            (CellStatus::Ready(p), Some(t)) => {
                let method = p.control().method.number();
                let s = CellSummary::new(&r.acc, t.rgb);
                let found = issues(r, &s);
                let note = plan
                    .experiment
                    .stability
                    .iter()
                    .find(|n| n.applies(scene, &cfg.label, cfg.method.profile, Some(method)));
                let verdict = match (found.is_empty(), note) {
                    (true, _) => "ok",
                    (false, Some(n)) if n.kind == "pov-defect" => "faithful",
                    (false, Some(_)) => "method-limit",
                    (false, None) => "harness-defect",
                };
                row.insert("method", method.to_string());
                row.insert("status", "ok".into());
                row.insert("trials", s.trials.to_string());
                row.insert("nonfinite", r.acc.nonfinite.to_string());
                row.insert("negative", r.acc.negative.to_string());
                row.insert("transmittance_out", r.acc.transmittance_out.to_string());
                row.insert("budget_hit", r.acc.budget_hit.to_string());
                row.insert("rel_rmse", opt(s.rel_rmse_mean));
                row.insert("rel_bias", opt(s.rel_bias_mean));
                row.insert("samples_mean", num(s.samples_mean));
                row.insert("samples_max", s.samples_max.to_string());
                row.insert("issues", found.join(";"));
                row.insert("verdict", verdict.into());
                if let (Some(n), false) = (note, found.is_empty()) {
                    row.insert("behaviour", n.behaviour.clone());
                    row.insert("verified", if n.verified { "yes" } else { "no" }.into());
                }
            }
            (CellStatus::Rejected(msg), _) => {
                row.insert("status", "rejected".into());
                row.insert("behaviour", msg.clone());
            }
            (CellStatus::Ready(_), None) => {
                row.insert("status", "failed".into());
            }
        }
        f.row(&row)?;
    }
    f.finish()
}
