//! `evade replay` on DAIDALUS's own encounter files (read from the
//! repository's `data/` folder).

use std::process::Command;

fn data(path: &str) -> String {
    let p = format!("{}/../../data/{path}", env!("CARGO_MANIFEST_DIR"));
    assert!(std::path::Path::new(&p).exists(), "missing data file {p}");
    p
}

#[test]
fn replay_csv_has_the_columns_and_one_row_per_step_and_intruder() {
    let out = Command::new(env!("CARGO_BIN_EXE_evade"))
        .args(["replay", &data("daidalus/H1.daa"), "--csv"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    for c in [
        "time_s",
        "ownship",
        "intruder",
        "horizontal_separation_m",
        "vertical_separation_m",
        "horizontal_closure_rate_mps",
        "tcpa_s",
        "dcpa_m",
        "etc_s",
        "encounter_angle_deg",
        "miss_angle_deg",
        "threat_state",
        "threat",
    ] {
        assert!(header.contains(&c), "missing column {c}");
    }
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 230);
    // t = 0: DAIDALUS's TCPA 200.507739 s, DCPA 0.141336 nmi.
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let tcpa: f64 = rows[0][col("tcpa_s")].parse().unwrap();
    let dcpa: f64 = rows[0][col("dcpa_m")].parse().unwrap();
    assert!((tcpa - 200.507739).abs() < 1e-3);
    assert!((dcpa / 1852.0 - 0.141336).abs() < 1e-5);
    // A 0.14 nmi miss is a threat for the default R = 4,000 ft.
    assert_eq!(rows[0][col("threat")], "1");
    // Ground and air velocities are reported: calm, so they agree; the
    // ownship flies 200 kn north.
    assert_eq!(rows[0].len(), header.len());
    let own_north: f64 = rows[0][col("own_ground_vy_mps")].parse().unwrap();
    assert!(
        (own_north - 200.0 * 1852.0 / 3600.0).abs() < 1e-6,
        "{own_north}"
    );
    assert_eq!(
        rows[0][col("own_air_vy_mps")],
        rows[0][col("own_ground_vy_mps")]
    );
    assert_eq!(rows[0][col("wind_east_mps")], "0");
}

#[test]
fn closed_loop_keeps_the_ownship_clear_of_the_recorded_intruder() {
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_evade"))
        .args([
            "replay",
            &data("daidalus/H1.daa"),
            "--closed-loop",
            "--out",
            dir.path().to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(dir.path().join("closed_loop.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let flown = header.iter().position(|h| *h == "min_distance_m").unwrap();
    let recorded = header
        .iter()
        .position(|h| *h == "recorded_min_distance_m")
        .unwrap();
    let mut min_flown = f64::INFINITY;
    let mut min_recorded = f64::INFINITY;
    for l in lines {
        let f: Vec<&str> = l.split(',').collect();
        min_flown = min_flown.min(f[flown].parse().unwrap());
        min_recorded = min_recorded.min(f[recorded].parse().unwrap());
    }
    // Recorded: 0.14 nmi (262 m); flown under the law: at least R = 1,219.2 m
    // (less the RK4 error at dt = 0.05 s).
    assert!(min_recorded < 300.0, "{min_recorded}");
    assert!(min_flown > 1219.2 - 1.0, "{min_flown}");
}

#[test]
fn malformed_files_fail_with_a_line_number() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("bad.daa");
    std::fs::write(&f, "NAME sx sy sz vx vy vz time\nA 0 0 0 1 1 0 0\nB 1 2\n").unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_evade"))
        .args(["replay", f.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("line 3"), "{err}");
}

#[test]
fn a_run_is_written_as_a_daa_file_that_replays_to_the_same_threat_state() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_evade"))
        .args([
            "run",
            "--case",
            "7",
            "--dt",
            "0.01",
            "--out",
            d,
            "--no-figures",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let daa = dir.path().join("run.daa");
    let out = Command::new(env!("CARGO_BIN_EXE_evade"))
        .args([
            "replay",
            daa.to_str().unwrap(),
            "--protected-radius",
            "25",
            "--csv",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let first: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
    // Case 7 at t = 0, by hand (evade-core's unit test): xi = 0.0319069...
    let xi: f64 = first[col("threat_state")].parse().unwrap();
    assert!((xi - 0.031_906_929_822_62).abs() < 1e-12, "{xi}");
    assert_eq!(first[col("intruder")], "B");
}

/// Issue 11, finding 4: `--dt 0`, `nan`, `inf` silently became 0.1 s and
/// `--dt 1e-300` hung; each is refused with the option named.
#[test]
fn finding_4_closed_loop_dt_zero_nan_inf_and_tiny_are_refused() {
    for dt in ["0", "nan", "inf", "-1", "1e-300"] {
        let out = Command::new(env!("CARGO_BIN_EXE_evade"))
            .args(["replay", &data("daidalus/H1.daa"), "--closed-loop"])
            .arg(format!("--dt={dt}"))
            .output()
            .unwrap();
        assert!(!out.status.success(), "--dt {dt} was accepted");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("--dt"), "--dt {dt}: {err}");
        assert!(out.stdout.is_empty(), "--dt {dt}: nothing is printed");
    }
}

/// Issue 11, finding 3: a file with one aircraft printed `inf m`, exit 0.
#[test]
fn finding_3_a_file_without_intruders_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("one.daa");
    std::fs::write(
        &f,
        "NAME sx sy sz vx vy vz time\nA 0 0 0 1 0 0 0\nA 1 0 0 1 0 0 1\n",
    )
    .unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_evade"))
        .args(["replay", f.to_str().unwrap(), "--closed-loop"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("one aircraft only"), "{err}");
}

/// Issue 13: `--wind FROM_DEG,SPEED` overrides the file's wind, and every
/// column present but unused is named on stderr.
#[test]
fn wind_option_and_unused_column_warnings() {
    let run = |extra: &[&str]| {
        let out = Command::new(env!("CARGO_BIN_EXE_evade"))
            .args(["replay", &data("daidalus/C1_0_120.daa"), "--csv"])
            .args(extra)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        (
            String::from_utf8_lossy(&out.stdout).into_owned(),
            String::from_utf8_lossy(&out.stderr).into_owned(),
        )
    };
    let (calm_csv, err) = run(&[]);
    for c in ["alerter", "s_EW_std", "vz_std"] {
        assert!(
            err.contains(&format!("column `{c}` is present but unused")),
            "{err}"
        );
    }
    assert!(!err.contains("column `heading`"), "{err}");
    let (windy_csv, err) = run(&["--wind", "45,40"]);
    assert!(err.contains("wind: from 45.0° at 40.00 kn"), "{err}");
    assert!(
        err.contains("column `heading` is present but unused"),
        "{err}"
    );
    assert_ne!(
        calm_csv, windy_csv,
        "the wind changes the air-relative metrics"
    );
    for bad in ["45", "x,40", "45,40furlongs", "720,40", "45,-3"] {
        let out = Command::new(env!("CARGO_BIN_EXE_evade"))
            .args(["replay", &data("daidalus/C1_0_120.daa"), "--wind", bad])
            .output()
            .unwrap();
        assert!(!out.status.success(), "--wind {bad} was accepted");
        assert!(
            String::from_utf8_lossy(&out.stderr).contains("--wind"),
            "--wind {bad}"
        );
    }
}
