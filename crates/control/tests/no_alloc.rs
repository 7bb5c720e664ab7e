//! The controllers' steps allocate nothing: a robust step in both readings
//! of eq. 4.21, a PID step, an observer update and a trajectory sample.

#![cfg(debug_assertions)] // assert_no_alloc checks only in debug builds.

use assert_no_alloc::{AllocDisabler, assert_no_alloc};
use mrr_control::{
    Config, DeltaF, JointState, Observer, Pid, PidGains, PointToPoint, Robust, RobustParams,
    Sinusoid, Trajectory, joint_bounds,
};

#[global_allocator]
static ALLOCATOR: AllocDisabler = AllocDisabler;

#[test]
fn controller_steps_do_not_allocate() {
    let cat = mrr_catalog::embedded().unwrap();
    let model = mrr_kinematics::Model::new(&mrr_assembly::resolve(&cat, "puma").unwrap()).unwrap();
    let b = joint_bounds(
        &model,
        &cat,
        &Config {
            work: 1_000_000,
            ..Config::for_sinusoid(3, 0.2, 2.0)
        },
    )
    .unwrap();
    let p = RobustParams::table_5_7()[0];
    let printed = Robust::new(&b[0], p);
    let saturated = Robust::new(
        &b[0],
        RobustParams {
            delta_f: DeltaF::Saturated { eps: 0.05 },
            ..p
        },
    );
    let g = PidGains::from_bounds(&b[0], 2.0, 0.005);
    let mut pid = Pid::new(g, b[0].ratio, b[0].torque_limit, 1e-3);
    let mut obs = Observer::new(200.0, 1e-3);
    let sine = Sinusoid {
        amplitude: 0.2,
        period: 2.0,
        offset: 0.0,
    };
    let move_ = PointToPoint {
        from: 0.0,
        to: 0.3,
        duration: 1.0,
    };
    let s = JointState {
        q: 0.05,
        qd: 0.1,
        theta: 5.2,
        theta_d: 9.0,
    };
    let mut sum = 0.0;
    assert_no_alloc(|| {
        for k in 0..100 {
            let t = f64::from(k) * 1e-3;
            let d = sine.sample(t);
            let m = move_.sample(t);
            sum += printed.step(&d, &s) + saturated.step(&d, &s);
            sum += pid.step(m[0], s.q) + obs.update(d[0] - s.q);
        }
    });
    assert!(sum.is_finite());
}
