//! Criterion benches of screening. Figures and targets: docs/benchmarks.md.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use mrr_assembly::Enumeration;
use mrr_catalog::Catalog;
use mrr_screening::{COARSE_SAMPLES, Config, Stage, classify, screen_assembly, screen_range};
use rayon::prelude::*;
use std::time::Duration;

/// 2048 samples with collision and the `back-seat` task points.
fn full(cat: &Catalog) -> Config {
    let pts: Vec<_> = cat.tasks["back-seat"]
        .points
        .iter()
        .map(|p| (p.name.clone(), p.position))
        .collect();
    Config {
        samples: 2048,
        task_points: pts,
        ..Config::default()
    }
}

/// 512 samples without collision or task.
fn light() -> Config {
    Config {
        samples: 512,
        collision: false,
        ..Config::default()
    }
}

/// The sum of the task ranks of the assemblies `indices` of `e`, screened
/// in parallel.
fn screen_all(e: &Enumeration<'_>, indices: &[u64], cfg: &Config) -> usize {
    indices
        .par_iter()
        .map(|&i| {
            let asm = e.get(i).unwrap();
            screen_assembly(&asm, i, cfg).unwrap().task_rank
        })
        .sum::<usize>()
}

/// The assemblies `indices` of `e` that the coarse stage finds structurally
/// singular under `cfg`, in order (found in parallel).
fn coarse_rejections(e: &Enumeration<'_>, indices: &[u64], cfg: &Config) -> Vec<u64> {
    let cfg = Config {
        coarse: COARSE_SAMPLES,
        ..cfg.clone()
    };
    indices
        .par_iter()
        .copied()
        .filter(|&i| {
            let asm = e.get(i).unwrap();
            screen_assembly(&asm, i, &cfg).unwrap().stage == Stage::Coarse
        })
        .collect()
}

fn thesis(c: &mut Criterion) {
    let cat = mrr_catalog::embedded().unwrap();
    let thesis = Enumeration::new(&cat, "thesis").unwrap();
    let full = full(&cat);
    let mut g = c.benchmark_group("screen");
    g.sample_size(10).measurement_time(Duration::from_secs(8));
    g.throughput(Throughput::Elements(64));
    g.bench_function("thesis_64_assemblies_2048_samples_collision_task", |b| {
        b.iter(|| {
            let mut r = screen_range(&thesis, 0..64, &full, &|| {}).unwrap();
            classify(&mut r).len()
        });
    });
    // The same with the coarse stage, as `mrr screen` runs it.
    let full_coarse = Config {
        coarse: COARSE_SAMPLES,
        ..full.clone()
    };
    g.bench_function(
        "thesis_64_assemblies_2048_samples_collision_task_coarse",
        |b| {
            b.iter(|| {
                let mut r = screen_range(&thesis, 0..64, &full_coarse, &|| {}).unwrap();
                classify(&mut r).len()
            });
        },
    );
    g.finish();
}

fn wrist(c: &mut Criterion) {
    let cat = mrr_catalog::embedded().unwrap();
    let coarse = Config {
        coarse: COARSE_SAMPLES,
        ..full(&cat)
    };
    let light = light();
    let mut g = c.benchmark_group("screen");
    g.sample_size(10).measurement_time(Duration::from_secs(8));
    // The 6-module layout has 4096 assemblies; a 256-assembly slice of it
    // gives the throughput without a minute per iteration.
    let wrist = Enumeration::new(&cat, "thesis-wrist").unwrap();
    g.throughput(Throughput::Elements(256));
    g.bench_function(
        "thesis_wrist_256_assemblies_512_samples_no_collision",
        |b| {
            b.iter(|| screen_range(&wrist, 0..256, &light, &|| {}).unwrap().len());
        },
    );
    // The coarse stage: what a structurally singular assembly costs (its
    // model, 16 random Jacobians and the coarse record), over every such
    // assembly of thesis-wrist, on both cores as `screen` runs it.
    let all: Vec<u64> = (0..wrist.len()).collect();
    let singular = coarse_rejections(&wrist, &all, &light);
    g.throughput(Throughput::Elements(singular.len() as u64));
    g.bench_function("thesis_wrist_coarse_rejections", |b| {
        b.iter(|| screen_all(&wrist, &singular, &coarse));
    });
    // The whole layout with collision and task, with the coarse stage.
    g.throughput(Throughput::Elements(wrist.len()));
    g.sample_size(10).measurement_time(Duration::from_secs(20));
    g.bench_function("thesis_wrist_4096_512_samples_collision_task_coarse", |b| {
        let cfg = Config {
            samples: 512,
            ..coarse.clone()
        };
        b.iter(|| {
            screen_range(&wrist, 0..wrist.len(), &cfg, &|| {})
                .unwrap()
                .len()
        });
    });
    g.finish();
}

fn arm6(c: &mut Criterion) {
    let cat = mrr_catalog::embedded().unwrap();
    let full = full(&cat);
    let coarse = Config {
        coarse: COARSE_SAMPLES,
        ..full.clone()
    };
    let mut g = c.benchmark_group("screen");
    // The 6-joint sequence layout `arm6` (86,016 assemblies in 21 module
    // sequences): every 67th assembly, 1,284 spread over every sequence
    // and, 67 being prime to 4, over every joint's port choices.
    let arm6 = Enumeration::new(&cat, "arm6").unwrap();
    let spread: Vec<u64> = (0..arm6.len()).step_by(67).collect();
    let arm6_singular = coarse_rejections(&arm6, &spread, &light());
    g.sample_size(10).measurement_time(Duration::from_secs(8));
    g.throughput(Throughput::Elements(arm6_singular.len() as u64));
    g.bench_function("arm6_coarse_rejections", |b| {
        b.iter(|| screen_all(&arm6, &arm6_singular, &coarse));
    });
    let arm6_cfg = |coarse: usize| Config {
        samples: 512,
        coarse,
        ..full.clone()
    };
    g.throughput(Throughput::Elements(spread.len() as u64));
    g.bench_function("arm6_every_67th_512_samples_collision_task_coarse", |b| {
        let cfg = arm6_cfg(COARSE_SAMPLES);
        b.iter(|| screen_all(&arm6, &spread, &cfg));
    });
    g.measurement_time(Duration::from_secs(60));
    g.bench_function("arm6_every_67th_512_samples_collision_task", |b| {
        let cfg = arm6_cfg(0);
        b.iter(|| screen_all(&arm6, &spread, &cfg));
    });
    g.finish();
}

criterion_group!(benches, thesis, wrist, arm6);
criterion_main!(benches);
