//! Behaviour profiles: which POV-Ray (or which reading of its
//! documentation) the sampler behaves as.
//!
//! A profile gives defaults by `#version` (docs/povray-media.md §1.2, §7.3) and
//! one value for every named switch. Each switch is one deviation that the
//! spec names; experiments can override switches one at a time. The switch
//! table in docs/switches.md is generated from [`SWITCHES`] (see
//! `mediabench list switches`), so the code and the table cannot drift.
//!
//! Switches come in two kinds. **Physics** switches change the radiative
//! model itself, so they change the reference value (the truth). Estimator
//! switches change only how the integral is estimated; the truth is the same
//! under every value.

use super::chi2::Chi2Routine;
use super::settings::{ConfidenceRange, MediaSettings};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// The five behaviour profiles.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize,
)]
pub enum ProfileId {
    /// What the POV-Ray 3.6 documentation says (§2.6.2.2 of its docs).
    #[serde(rename = "doc-3.6")]
    Doc36,
    /// What POV-Ray 3.6.1's code does.
    #[serde(rename = "pov-3.6.1")]
    Pov361,
    /// What POV-Ray 3.7.0.x's code does (Debian's 3.7.0.10 binary).
    #[serde(rename = "pov-3.7.0")]
    Pov370,
    /// What POV-Ray 3.7.1 and 3.8's code does.
    #[default]
    #[serde(rename = "pov-3.8")]
    Pov38,
    /// POV-Ray 3.8's model with its estimator defects corrected.
    #[serde(rename = "corrected")]
    Corrected,
}

impl ProfileId {
    /// Every profile, in table order.
    pub const ALL: [ProfileId; 5] = [
        ProfileId::Doc36,
        ProfileId::Pov361,
        ProfileId::Pov370,
        ProfileId::Pov38,
        ProfileId::Corrected,
    ];

    /// The profile's name as users type it.
    pub fn name(self) -> &'static str {
        match self {
            ProfileId::Doc36 => "doc-3.6",
            ProfileId::Pov361 => "pov-3.6.1",
            ProfileId::Pov370 => "pov-3.7.0",
            ProfileId::Pov38 => "pov-3.8",
            ProfileId::Corrected => "corrected",
        }
    }

    /// One line on what the profile is.
    pub fn description(self) -> &'static str {
        match self {
            ProfileId::Doc36 => {
                "what the POV-Ray 3.6 documentation says; pov-3.6.1 where it is silent"
            }
            ProfileId::Pov361 => "what POV-Ray 3.6.1's code does",
            ProfileId::Pov370 => {
                "what POV-Ray 3.7.0.x's code does (Debian's 3.7.0.10); replays its renders"
            }
            ProfileId::Pov38 => {
                "what POV-Ray 3.7.1 and 3.8's code does; replays 3.8.0-beta.2 renders"
            }
            ProfileId::Corrected => "POV-Ray 3.8's model with the estimator defects corrected",
        }
    }

    /// The profile's switch values.
    pub fn switches(self) -> Switches {
        let pov38 = Switches {
            chi2: Chi2Routine::Pov,
            max_plus_one: true,
            stop_min_n: 1,
            stop_test: StopTest::AbsAll,
            stop_rule: StopRuleForm::Pov,
            jitter: JitterForm::Forward,
            method3: Method3Variant::V371,
            method3_adapt_min: 1,
            uniform15: false,
            float32: true,
            lit_flag_all: false,
            constant_shortcut: true,
            lit_interval_bug: false,
            too_few_intervals_error: false,
            aa_threshold_first_chain: false,
            ratio_weight: RatioWeight::PerSegment,
            stable_numerics: false,
            method3_clamp: false,
            method3_recompute: false,
            samples_length: None,
            method3_per_sample: false,
            shadowless_scatter: false,
            phase_mix: PhaseMix::Average,
            sky_depth: SKY_DEPTH_37,
            min_isect_depth: Some(MIN_ISECT_DEPTH),
            view_transmittance: "ratio",
            shadow_transmittance: "ratio",
        };
        let pov361 = Switches {
            stop_test: StopTest::SignedAny,
            method3: Method3Variant::V35,
            uniform15: true,
            float32: false,
            lit_flag_all: true,
            constant_shortcut: false,
            lit_interval_bug: true,
            aa_threshold_first_chain: true,
            phase_mix: PhaseMix::PerList,
            sky_depth: SKY_DEPTH_36,
            min_isect_depth: Some(0.0),
            ..pov38
        };
        match self {
            ProfileId::Pov38 => pov38,
            ProfileId::Pov370 => Switches {
                stop_test: StopTest::SignedAny,
                method3: Method3Variant::V35,
                ..pov38
            },
            ProfileId::Pov361 => pov361,
            ProfileId::Doc36 => Switches {
                method3_adapt_min: 3,
                lit_interval_bug: false,
                too_few_intervals_error: true,
                min_isect_depth: None,
                ..pov361
            },
            ProfileId::Corrected => Switches {
                chi2: Chi2Routine::Exact,
                max_plus_one: false,
                stop_min_n: 10,
                stop_rule: StopRuleForm::Ucb,
                jitter: JitterForm::Centred,
                method3: Method3Variant::Shared,
                float32: false,
                stable_numerics: true,
                min_isect_depth: None,
                ..pov38
            },
        }
    }

    /// True for the profiles that reproduce POV-Ray (its code or its
    /// documentation): every profile but `corrected`.
    pub fn is_povray(self) -> bool {
        self != ProfileId::Corrected
    }

    /// Checks that `method` runs under this profile. POV-Ray's parser
    /// takes methods 1, 2 and 3 only ("Sample method choices are 1, 2, or
    /// 3."), so a POV-Ray profile refuses the whole-ray estimators
    /// (methods 4 to 8, docs/radiance.md), which run only under the
    /// corrected profile. Numbers outside the registry are the settings'
    /// own error.
    pub fn check_method(self, method: i64) -> Result<(), String> {
        match super::estimators::Method::from_number(method) {
            Some(m) if m.whole_ray() && self.is_povray() => Err(format!(
                "method {method} ({}) is a whole-ray estimator that POV-Ray does not have \
                 (POV-Ray: \"Sample method choices are 1, 2, or 3.\"); methods 4 to 8 run \
                 only under the corrected profile, not under {}",
                m.name(),
                self.name()
            )),
            _ => Ok(()),
        }
    }

    /// The range of `confidence` the profile's parser accepts.
    pub fn confidence_range(self) -> ConfidenceRange {
        match self {
            ProfileId::Doc36 | ProfileId::Pov361 => ConfidenceRange::Open,
            _ => ConfidenceRange::ZeroAllowed,
        }
    }

    /// The defaults of every sampling keyword for a scene with this
    /// `#version` (§1.2). doc-3.6 ignores the version: its documentation
    /// gives one set of defaults.
    pub fn defaults(self, version: PovVersion) -> MediaSettings {
        let common = MediaSettings {
            jitter: Some(0.0),
            aa_threshold: Some(0.1),
            ratio: Some(0.9),
            confidence: Some(0.9),
            variance: Some(1.0 / 128.0),
            ..Default::default()
        };
        if self == ProfileId::Doc36 {
            return MediaSettings {
                intervals: Some(10),
                samples_min: Some(1),
                samples_max: Some(1),
                method: Some(3),
                aa_level: Some(4),
                ..common
            };
        }
        let ctor = MediaSettings {
            intervals: Some(10),
            samples_min: Some(1),
            samples_max: Some(1),
            method: Some(1),
            aa_level: Some(3),
            ..common
        };
        if version.applies_35_override() {
            MediaSettings {
                intervals: Some(1),
                samples_min: Some(10),
                samples_max: Some(10),
                method: Some(3),
                ..ctor
            }
        } else {
            ctor
        }
    }
}

impl fmt::Display for ProfileId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for ProfileId {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        ProfileId::ALL
            .into_iter()
            .find(|p| p.name() == s)
            .ok_or_else(|| {
                format!(
                    "unknown profile `{s}` (allowed: {})",
                    ProfileId::ALL.map(|p| p.name()).join(", ")
                )
            })
    }
}

/// The POV-Ray `#version` a scene declares, or none.
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub enum PovVersion {
    /// `#version` given, e.g. 3.1, 3.5 or 3.7.
    Declared(f64),
    /// No `#version`: 3.7 and 3.8 assume 3.62, 3.6 its own version; either
    /// way the ≥ 3.5 defaults apply.
    #[default]
    None,
}

impl PovVersion {
    /// True when the parser's 3.5 override (intervals 1, samples 10,10,
    /// method 3) applies to a `media{}` without a media identifier.
    pub fn applies_35_override(self) -> bool {
        match self {
            PovVersion::Declared(v) => v >= 3.5 - 1e-9,
            PovVersion::None => true,
        }
    }
}

impl fmt::Display for PovVersion {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PovVersion::Declared(v) => write!(f, "{v}"),
            PovVersion::None => f.write_str("none"),
        }
    }
}

impl FromStr for PovVersion {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        if s == "none" {
            return Ok(PovVersion::None);
        }
        match s.parse::<f64>() {
            Ok(v) if (1.0..=4.0).contains(&v) => Ok(PovVersion::Declared(v)),
            _ => Err(format!(
                "unknown POV-Ray version `{s}` (allowed: a version such as 3.1, 3.5, 3.7, or none)"
            )),
        }
    }
}

impl TryFrom<String> for PovVersion {
    type Error = String;
    fn try_from(s: String) -> Result<Self, String> {
        s.parse()
    }
}

impl From<PovVersion> for String {
    fn from(v: PovVersion) -> String {
        v.to_string()
    }
}

pub use crate::scene::geometry::SKY_DEPTH_37;
/// The tracer's minimum intersection depth in POV-Ray 3.7 and later
/// (`MIN_ISECT_DEPTH`): an intersection nearer the ray's origin is skipped.
pub const MIN_ISECT_DEPTH: f64 = 1.0e-4;
/// The hit distance of a sky ray in POV-Ray 3.6 (`Max_Distance`).
pub const SKY_DEPTH_36: f64 = 1.0e7;

/// How the variance test compares Va with the threshold (§3.2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum StopTest {
    /// 3.6 and 3.7.0: keep sampling while Va ≥ threshold on any channel.
    SignedAny,
    /// 3.8: stop when |Va| < threshold on every channel.
    AbsAll,
}

/// Which threshold table the stop rule uses (§1.4 step 4, §3.2;
/// `sampling::stoprule`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum StopRuleForm {
    /// POV-Ray: Threshold[n−1] = Variance·chdtri(n, c)/chdtri(Max−1, c).
    Pov,
    /// The upper confidence bound of the variance of the mean:
    /// Threshold[n−1] = Variance·chdtri(n−1, c)/n (docs/coverage.md).
    Ucb,
}

/// Method 2's jitter (§4).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum JitterForm {
    /// POV-Ray: u = (j + 0.5)/n + r·jitter/n, forward only, unclamped.
    Forward,
    /// Centred on the stratum and bounded to it:
    /// u = (j + 0.5 + jitter·(r − 0.5))/n, clamped to [j/n, (j+1)/n].
    Centred,
}

/// Method 3's structure (§5).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Method3Variant {
    /// 3.5 to 3.7.0: S = max(2, ⌊min/2⌋+1) sub-intervals at j/(S+1), the
    /// last 1/(S+1) unsampled, no self-attenuation.
    V35,
    /// 3.7.1 and 3.8: K = (min+1) div 2 sub-intervals covering the
    /// interval, with the (1 − e^−τ)/τ self-attenuation factor.
    V371,
    /// V371's layout and attenuation with shared end points weighted as
    /// shared: leaves (Ca + 2Cm + Cb)/4, unrefined halves (Ca + Cm)/4.
    /// End samples are not jittered; midpoints jitter within their half.
    Shared,
}

/// How `ratio` weights a lit or unlit segment (§2.3).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum RatioWeight {
    /// POV-Ray: w = ratio (lit) or 1 − ratio (unlit), whatever the length.
    PerSegment,
    /// w·(segment length): the variant left commented out in 3.1/3.6.
    Length,
}

/// How the phase functions of several media combine (§6.2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum PhaseMix {
    /// 3.7+: Σ k_m / (number of media), times the combined σ_s.
    Average,
    /// 3.6: Σ k_m / (number of media lists).
    PerList,
    /// Physically weighted: Σ σ_s,m·k_m (not POV-Ray).
    Weighted,
}

/// One value for every named deviation.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Switches {
    pub chi2: Chi2Routine,
    pub max_plus_one: bool,
    pub stop_min_n: u32,
    pub stop_test: StopTest,
    pub stop_rule: StopRuleForm,
    pub jitter: JitterForm,
    pub method3: Method3Variant,
    pub method3_adapt_min: u32,
    pub uniform15: bool,
    pub float32: bool,
    pub lit_flag_all: bool,
    pub constant_shortcut: bool,
    pub lit_interval_bug: bool,
    pub too_few_intervals_error: bool,
    pub aa_threshold_first_chain: bool,
    pub ratio_weight: RatioWeight,
    pub stable_numerics: bool,
    /// Method 3's jittered samples clamped into their interval (P2 of
    /// docs/proposals.md).
    pub method3_clamp: bool,
    /// Method 3's descent recomputes the un-jittered midpoint (P3).
    pub method3_recompute: bool,
    /// Minimum samples scaled with the interval's length: `Some(L)` gives
    /// an interval of length ds min(Min, max(1, ⌈Min·ds/L⌉)) (P6).
    pub samples_length: Option<f64>,
    /// Method 3 attenuates every sample from the interval's start instead
    /// of whole sub-intervals (P7).
    pub method3_per_sample: bool,
    pub shadowless_scatter: bool,
    pub phase_mix: PhaseMix,
    pub sky_depth: f64,
    /// POV-Ray's intersection tolerances (docs/povray-media.md §2.1):
    /// `Some(m)` applies the box's and sphere's own tolerances and the
    /// tracer's minimum intersection depth `m` (3.7 and 3.8:
    /// `MIN_ISECT_DEPTH`, 1e-4; 3.6: none, 0); a container POV-Ray then
    /// does not see gives a plan with no intervals: no draws, radiance 0,
    /// transmittance 1. `None`: every segment is seen.
    pub min_isect_depth: Option<f64>,
    /// The transmittance estimator (a `transmittance::REGISTRY` name) the
    /// whole-ray estimators use for T(0, t) along the view ray.
    pub view_transmittance: &'static str,
    /// The same for shadow rays.
    pub shadow_transmittance: &'static str,
}

/// Whether a switch changes the model (and so the truth) or only the
/// estimator.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum SwitchKind {
    Physics,
    Estimator,
}

impl fmt::Display for SwitchKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            SwitchKind::Physics => "physics",
            SwitchKind::Estimator => "estimator",
        })
    }
}

/// What the table says about one switch.
pub struct SwitchInfo {
    pub name: &'static str,
    pub kind: SwitchKind,
    /// Where the spec (docs/povray-media.md) describes the behaviour.
    pub spec: &'static str,
    pub values: &'static str,
    pub meaning: &'static str,
}

/// The switch table.
pub const SWITCHES: &[SwitchInfo] = &[
    SwitchInfo { name: "chi2", kind: SwitchKind::Estimator, spec: "§3.2, docs/chdtri.md", values: "pov | exact", meaning: "chi-square quantile routine for the stop-rule thresholds: POV-Ray's Cephes copy (odd-df bias, zeros) or the exact one" },
    SwitchInfo { name: "max_plus_one", kind: SwitchKind::Estimator, spec: "§3.2", values: "true | false", meaning: "the variance loop tests the cap after sampling, so up to Max+1 samples are taken" },
    SwitchInfo { name: "stop_min_n", kind: SwitchKind::Estimator, spec: "§3.2", values: "integer >= 1", meaning: "fewest samples at which the stop rule may decide; below it sampling continues" },
    SwitchInfo { name: "stop_test", kind: SwitchKind::Estimator, spec: "§3.2", values: "signed-any | abs-all", meaning: "3.6/3.7.0: continue while Va >= threshold on any channel; 3.8: stop when |Va| < threshold on all (threshold stored as a float under float32)" },
    SwitchInfo { name: "stop_rule", kind: SwitchKind::Estimator, spec: "§1.4, §3.2, docs/coverage.md", values: "pov | ucb", meaning: "stop-rule thresholds: POV-Ray's Variance*chdtri(n,c)/chdtri(Max-1,c), or the c-level upper confidence bound of the variance of the mean, Variance*chdtri(n-1,c)/n (keeps the documented promise for normal values)" },
    SwitchInfo { name: "jitter", kind: SwitchKind::Estimator, spec: "§4", values: "forward | centred", meaning: "method 2 jitter: forward-only and unclamped, or centred and bounded to its stratum" },
    SwitchInfo { name: "method3", kind: SwitchKind::Estimator, spec: "§5.1, §5.2", values: "v35 | v371 | shared", meaning: "method 3 layout: 3.5-3.7.0 (S+1 spacing, no self-attenuation), 3.7.1/3.8, or 3.8 with shared end points weighted as shared" },
    SwitchInfo { name: "method3_adapt_min", kind: SwitchKind::Estimator, spec: "§5.1, §7.3", values: "integer >= 1", meaning: "fewest min samples at which method 3 subdivides; below it only the sub-interval end samples are taken (trapezoid) - the 3.6 documentation's rule" },
    SwitchInfo { name: "uniform15", kind: SwitchKind::Estimator, spec: "§7.1", values: "true | false", meaning: "3.6's FRAND: 15-bit uniforms k/32767 on [0,1] inclusive" },
    SwitchInfo { name: "float32", kind: SwitchKind::Estimator, spec: "docs/oracle.md §7", values: "true | false", meaning: "colour channels stored as 32-bit floats, as 3.7 and 3.8 do (needed for exact replay)" },
    SwitchInfo { name: "lit_flag_all", kind: SwitchKind::Estimator, spec: "§2.3", values: "true | false", meaning: "3.6: uniform intervals are always flagged lit, so unlit intervals still run the light loop" },
    SwitchInfo { name: "constant_shortcut", kind: SwitchKind::Estimator, spec: "§2.3", values: "true | false", meaning: "one interval for constant, unlit media whatever `intervals` says (dead code in 3.6)" },
    SwitchInfo { name: "lit_interval_bug", kind: SwitchKind::Estimator, spec: "§2.2", values: "true | false", meaning: "3.6: every media-interacting light is active even when its cone is missed (zero-length or inverted lit segments)" },
    SwitchInfo { name: "too_few_intervals_error", kind: SwitchKind::Estimator, spec: "§2.4", values: "true | false", meaning: "the documented \"Too few sampling intervals.\" error when lit and unlit segments outnumber `intervals`" },
    SwitchInfo { name: "aa_threshold_first_chain", kind: SwitchKind::Estimator, spec: "§2.1", values: "true | false", meaning: "3.6: the aa_threshold minimum is taken over the first media list only" },
    SwitchInfo { name: "ratio_weight", kind: SwitchKind::Estimator, spec: "§2.3", values: "per-segment | length", meaning: "ratio weight of a segment: ratio or 1-ratio whatever its length (POV-Ray), or times its length" },
    SwitchInfo { name: "stable_numerics", kind: SwitchKind::Estimator, spec: "docs/numerics.md", values: "true | false", meaning: "the harness's stable arithmetic instead of POV-Ray's: expm1 in method 3's (1-e^-t)/t, Welford's variance for the stop rule, compensated sums when combining intervals" },
    SwitchInfo { name: "method3_clamp", kind: SwitchKind::Estimator, spec: "§5.1, docs/proposals.md P2", values: "true | false", meaning: "method 3's jittered end samples clamped to [0, 1] of their interval and midpoints to their sub-interval [a, b] (the same draws); POV-Ray lets them fall outside, past the container for the last interval" },
    SwitchInfo { name: "method3_recompute", kind: SwitchKind::Estimator, spec: "§5.1, docs/proposals.md P3", values: "true | false", meaning: "when method 3 descends into a half, the colour and optical depth at the un-jittered midpoint are sampled (one more sample, no draw) and passed down in place of the jittered sample's; the tests at this level and the weights of an unrefined half keep the jittered sample" },
    SwitchInfo { name: "samples_length", kind: SwitchKind::Estimator, spec: "§3.2, §5.1, docs/proposals.md P6", values: "off | length > 0", meaning: "geometric length scaling of the minimum samples: an interval of length ds takes min(Min, max(1, ceil(Min*ds/L))) minimum samples (method 3: K from that count); Max and the stop rule unchanged" },
    SwitchInfo { name: "method3_per_sample", kind: SwitchKind::Estimator, spec: "§5.1, docs/proposals.md P7", values: "true | false", meaning: "method 3 attenuates each sample by exp(-(od_before*dd + (u-a)*(od_a+od_u)/2)), od_before the sub-intervals before and the trapezoid from the sub-interval start a, instead of whole sub-intervals by exp(-od_before*dd)*(1-e^-t)/t; v371 and shared only" },
    SwitchInfo { name: "shadowless_scatter", kind: SwitchKind::Physics, spec: "§2.2", values: "true | false", meaning: "shadowless lights scatter in media (without a shadow test); POV-Ray never lets them" },
    SwitchInfo { name: "phase_mix", kind: SwitchKind::Physics, spec: "§6.2", values: "average | per-list | weighted", meaning: "combined phase factor: sum over media divided by the number of media (3.7+), of media lists (3.6), or weighted by each medium's sigma_s" },
    SwitchInfo { name: "view_transmittance", kind: SwitchKind::Estimator, spec: "docs/radiance.md", values: "a transmittance estimator (docs/transmittance.md)", meaning: "the transmittance estimator of T(0,t) on the view ray for the whole-ray estimators (methods 4 to 8); POV-Ray's methods ignore it" },
    SwitchInfo { name: "shadow_transmittance", kind: SwitchKind::Estimator, spec: "docs/radiance.md", values: "a transmittance estimator (docs/transmittance.md)", meaning: "the transmittance estimator of shadow rays for the whole-ray estimators (methods 4 to 8); POV-Ray's methods ignore it" },
    SwitchInfo { name: "sky_depth", kind: SwitchKind::Physics, spec: "§2.1", values: "number > 0", meaning: "hit distance of a sky ray: 2e10 in 3.7+, 1e7 in 3.6" },
    SwitchInfo { name: "min_isect_depth", kind: SwitchKind::Estimator, spec: "§2.1", values: "off | depth >= 0", meaning: "POV-Ray's intersection tolerances: the tracer takes no intersection nearer than this depth (3.7+: 1e-4; 3.6: 0), a box none whose far depth is below 1e-6, a sphere no depth at or below 1e-6 and nothing when its half chord squared is at most 1e-10. A ray whose container entry (from outside) or exit is not taken sees no interior media: no intervals, no draws, radiance 0, transmittance 1 (the truth keeps the medium). off: every segment is seen" },
];

/// A switch name or value that could not be applied.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("switch `{name}`: {message} (allowed: {allowed})")]
pub struct SwitchError {
    pub name: String,
    pub message: String,
    pub allowed: String,
}

fn parse_bool(s: &str) -> Option<bool> {
    match s {
        "true" | "on" | "yes" | "1" => Some(true),
        "false" | "off" | "no" | "0" => Some(false),
        _ => None,
    }
}

impl Switches {
    /// Sets the switch `name` from text.
    pub fn set(&mut self, name: &str, value: &str) -> Result<(), SwitchError> {
        let Some(info) = SWITCHES.iter().find(|s| s.name == name) else {
            return Err(SwitchError {
                name: name.into(),
                message: "unknown switch".into(),
                allowed: SWITCHES
                    .iter()
                    .map(|s| s.name)
                    .collect::<Vec<_>>()
                    .join(", "),
            });
        };
        let bad = || SwitchError {
            name: name.into(),
            message: format!("`{value}` is not a valid value"),
            allowed: info.values.into(),
        };
        let b = || parse_bool(value).ok_or_else(bad);
        let pos_int = || match value.parse::<u32>() {
            Ok(n) if n >= 1 => Ok(n),
            _ => Err(bad()),
        };
        match name {
            "chi2" => {
                self.chi2 = match value {
                    "pov" => Chi2Routine::Pov,
                    "exact" => Chi2Routine::Exact,
                    _ => return Err(bad()),
                }
            }
            "max_plus_one" => self.max_plus_one = b()?,
            "stop_min_n" => self.stop_min_n = pos_int()?,
            "stop_test" => {
                self.stop_test = match value {
                    "signed-any" => StopTest::SignedAny,
                    "abs-all" => StopTest::AbsAll,
                    _ => return Err(bad()),
                }
            }
            "stop_rule" => {
                self.stop_rule = match value {
                    "pov" => StopRuleForm::Pov,
                    "ucb" => StopRuleForm::Ucb,
                    _ => return Err(bad()),
                }
            }
            "jitter" => {
                self.jitter = match value {
                    "forward" => JitterForm::Forward,
                    "centred" | "centered" => JitterForm::Centred,
                    _ => return Err(bad()),
                }
            }
            "method3" => {
                self.method3 = match value {
                    "v35" => Method3Variant::V35,
                    "v371" => Method3Variant::V371,
                    "shared" => Method3Variant::Shared,
                    _ => return Err(bad()),
                }
            }
            "method3_adapt_min" => self.method3_adapt_min = pos_int()?,
            "uniform15" => self.uniform15 = b()?,
            "float32" => self.float32 = b()?,
            "lit_flag_all" => self.lit_flag_all = b()?,
            "constant_shortcut" => self.constant_shortcut = b()?,
            "lit_interval_bug" => self.lit_interval_bug = b()?,
            "too_few_intervals_error" => self.too_few_intervals_error = b()?,
            "aa_threshold_first_chain" => self.aa_threshold_first_chain = b()?,
            "ratio_weight" => {
                self.ratio_weight = match value {
                    "per-segment" => RatioWeight::PerSegment,
                    "length" => RatioWeight::Length,
                    _ => return Err(bad()),
                }
            }
            "stable_numerics" => self.stable_numerics = b()?,
            "method3_clamp" => self.method3_clamp = b()?,
            "method3_recompute" => self.method3_recompute = b()?,
            "samples_length" => {
                self.samples_length = match value {
                    "off" => None,
                    v => match v.parse::<f64>() {
                        Ok(l) if l.is_finite() && l > 0.0 => Some(l),
                        _ => return Err(bad()),
                    },
                }
            }
            "method3_per_sample" => self.method3_per_sample = b()?,
            "shadowless_scatter" => self.shadowless_scatter = b()?,
            "min_isect_depth" => {
                self.min_isect_depth = match value {
                    "off" => None,
                    v => match v.parse::<f64>() {
                        Ok(d) if d.is_finite() && d >= 0.0 => Some(d),
                        _ => return Err(bad()),
                    },
                }
            }
            "phase_mix" => {
                self.phase_mix = match value {
                    "average" => PhaseMix::Average,
                    "per-list" => PhaseMix::PerList,
                    "weighted" => PhaseMix::Weighted,
                    _ => return Err(bad()),
                }
            }
            "view_transmittance" | "shadow_transmittance" => {
                let e = crate::transmittance::entry(value).ok_or_else(|| SwitchError {
                    name: name.into(),
                    message: format!("`{value}` is not a transmittance estimator"),
                    allowed: crate::transmittance::names(),
                })?;
                if name == "view_transmittance" {
                    self.view_transmittance = e.name;
                } else {
                    self.shadow_transmittance = e.name;
                }
            }
            "sky_depth" => match value.parse::<f64>() {
                Ok(v) if v.is_finite() && v > 0.0 => self.sky_depth = v,
                _ => return Err(bad()),
            },
            _ => unreachable!("every SWITCHES entry is handled"),
        }
        Ok(())
    }

    /// The value of switch `name` as text, in the form [`Switches::set`]
    /// accepts.
    pub fn get(&self, name: &str) -> Option<String> {
        let s = match name {
            "chi2" => match self.chi2 {
                Chi2Routine::Pov => "pov".into(),
                Chi2Routine::Exact => "exact".into(),
            },
            "max_plus_one" => self.max_plus_one.to_string(),
            "stop_min_n" => self.stop_min_n.to_string(),
            "stop_test" => match self.stop_test {
                StopTest::SignedAny => "signed-any".into(),
                StopTest::AbsAll => "abs-all".into(),
            },
            "stop_rule" => match self.stop_rule {
                StopRuleForm::Pov => "pov".into(),
                StopRuleForm::Ucb => "ucb".into(),
            },
            "jitter" => match self.jitter {
                JitterForm::Forward => "forward".into(),
                JitterForm::Centred => "centred".into(),
            },
            "method3" => match self.method3 {
                Method3Variant::V35 => "v35".into(),
                Method3Variant::V371 => "v371".into(),
                Method3Variant::Shared => "shared".into(),
            },
            "method3_adapt_min" => self.method3_adapt_min.to_string(),
            "uniform15" => self.uniform15.to_string(),
            "float32" => self.float32.to_string(),
            "lit_flag_all" => self.lit_flag_all.to_string(),
            "constant_shortcut" => self.constant_shortcut.to_string(),
            "lit_interval_bug" => self.lit_interval_bug.to_string(),
            "too_few_intervals_error" => self.too_few_intervals_error.to_string(),
            "aa_threshold_first_chain" => self.aa_threshold_first_chain.to_string(),
            "ratio_weight" => match self.ratio_weight {
                RatioWeight::PerSegment => "per-segment".into(),
                RatioWeight::Length => "length".into(),
            },
            "stable_numerics" => self.stable_numerics.to_string(),
            "method3_clamp" => self.method3_clamp.to_string(),
            "method3_recompute" => self.method3_recompute.to_string(),
            "samples_length" => match self.samples_length {
                None => "off".into(),
                Some(l) => format!("{l}"),
            },
            "method3_per_sample" => self.method3_per_sample.to_string(),
            "shadowless_scatter" => self.shadowless_scatter.to_string(),
            "min_isect_depth" => match self.min_isect_depth {
                None => "off".into(),
                Some(0.0) => "0".into(),
                Some(d) => format!("{d:e}"),
            },
            "phase_mix" => match self.phase_mix {
                PhaseMix::Average => "average".into(),
                PhaseMix::PerList => "per-list".into(),
                PhaseMix::Weighted => "weighted".into(),
            },
            "sky_depth" => format!("{:e}", self.sky_depth),
            "view_transmittance" => self.view_transmittance.into(),
            "shadow_transmittance" => self.shadow_transmittance.into(),
            _ => return None,
        };
        Some(s)
    }

    /// The physics switches only, as (name, value) pairs: everything the
    /// truth of a scene depends on besides the scene itself.
    pub fn physics(&self) -> Vec<(&'static str, String)> {
        SWITCHES
            .iter()
            .filter(|s| s.kind == SwitchKind::Physics)
            .map(|s| (s.name, self.get(s.name).expect("listed switch")))
            .collect()
    }
}

/// The switch table as markdown: one row per switch, one column per
/// profile. This is the content of docs/switches.md.
pub fn switch_table_markdown() -> String {
    let mut out = String::new();
    out.push_str("| switch | kind | spec | ");
    for p in ProfileId::ALL {
        out.push_str(p.name());
        out.push_str(" | ");
    }
    out.push_str("meaning |\n|---|---|---|");
    for _ in ProfileId::ALL {
        out.push_str("---|");
    }
    out.push_str("---|\n");
    for s in SWITCHES {
        out.push_str(&format!("| `{}` | {} | {} | ", s.name, s.kind, s.spec));
        for p in ProfileId::ALL {
            out.push_str(&p.switches().get(s.name).expect("listed switch"));
            out.push_str(" | ");
        }
        out.push_str(s.meaning);
        out.push_str(" |\n");
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_switch_round_trips_through_text() {
        for p in ProfileId::ALL {
            let sw = p.switches();
            for info in SWITCHES {
                let mut copy = sw;
                copy.set(info.name, &sw.get(info.name).unwrap()).unwrap();
                assert_eq!(copy, sw, "{} under {}", info.name, p);
            }
        }
    }

    #[test]
    fn version_switch_applies_from_35() {
        assert!(!PovVersion::Declared(3.1).applies_35_override());
        assert!(PovVersion::Declared(3.5).applies_35_override());
        assert!(PovVersion::None.applies_35_override());
    }
}
