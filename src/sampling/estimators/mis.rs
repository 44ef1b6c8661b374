//! Multiple importance sampling of equiangular sampling and a distance
//! technique (docs/radiance.md, "MIS"; Kulla and Fajardo 2012; Veach's
//! balance heuristic): per light window [t_a, t_b], n = `samples`
//! stratified points from each technique, the equiangular sampler of
//! [`super::equiangular`] and one free flight at the tracking rate μ̃
//! truncated to the window (pdf μ̃(t)·e^{−τ̃(t_a,t)}/(1 − e^{−τ̃(t_a,t_b)})),
//! each point scoring g(t)/(n·(p_e(t) + p_d(t))) — the **balance
//! heuristic**, whose weights p_e/(p_e + p_d) and p_d/(p_e + p_d) sum to 1
//! exactly because both pdfs are known in closed form. T̂(0, t) comes from
//! the `view_transmittance` estimator along the merged, sorted points.
//! Emission: free-flight strata of ε alone, as for equiangular sampling.

use super::{Placement, ViewEstimator};
use crate::color::Channel;
use crate::sampling::modern::{self, add_scaled, mul};
use crate::sampling::tracer::{IvState, Tracer};
use crate::sampling::uniform::Uniform;
use crate::sampling::modern::{balance, Distance, FreeFlight};

/// MIS of equiangular and truncated free-flight sampling.
pub struct Mis;

impl ViewEstimator for Mis {
    const NAME: &'static str = "mis";
    const STOP_RULE: bool = false;
    const PLACEMENT: Placement = Placement::Adaptive;
    const DEFERRED: bool = false;
    const WHOLE_RAY: bool = true;
    const COLLISIONS_ONLY: bool = false;

    fn view<T: Channel, U: Uniform>(t: &mut Tracer<'_, T, U>, _ivs: &mut [IvState<T>]) {
        let plan = t.plan;
        let m = plan.modern.as_deref().expect("whole-ray plan");
        let ext = modern::view_extinction(m);
        let n = m.n as usize;
        let (mut l, tr) = t.emission_flights(&ext);
        if plan.work.light_loop {
            let mut pts: Vec<f64> = Vec::with_capacity(2 * n);
            for (li, a, b) in modern::windows(plan) {
                let eq = Distance::for_light(&plan.lights[li].prepared.light, &plan.ray);
                let ff = FreeFlight::new(&m.flight, a, b);
                pts.clear();
                for j in 0..n {
                    let u = (j as f64 + t.xi()) / n as f64;
                    pts.push(eq.sample(a, b, u));
                }
                for j in 0..n {
                    let u = (j as f64 + t.xi()) / n as f64;
                    pts.push(ff.sample(u));
                }
                pts.sort_by(f64::total_cmp);
                let mut chain = modern::Chain::new();
                for &x in &pts {
                    t.advance(&ext, &mut chain, x);
                    if chain.dead() || t.capped() {
                        break;
                    }
                    let pe = eq.pdf(a, b, x);
                    let pd = ff.pdf(x);
                    // g/(n·(p_e + p_d)) = w_e·g/(n·p_e) for an equiangular
                    // point and w_d·g/(n·p_d) for a distance point alike.
                    let (we, wd) = balance(pe, pd);
                    let s = if pe > 0.0 && we > 0.0 { we / pe } else { wd / pd };
                    if !(s.is_finite() && s > 0.0) {
                        continue;
                    }
                    let k = t.coeffs(x);
                    let g = t.light_term(li, &k);
                    add_scaled(&mut l, s / n as f64, mul(chain.w, g));
                }
            }
        }
        t.finish(l, tr);
    }

    super::whole_ray_interval_items!();
}
