//! The built-in catalogue: scene files embedded in the binary.
//!
//! Wherever a command takes SCENE it accepts a catalogue name or a path to
//! a scene file ([`resolve`]).

use super::format::parse_scene;
use super::Scene;
use crate::input::InputError;
use std::path::Path;

/// An embedded scene file: its catalogue name and its TOML text.
pub struct Entry {
    pub name: &'static str,
    pub path: &'static str,
    pub text: &'static str,
}

macro_rules! entries {
    ($($dir:literal / $name:literal),* $(,)?) => {
        &[$(Entry {
            name: $name,
            path: concat!("experiments/", $dir, "/", $name, ".toml"),
            text: include_str!(concat!("../../experiments/", $dir, "/", $name, ".toml")),
        }),*]
    };
}

/// Every embedded scene, in catalogue order.
pub const ENTRIES: &[Entry] = entries![
    "oracle" / "emit",
    "oracle" / "absemit",
    "oracle" / "grad",
    "oracle" / "scatter_point",
    "oracle" / "spot1soft",
    "oracle" / "spot8",
    "oracle" / "version",
    "catalogue" / "ramp",
    "catalogue" / "gradwrap",
    "catalogue" / "sphere",
    "catalogue" / "fog",
    "catalogue" / "stepbox",
    "catalogue" / "shell",
    "catalogue" / "bands",
    "catalogue" / "noise",
    "catalogue" / "spike",
    "catalogue" / "checker",
    "catalogue" / "overlap",
    "catalogue" / "chroma",
    "catalogue" / "dense1e3",
    "catalogue" / "dense1e6",
    "catalogue" / "tenuous",
    "catalogue" / "bright",
    "catalogue" / "sky",
    "catalogue" / "tiny",
    "catalogue" / "point1",
    "catalogue" / "spothard",
    "catalogue" / "cyl",
    "catalogue" / "mix",
    "catalogue" / "spot001",
    "catalogue" / "hglit",
    "catalogue" / "noiselit",
    "catalogue" / "fogspot",
];

/// The names of every catalogue scene.
pub fn names() -> Vec<&'static str> {
    ENTRIES.iter().map(|e| e.name).collect()
}

/// The catalogue scene `name`, parsed.
pub fn get(name: &str) -> Option<Result<Scene, InputError>> {
    ENTRIES
        .iter()
        .find(|e| e.name == name)
        .map(|e| parse_scene(&format!("<embedded: {}>", e.path), e.text, e.name))
}

/// Every catalogue scene, parsed. Embedded scenes are tested to parse, so
/// a failure here is a bug in the build, reported as an error all the same.
pub fn all() -> Result<Vec<Scene>, InputError> {
    ENTRIES
        .iter()
        .map(|e| parse_scene(&format!("<embedded: {}>", e.path), e.text, e.name))
        .collect()
}

/// Reads a scene file from disk.
pub fn load_file(path: &Path) -> Result<Scene, InputError> {
    let shown = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| InputError {
        file: shown.clone(),
        line: 0,
        column: 0,
        field: String::new(),
        message: format!("cannot read the scene file: {e}"),
        allowed: None,
    })?;
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "scene".into());
    parse_scene(&shown, &text, &stem)
}

/// The file name and TOML text of a scene argument (catalogue name or
/// file), when it can be read.
pub fn source_text(arg: &str) -> Option<(String, String)> {
    if let Some(e) = ENTRIES.iter().find(|e| e.name == arg) {
        return Some((e.path.to_string(), e.text.to_string()));
    }
    std::fs::read_to_string(arg)
        .ok()
        .map(|t| (arg.to_string(), t))
}

/// A catalogue name or a path to a scene file.
pub fn resolve(arg: &str) -> Result<Scene, InputError> {
    let path = Path::new(arg);
    let looks_like_path = arg.ends_with(".toml") || arg.contains('/') || arg.contains('\\');
    if looks_like_path || (path.is_file() && get(arg).is_none()) {
        return load_file(path);
    }
    get(arg).unwrap_or_else(|| {
        Err(InputError {
            file: arg.to_string(),
            line: 0,
            column: 0,
            field: String::new(),
            message: "no catalogue scene has this name, and it is not a scene file (.toml)".into(),
            allowed: Some(names().join(", ")),
        })
    })
}
