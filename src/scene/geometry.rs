//! Vectors, rays and the container shapes a ray's media live in.
//!
//! A scene has one ray. The media segment is the part of that ray inside
//! the container: a box, a sphere, or atmospheric media running from the
//! ray start to a hit distance (docs/povray-media.md §2.1). Geometry is always
//! double precision, as in POV-Ray.

use serde::{Deserialize, Serialize};
use std::ops::{Add, Mul, Neg, Sub};

/// A 3-vector in double precision.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(from = "[f64; 3]", into = "[f64; 3]")]
pub struct Vec3 {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

impl From<[f64; 3]> for Vec3 {
    fn from(a: [f64; 3]) -> Self {
        Vec3::new(a[0], a[1], a[2])
    }
}

impl From<Vec3> for [f64; 3] {
    fn from(v: Vec3) -> Self {
        [v.x, v.y, v.z]
    }
}

impl Vec3 {
    /// A vector from its components.
    pub const fn new(x: f64, y: f64, z: f64) -> Self {
        Vec3 { x, y, z }
    }

    /// The dot product, summed x, y, z in that order (as POV-Ray's `VDot`).
    #[inline(always)]
    pub fn dot(self, o: Vec3) -> f64 {
        self.x * o.x + self.y * o.y + self.z * o.z
    }

    /// The Euclidean length.
    #[inline(always)]
    pub fn length(self) -> f64 {
        self.dot(self).sqrt()
    }

    /// This vector divided by its length, as POV-Ray's `VNormalize` does
    /// it: each component times the reciprocal of the length.
    #[inline(always)]
    pub fn normalized(self) -> Vec3 {
        let inv = 1.0 / self.length();
        Vec3::new(self.x * inv, self.y * inv, self.z * inv)
    }

    /// The component for axis 0, 1 or 2.
    #[inline(always)]
    pub fn axis(self, i: usize) -> f64 {
        match i {
            0 => self.x,
            1 => self.y,
            _ => self.z,
        }
    }

    /// True when every component is finite.
    pub fn is_finite(self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.z.is_finite()
    }
}

impl Add for Vec3 {
    type Output = Vec3;
    #[inline(always)]
    fn add(self, o: Vec3) -> Vec3 {
        Vec3::new(self.x + o.x, self.y + o.y, self.z + o.z)
    }
}

impl Sub for Vec3 {
    type Output = Vec3;
    #[inline(always)]
    fn sub(self, o: Vec3) -> Vec3 {
        Vec3::new(self.x - o.x, self.y - o.y, self.z - o.z)
    }
}

impl Mul<f64> for Vec3 {
    type Output = Vec3;
    #[inline(always)]
    fn mul(self, s: f64) -> Vec3 {
        Vec3::new(self.x * s, self.y * s, self.z * s)
    }
}

impl Neg for Vec3 {
    type Output = Vec3;
    #[inline(always)]
    fn neg(self) -> Vec3 {
        Vec3::new(-self.x, -self.y, -self.z)
    }
}

/// A ray: origin and unit direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    pub origin: Vec3,
    pub direction: Vec3,
}

impl Ray {
    /// The point at distance `t` (POV-Ray's `VEvaluateRay`: o + t·d).
    #[inline(always)]
    pub fn at(&self, t: f64) -> Vec3 {
        Vec3::new(
            self.origin.x + t * self.direction.x,
            self.origin.y + t * self.direction.y,
            self.origin.z + t * self.direction.z,
        )
    }
}

/// What holds the media.
#[derive(Clone, Debug, PartialEq)]
pub enum Container {
    /// An axis-aligned box with fully transmitting surfaces.
    Box { min: Vec3, max: Vec3 },
    /// A sphere with a fully transmitting surface.
    Sphere { center: Vec3, radius: f64 },
    /// Atmospheric media from the ray start to `depth`, or to the sky
    /// (`None`), whose distance depends on the POV-Ray version.
    Atmosphere { depth: Option<f64> },
}

/// Distances below which POV-Ray ignores an intersection on a shadow ray
/// (`SMALL_TOLERANCE` and `SHADOW_TOLERANCE`, both 1e-3).
pub const SHADOW_TOLERANCE: f64 = 1.0e-3;

/// POV-Ray's `DEPTH_TOLERANCE` for boxes, spheres and planes (1e-6, the
/// same in 3.6.1, 3.7.0 and 3.8): an intersection this close to a ray's
/// origin is not reported (docs/povray-media.md §2.1).
pub const DEPTH_TOLERANCE: f64 = 1.0e-6;

/// POV-Ray's `EPSILON` (1e-10): a sphere whose half chord squared is at
/// most this is missed, and so is one behind or beside a ray from outside
/// whose closest approach lies less than this ahead.
pub const POV_EPSILON: f64 = 1.0e-10;

/// The hit distance of a sky ray in POV-Ray 3.7 and later (`BOUND_HUGE`):
/// the length of the ray when it leaves every object.
pub const SKY_DEPTH_37: f64 = 2.0e10;

impl Container {
    /// The parameter interval [t0, t1] of `ray` inside a box or sphere,
    /// or `None` when the ray misses it. t0 may be negative when the ray
    /// starts inside.
    pub fn clip(&self, ray: &Ray) -> Option<(f64, f64)> {
        match self {
            Container::Box { min, max } => {
                let mut t0 = f64::NEG_INFINITY;
                let mut t1 = f64::INFINITY;
                for i in 0..3 {
                    let o = ray.origin.axis(i);
                    let d = ray.direction.axis(i);
                    let (lo, hi) = (min.axis(i), max.axis(i));
                    if d == 0.0 {
                        if o < lo || o > hi {
                            return None;
                        }
                        continue;
                    }
                    let (a, b) = ((lo - o) / d, (hi - o) / d);
                    let (a, b) = if a < b { (a, b) } else { (b, a) };
                    t0 = t0.max(a);
                    t1 = t1.min(b);
                }
                (t0 < t1).then_some((t0, t1))
            }
            Container::Sphere { center, radius } => {
                let oc = ray.origin - *center;
                let b = oc.dot(ray.direction);
                let c = oc.dot(oc) - radius * radius;
                let disc = b * b - c;
                if disc <= 0.0 {
                    return None;
                }
                let s = disc.sqrt();
                Some((-b - s, -b + s))
            }
            Container::Atmosphere { .. } => Some((0.0, f64::INFINITY)),
        }
    }

    /// Distance from `p` (inside the container) along unit `dir` to the
    /// container's surface, for shadow rays. Atmospheres have no surface.
    pub fn exit_distance(&self, p: Vec3, dir: Vec3) -> Option<f64> {
        match self {
            Container::Atmosphere { .. } => None,
            _ => self
                .clip(&Ray {
                    origin: p,
                    direction: dir,
                })
                .map(|(_, t1)| t1)
                .filter(|&t| t > 0.0),
        }
    }

    /// Whether POV-Ray's intersection test of this box or sphere, for
    /// `ray` (a unit direction) whose far intersection (the exit) lies at
    /// `far`, reports that exit (docs/povray-media.md §2.1). A box
    /// reports nothing when its far depth is below [`DEPTH_TOLERANCE`]; a
    /// sphere drops each depth at or below it, and is missed altogether
    /// when its half chord squared is at most [`POV_EPSILON`] or when the
    /// origin is outside (or on) it and the closest approach lies less than
    /// [`POV_EPSILON`] ahead. Atmospheres have no surface: always true.
    pub fn reports_exit(&self, ray: &Ray, far: f64) -> bool {
        match self {
            Container::Box { .. } => far >= DEPTH_TOLERANCE,
            Container::Sphere { .. } => self.sphere_hit(ray) && far > DEPTH_TOLERANCE,
            Container::Atmosphere { .. } => true,
        }
    }

    /// Whether POV-Ray's intersection test of this box or sphere reports
    /// the entry at `near` of a ray that starts outside it: the entry must
    /// lie beyond [`DEPTH_TOLERANCE`], and a sphere must be hit at all (see
    /// [`Container::reports_exit`]). Atmospheres: always true.
    pub fn reports_entry(&self, ray: &Ray, near: f64) -> bool {
        match self {
            Container::Box { .. } => near > DEPTH_TOLERANCE,
            Container::Sphere { .. } => self.sphere_hit(ray) && near > DEPTH_TOLERANCE,
            Container::Atmosphere { .. } => true,
        }
    }

    /// POV-Ray's sphere test before any depth is looked at: false when
    /// the origin is outside or on the sphere and the closest approach is
    /// less than [`POV_EPSILON`] ahead, or when the half chord squared is
    /// at most [`POV_EPSILON`]. The half chord squared is the
    /// discriminant [`Container::clip`] computes, to the bit. True for
    /// other shapes.
    fn sphere_hit(&self, ray: &Ray) -> bool {
        let Container::Sphere { center, radius } = self else {
            return true;
        };
        let oc = ray.origin - *center;
        let b = oc.dot(ray.direction);
        let oc2 = oc.dot(oc);
        let r2 = radius * radius;
        if oc2 >= r2 && -b < POV_EPSILON {
            return false;
        }
        b * b - (oc2 - r2) > POV_EPSILON
    }

    /// True when the container is atmospheric media.
    pub fn is_atmosphere(&self) -> bool {
        matches!(self, Container::Atmosphere { .. })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_clip_gives_entry_and_exit() {
        let b = Container::Box {
            min: Vec3::new(-2.0, -2.0, 0.0),
            max: Vec3::new(2.0, 2.0, 1.0),
        };
        let r = Ray {
            origin: Vec3::new(0.0, 0.0, -5.0),
            direction: Vec3::new(0.0, 0.0, 1.0),
        };
        assert_eq!(b.clip(&r), Some((5.0, 6.0)));
    }

    #[test]
    fn sphere_exit_from_centre_is_radius() {
        let s = Container::Sphere {
            center: Vec3::new(1.0, 2.0, 3.0),
            radius: 2.0,
        };
        let d = s.exit_distance(Vec3::new(1.0, 2.0, 3.0), Vec3::new(0.0, 1.0, 0.0));
        assert_eq!(d, Some(2.0));
    }
}
