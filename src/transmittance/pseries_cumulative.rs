//! The cumulative power-series estimator (Georgiev et al. 2019):
//! docs/transmittance.md, "Power series". W₀ = 1 and ρ one uniform drawn
//! first; at step i draw x, w = X_i/i with X_i = τ̄·(1 − σ_t(x)/μ̄(x)),
//! a = min(1, |W·w|); add W; stop if a ≤ ρ, else ρ ← ρ/a and
//! W ← W·w/a. The estimate is e^{−τ̄}·Σ terms. Unbiased for any μ̄ > 0;
//! the lookup of the last step is spent without being used.
//!
//! W and the sum are extended-range numbers ([`Ext`]): at large τ̄ the
//! unscaled W grows like τ̄^i/i! past the f64 range before the roulette
//! can stop it (docs/transmittance.md, "Large optical depth").

use super::extended::Ext;
use super::flights::Points;
use super::{at_most, recip, Budget, Estimator, Lookups, Problem, TEstimate};
use crate::uniform::Uniform;

/// The cumulative power series.
pub struct PseriesCumulative;

impl Estimator for PseriesCumulative {
    fn estimate(&self, p: &Problem, u: &mut dyn Uniform, budget: Budget) -> TEstimate {
        let mut l = Lookups::new(p.sigma, budget);
        let tau = p.majorant_depth();
        if tau <= 0.0 {
            // A zero majorant over the whole segment: the series has its
            // zeroth term only (every step's X_i is 0), T = 1. Without this
            // the step's 0/0 never lets the roulette stop.
            return l.done(1.0);
        }
        let scale = l.exp(-tau);
        let pts = Points::new(p);
        let mut rho = u.next();
        let mut w = Ext::new(1.0);
        let mut sum = Ext::new(0.0);
        let mut i = 0u64;
        loop {
            if l.exhausted() {
                sum.add(w);
                let v = sum.times_exp_neg(&mut l, tau, scale);
                return l.cut(v);
            }
            i += 1;
            let (x, inv) = pts.at(u.next() * tau);
            let step = tau * (1.0 - l.at(x) * inv) * recip(i);
            let a = if w.e == 0 {
                at_most((w.m * step).abs(), 1.0)
            } else {
                let mut ws = w;
                ws.mul(step);
                at_most(ws.get().abs(), 1.0)
            };
            sum.add(w);
            if a <= rho {
                break;
            }
            w.mul(step);
            if a < 1.0 {
                // Where a = 1 (every step while |W·w| ≥ 1) the division,
                // ρ·1 and W·1 change nothing, so they are skipped: the
                // same values without a division on the chain from one
                // step's W to the next.
                let ra = 1.0 / a;
                rho *= ra;
                w.mul(ra);
            }
        }
        let v = sum.times_exp_neg(&mut l, tau, scale);
        l.done(v)
    }
}
