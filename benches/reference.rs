//! Time per catalogue scene for a reference at the target accuracy
//! (`Settings::default()`: 1e-10 relative, 1e-14
//! absolute), under the pov-3.8 physics (sky depth 2e10). Every scene of
//! the catalogue is measured, the oracle scenes and the driver's alike.
//! Goal: a median of 10 ms or less per scene. Run with
//! `cargo bench --bench reference`; criterion writes each scene's median
//! to target/criterion/reference/<scene>/new/estimates.json.

use criterion::{criterion_group, criterion_main, Criterion};
use mediabench::reference::{truth, Physics, Settings};
use mediabench::scene::catalogue;
use std::hint::black_box;
use std::time::Duration;

fn references(c: &mut Criterion) {
    let physics = Physics::default();
    let settings = Settings::default();
    let mut group = c.benchmark_group("reference");
    // 33 scenes: a shorter warm-up and measurement than criterion's 3 s +
    // 5 s keep the whole run near a minute; the references take 1 µs to a
    // few ms, so 2 s still gives thousands of iterations each.
    group.warm_up_time(Duration::from_millis(500));
    group.measurement_time(Duration::from_secs(2));
    for scene in catalogue::all().expect("the catalogue parses") {
        group.bench_function(scene.name.clone(), |b| {
            b.iter(|| truth(black_box(&scene), &physics, &settings).expect("a reference"))
        });
    }
    group.finish();
}

criterion_group!(benches, references);
criterion_main!(benches);
