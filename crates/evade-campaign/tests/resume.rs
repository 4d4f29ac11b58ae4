//! A killed campaign leaves a valid partial file; resuming it verifies what it
//! reuses and gives the same final file as an uninterrupted run. Every way a
//! resume used to trust damaged or foreign results is refused.

mod common;
use evade_campaign::runner::{CHUNKS_FILE, ENCOUNTERS_CSV};
use evade_campaign::{merge_shards, run, RunError, RunOptions, Shard};
use std::path::Path;

fn opts(dir: &Path, resume: bool) -> RunOptions {
    RunOptions {
        out_dir: Some(dir.to_path_buf()),
        resume,
        threads: Some(2),
        ..RunOptions::default()
    }
}

fn refused(r: Result<Vec<evade_campaign::Row>, RunError>, what: &str) -> String {
    match r {
        Err(RunError::Resume { message, .. }) => {
            assert!(message.contains(what), "{message}");
            message
        }
        other => panic!("expected a refused resume ({what}), got {other:?}"),
    }
}

/// A kill leaves the rows of the last chunk without their checksum, or a
/// row cut short: both are flown again.
#[test]
fn resume_after_a_kill_equals_the_uninterrupted_run() {
    let c = common::small(40);
    let t = tempfile::tempdir().unwrap();
    let full_dir = t.path().join("full");
    let full_rows = run(&c, &opts(&full_dir, false)).unwrap();
    let full = std::fs::read(full_dir.join(ENCOUNTERS_CSV)).unwrap();
    let chunks = std::fs::read_to_string(full_dir.join(CHUNKS_FILE)).unwrap();
    for cut in [full.len() / 3, full.len() / 2 + 7, full.len() - 3] {
        let dir = t.path().join(format!("cut{cut}"));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::copy(full_dir.join("campaign.toml"), dir.join("campaign.toml")).unwrap();
        std::fs::copy(full_dir.join("shard.json"), dir.join("shard.json")).unwrap();
        std::fs::write(dir.join(ENCOUNTERS_CSV), &full[..cut]).unwrap();
        // The checksums of the chunks written before the kill.
        let kept: String = chunks
            .lines()
            .filter(|l| l.split(',').nth(1).unwrap().parse::<usize>().unwrap() <= cut)
            .map(|l| format!("{l}\n"))
            .collect();
        std::fs::write(dir.join(CHUNKS_FILE), kept).unwrap();
        let rows = run(&c, &opts(&dir, true)).unwrap();
        assert_eq!(rows, full_rows);
        assert_eq!(std::fs::read(dir.join(ENCOUNTERS_CSV)).unwrap(), full);
        assert_eq!(
            std::fs::read_to_string(dir.join(CHUNKS_FILE)).unwrap(),
            chunks
        );
    }
}

#[test]
fn resume_extends_a_shorter_campaign_and_refuses_another() {
    let t = tempfile::tempdir().unwrap();
    let short = common::small(20);
    let long = common::small(40);
    let full_dir = t.path().join("full");
    run(&long, &opts(&full_dir, false)).unwrap();
    let dir = t.path().join("grow");
    run(&short, &opts(&dir, false)).unwrap();
    run(&long, &opts(&dir, true)).unwrap();
    assert_eq!(
        std::fs::read(dir.join(ENCOUNTERS_CSV)).unwrap(),
        std::fs::read(full_dir.join(ENCOUNTERS_CSV)).unwrap()
    );
    let mut other = common::small(40);
    other.seed = 43;
    refused(run(&other, &opts(&dir, true)), "campaign differs");
}

#[test]
fn damaged_row_in_the_middle_is_refused() {
    let c = common::small(20);
    let t = tempfile::tempdir().unwrap();
    let dir = t.path().join("d");
    run(&c, &opts(&dir, false)).unwrap();
    let path = dir.join(ENCOUNTERS_CSV);
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines: Vec<&str> = text.lines().collect();
    lines[5] = "garbage";
    std::fs::write(&path, lines.join("\n") + "\n").unwrap();
    refused(run(&c, &opts(&dir, true)), "checksum");
}

/// Issue: flipping one `hit` from 0 to 1 changed the table silently.
#[test]
fn resume_refuses_an_edited_flag() {
    let c = common::small(20);
    let t = tempfile::tempdir().unwrap();
    let dir = t.path().join("d");
    run(&c, &opts(&dir, false)).unwrap();
    let path = dir.join(ENCOUNTERS_CSV);
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let mut f: Vec<String> = lines[3].split(',').map(String::from).collect();
    // Column 13 is none.hit.
    f[13] = if f[13] == "0" { "1".into() } else { "0".into() };
    lines[3] = f.join(",");
    std::fs::write(&path, lines.join("\n") + "\n").unwrap();
    refused(run(&c, &opts(&dir, true)), "checksum");
}

/// Issue: `NaN` in `min_separation` was accepted; and a consistently
/// rewritten file (checksums recomputed) must still be caught by flying
/// rows again.
#[test]
fn resume_refuses_nan_and_rows_that_do_not_fly_again() {
    let c = common::small(20);
    let t = tempfile::tempdir().unwrap();
    let dir = t.path().join("d");
    run(&c, &opts(&dir, false)).unwrap();
    let path = dir.join(ENCOUNTERS_CSV);
    let text = std::fs::read_to_string(&path).unwrap();
    let rewrite = |edit: &dyn Fn(&mut Vec<String>)| {
        let mut lines: Vec<String> = text.lines().map(String::from).collect();
        let mut f: Vec<String> = lines[1].split(',').map(String::from).collect();
        edit(&mut f);
        lines[1] = f.join(",");
        let body = lines.join("\n") + "\n";
        std::fs::write(&path, &body).unwrap();
        // Recompute one chunk record over everything after the header.
        let start = lines[0].len() + 1;
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for &b in &body.as_bytes()[start..] {
            h ^= b as u64;
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
        std::fs::write(
            dir.join(CHUNKS_FILE),
            format!("{start},{},{h:016x}\n", body.len()),
        )
        .unwrap();
    };
    // f[11] is none.min_separation.
    rewrite(&|f| f[11] = "NaN".into());
    refused(
        run(&c, &opts(&dir, true)),
        "min_separation is not a finite number",
    );
    rewrite(&|f| f[11] = "12345".into());
    refused(run(&c, &opts(&dir, true)), "flown again differs");
}

/// Issue: with `campaign.toml` deleted, `--resume --seed 2` mixed seeds and
/// relabelled the directory.
#[test]
fn resume_without_the_campaign_file_is_refused() {
    let c = common::small(20);
    let t = tempfile::tempdir().unwrap();
    let dir = t.path().join("d");
    run(&c, &opts(&dir, false)).unwrap();
    std::fs::remove_file(dir.join("campaign.toml")).unwrap();
    let mut other = common::small(20);
    other.seed = 2;
    refused(run(&other, &opts(&dir, true)), "campaign.toml is missing");
}

/// Issue: `--resume --encounters 100` on a finished 20,000-row directory
/// truncated it to 100 rows.
#[test]
fn resume_never_truncates() {
    let c = common::small(40);
    let t = tempfile::tempdir().unwrap();
    let dir = t.path().join("d");
    run(&c, &opts(&dir, false)).unwrap();
    let before = std::fs::read(dir.join(ENCOUNTERS_CSV)).unwrap();
    refused(
        run(&common::small(10), &opts(&dir, true)),
        "never truncated",
    );
    assert_eq!(std::fs::read(dir.join(ENCOUNTERS_CSV)).unwrap(), before);
}

/// Issue: `campaign` without `--resume` overwrote earlier results silently.
#[test]
fn a_new_campaign_does_not_overwrite_results_without_force() {
    let c = common::small(10);
    let t = tempfile::tempdir().unwrap();
    let dir = t.path().join("d");
    run(&c, &opts(&dir, false)).unwrap();
    refused(run(&c, &opts(&dir, false)), "--resume");
    let forced = RunOptions {
        force: true,
        ..opts(&dir, false)
    };
    assert_eq!(run(&c, &forced).unwrap().len(), 10);
}

/// Shards run apart and merged are the campaign run whole, row for row.
#[test]
fn shards_merge_into_the_whole_campaign() {
    let c = common::small(37);
    let t = tempfile::tempdir().unwrap();
    let whole = run(&c, &opts(&t.path().join("whole"), false)).unwrap();
    let dirs: Vec<_> = (0..3).map(|i| t.path().join(format!("s{i}"))).collect();
    for (i, d) in dirs.iter().enumerate() {
        let o = RunOptions {
            shard: Some(Shard {
                index: i as u64,
                count: 3,
            }),
            ..opts(d, false)
        };
        run(&c, &o).unwrap();
    }
    let (merged_campaign, rows) = merge_shards(&dirs).unwrap();
    assert_eq!(merged_campaign, c);
    assert_eq!(rows, whole);
    // A missing shard or a repeated one is refused.
    assert!(merge_shards(&dirs[..2]).is_err());
    assert!(merge_shards(&[dirs[0].clone(), dirs[0].clone(), dirs[2].clone()]).is_err());
}

/// A chunk whose checksum cannot be written (the disk full:
/// encounters.chunks is /dev/full, which takes the empty file the run
/// starts with and refuses every line after it) ends the run with an error
/// naming that file (it named encounters.csv), from whichever thread was
/// writing; nothing is
/// reported done after the failure, and the rows written without their
/// checksum are flown again by a resume, which then completes the run.
#[cfg(target_os = "linux")]
#[test]
fn regression_a_chunks_file_that_cannot_be_written_was_named_as_encounters_csv() {
    use std::sync::{Arc, Mutex};
    if !Path::new("/dev/full").exists() {
        return;
    }
    let mut c = common::small(40);
    c.chunk = 4;
    let t = tempfile::tempdir().unwrap();
    let dir = t.path().join("full");
    std::fs::create_dir_all(&dir).unwrap();
    std::os::unix::fs::symlink("/dev/full", dir.join(CHUNKS_FILE)).unwrap();
    let told = Arc::new(Mutex::new(Vec::new()));
    let record = Arc::clone(&told);
    let result = run(
        &c,
        &RunOptions {
            progress: Some(Arc::new(move |done, _| record.lock().unwrap().push(done))),
            ..opts(&dir, false)
        },
    );
    match result {
        Err(RunError::Io { path, .. }) => assert!(path.ends_with(CHUNKS_FILE), "{path:?}"),
        other => panic!("expected the chunks file to fail, got {other:?}"),
    }
    assert_eq!(*told.lock().unwrap(), vec![0]);
    // The first chunk's rows are in encounters.csv with no checksum.
    let csv = std::fs::read_to_string(dir.join(ENCOUNTERS_CSV)).unwrap();
    assert_eq!(csv.lines().count(), 1 + 4);
    // With a real file in its place, a resume flies them again and ends
    // where an uninterrupted run does.
    std::fs::remove_file(dir.join(CHUNKS_FILE)).unwrap();
    std::fs::write(dir.join(CHUNKS_FILE), "").unwrap();
    run(&c, &opts(&dir, true)).unwrap();
    let whole = t.path().join("whole");
    run(&c, &opts(&whole, false)).unwrap();
    assert_eq!(
        std::fs::read(dir.join(ENCOUNTERS_CSV)).unwrap(),
        std::fs::read(whole.join(ENCOUNTERS_CSV)).unwrap()
    );
}
