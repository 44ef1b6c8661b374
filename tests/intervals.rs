//! Interval construction (docs/povray-media.md §2.2 to §2.4).
mod common;

use common::{config, plan, scene};
use mediabench::sampling::plan::SetupError;
use mediabench::sampling::{Plan, PlanError, ProfileId};

#[test]
fn spot8_with_five_intervals_makes_seventeen_under_the_code() {
    // Eight hard spotlights: 8 lit and 9 unlit segments. From 3.5 on,
    // N = max(intervals, segments) = 17 and no error (§2.4,
    // docs/povray-370-observed.md §1).
    let s = scene("spot8");
    for p in [ProfileId::Pov361, ProfileId::Pov370, ProfileId::Pov38] {
        let pl = plan(
            &s,
            &config(p, &[("intervals", "5"), ("method", "1"), ("samples", "1")]),
        );
        assert_eq!(pl.layout().segments.len(), 17, "{p}");
        assert_eq!(pl.intervals().len(), 17, "{p}");
        let lit = pl.intervals().iter().filter(|i| i.lit).count();
        assert_eq!(lit, 8, "{p}");
    }
}

#[test]
fn spot8_with_five_intervals_is_the_documented_error_under_doc_36() {
    let s = scene("spot8");
    match Plan::new(&s, &config(ProfileId::Doc36, &[("intervals", "5")])) {
        Err(PlanError::Setup(SetupError::TooFewIntervals(e))) => {
            assert_eq!((e.segments, e.intervals), (17, 5));
            assert!(e.to_string().starts_with("Too few sampling intervals."));
        }
        other => panic!("expected the documented error, got {other:?}"),
    }
    // Enough intervals: no error.
    assert!(Plan::new(&s, &config(ProfileId::Doc36, &[("intervals", "17")])).is_ok());
}

#[test]
fn spot8_lit_segments_are_the_cones() {
    // Each cone: |z − (k + 0.5)| ≤ 3·tan 5° = 0.26247.
    let s = scene("spot8");
    let pl = plan(&s, &config(ProfileId::Pov38, &[]));
    let lit: Vec<_> = pl.layout().segments.iter().filter(|s| s.lit).collect();
    let half = 3.0 * 5f64.to_radians().tan();
    let mut checked = 0;
    for (k, seg) in lit.iter().enumerate() {
        let c = k as f64 + 0.5;
        assert!(
            (seg.s0 - (c - half)).abs() < 1e-12 && (seg.s1 - (c + half)).abs() < 1e-12,
            "cone {k}: [{}, {}]",
            seg.s0,
            seg.s1
        );
        checked += 1;
    }
    // Eight cones, eight lit segments, each checked; 17 segments in all.
    assert_eq!(checked, 8);
    assert_eq!(pl.layout().segments.len(), 17);
}

/// Interval counts per segment of spot1soft (unlit, lit, unlit).
fn split(intervals: &str, ratio: &str) -> Vec<usize> {
    let pl = plan(
        &scene("spot1soft"),
        &config(
            ProfileId::Pov38,
            &[("intervals", intervals), ("ratio", ratio)],
        ),
    );
    let segs = &pl.layout().segments;
    segs.iter()
        .map(|s| {
            pl.intervals()
                .iter()
                .filter(|i| i.s0 >= s.s0 - 1e-12 && i.s1 <= s.s1 + 1e-12)
                .count()
        })
        .collect()
}

#[test]
fn worked_ratio_splits() {
    // n_i = ⌊w_i/Σw·N⌋ + 1, capped at remaining − cnt + i + 1 (§2.3).
    // ratio 0.9, N = 10: Σw = 1.1; 1, then ⌊8.18⌋+1 = 9 capped at 8, then 1.
    assert_eq!(split("10", "0.9"), vec![1, 8, 1]);
    // ratio 0.9, N = 20: 2, then 17 (cap 17), then ⌊1.82⌋+1 = 2 capped at 1.
    assert_eq!(split("20", "0.9"), vec![2, 17, 1]);
    // ratio 0.5, N = 10: Σw = 1.5; 4, 4, then 4 capped at 2: the cap makes
    // the split asymmetric although the weights are equal.
    assert_eq!(split("10", "0.5"), vec![4, 4, 2]);
    // intervals 1: raised to the 3 segments, one each.
    assert_eq!(split("1", "0.9"), vec![1, 1, 1]);
}

#[test]
fn constant_unlit_media_get_one_interval_except_in_36() {
    // The single-interval shortcut (§2.3) is dead code in 3.6.
    let s = scene("absemit");
    let cfg = |p| config(p, &[("method", "1"), ("samples", "1"), ("intervals", "10")]);
    assert_eq!(plan(&s, &cfg(ProfileId::Pov370)).intervals().len(), 1);
    assert_eq!(plan(&s, &cfg(ProfileId::Pov38)).intervals().len(), 1);
    let p36 = plan(&s, &cfg(ProfileId::Pov361));
    assert_eq!(p36.intervals().len(), 10);
    // and 3.6 flags them lit although no light reaches them.
    assert!(p36.intervals().iter().all(|i| i.lit));
    // A density (even constant-valued) disables the shortcut.
    assert_eq!(
        plan(&scene("grad"), &cfg(ProfileId::Pov38))
            .intervals()
            .len(),
        10
    );
}

#[test]
fn the_36_lit_interval_bug_keeps_missed_cones() {
    // A spotlight aimed away from the ray: 3.7+ builds one unlit segment;
    // 3.6 keeps the light with a zero-length lit segment at 0.
    let s = common::scene_from(
        r#"
        [ray]
        origin = [0, 0, -5]
        direction = [0, 0, 1]
        [container]
        shape = "box"
        min = [-2, -2, 0]
        max = [2, 2, 1]
        [[media]]
        scattering = { type = 1, color = 0.5 }
        [[lights]]
        type = "spot"
        location = [0, 3, 0.5]
        point_at = [0, 6, 0.5]
        radius = 5
        falloff = 5
        "#,
    );
    let cfg = |p| config(p, &[("method", "1"), ("samples", "1"), ("intervals", "4")]);
    let p38 = plan(&s, &cfg(ProfileId::Pov38));
    assert_eq!(p38.layout().segments.len(), 1);
    assert!(!p38.layout().segments[0].lit);
    let p36 = plan(&s, &cfg(ProfileId::Pov361));
    let segs = &p36.layout().segments;
    assert_eq!(segs.len(), 2);
    assert!(segs[0].lit && segs[0].s0 == 0.0 && segs[0].s1 == 0.0);
    assert!(!segs[1].lit);
}

/// An oblique ray from a random origin in [−3, 3]³ with a random direction,
/// in a large absorbing box, and a `kind` light ("spot" or "cylinder") at a
/// fixed place whose falloff is drawn from `falloff` (radius half of it):
/// the cases of the two interval tests below, drawn from `r` in that order.
fn oblique(
    r: &mut impl FnMut(f64, f64) -> f64,
    kind: &str,
    falloff: (f64, f64),
) -> (
    mediabench::scene::Ray,
    mediabench::scene::light::PreparedLight,
    f64,
) {
    let (ox, oy, oz) = (r(-3.0, 3.0), r(-3.0, 3.0), r(-3.0, 3.0));
    let (dx, dy, dz) = (r(-1.0, 1.0), r(-1.0, 1.0), r(-1.0, 1.0));
    let falloff = r(falloff.0, falloff.1);
    let text = format!(
        r#"
        [ray]
        origin = [{ox}, {oy}, {oz}]
        direction = [{dx}, {dy}, {dz}]
        [container]
        shape = "box"
        min = [-50, -50, -50]
        max = [50, 50, 50]
        [[media]]
        absorption = 0.1
        [[lights]]
        type = "{kind}"
        location = [0.3, -0.2, 0.1]
        point_at = [1.0, 2.0, 0.5]
        radius = {}
        falloff = {falloff}
        "#,
        0.5 * falloff
    );
    let s = common::scene_from(&text);
    let ray = s.segment(2e10).unwrap().ray;
    let light = mediabench::scene::light::PreparedLight::new(s.lights[0].clone());
    (ray, light, falloff)
}

/// The spot cone interval against a per-point cone test, on rays in
/// general position (oblique to the axis, from inside and outside the
/// cone, towards and away from it): the catalogue's spot rays cross the
/// axis at right angles, where the quadric's leading coefficient is 1 and
/// several wrong forms agree with the right one. A point p is lit when
/// it lies in the forward nappe, (p − L)·axis ≥ |p − L|·cos(falloff);
/// every lit grid point along t ∈ [0, 20] farther than 1e-6 from the
/// interval's ends must lie inside it. The interval may be wider than
/// the lit part (POV-Ray's test keeps [t₁, ∞) where the line leaves the
/// forward nappe for the backward one behind its start, and every sample
/// still tests the cone itself), so only that direction is asserted.
/// Fixed seed; deterministic.
#[test]
fn the_spot_interval_is_the_forward_nappe_on_oblique_rays() {
    use mediabench::sampling::intervals::spot_interval;
    use mediabench::sampling::{Seeded, Uniform};
    let mut u = Seeded::new(41);
    let mut r = |lo: f64, hi: f64| lo + (hi - lo) * u.next();
    let (mut checked, mut lit_points, mut rays_lit) = (0, 0, 0);
    for case in 0..300 {
        let (ray, light, falloff) = oblique(&mut r, "spot", (10.0, 60.0));
        let cos_f = (falloff.to_radians()).cos();
        let iv = spot_interval(&ray, &light);
        let mut any = false;
        for k in 0..=400 {
            let t = 20.0 * k as f64 / 400.0;
            let v = ray.at(t) - light.light.location;
            let lit = v.dot(light.axis) >= v.length() * cos_f;
            let inside = match iv {
                Some((a, b)) => {
                    if (t - a).abs() < 1e-6 || (t - b).abs() < 1e-6 {
                        continue;
                    }
                    t > a && t < b
                }
                None => false,
            };
            if lit {
                assert!(
                    inside,
                    "case {case}, t {t}: lit, outside the interval {iv:?} (falloff {falloff})"
                );
            }
            checked += 1;
            if lit {
                lit_points += 1;
                any = true;
            }
        }
        if any {
            rays_lit += 1;
        }
    }
    // Enough of both kinds to see: many rays cross the cone, many miss it.
    assert!(
        checked > 100_000 && lit_points > 5_000,
        "{checked} {lit_points}"
    );
    assert!((30..270).contains(&rays_lit), "{rays_lit} of 300 rays lit");
}

/// The cylinder interval holds every lit point of a ray that runs along
/// the light's axis (d·axis > 0), on 300 oblique rays from origins on both
/// sides of the light's plane, against a per-point test of the falloff
/// cylinder (in front of the light, within `falloff` of its axis). The
/// catalogue's cylinder rays cross the axis at right angles, where the
/// axial coordinates of the two crossings are equal and their formulas
/// cannot be told apart. Rays against the axis are not asserted: where
/// such a ray leaves the cylinder behind the light's plane, POV-Ray's form
/// sets the far end to (MAX_DISTANCE − k2)/k1, a negative depth, and drops
/// the lit part (docs/povray-media.md §2.2 keeps POV-Ray's form). Fixed
/// seed; deterministic.
#[test]
fn the_cylinder_interval_holds_every_lit_point_on_oblique_rays() {
    use mediabench::sampling::intervals::cylinder_interval;
    use mediabench::sampling::{Seeded, Uniform};
    let mut u = Seeded::new(43);
    let mut r = |lo: f64, hi: f64| lo + (hi - lo) * u.next();
    let (mut rays, mut lit_points, mut behind_lit) = (0, 0, 0);
    while rays < 300 {
        let (ray, light, falloff) = oblique(&mut r, "cylinder", (0.3, 2.0));
        if ray.direction.dot(light.axis) <= 0.0 {
            continue;
        }
        rays += 1;
        let origin_behind = (ray.origin - light.light.location).dot(light.axis) <= 0.0;
        let iv = cylinder_interval(&ray, &light);
        for k in 0..=400 {
            let t = 20.0 * k as f64 / 400.0;
            let v = ray.at(t) - light.light.location;
            let axial = v.dot(light.axis);
            let lit = axial > 0.0 && v.dot(v) - axial * axial <= falloff * falloff;
            if !lit {
                continue;
            }
            let inside = match iv {
                Some((a, b)) => {
                    if (t - a).abs() < 1e-6 || (t - b).abs() < 1e-6 {
                        continue;
                    }
                    t > a && t < b
                }
                None => false,
            };
            assert!(
                inside,
                "ray {rays}, t {t}: lit, outside the interval {iv:?} (falloff {falloff})"
            );
            lit_points += 1;
            if origin_behind {
                behind_lit += 1;
            }
        }
    }
    // Enough lit points, and enough of them on rays that start behind the
    // light's plane, where the entry's axial coordinate is negative.
    assert!(
        lit_points > 2_000 && behind_lit > 800,
        "{lit_points} {behind_lit}"
    );
}

/// The spot cone's tangent tolerance is open at its far end: POV-Ray's
/// `ComputeSpotLightInterval` takes a ray whose discriminant d lies in
/// (−EPSILON, EPSILON] as tangent to the cone (an interval from −b/a on),
/// and a ray with d ≤ −EPSILON as missing it (no interval). Both rays
/// here lie in a plane perpendicular to the axis at h = 2⁻²⁰ in front of
/// the apex and miss the cone (every point is outside it: checked per
/// point); at falloff 60° (cos stored as exactly 0.5, so m = 4) and a ray
/// perpendicular to the axis, a = 1, b = 0 and d = −(h² + z² − 4h²) with
/// every step exact but the two roundings of h² + z². z is the offset
/// from the axis that puts d at exactly −EPSILON (found by stepping z an
/// ulp at a time until it does): that ray gets no interval, and the ray
/// one ulp nearer the cone (d just above −EPSILON) gets the tangent
/// interval, which pins the band's end between them.
#[test]
fn the_spot_tangent_band_ends_at_minus_epsilon() {
    use mediabench::sampling::intervals::{spot_interval, EPSILON, MAX_DISTANCE};
    use mediabench::scene::geometry::{Ray, Vec3};
    use mediabench::scene::light::{Light, LightKind, PreparedLight};
    let mut l = Light::point(Vec3::new(0.0, 0.0, 0.0));
    l.kind = LightKind::Spot {
        point_at: Vec3::new(0.0, -1.0, 0.0),
        cos_radius: 0.75,
        cos_falloff: 0.5,
        tightness: 0.0,
    };
    let light = PreparedLight::new(l);
    assert_eq!(light.axis, Vec3::new(0.0, -1.0, 0.0));
    let h = 2f64.powi(-20);
    let ray_at = |z: f64| Ray {
        origin: Vec3::new(0.0, -h, z),
        direction: Vec3::new(1.0, 0.0, 0.0),
    };
    // The discriminant as the geometry gives it: h² + z² is |v|², the
    // squared distance of the ray's start from the apex, and 4h² is
    // (v·axis)²/cos²(falloff).
    let disc = |z: f64| -((h * h + z * z) - h * h * 4.0);
    let z = (EPSILON + 3.0 * h * h).sqrt();
    let z = (0..64)
        .flat_map(|k| [k, -k])
        .map(|k: i64| f64::from_bits((z.to_bits() as i64 + k) as u64))
        .find(|&z| disc(z) == -EPSILON)
        .expect("an offset whose discriminant is exactly -EPSILON");
    let nearer = f64::from_bits(z.to_bits() - 1);
    assert!(disc(nearer) > -EPSILON && disc(nearer) < 0.0);
    for z in [z, nearer] {
        let ray = ray_at(z);
        for k in 0..=100 {
            let v = ray.at(k as f64 * 0.01) - light.light.location;
            assert!(v.dot(light.axis) < v.length() * 0.5, "z {z}: a lit point");
        }
    }
    assert_eq!(spot_interval(&ray_at(z), &light), None, "z {z}");
    let tangent = spot_interval(&ray_at(nearer), &light);
    assert!(
        matches!(tangent, Some((a, b)) if a == 0.0 && b == MAX_DISTANCE),
        "{tangent:?}"
    );
}
