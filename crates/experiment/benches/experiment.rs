//! Criterion benches of `mrr experiment thesis`: one section 5.2 scenario
//! run, and the whole experiment (tuning, 4 scenarios x 2 controllers x 10
//! trials, the 5-rate sweep, section 5.1). Figures: docs/benchmarks.md.

use criterion::{Criterion, criterion_group, criterion_main};
use mrr_experiment::{
    Kind, Run, THESIS_LOAD_KG, ThesisConfig, bounds_for, initial, simulate, thesis,
};
use std::time::Duration;

fn experiment(c: &mut Criterion) {
    let cat = mrr_catalog::embedded().unwrap();
    let run = Run::esi("esi-config1", THESIS_LOAD_KG, 1000.0, 1);
    let model =
        mrr_kinematics::Model::new(&mrr_assembly::resolve(&cat, &run.assembly).unwrap()).unwrap();
    let b = bounds_for(&cat, &model, &run.trajectory, 3, THESIS_LOAD_KG).unwrap();
    let law = initial(Kind::Robust, &b, &run);
    let mut g = c.benchmark_group("experiment");
    g.sample_size(10).measurement_time(Duration::from_secs(10));
    g.bench_function("esi_config1_loaded_robust_1khz_10s", |bch| {
        bch.iter(|| simulate(&cat, &run, &law, &b).unwrap().mse_deg2[0])
    });
    g.measurement_time(Duration::from_secs(200));
    g.bench_function("thesis_full", |bch| {
        bch.iter(|| {
            thesis(&cat, &ThesisConfig::default())
                .unwrap()
                .scenarios
                .len()
        })
    });
    g.finish();
}

criterion_group!(benches, experiment);
criterion_main!(benches);
