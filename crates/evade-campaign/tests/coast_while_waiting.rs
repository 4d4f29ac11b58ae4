//! `[simulation] coast_while_waiting`: the engine coasts the straight lines
//! while the robust law waits for its time-based activation, instead of
//! evaluating it at every stage. Against the fixed-step flight of the same
//! encounters, onboard and ideal sensing, `cts` and `cts-coop`: every
//! encounter's violation, hit and alert are the same; the separation agrees
//! to rounding (1e-6 m) on all but the encounters whose start moved by the
//! coarser evaluation, at most 3 % of them. (What it is for, speed, is
//! measured with whole campaigns, not here.)

mod common;
use evade_campaign::{generate, Flyer, Method, SensorModel};

fn compare(sensor: SensorModel, n: u64) {
    let mut fixed = common::small(n);
    fixed.seed = 3;
    fixed.sensor.model = sensor;
    fixed.validate().unwrap();
    let mut coasting = fixed.clone();
    coasting.simulation.coast_while_waiting = true;
    let (a, b) = (Flyer::new(&fixed), Flyer::new(&coasting));
    for method in [Method::Cts, Method::CtsCoop] {
        let mut moved = 0;
        let mut largest: f64 = 0.0;
        for i in 0..n {
            let e = generate(&fixed, i);
            let (x, y) = (a.fly(&e, method), b.fly(&e, method));
            assert_eq!(
                (x.violation, x.hit, x.alert),
                (y.violation, y.hit, y.alert),
                "{method:?} encounter {i}: {x:?} / {y:?}"
            );
            let d = (x.min_separation - y.min_separation).abs();
            if d > 1e-6 {
                moved += 1;
                largest = largest.max(d);
            }
        }
        eprintln!("{sensor:?} {method:?}: {moved} of {n} moved, by at most {largest:.3} m");
        assert!(
            3 * n >= 100 * moved,
            "{sensor:?} {method:?}: {moved} of {n}"
        );
    }
}

#[test]
fn coasting_while_the_law_waits_keeps_every_outcome_onboard() {
    compare(SensorModel::Onboard, 300);
}

#[test]
fn coasting_while_the_law_waits_keeps_every_outcome_ideal() {
    compare(SensorModel::Ideal, 300);
}
