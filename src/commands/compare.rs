//! `mediabench compare`: the candidate against the baseline, as a table
//! and a gate. Exit 1 only from the verdict; load failures are bad input
//! (2) or runtime failures (3).

use crate::cli::CompareArgs;
use anyhow::{Context, Result};
use mediabench::compare::{self, CompareError, Options};
use mediabench::error::BadInput;
use std::io::Write;
use std::path::Path;

pub fn run(a: CompareArgs) -> Result<u8> {
    gate(
        &a.base,
        &a.cand,
        &Options {
            alpha: a.alpha,
            noise: a.noise,
            time_noise: a.time_noise.unwrap_or(Options::default().time_noise),
            error_floor: a.error_floor,
            time: !a.no_time,
            across_profiles: a.across_profiles,
        },
    )
}

/// Compares `cand` with `base`, writes compare.csv and compare.md into
/// `cand`, prints the markdown; 1 when anything regressed, else 0.
pub fn gate(base: &Path, cand: &Path, opts: &Options) -> Result<u8> {
    let c = compare::compare(base, cand, opts).map_err(|e| match e {
        CompareError::Input(msg) => anyhow::Error::new(BadInput(msg)),
        other => anyhow::Error::new(other),
    })?;
    compare::output::write(&c, cand)
        .with_context(|| format!("cannot write the comparison into {}", cand.display()))?;
    print!("{}", compare::output::markdown(&c));
    // The candidate's report again, now with its comparison section. The
    // gate's verdict stands whatever happens here.
    if let Err(e) = mediabench::report::page::write(cand) {
        let _ = writeln!(
            std::io::stderr(),
            "warning: {}: report not refreshed with the comparison: {e}",
            cand.display()
        );
    }
    Ok(if c.regressed() { 1 } else { 0 })
}
