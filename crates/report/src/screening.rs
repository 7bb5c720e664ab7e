//! The screening report: a summary page and one page per assembly, static
//! HTML with inline SVG, so the folder opens from disk with no network.
//! Returns the files; the caller writes them.

use crate::axis::Axis;
use crate::{Chart, Error, Rounded, Series, TEXT_PX, TITLE_PX, equalise, esc, font, svg};
use mrr_screening::rank::{Ranked, Term};
use mrr_screening::{AssemblyResult, Class, Ranking, Verdict};
use plotters::prelude::*;
use std::fmt::Write as _;

/// Everything a page needs about one assembly beyond its result.
#[derive(Debug, Clone, PartialEq)]
pub struct PageInput<'a> {
    /// The screening result (with `samples` kept).
    pub result: &'a AssemblyResult,
    /// The skeleton at q = 0 in the root frame, m: points from the base to
    /// the tool centre point (the centres of the parts, in chain order).
    pub skeleton: Vec<[f64; 3]>,
    /// The URDF file, relative to the report folder.
    pub urdf: String,
    /// The model, for the 3-D view.
    pub model: &'a mrr_kinematics::Model,
    /// The task points (name, position in the root frame, m).
    pub tasks: Vec<(String, [f64; 3])>,
}

/// Where the report keeps three.js ([`crate::view3d::THREE_JS`]) and its
/// licence, relative to the report folder; the caller writes them.
pub const THREE_FILES: [(&str, &str); 2] = [
    ("three.min.js", crate::view3d::THREE_JS),
    ("three.LICENSE", crate::view3d::THREE_LICENSE),
];

/// A file of the report: path relative to the report folder, and contents.
pub type File = (String, String);

const STYLE: &str = "body{font-family:sans-serif;margin:2em;color:#222}table{border-collapse:collapse}td,th{border:1px solid #bbb;padding:3px 8px;text-align:right}th{background:#eee}td.l,th.l{text-align:left}.accept{color:#060}.reject{color:#a00}.duplicate{color:#850}tr.accepted td{background:#e6f4e6;font-weight:bold}svg{max-width:100%;height:auto}#view3d{display:flex;gap:1em;flex-wrap:wrap}#view3d-canvas{border:1px solid #bbb}#view3d-panel input[type=range]{width:220px;vertical-align:middle}#view3d-bar{margin-top:.6em}#view3d-bar .bar{width:220px;height:12px;background:linear-gradient(to right,#440154,#3b528b,#21918c,#5ec962,#fde725)}#bar-hi{float:right}";

fn page(title: &str, body: &str) -> String {
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{}</title><style>{STYLE}</style></head>\n<body>\n{body}</body></html>\n",
        esc(title)
    )
}

/// Page path of an assembly.
pub fn page_path(r: &AssemblyResult) -> String {
    format!("assemblies/{}.html", r.index)
}

/// The summary page.
pub fn summary(
    layout: &str,
    samples: usize,
    results: &[AssemblyResult],
    classes: &[Class],
    ranking: Option<&Ranking>,
) -> String {
    let mut b = format!(
        "<h1>Screening of layout <code>{}</code></h1>\n<p>{} port assemblies, {samples} joint-space samples each, {} kinematic classes. ",
        esc(layout),
        results.len(),
        classes.len()
    );
    let count = |v: Verdict| results.iter().filter(|r| r.verdict == v).count();
    let _ = writeln!(
        b,
        "{} accepted, {} duplicates, {} rejected.</p>",
        count(Verdict::Accept),
        count(Verdict::Duplicate),
        count(Verdict::Reject)
    );
    let _ = writeln!(b, "<p>{}.</p>", esc(&mrr_screening::ik_summary(results)));
    if let Some(r) = ranking {
        top_ranks(&mut b, r, results);
    }
    // The accepted first, marked; then the others; each in index order.
    let accepted = results.iter().filter(|r| r.verdict == Verdict::Accept);
    let others = results.iter().filter(|r| r.verdict != Verdict::Accept);
    let _ = writeln!(
        b,
        "<p>The accepted assemblies come first, highlighted and marked *; the others follow in index order.</p>"
    );
    b.push_str("<table id=\"summary\">\n<tr><th>index</th><th class=\"l\">id</th><th class=\"l\">verdict</th><th>task rank</th><th>manipulability (median)</th><th>inverse condition (median)</th><th>reach (m)</th><th>workspace (m^3)</th><th>collision-free</th><th>task reached</th><th class=\"l\">reasons</th></tr>\n");
    for r in accepted.chain(others) {
        summary_row(&mut b, r);
    }
    b.push_str("</table>\n");
    class_list(&mut b, classes);
    page(&format!("mrr screening: {layout}"), &b)
}

/// One row of the summary table: an accepted assembly highlighted and
/// marked `*`.
fn summary_row(b: &mut String, r: &AssemblyResult) {
    let accept = r.verdict == Verdict::Accept;
    let _ = writeln!(
        b,
        "<tr{}><td>{}{}</td><td class=\"l\"><a href=\"{}\">{}</a></td><td class=\"l {}\">{}</td><td>{}</td><td>{:.4}</td><td>{:.4}</td><td>{:.3}</td><td>{:.3}</td><td>{}</td><td>{}</td><td class=\"l\">{}</td></tr>",
        if accept { " class=\"accepted\"" } else { "" },
        if accept { "* " } else { "" },
        r.index,
        page_path(r),
        esc(&r.id),
        r.verdict,
        r.verdict,
        r.task_rank,
        Rounded(r.manipulability.manipulability.median),
        Rounded(r.manipulability.inverse_condition.median),
        Rounded(r.reach),
        Rounded(r.workspace_volume),
        r.collision_free_fraction
            .map_or("not checked".to_owned(), |f| format!(
                "{:.0} %",
                Rounded(100.0 * f)
            )),
        r.task
            .as_ref()
            .map_or("not computed".to_owned(), |t| format!(
                "{:.0} %",
                Rounded(100.0 * t.reachable_fraction)
            )),
        esc(&r.reasons_and_warnings())
    );
}

/// The kinematic classes: those with more than one member listed, the
/// one-member classes counted, then listed folded.
fn class_list(b: &mut String, classes: &[Class]) {
    // Classes with more than one member first (largest first); the
    // one-member classes counted, then listed.
    let mut shared: Vec<&Class> = classes.iter().filter(|c| c.members.len() > 1).collect();
    shared.sort_by_key(|c| std::cmp::Reverse(c.members.len()));
    let single = classes.len() - shared.len();
    let _ = write!(
        b,
        "<h2>Kinematic classes</h2>\n<p>{} classes with more than one member, {single} with one.</p>\n<ul>\n",
        shared.len()
    );
    for c in shared {
        let _ = writeln!(
            b,
            "<li><code>{}</code> ({} members): {}</li>",
            esc(&c.name),
            c.members.len(),
            c.members
                .iter()
                .map(|m| esc(m))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    b.push_str("</ul>\n");
    if single > 0 {
        let _ = writeln!(
            b,
            "<details><summary>the {single} one-member classes</summary><p>{}</p></details>",
            classes
                .iter()
                .filter(|c| c.members.len() <= 1)
                .map(|c| format!("<code>{}</code>", esc(&c.name)))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
}

/// A ranking term's value (or `-`) and its cost in parentheses.
fn term_cell(t: &Term, value: impl Fn(f64) -> String) -> String {
    format!(
        "{} ({:.2})",
        t.value.map_or_else(|| "-".to_owned(), value),
        Rounded(t.cost)
    )
}

/// How many ranked assemblies the summary shows side by side.
pub const TOP_RANKS: usize = 5;

/// The best ranks side by side: one column each, one row per term (its
/// value and, in parentheses, its cost).
fn top_ranks(b: &mut String, r: &Ranking, results: &[AssemblyResult]) {
    let top: Vec<&Ranked> = r.ranked.iter().take(TOP_RANKS).collect();
    let _ = writeln!(
        b,
        "<h2>Top ranks</h2>\n<p>{} accepted assemblies ranked by the weighted mean cost of their terms (weights {}; lower is better; each term's cost in parentheses).</p>",
        r.ranked.len(),
        esc(&r.weights.to_string())
    );
    if top.is_empty() {
        b.push_str("<p>No assembly was accepted, so none is ranked.</p>\n");
        return;
    }
    b.push_str("<table id=\"ranking\">\n<tr><th class=\"l\">rank</th>");
    for e in &top {
        let link = results.iter().find(|x| x.index == e.index).map_or_else(
            || esc(&e.id),
            |x| format!("<a href=\"{}\">{}</a>", page_path(x), esc(&e.id)),
        );
        let _ = write!(b, "<th class=\"l\">{} {link}</th>", e.rank);
    }
    b.push_str("</tr>\n");
    type Cell = fn(&Ranked) -> String;
    let rows: [(&str, Cell); 6] = [
        ("cost", |e| format!("{:.3}", Rounded(e.cost))),
        ("mass", |e| {
            term_cell(&e.mass, |v| format!("{:.1} kg", Rounded(v)))
        }),
        ("modules", |e| {
            term_cell(&e.modules, |v| format!("{:.0}", Rounded(v)))
        }),
        ("worst torque margin", |e| {
            term_cell(&e.torque, |v| format!("{:.2}", Rounded(v)))
        }),
        ("manipulability at the task", |e| {
            term_cell(&e.manipulability, |v| format!("{:.4}", Rounded(v)))
        }),
        ("reach margin", |e| {
            term_cell(&e.reach, |v| format!("{:.3} m", Rounded(v)))
        }),
    ];
    for (name, cell) in rows {
        let _ = write!(b, "<tr><td class=\"l\">{name}</td>");
        for e in &top {
            let _ = write!(b, "<td>{}</td>", cell(e));
        }
        b.push_str("</tr>\n");
    }
    b.push_str("</table>\n");
}

fn err(title: &str, e: impl std::fmt::Display) -> Error {
    Error::Draw {
        title: title.to_owned(),
        message: e.to_string(),
    }
}

/// A colour from blue (0) to yellow (1), a viridis-like ramp.
fn ramp(t: f64) -> RGBColor {
    let t = t.clamp(0.0, 1.0);
    let stops = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let x = t * 4.0;
    let i = (x.floor() as usize).min(3);
    let f = x - i as f64;
    let (a, b) = (stops[i], stops[i + 1]);
    let c = |u: f64, v: f64| (u + (v - u) * f).round() as u8;
    RGBColor(c(a.0, b.0), c(a.1, b.1), c(a.2, b.2))
}

/// Tool positions in a slab about a plane, coloured by manipulability.
/// The smallest and largest of the samples' tool coordinate `k`.
fn tool_range(r: &AssemblyResult, k: usize) -> (f64, f64) {
    r.samples
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), s| {
            (a.min(s.tool[k]), b.max(s.tool[k]))
        })
}

/// The middle of the samples' tool coordinate `axis` and the half-width of
/// the slab about it that a slice shows (an eighth of the span, at least a
/// voxel).
fn slab_of(r: &AssemblyResult, axis: usize) -> (f64, f64) {
    let (lo, hi) = tool_range(r, axis);
    (0.5 * (lo + hi), ((hi - lo) / 8.0).max(r.voxel))
}

/// A plot axis over the samples' tool coordinate `k`, 5 cm of margin each
/// side (`-1..1` m when there are no samples).
fn tool_span(r: &AssemblyResult, k: usize) -> (f64, f64) {
    let (a, b) = tool_range(r, k);
    if a.is_finite() && b > a {
        (a - 0.05, b + 0.05)
    } else {
        (-1.0, 1.0)
    }
}

fn slice_svg(r: &AssemblyResult, axis: usize, title: &str) -> Result<String, Error> {
    let (u, v) = match axis {
        2 => (0, 1),
        1 => (0, 2),
        _ => (1, 2),
    };
    let names = ["x (m)", "y (m)", "z (m)"];
    let (mid, slab) = slab_of(r, axis);
    let pts: Vec<_> = r
        .samples
        .iter()
        .filter(|s| (s.tool[axis] - mid).abs() <= slab)
        .collect();
    let wmax = r
        .samples
        .iter()
        .map(|s| s.manipulability)
        .fold(0.0, f64::max);
    let mut out = String::new();
    // The plot, then a colour bar column of BAR pixels.
    const BAR: u32 = 120;
    let (w, h) = (400u32, 380u32);
    {
        let root = SVGBackend::with_string(&mut out, (w + BAR, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(title, e))?;
        let (root, bar) = root.split_horizontally(w);
        let span = |k: usize| tool_span(r, k);
        // Equal aspect: a metre as long across as up (plot area of the
        // margins and label areas below).
        let (pw, ph) = (f64::from(w - 2 * 8 - 50), f64::from(h - 2 * 8 - 40 - 24));
        let ((x0, x1), (y0, y1)) = equalise(span(u), span(v), pw, ph);
        let mut c = ChartBuilder::on(&root)
            .caption(
                format!(
                    "{title}: {} = {:.2} m +- {:.2}",
                    ["x", "y", "z"][axis],
                    Rounded(mid),
                    Rounded(slab)
                ),
                font(TITLE_PX),
            )
            .margin(8)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(
                Axis::new(x0, x1, false, pw, true),
                Axis::new(y0, y1, false, ph, false),
            )
            .map_err(|e| err(title, e))?;
        c.configure_mesh()
            .label_style(font(TEXT_PX))
            .axis_desc_style(font(TEXT_PX))
            .x_desc(names[u])
            .y_desc(names[v])
            .draw()
            .map_err(|e| err(title, e))?;
        c.draw_series(pts.iter().map(|s| {
            let t = if wmax > 0.0 {
                s.manipulability / wmax
            } else {
                0.0
            };
            Circle::new((s.tool[u], s.tool[v]), 3, ramp(t).filled())
        }))
        .map_err(|e| err(title, e))?;
        colour_bar(&bar, wmax, h).map_err(|e| err(title, e))?;
        bar.present().map_err(|e| err(title, e))?;
    }
    Ok(out)
}

/// A vertical colour bar of the ramp from 0 (bottom) to `wmax` (top),
/// labelled with the quantity and its unit: the manipulability
/// `sqrt(det(J J^T))` of a position or pose task is in m^3 (per rad^3).
fn colour_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    wmax: f64,
    h: u32,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let (top, bottom) = (52i32, h as i32 - 40);
    let steps = 64;
    for k in 0..steps {
        let t = f64::from(k) / f64::from(steps - 1);
        let y = bottom - ((bottom - top) as f64 * f64::from(k + 1) / f64::from(steps)) as i32;
        let y1 = bottom - ((bottom - top) as f64 * f64::from(k) / f64::from(steps)) as i32;
        area.draw(&Rectangle::new([(8, y), (24, y1)], ramp(t).filled()))?;
    }
    area.draw(&Rectangle::new(
        [(8, top), (24, bottom)],
        BLACK.stroke_width(1),
    ))?;
    let font = font(TEXT_PX);
    for (frac, v) in [(0.0, 0.0), (0.5, 0.5 * wmax), (1.0, wmax)] {
        let y = bottom - ((bottom - top) as f64 * frac) as i32;
        area.draw(&PathElement::new(vec![(24, y), (28, y)], BLACK))?;
        // Three significant digits at any scale.
        let label = if v == 0.0 || (1e-2..1e3).contains(&v.abs()) {
            format!("{:.3}", Rounded(v))
        } else {
            format!("{v:.2e}")
        };
        area.draw(&Text::new(label, (30, y - 7), font.clone()))?;
    }
    area.draw(&Text::new("manipulability", (4, top - 46), font.clone()))?;
    area.draw(&Text::new("(m^3)", (4, top - 30), font))?;
    Ok(())
}

fn histogram_svg(r: &AssemblyResult) -> Result<String, Error> {
    let title = "inverse condition number";
    let bins = 20usize;
    let mut counts = vec![0u32; bins];
    for s in &r.samples {
        let b = ((s.inverse_condition * bins as f64) as usize).min(bins - 1);
        counts[b] += 1;
    }
    let top = counts.iter().copied().max().unwrap_or(1).max(1);
    let mut out = String::new();
    let (w, h) = (420u32, 300u32);
    {
        let root = SVGBackend::with_string(&mut out, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(title, e))?;
        let (pw, ph) = (f64::from(w - 2 * 8 - 50), f64::from(h - 2 * 8 - 40 - 24));
        let ymax = f64::from(top + top / 10 + 1);
        let mut c = ChartBuilder::on(&root)
            .caption("histogram of the inverse condition number", font(TITLE_PX))
            .margin(8)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(
                Axis::new(0.0, 1.0, false, pw, true),
                Axis::counts(0.0, ymax, ph),
            )
            .map_err(|e| err(title, e))?;
        c.configure_mesh()
            .label_style(font(TEXT_PX))
            .axis_desc_style(font(TEXT_PX))
            .x_desc("sigma_min / sigma_max")
            .y_desc("samples")
            .draw()
            .map_err(|e| err(title, e))?;
        c.draw_series(counts.iter().enumerate().map(|(i, &n)| {
            let (a, b) = (i as f64 / bins as f64, (i + 1) as f64 / bins as f64);
            Rectangle::new(
                [(a, 0.0), (b, f64::from(n))],
                RGBColor(31, 119, 180).filled(),
            )
        }))
        .map_err(|e| err(title, e))?;
        root.present().map_err(|e| err(title, e))?;
    }
    Ok(out)
}

fn skeleton_svg(points: &[[f64; 3]], u: usize, v: usize, title: &str) -> Result<String, Error> {
    let names = ["x (m)", "y (m)", "z (m)"];
    let line: Vec<(f64, f64)> = points.iter().map(|p| (p[u], p[v])).collect();
    let chart = Chart {
        title: title.into(),
        x_label: names[u].into(),
        y_label: names[v].into(),
        series: vec![
            Series::line("chain", line.clone()),
            Series::points("parts", line),
        ],
        axes: crate::Axes {
            equal_aspect: true,
            ..crate::Axes::default()
        },
    };
    svg(&chart, 320, 300)
}

/// One assembly's page.
pub fn assembly_page(p: &PageInput<'_>) -> Result<String, Error> {
    let r = p.result;
    let mut b = format!(
        "<p><a href=\"../index.html\">all assemblies</a></p>\n<h1><code>{}</code></h1>\n",
        esc(&r.id)
    );
    let _ = writeln!(
        b,
        "<p>Verdict: <b class=\"{}\">{}</b>{}. Joint kinds: {}. Class: <code>{}</code>. <a href=\"../{}\">URDF</a>.</p>",
        r.verdict,
        r.verdict,
        if r.reasons.is_empty() && r.warnings.is_empty() {
            String::new()
        } else {
            format!(" ({})", esc(&r.reasons_and_warnings()))
        },
        r.joint_kinds
            .iter()
            .map(|k| k.as_str())
            .collect::<Vec<_>>()
            .join(", "),
        esc(&r.equivalence_class),
        esc(&p.urdf)
    );
    figures_line(&mut b, r);
    home_line(&mut b, r);
    tables(&mut b, r);
    b.push_str("</table>\n<h2>3-D view</h2>\n");
    b.push_str(&crate::view3d::html(
        p.model,
        r,
        &p.tasks,
        "../three.min.js",
    ));
    b.push_str("<h2>Skeleton at home</h2>\n<div>");
    for (u, v, t) in [
        (0, 1, "top (x-y)"),
        (0, 2, "front (x-z)"),
        (1, 2, "side (y-z)"),
    ] {
        b.push_str(&skeleton_svg(&p.skeleton, u, v, t)?);
    }
    b.push_str("</div>\n<h2>Workspace slices, coloured by manipulability</h2>\n<div>");
    if r.samples.is_empty() {
        b.push_str("<p>No samples kept.</p>");
    } else {
        for (axis, t) in [
            (2, "horizontal slice"),
            (1, "vertical slice"),
            (0, "vertical slice"),
        ] {
            b.push_str(&slice_svg(r, axis, t)?);
        }
        b.push_str("</div>\n<h2>Conditioning</h2>\n<div>");
        b.push_str(&histogram_svg(r)?);
    }
    b.push_str("</div>\n");
    Ok(page(&r.id, &b))
}

/// The task rank, the conditioning, the reach, the workspace and the
/// collision-free share, in a sentence each.
fn figures_line(b: &mut String, r: &AssemblyResult) {
    let m = &r.manipulability;
    let _ = writeln!(
        b,
        "<p>Task ({}) rank {} of {}; {} independent tool motions. Manipulability min/median/max {:.4} / {:.4} / {:.4}; inverse condition {:.4} / {:.4} / {:.4}; near-singular (below {}) {:.1} % of samples. Reach {:.3} m; workspace {:.3} m^3 at {} m voxels; collision-free {}.</p>",
        r.task_rows,
        r.task_rank,
        r.dh.len().min(r.task_rows.rows()),
        r.generic_rank,
        Rounded(m.manipulability.min),
        Rounded(m.manipulability.median),
        Rounded(m.manipulability.max),
        Rounded(m.inverse_condition.min),
        Rounded(m.inverse_condition.median),
        Rounded(m.inverse_condition.max),
        m.near_singular_threshold,
        Rounded(100.0 * m.near_singular_fraction),
        Rounded(r.reach),
        Rounded(r.workspace_volume),
        r.voxel,
        r.collision_free_fraction
            .map_or("not checked".to_owned(), |f| format!(
                "{:.1} %",
                Rounded(100.0 * f)
            ))
    );
}

/// What meets at home, or that nothing does.
fn home_line(b: &mut String, r: &AssemblyResult) {
    match (&r.home_parts, &r.home_floor) {
        (None, None) => {
            b.push_str("<p>At home no two parts meet and no part is below the floor.</p>\n")
        }
        (parts, floor) => {
            b.push_str("<p class=\"reject\">At home: ");
            if let Some([x, y]) = parts {
                let _ = write!(b, "<b>{}</b> meets <b>{}</b>. ", esc(x), esc(y));
            }
            if let Some(f) = floor {
                let _ = write!(
                    b,
                    "<b>{}</b> reaches {:.0} mm below the floor.",
                    esc(&f.part),
                    Rounded(f.depth_m * 1000.0)
                );
            }
            b.push_str("</p>\n");
        }
    }
}

/// The DH table, the joint ranges and the task points, each a table.
fn tables(b: &mut String, r: &AssemblyResult) {
    b.push_str("<h2>Standard DH table</h2>\n<table><tr><th>joint</th><th>a (m)</th><th>alpha (deg)</th><th>d (m)</th><th>theta offset (deg)</th></tr>\n");
    for (i, row) in r.dh.iter().enumerate() {
        let _ = writeln!(
            b,
            "<tr><td>{}</td><td>{:.4}</td><td>{:.2}</td><td>{:.4}</td><td>{:.2}</td></tr>",
            i + 1,
            Rounded(row[0]),
            Rounded(row[1].to_degrees()),
            Rounded(row[2]),
            Rounded(row[3].to_degrees())
        );
    }
    b.push_str("</table>\n<h2>Joint ranges</h2>\n<table><tr><th class=\"l\">joint</th><th>catalog (deg)</th><th>interference-limited (deg)</th></tr>\n");
    for j in r.joint_ranges.iter().flatten() {
        let lim = j.interference.map_or("home collides".to_owned(), |i| {
            format!(
                "{:.1} .. {:.1}",
                Rounded(i[0].to_degrees()),
                Rounded(i[1].to_degrees())
            )
        });
        let _ = writeln!(
            b,
            "<tr><td class=\"l\">{}</td><td>{:.1} .. {:.1}</td><td>{lim}</td></tr>",
            j.joint,
            Rounded(j.catalog[0].to_degrees()),
            Rounded(j.catalog[1].to_degrees())
        );
    }
    b.push_str("</table>\n<h2>Task points</h2>\n<table><tr><th class=\"l\">point</th><th class=\"l\">reachable</th><th>manipulability</th></tr>\n");
    for t in r.task.iter().flat_map(|t| &t.points) {
        let _ = writeln!(
            b,
            "<tr><td class=\"l\">{}</td><td class=\"l\">{}</td><td>{}</td></tr>",
            esc(&t.name),
            t.reachable,
            t.manipulability
                .map_or("-".into(), |w| format!("{:.4}", Rounded(w)))
        );
    }
}
