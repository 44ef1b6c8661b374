//! Density functions: POV-Ray's patterns and the harness's own profiles.
//!
//! A medium's density at a point is the product of its density functions,
//! per RGB channel (docs/povray-media.md §3.1, step 2; POV-Ray's
//! `Evaluate_Density_Pigment`). A medium without densities has density 1.
//!
//! POV-Ray patterns (`constant`, `gradient`, `spherical`) follow POV-Ray's
//! pattern code exactly, including its default grey colour map, so that
//! replay matches renders. The other profiles are harness extensions that
//! POV-Ray cannot express directly; each is documented in
//! docs/scene-format.md.

pub mod line;

use super::geometry::Vec3;
use crate::color::Rgb;
use crate::input::InputError;
pub use line::{Far, Line, Regions};

/// One density function: a pattern, a colour it scales, and the
/// transformations applied to it, in order.
#[derive(Clone, Debug, PartialEq)]
pub struct Density {
    pub pattern: Pattern,
    /// The colour a pattern value of 1 maps to (POV-Ray: the top entry of a
    /// `color_map [0 rgb 0][1 rgb C]`; default white).
    pub color: Rgb<f64>,
    /// World-to-pattern mapping, the inverse of the density's transforms.
    pub inverse: Affine,
}

/// An affine map p ↦ A·p + b, stored as POV-Ray stores a transform's
/// inverse matrix (rows applied as x·A\[0\] + y·A\[1\] + z·A\[2\] + b).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Affine {
    /// `a[row][col]`: row i is the contribution of input axis i.
    pub a: [[f64; 3]; 3],
    pub b: [f64; 3],
}

impl Default for Affine {
    fn default() -> Self {
        Affine::IDENTITY
    }
}

impl Affine {
    /// The identity map.
    pub const IDENTITY: Affine = Affine {
        a: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        b: [0.0; 3],
    };

    /// Maps a point: component j is x·a\[0\]\[j\] + y·a\[1\]\[j\] + z·a\[2\]\[j\] + b\[j\].
    #[inline(always)]
    pub fn apply(&self, p: Vec3) -> Vec3 {
        let c = |j: usize| p.x * self.a[0][j] + p.y * self.a[1][j] + p.z * self.a[2][j] + self.b[j];
        Vec3::new(c(0), c(1), c(2))
    }

    /// The inverse after a further `scale s` is applied to the object.
    pub fn then_scale(self, s: Vec3) -> Affine {
        // new_inv(p) = old_inv(p / s)
        let inv = [1.0 / s.x, 1.0 / s.y, 1.0 / s.z];
        let mut out = self;
        for (i, row) in out.a.iter_mut().enumerate() {
            for v in row.iter_mut() {
                *v *= inv[i];
            }
        }
        out
    }

    /// The inverse after a further `translate t` is applied to the object.
    pub fn then_translate(self, t: Vec3) -> Affine {
        // new_inv(p) = old_inv(p - t) = A p + (b - A t)
        let at = self.apply(t) - Vec3::from(self.b);
        let mut out = self;
        out.b = [self.b[0] - at.x, self.b[1] - at.y, self.b[2] - at.z];
        out
    }

    /// True when this is the identity.
    pub fn is_identity(&self) -> bool {
        *self == Affine::IDENTITY
    }
}

impl Density {
    /// A density with the given pattern, white, untransformed.
    pub fn new(pattern: Pattern) -> Self {
        Density {
            pattern,
            color: Rgb::new(1.0, 1.0, 1.0),
            inverse: Affine::IDENTITY,
        }
    }

    /// The scalar pattern value at world point `p`, before the colour.
    #[inline]
    pub fn value(&self, p: Vec3) -> f64 {
        let q = if self.inverse.is_identity() {
            p
        } else {
            self.inverse.apply(p)
        };
        self.pattern.value(q)
    }

    /// True for POV-Ray's plain (constant colour) density. Shadow rays
    /// through media whose densities are all plain take one sample per
    /// interval (docs/povray-media.md §2.1).
    pub fn is_plain(&self) -> bool {
        self.pattern.is_plain()
    }
}

/// The largest value a harness pattern returns (linear and exponential
/// saturate there), so that densities stay within the harness's limits.
pub const HARNESS_MAX: f64 = 1e30;

/// POV-Ray's grey default colour map: values at or above 1 give white,
/// values at or below 0 give black, and values between interpolate.
#[inline(always)]
pub(crate) fn grey_map(v: f64) -> f64 {
    v.clamp(0.0, 1.0)
}

/// POV-Ray's pattern post-processing for the default `ramp_wave` with
/// frequency 1 and phase 0: `fmod(v, 1.00001)`, then negative values are
/// moved up by whole units (`Evaluate_TPat`).
#[inline(always)]
pub(crate) fn pov_ramp_wave(v: f64) -> f64 {
    let mut v = v % RAMP_MOD;
    if v < 0.0 {
        v -= v.floor();
    }
    v
}

/// POV-Ray's ramp_wave modulus (`fmod(v, 1.00001)`).
pub const RAMP_MOD: f64 = 1.00001;

/// A number as POV-Ray's scene language reads it back to the same double:
/// plain decimals in the usual range, exponent notation outside it.
pub fn pov_number(x: f64) -> String {
    let a = x.abs();
    if x == 0.0 || (1e-5..1e16).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// What a density pattern is in POV-Ray's scene language, for the .pov
/// exporter.
#[derive(Clone, Debug, PartialEq)]
pub enum PovExport {
    /// POV-Ray's plain colour density, `density { rgb C }`: no pattern.
    Plain,
    /// One of POV-Ray's own patterns, as its scene-language text (e.g.
    /// `gradient <0, 0, 1>`), with POV-Ray's default grey colour map.
    Pattern(String),
    /// A POV-Ray `function { … }` body in x, y, z that computes the
    /// harness pattern's value with the same double-precision operations
    /// in the same order. POV-Ray wraps a function pattern's value into
    /// [0, 1], so the exporter scales it by a bound: `max` is the
    /// pattern's largest value anywhere when it has one (`None` when only
    /// its bound over a region, from [`PatternFn::bounds`], limits it).
    Function { expr: String, max: Option<f64> },
    /// POV-Ray cannot express the pattern; the reason.
    Refused(String),
}

/// A density's pattern fields as a scene file gives them
/// (docs/scene-format.md): typed reads whose errors name the file, line
/// and field. Implemented by the scene format.
pub trait Fields {
    /// A required `[x, y, z]`.
    fn vec3(&self, key: &str) -> Result<Vec3, InputError>;
    /// A required non-zero `[x, y, z]` direction.
    fn axis(&self, key: &str) -> Result<Vec3, InputError>;
    /// A required finite number.
    fn finite(&self, key: &str) -> Result<f64, InputError>;
    /// A required number > 0.
    fn positive(&self, key: &str) -> Result<f64, InputError>;
    /// An optional finite number, `default` when absent.
    fn finite_or(&self, key: &str, default: f64) -> Result<f64, InputError>;
    /// A required integer.
    fn int(&self, key: &str) -> Result<i64, InputError>;
    /// An error at field `key`, with what is allowed.
    fn invalid(&self, key: &str, message: &str, allowed: Option<&str>) -> InputError;
}

/// One density pattern's behaviour. Every item is required: a new pattern
/// states each property itself instead of inheriting a wrong one.
pub trait PatternFn {
    /// The pattern's name in scene files.
    const NAME: &'static str;
    /// The pattern fields it takes in scene files (docs/scene-format.md).
    const FIELDS: &'static [&'static str];
    /// True for POV-Ray's plain colour density, constant everywhere:
    /// shadow rays through media whose densities are all plain take one
    /// sample per interval (docs/povray-media.md §2.1).
    const PLAIN: bool;

    /// Reads the pattern's [`FIELDS`](PatternFn::FIELDS) (fields it does
    /// not take are refused before this is called).
    fn parse(fields: &dyn Fields) -> Result<Self, InputError>
    where
        Self: Sized;

    /// The pattern value at pattern-space point `q`, before the colour.
    fn value(&self, q: Vec3) -> f64;

    /// True when the value is constant between the break points (hard
    /// steps): a quadrature needs no nodes inside a piece.
    fn piecewise_constant(&self) -> bool;

    /// Appends the break points (kinks, jumps, or the pattern's own length
    /// scale) of `line` in [lo, hi], unsorted, when `out` is given;
    /// returns how many there are (an upper estimate).
    fn breaks(&self, line: &Line, lo: f64, hi: f64, out: Option<&mut Vec<f64>>) -> f64;

    /// Stretches of a moving `line` where the value is constant or
    /// periodic (see [`Regions`]).
    fn regions(&self, line: &Line) -> Regions;

    /// How the value behaves for large t along a moving `line`.
    fn far(&self, line: &Line) -> Far;

    /// Bounds [minorant, majorant] of the value over t ∈ [a, b] (a ≤ b)
    /// along `line`. Always valid; tight for the monotone patterns and, on
    /// a stretch without an interior break point, for every pattern (they
    /// shrink onto the values as the stretch shrinks).
    fn bounds(&self, line: &Line, a: f64, b: f64) -> (f64, f64);

    /// The coordinate change over which the value's relative rounding
    /// error grows by one coordinate error: 1 for bounded patterns; an
    /// exponential's relative error is its exponent's absolute error, so
    /// its scale is its height.
    fn coordinate_scale(&self) -> f64;

    /// The pattern in POV-Ray's scene language, or why it has none.
    fn pov(&self) -> PovExport;
}

/// True when a break point of `p` along `line` lies strictly inside
/// (a, b). Break points at a or b themselves (a piece of a partition made
/// from them) do not count.
pub fn break_inside<P: PatternFn + ?Sized>(p: &P, line: &Line, a: f64, b: f64) -> bool {
    let n = p.breaks(line, a, b, None);
    if n == 0.0 {
        return false;
    }
    if n > 8.0 {
        return true;
    }
    let mut v = Vec::with_capacity(8);
    p.breaks(line, a, b, Some(&mut v));
    v.iter().any(|&t| t > a && t < b)
}

/// The registry of density patterns: one row per pattern,
/// `Variant(file::Type)`. Generates [`Pattern`] and its dispatch, so a new
/// pattern is its file plus one row here.
macro_rules! patterns {
    ($($variant:ident($file:ident::$ty:ident),)*) => {
        $(mod $file; pub use $file::$ty;)*

        /// The shape of a density function, in pattern space: one variant
        /// per registered pattern, each owning its behaviour.
        #[derive(Clone, Debug, PartialEq)]
        pub enum Pattern {
            $(#[doc = concat!("See [`", stringify!($ty), "`].")] $variant($ty),)*
        }

        /// Every pattern's scene-file name and fields, in registry order.
        pub const PATTERNS: &[(&str, &[&str])] = &[$((<$ty as PatternFn>::NAME, <$ty as PatternFn>::FIELDS),)*];

        macro_rules! with_pattern {
            ($self_:expr, $p:ident => $body:expr) => {
                match $self_ {
                    $(Pattern::$variant($p) => $body,)*
                }
            };
        }

        impl Pattern {
            /// True for POV-Ray's plain colour density.
            pub fn is_plain(&self) -> bool {
                match self {
                    $(Pattern::$variant(_) => <$ty as PatternFn>::PLAIN,)*
                }
            }

            /// The pattern's name in scene files.
            pub fn name(&self) -> &'static str {
                match self {
                    $(Pattern::$variant(_) => <$ty as PatternFn>::NAME,)*
                }
            }

            /// Reads pattern `name` from its scene-file fields; `None` for
            /// a name no pattern has.
            pub fn parse(name: &str, fields: &dyn Fields) -> Option<Result<Pattern, InputError>> {
                $(if name == <$ty as PatternFn>::NAME {
                    return Some(<$ty as PatternFn>::parse(fields).map(Pattern::$variant));
                })*
                None
            }
        }
    };
}

patterns! {
    Constant(constant::Constant),
    Gradient(gradient::Gradient),
    Spherical(spherical::Spherical),
    Linear(linear::Linear),
    Exponential(exponential::Exponential),
    Gaussian(gaussian::Gaussian),
    Bands(bands::Bands),
    Noise(noise::Noise),
    Step(step::Step),
    Shell(shell::Shell),
    Checker(checker::Checker),
}

impl Pattern {
    /// The pattern value at pattern-space point `q`.
    #[inline]
    pub fn value(&self, q: Vec3) -> f64 {
        with_pattern!(self, p => p.value(q))
    }

    /// True for the patterns POV-Ray itself has.
    pub fn is_pov_native(&self) -> bool {
        matches!(self.pov(), PovExport::Plain | PovExport::Pattern(_))
    }

    /// See [`PatternFn::piecewise_constant`].
    pub fn piecewise_constant(&self) -> bool {
        with_pattern!(self, p => p.piecewise_constant())
    }

    /// See [`PatternFn::breaks`].
    pub fn breaks(&self, line: &Line, lo: f64, hi: f64, out: Option<&mut Vec<f64>>) -> f64 {
        with_pattern!(self, p => p.breaks(line, lo, hi, out))
    }

    /// See [`PatternFn::regions`].
    pub fn regions(&self, line: &Line) -> Regions {
        with_pattern!(self, p => p.regions(line))
    }

    /// See [`PatternFn::far`].
    pub fn far(&self, line: &Line) -> Far {
        with_pattern!(self, p => p.far(line))
    }

    /// See [`PatternFn::bounds`].
    pub fn bounds(&self, line: &Line, a: f64, b: f64) -> (f64, f64) {
        with_pattern!(self, p => p.bounds(line, a, b))
    }

    /// See [`break_inside`].
    pub fn break_inside(&self, line: &Line, a: f64, b: f64) -> bool {
        with_pattern!(self, p => break_inside(p, line, a, b))
    }

    /// See [`PatternFn::coordinate_scale`].
    pub fn coordinate_scale(&self) -> f64 {
        with_pattern!(self, p => p.coordinate_scale())
    }

    /// See [`PatternFn::pov`].
    pub fn pov(&self) -> PovExport {
        with_pattern!(self, p => p.pov())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_registry_names_each_pattern_once() {
        let mut names: Vec<&str> = PATTERNS.iter().map(|(n, _)| *n).collect();
        let n = names.len();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), n);
        assert_eq!(n, 11);
    }

    #[test]
    fn povray_patterns_export_as_themselves() {
        assert_eq!(Pattern::Constant(Constant).pov(), PovExport::Plain);
        assert_eq!(
            Pattern::Spherical(Spherical).pov(),
            PovExport::Pattern("spherical".into())
        );
        let g = Pattern::Gradient(Gradient::new(Vec3::new(0.0, 0.5, 1e-7)));
        assert_eq!(
            g.pov(),
            PovExport::Pattern("gradient <0, 0.5, 1e-7>".into())
        );
        assert!(g.is_pov_native());
        assert!(!Pattern::Checker(Checker { low: 0.5 }).is_pov_native());
    }

    #[test]
    fn harness_patterns_export_as_functions_or_refuse_with_a_reason() {
        let f = |p: Pattern| match p.pov() {
            PovExport::Function { expr, max } => (expr, max),
            other => panic!("{other:?}"),
        };
        let (e, m) = f(Pattern::Linear(Linear {
            axis: Vec3::new(0.0, 1.0, 0.0),
            offset: 0.25,
            slope: -2.0,
        }));
        assert_eq!(e, "min(max(0.25 + -2*(x*0 + y*1 + z*0), 0), 1e30)");
        assert_eq!(m, None);
        let (e, m) = f(Pattern::Exponential(Exponential {
            axis: Vec3::new(0.0, 1.0, 0.0),
            height: 50.0,
        }));
        assert_eq!(e, "min(exp(-(x*0 + y*1 + z*0)/50), 1e30)");
        assert_eq!(m, None);
        let (e, m) = f(Pattern::Gaussian(Gaussian { width: 0.2 }));
        assert_eq!(e, "exp(-(x*x + y*y + z*z)/(2*0.2*0.2))");
        assert_eq!(m, Some(1.0));
        let (e, _) = f(Pattern::Step(Step {
            min: Vec3::new(-1.0, -1.0, -1.0),
            max: Vec3::new(1.0, 2.0, 3.0),
        }));
        assert_eq!(
            e,
            "(x >= -1)&(x <= 1)&(y >= -1)&(y <= 2)&(z >= -1)&(z <= 3)"
        );
        let (e, m) = f(Pattern::Checker(Checker { low: 0.1 }));
        assert_eq!(
            e,
            "select(abs(mod(floor(x) + floor(y) + floor(z), 2)) - 0.5, 1, 0.1)"
        );
        assert_eq!(m, Some(1.0));
        let (e, _) = f(Pattern::Shell(Shell {
            radius: 0.7,
            thickness: 0.1,
        }));
        assert_eq!(e, "(abs(sqrt(x*x + y*y + z*z) - 0.7) < 0.5*0.1)");
        let (e, _) = f(Pattern::Bands(Bands {
            axis: Vec3::new(1.0, 0.0, 0.0),
            frequency: 1.5,
        }));
        assert_eq!(e, "0.5*(1 + sin(6.283185307179586*1.5*(x*1 + y*0 + z*0)))");
        match Pattern::Noise(Noise { seed: 3 }).pov() {
            PovExport::Refused(why) => assert!(why.contains("noise"), "{why}"),
            other => panic!("{other:?}"),
        }
        match Pattern::Gaussian(Gaussian { width: 1e-300 }).pov() {
            PovExport::Refused(why) => assert!(why.contains("underflows"), "{why}"),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn exported_numbers_read_back_exactly() {
        for x in [0.1, 1.0 / 3.0, 1e-300, 6.02e23, -2.5e-6, 123456.789] {
            assert_eq!(pov_number(x).parse::<f64>().unwrap(), x);
        }
    }

    #[test]
    fn only_the_hard_step_patterns_are_piecewise_constant() {
        let pc: Vec<&str> = [
            Pattern::Constant(Constant),
            Pattern::Step(Step {
                min: Vec3::new(0.0, 0.0, 0.0),
                max: Vec3::new(1.0, 1.0, 1.0),
            }),
            Pattern::Shell(Shell {
                radius: 1.0,
                thickness: 0.1,
            }),
            Pattern::Checker(Checker { low: 0.0 }),
            Pattern::Spherical(Spherical),
            Pattern::Noise(Noise { seed: 1 }),
        ]
        .iter()
        .filter(|p| p.piecewise_constant())
        .map(|p| p.name())
        .collect();
        assert_eq!(pc, ["constant", "step", "shell", "checker"]);
    }

    fn z(t: f64) -> Vec3 {
        Vec3::new(0.0, 0.0, t)
    }

    #[test]
    fn gradient_scaled_by_two_is_half_z() {
        let mut d = Density::new(Pattern::Gradient(Gradient::new(Vec3::new(0.0, 0.0, 1.0))));
        d.inverse = d.inverse.then_scale(Vec3::new(2.0, 2.0, 2.0));
        assert_eq!(d.value(z(0.5)), 0.25);
        assert_eq!(d.value(z(1.0)), 0.5);
    }

    #[test]
    fn gradient_wraps_like_pov_ray() {
        let d = Pattern::Gradient(Gradient::new(Vec3::new(0.0, 0.0, 1.0)));
        assert!((d.value(z(1.25)) - 0.25).abs() < 1e-15);
        assert_eq!(d.value(z(1.0)), 1.0);
        assert!((d.value(z(-0.25)) - 0.75).abs() < 1e-15);
        assert_eq!(d.value(z(0.0)), 0.0);
    }

    #[test]
    fn a_gradient_vector_is_normalised_as_pov_ray_parses_it() {
        // POV-Ray renders `gradient <0, 0, 3>` as `gradient z`: only the
        // direction counts.
        let three = Pattern::Gradient(Gradient::new(Vec3::new(0.0, 0.0, 3.0)));
        let one = Pattern::Gradient(Gradient::new(Vec3::new(0.0, 0.0, 1.0)));
        for t in [-0.75, -0.1, 0.1, 0.25, 0.5, 0.9, 1.25, 2.6] {
            assert_eq!(three.value(z(t)), one.value(z(t)), "z = {t}");
        }
        assert_eq!(three.value(z(0.25)), 0.25);
        // 3.7.0's rounding (times the reciprocal of the length), which
        // 3.8's division does not share for this vector.
        let g = Gradient::new(Vec3::new(0.0, 0.0, 49.0));
        assert_eq!(g.unit().z, 49.0 * (1.0 / 49.0));
        assert_ne!(g.unit().z, 1.0);
        // The exporter writes the vector as given; POV-Ray normalises it.
        assert_eq!(
            Pattern::Gradient(Gradient::new(Vec3::new(0.0, 0.0, 3.0))).pov(),
            PovExport::Pattern("gradient <0, 0, 3>".into())
        );
    }

    #[test]
    fn spherical_is_one_minus_radius() {
        let d = Pattern::Spherical(Spherical);
        assert!((d.value(z(0.25)) - 0.75).abs() < 1e-15);
        assert_eq!(d.value(z(2.0)), 0.0);
    }

    #[test]
    fn translate_then_scale_composes_in_order() {
        // scale 2 then translate <0,0,1>: world z = 2 local z + 1.
        let a = Affine::IDENTITY
            .then_scale(Vec3::new(2.0, 2.0, 2.0))
            .then_translate(Vec3::new(0.0, 0.0, 1.0));
        assert_eq!(a.apply(z(3.0)).z, 1.0);
    }

    #[test]
    fn a_gaussian_of_vanishing_width_is_finite() {
        // width² underflows to 0: the centre is 1, everywhere else 0.
        let g = Pattern::Gaussian(Gaussian { width: 1e-300 });
        assert_eq!(g.value(z(0.0)), 1.0);
        assert_eq!(g.value(z(0.4)), 0.0);
    }

    #[test]
    fn noise_next_to_a_zero_lattice_corner_is_not_negative() {
        // Seed 0's corner (0, 0, 0) is exactly 0; just below x = 0 the
        // fade weight rounded above 1 and the lerp went below 0.
        let n = Pattern::Noise(Noise { seed: 0 });
        for i in 1..2000 {
            let q = Vec3::new(-3.7e-7 * i as f64, -6.1e-7, 1e-7 * i as f64);
            assert!(n.value(q) >= 0.0, "{q:?}: {}", n.value(q));
        }
    }

    #[test]
    fn noise_is_smooth_and_bounded() {
        let n = Pattern::Noise(Noise { seed: 7 });
        for i in 0..1000 {
            let v = n.value(Vec3::new(i as f64 * 0.0137, 0.3, -1.7));
            assert!((0.0..1.0).contains(&v));
        }
        let a = n.value(Vec3::new(0.5, 0.5, 0.5));
        let b = n.value(Vec3::new(0.5 + 1e-9, 0.5, 0.5));
        assert!((a - b).abs() < 1e-7);
    }
}
