//! Speed of the onboard tracker (the sensor's work at every measurement):
//! one update of a settled track with a range/bearing/elevation
//! measurement, and the uncertainty a controller asks for between
//! measurements. Run with `cargo bench -p evade-sim --bench tracker`.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use evade_core::DVec3;
use evade_sim::tracker::{spherical, Measurement, Tracker, TrackerConfig};

fn measurement(t: f64) -> Measurement {
    // An intruder 120 m ahead closing at 15 m/s, slightly above.
    let s = DVec3::new(20.0 - 3.0 * t, 120.0 - 15.0 * t, 5.0);
    let (range, bearing, elevation) = spherical(s);
    Measurement {
        t,
        range,
        bearing,
        elevation,
        own_position: DVec3::new(0.0, 8.0 * t, 0.0),
        own_velocity: DVec3::new(0.0, 8.0, 0.0),
    }
}

fn bench(c: &mut Criterion) {
    let config = TrackerConfig {
        range_std: 0.5,
        bearing_std: 1f64.to_radians(),
        elevation_std: 1f64.to_radians(),
        process_noise: 1.0,
        initial_velocity_std: 10.0,
    };
    let mut settled = Tracker::new(config);
    for k in 0..40 {
        settled.update(&measurement(0.05 * k as f64));
    }
    let next = measurement(2.0);
    c.bench_function("tracker_update", |b| {
        b.iter(|| {
            let mut t = black_box(&settled).clone();
            t.update(black_box(&next))
        })
    });
    c.bench_function("tracker_uncertainty", |b| {
        b.iter(|| black_box(&settled).uncertainty(black_box(2.02)))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
