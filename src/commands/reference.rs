//! `mediabench reference`: exact values of scenes, with error bounds, how
//! they were computed and the time taken.

use crate::cli::ReferenceArgs;
use anyhow::Result;
use mediabench::error::BadInput;
use mediabench::reference::{describe, format_table, Physics, Settings};
use mediabench::sampling::ProfileId;
use mediabench::scene::catalogue;

pub fn run(a: ReferenceArgs) -> Result<u8> {
    let profile: ProfileId = a.profile.parse().map_err(BadInput)?;
    let scenes = if a.scenes.is_empty() {
        catalogue::all()?
    } else {
        a.scenes
            .iter()
            .map(|s| catalogue::resolve(s))
            .collect::<Result<Vec<_>, _>>()?
    };
    let physics = Physics::of(profile);
    let mut reports = Vec::new();
    for s in &scenes {
        reports.push(
            describe(s, &physics, &Settings::default(), None)
                .map_err(|e| anyhow::anyhow!("{}: {e}", s.name))?,
        );
    }
    println!("physics: {}", physics.describe());
    print!("{}", format_table(&reports));
    Ok(0)
}
