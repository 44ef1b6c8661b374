//! Coverage of the stop rule (docs/coverage.md): the measurement
//! itself against closed forms, the corrected rule's requirement in the
//! isolation study, method 2's stratified truths against the sampler, and
//! the event bookkeeping.
mod common;

use common::{config, plan, scene};
use mediabench::coverage::study::{self, Family, StudyCell, StudySpec};
use mediabench::coverage::{
    two_sided_z, CellTruth, CoverageMeta, EventTruth, IntervalTruth, Measure, Scored,
};
use mediabench::experiment::seed::{cell_seed, trial_seed};
use mediabench::sampling::stoprule::StopRule;
use mediabench::sampling::{ProfileId, Seeded, StopEvent, Workspace};
use statrs::distribution::{ContinuousCDF, Normal};

const SEED: u64 = 20261213;

fn phi(x: f64) -> f64 {
    Normal::new(0.0, 1.0).unwrap().cdf(x)
}

/// A rule that always takes exactly n samples: min = max = n, so the stop
/// loop never runs.
fn fixed_n(
    family: Family,
    n: u32,
    n_opt: f64,
    c: f64,
    trials: u64,
    key: &str,
) -> (f64, f64, f64, f64) {
    let cell = StudyCell {
        family,
        n_opt,
        min: n,
        max: n,
        confidence: c,
        rule: 0,
    };
    let rule = StopRule::new(n, c, cell.variance(), &ProfileId::Corrected.switches()).unwrap();
    let acc = study::run_cell(&cell, &rule, trials, cell_seed(SEED, "fixed-n", key));
    assert_eq!(acc.events, trials);
    assert_eq!(acc.n_max(), Some(n));
    assert_eq!(acc.n_quantile(0.5), Some(n));
    let (rate, lo, hi) = acc.rate(Measure::Interval, 3).unwrap();
    let (vrate, _, _) = acc.rate(Measure::Variance, 3).unwrap();
    (rate, lo, hi, vrate)
}

#[test]
fn the_measured_coverage_of_a_fixed_n_rule_contains_its_closed_form() {
    // A fixed n on N(0,1) values: x̄ ~ N(0, 1/n), V = 1/n_opt, so the
    // interval promise holds with probability 2Φ(z·√(n/n_opt)) − 1 and the
    // variance promise (1/n ≤ V) always or never. Each check asks that the
    // closed form lie inside the measured rate's 95% Wilson interval:
    // α = 0.05 per check under a correct measurement; with 20,000 trials
    // the interval's half-width is ≤ 0.5 percentage points, so a
    // measurement error of 1 point is detected with power > 0.97.
    let trials = 20_000;
    for (k, &(n, n_opt, c)) in [
        (20u32, 20.0, 0.9),
        (10, 20.0, 0.9),
        (40, 20.0, 0.99),
        (15, 60.0, 0.5),
    ]
    .iter()
    .enumerate()
    {
        let truth = 2.0 * phi(two_sided_z(c) * (n as f64 / n_opt).sqrt()) - 1.0;
        let (rate, lo, hi, vrate) = fixed_n(Family::Normal, n, n_opt, c, trials, &format!("n{k}"));
        assert!(
            lo <= truth && truth <= hi,
            "n {n}, n_opt {n_opt}, c {c}: measured {rate} [{lo}, {hi}], closed form {truth}"
        );
        let vtruth = if n as f64 >= n_opt { 1.0 } else { 0.0 };
        assert_eq!(vrate, vtruth, "variance promise at n {n}, n_opt {n_opt}");
    }
}

#[test]
fn the_measured_coverage_of_fixed_n_bernoulli_values_contains_the_binomial_sum() {
    // Bernoulli(0.1), n fixed: the mean is k/n with k ~ Binomial(n, 0.1),
    // so the interval promise holds with probability
    // Σ_{|k/n − 0.1| ≤ z·√V} C(n,k) 0.1^k 0.9^(n−k). Same α and power as
    // above; this one exercises a discrete, skewed family.
    let trials = 20_000;
    for (k, &(n, n_opt, c)) in [(20u32, 20.0f64, 0.9), (30, 60.0, 0.99)].iter().enumerate() {
        let h = two_sided_z(c) * (0.09 / n_opt).sqrt();
        let mut truth = 0.0;
        let mut pmf = 0.9f64.powi(n as i32); // k = 0
        for j in 0..=n {
            if j > 0 {
                pmf *= (n - j + 1) as f64 / j as f64 * (0.1 / 0.9);
            }
            if (j as f64 / n as f64 - 0.1).abs() <= h {
                truth += pmf;
            }
        }
        let (rate, lo, hi, _) = fixed_n(Family::Bernoulli, n, n_opt, c, trials, &format!("b{k}"));
        assert!(
            lo <= truth && truth <= hi,
            "n {n}, c {c}: measured {rate} [{lo}, {hi}], binomial {truth}"
        );
    }
}

/// The study's rule named `label` from experiments/stoprule.toml, and
/// the file's design.
fn stoprule_file() -> mediabench::experiment::Experiment {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments/stoprule.toml");
    mediabench::experiment::Experiment::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// The corrected rule's requirement (docs/coverage.md): under it,
/// interval-promise coverage ≥ nominal − 2 points for all four families at
/// min ≥ 5 and confidence 0.9 and 0.99, in every cell of
/// experiments/stoprule.toml's grid with n_opt ≤ max/2, at 20,000 trials
/// seeded from `seed`. The check is on the point estimate, whose standard
/// error is ≤ 0.23 points here: a rule whose true coverage were 0.5 points
/// below the bar would fail with probability ≥ 0.99, and the smallest
/// margin measured when the rule was chosen (+1.1 points, exponential at
/// c = 0.9) makes a false failure at another seed a > 4.5σ event
/// (α < 4e-6 per cell). Returns the smallest margin and where it is.
fn corrected_rule_keeps_the_interval_promise(seed: u64) -> (f64, String) {
    let exp = stoprule_file();
    let mut spec = exp.study.clone().expect("a [stoprule] study");
    let corrected = spec
        .rules
        .iter()
        .position(|r| r.label == "corrected")
        .expect("a rule labelled corrected");
    spec.rules = vec![spec.rules[corrected].clone()];
    spec.samples.retain(|&(min, _)| min >= 5);
    spec.confidence.retain(|&c| c == 0.9 || c == 0.99);
    assert_eq!(spec.families, Family::ALL.to_vec());
    assert_eq!(spec.confidence.len(), 2);
    let required: Vec<_> = spec.cells().into_iter().filter(|c| !c.capped()).collect();
    assert!(required.len() >= 16, "{} required cells", required.len());
    let results = study::run(&spec, seed, 20_000, 2).unwrap();
    let mut checked = 0;
    let mut smallest = (f64::INFINITY, String::new());
    for r in &results {
        let (rate, lo, hi) = r.acc.rate(Measure::Interval, 3).unwrap();
        let c = &r.cell;
        if c.capped() {
            // Reported and flagged, not required.
            assert!(r.acc.meta.capped());
            continue;
        }
        println!(
            "seed {seed}: {:<12} n_opt {:>3} ({:>2},{}) c {:<4}: {rate:.4} [{lo:.4}, {hi:.4}], n {:.2}",
            c.family.name(),
            c.n_opt,
            c.min,
            c.max,
            c.confidence,
            r.acc.n_mean().unwrap()
        );
        assert!(
            rate >= c.confidence - 0.02,
            "seed {seed}, {c:?}: coverage {rate} below {} − 0.02",
            c.confidence
        );
        let margin = rate - (c.confidence - 0.02);
        if margin < smallest.0 {
            smallest = (
                margin,
                format!(
                    "{} n_opt {} ({},{}) c {}: {rate:.4}",
                    c.family.name(),
                    c.n_opt,
                    c.min,
                    c.max,
                    c.confidence
                ),
            );
        }
        checked += 1;
    }
    assert_eq!(checked, required.len());
    eprintln!(
        "corrected rule at seed {seed}: {checked} cells, smallest margin {:+.4} ({})",
        smallest.0, smallest.1
    );
    smallest
}

#[test]
fn the_corrected_rule_keeps_the_interval_promise_where_required() {
    // At the file's seed, the one the rule was chosen at.
    let exp = stoprule_file();
    corrected_rule_keeps_the_interval_promise(exp.seed);
}

/// A seed the rule was never tuned at (the file's seed is 20261213).
const HELD_OUT_SEED: u64 = 4_021_977;

#[test]
fn the_corrected_rule_keeps_the_interval_promise_at_a_held_out_seed() {
    assert_ne!(HELD_OUT_SEED, stoprule_file().seed);
    corrected_rule_keeps_the_interval_promise(HELD_OUT_SEED);
}

#[test]
fn cells_beyond_half_the_cap_are_flagged_and_hit_the_cap() {
    // n_opt = 200 with max = 100: no rule can keep the promises within
    // max samples. The cell is flagged capped, and on normal values the
    // corrected rule ends at the cap in nearly every trial.
    let spec = StudySpec {
        families: vec![Family::Normal],
        n_opt: vec![200.0],
        samples: vec![(5, 100)],
        confidence: vec![0.9],
        rules: stoprule_file()
            .study
            .unwrap()
            .rules
            .into_iter()
            .filter(|r| r.label == "corrected")
            .collect(),
    };
    let r = &study::run(&spec, SEED, 2_000, 1).unwrap()[0];
    assert!(r.cell.capped() && r.acc.meta.capped());
    let share = r.acc.share(r.acc.capped).unwrap();
    assert!(share > 0.95, "capped share {share}");
    assert_eq!(r.acc.rate(Measure::Variance, 3).unwrap().0, 0.0);
}

#[test]
fn the_study_gives_the_same_figures_on_one_and_two_threads() {
    let mut spec = stoprule_file().study.unwrap();
    spec.families = vec![Family::LogNormal, Family::Bernoulli];
    spec.n_opt = vec![20.0];
    spec.samples = vec![(2, 20)];
    let a = study::run(&spec, SEED, 500, 1).unwrap();
    let b = study::run(&spec, SEED, 500, 2).unwrap();
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x.acc, y.acc);
    }
}

#[test]
fn events_are_scored_per_channel_jointly_and_excluded_when_without_truth() {
    // Hand-made truths: interval 0 scored, interval 1 excluded.
    let mut meta = CoverageMeta::new(0.9, 0.01, 2, 16);
    meta.n_opt = Some(4.0);
    let truth = CellTruth {
        meta,
        intervals: vec![
            Some(IntervalTruth {
                mean: [1.0, 1.0, 1.0],
                var1: [0.04, 0.04, 0.2],
                first_mean: [2.0; 3],
                first_var: [0.08, 0.08, 0.4],
                min: 2,
            }),
            None,
        ],
        zero_tolerance: 16.0 * f64::EPSILON,
    };
    let h = two_sided_z(0.9) * 0.1;
    let mut acc = truth.accumulator();
    let ev = |interval, n, mean: [f64; 3], va: [f64; 3]| StopEvent {
        interval,
        n,
        capped: false,
        mean,
        va,
    };
    // n = 4: Var = [0.01, 0.01, 0.05]: blue breaks the variance promise.
    truth.score(
        &ev(0, 4, [1.0, 1.0 + 0.99 * h, 1.0 - 1.01 * h], [1e-3; 3]),
        &mut acc,
    );
    // n = 2 (= min) with Va = 0: degenerate; Var = [0.02, 0.02, 0.1].
    truth.score(&ev(0, 2, [1.0; 3], [0.0; 3]), &mut acc);
    truth.score(&ev(1, 5, [9.0; 3], [0.0; 3]), &mut acc);
    assert_eq!((acc.events, acc.excluded, acc.degenerate), (2, 1, 1));
    assert_eq!(acc.covered(Measure::Interval, 0), 2);
    assert_eq!(acc.covered(Measure::Interval, 1), 2);
    assert_eq!(acc.covered(Measure::Interval, 2), 1);
    assert_eq!(acc.covered(Measure::Interval, 3), 1);
    assert_eq!(acc.covered(Measure::Variance, 0), 1);
    assert_eq!(acc.covered(Measure::Variance, 2), 0);
    assert_eq!(acc.covered(Measure::Variance, 3), 0);
    assert_eq!(acc.n_mean(), Some(3.0));
    assert!(!acc.meta.capped());
    // The scorer is the same for the study: a NaN estimate keeps neither.
    let mut acc = truth.accumulator();
    acc.add(
        &Scored {
            n: 4,
            capped: true,
            degenerate: false,
            estimate: [f64::NAN; 3],
        },
        &EventTruth {
            mean: [0.0; 3],
            centre: [0.0; 3],
            variance: [0.0; 3],
        },
    );
    assert_eq!(acc.covered(Measure::Interval, 3), 0);
    assert_eq!(acc.covered(Measure::Variance, 3), 1);
}

#[test]
fn method_2_stratified_truths_match_the_sampler() {
    // Method 2 with samples 4,8 under a huge variance: every interval
    // stops at n = min = 4, so each estimate is the mean of four
    // stratified samples. Its mean and variance over 20,000 trials must
    // match the stratified truths, centre = Σ E[x_j]/4 and
    // Var = Σ Var[x_j]/16, within 4 standard errors (two-sided α ≈ 6e-5
    // each, normal approximation; the variance's SE from the fourth
    // moment). Constant media, so the moments are exact. Three jitter
    // cases: forward jitter 1 (3.8's default form), and centred jitter
    // 0.6 and 1.5; above 1 the centred form clamps to the stratum, so its
    // samples carry point masses at the stratum's edges, which the truth
    // adds as a mixture. The per-interval checks total 3·intervals per
    // case; the family of 2·3·(checks) z-tests is at most a few hundred,
    // so the chance of any false failure is below 0.02.
    let cases: [(&str, &str); 3] = [("forward", "1"), ("centred", "0.6"), ("centred", "1.5")];
    for ((form, jitter), name) in cases
        .iter()
        .flat_map(|c| ["absemit", "scatter_point"].map(|n| (*c, n)))
    {
        let s = scene(name);
        let p = plan(
            &s,
            &config(
                ProfileId::Pov38,
                &[
                    ("method", "2"),
                    ("samples", "4,8"),
                    ("jitter", jitter),
                    ("variance", "1e30"),
                    ("intervals", "1"),
                ],
            )
            .with_switch("jitter", form),
        );
        let name = format!("{name} {form} jitter {jitter}");
        let truth =
            CellTruth::for_cell(&s, &p, &mediabench::reference::Settings::default()).unwrap();
        let n = 20_000;
        let mut ws = Workspace::new();
        let mut xs: Vec<Vec<[f64; 3]>> = vec![Vec::new(); p.intervals().len()];
        for t in 0..n {
            p.estimate(Seeded::new(trial_seed(SEED, t)), &mut ws);
            for ev in ws.stop_events() {
                assert_eq!(ev.n, 4);
                xs[ev.interval as usize].push(ev.mean);
            }
        }
        // Every interval has a truth here (constant media): count the
        // (interval, channel) checks and require them all.
        let mut checked = 0;
        for (i, v) in xs.iter().enumerate() {
            let Some(t) = truth.intervals[i] else {
                continue;
            };
            assert!(
                v.len() >= n as usize,
                "{name} interval {i}: {} stop events",
                v.len()
            );
            let e = t.at(4);
            for c in 0..3 {
                let k = v.len() as f64;
                let mean = v.iter().map(|x| x[c]).sum::<f64>() / k;
                let var = v.iter().map(|x| (x[c] - mean).powi(2)).sum::<f64>() / (k - 1.0);
                let m4 = v.iter().map(|x| (x[c] - mean).powi(4)).sum::<f64>() / k;
                let se_m = (e.variance[c] / k).sqrt();
                let se_v = ((m4 - var * var).max(0.0) / k).sqrt();
                checked += 1;
                if se_m == 0.0 {
                    assert!((mean - e.centre[c]).abs() <= 1e-6 * e.centre[c].abs() + 1e-12);
                    continue;
                }
                let zm = (mean - e.centre[c]) / se_m;
                let zv = (var - e.variance[c]) / se_v.max(1e-300);
                assert!(
                    zm.abs() < 4.0 && zv.abs() < 4.0,
                    "{name} interval {i} ch {c}: z mean {zm}, z var {zv}"
                );
            }
        }
        assert!(!xs.is_empty());
        assert_eq!(checked, 3 * xs.len(), "{name}: intervals without a truth");
    }
}

#[test]
fn a_stoprule_study_rejects_scene_tables_and_unknown_families() {
    let parse = |text: &str| {
        mediabench::experiment::Experiment::parse("s.toml", text, std::path::Path::new("."), "s")
            .map(|_| ())
            .map_err(|e| e.to_string())
    };
    let base = r#"
[stoprule]
families = ["normal"]
n_opt = [20]
samples = [[5, 100]]
confidence = [0.9]
[[stoprule.rules]]
label = "pov"
profile = "pov-3.8"
"#;
    assert_eq!(parse(base), Ok(()));
    let err = parse(&format!("[scenes]\nnames = [\"absemit\"]\n{base}")).unwrap_err();
    assert!(
        err.contains("s.toml:1:") && err.contains("[stoprule] study"),
        "{err}"
    );
    let err = parse(&base.replace("\"normal\"", "\"cauchy\"")).unwrap_err();
    assert!(err.contains("cauchy") && err.contains("lognormal"), "{err}");
    let err = parse(&base.replace("[[5, 100]]", "[[5, 5]]")).unwrap_err();
    assert!(err.contains("stoprule.samples"), "{err}");
    let err = parse(&base.replace("[0.9]", "[1.0]")).unwrap_err();
    assert!(err.contains("stoprule.confidence"), "{err}");
}

#[test]
fn the_study_headline_and_chart_keep_capped_cells_apart() {
    // The study's report answers "does the rule keep its promise" over the
    // cells where a rule can (n_opt ≤ max/2, docs/coverage.md §1): the
    // headline's largest shortfall per rule and measure is the largest over
    // the uncapped rows, with that row's Wilson interval, and the main
    // chart's points pool uncapped rows only. Both then agree with
    // docs/coverage.md §4: under the corrected rule, interval coverage is at
    // least nominal − 2 points for every family at min ≥ 5 and confidence
    // 0.9 and 0.99, and variance coverage is at least nominal − 2 points on
    // normal values (the bound is exact for them). Fixed seed, 20,000 trials
    // per cell: a point's standard error is ≤ 0.23 points (≤ 0.12 pooled),
    // so a true shortfall of 1 point beyond the bar fails with probability
    // > 0.99; with the capped cells pooled in, the normal variance point at
    // 0.99 falls to about 0.6 and the test fails.
    use mediabench::report::charts::calibration::stoprule_split;
    use mediabench::report::{data, headline};
    let dir = common::scratch("coverage", "capped-apart");
    std::fs::write(
        dir.join("study.toml"),
        r#"
name = "study"
seed = 20261213
trials = 20000
[stoprule]
families = ["normal", "exponential", "lognormal", "bernoulli"]
n_opt = [20, 200]
samples = [[5, 100], [10, 100]]
confidence = [0.9, 0.99]
[[stoprule.rules]]
label = "pov"
profile = "pov-3.8"
[[stoprule.rules]]
label = "corrected"
profile = "corrected"
"#,
    )
    .unwrap();
    common::mediabench_ok(
        &["run", "study.toml", "--out", "out", "--threads", "2"],
        &dir,
    );
    let r = data::load(&dir.join("out")).unwrap();
    let rows = r.stoprule.clone().unwrap();
    // Capped, by the file's own numbers: n_opt 200 > 100/2.
    let uncapped = |x: &data::StopRuleRow| {
        x.n_opt.parse::<f64>().unwrap() <= x.max.parse::<f64>().unwrap() / 2.0
    };
    assert_eq!(rows.iter().filter(|x| x.capped).count(), rows.len() / 2);
    assert!(rows.iter().all(|x| x.capped != uncapped(x)));
    assert!(rows.iter().all(|x| x.capped == (x.n_opt == "200")));

    let s = headline::study(&r).unwrap();
    for measure in ["interval", "variance"] {
        let w = s
            .worst
            .iter()
            .find(|w| w.rule == "corrected" && w.measure == measure)
            .unwrap();
        let row = rows
            .iter()
            .filter(|x| uncapped(x) && x.rule == "corrected" && x.measure == measure)
            .max_by(|a, b| {
                (a.confidence - a.rate.unwrap()).total_cmp(&(b.confidence - b.rate.unwrap()))
            })
            .unwrap();
        assert_eq!(w.shortfall, row.confidence - row.rate.unwrap());
        assert_eq!(w.wilson, (row.wilson_lo.unwrap(), row.wilson_hi.unwrap()));
        assert!(w.wilson.0 <= w.rate && w.rate <= w.wilson.1);
        assert_eq!(w.cells, 16);
        println!(
            "corrected {measure}: shortfall {:.4} at {} {} ({}), coverage {:.4} [{:.4}, {:.4}]",
            w.shortfall, w.family, w.confidence, w.setting, w.rate, w.wilson.0, w.wilson.1
        );
        if measure == "interval" {
            // docs/coverage.md §4's requirement, over every family.
            assert!(w.shortfall <= 0.02, "{w:?}");
            assert_eq!(w.kept, w.cells);
        }
    }
    // What the capped rows would have said: no rule keeps anything there.
    let capped = s
        .capped_worst
        .iter()
        .find(|w| w.rule == "corrected" && w.measure == "variance")
        .unwrap();
    assert!(capped.shortfall > 0.5, "{capped:?}");

    let (main, capped_panels) = stoprule_split(&rows);
    assert_eq!(main.len(), 8);
    assert_eq!(capped_panels.len(), 8);
    let mut checked = 0;
    for p in &main {
        let (family, measure) = p.title.split_once(": ").unwrap();
        for series in &p.series {
            for pt in &series.points {
                let pool: Vec<&data::StopRuleRow> = rows
                    .iter()
                    .filter(|x| {
                        uncapped(x)
                            && x.family == family
                            && x.measure == measure
                            && x.rule == series.label
                            && x.confidence == pt.nominal
                    })
                    .collect();
                let k: f64 = pool.iter().map(|x| x.covered.unwrap()).sum();
                let n: f64 = pool.iter().map(|x| x.trials.unwrap()).sum();
                assert_eq!(pool.len(), 2);
                assert!((pt.rate - k / n).abs() < 1e-12, "{family} {measure}");
                if series.label == "corrected" && (measure == "interval" || family == "normal") {
                    assert!(
                        pt.rate >= pt.nominal - 0.02,
                        "{family} {measure} at {}: {}",
                        pt.nominal,
                        pt.rate
                    );
                    checked += 1;
                }
            }
        }
    }
    assert_eq!(checked, 4 * 2 + 2);
}
