//! Criterion benches of mrr's part of the Timor comparison
//! (scripts/timor-anchors.py, docs/benchmarks.md): one Science2019
//! assembly enumerated, its chain joined, its model built and its tool
//! pose computed at 10 poses. The database is `MRR_TIMOR_DB` (a
//! modules.json, e.g. Timor's IMPROV) or, without it, the hand-written
//! fixture of tests/fixtures/timor.

use criterion::{Criterion, criterion_group, criterion_main};
use mrr_assembly::{Science2019, SpaceSettings, TimorChain};
use mrr_catalog::timor;
use mrr_kinematics::{Model, sample_within, space_fk};
use std::hint::black_box;
use std::path::PathBuf;

fn timor_space(c: &mut Criterion) {
    let (file, settings, chain) = match std::env::var_os("MRR_TIMOR_DB") {
        Some(f) => (
            PathBuf::from(f),
            SpaceSettings {
                min_dof: 6,
                max_dof: 6,
                max_links_between: 1,
                ..SpaceSettings::default()
            },
            "modules:1,21,4,22,5,23,12",
        ),
        None => (
            PathBuf::from(env!("CARGO_MANIFEST_DIR"))
                .join("../../tests/fixtures/timor/good/modules.json"),
            SpaceSettings {
                min_dof: 1,
                max_dof: 6,
                max_links_between: 1,
                ..SpaceSettings::default()
            },
            "modules:base,R,L,R,L,R,L,R,L,R,L,R,E",
        ),
    };
    let db = timor::load(&file).unwrap();
    let space = Science2019::new(&db, settings).unwrap();
    let n = space.count() as u64;
    c.bench_function("timor/enumerate_only", |b| {
        b.iter(|| {
            let mut cursor = space.cursor();
            let mut k = 0usize;
            while let Some(m) = cursor.next() {
                k += m.len();
            }
            black_box(k)
        })
    });
    let mut g = c.benchmark_group("timor");
    g.throughput(criterion::Throughput::Elements(n));
    g.sample_size(10);
    g.bench_function("space_enumerate_build_fk10", |b| {
        b.iter(|| space_fk(black_box(&space), 10))
    });
    g.finish();
    let ch = TimorChain::parse(&db, chain).unwrap();
    c.bench_function("timor/chain_join", |b| {
        b.iter(|| TimorChain::from_serial(&db, black_box(&ch.modules)).unwrap())
    });
    c.bench_function("timor/model_build", |b| {
        b.iter(|| Model::from_timor(black_box(&ch)).unwrap())
    });
    let m = Model::from_timor(&ch).unwrap();
    let limits: Vec<(f64, f64)> = m.limits().collect();
    let mut q = vec![0.0; m.dof()];
    c.bench_function("timor/fk10", |b| {
        b.iter(|| {
            let mut s = 0.0;
            for k in 0..10 {
                sample_within(k, &limits, &mut q);
                s += black_box(&m).tool_pose(&q).pos.x;
            }
            s
        })
    });
}

criterion_group!(benches, timor_space);
criterion_main!(benches);
