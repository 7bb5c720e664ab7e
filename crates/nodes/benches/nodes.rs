//! Criterion bench of the closed loop over the simulated bus.

use criterion::{Criterion, criterion_group, criterion_main};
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

criterion_group!(benches, rig);
criterion_main!(benches);
