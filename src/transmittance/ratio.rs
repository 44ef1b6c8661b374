//! Ratio tracking (Cramer 1978; Novák, Selle, Jarosz 2014):
//! docs/transmittance.md, "Ratio tracking". The product of
//! (1 − σ_t(t_i)/μ̄) over the tentative collisions inside [a, b].
//!
//! Unbiased for any μ̄ > 0 wherever σ_t is (the weights go negative
//! where μ̄ < σ_t, and the estimate stays unbiased).

use super::flights::walk_majorant;
use super::{Budget, Estimator, Lookups, Problem, TEstimate};
use crate::uniform::Uniform;

/// Ratio tracking.
pub struct Ratio;

impl Estimator for Ratio {
    fn estimate(&self, p: &Problem, u: &mut dyn Uniform, budget: Budget) -> TEstimate {
        let mut l = Lookups::new(p.sigma, budget);
        let mut w = 1.0;
        let cut = walk_majorant(p, u, &mut l, |l, _, c| {
            if l.exhausted() {
                return false;
            }
            w *= 1.0 - l.at(c.t) * c.inv_rate;
            true
        });
        if cut {
            l.cut(w)
        } else {
            l.done(w)
        }
    }
}
