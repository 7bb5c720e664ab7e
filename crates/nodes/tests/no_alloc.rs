//! The CAN nodes allocate nothing in operation: a controller node and three
//! drives, wired frame to frame, once booted run their SYNC cycles under an
//! allocator that refuses to allocate.

#![cfg(debug_assertions)] // assert_no_alloc checks only in debug builds.

use assert_no_alloc::{AllocDisabler, assert_no_alloc};
use mrr_canopen::CanFrame;
use mrr_control::Sinusoid;
use mrr_nodes::{Controller, DemoConfig, DriveNode};

#[global_allocator]
static ALLOCATOR: AllocDisabler = AllocDisabler;

/// One 100 us step: the controller ticks, its frames reach every drive,
/// the drives' replies reach the controller (no bus timing: a direct wire).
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

#[test]
fn controller_and_drives_do_not_allocate_in_operation() {
    let cat = mrr_catalog::embedded().unwrap();
    let model = mrr_kinematics::Model::new(&mrr_assembly::resolve(&cat, "puma").unwrap()).unwrap();
    let joints = mrr_dynamics::flex_joints(&model, &cat).unwrap();
    for robust in [false, true] {
        let mut cfg = DemoConfig::new("puma");
        if robust {
            cfg.robust = Some(mrr_nodes::robust_for(&cat, &cfg).unwrap());
        }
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
        let mut t = 0.0;
        while !ctl.running() && t < 1.0 {
            step(t, &mut ctl, &mut drives, &traj, (&mut a, &mut b));
            t += 1e-4;
        }
        assert!(ctl.running(), "booted (robust: {robust})");
        let cycles = ctl.cycles();
        assert_no_alloc(|| {
            for _ in 0..2000 {
                step(t, &mut ctl, &mut drives, &traj, (&mut a, &mut b));
                t += 1e-4;
            }
        });
        assert!(
            ctl.cycles() >= cycles + 190,
            "{} cycles",
            ctl.cycles() - cycles
        );
        assert!(ctl.reaction().is_none(), "{:?}", ctl.reaction());
    }
}
