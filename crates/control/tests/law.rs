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

/// One reading of the motor error: along any smooth motion of link and
/// motor (accelerations included, which no joint measures), the rate the
/// law computes is the time derivative of the error it computes, by a
/// central difference. This holds for any link gain because the law's K2
/// is K12 / J_max, which cancels the link acceleration from `phi'`.
#[test]
fn the_motor_error_rate_is_the_derivative_of_the_motor_error() {
    let b = esi_config1_bounds(1_000_000);
    let traj = Sinusoid {
        amplitude: 1.2,
        period: 7.0,
        offset: 0.1,
    };
    for (joint, link_gain) in [(0, 1.0), (1, 0.3), (2, 4.0)] {
        let law = Robust::new(
            &b[joint],
            RobustParams {
                link_gain,
                ..RobustParams::table_5_7()[joint]
            },
        );
        let n = b[joint].ratio;
        // The link lags the desired motion and wobbles; the motor leads it
        // by a deflection that varies (both with nonzero accelerations).
        let state = |t: f64| {
            let q = 1.1 * (std::f64::consts::TAU * t / 7.0 - 0.2).sin() + 0.01 * (9.0 * t).sin();
            let qd = 1.1 * std::f64::consts::TAU / 7.0
                * (std::f64::consts::TAU * t / 7.0 - 0.2).cos()
                + 0.09 * (9.0 * t).cos();
            let delta = 1e-3 * (3.0 * t).sin();
            let delta_d = 3e-3 * (3.0 * t).cos();
            JointState {
                q,
                qd,
                theta: n * (q + delta),
                theta_d: n * (qd + delta_d),
            }
        };
        for k in 0..20 {
            let t = 0.37 * f64::from(k);
            let h = 1e-5;
            let e = |t: f64| law.motor_error(&traj.sample(t), &state(t)).e2;
            let fd = (e(t + h) - e(t - h)) / (2.0 * h);
            let rate = law.motor_error(&traj.sample(t), &state(t)).e2d;
            assert!(
                (fd - rate).abs() < 1e-5 * rate.abs().max(1.0),
                "joint {joint} t {t}: difference {fd}, law {rate}"
            );
        }
    }
}

/// At the thesis's 50 Hz the observer is stable for every gain (its
/// forward-Euler form diverges at k = 200 below 100.5 Hz), and on a slow
/// sinusoid it gives what the continuous filter of eqs. 5.1-5.2 gives in
/// steady state: `G(jw) = (k - 1) - (k^2 + 1) / (jw + k + 1)` applied to
/// `e_p = sin(w t)` (the ramp-invariant update is exact up to O((w dt)^2)).
#[test]
fn the_observer_is_stable_and_exact_at_50_hz() {
    let dt = 0.02;
    let w = std::f64::consts::TAU / 10.0;
    for k in [20.0, 200.0, 2000.0, 1e4] {
        let mut o = Observer::new(k, dt);
        let mut worst: f64 = 0.0;
        for i in 0..=1000 {
            let t = f64::from(i) * dt;
            let est = o.update((w * t).sin());
            assert!(est.is_finite() && est.abs() < 10.0, "k {k}: {est}");
            if t > 10.0 {
                // Re and Im of G(jw), then the steady-state response.
                let den = w * w + (k + 1.0) * (k + 1.0);
                let re = (k - 1.0) - (k * k + 1.0) * (k + 1.0) / den;
                let im = (k * k + 1.0) * w / den;
                let want = re * (w * t).sin() + im * (w * t).cos();
                worst = worst.max((est - want).abs());
            }
        }
        // Within 1 % of the estimate's amplitude (w).
        assert!(worst < 0.01 * w, "k {k}: {worst}");
    }
}

/// The boundary-layer rule's noise figure: the standard deviation of a
/// velocity differenced from two noisy, quantized readings, checked
/// against a seeded simulation of exactly that.
#[test]
fn the_difference_noise_figure_matches_a_simulation() {
    use rand::{RngExt, SeedableRng};
    use rand_distr::{Distribution, Normal};
    let noise = mrr_control::VelocityNoise {
        rate_hz: 1000.0,
        link_resolution: std::f64::consts::TAU / f64::from(1u32 << 18),
        motor_resolution: std::f64::consts::TAU / f64::from(1u32 << 20),
        noise_std: 2e-5,
        velocity_filter: 0.0,
    };
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    let gauss = Normal::new(0.0, noise.noise_std).unwrap();
    let r = noise.link_resolution;
    let read =
        |x: f64, rng: &mut rand_chacha::ChaCha8Rng| ((x + gauss.sample(rng)) / r).floor() * r;
    let (mut sum, mut sum2, n) = (0.0, 0.0, 200_000);
    for i in 1..=n {
        // A slow ramp sweeps the quantization phase.
        let x = 1e-7 * f64::from(i) + rng.random_range(0.0..r);
        let now = read(x, &mut rng);
        let prev = read(x - 1e-7, &mut rng);
        let v = (now - prev) * noise.rate_hz;
        sum += v;
        sum2 += v * v;
    }
    let sd = (sum2 / f64::from(n) - (sum / f64::from(n)).powi(2)).sqrt();
    let want = noise.difference_std(r);
    assert!((sd / want - 1.0).abs() < 0.03, "{sd} {want}");
}
