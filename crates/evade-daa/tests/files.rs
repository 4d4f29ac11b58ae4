//! Every encounter file of the repository's data folder parses, with the aircraft,
//! row counts, forms, units and values one can check by reading the files.

mod common;

use common::{data_dir, data_file};
use evade_daa::units::{parse_unit, FOOT_M, NAUTICAL_MILE_M};
use evade_daa::{read_daa_file, Encounter, ExtraValue, PositionForm, VelocityForm};

const KNOT: f64 = NAUTICAL_MILE_M / 3600.0;

/// C1 seed (C1.txt): ownship north at 120 kn, intruder 0.5 nmi north of it
/// flying west at 180 kn. s = (0, −0.5) nmi, v = (180, 120) kn:
/// TCPA = 0.5·120/(180² + 120²) h, DCPA = 0.5·180/|v| nmi.
const C1_TCPA_S: f64 = 0.5 * 120.0 / 46800.0 * 3600.0;
const C1_DCPA_NMI: f64 = 90.0 / 216.333_076_527_849_1;

fn read(rel: &str) -> Encounter {
    let p = data_file(rel);
    read_daa_file(&p).unwrap_or_else(|e| panic!("{e}"))
}

fn names(e: &Encounter) -> Vec<&str> {
    e.aircraft.iter().map(|t| t.name.as_str()).collect()
}

fn counts(e: &Encounter) -> Vec<usize> {
    e.aircraft.iter().map(|t| t.states.len()).collect()
}

/// Times of the ownship, which must be `first, first + step, …` (n of them).
fn assert_times(e: &Encounter, first: f64, step: f64, n: usize) {
    for t in &e.aircraft {
        assert_eq!(t.states.len(), n, "{}", t.name);
        for (k, s) in t.states.iter().enumerate() {
            let want = first + step * k as f64;
            assert!(
                (s.time_s - want).abs() < 1e-9,
                "{} row {k}: time {} s, want {want} s",
                t.name,
                s.time_s
            );
        }
    }
}

#[test]
fn every_shared_file_parses() {
    let mut seen = 0;
    for sub in ["daidalus", "mitll"] {
        let dir = data_dir().join(sub);
        let mut entries: Vec<_> = std::fs::read_dir(&dir)
            .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
            .map(|d| d.unwrap().path())
            .collect();
        entries.sort();
        for p in entries {
            let ext = p.extension().and_then(|x| x.to_str()).unwrap_or("");
            let name = p.file_name().unwrap().to_str().unwrap().to_string();
            let wanted = match sub {
                "daidalus" => matches!(ext, "daa" | "xyz") || (ext == "txt"),
                _ => ext == "txt",
            };
            if !wanted {
                continue;
            }
            let e = read_daa_file(&p).unwrap_or_else(|e| panic!("{e}"));
            assert!(e.aircraft.len() >= 2, "{name}");
            assert!(!e.steps().is_empty(), "{name}");
            for row in e.daidalus_rows() {
                let m = row.metrics;
                assert!(
                    m.tcpa_s.is_finite() && m.dcpa_m.is_finite(),
                    "{name} t={}",
                    row.time_s
                );
            }
            seen += 1;
        }
    }
    // H1, C1_0_120, H0_0_120 (.daa, .xyz), MultiAircraft, C1.txt, H0.txt,
    // and the two MIT LL files.
    assert_eq!(seen, 9);
}

#[test]
fn h1() {
    let e = read("daidalus/H1.daa");
    assert_eq!(names(&e), ["Ownship", "Intruder"]);
    assert_eq!(e.position_form, PositionForm::Geodetic);
    assert_eq!(e.velocity_form, VelocityForm::Cartesian);
    assert!(e.has_time && e.extra_columns.is_empty());
    assert_times(&e, 0.0, 1.0, 230);
    let own = &e.aircraft[0].states[0];
    let g = own.geodetic.unwrap();
    assert!((g.position.lat_rad.to_degrees() - 33.8149396).abs() < 1e-12);
    assert!((g.position.alt_m - 17000.0 * FOOT_M).abs() < 1e-9);
    assert!((g.velocity_enu_mps.y - 200.0 * KNOT).abs() < 1e-12);
    // The world frame is centred on the first ownship position.
    assert!(own.position_m.truncate().length() < 1e-6);
    assert_eq!(e.steps().len(), 230);
}

#[test]
fn c1_crossing() {
    let e = read("daidalus/C1_0_120.daa");
    assert_eq!(names(&e), ["Ownship", "Intruder"]);
    assert_eq!(e.position_form, PositionForm::Geodetic);
    assert_eq!(e.velocity_form, VelocityForm::TrackGroundSpeed);
    assert_times(&e, 0.0, 1.0, 121);
    let extras: Vec<&str> = e.extra_columns.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(
        extras,
        [
            "heading", "airspeed", "alerter", "s_EW_std", "s_NS_std", "s_EN_std", "sz_std",
            "v_EW_std", "v_NS_std", "v_EN_std", "vz_std"
        ]
    );
    assert_eq!(e.extra_columns[1].unit.as_deref(), Some("knot"));
    assert_eq!(e.extra_columns[2].unit, None);
    let a = e.extra_index("AIRSPEED").unwrap();
    let i0 = &e.aircraft[1].states[0];
    assert_eq!(i0.extras[a], ExtraValue::Number(180.000172));
    assert_eq!(
        i0.extras[e.extra_index("alerter").unwrap()].as_f64(),
        Some(1.0)
    );
    // trk 270.07° at 180 kn: west, slightly north.
    let v = i0.geodetic.unwrap().velocity_enu_mps;
    assert!((v.x + 180.000172 * KNOT).abs() < 1e-3 && v.y > 0.0);
    // DAAGenerator --backward 100 --forward 20: the seed state of C1.txt
    // (intruder 0.5 nmi north of the ownship) is at t = 100 s, and from there
    // the pair has the seed's closest approach ahead (see `seed_files`).
    let rows = e.daidalus_rows();
    let seed = &rows[100];
    assert_eq!(seed.time_s, 100.0);
    let nmi = |m: f64| m / NAUTICAL_MILE_M;
    assert!((nmi(seed.metrics.horizontal_separation_m) - 0.5).abs() < 1e-3);
    assert!(
        (seed.metrics.tcpa_s - C1_TCPA_S).abs() < 0.05,
        "{}",
        seed.metrics.tcpa_s
    );
    assert!((nmi(seed.metrics.dcpa_m) - C1_DCPA_NMI).abs() < 1e-3);
    // Straight flight: the closest approach predicted at t = 0 is the same.
    assert!((rows[0].metrics.tcpa_s - 100.0 - C1_TCPA_S).abs() < 0.05);
    assert!((nmi(rows[0].metrics.dcpa_m) - C1_DCPA_NMI).abs() < 1e-3);
}

#[test]
fn h0_geodetic_and_euclidean_agree() {
    let geo = read("daidalus/H0_0_120.daa");
    let xyz = read("daidalus/H0_0_120.xyz");
    assert_eq!(xyz.position_form, PositionForm::Euclidean);
    assert_eq!(geo.position_form, PositionForm::Geodetic);
    assert_times(&geo, 0.0, 1.0, 121);
    assert_times(&xyz, 0.0, 1.0, 121);
    // sx in nmi, sz in ft per the units line.
    let o = &xyz.aircraft[0].states[0];
    assert!((o.position_m.x + 3.333333 * NAUTICAL_MILE_M).abs() < 1e-9);
    assert!((o.position_m.z - 15000.0 * FOOT_M).abs() < 1e-9);
    assert!((o.velocity_mps.x - 120.0 * KNOT).abs() < 1e-9 && o.velocity_mps.y.abs() < 1e-9);

    let (rg, rx) = (geo.daidalus_rows(), xyz.daidalus_rows());
    assert_eq!(rg.len(), 121);
    let mut worst = (0f64, 0f64, 0f64);
    for (g, x) in rg.iter().zip(&rx) {
        assert_eq!(g.time_s, x.time_s);
        worst.0 = worst
            .0
            .max((g.metrics.horizontal_separation_m - x.metrics.horizontal_separation_m).abs());
        worst.1 = worst.1.max((g.metrics.tcpa_s - x.metrics.tcpa_s).abs());
        worst.2 = worst.2.max((g.metrics.dcpa_m - x.metrics.dcpa_m).abs());
    }
    println!(
        "H0 geodetic vs Euclidean: max |Δ| separation {} m, TCPA {} s, DCPA {} m",
        worst.0, worst.1, worst.2
    );
    // The geodetic file was generated from the Euclidean one and rounds
    // lat/lon to 1e-6° (≈ 0.11 m north, 0.08 m east here): the two readings
    // of the same encounter agree to that rounding.
    assert!(worst.0 < 0.25 && worst.2 < 0.25, "{worst:?}");
    assert!(worst.1 < 2e-3, "{worst:?}");
    let at_cpa = &rx[100];
    assert!((at_cpa.metrics.horizontal_separation_m / NAUTICAL_MILE_M - 0.5).abs() < 1e-5);
}

#[test]
fn seed_files() {
    for f in ["daidalus/C1.txt", "daidalus/H0.txt"] {
        let e = read(f);
        assert_eq!(names(&e), ["Ownship", "Intruder"], "{f}");
        assert_eq!(counts(&e), [1, 1], "{f}");
        assert_eq!(e.position_form, PositionForm::Euclidean);
        assert_eq!(e.velocity_form, VelocityForm::TrackGroundSpeed);
        let i = &e.aircraft[1].states[0];
        assert!((i.position_m.y - 0.5 * NAUTICAL_MILE_M).abs() < 1e-9, "{f}");
        assert!((i.position_m.z - 15000.0 * FOOT_M).abs() < 1e-9, "{f}");
    }
    // H0: parallel opposite tracks 0.5 nmi apart, at the closest point now.
    let r = &read("daidalus/H0.txt").daidalus_rows()[0];
    assert!(r.metrics.tcpa_s < 1e-9);
    assert!((r.metrics.dcpa_m - 0.5 * NAUTICAL_MILE_M).abs() < 1e-9);
    let r = &read("daidalus/C1.txt").daidalus_rows()[0];
    assert!((r.metrics.tcpa_s - C1_TCPA_S).abs() < 1e-9);
    assert!((r.metrics.dcpa_m / NAUTICAL_MILE_M - C1_DCPA_NMI).abs() < 1e-12);
    // C1: the intruder's trk is -90°, i.e. due west at 180 kn.
    let v = read("daidalus/C1.txt").aircraft[1].states[0].velocity_mps;
    assert!((v.x + 180.0 * KNOT).abs() < 1e-9 && v.y.abs() < 1e-9);
}

#[test]
fn multi_aircraft() {
    let e = read("daidalus/MultiAircraft.daa");
    assert_eq!(names(&e), ["AC0", "AC1", "AC2", "AC3"]);
    assert_eq!(counts(&e), [59, 59, 59, 59]);
    assert_eq!(e.velocity_form, VelocityForm::TrackGroundSpeed);
    // Time in ms: 46 000 … 104 000 ms is 46 … 104 s.
    let own = &e.aircraft[0];
    assert_eq!(own.states[0].time_s, 46.0);
    assert_eq!(own.states[58].time_s, 104.0);
    let steps = e.steps();
    assert_eq!(steps.len(), 59);
    assert!(steps.iter().all(|s| s.intruders.len() == 3));
    assert_eq!(e.daidalus_rows().len(), 59 * 3);
    // `[kn]` is the knot: AC1 at 200 kn.
    let g = e.aircraft[1].states[0].geodetic.unwrap();
    assert!((g.velocity_enu_mps.truncate().length() - 200.000093 * KNOT).abs() < 1e-9);
    // The ownship manoeuvres: it turns from 296.1° to 287.0°.
    let trk = |k: usize| {
        let v = own.states[k].geodetic.unwrap().velocity_enu_mps;
        libm::atan2(v.x, v.y).to_degrees().rem_euclid(360.0)
    };
    assert!((trk(0) - 296.116791).abs() < 1e-9);
    assert!((trk(58) - 287.010651).abs() < 1e-9);
}

#[test]
fn mit_ll_grouped_files() {
    let ftps = parse_unit("ftps").unwrap();
    for f in ["mitll/1.txt", "mitll/2.txt"] {
        let e = read(f);
        assert_eq!(names(&e), ["OWNSHIP", "INTRUDER"], "{f}");
        assert_eq!(e.position_form, PositionForm::Euclidean);
        assert_eq!(e.velocity_form, VelocityForm::TrackGroundSpeed);
        assert_times(&e, 0.0, 0.1, 1800);
        let steps = e.steps();
        assert_eq!(steps.len(), 1800, "{f}: grouped rows pair up by time");
        assert!(steps.iter().all(|s| s.intruders.len() == 1));
        // Velocity (trk in rad, gs in ft/s) matches the position increments
        // over the first 0.1 s, to the rounding of the file: trk has two
        // decimals (±0.005 rad), gs two, positions three.
        for t in &e.aircraft {
            let (a, b) = (&t.states[0], &t.states[1]);
            let fd = (b.position_m - a.position_m) / 0.1;
            let err = (fd - a.velocity_mps).truncate().length();
            let gs = a.velocity_mps.truncate().length();
            let tol = 0.005 * gs + ftps.to_si(0.005 + 2.0 * 0.0005 / 0.1);
            assert!(err < tol, "{f} {}: {err} m/s > {tol}", t.name);
        }
    }
    let e = read("mitll/1.txt");
    let i0 = &e.aircraft[1].states[0];
    assert!((i0.position_m.x - 16863.200 * FOOT_M).abs() < 1e-9);
    assert!((i0.position_m.y - 14052.368 * FOOT_M).abs() < 1e-9);
}
