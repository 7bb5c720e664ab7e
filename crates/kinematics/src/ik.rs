//! Inverse kinematics of the tool position: damped least squares within the
//! joint limits, from a seed.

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

impl Model {
    /// A joint vector within limits whose tool centre point is at `target`,
    /// starting from `seed`; `None` if the iteration does not converge.
    /// `q` and `jac` are the caller's buffers (n and 6 x n).
    pub fn ik_position(
        &self,
        target: &Vector3<f64>,
        seed: &[f64],
        q: &mut [f64],
        jac: &mut Matrix6xX<f64>,
        opts: &IkOptions,
    ) -> bool {
        q.copy_from_slice(seed);
        // A seed that stops improving (against a limit, or out of reach)
        // is abandoned after 20 iterations without 1 % progress.
        let (mut best, mut since) = (f64::INFINITY, 0);
        for _ in 0..opts.max_iterations {
            let tool = self.jacobian(q, jac);
            let e = target - tool.pos;
            let err = e.norm();
            if err < opts.tolerance {
                return true;
            }
            if err < 0.99 * best {
                best = err;
                since = 0;
            } else {
                since += 1;
                if since >= 20 {
                    return false;
                }
            }
            let jv = jac.fixed_rows::<3>(0);
            let jjt: Matrix3<f64> =
                jv * jv.transpose() + Matrix3::identity() * opts.damping * opts.damping;
            let Some(inv) = jjt.try_inverse() else {
                return false;
            };
            let y = inv * e;
            let dq = jv.transpose() * y;
            for (i, (qi, j)) in q.iter_mut().zip(&self.joints).enumerate() {
                *qi = (*qi + dq[i]).clamp(j.lower, j.upper);
            }
        }
        let tool = self.tool_pose(q);
        (target - tool.pos).norm() < opts.tolerance
    }
}
