//! Properties of the joint controllers that hold whatever the plant: the
//! observer converges on a known signal, anti-windup releases at once, the
//! robust law is deterministic and never exceeds its torque limit.

use mrr_control::{
    Config, JointState, Observer, Pid, PidGains, Robust, RobustParams, Sinusoid, Trajectory,
    joint_bounds,
};

/// Largest |estimate - true velocity error| over the last 5 s of 10 s of
/// e_p = sin(w t), sampled every `dt`.
/// The bounds of the ESI configuration 1 arm, its four joints following
/// 1.5 rad sin(2 pi t / 10 s) (eq. 5.3), searched with `work`.
fn esi_config1_bounds(work: usize) -> Vec<mrr_control::JointBounds> {
    let cat = mrr_catalog::embedded().unwrap();
    let model =
        mrr_kinematics::Model::new(&mrr_assembly::resolve(&cat, "esi-config1").unwrap()).unwrap();
    joint_bounds(
        &model,
        &cat,
        &Config {
            work,
            ..Config::for_sinusoid(4, 1.5, 10.0)
        },
    )
    .unwrap()
}

fn observer_error(k: f64, dt: f64) -> f64 {
    let w = std::f64::consts::TAU / 10.0;
    let mut o = Observer::new(k, dt);
    let mut worst: f64 = 0.0;
    let steps = (10.0 / dt) as usize;
    for i in 0..=steps {
        let t = i as f64 * dt;
        let est = o.update((w * t).sin());
        if t > 5.0 {
            worst = worst.max((est - w * (w * t).cos()).abs());
        }
    }
    worst
}

#[test]
fn the_observer_converges_on_a_known_signal_as_its_gain_grows() {
    // Its estimate tends to e' as k grows: (k - 1)/(k + 1) e' - 2/(k + 1) e.
    let (e20, e90, e400) = (
        observer_error(20.0, 1e-3),
        observer_error(90.0, 1e-3),
        observer_error(400.0, 1e-3),
    );
    assert!(e20 > e90 && e90 > e400, "{e20} {e90} {e400}");
    assert!(e400 < 0.01, "{e400}");
    // At the thesis's 50 Hz the forward-Euler update is stable up to k < 99.
    assert!(observer_error(60.0, 0.02) < 0.08);
}

#[test]
fn anti_windup_releases_as_soon_as_the_error_reverses() {
    let g = PidGains {
        kp: 100.0,
        ki: 400.0,
        kd: 0.0,
        tf: 0.01,
    };
    let mut p = Pid::new(g, 100.0, 1.0, 0.001);
    for _ in 0..5000 {
        assert_eq!(p.step(10.0, 0.0), 1.0, "saturated at the limit");
    }
    // Without anti-windup, 5 s of integral would hold the output at +1 N m
    // for seconds after the error turns; with it, one step suffices.
    let out = p.step(-0.5, 0.0);
    assert!(out < 1.0, "{out}");
    let mut out = 1.0;
    for _ in 0..100 {
        out = p.step(-0.5, 0.0);
    }
    assert!(out < 0.0, "{out}");
}

#[test]
fn the_robust_law_is_deterministic_and_never_exceeds_its_limit() {
    let b = esi_config1_bounds(4_000_000);
    let tr = Sinusoid {
        amplitude: 90f64.to_radians(),
        period: 10.0,
        offset: 0.0,
    };
    for (i, params) in RobustParams::table_5_7().into_iter().enumerate() {
        let law = Robust::new(&b[i], params);
        for k in 0..2000 {
            let t = k as f64 * 0.005;
            let x = (k as f64 * 0.37).sin();
            let s = JointState {
                q: 2.0 * x,
                qd: 3.0 * (k as f64 * 0.11).cos(),
                theta: 160.0 * x + 30.0 * (k as f64).sin(),
                theta_d: 500.0 * x,
            };
            let d = tr.sample(t);
            let u = law.step(&d, &s);
            assert!(u.abs() <= b[i].torque_limit && u.is_finite());
            assert_eq!(u.to_bits(), law.step(&d, &s).to_bits());
        }
    }
}

/// Table 5.7's K3 multiplies J_mw in eq. 4.43: in SI that is no stiffness.
#[test]
fn table_5_7_linear_gains_give_no_si_stiffness() {
    let b = esi_config1_bounds(1_000_000);
    for (i, p) in RobustParams::table_5_7().into_iter().enumerate() {
        let stiffness = b[i].motor_inertia * p.k3; // N m per motor rad
        let gravity_per_motor_rad = b[i].gravity / b[i].ratio; // what holding the arm needs, N m
        assert!(stiffness < 1e-4, "joint {}: {stiffness}", i + 1);
        // Where gravity loads the joint, a full motor turn of error would not
        // produce a thousandth of the torque that holds the arm.
        if b[i].gravity > 1.0 {
            assert!(
                stiffness * std::f64::consts::TAU < 1e-3 * gravity_per_motor_rad,
                "joint {}",
                i + 1
            );
        }
    }
}

/// The two readings of 4.21's compensation term differ by K10's sign only:
/// as printed K10 enters with a fixed sign; the saturation-type reading
/// gives it the sign of the link velocity error (saturated beyond eps).
/// With everything else equal, the desired motor angles N phi of e1' = +v
/// and e1' = -v differ by 2 N K10 / K11 more under the saturated reading,
/// and the torque difference is J_m K3 times that (the u1 term is off).
#[test]
fn the_saturated_reading_gives_k10_the_sign_of_the_velocity_error() {
    let b = esi_config1_bounds(1_000_000);
    let c = b[1].constants;
    let base = RobustParams {
        k33: 0.0,
        ..RobustParams::table_5_7()[1]
    };
    let torque = |delta_f, qd: f64| {
        // Desired at rest at 0.1 rad; the link at 0.1 rad moving at qd; the
        // motor where the spring is relaxed and still.
        let s = JointState {
            q: 0.1,
            qd,
            theta: 0.1 * b[1].ratio,
            theta_d: 0.0,
        };
        // No torque limit, so the comparison sees the law unclamped.
        let law = Robust::new(
            &mrr_control::JointBounds {
                torque_limit: f64::INFINITY,
                ..b[1].clone()
            },
            RobustParams { delta_f, ..base },
        );
        law.step(&[0.1, 0.0, 0.0, 0.0], &s)
    };
    let v = 0.5; // rad/s, beyond the boundary layer
    let sat = mrr_control::DeltaF::Saturated { eps: 0.05 };
    let printed = mrr_control::DeltaF::AsPrinted;
    // e1' = -qd: moving forward (qd = +v) is e1' = -v.
    let gap = |d| torque(d, -v) - torque(d, v);
    let expected = b[1].motor_inertia * base.k3 * b[1].ratio * 2.0 * c.k10 / c.k11;
    assert!((gap(sat) - gap(printed) - expected).abs() < 1e-9 * expected.abs().max(1.0));
    assert!(expected > 0.0);
    // Inside the boundary layer the term is linear in e1'.
    let small = |d, e: f64| torque(d, -e) - torque(d, e);
    let half = small(sat, 0.01) - small(printed, 0.01);
    assert!((half - expected * 0.01 / 0.05).abs() < 1e-9 * expected);
}
