//! The power-series CMF estimator ("pseries_cdf", Georgiev et al. 2019):
//! docs/transmittance.md, "Power series". W₀ = 1,
//! W_i = W_{i−1}·X_i/i with X_i = τ̄·(1 − σ_t(x_i)/μ̄(x_i)); the terms are
//! taken deterministically until the Poisson(τ̄) CDF of the orders taken
//! reaches `level` (0.99), then by Russian roulette with continuation
//! probability min(1, τ̄/i) at term i (one uniform for the whole
//! roulette), each divided by its survival probability; the estimate is
//! e^{−τ̄}·Σ terms. Unbiased for any μ̄ > 0.
//!
//! The weights, the sum and the Poisson probabilities are extended-range
//! numbers ([`Ext`]), so that the estimator stays exact where e^{−τ̄}
//! underflows and τ̄^i/i! overflows (docs/transmittance.md, "Large
//! optical depth").

use super::extended::Ext;
use super::flights::Points;
use super::{at_most, recip, Budget, Estimator, Lookups, Problem, TEstimate};
use crate::uniform::Uniform;
use std::cell::Cell;

/// The CMF power series.
pub struct PseriesCdf {
    /// The CDF level of the deterministic prefix.
    pub level: f64,
}

thread_local! {
    /// The last prefix length found on this thread: (τ̄, level, budget)
    /// as bits, and the length. The length is a pure function of the key,
    /// so this memo changes no result, only skips the CDF recursion when
    /// estimates repeat a segment (as the canonical study's cells do).
    static PREFIX: Cell<(u64, u64, u64, u64)> = const { Cell::new((u64::MAX, 0, 0, 0)) };
}

/// The orders taken before the Poisson(τ̄) CDF reaches `level` (found
/// first: it depends on τ̄ alone, so that the term loop has a fixed trip
/// count). Past the budget the count no longer matters, since the term
/// loop stops there: the count is capped at budget + 1, and where
/// τ̄ − 1 > budget the CDF's level lies beyond the budget for certain (the
/// 0.99 quantile is at least the median, at least τ̄ − ln 2).
fn prefix(tau: f64, level: f64, budget: Budget, scale: f64, l: &mut Lookups) -> u64 {
    let key = (tau.to_bits(), level.to_bits(), budget.0);
    let memo = PREFIX.with(|c| c.get());
    if (memo.0, memo.1, memo.2) == key {
        return memo.3;
    }
    let cap = budget.0.saturating_add(1);
    let n = if tau - 1.0 > budget.0 as f64 {
        cap
    } else if scale >= f64::MIN_POSITIVE {
        let mut pois = scale;
        let mut cdf = pois;
        let mut n = 0u64;
        while cdf < level && n < cap {
            n += 1;
            pois *= tau / n as f64;
            cdf += pois;
        }
        n
    } else {
        let mut pois = Ext::exp_neg(l, tau);
        let mut cdf = pois.get();
        let mut n = 0u64;
        while cdf < level && n < cap {
            n += 1;
            pois.mul(tau / n as f64);
            cdf += pois.get();
        }
        n
    };
    PREFIX.with(|c| c.set((key.0, key.1, key.2, n)));
    n
}

impl Estimator for PseriesCdf {
    fn estimate(&self, p: &Problem, u: &mut dyn Uniform, budget: Budget) -> TEstimate {
        let mut l = Lookups::new(p.sigma, budget);
        let tau = p.majorant_depth();
        let scale = l.exp(-tau);
        let pts = Points::new(p);
        let n = prefix(tau, self.level, budget, scale, &mut l);
        let mut w = Ext::new(1.0);
        let mut sum = Ext::new(1.0);
        let mut i = 0u64;
        while i < n {
            if l.exhausted() {
                let v = sum.times_exp_neg(&mut l, tau, scale);
                return l.cut(v);
            }
            i += 1;
            let (x, inv) = pts.at(u.next() * tau);
            w.mul(tau * (1.0 - l.at(x) * inv) * recip(i));
            sum.add(w);
        }
        let u0 = u.next();
        let mut survive = 1.0;
        loop {
            i += 1;
            survive *= at_most(tau * recip(i), 1.0);
            if u0 >= survive {
                break;
            }
            if l.exhausted() {
                let v = sum.times_exp_neg(&mut l, tau, scale);
                return l.cut(v);
            }
            let (x, inv) = pts.at(u.next() * tau);
            w.mul(tau * (1.0 - l.at(x) * inv) * recip(i));
            let mut t = w;
            if t.e == 0 {
                t.m /= survive;
            } else {
                t.mul(1.0 / survive);
            }
            sum.add(t);
        }
        let v = sum.times_exp_neg(&mut l, tau, scale);
        l.done(v)
    }
}
