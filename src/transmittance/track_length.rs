//! Track-length estimation (delta tracking; Woodcock et al. 1965):
//! docs/transmittance.md, "Track length". 1 when no tentative collision
//! of the majorant is real before b, else 0; a collision at t is real
//! with probability σ_t(t)/μ̄ (always, where σ_t > μ̄).
//!
//! Unbiased where μ̄ ≥ σ_t. Elsewhere the real-collision rate is
//! min(σ_t, μ̄), so the mean is exp(−∫ min(σ_t, μ̄)): too bright.

use super::flights::walk_majorant;
use super::{Budget, Estimator, Lookups, Problem, TEstimate};
use crate::uniform::Uniform;

/// Delta tracking.
pub struct TrackLength;

impl Estimator for TrackLength {
    fn estimate(&self, p: &Problem, u: &mut dyn Uniform, budget: Budget) -> TEstimate {
        let mut l = Lookups::new(p.sigma, budget);
        // Set when a collision is real: the walk stops there with 0.
        let mut real = false;
        let cut = walk_majorant(p, u, &mut l, |l, u, c| {
            if l.exhausted() {
                return false;
            }
            let s = l.at(c.t);
            real = u.next() * c.rate < s;
            !real
        });
        if real {
            l.done(0.0)
        } else if cut {
            l.cut(1.0)
        } else {
            l.done(1.0)
        }
    }
}
