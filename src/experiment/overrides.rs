//! Command-line overrides of an experiment (`--profile`, `--seed`,
//! `--trials`, `--scenes`, `--tags`; for a one-off run also the options
//! that shape its configurations, [`Shape`]) and the one rule that
//! decides where a run writes when `--out` is absent.
//!
//! Overrides are part of a result's identity: they are applied here, in
//! one place, recorded in manifest.json (`overrides`) and printed at the
//! top of report.html, report.md and compare.md. A run with overrides
//! writes to `results/NAME+KEY=VALUE…`, never to `results/NAME`, so it
//! never replaces the results of the experiment as written
//! (docs/experiment-format.md, "Where a run writes").

pub use super::oneoff::Shape;
use super::spec::EngineSpec;
use super::{Experiment, Shard};
use crate::sampling::ProfileId;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The overrides of one run.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Overrides {
    pub profile: Option<ProfileId>,
    pub seed: Option<u64>,
    pub trials: Option<usize>,
    pub scenes: Vec<String>,
    pub tags: Vec<String>,
    /// `--engine povray` or `--engine povray=PATH`: the binary of every
    /// engine configuration, or, in an experiment without one, every
    /// configuration rendered by that binary ([`Overrides::apply`]).
    pub engine: Option<String>,
    /// A one-off run's `--pov-version`, `--methods`, `--set` and
    /// `--switch` (applied by [`super::oneoff::experiment`]).
    pub shape: Shape,
}

/// The longest results-directory name made from overrides; past it the
/// overrides are named by their hash.
const MAX_DIR_NAME: usize = 120;

impl Overrides {
    /// True when the experiment runs as written.
    pub fn is_empty(&self) -> bool {
        self.pairs().is_empty()
    }

    /// The overrides as (flag without dashes, value) pairs, in the fixed
    /// order profile, seed, trials, scenes, tags, then a one-off run's
    /// pov-version, methods, set, switch ([`Shape::pairs`]).
    pub fn pairs(&self) -> Vec<(&'static str, String)> {
        let mut v = Vec::new();
        if let Some(p) = self.profile {
            v.push(("profile", p.name().to_string()));
        }
        if let Some(s) = self.seed {
            v.push(("seed", s.to_string()));
        }
        if let Some(t) = self.trials {
            v.push(("trials", t.to_string()));
        }
        if !self.scenes.is_empty() {
            v.push(("scenes", self.scenes.join(",")));
        }
        if !self.tags.is_empty() {
            v.push(("tags", self.tags.join(",")));
        }
        if let Some(e) = &self.engine {
            v.push(("engine", e.clone()));
        }
        v.extend(self.shape.pairs());
        v
    }

    /// The overrides as manifest.json records them: flag → value (the
    /// values of a repeated flag, `--set` or `--switch`, joined by a
    /// space in command-line order).
    pub fn to_map(&self) -> BTreeMap<String, String> {
        let mut m: BTreeMap<String, String> = BTreeMap::new();
        for (k, v) in self.pairs() {
            m.entry(format!("--{k}"))
                .and_modify(|x| {
                    x.push(' ');
                    x.push_str(&v);
                })
                .or_insert(v);
        }
        m
    }

    /// Applies the overrides to `e`. Configurations that coincide under a
    /// substituted profile become one ([`Experiment::substitute_profile`]).
    pub fn apply(&self, e: &mut Experiment) -> Result<(), String> {
        if let Some(s) = self.seed {
            e.seed = s;
        }
        if let Some(t) = self.trials {
            e.trials = t;
        }
        if let Some(p) = self.profile {
            e.substitute_profile(p);
        }
        if let Some(text) = &self.engine {
            substitute_engine(e, &parse_engine(text)?)?;
        }
        e.filter_scenes(&self.scenes, &self.tags)
    }

    /// Where a run of experiment `name` writes when `--out` is absent:
    /// `ROOT/NAME` for the experiment as written and whole, else
    /// `ROOT/NAME` followed by `+KEY=VALUE` for every override in the
    /// order of [`Overrides::pairs`] and `+shard=IofN` for a shard (e.g.
    /// `results/nightly-quick+profile=corrected+trials=64`). A name longer
    /// than 120 characters becomes `NAME+overrides-HASH`, the hash of the
    /// same text. One-off runs without an experiment file follow the same
    /// rule under the name they report.
    pub fn default_dir(&self, root: &Path, name: &str, shard: Option<Shard>) -> PathBuf {
        let mut dir = name.to_string();
        for (k, v) in self.pairs() {
            dir.push_str(&format!("+{k}={v}"));
        }
        if let Some(s) = shard {
            dir.push_str(&format!("+shard={}of{}", s.index, s.count));
        }
        if dir.len() > MAX_DIR_NAME {
            dir = format!("{name}+overrides-{}", super::spec::text_hash(&dir));
        }
        root.join(dir)
    }
}

/// `--engine`'s value: `povray` (the binary `povray` on PATH) or
/// `povray=PATH`.
pub fn parse_engine(text: &str) -> Result<EngineSpec, String> {
    let (name, binary) = match text.split_once('=') {
        Some((n, b)) => (n, b),
        None => (text, "povray"),
    };
    let allowed = super::spec::ENGINES.join(", ");
    if !super::spec::ENGINES.contains(&name) {
        return Err(format!(
            "--engine `{text}`: unknown engine `{name}` (allowed: {allowed}; e.g. --engine povray=/opt/pov/bin/povray)"
        ));
    }
    if binary.trim().is_empty() {
        return Err(format!(
            "--engine `{text}`: the binary must be a non-empty path or command name, e.g. --engine povray=/opt/pov/bin/povray"
        ));
    }
    Ok(EngineSpec {
        name: name.to_string(),
        binary: binary.to_string(),
        file: "--engine".into(),
        line: 0,
        column: 0,
        field: "--engine".into(),
    })
}

/// Puts `engine` in every engine configuration of `e`, or, when `e` has
/// none, in every configuration.
fn substitute_engine(e: &mut Experiment, engine: &EngineSpec) -> Result<(), String> {
    let any = e.configs.iter().any(|c| c.engine.is_some());
    for c in &mut e.configs {
        if !any || c.engine.is_some() {
            c.set_engine(Some(engine.clone()));
        }
    }
    for (i, c) in e.configs.iter().enumerate() {
        if let Some(d) = e.configs[..i].iter().find(|d| d.label == c.label) {
            return Err(format!(
                "--engine: configurations {} and {} would both be labelled {} (they differ only in their profile, which an engine does not run)",
                d.base(),
                c.base(),
                c.label
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_with_overrides_never_write_where_the_plain_run_writes() {
        let root = Path::new("results");
        let none = Overrides::default();
        assert_eq!(
            none.default_dir(root, "nightly-quick", None),
            root.join("nightly-quick")
        );
        let o = Overrides {
            profile: Some(ProfileId::Corrected),
            trials: Some(64),
            scenes: vec!["absemit".into(), "grad".into()],
            ..Default::default()
        };
        assert_eq!(
            o.default_dir(root, "nightly-quick", None),
            root.join("nightly-quick+profile=corrected+trials=64+scenes=absemit,grad")
        );
        let shard = Some(Shard { index: 2, count: 4 });
        assert_eq!(
            none.default_dir(root, "nightly", shard),
            root.join("nightly+shard=2of4")
        );
        let long = Overrides {
            scenes: (0..40).map(|i| format!("scene{i}")).collect(),
            ..Default::default()
        };
        let d = long.default_dir(root, "nightly", None);
        let name = d.file_name().unwrap().to_string_lossy().into_owned();
        assert!(
            name.starts_with("nightly+overrides-") && name.len() < 40,
            "{name}"
        );
    }
}
