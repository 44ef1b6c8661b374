//! One media sample, the lights it sees, and shadow rays
//! (docs/povray-media.md §3.1, §6.2, §6.3).
//!
//! A sample at fraction u of an interval evaluates every medium's density,
//! sums extinction, emission and scattering, adds k(θ)·σ_s·L for each light
//! whose window contains it (lit intervals only), and returns the source
//! term C with the optical depth σ_t·ds. Methods 1 and 2 attenuate C from
//! the interval start with the local σ_t: C = ds·e^{−σ_t·u·ds}·S; method 3
//! attenuates later and returns C = ds·S.
//!
//! A shadow ray integrates extinction only, through the same interval and
//! sampling machinery, with POV-Ray's shortcuts: one interval for constant
//! media, one sample per interval when every density is a plain colour, and
//! no extra variance samples.

use super::estimators::{dispatch, ViewEstimator};
use super::intervals::{add_guards, IntervalSpec, SMALL_TOLERANCE};
use super::plan::{LightC, PlanT};
use super::uniform::{to_15bit_inclusive, Uniform};
use super::{Counters, StopEvent};
use crate::color::{Channel, Rgb};
use crate::scene::geometry::{Container, Ray, Vec3, SHADOW_TOLERANCE};
use crate::scene::light::{LightRay, LIGHT_EPSILON};

/// The running sums of one interval (POV-Ray's `MediaInterval`).
#[derive(Clone, Copy, Debug)]
pub(crate) struct IvState<T> {
    pub lit: bool,
    pub s0: f64,
    pub ds: f64,
    pub samples: u32,
    /// Samples actually taken in this interval (method 3 reuses `samples`
    /// for its sub-interval count).
    pub taken: u32,
    pub od: Rgb<T>,
    pub te: Rgb<T>,
    pub te2: Rgb<T>,
    /// Welford's running mean and sum of squared deviations of the sample
    /// values, in double (kept only under `stable_numerics`).
    pub mean: [f64; 3],
    pub m2: [f64; 3],
}

impl<T: Channel> IvState<T> {
    pub fn new(lit: bool, s0: f64, ds: f64) -> Self {
        IvState {
            lit,
            s0,
            ds,
            samples: 0,
            taken: 0,
            od: Rgb::ZERO,
            te: Rgb::ZERO,
            te2: Rgb::ZERO,
            mean: [0.0; 3],
            m2: [0.0; 3],
        }
    }
}

/// Which ray a sample lies on.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Along {
    /// The view ray: full source term, lights, stop rule.
    View,
    /// A shadow ray from a sample toward a light: extinction only.
    Shadow(Ray),
}

/// Reusable buffers, so a ray allocates nothing once warmed up.
#[derive(Clone, Debug, Default)]
pub(crate) struct Buffers<T> {
    pub view: Vec<IvState<T>>,
    pub shadow: Vec<IvState<T>>,
    pub shadow_specs: Vec<IntervalSpec>,
    pub stop_events: Vec<StopEvent>,
    pub sc_per_medium: Vec<Rgb<T>>,
    /// When set, the distance along the ray of every view-ray sample is
    /// recorded in `positions` (tests and `show --trace`).
    pub record: bool,
    pub positions: Vec<f64>,
    /// Set by an estimator of the whole ray (`WHOLE_RAY`): its radiance
    /// and transmittance, which replace the combination of intervals.
    pub whole: Option<([f64; 3], [f64; 3])>,
}

/// Traces one ray of a plan with one uniform stream.
pub(crate) struct Tracer<'a, T: Channel, U: Uniform> {
    pub plan: &'a PlanT<T>,
    pub rng: U,
    pub c: Counters,
    pub buf: &'a mut Buffers<T>,
}

impl<'a, T: Channel, U: Uniform> Tracer<'a, T, U> {
    /// One uniform draw, on POV-Ray 3.6's 15-bit grid when `uniform15`.
    #[inline(always)]
    pub fn draw(&mut self) -> f64 {
        self.c.draws += 1;
        let u = self.rng.next();
        if self.plan.sw.uniform15 {
            to_15bit_inclusive(u)
        } else {
            u
        }
    }

    /// The density colour of medium `m` at `p`: the product of its density
    /// functions, 1 without any.
    #[inline]
    pub(crate) fn density(&mut self, m: usize, p: Vec3) -> Rgb<T> {
        let med = &self.plan.media[m];
        let mut c = Rgb::<T>::ONE;
        for d in &med.densities {
            self.c.density_evals += 1;
            let lc = if d.plain {
                d.color
            } else {
                let q = if d.identity {
                    p
                } else {
                    d.density.inverse.apply(p)
                };
                d.color.scale(d.density.pattern.value(q))
            };
            c *= lc;
        }
        c
    }

    /// One media sample at fraction `u` of `iv` (§3.1). Returns the source
    /// term C and the sample's optical depth σ_t·ds. Method-3 samples are
    /// not accumulated into the interval's sums.
    #[inline(always)]
    pub fn sample(
        &mut self,
        along: Along,
        iv: &mut IvState<T>,
        u: f64,
        method3: bool,
    ) -> (Rgb<T>, Rgb<T>) {
        let plan = self.plan;
        let ray = match along {
            Along::View => {
                self.c.samples += 1;
                plan.ray
            }
            Along::Shadow(r) => {
                self.c.shadow_samples += 1;
                r
            }
        };
        let d0 = u * iv.ds;
        let d1 = iv.s0 + d0;
        if self.buf.record && matches!(along, Along::View) {
            self.buf.positions.push(d1);
        }
        let p = ray.at(d1);
        let mut ext = Rgb::<T>::ZERO;
        let mut em = Rgb::<T>::ZERO;
        let mut sc = Rgb::<T>::ZERO;
        match along {
            Along::Shadow(_) => {
                for &m in &plan.shadow_media {
                    let rho = self.density(m, p);
                    ext += rho * plan.media[m].extinction;
                }
            }
            Along::View => {
                let weighted = plan.sw.phase_mix == super::profile::PhaseMix::Weighted;
                if weighted {
                    self.buf.sc_per_medium.clear();
                    self.buf.sc_per_medium.resize(plan.media.len(), Rgb::ZERO);
                }
                for &m in &plan.view_media {
                    let rho = self.density(m, p);
                    let med = &plan.media[m];
                    ext += rho * med.extinction;
                    if med.uses_emission {
                        em += rho * med.emission;
                    }
                    if med.uses_scattering {
                        let s = rho * med.scattering;
                        sc += s;
                        if weighted {
                            self.buf.sc_per_medium[m] = s;
                        }
                    }
                }
            }
        }
        let od = ext.scale(iv.ds);
        if !method3 {
            iv.od += od;
        }
        if matches!(along, Along::View) && iv.lit && plan.work.light_loop {
            self.lights(p, d1, sc, &mut em);
        }
        let c = if method3 {
            em.scale(iv.ds)
        } else {
            em * (-ext).scale(d0).exp().scale(iv.ds)
        };
        iv.samples += 1;
        iv.taken += 1;
        if !method3 {
            iv.te += c;
            iv.te2 += c * c;
            if plan.sw.stable_numerics {
                let k = iv.samples as f64;
                for ch in 0..3 {
                    let x = c.0[ch].to_f64();
                    let d = x - iv.mean[ch];
                    iv.mean[ch] += d / k;
                    iv.m2[ch] += d * (x - iv.mean[ch]);
                }
            }
        }
        (c, od)
    }

    /// Adds k(θ)·σ_s·L for every light whose window contains `d1`, in
    /// light order. A light whose unshadowed colour is below 1e-10 in every
    /// channel casts no shadow ray (POV-Ray's `TestShadow`).
    fn lights(&mut self, p: Vec3, d1: f64, sc: Rgb<T>, em: &mut Rgb<T>) {
        let plan = self.plan;
        for w in &plan.windows {
            if !(d1 >= w.s0 && d1 <= w.s1) {
                continue;
            }
            let light = &plan.lights[w.light];
            self.c.light_evals += 1;
            let lr = light.prepared.ray_from(p);
            let att = light.prepared.attenuation(p, &lr);
            let mut col = light.color.scale(att);
            if col.all_abs_below(LIGHT_EPSILON) {
                continue;
            }
            if !light.no_shadow_test {
                if let Some(tr) = self.shadow_transmittance(p, &lr, light) {
                    col *= tr;
                }
                if col.all_abs_below(LIGHT_EPSILON) {
                    continue;
                }
            }
            if plan.sw.phase_mix == super::profile::PhaseMix::Weighted {
                for (m, med) in plan.media.iter().enumerate() {
                    let s = self.buf.sc_per_medium[m];
                    if med.uses_scattering {
                        let k = med.phase.k(lr.direction.dot(plan.ray.direction));
                        *em += s.scale(k) * col;
                    }
                }
            } else {
                let k = self.phase_k(lr.direction);
                *em += sc.scale(k) * col;
            }
        }
    }

    /// Σ_m k_m(α) over all media, divided by the profile's divisor (§6.2).
    #[inline]
    fn phase_k(&self, light_dir: Vec3) -> f64 {
        let plan = self.plan;
        if plan.all_isotropic {
            return plan.media.len() as f64 / plan.phase_divisor;
        }
        let alpha = light_dir.dot(plan.ray.direction);
        let mut k = 0.0;
        for m in &plan.media {
            k += m.phase.k(alpha);
        }
        k / plan.phase_divisor
    }

    /// The transmittance of the container's media between `p` and where
    /// the shadow ray leaves them, or `None` when no media lie on the way
    /// (the light is inside the container, the surface is within 1e-3, the
    /// media have no extinction, or atmospheric media without
    /// `media_attenuation`).
    fn shadow_transmittance(
        &mut self,
        p: Vec3,
        lr: &LightRay,
        light: &LightC<T>,
    ) -> Option<Rgb<T>> {
        let depth = self.shadow_depth(p, lr, light)?;
        self.c.shadow_evals += 1;
        let ray = Ray {
            origin: p,
            direction: lr.direction,
        };
        Some(self.shadow_media(ray, depth))
    }

    /// The length of media a shadow ray from `p` toward `light` crosses,
    /// or `None` when it crosses none (see `shadow_transmittance`).
    pub(crate) fn shadow_depth(&self, p: Vec3, lr: &LightRay, light: &LightC<T>) -> Option<f64> {
        let plan = self.plan;
        if !plan.work.shadow_media {
            return None;
        }
        match plan.container {
            Container::Atmosphere { .. } => {
                if light.media_attenuation && lr.distance > SHADOW_TOLERANCE {
                    Some(lr.distance)
                } else {
                    None
                }
            }
            _ => {
                let t = plan.container.exit_distance(p, lr.direction)?;
                // SMALL_TOLERANCE and SHADOW_TOLERANCE are both 1e-3.
                if t > SMALL_TOLERANCE.max(SHADOW_TOLERANCE) && t < lr.distance - SHADOW_TOLERANCE {
                    Some(t)
                } else {
                    None
                }
            }
        }
    }

    /// exp(−τ) along a shadow ray of length `depth` (§2.1): one unlit
    /// segment, split as the view ray's would be, sampled without extra
    /// variance samples.
    fn shadow_media(&mut self, ray: Ray, depth: f64) -> Rgb<T> {
        let plan = self.plan;
        let mut specs = std::mem::take(&mut self.buf.shadow_specs);
        specs.clear();
        if plan.is_constant && plan.sw.constant_shortcut {
            specs.push(IntervalSpec {
                lit: false,
                s0: 0.0,
                s1: depth,
                ds: depth,
            });
        } else {
            let n = plan.control.intervals as usize;
            let delta = depth / n as f64;
            for i in 0..n {
                specs.push(IntervalSpec {
                    lit: false,
                    s0: delta * i as f64,
                    s1: delta * (i + 1) as f64,
                    ds: delta,
                });
            }
            add_guards(depth, &mut specs);
        }
        let mut ivs = std::mem::take(&mut self.buf.shadow);
        ivs.clear();
        ivs.extend(specs.iter().map(|s| IvState::new(false, s.s0, s.ds)));
        self.buf.shadow_specs = specs;
        let along = Along::Shadow(ray);
        dispatch!(plan.control.method, E => E::shadow(self, along, &mut ivs));
        let mut od = Rgb::<T>::ZERO;
        for iv in ivs.iter() {
            od += iv.od.scale(1.0 / iv.samples as f64);
        }
        self.buf.shadow = ivs;
        od.exp_neg()
    }

    /// The position of minimum sample `j` of `min` under estimator `E`,
    /// drawing one uniform (§3.2, §4).
    #[inline(always)]
    pub fn regular_position<E: ViewEstimator>(&mut self, j: u32, min: u32) -> f64 {
        let r = self.draw();
        E::position(j, min, r, &self.plan.control, &self.plan.sw)
    }

    /// True (and recorded) once the view ray has used the sample budget.
    #[inline]
    pub fn over_budget(&mut self) -> bool {
        match self.plan.budget {
            Some(b) if self.c.samples >= b => {
                self.c.budget_hit = 1;
                true
            }
            _ => false,
        }
    }

    /// Records a stop event.
    pub fn stop_event(&mut self, ev: StopEvent) {
        self.c.stop_events += 1;
        if ev.capped {
            self.c.capped += 1;
        }
        if ev.va.iter().any(|v| !v.is_finite()) {
            self.c.va_nonfinite += 1;
        }
        self.buf.stop_events.push(ev);
    }
}
