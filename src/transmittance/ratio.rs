//! Ratio tracking (Cramer 1978; Novák, Selle, Jarosz 2014):
//! docs/transmittance.md, "Ratio tracking". The product of
//! (1 − σ_t(t_i)/μ̄) over the tentative collisions inside [a, b].
//!
//! Unbiased for any μ̄ > 0 wherever σ_t is (the weights go negative
//! where μ̄ < σ_t, and the estimate stays unbiased).

use super::flights::at_majorant;
use super::{Budget, Estimator, Lookups, Problem, TEstimate};
use crate::uniform::Uniform;

/// Ratio tracking.
pub struct Ratio;

impl Estimator for Ratio {
    fn estimate(&self, p: &Problem, u: &mut dyn Uniform, budget: Budget) -> TEstimate {
        let mut l = Lookups::new(p.sigma, budget);
        let mut f = at_majorant(p);
        let mut w = 1.0;
        while let Some(c) = f.next(u, &mut l) {
            if l.exhausted() {
                return l.cut(w);
            }
            w *= 1.0 - l.at(c.t) * c.inv_rate;
        }
        l.done(w)
    }
}
