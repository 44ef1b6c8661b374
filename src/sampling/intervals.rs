//! Building a ray's media intervals: lit and unlit segments from the light
//! cones and cylinders, then sampling intervals shared out by `ratio`
//! (docs/povray-media.md §2.2 to §2.4).
//!
//! The layout depends only on geometry and settings, never on random
//! draws, so a plan builds it once per (scene, configuration).

use super::profile::{RatioWeight, Switches};
use crate::scene::geometry::Ray;
use crate::scene::light::{LightKind, PreparedLight};

/// POV-Ray's `MAX_DISTANCE`: open ends of a light cone.
pub const MAX_DISTANCE: f64 = 1.0e7;
/// POV-Ray's `SMALL_TOLERANCE`.
pub const SMALL_TOLERANCE: f64 = 1.0e-3;
/// POV-Ray's `EPSILON`.
pub use crate::scene::geometry::POV_EPSILON as EPSILON;

/// A lit or unlit piece of the ray (POV-Ray's `LitInterval`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    pub lit: bool,
    pub s0: f64,
    pub s1: f64,
}

impl Segment {
    /// Its length, s1 − s0.
    pub fn ds(&self) -> f64 {
        self.s1 - self.s0
    }
}

/// Where along the ray one light can reach (POV-Ray's `LightSourceEntry`):
/// a sample at distance d is tested against the light when s0 ≤ d ≤ s1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightWindow {
    /// Index into the plan's light list.
    pub light: usize,
    pub s0: f64,
    pub s1: f64,
}

/// One sampling interval (POV-Ray's `MediaInterval`, without its sums).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IntervalSpec {
    pub lit: bool,
    pub s0: f64,
    pub s1: f64,
    pub ds: f64,
}

/// The ray's segments and the lights' windows, with how much cone work
/// building them took.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LitLayout {
    pub segments: Vec<Segment>,
    pub windows: Vec<LightWindow>,
    /// Ray/cone and ray/cylinder tests performed.
    pub cone_tests: u32,
}

/// Which of the plan's lights take part in building lit segments.
pub struct LightRole<'a> {
    pub light: &'a PreparedLight,
    /// Index into the plan's light list.
    pub index: usize,
}

/// Builds the lit and unlit segments of `[0, depth]` for the
/// media-interacting `lights` (§2.2).
///
/// Point lights light the whole ray. Spot and cylinder lights light the
/// part of the ray inside their falloff cone or cylinder. Under
/// `lit_interval_bug` (3.6) every light is kept, even when its cone is
/// missed, with whatever interval its test left behind.
pub fn lit_segments(ray: &Ray, depth: f64, lights: &[LightRole<'_>], sw: &Switches) -> LitLayout {
    let mut layout = LitLayout::default();
    for role in lights {
        let (hit, t1, t2) = match role.light.light.kind {
            LightKind::Point => (true, 0.0, depth),
            LightKind::Spot { .. } => {
                layout.cone_tests += 1;
                match spot_interval(ray, role.light) {
                    Some((a, b)) => ((a < depth) && (b > SMALL_TOLERANCE), a, b),
                    None => (false, 0.0, 0.0),
                }
            }
            LightKind::Cylinder { .. } => {
                layout.cone_tests += 1;
                match cylinder_interval(ray, role.light) {
                    Some((a, b)) => ((a < depth) && (b > SMALL_TOLERANCE), a, b),
                    None => (false, 0.0, 0.0),
                }
            }
        };
        if hit || sw.lit_interval_bug {
            layout.windows.push(LightWindow {
                light: role.index,
                s0: t1.max(0.0),
                s1: t2.min(depth),
            });
        }
    }
    layout.segments = union_segments(&layout.windows, depth);
    layout
}

/// The sweep that turns light windows into alternating unlit and lit
/// segments: starts and ends are sorted separately, then merged.
fn union_segments(windows: &[LightWindow], depth: f64) -> Vec<Segment> {
    if windows.is_empty() {
        return vec![Segment {
            lit: false,
            s0: 0.0,
            s1: depth,
        }];
    }
    let mut s0: Vec<f64> = windows.iter().map(|w| w.s0).collect();
    let mut s1: Vec<f64> = windows.iter().map(|w| w.s1).collect();
    s0.sort_by(f64::total_cmp);
    s1.sort_by(f64::total_cmp);
    let mut out = Vec::with_capacity(2 * windows.len() + 1);
    if s0[0] > 0.0 {
        out.push(Segment {
            lit: false,
            s0: 0.0,
            s1: s0[0],
        });
    }
    out.push(Segment {
        lit: true,
        s0: s0[0],
        s1: s1[0],
    });
    for i in 1..windows.len() {
        let last = out.last().expect("one lit segment pushed").s1;
        if s0[i] > last {
            out.push(Segment {
                lit: false,
                s0: last,
                s1: s0[i],
            });
            out.push(Segment {
                lit: true,
                s0: s0[i],
                s1: s1[i],
            });
        } else if s1[i] > last {
            out.last_mut().expect("non-empty").s1 = s1[i];
        }
    }
    let last = out.last().expect("non-empty").s1;
    if last < depth {
        out.push(Segment {
            lit: false,
            s0: last,
            s1: depth,
        });
    }
    out
}

/// The ray's interval inside a spotlight's falloff cone, forward nappe
/// only (POV-Ray's `ComputeSpotLightInterval`).
pub fn spot_interval(ray: &Ray, light: &PreparedLight) -> Option<(f64, f64)> {
    let LightKind::Spot { cos_falloff, .. } = light.light.kind else {
        return None;
    };
    let m = 1.0 / (cos_falloff * cos_falloff);
    let v1 = ray.origin - light.light.location;
    let k1 = ray.direction.dot(light.axis);
    let k2 = v1.dot(light.axis);
    let l = v1.length();
    let inside = if l > EPSILON {
        k2 / l >= cos_falloff
    } else {
        false
    };
    if k1 <= 0.0 && k2 < 0.0 {
        return None;
    }
    let k3 = v1.dot(ray.direction);
    let k4 = v1.dot(v1);
    let a = 1.0 - k1 * k1 * m;
    let b = k3 - k1 * k2 * m;
    let c = k4 - k2 * k2 * m;
    if a != 0.0 {
        let d = b * b - a * c;
        if d > EPSILON {
            let d = d.sqrt();
            let mut t1 = (-b + d) / a;
            let mut t2 = (-b - d) / a;
            if t1 > t2 {
                std::mem::swap(&mut t1, &mut t2);
            }
            let l1 = k2 + t1 * k1;
            let l2 = k2 + t2 * k1;
            if l1 <= 0.0 && l2 <= 0.0 {
                return None;
            }
            if l1 <= 0.0 || l2 <= 0.0 {
                if l1 <= 0.0 {
                    if inside {
                        t1 = 0.0;
                        t2 = if t2 > 0.0 { t2 } else { MAX_DISTANCE };
                    } else {
                        t1 = t2;
                        t2 = MAX_DISTANCE;
                    }
                } else if inside {
                    t2 = t1;
                    t1 = 0.0;
                } else {
                    t2 = MAX_DISTANCE;
                }
            }
            Some((t1, t2))
        } else if d > -EPSILON {
            if inside {
                Some((0.0, -b / a))
            } else {
                Some((-b / a, MAX_DISTANCE))
            }
        } else {
            None
        }
    } else if inside {
        Some((0.0, -c / b))
    } else {
        None
    }
}

/// The ray's interval inside a cylinder light's falloff cylinder (POV-Ray's
/// `ComputeCylinderLightInterval`).
pub fn cylinder_interval(ray: &Ray, light: &PreparedLight) -> Option<(f64, f64)> {
    let LightKind::Cylinder { falloff, .. } = light.light.kind else {
        return None;
    };
    let v1 = ray.origin - light.light.location;
    let k1 = ray.direction.dot(light.axis);
    let k2 = v1.dot(light.axis);
    if k1 <= 0.0 && k2 < 0.0 {
        return None;
    }
    let a = 1.0 - k1 * k1;
    if a == 0.0 {
        return None;
    }
    let k3 = v1.dot(ray.direction);
    let k4 = v1.dot(v1);
    let b = k3 - k1 * k2;
    let c = k4 - k2 * k2 - falloff * falloff;
    let d = b * b - a * c;
    if d <= EPSILON {
        return None;
    }
    let d = d.sqrt();
    let mut t1 = (-b + d) / a;
    let mut t2 = (-b - d) / a;
    if t1 > t2 {
        std::mem::swap(&mut t1, &mut t2);
    }
    let l1 = k2 + t1 * k1;
    let l2 = k2 + t2 * k1;
    if l1 <= 0.0 && l2 <= 0.0 {
        return None;
    }
    if l1 <= 0.0 || l2 <= 0.0 {
        if l1 <= 0.0 {
            t1 = 0.0;
        } else {
            t2 = (MAX_DISTANCE - k2) / k1;
        }
    }
    Some((t1, t2))
}

/// The documented error of POV-Ray 3.1 and the 3.6 documentation.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("Too few sampling intervals. ({segments} lit and unlit segments, intervals {intervals})")]
pub struct TooFewIntervals {
    pub segments: usize,
    pub intervals: u32,
}

/// What the interval split needs from the controlling medium.
#[derive(Clone, Copy, Debug)]
pub struct SplitSettings {
    pub intervals: u32,
    pub ratio: f64,
    /// The controlling medium has no density (POV-Ray's `is_constant`).
    pub is_constant: bool,
}

/// Splits segments into sampling intervals (§2.3): N = max(intervals,
/// segments); one segment gives N uniform intervals (or one, for constant
/// unlit media); several share N by ratio as n_i = ⌊w_i/Σw·N⌋ + 1, capped so
/// that every later segment keeps one. Appends the guard intervals of §2.3.
pub fn sampling_intervals(
    segments: &[Segment],
    depth: f64,
    split: SplitSettings,
    sw: &Switches,
    out: &mut Vec<IntervalSpec>,
) -> Result<(), TooFewIntervals> {
    out.clear();
    let count = segments.len();
    let n_total = (split.intervals as usize).max(count);
    if count == 1 {
        let seg = segments[0];
        if !seg.lit && split.is_constant && sw.constant_shortcut {
            out.push(IntervalSpec {
                lit: false,
                s0: seg.s0,
                s1: seg.s1,
                ds: seg.ds(),
            });
        } else {
            push_uniform(seg, n_total, sw.lit_flag_all || seg.lit, out);
        }
    } else {
        if sw.too_few_intervals_error && count > split.intervals as usize {
            return Err(TooFewIntervals {
                segments: count,
                intervals: split.intervals,
            });
        }
        let weight = |s: &Segment| {
            let w = if s.lit {
                split.ratio
            } else {
                1.0 - split.ratio
            };
            match sw.ratio_weight {
                RatioWeight::PerSegment => w,
                RatioWeight::Length => w * s.ds(),
            }
        };
        let sum: f64 = segments.iter().map(weight).sum();
        let mut remaining = n_total;
        for (i, seg) in segments.iter().enumerate() {
            let share = weight(seg) / sum * n_total as f64;
            // POV-Ray casts the share to size_t; a negative or NaN share
            // (ratio outside [0, 1]) is undefined there, and counts as 0 here.
            let floor = if share >= 0.0 {
                share.min(1e15) as usize
            } else {
                0
            };
            let cap = remaining + i + 1 - count;
            let n = (floor + 1).min(cap);
            push_uniform(*seg, n, seg.lit, out);
            remaining -= n;
        }
    }
    add_guards(depth, out);
    Ok(())
}

/// Splits one segment into `n` equal intervals, as s0 + delta·i.
fn push_uniform(seg: Segment, n: usize, lit: bool, out: &mut Vec<IntervalSpec>) {
    let delta = seg.ds() / n as f64;
    for i in 0..n {
        out.push(IntervalSpec {
            lit,
            s0: seg.s0 + delta * i as f64,
            s1: seg.s0 + delta * (i + 1) as f64,
            ds: delta,
        });
    }
}

/// The guards: an unlit interval before the first one if it starts after
/// 0, and after the last if rounding left it short of the depth (the
/// "rounding sliver" of docs/povray-370-observed.md §1).
pub fn add_guards(depth: f64, out: &mut Vec<IntervalSpec>) {
    if let Some(first) = out.first().copied() {
        if first.s0 > 0.0 {
            out.insert(
                0,
                IntervalSpec {
                    lit: false,
                    s0: 0.0,
                    s1: first.s0,
                    ds: first.s0,
                },
            );
        }
    }
    if let Some(last) = out.last().copied() {
        if last.s1 < depth {
            out.push(IntervalSpec {
                lit: false,
                s0: last.s1,
                s1: depth,
                ds: depth - last.s1,
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::profile::ProfileId;

    fn seg(lit: bool, s0: f64, s1: f64) -> Segment {
        Segment { lit, s0, s1 }
    }

    #[test]
    fn ratio_split_of_three_segments() {
        // unlit, lit, unlit with intervals 1: N = 3, weights 0.1, 0.9, 0.1,
        // Σ = 1.1: n = ⌊0.1/1.1·3⌋+1 = 1, then ⌊0.9/1.1·3⌋+1 = 3 capped at 1,
        // then 1.
        let segs = [
            seg(false, 0.0, 0.3),
            seg(true, 0.3, 0.7),
            seg(false, 0.7, 1.0),
        ];
        let mut out = Vec::new();
        let split = SplitSettings {
            intervals: 1,
            ratio: 0.9,
            is_constant: true,
        };
        sampling_intervals(&segs, 1.0, split, &ProfileId::Pov370.switches(), &mut out).unwrap();
        assert_eq!(out.len(), 3);
        assert!(out[1].lit && !out[0].lit && !out[2].lit);
    }
}
