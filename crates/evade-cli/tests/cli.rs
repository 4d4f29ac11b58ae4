//! The `evade` command end to end.

use serde_json::Value;
use std::path::Path;
use std::process::{Command, Output};

fn evade(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_evade"))
        .args(args)
        .output()
        .expect("the evade binary runs")
}

#[test]
fn cases_lists_eight() {
    let out = evade(&["cases"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert_eq!(text.lines().count(), 9, "{text}");
    assert!(text.contains("front encounter, cooperative"));
}

#[test]
fn run_case_json_prints_exactly_one_object() {
    let out = evade(&["run", "--case", "7", "--json", "--dt", "0.002"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    assert_eq!(text.trim().lines().count(), 1);
    let v: Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["case"], 7);
    assert!(v["name"].as_str().unwrap().contains("front encounter"));
    let vehicles = v["vehicles"].as_array().unwrap();
    assert_eq!(vehicles.len(), 2);
    assert_eq!(vehicles[0]["name"], "A");
    assert_eq!(vehicles[1]["name"], "B");
    for key in [
        "deflection_deg",
        "ke_change",
        "control_cost",
        "accel_cost",
        "final_speed",
    ] {
        assert!(vehicles[0][key].is_number(), "{key}");
    }
    let pair = &v["pairs"][0];
    assert_eq!(pair["a"], "A");
    assert_eq!(pair["b"], "B");
    for key in ["min_separation", "t_min_separation", "activation_time"] {
        assert!(pair[key].is_number(), "{key}");
    }
    assert_eq!(pair["hit"], false);
    assert_eq!(pair["clearance_violation"], false);
    // B does not evade in case 7.
    assert_eq!(vehicles[1]["deflection_deg"], 0.0);
}

#[test]
fn activation_time_is_null_when_the_law_never_acts() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("apart.toml");
    std::fs::write(
        &file,
        r#"name = "far apart"
[[vehicle]]
name = "A"
radius = 1
position = [0, 0, 0]
velocity = [1, 0, 0]
gain = 1
[[vehicle]]
name = "B"
radius = 1
position = [0, 500, 0]
velocity = [1, 0, 0]
"#,
    )
    .unwrap();
    let out = evade(&["run", file.to_str().unwrap(), "--json", "--t-end", "2"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(v["case"].is_null());
    assert!(v["pairs"][0]["activation_time"].is_null());
}

fn assert_fails_cleanly(toml: &str, expect: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("bad.toml");
    std::fs::write(&file, toml).unwrap();
    let out_dir = dir.path().join("out");
    let out = evade(&[
        "run",
        file.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    for e in expect {
        assert!(err.contains(e), "stderr lacks {e:?}: {err}");
    }
    assert!(!out_dir.exists(), "partial output left behind");
}

const GOOD: &str = r#"name = "x"
[[vehicle]]
name = "A"
radius = 10
position = [0, -46, 0]
velocity = [0, 6, 0]
gain = 1
[[vehicle]]
name = "B"
radius = 10
position = [-46, 0, 0]
velocity = [6, 0, 0]
"#;

#[test]
fn bad_scenarios_fail_with_field_and_line_and_write_nothing() {
    assert_fails_cleanly(&GOOD.replace("gain = 1", "gian = 1"), &["gian", "line 7"]);
    assert_fails_cleanly(
        &GOOD.replace("radius = 10\nposition = [-46", "position = [-46"),
        &["radius"],
    );
    assert_fails_cleanly(
        &GOOD.replace(
            "radius = 10\nposition = [-46",
            "radius = -1\nposition = [-46",
        ),
        &["vehicle[1].radius", "line 10"],
    );
    assert_fails_cleanly(
        &format!("{GOOD}[simulation]\ndt = -0.1\n"),
        &["simulation.dt", "line 14"],
    );
    assert_fails_cleanly(
        &GOOD.replace("[0, 6, 0]", "[0, nan, 0]"),
        &["velocity", "finite"],
    );
    assert_fails_cleanly(
        &GOOD.replace("name = \"B\"", "name = \"A\""),
        &["vehicle[1].name", "line 9"],
    );
    assert_fails_cleanly("name = ", &["line 1"]);
}

#[test]
fn bad_command_line_values_fail() {
    assert!(!evade(&["run", "--case", "9"]).status.success());
    assert!(!evade(&["run", "--case", "1", "--dt", "0"]).status.success());
    assert!(!evade(&["run", "--case", "1", "--dt", "NaN"])
        .status
        .success());
    assert!(!evade(&["run", "/nonexistent/file.toml"]).status.success());
}

#[cfg(feature = "mavlink")]
#[test]
fn mavlink_profile_and_response_time_are_checked_by_name() {
    // Refused before any link is opened (the URL would listen otherwise).
    for (args, named) in [
        (&["--profile", "fast"][..], "--profile"),
        (&["--response-time", "-1"][..], "--response-time"),
        (&["--response-time", "NaN"][..], "--response-time"),
    ] {
        let mut all = vec![
            "mavlink",
            "--connect",
            "udpin:127.0.0.1:0",
            "--duration",
            "1",
        ];
        all.extend_from_slice(args);
        let out = evade(&all);
        assert!(!out.status.success(), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(named), "{args:?}: {err}");
    }
}

fn assert_csv(path: &Path, header_start: &str, min_rows: usize) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    assert!(
        lines.next().unwrap().starts_with(header_start),
        "{}",
        path.display()
    );
    assert!(lines.count() >= min_rows, "{}", path.display());
}

#[test]
fn paper_writes_every_case() {
    let dir = tempfile::tempdir().unwrap();
    let out = evade(&[
        "paper",
        "--out",
        dir.path().to_str().unwrap(),
        "--dt",
        "0.002",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let table = String::from_utf8(out.stdout).unwrap();
    assert!(table.contains("min sep"));
    let all: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(all.as_array().unwrap().len(), 8);
    for n in 1..=8 {
        let case = dir.path().join(format!("case{n}"));
        assert_csv(&case.join("vehicle_A.csv"), "t_s,x,y,z", 3000);
        assert_csv(&case.join("vehicle_B.csv"), "t_s,x,y,z", 3000);
        assert_csv(&case.join("pair_A_B.csv"), "t_s,rx", 3000);
        assert_csv(&case.join("pair_B_A.csv"), "t_s,rx", 3000);
        let s: Value =
            serde_json::from_str(&std::fs::read_to_string(case.join("summary.json")).unwrap())
                .unwrap();
        assert_eq!(s["case"], n);
        assert!(case.join("scenario.toml").exists());
        // No temporary files left.
        for e in std::fs::read_dir(&case).unwrap() {
            let name = e.unwrap().file_name().into_string().unwrap();
            assert!(!name.starts_with('.'), "{name}");
        }
    }
}

#[test]
fn swarm_json_has_exactly_the_summary_keys() {
    let out = evade(&["swarm", "--scene", "sphere", "--agents", "8", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let mut keys: Vec<&str> = v.as_object().unwrap().keys().map(|k| k.as_str()).collect();
    keys.sort();
    assert_eq!(
        keys,
        [
            "agents",
            "completion_time",
            "deepest_overlap",
            "inherited_overlap_pair_steps",
            "initial_overlaps",
            "mean_path_ratio",
            "method",
            "min_separation",
            "overlap_pair_steps",
            "overlap_pair_steps_deeper_10pct",
            "overlap_pair_steps_deeper_1pct",
            "step_time_us",
            "steps"
        ]
    );
    assert_eq!(v["agents"], 8);
    assert_eq!(v["method"], "cts");
    assert_eq!(v["overlap_pair_steps"], 0);
    assert!(v["completion_time"].is_number());
}

#[test]
fn swarm_both_methods_write_the_figure() {
    let dir = tempfile::tempdir().unwrap();
    let out = evade(&[
        "swarm",
        "--scene",
        "sphere",
        "--agents",
        "20",
        "--method",
        "both",
        "--json",
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v.as_array().unwrap().len(), 2);
    assert_eq!(v[1]["method"], "orca");
    let png = std::fs::read(dir.path().join("swarm.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    assert!(dir.path().join("swarm.svg").is_file());
}

#[test]
fn envelope_json_rows_and_chart() {
    let dir = tempfile::tempdir().unwrap();
    let out = evade(&[
        "envelope",
        "--preset",
        "fixed-wing",
        "--speeds",
        "20,60",
        "--json",
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let rows = v.as_array().unwrap();
    assert_eq!(rows.len(), 4);
    for r in rows {
        let mut keys: Vec<&str> = r.as_object().unwrap().keys().map(|k| k.as_str()).collect();
        keys.sort();
        assert_eq!(
            keys,
            ["closing_speed_mps", "geometry", "min_detection_range_m"]
        );
    }
    // Faster closing needs more range, head-on and crossing alike.
    let range = |speed: f64, g: &str| {
        rows.iter()
            .find(|r| r["closing_speed_mps"] == speed && r["geometry"] == g)
            .and_then(|r| r["min_detection_range_m"].as_f64())
            .unwrap()
    };
    assert!(range(60.0, "head-on") > range(20.0, "head-on"));
    assert!(range(60.0, "crossing-90") > range(20.0, "crossing-90"));
    assert!(dir.path().join("envelope.png").is_file());
    assert!(!evade(&["envelope", "--preset", "glider"]).status.success());
}

#[test]
fn campaign_json_and_figures() {
    let dir = tempfile::tempdir().unwrap();
    let out = evade(&[
        "campaign",
        "--encounters",
        "60",
        "--seed",
        "7",
        "--json",
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let methods = v["methods"].as_array().unwrap();
    let names: Vec<&str> = methods
        .iter()
        .map(|m| m["method"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        [
            "none",
            "cts",
            "cts-paper",
            "cts-coop",
            "orca",
            "vo",
            "potential-field",
            "cbf"
        ]
    );
    for m in methods {
        for key in [
            "encounters",
            "hits",
            "clearance_violations",
            "risk_ratio",
            "ci_low",
            "ci_high",
            "alert_rate",
            "induced_violations",
            "mean_deflection_deg",
        ] {
            assert!(!m[key].is_null(), "{} lacks {key}", m["method"]);
        }
        assert_eq!(m["encounters"], 60);
    }
    assert_eq!(methods[0]["risk_ratio"], 1.0);
    for f in [
        "encounters.csv",
        "summary.json",
        "campaign_outcome.png",
        "campaign_deflections.png",
        "campaign.html",
    ] {
        assert!(dir.path().join(f).is_file(), "{f} missing");
    }
}
