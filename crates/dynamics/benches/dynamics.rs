//! Criterion benches of the dynamics. Figures and targets: docs/benchmarks.md.

use criterion::{Criterion, criterion_group, criterion_main};
use mrr_dynamics::{Payload, Rigid, SimConfig, Simulator, flex_joints};
use mrr_kinematics::Model;
use std::hint::black_box;

fn dynamics(c: &mut Criterion) {
    let cat = mrr_catalog::embedded().unwrap();
    for (name, label) in [("puma", "3dof"), ("puma6", "6dof")] {
        let m = Model::new(&mrr_assembly::resolve(&cat, name).unwrap()).unwrap();
        let n = m.dof();
        let mut d = Rigid::new(&m, Some(&Payload::point(13.6)));
        let q: Vec<f64> = (0..n).map(|i| 0.1 + 0.2 * i as f64).collect();
        let qd: Vec<f64> = (0..n).map(|i| 0.3 - 0.1 * i as f64).collect();
        let mut tau = vec![0.0; n];
        let mut qdd = vec![0.0; n];
        c.bench_function(&format!("rnea/{label}"), |b| {
            b.iter(|| d.rnea(black_box(&q), &qd, &qd, &mut tau))
        });
        c.bench_function(&format!("crba/{label}"), |b| {
            b.iter(|| d.mass_matrix(black_box(&q))[(0, 0)])
        });
        // ABA, the simulator's path.
        c.bench_function(&format!("forward_dynamics/{label}"), |b| {
            b.iter(|| d.forward(black_box(&q), &qd, &tau, &mut qdd))
        });
        c.bench_function(&format!("forward_crba/{label}"), |b| {
            b.iter(|| d.forward_crba(black_box(&q), &qd, &tau, &mut qdd))
        });
    }
    let m = Model::new(&mrr_assembly::resolve(&cat, "puma").unwrap()).unwrap();
    let joints = flex_joints(&m, &cat).unwrap();
    let mut s = Simulator::new(
        &m,
        Some(&Payload::point(13.6)),
        joints,
        SimConfig::default(),
    );
    s.set_rest(&[0.0, 0.4, 0.3]);
    s.set_motor_torque(&[0.1, 0.5, 0.2]);
    // One step of 100 us at the default 10 kHz: real-time factor = 100 us / figure.
    c.bench_function("flex_sim_step/3dof_10khz", |b| b.iter(|| s.step()));
}

criterion_group!(benches, dynamics);
criterion_main!(benches);
