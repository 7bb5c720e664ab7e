//! Criterion benches of the controllers. Figures: docs/benchmarks.md.

use criterion::{Criterion, criterion_group, criterion_main};
use mrr_control::{
    Config, JointState, Observer, Pid, PidGains, Robust, RobustParams, Sinusoid, Trajectory,
    joint_bounds,
};
use std::hint::black_box;

fn control(c: &mut Criterion) {
    let cat = mrr_catalog::embedded().unwrap();
    let model =
        mrr_kinematics::Model::new(&mrr_assembly::resolve(&cat, "esi-config1").unwrap()).unwrap();
    let b = joint_bounds(
        &model,
        &cat,
        &Config {
            work: 2_000_000,
            ..Config::for_sinusoid(4, 1.5, 10.0)
        },
    )
    .unwrap();
    let params = RobustParams::table_5_7();
    let laws: Vec<Robust> = (0..3).map(|i| Robust::new(&b[i], params[i])).collect();
    let tr = Sinusoid {
        amplitude: 1.5,
        period: 10.0,
        offset: 0.0,
    };
    let states = [
        JointState {
            q: 0.1,
            qd: 0.2,
            theta: 16.0,
            theta_d: 30.0,
        },
        JointState {
            q: -0.3,
            qd: 0.1,
            theta: -48.0,
            theta_d: 15.0,
        },
        JointState {
            q: 0.5,
            qd: -0.4,
            theta: 50.0,
            theta_d: -40.0,
        },
    ];
    let mut observers = [Observer::new(60.0, 0.02); 3];
    c.bench_function("robust_step/3_joints_with_observer", |bch| {
        bch.iter(|| {
            let d = tr.sample(black_box(1.234));
            let mut out = [0.0; 3];
            for i in 0..3 {
                let mut s = states[i];
                s.qd = d[1] - observers[i].update(d[0] - s.q);
                out[i] = laws[i].step(&d, &s);
            }
            out
        });
    });
    let g = PidGains {
        kp: 2000.0,
        ki: 500.0,
        kd: 200.0,
        tf: 0.05,
    };
    let mut pids = [Pid::new(g, 160.0, 2.5, 0.02); 3];
    c.bench_function("pid_step/3_joints", |bch| {
        bch.iter(|| {
            let d = tr.sample(black_box(1.234));
            let mut out = [0.0; 3];
            for i in 0..3 {
                out[i] = pids[i].step(d[0], states[i].q);
            }
            out
        });
    });
}

/// The proven bounds of a whole arm with the default search (every joint's
/// inertia range, gravity and coupling, both payload ends).
fn bounds(c: &mut Criterion) {
    let cat = mrr_catalog::embedded().unwrap();
    let mut group = c.benchmark_group("joint_bounds");
    group.sample_size(10);
    for id in ["puma", "esi-config1"] {
        let model = mrr_kinematics::Model::new(&mrr_assembly::resolve(&cat, id).unwrap()).unwrap();
        let cfg = Config::for_sinusoid(model.dof(), 90f64.to_radians(), 10.0);
        group.bench_function(id, |bch| {
            bch.iter(|| black_box(joint_bounds(&model, &cat, &cfg).unwrap()))
        });
    }
    group.finish();
}

criterion_group!(benches, control, bounds);
criterion_main!(benches);
