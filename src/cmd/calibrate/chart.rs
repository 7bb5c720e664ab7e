//! The calibration plots: the measurements and the model fitted to them.

use mrr_report::{Chart, Series};

pub(super) fn curve(f: impl Fn(f64) -> f64, lo: f64, hi: f64) -> Vec<(f64, f64)> {
    (0..=200)
        .map(|k| lo + (hi - lo) * f64::from(k) / 200.0)
        .map(|x| (x, f(x)))
        .collect()
}

pub(super) fn span(v: &[f64]) -> (f64, f64) {
    v.iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        })
}

pub(super) fn data(x: &[f64], y: &[f64]) -> Series {
    Series::points("data", x.iter().copied().zip(y.iter().copied()).collect())
}

/// The stiffness plot: the data, and the model the fragment writes. A
/// coefficient the data cannot identify (`[(K1, not identified), (K3,
/// ...)]`) is left out of the title and the fit line as it is out of the
/// fragment, unless `force` writes it there too.
pub(super) fn stiffness_chart(
    torsion: &[f64],
    torque: &[f64],
    k: [(f64, bool); 2],
    force: bool,
) -> Chart {
    let (lo, hi) = span(torsion);
    let names = ["K1", "K3"];
    let units = ["N m/rad", "N m/rad^3"];
    let mut shown = Vec::new();
    let mut dropped = Vec::new();
    for (i, (v, unidentified)) in k.iter().enumerate() {
        match (unidentified, force) {
            (false, _) => shown.push(format!("{} = {v:.4e} {}", names[i], units[i])),
            (true, true) => shown.push(format!(
                "{} = {v:.4e} {} (not identifiable; --force)",
                names[i], units[i]
            )),
            (true, false) => dropped.push(names[i]),
        }
    }
    let used = |i: usize| !k[i].1 || force;
    let (k1, k3) = (
        if used(0) { k[0].0 } else { 0.0 },
        if used(1) { k[1].0 } else { 0.0 },
    );
    let (shown_text, dropped_text) = (shown.join(", "), dropped.join(" and "));
    let title = match (shown.is_empty(), dropped.is_empty()) {
        (_, true) => format!("flexspline stiffness: {shown_text}"),
        (true, false) => format!("flexspline stiffness: {dropped_text} not identifiable"),
        (false, false) => {
            format!("flexspline stiffness: {shown_text} ({dropped_text} not identifiable)")
        }
    };
    let mut series = vec![data(torsion, torque)];
    if !shown.is_empty() {
        let label = match dropped.as_slice() {
            [] => "fit".to_owned(),
            _ => format!("fit without {dropped_text}"),
        };
        series.push(Series::line(
            &label,
            curve(|t| k1 * t + k3 * t * t * t, lo, hi),
        ));
    }
    Chart {
        title,
        x_label: "torsion (rad)".into(),
        y_label: "torque (N m)".into(),
        series,
        ..Chart::default()
    }
}
