//! The accepted forms of the format, on small hand-made texts.

mod common;

use evade_core::DVec3;
use evade_daa::units::{FOOT_M, NAUTICAL_MILE_M};
use evade_daa::{parse_daa, split_fields, Encounter, ExtraValue, PositionForm};

const KNOT: f64 = NAUTICAL_MILE_M / 3600.0;
const FPM: f64 = FOOT_M / 60.0;

fn parse(text: &str) -> Encounter {
    parse_daa(text).unwrap_or_else(|e| panic!("{e}\n{text}"))
}

#[test]
fn separators() {
    assert_eq!(split_fields("a,b , c\t d  e"), ["a", "b", "c", "d", "e"]);
    assert_eq!(split_fields(",a"), ["", "a"]);
    assert_eq!(split_fields("a , , b"), ["a", "", "b"]);
    assert_eq!(split_fields("time\t"), ["time"]);
    assert_eq!(split_fields("x,"), ["x"]);
    assert_eq!(split_fields(","), [""]);
    assert_eq!(split_fields("é,ü"), ["é", "ü"]);
}

#[test]
fn defaults_are_daidalus_units() {
    // No units line: sx/sy nmi, sz ft, vx/vy knot, vz fpm, time s.
    let e = parse("name sx sy sz vx vy vz time\nA 1 2 1000 100 -50 500 3\n");
    let s = &e.aircraft[0].states[0];
    assert_eq!(
        s.position_m,
        DVec3::new(NAUTICAL_MILE_M, 2.0 * NAUTICAL_MILE_M, 1000.0 * FOOT_M)
    );
    assert!(
        (s.velocity_mps - DVec3::new(100.0 * KNOT, -50.0 * KNOT, 500.0 * FPM)).length() < 1e-12
    );
    assert_eq!(s.time_s, 3.0);
    assert_eq!(s.line, 2);
    // trk deg, gs knot, vs fpm.
    let e = parse("NAME sx sy sz trk gs vs\nA 0 0 0 90 100 -600\n");
    let v = e.aircraft[0].states[0].velocity_mps;
    assert!(
        (v - DVec3::new(100.0 * KNOT, 0.0, -10.0 * FOOT_M)).length() < 1e-12,
        "{v:?}"
    );
    // H1 without its units line reads the same (its units are the defaults).
    let h1 = common::data_text("daidalus/H1.daa");
    let without: String = h1
        .lines()
        .enumerate()
        .filter(|(i, _)| *i != 1)
        .map(|(_, l)| format!("{l}\n"))
        .collect();
    assert_eq!(parse(&h1).daidalus_rows(), parse(&without).daidalus_rows());
}

#[test]
fn units_line_overrides_and_unitless_keeps_defaults() {
    let e = parse(
        "NAME, sx, sy, sz, trk, gs, vs, time\n\
         unitless, [km], unitless, [m], [rad], [m/s], [ft/s], [min]\n\
         A, 1, 1, 5, 0, 10, 1, 2\n",
    );
    let s = &e.aircraft[0].states[0];
    assert_eq!(s.position_m, DVec3::new(1000.0, NAUTICAL_MILE_M, 5.0));
    assert!((s.velocity_mps - DVec3::new(0.0, 10.0, FOOT_M)).length() < 1e-15);
    assert_eq!(s.time_s, 120.0);
    // A units line with fewer units than columns: the rest keep defaults.
    let e = parse("NAME sx sy sz vx vy vz time\n[none] [m]\nA 1 1 1 1 1 1 1\n");
    assert_eq!(e.aircraft[0].states[0].position_m.x, 1.0);
    assert_eq!(e.aircraft[0].states[0].position_m.y, NAUTICAL_MILE_M);
}

#[test]
fn header_is_case_insensitive_and_comments_anywhere() {
    let e = parse(
        "# leading comment\n\n  NaMe  SX sY Sz VX vy vZ TIME \n# between\n[none] [m] [m] [m] [m/s] [m/s] [m/s] [s]\n\n\
         A 0 0 0 1 0 0 0\n   # indented comment\nB 5 0 0 -1 0 0 0\n",
    );
    assert_eq!(e.aircraft.len(), 2);
    assert_eq!(e.aircraft[1].states[0].line, 9);
    assert_eq!(e.aircraft[1].states[0].position_m.x, 5.0);
}

#[test]
fn repeat_mark_in_any_column() {
    let e = parse(
        "NAME sx sy sz vx vy vz time\n[none] [m] [m] [m] [m/s] [m/s] [m/s] [s]\n\
         A 1 2 3 4 5 6 0\n\" \" \" \" \" \" \" 1\nB \" 9 \" \" \" \" \"\n",
    );
    assert_eq!(e.aircraft[0].states.len(), 2);
    assert_eq!(
        e.aircraft[0].states[1].position_m,
        DVec3::new(1.0, 2.0, 3.0)
    );
    let b = &e.aircraft[1].states[0];
    assert_eq!((b.position_m, b.time_s), (DVec3::new(1.0, 9.0, 3.0), 1.0));
}

#[test]
fn east_north_alt_and_form_precedence() {
    let e = parse(
        "NAME east north alt vx vy vz\n[none] [ft] [ft] [ft] [ftps] [fps] [ft/s]\nA 1 2 3 4 5 6\n",
    );
    assert_eq!(e.position_form, PositionForm::Euclidean);
    let s = &e.aircraft[0].states[0];
    assert!((s.position_m - DVec3::new(1.0, 2.0, 3.0) * FOOT_M).length() < 1e-15);
    assert!((s.velocity_mps - DVec3::new(4.0, 5.0, 6.0) * FOOT_M).length() < 1e-15);
    // Without a time column, time is the row index within the aircraft.
    assert!(!e.has_time);
    assert_eq!(s.time_s, 0.0);

    // Both position forms, both velocity forms, or both `sz` and `alt` are
    // refused (issue 11, finding 5); see tests/errors.rs.
    assert!(parse_daa("NAME sx sy sz lat lon alt vx vy vz\nA 9 9 9 0 0 0 1 0 0\n").is_err());
    assert!(parse_daa("NAME sx sy sz trk gs vs vx vy vz\nA 9 9 9 9 9 9 1 0 0\n").is_err());
    assert!(parse_daa("NAME east north sz alt vx vy vz\nA 0 0 1 2 0 0 0\n").is_err());
}

#[test]
fn interleaved_and_grouped_rows_give_the_same_steps() {
    let head = "NAME sx sy sz vx vy vz time\n[none] [m] [m] [m] [m/s] [m/s] [m/s] [s]\n";
    let interleaved =
        format!("{head}O 0 0 0 1 0 0 0\nI 100 0 0 -1 0 0 0\nO 1 0 0 1 0 0 1\nI 99 0 0 -1 0 0 1\n");
    let grouped =
        format!("{head}O 0 0 0 1 0 0 0\nO 1 0 0 1 0 0 1\nI 100 0 0 -1 0 0 0\nI 99 0 0 -1 0 0 1\n");
    let (a, b) = (parse(&interleaved), parse(&grouped));
    assert_eq!(a.steps(), b.steps());
    let steps = a.steps();
    assert_eq!(steps.len(), 2);
    // Ownship-centred: the ownship at x = y = 0.
    assert_eq!(steps[1].ownship.position_m, DVec3::ZERO);
    assert_eq!(steps[1].intruders[0].position_m, DVec3::new(98.0, 0.0, 0.0));
    let m = &a.daidalus_rows()[0].metrics;
    assert_eq!(m.tcpa_s, 50.0);
    assert_eq!(m.dcpa_m, 0.0);
    assert_eq!(m.horizontal_closure_rate_mps, 2.0);
}

#[test]
fn missing_intruder_state_and_text_extras() {
    let e = parse(
        "NAME sx sy sz vx vy vz time callsign\n[none] [m] [m] [m] [m/s] [m/s] [m/s] [s] [none]\n\
         O 0 0 0 1 0 0 0 N123\nO 1 0 0 1 0 0 1 N123\nI 5 5 5 0 0 0 1 12.5\n",
    );
    let steps = e.steps();
    assert_eq!(steps[0].intruders.len(), 0);
    assert_eq!(steps[1].intruders.len(), 1);
    assert_eq!(e.extra_columns[0].unit, None);
    assert_eq!(
        e.aircraft[0].states[0].extras[0],
        ExtraValue::Text("N123".into())
    );
    assert_eq!(e.aircraft[1].states[0].extras[0].as_f64(), Some(12.5));
    assert_eq!(e.daidalus_rows().len(), 1);
    assert_eq!(e.intruders().len(), 1);
}

#[test]
fn geodetic_steps_reproject_on_the_ownship() {
    let e = parse(
        "NAME lat lon alt trk gs vs time\n\
         O 10 20 1000 45 300 0 0\nI 10.1 20 1000 225 300 0 0\n\
         O 11 21 1000 45 300 0 1\nI 11.1 21 1000 225 300 0 1\n",
    );
    for step in e.steps() {
        let o = step.ownship;
        assert!(o.position_m.truncate().length() < 1e-6, "{o:?}");
        assert!((o.position_m.z - 1000.0 * FOOT_M).abs() < 1e-9);
        // 0.1° of latitude north: about 6 nmi (a bit less, orthographic).
        let d = step.intruders[0].position_m;
        assert!((d.y / NAUTICAL_MILE_M - 6.0).abs() < 1e-3, "{d:?}");
        assert!(d.x.abs() < 1.0);
    }
    // The world frame is centred on the first ownship state: the second is
    // about 60 nmi north.
    let world = e.aircraft[0].states[1].position_m;
    assert!(world.y > 55.0 * NAUTICAL_MILE_M);
}
