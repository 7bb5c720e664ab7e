//! The library tour of the README, compiled and run by the tests
//! (`tests/main.rs` runs every example): the catalog, a model, its DH
//! table and URDF, rigid-body dynamics, the flexible-joint simulator, the
//! controller's bounds and one step of the robust law, and one run of the
//! chapter-5 harness.
//!
//! `cargo run --example library`

fn main() -> anyhow::Result<()> {
    let catalog = mrr_catalog::embedded()?;
    let model = mrr_kinematics::Model::new(&mrr_assembly::resolve(&catalog, "puma")?)?;
    let tool = model.tool_pose(&[0.1, 0.2, 0.3]);
    let config = mrr_control::Config::for_sinusoid(3, 90f64.to_radians(), 10.0);
    let bounds = mrr_control::joint_bounds(&model, &catalog, &config)?;

    let dh = mrr_kinematics::DhTable::standard(&model);
    assert!(dh.fk(&[0.1, 0.2, 0.3]).max_diff(&tool) < 1e-12);
    let urdf = mrr_urdf::to_string(&model, "puma")?;
    let payload = mrr_dynamics::Payload::point(13.6);
    let mut dynamics = mrr_dynamics::Rigid::new(&model, Some(&payload));
    let mut tau = [0.0; 3];
    dynamics.rnea(&[0.1, 0.2, 0.3], &[0.0; 3], &[0.0; 3], &mut tau);

    let joints = mrr_dynamics::flex_joints(&model, &catalog)?;
    let mut sim = mrr_dynamics::Simulator::new(&model, None, joints, Default::default());
    sim.set_rest(&[0.0, 0.3, 0.2]);
    sim.run(0.05);

    // The robust law of eqs. 4.21 and 4.43 on joint 2's bounds, its
    // parameters for a 1 kHz loop on 20-bit encoders.
    let noise = mrr_control::VelocityNoise {
        rate_hz: 1000.0,
        link_resolution: std::f64::consts::TAU / f64::from(1u32 << 20),
        motor_resolution: std::f64::consts::TAU / f64::from(1u32 << 20),
        noise_std: 0.0,
        velocity_filter: 0.0,
    };
    let params = mrr_control::RobustParams::initial(&bounds[1], &noise);
    let law = mrr_control::Robust::new(&bounds[1], params);
    let desired = mrr_control::Trajectory::sample(
        &mrr_control::Sinusoid {
            amplitude: 0.5,
            period: 10.0,
            offset: 0.0,
        },
        0.1,
    );
    let state = mrr_control::JointState {
        q: 0.05,
        qd: 0.3,
        theta: 5.0,
        theta_d: 30.0,
    };
    let motor_torque = law.step(&desired, &state); // N m, clamped at the torque limit
    assert!(motor_torque.abs() <= bounds[1].torque_limit);

    // One run of chapter 5's harness (the whole chapter: mrr_experiment::thesis).
    let run = mrr_experiment::Run {
        duration: 0.5,
        ..mrr_experiment::Run::esi("esi-config1", 0.0, 1000.0, 1)
    };
    let esi = mrr_kinematics::Model::new(&mrr_assembly::resolve(&catalog, &run.assembly)?)?;
    let b = mrr_experiment::bounds_for(&catalog, &esi, &run.trajectory, 3, 13.6)?;
    let law = mrr_experiment::initial(mrr_experiment::Kind::Pid, &b, &run);
    let result = mrr_experiment::simulate(&catalog, &run, &law, &b)?;
    assert!(result.stable);

    println!(
        "puma: tool at {:.3?} m, {} URDF bytes, gravity torques {tau:.2?} N m, q after 50 ms {:.4?}",
        tool.pos.as_slice(),
        urdf.len(),
        sim.q()
    );
    println!(
        "joint 2: inertia {:.3}..{:.3} kg m^2, robust torque {motor_torque:.3} N m; ESI PID MSE {:.4?} deg^2",
        bounds[1].inertia[0], bounds[1].inertia[1], result.mse_deg2
    );
    Ok(())
}
