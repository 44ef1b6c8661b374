//! POV-Ray's own shadow-ray transmittance: docs/transmittance.md,
//! "POV-Ray's shadow rays" (the same media code as the sampler's shadow
//! rays in `sampling::tracer`, reduced to one segment). A shadow ray through a non-constant density
//! with the 3.5+ defaults (method 3, intervals 1, samples 10,10,
//! aa_level 3, aa_threshold 0.1, jitter 0) runs method 3 on one interval:
//! K = (samples + 1) div 2 sub-intervals, a sample at each end and one at
//! each midpoint. Subdivision is driven by the source term only, which a
//! shadow ray does not have, so no sub-interval is refined and each
//! contributes (od_start + od_mid + od_end)/3; the interval's optical
//! depth is their mean and T = exp(−od). 2K + 1 lookups; deterministic
//! at jitter 0, hence zero variance and biased.

use super::{Budget, Estimator, Lookups, Problem, TEstimate};
use crate::uniform::Uniform;

/// How the sample count is chosen.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Samples {
    /// POV-Ray's `samples` keyword (10 by default).
    Fixed(u32),
    /// 2K − 1 with 2K + 1 ≥ ⌈τ̄⌉: the lookups matched to tracking's.
    Matched,
}

/// POV-Ray 3.8's method-3 shadow ray.
pub struct PovrayShadow {
    pub samples: Samples,
    /// POV-Ray's `jitter` (0 by default).
    pub jitter: f64,
}

impl PovrayShadow {
    /// POV-Ray's defaults: samples 10, jitter 0.
    pub fn defaults() -> Self {
        PovrayShadow {
            samples: Samples::Fixed(10),
            jitter: 0.0,
        }
    }

    /// Samples matched to ⌈τ̄⌉ lookups, jitter 0.
    pub fn matched() -> Self {
        PovrayShadow {
            samples: Samples::Matched,
            jitter: 0.0,
        }
    }
}

impl Estimator for PovrayShadow {
    fn estimate(&self, p: &Problem, u: &mut dyn Uniform, budget: Budget) -> TEstimate {
        let mut l = Lookups::new(p.sigma, budget);
        let k = match self.samples {
            Samples::Fixed(s) => s.div_ceil(2).max(1) as u64,
            Samples::Matched => p.matched_lookups().saturating_sub(1).div_ceil(2).max(1),
        };
        let ds = p.b - p.a;
        let dd = 1.0 / k as f64;
        let jit = self.jitter;
        let draw = |u: &mut dyn Uniform| if jit != 0.0 { u.next() - 0.5 } else { 0.0 };
        let mut od0 = l.at(p.a + ds * dd * jit * draw(u));
        let mut od = 0.0;
        if jit == 0.0 {
            // POV-Ray's default: no draws, and every jitter offset is +0, so
            // the points are a + ds·u₁ and a + ds·(u₁ − dd/2) exactly (u₁ and
            // u₁ − dd/2 are positive, so adding +0 changes neither): the
            // same lookups without the zero products.
            for j in 1..=k {
                if l.exhausted() {
                    let v = l.exp(-od * ds / k as f64);
                    return l.cut(v);
                }
                let u1 = j as f64 * dd;
                let od1 = l.at(p.a + ds * u1);
                if l.exhausted() {
                    let v = l.exp(-od * ds / k as f64);
                    return l.cut(v);
                }
                let odm = l.at(p.a + ds * (u1 - 0.5 * dd));
                od += (od0 + odm + od1) / 3.0;
                od0 = od1;
            }
            let v = l.exp(-od * ds / k as f64);
            return l.done(v);
        }
        for j in 1..=k {
            if l.exhausted() {
                let v = l.exp(-od * ds / k as f64);
                return l.cut(v);
            }
            let u1 = j as f64 * dd;
            let od1 = l.at(p.a + ds * (u1 + dd * jit * draw(u)));
            if l.exhausted() {
                // Two lookups per sub-interval: stop between them too, so
                // that the estimate never passes its budget.
                let v = l.exp(-od * ds / k as f64);
                return l.cut(v);
            }
            let mid = (u1 - 0.5 * dd) + jit * dd * draw(u);
            let odm = l.at(p.a + ds * mid);
            od += (od0 + odm + od1) / 3.0;
            od0 = od1;
        }
        let v = l.exp(-od * ds / k as f64);
        l.done(v)
    }
}
