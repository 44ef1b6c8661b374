//! The stop rule's coverage accumulator (`coverage`) against hand-built
//! events: which promise each event keeps, per channel and jointly, the
//! stopping-n statistics, the stopping bias and its interval, the event
//! truths of an interval, the Wilson interval's ends and the `capped`
//! rule. Written for the sampled mutation score (docs/testing.md): each
//! assertion pins a value that a changed comparison or operator moves.

mod common;

use mediabench::coverage::{
    capped, two_sided_z, wilson, wilson_z, CoverageAccumulator, CoverageMeta, EventTruth,
    IntervalTruth, Measure, Scored, Z95,
};

fn truth(mean: f64, var: f64) -> EventTruth {
    EventTruth {
        mean: [mean; 3],
        centre: [mean; 3],
        variance: [var; 3],
    }
}

fn event(n: u32, estimate: [f64; 3]) -> Scored {
    Scored {
        n,
        capped: false,
        degenerate: false,
        estimate,
    }
}

#[test]
fn meta_half_width_is_z_times_the_root_variance() {
    let m = CoverageMeta::new(0.9, 4.0, 3, 50);
    assert!((m.half_width - 2.0 * 1.644_853_626_951_472_2).abs() < 1e-12);
    assert_eq!((m.min, m.max, m.confidence, m.variance), (3, 50, 0.9, 4.0));
    assert!(!m.capped());
    let mut c = m.clone();
    c.n_opt = Some(25.0);
    assert!(!c.capped());
    c.n_opt = Some(25.5);
    assert!(c.capped());
    // capped: n_opt > max/2, strictly.
    assert!(!capped(5.0, 10));
    assert!(capped(5.000_001, 10));
    assert!(!capped(5.5, 11));
    assert!(capped(5.6, 11));
}

#[test]
fn two_sided_z_ends_and_middle() {
    assert_eq!(two_sided_z(0.0), 0.0);
    assert_eq!(two_sided_z(-0.5), 0.0);
    assert_eq!(two_sided_z(1.0), f64::INFINITY);
    assert!((two_sided_z(0.95) - Z95).abs() < 1e-12);
    assert!((two_sided_z(0.5) - 0.674_489_750_196_081_7).abs() < 1e-12);
}

#[test]
fn each_promise_is_scored_per_channel_and_jointly() {
    // Variance promise 1, confidence 0.95: half-width z = 1.96.
    let mut a = CoverageAccumulator::new(CoverageMeta::new(0.95, 1.0, 2, 64));
    let h = a.meta.half_width;
    let t = EventTruth {
        mean: [0.0; 3],
        centre: [0.0; 3],
        // Red keeps the variance promise exactly at the bound, green not,
        // blue well inside.
        variance: [1.0, 1.000_001, 0.5],
    };
    // Red at exactly the half-width (kept), green just beyond, blue negative
    // beyond.
    a.add(&event(4, [h, h * 1.000_001, -h * 1.5]), &t);
    assert_eq!(a.events, 1);
    assert_eq!(a.covered(Measure::Variance, 0), 1);
    assert_eq!(a.covered(Measure::Variance, 1), 0);
    assert_eq!(a.covered(Measure::Variance, 2), 1);
    assert_eq!(a.covered(Measure::Variance, 3), 0);
    assert_eq!(a.covered(Measure::Interval, 0), 1);
    assert_eq!(a.covered(Measure::Interval, 1), 0);
    assert_eq!(a.covered(Measure::Interval, 2), 0);
    assert_eq!(a.covered(Measure::Interval, 3), 0);
    // An event inside both on every channel counts jointly.
    a.add(&event(6, [0.1, -0.2, 0.3]), &truth(0.0, 0.5));
    assert_eq!(a.covered(Measure::Variance, 3), 1);
    assert_eq!(a.covered(Measure::Interval, 3), 1);
    assert_eq!(a.covered(Measure::Interval, 1), 1);
    // A NaN estimate keeps neither interval promise.
    a.add(&event(8, [f64::NAN, 0.0, 0.0]), &truth(0.0, 0.5));
    assert_eq!(a.covered(Measure::Interval, 0), 2);
    assert_eq!(a.covered(Measure::Interval, 3), 1);
    assert_eq!(a.covered(Measure::Variance, 3), 2);
    let (rate, lo, hi) = a.rate(Measure::Interval, 0).unwrap();
    assert!((rate - 2.0 / 3.0).abs() < 1e-15);
    assert_eq!((lo, hi), wilson(2, 3).unwrap());
    assert_eq!(a.rate(Measure::Variance, 3).unwrap().0, 2.0 / 3.0);
    assert!(
        CoverageAccumulator::new(CoverageMeta::new(0.95, 1.0, 2, 64))
            .rate(Measure::Interval, 0)
            .is_none()
    );
}

#[test]
fn stopping_n_statistics_flags_and_exclusions() {
    let mut a = CoverageAccumulator::new(CoverageMeta::new(0.9, 1.0, 2, 64));
    assert_eq!(a.n_quantile(0.5), None);
    assert_eq!(a.n_max(), None);
    assert_eq!(a.n_mean(), None);
    assert_eq!(a.share(0), None);
    for (n, cap, deg) in [
        (2, false, true),
        (5, false, false),
        (5, false, false),
        (9, true, false),
        (64, true, false),
    ] {
        a.add(
            &Scored {
                n,
                capped: cap,
                degenerate: deg,
                estimate: [0.0; 3],
            },
            &truth(0.0, 0.1),
        );
    }
    a.exclude();
    a.exclude();
    assert_eq!((a.events, a.excluded, a.capped, a.degenerate), (5, 2, 2, 1));
    assert_eq!(a.n_sum, 85);
    assert_eq!(a.n_mean(), Some(17.0));
    assert_eq!(a.n_max(), Some(64));
    assert_eq!(a.share(a.capped), Some(0.4));
    // Nearest rank of 5 events: q = 0.5 → rank 3 → 5; q = 0.95 → 5 → 64;
    // q = 0.2 → rank 1 → 2; q = 0.21 → rank 2 → 5; q = 0 → rank 1.
    assert_eq!(a.n_quantile(0.5), Some(5));
    assert_eq!(a.n_quantile(0.95), Some(64));
    assert_eq!(a.n_quantile(0.2), Some(2));
    assert_eq!(a.n_quantile(0.21), Some(5));
    assert_eq!(a.n_quantile(0.0), Some(2));
    assert_eq!(a.n_quantile(0.8), Some(9));
    assert_eq!(a.n_hist.get(&5), Some(&2));
}

#[test]
fn the_stopping_bias_and_its_interval() {
    let mut a = CoverageAccumulator::new(CoverageMeta::new(0.9, 1.0, 2, 64));
    assert_eq!(a.bias(0), None);
    let t = EventTruth {
        mean: [100.0; 3],
        centre: [1.0, 0.0, -1.0],
        variance: [0.0; 3],
    };
    a.add(&event(3, [2.0, 0.0, -1.0]), &t);
    // One event: a mean, no interval.
    assert_eq!(a.bias(0), Some((1.0, None)));
    a.add(&event(3, [4.0, 3.0, -1.0]), &t);
    a.add(&event(3, [6.0, 0.0, -1.0]), &t);
    // Red deviations 1, 3, 5: mean 3, sd 2; t(0.975, 2) = 4.302652729749464.
    let (m, ci) = a.bias(0).unwrap();
    assert!((m - 3.0).abs() < 1e-15);
    let want = 4.302_652_729_749_464 * 2.0 / 3f64.sqrt();
    assert!((ci.unwrap() - want).abs() < 1e-12, "{ci:?} against {want}");
    // Green 0, 3, 0: mean 1, sd √3.
    let (m, ci) = a.bias(1).unwrap();
    assert!((m - 1.0).abs() < 1e-15);
    assert!((ci.unwrap() - 4.302_652_729_749_464).abs() < 1e-12);
    // Blue: no deviation at all.
    assert_eq!(a.bias(2), Some((0.0, Some(0.0))));
}

#[test]
fn interval_truth_at_a_stopping_n() {
    let t = IntervalTruth {
        mean: [2.0, 4.0, 0.0],
        var1: [1.0, 3.0, 0.0],
        first_mean: [3.0, 6.0, 0.0],
        first_var: [5.0, 9.0, 0.0],
        min: 3,
    };
    let e = t.at(5);
    assert_eq!(e.mean, [2.0, 4.0, 0.0]);
    // Centre (first_mean + (n − min)·mean)/n; variance (first_var + (n −
    // min)·var1)/n².
    assert_eq!(e.centre, [7.0 / 5.0, 14.0 / 5.0, 0.0]);
    assert_eq!(e.variance, [7.0 / 25.0, 15.0 / 25.0, 0.0]);
    // At n = min only the first samples count; below min (never scored)
    // no negative extra count.
    let e = t.at(3);
    assert_eq!(e.centre, [1.0, 2.0, 0.0]);
    assert_eq!(e.variance, [5.0 / 9.0, 1.0, 0.0]);
    assert_eq!(t.at(1).centre, [3.0, 6.0, 0.0]);
}

#[test]
fn wilson_interval_ends_and_a_middle_case() {
    assert_eq!(wilson(0, 0), None);
    assert_eq!(wilson(0, 10).unwrap().0, 0.0);
    assert_eq!(wilson(10, 10).unwrap().1, 1.0);
    // k = 0: upper end z²/(n + z²).
    let z2 = Z95 * Z95;
    assert!((wilson(0, 10).unwrap().1 - z2 / (10.0 + z2)).abs() < 1e-15);
    assert!((wilson(10, 10).unwrap().0 - 10.0 / (10.0 + z2)).abs() < 1e-15);
    // 5 of 10 at z = 1: centre 0.5, half √(0.025 + 0.0025)/1.1.
    let (lo, hi) = wilson_z(5, 10, 1.0).unwrap();
    let half = (0.025f64 + 0.0025).sqrt() / 1.1;
    assert!((lo - (0.5 - half)).abs() < 1e-15, "{lo}");
    assert!((hi - (0.5 + half)).abs() < 1e-15, "{hi}");
    // 2 of 10 at z = 2: centre (0.2 + 0.2)/1.4, half 2√(0.016 + 0.01)/1.4.
    let (lo, hi) = wilson_z(2, 10, 2.0).unwrap();
    let (c, h) = (0.4 / 1.4, 2.0 * 0.026f64.sqrt() / 1.4);
    assert!((lo - (c - h)).abs() < 1e-15, "{lo}");
    assert!((hi - (c + h)).abs() < 1e-15, "{hi}");
    assert_eq!(Measure::Variance.name(), "variance");
    assert_eq!(Measure::Interval.name(), "interval");
}

/// A cell's n_opt is the fixed sample count that keeps the variance
/// promise: the largest per-sample variance over its intervals and
/// channels divided by the `variance` setting. Media that absorb but
/// neither emit nor scatter add no radiance: every sample is exactly 0,
/// so no sample count is needed, n_opt is 0 whatever the setting, also
/// at `variance 0` (never 0/0). With emission the samples vary: at
/// `variance 0` no finite count keeps the promise (n_opt = ∞, capped),
/// and at a positive setting n_opt is the variance ratio, proportional
/// to 1/variance. Deterministic (the exact moments).
#[test]
fn n_opt_of_a_cell_from_its_exact_moments() {
    use mediabench::coverage::CellTruth;
    use mediabench::reference::Settings;
    use mediabench::sampling::ProfileId;
    let n_opt = |emission: f64, variance: &str| {
        // A box of absorption 1 on [0, 1] along the ray.
        let scene = common::homogeneous_box(1.0, emission, 1.0);
        let cfg = common::config(
            ProfileId::Pov38,
            &[("method", "1"), ("samples", "2,8"), ("variance", variance)],
        );
        let plan = common::plan(&scene, &cfg);
        let t = CellTruth::for_cell(&scene, &plan, &Settings::default()).unwrap();
        assert!(t.intervals.iter().all(|i| i.is_some()), "{}", t.meta.note);
        (t.meta.n_opt, t.meta.capped())
    };
    assert_eq!(n_opt(0.0, "0"), (Some(0.0), false));
    assert_eq!(n_opt(0.0, "0.01"), (Some(0.0), false));
    assert_eq!(n_opt(1.0, "0"), (Some(f64::INFINITY), true));
    let (a, _) = n_opt(1.0, "0.01");
    let (b, _) = n_opt(1.0, "0.02");
    let (a, b) = (a.unwrap(), b.unwrap());
    assert!(a > 0.0 && a.is_finite(), "{a}");
    assert!((a / b - 2.0).abs() < 1e-12, "{a} {b}");
}
