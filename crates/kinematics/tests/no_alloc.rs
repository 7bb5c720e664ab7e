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

/// `IkSolver::solve` allocates nothing per target, on every route: the
/// closed form, the 1-D search, the 3-joint position, the numeric search.
#[test]
fn the_ik_solver_does_not_allocate_per_target() {
    use mrr_kinematics::{IkSolver, IkTarget, PoseIkOptions};
    let cat = mrr_catalog::embedded().unwrap();
    for (name, position) in [
        ("thesis-wrist:AA-RA-RA-RA-RR-AA", false),
        ("puma6", false),
        ("puma", true),
        ("esi-config1", false),
    ] {
        let m = Model::new(&mrr_assembly::resolve(&cat, name).unwrap()).unwrap();
        let n = m.dof();
        let q: Vec<f64> = (0..n).map(|i| 0.2 + 0.1 * i as f64).collect();
        let tool = m.tool_pose(&q);
        let target = if position {
            IkTarget::Position(tool.pos)
        } else {
            IkTarget::Pose(tool)
        };
        let opts = PoseIkOptions {
            starts: 8,
            ..PoseIkOptions::default()
        };
        let mut solver = IkSolver::new(&m, &opts, 1e-9);
        let found = assert_no_alloc(|| {
            let a = solver.solve(&target, &mut |_| true).solutions;
            let b = solver.solve(&target, &mut |_| true).solutions;
            a.min(b)
        });
        assert!(found > 0, "{name}");
    }
}
