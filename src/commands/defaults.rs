//! `mediabench defaults`: the effective sampling defaults next to what the
//! POV-Ray 3.6 documentation says.

use crate::cli::DefaultsArgs;
use anyhow::Result;
use mediabench::error::BadInput;
use mediabench::sampling::defaults_table;

pub fn run(a: DefaultsArgs) -> Result<u8> {
    let profile = a.profile.parse().map_err(BadInput)?;
    let version = a.pov_version.parse().map_err(BadInput)?;
    print!("{}", defaults_table(profile, version));
    Ok(0)
}
