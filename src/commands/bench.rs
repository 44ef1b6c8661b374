//! `mediabench bench`: the overhead ratio of each method against the bare
//! cost of its density and source evaluations (docs/performance.md).

use anyhow::Result;
use mediabench::bench::{flat, overhead, transmittance_overheads as overheads_t, Case};
use mediabench::sampling::{MethodConfig, Plan, ProfileId};
use mediabench::scene::catalogue;

/// The four representative scenes and whether the ratio has a target there.
const SCENES: &[(&str, &str, bool)] = &[
    ("absemit", "constant", false),
    ("grad", "gradient", true),
    ("spot1soft", "one soft spot", true),
    ("spot8", "eight spots", true),
];

/// A benchmark configuration: label, method, extra keywords.
type BenchConfig = (
    &'static str,
    &'static str,
    &'static [(&'static str, &'static str)],
);

/// pov-3.8 defaults and two heavier settings per method.
const CONFIGS: &[BenchConfig] = &[
    ("m1 default", "1", &[]),
    ("m1 i4 s40", "1", &[("intervals", "4"), ("samples", "40")]),
    (
        "m1 s2,64",
        "1",
        &[("samples", "2,64"), ("variance", "1e-6")],
    ),
    ("m2 default", "2", &[]),
    ("m2 i4 s40", "2", &[("intervals", "4"), ("samples", "40")]),
    (
        "m2 s2,64",
        "2",
        &[("samples", "2,64"), ("variance", "1e-6")],
    ),
    ("m3 default", "3", &[]),
    ("m3 s20 aa5", "3", &[("samples", "20"), ("aa_level", "5")]),
    (
        "m3 aa6 t.01",
        "3",
        &[("aa_level", "6"), ("aa_threshold", "0.01")],
    ),
];

pub fn run(blocks: usize, per_block: usize) -> Result<u8> {
    println!(
        "{:<10} {:<14} {:>9} {:>10} {:>10} {:>7} {:>7}  target",
        "scene", "config", "samples", "method ns", "bare ns", "ratio", "target"
    );
    for &(name, kind, targeted) in SCENES {
        let scene = catalogue::get(name).expect("catalogue scene")?;
        for &(label, method, sets) in CONFIGS {
            let mut cfg = MethodConfig::new(ProfileId::Pov38);
            cfg.settings.set("method", method)?;
            for (k, v) in sets {
                cfg.settings.set(k, v)?;
            }
            let plan = Plan::new(&scene, &cfg)?;
            let o = overhead(&plan, blocks, per_block);
            let target = if !targeted {
                None
            } else if method == "3" {
                Some(1.3)
            } else {
                Some(1.15)
            };
            let verdict = match target {
                None => format!("none ({kind})"),
                Some(t) if o.ratio <= t => "met".to_string(),
                Some(_) => "NOT met".to_string(),
            };
            println!(
                "{:<10} {:<14} {:>9.1} {:>10.1} {:>10.1} {:>7.3} {:>7}  {}",
                name,
                label,
                o.samples,
                o.method_ns,
                o.bare_ns,
                o.ratio,
                target.map_or("-".into(), |t| format!("{t}")),
                verdict
            );
        }
    }
    transmittance(blocks, per_block);
    Ok(0)
}

/// The canonical cells the transmittance overheads are measured on:
/// (profile, T, r).
const CELLS: &[(&str, f64, f64)] = &[
    ("const", 0.5, 0.065),
    ("gauss", 0.5, 0.065),
    ("scos", 0.1, 0.05),
];

/// Each transmittance estimator's time per estimate against the bare loop
/// of its own lookups (at its own positions), draws, logarithms and
/// exponentials (target 1.15), with the quartiles of the per-round ratios;
/// against the bare loop that walks the segment in order; and, where the
/// estimator has a flat loop (`bench::flat`), that loop's time and the
/// ratio split at it: estimate/flat (the harness) and flat/bare (the
/// estimator's own arithmetic) (docs/performance.md). Every cell and estimator is
/// measured in one rotation of `rounds` rounds
/// (`bench::transmittance_overheads`).
fn transmittance(rounds: usize, per_block: usize) {
    use mediabench::canonical::Profile;
    use mediabench::transmittance::{Estimator, Piece, Problem, REGISTRY};
    let setups: Vec<_> = CELLS
        .iter()
        .map(|&(name, t, r)| {
            let profile: Profile = name.parse().expect("profile");
            let s = profile.at(-f64::ln(t));
            let maj = Piece::constant(0.0, 1.0, s.majorant(r));
            let min = Piece::constant(0.0, 1.0, s.min());
            (format!("{name} {t} {r}"), s, maj, min)
        })
        .collect();
    let sigmas: Vec<_> = setups
        .iter()
        .map(|x| {
            let s = x.1;
            move |t: f64| s.mu(t)
        })
        .collect();
    let problems: Vec<Problem> = setups
        .iter()
        .zip(&sigmas)
        .map(|(x, sigma)| Problem {
            a: 0.0,
            b: 1.0,
            sigma,
            majorant: &x.2,
            minorant: &x.3,
        })
        .collect();
    let ests: Vec<Box<dyn Estimator>> = REGISTRY.iter().map(|e| (e.make)()).collect();
    let cases: Vec<Case> = problems
        .iter()
        .flat_map(|p| {
            ests.iter().zip(REGISTRY).map(move |(e, row)| Case {
                est: e.as_ref(),
                problem: p,
                flights: row.flights,
                flat: flat::flat(row.name).filter(|_| flat::applies(p)),
            })
        })
        .collect();
    let measured = overheads_t(&cases, rounds, per_block);
    println!(
        "\n{:<16} {:<26} {:>8} {:>9} {:>9} {:>7} {:>13} {:>7}  {:<8} {:>9} {:>7} {:>9} {:>8} {:>6}",
        "cell",
        "estimator",
        "lookups",
        "est. ns",
        "bare ns",
        "ratio",
        "quartiles",
        "target",
        "",
        "walk ns",
        "ratio",
        "flat ns",
        "harness",
        "arith."
    );
    for (i, o) in measured.iter().enumerate() {
        let (cell, e) = (&setups[i / ests.len()].0, &REGISTRY[i % ests.len()]);
        let split = |f: fn(&mediabench::bench::FlatSplit) -> f64, digits: usize| {
            o.flat
                .as_ref()
                .map_or("-".to_string(), |x| format!("{:.*}", digits, f(x)))
        };
        println!(
            "{:<16} {:<26} {:>8.1} {:>9.1} {:>9.1} {:>7.3} {:>6.3}-{:<6.3} {:>7}  {:<8} {:>9.1} {:>7.3} {:>9} {:>8} {:>6}",
            cell,
            e.name,
            o.lookups,
            o.est_ns,
            o.bare_ns,
            o.ratio,
            o.quartiles.0,
            o.quartiles.1,
            "1.15",
            if o.ratio <= 1.15 { "met" } else { "NOT met" },
            o.walk_ns,
            o.walk_ratio,
            split(|x| x.flat_ns, 1),
            split(|x| x.harness, 3),
            split(|x| x.arithmetic, 3)
        );
    }
}
