//! The scenario files shipped under `scenarios/` parse, and the paper's
//! files are exactly the built-in cases.

use evade_sim::{paper, simulate, Scenario};
use std::path::PathBuf;

fn scenarios_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios")
}

#[test]
fn paper_files_equal_the_built_in_cases() {
    for n in 1..=paper::CASE_COUNT {
        let path = scenarios_dir().join(format!("paper/case{n}.toml"));
        let text = std::fs::read_to_string(&path).unwrap();
        let file = Scenario::from_toml(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert_eq!(file, paper::case(n).unwrap(), "case {n}");
    }
}

#[test]
fn the_commented_example_parses_and_runs() {
    let text = std::fs::read_to_string(scenarios_dir().join("example.toml")).unwrap();
    let mut s = Scenario::from_toml(&text).unwrap();
    assert_eq!(s.vehicles.len(), 2);
    s.sim.dt = 0.01;
    let run = simulate(&s).unwrap();
    assert!(!run.pairs[0].hit);
}
