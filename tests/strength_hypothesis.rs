//! compare's hypothesis tests at their edges: the guards that return
//! `None` or p = 1, p-values capped at 1, the effect sizes' signs and
//! values. Written for the sampled mutation score (docs/testing.md): each
//! case pins a value that a changed comparison or constant moves.

use mediabench::compare::hypothesis::{
    exact_upper_tail, holm, mann_whitney, two_proportions, welch,
};
use statrs::distribution::{ContinuousCDF, StudentsT};

#[test]
fn mann_whitney_refuses_empty_groups_and_nan() {
    assert!(mann_whitney(&[], &[1.0]).is_none());
    assert!(mann_whitney(&[1.0], &[]).is_none());
    assert!(mann_whitney(&[1.0, f64::NAN], &[2.0]).is_none());
    assert!(mann_whitney(&[1.0], &[2.0, f64::NAN]).is_none());
    // Infinite values are ordered, not refused.
    assert!(mann_whitney(&[1.0, 2.0], &[3.0, f64::INFINITY]).is_some());
}

#[test]
fn mann_whitney_exact_p_is_capped_at_one_and_its_effect_is_signed() {
    // U_cand = 2 of 4: P(U ≥ 2) = 4/6 for 2 against 2, doubled 4/3 → 1.
    let r = mann_whitney(&[1.0, 4.0], &[2.0, 3.0]).unwrap();
    assert_eq!(r.p, 1.0);
    assert_eq!(r.effect, 0.0);
    // Every candidate above every base: U_cand = 9 of 9, p = 2/C(6,3).
    let up = mann_whitney(&[1.0, 2.0, 3.0], &[4.0, 5.0, 6.0]).unwrap();
    assert_eq!(up.p, 2.0 / 20.0);
    assert_eq!(up.effect, 1.0);
    // The reverse: the same p, the opposite effect.
    let down = mann_whitney(&[4.0, 5.0, 6.0], &[1.0, 2.0, 3.0]).unwrap();
    assert_eq!(down.p, 2.0 / 20.0);
    assert_eq!(down.effect, -1.0);
    // U_cand = 8 of 9 (one pair reversed): P(U ≥ 8) = 2/20, p = 0.2.
    let near = mann_whitney(&[1.0, 2.0, 4.5], &[4.0, 5.0, 6.0]).unwrap();
    assert!((near.p - 0.2).abs() < 1e-15, "{}", near.p);
    assert!((near.effect - (2.0 * 8.0 / 9.0 - 1.0)).abs() < 1e-15);
}

#[test]
fn mann_whitney_exact_p_only_up_to_exact_max() {
    // 26 against 26 without ties: the normal approximation, whose p for
    // complete separation is far above the exact 2/C(52,26).
    let base: Vec<f64> = (0..26).map(f64::from).collect();
    let cand: Vec<f64> = (26..52).map(f64::from).collect();
    let r = mann_whitney(&base, &cand).unwrap();
    assert!(r.p > 1e-12 && r.p < 1e-6, "{}", r.p);
    // 25 against 25: exact, 2/C(50,25) = 1.5777e-14.
    let r = mann_whitney(&base[..25], &cand[..25]).unwrap();
    assert!((r.p - 2.0 / 126_410_606_437_752.0).abs() < 1e-28, "{}", r.p);
    // One group at 25, the other at 26: approximation again.
    let r = mann_whitney(&base[..25], &cand).unwrap();
    assert!(r.p > 1e-12, "{}", r.p);
    let r = mann_whitney(&base, &cand[..25]).unwrap();
    assert!(r.p > 1e-12, "{}", r.p);
}

#[test]
fn exact_tail_edges() {
    assert_eq!(exact_upper_tail(2, 2, 4), 1.0 / 6.0);
    assert_eq!(exact_upper_tail(2, 2, 5), 0.0);
    assert_eq!(exact_upper_tail(2, 2, 0), 1.0);
    assert_eq!(exact_upper_tail(3, 1, 2), 0.5);
}

#[test]
fn welch_guards_and_effect() {
    assert!(welch((0.0, 1.0, 10), (1.0, 1.0, 1)).is_none());
    assert!(welch((f64::NAN, 1.0, 10), (1.0, 1.0, 10)).is_none());
    assert!(welch((0.0, f64::INFINITY, 10), (1.0, 1.0, 10)).is_none());
    assert!(welch((0.0, 1.0, 10), (f64::NAN, 1.0, 10)).is_none());
    assert!(welch((0.0, 1.0, 10), (1.0, f64::NAN, 10)).is_none());
    // One standard deviation 0 is enough to test.
    let r = welch((0.0, 0.0, 10), (1.0, 1.0, 10)).unwrap();
    // se² = 0 + 1/10, t = 1/√0.1 on df = 0.01/(0.01/9) = 9.
    let t9 = StudentsT::new(0.0, 1.0, 9.0).unwrap();
    let want = 2.0 * t9.cdf(-1.0 / 0.1f64.sqrt());
    assert!((r.p - want).abs() < 1e-12, "{} against {want}", r.p);
    assert!(r.p > 0.01 && r.p < 0.02);
    assert!((r.effect - 2f64.sqrt()).abs() < 1e-12);
    // Equal means: p = 1, effect 0; a lower candidate has a negative effect.
    let r = welch((1.0, 1.0, 5), (1.0, 2.0, 7)).unwrap();
    assert!((r.p - 1.0).abs() < 1e-12, "{}", r.p);
    assert_eq!(r.effect, 0.0);
    let r = welch((1.0, 1.0, 5), (0.0, 1.0, 5)).unwrap();
    assert!((r.effect + 1.0).abs() < 1e-15);
    assert!(r.p > 0.1 && r.p < 0.2, "{}", r.p);
}

#[test]
fn two_proportions_edges_and_effect() {
    // Cohen's h of 0.8 against 0.9.
    let r = two_proportions((90, 100), (80, 100)).unwrap();
    let h = 2.0 * 0.8f64.sqrt().asin() - 2.0 * 0.9f64.sqrt().asin();
    assert!((r.effect - h).abs() < 1e-15);
    // The same counts the other way: same p, opposite effect.
    let s = two_proportions((80, 100), (90, 100)).unwrap();
    assert!((s.p - r.p).abs() < 1e-15);
    assert!((s.effect + h).abs() < 1e-15);
    // None covered in either group: p = 1, effect 0.
    let z = two_proportions((0, 5), (0, 7)).unwrap();
    assert_eq!((z.p, z.effect), (1.0, 0.0));
    assert!(two_proportions((1, 2), (0, 0)).is_none());
    // Equal proportions, not degenerate: z = 0, p = 1.
    let e = two_proportions((5, 10), (10, 20)).unwrap();
    assert!((e.p - 1.0).abs() < 1e-15, "{}", e.p);
    // A large difference: 100/100 against 50/100, pooled 0.75,
    // z = 0.5/√(0.75·0.25·0.02) = 8.165, p = erfc(z/√2) = 3.2153e-16.
    let big = two_proportions((100, 100), (50, 100)).unwrap();
    assert!(
        (big.p / 3.215_262_727_387_143e-16 - 1.0).abs() < 1e-6,
        "{}",
        big.p
    );
}

#[test]
fn holm_ties_and_one_test() {
    assert_eq!(holm(&[0.3]), vec![0.3]);
    assert_eq!(holm(&[0.01, 0.01, 0.5]), vec![0.03, 0.03, 0.5]);
    // Monotone in the sorted order even when a later raw p times its
    // factor is smaller.
    assert_eq!(holm(&[0.02, 0.021]), vec![0.04, 0.04]);
}
