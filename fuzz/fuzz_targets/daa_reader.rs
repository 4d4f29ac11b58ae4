//! The `.daa` reader: any bytes are an encounter or an error naming a line,
//! never a panic. An accepted encounter goes through everything the replay
//! does with it (local frames under every wind and timing option, DAIDALUS
//! metrics, the open-loop law, velocity consistency, the writer), and its
//! numbers stay finite: the reader's bounds keep infinities and NaN out.
#![no_main]

use evade_daa::{
    parse_daa, parse_daa_bytes, replay_with, to_daa_string, IntruderTiming, ReplayOptions,
    StepOptions, VelocityFit, Wind, WindSetting,
};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let enc = match parse_daa_bytes(data) {
        Ok(enc) => enc,
        Err(e) => {
            assert!(
                e.to_string().starts_with(&format!("line {}", e.line())),
                "{e}"
            );
            return;
        }
    };
    let winds = [
        WindSetting::FromFile,
        WindSetting::Calm,
        WindSetting::Fixed(Wind::from_direction(1.0, 30.0)),
    ];
    let timings = [IntruderTiming::Exact, IntruderTiming::default()];
    for wind in winds {
        for intruder_timing in timings {
            let o = StepOptions {
                wind,
                intruder_timing,
            };
            let _ = enc.check_pairs(&o);
            let _ = enc.unused_columns(&o);
            for r in enc.daidalus_rows_with(&o) {
                let m = r.metrics;
                assert!(
                    m.relative_position_m.is_finite() && m.relative_velocity_mps.is_finite(),
                    "{r:?}"
                );
                assert!(!m.tcpa_s.is_nan() && !m.dcpa_m.is_nan(), "{r:?}");
            }
        }
    }
    let options = ReplayOptions {
        protected_radius_m: 1219.2,
        law: evade_core::LawOptions::with_gain(1.0, 0.0),
        recovery_time_s: Some(5.0),
        ..ReplayOptions::default()
    };
    let _ = replay_with(&enc, &options, &StepOptions::default());
    let fit = VelocityFit::default();
    for t in &enc.aircraft {
        let _ = t.velocity_disagreement();
        for v in t.position_velocities(&fit) {
            assert!(!v.is_nan(), "{}", t.name);
        }
        if let (Some(a), Some(b)) = (t.states.first(), t.states.last()) {
            for k in 0..=4 {
                let time = a.time_s + (b.time_s - a.time_s) * k as f64 / 4.0;
                if let Some((p, v, acc)) = t.fitted_kinematics(time, &fit) {
                    assert!(!(p.is_nan() || v.is_nan() || acc.is_nan()), "{}", t.name);
                }
            }
        }
    }
    // What is accepted writes back (world frame, SI) and reads back with the
    // same aircraft and states.
    if let Ok(text) = to_daa_string(&enc.aircraft) {
        let back = parse_daa(&text).expect("a written file reads back");
        let n = |e: &evade_daa::Encounter| e.aircraft.iter().map(|t| t.states.len()).sum::<usize>();
        assert_eq!(n(&back), n(&enc));
    }
});
