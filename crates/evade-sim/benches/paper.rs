//! Speed of the simulator: each of the paper's eight cases at the defaults
//! (dt = 0.001, 30 s: 30,000 RK4 steps), and all eight together.
//! Run with `cargo bench -p evade-sim --bench paper`.

use criterion::{criterion_group, criterion_main, Criterion};
use evade_sim::{paper, simulate};

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("paper");
    g.sample_size(10);
    g.bench_function("case1_30000_steps", |b| {
        let s = paper::case(1).unwrap();
        b.iter(|| simulate(&s).unwrap())
    });
    g.bench_function("all_eight_cases", |b| {
        let all: Vec<_> = paper::cases().map(|(_, s)| s).collect();
        b.iter(|| all.iter().map(|s| simulate(s).unwrap().steps).sum::<u64>())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
