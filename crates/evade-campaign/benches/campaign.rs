//! Encounters per second per core for each method (one thread), on the
//! built-in default campaign's encounters: dt = 0.01 s, 45–55 s encounters
//! (25–35 s to the closest point plus 20 s after it); and the robust law
//! with ideal sensing, the settings of the campaign speed aim: the
//! default simulation (coasting and adaptive steps, `cts_ideal`), and with
//! `coast_while_waiting` coasting and adaptive steps beside coasting at
//! the fixed step (`adaptive = false`), the fixed-step flight (`coast =
//! false`, `adaptive = false`) and the law held at 20 Hz
//! (`control_period = 0.05`) in the same run.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use evade_campaign::{generate, Campaign, Encounter, Flyer, Method, SensorModel};
use std::hint::black_box;

const BATCH: u64 = 256;

fn encounters(c: &Campaign) -> Vec<Encounter> {
    (0..BATCH).map(|i| generate(c, i)).collect()
}

fn bench(cr: &mut Criterion) {
    let c = Campaign::default();
    let flyer = Flyer::new(&c);
    let encs = encounters(&c);
    let mut g = cr.benchmark_group("encounters");
    g.throughput(Throughput::Elements(BATCH));
    g.sample_size(10);
    for m in [Method::Cts, Method::None, Method::CtsCoop] {
        g.bench_function(m.name(), |b| {
            b.iter(|| {
                for e in &encs {
                    black_box(flyer.fly(black_box(e), m));
                }
            })
        });
    }
    let mut default_ideal = c.clone();
    default_ideal.sensor.model = SensorModel::Ideal;
    let mut ideal = default_ideal.clone();
    ideal.simulation.coast_while_waiting = true;
    let mut every_dt = ideal.clone();
    every_dt.simulation.adaptive = false;
    let mut fixed = every_dt.clone();
    fixed.simulation.coast_while_waiting = false;
    fixed.simulation.coast = false;
    let mut held = ideal.clone();
    held.simulation.control_period = 0.05;
    for (name, campaign) in [
        ("cts_ideal", default_ideal),
        ("cts_ideal_coasting", ideal),
        ("cts_ideal_coasting_every_dt", every_dt),
        ("cts_ideal_fixed_step", fixed),
        ("cts_ideal_coasting_20hz", held),
    ] {
        let flyer = Flyer::new(&campaign);
        g.bench_function(name, |b| {
            b.iter(|| {
                for e in &encs {
                    black_box(flyer.fly(black_box(e), Method::Cts));
                }
            })
        });
    }
    g.bench_function("generate", |b| {
        b.iter(|| {
            for i in 0..BATCH {
                black_box(generate(&c, black_box(i)));
            }
        })
    });
    g.finish();
}

/// The bootstrap of the safety table's risk ratios (1,000 replicates) over
/// 20,000 encounters with two methods, events as rare as the default
/// campaign's hits (a reference event in 1 encounter of 30, a method's in 1
/// of 200 and 1 of 1,000), and as its violations (the reference's in 43 % of
/// the encounters, the reference among the methods).
fn bootstrap(cr: &mut Criterion) {
    let n = 20_000;
    let mut state = 3u64;
    let mut next = || {
        state = evade_sim::rng::mix64(state);
        state
    };
    let weights: Vec<f64> = (0..n).map(|_| 0.5 + (next() % 100) as f64 / 50.0).collect();
    let reference: Vec<bool> = (0..n).map(|_| next() % 30 == 0).collect();
    let events: Vec<Vec<bool>> = [200, 1000]
        .iter()
        .map(|&k| (0..n).map(|_| next() % k == 0).collect())
        .collect();
    // As a campaign's violations are: the reference (`none`) has the event
    // in 43 % of the encounters and is one of the methods.
    let frequent: Vec<bool> = (0..n).map(|_| next() % 100 < 43).collect();
    let mut with_reference = vec![frequent.clone()];
    with_reference.extend(events.iter().cloned());
    let mut g = cr.benchmark_group("bootstrap");
    g.sample_size(10);
    g.throughput(Throughput::Elements(n as u64));
    for (name, events, reference) in [
        ("risk_ratios_20000", &events, &reference),
        (
            "risk_ratios_20000_as_violations",
            &with_reference,
            &frequent,
        ),
    ] {
        g.bench_function(name, |b| {
            b.iter(|| {
                black_box(evade_campaign::stats::risk_ratios(
                    black_box(events),
                    reference,
                    &weights,
                    evade_campaign::report::BOOTSTRAP_REPLICATES,
                    7,
                ))
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench, bootstrap);
criterion_main!(benches);
