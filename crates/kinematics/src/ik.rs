//! Inverse kinematics: damped least squares within the joint limits, from
//! a seed or many ([`Model::ik_position`], [`Model::ik_pose`],
//! [`Model::ik_numeric`]), and the geometric decomposition into canonical
//! subproblems that [`IkSolver`] chooses once per model and
//! [`Model::ik_solve`] uses (`geo`: the families; `sp`: the subproblems).

mod geo;
mod solver;
mod sp;

pub use geo::{Family, GEO_TOL};
pub use solver::{Decomposition, IkReport, IkSolver, SolutionInfo};

use crate::model::Model;
use nalgebra::{Matrix3, Matrix6xX, Vector3};

/// Options of [`Model::ik_position`].
#[derive(Debug, Clone, Copy)]
pub struct IkOptions {
    /// Stop when the position error is below this, m.
    pub tolerance: f64,
    /// Iteration budget.
    pub max_iterations: usize,
    /// Damping factor of the least-squares step, m.
    pub damping: f64,
}

impl Default for IkOptions {
    fn default() -> Self {
        IkOptions {
            tolerance: 1e-6,
            max_iterations: 200,
            damping: 1e-2,
        }
    }
}

/// Why an IK iteration stopped short of the target.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IkStop {
    /// 20 iterations without 1 % progress: against a limit, or out of reach.
    Stalled,
    /// The damped normal matrix could not be inverted.
    Singular,
    /// The iteration budget ran out.
    Budget,
}

/// What [`Model::ik_position`] achieved; the caller's `q` holds the last
/// iterate either way.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum IkOutcome {
    /// The tool centre point is within the tolerance of the target.
    Reached {
        /// Position error at `q`, m.
        residual: f64,
        /// Iterations taken.
        iterations: usize,
    },
    /// The iteration stopped short.
    Missed {
        /// Position error at `q`, m.
        residual: f64,
        /// Why it stopped.
        why: IkStop,
    },
}

impl IkOutcome {
    /// The target was reached.
    pub fn reached(&self) -> bool {
        matches!(self, IkOutcome::Reached { .. })
    }

    /// The position error left at `q`, m.
    pub fn residual(&self) -> f64 {
        match *self {
            IkOutcome::Reached { residual, .. } | IkOutcome::Missed { residual, .. } => residual,
        }
    }
}

impl Model {
    /// Move `q` (the caller's buffer, n values; `jac` is 6 x n) from `seed`
    /// toward a joint vector within limits whose tool centre point is at
    /// `target`. Allocates nothing.
    pub fn ik_position(
        &self,
        target: &Vector3<f64>,
        seed: &[f64],
        q: &mut [f64],
        jac: &mut Matrix6xX<f64>,
        opts: &IkOptions,
    ) -> IkOutcome {
        q.copy_from_slice(seed);
        // A seed that stops improving (against a limit, or out of reach)
        // is abandoned after 20 iterations without 1 % progress.
        let (mut best, mut since) = (f64::INFINITY, 0);
        for iteration in 0..opts.max_iterations {
            let tool = self.jacobian(q, jac);
            let e = target - tool.pos;
            let err = e.norm();
            if err < opts.tolerance {
                return IkOutcome::Reached {
                    residual: err,
                    iterations: iteration,
                };
            }
            let missed = |why| IkOutcome::Missed { residual: err, why };
            if err < 0.99 * best {
                best = err;
                since = 0;
            } else {
                since += 1;
                if since >= 20 {
                    return missed(IkStop::Stalled);
                }
            }
            let jv = jac.fixed_rows::<3>(0);
            let jjt: Matrix3<f64> =
                jv * jv.transpose() + Matrix3::identity() * opts.damping * opts.damping;
            let Some(inv) = jjt.try_inverse() else {
                return missed(IkStop::Singular);
            };
            let y = inv * e;
            let dq = jv.transpose() * y;
            for (i, (qi, j)) in q.iter_mut().zip(&self.joints).enumerate() {
                *qi = (*qi + dq[i]).clamp(j.lower, j.upper);
            }
        }
        let residual = (target - self.tool_pose(q).pos).norm();
        if residual < opts.tolerance {
            IkOutcome::Reached {
                residual,
                iterations: opts.max_iterations,
            }
        } else {
            IkOutcome::Missed {
                residual,
                why: IkStop::Budget,
            }
        }
    }
}

/// The rotation vector (axis times angle, rad) of `r`, by the matrix
/// logarithm; accurate near 0 and near pi.
pub fn rotation_vector(r: &Matrix3<f64>) -> Vector3<f64> {
    // sin(theta) * axis from the skew part and cos(theta) from the trace:
    // atan2 of the two keeps full precision at small angles, where acos of
    // the trace alone would lose half the digits.
    let w = 0.5
        * Vector3::new(
            r[(2, 1)] - r[(1, 2)],
            r[(0, 2)] - r[(2, 0)],
            r[(1, 0)] - r[(0, 1)],
        );
    let c = 0.5 * (r.trace() - 1.0);
    let s = w.norm();
    if c > -0.99 {
        let theta = s.atan2(c);
        // theta / sin(theta) -> 1 as theta -> 0.
        if s < 1e-300 { w } else { w * (theta / s) }
    } else {
        // Near pi the skew part vanishes: the axis from the symmetric part,
        // (R + R^T)/2 - c I = (1 - c) a a^T, its sign from the skew part.
        let theta = s.atan2(c);
        let b = 0.5 * (r + r.transpose()) - Matrix3::identity() * c;
        let k = b.diagonal().imax();
        let mut a = b.column(k) / (b[(k, k)] * (1.0 - c)).sqrt();
        if a.dot(&w) < 0.0 {
            a = -a;
        }
        a * theta
    }
}

/// Position error (m) and orientation error (rad, the angle of the
/// rotation between them) of `pose` against `target`.
pub fn pose_errors(pose: &crate::Pose, target: &crate::Pose) -> (f64, f64) {
    (
        (pose.pos - target.pos).norm(),
        rotation_vector(&(target.rot * pose.rot.transpose())).norm(),
    )
}

/// Options of [`Model::ik_pose`] and [`Model::ik_solutions`].
#[derive(Debug, Clone, Copy)]
pub struct PoseIkOptions {
    /// Stop when both errors are below this (m and rad).
    pub tolerance: f64,
    /// Iteration budget per start.
    pub max_iterations: usize,
    /// Damping of the least-squares step far from the target; it shrinks
    /// with the error, so the last steps are Gauss-Newton steps.
    pub damping: f64,
    /// Starts of the multi-start search.
    pub starts: usize,
    /// Seed of the starts: the Halton sequence from index `seed * starts`.
    pub seed: u64,
    /// Two solutions are one when no joint differs by more than this, rad.
    pub distinct: f64,
}

impl Default for PoseIkOptions {
    fn default() -> Self {
        PoseIkOptions {
            tolerance: 1e-12,
            max_iterations: 300,
            // 0.1 solves every one of the 20 reachable puma6 poses of
            // `full_pose_ik_finds_solutions_...` (crates/kinematics/tests)
            // from 32 starts; 0.01 left 2 of them unsolved.
            damping: 0.1,
            starts: 64,
            seed: 0,
            distinct: 1e-6,
        }
    }
}

/// What the solver holds the tool's orientation to.
#[derive(Debug, Clone, Copy)]
enum Orient<'a> {
    /// Nothing: the position alone.
    Free,
    /// The whole frame.
    Frame(&'a Matrix3<f64>),
    /// The z axis along a unit vector, the turn about it free.
    Axis(&'a Vector3<f64>),
}

/// The rotation vector that turns unit vector `z` onto unit vector `a` by
/// the shortest way: `theta u` with `u` along `z x a` and `theta` their
/// angle (by atan2, accurate at 0 and at pi). Opposite vectors take the
/// turn about the axis of `z`'s smallest component, perpendicular to it.
pub fn axis_turn(z: &Vector3<f64>, a: &Vector3<f64>) -> Vector3<f64> {
    let c = z.cross(a);
    let (s, cos) = (c.norm(), z.dot(a));
    let theta = s.atan2(cos);
    if s > 1e-12 {
        c * (theta / s)
    } else if cos > 0.0 {
        // theta / sin(theta) -> 1.
        c
    } else {
        let k = z.iamin();
        let mut e = Vector3::zeros();
        e[k] = 1.0;
        let u = z.cross(&e).normalize();
        u * theta
    }
}

/// What an IK target asks for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum IkTarget {
    /// The whole tool pose.
    Pose(crate::Pose),
    /// The tool centre point's position only.
    Position(Vector3<f64>),
}

/// How [`Model::ik_solve`] found its solutions.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IkMethod {
    /// Every solution in closed form, by the model's decomposition into
    /// subproblems ([`Family::SphericalWrist`], [`Family::Position3`]).
    ClosedForm,
    /// A 1-D search over one angle, the other five in closed form at each
    /// value ([`Family::TwoIntersecting`]).
    Search,
    /// Damped least squares on all joints from many starts (an arm with no
    /// decomposition, or a target kind it does not cover).
    Numeric,
    /// The decomposition found no exact solution and the numeric search
    /// found these.
    Fallback,
}

impl IkMethod {
    /// `closed-form`, `search-1d`, `numeric` or `numeric-fallback`.
    pub fn as_str(self) -> &'static str {
        match self {
            IkMethod::ClosedForm => "closed-form",
            IkMethod::Search => "search-1d",
            IkMethod::Numeric => "numeric",
            IkMethod::Fallback => "numeric-fallback",
        }
    }
}

/// One solution of [`Model::ik_solutions`].
#[derive(Debug, Clone, PartialEq)]
pub struct IkSolution {
    /// Joint values within the limits, rad.
    pub q: Vec<f64>,
    /// Distance of the tool centre point from the target, m.
    pub position_error_m: f64,
    /// Angle between the tool orientation and the target's, rad (0 for a
    /// position target).
    pub orientation_error_rad: f64,
    /// One of a continuum (a singular configuration where an angle does
    /// not matter: one value of it is given).
    pub singular: bool,
}

impl Model {
    /// Move `q` from `seed` toward joint values within limits whose tool
    /// pose is `target` (position and orientation), by damped least squares
    /// on the 6-row error `[p_t - p; log(R_t R^T)]`. Returns the position
    /// and orientation errors left. Allocates nothing.
    pub fn ik_pose(
        &self,
        target: &crate::Pose,
        seed: &[f64],
        q: &mut [f64],
        jac: &mut Matrix6xX<f64>,
        opts: &PoseIkOptions,
    ) -> (f64, f64) {
        self.solve(&target.pos, Orient::Frame(&target.rot), seed, q, jac, opts);
        crate::ik::pose_errors(&self.tool_pose(q), target)
    }

    /// Move `q` from `seed` toward joint values within limits whose tool
    /// centre point is at `target` and whose tool z axis points along the
    /// unit vector `axis`, the turn about it free (a screw's axis): damped
    /// least squares on `[p_t - p; theta u]`, where `theta u` turns the tool
    /// z axis onto `axis` by the shortest way, so it has no part along
    /// the tool z axis and the least-norm step leaves that turn alone.
    /// Returns the position error (m) and the angle between the axes
    /// (rad). Allocates nothing.
    pub fn ik_axis(
        &self,
        target: &Vector3<f64>,
        axis: &Vector3<f64>,
        seed: &[f64],
        q: &mut [f64],
        jac: &mut Matrix6xX<f64>,
        opts: &PoseIkOptions,
    ) -> (f64, f64) {
        self.solve(target, Orient::Axis(axis), seed, q, jac, opts);
        let tool = self.tool_pose(q);
        (
            (tool.pos - target).norm(),
            axis_turn(&tool.rot.column(2).into_owned(), axis).norm(),
        )
    }

    /// The position-only form of [`Model::ik_pose`], with the same
    /// vanishing damping; returns the position error left.
    pub fn ik_point(
        &self,
        target: &Vector3<f64>,
        seed: &[f64],
        q: &mut [f64],
        jac: &mut Matrix6xX<f64>,
        opts: &PoseIkOptions,
    ) -> f64 {
        self.solve(target, Orient::Free, seed, q, jac, opts);
        (self.tool_pose(q).pos - target).norm()
    }

    fn solve(
        &self,
        pos: &Vector3<f64>,
        orient: Orient<'_>,
        seed: &[f64],
        q: &mut [f64],
        jac: &mut Matrix6xX<f64>,
        opts: &PoseIkOptions,
    ) {
        q.copy_from_slice(seed);
        let (mut best, mut since) = (f64::INFINITY, 0);
        for _ in 0..opts.max_iterations {
            let tool = self.jacobian(q, jac);
            let ep = pos - tool.pos;
            let eo = match orient {
                Orient::Free => Vector3::zeros(),
                Orient::Frame(r) => rotation_vector(&(r * tool.rot.transpose())),
                Orient::Axis(a) => axis_turn(&tool.rot.column(2).into_owned(), a),
            };
            let err = ep.norm().max(eo.norm());
            if err < opts.tolerance {
                return;
            }
            if err < 0.99 * best {
                (best, since) = (err, 0);
            } else {
                since += 1;
                if since >= 20 {
                    return;
                }
            }
            // Damping that vanishes with the error: robust far away,
            // quadratic convergence near a solution.
            let lambda = opts.damping * err.min(1.0);
            let d = lambda * lambda + 1e-300;
            // J^T (J J^T + d I)^-1 e, the normal matrix summed in place:
            // no temporary matrix, so no allocation.
            let n = q.len();
            if !matches!(orient, Orient::Free) {
                let e = nalgebra::Vector6::new(ep.x, ep.y, ep.z, eo.x, eo.y, eo.z);
                let mut jjt = nalgebra::Matrix6::identity() * d;
                for i in 0..n {
                    let c = jac.fixed_view::<6, 1>(0, i);
                    jjt += c * c.transpose();
                }
                // At an exact singularity J J^T is only semidefinite: a
                // floor under the damping keeps the factorisation.
                let Some(chol) = nalgebra::Cholesky::new(jjt).or_else(|| {
                    nalgebra::Cholesky::new(jjt + nalgebra::Matrix6::identity() * 1e-12)
                }) else {
                    return;
                };
                let y = chol.solve(&e);
                for (i, (qi, j)) in q.iter_mut().zip(&self.joints).enumerate() {
                    let dq = jac.fixed_view::<6, 1>(0, i).dot(&y);
                    *qi = (*qi + dq).clamp(j.lower, j.upper);
                }
            } else {
                let mut jjt = Matrix3::identity() * d;
                for i in 0..n {
                    let c = jac.fixed_view::<3, 1>(0, i);
                    jjt += c * c.transpose();
                }
                let Some(chol) = nalgebra::Cholesky::new(jjt)
                    .or_else(|| nalgebra::Cholesky::new(jjt + Matrix3::identity() * 1e-12))
                else {
                    return;
                };
                let y = chol.solve(&ep);
                for (i, (qi, j)) in q.iter_mut().zip(&self.joints).enumerate() {
                    let dq = jac.fixed_view::<3, 1>(0, i).dot(&y);
                    *qi = (*qi + dq).clamp(j.lower, j.upper);
                }
            }
        }
    }

    /// Every distinct solution a seeded multi-start search finds for
    /// `target`, within the limits, with its errors; those that `accept`
    /// refuses (a collision check, say) are left out; `accept` is asked once
    /// per distinct solution. Starts are Halton
    /// samples of the joint box; a start's result is a solution when both
    /// errors are below `tolerance`. Sorted by the joint values.
    pub fn ik_solutions(
        &self,
        target: &IkTarget,
        opts: &PoseIkOptions,
        tolerance: f64,
        accept: &mut dyn FnMut(&[f64]) -> bool,
    ) -> Vec<IkSolution> {
        self.ik_solve(target, opts, tolerance, accept).0
    }

    /// [`Model::ik_solutions`], and how they were found: by the model's
    /// decomposition into subproblems where it has one ([`IkSolver`]), the
    /// numeric search otherwise, and where the decomposition finds nothing
    /// exact. A caller with many targets builds one [`IkSolver`] instead.
    pub fn ik_solve(
        &self,
        target: &IkTarget,
        opts: &PoseIkOptions,
        tolerance: f64,
        accept: &mut dyn FnMut(&[f64]) -> bool,
    ) -> (Vec<IkSolution>, IkMethod) {
        let mut solver = IkSolver::new(self, opts, tolerance);
        let report = solver.solve(target, accept);
        let sols = (0..report.solutions)
            .map(|i| {
                let (q, info) = solver.solution(i);
                IkSolution {
                    q: q.to_vec(),
                    position_error_m: info.position_error_m,
                    orientation_error_rad: info.orientation_error_rad,
                    singular: info.singular,
                }
            })
            .collect();
        (sols, report.method)
    }

    /// The numeric multi-start search of [`Model::ik_solve`], for any
    /// target and any arm.
    pub fn ik_numeric(
        &self,
        target: &IkTarget,
        opts: &PoseIkOptions,
        tolerance: f64,
        accept: &mut dyn FnMut(&[f64]) -> bool,
    ) -> Vec<IkSolution> {
        let n = self.dof();
        let limits: Vec<(f64, f64)> = self.limits().collect();
        let mut jac = Matrix6xX::zeros(n);
        let (mut start, mut q) = (vec![0.0; n], vec![0.0; n]);
        let (mut found, mut refused): (Vec<IkSolution>, Vec<IkSolution>) = (Vec::new(), Vec::new());
        let first = (opts.seed as usize).saturating_mul(opts.starts);
        for k in 0..opts.starts {
            crate::sample::joint_sample(first + k, &limits, &mut start);
            let (pe, oe) = match target {
                IkTarget::Pose(t) => self.ik_pose(t, &start, &mut q, &mut jac, opts),
                IkTarget::Position(p) => (self.ik_point(p, &start, &mut q, &mut jac, opts), 0.0),
            };
            if !(pe < tolerance && oe < tolerance) {
                continue;
            }
            let same = |s: &IkSolution| {
                s.q.iter()
                    .zip(&q)
                    .all(|(a, b)| (a - b).abs() <= opts.distinct)
            };
            if found.iter().any(same) || refused.iter().any(same) {
                continue;
            }
            let sol = IkSolution {
                q: q.clone(),
                position_error_m: pe,
                orientation_error_rad: oe,
                singular: false,
            };
            if !accept(&q) {
                // Asked once per distinct solution.
                refused.push(sol);
                continue;
            }
            found.push(sol);
        }
        sort_solutions(&mut found);
        found
    }
}

/// Solutions in the lexical order of their joint values.
pub(crate) fn sort_solutions(found: &mut [IkSolution]) {
    found.sort_by(|a, b| {
        a.q.iter()
            .zip(&b.q)
            .map(|(x, y)| x.total_cmp(y))
            .find(|o| o.is_ne())
            .unwrap_or(std::cmp::Ordering::Equal)
    });
}

#[cfg(test)]
mod tests {
    use super::rotation_vector;
    use nalgebra::{Rotation3, Vector3};

    #[test]
    fn the_rotation_vector_inverts_the_exponential_at_every_angle() {
        for (axis, angle) in [
            (Vector3::new(1.0, 2.0, -0.5), 1e-10),
            (Vector3::new(0.3, -1.0, 0.2), 1e-5),
            (Vector3::new(0.0, 0.0, 1.0), 1.0),
            (Vector3::new(1.0, 1.0, 1.0), 3.0),
            (Vector3::new(-1.0, 0.5, 2.0), std::f64::consts::PI - 1e-7),
        ] {
            let v = axis.normalize() * angle;
            let r = Rotation3::from_scaled_axis(v);
            let back = rotation_vector(r.matrix());
            assert!(
                (back - v).norm() < 1e-15_f64.max(angle * 1e-12),
                "{angle}: {back} vs {v}"
            );
        }
    }
}
