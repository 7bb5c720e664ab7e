//! The velocity form `qd^T H qd` of the Coriolis torque over the velocity
//! box: its proven bound and a value it takes.

use super::tri;

/// A proven upper bound of `max |qd^T H qd|` over `|qd_j| <= v_j`, for `H`
/// entries anywhere in `[lo, hi]` (packed upper triangle, [`tri`]).
///
/// With `qd_j = s_j u_j v_j`, `s_j = +-1`, `u_j in [0, 1]`: `qd^T H qd =
/// sum_j H_jj v_j^2 u_j^2 + 2 sum_{j<k} s_j s_k H_jk v_j v_k u_j u_k`, at
/// most the sum of the positive parts of its coefficients; so the maximum
/// over the box is at most the largest of these sums over the sign
/// patterns `s` (`s` and `-s` give the same), and the minimum mirrors it.
/// Above 7 joints every pair takes its worst sign.
pub(super) fn form_bound(lo: &[f64], hi: &[f64], v: &[f64]) -> f64 {
    let n = v.len();
    let (mut diag_up, mut diag_down) = (0.0, 0.0);
    for j in 0..n {
        diag_up += hi[tri(j, j)].max(0.0) * v[j] * v[j];
        diag_down += (-lo[tri(j, j)]).max(0.0) * v[j] * v[j];
    }
    let patterns = if n <= 7 { 1usize << (n.max(1) - 1) } else { 0 };
    let pair = |j: usize, k: usize, same: bool, up: bool| -> f64 {
        let (l, h) = (lo[tri(j, k)], hi[tri(j, k)]);
        let c = match (same, up) {
            (true, true) | (false, false) => h.max(0.0),
            _ => (-l).max(0.0),
        };
        2.0 * c * v[j] * v[k]
    };
    let mut best = 0.0f64;
    if patterns == 0 {
        let (mut up, mut down) = (diag_up, diag_down);
        for k in 0..n {
            for j in 0..k {
                let t = 2.0 * lo[tri(j, k)].abs().max(hi[tri(j, k)].abs()) * v[j] * v[k];
                up += t;
                down += t;
            }
        }
        best = up.max(down);
    }
    for s in 0..patterns {
        let (mut up, mut down) = (diag_up, diag_down);
        for k in 0..n {
            for j in 0..k {
                let same = ((s >> j) & 1) == ((s >> k) & 1);
                up += pair(j, k, same, true);
                down += pair(j, k, same, false);
            }
        }
        best = best.max(up).max(down);
    }
    // Relative round-off of the sums.
    best * (1.0 + 1e-12)
}

/// `|qd^T H qd|` at the best of the points with every `qd_j` in `{-v_j, 0,
/// v_j}` (the vertices only above 7 joints), then improved one coordinate
/// at a time: a value the form takes inside the box.
pub(super) fn form_found(h: &[f64], v: &[f64], qd: &mut [f64]) -> f64 {
    let n = v.len();
    let val = |qd: &[f64]| -> f64 {
        let mut s = 0.0;
        for j in 0..n {
            for k in 0..n {
                s += h[j * n + k] * qd[j] * qd[k];
            }
        }
        s
    };
    let (levels, count) = if n <= 7 {
        (3usize, 3usize.pow(n as u32))
    } else {
        (2, 1usize << n)
    };
    let mut best = (0.0f64, 0usize);
    for code in 0..count {
        let mut c = code;
        for j in 0..n {
            let d = c % levels;
            c /= levels;
            qd[j] = match (levels, d) {
                (3, 0) => 0.0,
                (_, 1) => v[j],
                _ => -v[j],
            };
        }
        let s = val(qd).abs();
        if s > best.0 {
            best = (s, code);
        }
    }
    let mut c = best.1;
    for j in 0..n {
        let d = c % levels;
        c /= levels;
        qd[j] = match (levels, d) {
            (3, 0) => 0.0,
            (_, 1) => v[j],
            _ => -v[j],
        };
    }
    // Coordinate ascent on |form|, keeping the sign of the best value.
    let sign = if val(qd) >= 0.0 { 1.0 } else { -1.0 };
    for _ in 0..4 {
        for j in 0..n {
            let hjj = sign * h[j * n + j];
            let b: f64 = (0..n)
                .filter(|&k| k != j)
                .map(|k| sign * h[j * n + k] * qd[k])
                .sum();
            // sign * form = hjj x^2 + 2 b x + const over |x| <= v_j.
            let mut cands = [v[j], -v[j], 0.0];
            if hjj < 0.0 {
                cands[2] = (-b / hjj).clamp(-v[j], v[j]);
            }
            let f = |x: f64| hjj * x * x + 2.0 * b * x;
            qd[j] = cands
                .into_iter()
                .fold(cands[0], |a, x| if f(x) > f(a) { x } else { a });
        }
    }
    val(qd).abs().max(best.0)
}
