//! The whole-ray radiance estimators (docs/radiance.md): unbiased on every
//! catalogue scene, finite on the stiff and extreme ones, their distance
//! samplers distributed as their pdfs say, MIS weights summing to 1, and
//! no light work where nothing scatters.
mod common;

use common::{config, plan, scene, scene_from};
use mediabench::reference::{self, Physics, Settings};
use mediabench::sampling::modern::{balance, Distance, FreeFlight};
use mediabench::sampling::{Estimate, ProfileId, Seeded, Workspace};
use mediabench::scene::catalogue;
use mediabench::scene::majorant::Refine;
use mediabench::transmittance::Piece;
use statrs::distribution::{ChiSquared, ContinuousCDF, Normal};

/// The whole-ray estimators by `method` value and name.
const MODERN: &[(&str, &str)] = &[
    ("4", "tracking"),
    ("5", "delta"),
    ("6", "marching"),
    ("7", "equiangular"),
    ("8", "mis"),
];

fn estimates(scene_name: &str, method: &str, samples: &str, seed: u64, n: usize) -> Vec<Estimate> {
    let cfg = config(
        ProfileId::Corrected,
        &[("method", method), ("samples", samples)],
    );
    let p = plan(&scene(scene_name), &cfg);
    let mut ws = Workspace::new();
    let mut rng = Seeded::new(seed);
    (0..n).map(|_| p.estimate(&mut rng, &mut ws)).collect()
}

/// Every unbiased estimator is unbiased on every catalogue scene.
///
/// Each (scene, estimator, channel) with a non-zero truth or a non-zero
/// spread is one two-sided z-test of the mean of N = 4000 estimates at a
/// fixed seed against the reference (its own error bound added to the
/// standard error). The family of all m such tests is held at α = 0.01
/// with Šidák's correction: each test at 1 − 0.99^{1/m}. With m ≈ 300 the
/// threshold is |z| ≈ 3.9, so a bias of about 4.7 standard errors of the
/// mean is found with power 0.8 (per cell the message prints the
/// relative standard error, which bounds the detectable relative bias).
/// Delta tracking's collision estimator is tested only where
/// `Plan::unbiased` says it is (σ_t > 0 wherever ε ≠ 0); the test counts
/// the cells it skips and checks that they are exactly those.
///
/// Two kinds of cell are unbiased but cannot be tested at this N, and are
/// listed apart (the test prints them): a z-test needs the estimates'
/// mean to be near normal, and an estimator that almost never samples
/// where the integral lies has a sample variance near 0 and a mean near 0
/// at any practical N. They are: stratified marching where one stratum
/// holds an optical depth τ̄/n > 30 (the emission lies within e^{−30} of
/// the strata's starts: dense1e3, dense1e6), and a delta-tracking channel
/// whose flights collide with probability 1 − T(0, L) below 30/(N·n)
/// (tenuous, tiny: its score f/σ_t is then huge and rare), or a tracking
/// or delta channel whose flights escape the ray with probability
/// T(0, L) > 0 below 30/(N·n) (chroma's blue channel: its estimates are
/// ε/σ_t unless a flight escapes, which moves the mean by T(0, L)).
#[test]
fn every_unbiased_estimator_is_unbiased_on_every_catalogue_scene() {
    const N: usize = 4000;
    let physics = Physics::from_switches(&ProfileId::Corrected.switches());
    let mut tests: Vec<(String, f64, f64, f64)> = Vec::new();
    let mut skipped = Vec::new();
    let mut untestable = Vec::new();
    for name in catalogue::names() {
        let s = scene(name);
        let truth = reference::truth(&s, &physics, &Settings::default()).unwrap();
        for (method, est) in MODERN {
            let cfg = config(
                ProfileId::Corrected,
                &[("method", method), ("samples", "2")],
            );
            let p = plan(&s, &cfg);
            if p.unbiased() != Some(true) {
                skipped.push(format!("{name}/{est}"));
                continue;
            }
            let tau = s
                .majorant(2e10, Refine::default())
                .unwrap()
                .expected_collisions()
                .into_iter()
                .fold(0.0, f64::max);
            if *est == "marching" && tau / 2.0 > 30.0 {
                untestable.push(format!("{name}/{est} (tau/n {:.0e})", tau / 2.0));
                continue;
            }
            let es = estimates(name, method, "2", 20261220, N);
            for c in 0..3 {
                let tr = truth.transmittance[c];
                let flights = (2 * N) as f64;
                if *est == "delta" && (1.0 - tr) * flights < 30.0 {
                    untestable.push(format!(
                        "{name}/{est}/ch{c} (P(collision) {:.0e})",
                        1.0 - tr
                    ));
                    continue;
                }
                if (*est == "delta" || *est == "tracking") && tr > 0.0 && tr * flights < 30.0 {
                    untestable.push(format!("{name}/{est}/ch{c} (P(escape) {tr:.0e})"));
                    continue;
                }
                let xs: Vec<f64> = es.iter().map(|e| e.radiance[c]).collect();
                assert!(xs.iter().all(|x| x.is_finite()), "{name}/{est}: not finite");
                let mean = xs.iter().sum::<f64>() / N as f64;
                let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (N - 1) as f64;
                // The reference's own error bound, and the rounding of the
                // estimator's arithmetic (a relative 1e-12: sums of up to
                // thousands of terms), which a zero-variance estimate shows.
                let se =
                    (var / N as f64 + truth.error[c].powi(2) + (1e-12 * truth.value[c]).powi(2))
                        .sqrt();
                let want = truth.value[c];
                if se == 0.0 {
                    assert!(
                        (mean - want).abs() <= 1e-12 * want.abs().max(1e-300),
                        "{name}/{est} channel {c}: zero-variance mean {mean} vs {want}"
                    );
                    continue;
                }
                tests.push((format!("{name}/{est}/ch{c}"), mean, want, se));
            }
        }
    }
    let m = tests.len();
    let alpha = 1.0 - 0.99f64.powf(1.0 / m as f64);
    let z = Normal::standard().inverse_cdf(1.0 - alpha / 2.0);
    let bad: Vec<String> = tests
        .iter()
        .filter(|(_, mean, want, se)| ((mean - want) / se).abs() > z)
        .map(|(n, mean, want, se)| {
            format!(
                "{n}: mean {mean:e} truth {want:e} z {:.2} (rel se {:.1e})",
                (mean - want) / se,
                se / want.abs()
            )
        })
        .collect();
    eprintln!(
        "{m} z-tests at per-test alpha {alpha:.2e} (|z| <= {z:.2}); skipped as biased: {skipped:?}; untestable at this N: {untestable:?}"
    );
    assert!(untestable.len() <= 10, "untestable: {untestable:?}");
    assert!(m >= 200, "only {m} tests ran");
    assert!(bad.is_empty(), "biased:\n{}", bad.join("\n"));
    // Only delta tracking is ever skipped, and only where an emitting
    // medium lacks extinction.
    for s in &skipped {
        assert!(s.ends_with("/delta"), "{s} skipped");
        let name = s.trim_end_matches("/delta");
        assert!(!mediabench::sampling::modern::emission_unbiased(&scene(
            name
        )));
    }
}

/// Delta tracking's collision estimator is biased where an emitting
/// medium has no extinction: on a non-absorbing emitting box it returns 0
/// (deterministically, so no α), where tracking with null collisions
/// returns the truth ε·L exactly in expectation.
#[test]
fn delta_tracking_loses_emission_without_extinction() {
    let s = scene_from(
        r#"
        [ray]
        origin = [0, 0, -1]
        direction = [0, 0, 1]
        [container]
        shape = "box"
        min = [-1, -1, 0]
        max = [1, 1, 2]
        [[media]]
        emission = 0.5
        "#,
    );
    let cfg = |m: &str| config(ProfileId::Corrected, &[("method", m), ("samples", "4")]);
    let delta = plan(&s, &cfg("5"));
    assert_eq!(delta.unbiased(), Some(false));
    let (e, _) = delta.estimate_once(Seeded::new(3));
    assert_eq!(e.radiance, [0.0; 3]);
    let track = plan(&s, &cfg("4"));
    assert_eq!(track.unbiased(), Some(true));
    let mut ws = Workspace::new();
    let mut rng = Seeded::new(3);
    let n = 2000;
    let mean: f64 = (0..n)
        .map(|_| track.estimate(&mut rng, &mut ws).radiance[0])
        .sum::<f64>()
        / n as f64;
    // ε·L = 1; the rate is 1/L, so each flight scores ε·L per collision
    // and the count is Poisson(1): the mean's SE is 1/√2000 ≈ 0.022;
    // 0.1 is 4.5 SE (α ≈ 7e-6).
    assert!((mean - 1.0).abs() < 0.1, "{mean}");
}

/// Stiff and extreme cases stay finite: a majorant of 1e12 (dense1e12),
/// chromatic 1e6 extinction, 64 spot lights, a density of 1e-300 (tiny),
/// a 2e10 sky ray. Deterministic (no α): every estimate finite, every
/// transmittance in [0, 1] for the tracking-type estimates.
#[test]
fn stiff_and_extreme_scenes_stay_finite() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments/stiff");
    let mut scenes: Vec<_> = ["tiny", "sky", "fog", "dense1e6", "tenuous", "bright"]
        .iter()
        .map(|n| (n.to_string(), scene(n)))
        .collect();
    for f in ["dense1e12", "chroma1e6", "spot64", "tenuous300"] {
        let p = dir.join(format!("{f}.toml"));
        let text = std::fs::read_to_string(&p).unwrap();
        scenes.push((f.to_string(), scene_from(&text)));
    }
    for (name, s) in &scenes {
        for (method, est) in MODERN {
            let cfg = config(
                ProfileId::Corrected,
                &[("method", method), ("samples", "4")],
            );
            let p = plan(s, &cfg);
            let mut ws = Workspace::new();
            let mut rng = Seeded::new(11);
            for _ in 0..50 {
                let e = p.estimate(&mut rng, &mut ws);
                assert!(e.is_finite(), "{name}/{est}: {e:?}");
                assert!(e.radiance.iter().all(|&v| v >= 0.0), "{name}/{est}: {e:?}");
                assert!(e.counters.budget_hit == 0, "{name}/{est}: budget hit");
            }
        }
    }
}

/// Histogram of `n` samples of `sample` over [a, b] in 101 cells against
/// the integral of `pdf` over each cell (composite Simpson, 200 panels),
/// cells with expected count below 5 pooled, a pdf of 0 where samples
/// fall failing at once: the χ² p-value (Mitsuba 3's ChiSquareTest).
fn chi2_pvalue(
    a: f64,
    b: f64,
    n: usize,
    seed: u64,
    sample: &dyn Fn(f64) -> f64,
    pdf: &dyn Fn(f64) -> f64,
) -> f64 {
    const CELLS: usize = 101;
    let mut obs = [0f64; CELLS];
    let mut rng = Seeded::new(seed);
    use mediabench::sampling::Uniform;
    for _ in 0..n {
        let t = sample(rng.next());
        assert!((a..=b).contains(&t), "sample {t} outside [{a}, {b}]");
        let i = (((t - a) / (b - a)) * CELLS as f64).floor() as usize;
        obs[i.min(CELLS - 1)] += 1.0;
    }
    let mut exp = [0f64; CELLS];
    let h = (b - a) / CELLS as f64;
    for (i, e) in exp.iter_mut().enumerate() {
        let (lo, panels) = (a + i as f64 * h, 200);
        let k = h / panels as f64;
        let mut s = 0.0;
        for j in 0..panels {
            let x0 = lo + j as f64 * k;
            s += k / 6.0 * (pdf(x0) + 4.0 * pdf(x0 + 0.5 * k) + pdf(x0 + k));
        }
        *e = s * n as f64;
        assert!(
            !(*e == 0.0 && obs[i] > 0.0),
            "pdf 0 in cell {i} with samples"
        );
    }
    let (mut chi2, mut dof, mut po, mut pe) = (0.0, 0usize, 0.0, 0.0);
    for i in 0..CELLS {
        po += obs[i];
        pe += exp[i];
        if pe >= 5.0 {
            chi2 += (po - pe).powi(2) / pe;
            dof += 1;
            po = 0.0;
            pe = 0.0;
        }
    }
    if pe > 0.0 {
        chi2 += (po - pe).powi(2) / pe;
        dof += 1;
    }
    1.0 - ChiSquared::new((dof - 1) as f64).unwrap().cdf(chi2)
}

/// χ² tests of the distance samplers: the equiangular pdf for an
/// inverse-square light off the ray and for fade_power 2 (D² +
/// fade_distance²), the uniform fallback, and the truncated free-flight
/// sampler on the heterogeneous majorants of `spike`, `ramp` and
/// `bands` (piecewise constant with many pieces). α = 0.01 for the
/// family with Šidák's correction over the tests; 200 000 samples per test
/// find a relative pdf error of about 3% per cell.
#[test]
fn distance_samplers_follow_their_pdfs() {
    let mut pvalues = Vec::new();
    let equi = [
        Distance::Equiangular {
            delta: 0.3,
            d2: 0.04,
        },
        Distance::Equiangular {
            delta: -0.5,
            d2: 0.25 + 4.0,
        },
        Distance::Equiangular {
            delta: 2.0,
            d2: 1e-4,
        },
        Distance::Uniform,
    ];
    for (i, d) in equi.iter().enumerate() {
        let (a, b) = (0.0, 1.5);
        let p = chi2_pvalue(
            a,
            b,
            200_000,
            100 + i as u64,
            &|u| d.sample(a, b, u),
            &|t| d.pdf(a, b, t),
        );
        pvalues.push((format!("{d:?}"), p));
    }
    for (i, name) in ["spike", "ramp", "bands"].iter().enumerate() {
        let s = scene(name);
        let maj = s.majorant(2e10, Refine::default()).unwrap();
        let pieces: Vec<Piece> = maj
            .pieces
            .iter()
            .map(|p| Piece {
                t0: p.t0,
                t1: p.t1,
                mu: p.max_mu(),
            })
            .collect();
        assert!(pieces.len() > 1, "{name}: the profile should be piecewise");
        let (a, b) = (pieces[0].t0, pieces.last().unwrap().t1);
        let ff = FreeFlight::new(&pieces, a, b);
        let p = chi2_pvalue(a, b, 200_000, 200 + i as u64, &|u| ff.sample(u), &|t| {
            ff.pdf(t)
        });
        pvalues.push((format!("free flight on {name}"), p));
    }
    let alpha = 1.0 - 0.99f64.powf(1.0 / pvalues.len() as f64);
    for (what, p) in &pvalues {
        assert!(*p > alpha, "{what}: p = {p:e} below {alpha:e}");
    }
}

/// MIS weights sum to 1 at sampled points: at points drawn from either
/// technique on every lit catalogue scene's windows, the balance weights
/// of the equiangular and the free-flight pdf add to 1 (to rounding),
/// and each pdf is positive where the other technique samples, so the
/// weights partition the estimate. Deterministic checks, no α.
#[test]
fn mis_weights_sum_to_one_at_sampled_points() {
    let mut checked = 0;
    use mediabench::sampling::Uniform;
    for name in catalogue::names() {
        let s = scene(name);
        if s.lights.is_empty() {
            continue;
        }
        let cfg = config(ProfileId::Corrected, &[("method", "8"), ("samples", "4")]);
        let p = plan(&s, &cfg);
        let seg = s.segment(2e10).unwrap();
        let maj = s.majorant(2e10, Refine::default()).unwrap();
        let floor = 1.0 / seg.depth;
        let pieces: Vec<Piece> = maj
            .pieces
            .iter()
            .map(|q| Piece {
                t0: q.t0,
                t1: q.t1,
                mu: q.max_mu().max(floor),
            })
            .collect();
        let mut rng = Seeded::new(5);
        for w in &p.layout().windows {
            let (a, b) = (w.s0.max(0.0), w.s1.min(seg.depth));
            if b <= a {
                continue;
            }
            let light = s
                .lights
                .iter()
                .filter(|l| l.media_interaction && !l.shadowless)
                .nth(w.light)
                .unwrap();
            let eq = Distance::for_light(light, &seg.ray);
            let ff = FreeFlight::new(&pieces, a, b);
            for _ in 0..200 {
                for x in [eq.sample(a, b, rng.next()), ff.sample(rng.next())] {
                    let (pe, pd) = (eq.pdf(a, b, x), ff.pdf(x));
                    assert!(pe > 0.0 && pd > 0.0, "{name}: pdfs {pe} {pd} at {x}");
                    let (we, wd) = balance(pe, pd);
                    assert!(
                        (we + wd - 1.0).abs() <= 4.0 * f64::EPSILON,
                        "{name}: {we} + {wd}"
                    );
                    checked += 1;
                }
            }
        }
    }
    assert!(checked >= 2000, "only {checked} points checked");
}

/// No light work without scattering: on every catalogue scene whose media
/// do not scatter, and on an emitting box beside a light, no estimator
/// evaluates a light or casts a shadow ray; where every density is a
/// plain colour no transmittance lookups are spent (the closed form is
/// exact): density evaluations are only the view-ray points'.
/// Deterministic counters, no α.
#[test]
fn zero_light_work_without_scattering() {
    let lamp = scene_from(
        r#"
        [ray]
        origin = [0, 0, -1]
        direction = [0, 0, 1]
        [container]
        shape = "box"
        min = [-1, -1, 0]
        max = [1, 1, 2]
        [[media]]
        absorption = 0.5
        emission = 0.5
        [[media.density]]
        pattern = "gradient"
        vector = [0, 0, 1]
        [[lights]]
        type = "point"
        location = [0, 3, 1]
        "#,
    );
    let mut scenes: Vec<(String, _)> = vec![("lamp".into(), lamp)];
    for name in catalogue::names() {
        let s = scene(name);
        if s.media.iter().all(|m| !m.uses_scattering()) {
            scenes.push((name.to_string(), s));
        }
    }
    assert!(scenes.len() > 10);
    for (name, s) in &scenes {
        let constant = s.media.iter().all(|m| m.all_plain());
        let per_point: u64 = s.media.iter().map(|m| m.densities.len() as u64).sum();
        for (method, est) in MODERN {
            let cfg = config(
                ProfileId::Corrected,
                &[("method", method), ("samples", "3")],
            );
            let p = plan(s, &cfg);
            let (e, _) = p.estimate_once(Seeded::new(9));
            let c = e.counters;
            assert_eq!(
                (c.light_evals, c.shadow_evals, c.shadow_samples),
                (0, 0, 0),
                "{name}/{est}"
            );
            if constant {
                assert_eq!(c.density_evals, c.samples * per_point, "{name}/{est}");
            }
        }
    }
}

/// The experiment's sample budget (`max_samples_per_ray`) caps the
/// whole-ray estimators too: it counts view-ray points (the `samples`
/// counter; transmittance lookups have their own budget), each estimator
/// stops at the cap, and the estimate records `budget_hit`. Below the
/// estimate's own count the capped estimate takes exactly the cap; at or
/// above it the estimate is the uncapped one, bit for bit. Deterministic
/// counters, no α.
#[test]
fn the_sample_budget_caps_the_whole_ray_estimators() {
    for name in ["absemit", "spot1soft", "bands", "grad"] {
        let s = scene(name);
        for (method, est) in MODERN {
            let cfg = config(
                ProfileId::Corrected,
                &[("method", method), ("samples", "64")],
            );
            let (free, _) = plan(&s, &cfg).estimate_once(Seeded::new(21));
            let n = free.counters.samples;
            assert_eq!(free.counters.budget_hit, 0, "{name}/{est}");
            assert!(n > 8, "{name}/{est}: only {n} samples uncapped");
            let cap = n / 2;
            let capped = plan(&s, &cfg).with_sample_budget(cap).unwrap();
            let (e, _) = capped.estimate_once(Seeded::new(21));
            assert_eq!(e.counters.samples, cap, "{name}/{est}");
            assert_eq!(e.counters.budget_hit, 1, "{name}/{est}");
            assert!(e.is_finite(), "{name}/{est}");
            let roomy = plan(&s, &cfg).with_sample_budget(n).unwrap();
            let (e, _) = roomy.estimate_once(Seeded::new(21));
            assert_eq!(e.counters.budget_hit, 0, "{name}/{est}");
            assert_eq!(e.radiance, free.radiance, "{name}/{est}");
        }
    }
}

/// The equiangular sampler matches its light's fall-off along the ray:
/// for an inverse-square light pdf(t)·d(t)² is constant, and for
/// `fade_power 2` (attenuation 2/(1 + d²/fd²), so ∝ 1/(d² + fd²))
/// pdf(t)·(d(t)² + fd²) is constant, d(t) the distance from the light to
/// the ray's point at t. A light off the ray at distance 1.3 with
/// fade_distance 2.5 (fd² far from 1, so a d² that multiplied fd² instead
/// of adding it would show). Deterministic, to 1e-9 relative.
#[test]
fn the_equiangular_pdf_follows_the_lights_fall_off() {
    let box_with = |light: &str| {
        scene_from(&format!(
            r#"
            [ray]
            origin = [0, 0, -5]
            direction = [0, 0, 1]
            [container]
            shape = "box"
            min = [-2, -2, -1]
            max = [2, 2, 3]
            [[media]]
            scattering = {{ type = 1, color = 0.2 }}
            [[lights]]
            type = "point"
            location = [1.3, 0, 0.4]
            {light}
            "#
        ))
    };
    let mut checked = 0;
    for (light, fd2) in [
        ("inverse_square = true", 0.0),
        ("fade_distance = 2.5\nfade_power = 2", 6.25),
    ] {
        let s = box_with(light);
        let seg = s.segment(2e10).unwrap();
        let l = &s.lights[0];
        let eq = Distance::for_light(l, &seg.ray);
        assert!(
            matches!(eq, Distance::Equiangular { .. }),
            "{light}: {eq:?}"
        );
        let (a, b) = (0.0, seg.depth);
        let shape = |t: f64| {
            let p = seg.ray.at(t);
            let d2 = (l.location - p).dot(l.location - p);
            eq.pdf(a, b, t) * (d2 + fd2)
        };
        let c = shape(a);
        for k in 1..=32 {
            let t = a + (b - a) * k as f64 / 32.0;
            assert!(
                (shape(t) - c).abs() <= 1e-9 * c,
                "{light}: pdf·(d² + fd²) {} at t = {t}, {c} at 0",
                shape(t)
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 64);
}

/// Every light evaluation that has media between the point and the light
/// integrates one shadow ray, and the counters say so: with a point light
/// outside the box (no cone, so every evaluation is lit) each whole-ray
/// estimator's `shadow_evals` equals its `light_evals`, and both grow with
/// the samples; on every catalogue scene with scattering no estimator
/// counts more shadow rays than light evaluations. Deterministic counters,
/// no α.
#[test]
fn every_lit_light_evaluation_counts_one_shadow_ray() {
    let lamp = scene_from(
        r#"
        [ray]
        origin = [0, 0, -1]
        direction = [0, 0, 1]
        [container]
        shape = "box"
        min = [-1, -1, 0]
        max = [1, 1, 2]
        [[media]]
        absorption = 0.3
        scattering = { type = 1, color = 0.4 }
        [[media.density]]
        pattern = "gradient"
        vector = [0, 0, 1]
        [[lights]]
        type = "point"
        location = [0, 3, 1]
        "#,
    );
    for (method, est) in MODERN {
        let mut last = 0;
        for samples in ["3", "12"] {
            let cfg = config(
                ProfileId::Corrected,
                &[("method", method), ("samples", samples)],
            );
            let (e, _) = plan(&lamp, &cfg).estimate_once(Seeded::new(5));
            let c = e.counters;
            assert!(c.light_evals > last, "lamp/{est} at {samples}: {c:?}");
            assert_eq!(c.shadow_evals, c.light_evals, "lamp/{est} at {samples}");
            last = c.light_evals;
        }
    }
    let mut checked = 0;
    for name in catalogue::names() {
        let s = scene(name);
        if !s.media.iter().any(|m| m.uses_scattering()) {
            continue;
        }
        for (method, est) in MODERN {
            let cfg = config(
                ProfileId::Corrected,
                &[("method", method), ("samples", "3")],
            );
            let (e, _) = plan(&s, &cfg).estimate_once(Seeded::new(9));
            let c = e.counters;
            assert!(c.shadow_evals <= c.light_evals, "{name}/{est}: {c:?}");
            checked += 1;
        }
    }
    assert!(checked > 50, "{checked} scene × estimator pairs");
}
