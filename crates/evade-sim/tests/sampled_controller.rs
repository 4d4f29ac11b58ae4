//! The sampled controller: the law evaluated every control period and held.

use evade_sim::{paper, simulate, ControllerTiming};

#[test]
fn held_commands_are_piecewise_constant_and_still_avoid() {
    let mut s = paper::case(7).unwrap();
    s.sim.controller = ControllerTiming::Sampled { period_s: 0.05 };
    let run = simulate(&s).unwrap();
    let a = &run.vehicle_series[0];
    // Samples every 0.01 s: within each 0.05 s period the command is one value.
    let mut changes_inside_period = 0;
    for w in a.windows(2) {
        let same_period = (w[0].t / 0.05 + 1e-9).floor() == (w[1].t / 0.05 + 1e-9).floor();
        if same_period && w[0].acceleration != w[1].acceleration {
            changes_inside_period += 1;
        }
    }
    assert_eq!(changes_inside_period, 0);
    assert!(a.iter().any(|x| x.rate > 0.0));
    let p = &run.pairs[0];
    assert!(!p.hit);
    // A held command reacts late: it may graze a little deeper than the
    // continuous law, but stays well clear of a hit.
    assert!(p.min_separation > 24.0, "{}", p.min_separation);
}

#[test]
fn shorter_control_periods_approach_the_continuous_law() {
    let reference = simulate(&paper::case(1).unwrap()).unwrap().vehicles[0].deflection_deg;
    let mut errors = Vec::new();
    for period in [0.1, 0.02, 0.004] {
        let mut s = paper::case(1).unwrap();
        s.sim.controller = ControllerTiming::Sampled { period_s: period };
        let d = simulate(&s).unwrap().vehicles[0].deflection_deg;
        errors.push((d - reference).abs());
    }
    assert!(errors[0] > errors[1] && errors[1] > errors[2], "{errors:?}");
    assert!(errors[2] < 0.5, "{errors:?}");
}
