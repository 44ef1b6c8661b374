//! Adaptive quadrature of the ray integral L = ∫₀^D T(0,x)·S(x) dx per RGB
//! channel, T(0,x) = exp(−∫₀^x σ_t) (the model is
//! [`super::model`], docs/povray-media.md §3.1, §6).
//!
//! The integral is computed in two passes over a partition of [0, D]
//! whose points are every kink and jump of the integrand
//! ([`Quadrature::view_breaks`]): density discontinuities and wraps,
//! light-window ends, the soft edge of a spot or cylinder light, the
//! points where a shadow ray's exit distance crosses POV-Ray's 1e-3
//! tolerances, and hints at the closest approach of each light.
//!
//! 1. **Optical depth.** On each piece σ_t is interpolated at 16
//!    first-kind Chebyshev points ([`super::rules::Cheb`]); pieces are
//!    bisected until the interpolant's tail is below the τ tolerance. The
//!    antiderivative then gives τ(0,x) at any x with no new density
//!    evaluation.
//! 2. **Radiance.** Global adaptive Gauss–Kronrod 7-15 on
//!    exp(−τ(0,x))·S(x), always bisecting the element with the largest
//!    error, until Σ|K15 − G7| ≤ max(rel·|L|, abs) on every channel. Each
//!    S(x) evaluates the shadow rays' optical depth by its own adaptive
//!    GK15 with the densities' breakpoints along the shadow ray (closed
//!    form for constant media).
//!
//! The reported error adds: Σ|K15 − G7|; a rounding term 4ε·∫|f|; the
//! optical-depth error propagated into L (|L_element|·δτ up to it); the
//! shadow-ray error propagated (|T·k·σ_s·L_j·T_sh|·δτ_sh); and, when the
//! ray is too long to enumerate its breakpoints, the far-field error.
//!
//! **Features between the nodes.** |K15 − G7| and a Chebyshev tail only
//! know what their sample points saw: a height fog decaying over 100 units
//! of a 2e10 sky ray gives 0 at every node of [0, 2e10], hence a value of
//! 0 with an error of 0. Two defences, each enough on its own for that
//! case:
//!
//! - every density's own length scale is a breakpoint (for the
//!   exponential, where it has decayed by e^{−1/4} … e^{−512};
//!   [`super::features`]);
//! - a rigorous guard in all three rules (the optical-depth leaves, the
//!   shadow rays' GK15, the radiance elements; [`super::moments`] uses the
//!   same one): where the samples may have missed part of the integrand
//!   (the density bounds of the element reach more than 16 times above
//!   every sample, or the samples agree to rounding while the bounds do
//!   not), the element's error becomes a rigorous bound from the
//!   densities' and the source's bounds
//!   ([`super::model::Model::source_bounds`]), and the element is split
//!   like any other. The bounds are tight on a stretch without a
//!   breakpoint, so the splits home in on the missed feature; where a
//!   bound stays loose the splits stop after a budget and the bound stays
//!   in the reported error, which can then exceed the tolerance but is
//!   never below the true error.
//!
//! **Very long rays.** When the partition would need more than
//! `Settings::break_limit` points (a gradient wrap on a 2e10 sky ray), the
//! ray is split at x₀, past which every density is constant or periodic
//! with one common period P and no light window reaches. Then
//! L = L(0,x₀) + T(0,x₀)·[J_P·Σ_{k<N} e^{−kτ_P} + e^{−Nτ_P}·J_r], with J_P
//! and τ_P the radiance and optical depth of one period and J_r of the
//! remainder: the geometric series Σ e^{−kτ_P} = (1 − e^{−Nτ_P})/(1 − e^{−τ_P}).
//! When no such x₀ exists, the integral is taken up to the break limit and
//! the rest is bounded rigorously by T(0,x_c)·sup S·(1 − e^{−σ_lo Δ})/σ_lo,
//! which goes into the error (the result is then flagged unconverged if
//! the bound exceeds the tolerance).

use super::model::{Coeffs, Model};
use super::rules::{gk15_combine, gk15_nodes, Cheb, Gk, V3};
use super::{How, Reference, Settings};
use crate::sampling::intervals::SMALL_TOLERANCE;
use crate::scene::geometry::{Vec3, SHADOW_TOLERANCE};
use crate::scene::light::LightKind;
use std::cell::Cell;
use std::collections::BinaryHeap;

const EPS: f64 = f64::EPSILON;

/// An upper estimate of the breakpoints one light adds to a ray.
const LIGHT_BREAKS_BOUND: f64 = 32.0;

/// The quadrature of one model under one set of settings.
pub struct Quadrature<'m> {
    pub model: &'m Model,
    pub settings: Settings,
    evals: Cell<u64>,
    /// GK applications left to the current line integral (a guard against
    /// refinement that rounding noise would never satisfy).
    budget: Cell<u32>,
    /// How fast pattern coordinates grow with distance from the origin:
    /// Σ|inverse matrix entries| (over the height for an exponential),
    /// largest over the densities. A density at world point p carries a
    /// rounding noise of about ε·(1 + |p|·this).
    coord_scale: f64,
}

/// GK applications allowed for one line integral.
const LINE_BUDGET: u32 = 4096;

/// Bisections of flat elements (whose error is a rigorous bound, not the
/// rule's estimate) allowed in one pass. A bound that is loose where the
/// integrand is truly flat halves with every split without ever falling
/// below the tolerance; past this budget it stays in the reported error.
pub(crate) const FLAT_SPLITS: usize = 1024;

/// The optical-depth pass over one range: Chebyshev leaves.
struct Leaves {
    starts: Vec<f64>,
    /// τ at each leaf's start, including the range's τ offset.
    cum: Vec<V3>,
    /// Accumulated τ error at each leaf's start.
    cum_err: Vec<V3>,
    cheb: Vec<Cheb>,
}

impl Leaves {
    fn index(&self, x: f64) -> usize {
        self.starts.partition_point(|&s| s <= x).saturating_sub(1)
    }
    /// τ at x, and its error.
    fn tau(&self, x: f64) -> (V3, V3) {
        let i = self.index(x);
        let ch = &self.cheb[i];
        let t = ch.tau(x);
        // Rounding grows with the distance into the leaf; truncation is
        // taken whole.
        let frac = if ch.b > ch.a {
            ((x - ch.a) / (ch.b - ch.a)).clamp(0.0, 1.0)
        } else {
            1.0
        };
        let mut out = [0.0; 3];
        let mut err = [0.0; 3];
        for c in 0..3 {
            out[c] = self.cum[i][c] + t[c];
            err[c] = self.cum_err[i][c] + ch.truncation[c] + frac * ch.rounding[c];
        }
        (out, err)
    }
    fn total(&self) -> (V3, V3) {
        let i = self.cheb.len() - 1;
        let mut t = [0.0; 3];
        let mut e = [0.0; 3];
        for c in 0..3 {
            t[c] = self.cum[i][c] + self.cheb[i].total[c];
            e[c] = self.cum_err[i][c] + self.cheb[i].error[c];
        }
        (t, e)
    }
}

/// The result over one range of the view ray.
#[derive(Clone, Copy, Debug, Default)]
pub struct RangeResult {
    pub value: V3,
    pub error: V3,
    /// Optical depth over the range (without the offset).
    pub tau: V3,
    pub tau_error: V3,
    pub converged: bool,
    pub elements: usize,
}

/// One element of the radiance pass.
struct Element {
    a: f64,
    b: f64,
    gk: Gk,
    /// Shadow-ray error propagated into this element.
    prop: V3,
    priority: f64,
    /// Its error is the rigorous bound of a flat element
    /// ([`Quadrature::flat_bound`]).
    flat: bool,
}

impl PartialEq for Element {
    fn eq(&self, o: &Self) -> bool {
        self.priority.total_cmp(&o.priority).is_eq()
    }
}
impl Eq for Element {}
impl PartialOrd for Element {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Element {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        self.priority.total_cmp(&o.priority)
    }
}

fn max3(v: V3) -> f64 {
    v[0].max(v[1]).max(v[2])
}

/// Sorts, clips to [lo, hi], adds the ends and removes duplicates.
pub fn tidy_breaks(mut v: Vec<f64>, lo: f64, hi: f64) -> Vec<f64> {
    v.retain(|&t| t > lo && t < hi && t.is_finite());
    v.push(lo);
    v.push(hi);
    v.sort_by(f64::total_cmp);
    let tiny = 4.0 * EPS * lo.abs().max(hi.abs());
    let mut out: Vec<f64> = Vec::with_capacity(v.len());
    for t in v {
        match out.last() {
            Some(&l) if t - l <= tiny => {}
            _ => out.push(t),
        }
    }
    if *out.last().expect("non-empty") < hi {
        out.push(hi);
    } else {
        *out.last_mut().expect("non-empty") = hi;
    }
    out
}

/// Per-channel smallest and largest of a set of samples.
pub(crate) fn spread(f: &[V3]) -> (V3, V3) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for v in f {
        for c in 0..3 {
            lo[c] = lo[c].min(v[c]);
            hi[c] = hi[c].max(v[c]);
        }
    }
    (lo, hi)
}

/// The rigorous error bound of a τ estimate over a stretch of width `w`
/// whose σ_t samples [fmin, fmax] may have missed part of σ_t (bounds
/// [sl, sh]), per channel; 0 where nothing was missed or the bound is at
/// rounding level.
fn hidden_tau(sl: V3, sh: V3, fmin: V3, fmax: V3, w: f64) -> V3 {
    std::array::from_fn(|c| {
        if !unseen(sl[c], sh[c], fmin[c], fmax[c]) {
            return 0.0;
        }
        let bound = (sh[c] - fmin[c]).max(fmax[c] - sl[c]).max(0.0) * w;
        if bound > 64.0 * EPS * sh[c].abs().max(fmax[c].abs()) * w {
            bound
        } else {
            0.0
        }
    })
}

/// Samples between `lo` and `hi` agree to rounding.
pub(crate) fn flat(lo: f64, hi: f64) -> bool {
    hi - lo <= 64.0 * EPS * lo.abs().max(hi.abs())
}

/// How far above every sample a quantity's bound may reach before the
/// samples are taken to have missed part of it. Smooth stretches between
/// breakpoints stay well below (an exponential between its e-fold
/// breakpoints: about 3).
const UNSEEN_RATIO: f64 = 16.0;

/// The samples [s_lo, s_hi] of a non-negative quantity whose rigorous
/// bounds on the stretch are [b_lo, b_hi] may have missed part of it: the
/// bound reaches more than [`UNSEEN_RATIO`] times above every sample, or
/// the samples agree to rounding while the bounds differ by more than
/// 1e-9 relative (bounds are exact on a stretch where the quantity is
/// constant).
pub(crate) fn unseen(b_lo: f64, b_hi: f64, s_lo: f64, s_hi: f64) -> bool {
    b_hi > UNSEEN_RATIO * s_hi.max(0.0) + 1e-300
        || (flat(s_lo, s_hi) && b_hi - b_lo > 1e-9 * b_hi.abs())
}

impl<'m> Quadrature<'m> {
    /// A quadrature of `model`.
    pub fn new(model: &'m Model, settings: Settings) -> Self {
        let coord_scale = model
            .media
            .iter()
            .flat_map(|m| m.densities.iter())
            .filter(|d| !d.is_plain())
            .map(|d| {
                let s = d.inverse.a.iter().flatten().map(|v| v.abs()).sum::<f64>();
                // An exponential's relative error is its exponent's
                // absolute error, q·axis/height: the coordinate noise over
                // its scale (the height; 1 for the bounded patterns).
                s / d.pattern.coordinate_scale()
            })
            .fold(0.0, f64::max);
        Quadrature {
            model,
            settings,
            evals: Cell::new(0),
            budget: Cell::new(LINE_BUDGET),
            coord_scale,
        }
    }

    /// The rounding-noise multiplier of densities evaluated between p and q.
    fn noise(&self, p: Vec3, q: Vec3) -> f64 {
        1.0 + self.coord_scale * p.length().max(q.length())
    }

    /// Point evaluations of the medium so far.
    pub fn evaluations(&self) -> u64 {
        self.evals.get()
    }

    fn count(&self, n: u64) {
        self.evals.set(self.evals.get() + n);
    }

    // ---------------------------------------------------------------
    // Breakpoints.

    /// The breakpoints of the view-ray integrand in [lo, hi] (unsorted)
    /// when `out` is given; returns how many there are.
    pub fn view_breaks(&self, lo: f64, hi: f64, mut out: Option<&mut Vec<f64>>) -> f64 {
        let m = self.model;
        let (o, d) = (m.ray.origin, m.ray.direction);
        let mut n = 0.0;
        for ld in m.line_densities(o, d) {
            n += ld.breaks(lo, hi, out.as_deref_mut());
        }
        if m.lit {
            match out {
                Some(out) => {
                    let before = out.len();
                    for j in 0..m.lights.len() {
                        self.light_breaks(j, lo, hi, out);
                    }
                    n += (out.len() - before) as f64;
                }
                // Counting only: a light adds at most a few dozen points
                // (window ends, cone crossings, closest-approach hints,
                // shadow jumps), so skip the root finding.
                None => n += LIGHT_BREAKS_BOUND * m.lights.len() as f64,
            }
        }
        n
    }

    /// The breakpoints in [lo, hi] due to light j.
    fn light_breaks(&self, j: usize, lo: f64, hi: f64, out: &mut Vec<f64>) {
        let m = self.model;
        let l = &m.lights[j];
        let Some((w0, w1)) = l.window else { return };
        let (a, b) = (lo.max(w0), hi.min(w1));
        if a > b {
            return;
        }
        let start = out.len();
        out.push(w0);
        out.push(w1);
        let (o, d) = (m.ray.origin, m.ray.direction);
        let light = &l.prepared.light;
        let loc = light.location;
        let axis = l.prepared.axis;
        match light.kind {
            LightKind::Point | LightKind::Spot { .. } => {
                let tc = (loc - o).dot(d);
                let h = (m.ray.at(tc) - loc).length();
                out.push(tc);
                for k in [0.25, 1.0, 4.0] {
                    out.push(tc - k * h);
                    out.push(tc + k * h);
                }
                if let LightKind::Spot {
                    cos_radius,
                    cos_falloff,
                    ..
                } = light.kind
                {
                    if cos_radius > 0.0 {
                        super::features::cone_crossings(o, d, loc, axis, cos_radius, out);
                    }
                    super::features::cone_crossings(o, d, loc, axis, cos_falloff, out);
                    super::features::cone_crossings(o, d, loc, axis, 0.0, out);
                }
            }
            LightKind::Cylinder {
                radius, falloff, ..
            } => {
                if radius > 0.0 {
                    super::features::cylinder_crossings(o, d, loc, axis, radius, out);
                }
                super::features::cylinder_crossings(o, d, loc, axis, falloff, out);
                super::features::cone_crossings(o, d, loc, axis, 0.0, out);
            }
        }
        if m.container.is_atmosphere() {
            // The shadow test needs the light farther than 1e-3.
            let v = o - loc;
            super::features::quadratic_roots(
                1.0,
                2.0 * v.dot(d),
                v.dot(v) - SHADOW_TOLERANCE * SHADOW_TOLERANCE,
                out,
            );
        } else if l.shadow_test {
            self.shadow_jumps(j, a, b, out);
        }
        // Keep only the points inside [a, b].
        let kept: Vec<f64> = out
            .drain(start..)
            .filter(|&t| t >= a && t <= b && t.is_finite())
            .collect();
        out.extend(kept);
    }

    /// Where the shadow ray's exit distance crosses 1e-3 or the light
    /// distance − 1e-3, on [a, b] (a grid with geometric refinement toward
    /// the ends, then bisection).
    fn shadow_jumps(&self, j: usize, a: f64, b: f64, out: &mut Vec<f64>) {
        if !(b > a) {
            return;
        }
        let m = self.model;
        let l = &m.lights[j];
        let g = |x: f64| -> (f64, f64) {
            let p = m.at(x);
            let lr = l.prepared.ray_from(p);
            match m.container.exit_distance(p, lr.direction) {
                Some(t) => (
                    t - SMALL_TOLERANCE.max(SHADOW_TOLERANCE),
                    t - (lr.distance - SHADOW_TOLERANCE),
                ),
                None => (-1.0, -1.0),
            }
        };
        let mut xs = Vec::with_capacity(120);
        for i in 0..=64 {
            xs.push(a + (b - a) * i as f64 / 64.0);
        }
        let mut f = 0.25;
        for _ in 0..24 {
            xs.push(a + (b - a) * f / 64.0);
            xs.push(b - (b - a) * f / 64.0);
            f *= 0.25;
        }
        xs.sort_by(f64::total_cmp);
        let gs: Vec<(f64, f64)> = xs.iter().map(|&x| g(x)).collect();
        for w in 0..xs.len() - 1 {
            for which in 0..2 {
                let pick = |v: (f64, f64)| if which == 0 { v.0 } else { v.1 };
                let (ga, gb) = (pick(gs[w]), pick(gs[w + 1]));
                if (ga > 0.0) == (gb > 0.0) {
                    continue;
                }
                let (mut lo, mut hi) = (xs[w], xs[w + 1]);
                let pos_lo = ga > 0.0;
                for _ in 0..200 {
                    let mid = 0.5 * (lo + hi);
                    if mid <= lo || mid >= hi {
                        break;
                    }
                    if (pick(g(mid)) > 0.0) == pos_lo {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                out.push(hi);
            }
        }
    }

    // ---------------------------------------------------------------
    // Optical depth along any line.

    /// τ = ∫_a^b σ_t(o + t·d) dt per channel, with its error estimate.
    /// `tol` is an absolute tolerance on τ.
    pub fn optical_depth(&self, o: Vec3, d: Vec3, a: f64, b: f64, tol: f64) -> (V3, V3) {
        self.budget.set(LINE_BUDGET);
        self.optical_depth_at(o, d, a, b, tol, 0)
    }

    fn optical_depth_at(&self, o: Vec3, d: Vec3, a: f64, b: f64, tol: f64, depth: u32) -> (V3, V3) {
        let m = self.model;
        if !(b > a) {
            return ([0.0; 3], [0.0; 3]);
        }
        if m.constant {
            self.count(1);
            let s = m.sigma_t(o + d * (0.5 * (a + b)));
            let w = b - a;
            return (
                [s[0] * w, s[1] * w, s[2] * w],
                [
                    2.0 * EPS * s[0] * w,
                    2.0 * EPS * s[1] * w,
                    2.0 * EPS * s[2] * w,
                ],
            );
        }
        let dens = m.line_densities(o, d);
        let pc = dens.iter().all(|l| l.piecewise_constant());
        let limit = self.settings.break_limit as f64;
        let collect = |lo: f64, hi: f64| {
            let mut v = Vec::new();
            for l in &dens {
                l.breaks(lo, hi, Some(&mut v));
            }
            tidy_breaks(v, lo, hi)
        };
        // A stretch where every density is constant or periodic with one
        // period P: sum its periods when there are at least a few (the
        // density repeats along the line, so one period's τ serves for
        // all), and treat the stretches before and after the same way.
        if depth < 4 {
            if let Some((lo, hi, p)) = super::features::periodic_window(&dens, a, b, 4.0) {
                let n = ((hi - lo) / p).floor();
                let (tn, en) = self.optical_depth_at(o, d, a, lo, tol, depth + 1);
                let (tp, ep) = self.tau_pieces(o, d, &collect(lo, lo + p), tol / n, pc);
                let (tr, er) = self.optical_depth_at(o, d, lo + n * p, b, tol, depth + 1);
                let mut t = [0.0; 3];
                let mut e = [0.0; 3];
                for c in 0..3 {
                    t[c] = tn[c] + n * tp[c] + tr[c];
                    e[c] = en[c] + n * ep[c] + er[c] + 4.0 * EPS * t[c];
                }
                return (t, e);
            }
        }
        let count: f64 = dens.iter().map(|l| l.breaks(a, b, None)).sum();
        if count <= limit {
            return self.tau_pieces(o, d, &collect(a, b), tol, pc);
        }
        // Integrate up to the break limit and bound the rest: the
        // optical depth lies in [τ_c + σ_lo·Δ, τ_c + σ_hi·Δ].
        let mut lo = a;
        let mut hi = b;
        for _ in 0..80 {
            let mid = 0.5 * (lo + hi);
            let c: f64 = dens.iter().map(|l| l.breaks(a, mid, None)).sum();
            if c <= limit {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let xc = lo;
        let (tc, ec) = self.tau_pieces(o, d, &collect(a, xc), tol, pc);
        let (sl, sh) = m.sigma_t_bounds(o, d, xc, b);
        let w = b - xc;
        let mut t = [0.0; 3];
        let mut e = [0.0; 3];
        for c in 0..3 {
            t[c] = tc[c] + 0.5 * (sl[c] + sh[c]) * w;
            e[c] = ec[c] + 0.5 * (sh[c] - sl[c]) * w;
        }
        (t, e)
    }

    /// τ over consecutive pieces, each integrated adaptively.
    /// With `pc` every density is constant on each piece, and the
    /// midpoint value times the length is exact.
    fn tau_pieces(&self, o: Vec3, d: Vec3, pts: &[f64], tol: f64, pc: bool) -> (V3, V3) {
        let total = pts[pts.len() - 1] - pts[0];
        let mut t = [0.0; 3];
        let mut e = [0.0; 3];
        if pc {
            for w in pts.windows(2) {
                let s = self.model.sigma_t(o + d * (0.5 * (w[0] + w[1])));
                for c in 0..3 {
                    t[c] += s[c] * (w[1] - w[0]);
                }
            }
            self.count(pts.len() as u64);
            for c in 0..3 {
                e[c] = 4.0 * EPS * t[c] * (1.0 + (pts.len() as f64).sqrt());
            }
            return (t, e);
        }
        for w in pts.windows(2) {
            let share = if total > 0.0 {
                (w[1] - w[0]) / total
            } else {
                1.0
            };
            let (v, er) = self.tau_adapt(o, d, w[0], w[1], tol * share.max(1e-3), 0);
            for c in 0..3 {
                t[c] += v[c];
                e[c] += er[c];
            }
        }
        (t, e)
    }

    fn tau_adapt(&self, o: Vec3, d: Vec3, a: f64, b: f64, tol: f64, depth: u32) -> (V3, V3) {
        let m = self.model;
        let x = gk15_nodes(a, b);
        let mut f = [[0.0; 3]; 15];
        for i in 0..15 {
            f[i] = m.sigma_t(o + d * x[i]);
        }
        self.count(15);
        let g = gk15_combine(a, b, &f);
        // |K − G| below ~64 ulp of the piece's own ∫|σ_t| is rounding
        // noise: splitting would not reduce it (and could go on forever).
        let noise = self.noise(o + d * a, o + d * b);
        let floor = 64.0 * EPS * max3(g.abs) * noise;
        let tiny = b - a <= 64.0 * EPS * a.abs().max(b.abs()).max(f64::MIN_POSITIVE);
        let left = self.budget.get();
        self.budget.set(left.saturating_sub(1));
        // Nodes that may have missed part of σ_t (all 0, say, on a decay
        // far shorter than [a, b]): their error is bounded by σ_t's bounds
        // on [a, b] instead. Checked whenever [a, b] would be accepted.
        let mut err = g.error;
        let stop = depth >= 40 || tiny || left == 0;
        if max3(err) <= tol.max(floor) || stop {
            let (fl, fh) = spread(&f);
            let (sl, sh) = m.sigma_t_bounds(o, d, a, b);
            let hidden = hidden_tau(sl, sh, fl, fh, (b - a).abs());
            for c in 0..3 {
                err[c] = err[c].max(hidden[c]);
            }
        }
        if max3(err) <= tol.max(floor) || stop {
            let mut e = err;
            for c in 0..3 {
                e[c] += 2.0 * EPS * g.abs[c] * noise;
            }
            return (g.value, e);
        }
        let mid = 0.5 * (a + b);
        let (l, le) = self.tau_adapt(o, d, a, mid, 0.5 * tol, depth + 1);
        let (r, re) = self.tau_adapt(o, d, mid, b, 0.5 * tol, depth + 1);
        (
            [l[0] + r[0], l[1] + r[1], l[2] + r[2]],
            [le[0] + re[0], le[1] + re[1], le[2] + re[2]],
        )
    }

    // ---------------------------------------------------------------
    // The source term with exact shadows.

    /// S(x) with every shadow transmittance integrated, and the error
    /// that the shadow integrals' error propagates into S.
    pub fn source(&self, x: f64, lit: bool, scratch: &mut Vec<V3>) -> (V3, V3) {
        let (s, e, _, _) = self.source_coeffs(x, lit, scratch);
        (s, e)
    }

    /// As [`Quadrature::source`], with the coefficients at x and the set
    /// of lights that reach x as well ([`Model::source_coeffs`]).
    pub fn source_coeffs(&self, x: f64, lit: bool, scratch: &mut Vec<V3>) -> (V3, V3, Coeffs, u64) {
        let m = self.model;
        self.count(1);
        let tol = (0.01 * self.settings.rel_tol).max(1e-15);
        let mut err = [0.0; 3];
        let (s, k, reached) = m.source_coeffs(x, lit, scratch, |_, p, lr, len, uns| {
            let (tau, e) = self.optical_depth(p, lr.direction, 0.0, len, tol);
            let t = [(-tau[0]).exp(), (-tau[1]).exp(), (-tau[2]).exp()];
            for c in 0..3 {
                err[c] += (uns[c] * t[c]).abs() * e[c];
            }
            t
        });
        (s, err, k, reached)
    }

    // ---------------------------------------------------------------
    // The view ray.

    /// The optical-depth pass over the partition `pts` of one range.
    fn tau_leaves(&self, pts: &[f64], tau0: V3) -> Leaves {
        let m = self.model;
        let (o, d) = (m.ray.origin, m.ray.direction);
        let total = pts[pts.len() - 1] - pts[0];
        let tol = 0.01 * self.settings.rel_tol;
        let mut lv = Leaves {
            starts: Vec::new(),
            cum: Vec::new(),
            cum_err: Vec::new(),
            cheb: Vec::new(),
        };
        let mut cum = tau0;
        let mut cum_err = [0.0; 3];
        let mut stack: Vec<(f64, f64, u32)> = Vec::new();
        for w in pts.windows(2).rev() {
            stack.push((w[0], w[1], 0));
        }
        let mut flat_splits = 0usize;
        while let Some((a, b, depth)) = stack.pop() {
            let mut ch = Cheb::fit_noisy(a, b, self.noise(o + d * a, o + d * b), |t| {
                m.sigma_t(o + d * t)
            });
            self.count(super::rules::CHEB_N as u64);
            let dark = cum.iter().all(|&c| c > 800.0);
            let share = if total > 0.0 {
                ((b - a) / total).max(1e-3)
            } else {
                1.0
            };
            let allowed: V3 =
                std::array::from_fn(|c| (tol * share * cum[c].max(1.0)).max(ch.rounding[c]));
            // Flat samples (all 0, say) hide whatever lies between the
            // points: the τ error is then bounded by σ_t's bounds.
            let hidden = self.flat_tau_bound(o, d, &ch);
            let ok = (0..3).all(|c| ch.truncation[c].max(hidden[c]) <= allowed[c]);
            let tiny = b - a <= 64.0 * EPS * a.abs().max(b.abs()).max(f64::MIN_POSITIVE);
            let may_split = hidden == [0.0; 3] || flat_splits < FLAT_SPLITS;
            if ok || dark || tiny || depth >= 60 || !may_split {
                for c in 0..3 {
                    if hidden[c] > ch.truncation[c] {
                        ch.error[c] += hidden[c] - ch.truncation[c];
                        ch.truncation[c] = hidden[c];
                    }
                }
                lv.starts.push(a);
                lv.cum.push(cum);
                lv.cum_err.push(cum_err);
                for c in 0..3 {
                    cum[c] += ch.total[c];
                    cum_err[c] += ch.error[c];
                }
                lv.cheb.push(ch);
            } else {
                if hidden != [0.0; 3] {
                    flat_splits += 1;
                }
                let mid = 0.5 * (a + b);
                stack.push((mid, b, depth + 1));
                stack.push((a, mid, depth + 1));
            }
        }
        lv
    }

    /// For each channel whose samples on a Chebyshev element may have
    /// missed part of σ_t ([`unseen`] against σ_t's bounds on the
    /// element), the rigorous bound max(σ_hi − f_min, f_max − σ_lo)·(b − a)
    /// of the τ error; 0 for the other channels and where the bound is at
    /// rounding level.
    fn flat_tau_bound(&self, o: Vec3, d: Vec3, ch: &Cheb) -> V3 {
        let (sl, sh) = self.model.sigma_t_bounds(o, d, ch.a, ch.b);
        hidden_tau(sl, sh, ch.fmin, ch.fmax, (ch.b - ch.a).abs())
    }

    /// The x where channel c's cumulative optical depth reaches `level`,
    /// if it does within the leaves.
    fn depth_point(&self, lv: &Leaves, c: usize, level: f64) -> Option<f64> {
        let n = lv.cheb.len();
        let end = lv.cum[n - 1][c] + lv.cheb[n - 1].total[c];
        if !(end > level) || !(lv.cum[0][c] < level) {
            return None;
        }
        let i = lv.cum.partition_point(|t| t[c] <= level).saturating_sub(1);
        let ch = &lv.cheb[i];
        let (mut a, mut b) = (ch.a, ch.b);
        for _ in 0..64 {
            let m = 0.5 * (a + b);
            if m <= a || m >= b {
                break;
            }
            if lv.cum[i][c] + ch.tau(m)[c] < level {
                a = m;
            } else {
                b = m;
            }
        }
        Some(0.5 * (a + b))
    }

    /// GK15 of T·S on [a, b].
    fn element(&self, a: f64, b: f64, lv: &Leaves, scratch: &mut Vec<V3>) -> Element {
        let x = gk15_nodes(a, b);
        let mut f = [[0.0; 3]; 15];
        let mut prop = [0.0; 3];
        let h = 0.5 * (b - a);
        // The range of activity seen at the nodes where T > 0, and the
        // lights that reached one of them.
        let mut seen: Option<(V3, V3)> = None;
        let mut reached = 0u64;
        for i in 0..15 {
            let (tau, _) = lv.tau(x[i]);
            let t = [(-tau[0]).exp(), (-tau[1]).exp(), (-tau[2]).exp()];
            if t == [0.0; 3] {
                continue;
            }
            let (s, e, k, r) = self.source_coeffs(x[i], true, scratch);
            let act = Model::activity(&k);
            reached |= r;
            seen = Some(match seen {
                None => (act, act),
                Some((l, u)) => (
                    std::array::from_fn(|c| l[c].min(act[c])),
                    std::array::from_fn(|c| u[c].max(act[c])),
                ),
            });
            for c in 0..3 {
                f[i][c] = t[c] * s[c];
                // The shadow error, weighted as the rule weights the node
                // (2/15 of the half-width on average; a generous 0.25).
                prop[c] += 0.25 * h.abs() * t[c] * e[c];
            }
        }
        let mut gk = gk15_combine(a, b, &f);
        let flat = self.hidden_bound(a, b, lv, &f, seen, reached, &mut gk);
        Element {
            a,
            b,
            gk,
            prop,
            priority: 0.0,
            flat,
        }
    }

    /// The guard against features that fall between the nodes. The rule's
    /// |K15 − G7| only knows what the 15 nodes saw, so it is replaced by a
    /// rigorous bound in the channels where the nodes may have missed
    /// something ([`unseen`]):
    ///
    /// - the medium's activity (emission + scattering + extinction, whose
    ///   bounds on the element are tight) was not seen: its bounds reach
    ///   far above, or vary where, every node's value; or
    /// - on an element no light reaches, the 15 values of T·S agree to
    ///   rounding (all 0, say: a decay far shorter than the element)
    ///   while their bounds allow otherwise.
    ///
    /// The bound is max(∫f_hi − f_min·w, f_max·w − ∫f_lo), w = b − a, with
    /// ∫f in [T(b)·S_lo·w, T(a)·∫S_hi] ([`Model::source_bounds`]), the
    /// optical depth at the ends taken with its error. A light's part of S
    /// is bounded below by 0 only, so a lit element is suspect through its
    /// densities, and through each light that can reach the element
    /// ([`Model::light_reach`]) but reached none of its nodes (`reached`,
    /// bit j for light j): a spot cone that the nodes stepped over. Such a
    /// light adds T(a)·[`Model::light_integral_bound`] to the error. Light
    /// features are breakpoints too, so neither should happen in a normal
    /// run. Returns true when some channel holds a bound.
    #[allow(clippy::too_many_arguments)]
    fn hidden_bound(
        &self,
        a: f64,
        b: f64,
        lv: &Leaves,
        f: &[V3; 15],
        seen: Option<(V3, V3)>,
        reached: u64,
        gk: &mut Gk,
    ) -> bool {
        let m = self.model;
        let (flo, fhi) = spread(f);
        let (al, ah) = m.activity_bounds(a, b);
        let (sl_act, sh_act) = seen.unwrap_or(([0.0; 3], [0.0; 3]));
        let mut suspect = [false; 3];
        let mut sb = None;
        for c in 0..3 {
            suspect[c] = seen.is_some() && unseen(al[c], ah[c], sl_act[c], sh_act[c]);
        }
        let flat_f: [bool; 3] = std::array::from_fn(|c| flat(flo[c], fhi[c]));
        if flat_f.iter().any(|&x| x) {
            let b_ = m.source_bounds(a, b, true);
            for c in 0..3 {
                suspect[c] |= flat_f[c] && !b_.light;
            }
            sb = Some(b_);
        }
        // Lights that can reach [a, b] but reached no node.
        let mut unseen_light = [0.0; 3];
        if m.lit {
            for j in 0..m.lights.len().min(63) {
                if reached & (1u64 << j) == 0 {
                    let lb = m.light_integral_bound(j, a, b);
                    for c in 0..3 {
                        unseen_light[c] += lb[c];
                    }
                }
            }
        }
        if suspect == [false; 3] && unseen_light == [0.0; 3] {
            return false;
        }
        let (ta, ea) = lv.tau(a);
        let (tb, eb) = lv.tau(b);
        let w = (b - a).abs();
        let mut any = false;
        for c in 0..3 {
            let t_hi = (-(ta[c] - ea[c]).max(0.0)).exp();
            let add = t_hi * unseen_light[c];
            if add > 64.0 * EPS * (fhi[c].abs() * w).max(gk.abs[c]) {
                gk.error[c] += add;
                any = true;
            }
        }
        if suspect == [false; 3] {
            return any;
        }
        let sb = sb.unwrap_or_else(|| m.source_bounds(a, b, true));
        for c in 0..3 {
            if !suspect[c] {
                continue;
            }
            let t_hi = (-(ta[c] - ea[c]).max(0.0)).exp();
            let t_lo = (-(tb[c] + eb[c])).exp();
            let int_hi = t_hi * sb.hi_integral[c];
            let int_lo = t_lo * sb.lo[c] * w;
            let bound = (int_hi - flo[c] * w).max(fhi[c] * w - int_lo).max(0.0);
            // Rounding of the bounds themselves is not a missed feature.
            let noise = 64.0 * EPS * (fhi[c].abs() * w).max(int_hi.abs());
            if bound > gk.error[c] && bound > noise {
                gk.error[c] = bound;
                any = true;
            }
        }
        any
    }

    /// L over [lo, hi] given the sorted partition `pts` (with lo and hi),
    /// starting at optical depth `tau0`; the tolerance is max(rel·|L|,
    /// abs) per channel.
    pub fn integrate_range(&self, pts: &[f64], tau0: V3, rel: f64, abs: f64) -> RangeResult {
        // An empty range (lo = hi: the near field of a density periodic from
        // the ray's start) partitions into one point and contributes nothing.
        if pts.len() < 2 {
            return RangeResult {
                converged: true,
                ..RangeResult::default()
            };
        }
        let lv = self.tau_leaves(pts, tau0);
        // Where the optical depth from the range start reaches 1/4, 1/2, 1,
        // 2, … 512 in some channel: an optically thick ray's radiance lives
        // in a thin layer that the first Kronrod nodes would step over.
        let mut extra = Vec::new();
        for c in 0..3 {
            let mut level = 0.25;
            while level < 700.0 {
                match self.depth_point(&lv, c, tau0[c] + level) {
                    Some(x) => extra.push(x),
                    None => break,
                }
                level *= 2.0;
            }
        }
        let merged;
        let pts = if extra.is_empty() {
            pts
        } else {
            extra.extend_from_slice(pts);
            merged = tidy_breaks(extra, pts[0], pts[pts.len() - 1]);
            &merged[..]
        };
        let mut scratch = Vec::new();
        let mut elems: Vec<Element> = pts
            .windows(2)
            .map(|w| self.element(w[0], w[1], &lv, &mut scratch))
            .collect();
        let mut val = [0.0; 3];
        let mut err = [0.0; 3];
        for e in &elems {
            for c in 0..3 {
                val[c] += e.gk.value[c];
                err[c] += e.gk.error[c];
            }
        }
        let scale: V3 =
            std::array::from_fn(|c| (rel * val[c].abs()).max(abs).max(f64::MIN_POSITIVE));
        let prio = |e: &Element| -> f64 {
            let tiny = e.b - e.a <= 64.0 * EPS * e.a.abs().max(e.b.abs()).max(f64::MIN_POSITIVE);
            // An element whose rule error is at the rounding noise of its
            // integrand gains nothing from bisection.
            let (o, d) = (self.model.ray.origin, self.model.ray.direction);
            let noise = self.noise(o + d * e.a, o + d * e.b);
            let at_noise = (0..3).all(|c| e.gk.error[c] <= 64.0 * EPS * e.gk.abs[c] * noise);
            if tiny || at_noise {
                return -1.0;
            }
            // Refinement follows the rule's own error: the shadow error
            // (prop) does not shrink by bisection and is only reported.
            (0..3).map(|c| e.gk.error[c] / scale[c]).fold(0.0, f64::max)
        };
        for e in elems.iter_mut() {
            e.priority = prio(e);
        }
        let mut heap: BinaryHeap<Element> = elems.drain(..).collect();
        let max_elements = self.settings.max_elements;
        let mut flat_splits = 0usize;
        let mut converged;
        loop {
            converged = (0..3).all(|c| err[c] <= (rel * val[c].abs()).max(abs));
            if converged || heap.len() >= max_elements {
                break;
            }
            let Some(mut worst) = heap.pop() else { break };
            if worst.priority < 0.0 {
                heap.push(worst);
                break;
            }
            if worst.flat {
                if flat_splits >= FLAT_SPLITS {
                    worst.priority = -1.0;
                    heap.push(worst);
                    continue;
                }
                flat_splits += 1;
            }
            let mid = 0.5 * (worst.a + worst.b);
            let mut l = self.element(worst.a, mid, &lv, &mut scratch);
            let mut r = self.element(mid, worst.b, &lv, &mut scratch);
            l.priority = prio(&l);
            r.priority = prio(&r);
            for c in 0..3 {
                val[c] += l.gk.value[c] + r.gk.value[c] - worst.gk.value[c];
                err[c] += l.gk.error[c] + r.gk.error[c] - worst.gk.error[c];
            }
            heap.push(l);
            heap.push(r);
        }
        // Exact sums, and the full error.
        let elements = heap.len();
        let mut value = [0.0; 3];
        let mut comp = [0.0; 3];
        let mut error = [0.0; 3];
        for e in heap.iter() {
            let (_, tau_err_end) = lv.tau(e.b);
            for c in 0..3 {
                // Neumaier-compensated sum over many elements.
                let x = e.gk.value[c];
                let t = value[c] + x;
                comp[c] += if value[c].abs() >= x.abs() {
                    (value[c] - t) + x
                } else {
                    (x - t) + value[c]
                };
                value[c] = t;
                error[c] += e.gk.error[c]
                    + e.prop[c]
                    + 4.0 * EPS * e.gk.abs[c]
                    + e.gk.value[c].abs() * tau_err_end[c];
            }
        }
        for c in 0..3 {
            value[c] += comp[c];
        }
        let converged =
            converged && (0..3).all(|c| error[c] <= 2.0 * (rel * value[c].abs()).max(abs));
        let (mut tau, tau_error) = lv.total();
        for c in 0..3 {
            tau[c] -= tau0[c];
        }
        RangeResult {
            value,
            error,
            tau,
            tau_error,
            converged,
            elements,
        }
    }

    /// The sorted partition of [lo, hi] of the view ray.
    pub fn partition(&self, lo: f64, hi: f64) -> Vec<f64> {
        let mut v = Vec::new();
        self.view_breaks(lo, hi, Some(&mut v));
        tidy_breaks(v, lo, hi)
    }

    /// Where the far field starts: every density is constant or periodic
    /// with one period P beyond x₀, and no light window reaches past x₀.
    fn far_field(&self) -> Option<(f64, f64)> {
        let m = self.model;
        let mut x0 = 0.0f64;
        let mut period: Option<f64> = None;
        for l in m.line_densities(m.ray.origin, m.ray.direction) {
            match l.far() {
                super::features::Far::Constant { from } => x0 = x0.max(from),
                super::features::Far::Periodic { from, period: p } => {
                    x0 = x0.max(from);
                    match period {
                        None => period = Some(p),
                        Some(q) if (p - q).abs() <= 1e-12 * q => {}
                        _ => return None,
                    }
                }
                super::features::Far::Irregular => return None,
            }
        }
        if m.lit {
            for l in &m.lights {
                if let Some((_, s1)) = l.window {
                    x0 = x0.max(s1);
                }
            }
        }
        let p = period?;
        (x0 + p < m.depth).then_some((x0, p))
    }

    /// The reference value of the whole ray.
    pub fn run(&self) -> Reference {
        let m = self.model;
        let s = self.settings;
        let d = m.depth;
        let limit = s.break_limit as f64;
        let rel = s.rel_tol;
        let abs = s.abs_tol;
        let count = self.view_breaks(0.0, d, None);
        if count <= limit {
            let r = self.integrate_range(&self.partition(0.0, d), [0.0; 3], rel, abs);
            return self.finish(
                r.value,
                r.error,
                r.tau,
                r.tau_error,
                r.converged,
                String::new(),
            );
        }
        if let Some((x0, p)) = self.far_field() {
            if self.view_breaks(0.0, x0, None) <= limit {
                return self.periodic(x0, p);
            }
        }
        self.tail()
    }

    fn finish(
        &self,
        value: V3,
        error: V3,
        tau: V3,
        tau_error: V3,
        converged: bool,
        note: String,
    ) -> Reference {
        let t: V3 = std::array::from_fn(|c| (-tau[c]).exp());
        Reference {
            value,
            error,
            transmittance: t,
            transmittance_error: std::array::from_fn(|c| {
                t[c] * tau_error[c].min(1.0) + 2.0 * EPS * t[c]
            }),
            how: How::Quadrature,
            converged,
            evaluations: self.evaluations(),
            note,
        }
    }

    /// Near field, one period summed as a geometric series, remainder.
    fn periodic(&self, x0: f64, p: f64) -> Reference {
        let s = self.settings;
        let d = self.model.depth;
        let near = self.integrate_range(&self.partition(0.0, x0), [0.0; 3], s.rel_tol, s.abs_tol);
        let n = ((d - x0) / p).floor();
        let rem = (d - x0 - n * p).max(0.0);
        let one = self.integrate_range(
            &self.partition(x0, x0 + p),
            [0.0; 3],
            0.1 * s.rel_tol,
            1e-300,
        );
        let last = if rem > 0.0 {
            self.integrate_range(
                &self.partition(x0, x0 + rem),
                [0.0; 3],
                0.1 * s.rel_tol,
                1e-300,
            )
        } else {
            RangeResult::default()
        };
        let mut value = [0.0; 3];
        let mut error = [0.0; 3];
        let mut tau = [0.0; 3];
        let mut tau_error = [0.0; 3];
        for c in 0..3 {
            let tn = (-near.tau[c]).exp();
            let tp = one.tau[c];
            let g = if tp == 0.0 {
                n
            } else {
                (-(-n * tp).exp_m1()) / (-(-tp).exp_m1())
            };
            // dG/dτ_P ≤ G·min(N, 1/τ_P): the period's τ error propagated.
            let sens = g * n.min(if tp > 0.0 { 1.0 / tp } else { n });
            let decay = (-n * tp).exp();
            let far = tn * (one.value[c] * g + decay * last.value[c]);
            value[c] = near.value[c] + far;
            error[c] = near.error[c]
                + tn * (one.error[c] * g + decay * last.error[c])
                + far.abs() * near.tau_error[c]
                + tn * one.value[c].abs() * sens * one.tau_error[c]
                + 4.0 * EPS * far.abs();
            tau[c] = near.tau[c] + n * tp + last.tau[c];
            tau_error[c] = near.tau_error[c] + n * one.tau_error[c] + last.tau_error[c];
        }
        let converged = near.converged
            && one.converged
            && (rem == 0.0 || last.converged)
            && (0..3).all(|c| error[c] <= 2.0 * (s.rel_tol * value[c].abs()).max(s.abs_tol));
        self.finish(
            value,
            error,
            tau,
            tau_error,
            converged,
            format!("periodic far field: {n} periods of {p:e} summed from x = {x0:e}"),
        )
    }

    /// Integrate up to the break limit, bound the rest.
    fn tail(&self) -> Reference {
        let m = self.model;
        let s = self.settings;
        let d = m.depth;
        let limit = s.break_limit as f64;
        let (mut lo, mut hi) = (0.0, d);
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            if self.view_breaks(0.0, mid, None) <= limit {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let xc = lo;
        let near = self.integrate_range(&self.partition(0.0, xc), [0.0; 3], s.rel_tol, s.abs_tol);
        let sup = m.source_sup(xc, d);
        let (sl, sh) = m.sigma_t_bounds(m.ray.origin, m.ray.direction, xc, d);
        let w = d - xc;
        let mut value = near.value;
        let mut error = near.error;
        let mut tau = [0.0; 3];
        let mut tau_error = [0.0; 3];
        for c in 0..3 {
            let tc = (-near.tau[c]).exp();
            let len = if sl[c] * w > 1e-8 {
                -(-sl[c] * w).exp_m1() / sl[c]
            } else {
                w
            };
            let bound = tc * sup[c] * len;
            // The tail lies in [0, bound]: report its midpoint.
            value[c] += 0.5 * bound;
            error[c] += 0.5 * bound;
            tau[c] = near.tau[c] + 0.5 * (sl[c] + sh[c]) * w;
            tau_error[c] = near.tau_error[c] + 0.5 * (sh[c] - sl[c]) * w;
        }
        let converged = near.converged
            && (0..3).all(|c| error[c] <= 2.0 * (s.rel_tol * value[c].abs()).max(s.abs_tol));
        self.finish(
            value,
            error,
            tau,
            tau_error,
            converged,
            format!("ray too long to resolve: integrated to x = {xc:e}, the rest bounded"),
        )
    }
}

#[cfg(test)]
mod tests {
    //! The quadrature on integrals known in closed form. With emission and
    //! absorption sharing one density ρ, L = (e/σ)·(1 − exp(−σ·∫ρ)) and
    //! T = exp(−σ·∫ρ) whatever ρ's shape, so the shape can be as hard as
    //! wanted while the truth stays exact.
    use super::*;
    use crate::reference::{Model, Physics, Settings};

    const SIGMA: [f64; 3] = [0.5, 1.0, 2.0];

    /// A box [-2, 2]² × [-1, 1.5] crossed along z through x = y = 0, with
    /// absorption SIGMA and emission 1 in the density `density` (TOML).
    fn run(density: &str) -> Reference {
        let model = model(SIGMA, Some(density));
        Quadrature::new(&model, Settings::default()).run()
    }

    /// The reported error bounds the true error, and is itself within twice
    /// the requested tolerance (1e-10 relative, 1e-14 absolute): an honest
    /// and useful bound.
    fn check_honest(r: &Reference, integral: f64, what: &str) {
        assert!(r.converged, "{what}: {r:?}");
        for c in 0..3 {
            let tau = SIGMA[c] * integral;
            let exact = -(-tau).exp_m1() / SIGMA[c];
            let err = (r.value[c] - exact).abs();
            assert!(
                err <= r.error[c] + 8.0 * f64::EPSILON * exact,
                "{what} channel {c}: {:e} vs exact {exact:e}: error {err:e} above its bound {:e}",
                r.value[c],
                r.error[c]
            );
            assert!(
                r.error[c] <= 2.0 * (1e-10 * exact).max(1e-14),
                "{what} channel {c}: bound {:e} of {exact:e}",
                r.error[c]
            );
            let t = (-tau).exp();
            assert!(
                (r.transmittance[c] - t).abs() <= r.transmittance_error[c] + 8.0 * f64::EPSILON,
                "{what} channel {c}: T {:e} vs {t:e}",
                r.transmittance[c]
            );
        }
    }

    /// The box of `run` with absorption `sigma`, emission 1 and the
    /// density `density` (TOML), if any.
    fn model(sigma: [f64; 3], density: Option<&str>) -> Model {
        let media = match density {
            Some(d) => format!("[[media.density]]\n{d}"),
            None => String::new(),
        };
        let text = format!(
            r#"
            [ray]
            origin = [0, 0, -5]
            direction = [0, 0, 1]
            [container]
            shape = "box"
            min = [-2, -2, -1]
            max = [2, 2, 1.5]
            [[media]]
            absorption = [{}, {}, {}]
            emission = 1
            {media}
            "#,
            sigma[0], sigma[1], sigma[2]
        );
        let scene = crate::scene::format::parse_scene("<test>", &text, "t").unwrap();
        Model::new(&scene, &Physics::default()).unwrap()
    }

    #[test]
    fn a_constant_pieces_error_bounds_its_rounding_at_any_length() {
        // A constant medium's optical depth over [0, w] is one product
        // σ·w, rounded once; its exact residual is fma(σ, w, −σ·w). The
        // reported error must cover that residual (an honest bound) and
        // stay a small multiple of ε relative to τ whatever w is (a useful
        // one). Lengths far from 1 tell a bound that scales with w from
        // one that does not. (SIGMA's powers of two would round exactly.)
        let sigma = [0.3, 0.7, 1.9];
        let m = model(sigma, None);
        let q = Quadrature::new(&m, Settings::default());
        let (o, d) = (m.ray.origin, m.ray.direction);
        let mut seen = 0;
        for w in [1.0e-3 * 1.1, 0.7, 1234.567, 3.0e5 + 0.1] {
            let (t, e) = q.optical_depth(o, d, 0.0, w, 1e-12);
            for c in 0..3 {
                let s = sigma[c]; // no density: σ_t = absorption
                assert_eq!(t[c], s * w, "w {w} channel {c}");
                let residual = s.mul_add(w, -(s * w)).abs();
                assert!(
                    e[c] >= residual,
                    "w {w} channel {c}: error {:e} below the rounding {residual:e}",
                    e[c]
                );
                assert!(
                    e[c] <= 4.0 * f64::EPSILON * t[c],
                    "w {w} channel {c}: error {:e} of τ {:e}",
                    e[c],
                    t[c]
                );
                if residual > 0.0 {
                    seen += 1;
                }
            }
        }
        assert!(seen >= 6, "only {seen} products had a rounding residual");
    }

    #[test]
    fn the_optical_depth_error_grows_along_the_ray_without_jumps() {
        // τ(x) accumulates leaf by leaf, so its error bound can only grow
        // along the ray: it is continuous where one leaf meets the next,
        // never falls, and the range's total carries the largest. A
        // piecewise linear density (spherical scaled by 4: ρ = 1 − |z|/4 on
        // the ray, a kink at z = 0) leaves almost no truncation, so the
        // rounding part, which grows with the distance into a leaf, is what
        // these comparisons see.
        let m = model(
            SIGMA,
            Some(
                r#"pattern = "spherical"
            transform = [{ scale = 4 }]"#,
            ),
        );
        let q = Quadrature::new(&m, Settings::default());
        let pts = q.partition(0.0, m.depth);
        let lv = q.tau_leaves(&pts, [0.0; 3]);
        assert!(lv.cheb.len() >= 2, "{} leaves", lv.cheb.len());
        let (_, total) = lv.total();
        let mut prev = [0.0f64; 3];
        let mut joins = 0;
        for (i, ch) in lv.cheb.iter().enumerate() {
            for k in 0..=16 {
                let x = ch.a + (ch.b - ch.a) * k as f64 / 16.0;
                let x = if k == 16 { ch.b.next_down() } else { x };
                let (_, e) = lv.tau(x);
                for c in 0..3 {
                    assert!(
                        e[c] >= prev[c] * (1.0 - 1e-12),
                        "leaf {i} x {x}: error {:e} fell from {:e}",
                        e[c],
                        prev[c]
                    );
                    assert!(
                        e[c] <= total[c] * (1.0 + 1e-12),
                        "leaf {i} x {x}: above the total"
                    );
                    prev[c] = e[c];
                }
            }
            // Just below the leaf's end, the error is the next leaf's
            // starting error (or the total's, at the last leaf).
            let next = if i + 1 < lv.cheb.len() {
                lv.cum_err[i + 1]
            } else {
                total
            };
            let (_, end) = lv.tau(ch.b.next_down());
            for c in 0..3 {
                assert!(
                    (end[c] - next[c]).abs() <= 1e-9 * next[c],
                    "leaf {i} channel {c}: {:e} at its end, {:e} after",
                    end[c],
                    next[c]
                );
                assert!(
                    ch.rounding[c] > 1e-6 * ch.error[c],
                    "leaf {i}: no rounding part to see"
                );
            }
            joins += 1;
        }
        assert!(joins >= 2);
    }

    #[test]
    fn a_density_with_kinks_is_integrated_within_its_bound() {
        // POV-Ray's spherical pattern, centred at z = 0.1: ρ = 1 − |z − 0.1|
        // on the ray, a kink at its peak and at both ends (-0.9 and 1.1,
        // where it meets 0); ∫ρ = 1.
        let r = run(r#"pattern = "spherical"
            transform = [{ translate = [0, 0, 0.1] }]"#);
        check_honest(&r, 1.0, "spherical");
    }

    #[test]
    fn a_near_singular_peak_is_found_and_integrated_within_its_bound() {
        // A Gaussian of width 1e-6 at z = 0.381966 (a point no even split
        // of the box lands on): ρ peaks at 1 over a millionth of the ray;
        // ∫ρ = 1e-6·√(2π).
        let w = 1e-6;
        let r = run(&format!(
            r#"pattern = "gaussian"
            width = {w}
            transform = [{{ translate = [0, 0, 0.3819660112501051] }}]"#
        ));
        check_honest(&r, w * (2.0 * std::f64::consts::PI).sqrt(), "gaussian");
    }

    #[test]
    fn a_missed_peaks_hidden_bound_covers_it_and_no_more_than_the_trivial_bound() {
        // A Gaussian of width 1e-6 at z = 0.381966 lies between the
        // Chebyshev points of the element t ∈ [1.05, 1.85] (z ∈ [0.05,
        // 0.85]; the model's ray starts where it enters the box), so
        // the samples see nothing and the hidden bound is the element's
        // error. It must cover the true error (the missed ∫σ_t, whose
        // whole mass 1e-6·√(2π)·σ lies inside the element) and stay within
        // the trivial bound (σ_hi − σ_lo)·(b − a) that σ_t's bounds give
        // whatever the samples: a bound any larger is one the quadrature
        // could have had for free.
        let w = 1e-6;
        let m = model(
            SIGMA,
            Some(&format!(
                r#"pattern = "gaussian"
            width = {w}
            transform = [{{ translate = [0, 0, 0.3819660112501051] }}]"#
            )),
        );
        let q = Quadrature::new(&m, Settings::default());
        let (o, d) = (m.ray.origin, m.ray.direction);
        let (a, b) = (1.05, 1.85);
        let ch = Cheb::fit(a, b, |t| m.sigma_t(o + d * t));
        let hidden = q.flat_tau_bound(o, d, &ch);
        let (sl, sh) = m.sigma_t_bounds(o, d, a, b);
        for c in 0..3 {
            let missed = SIGMA[c] * w * (2.0 * std::f64::consts::PI).sqrt();
            let err = (ch.total[c] - missed).abs();
            assert!(
                ch.total[c] < 1e-3 * missed,
                "channel {c}: the samples saw the peak"
            );
            assert!(
                hidden[c] >= err,
                "channel {c}: hidden {:e} below the error {err:e}",
                hidden[c]
            );
            let trivial = (sh[c] - sl[c]) * (b - a);
            assert!(
                hidden[c] <= trivial * (1.0 + 1e-12),
                "channel {c}: hidden {:e} above the trivial bound {trivial:e}",
                hidden[c]
            );
        }
    }

    #[test]
    fn the_optical_depth_bound_covers_coordinate_rounding_far_from_the_origin() {
        // An exponential (height 1) around z = Z, crossed along z from
        // Z − 1 to Z + 1.5: far from the origin each lookup's point o + d·t
        // is rounded to ulp(Z), an error the rule's |K − G| estimate does
        // not see, so the bound's coordinate-noise term must. The truth is
        // exact for the parsed (f64) box: e^{Z − zmin} − e^{Z − zmax}, the
        // differences exact by Sterbenz. At Z ≈ 7.7e9 (the sky scene's
        // ray reaches 2e10) the rounding costs about 1e-8 of τ.
        let mut worst = 0.0f64;
        for z in [765432.1f64, 76543210.7, 7654321098.1] {
            let (zmin, zmax) = (z - 1.0, z + 1.5);
            let text = format!(
                r#"
            [ray]
            origin = [0, 0, {:?}]
            direction = [0, 0, 1]
            [container]
            shape = "box"
            min = [-2, -2, {zmin:?}]
            max = [2, 2, {zmax:?}]
            [[media]]
            absorption = [{}, {}, {}]
            [[media.density]]
            pattern = "exponential"
            axis = [0, 0, 1]
            height = 1
            transform = [{{ translate = [0, 0, {z:?}] }}]
            "#,
                z - 5.0,
                SIGMA[0],
                SIGMA[1],
                SIGMA[2]
            );
            let scene = crate::scene::format::parse_scene("<test>", &text, "t").unwrap();
            let m = Model::new(&scene, &Physics::default()).unwrap();
            let q = Quadrature::new(&m, Settings::default());
            let (o, d) = (m.ray.origin, m.ray.direction);
            let (t, e) = q.optical_depth(o, d, 0.0, m.depth, 1e-12);
            let integral = (-(zmin - z)).exp() - (-(zmax - z)).exp();
            for c in 0..3 {
                let exact = SIGMA[c] * integral;
                let err = (t[c] - exact).abs();
                assert!(
                    err <= e[c],
                    "Z {z} channel {c}: τ {:e} vs {exact:e}: error {err:e} above its bound {:e}",
                    t[c],
                    e[c]
                );
                worst = worst.max(err / exact);
            }
        }
        assert!(worst > 1e-9, "the rounding was not visible: {worst:e}");
    }

    /// A model from scene text (TOML).
    fn parsed(text: &str) -> Model {
        let scene = crate::scene::format::parse_scene("<test>", text, "t").unwrap();
        Model::new(&scene, &Physics::default()).unwrap()
    }

    /// The z-ray of `run`'s box, [-2, 2]² × [-1, 1.5], with `rest` (media,
    /// lights) after it.
    fn z_box(rest: &str) -> Model {
        parsed(&format!(
            r#"
            [ray]
            origin = [0, 0, -5]
            direction = [0, 0, 1]
            [container]
            shape = "box"
            min = [-2, -2, -1]
            max = [2, 2, 1.5]
            {rest}
            "#
        ))
    }

    /// Asserts that the view ray's partition holds a point within 1e-9 of
    /// the ray's crossing of each z in `zs`.
    fn assert_breaks_at(m: &Model, q: &Quadrature, zs: &[f64], what: &str) {
        let pts = q.partition(0.0, m.depth);
        let (o, d) = (m.ray.origin, m.ray.direction);
        for &z in zs {
            let t = (z - o.z) / d.z;
            assert!(
                pts.iter().any(|&p| (p - t).abs() <= 1e-9),
                "{what}: no breakpoint at z = {z} (t = {t}) in {pts:?}"
            );
        }
    }

    #[test]
    fn a_cylinder_lights_partition_holds_both_edges_of_its_soft_edge() {
        // A cylinder light along x at z = 0.5, radius 0.1, falloff 0.3,
        // crossed at right angles by the z-ray: its light is full inside
        // |z − 0.5| < 0.1, falls off to 0 at 0.3, and has kinks at all four
        // crossings. They are breakpoints, so that no element straddles a
        // kink (the rule would otherwise have to bisect onto it).
        let m = z_box(
            r#"
            [[media]]
            scattering = { type = 1, color = 1 }
            [[lights]]
            type = "cylinder"
            location = [-3, 0, 0.5]
            point_at = [0, 0, 0.5]
            radius = 0.1
            falloff = 0.3
            "#,
        );
        let q = Quadrature::new(&m, Settings::default());
        assert_breaks_at(&m, &q, &[0.2, 0.4, 0.6, 0.8], "cylinder");
    }

    #[test]
    fn a_point_lights_hints_bracket_its_closest_approach_on_both_sides() {
        // A point light 0.05 off the z-ray at z = 0.25: its 1/d² peak has
        // width h = 0.05 about the closest approach. The hints are tc and
        // tc ± h/4, ±h, ±4h: on both sides, so that each flank of the peak
        // starts with an element of its own scale.
        let m = z_box(
            r#"
            [[media]]
            scattering = { type = 1, color = 1 }
            [[lights]]
            type = "point"
            location = [0.05, 0, 0.25]
            "#,
        );
        let q = Quadrature::new(&m, Settings::default());
        let mut zs = vec![0.25];
        for k in [0.25, 1.0, 4.0] {
            for s in [-1.0, 1.0] {
                let z = 0.25 + s * k * 0.05;
                zs.push(z);
            }
        }
        assert_breaks_at(&m, &q, &zs, "point light");
    }

    #[test]
    fn a_sum_over_periods_bounds_the_rounding_of_every_period() {
        // Bands (frequency 0.5, period 2 along z) on z ∈ [Z, Z + 20], Z =
        // 1e5: ten whole periods, so the optical depth is one period's τ
        // times 10 (the periodic sum), and ∫ρ = 10 exactly (ρ averages 1/2
        // over a period). At Z = 1e5 each lookup's coordinates carry ulp(Z)
        // of rounding, which the sum repeats in every period; the bound
        // must carry each period's error too (n·e_P), not only the
        // rounding of the sum itself.
        let z0 = 1.0e5;
        let m = parsed(&format!(
            r#"
            [ray]
            origin = [0, 0, {:?}]
            direction = [0, 0, 1]
            [container]
            shape = "box"
            min = [-2, -2, {z0:?}]
            max = [2, 2, {:?}]
            [[media]]
            absorption = [{}, {}, {}]
            [[media.density]]
            pattern = "bands"
            axis = [0, 0, 1]
            frequency = 0.5
            "#,
            z0 - 5.0,
            z0 + 20.0,
            SIGMA[0],
            SIGMA[1],
            SIGMA[2]
        ));
        let q = Quadrature::new(&m, Settings::default());
        let (o, d) = (m.ray.origin, m.ray.direction);
        let dens = m.line_densities(o, d);
        let window = super::super::features::periodic_window(&dens, 0.0, m.depth, 4.0);
        assert!(window.is_some(), "no periodic window");
        let (t, e) = q.optical_depth(o, d, 0.0, m.depth, 1e-12);
        let mut worst = 0.0f64;
        for c in 0..3 {
            let exact = SIGMA[c] * 10.0;
            let err = (t[c] - exact).abs();
            assert!(
                err <= e[c],
                "channel {c}: τ {:e} vs {exact:e}: error {err:e} above its bound {:e}",
                t[c],
                e[c]
            );
            worst = worst.max(err / exact);
        }
        // The rounding is well above the sum's own (4ε of τ).
        assert!(
            worst > 64.0 * EPS,
            "the rounding was not visible: {worst:e}"
        );
    }

    #[test]
    fn past_an_optical_depth_of_800_leaves_are_taken_whole() {
        // σ_t = 3000·ρ with ρ a Gaussian of width 0.3 at z = −0.5: the
        // optical depth passes 800 on every channel before the peak, and
        // beyond it T < e^{−800} (0 in f64) so nothing past there can
        // change a value; the optical-depth pass then takes each piece of
        // the partition whole instead of refining it to the tolerance (a
        // saving: the Gaussian's tail past its last breakpoint is not
        // resolved to 1e-12 by one fit).
        let m = model(
            [3000.0; 3],
            Some(
                r#"pattern = "gaussian"
            width = 0.3
            transform = [{ translate = [0, 0, -0.5] }]"#,
            ),
        );
        let q = Quadrature::new(&m, Settings::default());
        let pts = q.partition(0.0, m.depth);
        let lv = q.tau_leaves(&pts, [0.0; 3]);
        let tol = 0.01 * Settings::default().rel_tol;
        let (mut dark, mut would_split) = (0, 0);
        for (i, ch) in lv.cheb.iter().enumerate() {
            let cum = lv.cum[i];
            if !cum.iter().all(|&c| c > 800.0) {
                continue;
            }
            dark += 1;
            let j = pts.partition_point(|&p| p < ch.a);
            assert!(
                pts[j] == ch.a && pts[j + 1] == ch.b,
                "leaf {i} [{}, {}] at τ {cum:?} is not a whole piece of {pts:?}",
                ch.a,
                ch.b
            );
            if (0..3).any(|c| ch.truncation[c] > (tol * cum[c]).max(ch.rounding[c])) {
                would_split += 1;
            }
        }
        assert!(dark >= 2, "{dark} dark leaves");
        assert!(would_split >= 1, "no dark leaf needed refining");
    }

    #[test]
    fn a_missed_peaks_radiance_bound_covers_it_and_no_more_than_the_trivial_bound() {
        // Emission 1 everywhere plus emission 1000 in a Gaussian of width
        // 1e-6 that lies between two Kronrod nodes of the element [0.15,
        // 2.35] (w = 2.2), no extinction: the 15 values are all 1, the rule
        // says ∫ = w with no error, and the hidden-feature bound takes
        // over. It must cover the missed mass 1000·1e-6·√(2π) and stay
        // within what S's bounds give whatever the samples, ∫S_hi − S_lo·w
        // (T = 1): a larger bound is one the quadrature had for free. (The
        // samples' floor 1 times w is part of that bound; the floor's
        // weight, not 1/w, is what keeps it under.)
        let (a, b) = (0.15, 2.35);
        let mut x = gk15_nodes(a, b);
        x.sort_by(f64::total_cmp);
        let peak_t = 0.5 * (x[7] + x[8]) + 0.0123 * (x[8] - x[7]);
        // The model's ray starts at the box (z = −1).
        let w_g = 1e-6;
        let m = z_box(&format!(
            r#"
            [[media]]
            emission = 1
            [[media]]
            emission = 1000
            [[media.density]]
            pattern = "gaussian"
            width = {w_g:?}
            transform = [{{ translate = [0, 0, {:?}] }}]
            "#,
            peak_t - 1.0
        ));
        let q = Quadrature::new(&m, Settings::default());
        let (o, d) = (m.ray.origin, m.ray.direction);
        assert!(
            ((o + d * peak_t).z - (peak_t - 1.0)).abs() < 1e-12,
            "the model's ray does not start at the box"
        );
        let pts = q.partition(0.0, m.depth);
        let lv = q.tau_leaves(&pts, [0.0; 3]);
        let mut scratch = Vec::new();
        let e = q.element(a, b, &lv, &mut scratch);
        assert!(e.flat, "no hidden bound: {:?}", e.gk);
        let w = b - a;
        let sb = m.source_bounds(a, b, true);
        for c in 0..3 {
            let exact = w + 1000.0 * w_g * (2.0 * std::f64::consts::PI).sqrt();
            assert!(
                (e.gk.value[c] - w).abs() <= 1e-12,
                "channel {c}: the nodes saw the peak: {:e}",
                e.gk.value[c]
            );
            let err = (e.gk.value[c] - exact).abs();
            assert!(
                e.gk.error[c] >= err,
                "channel {c}: bound {:e} below the error {err:e}",
                e.gk.error[c]
            );
            let trivial = sb.hi_integral[c] - sb.lo[c] * w;
            assert!(
                e.gk.error[c] <= trivial * (1.0 + 1e-12),
                "channel {c}: bound {:e} above the trivial bound {trivial:e}",
                e.gk.error[c]
            );
        }
    }

    #[test]
    fn elements_are_equal_exactly_when_their_priorities_compare_equal() {
        // The radiance pass's heap orders elements by priority; Eq must
        // agree with that order (Rust's contract for Ord).
        let el = |p: f64| Element {
            a: 0.0,
            b: 1.0,
            gk: gk15_combine(0.0, 1.0, &[[1.0; 3]; 15]),
            prop: [0.0; 3],
            priority: p,
            flat: false,
        };
        assert!(el(0.5) == el(0.5));
        assert!(el(0.5) != el(2.0));
        assert!(el(-1.0) != el(0.5));
        assert_eq!(el(0.5).cmp(&el(2.0)), std::cmp::Ordering::Less);
    }

    /// ∫₀^r frac(ρ) dρ for r ≥ 0: ⌊r⌋/2 + frac(r)²/2.
    fn frac_integral(r: f64) -> f64 {
        let f = r - r.floor();
        0.5 * r.floor() + 0.5 * f * f
    }

    /// z ∈ [0.5, 40.5] through two gradients along z of periods 1 and √2
    /// (absorption 0.3 and 0.2, two media) and a constant absorption 0.1:
    /// no common period, about 70 breakpoints.
    fn two_periods(sky: bool, emission: bool) -> Model {
        let s2 = std::f64::consts::SQRT_2;
        let container = if sky {
            "shape = \"atmosphere\"".to_string()
        } else {
            "shape = \"box\"\n            min = [-2, -2, 0.5]\n            max = [2, 2, 40.5]"
                .to_string()
        };
        let (e1, e2) = if emission { (1.0, 2.0) } else { (0.0, 0.0) };
        let (a1, a2, a0) = if emission {
            (0.0, 0.0, 0.0)
        } else {
            (0.3, 0.2, 0.1)
        };
        parsed(&format!(
            r#"
            [ray]
            origin = [0, 0, 0]
            direction = [0, 0, 1]
            [container]
            {container}
            [[media]]
            absorption = {a0:?}
            [[media]]
            absorption = {a1:?}
            emission = {e1:?}
            [[media.density]]
            pattern = "gradient"
            vector = [0, 0, 1]
            [[media]]
            absorption = {a2:?}
            emission = {e2:?}
            [[media.density]]
            pattern = "gradient"
            vector = [0, 0, 1]
            transform = [{{ scale = {s2:?} }}]
            "#
        ))
    }

    #[test]
    fn an_optical_depth_past_the_break_limit_is_bounded_honestly() {
        // Under a break limit of 10 the optical depth is integrated up to
        // the limit and the rest bounded by σ_t's bounds [0.1, 0.6]: τ
        // is the midpoint of what the rest allows, with half its width as
        // the error. The bound must cover the exact τ and be no more than
        // half the trivial width (σ_hi − σ_lo)·(b − a) of the whole line.
        let s2 = std::f64::consts::SQRT_2;
        let m = two_periods(false, false);
        let settings = Settings {
            break_limit: 10,
            ..Settings::default()
        };
        let q = Quadrature::new(&m, settings);
        let (o, d) = (m.ray.origin, m.ray.direction);
        let (a, b) = (0.0, m.depth);
        assert!((m.depth - 40.0).abs() < 1e-12, "depth {}", m.depth);
        let dens = m.line_densities(o, d);
        let count: f64 = dens.iter().map(|l| l.breaks(a, b, None)).sum();
        assert!(count > 10.0, "{count} breaks");
        let (t, e) = q.optical_depth(o, d, a, b, 1e-12);
        let (z0, z1) = (0.5, 40.5);
        let exact = 0.1 * 40.0
            + 0.3 * (frac_integral(z1) - frac_integral(z0))
            + 0.2 * s2 * (frac_integral(z1 / s2) - frac_integral(z0 / s2));
        let (sl, sh) = m.sigma_t_bounds(o, d, a, b);
        for c in 0..3 {
            let err = (t[c] - exact).abs();
            assert!(
                err <= e[c],
                "channel {c}: τ {} vs {exact}: error {err:e} above its bound {:e}",
                t[c],
                e[c]
            );
            let half = 0.5 * (sh[c] - sl[c]) * (b - a);
            assert!(
                e[c] <= half * (1.0 + 1e-9),
                "channel {c}: bound {:e} above half the trivial width {half:e}",
                e[c]
            );
            // Some of the line was integrated: the bound is below the
            // trivial one by a visible margin.
            assert!(e[c] < 0.95 * half, "channel {c}: {:e} of {half:e}", e[c]);
        }
    }

    #[test]
    fn a_sky_ray_is_summed_by_period_only_when_its_densities_share_one() {
        // Emission 1 in frac(z) and 2 in frac(z/√2) on a 2e10 sky ray, no
        // extinction: L = D/2 + 2·√2·∫₀^{D/√2} frac. The periods differ,
        // so there is no periodic far field: the ray is integrated to the
        // break limit and the rest bounded (a loose but honest bound). With
        // periods 1 and 1/2, whose common period is 1, it is summed by
        // period, to 1e-10.
        let s2 = std::f64::consts::SQRT_2;
        let m = two_periods(true, true);
        let dd = m.depth;
        let r = Quadrature::new(&m, Settings::default()).run();
        assert!(!r.note.contains("periodic"), "{}", r.note);
        let exact = frac_integral(dd) + 2.0 * s2 * frac_integral(dd / s2);
        for c in 0..3 {
            let err = (r.value[c] - exact).abs();
            assert!(
                err <= r.error[c] + 1e-9 * exact,
                "channel {c}: {:e} vs {exact:e}, error {err:e} above {:e}",
                r.value[c],
                r.error[c]
            );
        }
        // Periods 1 and 1/2 (gradient vectors of length 1 and 2): one
        // common period, 1, and L = D/2 + 2·D/2 = 3·D/2.
        let same = parsed(
            r#"
            [ray]
            origin = [0, 0, 0]
            direction = [0, 0, 1]
            [container]
            shape = "atmosphere"
            [[media]]
            emission = 1
            [[media.density]]
            pattern = "gradient"
            vector = [0, 0, 1]
            [[media]]
            emission = 2
            [[media.density]]
            pattern = "gradient"
            vector = [0, 0, 2]
            "#,
        );
        let r = Quadrature::new(&same, Settings::default()).run();
        assert!(r.note.contains("periodic"), "{}", r.note);
        let dd = same.depth;
        let exact = 3.0 * frac_integral(dd);
        for c in 0..3 {
            let err = (r.value[c] - exact).abs();
            assert!(
                err <= r.error[c] + 8.0 * EPS * exact && err <= 1e-9 * exact,
                "channel {c}: {:e} vs {exact:e}, error {err:e}, bound {:e}",
                r.value[c],
                r.error[c]
            );
        }
    }
}
