//! The bounds hold: over a simulated run of the whole flexible-joint robot,
//! the inertia, gravity, coupling torque and friction each joint sees stay
//! inside the bounds computed for that run's motion.

use mrr_assembly::resolve;
use mrr_control::{Config, MotionBounds, joint_bounds};
use mrr_dynamics::{Payload, Rigid, SimConfig, Simulator, flex_joints};
use mrr_kinematics::Model;

fn run_and_check(id: &str, payload: f64, q0: &[f64]) {
    let cat = mrr_catalog::embedded().unwrap();
    let model = Model::new(&resolve(&cat, id).unwrap()).unwrap();
    let n = model.dof();
    let joints = flex_joints(&model, &cat).unwrap();
    let load = (payload > 0.0).then(|| Payload::point(payload));
    let mut sim = Simulator::new(&model, load.as_ref(), joints.clone(), SimConfig::default());
    let mut rigid = Rigid::new(&model, load.as_ref());
    sim.set_rest(q0);
    // A motor-side PD with gravity feed-forward tracks 0.5 rad, 4 s sinusoids.
    let (amp, period) = (0.5, 4.0);
    let w = std::f64::consts::TAU / period;
    let mut states = Vec::new();
    let (mut g, mut tau) = (vec![0.0; n], vec![0.0; n]);
    for k in 0..20_000 {
        let t = sim.time();
        let qd: Vec<f64> = q0.iter().map(|q| q + amp * (w * t).sin()).collect();
        let vd = amp * w * (w * t).cos();
        rigid.gravity_torques(&qd, &mut g);
        for i in 0..n {
            let j = &joints[i];
            let jt = j.motor_inertia + 5.0 / (j.ratio * j.ratio);
            let (kp, kd) = (jt * 900.0, jt * 60.0);
            tau[i] = kp * (j.ratio * qd[i] - sim.theta()[i])
                + kd * (j.ratio * vd - sim.theta_d()[i])
                + g[i] / j.ratio;
        }
        sim.set_motor_torque(&tau);
        sim.step();
        if k % 10 == 0 {
            let link: Vec<f64> = (0..n)
                .map(|i| sim.spring_torque(i) - joints[i].link_friction.torque(sim.qd()[i]))
                .collect();
            states.push((
                sim.q().to_vec(),
                sim.qd().to_vec(),
                link,
                (0..n).map(|i| sim.deflection(i)).collect::<Vec<f64>>(),
            ));
        }
    }
    // The run's motion bounds, then the bounds for them.
    let mut motion = vec![
        MotionBounds {
            velocity: 0.0,
            acceleration: 0.0,
            jerk: 0.0
        };
        n
    ];
    let mut qdd = vec![0.0; n];
    let mut accel = Vec::with_capacity(states.len());
    for (q, qd, link, _) in &states {
        rigid.forward(q, qd, link, &mut qdd);
        for i in 0..n {
            motion[i].velocity = motion[i].velocity.max(qd[i].abs());
            motion[i].acceleration = motion[i].acceleration.max(qdd[i].abs());
        }
        accel.push(qdd.clone());
    }
    let cfg = Config {
        motion,
        ..Config::for_sinusoid(n, 0.0, 1.0)
    };
    let b = joint_bounds(&model, &cat, &cfg).unwrap();
    let mut c = vec![0.0; n];
    for ((q, qd, _, delta), a) in states.iter().zip(&accel) {
        let m = rigid.mass_matrix(q).clone();
        rigid.gravity_torques(q, &mut g);
        rigid.coriolis(q, qd, &mut c);
        for i in 0..n {
            let bi = &b[i];
            assert!(
                m[(i, i)] >= bi.inertia[0] && m[(i, i)] <= bi.inertia[1],
                "{id} {}: inertia {} outside {:?}",
                bi.joint,
                m[(i, i)],
                bi.inertia
            );
            assert!(
                g[i].abs() <= bi.gravity,
                "{id} {}: gravity {} above {}",
                bi.joint,
                g[i],
                bi.gravity
            );
            let coupling: f64 = (0..n)
                .filter(|&j| j != i)
                .map(|j| m[(i, j)] * a[j])
                .sum::<f64>()
                + c[i];
            assert!(
                coupling.abs() <= bi.coupling,
                "{id} {}: coupling {coupling} above {}",
                bi.joint,
                bi.coupling
            );
            let f = joints[i].link_friction.torque(qd[i]);
            assert!(
                f.abs() <= bi.friction.coulomb + bi.friction.viscous * qd[i].abs() + 1e-12,
                "{id} {}: friction",
                bi.joint
            );
            assert!(
                delta[i].abs() <= bi.deflection,
                "{id} {}: deflection {} above {}",
                bi.joint,
                delta[i],
                bi.deflection
            );
        }
    }
}

#[test]
fn bounds_hold_over_a_simulated_run_of_puma_with_and_without_payload() {
    run_and_check("puma", 0.0, &[0.0, 0.3, 0.4]);
    run_and_check("puma", 13.6, &[0.0, 0.3, 0.4]);
}

#[test]
fn bounds_hold_over_a_simulated_run_of_the_esi_robot() {
    run_and_check("esi-config1", 13.6, &[0.0, 0.3, -0.3, 0.0]);
}

#[test]
fn constants_follow_their_definitions() {
    let cat = mrr_catalog::embedded().unwrap();
    let model = Model::new(&resolve(&cat, "puma").unwrap()).unwrap();
    let cfg = Config::for_sinusoid(3, 90f64.to_radians(), 10.0);
    let b = joint_bounds(&model, &cat, &cfg).unwrap();
    let small = &b[2];
    let k = &small.constants;
    // Table 2.3 / section 3.2 figures of the CSF-32 on the elbow.
    // K12 = F_ld is section 3.2.2's K_ld at the output (x N = 100).
    assert_eq!((k.k11, k.k13, k.k12), (4.0e4, 2.5e4, 22.6));
    assert_eq!(k.k22, 4.0e4 / 100.0);
    assert!((k.k10 - (1.87 + small.gravity + small.disturbance)).abs() < 1e-12);
    // Eq. 4.11 with the inertia mismatch of a law that models J_max.
    let a = MotionBounds::sinusoid(90f64.to_radians(), 10.0).acceleration;
    assert!(
        (small.disturbance - (small.coupling + (small.inertia[1] - small.inertia[0]) * a)).abs()
            < 1e-12
    );
    assert!((k.link_kd - 22.6 / small.inertia[1]).abs() < 1e-15);
    // K31 (4.35) takes the worst of |J K1 - K11| over [J_min, J_max]: for
    // the collocated gain K1 = K11 / J_max (the default) that is J_min.
    let k1 = k.k11 / small.inertia[1];
    let worst = small.ratio / k.k11 * (k.k11 - small.inertia[0] * k1);
    assert!((k.k31 - worst).abs() < 1e-12 * worst, "{} {worst}", k.k31);
    assert!(worst > 0.0);
    let mb = MotionBounds::sinusoid(90f64.to_radians(), 10.0);
    assert!(
        (mb.velocity - std::f64::consts::PI / 2.0 * std::f64::consts::TAU / 10.0).abs() < 1e-12
    );
    // More payload, more inertia and gravity on every joint but the waist's gravity.
    let light = joint_bounds(
        &model,
        &cat,
        &Config {
            payload_max: 0.0,
            ..cfg.clone()
        },
    )
    .unwrap();
    for i in 1..3 {
        assert!(light[i].gravity < b[i].gravity && light[i].inertia[1] < b[i].inertia[1]);
    }
    assert!(
        joint_bounds(
            &model,
            &cat,
            &Config {
                motion: vec![mb; 2],
                ..cfg
            }
        )
        .is_err()
    );
}
