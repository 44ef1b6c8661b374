//! What the whole-ray estimators share (docs/radiance.md): the majorant
//! of the view ray, the transmittance estimators they call through
//! `transmittance::Estimator`, the integrand f(t) = ε(t) + σ_s(t)·S(t) at
//! a point of the view ray with shadow-transmittance estimates, free
//! flights, and the distance samplers (equiangular, truncated free
//! flight) with their pdfs.
//!
//! Work a scene does not need is left out, and the counters show it: no
//! light term without scattering (`light_evals`, `shadow_evals` and
//! `shadow_samples` stay 0), no emission term without emission, and no
//! transmittance estimator where every density is a plain colour: σ_t is
//! then constant inside the container and T = e^{−σ_t·d} is exact (no
//! lookups are spent on transmittance; `density_evals` counts only the
//! view-ray points).
//!
//! Chromatic extinction is estimated per channel (one transmittance
//! estimate per channel on its own majorant); where every medium's
//! extinction and density colours are grey, one estimate serves all three.
//! Free flights of the tracking estimator use one majorant over the
//! channels (the largest μ̄ of each piece) with ratio weights per channel.

use super::plan::PlanT;
use super::profile::{PhaseMix, Switches};
use super::tracer::Tracer;
use super::uniform::Uniform;
use crate::color::Channel;
use crate::scene::geometry::{Ray, Vec3};
use crate::scene::light::{LightKind, LIGHT_EPSILON};
use crate::scene::majorant::{RayExtinction, Refine};
use crate::scene::Scene;
use crate::transmittance::{self, Budget, Estimator, Piece, Problem};
use std::sync::Arc;

/// Ratio weights below this (largest channel) enter Russian roulette:
/// they survive with probability |W|/`ROULETTE` and are divided by it, so
/// the estimate stays unbiased while a flight through a stiff medium
/// stops after a few collisions.
pub const ROULETTE: f64 = 0.05;

/// The uniform share of the emission estimator's defensive mixture
/// beside the light samplers (`Tracer::emission_flights`).
pub const DEFENSIVE: f64 = 0.25;

/// A transmittance estimator chosen by name from `transmittance::REGISTRY`.
#[derive(Clone)]
pub(crate) struct TChoice {
    pub name: &'static str,
    pub unbiased: bool,
    est: Arc<dyn Estimator>,
}

impl std::fmt::Debug for TChoice {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "TChoice({})", self.name)
    }
}

impl TChoice {
    fn named(name: &str) -> TChoice {
        let e = transmittance::entry(name)
            .or_else(|| transmittance::entry("ratio"))
            .expect("the registry has ratio tracking");
        TChoice {
            name: e.name,
            unbiased: e.unbiased,
            est: Arc::from((e.make)()),
        }
    }
}

/// What a whole-ray estimator precomputes for a (scene, configuration).
#[derive(Clone, Debug)]
pub(crate) struct ModernC {
    /// The scene, for the extinction along shadow rays.
    pub scene: Scene,
    /// The media segment of the view ray.
    pub ray: Ray,
    pub depth: f64,
    /// The view ray's majorant per channel.
    pub view_mu: [Vec<Piece>; 3],
    /// Its minorant per channel.
    pub view_lo: [Vec<Piece>; 3],
    /// The rate of free flights for tracking: the largest channel's μ̄,
    /// at least 1/depth (so that a medium without extinction is still
    /// visited: the null-collision estimator is unbiased for any rate > 0).
    pub flight: Vec<Piece>,
    /// The same per channel, for delta tracking's real collisions.
    pub flight_c: [Vec<Piece>; 3],
    /// Every density is a plain colour: σ_t is constant inside the
    /// container and transmittances are closed forms.
    pub constant: bool,
    /// σ_t when `constant`.
    pub sigma: [f64; 3],
    /// Extinction and densities are grey: one transmittance estimate
    /// serves every channel.
    pub grey: bool,
    pub view_t: TChoice,
    pub shadow_t: TChoice,
    /// The sample budget n (`samples` Min).
    pub n: u32,
    /// Density evaluations per σ_t lookup.
    pub lookup_densities: u64,
    /// The estimator is unbiased on this scene: its transmittance
    /// estimators are, and a collisions-only estimator meets
    /// [`emission_unbiased`].
    pub unbiased: bool,
}

/// True when every emitting medium also has extinction in each channel
/// it emits in, so that σ_t > 0 wherever ε ≠ 0 and an estimator scoring
/// only at real collisions loses nothing (scattering implies extinction,
/// so in-scattering is never lost).
pub fn emission_unbiased(scene: &Scene) -> bool {
    scene.media.iter().filter(|m| m.uses_emission()).all(|m| {
        let e = m.extinction().0;
        (0..3).all(|c| m.emission.0[c] == 0.0 || e[c] > 0.0)
    })
}

impl ModernC {
    pub fn new(
        scene: &Scene,
        ray: &Ray,
        depth: f64,
        n: u32,
        sw: &Switches,
        collisions_only: bool,
    ) -> ModernC {
        let ext = RayExtinction::new(scene, *ray);
        let maj = ext.majorant(0.0, depth, Refine::default());
        let per = |f: &dyn Fn(&crate::scene::majorant::Piece) -> f64| -> Vec<Piece> {
            maj.pieces
                .iter()
                .map(|p| Piece {
                    t0: p.t0,
                    t1: p.t1,
                    mu: f(p),
                })
                .collect()
        };
        let floor = if depth > 0.0 && depth.is_finite() {
            1.0 / depth
        } else {
            1.0
        };
        let view_mu = [0, 1, 2].map(|c| per(&|p| p.mu[c]));
        let view_lo = [0, 1, 2].map(|c| per(&|p| p.mu_lo[c].min(p.mu[c])));
        let flight = per(&|p| p.max_mu().max(floor));
        let flight_c = [0, 1, 2].map(|c| per(&|p| p.mu[c].max(floor)));
        let constant = scene.media.iter().all(|m| m.all_plain());
        let sigma = ext.sigma_t(0.5 * depth.min(1.0));
        let grey_rgb = |v: [f64; 3]| v[0] == v[1] && v[1] == v[2];
        let grey =
            scene.media.iter().filter(|m| m.uses_extinction()).all(|m| {
                grey_rgb(m.extinction().0) && m.densities.iter().all(|d| grey_rgb(d.color.0))
            });
        let lookup_densities = scene
            .media
            .iter()
            .filter(|m| m.uses_extinction())
            .map(|m| m.densities.iter().filter(|d| !d.is_plain()).count() as u64)
            .sum();
        let view_t = TChoice::named(sw.view_transmittance);
        let shadow_t = TChoice::named(sw.shadow_transmittance);
        let unbiased = (constant || (view_t.unbiased && shadow_t.unbiased))
            && (!collisions_only || emission_unbiased(scene));
        ModernC {
            unbiased,
            scene: scene.clone(),
            ray: *ray,
            depth,
            view_mu,
            view_lo,
            flight,
            flight_c,
            constant,
            sigma,
            grey,
            view_t,
            shadow_t,
            n: n.max(1),
            lookup_densities,
        }
    }
}

/// Counts the draws a transmittance estimator takes from the tracer's
/// stream.
struct Counted<'a, U: Uniform> {
    u: &'a mut U,
    n: u64,
}

impl<U: Uniform> Uniform for Counted<'_, U> {
    #[inline(always)]
    fn next(&mut self) -> f64 {
        self.n += 1;
        self.u.next()
    }
}

/// The medium's coefficients at a point of the view ray.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Coeffs {
    pub p: Vec3,
    pub sigma_t: [f64; 3],
    pub emission: [f64; 3],
    pub scattering: [f64; 3],
}

/// The running view-ray transmittance T̂(0, t) of a chain of points in
/// increasing t: the product of independent estimates on consecutive
/// segments, each unbiased, so that T̂(0, t) is unbiased at every point.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Chain {
    pub t: f64,
    pub w: [f64; 3],
}

impl Chain {
    pub fn new() -> Chain {
        Chain {
            t: 0.0,
            w: [1.0; 3],
        }
    }

    /// True when every channel's weight is 0 (nothing beyond adds).
    pub fn dead(&self) -> bool {
        self.w.iter().all(|&w| w == 0.0)
    }
}

/// `a ⊙ b`.
#[inline]
pub(crate) fn mul(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] * b[0], a[1] * b[1], a[2] * b[2]]
}

/// `a + s·b`.
#[inline]
pub(crate) fn add_scaled(a: &mut [f64; 3], s: f64, b: [f64; 3]) {
    for c in 0..3 {
        a[c] += s * b[c];
    }
}

impl<T: Channel, U: Uniform> Tracer<'_, T, U> {
    /// The precomputed data of a whole-ray estimator.
    pub(crate) fn modern(&self) -> &ModernC {
        self.plan
            .modern
            .as_deref()
            .expect("a whole-ray estimator's plan has its data")
    }

    /// True once the view ray has taken the experiment's sample budget
    /// (`max_samples_per_ray`): a whole-ray estimator asks before every
    /// view-ray point and stops there, and the estimate records
    /// `budget_hit` (the estimate is then truncated, and biased).
    #[inline]
    pub(crate) fn capped(&mut self) -> bool {
        self.over_budget()
    }

    /// One uniform, counted, at full precision.
    #[inline]
    pub(crate) fn xi(&mut self) -> f64 {
        self.c.draws += 1;
        self.rng.next()
    }

    /// The coefficients at distance `d` of the view ray: one view-ray
    /// sample (counted in `samples`; its densities in `density_evals`).
    pub(crate) fn coeffs(&mut self, d: f64) -> Coeffs {
        let plan: &PlanT<T> = self.plan;
        self.c.samples += 1;
        if self.buf.record {
            self.buf.positions.push(d);
        }
        let p = plan.ray.at(d);
        let weighted = plan.sw.phase_mix == PhaseMix::Weighted;
        if weighted {
            self.buf.sc_per_medium.clear();
            self.buf
                .sc_per_medium
                .resize(plan.media.len(), crate::color::Rgb::ZERO);
        }
        let mut k = Coeffs {
            p,
            ..Default::default()
        };
        for &m in &plan.view_media {
            let rho = self.density(m, p);
            let med = &plan.media[m];
            for c in 0..3 {
                k.sigma_t[c] += (rho.0[c] * med.extinction.0[c]).to_f64();
            }
            if med.uses_emission && plan.work.emission {
                for c in 0..3 {
                    k.emission[c] += (rho.0[c] * med.emission.0[c]).to_f64();
                }
            }
            if med.uses_scattering {
                let s = rho * med.scattering;
                for c in 0..3 {
                    k.scattering[c] += s.0[c].to_f64();
                }
                if weighted {
                    self.buf.sc_per_medium[m] = s;
                }
            }
        }
        k
    }

    /// f(t) = ε + σ_s·Σ_l k_l·I_l·T̂_l at the point of `k`, `d` along the
    /// view ray: every light whose window contains `d`.
    pub(crate) fn source(&mut self, k: &Coeffs, d: f64) -> [f64; 3] {
        let mut f = k.emission;
        if self.plan.work.light_loop {
            for wi in 0..self.plan.windows.len() {
                let w = self.plan.windows[wi];
                if d >= w.s0 && d <= w.s1 {
                    let g = self.light_term(w.light, k);
                    add_scaled(&mut f, 1.0, g);
                }
            }
        }
        f
    }

    /// σ_s·k(θ)·I_l·T̂_l for light `li` at the point of `k`: one light
    /// evaluation, and a shadow ray where media lie between.
    pub(crate) fn light_term(&mut self, li: usize, k: &Coeffs) -> [f64; 3] {
        let plan: &PlanT<T> = self.plan;
        let light = &plan.lights[li];
        self.c.light_evals += 1;
        let lr = light.prepared.ray_from(k.p);
        let att = light.prepared.attenuation(k.p, &lr);
        let mut col = [0.0; 3];
        for (c, v) in col.iter_mut().enumerate() {
            *v = light.color.0[c].to_f64() * att;
        }
        if col.iter().all(|&v| v == 0.0) {
            return [0.0; 3];
        }
        if !light.no_shadow_test {
            if let Some(depth) = self.shadow_depth(k.p, &lr, light) {
                self.c.shadow_evals += 1;
                let ray = Ray {
                    origin: k.p,
                    direction: lr.direction,
                };
                let tr = self.shadow_estimate(ray, depth);
                col = mul(col, tr);
            }
        }
        let alpha = lr.direction.dot(plan.ray.direction);
        if plan.sw.phase_mix == PhaseMix::Weighted {
            let mut g = [0.0; 3];
            for (m, med) in plan.media.iter().enumerate() {
                if med.uses_scattering {
                    let s = self.buf.sc_per_medium[m];
                    let km = med.phase.k(alpha);
                    for c in 0..3 {
                        g[c] += s.0[c].to_f64() * km * col[c];
                    }
                }
            }
            g
        } else {
            let kk = if plan.all_isotropic {
                plan.media.len() as f64 / plan.phase_divisor
            } else {
                plan.media.iter().map(|m| m.phase.k(alpha)).sum::<f64>() / plan.phase_divisor
            };
            let mut g = mul(k.scattering, col);
            for v in g.iter_mut() {
                *v *= kk;
            }
            g
        }
    }

    /// T̂ along a shadow ray of length `depth`: the closed form in a
    /// constant medium, else the configured estimator per channel on a
    /// one-piece majorant from the patterns' bounds (its lookups counted
    /// in `shadow_samples`).
    fn shadow_estimate(&mut self, ray: Ray, depth: f64) -> [f64; 3] {
        let plan: &PlanT<T> = self.plan;
        let m = plan.modern.as_deref().expect("whole-ray plan");
        if m.constant {
            return m.sigma.map(|s| (-s * depth).exp());
        }
        let ext = RayExtinction::new(&m.scene, ray);
        let (lo, hi) = ext.bounds(0.0, depth);
        let mut out = [1.0; 3];
        let channels = if m.grey { 1 } else { 3 };
        for c in 0..channels {
            if hi[c] <= 0.0 {
                continue;
            }
            let sigma = |s: f64| ext.sigma_t(s)[c];
            let maj = Piece::constant(0.0, depth, hi[c]);
            let min = Piece::constant(0.0, depth, lo[c].min(hi[c]));
            let p = Problem {
                a: 0.0,
                b: depth,
                sigma: &sigma,
                majorant: &maj,
                minorant: &min,
            };
            let (v, lookups) = self.run_estimator(&m.shadow_t, &p);
            self.c.shadow_samples += lookups;
            out[c] = v;
        }
        if m.grey {
            out = [out[0]; 3];
        }
        out
    }

    /// One estimate of `p` by `e`: its value and lookups (counted in
    /// `density_evals`; a budget hit sets `budget_hit`).
    fn run_estimator(&mut self, e: &TChoice, p: &Problem) -> (f64, u64) {
        let mut u = Counted {
            u: &mut self.rng,
            n: 0,
        };
        let r = e.est.estimate(p, &mut u, Budget::default());
        self.c.draws += u.n;
        let per = self.modern().lookup_densities;
        self.c.density_evals += r.lookups * per;
        if r.budget_hit {
            self.c.budget_hit = 1;
        }
        (r.value, r.lookups)
    }

    /// Moves `chain` to `to` (≥ chain.t), multiplying in an estimate of
    /// T(chain.t, to) per channel along the view ray.
    pub(crate) fn advance(&mut self, ext: &RayExtinction<'_>, chain: &mut Chain, to: f64) {
        if to <= chain.t {
            return;
        }
        let from = chain.t;
        chain.t = to;
        if chain.dead() {
            return;
        }
        let plan: &PlanT<T> = self.plan;
        let m = plan.modern.as_deref().expect("whole-ray plan");
        if m.constant {
            for c in 0..3 {
                chain.w[c] *= (-m.sigma[c] * (to - from)).exp();
            }
            return;
        }
        let channels = if m.grey { 1 } else { 3 };
        let mut v = [1.0; 3];
        for (c, vc) in v.iter_mut().enumerate().take(channels) {
            if transmittance::depth(&m.view_mu[c], from, to) <= 0.0 {
                continue;
            }
            let sigma = |s: f64| ext.sigma_t(s)[c];
            let p = Problem {
                a: from,
                b: to,
                sigma: &sigma,
                majorant: &m.view_mu[c],
                minorant: &m.view_lo[c],
            };
            *vc = self.run_estimator(&m.view_t, &p).0;
        }
        if m.grey {
            v = [v[0]; 3];
        }
        for (wc, vc) in chain.w.iter_mut().zip(v.iter()) {
            *wc *= vc;
        }
    }

    /// Stratified ray marching of f over the whole ray (docs/radiance.md):
    /// points at the flight rate's optical depths s_j = (j + ξ_j)·τ̃/n,
    /// τ̃ = ∫₀ᴸ μ̃, so that on a constant majorant t_j = (j + ξ_j)·L/n; each
    /// scores (τ̃/(n·μ̃(t_j)))·T̂(0, t_j)·f(t_j). With `lights` false, only
    /// ε. Returns (the estimate, T̂(0, L)).
    pub(crate) fn marching(
        &mut self,
        ext: &RayExtinction<'_>,
        lights: bool,
    ) -> ([f64; 3], [f64; 3]) {
        let plan: &PlanT<T> = self.plan;
        let m = plan.modern.as_deref().expect("whole-ray plan");
        let (depth, n) = (m.depth, m.n);
        let tau = transmittance::depth(&m.flight, 0.0, depth);
        let mut chain = Chain::new();
        let mut l = [0.0; 3];
        let mut cur = (0, 0.0);
        for j in 0..n {
            let s = (j as f64 + self.xi()) * tau / n as f64;
            let Some((x, mu)) = at_depth(&m.flight, &mut cur, s) else {
                continue;
            };
            self.advance(ext, &mut chain, x);
            if chain.dead() || self.capped() {
                break;
            }
            let k = self.coeffs(x);
            let f = if lights {
                self.source(&k, x)
            } else {
                k.emission
            };
            add_scaled(&mut l, tau / (n as f64 * mu), mul(chain.w, f));
        }
        self.advance(ext, &mut chain, depth);
        (l, chain.w)
    }

    /// The emission estimator beside the light samplers (docs/radiance.md):
    /// n points stratified in a defensive mixture on [0, L] of the
    /// truncated free-flight distribution of the flight rate (weight
    /// 1 − [`DEFENSIVE`]) and the uniform one (weight [`DEFENSIVE`]):
    /// u_j = (j + ξ_j)/n, below 1 − DEFENSIVE mapped through the free
    /// flight's inverse cdf, above it uniformly; each point scores
    /// T̂(0, t_j)·ε(t_j)/(n·q(t_j)) with q the mixture's pdf. The free
    /// flights follow the attenuation where the medium is thick; the
    /// uniform part keeps q > 0 everywhere, where the flight rate (the
    /// largest channel's majorant) would leave a thinner channel's
    /// emission beyond its reach (chroma1e6: the free-flight pdf
    /// underflows to 0 past optical depth ~745 of the densest channel,
    /// and its draws never pass ~37). Returns (emission part, T̂(0, L));
    /// without emission, only T̂(0, L).
    pub(crate) fn emission_flights(&mut self, ext: &RayExtinction<'_>) -> ([f64; 3], [f64; 3]) {
        let plan: &PlanT<T> = self.plan;
        let m = plan.modern.as_deref().expect("whole-ray plan");
        let (depth, n) = (m.depth, m.n);
        let mut chain = Chain::new();
        let mut l = [0.0; 3];
        if plan.work.emission {
            let ff = FreeFlight::new(&m.flight, 0.0, depth);
            let split = 1.0 - DEFENSIVE;
            let mut pts: Vec<f64> = (0..n)
                .map(|j| {
                    let u = (j as f64 + self.xi()) / n as f64;
                    if u < split {
                        ff.sample(u / split)
                    } else {
                        (((u - split) / DEFENSIVE) * depth).min(depth)
                    }
                })
                .collect();
            pts.sort_by(f64::total_cmp);
            for x in pts {
                self.advance(ext, &mut chain, x);
                if chain.dead() || self.capped() {
                    break;
                }
                let q = split * ff.pdf(x) + DEFENSIVE / depth;
                if !(q > 0.0 && q.is_finite()) {
                    continue;
                }
                let k = self.coeffs(x);
                add_scaled(&mut l, 1.0 / (n as f64 * q), mul(chain.w, k.emission));
            }
        }
        self.advance(ext, &mut chain, depth);
        (l, chain.w)
    }

    /// Records the whole ray's estimate.
    pub(crate) fn finish(&mut self, radiance: [f64; 3], transmittance: [f64; 3]) {
        self.buf.whole = Some((radiance, transmittance));
    }
}

/// The view ray's extinction, for the transmittance estimators' lookups.
pub(crate) fn view_extinction(m: &ModernC) -> RayExtinction<'_> {
    RayExtinction::new(&m.scene, m.ray)
}

/// A free flight from `t` at the piecewise-constant rate of `pieces`
/// (starting the search at piece `*idx`): the next tentative collision
/// before `b`, with the rate there, or `None` past `b`. `e` is an Exp(1)
/// optical depth.
pub fn flight(pieces: &[Piece], idx: &mut usize, t: f64, b: f64, mut e: f64) -> Option<(f64, f64)> {
    while *idx < pieces.len() {
        let p = pieces[*idx];
        let lo = t.max(p.t0);
        let hi = p.t1.min(b);
        if hi > lo && p.mu > 0.0 {
            let room = p.mu * (hi - lo);
            if e < room {
                let x = lo + e / p.mu;
                return Some((x.min(hi), p.mu));
            }
            e -= room;
        }
        if p.t1 >= b {
            return None;
        }
        *idx += 1;
    }
    None
}

/// The point at optical depth `s` of the piecewise-constant rate
/// `pieces` from their start, with the rate there; `None` past their end.
/// `cur` carries the piece and the depth before it between calls with
/// increasing `s` (start at `(0, 0.0)`).
pub fn at_depth(pieces: &[Piece], cur: &mut (usize, f64), s: f64) -> Option<(f64, f64)> {
    while cur.0 < pieces.len() {
        let p = pieces[cur.0];
        let room = p.mu * (p.t1 - p.t0);
        if p.mu > 0.0 && s < cur.1 + room {
            let x = p.t0 + (s - cur.1) / p.mu;
            return Some((x.clamp(p.t0, p.t1), p.mu));
        }
        cur.1 += room;
        cur.0 += 1;
    }
    None
}

/// How a light's in-scattering is sampled over its window.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Distance {
    /// Equiangular: Δ the ray parameter of the light's foot point, `d2`
    /// the squared distance of the light from the ray (plus fade_distance²
    /// for `fade_power 2`).
    Equiangular { delta: f64, d2: f64 },
    /// Uniform over the window: lights without a distance fall-off
    /// (no fade, other fade powers) and cylinder lights.
    Uniform,
}

impl Distance {
    /// The sampler matching a light's fall-off along the view ray `ray`.
    pub fn for_light(light: &crate::scene::light::Light, ray: &Ray) -> Distance {
        if matches!(light.kind, LightKind::Cylinder { .. }) {
            return Distance::Uniform;
        }
        let fade2 = light.fade_power == 2.0 && light.fade_distance.abs() > LIGHT_EPSILON;
        if !(light.inverse_square || fade2) {
            return Distance::Uniform;
        }
        let v = light.location - ray.origin;
        let delta = v.dot(ray.direction);
        let foot = ray.at(delta);
        let mut d2 = (light.location - foot).dot(light.location - foot);
        if !light.inverse_square {
            d2 += light.fade_distance * light.fade_distance;
        }
        if d2 > 0.0 && d2.is_finite() && delta.is_finite() {
            Distance::Equiangular { delta, d2 }
        } else {
            Distance::Uniform
        }
    }

    /// The point for uniform `u` on [a, b] (monotone in u).
    pub fn sample(&self, a: f64, b: f64, u: f64) -> f64 {
        match *self {
            Distance::Uniform => a + u * (b - a),
            Distance::Equiangular { delta, d2 } => {
                let d = d2.sqrt();
                let ta = (a - delta).atan2(d);
                let tb = (b - delta).atan2(d);
                let t = delta + d * (ta + u * (tb - ta)).tan();
                t.clamp(a, b)
            }
        }
    }

    /// The pdf of [`Distance::sample`] at t ∈ [a, b].
    pub fn pdf(&self, a: f64, b: f64, t: f64) -> f64 {
        match *self {
            Distance::Uniform => 1.0 / (b - a),
            Distance::Equiangular { delta, d2 } => {
                let d = d2.sqrt();
                let ta = (a - delta).atan2(d);
                let tb = (b - delta).atan2(d);
                let x = t - delta;
                d / ((tb - ta) * (d2 + x * x))
            }
        }
    }
}

/// The free-flight distance sampler truncated to [a, b]: density
/// μ̄(t)·e^{−τ̄(a,t)}/(1 − e^{−τ̄(a,b)}) for the piecewise-constant rate
/// `pieces`; uniform where τ̄(a, b) is 0 or not finite.
#[derive(Clone, Copy, Debug)]
pub struct FreeFlight<'p> {
    pub pieces: &'p [Piece],
    pub a: f64,
    pub b: f64,
    /// 1 − e^{−τ̄(a,b)}.
    norm: f64,
}

impl<'p> FreeFlight<'p> {
    pub fn new(pieces: &'p [Piece], a: f64, b: f64) -> Self {
        let tau = transmittance::depth(pieces, a, b);
        let norm = if tau.is_finite() {
            -(-tau).exp_m1()
        } else {
            1.0
        };
        FreeFlight { pieces, a, b, norm }
    }

    fn uniform(&self) -> bool {
        !(self.norm > 0.0 && self.norm.is_finite())
    }

    /// The point for uniform `u` (monotone in u).
    pub fn sample(&self, u: f64) -> f64 {
        if self.uniform() {
            return self.a + u * (self.b - self.a);
        }
        let mut s = -(-u * self.norm).ln_1p();
        for p in self.pieces {
            let lo = p.t0.max(self.a);
            let hi = p.t1.min(self.b);
            if hi <= lo || p.mu <= 0.0 {
                continue;
            }
            let room = p.mu * (hi - lo);
            if s < room {
                return (lo + s / p.mu).min(hi);
            }
            s -= room;
        }
        self.b
    }

    /// The density of [`FreeFlight::sample`] at t ∈ [a, b].
    pub fn pdf(&self, t: f64) -> f64 {
        if self.uniform() {
            return 1.0 / (self.b - self.a);
        }
        let mut tau = 0.0;
        for p in self.pieces {
            let lo = p.t0.max(self.a);
            let hi = p.t1.min(self.b);
            if hi <= lo {
                continue;
            }
            if t < hi || p.t1 >= self.b {
                return p.mu * (-(tau + p.mu * (t - lo).max(0.0))).exp() / self.norm;
            }
            tau += p.mu * (hi - lo);
        }
        0.0
    }
}

/// The balance heuristic's weights of the equiangular and the distance
/// technique at a point with pdfs `pe` and `pd` (one sample of each).
pub fn balance(pe: f64, pd: f64) -> (f64, f64) {
    let s = pe + pd;
    if s > 0.0 && s.is_finite() {
        (pe / s, pd / s)
    } else if pe.is_infinite() && !pd.is_infinite() {
        (1.0, 0.0)
    } else if pd.is_infinite() && !pe.is_infinite() {
        (0.0, 1.0)
    } else {
        (0.5, 0.5)
    }
}

/// The light windows of a plan clipped to the media segment, as
/// (light index, a, b) with b > a.
pub(crate) fn windows<T: Channel>(plan: &PlanT<T>) -> impl Iterator<Item = (usize, f64, f64)> + '_ {
    plan.windows.iter().filter_map(|w| {
        let a = w.s0.max(0.0);
        let b = w.s1.min(plan.depth);
        (b > a).then_some((w.light, a, b))
    })
}
