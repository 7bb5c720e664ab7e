//! Closed-form wrist inverse kinematics for a 6-joint arm whose last three
//! axes meet at one point (a spherical wrist), by decoupling (Pieper):
//! the target fixes the wrist centre, the first three joints place it, and
//! the wrist's three angles follow in closed form from the orientation, by
//! Paden and Kahan's subproblems on the joint screws at q = 0.
//!
//! For a revolute chain, `T(q) = exp(xi_1 q_1) ... exp(xi_n q_n) T(0)` (the
//! product of exponentials), with `xi_i` joint i's axis at q = 0 (the
//! model's [`Model::axes`]). The wrist centre `c` lies on axes 4, 5 and 6,
//! so those joints leave it where it is: `c(q) = exp(xi_1 q_1) exp(xi_2 q_2)
//! exp(xi_3 q_3) c(0)`, and the tool's offset from it in the tool frame,
//! `d = R(q)^T (p(q) - c(q))`, is the same at every q. For a target
//! `(p_t, R_t)` the wrist centre is `p_t - R_t d`; a damped least-squares
//! search over the first three joints places it (a closed form for a
//! general 3R arm is a quartic in one angle, and a seeded multi-start
//! finds its roots within the limits); then `W = exp(w_4 q_4) exp(w_5 q_5)
//! exp(w_6 q_6) = P^T R_t R(0)^T`, P the first three joints' rotation:
//! subproblem 2 on the axis of joint 6 gives `(q_4, q_5)`, two pairs at
//! most, and subproblem 1 on a vector across joint 6's axis gives `q_6`.

use crate::ik::{IkSolution, PoseIkOptions};
use crate::model::Model;
use crate::pose::Pose;
use nalgebra::{Matrix3, Rotation3, Unit, Vector3};

/// A spherical wrist found in a model: the joint screws at q = 0 and the
/// wrist geometry.
#[derive(Debug, Clone)]
pub struct SphericalWrist {
    /// Each joint's axis at q = 0: a point on it and its unit direction.
    axes: [(Vector3<f64>, Vector3<f64>); 6],
    /// The wrist centre at q = 0.
    centre: Vector3<f64>,
    /// The tool centre point's offset from the wrist centre, tool frame.
    offset: Vector3<f64>,
    /// The tool rotation at q = 0.
    rot0: Matrix3<f64>,
}

/// Lines closer than this meet, m; directions closer than this (in sine)
/// are parallel.
const MEET: f64 = 1e-9;

/// The shortest distance between two lines, and whether they are parallel.
fn line_gap(a: &(Vector3<f64>, Vector3<f64>), b: &(Vector3<f64>, Vector3<f64>)) -> (f64, bool) {
    let n = a.1.cross(&b.1);
    if n.norm() < MEET {
        ((b.0 - a.0).cross(&a.1).norm(), true)
    } else {
        (((b.0 - a.0).dot(&n) / n.norm()).abs(), false)
    }
}

/// The point where two crossing lines meet (the midpoint of their common
/// perpendicular).
fn meeting_point(
    a: &(Vector3<f64>, Vector3<f64>),
    b: &(Vector3<f64>, Vector3<f64>),
) -> Vector3<f64> {
    let (u, v, w) = (a.1, b.1, a.0 - b.0);
    let (uu, uv, vv, uw, vw) = (u.dot(&u), u.dot(&v), v.dot(&v), u.dot(&w), v.dot(&w));
    let den = uu * vv - uv * uv;
    let s = (uv * vw - vv * uw) / den;
    let t = (uu * vw - uv * uw) / den;
    0.5 * ((a.0 + u * s) + (b.0 + v * t))
}

/// Paden-Kahan subproblem 1: the angle of the turn about unit `w` (through
/// the origin) that carries `p` onto `q`; `None` when they differ in their
/// part along `w` or in length across it.
fn turn_about(w: &Vector3<f64>, p: &Vector3<f64>, q: &Vector3<f64>) -> Option<f64> {
    let (u, v) = (p - w * w.dot(p), q - w * w.dot(q));
    if (w.dot(p) - w.dot(q)).abs() > 1e-9 || (u.norm() - v.norm()).abs() > 1e-9 {
        return None;
    }
    Some(w.dot(&u.cross(&v)).atan2(u.dot(&v)))
}

/// Paden-Kahan subproblem 2: the angle pairs `(a, b)` with
/// `exp(w1 a) exp(w2 b) x = y`, for crossing unit axes through the origin.
fn two_turns(
    w1: &Vector3<f64>,
    w2: &Vector3<f64>,
    x: &Vector3<f64>,
    y: &Vector3<f64>,
) -> Vec<(f64, f64)> {
    let c12 = w1.dot(w2);
    let den = c12 * c12 - 1.0;
    let alpha = (c12 * w2.dot(x) - w1.dot(y)) / den;
    let beta = (c12 * w1.dot(y) - w2.dot(x)) / den;
    let cross = w1.cross(w2);
    let g2 = (x.norm_squared() - alpha * alpha - beta * beta - 2.0 * alpha * beta * c12)
        / cross.norm_squared();
    if g2 < -1e-12 {
        return Vec::new();
    }
    let g = g2.max(0.0).sqrt();
    let gammas: &[f64] = if g < 1e-12 { &[0.0] } else { &[g, -g] };
    gammas
        .iter()
        .filter_map(|&gamma| {
            // z = exp(w2 b) x = exp(-w1 a) y.
            let z = w1 * alpha + w2 * beta + cross * gamma;
            let b = turn_about(w2, x, &z)?;
            let a = turn_about(w1, &z, y)?;
            Some((a, b))
        })
        .collect()
}

/// `p` turned by `angle` about the line through `o` along unit `w`.
fn turn_point(o: &Vector3<f64>, w: &Vector3<f64>, angle: f64, p: &Vector3<f64>) -> Vector3<f64> {
    o + Rotation3::from_axis_angle(&Unit::new_unchecked(*w), angle) * (p - o)
}

/// `angle` or a full turn more or less, whichever lies in `[lo, hi]`.
fn within(angle: f64, (lo, hi): (f64, f64)) -> Option<f64> {
    [
        angle,
        angle - std::f64::consts::TAU,
        angle + std::f64::consts::TAU,
    ]
    .into_iter()
    .find(|a| (lo - 1e-12..=hi + 1e-12).contains(a))
    .map(|a| a.clamp(lo, hi))
}

impl Model {
    /// The spherical wrist of a 6-joint model, if its last three axes
    /// meet at one point with no two of them parallel; `None` otherwise.
    pub fn spherical_wrist(&self) -> Option<SphericalWrist> {
        if self.dof() != 6 {
            return None;
        }
        let mut ax = [(Vector3::zeros(), Vector3::z()); 6];
        self.axes(&[0.0; 6], &mut ax);
        let (g45, p45) = line_gap(&ax[3], &ax[4]);
        let (g56, p56) = line_gap(&ax[4], &ax[5]);
        let (g46, _) = line_gap(&ax[3], &ax[5]);
        if p45 || p56 || g45 > MEET || g56 > MEET || g46 > MEET {
            return None;
        }
        let centre = meeting_point(&ax[3], &ax[4]);
        let tool = self.tool_pose(&[0.0; 6]);
        Some(SphericalWrist {
            axes: ax,
            centre,
            offset: tool.rot.transpose() * (tool.pos - centre),
            rot0: tool.rot,
        })
    }

    /// Every distinct solution of the full pose `target` through the
    /// spherical wrist `w`: the first three joints by a multi-start search
    /// for the wrist centre (`opts.starts` Halton starts of their box,
    /// from `opts.seed`), the wrist's in closed form, each kept when within
    /// the limits, when the forward kinematics reproduce the target within
    /// `tolerance` (m and rad) and when `accept` takes it (asked once per
    /// distinct solution). Sorted by the joint values.
    pub fn ik_spherical(
        &self,
        w: &SphericalWrist,
        target: &Pose,
        opts: &PoseIkOptions,
        tolerance: f64,
        accept: &mut dyn FnMut(&[f64]) -> bool,
    ) -> Vec<IkSolution> {
        let limits: Vec<(f64, f64)> = self.limits().collect();
        let goal = target.pos - target.rot * w.offset;
        let arm_limits = [limits[0], limits[1], limits[2]];
        let mut arms: Vec<[f64; 3]> = Vec::new();
        let mut start = [0.0; 3];
        let first = (opts.seed as usize).saturating_mul(opts.starts);
        for k in 0..opts.starts {
            crate::sample::joint_sample(first + k, &arm_limits, &mut start);
            if let Some(q) = self.place_centre(w, &goal, start, &arm_limits, opts)
                && !arms.iter().any(|a| {
                    a.iter()
                        .zip(&q)
                        .all(|(x, y)| (x - y).abs() <= opts.distinct)
                })
            {
                arms.push(q);
            }
        }
        let (mut found, mut refused): (Vec<IkSolution>, Vec<Vec<f64>>) = (Vec::new(), Vec::new());
        for arm in arms {
            // The first three joints' rotation, and the wrist's W.
            let p = (0..3).fold(Matrix3::<f64>::identity(), |acc, i| {
                acc * Rotation3::from_axis_angle(&Unit::new_unchecked(w.axes[i].1), arm[i])
                    .into_inner()
            });
            let wmat = p.transpose() * target.rot * w.rot0.transpose();
            let (w4, w5, w6) = (w.axes[3].1, w.axes[4].1, w.axes[5].1);
            for (a, b) in two_turns(&w4, &w5, &w6, &(wmat * w6)) {
                // exp(w6 c) = exp(-w5 b) exp(-w4 a) W, on a vector across w6.
                let h = Rotation3::from_axis_angle(&Unit::new_unchecked(w5), -b).into_inner()
                    * Rotation3::from_axis_angle(&Unit::new_unchecked(w4), -a).into_inner()
                    * wmat;
                let across = w5 - w6 * w6.dot(&w5);
                let Some(c) = turn_about(&w6, &across, &(h * across)) else {
                    continue;
                };
                let (Some(a), Some(b), Some(c)) = (
                    within(a, limits[3]),
                    within(b, limits[4]),
                    within(c, limits[5]),
                ) else {
                    continue;
                };
                let q = vec![arm[0], arm[1], arm[2], a, b, c];
                let (pe, oe) = crate::ik::pose_errors(&self.tool_pose(&q), target);
                if !(pe < tolerance && oe < tolerance) {
                    continue;
                }
                let same = |s: &[f64]| {
                    s.iter()
                        .zip(&q)
                        .all(|(x, y)| (x - y).abs() <= opts.distinct)
                };
                if found.iter().any(|s| same(&s.q)) || refused.iter().any(|s| same(s)) {
                    continue;
                }
                if accept(&q) {
                    found.push(IkSolution {
                        q,
                        position_error_m: pe,
                        orientation_error_rad: oe,
                        singular: false,
                    });
                } else {
                    refused.push(q);
                }
            }
        }
        crate::ik::sort_solutions(&mut found);
        found
    }

    /// The first three joints, from `start`, that put the wrist centre at
    /// `goal` (damped least squares within `limits`, the damping vanishing
    /// with the error); `None` when the search stalls short of it.
    fn place_centre(
        &self,
        w: &SphericalWrist,
        goal: &Vector3<f64>,
        start: [f64; 3],
        limits: &[(f64, f64); 3],
        opts: &PoseIkOptions,
    ) -> Option<[f64; 3]> {
        let mut q = start;
        let (mut best, mut since) = (f64::INFINITY, 0);
        for _ in 0..opts.max_iterations {
            // The axes of joints 1..3 where joints before them put them,
            // and the centre where all three put it.
            let mut axes = [(Vector3::zeros(), Vector3::z()); 3];
            let moved = |p: &Vector3<f64>, upto: usize| {
                (0..upto).rev().fold(*p, |acc, i| {
                    turn_point(&w.axes[i].0, &w.axes[i].1, q[i], &acc)
                })
            };
            for (i, a) in axes.iter_mut().enumerate() {
                let o = moved(&w.axes[i].0, i);
                let tip = moved(&(w.axes[i].0 + w.axes[i].1), i);
                *a = (o, tip - o);
            }
            let c = moved(&w.centre, 3);
            let e = goal - c;
            let err = e.norm();
            if err < 1e-13 {
                return Some(q);
            }
            if err < 0.99 * best {
                (best, since) = (err, 0);
            } else {
                since += 1;
                if since >= 20 {
                    return (best < 1e-10).then_some(q);
                }
            }
            let mut j = Matrix3::zeros();
            for (i, (o, u)) in axes.iter().enumerate() {
                j.set_column(i, &u.cross(&(c - o)));
            }
            let lambda = opts.damping * err.min(1.0);
            let jjt = j * j.transpose() + Matrix3::identity() * (lambda * lambda + 1e-300);
            let dq = j.transpose() * nalgebra::Cholesky::new(jjt)?.solve(&e);
            for i in 0..3 {
                q[i] = (q[i] + dq[i]).clamp(limits[i].0, limits[i].1);
            }
        }
        (best < 1e-10).then_some(q)
    }
}
