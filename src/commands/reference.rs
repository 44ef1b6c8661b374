//! `mediabench reference`: exact values of scenes.

use crate::cli::ReferenceArgs;
use anyhow::Result;
use mediabench::error::BadInput;

pub fn run(a: ReferenceArgs) -> Result<u8> {
    let _ = a;
    Err(BadInput("the reference command is not available in this build".into()).into())
}
