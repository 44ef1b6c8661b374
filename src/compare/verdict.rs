//! Verdicts: Holm's correction over the whole family of tests (every
//! cell × metric that has a statistical test), then criterion's rule — a
//! change counts only when it is significant, larger than the noise
//! threshold (and, for the error metrics, than the error floor), and in a
//! definite direction.

use super::hypothesis::holm;
use super::{Direction, Options, Row, Test, Verdict};

/// True for rows whose p-value belongs to the Holm family. Exact
/// comparisons (p is 0 or 1 with certainty) cannot be false positives
/// and are left out, so they do not dilute the tests that can.
pub fn in_family(r: &Row) -> bool {
    matches!(
        r.test,
        Test::MannWhitney | Test::Welch | Test::TwoProportion | Test::RunNoise
    ) && r.p_value.is_some()
}

/// Fills `p_adjusted` and `verdict` of every row; returns the family size.
pub fn decide(rows: &mut [Row], opts: &Options) -> usize {
    let family: Vec<usize> = (0..rows.len()).filter(|&i| in_family(&rows[i])).collect();
    let raw: Vec<f64> = family
        .iter()
        .map(|&i| rows[i].p_value.expect("in family"))
        .collect();
    for (&i, adj) in family.iter().zip(holm(&raw)) {
        rows[i].p_adjusted = Some(adj);
    }
    for r in rows.iter_mut() {
        if r.test == Test::Exact {
            r.p_adjusted = r.p_value;
        }
        if matches!(r.verdict, Verdict::OnlyBase | Verdict::OnlyCand) {
            continue;
        }
        r.verdict = verdict(r, opts);
    }
    family.len()
}

/// criterion's rule for one row whose p_adjusted is known.
pub fn verdict(r: &Row, opts: &Options) -> Verdict {
    let significant = r.p_adjusted.is_some_and(|p| p < opts.alpha);
    // The cost counts are exact: any change is a change of the work.
    let noise = if r.metric == "time" {
        opts.time_noise
    } else if r.metric.starts_with("cost:") {
        0.0
    } else {
        opts.noise
    };
    let mut large = r.change.is_some_and(|c| c.abs() > noise);
    if matches!(r.metric.as_str(), "rmse" | "bias") {
        if let (Some(b), Some(c)) = (r.base, r.cand) {
            large &= (c - b).abs() > opts.error_floor;
        }
    }
    if !(significant && large) {
        return Verdict::Unchanged;
    }
    match r.direction {
        Some(Direction::Worse) => Verdict::Regressed,
        Some(Direction::Better) => Verdict::Improved,
        _ => Verdict::Unchanged,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn r(p: f64, change: f64, direction: Direction, test: Test) -> Row {
        Row {
            cell: "s/c".into(),
            metric: "rmse".into(),
            channel: String::new(),
            base: Some(1.0),
            cand: Some(1.0 + change),
            change: Some(change),
            p_value: Some(p),
            p_adjusted: None,
            verdict: Verdict::Unchanged,
            test,
            effect: None,
            direction: Some(direction),
            n_base: None,
            n_cand: None,
            note: String::new(),
        }
    }

    #[test]
    fn only_significant_large_directed_changes_count() {
        let opts = Options::default();
        let mut rows = vec![
            r(1e-6, 0.20, Direction::Worse, Test::MannWhitney),
            r(1e-6, -0.20, Direction::Better, Test::MannWhitney),
            // Significant but within the noise threshold.
            r(1e-6, 0.04, Direction::Worse, Test::MannWhitney),
            // Large but not significant: Holm never lowers a p-value.
            r(0.06, 0.50, Direction::Worse, Test::Welch),
            // Significant alone (0.03 < α) but not after Holm: fifth
            // smallest of six, so 0.03·2.
            r(0.03, 0.50, Direction::Worse, Test::Welch),
            // Exact and different: out of the family, p stays 0.
            r(0.0, 0.30, Direction::Worse, Test::Exact),
            // Coverage that moved but stays above nominal.
            r(1e-9, -0.08, Direction::Neutral, Test::TwoProportion),
            // A deterministic error at rounding level: +50%, but by 5e-8.
            Row {
                base: Some(1e-7),
                cand: Some(1.5e-7),
                ..r(0.0, 0.5, Direction::Worse, Test::Exact)
            },
        ];
        let m = decide(&mut rows, &opts);
        assert_eq!(m, 6);
        let v: Vec<Verdict> = rows.iter().map(|r| r.verdict).collect();
        assert_eq!(
            v,
            [
                Verdict::Regressed,
                Verdict::Improved,
                Verdict::Unchanged,
                Verdict::Unchanged,
                Verdict::Unchanged,
                Verdict::Regressed,
                Verdict::Unchanged,
                Verdict::Unchanged
            ]
        );
        assert_eq!(rows[5].p_adjusted, Some(0.0));
        // Sorted: 1e-9, 1e-6 ×3, 0.03 (×2), 0.06 (×1).
        assert!((rows[4].p_adjusted.unwrap() - 0.06).abs() < 1e-15);
        assert!((rows[3].p_adjusted.unwrap() - 0.06).abs() < 1e-15);
    }
}
