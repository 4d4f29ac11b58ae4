//! Step time against N (random dense airspace of constant density,
//! N = 10³, 10⁴, 10⁵) for the collision-threat law and ORCA, and the step of
//! RVO2-3D's Sphere (812 agents) in its crowded middle.
//!
//! `cargo bench -p evade-swarm --bench step` (`RAYON_NUM_THREADS=1` for one
//! core; `-- sphere` for the Sphere alone).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use evade_swarm::{random, sphere, CtsParams, Method, OrcaParams, Swarm};
use std::time::{Duration, Instant};

fn step(c: &mut Criterion) {
    let mut group = c.benchmark_group("step");
    for &n in &[1_000usize, 10_000, 100_000] {
        let big = n >= 100_000;
        group.sample_size(10);
        group.warm_up_time(Duration::from_millis(if big { 200 } else { 500 }));
        group.measurement_time(Duration::from_secs(if big { 3 } else { 2 }));
        let scene = random(n, 1);
        for method in [
            Method::Cts(CtsParams::default()),
            Method::Orca(OrcaParams::default()),
        ] {
            // Get the agents moving (they start at rest) before measuring.
            // A swarm that arrives (the small scene does within the
            // measurement) is replaced outside the timing: a finished
            // swarm only observes its last state.
            let fresh = || {
                let mut swarm = Swarm::new(&scene, method);
                for _ in 0..8 {
                    swarm.advance();
                }
                swarm
            };
            let mut swarm = fresh();
            group.bench_with_input(BenchmarkId::new(method.name(), n), &n, |b, _| {
                b.iter_custom(|iters| timed(iters, &mut swarm, &fresh, 400))
            });
        }
    }
    group.finish();
}

fn sphere_812(c: &mut Criterion) {
    let mut group = c.benchmark_group("sphere");
    group.sample_size(20);
    group.warm_up_time(Duration::from_millis(500));
    group.measurement_time(Duration::from_secs(2));
    for method in [
        Method::Cts(CtsParams::default()),
        Method::Orca(OrcaParams::default()),
    ] {
        // 100 s in: the crowd is converging on the centre. A swarm that
        // comes to the end of the run is replaced (outside the timing).
        let fresh = || {
            let mut swarm = Swarm::new(&sphere(), method);
            for _ in 0..800 {
                swarm.advance();
            }
            swarm
        };
        let mut swarm = fresh();
        group.bench_function(method.name(), |b| {
            b.iter_custom(|iters| timed(iters, &mut swarm, &fresh, 1600))
        });
    }
    group.finish();
}

/// The time of `iters` steps of `swarm`, replaced by `fresh()` (outside
/// the timing) once it has arrived or taken `max_steps`.
fn timed(iters: u64, swarm: &mut Swarm, fresh: &dyn Fn() -> Swarm, max_steps: u64) -> Duration {
    let mut total = Duration::ZERO;
    for _ in 0..iters {
        if swarm.is_done() || swarm.steps() > max_steps {
            *swarm = fresh();
        }
        let t = Instant::now();
        swarm.advance();
        total += t.elapsed();
    }
    total
}

criterion_group!(benches, step, sphere_812);
criterion_main!(benches);
