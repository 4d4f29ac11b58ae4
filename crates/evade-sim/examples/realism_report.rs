//! The numbers of the realism note: the detection-range envelope of both
//! presets at 20 and 60 m/s, and the paper's eight cases under the
//! multirotor's limits (the paper's units read as metres and m/s).
//!
//! `cargo run -p evade-sim --release --example realism_report`

use evade_sim::envelope::{min_detection_range, EnvelopeConfig, Geometry};
use evade_sim::{paper, simulate, Preset};

fn main() {
    println!("minimum detection range, m (defaults of EnvelopeConfig::for_preset)");
    println!(
        "{:<12} {:<12} {:>8} {:>10}",
        "preset", "geometry", "V m/s", "range m"
    );
    for preset in Preset::ALL {
        let config = EnvelopeConfig::for_preset(preset);
        for g in Geometry::ALL {
            for v in [20.0, 60.0] {
                let r = min_detection_range(&config, g, v)
                    .map(|r| format!("{r:.1}"))
                    .unwrap_or_else(|| "-".into());
                println!("{:<12} {:<12} {:>8} {:>10}", preset.name(), g.name(), v, r);
            }
        }
    }
    println!();
    println!("paper cases: ideal vehicle vs multirotor limits (units read as m, m/s)");
    println!(
        "{:<4} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>5} {:>9}",
        "case",
        "minsep",
        "minsep_L",
        "defl_A",
        "defl_A_L",
        "maxacc",
        "maxacc_L",
        "hit_L",
        "sat_s_L"
    );
    for (n, ideal) in paper::cases() {
        let mut limited = ideal.clone();
        for v in &mut limited.vehicles {
            if v.gain > 0.0 {
                v.limits = Some(Preset::Multirotor.limits());
            }
        }
        let a = simulate(&ideal).unwrap();
        let b = simulate(&limited).unwrap();
        let max_acc = |r: &evade_sim::Run| {
            r.vehicle_series[0]
                .iter()
                .map(|s| s.acceleration.length())
                .fold(0.0, f64::max)
        };
        println!(
            "{:<4} {:>9.3} {:>9.3} {:>9.3} {:>9.3} {:>9.3} {:>9.3} {:>5} {:>9.3}",
            n,
            a.pairs[0].min_separation,
            b.pairs[0].min_separation,
            a.vehicles[0].deflection_deg,
            b.vehicles[0].deflection_deg,
            max_acc(&a),
            max_acc(&b),
            if b.pairs[0].hit { "yes" } else { "no" },
            b.vehicles[0].saturated_time_s,
        );
    }
}
