//! Batch assessment and commands of 100,000 pairs against the core's
//! per-pair `assess` over the same pairs (what `evade.assess` costs before
//! numpy conversion).

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use evade_core::{assess, Body, DVec3};
use evade_py::batch::{assess_batch, command_batch, law_from, Radii};

const N: usize = 100_000;

// `assess_batch` and `command_batch` are timed on one thread (beside the
// per-pair loop) and `assess_batch_all_cores` on every core.

/// Deterministic pairs around the paper's scale (R = 25): a mix of
/// threats, clear and diverging pairs.
fn pairs() -> (Vec<f64>, Vec<f64>) {
    let mut s: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut next = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let r: Vec<f64> = (0..3 * N).map(|_| 200.0 * next()).collect();
    let v: Vec<f64> = (0..3 * N).map(|_| 20.0 * next()).collect();
    (r, v)
}

fn bench(c: &mut Criterion) {
    let (r, v) = pairs();
    let law = law_from(1.0, 2.0, None, "relative", 0.1, "right", 100.0, 1e-6).unwrap();
    let mut g = c.benchmark_group("batch_100k");
    g.sample_size(20);
    g.bench_function("assess_batch", |b| {
        b.iter(|| {
            assess_batch(
                black_box(&r),
                black_box(&v),
                Radii::One(25.0),
                None,
                Some(1),
            )
            .unwrap()
        })
    });
    g.bench_function("assess_batch_all_cores", |b| {
        b.iter(|| assess_batch(black_box(&r), black_box(&v), Radii::One(25.0), None, None).unwrap())
    });
    g.bench_function("core_assess_per_pair", |b| {
        b.iter(|| {
            let mut sum = 0.0;
            for i in 0..N {
                let own = Body::new(
                    DVec3::new(r[3 * i], r[3 * i + 1], r[3 * i + 2]),
                    DVec3::new(v[3 * i], v[3 * i + 1], v[3 * i + 2]),
                    12.5,
                );
                let b = Body::new(DVec3::ZERO, DVec3::ZERO, 12.5);
                sum += assess(&own, &b, 0.0).screen.threat_state;
            }
            black_box(sum)
        })
    });
    g.bench_function("command_batch", |b| {
        b.iter(|| {
            command_batch(
                &law,
                black_box(&r),
                black_box(&v),
                None,
                Radii::One(25.0),
                None,
                Some(1),
            )
            .unwrap()
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
