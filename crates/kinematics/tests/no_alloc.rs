//! The hot paths allocate nothing: run under an allocator that aborts the
//! test process on any allocation inside `assert_no_alloc`.

#![cfg(debug_assertions)] // assert_no_alloc checks only in debug builds.

use assert_no_alloc::{AllocDisabler, assert_no_alloc};
use mrr_kinematics::{Model, Pose};
use nalgebra::{Matrix6xX, Vector3};

#[global_allocator]
static ALLOCATOR: AllocDisabler = AllocDisabler;

#[test]
fn fk_jacobian_and_frames_do_not_allocate() {
    let cat = mrr_catalog::embedded().unwrap();
    for name in ["puma", "puma6", "esi-config1"] {
        let m = Model::new(&mrr_assembly::resolve(&cat, name).unwrap()).unwrap();
        let n = m.dof();
        let q: Vec<f64> = (0..n).map(|i| 0.1 * i as f64).collect();
        let mut j = Matrix6xX::zeros(n);
        let mut frames = vec![Pose::IDENTITY; n];
        let mut parts = vec![Pose::IDENTITY; m.parts.len()];
        let mut axes = vec![(Vector3::zeros(), Vector3::z()); n];
        let tool = assert_no_alloc(|| {
            let a = m.tool_pose(&q);
            m.jacobian(&q, &mut j);
            m.body_frames(&q, &mut frames);
            m.part_poses(&q, &mut frames, &mut parts);
            m.axes(&q, &mut axes);
            a
        });
        assert!(tool.max_diff(&m.tool_pose(&q)) == 0.0);
    }
}
