//! The statistical tests of a comparison, each two-sided: Mann–Whitney U
//! (rank-sum), Welch's t, the pooled two-proportion z test, and Holm's
//! step-down correction for a family of tests.

use statrs::distribution::{ContinuousCDF, Normal, StudentsT};

/// The result of a two-sample test.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TestResult {
    /// Two-sided p-value.
    pub p: f64,
    /// A standardised effect size, positive when the candidate is larger.
    pub effect: f64,
}

/// Largest group for which [`mann_whitney`] uses the exact null
/// distribution (without ties): C(2·25, 25) ≈ 1.3e14 fits a double
/// exactly, and the count takes microseconds.
pub const EXACT_MAX: usize = 25;

/// Two-sided Mann–Whitney U test of `cand` against `base`.
///
/// The U statistic and the tie-corrected normal approximation with
/// continuity correction are scipy's method, the one
/// `statrs::stats_tests::mannwhitneyu` implements; they are computed here
/// from one sort of the pooled values (`rank_sum`), O((n+m)·log(n+m)),
/// because statrs's ranking compares every pair of values first, which
/// at 65,536 trials a side is 10¹⁰ comparisons per test. The results are
/// the same to the bit (a unit test checks it against statrs). Without
/// ties and with both groups of at most [`EXACT_MAX`] values, the p-value
/// is exact instead, from the null distribution of U (the Gaussian
/// binomial coefficient): for 10 against 10 timing batches the smallest
/// two-sided p is then 2/C(20,10) ≈ 1.1e-5 rather than the
/// approximation's 1.8e-4, which matters under a Holm correction over
/// hundreds of tests.
///
/// The effect is the rank-biserial correlation 2·U_cand/(n·m) − 1 in
/// [−1, 1]: the probability that a candidate value exceeds a base value,
/// minus the reverse. `None` when a group is empty or a value is NaN.
pub fn mann_whitney(base: &[f64], cand: &[f64]) -> Option<TestResult> {
    let (n, m) = (cand.len(), base.len());
    if n == 0 || m == 0 || base.iter().chain(cand).any(|x| x.is_nan()) {
        return None;
    }
    let rs = rank_sum(base, cand);
    if rs.groups == 1 {
        // Every value equal: no evidence of any difference.
        return Some(TestResult {
            p: 1.0,
            effect: 0.0,
        });
    }
    let ties = rs.tie_term > 0;
    let nm = (n * m) as f64;
    // U of the candidate from its rank sum (exact: ranks are half-integers
    // and their sums stay far below 2⁵²).
    let u_cand = rs.cand_ranks - (n * (n + 1) / 2) as f64;
    let p = if !ties && n <= EXACT_MAX && m <= EXACT_MAX {
        let u = u_cand.max(nm - u_cand).round() as usize;
        (2.0 * exact_upper_tail(n, m, u)).min(1.0)
    } else {
        asymptotic_p(u_cand.max(nm - u_cand), n, m, rs.tie_term)
    };
    Some(TestResult {
        p,
        effect: 2.0 * u_cand / nm - 1.0,
    })
}

/// The ranks of the pooled values, as far as the U test needs them.
struct RankSum {
    /// Sum of the candidate's midranks (1-based).
    cand_ranks: f64,
    /// Σ (t³ − t) over the groups of t equal values.
    tie_term: u128,
    /// Distinct values.
    groups: usize,
}

/// Midranks of `base` ∪ `cand` (no NaN) from one sort: equal values share
/// the mean of their ranks.
fn rank_sum(base: &[f64], cand: &[f64]) -> RankSum {
    let mut all: Vec<(f64, bool)> = cand
        .iter()
        .map(|&x| (x, true))
        .chain(base.iter().map(|&x| (x, false)))
        .collect();
    // partial_cmp, not total_cmp: −0 and +0 are one value, as for statrs.
    all.sort_unstable_by(|a, b| a.0.partial_cmp(&b.0).expect("no NaN"));
    let mut out = RankSum {
        cand_ranks: 0.0,
        tie_term: 0,
        groups: 0,
    };
    let mut i = 0;
    while i < all.len() {
        let j = i + all[i..].iter().take_while(|x| x.0 == all[i].0).count();
        let t = j - i;
        let rank = (i + 1) as f64 + (t as f64 - 1.0) / 2.0;
        let in_cand = all[i..j].iter().filter(|x| x.1).count();
        out.cand_ranks += rank * in_cand as f64;
        out.tie_term += (t as u128).pow(3) - t as u128;
        out.groups += 1;
        i = j;
    }
    out
}

/// The two-sided p of U = `u` (the larger of the two groups' U) from the
/// normal approximation with the tie correction and the continuity
/// correction, in scipy's (and statrs's) arithmetic.
fn asymptotic_p(u: f64, n1: usize, n2: usize, tie_term: u128) -> f64 {
    let mu = ((n1 * n2) as f64) / 2.0;
    let (n1, n2) = (n1 as f64, n2 as f64);
    let n = n1 + n2;
    let s = (n1 * n2 / 12.0 * ((n + 1.0) - tie_term as f64 / (n * (n - 1.0)))).sqrt();
    let z = (u - mu - 0.5) / s;
    (2.0 * (1.0 - Normal::standard().cdf(z))).clamp(0.0, 1.0)
}

/// P(U ≥ u) under the null hypothesis for groups of `n` and `m` values
/// without ties. The number of arrangements with U = k is the coefficient
/// of q^k in the Gaussian binomial [n+m choose n]_q =
/// ∏_{i=1..n} (1 − q^{m+i}) / (1 − q^i), computed exactly in integers.
pub fn exact_upper_tail(n: usize, m: usize, u: usize) -> f64 {
    let deg = n * m;
    if u > deg {
        return 0.0;
    }
    let mut c = vec![0i128; deg + 1];
    c[0] = 1;
    for i in 1..=n {
        // Multiply by (1 − q^{m+i}) (descending, in place).
        let s = m + i;
        for k in (s..=deg).rev() {
            c[k] -= c[k - s];
        }
        // Divide by (1 − q^i): the quotient's coefficients are running
        // sums with stride i (exact: the product is a polynomial).
        for k in i..=deg {
            c[k] += c[k - i];
        }
    }
    let total: i128 = c.iter().sum();
    let upper: i128 = c[u..].iter().sum();
    upper as f64 / total as f64
}

/// Two-sided Welch's t test of the difference of two means, from each
/// group's mean, standard deviation and size. The effect is Cohen's d
/// with the average variance, (mean_cand − mean_base)/√((s_b² + s_c²)/2).
/// `None` when a group has fewer than 2 values, a figure is not finite,
/// or both standard deviations are 0 (compare such groups exactly).
pub fn welch(base: (f64, f64, u64), cand: (f64, f64, u64)) -> Option<TestResult> {
    let ((m1, s1, n1), (m2, s2, n2)) = (base, cand);
    if n1 < 2 || n2 < 2 || ![m1, s1, m2, s2].iter().all(|x| x.is_finite()) {
        return None;
    }
    let (v1, v2) = (s1 * s1 / n1 as f64, s2 * s2 / n2 as f64);
    let se2 = v1 + v2;
    if se2 <= 0.0 {
        return None;
    }
    let t = (m2 - m1) / se2.sqrt();
    let df = se2 * se2 / (v1 * v1 / (n1 - 1) as f64 + v2 * v2 / (n2 - 1) as f64);
    let dist = StudentsT::new(0.0, 1.0, df).ok()?;
    let p = (2.0 * dist.cdf(-t.abs())).min(1.0);
    let d = (m2 - m1) / (0.5 * (s1 * s1 + s2 * s2)).sqrt();
    Some(TestResult { p, effect: d })
}

/// Two-sided pooled two-proportion z test of x_c/n_c against x_b/n_b.
/// The effect is Cohen's h, 2·asin√p_c − 2·asin√p_b. `None` when a group
/// is empty.
pub fn two_proportions(base: (u64, u64), cand: (u64, u64)) -> Option<TestResult> {
    let ((x1, n1), (x2, n2)) = (base, cand);
    if n1 == 0 || n2 == 0 {
        return None;
    }
    let (p1, p2) = (x1 as f64 / n1 as f64, x2 as f64 / n2 as f64);
    let h = 2.0 * p2.sqrt().asin() - 2.0 * p1.sqrt().asin();
    let pooled = (x1 + x2) as f64 / (n1 + n2) as f64;
    let var = pooled * (1.0 - pooled) * (1.0 / n1 as f64 + 1.0 / n2 as f64);
    if var <= 0.0 {
        // Both groups all covered (or all not): identical proportions.
        return Some(TestResult { p: 1.0, effect: h });
    }
    let z = (p2 - p1) / var.sqrt();
    let p = statrs::function::erf::erfc(z.abs() / std::f64::consts::SQRT_2).min(1.0);
    Some(TestResult { p, effect: h })
}

/// Holm's step-down adjusted p-values: with p sorted ascending,
/// adj₍ᵢ₎ = max_{j ≤ i} min(1, (m − j + 1)·p₍ⱼ₎). Rejecting every test
/// with adj < α controls the family-wise error rate at α whatever the
/// dependence between the tests.
pub fn holm(p: &[f64]) -> Vec<f64> {
    let m = p.len();
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&a, &b| p[a].total_cmp(&p[b]));
    let mut adj = vec![0.0; m];
    let mut running: f64 = 0.0;
    for (rank, &i) in order.iter().enumerate() {
        let v = ((m - rank) as f64 * p[i]).min(1.0);
        running = running.max(v);
        adj[i] = running;
    }
    adj
}

#[cfg(test)]
mod tests {
    use super::*;
    use statrs::stats_tests::mannwhitneyu::{mannwhitneyu, MannWhitneyUMethod};
    use statrs::stats_tests::Alternative;

    /// P(U ≥ u) by enumerating every assignment of ranks to the groups.
    fn brute_upper_tail(n: usize, m: usize, u: usize) -> f64 {
        let total = n + m;
        let (mut hits, mut all) = (0u64, 0u64);
        for mask in 0u32..(1 << total) {
            if mask.count_ones() as usize != n {
                continue;
            }
            // U of the group in `mask`: pairs (mask rank > other rank).
            let mut uu = 0;
            for a in 0..total {
                for b in 0..total {
                    if mask & (1 << a) != 0 && mask & (1 << b) == 0 && a > b {
                        uu += 1;
                    }
                }
            }
            all += 1;
            hits += (uu >= u) as u64;
        }
        hits as f64 / all as f64
    }

    #[test]
    fn exact_null_distribution_matches_enumeration() {
        for (n, m) in [(1, 1), (2, 3), (3, 3), (4, 5), (6, 4), (5, 7)] {
            for u in 0..=n * m + 1 {
                let a = exact_upper_tail(n, m, u);
                let b = brute_upper_tail(n, m, u);
                assert!((a - b).abs() < 1e-15, "n={n} m={m} u={u}: {a} vs {b}");
            }
        }
        // The smallest two-sided p for 10 against 10: 2/C(20,10).
        assert_eq!(2.0 * exact_upper_tail(10, 10, 100), 2.0 / 184756.0);
    }

    #[test]
    fn exact_p_agrees_with_statrs_exact_where_statrs_has_it() {
        let x = [19.0, 22.0, 16.0, 29.0, 24.0];
        let y = [20.0, 11.0, 17.0, 12.0];
        let (_, p) =
            mannwhitneyu(&x, &y, MannWhitneyUMethod::Exact, Alternative::TwoSided).unwrap();
        let r = mann_whitney(&y, &x).unwrap();
        assert!((r.p - p).abs() < 1e-12, "{} vs {p}", r.p);
        // scipy.stats.mannwhitneyu(x, y): U = 17, p = 0.1111.
        assert!((p - 0.1111111111111111).abs() < 1e-12);
        assert!((r.effect - (2.0 * 17.0 / 20.0 - 1.0)).abs() < 1e-15);
    }

    /// The one-sort rank sum gives statrs's U and asymptotic p to the
    /// bit, on continuous data, on heavy ties (counts like samples per
    /// ray), with −0 against +0, and on groups of unequal sizes.
    #[test]
    fn rank_sum_matches_statrs_to_the_bit() {
        use crate::sampling::{Seeded, Uniform};
        let mut rng = Seeded::new(20261220);
        let mut cases: Vec<(Vec<f64>, Vec<f64>)> = Vec::new();
        for &(n, m) in &[(30, 30), (26, 200), (500, 499), (1000, 1500)] {
            let a: Vec<f64> = (0..m).map(|_| rng.next()).collect();
            let b: Vec<f64> = (0..n).map(|_| rng.next() * 1.1).collect();
            cases.push((a, b));
            let a: Vec<f64> = (0..m).map(|_| (rng.next() * 7.0).floor()).collect();
            let b: Vec<f64> = (0..n).map(|_| (rng.next() * 8.0).floor()).collect();
            cases.push((a, b));
        }
        cases.push((vec![-0.0, 0.0, 1.0, 2.0], vec![0.0, 0.0, -0.0, 3.0, 1.0]));
        cases.push((vec![1.0; 40], vec![1.0, 1.0, 2.0]));
        for (base, cand) in &cases {
            let ours = mann_whitney(base, cand).unwrap();
            let (u, p) = mannwhitneyu(
                cand,
                base,
                MannWhitneyUMethod::AsymptoticInclContinuityCorrection,
                Alternative::TwoSided,
            )
            .unwrap();
            let nm = (cand.len() * base.len()) as f64;
            assert_eq!(ours.effect.to_bits(), (2.0 * u / nm - 1.0).to_bits());
            assert_eq!(ours.p.to_bits(), p.to_bits(), "{} vs {p}", ours.p);
        }
    }

    #[test]
    fn large_or_tied_samples_use_the_normal_approximation() {
        let base: Vec<f64> = (0..40).map(|i| (i / 2) as f64).collect();
        let cand: Vec<f64> = (0..40).map(|i| (i / 2) as f64 + 3.0).collect();
        let r = mann_whitney(&base, &cand).unwrap();
        // By hand: midranks give U_cand = 1022 of n·m = 1600 (mean 800);
        // 6 values occur twice and 17 four times, so Σ(t³ − t) = 6·6 +
        // 17·60 = 1056 and the tie-corrected σ = √(1600/12·(81 −
        // 1056/(80·79))) = 103.81581; with the continuity correction
        // z = (222 − 0.5)/σ = 2.1335865, and the two-sided p =
        // erfc(z/√2) = 0.0328766.
        // (statrs's normal tail agrees to 1.5e-12.)
        assert!((r.p - 0.032876645288427264).abs() < 1e-10, "{}", r.p);
        assert!((r.effect - (2.0 * 1022.0 / 1600.0 - 1.0)).abs() < 1e-15);
        // Identical groups: p = 1.
        let same = mann_whitney(&[1.0, 1.0, 1.0], &[1.0, 1.0]).unwrap();
        assert_eq!((same.p, same.effect), (1.0, 0.0));
    }

    #[test]
    fn welch_matches_a_hand_computed_case() {
        // Means 0 and 1, standard deviations 1 and 2, 10 and 20 values:
        // se² = 0.1 + 0.2, t = 1/√0.3 = 1.8257, df = 0.09/(0.01/9 + 0.04/19)
        // = 27.98; scipy.stats.t.sf(1.8257, 27.98)·2 = 0.07859.
        let r = welch((0.0, 1.0, 10), (1.0, 2.0, 20)).unwrap();
        assert!((r.p - 0.07859).abs() < 2e-5, "{}", r.p);
        assert!((r.effect - 1.0 / 2.5f64.sqrt()).abs() < 1e-12);
        assert!(welch((0.0, 0.0, 10), (1.0, 0.0, 10)).is_none());
        assert!(welch((0.0, 1.0, 1), (1.0, 1.0, 10)).is_none());
    }

    #[test]
    fn two_proportions_matches_a_hand_computed_case() {
        // 90/100 against 80/100: pooled 0.85, se = √(0.85·0.15·0.02)
        // = 0.050498, z = −1.9803, two-sided p = 0.04767.
        let r = two_proportions((90, 100), (80, 100)).unwrap();
        assert!((r.p - 0.04767).abs() < 2e-5, "{}", r.p);
        assert!(r.effect < 0.0);
        assert_eq!(two_proportions((10, 10), (20, 20)).unwrap().p, 1.0);
        assert!(two_proportions((0, 0), (1, 2)).is_none());
    }

    #[test]
    fn holm_adjusts_step_down_and_stays_monotone() {
        let adj = holm(&[0.01, 0.04, 0.03, 0.005]);
        // Sorted: 0.005·4 = 0.02, 0.01·3 = 0.03, 0.03·2 = 0.06, 0.04·1 → 0.06.
        assert_eq!(adj, vec![0.03, 0.06, 0.06, 0.02]);
        assert_eq!(holm(&[0.4, 0.2]), vec![0.4, 0.4]);
        assert_eq!(holm(&[0.9, 0.8]), vec![1.0, 1.0]);
        assert!(holm(&[]).is_empty());
    }

    /// The type-I error rate of the rank test and Welch's t under the null
    /// (both groups from one exponential law, 64 values each, like the
    /// squared errors of a quick experiment). 2000 repetitions with a
    /// fixed seed; at α = 0.05 the rejection count is Binomial(2000, 0.05)
    /// (mean 100, sd 9.7), so 60..=140 holds with probability 1 − 4e-5
    /// for a valid test. Power: a doubled scale (an estimator's squared
    /// errors doubling, its RMSE up 41%) gives P(cand > base) = 2/3, so at
    /// 64 values each z ≈ (2/3 − 1/2)/√(129/(12·64²)) = 3.25 and the rank
    /// test's power at α = 0.05 is about Φ(3.25 − 1.96) = 0.90; at least
    /// 1700 of 2000 repetitions (0.85, 7 standard errors below) must
    /// reject.
    #[test]
    fn rank_and_welch_tests_hold_their_level_and_detect_a_doubled_scale() {
        use crate::sampling::{Seeded, Uniform};
        let mut rng = Seeded::new(20261213);
        let mut exp = |scale: f64| -> Vec<f64> {
            (0..64).map(|_| -scale * (1.0 - rng.next()).ln()).collect()
        };
        let stats = |v: &[f64]| {
            let n = v.len() as f64;
            let m = v.iter().sum::<f64>() / n;
            let s = (v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (n - 1.0)).sqrt();
            (m, s, v.len() as u64)
        };
        let (mut rank, mut t, mut power) = (0, 0, 0);
        for _ in 0..2000 {
            let (a, b) = (exp(1.0), exp(1.0));
            rank += (mann_whitney(&a, &b).unwrap().p < 0.05) as u32;
            t += (welch(stats(&a), stats(&b)).unwrap().p < 0.05) as u32;
            let c = exp(2.0);
            power += (mann_whitney(&a, &c).unwrap().p < 0.05) as u32;
        }
        assert!((60..=140).contains(&rank), "rank test rejected {rank}/2000");
        assert!((60..=140).contains(&t), "Welch rejected {t}/2000");
        assert!(power >= 1700, "power {power}/2000");
    }
}
