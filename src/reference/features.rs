//! Where the reference integrands have kinks and jumps, and bounds on the
//! densities over a stretch of line (docs/povray-media.md §3.1 step 2 for the
//! density model; scene/density.rs for each pattern's definition).
//!
//! Along a line p(t) = o + t·d a density's pattern point is affine in t,
//! q(t) = q₀ + t·q₁, so every pattern's features are found in closed form:
//!
//! | pattern | breakpoints in t |
//! |---|---|
//! | gradient | r = q·v crossing 1, 2, 3, … (wrap), 0, −1.00001k and −1.00001k − 1 (POV-Ray's ramp_wave) |
//! | spherical | |q| = 1, and the closest approach to the centre (the cusp) |
//! | linear | the clip at 0 |
//! | exponential | no kink; where it has decayed by e^{−ℓ}, ℓ = 1/4, 1/2, …, 512, from the range's dense end (its length scale) |
//! | gaussian | the closest approach and ±1, 2, 4, 8 widths from it |
//! | bands | every half period |
//! | noise | every lattice plane (C² joins) |
//! | step | the six slab planes |
//! | shell | |q| = radius ± thickness/2 |
//! | checker | every integer plane |
//!
//! [`Far`] says how a density behaves far along the line, so that a very
//! long ray need not enumerate one breakpoint per period. Each pattern
//! computes its own features (scene/density/, one file per pattern).

pub use crate::scene::density::line::quadratic_roots;
use crate::scene::density::{Density, Line};
pub use crate::scene::density::{Far, RAMP_MOD};
use crate::scene::geometry::Vec3;

/// A density seen along one line: the reference code asks its pattern
/// (scene::density) for the features below.
#[derive(Clone, Debug)]
pub struct LineDensity<'a> {
    pub density: &'a Density,
    pub line: Line,
}

impl<'a> LineDensity<'a> {
    /// `density` along the world line o + t·d.
    pub fn new(density: &'a Density, o: Vec3, d: Vec3) -> Self {
        LineDensity {
            density,
            line: Line::new(&density.inverse, o, d),
        }
    }

    /// Appends the breakpoints in [lo, hi] (unsorted) when `out` is given;
    /// returns how many there are (an upper estimate).
    pub fn breaks(&self, lo: f64, hi: f64, out: Option<&mut Vec<f64>>) -> f64 {
        self.density.pattern.breaks(&self.line, lo, hi, out)
    }

    /// True when the density is constant between its breakpoints (hard
    /// steps, shells, checkers, or any pattern that does not vary along
    /// this line).
    pub fn piecewise_constant(&self) -> bool {
        self.line.is_still() || self.density.pattern.piecewise_constant()
    }

    /// Stretches of the line where the density is constant (`None`) or
    /// periodic with a period (`Some(P)`), as (lo, hi, period); possibly
    /// unbounded. A stretch not listed is irregular.
    pub fn regions(&self) -> Vec<(f64, f64, Option<f64>)> {
        if self.line.is_still() {
            return vec![(f64::NEG_INFINITY, f64::INFINITY, None)];
        }
        self.density.pattern.regions(&self.line)
    }

    /// How the density behaves for large t.
    pub fn far(&self) -> Far {
        if self.line.is_still() {
            return Far::EVERYWHERE;
        }
        self.density.pattern.far(&self.line)
    }

    /// True when a breakpoint of this density lies strictly inside
    /// (a, b). Breakpoints at a or b themselves (a piece of a partition
    /// made from them) do not count.
    pub fn break_inside(&self, a: f64, b: f64) -> bool {
        self.density.pattern.break_inside(&self.line, a, b)
    }

    /// Bounds [lo, hi] of the pattern value (before the colour) over
    /// t ∈ [a, b]: the pattern's minorant and majorant there
    /// (`PatternFn::bounds`).
    pub fn bounds(&self, a: f64, b: f64) -> (f64, f64) {
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        self.density.pattern.bounds(&self.line, a, b)
    }
}

/// The t where the line o + t·d crosses the cone about `axis` (unit) with
/// apex `apex` and cos(half angle) = `c` (both nappes; extra points are
/// harmless as breakpoints). c = 0 gives the plane through the apex.
pub fn cone_crossings(o: Vec3, d: Vec3, apex: Vec3, axis: Vec3, c: f64, out: &mut Vec<f64>) {
    let v = o - apex;
    let (k1, k2) = (d.dot(axis), v.dot(axis));
    if c == 0.0 {
        if k1 != 0.0 {
            out.push(-k2 / k1);
        }
        return;
    }
    // (w·a)² = c²|w|² with w = v + t d, written as
    // s²(w·a)² = c²|w⊥|², s² = (1 − c)(1 + c): well conditioned for the
    // narrow cones where 1 − c² is tiny.
    let s2 = (1.0 - c) * (1.0 + c);
    let c2 = c * c;
    let dp = d - axis * k1;
    let vp = v - axis * k2;
    quadratic_roots(
        s2 * k1 * k1 - c2 * dp.dot(dp),
        2.0 * (s2 * k1 * k2 - c2 * vp.dot(dp)),
        s2 * k2 * k2 - c2 * vp.dot(vp),
        out,
    );
}

/// The t where the line's distance from the axis line (apex, unit axis)
/// equals `r`.
pub fn cylinder_crossings(o: Vec3, d: Vec3, apex: Vec3, axis: Vec3, r: f64, out: &mut Vec<f64>) {
    let v = o - apex;
    let (k1, k2) = (d.dot(axis), v.dot(axis));
    quadratic_roots(
        d.dot(d) - k1 * k1,
        2.0 * (v.dot(d) - k1 * k2),
        v.dot(v) - k2 * k2 - r * r,
        out,
    );
}

/// The stretch of [a, b] where every density is constant or periodic with
/// one common period, of at least `min_periods` periods: (lo, hi, P).
pub fn periodic_window(
    dens: &[LineDensity<'_>],
    a: f64,
    b: f64,
    min_periods: f64,
) -> Option<(f64, f64, f64)> {
    let mut cands: Vec<(f64, f64, Option<f64>)> = vec![(a, b, None)];
    for l in dens {
        let regs = l.regions();
        let mut next = Vec::new();
        for &(lo, hi, p) in &cands {
            for &(rl, rh, q) in &regs {
                let (nl, nh) = (lo.max(rl), hi.min(rh));
                if !(nh > nl) {
                    continue;
                }
                let period = match (p, q) {
                    (None, x) | (x, None) => x,
                    (Some(p), Some(q)) if (p - q).abs() <= 1e-12 * p => Some(p),
                    _ => continue,
                };
                next.push((nl, nh, period));
            }
        }
        next.truncate(16);
        cands = next;
        if cands.is_empty() {
            return None;
        }
    }
    cands
        .into_iter()
        .filter_map(|(lo, hi, p)| p.map(|p| (lo, hi, p)))
        .filter(|&(lo, hi, p)| (hi - lo) / p >= min_periods)
        .max_by(|x, y| ((x.1 - x.0) / x.2).total_cmp(&((y.1 - y.0) / y.2)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::density::{
        Bands, Checker, Density, Exponential, Gaussian, Gradient, Linear, Noise, Pattern, Shell,
        Spherical, Step,
    };

    #[test]
    fn gradient_breaks_at_wraps() {
        let d = Density::new(Pattern::Gradient(Gradient::new(Vec3::new(0.0, 0.0, 1.0))));
        let l = LineDensity::new(&d, Vec3::new(0.0, 0.0, -2.5), Vec3::new(0.0, 0.0, 1.0));
        let mut v = Vec::new();
        let n = l.breaks(0.0, 5.0, Some(&mut v));
        v.sort_by(f64::total_cmp);
        // r from −2.5 to 2.5: −2.00002−1, −2.00002, −1.00001−1... wait:
        // −1.00001k: 0, −1.00001, −2.00002; −1.00001k−1: −1, −2.00001;
        // positive wraps: 1, 2.
        assert_eq!(n as usize, v.len());
        let r: Vec<f64> = v.iter().map(|t| t - 2.5).collect();
        let want = [-2.00002, -2.00001, -1.00001, -1.0, 0.0, 1.0, 2.0];
        assert_eq!(r.len(), want.len(), "{r:?}");
        for (a, b) in r.iter().zip(want) {
            assert!((a - b).abs() < 1e-12, "{r:?}");
        }
        // The density is linear between consecutive breaks.
        for w in v.windows(2) {
            let (a, b) = (w[0], w[1]);
            let f = |t: f64| d.value(Vec3::new(0.0, 0.0, t - 2.5));
            let m = 0.5 * (a + b);
            let lin = 0.5 * (f(a + 1e-9 * (b - a)) + f(b - 1e-9 * (b - a)));
            assert!((f(m) - lin).abs() < 1e-6, "{a} {b}");
        }
    }

    /// A small deterministic generator for the property tests.
    fn lcg(state: &mut u64) -> f64 {
        *state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*state >> 11) as f64 / (1u64 << 53) as f64
    }

    fn patterns() -> Vec<Pattern> {
        vec![
            Pattern::Gradient(Gradient::new(Vec3::new(0.3, -0.5, 1.1))),
            Pattern::Spherical(Spherical),
            Pattern::Linear(Linear {
                axis: Vec3::new(0.0, 1.0, 0.0),
                offset: 0.4,
                slope: -0.7,
            }),
            Pattern::Exponential(Exponential {
                axis: Vec3::new(0.0, 1.0, 0.0),
                height: 0.3,
            }),
            Pattern::Gaussian(Gaussian { width: 0.2 }),
            Pattern::Bands(Bands {
                axis: Vec3::new(1.0, 0.0, 0.0),
                frequency: 1.7,
            }),
            Pattern::Noise(Noise { seed: 9 }),
            Pattern::Step(Step {
                min: Vec3::new(-0.5, -0.4, -0.3),
                max: Vec3::new(0.2, 0.6, 0.5),
            }),
            Pattern::Shell(Shell {
                radius: 0.7,
                thickness: 0.1,
            }),
            Pattern::Checker(Checker { low: 0.25 }),
        ]
    }

    #[test]
    fn bounds_hold_and_shrink_onto_the_values() {
        // Random lines and stretches, fixed seed: every sampled value lies
        // inside the bounds (to rounding); on a short stretch without an interior
        // breakpoint the bounds are within 1e-3 of the sampled range.
        let mut st = 12345u64;
        for pat in patterns() {
            let mut den = Density::new(pat.clone());
            den.inverse = den
                .inverse
                .then_scale(Vec3::new(0.6, 0.8, 0.7))
                .then_translate(Vec3::new(0.1, -0.2, 0.3));
            for _ in 0..200 {
                let o = Vec3::new(
                    2.0 * lcg(&mut st) - 1.0,
                    2.0 * lcg(&mut st) - 1.0,
                    2.0 * lcg(&mut st) - 1.0,
                );
                let d = Vec3::new(lcg(&mut st) - 0.5, lcg(&mut st) - 0.5, lcg(&mut st) - 0.5);
                let d = d * (1.0 / d.length());
                let ld = LineDensity::new(&den, o, d);
                let a = 2.0 * lcg(&mut st) - 1.0;
                let len = if lcg(&mut st) < 0.5 { 1e-3 } else { 2.0 };
                let b = a + len * lcg(&mut st);
                let (lo, hi) = ld.bounds(a, b);
                let (mut vl, mut vh) = (f64::INFINITY, f64::NEG_INFINITY);
                for k in 0..=64 {
                    let t = a + (b - a) * k as f64 / 64.0;
                    let v = den.value(o + d * t);
                    vl = vl.min(v);
                    vh = vh.max(v);
                    // Up to rounding: the bounds evaluate the pattern
                    // point as q₀ + t·q₁, the density as A·(o + t·d) + b.
                    let slack = 1e-12 * v.abs().max(1.0);
                    assert!(
                        v >= lo - slack && v <= hi + slack,
                        "{pat:?}: value {v} at {t} outside [{lo}, {hi}] on [{a}, {b}]"
                    );
                }
                if len == 1e-3 && !ld.break_inside(a, b) {
                    assert!(
                        lo >= vl - 1e-3 && hi <= vh + 1e-3,
                        "{pat:?}: loose bounds [{lo}, {hi}] for [{vl}, {vh}]"
                    );
                }
            }
        }
    }

    #[test]
    fn an_exponential_marks_its_decay_scale() {
        // ρ = e^{−y/50} on y = t/2: scale 100 along the ray; from the
        // dense end, points where ρ has fallen by e^{−1/4} … e^{−512}.
        let d = Density::new(Pattern::Exponential(Exponential {
            axis: Vec3::new(0.0, 1.0, 0.0),
            height: 50.0,
        }));
        let dir = Vec3::new(0.0, 0.5, 0.75f64.sqrt());
        let l = LineDensity::new(&d, Vec3::new(0.0, 0.0, 0.0), dir);
        let mut v = Vec::new();
        let n = l.breaks(0.0, 2e10, Some(&mut v));
        assert_eq!(n as usize, 12);
        v.sort_by(f64::total_cmp);
        for (k, t) in v.iter().enumerate() {
            let want = 100.0 * 2f64.powi(k as i32 - 2);
            assert!((t - want).abs() <= 1e-12 * want, "{v:?}");
        }
        // A ray going down the fog: measured from the far (dense) end.
        let l = LineDensity::new(&d, Vec3::new(0.0, 0.0, 0.0), dir * -1.0);
        let mut v = Vec::new();
        l.breaks(0.0, 1000.0, Some(&mut v));
        assert!(v.iter().any(|&t| (t - 900.0).abs() < 1e-9), "{v:?}");
        // No kink: the bounds ignore these points.
        let (lo, hi) = l.bounds(0.0, 1000.0);
        assert_eq!(lo, 1.0);
        assert!((hi - 10f64.exp()).abs() <= 1e-12 * hi);
    }
}
