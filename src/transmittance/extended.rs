//! Extended-range numbers for the power series at large optical depth
//! (docs/transmittance.md, "Large optical depth"): a value m·2^e with an
//! f64 mantissa and an i64 binary exponent. Past τ̄ ≈ 708 the factor
//! e^{−τ̄} underflows and the unscaled weights τ̄^i/i! overflow, so the
//! Poisson CDF never reaches its level and the estimate runs to its
//! lookup budget; with the exponent kept apart, every weight and term is
//! exact to f64 rounding whatever τ̄.
//!
//! While the exponent is 0 an [`Ext`] is the plain f64 (its products and
//! sums round exactly as f64's do), so estimates at ordinary depths are
//! bit for bit those of plain arithmetic; the mantissa is renormalised
//! only when it leaves [2^−1000, 2^1000].

/// Above this magnitude the mantissa is renormalised.
const BIG: f64 = f64::from_bits((1023 + 1000) << 52);
/// Below this magnitude (with a non-zero exponent) it is renormalised.
const SMALL: f64 = f64::from_bits((1023 - 1000) << 52);
/// ln 2 in two parts: `LN2_HI` has 21 trailing zero bits, so k·LN2_HI is
/// exact for |k| < 2^21 and e^{−τ + k·ln 2} keeps its precision when τ
/// and k·ln 2 nearly cancel.
const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76);

/// 2^k as an f64: 0 below the subnormals, ∞ above the largest finite.
#[inline]
pub fn pow2(k: i64) -> f64 {
    if k > 1023 {
        f64::INFINITY
    } else if k >= -1022 {
        f64::from_bits(((k + 1023) as u64) << 52)
    } else if k >= -1074 {
        f64::from_bits(1u64 << (k + 1074))
    } else {
        0.0
    }
}

/// x·2^k without an intermediate overflow or underflow.
#[inline]
fn scale(x: f64, k: i64) -> f64 {
    if (-1022..=1023).contains(&k) {
        x * pow2(k)
    } else {
        let h = k / 2;
        x * pow2(h) * pow2(k - h)
    }
}

/// x = m·2^k with |m| ∈ [1, 2), for finite non-zero x.
#[inline]
fn frexp(x: f64) -> (f64, i64) {
    let (x, shift) = if x.abs() < f64::MIN_POSITIVE {
        (x * pow2(64), -64)
    } else {
        (x, 0)
    };
    let bits = x.to_bits();
    let e = ((bits >> 52) & 0x7ff) as i64 - 1023;
    let m = f64::from_bits((bits & !(0x7ffu64 << 52)) | (1023u64 << 52));
    (m, e + shift)
}

/// A number m·2^e.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ext {
    pub m: f64,
    pub e: i64,
}

impl Ext {
    /// The plain number x.
    #[inline(always)]
    pub const fn new(x: f64) -> Ext {
        Ext { m: x, e: 0 }
    }

    /// e^{−τ} for τ ≥ 0, one counted exponential: the plain e^{−τ} while it
    /// is a normal f64 (τ ≤ 700), else a mantissa near e^{−350} and the
    /// rest in the exponent.
    #[inline]
    pub fn exp_neg(l: &mut super::Lookups, tau: f64) -> Ext {
        if tau <= 700.0 || !tau.is_finite() {
            return Ext::new(l.exp(-tau));
        }
        let k = ((tau - 350.0) / std::f64::consts::LN_2).floor() as i64;
        let kf = k as f64;
        Ext {
            m: l.exp(-tau + kf * LN2_HI + kf * LN2_LO),
            e: -k,
        }
    }

    /// self ← self·f.
    #[inline(always)]
    pub fn mul(&mut self, f: f64) {
        let m = self.m * f;
        let a = m.abs();
        if a <= BIG && (a >= SMALL || self.e == 0) {
            self.m = m;
        } else {
            self.mul_slow(f);
        }
    }

    #[cold]
    #[inline(never)]
    fn mul_slow(&mut self, f: f64) {
        if !f.is_finite() || !self.m.is_finite() {
            self.m *= f;
            return;
        }
        if f == 0.0 || self.m == 0.0 {
            *self = Ext::new(0.0);
            return;
        }
        let (mf, ef) = frexp(f);
        let (mm, em) = frexp(self.m * mf);
        self.m = mm;
        self.e = self.e + ef + em;
    }

    /// The value as an f64 (0 or ±∞ past its range).
    #[inline(always)]
    pub fn get(&self) -> f64 {
        if self.e == 0 {
            self.m
        } else {
            scale(self.m, self.e)
        }
    }

    /// self ← self + x.
    #[inline(always)]
    pub fn add(&mut self, x: Ext) {
        if x.e == self.e {
            self.m += x.m;
            if self.e != 0 && self.m.abs() > BIG {
                self.renormalise();
            }
        } else {
            self.add_slow(x);
        }
    }

    #[cold]
    #[inline(never)]
    fn add_slow(&mut self, x: Ext) {
        if self.m == 0.0 {
            *self = x;
            return;
        }
        if x.m == 0.0 {
            return;
        }
        let e = self.e.max(x.e);
        self.m = scale(self.m, self.e - e) + scale(x.m, x.e - e);
        self.e = e;
        self.renormalise();
    }

    #[cold]
    #[inline(never)]
    fn renormalise(&mut self) {
        if self.m.is_finite() && self.m != 0.0 {
            let (m, k) = frexp(self.m);
            self.m = m;
            self.e += k;
        }
    }

    /// self·e^{−τ} as an f64 (one counted exponential), `exp_tau` being
    /// e^{−τ} already computed: the plain product while the exponent is 0
    /// and e^{−τ} is a normal f64.
    #[inline]
    pub fn times_exp_neg(&self, l: &mut super::Lookups, tau: f64, exp_tau: f64) -> f64 {
        if self.e == 0 && exp_tau >= f64::MIN_POSITIVE {
            return self.m * exp_tau;
        }
        if self.m == 0.0 || !self.m.is_finite() {
            return self.m * exp_tau;
        }
        let (m, k) = frexp(self.m);
        let k = (k + self.e) as f64;
        m * l.exp(-tau + k * LN2_HI + k * LN2_LO)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn products_and_sums_past_the_f64_range_round_trip() {
        let mut x = Ext::new(1.0);
        // (1e300)^5 · (1e-300)^5 = 1.
        for _ in 0..5 {
            x.mul(1e300);
        }
        assert!(x.e > 1000, "{x:?}");
        for _ in 0..5 {
            x.mul(1e-300);
        }
        assert!((x.get() - 1.0).abs() < 1e-13, "{x:?}");
        let mut s = Ext::new(2.0);
        let mut big = Ext::new(1.0);
        big.mul(1e300);
        big.mul(1e300);
        s.add(big);
        for _ in 0..2 {
            s.mul(1e-300);
        }
        assert!((s.get() - 1.0).abs() < 1e-13, "{s:?}");
    }

    #[test]
    fn ln2_in_two_parts() {
        assert!((LN2_HI + LN2_LO - std::f64::consts::LN_2).abs() <= f64::EPSILON * 0.5);
        assert_eq!(LN2_HI.to_bits() & ((1 << 21) - 1), 0);
    }

    #[test]
    fn plain_numbers_stay_plain() {
        let mut x = Ext::new(0.3);
        x.mul(7.0);
        x.add(Ext::new(0.1));
        assert_eq!(x, Ext::new(0.3 * 7.0 + 0.1));
        assert_eq!(pow2(-1074), f64::from_bits(1));
        assert_eq!(pow2(3), 8.0);
    }

    /// Far past the f64 range, e^{−τ} and x·e^{−τ} stay accurate to a
    /// few ulps: both fold the exponent's k·ln 2 back in two parts, so a
    /// wrong low part (about 1.9e-10 per unit of k) would cost 4e-7 of
    /// relative accuracy at k = 1000.
    #[test]
    fn exponentials_past_the_f64_range_keep_their_precision() {
        let f = |_: f64| 0.0;
        let mut l = super::super::Lookups::new(&f, super::super::Budget::default());
        let ln2 = std::f64::consts::LN_2;
        let mut checked = 0;
        for (e, rest) in [(1000i64, 0.5f64), (1500, 2.25), (2000, 7.0)] {
            // 2^e · e^{−(e·ln 2 + rest)} = e^{−rest}.
            let x = Ext { m: 1.0, e };
            let tau = e as f64 * ln2 + rest;
            let got = x.times_exp_neg(&mut l, tau, (-tau).exp());
            let want = (-rest).exp();
            // τ itself carries ulp(τ) ≈ 2e-13 of rounding at τ ≈ 1400.
            let tol = 4.0 * f64::EPSILON * tau;
            assert!(
                ((got - want) / want).abs() <= tol,
                "2^{e}·e^-{tau}: {got} vs {want}"
            );
            // e^{−τ} as an Ext: ln of its mantissa plus its exponent's.
            let big = Ext::exp_neg(&mut l, tau);
            let folded = big.m.ln() + big.e as f64 * ln2;
            assert!((folded + tau).abs() <= tol, "exp_neg({tau}): ln {folded}");
            checked += 1;
        }
        assert_eq!(checked, 3);
    }
}
