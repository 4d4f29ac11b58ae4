//! `evade campaign`: a Monte Carlo safety campaign of every method on the
//! same seeded encounters.

use anyhow::{Context, Result};
use clap::Args;
use evade_campaign::report::{table, to_json, write_outputs};
use evade_campaign::{run, summarize, Campaign, RunOptions};
use std::path::PathBuf;
use std::time::Instant;

/// Options of `evade campaign`.
#[derive(Args)]
pub struct CampaignArgs {
    /// A campaign file (TOML); without one the built-in default campaign
    /// runs (see the evade-campaign README; `--print-default` shows it).
    #[arg(value_name = "FILE.toml")]
    pub file: Option<PathBuf>,
    /// Number of encounters (overrides the campaign's).
    #[arg(long, value_name = "N")]
    pub encounters: Option<u64>,
    /// Campaign seed (overrides the campaign's).
    #[arg(long, value_name = "S")]
    pub seed: Option<u64>,
    /// Output directory: encounters.csv (streamed), campaign.toml,
    /// summary.json, summary.csv, outcome_grid.csv, deflections.csv, and the
    /// figures (campaign_outcome, campaign_deflections) with campaign.html.
    #[arg(long, value_name = "DIR", default_value = "out/campaign")]
    pub out: PathBuf,
    /// Print exactly one JSON object with the metrics to stdout.
    #[arg(long)]
    pub json: bool,
    /// Write the data only, no figures or campaign.html.
    #[arg(long)]
    pub no_figures: bool,
    /// Worker threads (default: one per core), for the encounters, the
    /// summaries' bootstrap and the figures. Results do not depend on it.
    #[arg(long, value_name = "K")]
    pub threads: Option<usize>,
    /// Continue the encounters.csv already in the output directory (it is
    /// verified first: checksums, strict rows, a sample flown again).
    #[arg(long)]
    pub resume: bool,
    /// Start afresh over results already in the output directory.
    #[arg(long, conflicts_with = "resume")]
    pub force: bool,
    /// Fly only shard i of K (by encounter index; e.g. `--shard 0/4` in a
    /// batch job array); `evade merge` puts the K directories together.
    #[arg(long, value_name = "i/K")]
    pub shard: Option<String>,
    /// Print the built-in default campaign as TOML and exit.
    #[arg(long)]
    pub print_default: bool,
    /// Recorded encounters (.daa files, MIT LL tables) to fly: the first
    /// aircraft of each is the ownship, every other one an intruder. Without
    /// FILE.toml the built-in recorded campaign runs (aircraft-scale
    /// sensing, no generated encounters unless --encounters is given).
    #[arg(long, value_name = "FILE.daa", num_args = 1..)]
    pub recorded: Vec<PathBuf>,
    /// Protected radius of the recorded encounters, m (default 152.4 m =
    /// 500 ft; 1219.2 m = 4000 ft suits DAIDALUS encounters).
    #[arg(long, value_name = "M")]
    pub protected_radius: Option<f64>,
    /// Sensing: `onboard` (the sensor and tracker of the campaign's
    /// `[sensor]` table) or `ideal` (the true state within its range).
    #[arg(long, value_name = "MODEL")]
    pub sensor: Option<String>,
}

/// Runs `evade campaign`.
pub fn campaign(args: CampaignArgs) -> Result<()> {
    if args.print_default {
        crate::out!("{}", Campaign::default().to_toml())?;
        return Ok(());
    }
    let recorded: Vec<String> = args
        .recorded
        .iter()
        .map(|p| p.display().to_string())
        .collect();
    let mut c = match &args.file {
        Some(path) => {
            let text = std::fs::read_to_string(path)
                .with_context(|| format!("cannot read {}", path.display()))?;
            let mut c =
                Campaign::from_toml(&text).with_context(|| format!("{}", path.display()))?;
            c.recorded.files.extend(recorded);
            c
        }
        None if !recorded.is_empty() => Campaign::recorded_default(
            recorded,
            args.protected_radius
                .unwrap_or(evade_campaign::RecordedSettings::default().protected_radius),
        ),
        None => Campaign::default(),
    };
    if let Some(r) = args.protected_radius {
        c.recorded.protected_radius = r;
    }
    if let Some(m) = &args.sensor {
        c.sensor.model = match m.as_str() {
            "onboard" => evade_campaign::SensorModel::Onboard,
            "ideal" => evade_campaign::SensorModel::Ideal,
            _ => anyhow::bail!("--sensor: expected onboard or ideal, found {m:?}"),
        };
    }
    if let Some(n) = args.encounters {
        c.encounters = n;
    }
    if let Some(s) = args.seed {
        c.seed = s;
    }
    c.validate().context("campaign")?;
    let shard = args
        .shard
        .as_deref()
        .map(evade_campaign::Shard::parse)
        .transpose()
        .map_err(anyhow::Error::msg)?;
    let start = Instant::now();
    // The runner reports after every chunk; the CLI draws it (a bar on a
    // terminal, a line every few seconds off it). Recorded files hold a
    // number of pairs known only once read: then the runner's total.
    let progress = std::sync::Arc::new(crate::progress::Progress::new(
        "campaign",
        if c.recorded.files.is_empty() {
            shard.map_or(c.encounters, |s| {
                let (a, b) = s.range(c.encounters);
                b - a
            })
        } else {
            0
        },
    ));
    let shown = progress.clone();
    let rows = run(
        &c,
        &RunOptions {
            out_dir: Some(args.out.clone()),
            resume: args.resume,
            force: args.force,
            shard,
            threads: args.threads,
            progress: Some(std::sync::Arc::new(move |done, _total| shown.set(done))),
        },
    )?;
    progress.set(rows.len() as u64);
    progress.finish();
    let elapsed = start.elapsed().as_secs_f64();
    if let Some(s) = shard {
        eprintln!(
            "shard {}/{}: {} encounters in {elapsed:.1} s in {}; `evade merge` the {} shard directories for the summary",
            s.index,
            s.count,
            rows.len(),
            args.out.display(),
            s.count
        );
        return Ok(());
    }
    // The summaries' bootstrap and the figures on the threads asked for too.
    evade_campaign::runner::thread_pool(args.threads)?
        .install(|| report(&c, &rows, &args.out, args.no_figures, args.json, elapsed))
}

/// Options of `evade merge`.
#[derive(Args)]
pub struct MergeArgs {
    /// The K shard directories (`evade campaign --shard i/K --out DIR`).
    #[arg(value_name = "DIR", required = true, num_args = 1..)]
    pub shards: Vec<PathBuf>,
    /// Output directory of the merged campaign.
    #[arg(long, value_name = "DIR", default_value = "out/campaign")]
    pub out: PathBuf,
    /// Print exactly one JSON object with the metrics to stdout.
    #[arg(long)]
    pub json: bool,
    /// Write the data only, no figures or campaign.html.
    #[arg(long)]
    pub no_figures: bool,
    /// Replace the output directory if it holds other results.
    #[arg(long)]
    pub force: bool,
    /// Threads for the summaries' bootstrap and the figures (default: one
    /// per core). Results do not depend on it.
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
}

/// Runs `evade merge`: verifies the shards and writes the campaign they
/// make, as one unsharded run would have.
pub fn merge(args: MergeArgs) -> Result<()> {
    let start = Instant::now();
    let pool = evade_campaign::runner::thread_pool(args.threads)?;
    let (c, rows) = evade_campaign::merge_shards(&args.shards)?;
    if args
        .out
        .join(evade_campaign::runner::ENCOUNTERS_CSV)
        .exists()
        && !args.force
    {
        anyhow::bail!(
            "{} already holds results: choose another --out, or add --force",
            args.out.display()
        );
    }
    evade_campaign::write_results(&args.out, &c, &rows)?;
    pool.install(|| {
        report(
            &c,
            &rows,
            &args.out,
            args.no_figures,
            args.json,
            start.elapsed().as_secs_f64(),
        )
    })
}

/// The summaries, their files and figures, and the table or JSON.
fn report(
    c: &Campaign,
    rows: &[evade_campaign::Row],
    out: &std::path::Path,
    no_figures: bool,
    json: bool,
    elapsed: f64,
) -> Result<()> {
    let summaries = summarize(c, rows);
    write_outputs(out, c, rows, &summaries)
        .with_context(|| format!("cannot write into {}", out.display()))?;
    if !no_figures {
        evade_report::draw_campaign(out)?;
    }
    if json {
        crate::outln!("{}", to_json(c, &summaries))?;
    } else {
        crate::out!("{}", table(&summaries))?;
        eprintln!(
            "{} encounters × {} methods in {elapsed:.1} s; results in {}",
            rows.len(),
            summaries.len(),
            out.display()
        );
    }
    Ok(())
}
