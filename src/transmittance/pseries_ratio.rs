//! The power-series ratio estimator (Georgiev et al. 2019, "Integral
//! formulations of volumetric transmittance"): docs/transmittance.md,
//! "Power series". Order N ~ Poisson(τ̄), then ∏_{k=1..N}(1 − σ_t(x_k)/μ̄(x_k))
//! with x_k drawn with density μ̄/τ̄ (uniform for a constant majorant): the
//! law of ratio tracking, reached through the series. μ̄ is the expansion
//! point and need not bound σ_t.

use super::flights::Points;
use super::{Budget, Estimator, Lookups, Problem, TEstimate};
use crate::uniform::Uniform;

/// N ~ Poisson(λ) by inversion of one uniform (log-space terms, so that
/// e^{−λ} may underflow), or `max` + 1 if N exceeds `max`; its logarithms
/// and exponentials are counted in `l`. Orders past `max` are not told
/// apart: the caller stops at its budget whichever of them was drawn,
/// and the inversion costs no more than the budget allows (without the
/// cap, a stiff majorant of τ̄ = 1e12 took 1e12 steps before its first
/// lookup).
pub fn poisson(lambda: f64, u: f64, max: u64, l: &mut Lookups) -> u64 {
    if lambda <= 0.0 {
        return 0;
    }
    if lambda - max as f64 > 40.0 * lambda.sqrt() + 60.0 {
        // N ≤ max has probability below e^{−(λ − max)²/(2λ)} < e^{−800}
        // (the Poisson lower tail's Chernoff bound): N > max.
        return max.saturating_add(1);
    }
    let ln_l = l.ln(lambda);
    let mut ln_p = -lambda;
    let mut c = l.exp(ln_p);
    let mut k = 0u64;
    let cap = (lambda + 40.0 * lambda.sqrt() + 60.0).min(max as f64 + 1.0);
    while u >= c && (k as f64) < cap {
        k += 1;
        ln_p += ln_l - l.ln(k as f64);
        c += l.exp(ln_p);
    }
    k
}

/// Power-series ratio tracking.
pub struct PseriesRatio;

impl Estimator for PseriesRatio {
    fn estimate(&self, p: &Problem, u: &mut dyn Uniform, budget: Budget) -> TEstimate {
        let mut l = Lookups::new(p.sigma, budget);
        let tau = p.majorant_depth();
        let n = poisson(tau, u.next(), budget.0, &mut l);
        let pts = Points::new(p);
        let mut w = 1.0;
        for _ in 0..n {
            if l.exhausted() {
                return l.cut(w);
            }
            let (x, inv) = pts.at(u.next() * tau);
            w *= 1.0 - l.at(x) * inv;
        }
        l.done(w)
    }
}
