//! The roots of a branch's error between samples of the first angle:
//! dips, branch ends, and their refinement.

use super::two_meet::{Samples, TwoMeet};
use super::{Branch, Candidate};
use nalgebra::{Matrix3, Vector3};

/// The largest turn of a branch's angle between two samples before the
/// interval is cut finer, rad.
const MAX_SWING: f64 = 0.03;

/// `a` wrapped into `[-pi, pi]`.
#[inline]
fn wrap(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    a - (a / t).round() * t
}

/// Sub-samples between a sample and the end of its branch.
const EDGE_SAMPLES: usize = 12;

impl TwoMeet {
    /// The roots of branch `b` between the samples `s` at `x`, into `out`:
    /// where the branch is exact at both, its sign change (several, cut
    /// finer, where its angles swing fast); where it ends in between, those
    /// next to its end.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn between(
        &self,
        g: &Vector3<f64>,
        rt: &Matrix3<f64>,
        b: usize,
        x: (f64, f64),
        s: (&Samples, &Samples),
        tol: f64,
        out: &mut [Candidate; 16],
        n: &mut usize,
    ) {
        let ((xa, xb), (prev, cur)) = (x, s);
        let (ea, eb) = (prev.0[b], cur.0[b]);
        match (prev.1[b], cur.1[b]) {
            // No exact answer at either end: the least-squares stand-in may
            // jump; nothing to find.
            (true, true) => return,
            (false, false) => {
                // Where the branch's angles swing fast (near a singularity
                // of the placing joints) the error may cross zero twice
                // between samples: finer steps there.
                let swing = (0..3)
                    .map(|k| wrap(cur.2[b][k] - prev.2[b][k]).abs())
                    .fold(0.0, f64::max);
                if swing > MAX_SWING {
                    self.swing_roots(g, rt, b, x, (ea, eb), swing, tol, out, n);
                    return;
                }
            }
            // The branch ends inside: where (by bisection), and its error
            // there, next to the exact end.
            (ls_a, _) => {
                self.edge_roots(g, rt, b, x, (ea, eb), ls_a, tol, out, n);
                return;
            }
        }
        if (ea < 0.0) == (eb < 0.0) && eb != 0.0 || *n >= out.len() {
            return;
        }
        let root = self.refine(g, rt, b, xa, xb, ea, eb, tol);
        self.root_at(g, rt, b, root, tol, out, n);
    }

    /// The sign changes of branch `b` between `x.0` and `x.1` (errors `e`)
    /// on steps of at most [`MAX_SWING`] of its angles' `swing`.
    #[allow(clippy::too_many_arguments)]
    fn swing_roots(
        &self,
        g: &Vector3<f64>,
        rt: &Matrix3<f64>,
        b: usize,
        x: (f64, f64),
        e: (f64, f64),
        swing: f64,
        tol: f64,
        out: &mut [Candidate; 16],
        n: &mut usize,
    ) {
        let ((xa, xb), (ea, eb)) = (x, e);
        let m = ((swing / MAX_SWING).ceil() as usize).min(128);
        let (mut px, mut pe) = (xa, ea);
        let mut sub = [Branch::default(); 4];
        let mut se = [0.0; 4];
        for k in 1..=m {
            let x = xa + (xb - xa) * k as f64 / m as f64;
            let ex = if k == m {
                eb
            } else {
                self.errors(g, rt, x, tol, &mut sub, &mut se, Some(b));
                se[b]
            };
            if (pe < 0.0) != (ex < 0.0) {
                let root = self.refine(g, rt, b, px, x, pe, ex, tol);
                self.root_at(g, rt, b, root, tol, out, n);
            }
            (px, pe) = (x, ex);
        }
    }

    /// The roots of branch `b` next to where it ends between `x.0` and
    /// `x.1` (errors `e`; `ls_a`: the first has no exact answer).
    #[allow(clippy::too_many_arguments)]
    fn edge_roots(
        &self,
        g: &Vector3<f64>,
        rt: &Matrix3<f64>,
        b: usize,
        x: (f64, f64),
        e: (f64, f64),
        ls_a: bool,
        tol: f64,
        out: &mut [Candidate; 16],
        n: &mut usize,
    ) {
        let ((xa, xb), (ea, eb)) = (x, e);
        // The error has a square-root end there (two roots merge), steep
        // and often turning back just before it: sub-samples crowd towards
        // it.
        let (xe, ee) = self.edge(g, rt, b, xa, xb, ls_a, tol);
        let (xs, es) = if ls_a { (xb, eb) } else { (xa, ea) };
        if ee.abs() < 1e-6 {
            self.root_at(g, rt, b, xe, tol, out, n);
        }
        let (mut px, mut pe) = (xe, ee);
        let mut sub = [Branch::default(); 4];
        let mut se = [0.0; 4];
        for k in 1..=EDGE_SAMPLES {
            let f = k as f64 / EDGE_SAMPLES as f64;
            let x = xe + (xs - xe) * f * f;
            let ex = if k == EDGE_SAMPLES {
                es
            } else {
                self.errors(g, rt, x, tol, &mut sub, &mut se, Some(b));
                se[b]
            };
            if (pe < 0.0) != (ex < 0.0) {
                let root = self.refine(g, rt, b, px, x, pe, ex, tol);
                self.root_at(g, rt, b, root, tol, out, n);
            }
            (px, pe) = (x, ex);
        }
    }

    /// Two roots, or a double one, between three samples whose errors keep
    /// one sign but dip towards zero in the middle: where the parabola
    /// through them turns, the error is evaluated; a sign change there
    /// brackets a root on each side, a near-zero value is a double root.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn dips(
        &self,
        g: &Vector3<f64>,
        rt: &Matrix3<f64>,
        x: [f64; 3],
        s: [&Samples; 3],
        tol: f64,
        out: &mut [Candidate; 16],
        n: &mut usize,
    ) {
        for b in 0..4 {
            if (0..b).any(|o| (0..3).all(|k| s[k].0[o] == s[k].0[b])) {
                continue;
            }
            let y = [s[0].0[b], s[1].0[b], s[2].0[b]];
            if s.iter().any(|v| v.1[b])
                || (y[0] < 0.0) != (y[1] < 0.0)
                || (y[1] < 0.0) != (y[2] < 0.0)
                || y[1].abs() >= y[0].abs()
                || y[1].abs() >= y[2].abs()
            {
                continue;
            }
            let curv = y[0] - 2.0 * y[1] + y[2];
            if curv == 0.0 {
                continue;
            }
            let h = x[1] - x[0];
            let yv = y[1] - (y[0] - y[2]) * (y[0] - y[2]) / (8.0 * curv);
            // Only a dip that the parabola takes to zero or near it.
            if (yv < 0.0) == (y[1] < 0.0) && yv.abs() > 0.25 * y[1].abs() {
                continue;
            }
            let xv = (x[1] + h * (y[0] - y[2]) / (2.0 * curv)).clamp(x[0], x[2]);
            let mut br = [Branch::default(); 4];
            let mut e = [0.0; 4];
            self.errors(g, rt, xv, tol, &mut br, &mut e, Some(b));
            if br[b].ls {
                continue;
            }
            let ev = e[b];
            if (ev < 0.0) != (y[1] < 0.0) {
                let r1 = self.refine(g, rt, b, x[0], xv, y[0], ev, tol);
                self.root_at(g, rt, b, r1, tol, out, n);
                let r2 = self.refine(g, rt, b, xv, x[2], ev, y[2], tol);
                self.root_at(g, rt, b, r2, tol, out, n);
            } else if ev.abs() < 1e-9 {
                self.root_at(g, rt, b, xv, tol, out, n);
            }
        }
    }

    /// The solution on branch `b` at `x`, into `out[*n]` unless the branch
    /// has no exact answer there or `out` is full.
    #[allow(clippy::too_many_arguments)]
    fn root_at(
        &self,
        g: &Vector3<f64>,
        rt: &Matrix3<f64>,
        b: usize,
        x: f64,
        tol: f64,
        out: &mut [Candidate; 16],
        n: &mut usize,
    ) {
        if *n >= out.len() {
            return;
        }
        let mut rb = [Branch::default(); 4];
        let mut re = [0.0; 4];
        self.errors(g, rt, x, tol, &mut rb, &mut re, Some(b));
        if !rb[b].ls {
            out[*n] = self.finish(rt, x, &rb[b], false, tol);
            *n += 1;
        }
    }

    /// Where branch `b` stops having an exact answer between `a` and `c`
    /// (`a` is the least-squares end when `ls_a`), by bisection: the last
    /// exact point found and the branch's error there.
    #[allow(clippy::too_many_arguments)]
    fn edge(
        &self,
        g: &Vector3<f64>,
        rt: &Matrix3<f64>,
        b: usize,
        a: f64,
        c: f64,
        ls_a: bool,
        tol: f64,
    ) -> (f64, f64) {
        let (mut ls_end, mut exact_end) = if ls_a { (a, c) } else { (c, a) };
        let mut br = [Branch::default(); 4];
        let mut e = [0.0; 4];
        self.errors(g, rt, exact_end, tol, &mut br, &mut e, Some(b));
        let mut ee = e[b];
        for _ in 0..16 {
            let m = 0.5 * (ls_end + exact_end);
            if m == ls_end || m == exact_end {
                break;
            }
            self.errors(g, rt, m, tol, &mut br, &mut e, Some(b));
            if br[b].ls {
                ls_end = m;
            } else {
                (exact_end, ee) = (m, e[b]);
            }
        }
        (exact_end, ee)
    }

    /// The root of branch `b`'s error between `a` (error `fa`) and `c`
    /// (error `fc`), of opposite signs: regula falsi (Illinois) with
    /// bisection when it stalls, to the last bits.
    #[allow(clippy::too_many_arguments)]
    fn refine(
        &self,
        g: &Vector3<f64>,
        rt: &Matrix3<f64>,
        b: usize,
        mut a: f64,
        mut c: f64,
        mut fa: f64,
        mut fc: f64,
        tol: f64,
    ) -> f64 {
        if fc == 0.0 {
            return c;
        }
        let mut br = [Branch::default(); 4];
        let mut e = [0.0; 4];
        let mut side = 0i8;
        for _ in 0..40 {
            let x = if (fc - fa).abs() > 0.0 {
                (a * fc - c * fa) / (fc - fa)
            } else {
                0.5 * (a + c)
            };
            let x = if x > a.min(c) && x < a.max(c) {
                x
            } else {
                0.5 * (a + c)
            };
            self.errors(g, rt, x, tol, &mut br, &mut e, Some(b));
            let fx = e[b];
            if fx == 0.0 || (c - a).abs() < 1e-11 {
                return x;
            }
            if (fx < 0.0) == (fc < 0.0) {
                c = x;
                fc = fx;
                if side == -1 {
                    fa *= 0.5;
                }
                side = -1;
            } else {
                a = x;
                fa = fx;
                if side == 1 {
                    fc *= 0.5;
                }
                side = 1;
            }
            if fx.abs() < 1e-14 {
                return x;
            }
        }
        if fa.abs() < fc.abs() { a } else { c }
    }
}
