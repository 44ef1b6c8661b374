//! The transmittance estimators at large majorant depth
//! (docs/transmittance.md, "Large optical depth"): τ̄ = 1e3 and 1e5 on
//! [0, 1] with a true optical depth of 0.7, and a stiff majorant of
//! τ̄ = 1e12. Past τ̄ ≈ 708 e^{−τ̄} underflows and τ̄^i/i! overflows;
//! before the extended-range weights the power series' Poisson CDF never
//! reached its level and their estimates ran to the lookup budget (or
//! returned NaN), and the stiff majorant's Poisson inversion took 1e12
//! steps before its first lookup.

use mediabench::sampling::Seeded;
use mediabench::transmittance::{Budget, Piece, Problem, REGISTRY};
use statrs::distribution::{ContinuousCDF, Normal};

/// The true optical depth of both media.
const TAU: f64 = 0.7;

/// σ_t on [0, 1]: constant, or a smooth bump with the same integral.
fn sigma(kind: usize, x: f64) -> f64 {
    if kind == 0 {
        TAU
    } else {
        TAU * (1.0 + 0.8 * (2.0 * std::f64::consts::PI * x).cos())
    }
}

/// n estimates of registry row `e` at majorant μ̄ over [0, 1]: (mean, SE,
/// largest lookups, budget hits); asserts every value is finite, no
/// estimate takes more than `budget` lookups and, unless `hits_expected`,
/// none stops at the budget.
fn run(
    e: usize,
    kind: usize,
    mu: f64,
    n: u64,
    budget: Budget,
    hits_expected: bool,
    seed: u64,
) -> (f64, f64, u64, u64) {
    let s = move |x: f64| sigma(kind, x);
    let maj = Piece::constant(0.0, 1.0, mu);
    let p = Problem {
        a: 0.0,
        b: 1.0,
        sigma: &s,
        majorant: &maj,
        minorant: &[],
    };
    let est = (REGISTRY[e].make)();
    let mut u = Seeded::new(seed);
    let (mut mean, mut m2) = (0.0, 0.0);
    let (mut most, mut hits) = (0u64, 0u64);
    for k in 1..=n {
        let x = est.estimate(&p, &mut u, budget);
        let name = REGISTRY[e].name;
        assert!(
            x.value.is_finite(),
            "{name} at τ̄ = {mu:e}: estimate {}",
            x.value
        );
        assert!(
            x.lookups <= budget.0,
            "{name} at τ̄ = {mu:e}: {} lookups over the budget {}",
            x.lookups,
            budget.0
        );
        assert!(
            hits_expected || !x.budget_hit,
            "{name} at τ̄ = {mu:e}, medium {kind}: estimate {k} hit the budget ({} lookups)",
            x.lookups
        );
        most = most.max(x.lookups);
        hits += x.budget_hit as u64;
        let d = x.value - mean;
        mean += d / k as f64;
        m2 += d * (x.value - mean);
    }
    let se = (m2 / (n - 1) as f64 / n as f64).max(0.0).sqrt();
    (mean, se, most, hits)
}

/// Every estimator at τ̄ = 1e3 (4000 estimates) and 1e5 (160 estimates),
/// on both media: finite, within the default budget and never stopped by
/// it; every unbiased estimator's mean within z·SE of e^{−0.7}. Family
/// α = 0.01, Šidák-corrected over the (estimator, τ̄, medium) tests
/// (critical |z| ≈ 3.5): at 4000 estimates a bias of 0.06 standard
/// deviations of one estimate is detected, at 160 one of 0.28. A rounding
/// floor of 1e-9 × truth allows for the estimators that are exact on the
/// constant medium (SE 0) after 1e5 factors.
#[test]
fn every_estimator_stays_finite_within_budget_and_unbiased_at_large_depth() {
    let truth = (-TAU).exp();
    let mut tests = Vec::new();
    for (e, row) in REGISTRY.iter().enumerate() {
        for &(mu, n) in &[(1e3, 4000u64), (1e5, 160)] {
            for kind in 0..2 {
                tests.push((e, row.unbiased, mu, n, kind));
            }
        }
    }
    let unbiased = tests.iter().filter(|t| t.1).count();
    let a = 1.0 - (1.0 - 0.01f64).powf(1.0 / unbiased as f64);
    let z = Normal::standard().inverse_cdf(1.0 - a / 2.0);
    let mut failures = Vec::new();
    let mut checked = 0;
    for (i, &(e, unb, mu, n, kind)) in tests.iter().enumerate() {
        let (mean, se, _, _) = run(e, kind, mu, n, Budget::default(), false, 500 + i as u64);
        let name = REGISTRY[e].name;
        if unb {
            checked += 1;
            if (mean - truth).abs() > z * se + 1e-9 * truth {
                failures.push(format!(
                    "{name} at τ̄ = {mu:e}, medium {kind}: mean {mean} truth {truth} se {se} (critical z {z:.2})"
                ));
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} tests:\n{}",
        tests.len(),
        failures.join("\n")
    );
    assert!(checked >= 40, "only {checked} unbiasedness tests");
}

/// A stiff majorant, τ̄ = 1e12 over [0, 1]: no estimator can finish within
/// a budget of 20 000 lookups, so every one must stop there, say so and
/// return a finite value (POV-Ray's fixed 11-lookup scheme excepted, which
/// never reaches the budget). Deterministic checks, no sampling error.
#[test]
fn a_stiff_majorant_stops_at_the_budget_with_a_finite_estimate() {
    let budget = Budget(20_000);
    for (e, row) in REGISTRY.iter().enumerate() {
        for kind in 0..2 {
            let (_, _, most, hits) = run(e, kind, 1e12, 4, budget, true, 77);
            if row.name == "povray_shadow" {
                assert_eq!(most, 11, "{}", row.name);
            } else {
                assert_eq!(hits, 4, "{} did not stop at the budget", row.name);
                assert!(most <= budget.0, "{}", row.name);
            }
        }
    }
}
