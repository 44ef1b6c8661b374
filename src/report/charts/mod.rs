//! The report's charts, drawn with plotters from [`super::data`] structs.
//! Every chart is rendered twice from one drawing function: as SVG (text
//! left to the viewer, in a generic font family) and as PNG (text drawn
//! with the embedded font, so no system font is needed).
//!
//! One module per chart kind. Each has a function from the loaded results
//! to the charts that the data supports (none when it supports none):
//! [`error_vs_time`] is drawn for every run (with sweeps as curves),
//! [`error_vs_samples`] needs sweeps, [`samples`]
//! needs configurations whose sample count adapts, [`calibration`] needs
//! coverage.csv or stoprule.csv.

pub mod bias;
pub mod calibration;
pub mod canonical;
pub mod error_vs_samples;
pub mod error_vs_time;
pub mod glyphs;
pub mod samples;
pub mod scatter;
pub mod stability;
pub mod style;
mod tradeoff;
pub use tradeoff::pareto;

use super::data::Results;
use plotters::coord::Shift;
use plotters::prelude::*;

/// A drawing failure (a backend or font error), as text.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("drawing a chart: {0}")]
pub struct DrawError(pub String);

impl<E: std::error::Error + Send + Sync> From<DrawingAreaErrorKind<E>> for DrawError {
    fn from(e: DrawingAreaErrorKind<E>) -> Self {
        DrawError(e.to_string())
    }
}

/// Something that draws itself onto a canvas of a fixed size.
pub trait Figure {
    /// Canvas size in pixels.
    fn size(&self) -> (u32, u32);
    /// Draws onto `root`, the whole canvas, already filled white.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError>;
}

/// A rendered chart.
#[derive(Clone, Debug)]
pub struct Chart {
    /// The file stem: the chart is written as NAME.svg and NAME.png.
    pub name: String,
    /// A one-line title for the report.
    pub title: String,
    /// What the chart shows, for the report's caption.
    pub caption: String,
    /// Width and height in pixels.
    pub size: (u32, u32),
    /// The SVG document.
    pub svg: String,
    /// The PNG file.
    pub png: Vec<u8>,
}

/// Renders `fig` as SVG and PNG.
pub fn render<F: Figure>(
    name: impl Into<String>,
    title: impl Into<String>,
    caption: impl Into<String>,
    fig: &F,
) -> Result<Chart, DrawError> {
    style::register_font();
    let (w, h) = fig.size();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
        root.fill(&WHITE)?;
        fig.draw(&root)?;
        root.present()?;
    }
    let mut rgb = vec![255u8; w as usize * h as usize * 3];
    {
        let root =
            glyphs::GlyphFix(BitMapBackend::with_buffer(&mut rgb, (w, h))).into_drawing_area();
        root.fill(&WHITE)?;
        fig.draw(&root)?;
        root.present()?;
    }
    Ok(Chart {
        name: name.into(),
        title: title.into(),
        caption: caption.into(),
        size: (w, h),
        svg: svg_font_sizes(&svg),
        png: encode_png(&rgb, w, h)?,
    })
}

/// Rewrites the SVG's `font-size` attributes to the em size that the PNG
/// draws. plotters writes size/1.24, but ab_glyph (the PNG) scales the
/// font so that ascender − descender is `size`, which for Noto Sans is a
/// smaller em; with the page's embedded Noto Sans the SVG text would come
/// out 10% wider than the layout planned for, and overlap.
fn svg_font_sizes(svg: &str) -> String {
    let em_per_size = glyphs::em_per_size() * 1.24;
    let key = "font-size=\"";
    let mut out = String::with_capacity(svg.len());
    let mut rest = svg;
    while let Some(i) = rest.find(key) {
        let (head, tail) = rest.split_at(i + key.len());
        out.push_str(head);
        let end = tail.find('"').unwrap_or(0);
        match tail[..end].parse::<f64>() {
            Ok(v) => out.push_str(&format!("{:.2}", v * em_per_size)),
            Err(_) => out.push_str(&tail[..end]),
        }
        rest = &tail[end..];
    }
    out.push_str(rest);
    out
}

/// Encodes an 8-bit RGB buffer as PNG.
fn encode_png(rgb: &[u8], w: u32, h: u32) -> Result<Vec<u8>, DrawError> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_compression(png::Compression::Fast);
        let mut wr = enc
            .write_header()
            .map_err(|e| DrawError(format!("PNG: {e}")))?;
        wr.write_image_data(rgb)
            .map_err(|e| DrawError(format!("PNG: {e}")))?;
        wr.finish().map_err(|e| DrawError(format!("PNG: {e}")))?;
    }
    Ok(out)
}

/// Every chart the results support, in report order.
pub fn all(r: &Results) -> Result<Vec<Chart>, DrawError> {
    all_with(r, &|| {})
}

/// The chart kinds [`all_with`] draws, one `tick` each.
pub const KINDS: u64 = 7;

/// One chart kind: the charts the data supports.
type Kind = fn(&Results) -> Result<Vec<Chart>, DrawError>;

/// [`all`], calling `tick` after each of the [`KINDS`] chart kinds (for a
/// progress bar).
pub fn all_with(r: &Results, tick: &dyn Fn()) -> Result<Vec<Chart>, DrawError> {
    let kinds: [Kind; KINDS as usize] = [
        error_vs_time::charts,
        error_vs_samples::charts,
        bias::charts,
        samples::charts,
        stability::charts,
        calibration::charts,
        canonical::charts,
    ];
    let mut out = Vec::new();
    for kind in kinds {
        out.extend(kind(r)?);
        tick();
    }
    Ok(out)
}

/// True for the file name of a chart this module draws (NAME.svg or
/// NAME.png of a chart kind), which a later report may replace or remove.
pub fn is_chart_file(file: &str) -> bool {
    let Some(stem) = file
        .strip_suffix(".svg")
        .or_else(|| file.strip_suffix(".png"))
    else {
        return false;
    };
    [
        "bias",
        "samples",
        "stability",
        "coverage",
        "stoprule",
        "stoprule-capped",
    ]
    .contains(&stem)
        || stem.starts_with("error-vs-time-")
        || stem.starts_with("error-vs-samples-")
        || stem.starts_with("canonical-")
}

/// A file-name-safe form of `s` (letters, digits, `-`, `_`).
pub fn slug(s: &str) -> String {
    let t: String = s
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c.to_ascii_lowercase()
            } else {
                '-'
            }
        })
        .collect();
    if t.is_empty() {
        "x".into()
    } else {
        t
    }
}
