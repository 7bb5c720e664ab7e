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
//!     ..Chart::default()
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
//! let chart = Chart { title: "t".into(), x_label: "x".into(), y_label: "y".into(), series: vec![Series::points("data", many)], ..Chart::default() };
//! let svg = mrr_report::svg(&chart, 640, 400).unwrap();
//! // (one more circle: the legend's marker)
//! assert!(svg.matches("<circle").count() <= mrr_report::MAX_POINTS + 1);
//! assert!(svg.len() < 2_000_000, "{} bytes", svg.len());
//! ```

pub mod experiment;
pub mod screening;
pub mod view3d;

/// HTML text escaping.
pub(crate) fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

use plotters::coord::ranged1d::ValueFormatter;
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

/// How a chart's axes map data to the page.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Axes {
    /// One metre (unit) is as long across as up: for spatial views.
    pub equal_aspect: bool,
    /// A logarithmic x axis, ticked in the quantity (not its log).
    pub log_x: bool,
    /// A logarithmic y axis.
    pub log_y: bool,
}

/// An x-y chart. Its legend is drawn beside the plot, never over the data.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Chart {
    /// Title.
    pub title: String,
    /// X axis label, with units.
    pub x_label: String,
    /// Y axis label, with units.
    pub y_label: String,
    /// Series, drawn in order.
    pub series: Vec<Series>,
    /// Axis scales.
    pub axes: Axes,
}

const COLORS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

/// Whether a point can be drawn on the chart's axes.
fn drawable(axes: Axes, (x, y): (f64, f64)) -> bool {
    x.is_finite() && y.is_finite() && (!axes.log_x || x > 0.0) && (!axes.log_y || y > 0.0)
}

/// A range padded by 5 % (multiplicatively on a log axis).
fn pad(a: f64, b: f64, log: bool) -> (f64, f64) {
    if log {
        let (la, lb) = (a.log10(), b.log10());
        let d = if lb > la { (lb - la) * 0.05 } else { 0.5 };
        (10f64.powf(la - d), 10f64.powf(lb + d))
    } else {
        let d = if b > a {
            (b - a) * 0.05
        } else {
            a.abs().max(1.0) * 0.05
        };
        (a - d, b + d)
    }
}

fn bounds(chart: &Chart) -> Option<((f64, f64), (f64, f64))> {
    let pts = chart
        .series
        .iter()
        .flat_map(|s| s.points.iter())
        .copied()
        .filter(|&p| drawable(chart.axes, p));
    let mut b: Option<((f64, f64), (f64, f64))> = None;
    for (x, y) in pts {
        b = Some(match b {
            None => ((x, x), (y, y)),
            Some(((x0, x1), (y0, y1))) => ((x0.min(x), x1.max(x)), (y0.min(y), y1.max(y))),
        });
    }
    b.map(|((x0, x1), (y0, y1))| (pad(x0, x1, chart.axes.log_x), pad(y0, y1, chart.axes.log_y)))
}

/// Widen the shorter of two linear ranges so that a unit is as long on
/// both axes of a `pw` x `ph` pixel plot.
pub(crate) fn equalise(
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
    pw: f64,
    ph: f64,
) -> ((f64, f64), (f64, f64)) {
    let scale = ((x1 - x0) / pw).max((y1 - y0) / ph);
    let widen = |a: f64, b: f64, px: f64| {
        let (m, h) = (0.5 * (a + b), 0.5 * scale * px);
        (m - h, m + h)
    };
    (widen(x0, x1, pw), widen(y0, y1, ph))
}

/// The most points of one series a chart draws; longer series are
/// decimated evenly (their extent still sets the axes).
pub const MAX_POINTS: usize = 4000;

/// Pixels of the legend column beside a plot.
pub const LEGEND_WIDTH: u32 = 150;
const MARGIN: u32 = 12;
const CAPTION: u32 = 30;
const X_AREA: u32 = 40;
const Y_AREA: u32 = 70;

/// Draw `chart` as an SVG document of `width` x `height` pixels, plus a
/// legend column of [`LEGEND_WIDTH`] to its right when a series has a label.
pub fn svg(chart: &Chart, width: u32, height: u32) -> Result<String, Error> {
    let err = |e: &dyn std::fmt::Display| Error::Draw {
        title: chart.title.clone(),
        message: e.to_string(),
    };
    let ((mut x0, mut x1), (mut y0, mut y1)) = bounds(chart).ok_or_else(|| Error::Empty {
        title: chart.title.clone(),
    })?;
    if chart.axes.equal_aspect && !chart.axes.log_x && !chart.axes.log_y {
        let pw = f64::from(width.saturating_sub(2 * MARGIN + Y_AREA).max(1));
        let ph = f64::from(height.saturating_sub(2 * MARGIN + CAPTION + X_AREA).max(1));
        ((x0, x1), (y0, y1)) = equalise((x0, x1), (y0, y1), pw, ph);
    }
    let legend = chart.series.iter().any(|s| !s.label.is_empty());
    let total = width + if legend { LEGEND_WIDTH } else { 0 };
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (total, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let (plot, side) = root.split_horizontally(width);
        let mut b = ChartBuilder::on(&plot);
        b.caption(&chart.title, ("sans-serif", 18))
            .margin(MARGIN)
            .x_label_area_size(X_AREA)
            .y_label_area_size(Y_AREA);
        let drawn = match (chart.axes.log_x, chart.axes.log_y) {
            (false, false) => draw(b.build_cartesian_2d(x0..x1, y0..y1), chart),
            (true, false) => draw(b.build_cartesian_2d((x0..x1).log_scale(), y0..y1), chart),
            (false, true) => draw(b.build_cartesian_2d(x0..x1, (y0..y1).log_scale()), chart),
            (true, true) => draw(
                b.build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale()),
                chart,
            ),
        };
        drawn.map_err(|e| err(&e))?;
        if legend {
            for (k, s) in chart.series.iter().enumerate() {
                let color = COLORS[k % COLORS.len()];
                let y = (MARGIN + CAPTION) as i32 + 18 * k as i32;
                match s.style {
                    Style::Line => side.draw(&PathElement::new(
                        vec![(4, y), (22, y)],
                        color.stroke_width(2),
                    )),
                    Style::Points => side.draw(&Circle::new((13, y), 3, color.filled())),
                }
                .map_err(|e| err(&e))?;
                side.draw(&Text::new(
                    s.label.clone(),
                    (28, y - 6),
                    ("sans-serif", 12).into_font(),
                ))
                .map_err(|e| err(&e))?;
            }
        }
        root.present().map_err(|e| err(&e))?;
    }
    Ok(out)
}

type Built<'a, X, Y> = Result<
    ChartContext<'a, SVGBackend<'a>, Cartesian2d<X, Y>>,
    DrawingAreaErrorKind<<SVGBackend<'a> as DrawingBackend>::ErrorType>,
>;

/// The mesh and the series of `chart` on built axes.
fn draw<'a, X, Y>(c: Built<'a, X, Y>, chart: &Chart) -> Result<(), String>
where
    X: Ranged<ValueType = f64> + ValueFormatter<f64>,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let mut c = c.map_err(|e| e.to_string())?;
    c.configure_mesh()
        .x_desc(&chart.x_label)
        .y_desc(&chart.y_label)
        .draw()
        .map_err(|e| e.to_string())?;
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
            .filter(|&p| drawable(chart.axes, p));
        match s.style {
            Style::Line => c
                .draw_series(LineSeries::new(finite, color.stroke_width(2)))
                .map(|_| ()),
            Style::Points => c
                .draw_series(finite.map(|p| Circle::new(p, 2, color.filled())))
                .map(|_| ()),
        }
        .map_err(|e| e.to_string())?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_aspect_gives_both_axes_the_same_metres_per_pixel() {
        let ((x0, x1), (y0, y1)) = equalise((0.0, 1.0), (0.0, 12.0), 300.0, 200.0);
        assert!(((x1 - x0) / 300.0 - (y1 - y0) / 200.0).abs() < 1e-12);
        assert!(
            x0 <= 0.0 && x1 >= 1.0 && y0 <= 0.0 && y1 >= 12.0,
            "data still inside"
        );
        assert!(((x0 + x1) / 2.0 - 0.5).abs() < 1e-12, "centred");
    }

    #[test]
    fn log_axes_are_ticked_in_the_quantity_and_the_legend_sits_beside_the_plot() {
        let chart = Chart {
            title: "sweep".into(),
            x_label: "rate (Hz)".into(),
            y_label: "MSE (deg^2)".into(),
            series: vec![Series::line(
                "a",
                vec![(50.0, 0.01), (100.0, 0.1), (1000.0, 3.0)],
            )],
            axes: Axes {
                log_x: true,
                log_y: true,
                ..Axes::default()
            },
        };
        let s = svg(&chart, 400, 300).unwrap();
        // Tick labels in Hz (100, 1000), not their logs (2, 3).
        assert!(s.contains("\n100.0\n") && s.contains("\n1000.0\n"), "{s}");
        assert!(!s.contains("\n2.0\n") && !s.contains("\n3.0\n"), "{s}");
        assert!(
            s.contains("width=\"550\""),
            "the legend column widens the figure"
        );
        // The legend's text is right of the plot area.
        let at = s.find("\na\n</text>").unwrap();
        let x: f64 = s[..at]
            .rsplit("<text x=\"")
            .next()
            .unwrap()
            .split('"')
            .next()
            .unwrap()
            .parse()
            .unwrap();
        assert!(x > 400.0, "legend text at x = {x}");
    }
}
