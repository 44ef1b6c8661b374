//! The transmittance estimators (docs/transmittance.md) on the canonical
//! profiles (docs/canonical.md): unbiasedness, the non-bounding cases,
//! the free-flight distance sampler, the zero-variance gates and the
//! lookup accounting. Every statistical test has a fixed seed and states
//! its α; each family is Šidák-corrected.

use mediabench::canonical::{GridSpec, Profile};
use mediabench::sampling::Seeded;
use mediabench::transmittance::{self, flights, Budget, Piece, Problem, REGISTRY};
use statrs::distribution::{ChiSquared, ContinuousCDF, Normal};

/// The two-sided Šidák critical |z| for `n` tests at family α.
fn sidak_z(n: usize, alpha: f64) -> f64 {
    let a = 1.0 - (1.0 - alpha).powf(1.0 / n as f64);
    Normal::standard().inverse_cdf(1.0 - a / 2.0)
}

/// n estimates of `name` on `profile` at (T, r): (mean, SE, lookups per
/// estimate, min, max).
fn run(
    name: &str,
    profile: Profile,
    t: f64,
    r: f64,
    n: u64,
    seed: u64,
) -> (f64, f64, f64, f64, f64) {
    let s = profile.at(-t.ln());
    let maj = Piece::constant(0.0, 1.0, s.majorant(r));
    let min = Piece::constant(0.0, 1.0, s.min());
    let sigma = move |x: f64| s.mu(x);
    let p = Problem {
        a: 0.0,
        b: 1.0,
        sigma: &sigma,
        majorant: &maj,
        minorant: &min,
    };
    let est = (transmittance::entry(name).unwrap().make)();
    let mut u = Seeded::new(seed);
    // Welford's running mean and squared deviations.
    let (mut mean, mut m2, mut lk) = (0.0, 0.0, 0u64);
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for k in 1..=n {
        let e = est.estimate(&p, &mut u, Budget::default());
        assert!(!e.budget_hit, "{name} hit the budget");
        assert!(e.value.is_finite(), "{name}: {}", e.value);
        let d = e.value - mean;
        mean += d / k as f64;
        m2 += d * (e.value - mean);
        lk += e.lookups;
        lo = lo.min(e.value);
        hi = hi.max(e.value);
    }
    let var = (m2 / (n - 1) as f64).max(0.0);
    (mean, (var / n as f64).sqrt(), lk as f64 / n as f64, lo, hi)
}

/// The 3 × 3 map of a profile (T 0.99, 0.5, 0.01; r at the ends and the
/// middle of its range).
fn cells(profile: Profile) -> Vec<(f64, f64, bool)> {
    GridSpec {
        res: 3,
        ..GridSpec::default()
    }
    .cells(profile)
    .into_iter()
    .map(|c| (c.t_target, c.r, profile.at(-c.t_target.ln()).bounds(c.r)))
    .collect()
}

/// Every unbiased estimator on every profile, on the 3 × 3 map, with
/// 16 000 estimates per cell. Family α = 0.01 with a Šidák correction over
/// every (estimator, profile, cell) test; at n = 16 000 the critical z
/// (≈ 4.3) detects a bias of about 0.034 standard deviations of one
/// estimate. The z statistic assumes a near-normal mean: at T = 0.01 the
/// ratio-type estimates are strongly right-skewed (coefficient of
/// variation ≈ 2.6), which gives the t statistic a heavy left tail; at
/// 4000 estimates one such cell of residual ratio tracking (which is
/// ratio tracking there, its minorant being 0) reached z = −4.5, hence
/// the larger n. Track-length is tested only where μ̄ bounds μ (elsewhere see
/// below). The test allows a rounding floor of 1e-10 × truth beside z·SE:
/// unbiased ray marching reaches a relative SE of 1e-14 on smooth
/// profiles, where the sums of up to 460 lookups round at about 1e-13.
#[test]
fn every_unbiased_estimator_is_unbiased_on_every_profile() {
    let n = 16_000;
    let mut tests = Vec::new();
    for e in REGISTRY.iter().filter(|e| e.unbiased) {
        for p in Profile::ALL {
            for (t, r, bounds) in cells(p) {
                if e.name == "track_length" && !bounds {
                    continue;
                }
                tests.push((e.name, p, t, r));
            }
        }
    }
    let z = sidak_z(tests.len(), 0.01);
    let mut failures = Vec::new();
    for (i, &(name, p, t, r)) in tests.iter().enumerate() {
        let (mean, se, _, _, _) = run(name, p, t, r, n, 1000 + i as u64);
        let truth = p.at(-t.ln()).truth();
        let ok = (mean - truth).abs() <= z * se + 1e-10 * truth;
        if !ok {
            failures.push(format!(
                "{name} on {p} at T {t}, r {r}: mean {mean} truth {truth} se {se} (z {:.2}, critical {z:.2})",
                (mean - truth) / se
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "{} tests:\n{}",
        tests.len(),
        failures.join("\n")
    );
}

/// The exp(−∫₀¹ min(μ, μ̄)) of track-length where μ̄ does not bound μ
/// (midpoint rule, 2e5 points; its error is far below the test's SE).
fn clipped_truth(p: Profile, t: f64, r: f64) -> f64 {
    let s = p.at(-t.ln());
    let m = s.majorant(r);
    let k = 200_000;
    let i: f64 = (0..k)
        .map(|j| s.mu((j as f64 + 0.5) / k as f64).min(m))
        .sum::<f64>()
        / k as f64;
    (-i).exp()
}

/// Where μ̄ does not bound μ (r beyond each profile's bounding limit):
/// ratio tracking, next-flight ratio tracking and the power series stay
/// unbiased for e^{−I}, and track-length has the mean exp(−∫min(μ, μ̄)).
/// 8000 estimates per cell, family α = 0.01 with a Šidák correction over
/// all the tests. Each track-length cell is checked to differ from the
/// truth by more than 8 SE, so that the test can tell the two means apart.
#[test]
fn non_bounding_majorants_keep_ratio_and_power_series_unbiased() {
    let n = 8000;
    // (profile, T, r) with μ̄ below max μ.
    let cells = [
        (Profile::Const, 0.5f64, 1.3f64),
        (Profile::LinInc, 0.3, 0.8),
        (Profile::Cos, 0.5, 0.85),
        (Profile::Gauss, 0.5, 0.4),
        (Profile::Hole, 0.2, 1.6),
        (Profile::Scos, 0.3, 0.9),
    ];
    let unbiased = [
        "ratio",
        "next_flight_ratio",
        "pseries_ratio",
        "pseries_next_flight_ratio",
        "pseries_cdf",
        "pseries_cumulative",
    ];
    let z = sidak_z(cells.len() * (unbiased.len() + 1), 0.01);
    let mut failures = Vec::new();
    for (c, &(p, t, r)) in cells.iter().enumerate() {
        let s = p.at(-t.ln());
        assert!(!s.bounds(r), "{p} r {r} must not bound");
        let truth = s.truth();
        for (k, name) in unbiased.iter().enumerate() {
            let (mean, se, _, _, _) = run(name, p, t, r, n, 7000 + (c * 16 + k) as u64);
            if (mean - truth).abs() > z * se {
                failures.push(format!(
                    "{name} on {p} at T {t}, r {r}: mean {mean}, truth {truth}, se {se}"
                ));
            }
        }
        let (mean, se, _, _, _) = run("track_length", p, t, r, n, 9000 + c as u64);
        let want = clipped_truth(p, t, r);
        assert!(
            (want - truth).abs() > 8.0 * se,
            "{p}: the clipped mean {want} is too close to the truth {truth} to test"
        );
        if (mean - want).abs() > z * se {
            failures.push(format!(
                "track_length on {p} at T {t}, r {r}: mean {mean}, want exp(−∫min(μ, μ̄)) = {want}, se {se}"
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The free-flight distance sampler (the first tentative collision of
/// `flights`) against its density μ̄(t)·e^{−τ̄(a, t)} on [a, b) plus the
/// escape probability e^{−τ̄(a, b)}, in the style of Mitsuba 3's
/// ChiSquareTest: 101 cells over [a, b) and one escape cell, cells with an
/// expected count below 5 pooled, a sample in a cell of zero probability
/// fails at once, p-value from the χ² distribution. Three majorants
/// (constant; three pieces with a zero piece; a dense one of τ̄ = 6), each
/// with 100 000 samples; α = 0.01 with a Šidák correction over the three.
#[test]
fn free_flight_distances_pass_a_chi_square_test() {
    let sigma = |_t: f64| 0.0;
    let cases: Vec<Vec<Piece>> = vec![
        Piece::constant(0.0, 2.0, 0.7).to_vec(),
        vec![
            Piece {
                t0: 0.0,
                t1: 0.5,
                mu: 2.0,
            },
            Piece {
                t0: 0.5,
                t1: 1.0,
                mu: 0.0,
            },
            Piece {
                t0: 1.0,
                t1: 2.0,
                mu: 0.5,
            },
        ],
        Piece::constant(0.0, 2.0, 3.0).to_vec(),
    ];
    let alpha = 1.0 - (1.0f64 - 0.01).powf(1.0 / cases.len() as f64);
    let n = 100_000u64;
    let cells = 101usize;
    for (ci, maj) in cases.iter().enumerate() {
        let p = Problem {
            a: 0.0,
            b: 2.0,
            sigma: &sigma,
            majorant: maj,
            minorant: &[],
        };
        let mut counts = vec![0u64; cells + 1];
        let mut u = Seeded::new(4242 + ci as u64);
        for _ in 0..n {
            let mut l = transmittance::Lookups::new(&sigma, Budget::default());
            // The first collision of the walker the trackers use.
            let mut first = None;
            flights::walk_majorant(&p, &mut u, &mut l, |_, _, c| {
                first = Some(c);
                false
            });
            match first {
                Some(c) => counts[((c.t / 2.0 * cells as f64) as usize).min(cells - 1)] += 1,
                None => counts[cells] += 1,
            }
        }
        let cdf = |t: f64| 1.0 - (-transmittance::depth(maj, 0.0, t)).exp();
        let mut expected: Vec<f64> = (0..cells)
            .map(|i| {
                let (lo, hi) = (
                    2.0 * i as f64 / cells as f64,
                    2.0 * (i + 1) as f64 / cells as f64,
                );
                (cdf(hi) - cdf(lo)) * n as f64
            })
            .collect();
        expected.push((1.0 - cdf(2.0)) * n as f64);
        for (i, (&c, &e)) in counts.iter().zip(&expected).enumerate() {
            assert!(
                !(c > 0 && e <= 0.0),
                "case {ci}: {c} samples in cell {i} of zero probability"
            );
        }
        // Pool cells below 5 expected, in order.
        let (mut chi2, mut dof, mut pool_c, mut pool_e) = (0.0, 0usize, 0.0, 0.0);
        for (&c, &e) in counts.iter().zip(&expected) {
            if e <= 0.0 {
                continue;
            }
            pool_c += c as f64;
            pool_e += e;
            if pool_e >= 5.0 {
                chi2 += (pool_c - pool_e).powi(2) / pool_e;
                dof += 1;
                pool_c = 0.0;
                pool_e = 0.0;
            }
        }
        if pool_e > 0.0 {
            chi2 += (pool_c - pool_e).powi(2) / pool_e;
            dof += 1;
        }
        let pval = 1.0 - ChiSquared::new((dof - 1) as f64).unwrap().cdf(chi2);
        assert!(
            pval > alpha,
            "case {ci}: χ² = {chi2} on {} dof, p = {pval} < {alpha}",
            dof - 1
        );
    }
}

/// Zero-variance gates: residual ratio tracking with μ_c = σ_t (the
/// constant profile's minorant is σ_t itself) and unbiased ray marching
/// on the constant profile give the truth on every estimate, to rounding
/// (relative 1e-12), across the whole 9 × 9 map.
#[test]
fn zero_variance_gates_hold_on_constant_extinction() {
    for name in ["residual_ratio", "unbiased_ray_marching"] {
        for c in GridSpec::default().cells(Profile::Const) {
            let truth = Profile::Const.at(-c.t_target.ln()).truth();
            let (_, _, _, lo, hi) = run(name, Profile::Const, c.t_target, c.r, 200, 5);
            assert!(
                (lo - truth).abs() <= 1e-12 * truth && (hi - truth).abs() <= 1e-12 * truth,
                "{name} at T {}, r {}: estimates in [{lo}, {hi}], truth {truth}",
                c.t_target,
                c.r
            );
        }
    }
}

/// Ratio tracking's lookups per estimate equal μ̄L, the expected number
/// of tentative collisions inside the segment: the count is Poisson(μ̄L),
/// so its mean over n estimates is within z·√(μ̄L/n). Six cells from
/// μ̄L ≈ 0.01 to 460 (and a piecewise majorant); α = 0.01 with a Šidák
/// correction over the seven.
#[test]
fn ratio_tracking_lookups_equal_the_majorant_depth() {
    let n = 20_000u64;
    let cells = [
        (Profile::Const, 0.99f64, 0.95f64),
        (Profile::LinInc, 0.5, 0.2),
        (Profile::Gauss, 0.5, 0.065),
        (Profile::Hole, 0.1, 0.3),
        (Profile::Scos, 0.01, 0.01),
        (Profile::Cos, 0.9, 0.45),
    ];
    let z = sidak_z(cells.len() + 1, 0.01);
    for (i, &(p, t, r)) in cells.iter().enumerate() {
        let (_, _, lk, _, _) = run("ratio", p, t, r, n, 300 + i as u64);
        let want = p.at(-t.ln()).majorant(r);
        assert!(
            (lk - want).abs() <= z * (want / n as f64).sqrt(),
            "{p} T {t} r {r}: {lk} lookups per estimate, μ̄L = {want}"
        );
    }
    // A piecewise majorant: τ̄ = 2·0.5 + 0 + 0.5·1 = 1.5.
    let maj = [
        Piece {
            t0: 0.0,
            t1: 0.5,
            mu: 2.0,
        },
        Piece {
            t0: 0.5,
            t1: 1.0,
            mu: 0.0,
        },
        Piece {
            t0: 1.0,
            t1: 2.0,
            mu: 0.5,
        },
    ];
    let sigma = |t: f64| if t < 0.5 { 1.0 } else { 0.2 };
    let p = Problem {
        a: 0.0,
        b: 2.0,
        sigma: &sigma,
        majorant: &maj,
        minorant: &[],
    };
    let est = (transmittance::entry("ratio").unwrap().make)();
    let mut u = Seeded::new(77);
    let lk: u64 = (0..n)
        .map(|_| est.estimate(&p, &mut u, Budget::default()).lookups)
        .sum();
    let mean = lk as f64 / n as f64;
    assert!((mean - 1.5).abs() <= z * (1.5 / n as f64).sqrt(), "{mean}");
}

/// An estimate that reaches its lookup budget stops there and says so.
#[test]
fn the_budget_stops_an_estimate_and_is_reported() {
    let s = Profile::Const.at(5.0);
    let maj = Piece::constant(0.0, 1.0, s.majorant(0.01));
    let sigma = move |x: f64| s.mu(x);
    let p = Problem {
        a: 0.0,
        b: 1.0,
        sigma: &sigma,
        majorant: &maj,
        minorant: &[],
    };
    for e in REGISTRY {
        let est = (e.make)();
        let r = est.estimate(&p, &mut Seeded::new(1), Budget(3));
        assert!(r.lookups <= 4, "{}: {} lookups", e.name, r.lookups);
        assert!(r.budget_hit, "{}", e.name);
    }
}
