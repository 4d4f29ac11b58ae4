//! `[simulation] control_period`: the evaders' law evaluated at a fixed
//! rate with its command held in between (a flight computer at 20 Hz),
//! against the law at every RK4 stage (the reference), on the same
//! encounters. Asserted on 300 default encounters each with ideal and
//! onboard sensing, `cts` and `cts-coop`: no hit and no violation either
//! way, the same alert in at least 95 % of them (measured: 295–300), the
//! mean deflection within a quarter of the reference's (measured: 5 % to
//! 19 % more: the held command acts up to one period late, and the robust
//! law counts the period in its delay, so it acts earlier and a little
//! harder).

mod common;
use evade_campaign::{generate, Flyer, Method, SensorModel};

fn compare(sensor: SensorModel, n: u64) {
    let mut reference = common::small(n);
    reference.seed = 11;
    reference.sensor.model = sensor;
    reference.validate().unwrap();
    let mut held = reference.clone();
    held.simulation.control_period = 0.05;
    held.validate().unwrap();
    let (a, b) = (Flyer::new(&reference), Flyer::new(&held));
    for method in [Method::Cts, Method::CtsCoop] {
        let (mut same_alert, mut deflection) = (0u64, [0.0f64; 2]);
        for i in 0..n {
            let e = generate(&reference, i);
            let (x, y) = (a.fly(&e, method), b.fly(&e, method));
            let at = format!("{sensor:?} {method:?} encounter {i}: {x:?} / {y:?}");
            assert!(!x.hit && !x.violation && !y.hit && !y.violation, "{at}");
            same_alert += u64::from(x.alert == y.alert);
            deflection[0] += x.deflection_deg;
            deflection[1] += y.deflection_deg;
        }
        let (d0, d1) = (deflection[0] / n as f64, deflection[1] / n as f64);
        eprintln!(
            "{sensor:?} {method:?}: the same alert in {same_alert} of {n}; mean deflection {d0:.3}° at every stage, {d1:.3}° at 20 Hz"
        );
        assert!(
            100 * same_alert >= 95 * n,
            "{sensor:?} {method:?}: {same_alert} of {n}"
        );
        assert!(
            (d1 - d0).abs() <= 0.25 * d0,
            "{sensor:?} {method:?}: {d0} / {d1}"
        );
    }
}

#[test]
fn a_law_held_at_20_hz_keeps_the_outcomes_ideal() {
    compare(SensorModel::Ideal, 300);
}

#[test]
fn a_law_held_at_20_hz_keeps_the_outcomes_onboard() {
    compare(SensorModel::Onboard, 300);
}
