//! Crowd tests: no overlap in small crowds, thread-count independence,
//! recovery to every goal.

use evade_swarm::{
    random, run, sphere_n, Composition, CtsParams, Method, OrcaParams, RunOptions, Swarm,
    SwarmResult,
};

fn cts() -> Method {
    Method::Cts(CtsParams::default())
}

fn opts(max_steps: u64) -> RunOptions {
    RunOptions {
        max_steps,
        record_every: 0,
    }
}

fn no_overlap_on_sphere(n: usize, radius: f64, method: Method) -> SwarmResult {
    let scene = sphere_n(n, radius);
    let r = run(&scene, method, &opts(4000));
    assert_eq!(r.initial_overlaps, 0);
    assert_eq!(r.overlap_pair_steps, 0, "{n} agents: {r:?}");
    assert!(
        r.min_separation >= 3.0,
        "min separation {}",
        r.min_separation
    );
    assert!(r.completion_time.is_some(), "{n} agents did not all arrive");
    r
}

#[test]
fn no_overlap_8_on_a_sphere() {
    no_overlap_on_sphere(8, 20.0, cts());
    no_overlap_on_sphere(
        8,
        20.0,
        Method::Cts(CtsParams::new(Composition::GreatestThreat)),
    );
}

#[test]
fn no_overlap_50_on_a_sphere() {
    no_overlap_on_sphere(50, 30.0, cts());
    no_overlap_on_sphere(
        50,
        30.0,
        Method::Cts(CtsParams::new(Composition::GreatestThreat)),
    );
}

#[test]
fn recovery_reaches_every_goal() {
    for scene in [random(200, 11), sphere_n(100, 40.0)] {
        let r = run(&scene, cts(), &opts(4000));
        let t = r.completion_time.expect("every agent reaches its goal");
        // Straight-line time of the farthest agent at preferred speed 1,
        // less the arrival distance of two radii.
        let far = scene
            .agents
            .iter()
            .map(|a| (a.start - a.goal).length() - 3.0)
            .fold(0.0, f64::max);
        assert!(t >= far, "faster than the preferred speed allows");
        assert!(t < 2.0 * far + 20.0, "took {t} s for {far} units");
        assert_eq!(r.overlap_pair_steps, 0);
        assert!(r.mean_path_ratio >= 1.0);
        if scene.name == "sphere" {
            // All meet in the middle: avoidance was needed and was left again.
            assert!(r.avoiding_series.iter().any(|&a| a > 0));
        }
    }
}

#[test]
fn modes_switch_with_hysteresis() {
    // Two agents head-on: tracking → avoiding → tracking, and once back to
    // tracking an agent stays there (no chatter).
    use evade_core::DVec3;
    use evade_swarm::{AgentSpec, Scene, Swarm};
    let agent = |x: f64| AgentSpec {
        start: DVec3::new(x, 0.0, 0.0),
        goal: DVec3::new(-x, 0.0, 0.0),
        radius: 1.5,
        preferred_speed: 1.0,
        max_speed: 2.0,
    };
    let scene = Scene {
        name: "pair".into(),
        agents: vec![agent(-20.0), agent(20.0)],
        dt: 0.125,
        arrival_radii: 2.0,
    };
    let mut s = Swarm::new(&scene, cts());
    let mut modes = Vec::new();
    while !s.is_done() && s.steps() < 2000 {
        s.advance();
        modes.push(s.modes()[0].is_avoiding());
    }
    assert!(s.is_done());
    let switches = modes.windows(2).filter(|w| w[0] != w[1]).count();
    assert!(modes.iter().any(|&m| m), "never avoided");
    assert!(!modes.last().unwrap(), "ended avoiding");
    assert!(switches <= 4, "mode chatters: {switches} switches");
}

/// The raw bits of every recorded position.
fn bits(r: &SwarmResult) -> Vec<u64> {
    r.trajectories
        .frames
        .iter()
        .flatten()
        .flatten()
        .map(|x| x.to_bits())
        .collect()
}

fn threads<T: Send>(k: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(k)
        .build()
        .unwrap()
        .install(f)
}

#[test]
fn identical_with_one_and_two_threads() {
    let scene = random(300, 5);
    for method in [
        cts(),
        Method::Cts(CtsParams::new(Composition::GreatestThreat)),
        Method::Orca(OrcaParams::default()),
    ] {
        let o = RunOptions {
            max_steps: 300,
            record_every: 10,
        };
        let mut a = threads(1, || run(&scene, method, &o));
        let mut b = threads(2, || run(&scene, method, &o));
        a.step_time_us = 0.0;
        b.step_time_us = 0.0;
        // Bit-identical: compare the raw bits of every recorded position.
        assert_eq!(bits(&a), bits(&b), "{method:?}");
        assert_eq!(a, b);
    }
}

/// The agents are re-sorted by position for speed alone: through the
/// Sphere's crowded middle, where the crowd law sums many intruders, every
/// recorded position and every metric is the same to the bit whether they
/// are re-sorted every 16 steps, every 5, or never. (Each agent perceives
/// the others in the scene's order; in the engine's order, which the
/// re-sorting changes, the Sphere finished in 267.0 s when re-sorted
/// every 16 steps and in 272.6 s every 48.)
#[test]
fn regression_outputs_do_not_depend_on_the_reordering() {
    let scene = evade_swarm::sphere();
    let o = RunOptions {
        max_steps: 0,
        record_every: 25,
    };
    // The law and the potential field sum their intruders in the order
    // perceived: both fail without the scene's order (the field within
    // its first 300 steps). ORCA over 900 steps and the velocity obstacle
    // over 300 came out the same either way.
    let field = Method::PotentialField(evade_swarm::CrowdBaseline::default());
    for (method, steps) in [(cts(), 900), (field, 300)] {
        let o = RunOptions {
            max_steps: steps,
            ..o
        };
        let runs: Vec<SwarmResult> = [16, 5, 0]
            .into_iter()
            .map(|every| {
                let mut r = Swarm::new(&scene, method).reorder_every(every).run(&o);
                r.step_time_us = 0.0;
                r
            })
            .collect();
        assert!(runs[0].steps == steps && runs[0].trajectories.frames.len() > 10);
        for r in &runs[1..] {
            assert!(
                bits(r) == bits(&runs[0]),
                "{method:?}: the positions differ"
            );
            assert_eq!(r, &runs[0], "{method:?}");
        }
    }
}

/// RVO2-3D's Sphere, 812 agents, the whole run: the three pairs the
/// construction starts overlapping are the only overlaps (the law makes
/// none of its own), and the summary says so.
#[test]
fn sphere_812_overlaps_only_its_initial_pairs() {
    let r = run(&evade_swarm::sphere(), cts(), &opts(4000));
    assert!(r.completion_time.is_some(), "did not complete");
    assert_eq!(r.initial_overlaps, 3);
    assert!(r.inherited_overlap_pair_steps >= 3);
    assert_eq!(r.overlap_pair_steps, r.inherited_overlap_pair_steps);
    assert_eq!(r.deepest_overlap, 0.0);
    assert_eq!(r.overlap_pair_steps_deeper_1pct, 0);
    assert_eq!(r.overlap_pair_steps_deeper_10pct, 0);
    let s = serde_json::to_value(r.summary()).unwrap();
    for key in [
        "initial_overlaps",
        "inherited_overlap_pair_steps",
        "deepest_overlap",
        "overlap_pair_steps_deeper_1pct",
        "overlap_pair_steps_deeper_10pct",
    ] {
        assert!(s.get(key).is_some(), "summary lacks {key}");
    }
    assert_eq!(s["initial_overlaps"], 3);
}

/// ORCA on the same scene grazes: many overlap pair-steps, none deeper
/// than 10 % of the radii sum; the depth counts are nested.
#[test]
fn orca_overlaps_are_counted_by_depth() {
    let r = run(
        &evade_swarm::sphere(),
        Method::Orca(OrcaParams::default()),
        &opts(600),
    );
    let new = r.overlap_pair_steps - r.inherited_overlap_pair_steps;
    assert!(new > 0);
    assert!(r.overlap_pair_steps_deeper_1pct <= new);
    assert!(r.overlap_pair_steps_deeper_10pct <= r.overlap_pair_steps_deeper_1pct);
    assert!(r.deepest_overlap > 0.0 && r.deepest_overlap < 1.0);
    assert_eq!(
        r.deepest_overlap > 0.1,
        r.overlap_pair_steps_deeper_10pct > 0
    );
    assert_eq!(
        r.deepest_overlap > 0.01,
        r.overlap_pair_steps_deeper_1pct > 0
    );
}

/// The agents are re-ordered by position every few steps inside the
/// engine; every output stays in the scene's order: recorded at every
/// step, no agent moves farther than its largest speed allows.
#[test]
fn outputs_keep_the_scene_order_across_reorderings() {
    let scene = random(400, 9);
    let o = RunOptions {
        max_steps: 5 * evade_swarm::sim::REORDER_EVERY,
        record_every: 1,
    };
    let r = run(&scene, cts(), &o);
    let first = &r.trajectories.frames[0];
    for (k, a) in scene.agents.iter().enumerate() {
        assert_eq!(first[k], a.start.to_array());
    }
    for w in r.trajectories.frames.windows(2) {
        for (k, a) in scene.agents.iter().enumerate() {
            let step = evade_core::DVec3::from(w[1][k]) - evade_core::DVec3::from(w[0][k]);
            assert!(
                step.length() <= a.max_speed * scene.dt + 1e-9,
                "agent {k} jumped"
            );
        }
    }
    assert_eq!(r.goals[0], scene.agents[0].goal.to_array());
}
