//! Chi-square quantiles: POV-Ray's biased `chdtri` and an exact reference.
//!
//! POV-Ray's media code turns its `confidence` and `variance` keywords into
//! per-sample-count thresholds with `chdtri(df, confidence)`, the x with
//! P(χ²_df > x) = y (see docs/povray-media.md §3.2, and §1.4 for
//! `PostProcess`). POV-Ray 3.7.0.10 ships an old Cephes-derived routine whose
//! `lgam` denominator table carries a stray leading 1.0, so its quantiles are
//! too large for odd df < 26, and whose plain Newton iteration returns 0 when
//! the Wilson–Hilferty start is not positive.
//!
//! This module provides two routines, selected by [`Chi2Routine`]:
//!
//! * [`chdtri_pov`] reproduces POV-Ray's routine bit for bit, written from the
//!   algorithm description in docs/chdtri.md (constants, tables, the
//!   7-entry `C` table and the operation order all as described there);
//! * [`chdtri_exact`] is the true upper-tail quantile, computed by a bracketed
//!   Newton iteration on statrs's regularised incomplete gamma functions.
//!
//! Neither routine is a transliteration of POV-Ray or Cephes source code.
//!
//! The coefficient tables keep every digit that docs/chdtri.md gives, so that
//! they can be checked against it verbatim; Rust, like POV-Ray's C compiler,
//! rounds each literal to the nearest double.
#![allow(clippy::excessive_precision)]

use statrs::function::gamma::{gamma_lr, gamma_ur, ln_gamma};

/// Which chi-square quantile routine to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Chi2Routine {
    /// POV-Ray 3.7.0.10's routine, bugs included ([`chdtri_pov`]).
    Pov,
    /// The mathematically exact quantile ([`chdtri_exact`]).
    Exact,
}

impl Chi2Routine {
    /// The x with P(χ²_df > x) = y, computed by this routine.
    ///
    /// # Errors
    /// [`Chi2DomainError`] when y < 0, y > 1 or df < 1.
    pub fn chdtri(self, df: f64, y: f64) -> Result<f64, Chi2DomainError> {
        match self {
            Chi2Routine::Pov => chdtri_pov(df, y),
            Chi2Routine::Exact => chdtri_exact(df, y),
        }
    }
}

/// Error for arguments outside the routine's domain (y<0, y>1, df<1). POV-Ray throws "Illegal values in chdtri()." there.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("Illegal values in chdtri(): df = {df}, y = {y}")]
pub struct Chi2DomainError {
    /// Degrees of freedom passed in.
    pub df: f64,
    /// Upper-tail probability passed in.
    pub y: f64,
}

/// POV-Ray's domain check: y < 0, y > 1 or df < 1 is an error. NaN passes,
/// because every comparison with NaN is false (as in POV-Ray).
// `!(0.0..=1.0).contains(&y)` would reject NaN, so the comparisons stay.
#[allow(clippy::manual_range_contains)]
fn check_domain(df: f64, y: f64) -> Result<(), Chi2DomainError> {
    if y < 0.0 || y > 1.0 || df < 1.0 {
        Err(Chi2DomainError { df, y })
    } else {
        Ok(())
    }
}

/// POV-Ray 3.x's routine, bit-exact (docs/chdtri.md): x with P(chi2_df > x) = y, biased for odd df < 26, 0 where its Newton start is <= 0, etc.
///
/// Computed as 2·igami(df/2, y) with the DEC constants, the 7-entry `lgam`
/// table and the unbracketed ten-step Newton iteration of docs/chdtri.md §2–§8.
/// Consequences worth knowing (docs/chdtri.md §6–§7):
///
/// * odd df ≤ 25 give values that are too large (+9.75 % at df 1, y 0.5);
/// * y = 1, and y above about 0.9505 at df 1 (0.99617 at df 2, …), give 0;
/// * y = 0 gives a huge finite value (≈ 5.16e113 at df 1), not +∞.
///
/// NaN in `df` or `y` passes the domain check, as in POV-Ray, and the
/// iteration then carries the NaN through: the result is `Ok(NaN)`. So is
/// df = +∞, and any df ≥ 2^54, where POV-Ray's series would not terminate
/// (a deliberate deviation, for inputs POV-Ray itself cannot finish).
///
/// # Errors
/// [`Chi2DomainError`] when y < 0, y > 1 or df < 1.
pub fn chdtri_pov(df: f64, y: f64) -> Result<f64, Chi2DomainError> {
    check_domain(df, y)?;
    if df >= POV_HANG_DF {
        return Ok(f64::NAN);
    }
    Ok(2.0 * pov::igami(0.5 * df, y))
}

/// From this df on (a = df/2 ≥ 2^53, where a + 1 == a) the power series of
/// POV-Ray's `igam` stops making progress and runs for ~10^16 terms or
/// forever, so [`chdtri_pov`] returns NaN instead. Below it the routine is
/// faithful, but its run time grows like √df (0.4 s at df = 1e13).
const POV_HANG_DF: f64 = 18_014_398_509_481_984.0; // 2^54

/// POV-Ray's `lgam` (ln Γ for x > 0), with the stray leading 1.0 in its
/// denominator table: lgam(0.5) = 0.61193454258210078 instead of ln √π.
/// Exposed for tests only.
#[doc(hidden)]
pub fn lgam_pov(x: f64) -> f64 {
    pov::lgam(x, &pov::C_POV)
}

/// The exact upper-tail quantile: x with Q(df/2, x/2) = y, to ~1e-13 relative. y = 1 -> 0, y = 0 -> +inf.
///
/// Works in the smaller tail: for y ≤ 0.5 it solves Q(a, t) = y, otherwise
/// P(a, t) = 1 − y (exact in floating point for y ≥ 0.5), with a = df/2 and
/// x = 2t, by a bracketed Newton iteration on statrs's `gamma_ur` /
/// `gamma_lr` that always converges (see the private `exact` module). Tiny y,
/// down to the smallest subnormal, is handled in log space.
///
/// Accuracy, relative, against mpmath: ≤ 4e-14 on the reference vectors
/// (df ≤ 40), ≤ 5e-13 up to df = 1e5, a few 1e-12 near df = 1e8. The limit
/// is statrs's Q itself: its `ln_gamma` is off by up to 3e-13 (absolute) for
/// moderate arguments, and its prefactor a·ln t − t − ln Γ(a) cancels for
/// large a. Above df = 1e8 the Wilson–Hilferty approximation is returned as
/// it is (relative error 7e-18 at y = 0.5, 6e-12 at y = 1e-10, df = 1e8,
/// falling like df^-1.5).
///
/// NaN in `df` or `y` passes the domain check (as in [`chdtri_pov`]) and
/// gives `Ok(NaN)`. df = +∞ gives the limit: +∞ for y < 1, 0 for y = 1.
///
/// # Errors
/// [`Chi2DomainError`] when y < 0, y > 1 or df < 1.
pub fn chdtri_exact(df: f64, y: f64) -> Result<f64, Chi2DomainError> {
    check_domain(df, y)?;
    if df.is_nan() || y.is_nan() {
        return Ok(f64::NAN);
    }
    if y == 1.0 {
        return Ok(0.0);
    }
    if y == 0.0 || df == f64::INFINITY {
        return Ok(f64::INFINITY);
    }
    if df > exact::WILSON_HILFERTY_DF {
        return Ok(2.0 * exact::wilson_hilferty(0.5 * df, y));
    }
    Ok(2.0 * exact::gamma_quantile(0.5 * df, y))
}

/// POV-Ray's Cephes-derived routines, as described in docs/chdtri.md.
///
/// Every formula is evaluated left to right as written in the note, with no
/// fused multiply-add, so that the results match POV-Ray's compiled code.
mod pov {
    /// Machine epsilon of the DEC arithmetic, 2^-56 (docs/chdtri.md §2).
    const MACHEP: f64 = 1.387_778_780_781_445_675_53e-17;
    /// ln 2^127, the DEC underflow cut-off for `exp`.
    const MAXLOG: f64 = 8.802_969_193_111_305_429_598_8e1;
    /// 2^127, the DEC "largest number".
    const MAXNUM: f64 = 1.701_411_834_604_692_317_316_873e38;
    /// 2^57, the continued-fraction rescaling threshold (POV divides by it).
    const BIG: f64 = 1.441_151_880_758_558_72e17;
    /// Above this, `lgam` overflows and returns MAXNUM.
    const MAXLGM: f64 = 2.556_348e305;
    /// ln √(2π).
    const LS2PI: f64 = 0.918_938_533_204_672_741_78;
    /// √(2π).
    const S2PI: f64 = 2.506_628_274_631_000_502_42;
    /// e^-2, where `ndtri` switches from the central to the tail expansion.
    const EXP_M2: f64 = 0.135_335_283_236_612_691_89;

    /// Stirling-series coefficients of `lgam` for 13 ≤ x < 1000 (table A).
    const A: [f64; 5] = [
        8.116_141_674_705_084_503_00e-4,
        -5.950_619_042_843_014_383_24e-4,
        7.936_503_404_577_169_439_45e-4,
        -2.777_777_777_300_996_872_05e-3,
        8.333_333_333_333_319_277_22e-2,
    ];
    /// Numerator of the rational `lgam` approximation on [2, 3) (table B).
    const B: [f64; 6] = [
        -1.378_251_525_691_208_591_00e3,
        -3.880_163_151_346_378_409_24e4,
        -3.316_129_927_388_711_847_44e5,
        -1.162_370_974_927_623_073_83e6,
        -1.721_737_008_208_396_621_46e6,
        -8.535_556_642_457_654_656_27e5,
    ];
    /// Denominator of the rational `lgam` approximation as POV-Ray reads it:
    /// its 7-entry table starts with a stray 1.0 and `p1evl(r, C, 6)` reads
    /// only the first six entries, so the table is [1.0, C₁…C₅] (§7).
    pub(super) const C_POV: [f64; 6] = [
        1.0,
        -3.518_157_014_365_234_705_49e2,
        -1.706_421_066_518_811_592_23e4,
        -2.205_285_905_538_544_548_39e5,
        -1.139_334_443_679_825_072_07e6,
        -2.532_523_071_775_829_512_85e6,
    ];
    /// The correct Cephes denominator [C₁…C₆], used only by unit tests to
    /// confirm the size of POV-Ray's deviation.
    #[cfg(test)]
    pub(super) const C_CEPHES: [f64; 6] = [
        -3.518_157_014_365_234_705_49e2,
        -1.706_421_066_518_811_592_23e4,
        -2.205_285_905_538_544_548_39e5,
        -1.139_334_443_679_825_072_07e6,
        -2.532_523_071_775_829_512_85e6,
        -2.018_891_414_335_327_732_31e6,
    ];

    /// `ndtri` central range numerator (P0).
    const P0: [f64; 5] = [
        -5.996_335_010_141_078_952_67e1,
        9.800_107_541_859_996_615_36e1,
        -5.667_628_574_690_702_934_39e1,
        1.393_126_093_872_796_795_03e1,
        -1.239_165_838_673_812_580_16,
    ];
    /// `ndtri` central range denominator, leading 1 implicit (Q0).
    const Q0: [f64; 8] = [
        1.954_488_583_381_417_598_34,
        4.676_279_128_988_815_384_53,
        8.636_024_213_908_905_905_75e1,
        -2.254_626_878_541_193_705_27e2,
        2.002_602_123_800_606_603_59e2,
        -8.203_722_561_683_333_399_12e1,
        1.590_562_251_262_116_955_15e1,
        -1.183_316_211_213_300_031_42,
    ];
    /// `ndtri` tail numerator for √(−2 ln y) < 8 (P1).
    const P1: [f64; 9] = [
        4.055_448_923_059_624_199_23,
        3.152_510_945_998_938_661_54e1,
        5.716_281_922_464_212_881_62e1,
        4.408_050_738_932_008_347_00e1,
        1.468_495_619_288_580_240_14e1,
        2.186_633_068_507_902_675_39,
        -1.402_560_791_713_544_958_75e-1,
        -3.504_246_268_278_482_034_18e-2,
        -8.574_567_851_546_854_136_11e-4,
    ];
    /// `ndtri` tail denominator for √(−2 ln y) < 8, leading 1 implicit (Q1).
    const Q1: [f64; 8] = [
        1.577_998_832_564_667_497_31e1,
        4.539_076_351_288_792_105_84e1,
        4.131_720_382_546_720_304_40e1,
        1.504_253_856_929_075_034_08e1,
        2.504_649_462_083_094_159_79,
        -1.421_829_228_547_877_885_74e-1,
        -3.808_064_076_915_782_771_94e-2,
        -9.332_594_808_954_574_273_72e-4,
    ];
    /// `ndtri` tail numerator for √(−2 ln y) ≥ 8 (P2).
    const P2: [f64; 9] = [
        3.237_748_917_769_460_359_70,
        6.915_228_890_689_842_116_95,
        3.938_810_252_924_744_434_15,
        1.333_034_608_158_075_423_89,
        2.014_853_895_491_790_815_38e-1,
        1.237_166_348_178_200_213_58e-2,
        3.015_815_535_082_354_160_07e-4,
        2.658_069_746_867_375_508_32e-6,
        6.239_745_391_849_832_937_30e-9,
    ];
    /// `ndtri` tail denominator for √(−2 ln y) ≥ 8, leading 1 implicit (Q2).
    const Q2: [f64; 8] = [
        6.024_270_393_647_420_142_55,
        3.679_835_638_561_608_594_03,
        1.377_020_994_890_813_302_71,
        2.162_369_935_944_966_358_90e-1,
        1.342_040_060_885_431_890_37e-2,
        3.280_144_646_821_277_391_04e-4,
        2.892_478_647_453_806_839_36e-6,
        6.790_194_080_099_812_744_25e-9,
    ];

    /// Horner evaluation with an explicit leading coefficient:
    /// `c[0]·xᴺ + c[1]·xᴺ⁻¹ + … + c[N]` (§3).
    fn polevl(x: f64, c: &[f64]) -> f64 {
        c[1..].iter().fold(c[0], |s, &ck| s * x + ck)
    }

    /// Horner evaluation with an implicit leading 1:
    /// `xᴺ + c[0]·xᴺ⁻¹ + … + c[N−1]` (§3).
    fn p1evl(x: f64, c: &[f64]) -> f64 {
        c[1..].iter().fold(x + c[0], |s, &ck| s * x + ck)
    }

    /// Inverse of the standard normal CDF (§4); ±MAXNUM outside (0, 1).
    pub(super) fn ndtri(y0: f64) -> f64 {
        if y0 <= 0.0 {
            return -MAXNUM;
        }
        if y0 >= 1.0 {
            return MAXNUM;
        }
        let (y, flip) = if y0 > 1.0 - EXP_M2 {
            (1.0 - y0, false)
        } else {
            (y0, true)
        };
        if y > EXP_M2 {
            return ndtri_central(y);
        }
        let x = ndtri_tail(y);
        if flip {
            -x
        } else {
            x
        }
    }

    /// `ndtri` for e^-2 < y < 1 − e^-2: a rational function of (y − ½)².
    fn ndtri_central(y: f64) -> f64 {
        let w = y - 0.5;
        let w2 = w * w;
        let x = w + w * (w2 * polevl(w2, &P0) / p1evl(w2, &Q0));
        x * S2PI
    }

    /// `ndtri` for 0 < y ≤ e^-2, as a positive number (the caller negates).
    fn ndtri_tail(y: f64) -> f64 {
        let t = (-2.0 * y.ln()).sqrt();
        let x0 = t - t.ln() / t;
        let z = 1.0 / t;
        let x1 = if t < 8.0 {
            z * polevl(z, &P1) / p1evl(z, &Q1)
        } else {
            z * polevl(z, &P2) / p1evl(z, &Q2)
        };
        x0 - x1
    }

    /// ln Γ(x) for x > 0 (§5), with denominator table `c` for the rational
    /// approximation on [2, 3). POV-Ray's behaviour is `c = C_POV`.
    pub(super) fn lgam(x: f64, c: &[f64; 6]) -> f64 {
        if x < 13.0 {
            lgam_small(x, c)
        } else if x > MAXLGM {
            MAXNUM
        } else {
            lgam_stirling(x)
        }
    }

    /// `lgam` for x < 13: shift x into [2, 3) by the recurrence
    /// Γ(x+1) = x·Γ(x), then use the rational approximation in r = x − 2.
    fn lgam_small(mut x: f64, c: &[f64; 6]) -> f64 {
        let mut z = 1.0;
        while x >= 3.0 {
            x -= 1.0;
            z *= x;
        }
        while x < 2.0 {
            if x == 0.0 {
                return MAXNUM;
            }
            z /= x;
            x += 1.0;
        }
        if x == 2.0 {
            return z.ln();
        }
        let r = x - 2.0;
        z.ln() + r * polevl(r, &B) / p1evl(r, c)
    }

    /// `lgam` for 13 ≤ x ≤ MAXLGM (and NaN): Stirling's series.
    fn lgam_stirling(x: f64) -> f64 {
        let q = (x - 0.5) * x.ln() - x + LS2PI;
        if x > 1.0e8 {
            return q;
        }
        let p = 1.0 / (x * x);
        if x >= 1000.0 {
            q + ((7.936_507_936_507_936_507_936_5e-4 * p - 2.777_777_777_777_777_777_777_8e-3) * p
                + 0.083_333_333_333_333_333_333_3)
                / x
        } else {
            q + polevl(p, &A) / x
        }
    }

    /// The common prefactor xᵃ e⁻ˣ / Γ(a) of `igam` and `igamc`, or `None`
    /// when its logarithm is below −MAXLOG (the caller then returns 0).
    fn prefactor(a: f64, x: f64) -> Option<f64> {
        let ax = a * x.ln() - x - lgam(a, &C_POV);
        if ax < -MAXLOG {
            None
        } else {
            Some(ax.exp())
        }
    }

    /// Regularised lower incomplete gamma P(a, x) (§5), by its power series.
    fn igam(a: f64, x: f64) -> f64 {
        if x <= 0.0 || a <= 0.0 {
            return 0.0;
        }
        if x > 1.0 && x > a {
            return 1.0 - igamc(a, x);
        }
        let Some(ax) = prefactor(a, x) else {
            return 0.0;
        };
        let mut r = a;
        let mut c = 1.0;
        let mut s = 1.0;
        loop {
            r += 1.0;
            c *= x / r;
            s += c;
            // "Continue while c/s > MACHEP", so that a NaN ends the loop.
            let more = c / s > MACHEP;
            if !more {
                break;
            }
        }
        s * ax / a
    }

    /// Regularised upper incomplete gamma Q(a, x) (§5), by its continued
    /// fraction.
    pub(super) fn igamc(a: f64, x: f64) -> f64 {
        if x <= 0.0 || a <= 0.0 {
            return 1.0;
        }
        if x < 1.0 || x < a {
            return 1.0 - igam(a, x);
        }
        let Some(ax) = prefactor(a, x) else {
            return 0.0;
        };
        igamc_fraction(a, x) * ax
    }

    /// The continued fraction of `igamc`, iterated until two successive
    /// convergents agree to MACHEP (in effect: are bit-identical).
    pub(super) fn igamc_fraction(a: f64, x: f64) -> f64 {
        let mut y = 1.0 - a;
        let mut z = x + y + 1.0;
        let mut c = 0.0;
        let (mut p2, mut q2) = (1.0, x);
        let (mut p1, mut q1) = (x + 1.0, z * x);
        let mut ans = p1 / q1;
        loop {
            c += 1.0;
            y += 1.0;
            z += 2.0;
            let yc = y * c;
            let p = p1 * z - p2 * yc;
            let q = q1 * z - q2 * yc;
            let t = if q != 0.0 {
                let r = p / q;
                let t = ((ans - r) / r).abs();
                ans = r;
                t
            } else {
                1.0
            };
            (p2, p1, q2, q1) = (p1, p, q1, q);
            if p.abs() > BIG {
                p2 /= BIG;
                p1 /= BIG;
                q2 /= BIG;
                q1 /= BIG;
            }
            // "Continue while t > MACHEP", so that a NaN ends the loop.
            let more = t > MACHEP;
            if !more {
                return ans;
            }
        }
    }

    /// Solves igamc(a, x) = y0 for x (§6): Wilson–Hilferty start, then at
    /// most ten unguarded Newton steps. Returns 0 as soon as x ≤ 0.
    pub(super) fn igami(a: f64, y0: f64) -> f64 {
        let mut x = wilson_hilferty_start(a, y0);
        let lgm = lgam(a, &C_POV);
        for i in 0..10 {
            if x <= 0.0 {
                return 0.0;
            }
            let y = igamc(a, x);
            let g = (a - 1.0) * x.ln() - x - lgm;
            if g < -MAXLOG {
                break;
            }
            let g = -g.exp();
            if g == 0.0 {
                break;
            }
            let h = (y - y0) / g;
            x -= h;
            if i >= 3 && (h / x).abs() < 2.0 * MACHEP {
                break;
            }
        }
        x
    }

    /// The Wilson–Hilferty approximation a·(1 − d − z√d)³, d = 1/(9a),
    /// z = ndtri(y0), used as the Newton start.
    fn wilson_hilferty_start(a: f64, y0: f64) -> f64 {
        let d = 1.0 / (9.0 * a);
        let t = 1.0 - d - ndtri(y0) * d.sqrt();
        a * t * t * t
    }
}

/// The exact quantile: a bracketed Newton iteration on statrs's incomplete
/// gamma functions, in the variable u = ln t.
///
/// With T the smaller tail (Q for y ≤ ½, else P) and p its target, the
/// residual is h(u) = ±(ln T(eᵘ) − ln p), signed to increase with u, and
/// h'(u) = t·f(t)/T(t) with f the gamma density. In u the lower tail is nearly
/// linear (ln P ≈ a·u + const for small t) and the upper tail nearly linear in
/// t, so Newton converges in a few steps from the Wilson–Hilferty start. The
/// Newton step δ = −h/h' is applied as t ← t·e^δ, which keeps t itself (not
/// ln t) as the iterate and so loses no precision for very small or large t.
///
/// A bracket [lo, hi] on t is kept from the signs of h; a step that is not
/// finite or leaves the bracket is replaced by geometric bisection (or by
/// outward steps of growing size while one side is still open), so the
/// iteration always converges.
mod exact {
    use super::{gamma_lr, gamma_ur, ln_gamma, pov};

    /// Stop when a Newton step changes t by less than this, relatively.
    const STEP_TOL: f64 = 1e-15;
    /// Safety cap; the vectors need at most a handful of steps.
    const MAX_STEPS: usize = 100;
    /// Below this, statrs's Q(a, t) is subnormal or zero; use [`q_fraction`].
    const Q_FLOOR: f64 = 1e-290;

    /// Above this df the Wilson–Hilferty approximation is used as it is: its
    /// relative error there is at most about 6e-12 for y ≥ 1e-10 (and falls
    /// as df^-1.5), while statrs's Q(a, t) loses digits to cancellation in
    /// a·ln t − t − ln Γ(a) (the median is off by 5e-12 at df = 1e8, 7e-11
    /// at 1e10), and its series slows down like √a (it no longer terminates
    /// once a + 1 == a).
    pub(super) const WILSON_HILFERTY_DF: f64 = 1e8;

    /// The Wilson–Hilferty approximation to the t with Q(a, t) = y:
    /// a·(1 − d + z√d)³ with d = 1/(9a) and z the upper-y normal quantile.
    pub(super) fn wilson_hilferty(a: f64, y: f64) -> f64 {
        let d = 1.0 / (9.0 * a);
        let z = -pov::ndtri(y);
        a * (1.0 - d + z * d.sqrt()).powi(3)
    }

    /// Which tail is being matched.
    #[derive(Clone, Copy)]
    enum Tail {
        /// Solve Q(a, t) = p.
        Upper,
        /// Solve P(a, t) = p.
        Lower,
    }

    /// The t with Q(a, t) = y, for a > 0 finite and 0 < y < 1.
    pub(super) fn gamma_quantile(a: f64, y: f64) -> f64 {
        gamma_quantile_counted(a, y).0
    }

    /// [`gamma_quantile`], also returning the number of residual evaluations.
    fn gamma_quantile_counted(a: f64, y: f64) -> (f64, usize) {
        let (tail, p) = if y <= 0.5 {
            (Tail::Upper, y)
        } else {
            (Tail::Lower, 1.0 - y)
        };
        let ln_p = p.ln();
        let lgam_a = ln_gamma(a);
        let mut t = start(a, tail, p, lgam_a);
        let mut bracket = Bracket::new();
        for step in 1..=MAX_STEPS {
            let (h, dh) = residual(a, tail, ln_p, lgam_a, t);
            if h == 0.0 {
                return (t, step);
            }
            let delta = -h / dh;
            let newton = t * delta.exp();
            if delta.abs() < STEP_TOL {
                // Converged; this last step may land on the bracket's edge.
                return (newton, step);
            }
            bracket.update(t, h);
            t = if bracket.contains(newton) {
                newton
            } else {
                bracket.fallback()
            };
            if bracket.is_tight() {
                return (t, step);
            }
        }
        (t, MAX_STEPS)
    }

    /// The interval (lo, hi) known to hold the root: h(lo) < 0 < h(hi).
    struct Bracket {
        /// Largest t seen with h < 0 (0 while none).
        lo: f64,
        /// Smallest t seen with h > 0 (+∞ while none).
        hi: f64,
        /// Size, in ln t, of the next outward step from a one-sided bracket.
        outward: f64,
    }

    impl Bracket {
        /// The whole half-line (0, ∞).
        fn new() -> Self {
            Bracket {
                lo: 0.0,
                hi: f64::INFINITY,
                outward: 1.0,
            }
        }

        /// Narrows the bracket with the residual h at t (NaN counts as > 0).
        fn update(&mut self, t: f64, h: f64) {
            if h < 0.0 {
                self.lo = t;
            } else {
                self.hi = t;
            }
        }

        /// Whether t is a usable iterate strictly inside the bracket.
        fn contains(&self, t: f64) -> bool {
            t.is_finite() && t > self.lo && t < self.hi
        }

        /// A replacement iterate: the geometric mean of a closed bracket, or
        /// a growing step outward from the one closed side.
        fn fallback(&mut self) -> f64 {
            if self.lo > 0.0 && self.hi.is_finite() {
                return self.lo.sqrt() * self.hi.sqrt();
            }
            self.outward *= 2.0;
            if self.lo > 0.0 {
                self.lo * self.outward.exp()
            } else {
                self.hi * (-self.outward).exp()
            }
        }

        /// Whether the bracket is closed to within STEP_TOL relative.
        fn is_tight(&self) -> bool {
            self.hi.is_finite() && self.hi - self.lo <= STEP_TOL * self.hi
        }
    }

    /// The starting t: Wilson–Hilferty, or for a lower tail where that is not
    /// positive, the small-t limit P(a, t) ≈ tᵃ/Γ(a+1). Clamped to normal
    /// positive numbers.
    fn start(a: f64, tail: Tail, p: f64, lgam_a: f64) -> f64 {
        let d = 1.0 / (9.0 * a);
        // z is the standard normal quantile of the matched tail, signed so
        // that larger t means larger z.
        let z = match tail {
            Tail::Upper => -pov::ndtri(p),
            Tail::Lower => pov::ndtri(p),
        };
        let base = 1.0 - d + z * d.sqrt();
        let t = if base > 0.0 {
            a * base.powi(3)
        } else {
            ((p.ln() + lgam_a + a.ln()) / a).exp()
        };
        t.clamp(f64::MIN_POSITIVE, f64::MAX)
    }

    /// The residual h and its derivative dh/d(ln t), at t (see the module
    /// description).
    fn residual(a: f64, tail: Tail, ln_p: f64, lgam_a: f64, t: f64) -> (f64, f64) {
        let ln_t_density = a * t.ln() - t - lgam_a;
        let (ln_tail, sign) = match tail {
            Tail::Upper => (ln_upper(a, t, ln_t_density), -1.0),
            Tail::Lower => (ln_lower(a, t), 1.0),
        };
        let h = sign * (ln_tail - ln_p);
        let dh = (ln_t_density - ln_tail).exp();
        (h, dh)
    }

    /// ln Q(a, t), from statrs while Q is a normal number, from the
    /// continued fraction in log space beyond. Edge values of t map to the
    /// limits ln Q(a, 0) = 0 and ln Q(a, ∞) = −∞.
    fn ln_upper(a: f64, t: f64, ln_t_density: f64) -> f64 {
        if t <= 0.0 {
            return 0.0;
        }
        if t == f64::INFINITY {
            return f64::NEG_INFINITY;
        }
        let q = gamma_ur(a, t);
        if q >= Q_FLOOR || t <= a + 1.0 {
            q.ln()
        } else {
            ln_t_density + q_fraction(a, t).ln()
        }
    }

    /// ln P(a, t) from statrs, with the limits at t = 0 and t = ∞.
    fn ln_lower(a: f64, t: f64) -> f64 {
        if t <= 0.0 {
            return f64::NEG_INFINITY;
        }
        if t == f64::INFINITY {
            return 0.0;
        }
        gamma_lr(a, t).ln()
    }

    /// Legendre's continued fraction Q(a, t)·Γ(a)·eᵗ/tᵃ =
    /// 1/(t+1−a− 1(1−a)/(t+3−a− 2(2−a)/(t+5−a− …))), by the modified Lentz
    /// method. Used only deep in the upper tail (t > a + 1), where it
    /// converges in a few terms.
    pub(super) fn q_fraction(a: f64, t: f64) -> f64 {
        q_fraction_counted(a, t).0
    }

    /// [`q_fraction`] and the number of terms it took.
    fn q_fraction_counted(a: f64, t: f64) -> (f64, u32) {
        const TINY: f64 = 1e-300;
        let mut terms = 1000;
        let mut b = t + 1.0 - a;
        let mut c = 1.0 / TINY;
        let mut d = 1.0 / b;
        let mut frac = d;
        for k in 1..1000 {
            let n = f64::from(k);
            let an = -n * (n - a);
            b += 2.0;
            d = an * d + b;
            if d.abs() < TINY {
                d = TINY;
            }
            c = b + an / c;
            if c.abs() < TINY {
                c = TINY;
            }
            d = 1.0 / d;
            let delta = d * c;
            frac *= delta;
            if (delta - 1.0).abs() < 1e-16 {
                terms = k;
                break;
            }
        }
        (frac, terms)
    }

    #[cfg(test)]
    mod tests {
        use super::*;

        /// For moderate df the iteration converges in a few Newton steps,
        /// across the whole range of y.
        #[test]
        fn few_steps() {
            let ys = [1e-300, 1e-30, 1e-5, 0.1, 0.5, 0.9, 0.999, 1.0 - 1e-15];
            let mut worst = 0;
            for df in (1..=100).map(f64::from) {
                for y in ys {
                    let (t, steps) = gamma_quantile_counted(df / 2.0, y);
                    assert!(t > 0.0 && t.is_finite());
                    worst = worst.max(steps);
                }
            }
            assert!(worst <= 12, "{worst} steps");
        }

        /// Deep in the upper tail (t > a + 1, where it is used) the
        /// continued fraction stops within a few dozen terms: its stop test
        /// is what keeps it from running all 1000.
        #[test]
        fn continued_fraction_stops_once_converged() {
            let mut checked = 0;
            for a in [0.5, 1.5, 4.0, 10.0, 20.0, 50.0] {
                for t in [a + 1.5, 2.0 * a + 2.0, 10.0 * a + 30.0, 1e4] {
                    let (_, terms) = q_fraction_counted(a, t);
                    assert!(terms <= 60, "a = {a}, t = {t}: {terms} terms");
                    checked += 1;
                }
            }
            assert_eq!(checked, 24);
        }

        /// The log-space continued fraction agrees with statrs where both
        /// are usable.
        #[test]
        fn continued_fraction_matches_statrs() {
            for &(a, t) in &[(0.5, 30.0), (1.5, 50.0), (10.0, 80.0), (20.0, 200.0)] {
                let ln_t_density = a * f64::ln(t) - t - ln_gamma(a);
                let ours = ln_t_density + q_fraction(a, t).ln();
                let theirs = gamma_ur(a, t).ln();
                assert!(
                    ((ours - theirs) / theirs).abs() < 1e-13,
                    "a = {a}, t = {t}: {ours} vs {theirs}"
                );
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// POV-Ray's continued fraction for Q(a, x) rescales its convergents
    /// when they pass 2^57 (docs/chdtri.md §5). Where a and x are large and
    /// close, it runs long enough to rescale several times; it must still
    /// agree with the log-space fraction, which never rescales. The pairs
    /// with a ≤ 5 converge before any rescaling and pin the plain path.
    #[test]
    fn continued_fraction_survives_rescaling() {
        for &(a, x) in &[
            (2.0, 5.0),
            (5.0, 5.5),
            (30.0, 31.0),
            (100.0, 101.0),
            (400.0, 401.0),
            (1000.0, 1010.0),
        ] {
            let pov = pov::igamc_fraction(a, x);
            let exact = exact::q_fraction(a, x);
            assert!(
                ((pov - exact) / exact).abs() < 1e-12,
                "a = {a}, x = {x}: {pov} vs {exact}"
            );
        }
    }

    /// POV-Ray's Q(a, x) on both of its paths: the continued fraction
    /// (x ≥ 1 and x ≥ a) and 1 − P by the power series (x < 1 or x < a),
    /// including a < x < 1, where P's own switch back to Q must not fire
    /// (it would recurse without end). Both paths carry the prefactor
    /// xᵃe⁻ˣ/Γ(a) with POV-Ray's lgam, off by Δ(a) = lgam_pov(a) − ln Γ(a)
    /// (docs/chdtri.md §7; 0.0396 at a = 0.5, df = 1), so the exact values
    /// are Q·e^{−Δ} on the fraction's path and 1 − P·e^{−Δ} on the
    /// series'. Against statrs to 1e-12 relative.
    #[test]
    fn upper_gamma_on_both_paths() {
        let mut checked = 0;
        for &(a, x) in &[
            (0.5, 0.7),
            (0.5, 0.2),
            (0.25, 0.9),
            (3.0, 2.0),
            (3.0, 0.5),
            (0.5, 3.0),
            (4.0, 6.0),
        ] {
            let shrink = (-(lgam_pov(a) - ln_gamma(a))).exp();
            let want = if x < 1.0 || x < a {
                1.0 - gamma_lr(a, x) * shrink
            } else {
                gamma_ur(a, x) * shrink
            };
            let ours = pov::igamc(a, x);
            assert!(
                ((ours - want) / want).abs() < 1e-12,
                "Q({a}, {x}): {ours} vs {want}"
            );
            checked += 1;
        }
        assert_eq!(checked, 7);
    }

    /// With Cephes' own table, lgam(0.5) is ln √π; POV-Ray's table makes it
    /// larger by Δ = 0.0395695996574008 (docs/chdtri.md §7).
    #[test]
    fn lgam_table_deviation() {
        let ln_sqrt_pi = 0.572_364_942_924_700_087_07;
        let cephes = pov::lgam(0.5, &pov::C_CEPHES);
        assert!((cephes - ln_sqrt_pi).abs() < 1e-15, "{cephes}");
        let delta = lgam_pov(0.5) - cephes;
        assert!((delta - 0.039_569_599_657_400_8).abs() < 1e-15, "{delta}");
        assert_eq!(lgam_pov(0.5), 0.611_934_542_582_100_78);
    }

    /// Integer arguments below 13 reduce to exactly 2 and skip the polynomial.
    #[test]
    fn lgam_integers() {
        assert_eq!(lgam_pov(2.0), 0.0);
        assert_eq!(lgam_pov(5.0), 24f64.ln());
    }

    /// ndtri: the symmetric point, the ±MAXNUM limits and a known quantile.
    #[test]
    fn ndtri_values() {
        assert_eq!(pov::ndtri(0.5), 0.0);
        assert_eq!(pov::ndtri(0.0), -1.701_411_834_604_692_317_316_873e38);
        assert_eq!(pov::ndtri(1.0), 1.701_411_834_604_692_317_316_873e38);
        assert!((pov::ndtri(0.975) - 1.959_963_984_540_054).abs() < 1e-15);
        assert!((pov::ndtri(1e-10) + 6.361_340_902_404_056).abs() < 1e-14);
    }

    /// NaN passes the domain check and comes out as NaN, without hanging.
    #[test]
    fn nan_propagates() {
        for (df, y) in [(f64::NAN, 0.5), (3.0, f64::NAN), (f64::NAN, f64::NAN)] {
            assert!(chdtri_pov(df, y).unwrap().is_nan());
            assert!(chdtri_exact(df, y).unwrap().is_nan());
        }
    }

    /// df = +∞: NaN from POV-Ray's routine, the limit from the exact one.
    #[test]
    fn infinite_df() {
        assert!(chdtri_pov(f64::INFINITY, 0.5).unwrap().is_nan());
        assert_eq!(chdtri_exact(f64::INFINITY, 0.5), Ok(f64::INFINITY));
        assert_eq!(chdtri_exact(f64::INFINITY, 1.0), Ok(0.0));
    }

    /// The enum dispatches to the two routines and serialises kebab-case.
    #[test]
    fn routine_enum() {
        assert_eq!(Chi2Routine::Pov.chdtri(1.0, 0.99), Ok(0.0));
        assert_eq!(Chi2Routine::Exact.chdtri(2.0, 1.0), Ok(0.0));
        assert_eq!(
            serde_json::to_string(&Chi2Routine::Exact).unwrap(),
            "\"exact\""
        );
        let pov: Chi2Routine = serde_json::from_str("\"pov\"").unwrap();
        assert_eq!(pov, Chi2Routine::Pov);
    }
}
