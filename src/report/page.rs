//! The report of one results directory: charts (NAME.svg and NAME.png
//! beside the CSVs), report.html and report.md, regenerated from the
//! directory's files alone. `mediabench run` calls [`write()`] on its staging directory
//! before the swap; `mediabench report DIR` calls it on an existing one.

use super::charts::{self, DrawError};
use super::data::{self, Results};
use super::layout;
use super::{headline, html, markdown};
use crate::error::BadInput;
use crate::fsutil::write_atomic;
use std::path::{Path, PathBuf};

/// How many of the largest errors report.html lists.
const LARGEST: usize = 10;

/// Why a report could not be written.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// A missing or garbled input file (exit 2).
    #[error("{0}")]
    Input(#[source] BadInput),
    /// A file could not be written.
    #[error("cannot write {path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A chart could not be drawn.
    #[error(transparent)]
    Draw(#[from] DrawError),
}

/// What a report wrote.
#[derive(Clone, Debug)]
pub struct Written {
    /// The chart names (each written as NAME.svg and NAME.png).
    pub charts: Vec<String>,
    /// report.html.
    pub html: PathBuf,
    /// report.md.
    pub markdown: PathBuf,
    /// The headline figures both pages show (and the run's summary on
    /// stdout, [`super::recap`]).
    pub headline: headline::Headline,
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> ReportError + '_ {
    move |source| ReportError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Notes on the charts that the data does not support.
fn notes(r: &Results, drawn: &[String]) -> Vec<String> {
    let has = |p: &str| drawn.iter().any(|n| n.starts_with(p));
    let mut v = Vec::new();
    if r.cells.is_empty() {
        // An isolation study: only its calibration chart applies.
        return v;
    }
    if !has("error-vs-samples") {
        v.push(
            "No error-against-samples curves: the experiment has no sweeps \
             (experiments/error-vs-time.toml has); error against run time is drawn as points."
                .to_string(),
        );
    }
    if !has("samples") {
        v.push("No samples-spent chart: no configuration adapts its sample count.".into());
    }
    if r.coverage.is_none() {
        v.push("No coverage calibration chart: this directory has no coverage.csv.".into());
    }
    v
}

/// Renders the charts and pages of `r` without writing anything.
pub fn render(r: &Results) -> Result<(Vec<charts::Chart>, String, String), DrawError> {
    let h = headline::headline(r, LARGEST);
    render_with(r, &h, &|| {})
}

/// [`render`] with the headline already made, calling `tick` after each
/// chart kind.
fn render_with(
    r: &Results,
    h: &headline::Headline,
    tick: &dyn Fn(),
) -> Result<(Vec<charts::Chart>, String, String), DrawError> {
    let charts = charts::all_with(r, tick)?;
    let names: Vec<String> = charts.iter().map(|c| c.name.clone()).collect();
    let page = html::page(r, h, &charts, &notes(r, &names));
    let md = markdown::markdown(r, h);
    Ok((charts, page, md))
}

/// Reads the results directory `dir` and writes its charts, report.html
/// and report.md into it, each file atomically, then removes the chart
/// files of an earlier report that this one no longer draws.
pub fn write(dir: &Path) -> Result<Written, ReportError> {
    // Steps: the load, each chart kind, the pages, the files.
    let bar = crate::progress::bar("report", charts::KINDS + 3, "steps");
    let r = data::load(dir).map_err(ReportError::Input)?;
    bar.inc(1);
    let h = headline::headline(&r, LARGEST);
    let (charts, page, md) = render_with(&r, &h, &|| bar.inc(1))?;
    bar.inc(1);
    let mut names = std::collections::HashSet::new();
    for ch in &charts {
        for (ext, bytes) in [("svg", ch.svg.as_bytes()), ("png", ch.png.as_slice())] {
            let file = format!("{}.{ext}", ch.name);
            let p = dir.join(&file);
            write_atomic(&p, bytes).map_err(io(&p))?;
            names.insert(file);
        }
    }
    if let Ok(entries) = std::fs::read_dir(dir) {
        for e in entries.flatten() {
            let file = e.file_name().to_string_lossy().into_owned();
            if charts::is_chart_file(&file) && !names.contains(&file) {
                let p = e.path();
                std::fs::remove_file(&p).map_err(io(&p))?;
            }
        }
    }
    let html_path = dir.join(layout::REPORT_HTML);
    write_atomic(&html_path, page.as_bytes()).map_err(io(&html_path))?;
    let md_path = dir.join(layout::REPORT_MD);
    write_atomic(&md_path, md.as_bytes()).map_err(io(&md_path))?;
    bar.finish_and_clear();
    Ok(Written {
        charts: charts.into_iter().map(|c| c.name).collect(),
        html: html_path,
        markdown: md_path,
        headline: h,
    })
}
