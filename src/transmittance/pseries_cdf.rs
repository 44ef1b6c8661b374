//! The power-series CMF estimator ("pseries_cdf", Georgiev et al. 2019):
//! docs/transmittance.md, "Power series". W₀ = 1,
//! W_i = W_{i−1}·X_i/i with X_i = τ̄·(1 − σ_t(x_i)/μ̄(x_i)); the terms are
//! taken deterministically until the Poisson(τ̄) CDF of the orders taken
//! reaches `level` (0.99), then by Russian roulette with continuation
//! probability min(1, τ̄/i) at term i (one uniform for the whole
//! roulette), each divided by its survival probability; the estimate is
//! e^{−τ̄}·Σ terms. Unbiased for any μ̄ > 0.

use super::flights::Points;
use super::{recip, Budget, Estimator, Lookups, Problem, TEstimate};
use crate::uniform::Uniform;

/// The CMF power series.
pub struct PseriesCdf {
    /// The CDF level of the deterministic prefix.
    pub level: f64,
}

impl Estimator for PseriesCdf {
    fn estimate(&self, p: &Problem, u: &mut dyn Uniform, budget: Budget) -> TEstimate {
        let mut l = Lookups::new(p.sigma, budget);
        let tau = p.majorant_depth();
        let scale = l.exp(-tau);
        let pts = Points::new(p);
        // The deterministic prefix: the orders taken before the Poisson(τ̄)
        // CDF reaches `level`, found first (it depends on τ̄ alone), so
        // that the term loop below has a fixed trip count. Past the budget
        // the count no longer matters (the term loop stops there), which
        // bounds this loop where e^{−τ̄} underflows.
        let mut pois = scale;
        let mut cdf = pois;
        let mut n = 0u64;
        while cdf < self.level && n <= budget.0 {
            n += 1;
            pois *= tau / n as f64;
            cdf += pois;
        }
        let mut w = 1.0;
        let mut sum = 1.0;
        let mut i = 0u64;
        while i < n {
            if l.exhausted() {
                return l.cut(scale * sum);
            }
            i += 1;
            let (x, inv) = pts.at(u.next() * tau);
            w *= tau * (1.0 - l.at(x) * inv) * recip(i);
            sum += w;
        }
        let u0 = u.next();
        let mut survive = 1.0;
        loop {
            i += 1;
            survive *= (tau * recip(i)).min(1.0);
            if u0 >= survive {
                break;
            }
            if l.exhausted() {
                return l.cut(scale * sum);
            }
            let (x, inv) = pts.at(u.next() * tau);
            w *= tau * (1.0 - l.at(x) * inv) * recip(i);
            sum += w / survive;
        }
        l.done(scale * sum)
    }
}
