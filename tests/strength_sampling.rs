//! The sampling core's text forms, value by value: every value every
//! switch allows is set and read back, bad values are refused, and
//! `#version` values parse within their range. Written for the sampled
//! mutation score (docs/testing.md): the profiles' round trip covers only
//! the values some profile uses, so a deleted match arm for any other
//! value went unseen.

use mediabench::sampling::profile::{PovVersion, ProfileId, Switches, SWITCHES};

/// The `values` text of the switches that name a transmittance estimator.
const TRANSMITTANCE: &str = "a transmittance estimator (docs/transmittance.md)";

/// The first profile's switches, the state each case starts from.
fn base() -> Switches {
    ProfileId::ALL[0].switches()
}

/// The values a switch's `values` column lists, or sample values for its
/// integer and number kinds.
fn values_of(values: &str) -> Vec<String> {
    match values {
        "true | false" => vec!["true".into(), "false".into()],
        "integer >= 1" => vec!["1".into(), "7".into(), "100000".into()],
        "number > 0" => vec!["1e7".into(), "2e10".into(), "0.5".into()],
        "off | length > 0" => vec!["off".into(), "0.5".into(), "2".into()],
        // The whole-ray estimators' transmittance switches take any row
        // of the transmittance registry.
        TRANSMITTANCE => mediabench::transmittance::REGISTRY
            .iter()
            .map(|e| e.name.to_string())
            .collect(),
        list => list.split(" | ").map(String::from).collect(),
    }
}

#[test]
fn every_listed_value_of_every_switch_is_set_and_read_back() {
    let mut checked = 0;
    for info in SWITCHES {
        let values = values_of(info.values);
        assert!(values.len() >= 2, "{}: {}", info.name, info.values);
        for v in &values {
            let mut sw = base();
            sw.set(info.name, v)
                .unwrap_or_else(|e| panic!("{} = {v}: {e}", info.name));
            let got = sw.get(info.name).unwrap();
            if info.values == "number > 0" || (info.values == "off | length > 0" && v != "off") {
                assert_eq!(got.parse::<f64>().unwrap(), v.parse::<f64>().unwrap());
            } else {
                assert_eq!(&got, v, "switch {}", info.name);
            }
            checked += 1;
        }
        // Different values give different switches (each value lands in
        // its own state, not a default).
        let states: Vec<Switches> = values
            .iter()
            .map(|v| {
                let mut sw = base();
                sw.set(info.name, v).unwrap();
                sw
            })
            .collect();
        for i in 0..states.len() {
            for j in 0..i {
                assert_ne!(
                    states[i], states[j],
                    "{}: {} and {}",
                    info.name, values[i], values[j]
                );
            }
        }
    }
    assert!(checked >= 45, "{checked} values checked");
}

#[test]
fn bad_values_are_refused_with_the_allowed_list() {
    for info in SWITCHES {
        let mut sw = base();
        for bad in ["", "maybe", "-1", "0"] {
            // 0 is a valid boolean ("off"), so skip it there.
            if bad == "0" && info.values == "true | false" {
                continue;
            }
            let err = sw
                .set(info.name, bad)
                .expect_err(&format!("{} = {bad:?}", info.name));
            // A transmittance switch lists the registry's names, the
            // others their table's `values`.
            let allowed = if info.values == TRANSMITTANCE {
                mediabench::transmittance::names()
            } else {
                info.values.to_string()
            };
            assert_eq!(err.allowed, allowed);
            assert_eq!(err.name, info.name);
        }
        assert_eq!(
            sw,
            base(),
            "{}: a refused value changed the switches",
            info.name
        );
    }
    let err = base().set("no_such_switch", "true").unwrap_err();
    assert_eq!(err.message, "unknown switch");
    assert!(err.allowed.contains("sky_depth"));
    assert!(base().get("no_such_switch").is_none());
    // Non-finite sky depths are refused.
    for v in ["inf", "NaN", "-5"] {
        assert!(base().set("sky_depth", v).is_err(), "{v}");
    }
}

#[test]
fn boolean_spellings_and_the_centered_alias() {
    for (v, want) in [
        ("on", "true"),
        ("yes", "true"),
        ("1", "true"),
        ("off", "false"),
        ("no", "false"),
        ("0", "false"),
    ] {
        let mut sw = base();
        sw.set("float32", v).unwrap();
        assert_eq!(sw.get("float32").unwrap(), want, "{v}");
    }
    let mut sw = base();
    sw.set("jitter", "centered").unwrap();
    assert_eq!(sw.get("jitter").unwrap(), "centred");
}

#[test]
fn pov_versions_parse_within_their_range() {
    assert_eq!("none".parse::<PovVersion>(), Ok(PovVersion::None));
    assert_eq!("3.7".parse::<PovVersion>(), Ok(PovVersion::Declared(3.7)));
    assert_eq!("1".parse::<PovVersion>(), Ok(PovVersion::Declared(1.0)));
    assert_eq!("4".parse::<PovVersion>(), Ok(PovVersion::Declared(4.0)));
    for bad in ["0.9", "4.01", "x", "", "NaN"] {
        let e = bad.parse::<PovVersion>().unwrap_err();
        assert!(e.contains(&format!("`{bad}`")), "{e}");
    }
    assert_eq!(PovVersion::Declared(3.5).to_string(), "3.5");
    assert_eq!(PovVersion::None.to_string(), "none");
    // The 3.5 override starts at 3.5 exactly (within 1e-9).
    assert!(PovVersion::Declared(3.5 - 1e-10).applies_35_override());
    assert!(!PovVersion::Declared(3.499).applies_35_override());
}

/// The bench's bare loop (docs/performance.md) replays an estimate's work:
/// its samples per interval, and for method 3, whose estimator combines
/// its samples itself, the sub-intervals whose exp calls the combination
/// makes. Methods 1 and 2 combine nothing and must record none, or the
/// bare loop would charge them method 3's exps; method 3 must record
/// its sub-intervals, or the bare loop would leave them out.
#[test]
fn bare_work_records_method_3_sub_intervals_only() {
    use mediabench::sampling::{MethodConfig, Plan, Seeded, Workspace};
    let scene = mediabench::scene::catalogue::get("spot1soft")
        .unwrap()
        .unwrap();
    let mut checked = 0;
    for method in ["1", "2", "3"] {
        let mut cfg = MethodConfig::new(ProfileId::Pov38);
        cfg.settings.set("method", method).unwrap();
        let plan = Plan::new(&scene, &cfg).unwrap();
        let mut ws = Workspace::new();
        for seed in 0..16 {
            let est = plan.estimate(Seeded::new(seed), &mut ws);
            let work = plan.work_of_last(&ws);
            let taken: u64 = work.taken.iter().map(|&n| u64::from(n)).sum();
            assert!(taken > 0, "method {method}, seed {seed}: no samples");
            if method == "3" {
                // Every sub-interval holds at least its two end samples,
                // shared with its neighbours, so there are fewer
                // sub-intervals than samples, and at least one.
                assert!(
                    work.subs > 0 && work.subs < est.counters.samples,
                    "seed {seed}: {} sub-intervals for {} samples",
                    work.subs,
                    est.counters.samples
                );
            } else {
                assert_eq!(work.subs, 0, "method {method}, seed {seed}");
                assert_eq!(taken, est.counters.samples, "method {method}, seed {seed}");
            }
            checked += 1;
        }
    }
    assert_eq!(checked, 48);
}

/// `Plan::base_samples` is the view-ray samples an estimate takes before
/// any adaptive step, and the sample budget refuses a plan whose minimum
/// passes alone exceed it. On grad (no lights, so `intervals` is the
/// interval count) with 4 intervals: methods 1 and 2 take the minimum
/// `samples` per interval; method 3 takes 2K + 1, with K = ⌈min/2⌉ from
/// 3.7 on and min div 2 + 1 in 3.6.1. Where nothing adapts (method 2,
/// method 3 at aa_level 1) an estimate takes exactly that many. The
/// budget check and `max_samples_per_ray` rest on this count; only the
/// P6 proposal test saw it before, outside the sampling selection.
#[test]
fn base_samples_counts_the_minimum_passes_and_bounds_the_budget() {
    use mediabench::sampling::{MethodConfig, Plan, Seeded};
    let scene = mediabench::scene::catalogue::get("grad").unwrap().unwrap();
    // (profile, settings, samples per interval, whether nothing adapts)
    type Case = (
        ProfileId,
        &'static [(&'static str, &'static str)],
        u64,
        bool,
    );
    let cases: [Case; 5] = [
        (
            ProfileId::Pov38,
            &[("method", "1"), ("samples", "3,9")],
            3,
            false,
        ),
        (
            ProfileId::Pov38,
            &[("method", "2"), ("samples", "6")],
            6,
            true,
        ),
        (
            ProfileId::Pov38,
            &[("method", "3"), ("samples", "4"), ("aa_level", "1")],
            5,
            true,
        ),
        (
            ProfileId::Pov370,
            &[("method", "3"), ("samples", "5"), ("aa_level", "1")],
            7,
            true,
        ),
        (
            ProfileId::Pov361,
            &[("method", "3"), ("samples", "4"), ("aa_level", "1")],
            7,
            true,
        ),
    ];
    for (profile, sets, per, fixed) in cases {
        let mut cfg = MethodConfig::new(profile);
        cfg.pov_version = "3.7".parse().unwrap();
        cfg.settings.set("intervals", "4").unwrap();
        for (k, v) in sets {
            cfg.settings.set(k, v).unwrap();
        }
        let what = format!("{profile:?} {sets:?}");
        let plan = Plan::new(&scene, &cfg).unwrap();
        assert_eq!(plan.intervals().len(), 4, "{what}");
        let base = plan.base_samples();
        assert_eq!(base, 4 * per, "{what}");
        if fixed {
            for seed in 0..4 {
                let e = plan.estimate_once(Seeded::new(seed)).0;
                assert_eq!(e.counters.samples, base, "{what} seed {seed}");
            }
        }
        let err = Plan::new(&scene, &cfg)
            .unwrap()
            .with_sample_budget(base - 1)
            .err()
            .unwrap_or_else(|| panic!("{what}: a budget of {} was taken", base - 1));
        assert!(
            err.contains(&format!("take {base} samples")),
            "{what}: {err}"
        );
        assert!(
            Plan::new(&scene, &cfg)
                .unwrap()
                .with_sample_budget(base)
                .is_ok(),
            "{what}"
        );
    }
}

/// A stream that counts the uniforms taken from it.
struct Counting {
    u: mediabench::sampling::Seeded,
    n: u64,
}

impl mediabench::sampling::Uniform for Counting {
    fn next(&mut self) -> f64 {
        self.n += 1;
        self.u.next()
    }
}

/// The `draws` counter (the `draws` column: uniform numbers drawn) is the
/// number of uniforms an estimate takes from its stream, for every method
/// on every catalogue scene: POV-Ray's methods 1 to 3, and the whole-ray
/// estimators 4 to 8, whose draws come both from their own samplers and
/// from the transmittance estimators they call. Counted here by the
/// stream itself, independently of the sampler's counters. Deterministic.
#[test]
fn draws_count_every_uniform_an_estimate_takes() {
    use mediabench::sampling::{MethodConfig, Plan, Seeded, Workspace};
    let mut checked = 0;
    let mut drawn = [0u64; 8];
    for name in mediabench::scene::catalogue::names() {
        let scene = mediabench::scene::catalogue::get(name).unwrap().unwrap();
        for method in 1..=8 {
            let (profile, samples) = if method <= 3 {
                (ProfileId::Pov38, "2,8")
            } else {
                (ProfileId::Corrected, "2")
            };
            let mut cfg = MethodConfig::new(profile);
            cfg.pov_version = "3.7".parse().unwrap();
            cfg.settings.set("method", &method.to_string()).unwrap();
            cfg.settings.set("samples", samples).unwrap();
            let plan = Plan::new(&scene, &cfg).unwrap_or_else(|e| panic!("{name} {method}: {e}"));
            let mut ws = Workspace::new();
            for seed in 0..3 {
                let mut u = Counting {
                    u: Seeded::new(seed),
                    n: 0,
                };
                let e = plan.estimate(&mut u, &mut ws);
                assert_eq!(
                    e.counters.draws, u.n,
                    "{name}, method {method}, seed {seed}"
                );
                drawn[method - 1] += u.n;
                checked += 1;
            }
        }
    }
    // Every method drew: none of the counts above was vacuous.
    assert!(drawn.iter().all(|&n| n > 0), "{drawn:?}");
    assert!(checked >= 8 * 3 * 10, "{checked}");
}

/// POV-Ray attenuates a light through atmospheric media (with
/// `media_attenuation`) only when it lies farther than SHADOW_TOLERANCE
/// (1e-3) from the sample; nearer, the light reaches the sample as it
/// would without attenuation and no shadow ray is traced. Method 2 at
/// jitter 0 with one sample takes its sample at a fixed point t; a point
/// light placed exactly 1e-3 from it (across the ray, so the distance is
/// computed exactly) is at the tolerance and is not attenuated: the
/// estimate equals the one with `media_attenuation` off and traces no
/// shadow ray. The same light at 2e-3 is attenuated (a shadow ray, and a
/// smaller radiance), which shows the comparison can fail. Deterministic.
#[test]
fn atmospheric_shadow_rays_start_past_the_shadow_tolerance() {
    use mediabench::sampling::{MethodConfig, Plan, Seeded, Workspace};
    use mediabench::scene::geometry::SHADOW_TOLERANCE;
    let scene_with = |light_x: f64, t: f64, attenuation: bool| {
        let text = format!(
            r#"
            [ray]
            origin = [0, 0, 0]
            direction = [0, 0, 1]
            [container]
            shape = "atmosphere"
            depth = 2
            [[media]]
            absorption = 1
            scattering = {{ type = 1, color = 0.5 }}
            [[lights]]
            type = "point"
            location = [{light_x:?}, 0, {t:?}]
            media_attenuation = {attenuation}
            "#
        );
        mediabench::scene::format::parse_scene("<test>", &text, "test").unwrap()
    };
    let mut cfg = MethodConfig::new(ProfileId::Pov38);
    cfg.pov_version = "3.7".parse().unwrap();
    for (k, v) in [
        ("method", "2"),
        ("samples", "1,1"),
        ("jitter", "0"),
        ("intervals", "1"),
    ] {
        cfg.settings.set(k, v).unwrap();
    }
    let run = |light_x: f64, t: f64, attenuation: bool| {
        let plan = Plan::new(&scene_with(light_x, t, attenuation), &cfg).unwrap();
        let mut ws = Workspace::new();
        ws.record_positions(true);
        let e = plan.estimate(Seeded::new(5), &mut ws);
        (e, ws.positions().to_vec())
    };
    // The sample's distance along the ray (the light's place does not
    // move it).
    let (_, at) = run(1.0, 1.0, false);
    assert_eq!(at.len(), 1, "{at:?}");
    let t = at[0];
    assert!(t > 0.0 && t < 2.0, "{t}");
    for (x, attenuated) in [(SHADOW_TOLERANCE, false), (2.0 * SHADOW_TOLERANCE, true)] {
        let (on, pos) = run(x, t, true);
        let (off, _) = run(x, t, false);
        assert_eq!(pos, vec![t]);
        assert!(off.radiance[0] > 0.0);
        assert_eq!(off.counters.shadow_evals, 0);
        if attenuated {
            assert_eq!(on.counters.shadow_evals, 1, "light at {x}");
            assert!(on.radiance[0] < off.radiance[0], "light at {x}");
        } else {
            assert_eq!(on.counters.shadow_evals, 0, "light at {x}");
            assert_eq!(on.radiance, off.radiance, "light at {x}");
        }
    }
}
