//! ns per ray of methods 1, 2 and 3 at the pov-3.8 defaults and at two
//! heavier settings, on four representative scenes; the bare cost of the
//! same density and source evaluations (`Plan::bare`); and the runner's
//! overhead per trial (docs/performance.md). `mediabench bench` prints the overhead
//! ratios from the same measurements.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use mediabench::experiment::runner::{self, CellInputs, RunOptions, TrialRow, TrialSink};
use mediabench::experiment::{CellPlan, Experiment, RunPlan};
use mediabench::sampling::{MethodConfig, Plan, ProfileId, Seeded, Workspace};
use mediabench::scene::catalogue;
use std::hint::black_box;
use std::time::Duration;

const SCENES: &[&str] = &["absemit", "grad", "spot1soft", "spot8"];

type Setting = (
    &'static str,
    &'static str,
    &'static [(&'static str, &'static str)],
);

const SETTINGS: &[Setting] = &[
    ("m1", "1", &[]),
    ("m1-i4-s40", "1", &[("intervals", "4"), ("samples", "40")]),
    (
        "m1-s2,64",
        "1",
        &[("samples", "2,64"), ("variance", "1e-6")],
    ),
    ("m2", "2", &[]),
    ("m2-i4-s40", "2", &[("intervals", "4"), ("samples", "40")]),
    (
        "m2-s2,64",
        "2",
        &[("samples", "2,64"), ("variance", "1e-6")],
    ),
    ("m3", "3", &[]),
    ("m3-s20-aa5", "3", &[("samples", "20"), ("aa_level", "5")]),
    (
        "m3-aa6-t.01",
        "3",
        &[("aa_level", "6"), ("aa_threshold", "0.01")],
    ),
];

fn plan(scene: &str, method: &str, sets: &[(&str, &str)]) -> Plan {
    let s = catalogue::get(scene).unwrap().unwrap();
    let mut cfg = MethodConfig::new(ProfileId::Pov38);
    cfg.settings.set("method", method).unwrap();
    for (k, v) in sets {
        cfg.settings.set(k, v).unwrap();
    }
    Plan::new(&s, &cfg).unwrap()
}

fn rays(c: &mut Criterion) {
    let mut g = c.benchmark_group("ray");
    g.measurement_time(Duration::from_secs(1))
        .warm_up_time(Duration::from_millis(300))
        .sample_size(20);
    for &scene in SCENES {
        for &(label, method, sets) in SETTINGS {
            let p = plan(scene, method, sets);
            let mut ws = Workspace::new();
            let mut seed = 0u64;
            g.bench_with_input(BenchmarkId::new(scene, label), &p, |b, p| {
                b.iter(|| {
                    seed = (seed + 1) & 255;
                    black_box(p.estimate(Seeded::new(seed), &mut ws))
                })
            });
        }
    }
    g.finish();
}

fn bare(c: &mut Criterion) {
    let mut g = c.benchmark_group("bare");
    g.measurement_time(Duration::from_secs(1))
        .warm_up_time(Duration::from_millis(300))
        .sample_size(20);
    for &scene in SCENES {
        for &(label, method, sets) in SETTINGS {
            let p = plan(scene, method, sets);
            let mut ws = Workspace::new();
            let works: Vec<_> = (0..256u64)
                .map(|s| {
                    p.estimate(Seeded::new(s), &mut ws);
                    p.work_of_last(&ws)
                })
                .collect();
            let mut seed = 0usize;
            g.bench_with_input(BenchmarkId::new(scene, label), &p, |b, p| {
                b.iter(|| {
                    seed = (seed + 1) & 255;
                    black_box(p.bare(Seeded::new(seed as u64), &mut ws, &works[seed]))
                })
            });
        }
    }
    g.finish();
}

/// Discards trial rows.
struct Discard;

impl TrialSink for Discard {
    fn format(&self, _cell: &CellPlan, rows: &[TrialRow]) -> Vec<Vec<u8>> {
        black_box(rows.len());
        Vec::new()
    }

    fn write(&mut self, _formatted: Vec<Vec<u8>>) -> std::io::Result<()> {
        Ok(())
    }
}

fn runner_overhead(c: &mut Criterion) {
    // One cell of 4096 trials through the runner, against the same 4096
    // estimates in a bare loop: the difference / 4096 is the runner's
    // overhead per trial (seeding, accumulators, rows, timing batches, the
    // four untimed warm-up estimates).
    let text = r#"
        name = "bench"
        trials = 4096
        [scenes]
        names = ["absemit"]
        [[configs]]
        label = "m1"
        profile = "pov-3.8"
        [configs.set]
        method = 1
        samples = 1
    "#;
    let exp = Experiment::parse("<bench>", text, std::path::Path::new("."), "bench").unwrap();
    let plan = RunPlan::new(exp, None);
    let inputs = |_: &CellPlan| CellInputs {
        truth: [0.6, 0.5, 0.35],
        coverage: None,
        given: None,
    };
    let mut g = c.benchmark_group("runner");
    g.measurement_time(Duration::from_secs(2)).sample_size(20);
    // The pool is built once, as a run builds it once.
    let pool = runner::pool(1).unwrap();
    g.bench_function("one-cell-4096-trials", |b| {
        b.iter(|| {
            runner::run_in(
                &pool,
                &plan,
                &inputs,
                RunOptions {
                    threads: 1,
                    progress: false,
                },
                &mut Discard,
            )
            .unwrap()
        })
    });
    let p = plan.cells[0].plan().unwrap().clone();
    g.bench_function("4096-estimates", |b| {
        let mut ws = Workspace::new();
        b.iter(|| {
            for s in 0..4096u64 {
                black_box(p.estimate(Seeded::new(s), &mut ws));
            }
        })
    });
    g.finish();
}

criterion_group!(benches, rays, bare, runner_overhead);
criterion_main!(benches);
