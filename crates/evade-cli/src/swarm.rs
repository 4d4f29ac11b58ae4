//! `evade swarm`: many vehicles, the collision-threat law beside ORCA.

use anyhow::{bail, Result};
use evade_swarm::{random, run, sphere, sphere_n, Composition, CtsParams, Method, OrcaParams};

/// Run a many-vehicle scene (RVO2-3D's Sphere, or a random dense airspace)
/// under the collision-threat law or ORCA and print its metrics.
#[derive(clap::Args, Debug)]
pub struct SwarmArgs {
    /// Scene: `sphere` (RVO2-3D's example, 812 agents) or `random`.
    #[arg(long, default_value = "sphere")]
    pub scene: String,
    /// Number of agents. Sphere: omit for the 812 of the example; any other
    /// N spreads N agents evenly on the sphere of radius 100. Random: default 1000.
    #[arg(long)]
    pub agents: Option<usize>,
    /// Method: `cts` (the collision-threat law) or `orca`.
    #[arg(long, default_value = "cts")]
    pub method: String,
    /// Multi-intruder rule of `cts`: `threat-sum` or `greatest-threat` (the paper's).
    #[arg(long, default_value = "threat-sum")]
    pub rule: String,
    /// Seed of the random scene.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Stop after this many steps.
    #[arg(long, default_value_t = 20_000)]
    pub max_steps: u64,
    /// Print one JSON object with the summary metrics.
    #[arg(long)]
    pub json: bool,
}

/// Runs `evade swarm`.
pub fn swarm(args: SwarmArgs) -> Result<()> {
    let scene = match (args.scene.as_str(), args.agents) {
        ("sphere", None) | ("sphere", Some(812)) => sphere(),
        ("sphere", Some(n)) => sphere_n(n, 100.0),
        ("random", n) => random(n.unwrap_or(1000), args.seed),
        (s, _) => bail!("unknown scene {s:?}: use sphere or random"),
    };
    let method = match args.method.as_str() {
        "cts" => Method::Cts(CtsParams::new(match args.rule.as_str() {
            "threat-sum" => Composition::ThreatSum,
            "greatest-threat" => Composition::GreatestThreat,
            r => bail!("unknown rule {r:?}: use threat-sum or greatest-threat"),
        })),
        "orca" => Method::Orca(OrcaParams::default()),
        m => bail!("unknown method {m:?}: use cts or orca"),
    };
    let options = evade_swarm::RunOptions {
        max_steps: args.max_steps,
        record_every: 0,
    };
    let result = run(&scene, method, &options);
    let summary = result.summary();
    if args.json {
        println!("{}", serde_json::to_string(&summary)?);
    } else {
        let done = summary
            .completion_time
            .map_or("not completed".to_string(), |t| format!("{t} s"));
        println!(
            "{} {} agents, {}: {} steps, completion {done}, {} overlapping pair-steps \
             ({} from the {} pairs overlapping at start), min separation {:.3}, \
             path ratio {:.3}, {:.1} µs/step",
            result.scene,
            summary.agents,
            summary.method,
            summary.steps,
            summary.overlap_pair_steps,
            result.inherited_overlap_pair_steps,
            result.initial_overlaps,
            result.min_separation,
            summary.mean_path_ratio,
            summary.step_time_us
        );
    }
    Ok(())
}
