//! Rendering of results: SVG charts through plotters' SVG backend (text as
//! SVG `<text>`, so no font files are needed at build or view time), the
//! screening report ([`screening`]) and the experiment report
//! ([`experiment`]), returned as strings for the CLI to write. This crate
//! draws what it is given; it computes no results.
//!
//! ```
//! use mrr_report::{Chart, Series};
//! let chart = Chart {
//!     title: "flexspline stiffness".into(),
//!     x_label: "torsion (rad)".into(),
//!     y_label: "torque (N m)".into(),
//!     series: vec![Series::points("data", vec![(0.0, 0.0), (0.01, 400.0)]), Series::line("fit", vec![(0.0, 0.0), (0.01, 400.0)])],
//! };
//! let svg = mrr_report::svg(&chart, 640, 400).unwrap();
//! assert!(svg.starts_with("<svg") && svg.contains("flexspline stiffness"));
//! ```
//!
//! A series of any length draws at most [`MAX_POINTS`] points:
//!
//! ```
//! use mrr_report::{Chart, Series};
//! let many: Vec<(f64, f64)> = (0..1_000_000).map(|i| (i as f64, (i as f64).sin())).collect();
//! let chart = Chart { title: "t".into(), x_label: "x".into(), y_label: "y".into(), series: vec![Series::points("data", many)] };
//! let svg = mrr_report::svg(&chart, 640, 400).unwrap();
//! assert!(svg.matches("<circle").count() <= mrr_report::MAX_POINTS);
//! assert!(svg.len() < 2_000_000, "{} bytes", svg.len());
//! ```

pub mod experiment;
pub mod screening;

/// HTML text escaping.
pub(crate) fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

use plotters::prelude::*;

/// Why a chart could not be drawn.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// plotters failed.
    #[error("cannot draw chart `{title}`: {message}")]
    Draw {
        /// Chart title.
        title: String,
        /// plotters' message.
        message: String,
    },
    /// No finite point to draw.
    #[error("chart `{title}` has no finite points")]
    Empty {
        /// Chart title.
        title: String,
    },
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// A polyline.
    Line,
    /// Dots.
    Points,
}

/// One data series.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// `(x, y)` points.
    pub points: Vec<(f64, f64)>,
    /// Drawing style.
    pub style: Style,
}

impl Series {
    /// A line series.
    pub fn line(label: &str, points: Vec<(f64, f64)>) -> Self {
        Series {
            label: label.into(),
            points,
            style: Style::Line,
        }
    }
    /// A scatter series.
    pub fn points(label: &str, points: Vec<(f64, f64)>) -> Self {
        Series {
            label: label.into(),
            points,
            style: Style::Points,
        }
    }
}

/// An x-y chart.
#[derive(Debug, Clone, PartialEq)]
pub struct Chart {
    /// Title.
    pub title: String,
    /// X axis label, with units.
    pub x_label: String,
    /// Y axis label, with units.
    pub y_label: String,
    /// Series, drawn in order.
    pub series: Vec<Series>,
}

const COLORS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

fn bounds(chart: &Chart) -> Option<((f64, f64), (f64, f64))> {
    let pts = chart
        .series
        .iter()
        .flat_map(|s| s.points.iter())
        .filter(|(x, y)| x.is_finite() && y.is_finite());
    let mut b: Option<((f64, f64), (f64, f64))> = None;
    for &(x, y) in pts {
        b = Some(match b {
            None => ((x, x), (y, y)),
            Some(((x0, x1), (y0, y1))) => ((x0.min(x), x1.max(x)), (y0.min(y), y1.max(y))),
        });
    }
    b.map(|((x0, x1), (y0, y1))| {
        let pad = |a: f64, b: f64| {
            let d = if b > a {
                (b - a) * 0.05
            } else {
                a.abs().max(1.0) * 0.05
            };
            (a - d, b + d)
        };
        (pad(x0, x1), pad(y0, y1))
    })
}

/// The most points of one series a chart draws; longer series are
/// decimated evenly (their extent still sets the axes).
pub const MAX_POINTS: usize = 4000;

/// Draw `chart` as an SVG document of `width` x `height` pixels.
pub fn svg(chart: &Chart, width: u32, height: u32) -> Result<String, Error> {
    let err = |e: &dyn std::fmt::Display| Error::Draw {
        title: chart.title.clone(),
        message: e.to_string(),
    };
    let ((x0, x1), (y0, y1)) = bounds(chart).ok_or_else(|| Error::Empty {
        title: chart.title.clone(),
    })?;
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let mut c = ChartBuilder::on(&root)
            .caption(&chart.title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| err(&e))?;
        c.configure_mesh()
            .x_desc(&chart.x_label)
            .y_desc(&chart.y_label)
            .draw()
            .map_err(|e| err(&e))?;
        for (k, s) in chart.series.iter().enumerate() {
            let color = COLORS[k % COLORS.len()];
            // More points than pixels across draw nothing more: every
            // stride-th, so a chart of millions of samples stays small.
            let stride = s.points.len().div_ceil(MAX_POINTS).max(1);
            let finite = s
                .points
                .iter()
                .step_by(stride)
                .copied()
                .filter(|(x, y)| x.is_finite() && y.is_finite());
            let drawn = match s.style {
                Style::Line => c
                    .draw_series(LineSeries::new(finite, color.stroke_width(2)))
                    .map_err(|e| err(&e))?,
                Style::Points => c
                    .draw_series(finite.map(|p| Circle::new(p, 2, color.filled())))
                    .map_err(|e| err(&e))?,
            };
            drawn.label(s.label.clone()).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 16, y)], color.stroke_width(2))
            });
        }
        c.configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(|e| err(&e))?;
        root.present().map_err(|e| err(&e))?;
    }
    Ok(out)
}
