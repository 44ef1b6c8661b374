//! POV-Ray's shadow-ray scheme (docs/transmittance.md, "POV-Ray's shadow
//! rays") is biased by design, so the unbiasedness tests leave it out;
//! these tests pin what it computes instead. At jitter 0 it is a fixed
//! rule: K = ⌈samples/2⌉ sub-intervals of width h, on each the mean of
//! σ_t at its start, midpoint and end, τ = h·Σ of those means. On
//! σ_t(t) = t² that rule has a closed form: a sub-interval [x, x + h]
//! contributes h·(x² + x·h + 5h²/12) where the exact integral is
//! h·(x² + x·h + h²/3), so τ = ∫t² dt + K·h³/12. Deterministic, so the
//! checks are exact up to rounding (1e-12 relative).

use mediabench::sampling::Seeded;
use mediabench::transmittance::povray_shadow::{PovrayShadow, Samples};
use mediabench::transmittance::{Budget, Estimator, Piece, Problem};
use std::cell::RefCell;

/// The scheme's value on σ_t = t² over [a, b] with K sub-intervals, and
/// the points it looks up, in order of the lookups.
fn run(est: &PovrayShadow, a: f64, b: f64, mu: f64) -> (f64, u64, Vec<f64>) {
    run_with(est, a, b, mu, &mut Seeded::new(1))
}

/// [`run`] with the stream `u`.
fn run_with(
    est: &PovrayShadow,
    a: f64,
    b: f64,
    mu: f64,
    u: &mut dyn mediabench::sampling::Uniform,
) -> (f64, u64, Vec<f64>) {
    let at = RefCell::new(Vec::new());
    let sigma = |t: f64| {
        at.borrow_mut().push(t);
        t * t
    };
    let majorant = [Piece { t0: a, t1: b, mu }];
    let minorant = [Piece {
        t0: a,
        t1: b,
        mu: 0.0,
    }];
    let p = Problem {
        a,
        b,
        sigma: &sigma,
        majorant: &majorant,
        minorant: &minorant,
    };
    let e = est.estimate(&p, u, Budget::default());
    assert!(!e.budget_hit);
    (e.value, e.lookups, at.into_inner())
}

/// ∫ₐᵇ t² dt + K·h³/12: the rule's optical depth on t².
fn rule_depth(a: f64, b: f64, k: u64) -> f64 {
    let h = (b - a) / k as f64;
    (b * b * b - a * a * a) / 3.0 + k as f64 * h * h * h / 12.0
}

fn close(x: f64, y: f64) -> bool {
    (x - y).abs() <= 1e-12 * y.abs().max(1e-300)
}

#[test]
fn the_default_scheme_is_three_point_means_on_five_sub_intervals() {
    // samples 10 → K = 5, 2K + 1 = 11 lookups: the ends and midpoints of
    // the sub-intervals of [1, 3], each once.
    let (a, b) = (1.0, 3.0);
    let (value, lookups, at) = run(&PovrayShadow::defaults(), a, b, 9.0);
    assert_eq!(lookups, 11);
    assert_eq!(at.len(), 11);
    let mut want: Vec<f64> = (0..=10).map(|j| a + (b - a) * j as f64 / 10.0).collect();
    let mut got = at.clone();
    want.sort_by(f64::total_cmp);
    got.sort_by(f64::total_cmp);
    for (g, w) in got.iter().zip(&want) {
        assert!((g - w).abs() <= 1e-14, "looked up {got:?}, wanted {want:?}");
    }
    let tau = rule_depth(a, b, 5);
    assert!(
        close(value, (-tau).exp()),
        "T {value:e}, rule exp(-{tau}) = {:e}",
        (-tau).exp()
    );
    // The bias is the rule's, not an accident: the exact transmittance
    // differs by the factor exp(−K·h³/12).
    let exact = (-(b * b * b - a * a * a) / 3.0f64).exp();
    assert!(value < exact * (1.0 - 1e-3));
}

#[test]
fn the_sample_count_sets_the_sub_intervals() {
    // Odd counts round up (samples 7 → K = 4); samples 1 → K = 1.
    for (samples, k) in [(1, 1), (2, 1), (7, 4), (10, 5), (31, 16)] {
        let est = PovrayShadow {
            samples: Samples::Fixed(samples),
            jitter: 0.0,
        };
        let (a, b) = (0.5, 2.0);
        let (value, lookups, _) = run(&est, a, b, 4.0);
        assert_eq!(lookups, 2 * k + 1, "samples {samples}");
        let tau = rule_depth(a, b, k);
        assert!(close(value, (-tau).exp()), "samples {samples}: T {value:e}");
    }
}

#[test]
fn the_matched_scheme_spends_about_the_tracking_lookups() {
    // Matched: 2K + 1 ≥ ⌈μ̄·L⌉ lookups with K as small as that allows.
    for (mu, lookups) in [(1.0, 3u64), (4.0, 9), (10.0, 21), (30.5, 61)] {
        let (a, b) = (0.0, 2.0);
        let (value, got, at) = run(&PovrayShadow::matched(), a, b, mu);
        let need = (mu * (b - a)).ceil() as u64;
        assert!(got >= need && got <= need + 2, "μ̄ {mu}: {got} lookups");
        assert_eq!(got, lookups, "μ̄ {mu}");
        assert!(at.iter().all(|&t| (a..=b).contains(&t)), "{at:?}");
        let k = (got - 1) / 2;
        assert!(close(value, (-rule_depth(a, b, k)).exp()), "μ̄ {mu}");
    }
}

/// A stream that always gives 0.5: POV-Ray's jitter term (u − 0.5)·jitter
/// is then 0 at every point.
struct Half;

impl mediabench::sampling::Uniform for Half {
    fn next(&mut self) -> f64 {
        0.5
    }
}

#[test]
fn jitter_moves_the_points_about_the_same_scheme() {
    // With jitter 1 and every draw 0.5, each point's offset is 0, so the
    // jittered path must look up the same points and give the same value
    // as jitter 0 (which takes a path of its own, without draws).
    let (a, b) = (1.0, 3.0);
    let (v0, n0, at0) = run(&PovrayShadow::defaults(), a, b, 9.0);
    let jittered = PovrayShadow {
        samples: Samples::Fixed(10),
        jitter: 1.0,
    };
    let (v, n, at) = run_with(&jittered, a, b, 9.0, &mut Half);
    assert_eq!(n, n0);
    for (x, y) in at.iter().zip(&at0) {
        assert!((x - y).abs() <= 1e-14, "jittered {at:?}, plain {at0:?}");
    }
    assert!(close(v, v0), "{v} vs {v0}");
}
