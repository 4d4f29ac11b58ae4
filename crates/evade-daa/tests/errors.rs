//! Malformed input: each error, with the line it names.

use evade_daa::{parse_daa, read_daa_file, DaaError, ReadError};

const HEADER: &str = "NAME sx sy sz vx vy vz time\n";
const UNITS: &str = "[none] [m] [m] [m] [m/s] [m/s] [m/s] [s]\n";
const ROW: &str = "own 0 0 0 1 0 0 0\n";

fn err(text: &str) -> DaaError {
    match parse_daa(text) {
        Ok(e) => panic!("expected an error, read {e:?}"),
        Err(e) => {
            // Every message starts with its line.
            assert!(
                e.to_string().starts_with(&format!("line {}: ", e.line())),
                "{e}"
            );
            e
        }
    }
}

#[test]
fn empty_file() {
    assert_eq!(err(""), DaaError::Empty { line: 1 });
    assert_eq!(err("\n\n   \n"), DaaError::Empty { line: 3 });
    assert_eq!(err("# only\n## comments\n\n"), DaaError::Empty { line: 3 });
    let e = err("# c\n");
    assert!(e.to_string().contains("empty file"), "{e}");
}

#[test]
fn header_without_rows() {
    assert_eq!(
        err(&format!("{HEADER}{UNITS}")),
        DaaError::NoData { line: 2 }
    );
    assert_eq!(
        err(&format!("# c\n{HEADER}\n# c\n")),
        DaaError::NoData { line: 4 }
    );
}

#[test]
fn missing_columns() {
    let cases: &[(&str, &str)] = &[
        ("sx sy sz vx vy vz\n", "`name`"),
        ("name vx vy vz\n", "position columns"),
        ("name lat alt vx vy vz\n", "`lon`"),
        ("name lon lat vx vy vz\n", "`alt`"),
        ("name sx sz vx vy vz\n", "`sy` or `north`"),
        ("name east north vx vy vz\n", "`sz` or `alt`"),
        ("name sx sy sz time\n", "velocity columns"),
        ("name sx sy sz vx vz\n", "`vy`"),
        ("name sx sy sz trk vs\n", "`gs`"),
    ];
    for (header, what) in cases {
        let text = format!("# a comment first\n\n{header}x 1 2 3 4 5 6\n");
        match err(&text) {
            DaaError::MissingColumn { line, what: w } => {
                assert_eq!(line, 3, "{header}");
                assert!(w.contains(what), "{header}: {w}");
            }
            e => panic!("{header}: {e}"),
        }
    }
}

#[test]
fn bad_units() {
    let text = format!("{HEADER}[none] [m] [m] [furlong] [m/s] [m/s] [m/s] [s]\n{ROW}");
    assert_eq!(
        err(&text),
        DaaError::UnknownUnit {
            line: 2,
            column: "sz".into(),
            unit: "[furlong]".into()
        }
    );
    // A length for a speed column.
    let text = format!("# c\n{HEADER}\n[none] [m] [m] [m] [ft] [m/s] [m/s] [s]\n{ROW}");
    match err(&text) {
        DaaError::WrongUnitKind {
            line, column, unit, ..
        } => {
            assert_eq!((line, column.as_str(), unit.as_str()), (4, "vx", "[ft]"));
        }
        e => panic!("{e}"),
    }
    // A unit that is not in brackets on a units line.
    let text = format!("{HEADER}[none] [m] [m] [m] [m/s] [m/s] [m/s] sec2\n{ROW}");
    assert!(matches!(err(&text), DaaError::UnknownUnit { line: 2, .. }));
    // More units than columns.
    let text = format!("{HEADER}[none] [m] [m] [m] [m/s] [m/s] [m/s] [s] [s]\n{ROW}");
    assert_eq!(
        err(&text),
        DaaError::TooManyUnits {
            line: 2,
            units: 9,
            columns: 8
        }
    );
}

#[test]
fn short_row() {
    let text = format!("{HEADER}{UNITS}{ROW}\n# gap\nown 0 0 0 1 0 0\n");
    assert_eq!(
        err(&text),
        DaaError::ShortRow {
            line: 6,
            found: 7,
            expected: 8
        }
    );
    // An empty field still counts as a field; a trailing comma does not.
    let text = format!("{HEADER}own,0,0,0,1,0,0,\n");
    assert!(matches!(
        err(&text),
        DaaError::ShortRow {
            line: 2,
            found: 7,
            ..
        }
    ));
}

#[test]
fn bad_numbers() {
    for (field, col) in [
        ("1.2.3", "sy"),
        ("", "sy"),
        ("NaN", "sy"),
        ("inf", "sy"),
        ("0x10", "sy"),
    ] {
        let text = format!("{HEADER}{UNITS}{ROW}own,0,{field},0,1,0,0,1\n");
        assert_eq!(
            err(&text),
            DaaError::BadNumber {
                line: 4,
                column: col.into(),
                text: field.into()
            },
            "{field:?}"
        );
    }
    // Finite as written, infinite in SI: 1e306 nmi.
    let text = "NAME sx sy sz vx vy vz\nown 1e306 0 0 1 0 0\n";
    assert!(matches!(err(text), DaaError::BadNumber { line: 2, .. }));
    // A bad time.
    let text = format!("{HEADER}own 0 0 0 1 0 0 noon\n");
    match err(&text) {
        DaaError::BadNumber { line, column, .. } => {
            assert_eq!((line, column.as_str()), (2, "time"))
        }
        e => panic!("{e}"),
    }
}

#[test]
fn repeat_mark_on_first_row() {
    let text = format!("# c\n{HEADER}{UNITS}\" 0 0 0 1 0 0 0\n");
    assert_eq!(err(&text), DaaError::UnknownAircraft { line: 4 });
    assert!(err(&text).to_string().contains("unknown aircraft"));
    let text = format!("{HEADER}{UNITS}own 0 \" 0 1 0 0 0\n");
    assert_eq!(
        err(&text),
        DaaError::NothingToRepeat {
            line: 3,
            column: "sy".into()
        }
    );
}

#[test]
fn empty_name_and_duplicate_time() {
    let text = format!("{HEADER}{UNITS},0,0,0,1,0,0,0\n");
    assert_eq!(err(&text), DaaError::EmptyName { line: 3 });
    let text = format!("{HEADER}{UNITS}{ROW}other 5 0 0 1 0 0 0\n\"  1 0 0 1 0 0 0\n");
    assert_eq!(
        err(&text),
        DaaError::DuplicateTime {
            line: 5,
            aircraft: "other".into(),
            time_s: 0.0
        }
    );
}

#[test]
fn file_errors_name_the_path() {
    match read_daa_file("/nonexistent/dir/x.daa") {
        Err(ReadError::Io { path, .. }) => assert_eq!(path, "/nonexistent/dir/x.daa"),
        other => panic!("{other:?}"),
    }
    let dir = std::env::temp_dir().join(format!("evade-daa-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("bad.daa");
    std::fs::write(&p, format!("{HEADER}own 0 0 0 1 0 0 x\n")).unwrap();
    let e = read_daa_file(&p).unwrap_err();
    std::fs::remove_dir_all(&dir).unwrap();
    assert!(matches!(
        e,
        ReadError::Parse {
            source: DaaError::BadNumber { line: 2, .. },
            ..
        }
    ));
    assert!(e.to_string().contains("bad.daa: line 2:"), "{e}");
}
