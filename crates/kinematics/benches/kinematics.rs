//! Criterion benches of the kinematic hot paths and of model construction.
//! Figures and targets: docs/benchmarks.md.

use criterion::{Criterion, criterion_group, criterion_main};
use mrr_assembly::{Enumeration, resolve};
use mrr_kinematics::{DhTable, Model};
use nalgebra::Matrix6xX;
use std::hint::black_box;

fn kinematics(c: &mut Criterion) {
    let cat = mrr_catalog::embedded().unwrap();
    for (name, label) in [("puma", "3dof"), ("puma6", "6dof")] {
        let asm = resolve(&cat, name).unwrap();
        let m = Model::new(&asm).unwrap();
        let q: Vec<f64> = (0..m.dof()).map(|i| 0.1 + 0.2 * i as f64).collect();
        c.bench_function(&format!("tool_fk/{label}"), |b| {
            b.iter(|| black_box(&m).tool_pose(black_box(&q)))
        });
        let mut j = Matrix6xX::zeros(m.dof());
        c.bench_function(&format!("jacobian/{label}"), |b| {
            b.iter(|| black_box(&m).jacobian(black_box(&q), &mut j))
        });
        c.bench_function(&format!("model_from_assembly/{label}"), |b| {
            b.iter(|| Model::new(black_box(&asm)).unwrap())
        });
        c.bench_function(&format!("dh_extraction/{label}"), |b| {
            b.iter(|| DhTable::standard(black_box(&m)))
        });
    }
    // The floor under FK: the six sines and cosines any 6-joint FK takes,
    // by the C library's sin_cos and by the kernels' own.
    let angles: [f64; 6] = [0.1, 0.3, 0.5, 0.7, 0.9, 1.1];
    c.bench_function("sin_cos/6", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for x in black_box(&angles) {
                let (s, c) = x.sin_cos();
                acc += s * c;
            }
            acc
        })
    });
    c.bench_function("sin_cos/6_mrr", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for x in black_box(&angles) {
                let (s, c) = mrr_kinematics::sin_cos(*x);
                acc += s * c;
            }
            acc
        })
    });
    let e = Enumeration::new(&cat, "thesis").unwrap();
    c.bench_function("enumerate_64/assemblies", |b| {
        b.iter(|| {
            let mut n = 0;
            for a in e.iter() {
                n += black_box(a.unwrap()).len();
            }
            n
        })
    });
    c.bench_function("enumerate_64/assemblies_and_models", |b| {
        b.iter(|| {
            let mut n = 0;
            for a in e.iter() {
                n += Model::new(&a.unwrap()).unwrap().dof();
            }
            n
        })
    });
}

/// Per-pose IK by the solver built once per model: the three 6-joint
/// assemblies of docs/benchmarks.md, each over 64 seeded reachable poses
/// (the FK of Halton samples within the limits), all solutions, no
/// collision check.
fn ik(c: &mut Criterion) {
    use mrr_kinematics::{IkSolver, IkTarget, PoseIkOptions};
    let cat = mrr_catalog::embedded().unwrap();
    for (name, label) in [
        ("thesis-wrist:AA-RA-RA-RA-RR-AA", "spherical_wrist"),
        ("puma6", "puma6_search"),
        ("thesis-wrist:AA-RA-RR-RR-AA-RR", "two_intersecting_search"),
    ] {
        let m = Model::new(&resolve(&cat, name).unwrap()).unwrap();
        let limits: Vec<(f64, f64)> = m.limits().collect();
        let mut q = vec![0.0; 6];
        let targets: Vec<IkTarget> = (0..64)
            .map(|k| {
                mrr_kinematics::sample::joint_sample(900 + k, &limits, &mut q);
                IkTarget::Pose(m.tool_pose(&q))
            })
            .collect();
        let mut solver = IkSolver::new(&m, &PoseIkOptions::default(), 1e-9);
        let mut k = 0;
        c.bench_function(&format!("ik_pose/{label}"), |b| {
            b.iter(|| {
                k = (k + 1) % targets.len();
                solver
                    .solve(black_box(&targets[k]), &mut |_| true)
                    .solutions
            })
        });
    }
}

criterion_group!(benches, kinematics, ik);
criterion_main!(benches);
