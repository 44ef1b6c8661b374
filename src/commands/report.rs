//! `mediabench report`: regenerates a results directory's charts,
//! report.html and report.md from its CSV files, without rerunning.

use crate::cli::ReportArgs;
use anyhow::Result;
use mediabench::report::page::{self, ReportError};
use std::time::Instant;

pub fn run(a: ReportArgs) -> Result<u8> {
    let t = Instant::now();
    let w = page::write(&a.dir).map_err(|e| match e {
        ReportError::Input(bad) => anyhow::Error::new(bad),
        other => anyhow::Error::new(other),
    })?;
    mediabench::compare::proposals::write(&a.dir).map_err(|e| match e {
        mediabench::compare::CompareError::Input(msg) => {
            anyhow::Error::new(mediabench::error::BadInput(msg))
        }
        other => anyhow::Error::new(other),
    })?;
    println!(
        "{}: {} charts, {} and {} in {:.2} s",
        a.dir.display(),
        w.charts.len(),
        w.html.display(),
        w.markdown.display(),
        t.elapsed().as_secs_f64()
    );
    Ok(0)
}
