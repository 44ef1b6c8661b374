//! Time per catalogue scene for a reference at the target accuracy
//! (issue 4, benchmark; `Settings::default()`: 1e-10 relative, 1e-14
//! absolute). Goal: 10 ms or less per scene. Run with
//! `cargo bench --bench reference`.

use criterion::{criterion_group, criterion_main, Criterion};
use mediabench::reference::{truth, Physics, Settings};
use mediabench::scene::catalogue;
use std::hint::black_box;

fn references(c: &mut Criterion) {
    let physics = Physics::default();
    let settings = Settings::default();
    let mut group = c.benchmark_group("reference");
    for scene in catalogue::all().expect("the catalogue parses") {
        group.bench_function(scene.name.clone(), |b| {
            b.iter(|| truth(black_box(&scene), &physics, &settings).expect("a reference"))
        });
    }
    group.finish();
}

criterion_group!(benches, references);
criterion_main!(benches);
