//! Intruders reported at other times than the ownship (issue 13), projected
//! to the ownship's time as `Daidalus.addTrafficState(id, pos, vel, time)`
//! does.

use evade_core::DVec3;
use evade_daa::geo::{EnuProjection, LatLonAlt};
use evade_daa::{parse_daa, IntruderTiming, StepOptions, SPHERICAL_EARTH_RADIUS_M};

const FILE: &str = "\
NAME sx sy sz vx vy vz time
[none] [m] [m] [m] [m/s] [m/s] [m/s] [s]
own 0 0 0 10 0 0 0
int 500 1000 0 0 -10 0 0.5
own 10 0 0 10 0 0 1
int 500 990 0 0 -10 0 1.5
own 20 0 0 10 0 0 2
";

fn timing(t: IntruderTiming) -> StepOptions {
    StepOptions {
        intruder_timing: t,
        ..StepOptions::default()
    }
}

#[test]
fn the_latest_intruder_state_is_projected_to_the_ownships_time() {
    let e = parse_daa(FILE).unwrap();
    let steps = e.steps();
    assert_eq!(steps.len(), 3);
    assert!(
        steps[0].intruders.is_empty(),
        "nothing reported yet at t = 0"
    );
    // t = 1: the state of t = 0.5 moved 0.5 s at (0, −10): (500, 995), less
    // the ownship's (10, 0).
    let i = &steps[1].intruders[0];
    assert_eq!(i.position_m, DVec3::new(490.0, 995.0, 0.0));
    assert_eq!(i.source_time_s, 0.5);
    let i = &steps[2].intruders[0];
    assert_eq!(i.position_m, DVec3::new(480.0, 985.0, 0.0));
    assert_eq!(i.velocity_mps, DVec3::new(0.0, -10.0, 0.0));
    // Too old, or only exact times (DaidalusFileWalker): no pairs.
    let young = e.steps_with(&timing(IntruderTiming::Latest { max_age_s: 0.4 }));
    assert!(young.iter().all(|s| s.intruders.is_empty()));
    let exact = e.steps_with(&timing(IntruderTiming::Exact));
    assert!(exact.iter().all(|s| s.intruders.is_empty()));
}

/// A geodetic intruder flying due north moves along its meridian: after
/// 0.5 s at 100 m/s its latitude has grown by 50 m / R.
#[test]
fn a_geodetic_intruder_moves_along_its_great_circle() {
    let text = "NAME lat lon alt vx vy vz time\n[none] [deg] [deg] [m] [m/s] [m/s] [m/s] [s]\n\
                own 10 20 1000 0 50 0 1\nint 10.01 20.01 1000 0 100 2 0.5\n";
    let e = parse_daa(text).unwrap();
    let s = &e.steps()[0];
    let i = &s.intruders[0];
    let own = LatLonAlt::from_degrees(10.0, 20.0, 0.0);
    let start = LatLonAlt::from_degrees(10.01, 20.01, 1000.0);
    let later = LatLonAlt::new(
        start.lat_rad + 50.0 / SPHERICAL_EARTH_RADIUS_M,
        start.lon_rad,
        1001.0,
    );
    let want = EnuProjection::new(own).project(later);
    assert!(
        (i.position_m - want).length() < 1e-6,
        "{:?} vs {want:?}",
        i.position_m
    );
    assert_eq!(i.source_time_s, 0.5);
}
