//! The metrics of one cell present on both sides: the value on each side,
//! the relative change, the test and its raw p-value, the effect size and
//! which way is worse. Verdicts come later ([`super::verdict`]), once every
//! p-value of the family is known.
//!
//! | metric | value | test |
//! |---|---|---|
//! | `rmse` | √(mean over trials of the pooled relative squared error) | Mann–Whitney U on the per-trial pooled squared errors |
//! | `bias` | mean over channels of \|bias/truth\| | Welch's t per channel, Bonferroni over distinct channels |
//! | `samples` | mean view-ray samples per ray | Mann–Whitney U on per-trial samples |
//! | `nonfinite` | share of non-finite trials | two proportions |
//! | `time` | median over batches of the time per ray in reference units (ns per ray in older files) | the between-run noise model ([`runnoise`]) on the batches (≥ 10 per side) |
//! | `cost:M` | the timing stream's samples, density or light evaluations per ray | exact |
//! | `coverage:M` | covered/events of measure M, per channel | two proportions |
//!
//! A metric whose data have zero variance on both sides (methods 2 and 3
//! without jitter) is compared exactly instead: p = 0 when the values
//! differ, 1 when they are equal.

use super::hypothesis::{mann_whitney, two_proportions, welch, TestResult};
use super::load::CellData;
use super::runnoise;
use super::{Direction, Row, Test, Verdict};

/// The fewest timing batches per side for a time comparison.
pub const MIN_BATCHES: usize = 10;

const CH: [&str; 3] = ["r", "g", "b"];

/// (cand − base)/|base|; 0 when both are 0; ±∞ from a zero base.
pub fn relative_change(base: f64, cand: f64) -> f64 {
    if base == cand {
        0.0
    } else if base == 0.0 {
        f64::INFINITY.copysign(cand)
    } else {
        (cand - base) / base.abs()
    }
}

/// The direction for a metric where larger is worse.
fn larger_is_worse(base: f64, cand: f64) -> Direction {
    if cand > base {
        Direction::Worse
    } else if cand < base {
        Direction::Better
    } else {
        Direction::Neutral
    }
}

/// A row before verdicts.
fn row(cell: &str, metric: &str) -> Row {
    Row {
        cell: cell.to_string(),
        metric: metric.to_string(),
        channel: String::new(),
        base: None,
        cand: None,
        change: None,
        p_value: None,
        p_adjusted: None,
        verdict: Verdict::Unchanged,
        test: Test::None,
        effect: None,
        direction: None,
        n_base: None,
        n_cand: None,
        note: String::new(),
    }
}

/// Fills a row's values, change and direction (larger is worse).
fn values(r: &mut Row, base: f64, cand: f64) {
    r.base = Some(base);
    r.cand = Some(cand);
    r.change = Some(relative_change(base, cand));
    r.direction = Some(larger_is_worse(base, cand));
}

fn tested(r: &mut Row, test: Test, res: Option<TestResult>) {
    match res {
        Some(t) => {
            r.test = test;
            r.p_value = Some(t.p);
            r.effect = Some(t.effect);
        }
        None => r.note = "too few values to test".into(),
    }
}

fn exact(r: &mut Row, equal: bool) {
    r.test = Test::Exact;
    r.p_value = Some(if equal { 1.0 } else { 0.0 });
    r.note = "zero variance on both sides: compared exactly".into();
}

fn constant<T: PartialEq>(v: &[T]) -> bool {
    v.windows(2).all(|w| w[0] == w[1])
}

fn mean(v: impl Iterator<Item = f64>) -> f64 {
    let (mut s, mut n) = (0.0, 0.0);
    for x in v {
        s += x;
        n += 1.0;
    }
    s / n
}

/// The rows of every metric of a cell that ran on both sides.
pub fn cell_rows(
    b: &CellData,
    c: &CellData,
    time: Option<Option<runnoise::Drift>>,
    coverage: bool,
) -> Vec<Row> {
    let mut rows = vec![rmse(b, c), bias(b, c), samples(b, c)];
    if b.nonfinite > 0 || c.nonfinite > 0 {
        rows.push(nonfinite(b, c));
    }
    if let Some(drift) = time {
        rows.push(timing(b, c, drift));
    }
    rows.extend(cost_rows(b, c));
    if coverage {
        rows.extend(coverage_rows(b, c));
    }
    rows
}

/// Relative RMSE, tested on the per-trial pooled squared errors.
fn rmse(b: &CellData, c: &CellData) -> Row {
    let mut r = row(&b.id, "rmse");
    let (eb, ec) = (&b.pooled_sq_err, &c.pooled_sq_err);
    r.n_base = Some(eb.len() as u64);
    r.n_cand = Some(ec.len() as u64);
    if eb.is_empty() || ec.is_empty() {
        r.note = "no finite trials on one side".into();
        return r;
    }
    if b.relative != c.relative {
        r.note = "relative on one side, absolute on the other (a truth is 0)".into();
        return r;
    }
    let vb = mean(eb.iter().copied()).sqrt();
    let vc = mean(ec.iter().copied()).sqrt();
    values(&mut r, vb, vc);
    if eb.len() < 2 || ec.len() < 2 {
        // One trial has no variance to speak of, zero or not.
        r.note = "too few values to test".into();
    } else if constant(eb) && constant(ec) {
        exact(&mut r, vb == vc);
    } else {
        tested(&mut r, Test::MannWhitney, mann_whitney(eb, ec));
    }
    if !b.relative {
        r.note = join(&r.note, "absolute: every truth channel is 0");
    }
    r
}

fn join(a: &str, b: &str) -> String {
    if a.is_empty() {
        b.to_string()
    } else {
        format!("{a}; {b}")
    }
}

/// Mean over channels of |bias|/|truth| (of |bias| when every truth
/// channel is 0).
fn pooled_bias(d: &CellData) -> Option<f64> {
    let mut rel = Vec::new();
    let mut abs = Vec::new();
    for ch in 0..3 {
        let bias = d.bias[ch]?;
        let t = d.truth[ch]?;
        abs.push(bias.abs());
        if t != 0.0 {
            rel.push(bias.abs() / t.abs());
        }
    }
    Some(if rel.is_empty() {
        mean(abs.into_iter())
    } else {
        mean(rel.into_iter())
    })
}

/// Bias: Welch's t per channel on (mean, std, finite trials) from
/// summary.csv; the cell's p is the smallest channel p times the number of
/// distinct channels tested (grey scenes have one), capped at 1.
fn bias(b: &CellData, c: &CellData) -> Row {
    let mut r = row(&b.id, "bias");
    let (nb, nc) = (b.trials - b.nonfinite, c.trials - c.nonfinite);
    r.n_base = Some(nb);
    r.n_cand = Some(nc);
    let (Some(vb), Some(vc)) = (pooled_bias(b), pooled_bias(c)) else {
        r.note = "no bias on one side".into();
        return r;
    };
    values(&mut r, vb, vc);
    // Channels with the same figures on both sides are one test.
    let mut seen: Vec<[u64; 6]> = Vec::new();
    let mut welch_p: Vec<(f64, TestResult, usize)> = Vec::new();
    let mut exact_diff: Option<usize> = None;
    let mut exact_equal = 0;
    for ch in 0..3 {
        let figures = [
            b.truth[ch],
            b.bias[ch],
            b.std[ch],
            c.truth[ch],
            c.bias[ch],
            c.std[ch],
        ];
        let key = figures.map(|x| x.map_or(u64::MAX, f64::to_bits));
        if seen.contains(&key) {
            continue;
        }
        seen.push(key);
        let (Some(bb), Some(bc)) = (b.bias[ch], c.bias[ch]) else {
            continue;
        };
        let (sb, sc) = (b.std[ch].unwrap_or(f64::NAN), c.std[ch].unwrap_or(f64::NAN));
        if sb == 0.0 && sc == 0.0 {
            if bb == bc {
                exact_equal += 1;
            } else if exact_diff.is_none() {
                exact_diff = Some(ch);
            }
            continue;
        }
        if let Some(t) = welch((bb, sb, nb), (bc, sc, nc)) {
            welch_p.push((t.p, t, ch));
        }
    }
    if let Some(ch) = exact_diff {
        exact(&mut r, false);
        r.channel = CH[ch].into();
    } else if welch_p.is_empty() {
        if exact_equal > 0 {
            exact(&mut r, true);
        } else {
            r.note = "too few values to test".into();
        }
    } else {
        let k = welch_p.len() as f64;
        let (p, t, ch) = welch_p
            .into_iter()
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .expect("non-empty");
        r.test = Test::Welch;
        r.p_value = Some((p * k).min(1.0));
        r.effect = Some(t.effect);
        r.channel = CH[ch].into();
    }
    r
}

/// Mean view-ray samples per ray, tested on the per-trial counts.
fn samples(b: &CellData, c: &CellData) -> Row {
    let mut r = row(&b.id, "samples");
    if !b.engine.is_empty() || !c.engine.is_empty() {
        r.note = "skipped: an engine cell (POV-Ray reports one media-sample total per image, summary.csv's draws_per_pixel)".into();
        return r;
    }
    r.n_base = Some(b.samples.len() as u64);
    r.n_cand = Some(c.samples.len() as u64);
    if b.samples.is_empty() || c.samples.is_empty() {
        r.note = "no trials on one side".into();
        return r;
    }
    let fb: Vec<f64> = b.samples.iter().map(|&x| x as f64).collect();
    let fc: Vec<f64> = c.samples.iter().map(|&x| x as f64).collect();
    let (vb, vc) = (mean(fb.iter().copied()), mean(fc.iter().copied()));
    values(&mut r, vb, vc);
    if b.samples.len() < 2 || c.samples.len() < 2 {
        r.note = "too few values to test".into();
    } else if constant(&b.samples) && constant(&c.samples) {
        exact(&mut r, vb == vc);
    } else {
        tested(&mut r, Test::MannWhitney, mann_whitney(&fb, &fc));
    }
    r
}

/// Share of non-finite trials (only when some side has them).
fn nonfinite(b: &CellData, c: &CellData) -> Row {
    let mut r = row(&b.id, "nonfinite");
    r.n_base = Some(b.trials);
    r.n_cand = Some(c.trials);
    let share = |d: &CellData| d.nonfinite as f64 / d.trials.max(1) as f64;
    values(&mut r, share(b), share(c));
    tested(
        &mut r,
        Test::TwoProportion,
        two_proportions((b.nonfinite, b.trials), (c.nonfinite, c.trials)),
    );
    r
}

pub fn median(v: &[f64]) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let n = s.len();
    if n % 2 == 1 {
        s[n / 2]
    } else {
        0.5 * (s[n / 2 - 1] + s[n / 2])
    }
}

/// The batches a cell's time is compared on: in units of the reference
/// workload timed within each batch when both sides have them (a change
/// of the machine's speed cancels), else in ns; with a note. `Err` holds
/// the note of a row that cannot be compared.
pub fn time_batches<'a>(
    b: &'a CellData,
    c: &'a CellData,
) -> Result<(&'a [f64], &'a [f64], String), String> {
    let mut note = String::new();
    let (tb, tc) = match (&b.batch_ref, &c.batch_ref) {
        (Some(x), Some(y)) if !x.is_empty() && !y.is_empty() => {
            if let (Some(nb), Some(nc)) = (&b.batch_ns, &c.batch_ns) {
                note = format!(
                    "reference units per ray; median CPU ns per ray {:.0} against {:.0}",
                    median(nb),
                    median(nc)
                );
            }
            (x, y)
        }
        _ => match (&b.batch_ns, &c.batch_ns) {
            (Some(x), Some(y)) => (x, y),
            _ => return Err("no timing row on one side".into()),
        },
    };
    Ok((tb, tc, note))
}

/// The two sides of a cell's time as the between-run model tests them,
/// when both have at least [`MIN_BATCHES`] positive batches.
pub fn time_sides(b: &CellData, c: &CellData) -> Option<(runnoise::Side, runnoise::Side)> {
    let (tb, tc, _) = time_batches(b, c).ok()?;
    if tb.len() < MIN_BATCHES || tc.len() < MIN_BATCHES {
        return None;
    }
    Some((runnoise::side(tb)?, runnoise::side(tc)?))
}

/// Time per ray: the median over the timing batches on each side, tested
/// under the between-run noise model ([`runnoise`]) with the run's shift
/// `drift` estimated over every tested cell of the comparison.
fn timing(b: &CellData, c: &CellData, drift: Option<runnoise::Drift>) -> Row {
    let mut r = row(&b.id, "time");
    if !b.engine.is_empty() || !c.engine.is_empty() {
        if let (Some(x), Some(y)) = (b.engine_ns, c.engine_ns) {
            values(&mut r, x, y);
        }
        r.note = "not tested: an engine cell's time per ray is one estimate per run from two timing renders (timing.csv's engine_ns_per_ray), with no batches to test".into();
        return r;
    }
    let (tb, tc) = match time_batches(b, c) {
        Ok((tb, tc, note)) => {
            r.note = note;
            (tb, tc)
        }
        Err(note) => {
            r.note = note;
            return r;
        }
    };
    r.n_base = Some(tb.len() as u64);
    r.n_cand = Some(tc.len() as u64);
    if tb.is_empty() || tc.is_empty() {
        r.note = "no timing batches on one side".into();
        return r;
    }
    values(&mut r, median(tb), median(tc));
    if tb.len() < MIN_BATCHES || tc.len() < MIN_BATCHES {
        r.note = join(
            &r.note,
            &format!("fewer than {MIN_BATCHES} timing batches: not tested"),
        );
        return r;
    }
    let Some((sb, sc)) = time_sides(b, c) else {
        r.note = join(&r.note, "a batch time is not positive: not tested");
        return r;
    };
    let o = runnoise::test(sb, sc, drift);
    r.test = Test::RunNoise;
    r.p_value = Some(o.result.p);
    r.effect = Some(o.result.effect);
    let model = match (drift, o.z_run) {
        (Some(g), None) if g.cells == 0 => format!("one run: z {:.2}", o.z_cell),
        (Some(g), Some(zr)) => format!(
            "run shift ×{:.3} over {} cells (z {zr:.2}); the cell against its run z {:.2}",
            g.shift.exp(),
            g.cells,
            o.z_cell
        ),
        _ => format!("z {:.2} against the whole between-run noise", o.z_cell),
    };
    r.note = join(&r.note, &model);
    r
}

/// The deterministic cost of the timing stream, per ray: samples,
/// density and light evaluations, compared exactly (the counts repeat
/// exactly in every run of the same code, whatever the seed or machine
/// load). Light evaluations only where some side has any.
fn cost_rows(b: &CellData, c: &CellData) -> Vec<Row> {
    let (Some(cb), Some(cc)) = (b.cost, c.cost) else {
        return Vec::new();
    };
    if cb.rays == 0 || cc.rays == 0 {
        return Vec::new();
    }
    let mut rows = Vec::new();
    for (name, xb, xc) in [
        ("cost:samples", cb.samples, cc.samples),
        ("cost:density_evals", cb.density_evals, cc.density_evals),
        ("cost:light_evals", cb.light_evals, cc.light_evals),
    ] {
        if name == "cost:light_evals" && xb == 0 && xc == 0 {
            continue;
        }
        let mut r = row(&b.id, name);
        r.n_base = Some(cb.rays);
        r.n_cand = Some(cc.rays);
        let (vb, vc) = (xb as f64 / cb.rays as f64, xc as f64 / cc.rays as f64);
        values(&mut r, vb, vc);
        r.test = Test::Exact;
        r.p_value = Some(if cb.rays == cc.rays && xb == xc {
            1.0
        } else {
            0.0
        });
        r.note = "the timing stream's exact work per ray".into();
        rows.push(r);
    }
    rows
}

/// How far a coverage rate falls below its nominal value.
fn shortfall(rate: f64, nominal: f64) -> f64 {
    (nominal - rate).max(0.0)
}

/// Coverage per (measure, channel): two proportions; worse means further
/// below the nominal coverage.
fn coverage_rows(b: &CellData, c: &CellData) -> Vec<Row> {
    let mut rows = Vec::new();
    for cb in &b.coverage {
        let mut r = row(&b.id, &format!("coverage:{}", cb.measure));
        r.channel = cb.channel.clone();
        r.n_base = Some(cb.events);
        let rate = |x: u64, n: u64| {
            if n == 0 {
                f64::NAN
            } else {
                x as f64 / n as f64
            }
        };
        let vb = rate(cb.covered, cb.events);
        r.base = Some(vb).filter(|x| x.is_finite());
        match c
            .coverage
            .iter()
            .find(|x| x.measure == cb.measure && x.channel == cb.channel)
        {
            None => {
                r.verdict = Verdict::OnlyBase;
                r.note = "no such coverage row in the candidate".into();
            }
            Some(cc) => {
                r.n_cand = Some(cc.events);
                let vc = rate(cc.covered, cc.events);
                if cb.events == 0 || cc.events == 0 {
                    r.cand = Some(vc).filter(|x| x.is_finite());
                    r.note = "no events on one side".into();
                } else if let (Some(nb), Some(nc)) = (cb.confidence, cc.confidence) {
                    r.base = Some(vb);
                    r.cand = Some(vc);
                    r.change = Some(relative_change(vb, vc));
                    let (sb, sc) = (shortfall(vb, nb), shortfall(vc, nc));
                    r.direction = Some(if sc > sb {
                        Direction::Worse
                    } else if sc < sb {
                        Direction::Better
                    } else {
                        Direction::Neutral
                    });
                    tested(
                        &mut r,
                        Test::TwoProportion,
                        two_proportions((cb.covered, cb.events), (cc.covered, cc.events)),
                    );
                    if nb != nc {
                        r.note = format!("nominal coverage differs: {nb} against {nc}");
                    }
                } else {
                    r.cand = Some(vc);
                    r.note = "no nominal confidence: not tested".into();
                }
            }
        }
        rows.push(r);
    }
    for cc in &c.coverage {
        if !b
            .coverage
            .iter()
            .any(|x| x.measure == cc.measure && x.channel == cc.channel)
        {
            let mut r = row(&c.id, &format!("coverage:{}", cc.measure));
            r.channel = cc.channel.clone();
            r.n_cand = Some(cc.events);
            r.cand = (cc.events > 0).then(|| cc.covered as f64 / cc.events as f64);
            r.verdict = Verdict::OnlyCand;
            r.note = "no such coverage row in the base".into();
            rows.push(r);
        }
    }
    rows
}

/// The row of a cell that is not comparable: present (or run) on one side
/// only, or rejected on both.
pub fn cell_row(id: &str, b: Option<&CellData>, c: Option<&CellData>) -> Row {
    let mut r = row(id, "cell");
    let what = |d: Option<&CellData>| match d {
        None => "absent".to_string(),
        Some(d) if d.message.is_empty() => d.status.clone(),
        Some(d) => format!("{}: {}", d.status, d.message),
    };
    let ran = |d: Option<&CellData>| d.is_some_and(CellData::ran);
    r.verdict = match (ran(b), ran(c)) {
        (true, false) => Verdict::OnlyBase,
        (false, true) => Verdict::OnlyCand,
        _ => Verdict::Unchanged,
    };
    r.note = format!("base {}; candidate {}", what(b), what(c));
    r
}
