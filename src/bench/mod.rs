//! The overhead ratio (docs/performance.md): the time a method spends per ray against
//! the bare cost of the same density and source evaluations, uniform draws
//! and exp calls called directly in a flat loop ([`Plan::bare`]).
//!
//! Estimates and bare loops are timed in alternating blocks over the same
//! seeds, so that machine load affects both alike; the ratio is the median
//! over blocks of (estimate time)/(bare time).
//!
//! The transmittance estimators ([`transmittance_overheads`]) are measured
//! all in one rotation: every round times every (cell, estimator) pair in
//! turn, estimate and bare loop in the order E F B W W B F E (F the
//! estimator's flat loop, [`flat`], where it has one; each kind
//! counted by the faster of its two blocks), so that each pair's rounds
//! are spread over the whole run and see the same mix of machine load as
//! every other pair's, and neither kind always runs first.

pub mod flat;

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
/// estimate's own positions `at` (recorded by [`record`]), in the
/// estimate's order: the same σ_t evaluations, not only as many.
/// The order matters: a σ_t's own branches (a libm cos or exp picks its
/// path by the argument's range) are predicted along a sorted walk and
/// mispredicted at the power series' independent uniform points, so a
/// walk in order made their lookups about a third cheaper than the
/// estimators' (docs/performance.md). The draws, logarithms and
/// exponentials are [`bare_transmittance`]'s.
///
/// Each lookup waits for what places it in the estimator, so that the
/// loop overlaps no more and no less than the estimator can. With
/// `flights` (the trackers, [`Entry::flights`]) lookup i waits for the
/// logarithm of iteration i and the previous position, as a tentative
/// collision t_i = t_{i−1} + E_i/μ̄ waits for its flight and the one
/// before: its position is `at[i] + 0·(E_i + t_{i−1})`. Otherwise it
/// waits for its draw (a power-series point's, a stratum's jitter):
/// `at[i] + 0·ξ_i`. Both are the recorded value (the added term is 0),
/// computed after what it waits for. Without that the loop could evaluate
/// σ_t at positions known in advance while the draws and logarithms that
/// place them were still running, an overlap no estimator has. Lookups
/// past the last draw (the fixed points of POV-Ray's scheme at jitter 0,
/// the later points of a comb) wait for nothing.
///
/// [`Entry::flights`]: crate::transmittance::Entry::flights
#[inline(never)]
pub fn bare_transmittance_at(
    p: &crate::transmittance::Problem,
    u: &mut dyn crate::sampling::Uniform,
    w: &TWork,
    at: &[f64],
    flights: bool,
) -> f64 {
    let mut acc = 0.0;
    let mut prev = 0.0;
    let n = w.draws.max(w.lookups).max(w.lns).max(w.exps);
    for i in 0..n {
        let x = if i < w.draws { u.next() } else { 0.5 };
        let e = if i < w.lns { -(1.0 - x).ln() } else { x };
        let v = if i < w.exps { (-e).exp() } else { e };
        acc += match at.get(i as usize) {
            Some(&t) => {
                // What the position waits for: its flight's logarithm and
                // the previous position, or its draw.
                let after = if flights { e + prev } else { x };
                let t = t + 0.0 * after;
                prev = t;
                (p.sigma)(t) * v
            }
            None => v,
        };
    }
    acc
}

/// The work and the lookup positions of `n` successive estimates of `est`
/// on `p`, all drawing from one stream seeded with `seed` (as the
/// canonical study's estimates of a cell do): estimate k's draws, lookups,
/// logarithms and exponentials, and the points at which it evaluated σ_t,
/// in its order. A bare loop that takes `works[k].draws` uniforms for
/// estimate k stays in step with the stream.
pub fn record(
    est: &dyn crate::transmittance::Estimator,
    p: &crate::transmittance::Problem,
    seed: u64,
    n: usize,
) -> (Vec<TWork>, Vec<Vec<f64>>) {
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
    let mut inner = Seeded::new(seed);
    let mut works = Vec::with_capacity(n);
    let mut at = Vec::with_capacity(n);
    for _ in 0..n {
        let mut c = Counting {
            inner: &mut inner,
            draws: 0,
        };
        let e = est.estimate(&q, &mut c, crate::transmittance::Budget::default());
        works.push(TWork {
            draws: c.draws,
            lookups: e.lookups,
            lns: e.lns,
            exps: e.exps,
        });
        at.push(std::mem::take(&mut *seen.borrow_mut()));
    }
    (works, at)
}

/// The stream seed of the benchmark's blocks.
pub const BENCH_SEED: u64 = 1;

/// One (estimator, problem) pair to measure.
#[derive(Clone, Copy)]
pub struct Case<'a> {
    pub est: &'a dyn crate::transmittance::Estimator,
    pub problem: &'a crate::transmittance::Problem<'a>,
    /// The registry row's `flights` ([`bare_transmittance_at`]).
    pub flights: bool,
    /// The estimator's flat loop ([`flat`]), when it has one and it
    /// applies to the problem.
    pub flat: Option<flat::FlatFn>,
}

/// One transmittance overhead measurement ([`transmittance_overheads`]).
#[derive(Clone, Debug, PartialEq)]
pub struct TOverhead {
    /// Mean lookups per estimate.
    pub lookups: f64,
    /// Median ns per estimate of the estimates.
    pub est_ns: f64,
    /// Median ns per estimate of [`bare_transmittance_at`].
    pub bare_ns: f64,
    /// Median over rounds of (estimate time)/(bare time): the target's
    /// basis.
    pub ratio: f64,
    /// The first and third quartiles of the per-round ratios: how far the
    /// machine moved the figure during the run.
    pub quartiles: (f64, f64),
    /// Median ns per estimate of the walk in order ([`bare_transmittance`]),
    /// and the median ratio against it.
    pub walk_ns: f64,
    pub walk_ratio: f64,
    /// With a flat loop ([`flat`]): its median ns per estimate, the median
    /// ratio of the estimate to it (the harness's share) and of it to the
    /// bare loop (what the estimator computes besides the bare work).
    /// The two multiply to about `ratio`.
    pub flat: Option<FlatSplit>,
}

/// An overhead ratio split at the flat loop ([`TOverhead::flat`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlatSplit {
    pub flat_ns: f64,
    /// Median over rounds of (estimate time)/(flat time).
    pub harness: f64,
    /// Median over rounds of (flat time)/(bare time).
    pub arithmetic: f64,
}

fn quantile(mut v: Vec<f64>, q: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    let x = q * (v.len() - 1) as f64;
    let (i, f) = (x as usize, x.fract());
    if i + 1 < v.len() {
        v[i] + f * (v[i + 1] - v[i])
    } else {
        v[i]
    }
}

/// Measures each (estimator, problem) pair of `cases` over `rounds`
/// rounds. Each estimate block is `per_block` successive estimates from
/// one stream ([`BENCH_SEED`]); its bare blocks repeat each estimate's
/// recorded work ([`record`]) from the same stream, at the estimate's own
/// positions ([`bare_transmittance_at`], the target's basis) and as the
/// walk in order ([`bare_transmittance`]), and, where the case has one,
/// its flat loop ([`flat`]) from the same stream. A round visits every
/// pair in turn (in reverse order on odd rounds) and times, per pair, the
/// blocks E F B W W B F E (F only with a flat loop); the round's ratio is
/// min(E, E)/min(B, B) (a block during
/// which the process was descheduled is slower, never faster), and the
/// figures are medians over rounds. Spreading each pair's rounds over the whole run
/// gives every pair the same mix of machine load, instead of the few
/// milliseconds in which one pair's blocks would otherwise all fall.
pub fn transmittance_overheads(cases: &[Case], rounds: usize, per_block: usize) -> Vec<TOverhead> {
    use crate::transmittance::Budget;
    let budget = Budget::default();
    let recorded: Vec<(Vec<TWork>, Vec<Vec<f64>>)> = cases
        .iter()
        .map(|c| record(c.est, c.problem, BENCH_SEED, per_block))
        .collect();
    let n = per_block.max(1) as f64;
    let k = cases.len();
    // Per pair and round: the E, B and W times (ns per estimate, each the
    // lesser of the round's two blocks, so that a block the scheduler
    // interrupted does not count unless both were).
    let mut times = vec![Vec::with_capacity(rounds); k];
    let mut sink = 0.0;
    for round in 0..rounds {
        for j in 0..k {
            let c = if round % 2 == 0 { j } else { k - 1 - j };
            let (est, p, flights) = (cases[c].est, cases[c].problem, cases[c].flights);
            let (works, at) = &recorded[c];
            let time_e = |sink: &mut f64| {
                let mut u = Seeded::new(BENCH_SEED);
                let t = Instant::now();
                for _ in 0..per_block {
                    *sink += est.estimate(p, &mut u, budget).value;
                }
                t.elapsed().as_nanos() as f64 / n
            };
            let time_b = |sink: &mut f64| {
                let mut u = Seeded::new(BENCH_SEED);
                let t = Instant::now();
                for (w, a) in works.iter().zip(at) {
                    *sink += bare_transmittance_at(p, &mut u, w, a, flights);
                }
                t.elapsed().as_nanos() as f64 / n
            };
            let time_w = |sink: &mut f64| {
                let mut u = Seeded::new(BENCH_SEED);
                let t = Instant::now();
                for w in works {
                    *sink += bare_transmittance(p, &mut u, w);
                }
                t.elapsed().as_nanos() as f64 / n
            };
            let flat = cases[c].flat;
            let time_f = |sink: &mut f64| {
                flat.map(|f| {
                    let mut u = Seeded::new(BENCH_SEED);
                    let t = Instant::now();
                    for _ in 0..per_block {
                        *sink += f(p, &mut u);
                    }
                    t.elapsed().as_nanos() as f64 / n
                })
            };
            let e1 = time_e(&mut sink);
            let f1 = time_f(&mut sink);
            let b1 = time_b(&mut sink);
            let w1 = time_w(&mut sink);
            let w2 = time_w(&mut sink);
            let b2 = time_b(&mut sink);
            let f2 = time_f(&mut sink);
            let e2 = time_e(&mut sink);
            let f = f1.zip(f2).map(|(x, y)| x.min(y));
            times[c].push((e1.min(e2), b1.min(b2), w1.min(w2), f));
        }
    }
    std::hint::black_box(sink);
    times
        .iter()
        .zip(&recorded)
        .map(|(t, (works, _))| {
            let ratios: Vec<f64> = t.iter().map(|&(e, b, _, _)| e / b).collect();
            let flat = t.iter().map(|x| x.3).collect::<Option<Vec<f64>>>();
            let flat = flat.filter(|v| !v.is_empty()).map(|f| FlatSplit {
                flat_ns: median(f.clone()),
                harness: median(t.iter().zip(&f).map(|(x, f)| x.0 / f).collect()),
                arithmetic: median(t.iter().zip(&f).map(|(x, f)| f / x.1).collect()),
            });
            TOverhead {
                lookups: works.iter().map(|w| w.lookups as f64).sum::<f64>() / n,
                est_ns: median(t.iter().map(|x| x.0).collect()),
                bare_ns: median(t.iter().map(|x| x.1).collect()),
                ratio: median(ratios.clone()),
                quartiles: (quantile(ratios.clone(), 0.25), quantile(ratios, 0.75)),
                walk_ns: median(t.iter().map(|x| x.2).collect()),
                walk_ratio: median(t.iter().map(|&(e, _, w, _)| e / w).collect()),
                flat,
            }
        })
        .collect()
}
