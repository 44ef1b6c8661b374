//! The scene model: one ray, the container it crosses, the media inside and
//! the lights (docs/povray-media.md §2, §6).
//!
//! A scene holds no sampling method and no POV-Ray `#version`: those belong
//! to the method configuration (`sampling::MethodConfig`).

pub mod catalogue;
pub mod density;
pub mod format;
pub mod geometry;
pub mod group;
pub mod keywords;
pub mod light;
pub mod majorant;
pub mod medium;
pub mod needs;

pub use density::{Affine, Density, Pattern};
pub use geometry::{Container, Ray, Vec3};
pub use light::{Light, LightKind};
pub use medium::{Medium, Phase};
pub use needs::Needs;

/// A one-ray scene.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// A short identifier (catalogue name or file stem).
    pub name: String,
    /// One line on what the scene stresses.
    pub description: String,
    /// The scene's own tags (smooth, discontinuous, lit, …): its group
    /// is the first group tag among them ([`group::of`]).
    pub tags: Vec<String>,
    /// The ray, with a unit direction.
    pub ray: Ray,
    pub container: Container,
    pub media: Vec<Medium>,
    pub lights: Vec<Light>,
}

/// The part of the ray that carries media: POV-Ray integrates from `origin`
/// (the entry point, or the ray start if it starts inside) over `depth`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MediaSegment {
    /// The media ray: starts at the entry point, unit direction.
    pub ray: Ray,
    /// Length of the segment (POV-Ray's `isect.Depth`).
    pub depth: f64,
    /// Distance from the scene ray's origin to the entry point.
    pub entry: f64,
}

/// Why a scene has no media segment.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SegmentError {
    #[error("the ray misses the container")]
    Miss,
    #[error("the container lies behind the ray origin")]
    Behind,
    #[error("the media segment has zero or non-finite length ({0})")]
    Degenerate(f64),
}

impl Scene {
    /// The media segment, with `sky_depth` the hit distance of a sky ray
    /// (2e10 in POV-Ray 3.7 and later, 1e7 in 3.6).
    pub fn segment(&self, sky_depth: f64) -> Result<MediaSegment, SegmentError> {
        if let Container::Atmosphere { depth } = self.container {
            let depth = depth.unwrap_or(sky_depth);
            if !(depth.is_finite() && depth > 0.0) {
                return Err(SegmentError::Degenerate(depth));
            }
            return Ok(MediaSegment {
                ray: self.ray,
                depth,
                entry: 0.0,
            });
        }
        let (t0, t1) = self.container.clip(&self.ray).ok_or(SegmentError::Miss)?;
        if t1 <= 0.0 {
            return Err(SegmentError::Behind);
        }
        let entry = t0.max(0.0);
        let origin = self.ray.at(entry);
        // POV-Ray restarts the ray at the surface and intersects again, so
        // the depth is the exit distance measured from the entry point.
        let depth = self
            .container
            .exit_distance(origin, self.ray.direction)
            .unwrap_or(t1 - entry);
        if !(depth.is_finite() && depth > 0.0) {
            return Err(SegmentError::Degenerate(depth));
        }
        Ok(MediaSegment {
            ray: Ray {
                origin,
                direction: self.ray.direction,
            },
            depth,
            entry,
        })
    }

    /// Whether POV-Ray's intersection tests find the media segment `seg`
    /// of this scene's box or sphere (docs/povray-media.md §2.1), with the
    /// tracer taking no intersection nearer than `min_depth` to a ray's
    /// origin (`MIN_ISECT_DEPTH` in 3.7 and later). A ray that starts
    /// outside must have its entry reported by the shape
    /// ([`Container::reports_entry`]) and taken (entry ≥ `min_depth`);
    /// then the ray continued from the entry point (or the ray itself, when
    /// it starts inside) must have its exit reported
    /// ([`Container::reports_exit`]) and taken (depth ≥ `min_depth`). When
    /// the entry is skipped, POV-Ray's first hit is the exit, crossed as
    /// if entering, with no interior media on the way; when the exit is
    /// skipped, the ray takes the sky, and interior media are integrated
    /// only up to a surface hit. Either way the ray has no interior media.
    /// Atmospheres are always seen here (a depth whose plane POV-Ray skips
    /// is not modelled).
    pub fn povray_sees(&self, seg: &MediaSegment, min_depth: f64) -> bool {
        let c = &self.container;
        if c.is_atmosphere() {
            return true;
        }
        if seg.entry > 0.0 && !(c.reports_entry(&self.ray, seg.entry) && seg.entry >= min_depth) {
            return false;
        }
        c.reports_exit(&seg.ray, seg.depth) && seg.depth >= min_depth
    }

    /// What this scene needs evaluated; see [`Needs`].
    pub fn needs(&self) -> Needs {
        Needs::of(self)
    }
}
