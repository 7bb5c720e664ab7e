//! Denavit-Hartenberg parameters extracted from the joint axis lines.
//!
//! Standard (distal) DH, as in the thesis's PUMA table (figure 2.8): frame
//! i sits on the axis of joint i + 1, and row i maps frame i-1 to frame i by
//! `Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)`, with `theta_i = q_i +
//! theta_offset_i`. The line after the last joint is the tool's z axis, so
//! the last row places frame n on the tool's approach line.
//!
//! Deterministic choices where DH leaves freedom:
//! - frame 0: on joint 1's axis at the foot of the root origin, with x_0 = x_1
//!   (so theta_offset_1 = 0);
//! - intersecting axes: x_i = +-(z_{i-1} x z_i), the sign that keeps x_i
//!   closest to x_{i-1} (for i = 1: positive along the first of the root's
//!   x, y, z axes it is not perpendicular to); a tie takes +;
//! - parallel axes: the common normal through o_{i-1} (d_i = 0);
//! - collinear axes: o_i = o_{i-1} and x_i = x_{i-1} (a_i = d_i = 0).
//!
//! Modified (proximal, Craig) DH is derived exactly from the standard table:
//! modified row i is `(a_{i-1}, alpha_{i-1}, d_i, theta_i)`, mapping frame
//! i-1 to i by `Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i) Tz(d_i)`, and the
//! tool transform absorbs `Tx(a_n) Rx(alpha_n)`.

use crate::model::Model;
use crate::pose::Pose;
use nalgebra::{Matrix3, Vector3};

const EPS: f64 = 1e-9;

/// Which DH convention a table uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Convention {
    /// Standard (distal) DH.
    Standard,
    /// Modified (proximal, Craig) DH.
    Modified,
}

impl Convention {
    /// `standard` or `modified`.
    pub fn as_str(self) -> &'static str {
        match self {
            Convention::Standard => "standard",
            Convention::Modified => "modified",
        }
    }
}

/// One DH row. In the modified convention, `a` and `alpha` are a_{i-1} and
/// alpha_{i-1}.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DhRow {
    /// Link length, m.
    pub a: f64,
    /// Link twist, rad.
    pub alpha: f64,
    /// Link offset, m.
    pub d: f64,
    /// Joint angle at q = 0, rad.
    pub theta_offset: f64,
}

/// A DH table with the transforms that complete it.
#[derive(Debug, Clone, PartialEq)]
pub struct DhTable {
    /// The convention.
    pub convention: Convention,
    /// One row per joint.
    pub rows: Vec<DhRow>,
    /// Frame 0 in the root frame.
    pub base: Pose,
    /// The tool centre point in frame n.
    pub tool: Pose,
}

fn frame(o: Vector3<f64>, x: Vector3<f64>, z: Vector3<f64>) -> Pose {
    Pose {
        rot: Matrix3::from_columns(&[x, z.cross(&x), z]),
        pos: o,
    }
}

fn angle_about(from: &Vector3<f64>, to: &Vector3<f64>, axis: &Vector3<f64>) -> f64 {
    from.cross(to).dot(axis).atan2(from.dot(to))
}

/// The unit vector perpendicular to `z` nearest to the first root axis it
/// is not parallel to.
fn perpendicular_to(z: &Vector3<f64>) -> Vector3<f64> {
    for e in [Vector3::x(), Vector3::y(), Vector3::z()] {
        let v = e - z * z.dot(&e);
        if v.norm() > 1e-6 {
            return v.normalize();
        }
    }
    Vector3::x()
}

/// Orient `x` (a sign-free choice) to be closest to `prev`, or for the
/// first joint, positive along the first root axis it is not perpendicular to.
fn orient(x: Vector3<f64>, prev: Option<&Vector3<f64>>) -> Vector3<f64> {
    match prev {
        Some(p) => {
            if x.dot(p) < -EPS {
                -x
            } else {
                x
            }
        }
        None => {
            for k in 0..3 {
                if x[k].abs() > 1e-6 {
                    return if x[k] < 0.0 { -x } else { x };
                }
            }
            x
        }
    }
}

/// One DH transform `Rz(theta) Tz(d) Tx(a) Rx(alpha)`.
pub fn standard_link(row: &DhRow, q: f64) -> Pose {
    let (st, ct) = (q + row.theta_offset).sin_cos();
    let (sa, ca) = row.alpha.sin_cos();
    Pose {
        rot: Matrix3::new(ct, -st * ca, st * sa, st, ct * ca, -ct * sa, 0.0, sa, ca),
        pos: Vector3::new(row.a * ct, row.a * st, row.d),
    }
}

/// One modified DH transform `Rx(alpha) Tx(a) Rz(theta) Tz(d)`.
pub fn modified_link(row: &DhRow, q: f64) -> Pose {
    let (st, ct) = (q + row.theta_offset).sin_cos();
    let (sa, ca) = row.alpha.sin_cos();
    Pose {
        rot: Matrix3::new(ct, -st, 0.0, st * ca, ct * ca, -sa, st * sa, ct * sa, ca),
        pos: Vector3::new(row.a, -sa * row.d, ca * row.d),
    }
}

impl DhTable {
    /// Extract the standard DH table of a model from its axis lines at q = 0.
    pub fn standard(model: &Model) -> DhTable {
        let n = model.dof();
        let q0 = vec![0.0; n];
        let mut lines = vec![(Vector3::zeros(), Vector3::z()); n];
        model.axes(&q0, &mut lines);
        let tool_world = model.tool_pose(&q0);
        lines.push((tool_world.pos, tool_world.z_axis()));

        let (p1, z0) = lines[0];
        let mut o_prev = p1 + z0 * z0.dot(&(-p1));
        let mut x_prev: Option<Vector3<f64>> = None;
        let mut frames = Vec::with_capacity(n + 1);
        let mut rows = Vec::with_capacity(n);
        let mut z_prev = z0;
        let mut base = Pose::IDENTITY;
        for i in 0..n {
            let (pb, zb) = lines[i + 1];
            let ua = z_prev;
            let cross = ua.cross(&zb);
            let (o, x) = if cross.norm() > EPS {
                // Closest points of the line through o_prev along ua and line b.
                let w0 = o_prev - pb;
                let b = ua.dot(&zb);
                let (d, e) = (ua.dot(&w0), zb.dot(&w0));
                let denom = 1.0 - b * b;
                let s = (b * e - d) / denom;
                let t = (e - b * d) / denom;
                let fa = o_prev + ua * s;
                let fb = pb + zb * t;
                let v = fb - fa;
                if v.norm() > EPS {
                    (fb, v.normalize())
                } else {
                    (fb, orient(cross.normalize(), x_prev.as_ref()))
                }
            } else {
                let o = pb + zb * zb.dot(&(o_prev - pb));
                let v = o - o_prev;
                if v.norm() > EPS {
                    (o, v.normalize())
                } else {
                    (o_prev, x_prev.unwrap_or_else(|| perpendicular_to(&ua)))
                }
            };
            let xp = *x_prev.get_or_insert_with(|| {
                base = frame(o_prev, x, ua);
                x
            });
            let delta = o - o_prev;
            rows.push(DhRow {
                a: delta.dot(&x),
                alpha: angle_about(&ua, &zb, &x),
                d: delta.dot(&ua),
                theta_offset: angle_about(&xp, &x, &ua),
            });
            let f = frame(o, x, zb);
            frames.push(f);
            o_prev = o;
            x_prev = Some(x);
            z_prev = zb;
        }
        let last = frames.last().copied().unwrap_or(base);
        DhTable {
            convention: Convention::Standard,
            rows,
            base,
            tool: last.inverse() * tool_world,
        }
    }

    /// The same kinematics in modified DH.
    pub fn to_modified(&self) -> DhTable {
        match self.convention {
            Convention::Modified => self.clone(),
            Convention::Standard => {
                let mut rows = Vec::with_capacity(self.rows.len());
                let (mut a, mut alpha) = (0.0, 0.0);
                for r in &self.rows {
                    rows.push(DhRow {
                        a,
                        alpha,
                        d: r.d,
                        theta_offset: r.theta_offset,
                    });
                    a = r.a;
                    alpha = r.alpha;
                }
                let tail = Pose::translation(a, 0.0, 0.0) * Pose::rot_x(alpha);
                DhTable {
                    convention: Convention::Modified,
                    rows,
                    base: self.base,
                    tool: tail * self.tool,
                }
            }
        }
    }

    /// The tool pose through the table.
    pub fn fk(&self, q: &[f64]) -> Pose {
        let mut t = self.base;
        for (r, &qi) in self.rows.iter().zip(q) {
            let l = match self.convention {
                Convention::Standard => standard_link(r, qi),
                Convention::Modified => modified_link(r, qi),
            };
            t = t * l;
        }
        t * self.tool
    }
}
