//! Runs a scene under both methods and prints the two summaries.
//!
//! `cargo run --release -p evade-swarm --example compare -- [sphere|random|sphereN] [N] [max_steps]`

use evade_swarm::{random, run, sphere, sphere_n, CtsParams, Method, OrcaParams, RunOptions};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let scene = args.get(1).map(String::as_str).unwrap_or("sphere");
    let n: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(812);
    let max_steps: u64 = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(8000);
    let scene = match scene {
        "random" => random(n, 1),
        "sphereN" => sphere_n(n, 100.0),
        _ => sphere(),
    };
    let options = RunOptions {
        max_steps,
        record_every: 0,
    };
    let env = |k: &str, d: f64| {
        std::env::var(k)
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(d)
    };
    let mut p = CtsParams::default();
    p.gain = env("GAIN", p.gain);
    p.zone = env("ZONE", p.zone);
    p.sensing_range = p.zone;
    p.time_horizon = env("HORIZON", p.time_horizon);
    p.clearance = env("CLEAR", p.clearance);
    p.hold_steps = env("HOLD", p.hold_steps as f64) as u32;
    p.exit_margin = env("MARGIN", p.exit_margin);
    p.radial_gain = env("RADIAL", p.radial_gain);
    p.separation_gain = env("SEP", p.separation_gain);
    p.max_accel = env("ACC", p.max_accel);
    p.max_turn_rate = env("TURN", p.max_turn_rate);
    p.tracking_time_constant = env("TAU", p.tracking_time_constant);
    if env("GT", 0.0) > 0.0 {
        p.composition = evade_swarm::Composition::GreatestThreat;
    }
    let methods = if env("ORCA", 1.0) > 0.0 {
        vec![Method::Cts(p), Method::Orca(OrcaParams::default())]
    } else {
        vec![Method::Cts(p)]
    };
    for method in methods {
        let r = run(&scene, method, &options);
        if env("DEBUG", 0.0) > 0.0 {
            debug(&r);
        }
        let later = r
            .min_separation_series
            .iter()
            .skip(r.inherited_overlap_pair_steps as usize + 1)
            .fold(f64::INFINITY, |a, &b| a.min(b));
        println!(
            "  min separation once the initially overlapping pairs have separated: {later:.3}"
        );
        let worst = r.overlap_series.iter().max().copied().unwrap_or(0);
        println!(
            "{} steps={} done={:?} overlaps={} inherited={} (worst {worst}) min_sep={:.3} path={:.3} step_us={:.1}",
            r.method,
            r.steps,
            r.completion_time,
            r.overlap_pair_steps,
            r.inherited_overlap_pair_steps,
            r.min_separation,
            r.mean_path_ratio,
            r.step_time_us
        );
    }
}

#[allow(dead_code)]
fn debug(r: &evade_swarm::SwarmResult) {
    let (k, m) =
        r.min_separation_series
            .iter()
            .enumerate()
            .fold(
                (0, f64::INFINITY),
                |a, (k, &m)| if m < a.1 { (k, m) } else { a },
            );
    let first = r.overlap_series.iter().position(|&o| o > 0);
    let last = r.overlap_series.iter().rposition(|&o| o > 0);
    let av_max = r.avoiding_series.iter().max();
    println!("  min at state {k} = {m:.3}; overlaps first {first:?} last {last:?}; max avoiding {av_max:?}");
    for s in (0..r.min_separation_series.len()).step_by(200) {
        println!(
            "   t={:.0} min={:.2} ov={} av={}",
            s as f64 * 0.125,
            r.min_separation_series[s],
            r.overlap_series[s],
            r.avoiding_series.get(s).copied().unwrap_or(0)
        );
    }
}
