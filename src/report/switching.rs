//! "Would a renderer gain by switching?": per scene group, the Pareto
//! frontier of error against time over every configuration, and the
//! time each whole-ray estimator (methods 4 to 8, docs/radiance.md) needs
//! to reach the error of POV-Ray's methods and settings (docs/efficiency.md
//! defines the group error, the time and the efficiency this reads).
//!
//! Equal error is read off the measured sweeps only. An estimator's sweep
//! of its sample budget is a curve of (time, error) points, in order of
//! time; the time at which it reaches an error e is interpolated on that
//! curve, linearly in log time against log error between the two points
//! whose errors bracket e (the first such pair in time). A POV-Ray
//! configuration is one measured point. The ratio X = t_m(e_p)/t_p is a
//! number only when e_p lies within the estimator's sweep; otherwise it
//! is a bound: more than t_last/t_p when the sweep's longest point has
//! not reached e_p (its error falls with its budget, and its time grows),
//! less than t_first/t_p when its cheapest point is already below it. An
//! estimate by the 1/√time law of an unbiased estimator, carried from the
//! sweep's most efficient point, is given beside such a bound and always
//! marked "extrapolated".
//!
//! Each estimator is compared with POV-Ray's most efficient method and
//! settings in the group (methods 1 to 3, any profile) and, where that
//! error lies outside its sweep, also with the most efficient POV-Ray
//! configuration whose error its sweep does reach. The intervals take the
//! ends of the errors' 95% intervals (geometric means over the group's
//! scenes of the cells' RMSE intervals, `efficiency::rmse_interval`):
//! the estimator's curve through its points' lower ends reaching the
//! upper end of POV-Ray's error, and through its upper ends reaching the
//! lower end. Times are median-batch times and enter as measured.

use super::data::Results;
use super::efficiency::{answers, rmse_interval, Entry};

/// A time ratio, or where the sweep cannot give one, a bound on it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Bound {
    /// Interpolated within the sweep.
    Value(f64),
    /// Below the sweep's cheapest point: less than this.
    Less(f64),
    /// Beyond the sweep's longest point: more than this.
    More(f64),
}

impl Bound {
    /// The number, bound or not.
    pub fn x(self) -> f64 {
        match self {
            Bound::Value(x) | Bound::Less(x) | Bound::More(x) => x,
        }
    }

    fn scale(self, s: f64) -> Bound {
        match self {
            Bound::Value(x) => Bound::Value(x * s),
            Bound::Less(x) => Bound::Less(x * s),
            Bound::More(x) => Bound::More(x * s),
        }
    }

    /// True when the ratio is surely above 1 (POV-Ray faster).
    pub fn above_one(self) -> bool {
        match self {
            Bound::Value(x) | Bound::More(x) => x > 1.0,
            Bound::Less(_) => false,
        }
    }

    /// True when the ratio is surely below 1 (the estimator faster).
    pub fn below_one(self) -> bool {
        match self {
            Bound::Value(x) | Bound::Less(x) => x < 1.0,
            Bound::More(_) => false,
        }
    }

    /// `3.2`, `less than 0.5` or `more than 12`.
    pub fn text(self) -> String {
        match self {
            Bound::Value(x) => sig(x),
            Bound::Less(x) => format!("less than {}", sig(x)),
            Bound::More(x) => format!("more than {}", sig(x)),
        }
    }
}

/// The time at which the curve `pts` (time, error), in order of time,
/// reaches error `target`: interpolated in log-log between the first
/// pair of consecutive points whose errors bracket it, or a bound at the
/// sweep's ends. None for an empty curve.
pub fn reach(pts: &[(f64, f64)], target: f64) -> Option<Bound> {
    let (t0, e0) = *pts.first()?;
    if e0 == target {
        return Some(Bound::Value(t0));
    }
    if e0 < target {
        return Some(Bound::Less(t0));
    }
    for w in pts.windows(2) {
        let ((ta, ea), (tb, eb)) = (w[0], w[1]);
        if eb <= target && ea > target {
            let f = (ea / target).ln() / (ea / eb).ln();
            return Some(Bound::Value((ta.ln() + f * (tb / ta).ln()).exp()));
        }
    }
    Some(Bound::More(pts.last()?.0))
}

/// An estimator's time against one POV-Ray configuration at its error.
#[derive(Clone, Debug, PartialEq)]
pub struct Against {
    /// The POV-Ray configuration.
    pub pov: Entry,
    /// t_m(e_p)/t_p.
    pub ratio: Bound,
    /// Its 95% interval.
    pub interval: (Bound, Bound),
}

/// One estimator's answer in a group.
#[derive(Clone, Debug, PartialEq)]
pub struct Versus {
    /// The estimator's sweep (or configuration) label.
    pub estimator: String,
    /// Its sweep points, in order of time.
    pub points: Vec<Entry>,
    /// Against POV-Ray's most efficient method and settings.
    pub best: Against,
    /// The 1/√time-law estimate of `best.ratio` from the sweep's most
    /// efficient point: an extrapolation, given only where `best.ratio`
    /// is a bound.
    pub extrapolated: Option<f64>,
    /// Against the most efficient POV-Ray configuration whose error lies
    /// within the sweep, where POV-Ray's best lies outside it.
    pub reachable: Option<Against>,
}

impl Versus {
    /// The sweep's point with the least error.
    pub fn least_error(&self) -> &Entry {
        self.points
            .iter()
            .min_by(|a, b| a.rel_rmse.total_cmp(&b.rel_rmse))
            .expect("a sweep has points")
    }

    /// The sweep's most efficient point.
    pub fn most_efficient(&self) -> &Entry {
        self.points
            .iter()
            .min_by(|a, b| {
                (a.rel_rmse * a.rel_rmse * a.ns_per_ray)
                    .total_cmp(&(b.rel_rmse * b.rel_rmse * b.ns_per_ray))
            })
            .expect("a sweep has points")
    }
}

/// The answer for one group.
#[derive(Clone, Debug, PartialEq)]
pub struct GroupSwitch {
    pub group: String,
    /// The group's Pareto frontier, fastest first, with each entry's
    /// method value.
    pub frontier: Vec<(Entry, Option<u8>)>,
    /// POV-Ray's most efficient method and settings (methods 1 to 3).
    pub pov: Option<Entry>,
    /// POV-Ray configurations exact on every scene of the group.
    pub pov_exact: Vec<Entry>,
    /// Every whole-ray estimator: those reaching POV-Ray's best error
    /// within their sweep first, by ratio, then the rest by their most
    /// efficient point.
    pub modern: Vec<Versus>,
}

impl GroupSwitch {
    /// POV-Ray's best is surely faster at its error than every whole-ray
    /// estimator (or exact where none is).
    pub fn pov_wins(&self) -> bool {
        (self.pov.is_none() && !self.pov_exact.is_empty())
            || (!self.modern.is_empty()
                && self.modern.iter().all(|m| m.best.interval.0.above_one()))
    }
}

fn geomean(v: &[f64]) -> f64 {
    (v.iter().map(|x| x.max(1e-300).ln()).sum::<f64>() / v.len().max(1) as f64).exp()
}

/// The method value of a configuration.
fn method(r: &Results, config: &str) -> Option<u8> {
    r.cells
        .iter()
        .find(|c| c.config == config && c.method.is_some())
        .and_then(|c| c.method)
}

/// The geometric means of the cells' RMSE interval ends for `config`
/// over `scenes` (the point itself where a cell has none).
fn interval(r: &Results, config: &str, scenes: &[String], e: f64) -> (f64, f64) {
    let (mut lo, mut hi) = (Vec::new(), Vec::new());
    for c in r
        .cells
        .iter()
        .filter(|c| c.config == config && c.ran() && scenes.contains(&c.scene))
    {
        if let Some((a, b)) = rmse_interval(r, c) {
            let x = c.rel_rmse.unwrap_or(e);
            if x > 0.0 {
                lo.push(a / x);
                hi.push(b / x);
            }
        }
    }
    if lo.is_empty() {
        (e, e)
    } else {
        (e * geomean(&lo), e * geomean(&hi))
    }
}

/// The sweep's time to reach `p`'s error, over `p`'s time, with its
/// interval; `curves` are the sweep's (time, error) points at the point
/// errors, their lower and their upper interval ends.
fn against(p: &Entry, pi: (f64, f64), curves: &[Vec<(f64, f64)>; 3]) -> Option<Against> {
    let s = 1.0 / p.ns_per_ray;
    Some(Against {
        pov: p.clone(),
        ratio: reach(&curves[0], p.rel_rmse)?.scale(s),
        interval: (
            reach(&curves[1], pi.1)?.scale(s),
            reach(&curves[2], pi.0)?.scale(s),
        ),
    })
}

/// The answers per group; empty when no whole-ray estimator ran.
pub fn switching(r: &Results) -> Vec<GroupSwitch> {
    let modern_ran = r.cells.iter().any(|c| c.method.is_some_and(|m| m > 3));
    if !modern_ran {
        return Vec::new();
    }
    let groups = r.groups();
    let mut out = Vec::new();
    for a in answers(r) {
        let scenes = groups
            .iter()
            .find(|g| g.0 == a.group)
            .map(|g| g.1.clone())
            .unwrap_or_default();
        let is_pov = |e: &Entry| method(r, &e.config).is_some_and(|m| m <= 3);
        // Most efficient first (`answers` orders them so).
        let povs: Vec<&Entry> = a
            .entries
            .iter()
            .filter(|e| e.efficiency.is_some() && is_pov(e))
            .collect();
        let pov = povs.first().map(|e| (*e).clone());
        let pov_exact: Vec<Entry> = a
            .entries
            .iter()
            .filter(|e| e.exact() && is_pov(e))
            .cloned()
            .collect();
        let mut frontier: Vec<(Entry, Option<u8>)> = a
            .entries
            .iter()
            .filter(|e| e.frontier)
            .map(|e| (e.clone(), method(r, &e.config)))
            .collect();
        frontier.sort_by(|x, y| x.0.ns_per_ray.total_cmp(&y.0.ns_per_ray));
        let mut modern = Vec::new();
        if let Some(p) = &pov {
            let pi = interval(r, &p.config, &scenes, p.rel_rmse);
            let key_of = |e: &Entry| e.sweep.clone().unwrap_or_else(|| e.config.clone());
            let mut sweeps: Vec<String> = Vec::new();
            for e in a.entries.iter().filter(|e| !is_pov(e)) {
                let key = key_of(e);
                if !sweeps.contains(&key) {
                    sweeps.push(key);
                }
            }
            for key in sweeps {
                let mut points: Vec<Entry> = a
                    .entries
                    .iter()
                    .filter(|e| !is_pov(e) && key_of(e) == key)
                    .filter(|e| e.rel_rmse > 0.0 && e.ns_per_ray > 0.0)
                    .cloned()
                    .collect();
                if points.is_empty() {
                    continue;
                }
                points.sort_by(|x, y| x.ns_per_ray.total_cmp(&y.ns_per_ray));
                let ends: Vec<(f64, f64)> = points
                    .iter()
                    .map(|e| interval(r, &e.config, &scenes, e.rel_rmse))
                    .collect();
                let curves = [
                    points.iter().map(|e| (e.ns_per_ray, e.rel_rmse)).collect(),
                    points
                        .iter()
                        .zip(&ends)
                        .map(|(e, x)| (e.ns_per_ray, x.0))
                        .collect(),
                    points
                        .iter()
                        .zip(&ends)
                        .map(|(e, x)| (e.ns_per_ray, x.1))
                        .collect(),
                ];
                let Some(best) = against(p, pi, &curves) else {
                    continue;
                };
                let (lo_e, hi_e) = points.iter().fold((f64::INFINITY, 0.0f64), |acc, e| {
                    (acc.0.min(e.rel_rmse), acc.1.max(e.rel_rmse))
                });
                let mut v = Versus {
                    estimator: key.split('@').next().unwrap_or(&key).to_string(),
                    points,
                    best,
                    extrapolated: None,
                    reachable: None,
                };
                if !matches!(v.best.ratio, Bound::Value(_)) {
                    let m = v.most_efficient();
                    v.extrapolated = Some(
                        m.ns_per_ray * m.rel_rmse * m.rel_rmse
                            / (p.ns_per_ray * p.rel_rmse * p.rel_rmse),
                    );
                    v.reachable = povs
                        .iter()
                        .find(|q| q.rel_rmse >= lo_e && q.rel_rmse <= hi_e)
                        .and_then(|q| {
                            let qi = interval(r, &q.config, &scenes, q.rel_rmse);
                            against(q, qi, &curves)
                        });
                }
                modern.push(v);
            }
            let rank = |v: &Versus| match v.best.ratio {
                Bound::Value(x) => (0, x),
                _ => {
                    let m = v.most_efficient();
                    (1, m.rel_rmse * m.rel_rmse * m.ns_per_ray)
                }
            };
            modern.sort_by(|x, y| {
                let (a, b) = (rank(x), rank(y));
                a.0.cmp(&b.0).then(a.1.total_cmp(&b.1))
            });
        }
        out.push(GroupSwitch {
            group: a.group.clone(),
            frontier,
            pov,
            pov_exact,
            modern,
        });
    }
    out
}

fn sig(x: f64) -> String {
    super::charts::style::sig(x, 3)
}

/// `a–b` for an interval of bounds.
fn span_text(i: (Bound, Bound)) -> String {
    match (i.0, i.1) {
        (Bound::Value(a), Bound::Value(b)) => format!("{}–{}", sig(a), sig(b)),
        (a, b) if a == b => a.text(),
        (a, b) => format!("{} to {}", a.text(), b.text()),
    }
}

/// What a comparison says, in words.
fn verdict(x: &Against, who: &str) -> String {
    if x.interval.1.below_one() {
        format!("`{who}` is faster at equal error")
    } else if x.interval.0.above_one() {
        format!("POV-Ray's `{}` is faster at equal error", x.pov.config)
    } else {
        "the interval contains 1 (or a bound leaves it open): no clear winner".into()
    }
}

/// "POV-Ray's `P` (rel. RMSE e, t ns per ray)".
fn pov_text(p: &Entry) -> String {
    format!(
        "POV-Ray's `{}` (rel. RMSE {}, {} ns per ray)",
        p.config,
        sig(p.rel_rmse),
        sig(p.ns_per_ray)
    )
}

/// The plain-language answer for one group.
pub fn sentence(g: &GroupSwitch) -> String {
    let Some(p) = &g.pov else {
        return match g.pov_exact.first() {
            Some(e) => format!(
                "for {}, POV-Ray's `{}` is exact on every scene ({} ns per ray): POV-Ray wins, \
                 nothing to gain by switching",
                g.group,
                e.config,
                sig(e.ns_per_ray)
            ),
            None => format!("for {}, no POV-Ray method has an error and a time", g.group),
        };
    };
    let Some(m) = g.modern.first() else {
        return format!("for {}, no whole-ray estimator ran", g.group);
    };
    let mut s = match m.best.ratio {
        Bound::Value(x) => format!(
            "for {}, `{}` reaches the error of {} in {}× its time (interval {}; interpolated \
             within its sweep): {}",
            g.group,
            m.estimator,
            pov_text(p),
            sig(x),
            span_text(m.best.interval),
            verdict(&m.best, &m.estimator)
        ),
        Bound::Less(x) => format!(
            "for {}, `{}` is below the error of {} already at its cheapest point: it reaches it \
             in less than {}× its time (interval {}): {}",
            g.group,
            m.estimator,
            pov_text(p),
            sig(x),
            span_text(m.best.interval),
            verdict(&m.best, &m.estimator)
        ),
        Bound::More(x) => {
            let b = m.least_error();
            let bias = if b.bias() {
                " (its error there is mostly bias)"
            } else {
                ""
            };
            let law = m
                .extrapolated
                .map(|e| {
                    format!(
                        "; extrapolated by the 1/√time law from `{}`, not measured: about {}×",
                        m.most_efficient().config,
                        sig(e)
                    )
                })
                .unwrap_or_default();
            let win = if m.best.interval.0.above_one() {
                format!(
                    "POV-Ray's `{}` wins: no whole-ray estimator reaches its error within its \
                     sweep, and none would in less time",
                    p.config
                )
            } else {
                "not decided within the sweeps".into()
            };
            format!(
                "for {}, no whole-ray estimator reaches the error of {} within its sweep; the \
                 closest, `{}`, is not reached within the sweep (best error {} at {} ns per \
                 ray, `{}`{bias}), so it needs more than {}× its time{law}: {win}",
                g.group,
                pov_text(p),
                m.estimator,
                sig(b.rel_rmse),
                sig(b.ns_per_ray),
                b.config,
                sig(x),
            )
        }
    };
    if let Some(q) = &m.reachable {
        s.push_str(&format!(
            ". Within its sweep, `{}` reaches the error of {} (the most efficient POV-Ray \
             configuration its sweep reaches) in {}× its time (interval {}): {}",
            m.estimator,
            pov_text(&q.pov),
            q.ratio.text(),
            span_text(q.interval),
            verdict(q, &m.estimator)
        ));
    } else if !matches!(m.best.ratio, Bound::Value(_)) {
        s.push_str(&format!(
            ". No POV-Ray configuration's error lies within the sweep of `{}`",
            m.estimator
        ));
    }
    s
}

/// The section as markdown (empty when no whole-ray estimator ran).
pub fn markdown(r: &Results) -> String {
    use std::fmt::Write as _;
    let groups = switching(r);
    let mut out = String::new();
    if groups.is_empty() {
        return out;
    }
    let _ = writeln!(out, "\n### Would a renderer gain by switching?\n");
    let _ = writeln!(
        out,
        "Per scene group: each whole-ray estimator (methods 4 to 8, docs/radiance.md) against \
         POV-Ray's most efficient method and settings (methods 1 to 3, any profile), at equal \
         error, read off the measured sweeps: the time X = t_m(e_p)/t_p at which the \
         estimator's sweep reaches POV-Ray's error e_p, interpolated in log time against log \
         error between the two sweep points that bracket it (errors are geometric means of \
         relative RMSE over the group's scenes, times median-batch ns per ray; the interval \
         takes the ends of both errors' 95% intervals, times as measured). X < 1: the \
         estimator is faster. Where e_p lies outside the sweep, X is only bounded (\"more \
         than\": the sweep's longest point has not reached it); the 1/√time-law figure beside \
         it is an extrapolation, marked so, and the estimator is also compared with the most \
         efficient POV-Ray configuration whose error its sweep reaches.\n"
    );
    for g in &groups {
        let _ = writeln!(out, "- {}.", sentence(g));
    }
    for g in &groups {
        let _ = writeln!(
            out,
            "\n**{}**: Pareto frontier of error against time\n",
            g.group
        );
        let _ = writeln!(
            out,
            "| configuration | method | rel. RMSE | ns per ray | kind |"
        );
        let _ = writeln!(out, "|---|---:|---:|---:|---|");
        for (e, m) in &g.frontier {
            let kind = if e.bias() { "mostly bias" } else { "noise" };
            let _ = writeln!(
                out,
                "| `{}` | {} | {} | {} | {} |",
                e.config,
                m.map_or("-".into(), |m| m.to_string()),
                sig(e.rel_rmse),
                sig(e.ns_per_ray),
                kind
            );
        }
        if let (false, Some(p)) = (g.modern.is_empty(), &g.pov) {
            let _ = writeln!(
                out,
                "\nAgainst `{}` (rel. RMSE {}, {} ns per ray):\n",
                p.config,
                sig(p.rel_rmse),
                sig(p.ns_per_ray)
            );
            let _ = writeln!(
                out,
                "| estimator | sweep: rel. RMSE (ns per ray) | time ratio X | 95% interval | \
                 extrapolated (1/√time law) | within the sweep: POV-Ray configuration | X | 95% \
                 interval |"
            );
            let _ = writeln!(out, "|---|---|---:|---|---:|---|---:|---|");
            for v in &g.modern {
                let sweep = v
                    .points
                    .iter()
                    .map(|e| format!("{} ({})", sig(e.rel_rmse), sig(e.ns_per_ray)))
                    .collect::<Vec<_>>()
                    .join(", ");
                let (qc, qx, qi) = match &v.reachable {
                    Some(q) => (
                        format!("`{}` ({})", q.pov.config, sig(q.pov.rel_rmse)),
                        q.ratio.text(),
                        span_text(q.interval),
                    ),
                    None if matches!(v.best.ratio, Bound::Value(_)) => {
                        ("-".into(), "-".into(), "-".into())
                    }
                    None => ("none in reach".into(), "-".into(), "-".into()),
                };
                let _ = writeln!(
                    out,
                    "| {} | {} | {} | {} | {} | {} | {} | {} |",
                    v.estimator,
                    sweep,
                    v.best.ratio.text(),
                    span_text(v.best.interval),
                    v.extrapolated
                        .map_or("-".into(), |x| format!("~{} (extrapolated)", sig(x))),
                    qc,
                    qx,
                    qi
                );
            }
        }
    }
    let pov_wins: Vec<&str> = groups
        .iter()
        .filter(|g| g.pov_wins())
        .map(|g| g.group.as_str())
        .collect();
    let _ = writeln!(
        out,
        "\nWhere POV-Ray's methods win (its most efficient configuration is faster at its \
         error than every whole-ray estimator, by the measured sweeps): {}.",
        if pov_wins.is_empty() {
            "in no group".to_string()
        } else {
            pov_wins.join(", ")
        }
    );
    let gains: Vec<String> = groups
        .iter()
        .flat_map(|g| {
            g.modern.iter().filter_map(move |v| {
                let x = if v.best.interval.1.below_one() {
                    &v.best
                } else {
                    v.reachable.as_ref().filter(|q| q.interval.1.below_one())?
                };
                Some(format!(
                    "{}: `{}` against `{}` ({}×)",
                    g.group,
                    v.estimator,
                    x.pov.config,
                    x.ratio.text()
                ))
            })
        })
        .collect();
    let _ = writeln!(
        out,
        "\nWhere a whole-ray estimator is faster than a POV-Ray configuration at equal error \
         (interpolated, interval below 1): {}.",
        if gains.is_empty() {
            "nowhere".to_string()
        } else {
            gains.join("; ")
        }
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_error_is_read_only_within_the_sweep() {
        // Errors 1, 0.5, 0.25 at times 1, 4, 16 (the 1/√time law).
        let pts = [(1.0, 1.0), (4.0, 0.5), (16.0, 0.25)];
        match reach(&pts, 0.5f64.powf(1.5)) {
            Some(Bound::Value(t)) => assert!((t - 8.0).abs() < 1e-9, "{t}"),
            b => panic!("{b:?}"),
        }
        assert_eq!(reach(&pts, 0.5), Some(Bound::Value(4.0)));
        // Beyond the sweep: a bound at its longest point, no number.
        assert_eq!(reach(&pts, 1e-9), Some(Bound::More(16.0)));
        // Already below at the cheapest point.
        assert_eq!(reach(&pts, 2.0), Some(Bound::Less(1.0)));
        // A sweep whose error rises again: the first crossing counts.
        let bumpy = [(1.0, 1.0), (2.0, 0.1), (3.0, 0.5), (4.0, 0.05)];
        match reach(&bumpy, 0.2) {
            Some(Bound::Value(t)) => assert!(t > 1.0 && t < 2.0, "{t}"),
            b => panic!("{b:?}"),
        }
        assert_eq!(reach(&[], 1.0), None);
        assert!(Bound::More(2.0).above_one() && !Bound::More(0.5).above_one());
        assert!(!Bound::More(0.5).below_one() && Bound::Less(0.5).below_one());
        assert_eq!(Bound::More(1e3).text(), "more than 1000");
    }
}
