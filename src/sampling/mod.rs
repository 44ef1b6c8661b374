//! The sampling core: POV-Ray's media model and sampling methods 1, 2 and
//! 3, with behaviour profiles (docs/povray-media.md).
//!
//! An estimate is a pure function of (scene, method configuration, uniform
//! stream). The core does no I/O and knows nothing of experiments,
//! threads or reports.
//!
//! ```text
//! Scene + MethodConfig ──Plan::new──► Plan ──estimate(uniforms)──► Estimate
//! ```

pub mod chi2;
pub mod estimators;
pub mod intervals;
pub mod modern;
pub mod plan;
pub mod profile;
pub mod regular;
pub mod settings;
pub mod stoprule;
pub(crate) mod tracer;
pub use crate::uniform;

use crate::color::Channel;
use crate::scene::Scene;
use estimators::dispatch;
pub use estimators::{Method, Placement};
use plan::PlanT;
pub use plan::{SetupError, Work};
pub use profile::{PovVersion, ProfileId, SwitchError, Switches};
use serde::{Deserialize, Serialize};
pub use settings::{MediaSettings, Resolved};
use std::collections::BTreeMap;
use tracer::{Along, Buffers, IvState, Tracer};
pub use uniform::{PovStream, Seeded, Uniform};

/// A labelled method setting: a profile, the scene's `#version`, keyword
/// overrides for every medium, and switch overrides.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MethodConfig {
    pub profile: ProfileId,
    pub pov_version: PovVersion,
    /// Keyword values that override the profile defaults and the scene's
    /// per-medium keywords, for every medium.
    pub settings: MediaSettings,
    /// Switch overrides by name, applied over the profile's values.
    pub switches: BTreeMap<String, String>,
}

impl MethodConfig {
    /// The profile's default configuration, with no `#version`.
    pub fn new(profile: ProfileId) -> Self {
        MethodConfig {
            profile,
            ..Default::default()
        }
    }

    /// Sets a sampling keyword (builder style); panics on a bad value, so
    /// only for tests and examples with known-good values.
    pub fn with(mut self, key: &str, value: &str) -> Self {
        self.settings
            .set(key, value)
            .unwrap_or_else(|e| panic!("{e}"));
        self
    }

    /// Overrides a switch (builder style); panics on a bad value.
    pub fn with_switch(mut self, name: &str, value: &str) -> Self {
        self.profile
            .switches()
            .set(name, value)
            .unwrap_or_else(|e| panic!("{e}"));
        self.switches.insert(name.into(), value.into());
        self
    }

    /// A configuration from command-line parts: a profile name, a
    /// `#version` (or `none`), `key=value` keyword settings and
    /// `name=value` switch overrides. The message names what is wrong and
    /// what is allowed.
    pub fn from_parts(
        profile: &str,
        version: &str,
        sets: &[String],
        switches: &[String],
    ) -> Result<Self, String> {
        let mut cfg = MethodConfig::new(profile.parse()?);
        cfg.pov_version = version.parse()?;
        for s in sets {
            let (k, v) = s
                .split_once('=')
                .ok_or_else(|| format!("--set `{s}`: expected KEY=VALUE, e.g. samples=2,16"))?;
            cfg.settings
                .set(k.trim(), v.trim())
                .map_err(|e| e.to_string())?;
        }
        for s in switches {
            let (k, v) = s
                .split_once('=')
                .ok_or_else(|| format!("--switch `{s}`: expected NAME=VALUE, e.g. chi2=exact"))?;
            cfg.profile
                .switches()
                .set(k.trim(), v.trim())
                .map_err(|e| e.to_string())?;
            cfg.switches.insert(k.trim().into(), v.trim().into());
        }
        Ok(cfg)
    }

    /// The effective switches: the profile's, then the overrides.
    pub fn effective_switches(&self) -> Result<Switches, SwitchError> {
        let mut sw = self.profile.switches();
        for (k, v) in &self.switches {
            sw.set(k, v)?;
        }
        Ok(sw)
    }
}

/// The effective sampling defaults of `profile` for `version`, next to the
/// 3.6 documentation's, with each difference marked (docs/povray-media.md §7.3).
pub fn defaults_table(profile: ProfileId, version: PovVersion) -> String {
    let eff = profile.defaults(version);
    let doc = ProfileId::Doc36.defaults(version);
    let fmt_i = |v: Option<i64>| v.map_or("-".into(), |x| x.to_string());
    let fmt_f = |v: Option<f64>| v.map_or("-".into(), |x| format!("{x}"));
    let rows: [(&str, String, String); 9] = [
        ("intervals", fmt_i(eff.intervals), fmt_i(doc.intervals)),
        (
            "samples",
            format!("{},{}", fmt_i(eff.samples_min), fmt_i(eff.samples_max)),
            format!("{},{}", fmt_i(doc.samples_min), fmt_i(doc.samples_max)),
        ),
        ("method", fmt_i(eff.method), fmt_i(doc.method)),
        ("aa_level", fmt_i(eff.aa_level), fmt_i(doc.aa_level)),
        (
            "aa_threshold",
            fmt_f(eff.aa_threshold),
            fmt_f(doc.aa_threshold),
        ),
        ("jitter", fmt_f(eff.jitter), fmt_f(doc.jitter)),
        ("ratio", fmt_f(eff.ratio), fmt_f(doc.ratio)),
        ("confidence", fmt_f(eff.confidence), fmt_f(doc.confidence)),
        ("variance", fmt_f(eff.variance), fmt_f(doc.variance)),
    ];
    let mut out = format!(
        "defaults for {profile}, #version {version}\n{:<14}{:<14}{:<14}\n",
        "keyword", "effective", "3.6 docs"
    );
    for (k, e, d) in rows {
        let mark = if e != d { "  <- differs" } else { "" };
        out.push_str(&format!("{k:<14}{e:<14}{d:<14}{mark}\n"));
    }
    out
}

/// Work counters of one estimate.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Counters {
    /// Media intervals on the view ray.
    pub intervals: u32,
    /// Media samples on the view ray.
    pub samples: u64,
    /// Media samples on shadow rays.
    pub shadow_samples: u64,
    /// Density-function evaluations (view and shadow rays).
    pub density_evals: u64,
    /// Light evaluations at lit samples (light colour and falloff).
    pub light_evals: u64,
    /// Shadow rays whose media were integrated.
    pub shadow_evals: u64,
    /// Uniform numbers drawn.
    pub draws: u64,
    /// Stop events (intervals under a stop rule).
    pub stop_events: u32,
    /// Stop events that ended at the sample cap.
    pub capped: u32,
    /// 1 when the harness's sample budget cut refinement or extra samples
    /// short (see [`Plan::with_sample_budget`]).
    pub budget_hit: u32,
    /// Stop events whose variance Va was not finite (overflowed sums).
    pub va_nonfinite: u32,
}

impl Counters {
    /// All media samples, comparable to POV-Ray's "Media Samples".
    pub fn media_samples(&self) -> u64 {
        self.samples + self.shadow_samples
    }
}

/// What the stop rule decided for one interval of one estimate.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct StopEvent {
    /// Index of the interval in [`Plan::intervals`].
    pub interval: u32,
    /// Samples when sampling stopped.
    pub n: u32,
    /// Sampling stopped because the cap was reached.
    pub capped: bool,
    /// The interval's estimate te/n (the sample mean).
    pub mean: [f64; 3],
    /// The variance of the mean Va at the stop.
    pub va: [f64; 3],
}

/// One estimate of a scene's ray.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Estimate {
    /// Radiance the media add along the ray (POV-Ray's Te), per channel.
    pub radiance: [f64; 3],
    /// Transmittance exp(−Od) of the media, per channel.
    pub transmittance: [f64; 3],
    pub counters: Counters,
}

impl Estimate {
    /// True when every channel of radiance and transmittance is finite.
    pub fn is_finite(&self) -> bool {
        self.radiance
            .iter()
            .chain(&self.transmittance)
            .all(|v| v.is_finite())
    }
}

/// Reusable buffers for estimates; keeps the per-ray path free of
/// allocation. Stop events of the last estimate stay readable here.
#[derive(Clone, Debug, Default)]
pub struct Workspace {
    f32: Buffers<f32>,
    f64: Buffers<f64>,
    last_f32: bool,
}

impl Workspace {
    /// A fresh workspace.
    pub fn new() -> Self {
        Self::default()
    }

    /// Records the position (distance along the ray) of every view-ray
    /// sample of later estimates; see [`Workspace::positions`].
    pub fn record_positions(&mut self, on: bool) {
        self.f32.record = on;
        self.f64.record = on;
    }

    /// The view-ray sample positions of the last estimate, in draw order,
    /// when recording is on.
    pub fn positions(&self) -> &[f64] {
        if self.last_f32 {
            &self.f32.positions
        } else {
            &self.f64.positions
        }
    }

    /// The stop events of the last estimate.
    pub fn stop_events(&self) -> &[StopEvent] {
        if self.last_f32 {
            &self.f32.stop_events
        } else {
            &self.f64.stop_events
        }
    }
}

/// A compiled (scene, configuration): ready to estimate.
#[derive(Clone, Debug)]
pub enum Plan {
    /// Colour channels as 32-bit floats (`float32`).
    F32(PlanT<f32>),
    /// Colour channels as doubles.
    F64(PlanT<f64>),
}

macro_rules! with_plan {
    ($self:expr, $p:ident => $body:expr) => {
        match $self {
            Plan::F32($p) => $body,
            Plan::F64($p) => $body,
        }
    };
}

impl Plan {
    /// Compiles `scene` under `cfg`.
    pub fn new(scene: &Scene, cfg: &MethodConfig) -> Result<Plan, PlanError> {
        let sw = cfg.effective_switches()?;
        Ok(if sw.float32 {
            Plan::F32(PlanT::compile(scene, cfg, sw)?)
        } else {
            Plan::F64(PlanT::compile(scene, cfg, sw)?)
        })
    }

    /// One estimate with uniforms from `rng`, reusing `ws`.
    pub fn estimate<U: Uniform>(&self, rng: U, ws: &mut Workspace) -> Estimate {
        match self {
            Plan::F32(p) => {
                ws.last_f32 = true;
                run(p, rng, &mut ws.f32)
            }
            Plan::F64(p) => {
                ws.last_f32 = false;
                run(p, rng, &mut ws.f64)
            }
        }
    }

    /// One estimate and its stop events, allocating fresh buffers.
    pub fn estimate_once<U: Uniform>(&self, rng: U) -> (Estimate, Vec<StopEvent>) {
        let mut ws = Workspace::new();
        let e = self.estimate(rng, &mut ws);
        (e, ws.stop_events().to_vec())
    }

    /// The view ray's sampling intervals.
    pub fn intervals(&self) -> &[intervals::IntervalSpec] {
        with_plan!(self, p => &p.intervals)
    }

    /// The lit and unlit segments and the cone tests it took to find them.
    pub fn layout(&self) -> &intervals::LitLayout {
        with_plan!(self, p => &p.layout)
    }

    /// Which terms a ray evaluates.
    pub fn work(&self) -> Work {
        with_plan!(self, p => p.work)
    }

    /// The controlling medium's resolved settings.
    pub fn control(&self) -> &Resolved {
        with_plan!(self, p => &p.control)
    }

    /// Every medium's resolved settings.
    pub fn settings(&self) -> &[Resolved] {
        with_plan!(self, p => &p.settings)
    }

    /// The effective switches.
    pub fn switches(&self) -> &Switches {
        with_plan!(self, p => &p.sw)
    }

    /// The minimum aa_threshold method 3 uses.
    pub fn aa_threshold(&self) -> f64 {
        with_plan!(self, p => p.aa_threshold)
    }

    /// The stop rule's thresholds, when max samples exceed min samples
    /// (computed, and checked, whatever the method, as POV-Ray's parser
    /// does).
    pub fn stop_rule(&self) -> Option<&stoprule::StopRule> {
        with_plan!(self, p => p.stop.as_ref())
    }

    /// The stop rule when the estimator runs one (methods 1 and 2): the
    /// cells whose stop events the coverage measures score.
    pub fn active_stop_rule(&self) -> Option<&stoprule::StopRule> {
        self.stop_rule()
            .filter(|_| self.control().method.stop_rule())
    }

    /// True when a lit view-ray sample's value carries a shadow-ray
    /// estimate: some light with a shadow test reaches the ray's media,
    /// the media attenuate, and some density is not a plain colour, so the
    /// shadow ray's optical depth is itself sampled (§6.3). Exact moments
    /// of such samples would need the shadow estimate's distribution.
    pub fn shadow_estimated(&self) -> bool {
        with_plan!(self, p => p.work.light_loop
            && p.work.shadow_media
            && !p.all_plain
            && p.lights.iter().any(|l| !l.no_shadow_test))
    }

    /// Limits the view-ray samples of one estimate to about `budget`:
    /// once reached, method 3 stops refining and methods 1 and 2 stop
    /// taking extra samples, and the estimate's `budget_hit` is set. A
    /// harness guard for extreme settings (aa_level 20, samples 1,10000);
    /// off unless set. Fails when the minimum passes alone exceed it.
    pub fn with_sample_budget(mut self, budget: u64) -> Result<Plan, String> {
        let base = self.base_samples();
        if base > budget {
            return Err(format!(
                "the minimum passes alone take {base} samples per ray, more than the budget of {budget}"
            ));
        }
        with_plan!(&mut self, p => p.budget = Some(budget));
        Ok(self)
    }

    /// View-ray samples every estimate takes before any adaptive step.
    pub fn base_samples(&self) -> u64 {
        fn of<T>(p: &PlanT<T>) -> u64 {
            p.intervals
                .iter()
                .map(|iv| {
                    let c = Resolved {
                        samples_min: p.interval_min(iv.ds),
                        ..p.control
                    };
                    dispatch!(c.method, E => E::base_samples(&c, &p.sw))
                })
                .sum()
        }
        with_plan!(self, p => of(p))
    }

    /// The work the last estimate made with `ws` did: samples per
    /// interval and method-3 sub-intervals. Input to [`Plan::bare`].
    pub fn work_of_last(&self, ws: &Workspace) -> BareWork {
        fn of<T: Channel>(plan: &PlanT<T>, buf: &Buffers<T>) -> BareWork {
            BareWork {
                taken: buf.view.iter().map(|iv| iv.taken).collect(),
                subs: if plan.control.method.deferred() {
                    buf.view.iter().map(|iv| iv.samples as u64).sum()
                } else {
                    0
                },
            }
        }
        match self {
            Plan::F32(p) => of(p, &ws.f32),
            Plan::F64(p) => of(p, &ws.f64),
        }
    }

    /// The bare work of an estimate: the same number of samples in each
    /// interval, each with its draw, its density, source, light and shadow
    /// evaluations and its exp calls, called in a flat loop without the
    /// method's structure (no stop rule, no recursion, no interval
    /// bookkeeping beyond the running sums), plus the exp calls the method's
    /// combination makes. Its time is the denominator of the overhead ratio
    /// (`mediabench bench`, docs/performance.md). Returns a value that keeps the work
    /// from being optimised away.
    pub fn bare<U: Uniform>(&self, rng: U, ws: &mut Workspace, work: &BareWork) -> f64 {
        match self {
            Plan::F32(p) => bare(p, rng, &mut ws.f32, work),
            Plan::F64(p) => bare(p, rng, &mut ws.f64, work),
        }
    }

    /// For a whole-ray estimator (docs/radiance.md): whether it is
    /// unbiased on this scene (its transmittance estimators are unbiased,
    /// and delta tracking's collision estimator meets
    /// `modern::emission_unbiased`). `None` for POV-Ray's methods.
    pub fn unbiased(&self) -> Option<bool> {
        with_plan!(self, p => p.modern.as_ref().map(|m| m.unbiased))
    }

    /// The length of the media segment.
    pub fn depth(&self) -> f64 {
        with_plan!(self, p => p.depth)
    }

    /// True when POV-Ray's intersection tests do not see the container
    /// under `min_isect_depth` (docs/povray-media.md §2.1): the plan has
    /// no intervals and every estimate is radiance 0, transmittance 1,
    /// with no draw.
    pub fn unseen(&self) -> bool {
        with_plan!(self, p => p.unseen)
    }
}

/// Why a plan could not be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PlanError {
    #[error("{0}")]
    Switch(#[from] SwitchError),
    #[error("{0}")]
    Setup(#[from] SetupError),
}

/// Traces one ray: samples every interval with the configured method, then
/// combines the intervals (§6.1): Te += (te_i/n_i)·e^{−Od}, Od += od_i/n_i.
fn run<T: Channel, U: Uniform>(plan: &PlanT<T>, rng: U, buf: &mut Buffers<T>) -> Estimate {
    let mut ivs = std::mem::take(&mut buf.view);
    ivs.clear();
    if plan.unseen {
        // POV-Ray does not see the container (`min_isect_depth`): no
        // interior media on the ray, whatever the method.
        buf.view = ivs;
        buf.stop_events.clear();
        buf.positions.clear();
        buf.whole = None;
        return Estimate {
            radiance: [0.0; 3],
            transmittance: [1.0; 3],
            counters: Counters::default(),
        };
    }
    ivs.extend(
        plan.intervals
            .iter()
            .map(|s| IvState::new(s.lit, s.s0, s.ds)),
    );
    buf.stop_events.clear();
    buf.positions.clear();
    buf.whole = None;
    let mut t = Tracer {
        plan,
        rng,
        c: Counters::default(),
        buf,
    };
    t.c.intervals = ivs.len() as u32;
    dispatch!(plan.control.method, E => E::view(&mut t, &mut ivs));
    let counters = t.c;
    if let Some((radiance, transmittance)) = buf.whole.take() {
        buf.view = ivs;
        return Estimate {
            radiance,
            transmittance,
            counters,
        };
    }
    let (te, od) = if plan.sw.stable_numerics {
        combine_compensated(&ivs)
    } else {
        combine(&ivs)
    };
    buf.view = ivs;
    Estimate {
        radiance: te.to_array(),
        transmittance: od.exp_neg().to_array(),
        counters,
    }
}

use crate::color;

/// What one estimate did, for [`Plan::bare`].
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct BareWork {
    /// Samples taken in each interval.
    pub taken: Vec<u32>,
    /// Method-3 sub-intervals over all intervals.
    pub subs: u64,
}

/// See [`Plan::bare`].
fn bare<T: Channel, U: Uniform>(
    plan: &PlanT<T>,
    rng: U,
    buf: &mut Buffers<T>,
    work: &BareWork,
) -> f64 {
    let mut t = Tracer {
        plan,
        rng,
        c: Counters::default(),
        buf,
    };
    let method3 = plan.control.method.deferred();
    let mut acc = 0.0;
    for (spec, &n) in plan.intervals.iter().zip(&work.taken) {
        let mut iv = IvState::new(spec.lit, spec.s0, spec.ds);
        for _ in 0..n {
            let u = t.draw();
            // black_box keeps every channel's work: summing one channel
            // would let the compiler drop the other two once `sample` is
            // inlined here.
            let (c, od) = std::hint::black_box(t.sample(Along::View, &mut iv, u, method3));
            acc += c.0[0].to_f64() + od.0[0].to_f64();
        }
        std::hint::black_box(&iv);
    }
    // The exp calls of the combination: the estimator's per sub-interval
    // (method 3's attenuation, and self-attenuation after 3.7.0), and
    // exp(−Od) per interval and at the end.
    let per_sub = plan.control.method.exps_per_subinterval(&plan.sw);
    let exps = work.subs * per_sub + 3 * (work.taken.len() as u64 + 1);
    let mut x = acc * 1e-300;
    for _ in 0..exps {
        x = std::hint::black_box((-x).exp()) * 1e-300;
    }
    acc + x
}

/// POV-Ray's combination of intervals at channel precision.
fn combine<T: Channel>(ivs: &[IvState<T>]) -> (color::Rgb<T>, color::Rgb<T>) {
    let mut od = color::Rgb::<T>::ZERO;
    let mut te = color::Rgb::<T>::ZERO;
    for iv in ivs {
        let n = 1.0 / iv.samples as f64;
        te += iv.te.scale(n) * od.exp_neg();
        od += iv.od.scale(n);
    }
    (te, od)
}

/// The same combination with compensated (Neumaier) sums in double, so that
/// long chains of intervals lose nothing to rounding (`stable_numerics`).
fn combine_compensated<T: Channel>(ivs: &[IvState<T>]) -> (color::Rgb<T>, color::Rgb<T>) {
    use crate::sum::Sum;
    let mut od = [Sum::default(); 3];
    let mut te = [Sum::default(); 3];
    for iv in ivs {
        let n = iv.samples as f64;
        for c in 0..3 {
            te[c].add(iv.te.0[c].to_f64() / n * (-od[c].value()).exp());
            od[c].add(iv.od.0[c].to_f64() / n);
        }
    }
    (
        color::Rgb::from_f64(color::Rgb(te.map(|s| s.value()))),
        color::Rgb::from_f64(color::Rgb(od.map(|s| s.value()))),
    )
}
