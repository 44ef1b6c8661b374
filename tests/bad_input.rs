//! Bad input gets a one-screen error naming the file, line and column, the
//! field and the allowed values, with exit code 2, and touches no output.
mod common;

use common::mediabench;
use std::path::PathBuf;

fn scratch(name: &str) -> PathBuf {
    common::scratch("bad", name)
}

/// Runs `show` on a scene file with `text`; returns (exit code, stderr).
fn show_scene(name: &str, text: &str) -> (i32, String) {
    let d = scratch(name);
    std::fs::write(d.join("s.toml"), text).unwrap();
    let o = mediabench(&["show", "s.toml"], &d);
    let _ = std::fs::remove_dir_all(&d);
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

const GOOD: &str = r#"[ray]
origin = [0, 0, -5]
direction = [0, 0, 1]
[container]
shape = "box"
min = [-2, -2, 0]
max = [2, 2, 1]
[[media]]
absorption = 0.5
emission = 0.8
"#;

#[test]
fn a_good_scene_file_is_accepted() {
    let (code, err) = show_scene("good", GOOD);
    assert_eq!(code, 0, "{err}");
}

#[test]
fn malformed_toml() {
    let (code, err) = show_scene(
        "malformed",
        &GOOD.replace("shape = \"box\"", "shape = \"box"),
    );
    assert_eq!(code, 2);
    assert!(err.contains("s.toml:5:"), "{err}");
}

#[test]
fn wrong_type() {
    let (code, err) = show_scene(
        "type",
        &GOOD.replace("absorption = 0.5", "absorption = \"thick\""),
    );
    assert_eq!(code, 2);
    assert!(
        err.contains("s.toml:9:") && err.contains("absorption") && err.contains("a colour"),
        "{err}"
    );
}

#[test]
fn unknown_key() {
    let (code, err) = show_scene("unknown", &GOOD.replace("emission = 0.8", "emision = 0.8"));
    assert_eq!(code, 2);
    assert!(
        err.contains("s.toml:10:") && err.contains("emision"),
        "{err}"
    );
    assert!(
        err.contains("allowed:") && err.contains("emission"),
        "{err}"
    );
}

#[test]
fn out_of_range_value() {
    let (code, err) = show_scene("range", &format!("{GOOD}[media.sampling]\nintervals = 0\n"));
    assert_eq!(code, 2);
    assert!(
        err.contains("s.toml:12:") && err.contains("media[0].sampling.intervals"),
        "{err}"
    );
    assert!(
        err.contains("At least one interval is needed in media."),
        "{err}"
    );
    let (code, err) = show_scene(
        "range2",
        &GOOD.replace("max = [2, 2, 1]", "max = [2, 2, -1]"),
    );
    assert_eq!(code, 2);
    assert!(err.contains("container.max"), "{err}");
}

#[test]
fn unknown_value_lists_the_allowed_ones() {
    let (code, err) = show_scene("shape", &GOOD.replace("\"box\"", "\"cube\""));
    assert_eq!(code, 2);
    assert!(
        err.contains("container.shape") && err.contains("box, sphere, atmosphere"),
        "{err}"
    );
}

#[test]
fn a_ray_that_misses_the_container() {
    let (code, err) = show_scene(
        "miss",
        &GOOD.replace("direction = [0, 0, 1]", "direction = [0, 0, -1]"),
    );
    assert_eq!(code, 2);
    assert!(
        err.contains("container") && err.contains("no media segment"),
        "{err}"
    );
}

#[test]
fn unknown_scene_name() {
    let d = scratch("name");
    let o = mediabench(&["show", "absemitt"], &d);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        err.contains("absemitt") && err.contains("allowed:") && err.contains("absemit"),
        "{err}"
    );
}

#[test]
fn bad_keywords_and_switches_on_the_command_line() {
    let d = scratch("cli");
    for (args, needle) in [
        (
            vec!["show", "absemit", "--set", "samples=0"],
            "At least one sample per interval",
        ),
        (
            vec!["show", "absemit", "--set", "method=9"],
            "Sample method choices are 1, 2, or 3.",
        ),
        (vec!["show", "absemit", "--set", "sample=4"], "allowed:"),
        (
            vec!["show", "absemit", "--switch", "chi2=cephes"],
            "pov | exact",
        ),
        (vec!["show", "absemit", "--profile", "pov-3.9"], "pov-3.8"),
        (vec!["replay", "absemit", "--pixels", "64"], "WxH"),
        (vec!["defaults", "--pov-version", "three"], "none"),
    ] {
        let o = mediabench(&args, &d);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

const GOOD_EXP: &str = r#"name = "e"
trials = 4
[scenes]
names = ["absemit"]
[[configs]]
label = "m1"
profile = "pov-3.8"
[configs.set]
method = 1
"#;

/// Runs `run` on an experiment file with `text` into `out`; returns (exit
/// code, stderr, whether `out` exists afterwards).
fn run_exp(name: &str, text: &str) -> (i32, String, bool) {
    let d = scratch(&format!("exp-{name}"));
    std::fs::write(d.join("e.toml"), text).unwrap();
    let o = mediabench(&["run", "e.toml", "--out", "out"], &d);
    let exists = d.join("out").exists();
    let _ = std::fs::remove_dir_all(&d);
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stderr).into_owned(),
        exists,
    )
}

#[test]
fn a_good_experiment_runs() {
    let (code, err, out) = run_exp("goodexp", GOOD_EXP);
    assert_eq!(code, 0, "{err}");
    assert!(out);
}

/// POV-Ray's parser refuses methods 4 to 8, so a POV-Ray profile (every
/// profile but `corrected`) with a whole-ray estimator is bad input: exit
/// 2 with the file, line and field, saying where those estimators run,
/// and nothing written; the corrected profile runs them.
#[test]
fn pov_profiles_refuse_the_whole_ray_estimators() {
    for profile in ["doc-3.6", "pov-3.6.1", "pov-3.7.0", "pov-3.8"] {
        for m in 4..=8 {
            let text = GOOD_EXP
                .replace("pov-3.8", profile)
                .replace("method = 1", &format!("method = {m}"));
            let (code, err, out) = run_exp(&format!("whole-{profile}-{m}"), &text);
            assert_eq!(code, 2, "{profile}/{m}: {err}");
            for n in [
                "e.toml:9:",
                "configs[0].set.method",
                "only under the corrected profile",
                "Sample method choices are 1, 2, or 3.",
            ] {
                assert!(err.contains(n), "{profile}/{m}: `{n}` missing from:\n{err}");
            }
            assert!(!out, "{profile}/{m}: an output directory was created");
        }
    }
    // A sweep of `method` names the value that is refused.
    let sweep = r#"name = "e"
trials = 4
[scenes]
names = ["absemit"]
[[sweeps]]
label = "m"
profiles = ["corrected", "pov-3.7.0"]
keyword = "method"
values = [1, 6]
"#;
    let (code, err, out) = run_exp("whole-sweep", sweep);
    assert_eq!(code, 2, "{err}");
    for n in [
        "e.toml:9:",
        "sweeps[0].values",
        "method 6 (marching)",
        "pov-3.7.0",
    ] {
        assert!(err.contains(n), "`{n}` missing from:\n{err}");
    }
    assert!(!out);
    let ok = GOOD_EXP
        .replace("pov-3.8", "corrected")
        .replace("method = 1", "method = 7\nsamples = 2");
    let (code, err, _) = run_exp("whole-corrected", &ok);
    assert_eq!(code, 0, "{err}");
}

#[test]
fn experiment_errors_name_file_line_field_and_touch_nothing() {
    let cases: &[(&str, String, &[&str])] = &[
        (
            "malformed",
            GOOD_EXP.replace("[scenes]", "[scenes"),
            &["e.toml:3:"],
        ),
        (
            "type",
            GOOD_EXP.replace("trials = 4", "trials = \"four\""),
            &["e.toml:2:", "trials"],
        ),
        (
            "unknown",
            GOOD_EXP.replace("trials = 4", "trails = 4"),
            &["e.toml:2:", "trails", "allowed:", "trials"],
        ),
        (
            "range",
            GOOD_EXP.replace("trials = 4", "trials = 0"),
            &["e.toml:2:", "trials", "from 1 to"],
        ),
        (
            "keyword",
            GOOD_EXP.replace("method = 1", "methd = 1"),
            &["e.toml:9:", "configs[0].set.methd", "allowed:", "method"],
        ),
        (
            "value",
            GOOD_EXP.replace("method = 1", "method = 9"),
            &["e.toml:9:", "Sample method choices are 1, 2, or 3."],
        ),
        (
            "profile",
            GOOD_EXP.replace("pov-3.8", "pov-3.9"),
            &["e.toml:7:", "configs[0].profile", "pov-3.8"],
        ),
        (
            "scene",
            GOOD_EXP.replace("\"absemit\"", "\"absemitt\""),
            &["e.toml:4:", "scenes.names", "allowed:", "absemit"],
        ),
        (
            "empty",
            GOOD_EXP.replace("names = [\"absemit\"]", "names = []"),
            &["e.toml:3:", "scenes", "empty"],
        ),
        (
            "switch",
            format!("{GOOD_EXP}[configs.switches]\nchi2 = \"cephes\"\n"),
            &["e.toml:11:", "chi2", "pov | exact"],
        ),
    ];
    for (name, text, needles) in cases {
        let (code, err, out) = run_exp(name, text);
        assert_eq!(code, 2, "{name}: {err}");
        for n in *needles {
            assert!(err.contains(n), "{name}: `{n}` missing from:\n{err}");
        }
        assert!(!out, "{name}: an output directory was created");
        assert!(err.lines().count() <= 6, "{name}: not one screen:\n{err}");
    }
}

#[test]
fn an_empty_selection_after_filters() {
    let d = scratch("filter");
    std::fs::write(d.join("e.toml"), GOOD_EXP).unwrap();
    let o = mediabench(
        &["run", "e.toml", "--tags", "no-such-tag", "--out", "out"],
        &d,
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("empty"));
    assert!(!d.join("out").exists());
}

#[test]
fn an_unwritable_output_directory_is_bad_input() {
    let d = scratch("unwritable");
    std::fs::write(d.join("e.toml"), GOOD_EXP).unwrap();
    std::fs::write(d.join("file"), "not a directory").unwrap();
    let o = mediabench(&["run", "e.toml", "--out", "file/out"], &d);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("cannot write results to file/out"), "{err}");
    assert_eq!(
        std::fs::read_to_string(d.join("file")).unwrap(),
        "not a directory"
    );
}

#[test]
fn trials_beyond_the_limit_exit_2_with_the_limit() {
    // The command line has the experiment file's limit. Without the check,
    // 99999999999 trials tried to allocate terabytes and aborted (134),
    // and 10000001 ran for minutes.
    let d = scratch("trials-limit");
    for t in ["99999999999", "10000001"] {
        let o = mediabench(
            &["run", "--scenes", "absemit", "--trials", t, "--out", "out"],
            &d,
        );
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "--trials {t}: {err}");
        assert!(
            err.contains("--trials") && err.contains("10000000"),
            "{err}"
        );
        assert!(!d.join("out").exists());
    }
    // The same limit from a file.
    let (code, err, out) = run_exp(
        "trials-file",
        &GOOD_EXP.replace("trials = 4", "trials = 10000001"),
    );
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("e.toml:2:") && err.contains("10000000"),
        "{err}"
    );
    assert!(!out);
}

#[test]
fn a_missing_scene_file_names_the_experiment_line_and_field() {
    let text = GOOD_EXP.replace(
        "names = [\"absemit\"]",
        "names = [\"absemit\"]\nfiles = [\"nowhere.toml\"]",
    );
    let (code, err, out) = run_exp("missing-scene", &text);
    assert_eq!(code, 2, "{err}");
    for needle in ["e.toml:5:", "scenes.files", "nowhere.toml"] {
        assert!(err.contains(needle), "`{needle}` missing from:\n{err}");
    }
    assert!(!out);
}

#[test]
fn labels_that_break_paths_or_lines_are_refused_and_commas_are_fine() {
    for (name, label) in [("slash", "m/1"), ("newline", "m\\n1"), ("nul", "m\\u00001")] {
        let text = GOOD_EXP.replace("label = \"m1\"", &format!("label = \"{label}\""));
        let (code, err, out) = run_exp(&format!("label-{name}"), &text);
        assert_eq!(code, 2, "{name}: {err}");
        assert!(
            err.contains("e.toml:6:") && err.contains("configs[0].label"),
            "{name}: {err}"
        );
        assert!(err.lines().count() <= 6, "{name}: not one screen:\n{err}");
        assert!(!out);
    }
    let sweep = format!(
        "{}[[sweeps]]\nlabel = \"a/b\"\nprofile = \"pov-3.8\"\nkeyword = \"samples\"\nvalues = [2, 4]\n",
        GOOD_EXP
    );
    let (code, err, _) = run_exp("label-sweep", &sweep);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("sweeps[0].label"), "{err}");
    let text = GOOD_EXP.replace("label = \"m1\"", "label = \"m1-s2,16\"");
    let (code, err, out) = run_exp("label-comma", &text);
    assert_eq!(code, 0, "{err}");
    assert!(out);
}

#[test]
fn values_povray_accepts_but_cannot_mean_run_with_a_warning() {
    // Negative variance (method 1) and negative jitter (method 2): POV-Ray
    // parses both without complaint, so they run, with a warning on stderr
    // and in manifest.json. Sensible values warn of nothing.
    let text = format!(
        "{}variance = -1\n[[configs]]\nlabel = \"m2\"\nprofile = \"pov-3.8\"\n[configs.set]\nmethod = 2\njitter = -5\n",
        GOOD_EXP
    );
    let d = scratch("odd-values");
    std::fs::write(d.join("e.toml"), &text).unwrap();
    let o = mediabench(&["run", "e.toml", "--out", "out"], &d);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{err}");
    let manifest = std::fs::read_to_string(d.join("out/manifest.json")).unwrap();
    let m: serde_json::Value = serde_json::from_str(&manifest).unwrap();
    let warnings: Vec<String> = m["warnings"]
        .as_array()
        .expect("a warnings list")
        .iter()
        .map(|w| w.as_str().unwrap().to_string())
        .collect();
    assert_eq!(warnings.len(), 2, "{warnings:?}");
    assert!(warnings[0].contains("`m1@") && warnings[0].contains("variance = -1"));
    assert!(warnings[1].contains("`m2@") && warnings[1].contains("jitter = -5"));
    for w in &warnings {
        assert!(err.contains(&format!("warning: {w}")), "{err}");
    }
    let summary = std::fs::read_to_string(d.join("out/summary.csv")).unwrap();
    assert_eq!(summary.matches(",ok,").count(), 2, "{summary}");

    std::fs::write(d.join("good.toml"), GOOD_EXP).unwrap();
    let o = mediabench(&["run", "good.toml", "--out", "good"], &d);
    assert_eq!(o.status.code(), Some(0));
    assert!(!String::from_utf8_lossy(&o.stderr).contains("warning"));
    let manifest = std::fs::read_to_string(d.join("good/manifest.json")).unwrap();
    assert!(!manifest.contains("warnings"), "{manifest}");
    let _ = std::fs::remove_dir_all(&d);
}
