//! A scene pays only for what it has; the counters prove it.
mod common;

use common::{config, plan, scene, scene_from};
use mediabench::sampling::{ProfileId, Seeded};

#[test]
fn pure_emission_does_no_light_or_shadow_work() {
    let s = scene("emit");
    for p in ProfileId::ALL {
        for m in ["1", "2", "3"] {
            let pl = plan(&s, &config(p, &[("method", m)]));
            let (e, _) = pl.estimate_once(Seeded::new(9));
            assert_eq!(e.counters.light_evals, 0, "{p} m{m}");
            assert_eq!(e.counters.shadow_evals, 0, "{p} m{m}");
            assert_eq!(e.counters.shadow_samples, 0, "{p} m{m}");
            assert!(!pl.work().light_loop && !pl.work().shadow_media);
        }
    }
}

#[test]
fn lights_without_scattering_are_never_evaluated() {
    let s = scene_from(
        r#"
        [ray]
        origin = [0, 0, -5]
        direction = [0, 0, 1]
        [container]
        shape = "box"
        min = [-2, -2, 0]
        max = [2, 2, 1]
        [[media]]
        absorption = 0.5
        emission = 0.8
        [[lights]]
        type = "point"
        location = [3, 0, 0.5]
        "#,
    );
    let pl = plan(
        &s,
        &config(ProfileId::Pov38, &[("method", "1"), ("samples", "4")]),
    );
    let (e, _) = pl.estimate_once(Seeded::new(1));
    assert_eq!((e.counters.light_evals, e.counters.shadow_evals), (0, 0));
}

#[test]
fn point_lights_only_build_no_lit_intervals() {
    let s = scene("scatter_point");
    let pl = plan(
        &s,
        &config(ProfileId::Pov38, &[("method", "1"), ("samples", "1")]),
    );
    assert_eq!(pl.layout().cone_tests, 0);
    assert!(!pl.work().lit_intervals);
    assert_eq!(pl.layout().segments.len(), 1);
    let (e, _) = pl.estimate_once(Seeded::new(1));
    assert!(e.counters.light_evals > 0 && e.counters.shadow_evals > 0);
    // A spotlight does need them.
    let spot = plan(&scene("spot1soft"), &config(ProfileId::Pov38, &[]));
    assert_eq!(spot.layout().cone_tests, 1);
    assert!(spot.work().lit_intervals);
}

#[test]
fn constant_shadow_rays_take_one_sample() {
    // Every lit sample with a non-zero light casts one shadow ray, and a
    // shadow ray through constant media takes one sample.
    let pl = plan(
        &scene("scatter_point"),
        &config(ProfileId::Pov370, &[("method", "1"), ("samples", "4")]),
    );
    let (e, _) = pl.estimate_once(Seeded::new(1));
    assert_eq!(e.counters.shadow_evals, 4);
    assert_eq!(e.counters.shadow_samples, 4);
    assert_eq!(e.counters.draws, 8);
}

#[test]
fn unlit_samples_of_a_spotlight_cost_no_light_evaluation() {
    let pl = plan(
        &scene("spot1soft"),
        &config(ProfileId::Pov38, &[("method", "1"), ("samples", "10")]),
    );
    let (e, _) = pl.estimate_once(Seeded::new(2));
    // 3 intervals × 10 samples; only the lit interval's 10 evaluate the light.
    assert_eq!(e.counters.samples, 30);
    assert_eq!(e.counters.light_evals, 10);
}
