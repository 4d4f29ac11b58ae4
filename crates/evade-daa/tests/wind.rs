//! Wind as DAIDALUS applies it (issue 13), on a wind file of our own with a
//! hand-derived answer, and on DAIDALUS's C1 file.

mod common;

use evade_core::DVec3;
use evade_daa::{parse_daa, read_daa_file, StepOptions, Wind, WindSetting};

/// The ownship flies north at 100 m/s over the ground with heading 0° and
/// airspeed 80 m/s: a 20 m/s wind from the south. The intruder flies west at
/// 50 m/s; its own `heading`/`airspeed` (90°, 50 m/s) are ignored, as
/// DAIDALUS ignores traffic aircraft's. At t = 1 the ownship row gives no air
/// velocity (empty fields): the wind stays.
const WIND_FILE: &str = "\
NAME, sx, sy, sz, vx, vy, vz, heading, airspeed, time
[none], [m], [m], [m], [m/s], [m/s], [m/s], [deg], [m/s], [s]
own, 0, 0, 1000, 0, 100, 0, 0, 80, 0
int, 5000, 5000, 1000, -50, 0, 0, 90, 50, 0
own, 0, 100, 1000, 0, 100, 0, , , 1
int, 4950, 5000, 1000, -50, 0, 0, 90, 50, 1
";

#[test]
fn wind_from_the_ownships_heading_and_airspeed_by_hand() {
    let e = parse_daa(WIND_FILE).unwrap();
    let steps = e.steps_with(&StepOptions::default());
    // W = ground − air of the ownship = (0, 100) − (0, 80) = (0, 20) m/s.
    for s in &steps {
        assert_eq!(
            s.wind.to_enu_mps,
            DVec3::new(0.0, 20.0, 0.0),
            "t={}",
            s.time_s
        );
        assert_eq!(s.ownship.ground_velocity_mps, DVec3::new(0.0, 100.0, 0.0));
        assert_eq!(s.ownship.velocity_mps, DVec3::new(0.0, 80.0, 0.0));
        // The intruder's air velocity: (−50, 0) − (0, 20).
        assert_eq!(
            s.intruders[0].ground_velocity_mps,
            DVec3::new(-50.0, 0.0, 0.0)
        );
        assert_eq!(s.intruders[0].velocity_mps, DVec3::new(-50.0, -20.0, 0.0));
    }
    assert!((steps[0].wind.from_rad().to_degrees() - 180.0).abs() < 1e-12);
    // s = (−5000, −5000), v = (0, 80) − (−50, −20) = (50, 100):
    // TCPA = −s·v/|v|² = 750000/12500 = 60 s, DCPA = |s + 60 v| = |(−2000, 1000)|.
    let m = &e.daidalus_rows()[0].metrics;
    assert_eq!(m.relative_velocity_mps, DVec3::new(50.0, 100.0, 0.0));
    assert!((m.tcpa_s - 60.0).abs() < 1e-12, "{m:?}");
    assert!((m.dcpa_m - 5e6f64.sqrt()).abs() < 1e-9, "{m:?}");
    assert!((m.horizontal_closure_rate_mps - 12500f64.sqrt()).abs() < 1e-12);
    // The wind columns are used; the intruder's are reported as unused.
    let unused = e.unused_columns(&StepOptions::default());
    assert_eq!(unused.len(), 1, "{unused:?}");
    assert!(unused[0].name.contains("intruder"), "{unused:?}");
}

#[test]
fn a_fixed_wind_overrides_the_file_and_calm_ignores_it() {
    let e = parse_daa(WIND_FILE).unwrap();
    // From the west at 10 m/s: W = (10, 0, 0).
    let fixed = StepOptions {
        wind: WindSetting::Fixed(Wind::from_direction(270f64.to_radians(), 10.0)),
        ..StepOptions::default()
    };
    let s = &e.steps_with(&fixed)[0];
    assert!((s.ownship.velocity_mps - DVec3::new(-10.0, 100.0, 0.0)).length() < 1e-12);
    assert!((s.intruders[0].velocity_mps - DVec3::new(-60.0, 0.0, 0.0)).length() < 1e-12);
    let unused: Vec<String> = e
        .unused_columns(&fixed)
        .into_iter()
        .map(|c| c.name)
        .collect();
    assert_eq!(unused[..2], ["heading", "airspeed"]);

    let calm = StepOptions {
        wind: WindSetting::Calm,
        ..StepOptions::default()
    };
    let s = &e.steps_with(&calm)[0];
    assert!(s.wind.is_calm());
    assert_eq!(s.ownship.velocity_mps, s.ownship.ground_velocity_mps);
    // A Euclidean relative velocity does not depend on the wind.
    let m = |o: &StepOptions| e.daidalus_rows_with(o)[0].metrics;
    assert_eq!(m(&calm).tcpa_s, m(&StepOptions::default()).tcpa_s);
}

/// DAIDALUS's C1 file gives `heading` = `trk` and `airspeed` = `gs` to its
/// printed precision: no wind. A 40 kn wind set on it changes the geodetic
/// air velocities: the ownship's (at the tangent point) by exactly the wind,
/// the relative velocity only through the projection at the intruder's
/// position: the east/north axes turn across the tangent plane, so the same
/// wind subtracted at two positions projects to two vectors (about 0.05 kn
/// here, the size of the difference DAIDALUS shows on a wind file).
#[test]
fn c1_reads_calm_and_a_fixed_wind_is_applied_at_each_aircrafts_position() {
    let e = read_daa_file(common::data_file("daidalus/C1_0_120.daa")).unwrap();
    let file = e.steps();
    for s in &file {
        assert!(s.wind.speed_mps() < 1e-5, "t={}: {:?}", s.time_s, s.wind);
    }
    let kn = 1852.0 / 3600.0;
    let w = Wind::from_direction(45f64.to_radians(), 40.0 * kn);
    let windy = e.steps_with(&StepOptions {
        wind: WindSetting::Fixed(w),
        ..StepOptions::default()
    });
    let mut worst = 0f64;
    for (a, b) in file.iter().zip(&windy) {
        let own = b.ownship.ground_velocity_mps - w.to_enu_mps;
        assert!(
            (b.ownship.velocity_mps - own).length() < 1e-6,
            "t={}",
            b.time_s
        );
        let rel_a = a.ownship.velocity_mps - a.intruders[0].velocity_mps;
        let rel_b = b.ownship.velocity_mps - b.intruders[0].velocity_mps;
        worst = worst.max((rel_a - rel_b).length());
    }
    println!(
        "C1 with a 40 kn wind: relative velocity moves by {:.4} kn",
        worst / kn
    );
    assert!(worst > 0.01 * kn && worst < 0.1 * kn, "{worst} m/s");
    // C1's alerter and uncertainty columns are present but unused.
    let unused = e.unused_columns(&StepOptions::default());
    let names: Vec<&str> = unused.iter().map(|c| c.name.as_str()).collect();
    assert!(
        names.contains(&"alerter") && names.contains(&"s_EW_std"),
        "{names:?}"
    );
    assert!(!names.contains(&"heading"), "{names:?}");
}
