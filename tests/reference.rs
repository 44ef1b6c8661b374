//! References (issue 4): closed forms against the quadrature, error
//! bounds, Monte Carlo against the quadrature for every catalogue scene,
//! per-interval moments against the real sampler, the oracle's exact
//! answers, stiff and very long rays, and the cache.
//!
//! Run with `cargo test --release --test reference -- --nocapture` to see
//! the accuracy figures and z-scores. Statistical tests use fixed seeds;
//! each states its α.
#![allow(clippy::needless_range_loop)]

use mediabench::color::Rgb;
use mediabench::reference::cache::{Cache, Key};
use mediabench::reference::quadrature::Quadrature;
use mediabench::reference::{
    analytic, describe, format_table, moments, montecarlo, truth, How, Model, Physics, Reference,
    Settings,
};
use mediabench::sampling::profile::{PhaseMix, ProfileId};
use mediabench::sampling::{MethodConfig, Plan, Seeded};
use mediabench::scene::{
    catalogue, Container, Density, Light, Medium, Pattern, Phase, Ray, Scene, Vec3,
};
use std::f64::consts::PI;

const EPS: f64 = f64::EPSILON;

fn scene(ray: Ray, container: Container, media: Vec<Medium>, lights: Vec<Light>) -> Scene {
    Scene {
        name: "test".into(),
        description: String::new(),
        tags: vec![],
        ray,
        container,
        media,
        lights,
    }
}

fn z_ray() -> Ray {
    Ray {
        origin: Vec3::new(0.0, 0.0, 0.0),
        direction: Vec3::new(0.0, 0.0, 1.0),
    }
}

fn slab(len: f64) -> Container {
    Container::Box {
        min: Vec3::new(-2.0, -2.0, 0.0),
        max: Vec3::new(2.0, 2.0, len),
    }
}

fn grey(v: f64) -> Rgb<f64> {
    Rgb::new(v, v, v)
}

fn quad(s: &Scene) -> Reference {
    let m = Model::new(s, &Physics::default()).expect("a model");
    Quadrature::new(&m, Settings::tight()).run()
}

/// Checks one quadrature channel against a closed form: 1e-12 relative
/// (1e-14 absolute when tiny), and the reported error bounds the actual
/// error up to 8 ulp of the value. Returns the relative error.
fn check(label: &str, got: f64, got_err: f64, exact: f64, exact_err: f64) -> f64 {
    let diff = (got - exact).abs();
    let rel = if exact != 0.0 {
        diff / exact.abs()
    } else {
        diff
    };
    assert!(
        diff <= 1e-12 * exact.abs() || diff <= 1e-14,
        "{label}: quadrature {got:e} vs closed form {exact:e}: rel {rel:e}"
    );
    assert!(
        diff <= got_err + exact_err + 8.0 * EPS * exact.abs(),
        "{label}: |error| {diff:e} exceeds the estimate {got_err:e} (+ closed form's {exact_err:e})"
    );
    rel
}

fn report(label: &str, rels: &[f64]) {
    let max = rels.iter().cloned().fold(0.0, f64::max);
    println!("closed form {label:<28} max relative error {max:.2e}");
}

#[test]
fn homogeneous_emission_and_absorption() {
    let mut rels = vec![];
    for &(sigma, e, len) in &[
        (0.5, 0.8, 1.0),
        (2.0, 0.8, 1.0),
        (1e3, 2.0, 1.0),
        (1e-12, 1.0, 3.0),
        (0.0, 0.3, 2.0),
    ] {
        let mut m = Medium::empty();
        m.absorption = Rgb::new(sigma, 2.0 * sigma, 0.5 * sigma);
        m.emission = grey(e);
        let s = scene(z_ray(), slab(len), vec![m], vec![]);
        let q = quad(&s);
        assert_eq!(q.how, How::Quadrature);
        for (c, k) in [1.0, 2.0, 0.5].into_iter().enumerate() {
            let exact = analytic::emit_absorb(e, k * sigma, len);
            rels.push(check(
                "emit/absorb",
                q.value[c],
                q.error[c],
                exact,
                4.0 * EPS * exact,
            ));
            let t = (-k * sigma * len).exp();
            rels.push(check(
                "T constant",
                q.transmittance[c],
                q.transmittance_error[c],
                t,
                4.0 * EPS * t,
            ));
        }
        // truth() takes the closed form itself.
        let r = truth(&s, &Physics::default(), &Settings::default()).unwrap();
        assert_eq!(r.how, How::ClosedForm);
    }
    report("homogeneous emit/absorb + T", &rels);
}

#[test]
fn transmittance_linear_exponential_height_fog() {
    let mut rels = vec![];
    // Linear: σ = 0.7·(a + b z) on [0, 2].
    for &(a, b) in &[(0.3, 1.1), (2.0, 0.0), (0.0, 3.0)] {
        let mut m = Medium::empty();
        m.absorption = Rgb::new(0.7, 1.4, 0.35);
        m.emission = grey(0.1);
        m.densities.push(Density::new(Pattern::Linear {
            axis: Vec3::new(0.0, 0.0, 1.0),
            offset: a,
            slope: b,
        }));
        let q = quad(&scene(z_ray(), slab(2.0), vec![m], vec![]));
        for (c, k) in [0.7, 1.4, 0.35].into_iter().enumerate() {
            let tau = k * analytic::optical_depth_linear(a, b, 2.0);
            let t = (-tau).exp();
            rels.push(check(
                "T linear",
                q.transmittance[c],
                q.transmittance_error[c],
                t,
                8.0 * EPS * t * (1.0 + tau),
            ));
        }
    }
    // Exponential along the ray: σ = 1.5·e^{−z/H}.
    for &h in &[0.3, 1.0, 10.0] {
        let mut m = Medium::empty();
        m.absorption = grey(1.5);
        m.densities.push(Density::new(Pattern::Exponential {
            axis: Vec3::new(0.0, 0.0, 1.0),
            height: h,
        }));
        let q = quad(&scene(z_ray(), slab(3.0), vec![m], vec![]));
        let tau = analytic::optical_depth_exponential(1.5, 1.0 / h, 3.0);
        let t = (-tau).exp();
        rels.push(check(
            "T exponential",
            q.transmittance[0],
            q.transmittance_error[0],
            t,
            8.0 * EPS * t * (1.0 + tau),
        ));
    }
    // Height fog σ = 0.9·e^{−y/H} on oblique and horizontal rays.
    for &(wy, oy, h) in &[(0.6, 0.3, 0.5), (-0.8, 2.0, 1.5), (0.0, 0.7, 0.4)] {
        let wx = (1.0f64 - wy * wy).sqrt();
        let ray = Ray {
            origin: Vec3::new(0.0, oy, 0.0),
            direction: Vec3::new(wx, wy, 0.0),
        };
        let mut m = Medium::empty();
        m.absorption = grey(0.9);
        m.densities.push(Density::new(Pattern::Exponential {
            axis: Vec3::new(0.0, 1.0, 0.0),
            height: h,
        }));
        let q = quad(&scene(
            ray,
            Container::Atmosphere { depth: Some(2.5) },
            vec![m],
            vec![],
        ));
        let tau = analytic::optical_depth_height_fog(0.9, 0.0, h, oy, wy, 2.5);
        let t = (-tau).exp();
        rels.push(check(
            "T height fog",
            q.transmittance[0],
            q.transmittance_error[0],
            t,
            8.0 * EPS * t * (1.0 + tau),
        ));
    }
    report("transmittance lin/exp/fog", &rels);
}

#[test]
fn pure_gradient_emission() {
    let mut rels = vec![];
    // gradient z scale 2 translated by 0.1: density (z − 0.1)/2 ... over a
    // stretch without wraps; and the oracle's grad (e/4).
    for &(scale, shift, len) in &[(2.0, 0.0, 1.0), (3.0, -0.2, 2.5), (1.0, 0.0, 0.999)] {
        let mut d = Density::new(Pattern::Gradient {
            vector: Vec3::new(0.0, 0.0, 1.0),
        });
        d.inverse = d
            .inverse
            .then_scale(Vec3::new(scale, scale, scale))
            .then_translate(Vec3::new(0.0, 0.0, shift));
        let mut m = Medium::empty();
        m.emission = Rgb::new(0.4, 0.8, 1.6);
        m.densities.push(d);
        let ray = Ray {
            origin: Vec3::new(0.0, 0.0, 0.0),
            direction: Vec3::new(0.0, 0.0, 1.0),
        };
        let q = quad(&scene(ray, slab(len), vec![m], vec![]));
        // density (z − shift)/scale, positive on [0, len] here.
        let (r0, r1) = (-shift / scale, 1.0 / scale);
        for (c, e) in [0.4, 0.8, 1.6].into_iter().enumerate() {
            let exact = analytic::gradient_emission(e, r0, r1, len);
            rels.push(check(
                "gradient emission",
                q.value[c],
                q.error[c],
                exact,
                4.0 * EPS * exact,
            ));
        }
    }
    report("pure gradient emission", &rels);
}

/// An inverse-square point light at distance d_sv and angle gamma from the
/// view ray (along +z from the origin), in atmospheric media of length
/// d_vp with isotropic scattering beta.
fn airlight_scene(beta: f64, extinction: f64, i0: f64, d_sv: f64, gamma: f64, d_vp: f64) -> Scene {
    let mut m = Medium::empty();
    m.scattering = grey(beta);
    m.extinction_factor = extinction;
    let mut l = Light::point(Vec3::new(d_sv * gamma.sin(), 0.0, d_sv * gamma.cos()));
    l.inverse_square = true;
    l.media_attenuation = true;
    l.color = grey(i0);
    scene(
        z_ray(),
        Container::Atmosphere { depth: Some(d_vp) },
        vec![m],
        vec![l],
    )
}

#[test]
fn point_light_without_attenuation() {
    let mut rels = vec![];
    for &(sigma_s, d_sv, gamma, d_vp) in &[
        (0.3, 2.0, 1.0, 5.0),
        (1.0, 0.5, 2.5, 3.0),
        (0.02, 10.0, 0.05, 40.0),
    ] {
        let s = airlight_scene(sigma_s, 0.0, 1.7, d_sv, gamma, d_vp);
        let q = quad(&s);
        let exact = analytic::point_scatter_nonattenuating(sigma_s, 1.7, d_sv, gamma, d_vp);
        rels.push(check(
            "point, no attenuation",
            q.value[0],
            q.error[0],
            exact,
            16.0 * EPS * exact,
        ));
    }
    report("point light, no attenuation", &rels);
}

#[test]
fn airlight_sun_2005_on_four_geometries() {
    let mut rels = vec![];
    // (β, D_sv, γ, D_vp): light ahead and off-axis; light behind the
    // viewer; a thin, far light close to the ray; light abeam.
    for &(beta, d_sv, gamma, d_vp) in &[
        (0.5, 2.0, 1.0, 5.0),
        (1.3, 1.0, 2.5, 3.0),
        (0.05, 10.0, 0.3, 40.0),
        (2.0, 0.5, PI / 2.0, 2.0),
    ] {
        let s = airlight_scene(beta, 1.0, 2.0, d_sv, gamma, d_vp);
        let q = quad(&s);
        let (exact, err) = analytic::airlight(beta, 2.0, d_sv, gamma, d_vp);
        rels.push(check("airlight", q.value[0], q.error[0], exact, err));
        // The view transmittance of the homogeneous medium.
        let t = (-beta * d_vp).exp();
        rels.push(check(
            "airlight T",
            q.transmittance[0],
            q.transmittance_error[0],
            t,
            4.0 * EPS * t,
        ));
    }
    report("airlight (Sun et al. 2005)", &rels);
}

fn spot_at(z: f64, radius: f64, falloff: f64) -> Light {
    let mut l = Light::point(Vec3::new(0.0, 3.0, z));
    l.kind = mediabench::scene::LightKind::Spot {
        point_at: Vec3::new(0.0, 0.0, z),
        cos_radius: radius.to_radians().cos(),
        cos_falloff: falloff.to_radians().cos(),
        tightness: 0.0,
    };
    l
}

/// Harder scenes than the catalogue has yet: a spherical density in a
/// sphere, a 1e-3-wide Gaussian spike, checker steps under a spotlight,
/// 500 sinusoidal bands, noise at optical depth 1e3 lit from inside, a
/// 0.01° spotlight, a
/// 2e10 sky ray with an attenuated point light, eight spotlights in a
/// gradient, and two overlapping media (step and Henyey–Greenstein shell)
/// with a shadowless light.
fn stress_scenes() -> Vec<(&'static str, Scene)> {
    use mediabench::scene::Phase;
    let spot = spot_at;
    let mut cases: Vec<(&str, Scene)> = vec![];
    let mut m = Medium::empty();
    m.scattering = Rgb::new(0.5, 1.0, 2.0);
    m.densities.push(Density::new(Pattern::Spherical));
    let mut l = Light::point(Vec3::new(3.0, 0.0, 0.5));
    l.fade_distance = 1.0;
    l.fade_power = 2.0;
    cases.push((
        "spherical+point",
        scene(
            Ray {
                origin: Vec3::new(0.1, 0.0, -1.5),
                direction: Vec3::new(0.0, 0.0, 1.0),
            },
            Container::Sphere {
                center: Vec3::new(0.0, 0.0, 0.0),
                radius: 1.5,
            },
            vec![m],
            vec![l.clone()],
        ),
    ));
    let mut m = Medium::empty();
    m.emission = Rgb::new(1.0, 1.0, 1.0);
    m.absorption = Rgb::new(1.0, 2.0, 3.0);
    let mut d = Density::new(Pattern::Gaussian { width: 1e-3 });
    d.inverse = d.inverse.then_translate(Vec3::new(0.0, 0.0, 0.4137));
    m.densities.push(d);
    cases.push(("gauss spike", scene(z_ray(), slab(1.0), vec![m], vec![])));
    let mut m = Medium::empty();
    m.scattering = Rgb::new(0.5, 1.0, 2.0);
    let mut d = Density::new(Pattern::Checker { low: 0.1 });
    d.inverse = d.inverse.then_scale(Vec3::new(0.1, 0.1, 0.1));
    m.densities.push(d);
    cases.push((
        "checker+spot",
        scene(
            Ray {
                origin: Vec3::new(0.03, 0.07, 0.0),
                direction: Vec3::new(0.0, 0.0, 1.0),
            },
            slab(2.0),
            vec![m],
            vec![spot(1.0, 3.0, 8.0)],
        ),
    ));
    let mut m = Medium::empty();
    m.scattering = Rgb::new(0.2, 0.4, 0.8);
    m.emission = Rgb::new(0.1, 0.1, 0.1);
    m.densities.push(Density::new(Pattern::Bands {
        axis: Vec3::new(0.0, 0.0, 1.0),
        frequency: 50.0,
    }));
    cases.push((
        "bands 500 periods + point",
        scene(z_ray(), slab(10.0), vec![m], vec![l.clone()]),
    ));
    let mut m = Medium::empty();
    m.absorption = Rgb::new(1e3, 1e3, 1e3);
    m.scattering = Rgb::new(10.0, 20.0, 30.0);
    m.densities.push(Density::new(Pattern::Noise { seed: 4 }));
    // A light inside the container: POV-Ray applies no shadow attenuation
    // when the shadow ray reaches the light before the surface.
    let mut inner = Light::point(Vec3::new(0.05, 0.0, 0.002));
    inner.fade_distance = 0.1;
    inner.fade_power = 1.0;
    cases.push((
        "noise od 1e3 + inner light",
        scene(z_ray(), slab(1.0), vec![m], vec![inner]),
    ));
    let mut m = Medium::empty();
    m.scattering = Rgb::new(0.5, 1.0, 2.0);
    cases.push((
        "0.01 deg spot",
        scene(
            z_ray(),
            slab(1.0),
            vec![m.clone()],
            vec![spot(0.5, 0.005, 0.01)],
        ),
    ));
    let mut lm = Light::point(Vec3::new(1e3, 50.0, 5e3));
    lm.media_attenuation = true;
    let mut fog = Medium::empty();
    fog.scattering = Rgb::new(1e-4, 2e-4, 3e-4);
    cases.push((
        "sky fog + point attenuated",
        scene(
            z_ray(),
            Container::Atmosphere { depth: None },
            vec![fog.clone()],
            vec![lm],
        ),
    ));
    let mut m = Medium::empty();
    m.scattering = Rgb::new(0.05, 0.1, 0.2);
    let mut d = Density::new(Pattern::Gradient {
        vector: Vec3::new(0.0, 1.0, 1.0),
    });
    d.inverse = d.inverse.then_scale(Vec3::new(0.37, 0.37, 0.37));
    m.densities.push(d);
    let spots: Vec<Light> = (0..8).map(|k| spot(k as f64 + 0.5, 5.0, 5.0)).collect();
    cases.push((
        "spot8 in gradient",
        scene(z_ray(), slab(8.0), vec![m], spots),
    ));
    let mut a = Medium::empty();
    a.absorption = Rgb::new(0.3, 0.3, 0.3);
    a.emission = Rgb::new(0.2, 0.1, 0.0);
    a.densities.push(Density::new(Pattern::Step {
        min: Vec3::new(-1.0, -1.0, 0.3),
        max: Vec3::new(1.0, 1.0, 0.6),
    }));
    let mut b = Medium::empty();
    b.scattering = Rgb::new(0.4, 0.4, 0.4);
    b.phase = Phase::HenyeyGreenstein { eccentricity: 0.7 };
    b.densities.push(Density::new(Pattern::Shell {
        radius: 0.5,
        thickness: 0.1,
    }));
    let mut sl = Light::point(Vec3::new(-2.5, 1.0, 0.2));
    sl.shadowless = true;
    cases.push((
        "two media step+shell",
        scene(
            Ray {
                origin: Vec3::new(0.05, 0.0, 0.0),
                direction: Vec3::new(0.0, 0.0, 1.0),
            },
            slab(1.0),
            vec![a, b],
            vec![l.clone(), sl],
        ),
    ));
    cases
}

#[test]
fn monte_carlo_agrees_with_quadrature_on_stress_scenes() {
    // 1e5 samples each, seed 1; |z| ≤ 4 per channel (α = 6.3e-5 per
    // channel, about 1.7e-3 over the 27 channels). Every reference must
    // converge to the target accuracy.
    let physics = Physics::default();
    for (name, s) in stress_scenes() {
        let start = std::time::Instant::now();
        let r = truth(&s, &physics, &Settings::default()).unwrap();
        let took = start.elapsed();
        assert!(r.converged, "{name}: {r:?}");
        let mc = montecarlo::estimate(&s, &physics, 100_000, 1).unwrap();
        let z = mc.z_scores(&r);
        println!(
            "stress {name:<28} {:>9.3} ms  z = ({:+.2}, {:+.2}, {:+.2})",
            took.as_secs_f64() * 1e3,
            z[0],
            z[1],
            z[2]
        );
        assert!(z.iter().all(|z| z.abs() <= 4.0), "{name}: z = {z:?}");
    }
}

#[test]
fn monte_carlo_agrees_with_quadrature_on_every_catalogue_scene() {
    // 1e5 samples per scene, seed 2026. Each channel's |z| ≤ 4: per test a
    // two-sided α of 6.3e-5, family-wise about 1.3e-3 over the 21
    // channels of 7 scenes. With a relative standard error of 1e-3 to
    // 3e-3, a bias of about 0.4–1.2 % of the value is detectable.
    let physics = Physics::default();
    for s in catalogue::all().unwrap() {
        let r = truth(&s, &physics, &Settings::default()).unwrap();
        let mc = montecarlo::estimate(&s, &physics, 100_000, 2026).unwrap();
        let z = mc.z_scores(&r);
        let zt: Vec<f64> = (0..3)
            .map(|c| {
                let se = mc.transmittance_se[c];
                if se > 0.0 {
                    (mc.transmittance[c] - r.transmittance[c]) / se
                } else {
                    0.0
                }
            })
            .collect();
        println!(
            "MC vs quadrature {:<14} z = ({:+.2}, {:+.2}, {:+.2})  T z = ({:+.2}, {:+.2}, {:+.2})",
            s.name, z[0], z[1], z[2], zt[0], zt[1], zt[2]
        );
        for c in 0..3 {
            assert!(z[c].abs() <= 4.0, "{}: channel {c}: z = {}", s.name, z[c]);
            assert!(
                zt[c].abs() <= 4.0,
                "{}: transmittance {c}: z = {}",
                s.name,
                zt[c]
            );
            if mc.transmittance_se[c] == 0.0 {
                assert!(
                    (mc.transmittance[c] - r.transmittance[c]).abs() <= 1e-12 * r.transmittance[c]
                );
            }
        }
    }
}

#[test]
#[ignore = "1e7 Monte Carlo samples per scene: run with --ignored"]
fn monte_carlo_1e7_every_catalogue_scene() {
    // 1e7 samples, seed 7; |z| ≤ 4 as above (α 6.3e-5 per channel).
    let physics = Physics::default();
    for s in catalogue::all().unwrap() {
        let r = truth(&s, &physics, &Settings::default()).unwrap();
        let mc = montecarlo::estimate(&s, &physics, 10_000_000, 7).unwrap();
        let z = mc.z_scores(&r);
        println!(
            "MC 1e7 {:<14} rel.SE = ({:.1e}, {:.1e}, {:.1e})  z = ({:+.2}, {:+.2}, {:+.2})",
            s.name,
            mc.std_error[0] / r.value[0].abs().max(1e-300),
            mc.std_error[1] / r.value[1].abs().max(1e-300),
            mc.std_error[2] / r.value[2].abs().max(1e-300),
            z[0],
            z[1],
            z[2]
        );
        for c in 0..3 {
            assert!(z[c].abs() <= 4.0, "{}: channel {c}: z = {}", s.name, z[c]);
        }
    }
}

/// Splits a CSV field into (value, decimals).
fn parse_decimal(s: &str) -> (f64, i32) {
    let decimals = s.split('.').nth(1).map(|f| f.len() as i32).unwrap_or(0);
    (s.parse().unwrap(), decimals)
}

#[test]
fn oracle_scenes_match_the_exact_answers_in_index_csv() {
    let text = std::fs::read_to_string("tests/fixtures/oracle/index.csv").unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
    let (cs, cr) = (col("scene"), col("exact_r"));
    let mut seen = std::collections::BTreeSet::new();
    for line in lines {
        let f: Vec<&str> = line.split(',').collect();
        if !seen.insert(f[cs].to_string()) {
            continue;
        }
        let s = catalogue::get(f[cs]).unwrap().unwrap();
        let r = truth(&s, &Physics::of(ProfileId::Pov370), &Settings::default()).unwrap();
        for c in 0..3 {
            let (v, dec) = parse_decimal(f[cr + c]);
            // The CSV rounds to ~10 significant digits; values with few
            // decimals are exact.
            let tol = if dec <= 4 {
                1e-13
            } else {
                0.5 * 10f64.powi(-dec) * 1.0001
            };
            assert!(
                (r.value[c] - v).abs() <= tol,
                "{} channel {c}: reference {} vs index.csv {}",
                f[cs],
                r.value[c],
                v
            );
        }
        println!("oracle {:<14} {:?} ({})", f[cs], r.value, r.how);
    }
    assert_eq!(seen.len(), 5);
}

/// 1e6 single-sample draws per interval from the real sampler: pov-3.8
/// with double channels, method 1, samples 1,2 and a variance so large
/// that every interval stops at n = 1, so each stop event's mean is one
/// sample value x of that interval.
fn sampler_draws(s: &Scene, intervals: i64, n: usize, seed: u64) -> (Plan, Vec<Vec<[f64; 3]>>) {
    let cfg = MethodConfig::new(ProfileId::Pov38)
        .with_switch("float32", "false")
        .with("method", "1")
        .with("samples", "1,2")
        .with("variance", "1e30")
        .with("intervals", &intervals.to_string());
    let plan = Plan::new(s, &cfg).unwrap();
    let k = plan.intervals().len();
    let mut out = vec![Vec::with_capacity(n); k];
    let mut rng = Seeded::new(seed);
    let mut ws = mediabench::sampling::Workspace::new();
    for _ in 0..n {
        plan.estimate(&mut rng, &mut ws);
        let ev = ws.stop_events();
        assert_eq!(ev.len(), k);
        for e in ev {
            assert_eq!(e.n, 1);
            out[e.interval as usize].push(e.mean);
        }
    }
    (plan, out)
}

#[test]
fn per_interval_moments_match_1e6_sampler_draws() {
    // For each interval and channel: |sample mean − E| ≤ 4·√(Var/n) and
    // |sample variance − Var| ≤ 4·√((m4 − s⁴)/n), n = 1e6, seed 11. Two
    // two-sided tests per channel at α = 6.3e-5 each (normal
    // approximation). Constant media only, so POV-Ray's shadow estimate is
    // exact and the moments describe the sampler completely.
    let n = 1_000_000;
    let mut checked = 0;
    for (name, intervals) in [
        ("scatter_point", 3),
        ("spot1soft", 1),
        ("absemit", 2),
        ("grad", 4),
        ("version", 3),
    ] {
        let s = catalogue::get(name).unwrap().unwrap();
        let (plan, draws) = sampler_draws(&s, intervals, n, 11);
        let mom = moments::interval_moments(&s, &plan, &Settings::default()).unwrap();
        assert_eq!(mom.len(), draws.len());
        for (m, xs) in mom.iter().zip(&draws) {
            for c in 0..3 {
                let nn = xs.len() as f64;
                let mean = xs.iter().map(|x| x[c]).sum::<f64>() / nn;
                let var = xs.iter().map(|x| (x[c] - mean).powi(2)).sum::<f64>() / (nn - 1.0);
                let m4 = xs.iter().map(|x| (x[c] - mean).powi(4)).sum::<f64>() / nn;
                let se_mean = (m.variance[c] / nn).sqrt();
                let se_var = ((m4 - var * var).max(0.0) / nn).sqrt();
                let zm = if se_mean > 0.0 {
                    (mean - m.mean[c]) / se_mean
                } else {
                    0.0
                };
                let zv = if se_var > 0.0 {
                    (var - m.variance[c]) / se_var
                } else {
                    0.0
                };
                if se_mean == 0.0 {
                    assert!(
                        (mean - m.mean[c]).abs() <= 1e-12 * m.mean[c].abs() + 1e-300,
                        "{name} {c}"
                    );
                }
                assert!(
                    zm.abs() <= 4.0,
                    "{name} interval {} channel {c}: mean z {zm}",
                    m.interval
                );
                assert!(
                    zv.abs() <= 4.0,
                    "{name} interval {} channel {c}: variance z {zv}",
                    m.interval
                );
                if c == 0 {
                    println!(
                        "moments {name:<14} interval {} lit={} E={:.6e} Var={:.6e}  z(mean)={zm:+.2} z(var)={zv:+.2}",
                        m.interval, m.lit, m.mean[c], m.variance[c]
                    );
                }
                checked += 1;
            }
        }
    }
    assert!(checked >= 30);
}

#[test]
fn moments_of_strata_recombine() {
    // Method 2's strata: the mean of the stratum means is the interval
    // mean, and Var = mean of stratum variances + variance of the means.
    let s = catalogue::get("scatter_point").unwrap().unwrap();
    let m = Model::new(&s, &Physics::default()).unwrap();
    let q = Quadrature::new(&m, Settings::default());
    let spec = mediabench::sampling::intervals::IntervalSpec {
        lit: true,
        s0: 0.0,
        s1: 1.0,
        ds: 1.0,
    };
    let whole = moments::moments_on(&q, 0, &spec, 0.0, 1.0);
    let parts: Vec<_> = (0..4)
        .map(|j| moments::moments_on(&q, 0, &spec, j as f64 / 4.0, (j + 1) as f64 / 4.0))
        .collect();
    for c in 0..3 {
        let mean = parts.iter().map(|p| p.mean[c]).sum::<f64>() / 4.0;
        let within = parts.iter().map(|p| p.variance[c]).sum::<f64>() / 4.0;
        let between = parts
            .iter()
            .map(|p| (p.mean[c] - mean).powi(2))
            .sum::<f64>()
            / 4.0;
        assert!((mean - whole.mean[c]).abs() <= 1e-12 * whole.mean[c]);
        assert!((within + between - whole.variance[c]).abs() <= 1e-9 * whole.variance[c]);
    }
}

#[test]
fn stiff_and_extreme_cases_stay_finite_and_accurate() {
    let settings = Settings::default();
    // Optical depth 1e6 with emission, through the quadrature.
    let mut m = Medium::empty();
    m.absorption = grey(1e6);
    m.emission = grey(3.0);
    let s = scene(z_ray(), slab(1.0), vec![m], vec![]);
    let q = Quadrature::new(&Model::new(&s, &Physics::default()).unwrap(), settings).run();
    let exact = analytic::emit_absorb(3.0, 1e6, 1.0);
    assert!((q.value[0] - exact).abs() <= 1e-10 * exact, "{:?}", q);
    assert_eq!(q.transmittance[0], 0.0);
    // The same with a light, so the quadrature must resolve e^{−1e6 x}.
    let mut m = Medium::empty();
    m.scattering = grey(1e6);
    m.emission = grey(3.0);
    let mut l = Light::point(Vec3::new(3.0, 0.0, 0.5));
    l.fade_distance = 1.0;
    l.fade_power = 2.0;
    let s = scene(z_ray(), slab(1.0), vec![m], vec![l]);
    let r = truth(&s, &Physics::default(), &settings).unwrap();
    assert!(
        r.converged && r.value.iter().all(|v| v.is_finite()),
        "{r:?}"
    );
    assert!((r.value[0] - exact).abs() <= 1e-9 * exact, "{r:?}");
    // Densities of 1e-300, emission 1e30, lengths 1e-9.
    for &(dens, e, len) in &[
        (1e-300, 1.0, 1.0),
        (1.0, 1e30, 1.0),
        (1.0, 1.0, 1e-9),
        (1e-12, 1e30, 1e-9),
    ] {
        let mut d = Density::new(Pattern::Linear {
            axis: Vec3::new(0.0, 0.0, 1.0),
            offset: 1.0,
            slope: 0.5 / len,
        });
        d.color = grey(dens);
        let mut m = Medium::empty();
        m.absorption = grey(2.0);
        m.emission = grey(e);
        m.densities.push(d);
        let s = scene(z_ray(), slab(len), vec![m], vec![]);
        let r = truth(&s, &Physics::default(), &settings).unwrap();
        assert!(
            r.value.iter().chain(&r.error).all(|v| v.is_finite()),
            "{r:?}"
        );
        assert!(r.converged, "{dens} {e} {len}: {r:?}");
        // Without absorption effects (tiny τ) L ≈ e·dens·1.25·len.
        let approx = e * dens * 1.25 * len;
        if dens * len < 1e-9 {
            assert!(
                (r.value[0] - approx).abs() <= 1e-8 * approx,
                "{r:?} {approx}"
            );
        }
    }
}

#[test]
fn a_gradient_on_a_2e10_sky_ray_is_summed_by_period() {
    // gradient z on a sky ray along +z from the origin: density frac(z).
    // Emission only: L = e·D/2 exactly (D = 2e10 is an integer).
    // Emission e and absorption s: each period gives (e/s)(1 − e^{−s/2})
    // and decays by e^{−s/2}, so L = (e/s)(1 − e^{−Ns/2}) → e/s.
    for &(absorb, e) in &[(0.0, 0.3), (0.8, 0.3), (1e-9, 2.0)] {
        let mut m = Medium::empty();
        m.absorption = grey(absorb);
        m.emission = grey(e);
        m.densities.push(Density::new(Pattern::Gradient {
            vector: Vec3::new(0.0, 0.0, 1.0),
        }));
        let s = scene(
            z_ray(),
            Container::Atmosphere { depth: None },
            vec![m],
            vec![],
        );
        let start = std::time::Instant::now();
        let r = truth(&s, &Physics::default(), &Settings::default()).unwrap();
        let d = 2e10;
        let exact = if absorb == 0.0 {
            e * d / 2.0
        } else {
            e / absorb * (-(-d * absorb / 2.0).exp_m1())
        };
        let rel = (r.value[0] - exact).abs() / exact;
        println!(
            "sky gradient s={absorb:e}: {:e} vs {:e} rel {rel:.1e} ({:?}) {}",
            r.value[0],
            exact,
            start.elapsed(),
            r.note
        );
        assert!(rel <= 1e-10, "{r:?} vs {exact}");
        assert!(
            (r.value[0] - exact).abs() <= r.error[0] + 8.0 * EPS * exact,
            "{r:?}"
        );
        assert!(r.note.contains("periodic"), "{}", r.note);
        assert!(start.elapsed().as_secs_f64() < 1.0);
    }
}

#[test]
fn an_irregular_density_on_a_sky_ray_is_bounded_honestly() {
    // Noise has one breakpoint per lattice plane: 2e10 of them. The
    // quadrature stops at the break limit and bounds the rest; with
    // absorption the bound is negligible.
    let mut m = Medium::empty();
    m.absorption = grey(1.0);
    m.emission = grey(1.0);
    m.densities.push(Density::new(Pattern::Noise { seed: 3 }));
    let ray = Ray {
        origin: Vec3::new(0.3, 0.4, 0.0),
        direction: Vec3::new(0.0, 0.0, 1.0),
    };
    let s = scene(ray, Container::Atmosphere { depth: None }, vec![m], vec![]);
    let r = truth(&s, &Physics::default(), &Settings::default()).unwrap();
    assert!(r.converged, "{r:?}");
    assert!(r.note.contains("bounded"), "{}", r.note);
    let mc = montecarlo::estimate(&s, &Physics::default(), 20_000, 5).unwrap();
    let z = mc.z_scores(&r);
    // α = 6.3e-5 per channel, as above.
    assert!(z.iter().all(|z| z.abs() <= 4.0), "{z:?} {r:?} {mc:?}");
}

#[test]
fn physics_switches_change_the_truth_and_estimator_switches_do_not() {
    // A shadowless light scatters only under shadowless_scatter, and then
    // without a shadow test.
    let mut s = catalogue::get("scatter_point").unwrap().unwrap();
    s.lights[0].shadowless = true;
    let off = truth(&s, &Physics::default(), &Settings::default()).unwrap();
    assert_eq!(off.value, [0.0; 3]);
    let ph = Physics {
        shadowless_scatter: true,
        ..Physics::default()
    };
    let on = truth(&s, &ph, &Settings::default()).unwrap();
    let base = truth(
        &catalogue::get("scatter_point").unwrap().unwrap(),
        &Physics::default(),
        &Settings::default(),
    )
    .unwrap();
    for c in 0..3 {
        assert!(on.value[c] > base.value[c]);
    }
    // Phase mixes: two media, one Rayleigh; average vs weighted vs 3.6's
    // per-list division.
    let mut s = catalogue::get("spot1soft").unwrap().unwrap();
    let mut m2 = s.media[0].clone();
    m2.phase = Phase::Rayleigh;
    m2.scattering = Rgb::new(0.1, 0.2, 0.3);
    // Same list as the first: 3.6 divides by 1 list, 3.7+ by 2 media.
    m2.list = 0;
    s.media.push(m2);
    let mut values = vec![];
    for mix in [PhaseMix::Average, PhaseMix::PerList, PhaseMix::Weighted] {
        let ph = Physics {
            phase_mix: mix,
            ..Physics::default()
        };
        let r = truth(&s, &ph, &Settings::default()).unwrap();
        // Each against Monte Carlo (1e5, seed 3; α 6.3e-5 per channel).
        let mc = montecarlo::estimate(&s, &ph, 100_000, 3).unwrap();
        assert!(mc.z_scores(&r).iter().all(|z| z.abs() <= 4.0), "{mix:?}");
        values.push(r.value);
    }
    assert_ne!(values[0], values[1]);
    assert_ne!(values[0], values[2]);
    // Every profile's physics gives a reference; pov-3.7.0 and pov-3.8
    // share theirs.
    let s = catalogue::get("spot8").unwrap().unwrap();
    let a = truth(&s, &Physics::of(ProfileId::Pov370), &Settings::default()).unwrap();
    let b = truth(&s, &Physics::of(ProfileId::Pov38), &Settings::default()).unwrap();
    assert_eq!(a, b);
}

#[test]
fn soft_spot_edges_and_cylinder_lights_against_monte_carlo() {
    // A tight spotlight and a soft cylinder light crossing a gradient
    // medium, self-shadowed: the shadow rays cross density wraps too.
    // α = 6.3e-5 per channel (1e5 samples, seed 9).
    let mut m = Medium::empty();
    m.scattering = Rgb::new(0.3, 0.6, 1.2);
    m.absorption = grey(0.1);
    let mut d = Density::new(Pattern::Gradient {
        vector: Vec3::new(0.3, 1.0, 1.0),
    });
    d.inverse = d.inverse.then_scale(Vec3::new(0.7, 0.7, 0.7));
    m.densities.push(d);
    let mut spot = Light::point(Vec3::new(0.0, 3.0, 1.0));
    spot.kind = mediabench::scene::LightKind::Spot {
        point_at: Vec3::new(0.0, 0.0, 1.0),
        cos_radius: 3f64.to_radians().cos(),
        cos_falloff: 9f64.to_radians().cos(),
        tightness: 5.0,
    };
    let mut cyl = Light::point(Vec3::new(-3.0, 0.0, 1.6));
    cyl.kind = mediabench::scene::LightKind::Cylinder {
        point_at: Vec3::new(0.0, 0.0, 1.6),
        radius: 0.1,
        falloff: 0.3,
        tightness: 1.0,
    };
    cyl.color = Rgb::new(0.5, 0.4, 0.3);
    let s = scene(z_ray(), slab(2.0), vec![m], vec![spot, cyl]);
    let r = truth(&s, &Physics::default(), &Settings::default()).unwrap();
    assert!(r.converged, "{r:?}");
    let mc = montecarlo::estimate(&s, &Physics::default(), 100_000, 9).unwrap();
    let z = mc.z_scores(&r);
    println!("spot+cylinder in a gradient: {:?} z {:?}", r.value, z);
    assert!(z.iter().all(|z| z.abs() <= 4.0), "{z:?}");
}

#[test]
fn the_cache_returns_bit_identical_values_and_never_a_stale_one() {
    let dir = std::env::temp_dir().join(format!("mediabench-ref-cache-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let cache = Cache::new(&dir);
    let physics = Physics::default();
    let settings = Settings::default();
    let s = catalogue::get("spot1soft").unwrap().unwrap();
    let first = describe(&s, &physics, &settings, Some(&cache)).unwrap();
    assert!(!first.cached);
    let second = describe(&s, &physics, &settings, Some(&cache)).unwrap();
    assert!(second.cached);
    assert_eq!(first.reference, second.reference);
    for c in 0..3 {
        assert_eq!(
            first.reference.value[c].to_bits(),
            second.reference.value[c].to_bits()
        );
    }
    // A changed scene, changed physics or changed settings miss.
    let mut changed = s.clone();
    changed.media[0].scattering.0[1] = 1.0 + 1e-15;
    let third = describe(&changed, &physics, &settings, Some(&cache)).unwrap();
    assert!(!third.cached);
    assert_ne!(third.reference.value, first.reference.value);
    let mut ph = physics;
    ph.sky_depth = 1e7;
    assert!(!describe(&s, &ph, &settings, Some(&cache)).unwrap().cached);
    assert!(
        !describe(&s, &physics, &Settings::tight(), Some(&cache))
            .unwrap()
            .cached
    );
    // An entry whose key text differs (a hash collision, or a tampered
    // file) is ignored even under the right file name.
    let key = Key::new(&changed, &physics, &settings);
    let path = cache.path(&key);
    let text = std::fs::read_to_string(&path).unwrap();
    let forged = text.replacen("mediabench ", "mediabench-other ", 1);
    std::fs::write(&path, forged).unwrap();
    assert!(cache.get(&key).is_none());
    assert!(
        !describe(&changed, &physics, &settings, Some(&cache))
            .unwrap()
            .cached
    );
    // The key is stable: the same inputs give the same hash.
    assert_eq!(
        Key::new(&s, &physics, &settings),
        Key::new(&s.clone(), &physics, &settings)
    );
    let table = format_table(&[first, third]);
    assert!(table.contains("spot1soft") && table.contains("quadrature"));
    println!("{table}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_lit_gradient_on_a_sky_ray_is_bounded_past_the_break_limit() {
    // Isotropic scattering σ_s and absorption σ_a scaled by one gradient
    // density on a 2e10 sky ray, a white point light without fade and
    // without media attenuation: S = σ_s·1, so L = σ_s/(σ_s+σ_a)·(1 − T(D))
    // for any density profile. The light window spans the whole ray, so no
    // periodic far field applies: the quadrature integrates to the break
    // limit and bounds the rest.
    for &(sa, atten) in &[(0.0, false), (1e-3, false), (1e-3, true)] {
        let mut m = Medium::empty();
        m.scattering = Rgb::new(0.01, 0.02, 0.03);
        m.absorption = grey(sa);
        m.densities.push(Density::new(Pattern::Gradient {
            vector: Vec3::new(0.0, 0.0, 1.0),
        }));
        let mut l = Light::point(Vec3::new(2.0, 1.0, 3.0));
        l.media_attenuation = atten;
        let s = scene(
            z_ray(),
            Container::Atmosphere { depth: None },
            vec![m],
            vec![l],
        );
        let start = std::time::Instant::now();
        let r = truth(&s, &Physics::default(), &Settings::default()).unwrap();
        println!(
            "lit sky gradient σ_a={sa:e} attenuated={atten}: {:?} ±{:?} in {:?}",
            r.value,
            r.error,
            start.elapsed()
        );
        assert!(r.converged, "{r:?}");
        assert!(r.note.contains("bounded"), "{}", r.note);
        if !atten {
            for (c, ss) in [0.01, 0.02, 0.03].into_iter().enumerate() {
                let exact = ss / (ss + sa);
                assert!(
                    (r.value[c] - exact).abs() <= 1e-10 * exact,
                    "{c}: {} vs {exact}",
                    r.value[c]
                );
                assert!((r.value[c] - exact).abs() <= r.error[c] + 8.0 * EPS * exact);
            }
        } else {
            // Attenuated shadows make it darker.
            assert!(r.value[0] < 0.01 / (0.01 + sa));
        }
    }
}
