//! Proven extremes of the rigid-body terms a joint's controller is bounded
//! by: the diagonal inertia `M_ii` (eq. 4.8), the gravity torque `g_i` and
//! the coupling torque `sum_{j != i} M_ij qdd_j + c_i(q, qd)` (eq. 4.11),
//! over the whole joint box, the whole velocity and acceleration box and
//! every payload from 0 to its maximum.
//!
//! # Why it is a proof
//!
//! 1. **Every term is a trigonometric polynomial of degree at most 2 in each
//!    joint angle.** A body's position and axis are products of the joint
//!    rotations `Rz(q_k)`, each appearing once, so they are affine in each
//!    `(cos q_k, sin q_k)`. `M_ab = sum_l m_l (z_a x r_la) . (z_b x r_lb) +
//!    z_a . I_l z_b` multiplies two such factors (`I_l = R I R^T` is one
//!    too), so it has degree at most 2 in each angle; its derivatives, and
//!    with them the Christoffel symbols `Gamma_ijk = (dM_ij/dq_k + dM_ik/dq_j
//!    - dM_jk/dq_i) / 2` that make `c_i = sum_jk Gamma_ijk qd_j qd_k`, keep
//!    that degree; so does `g_i = z_i . (sum_l m_l r_li) x gamma`.
//! 2. **So five samples per angle give the term exactly.** A degree-2
//!    trigonometric polynomial is fixed by its values at `2 pi j / 5`,
//!    `j = 0..5` (a 5-point real DFT), and a tensor product of such grids
//!    fixes a term in `d` angles from `5^d` values. A term never depends on
//!    the angle of a joint `k <= min(a, b)` (`M_ab`) or `k = 0` (everything
//!    but gravity): every body it involves turns rigidly with it; those
//!    angles are left out. The tests check the representation against the
//!    rigid-body dynamics of `mrr-dynamics` at random points.
//! 3. **Over a box, a second-order Taylor model encloses the term.** The
//!    coefficients are contracted one angle at a time, each basis function
//!    written about the box's centre as `a + b h + q h^2 + e` with `|e|`
//!    bounded from the Taylor remainders of cos and sin (`local_basis`).
//!    The value, gradient and every second-order coefficient at the centre
//!    are carried exactly; the third-order products and the `e`s go into a
//!    remainder bounded in absolute value; the quadratic model's range is
//!    bounded per angle (a parabola) plus its mixed terms. The error is
//!    cubic in the box width, and no interval wraps. The result is
//!    intersected with Taylor's theorem with a global second-derivative
//!    bound, `|T(c + h) - T(c) - grad T(c) . h| <= 1/2 sum_km S_km |h_k|
//!    |h_m|`, `S_km = sum |coefficient| f_k f_m`, `f` the frequencies.
//!    An angle a term does not depend on (every coefficient with a nonzero
//!    frequency in it is round-off) is left out, those coefficients counted
//!    in the round-off allowance (a basis product is at most 1).
//! 4. **Over the velocity box**, with `qd_j = s_j u_j v_j`, `s_j = +-1`,
//!    `u_j in [0, 1]`, `qd^T H qd` is at most the sum of the positive parts
//!    of its coefficients `H_jj v_j^2` and `2 s_j s_k H_jk v_j v_k`; the
//!    largest such sum over the sign patterns `s` bounds the maximum, for
//!    `H` entries anywhere in their enclosures, and its mirror the minimum.
//!    The acceleration part is linear, so its maximum is `sum_{j != i}
//!    |M_ij| a_j`.
//! 5. **The payload** is a point mass at the tool centre point. Every term
//!    is affine in its mass, and the coupling for fixed `q` is a maximum of
//!    convex functions of it, so the extremes over the payload range are at
//!    its two ends. One search covers both: its boxes carry their end.
//!
//! A branch and bound keeps the boxes of both payload ends in a max-heap by
//! their upper bound and splits the highest along the angle with the
//! largest share of its enclosure's width (the terms' first- and
//! second-order parts, weighted as they enter the bound), until that bound
//! is within a quarter of the tolerance of the largest value found at a
//! box's centre, or the box budget (the work per end) is spent; a box
//! below the value found is dropped, so an end that does not hold the
//! maximum costs little. Either way the result is the highest upper bound
//! left, so the budget trades tightness, never soundness.
//! Round-off is covered by widening every enclosure by 1e-10 of the term's
//! coefficient sum plus 1e-12 (the sampled values carry relative errors of
//! about 1e-15 and the transform sums at most 5^6 of them; a term that is
//! zero, the gravity torque about a vertical axis, is round-off in any
//! library); the Taylor model's enclosure by ten times that, plus 1e-10 of
//! its own sums.

use mrr_kinematics::Model;
use nalgebra::{Matrix3, Vector3};
use std::collections::BinaryHeap;

/// A proven bound on the maximum of a quantity, and the largest value of it
/// found at a point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Extreme {
    pub bound: f64,
    pub found: f64,
}

/// The most angles a term may depend on: `5^MAX_ANGLES` samples.
pub(crate) const MAX_ANGLES: usize = 6;

/// The chain's constant data.
pub(crate) struct Chain {
    n: usize,
    origins: Vec<(Matrix3<f64>, Vector3<f64>)>,
    mass: Vec<f64>,
    com: Vec<Vector3<f64>>,
    inertia: Vec<Matrix3<f64>>,
    tool: Vector3<f64>,
    /// Gravity in joint 0's frame before its rotation: `O_0^T g`.
    gravity0: Vector3<f64>,
}

/// The chain at one configuration, in the frame of the first moving body.
struct Frames {
    z: Vec<Vector3<f64>>,
    o: Vec<Vector3<f64>>,
    mass: Vec<f64>,
    com: Vec<Vector3<f64>>,
    inertia: Vec<Matrix3<f64>>,
    /// The joint each body moves with.
    att: Vec<usize>,
    gamma: Vector3<f64>,
}

impl Chain {
    pub fn new(model: &Model, gravity: Vector3<f64>) -> Chain {
        let n = model.dof();
        let origins: Vec<_> = (0..n)
            .map(|i| {
                let p = model.joint_origin(i);
                (p.rot, p.pos)
            })
            .collect();
        Chain {
            n,
            gravity0: origins[0].0.transpose() * gravity,
            origins,
            mass: model.bodies[1..].iter().map(|b| b.mass).collect(),
            com: model.bodies[1..].iter().map(|b| b.com).collect(),
            inertia: model.bodies[1..].iter().map(|b| b.inertia).collect(),
            tool: model.tool_offset().pos,
        }
    }

    pub fn dof(&self) -> usize {
        self.n
    }

    /// The chain at angles `q` with a payload of `payload` kg.
    fn frames(&self, q: &[f64], payload: f64) -> Frames {
        let n = self.n;
        let mut f = Frames {
            z: Vec::with_capacity(n),
            o: Vec::with_capacity(n),
            mass: Vec::with_capacity(n + 1),
            com: Vec::with_capacity(n + 1),
            inertia: Vec::with_capacity(n + 1),
            att: Vec::with_capacity(n + 1),
            gamma: Vector3::zeros(),
        };
        let mut rot = Matrix3::identity();
        let mut pos = Vector3::zeros();
        for k in 0..n {
            let a = if k == 0 {
                Matrix3::identity()
            } else {
                pos += rot * self.origins[k].1;
                rot * self.origins[k].0
            };
            f.z.push(a.column(2).into_owned());
            f.o.push(pos);
            rot = if k == 0 {
                Matrix3::identity()
            } else {
                let (s, c) = q[k].sin_cos();
                a * Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
            };
            f.mass.push(self.mass[k]);
            f.com.push(pos + rot * self.com[k]);
            f.inertia.push(rot * self.inertia[k] * rot.transpose());
            f.att.push(k);
        }
        // The payload: a point mass at the tool centre point.
        f.mass.push(payload);
        f.com.push(pos + rot * self.tool);
        f.inertia.push(Matrix3::zeros());
        f.att.push(n - 1);
        // Gravity in joint 0's frame: Rz(q_0)^T O_0^T g.
        let (s, c) = q[0].sin_cos();
        let g = self.gravity0;
        f.gamma = Vector3::new(c * g.x + s * g.y, c * g.y - s * g.x, g.z);
        f
    }
}

impl Frames {
    fn bodies_after(&self, j: usize) -> impl Iterator<Item = usize> + '_ {
        (0..self.att.len()).filter(move |&l| self.att[l] >= j)
    }

    /// `M_ab`.
    fn m(&self, a: usize, b: usize) -> f64 {
        self.bodies_after(a.max(b))
            .map(|l| {
                let ua = self.z[a].cross(&(self.com[l] - self.o[a]));
                let ub = self.z[b].cross(&(self.com[l] - self.o[b]));
                self.mass[l] * ua.dot(&ub) + self.z[a].dot(&(self.inertia[l] * self.z[b]))
            })
            .sum()
    }

    /// `dM_ab / dq_k`: what joint `k` moves turns about its axis (`z_k x x`
    /// for a direction, `z_k x (p - o_k)` for a point, `[z_k] I - I [z_k]`
    /// for an inertia).
    fn dm(&self, a: usize, b: usize, k: usize) -> f64 {
        if k <= a.min(b) {
            return 0.0;
        }
        let (zk, ok) = (self.z[k], self.o[k]);
        let turn = |i: usize| {
            if i > k {
                (zk.cross(&self.z[i]), zk.cross(&(self.o[i] - ok)))
            } else {
                (Vector3::zeros(), Vector3::zeros())
            }
        };
        let ((dza, doa), (dzb, dob)) = (turn(a), turn(b));
        self.bodies_after(a.max(b))
            .map(|l| {
                let moves = self.att[l] >= k;
                let dc = if moves {
                    zk.cross(&(self.com[l] - ok))
                } else {
                    Vector3::zeros()
                };
                let (ra, rb) = (self.com[l] - self.o[a], self.com[l] - self.o[b]);
                let (ua, ub) = (self.z[a].cross(&ra), self.z[b].cross(&rb));
                let dua = dza.cross(&ra) + self.z[a].cross(&(dc - doa));
                let dub = dzb.cross(&rb) + self.z[b].cross(&(dc - dob));
                let inertia = &self.inertia[l];
                let izb = inertia * self.z[b];
                let mut rot = dza.dot(&izb) + self.z[a].dot(&(inertia * dzb));
                if moves {
                    rot += self.z[a].dot(&zk.cross(&izb))
                        - (inertia.transpose() * self.z[a]).dot(&zk.cross(&self.z[b]));
                }
                self.mass[l] * (dua.dot(&ub) + ua.dot(&dub)) + rot
            })
            .sum()
    }

    /// The gravity torque `g_i`, up to sign.
    fn gravity(&self, i: usize) -> f64 {
        let first: Vector3<f64> = self
            .bodies_after(i)
            .map(|l| (self.com[l] - self.o[i]) * self.mass[l])
            .sum();
        self.z[i].dot(&first.cross(&self.gamma))
    }

    /// The terms quantity `q` of joint `i` is made of: `M_ii`; `g_i`; or
    /// `M_ij` for every `j` (0 in place of `M_ii`, which the coupling
    /// leaves out) followed by the Coriolis form `H_jk = Gamma_ijk`, packed
    /// upper triangle ([`tri`]).
    fn terms(&self, i: usize, q: Quantity, out: &mut Vec<f64>) {
        out.clear();
        let n = self.z.len();
        match q {
            Quantity::InertiaMax | Quantity::InertiaMin => out.push(self.m(i, i)),
            Quantity::Gravity => out.push(self.gravity(i)),
            Quantity::Coupling => {
                out.extend((0..n).map(|j| if j == i { 0.0 } else { self.m(i, j) }));
                for k in 0..n {
                    for j in 0..=k {
                        out.push(0.5 * (self.dm(i, j, k) + self.dm(i, k, j) - self.dm(j, k, i)));
                    }
                }
            }
        }
    }
}

/// A trigonometric polynomial of degree at most 2 in each of `d` angles:
/// coefficients on the basis `1, cos x, sin x, cos 2x, sin 2x` per angle,
/// index `sum_k b_k 5^k`. The angles are `vars` of the search's box; the
/// ones a term does not depend on are left out (their coefficients are
/// round-off, counted in `pad`).
struct TrigPoly {
    d: usize,
    vars: Vec<usize>,
    c: Vec<f64>,
    /// Global bounds of the second derivatives, `d x d`.
    s2: Vec<f64>,
    /// Round-off allowance, plus the coefficients left out.
    pad: f64,
}

/// Basis values and derivatives at `x`.
fn basis(x: f64) -> ([f64; 5], [f64; 5]) {
    let (s, c) = x.sin_cos();
    let (s2, c2) = (2.0 * x).sin_cos();
    ([1.0, c, s, c2, s2], [0.0, -s, c, -2.0 * s2, 2.0 * c2])
}

const FREQ: [f64; 5] = [0.0, 1.0, 1.0, 2.0, 2.0];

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

/// Index of `h_m h_p`, `m <= p`, among the quadratic terms.
fn tri(m: usize, p: usize) -> usize {
    p * (p + 1) / 2 + m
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
    /// From the values on the grid `2 pi j / 5` in every angle (index `sum_k
    /// j_k 5^k`), by a 5-point real DFT along each angle.
    fn from_samples(d: usize, mut v: Vec<f64>) -> TrigPoly {
        let size = v.len();
        let grid: Vec<[f64; 5]> = (0..5)
            .map(|j| basis(std::f64::consts::TAU * j as f64 / 5.0).0)
            .collect();
        let mut fiber = [0.0; 5];
        for axis in 0..d {
            let stride = 5usize.pow(axis as u32);
            for start in (0..size).filter(|s| (s / stride).is_multiple_of(5)) {
                for (j, f) in fiber.iter_mut().enumerate() {
                    *f = v[start + j * stride];
                }
                for b in 0..5 {
                    let w = if b == 0 { 0.2 } else { 0.4 };
                    v[start + b * stride] = w * (0..5).map(|j| fiber[j] * grid[j][b]).sum::<f64>();
                }
            }
        }
        let total: f64 = v.iter().map(|c| c.abs()).sum();
        // An angle the term does not depend on: every coefficient with a
        // nonzero frequency in it is round-off. Leave those coefficients
        // out and count them in the pad (a basis product is at most 1).
        let negligible = 1e-13 * total;
        let mut dropped = 0.0;
        let mut keep: Vec<usize> = Vec::with_capacity(d);
        let mut digits: Vec<usize> = (0..d).collect();
        let mut c = v;
        let mut dd = d;
        let mut axis = 0;
        while axis < dd {
            let stride = 5usize.pow(axis as u32);
            let outside: f64 = c
                .iter()
                .enumerate()
                .filter(|(idx, _)| !(idx / stride).is_multiple_of(5))
                .map(|(_, x)| x.abs())
                .sum();
            if outside <= negligible {
                dropped += outside;
                c = c
                    .iter()
                    .enumerate()
                    .filter(|(idx, _)| (idx / stride).is_multiple_of(5))
                    .map(|(_, &x)| x)
                    .collect();
                digits.remove(axis);
                dd -= 1;
            } else {
                keep.push(digits[axis]);
                axis += 1;
            }
        }
        let d = dd;
        let mut s2 = vec![0.0; d * d];
        for (idx, &x) in c.iter().enumerate() {
            let f: Vec<f64> = (0..d)
                .map(|k| FREQ[(idx / 5usize.pow(k as u32)) % 5])
                .collect();
            for k in 0..d {
                for m in 0..d {
                    s2[k * d + m] += x.abs() * f[k] * f[m];
                }
            }
        }
        TrigPoly {
            d,
            vars: keep,
            c,
            s2,
            pad: 1e-10 * total + 1e-12 + dropped * (1.0 + 1e-12),
        }
    }

    /// Coefficients a box evaluation passes over.
    fn len(&self) -> usize {
        self.c.len()
    }

    /// Value and gradient (over this term's own angles) at the point `x`
    /// of the search's box, contracting one angle at a time (the first
    /// angle is the fastest index).
    #[cfg(test)]
    fn eval(&self, x: &[f64], grad: &mut [f64]) -> f64 {
        // tensors[0]: contracted with the basis so far; tensors[1 + k]: with
        // the derivative's basis on angle k.
        let mut tensors: Vec<Vec<f64>> = vec![self.c.clone()];
        for (axis, &var) in self.vars.iter().enumerate() {
            let (b, db) = basis(x[var]);
            let len = tensors[0].len() / 5;
            let contract = |t: &[f64], w: &[f64; 5]| -> Vec<f64> {
                (0..len)
                    .map(|g| (0..5).map(|j| t[5 * g + j] * w[j]).sum())
                    .collect()
            };
            let mut next: Vec<Vec<f64>> = Vec::with_capacity(axis + 2);
            next.push(contract(&tensors[0], &b));
            for t in &tensors[1..] {
                next.push(contract(t, &b));
            }
            next.push(contract(&tensors[0], &db));
            tensors = next;
        }
        for (k, g) in grad.iter_mut().enumerate().take(self.d) {
            *g = tensors[1 + k][0];
        }
        tensors[0].first().copied().unwrap_or(0.0)
    }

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
    fn enclose(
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

/// A proven upper bound of `max |qd^T H qd|` over `|qd_j| <= v_j`, for `H`
/// entries anywhere in `[lo, hi]` (packed upper triangle, [`tri`]).
///
/// With `qd_j = s_j u_j v_j`, `s_j = +-1`, `u_j in [0, 1]`: `qd^T H qd =
/// sum_j H_jj v_j^2 u_j^2 + 2 sum_{j<k} s_j s_k H_jk v_j v_k u_j u_k`, at
/// most the sum of the positive parts of its coefficients; so the maximum
/// over the box is at most the largest of these sums over the sign
/// patterns `s` (`s` and `-s` give the same), and the minimum mirrors it.
/// Above 7 joints every pair takes its worst sign.
fn form_bound(lo: &[f64], hi: &[f64], v: &[f64]) -> f64 {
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
fn form_found(h: &[f64], v: &[f64], qd: &mut [f64]) -> f64 {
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

/// The quantity of one joint a search bounds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Quantity {
    /// `max M_ii`.
    InertiaMax,
    /// `max -M_ii`, so `min M_ii = -bound`.
    InertiaMin,
    /// `max |g_i|`.
    Gravity,
    /// `max |sum_{j != i} M_ij qdd_j + c_i|` over the motion box.
    Coupling,
}

/// What a search needs besides the chain.
pub(crate) struct Search<'a> {
    pub limits: &'a [(f64, f64)],
    pub payload_max: f64,
    pub velocity: &'a [f64],
    pub acceleration: &'a [f64],
    pub tolerance: f64,
    pub work: usize,
}

struct Node {
    upper: f64,
    /// The payload end.
    end: usize,
    split: usize,
    lo: Vec<f64>,
    hi: Vec<f64>,
}

impl PartialEq for Node {
    fn eq(&self, o: &Self) -> bool {
        self.upper.total_cmp(&o.upper).is_eq()
    }
}
impl Eq for Node {}
impl PartialOrd for Node {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Node {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        self.upper.total_cmp(&o.upper)
    }
}

impl Chain {
    /// The joints whose angle `quantity` of joint `i` depends on.
    fn angles(&self, i: usize, quantity: Quantity) -> Vec<usize> {
        (0..self.n)
            .filter(|&k| match quantity {
                Quantity::InertiaMax | Quantity::InertiaMin => k > i,
                Quantity::Gravity => true,
                Quantity::Coupling => k > 0,
            })
            .collect()
    }

    /// Each term of `quantity` as a trigonometric polynomial in `angles`.
    fn polys(&self, i: usize, quantity: Quantity, angles: &[usize], payload: f64) -> Vec<TrigPoly> {
        let d = angles.len();
        let size = 5usize.pow(d as u32);
        let mut q = vec![0.0; self.n];
        let mut out = Vec::new();
        let mut samples: Vec<Vec<f64>> = Vec::new();
        for idx in 0..size {
            let mut r = idx;
            for &k in angles {
                q[k] = std::f64::consts::TAU * (r % 5) as f64 / 5.0;
                r /= 5;
            }
            self.frames(&q, payload).terms(i, quantity, &mut out);
            if samples.is_empty() {
                samples = vec![Vec::with_capacity(size); out.len()];
            }
            for (s, &v) in samples.iter_mut().zip(&out) {
                s.push(v);
            }
        }
        samples
            .into_iter()
            .map(|s| TrigPoly::from_samples(d, s))
            .collect()
    }

    /// Branch and bound for `quantity` of joint `i` (a term may depend on at
    /// most [`MAX_ANGLES`] angles).
    pub fn extreme(&self, i: usize, quantity: Quantity, s: &Search) -> Extreme {
        let ends: &[f64] = if s.payload_max > 0.0 {
            &[0.0, s.payload_max]
        } else {
            &[0.0]
        };
        self.search(i, quantity, s, ends)
    }

    /// One branch and bound over the boxes of every payload end: a box of
    /// an end whose bound falls below what another end reaches is never
    /// split, so the budget goes where the maximum is.
    fn search(&self, i: usize, quantity: Quantity, s: &Search, ends: &[f64]) -> Extreme {
        let n = self.n;
        let angles = self.angles(i, quantity);
        let d = angles.len();
        let ends: Vec<Vec<TrigPoly>> = ends
            .iter()
            .map(|&payload| self.polys(i, quantity, &angles, payload))
            .collect();
        // The work budget, per payload end: a box costs a pass over every
        // coefficient.
        let per_box: usize = ends
            .iter()
            .map(|polys| polys.iter().map(TrigPoly::len).sum::<usize>())
            .max()
            .unwrap_or(1);
        let boxes = ends.len() * (s.work / per_box.max(1)).max(16);
        let terms = ends[0].len();
        // Each term's weight in the bound: 1, or the acceleration and
        // velocity bounds it is multiplied by in the coupling.
        let weights: Vec<f64> = match quantity {
            Quantity::Coupling => (0..n)
                .map(|j| if j == i { 0.0 } else { s.acceleration[j] })
                .chain((0..n).flat_map(|k| {
                    (0..=k).map(move |j| {
                        let twice = if j == k { 1.0 } else { 2.0 };
                        twice * s.velocity[j] * s.velocity[k]
                    })
                }))
                .collect(),
            _ => vec![1.0],
        };
        let mut ws = Workspace::new();
        let (mut lo_t, mut hi_t, mut mid_t) =
            (vec![0.0; terms], vec![0.0; terms], vec![0.0; terms]);
        let mut full = vec![0.0; n * n];
        let mut qd = vec![0.0; n];
        let (mut c, mut r, mut share) = (vec![0.0; d], vec![0.0; d], vec![0.0; d]);
        // The upper bound and the centre's value over a box, and the angle
        // to split it along: the one with the largest share of the width.
        let mut evaluate = |end: usize, lo: &[f64], hi: &[f64]| -> (f64, f64, usize) {
            for k in 0..d {
                c[k] = 0.5 * (lo[k] + hi[k]);
                r[k] = 0.5 * (hi[k] - lo[k]);
            }
            share.iter_mut().for_each(|x| *x = 0.0);
            for (t, p) in ends[end].iter().enumerate() {
                let e = p.enclose(&c, &r, &mut ws, weights[t], &mut share);
                (lo_t[t], hi_t[t], mid_t[t]) = (e.lo, e.hi, e.mid);
            }
            let split = (0..d)
                .filter(|&k| r[k] > 0.0)
                .max_by(|&a, &b| share[a].total_cmp(&share[b]))
                .unwrap_or(0);
            let (upper, found) = match quantity {
                Quantity::InertiaMax => (hi_t[0], mid_t[0]),
                Quantity::InertiaMin => (-lo_t[0], -mid_t[0]),
                Quantity::Gravity => (lo_t[0].abs().max(hi_t[0].abs()), mid_t[0].abs()),
                Quantity::Coupling => {
                    let (mut upper, mut found) = (0.0, 0.0);
                    for j in (0..n).filter(|&j| j != i) {
                        upper += lo_t[j].abs().max(hi_t[j].abs()) * s.acceleration[j];
                        found += mid_t[j].abs() * s.acceleration[j];
                    }
                    upper = upper * (1.0 + 1e-12) + form_bound(&lo_t[n..], &hi_t[n..], s.velocity);
                    for k in 0..n {
                        for j in 0..=k {
                            full[j * n + k] = mid_t[n + tri(j, k)];
                            full[k * n + j] = mid_t[n + tri(j, k)];
                        }
                    }
                    (upper, found + form_found(&full, s.velocity, &mut qd))
                }
            };
            (upper, found, split)
        };
        let lo0: Vec<f64> = angles.iter().map(|&k| s.limits[k].0).collect();
        let hi0: Vec<f64> = angles.iter().map(|&k| s.limits[k].1).collect();
        let mut heap = BinaryHeap::new();
        let mut found = f64::NEG_INFINITY;
        let mut evaluations = 0;
        for end in 0..ends.len() {
            let (upper, value, split) = evaluate(end, &lo0, &hi0);
            evaluations += 1;
            found = found.max(value);
            heap.push(Node {
                upper,
                end,
                split,
                lo: lo0.clone(),
                hi: hi0.clone(),
            });
        }
        // A quantity that is zero (gravity about a vertical axis) is bounded
        // to this absolute tolerance.
        let atol = 1e-9;
        // The search refines to a quarter of the tolerance while the budget
        // lasts: a box is cheap where a term has few angles, and the bound
        // lands well inside the tolerance instead of at its edge.
        let gap = 0.25 * s.tolerance;
        while let Some(top) = heap.peek() {
            if top.upper - found <= gap * found.abs() + atol || evaluations + 2 > boxes {
                break;
            }
            let Some(node) = heap.pop() else { break };
            let k = node.split;
            if d == 0 || node.hi[k] <= node.lo[k] {
                heap.push(node);
                break;
            }
            let mid = 0.5 * (node.lo[k] + node.hi[k]);
            for (a, b) in [(node.lo[k], mid), (mid, node.hi[k])] {
                let (mut lo, mut hi) = (node.lo.clone(), node.hi.clone());
                (lo[k], hi[k]) = (a, b);
                let (upper, value, split) = evaluate(node.end, &lo, &hi);
                evaluations += 1;
                found = found.max(value);
                if upper > found {
                    heap.push(Node {
                        upper,
                        end: node.end,
                        split,
                        lo,
                        hi,
                    });
                }
            }
        }
        let bound = heap.peek().map_or(found, |t| t.upper.max(found));
        Extreme { bound, found }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mrr_dynamics::{Payload, Rigid};

    /// The trigonometric representation reproduces the rigid-body dynamics
    /// of `mrr-dynamics` (an independent RNEA and CRBA) at random points:
    /// the degree argument and the Christoffel symbols both hold.
    #[test]
    fn terms_match_the_rigid_body_dynamics_at_random_points() {
        let cat = mrr_catalog::embedded().unwrap();
        for id in ["puma", "esi-config1"] {
            let model = Model::new(&mrr_assembly::resolve(&cat, id).unwrap()).unwrap();
            let n = model.dof();
            let chain = Chain::new(&model, Vector3::new(0.0, 0.0, -mrr_dynamics::G0));
            let payload = 7.0;
            let mut rigid = Rigid::new(&model, Some(&Payload::point(payload)));
            for i in 0..n {
                let polys = |q| {
                    let a = chain.angles(i, q);
                    (chain.polys(i, q, &a, payload), a)
                };
                let (mi, ai) = polys(Quantity::InertiaMax);
                let (gi, ag) = polys(Quantity::Gravity);
                let (ci, ac) = polys(Quantity::Coupling);
                let mut state = 12345u64 + i as u64;
                let mut rand = || {
                    state = state
                        .wrapping_mul(6364136223846793005)
                        .wrapping_add(1442695040888963407);
                    ((state >> 11) as f64 / (1u64 << 53) as f64) * 6.0 - 3.0
                };
                for _ in 0..5 {
                    let q: Vec<f64> = (0..n).map(|_| rand()).collect();
                    let qd: Vec<f64> = (0..n).map(|_| rand()).collect();
                    let at = |a: &[usize]| a.iter().map(|&k| q[k]).collect::<Vec<f64>>();
                    let mut grad = vec![0.0; n];
                    let m = rigid.mass_matrix(&q).clone();
                    let mut g = vec![0.0; n];
                    rigid.gravity_torques(&q, &mut g);
                    let mut c = vec![0.0; n];
                    rigid.coriolis(&q, &qd, &mut c);
                    let mii = mi[0].eval(&at(&ai), &mut grad);
                    assert!(
                        (mii - m[(i, i)]).abs() < 1e-9 * (1.0 + m[(i, i)].abs()),
                        "{id} M{i}{i}"
                    );
                    let gv = gi[0].eval(&at(&ag), &mut grad);
                    assert!(
                        (gv.abs() - g[i].abs()).abs() < 1e-9 * (1.0 + g[i].abs()),
                        "{id} g{i}"
                    );
                    let xc = at(&ac);
                    for j in (0..n).filter(|&j| j != i) {
                        let mij = ci[j].eval(&xc, &mut grad);
                        assert!(
                            (mij - m[(i, j)]).abs() < 1e-9 * (1.0 + m[(i, j)].abs()),
                            "{id} M{i}{j}"
                        );
                    }
                    let form: f64 = (0..n)
                        .flat_map(|j| (0..n).map(move |k| (j, k)))
                        .map(|(j, k)| {
                            ci[n + tri(j.min(k), j.max(k))].eval(&xc, &mut grad) * qd[j] * qd[k]
                        })
                        .sum();
                    assert!(
                        (form - c[i]).abs() < 1e-9 * (1.0 + c[i].abs()),
                        "{id} c{i}: {form} vs {}",
                        c[i]
                    );
                }
            }
        }
    }

    /// The Taylor enclosure holds at points inside a box and shrinks with it.
    #[test]
    fn enclosures_hold_and_shrink_with_the_box() {
        let cat = mrr_catalog::embedded().unwrap();
        let model = Model::new(&mrr_assembly::resolve(&cat, "puma").unwrap()).unwrap();
        let chain = Chain::new(&model, Vector3::new(0.0, 0.0, -mrr_dynamics::G0));
        let a = chain.angles(1, Quantity::Gravity);
        let p = &chain.polys(1, Quantity::Gravity, &a, 13.6)[0];
        let mut grad = vec![0.0; a.len()];
        let mut ws = Workspace::new();
        let centre = vec![0.2; a.len()];
        let mut spreads = Vec::new();
        for r in [0.2, 0.1, 0.05] {
            let half = vec![r; a.len()];
            let mut share = vec![0.0; a.len()];
            let e = p.enclose(&centre, &half, &mut ws, 1.0, &mut share);
            let (lo, hi) = (e.lo, e.hi);
            for s in 0..27 {
                let x: Vec<f64> = (0..a.len())
                    .map(|k| 0.2 + r * (((s / 3usize.pow(k as u32)) % 3) as f64 - 1.0))
                    .collect();
                let v = p.eval(&x, &mut grad);
                assert!(lo <= v && v <= hi);
            }
            spreads.push(hi - lo);
        }
        // First order dominates, so halving the box about halves the spread;
        // the second-order part falls by four.
        assert!(
            spreads[1] < 0.6 * spreads[0] && spreads[2] < 0.6 * spreads[1],
            "{spreads:?}"
        );
    }

    /// One box's enclosure of every term holds the term's values at random
    /// points inside it: the representation's own values, and the mass
    /// matrix, gravity torques and Coriolis torque of `mrr-dynamics`
    /// (through the velocity form's bound), on boxes from the whole joint
    /// box down to a few degrees.
    #[test]
    fn one_box_encloses_the_terms_at_random_points_inside_it() {
        let cat = mrr_catalog::embedded().unwrap();
        let mut state = 99u64;
        let mut rand = move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for (id, points) in [("puma6", 40), ("puma", 200)] {
            let model = Model::new(&mrr_assembly::resolve(&cat, id).unwrap()).unwrap();
            let n = model.dof();
            let limits: Vec<(f64, f64)> = model.limits().collect();
            let chain = Chain::new(&model, Vector3::new(0.0, 0.0, -mrr_dynamics::G0));
            let payload = 13.6;
            let mut rigid = Rigid::new(&model, Some(&Payload::point(payload)));
            let mut ws = Workspace::new();
            let velocity = vec![0.8; n];
            for i in 0..n {
                for quantity in [Quantity::InertiaMax, Quantity::Gravity, Quantity::Coupling] {
                    let angles = chain.angles(i, quantity);
                    let d = angles.len();
                    let polys = chain.polys(i, quantity, &angles, payload);
                    for scale in [1.0, 0.4, 0.05] {
                        // A random box of `scale` times the joint box.
                        let (mut lo, mut hi) = (vec![0.0; d], vec![0.0; d]);
                        for (k, &a) in angles.iter().enumerate() {
                            let (l, h) = limits[a];
                            let w = scale * (h - l);
                            lo[k] = l + (h - l - w) * rand();
                            hi[k] = lo[k] + w;
                        }
                        let c: Vec<f64> = lo.iter().zip(&hi).map(|(a, b)| 0.5 * (a + b)).collect();
                        let r: Vec<f64> = lo.iter().zip(&hi).map(|(a, b)| 0.5 * (b - a)).collect();
                        let mut share = vec![0.0; d];
                        let e: Vec<Enclosure> = polys
                            .iter()
                            .map(|p| p.enclose(&c, &r, &mut ws, 1.0, &mut share))
                            .collect();
                        let lo_t: Vec<f64> = e.iter().map(|e| e.lo).collect();
                        let hi_t: Vec<f64> = e.iter().map(|e| e.hi).collect();
                        let mut grad = vec![0.0; d];
                        for _ in 0..points {
                            let x: Vec<f64> =
                                (0..d).map(|k| lo[k] + (hi[k] - lo[k]) * rand()).collect();
                            for (t, p) in polys.iter().enumerate() {
                                let v = p.eval(&x, &mut grad);
                                assert!(
                                    lo_t[t] <= v && v <= hi_t[t],
                                    "{id} joint {i} {quantity:?} term {t} scale {scale}: {v} outside [{}, {}]",
                                    lo_t[t],
                                    hi_t[t]
                                );
                            }
                            let mut q: Vec<f64> = (0..n).map(|_| 6.0 * rand() - 3.0).collect();
                            for (k, &a) in angles.iter().enumerate() {
                                q[a] = x[k];
                            }
                            let m = rigid.mass_matrix(&q).clone();
                            let inside = |t: usize, v: f64| {
                                let tol = 1e-9 * (1.0 + v.abs());
                                lo_t[t] - tol <= v && v <= hi_t[t] + tol
                            };
                            match quantity {
                                Quantity::InertiaMax => {
                                    assert!(inside(0, m[(i, i)]), "{id} M{i}{i}")
                                }
                                Quantity::Gravity => {
                                    let mut g = vec![0.0; n];
                                    rigid.gravity_torques(&q, &mut g);
                                    let b = lo_t[0].abs().max(hi_t[0].abs());
                                    assert!(g[i].abs() <= b + 1e-9 * (1.0 + b), "{id} g{i}");
                                }
                                _ => {
                                    for j in (0..n).filter(|&j| j != i) {
                                        assert!(inside(j, m[(i, j)]), "{id} M{i}{j}");
                                    }
                                    let qd: Vec<f64> =
                                        velocity.iter().map(|v| v * (2.0 * rand() - 1.0)).collect();
                                    let mut cor = vec![0.0; n];
                                    rigid.coriolis(&q, &qd, &mut cor);
                                    let b = form_bound(&lo_t[n..], &hi_t[n..], &velocity);
                                    assert!(
                                        cor[i].abs() <= b + 1e-9 * (1.0 + b),
                                        "{id} c{i}: {} > {b}",
                                        cor[i]
                                    );
                                }
                            }
                        }
                    }
                }
            }
        }
    }

    /// The sign-pattern bound of the velocity form is exact for a fixed
    /// matrix whose maximum is at a vertex, and never below a brute-force
    /// search over a grid of the box.
    #[test]
    fn the_form_bound_holds_and_is_exact_at_vertices() {
        let n = 3;
        // H = [[1, -2, 0.5], [-2, 0, 1], [0.5, 1, -1]], packed upper.
        let full = [1.0, -2.0, 0.5, -2.0, 0.0, 1.0, 0.5, 1.0, -1.0];
        let mut packed = vec![0.0; 6];
        for k in 0..n {
            for j in 0..=k {
                packed[tri(j, k)] = full[j * n + k];
            }
        }
        let v = [1.0, 0.5, 2.0];
        let b = form_bound(&packed, &packed, &v);
        let mut best = 0.0f64;
        let steps = 40;
        for a in 0..=steps {
            for bb in 0..=steps {
                for cc in 0..=steps {
                    let t = [a, bb, cc].map(|s| 2.0 * s as f64 / steps as f64 - 1.0);
                    let qd: Vec<f64> = (0..n).map(|j| t[j] * v[j]).collect();
                    let f: f64 = (0..n)
                        .flat_map(|j| (0..n).map(move |k| (j, k)))
                        .map(|(j, k)| full[j * n + k] * qd[j] * qd[k])
                        .sum();
                    best = best.max(f.abs());
                }
            }
        }
        assert!(best <= b, "{best} > {b}");
        // Every pair's worst sign at once would give 1 + 2 * (1 + 2 + 2) = 11
        // for the maximum, or 4 + 11 = 15 with the negative diagonal; the
        // sign patterns find the vertex (1, -1, -1)'s value.
        assert!(b < 15.0 * (1.0 - 1e-9), "{b}");
        let mut qd = vec![0.0; n];
        let found = form_found(&full, &v, &mut qd);
        assert!(
            found <= b * (1.0 + 1e-12) && found > 0.8 * b,
            "{found} vs {b}"
        );
    }
}
