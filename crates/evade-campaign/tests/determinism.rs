//! Identical output with 1 and 2 threads and across reruns.

mod common;
use evade_campaign::report::{summarize, to_json};
use evade_campaign::runner::ENCOUNTERS_CSV;
use evade_campaign::{run, RunOptions};

fn run_in(dir: &std::path::Path, threads: usize) -> (Vec<u8>, String) {
    let c = common::small(48);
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

#[test]
fn one_and_two_threads_and_reruns_agree_bit_for_bit() {
    let t = tempfile::tempdir().unwrap();
    let (a_csv, a_json) = run_in(&t.path().join("one"), 1);
    let (b_csv, b_json) = run_in(&t.path().join("two"), 2);
    let (c_csv, c_json) = run_in(&t.path().join("again"), 2);
    assert_eq!(a_csv, b_csv);
    assert_eq!(a_json, b_json);
    assert_eq!(b_csv, c_csv);
    assert_eq!(b_json, c_json);
    // 48 rows and a header.
    assert_eq!(a_csv.iter().filter(|&&x| x == b'\n').count(), 49);
}
