//! The reader never panics, whatever it is fed.

mod common;

use evade_daa::parse_daa;
use proptest::prelude::*;

/// Tokens that steer the parser into its deeper branches.
fn token() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("NAME".to_string()),
        Just("name".to_string()),
        Just("lat".to_string()),
        Just("lon".to_string()),
        Just("alt".to_string()),
        Just("sx".to_string()),
        Just("sy".to_string()),
        Just("sz".to_string()),
        Just("east".to_string()),
        Just("north".to_string()),
        Just("vx".to_string()),
        Just("vy".to_string()),
        Just("vz".to_string()),
        Just("trk".to_string()),
        Just("gs".to_string()),
        Just("vs".to_string()),
        Just("time".to_string()),
        Just("extra".to_string()),
        Just("[ft]".to_string()),
        Just("[deg]".to_string()),
        Just("[ms]".to_string()),
        Just("[knot]".to_string()),
        Just("[none]".to_string()),
        Just("[]".to_string()),
        Just("[".to_string()),
        Just("unitless".to_string()),
        Just("\"".to_string()),
        Just("#".to_string()),
        Just(",".to_string()),
        Just("".to_string()),
        Just("1e308".to_string()),
        Just("-1e308".to_string()),
        Just("NaN".to_string()),
        Just("inf".to_string()),
        Just("90".to_string()),
        Just("-90".to_string()),
        Just("0".to_string()),
        Just("é".to_string()),
        Just("\u{feff}".to_string()),
        any::<f64>().prop_map(|x| x.to_string()),
        (-1000i32..1000).prop_map(|x| x.to_string()),
        proptest::collection::vec(
            proptest::sample::select(
                &['a', 'z', '0', '9', '[', ']', '"', ',', '#', '.', ' ', 'e', '-'][..]
            ),
            0..6
        )
        .prop_map(|c| c.into_iter().collect::<String>()),
    ]
}

fn separator() -> impl Strategy<Value = &'static str> {
    prop_oneof![
        Just(" "),
        Just(","),
        Just(", "),
        Just("\t"),
        Just(" , "),
        Just(",,")
    ]
}

fn line() -> impl Strategy<Value = String> {
    proptest::collection::vec((token(), separator()), 0..12).prop_map(|parts| {
        parts
            .into_iter()
            .map(|(t, s)| format!("{t}{s}"))
            .collect::<String>()
    })
}

fn header() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("NAME lat lon alt vx vy vz time".to_string()),
        Just("NAME, sx, sy, sz, trk, gs, vs, time, extra".to_string()),
        Just("name east north alt trk gs vs".to_string()),
        line(),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn random_text(text in "\\PC{0,400}") {
        let _ = parse_daa(&text);
    }

    #[test]
    fn random_bytes_as_text(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        let _ = parse_daa(&String::from_utf8_lossy(&bytes));
    }

}

proptest! {
    // Generating structured lines is slow in a debug build; 400 cases of up
    // to 12 lines of up to 12 tokens still cover every error branch.
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn random_lines(h in header(), lines in proptest::collection::vec(line(), 0..12)) {
        let text = format!("{h}\n{}", lines.join("\n"));
        if let Ok(e) = parse_daa(&text) {
            // Whatever parses can be stepped through and measured.
            let _ = e.daidalus_rows();
        } else if let Err(e) = parse_daa(&text) {
            prop_assert!(e.line() >= 1);
            prop_assert!(e.line() <= text.lines().count().max(1));
        }
    }

}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn mutated_h1(cuts in proptest::collection::vec((0usize..462, 0usize..120, token()), 1..6)) {
        let text = common::data_text("daidalus/H1.daa");
        let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
        for (l, at, tok) in cuts {
            let line = &mut lines[l % 462];
            let mut at = at.min(line.len());
            while !line.is_char_boundary(at) {
                at -= 1;
            }
            // Both ends on character boundaries: an earlier cut may have
            // put a multi-byte token (é, a byte-order mark) in the line.
            let mut end = (at + 3).min(line.len());
            while !line.is_char_boundary(end) {
                end += 1;
            }
            line.replace_range(at..end, &tok);
        }
        if let Ok(e) = parse_daa(&lines.join("\n")) {
            let _ = e.daidalus_rows();
        }
    }
}

/// Issue 11, finding 2: finite but absurd values are refused, naming the
/// line, field and column, instead of becoming infinite rows.
#[test]
fn extreme_but_finite_geodetic_values_are_refused_not_propagated() {
    let text = "NAME lat lon alt trk gs vs\n[none] [rad] [rad] [m] [rad] [m/s] [m/s]\n\
                a 1e300 -1e300 1e300 1e300 1e300 1e300\n\
                b 1.5707963267948966 3.14159 0 0 1e-300 0\n";
    match parse_daa(text) {
        Err(evade_daa::DaaError::OutOfRange {
            line: 3,
            field: 2,
            ref column,
            ..
        }) if column == "lat" => {}
        other => panic!("{other:?}"),
    }
    // The largest values inside the bounds still make finite rows.
    let text = "NAME lat lon alt trk gs vs\n[none] [deg] [deg] [m] [deg] [m/s] [m/s]\n\
                a 90 360 1000000 720 10000 10000\n\
                b -90 -360 -11000 -720 -10000 -10000\n";
    let e = parse_daa(text).unwrap();
    for r in e.daidalus_rows() {
        assert!(r.metrics.relative_position_m.is_finite(), "{r:?}");
    }
}
