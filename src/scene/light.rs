//! Light sources: point, spot and cylinder lights, with POV-Ray's falloff,
//! tightness and fade (docs/povray-media.md §2.2, §6.3).
//!
//! Angles are given in degrees as in a .pov file and stored as cosines, as
//! POV-Ray's parser stores them. `inverse_square` is a harness extension
//! (not a POV-Ray light): an isotropic point light whose intensity falls
//! off as 1/d², used by the airlight reference.

use super::geometry::Vec3;
use crate::color::Rgb;

/// POV-Ray's `EPSILON`: light colours below it in every channel count as
/// no light at all (no shadow ray is cast).
pub const LIGHT_EPSILON: f64 = crate::scene::geometry::POV_EPSILON;

/// The kind of light and its shape parameters.
#[derive(Clone, Debug, PartialEq)]
pub enum LightKind {
    /// A point light.
    Point,
    /// A spotlight aimed at `point_at`. `cos_radius` and `cos_falloff`
    /// are the cosines of the radius and falloff angles.
    Spot {
        point_at: Vec3,
        cos_radius: f64,
        cos_falloff: f64,
        tightness: f64,
    },
    /// A cylinder light along `point_at − location`, with radius and
    /// falloff as distances from its axis.
    Cylinder {
        point_at: Vec3,
        radius: f64,
        falloff: f64,
        tightness: f64,
    },
}

/// A light source.
#[derive(Clone, Debug, PartialEq)]
pub struct Light {
    pub kind: LightKind,
    pub location: Vec3,
    pub color: Rgb<f64>,
    pub fade_distance: f64,
    pub fade_power: f64,
    /// POV-Ray's `shadowless`: such lights never scatter in media from
    /// 3.7 on (a physics switch).
    pub shadowless: bool,
    /// `media_interaction` (default on): the light scatters in media.
    pub media_interaction: bool,
    /// `media_attenuation` (default off): atmospheric media attenuate the
    /// light on its way to a sample. Container media always do.
    pub media_attenuation: bool,
    /// Harness extension: intensity ∝ 1/d² (fade is ignored).
    pub inverse_square: bool,
}

impl Light {
    /// A white point light at `location` with POV-Ray's defaults.
    pub fn point(location: Vec3) -> Self {
        Light {
            kind: LightKind::Point,
            location,
            color: Rgb::new(1.0, 1.0, 1.0),
            fade_distance: 0.0,
            fade_power: 0.0,
            shadowless: false,
            media_interaction: true,
            media_attenuation: false,
            inverse_square: false,
        }
    }

    /// The unit axis from the light toward `point_at` (POV-Ray's
    /// `Direction`); zero for point lights.
    pub fn axis(&self) -> Vec3 {
        match &self.kind {
            LightKind::Point => Vec3::default(),
            LightKind::Spot { point_at, .. } | LightKind::Cylinder { point_at, .. } => {
                (*point_at - self.location).normalized()
            }
        }
    }

    /// True for spot and cylinder lights, which split a ray into lit and
    /// unlit parts.
    pub fn has_cone(&self) -> bool {
        !matches!(self.kind, LightKind::Point)
    }
}

/// The ray from a point toward a light: unit direction and distance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightRay {
    pub direction: Vec3,
    pub distance: f64,
}

/// A light prepared for evaluation: the light plus its unit axis.
#[derive(Clone, Debug)]
pub struct PreparedLight {
    pub light: Light,
    pub axis: Vec3,
}

impl PreparedLight {
    /// Prepares `light`.
    pub fn new(light: Light) -> Self {
        let axis = light.axis();
        PreparedLight { light, axis }
    }

    /// The ray from `p` toward the light (POV-Ray's
    /// `ComputeOneWhiteLightRay`). Cylinder lights are parallel: their ray
    /// runs along −axis, over the projected distance.
    #[inline]
    pub fn ray_from(&self, p: Vec3) -> LightRay {
        match self.light.kind {
            LightKind::Cylinder { point_at, .. } => {
                let d = self.light.location - point_at;
                let to_center = self.light.location - p;
                let len = d.length();
                let depth = to_center.dot(d) / len;
                let dir = d.normalized();
                // Parallel light: depth *= -(axis · dir), direction = -axis.
                let a = self.axis.dot(dir);
                LightRay {
                    direction: -self.axis,
                    distance: depth * -a,
                }
            }
            _ => {
                let v = self.light.location - p;
                let l = v.length();
                let inv = 1.0 / l;
                LightRay {
                    direction: Vec3::new(v.x * inv, v.y * inv, v.z * inv),
                    distance: l,
                }
            }
        }
    }

    /// The scalar attenuation of the light reaching `p` along `ray`:
    /// spot or cylinder falloff with tightness, then fade (POV-Ray's
    /// `Attenuate_Light`). Not yet multiplied by the light's colour.
    #[inline]
    pub fn attenuation(&self, p: Vec3, ray: &LightRay) -> f64 {
        // A sample exactly at the light has no direction to it: no light
        // (POV-Ray would divide by zero here).
        if ray.distance.is_nan() || ray.distance <= 0.0 || !ray.direction.is_finite() {
            return 0.0;
        }
        let mut att = 1.0;
        match self.light.kind {
            LightKind::Point => {}
            LightKind::Spot {
                cos_radius,
                cos_falloff,
                tightness,
                ..
            } => {
                let mut cos_theta = ray.direction.dot(self.axis);
                if ray.distance > 0.0 {
                    cos_theta = -cos_theta;
                }
                if cos_theta <= 0.0 {
                    return 0.0;
                }
                att = cos_theta.powf(tightness);
                if cos_radius > 0.0 && cos_theta < cos_radius {
                    att *= cubic_spline(cos_falloff, cos_radius, cos_theta);
                }
            }
            LightKind::Cylinder {
                radius,
                falloff,
                tightness,
                ..
            } => {
                let v = p - self.light.location;
                let k = v.dot(self.axis);
                if k <= 0.0 {
                    return 0.0;
                }
                let perp = Vec3::new(
                    v.x - k * self.axis.x,
                    v.y - k * self.axis.y,
                    v.z - k * self.axis.z,
                );
                let len = perp.length();
                if len >= falloff {
                    return 0.0;
                }
                let dist = 1.0 - len / falloff;
                att = dist.powf(tightness);
                if radius > 0.0 && len > radius {
                    att *= cubic_spline(0.0, 1.0 - radius / falloff, dist);
                }
            }
        }
        if self.light.inverse_square {
            return att / (ray.distance * ray.distance);
        }
        if att > 0.0
            && self.light.fade_power > 0.0
            && self.light.fade_distance.abs() > LIGHT_EPSILON
        {
            att *=
                2.0 / (1.0 + (ray.distance / self.light.fade_distance).powf(self.light.fade_power));
        }
        att
    }
}

/// POV-Ray's `cubic_spline(low, high, pos)`: 0 below `low`, 1 at or above
/// `high`, and (3 − 2p)p² in between with p the normalised position.
#[inline]
pub fn cubic_spline(low: f64, high: f64, pos: f64) -> f64 {
    if pos < low {
        return 0.0;
    }
    if pos >= high {
        return 1.0;
    }
    let p = (pos - low) / (high - low);
    (3.0 - 2.0 * p) * p * p
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fade_power_two_at_distance_three() {
        let mut l = Light::point(Vec3::new(3.0, 0.0, 0.5));
        l.fade_distance = 1.0;
        l.fade_power = 2.0;
        let pl = PreparedLight::new(l);
        let p = Vec3::new(0.0, 0.0, 0.5);
        let r = pl.ray_from(p);
        assert!((r.distance - 3.0).abs() < 1e-15);
        assert!((pl.attenuation(p, &r) - 2.0 / 10.0).abs() < 1e-15);
    }

    #[test]
    fn spot_is_full_inside_radius_and_zero_outside_falloff() {
        let mut l = Light::point(Vec3::new(0.0, 3.0, 0.5));
        l.kind = LightKind::Spot {
            point_at: Vec3::new(0.0, 0.0, 0.5),
            cos_radius: (2.0f64).to_radians().cos(),
            cos_falloff: (5.0f64).to_radians().cos(),
            tightness: 0.0,
        };
        let pl = PreparedLight::new(l);
        let on_axis = Vec3::new(0.0, 0.0, 0.5);
        assert_eq!(pl.attenuation(on_axis, &pl.ray_from(on_axis)), 1.0);
        let outside = Vec3::new(0.0, 0.0, 0.9);
        assert_eq!(pl.attenuation(outside, &pl.ray_from(outside)), 0.0);
    }
}
