//! The overhead ratio (docs/performance.md): the time a method spends per ray against
//! the bare cost of the same density and source evaluations, uniform draws
//! and exp calls called directly in a flat loop ([`Plan::bare`]).
//!
//! Estimates and bare loops are timed in alternating blocks over the same
//! seeds, so that machine load affects both alike; the ratio is the median
//! over blocks of (estimate time)/(bare time).

use crate::sampling::{BareWork, Plan, Seeded, Workspace};
use std::time::Instant;

/// One overhead measurement.
#[derive(Clone, Debug, PartialEq)]
pub struct Overhead {
    /// Median ns per ray of the estimates.
    pub method_ns: f64,
    /// Median ns per ray of the bare work.
    pub bare_ns: f64,
    /// Median of the per-block ratios.
    pub ratio: f64,
    /// Mean view-ray samples per ray.
    pub samples: f64,
    /// Transmittance rows only: the median ns of the previous bare loop,
    /// whose lookups walk [a, b) in order instead of visiting the
    /// estimate's own positions, and the median ratio against it (shown
    /// beside the target's ratio, docs/performance.md).
    pub walk: Option<(f64, f64)>,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Measures `plan` over `blocks` blocks of `per_block` rays.
pub fn overhead(plan: &Plan, blocks: usize, per_block: usize) -> Overhead {
    let mut ws = Workspace::new();
    // The work of every seed, recorded once.
    let works: Vec<BareWork> = (0..per_block as u64)
        .map(|s| {
            plan.estimate(Seeded::new(s), &mut ws);
            plan.work_of_last(&ws)
        })
        .collect();
    let samples = works
        .iter()
        .map(|w| w.taken.iter().map(|&n| n as f64).sum::<f64>())
        .sum::<f64>()
        / per_block as f64;
    let (mut m, mut b, mut r) = (Vec::new(), Vec::new(), Vec::new());
    let mut sink = 0.0;
    for _ in 0..blocks {
        let t = Instant::now();
        for s in 0..per_block as u64 {
            sink += plan.estimate(Seeded::new(s), &mut ws).radiance[0];
        }
        let tm = t.elapsed().as_nanos() as f64 / per_block as f64;
        let t = Instant::now();
        for (s, w) in works.iter().enumerate() {
            sink += plan.bare(Seeded::new(s as u64), &mut ws, w);
        }
        let tb = t.elapsed().as_nanos() as f64 / per_block as f64;
        m.push(tm);
        b.push(tb);
        r.push(tm / tb);
    }
    std::hint::black_box(sink);
    Overhead {
        method_ns: median(m),
        bare_ns: median(b),
        ratio: median(r),
        samples,
        walk: None,
    }
}

/// A uniform stream that counts its draws.
struct Counting<'a> {
    inner: &'a mut dyn crate::sampling::Uniform,
    draws: u64,
}

impl crate::sampling::Uniform for Counting<'_> {
    #[inline(always)]
    fn next(&mut self) -> f64 {
        self.draws += 1;
        self.inner.next()
    }
}

/// What one transmittance estimate did, as the bare loop repeats it: its
/// uniform draws (counted by the stream), σ_t lookups, and the logarithms
/// and exponentials the estimator counted itself ([`TEstimate`]'s `lns`
/// and `exps`).
///
/// [`TEstimate`]: crate::transmittance::TEstimate
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TWork {
    pub draws: u64,
    pub lookups: u64,
    pub lns: u64,
    pub exps: u64,
}

/// The bare work of one transmittance estimate: `w.draws` uniforms from
/// `u`, `w.lns` logarithms, `w.exps` exponentials and `w.lookups`
/// evaluations of σ_t, in one flat loop with no estimator, budget, flight
/// walker or counter around it. Each lookup's position follows from the
/// previous one and the new draw (a free flight, or a uniform step of the
/// same mean where the estimate takes no logarithms, folded back into
/// [a, b)),
/// as a tracking estimator's do, so that the loop cannot overlap lookups
/// that the estimators must take in turn.
#[inline(never)]
pub fn bare_transmittance(
    p: &crate::transmittance::Problem,
    u: &mut dyn crate::sampling::Uniform,
    w: &TWork,
) -> f64 {
    let len = p.b - p.a;
    let step = len / (w.lookups + 1) as f64;
    let mut t = p.a;
    let mut acc = 0.0;
    let n = w.draws.max(w.lookups).max(w.lns).max(w.exps);
    for i in 0..n {
        let x = if i < w.draws { u.next() } else { 0.5 };
        let e = if i < w.lns { -(1.0 - x).ln() } else { x };
        let v = if i < w.exps { (-e).exp() } else { e };
        // A step of mean 1 in units of `step` (Exp(1), or 2ξ without a
        // logarithm), so that the lookups spread over [a, b) as the
        // estimators' do.
        t += if i < w.lns { e } else { 2.0 * x } * step;
        if t >= p.b {
            t -= len * (((t - p.a) / len).floor());
        }
        acc += if i < w.lookups { (p.sigma)(t) * v } else { v };
    }
    acc
}

/// The bare work of one transmittance estimate with its lookups at the
/// estimate's own positions `at` (recorded by [`transmittance_positions`]),
/// in the estimate's order: the same σ_t evaluations, not only as many.
/// The order matters: a σ_t's own branches (a libm cos or exp picks its
/// path by the argument's range) are predicted along a sorted walk and
/// mispredicted at the power series' independent uniform points, so a
/// walk in order made their lookups about a third cheaper than the
/// estimators' (docs/performance.md). The draws, logarithms and
/// exponentials are [`bare_transmittance`]'s.
///
/// Each lookup waits for its draw, as an estimator's lookup waits for the
/// uniform that places it (a flight's, a power-series point's, a
/// stratum's jitter): its position is `at[i] + 0·ξ_i`, the same value
/// (ξ_i is finite), computed after the draw. Without that the loop could
/// evaluate σ_t at positions known in advance while its draws were still
/// running, an overlap no estimator has. Lookups past the last draw (the
/// fixed points of POV-Ray's scheme at jitter 0, the later points of a
/// comb) wait for nothing. The trackers' positions also wait for the
/// flight's logarithm and the previous position, which this loop leaves
/// out, so their ratios stay the harsher figures.
#[inline(never)]
pub fn bare_transmittance_at(
    p: &crate::transmittance::Problem,
    u: &mut dyn crate::sampling::Uniform,
    w: &TWork,
    at: &[f64],
) -> f64 {
    let mut acc = 0.0;
    let n = w.draws.max(w.lookups).max(w.lns).max(w.exps);
    for i in 0..n {
        let x = if i < w.draws { u.next() } else { 0.5 };
        let e = if i < w.lns { -(1.0 - x).ln() } else { x };
        let v = if i < w.exps { (-e).exp() } else { e };
        acc += match at.get(i as usize) {
            Some(&t) => (p.sigma)(t + 0.0 * x) * v,
            None => v,
        };
    }
    acc
}

/// The work of `est`'s estimate on `p` from stream `seed`.
pub fn transmittance_work(
    est: &dyn crate::transmittance::Estimator,
    p: &crate::transmittance::Problem,
    seed: u64,
) -> TWork {
    let mut inner = Seeded::new(seed);
    let mut c = Counting {
        inner: &mut inner,
        draws: 0,
    };
    let e = est.estimate(p, &mut c, crate::transmittance::Budget::default());
    TWork {
        draws: c.draws,
        lookups: e.lookups,
        lns: e.lns,
        exps: e.exps,
    }
}

/// The positions of the lookups of `est`'s estimate on `p` from stream
/// `seed`, in the order it made them.
pub fn transmittance_positions(
    est: &dyn crate::transmittance::Estimator,
    p: &crate::transmittance::Problem,
    seed: u64,
) -> Vec<f64> {
    let seen = std::cell::RefCell::new(Vec::new());
    let sigma = p.sigma;
    let recording = |t: f64| {
        seen.borrow_mut().push(t);
        sigma(t)
    };
    let q = crate::transmittance::Problem {
        sigma: &recording,
        ..*p
    };
    est.estimate(
        &q,
        &mut Seeded::new(seed),
        crate::transmittance::Budget::default(),
    );
    seen.into_inner()
}

/// Measures the transmittance estimator `est` on `p` over `blocks`
/// blocks of `per_block` estimates against [`bare_transmittance_at`]
/// doing each estimate's own lookups (at its own positions), draws,
/// logarithms and exponentials (recorded once per seed), timed in
/// alternating blocks; the ratio against the walk in order
/// ([`bare_transmittance`]) is measured in the same rotation and kept in
/// `walk`. `samples` is the mean lookups per estimate.
pub fn transmittance_overhead(
    est: &dyn crate::transmittance::Estimator,
    p: &crate::transmittance::Problem,
    blocks: usize,
    per_block: usize,
) -> Overhead {
    use crate::transmittance::Budget;
    let budget = Budget::default();
    let works: Vec<TWork> = (0..per_block as u64)
        .map(|s| transmittance_work(est, p, s))
        .collect();
    let at: Vec<Vec<f64>> = (0..per_block as u64)
        .map(|s| transmittance_positions(est, p, s))
        .collect();
    let samples = works.iter().map(|w| w.lookups as f64).sum::<f64>() / per_block.max(1) as f64;
    let (mut m, mut b, mut r) = (Vec::new(), Vec::new(), Vec::new());
    let (mut bw, mut rw) = (Vec::new(), Vec::new());
    let mut sink = 0.0;
    for _ in 0..blocks {
        let t = Instant::now();
        for s in 0..per_block as u64 {
            sink += est.estimate(p, &mut Seeded::new(s), budget).value;
        }
        let tm = t.elapsed().as_nanos() as f64 / per_block as f64;
        let t = Instant::now();
        for (s, w) in works.iter().enumerate() {
            sink += bare_transmittance_at(p, &mut Seeded::new(s as u64), w, &at[s]);
        }
        let tb = t.elapsed().as_nanos() as f64 / per_block as f64;
        let t = Instant::now();
        for (s, w) in works.iter().enumerate() {
            sink += bare_transmittance(p, &mut Seeded::new(s as u64), w);
        }
        let tw = t.elapsed().as_nanos() as f64 / per_block as f64;
        m.push(tm);
        b.push(tb);
        r.push(tm / tb);
        bw.push(tw);
        rw.push(tm / tw);
    }
    std::hint::black_box(sink);
    Overhead {
        method_ns: median(m),
        bare_ns: median(b),
        ratio: median(r),
        samples,
        walk: Some((median(bw), median(rw))),
    }
}
