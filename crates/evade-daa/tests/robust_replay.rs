//! Closed-loop replays with the default options: the robust law under a
//! 0.5 g limit, speed-preserving actuation, rejoining the recording.

mod common;
use evade_daa::replay::G_MPS2;
use evade_daa::{closed_loop, read_daa_file, ReplayOptions};

fn robust(radius: f64) -> ReplayOptions {
    ReplayOptions {
        protected_radius_m: radius,
        ..ReplayOptions::default()
    }
}

#[test]
fn the_robust_law_clears_recorded_conflicts_within_half_a_g() {
    for (file, r) in [
        ("daidalus/H1.daa", 1219.2),
        ("mitll/1.txt", 152.4),
        ("mitll/2.txt", 152.4),
    ] {
        let e = read_daa_file(common::data_file(file)).unwrap();
        let c = closed_loop(&e, &robust(r), 0.05).unwrap();
        let d = &c.deviation;
        eprintln!(
            "{file}: recorded {:.1} m, flown {:.1} m, max accel {:.2} m/s², settled {:?}",
            c.recorded_min_separation_m,
            c.min_separation_m,
            d.max_acceleration_mps2,
            d.heading_settled_after_s
        );
        assert!(
            c.min_separation_m >= r.min(c.recorded_min_separation_m) - 0.5,
            "{file}"
        );
        // The limit holds (the recovery's tracking included), with the
        // RK4 sampling's slack.
        assert!(
            d.max_acceleration_mps2 <= 0.5 * G_MPS2 * (1.0 + 1e-6),
            "{file}: {d:?}"
        );
        if c.activation_time_s.is_some() {
            assert!(
                c.recorded_min_separation_m < r,
                "{file}: acted without a conflict"
            );
        }
        // Each MIT LL table's recovery settles: back within 2° of the
        // recorded heading within the recovery time after the last action
        // (H1's recording ends before its recovery can).
        if file.starts_with("mitll") && d.last_action_s.is_some() {
            let recovery = ReplayOptions::default().recovery_time_s.unwrap();
            let settled = d.heading_settled_after_s.expect("settles");
            assert!(settled <= recovery, "{file}: settled after {settled} s");
        }
    }
}
