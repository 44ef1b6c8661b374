//! Equiangular sampling per light over its lit segment (docs/radiance.md,
//! "Equiangular sampling"; Kulla and Fajardo, EGSR 2012): for each
//! light's window [t_a, t_b] on the view ray (POV-Ray's lit interval, so
//! a spot light's cone does the clipping), n = `samples` stratified points
//! with the pdf D/((θ_b − θ_a)(D² + (t − Δ)²)), scoring
//! σ_s·k·I_l·T̂_l·T̂(0, t)/pdf. D² is the squared distance of the light
//! from the ray for an inverse-square light, and D² + fade_distance² for
//! `fade_power 2` (whose fall-off 2/(1 + (d/fd)²) it then matches
//! exactly); lights without that fall-off (no fade, other fade powers)
//! and cylinder lights are sampled uniformly over the window, their
//! matching density. Emission comes from a second estimator: n points
//! stratified in the truncated free-flight distribution of the majorant
//! over the whole ray, scoring ε·T̂/pdf (docs/radiance.md).

use super::{Placement, ViewEstimator};
use crate::color::Channel;
use crate::sampling::modern::{self, add_scaled, mul};
use crate::sampling::tracer::{IvState, Tracer};
use crate::sampling::uniform::Uniform;
use crate::sampling::modern::Distance;

/// Equiangular sampling, with stratified emission.
pub struct Equiangular;

impl ViewEstimator for Equiangular {
    const NAME: &'static str = "equiangular";
    const STOP_RULE: bool = false;
    const PLACEMENT: Placement = Placement::Adaptive;
    const DEFERRED: bool = false;
    const WHOLE_RAY: bool = true;
    const COLLISIONS_ONLY: bool = false;

    fn view<T: Channel, U: Uniform>(t: &mut Tracer<'_, T, U>, _ivs: &mut [IvState<T>]) {
        let plan = t.plan;
        let m = plan.modern.as_deref().expect("whole-ray plan");
        let ext = modern::view_extinction(m);
        let n = m.n;
        let (mut l, tr) = t.emission_flights(&ext);
        if plan.work.light_loop {
            for (li, a, b) in modern::windows(plan) {
                let dist = Distance::for_light(&plan.lights[li].prepared.light, &plan.ray);
                let mut chain = modern::Chain::new();
                for j in 0..n {
                    let u = (j as f64 + t.xi()) / n as f64;
                    let x = dist.sample(a, b, u);
                    t.advance(&ext, &mut chain, x);
                    if chain.dead() || t.capped() {
                        break;
                    }
                    let pdf = dist.pdf(a, b, x);
                    if !(pdf > 0.0 && pdf.is_finite()) {
                        continue;
                    }
                    let k = t.coeffs(x);
                    let g = t.light_term(li, &k);
                    add_scaled(&mut l, 1.0 / (n as f64 * pdf), mul(chain.w, g));
                }
            }
        }
        t.finish(l, tr);
    }

    super::whole_ray_interval_items!();
}
