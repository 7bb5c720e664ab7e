//! Second-order Taylor models of a trigonometric polynomial over a box:
//! the enclosure the search bounds with.

use super::trig::TrigPoly;
use super::{MAX_ANGLES, tri};

/// One basis function of one angle near a centre `c`: `phi(c + h) = a +
/// b h + q h^2 + e` with `|e| <= e_max` for `|h| <= r`, and `|phi| <=
/// size` there.
#[derive(Clone, Copy, Default)]
struct Local {
    a: f64,
    b: f64,
    q: f64,
    e_max: f64,
    size: f64,
}

/// The basis of one angle about `c` with half-width `r`.
///
/// With `u = f h`, `cos(f c + u) = cos(f c) (1 - u^2 / 2 + C(u)) - sin(f
/// c) (u + S(u))` and `sin(f c + u) = sin(f c) (1 - u^2 / 2 + C(u)) +
/// cos(f c) (u + S(u))`, where `C(u) = cos u - 1 + u^2 / 2` lies in `[0,
/// min(u^4 / 24, u^2 / 2)]` and `|S(u)| = |sin u - u|` is at most
/// `min(|u|^3 / 6, |u| + 1)`; both bounds grow with `|u|`, so `u = f r`
/// gives the largest.
fn local_basis(c: f64, r: f64) -> [Local; 5] {
    let mut out = [Local {
        a: 1.0,
        size: 1.0,
        ..Local::default()
    }; 5];
    for (f, cos_at, sin_at) in [(1.0, 1, 2), (2.0, 3, 4)] {
        let (s, co) = (f * c).sin_cos();
        let u = f * r;
        let big_c = (u.powi(4) / 24.0).min(0.5 * u * u);
        let big_s = (u.powi(3) / 6.0).min(u + 1.0);
        let ff = f * f;
        let cos_e = co.abs() * big_c + s.abs() * big_s;
        let sin_e = s.abs() * big_c + co.abs() * big_s;
        let size = |l: &Local| (l.a.abs() + l.b.abs() * r + l.q.abs() * r * r + l.e_max).min(1.0);
        let mut lc = Local {
            a: co,
            b: -f * s,
            q: -0.5 * ff * co,
            e_max: cos_e,
            size: 1.0,
        };
        lc.size = size(&lc);
        let mut ls = Local {
            a: s,
            b: f * co,
            q: -0.5 * ff * s,
            e_max: sin_e,
            size: 1.0,
        };
        ls.size = size(&ls);
        out[cos_at] = lc;
        out[sin_at] = ls;
    }
    out
}

/// Scratch space of [`TrigPoly::enclose`]: two layers of second-order
/// Taylor models.
pub(crate) struct Workspace {
    a: Vec<f64>,
    b: Vec<f64>,
    bases: Vec<[Local; 5]>,
    rad: Vec<f64>,
}

/// Floats in one Taylor model: value, gradient, quadratic terms,
/// remainder.
const fn stride(d: usize) -> usize {
    2 + d + d * (d + 1) / 2
}

impl Workspace {
    pub fn new() -> Workspace {
        let d = MAX_ANGLES;
        let len = 5usize.pow(d as u32 - 1) * stride(d);
        Workspace {
            a: vec![0.0; len],
            b: vec![0.0; len],
            bases: vec![[Local::default(); 5]; d],
            rad: vec![0.0; d],
        }
    }
}

/// An enclosure of a term over a box: `lo <= T <= hi` anywhere in it,
/// `mid` its value at the centre.
pub(crate) struct Enclosure {
    pub lo: f64,
    pub hi: f64,
    pub mid: f64,
}

impl TrigPoly {
    /// An enclosure over the box with centre `x` and half-widths `r` (the
    /// search's angles); `share[var]` gains each angle's part of the width,
    /// times `weight`.
    ///
    /// A second-order Taylor model is carried through the contraction, one
    /// angle at a time: each basis function is `a + b h + q h^2 + e`
    /// ([`local_basis`]), the value, gradient and quadratic terms at the
    /// centre are kept exactly, and every third-order product and every
    /// `e` goes into a remainder bounded in absolute value. The quadratic
    /// model's range over the box is bounded per angle (a parabola) plus
    /// the mixed terms in absolute value. The result is intersected with
    /// the global Taylor bound (`s2`): both are proofs.
    // Kept whole: a numeric kernel, one Taylor-model contraction over the coefficients in place.
    pub(super) fn enclose(
        &self,
        x: &[f64],
        r: &[f64],
        ws: &mut Workspace,
        weight: f64,
        share: &mut [f64],
    ) -> Enclosure {
        let d = self.d;
        if d == 0 {
            let v = self.c[0];
            return Enclosure {
                lo: v - self.pad,
                hi: v + self.pad,
                mid: v,
            };
        }
        let st = stride(d);
        let rem = st - 1;
        for (k, &var) in self.vars.iter().enumerate() {
            ws.bases[k] = local_basis(x[var], r[var]);
            ws.rad[k] = r[var];
        }
        let rad = &ws.rad[..d];
        // Angle 0, from the coefficients.
        {
            let l = &ws.bases[0];
            let count = self.c.len() / 5;
            for g in 0..count {
                let rec = &mut ws.a[g * st..(g + 1) * st];
                let (mut v, mut g0, mut h00, mut e) = (0.0, 0.0, 0.0, 0.0);
                for (j, &cj) in self.c[5 * g..5 * g + 5].iter().enumerate() {
                    v += cj * l[j].a;
                    g0 += cj * l[j].b;
                    h00 += cj * l[j].q;
                    e += cj.abs() * l[j].e_max;
                }
                rec[0] = v;
                rec[1] = g0;
                rec[1 + d + tri(0, 0)] = h00;
                rec[rem] = e;
            }
        }
        let mut count = self.c.len() / 5;
        let (mut src, mut dst) = (&mut ws.a, &mut ws.b);
        for k in 1..d {
            let l = &ws.bases[k];
            let rk = rad[k];
            let nq = k * (k + 1) / 2;
            count /= 5;
            for g in 0..count {
                let out = &mut dst[g * st..(g + 1) * st];
                out.iter_mut().for_each(|o| *o = 0.0);
                for (j, lj) in l.iter().enumerate() {
                    let rec = &src[(5 * g + j) * st..(5 * g + j + 1) * st];
                    let v = rec[0];
                    let grad = &rec[1..1 + k];
                    let quad = &rec[1 + d..1 + d + nq];
                    out[0] += v * lj.a;
                    let mut lbox = 0.0;
                    for m in 0..k {
                        out[1 + m] += grad[m] * lj.a;
                        out[1 + d + tri(m, k)] += grad[m] * lj.b;
                        lbox += grad[m].abs() * rad[m];
                    }
                    out[1 + k] += v * lj.b;
                    out[1 + d + tri(k, k)] += v * lj.q;
                    let mut qbox = 0.0;
                    for p in 0..k {
                        for m in 0..=p {
                            let h = quad[tri(m, p)];
                            out[1 + d + tri(m, p)] += h * lj.a;
                            qbox += h.abs() * rad[m] * rad[p];
                        }
                    }
                    let qr2 = lj.q.abs() * rk * rk;
                    out[rem] += lbox * qr2
                        + qbox * (lj.b.abs() * rk + qr2)
                        + (v.abs() + lbox + qbox) * lj.e_max
                        + rec[rem] * lj.size;
                }
            }
            std::mem::swap(&mut src, &mut dst);
        }
        let rec = &src[..st];
        let v = rec[0];
        let (mut up, mut down) = (0.0, 0.0);
        let mut taylor = self.pad;
        for m in 0..d {
            let g = rec[1 + m];
            let h = rec[1 + d + tri(m, m)];
            let rm = rad[m];
            // max and min of g t + h t^2 over |t| <= rm.
            let corner_up = g.abs() * rm + h * rm * rm;
            let corner_down = -g.abs() * rm + h * rm * rm;
            up += if h < 0.0 && g.abs() < -2.0 * h * rm {
                g * g / (-4.0 * h)
            } else {
                corner_up
            };
            down += if h > 0.0 && g.abs() < 2.0 * h * rm {
                -g * g / (4.0 * h)
            } else {
                corner_down
            };
            let mut part = g.abs() * rm + h.abs() * rm * rm;
            taylor += g.abs() * rm;
            for p in 0..d {
                taylor += 0.5 * self.s2[m * d + p] * rm * rad[p];
                if p > m {
                    let mixed = rec[1 + d + tri(m, p)].abs() * rm * rad[p];
                    up += mixed;
                    down -= mixed;
                    part += 0.5 * mixed;
                } else if p < m {
                    part += 0.5 * rec[1 + d + tri(p, m)].abs() * rm * rad[p];
                }
            }
            share[self.vars[m]] += weight * part;
        }
        // Round-off: the model's sums are relative errors of at most about
        // 1e-12 (5^6 terms); the pad covers the centre's sums.
        let pad = 10.0 * self.pad + (up.abs() + down.abs()) * 1e-10;
        let spread = rec[rem] * (1.0 + 1e-10) + pad;
        Enclosure {
            lo: (v + down - spread).max(v - taylor),
            hi: (v + up + spread).min(v + taylor),
            mid: v,
        }
    }
}
