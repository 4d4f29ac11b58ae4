//! The input audit's findings, one test each (numbered as the audit
//! numbered them): every bad input gives a clear error naming the field,
//! line or option, a non-zero exit and nothing written; memory and time are
//! refused up front with an estimate.

use std::path::Path;
use std::process::{Command, Output};
use std::time::{Duration, Instant};

fn evade(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_evade"))
        .args(args)
        .output()
        .expect("the evade binary runs")
}

fn fails_with(o: &Output, what: &[&str]) {
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{e}");
    for w in what {
        assert!(e.contains(w), "expected {w:?} in: {e}");
    }
    assert!(!e.contains("panicked"), "{e}");
}

const TWO: &str = "name = \"two\"\n[[vehicle]]\nname = \"A\"\nradius = 10\nposition = [0, -46, 0]\nvelocity = [0, 6, 0]\ngain = 1\n[[vehicle]]\nname = \"B\"\nradius = 10\nposition = [-46, 0, 0]\nvelocity = [6, 0, 0]\n";

fn file(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_string_lossy().into_owned()
}

/// Finding 1: `t_end = 1e6` aborted after 70 s on a 2.7 GB allocation; 3,000
/// vehicles ran out of memory. Both are refused at once with the estimate.
#[test]
fn finding_1_memory_is_estimated_and_refused_up_front() {
    let t = tempfile::tempdir().unwrap();
    let long = file(
        t.path(),
        "long.toml",
        &format!("{TWO}[simulation]\nt_end = 1e6\n"),
    );
    let start = Instant::now();
    let o = evade(&["run", &long, "--json"]);
    fails_with(
        &o,
        &["simulation.sample_period", "GiB", "raise sample_period"],
    );
    assert!(start.elapsed() < Duration::from_secs(10));
    let mut many = String::from("name = \"crowd\"\n[simulation]\nt_end = 1\n");
    for k in 0..3000 {
        many += &format!(
            "[[vehicle]]\nname = \"v{k}\"\nradius = 1\nposition = [{}, {}, 0]\nvelocity = [1, 0, 0]\n",
            (k % 100) * 10,
            (k / 100) * 10
        );
    }
    let crowd = file(t.path(), "crowd.toml", &many);
    let start = Instant::now();
    fails_with(
        &evade(&["run", &crowd, "--json"]),
        &["GiB", "3000 vehicles"],
    );
    assert!(start.elapsed() < Duration::from_secs(20));
}

/// Finding 2: finite but absurd values gave NaN or null with exit 0.
#[test]
fn finding_2_absurd_values_are_refused() {
    let t = tempfile::tempdir().unwrap();
    let far = file(
        t.path(),
        "far.toml",
        &TWO.replace("[0, -46, 0]", "[1e200, 0, 0]"),
    );
    fails_with(
        &evade(&["run", &far, "--json"]),
        &["vehicle[0].position", "line 5"],
    );
    let fast = file(
        t.path(),
        "fast.toml",
        &TWO.replace("[0, 6, 0]", "[1e155, 0, 0]"),
    );
    fails_with(
        &evade(&["run", &fast, "--json"]),
        &["vehicle[0].velocity", "line 6"],
    );
}

/// Finding 3: closed-loop replay of one aircraft, or of aircraft never
/// recorded together, printed `inf m` with exit 0.
#[test]
fn finding_3_closed_loop_needs_an_intruder_at_common_times() {
    let t = tempfile::tempdir().unwrap();
    let one = file(
        t.path(),
        "one.daa",
        "NAME sx sy sz vx vy vz time\nA 0 0 0 1 0 0 0\nA 1 0 0 1 0 0 1\n",
    );
    fails_with(
        &evade(&["replay", &one, "--closed-loop"]),
        &["one aircraft only"],
    );
    let apart = file(
        t.path(),
        "apart.daa",
        "NAME sx sy sz vx vy vz time\nA 0 0 0 1 0 0 0\nA 1 0 0 1 0 0 1\nB 5 0 0 -1 0 0 50\nB 4 0 0 -1 0 0 60\n",
    );
    fails_with(
        &evade(&["replay", &apart, "--closed-loop"]),
        &["no intruder has a state"],
    );
}

/// Finding 4: closed-loop replay hung on long spans and tiny steps; bad
/// steps silently became 0.1 s.
#[test]
fn finding_4_closed_loop_steps_are_bounded_and_checked() {
    let t = tempfile::tempdir().unwrap();
    let long = file(
        t.path(),
        "long.daa",
        "NAME sx sy sz vx vy vz time\nA 0 0 0 1 0 0 0\nA 1 0 0 1 0 0 1e7\nB 5 0 0 -1 0 0 0\nB 4 0 0 -1 0 0 1e7\n",
    );
    let start = Instant::now();
    fails_with(
        &evade(&["replay", &long, "--closed-loop"]),
        &["steps", "--dt"],
    );
    let h1 = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/daidalus/H1.daa");
    fails_with(
        &evade(&["replay", h1, "--closed-loop", "--dt", "1e-300"]),
        &["steps"],
    );
    for bad in ["0", "nan", "inf", "-1"] {
        fails_with(
            &evade(&["replay", h1, "--closed-loop", "--dt", bad]),
            &["--dt"],
        );
    }
    assert!(start.elapsed() < Duration::from_secs(20));
}

/// Finding 9: messages that did not name the option or said their cause
/// twice; negative values read as unknown flags; runs of zero steps and
/// overlapping starts without a word; `--threads 100000`.
#[test]
fn finding_9_messages_name_the_option_once() {
    let o = evade(&["replay", "no-such-file.daa"]);
    fails_with(&o, &["no-such-file.daa"]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(e.matches("No such file").count(), 1, "{e}");
    let h1 = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/daidalus/H1.daa");
    fails_with(&evade(&["replay", h1, "--gain", "nan"]), &["--gain"]);
    fails_with(&evade(&["replay", h1, "--gain", "-1"]), &["--gain", "-1"]);
    fails_with(
        &evade(&["run", "--case", "1", "--dt", "-1"]),
        &["--dt", "-1"],
    );
    fails_with(
        &evade(&["run", "--case", "1", "--dt", "40"]),
        &["simulation.dt", "no step"],
    );
    let t = tempfile::tempdir().unwrap();
    let overlap = file(
        t.path(),
        "o.toml",
        &TWO.replace("[-46, 0, 0]", "[0, -40, 0]"),
    );
    fails_with(
        &evade(&["run", &overlap, "--json"]),
        &["vehicle[1].position", "collision"],
    );
    let start = Instant::now();
    fails_with(
        &evade(&[
            "campaign",
            "--encounters",
            "3",
            "--threads",
            "100000",
            "--out",
            t.path().join("c").to_str().unwrap(),
        ]),
        &["--threads 100000"],
    );
    assert!(start.elapsed() < Duration::from_secs(10));
}
