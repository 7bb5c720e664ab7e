//! Dynamics against independent truths: RNEA columns, finite differences of
//! the mass matrix, the pendulum's m g l sin q, gravity from the URDF's own
//! inertials, energy conservation, the rigid limit of a stiff joint, the
//! locked-motor natural frequency.

use mrr_assembly::{Enumeration, resolve};
use mrr_catalog::Catalog;
use mrr_dynamics::{FlexJoint, G0, Payload, Rigid, SimConfig, Simulator, flex_joints};
use mrr_kinematics::{Model, Pose};
use nalgebra::{DMatrix, Vector3};
use proptest::prelude::*;
use std::path::PathBuf;
use std::sync::OnceLock;

/// The shipped catalog plus a one-joint pendulum: the largest joint on its
/// radial input (horizontal axis), its yoke carrying a tube and a flange.
const PENDULUM: &str = r#"
links:
  tool40:
    role: tool
    mass_kg: 2.0
    shape:
      cylinder: {diameter_mm: 120, length_mm: 20}
    tcp_mm: [0, 0, 20]
    ports:
      - {name: in, side: input, kind: axial, interface: csf40, origin_mm: [0, 0, 0], normal: [0, 0, -1], key: [1, 0, 0], keyways_deg: [0, 90, 180, 270]}
layouts:
  pendulum:
    sequence:
      - module: base_flange
      - module: large
      - module: tube_lm
      - module: tool40
"#;

fn catalog() -> &'static Catalog {
    static C: OnceLock<Catalog> = OnceLock::new();
    C.get_or_init(|| {
        let mut files: Vec<(PathBuf, String)> = mrr_catalog::EMBEDDED
            .iter()
            .map(|(n, t)| (PathBuf::from(*n), (*t).to_owned()))
            .collect();
        files.push(("pendulum.yaml".into(), PENDULUM.into()));
        mrr_catalog::load_sources(&files).unwrap_or_else(|e| panic!("{e}"))
    })
}

fn model(id: &str) -> Model {
    Model::new(&resolve(catalog(), id).unwrap()).unwrap()
}

fn models() -> &'static Vec<Model> {
    static M: OnceLock<Vec<Model>> = OnceLock::new();
    M.get_or_init(|| {
        let mut v: Vec<Model> = Enumeration::new(catalog(), "thesis")
            .unwrap()
            .iter()
            .map(|a| Model::new(&a.unwrap()).unwrap())
            .collect();
        for n in ["puma6", "esi-config1", "esi-config2"] {
            v.push(model(n));
        }
        v
    })
}

fn q_of(m: &Model, u: &[f64]) -> Vec<f64> {
    m.limits()
        .zip(u)
        .map(|((lo, hi), x)| lo + (hi - lo) * x)
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn mass_matrix_equals_rnea_columns_and_is_spd(which in 0usize..67, u in proptest::collection::vec(0.0f64..1.0, 6), payload in 0.0f64..20.0) {
        let m = &models()[which];
        let n = m.dof();
        let q = q_of(m, &u[..n]);
        let mut d = Rigid::new(m, Some(&Payload::point(payload)));
        let mm = d.mass_matrix(&q).clone();
        d.set_gravity(Vector3::zeros());
        let zero = vec![0.0; n];
        let mut col = vec![0.0; n];
        for j in 0..n {
            let mut e = vec![0.0; n];
            e[j] = 1.0;
            d.rnea(&q, &zero, &e, &mut col);
            for i in 0..n {
                prop_assert!((mm[(i, j)] - col[i]).abs() < 1e-12 * (1.0 + mm[(i, j)].abs()), "{} M[{i},{j}]", m.id);
            }
        }
        prop_assert!((mm.clone() - mm.transpose()).abs().max() < 1e-12);
        prop_assert!(mm.clone().cholesky().is_some(), "{}: M must be positive definite", m.id);
    }

    /// The statics pass is RNEA at rest: the same torques to rounding,
    /// with a payload and under a tilted gravity (a base that is not
    /// level), on every model.
    #[test]
    fn gravity_torques_equal_rnea_at_rest(
        which in 0usize..67, u in proptest::collection::vec(0.0f64..1.0, 6), payload in 0.0f64..20.0,
        tilt in proptest::collection::vec(-1.0f64..1.0, 3)
    ) {
        let m = &models()[which];
        let n = m.dof();
        let q = q_of(m, &u[..n]);
        let mut d = Rigid::new(m, Some(&Payload::point(payload)));
        d.set_gravity(Vector3::new(tilt[0], tilt[1], -G0 + tilt[2]));
        let zero = vec![0.0; n];
        let (mut g, mut rnea) = (vec![0.0; n], vec![0.0; n]);
        d.gravity_torques(&q, &mut g);
        d.rnea(&q, &zero, &zero, &mut rnea);
        let scale = rnea.iter().fold(1.0f64, |a, x| a.max(x.abs()));
        for i in 0..n {
            prop_assert!((g[i] - rnea[i]).abs() < 1e-12 * scale, "{}: g[{i}] {} vs RNEA {}", m.id, g[i], rnea[i]);
        }
    }

    #[test]
    fn rnea_splits_into_m_qdd_plus_coriolis_plus_gravity_and_forward_inverts_it(
        which in 0usize..67, u in proptest::collection::vec(0.0f64..1.0, 6), v in proptest::collection::vec(-1.0f64..1.0, 12)
    ) {
        let m = &models()[which];
        let n = m.dof();
        let q = q_of(m, &u[..n]);
        let (qd, qdd) = (&v[..n], &v[6..6 + n]);
        let mut d = Rigid::new(m, None);
        let (mut tau, mut c, mut g, mut back) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        d.rnea(&q, qd, qdd, &mut tau);
        d.coriolis(&q, qd, &mut c);
        d.gravity_torques(&q, &mut g);
        let mm = d.mass_matrix(&q).clone();
        for i in 0..n {
            let mq: f64 = (0..n).map(|j| mm[(i, j)] * qdd[j]).sum();
            prop_assert!((tau[i] - mq - c[i] - g[i]).abs() < 1e-8 * (1.0 + tau[i].abs()));
        }
        prop_assert!(d.forward(&q, qd, &tau, &mut back));
        for i in 0..n {
            prop_assert!((back[i] - qdd[i]).abs() < 1e-7, "{}: qdd[{i}] {} vs {}", m.id, back[i], qdd[i]);
        }
    }

    /// The articulated-body pass and the mass-matrix route (CRBA, RNEA
    /// bias, Cholesky) are two algorithms for one quantity: they agree to
    /// 1e-12, relative to the acceleration's scale, with a payload and at
    /// speed, on every thesis assembly, puma6 and the ESI arms.
    #[test]
    fn aba_gives_the_accelerations_of_crba_and_cholesky(
        which in 0usize..67, u in proptest::collection::vec(0.0f64..1.0, 6),
        v in proptest::collection::vec(-3.0f64..3.0, 12), payload in 0.0f64..20.0
    ) {
        let m = &models()[which];
        let n = m.dof();
        let q = q_of(m, &u[..n]);
        let (qd, tau) = (&v[..n], &v[6..6 + n]);
        let mut d = Rigid::new(m, Some(&Payload::point(payload)));
        let (mut aba, mut crba) = (vec![0.0; n], vec![0.0; n]);
        prop_assert!(d.forward(&q, qd, tau, &mut aba));
        prop_assert!(d.forward_crba(&q, qd, tau, &mut crba));
        let scale = crba.iter().fold(1.0f64, |a, x| a.max(x.abs()));
        for i in 0..n {
            prop_assert!((aba[i] - crba[i]).abs() < 1e-12 * scale, "{}: qdd[{i}] {} (ABA) vs {} (CRBA)", m.id, aba[i], crba[i]);
        }
    }
}

/// Lagrange: C(q, qd) qd = Mdot qd - 1/2 d/dq (qd^T M qd), by central
/// differences of the CRBA mass matrix: an independent route to the
/// velocity terms of RNEA.
#[test]
fn coriolis_matches_the_lagrangian_from_mass_matrix_differences() {
    for m in [model("puma"), model("puma6"), model("esi-config2")] {
        let n = m.dof();
        let q: Vec<f64> = (0..n).map(|i| 0.3 - 0.2 * i as f64).collect();
        let qd: Vec<f64> = (0..n).map(|i| 0.5 + 0.3 * i as f64).collect();
        let mut d = Rigid::new(&m, None);
        let mut c = vec![0.0; n];
        d.coriolis(&q, &qd, &mut c);
        let h = 1e-6;
        let mut dm: Vec<DMatrix<f64>> = Vec::new();
        for k in 0..n {
            let (mut qp, mut qm) = (q.clone(), q.clone());
            qp[k] += h;
            qm[k] -= h;
            let mp = d.mass_matrix(&qp).clone();
            let mn = d.mass_matrix(&qm).clone();
            dm.push((mp - mn) / (2.0 * h));
        }
        for i in 0..n {
            let mut lag = 0.0;
            for k in 0..n {
                for j in 0..n {
                    lag += dm[k][(i, j)] * qd[k] * qd[j] - 0.5 * dm[i][(k, j)] * qd[k] * qd[j];
                }
            }
            assert!(
                (lag - c[i]).abs() < 1e-5 * (1.0 + c[i].abs()),
                "{} joint {i}: {lag} vs {}",
                m.id,
                c[i]
            );
        }
    }
}

#[test]
fn pendulum_gravity_torque_is_m_g_l_sin_q() {
    let m = model("pendulum:RR");
    assert_eq!(m.dof(), 1);
    let mut d = Rigid::new(&m, None);
    // The moving body's mass and the distance of its centre of mass from the
    // axis, from the catalog: yoke, rotor, tube, flange.
    let body = d.body(0);
    let l = Vector3::new(body.com.x, body.com.y, 0.0).norm();
    let mass = body.mass;
    let expect_mass = 2.8 + 2.0 + 1.81 + 2.0; // rotor, yoke (25 - 23), tube_lm, tool40
    assert!((mass - expect_mass).abs() < 1e-12, "{mass}");
    // Find the hanging angle q0 (torque zero, stable), then check the shape.
    let mut best = (f64::INFINITY, 0.0);
    let mut tau = [0.0];
    for k in 0..3600 {
        let q = -std::f64::consts::PI + k as f64 * std::f64::consts::TAU / 3600.0;
        d.gravity_torques(&[q], &mut tau);
        let slope = {
            let mut t2 = [0.0];
            d.gravity_torques(&[q + 1e-6], &mut t2);
            t2[0] - tau[0]
        };
        if slope > 0.0 && tau[0].abs() < best.0 {
            best = (tau[0].abs(), q);
        }
    }
    let q0 = best.1;
    for k in 0..24 {
        let q = -1.1 + 0.1 * k as f64;
        d.gravity_torques(&[q0 + q], &mut tau);
        // The axis is horizontal; q measured from hanging: tau = m g l sin q.
        let expected = mass * G0 * l * q.sin();
        assert!(
            (tau[0] - expected).abs() < 1e-3 * mass * G0 * l,
            "q {q}: {} vs {expected}",
            tau[0]
        );
    }
}

/// Poses of every URDF link at q, by URDF semantics.
fn urdf_link_poses(robot: &urdf_rs::Robot, q: &[f64]) -> Vec<(String, Pose)> {
    let pose_of = |o: &urdf_rs::Pose| {
        let r = nalgebra::Rotation3::from_euler_angles(o.rpy[0], o.rpy[1], o.rpy[2]);
        Pose::new(*r.matrix(), Vector3::new(o.xyz[0], o.xyz[1], o.xyz[2]))
    };
    let mut poses: Vec<(String, Pose)> = vec![(robot.links[0].name.clone(), Pose::IDENTITY)];
    let mut k = 0;
    for j in &robot.joints {
        let parent = poses.iter().find(|(n, _)| *n == j.parent.link).unwrap().1;
        let mut t = parent * pose_of(&j.origin);
        if j.joint_type == urdf_rs::JointType::Revolute {
            t = t * Pose::rot_z(q[k]);
            k += 1;
        }
        poses.push((j.child.link.clone(), t));
    }
    poses
}

/// Gravity torques computed from nothing but the URDF file: each joint
/// holds the weight of every link beyond it about its own axis.
#[test]
fn gravity_agrees_with_the_urdf_inertials() {
    for id in ["puma", "scara", "puma6", "esi-config1"] {
        let m = model(id);
        let robot = urdf_rs::read_from_string(&mrr_urdf::to_string(&m, id).unwrap()).unwrap();
        let n = m.dof();
        let q: Vec<f64> = (0..n).map(|i| 0.4 - 0.25 * i as f64).collect();
        let poses = urdf_link_poses(&robot, &q);
        let mut d = Rigid::new(&m, None);
        let mut tau = vec![0.0; n];
        d.gravity_torques(&q, &mut tau);
        let revolute: Vec<&urdf_rs::Joint> = robot
            .joints
            .iter()
            .filter(|j| j.joint_type == urdf_rs::JointType::Revolute)
            .collect();
        for (i, j) in revolute.iter().enumerate() {
            let axis_frame = poses.iter().find(|(n, _)| *n == j.child.link).unwrap().1;
            let (p, z) = (axis_frame.pos, axis_frame.z_axis());
            // Links beyond joint i: those written after its child in the tree.
            let start = poses.iter().position(|(n, _)| *n == j.child.link).unwrap();
            let mut t = 0.0;
            for (name, pose) in &poses[start..] {
                let link = robot.links.iter().find(|l| &l.name == name).unwrap();
                let c = &link.inertial.origin.xyz;
                let com = pose.transform_point(&Vector3::new(c[0], c[1], c[2]));
                let w = Vector3::new(0.0, 0.0, -G0) * link.inertial.mass.value;
                t -= z.dot(&(com - p).cross(&w));
            }
            assert!(
                (t - tau[i]).abs() < 1e-9 * (1.0 + t.abs()),
                "{id} joint {i}: URDF {t} vs RNEA {}",
                tau[i]
            );
        }
    }
}

fn sim(id: &str, rate: f64, frictionless: bool) -> (Model, Simulator) {
    let m = model(id);
    let mut joints = flex_joints(&m, catalog()).unwrap();
    if frictionless {
        joints = joints.into_iter().map(FlexJoint::frictionless).collect();
    }
    let s = Simulator::new(
        &m,
        None,
        joints,
        SimConfig {
            rate_hz: rate,
            ..SimConfig::default()
        },
    );
    (m, s)
}

fn drift(rate: f64) -> f64 {
    let (m, mut s) = sim("puma", rate, true);
    let n = m.dof();
    // Released from rest away from equilibrium: the arm swings and the
    // springs ring.
    s.set_state(
        &[0.2, 0.5, -0.4],
        &vec![0.0; n],
        &[0.0, 50.0, -40.0],
        &vec![0.0; n],
    );
    let e0 = s.energy().stored();
    let mut worst: f64 = 0.0;
    for _ in 0..10 {
        s.run(0.02);
        worst = worst.max((s.energy().stored() - e0).abs());
    }
    worst / e0.abs().max(1.0)
}

#[test]
fn frictionless_free_swing_conserves_energy_tighter_with_smaller_steps() {
    let coarse = drift(5_000.0);
    let fine = drift(20_000.0);
    eprintln!("relative energy drift: {coarse:e} at 5 kHz, {fine:e} at 20 kHz");
    assert!(fine < 1e-6, "relative drift at 20 kHz: {fine}");
    // RK4: error ~ h^4, so a 4x smaller step should shrink it ~256x; ask 16x.
    assert!(coarse > 16.0 * fine, "coarse {coarse} fine {fine}");
}

#[test]
fn energy_balance_holds_with_friction_torque_and_disturbance() {
    let (_, mut s) = sim("puma", 10_000.0, false);
    s.set_rest(&[0.1, 0.3, -0.2]);
    let e0 = s.energy();
    s.set_motor_torque(&[0.5, -1.0, 0.3]);
    s.set_disturbance(&[2.0, -3.0, 1.0]);
    s.run(0.3);
    let e = s.energy();
    let balance = e.balance_error(&e0);
    assert!(e.dissipated > 0.0 && e.motor_work.abs() > 0.0);
    assert!(
        balance.abs() < 1e-6 * (1.0 + e.motor_work.abs()),
        "energy balance off by {balance}"
    );
}

/// A very stiff flexspline without friction makes the rigid joint: link
/// inertia plus the reflected motor inertia N^2 J_m, driven by N tau_m.
#[test]
fn a_stiff_frictionless_flexible_joint_is_the_rigid_joint() {
    let m = model("pendulum:RR");
    let mut j = flex_joints(&m, catalog()).unwrap()[0].frictionless();
    j.k1 = 5.0e7;
    j.k3 = 0.0;
    let mut s = Simulator::new(
        &m,
        None,
        vec![j],
        SimConfig {
            rate_hz: 40_000.0,
            ..SimConfig::default()
        },
    );
    s.rigid_mut().set_gravity(Vector3::zeros());
    s.set_state(&[0.0], &[0.0], &[0.0], &[0.0]);
    let tau_m = 2.0;
    s.set_motor_torque(&[tau_m]);
    s.run(0.5);
    // Rigid: (J_l + N^2 J_m) q'' = N tau_m with constant J_l (one joint, no gravity).
    let mut r = Rigid::new(&m, None);
    let jl = r.mass_matrix(&[0.0])[(0, 0)];
    let qdd = j.ratio * tau_m / (jl + j.ratio * j.ratio * j.motor_inertia);
    let q_rigid = 0.5 * qdd * 0.25;
    eprintln!(
        "stiff joint after 0.5 s: flexible {} rad, rigid {q_rigid} rad",
        s.q()[0]
    );
    assert!(
        (s.q()[0] - q_rigid).abs() < 1e-3 * q_rigid.abs(),
        "flexible {} rigid {q_rigid}",
        s.q()[0]
    );
}

/// Motor locked (enormous inertia), no gravity, small deflection: the link
/// rings at sqrt(K1 / J_l), the spring-link frequency of the linear model.
#[test]
fn a_locked_motor_gives_the_spring_link_natural_frequency() {
    let m = model("pendulum:RR");
    let mut j = flex_joints(&m, catalog()).unwrap()[0].frictionless();
    j.motor_inertia = 1.0e12;
    let mut s = Simulator::new(
        &m,
        None,
        vec![j],
        SimConfig {
            rate_hz: 20_000.0,
            ..SimConfig::default()
        },
    );
    s.rigid_mut().set_gravity(Vector3::zeros());
    s.set_state(&[1e-5], &[0.0], &[0.0], &[0.0]);
    let jl = Rigid::new(&m, None).mass_matrix(&[0.0])[(0, 0)];
    let omega = (j.k1 / jl).sqrt();
    // Time between the first and the eleventh downward zero crossing: ten periods.
    let mut crossings = Vec::new();
    let mut prev = s.q()[0];
    while crossings.len() < 11 && s.time() < 5.0 {
        s.step();
        let now = s.q()[0];
        if prev > 0.0 && now <= 0.0 {
            let frac = prev / (prev - now);
            crossings.push(s.time() - s.dt() * (1.0 - frac));
        }
        prev = now;
    }
    let period = (crossings[10] - crossings[0]) / 10.0;
    let measured = std::f64::consts::TAU / period;
    eprintln!("locked motor: measured {measured} rad/s, expected {omega} rad/s");
    assert!(
        (measured - omega).abs() < 1e-4 * omega,
        "measured {measured} rad/s, sqrt(K1/J_l) = {omega}"
    );
}

#[test]
fn motor_torque_saturates_at_the_peak_torque() {
    let (_, mut s) = sim("puma", 10_000.0, false);
    let peaks: Vec<f64> = s.joints().iter().map(|j| j.peak_torque).collect();
    s.set_motor_torque(&[1e6, -1e6, 0.5]);
    assert_eq!(s.motor_torque(), &[peaks[0], -peaks[1], 0.5]);
}

#[test]
fn the_simulator_is_deterministic_for_a_seed_and_varies_with_it() {
    let run = |seed: u64| {
        let m = model("puma");
        let joints = flex_joints(&m, catalog()).unwrap();
        let cfg = SimConfig {
            seed,
            sensors: mrr_dynamics::SensorConfig {
                noise_std: 1e-4,
                link_counts_per_rev: Some(1 << 18),
                ..Default::default()
            },
            ..SimConfig::default()
        };
        let mut s = Simulator::new(&m, None, joints, cfg);
        s.set_rest(&[0.0, 0.4, 0.2]);
        s.set_motor_torque(&[0.2, 0.5, 0.1]);
        let mut r = mrr_dynamics::Reading::new(3);
        let mut out = Vec::new();
        for _ in 0..20 {
            s.run(0.005);
            s.read(&mut r);
            out.push((
                r.motor_counts.clone(),
                r.link_counts.clone(),
                s.q().to_vec(),
            ));
        }
        out
    };
    assert_eq!(run(7), run(7));
    assert_ne!(run(7), run(8));
}

#[test]
fn rest_holds_still_under_gravity() {
    let (_, mut s) = sim("puma", 10_000.0, false);
    let q0 = [0.3, 0.6, -0.5];
    s.set_rest(&q0);
    // Hold the motors by commanding the torque that balances the springs.
    let hold: Vec<f64> = (0..3)
        .map(|i| s.spring_torque(i) / s.joints()[i].ratio)
        .collect();
    s.set_motor_torque(&hold);
    s.run(0.2);
    for (q, q0) in s.q().iter().zip(q0) {
        assert!((q - q0).abs() < 1e-9, "{q} drifted from {q0}");
    }
}

#[test]
fn non_finite_sensor_noise_means_no_noise_not_a_panic() {
    let m = model("puma");
    let joints = flex_joints(&m, catalog()).unwrap();
    let cfg = SimConfig {
        sensors: mrr_dynamics::SensorConfig {
            noise_std: f64::INFINITY,
            ..Default::default()
        },
        ..SimConfig::default()
    };
    let mut s = Simulator::new(&m, None, joints.clone(), cfg);
    let mut clean = Simulator::new(&m, None, joints, SimConfig::default());
    let (mut a, mut b) = (mrr_dynamics::Reading::new(3), mrr_dynamics::Reading::new(3));
    s.read(&mut a);
    clean.read(&mut b);
    assert_eq!(a, b);
}

/// `OpenLoop` with `hold` is the hold above (the arm stays at rest), its
/// samples fall every `every` steps plus the last, and it refuses a torque
/// vector of the wrong length instead of indexing past the joints.
#[test]
fn open_loop_holds_at_rest_samples_on_schedule_and_refuses_a_wrong_length() {
    let (_, mut s) = sim("puma", 10_000.0, false);
    let q0 = [0.3, 0.6, -0.5];
    s.set_rest(&q0);
    let hold = mrr_dynamics::OpenLoop {
        torque: vec![0.0; 3],
        sine_hz: None,
        hold: true,
    };
    let mut times = Vec::new();
    hold.run(&mut s, 2000, 300, |sim| times.push(sim.time()))
        .unwrap();
    for (q, q0) in s.q().iter().zip(q0) {
        assert!((q - q0).abs() < 1e-9, "{q} drifted from {q0}");
    }
    // Steps 0, 300, ..., 1800 and the last, 2000, at 10 kHz.
    let want: Vec<f64> = (0..=6).map(|k| f64::from(k) * 0.03).chain([0.2]).collect();
    assert_eq!(times.len(), want.len(), "{times:?}");
    for (t, w) in times.iter().zip(&want) {
        assert!((t - w).abs() < 1e-9, "{times:?}");
    }
    let wrong = mrr_dynamics::OpenLoop {
        torque: vec![0.0; 2],
        sine_hz: Some(1.0),
        hold: false,
    };
    let e = wrong.run(&mut s, 10, 1, |_| {}).unwrap_err();
    assert!(e.to_string().contains("2 values for 3 joints"), "{e}");
}

/// The balance is the stored-energy change less the net work in.
#[test]
fn the_energy_balance_error_is_stored_change_less_net_work() {
    let at = |stored: f64, w: f64, d: f64, x: f64| mrr_dynamics::Energy {
        link_kinetic: stored,
        motor_kinetic: 0.0,
        potential: 0.0,
        spring: 0.0,
        end_stop: 0.0,
        motor_work: w,
        dissipated: d,
        disturbance_work: x,
    };
    // Stored 1 -> 4 J with 5 J in, 1.5 J dissipated, 0.25 J to the disturbance:
    // 3 - (5 - 1.5 - 0.25) = -0.25 J.
    let e = at(4.0, 5.0, 1.5, 0.25).balance_error(&at(1.0, 0.0, 0.0, 0.0));
    assert!((e + 0.25).abs() < 1e-15, "{e}");
}

/// One flexible joint is two inertias on a spring: its stiffest mode is
/// `sqrt(k (1 / (N^2 J_m) + 1 / M_11))` exactly (at zero deflection), and
/// the limit is RK4's radius over mode plus friction slope.
#[test]
fn the_step_limit_of_one_joint_is_the_two_inertia_spring_mode() {
    let (m, mut s) = sim("small-bench", 10_000.0, false);
    let j = s.joints()[0];
    let m11 = Rigid::new(&m, None).mass_matrix(&[0.0])[(0, 0)];
    let want = (j.k1 * (1.0 / (j.ratio * j.ratio * j.motor_inertia) + 1.0 / m11)).sqrt();
    let l = s.step_limit();
    assert!(
        (l.omega_max - want).abs() < 1e-9 * want,
        "{} vs {want}",
        l.omega_max
    );
    let slope = |f: &mrr_dynamics::Friction| f.viscous + f.coulomb / f.v_smooth;
    let d = (slope(&j.motor_friction) / j.motor_inertia).max(slope(&j.link_friction) / m11);
    assert!(
        (l.damping_max - d).abs() < 1e-9 * d,
        "{} vs {d}",
        l.damping_max
    );
    assert!((l.max_step - mrr_dynamics::RK4_RADIUS / (want + d)).abs() < 1e-15);
}

/// The limit means something: with the motors let go (the springs pull
/// them), the plant integrates and stays finite at the limit; at the rate
/// where the spring mode alone puts `h omega` at 5, well past RK4's
/// radius, RK4 blows up, and the simulator says so. (The friction slope's share of the limit is
/// the smoothed Coulomb law near rest: it saturates, so too long a step
/// there makes the friction chatter rather than diverge; the limit keeps
/// it resolved.)
#[test]
fn rk4_holds_at_the_step_limit_and_diverges_well_below_it() {
    let (_, mut probe) = sim("puma", 10_000.0, false);
    probe.set_rest(&[0.0, 0.3, 0.2]);
    let limit = probe.step_limit();
    let rate = limit.min_rate();
    assert!(limit.omega_max / 5.0 < rate, "{limit:?}");
    let run = |rate: f64| {
        let (_, mut s) = sim("puma", rate, false);
        s.set_rest(&[0.0, 0.3, 0.2]);
        let u = mrr_dynamics::OpenLoop {
            torque: vec![0.0; 3],
            sine_hz: None,
            hold: false,
        };
        u.run(&mut s, (0.5 * rate) as u64, 1_000_000, |_| {})
    };
    run(rate.ceil()).unwrap();
    let e = run(limit.omega_max / 5.0).unwrap_err();
    assert!(e.to_string().contains("non-finite"), "{e}");
}

/// An end stop is a spring in series with the flexspline: a constant
/// motor torque `tau` pushing the link into it settles where the stop's
/// torque `K1 p` balances the spring's `N tau` less gravity, so the link
/// sits `p` past its range and no further. On the way the energy balance
/// holds with the contact's stored energy and its damping, and the step
/// limit counts the contact's stiffness.
#[test]
fn an_end_stop_holds_the_link_its_torque_over_the_stiffness_past_the_range() {
    let (m, mut s) = sim("small-bench", 10_000.0, false);
    let free = s.step_limit();
    let hi = 0.3;
    s.set_end_stops(&[[-hi, hi]]);
    let stop = s.end_stops()[0];
    let j = s.joints()[0];
    assert_eq!(stop.stiffness, j.k1);
    let limit = s.step_limit();
    assert!(limit.omega_max > free.omega_max, "{limit:?} vs {free:?}");
    // Two springs of K1 on the link at most double its stiffest mode's
    // stiffness: the mode rises by at most sqrt(2).
    assert!(limit.omega_max <= 2f64.sqrt() * free.omega_max * (1.0 + 1e-9));
    assert!(limit.min_rate() < 10_000.0, "{limit:?}");
    let start = s.energy();
    let tau = 0.05; // N m, motor side
    let u = mrr_dynamics::OpenLoop {
        torque: vec![tau],
        sine_hz: None,
        hold: false,
    };
    u.run(&mut s, 100_000, 1_000_000, |_| {}).unwrap();
    let q = s.q()[0];
    let mut g = [0.0];
    Rigid::new(&m, None).gravity_torques(&[q], &mut g);
    // At rest: K1 p = N tau - g (q); the link's spring torque is N tau.
    let p = (j.ratio * tau - g[0]) / j.k1;
    assert!(p > 0.0, "pushing into the stop: {p}");
    assert!(((q - hi) - p).abs() < 1e-3 * p, "past by {} vs {p}", q - hi);
    assert!(s.qd()[0].abs() < 1e-6, "at rest: {}", s.qd()[0]);
    let e = s.energy();
    assert!(e.end_stop > 0.0);
    let err = e.balance_error(&start).abs();
    assert!(err < 1e-6 * e.motor_work.abs(), "{err} of {}", e.motor_work);
}

/// The simulator's step against a plain RK4 of the same plant written out
/// here from the model's equations (docs/thesis-notes.md): the C library's
/// `tanh` in the friction, `sin_cos` at every stage through
/// `Rigid::forward`, divisions where the step multiplies by reciprocals.
/// Over 2,000 steps (0.2 s) of puma and puma6 swinging under torques and
/// disturbances, every state agrees to 1e-12 of its scale: the fast paths
/// change rounding, not the integration.
#[test]
fn the_simulator_step_equals_a_plain_rk4_of_the_plant() {
    for id in ["puma", "puma6"] {
        let (m, mut s) = sim(id, 10_000.0, false);
        let n = m.dof();
        let joints = s.joints().to_vec();
        let q0: Vec<f64> = (0..n).map(|i| 0.2 - 0.15 * i as f64).collect();
        s.set_rest(&q0);
        let tau_m: Vec<f64> = (0..n).map(|i| 0.4 - 0.3 * i as f64).collect();
        let tau_d: Vec<f64> = (0..n).map(|i| 1.5 - i as f64).collect();
        s.set_motor_torque(&tau_m);
        s.set_disturbance(&tau_d);
        let tau_m = s.motor_torque().to_vec();
        let mut x: Vec<f64> = [s.q(), s.qd(), s.theta(), s.theta_d()].concat();
        let mut rigid = Rigid::new(&m, None);
        let plain_tanh = |f: &mrr_dynamics::Friction, v: f64| {
            f.viscous * v + f.coulomb * (v / f.v_smooth).tanh()
        };
        let mut deriv = |x: &[f64]| -> Vec<f64> {
            let (q, qd) = (&x[..n], &x[n..2 * n]);
            let (th, thd) = (&x[2 * n..3 * n], &x[3 * n..]);
            let mut dx = vec![0.0; 4 * n];
            let mut tau_link = vec![0.0; n];
            for i in 0..n {
                let j = &joints[i];
                let tau_f = j.spring_torque(th[i] / j.ratio - q[i]);
                tau_link[i] = tau_f - plain_tanh(&j.link_friction, qd[i]) - tau_d[i];
                dx[2 * n + i] = thd[i];
                dx[3 * n + i] =
                    (tau_m[i] - plain_tanh(&j.motor_friction, thd[i]) - tau_f / j.ratio)
                        / j.motor_inertia;
            }
            dx[..n].copy_from_slice(qd);
            assert!(rigid.forward(q, qd, &tau_link, &mut dx[n..2 * n]));
            dx
        };
        let h = s.dt();
        let axpy = |x: &[f64], k: &[f64], a: f64| -> Vec<f64> {
            x.iter().zip(k).map(|(x, k)| x + a * k).collect()
        };
        let mut worst = 0.0f64;
        for _ in 0..2000 {
            let k1 = deriv(&x);
            let k2 = deriv(&axpy(&x, &k1, h / 2.0));
            let k3 = deriv(&axpy(&x, &k2, h / 2.0));
            let k4 = deriv(&axpy(&x, &k3, h));
            for i in 0..4 * n {
                x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
            s.step();
            let fast: Vec<f64> = [s.q(), s.qd(), s.theta(), s.theta_d()].concat();
            for (part, range) in (0..4).map(|p| (p, p * n..(p + 1) * n)) {
                let scale = x[range.clone()].iter().fold(1.0f64, |a, v| a.max(v.abs()));
                for i in range {
                    worst = worst.max((fast[i] - x[i]).abs() / scale);
                    assert!(
                        (fast[i] - x[i]).abs() <= 1e-12 * scale,
                        "{id}: state {i} (part {part}) {} vs {}",
                        fast[i],
                        x[i]
                    );
                }
            }
        }
        let moved = (s.q()[1] - q0[1]).abs();
        assert!(moved > 1e-3, "{id}: the arm moved ({moved} rad)");
        eprintln!("{id}: worst relative difference {worst:e}");
    }
}
