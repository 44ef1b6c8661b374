//! The experiment file format (TOML, unknown keys rejected), documented in
//! docs/experiment-format.md.
//!
//! An experiment selects scenes by name, tag or file, lists method
//! configurations (a profile plus overrides of any POV-Ray keyword or any
//! switch), declares sweeps, and sets trials and the master seed. Every
//! problem is reported with the file, line, column and field.

use crate::canonical::CanonicalSpec;
use crate::coverage::study::{Family, StudyRule, StudySpec};
use crate::input::{InputError, Source};
use crate::sampling::profile::{ProfileId, SWITCHES};
use crate::sampling::settings::{MediaSettings, KEYWORDS};
use crate::sampling::{MethodConfig, PovVersion};
use crate::scene::{catalogue, Scene};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::ops::Range;
use std::path::{Path, PathBuf};
use toml::Spanned;

/// The file's top level.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentFile {
    pub name: Option<Spanned<String>>,
    pub description: Option<String>,
    pub seed: Option<Spanned<i64>>,
    pub trials: Option<Spanned<i64>>,
    pub batches: Option<Spanned<i64>>,
    /// CPU seconds the timing phase may spend (docs/compare.md, "How time
    /// is measured"); 0 measures no time.
    pub timing_budget: Option<Spanned<f64>>,
    /// A budget of view-ray samples per estimate for every cell: method 3
    /// stops refining and methods 1 and 2 stop taking extra samples there
    /// (the estimate's `budget_hit`); a cell whose minimum passes alone
    /// exceed it is rejected.
    pub max_samples_per_ray: Option<Spanned<i64>>,
    /// Required, unless `[stoprule]` makes the file an isolation study.
    pub scenes: Option<Spanned<ScenesFile>>,
    /// `[stoprule]`: the file is an isolation study of the stop rule on
    /// i.i.d. values (docs/experiment-format.md, docs/coverage.md).
    pub stoprule: Option<Spanned<StopRuleFile>>,
    /// `[canonical]`: the file is the canonical transmittance study
    /// (docs/experiment-format.md, docs/canonical.md).
    pub canonical: Option<Spanned<CanonicalFile>>,
    #[serde(default)]
    pub configs: Vec<Spanned<ConfigFile>>,
    #[serde(default)]
    pub sweeps: Vec<Spanned<SweepFile>>,
    /// Notes on POV-Ray's own behaviour for a stability suite; with any,
    /// the run writes stability.csv.
    #[serde(default)]
    pub stability: Vec<Spanned<StabilityFile>>,
}

/// `[[stability]]`: what POV-Ray itself does on some cells.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StabilityFile {
    /// Scene names the note applies to (default: all).
    #[serde(default)]
    pub scenes: Vec<String>,
    /// Profiles (default: all).
    #[serde(default)]
    pub profiles: Vec<Spanned<String>>,
    /// Methods 1, 2, 3 (default: all).
    #[serde(default)]
    pub methods: Vec<Spanned<i64>>,
    /// Configuration labels (default: all).
    #[serde(default)]
    pub configs: Vec<String>,
    /// The issues the note expects on the cells it names (at least one,
    /// from [`StabilityNote::ISSUES`]): a cell with any other issue is a
    /// harness defect even where the note applies.
    pub issues: Vec<Spanned<String>>,
    /// `pov-defect` (POV-Ray misbehaves; a profile reproducing it is
    /// faithful) or `method-limit` (the method itself cannot do better).
    pub kind: Spanned<String>,
    /// What POV-Ray (or the method) does there.
    pub behaviour: String,
    /// Whether a real POV-Ray render showed it (false: from the spec).
    pub verified: bool,
}

/// A checked stability note.
#[derive(Clone, Debug, PartialEq)]
pub struct StabilityNote {
    pub scenes: Vec<String>,
    pub profiles: Vec<ProfileId>,
    pub methods: Vec<u8>,
    pub configs: Vec<String>,
    /// The issues the note explains; never empty.
    pub issues: Vec<String>,
    pub kind: String,
    pub behaviour: String,
    pub verified: bool,
}

impl StabilityNote {
    /// What can go wrong in a stability cell (stability.csv's `issues`):
    /// a non-finite estimate, a negative radiance channel, a transmittance
    /// outside [0, 1], a non-finite stop-rule variance, a large error.
    pub const ISSUES: &'static [&'static str] = &[
        "nonfinite",
        "negative",
        "transmittance",
        "va-nonfinite",
        "large-error",
    ];

    /// True when the note applies to the cell and expects every issue in
    /// `found` (which must not be empty).
    pub fn explains(
        &self,
        scene: &str,
        label: &str,
        profile: ProfileId,
        method: Option<u8>,
        found: &[&str],
    ) -> bool {
        !found.is_empty()
            && self.applies(scene, label, profile, method)
            && found.iter().all(|f| self.issues.iter().any(|i| i == f))
    }

    /// True when the note applies to (scene, label, profile, method).
    pub fn applies(
        &self,
        scene: &str,
        label: &str,
        profile: ProfileId,
        method: Option<u8>,
    ) -> bool {
        (self.scenes.is_empty() || self.scenes.iter().any(|s| s == scene))
            && (self.configs.is_empty()
                || self.configs.iter().any(|c| {
                    c == label
                        || label
                            .rsplit_once(PROFILE_SEPARATOR)
                            .is_some_and(|(base, _)| base.split('+').any(|b| b == c))
                }))
            && (self.profiles.is_empty() || self.profiles.contains(&profile))
            && (self.methods.is_empty() || method.is_some_and(|m| self.methods.contains(&m)))
    }
}

/// `[scenes]`: which scenes run.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenesFile {
    #[serde(default)]
    pub names: Vec<Spanned<String>>,
    #[serde(default)]
    pub tags: Vec<Spanned<String>>,
    /// Scene files, relative to the experiment file.
    #[serde(default)]
    pub files: Vec<Spanned<String>>,
    #[serde(default)]
    pub exclude: Vec<Spanned<String>>,
    /// Every catalogue scene.
    #[serde(default)]
    pub all: bool,
}

/// `[stoprule]`: the design of an isolation study.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StopRuleFile {
    pub families: Spanned<Vec<Spanned<String>>>,
    pub n_opt: Spanned<Vec<Spanned<toml::Value>>>,
    /// [min, max] pairs.
    pub samples: Spanned<Vec<Spanned<Vec<i64>>>>,
    pub confidence: Spanned<Vec<Spanned<toml::Value>>>,
    #[serde(default)]
    pub rules: Vec<Spanned<StudyRuleFile>>,
}

/// `[canonical]`: the canonical transmittance study's design.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CanonicalFile {
    pub profiles: Option<Spanned<Vec<Spanned<String>>>>,
    pub estimators: Option<Spanned<Vec<Spanned<String>>>>,
    pub res: Option<Spanned<i64>>,
    pub rows: Option<Spanned<Vec<Spanned<i64>>>>,
    pub columns: Option<Spanned<Vec<Spanned<i64>>>>,
    pub t: Option<Spanned<Vec<Spanned<toml::Value>>>>,
    pub r: Option<Spanned<Vec<Spanned<toml::Value>>>>,
    pub modes: Option<Spanned<Vec<Spanned<String>>>>,
    pub estimates: Option<Spanned<i64>>,
    pub lookups: Option<Spanned<i64>>,
    pub budget: Option<Spanned<i64>>,
}

/// `[[stoprule.rules]]`: one rule, as a profile plus switch overrides.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudyRuleFile {
    pub label: Spanned<String>,
    pub profile: Spanned<String>,
    #[serde(default)]
    pub switches: BTreeMap<Spanned<String>, Spanned<toml::Value>>,
}

/// `[[configs]]`: one labelled method configuration.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConfigFile {
    pub label: Spanned<String>,
    /// One profile, or …
    pub profile: Option<Spanned<String>>,
    /// … several: one configuration per profile, labelled `label@profile`.
    pub profiles: Option<Spanned<Vec<Spanned<String>>>>,
    /// Run only on these scenes of the selection (default: all).
    pub scenes: Option<Spanned<Vec<Spanned<String>>>>,
    pub pov_version: Option<Spanned<String>>,
    #[serde(default)]
    pub set: BTreeMap<Spanned<String>, Spanned<toml::Value>>,
    #[serde(default)]
    pub switches: BTreeMap<Spanned<String>, Spanned<toml::Value>>,
    /// `engine = "povray"`: the cells are rendered by a POV-Ray binary
    /// instead of the model (docs/engine.md §5).
    pub engine: Option<Spanned<String>>,
    /// The engine's binary: `povray` (searched on PATH) by default, or a
    /// path.
    pub binary: Option<Spanned<String>>,
}

/// `[[sweeps]]`: one base configuration run at several values of one
/// keyword; each value is a configuration labelled `label/value`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    pub label: Spanned<String>,
    pub profile: Option<Spanned<String>>,
    pub profiles: Option<Spanned<Vec<Spanned<String>>>>,
    pub scenes: Option<Spanned<Vec<Spanned<String>>>>,
    pub pov_version: Option<Spanned<String>>,
    #[serde(default)]
    pub set: BTreeMap<Spanned<String>, Spanned<toml::Value>>,
    #[serde(default)]
    pub switches: BTreeMap<Spanned<String>, Spanned<toml::Value>>,
    pub keyword: Spanned<String>,
    pub values: Spanned<Vec<Spanned<toml::Value>>>,
    /// As in `[[configs]]`: every point of the sweep is rendered by the
    /// engine (docs/engine.md §5).
    pub engine: Option<Spanned<String>>,
    /// As in `[[configs]]`: the engine's binary.
    pub binary: Option<Spanned<String>>,
}

/// A configuration of an experiment.
///
/// Its identity is what ran: its base label(s) as the file writes them
/// plus the profile it ran under. The cell label is generated from both,
/// `BASE@PROFILE` (e.g. `m1-s2,16@pov-3.8`), so that it stays true in
/// every file whatever `--profile` substitutes (docs/experiment-format.md,
/// "Labels and identity").
#[derive(Clone, Debug, PartialEq)]
pub struct ConfigEntry {
    /// The cell label, `BASE@PROFILE`: unique within the experiment.
    pub label: String,
    /// The base labels this configuration stands for, in file order: one,
    /// or several when configurations coincided after an override.
    pub bases: Vec<String>,
    pub method: MethodConfig,
    /// The sweep this configuration belongs to and its value there.
    pub sweep: Option<SweepPoint>,
    /// The scenes it runs on, when restricted.
    pub scenes: Option<Vec<String>>,
    /// Set when a renderer binary, not the model, runs the cells
    /// (`engine = "povray"`); the profile then only predicts its draws.
    pub engine: Option<EngineSpec>,
}

/// The engines a configuration may name.
pub const ENGINES: &[&str] = &["povray"];

/// An engine configuration: which binary renders its cells, and where
/// that was said (for the exit-2 message when the binary is unusable).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct EngineSpec {
    /// The engine's name, one of [`ENGINES`].
    pub name: String,
    /// The binary as given: a path, or a name searched on PATH.
    pub binary: String,
    /// Where the binary was given: file, line, column and field.
    pub file: String,
    pub line: usize,
    pub column: usize,
    pub field: String,
}

impl EngineSpec {
    /// An input error at the place that named the binary.
    pub fn error(&self, message: impl Into<String>) -> InputError {
        InputError {
            file: self.file.clone(),
            line: self.line,
            column: self.column,
            field: self.field.clone(),
            message: message.into(),
            allowed: None,
        }
    }
}

impl ConfigEntry {
    /// A configuration with base label `base`, labelled from its profile.
    pub(crate) fn new(
        base: String,
        method: MethodConfig,
        sweep: Option<SweepPoint>,
        scenes: Option<Vec<String>>,
    ) -> ConfigEntry {
        let mut c = ConfigEntry {
            label: String::new(),
            bases: vec![base],
            method,
            sweep,
            scenes,
            engine: None,
        };
        c.relabel();
        c
    }

    /// Makes this an engine configuration, labelled `BASE@ENGINE`.
    pub fn set_engine(&mut self, engine: Option<EngineSpec>) {
        self.engine = engine;
        self.relabel();
    }

    /// True when this configuration runs on scene `name`.
    pub fn runs_on(&self, name: &str) -> bool {
        self.scenes
            .as_ref()
            .is_none_or(|s| s.iter().any(|x| x == name))
    }

    /// The base label: the file's label without the profile, or the base
    /// labels of coinciding configurations joined by `+`.
    pub fn base(&self) -> String {
        self.bases.join("+")
    }

    /// The text the cell seeds derive from: the first base label. Seeds
    /// do not depend on the profile, so that one configuration under two
    /// profiles sees the same random streams (common random numbers: a
    /// profile comparison is paired), and a configuration that coincided
    /// with others keeps the streams of its first base.
    pub fn seed_label(&self) -> &str {
        &self.bases[0]
    }

    /// Regenerates the label (and the sweep id) from the bases and the
    /// profile that runs.
    fn relabel(&mut self) {
        let profile = match &self.engine {
            Some(e) => e.name.as_str(),
            None => self.method.profile.name(),
        };
        self.label = format!("{}@{profile}", self.base());
        if let Some(sw) = &mut self.sweep {
            sw.id = format!("{}@{profile}", sw.base);
        }
    }

    /// What decides whether two configurations coincide: everything but
    /// the labels.
    fn same_run(&self, other: &ConfigEntry) -> bool {
        self.method.profile == other.method.profile
            && self.engine == other.engine
            && self.same_but_profile(other)
    }

    /// True when the two differ at most in their labels and profile.
    fn same_but_profile(&self, other: &ConfigEntry) -> bool {
        let (a, b) = (&self.method, &other.method);
        a.pov_version == b.pov_version
            && a.settings == b.settings
            && a.switches == b.switches
            && self.scenes == other.scenes
            && match (&self.sweep, &other.sweep) {
                (None, None) => true,
                (Some(a), Some(b)) => {
                    a.base == b.base && a.keyword == b.keyword && a.value == b.value
                }
                _ => false,
            }
    }
}

/// A configuration's place in a sweep.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SweepPoint {
    /// The sweep's identity, `BASE@PROFILE`: one line of points.
    pub id: String,
    /// The sweep's label as the file writes it.
    pub base: String,
    pub keyword: String,
    pub value: String,
}

/// The character that joins a base label to its generated profile part.
pub const PROFILE_SEPARATOR: char = '@';

/// A checked experiment, ready to plan.
#[derive(Clone, Debug)]
pub struct Experiment {
    pub name: String,
    pub description: String,
    /// Where it was read from (`<embedded: …>` for built-in ones).
    pub source: String,
    /// FNV-1a hash of the file's text, for the manifest.
    pub file_hash: String,
    pub seed: u64,
    pub trials: usize,
    /// Timing batches per cell.
    pub batches: usize,
    /// CPU seconds the timing phase may spend, in total
    /// (`crate::experiment::timing`); 0 measures no time.
    pub timing_budget: f64,
    pub max_samples_per_ray: Option<u64>,
    pub scenes: Vec<Scene>,
    pub configs: Vec<ConfigEntry>,
    /// Set when the file is an isolation study (`[stoprule]`); then
    /// `scenes` and `configs` are empty.
    pub study: Option<StudySpec>,
    /// Set when the file is the canonical transmittance study
    /// (`[canonical]`); then `scenes` and `configs` are empty.
    pub canonical: Option<CanonicalSpec>,
    /// Stability notes; non-empty makes the run write stability.csv.
    pub stability: Vec<StabilityNote>,
}

/// Upper limits that keep a run bounded.
pub const MAX_TRIALS: i64 = 10_000_000;

/// The largest timing budget an experiment or `--timing-budget` may ask
/// for, in CPU seconds (an hour).
pub const MAX_TIMING_BUDGET_S: f64 = 3600.0;

fn span<T>(s: &Spanned<T>) -> Option<Range<usize>> {
    Some(s.span())
}

/// A TOML value as the text `MediaSettings::set` or `Switches::set` takes.
/// The method numbers `profile` runs, for an error's allowed values.
fn methods_of(profile: ProfileId) -> String {
    crate::sampling::Method::ALL
        .iter()
        .filter(|m| profile.check_method(m.number() as i64).is_ok())
        .map(|m| m.number().to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

fn value_text(v: &toml::Value) -> Option<String> {
    match v {
        toml::Value::Integer(i) => Some(i.to_string()),
        toml::Value::Float(f) => Some(format!("{f}")),
        toml::Value::Boolean(b) => Some(b.to_string()),
        toml::Value::String(s) => Some(s.clone()),
        toml::Value::Array(a) => {
            let parts: Option<Vec<String>> = a.iter().map(value_text).collect();
            parts.map(|p| p.join(","))
        }
        _ => None,
    }
}

/// Text that is safe in a label and a file name.
fn label_safe(s: &str) -> bool {
    label_chars(s) && !s.contains('/')
}

/// Text that is safe in a generated label, which joins a written label
/// and a sweep value with `/`.
fn label_chars(s: &str) -> bool {
    !s.is_empty()
        && s.chars().all(|c| {
            c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.' | ',' | '/' | '+' | '@')
        })
}

struct Builder<'a> {
    src: Source<'a>,
    dir: PathBuf,
    /// An embedded experiment: its scene files are embedded too
    /// ([`super::EMBEDDED_SCENE_FILES`]).
    embedded: bool,
}

type Res<T> = Result<T, InputError>;

impl Builder<'_> {
    fn err<T>(
        &self,
        at: Option<Range<usize>>,
        field: &str,
        msg: impl Into<String>,
        allowed: Option<String>,
    ) -> Res<T> {
        Err(self.src.error(at, field, msg, allowed))
    }

    fn method(
        &self,
        field: &str,
        profile: &Spanned<String>,
        version: &Option<Spanned<String>>,
        set: &BTreeMap<Spanned<String>, Spanned<toml::Value>>,
        switches: &BTreeMap<Spanned<String>, Spanned<toml::Value>>,
    ) -> Res<MethodConfig> {
        let p: ProfileId = match profile.get_ref().parse() {
            Ok(p) => p,
            Err(_) => {
                let allowed = ProfileId::ALL.map(|p| p.name()).join(", ");
                return self.err(
                    span(profile),
                    &format!("{field}.profile"),
                    format!("unknown profile `{}`", profile.get_ref()),
                    Some(allowed),
                );
            }
        };
        let mut cfg = MethodConfig::new(p);
        if let Some(v) = version {
            cfg.pov_version = match v.get_ref().parse::<PovVersion>() {
                Ok(v) => v,
                Err(e) => {
                    return self.err(
                        span(v),
                        &format!("{field}.pov_version"),
                        e,
                        Some("3.1, 3.5, 3.7, ... or none".into()),
                    )
                }
            };
        }
        cfg.settings = self.settings(field, set)?;
        if let Some((_, v)) = set.iter().find(|(k, _)| k.get_ref() == "method") {
            if let Err(e) = p.check_method(cfg.settings.method.unwrap_or(1)) {
                return self.err(
                    span(v),
                    &format!("{field}.set.method"),
                    e,
                    Some(methods_of(p)),
                );
            }
        }
        for (k, v) in switches {
            let key = k.get_ref();
            let text = value_text(v.get_ref()).unwrap_or_default();
            if let Err(e) = cfg.profile.switches().set(key, &text) {
                return self.err(
                    span(k),
                    &format!("{field}.switches.{key}"),
                    e.message,
                    Some(e.allowed),
                );
            }
            cfg.switches.insert(key.clone(), text);
        }
        Ok(cfg)
    }

    /// A configuration's `engine` and `binary`: `engine = "povray"`, with
    /// `binary` any non-empty path or name (default `povray`). Whether the
    /// binary runs is checked when a run starts, so that listing or
    /// parsing an experiment needs no binary.
    fn engine(
        &self,
        field: &str,
        engine: &Option<Spanned<String>>,
        binary: &Option<Spanned<String>>,
    ) -> Res<Option<EngineSpec>> {
        let Some(e) = engine else {
            if let Some(bin) = binary {
                return self.err(
                    span(bin),
                    &format!("{field}.binary"),
                    "`binary` names the binary of an engine: give `engine = \"povray\"` too",
                    None,
                );
            }
            return Ok(None);
        };
        if !ENGINES.contains(&e.get_ref().as_str()) {
            return self.err(
                span(e),
                &format!("{field}.engine"),
                format!("unknown engine `{}`", e.get_ref().escape_debug()),
                Some(ENGINES.join(", ")),
            );
        }
        let (text, at, f) = match binary {
            Some(bin) => (bin.get_ref().clone(), span(bin), format!("{field}.binary")),
            None => ("povray".to_string(), span(e), format!("{field}.engine")),
        };
        if text.trim().is_empty() || text.contains('\0') {
            return self.err(
                at,
                &f,
                "the engine's binary must be a non-empty path or command name",
                Some("povray, or a path such as /opt/pov/bin/povray".into()),
            );
        }
        let loc = self.src.error(at, &f, "", None);
        Ok(Some(EngineSpec {
            name: e.get_ref().clone(),
            binary: text,
            file: loc.file,
            line: loc.line,
            column: loc.column,
            field: loc.field,
        }))
    }

    /// The profile names of a configuration: `profile` or `profiles`
    /// (exactly one of them).
    fn profile_list(
        &self,
        field: &str,
        at: Option<Range<usize>>,
        one: &Option<Spanned<String>>,
        many: &Option<Spanned<Vec<Spanned<String>>>>,
    ) -> Res<Vec<Spanned<String>>> {
        match (one, many) {
            (Some(p), None) => Ok(vec![p.clone()]),
            (None, Some(list)) if !list.get_ref().is_empty() => Ok(list.get_ref().clone()),
            (None, Some(list)) => self.err(
                span(list),
                &format!("{field}.profiles"),
                "the list is empty",
                None,
            ),
            _ => {
                let allowed = ProfileId::ALL.map(|p| p.name()).join(", ");
                self.err(
                    at,
                    field,
                    "give exactly one of `profile` or `profiles`",
                    Some(allowed),
                )
            }
        }
    }

    /// A configuration's scene restriction, checked against the selection.
    fn scene_list(
        &self,
        field: &str,
        list: &Option<Spanned<Vec<Spanned<String>>>>,
        selected: &[Scene],
    ) -> Res<Option<Vec<String>>> {
        let Some(list) = list else {
            return Ok(None);
        };
        let mut out = Vec::new();
        for n in list.get_ref() {
            if !selected.iter().any(|s| &s.name == n.get_ref()) {
                let names = selected
                    .iter()
                    .map(|s| s.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ");
                return self.err(
                    span(n),
                    &format!("{field}.scenes"),
                    format!(
                        "scene `{}` is not in the experiment's selection",
                        n.get_ref()
                    ),
                    Some(names),
                );
            }
            out.push(n.get_ref().clone());
        }
        Ok(Some(out))
    }

    fn settings(
        &self,
        field: &str,
        set: &BTreeMap<Spanned<String>, Spanned<toml::Value>>,
    ) -> Res<MediaSettings> {
        let mut s = MediaSettings::default();
        for (k, v) in set {
            let key = k.get_ref();
            if !KEYWORDS.iter().any(|(kw, _)| kw == key) {
                let allowed = KEYWORDS
                    .iter()
                    .map(|(k, _)| *k)
                    .collect::<Vec<_>>()
                    .join(", ");
                return self.err(
                    span(k),
                    &format!("{field}.set.{key}"),
                    format!("unknown sampling keyword `{key}`"),
                    Some(allowed),
                );
            }
            let text = match value_text(v.get_ref()) {
                Some(t) => t,
                None => {
                    return self.err(
                        span(v),
                        &format!("{field}.set.{key}"),
                        "expected a number or an array of numbers",
                        None,
                    )
                }
            };
            if let Err(e) = s.set(key, &text) {
                return self.err(
                    span(v),
                    &format!("{field}.set.{key}"),
                    e.message,
                    Some(e.allowed),
                );
            }
            let mut one = MediaSettings::default();
            let _ = one.set(key, &text);
            if let Err(e) = one.check_universal() {
                return self.err(
                    span(v),
                    &format!("{field}.set.{key}"),
                    e.to_string(),
                    Some(
                        KEYWORDS
                            .iter()
                            .find(|(k, _)| k == key)
                            .map(|(_, a)| a.to_string())
                            .unwrap_or_default(),
                    ),
                );
            }
        }
        Ok(s)
    }

    fn study(&self, f: &Spanned<StopRuleFile>) -> Res<StudySpec> {
        let sr = f.get_ref();
        for (field, at, empty) in [
            (
                "stoprule.families",
                sr.families.span(),
                sr.families.get_ref().is_empty(),
            ),
            (
                "stoprule.n_opt",
                sr.n_opt.span(),
                sr.n_opt.get_ref().is_empty(),
            ),
            (
                "stoprule.samples",
                sr.samples.span(),
                sr.samples.get_ref().is_empty(),
            ),
            (
                "stoprule.confidence",
                sr.confidence.span(),
                sr.confidence.get_ref().is_empty(),
            ),
        ] {
            if empty {
                return self.err(Some(at), field, "the list is empty", None);
            }
        }
        let number = |v: &toml::Value| match v {
            toml::Value::Integer(i) => Some(*i as f64),
            toml::Value::Float(f) => Some(*f),
            _ => None,
        };
        let mut families = Vec::new();
        for fam in sr.families.get_ref() {
            match fam.get_ref().parse::<Family>() {
                Ok(x) => families.push(x),
                Err(e) => {
                    return self.err(
                        span(fam),
                        "stoprule.families",
                        e,
                        Some(Family::ALL.map(|f| f.name()).join(", ")),
                    )
                }
            }
        }
        let mut n_opt = Vec::new();
        for n in sr.n_opt.get_ref() {
            let v = number(n.get_ref()).unwrap_or(f64::NAN);
            if !(v.is_finite() && v > 0.0) {
                return self.err(
                    span(n),
                    "stoprule.n_opt",
                    "expected a positive number",
                    Some("numbers > 0".into()),
                );
            }
            n_opt.push(v);
        }
        let mut samples = Vec::new();
        for pair in sr.samples.get_ref() {
            match pair.get_ref().as_slice() {
                &[min, max] if min >= 1 && max > min && max <= 1_000_000 => {
                    samples.push((min as u32, max as u32))
                }
                _ => {
                    return self.err(
                        span(pair),
                        "stoprule.samples",
                        "expected [min, max] with 1 <= min < max <= 1000000",
                        Some("[[2, 100], [5, 100], ...]".into()),
                    )
                }
            }
        }
        let mut confidence = Vec::new();
        for c in sr.confidence.get_ref() {
            let v = number(c.get_ref()).unwrap_or(f64::NAN);
            if !(v > 0.0 && v < 1.0) {
                return self.err(
                    span(c),
                    "stoprule.confidence",
                    "expected a number between 0 and 1",
                    Some("numbers between 0 and 1, exclusive".into()),
                );
            }
            confidence.push(v);
        }
        let mut rules: Vec<StudyRule> = Vec::new();
        for (i, r) in sr.rules.iter().enumerate() {
            let r = r.get_ref();
            let field = format!("stoprule.rules[{i}]");
            let label = r.label.get_ref();
            if !label_safe(label) || label.contains(',') {
                return self.err(
                    span(&r.label),
                    &format!("{field}.label"),
                    format!(
                        "label `{}` has characters outside letters, digits and - _ . +",
                        label.escape_debug()
                    ),
                    None,
                );
            }
            if rules.iter().any(|x| &x.label == label) {
                return self.err(
                    span(&r.label),
                    &format!("{field}.label"),
                    format!("label `{label}` is used twice"),
                    None,
                );
            }
            let method = self.method(&field, &r.profile, &None, &BTreeMap::new(), &r.switches)?;
            rules.push(StudyRule {
                label: label.clone(),
                method,
            });
        }
        if rules.is_empty() {
            return self.err(
                span(f),
                "stoprule.rules",
                "a study needs at least one [[stoprule.rules]]",
                None,
            );
        }
        Ok(StudySpec {
            families,
            n_opt,
            samples,
            confidence,
            rules,
        })
    }

    fn canonical(&self, f: &Spanned<CanonicalFile>) -> Res<CanonicalSpec> {
        use crate::canonical::{GridSpec, Mode, Profile};
        let cf = f.get_ref();
        let mut spec = CanonicalSpec::default();
        let number = |v: &toml::Value| match v {
            toml::Value::Integer(i) => Some(*i as f64),
            toml::Value::Float(f) => Some(*f),
            _ => None,
        };
        let nonempty = |empty: bool, at: Range<usize>, field: &str| -> Res<()> {
            if empty {
                return self.err(Some(at), field, "the list is empty", None);
            }
            Ok(())
        };
        if let Some(list) = &cf.profiles {
            nonempty(list.get_ref().is_empty(), list.span(), "canonical.profiles")?;
            spec.profiles.clear();
            for p in list.get_ref() {
                match p.get_ref().parse::<Profile>() {
                    Ok(x) if !spec.profiles.contains(&x) => spec.profiles.push(x),
                    Ok(_) => return self.err(span(p), "canonical.profiles", "listed twice", None),
                    Err(e) => {
                        return self.err(
                            span(p),
                            "canonical.profiles",
                            e,
                            Some(Profile::ALL.map(|p| p.name()).join(", ")),
                        )
                    }
                }
            }
        }
        if let Some(list) = &cf.estimators {
            nonempty(
                list.get_ref().is_empty(),
                list.span(),
                "canonical.estimators",
            )?;
            spec.estimators.clear();
            for e in list.get_ref() {
                match crate::transmittance::entry(e.get_ref()) {
                    Some(x) if !spec.estimators.contains(&x.name) => spec.estimators.push(x.name),
                    Some(_) => {
                        return self.err(span(e), "canonical.estimators", "listed twice", None)
                    }
                    None => {
                        return self.err(
                            span(e),
                            "canonical.estimators",
                            format!("unknown estimator `{}`", e.get_ref()),
                            Some(crate::transmittance::names()),
                        )
                    }
                }
            }
        }
        if let Some(list) = &cf.modes {
            nonempty(list.get_ref().is_empty(), list.span(), "canonical.modes")?;
            spec.modes.clear();
            for m in list.get_ref() {
                match m.get_ref().parse::<Mode>() {
                    Ok(x) if !spec.modes.contains(&x) => spec.modes.push(x),
                    Ok(_) => return self.err(span(m), "canonical.modes", "listed twice", None),
                    Err(e) => {
                        return self.err(
                            span(m),
                            "canonical.modes",
                            e,
                            Some("one-sample, equal-cost".into()),
                        )
                    }
                }
            }
        }
        let int =
            |v: &Option<Spanned<i64>>, field: &str, lo: i64, hi: i64, default: i64| -> Res<i64> {
                match v {
                    None => Ok(default),
                    Some(x) if (lo..=hi).contains(x.get_ref()) => Ok(*x.get_ref()),
                    Some(x) => self.err(
                        span(x),
                        field,
                        format!("{} is out of range", x.get_ref()),
                        Some(format!("an integer from {lo} to {hi}")),
                    ),
                }
            };
        let mut grid = GridSpec {
            res: int(&cf.res, "canonical.res", 2, 999, 9)? as usize,
            ..GridSpec::default()
        };
        for (list, field, out) in [
            (&cf.rows, "canonical.rows", &mut grid.rows),
            (&cf.columns, "canonical.columns", &mut grid.columns),
        ] {
            if let Some(list) = list {
                nonempty(list.get_ref().is_empty(), list.span(), field)?;
                for v in list.get_ref() {
                    let i = *v.get_ref();
                    if i < 0 || i as usize >= grid.res || out.contains(&(i as usize)) {
                        return self.err(
                            span(v),
                            field,
                            format!("{i} is not a new index of a {0} × {0} map", grid.res),
                            Some(format!("distinct integers from 0 to {}", grid.res - 1)),
                        );
                    }
                    out.push(i as usize);
                }
            }
        }
        for (list, field, lo_open, hi, out) in [
            (&cf.t, "canonical.t", 0.0, 1.0, &mut grid.t),
            (&cf.r, "canonical.r", 0.0, 1e6, &mut grid.r),
        ] {
            if let Some(list) = list {
                nonempty(list.get_ref().is_empty(), list.span(), field)?;
                for v in list.get_ref() {
                    let x = number(v.get_ref()).unwrap_or(f64::NAN);
                    if !(x > lo_open && x < hi) {
                        return self.err(
                            span(v),
                            field,
                            "out of range",
                            Some(format!("numbers in ({lo_open}, {hi})")),
                        );
                    }
                    out.push(x);
                }
            }
        }
        if !grid.t.is_empty() && !grid.columns.is_empty() {
            return self.err(
                span(f),
                "canonical.columns",
                "give `columns` or `t`, not both",
                None,
            );
        }
        if !grid.r.is_empty() && !grid.rows.is_empty() {
            return self.err(
                span(f),
                "canonical.rows",
                "give `rows` or `r`, not both",
                None,
            );
        }
        spec.grid = grid;
        spec.estimates = int(&cf.estimates, "canonical.estimates", 2, 100_000_000, 1024)? as u64;
        spec.lookups = int(&cf.lookups, "canonical.lookups", 1, 10_000_000_000, 16384)? as u64;
        spec.budget = int(
            &cf.budget,
            "canonical.budget",
            1,
            1 << 40,
            spec.budget as i64,
        )? as u64;
        Ok(spec)
    }

    fn scenes(&self, f: &Spanned<ScenesFile>) -> Res<Vec<Scene>> {
        let sel = f.get_ref();
        let mut out: Vec<Scene> = Vec::new();
        let all = catalogue::all()?;
        let push = |out: &mut Vec<Scene>, s: Scene| {
            if !out.iter().any(|o| o.name == s.name) {
                out.push(s);
            }
        };
        if sel.all {
            for s in &all {
                push(&mut out, s.clone());
            }
        }
        for n in &sel.names {
            match all.iter().find(|s| &s.name == n.get_ref()) {
                Some(s) => push(&mut out, s.clone()),
                None => {
                    return self.err(
                        span(n),
                        "scenes.names",
                        format!("no catalogue scene `{}`", n.get_ref()),
                        Some(catalogue::names().join(", ")),
                    )
                }
            }
        }
        for t in &sel.tags {
            let matching: Vec<&Scene> = all
                .iter()
                .filter(|s| s.tags.contains(t.get_ref()))
                .collect();
            if matching.is_empty() {
                let mut tags: Vec<&str> = all
                    .iter()
                    .flat_map(|s| s.tags.iter().map(String::as_str))
                    .collect();
                tags.sort_unstable();
                tags.dedup();
                return self.err(
                    span(t),
                    "scenes.tags",
                    format!("no catalogue scene has tag `{}`", t.get_ref()),
                    Some(tags.join(", ")),
                );
            }
            for s in matching {
                push(&mut out, s.clone());
            }
        }
        for file in &sel.files {
            let embedded = super::EMBEDDED_SCENE_FILES
                .iter()
                .find(|(p, _)| self.embedded && p == file.get_ref());
            let s = match embedded {
                Some((p, text)) => {
                    let stem = Path::new(p)
                        .file_stem()
                        .map(|s| s.to_string_lossy().into_owned())
                        .unwrap_or_default();
                    crate::scene::format::parse_scene(
                        &format!("<embedded: experiments/{p}>"),
                        text,
                        &stem,
                    )?
                }
                None => {
                    let path = self.dir.join(file.get_ref());
                    // A file that cannot be opened is this experiment's error (its
                    // line and field); a scene file with an error of its own is
                    // reported at that file's line.
                    if let Err(e) = std::fs::File::open(&path) {
                        return self.err(
                            span(file),
                            "scenes.files",
                            format!("cannot read the scene file {}: {e}", path.display()),
                            Some("a scene file's path, relative to the experiment file".into()),
                        );
                    }
                    catalogue::load_file(&path)?
                }
            };
            if out.iter().any(|o| o.name == s.name) {
                return self.err(
                    span(file),
                    "scenes.files",
                    format!("a scene named `{}` is already selected", s.name),
                    None,
                );
            }
            out.push(s);
        }
        for x in &sel.exclude {
            if !all.iter().any(|s| &s.name == x.get_ref())
                && !out.iter().any(|s| &s.name == x.get_ref())
            {
                return self.err(
                    span(x),
                    "scenes.exclude",
                    format!("no scene `{}` to exclude", x.get_ref()),
                    None,
                );
            }
            out.retain(|s| &s.name != x.get_ref());
        }
        if out.is_empty() {
            return self.err(
                span(f),
                "scenes",
                "the selection is empty",
                Some("names = [...], tags = [...], files = [...] or all = true".into()),
            );
        }
        Ok(out)
    }
}

/// FNV-1a-64 of a text, as 16 hex digits.
pub fn text_hash(text: &str) -> String {
    let mut h: u64 = 0xCBF2_9CE4_8422_2325;
    for &b in text.as_bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01B3);
    }
    format!("{h:016x}")
}

impl Experiment {
    /// Parses and checks an experiment. `file` names it in messages;
    /// `dir` is where its relative scene files live.
    pub fn parse(
        file: &str,
        text: &str,
        dir: &Path,
        default_name: &str,
    ) -> Result<Experiment, InputError> {
        let src = Source::new(file, text);
        let f: ExperimentFile = toml::from_str(text).map_err(|e| src.from_toml(&e))?;
        let b = Builder {
            src,
            dir: dir.to_path_buf(),
            embedded: file.starts_with("<embedded: "),
        };
        let name = match &f.name {
            Some(n) if label_safe(n.get_ref()) && !n.get_ref().contains('/') => n.get_ref().clone(),
            Some(n) => {
                return b.err(
                    span(n),
                    "name",
                    "names use letters, digits, '-', '_' and '.' only",
                    None,
                )
            }
            None => default_name.to_string(),
        };
        let positive =
            |v: &Option<Spanned<i64>>, field: &str, default: i64, max: i64| -> Res<i64> {
                match v {
                    None => Ok(default),
                    Some(s) if (1..=max).contains(s.get_ref()) => Ok(*s.get_ref()),
                    Some(s) => b.err(
                        span(s),
                        field,
                        format!("{} is out of range", s.get_ref()),
                        Some(format!("an integer from 1 to {max}")),
                    ),
                }
            };
        let default_trials = if f.stoprule.is_some() { 20_000 } else { 256 };
        let trials = positive(&f.trials, "trials", default_trials, MAX_TRIALS)? as usize;
        let batches = positive(&f.batches, "batches", 10, 1000)? as usize;
        let timing_budget = match &f.timing_budget {
            None => super::timing::DEFAULT_BUDGET_S,
            Some(s) if (0.0..=MAX_TIMING_BUDGET_S).contains(s.get_ref()) => *s.get_ref(),
            Some(s) => {
                return b.err(
                    span(s),
                    "timing_budget",
                    format!("{} is out of range", s.get_ref()),
                    Some(format!(
                        "CPU seconds from 0 (no timing) to {MAX_TIMING_BUDGET_S}, e.g. 2.0"
                    )),
                )
            }
        };
        let seed = match &f.seed {
            None => 1,
            Some(s) if *s.get_ref() >= 0 => *s.get_ref() as u64,
            Some(s) => {
                return b.err(
                    span(s),
                    "seed",
                    "the seed must not be negative",
                    Some("an integer >= 0".into()),
                )
            }
        };
        let max_samples_per_ray = match &f.max_samples_per_ray {
            None => None,
            Some(_) => {
                Some(positive(&f.max_samples_per_ray, "max_samples_per_ray", 1, i64::MAX)? as u64)
            }
        };
        if let Some(sr) = &f.stoprule {
            let clash = [
                ("canonical", f.canonical.as_ref().map(|c| c.span())),
                ("scenes", f.scenes.as_ref().map(|s| s.span())),
                ("configs", f.configs.first().map(|c| c.span())),
                ("sweeps", f.sweeps.first().map(|c| c.span())),
                ("stability", f.stability.first().map(|c| c.span())),
                (
                    "max_samples_per_ray",
                    f.max_samples_per_ray.as_ref().map(|c| c.span()),
                ),
            ];
            for (field, at) in clash {
                if let Some(at) = at {
                    return b.err(
                        Some(at),
                        field,
                        format!("`{field}` has no meaning in a [stoprule] study"),
                        Some(
                            "a [stoprule] table alone, or scenes and configurations without it"
                                .into(),
                        ),
                    );
                }
            }
            let study = b.study(sr)?;
            return Ok(Experiment {
                name,
                description: f.description.clone().unwrap_or_default(),
                source: file.to_string(),
                file_hash: text_hash(text),
                seed,
                trials,
                batches,
                timing_budget,
                max_samples_per_ray: None,
                scenes: Vec::new(),
                configs: Vec::new(),
                study: Some(study),
                canonical: None,
                stability: Vec::new(),
            });
        }
        if let Some(cf) = &f.canonical {
            let clash = [
                ("scenes", f.scenes.as_ref().map(|s| s.span())),
                ("configs", f.configs.first().map(|c| c.span())),
                ("sweeps", f.sweeps.first().map(|c| c.span())),
                ("stability", f.stability.first().map(|c| c.span())),
                (
                    "max_samples_per_ray",
                    f.max_samples_per_ray.as_ref().map(|c| c.span()),
                ),
                ("trials", f.trials.as_ref().map(|c| c.span())),
                ("batches", f.batches.as_ref().map(|c| c.span())),
            ];
            for (field, at) in clash {
                if let Some(at) = at {
                    return b.err(
                        Some(at),
                        field,
                        format!("`{field}` has no meaning in a [canonical] study"),
                        Some("name, description, seed and a [canonical] table".into()),
                    );
                }
            }
            let spec = b.canonical(cf)?;
            return Ok(Experiment {
                name,
                description: f.description.clone().unwrap_or_default(),
                source: file.to_string(),
                file_hash: text_hash(text),
                seed,
                trials,
                batches,
                timing_budget,
                max_samples_per_ray: None,
                scenes: Vec::new(),
                configs: Vec::new(),
                study: None,
                canonical: Some(spec),
                stability: Vec::new(),
            });
        }
        let Some(scenes_file) = &f.scenes else {
            return b.err(
                Some(0..0),
                "scenes",
                "the experiment has no [scenes] table",
                Some(
                    "[scenes] with names, tags, files or all = true; or a [stoprule] study".into(),
                ),
            );
        };
        let scenes = b.scenes(scenes_file)?;
        let mut configs: Vec<ConfigEntry> = Vec::new();
        // A base label is the file's own name for a configuration; the
        // profile part (`@PROFILE`) is generated, and `+` joins the bases
        // of configurations that coincide after an override.
        let check_label = |label: &Spanned<String>,
                           field: &str,
                           configs: &Vec<ConfigEntry>,
                           entry: &ConfigEntry|
         -> Res<()> {
            let text = label.get_ref();
            // The written label may not hold `/` (it would break the
            // scene/label cell id and paths; a sweep's generated label adds
            // `/value` itself), nor `@` and `+`, which the generated
            // identity uses.
            if !label_safe(text) || text.contains(['@', '+']) {
                return b.err(
                    span(label),
                    field,
                    format!(
                        "label `{}` has characters outside letters, digits and - _ . , \
                         (the profile part `@PROFILE` is generated from the profile that runs)",
                        text.escape_debug()
                    ),
                    None,
                );
            }
            if configs.iter().any(|c| c.label == entry.label) {
                return b.err(
                    span(label),
                    field,
                    format!(
                        "label `{text}` is used twice under profile {}",
                        entry.method.profile
                    ),
                    None,
                );
            }
            if let Some(c) = configs
                .iter()
                .find(|c| c.bases == entry.bases && !c.same_but_profile(entry))
            {
                return b.err(
                    span(label),
                    field,
                    format!(
                        "label `{}` names two different configurations (as {} and as {}): a base label \
                         is one configuration, whatever profile it runs under",
                        entry.base(),
                        c.label,
                        entry.label
                    ),
                    None,
                );
            }
            Ok(())
        };
        for (i, cf) in f.configs.iter().enumerate() {
            let c = cf.get_ref();
            let field = format!("configs[{i}]");
            let profiles = b.profile_list(&field, span(cf), &c.profile, &c.profiles)?;
            let scenes_on = b.scene_list(&field, &c.scenes, &scenes)?;
            let engine = b.engine(&field, &c.engine, &c.binary)?;
            for p in &profiles {
                let method = b.method(&field, p, &c.pov_version, &c.set, &c.switches)?;
                let mut entry =
                    ConfigEntry::new(c.label.get_ref().clone(), method, None, scenes_on.clone());
                entry.set_engine(engine.clone());
                check_label(&c.label, &format!("{field}.label"), &configs, &entry)?;
                configs.push(entry);
            }
        }
        for (i, s) in f.sweeps.iter().enumerate() {
            let s = s.get_ref();
            let field = format!("sweeps[{i}]");
            let profiles = b.profile_list(&field, span(&s.label), &s.profile, &s.profiles)?;
            let scenes_on = b.scene_list(&field, &s.scenes, &scenes)?;
            let engine = b.engine(&field, &s.engine, &s.binary)?;
            let kw = s.keyword.get_ref();
            if !KEYWORDS.iter().any(|(k, _)| k == kw) {
                let allowed = KEYWORDS
                    .iter()
                    .map(|(k, _)| *k)
                    .collect::<Vec<_>>()
                    .join(", ");
                return b.err(
                    span(&s.keyword),
                    &format!("{field}.keyword"),
                    format!("unknown sampling keyword `{kw}`"),
                    Some(allowed),
                );
            }
            if s.values.get_ref().is_empty() {
                return b.err(
                    span(&s.values),
                    &format!("{field}.values"),
                    "a sweep needs at least one value",
                    None,
                );
            }
            for p in &profiles {
                let base = b.method(&field, p, &s.pov_version, &s.set, &s.switches)?;
                for v in s.values.get_ref() {
                    let text = match value_text(v.get_ref()) {
                        Some(t) => t,
                        None => {
                            return b.err(
                                span(v),
                                &format!("{field}.values"),
                                "expected a number or an array of numbers",
                                None,
                            )
                        }
                    };
                    let mut method = base.clone();
                    if let Err(e) = method.settings.set(kw, &text) {
                        return b.err(
                            span(v),
                            &format!("{field}.values"),
                            e.message,
                            Some(e.allowed),
                        );
                    }
                    let mut one = MediaSettings::default();
                    let _ = one.set(kw, &text);
                    if let Err(e) = one.check_universal() {
                        return b.err(span(v), &format!("{field}.values"), e.to_string(), None);
                    }
                    if let Some(m) = one.method {
                        if let Err(e) = method.profile.check_method(m) {
                            return b.err(
                                span(v),
                                &format!("{field}.values"),
                                e,
                                Some(methods_of(method.profile)),
                            );
                        }
                    }
                    let base = s.label.get_ref().clone();
                    let mut entry = ConfigEntry::new(
                        format!("{base}/{text}"),
                        method,
                        Some(SweepPoint {
                            id: String::new(),
                            base,
                            keyword: kw.clone(),
                            value: text,
                        }),
                        scenes_on.clone(),
                    );
                    entry.set_engine(engine.clone());
                    check_label(&s.label, &format!("{field}.label"), &configs, &entry)?;
                    configs.push(entry);
                }
            }
        }
        if configs.is_empty() {
            return b.err(
                Some(0..0),
                "configs",
                "the experiment has no [[configs]] and no [[sweeps]]",
                None,
            );
        }
        let mut stability = Vec::new();
        for (i, n) in f.stability.iter().enumerate() {
            let nf = n.get_ref();
            let field = format!("stability[{i}]");
            let kind = nf.kind.get_ref();
            if kind != "pov-defect" && kind != "method-limit" {
                return b.err(
                    span(&nf.kind),
                    &format!("{field}.kind"),
                    format!("unknown kind `{kind}`"),
                    Some("pov-defect, method-limit".into()),
                );
            }
            let mut profiles = Vec::new();
            for p in &nf.profiles {
                match p.get_ref().parse::<ProfileId>() {
                    Ok(id) => profiles.push(id),
                    Err(e) => return b.err(span(p), &format!("{field}.profiles"), e, None),
                }
            }
            let mut methods = Vec::new();
            for m in &nf.methods {
                if crate::sampling::Method::from_number(*m.get_ref()).is_none() {
                    let all = crate::sampling::Method::ALL
                        .iter()
                        .map(|m| m.number().to_string())
                        .collect::<Vec<_>>()
                        .join(", ");
                    return b.err(
                        span(m),
                        &format!("{field}.methods"),
                        "not a method number of the estimator registry",
                        Some(all),
                    );
                }
                methods.push(*m.get_ref() as u8);
            }
            if nf.issues.is_empty() {
                return b.err(
                    span(n),
                    &format!("{field}.issues"),
                    "a note names the issues it expects",
                    Some(StabilityNote::ISSUES.join(", ")),
                );
            }
            let mut issues = Vec::new();
            for is in &nf.issues {
                if !StabilityNote::ISSUES.contains(&is.get_ref().as_str()) {
                    return b.err(
                        span(is),
                        &format!("{field}.issues"),
                        format!("unknown issue `{}`", is.get_ref()),
                        Some(StabilityNote::ISSUES.join(", ")),
                    );
                }
                issues.push(is.get_ref().clone());
            }
            for sname in &nf.scenes {
                if !scenes.iter().any(|s| &s.name == sname) {
                    return b.err(
                        span(n),
                        &format!("{field}.scenes"),
                        format!("scene `{sname}` is not in the experiment's selection"),
                        None,
                    );
                }
            }
            stability.push(StabilityNote {
                scenes: nf.scenes.clone(),
                profiles,
                methods,
                configs: nf.configs.clone(),
                issues,
                kind: kind.clone(),
                behaviour: nf.behaviour.clone(),
                verified: nf.verified,
            });
        }
        Ok(Experiment {
            name,
            description: f.description.clone().unwrap_or_default(),
            source: file.to_string(),
            file_hash: text_hash(text),
            seed,
            trials,
            batches,
            timing_budget,
            max_samples_per_ray,
            scenes,
            configs,
            study: None,
            canonical: None,
            stability,
        })
    }

    /// Reads an experiment file from disk.
    pub fn load(path: &Path) -> Result<Experiment, InputError> {
        let shown = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| InputError {
            file: shown.clone(),
            line: 0,
            column: 0,
            field: String::new(),
            message: format!("cannot read the experiment file: {e}"),
            allowed: None,
        })?;
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "experiment".into());
        let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        Experiment::parse(&shown, &text, &dir, &stem)
    }

    /// A hash of the experiment as it will run, after command-line
    /// overrides: seed, trials, batches, sample cap, every scene's
    /// definition and every configuration (not the file's path or text).
    pub fn plan_hash(&self) -> String {
        text_hash(&format!(
            "{:?}",
            (
                self.seed,
                self.trials,
                self.batches,
                self.max_samples_per_ray,
                &self.scenes,
                &self.configs
            )
        ))
    }

    /// Substitutes `profile` in every configuration. Labels are generated
    /// again (`BASE@PROFILE`), so they name the profile that runs, and
    /// configurations that coincide under it (the same settings, switches,
    /// `#version`, scenes and sweep point, once the profile is the same)
    /// become one configuration, run once, whose label names every base
    /// label it stands for (`a+b@PROFILE`).
    pub fn substitute_profile(&mut self, profile: ProfileId) {
        let mut merged: Vec<ConfigEntry> = Vec::with_capacity(self.configs.len());
        for mut c in std::mem::take(&mut self.configs) {
            c.method.profile = profile;
            c.method
                .switches
                .retain(|k, _| SWITCHES.iter().any(|s| s.name == k));
            match merged.iter_mut().find(|m| m.same_run(&c)) {
                Some(m) => {
                    for b in c.bases {
                        if !m.bases.contains(&b) {
                            m.bases.push(b);
                        }
                    }
                }
                None => merged.push(c),
            }
        }
        for c in &mut merged {
            c.relabel();
        }
        self.configs = merged;
    }

    /// Keeps only scenes named in `names` and (if any) tagged with one of
    /// `tags`. An empty result is an error.
    pub fn filter_scenes(&mut self, names: &[String], tags: &[String]) -> Result<(), String> {
        if self.study.is_some() || self.canonical.is_some() {
            if names.is_empty() && tags.is_empty() {
                return Ok(());
            }
            return Err(format!(
                "--scenes/--tags: experiment {} is a [stoprule] or [canonical] study and has no scenes",
                self.name
            ));
        }
        if !names.is_empty() {
            for n in names {
                if !self.scenes.iter().any(|s| &s.name == n) {
                    return Err(format!(
                        "--scenes: `{n}` is not in experiment {} (allowed: {})",
                        self.name,
                        self.scenes
                            .iter()
                            .map(|s| s.name.as_str())
                            .collect::<Vec<_>>()
                            .join(", ")
                    ));
                }
            }
            self.scenes.retain(|s| names.contains(&s.name));
        }
        if !tags.is_empty() {
            self.scenes
                .retain(|s| s.tags.iter().any(|t| tags.contains(t)));
        }
        if self.scenes.is_empty() {
            return Err(format!(
                "the scene selection of experiment {} is empty after --scenes/--tags",
                self.name
            ));
        }
        Ok(())
    }
}
