//! Delta tracking's analogue collision estimator (docs/radiance.md,
//! "Delta tracking"; pbrt-v4's SimpleVolPath, Mitsuba 3's volpath):
//! per channel (once for grey extinction), a flight at the rate μ̃ = μ̄
//! (at least 1/L) whose tentative collision at t is real with probability
//! σ_t(t)/μ̃; the first real collision scores f(t)/σ_t(t) and ends the
//! flight, an escape scores nothing. The transmittance estimate is the
//! escape indicator (track length). n = `samples` flights are averaged.
//!
//! **Biased** wherever f ≠ 0 and σ_t = 0 on a stretch of the ray: an
//! emitting medium without extinction (in some channel) never collides
//! there, and its emission is lost (the estimate of an emission-only,
//! non-absorbing medium is 0). `modern::emission_unbiased` says whether a scene
//! is free of that case.

use super::{Placement, ViewEstimator};
use crate::color::Channel;
use crate::sampling::modern;
use crate::sampling::tracer::{IvState, Tracer};
use crate::sampling::uniform::Uniform;

/// The analogue collision estimator of delta tracking.
pub struct Delta;

impl ViewEstimator for Delta {
    const NAME: &'static str = "delta";
    const STOP_RULE: bool = false;
    const PLACEMENT: Placement = Placement::Adaptive;
    const DEFERRED: bool = false;
    const WHOLE_RAY: bool = true;
    const COLLISIONS_ONLY: bool = true;

    fn view<T: Channel, U: Uniform>(t: &mut Tracer<'_, T, U>, _ivs: &mut [IvState<T>]) {
        let plan = t.plan;
        let m = plan.modern.as_deref().expect("whole-ray plan");
        let (n, depth) = (m.n, m.depth);
        let channels = if m.grey { 1 } else { 3 };
        let mut l = [0.0; 3];
        let mut tr = [0.0; 3];
        'flights: for _ in 0..n {
            for c in 0..channels {
                let mut x = 0.0;
                let mut idx = 0;
                let mut escaped = true;
                loop {
                    let e = -(1.0 - t.xi()).ln();
                    let Some((tc, rate)) = modern::flight(&m.flight_c[c], &mut idx, x, depth, e)
                    else {
                        break;
                    };
                    x = tc;
                    if t.capped() {
                        break 'flights;
                    }
                    let k = t.coeffs(tc);
                    let s = k.sigma_t[c];
                    if t.xi() * rate < s {
                        let f = t.source(&k, tc);
                        if m.grey {
                            for (ch, lc) in l.iter_mut().enumerate() {
                                *lc += f[ch] / s;
                            }
                        } else {
                            l[c] += f[c] / s;
                        }
                        escaped = false;
                        break;
                    }
                }
                if escaped {
                    if m.grey {
                        tr = tr.map(|v| v + 1.0);
                    } else {
                        tr[c] += 1.0;
                    }
                }
            }
        }
        let s = 1.0 / n as f64;
        t.finish(l.map(|v| v * s), tr.map(|v| v * s));
    }

    super::whole_ray_interval_items!();
}
