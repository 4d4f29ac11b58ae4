//! Issue 11's findings on the `.daa` reader, one test per finding: each bad
//! input gives a clear error naming its line (and field or column), never a
//! silent result.

use evade_core::DVec3;
use evade_daa::{
    parse_daa, parse_daa_bytes, read_daa_file, DaaError, EncounterError, IntruderTiming, ReadError,
    StepOptions,
};

const HEADER: &str =
    "NAME, sx, sy, sz, vx, vy, vz, time\n[none], [m], [m], [m], [m/s], [m/s], [m/s], [s]\n";

fn err(text: &str) -> DaaError {
    let e = parse_daa(text).expect_err("the text must be refused");
    assert!(
        e.to_string().starts_with(&format!("line {}", e.line())),
        "the message names its line: {e}"
    );
    e
}

/// Finding 2: `A, 0, -1e308, …` used to print `inf` rows with exit 0.
#[test]
fn finding_2_finite_but_absurd_values_name_line_field_and_column() {
    let e = err(&format!(
        "{HEADER}A, 0, -1e308, 0, 0, 0, 0, 0\nB, 0, 0, 0, 0, 0, 0, 0\n"
    ));
    match &e {
        DaaError::OutOfRange {
            line: 3,
            field: 3,
            column,
            text,
            ..
        } if column == "sy" && text == "-1e308" => {}
        e => panic!("{e:?}"),
    }
    assert!(e.to_string().contains("line 3, field 3 (`sy`)"), "{e}");
    // A speed of 1e155 m/s, a time of 1e300 s.
    for (row, column) in [
        ("A, 0, 0, 0, 0, 1e155, 0, 0", "vy"),
        ("A, 0, 0, 0, 0, 0, 0, 1e300", "time"),
    ] {
        match err(&format!("{HEADER}{row}\n")) {
            DaaError::OutOfRange { column: c, .. } => assert_eq!(c, column),
            e => panic!("{e:?}"),
        }
    }
}

/// Finding 3: rows in descending time gave `min separation inf m`; they are
/// now sorted (stably, per aircraft), so both orders read the same.
#[test]
fn finding_3_rows_not_sorted_by_time_read_as_sorted() {
    let rows = [
        "own, 0, 0, 100, 10, 0, 0, 0",
        "int, 500, 50, 100, -10, 0, 0, 0",
        "own, 10, 0, 100, 10, 0, 0, 1",
        "int, 490, 50, 100, -10, 0, 0, 1",
        "own, 20, 0, 100, 10, 0, 0, 2",
        "int, 480, 50, 100, -10, 0, 0, 2",
    ];
    let up = parse_daa(&format!("{HEADER}{}\n", rows.join("\n"))).unwrap();
    let mut down_rows = rows;
    down_rows.reverse();
    // Keep `own` named first so it stays the ownship.
    down_rows.swap(0, 1);
    let down = parse_daa(&format!("{HEADER}{}\n", down_rows.join("\n"))).unwrap();
    for (a, b) in up.aircraft.iter().zip(&down.aircraft) {
        let times: Vec<f64> = b.states.iter().map(|s| s.time_s).collect();
        assert_eq!(times, [0.0, 1.0, 2.0]);
        let pa: Vec<DVec3> = a.states.iter().map(|s| s.position_m).collect();
        let pb: Vec<DVec3> = b.states.iter().map(|s| s.position_m).collect();
        assert_eq!(pa, pb);
    }
    assert_eq!(up.daidalus_rows(), down.daidalus_rows());
    assert_eq!(up.daidalus_rows().len(), 3);
}

/// Finding 3: one aircraft only, or aircraft with no common times, printed
/// `inf m` with exit 0; anything that needs an intruder now gets an error.
#[test]
fn finding_3_one_aircraft_or_no_common_time_is_an_error_for_a_replay() {
    let one = parse_daa(&format!(
        "{HEADER}own, 0, 0, 0, 1, 0, 0, 0\nown, 1, 0, 0, 1, 0, 0, 1\n"
    ))
    .unwrap();
    let e = one.check_pairs(&StepOptions::default()).unwrap_err();
    assert_eq!(
        e,
        EncounterError::NoIntruder {
            ownship: "own".into()
        }
    );
    assert!(e.to_string().contains("one aircraft only"), "{e}");

    let apart = parse_daa(&format!(
        "{HEADER}own, 0, 0, 0, 1, 0, 0, 0\nown, 1, 0, 0, 1, 0, 0, 1\nint, 9, 9, 0, 1, 0, 0, 100\n"
    ))
    .unwrap();
    let e = apart.check_pairs(&StepOptions::default()).unwrap_err();
    assert!(matches!(e, EncounterError::NoCommonTime { .. }), "{e:?}");
    assert!(e.to_string().contains("no intruder has a state"), "{e}");
    // An intruder reported shortly before an ownship time is paired.
    let near = parse_daa(&format!(
        "{HEADER}own, 0, 0, 0, 1, 0, 0, 0\nown, 1, 0, 0, 1, 0, 0, 1\nint, 9, 9, 0, 1, 0, 0, 0.5\n"
    ))
    .unwrap();
    assert!(near.check_pairs(&StepOptions::default()).is_ok());
    let exact = StepOptions {
        intruder_timing: IntruderTiming::Exact,
        ..StepOptions::default()
    };
    assert!(near.check_pairs(&exact).is_err());
}

/// Finding 5: a row with more fields than the header was accepted (with
/// `time` missing from the header, times became row counts).
#[test]
fn finding_5_a_row_longer_than_the_header_is_refused() {
    let text = "NAME, sx, sy, sz, vx, vy, vz\nown, 0, 0, 0, 1, 0, 0, 0\n";
    assert_eq!(
        err(text),
        DaaError::LongRow {
            line: 2,
            found: 8,
            expected: 7
        }
    );
}

/// Finding 5: two `time` columns, two `sx` columns (or `sx` and `east`).
#[test]
fn finding_5_a_column_given_twice_is_refused() {
    for (header, column, first, second) in [
        ("NAME sx sy sz vx vy vz time time", "time", 8, 9),
        ("NAME sx sx sy sz vx vy vz", "sx", 2, 3),
        ("NAME sx east sy sz vx vy vz", "sx", 2, 3),
        ("NAME sx sy sz vx vy vz TIME time", "TIME", 8, 9),
    ] {
        let n = header.split(' ').count();
        let row = vec!["1"; n].join(" ");
        assert_eq!(
            err(&format!("{header}\n{row}\n")),
            DaaError::DuplicateColumn {
                line: 1,
                column: column.into(),
                first,
                second
            },
            "{header}"
        );
    }
}

/// Finding 5: lat/lon together with sx/sy (and the like) is ambiguous.
#[test]
fn finding_5_conflicting_position_or_velocity_forms_are_refused() {
    for header in [
        "NAME lat lon alt sx sy vx vy vz",
        "NAME lat lon alt sz vx vy vz",
        "NAME sx sy sz alt vx vy vz",
        "NAME sx sy sz vx vy vz trk",
    ] {
        let n = header.split(' ').count();
        let row = vec!["1"; n].join(" ");
        match err(&format!("# c\n{header}\n{row}\n")) {
            DaaError::ConflictingColumns { line: 2, .. } => {}
            e => panic!("{header}: {e:?}"),
        }
    }
}

/// Finding 5: lat = 1000 and an altitude below the Earth's centre.
#[test]
fn finding_5_latitude_1000_and_altitude_below_the_earths_centre_are_refused() {
    let head = "NAME lat lon alt trk gs vs\n[none] [deg] [deg] [ft] [deg] [knot] [fpm]\n";
    for (row, column, field) in [
        ("A 1000 0 0 0 100 0", "lat", 2),
        ("A 0 -400 0 0 100 0", "lon", 3),
        ("A 0 0 -30000000 0 100 0", "alt", 4),
    ] {
        match err(&format!("{head}{row}\n")) {
            DaaError::OutOfRange {
                line: 3,
                column: c,
                field: f,
                ..
            } => assert_eq!((c.as_str(), f), (column, field), "{row}"),
            e => panic!("{row}: {e:?}"),
        }
    }
    // The poles and the antimeridian are fine.
    assert!(parse_daa(&format!("{head}A 90 180 0 0 100 0\nB -90 -180 0 0 100 0\n")).is_ok());
}

/// Finding 9: invalid UTF-8 was replaced silently; it is now an error with
/// its line and byte.
#[test]
fn finding_9_invalid_utf8_is_an_error_with_its_line() {
    let mut bytes = HEADER.as_bytes().to_vec();
    bytes.extend_from_slice(b"own, 0, 0, 0, 1, 0, 0, 0\nin\xc3\x28t, 0, 0, 0, 1, 0, 0, 0\n");
    assert_eq!(
        parse_daa_bytes(&bytes).unwrap_err(),
        DaaError::InvalidUtf8 { line: 4, byte: 3 }
    );
    let dir = std::env::temp_dir().join(format!("evade-daa-utf8-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bad.daa");
    std::fs::write(&path, &bytes).unwrap();
    match read_daa_file(&path) {
        Err(ReadError::Parse { source, .. }) => {
            assert_eq!(source, DaaError::InvalidUtf8 { line: 4, byte: 3 });
            assert!(source.to_string().contains("line 4, byte 3: invalid UTF-8"));
        }
        other => panic!("{other:?}"),
    }
    std::fs::remove_dir_all(&dir).ok();
}
