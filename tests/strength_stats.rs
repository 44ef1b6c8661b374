//! The per-cell statistics (`stats::accum`, `stats::summary`) against
//! hand-computed values: every counter the accumulator keeps, every field
//! of a summary, and the edges (one trial, a zero truth channel, a
//! non-finite trial, an empty cell). Written to kill the mutants the
//! sampled mutation score (docs/testing.md) found surviving: each
//! assertion pins a value that a changed operator or constant moves.

use mediabench::sampling::{Counters, Estimate};
use mediabench::stats::{CellAccumulator, CellSummary};

fn est(radiance: [f64; 3], transmittance: [f64; 3], counters: Counters) -> Estimate {
    Estimate {
        radiance,
        transmittance,
        counters,
    }
}

fn plain(x: [f64; 3], samples: u64) -> Estimate {
    est(
        x,
        [0.5; 3],
        Counters {
            samples,
            ..Default::default()
        },
    )
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * b.abs().max(1.0)
}

#[test]
fn every_counter_is_summed_over_trials() {
    let mut a = CellAccumulator::default();
    let c1 = Counters {
        intervals: 2,
        samples: 3,
        shadow_samples: 5,
        density_evals: 7,
        light_evals: 11,
        shadow_evals: 13,
        draws: 17,
        stop_events: 19,
        capped: 23,
        budget_hit: 1,
        va_nonfinite: 29,
    };
    let c2 = Counters {
        intervals: 31,
        samples: 37,
        shadow_samples: 41,
        density_evals: 43,
        light_evals: 47,
        shadow_evals: 53,
        draws: 59,
        stop_events: 61,
        capped: 67,
        budget_hit: 0,
        va_nonfinite: 71,
    };
    a.add(&est([1.0; 3], [0.5; 3], c1), [1.0; 3]);
    a.add(&est([2.0; 3], [0.5; 3], c2), [1.0; 3]);
    assert_eq!(a.n, 2);
    assert_eq!(a.total_samples, 40);
    assert_eq!(a.shadow_samples, 46);
    assert_eq!(a.density_evals, 50);
    assert_eq!(a.light_evals, 58);
    assert_eq!(a.shadow_evals, 66);
    assert_eq!(a.draws, 76);
    assert_eq!(a.intervals, 33);
    assert_eq!(a.stop_events, 80);
    assert_eq!(a.capped, 90);
    assert_eq!(a.budget_hit, 1);
    assert_eq!(a.va_nonfinite, 100);
    assert_eq!(a.samples.get(&3), Some(&1));
    assert_eq!(a.samples.get(&37), Some(&1));
    assert_eq!(a.samples_max(), 37);
}

#[test]
fn negative_radiance_and_transmittance_outside_the_unit_interval_are_counted() {
    let mut a = CellAccumulator::default();
    let c = Counters::default();
    // In range, both ends included: counted in neither.
    a.add(&est([0.0, 1.0, 2.0], [0.0, 1.0, 0.5], c), [1.0; 3]);
    assert_eq!((a.negative, a.transmittance_out), (0, 0));
    // One negative channel (the last).
    a.add(&est([1.0, 1.0, -1e-300], [0.5; 3], c), [1.0; 3]);
    assert_eq!((a.negative, a.transmittance_out), (1, 0));
    // Transmittance above 1 in one channel, below 0 in another trial.
    a.add(&est([1.0; 3], [0.5, 1.0 + 1e-15, 0.5], c), [1.0; 3]);
    a.add(&est([1.0; 3], [-1e-300, 0.5, 0.5], c), [1.0; 3]);
    assert_eq!((a.negative, a.transmittance_out), (1, 2));
    // A NaN transmittance is outside [0, 1] too, and the trial non-finite.
    a.add(&est([1.0; 3], [f64::NAN, 0.5, 0.5], c), [1.0; 3]);
    assert_eq!(
        (a.transmittance_out, a.nonfinite, a.finite, a.n),
        (3, 1, 4, 5)
    );
}

#[test]
fn add_returns_the_squared_error_per_channel() {
    let mut a = CellAccumulator::default();
    let sq = a.add(&plain([1.0, 2.0, 4.0], 1), [0.5, 3.0, 4.0]);
    assert_eq!(sq, [0.25, 1.0, 0.0]);
    let sq = a.add(&plain([f64::INFINITY, 2.0, 4.0], 1), [0.5, 3.0, 4.0]);
    assert!(sq.iter().all(|v| v.is_nan()));
}

#[test]
fn moments_per_channel_against_hand_computed_values() {
    let mut a = CellAccumulator::default();
    let truth = [2.0, -1.0, 10.0];
    let xs = [[1.0, -3.0, 10.0], [2.0, 0.0, 12.0], [6.0, 0.0, 11.0]];
    for x in xs {
        a.add(&plain(x, 1), truth);
    }
    // Means 3, -1, 11; deviations² sums 14, 6, 2; variance (n − 1) 7, 3, 1.
    assert_eq!(a.mean(), [3.0, -1.0, 11.0]);
    let v = a.variance();
    for (got, want) in v.iter().zip([7.0, 3.0, 1.0]) {
        assert!(close(*got, want), "variance {got} against {want}");
    }
    // Squared errors: (1+0+16)/3, (4+1+1)/3, (0+4+1)/3.
    let mse = a.mse();
    for (got, want) in mse.iter().zip([17.0 / 3.0, 2.0, 5.0 / 3.0]) {
        assert!(close(*got, want), "mse {got} against {want}");
    }
}

#[test]
fn one_trial_has_no_variance() {
    let mut a = CellAccumulator::default();
    a.add(&plain([1.0; 3], 4), [1.0; 3]);
    assert!(a.variance().iter().all(|v| v.is_nan()));
    let s = CellSummary::new(&a, [1.0; 3]);
    assert!(s.bias_ci.iter().all(|v| v.is_nan()));
    assert!(s.std.iter().all(|v| v.is_nan()));
    assert_eq!(s.bias, [0.0; 3]);
}

#[test]
fn nearest_rank_quantiles() {
    let mut a = CellAccumulator::default();
    // Sample counts 1..=10, 10 in two trials: 11 trials.
    for s in 1..=10 {
        a.add(&plain([1.0; 3], s), [1.0; 3]);
    }
    a.add(&plain([1.0; 3], 10), [1.0; 3]);
    // rank = ceil(q·11): q = 0.5 → 6 → value 6; q = 0.95 → 11 → 10.
    assert_eq!(a.samples_quantile(0.5), 6);
    assert_eq!(a.samples_quantile(0.95), 10);
    // q = 0.09 → rank 1 (ceil 0.99); q = 0.0 clamps to rank 1.
    assert_eq!(a.samples_quantile(0.09), 1);
    assert_eq!(a.samples_quantile(0.0), 1);
    // q = 0.1 → ceil(1.1) = 2.
    assert_eq!(a.samples_quantile(0.1), 2);
    assert_eq!(a.samples_quantile(1.0), 10);
    assert_eq!(a.samples_max(), 10);
    let empty = CellAccumulator::default();
    assert_eq!(empty.samples_quantile(0.5), 0);
    assert_eq!(empty.samples_max(), 0);
}

#[test]
fn a_summary_against_hand_computed_values() {
    let mut a = CellAccumulator::default();
    let truth = [2.0, 0.0, -4.0];
    let xs = [[1.0, 1.0, -4.0], [3.0, 1.0, -6.0], [5.0, 4.0, -2.0]];
    let counters = [(2, 10, 3, 6, 9, 1), (4, 0, 6, 0, 0, 1), (6, 20, 9, 3, 3, 1)];
    for (x, (samples, shadow, dens, light, shadow_evals, intervals)) in xs.iter().zip(counters) {
        let c = Counters {
            samples,
            shadow_samples: shadow,
            density_evals: dens,
            light_evals: light,
            shadow_evals,
            intervals,
            ..Default::default()
        };
        a.add(&est(*x, [0.5; 3], c), truth);
    }
    let s = CellSummary::new(&a, truth);
    assert_eq!((s.trials, s.finite, s.nonfinite), (3, 3, 0));
    assert_eq!(s.truth, truth);
    assert_eq!(s.mean, [3.0, 2.0, -4.0]);
    assert_eq!(s.bias, [1.0, 2.0, 0.0]);
    // Variances 4, 3, 4: std 2, √3, 2.
    for (got, want) in s.std.iter().zip([2.0, 3f64.sqrt(), 2.0]) {
        assert!(close(*got, want), "std {got} against {want}");
    }
    // t(0.975, 2 df) = 4.302652729749464; half-width t·s/√3.
    let t = 4.302_652_729_749_464;
    for (got, want) in s.bias_ci.iter().zip([2.0, 3f64.sqrt(), 2.0]) {
        assert!(close(*got, t * want / 3f64.sqrt()), "bias_ci {got}");
    }
    // Squared errors: (1+1+9)/3, (1+1+16)/3, (0+4+4)/3.
    let mse: [f64; 3] = [11.0 / 3.0, 6.0, 8.0 / 3.0];
    for (c, (got, want)) in s.rmse.iter().zip(mse).enumerate() {
        assert!(close(*got, want.sqrt()), "rmse {c}");
    }
    // Relative metrics divide by |truth|; the green truth is 0.
    assert_eq!(s.rel_bias, [Some(0.5), None, Some(0.0)]);
    assert!(close(s.rel_rmse[0].unwrap(), mse[0].sqrt() / 2.0));
    assert_eq!(s.rel_rmse[1], None);
    assert!(close(s.rel_rmse[2].unwrap(), mse[2].sqrt() / 4.0));
    assert!(close(s.rel_bias_mean.unwrap(), 0.25));
    let rr = (mse[0].sqrt() / 2.0 + mse[2].sqrt() / 4.0) / 2.0;
    assert!(close(s.rel_rmse_mean.unwrap(), rr));
    let rm = (mse[0] / 4.0 + mse[2] / 16.0) / 2.0;
    assert!(close(s.rel_mse_mean.unwrap(), rm));
    // Work per ray.
    assert_eq!(s.samples_mean, 4.0);
    assert_eq!((s.samples_p50, s.samples_p95, s.samples_max), (4, 6, 6));
    assert_eq!(s.shadow_samples_per_ray, 10.0);
    assert_eq!(s.density_evals_per_ray, 6.0);
    assert_eq!(s.light_evals_per_ray, 3.0);
    assert_eq!(s.shadow_evals_per_ray, 4.0);
    assert_eq!(s.intervals_per_ray, 1.0);
    // Efficiency 1/(relative MSE × ns per ray), only where both are positive.
    assert!(close(s.efficiency(2.0).unwrap(), 1.0 / (rm * 2.0)));
    assert_eq!(s.efficiency(0.0), None);
    assert_eq!(s.efficiency(-1.0), None);
}

#[test]
fn a_negative_bias_has_a_negative_relative_bias_and_a_positive_mean() {
    let mut a = CellAccumulator::default();
    for x in [1.0, 2.0] {
        a.add(&plain([x; 3], 1), [3.0; 3]);
    }
    let s = CellSummary::new(&a, [3.0; 3]);
    assert_eq!(s.bias, [-1.5; 3]);
    assert_eq!(s.rel_bias, [Some(-0.5); 3]);
    // The mean over channels averages |relative bias|.
    assert_eq!(s.rel_bias_mean, Some(0.5));
}

#[test]
fn an_exact_cell_has_no_efficiency_and_an_undefined_truth_has_no_relative_metrics() {
    let mut a = CellAccumulator::default();
    for _ in 0..3 {
        a.add(&plain([2.0; 3], 1), [2.0; 3]);
    }
    let s = CellSummary::new(&a, [2.0; 3]);
    assert_eq!(s.rel_mse_mean, Some(0.0));
    assert_eq!(s.efficiency(1.0), None);
    let z = CellSummary::new(&a, [0.0; 3]);
    assert_eq!(z.rel_bias_mean, None);
    assert_eq!(z.rel_rmse_mean, None);
    assert_eq!(z.rel_mse_mean, None);
    assert_eq!(z.efficiency(1.0), None);
}

#[test]
fn non_finite_trials_stay_out_of_the_moments_but_count_in_work_per_ray() {
    let mut a = CellAccumulator::default();
    a.add(&plain([1.0; 3], 2), [1.0; 3]);
    a.add(&plain([3.0; 3], 4), [1.0; 3]);
    a.add(&plain([f64::NAN, 0.0, 0.0], 6), [1.0; 3]);
    let s = CellSummary::new(&a, [1.0; 3]);
    assert_eq!((s.trials, s.finite, s.nonfinite), (3, 2, 1));
    assert_eq!(s.mean, [2.0; 3]);
    assert!(close(s.rmse[0], 2f64.sqrt()));
    // Per ray over all 3 trials: (2 + 4 + 6)/3.
    assert_eq!(s.samples_mean, 4.0);
    // An empty cell divides by one, not zero.
    let e = CellSummary::new(&CellAccumulator::default(), [1.0; 3]);
    assert_eq!(e.samples_mean, 0.0);
    assert_eq!(e.intervals_per_ray, 0.0);
}
