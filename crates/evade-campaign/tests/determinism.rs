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

/// The threads take encounters one by one and whichever completes a chunk
/// writes it: the chunks (their rows, byte ranges and checksums) and the
/// progress reports must still come in index order, as from one thread.
#[test]
fn chunks_completed_by_either_thread_are_written_in_index_order() {
    use evade_campaign::runner::CHUNKS_FILE;
    use std::sync::{Arc, Mutex};
    let mut c = common::small(23);
    c.sensor = SensorSettings::ideal(150.0);
    c.chunk = 3;
    let t = tempfile::tempdir().unwrap();
    let flown = |threads: usize| {
        let dir = t.path().join(format!("threads{threads}"));
        let told = Arc::new(Mutex::new(Vec::new()));
        let record = Arc::clone(&told);
        let rows = run(
            &c,
            &RunOptions {
                out_dir: Some(dir.clone()),
                threads: Some(threads),
                progress: Some(Arc::new(move |done, total| {
                    record.lock().unwrap().push((done, total));
                })),
                ..RunOptions::default()
            },
        )
        .unwrap();
        let indices: Vec<u64> = rows.iter().map(|r| r.index).collect();
        assert_eq!(indices, (0..23).collect::<Vec<u64>>());
        let told = told.lock().unwrap().clone();
        (
            std::fs::read(dir.join(ENCOUNTERS_CSV)).unwrap(),
            std::fs::read_to_string(dir.join(CHUNKS_FILE)).unwrap(),
            told,
        )
    };
    let (one_csv, one_chunks, one_told) = flown(1);
    let (two_csv, two_chunks, two_told) = flown(2);
    assert_eq!(one_csv, two_csv);
    assert_eq!(one_chunks, two_chunks);
    // ⌈23 / 3⌉ chunks, each starting where the last ended.
    let ranges: Vec<(u64, u64)> = two_chunks
        .lines()
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[0].parse().unwrap(), f[1].parse().unwrap())
        })
        .collect();
    assert_eq!(ranges.len(), 8);
    assert!(ranges.windows(2).all(|w| w[0].1 == w[1].0));
    assert_eq!(ranges.last().unwrap().1, two_csv.len() as u64);
    // Told first the rows already there (none), then after every chunk.
    let expected: Vec<(u64, u64)> = std::iter::once(0)
        .chain((1..=7).map(|k| 3 * k))
        .chain(std::iter::once(23))
        .map(|d| (d, 23))
        .collect();
    assert_eq!(one_told, expected);
    assert_eq!(two_told, expected);
}
