//! compare and the gate: A/A runs stay quiet at the family-wise level,
//! an injected change (pov-3.7.0 → pov-3.8, method 3) is caught where it
//! is and nowhere else, coverage is compared when both sides have it,
//! every exit code, `run --baseline`, and independence from `--raw` and
//! from sharding.
//!
//! Timing is real between two runs: the injected-change test asserts on
//! the sampling metrics (rmse, bias, samples, coverage), whose data are
//! deterministic functions of the seeds, and prints what time did. Runs
//! whose time is not compared (the A/A pairs, and every run compared with
//! `--no-time`) skip the timing phase with `--timing-budget 0`: their
//! data files are the same, and the exact cost rows are still counted and
//! compared; time's own A/A and slowdown figures are tests/timing.rs's.

mod common;
use common::{mediabench as mb, mediabench_ok as ok};
use mediabench::compare::{self, Options, Row, Verdict};
use std::path::{Path, PathBuf};
use std::process::Output;

fn scratch(name: &str) -> PathBuf {
    common::scratch("compare", name)
}

fn code(o: &Output) -> i32 {
    o.status.code().expect("exited")
}

/// A small quick experiment: 4 scenes (absorbing, discontinuous, two lit)
/// × 5 configurations (method 1 with and without a stop rule, method 2
/// with and without jitter, method 3) × 32 trials = 20 cells.
const SMALL: &str = r#"
name = "aa-small"
seed = 1
trials = 32
[scenes]
names = ["absemit", "stepbox", "spot1soft", "scatter_point"]
[[configs]]
label = "m1"
profile = "pov-3.8"
[configs.set]
method = 1
samples = 3
[[configs]]
label = "m1-s2,16"
profile = "pov-3.8"
[configs.set]
method = 1
samples = [2, 16]
[[configs]]
label = "m2"
profile = "pov-3.8"
[configs.set]
method = 2
[[configs]]
label = "m2-j"
profile = "corrected"
[configs.set]
method = 2
jitter = 0.5
[[configs]]
label = "m3"
profile = "pov-3.8"
[configs.set]
method = 3
"#;

fn small_experiment(d: &Path) {
    std::fs::write(d.join("small.toml"), SMALL).unwrap();
}

/// The sampling metrics: everything but time.
fn sampling_metric(r: &Row) -> bool {
    r.metric != "time"
}

/// True for a regressed or improved row.
fn flagged(r: &Row) -> bool {
    matches!(r.verdict, Verdict::Regressed | Verdict::Improved)
}

/// The A/A experiment of the default check: 2 scenes (absorbing, lit) ×
/// 2 configurations (method 1 with a stop rule, method 2 with jitter) ×
/// 32 trials = 4 cells, cheap enough for many pairs.
const CHEAP: &str = r#"
name = "aa-cheap"
seed = 1
trials = 32
[scenes]
names = ["absemit", "spot1soft"]
[[configs]]
label = "m1-s2,16"
profile = "pov-3.8"
[configs.set]
method = 1
samples = [2, 16]
[[configs]]
label = "m2-j"
profile = "corrected"
[configs.set]
method = 2
jitter = 0.5
"#;

/// P(Binomial(n, p) > k).
fn binomial_sf(n: u64, p: f64, k: u64) -> f64 {
    let mut cdf = 0.0;
    let mut pmf = (1.0 - p).powi(n as i32);
    for i in 0..=k.min(n) {
        cdf += pmf;
        pmf *= (n - i) as f64 / (i + 1) as f64 * p / (1.0 - p);
    }
    (1.0 - cdf).max(0.0)
}

/// The smallest k with P(Binomial(n, p) > k) ≤ alpha: reject "the rate is
/// at most p" when more than k of n trials hit.
fn binomial_critical(n: u64, p: f64, alpha: f64) -> u64 {
    (0..=n)
        .find(|&k| binomial_sf(n, p, k) <= alpha)
        .expect("k = n always qualifies")
}

/// What `pairs` A/A comparisons found.
struct AaResult {
    pairs: usize,
    /// Pairs with any false regression in a sampling metric.
    runs_with_regression: usize,
    /// Pairs with any flag (regressed or improved) in a sampling metric.
    runs_with_flag: usize,
    /// Sampling-metric rows tested statistically, and how many flagged.
    tested: usize,
    flagged: usize,
    /// The flagged sampling rows: pair, cell, metric, verdict.
    flags: Vec<String>,
    /// Pairs with any time regression, and time rows flagged.
    runs_with_time_regression: usize,
    time_flagged: usize,
    time_rows: usize,
}

/// Runs the experiment `text` under seeds 1000 + 2i and 1000 + 2i + 1 for
/// i in 0..pairs and compares each pair (base 2i, candidate 2i+1) at the
/// defaults. The runs measure no time (`--timing-budget 0`): the checks
/// are on the sampling metrics, and the time rows go untested.
fn aa(d: &Path, text: &str, pairs: usize) -> AaResult {
    std::fs::write(d.join("aa.toml"), text).unwrap();
    let mut res = AaResult {
        pairs,
        runs_with_regression: 0,
        runs_with_flag: 0,
        tested: 0,
        flagged: 0,
        flags: Vec::new(),
        runs_with_time_regression: 0,
        time_flagged: 0,
        time_rows: 0,
    };
    for i in 0..pairs {
        let (a, b) = (format!("a{i}"), format!("b{i}"));
        for (out, seed) in [(&a, 2 * i), (&b, 2 * i + 1)] {
            ok(
                &[
                    "run",
                    "aa.toml",
                    "--seed",
                    &(1000 + seed).to_string(),
                    "--timing-budget",
                    "0",
                    "--out",
                    out,
                ],
                d,
            );
        }
        let c = compare::compare(&d.join(&a), &d.join(&b), &Options::default()).unwrap();
        let s: Vec<&Row> = c.rows.iter().filter(|r| sampling_metric(r)).collect();
        res.tested += s.iter().filter(|r| compare::verdict::in_family(r)).count();
        res.flagged += s.iter().filter(|r| flagged(r)).count();
        res.flags.extend(s.iter().filter(|r| flagged(r)).map(|r| {
            format!(
                "pair {i}: {} {} {} (p_adj {:?})",
                r.cell,
                r.metric,
                r.verdict.name(),
                r.p_adjusted
            )
        }));
        res.runs_with_flag += s.iter().any(|r| flagged(r)) as usize;
        res.runs_with_regression += s.iter().any(|r| r.verdict == Verdict::Regressed) as usize;
        let t: Vec<&Row> = c.rows.iter().filter(|r| r.metric == "time").collect();
        res.time_rows += t.len();
        res.time_flagged += t.iter().filter(|r| flagged(r)).count();
        res.runs_with_time_regression += t.iter().any(|r| r.verdict == Verdict::Regressed) as usize;
        // Only the candidate's files are rewritten; free the space.
        std::fs::remove_dir_all(d.join(&a)).unwrap();
        std::fs::remove_dir_all(d.join(&b)).unwrap();
    }
    eprintln!(
        "A/A over {} pairs: {} with a false regression, {} with any flag; {} of {} sampling tests flagged; \
         time: {} pairs with a time regression, {} of {} time rows flagged; flags: {:?}",
        res.pairs,
        res.runs_with_regression,
        res.runs_with_flag,
        res.flagged,
        res.tested,
        res.runs_with_time_regression,
        res.time_flagged,
        res.time_rows,
        res.flags
    );
    res
}

/// The nominal false-alarm rate of one A/A pair: Holm holds the
/// family-wise rate of a comparison at the default α = 0.05.
const NOMINAL: f64 = 0.05;
/// The level of the binomial test over the pairs.
const TEST_ALPHA: f64 = 0.01;

/// A one-sided binomial test of H0 "a pair is falsely flagged with
/// probability at most NOMINAL" at level TEST_ALPHA, on the pairs with any
/// flag in a sampling metric (and, a weaker claim, on those with a false
/// regression). Returns the critical count k (more than k fails) and the
/// test's power against a gate that falsely flags 3 × NOMINAL of the pairs.
/// The data are deterministic functions of the fixed seeds, so the outcome
/// is fixed; a valid gate fails with probability at most TEST_ALPHA.
fn check_aa(r: &AaResult) -> (u64, f64) {
    let n = r.pairs as u64;
    let k = binomial_critical(n, NOMINAL, TEST_ALPHA);
    let power = binomial_sf(n, 3.0 * NOMINAL, k);
    eprintln!(
        "binomial test over {n} pairs: H0 rate ≤ {NOMINAL}, α = {TEST_ALPHA} (size {:.4}), \
         fails above {k} flagged pairs; power {power:.3} against {:.2}",
        binomial_sf(n, NOMINAL, k),
        3.0 * NOMINAL
    );
    assert!(
        r.runs_with_flag as u64 <= k,
        "{} of {n} A/A pairs had a false flag (at most {k} at α = {TEST_ALPHA})",
        r.runs_with_flag
    );
    assert!(
        r.runs_with_regression as u64 <= k,
        "{} of {n} A/A pairs had a false regression (at most {k})",
        r.runs_with_regression
    );
    assert!(r.tested >= r.pairs, "{} rows tested", r.tested);
    (k, power)
}

/// The default A/A check: 100 pairs of the 4-cell experiment CHEAP. A
/// one-sided binomial test at α = 0.01 of H0 "a pair is falsely flagged
/// with probability ≤ 0.05" (Holm's family-wise rate) fails above 11
/// flagged pairs (its size is 0.004); against the alternative of a gate
/// that falsely flags 0.15 of the pairs (three times the nominal rate) its
/// power is 0.84. The test asserts both figures of its own design.
#[test]
fn a_hundred_aa_pairs_flag_at_most_the_family_wise_rate() {
    let d = scratch("aa100");
    let r = aa(&d, CHEAP, 100);
    let (k, power) = check_aa(&r);
    assert_eq!(k, 11);
    assert!(power >= 0.8, "power {power}");
    std::fs::remove_dir_all(&d).unwrap();
}

/// The heavy A/A: 400 pairs of the 20-cell experiment SMALL, larger than
/// the default check in pairs and in cells per family. The same binomial
/// test (α = 0.01, H0 rate ≤ 0.05) fails above 31 flagged pairs; its power
/// is above 0.9999 against a false-flag rate of 0.15, and 0.93 against 0.10.
/// `cargo test --release --test compare -- --ignored --nocapture` prints
/// the counts.
#[test]
#[ignore]
fn four_hundred_aa_pairs_flag_at_most_the_family_wise_rate() {
    let d = scratch("aa400");
    let r = aa(&d, SMALL, 400);
    let (_, power) = check_aa(&r);
    assert!(power >= 0.999, "power {power}");
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn the_binomial_test_has_the_size_and_power_it_claims() {
    // Against a direct sum of the binomial pmf.
    let sf = |n: u64, p: f64, k: u64| -> f64 {
        (k + 1..=n)
            .map(|i| {
                let ln_c = (1..=i)
                    .map(|j| ((n - i + j) as f64 / j as f64).ln())
                    .sum::<f64>();
                (ln_c + i as f64 * p.ln() + (n - i) as f64 * (1.0 - p).ln()).exp()
            })
            .sum()
    };
    for (n, p, k) in [
        (100, 0.05, 11),
        (100, 0.15, 11),
        (400, 0.05, 31),
        (20, 0.3, 4),
    ] {
        assert!(
            (binomial_sf(n, p, k) - sf(n, p, k)).abs() < 1e-12,
            "{n} {p} {k}"
        );
    }
    assert_eq!(binomial_critical(100, 0.05, 0.01), 11);
    assert!(binomial_sf(100, 0.05, 10) > 0.01);
}

fn rows_of(p: &Path) -> Vec<csv::StringRecord> {
    csv::Reader::from_path(p)
        .unwrap()
        .records()
        .map(Result::unwrap)
        .collect()
}

/// The method of every cell, from summary.csv.
fn methods(dir: &Path) -> std::collections::HashMap<String, String> {
    let mut r = csv::Reader::from_path(dir.join("summary.csv")).unwrap();
    let h = r.headers().unwrap().clone();
    let (c, m) = (
        h.iter().position(|x| x == "cell").unwrap(),
        h.iter().position(|x| x == "method").unwrap(),
    );
    r.records()
        .map(|x| {
            let x = x.unwrap();
            (x[c].to_string(), x[m].to_string())
        })
        .collect()
}

/// trial-errors.csv's lines of each cell.
fn trial_lines(dir: &Path) -> std::collections::HashMap<String, Vec<String>> {
    let mut out: std::collections::HashMap<String, Vec<String>> = Default::default();
    for rec in rows_of(&dir.join("trial-errors.csv")) {
        out.entry(rec[0].to_string())
            .or_default()
            .push(rec.iter().collect::<Vec<_>>().join(","));
    }
    out
}

/// The small experiment plus spot8, where method 3 got worse from
/// pov-3.7.0 to pov-3.8, so the gate must fail: inject.toml.
fn inject_experiment(d: &Path) {
    std::fs::write(
        d.join("inject.toml"),
        SMALL.replace(
            r#"names = ["absemit", "stepbox", "spot1soft", "scatter_point"]"#,
            r#"names = ["absemit", "stepbox", "spot1soft", "scatter_point", "spot8"]"#,
        ),
    )
    .unwrap();
}

#[test]
fn pov370_against_pov38_flags_every_method3_cell_and_no_other() {
    let d = scratch("inject");
    inject_experiment(&d);
    ok(
        &[
            "run",
            "inject.toml",
            "--profile",
            "pov-3.7.0",
            "--out",
            "p370",
        ],
        &d,
    );
    ok(
        &["run", "inject.toml", "--profile", "pov-3.8", "--out", "p38"],
        &d,
    );
    let (base, cand) = (d.join("p370"), d.join("p38"));
    // The check behind the claim: method 1 and 2 cells are bit-identical
    // between the profiles (the stop test's sign does not change them).
    // Labels name the profile that ran (`m1@pov-3.8`): the counterpart
    // of a pov-3.8 cell is its pov-3.7.0 cell.
    let (tb, tc) = (trial_lines(&base), trial_lines(&cand));
    let method = methods(&cand);
    let other = |c: &str| c.replace("@pov-3.8", "@pov-3.7.0");
    let tail = |v: &Vec<String>, cell: &str| -> Vec<String> {
        let prefix = format!("{cell},");
        v.iter()
            .map(|l| l.strip_prefix(&prefix).unwrap().to_string())
            .collect()
    };
    for (cell, m) in &method {
        let (b, c) = (tail(&tb[&other(cell)], &other(cell)), tail(&tc[cell], cell));
        if m != "3" {
            assert_eq!(b, c, "{cell}: method {m} changed");
        } else {
            assert_ne!(b, c, "{cell}: method 3 did not change");
        }
    }
    let o = mb(&["compare", "p370", "p38", "--across-profiles"], &d);
    assert_eq!(code(&o), 1, "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("## Regressed"), "{text}");
    let rows = rows_of(&cand.join("compare.csv"));
    let (mut m3_cells, mut m3_flagged, mut time_flags) = (0, 0, Vec::new());
    for (cell, m) in &method {
        let mine: Vec<&csv::StringRecord> = rows.iter().filter(|r| &r[0] == cell).collect();
        let flagged = |r: &&&csv::StringRecord| &r[8] == "regressed" || &r[8] == "improved";
        let sampling: Vec<&&csv::StringRecord> = mine.iter().filter(|r| &r[1] != "time").collect();
        if m == "3" {
            m3_cells += 1;
            // The error itself changed beyond the noise threshold.
            assert!(
                sampling.iter().any(|r| &r[1] == "rmse" && flagged(r)),
                "{cell}: method 3 change not flagged: {mine:?}"
            );
            m3_flagged += 1;
        } else {
            assert!(
                !sampling.iter().any(flagged),
                "{cell}: method {m} flagged: {mine:?}"
            );
            time_flags.extend(
                mine.iter()
                    .filter(|r| &r[1] == "time" && flagged(r))
                    .map(|r| format!("{} {} {}", &r[0], &r[5], &r[8])),
            );
        }
    }
    assert_eq!(m3_cells, 5);
    eprintln!(
        "pov-3.7.0 → pov-3.8: {m3_flagged} of {m3_cells} method-3 cells flagged; \
         time flags in method-1/2 cells (timing noise): {time_flags:?}"
    );
    std::fs::remove_dir_all(&d).unwrap();
}

/// A coverage.csv row: cell, measure, channel, events, covered, confidence.
type CoverageFixture = (&'static str, &'static str, &'static str, u64, u64, f64);

/// Writes a hand-made results directory: cells with identical,
/// deterministic data and a coverage.csv from `coverage` rows
/// (cell, measure, channel, events, covered, confidence).
fn fixture(dir: &Path, coverage: Option<&[CoverageFixture]>) {
    std::fs::create_dir_all(dir).unwrap();
    let cells = ["a/m1", "b/m1", "c/m1", "d/m1"];
    let mut summary = String::from(
        "cell,status,method,message,trials,nonfinite,truth_r,truth_g,truth_b,bias_r,bias_g,bias_b,std_r,std_g,std_b\n",
    );
    let mut errors = String::from("cell,trial,sq_err_r,sq_err_g,sq_err_b,samples\n");
    let mut timing = String::from("cell,batch_ns_per_ray\n");
    for c in cells {
        summary.push_str(&format!("{c},ok,1,,4,0,1,1,1,0.1,0.1,0.1,0,0,0\n"));
        for t in 0..4 {
            errors.push_str(&format!("{c},{t},0.01,0.01,0.01,8\n"));
        }
        timing.push_str(&format!("{c},{}\n", ["100"; 10].join(";")));
    }
    std::fs::write(dir.join("summary.csv"), summary).unwrap();
    std::fs::write(dir.join("trial-errors.csv"), errors).unwrap();
    std::fs::write(dir.join("timing.csv"), timing).unwrap();
    if let Some(rows) = coverage {
        let mut s = String::from(
            "cell,measure,channel,events,covered,rate,wilson_lo,wilson_hi,confidence\n",
        );
        for (cell, m, ch, n, x, conf) in rows {
            // rate and the Wilson bounds are not read by compare.
            s.push_str(&format!(
                "{cell},{m},{ch},{n},{x},{},,,{conf}\n",
                *x as f64 / *n as f64
            ));
        }
        std::fs::write(dir.join("coverage.csv"), s).unwrap();
    }
}

#[test]
fn coverage_is_compared_against_nominal_when_both_sides_have_it() {
    let d = scratch("coverage");
    // a: 0.90 → 0.80 at nominal 0.9: further below nominal, regressed.
    // b: 0.80 → 0.95: improved. c: 0.99 → 0.93, both above nominal: it
    // moved (significantly, by 6%) but is not worse: unchanged. d: rows
    // on one side only.
    fixture(
        &d.join("base"),
        Some(&[
            ("a/m1", "stop", "r", 2000, 1800, 0.9),
            ("b/m1", "stop", "r", 2000, 1600, 0.9),
            ("c/m1", "stop", "r", 2000, 1980, 0.9),
            ("d/m1", "stop", "r", 100, 90, 0.9),
        ]),
    );
    fixture(
        &d.join("cand"),
        Some(&[
            ("a/m1", "stop", "r", 2000, 1600, 0.9),
            ("b/m1", "stop", "r", 2000, 1900, 0.9),
            ("c/m1", "stop", "r", 2000, 1860, 0.9),
            ("d/m1", "interval", "r", 100, 90, 0.9),
        ]),
    );
    let o = mb(&["compare", "base", "cand"], &d);
    assert_eq!(code(&o), 1, "{}", String::from_utf8_lossy(&o.stderr));
    let rows = rows_of(&d.join("cand/compare.csv"));
    let get = |cell: &str, metric: &str| -> String {
        rows.iter()
            .find(|r| &r[0] == cell && &r[1] == metric)
            .unwrap_or_else(|| panic!("{cell} {metric}: {rows:?}"))[8]
            .to_string()
    };
    assert_eq!(get("a/m1", "coverage:stop"), "regressed");
    assert_eq!(get("b/m1", "coverage:stop"), "improved");
    assert_eq!(get("c/m1", "coverage:stop"), "unchanged");
    assert_eq!(get("d/m1", "coverage:stop"), "only-base");
    assert_eq!(get("d/m1", "coverage:interval"), "only-cand");
    // The identical, deterministic data are exactly unchanged.
    for m in ["rmse", "bias", "samples"] {
        let r = rows.iter().find(|r| &r[0] == "a/m1" && &r[1] == m).unwrap();
        assert_eq!((&r[8], &r[9], &r[6]), ("unchanged", "exact", "1"), "{m}");
    }
    let c = rows.iter().find(|r| &r[0] == "c/m1").unwrap();
    assert_eq!(&c[11], "neutral");

    // coverage.csv on one side only: not compared, and said so.
    fixture(&d.join("old"), None);
    let o = ok(&["compare", "old", "cand"], &d);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("coverage.csv only in the candidate"),
        "{text}"
    );
    assert!(!std::fs::read_to_string(d.join("cand/compare.csv"))
        .unwrap()
        .contains("coverage:"));
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn exit_codes_separate_bad_input_and_failures_from_regressions() {
    let d = scratch("exits");
    small_experiment(&d);
    ok(&["run", "small.toml", "--out", "a"], &d);
    let copy = |from: &str, to: &str| {
        let _ = std::fs::remove_dir_all(d.join(to));
        std::fs::create_dir_all(d.join(to)).unwrap();
        for e in std::fs::read_dir(d.join(from)).unwrap() {
            let e = e.unwrap();
            std::fs::copy(e.path(), d.join(to).join(e.file_name())).unwrap();
        }
    };
    // The same data: nothing changed (time too: identical batches).
    copy("a", "same");
    let o = mb(&["compare", "a", "same"], &d);
    assert_eq!(code(&o), 0, "{}", String::from_utf8_lossy(&o.stdout));
    assert!(d.join("same/compare.csv").is_file() && d.join("same/compare.md").is_file());
    let rows = rows_of(&d.join("same/compare.csv"));
    assert!(rows.iter().all(|r| &r[8] == "unchanged"));

    let bad = |args: &[&str], needle: &str| {
        let o = mb(args, &d);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(code(&o), 2, "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
    };
    bad(
        &["compare", "a", "nowhere"],
        "nowhere: no such results directory",
    );
    copy("a", "noerr");
    std::fs::remove_file(d.join("noerr/trial-errors.csv")).unwrap();
    bad(&["compare", "a", "noerr"], "trial-errors.csv: no such file");
    copy("a", "other");
    let m = std::fs::read_to_string(d.join("other/manifest.json")).unwrap();
    std::fs::write(
        d.join("other/manifest.json"),
        m.replace("\"aa-small\"", "\"something-else\""),
    )
    .unwrap();
    bad(&["compare", "a", "other"], "is experiment `something-else`");
    copy("a", "garbled");
    let s = std::fs::read_to_string(d.join("garbled/timing.csv")).unwrap();
    std::fs::write(d.join("garbled/timing.csv"), s.replacen(";", ";x", 1)).unwrap();
    bad(
        &["compare", "a", "garbled"],
        "timing.csv:2: column `batch_ns_per_ray`",
    );
    bad(&["compare", "a", "same", "--alpha", "1.5"], "--alpha 1.5");
    bad(&["compare", "a", "same", "--noise=-1"], "--noise -1");

    // A runtime failure: compare.csv cannot be written (a directory is in
    // the way). Exit 3, never 1.
    copy("a", "blocked");
    std::fs::create_dir_all(d.join("blocked/compare.csv/x")).unwrap();
    let o = mb(&["compare", "a", "blocked"], &d);
    assert_eq!(code(&o), 3, "{}", String::from_utf8_lossy(&o.stderr));
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn cells_on_one_side_are_listed_never_dropped() {
    let d = scratch("onesided");
    small_experiment(&d);
    ok(
        &["run", "small.toml", "--timing-budget", "0", "--out", "all"],
        &d,
    );
    ok(
        &[
            "run",
            "small.toml",
            "--scenes",
            "absemit",
            "--timing-budget",
            "0",
            "--out",
            "some",
        ],
        &d,
    );
    let o = ok(&["compare", "all", "some", "--no-time"], &d);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("15 only in base"), "{text}");
    let rows = rows_of(&d.join("some/compare.csv"));
    let only: Vec<&str> = rows
        .iter()
        .filter(|r| &r[8] == "only-base")
        .map(|r| &r[0])
        .collect();
    assert_eq!(only.len(), 15);
    assert!(only.contains(&"spot1soft/m3@pov-3.8"));
    // And the other way round.
    let o = ok(&["compare", "some", "all", "--no-time"], &d);
    assert!(String::from_utf8_lossy(&o.stdout).contains("15 only in candidate"));
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn run_with_baseline_runs_and_gates_in_one_step() {
    let d = scratch("baseline");
    small_experiment(&d);
    ok(
        &["run", "small.toml", "--timing-budget", "0", "--out", "base"],
        &d,
    );
    // The same code and seed: exit 0 (time left out: it is real noise).
    let o = mb(
        &[
            "run",
            "small.toml",
            "--baseline",
            "base",
            "--timing-budget",
            "0",
            "--out",
            "cand",
            "--no-time",
        ],
        &d,
    );
    assert_eq!(code(&o), 0, "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("# Comparison with baseline"));
    assert!(d.join("cand/compare.csv").is_file());
    // Method 3 under pov-3.7.0 against 3.8: more accurate on absemit,
    // less on spot8, so the gate fails (exit 1).
    inject_experiment(&d);
    let scenes = "absemit,spot8";
    ok(
        &[
            "run",
            "inject.toml",
            "--scenes",
            scenes,
            "--profile",
            "pov-3.7.0",
            "--timing-budget",
            "0",
            "--out",
            "old",
        ],
        &d,
    );
    let o = mb(
        &[
            "run",
            "inject.toml",
            "--scenes",
            scenes,
            "--profile",
            "pov-3.8",
            "--baseline",
            "old",
            "--timing-budget",
            "0",
            "--out",
            "new",
            "--no-time",
            "--noise",
            "0.05",
            "--across-profiles",
        ],
        &d,
    );
    assert_eq!(code(&o), 1, "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("cells: 1 regressed, 1 improved, 8 unchanged"),
        "{text}"
    );
    // Bad input is found before the run.
    for (args, needle) in [
        (
            vec!["--baseline", "missing", "--out", "x"],
            "not a results directory",
        ),
        (
            vec!["--baseline", "base", "--shard", "1/2", "--out", "x"],
            "merge",
        ),
        (
            vec!["--baseline", "base", "--out", "base"],
            "the output directory",
        ),
        (vec!["--alpha", "0.01", "--out", "x"], "--baseline"),
    ] {
        let mut a = vec!["run", "small.toml"];
        a.extend(args);
        let o = mb(&a, &d);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(code(&o), 2, "{a:?}: {err}");
        assert!(err.contains(needle), "{a:?}: {err}");
        assert!(!d.join("x").exists());
    }
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn nothing_depends_on_raw_or_on_sharding() {
    let d = scratch("raw");
    small_experiment(&d);
    ok(
        &["run", "small.toml", "--timing-budget", "0", "--out", "base"],
        &d,
    );
    ok(
        &[
            "run",
            "small.toml",
            "--seed",
            "7",
            "--timing-budget",
            "0",
            "--out",
            "plain",
        ],
        &d,
    );
    ok(
        &[
            "run",
            "small.toml",
            "--seed",
            "7",
            "--raw",
            "--timing-budget",
            "0",
            "--out",
            "raw",
        ],
        &d,
    );
    assert!(d.join("raw/trials.csv").is_file() && !d.join("plain/trials.csv").exists());
    ok(&["compare", "base", "plain", "--no-time"], &d);
    ok(&["compare", "base", "raw", "--no-time"], &d);
    let read = |p: &str| std::fs::read_to_string(d.join(p)).unwrap();
    assert_eq!(read("plain/compare.csv"), read("raw/compare.csv"));
    // Merged shards compare with the unsharded run as unchanged; a shard
    // alone is not comparable with a whole run.
    for i in 1..=2 {
        ok(
            &[
                "run",
                "small.toml",
                "--shard",
                &format!("{i}/2"),
                "--timing-budget",
                "0",
                "--out",
                &format!("s{i}"),
            ],
            &d,
        );
    }
    ok(&["merge", "s1", "s2", "--out", "merged"], &d);
    // merge refuses shards of different overrides or different builds.
    ok(
        &[
            "run",
            "small.toml",
            "--shard",
            "2/2",
            "--profile",
            "pov-3.7.0",
            "--timing-budget",
            "0",
            "--out",
            "s2-370",
        ],
        &d,
    );
    let o = mb(&["merge", "s1", "s2-370", "--out", "bad"], &d);
    assert_eq!(code(&o), 2);
    assert!(String::from_utf8_lossy(&o.stderr).contains("same overrides"));
    let m = std::fs::read_to_string(d.join("s2/manifest.json")).unwrap();
    let id = m
        .lines()
        .find(|l| l.contains("\"build_id\""))
        .expect("the manifest names the build")
        .to_string();
    std::fs::write(
        d.join("s2/manifest.json"),
        m.replace(&id, "  \"build_id\": \"0123456789abcdef\","),
    )
    .unwrap();
    let o = mb(&["merge", "s1", "s2", "--out", "bad"], &d);
    assert_eq!(code(&o), 2);
    assert!(String::from_utf8_lossy(&o.stderr).contains("same binary"));
    assert!(!d.join("bad").exists());
    let o = ok(&["compare", "base", "merged", "--no-time"], &d);
    assert!(String::from_utf8_lossy(&o.stdout).contains("0 regressed, 0 improved, 20 unchanged"));
    let o = mb(&["compare", "base", "s1"], &d);
    assert_eq!(code(&o), 2);
    assert!(String::from_utf8_lossy(&o.stderr).contains("merge the shards first"));
    std::fs::remove_dir_all(&d).unwrap();
}

/// The deterministic data files of a results directory (docs/columns.md):
/// the same experiment and seed give them byte for byte.
const DATA_FILES: &[&str] = &[
    "summary.csv",
    "references.csv",
    "trial-errors.csv",
    "coverage.csv",
];

/// The committed baseline is the current code's nightly-quick: a fresh run
/// writes byte-identical data files, and `compare --no-time` against the
/// baseline exits 0. A change that legitimately moves results regenerates
/// the baseline in the same commit (docs/compare.md, "The committed
/// baseline"); a change that moves them by accident fails here.
#[test]
fn the_committed_baseline_is_the_current_code_s_nightly_quick() {
    let d = scratch("committed");
    let base = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("results/baseline/nightly-quick");
    assert!(base.join("summary.csv").is_file(), "{}", base.display());
    // No time measured: compared with --no-time, the cost rows still are.
    ok(&["run", "--timing-budget", "0", "--out", "fresh"], &d);
    let regenerate = "a change that moves results regenerates the baseline in the same commit: \
                      cargo run --release -- run --out results/baseline/nightly-quick";
    let mut compared = 0;
    for f in DATA_FILES {
        let (b, c) = (base.join(f), d.join("fresh").join(f));
        assert_eq!(
            b.is_file(),
            c.is_file(),
            "{f}: on one side only; {regenerate}"
        );
        if !b.is_file() {
            continue;
        }
        let (tb, tc) = (std::fs::read(&b).unwrap(), std::fs::read(&c).unwrap());
        if tb != tc {
            let (tb, tc) = (String::from_utf8_lossy(&tb), String::from_utf8_lossy(&tc));
            let first = tb
                .lines()
                .zip(tc.lines())
                .position(|(x, y)| x != y)
                .unwrap_or(tb.lines().count().min(tc.lines().count()));
            panic!(
                "{f} differs from the committed baseline at line {}: baseline {:?}, fresh {:?}; {regenerate}",
                first + 1,
                tb.lines().nth(first),
                tc.lines().nth(first)
            );
        }
        compared += 1;
    }
    assert!(compared >= 3, "{compared} data files compared");
    let o = mb(
        &["compare", base.to_str().unwrap(), "fresh", "--no-time"],
        &d,
    );
    assert_eq!(
        code(&o),
        0,
        "compare --no-time against the baseline: {}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    std::fs::remove_dir_all(&d).unwrap();
}
