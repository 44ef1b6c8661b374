//! One-off runs: `mediabench run SCENE...` runs scenes (catalogue names
//! or scene files) under a default set of configurations, without an
//! experiment file (docs/experiment-format.md, "One-off runs").
//!
//! The default set is methods 1, 2 and 3 at the profile's defaults plus
//! the nightly's common settings ([`COMMON`], the non-default
//! configurations of experiments/nightly.toml other than the 3.6
//! documentation's defaults), each under the nightly's profiles. The
//! command line shapes it: `--methods` keeps the listed methods, `--set`
//! sets a keyword in every configuration, `--switch` overrides a switch
//! and `--pov-version` declares the scenes' `#version`; `--profile`,
//! `--seed` and `--trials` apply as to any experiment
//! ([`super::Overrides`]).
//!
//! A configuration's base label is generated from the keywords it sets,
//! after `--set` (`m1-s2,16`, `m1-i5-s2,16` with `--set intervals=5`), so
//! that a label says what ran; configurations that `--set` makes equal
//! run once. This module also tells a scene file from an experiment file
//! ([`classify`]).

use super::spec::{text_hash, ConfigEntry, Experiment};
use crate::input::{InputError, Source};
use crate::sampling::{MethodConfig, ProfileId};
use crate::scene::keywords::Method;
use crate::scene::{catalogue, Scene};
use std::collections::BTreeMap;
use std::path::Path;

/// The profiles a one-off configuration runs under without `--profile`:
/// the nightly's.
pub const PROFILES: &[ProfileId] = &[ProfileId::Pov38, ProfileId::Corrected];

/// The master seed, trials and timing batches of a one-off run: the
/// nightly's (experiments/nightly.toml).
pub const SEED: u64 = 20261213;
/// See [`SEED`].
pub const TRIALS: usize = 256;
/// See [`SEED`].
pub const BATCHES: usize = 10;

/// The nightly's common settings beyond each method's defaults, as
/// (method, `--set` keyword settings). A method without a row here runs
/// at its defaults only.
pub const COMMON: &[(u8, &[&str])] = &[
    (1, &["samples=2,16"]),
    (1, &["samples=1,16", "confidence=0.99"]),
    (1, &["intervals=10", "samples=4"]),
    (2, &["samples=2,16"]),
    (2, &["samples=1,16", "confidence=0.99"]),
    (2, &["samples=4", "jitter=1"]),
    (3, &["aa_level=4", "aa_threshold=0.01"]),
];

/// The methods a one-off run uses without `--methods`.
pub const METHODS: &[u8] = &[1, 2, 3];

/// How the command line shapes a one-off run's configurations.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Shape {
    /// `--methods`: the methods to run (empty: [`METHODS`]).
    pub methods: Vec<u8>,
    /// `--pov-version`: the scenes' `#version` (default `none`).
    pub pov_version: Option<String>,
    /// `--set KEY=VALUE`, in command-line order.
    pub set: Vec<String>,
    /// `--switch NAME=VALUE`, in command-line order.
    pub switches: Vec<String>,
}

impl Shape {
    /// True when nothing shapes the default set.
    pub fn is_empty(&self) -> bool {
        *self == Shape::default()
    }

    /// The shaping options as (flag without dashes, value) pairs, in the
    /// order pov-version, methods, set, switch (one pair per `--set` and
    /// per `--switch`).
    pub fn pairs(&self) -> Vec<(&'static str, String)> {
        let mut v = Vec::new();
        if let Some(p) = &self.pov_version {
            v.push(("pov-version", p.clone()));
        }
        if !self.methods.is_empty() {
            let m: Vec<String> = self.methods.iter().map(u8::to_string).collect();
            v.push(("methods", m.join(",")));
        }
        for s in &self.set {
            v.push(("set", s.trim().to_string()));
        }
        for s in &self.switches {
            v.push(("switch", s.trim().to_string()));
        }
        v
    }
}

/// Parses `--methods` values: method numbers the estimator registry knows.
pub fn parse_methods(values: &[String]) -> Result<Vec<u8>, String> {
    let allowed = || {
        Method::ALL
            .iter()
            .map(|m| m.number().to_string())
            .collect::<Vec<_>>()
            .join(", ")
    };
    let mut out: Vec<u8> = Vec::new();
    for v in values {
        let n = v
            .trim()
            .parse::<i64>()
            .ok()
            .and_then(Method::from_number)
            .ok_or_else(|| {
                format!(
                    "--methods `{v}`: not a method number (allowed: {}, comma-separated)",
                    allowed()
                )
            })?;
        if !out.contains(&n.number()) {
            out.push(n.number());
        }
    }
    Ok(out)
}

/// A label part for one keyword value: `0.99` as `.99`, as the nightly's
/// labels write it.
fn short(v: &str) -> String {
    match v.strip_prefix("0.") {
        Some(rest) => format!(".{rest}"),
        None => v.to_string(),
    }
}

/// The base label of a configuration, from the keywords it sets:
/// `m{method}` then `-i{intervals}`, `-s{samples}`, `-j{jitter}`,
/// `-aa{aa_level}`, `-t{aa_threshold}`, `-r{ratio}`, `-c{confidence}`,
/// `-v{variance}` for each keyword set.
pub fn base_label(cfg: &MethodConfig) -> String {
    let s = &cfg.settings;
    let mut label = format!("m{}", s.method.unwrap_or(0));
    let mut put = |p: &str, v: Option<String>| {
        if let Some(v) = v {
            label.push_str(&format!("-{p}{}", short(&v)));
        }
    };
    put("i", s.intervals.map(|x| x.to_string()));
    put(
        "s",
        s.samples_min.map(|a| match s.samples_max {
            Some(b) if b != a => format!("{a},{b}"),
            _ => a.to_string(),
        }),
    );
    put("j", s.jitter.map(|x| x.to_string()));
    put("aa", s.aa_level.map(|x| x.to_string()));
    put("t", s.aa_threshold.map(|x| x.to_string()));
    put("r", s.ratio.map(|x| x.to_string()));
    put("c", s.confidence.map(|x| x.to_string()));
    put("v", s.variance.map(|x| x.to_string()));
    label
}

/// The configurations of a one-off run: for every method of `shape` (or
/// [`METHODS`]), its defaults and its [`COMMON`] rows, with `--set` and
/// `--switch` applied, under every profile of [`PROFILES`]. The error
/// names the option and what it allows.
pub fn configs(shape: &Shape) -> Result<Vec<ConfigEntry>, String> {
    if let Some(s) = shape
        .set
        .iter()
        .find(|s| s.split_once('=').is_some_and(|(k, _)| k.trim() == "method"))
    {
        return Err(format!(
            "--set `{s}`: a one-off run chooses its methods with --methods (e.g. --methods 1,3)"
        ));
    }
    let methods: &[u8] = if shape.methods.is_empty() {
        METHODS
    } else {
        &shape.methods
    };
    let version = shape.pov_version.as_deref().unwrap_or("none");
    let mut out: Vec<ConfigEntry> = Vec::new();
    for &profile in PROFILES {
        for &m in methods {
            let method = format!("method={m}");
            let rows = std::iter::once(&[][..]).chain(
                COMMON
                    .iter()
                    .filter(|(n, _)| *n == m)
                    .map(|(_, sets)| *sets),
            );
            for base in rows {
                let sets: Vec<String> = std::iter::once(method.clone())
                    .chain(base.iter().map(|s| s.to_string()))
                    .chain(shape.set.iter().cloned())
                    .collect();
                let cfg =
                    MethodConfig::from_parts(profile.name(), version, &sets, &shape.switches)?;
                let entry = ConfigEntry::new(base_label(&cfg), cfg, None, None);
                // `--set` can make two rows equal: they run once.
                if !out.iter().any(|c| c.label == entry.label) {
                    out.push(entry);
                }
            }
        }
    }
    Ok(out)
}

/// The one-off experiment's name: `oneoff-` and the scene names (a hash
/// past 60 characters), as the results directory is named.
pub fn name(scenes: &[Scene]) -> String {
    let safe = |s: &str| -> String {
        s.chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.') {
                    c
                } else {
                    '_'
                }
            })
            .collect()
    };
    let joined = scenes
        .iter()
        .map(|s| safe(&s.name))
        .collect::<Vec<_>>()
        .join(",");
    if joined.len() <= 60 {
        format!("oneoff-{joined}")
    } else {
        format!(
            "oneoff-{}-and-{}-more-{}",
            safe(&scenes[0].name),
            scenes.len() - 1,
            text_hash(&joined)
        )
    }
}

/// The one-off experiment of `scenes` (named on the command line as
/// `args`), shaped by `shape`.
pub fn experiment(
    scenes: Vec<Scene>,
    args: &[String],
    shape: &Shape,
) -> Result<Experiment, String> {
    let mut seen: Vec<&str> = Vec::new();
    for s in &scenes {
        if seen.contains(&s.name.as_str()) {
            return Err(format!(
                "scene `{}` is named twice: give each scene once",
                s.name
            ));
        }
        seen.push(&s.name);
    }
    let configs = configs(shape)?;
    let source = format!("<one-off: {}>", args.join(" "));
    let definition = format!(
        "{source} {:?} {:?}",
        configs,
        scenes.iter().map(|s| &s.name).collect::<Vec<_>>()
    );
    Ok(Experiment {
        name: name(&scenes),
        description: format!(
            "one-off run of {} under the default configurations",
            scenes
                .iter()
                .map(|s| s.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        ),
        source,
        file_hash: text_hash(&definition),
        seed: SEED,
        trials: TRIALS,
        batches: BATCHES,
        timing_budget: super::timing::DEFAULT_BUDGET_S,
        max_samples_per_ray: None,
        scenes,
        configs,
        study: None,
        canonical: None,
        stability: Vec::new(),
    })
}

/// What a `mediabench run` argument names.
#[derive(Debug)]
pub enum Target {
    /// An experiment file or an embedded experiment.
    Experiment(Box<Experiment>),
    /// A scene file or a catalogue scene.
    Scene(Box<Scene>),
}

/// The top-level keys only a scene file has.
const SCENE_KEYS: &[&str] = &["ray", "container", "media", "lights"];
/// The top-level keys only an experiment file has.
const EXPERIMENT_KEYS: &[&str] = &[
    "scenes",
    "configs",
    "sweeps",
    "stability",
    "stoprule",
    "canonical",
    "seed",
    "trials",
    "batches",
    "max_samples_per_ray",
];

/// Tells what `arg` names: an embedded experiment, a catalogue scene, or
/// a file, which is a scene file when it has a scene's tables (`[ray]`,
/// `[container]`, `[[media]]`, `[[lights]]`) and an experiment file
/// otherwise. A file that is neither is an error at its first key.
pub fn classify(arg: &str) -> Result<Target, InputError> {
    let path = Path::new(arg);
    let looks_like_path = arg.ends_with(".toml") || arg.contains('/') || path.is_file();
    if !looks_like_path {
        if let Some(e) = super::load_embedded(arg) {
            return Ok(Target::Experiment(Box::new(e?)));
        }
        if let Some(s) = catalogue::get(arg) {
            return Ok(Target::Scene(Box::new(s?)));
        }
        return Err(InputError {
            file: arg.to_string(),
            line: 0,
            column: 0,
            field: String::new(),
            message:
                "no file at this path, no embedded experiment and no catalogue scene has this name"
                    .into(),
            allowed: Some(format!(
                "experiments: {}; scenes: {}",
                super::EMBEDDED
                    .iter()
                    .map(|e| e.name)
                    .collect::<Vec<_>>()
                    .join(", "),
                catalogue::names().join(", ")
            )),
        });
    }
    let shown = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| InputError {
        file: shown.clone(),
        line: 0,
        column: 0,
        field: String::new(),
        message: format!("cannot read the file: {e}"),
        allowed: None,
    })?;
    let src = Source::new(&shown, &text);
    let keys: BTreeMap<toml::Spanned<String>, toml::Value> =
        toml::from_str(&text).map_err(|e| src.from_toml(&e))?;
    let has = |set: &[&str]| keys.keys().any(|k| set.contains(&k.get_ref().as_str()));
    if has(SCENE_KEYS) {
        if has(EXPERIMENT_KEYS) {
            let k = keys
                .keys()
                .find(|k| EXPERIMENT_KEYS.contains(&k.get_ref().as_str()))
                .expect("has one");
            return Err(src.error(
                Some(k.span()),
                k.get_ref(),
                "a scene file (it has a scene's [ray], [container], [[media]] or [[lights]]) cannot have an experiment's fields",
                Some(format!("in a scene file: name, description, tags, {}", SCENE_KEYS.join(", "))),
            ));
        }
        return catalogue::load_file(path).map(|s| Target::Scene(Box::new(s)));
    }
    if has(EXPERIMENT_KEYS) {
        return Experiment::load(path).map(|e| Target::Experiment(Box::new(e)));
    }
    let first = keys.keys().min_by_key(|k| k.span().start);
    Err(src.error(
        first.map(|k| k.span()),
        first.map_or("", |k| k.get_ref().as_str()),
        "neither a scene file (no [ray], [container], [[media]] or [[lights]]) nor an experiment file (no [scenes], [[configs]], [stoprule] or [canonical])",
        Some(format!(
            "a scene's fields: name, description, tags, {}; an experiment's: name, description, {}",
            SCENE_KEYS.join(", "),
            EXPERIMENT_KEYS.join(", ")
        )),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_follow_the_nightly() {
        let got: Vec<String> = configs(&Shape::default())
            .unwrap()
            .iter()
            .filter(|c| c.method.profile == ProfileId::Pov38)
            .map(|c| c.bases[0].clone())
            .collect();
        assert_eq!(
            got,
            [
                "m1",
                "m1-s2,16",
                "m1-s1,16-c.99",
                "m1-i10-s4",
                "m2",
                "m2-s2,16",
                "m2-s1,16-c.99",
                "m2-s4-j1",
                "m3",
                "m3-aa4-t.01"
            ]
        );
    }

    /// Every default configuration is one of the nightly's, under the
    /// same base label and settings: the set cannot drift from it.
    #[test]
    fn the_default_set_is_the_nightlys() {
        let nightly = super::super::load_embedded("nightly").unwrap().unwrap();
        assert_eq!((nightly.seed, nightly.trials), (SEED, TRIALS));
        assert_eq!(nightly.batches, BATCHES);
        for c in configs(&Shape::default()).unwrap() {
            let n = nightly
                .configs
                .iter()
                .find(|n| n.label == c.label)
                .unwrap_or_else(|| panic!("{} is not in the nightly", c.label));
            assert_eq!(n.method, c.method, "{}", c.label);
        }
    }

    #[test]
    fn set_relabels_and_merges() {
        let shape = Shape {
            methods: vec![1],
            set: vec!["samples=4".into()],
            ..Default::default()
        };
        let got: Vec<String> = configs(&shape)
            .unwrap()
            .iter()
            .filter(|c| c.method.profile == ProfileId::Pov38)
            .map(|c| c.bases[0].clone())
            .collect();
        assert_eq!(got, ["m1-s4", "m1-s4-c.99", "m1-i10-s4"]);
    }
}
