//! POV-Ray's media sampling keywords as scene and experiment files give
//! them (docs/povray-media.md §1.3), and the values of the `method` keyword:
//! the registry of view-ray estimators.
//!
//! [`MediaSettings`] is a partial set (every keyword optional): a profile's
//! defaults, a scene's per-medium keywords and a configuration's overrides
//! are layered with [`MediaSettings::or`]; the sampler completes and
//! validates them (`sampling::settings`).

use serde::{Deserialize, Serialize};
use std::fmt;

/// POV-Ray's sampling keywords, each optional.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MediaSettings {
    pub intervals: Option<i64>,
    /// `samples Min, Max`: the minimum.
    pub samples_min: Option<i64>,
    /// `samples Min, Max`: the maximum (POV-Ray: defaults to Min when only
    /// Min is given).
    pub samples_max: Option<i64>,
    pub method: Option<i64>,
    pub jitter: Option<f64>,
    pub aa_level: Option<i64>,
    pub aa_threshold: Option<f64>,
    pub ratio: Option<f64>,
    pub confidence: Option<f64>,
    pub variance: Option<f64>,
}

/// The keyword names accepted by `--set` and by experiment overrides, with
/// what each takes.
pub const KEYWORDS: &[(&str, &str)] = &[
    ("intervals", "integer >= 1"),
    ("samples", "Min or Min,Max (integers, 1 <= Min <= Max)"),
    (
        "method",
        "1, 2 or 3 (POV-Ray); 4 to 8 (the whole-ray estimators of docs/radiance.md)",
    ),
    ("jitter", "number"),
    ("aa_level", "integer >= 1"),
    ("aa_threshold", "number > 0"),
    ("ratio", "number"),
    ("confidence", "number in [0, 1) (3.6: (0, 1))"),
    ("variance", "number"),
];

/// A keyword value that could not be read.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{key}: {message} (allowed: {allowed})")]
pub struct KeywordError {
    pub key: String,
    pub message: String,
    pub allowed: String,
}

impl MediaSettings {
    /// Takes each keyword from `self`, or from `fallback` where `self` has
    /// none. `samples` moves as a pair: a layer that sets the minimum also
    /// decides the maximum.
    pub fn or(self, fallback: MediaSettings) -> MediaSettings {
        let (samples_min, samples_max) = if self.samples_min.is_some() {
            (self.samples_min, self.samples_max.or(self.samples_min))
        } else {
            (fallback.samples_min, fallback.samples_max)
        };
        MediaSettings {
            intervals: self.intervals.or(fallback.intervals),
            samples_min,
            samples_max,
            method: self.method.or(fallback.method),
            jitter: self.jitter.or(fallback.jitter),
            aa_level: self.aa_level.or(fallback.aa_level),
            aa_threshold: self.aa_threshold.or(fallback.aa_threshold),
            ratio: self.ratio.or(fallback.ratio),
            confidence: self.confidence.or(fallback.confidence),
            variance: self.variance.or(fallback.variance),
        }
    }

    /// True when no keyword is set.
    pub fn is_empty(&self) -> bool {
        *self == MediaSettings::default()
    }

    /// Sets one keyword from text, as `--set key=value` does. `samples`
    /// takes `Min` or `Min,Max`.
    pub fn set(&mut self, key: &str, value: &str) -> Result<(), KeywordError> {
        let allowed = KEYWORDS
            .iter()
            .find(|(k, _)| *k == key)
            .map(|(_, a)| a.to_string());
        let Some(allowed) = allowed else {
            return Err(KeywordError {
                key: key.to_string(),
                message: "unknown keyword".into(),
                allowed: KEYWORDS
                    .iter()
                    .map(|(k, _)| *k)
                    .collect::<Vec<_>>()
                    .join(", "),
            });
        };
        let bad = |message: String| KeywordError {
            key: key.to_string(),
            message,
            allowed: allowed.clone(),
        };
        let int = |s: &str| {
            s.trim()
                .parse::<i64>()
                .map_err(|_| bad(format!("`{s}` is not an integer")))
        };
        let num = |s: &str| match s.trim().parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(bad(format!("`{s}` is not a finite number"))),
        };
        match key {
            "intervals" => self.intervals = Some(int(value)?),
            "samples" => {
                let mut parts = value.split(',');
                let min = int(parts.next().unwrap_or(""))?;
                let max = match parts.next() {
                    Some(m) => int(m)?,
                    None => min,
                };
                if parts.next().is_some() {
                    return Err(bad(format!("`{value}` has more than two numbers")));
                }
                self.samples_min = Some(min);
                self.samples_max = Some(max);
            }
            "method" => self.method = Some(int(value)?),
            "jitter" => self.jitter = Some(num(value)?),
            "aa_level" => self.aa_level = Some(int(value)?),
            "aa_threshold" => self.aa_threshold = Some(num(value)?),
            "ratio" => self.ratio = Some(num(value)?),
            "confidence" => self.confidence = Some(num(value)?),
            "variance" => self.variance = Some(num(value)?),
            _ => unreachable!("checked against KEYWORDS"),
        }
        Ok(())
    }
}

/// The registry of view-ray estimators: one row per estimator,
/// `Variant = keyword value => file::Type, "doc"`. The rows are tokens
/// here: this module generates [`Method`] from them, and the sampler's
/// estimator seam (`sampling::estimators`) resolves `file::Type` among its
/// own files to dispatch, so the scene language names the estimators
/// without depending on the sampler (it also declares the estimator's
/// module there). Adding an estimator is its file in
/// `src/sampling/estimators/` plus one row here.
macro_rules! estimators {
    ($($callback:ident)::+ ! ($($args:tt)*)) => {
        $($callback)::+! {
            ($($args)*)
            Random = 1 => method1::Method1, "Method 1: random samples per interval, with the variance/confidence stop rule.";
            Even = 2 => method2::Method2, "Method 2: evenly spaced samples with jitter.";
            Adaptive = 3 => method3::Method3, "Method 3: adaptive subdivision with aa_level and aa_threshold.";
            Tracking = 4 => tracking::Tracking, "Tracking with null collisions over the whole ray (docs/radiance.md).";
            Delta = 5 => delta::Delta, "Delta tracking's analogue collision estimator (biased where an emitting medium has no extinction; docs/radiance.md).";
            Marching = 6 => marching::Marching, "Stratified ray marching with an unbiased transmittance (docs/radiance.md).";
            Equiangular = 7 => equiangular::Equiangular, "Equiangular sampling per light over its lit segment, stratified emission (docs/radiance.md).";
            Mis = 8 => mis::Mis, "MIS (balance heuristic) of equiangular and truncated free-flight sampling, stratified emission (docs/radiance.md).";
        }
    };
}
pub(crate) use estimators;

macro_rules! define_method {
    (() $($variant:ident = $number:literal => $file:ident :: $ty:ident, $doc:literal;)*) => {
        /// The view-ray estimator, named by the `method` keyword: POV-Ray's
        /// methods 1, 2 and 3, then any harness estimator.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
        pub enum Method {
            $(#[doc = $doc] $variant = $number,)*
        }

        impl Method {
            /// Every estimator, in keyword order.
            pub const ALL: &'static [Method] = &[$(Method::$variant,)*];

            /// The `method` keyword's value.
            pub fn number(self) -> u8 {
                self as u8
            }
        }
    };
}
estimators!(define_method!());

impl Method {
    /// The estimator the keyword value `n` selects.
    pub fn from_number(n: i64) -> Option<Method> {
        Method::ALL.iter().copied().find(|m| m.number() as i64 == n)
    }
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.number())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn samples_max_defaults_to_min() {
        let mut s = MediaSettings::default();
        s.set("samples", "4").unwrap();
        assert_eq!((s.samples_min, s.samples_max), (Some(4), Some(4)));
        s.set("samples", "2,16").unwrap();
        assert_eq!((s.samples_min, s.samples_max), (Some(2), Some(16)));
    }

    #[test]
    fn layering_keeps_samples_together() {
        let top = MediaSettings {
            samples_min: Some(3),
            ..Default::default()
        };
        let base = MediaSettings {
            samples_min: Some(10),
            samples_max: Some(20),
            ..Default::default()
        };
        let s = top.or(base);
        assert_eq!((s.samples_min, s.samples_max), (Some(3), Some(3)));
    }

    #[test]
    fn unknown_keyword_lists_the_allowed_ones() {
        let e = MediaSettings::default().set("sample", "3").unwrap_err();
        assert!(e.allowed.contains("samples"));
    }
}
