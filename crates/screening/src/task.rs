//! Task reachability by IK within limits and without collision.

use crate::{Collider, DEFAULT_MARGIN, PointGoal, PointResult, Task, TaskResult, singular_values};
use mrr_dynamics::Rigid;
use mrr_kinematics::sample::joint_sample;
use mrr_kinematics::{IkOptions, Model, PoseIkOptions};
use nalgebra::{Matrix6xX, Vector3};

/// A task solution.
struct Found {
    /// The joint angles, rad.
    q: Vec<f64>,
    /// Manipulability there.
    manipulability: f64,
    /// The static torque of each joint there, N m.
    torque: Vec<f64>,
    /// Whether every joint holds its torque within its rating.
    within_rated: bool,
    /// Distance of the tool centre point from the point, m.
    position_error: f64,
    /// Angle of the tool z axis from the point's axis, rad.
    axis_error: Option<f64>,
}

impl Found {
    fn into_point(self, name: &str) -> PointResult {
        PointResult {
            name: name.to_owned(),
            reachable: true,
            q: Some(self.q),
            manipulability: Some(self.manipulability),
            torque_nm: Some(self.torque),
            within_rated: Some(self.within_rated),
            position_error_m: Some(self.position_error),
            axis_error_rad: self.axis_error,
        }
    }
}

/// What the IK of every task point reuses: the model, the collider, the
/// rigid-body model, the task rows and the buffers.
struct Solver<'a, 'c> {
    model: &'a Model,
    collider: Option<&'c mut Collider>,
    rigid: &'a mut Rigid,
    task: Task,
    limits: Vec<(f64, f64)>,
    q: Vec<f64>,
    seed: Vec<f64>,
    tau: Vec<f64>,
    jac: Matrix6xX<f64>,
    sv: Vec<f64>,
}

impl Solver<'_, '_> {
    /// Multi-start from a fixed Halton set of seeds within limits: the
    /// first solution whose static torques are within every joint's
    /// rating, else the first solution.
    fn solve(
        &mut self,
        p: &Vector3<f64>,
        axis: Option<Vector3<f64>>,
        tol: &mrr_catalog::Tolerance,
    ) -> Option<Found> {
        let mut found: Option<Found> = None;
        for s in 0..24 {
            joint_sample(s * 7 + 3, &self.limits, &mut self.seed);
            let Some(errors) = self.ik(p, axis.as_ref(), tol) else {
                continue;
            };
            if self
                .collider
                .as_deref_mut()
                .is_some_and(|c| c.check(self.model, &self.q).is_some())
            {
                continue;
            }
            self.rigid.gravity_torques(&self.q, &mut self.tau);
            let within = self
                .tau
                .iter()
                .zip(&self.model.joints)
                .all(|(t, j)| t.abs() <= j.effort);
            if found.is_none() || within {
                self.model.jacobian(&self.q, &mut self.jac);
                singular_values(&self.jac, self.task, &mut self.sv);
                found = Some(Found {
                    q: self.q.clone(),
                    manipulability: self.sv.iter().product::<f64>(),
                    torque: self.tau.clone(),
                    within_rated: within,
                    position_error: errors.0,
                    axis_error: errors.1,
                });
            }
            if within {
                break;
            }
        }
        found
    }

    /// One IK run from `self.seed` into `self.q`: the (position, axis)
    /// errors when within the tolerance.
    fn ik(
        &mut self,
        p: &Vector3<f64>,
        axis: Option<&Vector3<f64>>,
        tol: &mrr_catalog::Tolerance,
    ) -> Option<(f64, Option<f64>)> {
        let (model, seed, q, jac) = (self.model, &self.seed, &mut self.q, &mut self.jac);
        match axis {
            None => {
                let opts = IkOptions {
                    tolerance: tol.position.min(1e-5),
                    max_iterations: 150,
                    damping: 1e-2,
                };
                let e = model.ik_position(p, seed, q, jac, &opts).residual();
                (e <= tol.position).then_some((e, None))
            }
            Some(a) => {
                let opts = PoseIkOptions {
                    tolerance: tol.position.min(tol.angle).min(1e-9),
                    max_iterations: 150,
                    ..PoseIkOptions::default()
                };
                let (pe, ae) = model.ik_axis(p, a, seed, q, jac, &opts);
                (pe <= tol.position && ae <= tol.angle).then_some((pe, Some(ae)))
            }
        }
    }
}

/// A rigorous reach bound from the first joint's origin: the chain of joint
/// origins and the tool at home, by the triangle inequality; and that
/// origin.
fn reach_bound(model: &Model) -> (f64, Vector3<f64>) {
    let n = model.dof();
    let mut axes = vec![(Vector3::zeros(), Vector3::z()); n];
    model.axes(&vec![0.0; n], &mut axes);
    let tool0 = model.tool_pose(&vec![0.0; n]).pos;
    let bound: f64 = axes
        .windows(2)
        .map(|w| (w[1].0 - w[0].0).norm())
        .sum::<f64>()
        + (tool0 - axes[n - 1].0).norm();
    (bound, axes[0].0)
}

/// Each task point's reachability: an IK solution within limits and
/// without collision, preferring one within the rated torques.
pub(crate) fn reach_task(
    model: &Model,
    collider: Option<&mut Collider>,
    rigid: &mut Rigid,
    (points, goals): (&[(String, Vector3<f64>)], &[PointGoal]),
    task: Task,
) -> TaskResult {
    let n = model.dof();
    let mut solver = Solver {
        model,
        collider,
        rigid,
        task,
        limits: model.limits().collect(),
        q: vec![0.0; n],
        seed: vec![0.0; n],
        tau: vec![0.0; n],
        jac: Matrix6xX::zeros(n),
        sv: vec![0.0; task.rows().min(n)],
    };
    let (bound, origin) = reach_bound(model);
    let mut out = Vec::with_capacity(points.len());
    for ((name, p), (axis, tol)) in points.iter().zip(goals) {
        // The axis counts with the pose rows only.
        let axis = axis.filter(|_| task == Task::Pose);
        let found = if (p - origin).norm() > bound + tol.position + 1e-9 {
            None
        } else {
            solver.solve(p, axis, tol)
        };
        out.push(found.map_or_else(|| PointResult::unreached(name), |f| f.into_point(name)));
    }
    let reached = out.iter().filter(|p| p.reachable).count();
    TaskResult {
        reachable_fraction: if out.is_empty() {
            1.0
        } else {
            reached as f64 / out.len() as f64
        },
        points: out,
    }
}

/// Every distinct IK solution of `target` that [`Model::ik_solve`] finds
/// (the spherical wrist in closed form where there is one, else a seeded
/// multi-start search), without those whose parts meet or go below the
/// floor when `collision` is set; how many of the distinct solutions found
/// collide; and how they were found.
pub fn ik_free(
    model: &Model,
    target: &mrr_kinematics::IkTarget,
    opts: &mrr_kinematics::PoseIkOptions,
    tolerance: f64,
    collision: bool,
) -> (
    Vec<mrr_kinematics::IkSolution>,
    usize,
    mrr_kinematics::IkMethod,
) {
    let mut collider = Collider::new(model, DEFAULT_MARGIN);
    let mut colliding = 0;
    let mut free = |q: &[f64]| {
        let ok = !collision || collider.check(model, q).is_none();
        colliding += usize::from(!ok);
        ok
    };
    let (sols, method) = model.ik_solve(target, opts, tolerance, &mut free);
    (sols, colliding, method)
}
