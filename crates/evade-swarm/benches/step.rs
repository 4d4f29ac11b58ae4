//! Step time against N (random dense airspace of constant density) for the
//! collision-threat law and ORCA.
//!
//! `CARGO_TARGET_DIR=/work/target-swarm cargo bench -p evade-swarm --bench step`
//! (`RAYON_NUM_THREADS=1` for one core).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use evade_swarm::{random, CtsParams, Method, OrcaParams, Swarm};
use std::time::Duration;

fn step(c: &mut Criterion) {
    let mut group = c.benchmark_group("step");
    for &n in &[100usize, 812, 10_000, 100_000] {
        let big = n >= 100_000;
        group.sample_size(10);
        group.warm_up_time(Duration::from_millis(if big { 200 } else { 500 }));
        group.measurement_time(Duration::from_secs(if big { 3 } else { 2 }));
        let scene = random(n, 1);
        for method in [
            Method::Cts(CtsParams::default()),
            Method::Orca(OrcaParams::default()),
        ] {
            let mut swarm = Swarm::new(&scene, method);
            // Get the agents moving (they start at rest) before measuring.
            for _ in 0..8 {
                swarm.advance();
            }
            group.bench_with_input(BenchmarkId::new(method.name(), n), &n, |b, _| {
                b.iter(|| swarm.advance())
            });
        }
    }
    group.finish();
}

criterion_group!(benches, step);
criterion_main!(benches);
