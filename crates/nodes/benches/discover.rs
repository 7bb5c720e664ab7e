//! Criterion bench of plug and play on the simulated bus: discovering the
//! six unconfigured drives of puma6 (fastscan, numbering, SDO reads of
//! identity and mates, renumbering in chain order, the assembly's name).
//! Criterion measures the computer's time; the bus's virtual time of one
//! discovery (the time it would take on a 1 Mbit/s bus with these
//! timeouts) is printed once per timeout.

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use mrr_nodes::discover::{DiscoverConfig, discover, unconfigured_drives};
use mrr_nodes::drive_bus::DriveBus;
use std::time::Duration;

fn discover6(c: &mut Criterion) {
    let cat = mrr_catalog::embedded().unwrap();
    let drives = unconfigured_drives(&cat, "puma6", &[1, 2, 3, 4, 5, 6]).unwrap();
    let mut g = c.benchmark_group("discover");
    g.sample_size(10).measurement_time(Duration::from_secs(5));
    for ms in [20u64, 5] {
        let cfg = DiscoverConfig {
            base_id: 1,
            timeout: Duration::from_millis(ms),
        };
        let mut bus = DriveBus::new(drives.clone(), 1e6, 1);
        let d = discover(&mut bus, &cat, &cfg).unwrap();
        eprintln!(
            "discover puma6, {ms} ms timeout: {} in {:.3} s of bus time",
            d.assembly,
            bus.now()
        );
        g.bench_function(format!("puma6_six_nodes_timeout_{ms}ms"), |b| {
            b.iter_batched(
                || DriveBus::new(drives.clone(), 1e6, 1),
                |mut bus| discover(&mut bus, &cat, &cfg).unwrap().nodes.len(),
                BatchSize::SmallInput,
            )
        });
    }
    g.finish();
}

criterion_group!(benches, discover6);
criterion_main!(benches);
