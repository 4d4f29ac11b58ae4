//! `[simulation] coast` (on by default): the engine flies in closed form
//! where nothing can change — straight lines, and an intruder's scripted
//! manoeuvre while the evader is certainly idle (outside its zone, or not
//! closing and staying so under the manoeuvre's bounded acceleration).
//! Against the fixed-step flight (`coast = false`, every step integrated)
//! of the same encounters, every method, onboard and ideal sensing, with
//! and without manoeuvres, the law at every stage or held at 20 Hz
//! (`control_period = 0.05`): every encounter's hit, violation and alert
//! are the same and the minimum separation agrees to 1e-3 m; for every
//! method but the CBF the separation agrees to 1e-6 m in all but 2 % of
//! the encounters, the deflection, the largest deflection (°) and the
//! kinetic-energy change to 1e-6 in all but 3 %. Rounding differs between
//! the closed form and the RK4 sums (1e-12 m), and a method that acts can
//! grow such a difference where its decision is discontinuous (the law's
//! choice among planes, the CBF's active constraint): here one cooperative
//! encounter's separation moves by 5.6e-5 m, 3 of 120 CBF encounters'
//! deflections by up to 3.8° (4 of 80 at 20 Hz, one separation by
//! 3.6e-4 m). On 1,000 encounters of each kind through the CLI no
//! separation moved by more than 1.4e-7 m.

mod common;
use evade_campaign::{Method, SensorModel};

fn compare(sensor: SensorModel, manoeuvre_probability: f64, n: u64) {
    compare_at(sensor, manoeuvre_probability, 0.0, n);
}

fn compare_at(sensor: SensorModel, manoeuvre_probability: f64, control_period: f64, n: u64) {
    let mut coasting = common::small_with(n, 5, sensor, manoeuvre_probability, control_period);
    // Coasting alone: adaptive steps have their own comparison
    // (`tests/adaptive.rs`).
    coasting.simulation.adaptive = false;
    coasting.validate().unwrap();
    let mut fixed = coasting.clone();
    fixed.simulation.coast = false;
    for method in Method::ALL {
        let (mut separated, mut turned, mut largest) = (0u64, 0u64, [0.0f64; 4]);
        common::fly_both(&fixed, &coasting, method, n, |at, d| {
            assert!(d[0] <= 1e-3, "{sensor:?} {at}");
            separated += u64::from(d[0] > 1e-6);
            turned += u64::from(d[1..].iter().any(|&d| d > 1e-6));
            for (l, d) in largest.iter_mut().zip(d) {
                *l = l.max(d);
            }
        });
        eprintln!(
            "{sensor:?} {method:?}, {n} encounters: separation moved by more than 1e-6 m in {separated}, deflections or energy by more than 1e-6 in {turned}; largest differences {:.1e} m, {:.1e}°, {:.1e}°, {:.1e}",
            largest[0], largest[1], largest[2], largest[3]
        );
        // The CBF's active constraint switches discontinuously with the
        // state, so rounding moves its outcomes more often (at 20 Hz up to
        // 5 % of them): it is held to the flags and the 1e-3 m above.
        if method != Method::Cbf {
            assert!(
                50 * separated <= n,
                "{sensor:?} {method:?}: {separated} of {n}"
            );
            assert!(33 * turned <= n, "{sensor:?} {method:?}: {turned} of {n}");
        }
    }
}

#[test]
fn coasting_keeps_the_fixed_step_outcomes_of_manoeuvring_intruders_ideal() {
    compare(SensorModel::Ideal, 1.0, 120);
}

#[test]
fn coasting_keeps_the_fixed_step_outcomes_of_manoeuvring_intruders_onboard() {
    compare(SensorModel::Onboard, 1.0, 80);
}

#[test]
fn coasting_keeps_the_fixed_step_outcomes_of_the_default_campaign() {
    compare(SensorModel::Onboard, 0.25, 80);
}

#[test]
fn coasting_keeps_the_fixed_step_outcomes_of_a_law_held_at_20_hz() {
    // `control_period = 0.05`: a sampled controller coasts while it holds
    // an idle decision.
    compare_at(SensorModel::Ideal, 1.0, 0.05, 80);
    compare_at(SensorModel::Onboard, 0.25, 0.05, 60);
}
