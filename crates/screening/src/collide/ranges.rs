//! Joint ranges about home that interference leaves.

use crate::{Collider, JointRange};
use mrr_kinematics::Model;

/// Each joint's catalog range and, with collision checks, the range about
/// home free of interference (`None` when home itself collides).
pub(crate) fn joint_ranges(
    model: &Model,
    mut collider: Option<&mut Collider>,
    home_collides: bool,
    step: f64,
) -> Vec<JointRange> {
    model
        .joints
        .iter()
        .enumerate()
        .map(|(i, j)| {
            let interference = match collider.as_deref_mut() {
                None => Some([j.lower, j.upper]),
                Some(_) if home_collides => None,
                Some(c) => Some([
                    sweep(model, c, i, j.lower, step),
                    sweep(model, c, i, j.upper, step),
                ]),
            };
            JointRange {
                joint: j.name.clone(),
                catalog: [j.lower, j.upper],
                interference,
            }
        })
        .collect()
}

/// From q = 0 toward `end` (one joint moving), the last collision-free
/// angle: steps of `step`, then bisection to 0.05 deg.
fn sweep(model: &Model, c: &mut Collider, joint: usize, end: f64, step: f64) -> f64 {
    let mut q = vec![0.0; model.dof()];
    let dir = end.signum();
    let mut ok = 0.0;
    loop {
        let next = if (end - ok).abs() <= step {
            end
        } else {
            ok + dir * step
        };
        q[joint] = next;
        if c.check(model, &q).is_some() {
            let (mut lo, mut hi) = (ok, next);
            while (hi - lo).abs() > 0.05f64.to_radians() {
                let mid = 0.5 * (lo + hi);
                q[joint] = mid;
                if c.check(model, &q).is_some() {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            return lo;
        }
        ok = next;
        if next == end {
            return end;
        }
    }
}
