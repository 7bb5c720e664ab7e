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
