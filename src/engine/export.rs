//! A scene as a POV-Ray scene file (docs/engine.md §1): the oracle's
//! set-up, an orthographic camera a nanometre wide at the scene's ray so
//! that every pixel traces that ray, a fully transmitting container with
//! interior media (or atmospheric media), the lights, and the
//! configuration's sampling keywords.
//!
//! POV-Ray's own patterns are written as themselves. A harness pattern
//! that POV-Ray's function language can compute becomes a `function`
//! pattern scaled into [0, 1] by a power of two M (POV-Ray wraps a
//! function's value into [0, 1]): `min(max(f, 0), M)/M`, with M put back
//! into the colour map. A pattern POV-Ray cannot express is refused with
//! its reason.

use crate::color::Rgb;
use crate::sampling::PovVersion;
use crate::scene::density::{pov_number, Line, PovExport};
use crate::scene::keywords::MediaSettings;
use crate::scene::{Container, Density, LightKind, Medium, Scene, Vec3};
use std::fmt::Write;

/// The oracle's camera width: small enough that every pixel traces the
/// scene's ray to within rounding (docs/oracle.md §3).
pub const CAMERA_SIZE: f64 = 1e-9;

/// Why a scene cannot be written as a POV-Ray scene.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{scene}: not renderable by POV-Ray: {reason}")]
pub struct Refusal {
    pub scene: String,
    pub reason: String,
}

/// What to export besides the scene.
#[derive(Clone, Debug, PartialEq)]
pub struct ExportOptions {
    /// Sampling keywords of the configuration; they override the
    /// scene's own per-medium keywords.
    pub settings: MediaSettings,
    /// The `#version` line (none: no line).
    pub pov_version: PovVersion,
    /// The orthographic camera's width and height.
    pub camera_size: f64,
}

impl Default for ExportOptions {
    fn default() -> Self {
        ExportOptions {
            settings: MediaSettings::default(),
            pov_version: PovVersion::Declared(3.7),
            camera_size: CAMERA_SIZE,
        }
    }
}

/// The scene as POV-Ray scene-language text, or why it has none.
pub fn export(scene: &Scene, opts: &ExportOptions) -> Result<String, Refusal> {
    let refuse = |reason: String| Refusal {
        scene: scene.name.clone(),
        reason,
    };
    if !(opts.camera_size.is_finite() && opts.camera_size > 0.0) {
        return Err(refuse(format!(
            "camera size {} must be finite and > 0",
            opts.camera_size
        )));
    }
    let mut out = String::new();
    let _ = writeln!(out, "// {}: {}", scene.name, scene.description);
    let _ = writeln!(
        out,
        "// Written by mediabench export: every pixel traces the scene's ray."
    );
    if let PovVersion::Declared(v) = opts.pov_version {
        let _ = writeln!(out, "#version {};", pov_number(v));
    }
    out.push_str("global_settings { assumed_gamma 1.0 ambient_light 0 max_trace_level 10 }\n");
    let (right, up) = image_axes(scene.ray.direction);
    let s = opts.camera_size;
    let _ = writeln!(
        out,
        "camera {{\n  orthographic\n  location {}\n  direction {}\n  right {}\n  up {}\n}}",
        vec(scene.ray.origin),
        vec(scene.ray.direction),
        vec(right * s),
        vec(up * s)
    );
    for (i, light) in scene.lights.iter().enumerate() {
        if light.inverse_square {
            return Err(refuse(format!(
                "light {i} is an inverse-square light, a harness extension POV-Ray does not have"
            )));
        }
        let mut l = format!(
            "light_source {{ {} {}",
            vec(light.location),
            rgb(light.color)
        );
        match &light.kind {
            LightKind::Point => {}
            LightKind::Spot {
                point_at,
                cos_radius,
                cos_falloff,
                tightness,
            } => {
                let _ = write!(
                    l,
                    "\n  spotlight point_at {} radius {} falloff {} tightness {}",
                    vec(*point_at),
                    pov_number(degrees(*cos_radius)),
                    pov_number(degrees(*cos_falloff)),
                    pov_number(*tightness)
                );
            }
            LightKind::Cylinder {
                point_at,
                radius,
                falloff,
                tightness,
            } => {
                let _ = write!(
                    l,
                    "\n  cylinder point_at {} radius {} falloff {} tightness {}",
                    vec(*point_at),
                    pov_number(*radius),
                    pov_number(*falloff),
                    pov_number(*tightness)
                );
            }
        }
        if light.fade_distance != 0.0 || light.fade_power != 0.0 {
            let _ = write!(
                l,
                "\n  fade_distance {} fade_power {}",
                pov_number(light.fade_distance),
                pov_number(light.fade_power)
            );
        }
        if light.shadowless {
            l.push_str("\n  shadowless");
        }
        if !light.media_interaction {
            l.push_str("\n  media_interaction off");
        }
        if light.media_attenuation {
            l.push_str("\n  media_attenuation on");
        }
        l.push_str(" }\n");
        out.push_str(&l);
    }
    let region = region_corners(scene);
    let mut media = String::new();
    for (i, m) in scene.media.iter().enumerate() {
        if m.list != 0 {
            return Err(refuse(format!(
                "medium {i} belongs to media list {}: POV-Ray 3.7 merges every list, and the \
                 exporter writes one interior",
                m.list
            )));
        }
        media.push_str(
            &medium(m, &opts.settings, &region).map_err(|r| refuse(format!("medium {i}: {r}")))?,
        );
    }
    const CLEAR: &str = "texture { pigment { rgbt 1 } finish { ambient 0 diffuse 0 specular 0 phong 0 reflection 0 } }";
    match &scene.container {
        Container::Box { min, max } => {
            let _ = writeln!(
                out,
                "box {{ {}, {} hollow\n  material {{ {CLEAR}\n    interior {{\n{media}    }} }} }}",
                vec(*min),
                vec(*max)
            );
        }
        Container::Sphere { center, radius } => {
            let _ = writeln!(
                out,
                "sphere {{ {}, {} hollow\n  material {{ {CLEAR}\n    interior {{\n{media}    }} }} }}",
                vec(*center),
                pov_number(*radius)
            );
        }
        Container::Atmosphere { depth } => {
            out.push_str(&media);
            if let Some(d) = depth {
                // A black, shadowless plane across the ray at the given
                // depth ends the atmosphere there, as the sky ends it
                // otherwise; it contributes no colour and casts no shadow.
                let dir = scene.ray.direction;
                let _ = writeln!(
                    out,
                    "plane {{ {}, {} pigment {{ rgb 0 }} finish {{ ambient 0 diffuse 0 specular 0 phong 0 reflection 0 }} no_shadow }}",
                    vec(-dir),
                    pov_number(-(scene.ray.origin.dot(dir) + d))
                );
            }
        }
    }
    Ok(out)
}

/// One `media { … }` block, or why it cannot be written.
fn medium(m: &Medium, cfg: &MediaSettings, region: &[Vec3]) -> Result<String, String> {
    let mut s = String::from("      media {\n");
    if !m.absorption.is_zero() {
        let _ = writeln!(s, "        absorption {}", rgb_vec(m.absorption));
    }
    if !m.emission.is_zero() {
        let _ = writeln!(s, "        emission {}", rgb_vec(m.emission));
    }
    if !m.scattering.is_zero() {
        let mut sc = format!(
            "        scattering {{ {}, {}",
            m.phase.type_number(),
            rgb_vec(m.scattering)
        );
        if let crate::scene::Phase::HenyeyGreenstein { eccentricity } = m.phase {
            let _ = write!(sc, " eccentricity {}", pov_number(eccentricity));
        }
        if m.extinction_factor != 1.0 {
            let _ = write!(sc, " extinction {}", pov_number(m.extinction_factor));
        }
        sc.push_str(" }\n");
        s.push_str(&sc);
    }
    for (j, d) in m.densities.iter().enumerate() {
        s.push_str(
            &density(d, region).map_err(|r| format!("density {j} ({}): {r}", d.pattern.name()))?,
        );
    }
    let k = cfg.or(m.settings);
    if let Some(n) = k.method {
        if crate::sampling::Method::from_number(n).is_some_and(|m| m.whole_ray()) {
            return Err(format!(
                "method {n} is one of mediabench's whole-ray estimators (docs/radiance.md), not a POV-Ray method (POV-Ray has methods 1, 2 and 3)"
            ));
        }
    }
    s.push_str(&keywords(&k));
    s.push_str("      }\n");
    Ok(s)
}

/// The sampling keywords that are set, in oracle.inc's order.
fn keywords(k: &MediaSettings) -> String {
    let mut s = String::new();
    let mut put = |name: &str, v: String| {
        let _ = writeln!(s, "        {name} {v}");
    };
    if let Some(v) = k.method {
        put("method", v.to_string());
    }
    if let Some(v) = k.intervals {
        put("intervals", v.to_string());
    }
    if let Some(min) = k.samples_min {
        match k.samples_max {
            Some(max) => put("samples", format!("{min}, {max}")),
            None => put("samples", min.to_string()),
        }
    }
    if let Some(v) = k.variance {
        put("variance", pov_number(v));
    }
    if let Some(v) = k.confidence {
        put("confidence", pov_number(v));
    }
    if let Some(v) = k.ratio {
        put("ratio", pov_number(v));
    }
    if let Some(v) = k.jitter {
        put("jitter", pov_number(v));
    }
    if let Some(v) = k.aa_level {
        put("aa_level", v.to_string());
    }
    if let Some(v) = k.aa_threshold {
        put("aa_threshold", pov_number(v));
    }
    s
}

/// One `density { … }` block: POV-Ray's own pattern, or a scaled
/// function, with the density's colour and transforms.
fn density(d: &Density, region: &[Vec3]) -> Result<String, String> {
    let white = d.color == Rgb::new(1.0, 1.0, 1.0);
    let body = match d.pattern.pov() {
        PovExport::Plain => {
            return Ok(format!("        density {{ rgb {} }}\n", rgb_vec(d.color)));
        }
        PovExport::Refused(why) => return Err(why),
        PovExport::Pattern(text) => {
            if white {
                text
            } else {
                format!("{text} {}", color_map(d.color, 1.0)?)
            }
        }
        PovExport::Function { expr, max } => {
            let bound = match max {
                Some(m) => m,
                None => region_bound(d, region),
            };
            let m = power_of_two_at_or_above(bound).ok_or_else(|| {
                format!(
                    "its bound {bound:e} over the container has no power of two within float range"
                )
            })?;
            let f = format!(
                "function {{ min(max({expr}, 0), {m})/{m} }}",
                m = pov_number(m)
            );
            if white && m == 1.0 {
                f
            } else {
                format!("{f} {}", color_map(d.color, m)?)
            }
        }
    };
    Ok(format!("        density {{ {body}{} }}\n", transforms(d)?))
}

/// `color_map { [0 rgb 0] [1 rgb C·M] }`; C·M must be exact in float.
fn color_map(c: Rgb<f64>, m: f64) -> Result<String, String> {
    let top = c.scale(m);
    for (&v, &t) in c.0.iter().zip(&top.0) {
        // A power of two commutes with rounding to float unless the
        // product overflows or leaves the normal range.
        let f = t as f32;
        if !f.is_finite() || (v != 0.0 && !f.is_normal()) || f as f64 != (v as f32) as f64 * m {
            return Err(format!(
                "the colour {} times the scale {m} is not exact in POV-Ray's float colours",
                rgb_vec(c)
            ));
        }
    }
    Ok(format!(
        "color_map {{ [0 rgb 0] [1 rgb {}] }}",
        rgb_vec(top)
    ))
}

/// The density's transforms as `scale` and `translate`: the inverse map
/// is diagonal (the scene format has only scale and translate), so the
/// object's transform is one scale and one translate. Each factor is
/// chosen so that POV-Ray's inverse, 1/s, is the harness's exactly.
fn transforms(d: &Density) -> Result<String, String> {
    let a = d.inverse;
    if a.is_identity() {
        return Ok(String::new());
    }
    for i in 0..3 {
        for j in 0..3 {
            if i != j && a.a[i][j] != 0.0 {
                return Err("a transform that is not a scale and a translate".into());
            }
        }
    }
    let inv = [a.a[0][0], a.a[1][1], a.a[2][2]];
    let mut s = String::new();
    if inv != [1.0; 3] {
        let sc: Vec<f64> = inv.iter().map(|&v| reciprocal_of(v)).collect();
        let _ = write!(s, " scale {}", vec(Vec3::new(sc[0], sc[1], sc[2])));
    }
    if a.b != [0.0; 3] {
        // q = p/s + b, so the object moved by t = −b·s.
        let t: Vec<f64> = (0..3).map(|i| -a.b[i] / inv[i]).collect();
        let _ = write!(s, " translate {}", vec(Vec3::new(t[0], t[1], t[2])));
    }
    Ok(s)
}

/// A number s with 1/s == v exactly, near 1/v.
fn reciprocal_of(v: f64) -> f64 {
    let mut s = 1.0 / v;
    for _ in 0..4 {
        if 1.0 / s == v {
            return s;
        }
        s = if 1.0 / s > v {
            next_up(s)
        } else {
            next_down(s)
        };
    }
    1.0 / v
}

fn next_up(x: f64) -> f64 {
    f64::from_bits(if x >= 0.0 {
        x.to_bits() + 1
    } else {
        x.to_bits() - 1
    })
}

fn next_down(x: f64) -> f64 {
    f64::from_bits(if x > 0.0 {
        x.to_bits() - 1
    } else {
        x.to_bits() + 1
    })
}

/// The smallest power of two at or above `b` (1 for b ≤ 1), within the
/// range where colour-map scaling stays exact in float.
fn power_of_two_at_or_above(b: f64) -> Option<f64> {
    if !b.is_finite() {
        return None;
    }
    let mut m = 1.0f64;
    while m < b {
        m *= 2.0;
        if m > 2f64.powi(100) {
            return None;
        }
    }
    Some(m)
}

/// The corners of a box holding every point a view or shadow ray of the
/// scene samples, in world space: the container's bounding box, or, for
/// atmospheric media, the box of the ray's segment and the lights.
fn region_corners(scene: &Scene) -> Vec<Vec3> {
    let (lo, hi) = match &scene.container {
        Container::Box { min, max } => (*min, *max),
        Container::Sphere { center, radius } => {
            let r = Vec3::new(*radius, *radius, *radius);
            (*center - r, *center + r)
        }
        Container::Atmosphere { depth } => {
            let d = depth.unwrap_or(crate::scene::geometry::SKY_DEPTH_37);
            let mut pts = vec![scene.ray.origin, scene.ray.at(d)];
            pts.extend(scene.lights.iter().map(|l| l.location));
            let f = |g: fn(f64, f64) -> f64, init: f64| {
                pts.iter().fold(Vec3::new(init, init, init), |a, p| {
                    Vec3::new(g(a.x, p.x), g(a.y, p.y), g(a.z, p.z))
                })
            };
            (f(f64::min, f64::INFINITY), f(f64::max, f64::NEG_INFINITY))
        }
    };
    (0..8)
        .map(|k| {
            Vec3::new(
                if k & 1 == 0 { lo.x } else { hi.x },
                if k & 2 == 0 { lo.y } else { hi.y },
                if k & 4 == 0 { lo.z } else { hi.z },
            )
        })
        .collect()
}

/// The pattern's largest value over the region's box, from the pattern's
/// own bounds along every segment between two corners. The patterns
/// without a global maximum (linear, exponential) are monotone along
/// their axis, so their largest value over a box is at a corner, and a
/// segment's bound covers its ends.
fn region_bound(d: &Density, corners: &[Vec3]) -> f64 {
    let q: Vec<Vec3> = corners.iter().map(|&p| d.inverse.apply(p)).collect();
    let mut m = 0.0f64;
    for i in 0..q.len() {
        for j in i + 1..q.len() {
            let line = Line {
                q0: q[i],
                q1: q[j] - q[i],
            };
            m = m.max(d.pattern.bounds(&line, 0.0, 1.0).1);
        }
    }
    m
}

/// The spotlight angle in degrees whose cosine, computed as the scene
/// format and POV-Ray compute it, is `c`: the shortest decimal that does.
fn degrees(c: f64) -> f64 {
    let cos = |deg: f64| (deg * std::f64::consts::PI / 180.0).cos();
    let d0 = c.acos().to_degrees();
    for digits in 1..=17 {
        let d: f64 = format!("{:.*e}", digits - 1, d0).parse().unwrap_or(d0);
        if cos(d) == c {
            return d;
        }
    }
    let mut d = d0;
    for _ in 0..64 {
        if cos(d) == c {
            return d;
        }
        d = if cos(d) > c { next_up(d) } else { next_down(d) };
    }
    d0
}

/// Image axes for a view direction, as the replay's camera takes them.
pub use crate::replay::image_axes;

fn vec(v: Vec3) -> String {
    format!(
        "<{}, {}, {}>",
        pov_number(v.x),
        pov_number(v.y),
        pov_number(v.z)
    )
}

fn rgb_vec(c: Rgb<f64>) -> String {
    format!(
        "<{}, {}, {}>",
        pov_number(c.0[0]),
        pov_number(c.0[1]),
        pov_number(c.0[2])
    )
}

fn rgb(c: Rgb<f64>) -> String {
    format!("rgb {}", rgb_vec(c))
}
