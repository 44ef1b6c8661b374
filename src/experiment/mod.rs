//! Experiments: the file format, the plan of cells, seeds, and the runner.
//!
//! experiment spec → plan (cells, seeds) → trials → per-cell accumulators.

pub mod external;
pub mod oneoff;
pub mod overrides;
pub mod plan;
pub mod runner;
pub mod spec;
pub mod timing;
pub mod truth;
pub mod warnings;

/// Trial seeds (a foundation module, shared with the coverage study).
pub use crate::seed;

pub use overrides::Overrides;
pub use plan::{CellPlan, CellStatus, Columns, RunPlan, Shard};
pub use spec::{ConfigEntry, Experiment, MAX_TRIALS};

/// An experiment file embedded in the binary.
pub struct Embedded {
    pub name: &'static str,
    pub path: &'static str,
    pub text: &'static str,
}

macro_rules! embedded {
    ($($name:literal),* $(,)?) => {
        &[$(Embedded {
            name: $name,
            path: concat!("experiments/", $name, ".toml"),
            text: include_str!(concat!("../../experiments/", $name, ".toml")),
        }),*]
    };
}

/// The experiments shipped with mediabench; `nightly-quick` is what
/// `mediabench run` runs without arguments.
pub const EMBEDDED: &[Embedded] = embedded![
    "nightly-quick",
    "nightly",
    "defaults",
    "error-vs-time",
    "stiff",
    "stoprule",
    "canonical",
    "modern",
    "proposals",
    "povray"
];

/// Scene files the embedded experiments name (`[scenes] files`), embedded
/// with them: path relative to experiments/, and text.
pub const EMBEDDED_SCENE_FILES: &[(&str, &str)] = &[
    (
        "stiff/dense1e12.toml",
        include_str!("../../experiments/stiff/dense1e12.toml"),
    ),
    (
        "stiff/tenuous300.toml",
        include_str!("../../experiments/stiff/tenuous300.toml"),
    ),
    (
        "stiff/spot64.toml",
        include_str!("../../experiments/stiff/spot64.toml"),
    ),
    (
        "stiff/chroma1e6.toml",
        include_str!("../../experiments/stiff/chroma1e6.toml"),
    ),
];

/// The embedded experiments.
pub fn embedded() -> &'static [Embedded] {
    EMBEDDED
}

/// Parses an embedded experiment by name.
pub fn load_embedded(name: &str) -> Option<Result<Experiment, crate::input::InputError>> {
    EMBEDDED.iter().find(|e| e.name == name).map(|e| {
        Experiment::parse(
            &format!("<embedded: {}>", e.path),
            e.text,
            std::path::Path::new("experiments"),
            e.name,
        )
    })
}

/// An experiment file path, or the name of an embedded experiment.
pub fn resolve(arg: &str) -> Result<Experiment, crate::input::InputError> {
    let path = std::path::Path::new(arg);
    if path.is_file() || arg.ends_with(".toml") || arg.contains('/') {
        return Experiment::load(path);
    }
    load_embedded(arg).unwrap_or_else(|| {
        Err(crate::input::InputError {
            file: arg.to_string(),
            line: 0,
            column: 0,
            field: String::new(),
            message: "no experiment file at this path, and no embedded experiment has this name"
                .into(),
            allowed: Some(
                EMBEDDED
                    .iter()
                    .map(|e| e.name)
                    .collect::<Vec<_>>()
                    .join(", "),
            ),
        })
    })
}
