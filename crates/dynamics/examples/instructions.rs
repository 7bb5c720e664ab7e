//! A loop of one kernel, for counting its instructions per call with
//! cachegrind (deterministic, unlike time on a shared machine):
//! `scripts/instructions.sh` runs it at 0 and at N calls and divides.
//!
//! usage: instructions KERNEL ASSEMBLY CALLS, KERNEL one of `crba`,
//! `forward` (ABA), `forward_crba`, `rnea`, `gravity` (the static torques),
//! `sim_step` (one 10 kHz RK4 step of the flexible plant).

use mrr_dynamics::{Payload, Rigid, SimConfig, Simulator, flex_joints};
use mrr_kinematics::Model;
use std::hint::black_box;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let [_, kernel, assembly, calls] = &args[..] else {
        eprintln!("usage: instructions KERNEL ASSEMBLY CALLS");
        std::process::exit(2);
    };
    let calls: usize = calls.parse().expect("CALLS is a count");
    let cat = mrr_catalog::embedded().expect("the embedded catalog");
    let m =
        Model::new(&mrr_assembly::resolve(&cat, assembly).expect("an assembly")).expect("a model");
    let n = m.dof();
    // The joint values of the criterion benches and of pinocchio's timer.
    let q: Vec<f64> = (0..n).map(|i| 0.1 + 0.2 * i as f64).collect();
    let qd: Vec<f64> = (0..n).map(|i| 0.3 - 0.1 * i as f64).collect();
    let payload = Payload::point(13.6);
    let mut d = Rigid::new(&m, Some(&payload));
    let mut sim = Simulator::new(
        &m,
        Some(&payload),
        flex_joints(&m, &cat).expect("flexible joints"),
        SimConfig::default(),
    );
    sim.set_rest(&q);
    sim.set_motor_torque(&vec![0.1; n]);
    let mut out = vec![0.0; n];
    let mut sink = 0.0;
    for _ in 0..calls {
        match kernel.as_str() {
            "crba" => sink += d.mass_matrix(black_box(&q))[(0, 0)],
            "forward" => {
                d.forward(black_box(&q), &qd, &qd, &mut out);
                sink += out[0];
            }
            "forward_crba" => {
                d.forward_crba(black_box(&q), &qd, &qd, &mut out);
                sink += out[0];
            }
            "gravity" => {
                d.gravity_torques(black_box(&q), &mut out);
                sink += out[0];
            }
            "rnea" => {
                d.rnea(black_box(&q), &qd, &qd, &mut out);
                sink += out[0];
            }
            "sim_step" => {
                sim.step();
                sink += sim.q()[0];
            }
            other => {
                eprintln!("unknown kernel {other}");
                std::process::exit(2);
            }
        }
    }
    println!("{sink}");
}
