//! Unbiased ray marching (Kettunen, d'Eon, Pantaleoni, Novák, SIGGRAPH
//! 2021): docs/unbiased-ray-marching.md has the derivation and the
//! parameter choices. In short: a pilot comb of M jittered equidistant
//! lookups gives the control τ_c; T = e^{−τ_c}·Σ_k E(X)^k/k! with
//! X = τ_c − τ̂ for independent comb estimates τ̂; the order K is drawn by
//! roulette (P(K ≥ k) = c_k) and term k is the U-statistic
//! e_k(X₁…X_K)/C(K, k), divided by k!·c_k. Order 0 is ray marching; the
//! rare higher orders remove its bias. Zero variance where σ_t is
//! constant along the segment (every comb is exact, X = 0).

use super::{Budget, Estimator, Lookups, Problem, TEstimate};
use crate::uniform::Uniform;

/// Unbiased ray marching.
pub struct UnbiasedRayMarching {
    /// The least continuation probability of the roulette (keeps every
    /// order reachable, hence the estimator unbiased).
    pub q_min: f64,
    /// The scale of the roulette: q_k = max(q_min, min(1, gain·B/k)).
    pub gain: f64,
}

impl Default for UnbiasedRayMarching {
    fn default() -> Self {
        UnbiasedRayMarching {
            q_min: 0.05,
            gain: 2.0,
        }
    }
}

/// Orders beyond this are cut (with probability below q_min^MAX_ORDER).
const MAX_ORDER: usize = 48;

/// One comb estimate of the optical depth: M points at (j + ξ)·h.
#[inline]
fn comb(l: &mut Lookups, a: f64, h: f64, m: u64, xi: f64) -> f64 {
    let mut s = 0.0;
    for j in 0..m {
        s += l.at(a + (j as f64 + xi) * h);
    }
    s * h
}

impl Estimator for UnbiasedRayMarching {
    fn estimate(&self, p: &Problem, u: &mut dyn Uniform, budget: Budget) -> TEstimate {
        let mut l = Lookups::new(p.sigma, budget);
        let m = p.matched_lookups();
        let h = (p.b - p.a) / m as f64;
        // The pilot comb: the control τ_c and the roulette's bound B, the
        // comb's spread h·(Σ|Δσ| + |σ_last − σ_first|) (the total
        // variation of σ over the comb, wrapped around).
        let xi = u.next();
        let (mut tau_c, mut tv, mut first, mut prev) = (0.0, 0.0, 0.0, 0.0);
        for j in 0..m {
            if l.exhausted() {
                let v = l.exp(-tau_c * h);
                return l.cut(v);
            }
            let s = l.at(p.a + (j as f64 + xi) * h);
            if j == 0 {
                first = s;
            } else {
                tv += (s - prev).abs();
            }
            prev = s;
            tau_c += s;
        }
        tau_c *= h;
        let bound = if m == 1 {
            tau_c
        } else {
            h * (tv + (prev - first).abs())
        };
        // The order: P(K ≥ k) = c_k = ∏_{j ≤ k} q_j, from one uniform. The
        // c_j are recomputed below rather than kept, and where K is 0 (with
        // probability 1 − q₁: 0.95 on a constant medium) the estimate is
        // ray marching's e^{−τ_c}, with no array to fill.
        let q = |j: usize| (self.gain * bound / j as f64).clamp(self.q_min, 1.0);
        let u0 = u.next();
        let mut k = 0usize;
        let mut c = 1.0f64;
        while k < MAX_ORDER {
            let next = c * q(k + 1);
            if u0 >= next {
                break;
            }
            k += 1;
            c = next;
        }
        let mut sum = 1.0;
        if k > 0 {
            // K comb estimates X_i = τ_c − τ̂_i; e_j their elementary
            // symmetric polynomials.
            let mut e = [0.0f64; MAX_ORDER + 1];
            e[0] = 1.0;
            for i in 1..=k {
                if l.exhausted() {
                    let v = l.exp(-tau_c);
                    return l.cut(v);
                }
                let x = tau_c - comb(&mut l, p.a, h, m, u.next());
                for j in (1..=i).rev() {
                    e[j] += e[j - 1] * x;
                }
            }
            // Σ_j e_j/C(K, j)/(j!·c_j).
            let mut binom = 1.0;
            let mut fact = 1.0;
            let mut c = 1.0;
            for (j, &ej) in e.iter().enumerate().take(k + 1).skip(1) {
                binom = binom * (k + 1 - j) as f64 / j as f64;
                fact *= j as f64;
                c *= q(j);
                sum += ej / binom / (fact * c);
            }
        }
        let v = l.exp(-tau_c) * sum;
        l.done(v)
    }
}
