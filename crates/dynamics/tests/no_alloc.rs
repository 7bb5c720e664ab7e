//! RNEA, CRBA, forward dynamics and the simulator step allocate nothing.

#![cfg(debug_assertions)] // assert_no_alloc checks only in debug builds.

use assert_no_alloc::{AllocDisabler, assert_no_alloc};
use mrr_dynamics::{Payload, Reading, Rigid, SimConfig, Simulator, flex_joints};

#[global_allocator]
static ALLOCATOR: AllocDisabler = AllocDisabler;

#[test]
fn dynamics_hot_paths_do_not_allocate() {
    let cat = mrr_catalog::embedded().unwrap();
    let m = mrr_kinematics::Model::new(&mrr_assembly::resolve(&cat, "puma6").unwrap()).unwrap();
    let mut d = Rigid::new(&m, Some(&Payload::point(13.6)));
    let q = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6];
    let mut tau = [0.0; 6];
    let mut qdd = [0.0; 6];
    let joints = flex_joints(&m, &cat).unwrap();
    let mut s = Simulator::new(&m, None, joints, SimConfig::default());
    s.set_rest(&q);
    let mut r = Reading::new(6);
    assert_no_alloc(|| {
        d.rnea(&q, &q, &q, &mut tau);
        d.gravity_torques(&q, &mut tau);
        d.coriolis(&q, &q, &mut tau);
        d.bias(&q, &q, &mut tau);
        let _ = d.mass_matrix(&q);
        d.forward(&q, &q, &tau, &mut qdd);
        d.forward_crba(&q, &q, &tau, &mut qdd);
        s.set_motor_torque(&tau);
        s.set_disturbance(&tau);
        s.step();
        s.read(&mut r);
    });
}
