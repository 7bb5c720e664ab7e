//! mrr's side of `scripts/bench-anchors.sh`: the five kernels timed by the
//! protocol of pinocchio's timer (`scripts/pin/pin_bench.cpp`), so the two
//! processes can alternate seconds apart: each figure is the median of 15
//! batches of 200,000 calls, on the same joint values (q_i = 0.1 + 0.2 i,
//! qd_i = qdd_i = 0.3 - 0.1 i) and the same model (mrr's URDF, no payload).
//! The criterion benches (`cargo bench`) remain the targets' measure.
//!
//! It also times one step of the flexible-joint simulator at 10 kHz (RK4,
//! 100 us of plant time; the criterion bench `flex_sim_step`'s setup: the
//! 13.6 kg payload, at rest under small motor torques), which pinocchio
//! has no counterpart for.
//!
//! usage: pin_timer ASSEMBLY [KERNEL ...]   prints "fk|jacobian|rnea|crba|aba|sim_step NS"
//! lines, for the kernels named (all six by default).

use mrr_dynamics::{Payload, Rigid, SimConfig, Simulator, flex_joints};
use mrr_kinematics::Model;
use nalgebra::Matrix6xX;
use std::hint::black_box;
use std::time::Instant;

fn time_ns(mut f: impl FnMut()) -> f64 {
    const CALLS: u32 = 200_000;
    let mut v: Vec<f64> = (0..15)
        .map(|_| {
            let t = Instant::now();
            for _ in 0..CALLS {
                f();
            }
            t.elapsed().as_nanos() as f64 / f64::from(CALLS)
        })
        .collect();
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let Some(assembly) = args.get(1) else {
        eprintln!("usage: pin_timer ASSEMBLY [KERNEL ...]");
        std::process::exit(2);
    };
    const KERNELS: [&str; 6] = ["fk", "jacobian", "rnea", "crba", "aba", "sim_step"];
    let kernels = &args[2..];
    if let Some(k) = kernels.iter().find(|k| !KERNELS.contains(&k.as_str())) {
        eprintln!("unknown kernel {k}: one of {}", KERNELS.join(", "));
        std::process::exit(2);
    }
    let wanted = |k: &str| kernels.is_empty() || kernels.iter().any(|w| w == k);
    // Times and prints kernel `name` if it was asked for (generic, so the
    // timed call is not behind a vtable).
    fn report(wanted: bool, name: &str, f: impl FnMut()) {
        if wanted {
            println!("{name} {:.1}", time_ns(f));
        }
    }
    let cat = mrr_catalog::embedded().expect("the embedded catalog");
    let asm = match mrr_assembly::resolve(&cat, assembly) {
        Ok(a) => a,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    };
    let m = Model::new(&asm).expect("a model");
    let n = m.dof();
    let q: Vec<f64> = (0..n).map(|i| 0.1 + 0.2 * i as f64).collect();
    let qd: Vec<f64> = (0..n).map(|i| 0.3 - 0.1 * i as f64).collect();
    let mut d = Rigid::new(&m, None);
    let mut j = Matrix6xX::zeros(n);
    let mut out = vec![0.0; n];
    report(wanted("fk"), "fk", || {
        black_box(black_box(&m).tool_pose(black_box(&q)));
    });
    report(wanted("jacobian"), "jacobian", || {
        black_box(black_box(&m).jacobian(black_box(&q), &mut j));
    });
    report(wanted("rnea"), "rnea", || {
        d.rnea(black_box(&q), &qd, &qd, &mut out);
        black_box(&out);
    });
    report(wanted("crba"), "crba", || {
        black_box(d.mass_matrix(black_box(&q))[(0, 0)]);
    });
    report(wanted("aba"), "aba", || {
        d.forward(black_box(&q), &qd, &qd, &mut out);
        black_box(&out);
    });
    if wanted("sim_step") {
        let mut sim = Simulator::new(
            &m,
            Some(&Payload::point(Payload::THESIS_WRIST_KG)),
            flex_joints(&m, &cat).expect("flexible joints"),
            SimConfig::default(),
        );
        sim.set_rest(&q);
        sim.set_motor_torque(&vec![0.1; n]);
        report(true, "sim_step", || {
            sim.step();
            black_box(sim.q());
        });
    }
}
