//! Compiling a scene and a method configuration into a plan: the work one
//! ray needs, decided once.
//!
//! The plan resolves every medium's sampling keywords (profile defaults by
//! `#version`, then the scene's per-medium keywords, then the
//! configuration's overrides), validates them with POV-Ray's messages,
//! picks the controlling medium (docs/povray-media.md §2.1), builds the lit
//! segments and sampling intervals (§2.2, §2.3), the stop-rule thresholds
//! (§1.4), and decides which terms the scene needs at all (no light loop
//! without scattering, no shadow media without extinction, no emission
//! term without emission).

use super::chi2::Chi2DomainError;
use super::intervals::{
    lit_segments, sampling_intervals, IntervalSpec, LightRole, LightWindow, LitLayout,
    SplitSettings, TooFewIntervals,
};
use super::profile::{PhaseMix, Switches};
use super::settings::{ParamError, Resolved};
use super::stoprule::StopRule;
use super::MethodConfig;
use crate::color::{Channel, Rgb};
use crate::scene::density::Density;
use crate::scene::geometry::{Container, Ray};
use crate::scene::light::PreparedLight;
use crate::scene::medium::Phase;
use crate::scene::{Scene, SegmentError};

/// Why a configuration cannot run on a scene.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SetupError {
    /// A sampling keyword POV-Ray's parser rejects (POV-Ray's message).
    #[error("{}: {error}", error.keyword())]
    Param { medium: usize, error: ParamError },
    /// The documented "Too few sampling intervals." error.
    #[error("{0}")]
    TooFewIntervals(#[from] TooFewIntervals),
    /// The ray has no media segment.
    #[error("{0}")]
    Segment(#[from] SegmentError),
    /// The scene has no media.
    #[error("the scene has no media")]
    NoMedia,
    /// The stop-rule thresholds could not be computed.
    #[error("{0}")]
    Chi2(#[from] Chi2DomainError),
}

/// A density at channel precision.
#[derive(Clone, Debug)]
pub(crate) struct DensityC<T> {
    pub density: Density,
    pub color: Rgb<T>,
    pub plain: bool,
    /// The density has no transformation.
    pub identity: bool,
}

/// A medium at channel precision.
#[derive(Clone, Debug)]
pub(crate) struct MediumC<T> {
    pub extinction: Rgb<T>,
    pub emission: Rgb<T>,
    pub scattering: Rgb<T>,
    pub phase: Phase,
    pub densities: Vec<DensityC<T>>,
    pub uses_emission: bool,
    pub uses_scattering: bool,
    pub uses_extinction: bool,
}

/// A light at channel precision.
#[derive(Clone, Debug)]
pub(crate) struct LightC<T> {
    pub prepared: PreparedLight,
    pub color: Rgb<T>,
    /// Scatters without a shadow test (a shadowless light under
    /// `shadowless_scatter`).
    pub no_shadow_test: bool,
    pub media_attenuation: bool,
}

/// Which terms a ray of this plan evaluates. Counters in every estimate
/// show that the terms left out cost nothing.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct Work {
    /// Some medium emits: the emission term is summed.
    pub emission: bool,
    /// Some medium scatters and some light reaches the ray: lit samples
    /// evaluate lights.
    pub light_loop: bool,
    /// Some medium absorbs or scatters: shadow rays integrate extinction.
    pub shadow_media: bool,
    /// Spot or cylinder lights were intersected with the ray to find lit
    /// segments.
    pub lit_intervals: bool,
}

/// The compiled plan of one (scene, configuration) at channel precision.
#[derive(Clone, Debug)]
pub struct PlanT<T> {
    pub(crate) ray: Ray,
    pub(crate) depth: f64,
    pub(crate) container: Container,
    pub(crate) media: Vec<MediumC<T>>,
    /// Indices of media that contribute to view-ray samples.
    pub(crate) view_media: Vec<usize>,
    /// Indices of media with extinction (shadow-ray samples).
    pub(crate) shadow_media: Vec<usize>,
    pub(crate) lights: Vec<LightC<T>>,
    pub(crate) windows: Vec<LightWindow>,
    pub(crate) intervals: Vec<IntervalSpec>,
    pub(crate) control: Resolved,
    pub(crate) aa_threshold: f64,
    pub(crate) stop: Option<StopRule>,
    pub(crate) sw: Switches,
    pub(crate) work: Work,
    /// The controlling medium has no density (POV-Ray's `is_constant`).
    pub(crate) is_constant: bool,
    /// Every density of every medium is a plain colour: shadow rays take
    /// one sample per interval.
    pub(crate) all_plain: bool,
    pub(crate) phase_divisor: f64,
    pub(crate) all_isotropic: bool,
    pub(crate) layout: LitLayout,
    pub(crate) settings: Vec<Resolved>,
    /// The harness's sample budget per estimate, if any.
    pub(crate) budget: Option<u64>,
    /// What a whole-ray estimator needs (majorants, transmittance
    /// estimators); `None` for POV-Ray's methods.
    pub(crate) modern: Option<Box<super::modern::ModernC>>,
    /// POV-Ray's intersection tests do not see the container
    /// (`min_isect_depth`): the plan has no intervals, and every estimate
    /// is radiance 0, transmittance 1, without a draw.
    pub(crate) unseen: bool,
}

impl<T> PlanT<T> {
    /// The minimum samples of an interval of length `ds`: the controlling
    /// medium's Min, or under `samples_length = L` (P6 of
    /// docs/proposals.md) min(Min, max(1, ⌈Min·ds/L⌉)).
    #[inline]
    pub(crate) fn interval_min(&self, ds: f64) -> u32 {
        let min = self.control.samples_min;
        match self.sw.samples_length {
            None => min,
            Some(l) => {
                let n = (min as f64 * ds / l).ceil();
                if n >= min as f64 {
                    min
                } else if n >= 1.0 {
                    n as u32
                } else {
                    1
                }
            }
        }
    }
}

/// Resolves the settings of every medium of `scene` under `cfg`.
pub fn resolve_settings(scene: &Scene, cfg: &MethodConfig) -> Result<Vec<Resolved>, SetupError> {
    let defaults = cfg.profile.defaults(cfg.pov_version);
    let range = cfg.profile.confidence_range();
    scene
        .media
        .iter()
        .enumerate()
        .map(|(i, m)| {
            let s = cfg.settings.or(m.settings.or(defaults));
            let r = Resolved::validate(&s, range)
                .map_err(|error| SetupError::Param { medium: i, error })?;
            // POV-Ray's parser refuses the whole-ray estimators, with its
            // own message (`ProfileId::check_method`).
            let value = r.method.number() as i64;
            cfg.profile
                .check_method(value)
                .map_err(|_| SetupError::Param {
                    medium: i,
                    error: super::settings::ParamError::Method { value },
                })?;
            Ok(r)
        })
        .collect()
}

impl<T: Channel> PlanT<T> {
    /// Compiles `scene` under `cfg` with switches `sw`.
    pub(crate) fn compile(
        scene: &Scene,
        cfg: &MethodConfig,
        sw: Switches,
    ) -> Result<Self, SetupError> {
        if scene.media.is_empty() {
            return Err(SetupError::NoMedia);
        }
        let settings = resolve_settings(scene, cfg)?;
        let segment = scene.segment(sw.sky_depth)?;

        // The controlling medium: the first with the strictly largest
        // intervals. aa_threshold is the minimum over all media (3.6: over
        // the first media list only).
        let mut ctrl = 0;
        for (i, s) in settings.iter().enumerate() {
            if s.intervals > settings[ctrl].intervals {
                ctrl = i;
            }
        }
        let first_list = scene.media[0].list;
        let aa_threshold = scene
            .media
            .iter()
            .zip(&settings)
            .filter(|(m, _)| !sw.aa_threshold_first_chain || m.list == first_list)
            .map(|(_, s)| s.aa_threshold)
            .fold(f64::INFINITY, f64::min);
        let control = settings[ctrl];

        let media: Vec<MediumC<T>> = scene
            .media
            .iter()
            .map(|m| MediumC {
                extinction: Rgb::<T>::from_f64(m.absorption)
                    + Rgb::<T>::from_f64(m.scattering).scale(m.extinction_factor),
                emission: Rgb::from_f64(m.emission),
                scattering: Rgb::from_f64(m.scattering),
                phase: m.phase,
                densities: m
                    .densities
                    .iter()
                    .map(|d| DensityC {
                        density: d.clone(),
                        color: Rgb::from_f64(d.color),
                        plain: d.is_plain(),
                        identity: d.inverse.is_identity(),
                    })
                    .collect(),
                uses_emission: m.uses_emission(),
                uses_scattering: m.uses_scattering(),
                uses_extinction: m.uses_extinction(),
            })
            .collect();
        let uses_scattering = media.iter().any(|m| m.uses_scattering);
        let uses_extinction = media.iter().any(|m| m.uses_extinction);
        let uses_emission = media.iter().any(|m| m.uses_emission);
        let view_media = (0..media.len())
            .filter(|&i| {
                let m = &media[i];
                m.uses_emission || m.uses_scattering || !m.extinction.is_zero()
            })
            .collect();
        let shadow_media = (0..media.len())
            .filter(|&i| !media[i].extinction.is_zero())
            .collect();

        // Lights that take part in media: media_interaction on, and not
        // shadowless unless shadowless lights scatter (POV-Ray turns a
        // shadowless light into a fill light, which media never see).
        let mut lights = Vec::new();
        for l in &scene.lights {
            if !l.media_interaction || (l.shadowless && !sw.shadowless_scatter) {
                continue;
            }
            lights.push(LightC {
                prepared: PreparedLight::new(l.clone()),
                color: Rgb::from_f64(l.color),
                no_shadow_test: l.shadowless,
                media_attenuation: l.media_attenuation,
            });
        }
        let roles: Vec<LightRole<'_>> = lights
            .iter()
            .enumerate()
            .map(|(index, l)| LightRole {
                light: &l.prepared,
                index,
            })
            .collect();
        // Under `min_isect_depth`, a container whose entry or exit POV-Ray's
        // intersection tests do not take leaves the ray without interior
        // media: no lit segments, no intervals, nothing to evaluate (§2.1).
        let unseen = sw
            .min_isect_depth
            .is_some_and(|m| !scene.povray_sees(&segment, m));
        let layout = if unseen {
            LitLayout::default()
        } else {
            lit_segments(&segment.ray, segment.depth, &roles, &sw)
        };
        let mut intervals = Vec::new();
        if !unseen {
            sampling_intervals(
                &layout.segments,
                segment.depth,
                SplitSettings {
                    intervals: control.intervals,
                    ratio: control.ratio,
                    is_constant: scene.media[ctrl].is_constant(),
                },
                &sw,
                &mut intervals,
            )?;
        }

        let stop = if control.samples_max > control.samples_min {
            Some(StopRule::new(
                control.samples_max,
                control.confidence,
                control.variance,
                &sw,
            )?)
        } else {
            None
        };
        let lists = {
            let mut l: Vec<u32> = scene.media.iter().map(|m| m.list).collect();
            l.sort_unstable();
            l.dedup();
            l.len()
        };
        let phase_divisor = match sw.phase_mix {
            PhaseMix::Average | PhaseMix::Weighted => media.len() as f64,
            PhaseMix::PerList => lists as f64,
        };
        let work = if unseen {
            Work::default()
        } else {
            Work {
                emission: uses_emission,
                light_loop: uses_scattering && !layout.windows.is_empty(),
                shadow_media: uses_extinction,
                lit_intervals: layout.cone_tests > 0,
            }
        };
        let modern = if control.method.whole_ray() {
            Some(Box::new(super::modern::ModernC::new(
                scene,
                &segment.ray,
                segment.depth,
                control.samples_min,
                &sw,
                control.method.collisions_only(),
            )))
        } else {
            None
        };
        Ok(PlanT {
            unseen,
            modern,
            ray: segment.ray,
            depth: segment.depth,
            container: scene.container.clone(),
            all_isotropic: media.iter().all(|m| m.phase.is_isotropic()),
            view_media,
            shadow_media,
            windows: layout.windows.clone(),
            lights,
            intervals,
            control,
            aa_threshold,
            stop,
            sw,
            work,
            is_constant: scene.media[ctrl].is_constant(),
            all_plain: scene.media.iter().all(|m| m.all_plain()),
            phase_divisor,
            layout,
            settings,
            media,
            budget: None,
        })
    }
}
