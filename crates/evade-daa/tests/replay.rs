//! Open- and closed-loop replay of DAIDALUS's and MIT LL's recorded
//! encounters through the model.

mod common;

use evade_core::LawOptions;
use evade_daa::{closed_loop, read_daa_file, replay, ReplayOptions};

fn options(radius: f64) -> ReplayOptions {
    ReplayOptions {
        protected_radius_m: radius,
        law: LawOptions::with_gain(1.0, 0.0),
        recovery_time_s: Some(5.0),
        ..ReplayOptions::paper()
    }
}

#[test]
fn an_idle_law_flies_the_recorded_trajectory_exactly() {
    // MultiAircraft: the ownship manoeuvres, nobody comes within 2R of it.
    let e = read_daa_file(common::data_file("daidalus/MultiAircraft.daa")).unwrap();
    let c = closed_loop(&e, &options(1219.2), 0.05).unwrap();
    assert!(c.activation_time_s.is_none());
    assert_eq!(c.samples.len(), 59);
    for s in &c.samples {
        assert!(
            (s.position_m - s.recorded_position_m).length() < 1e-6,
            "t = {}",
            s.time_s
        );
    }
    assert_eq!(c.min_separation_m, c.recorded_min_separation_m);
}

#[test]
fn the_law_restores_the_protected_radius_and_recovers_the_course() {
    // H1: a 0.14 nmi (262 m) head-on miss; R = 4,000 ft.
    let e = read_daa_file(common::data_file("daidalus/H1.daa")).unwrap();
    let c = closed_loop(&e, &options(1219.2), 0.05).unwrap();
    assert!(c.recorded_min_separation_m < 300.0);
    assert!(c.min_separation_m > 1219.2 - 1.0, "{}", c.min_separation_m);
    // Back on the recorded heading after the avoidance.
    assert!(c.deflection_deg < 2.0, "{}", c.deflection_deg);
    // The open-loop rows flag the threat from the first step.
    let rows = replay(&e, &options(1219.2));
    assert_eq!(rows.len(), 230);
    assert!(rows[0].assessment.needs_action());
}

#[test]
fn mit_ll_encounter_closed_loop() {
    // 500 ft protected radius on MIT LL's sampled encounter 1.
    let e = read_daa_file(common::data_file("mitll/1.txt")).unwrap();
    let c = closed_loop(&e, &options(152.4), 0.05).unwrap();
    assert!(c.recorded_min_separation_m < 152.4);
    assert!(c.min_separation_m > 152.4 - 0.5, "{}", c.min_separation_m);
}
