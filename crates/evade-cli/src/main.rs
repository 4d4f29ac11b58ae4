//! `evade`: reproduce the paper's cases, run scenario files, write metrics and
//! time series (and figures, with the plotting crate).

mod campaign;
mod envelope;
#[cfg(feature = "mavlink")]
mod mavlink;
mod output;
mod plot;
mod progress;
mod replay;
mod run;
mod swarm;

use anyhow::Result;
use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};
use std::process::ExitCode;

/// Three-dimensional collision avoidance for UAVs with the kinematic
/// collision-threat model.
#[derive(Parser)]
#[command(name = "evade", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// List the paper's built-in cases (or print one as a scenario file).
    Cases {
        /// Print case N as TOML, to start a scenario of your own from it.
        #[arg(long, value_name = "N")]
        toml: Option<usize>,
    },
    /// Run one scenario: a built-in case or a TOML file.
    Run(run::RunArgs),
    /// Run all eight paper cases, print the summary table and write every
    /// case's outputs (the main job).
    Paper(run::PaperArgs),
    /// Replay a recorded encounter (.daa): DAIDALUS-comparable quantities
    /// beside our threat assessment and command, per step and intruder.
    Replay(replay::ReplayArgs),
    /// Redraw the figures and report of a saved run (or `paper` directory)
    /// from its CSV files, without simulating again.
    Plot(plot::PlotArgs),
    /// Many vehicles: the Sphere scene of RVO2-3D or a random dense
    /// airspace, with our law or ORCA.
    Swarm(swarm::SwarmArgs),
    /// Minimum detection range that still avoids a head-on and a 90°
    /// crossing intruder, by closing speed, under a preset's vehicle limits.
    Envelope(envelope::EnvelopeArgs),
    /// Monte Carlo safety campaign: sampled encounters, our law (cts: its
    /// robust profile; cts-paper; cts-coop) against baselines (none, orca,
    /// vo, potential-field, cbf), risk ratio, alert rate, induced risk.
    Campaign(campaign::CampaignArgs),
    /// Merge the shard directories of a campaign run in parts
    /// (`evade campaign --shard i/K`) into the campaign they make.
    Merge(campaign::MergeArgs),
    /// Real-time MAVLink companion for ArduPilot and PX4: tracks ADS-B and
    /// sensor traffic, runs the law at a fixed rate and flies the vehicle in
    /// its guided mode while avoiding, then gives it back.
    #[cfg(feature = "mavlink")]
    Mavlink(mavlink::MavlinkArgs),
}

/// Restores the default action of SIGPIPE, so `evade … | head` ends quietly
/// like any other Unix tool instead of failing on a closed pipe.
#[allow(unsafe_code)] // one libc call, see the SAFETY note
fn quiet_broken_pipe() {
    #[cfg(unix)]
    // SAFETY: setting a signal's disposition to its default at start-up, before
    // any thread exists, has no memory-safety preconditions.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

fn main() -> ExitCode {
    quiet_broken_pipe();
    let cli = match Cli::from_arg_matches(&negative_numbers(Cli::command()).get_matches()) {
        Ok(cli) => cli,
        Err(e) => e.exit(),
    };
    let result: Result<()> = match cli.command {
        Command::Cases { toml } => run::cases(toml),
        Command::Run(args) => run::run(args),
        Command::Paper(args) => run::paper(args),
        Command::Replay(args) => replay::run(args),
        Command::Plot(args) => plot::plot(args),
        Command::Swarm(args) => swarm::swarm(args),
        Command::Envelope(args) => envelope::envelope(args),
        Command::Campaign(args) => campaign::campaign(args),
        Command::Merge(args) => campaign::merge(args),
        #[cfg(feature = "mavlink")]
        Command::Mavlink(args) => mavlink::mavlink(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", message(&e));
            ExitCode::FAILURE
        }
    }
}

/// Every option that takes a value accepts a negative number as its value
/// (`--gain -1` is then refused by the option's own check, which names it,
/// instead of being read as an unknown flag).
fn negative_numbers(cmd: clap::Command) -> clap::Command {
    let cmd = cmd.mut_args(|a| {
        if a.get_action().takes_values() {
            a.allow_negative_numbers(true)
        } else {
            a
        }
    });
    let names: Vec<String> = cmd
        .get_subcommands()
        .map(|s| s.get_name().to_string())
        .collect();
    names
        .iter()
        .fold(cmd, |c, n| c.mut_subcommand(n, negative_numbers))
}

/// The error and its causes, each said once: a cause whose text the
/// message before it already contains is not repeated.
fn message(e: &anyhow::Error) -> String {
    let mut out = String::new();
    for cause in e.chain() {
        let text = cause.to_string();
        if out.contains(&text) {
            continue;
        }
        if !out.is_empty() {
            out.push_str(": ");
        }
        out.push_str(&text);
    }
    out
}
