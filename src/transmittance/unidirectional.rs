//! The unidirectional estimator of Georgiev et al. 2019:
//! docs/transmittance.md, "Unidirectional MIS". Ratio tracking and
//! next-flight ratio tracking along one path, combined by the balance
//! heuristic: from each vertex x with weight W and v = e^{−τ̄(x, b)}, a
//! step that lands inside adds W·v/(1 + v), the step that leaves adds
//! W·2v/(1 + v). Unbiased for any μ̄ > 0.

use super::flights::walk_majorant;
use super::{nonneg, Budget, Estimator, Lookups, Problem, TEstimate};
use crate::uniform::Uniform;

/// Unidirectional MIS.
pub struct Unidirectional;

impl Estimator for Unidirectional {
    fn estimate(&self, p: &Problem, u: &mut dyn Uniform, budget: Budget) -> TEstimate {
        let mut l = Lookups::new(p.sigma, budget);
        let total = p.majorant_depth();
        let mut w = 1.0;
        let mut est = 0.0;
        // v at the vertex the next step leaves from: a, then each
        // collision.
        let mut v = l.exp(-nonneg(total));
        let cut = walk_majorant(p, u, &mut l, |l, _, c| {
            est += w * v / (1.0 + v);
            if l.exhausted() {
                return false;
            }
            w *= 1.0 - l.at(c.t) * c.inv_rate;
            v = l.exp(-nonneg(total - c.done));
            true
        });
        if cut {
            return l.cut(est);
        }
        est += w * 2.0 * v / (1.0 + v);
        l.done(est)
    }
}
