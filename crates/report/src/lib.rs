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

pub mod axis;
pub mod experiment;
pub mod screening;
pub mod view3d;

use std::fmt::{self, Write as _};

/// The size of chart text in the SVG, px: tick labels, axis names,
/// legends. Nothing in a report is drawn smaller.
pub const TEXT_PX: f64 = 12.5;
/// The size of chart titles in the SVG, px.
pub const TITLE_PX: f64 = 15.0;

/// The plotters font that the SVG backend writes as `font-size="px"`: it
/// divides a font's size by 1.24.
pub(crate) fn font(px: f64) -> FontDesc<'static> {
    ("sans-serif", px * 1.24).into_font()
}

/// A number as `format!` prints an `f64`, except that one that rounds to
/// zero at the precision asked prints without a minus sign. Width and
/// alignment apply as to numbers (right-aligned unless asked otherwise).
///
/// ```
/// use mrr_report::Rounded;
/// assert_eq!(format!("{:.2}", Rounded(-0.004)), "0.00");
/// assert_eq!(format!("{:.2}", Rounded(-0.006)), "-0.01");
/// assert_eq!(format!("{:>7.3}|{:<6.1}|", Rounded(-1e-9), Rounded(-0.04)), "  0.000|0.0   |");
/// assert_eq!(format!("{}", Rounded(-0.0)), "0");
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rounded(pub f64);

impl fmt::Display for Rounded {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = match f.precision() {
            Some(p) => format!("{:.p$}", self.0),
            None => self.0.to_string(),
        };
        let s = match s.strip_prefix('-') {
            Some(rest) if rest.bytes().all(|b| b == b'0' || b == b'.') => rest.to_owned(),
            _ => s,
        };
        let pad = f.width().unwrap_or(0).saturating_sub(s.chars().count());
        let (left, right) = match f.align() {
            Some(fmt::Alignment::Left) => (0, pad),
            Some(fmt::Alignment::Center) => (pad / 2, pad - pad / 2),
            _ => (pad, 0),
        };
        let fill = f.fill();
        for _ in 0..left {
            f.write_char(fill)?;
        }
        f.write_str(&s)?;
        for _ in 0..right {
            f.write_char(fill)?;
        }
        Ok(())
    }
}

/// HTML text escaping.
pub(crate) fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

use axis::Axis;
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
    /// A polyline with a dot at each point: a series of one point shows.
    LinePoints,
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
    /// A polyline with its points marked.
    pub fn line_points(label: &str, points: Vec<(f64, f64)>) -> Self {
        Series {
            label: label.into(),
            points,
            style: Style::LinePoints,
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
    let pw = f64::from(width.saturating_sub(2 * MARGIN + Y_AREA).max(1));
    let ph = f64::from(height.saturating_sub(2 * MARGIN + CAPTION + X_AREA).max(1));
    if chart.axes.equal_aspect && !chart.axes.log_x && !chart.axes.log_y {
        ((x0, x1), (y0, y1)) = equalise((x0, x1), (y0, y1), pw, ph);
    }
    let xa = Axis::new(x0, x1, chart.axes.log_x, pw, true);
    let ya = Axis::new(y0, y1, chart.axes.log_y, ph, false);
    let legend = chart.series.iter().any(|s| !s.label.is_empty());
    let total = width + if legend { LEGEND_WIDTH } else { 0 };
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (total, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let (plot, side) = root.split_horizontally(width);
        let mut b = ChartBuilder::on(&plot);
        b.caption(&chart.title, font(TITLE_PX))
            .margin(MARGIN)
            .x_label_area_size(X_AREA)
            .y_label_area_size(Y_AREA);
        draw(b.build_cartesian_2d(xa, ya), chart).map_err(|e| err(&e))?;
        if legend {
            for (k, s) in chart.series.iter().enumerate() {
                let color = COLORS[k % COLORS.len()];
                let y = (MARGIN + CAPTION) as i32 + 20 * k as i32;
                if s.style != Style::Points {
                    side.draw(&PathElement::new(
                        vec![(4, y), (22, y)],
                        color.stroke_width(2),
                    ))
                    .map_err(|e| err(&e))?;
                }
                if s.style != Style::Line {
                    side.draw(&Circle::new((13, y), 3, color.filled()))
                        .map_err(|e| err(&e))?;
                }
                side.draw(&Text::new(s.label.clone(), (28, y - 7), font(TEXT_PX)))
                    .map_err(|e| err(&e))?;
            }
        }
        root.present().map_err(|e| err(&e))?;
    }
    Ok(out)
}

type Built<'a> = Result<
    ChartContext<'a, SVGBackend<'a>, Cartesian2d<Axis, Axis>>,
    DrawingAreaErrorKind<<SVGBackend<'a> as DrawingBackend>::ErrorType>,
>;

/// The mesh and the series of `chart` on built axes.
fn draw(c: Built<'_>, chart: &Chart) -> Result<(), String> {
    let mut c = c.map_err(|e| e.to_string())?;
    c.configure_mesh()
        .label_style(font(TEXT_PX))
        .axis_desc_style(font(TEXT_PX))
        .x_desc(&chart.x_label)
        .y_desc(&chart.y_label)
        .draw()
        .map_err(|e| e.to_string())?;
    for (k, s) in chart.series.iter().enumerate() {
        let color = COLORS[k % COLORS.len()];
        // More points than pixels across draw nothing more: every
        // stride-th, so a chart of millions of samples stays small.
        let stride = s.points.len().div_ceil(MAX_POINTS).max(1);
        let finite = || {
            s.points
                .iter()
                .step_by(stride)
                .copied()
                .filter(|&p| drawable(chart.axes, p))
        };
        if s.style != Style::Points {
            c.draw_series(LineSeries::new(finite(), color.stroke_width(2)))
                .map_err(|e| e.to_string())?;
        }
        if s.style != Style::Line {
            c.draw_series(finite().map(|p| Circle::new(p, 2, color.filled())))
                .map_err(|e| e.to_string())?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A `<text>` element of an SVG: where it is, its size and anchor.
    #[derive(Debug)]
    struct Text<'a> {
        x: f64,
        y: f64,
        size: f64,
        anchor: &'a str,
        text: &'a str,
    }

    fn attr<'a>(tag: &'a str, name: &str) -> &'a str {
        let key = format!(" {name}=\"");
        tag.split_once(&key)
            .and_then(|(_, rest)| rest.split('"').next())
            .unwrap_or("")
    }

    /// Every text element of `svg`, read from the markup.
    fn texts(svg: &str) -> Vec<Text<'_>> {
        svg.split("<text")
            .skip(1)
            .map(|t| {
                let (tag, rest) = t.split_once('>').unwrap();
                Text {
                    x: attr(tag, "x").parse().unwrap(),
                    y: attr(tag, "y").parse().unwrap(),
                    size: attr(tag, "font-size").parse().unwrap(),
                    anchor: attr(tag, "text-anchor"),
                    text: rest.split("</text>").next().unwrap().trim(),
                }
            })
            .collect()
    }

    /// The charts of a report, each of its kinds: the rate sweep (log-log,
    /// 50 to 1000 Hz), a trace, an equal-aspect skeleton about zero.
    fn charts() -> Vec<(Chart, u32, u32)> {
        let rates = [50.0, 100.0, 250.0, 500.0, 1000.0];
        let sweep = Chart {
            title: "MSE against control rate".into(),
            x_label: "control rate (Hz)".into(),
            y_label: "MSE (deg^2)".into(),
            series: (0..3)
                .map(|j| {
                    Series::line_points(
                        &format!("PID joint {j}"),
                        rates
                            .iter()
                            .map(|&r| (r, 0.004 * f64::from(j + 1) * 1000.0 / r))
                            .collect(),
                    )
                })
                .collect(),
            axes: Axes {
                log_x: true,
                log_y: true,
                ..Axes::default()
            },
        };
        let trace = Chart {
            title: "position error".into(),
            x_label: "time (s)".into(),
            y_label: "error (deg)".into(),
            series: vec![Series::line(
                "0 kg",
                (0..2000)
                    .map(|k| {
                        let t = f64::from(k) * 0.01;
                        (t, 0.3 * (t * 1.3).sin() - 1e-4)
                    })
                    .collect(),
            )],
            ..Chart::default()
        };
        let skeleton = Chart {
            title: "front (x-z)".into(),
            x_label: "x (m)".into(),
            y_label: "z (m)".into(),
            series: vec![Series::line(
                "chain",
                vec![(-0.0004, 0.0), (-0.15, 0.765), (0.3, 1.4)],
            )],
            axes: Axes {
                equal_aspect: true,
                ..Axes::default()
            },
        };
        vec![(sweep, 720, 360), (trace, 720, 360), (skeleton, 320, 300)]
    }

    #[test]
    fn every_text_is_at_least_12_px() {
        for (c, w, h) in charts() {
            let s = svg(&c, w, h).unwrap();
            let t = texts(&s);
            assert!(t.len() > 5, "{}", c.title);
            for t in t {
                assert!(t.size >= 12.0, "{}: {t:?}", c.title);
            }
        }
    }

    #[test]
    fn no_two_tick_labels_overlap_and_none_is_minus_zero() {
        for (c, w, h) in charts() {
            let s = svg(&c, w, h).unwrap();
            let t = texts(&s);
            // x ticks: centred labels on one row; y ticks: right-aligned
            // labels in one column. Digits are at most 0.6 em wide.
            let mut rows: std::collections::BTreeMap<i64, Vec<&Text<'_>>> = Default::default();
            let mut cols: std::collections::BTreeMap<i64, Vec<&Text<'_>>> = Default::default();
            for t in &t {
                match t.anchor {
                    "middle" => rows.entry(t.y as i64).or_default().push(t),
                    "end" => cols.entry(t.x as i64).or_default().push(t),
                    _ => {}
                }
                let zero = t
                    .text
                    .trim_start_matches('-')
                    .trim_matches(|c| c == '0' || c == '.');
                assert!(
                    !(t.text.starts_with('-') && zero.is_empty()),
                    "{}: {t:?}",
                    c.title
                );
            }
            let mut xs = 0;
            for row in rows.values_mut().filter(|r| r.len() > 1) {
                row.sort_by(|a, b| a.x.total_cmp(&b.x));
                for p in row.windows(2) {
                    let half = |t: &Text<'_>| 0.3 * t.size * t.text.chars().count() as f64;
                    assert!(
                        p[1].x - p[0].x >= half(p[0]) + half(p[1]),
                        "{}: {:?} and {:?} overlap",
                        c.title,
                        p[0],
                        p[1]
                    );
                    xs += 1;
                }
            }
            let mut ys = 0;
            for col in cols.values_mut().filter(|r| r.len() > 1) {
                col.sort_by(|a, b| a.y.total_cmp(&b.y));
                for p in col.windows(2) {
                    assert!(
                        p[1].y - p[0].y >= p[0].size,
                        "{}: {:?} and {:?} overlap",
                        c.title,
                        p[0],
                        p[1]
                    );
                    ys += 1;
                }
            }
            assert!(xs >= 2 && ys >= 2, "{}: {xs} x, {ys} y tick pairs", c.title);
        }
    }

    #[test]
    fn a_series_of_one_point_is_drawn_when_its_points_are_marked() {
        let mut c = charts().remove(0);
        c.0.series = vec![Series::line_points("only 1000 Hz", vec![(1000.0, 0.02)])];
        let s = svg(&c.0, c.1, c.2).unwrap();
        // The point, and the legend's marker.
        assert_eq!(s.matches("<circle").count(), 2, "{s}");
    }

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
        let x_ticks: Vec<&str> = texts(&s)
            .into_iter()
            .filter(|t| t.anchor == "middle" && t.y > 250.0 && t.y < 280.0)
            .map(|t| t.text)
            .collect();
        assert!(
            x_ticks.contains(&"100") && x_ticks.contains(&"1000"),
            "{x_ticks:?}"
        );
        assert!(
            !x_ticks.contains(&"2") && !x_ticks.contains(&"3"),
            "{x_ticks:?}"
        );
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
