//! Static torque against gravity and the payload over the sample.

use crate::{Config, JointTorque, TorqueResult};
use mrr_dynamics::Rigid;
use mrr_kinematics::Model;
use mrr_kinematics::sample::joint_sample;

/// Static torque over the Halton sample (the same samples as
/// [`crate::sweep::sample_sweep`]): how often a joint is over its rated or peak torque,
/// and each joint's largest torque, refined by [`ascend`] where it comes
/// within 10 % of the rating.
pub(crate) fn torque_sweep(model: &Model, rigid: &mut Rigid, cfg: &Config) -> TorqueResult {
    let n = model.dof();
    let limits: Vec<(f64, f64)> = model.limits().collect();
    let (mut q, mut tau) = (vec![0.0; n], vec![0.0; n]);
    let (mut over_rated, mut over_peak) = (0usize, 0usize);
    let mut worst = vec![(0.0f64, 0usize); n];
    for s in 0..cfg.samples {
        joint_sample(s, &limits, &mut q);
        rigid.gravity_torques(&q, &mut tau);
        let mut rated = false;
        let mut peak = false;
        for (i, (t, j)) in tau.iter().zip(&model.joints).enumerate() {
            let t = t.abs();
            rated |= t > j.effort;
            peak |= t > j.peak_effort;
            if t > worst[i].0 {
                worst[i] = (t, s);
            }
        }
        over_rated += usize::from(rated);
        over_peak += usize::from(peak);
    }
    let joints = model
        .joints
        .iter()
        .enumerate()
        .map(|(i, j)| {
            joint_sample(worst[i].1, &limits, &mut q);
            let mut max = worst[i].0;
            if max >= 0.9 * j.effort {
                max = ascend(rigid, &limits, i, &mut q, &mut tau);
            }
            JointTorque {
                joint: j.name.clone(),
                rated_nm: j.effort,
                peak_nm: j.peak_effort,
                max_found_nm: max,
                q: q.clone(),
            }
        })
        .collect();
    let samples = cfg.samples as f64;
    TorqueResult {
        payload_kg: cfg.payload_kg,
        over_rated_fraction: over_rated as f64 / samples,
        over_peak_fraction: over_peak as f64 / samples,
        joints,
    }
}

/// Joint `j`'s static torque `|g_j(q)|` climbed from `q` by a compass
/// search within the limits (each coordinate a step either way, the step
/// halved when neither helps, from 0.05 rad to 1e-7 rad); `q` ends at the
/// best point, and its torque is returned. A torque the joint must hold
/// there, and a lower estimate of the largest.
fn ascend(
    rigid: &mut Rigid,
    limits: &[(f64, f64)],
    j: usize,
    q: &mut [f64],
    tau: &mut [f64],
) -> f64 {
    rigid.gravity_torques(q, tau);
    let mut best = tau[j].abs();
    let mut step = 0.05;
    while step > 1e-7 {
        let mut improved = false;
        for k in 0..q.len() {
            for dir in [-1.0, 1.0] {
                let old = q[k];
                q[k] = (old + dir * step).clamp(limits[k].0, limits[k].1);
                if q[k] == old {
                    continue;
                }
                rigid.gravity_torques(q, tau);
                if tau[j].abs() > best {
                    best = tau[j].abs();
                    improved = true;
                } else {
                    q[k] = old;
                }
            }
        }
        if !improved {
            step *= 0.5;
        }
    }
    best
}
