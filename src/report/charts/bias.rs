//! Bias: each cell's relative bias with its 95% interval, one panel per
//! scene group, one row per configuration, one marker per scene of the
//! group. The channel shown is the one with the largest |relative bias|;
//! its interval is summary.csv's bias_ci95 over that channel's truth. A
//! filled marker's interval excludes zero (the bias is significant); a
//! hollow one's includes it.
//!
//! The bias axis is symmetric-logarithmic: linear within ±[`LINEAR`] and
//! logarithmic beyond, so that biases of 0.1% and of 100% both read.

use super::style::{self, LegendEntry, LABEL, TICK, TITLE};
use super::{render, Chart, DrawError, Figure};
use crate::report::data::Results;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

/// Half-width of the linear part of the bias axis.
pub const LINEAR: f64 = 1e-3;

/// The widest the bias axis goes: a relative bias beyond ±this (a
/// numerical blow-up rather than a bias) is drawn at the axis end as an
/// outward-pointing triangle.
pub const LIMIT: f64 = 100.0;

/// One scene's value in a row.
#[derive(Clone, Debug, PartialEq)]
pub struct Mark {
    /// Index of the scene within its panel.
    pub scene: usize,
    /// Relative bias.
    pub bias: f64,
    /// Half-width of its 95% interval, relative.
    pub ci: f64,
}

/// One scene group.
#[derive(Clone, Debug, PartialEq)]
pub struct Panel {
    /// The group.
    pub group: String,
    /// Its scenes (legend order).
    pub scenes: Vec<String>,
    /// Marks per configuration row (same order as [`Bias::configs`]).
    pub rows: Vec<Vec<Mark>>,
}

/// The bias figure.
#[derive(Clone, Debug, PartialEq)]
pub struct Bias {
    /// Configuration labels, top to bottom.
    pub configs: Vec<String>,
    /// One per scene group.
    pub panels: Vec<Panel>,
}

/// The symmetric-log transform of the bias axis.
pub fn symlog(v: f64) -> f64 {
    v.signum() * (1.0 + v.abs() / LINEAR).log10()
}

/// `t` within ±`ext` (NaN to 0).
fn clamp(t: f64, ext: f64) -> f64 {
    if t.is_nan() {
        0.0
    } else {
        t.clamp(-ext, ext)
    }
}

/// The inverse of [`symlog`].
pub fn symexp(t: f64) -> f64 {
    t.signum() * (10f64.powf(t.abs()) - 1.0) * LINEAR
}

const PANEL_W: u32 = 380;
const TITLE_TEXT: &str = "Relative bias with its 95% interval";
const MAX_COLS: usize = 3;
const HEAD_H: u32 = 52;
const X_AXIS_H: u32 = 70;
const CAPTION_H: u32 = 40;

impl Bias {
    fn row_h(&self) -> u32 {
        let m = self
            .panels
            .iter()
            .map(|p| p.scenes.len())
            .max()
            .unwrap_or(1) as u32;
        (12 + 3 * m).clamp(26, 40)
    }

    fn label_w(&self) -> u32 {
        self.configs
            .iter()
            .map(|c| style::text_width(c, TICK))
            .max()
            .unwrap_or(0)
            + 24
    }

    fn legend(&self, p: &Panel) -> Vec<LegendEntry> {
        p.scenes
            .iter()
            .enumerate()
            .map(|(i, s)| LegendEntry {
                label: s.clone(),
                color: style::color(i),
                shape: Some(style::Shape::of(i)),
                line: false,
                filled: true,
            })
            .collect()
    }

    fn legend_h(&self) -> u32 {
        self.panels
            .iter()
            .map(|p| style::legend_height(&self.legend(p), PANEL_W - 8))
            .max()
            .unwrap_or(0)
    }

    fn panel_h(&self) -> u32 {
        CAPTION_H + self.configs.len() as u32 * self.row_h() + X_AXIS_H + self.legend_h() + 12
    }

    /// The axis half-range, in transformed units: the next decade above
    /// every |bias| + interval, and at least 10 × [`LINEAR`].
    fn extent(&self) -> f64 {
        let m = self
            .panels
            .iter()
            .flat_map(|p| p.rows.iter().flatten())
            .map(|k| k.bias.abs() + k.ci)
            .filter(|v| v.is_finite())
            .fold(10.0 * LINEAR, f64::max)
            .min(LIMIT);
        symlog(10f64.powf(m.log10().ceil()))
    }
}

impl Figure for Bias {
    fn size(&self) -> (u32, u32) {
        let (rows, cols) = style::grid(self.panels.len(), MAX_COLS);
        (
            style::fit_title(self.label_w() + cols as u32 * PANEL_W + 16, TITLE_TEXT),
            HEAD_H + rows as u32 * self.panel_h(),
        )
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError> {
        let (w, _) = root.dim_in_pixel();
        root.draw_text(
            TITLE_TEXT,
            &style::text_at(style::HEAD, HPos::Center, VPos::Center),
            (w as i32 / 2, HEAD_H as i32 / 2),
        )?;
        let (rows, cols) = style::grid(self.panels.len(), MAX_COLS);
        let lw = self.label_w();
        let ph = self.panel_h();
        let xs: Vec<i32> = (1..cols)
            .map(|c| (lw + c as u32 * PANEL_W) as i32)
            .collect();
        let ys: Vec<i32> = (0..rows).map(|r| (HEAD_H + r as u32 * ph) as i32).collect();
        let mut xs_all = vec![lw as i32];
        xs_all.extend(xs);
        let cells = root.split_by_breakpoints(&xs_all, &ys);
        // cells: row-major over (rows + 1) × (cols + 1); the first row is
        // the heading band and the first column the label band.
        let ncols = cols + 1;
        let ext = self.extent();
        for (i, p) in self.panels.iter().enumerate() {
            let (r, c) = (i / cols, i % cols);
            let area = &cells[(r + 1) * ncols + c + 1];
            let labels = if c == 0 {
                Some(&cells[(r + 1) * ncols])
            } else {
                None
            };
            self.panel(root, area, labels, p, ext)?;
        }
        Ok(())
    }
}

impl Bias {
    fn panel<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        area: &DrawingArea<DB, Shift>,
        labels: Option<&DrawingArea<DB, Shift>>,
        p: &Panel,
        ext: f64,
    ) -> Result<(), DrawError> {
        let n = self.configs.len();
        let (plot_area, legend_area) =
            area.split_vertically(CAPTION_H + n as u32 * self.row_h() + X_AXIS_H);
        let top = symexp(ext);
        let mut decades: Vec<f64> = Vec::new();
        let mut d = 10.0 * LINEAR;
        while d <= top * 1.0001 {
            decades.push(d);
            d *= 10.0;
        }
        // Labelled decades from the smallest up, at most three a side, so
        // that small biases read; every decade has a light grid line.
        let keep: Vec<f64> = if decades.len() <= 4 {
            decades.iter().take(3).copied().collect()
        } else {
            let step = decades.len().div_ceil(3);
            decades.iter().step_by(step).copied().collect()
        };
        let mut ticks: Vec<f64> = keep.iter().map(|v| -symlog(*v)).collect();
        ticks.push(0.0);
        ticks.extend(keep.iter().rev().map(|v| symlog(*v)));
        ticks.sort_by(f64::total_cmp);
        let mut minor: Vec<f64> = decades.iter().map(|v| -symlog(*v)).collect();
        minor.extend(decades.iter().map(|v| symlog(*v)));
        let rows: Vec<f64> = (0..n).map(|i| i as f64).collect();
        let scenes = match p.scenes.len() {
            1 => "1 scene".to_string(),
            k => format!("{k} scenes"),
        };
        let mut chart = ChartBuilder::on(&plot_area.margin(0, 0, 16, 28))
            .caption(format!("{} ({scenes})", p.group), style::text(TITLE))
            .x_label_area_size(X_AXIS_H - 8)
            .y_label_area_size(0)
            .build_cartesian_2d(
                style::Axis::linear(-ext, ext, ticks).with_light(minor),
                style::Axis::linear(-0.5, n as f64 - 0.5, rows),
            )?;
        let fmt = |t: &f64| {
            let v = symexp(*t);
            if v.abs() < LINEAR * 1e-6 {
                "0".into()
            } else {
                style::tick_label(v)
            }
        };
        chart
            .configure_mesh()
            .label_style(style::text(TICK))
            .axis_desc_style(style::text(LABEL))
            .x_desc("relative bias (fraction of truth)")
            .x_label_formatter(&fmt)
            .bold_line_style(style::GRID)
            .light_line_style(style::MINOR)
            .draw()?;
        // Zero.
        chart.draw_series(LineSeries::new(
            vec![(0.0, -0.5), (0.0, n as f64 - 0.5)],
            BLACK.stroke_width(1),
        ))?;
        let m = p.scenes.len().max(1) as f64;
        let spread = 0.7;
        for (row, marks) in p.rows.iter().enumerate() {
            let y0 = (n - 1 - row) as f64;
            for k in marks {
                let y = y0 + spread * ((k.scene as f64 + 0.5) / m - 0.5);
                let c = style::color(k.scene);
                let lo = clamp(symlog(k.bias - k.ci), ext);
                let hi = clamp(symlog(k.bias + k.ci), ext);
                let (a, b) = (chart.backend_coord(&(lo, y)), chart.backend_coord(&(hi, y)));
                root.draw(&PathElement::new(vec![a, b], c.stroke_width(2)))?;
                for e in [a, b] {
                    root.draw(&PathElement::new(
                        vec![(e.0, e.1 - 4), (e.0, e.1 + 4)],
                        c.stroke_width(2),
                    ))?;
                }
                let t = symlog(k.bias);
                let at = chart.backend_coord(&(clamp(t, ext), y));
                if t.abs() > ext {
                    // Beyond the axis: a triangle pointing off it.
                    let d = if t > 0.0 { 1 } else { -1 };
                    root.draw(&Polygon::new(
                        vec![
                            (at.0 + 8 * d, at.1),
                            (at.0 - 2 * d, at.1 - 7),
                            (at.0 - 2 * d, at.1 + 7),
                        ],
                        c.filled(),
                    ))?;
                    continue;
                }
                let significant = k.bias.abs() > k.ci;
                style::marker(root, at, style::Shape::of(k.scene), 5, c, significant)?;
            }
        }
        if let Some(l) = labels {
            let st = style::text_at(TICK, HPos::Right, VPos::Center);
            let (lw, _) = l.dim_in_pixel();
            for (row, cfg) in self.configs.iter().enumerate() {
                let y = chart.backend_coord(&(0.0, (n - 1 - row) as f64)).1 - l.get_base_pixel().1;
                l.draw_text(cfg, &st, (lw as i32 - 8, y))?;
            }
        }
        style::legend(&legend_area.margin(4, 0, 8, 0), &self.legend(p))?;
        Ok(())
    }
}

/// The bias chart: one panel per scene group with any relative bias.
pub fn charts(r: &Results) -> Result<Vec<Chart>, DrawError> {
    let configs = r.configs();
    let mut panels = Vec::new();
    for (group, scenes) in r.groups() {
        let mut rows = vec![Vec::new(); configs.len()];
        let mut any = false;
        for (j, scene) in scenes.iter().enumerate() {
            for c in r.cells.iter().filter(|c| &c.scene == scene && c.ran()) {
                let Some((bias, ci)) = c.worst_rel_bias() else {
                    continue;
                };
                if let Some(i) = configs.iter().position(|x| *x == c.config) {
                    rows[i].push(Mark { scene: j, bias, ci });
                    any = true;
                }
            }
        }
        if any {
            panels.push(Panel {
                group,
                scenes,
                rows,
            });
        }
    }
    if panels.is_empty() {
        return Ok(Vec::new());
    }
    let fig = Bias { configs, panels };
    Ok(vec![render(
        "bias",
        "Relative bias by scene group",
        format!(
            "Each marker is one scene under one configuration: the relative bias of its worst channel (the \
             one with the largest |bias|/truth), with the 95% interval t(0.975, n−1)·std/√n over that \
             channel's truth. Filled: the interval excludes 0; hollow: it includes 0. The axis is linear \
             within ±{} and logarithmic beyond; a triangle at its end is a bias beyond ±{}.",
            style::tick_label(LINEAR),
            style::tick_label(LIMIT)
        ),
        &fig,
    )?])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn symlog_round_trips() {
        for v in [-3.0, -1e-4, 0.0, 2e-3, 0.5, 40.0] {
            assert!((symexp(symlog(v)) - v).abs() <= 1e-12 * (1.0 + v.abs()));
        }
    }
}
