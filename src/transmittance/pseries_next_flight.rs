//! The power-series next-flight ratio estimator (Georgiev et al. 2019):
//! docs/transmittance.md, "Power series". Terms p₀ = e^{−τ̄},
//! p_i = p_{i−1}·X_i/i with X_i = τ̄·(1 − σ_t(x_i)/μ̄(x_i)) (for a constant
//! majorant (μ̄ − σ_t(x_i))·(b − a)), x_i from the majorant's density;
//! term i is divided by the probability 1 − C_{i−1} of reaching it (C the
//! Poisson(τ̄) CDF, C_{−1} = 0), and the series stops after term i once
//! C_i ≥ u for one uniform u drawn first. Unbiased for any μ̄ > 0.
//!
//! The terms and the Poisson probabilities are extended-range numbers
//! ([`Ext`]), so that they stay exact where e^{−τ̄} underflows
//! (docs/transmittance.md, "Large optical depth").

use super::extended::Ext;
use super::flights::Points;
use super::{recip, Budget, Estimator, Lookups, Problem, TEstimate};
use crate::uniform::Uniform;

/// Power-series next-flight ratio tracking.
pub struct PseriesNextFlight;

impl Estimator for PseriesNextFlight {
    fn estimate(&self, p: &Problem, u: &mut dyn Uniform, budget: Budget) -> TEstimate {
        let mut l = Lookups::new(p.sigma, budget);
        let tau = p.majorant_depth();
        let pts = Points::new(p);
        let u0 = u.next();
        let mut term = Ext::exp_neg(&mut l, tau);
        let mut pois = term;
        let mut cdf = pois.get();
        let mut est = term.get();
        let mut i = 0u64;
        while cdf < u0 {
            if l.exhausted() {
                return l.cut(est);
            }
            i += 1;
            let (x, inv) = pts.at(u.next() * tau);
            term.mul(tau * (1.0 - l.at(x) * inv) * recip(i));
            let cdf_prev = cdf;
            est += term.get() / (1.0 - cdf_prev);
            pois.mul(tau * recip(i));
            cdf += pois.get();
        }
        l.done(est)
    }
}
