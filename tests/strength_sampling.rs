//! The sampling core's text forms, value by value: every value every
//! switch allows is set and read back, bad values are refused, and
//! `#version` values parse within their range. Written for the sampled
//! mutation score (docs/testing.md): the profiles' round trip covers only
//! the values some profile uses, so a deleted match arm for any other
//! value went unseen.

mod common;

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
        "off | depth >= 0" => vec!["off".into(), "0".into(), "1e-4".into()],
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
            if info.values == "number > 0" || (info.values.starts_with("off | ") && v != "off") {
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
            // 0 is a valid boolean ("off") and a valid depth, so skip it
            // there.
            if bad == "0" && (info.values == "true | false" || info.values == "off | depth >= 0") {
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
    use mediabench::sampling::{Plan, Seeded, Workspace};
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
            let m = method.to_string();
            let cfg = common::config(profile, &[("method", &m), ("samples", samples)]);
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
    use mediabench::sampling::{Plan, Seeded, Workspace};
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
        common::scene_from(&text)
    };
    let cfg = common::config(
        ProfileId::Pov38,
        &[
            ("method", "2"),
            ("samples", "1,1"),
            ("jitter", "0"),
            ("intervals", "1"),
        ],
    );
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

/// A box along the ray, [0, len] in z, with one medium given as TOML
/// lines, and lights.
fn boxed(len: f64, medium: &str, lights: &str) -> mediabench::scene::Scene {
    let text = format!(
        r#"
        [ray]
        origin = [0, 0, -1]
        direction = [0, 0, 1]
        [container]
        shape = "box"
        min = [-1, -1, 0]
        max = [1, 1, {len:?}]
        [[media]]
        {medium}
        {lights}
        "#
    );
    common::scene_from(&text)
}

/// The bench's bare loop (`Plan::bare`, docs/performance.md) takes the
/// samples of the estimate whose work it replays and returns the sum of
/// their first channel's source terms C and optical depths σ_t·ds (plus
/// a term of order 1e-300 from its chain of exp calls, which keeps those
/// calls from being optimised away and must stay negligible). Method 1
/// with `samples n,n` (no stop rule) draws one uniform per sample and
/// uses it as the position, as the bare loop does, so with the same
/// stream both see the same samples, and the estimate's combination
/// gives their sums back: one interval, Te = ΣC/n and
/// T = e^{−Σσ_t·ds/n}; two intervals without extinction, Te = ΣC/n.
/// (Two intervals make an odd number of exp calls in the chain.)
/// Deterministic; the tolerance covers float32 profiles' rounding.
#[test]
fn the_bare_loop_sums_the_samples_of_the_estimate_it_replays() {
    use mediabench::sampling::{Plan, Seeded, Workspace};
    let cases = [
        (ProfileId::Pov38, "absorption = 1\nemission = 1", "1", "5,5"),
        (ProfileId::Pov361, "emission = 0.7", "2", "4,4"),
    ];
    for (profile, medium, intervals, samples) in cases {
        let scene = boxed(1.5, medium, "");
        let cfg = common::config(
            profile,
            &[
                ("method", "1"),
                ("intervals", intervals),
                ("samples", samples),
            ],
        );
        let plan = Plan::new(&scene, &cfg).unwrap();
        assert_eq!(plan.intervals().len().to_string(), intervals, "{profile:?}");
        let mut ws = Workspace::new();
        for seed in 0..4 {
            let e = plan.estimate(Seeded::new(seed), &mut ws);
            let work = plan.work_of_last(&ws);
            let n = f64::from(work.taken[0]);
            let want = n * e.radiance[0] - n * e.transmittance[0].ln();
            let got = plan.bare(Seeded::new(seed), &mut ws, &work);
            assert!(
                (got - want).abs() <= 1e-5 * want.abs() && want > 0.0,
                "{profile:?} seed {seed}: bare {got}, the estimate's sums {want}"
            );
        }
    }
}

/// What a plan reports about itself: the terms its rays evaluate, the
/// controlling medium's settings and every medium's, the effective
/// switches, method 3's aa_threshold, the stop rule (computed whenever
/// max samples exceed min samples, active only for methods 1 and 2),
/// whether lit samples carry sampled shadow rays, and the media
/// segment's length.
#[test]
fn a_plan_reports_its_work_settings_switches_and_stop_rule() {
    use mediabench::sampling::Plan;
    let spot = r#"
        [[lights]]
        type = "spot"
        location = [0, 3, 0.5]
        point_at = [0, 0, 0.5]
        radius = 10
        falloff = 20
    "#;
    let dense = "scattering = { type = 1, color = 0.5 }\nemission = 0.1\n\
                 [[media.density]]\npattern = \"gradient\"\nvector = [0, 0, 1]";
    let plain = "scattering = { type = 1, color = 0.5 }";
    let absorbing = "absorption = 0.5";
    let cfg = common::config(
        ProfileId::Pov38,
        &[
            ("method", "1"),
            ("samples", "3,9"),
            ("aa_threshold", "0.2"),
            ("jitter", "0.25"),
        ],
    );
    let lit = Plan::new(&boxed(2.5, dense, spot), &cfg).unwrap();
    let w = lit.work();
    assert!(
        w.emission && w.light_loop && w.shadow_media && w.lit_intervals,
        "{w:?}"
    );
    let w = Plan::new(&boxed(2.5, absorbing, ""), &cfg).unwrap().work();
    assert!(
        !w.emission && !w.light_loop && w.shadow_media && !w.lit_intervals,
        "{w:?}"
    );
    assert_eq!(lit.depth(), 2.5);
    let c = lit.control();
    assert_eq!(
        (c.samples_min, c.samples_max, c.jitter, c.aa_threshold),
        (3, 9, 0.25, 0.2)
    );
    assert_eq!(lit.settings().len(), 1);
    assert_eq!(lit.settings()[0], *c);
    assert_eq!(*lit.switches(), cfg.effective_switches().unwrap());
    let m3 = Plan::new(
        &boxed(2.5, dense, spot),
        &common::config(
            ProfileId::Pov38,
            &[("method", "3"), ("samples", "3,9"), ("aa_threshold", "0.2")],
        ),
    )
    .unwrap();
    assert_eq!(m3.aa_threshold(), 0.2);
    // The stop rule: computed for methods 1 and 3 when max > min, run by
    // method 1 only; none at max = min.
    let rule = lit.stop_rule().expect("a stop rule at samples 3,9");
    assert_eq!((rule.max, rule.thresholds.len()), (9, 9));
    assert_eq!(lit.active_stop_rule(), Some(rule));
    assert_eq!(m3.stop_rule().map(|r| r.max), Some(9));
    assert_eq!(m3.active_stop_rule(), None);
    let fixed = Plan::new(
        &boxed(2.5, dense, spot),
        &common::config(ProfileId::Pov38, &[("method", "1"), ("samples", "3,3")]),
    )
    .unwrap();
    assert_eq!(fixed.stop_rule(), None);
    assert_eq!(fixed.active_stop_rule(), None);
    // Sampled shadow rays: a lit scattering medium with a density; with
    // a plain colour the shadow ray's depth is exact.
    assert!(lit.shadow_estimated());
    assert!(!Plan::new(&boxed(2.5, plain, spot), &cfg)
        .unwrap()
        .shadow_estimated());
}

/// The builder forms of a configuration set what `settings.set` and the
/// switch overrides set, and the defaults table marks exactly the
/// keywords whose effective default differs from the 3.6 documentation's.
#[test]
fn configuration_builders_and_the_defaults_table() {
    use mediabench::sampling::{defaults_table, MethodConfig};
    let built = MethodConfig::new(ProfileId::Pov38)
        .with("method", "2")
        .with("samples", "4,12");
    let mut by_hand = MethodConfig::new(ProfileId::Pov38);
    by_hand.settings.set("method", "2").unwrap();
    by_hand.settings.set("samples", "4,12").unwrap();
    assert_eq!(built, by_hand);
    assert_ne!(built, MethodConfig::new(ProfileId::Pov38));
    let sw = MethodConfig::new(ProfileId::Pov38).with_switch("chi2", "exact");
    assert_eq!(sw.switches.get("chi2").map(String::as_str), Some("exact"));
    assert_eq!(
        sw.effective_switches().unwrap().get("chi2").as_deref(),
        Some("exact")
    );
    let v: mediabench::sampling::profile::PovVersion = "3.7".parse().unwrap();
    let doc = defaults_table(ProfileId::Doc36, v);
    assert!(doc.starts_with("defaults for "), "{doc}");
    let mut marked = 0;
    for profile in [ProfileId::Doc36, ProfileId::Pov38, ProfileId::Pov361] {
        let t = defaults_table(profile, v);
        let rows: Vec<&str> = t.lines().skip(2).collect();
        assert_eq!(rows.len(), 9, "{t}");
        for row in rows {
            let f: Vec<&str> = row.split_whitespace().collect();
            let differs = f[1] != f[2];
            assert_eq!(row.ends_with("<- differs"), differs, "{profile:?}: {row}");
            marked += usize::from(differs);
        }
        if profile == ProfileId::Doc36 {
            assert!(!t.contains("differs"), "{t}");
        }
    }
    assert!(marked > 0, "no profile differs from the 3.6 documentation");
}

/// POV-Ray's `lgam` for x ≥ 1000 is Stirling's series to the 1/x⁵ term,
/// whose truncation error there (about 1/(1680x⁷)) is far below an ulp:
/// its value is ln Γ(x) to within rounding. References: ln((x−1)!) summed
/// to 40 significant digits (Python's decimal, Σ ln k), rounded to the
/// nearest double. Tolerance 1.5 ulp
/// of the result (the function's own rounding is below 0.7 ulp at these
/// points); a wrong coefficient sign moves the value by 2.6 ulp or more.
/// chdtri reaches this branch from 2000 degrees of freedom on (lgam of
/// df/2); no vector of tests/chi2.rs goes there.
#[test]
fn pov_lgam_is_stirlings_series_above_1000() {
    use mediabench::sampling::chi2::lgam_pov;
    let cases: [(f64, f64); 4] = [
        (1000.0, 5905.220423209181),
        (1001.0, 5912.128178488163),
        (1024.0, 6071.28041294445),
        (1200.0, 7305.466172491069),
    ];
    for (x, want) in cases {
        let got = lgam_pov(x);
        let ulp = f64::from_bits(want.to_bits() + 1) - want;
        assert!(
            (got - want).abs() <= 1.5 * ulp,
            "lgam({x}) = {got}, ln Γ = {want} ({:.2} ulp)",
            (got - want) / ulp
        );
    }
}

/// Above 1e8 degrees of freedom the exact chi-square quantile is the
/// Wilson–Hilferty approximation, whose relative error there is below
/// 1e-12. Independently of it, the Cornish–Fisher expansion of the
/// upper-y quantile, df + z√(2df) + (2/3)(z² − 1) + (z³ − 7z)/(9√(2df))
/// (z the upper-y normal quantile), is accurate to about 1e-13 relative
/// at these df (its next term is O(1/df)). Tolerance 5e-12 relative; the
/// smallest wrong form (1 + d for 1 − d) moves the value by 3e-9 relative
/// at df = 2e8 and 7e-10 at 1e9.
#[test]
fn exact_chdtri_above_1e8_degrees_of_freedom() {
    use mediabench::sampling::chi2::chdtri_exact;
    use statrs::distribution::{ContinuousCDF, Normal};
    let normal = Normal::new(0.0, 1.0).unwrap();
    for df in [2e8f64, 1e9] {
        for y in [0.05, 0.5, 0.9, 1e-6] {
            let z = normal.inverse_cdf(1.0 - y);
            let s = (2.0 * df).sqrt();
            let want = df + z * s + 2.0 / 3.0 * (z * z - 1.0) + (z.powi(3) - 7.0 * z) / (9.0 * s);
            let got = chdtri_exact(df, y).unwrap();
            assert!(
                ((got - want) / want).abs() <= 5e-12,
                "chdtri({df}, {y}) = {got}, Cornish–Fisher {want}"
            );
        }
    }
}

/// Two ways to combine the phase functions of several scattering media
/// (`phase_mix`, docs/povray-media.md §6.2): `weighted` gives the light
/// term Σ_m σ_s,m·k_m(α), `average` gives (Σ_m σ_s,m)·(Σ_m k_m(α))/M for
/// M media. Where every medium has the same phase function the two are
/// the same number: (Σσ_s)·(M·k)/M. Two Rayleigh media (not isotropic,
/// so k varies with the angle to the light) and a point light off the
/// ray, under POV-Ray's method 2 at jitter 0 and under every whole-ray
/// estimator with the same stream: the estimates agree to rounding
/// (1e-12 relative; 1e-5 under pov-3.8, whose arithmetic is float32), and
/// are positive (nothing emits: the radiance is the
/// light term). Deterministic.
#[test]
fn weighted_and_averaged_phase_mixes_agree_for_identical_phases() {
    use mediabench::sampling::{Plan, Seeded, Workspace};
    let text = r#"
            [ray]
            origin = [0, 0, -1]
            direction = [0, 0, 1]
            [container]
            shape = "box"
            min = [-1, -1, 0]
            max = [1, 1, 2]
            [[media]]
            scattering = { type = 4, color = [0.5, 0.3, 0.2] }
            [[media]]
            scattering = { type = 4, color = [0.1, 0.4, 0.2] }
            absorption = 0.2
            [[lights]]
            type = "point"
            location = [0.7, 0.4, 0.6]
            "#;
    let scene = common::scene_from(text);
    let cases: [(ProfileId, &[(&str, &str)]); 6] = [
        (
            ProfileId::Pov38,
            &[("method", "2"), ("samples", "5"), ("jitter", "0")],
        ),
        (ProfileId::Corrected, &[("method", "4"), ("samples", "3")]),
        (ProfileId::Corrected, &[("method", "5"), ("samples", "3")]),
        (ProfileId::Corrected, &[("method", "6"), ("samples", "3")]),
        (ProfileId::Corrected, &[("method", "7"), ("samples", "3")]),
        (ProfileId::Corrected, &[("method", "8"), ("samples", "3")]),
    ];
    for (profile, sets) in cases {
        let est = |mix: &str, seed: u64| {
            let cfg = common::config(profile, sets).with_switch("phase_mix", mix);
            let plan = Plan::new(&scene, &cfg).unwrap();
            plan.estimate(Seeded::new(seed), &mut Workspace::new())
        };
        let tol = if profile == ProfileId::Pov38 {
            1e-5
        } else {
            1e-12
        };
        for seed in 0..3 {
            let w = est("weighted", seed);
            let a = est("average", seed);
            for c in 0..3 {
                let (x, y) = (w.radiance[c], a.radiance[c]);
                assert!(
                    (x - y).abs() <= tol * y.abs() && y > 0.0,
                    "{profile:?} {sets:?} seed {seed} channel {c}: weighted {x}, average {y}"
                );
            }
        }
    }
}

/// A free flight over a segment where the majorant is 0 has no
/// collisions to sample: it falls back to the uniform distribution on
/// [a, b], sample(u) = a + u·(b − a) with pdf 1/(b − a), so that the
/// estimators that use it still cover the segment. Its pdf integrates
/// to 1 and its sample is the inverse of its CDF.
#[test]
fn a_free_flight_without_extinction_is_uniform() {
    use mediabench::sampling::modern::FreeFlight;
    use mediabench::transmittance::Piece;
    let none: [Piece; 0] = [];
    let zero = [Piece {
        t0: 0.0,
        t1: 5.0,
        mu: 0.0,
    }];
    for pieces in [&none[..], &zero[..]] {
        let f = FreeFlight::new(pieces, 1.0, 3.0);
        for (u, t) in [(0.0, 1.0), (0.25, 1.5), (0.5, 2.0), (0.9, 2.8)] {
            assert!(
                (f.sample(u) - t).abs() < 1e-15,
                "sample({u}) = {}",
                f.sample(u)
            );
            assert_eq!(f.pdf(t), 0.5, "pdf({t})");
        }
    }
}

/// The balance heuristic's weights pe/(pe + pd) and pd/(pe + pd) sum to
/// 1; where a pdf is infinite (a delta-like density) the technique whose
/// pdf is infinite takes the whole weight, and where both are infinite
/// (or the sum is not a number) the weights are one half each.
#[test]
fn balance_weights_at_infinite_pdfs() {
    use mediabench::sampling::modern::balance;
    let inf = f64::INFINITY;
    assert_eq!(balance(1.0, 3.0), (0.25, 0.75));
    assert_eq!(balance(inf, 2.0), (1.0, 0.0));
    assert_eq!(balance(2.0, inf), (0.0, 1.0));
    assert_eq!(balance(inf, inf), (0.5, 0.5));
    assert_eq!(balance(0.0, 0.0), (0.5, 0.5));
    assert_eq!(balance(f64::NAN, 1.0), (0.5, 0.5));
}
