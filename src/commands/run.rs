//! `mediabench run`: the main job.

use crate::cli::RunArgs;
use anyhow::{Context, Result};
use mediabench::compare::Options;
use mediabench::driver::{self, DriverOptions, ReferenceTruths};
use mediabench::error::BadInput;
use mediabench::experiment::oneoff::{self, Shape, Target};
use mediabench::experiment::{self, Experiment, Overrides, Shard};
use std::collections::BTreeMap;
use std::path::PathBuf;

/// The experiments named on the command line, or the embedded default;
/// scenes named on it become one one-off experiment
/// ([`experiment::oneoff`]) shaped by `shape`.
fn experiments(a: &RunArgs, shape: &Shape) -> Result<Vec<Experiment>> {
    if a.experiments.is_empty() {
        if !shape.is_empty() {
            return Err(BadInput(
                "--methods, --set, --switch and --pov-version shape a one-off run: name its scenes (mediabench run SCENE... --set KEY=VALUE)".into(),
            )
            .into());
        }
        return Ok(vec![
            experiment::load_embedded("nightly-quick").expect("embedded")?
        ]);
    }
    let (mut exps, mut scenes) = (Vec::new(), Vec::new());
    for arg in &a.experiments {
        match oneoff::classify(arg)? {
            Target::Experiment(e) => exps.push(*e),
            Target::Scene(s) => scenes.push(*s),
        }
    }
    if scenes.is_empty() {
        if !shape.is_empty() {
            return Err(BadInput(format!(
                "--methods, --set, --switch and --pov-version shape a one-off run's configurations (mediabench run SCENE...); experiment {}'s configurations are in its file",
                exps[0].name
            ))
            .into());
        }
        return Ok(exps);
    }
    if !exps.is_empty() {
        return Err(BadInput(format!(
            "give experiments or scenes, not both: {} is an experiment, {} a scene (a one-off run)",
            exps[0].name, scenes[0].name
        ))
        .into());
    }
    Ok(vec![
        oneoff::experiment(scenes, &a.experiments, shape).map_err(BadInput)?
    ])
}

pub fn run(a: RunArgs) -> Result<u8> {
    let shape = Shape {
        methods: oneoff::parse_methods(&a.methods).map_err(BadInput)?,
        pov_version: a.pov_version.clone(),
        set: a.set.clone(),
        switches: a.switch.clone(),
    };
    let mut exps = experiments(&a, &shape)?;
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
    // The same range as an experiment file's `trials`.
    if let Some(t) = a.trials {
        if !(1..=experiment::MAX_TRIALS as usize).contains(&t) {
            return Err(BadInput(format!(
                "--trials {t} is out of range: an integer from 1 to {} (the limit per cell, as for an experiment's `trials`)",
                experiment::MAX_TRIALS
            ))
            .into());
        }
    }
    let timing_budget = match a.timing_budget {
        Some(b) if !(0.0..=experiment::spec::MAX_TIMING_BUDGET_S).contains(&b) => {
            return Err(BadInput(format!(
                "--timing-budget {b} is out of range: CPU seconds from 0 (no timing) to {}, e.g. 2",
                experiment::spec::MAX_TIMING_BUDGET_S
            ))
            .into())
        }
        b => b,
    };
    let test_spin = a
        .test_spin
        .as_deref()
        .map(experiment::timing::Spin::parse)
        .transpose()
        .map_err(BadInput)?;
    if test_spin.is_some() {
        eprintln!(
            "warning: --test-spin is a test-only slowdown: this run's times are not the code's"
        );
    }
    let gate = match &a.baseline {
        None => None,
        Some(dir) => Some((dir.clone(), gate_options(&a, exps.len(), shard)?)),
    };
    let overrides = Overrides {
        profile,
        seed: a.seed,
        trials: a.trials,
        scenes: a.scenes.clone(),
        tags: a.tags.clone(),
        engine: a.engine.clone(),
        shape,
    };
    for e in &mut exps {
        overrides.apply(e).map_err(|m| {
            if m.starts_with("--scenes:") {
                BadInput(format!(
                    "{m}\n  (--scenes filters an experiment's selection; to run a scene under the default configurations, name it: mediabench run {})",
                    a.scenes.join(" ")
                ))
            } else {
                BadInput(m)
            }
        })?;
    }
    let truths = ReferenceTruths::new(PathBuf::from("results/.cache/references"));
    for e in &exps {
        if (e.study.is_some() || e.canonical.is_some()) && a.engine.is_some() {
            return Err(BadInput(format!(
                "experiment {} is a study: --engine does not apply (an engine renders an experiment's cells)",
                e.name
            ))
            .into());
        }
        if e.study.is_some() && (a.profile.is_some() || a.shard.is_some() || a.raw) {
            return Err(BadInput(format!(
                "experiment {} is a [stoprule] study: --profile, --shard and --raw do not apply (its rules name their profiles)",
                e.name
            ))
            .into());
        }
        if e.canonical.is_some()
            && (a.profile.is_some()
                || a.shard.is_some()
                || a.raw
                || a.trials.is_some()
                || a.baseline.is_some())
        {
            return Err(BadInput(format!(
                "experiment {} is the [canonical] study: --profile, --shard, --raw, --trials and --baseline do not apply",
                e.name
            ))
            .into());
        }
    }
    for e in exps {
        let out = a.out.clone().unwrap_or_else(|| {
            overrides.default_dir(std::path::Path::new("results"), &e.name, shard)
        });
        let name = e.name.clone();
        if let Some((base, _)) = &gate {
            if same_dir(base, &out) {
                return Err(BadInput(format!(
                    "--baseline {} is the output directory: the run would replace the baseline; give another --out",
                    base.display()
                ))
                .into());
            }
        }
        let opts = DriverOptions {
            threads,
            out: out.clone(),
            raw: a.raw,
            progress: true,
            shard,
            overrides: overrides.to_map(),
            run_options: run_options(&a),
            timing_budget,
            test_spin: test_spin.clone(),
        };
        let o = if e.canonical.is_some() {
            driver::run_canonical(e, &opts)
        } else if e.study.is_some() {
            driver::run_study(e, &opts)
        } else {
            driver::run(e, &truths, &opts)
        }
        .with_context(|| format!("experiment {name}"))?;
        println!(
            "{name}: {} cells ({} rejected) in {:.2} s on {threads} thread{} -> {}",
            o.rows,
            o.rejected,
            o.manifest.wall_seconds,
            if threads == 1 { "" } else { "s" },
            o.dir.display()
        );
        print!(
            "{}",
            mediabench::report::recap::text(&name, &o.headline, &o.dir)
        );
        if let Some((base, opts)) = &gate {
            return super::compare::gate(base, &o.dir, opts);
        }
    }
    Ok(0)
}

/// The options given on the command line that are not overrides of the
/// experiment, flag → value, for the manifest.
fn run_options(a: &RunArgs) -> BTreeMap<String, String> {
    let mut m = BTreeMap::new();
    let mut put = |k: &str, v: Option<String>| {
        if let Some(v) = v {
            m.insert(format!("--{k}"), v);
        }
    };
    put("threads", a.threads.map(|t| t.to_string()));
    put("raw", a.raw.then(|| "true".to_string()));
    put("shard", a.shard.clone());
    put("out", a.out.as_ref().map(|p| p.display().to_string()));
    put(
        "baseline",
        a.baseline.as_ref().map(|p| p.display().to_string()),
    );
    put("alpha", a.alpha.map(|x| x.to_string()));
    put("noise", a.noise.map(|x| x.to_string()));
    put("time-noise", a.time_noise.map(|x| x.to_string()));
    put("error-floor", a.error_floor.map(|x| x.to_string()));
    put("no-time", a.no_time.then(|| "true".to_string()));
    put(
        "across-profiles",
        a.across_profiles.then(|| "true".to_string()),
    );
    put("timing-budget", a.timing_budget.map(|x| x.to_string()));
    put("test-spin", a.test_spin.clone());
    m
}

/// True when `a` and `b` name the same directory.
fn same_dir(a: &std::path::Path, b: &std::path::Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(x), Ok(y)) => x == y,
        _ => a == b,
    }
}

/// The comparison `--baseline` asks for, checked before the run so that a
/// mistyped directory does not cost a whole run.
fn gate_options(a: &RunArgs, experiments: usize, shard: Option<Shard>) -> Result<Options> {
    let dir = a.baseline.as_deref().expect("called with --baseline");
    if experiments > 1 {
        return Err(BadInput("--baseline takes one experiment".into()).into());
    }
    if shard.is_some() {
        return Err(BadInput(
            "--baseline compares whole runs: run the shards, `mediabench merge` them, then `mediabench compare`".into(),
        )
        .into());
    }
    let summary = dir.join(mediabench::compare::load::SUMMARY);
    if !summary.is_file() {
        return Err(BadInput(format!(
            "--baseline {}: not a results directory (no {})",
            dir.display(),
            summary.display()
        ))
        .into());
    }
    let defaults = Options::default();
    let noise = a.noise.unwrap_or(defaults.noise);
    let opts = Options {
        alpha: a.alpha.unwrap_or(defaults.alpha),
        noise,
        time_noise: a.time_noise.unwrap_or(defaults.time_noise),
        error_floor: a.error_floor.unwrap_or(defaults.error_floor),
        time: !a.no_time,
        across_profiles: a.across_profiles,
    };
    opts.check().map_err(BadInput)?;
    Ok(opts)
}
