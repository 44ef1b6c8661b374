//! `mediabench run`: the main job.

use crate::cli::RunArgs;
use anyhow::{Context, Result};
use mediabench::driver::{self, DriverOptions, ReferenceTruths};
use mediabench::error::BadInput;
use mediabench::experiment::{self, Experiment, Shard};
use std::path::PathBuf;

/// The experiments named on the command line, or the embedded default.
fn experiments(a: &RunArgs) -> Result<Vec<Experiment>> {
    if a.experiments.is_empty() {
        return Ok(vec![
            experiment::load_embedded("nightly-quick").expect("embedded")?
        ]);
    }
    a.experiments
        .iter()
        .map(|p| Ok(experiment::resolve(&p.to_string_lossy())?))
        .collect()
}

pub fn run(a: RunArgs) -> Result<u8> {
    let mut exps = experiments(&a)?;
    if a.out.is_some() && exps.len() > 1 {
        return Err(
            BadInput("--out takes one experiment; give one experiment or no --out".into()).into(),
        );
    }
    let threads = match a.threads {
        Some(0) => return Err(BadInput("--threads must be at least 1".into()).into()),
        Some(n) => n,
        None => driver::default_threads(),
    };
    let shard: Option<Shard> = a
        .shard
        .as_deref()
        .map(str::parse)
        .transpose()
        .map_err(BadInput)?;
    let profile = a
        .profile
        .as_deref()
        .map(str::parse)
        .transpose()
        .map_err(BadInput)?;
    if let Some(0) = a.trials {
        return Err(BadInput("--trials must be at least 1".into()).into());
    }
    for e in &mut exps {
        if let Some(s) = a.seed {
            e.seed = s;
        }
        if let Some(t) = a.trials {
            e.trials = t;
        }
        if let Some(p) = profile {
            e.substitute_profile(p);
        }
        e.filter_scenes(&a.scenes, &a.tags).map_err(BadInput)?;
    }
    let truths = ReferenceTruths::new(PathBuf::from("results/.cache/references"));
    for e in &exps {
        if e.study.is_some() && (a.profile.is_some() || a.shard.is_some() || a.raw) {
            return Err(BadInput(format!(
                "experiment {} is a [stoprule] study: --profile, --shard and --raw do not apply (its rules name their profiles)",
                e.name
            ))
            .into());
        }
    }
    for e in exps {
        let out = a
            .out
            .clone()
            .unwrap_or_else(|| PathBuf::from("results").join(&e.name));
        let name = e.name.clone();
        let opts = DriverOptions {
            threads,
            out: out.clone(),
            raw: a.raw,
            progress: true,
            shard,
        };
        let o = if e.study.is_some() {
            driver::run_study(e, &opts)
        } else {
            driver::run(e, &truths, &opts)
        }
        .with_context(|| format!("experiment {name}"))?;
        println!(
            "{name}: {} cells ({} rejected) in {:.2} s on {threads} threads -> {}",
            o.rows,
            o.rejected,
            o.manifest.wall_seconds,
            o.dir.display()
        );
    }
    Ok(0)
}
