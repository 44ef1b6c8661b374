//! The time test: a between-run noise model of time per ray
//! (docs/compare.md, "The time test: noise between runs").
//!
//! Two runs of the same code give a cell times that differ by more than
//! the spread of its batches within either run: the batches of one run
//! share that run's state (the reference workload's own speed in that
//! process, where its code and data fall), so they are correlated, and a
//! test on the batches alone takes a difference between runs for a
//! change. Measured on the 2-core VM, almost all of that excess is one
//! shift common to every cell of a run. The model of a cell's log time
//! per ray (the median of its batches, in reference units) in run r is
//!
//!   log t = μ_cell + g_r + u_(r,cell) + e,
//!
//! g_r the run's shift (standard deviation [`RUN_SD`]), u the cell's own
//! run effect ([`CELL_RUN_SD`]), e the within-run error of the median of
//! the batches, estimated from them ((π/2)·s²/n). With many cells the
//! comparison estimates the shift Δg between its two runs as the median
//! over cells of the log ratios, and tests two things for each cell: the
//! cell against its run (d − Δg, variance of e and u), and the whole run
//! (Δg, variance of g). A time row's p-value is twice the smaller of the
//! two p-values (Bonferroni over the two), and enters the Holm family
//! with every other test.

use super::hypothesis::TestResult;

/// The standard deviation of a run's shift of every cell's log time per
/// ray, in reference units: 0.033 measured over 12 runs on a quiet
/// 2-core VM (load average 0.6–2.2), rounded up.
pub const RUN_SD: f64 = 0.035;

/// The standard deviation of one cell's own run effect on its log time
/// per ray, beyond the run's shift and the batches' spread: indistinct
/// from 0 on the quiet VM, about 0.02 from the per-cell spread measured
/// under load.
pub const CELL_RUN_SD: f64 = 0.02;

/// The fewest tested time rows from which the run's shift is estimated;
/// with fewer, each cell is tested against the whole between-run
/// variance (shift and cell effect together).
pub const MIN_DRIFT_CELLS: usize = 20;

/// One side of a cell's time: the log of the median batch, and the
/// variance of that log median estimated from the batches.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Side {
    pub log_median: f64,
    pub var: f64,
}

/// The log of the median of `v` (all positive) and its variance,
/// (π/2)·s²/n with s the standard deviation of the logs: the asymptotic
/// variance of a median of normal values. `None` with fewer than 2
/// values or a value that is not positive and finite.
pub fn side(v: &[f64]) -> Option<Side> {
    if v.len() < 2 || v.iter().any(|x| !(x.is_finite() && *x > 0.0)) {
        return None;
    }
    let logs: Vec<f64> = v.iter().map(|x| x.ln()).collect();
    let n = logs.len() as f64;
    let mean = logs.iter().sum::<f64>() / n;
    let s2 = logs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
    Some(Side {
        log_median: super::metrics::median(v).ln(),
        var: std::f64::consts::FRAC_PI_2 * s2 / n,
    })
}

/// The shift between the two runs, estimated from every tested cell.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Drift {
    /// Median over cells of log(cand/base).
    pub shift: f64,
    /// The variance of that estimate: (π/2) × the mean variance of a
    /// cell's log ratio about the shift, over the number of cells.
    pub var: f64,
    pub cells: usize,
}

impl Drift {
    /// Two cells of one run: no shift between them (the proposals
    /// section compares configurations within one run).
    pub fn same_run() -> Drift {
        Drift {
            shift: 0.0,
            var: 0.0,
            cells: 0,
        }
    }
}

/// The run's shift from the cells' (base, cand) sides, or `None` with
/// fewer than [`MIN_DRIFT_CELLS`] cells.
pub fn drift(pairs: &[(Side, Side)]) -> Option<Drift> {
    if pairs.len() < MIN_DRIFT_CELLS {
        return None;
    }
    let d: Vec<f64> = pairs
        .iter()
        .map(|(b, c)| c.log_median - b.log_median)
        .collect();
    let n = pairs.len() as f64;
    let within = pairs
        .iter()
        .map(|(b, c)| b.var + c.var + 2.0 * CELL_RUN_SD * CELL_RUN_SD)
        .sum::<f64>()
        / n;
    Some(Drift {
        shift: super::metrics::median(&d),
        var: std::f64::consts::FRAC_PI_2 * within / n,
        cells: pairs.len(),
    })
}

fn two_sided(z: f64) -> f64 {
    statrs::function::erf::erfc(z.abs() / std::f64::consts::SQRT_2).min(1.0)
}

/// The test of one cell's time, what it found, for the row's note.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outcome {
    pub result: TestResult,
    /// z of the cell against its run (against the whole between-run
    /// variance when no shift was estimated).
    pub z_cell: f64,
    /// z of the whole run's shift, when estimated.
    pub z_run: Option<f64>,
}

/// Tests one cell's time. With a shift estimated: p = 2·min(p_cell,
/// p_run), p_cell from z = (d − shift)/√(e_b + e_c + 2·CELL_RUN_SD² +
/// var(shift)), p_run from z = shift/√(2·RUN_SD² + var(shift)). Without:
/// z = d/√(e_b + e_c + 2·CELL_RUN_SD² + 2·RUN_SD²). Within one run
/// ([`Drift::same_run`]): p_cell alone. The effect is z_cell.
pub fn test(b: Side, c: Side, drift: Option<Drift>) -> Outcome {
    let d = c.log_median - b.log_median;
    let cell_var = b.var + c.var + 2.0 * CELL_RUN_SD * CELL_RUN_SD;
    match drift {
        Some(g) if g.cells == 0 => {
            let z_cell = d / cell_var.sqrt();
            Outcome {
                result: TestResult {
                    p: two_sided(z_cell),
                    effect: z_cell,
                },
                z_cell,
                z_run: None,
            }
        }
        Some(g) => {
            let z_cell = (d - g.shift) / (cell_var + g.var).sqrt();
            let z_run = g.shift / (2.0 * RUN_SD * RUN_SD + g.var).sqrt();
            let p = (2.0 * two_sided(z_cell).min(two_sided(z_run))).min(1.0);
            Outcome {
                result: TestResult { p, effect: z_cell },
                z_cell,
                z_run: Some(z_run),
            }
        }
        None => {
            let z = d / (cell_var + 2.0 * RUN_SD * RUN_SD).sqrt();
            Outcome {
                result: TestResult {
                    p: two_sided(z),
                    effect: z,
                },
                z_cell: z,
                z_run: None,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::load::CellData;
    use super::super::{metrics, verdict, Options, Row, Verdict};
    use super::*;
    use rand::rngs::Xoshiro256PlusPlus;
    use rand::SeedableRng;
    use rand_distr::{Distribution, StandardNormal};

    /// The noise the model states, as a synthetic run draws it: the
    /// run's shift of every cell with standard deviation [`RUN_SD`], each
    /// cell's own run effect [`CELL_RUN_SD`], and the batches' spread of
    /// a log time within a run as measured on nightly-quick (0.06; the
    /// median of 10 batches then varies by 0.024 within a run). On the
    /// quiet VM the shift's SD was 0.033 and the cells' own effects were
    /// indistinct from 0: the noise here is at least as large.
    const BATCH_SD: f64 = 0.06;
    const CELLS: usize = 120;
    const BATCHES: usize = 10;

    fn n(rng: &mut Xoshiro256PlusPlus) -> f64 {
        StandardNormal.sample(rng)
    }

    /// One run's cells: 10 batches each, cell i's true time 1 + i/60
    /// reference units, × `slow(i)`, × the run's shift.
    fn run(rng: &mut Xoshiro256PlusPlus, slow: impl Fn(usize) -> f64) -> Vec<CellData> {
        let shift = RUN_SD * n(rng);
        (0..CELLS)
            .map(|i| {
                let t = (1.0 + i as f64 / 60.0) * slow(i) * (CELL_RUN_SD * n(rng)).exp();
                let batches: Vec<f64> = (0..BATCHES)
                    .map(|_| t * (shift + BATCH_SD * n(rng)).exp())
                    .collect();
                CellData {
                    id: format!("s{i}/m1"),
                    status: "ok".into(),
                    batch_ref: Some(batches),
                    ..CellData::default()
                }
            })
            .collect()
    }

    /// compare's time rows of two runs and their verdicts: the shift from
    /// every cell, each cell's row, Holm over the time rows alone (a
    /// smaller family than a real comparison's, so a harder check).
    fn gate(base: &[CellData], cand: &[CellData]) -> Vec<Row> {
        let sides: Vec<_> = base
            .iter()
            .zip(cand)
            .filter_map(|(b, c)| metrics::time_sides(b, c))
            .collect();
        let g = drift(&sides);
        let mut rows: Vec<Row> = base
            .iter()
            .zip(cand)
            .flat_map(|(b, c)| metrics::cell_rows(b, c, Some(g), false))
            .filter(|r| r.metric == "time")
            .collect();
        assert_eq!(rows.len(), CELLS);
        verdict::decide(&mut rows, &Options::default());
        rows
    }

    fn regressed(rows: &[Row]) -> bool {
        rows.iter().any(|r| r.verdict == Verdict::Regressed)
    }

    /// P(Binomial(n, p) ≥ k).
    fn upper_tail(n: u64, p: f64, k: u64) -> f64 {
        let mut pmf = (1.0 - p).powi(n as i32);
        let mut below = 0.0;
        for i in 0..k {
            below += pmf;
            pmf *= (n - i) as f64 / (i + 1) as f64 * p / (1.0 - p);
        }
        1.0 - below
    }

    /// Synthetic A/A pairs of 120 cells whose noise between runs (a
    /// shift of the whole run, SD 0.035, and each cell's own effect, SD
    /// 0.02) is larger than the batches show within a run (the median's
    /// 0.024).
    /// Fixed seed; 400 pairs. One-sided binomial test at α = 0.01 of H0
    /// "a pair falsely regresses with probability ≤ 0.05": fails at 32
    /// or more of 400 (P = 0.0067); its power against a rate of 0.10 is
    /// 0.93.
    ///
    /// And the injected slowdown: 100 pairs whose candidate has 48 of the
    /// 120 cells 25% slower (as `--test-spin 1=0.25` slows nightly-quick's
    /// method-1 cells). One-sided binomial test at α = 0.01 of H0 "the
    /// detection rate is at least 0.9": fails at 81 or fewer of 100
    /// (P = 0.0046).
    #[test]
    fn a_shift_between_runs_larger_than_the_batches_show_is_not_a_regression() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(15);
        let aa = 400u64;
        let mut false_pairs = 0u64;
        for _ in 0..aa {
            let b = run(&mut rng, |_| 1.0);
            let c = run(&mut rng, |_| 1.0);
            false_pairs += regressed(&gate(&b, &c)) as u64;
        }
        let p = upper_tail(aa, 0.05, false_pairs);
        assert!(
            p > 0.01,
            "{false_pairs} of {aa} synthetic A/A pairs regressed (P = {p:.2e})"
        );
        let slow = 100u64;
        let mut detected = 0u64;
        for _ in 0..slow {
            let b = run(&mut rng, |_| 1.0);
            let c = run(&mut rng, |i| if i % 5 < 2 { 1.25 } else { 1.0 });
            let rows = gate(&b, &c);
            // Only the slowed cells are flagged.
            assert!(rows
                .iter()
                .enumerate()
                .all(|(i, r)| r.verdict != Verdict::Regressed || i % 5 < 2));
            detected += regressed(&rows) as u64;
        }
        let p = 1.0 - upper_tail(slow, 0.9, detected + 1);
        assert!(
            p > 0.01,
            "the 25% slowdown was flagged in {detected} of {slow} pairs (P = {p:.2e})"
        );
        eprintln!("synthetic: {false_pairs} of {aa} A/A pairs regressed, {detected} of {slow} slowdowns flagged");
    }

    #[test]
    fn the_binomial_bounds_are_as_stated() {
        assert!((upper_tail(400, 0.05, 32) - 0.0067).abs() < 0.0005);
        assert!(upper_tail(400, 0.05, 31) > 0.01);
        assert!(upper_tail(400, 0.10, 32) > 0.92);
        // P(X ≤ 81 | 100, 0.9) = 1 − P(X ≥ 82).
        assert!((1.0 - upper_tail(100, 0.9, 82) - 0.0046).abs() < 0.0005);
        assert!(1.0 - upper_tail(100, 0.9, 83) > 0.01);
    }
}
