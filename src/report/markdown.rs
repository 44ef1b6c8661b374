//! report.md: the headline tables in Markdown, short enough to paste into
//! a CI summary.

use super::charts::style::sig;
use super::data::Results;
use super::headline::{Comparison, Headline, Study, PROMISE_TOLERANCE};
use std::fmt::Write;

/// How many of the largest errors, non-finite cells and compare rows
/// report.md lists.
pub const ROWS: usize = 5;

/// `n thing` or `n things`.
pub fn plural(n: usize, thing: &str) -> String {
    if n == 1 {
        format!("1 {thing}")
    } else {
        format!("{n} {thing}s")
    }
}

/// A table cell: `|` escaped.
fn md(s: &str) -> String {
    s.replace('|', "\\|")
}

/// A relative bias with its interval, e.g. `-0.012 ± 0.004`.
pub fn bias_text(b: Option<(f64, f64)>) -> String {
    b.map(|(b, ci)| format!("{} ± {}", sig(b, 2), sig(ci, 2)))
        .unwrap_or_else(|| "–".into())
}

/// An optional number with three significant digits.
pub fn opt(v: Option<f64>) -> String {
    v.map(|x| sig(x, 3)).unwrap_or_else(|| "–".into())
}

/// The short description of the run, from the manifest.
pub fn run_line(r: &Results) -> String {
    let m = &r.manifest;
    let get = |k: &str| m.get(k).cloned().unwrap_or(serde_json::Value::Null);
    let cells = get("cells").as_u64().unwrap_or(r.cells.len() as u64);
    let mut parts = vec![format!(
        "{cells} cells, {} trials per cell",
        get("trials_per_cell")
    )];
    if let Some(t) = get("start_unix").as_f64() {
        parts.push(super::html::utc(t));
    }
    if let Some(s) = get("shard").as_str() {
        parts.push(format!("shard {s}"));
    }
    parts.join(", ")
}

/// What the run ran under, from the manifest: its command-line overrides
/// (part of the result's identity), the other run options, and the build.
/// report.md and report.html print these lines at the top.
pub fn identity_lines(r: &Results) -> Vec<String> {
    let m = &r.manifest;
    let flags = |key: &str| -> Vec<String> {
        m.get(key)
            .and_then(|v| v.as_object())
            .map(|o| {
                o.iter()
                    .map(|(k, v)| match v.as_str() {
                        Some("true") => format!("`{k}`"),
                        Some(s) => format!("`{k} {s}`"),
                        None => format!("`{k} {v}`"),
                    })
                    .collect()
            })
            .unwrap_or_default()
    };
    let overrides = flags("overrides");
    let mut lines = vec![if m.get("overrides").is_none() {
        "Overrides: not recorded (a manifest from before overrides were)".to_string()
    } else if overrides.is_empty() {
        "Overrides: none (the experiment as written)".to_string()
    } else {
        format!("Overrides: {}", overrides.join(", "))
    }];
    let options = flags("run_options");
    if !options.is_empty() {
        lines.push(format!("Run options: {}", options.join(", ")));
    }
    let text = |k: &str| m.get(k).and_then(|v| v.as_str()).unwrap_or("unknown");
    let commit = text("git_commit");
    let mut build = format!("Build: commit {}", &commit[..commit.len().min(12)]);
    match text("git_dirty") {
        "yes" => build.push_str(" with uncommitted changes"),
        "no" => {}
        _ => build.push_str(" (clean or not: unknown)"),
    }
    build.push_str(&format!(
        ", {}, build id {}",
        text("rustc_version"),
        text("build_id")
    ));
    lines.push(build);
    lines.extend(engine_lines(m));
    lines.extend(unrenderable_lines(r));
    lines
}

/// The cells POV-Ray cannot render, grouped by reason (summary.csv's
/// rejected rows whose message starts "not renderable by POV-Ray").
fn unrenderable_lines(r: &Results) -> Vec<String> {
    const PREFIX: &str = "not renderable by POV-Ray: ";
    let mut by: Vec<(String, Vec<String>)> = Vec::new();
    for c in &r.cells {
        let Some(reason) = c.message.strip_prefix(PREFIX) else {
            continue;
        };
        // The reason without per-cell counts, so that alike cells group.
        let key = if reason.contains("clip at 1") {
            "a pixel reads 65535: the value would clip at 1".to_string()
        } else if reason.contains("quantisation") {
            "the mean value is below 4 16-bit codes: quantisation (1/131070 per pixel) dominates"
                .to_string()
        } else {
            reason.to_string()
        };
        match by.iter_mut().find(|(k, _)| *k == key) {
            Some((_, v)) => v.push(format!("`{}`", c.cell)),
            None => by.push((key, vec![format!("`{}`", c.cell)])),
        }
    }
    by.into_iter()
        .map(|(k, v)| {
            format!(
                "Not renderable by POV-Ray ({} cells, rows in summary.csv with the exact reason): {k}: {}",
                v.len(),
                v.join(", ")
            )
        })
        .collect()
}

/// The engines' lines (docs/engine.md §5): which binary rendered which
/// configurations, and what an engine cell's trials are.
fn engine_lines(m: &serde_json::Value) -> Vec<String> {
    let Some(list) = m.get("engines").and_then(|v| v.as_array()) else {
        return Vec::new();
    };
    let mut lines = Vec::new();
    for e in list {
        let text = |k: &str| e.get(k).and_then(|v| v.as_str()).unwrap_or("unknown");
        let configs: Vec<String> = e
            .get("configs")
            .and_then(|v| v.as_array())
            .map(|a| {
                a.iter()
                    .filter_map(|x| x.as_str())
                    .map(|x| format!("`{x}`"))
                    .collect()
            })
            .unwrap_or_default();
        let mut line = format!(
            "Engine: {} = `{}` ({}, {}) rendered {}",
            text("engine"),
            text("path"),
            text("version"),
            text("checksum"),
            configs.join(", ")
        );
        let num = |k: &str| e.get(k).and_then(|v| v.as_f64());
        if let (Some(h), Some(t)) = (num("harness_seconds"), num("timing_trace_seconds")) {
            if t > 0.0 {
                line.push_str(&format!(
                    "; the harness's own time (export, PNG decoding, bookkeeping) was {:.1}% of POV-Ray's trace time in the timing renders",
                    100.0 * h / t
                ));
            }
        }
        lines.push(line);
    }
    lines.push(
        "Engine cells: each render restarts POV-Ray's 32768-entry media random table, so a \
         repeated render repeats exactly. An engine cell's trials are therefore the pixels of \
         one data render, sized so that its draws stay within the table (summary.csv \
         `shared_trials` counts pixels that reuse entries), never repeated renders; every \
         engine cell draws the same table entries, so engine cells are paired across runs and \
         builds. Their values are 16-bit codes: each error has the quantisation bound \
         1/131070 per pixel beside it (`quant_bound`); their samples columns are empty \
         (POV-Ray counts media samples per image: `draws_per_pixel`); they have no timing \
         batches, so the efficiency table takes the model's cells only"
            .to_string(),
    );
    lines
}

/// Writes the comparison summary.
fn comparison(out: &mut String, c: &Comparison) {
    let counts: Vec<String> = c
        .counts
        .iter()
        .filter(|(_, n)| *n > 0)
        .map(|(v, n)| format!("{n} {v}"))
        .collect();
    let _ = writeln!(
        out,
        "\n**Comparison with baseline** (compare.csv, cell × metric rows): {}.",
        if counts.is_empty() {
            "no rows".into()
        } else {
            counts.join(", ")
        }
    );
    for (what, rows) in [("Regressed", &c.regressed), ("Improved", &c.improved)] {
        if rows.is_empty() {
            continue;
        }
        let list: Vec<String> = rows
            .iter()
            .take(ROWS)
            .map(|r| format!("`{}` {} {}", r.cell, r.metric, r.change))
            .collect();
        let more = if rows.len() > ROWS {
            format!(" and {} more", rows.len() - ROWS)
        } else {
            String::new()
        };
        let _ = writeln!(out, "{what}: {}{more}.", list.join("; "));
    }
}

/// The non-finite and large-error lines.
fn nonfinite(out: &mut String, h: &Headline) {
    let nf = &h.nonfinite;
    if nf.trials == 0 {
        let _ = writeln!(out, "\n**Non-finite estimates:** none in {} trials.", nf.of);
    } else {
        let list: Vec<String> = nf
            .cells
            .iter()
            .take(ROWS)
            .map(|(c, n, t)| format!("`{}` {n}/{t}", md(c)))
            .collect();
        let _ = writeln!(
            out,
            "\n**Non-finite estimates:** {} of {} trials, in {}: {}{}.",
            nf.trials,
            nf.of,
            plural(nf.cells.len(), "cell"),
            list.join(", "),
            if nf.cells.len() > ROWS { ", …" } else { "" }
        );
    }
    let _ = writeln!(
        out,
        "\n{} of {} cells have a relative RMSE above {}; {} rejected.",
        h.large_errors,
        h.cells,
        sig(super::charts::stability::LARGE_ERROR, 2),
        h.rejected
    );
}

/// The error-against-time answer's title.
pub const ANSWER_TITLE: &str = "Which configuration gives the least error for the time spent?";

/// What the answer's figures are (docs/efficiency.md).
pub const ANSWER_LEAD: &str = "Per scene group, the most efficient configuration: the highest \
    1/(relative MSE × ns per ray) of the geometric means over the group's scenes of its relative RMSE \
    and its median-batch time per ray; it lies on the group's Pareto frontier of time and error. \
    Configurations whose error is below the reference's error bound on every scene are exact: listed \
    by time, with no efficiency. \"bias\": the error is mostly bias (|bias| beyond its 95% interval and \
    bias² > MSE/2) on most of the group's scenes, structured in an image rather than noise.";

/// The answer table's header.
pub const ANSWER_HEAD: [&str; 8] = [
    "scene group",
    "scenes",
    "least error for the time",
    "rel. RMSE",
    "ns/ray",
    "error",
    "runner-up (less efficient by)",
    "exact (fastest first)",
];

/// The answer table's rows, one per scene group, plain text with code
/// spans in backticks.
pub fn answer_rows(answers: &[crate::report::efficiency::Answer]) -> Vec<[String; 8]> {
    use crate::report::efficiency::ratio_text;
    answers
        .iter()
        .map(|a| {
            let exact: Vec<String> = a
                .exact()
                .iter()
                .take(3)
                .map(|e| format!("`{}` ({} ns)", e.config, sig(e.ns_per_ray, 3)))
                .collect();
            let n_exact = a.exact().len();
            let exact = if exact.is_empty() {
                "–".to_string()
            } else if n_exact > 3 {
                format!("{}, and {} more", exact.join(", "), n_exact - 3)
            } else {
                exact.join(", ")
            };
            let (best, err, ns, kind, runner) = match a.best() {
                Some(b) => (
                    format!("`{}`", b.config),
                    sig(b.rel_rmse, 3),
                    sig(b.ns_per_ray, 3),
                    if b.bias() {
                        format!("bias ({}/{} scenes)", b.bias_scenes, b.scenes)
                    } else {
                        "noise".to_string()
                    },
                    a.runner_up()
                        .map(|u| {
                            format!(
                                "`{}` ({})",
                                u.config,
                                ratio_text(
                                    b.efficiency.unwrap_or(0.0) / u.efficiency.unwrap_or(0.0)
                                )
                            )
                        })
                        .unwrap_or_else(|| "–".into()),
                ),
                None => (
                    "every configuration is exact".to_string(),
                    "–".into(),
                    "–".into(),
                    "–".into(),
                    "–".into(),
                ),
            };
            [
                a.group.clone(),
                a.scenes.to_string(),
                best,
                err,
                ns,
                kind,
                runner,
                exact,
            ]
        })
        .collect()
}

/// The defaults section's lead.
pub const DEFAULTS_LEAD: &str = "Documented against actual defaults: the sampling keywords' defaults that \
    the POV-Ray 3.6 documentation gives (profile doc-3.6) against those each profile really runs at the \
    scene's #version, as `mediabench defaults --profile P --pov-version V` prints them; only the keywords \
    that differ are listed.";

/// The defaults table: (header, rows) per profile and `#version`.
pub fn defaults_settings_rows(d: &crate::report::defaults::Defaults) -> Vec<[String; 3]> {
    d.settings
        .iter()
        .filter(|s| s.profile != crate::report::defaults::DOCUMENTED)
        .map(|s| {
            let diff: Vec<String> = s
                .differing()
                .iter()
                .map(|k| format!("{} {} → {}", k.name, k.documented, k.actual))
                .collect();
            [
                s.profile.clone(),
                s.version.clone(),
                if diff.is_empty() {
                    "none: the documented defaults".into()
                } else {
                    diff.join("; ")
                },
            ]
        })
        .collect()
}

/// The outcome table's header.
pub const OUTCOME_HEAD: [&str; 8] = [
    "scene group",
    "profile",
    "#version",
    "scenes",
    "documented: rel. RMSE, ns/ray",
    "actual: rel. RMSE, ns/ray",
    "error ×",
    "time ×",
];

/// The outcome table's rows (the groups; the all-scenes rows are the
/// sentences).
pub fn outcome_rows(d: &crate::report::defaults::Defaults) -> Vec<[String; 8]> {
    use crate::report::defaults::{times, ALL};
    d.outcomes
        .iter()
        .filter(|o| o.group != ALL)
        .map(|o| {
            [
                o.group.clone(),
                o.profile.clone(),
                o.version.clone(),
                o.scenes.to_string(),
                format!(
                    "{}, {}",
                    sig(o.documented_error, 3),
                    sig(o.documented_ns, 3)
                ),
                format!("{}, {}", sig(o.actual_error, 3), sig(o.actual_ns, 3)),
                times(o.actual_error / o.documented_error),
                times(o.actual_ns / o.documented_ns),
            ]
        })
        .collect()
}

fn defaults(out: &mut String, d: &crate::report::defaults::Defaults) {
    let _ = writeln!(out, "\n**{}**\n", DEFAULTS_LEAD);
    let _ = writeln!(out, "| profile | #version | documented → actual |");
    let _ = writeln!(out, "|---|---|---|");
    for r in defaults_settings_rows(d) {
        let _ = writeln!(out, "| {} | {} | {} |", md(&r[0]), md(&r[1]), md(&r[2]));
    }
    let _ = writeln!(out, "\n**What each set of defaults gives:**\n");
    for o in d
        .outcomes
        .iter()
        .filter(|o| o.group == crate::report::defaults::ALL)
    {
        let _ = writeln!(out, "- {}.", md(&o.sentence()));
    }
    let _ = writeln!(out, "\n| {} |", OUTCOME_HEAD.join(" | "));
    let _ = writeln!(out, "|---|---|---|---:|---:|---:|---:|---:|");
    for r in outcome_rows(d) {
        let cells: Vec<String> = r.iter().map(|v| md(v)).collect();
        let _ = writeln!(out, "| {} |", cells.join(" | "));
    }
}

/// The stability suite's answer: is it stable, and whose fault is it?
pub fn stability_answer(v: &crate::report::headline::Verdicts) -> String {
    let get = |k: &str| {
        v.counts
            .iter()
            .find(|(n, _)| n == k)
            .map(|x| x.1)
            .unwrap_or(0)
    };
    let all: usize = v.counts.iter().map(|x| x.1).sum();
    let (ok, faithful, limit, defect) = (
        get("ok"),
        get("faithful"),
        get("method-limit"),
        get("harness-defect"),
    );
    let other = all - ok - faithful - limit - defect;
    format!(
        "Is it stable, and whose fault is it? {ok} of {all} cells are stable (finite, radiance ≥ 0, \
         transmittance in [0, 1], no blow-up). Of the other {}: {faithful} are faithful (POV-Ray itself \
         does this; the fault is POV-Ray's and is reproduced on purpose), {limit} are limits of the method \
         (the documented method cannot do better there, in POV-Ray and here alike) and {defect} are harness \
         defects (mediabench's fault){}.",
        all - ok,
        if other > 0 {
            format!("; {other} have another verdict")
        } else {
            String::new()
        }
    )
}

/// The study table's header.
pub const STUDY_HEAD: [&str; 7] = [
    "rule",
    "measure",
    "uncapped cells keeping it",
    "largest shortfall",
    "coverage there (95% Wilson)",
    "family, confidence",
    "setting",
];

/// The study table's rows, one per rule and measure.
pub fn study_rows(s: &Study) -> Vec<[String; 7]> {
    s.worst
        .iter()
        .map(|w| {
            [
                w.rule.clone(),
                w.measure.clone(),
                format!("{} of {}", w.kept, w.cells),
                sig(w.shortfall, 3),
                format!(
                    "{} [{}, {}]",
                    sig(w.rate, 4),
                    sig(w.wilson.0, 4),
                    sig(w.wilson.1, 4)
                ),
                format!("{}, {}", w.family, sig(w.confidence, 3)),
                w.setting.clone(),
            ]
        })
        .collect()
}

/// The study's lead sentence.
pub fn study_lead(s: &Study) -> String {
    format!(
        "Does each rule keep its promise? stoprule.csv has {} rows; {} of them are capped \
         (n_opt > max/2, where no rule can keep the promise within max samples) and are set apart. \
         Over the uncapped rows, a cell keeps the promise when its empirical coverage is at least \
         nominal − {}.",
        s.rows,
        s.capped_rows,
        sig(PROMISE_TOLERANCE, 2)
    )
}

/// The note on the capped rows.
pub fn study_capped_note(s: &Study) -> Option<String> {
    if s.capped_worst.is_empty() {
        return None;
    }
    let list: Vec<String> = s
        .capped_worst
        .iter()
        .map(|w| {
            format!(
                "{} {} {} ({}, {})",
                w.rule,
                w.measure,
                sig(w.shortfall, 3),
                w.family,
                w.setting
            )
        })
        .collect();
    Some(format!(
        "Capped rows, not a verdict on any rule: largest shortfalls {}.",
        list.join("; ")
    ))
}

fn study(out: &mut String, s: &Study) {
    let _ = writeln!(out, "\n**Stop-rule isolation study.** {}\n", study_lead(s));
    let _ = writeln!(out, "| {} |", STUDY_HEAD.join(" | "));
    let _ = writeln!(out, "|---|---|---:|---:|---:|---|---|");
    for row in study_rows(s) {
        let cells: Vec<String> = row
            .iter()
            .enumerate()
            .map(|(i, v)| {
                if i == 0 {
                    format!("`{}`", md(v))
                } else {
                    md(v)
                }
            })
            .collect();
        let _ = writeln!(out, "| {} |", cells.join(" | "));
    }
    if let Some(n) = study_capped_note(s) {
        let _ = writeln!(out, "\n{}", md(&n));
    }
}

/// report.md of `r`.
pub fn markdown(r: &Results, h: &Headline) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "## mediabench report: {}\n", md(&r.experiment()));
    let _ = writeln!(out, "{}.", run_line(r));
    for line in identity_lines(r) {
        let _ = writeln!(out, "\n{}.", md(&line));
    }
    if !h.answers.is_empty() {
        let _ = writeln!(out, "\n**{}** {}\n", ANSWER_TITLE, ANSWER_LEAD);
        let _ = writeln!(out, "| {} |", ANSWER_HEAD.join(" | "));
        let _ = writeln!(out, "|---|---:|---|---:|---:|---|---|---|");
        for row in answer_rows(&h.answers) {
            let cells: Vec<String> = row.iter().map(|v| md(v)).collect();
            let _ = writeln!(out, "| {} |", cells.join(" | "));
        }
    }
    if !h.largest.is_empty() {
        let _ = writeln!(out, "\n**Largest errors:**\n");
        let _ = writeln!(out, "| cell | rel. RMSE | rel. bias ± 95% | samples/ray |");
        let _ = writeln!(out, "|---|---:|---:|---:|");
        for l in h.largest.iter().take(ROWS) {
            let _ = writeln!(
                out,
                "| `{}` | {} | {} | {} |",
                md(&l.cell),
                sig(l.rel_rmse, 3),
                bias_text(l.rel_bias),
                opt(l.samples_mean)
            );
        }
    }
    if h.cells > 0 {
        nonfinite(&mut out, h);
    }
    if let Some(s) = &h.study {
        study(&mut out, s);
    }
    if let Some(d) = &h.defaults {
        defaults(&mut out, d);
    }
    if let Some(rows) = &h.canonical {
        let _ = writeln!(
            out,
            "\n**Canonical transmittance study**: per profile and region, the lowest median \
             variance × lookups and the lowest (variance + bias²) × lookups; biased = cells off the \
             truth beyond the Šidák critical z (family α 0.01):\n"
        );
        let _ = writeln!(
            out,
            "| profile | region | cells | lowest var × lookups | biased in | lowest MSE × lookups | biased in |"
        );
        let _ = writeln!(out, "|---|---|---:|---|---|---|---|");
        let biased = |e: &super::headline::RankedEstimator| {
            if e.biased_cells == 0 {
                "nowhere".to_string()
            } else {
                format!(
                    "{} (≤ {}%)",
                    plural(e.biased_cells, "cell"),
                    sig(100.0 * e.max_rel_bias, 2)
                )
            }
        };
        for b in rows {
            let _ = writeln!(
                out,
                "| {} | {} | {} | `{}` ({}) | {} | `{}` ({}) | {} |",
                md(&b.profile),
                md(&b.region),
                b.cells,
                md(&b.by_variance.estimator),
                sig(b.by_variance.score, 3),
                biased(&b.by_variance),
                md(&b.by_mse.estimator),
                sig(b.by_mse.score, 3),
                biased(&b.by_mse)
            );
        }
    }
    if let Some(v) = &h.stability {
        let counts: Vec<String> = v.counts.iter().map(|(k, n)| format!("{n} {k}")).collect();
        let _ = writeln!(out, "\n**Stability verdicts:** {}.", counts.join(", "));
        let _ = writeln!(out, "{}", stability_answer(v));
        if !v.defects.is_empty() {
            let list: Vec<String> = v
                .defects
                .iter()
                .take(ROWS)
                .map(|(c, i)| format!("`{}` ({i})", md(c)))
                .collect();
            let _ = writeln!(
                out,
                "Harness defects: {}{}.",
                list.join(", "),
                if v.defects.len() > ROWS { ", …" } else { "" }
            );
        }
    }
    out.push_str(&super::switching::markdown(r));
    if let Some(c) = &h.comparison {
        comparison(&mut out, c);
    }
    let _ = writeln!(
        out,
        "\nCharts, the manifest and links to every data file: report.html beside this file; \
         the full per-cell table is summary.csv (columns in docs/columns.md)."
    );
    out
}
