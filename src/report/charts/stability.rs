//! Stability: a grid of scenes (rows, by scene group) × configurations
//! (columns), each cell coloured by what happened: ok, a large error
//! (relative RMSE at least [`LARGE_ERROR`]), non-finite estimates, or
//! rejected by the profile.

use super::style::{self, LegendEntry, TICK};
use super::{render, Chart, DrawError, Figure};
use crate::report::data::{Results, Status};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};
use plotters::style::FontTransform;

/// A relative RMSE from which a cell counts as a large error: the typical
/// estimate is off by as much as the value itself.
pub const LARGE_ERROR: f64 = 1.0;

/// What happened in one cell.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum State {
    /// Finite estimates, relative RMSE below [`LARGE_ERROR`] (or no
    /// relative error, where the truth is 0).
    Ok,
    /// Relative RMSE at least [`LARGE_ERROR`].
    LargeError,
    /// Some trials gave a non-finite estimate.
    NonFinite,
    /// Rejected by the profile, or failed.
    Rejected,
    /// No such cell.
    Absent,
}

impl State {
    fn color(self) -> RGBColor {
        match self {
            State::Ok => RGBColor(166, 219, 160),
            State::LargeError => RGBColor(253, 174, 97),
            State::NonFinite => RGBColor(215, 25, 28),
            State::Rejected => RGBColor(189, 189, 189),
            State::Absent => RGBColor(255, 255, 255),
        }
    }

    fn label(self) -> String {
        match self {
            State::Ok => "ok".into(),
            State::LargeError => format!(
                "large error (relative RMSE ≥ {})",
                style::tick_label(LARGE_ERROR)
            ),
            State::NonFinite => "non-finite estimates".into(),
            State::Rejected => "rejected or failed".into(),
            State::Absent => "not run".into(),
        }
    }
}

/// The grid.
#[derive(Clone, Debug, PartialEq)]
pub struct Stability {
    /// Row groups: (group, scenes), top to bottom.
    pub groups: Vec<(String, Vec<String>)>,
    /// Column labels.
    pub configs: Vec<String>,
    /// States, one row per scene (groups flattened), one entry per
    /// configuration.
    pub states: Vec<Vec<State>>,
}

const CW: u32 = 30;
const CH: u32 = 26;
const HEAD_H: u32 = 52;
const LEGEND_H: u32 = 44;

impl Stability {
    fn count(&self, s: State) -> usize {
        self.states.iter().flatten().filter(|x| **x == s).count()
    }

    fn entries(&self) -> Vec<LegendEntry> {
        [
            State::Ok,
            State::LargeError,
            State::NonFinite,
            State::Rejected,
        ]
        .into_iter()
        .map(|s| LegendEntry {
            label: format!("{} ({})", s.label(), self.count(s)),
            color: s.color(),
            shape: Some(style::Shape::Square),
            line: false,
            filled: true,
        })
        .collect()
    }

    fn group_w(&self) -> u32 {
        self.groups
            .iter()
            .map(|(g, _)| style::text_width(g, TICK))
            .max()
            .unwrap_or(0)
            + 24
    }

    fn scene_w(&self) -> u32 {
        self.groups
            .iter()
            .flat_map(|(_, s)| s.iter())
            .map(|s| style::text_width(s, TICK))
            .max()
            .unwrap_or(0)
            + 16
    }

    fn header_h(&self) -> u32 {
        self.configs
            .iter()
            .map(|c| style::text_width(c, TICK))
            .max()
            .unwrap_or(0)
            + 16
    }

    fn grid_w(&self) -> u32 {
        self.configs.len() as u32 * CW
    }

    fn legend_h(&self) -> u32 {
        style::legend_height(&self.entries(), self.size().0.saturating_sub(16)).max(LEGEND_H)
    }

    fn width(&self) -> u32 {
        let body = self.group_w() + self.scene_w() + self.grid_w() + 40;
        let legend: u32 = self
            .entries()
            .iter()
            .map(|e| style::text_width(&e.label, TICK) + 80)
            .max()
            .unwrap_or(0);
        body.max(legend)
            .max(style::text_width(TITLE, style::HEAD) + 40)
    }
}

const TITLE: &str = "Stability: scenes × configurations";

impl Figure for Stability {
    fn size(&self) -> (u32, u32) {
        let w = self.width();
        let rows: usize = self.groups.iter().map(|(_, s)| s.len()).sum();
        let legend = style::legend_height(&self.entries(), w.saturating_sub(16)).max(LEGEND_H);
        (w, HEAD_H + self.header_h() + rows as u32 * CH + 16 + legend)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError> {
        let (w, h) = root.dim_in_pixel();
        root.draw_text(
            TITLE,
            &style::text_at(style::HEAD, HPos::Center, VPos::Center),
            (w as i32 / 2, HEAD_H as i32 / 2),
        )?;
        let x0 = (self.group_w() + self.scene_w()) as i32 + 8;
        let y0 = (HEAD_H + self.header_h()) as i32;
        // Column labels, reading upwards.
        let col_style =
            style::text_at(TICK, HPos::Left, VPos::Center).transform(FontTransform::Rotate270);
        for (j, c) in self.configs.iter().enumerate() {
            let x = x0 + j as i32 * CW as i32 + CW as i32 / 2;
            root.draw_text(c, &col_style, (x, y0 - 8))?;
        }
        let scene_style = style::text_at(TICK, HPos::Right, VPos::Center);
        let group_style = style::text_at(TICK, HPos::Left, VPos::Center);
        let mut row = 0usize;
        for (g, scenes) in &self.groups {
            let top = y0 + row as i32 * CH as i32;
            let bottom = top + scenes.len() as i32 * CH as i32;
            root.draw(&PathElement::new(
                vec![(8, top), (x0 + self.grid_w() as i32, top)],
                RGBColor(120, 120, 120).stroke_width(1),
            ))?;
            root.draw_text(g, &group_style, (8, (top + bottom) / 2))?;
            for s in scenes {
                let y = y0 + row as i32 * CH as i32;
                root.draw_text(s, &scene_style, (x0 - 8, y + CH as i32 / 2))?;
                for (j, st) in self.states[row].iter().enumerate() {
                    let x = x0 + j as i32 * CW as i32;
                    root.draw(&Rectangle::new(
                        [(x + 1, y + 1), (x + CW as i32 - 1, y + CH as i32 - 1)],
                        st.color().filled(),
                    ))?;
                }
                row += 1;
            }
        }
        let lh = self.legend_h();
        let legend = root.margin(h - lh, 0, 8, 8);
        style::legend(&legend, &self.entries())?;
        Ok(())
    }
}

/// The stability grid of every scene and configuration.
pub fn charts(r: &Results) -> Result<Vec<Chart>, DrawError> {
    if r.cells.is_empty() {
        return Ok(Vec::new());
    }
    let groups = r.groups();
    let configs = r.configs();
    let mut states = Vec::new();
    for (_, scenes) in &groups {
        for s in scenes {
            states.push(
                configs
                    .iter()
                    .map(|cfg| {
                        let Some(c) = r.cells.iter().find(|c| &c.scene == s && &c.config == cfg)
                        else {
                            return State::Absent;
                        };
                        match c.status {
                            Status::Ok if c.nonfinite > 0 => State::NonFinite,
                            Status::Ok if c.rel_rmse.is_some_and(|e| !e.is_finite()) => {
                                State::NonFinite
                            }
                            Status::Ok if c.rel_rmse.is_some_and(|e| e >= LARGE_ERROR) => {
                                State::LargeError
                            }
                            Status::Ok => State::Ok,
                            _ => State::Rejected,
                        }
                    })
                    .collect(),
            );
        }
    }
    let fig = Stability {
        groups,
        configs,
        states,
    };
    Ok(vec![render(
        "stability",
        "Stability grid",
        format!(
            "Every cell of the experiment: green is ok, orange a large error (relative RMSE of one ray's \
             estimate at least {}), red non-finite estimates in some trial, grey rejected by the profile \
             (or failed). Rows are scenes by scene group; columns are configurations.",
            style::tick_label(LARGE_ERROR)
        ),
        &fig,
    )?])
}
