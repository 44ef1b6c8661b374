//! The timing phase and the time gate (docs/compare.md, "How time is
//! measured" and "The time gate on a shared machine"): timing leaves the
//! data byte-identical and counts the same cost whatever the seed, budget
//! or threads; the test-only spin is seen by the time check and not by the
//! exact cost check; time is compared in reference units, so a slower
//! machine cancels; a changed cost count is caught exactly; bad timing
//! options are exit 2. The heavy, ignored test measures the A/A
//! false-pair rate and the injected-slowdown detection rate on
//! nightly-quick.

mod common;
use common::{mediabench as mb, mediabench_ok as ok};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

fn scratch(name: &str) -> PathBuf {
    common::scratch("timing", name)
}

fn code(o: &std::process::Output) -> i32 {
    o.status.code().expect("exited")
}

/// 2 scenes (absorbing, lit) × method 1 with a stop rule and method 2
/// with jitter, 16 trials: 4 cells.
const SMALL: &str = r#"
name = "timing-small"
seed = 3
trials = 16
[scenes]
names = ["absemit", "spot1soft"]
[[configs]]
label = "m1"
profile = "pov-3.8"
[configs.set]
method = 1
samples = [2, 16]
[[configs]]
label = "m2"
profile = "corrected"
[configs.set]
method = 2
jitter = 0.5
"#;

/// timing.csv as rows of column → value, by cell.
fn timing(dir: &Path) -> HashMap<String, HashMap<String, String>> {
    let mut rdr = csv::Reader::from_path(dir.join("timing.csv")).unwrap();
    let h = rdr.headers().unwrap().clone();
    rdr.records()
        .map(|r| {
            let r = r.unwrap();
            let row: HashMap<String, String> = h
                .iter()
                .zip(r.iter())
                .map(|(a, b)| (a.to_string(), b.to_string()))
                .collect();
            (row["cell"].clone(), row)
        })
        .collect()
}

const COST: [&str; 5] = [
    "cost_rays",
    "cost_samples",
    "cost_density_evals",
    "cost_light_evals",
    "cost_shadow_evals",
];

/// compare.csv's rows as (cell, metric, verdict, change).
fn compare_rows(dir: &Path) -> Vec<(String, String, String, String)> {
    let mut rdr = csv::Reader::from_path(dir.join("compare.csv")).unwrap();
    let h = rdr.headers().unwrap().clone();
    let col = |n: &str| h.iter().position(|x| x == n).unwrap();
    let (c, m, v, ch) = (col("cell"), col("metric"), col("verdict"), col("change"));
    rdr.records()
        .map(|r| {
            let r = r.unwrap();
            (
                r[c].to_string(),
                r[m].to_string(),
                r[v].to_string(),
                r[ch].to_string(),
            )
        })
        .collect()
}

#[test]
fn timing_leaves_the_data_byte_identical_and_counts_the_same_cost() {
    let d = scratch("data");
    std::fs::write(d.join("small.toml"), SMALL).unwrap();
    ok(&["run", "small.toml", "--out", "timed"], &d);
    ok(
        &[
            "run",
            "small.toml",
            "--timing-budget",
            "0",
            "--out",
            "untimed",
        ],
        &d,
    );
    ok(
        &[
            "run",
            "small.toml",
            "--seed",
            "99",
            "--threads",
            "1",
            "--timing-budget",
            "0.05",
            "--out",
            "other",
        ],
        &d,
    );
    for f in [
        "summary.csv",
        "trial-errors.csv",
        "references.csv",
        "coverage.csv",
    ] {
        let a = std::fs::read(d.join("timed").join(f)).unwrap();
        assert!(!a.is_empty());
        assert_eq!(
            a,
            std::fs::read(d.join("untimed").join(f)).unwrap(),
            "{f}: timing changed the data"
        );
    }
    let (t, u, o) = (
        timing(&d.join("timed")),
        timing(&d.join("untimed")),
        timing(&d.join("other")),
    );
    assert_eq!(t.len(), 4);
    for (cell, row) in &t {
        assert_eq!(row["batches"], "10", "{cell}");
        assert_eq!(row["batch_ref_per_ray"].split(';').count(), 10, "{cell}");
        assert!(row["ns_per_ray"].parse::<f64>().unwrap() > 0.0);
        // No time measured with a budget of 0, the cost still counted.
        assert_eq!(u[cell]["batches"], "0", "{cell}");
        assert_eq!(u[cell]["ns_per_ray"], "", "{cell}");
        assert!(row["cost_samples"].parse::<u64>().unwrap() > 0, "{cell}");
        // The timing stream does not depend on the seed, the budget or
        // the threads: the same work, counted exactly.
        for c in COST {
            assert_eq!(row[c], u[cell][c], "{cell} {c}: budget 0");
            assert_eq!(row[c], o[cell][c], "{cell} {c}: another seed");
        }
    }
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("timed/manifest.json")).unwrap())
            .unwrap();
    assert_eq!(m["timing"]["budget_seconds"], 2.0);
    assert_eq!(m["timing"]["cost_rays"], 64);
    assert!(m["timing"].get("test_spin").is_none());
    // The report reads a run without times.
    assert!(d.join("untimed/report.md").is_file());
    // Two runs of other seeds: cost rows compared, none changed.
    let c = mb(&["compare", "timed", "other"], &d);
    assert_ne!(code(&c), 2, "{}", String::from_utf8_lossy(&c.stderr));
    let rows = compare_rows(&d.join("other"));
    let cost: Vec<_> = rows.iter().filter(|r| r.1.starts_with("cost:")).collect();
    assert!(cost.len() >= 8, "{cost:?}");
    assert!(cost.iter().all(|r| r.2 == "unchanged"), "{cost:?}");
    std::fs::remove_dir_all(&d).unwrap();
}

/// The injected slowdown, doubled for a fast default check: method 1's
/// timed estimates spin for their own cost again (+100%). Both runs
/// time 10 batches per cell; a complete separation of 10 against 10
/// batches has the exact two-sided p = 2/C(20,10) = 1.1e-5, below Holm's
/// first level α/m = 0.05/m for every family here (m < 40), so each
/// method-1 cell is flagged unless the two runs' batch sets overlap,
/// which a 2× change within batch noise of a few per cent (thread CPU
/// time, in reference units) does not allow. The cost counts, exact, do
/// not move: the spin does no counted work.
#[test]
fn the_spin_switch_is_seen_by_the_time_check_and_not_by_the_cost_check() {
    let d = scratch("spin");
    std::fs::write(d.join("small.toml"), SMALL).unwrap();
    ok(&["run", "small.toml", "--out", "base"], &d);
    let o = ok(
        &[
            "run",
            "small.toml",
            "--seed",
            "4",
            "--test-spin",
            "1=1.0",
            "--out",
            "slow",
        ],
        &d,
    );
    assert!(String::from_utf8_lossy(&o.stderr).contains("test-only"));
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("slow/manifest.json")).unwrap())
            .unwrap();
    assert_eq!(m["timing"]["test_spin"], "method 1 +1");
    assert_eq!(m["run_options"]["--test-spin"], "1=1.0");
    let c = mb(&["compare", "base", "slow"], &d);
    assert_eq!(code(&c), 1, "{}", String::from_utf8_lossy(&c.stdout));
    let rows = compare_rows(&d.join("slow"));
    let time: Vec<_> = rows.iter().filter(|r| r.1 == "time").collect();
    assert_eq!(time.len(), 4, "{time:?}");
    for r in &time {
        if r.0.contains("/m1@") {
            assert_eq!(r.2, "regressed", "{r:?}");
            assert!(r.3.parse::<f64>().unwrap() > 0.5, "{r:?}");
        }
    }
    let cost: Vec<_> = rows.iter().filter(|r| r.1.starts_with("cost:")).collect();
    assert!(!cost.is_empty());
    assert!(cost.iter().all(|r| r.2 == "unchanged"), "{cost:?}");
    std::fs::remove_dir_all(&d).unwrap();
}

/// A hand-made results directory of 4 cells with identical data; each
/// cell's 10 batches take `ns(i)` ns per ray after a reference of
/// `reference(i)` ns per unit (no reference columns when `None`), and its
/// timing stream counted `density` density evaluations over 64 rays.
fn fixture(
    dir: &Path,
    ns: impl Fn(usize) -> f64,
    reference: Option<&dyn Fn(usize) -> f64>,
    density: u64,
) {
    std::fs::create_dir_all(dir).unwrap();
    let mut summary = String::from(
        "cell,status,method,message,trials,nonfinite,truth_r,truth_g,truth_b,bias_r,bias_g,bias_b,std_r,std_g,std_b\n",
    );
    let mut errors = String::from("cell,trial,sq_err_r,sq_err_g,sq_err_b,samples\n");
    let mut timing = String::from("cell,batch_ns_per_ray");
    if reference.is_some() {
        timing.push_str(",batch_ref_ns,batch_ref_per_ray");
    }
    timing.push_str(",cost_rays,cost_samples,cost_density_evals,cost_light_evals\n");
    let list = |f: &dyn Fn(usize) -> f64| {
        (0..10)
            .map(|i| f(i).to_string())
            .collect::<Vec<_>>()
            .join(";")
    };
    for c in ["a/m1", "b/m1", "c/m1", "d/m1"] {
        summary.push_str(&format!("{c},ok,1,,4,0,1,1,1,0.1,0.1,0.1,0,0,0\n"));
        for t in 0..4 {
            errors.push_str(&format!("{c},{t},0.01,0.01,0.01,8\n"));
        }
        timing.push_str(&format!("{c},{}", list(&ns)));
        if let Some(r) = reference {
            timing.push_str(&format!(",{},{}", list(r), list(&|i| ns(i) / r(i))));
        }
        timing.push_str(&format!(",64,640,{density},0\n"));
    }
    std::fs::write(dir.join("summary.csv"), summary).unwrap();
    std::fs::write(dir.join("trial-errors.csv"), errors).unwrap();
    std::fs::write(dir.join("timing.csv"), timing).unwrap();
}

#[test]
fn time_is_compared_in_reference_units_so_a_slower_machine_cancels() {
    let d = scratch("reference");
    let base_ns = |i: usize| 100.0 + i as f64;
    let base_ref = |i: usize| 50.0 + 0.3 * i as f64;
    fixture(&d.join("base"), base_ns, Some(&base_ref), 640);
    // The machine ran twice as slowly: the cell and its reference alike.
    fixture(
        &d.join("slowmachine"),
        |i| 2.0 * base_ns(i),
        Some(&|i| 2.0 * base_ref(i)),
        640,
    );
    let o = mb(&["compare", "base", "slowmachine"], &d);
    assert_eq!(code(&o), 0, "{}", String::from_utf8_lossy(&o.stdout));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("reference workload took 2.000×"), "{out}");
    let rows = compare_rows(&d.join("slowmachine"));
    let time: Vec<_> = rows.iter().filter(|r| r.1 == "time").collect();
    assert_eq!(time.len(), 4);
    assert!(time.iter().all(|r| r.2 == "unchanged"), "{time:?}");
    // The code got 30% slower on the same slow machine: caught.
    fixture(
        &d.join("slowcode"),
        |i| 2.6 * base_ns(i),
        Some(&|i| 2.0 * base_ref(i)),
        640,
    );
    let o = mb(&["compare", "base", "slowcode"], &d);
    assert_eq!(code(&o), 1, "{}", String::from_utf8_lossy(&o.stdout));
    let rows = compare_rows(&d.join("slowcode"));
    assert!(rows
        .iter()
        .filter(|r| r.1 == "time")
        .all(|r| r.2 == "regressed"));
    // Files without a reference (older runs) are compared in ns.
    fixture(&d.join("old_base"), base_ns, None, 640);
    fixture(&d.join("old_cand"), |i| 2.0 * base_ns(i), None, 640);
    let o = mb(&["compare", "old_base", "old_cand"], &d);
    assert_eq!(code(&o), 1, "{}", String::from_utf8_lossy(&o.stdout));
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn a_changed_cost_count_is_caught_exactly_with_or_without_time() {
    let d = scratch("cost");
    let ns = |i: usize| 100.0 + i as f64;
    let r = |_: usize| 50.0;
    fixture(&d.join("base"), ns, Some(&r), 640);
    // One more density evaluation in 64 rays: +0.16%, far below every
    // noise threshold, and certain.
    fixture(&d.join("more"), ns, Some(&r), 641);
    for extra in [&[][..], &["--no-time"][..]] {
        let mut args = vec!["compare", "base", "more"];
        args.extend_from_slice(extra);
        let o = mb(&args, &d);
        assert_eq!(
            code(&o),
            1,
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stdout)
        );
        let rows = compare_rows(&d.join("more"));
        let flagged: Vec<_> = rows.iter().filter(|r| r.2 != "unchanged").collect();
        assert_eq!(flagged.len(), 4, "{args:?}: {flagged:?}");
        assert!(flagged
            .iter()
            .all(|r| r.1 == "cost:density_evals" && r.2 == "regressed"));
    }
    fixture(&d.join("same"), ns, Some(&r), 640);
    let o = mb(&["compare", "base", "same"], &d);
    assert_eq!(code(&o), 0, "{}", String::from_utf8_lossy(&o.stdout));
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn bad_timing_options_are_bad_input() {
    let d = scratch("bad");
    std::fs::write(d.join("small.toml"), SMALL).unwrap();
    let bad = |args: &[&str], needle: &str| {
        let o = mb(args, &d);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(code(&o), 2, "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
    };
    bad(
        &["run", "small.toml", "--timing-budget=-1", "--out", "x"],
        "--timing-budget -1",
    );
    bad(
        &["run", "small.toml", "--test-spin", "7=0.25", "--out", "x"],
        "not a method",
    );
    bad(
        &["run", "small.toml", "--test-spin", "1", "--out", "x"],
        "METHOD=FRACTION",
    );
    std::fs::write(
        d.join("neg.toml"),
        SMALL.replace("trials = 16", "trials = 16\ntiming_budget = -0.5"),
    )
    .unwrap();
    bad(
        &["run", "small.toml", "--timing-budget", "4000", "--out", "x"],
        "out of range",
    );
    bad(&["run", "neg.toml", "--out", "x"], "timing_budget");
    bad(&["run", "neg.toml", "--out", "x"], "neg.toml:5");
    assert!(!d.join("x").exists());
    std::fs::remove_dir_all(&d).unwrap();
}

/// P(Binomial(n, p) ≤ k).
fn binomial_cdf(n: u64, p: f64, k: u64) -> f64 {
    let mut cdf = 0.0;
    let mut pmf = (1.0 - p).powi(n as i32);
    for i in 0..=k.min(n) {
        cdf += pmf;
        pmf *= (n - i) as f64 / (i + 1) as f64 * p / (1.0 - p);
    }
    cdf.min(1.0)
}

/// The load average over the last minute.
fn load() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().next().unwrap_or("?").to_string())
        .unwrap_or_else(|_| "?".into())
}

/// The goals of the time gate on this machine, on the embedded
/// nightly-quick with time compared at compare's defaults:
///
/// - A/A: 40 pairs (seeds 2i and 2i+1). A pair falsely regresses when
///   `compare` exits 1. One-sided binomial test of H0 "the false-pair
///   rate is at most 0.05" at α = 0.05: fails when 5 or more of 40 pairs
///   falsely regress (P(X ≥ 5 | 40, 0.05) = 0.048); power 0.74 against a
///   rate of 0.15.
/// - Injected slowdown: 20 pairs, the candidate run with `--test-spin
///   1=0.25` (+25% on every method-1 cell's timed estimates). One-sided
///   binomial test of H0 "the detection rate is at least 0.9" at α =
///   0.05: fails when 15 or fewer of 20 pairs exit 1
///   (P(X ≤ 15 | 20, 0.9) = 0.043); power 0.76 against a rate of 0.7.
///
/// Timing is real, so the counts vary from one execution to the next;
/// the load average is printed beside them. 13 to 17 minutes on the
/// loaded 2-core VM: `cargo test --release --test timing -- --ignored
/// --nocapture`.
#[test]
#[ignore]
fn nightly_quick_aa_pairs_stay_quiet_and_an_injected_slowdown_is_flagged() {
    let d = scratch("goals");
    let pair = |i: usize, spin: bool| -> (i32, usize, String) {
        let l0 = load();
        ok(
            &["run", "--seed", &(2 * i).to_string(), "--out", "base"],
            &d,
        );
        let seed = (2 * i + 1).to_string();
        let mut args = vec!["run", "--seed", &seed, "--out", "cand"];
        if spin {
            args.extend_from_slice(&["--test-spin", "1=0.25"]);
        }
        ok(&args, &d);
        let o = mb(&["compare", "base", "cand"], &d);
        let regressed = compare_rows(&d.join("cand"))
            .iter()
            .filter(|r| r.2 == "regressed")
            .count();
        (code(&o), regressed, format!("{l0}/{}", load()))
    };
    let (aa, slow) = (40u64, 20u64);
    let mut false_pairs = 0;
    for i in 1..=aa as usize {
        let (c, n, l) = pair(i, false);
        assert_ne!(c, 2);
        eprintln!("A/A pair {i}: exit {c}, {n} rows regressed, load {l}");
        false_pairs += (c == 1) as u64;
    }
    let mut detected = 0;
    for i in 1..=slow as usize {
        let (c, n, l) = pair(i, true);
        assert_ne!(c, 2);
        eprintln!("slowdown pair {i}: exit {c}, {n} rows regressed, load {l}");
        detected += (c == 1) as u64;
    }
    // P(X ≥ k | aa, 0.05): 1 for k = 0.
    let p_aa = if false_pairs == 0 {
        1.0
    } else {
        1.0 - binomial_cdf(aa, 0.05, false_pairs - 1)
    };
    eprintln!(
        "A/A: {false_pairs} of {aa} pairs falsely regressed (P(X ≥ k | {aa}, 0.05) = {p_aa:.3}); \
         slowdown +25% on method 1: {detected} of {slow} flagged (P(X ≤ k | {slow}, 0.9) = {:.3})",
        binomial_cdf(slow, 0.9, detected)
    );
    assert!(
        p_aa > 0.05,
        "{false_pairs} of {aa} A/A pairs falsely regressed: the rate exceeds 0.05 at α = 0.05"
    );
    assert!(
        binomial_cdf(slow, 0.9, detected) > 0.05,
        "{detected} of {slow} slowdown pairs flagged: the rate is below 0.9 at α = 0.05"
    );
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn the_goals_binomial_tests_have_the_sizes_they_claim() {
    // A/A: 5 of 40 rejects (0.048), 4 does not (0.138).
    assert!((1.0 - binomial_cdf(40, 0.05, 4) - 0.048).abs() < 0.001);
    assert!(1.0 - binomial_cdf(40, 0.05, 3) > 0.05);
    assert!((1.0 - binomial_cdf(40, 0.15, 4) - 0.737).abs() < 0.001);
    // Slowdown: 15 of 20 rejects (0.043), 16 does not (0.133).
    assert!((binomial_cdf(20, 0.9, 15) - 0.043).abs() < 0.001);
    assert!(binomial_cdf(20, 0.9, 16) > 0.05);
    assert!((binomial_cdf(20, 0.7, 15) - 0.76).abs() < 0.01);
}
