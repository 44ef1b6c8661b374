//! ns per estimate of every transmittance estimator (docs/transmittance.md)
//! on two canonical cells, and the bare loop of the same lookups, draws,
//! logarithms and exponentials at the estimate's own lookup positions
//! (`bench::bare_transmittance_at`), and, for the estimators that have
//! one, the flat loop without the harness (`bench::flat`);
//! `mediabench bench` prints the ratios from interleaved measurements
//! (docs/performance.md).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use mediabench::bench::{bare_transmittance_at, flat, record, TWork, BENCH_SEED};
use mediabench::canonical::Profile;
use mediabench::sampling::Seeded;
use mediabench::transmittance::{Budget, Piece, Problem, REGISTRY};
use std::hint::black_box;
use std::time::Duration;

/// Estimates per recorded run.
const RUN: usize = 1024;

const CELLS: &[(Profile, f64, f64)] = &[
    (Profile::Const, 0.5, 0.065),
    (Profile::Gauss, 0.5, 0.065),
    (Profile::Scos, 0.1, 0.05),
];

fn estimators(c: &mut Criterion) {
    let mut g = c.benchmark_group("transmittance");
    g.measurement_time(Duration::from_secs(1))
        .warm_up_time(Duration::from_millis(300))
        .sample_size(20);
    for &(profile, t, r) in CELLS {
        let s = profile.at(-t.ln());
        let maj = Piece::constant(0.0, 1.0, s.majorant(r));
        let min = Piece::constant(0.0, 1.0, s.min());
        let sigma = move |x: f64| s.mu(x);
        let p = Problem {
            a: 0.0,
            b: 1.0,
            sigma: &sigma,
            majorant: &maj,
            minorant: &min,
        };
        let cell = format!("{profile}-{t}-{r}");
        for e in REGISTRY {
            let est = (e.make)();
            // Successive estimates from one stream, restarted every
            // RUN estimates, as `mediabench bench` times them.
            let mut u = Seeded::new(BENCH_SEED);
            let mut k = 0;
            g.bench_function(BenchmarkId::new(&cell, e.name), |b| {
                b.iter(|| {
                    if k == RUN {
                        (u, k) = (Seeded::new(BENCH_SEED), 0);
                    }
                    k += 1;
                    black_box(est.estimate(&p, &mut u, Budget::default()))
                })
            });
            let (works, at): (Vec<TWork>, Vec<Vec<f64>>) =
                record(est.as_ref(), &p, BENCH_SEED, RUN);
            let mut u = Seeded::new(BENCH_SEED);
            let mut k = 0;
            g.bench_function(BenchmarkId::new(format!("{cell}-bare"), e.name), |b| {
                b.iter(|| {
                    if k == RUN {
                        (u, k) = (Seeded::new(BENCH_SEED), 0);
                    }
                    k += 1;
                    black_box(bare_transmittance_at(
                        &p,
                        &mut u,
                        &works[k - 1],
                        &at[k - 1],
                        e.flights,
                    ))
                })
            });
            if let Some(f) = flat::flat(e.name).filter(|_| flat::applies(&p)) {
                let mut u = Seeded::new(BENCH_SEED);
                let mut k = 0;
                g.bench_function(BenchmarkId::new(format!("{cell}-flat"), e.name), |b| {
                    b.iter(|| {
                        if k == RUN {
                            (u, k) = (Seeded::new(BENCH_SEED), 0);
                        }
                        k += 1;
                        black_box(f(&p, &mut u))
                    })
                });
            }
        }
    }
    g.finish();
}

criterion_group!(benches, estimators);
criterion_main!(benches);
