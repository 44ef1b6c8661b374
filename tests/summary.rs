//! A run ends with a short summary on stdout (per scene group the least
//! error for the time spent, the largest errors, rejected and non-finite
//! counts, where the report is), computed from the files the run wrote;
//! progress bars go to stderr, and only on a terminal, so a log or a pipe
//! gets plain lines.

mod common;
use common::mediabench_ok as ok;
use std::collections::BTreeSet;
use std::path::Path;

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

fn column(t: &(Vec<String>, Vec<Vec<String>>), name: &str) -> Vec<String> {
    let i = t.0.iter().position(|c| c == name).unwrap();
    t.1.iter().map(|r| r[i].clone()).collect()
}

/// No carriage return, escape or other control character but newlines.
fn assert_plain(what: &str, text: &str) {
    if let Some(c) = text.chars().find(|&c| c.is_control() && c != '\n') {
        panic!("{what} has control character {c:?}:\n{text}");
    }
}

#[test]
fn off_a_terminal_the_run_prints_plain_summary_lines_from_its_files() {
    let d = common::scratch("summary", "plain");
    let o = ok(
        &["run", "absemit", "spot8", "fogspot", "--trials", "32"],
        &d,
    );
    let (out, err) = (
        String::from_utf8(o.stdout).unwrap(),
        String::from_utf8(o.stderr).unwrap(),
    );
    // No bar and no control characters, on either stream.
    assert_plain("stdout", &out);
    assert_plain("stderr", &err);
    assert!(!err.contains("ETA") && !err.contains("trials ["), "{err}");

    let rel = "results/oneoff-absemit,spot8,fogspot+trials=32";
    let dir = d.join(rel);
    let s = summary(&dir);
    // The counts line, from summary.csv.
    let status = column(&s, "status");
    let rejected = status.iter().filter(|x| *x != "ok").count();
    let nonfinite: u64 = column(&s, "nonfinite")
        .iter()
        .map(|x| x.parse::<u64>().unwrap_or(0))
        .sum();
    let trials: u64 = column(&s, "trials")
        .iter()
        .map(|x| x.parse::<u64>().unwrap_or(0))
        .sum();
    let counts = format!(
        "{} cells, {rejected} rejected, {nonfinite} of {trials} estimates non-finite",
        s.1.len()
    );
    assert!(out.contains(&counts), "no `{counts}` in:\n{out}");

    // One line per scene group, naming a configuration that ran in it.
    let groups: BTreeSet<String> = column(&s, "group").into_iter().collect();
    assert!(groups.len() >= 2, "{groups:?}");
    let lines: Vec<&str> = out.lines().collect();
    let start = lines
        .iter()
        .position(|l| l.starts_with("Least error for the time spent"))
        .unwrap_or_else(|| panic!("no per-group block in:\n{out}"));
    let configs: BTreeSet<String> = column(&s, "config").into_iter().collect();
    for g in &groups {
        let line = lines[start + 1..]
            .iter()
            .take_while(|l| l.starts_with("  "))
            .find(|l| l.split_whitespace().next() == Some(g.as_str()))
            .unwrap_or_else(|| panic!("no line for group {g} in:\n{out}"));
        if line.contains("every configuration is exact") {
            continue;
        }
        let named = line.split_whitespace().nth(3).unwrap();
        assert!(configs.contains(named), "{line}: `{named}` did not run");
    }

    // The largest error first: summary.csv's largest rel_rmse.
    let rmse = column(&s, "rel_rmse");
    let cells = column(&s, "cell");
    let (worst, _) = cells
        .iter()
        .zip(&rmse)
        .filter_map(|(c, e)| Some((c, e.parse::<f64>().ok()?)))
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap();
    let i = lines.iter().position(|l| *l == "Largest errors:").unwrap();
    assert!(
        lines[i + 1].trim_start().starts_with(worst.as_str()),
        "largest is {worst}:\n{out}"
    );

    // Where the report is, and it is there.
    let report = format!("Report: {rel}/report.html");
    assert!(out.contains(&report), "no `{report}` in:\n{out}");
    assert!(dir.join("report.html").is_file());
}

#[test]
fn rejected_cells_are_counted_in_the_summary() {
    // Under doc-3.6 one interval is too few for spot8's 17 segments:
    // POV-Ray's documented error rejects every cell.
    let d = common::scratch("summary", "rejected");
    let o = ok(
        &[
            "run",
            "spot8",
            "--profile",
            "doc-3.6",
            "--set",
            "intervals=1",
            "--methods",
            "1",
            "--trials",
            "8",
        ],
        &d,
    );
    let out = String::from_utf8(o.stdout).unwrap();
    let dir = d.join("results/oneoff-spot8+profile=doc-3.6+trials=8+methods=1+set=intervals=1");
    let s = summary(&dir);
    let rejected = column(&s, "status")
        .iter()
        .filter(|x| *x == "rejected")
        .count();
    assert!(rejected > 0);
    assert!(
        out.contains(&format!("{} cells, {rejected} rejected", s.1.len())),
        "{out}"
    );
}

/// No catalogue scene gives non-finite estimates (stiff and extreme cases
/// stay finite), so the runs above count 0 of them and cannot tell a
/// summary that counts them from one that prints 0. Here a run's
/// summary.csv says one cell had 3 non-finite estimates, and the summary
/// made from the files must count them and name the cell.
#[test]
fn non_finite_estimates_are_counted_in_the_summary() {
    use mediabench::report::{data, headline, recap};
    let d = common::scratch("summary", "nonfinite");
    ok(
        &[
            "run",
            "absemit",
            "--methods",
            "1",
            "--trials",
            "8",
            "--timing-budget",
            "0",
            "--out",
            "r",
        ],
        &d,
    );
    let dir = d.join("r");
    let (h, mut rows) = summary(&dir);
    let (cell, nf) = (
        h.iter().position(|c| c == "cell").unwrap(),
        h.iter().position(|c| c == "nonfinite").unwrap(),
    );
    assert!(rows.iter().all(|r| r[nf] == "0"));
    rows[1][nf] = "3".into();
    let mut w = csv::Writer::from_path(dir.join("summary.csv")).unwrap();
    w.write_record(&h).unwrap();
    for r in &rows {
        w.write_record(r).unwrap();
    }
    w.flush().unwrap();
    drop(w);
    let r = data::load(&dir).unwrap();
    let out = recap::text("x", &headline::headline(&r, recap::LARGEST), &dir);
    let counts = format!(
        "{} cells, 0 rejected, 3 of {} estimates non-finite",
        rows.len(),
        8 * rows.len()
    );
    assert!(out.contains(&counts), "no `{counts}` in:\n{out}");
    let named = format!("Non-finite estimates in 1 cells: {} (3/8)", rows[1][cell]);
    assert!(out.contains(&named), "no `{named}` in:\n{out}");
}

#[test]
fn on_a_terminal_every_phase_shows_a_bar_with_rate_and_eta() {
    // `script` runs the command on a pseudo-terminal (util-linux).
    let script = std::process::Command::new("script")
        .arg("--version")
        .output();
    if !script.is_ok_and(|o| o.status.success()) {
        let _ = std::io::Write::write_all(
            &mut std::io::stderr(),
            b"skipped: no `script` to give the run a terminal\n",
        );
        return;
    }
    let d = common::scratch("summary", "tty");
    let on_tty = |args: &str| -> String {
        let cmd = format!("{} {args}", env!("CARGO_BIN_EXE_mediabench"));
        let o = std::process::Command::new("script")
            .args(["-qefc", &cmd, "/dev/null"])
            .current_dir(&d)
            .output()
            .unwrap();
        assert!(o.status.success(), "{args}");
        String::from_utf8_lossy(&o.stdout).into_owned()
    };
    let text = on_tty("run absemit --trials 2000 --threads 1");
    for phase in ["references [", "trials [", "report ["] {
        assert!(text.contains(phase), "no `{phase}` bar in:\n{text}");
    }
    assert!(
        text.contains("trials  ") && text.contains("/s  ETA"),
        "{text}"
    );
    // The summary still follows.
    assert!(text.contains("Report: results/oneoff-absemit+trials=2000/report.html"));
    // The isolation study and merge have theirs.
    let text = on_tty("run stoprule --trials 50 --out study");
    assert!(text.contains("study [") && text.contains("ETA"), "{text}");
    for i in 1..=2 {
        ok(
            &[
                "run",
                "absemit",
                "--trials",
                "64",
                "--shard",
                &format!("{i}/2"),
                "--out",
                &format!("s{i}"),
            ],
            &d,
        );
    }
    let text = on_tty("merge s1 s2 --out merged");
    assert!(text.contains("merge [") && text.contains("ETA"), "{text}");
}
