//! The transmittance estimators' own accounts of their work, checked
//! against independent counts: every lookup an estimate reports is a call
//! of σ_t the test counted itself, and for the tracking estimators every
//! logarithm is one free flight (one uniform). Also the helpers every
//! estimator shares (`depth`, `matched_lookups`, `recip`). Written for the
//! sampled mutation score (docs/testing.md): the unbiasedness tests see
//! values, not counts, so a changed counter went unseen.

use mediabench::sampling::{Seeded, Uniform};
use mediabench::transmittance::{self, depth, recip, Budget, Piece, Problem, REGISTRY};
use std::cell::Cell;

/// A stream that counts its draws.
struct Counting<U: Uniform> {
    inner: U,
    draws: u64,
}

impl<U: Uniform> Uniform for Counting<U> {
    fn next(&mut self) -> f64 {
        self.draws += 1;
        self.inner.next()
    }
}

/// σ_t = 0.6 + 0.5·sin(3t) on [0, 4] under the bound 1.2 (two pieces).
fn sigma(t: f64) -> f64 {
    0.6 + 0.5 * (3.0 * t).sin()
}

#[test]
fn every_estimator_reports_exactly_the_lookups_it_made() {
    let majorant = [
        Piece {
            t0: 0.0,
            t1: 2.0,
            mu: 1.2,
        },
        Piece {
            t0: 2.0,
            t1: 4.0,
            mu: 1.15,
        },
    ];
    let minorant = [Piece {
        t0: 0.0,
        t1: 4.0,
        mu: 0.1,
    }];
    let mut checked = 0;
    for entry in REGISTRY {
        let est = (entry.make)();
        for seed in 0..40u64 {
            let calls = Cell::new(0u64);
            let counted = |t: f64| {
                calls.set(calls.get() + 1);
                sigma(t)
            };
            let p = Problem {
                a: 0.0,
                b: 4.0,
                sigma: &counted,
                majorant: &majorant,
                minorant: &minorant,
            };
            let mut u = Counting {
                inner: Seeded::new(7000 + seed),
                draws: 0,
            };
            let e = est.estimate(&p, &mut u, Budget::default());
            assert_eq!(
                e.lookups,
                calls.get(),
                "{} seed {seed}: lookups",
                entry.name
            );
            assert!(!e.budget_hit, "{}", entry.name);
            assert!(e.value.is_finite(), "{}", entry.name);
            // Every logarithm takes a uniform (a free flight or a Poisson
            // inversion), so there are never more logarithms than draws.
            assert!(
                e.lns <= u.draws,
                "{} seed {seed}: {} lns, {} draws",
                entry.name,
                e.lns,
                u.draws
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 40 * REGISTRY.len());
}

#[test]
fn tracking_counts_one_flight_per_logarithm() {
    let majorant = Piece::constant(0.0, 3.0, 1.2);
    let mut seen_absorbed = 0;
    for seed in 0..200u64 {
        for name in ["track_length", "ratio"] {
            let calls = Cell::new(0u64);
            let counted = |t: f64| {
                calls.set(calls.get() + 1);
                sigma(t)
            };
            let p = Problem {
                a: 0.0,
                b: 3.0,
                sigma: &counted,
                majorant: &majorant,
                minorant: &[],
            };
            let mut u = Counting {
                inner: Seeded::new(seed),
                draws: 0,
            };
            let est = (transmittance::entry(name).unwrap().make)();
            let e = est.estimate(&p, &mut u, Budget::default());
            assert_eq!(e.lookups, calls.get());
            assert_eq!(e.exps, 0, "{name}: tracking takes no exponential");
            if name == "ratio" {
                // A flight per tentative collision and the one that passes
                // b; a uniform per flight.
                assert_eq!(e.lns, e.lookups + 1, "{name} seed {seed}");
                assert_eq!(u.draws, e.lns, "{name} seed {seed}");
            } else {
                // Delta tracking: one more uniform per lookup (the
                // real-or-null test); it ends at a real collision (value 0,
                // no flight past b) or past b (value 1).
                assert_eq!(u.draws, e.lns + e.lookups, "{name} seed {seed}");
                if e.value == 0.0 {
                    assert_eq!(e.lns, e.lookups, "{name} seed {seed}");
                    seen_absorbed += 1;
                } else {
                    assert_eq!(e.value, 1.0);
                    assert_eq!(e.lns, e.lookups + 1, "{name} seed {seed}");
                }
            }
        }
    }
    // T ≈ 0.17 here: both endings occur.
    assert!(
        (100..200).contains(&seen_absorbed),
        "{seen_absorbed} absorbed of 200"
    );
}

#[test]
fn ray_marching_takes_the_matched_lookups_and_one_exponential() {
    let majorant = Piece::constant(0.0, 3.0, 1.2);
    let p = Problem {
        a: 0.0,
        b: 3.0,
        sigma: &sigma,
        majorant: &majorant,
        minorant: &[],
    };
    // τ̄ = 3.6: ⌈τ̄⌉ = 4 strata.
    assert_eq!(p.matched_lookups(), 4);
    let est = (transmittance::entry("ray_marching").unwrap().make)();
    let mut u = Counting {
        inner: Seeded::new(3),
        draws: 0,
    };
    let e = est.estimate(&p, &mut u, Budget::default());
    assert_eq!((e.lookups, e.exps, e.lns, u.draws), (4, 1, 0, 4));
    // Its value is exp(−Σσ·h) over one jittered point per stratum.
    let mut v = Seeded::new(3);
    let h = 0.75;
    let od: f64 = (0..4).map(|j| sigma((j as f64 + v.next()) * h)).sum();
    assert!(
        (e.value - (-od * h).exp()).abs() < 1e-15,
        "{} against {}",
        e.value,
        (-od * h).exp()
    );
    // Under a budget of 2 lookups it stops after two strata and says so.
    let mut u = Seeded::new(3);
    let cut = est.estimate(&p, &mut u, Budget(2));
    assert!(cut.budget_hit);
    assert_eq!((cut.lookups, cut.exps), (2, 1));
}

#[test]
fn matched_lookups_and_depth_at_their_edges() {
    let zero = |_: f64| 0.0;
    let problem = |majorant: &'static [Piece], a: f64, b: f64| -> u64 {
        Problem {
            a,
            b,
            sigma: &zero,
            majorant,
            minorant: &[],
        }
        .matched_lookups()
    };
    static EXACT: [Piece; 1] = [Piece {
        t0: 0.0,
        t1: 2.0,
        mu: 1.5,
    }];
    static SMALL: [Piece; 1] = [Piece {
        t0: 0.0,
        t1: 1.0,
        mu: 0.25,
    }];
    static NONE: [Piece; 1] = [Piece {
        t0: 0.0,
        t1: 1.0,
        mu: 0.0,
    }];
    static HUGE: [Piece; 1] = [Piece {
        t0: 0.0,
        t1: 1.0,
        mu: 1e300,
    }];
    static INF: [Piece; 1] = [Piece {
        t0: 0.0,
        t1: 1.0,
        mu: f64::INFINITY,
    }];
    assert_eq!(problem(&EXACT, 0.0, 2.0), 3); // τ̄ = 3 exactly
    assert_eq!(problem(&EXACT, 0.0, 1.5), 3); // 2.25 → 3
    assert_eq!(problem(&SMALL, 0.0, 1.0), 1); // 0.25 → 1
    assert_eq!(problem(&NONE, 0.0, 1.0), 1); // 0 → at least 1
    assert_eq!(problem(&HUGE, 0.0, 1.0), 1_000_000_000_000_000); // capped at 1e15
    assert_eq!(problem(&INF, 0.0, 1.0), 1); // not finite → 1
                                            // depth clips every piece to [a, b], and a gap counts 0.
    let pieces = [
        Piece {
            t0: -1.0,
            t1: 1.0,
            mu: 2.0,
        },
        Piece {
            t0: 1.0,
            t1: 2.0,
            mu: 3.0,
        },
        Piece {
            t0: 3.0,
            t1: 5.0,
            mu: 7.0,
        },
    ];
    assert_eq!(depth(&pieces, 0.0, 4.0), 2.0 + 3.0 + 7.0);
    assert_eq!(depth(&pieces, 0.5, 1.5), 1.0 + 1.5);
    assert_eq!(depth(&pieces, 2.0, 3.0), 0.0);
    assert_eq!(depth(&pieces, 4.0, 4.0), 0.0);
}

#[test]
fn reciprocals_inside_and_beyond_the_table() {
    for i in [1u64, 2, 3, 7, 127, 128, 129, 1000] {
        assert_eq!(recip(i), 1.0 / i as f64, "1/{i}");
    }
}

/// The smallest n with P(N ≤ n) ≥ `level` for N ~ Poisson(τ), summed in
/// log space (ln p_k = −τ + k·ln τ − ln k!), an independent route from
/// the estimator's product recursion; also the CDF just below and at n.
fn poisson_quantile(tau: f64, level: f64) -> (u64, f64, f64) {
    let mut ln_fact = 0.0;
    let mut cdf = (-tau).exp();
    let mut below = 0.0;
    let mut k = 0u64;
    while cdf < level {
        below = cdf;
        k += 1;
        ln_fact += (k as f64).ln();
        cdf += (-tau + k as f64 * tau.ln() - ln_fact).exp();
    }
    (k, below, cdf)
}

#[test]
fn the_cmf_series_takes_the_poisson_quantile_of_orders_before_its_roulette() {
    // pseries_cdf takes every order i ≤ n whose Poisson(τ̄) CDF is below
    // its level (0.99) deterministically, then continues by roulette with
    // survival min(1, τ̄/i). So every estimate makes at least n lookups,
    // and one whose roulette stops at once (probability 1 − τ̄/(n + 1),
    // 7.6% at τ̄ = 800) exactly n. A wrong Poisson recursion leaves the
    // estimate unbiased (the roulette makes up the missing orders) but
    // moves n: at τ̄ = 800 (past 708, where e^{−τ̄} underflows and the
    // recursion runs in extended range) a product τ̄·i in place of τ̄/i
    // stops after a few orders, and the roulette (certain up to i = τ̄)
    // then ends below n in 93% of estimates. Deterministic given the
    // seeds; 100 estimates see the minimum with probability
    // 1 − 0.924^100 > 0.9996 at τ̄ = 800.
    let est = (transmittance::entry("pseries_cdf").unwrap().make)();
    for tau in [3.5f64, 30.0, 700.25, 800.0, 2000.0] {
        let (n, below, at) = poisson_quantile(tau, 0.99);
        // The quantile is not within the log-space sum's rounding of the
        // level.
        assert!(
            below < 0.99 - 1e-9 && at > 0.99 + 1e-9,
            "τ̄ {tau}: {below} {at}"
        );
        // σ_t = τ̄/2 on [0, 1] under the bound τ̄: every term's factor
        // τ̄·(1 − σ_t/μ̄)/i = τ̄/(2i).
        let majorant = Piece::constant(0.0, 1.0, tau);
        let half = |_: f64| 0.5 * tau;
        let p = Problem {
            a: 0.0,
            b: 1.0,
            sigma: &half,
            majorant: &majorant,
            minorant: &[],
        };
        let mut fewest = u64::MAX;
        for seed in 0..100u64 {
            let e = est.estimate(&p, &mut Seeded::new(9100 + seed), Budget::default());
            assert!(!e.budget_hit, "τ̄ {tau}");
            assert!(
                e.lookups >= n,
                "τ̄ {tau} seed {seed}: {} lookups, the prefix is {n}",
                e.lookups
            );
            fewest = fewest.min(e.lookups);
        }
        assert_eq!(fewest, n, "τ̄ {tau}: no estimate stopped at the prefix");
    }
}

#[test]
fn extended_products_keep_a_subnormal_factor_exact() {
    // An extended number with a non-zero exponent renormalises a product
    // whose mantissa leaves its range; a subnormal factor must then be
    // read with its true exponent (it is scaled up by 2^64 to find it).
    use mediabench::transmittance::extended::Ext;
    for (e, f) in [
        (1000i64, 3.0e-310),
        (1060, f64::from_bits(1)),
        (-5, 1.5e-320),
        (2000, -2.0e-312),
    ] {
        let mut x = Ext { m: 1.0, e };
        x.mul(f);
        // 2^e·f, exact: f is a power of two times an integer below 2^52,
        // and e is folded in through the exponent.
        let want_ln = e as f64 * std::f64::consts::LN_2 + f.abs().ln();
        let got_ln = x.m.abs().ln() + x.e as f64 * std::f64::consts::LN_2;
        assert!(
            (got_ln - want_ln).abs() <= 1e-12 * want_ln.abs().max(1.0),
            "2^{e}·{f:e}: {x:?}"
        );
        assert_eq!(x.m.signum(), f.signum(), "2^{e}·{f:e}: {x:?}");
        // Where the product is an f64, get() gives it exactly.
        let plain = 2f64.powi(e as i32) * f;
        if plain.is_normal() && (e as f64) < 1023.0 {
            assert_eq!(x.get(), plain, "2^{e}·{f:e}");
        }
    }
    // Back down to the plain range: 2^1074 · 2^−1074 = 1.
    let mut x = Ext { m: 1.0, e: 1074 };
    x.mul(f64::from_bits(1));
    assert_eq!(x.get(), 1.0, "{x:?}");
}

/// σ_t = 0.6 + 0.5·sin(3t), counting and recording every lookup.
fn recorded<'a>(seen: &'a std::cell::RefCell<Vec<f64>>) -> impl Fn(f64) -> f64 + 'a {
    move |t: f64| {
        let s = sigma(t);
        seen.borrow_mut().push(s);
        s
    }
}

#[test]
fn povray_shadow_cut_by_its_budget_returns_the_sub_intervals_it_completed() {
    // POV-Ray's shadow-ray scheme on [0, 4], K = 5 sub-intervals of width
    // 4/5: lookups at the start, then per sub-interval its end and its
    // midpoint; each complete sub-interval adds (σ_start + σ_mid +
    // σ_end)/3·(4/5). Cut by a budget of B lookups, the estimate stops
    // (saying so) and is the transmittance of the sub-intervals it
    // completed, whether the budget falls between two sub-intervals or
    // between a sub-interval's two lookups; at jitter 0 and jittered.
    use mediabench::transmittance::povray_shadow::{PovrayShadow, Samples};
    use mediabench::transmittance::Estimator;
    use std::cell::RefCell;
    let majorant = Piece::constant(0.0, 4.0, 1.2);
    let mut checked = 0;
    for jitter in [0.0, 1.0] {
        let est = PovrayShadow {
            samples: Samples::Fixed(10),
            jitter,
        };
        for budget in 1..=12u64 {
            let seen = RefCell::new(Vec::new());
            let s = recorded(&seen);
            let p = Problem {
                a: 0.0,
                b: 4.0,
                sigma: &s,
                majorant: &majorant,
                minorant: &[],
            };
            let e = est.estimate(&p, &mut Seeded::new(40 + budget), Budget(budget));
            let seen = seen.take();
            assert_eq!(e.lookups, budget.min(11), "jitter {jitter} budget {budget}");
            assert_eq!(seen.len() as u64, e.lookups);
            assert_eq!(e.budget_hit, budget < 11, "jitter {jitter} budget {budget}");
            // Complete sub-intervals: pairs (end, midpoint) after the start;
            // each starts where the last ended.
            let done = (seen.len() - 1) / 2;
            let mut od = 0.0;
            let mut start = seen[0];
            for j in 0..done {
                let (end, mid) = (seen[1 + 2 * j], seen[2 + 2 * j]);
                od += (start + mid + end) / 3.0;
                start = end;
            }
            let want = (-od * 4.0 / 5.0).exp();
            assert!(
                (e.value - want).abs() <= 1e-15 * want,
                "jitter {jitter} budget {budget}: {} against {want} ({done} sub-intervals)",
                e.value
            );
            if done > 0 && budget < 11 {
                checked += 1;
            }
        }
    }
    // Cuts with at least one sub-interval done: budgets 3..=10 at each
    // jitter.
    assert_eq!(checked, 16);
}

#[test]
fn unbiased_ray_marching_cut_after_its_pilot_is_ray_marching() {
    // Cut once the pilot comb's M lookups are spent, unbiased ray marching
    // has the control τ_c = h·Σσ and nothing more: its estimate is then
    // ray marching's e^{−τ_c}. σ_t varies by about 1 over the segment, so
    // the roulette asks for order 1 or more with probability about 1 and
    // the cut falls inside the orders' loop.
    use std::cell::RefCell;
    let majorant = Piece::constant(0.0, 4.0, 1.2);
    let est = (transmittance::entry("unbiased_ray_marching").unwrap().make)();
    let mut cut_in_orders = 0;
    for seed in 0..20u64 {
        let seen = RefCell::new(Vec::new());
        let s = recorded(&seen);
        let p = Problem {
            a: 0.0,
            b: 4.0,
            sigma: &s,
            majorant: &majorant,
            minorant: &[],
        };
        let m = p.matched_lookups();
        let e = est.estimate(&p, &mut Seeded::new(600 + seed), Budget(m));
        let seen = seen.take();
        assert_eq!(e.lookups, m);
        let h = 4.0 / m as f64;
        let tau_c = seen.iter().sum::<f64>() * h;
        if e.budget_hit {
            assert!(
                (e.value - (-tau_c).exp()).abs() <= 1e-15,
                "seed {seed}: {} against e^-{tau_c}",
                e.value
            );
            cut_in_orders += 1;
        }
    }
    assert!(
        cut_in_orders >= 15,
        "{cut_in_orders} of 20 cut in the orders"
    );
}

#[test]
fn the_cmf_series_is_unbiased_where_its_roulette_weights_are_extended() {
    // τ̄ = 800 with σ_t = 0.001·μ̄: the weights τ̄'^i/i! (τ̄' = 799.2) pass
    // 2^1000 long before the prefix ends (n = 867), so the roulette's terms
    // are extended numbers, each divided by its survival probability; the
    // terms past the prefix carry about 1% of T. T = e^{−0.8}. 400
    // estimates, |z| ≤ 4 (α = 6.3e-5): the standard error is about 4e-4
    // of T (seen: sd 3.6e-3 per estimate), so a bias of 1.6e-3·T (a sixth
    // of what the roulette carries) is seen at z ≈ 4.
    let tau = 800.0;
    let majorant = Piece::constant(0.0, 1.0, tau);
    let thin = |_: f64| 0.001 * tau;
    let p = Problem {
        a: 0.0,
        b: 1.0,
        sigma: &thin,
        majorant: &majorant,
        minorant: &[],
    };
    let est = (transmittance::entry("pseries_cdf").unwrap().make)();
    let want = (-0.8f64).exp();
    let n = 400;
    let mut u = Seeded::new(4242);
    let (mut s1, mut s2) = (0.0, 0.0);
    let mut past = 0;
    for _ in 0..n {
        let e = est.estimate(&p, &mut u, Budget::default());
        assert!(!e.budget_hit && e.value.is_finite());
        if e.lookups > 867 {
            past += 1;
        }
        s1 += e.value;
        s2 += e.value * e.value;
    }
    let mean = s1 / n as f64;
    let sd = (s2 / n as f64 - mean * mean).max(0.0).sqrt();
    let z = (mean - want) / (sd / (n as f64).sqrt());
    assert!(past > n / 2, "only {past} estimates went past the prefix");
    assert!(
        z.abs() <= 4.0,
        "mean {mean} against {want}: z {z:.2}, sd {sd:e}"
    );
    println!("pseries_cdf at τ̄ 800: mean {mean} want {want} z {z:.2} sd {sd:e}");
}

#[test]
fn extended_numbers_keep_zero_and_the_sign_of_an_infinite_product() {
    use mediabench::transmittance::extended::Ext;
    let f = |_: f64| 0.0;
    let mut l = transmittance::Lookups::new(&f, Budget::default());
    // An infinite factor: the IEEE product, sign included.
    let mut x = Ext { m: -1.5, e: 7 };
    x.mul(f64::NEG_INFINITY);
    assert_eq!(x.get(), f64::INFINITY, "{x:?}");
    let mut x = Ext { m: 1.5, e: -7 };
    x.mul(f64::INFINITY);
    assert_eq!(x.get(), f64::INFINITY, "{x:?}");
    // Zero times e^{−τ} is zero, whatever the exponent or τ.
    for (e, tau) in [(5i64, 1.0f64), (-3, 800.0), (0, 800.0)] {
        let z = Ext { m: 0.0, e };
        let v = z.times_exp_neg(&mut l, tau, (-tau).exp());
        assert_eq!(v, 0.0, "0·2^{e}·e^-{tau}");
    }
}

#[test]
fn the_estimator_names_list_every_registry_row() {
    let names = transmittance::names();
    let listed: Vec<&str> = names.split(", ").collect();
    assert_eq!(listed.len(), REGISTRY.len(), "{names}");
    for (name, entry) in listed.iter().zip(REGISTRY) {
        assert_eq!(*name, entry.name);
        assert!(transmittance::entry(name).is_some(), "{name}");
    }
}
