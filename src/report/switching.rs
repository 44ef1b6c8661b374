//! "Would a renderer gain by switching?": per scene group, the Pareto
//! frontier of error against time over every configuration, and the
//! time each whole-ray estimator (methods 4 to 8, docs/radiance.md) needs
//! to reach the error of POV-Ray's most efficient method and settings
//! (docs/efficiency.md defines the group error, the time and the
//! efficiency this reads).
//!
//! Equal error is read off each estimator's sweep of its sample budget:
//! from the sweep point whose error is nearest the target (in log), the
//! time is carried to the target by the 1/√time law of an unbiased
//! estimator's budget, t·(e/e_target)², so the ratio is
//! X = t_m·e_m²/(t_p·e_p²). Its interval takes the ends of both errors'
//! 95% intervals (the geometric means over the group's scenes of the
//! cells' RMSE intervals, `efficiency::rmse_interval`); times are
//! median-batch times and enter as measured. A point whose error is mostly
//! bias does not follow the law, and is said so.

use super::data::Results;
use super::efficiency::{answers, rmse_interval, Entry};

/// One estimator's answer against POV-Ray's reference in a group.
#[derive(Clone, Debug, PartialEq)]
pub struct Versus {
    /// The estimator's sweep (or configuration) label.
    pub estimator: String,
    /// The sweep point read from.
    pub point: Entry,
    /// Time ratio to reach the reference's error (< 1: faster).
    pub ratio: f64,
    /// Its 95% interval.
    pub interval: (f64, f64),
    /// The point's error lies within the sweep's range of errors.
    pub within: bool,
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
    /// Every whole-ray estimator, best first.
    pub modern: Vec<Versus>,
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
        let pov = a
            .entries
            .iter()
            .find(|e| e.efficiency.is_some() && is_pov(e))
            .cloned();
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
            let (plo, phi) = interval(r, &p.config, &scenes, p.rel_rmse);
            let mut sweeps: Vec<String> = Vec::new();
            for e in a.entries.iter().filter(|e| !is_pov(e)) {
                let key = e.sweep.clone().unwrap_or_else(|| e.config.clone());
                if !sweeps.contains(&key) {
                    sweeps.push(key);
                }
            }
            for key in sweeps {
                let pts: Vec<&Entry> = a
                    .entries
                    .iter()
                    .filter(|e| {
                        !is_pov(e) && e.sweep.clone().unwrap_or_else(|| e.config.clone()) == key
                    })
                    .filter(|e| e.rel_rmse > 0.0 && e.ns_per_ray > 0.0)
                    .collect();
                let Some(best) = pts.iter().min_by(|x, y| {
                    (x.rel_rmse / p.rel_rmse)
                        .ln()
                        .abs()
                        .total_cmp(&(y.rel_rmse / p.rel_rmse).ln().abs())
                }) else {
                    continue;
                };
                let (lo_e, hi_e) = pts.iter().fold((f64::INFINITY, 0.0f64), |acc, e| {
                    (acc.0.min(e.rel_rmse), acc.1.max(e.rel_rmse))
                });
                let (mlo, mhi) = interval(r, &best.config, &scenes, best.rel_rmse);
                let x = |em: f64, ep: f64| best.ns_per_ray * em * em / (p.ns_per_ray * ep * ep);
                modern.push(Versus {
                    estimator: key.split('@').next().unwrap_or(&key).to_string(),
                    point: (*best).clone(),
                    ratio: x(best.rel_rmse, p.rel_rmse),
                    interval: (x(mlo, phi), x(mhi, plo)),
                    within: p.rel_rmse >= lo_e && p.rel_rmse <= hi_e,
                });
            }
            modern.sort_by(|x, y| x.ratio.total_cmp(&y.ratio));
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
    let how = if m.within {
        "read off its sweep"
    } else {
        "extrapolated beyond its sweep by the 1/√time law"
    };
    let bias = if m.point.bias() {
        "; its error there is mostly bias, which more time does not remove"
    } else {
        ""
    };
    let verdict = if m.interval.1 < 1.0 {
        "a renderer would gain by switching".to_string()
    } else if m.interval.0 > 1.0 {
        format!(
            "POV-Ray's `{}` wins: no whole-ray estimator reaches its error in less time",
            p.config
        )
    } else {
        "the interval contains 1: no clear winner".to_string()
    };
    format!(
        "for {}, `{}` (at `{}`) reaches the error of POV-Ray's `{}` (rel. RMSE {}, {} ns per \
         ray) in {}× its time (interval {}–{}; {how}{bias}): {verdict}",
        g.group,
        m.estimator,
        m.point.config,
        p.config,
        sig(p.rel_rmse),
        sig(p.ns_per_ray),
        sig(m.ratio),
        sig(m.interval.0),
        sig(m.interval.1),
    )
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
        "Per scene group: POV-Ray's most efficient method and settings (methods 1 to 3, any \
         profile) against each whole-ray estimator (methods 4 to 8, docs/radiance.md), at equal \
         error: the time ratio X = t_m·e_m²/(t_p·e_p²) from the estimator's sweep point nearest \
         that error (errors are geometric means of relative RMSE over the group's scenes, times \
         median-batch ns per ray; the interval takes the ends of both errors' 95% intervals, \
         times as measured). X < 1: the estimator is faster.\n"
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
        if !g.modern.is_empty() {
            let _ = writeln!(
                out,
                "\n| estimator | point | rel. RMSE | ns per ray | time ratio X | 95% interval |"
            );
            let _ = writeln!(out, "|---|---|---:|---:|---:|---|");
            for v in &g.modern {
                let _ = writeln!(
                    out,
                    "| {} | `{}` | {} | {} | {}{} | {}–{} |",
                    v.estimator,
                    v.point.config,
                    sig(v.point.rel_rmse),
                    sig(v.point.ns_per_ray),
                    sig(v.ratio),
                    if v.within { "" } else { " (extrapolated)" },
                    sig(v.interval.0),
                    sig(v.interval.1)
                );
            }
        }
    }
    let pov_wins: Vec<&str> = groups
        .iter()
        .filter(|g| {
            g.pov.is_none() && !g.pov_exact.is_empty()
                || g.modern.first().is_some_and(|m| m.interval.0 > 1.0)
        })
        .map(|g| g.group.as_str())
        .collect();
    let _ = writeln!(
        out,
        "\nWhere POV-Ray's methods win: {}.",
        if pov_wins.is_empty() {
            "in no group".to_string()
        } else {
            pov_wins.join(", ")
        }
    );
    out
}
