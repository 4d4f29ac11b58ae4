//! `evade swarm`: many vehicles, the collision-threat law beside ORCA.

use anyhow::{bail, Result};
use evade_swarm::{
    random, run, sphere, sphere_n, Composition, CrowdBaseline, CtsParams, Method, OrcaParams,
};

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
    /// Method: `cts` (the collision-threat law), `orca`, `vo`,
    /// `potential-field`, or `both` (cts and orca on the same scene, one
    /// after the other in this process; `--json` then prints an array of the
    /// two objects).
    #[arg(long, default_value = "cts")]
    pub method: String,
    /// Multi-intruder rule of `cts`: `threat-sum` or `greatest-threat` (the paper's).
    #[arg(long, default_value = "threat-sum")]
    pub rule: String,
    /// Profile of the law in `cts`: `robust` (MODEL §9.1: time-based
    /// activation and the limit-aware plane; in a crowd its margin is zero
    /// and its hysteresis the crowd's own) or `paper`.
    #[arg(long, default_value = "robust")]
    pub profile: String,
    /// Seed of the random scene.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Stop after this many steps.
    #[arg(long, default_value_t = 20_000)]
    pub max_steps: u64,
    /// Print one JSON object with the summary metrics.
    #[arg(long)]
    pub json: bool,
    /// Write `swarm.json` (summaries) and the figure (3D trajectories,
    /// separation over time) into DIR.
    #[arg(long, value_name = "DIR")]
    pub out: Option<std::path::PathBuf>,
    /// Replace the --out directory even if it is not an earlier output of
    /// evade.
    #[arg(long)]
    pub force: bool,
}

/// Runs `evade swarm`.
pub fn swarm(args: SwarmArgs) -> Result<()> {
    let scene = match (args.scene.as_str(), args.agents) {
        ("sphere", None) | ("sphere", Some(812)) => sphere(),
        ("sphere", Some(n)) => sphere_n(n, 100.0),
        ("random", n) => random(n.unwrap_or(1000), args.seed),
        (s, _) => bail!("unknown scene {s:?}: use sphere or random"),
    };
    let Some(profile) = evade_sim::Profile::from_name(&args.profile) else {
        bail!(
            "--profile: unknown profile {:?}: use robust or paper",
            args.profile
        );
    };
    let cts = |rule: &str| -> Result<Method> {
        let mut p = CtsParams::new(match rule {
            "threat-sum" => Composition::ThreatSum,
            "greatest-threat" => Composition::GreatestThreat,
            r => bail!("unknown rule {r:?}: use threat-sum or greatest-threat"),
        });
        p.profile = profile;
        Ok(Method::Cts(p))
    };
    let methods = match args.method.as_str() {
        "cts" => vec![cts(&args.rule)?],
        "orca" => vec![Method::Orca(OrcaParams::default())],
        "vo" => vec![Method::Vo(CrowdBaseline::default())],
        "potential-field" => vec![Method::PotentialField(CrowdBaseline::default())],
        "both" => vec![cts(&args.rule)?, Method::Orca(OrcaParams::default())],
        m => {
            bail!("unknown method {m:?}: use cts, orca, vo, potential-field or both (cts and orca)")
        }
    };
    let options = evade_swarm::RunOptions {
        max_steps: args.max_steps,
        record_every: if args.out.is_some() { 8 } else { 0 },
    };
    let mut results = Vec::new();
    for m in methods {
        // evade-swarm reports no progress while it runs: the elapsed time.
        let progress = crate::progress::Progress::new(&format!("swarm {}", m.name()), 0);
        results.push(progress.watch(|| None, || run(&scene, m, &options)));
        progress.finish();
    }
    let summaries: Vec<_> = results.iter().map(|r| r.summary()).collect();
    if let Some(dir) = &args.out {
        let out = crate::output::output_dir(dir, args.force)?;
        crate::output::write_text(
            &out.path().join("swarm.json"),
            &serde_json::to_string_pretty(&summaries)?,
        )?;
        let refs: Vec<&_> = results.iter().collect();
        let stride = (scene.agents.len() / 60).max(1);
        evade_report::draw_swarm(out.path(), &refs, scene.dt, stride)?;
        let scenes: Vec<_> = results
            .iter()
            .map(evade_report::viewer::scene_of_swarm)
            .collect();
        evade_report::viewer::write_viewer(out.path(), &format!("{} scene", scene.name), &scenes)?;
        out.commit()?;
    }
    if args.json {
        if summaries.len() == 1 {
            crate::outln!("{}", serde_json::to_string(&summaries[0])?)?;
        } else {
            crate::outln!("{}", serde_json::to_string(&summaries)?)?;
        }
    } else {
        for (result, summary) in results.iter().zip(&summaries) {
            let done = summary
                .completion_time
                .map_or("not completed".to_string(), |t| format!("{t} s"));
            crate::outln!(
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
            )?;
        }
        if let Some(dir) = &args.out {
            eprintln!("wrote {}", dir.join("swarm.png").display());
        }
    }
    Ok(())
}
