//! Recorded velocities against recorded positions (issue 13, recordings as
//! the reference), on the repository's MIT LL and DAIDALUS files.

mod common;

use evade_daa::replay::track_kinematics;
use evade_daa::{read_daa_file, Track, VelocityFit};

fn tracks(rel: &str) -> Vec<Track> {
    read_daa_file(common::data_file(rel))
        .unwrap_or_else(|e| panic!("{rel}: {e}"))
        .aircraft
}

/// Largest |acceleration| of `f` sampled every 0.01 s over the track, m/s².
fn max_accel(t: &Track, f: impl Fn(f64) -> Option<evade_core::DVec3>) -> f64 {
    let (t0, t1) = (t.states[0].time_s, t.states[t.states.len() - 1].time_s);
    let n = ((t1 - t0) / 0.01).round() as usize;
    (0..=n)
        .filter_map(|k| f(t0 + k as f64 * 0.01))
        .map(|a| a.length())
        .fold(0.0, f64::max)
}

#[test]
fn mit_ll_tracks_disagree_with_their_positions_and_the_fit_follows_the_positions() {
    let g = 9.80665;
    for t in tracks("mitll/2.txt") {
        let d = t.velocity_disagreement().unwrap();
        assert_eq!(d.samples, 1800);
        // The track column is quantised and held for a second: more than 2°
        // off the positions' own direction at the one-second turns.
        assert!(d.max_heading_deg > 2.0, "{}: {d:?}", t.name);
        // The recorded velocities' interpolant jumps at those turns ...
        let raw = max_accel(&t, |x| track_kinematics(&t, x).map(|k| k.2));
        assert!(raw > 10.0 * g, "{}: {raw}", t.name);
        // ... the fitted reference does not, and stays on the positions.
        let fit = VelocityFit::default();
        let smooth = max_accel(&t, |x| t.fitted_kinematics(x, &fit).map(|k| k.2));
        assert!(smooth < 0.7 * g, "{}: {smooth} m/s²", t.name);
        for s in &t.states {
            let (p, _, _) = t.fitted_kinematics(s.time_s, &fit).unwrap();
            assert!(
                (p - s.position_m).length() < 0.6,
                "{} t={}",
                t.name,
                s.time_s
            );
        }
        // Velocities consistent with the positions: no speed bias left.
        let c = t.with_position_consistent_velocities(&fit);
        let dc = c.velocity_disagreement().unwrap();
        assert!((dc.mean_speed_ratio - 1.0).abs() < 1e-3, "{dc:?}");
    }
}

#[test]
fn multi_aircraft_ground_speeds_are_about_5_7_percent_below_their_positions() {
    let t = tracks("daidalus/MultiAircraft.daa");
    let d = t[0].velocity_disagreement().unwrap();
    assert!(
        (0.94..0.95).contains(&d.mean_speed_ratio),
        "AC0 moves {:.1} % faster than its gs: {d:?}",
        (1.0 / d.mean_speed_ratio - 1.0) * 100.0
    );
    for tr in &t {
        let c = tr
            .with_position_consistent_velocities(&VelocityFit::default())
            .velocity_disagreement()
            .unwrap();
        assert!(
            (c.mean_speed_ratio - 1.0).abs() < 1e-3,
            "{}: {c:?}",
            tr.name
        );
    }
}

#[test]
fn daidalus_straight_tracks_agree_with_their_positions() {
    for t in tracks("daidalus/H1.daa") {
        let d = t.velocity_disagreement().unwrap();
        assert!(d.max_heading_deg < 1e-5, "{d:?}");
        assert!(d.max_speed_fraction.abs() < 2e-3, "{d:?}");
    }
}
