//! POV-Ray's `gradient V`: the fraction of p·U, U = V/|V|, wrapped as
//! POV-Ray's ramp_wave wraps it, then clipped to [0, 1] by the grey
//! default map (docs/povray-media.md §3.1). POV-Ray's parser normalises
//! the vector, in every version (docs/scene-format.md, `[[media.density]]`), so
//! only V's direction matters: `gradient <0, 0, 3>` is `gradient z`.
//!
//! Break points: r = q·U crossing 1, 2, 3, … (the wrap above 1), and 0,
//! −1.00001k and −1.00001k − 1 (ramp_wave's `fmod(v, 1.00001)` below 0).

use super::line::lattice_hits;
use super::{break_inside, grey_map, pov_number, pov_ramp_wave, Far, Line, Fields, PatternFn, PovExport, Regions};
use super::RAMP_MOD;
use crate::input::InputError;
use crate::scene::geometry::Vec3;

/// `gradient V`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gradient {
    /// V as the scene gives it (the exporter writes it back unchanged, so
    /// that POV-Ray normalises the same vector).
    vector: Vec3,
    /// V/|V| as POV-Ray 3.6.1 and 3.7.0 compute it (each component times
    /// the reciprocal of the length, [`Vec3::normalized`]); the value and
    /// every bound use it.
    unit: Vec3,
}

impl Gradient {
    /// `gradient V`, V non-zero with a length that does not underflow
    /// (the scene format refuses others).
    pub fn new(vector: Vec3) -> Self {
        Gradient {
            vector,
            unit: vector.normalized(),
        }
    }

    /// V as given.
    pub fn vector(&self) -> Vec3 {
        self.vector
    }

    /// V/|V|, the vector the pattern uses.
    pub fn unit(&self) -> Vec3 {
        self.unit
    }
}

impl PatternFn for Gradient {
    const NAME: &'static str = "gradient";
    const FIELDS: &'static [&'static str] = &["vector"];
    const PLAIN: bool = false;

    fn parse(fields: &dyn Fields) -> Result<Self, InputError> {
        Ok(Gradient::new(fields.axis("vector")?))
    }

    #[inline]
    fn value(&self, q: Vec3) -> f64 {
        let r = q.dot(self.unit);
        let r = if r > 1.0 { r % 1.0 } else { r };
        grey_map(pov_ramp_wave(r))
    }

    fn piecewise_constant(&self) -> bool {
        false
    }

    fn breaks(&self, line: &Line, lo: f64, hi: f64, mut out: Option<&mut Vec<f64>>) -> f64 {
        let (r0, r1) = (line.q0.dot(self.unit), line.q1.dot(self.unit));
        let mut n = lattice_hits(r0, r1, lo, hi, 1.0, 0.0, (1.0, f64::INFINITY), out.as_deref_mut());
        n += lattice_hits(
            r0,
            r1,
            lo,
            hi,
            RAMP_MOD,
            0.0,
            (f64::NEG_INFINITY, 0.0),
            out.as_deref_mut(),
        );
        n += lattice_hits(
            r0,
            r1,
            lo,
            hi,
            RAMP_MOD,
            -1.0,
            (f64::NEG_INFINITY, 0.0),
            out,
        );
        n
    }

    fn regions(&self, line: &Line) -> Regions {
        let (ninf, inf) = (f64::NEG_INFINITY, f64::INFINITY);
        let (r0, r1) = (line.q0.dot(self.unit), line.q1.dot(self.unit));
        if r1 == 0.0 {
            return vec![(ninf, inf, None)];
        }
        let t1 = (1.0 - r0) / r1;
        let t0 = -r0 / r1;
        let (pw, pn) = (1.0 / r1.abs(), RAMP_MOD / r1.abs());
        if r1 > 0.0 {
            vec![(t1, inf, Some(pw)), (ninf, t0, Some(pn))]
        } else {
            vec![(ninf, t1, Some(pw)), (t0, inf, Some(pn))]
        }
    }

    fn far(&self, line: &Line) -> Far {
        let (r0, r1) = (line.q0.dot(self.unit), line.q1.dot(self.unit));
        if r1 > 0.0 {
            Far::Periodic {
                from: (1.0 - r0) / r1,
                period: 1.0 / r1,
            }
        } else if r1 < 0.0 {
            Far::Periodic {
                from: -r0 / r1,
                period: RAMP_MOD / -r1,
            }
        } else {
            Far::EVERYWHERE
        }
    }

    fn bounds(&self, line: &Line, a: f64, b: f64) -> (f64, f64) {
        if break_inside(self, line, a, b) || !(b - a).is_finite() {
            return (0.0, 1.0);
        }
        // Between wraps the value is r(t) less a constant, r affine with
        // slope r₁, then clamped to [0, 1] (monotone). Taken from the
        // midpoint, so a piece that ends on a wrap is bounded by its own
        // side's limit.
        let r1 = line.q1.dot(self.unit).abs();
        let m = 0.5 * (a + b);
        let v = self.value(line.q(m));
        let h = 0.5 * (b - a) * r1;
        let slack = 4.0 * f64::EPSILON * (1.0 + line.q(m).dot(self.unit).abs());
        (
            (v - h - slack).clamp(0.0, 1.0),
            (v + h + slack).clamp(0.0, 1.0),
        )
    }

    fn coordinate_scale(&self) -> f64 {
        1.0
    }

    fn pov(&self) -> PovExport {
        let v = self.vector;
        PovExport::Pattern(format!(
            "gradient <{}, {}, {}>",
            pov_number(v.x),
            pov_number(v.y),
            pov_number(v.z)
        ))
    }
}
