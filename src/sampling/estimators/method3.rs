//! POV-Ray's method 3: adaptive subdivision with aa_level and aa_threshold
//! (docs/povray-media.md §5).
//!
//! Each interval is cut into sub-intervals whose end samples are shared
//! with their neighbours. Every sub-interval takes a midpoint sample; a half
//! recurses (at most aa_level − 1 levels) when the source terms at its ends
//! differ by more than aa_threshold in ColourDistance. Only the source term
//! drives subdivision, never σ_t. Draw order: the start sample, then for
//! each sub-interval its end sample followed by its midpoints, depth first.
//!
//! Three layouts, chosen by the `method3` switch:
//! - `v35` (3.5 to 3.7.0): S = max(2, ⌊min/2⌋ + 1) sub-intervals of width
//!   1/(S+1), so the last 1/(S+1) is never sampled; leaves weigh their three
//!   samples 1:1:1; a sub-interval is attenuated by the optical depth before
//!   it only, exp(−od/S).
//! - `v371` (3.7.1, 3.8): K = (min+1) div 2 sub-intervals covering the
//!   interval, attenuated by exp(−od·dd) and by (1 − e^{−τ})/τ within.
//! - `shared`: v371's layout and attenuation, with every sample weighted by
//!   the length it represents (the trapezoid rule on the refined nodes), so
//!   shared end points count once. End samples are not jittered; midpoints
//!   jitter within their half.
//!
//! Under `method3_adapt_min` (the 3.6 documentation's rule), an interval
//! whose min samples fall below it takes only the sub-interval end samples
//! and combines them by the trapezoid rule, without midpoints.

use super::{Placement, ViewEstimator};
use crate::color::{Channel, Rgb};
use crate::sampling::profile::{Method3Variant, Switches};
use crate::sampling::settings::Resolved;
use crate::sampling::tracer::{Along, IvState, Tracer};
use crate::sampling::uniform::Uniform;

/// Method 3.
pub struct Method3;

impl ViewEstimator for Method3 {
    const NAME: &'static str = "adaptive";
    const STOP_RULE: bool = false;
    const PLACEMENT: Placement = Placement::Adaptive;
    const DEFERRED: bool = true;
    const WHOLE_RAY: bool = false;
    const COLLISIONS_ONLY: bool = false;

    fn view<T: Channel, U: Uniform>(t: &mut Tracer<'_, T, U>, ivs: &mut [IvState<T>]) {
        for iv in ivs.iter_mut() {
            t.adaptive_interval(Along::View, iv);
        }
    }

    /// Shadow rays subdivide too, except through plain densities, where
    /// POV-Ray samples them method-1 style.
    fn shadow<T: Channel, U: Uniform>(
        t: &mut Tracer<'_, T, U>,
        along: Along,
        ivs: &mut [IvState<T>],
    ) {
        if t.plan.all_plain {
            t.regular_shadow::<Self>(along, ivs);
        } else {
            for iv in ivs.iter_mut() {
                t.adaptive_interval(along, iv);
            }
        }
    }

    /// Method-1 style: only the plain-density shadow rays use it.
    #[inline(always)]
    fn position(_j: u32, _n: u32, r: f64, _control: &Resolved, _sw: &Switches) -> f64 {
        r
    }

    /// The start sample, then per sub-interval its end and one midpoint.
    fn base_samples(control: &Resolved, sw: &Switches) -> u64 {
        let sub = match sw.method3 {
            Method3Variant::V35 => (control.samples_min / 2 + 1).max(2),
            _ => control.samples_min.div_ceil(2).max(1),
        } as u64;
        2 * sub + 1
    }

    /// The attenuation exp(−od) per channel, and after 3.7.0 the
    /// self-attenuation (1 − e^{−τ})/τ per channel too.
    fn exps_per_subinterval(sw: &Switches) -> u64 {
        if sw.method3 == Method3Variant::V35 {
            3
        } else {
            6
        }
    }
}

/// A sample's source term C and optical depth od, both for the full
/// interval length.
type Pair<T> = (Rgb<T>, Rgb<T>);

/// A sample: its fraction u of the interval, source term C and optical
/// depth od (both for the full interval length).
#[derive(Clone, Copy)]
struct Node<T> {
    u: f64,
    c: Rgb<T>,
    od: Rgb<T>,
}

/// How the samples of one sub-interval enter its sums: as they are
/// (POV-Ray), or under `method3_per_sample` (P7) each attenuated from the
/// sub-interval's start sample by the trapezoid of optical depth,
/// exp(−(u − u_a)·(od_a + od_u)/2).
#[derive(Clone, Copy)]
struct Att<T> {
    on: bool,
    u_a: f64,
    od_a: Rgb<T>,
}

impl<T: Channel> Att<T> {
    #[inline(always)]
    fn weigh(&self, n: &Node<T>) -> Rgb<T> {
        if !self.on {
            return n.c;
        }
        let f = 0.5 * (n.u - self.u_a).max(0.0);
        n.c * (-(self.od_a + n.od).scale(f)).exp()
    }
}

impl<T: Channel, U: Uniform> Tracer<'_, T, U> {
    /// A sample at `u`, as a node.
    #[inline(always)]
    fn node(&mut self, along: Along, iv: &mut IvState<T>, u: f64) -> Node<T> {
        let (c, od) = self.sample(along, iv, u, true);
        Node { u, c, od }
    }

    /// A jittered position `centre + width·jitter·(r − 0.5)`, clamped to
    /// [lo, hi] under `method3_clamp` (P2).
    #[inline(always)]
    fn jittered(&mut self, centre: f64, width: f64, lo: f64, hi: f64) -> f64 {
        let jitter = self.plan.control.jitter;
        let r = self.draw();
        let u = centre + width * jitter * (r - 0.5);
        if self.plan.sw.method3_clamp {
            u.clamp(lo, hi)
        } else {
            u
        }
    }

    /// Samples one interval with method 3 and leaves te = Σ R_k (each
    /// attenuated), od = Σ ODR_k and samples = the sub-interval count, so
    /// that te/samples and od/samples are the interval's estimates.
    fn adaptive_interval(&mut self, along: Along, iv: &mut IvState<T>) {
        let plan = self.plan;
        let min = plan.interval_min(iv.ds);
        let variant = plan.sw.method3;
        let refine = min >= plan.sw.method3_adapt_min;
        let depth = plan.control.aa_level as i32 - 1;
        let plain = Att {
            on: false,
            u_a: 0.0,
            od_a: Rgb::ZERO,
        };
        match variant {
            Method3Variant::V35 => {
                let count = ((min as f64 / 2.0) as u32 + 1).max(2);
                let dd = 1.0 / (count + 1) as f64;
                let mut d0 = 0.0;
                let u0 = self.jittered(d0, dd, 0.0, 1.0);
                let mut start = self.node(along, iv, u0);
                iv.te = Rgb::ZERO;
                iv.od = Rgb::ZERO;
                let n = 1.0 / count as f64;
                d0 += dd;
                for _ in 1..=count {
                    let u1 = self.jittered(d0, dd, 0.0, 1.0);
                    let end = self.node(along, iv, u1);
                    let (res, odr) = if refine {
                        self.subdivide(along, iv, d0 - dd, d0, start, end, depth, plain)
                    } else {
                        trapezoid(start, end, plain)
                    };
                    iv.te += res * (-iv.od).scale(n).exp();
                    start = end;
                    iv.od += odr;
                    d0 += dd;
                }
                iv.samples = count;
            }
            Method3Variant::V371 | Method3Variant::Shared => {
                let shared = variant == Method3Variant::Shared;
                let stable = plan.sw.stable_numerics;
                let per_sample = plan.sw.method3_per_sample;
                let count = min.div_ceil(2).max(1);
                let dd = 1.0 / count as f64;
                let u0 = if shared {
                    0.0
                } else {
                    self.jittered(0.0, dd, 0.0, 1.0)
                };
                let mut start = self.node(along, iv, u0);
                iv.te = Rgb::ZERO;
                iv.od = Rgb::ZERO;
                let mut d0 = 0.0;
                for _ in 1..=count {
                    let d1 = d0 + dd;
                    let u1 = if shared {
                        d1
                    } else {
                        self.jittered(d1, dd, 0.0, 1.0)
                    };
                    let end = self.node(along, iv, u1);
                    let att = Att {
                        on: per_sample,
                        u_a: start.u,
                        od_a: start.od,
                    };
                    let (mut res, odr) = if !refine {
                        trapezoid(start, end, att)
                    } else if shared {
                        self.subdivide_shared(along, iv, d0, d1, start, end, depth, att)
                    } else {
                        self.subdivide(along, iv, d0, d1, start, end, depth, att)
                    };
                    res *= (-iv.od).scale(dd).exp();
                    // Per-sample attenuation (P7) replaces the sub-interval's
                    // self-attenuation factor.
                    for ch in 0..3 {
                        let tau = odr.0[ch].to_f64();
                        if tau != 0.0 && !per_sample {
                            let x = -tau * dd;
                            // (1 − e^{−τ})/τ: POV-Ray forms 1 − exp, which
                            // cancels to 0 below τ ≈ 1e-16; expm1 does not.
                            let f = if stable {
                                -x.exp_m1() / (tau * dd)
                            } else {
                                (1.0 - x.exp()) / (tau * dd)
                            };
                            res.0[ch] = T::from_f64(res.0[ch].to_f64() * f);
                        }
                    }
                    iv.te += res;
                    start = end;
                    iv.od += odr;
                    d0 = d1;
                }
                iv.samples = count;
            }
        }
    }

    /// POV-Ray's recursive midpoint refinement of [a, b] (fractions of the
    /// interval). Returns the sub-interval's mean source term and mean
    /// optical depth (docs/povray-media.md §5.1, `REC`). POV-Ray passes
    /// the jittered midpoint's sample down as the value at the un-jittered
    /// midpoint; under `method3_recompute` (P3) a half that descends gets
    /// a sample taken at the un-jittered midpoint instead (no draw).
    #[allow(clippy::too_many_arguments)]
    fn subdivide(
        &mut self,
        along: Along,
        iv: &mut IvState<T>,
        a: f64,
        b: f64,
        na: Node<T>,
        nb: Node<T>,
        depth: i32,
        att: Att<T>,
    ) -> Pair<T> {
        let threshold = self.plan.aa_threshold;
        let mid = 0.5 * (a + b);
        let um = self.jittered(mid, b - a, a, b);
        let nm = self.node(along, iv, um);
        let (ca, cm, cb) = (att.weigh(&na), att.weigh(&nm), att.weigh(&nb));
        if depth <= 0 {
            return (
                (ca + cm + cb).div_scalar(3.0),
                (na.od + nm.od + nb.od).div_scalar(3.0),
            );
        }
        let recompute = self.plan.sw.method3_recompute && um != mid;
        let mut at_mid: Option<Node<T>> = None;
        let (mut res, mut odr) = if na.c.distance(nm.c) > threshold {
            let down = if recompute {
                *at_mid.get_or_insert_with(|| self.node(along, iv, mid))
            } else {
                nm
            };
            let (r2, o2) = self.subdivide(along, iv, a, mid, na, down, depth - 1, att);
            (r2.div_scalar(2.0), o2.div_scalar(2.0))
        } else {
            (
                ca.div_scalar(3.0) + cm.div_scalar(6.0),
                na.od.div_scalar(3.0) + nm.od.div_scalar(6.0),
            )
        };
        if nm.c.distance(nb.c) > threshold && !self.over_budget() {
            let down = if recompute {
                match at_mid {
                    Some(n) => n,
                    None => self.node(along, iv, mid),
                }
            } else {
                nm
            };
            let (r2, o2) = self.subdivide(along, iv, mid, b, down, nb, depth - 1, att);
            res += r2.div_scalar(2.0);
            odr += o2.div_scalar(2.0);
        } else {
            res += cm.div_scalar(6.0) + cb.div_scalar(3.0);
            odr += nm.od.div_scalar(6.0) + nb.od.div_scalar(3.0);
        }
        (res, odr)
    }

    /// The `shared` refinement: the same decisions as POV-Ray's, with the
    /// midpoint jittered within the middle of [a, b] and every node weighted
    /// by the length it stands for (trapezoid rule on [a, m] and [m, b]).
    #[allow(clippy::too_many_arguments)]
    fn subdivide_shared(
        &mut self,
        along: Along,
        iv: &mut IvState<T>,
        a: f64,
        b: f64,
        na: Node<T>,
        nb: Node<T>,
        depth: i32,
        att: Att<T>,
    ) -> Pair<T> {
        let jitter = self.plan.control.jitter.clamp(0.0, 1.0);
        let threshold = self.plan.aa_threshold;
        let m = if jitter > 0.0 {
            let r = self.draw();
            0.5 * (a + b) + jitter * 0.5 * (b - a) * (r - 0.5)
        } else {
            0.5 * (a + b)
        };
        let nm = self.node(along, iv, m);
        let wl = (m - a) / (b - a);
        let wr = (b - m) / (b - a);
        let left = if depth > 0 && na.c.distance(nm.c) > threshold && !self.over_budget() {
            self.subdivide_shared(along, iv, a, m, na, nm, depth - 1, att)
        } else {
            trapezoid(na, nm, att)
        };
        let right = if depth > 0 && nm.c.distance(nb.c) > threshold && !self.over_budget() {
            self.subdivide_shared(along, iv, m, b, nm, nb, depth - 1, att)
        } else {
            trapezoid(nm, nb, att)
        };
        (
            left.0.scale(wl) + right.0.scale(wr),
            left.1.scale(wl) + right.1.scale(wr),
        )
    }
}

/// The mean of two end samples.
fn trapezoid<T: Channel>(a: Node<T>, b: Node<T>, att: Att<T>) -> Pair<T> {
    (
        (att.weigh(&a) + att.weigh(&b)).div_scalar(2.0),
        (a.od + b.od).div_scalar(2.0),
    )
}
