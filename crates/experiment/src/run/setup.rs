//! A run's set-up: its checks, the trial's joints, the plant and the laws.

use super::{LINK_COUNTS, Run};
use crate::{Error, Law, PLANT_HZ, check_rate};
use mrr_catalog::Catalog;
use mrr_control::{JointBounds, JointLaw, Pid, Robust, Trajectory};
use mrr_dynamics::{FlexJoint, Payload, SensorConfig, SimConfig, Simulator, flex_joints};
use mrr_kinematics::Model;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Refuse a run that does not fit its assembly, its bounds or its law.
pub(super) fn check(run: &Run, law: &Law, n: usize, bounds: &[JointBounds]) -> Result<(), Error> {
    let m = run.controlled;
    if m == 0 || m > n || bounds.len() != n {
        return Err(Error::Config {
            name: "controlled, bounds",
            why: format!("{m} controlled joints of {n}, {} bounds", bounds.len()),
        });
    }
    check_rate("rate_hz", run.rate_hz)?;
    // A run of no control cycle would report an MSE over nothing.
    if !(run.duration.is_finite() && (run.duration * run.rate_hz).round() >= 1.0) {
        return Err(Error::Config {
            name: "duration",
            why: format!(
                "{} s at {} Hz is not one control cycle",
                run.duration, run.rate_hz
            ),
        });
    }
    let gains_len = match law {
        Law::Pid(g) => g.len(),
        Law::Robust(p) => p.len(),
    };
    if gains_len < m {
        return Err(Error::Config {
            name: "law",
            why: format!("{gains_len} parameter sets for {m} controlled joints"),
        });
    }
    if run.delay_periods > 1 {
        return Err(Error::Config {
            name: "delay_periods",
            why: format!("{}: 0 or 1 period", run.delay_periods),
        });
    }
    if !(run.friction_scale.is_finite() && run.friction_scale >= 0.0) {
        return Err(Error::Config {
            name: "friction_scale",
            why: format!("{}: must be finite and >= 0", run.friction_scale),
        });
    }
    if !(run.velocity_filter_s.is_finite() && run.velocity_filter_s >= 0.0) {
        return Err(Error::Config {
            name: "velocity_filter_s",
            why: format!("{} s: must be finite and >= 0", run.velocity_filter_s),
        });
    }
    if !run.tube.is_empty() && run.tube.len() != m {
        return Err(Error::Config {
            name: "tube",
            why: format!("{} tubes for {m} controlled joints", run.tube.len()),
        });
    }
    let tube: Vec<String> = (run.tube.iter().enumerate())
        .flat_map(|(i, t)| t.problems(&format!("tube[{i}].")))
        .collect();
    if !tube.is_empty() {
        return Err(Error::Config {
            name: "tube",
            why: tube.join("; "),
        });
    }
    Ok(())
}

/// The trial's joints: each joint's link and motor friction scaled by a
/// seeded factor in `1 +- friction_spread`.
pub(super) fn trial_joints(
    model: &Model,
    catalog: &Catalog,
    run: &Run,
) -> Result<Vec<FlexJoint>, Error> {
    let mut joints = flex_joints(model, catalog)?;
    let mut rng = ChaCha8Rng::seed_from_u64(run.seed);
    for j in &mut joints {
        let s = run.friction_spread;
        let (a, b) = (
            run.friction_scale * rng.random_range(1.0 - s..=1.0 + s),
            run.friction_scale * rng.random_range(1.0 - s..=1.0 + s),
        );
        for (f, k) in [(&mut j.link_friction, a), (&mut j.motor_friction, b)] {
            f.coulomb *= k;
            f.viscous *= k;
            f.stribeck *= k;
        }
    }
    Ok(joints)
}

/// The plant of a run, at rest at q = 0, with 18-bit link encoders.
pub(super) fn plant(model: &Model, joints: Vec<FlexJoint>, run: &Run) -> Simulator {
    let payload = (run.load_kg > 0.0).then(|| Payload::point(run.load_kg));
    let mut sim = Simulator::new(
        model,
        payload.as_ref(),
        joints,
        SimConfig {
            rate_hz: PLANT_HZ,
            seed: run.seed,
            sensors: SensorConfig {
                link_counts_per_rev: Some(LINK_COUNTS),
                noise_std: run.noise_std,
                ..SensorConfig::default()
            },
        },
    );
    let n = model.dof();
    sim.set_rest(&vec![0.0; n]);
    if run.start_moving {
        let v0 = run.trajectory.sample(0.0)[1];
        let qd: Vec<f64> = (0..n)
            .map(|i| if i < run.controlled { v0 } else { 0.0 })
            .collect();
        let theta_d: Vec<f64> = (0..n).map(|i| sim.joints()[i].ratio * qd[i]).collect();
        let (q, theta) = (sim.q().to_vec(), sim.theta().to_vec());
        sim.set_state(&q, &qd, &theta, &theta_d);
    }
    sim.set_end_stops_at_limits(model);
    sim
}

/// The controllers of the first `m` joints.
pub(super) fn laws(
    law: &Law,
    bounds: &[JointBounds],
    ratios: &[f64],
    m: usize,
    dt: f64,
) -> Vec<JointLaw> {
    (0..m)
        .map(|i| match law {
            Law::Pid(g) => JointLaw::Pid(Pid::new(g[i], ratios[i], bounds[i].torque_limit, dt)),
            Law::Robust(p) => JointLaw::Robust(Robust::new(&bounds[i], p[i])),
        })
        .collect()
}
