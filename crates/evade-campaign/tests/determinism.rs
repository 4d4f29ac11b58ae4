//! Identical output with 1 and 2 threads and across reruns.

mod common;
use evade_campaign::report::{summarize, to_json};
use evade_campaign::runner::ENCOUNTERS_CSV;
use evade_campaign::{run, Campaign, RunOptions, SensorSettings};

fn run_in(c: &Campaign, dir: &std::path::Path, threads: usize) -> (Vec<u8>, String) {
    let c = c.clone();
    let rows = run(
        &c,
        &RunOptions {
            out_dir: Some(dir.to_path_buf()),
            threads: Some(threads),
            ..RunOptions::default()
        },
    )
    .unwrap();
    let json = to_json(&c, &summarize(&c, &rows)).to_string();
    (std::fs::read(dir.join(ENCOUNTERS_CSV)).unwrap(), json)
}

fn agree(c: &Campaign) {
    let t = tempfile::tempdir().unwrap();
    let (a_csv, a_json) = run_in(c, &t.path().join("one"), 1);
    let (b_csv, b_json) = run_in(c, &t.path().join("two"), 2);
    let (c_csv, c_json) = run_in(c, &t.path().join("again"), 2);
    assert_eq!(a_csv, b_csv);
    assert_eq!(a_json, b_json);
    assert_eq!(b_csv, c_csv);
    assert_eq!(b_json, c_json);
    // The rows and a header.
    assert_eq!(
        a_csv.iter().filter(|&&x| x == b'\n').count() as u64,
        c.encounters + 1
    );
}

#[test]
fn one_and_two_threads_and_reruns_agree_bit_for_bit_with_sensing() {
    // The default: the onboard sensor and tracker, noise per encounter.
    let c = common::small(48);
    assert!(c.sensor.spec().is_some());
    agree(&c);
}

#[test]
fn one_and_two_threads_agree_with_a_narrow_noisy_sensor() {
    let mut c = common::small(32);
    c.sensor.fov_half_angle_deg = 60.0;
    c.sensor.range_std = 3.0;
    c.sensor.bearing_std_deg = 4.0;
    c.sensor.elevation_std_deg = 4.0;
    c.sensor.dropout = 0.3;
    c.sensor.latency = 0.2;
    agree(&c);
}

#[test]
fn one_and_two_threads_and_reruns_agree_bit_for_bit_with_ideal_sensing() {
    let mut c = common::small(48);
    c.sensor = SensorSettings::ideal(150.0);
    agree(&c);
}
