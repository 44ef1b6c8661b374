//! The switches of the proposed changes to POV-Ray's media code that had
//! none (docs/proposals.md): P2 `method3_clamp`, P3 `method3_recompute`,
//! P6 `samples_length`, P7 `method3_per_sample`. Each test checks the
//! switch's rule on a case where the answer is known in closed form, and
//! that POV-Ray's behaviour (the switch off) differs, so the test sees the
//! rule act. All are deterministic (fixed seeds or fixed streams).
#![allow(clippy::needless_range_loop)]
mod common;

use common::{config, plan, scene};
use mediabench::sampling::{MethodConfig, Plan, ProfileId, Seeded, Uniform, Workspace};

/// A fixed stream of uniforms, repeated.
struct Fixed(Vec<f64>, usize);

impl Uniform for Fixed {
    fn next(&mut self) -> f64 {
        let u = self.0[self.1 % self.0.len()];
        self.1 += 1;
        u
    }
}

/// pov-3.8 in double precision (so closed forms compare to 1e-12), with
/// keyword settings and switch overrides.
fn pov38(sets: &[(&str, &str)], switches: &[(&str, &str)]) -> MethodConfig {
    let mut cfg = config(ProfileId::Pov38, sets).with_switch("float32", "false");
    for (k, v) in switches {
        cfg = cfg.with_switch(k, v);
    }
    cfg
}

fn positions<U: Uniform>(p: &Plan, rng: U) -> Vec<f64> {
    let mut ws = Workspace::new();
    ws.record_positions(true);
    p.estimate(rng, &mut ws);
    ws.positions().to_vec()
}

/// P2: with jitter 1.5 the end samples move up to ±0.75 of a sub-interval
/// and midpoints up to ±0.75 of theirs, so POV-Ray samples before the
/// interval's start and past its end (here the container's faces at 0 and
/// 1). Clamped, every position lies inside [0, 1]; the draws are the same.
#[test]
fn p2_clamped_method_3_samples_stay_inside_the_interval() {
    let s = scene("grad");
    let sets = [("method", "3"), ("jitter", "1.5"), ("aa_threshold", "0.01")];
    let open = plan(&s, &pov38(&sets, &[]));
    let clamped = plan(&s, &pov38(&sets, &[("method3_clamp", "true")]));
    assert_eq!(open.depth(), 1.0);
    let (mut outside_open, mut outside_clamped, mut total) = (0, 0, 0);
    for seed in 0..200 {
        let a = positions(&open, Seeded::new(seed));
        let b = positions(&clamped, Seeded::new(seed));
        total += b.len();
        outside_open += a.iter().filter(|&&x| !(0.0..=1.0).contains(&x)).count();
        outside_clamped += b.iter().filter(|&&x| !(0.0..=1.0).contains(&x)).count();
    }
    assert!(total > 2000, "{total} positions");
    assert_eq!(outside_clamped, 0, "clamped samples outside [0, 1]");
    // Without the clamp about a third of the start and end samples fall
    // outside: the rule is seen to act.
    assert!(
        outside_open > 100,
        "{outside_open} outside without the clamp"
    );
    // The same draws: clamping moves samples, it never adds a draw.
    let mut ws = Workspace::new();
    let e1 = open.estimate(Seeded::new(3), &mut ws).counters.draws;
    let e2 = clamped.estimate(Seeded::new(3), &mut ws).counters.draws;
    assert_eq!(e1, e2);
}

/// P3: one sub-interval (samples 1), aa_level 2, a threshold so low that
/// both halves descend, jitter 1 and a fixed stream that puts the
/// top-level midpoint at u = 0.9 and every other sample on its node
/// (u = 0, 1, 0.25, 0.75). The descent passes the value "at the midpoint
/// 0.5" down to both halves, so the result is
/// (C(0) + C(.25) + 2·X + C(.75) + C(1))/6. On grad's linear ramp
/// C(u) = α + βu the recomputed X = C(0.5) gives α + β/2, the exact
/// integral (which method 2 at jitter 0 also gives); POV-Ray's X = C(0.9)
/// gives α + 0.6333β.
#[test]
fn p3_recomputed_midpoint_carries_the_colour_at_the_midpoint() {
    let s = scene("grad");
    let sets = [
        ("method", "3"),
        ("samples", "1"),
        ("aa_level", "2"),
        ("aa_threshold", "1e-12"),
        ("jitter", "1"),
    ];
    // Draws: start r = 0.5, end r = 0.5, top midpoint r = 0.9, the two
    // leaf midpoints r = 0.5.
    let stream = || Fixed(vec![0.5, 0.5, 0.9, 0.5, 0.5], 0);
    let recomputed = plan(&s, &pov38(&sets, &[("method3_recompute", "true")]));
    let pov = plan(&s, &pov38(&sets, &[]));
    let exact = plan(
        &s,
        &pov38(&[("method", "2"), ("samples", "10"), ("jitter", "0")], &[]),
    )
    .estimate_once(Seeded::new(1))
    .0
    .radiance;
    let r = recomputed.estimate_once(stream()).0;
    let p = pov.estimate_once(stream()).0;
    let pos = positions(&recomputed, stream());
    // start 0, end 1, jittered midpoint 0.9, recomputed 0.5, leaves.
    assert!(pos.contains(&0.5) && pos.contains(&0.9), "{pos:?}");
    assert_eq!(r.counters.samples, 6);
    assert_eq!(p.counters.samples, 5);
    assert_eq!(r.counters.draws, p.counters.draws);
    for c in 0..3 {
        assert!(
            (r.radiance[c] - exact[c]).abs() <= 1e-12 * exact[c],
            "channel {c}: recomputed {} against exact {}",
            r.radiance[c],
            exact[c]
        );
        // POV-Ray's carries C(0.9): α + 0.6333β, with α = 0 here
        // (gradient from 0), so 0.6333/0.5 of the exact value.
        let want = exact[c] * (0.25 + 1.8 + 0.75 + 1.0) / 6.0 / 0.5;
        assert!(
            (p.radiance[c] - want).abs() <= 1e-12 * want,
            "channel {c}: {} against {want}",
            p.radiance[c]
        );
    }
}

/// P6: samples_length = L gives an interval of length ds
/// min(Min, max(1, ⌈Min·ds/L⌉)) minimum samples: on grad (depth 1) with
/// intervals 4 and samples 8, L = 0.25 keeps 8 per interval, L = 0.5
/// gives 4, L = 1 gives 2, L = 4 gives 1 (⌈0.5⌉); on spot1soft's three
/// intervals of unequal length (L = 0.5) each interval follows its own
/// length.
#[test]
fn p6_minimum_samples_scale_with_the_interval_length() {
    let s = scene("grad");
    let sets = [("method", "1"), ("intervals", "4"), ("samples", "8")];
    for (l, per) in [
        ("off", 8),
        ("0.25", 8),
        ("0.5", 4),
        ("1", 2),
        ("4", 1),
        ("1e-3", 8),
    ] {
        let p = plan(&s, &pov38(&sets, &[("samples_length", l)]));
        assert_eq!(p.intervals().len(), 4);
        let e = p.estimate_once(Seeded::new(2)).0;
        assert_eq!(e.counters.samples, 4 * per, "samples_length {l}");
        assert_eq!(p.base_samples(), 4 * per);
    }
    // Method 3 takes K = (min+1) div 2 sub-intervals from the scaled
    // count: 2K + 1 samples per interval without refinement (aa_level 1).
    let m3 = [
        ("method", "3"),
        ("intervals", "4"),
        ("samples", "8"),
        ("aa_level", "1"),
    ];
    for (l, k) in [("off", 4), ("0.5", 2), ("4", 1)] {
        let p = plan(&s, &pov38(&m3, &[("samples_length", l)]));
        let e = p.estimate_once(Seeded::new(2)).0;
        assert_eq!(
            e.counters.samples,
            4 * (2 * k + 1),
            "method 3, samples_length {l}"
        );
    }
    // Unequal intervals: each count follows its own interval's length.
    let spot = scene("spot1soft");
    let sets = [("method", "2"), ("samples", "12")];
    let l = 0.5;
    let p = plan(&spot, &pov38(&sets, &[("samples_length", "0.5")]));
    let want: u64 = p
        .intervals()
        .iter()
        .map(|iv| ((12.0 * iv.ds / l).ceil() as u64).clamp(1, 12))
        .sum();
    let lens: Vec<f64> = p.intervals().iter().map(|iv| iv.ds).collect();
    // Lengths 0.2375, 0.525, 0.2375: 6, 12 (13 capped) and 6 samples.
    assert!(lens.iter().any(|&d| d < l / 2.0), "{lens:?}");
    assert!(lens.iter().any(|&d| d > l), "{lens:?}");
    let e = p.estimate_once(Seeded::new(2)).0;
    assert_eq!(e.counters.samples, want, "{lens:?}");
    assert!(want < 12 * lens.len() as u64);
}

/// P7: on absemit (constant σ = (0.5, 1, 2), emission 0.8, depth 1, one
/// interval) with jitter 0 and aa_level 1 every sample sits on a node and
/// the per-sample rule weighs each sample's C = 0.8 by exp(−σ·u), its own
/// attenuation from the interval's start (the trapezoid of a constant σ is
/// exact). With samples 3 (K = 2) the nodes are 0, 0.5, 0.25 and 0.5, 1,
/// 0.75, so the radiance is the mean over both leaves of
/// C·(e^{−σu_a} + e^{−σu_m} + e^{−σu_b})/3. POV-Ray's sub-interval rule
/// gives C·(1 − e^{−σ/2})/(σ/2) per sub-interval instead.
#[test]
fn p7_per_sample_attenuation_weighs_each_sample_by_its_own_depth() {
    let s = scene("absemit");
    let sets = [
        ("method", "3"),
        ("samples", "3"),
        ("aa_level", "1"),
        ("jitter", "0"),
    ];
    let per = plan(&s, &pov38(&sets, &[("method3_per_sample", "true")]));
    let pov = plan(&s, &pov38(&sets, &[]));
    let e = per.estimate_once(Seeded::new(1)).0;
    let q = pov.estimate_once(Seeded::new(1)).0;
    let sigma = [0.5, 1.0, 2.0];
    let c = 0.8;
    for ch in 0..3 {
        let t = |u: f64| (-sigma[ch] * u).exp();
        let leaf1 = (t(0.0) + t(0.25) + t(0.5)) / 3.0;
        let leaf2 = (t(0.5) + t(0.75) + t(1.0)) / 3.0;
        let want = c * (leaf1 + leaf2) / 2.0;
        assert!(
            (e.radiance[ch] - want).abs() <= 1e-13 * want,
            "channel {ch}: {} against {want}",
            e.radiance[ch]
        );
        let h = sigma[ch] / 2.0;
        let sub = c * (1.0 - (-h).exp()) / h;
        let pov_want = (sub + sub * (-h).exp()) / 2.0;
        assert!(
            (q.radiance[ch] - pov_want).abs() <= 1e-13 * pov_want,
            "channel {ch}: POV-Ray {} against {pov_want}",
            q.radiance[ch]
        );
        assert!((e.radiance[ch] - q.radiance[ch]).abs() > 1e-6);
        // The transmittance is the same estimate under both rules.
        assert_eq!(e.transmittance[ch], q.transmittance[ch]);
    }
}

/// The embedded experiment `proposals` runs and its report carries the
/// section: a run on two scenes with 64 trials writes proposals.md and
/// appends it to report.md, with a verdict line for every change of
/// every group that ran there (P1, P2, P3, P7 and P9 under m3j; P4; P5;
/// P6 on grad, whose intervals 0.25 are shorter than L = 0.5).
#[test]
fn proposals_run_writes_its_report_section() {
    let out = common::scratch("proposals", "run");
    let dir = out.to_str().unwrap();
    common::mediabench_ok(
        &[
            "run",
            "proposals",
            "--trials",
            "64",
            "--scenes",
            "grad,point1",
            "--out",
            dir,
        ],
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")),
    );
    let section = std::fs::read_to_string(out.join("proposals.md")).unwrap();
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(section.starts_with("## What each proposed change buys"));
    assert!(report.contains(&section), "report.md lacks the section");
    for label in [
        "m3j-p1",
        "m3j-p2",
        "m3j-p3",
        "m3j-p7",
        "m3j-p9",
        "m3j-all",
        "m3j-corrected",
        "m2j-p4",
        "m1s-p5",
        "m2i-p6",
    ] {
        assert!(
            section.contains(&format!("- **{label}**")),
            "no verdict for {label}"
        );
    }
    // grad under P1: method 3's 1:1:1 leaves are biased on a linear ramp
    // and the shared weights are exact, far beyond any noise at 64 trials.
    let p1 = section.split("### m3j-p1").nth(1).unwrap();
    let grad = p1.lines().find(|l| l.contains("| grad |")).unwrap();
    assert!(grad.contains("better"), "{grad}");
    // Regenerating the report keeps one copy of the section.
    common::mediabench_ok(&["report", dir], std::path::Path::new("."));
    let again = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert_eq!(
        again.matches("## What each proposed change buys").count(),
        1
    );
}
