//! POV-Ray's intersection tolerances under the pov profiles (the
//! `min_isect_depth` switch, docs/povray-media.md §2.1): a container whose
//! entry or exit POV-Ray's tracer or shape test does not take carries no
//! interior media, so the plan has no intervals and every estimate is
//! radiance 0, transmittance 1, without a draw. Each case has a twin just
//! past the threshold that is sampled as before.
//!
//! 3.7 and 3.8 skip every intersection nearer than 1e-4 (`MIN_ISECT_DEPTH`)
//! to a ray's origin: the fixtures under tests/fixtures/depth-tolerance are
//! the 1e-4 pairs, which tests/engine_verify.rs also renders with the
//! installed 3.7.0.10. pov-3.6.1 applies only the shapes' own tolerances
//! (a box's far depth below 1e-6, a sphere's depths at or below 1e-6, a
//! sphere's half chord squared at most 1e-10), checked here on scenes of
//! their own.
mod common;

use common::{config, fixture, plan, scene_from};
use mediabench::sampling::{MethodConfig, Plan, ProfileId, Seeded, Workspace};
use mediabench::scene::Scene;

const POV: [ProfileId; 3] = [ProfileId::Pov361, ProfileId::Pov370, ProfileId::Pov38];

fn file_scene(name: &str) -> Scene {
    let path = fixture(&format!("depth-tolerance/{name}.toml"));
    let text = std::fs::read_to_string(&path).unwrap();
    mediabench::scene::format::parse_scene(&path.display().to_string(), &text, name)
        .unwrap_or_else(|e| panic!("{e}"))
}

/// True when the plan has no intervals and 8 estimates are radiance 0,
/// transmittance 1, with no draw or sample; false when it has intervals
/// and every estimate samples and finds radiance (method 3 at jitter 0
/// samples without drawing). Panics on anything in between.
fn unseen(p: &Plan, what: &str) -> bool {
    let mut ws = Workspace::new();
    let mut rng = Seeded::new(19);
    let es: Vec<_> = (0..8).map(|_| p.estimate(&mut rng, &mut ws)).collect();
    if p.intervals().is_empty() {
        assert!(p.unseen(), "{what}: no intervals but not unseen");
        for e in &es {
            assert_eq!(e.radiance, [0.0; 3], "{what}");
            assert_eq!(e.transmittance, [1.0; 3], "{what}");
            assert_eq!(e.counters.draws, 0, "{what}");
            assert_eq!(e.counters.media_samples(), 0, "{what}");
            assert_eq!(e.counters.intervals, 0, "{what}");
        }
        true
    } else {
        assert!(!p.unseen(), "{what}: intervals but unseen");
        for e in &es {
            assert!(e.counters.media_samples() > 0, "{what}: {e:?}");
            assert!(e.radiance.iter().all(|&v| v > 0.0), "{what}: {e:?}");
        }
        false
    }
}

fn cfg(profile: ProfileId, method: &str) -> MethodConfig {
    config(profile, &[("method", method)])
}

/// The 1e-4 pairs under 3.7 and 3.8: the `-under` half is unseen, the
/// `-over` half sampled, by box and sphere, entry and exit, at methods 1,
/// 2 and 3. pov-3.6.1 (no tracer minimum) samples all of them, and so do
/// doc-3.6 and corrected (the switch off).
#[test]
fn pov_37_and_38_skip_an_entry_or_exit_nearer_than_1e_4() {
    for case in ["box", "box-entry", "sphere-in", "sphere-out"] {
        let under = file_scene(&format!("{case}-under"));
        let over = file_scene(&format!("{case}-over"));
        for m in ["1", "2", "3"] {
            for p in [ProfileId::Pov370, ProfileId::Pov38] {
                assert!(
                    unseen(&plan(&under, &cfg(p, m)), &format!("{case}-under {p} m{m}")),
                    "{case}-under {p} m{m}"
                );
                assert!(
                    !unseen(&plan(&over, &cfg(p, m)), &format!("{case}-over {p} m{m}")),
                    "{case}-over {p} m{m}"
                );
            }
            for p in [ProfileId::Pov361, ProfileId::Doc36, ProfileId::Corrected] {
                assert!(
                    !unseen(&plan(&under, &cfg(p, m)), &format!("{case}-under {p} m{m}")),
                    "{case}-under {p} m{m}"
                );
            }
        }
    }
}

fn box_scene(origin_z: f64, zmax: f64) -> Scene {
    scene_from(&format!(
        r#"
        [ray]
        origin = [0, 0, {origin_z:e}]
        direction = [0, 0, 1]
        [container]
        shape = "box"
        min = [-1, -1, 0]
        max = [1, 1, {zmax:e}]
        [[media]]
        absorption = 3
        emission = [1000, 2000, 3000]
        "#
    ))
}

fn sphere_scene(origin: [f64; 3], radius: f64) -> Scene {
    scene_from(&format!(
        r#"
        [ray]
        origin = [{:e}, {:e}, {:e}]
        direction = [0, 0, 1]
        [container]
        shape = "sphere"
        center = [0, 0, 0]
        radius = {radius:e}
        [[media]]
        absorption = 3
        emission = [1000, 2000, 3000]
        "#,
        origin[0], origin[1], origin[2]
    ))
}

/// The shapes' own tolerances, which are all pov-3.6.1 applies (and which
/// 3.7's 1e-4 hides): a box's far depth below 1e-6 (1e-6 itself is
/// reported), an entry within 1e-6, a sphere's exit at or below 1e-6, and
/// a sphere whose half chord squared is at most 1e-10 (a chord of 1.4e-5,
/// longer than 1e-6, missed all the same). Each just-over twin is sampled;
/// under pov-3.7.0 every one of these is unseen (all lie within 1e-4).
#[test]
fn the_shapes_own_tolerances_hold_at_1e_6_and_at_a_half_chord_squared_of_1e_10() {
    let r = 1e-3_f64;
    let graze = |h2: f64| [0.0, (r * r - h2).sqrt(), -5.0];
    let cases: Vec<(&str, Scene, bool)> = vec![
        ("box depth 9.9e-7", box_scene(-5.0, 9.9e-7), true),
        ("box depth 1e-6", box_scene(-5.0, 1e-6), false),
        ("box depth 1.1e-6", box_scene(-5.0, 1.1e-6), false),
        ("box entry 9.9e-7", box_scene(-9.9e-7, 1.0), true),
        ("box entry 1.1e-6", box_scene(-1.1e-6, 1.0), false),
        (
            "sphere exit 9e-7",
            sphere_scene([0.0, 0.0, 1.0 - 9e-7], 1.0),
            true,
        ),
        (
            "sphere exit 1.1e-6",
            sphere_scene([0.0, 0.0, 1.0 - 1.1e-6], 1.0),
            false,
        ),
        (
            "sphere half chord^2 5e-11",
            sphere_scene(graze(5e-11), r),
            true,
        ),
        (
            "sphere half chord^2 2e-10",
            sphere_scene(graze(2e-10), r),
            false,
        ),
    ];
    for (what, scene, hidden) in &cases {
        for m in ["1", "3"] {
            let p = plan(scene, &cfg(ProfileId::Pov361, m));
            assert_eq!(unseen(&p, what), *hidden, "{what} pov-3.6.1 m{m}");
            let p = plan(scene, &cfg(ProfileId::Pov370, m));
            assert!(unseen(&p, what), "{what} pov-3.7.0 m{m}");
            let p = plan(scene, &cfg(ProfileId::Corrected, m));
            assert!(!unseen(&p, what), "{what} corrected m{m}");
        }
    }
}

/// tiny (a box 1e-9 deep) is unseen under every pov profile at the
/// nightly's methods, and the switch moves it either way: `off` under a
/// pov profile samples it, `1e-4` under corrected does not.
#[test]
fn tiny_is_unseen_under_the_pov_profiles_and_the_switch_overrides_it() {
    let tiny = common::scene("tiny");
    for m in ["1", "2", "3"] {
        for p in POV {
            assert!(unseen(&plan(&tiny, &cfg(p, m)), "tiny"), "{p} m{m}");
            let c = cfg(p, m).with_switch("min_isect_depth", "off");
            assert!(!unseen(&plan(&tiny, &c), "tiny off"), "{p} m{m} off");
        }
        for p in [ProfileId::Doc36, ProfileId::Corrected] {
            assert!(!unseen(&plan(&tiny, &cfg(p, m)), "tiny"), "{p} m{m}");
        }
        let c = cfg(ProfileId::Corrected, m).with_switch("min_isect_depth", "1e-4");
        assert!(unseen(&plan(&tiny, &c), "tiny corrected 1e-4"), "m{m}");
    }
    // Whole-ray estimators under corrected with the switch on: no draw.
    let c = cfg(ProfileId::Corrected, "5")
        .with("samples", "4")
        .with_switch("min_isect_depth", "1e-4");
    assert!(unseen(&plan(&tiny, &c), "tiny m5"));
}

/// A shadow ray from a media sample that starts within 1e-6 of the
/// container's exit integrates no media, under every profile: POV-Ray's
/// box skips that exit (and its tracer takes no shadow-ray hit within
/// 1e-3 of the sample, which is the model's rule). The twin, 0.01 from
/// the exit, integrates its shadow media. The view ray runs along z at
/// height y inside a box whose top face is y = 1, lit from above.
#[test]
fn a_shadow_ray_starting_within_1e_6_of_the_exit_crosses_no_media() {
    let lit = |y: f64| {
        scene_from(&format!(
            r#"
            [ray]
            origin = [0, {y:e}, -5]
            direction = [0, 0, 1]
            [container]
            shape = "box"
            min = [-1, -1, 0]
            max = [1, 1, 1]
            [[media]]
            absorption = 0.5
            scattering = {{ type = 1, color = [0.5, 0.5, 0.5] }}
            [[lights]]
            type = "point"
            location = [0, 5, 0.5]
            color = [1, 1, 1]
            "#
        ))
    };
    for p in ProfileId::ALL {
        for (y, shadowed) in [(1.0 - 5e-7, false), (0.99, true)] {
            let pl = plan(&lit(y), &cfg(p, "1"));
            let es = common::estimates(&pl, 19, 8);
            for e in &es {
                assert!(e.counters.light_evals > 0, "{p} y {y}: {e:?}");
                assert_eq!(e.counters.shadow_evals > 0, shadowed, "{p} y {y}: {e:?}");
                assert_eq!(e.counters.shadow_samples > 0, shadowed, "{p} y {y}: {e:?}");
            }
        }
    }
}

/// The switch's text form round-trips and refuses what is not a depth.
#[test]
fn the_switch_takes_off_or_a_depth() {
    let sw = ProfileId::Pov370.switches();
    assert_eq!(sw.min_isect_depth, Some(1e-4));
    assert_eq!(ProfileId::Pov361.switches().min_isect_depth, Some(0.0));
    assert_eq!(ProfileId::Doc36.switches().min_isect_depth, None);
    assert_eq!(ProfileId::Corrected.switches().min_isect_depth, None);
    let mut s = sw;
    for bad in ["-1e-4", "nan", "inf", "true", ""] {
        assert!(s.set("min_isect_depth", bad).is_err(), "{bad}");
    }
    s.set("min_isect_depth", "off").unwrap();
    assert_eq!(s.get("min_isect_depth").as_deref(), Some("off"));
    s.set("min_isect_depth", "2.5e-5").unwrap();
    assert_eq!(s.min_isect_depth, Some(2.5e-5));
}
