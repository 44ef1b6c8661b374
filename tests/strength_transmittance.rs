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
