//! report.html: one self-contained page per results directory. The SVG
//! charts are inlined and the embedded Noto Sans is an @font-face data
//! URI, so the page needs nothing but itself; it links to the CSV files
//! and PNG charts beside it. It has no script.

use super::charts::style::sig;
use super::charts::Chart;
use super::data::Results;
use super::headline::{Comparison, Headline};
use super::layout;
use super::markdown::{bias_text, identity_lines, opt, run_line};
use std::fmt::Write;

/// Escapes text for HTML.
pub fn esc(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&#39;"),
            c => o.push(c),
        }
    }
    o
}

/// Standard base64 (with padding).
pub fn base64(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut o = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for ch in bytes.chunks(3) {
        let b = [ch[0], *ch.get(1).unwrap_or(&0), *ch.get(2).unwrap_or(&0)];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for (i, shift) in [18, 12, 6, 0].into_iter().enumerate() {
            if i <= ch.len() {
                o.push(A[((n >> shift) & 63) as usize] as char);
            } else {
                o.push('=');
            }
        }
    }
    o
}

/// A Unix time as `YYYY-MM-DD HH:MM:SS UTC`.
pub fn utc(t: f64) -> String {
    if !t.is_finite() || t < 0.0 {
        return format!("{t}");
    }
    let secs = t as i64;
    let (days, rem) = (secs.div_euclid(86400), secs.rem_euclid(86400));
    // Civil date from days since 1970-01-01 (Howard Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}-{m:02}-{d:02} {:02}:{:02}:{:02} UTC",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

const CSS: &str = "
body{font-family:'Noto Sans Embedded',sans-serif;margin:0 auto;max-width:1500px;padding:0 24px 48px;color:#111;line-height:1.45}
svg text{font-family:'Noto Sans Embedded',sans-serif}
h1{font-size:28px;margin:24px 0 4px}h2{font-size:22px;margin:32px 0 8px;border-bottom:1px solid #ccc}
table{border-collapse:collapse;margin:8px 0 16px;font-size:15px}
th,td{border:1px solid #ccc;padding:3px 8px;text-align:left;vertical-align:top}
td.n{text-align:right;font-variant-numeric:tabular-nums}th{background:#f3f3f3}
code{font-size:14px}figure{margin:16px 0 32px}figure svg{max-width:100%;height:auto;border:1px solid #eee}
figcaption{max-width:1100px;font-size:15px;color:#333}nav a{margin-right:14px}
.note{color:#555;font-size:15px}
";

fn table(out: &mut String, head: &[&str], rows: &[Vec<(String, bool)>]) {
    out.push_str("<table><thead><tr>");
    for h in head {
        let _ = write!(out, "<th>{}</th>", esc(h));
    }
    out.push_str("</tr></thead><tbody>\n");
    for r in rows {
        out.push_str("<tr>");
        for (v, numeric) in r {
            if *numeric {
                let _ = write!(out, "<td class=\"n\">{v}</td>");
            } else {
                let _ = write!(out, "<td>{v}</td>");
            }
        }
        out.push_str("</tr>\n");
    }
    out.push_str("</tbody></table>\n");
}

fn t(s: impl AsRef<str>) -> (String, bool) {
    (esc(s.as_ref()), false)
}

fn c(s: impl AsRef<str>) -> (String, bool) {
    (format!("<code>{}</code>", esc(s.as_ref())), false)
}

fn n(s: impl AsRef<str>) -> (String, bool) {
    (esc(s.as_ref()), true)
}

/// Escapes `s`, turning `code` spans into <code> elements.
fn ticks(s: &str) -> String {
    let mut o = String::new();
    for (i, part) in s.split('`').enumerate() {
        if i % 2 == 1 {
            let _ = write!(o, "<code>{}</code>", esc(part));
        } else {
            o.push_str(&esc(part));
        }
    }
    o
}

fn headline(out: &mut String, h: &Headline) {
    out.push_str("<h2 id=\"headline\">Headline</h2>\n");
    if !h.answers.is_empty() {
        let _ = writeln!(
            out,
            "<p><b>{}</b> {}</p>",
            esc(super::markdown::ANSWER_TITLE),
            esc(super::markdown::ANSWER_LEAD)
        );
        let rows: Vec<Vec<(String, bool)>> = super::markdown::answer_rows(&h.answers)
            .into_iter()
            .map(|r| {
                r.into_iter()
                    .enumerate()
                    .map(|(i, v)| (ticks(&v), matches!(i, 1 | 3 | 4)))
                    .collect()
            })
            .collect();
        table(out, &super::markdown::ANSWER_HEAD, &rows);
    }
    if !h.largest.is_empty() {
        out.push_str(
            "<p>Largest errors (relative RMSE of one ray's estimate, mean over channels):</p>\n",
        );
        let rows: Vec<Vec<(String, bool)>> = h
            .largest
            .iter()
            .map(|l| {
                vec![
                    c(&l.cell),
                    n(sig(l.rel_rmse, 3)),
                    n(bias_text(l.rel_bias)),
                    n(opt(l.samples_mean)),
                ]
            })
            .collect();
        table(
            out,
            &[
                "cell",
                "relative RMSE",
                "relative bias ± 95% (worst channel)",
                "samples per ray",
            ],
            &rows,
        );
    }
    if h.cells > 0 {
        nonfinite(out, h);
    }
    if let Some(st) = &h.study {
        study(out, st);
    }
    if let Some(c) = &h.canonical {
        canonical(out, c);
    }
    if let Some(d) = &h.defaults {
        defaults(out, d);
    }
}

fn defaults(out: &mut String, d: &super::defaults::Defaults) {
    let _ = writeln!(
        out,
        "<p><b>{}</b></p>",
        ticks(super::markdown::DEFAULTS_LEAD)
    );
    let rows: Vec<Vec<(String, bool)>> = super::markdown::defaults_settings_rows(d)
        .into_iter()
        .map(|r| vec![t(&r[0]), t(&r[1]), t(&r[2])])
        .collect();
    table(out, &["profile", "#version", "documented → actual"], &rows);
    out.push_str("<p><b>What each set of defaults gives:</b></p>\n<ul>\n");
    for o in d
        .outcomes
        .iter()
        .filter(|o| o.group == super::defaults::ALL)
    {
        let _ = writeln!(out, "<li>{}.</li>", esc(&o.sentence()));
    }
    out.push_str("</ul>\n");
    let rows: Vec<Vec<(String, bool)>> = super::markdown::outcome_rows(d)
        .into_iter()
        .map(|r| {
            r.into_iter()
                .enumerate()
                .map(|(i, v)| (esc(&v), i >= 3))
                .collect()
        })
        .collect();
    table(out, &super::markdown::OUTCOME_HEAD, &rows);
}

fn ranked(e: &super::headline::RankedEstimator, cells: usize) -> Vec<(String, bool)> {
    vec![
        c(&e.estimator),
        n(sig(e.score, 3)),
        t(if e.biased_cells == 0 {
            "nowhere".to_string()
        } else {
            format!(
                "{} of {} cells (largest |bias| {}%)",
                e.biased_cells,
                cells,
                sig(100.0 * e.max_rel_bias, 2)
            )
        }),
    ]
}

fn canonical(out: &mut String, rows: &[super::headline::CanonicalBest]) {
    out.push_str(
        "<p>Canonical transmittance study (canonical.csv): per profile and region of its map, the \
         estimator with the lowest median of variance × lookups per estimate, and the one \
         with the lowest (variance + bias²) × lookups; \"biased\" counts the region's cells whose \
         mean is off the truth beyond the Šidák critical z of the profile's map (family α 0.01). \
         Thin: T ≥ 0.5; tight: r in the upper half of the profile's range; regions count bounding \
         cells only, the non-bounding cells are their own region.</p>\n",
    );
    let body: Vec<Vec<(String, bool)>> = rows
        .iter()
        .map(|b| {
            let mut v = vec![
                t(&b.profile),
                t(&b.region),
                t(&b.mode),
                n(b.cells.to_string()),
            ];
            v.extend(ranked(&b.by_variance, b.cells));
            v.extend(ranked(&b.by_mse, b.cells));
            v
        })
        .collect();
    table(
        out,
        &[
            "profile",
            "region",
            "mode",
            "cells",
            "lowest variance × lookups",
            "median",
            "biased in",
            "lowest MSE × lookups",
            "median",
            "biased in",
        ],
        &body,
    );
}

fn study(out: &mut String, s: &super::headline::Study) {
    let _ = writeln!(
        out,
        "<p>Stop-rule isolation study. {}</p>",
        esc(&super::markdown::study_lead(s))
    );
    let rows: Vec<Vec<(String, bool)>> = super::markdown::study_rows(s)
        .into_iter()
        .map(|r| {
            r.into_iter()
                .enumerate()
                .map(|(i, v)| match i {
                    0 => c(v),
                    2..=4 => n(v),
                    _ => t(v),
                })
                .collect()
        })
        .collect();
    table(out, &super::markdown::STUDY_HEAD, &rows);
    if let Some(note) = super::markdown::study_capped_note(s) {
        let _ = writeln!(out, "<p class=\"note\">{}</p>", esc(&note));
    }
}

fn nonfinite(out: &mut String, h: &Headline) {
    let nf = &h.nonfinite;
    if nf.trials == 0 {
        let _ = writeln!(
            out,
            "<p>Non-finite estimates: none in {} trials.</p>",
            nf.of
        );
    } else {
        let _ = writeln!(
            out,
            "<p>Non-finite estimates: {} of {} trials, in {}.</p>",
            nf.trials,
            nf.of,
            super::markdown::plural(nf.cells.len(), "cell")
        );
        let rows: Vec<Vec<(String, bool)>> = nf
            .by_config
            .iter()
            .map(|(cfg, k)| vec![c(cfg), n(k.to_string())])
            .collect();
        table(out, &["configuration", "non-finite trials"], &rows);
        let rows: Vec<Vec<(String, bool)>> = nf
            .cells
            .iter()
            .take(20)
            .map(|(cell, k, of)| vec![c(cell), n(k.to_string()), n(of.to_string())])
            .collect();
        table(out, &["cell", "non-finite trials", "trials"], &rows);
    }
    let _ = writeln!(
        out,
        "<p>{} of {} cells have a relative RMSE above {}; {} rejected or failed.</p>",
        h.large_errors,
        h.cells,
        sig(super::charts::stability::LARGE_ERROR, 2),
        h.rejected
    );
}

fn verdicts(out: &mut String, v: &super::headline::Verdicts) {
    let counts: Vec<String> = v.counts.iter().map(|(k, n)| format!("{n} {k}")).collect();
    let _ = writeln!(
        out,
        "<p>Stability verdicts (stability.csv): {}.</p>",
        esc(&counts.join(", "))
    );
    let _ = writeln!(out, "<p>{}</p>", esc(&super::markdown::stability_answer(v)));
    if !v.defects.is_empty() {
        let rows: Vec<Vec<(String, bool)>> = v
            .defects
            .iter()
            .map(|(cell, issues)| vec![c(cell), t(issues)])
            .collect();
        table(out, &["harness defect", "issues"], &rows);
    }
}

fn comparison(out: &mut String, cmp: &Comparison) {
    out.push_str("<h2 id=\"comparison\">Comparison with baseline</h2>\n");
    out.push_str("<p>From compare.csv (<code>mediabench compare</code>).</p>\n");
    let rows: Vec<Vec<(String, bool)>> = cmp
        .counts
        .iter()
        .map(|(v, k)| vec![t(v), n(k.to_string())])
        .collect();
    table(out, &["verdict", "rows"], &rows);
    for (what, list) in [("Regressed", &cmp.regressed), ("Improved", &cmp.improved)] {
        if list.is_empty() {
            continue;
        }
        let _ = writeln!(out, "<p>{what} ({}):</p>", list.len());
        let rows: Vec<Vec<(String, bool)>> = list
            .iter()
            .map(|r| {
                vec![
                    c(&r.cell),
                    t(&r.metric),
                    n(&r.base),
                    n(&r.cand),
                    n(&r.change),
                    n(&r.p_value),
                    n(&r.p_adjusted),
                ]
            })
            .collect();
        table(
            out,
            &[
                "cell",
                "metric",
                "base",
                "cand",
                "change",
                "p",
                "p adjusted",
            ],
            &rows,
        );
    }
}

/// Flattens the manifest into (key, value) rows.
fn flatten(prefix: &str, v: &serde_json::Value, out: &mut Vec<(String, String)>) {
    match v {
        serde_json::Value::Object(m) => {
            for (k, x) in m {
                let key = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten(&key, x, out);
            }
        }
        serde_json::Value::String(s) => out.push((prefix.to_string(), s.clone())),
        serde_json::Value::Null => out.push((prefix.to_string(), "–".into())),
        serde_json::Value::Number(num) => {
            let x = num.as_f64().unwrap_or(f64::NAN);
            let text = if prefix.ends_with("_unix") {
                utc(x)
            } else if prefix.ends_with("_bytes") {
                format!("{} MiB", sig(x / 1048576.0, 3))
            } else if prefix.starts_with("phases.") || prefix.ends_with("_seconds") {
                if prefix == "phases.report" && x == 0.0 {
                    "(written with this page)".into()
                } else {
                    format!("{} s", sig(x, 3))
                }
            } else {
                num.to_string()
            };
            out.push((prefix.to_string(), text));
        }
        other => out.push((prefix.to_string(), other.to_string())),
    }
}

fn manifest(out: &mut String, r: &Results) {
    out.push_str("<h2 id=\"manifest\">Manifest</h2>\n");
    let mut rows = Vec::new();
    flatten("", &r.manifest, &mut rows);
    let rows: Vec<Vec<(String, bool)>> = rows.into_iter().map(|(k, v)| vec![c(k), t(v)]).collect();
    table(out, &["field", "value"], &rows);
    if !r.references.is_empty() {
        let hows = super::data::unique(r.references.iter().map(|x| x.how.clone()));
        let parts: Vec<String> = hows
            .iter()
            .map(|h| {
                format!(
                    "{} {}",
                    r.references.iter().filter(|x| &x.how == h).count(),
                    h
                )
            })
            .collect();
        let _ = writeln!(
            out,
            "<p>{} references: {}.</p>",
            r.references.len(),
            esc(&parts.join(", "))
        );
    }
}

fn files(out: &mut String, r: &Results) {
    out.push_str("<h2 id=\"files\">Files</h2>\n<ul>\n");
    // Every file of the registry that is here, with what it holds.
    for f in super::outputs::FILES {
        if f.name == layout::REPORT_MD
            || (f.name != layout::REPORT_HTML && r.dir.join(f.name).is_file())
        {
            let what = f.what.split([';', ':']).next().unwrap_or(f.what);
            let _ = writeln!(
                out,
                "<li><a href=\"{}\">{}</a>: {}</li>",
                esc(f.name),
                esc(f.name),
                esc(what)
            );
        }
    }
    out.push_str(
        "</ul>\n<p class=\"note\">Columns: docs/columns.md in the mediabench repository.</p>\n",
    );
}

/// The inline form of a chart's SVG: labelled for assistive technology.
fn inline_svg(ch: &Chart) -> String {
    ch.svg.replacen(
        "<svg ",
        &format!("<svg role=\"img\" aria-label=\"{}\" ", esc(&ch.title)),
        1,
    )
}

/// report.html of `r`, with `charts` inlined and `notes` on the charts
/// not drawn.
pub fn page(r: &Results, h: &Headline, charts: &[Chart], notes: &[String]) -> String {
    let name = r.experiment();
    let mut out =
        String::with_capacity(400_000 + charts.iter().map(|c| c.svg.len()).sum::<usize>());
    let _ = write!(
        out,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>mediabench report: {}</title>\n<style>\n@font-face{{font-family:'Noto Sans Embedded';\
         src:url(data:font/ttf;base64,{}) format('truetype');}}\n{CSS}</style>\n</head>\n<body>\n",
        esc(&name),
        base64(ttf_noto_sans::REGULAR)
    );
    let _ = writeln!(out, "<h1>mediabench report: {}</h1>", esc(&name));
    let _ = writeln!(out, "<p>{}.</p>", esc(&run_line(r)));
    for line in identity_lines(r) {
        let _ = writeln!(
            out,
            "<p class=\"identity\">{}.</p>",
            esc(&line.replace('`', ""))
        );
    }
    out.push_str("<nav><a href=\"#headline\">Headline</a>");
    if h.comparison.is_some() {
        out.push_str("<a href=\"#comparison\">Comparison with baseline</a>");
    }
    out.push_str(
        "<a href=\"#charts\">Charts</a><a href=\"#manifest\">Manifest</a><a href=\"#files\">Files</a></nav>\n",
    );
    headline(&mut out, h);
    if let Some(v) = &h.stability {
        verdicts(&mut out, v);
    }
    let switch = super::switching::switching(r);
    if !switch.is_empty() {
        out.push_str("<h2 id=\"switching\">Would a renderer gain by switching?</h2>\n<ul>\n");
        for g in &switch {
            let _ = writeln!(
                out,
                "<li>{}.</li>",
                esc(&super::switching::sentence(g).replace('`', ""))
            );
        }
        out.push_str("</ul>\n<p>Frontiers and every estimator's ratio: report.md.</p>\n");
    }
    if let Some(cmp) = &h.comparison {
        comparison(&mut out, cmp);
    }
    out.push_str("<h2 id=\"charts\">Charts</h2>\n");
    for ch in charts {
        let _ = write!(
            out,
            "<figure id=\"{}\">\n{}\n<figcaption><b>{}.</b> {} <a href=\"{}.png\">PNG</a> · \
             <a href=\"{}.svg\">SVG</a></figcaption>\n</figure>\n",
            esc(&ch.name),
            inline_svg(ch),
            esc(&ch.title),
            esc(&ch.caption),
            esc(&ch.name),
            esc(&ch.name)
        );
    }
    for note in notes {
        let _ = writeln!(out, "<p class=\"note\">{}</p>", esc(note));
    }
    manifest(&mut out, r);
    files(&mut out, r);
    out.push_str("</body>\n</html>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_and_dates() {
        assert_eq!(base64(b""), "");
        assert_eq!(base64(b"f"), "Zg==");
        assert_eq!(base64(b"fo"), "Zm8=");
        assert_eq!(base64(b"foobar"), "Zm9vYmFy");
        assert_eq!(utc(0.0), "1970-01-01 00:00:00 UTC");
        assert_eq!(utc(951_782_400.0), "2000-02-29 00:00:00 UTC");
        assert_eq!(esc("<a&b>"), "&lt;a&amp;b&gt;");
    }
}
