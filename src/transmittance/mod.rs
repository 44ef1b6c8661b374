//! Transmittance estimators on one segment and one channel
//! (docs/transmittance.md): T(a, b) = exp(−∫ₐᵇ σ_t) from point lookups of
//! σ_t, a piecewise-constant majorant and a uniform random stream.
//!
//! Every estimator is one file and one row of [`REGISTRY`]; the study, the
//! tests and the benchmark reach them only through [`Estimator`] and the
//! registry, so a new estimator is one file plus one row.
//!
//! Cost is counted in lookups (one evaluation of σ_t at a point). Every
//! estimate runs under a [`Budget`] of lookups; an estimate that reaches it
//! stops, returns what it has and says so ([`TEstimate::budget_hit`]), so
//! that a caller counts and reports it instead of being silently biased.

pub mod extended;
pub mod flights;
pub mod next_flight;
pub mod povray_shadow;
pub mod pseries_cdf;
pub mod pseries_cumulative;
pub mod pseries_next_flight;
pub mod pseries_ratio;
pub mod ratio;
pub mod ray_marching;
pub mod residual_ratio;
pub mod track_length;
pub mod unbiased_ray_marching;
pub mod unidirectional;

use crate::uniform::Uniform;

/// One piece of a piecewise-constant bound: the value `mu` on [t0, t1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Piece {
    pub t0: f64,
    pub t1: f64,
    pub mu: f64,
}

impl Piece {
    /// A constant bound `mu` over [t0, t1): a one-piece majorant.
    pub fn constant(t0: f64, t1: f64, mu: f64) -> [Piece; 1] {
        [Piece { t0, t1, mu }]
    }
}

/// The most lookups one estimate may take.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Budget(pub u64);

impl Default for Budget {
    /// 2^22 lookups: far above any cell of the canonical study.
    fn default() -> Self {
        Budget(1 << 22)
    }
}

/// The segment, the medium along it and what the estimator may know of it.
#[derive(Clone, Copy)]
pub struct Problem<'a> {
    /// Segment start.
    pub a: f64,
    /// Segment end (b ≥ a).
    pub b: f64,
    /// σ_t at a ray parameter t: one call is one lookup.
    pub sigma: &'a dyn Fn(f64) -> f64,
    /// The majorant: pieces in order, covering [a, b] (pieces outside are
    /// ignored; a gap counts as a majorant of 0). A constant majorant is
    /// one piece. It need not bound σ_t: how each estimator behaves where
    /// it does not is in its file.
    pub majorant: &'a [Piece],
    /// A minorant (≤ σ_t), in the same form; empty when unknown (0).
    pub minorant: &'a [Piece],
}

impl Problem<'_> {
    /// The majorant's optical depth τ̄ = ∫ₐᵇ μ̄ over the segment.
    pub fn majorant_depth(&self) -> f64 {
        depth(self.majorant, self.a, self.b)
    }

    /// The lookup count matched to the tracking estimators', for
    /// estimators without a majorant: ⌈τ̄⌉ (the expected number of
    /// tentative collisions of delta and ratio tracking), at least 1.
    pub fn matched_lookups(&self) -> u64 {
        let d = self.majorant_depth();
        if d > 0.0 && d <= 1e15 {
            // ⌈d⌉ from the truncation, exact below 2^53: the same count
            // as `f64::ceil`, without its libm call (the release build's
            // x86-64 baseline has no rounding instruction).
            let t = d as u64;
            return if (t as f64) < d { t + 1 } else { t };
        }
        let n = d.ceil();
        if n.is_finite() && n >= 1.0 {
            n.min(1e15) as u64
        } else {
            1
        }
    }
}

/// ∫ₐᵇ of a piecewise-constant bound.
pub fn depth(pieces: &[Piece], a: f64, b: f64) -> f64 {
    pieces
        .iter()
        .map(|p| {
            let lo = p.t0.max(a);
            let hi = p.t1.min(b);
            if hi > lo {
                p.mu * (hi - lo)
            } else {
                0.0
            }
        })
        .sum()
}

/// One estimate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TEstimate {
    /// The transmittance estimate (may be negative or above 1 for the
    /// ratio-type and power-series estimators).
    pub value: f64,
    /// σ_t lookups spent.
    pub lookups: u64,
    /// True when the estimate stopped at the budget (its value is then
    /// what it had, and biased).
    pub budget_hit: bool,
    /// Natural logarithms the estimate computed (free flights, the
    /// Poisson inversion), counted by the estimator as it makes them.
    pub lns: u64,
    /// Exponentials the estimate computed (e^{−τ̄}, e^{−τ̄(t, b)} per
    /// vertex, e^{−od}), counted the same way. Together with `lookups`
    /// and the uniform draws this is the estimate's own work, which the
    /// bare loop of `mediabench bench` repeats (docs/performance.md).
    pub exps: u64,
}

/// Counts lookups against a budget, and the logarithms and exponentials
/// an estimate makes (every one goes through [`Lookups::ln`] or
/// [`Lookups::exp`]).
pub struct Lookups<'a> {
    sigma: &'a dyn Fn(f64) -> f64,
    pub used: u64,
    limit: u64,
    /// ln calls so far.
    pub lns: u64,
    /// exp calls so far.
    pub exps: u64,
}

impl<'a> Lookups<'a> {
    /// A counter over `sigma` with `budget`.
    #[inline]
    pub fn new(sigma: &'a dyn Fn(f64) -> f64, budget: Budget) -> Self {
        Lookups {
            sigma,
            used: 0,
            limit: budget.0,
            lns: 0,
            exps: 0,
        }
    }

    /// ln(x), counted.
    #[inline(always)]
    pub fn ln(&mut self, x: f64) -> f64 {
        self.lns += 1;
        x.ln()
    }

    /// exp(x), counted.
    #[inline(always)]
    pub fn exp(&mut self, x: f64) -> f64 {
        self.exps += 1;
        x.exp()
    }

    /// A free-flight distance −ln(1 − ξ) with rate 1 (an Exp(1) optical
    /// depth): one uniform and one counted logarithm.
    #[inline(always)]
    pub fn exp1(&mut self, u: &mut dyn Uniform) -> f64 {
        -self.ln(1.0 - u.next())
    }

    /// σ_t(t), counted.
    #[inline(always)]
    pub fn at(&mut self, t: f64) -> f64 {
        self.used += 1;
        (self.sigma)(t)
    }

    /// True once the budget is used up.
    #[inline(always)]
    pub fn exhausted(&self) -> bool {
        self.used >= self.limit
    }

    /// The estimate `value` with the lookups used.
    #[inline]
    pub fn done(&self, value: f64) -> TEstimate {
        TEstimate {
            value,
            lookups: self.used,
            budget_hit: false,
            lns: self.lns,
            exps: self.exps,
        }
    }

    /// The estimate `value`, stopped at the budget.
    #[inline]
    pub fn cut(&self, value: f64) -> TEstimate {
        TEstimate {
            value,
            lookups: self.used,
            budget_hit: true,
            lns: self.lns,
            exps: self.exps,
        }
    }
}

/// max(x, 0) as one comparison: the value `x.max(0.0)` has wherever it is
/// used here (a NaN x gives 0 either way; a −0 may come back as +0, which
/// e^{−x} does not tell apart), without `f64::max`'s NaN handling on the
/// trackers' per-vertex path.
#[inline(always)]
pub fn nonneg(x: f64) -> f64 {
    if x > 0.0 {
        x
    } else {
        0.0
    }
}

/// min(x, hi) as one comparison, for an `hi` that is not NaN: the value of
/// `x.min(hi)` (a NaN x gives hi either way) without `f64::min`'s NaN
/// handling, on the power series' per-term paths.
#[inline(always)]
pub fn at_most(x: f64, hi: f64) -> f64 {
    if x < hi {
        x
    } else {
        hi
    }
}

/// Reciprocals 1/i of the first orders, so that the power series multiply
/// instead of dividing per term.
const RECIPS: [f64; 128] = {
    let mut r = [0.0; 128];
    let mut i = 1;
    while i < 128 {
        r[i] = 1.0 / i as f64;
        i += 1;
    }
    r
};

/// 1/i for an order i ≥ 1 (from a table below 128).
#[inline(always)]
pub fn recip(i: u64) -> f64 {
    match RECIPS.get(i as usize) {
        Some(&r) => r,
        None => 1.0 / i as f64,
    }
}

/// A transmittance estimator.
pub trait Estimator: Sync + Send {
    /// One estimate of T(a, b) for `p`, drawing from `u`, within `budget`.
    fn estimate(&self, p: &Problem, u: &mut dyn Uniform, budget: Budget) -> TEstimate;
}

/// One registry row.
pub struct Entry {
    /// The name used in experiment files, canonical.csv and charts.
    pub name: &'static str,
    /// True when the estimator needs a majorant (tracking and power
    /// series); false for those that only take its lookup count.
    pub needs_majorant: bool,
    /// True when the estimator is unbiased (whatever the majorant, unless
    /// its file says otherwise).
    pub unbiased: bool,
    /// True when its lookups are at the tentative collisions of free
    /// flights ([`flights`]): each position follows from the previous one
    /// and its flight's logarithm, so a lookup waits for both. The bare
    /// loop of `mediabench bench` keeps that dependency
    /// (docs/performance.md).
    pub flights: bool,
    /// Its parameters and how they are chosen, in words.
    pub parameters: &'static str,
    /// The estimator at those parameters.
    pub make: fn() -> Box<dyn Estimator>,
}

/// Every transmittance estimator, in the order of the maps and tables.
pub const REGISTRY: &[Entry] = &[
    Entry {
        name: "track_length",
        needs_majorant: true,
        unbiased: true,
        flights: true,
        parameters: "flights at the majorant; unbiased only where μ̄ ≥ σ_t (elsewhere its mean is exp(−∫min(σ_t, μ̄)))",
        make: || Box::new(track_length::TrackLength),
    },
    Entry {
        name: "ratio",
        needs_majorant: true,
        unbiased: true,
        flights: true,
        parameters: "flights at the majorant",
        make: || Box::new(ratio::Ratio),
    },
    Entry {
        name: "residual_ratio",
        needs_majorant: true,
        unbiased: true,
        flights: true,
        parameters: "control μ_c = the minorant of each majorant piece (min(minorant, μ̄)), residual bound μ̄_r = μ̄ − μ_c",
        make: || Box::new(residual_ratio::ResidualRatio),
    },
    Entry {
        name: "next_flight_ratio",
        needs_majorant: true,
        unbiased: true,
        flights: true,
        parameters: "flights at the majorant",
        make: || Box::new(next_flight::NextFlight),
    },
    Entry {
        name: "unidirectional",
        needs_majorant: true,
        unbiased: true,
        flights: true,
        parameters: "balance-heuristic MIS of ratio and next-flight ratio tracking on one path",
        make: || Box::new(unidirectional::Unidirectional),
    },
    Entry {
        name: "pseries_ratio",
        needs_majorant: true,
        unbiased: true,
        flights: false,
        parameters: "order N ~ Poisson(τ̄), points from the majorant's density",
        make: || Box::new(pseries_ratio::PseriesRatio),
    },
    Entry {
        name: "pseries_next_flight_ratio",
        needs_majorant: true,
        unbiased: true,
        flights: false,
        parameters: "terms weighted by 1/(1 − C_{i−1}), C the Poisson(τ̄) CDF; one uniform stops it",
        make: || Box::new(pseries_next_flight::PseriesNextFlight),
    },
    Entry {
        name: "pseries_cdf",
        needs_majorant: true,
        unbiased: true,
        flights: false,
        parameters: "deterministic terms up to the Poisson(τ̄) CDF 0.99, then roulette with continuation τ̄/i",
        make: || Box::new(pseries_cdf::PseriesCdf { level: 0.99 }),
    },
    Entry {
        name: "pseries_cumulative",
        needs_majorant: true,
        unbiased: true,
        flights: false,
        parameters: "roulette on the running term, one uniform rescaled",
        make: || Box::new(pseries_cumulative::PseriesCumulative),
    },
    Entry {
        name: "unbiased_ray_marching",
        needs_majorant: false,
        unbiased: true,
        flights: false,
        parameters: "comb of M = ⌈τ̄⌉ points per optical-depth estimate; control from a pilot comb; roulette q_k = max(0.05, min(1, 2B/k)) with B the pilot's spread",
        make: || Box::new(unbiased_ray_marching::UnbiasedRayMarching::default()),
    },
    Entry {
        name: "ray_marching",
        needs_majorant: false,
        unbiased: false,
        flights: false,
        parameters: "N = ⌈τ̄⌉ strata, one jittered point in each",
        make: || Box::new(ray_marching::RayMarching),
    },
    Entry {
        name: "povray_shadow",
        needs_majorant: false,
        unbiased: false,
        flights: false,
        parameters: "POV-Ray 3.8 shadow ray at its defaults: method 3, intervals 1, samples 10 (K = 5 sub-intervals, 11 lookups), jitter 0; no subdivision (extinction only)",
        make: || Box::new(povray_shadow::PovrayShadow::defaults()),
    },
    Entry {
        name: "povray_shadow_matched",
        needs_majorant: false,
        unbiased: false,
        flights: false,
        parameters: "the same scheme with samples 2K − 1 chosen so that its 2K + 1 lookups ≥ ⌈τ̄⌉ (at least K = 1), jitter 0",
        make: || Box::new(povray_shadow::PovrayShadow::matched()),
    },
];

/// The registry row named `name`.
pub fn entry(name: &str) -> Option<&'static Entry> {
    REGISTRY.iter().find(|e| e.name == name)
}

/// The names of every estimator, comma-separated (for messages).
pub fn names() -> String {
    REGISTRY
        .iter()
        .map(|e| e.name)
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique() {
        for (i, e) in REGISTRY.iter().enumerate() {
            assert!(REGISTRY[i + 1..].iter().all(|f| f.name != e.name));
        }
    }

    #[test]
    fn depth_clips_to_the_segment() {
        let m = [
            Piece {
                t0: 0.0,
                t1: 1.0,
                mu: 2.0,
            },
            Piece {
                t0: 1.0,
                t1: 3.0,
                mu: 1.0,
            },
        ];
        assert_eq!(depth(&m, 0.5, 2.0), 2.0);
    }
}
