//! Writing tracks and reading them back gives the same tracks.

mod common;

use evade_core::DVec3;
use evade_daa::{parse_daa, read_daa_file, to_daa_string, write_daa, State, Track};
use proptest::prelude::*;

fn assert_same(a: &[Track], b: &[Track]) {
    assert_eq!(a.len(), b.len());
    for (ta, tb) in a.iter().zip(b) {
        assert_eq!(ta.name, tb.name);
        assert_eq!(ta.states.len(), tb.states.len(), "{}", ta.name);
        // The writer interleaves by time; compare each track sorted by time.
        let sorted = |t: &Track| {
            let mut v: Vec<State> = t.states.clone();
            v.sort_by(|x, y| x.time_s.total_cmp(&y.time_s));
            v
        };
        for (sa, sb) in sorted(ta).iter().zip(&sorted(tb)) {
            assert!((sa.time_s - sb.time_s).abs() <= 1e-9);
            assert!((sa.position_m - sb.position_m).abs().max_element() <= 1e-9);
            assert!((sa.velocity_mps - sb.velocity_mps).abs().max_element() <= 1e-9);
        }
    }
}

fn round_trip(tracks: &[Track]) -> Vec<Track> {
    let text = to_daa_string(tracks).expect("writable");
    parse_daa(&text)
        .unwrap_or_else(|e| panic!("{e}\n{text}"))
        .aircraft
}

#[test]
fn shared_euclidean_files_round_trip() {
    for f in [
        "daidalus/H0_0_120.xyz",
        "mitll/1.txt",
        "mitll/2.txt",
        "daidalus/C1.txt",
    ] {
        let e = read_daa_file(common::data_file(f)).unwrap();
        let back = round_trip(&e.aircraft);
        assert_same(&e.aircraft, &back);
        // Grouped in, interleaved out: the steps are the same.
        let again = parse_daa(&to_daa_string(&e.aircraft).unwrap()).unwrap();
        assert_eq!(again.steps().len(), e.steps().len(), "{f}");
    }
}

#[test]
fn geodetic_file_writes_its_world_frame() {
    let e = read_daa_file(common::data_file("daidalus/H1.daa")).unwrap();
    let back = round_trip(&e.aircraft);
    assert_same(&e.aircraft, &back);
}

#[test]
fn output_form() {
    let tracks = vec![
        Track {
            name: "own".into(),
            states: vec![
                State::new(1.0, DVec3::new(0.1, -2.0, 3e-7), DVec3::new(1.0, 2.0, 3.0)),
                State::new(0.0, DVec3::ZERO, DVec3::X),
            ],
        },
        Track {
            name: "b".into(),
            states: vec![State::new(0.5, DVec3::new(1e6, 0.0, 0.0), DVec3::ZERO)],
        },
        Track {
            name: "ghost".into(),
            states: vec![],
        },
    ];
    let text = to_daa_string(&tracks).unwrap();
    assert_eq!(
        text,
        "NAME, sx, sy, sz, vx, vy, vz, time\n\
         [none], [m], [m], [m], [m/s], [m/s], [m/s], [s]\n\
         own, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0\n\
         b, 1000000.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.5\n\
         own, 0.1, -2.0, 3e-7, 1.0, 2.0, 3.0, 1.0\n"
    );
    let back = round_trip(&tracks);
    assert_same(&tracks[..2], &back);

    // When the ownship is not present at the earliest time the rows are
    // grouped by track so it is still named first.
    let mut late = tracks.clone();
    late[1].states[0].time_s = -1.0;
    let text = to_daa_string(&late).unwrap();
    assert!(text.lines().nth(2).unwrap().starts_with("own, "), "{text}");
    assert_same(&late[..2], &round_trip(&late));

    // Likewise when a later track would be named before an earlier one.
    let three: Vec<Track> = [(0.0, "own"), (2.0, "second"), (1.0, "third")]
        .iter()
        .map(|&(t, name)| Track {
            name: name.into(),
            states: vec![State::new(t, DVec3::ZERO, DVec3::ZERO)],
        })
        .collect();
    let back = round_trip(&three);
    let names: Vec<&str> = back.iter().map(|t| t.name.as_str()).collect();
    assert_eq!(names, ["own", "second", "third"]);
}

#[test]
fn unwritable_tracks_are_refused() {
    let state = State::new(0.0, DVec3::ZERO, DVec3::ZERO);
    for name in ["", "a b", "a,b", "\"", "#x", "[m]"] {
        let t = vec![Track {
            name: name.into(),
            states: vec![state.clone()],
        }];
        let e = write_daa(&t, Vec::new()).unwrap_err();
        assert_eq!(e.kind(), std::io::ErrorKind::InvalidInput, "{name:?}");
    }
    let t = vec![Track {
        name: "a".into(),
        states: vec![State::new(f64::NAN, DVec3::ZERO, DVec3::ZERO)],
    }];
    assert!(to_daa_string(&t).is_err());
}

/// A state the reader would refuse as out of range (issue 11, finding 2) is
/// not written either: what is written always reads back.
#[test]
fn out_of_range_states_are_not_written() {
    for (p, v, t) in [
        (DVec3::new(1e200, 0.0, 0.0), DVec3::ZERO, 0.0),
        (DVec3::new(0.0, 0.0, -7e6), DVec3::ZERO, 0.0),
        (DVec3::ZERO, DVec3::new(0.0, 1e155, 0.0), 0.0),
        (DVec3::ZERO, DVec3::ZERO, 1e300),
    ] {
        let tracks = [Track {
            name: "A".into(),
            states: vec![State::new(t, p, v)],
        }];
        let e = to_daa_string(&tracks).unwrap_err();
        assert!(e.to_string().contains("out of range"), "{e}");
    }
}

/// Finite numbers inside every bound of `evade_daa::limits` (a speed
/// component within ±10 km/s, an altitude within −11 km … 1,000 km), with
/// their full precision.
fn finite() -> impl Strategy<Value = f64> {
    prop_oneof![
        -1e4..1e4f64,
        -1.0..1.0f64,
        Just(0.0),
        Just(-0.0),
        Just(1e4),
        Just(-1e4),
        any::<f64>().prop_filter("within the reader's bounds", |x| x.abs() <= 1e4),
    ]
}

fn vec3() -> impl Strategy<Value = DVec3> {
    (finite(), finite(), finite()).prop_map(|(x, y, z)| DVec3::new(x, y, z))
}

fn tracks() -> impl Strategy<Value = Vec<Track>> {
    proptest::collection::vec(
        proptest::collection::btree_map(-1_000_000i64..1_000_000, (vec3(), vec3()), 1..6),
        1..4,
    )
    .prop_map(|per_track| {
        per_track
            .into_iter()
            .enumerate()
            .map(|(k, states)| Track {
                name: format!("AC{k}"),
                states: states
                    .into_iter()
                    .map(|(t, (p, v))| State::new(t as f64 * 0.37, p, v))
                    .collect(),
            })
            .collect()
    })
}

proptest! {
    #[test]
    fn random_tracks_round_trip(tracks in tracks()) {
        let text = to_daa_string(&tracks).unwrap();
        let back = parse_daa(&text).unwrap().aircraft;
        // Exactly equal, in fact: numbers are written in round-trip form.
        assert_same(&tracks, &back);
        for (a, b) in tracks.iter().zip(&back) {
            for s in &a.states {
                let r = b.state_at(s.time_s).unwrap();
                prop_assert_eq!(s.position_m, r.position_m);
                prop_assert_eq!(s.velocity_mps, r.velocity_mps);
            }
        }
    }
}
