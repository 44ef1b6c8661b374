//! Every unbiased transmittance estimator (docs/transmittance.md) on the
//! rays of every catalogue scene: its view ray's media segment and one
//! shadow ray, from the segment's midpoint to the first light whose
//! light the media attenuate there, per RGB channel with that channel's
//! piecewise-constant majorant and minorant from `scene::majorant`,
//! against the reference transmittance exp(−τ) from the quadrature's
//! optical depth along the same line (`reference::quadrature`).
//!
//! These rays reach what the canonical profiles do not: multi-piece
//! majorants, patterns from the scene format, chromatic media, sky rays
//! of 2e10 units and optical depths far beyond the canonical grid's,
//! where the power series' e^{−τ̄} underflowed before their weights were
//! kept in extended range (docs/transmittance.md, "Large optical depth").

#![allow(clippy::needless_range_loop)]

use mediabench::reference::model::Model;
use mediabench::reference::quadrature::Quadrature;
use mediabench::reference::{Physics, Settings};
use mediabench::sampling::profile::ProfileId;
use mediabench::sampling::Seeded;
use mediabench::scene::catalogue;
use mediabench::scene::geometry::Ray;
use mediabench::scene::majorant::{RayExtinction, Refine};
use mediabench::transmittance::{Budget, Piece, Problem, REGISTRY};
use statrs::distribution::{ContinuousCDF, Normal};

/// Estimates per (estimator, ray, channel): as many as MAX_LOOKUPS
/// lookups allow, at most N and at least MIN_N (the dense1e6 ray takes
/// 1e6 lookups per estimate; its truth e^{−1e6} is 0 and so is every
/// estimate).
const N: u64 = 200_000;
const MAX_LOOKUPS: u64 = 400_000;
const MIN_N: u64 = 2;

/// A ray's majorant pieces and reference optical depth with its error,
/// kept while its tests run.
type Cached = (
    usize,
    Vec<mediabench::scene::majorant::Piece>,
    [f64; 3],
    [f64; 3],
);

/// One ray to check: its scene, kind, line and length.
struct Line {
    scene: String,
    kind: &'static str,
    ray: Ray,
    len: f64,
}

/// The view ray's media segment and one shadow ray of every catalogue
/// scene with media.
fn lines() -> (Vec<Line>, usize) {
    let physics = Physics::of(ProfileId::Corrected);
    let mut out = Vec::new();
    let mut scenes = 0;
    for s in catalogue::all().expect("the catalogue loads") {
        let Ok(model) = Model::new(&s, &physics) else {
            continue;
        };
        scenes += 1;
        out.push(Line {
            scene: s.name.clone(),
            kind: "view",
            ray: model.ray,
            len: model.depth,
        });
        let p = model.at(0.5 * model.depth);
        for (j, l) in model.lights.iter().enumerate() {
            let lr = l.prepared.ray_from(p);
            if let Some(len) = model.shadow_length(j, p, &lr) {
                out.push(Line {
                    scene: s.name.clone(),
                    kind: "shadow",
                    ray: Ray {
                        origin: p,
                        direction: lr.direction,
                    },
                    len,
                });
                break;
            }
        }
    }
    (out, scenes)
}

/// Family α = 0.01, Šidák-corrected over every (estimator, ray, channel)
/// test (1287 tests, critical |z| ≈ 4.47). Each test takes up to 200 000
/// estimates within 400 000 lookups: on the rays of τ̄ ≈ 1 (most of the
/// catalogue) about 2·10^5 estimates, which detect a bias of 0.01
/// standard deviations of one estimate; dense1e3 400 estimates (0.22 SD);
/// dense1e6 2 (its truth and every estimate are 0). Beside z·SE the
/// tolerance allows the reference's own error estimate (τ from the
/// quadrature at an absolute tolerance of 1e-10), a rounding floor of
/// 1e-9 × truth for the estimators that are exact on constant stretches
/// (SE 0), and the share of outcomes too rare to be seen in n estimates
/// (below).
#[test]
fn every_unbiased_estimator_matches_the_reference_on_every_scene_ray() {
    let physics = Physics::of(ProfileId::Corrected);
    let (lines, scenes) = lines();
    let mut tests = Vec::new();
    let mut shadow = 0;
    let mut excluded = Vec::new();
    for (li, line) in lines.iter().enumerate() {
        shadow += (line.kind == "shadow") as usize;
        for c in 0..3 {
            for (e, row) in REGISTRY.iter().enumerate() {
                if !row.unbiased {
                    continue;
                }
                // Unbiased ray marching takes no majorant, only its lookup
                // count: on the sky ray its comb of ⌈τ̄⌉ = 1 point spreads
                // over 2e10 units and reaches the ground fog with a
                // probability of order 1e-8 per estimate, an outcome no
                // feasible sample sees (its mean is 1 at 2·10^5 estimates;
                // the truth is 0.67–0.82). Unbiased, untestable here, and
                // useless on such a ray; left out by name and counted.
                if !row.needs_majorant && line.scene == "sky" {
                    excluded.push(format!(
                        "{} on sky {} ray, channel {c}",
                        row.name, line.kind
                    ));
                    continue;
                }
                tests.push((li, c, e));
            }
        }
    }
    let a = 1.0 - (1.0 - 0.01f64).powf(1.0 / tests.len() as f64);
    let z = Normal::standard().inverse_cdf(1.0 - a / 2.0);
    // An outcome of probability p is missed by all n estimates with
    // probability (1 − p)^n; at the per-test α this test cannot see
    // outcomes with p < ln(1/α)/n, and their share of the mean is taken
    // as at most that times the largest |estimate| seen (at least 1).
    let unseen = (1.0 / a).ln();
    let mut failures = Vec::new();
    let mut fewest = u64::MAX;
    let (mut nontrivial, mut deep) = (0usize, 0usize);
    let mut cache: Option<Cached> = None;
    let all = catalogue::all().expect("the catalogue loads");
    let start = std::time::Instant::now();
    for (k, &(li, c, e)) in tests.iter().enumerate() {
        let line = &lines[li];
        let scene = all.iter().find(|s| s.name == line.scene).unwrap();
        let rx = RayExtinction::new(scene, line.ray);
        if cache.as_ref().map(|x| x.0) != Some(li) {
            let maj = rx.majorant(0.0, line.len, Refine::default());
            let model = Model::new(scene, &physics).unwrap();
            let q = Quadrature::new(&model, Settings::default());
            let (tau, err) =
                q.optical_depth(line.ray.origin, line.ray.direction, 0.0, line.len, 1e-10);
            cache = Some((li, maj.pieces, tau, err));
        }
        let (_, pieces, tau, err) = cache.as_ref().unwrap();
        if c == 0 && e == 0 {
            eprintln!(
                "{} {} ray: {} pieces, τ̄ {:?}, τ {tau:?}, {:.1} s",
                line.scene,
                line.kind,
                pieces.len(),
                pieces.iter().map(|q| q.mu[0] * (q.t1 - q.t0)).sum::<f64>(),
                start.elapsed().as_secs_f64()
            );
        }
        let majorant: Vec<Piece> = pieces
            .iter()
            .map(|q| Piece {
                t0: q.t0,
                t1: q.t1,
                mu: q.mu[c],
            })
            .collect();
        let minorant: Vec<Piece> = pieces
            .iter()
            .map(|q| Piece {
                t0: q.t0,
                t1: q.t1,
                mu: q.mu_lo[c],
            })
            .collect();
        let sigma = |t: f64| rx.sigma_t(t)[c];
        let p = Problem {
            a: 0.0,
            b: line.len,
            sigma: &sigma,
            majorant: &majorant,
            minorant: &minorant,
        };
        let depth = p.majorant_depth();
        if tau[c] > 0.0 {
            nontrivial += 1;
        }
        if depth > 700.0 {
            deep += 1;
        }
        let truth = (-tau[c]).exp();
        let est = (REGISTRY[e].make)();
        let mut u = Seeded::new(9000 + k as u64);
        let (mut mean, mut m2) = (0.0, 0.0);
        let (mut n, mut lookups) = (0u64, 0u64);
        let mut largest = 1.0f64;
        while n < N && (n < MIN_N || lookups < MAX_LOOKUPS) {
            // (the loop also tracks the largest |estimate|, for the floor below)
            let x = est.estimate(&p, &mut u, Budget::default());
            assert!(
                x.value.is_finite() && !x.budget_hit,
                "{} on {} {} ray, channel {c} (τ̄ = {depth}): value {}, budget hit {}",
                REGISTRY[e].name,
                line.scene,
                line.kind,
                x.value,
                x.budget_hit
            );
            n += 1;
            lookups += x.lookups;
            largest = largest.max(x.value.abs());
            let d = x.value - mean;
            mean += d / n as f64;
            m2 += d * (x.value - mean);
        }
        fewest = fewest.min(n);
        let se = (m2 / (n - 1) as f64 / n as f64).max(0.0).sqrt();
        let tol = z * se + truth * (err[c] + 1e-9) + largest * unseen / n as f64;
        if (mean - truth).abs() > tol {
            failures.push(format!(
                "{} on {} {} ray, channel {c}: mean {mean} truth {truth} (τ {}, τ̄ {depth}) se {se} (z {:.2}, critical {z:.2})",
                REGISTRY[e].name,
                line.scene,
                line.kind,
                tau[c],
                (mean - truth) / se
            ));
        }
    }
    eprintln!(
        "{} tests on {} rays of {scenes} scenes ({shadow} shadow rays), {nontrivial} with extinction, {deep} at τ̄ > 700, at least {fewest} estimates each; critical z {z:.2}; left out: {excluded:?}",
        tests.len(),
        lines.len()
    );
    assert!(
        failures.is_empty(),
        "{} of {} tests:\n{}",
        failures.len(),
        tests.len(),
        failures.join("\n")
    );
    let unbiased = REGISTRY.iter().filter(|e| e.unbiased).count();
    assert!(scenes >= 30, "only {scenes} catalogue scenes with media");
    assert!(shadow >= 10, "only {shadow} shadow rays");
    let without = REGISTRY
        .iter()
        .filter(|e| e.unbiased && !e.needs_majorant)
        .count();
    assert_eq!(excluded.len(), 3 * without, "{excluded:?}");
    assert_eq!(tests.len() + excluded.len(), lines.len() * 3 * unbiased);
    assert!(
        nontrivial >= 1000,
        "only {nontrivial} of {} tests with extinction",
        tests.len()
    );
}
