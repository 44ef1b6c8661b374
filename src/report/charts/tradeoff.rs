//! Error against a cost, log-log, as small multiples: the layout shared by
//! [`super::error_vs_time`] and [`super::error_vs_samples`]. One figure per
//! scene group, one panel per scene, one line per configuration across its
//! sweep (a configuration outside every sweep is a single point), and the
//! Pareto frontier of each panel marked: a grey band through the points
//! that no other point beats on both cost and error, each ringed.

use super::style::{self, LegendEntry, HEAD, LABEL, TICK, TITLE};
use super::{DrawError, Figure};
use crate::report::data::{Cell, Results};
use plotters::coord::ranged1d::Ranged;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};
use std::collections::BTreeMap;

/// Errors below this are rounding, not sampling error; they are drawn at
/// this value so that the axis keeps the sampling errors readable.
pub const FLOOR: f64 = 1e-9;

/// Errors above this are numerical blow-ups; they are drawn at this value.
pub const CEILING: f64 = 1e3;

/// One configuration's points in a panel.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// Index into the figure's legend (and colour).
    pub legend: usize,
    /// (cost, error) in sweep order.
    pub points: Vec<(f64, f64)>,
}

/// One scene's panel.
#[derive(Clone, Debug, PartialEq)]
pub struct Panel {
    /// The scene.
    pub title: String,
    /// The configurations.
    pub series: Vec<Series>,
}

impl Panel {
    /// The Pareto frontier: points no other point beats on both axes, by
    /// increasing cost.
    pub fn frontier(&self) -> Vec<(f64, f64)> {
        let mut pts: Vec<(f64, f64)> = self
            .series
            .iter()
            .flat_map(|s| s.points.iter().copied())
            .collect();
        pareto(&mut pts)
    }
}

/// The non-dominated points of `pts` (minimising both coordinates), by
/// increasing first coordinate.
pub fn pareto(pts: &mut [(f64, f64)]) -> Vec<(f64, f64)> {
    pts.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let mut out: Vec<(f64, f64)> = Vec::new();
    for &p in pts.iter() {
        if out.last().is_none_or(|l| p.1 < l.1) {
            out.push(p);
        }
    }
    out
}

/// A figure of panels.
#[derive(Clone, Debug, PartialEq)]
pub struct Tradeoff {
    /// The figure title.
    pub title: String,
    /// The cost axis' description, with its unit.
    pub x_desc: String,
    /// The error axis' description, with its unit.
    pub y_desc: String,
    /// Legend labels with their colour index.
    pub legend: Vec<(String, usize)>,
    /// One per scene.
    pub panels: Vec<Panel>,
}

const PANEL_W: u32 = 680;
const PANEL_H: u32 = 500;
const HEAD_H: u32 = 52;

impl Tradeoff {
    fn cols(&self) -> usize {
        style::grid(self.panels.len(), 2).1
    }

    fn entries(&self) -> Vec<LegendEntry> {
        let mut v: Vec<LegendEntry> = self
            .legend
            .iter()
            .map(|(l, i)| LegendEntry::series(l.clone(), *i))
            .collect();
        v.push(LegendEntry {
            label: "Pareto frontier".into(),
            color: RGBColor(150, 150, 150),
            shape: Some(style::Shape::Circle),
            line: true,
            filled: false,
        });
        v
    }

    fn legend_h(&self) -> u32 {
        style::legend_height(&self.entries(), self.cols() as u32 * PANEL_W)
    }
}

impl Figure for Tradeoff {
    fn size(&self) -> (u32, u32) {
        let (rows, cols) = style::grid(self.panels.len(), 2);
        (
            style::fit_title(cols as u32 * PANEL_W, &self.title),
            HEAD_H + self.legend_h() + rows as u32 * PANEL_H,
        )
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError> {
        let (head, rest) = root.split_vertically(HEAD_H);
        head.draw_text(
            &self.title,
            &style::text_at(HEAD, HPos::Center, VPos::Center),
            (head.dim_in_pixel().0 as i32 / 2, HEAD_H as i32 / 2),
        )?;
        let (leg, body) = rest.split_vertically(self.legend_h());
        style::legend(&leg.margin(0, 0, 16, 0), &self.entries())?;
        let (rows, cols) = style::grid(self.panels.len(), 2);
        let areas = body.split_evenly((rows, cols));
        for (p, area) in self.panels.iter().zip(&areas) {
            self.panel(root, area, p)?;
        }
        Ok(())
    }
}

impl Tradeoff {
    fn panel<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        area: &DrawingArea<DB, Shift>,
        p: &Panel,
    ) -> Result<(), DrawError> {
        let pts: Vec<(f64, f64)> = p
            .series
            .iter()
            .flat_map(|s| s.points.iter().copied())
            .collect();
        let fold = |f: fn(f64, f64) -> f64, init: f64, g: fn(&(f64, f64)) -> f64| {
            pts.iter().map(g).fold(init, f)
        };
        // A little room beyond the data, so that no marker sits on an axis.
        let xa = style::Axis::log_covering(
            fold(f64::min, f64::INFINITY, |p| p.0) / 1.2,
            fold(f64::max, 0.0, |p| p.0) * 1.2,
        );
        let ymin = fold(f64::min, f64::INFINITY, |p| p.1);
        let ya = style::Axis::log_covering(ymin / 1.6, fold(f64::max, 0.0, |p| p.1) * 1.6);
        let (x_lo, x_hi) = (xa.range().start, xa.range().end);
        let mut chart = ChartBuilder::on(&area.margin(4, 8, 8, 16))
            .caption(&p.title, style::text(TITLE))
            .x_label_area_size(64)
            .y_label_area_size(100)
            .build_cartesian_2d(xa, ya)?;
        let fmt = |v: &f64| style::tick_label(*v);
        chart
            .configure_mesh()
            .label_style(style::text(TICK))
            .axis_desc_style(style::text(LABEL))
            .x_desc(self.x_desc.as_str())
            .y_desc(self.y_desc.as_str())
            .x_label_formatter(&fmt)
            .y_label_formatter(&fmt)
            .bold_line_style(style::GRID)
            .light_line_style(WHITE)
            .draw()?;
        if ymin <= FLOOR {
            chart.draw_series(DashedLineSeries::new(
                vec![(x_lo, FLOOR), (x_hi, FLOOR)],
                8,
                6,
                RGBColor(150, 150, 150).stroke_width(1),
            ))?;
            let at = chart.backend_coord(&(x_hi, FLOOR));
            root.draw_text(
                &format!("rounding: below {}", style::tick_label(FLOOR)),
                &style::text_at(TICK, HPos::Right, VPos::Bottom).color(&RGBColor(110, 110, 110)),
                (at.0 - 6, at.1 - 4),
            )?;
        }
        if fold(f64::max, 0.0, |p| p.1) >= CEILING {
            chart.draw_series(DashedLineSeries::new(
                vec![(x_lo, CEILING), (x_hi, CEILING)],
                8,
                6,
                RGBColor(150, 150, 150).stroke_width(1),
            ))?;
            let at = chart.backend_coord(&(x_hi, CEILING));
            root.draw_text(
                &format!("blow-up: above {}", style::tick_label(CEILING)),
                &style::text_at(TICK, HPos::Right, VPos::Top).color(&RGBColor(110, 110, 110)),
                (at.0 - 6, at.1 + 4),
            )?;
        }
        let frontier = p.frontier();
        chart.draw_series(LineSeries::new(
            frontier.iter().copied(),
            RGBColor(200, 200, 200).stroke_width(12),
        ))?;
        for s in &p.series {
            let c = style::color(s.legend);
            if s.points.len() > 1 {
                chart.draw_series(LineSeries::new(s.points.iter().copied(), c.stroke_width(2)))?;
            }
            for pt in &s.points {
                let at = chart.backend_coord(pt);
                style::marker(root, at, style::Shape::of(s.legend), 5, c, true)?;
            }
        }
        for pt in &frontier {
            let at = chart.backend_coord(pt);
            root.draw(&Circle::new(at, 10, BLACK.stroke_width(2)))?;
        }
        Ok(())
    }
}

/// The tradeoff figures of `r`, one per scene group, with `cost` as the
/// x value of a cell. None without sweeps: a tradeoff curve needs one.
pub fn figures(
    r: &Results,
    what: &str,
    x_desc: &str,
    cost: fn(&Cell) -> Option<f64>,
) -> Vec<(String, Tradeoff)> {
    if !r.has_sweeps || r.cells.iter().all(|c| c.sweep.is_none()) {
        return Vec::new();
    }
    // Series keys, their colour index and their legend label, in file
    // order, so that a configuration has one colour in every figure.
    let key = |c: &Cell| -> String {
        c.sweep
            .as_ref()
            .map(|s| s.id.clone())
            .unwrap_or_else(|| c.config.clone())
    };
    let keys = crate::report::data::unique(r.cells.iter().map(key));
    let index: BTreeMap<&str, usize> = keys
        .iter()
        .enumerate()
        .map(|(i, k)| (k.as_str(), i))
        .collect();
    let label = |k: &str| -> String {
        let mut vals: Vec<(f64, &str, &str)> = r
            .cells
            .iter()
            .filter(|c| key(c) == k)
            .filter_map(|c| c.sweep.as_ref())
            .map(|s| {
                (
                    s.order().unwrap_or(f64::NAN),
                    s.value.as_str(),
                    s.keyword.as_str(),
                )
            })
            .collect();
        vals.sort_by(|a, b| a.0.total_cmp(&b.0));
        vals.dedup_by(|a, b| a.1 == b.1);
        match (vals.first(), vals.last()) {
            (Some(a), Some(b)) if a.1 != b.1 => format!("{k} ({} {}…{})", a.2, a.1, b.1),
            _ => k.to_string(),
        }
    };
    let mut out = Vec::new();
    for (group, scenes) in r.groups() {
        let mut panels = Vec::new();
        let mut used: Vec<usize> = Vec::new();
        for scene in &scenes {
            let mut series: BTreeMap<usize, Vec<(f64, f64, f64)>> = BTreeMap::new();
            for c in r.cells.iter().filter(|c| &c.scene == scene && c.ran()) {
                let (Some(x), Some(y)) = (cost(c), c.rel_rmse) else {
                    continue;
                };
                if !(x.is_finite() && x > 0.0 && y.is_finite() && y >= 0.0) {
                    continue;
                }
                let order = c.sweep.as_ref().and_then(|s| s.order()).unwrap_or(0.0);
                series.entry(index[key(c).as_str()]).or_default().push((
                    order,
                    x,
                    y.clamp(FLOOR, CEILING),
                ));
            }
            if series.is_empty() {
                continue;
            }
            let series: Vec<Series> = series
                .into_iter()
                .map(|(legend, mut v)| {
                    v.sort_by(|a, b| a.0.total_cmp(&b.0));
                    if !used.contains(&legend) {
                        used.push(legend);
                    }
                    Series {
                        legend,
                        points: v.into_iter().map(|(_, x, y)| (x, y)).collect(),
                    }
                })
                .collect();
            panels.push(Panel {
                title: scene.clone(),
                series,
            });
        }
        if panels.is_empty() {
            continue;
        }
        used.sort();
        out.push((
            group.clone(),
            Tradeoff {
                title: format!("Relative RMSE against {what}: {group} scenes"),
                x_desc: x_desc.to_string(),
                y_desc: "relative RMSE (fraction of truth)".into(),
                legend: used.iter().map(|&i| (label(&keys[i]), i)).collect(),
                panels,
            },
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_frontier_keeps_only_undominated_points() {
        let mut pts = vec![(1.0, 5.0), (2.0, 3.0), (3.0, 4.0), (4.0, 1.0), (2.0, 6.0)];
        assert_eq!(pareto(&mut pts), vec![(1.0, 5.0), (2.0, 3.0), (4.0, 1.0)]);
    }
}
