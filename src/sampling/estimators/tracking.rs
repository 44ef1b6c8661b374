//! Tracking with null collisions (docs/radiance.md, "Tracking"; Novák,
//! Selle, Jarosz 2014; Galtier et al. 2013): tentative collisions t_i at
//! the rate μ̃ of the view ray's majorant (the largest channel's μ̄ per
//! piece, at least 1/L), scoring W_i·f(t_i)/μ̃ with W_i the ratio-tracking
//! weight ∏_{j<i}(1 − σ_t(t_j)/μ̃) of the collisions before it and f the
//! whole integrand, emission ε included. Unbiased for any μ̃ > 0, also
//! where σ_t = 0 (an emitting, non-absorbing medium still scores ε/μ̃ at
//! every tentative collision). The transmittance estimate is the final
//! ratio-tracking weight. n = `samples` independent flights are averaged;
//! weights below [`modern::ROULETTE`] enter Russian roulette.

use super::{Placement, ViewEstimator};
use crate::color::Channel;
use crate::sampling::modern::{self, add_scaled, mul};
use crate::sampling::tracer::{IvState, Tracer};
use crate::sampling::uniform::Uniform;

/// Tracking with null collisions.
pub struct Tracking;

impl ViewEstimator for Tracking {
    const NAME: &'static str = "tracking";
    const STOP_RULE: bool = false;
    const PLACEMENT: Placement = Placement::Adaptive;
    const DEFERRED: bool = false;
    const WHOLE_RAY: bool = true;
    const COLLISIONS_ONLY: bool = false;

    fn view<T: Channel, U: Uniform>(t: &mut Tracer<'_, T, U>, _ivs: &mut [IvState<T>]) {
        let (n, depth) = {
            let m = t.modern();
            (m.n, m.depth)
        };
        let plan = t.plan;
        let m = plan.modern.as_deref().expect("whole-ray plan");
        let mut l = [0.0; 3];
        let mut tr = [0.0; 3];
        'flights: for _ in 0..n {
            let mut w = [1.0; 3];
            let mut x = 0.0;
            let mut idx = 0;
            loop {
                let e = -(1.0 - t.xi()).ln();
                let Some((tc, rate)) = modern::flight(&m.flight, &mut idx, x, depth, e) else {
                    break;
                };
                x = tc;
                if t.capped() {
                    break 'flights;
                }
                let k = t.coeffs(tc);
                let f = t.source(&k, tc);
                add_scaled(&mut l, 1.0 / rate, mul(w, f));
                for (wc, st) in w.iter_mut().zip(k.sigma_t.iter()) {
                    *wc *= 1.0 - st / rate;
                }
                let big = w.iter().fold(0.0f64, |a, v| a.max(v.abs()));
                if big < modern::ROULETTE {
                    let q = big / modern::ROULETTE;
                    if t.xi() >= q {
                        w = [0.0; 3];
                        break;
                    }
                    w = w.map(|v| v / q);
                }
            }
            add_scaled(&mut tr, 1.0, w);
        }
        let s = 1.0 / n as f64;
        t.finish(l.map(|v| v * s), tr.map(|v| v * s));
    }

    super::whole_ray_interval_items!();
}
