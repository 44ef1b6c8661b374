//! `mediabench run`.

use crate::cli::RunArgs;
use anyhow::Result;

pub fn run(a: RunArgs) -> Result<u8> {
    let _ = a;
    anyhow::bail!("run is not available in this build")
}
