//! Next-flight ratio tracking (Cramer 1978; Georgiev et al. 2019):
//! docs/transmittance.md, "Next-flight ratio tracking".
//! Σ_{k≥0} W_k·e^{−τ̄(t_k, b)} over the vertices t₀ = a, t₁, … inside
//! [a, b], W_k the ratio-tracking weight after collision k. Unbiased for
//! any μ̄ > 0.

use super::flights::walk_majorant;
use super::{nonneg, Budget, Estimator, Lookups, Problem, TEstimate};
use crate::uniform::Uniform;

/// Next-flight ratio tracking.
pub struct NextFlight;

impl Estimator for NextFlight {
    fn estimate(&self, p: &Problem, u: &mut dyn Uniform, budget: Budget) -> TEstimate {
        let mut l = Lookups::new(p.sigma, budget);
        let total = p.majorant_depth();
        let mut w = 1.0;
        let mut est = l.exp(-total);
        let cut = walk_majorant(p, u, &mut l, |l, _, c| {
            if l.exhausted() {
                return false;
            }
            w *= 1.0 - l.at(c.t) * c.inv_rate;
            est += w * l.exp(-nonneg(total - c.done));
            true
        });
        if cut {
            l.cut(est)
        } else {
            l.done(est)
        }
    }
}
