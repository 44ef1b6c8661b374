//! POV-Ray as an engine inside `mediabench run` (docs/engine.md §5, §6):
//! engine cells beside the model's, refusals as rows, the manifest's
//! binary, compare of two engine runs, and exit 2 for a bad engine.
//!
//! The end-to-end test skips, with a notice on stderr, when `povray` is
//! not on PATH; the bad-input test needs no binary.
mod common;

use common::povray;

use mediabench::sampling::ProfileId;
use std::collections::BTreeMap;
use std::path::Path;

/// A small engine experiment: two renderable scenes, one POV-Ray
/// cannot express (value noise) and one whose render clips (bright),
/// method 2 by the model and by the engine,
/// and method 4 (a whole-ray estimator) by the engine. Method 4 is valid
/// only under the corrected profile (the pov profiles refuse it as POV-Ray
/// does); the engine then refuses it as a method POV-Ray does not have.
/// A sweep over methods 1 and 3 on absemit is rendered by the engine too.
const EXPERIMENT: &str = r#"
name = "engine-small"
seed = 7
trials = 1024
timing_budget = 0.5
[scenes]
names = ["absemit", "grad", "noise", "bright"]
[[configs]]
label = "m2"
profile = "pov-3.7.0"
pov_version = "3.7"
[configs.set]
method = 2
[[configs]]
label = "m2"
profile = "pov-3.7.0"
pov_version = "3.7"
engine = "povray"
[configs.set]
method = 2
[[configs]]
label = "m4"
profile = "corrected"
engine = "povray"
[configs.set]
method = 4
[[sweeps]]
label = "s"
profile = "pov-3.7.0"
pov_version = "3.7"
scenes = ["absemit"]
keyword = "method"
values = [1, 3]
engine = "povray"
"#;

/// A CSV file as rows of column → value.
fn rows(path: &Path) -> Vec<BTreeMap<String, String>> {
    let mut rdr = csv::Reader::from_path(path).unwrap();
    let h: Vec<String> = rdr.headers().unwrap().iter().map(String::from).collect();
    rdr.records()
        .map(|r| {
            let r = r.unwrap();
            h.iter().cloned().zip(r.iter().map(String::from)).collect()
        })
        .collect()
}

/// timing.csv's `engine_ns_per_ray` of `absemit/m2@povray` in `dir`.
fn engine_ns(dir: &Path) -> f64 {
    let timing = rows(&dir.join("timing.csv"));
    row(&timing, "absemit/m2@povray")["engine_ns_per_ray"]
        .parse()
        .unwrap()
}

fn row<'a>(rows: &'a [BTreeMap<String, String>], cell: &str) -> &'a BTreeMap<String, String> {
    rows.iter()
        .find(|r| r["cell"] == cell)
        .unwrap_or_else(|| panic!("no row {cell}"))
}

#[test]
fn engine_cells_run_beside_the_model_and_compare_skips_their_samples() {
    let Some(bin) = povray("engine_cells_run_beside_the_model_and_compare_skips_their_samples")
    else {
        return;
    };
    let dir = common::scratch("engine-run", "small");
    std::fs::write(dir.join("small.toml"), EXPERIMENT).unwrap();
    let a = dir.join("a");
    let b = dir.join("b");
    for out in [&a, &b] {
        let o = out.display().to_string();
        common::mediabench_ok(
            &["run", "small.toml", "--raw", "--threads", "2", "--out", &o],
            &dir,
        );
    }
    let summary = rows(&a.join("summary.csv"));

    // Engine rows exist, with the engine's columns and empty samples.
    for scene in ["absemit", "grad"] {
        let e = row(&summary, &format!("{scene}/m2@povray"));
        assert_eq!(e["status"], "ok", "{e:?}");
        assert_eq!(e["engine"], "povray");
        assert_eq!(
            e["samples_mean"], "",
            "an engine cell has no per-trial samples"
        );
        let q: f64 = e["quant_bound"].parse().unwrap();
        assert_eq!(q, 1.0 / 131070.0);
        let dpp: f64 = e["draws_per_pixel"].parse().unwrap();
        assert!(dpp > 0.0, "{e:?}");
        assert_eq!(e["shared_trials"], "0", "{e:?}");
        let (w, h) = e["image"].split_once('x').unwrap();
        let pixels: usize = w.parse::<usize>().unwrap() * h.parse::<usize>().unwrap();
        assert_eq!(e["trials"], pixels.to_string());
        assert!((pixels as f64) * dpp < 32768.0, "{e:?}");

        // The engine's pixels are the model's replay of the same image,
        // code for code (the replay is bit-exact on these scenes), read
        // back from trials.csv.
        let s = common::scene(scene);
        let cfg = common::config(ProfileId::Pov370, &[("method", "2")]);
        let model = mediabench::replay::replay(
            &common::plan(&s, &cfg),
            w.parse().unwrap(),
            h.parse().unwrap(),
        )
        .codes();
        let trials = rows(&a.join("trials.csv"));
        let mine: Vec<[u16; 3]> = trials
            .iter()
            .filter(|r| r["cell"] == format!("{scene}/m2@povray"))
            .map(|r| {
                ["r", "g", "b"].map(|c| (r[c].parse::<f64>().unwrap() * 65535.0).round() as u16)
            })
            .collect();
        assert_eq!(mine, model, "{scene}: engine pixels against the replay");

        // And the model's own cell (its seeded streams, not POV-Ray's
        // table) agrees with the engine cell: the means differ by at most
        // 5 combined standard errors plus the quantisation bound (alpha
        // about 6e-7 per channel; a difference of 5 standard errors, about
        // 2e-4 relative here, is detected).
        let m = row(&summary, &format!("{scene}/m2@pov-3.7.0"));
        for c in ["r", "g", "b"] {
            let f = |r: &BTreeMap<String, String>, k: &str| -> f64 {
                r[&format!("{k}_{c}")].parse().unwrap()
            };
            let n = |r: &BTreeMap<String, String>| -> f64 { r["trials"].parse().unwrap() };
            let se = ((f(e, "std").powi(2) / n(e)) + (f(m, "std").powi(2) / n(m))).sqrt();
            let d = (f(e, "mean") - f(m, "mean")).abs();
            assert!(d <= 5.0 * se + q, "{scene} {c}: |Δmean| {d} > 5·{se} + {q}");
        }
    }

    // A sweep's points are engine cells when the sweep names the engine.
    for v in ["1", "3"] {
        let e = row(&summary, &format!("absemit/s/{v}@povray"));
        assert_eq!(e["status"], "ok", "{e:?}");
        assert_eq!(e["engine"], "povray", "{e:?}");
        assert_eq!(e["samples_mean"], "", "{e:?}");
    }

    // Refused cells are rows with the reason.
    let noise = row(&summary, "noise/m2@povray");
    assert_eq!(noise["status"], "rejected");
    assert!(
        noise["message"].starts_with("not renderable by POV-Ray:")
            && noise["message"].contains("noise"),
        "{noise:?}"
    );
    let bright = row(&summary, "bright/m2@povray");
    assert_eq!(bright["status"], "rejected", "{bright:?}");
    assert!(
        bright["message"].starts_with("not renderable by POV-Ray:")
            && bright["message"].ends_with("pixels read 65535: the value would clip at 1"),
        "{bright:?}"
    );
    let m4 = row(&summary, "absemit/m4@povray");
    assert_eq!(m4["status"], "rejected");
    assert!(m4["message"].contains("whole-ray"), "{m4:?}");
    let report = std::fs::read_to_string(a.join("report.md")).unwrap();
    assert!(
        report.contains("Not renderable by POV-Ray") && report.contains("`noise/m2@povray`"),
        "report.md"
    );
    assert!(
        report.contains("repeated render repeats exactly"),
        "report.md"
    );

    // The manifest names the binary, its version and checksum.
    let m: serde_json::Value =
        serde_json::from_slice(&std::fs::read(a.join("manifest.json")).unwrap()).unwrap();
    let e = &m["engines"][0];
    assert_eq!(e["path"], bin.display().to_string());
    assert_eq!(
        e["version"].as_str().unwrap(),
        mediabench::engine::version(&bin).unwrap()
    );
    assert_eq!(
        e["checksum"].as_str().unwrap(),
        mediabench::engine::checksum(&bin).unwrap()
    );

    // Timing renders: in timing.csv, apart from the data.
    let timing = rows(&a.join("timing.csv"));
    let t = row(&timing, "absemit/m2@povray");
    let share: f64 = t["engine_harness_share"].parse().unwrap();
    assert!(share.is_finite() && share > 0.0, "{t:?}");
    assert!(
        t["engine_ns_per_ray"].parse::<f64>().unwrap() > 0.0,
        "{t:?}"
    );

    // Two engine runs are paired: the same data, so compare exits 0,
    // and its samples test is skipped on the engine cells. The data are
    // compared with --no-time: the model cells' times are measurements of
    // two runs on whatever else the machine is doing, and the time gate's
    // false-alarm rate has its own tests (tests/timing.rs, tests/compare.rs).
    for f in ["summary.csv", "trial-errors.csv"] {
        assert_eq!(
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
            "{f}: repeated engine runs repeat exactly"
        );
    }
    let (sa, sb) = (a.display().to_string(), b.display().to_string());
    let o = common::mediabench(&["compare", &sa, &sb, "--no-time"], &dir);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    let cmp = rows(&b.join("compare.csv"));
    assert!(
        cmp.iter().all(|r| r["metric"] != "time"),
        "--no-time leaves time out"
    );

    // With time, an engine cell's time row shows both runs' timing-render
    // estimates and says why it is not tested (one estimate, no batches).
    common::mediabench(&["compare", &sa, &sb], &dir);
    let timed = rows(&b.join("compare.csv"));
    let t = timed
        .iter()
        .find(|r| r["cell"] == "absemit/m2@povray" && r["metric"] == "time")
        .expect("an engine cell's time row");
    let ns = |k: &str| -> f64 { t[k].parse().unwrap_or_else(|_| panic!("{t:?}")) };
    assert_eq!(ns("base"), engine_ns(&a), "{t:?}");
    assert_eq!(ns("cand"), engine_ns(&b), "{t:?}");
    assert_eq!(t["p_value"], "", "{t:?}");
    assert!(t["note"].starts_with("not tested: an engine cell"), "{t:?}");
    let samples: Vec<_> = cmp
        .iter()
        .filter(|r| r["cell"].ends_with("@povray") && r["metric"] == "samples")
        .collect();
    assert!(!samples.is_empty());
    for r in samples {
        assert!(r["note"].starts_with("skipped: an engine cell"), "{r:?}");
        assert_eq!(r["p_value"], "", "{r:?}");
    }
}

#[test]
fn a_bad_engine_or_binary_is_exit_2_with_its_place() {
    let dir = common::scratch("engine-run", "bad");
    let exp = |extra: &str| {
        format!(
            "name = \"bad\"\ntrials = 4\n[scenes]\nnames = [\"absemit\"]\n[[configs]]\nlabel = \"m1\"\nprofile = \"pov-3.7.0\"\n{extra}\n"
        )
    };
    let cases: &[(&str, &[&str], &str)] = &[
        (
            "engine = \"blender\"",
            &[],
            "bad.toml:8:10: field `configs[0].engine`",
        ),
        (
            "engine = \"povray\"\nbinary = \"/nonexistent/povray\"",
            &[],
            "bad.toml:9:10: field `configs[0].binary`",
        ),
        (
            "binary = \"povray\"",
            &[],
            "bad.toml:8:10: field `configs[0].binary`",
        ),
        ("", &["--engine", "blender"], "unknown engine `blender`"),
        ("", &["--engine", "povray=/nonexistent/povray"], "--engine"),
        (
            "engine = \"povray\"",
            &["--engine", "povray=/etc/hostname"],
            "not a usable POV-Ray binary",
        ),
    ];
    // The same checks in a sweep, at the sweep's own line and field.
    let sweep = |extra: &str| {
        format!(
            "name = \"bad\"\ntrials = 4\n[scenes]\nnames = [\"absemit\"]\n[[sweeps]]\nlabel = \"s\"\nprofile = \"pov-3.7.0\"\nkeyword = \"samples\"\nvalues = [1, 2]\n{extra}\n"
        )
    };
    let sweep_cases: &[(&str, &str)] = &[
        (
            "engine = \"blender\"",
            "bad.toml:10:10: field `sweeps[0].engine`",
        ),
        (
            "engine = \"povray\"\nbinary = \"/nonexistent/povray\"",
            "bad.toml:11:10: field `sweeps[0].binary`",
        ),
        (
            "binary = \"povray\"",
            "bad.toml:10:10: field `sweeps[0].binary`",
        ),
        (
            "engine = \"povray\"\nbinary = \"\"",
            "bad.toml:11:10: field `sweeps[0].binary`",
        ),
    ];
    let cases: Vec<(String, &[&str], &str)> = cases
        .iter()
        .map(|(e, a, x)| (exp(e), *a, *x))
        .chain(sweep_cases.iter().map(|(e, x)| (sweep(e), &[][..], *x)))
        .collect();
    for (k, (text, args, expect)) in cases.iter().enumerate() {
        let extra = text;
        std::fs::write(dir.join("bad.toml"), text).unwrap();
        let out = dir.join(format!("out{k}"));
        let o = out.display().to_string();
        let mut a = vec!["run", "bad.toml", "--out", &o];
        a.extend(args.iter());
        let r = common::mediabench(&a, &dir);
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{extra} {args:?}: {err}");
        assert!(err.contains(expect), "{extra} {args:?}: {err}");
        assert!(!out.exists(), "{extra} {args:?}: nothing is written");
    }
}
