//! Jittered ray marching, the biased baseline: docs/transmittance.md,
//! "Ray marching". exp(−Σ_j σ_t(t_j)·Δ) with N = ⌈τ̄⌉ strata of width
//! Δ = (b − a)/N and one uniformly jittered point t_j in each. The
//! optical depth is unbiased; its exponential is not (Jensen: too bright
//! on average), and the bias shrinks as N grows.

use super::{Budget, Estimator, Lookups, Problem, TEstimate};
use crate::uniform::Uniform;

/// Stratified jittered ray marching at the matched lookup count.
pub struct RayMarching;

impl Estimator for RayMarching {
    fn estimate(&self, p: &Problem, u: &mut dyn Uniform, budget: Budget) -> TEstimate {
        let mut l = Lookups::new(p.sigma, budget);
        let n = p.matched_lookups();
        let h = (p.b - p.a) / n as f64;
        let mut od = 0.0;
        for j in 0..n {
            if l.exhausted() {
                let v = l.exp(-od * h);
                return l.cut(v);
            }
            od += l.at(p.a + (j as f64 + u.next()) * h);
        }
        let v = l.exp(-od * h);
        l.done(v)
    }
}
