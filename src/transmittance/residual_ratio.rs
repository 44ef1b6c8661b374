//! Residual ratio tracking (Novák, Selle, Jarosz, SIGGRAPH Asia 2014):
//! docs/transmittance.md, "Residual ratio tracking".
//! e^{−∫μ_c} ∏ (1 − (σ_t(t_i) − μ_c)/μ̄_r) over flights at rate μ̄_r.
//!
//! Parameters, per majorant piece: the control μ_c is the minorant there
//! (the smallest minorant piece overlapping it, 0 without a minorant),
//! clamped to [0, μ̄]; the residual bound is μ̄_r = μ̄ − μ_c, which bounds
//! |σ_t − μ_c| wherever μ_c ≤ σ_t ≤ μ̄. With σ_t ≡ μ_c every weight is 1
//! and the estimate is exact (zero variance). Without a minorant it is
//! ratio tracking.

use super::flights::walk;
use super::{Budget, Estimator, Lookups, Piece, Problem, TEstimate};
use crate::uniform::Uniform;
use std::cell::Cell;

/// Residual ratio tracking with the minorant as control.
pub struct ResidualRatio;

/// The control on majorant piece `q`: the least minorant over it, in
/// [0, q.mu].
#[inline]
pub fn control(minorant: &[Piece], q: &Piece) -> f64 {
    let mut c = f64::INFINITY;
    let mut any = false;
    for m in minorant {
        if m.t1 > q.t0 && m.t0 < q.t1 {
            c = c.min(m.mu);
            any = true;
        }
    }
    if any {
        c.clamp(0.0, q.mu.max(0.0))
    } else {
        0.0
    }
}

impl Estimator for ResidualRatio {
    fn estimate(&self, p: &Problem, u: &mut dyn Uniform, budget: Budget) -> TEstimate {
        let mut l = Lookups::new(p.sigma, budget);
        let minorant = p.minorant;
        // e^{−∫μ_c}, and for a one-piece majorant its one control, kept
        // for the flights (the control's search over the minorant is made
        // once per piece and estimate, never per collision).
        let one = match p.majorant {
            [q] => Some(control(minorant, q)),
            _ => None,
        };
        let mut tau_c = 0.0;
        for q in p.majorant {
            let lo = q.t0.max(p.a);
            let hi = q.t1.min(p.b);
            if hi > lo {
                tau_c += one.unwrap_or_else(|| control(minorant, q)) * (hi - lo);
            }
        }
        let mut w = l.exp(-tau_c);
        // The control of the piece the flights are in: set when they enter
        // it, before its first collision.
        let current = Cell::new(0.0);
        let rate = |_, q: &Piece| {
            let c = one.unwrap_or_else(|| control(minorant, q));
            current.set(c);
            q.mu - c
        };
        let cut = walk(p, rate, u, &mut l, |l, _, c| {
            if l.exhausted() {
                return false;
            }
            w *= 1.0 - (l.at(c.t) - current.get()) * c.inv_rate;
            true
        });
        if cut {
            l.cut(w)
        } else {
            l.done(w)
        }
    }
}
