//! "What each proposed change buys" (docs/proposals.md §3, §4): within
//! one results directory, every cell whose base label is `GROUP-X` is
//! compared with the same scene's `GROUP-base` cell by compare's own
//! metrics and tests ([`super::metrics::cell_rows`]), and Holm's
//! correction runs over the whole section's family ([`super::verdict`]),
//! so a change counts only when it is significant and beyond the noise
//! threshold, exactly as in `mediabench compare`.
//!
//! The section is written as proposals.md and appended to report.md by
//! the driver, `mediabench report` and `mediabench merge`, for any
//! directory whose labels follow the convention (experiments/proposals.toml).

use super::load::{self, ResultsDir};
use super::{metrics, runnoise, verdict, CompareError, Options, Row, Verdict};
use crate::report::data::{self, Cell};
use std::collections::{BTreeMap, HashMap};
use std::fmt::Write as _;
use std::path::Path;

/// The section's title.
pub const TITLE: &str = "What each proposed change buys";

/// One compared pair: a change's cell against its group's base cell.
struct Pair {
    group: String,
    change: String,
    scene: String,
    scene_group: String,
    base: usize,
    cand: usize,
    rows: std::ops::Range<usize>,
}

/// What each change means, for the section's headings.
fn describe(change: &str) -> &'static str {
    match change {
        "p1" => "P1: method 3's shared end points weighted as shared (`method3 = shared`)",
        "p2" => "P2: method 3's jittered samples clamped into their interval (`method3_clamp`)",
        "p3" => "P3: method 3's descent recomputes the un-jittered midpoint (`method3_recompute`)",
        "p4" => "P4: method 2's jitter centred and bounded to its stratum (`jitter = centred`)",
        "p5" => "P5: the stop rule corrected (`chi2 = exact`, no Max+1, `stop_min_n = 10`, `stop_rule = ucb`)",
        "p6" => "P6: minimum samples scaled with the interval's geometric length (`samples_length = 0.5`)",
        "p7" => "P7: method 3 attenuates every sample (`method3_per_sample`)",
        "p9" => "P9: 3.7.0's method 3 (`method3 = v35`), the change 3.7.1 already made, reversed",
        "all" => "all of P1-P7 together (pov-3.8 with float32 colours)",
        "corrected" => "the corrected profile (docs/switches.md)",
        _ => "",
    }
}

/// The base label of a cell's configuration (its label up to `@`).
fn base_label(c: &Cell) -> &str {
    c.config.split('@').next().unwrap_or(&c.config)
}

/// `summary.csv`'s density lookups per ray, by cell.
fn lookups(dir: &Path) -> Result<HashMap<String, f64>, CompareError> {
    let path = dir.join(crate::report::layout::SUMMARY);
    let bad = |e: String| CompareError::Input(format!("{}: {e}", path.display()));
    let mut rdr = csv::Reader::from_path(&path).map_err(|e| bad(e.to_string()))?;
    let headers = rdr.headers().map_err(|e| bad(e.to_string()))?.clone();
    let col = |name: &str| headers.iter().position(|h| h == name);
    let (Some(cell), Some(evals)) = (col("cell"), col("density_evals_per_ray")) else {
        return Ok(HashMap::new());
    };
    let mut out = HashMap::new();
    for rec in rdr.records() {
        let rec = rec.map_err(|e| bad(e.to_string()))?;
        if let Some(v) = rec.get(evals).and_then(|s| s.parse::<f64>().ok()) {
            out.insert(rec.get(cell).unwrap_or("").to_string(), v);
        }
    }
    Ok(out)
}

/// The section for the results directory `dir`, or `None` when its labels
/// hold no `GROUP-base` cell with a `GROUP-X` partner.
pub fn section(dir: &Path, opts: &Options) -> Result<Option<String>, CompareError> {
    let r = data::load(dir).map_err(|e| CompareError::Input(e.to_string()))?;
    let mut bases: HashMap<(String, String), usize> = HashMap::new();
    for (i, c) in r.cells.iter().enumerate() {
        if let Some(g) = base_label(c).strip_suffix("-base") {
            bases.insert((g.to_string(), c.scene.clone()), i);
        }
    }
    if bases.is_empty() {
        return Ok(None);
    }
    let d: ResultsDir = load::load(dir)?;
    let evals = lookups(dir)?;
    let mut pairs = Vec::new();
    let mut rows: Vec<Row> = Vec::new();
    for (ci, c) in r.cells.iter().enumerate() {
        let label = base_label(c);
        let Some((group, change)) = label.split_once('-') else {
            continue;
        };
        if change == "base" || !c.ran() {
            continue;
        }
        let Some(&bi) = bases.get(&(group.to_string(), c.scene.clone())) else {
            continue;
        };
        if !r.cells[bi].ran() {
            continue;
        }
        let (Some(&db), Some(&dc)) = (d.index.get(&r.cells[bi].cell), d.index.get(&c.cell)) else {
            continue;
        };
        let mut cell_rows = metrics::cell_rows(
            &d.with_trials(db)?,
            &d.with_trials(dc)?,
            opts.time.then(|| Some(runnoise::Drift::same_run())),
            false,
        );
        for row in &mut cell_rows {
            row.cell.clone_from(&c.cell);
        }
        let start = rows.len();
        rows.extend(cell_rows);
        pairs.push(Pair {
            group: group.to_string(),
            change: change.to_string(),
            scene: c.scene.clone(),
            scene_group: c.group.clone(),
            base: bi,
            cand: ci,
            rows: start..rows.len(),
        });
    }
    if pairs.is_empty() {
        return Ok(None);
    }
    let family = verdict::decide(&mut rows, opts);
    Ok(Some(render(&r.cells, &pairs, &rows, &evals, opts, family)))
}

fn pct(x: f64) -> String {
    if x.is_finite() {
        format!("{:+.1}%", 100.0 * x)
    } else {
        "n/a".into()
    }
}

fn num(x: Option<f64>) -> String {
    if x == Some(0.0) {
        return "0".into();
    }
    match x {
        Some(v) if v.is_finite() && (v.abs() >= 1e4 || v.abs() < 1e-3) => format!("{v:.2e}"),
        Some(v) if v.is_finite() => format!("{v:.4}"),
        Some(v) => format!("{v}"),
        None => "–".into(),
    }
}

fn bias_text(c: &Cell) -> String {
    match c.worst_rel_bias() {
        Some((b, ci)) => format!("{} ± {}", num(Some(b)), num(Some(ci))),
        None => "–".into(),
    }
}

/// One metric's verdict of a pair, in words: `+12.0%↑` (regressed),
/// `−30.1%↓` (improved), `=` (unchanged).
fn mark(rows: &[Row], metric: &str) -> String {
    match rows.iter().find(|r| r.metric == metric) {
        Some(r) => match r.verdict {
            Verdict::Regressed => format!("worse {}", pct(r.change.unwrap_or(f64::NAN))),
            Verdict::Improved => format!("better {}", pct(r.change.unwrap_or(f64::NAN))),
            _ => "=".into(),
        },
        None => "–".into(),
    }
}

/// Counts of (improved, regressed) verdicts of `metric` over `pairs`.
fn counts(pairs: &[&Pair], rows: &[Row], metric: &str) -> (usize, usize) {
    let mut imp = 0;
    let mut reg = 0;
    for p in pairs {
        for r in &rows[p.rows.clone()] {
            if r.metric == metric {
                match r.verdict {
                    Verdict::Improved => imp += 1,
                    Verdict::Regressed => reg += 1,
                    _ => {}
                }
            }
        }
    }
    (imp, reg)
}

const METRICS: [(&str, &str); 4] = [
    ("bias", "bias"),
    ("rmse", "RMSE"),
    ("samples", "samples"),
    ("time", "time"),
];

/// The median of `f` over `cells`, where defined.
fn median_of(cells: impl Iterator<Item = Option<f64>>) -> Option<f64> {
    let mut v: Vec<f64> = cells.flatten().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    Some(v[v.len() / 2])
}

/// Medians over `pairs` of a figure before (base) and after (the change).
fn before_after(pairs: &[&Pair], cells: &[Cell], f: impl Fn(&Cell) -> Option<f64>) -> String {
    let b = median_of(pairs.iter().map(|p| f(&cells[p.base])));
    let a = median_of(pairs.iter().map(|p| f(&cells[p.cand])));
    format!("{} → {}", num(b), num(a))
}

fn abs_bias(c: &Cell) -> Option<f64> {
    c.worst_rel_bias().map(|(b, _)| b.abs())
}

fn ns_of(c: &Cell) -> Option<f64> {
    c.timing.as_ref().and_then(|t| t.ns_per_ray_median)
}

/// A plain-words line for one change over its pairs.
fn verdict_line(pairs: &[&Pair], rows: &[Row], cells: &[Cell]) -> String {
    let n = pairs.len();
    let mut parts = Vec::new();
    for (m, name) in METRICS {
        let (imp, reg) = counts(pairs, rows, m);
        if imp + reg == 0 {
            continue;
        }
        parts.push(format!("{name} better on {imp}, worse on {reg}"));
    }
    let medians = format!(
        "medians |bias| {}, rel. RMSE {}, samples/ray {}, ns/ray {}",
        before_after(pairs, cells, abs_bias),
        before_after(pairs, cells, |c| c.rel_rmse),
        before_after(pairs, cells, |c| c.samples_mean),
        before_after(pairs, cells, ns_of),
    );
    if parts.is_empty() {
        format!("moves nothing measurable on any of its {n} scenes ({medians})")
    } else {
        format!("of {n} scenes: {} ({medians})", parts.join("; "))
    }
}

fn render(
    cells: &[Cell],
    pairs: &[Pair],
    rows: &[Row],
    evals: &HashMap<String, f64>,
    opts: &Options,
    family: usize,
) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "## {TITLE}\n");
    let _ = writeln!(
        out,
        "Every change against pov-3.8 alone at its group's settings (experiments/proposals.toml; \
         docs/proposals.md). Tests as in `mediabench compare`: Mann–Whitney U on the per-trial \
         squared errors (RMSE), samples and timing batches (time), Welch's t on the bias; Holm \
         over all {family} tests of this section at α = {}, noise threshold {}% ({}% for time), \
         error floor {}. \"=\" means no significant change beyond the noise threshold. Bias is \
         the relative bias of the worst channel with its 95% half-width, before → after.\n",
        opts.alpha,
        100.0 * opts.noise,
        100.0 * opts.time_noise,
        opts.error_floor
    );
    // Change -> its pairs, in first-seen order of (group, change).
    let mut order: Vec<(String, String)> = Vec::new();
    let mut groups_seen: Vec<&str> = Vec::new();
    let mut by: BTreeMap<(String, String), Vec<&Pair>> = BTreeMap::new();
    for p in pairs {
        let k = (p.group.clone(), p.change.clone());
        if !by.contains_key(&k) {
            order.push(k.clone());
        }
        if !groups_seen.contains(&p.group.as_str()) {
            groups_seen.push(&p.group);
        }
        by.entry(k).or_default().push(p);
    }
    // Groups in file order; within a group P1..P9, then all, corrected.
    let rank = |c: &str| match c {
        "all" => 100,
        "corrected" => 101,
        _ => c
            .strip_prefix('p')
            .and_then(|n| n.parse::<u32>().ok())
            .unwrap_or(99),
    };
    order.sort_by_key(|(g, c)| {
        (
            groups_seen
                .iter()
                .position(|x| x == g)
                .unwrap_or(usize::MAX),
            rank(c),
        )
    });
    let _ = writeln!(out, "### Verdicts\n");
    let mut nothing = Vec::new();
    for k in &order {
        let ps = &by[k];
        let line = verdict_line(ps, rows, cells);
        if line.starts_with("moves nothing") {
            nothing.push(format!("{}-{}", k.0, k.1));
        }
        let _ = writeln!(out, "- **{}-{}** ({}): {line}.", k.0, k.1, describe(&k.1));
    }
    let _ = writeln!(
        out,
        "\nChanges that move nothing measurable: {}.\n",
        if nothing.is_empty() {
            "none".to_string()
        } else {
            nothing.join(", ")
        }
    );
    for k in &order {
        let ps = &by[k];
        let _ = writeln!(out, "### {}-{}: {}\n", k.0, k.1, describe(&k.1));
        // Per scene group: counts of verdicts.
        let mut groups: Vec<&str> = Vec::new();
        for p in ps {
            if !groups.contains(&p.scene_group.as_str()) {
                groups.push(&p.scene_group);
            }
        }
        let _ = writeln!(
            out,
            "| scene group | scenes | bias, RMSE, samples, time: better/worse | median abs. bias | median rel. RMSE | median samples/ray | median lookups/ray | median ns/ray |\n|---|---|---|---|---|---|---|---|"
        );
        for g in &groups {
            let gp: Vec<&Pair> = ps.iter().copied().filter(|p| p.scene_group == *g).collect();
            let mut line = format!("| {g} | {} | ", gp.len());
            let tallies: Vec<String> = METRICS
                .iter()
                .map(|(m, _)| {
                    let (i, r) = counts(&gp, rows, m);
                    format!("{i}/{r}")
                })
                .collect();
            line.push_str(&tallies.join(", "));
            let lk = |c: &Cell| evals.get(&c.cell).copied();
            let _ = write!(
                line,
                " | {} | {} | {} | {} | {} |",
                before_after(&gp, cells, abs_bias),
                before_after(&gp, cells, |c| c.rel_rmse),
                before_after(&gp, cells, |c| c.samples_mean),
                before_after(&gp, cells, lk),
                before_after(&gp, cells, ns_of),
            );
            let _ = writeln!(out, "{line}");
        }
        let _ = writeln!(
            out,
            "\n| group | scene | bias before → after | rel. RMSE before → after | RMSE | samples/ray | lookups/ray | ns/ray | time |\n|---|---|---|---|---|---|---|---|---|"
        );
        let mut sorted = ps.clone();
        sorted.sort_by(|a, b| {
            groups
                .iter()
                .position(|g| *g == a.scene_group)
                .cmp(&groups.iter().position(|g| *g == b.scene_group))
        });
        for p in sorted {
            let (b, c) = (&cells[p.base], &cells[p.cand]);
            let rr = &rows[p.rows.clone()];
            let _ = writeln!(
                out,
                "| {} | {} | {} → {} | {} → {} | {} | {} → {} | {} → {} | {} → {} | {} |",
                p.scene_group,
                p.scene,
                bias_text(b),
                bias_text(c),
                num(b.rel_rmse),
                num(c.rel_rmse),
                mark(rr, "rmse"),
                num(b.samples_mean),
                num(c.samples_mean),
                num(evals.get(&b.cell).copied()),
                num(evals.get(&c.cell).copied()),
                num(ns_of(b)),
                num(ns_of(c)),
                mark(rr, "time"),
            );
        }
        let _ = writeln!(out);
    }
    out
}

/// Writes the section as proposals.md into `dir` and appends it to
/// report.md there; does nothing for a directory without proposals
/// cells. Returns whether it wrote.
pub fn write(dir: &Path) -> Result<bool, CompareError> {
    let Some(text) = section(dir, &Options::default())? else {
        return Ok(false);
    };
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| CompareError::Io { path, source }
    };
    let p = dir.join(crate::report::layout::PROPOSALS_MD);
    crate::fsutil::write_atomic(&p, text.as_bytes()).map_err(io(&p))?;
    let md = dir.join(crate::report::layout::REPORT_MD);
    let mut report = std::fs::read_to_string(&md).map_err(io(&md))?;
    if let Some(at) = report.find(&format!("## {TITLE}")) {
        report.truncate(at);
    }
    if !report.ends_with("\n\n") {
        report.push('\n');
    }
    report.push_str(&text);
    crate::fsutil::write_atomic(&md, report.as_bytes()).map_err(io(&md))?;
    Ok(true)
}
