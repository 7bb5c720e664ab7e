//! Chart axes that choose their own ticks: as many as fit the axis's
//! length without two labels overlapping, at round values (1, 2 or 5 times
//! a power of ten; on a log axis, decades and their 2 and 5 multiples),
//! each labelled to the ticks' step and never `-0`.
//!
//! plotters' own key points know no pixel lengths or label widths: its log
//! axis puts nine labels in a decade whatever the space, and prints
//! `0.30000000000000004`.

use crate::{Rounded, TEXT_PX};
use plotters::coord::ranged1d::{
    KeyPointHint, KeyPointWeight, NoDefaultFormatting, Ranged, ValueFormatter,
};
use std::ops::Range;

/// How wide a character of a tick label is, at most, in ems: sans-serif
/// digits are 0.556 em, `-` and `.` narrower.
pub const CHAR_EM: f64 = 0.6;
/// The least space between two labels side by side, in ems.
const GAP_EM: f64 = 0.5;
/// The least distance between the centres of two stacked labels, in ems.
const STACK_EM: f64 = 2.0;

/// One axis: its range, scale and labelled ticks.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    lo: f64,
    hi: f64,
    log: bool,
    ticks: Vec<(f64, String)>,
    /// Light grid lines (a log axis's 1-9 multiples), unlabelled.
    minor: Vec<f64>,
}

/// The estimated width of a label in pixels at [`TEXT_PX`].
pub fn label_width(label: &str) -> f64 {
    label.chars().count() as f64 * CHAR_EM * TEXT_PX
}

impl Axis {
    /// An axis over `lo..hi` (`lo < hi`, both positive if `log`) that is
    /// `len` pixels long; `across`: its labels sit side by side (an x
    /// axis), else stacked (a y axis).
    pub fn new(lo: f64, hi: f64, log: bool, len: f64, across: bool) -> Axis {
        Axis::build(lo, hi, log, len, across, 0.0)
    }

    /// A linear y axis of counts, `len` pixels tall: whole-number ticks.
    pub fn counts(lo: f64, hi: f64, len: f64) -> Axis {
        Axis::build(lo, hi, false, len, false, 1.0)
    }

    fn build(lo: f64, hi: f64, log: bool, len: f64, across: bool, min_step: f64) -> Axis {
        let mut axis = Axis {
            lo,
            hi,
            log,
            ticks: Vec::new(),
            minor: Vec::new(),
        };
        let usable = lo.is_finite() && hi.is_finite() && lo < hi && (!log || lo > 0.0);
        if !usable {
            return axis;
        }
        let at = |v: f64| frac(lo, hi, log, v) * len;
        let fits = |t: &[(f64, String)]| {
            t.windows(2).all(|w| {
                let d = (at(w[1].0) - at(w[0].0)).abs();
                if across {
                    let need = 0.5 * (label_width(&w[0].1) + label_width(&w[1].1));
                    d >= need + GAP_EM * TEXT_PX
                } else {
                    d >= STACK_EM * TEXT_PX
                }
            })
        };
        let mut candidates = Vec::new();
        if log {
            candidates.extend(log_candidates(lo, hi));
            axis.minor = log_set(lo, hi, &[1, 2, 3, 4, 5, 6, 7, 8, 9], 1);
        }
        candidates.extend(linear_candidates(lo, hi, min_step));
        // The densest set of two or more ticks that fits, in the order
        // given (a log axis prefers its decades to linear steps); else one.
        axis.ticks = candidates
            .iter()
            .find(|t| t.len() >= 2 && fits(t))
            .or_else(|| candidates.iter().find(|t| t.len() == 1))
            .cloned()
            .unwrap_or_default();
        axis
    }

    /// The labelled ticks, in increasing order.
    pub fn ticks(&self) -> &[(f64, String)] {
        &self.ticks
    }
}

/// Where `v` sits along an axis over `lo..hi`, 0 at `lo` and 1 at `hi`.
fn frac(lo: f64, hi: f64, log: bool, v: f64) -> f64 {
    if log {
        (v.ln() - lo.ln()) / (hi.ln() - lo.ln())
    } else {
        (v - lo) / (hi - lo)
    }
}

/// Ticks of `step` over `lo..hi`, labelled with `decimals` places.
fn stepped(lo: f64, hi: f64, step: f64, decimals: usize) -> Vec<(f64, String)> {
    let (k0, k1) = ((lo / step).ceil(), (hi / step).floor());
    if !(k0.is_finite() && k1.is_finite()) || k1 - k0 > 1000.0 {
        return Vec::new();
    }
    let mut out = Vec::new();
    let mut k = k0;
    while k <= k1 {
        let v = k * step;
        out.push((v, format!("{:.decimals$}", Rounded(v))));
        k += 1.0;
    }
    out
}

/// Linear tick sets over `lo..hi`, densest first: steps of 1, 2 and 5
/// times a power of ten, from a hundredth of the span (or `min_step`) to
/// ten times the span.
fn linear_candidates(lo: f64, hi: f64, min_step: f64) -> Vec<Vec<(f64, String)>> {
    let span = hi - lo;
    let e0 = (span / 100.0).log10().floor() as i32;
    let mut out = Vec::new();
    for e in e0..=e0 + 3 {
        for m in [1.0, 2.0, 5.0] {
            let step = m * 10f64.powi(e);
            if step < min_step {
                continue;
            }
            let decimals = usize::try_from(-e).unwrap_or(0);
            out.push(stepped(lo, hi, step, decimals));
        }
    }
    out
}

/// `m x 10^e` for each multiple `m` of `mults` and every `every`-th decade
/// `e`, within `lo..=hi`.
fn log_set(lo: f64, hi: f64, mults: &[u32], every: i32) -> Vec<f64> {
    log_ticks(lo, hi, mults, every)
        .into_iter()
        .map(|t| t.0)
        .collect()
}

fn log_ticks(lo: f64, hi: f64, mults: &[u32], every: i32) -> Vec<(f64, String)> {
    let (e0, e1) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    let mut out = Vec::new();
    for e in e0..=e1 {
        if e.rem_euclid(every) != 0 {
            continue;
        }
        for &m in mults {
            // 10^e as a decimal literal, so 3 x 0.1 is 0.3 exactly as printed.
            let v: f64 = format!("{m}e{e}").parse().unwrap_or(f64::NAN);
            if v >= lo * (1.0 - 1e-12) && v <= hi * (1.0 + 1e-12) {
                let label = if (-4..=5).contains(&e) {
                    let decimals = usize::try_from(-e).unwrap_or(0);
                    format!("{v:.decimals$}")
                } else {
                    format!("{m}e{e}")
                };
                out.push((v, label));
            }
        }
    }
    out
}

/// Log tick sets, densest first: 1-9 in each decade, 1-2-3-5, 1-2-5, the decades,
/// then every 2nd, 3rd, 5th and 10th decade.
fn log_candidates(lo: f64, hi: f64) -> Vec<Vec<(f64, String)>> {
    let mut out = vec![
        log_ticks(lo, hi, &[1, 2, 3, 4, 5, 6, 7, 8, 9], 1),
        log_ticks(lo, hi, &[1, 2, 3, 5], 1),
        log_ticks(lo, hi, &[1, 2, 5], 1),
    ];
    for every in [1, 2, 3, 5, 10] {
        out.push(log_ticks(lo, hi, &[1], every));
    }
    out
}

impl Ranged for Axis {
    type FormatOption = NoDefaultFormatting;
    type ValueType = f64;

    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        let t = frac(self.lo, self.hi, self.log, *v);
        let t = if t.is_finite() { t } else { 0.0 };
        limit.0 + (f64::from(limit.1 - limit.0) * t).round() as i32
    }

    fn key_points<H: KeyPointHint>(&self, hint: H) -> Vec<f64> {
        let mut v: Vec<f64> = self.ticks.iter().map(|t| t.0).collect();
        if matches!(hint.weight(), KeyPointWeight::Any) {
            v.extend(&self.minor);
        }
        v
    }

    fn range(&self) -> Range<f64> {
        self.lo..self.hi
    }
}

impl ValueFormatter<f64> for Axis {
    fn format_ext(&self, v: &f64) -> String {
        self.ticks
            .iter()
            .find(|t| t.0 == *v)
            .map_or_else(|| format!("{}", Rounded(*v)), |t| t.1.clone())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn labels(a: &Axis) -> Vec<&str> {
        a.ticks().iter().map(|t| t.1.as_str()).collect()
    }

    #[test]
    fn a_rate_sweep_axis_labels_round_rates_that_fit() {
        // 50-1000 Hz over 600 px: the 1-9 multiples would crowd 90 and 100.
        let a = Axis::new(45.0, 1100.0, true, 600.0, true);
        assert_eq!(labels(&a), ["50", "100", "200", "300", "500", "1000"]);
        // Over 200 px, fewer.
        let a = Axis::new(45.0, 1100.0, true, 200.0, true);
        assert_eq!(labels(&a), ["50", "100", "200", "500", "1000"]);
    }

    #[test]
    fn a_log_axis_within_a_decade_still_gets_round_labels() {
        let a = Axis::new(0.011, 0.095, true, 250.0, false);
        let l = labels(&a);
        assert!(l.len() >= 2, "{l:?}");
        assert!(l.iter().all(|s| s.len() <= 5), "{l:?}");
        let b = Axis::new(0.31, 0.38, true, 250.0, false);
        assert!(labels(&b).len() >= 2, "{:?}", labels(&b));
    }

    #[test]
    fn linear_ticks_round_to_their_step_and_never_print_minus_zero() {
        let a = Axis::new(-0.83, 0.91, false, 400.0, true);
        let l = labels(&a);
        assert!(l.contains(&"0.0"), "{l:?}");
        assert!(!l.iter().any(|s| *s == "-0.0" || *s == "-0"), "{l:?}");
    }

    #[test]
    fn counts_are_ticked_in_whole_numbers() {
        let a = Axis::counts(0.0, 3.4, 250.0);
        assert_eq!(labels(&a), ["0", "1", "2", "3"]);
    }

    #[test]
    fn a_degenerate_range_has_no_ticks_and_does_not_panic() {
        assert!(Axis::new(1.0, 1.0, false, 100.0, true).ticks().is_empty());
        assert!(Axis::new(-1.0, 1.0, true, 100.0, true).ticks().is_empty());
        assert!(
            Axis::new(f64::NAN, 1.0, false, 100.0, true)
                .ticks()
                .is_empty()
        );
    }
}
