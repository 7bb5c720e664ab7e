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

criterion_group!(benches, kinematics);
criterion_main!(benches);
