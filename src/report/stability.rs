//! stability.csv: for every cell of a stability suite, whether the
//! estimates stayed finite, non-negative and with transmittance in [0, 1],
//! how large the error was, and whether what went wrong is POV-Ray's own
//! behaviour (a `[[stability]]` note of the experiment says what POV-Ray
//! does there, and names the issues it causes) or a defect of the harness.
//!
//! A note explains a cell only when it applies to the cell and names every
//! issue found there; an issue no note names, and a cell without a
//! reference (status `failed`), are harness defects.

use super::columns;
use super::number::{num, opt};
use super::tables::CsvFile;
use crate::experiment::runner::CellResult;
use crate::experiment::spec::StabilityNote;
use crate::experiment::truth::Truth;
use crate::experiment::{CellPlan, CellStatus, RunPlan};
use crate::stats::CellSummary;
use std::collections::BTreeMap;
use std::path::Path;

/// Relative RMSE (or relative bias) above which a cell's error counts as
/// large.
pub const LARGE_ERROR: f64 = 0.5;

/// What went wrong in a cell, in the order of [`StabilityNote::ISSUES`].
pub fn issues(result: &CellResult, summary: &CellSummary) -> Vec<&'static str> {
    let a = &result.acc;
    let found = [
        a.nonfinite > 0,
        a.negative > 0,
        a.transmittance_out > 0,
        a.va_nonfinite > 0,
        // |bias| ≤ RMSE, and the relative bias survives where the squared
        // errors underflow (an error of 1e-300 squares to 0).
        summary.rel_rmse_mean.is_some_and(|e| e > LARGE_ERROR)
            || summary.rel_bias_mean.is_some_and(|e| e > LARGE_ERROR),
    ];
    StabilityNote::ISSUES
        .iter()
        .zip(found)
        .filter(|(_, f)| *f)
        .map(|(n, _)| *n)
        .collect()
}

/// The verdict on a cell with issues `found`, and the note that explains
/// them: the first note that applies and names every issue found. Notes
/// may name any method of the registry, the whole-ray estimators (methods
/// 4 to 8, docs/radiance.md) too; but those estimators must stay finite
/// on every stiff and extreme case, so a non-finite estimate of theirs is
/// a harness defect whatever a note says.
pub fn verdict<'n>(
    notes: &'n [StabilityNote],
    scene: &str,
    label: &str,
    profile: crate::sampling::ProfileId,
    method: u8,
    found: &[&str],
) -> (&'static str, Option<&'n StabilityNote>) {
    if found.is_empty() {
        return ("ok", None);
    }
    let whole_ray =
        crate::sampling::Method::from_number(method as i64).is_some_and(|m| m.whole_ray());
    if whole_ray
        && found
            .iter()
            .any(|f| *f == "nonfinite" || *f == "va-nonfinite")
    {
        return ("harness-defect", None);
    }
    match notes
        .iter()
        .find(|n| n.explains(scene, label, profile, Some(method), found))
    {
        Some(n) if n.kind == "pov-defect" => ("faithful", Some(n)),
        Some(n) => ("method-limit", Some(n)),
        None => ("harness-defect", None),
    }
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
                let (verdict, note) = verdict(
                    &plan.experiment.stability,
                    scene,
                    &cfg.label,
                    cfg.method.profile,
                    method,
                    &found,
                );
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
                if let Some(n) = note {
                    row.insert("behaviour", n.behaviour.clone());
                    row.insert("verified", if n.verified { "yes" } else { "no" }.into());
                }
            }
            (CellStatus::Rejected(msg), _) => {
                row.insert("status", "rejected".into());
                row.insert("behaviour", msg.clone());
            }
            (CellStatus::Ready(_), None) => {
                // A cell that could run but has no reference: the harness
                // failed it.
                row.insert("status", "failed".into());
                row.insert("verdict", "harness-defect".into());
            }
        }
        f.row(&row)?;
    }
    f.finish()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::ProfileId;

    fn note(kind: &str, scenes: &[&str], methods: &[u8], issues: &[&str]) -> StabilityNote {
        StabilityNote {
            scenes: scenes.iter().map(|s| s.to_string()).collect(),
            profiles: vec![ProfileId::Pov370],
            methods: methods.to_vec(),
            configs: vec![],
            issues: issues.iter().map(|s| s.to_string()).collect(),
            kind: kind.into(),
            behaviour: "b".into(),
            verified: true,
        }
    }

    #[test]
    fn a_note_explains_only_the_issues_it_names_on_the_cells_it_names() {
        let notes = [
            note("pov-defect", &["dense1e3"], &[3], &["large-error"]),
            note("method-limit", &["sky"], &[], &["large-error"]),
        ];
        let v = |scene: &str, p: ProfileId, m: u8, found: &[&str]| {
            verdict(&notes, scene, "m3", p, m, found).0
        };
        let p = ProfileId::Pov370;
        assert_eq!(v("dense1e3", p, 3, &[]), "ok");
        assert_eq!(v("dense1e3", p, 3, &["large-error"]), "faithful");
        // A NaN where the note expects only a large error: a defect.
        assert_eq!(v("dense1e3", p, 3, &["nonfinite"]), "harness-defect");
        assert_eq!(
            v("dense1e3", p, 3, &["nonfinite", "large-error"]),
            "harness-defect"
        );
        // Outside the note's scenes, methods or profiles: a defect.
        assert_eq!(v("absemit", p, 3, &["large-error"]), "harness-defect");
        assert_eq!(v("dense1e3", p, 1, &["large-error"]), "harness-defect");
        assert_eq!(
            v("dense1e3", ProfileId::Corrected, 3, &["large-error"]),
            "harness-defect"
        );
        assert_eq!(v("sky", p, 2, &["large-error"]), "method-limit");
        assert_eq!(v("sky", p, 2, &["negative"]), "harness-defect");
    }

    #[test]
    fn notes_name_the_whole_ray_estimators_but_never_excuse_a_nan() {
        let mut n = note(
            "method-limit",
            &["dense1e6"],
            &[6],
            &["large-error", "nonfinite"],
        );
        n.profiles = vec![ProfileId::Corrected];
        let notes = [n];
        let v = |m: u8, found: &[&str]| {
            verdict(
                &notes,
                "dense1e6",
                "modern/6",
                ProfileId::Corrected,
                m,
                found,
            )
            .0
        };
        assert_eq!(v(6, &["large-error"]), "method-limit");
        assert_eq!(v(7, &["large-error"]), "harness-defect");
        // A note may name `nonfinite`, but not for a whole-ray estimator.
        assert_eq!(v(6, &["nonfinite"]), "harness-defect");
        assert_eq!(v(6, &["large-error", "nonfinite"]), "harness-defect");
    }
}
