//! References: closed forms against the quadrature, error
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
use mediabench::scene::density::{
    Bands, Checker, Exponential, Gaussian, Gradient, Linear, Noise, Shell, Spherical, Step,
};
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
    // The estimate bounds the error, and it is tight enough to use: an
    // estimate far above the 1e-12 the quadrature reaches would pass the
    // bound above while telling a reader nothing.
    assert!(
        got_err <= 1e-10 * exact.abs() + 1e-13,
        "{label}: error estimate {got_err:e} for a value {exact:e}"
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
        m.densities.push(Density::new(Pattern::Linear(Linear {
            axis: Vec3::new(0.0, 0.0, 1.0),
            offset: a,
            slope: b,
        })));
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
        m.densities
            .push(Density::new(Pattern::Exponential(Exponential {
                axis: Vec3::new(0.0, 0.0, 1.0),
                height: h,
            })));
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
        m.densities
            .push(Density::new(Pattern::Exponential(Exponential {
                axis: Vec3::new(0.0, 1.0, 0.0),
                height: h,
            })));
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
        let mut d = Density::new(Pattern::Gradient(Gradient::new(Vec3::new(0.0, 0.0, 1.0))));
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
    m.densities
        .push(Density::new(Pattern::Spherical(Spherical)));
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
    let mut d = Density::new(Pattern::Gaussian(Gaussian { width: 1e-3 }));
    d.inverse = d.inverse.then_translate(Vec3::new(0.0, 0.0, 0.4137));
    m.densities.push(d);
    cases.push(("gauss spike", scene(z_ray(), slab(1.0), vec![m], vec![])));
    let mut m = Medium::empty();
    m.scattering = Rgb::new(0.5, 1.0, 2.0);
    let mut d = Density::new(Pattern::Checker(Checker { low: 0.1 }));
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
    m.densities.push(Density::new(Pattern::Bands(Bands {
        axis: Vec3::new(0.0, 0.0, 1.0),
        frequency: 50.0,
    })));
    cases.push((
        "bands 500 periods + point",
        scene(z_ray(), slab(10.0), vec![m], vec![l.clone()]),
    ));
    let mut m = Medium::empty();
    m.absorption = Rgb::new(1e3, 1e3, 1e3);
    m.scattering = Rgb::new(10.0, 20.0, 30.0);
    m.densities
        .push(Density::new(Pattern::Noise(Noise { seed: 4 })));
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
    let mut d = Density::new(Pattern::Gradient(Gradient::new(Vec3::new(0.0, 1.0, 1.0))));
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
    a.densities.push(Density::new(Pattern::Step(Step {
        min: Vec3::new(-1.0, -1.0, 0.3),
        max: Vec3::new(1.0, 1.0, 0.6),
    })));
    let mut b = Medium::empty();
    b.scattering = Rgb::new(0.4, 0.4, 0.4);
    b.phase = Phase::HenyeyGreenstein { eccentricity: 0.7 };
    b.densities.push(Density::new(Pattern::Shell(Shell {
        radius: 0.5,
        thickness: 0.1,
    })));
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

/// A per-scene seed: `base` mixed with an FNV-1a hash of the name, so that
/// scenes of the same structure do not share one random stream (their
/// z-scores would be correlated, and the family-wise α below assumes
/// independent tests).
fn scene_seed(base: u64, name: &str) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    for b in name.bytes() {
        h = (h ^ b as u64).wrapping_mul(0x0100_0000_01b3);
    }
    base ^ h
}

/// One scene's Monte Carlo check: the estimate, its z-scores for L and
/// for T(0, D), and the largest relative standard error over channels.
struct McCheck {
    name: String,
    z: [f64; 3],
    zt: [f64; 3],
    rel_se: f64,
    secs: f64,
}

/// Runs `n` Monte Carlo samples of `s` and compares them with the
/// reference, which must have converged. |z| ≤ 4 on every channel of L
/// and of T is asserted by the caller.
fn mc_check(s: &Scene, n: u64, base: u64) -> McCheck {
    let physics = Physics::default();
    let r = truth(s, &physics, &Settings::default()).unwrap();
    assert!(r.converged, "{}: {r:?}", s.name);
    let start = std::time::Instant::now();
    let mc = montecarlo::estimate(s, &physics, n, scene_seed(base, &s.name)).unwrap();
    let secs = start.elapsed().as_secs_f64();
    let z = mc.z_scores(&r);
    let zt: [f64; 3] = std::array::from_fn(|c| {
        let se = mc.transmittance_se[c];
        let d = mc.transmittance[c] - r.transmittance[c];
        if se > 0.0 {
            d / se
        } else {
            // Exact tracking (constant media): the estimate is T itself.
            assert!(d.abs() <= 1e-12 * r.transmittance[c], "{}: T {c}", s.name);
            0.0
        }
    });
    let rel_se = (0..3)
        .map(|c| mc.std_error[c] / r.value[c].abs().max(1e-300))
        .fold(0.0, f64::max);
    McCheck {
        name: s.name.clone(),
        z,
        zt,
        rel_se,
        secs,
    }
}

fn assert_mc(c: &McCheck) {
    for k in 0..3 {
        assert!(
            c.z[k].abs() <= 4.0,
            "{}: channel {k}: z = {}",
            c.name,
            c.z[k]
        );
        assert!(
            c.zt[k].abs() <= 4.0,
            "{}: transmittance {k}: z = {}",
            c.name,
            c.zt[k]
        );
    }
}

#[test]
fn monte_carlo_agrees_with_quadrature_on_every_catalogue_scene() {
    // Every catalogue scene (33 when written), 1e5 samples each, seed
    // scene_seed(2026, name). Each channel's |z| ≤ 4 for L and for T(0, D):
    // a two-sided α of 6.3e-5 per test, family-wise about 1.2e-2 over the
    // 198 tests (T's z is 0 by construction in constant media, where the
    // tracking is exact). A relative bias b is detected with probability
    // ≈ 1/2 when b = 4·rel.SE and ≈ 0.98 when b = 6·rel.SE: the line
    // printed per scene gives 4·rel.SE. At 1e5 samples rel.SE is below
    // 5e-3 on every scene (≤ 2 % detectable), and 0 where the estimator is
    // exact (emit).
    let scenes = catalogue::all().unwrap();
    assert!(scenes.len() >= 33, "{} scenes", scenes.len());
    let start = std::time::Instant::now();
    for s in &scenes {
        let c = mc_check(s, 100_000, 2026);
        println!(
            "MC 1e5 {:<14} {:>7.1} ms  rel.SE {:.1e} (detectable bias {:.1e})  z = ({:+.2}, {:+.2}, {:+.2})  T z = ({:+.2}, {:+.2}, {:+.2})",
            c.name,
            c.secs * 1e3,
            c.rel_se,
            4.0 * c.rel_se,
            c.z[0],
            c.z[1],
            c.z[2],
            c.zt[0],
            c.zt[1],
            c.zt[2]
        );
        assert!(c.rel_se <= 5e-3, "{}: rel.SE {:e}", c.name, c.rel_se);
        assert_mc(&c);
    }
    println!(
        "MC 1e5: {} scenes in {:.2} s",
        scenes.len(),
        start.elapsed().as_secs_f64()
    );
}

#[test]
#[ignore = "1e7 Monte Carlo samples per scene: run with --ignored"]
fn monte_carlo_1e7_every_catalogue_scene() {
    // 1e7 samples per catalogue scene, seed scene_seed(7, name); |z| ≤ 4 as
    // above (α 6.3e-5 per test). Detectable bias: 4·rel.SE, printed (about
    // 10× smaller than at 1e5). Scenes run on every available core.
    let scenes = catalogue::all().unwrap();
    assert!(scenes.len() >= 33, "{} scenes", scenes.len());
    let threads = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1);
    let next = std::sync::atomic::AtomicUsize::new(0);
    let start = std::time::Instant::now();
    let mut checks: Vec<McCheck> = std::thread::scope(|sc| {
        let handles: Vec<_> = (0..threads)
            .map(|_| {
                sc.spawn(|| {
                    let mut out = Vec::new();
                    loop {
                        let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        let Some(s) = scenes.get(i) else { break };
                        out.push((i, mc_check(s, 10_000_000, 7)));
                    }
                    out
                })
            })
            .collect();
        let mut all: Vec<(usize, McCheck)> = handles
            .into_iter()
            .flat_map(|h| h.join().unwrap())
            .collect();
        all.sort_by_key(|x| x.0);
        all.into_iter().map(|x| x.1).collect()
    });
    let mut zmax = 0.0f64;
    for c in &checks {
        println!(
            "MC 1e7 {:<14} {:>8.2} s  rel.SE {:.1e} (detectable bias {:.1e})  z = ({:+.2}, {:+.2}, {:+.2})  T z = ({:+.2}, {:+.2}, {:+.2})",
            c.name,
            c.secs,
            c.rel_se,
            4.0 * c.rel_se,
            c.z[0],
            c.z[1],
            c.z[2],
            c.zt[0],
            c.zt[1],
            c.zt[2]
        );
        zmax =
            c.z.iter()
                .chain(c.zt.iter())
                .fold(zmax, |m, z| m.max(z.abs()));
    }
    println!(
        "MC 1e7: {} scenes in {:.1} s on {threads} threads, max |z| = {zmax:.2}",
        checks.len(),
        start.elapsed().as_secs_f64()
    );
    for c in checks.drain(..) {
        assert_mc(&c);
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
        let mut d = Density::new(Pattern::Linear(Linear {
            axis: Vec3::new(0.0, 0.0, 1.0),
            offset: 1.0,
            slope: 0.5 / len,
        }));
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
        m.densities
            .push(Density::new(Pattern::Gradient(Gradient::new(Vec3::new(
                0.0, 0.0, 1.0,
            )))));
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
        // Its time (goal: well under a second) is measured by `cargo bench
        // --bench reference` (reference-sky-gradient), not asserted here.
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
    m.densities
        .push(Density::new(Pattern::Noise(Noise { seed: 3 })));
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
    let mut d = Density::new(Pattern::Gradient(Gradient::new(Vec3::new(0.3, 1.0, 1.0))));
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
        m.densities
            .push(Density::new(Pattern::Gradient(Gradient::new(Vec3::new(
                0.0, 0.0, 1.0,
            )))));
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

#[test]
fn sky_matches_its_closed_form_under_both_sky_depths() {
    // The catalogue's sky: a height fog ρ = e^{−y/50} on the ray
    // y = 0.5·t (so ρ = e^{−t/100}), absorption σ and emission ε per
    // channel, no lights, depth 2e10 (3.7+) or 1e7 (3.6). With
    // τ(D) = σ·100·(1 − e^{−D/100}), L = (ε/σ)(1 − e^{−τ(D)}):
    // (0.0906346, 0.1036727, 0.1236300). The reference was once 0 ± 0
    // here: every node of [0, 2e10] fell where the fog had underflowed.
    let s = catalogue::get("sky").unwrap().unwrap();
    let (sig, eps) = ([0.002, 0.003, 0.004], [0.001, 0.0012, 0.0015]);
    let mut rels = vec![];
    for profile in [ProfileId::Pov38, ProfileId::Pov361] {
        let physics = Physics::of(profile);
        let m = Model::new(&s, &physics).unwrap();
        assert_eq!(m.depth, physics.sky_depth);
        for settings in [Settings::default(), Settings::tight()] {
            let r = Quadrature::new(&m, settings).run();
            assert!(r.converged, "{profile:?}: {r:?}");
            for c in 0..3 {
                let tau = analytic::optical_depth_height_fog(sig[c], 0.0, 50.0, 0.0, 0.5, m.depth);
                let t = (-tau).exp();
                let l = eps[c] / sig[c] * -(-tau).exp_m1();
                assert!(r.error[c] > 0.0, "{profile:?} {c}: {r:?}");
                let tol = 2.0 * settings.rel_tol * l;
                assert!(
                    (r.value[c] - l).abs() <= tol,
                    "{profile:?} {c}: {r:?} vs {l}"
                );
                assert!(
                    (r.value[c] - l).abs() <= r.error[c] + 8.0 * EPS * l * (1.0 + tau),
                    "{profile:?} {c}: error {:e} does not bound {:e}",
                    r.error[c],
                    (r.value[c] - l).abs()
                );
                assert!((r.transmittance[c] - t).abs() <= r.transmittance_error[c] + 8.0 * EPS);
                if settings == Settings::tight() {
                    rels.push(check(
                        "sky",
                        r.value[c],
                        r.error[c],
                        l,
                        8.0 * EPS * l * (1.0 + tau),
                    ));
                }
            }
        }
    }
    report("sky (height fog on 2e10/1e7)", &rels);
}

/// Unlit and lit rays whose features are easy to step over: a fog layer
/// 100 units thick on a 2e10 sky ray without absorption (so the optical
/// depth pass sees nothing), a Gaussian of width 0.01 at 300 along a sky
/// ray, a 0.01° spot on an otherwise dark box, and a thin exponential
/// layer lit by a point light. Each has a closed form or a converged
/// reference with every breakpoint.
fn hidden_feature_scenes() -> Vec<(&'static str, Scene)> {
    let sky = Container::Atmosphere { depth: None };
    let mut v = vec![];
    let mut fog = Medium::empty();
    fog.emission = Rgb::new(0.001, 0.002, 0.003);
    fog.densities
        .push(Density::new(Pattern::Exponential(Exponential {
            axis: Vec3::new(0.0, 0.0, 1.0),
            height: 100.0,
        })));
    v.push((
        "emitting fog, no absorption",
        scene(z_ray(), sky.clone(), vec![fog], vec![]),
    ));
    let mut spike = Medium::empty();
    spike.emission = grey(2.0);
    spike.absorption = grey(0.5);
    let mut d = Density::new(Pattern::Gaussian(Gaussian { width: 0.01 }));
    d.inverse = d.inverse.then_translate(Vec3::new(0.0, 0.0, 300.0));
    spike.densities.push(d);
    v.push((
        "gaussian 0.01 at 300",
        scene(z_ray(), sky.clone(), vec![spike], vec![]),
    ));
    let mut lit = Medium::empty();
    lit.scattering = Rgb::new(0.5, 1.0, 2.0);
    v.push((
        "0.01 deg spot",
        scene(
            z_ray(),
            slab(1.0),
            vec![lit.clone()],
            vec![spot_at(0.5, 0.005, 0.01)],
        ),
    ));
    let mut layer = Medium::empty();
    layer.scattering = Rgb::new(0.3, 0.2, 0.1);
    layer.absorption = grey(0.05);
    layer
        .densities
        .push(Density::new(Pattern::Exponential(Exponential {
            axis: Vec3::new(0.0, 0.0, 1.0),
            height: 0.01,
        })));
    v.push((
        "lit exponential layer",
        scene(
            z_ray(),
            sky,
            vec![layer],
            vec![Light::point(Vec3::new(1.0, 0.0, 0.5))],
        ),
    ));
    v
}

#[test]
fn an_error_bound_stays_honest_when_the_nodes_miss_a_feature() {
    // The guard against features between the nodes, on its own: every
    // catalogue scene and every hidden-feature scene integrated over
    // [0, D] with no breakpoint at all (no density features, no light
    // windows, cones or decay scales). The result must still be bounded
    // by its error estimate, |Q − L| ≤ error + error(L) + 8 ulp, against
    // the reference computed with every breakpoint (and, for the emitting
    // fog, its closed form (ε·100)(1 − e^{−D/100})). Without the guard the
    // sky and the 0.01° spot came out 0 ± 0.
    let physics = Physics::default();
    let mut cases: Vec<(String, Scene)> = catalogue::all()
        .unwrap()
        .into_iter()
        .map(|s| (s.name.clone(), s))
        .collect();
    cases.extend(
        hidden_feature_scenes()
            .into_iter()
            .map(|(n, s)| (n.to_string(), s)),
    );
    for (name, s) in &cases {
        let m = Model::new(s, &physics).unwrap();
        // The reference with every breakpoint (a closed form where there
        // is one).
        let full = truth(s, &physics, &Settings::default()).unwrap();
        assert!(full.converged, "{name}: {full:?}");
        let q = Quadrature::new(&m, Settings::default());
        let bare = q.integrate_range(&[0.0, m.depth], [0.0; 3], 1e-10, 1e-14);
        for c in 0..3 {
            let diff = (bare.value[c] - full.value[c]).abs();
            assert!(
                diff <= bare.error[c] + full.error[c] + 8.0 * EPS * full.value[c].abs(),
                "{name} channel {c}: no-breakpoint value {:e} ± {:e} vs {:e} ± {:e}",
                bare.value[c],
                bare.error[c],
                full.value[c],
                full.error[c]
            );
            if full.value[c] != 0.0 {
                assert!(bare.error[c] > 0.0, "{name} {c}: a zero error bound");
            }
        }
        println!(
            "no breakpoints {name:<28} rel.err {:.1e} (bound {:.1e}) converged={} elements={}",
            (0..3)
                .map(|c| (bare.value[c] - full.value[c]).abs() / full.value[c].abs().max(1e-300))
                .fold(0.0, f64::max),
            (0..3)
                .map(|c| bare.error[c] / full.value[c].abs().max(1e-300))
                .fold(0.0, f64::max),
            bare.converged,
            bare.elements
        );
    }
    // The emitting fog against its closed form, with its breakpoints.
    let (_, fog) = &hidden_feature_scenes()[0];
    let r = truth(fog, &physics, &Settings::tight()).unwrap();
    for (c, e) in [0.001, 0.002, 0.003].into_iter().enumerate() {
        let exact = e * 100.0 * -(-2e10f64 / 100.0).exp_m1();
        check(
            "emitting fog",
            r.value[c],
            r.error[c],
            exact,
            4.0 * EPS * exact,
        );
    }
}

#[test]
fn every_catalogue_scene_converges_at_the_default_settings() {
    // Under the physics of pov-3.8 (sky depth 2e10) and pov-3.6.1 (1e7,
    // the 3.6 division by media lists). Times are printed; the goal, a
    // median of 10 ms or less, is measured by `cargo bench --bench
    // reference`, never asserted in a correctness test.
    for profile in [ProfileId::Pov38, ProfileId::Pov361] {
        let physics = Physics::of(profile);
        let mut times = vec![];
        for s in catalogue::all().unwrap() {
            let start = std::time::Instant::now();
            let r = truth(&s, &physics, &Settings::default()).unwrap();
            let t = start.elapsed().as_secs_f64() * 1e3;
            times.push(t);
            assert!(r.converged, "{profile:?} {}: {r:?}", s.name);
            assert!(r.value.iter().chain(r.error.iter()).all(|v| v.is_finite()));
            println!(
                "reference {profile:?} {:<14} {:>8.3} ms  {}  rel.err {:.1e}",
                s.name,
                t,
                r.how,
                (0..3)
                    .map(|c| r.error[c] / r.value[c].abs().max(1e-300))
                    .fold(0.0, f64::max)
            );
        }
        times.sort_by(f64::total_cmp);
        let median = times[times.len() / 2];
        println!(
            "reference {profile:?}: median {median:.3} ms, max {:.3} ms",
            times[times.len() - 1]
        );
    }
}

#[test]
fn per_interval_moments_work_for_every_catalogue_scene() {
    // The coverage study asks for the moments of every stop event's
    // interval: every catalogue scene × pov-3.8 and corrected × methods 1
    // and 2, at POV-Ray's defaults, at the 3.6 documentation's (intervals
    // 10, samples 1) and at samples 2,16. Each must be finite, within its
    // tolerance (mean: 2·max(rel·|E|, abs); variance: 2·max(rel·Var, abs²)
    // plus the mean's error squared), and the variance non-negative. For
    // method 2 the strata of its minimum samples are checked too, and they
    // must recombine into the whole interval's moments.
    let settings = Settings::default();
    let (rel, abs) = (settings.rel_tol, settings.abs_tol);
    let start = std::time::Instant::now();
    let mut plans = 0;
    let mut intervals = 0;
    let mut slowest = (0.0f64, String::new());
    for s in catalogue::all().unwrap() {
        for profile in [ProfileId::Pov38, ProfileId::Corrected] {
            for method in ["1", "2"] {
                let base = MethodConfig::new(profile).with("method", method);
                let cfgs = [
                    base.clone(),
                    base.clone().with("intervals", "10").with("samples", "1"),
                    base.clone().with("samples", "2,16"),
                ];
                for cfg in cfgs {
                    let plan = Plan::new(&s, &cfg).unwrap();
                    let t0 = std::time::Instant::now();
                    let mom = moments::interval_moments(&s, &plan, &settings).unwrap();
                    let dt = t0.elapsed().as_secs_f64();
                    if dt > slowest.0 {
                        slowest = (dt, format!("{} {profile:?} m{method}", s.name));
                    }
                    assert_eq!(mom.len(), plan.intervals().len());
                    plans += 1;
                    intervals += mom.len();
                    for m in &mom {
                        let label =
                            format!("{} {profile:?} m{method} interval {}", s.name, m.interval);
                        for c in 0..3 {
                            let all = [
                                m.mean[c],
                                m.variance[c],
                                m.mean_error[c],
                                m.variance_error[c],
                            ];
                            assert!(all.iter().all(|v| v.is_finite()), "{label}: {m:?}");
                            assert!(m.variance[c] >= -m.variance_error[c], "{label}: {m:?}");
                            assert!(
                                m.mean_error[c] <= 2.0 * (rel * m.mean[c].abs()).max(abs),
                                "{label} {c}: mean error {:e} of {:e}",
                                m.mean_error[c],
                                m.mean[c]
                            );
                            assert!(
                                m.variance_error[c]
                                    <= 2.0 * (rel * m.variance[c].abs()).max(abs * abs)
                                        + m.mean_error[c].powi(2) * 1.0001,
                                "{label} {c}: variance error {:e} of {:e}",
                                m.variance_error[c],
                                m.variance[c]
                            );
                        }
                    }
                    // Method 2's strata of its minimum samples.
                    let nmin = plan.control().samples_min as usize;
                    if method == "2" && nmin > 1 {
                        let physics = Physics::from_switches(plan.switches());
                        let model = Model::new(&s, &physics).unwrap();
                        let q = Quadrature::new(&model, settings);
                        for (i, spec) in plan.intervals().iter().enumerate().take(3) {
                            let parts: Vec<_> = (0..nmin)
                                .map(|j| {
                                    moments::moments_on(
                                        &q,
                                        i,
                                        spec,
                                        j as f64 / nmin as f64,
                                        (j + 1) as f64 / nmin as f64,
                                    )
                                })
                                .collect();
                            for c in 0..3 {
                                let mean =
                                    parts.iter().map(|p| p.mean[c]).sum::<f64>() / nmin as f64;
                                let err = parts.iter().map(|p| p.mean_error[c]).sum::<f64>()
                                    / nmin as f64;
                                assert!(parts.iter().all(|p| p.variance[c].is_finite()));
                                assert!(
                                    (mean - mom[i].mean[c]).abs()
                                        <= err + mom[i].mean_error[c] + 8.0 * EPS * mean.abs(),
                                    "{} strata {c}: {mean:e} vs {:e}",
                                    s.name,
                                    mom[i].mean[c]
                                );
                            }
                        }
                    }
                }
            }
        }
    }
    println!(
        "moments: {plans} plans, {intervals} intervals in {:.2} s; slowest plan {:.1} ms ({})",
        start.elapsed().as_secs_f64(),
        slowest.0 * 1e3,
        slowest.1
    );
    // The time per plan (goal: under a second) is measured by `cargo bench
    // --bench reference` (moments), not asserted here.
}

#[test]
fn a_density_periodic_from_the_ray_start_has_an_empty_near_field() {
    // The catalogue's bands scene with its axis scaled so that the ray
    // crosses 800,000 and 8,000,000 periods: both go through the periodic
    // far field, whose near field [0, x₀] is empty here (x₀ = 0; it used
    // to index an empty leaf list). Whole periods of a sine average alike,
    // so the two radiances agree to the default tolerance (1e-10).
    let with_axis = |k: f64| {
        let mut s = catalogue::get("bands").unwrap().unwrap();
        for d in &mut s.media[0].densities {
            if let Pattern::Bands(Bands { axis, .. }) = &mut d.pattern {
                *axis = Vec3::new(0.0, 0.0, k);
            }
        }
        let m = Model::new(&s, &Physics::default()).expect("a model");
        Quadrature::new(&m, Settings::default()).run()
    };
    let (a, b) = (with_axis(1e5), with_axis(1e6));
    for c in 0..3 {
        assert!(a.converged && b.converged, "{a:?} {b:?}");
        let rel = (a.value[c] - b.value[c]).abs() / a.value[c].abs();
        assert!(rel < 1e-9, "channel {c}: {} vs {}", a.value[c], b.value[c]);
    }
}

/// The error estimate is honest at a loose tolerance too: on every
/// catalogue scene, the quadrature asked for 1e-4 relative (1e-9 absolute)
/// differs from the tight quadrature by no more than the two reported
/// errors together, in every channel. At the default tolerances every term
/// of the estimate (the view ray's Gauss–Kronrod error, the propagated
/// shadow errors, the hidden-feature bounds, the rounding terms) is far
/// below what a reader could check; at 1e-4 the adaptive rule stops early,
/// so an estimate that leaves a term out is caught where that term
/// carries the error. The loose run must also stop early on some scenes
/// (fewer evaluations than the tight run: 7 of the 33 at the time of
/// writing), or it would test nothing new.
/// Deterministic, no α.
#[test]
fn the_error_estimate_bounds_the_error_at_a_loose_tolerance() {
    let loose = Settings {
        rel_tol: 1e-4,
        abs_tol: 1e-9,
        ..Settings::default()
    };
    let physics = Physics::default();
    let (mut scenes, mut coarser) = (0, 0);
    for s in catalogue::all().unwrap() {
        let m = Model::new(&s, &physics).expect("a model");
        let tight = Quadrature::new(&m, Settings::tight()).run();
        let coarse = Quadrature::new(&m, loose).run();
        for c in 0..3 {
            let diff = (coarse.value[c] - tight.value[c]).abs();
            assert!(
                diff <= coarse.error[c] + tight.error[c],
                "{} channel {c}: loose {:e} ± {:e} against tight {:e} ± {:e}",
                s.name,
                coarse.value[c],
                coarse.error[c],
                tight.value[c],
                tight.error[c]
            );
        }
        scenes += 1;
        if coarse.evaluations < tight.evaluations {
            coarser += 1;
        }
    }
    assert!(
        scenes > 30 && coarser >= 5,
        "{coarser} of {scenes} scenes coarser"
    );
}
