//! `mediabench show`: a scene, what it needs, its plan under a
//! configuration, and one traced estimate on request.

use super::method_config;
use crate::cli::ShowArgs;
use anyhow::Result;
use mediabench::error::BadInput;
use mediabench::sampling::{Counters, Plan, Seeded, Work, Workspace};
use mediabench::scene::catalogue;
use mediabench::scene::geometry::{Container, Vec3};
use mediabench::scene::needs::Needs;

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
    println!("container    {}", container(&scene.container));
    println!(
        "ray          from {} along {}",
        vec3(&scene.ray.origin),
        vec3(&scene.ray.direction)
    );
    println!("media        {}", scene.media.len());
    println!("lights       {}", scene.lights.len());
    println!("needs        {}", needs(&scene.needs()));
    let c = plan.control();
    println!(
        "profile      {} (#version {})",
        cfg.profile, cfg.pov_version
    );
    println!(
        "settings     method {} intervals {} samples {},{} aa_level {} aa_threshold {} jitter {} ratio {} confidence {} variance {}",
        c.method, c.intervals, c.samples_min, c.samples_max, c.aa_level, plan.aa_threshold(), c.jitter, c.ratio, c.confidence, c.variance
    );
    for w in mediabench::experiment::warnings::of_settings(c) {
        println!("warning      {w}");
    }
    let (does, leaves) = work(&plan.work());
    println!("plan         evaluates {does}");
    println!("leaves out   {leaves}");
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
    if plan.unseen() {
        println!(
            "unseen       POV-Ray's intersection tests do not take the container's entry or exit \
             (min_isect_depth, docs/povray-media.md §2.1): no interior media, no draws"
        );
    }
    println!("intervals    {}", plan.intervals().len());
    for i in plan.intervals() {
        println!(
            "  {:>5} [{:.9}, {:.9}] length {:.9}",
            if i.lit { "lit" } else { "unlit" },
            i.s0,
            i.s1,
            i.ds
        );
    }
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
        println!(
            "estimate     L = {}, T = {}",
            rgb(&e.radiance),
            rgb(&e.transmittance)
        );
        println!("counters     {}", counters(&e.counters));
        let positions: Vec<String> = ws.positions().iter().map(|p| format!("{p:.9}")).collect();
        println!("positions    {}", positions.join(" "));
    }
    Ok(0)
}

fn vec3(v: &Vec3) -> String {
    format!("<{}, {}, {}>", v.x, v.y, v.z)
}

fn rgb(v: &[f64; 3]) -> String {
    format!("({:.9e}, {:.9e}, {:.9e})", v[0], v[1], v[2])
}

fn container(c: &Container) -> String {
    match c {
        Container::Box { min, max } => format!("box from {} to {}", vec3(min), vec3(max)),
        Container::Sphere { center, radius } => {
            format!("sphere at {} radius {radius}", vec3(center))
        }
        Container::Atmosphere { depth: Some(d) } => format!("atmosphere to depth {d}"),
        Container::Atmosphere { depth: None } => {
            "atmosphere to the sky (its depth depends on the POV-Ray version)".into()
        }
    }
}

/// The terms listed, or "nothing".
fn list(items: Vec<&str>) -> String {
    if items.is_empty() {
        "nothing".into()
    } else {
        items.join(", ")
    }
}

fn needs(n: &Needs) -> String {
    let mut terms = Vec::new();
    for (on, name) in [
        (n.emission, "emission"),
        (n.scattering, "scattering"),
        (n.extinction, "extinction"),
        (n.shadow_rays, "shadow rays"),
    ] {
        if on {
            terms.push(name);
        }
    }
    format!(
        "{}; {} media light(s), {} with cone or cylinder tests; {} densities",
        list(terms),
        n.media_lights,
        n.cone_lights,
        if n.plain_densities {
            "plain"
        } else {
            "patterned"
        }
    )
}

/// What the plan evaluates and what it leaves out.
fn work(w: &Work) -> (String, String) {
    let (mut does, mut leaves) = (Vec::new(), Vec::new());
    for (on, name) in [
        (w.emission, "the emission term"),
        (w.light_loop, "the light loop at lit samples"),
        (w.shadow_media, "extinction along shadow rays"),
        (
            w.lit_intervals,
            "lit segments from the spot and cylinder lights",
        ),
    ] {
        if on {
            does.push(name);
        } else {
            leaves.push(name);
        }
    }
    (list(does), list(leaves))
}

fn counters(c: &Counters) -> String {
    format!(
        "{} interval(s), {} sample(s), {} shadow sample(s), {} density evaluation(s), {} light evaluation(s), {} shadow ray(s), {} draw(s), {} stop event(s) ({} at the cap){}{}",
        c.intervals,
        c.samples,
        c.shadow_samples,
        c.density_evals,
        c.light_evals,
        c.shadow_evals,
        c.draws,
        c.stop_events,
        c.capped,
        if c.budget_hit > 0 { ", cut by the sample budget" } else { "" },
        if c.va_nonfinite > 0 {
            format!(", {} non-finite Va", c.va_nonfinite)
        } else {
            String::new()
        }
    )
}
