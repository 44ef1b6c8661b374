//! Stratified ray marching with an unbiased transmittance
//! (docs/radiance.md, "Stratified ray marching"): n = `samples` points,
//! one per stratum of the flight rate's optical depth, s_j = (j + ξ_j)·τ̃/n
//! with τ̃ = ∫₀ᴸ μ̃ (μ̃ the view ray's majorant, at least 1/L), so that on a
//! constant majorant t_j = (j + ξ_j)·L/n exactly; each scores
//! (τ̃/(n·μ̃(t_j)))·T̂(0, t_j)·f(t_j), with f the whole integrand (emission
//! and in-scattering) and T̂ the product of independent estimates by the
//! `view_transmittance` estimator on consecutive stretches (exact
//! e^{−σ_t·t} in a constant medium). The unbiased counterpart of POV-Ray's
//! method 2, whose forward-only jitter is not uniform over its strata.

use super::{Placement, ViewEstimator};
use crate::color::Channel;
use crate::sampling::modern;
use crate::sampling::tracer::{IvState, Tracer};
use crate::sampling::uniform::Uniform;

/// Stratified ray marching.
pub struct Marching;

impl ViewEstimator for Marching {
    const NAME: &'static str = "marching";
    const STOP_RULE: bool = false;
    const PLACEMENT: Placement = Placement::Adaptive;
    const DEFERRED: bool = false;
    const WHOLE_RAY: bool = true;
    const COLLISIONS_ONLY: bool = false;

    fn view<T: Channel, U: Uniform>(t: &mut Tracer<'_, T, U>, _ivs: &mut [IvState<T>]) {
        let plan = t.plan;
        let m = plan.modern.as_deref().expect("whole-ray plan");
        let ext = modern::view_extinction(m);
        let (l, tr) = t.marching(&ext, true);
        t.finish(l, tr);
    }

    super::whole_ray_interval_items!();
}
