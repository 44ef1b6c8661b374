//! `mediabench show`: a scene, what it needs, its plan under a
//! configuration, and one traced estimate on request.

use super::method_config;
use crate::cli::ShowArgs;
use anyhow::Result;
use mediabench::error::BadInput;
use mediabench::sampling::{Plan, Seeded, Workspace};
use mediabench::scene::catalogue;

pub fn run(a: ShowArgs) -> Result<u8> {
    let scene = catalogue::resolve(&a.scene)?;
    let cfg = method_config(&a.method)?;
    let plan = Plan::new(&scene, &cfg).map_err(|e| BadInput(format!("{}: {e}", scene.name)))?;
    println!("scene        {}", scene.name);
    println!("description  {}", scene.description);
    println!("tags         {}", scene.tags.join(", "));
    if let Some(text) = catalogue::source_text(&a.scene) {
        println!("definition   ({})", text.0);
        for line in text
            .1
            .lines()
            .filter(|l| !l.trim().is_empty() && !l.trim_start().starts_with('#'))
        {
            println!("    {line}");
        }
    }
    println!("container    {:?}", scene.container);
    println!("media        {}", scene.media.len());
    println!("lights       {}", scene.lights.len());
    println!("needs        {:?}", scene.needs());
    let c = plan.control();
    println!(
        "profile      {} (#version {})",
        cfg.profile, cfg.pov_version
    );
    println!(
        "settings     method {} intervals {} samples {},{} aa_level {} aa_threshold {} jitter {} ratio {} confidence {} variance {}",
        c.method, c.intervals, c.samples_min, c.samples_max, c.aa_level, plan.aa_threshold(), c.jitter, c.ratio, c.confidence, c.variance
    );
    println!("work         {:?}", plan.work());
    println!("depth        {}", plan.depth());
    println!(
        "segments     {} ({} cone tests)",
        plan.layout().segments.len(),
        plan.layout().cone_tests
    );
    for s in &plan.layout().segments {
        println!(
            "  {:>5} [{:.9}, {:.9}]",
            if s.lit { "lit" } else { "unlit" },
            s.s0,
            s.s1
        );
    }
    println!("intervals    {}", plan.intervals().len());
    let sw = plan.switches();
    let physics = mediabench::reference::Physics::from_switches(sw);
    match mediabench::reference::describe(
        &scene,
        &physics,
        &mediabench::reference::Settings::default(),
        None,
    ) {
        Ok(r) => println!("reference    {r}"),
        Err(e) => println!("reference    unavailable: {e}"),
    }
    if a.trace {
        let mut ws = Workspace::new();
        ws.record_positions(true);
        let e = plan.estimate(Seeded::new(1), &mut ws);
        println!("estimate     {:?}", e.radiance);
        println!("counters     {:?}", e.counters);
        println!("positions    {:?}", ws.positions());
    }
    Ok(0)
}
