//! `[simulation] adaptive` (on by default): RK4 steps of up to
//! `adaptive_max_step` (0.16 s; `adaptive_max_straight_step`, 1.28 s, along
//! straight lines) where every method keeps its mode, with the
//! embedded third-order error estimate within `adaptive_tolerance` (1e-6),
//! an idle method watched at every half step inside (MODEL §8.1). Against
//! every step integrated at `dt` (`adaptive = false`) on the same
//! encounters, every method, onboard and ideal sensing, with and without
//! manoeuvres, the law at every stage or held at 20 Hz: every encounter's
//! hit, violation and alert are the same and the minimum separation
//! agrees to 1e-3 m (here at most 5.4e-4 m, a CBF encounter; the robust
//! law 1.9e-4 m); for every method but the CBF the deflection, the largest
//! deflection (°) and the kinetic-energy change agree to 1e-3 (here at most
//! 3.1e-4). A local error of 1e-6 grows where a method's decision is
//! discontinuous: the CBF's active constraint (a difference of 1e-9 m can
//! turn its last manoeuvre by degrees, `tests/coasting.rs`), the robust
//! law's plane among twelve and its time-based activation. Through the CLI
//! on 2,000 default encounters, every method: no flag moved, the largest
//! separation difference 1.0e-2 m (`cts-coop`; `cts` 8.1e-3 m, 8.3e-4 m with
//! `adaptive_tolerance = 1e-8`); on the 20,000 of seed 7 no flag moved and
//! the largest difference was 0.21 m (`cts-coop`, an encounter whose
//! fixed-step answer itself moves by 4.3 m between dt = 0.01 and 0.005 s;
//! see the crate README).

mod common;
use evade_campaign::{generate, Flyer, Method, SensorModel};

fn compare(sensor: SensorModel, manoeuvre_probability: f64, control_period: f64, n: u64) {
    let adaptive = common::small_with(n, 11, sensor, manoeuvre_probability, control_period);
    adaptive.validate().unwrap();
    assert!(adaptive.simulation.adaptive, "on by default");
    let mut fixed = adaptive.clone();
    fixed.simulation.adaptive = false;
    for method in Method::ALL {
        let (mut moved, mut largest) = (0u64, [0.0f64; 4]);
        common::fly_both(&fixed, &adaptive, method, n, |at, d| {
            assert!(d[0] <= 1e-3, "{sensor:?} {at}");
            // The CBF's active constraint switches discontinuously with
            // the state: a difference of 1e-9 m can turn its last
            // manoeuvre by degrees (`tests/coasting.rs`); it is held to
            // the flags and the separation.
            if method != Method::Cbf {
                assert!(d[1..].iter().all(|&d| d <= 1e-3), "{sensor:?} {at}");
            }
            moved += u64::from(d[0] > 1e-6);
            for (l, d) in largest.iter_mut().zip(d) {
                *l = l.max(d);
            }
        });
        eprintln!(
            "{sensor:?} {method:?} at {control_period} s, {n} encounters: separation moved by more than 1e-6 m in {moved}; largest differences {:.1e} m, {:.1e}°, {:.1e}°, {:.1e}",
            largest[0], largest[1], largest[2], largest[3]
        );
    }
}

#[test]
fn adaptive_steps_keep_the_fixed_step_outcomes_of_the_default_campaign() {
    compare(SensorModel::Onboard, 0.25, 0.0, 100);
}

#[test]
fn adaptive_steps_keep_the_fixed_step_outcomes_of_manoeuvring_intruders() {
    compare(SensorModel::Ideal, 1.0, 0.0, 100);
    compare(SensorModel::Onboard, 1.0, 0.0, 60);
}

#[test]
fn adaptive_steps_keep_the_fixed_step_outcomes_of_a_law_held_at_20_hz() {
    compare(SensorModel::Ideal, 0.25, 0.05, 80);
    compare(SensorModel::Onboard, 0.25, 0.05, 60);
}

/// `adaptive_watch_within_slack` (on by default) does not watch inside a
/// long step a robust law that judges at its start that it waits for at
/// least the whole step and at its end for at least half of it, and along
/// straight lines sizes the step by that
/// slack and takes the law's stage decisions inside as its first
/// (MODEL §8.1). With ideal sensing (the only one it trusts: see
/// `RobustController::idle_slack`) the steps are therefore not those of
/// the full watch: two adaptive integrations of the same encounter, each
/// within the tolerance of the fixed step, so every flag is the same and
/// the outcomes agree as adaptive steps agree with the fixed step (1e-3 m,
/// 1e-3° and 1e-3; here at most 1.5e-4 m, 1.2e-4° and 7.7e-5). Onboard it changes
/// nothing.
#[test]
fn watching_within_the_slack_keeps_every_outcome_of_the_full_watch() {
    for (sensor, manoeuvre, n) in [
        (SensorModel::Ideal, 0.25, 300),
        (SensorModel::Ideal, 1.0, 150),
        (SensorModel::Onboard, 0.25, 60),
    ] {
        let within = common::small_with(n, 5, sensor, manoeuvre, 0.0);
        assert!(
            within.simulation.adaptive_watch_within_slack,
            "on by default"
        );
        let mut full = within.clone();
        full.simulation.adaptive_watch_within_slack = false;
        for method in [Method::Cts, Method::CtsCoop] {
            let (mut moved, mut largest) = (0u64, [0.0f64; 4]);
            common::fly_both(&full, &within, method, n, |at, d| {
                assert!(d.iter().all(|&d| d <= 1e-3), "{sensor:?} {at}: {d:?}");
                moved += u64::from(d.iter().any(|&d| d > 0.0));
                for (l, d) in largest.iter_mut().zip(d) {
                    *l = l.max(d);
                }
            });
            eprintln!(
                "{sensor:?}, manoeuvres {manoeuvre}, {method:?}: {moved} of {n} encounters moved at all; largest differences {:.1e} m, {:.1e}°, {:.1e}°, {:.1e}",
                largest[0], largest[1], largest[2], largest[3]
            );
            if sensor == SensorModel::Onboard {
                assert_eq!(moved, 0, "onboard the slack is not trusted");
            }
        }
    }
}

/// Long steps are taken, and an adaptive campaign integrates fewer steps:
/// counted with an observer over the same encounters.
#[test]
fn adaptive_steps_take_fewer_integrated_steps() {
    struct Count(u64, u64);
    impl evade_sim::Observer<evade_sim::Method> for Count {
        fn on_step(&mut self, e: &evade_sim::Engine<evade_sim::Method>) {
            self.0 += 1;
            self.1 = e.steps();
        }
    }
    let mut c = common::small(40);
    c.sensor.model = SensorModel::Ideal;
    c.methods = vec![Method::Cts];
    let mut fixed = c.clone();
    fixed.simulation.adaptive = false;
    let (mut n_fixed, mut n_adaptive) = (0, 0);
    for i in 0..40 {
        let e = generate(&c, i);
        let mut k = Count(0, 0);
        Flyer::new(&fixed).fly_observed(&e, Method::Cts, &mut k);
        n_fixed += k.0;
        let mut k = Count(0, 0);
        Flyer::new(&c).fly_observed(&e, Method::Cts, &mut k);
        n_adaptive += k.0;
    }
    eprintln!("integrated steps: fixed {n_fixed}, adaptive {n_adaptive}");
    assert!(2 * n_adaptive < n_fixed, "{n_adaptive} vs {n_fixed}");
}

/// One encounter of `campaign` with `method`, adaptive and at every dt: the
/// separation difference.
fn moved(campaign: &evade_campaign::Campaign, index: u64, method: Method) -> f64 {
    let mut fixed = campaign.clone();
    fixed.simulation.adaptive = false;
    let e = generate(campaign, index);
    let x = Flyer::new(&fixed).fly(&e, method);
    let y = Flyer::new(campaign).fly(&e, method);
    assert_eq!((x.violation, x.hit, x.alert), (y.violation, y.hit, y.alert));
    (x.min_separation - y.min_separation).abs()
}

/// The robust law's time-based activation can hold for an instant only
/// (its slack is not monotone while the intruder turns) and is latched once
/// committed: long steps whose stages all fell outside that instant started
/// the law 0.04 s late and moved the separation by 0.22 m (onboard, seed 1,
/// encounter 909). Idle controllers are now watched at every half step.
#[test]
fn a_time_based_activation_between_two_stages_is_not_stepped_over() {
    let mut c = common::small(1);
    c.seed = 1;
    c.simulation.coast_while_waiting = true;
    let d = moved(&c, 909, Method::Cts);
    assert!(d < 1e-4, "{d}");
}

/// ORCA met its first constraint between two whole steps; watched only at
/// whole steps, it started a step later and its separation moved by
/// 1.5e-2 m (ideal, every intruder manoeuvring, seed 11, encounter 93).
#[test]
fn orca_meeting_its_first_constraint_between_two_steps_is_not_stepped_over() {
    let mut c = common::small(1);
    c.seed = 11;
    c.sensor.model = SensorModel::Ideal;
    c.encounter.manoeuvre_probability = 1.0;
    let d = moved(&c, 93, Method::Orca);
    assert!(d < 1e-4, "{d}");
}
