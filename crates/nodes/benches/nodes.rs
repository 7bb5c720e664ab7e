//! Criterion benches of the closed loop: over the simulated bus with the
//! plant, and the CAN nodes alone, wired frame to frame.

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use mrr_canopen::CanFrame;
use mrr_control::Sinusoid;
use mrr_nodes::{Controller, DemoConfig, DriveNode};
use std::time::Duration;

fn rig(c: &mut Criterion) {
    let cat = mrr_catalog::embedded().unwrap();
    let cfg = mrr_nodes::DemoConfig {
        duration: 0.5,
        ..mrr_nodes::DemoConfig::new("puma")
    };
    let mut g = c.benchmark_group("demo");
    g.sample_size(10).measurement_time(Duration::from_secs(5));
    g.bench_function("puma_1khz_half_second", |b| {
        b.iter(|| mrr_nodes::demo(&cat, &cfg).unwrap().cycles)
    });
    g.finish();
}

/// One 100 us step without a bus: the controller ticks, its frames reach
/// every drive, the drives' replies reach the controller.
fn step(
    t: f64,
    ctl: &mut Controller,
    drives: &mut [DriveNode],
    traj: &[Sinusoid],
    (a, b): (&mut Vec<CanFrame>, &mut Vec<CanFrame>),
) {
    a.clear();
    ctl.tick(t, traj, a);
    for d in drives.iter_mut() {
        d.tick(t, a);
    }
    b.clear();
    for f in a.iter() {
        for (i, d) in drives.iter_mut().enumerate() {
            d.receive(f, t, (0.1 * i as f64, 0.001 * i as f64), b);
        }
        ctl.receive(f, t);
    }
    for f in b.iter() {
        ctl.receive(f, t);
    }
}

/// The controller's tick and receive with three drives in operation: 1000
/// steps of 100 us, 100 SYNC cycles at 1 kHz, no plant.
fn wire(c: &mut Criterion) {
    let cat = mrr_catalog::embedded().unwrap();
    let model = mrr_kinematics::Model::new(&mrr_assembly::resolve(&cat, "puma").unwrap()).unwrap();
    let joints = mrr_dynamics::flex_joints(&model, &cat).unwrap();
    let cfg = DemoConfig::new("puma");
    let mut ctl = Controller::new(&cfg.controller(&joints));
    let mut drives: Vec<DriveNode> = (1..=3)
        .map(|n| DriveNode::new(n, 1.0, 1 << 20).with_missed_limit(3))
        .collect();
    let traj = [Sinusoid {
        amplitude: 0.1,
        period: 1.0,
        offset: 0.0,
    }; 3];
    let (mut a, mut b) = (Vec::with_capacity(64), Vec::with_capacity(64));
    let mut t0 = 0.0;
    while !ctl.running() && t0 < 1.0 {
        step(t0, &mut ctl, &mut drives, &traj, (&mut a, &mut b));
        t0 += 1e-4;
    }
    assert!(ctl.running());
    let mut g = c.benchmark_group("nodes");
    g.sample_size(20).measurement_time(Duration::from_secs(5));
    g.bench_function("wire_puma_100_cycles", |bench| {
        bench.iter_batched(
            || (ctl.clone(), drives.clone()),
            |(mut ctl, mut drives)| {
                let mut t = t0;
                for _ in 0..1000 {
                    step(t, &mut ctl, &mut drives, &traj, (&mut a, &mut b));
                    t += 1e-4;
                }
                ctl.cycles()
            },
            BatchSize::SmallInput,
        )
    });
    g.finish();
}

criterion_group!(benches, rig, wire);
criterion_main!(benches);
