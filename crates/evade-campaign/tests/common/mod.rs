//! Small campaigns for the tests.

use evade_campaign::{generate, Campaign, Flyer, Method, Outcome};

/// A campaign of `n` encounters in chunks of 16, every method.
#[allow(dead_code)]
pub fn small(n: u64) -> Campaign {
    Campaign {
        encounters: n,
        seed: 42,
        chunk: 16,
        ..Campaign::default()
    }
}

/// [`small`] with its seed, sensor, share of manoeuvring intruders and
/// control period (the campaigns the step-saving modes are compared on).
#[allow(dead_code)]
pub fn small_with(
    n: u64,
    seed: u64,
    sensor: evade_campaign::SensorModel,
    manoeuvre_probability: f64,
    control_period: f64,
) -> Campaign {
    let mut c = small(n);
    c.seed = seed;
    c.sensor.model = sensor;
    c.encounter.manoeuvre_probability = manoeuvre_probability;
    c.simulation.control_period = control_period;
    c
}

/// Flies the first `n` encounters of `reference` with `method` under both
/// campaigns, asserts that every hit, violation and alert is the same, and
/// gives `each` the encounter, its label, and the absolute differences of
/// the minimum separation, the deflection, the largest deflection and the
/// kinetic-energy change.
#[allow(dead_code)]
pub fn fly_both(
    reference: &Campaign,
    other: &Campaign,
    method: Method,
    n: u64,
    mut each: impl FnMut(&str, [f64; 4]),
) {
    let (a, b) = (Flyer::new(reference), Flyer::new(other));
    for i in 0..n {
        let e = generate(reference, i);
        let (x, y): (Outcome, Outcome) = (a.fly(&e, method), b.fly(&e, method));
        let at = format!("{method:?} encounter {i}: {x:?} / {y:?}");
        assert_eq!(
            (x.violation, x.hit, x.alert),
            (y.violation, y.hit, y.alert),
            "{at}"
        );
        each(
            &at,
            [
                (x.min_separation - y.min_separation).abs(),
                (x.deflection_deg - y.deflection_deg).abs(),
                (x.max_deflection_deg - y.max_deflection_deg).abs(),
                (x.ke_change - y.ke_change).abs(),
            ],
        );
    }
}
