//! One-off runs: `mediabench run SCENE...` runs a scene file or a
//! catalogue scene under the default configurations (methods 1, 2 and 3
//! at the profile's defaults plus the nightly's common settings), shaped
//! by `--methods`, `--set`, `--switch` and `--pov-version`. Each test
//! reads back from summary.csv and manifest.json which configurations
//! ran, and where.

mod common;
use common::{mediabench as mb, mediabench_ok as ok};
use std::collections::BTreeSet;
use std::path::Path;

/// The default set's base labels, in order.
const DEFAULT_BASES: [&str; 10] = [
    "m1",
    "m1-s2,16",
    "m1-s1,16-c.99",
    "m1-i10-s4",
    "m2",
    "m2-s2,16",
    "m2-s1,16-c.99",
    "m2-s4-j1",
    "m3",
    "m3-aa4-t.01",
];

/// A scene file of the user's own: a homogeneous absorbing and emitting box.
const MY_SCENE: &str = r#"
description = "my own fog box"
tags = ["smooth"]
[ray]
origin = [0, 0, -1]
direction = [0, 0, 1]
[container]
shape = "box"
min = [-1, -1, 0]
max = [1, 1, 2]
[[media]]
absorption = 0.7
emission = 0.4
"#;

/// summary.csv as (header, rows).
fn summary(dir: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut r = csv::Reader::from_path(dir.join("summary.csv")).unwrap();
    let h = r.headers().unwrap().iter().map(str::to_string).collect();
    let rows = r
        .records()
        .map(|x| x.unwrap().iter().map(str::to_string).collect())
        .collect();
    (h, rows)
}

fn column(table: &(Vec<String>, Vec<Vec<String>>), name: &str) -> Vec<String> {
    let i = table.0.iter().position(|c| c == name).unwrap();
    table.1.iter().map(|r| r[i].clone()).collect()
}

fn manifest(dir: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(dir.join("manifest.json")).unwrap()).unwrap()
}

/// The configuration labels the manifest records, in order.
fn manifest_labels(m: &serde_json::Value) -> Vec<String> {
    m["configs"]
        .as_array()
        .expect("manifest.json lists the configurations")
        .iter()
        .map(|c| c["label"].as_str().unwrap().to_string())
        .collect()
}

/// `bases` under the nightly's profiles, pov-3.8 first.
fn under_nightly_profiles(bases: &[&str]) -> Vec<String> {
    ["pov-3.8", "corrected"]
        .iter()
        .flat_map(|p| bases.iter().map(move |b| format!("{b}@{p}")))
        .collect()
}

fn set(v: Vec<String>) -> BTreeSet<String> {
    v.into_iter().collect()
}

#[test]
fn a_scene_file_runs_under_the_default_configurations() {
    let d = common::scratch("oneoff", "file");
    std::fs::write(d.join("mine.toml"), MY_SCENE).unwrap();
    let o = ok(&["run", "mine.toml", "--threads", "1"], &d);
    // Without overrides: results/oneoff-NAME, NAME the scene's.
    let dir = d.join("results/oneoff-mine");
    assert!(dir.is_dir(), "{}", String::from_utf8_lossy(&o.stdout));
    let m = manifest(&dir);
    let expected = under_nightly_profiles(&DEFAULT_BASES);
    assert_eq!(manifest_labels(&m), expected);
    assert_eq!(m["experiment_source"], "<one-off: mine.toml>");
    assert_eq!(m["overrides"], serde_json::json!({}));
    // The nightly's seed and trials.
    assert_eq!(m["trials_per_cell"], 256);
    assert_eq!(m["master_seed"], 20261213);
    let s = summary(&dir);
    assert_eq!(set(column(&s, "scene")), set(vec!["mine".into()]));
    assert_eq!(set(column(&s, "config")), set(expected));
    assert!(column(&s, "status").iter().all(|x| x == "ok"));
    // Methods 1, 2 and 3 all ran.
    assert_eq!(
        set(column(&s, "method")),
        set(vec!["1".into(), "2".into(), "3".into()])
    );
}

#[test]
fn a_catalogue_name_runs_under_the_default_configurations() {
    let d = common::scratch("oneoff", "catalogue");
    ok(&["run", "absemit", "spot8", "--trials", "8"], &d);
    let dir = d.join("results/oneoff-absemit,spot8+trials=8");
    let m = manifest(&dir);
    assert_eq!(manifest_labels(&m), under_nightly_profiles(&DEFAULT_BASES));
    let s = summary(&dir);
    assert_eq!(
        set(column(&s, "scene")),
        set(vec!["absemit".into(), "spot8".into()])
    );
    assert_eq!(s.1.len(), 2 * 20);
    // Each generated configuration sets exactly the keywords its label
    // names (summary.csv's settings column).
    let cfg = column(&s, "config");
    let settings = column(&s, "settings");
    for (c, st) in cfg.iter().zip(&settings) {
        let want = match c.split('@').next().unwrap() {
            "m1" => "method=1",
            "m1-s2,16" => "samples=2,16 method=1",
            "m1-s1,16-c.99" => "samples=1,16 method=1 confidence=0.99",
            "m1-i10-s4" => "intervals=10 samples=4 method=1",
            "m2" => "method=2",
            "m2-s2,16" => "samples=2,16 method=2",
            "m2-s1,16-c.99" => "samples=1,16 method=2 confidence=0.99",
            "m2-s4-j1" => "samples=4 method=2 jitter=1",
            "m3" => "method=3",
            "m3-aa4-t.01" => "method=3 aa_level=4 aa_threshold=0.01",
            other => panic!("unexpected configuration {other}"),
        };
        assert_eq!(st, want, "{c}");
    }
}

#[test]
fn set_shapes_every_configuration_and_its_label() {
    let d = common::scratch("oneoff", "set");
    ok(
        &[
            "run",
            "absemit",
            "--set",
            "intervals=5",
            "--set",
            "samples=4",
            "--methods",
            "1",
            "--trials",
            "8",
        ],
        &d,
    );
    let dir = d.join("results/oneoff-absemit+trials=8+methods=1+set=intervals=5+set=samples=4");
    let m = manifest(&dir);
    assert_eq!(m["overrides"]["--set"], "intervals=5 samples=4");
    // m1 and m1-s2,16 coincide under samples=4 and run once.
    assert_eq!(
        manifest_labels(&m),
        under_nightly_profiles(&["m1-i5-s4", "m1-i5-s4-c.99"])
    );
    let s = summary(&dir);
    for st in column(&s, "settings") {
        assert!(
            st.starts_with("intervals=5 samples=4 method=1"),
            "settings {st}"
        );
    }
}

#[test]
fn switch_overrides_are_recorded_with_every_configuration() {
    let d = common::scratch("oneoff", "switch");
    ok(
        &[
            "run",
            "absemit",
            "--switch",
            "chi2=exact",
            "--methods",
            "1",
            "--trials",
            "8",
        ],
        &d,
    );
    let dir = d.join("results/oneoff-absemit+trials=8+methods=1+switch=chi2=exact");
    let m = manifest(&dir);
    assert_eq!(m["overrides"]["--switch"], "chi2=exact");
    let configs = m["configs"].as_array().unwrap();
    assert_eq!(configs.len(), 8);
    for c in configs {
        assert_eq!(c["switches"]["chi2"], "exact", "{c}");
    }
    // A switch the profile's table does not have is bad input.
    let bad = mb(&["run", "absemit", "--switch", "nope=1"], &d);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("nope"));
}

#[test]
fn pov_version_declares_the_scenes_version() {
    let d = common::scratch("oneoff", "version");
    ok(
        &[
            "run",
            "absemit",
            "--pov-version",
            "3.1",
            "--methods",
            "2",
            "--trials",
            "8",
        ],
        &d,
    );
    let dir = d.join("results/oneoff-absemit+trials=8+pov-version=3.1+methods=2");
    let s = summary(&dir);
    assert_eq!(set(column(&s, "pov_version")), set(vec!["3.1".into()]));
    let m = manifest(&dir);
    for c in m["configs"].as_array().unwrap() {
        assert_eq!(c["pov_version"], "3.1");
    }
    // Without it the scenes declare none, as the nightly's.
    ok(&["run", "absemit", "--methods", "2", "--trials", "8"], &d);
    let s = summary(&d.join("results/oneoff-absemit+trials=8+methods=2"));
    assert_eq!(set(column(&s, "pov_version")), set(vec!["none".into()]));
}

#[test]
fn methods_keep_the_listed_methods() {
    let d = common::scratch("oneoff", "methods");
    ok(
        &[
            "run",
            "absemit",
            "--methods",
            "1,3",
            "--profile",
            "pov-3.7.0",
            "--trials",
            "8",
        ],
        &d,
    );
    let dir = d.join("results/oneoff-absemit+profile=pov-3.7.0+trials=8+methods=1,3");
    let s = summary(&dir);
    assert_eq!(set(column(&s, "method")), set(vec!["1".into(), "3".into()]));
    let want: Vec<String> = [
        "m1",
        "m1-s2,16",
        "m1-s1,16-c.99",
        "m1-i10-s4",
        "m3",
        "m3-aa4-t.01",
    ]
    .iter()
    .map(|b| format!("{b}@pov-3.7.0"))
    .collect();
    assert_eq!(manifest_labels(&manifest(&dir)), want);
    assert_eq!(set(column(&s, "config")), set(want));
    // 9 is no registered estimator (4 to 8 are the whole-ray estimators).
    for bad in ["9", "x", "0"] {
        let o = mb(&["run", "absemit", "--methods", bad], &d);
        assert_eq!(o.status.code(), Some(2), "--methods {bad}");
        assert!(String::from_utf8_lossy(&o.stderr).contains("--methods"));
    }
}

#[test]
fn run_tells_scene_files_from_experiment_files() {
    let d = common::scratch("oneoff", "classify");
    // An experiment file still runs as an experiment, --scenes filtering it.
    std::fs::write(
        d.join("exp.toml"),
        "name = \"mine\"\ntrials = 8\n[scenes]\nnames = [\"absemit\", \"grad\"]\n[[configs]]\nlabel = \"m1\"\nprofile = \"pov-3.8\"\n[configs.set]\nmethod = 1\n",
    )
    .unwrap();
    ok(&["run", "exp.toml", "--scenes", "grad"], &d);
    let s = summary(&d.join("results/mine+scenes=grad"));
    assert_eq!(column(&s, "cell"), ["grad/m1@pov-3.8"]);
    // --scenes outside the experiment's selection is still refused, and
    // the message points to the one-off run.
    let o = mb(&["run", "exp.toml", "--scenes", "fogspot"], &d);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("mediabench run fogspot"), "{err}");
    // A file that is neither: exit 2, naming the file, line and field.
    std::fs::write(d.join("neither.toml"), "# a comment\n\nshape = \"box\"\n").unwrap();
    let o = mb(&["run", "neither.toml"], &d);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("neither.toml:3:1: field `shape`") && err.contains("neither a scene file"),
        "{err}"
    );
    // A scene file with an experiment's field names it at its line.
    std::fs::write(d.join("mixed.toml"), format!("trials = 8\n{MY_SCENE}")).unwrap();
    let o = mb(&["run", "mixed.toml"], &d);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("mixed.toml:1:1: field `trials`"), "{err}");
    // A broken scene file reports the scene's own field.
    std::fs::write(
        d.join("broken.toml"),
        MY_SCENE.replace("absorption = 0.7", "absorption = \"lots\""),
    )
    .unwrap();
    let o = mb(&["run", "broken.toml"], &d);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("broken.toml:") && err.contains("absorption"),
        "{err}"
    );
    // Shaping options apply to one-off runs only, and the two kinds of
    // argument do not mix.
    for args in [
        &["run", "exp.toml", "--set", "intervals=5"][..],
        &["run", "--methods", "1"][..],
        &["run", "exp.toml", "absemit"][..],
        &["run", "absemit", "--set", "method=2"][..],
        &["run", "absemit", "absemit"][..],
    ] {
        let o = mb(args, &d);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
    }
    assert!(!d.join("results/mine").exists());
}
