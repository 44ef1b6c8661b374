//! Stability: a grid of scenes (rows, by scene group) × configurations
//! (columns), each cell coloured by what happened: ok, a large error
//! (relative RMSE above [`LARGE_ERROR`], the threshold of stability.csv),
//! non-finite estimates, or rejected by the profile.
//!
//! When the directory has a stability.csv (a stability suite), its issues
//! add a state (negative radiance, transmittance outside [0, 1], or a
//! non-finite stop-rule variance) and its verdicts mark the cells: F where
//! POV-Ray does the same (faithful), M where the method cannot do better
//! (method-limit), ! where no note explains the issue (harness-defect).

use super::style::{self, LegendEntry, TICK};
use super::{render, Chart, DrawError, Figure};
use crate::report::data::{Results, Status};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};
use plotters::style::FontTransform;

/// The relative RMSE above which a cell counts as a large error; the
/// same threshold as stability.csv's `large-error` issue.
pub const LARGE_ERROR: f64 = crate::report::stability::LARGE_ERROR;

/// What happened in one cell.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum State {
    /// Finite estimates, relative RMSE at most [`LARGE_ERROR`] (or no
    /// relative error, where the truth is 0).
    Ok,
    /// Relative RMSE above [`LARGE_ERROR`].
    LargeError,
    /// Negative radiance, transmittance outside [0, 1] or a non-finite
    /// stop-rule variance (from stability.csv).
    Invalid,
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
            State::Invalid => RGBColor(194, 165, 207),
            State::NonFinite => RGBColor(215, 25, 28),
            State::Rejected => RGBColor(189, 189, 189),
            State::Absent => RGBColor(255, 255, 255),
        }
    }

    fn label(self) -> String {
        match self {
            State::Ok => "ok".into(),
            State::LargeError => format!(
                "large error (relative RMSE > {})",
                style::tick_label(LARGE_ERROR)
            ),
            State::Invalid => "negative, transmittance or stop-rule variance".into(),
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
    /// stability.csv's verdict marks, like `states` (empty without it).
    pub marks: Vec<Vec<Option<Mark>>>,
}

/// A stability.csv verdict other than ok.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mark {
    /// POV-Ray does the same.
    Faithful,
    /// The method cannot do better.
    MethodLimit,
    /// No note explains the issue.
    HarnessDefect,
}

impl Mark {
    fn of(verdict: &str) -> Option<Mark> {
        match verdict {
            "faithful" => Some(Mark::Faithful),
            "method-limit" => Some(Mark::MethodLimit),
            "harness-defect" => Some(Mark::HarnessDefect),
            _ => None,
        }
    }

    fn text(self) -> &'static str {
        match self {
            Mark::Faithful => "F",
            Mark::MethodLimit => "M",
            Mark::HarnessDefect => "!",
        }
    }

    fn label(self) -> &'static str {
        match self {
            Mark::Faithful => "POV-Ray does the same (faithful)",
            Mark::MethodLimit => "the method cannot do better (method-limit)",
            Mark::HarnessDefect => "no note explains it (harness-defect)",
        }
    }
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
        let mut states = vec![
            State::Ok,
            State::LargeError,
            State::NonFinite,
            State::Rejected,
        ];
        if !self.marks.is_empty() {
            states.insert(2, State::Invalid);
        }
        let mut v: Vec<LegendEntry> = states
            .into_iter()
            .map(|s| LegendEntry {
                label: format!("{} ({})", s.label(), self.count(s)),
                color: s.color(),
                shape: Some(style::Shape::Square),
                line: false,
                filled: true,
            })
            .collect();
        for m in [Mark::Faithful, Mark::MethodLimit, Mark::HarnessDefect] {
            let n = self
                .marks
                .iter()
                .flatten()
                .filter(|x| **x == Some(m))
                .count();
            if n > 0 {
                v.push(LegendEntry {
                    label: format!("{}: {} ({n})", m.text(), m.label()),
                    color: WHITE,
                    shape: None,
                    line: false,
                    filled: false,
                });
            }
        }
        v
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
        let mark_style = style::text_at(TICK, HPos::Center, VPos::Center);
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
                    if let Some(Some(m)) = self.marks.get(row).and_then(|r| r.get(j)) {
                        if *m == Mark::HarnessDefect {
                            root.draw(&Rectangle::new(
                                [(x + 2, y + 2), (x + CW as i32 - 2, y + CH as i32 - 2)],
                                BLACK.stroke_width(2),
                            ))?;
                        }
                        root.draw_text(
                            m.text(),
                            &mark_style,
                            (x + CW as i32 / 2, y + CH as i32 / 2),
                        )?;
                    }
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
    let verdicts: std::collections::HashMap<&str, &crate::report::data::StabilityRow> = r
        .stability
        .iter()
        .flatten()
        .map(|s| (s.cell.as_str(), s))
        .collect();
    let mut states = Vec::new();
    let mut marks = Vec::new();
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
                        let issues = verdicts.get(c.cell.as_str()).map(|v| &v.issues);
                        let has = |i: &str| issues.is_some_and(|v| v.iter().any(|x| x == i));
                        match c.status {
                            Status::Ok if has("nonfinite") => State::NonFinite,
                            Status::Ok
                                if has("negative")
                                    || has("transmittance")
                                    || has("va-nonfinite") =>
                            {
                                State::Invalid
                            }
                            Status::Ok if c.nonfinite > 0 => State::NonFinite,
                            Status::Ok if c.rel_rmse.is_some_and(|e| !e.is_finite()) => {
                                State::NonFinite
                            }
                            Status::Ok if c.rel_rmse.is_some_and(|e| e > LARGE_ERROR) => {
                                State::LargeError
                            }
                            Status::Ok => State::Ok,
                            _ => State::Rejected,
                        }
                    })
                    .collect(),
            );
            if !verdicts.is_empty() {
                marks.push(
                    configs
                        .iter()
                        .map(|cfg| {
                            let c = r.cells.iter().find(|c| &c.scene == s && &c.config == cfg)?;
                            Mark::of(&verdicts.get(c.cell.as_str())?.verdict)
                        })
                        .collect(),
                );
            }
        }
    }
    let fig = Stability {
        groups,
        configs,
        states,
        marks,
    };
    Ok(vec![render(
        "stability",
        "Stability grid",
        format!(
            "Every cell of the experiment: green is ok, orange a large error (relative RMSE of one ray's \
             estimate above {}, stability.csv's threshold), red non-finite estimates in some trial, grey \
             rejected by the profile (or failed). With a stability.csv, purple marks negative radiance, \
             transmittance outside [0, 1] or a non-finite stop-rule variance, and letters its verdicts: \
             F faithful to POV-Ray, M a limit of the method, ! a harness defect (framed). Rows are scenes \
             by scene group; columns are configurations.",
            style::tick_label(LARGE_ERROR)
        ),
        &fig,
    )?])
}
