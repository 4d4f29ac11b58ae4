//! The same head-on encounter, from one scenario file, flown with every
//! method: each avoiding method keeps the vehicles apart at every step, and
//! without avoidance they collide.

use evade_sim::{MethodChoice, Scenario, Simulator};

fn scenario() -> Scenario {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/head-on-methods.toml"
    );
    let text = std::fs::read_to_string(path).expect("the scenario file is in the repository");
    Scenario::from_toml(&text).expect("the scenario parses")
}

/// Smallest separation over every step, stepping the simulator by hand.
fn min_separation(s: &Scenario) -> f64 {
    let mut sim = Simulator::new(s);
    let steps = (s.sim.t_end / s.sim.dt).round() as u64;
    let mut min = f64::INFINITY;
    for _ in 0..steps {
        sim.advance();
        let b = sim.bodies();
        min = min.min((b[0].position - b[1].position).length());
    }
    min
}

#[test]
fn every_method_flies_the_same_head_on_encounter() {
    let base = scenario();
    assert_eq!(base.vehicles[0].method, MethodChoice::Cts);
    let hit = base.vehicles[0].radius + base.vehicles[1].radius;
    let r = hit + base.law.clearance;
    let mut seen = Vec::new();
    for m in MethodChoice::ALL {
        let mut s = base.clone();
        s.vehicles[0].method = m;
        s.validate().unwrap();
        let d = min_separation(&s);
        seen.push((m.name(), d));
        match m {
            // Without avoidance the two pass 0.5 m apart: a hit.
            MethodChoice::None => assert!(d < hit, "none: {d}"),
            // The law grazes R (its limits cost it a little: the paper's
            // profile aims at R exactly).
            MethodChoice::Cts => assert!(d > 0.9 * r, "cts: {d}"),
            // The velocity methods inflate R by 5 %.
            MethodChoice::Orca | MethodChoice::Vo => assert!(d > 0.95 * r, "{}: {d}", m.name()),
            MethodChoice::PotentialField => assert!(d > hit, "potential-field: {d}"),
            // The barrier filter brakes along the line of sight; stopping
            // and reversing takes the multirotor through low speed, where
            // its turn-rate limit scales the whole command down, so it
            // avoids the collision but not R (11.5 m of R = 25 m here).
            MethodChoice::Cbf => assert!(d > 10.0 * hit, "cbf: {d}"),
        }
    }
    // The methods really are different controllers.
    let distinct: std::collections::BTreeSet<u64> = seen.iter().map(|(_, d)| d.to_bits()).collect();
    assert_eq!(distinct.len(), seen.len(), "{seen:?}");
}

#[test]
fn the_file_round_trips_with_its_methods() {
    let s = scenario();
    let again = Scenario::from_toml(&s.to_toml()).unwrap();
    assert_eq!(s, again);
    for m in MethodChoice::ALL {
        let mut t = s.clone();
        t.vehicles[0].method = m;
        assert_eq!(Scenario::from_toml(&t.to_toml()).unwrap(), t);
    }
}
