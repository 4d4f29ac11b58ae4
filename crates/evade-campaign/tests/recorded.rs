//! Recorded encounters as campaign input: the DAIDALUS encounter H1 and two
//! MIT LL encounters.

use evade_campaign::runner::recorded_encounters;
use evade_campaign::{run, summarize, Campaign, Flyer, Method, RunOptions};

const H1: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/daidalus/H1.daa");
const LL1: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/mitll/1.txt");
const LL2: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/mitll/2.txt");

fn campaign(files: &[&str], protected_radius: f64) -> Campaign {
    let c = Campaign::recorded_default(
        files.iter().map(|s| s.to_string()).collect(),
        protected_radius,
    );
    c.validate().unwrap();
    c
}

/// The smallest recorded distance, sampled finely.
fn recorded_min(rec: &evade_campaign::RecordedEncounter) -> f64 {
    let n = ((rec.end - rec.start) / 0.001).ceil() as usize;
    (0..=n)
        .map(|k| {
            let t = rec.start + k as f64 * 0.001;
            (rec.own_at(t).0 - rec.intruder_at(t).0).length()
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn none_replays_the_recording_and_every_method_is_flown() {
    for (files, r) in [(&[H1][..], 1219.2), (&[LL1, LL2][..], 152.4)] {
        let c = campaign(files, r);
        let recs = recorded_encounters(&c).unwrap();
        assert_eq!(recs.len(), files.len());
        let flyer = Flyer::recorded(&c);
        for rec in &recs {
            let none = flyer.fly_recorded(rec, Method::None);
            let truth = recorded_min(rec);
            assert!(
                (none.min_separation - truth).abs() < 0.5,
                "{}: flown {} recorded {truth}",
                rec.file,
                none.min_separation
            );
            assert!(!none.alert);
            assert!(none.deflection_deg.is_finite());
        }
        let rows = run(&c, &RunOptions::default()).unwrap();
        assert_eq!(rows.len(), files.len());
        let s = summarize(&c, &rows);
        assert_eq!(s.len(), Method::ALL.len());
        for m in &s {
            assert_eq!(m.encounters, files.len() as u64);
            assert!(m.mean_deflection_deg.is_finite(), "{m:?}");
        }
        for row in &rows {
            for o in &row.outcomes {
                assert!(o.min_separation.is_finite() && o.ke_change.is_finite());
            }
        }
        eprintln!("{}", evade_campaign::report::table(&s));
    }
}

#[test]
fn the_paper_law_acts_on_recorded_conflicts_only() {
    for (file, r) in [(H1, 1219.2), (LL1, 152.4), (LL2, 152.4)] {
        let c = campaign(&[file], r);
        let rec = &recorded_encounters(&c).unwrap()[0];
        let flyer = Flyer::recorded(&c);
        let none = flyer.fly_recorded(rec, Method::None);
        let cts = flyer.fly_recorded(rec, Method::CtsPaper);
        // The robust law acts wherever the miss is within R + m (its margin
        // may make it act on a pass the paper's law leaves alone) and never
        // ends inside R where the recording does not.
        let robust = flyer.fly_recorded(rec, Method::Cts);
        if none.violation {
            assert!(robust.alert && robust.min_separation > none.min_separation);
        } else {
            assert!(!robust.violation, "{file}: {robust:?}");
            assert!(robust.min_separation >= none.min_separation - 1e-6 * r);
        }
        eprintln!(
            "{file}: recorded {:.1} m, cts {:.1} m (R = {r}), alert {}",
            none.min_separation, cts.min_separation, cts.alert
        );
        if none.violation {
            // A conflict in the recording: the law acts and gains
            // separation.
            assert!(cts.alert);
            assert!(cts.min_separation > none.min_separation);
        } else {
            // No conflict: the law stays idle and the ownship flies its
            // recording.
            assert!(!cts.alert);
            assert_eq!(cts.min_separation, none.min_separation);
        }
    }
}

#[test]
fn recorded_and_generated_encounters_together() {
    let mut c = campaign(&[LL1], 152.4);
    c.encounters = 3;
    let d = Campaign::default();
    // Generated encounters keep the multirotor settings' sensing range.
    c.sensor.range = d.sensor.range;
    c.sensor.period = d.sensor.period;
    c.sensor.latency = d.sensor.latency;
    c.cts.zone_radius = d.cts.zone_radius;
    c.methods = vec![Method::Cts];
    let t = tempfile::tempdir().unwrap();
    let rows = run(
        &c,
        &RunOptions {
            out_dir: Some(t.path().to_path_buf()),
            ..RunOptions::default()
        },
    )
    .unwrap();
    assert_eq!(rows.len(), 4);
    assert_eq!(rows[3].index, 3);
    let csv = std::fs::read_to_string(t.path().join("recorded.csv")).unwrap();
    assert!(csv.lines().nth(1).unwrap().starts_with("3,"), "{csv}");
}
