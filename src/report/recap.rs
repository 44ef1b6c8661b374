//! The short summary a run prints on stdout when it ends, in the spirit of
//! hyperfine's: per scene group the configuration with the least error
//! for the time spent, the largest errors, the rejected and non-finite
//! counts, and where the report is. It is made from the report's
//! [`Headline`], which comes from the results directory's files, so the
//! terminal and the report cannot disagree.

use super::efficiency::ratio_text;
use super::headline::Headline;
use crate::report::charts::style::sig;
use std::fmt::Write;
use std::path::Path;

/// How many of the largest errors the summary lists.
pub const LARGEST: usize = 3;

/// The summary of a run of `name` whose results are in `dir`, from its
/// headline: plain text lines, no terminal control characters.
pub fn text(name: &str, h: &Headline, dir: &Path) -> String {
    let mut out = String::new();
    let nf = &h.nonfinite;
    if h.cells > 0 {
        let _ = writeln!(
            out,
            "{name}: {} cells, {} rejected, {} of {} estimates non-finite{}",
            h.cells,
            h.rejected,
            nf.trials,
            nf.of,
            if h.large_errors > 0 {
                format!(", {} with relative RMSE > 0.5", h.large_errors)
            } else {
                String::new()
            }
        );
    }
    if !h.answers.is_empty() {
        let _ = writeln!(
            out,
            "Least error for the time spent, per scene group (geometric means over its scenes):"
        );
        let width = h.answers.iter().map(|a| a.group.len()).max().unwrap_or(0);
        for a in &h.answers {
            let scenes = format!("{} scene{}", a.scenes, if a.scenes == 1 { "" } else { "s" });
            let line = match a.best() {
                Some(b) => {
                    let mut s = format!(
                        "{}  rel. RMSE {} at {} ns/ray{}",
                        b.config,
                        sig(b.rel_rmse, 3),
                        sig(b.ns_per_ray, 3),
                        if b.bias() { " (mostly bias)" } else { "" }
                    );
                    if let Some(u) = a.runner_up() {
                        let ratio = b.efficiency.unwrap_or(0.0) / u.efficiency.unwrap_or(0.0);
                        let _ = write!(s, "; next {} ({})", u.config, ratio_text(ratio));
                    }
                    s
                }
                None => {
                    let fastest = a.exact().first().map(|e| {
                        format!("; fastest {} at {} ns/ray", e.config, sig(e.ns_per_ray, 3))
                    });
                    format!(
                        "every configuration is exact{}",
                        fastest.unwrap_or_default()
                    )
                }
            };
            let _ = writeln!(out, "  {:<width$}  {:<9}  {line}", a.group, scenes);
        }
    }
    if !h.largest.is_empty() {
        let _ = writeln!(out, "Largest errors:");
        for l in h.largest.iter().take(LARGEST) {
            let bias = l
                .rel_bias
                .map(|(b, hw)| format!(", rel. bias {} ± {}", sig(b, 2), sig(hw, 2)))
                .unwrap_or_default();
            let _ = writeln!(out, "  {}  rel. RMSE {}{bias}", l.cell, sig(l.rel_rmse, 3));
        }
    }
    if !nf.cells.is_empty() {
        let cells: Vec<String> = nf
            .cells
            .iter()
            .take(LARGEST)
            .map(|(c, n, of)| format!("{c} ({n}/{of})"))
            .collect();
        let _ = writeln!(
            out,
            "Non-finite estimates in {} cells: {}{}",
            nf.cells.len(),
            cells.join(", "),
            if nf.cells.len() > LARGEST {
                ", …"
            } else {
                ""
            }
        );
    }
    if let Some(s) = &h.study {
        let _ = writeln!(
            out,
            "{name}: {} study rows ({} capped)",
            s.rows, s.capped_rows
        );
        if let Some(w) = s
            .worst
            .iter()
            .max_by(|a, b| a.shortfall.total_cmp(&b.shortfall))
        {
            let _ = writeln!(
                out,
                "  largest coverage shortfall: rule {} ({}), {} below nominal {} ({}, {})",
                w.rule,
                w.measure,
                sig(w.shortfall, 3),
                w.confidence,
                w.family,
                w.setting
            );
        }
    }
    if let Some(c) = &h.comparison {
        let counts: Vec<String> = c
            .counts
            .iter()
            .filter(|(_, n)| *n > 0)
            .map(|(v, n)| format!("{n} {v}"))
            .collect();
        let _ = writeln!(out, "Against the baseline: {}", counts.join(", "));
    }
    let _ = writeln!(
        out,
        "Report: {} (and {})",
        dir.join(super::layout::REPORT_HTML).display(),
        dir.join(super::layout::REPORT_MD).display()
    );
    out
}
