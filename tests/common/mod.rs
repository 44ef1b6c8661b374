//! Shared helpers for the integration tests.
#![allow(dead_code)]

use mediabench::sampling::{MethodConfig, Plan, ProfileId, Seeded, Workspace};
use mediabench::scene::{catalogue, Scene};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A catalogue scene, which must parse.
pub fn scene(name: &str) -> Scene {
    catalogue::get(name)
        .unwrap_or_else(|| panic!("no catalogue scene {name}"))
        .unwrap_or_else(|e| panic!("{e}"))
}

/// A scene from TOML text.
pub fn scene_from(text: &str) -> Scene {
    mediabench::scene::format::parse_scene("<test>", text, "test").unwrap_or_else(|e| panic!("{e}"))
}

/// A configuration under `profile` with `#version 3.7` and `key=value`
/// settings.
pub fn config(profile: ProfileId, sets: &[(&str, &str)]) -> MethodConfig {
    let mut cfg = MethodConfig::new(profile);
    cfg.pov_version = "3.7".parse().unwrap();
    for (k, v) in sets {
        cfg.settings.set(k, v).unwrap();
    }
    cfg
}

/// Compiles, panicking with the message on failure.
pub fn plan(scene: &Scene, cfg: &MethodConfig) -> Plan {
    Plan::new(scene, cfg).unwrap_or_else(|e| panic!("{e}"))
}

/// `n` estimates with seeds derived from `seed`.
pub fn estimates(plan: &Plan, seed: u64, n: usize) -> Vec<mediabench::sampling::Estimate> {
    let mut ws = Workspace::new();
    let mut rng = Seeded::new(seed);
    (0..n).map(|_| plan.estimate(&mut rng, &mut ws)).collect()
}

/// A path under tests/fixtures.
pub fn fixture(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(rel)
}

/// A homogeneous box of length `len` along +z with absorption `sigma` and
/// emission `e` (grey).
pub fn homogeneous_box(sigma: f64, e: f64, len: f64) -> Scene {
    scene_from(&format!(
        r#"
        [ray]
        origin = [0, 0, -1]
        direction = [0, 0, 1]
        [container]
        shape = "box"
        min = [-1, -1, 0]
        max = [1, 1, {len}]
        [[media]]
        absorption = {sigma}
        emission = {e}
        "#
    ))
}

/// A fresh, empty scratch directory `mediabench-AREA-PID-NAME` under the
/// system's temporary directory.
pub fn scratch(area: &str, name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mediabench-{area}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs the mediabench binary with `args` in `dir`.
pub fn mediabench(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_mediabench"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap()
}

/// [`mediabench`], requiring success.
pub fn mediabench_ok(args: &[&str], dir: &Path) -> Output {
    let o = mediabench(args, dir);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

/// The `povray` binary on PATH, or None with a notice on stderr that the
/// test `test` is skipped (CI installs POV-Ray; a user's machine may not).
pub fn povray(test: &str) -> Option<PathBuf> {
    use std::io::Write;
    let found = mediabench::engine::find_binary("povray");
    if found.is_none() {
        let _ = writeln!(
            std::io::stderr(),
            "SKIPPED {test}: `povray` is not on PATH (apt-get install -y povray)"
        );
    }
    found
}
