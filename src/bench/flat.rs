//! Flat loops: transmittance estimators written out without the harness
//! (docs/performance.md, "Harness and arithmetic").
//!
//! Each function is one estimator of [`crate::transmittance`], on a
//! problem whose majorant is one piece covering the segment, as one
//! straight loop: σ_t through the same `&dyn Fn` and the draws through the
//! same `&mut dyn Uniform` as the estimator and the bare loop, the same
//! arithmetic in the same order, and nothing else: no [`Lookups`]
//! counters or budget test in the loop, no flight walker over pieces, no
//! [`TEstimate`]. They return the estimator's value bit for bit (checked
//! by the tests below), so that the time between an estimate and its flat
//! loop is the harness's, and the time between the flat loop and the bare
//! loop is what the estimator computes besides its lookups, draws,
//! logarithms and exponentials.
//!
//! They are measurement apparatus for `mediabench bench`, never used to
//! produce results.
//!
//! [`Lookups`]: crate::transmittance::Lookups
//! [`TEstimate`]: crate::transmittance::TEstimate

use crate::transmittance::extended::Ext;
use crate::transmittance::{at_most, nonneg, recip, residual_ratio, Budget, Lookups, Problem};
use crate::uniform::Uniform;

/// A flat loop: the estimate of `p` from `u`.
pub type FlatFn = fn(&Problem, &mut dyn Uniform) -> f64;

/// The estimators that have a flat loop, by registry name.
pub const FLAT: &[(&str, FlatFn)] = &[
    ("ratio", ratio),
    ("residual_ratio", residual_ratio),
    ("next_flight_ratio", next_flight_ratio),
    ("unidirectional", unidirectional),
    ("pseries_next_flight_ratio", pseries_next_flight_ratio),
    ("pseries_cumulative", pseries_cumulative),
];

/// The flat loop of the estimator named `name`, if it has one.
pub fn flat(name: &str) -> Option<FlatFn> {
    FLAT.iter().find(|(n, _)| *n == name).map(|&(_, f)| f)
}

/// True when the flat loops apply to `p`: a segment of positive length,
/// a majorant of one positive piece that covers it, and a minorant of at
/// most one piece. (They also assume the default [`Budget`] is not
/// reached, which no estimate of the benchmark's cells comes near.)
pub fn applies(p: &Problem) -> bool {
    let one = match p.majorant {
        [q] => q.mu > 0.0 && q.mu.is_finite() && q.t0 <= p.a && q.t1 >= p.b,
        _ => false,
    };
    p.b > p.a && one && p.minorant.len() <= 1
}

/// The one majorant piece's value μ̄, its part [lo, hi) of the segment
/// and 1/μ̄.
#[inline(always)]
fn piece(p: &Problem) -> (f64, f64, f64, f64) {
    let q = p.majorant[0];
    (q.mu, q.t0.max(p.a), q.t1.min(p.b), 1.0 / q.mu)
}

/// The free flights at rate `rate` (1/rate = `ri`) from a to `hi`:
/// `visit(t, e)` at each tentative collision t reached by the optical
/// depth e of its flight. The flight that passes `hi` ends the walk
/// (its draw and logarithm taken).
#[inline(always)]
fn flights(
    a: f64,
    hi: f64,
    rate: f64,
    ri: f64,
    u: &mut dyn Uniform,
    mut visit: impl FnMut(f64, f64),
) {
    let mut t = a;
    loop {
        let e = -(1.0 - u.next()).ln();
        if hi > t && rate > 0.0 && e < rate * (hi - t) {
            t += e * ri;
            visit(t, e);
        } else {
            return;
        }
    }
}

/// Ratio tracking ([`crate::transmittance::ratio`]).
pub fn ratio(p: &Problem, u: &mut dyn Uniform) -> f64 {
    let (mu, _, hi, ri) = piece(p);
    let mut w = 1.0;
    flights(p.a, hi, mu, ri, u, |t, _| w *= 1.0 - (p.sigma)(t) * ri);
    w
}

/// Residual ratio tracking ([`crate::transmittance::residual_ratio`]).
pub fn residual_ratio(p: &Problem, u: &mut dyn Uniform) -> f64 {
    let q = p.majorant[0];
    let c = residual_ratio::control(p.minorant, &q);
    let hi = q.t1.min(p.b);
    let lo = q.t0.max(p.a);
    let mut w = (-(c * (hi - lo))).exp();
    let rate = q.mu - c;
    let ri = 1.0 / rate;
    flights(p.a, hi, rate, ri, u, |t, _| {
        w *= 1.0 - ((p.sigma)(t) - c) * ri
    });
    w
}

/// Next-flight ratio tracking ([`crate::transmittance::next_flight`]).
pub fn next_flight_ratio(p: &Problem, u: &mut dyn Uniform) -> f64 {
    let (mu, _, hi, ri) = piece(p);
    let total = p.majorant_depth();
    let (mut w, mut done) = (1.0, 0.0);
    let mut est = (-total).exp();
    flights(p.a, hi, mu, ri, u, |t, e| {
        done += e;
        w *= 1.0 - (p.sigma)(t) * ri;
        est += w * (-nonneg(total - done)).exp();
    });
    est
}

/// The unidirectional MIS estimator
/// ([`crate::transmittance::unidirectional`]).
pub fn unidirectional(p: &Problem, u: &mut dyn Uniform) -> f64 {
    let (mu, _, hi, ri) = piece(p);
    let total = p.majorant_depth();
    let (mut w, mut done, mut est) = (1.0, 0.0, 0.0);
    let mut v = (-nonneg(total)).exp();
    flights(p.a, hi, mu, ri, u, |t, e| {
        est += w * v / (1.0 + v);
        done += e;
        w *= 1.0 - (p.sigma)(t) * ri;
        v = (-nonneg(total - done)).exp();
    });
    est + w * 2.0 * v / (1.0 + v)
}

/// The point at majorant depth `s` of [lo, hi) (as `flights::Points` on
/// a one-piece majorant).
#[inline(always)]
fn at(lo: f64, hi: f64, inv: f64, s: f64) -> f64 {
    at_most(lo + s * inv, hi)
}

/// Power-series next-flight ratio tracking
/// ([`crate::transmittance::pseries_next_flight`]).
pub fn pseries_next_flight_ratio(p: &Problem, u: &mut dyn Uniform) -> f64 {
    let (_, lo, hi, inv) = piece(p);
    let tau = p.majorant_depth();
    let u0 = u.next();
    let mut l = Lookups::new(p.sigma, Budget::default());
    let mut term = Ext::exp_neg(&mut l, tau);
    let mut pois = term;
    let mut cdf = pois.get();
    let mut est = term.get();
    let mut i = 0u64;
    while cdf < u0 {
        i += 1;
        let x = at(lo, hi, inv, u.next() * tau);
        term.mul(tau * (1.0 - (p.sigma)(x) * inv) * recip(i));
        est += term.get() / (1.0 - cdf);
        pois.mul(tau * recip(i));
        cdf += pois.get();
    }
    est
}

/// The cumulative power series
/// ([`crate::transmittance::pseries_cumulative`]).
pub fn pseries_cumulative(p: &Problem, u: &mut dyn Uniform) -> f64 {
    let (_, lo, hi, inv) = piece(p);
    let tau = p.majorant_depth();
    let scale = (-tau).exp();
    let mut rho = u.next();
    let mut w = Ext::new(1.0);
    let mut sum = Ext::new(0.0);
    let mut i = 0u64;
    loop {
        i += 1;
        let x = at(lo, hi, inv, u.next() * tau);
        let step = tau * (1.0 - (p.sigma)(x) * inv) * recip(i);
        let a = if w.e == 0 {
            at_most((w.m * step).abs(), 1.0)
        } else {
            let mut ws = w;
            ws.mul(step);
            at_most(ws.get().abs(), 1.0)
        };
        sum.add(w);
        if a <= rho {
            break;
        }
        w.mul(step);
        if a < 1.0 {
            let ra = 1.0 / a;
            rho *= ra;
            w.mul(ra);
        }
    }
    let mut l = Lookups::new(p.sigma, Budget::default());
    sum.times_exp_neg(&mut l, tau, scale)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::canonical::Profile;
    use crate::transmittance::{entry, Piece};
    use crate::uniform::Seeded;

    /// Every flat loop returns its estimator's value bit for bit, estimate
    /// after estimate from one stream (so that the draws agree too), on
    /// the benchmark's cells and on cells across the canonical grid of
    /// every profile: T from 0.9 to 1e-4 (τ̄ up to about 180) and r from
    /// 0.05 to 1, with the minorant as residual ratio tracking's control.
    #[test]
    fn flat_loops_return_their_estimators_values_bit_for_bit() {
        let mut compared = 0u64;
        for profile in Profile::ALL {
            for t in [0.9, 0.5, 0.1, 1e-4] {
                for r in [0.05, 0.065, 0.3, 1.0] {
                    let s = profile.at(-f64::ln(t));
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
                    assert!(applies(&p));
                    for &(name, f) in FLAT {
                        let est = (entry(name).unwrap().make)();
                        let (mut ue, mut uf) = (Seeded::new(11), Seeded::new(11));
                        for k in 0..64 {
                            let e = est.estimate(&p, &mut ue, Budget::default());
                            let v = f(&p, &mut uf);
                            assert_eq!(
                                e.value.to_bits(),
                                v.to_bits(),
                                "{name} on {profile:?} T {t} r {r}, estimate {k}: {} vs {v}",
                                e.value
                            );
                            compared += 1;
                        }
                        // Both took the same draws.
                        assert_eq!(ue.next().to_bits(), uf.next().to_bits(), "{name}: draws");
                    }
                }
            }
        }
        assert_eq!(compared, 7 * 16 * FLAT.len() as u64 * 64);
    }

    #[test]
    fn every_flat_loop_names_a_registry_row() {
        for (name, _) in FLAT {
            assert!(entry(name).is_some(), "{name}");
        }
        assert!(flat("track_length").is_none());
    }

    #[test]
    fn flat_loops_apply_only_to_one_covering_piece() {
        let sigma = |_: f64| 1.0;
        let two = [
            Piece::constant(0.0, 0.5, 2.0)[0],
            Piece::constant(0.5, 1.0, 2.0)[0],
        ];
        let short = Piece::constant(0.0, 0.5, 2.0);
        let ok = Piece::constant(0.0, 1.0, 2.0);
        let p = |m: &'static [Piece], a: f64, b: f64| Problem {
            a,
            b,
            sigma: &sigma,
            majorant: m,
            minorant: &[],
        };
        let leak = |m: [Piece; 2]| -> &'static [Piece] { Box::leak(Box::new(m)) };
        let leak1 = |m: [Piece; 1]| -> &'static [Piece] { Box::leak(Box::new(m)) };
        assert!(applies(&p(leak1(ok), 0.0, 1.0)));
        assert!(!applies(&p(leak(two), 0.0, 1.0)));
        assert!(!applies(&p(leak1(short), 0.0, 1.0)));
        assert!(!applies(&p(leak1(ok), 0.5, 0.5)));
        assert!(!applies(&p(
            leak1(Piece::constant(0.0, 1.0, 0.0)),
            0.0,
            1.0
        )));
    }
}
