//! `evade cases`, `evade run`, `evade paper`.

use crate::output::{output_dir, write_atomic, write_text};
use anyhow::{bail, Context, Result};
use clap::Args;
use evade_sim::record::{write_pair_csv, write_vehicle_csv};
use evade_sim::{paper, simulate, Run, Scenario};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

/// Options of `evade run`.
#[derive(Args)]
pub struct RunArgs {
    /// A scenario file (TOML); see the README for the format.
    #[arg(value_name = "FILE.toml", conflicts_with = "case")]
    pub file: Option<PathBuf>,
    /// Run built-in paper case N (1–8) instead of a file.
    #[arg(long, value_name = "N")]
    pub case: Option<usize>,
    /// Integration step, s (overrides the scenario's).
    #[arg(long)]
    pub dt: Option<f64>,
    /// Simulated time, s (overrides the scenario's).
    #[arg(long)]
    pub t_end: Option<f64>,
    /// Write time series CSV per vehicle and pair, the scenario and
    /// summary.json into DIR.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Print exactly one JSON object with the metrics to stdout.
    #[arg(long)]
    pub json: bool,
    /// With --out: write the data only, no figures or report.
    #[arg(long)]
    pub no_figures: bool,
    /// Replace the --out directory even if it is not an earlier output of
    /// evade (an earlier output is always replaced whole).
    #[arg(long)]
    pub force: bool,
}

/// Options of `evade paper`.
#[derive(Args)]
pub struct PaperArgs {
    /// Output directory.
    #[arg(long, value_name = "DIR", default_value = "out/paper")]
    pub out: PathBuf,
    /// Integration step, s (default 0.001).
    #[arg(long)]
    pub dt: Option<f64>,
    /// Simulated time, s (default 30).
    #[arg(long)]
    pub t_end: Option<f64>,
    /// Print the summary of all cases as one JSON array instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Write the data only, no figures or report.
    #[arg(long)]
    pub no_figures: bool,
    /// Replace the --out directory even if it is not an earlier output of
    /// evade (an earlier output is always replaced whole).
    #[arg(long)]
    pub force: bool,
}

pub fn cases(toml: Option<usize>) -> Result<()> {
    if let Some(n) = toml {
        let Some(s) = paper::case(n) else {
            bail!(
                "there is no case {n}: the paper's cases are 1 to {}",
                paper::CASE_COUNT
            );
        };
        crate::out!("{}", s.to_toml())?;
        return Ok(());
    }
    crate::outln!("{:<5} {:<45} {:>5} {:>5}", "case", "name", "k_A", "k_B")?;
    for (n, s) in paper::cases() {
        let title = s.name.split_once(": ").map(|(_, t)| t).unwrap_or(&s.name);
        crate::outln!(
            "{:<5} {:<45} {:>5} {:>5}",
            n,
            title,
            s.vehicles[0].gain,
            s.vehicles[1].gain
        )?;
    }
    Ok(())
}

fn apply_overrides(s: &mut Scenario, dt: Option<f64>, t_end: Option<f64>) -> Result<()> {
    if let Some(dt) = dt {
        crate::output::check_option("--dt", dt, 0.0, true)?;
    }
    if let Some(t) = t_end {
        crate::output::check_option("--t-end", t, 0.0, true)?;
    }
    if let Some(dt) = dt {
        s.sim.dt = dt;
        if s.sim.sample_period < dt {
            s.sim.sample_period = dt;
        }
    }
    if let Some(t) = t_end {
        s.sim.t_end = t;
    }
    Ok(())
}

fn load(args: &RunArgs) -> Result<(Option<usize>, Scenario)> {
    let (case, mut s) = match (&args.file, args.case) {
        (Some(path), None) => {
            let text = std::fs::read_to_string(path)
                .with_context(|| format!("reading {}", path.display()))?;
            let s = Scenario::from_toml(&text)
                .with_context(|| format!("in scenario file {}", path.display()))?;
            (None, s)
        }
        (None, Some(n)) => match paper::case(n) {
            Some(s) => (Some(n), s),
            None => bail!(
                "there is no case {n}: the paper's cases are 1 to {}",
                paper::CASE_COUNT
            ),
        },
        _ => bail!("give a scenario file or --case N (see `evade cases`)"),
    };
    apply_overrides(&mut s, args.dt, args.t_end)?;
    s.validate().context("invalid options")?;
    Ok((case, s))
}

/// The metrics of a run as the JSON object of `evade run --json`.
pub fn summary(case: Option<usize>, run: &Run) -> Value {
    run.summary_json(case)
}

/// Writes a run's time series, scenario and summary into `dir`.
pub fn write_run(dir: &Path, case: Option<usize>, run: &Run) -> Result<()> {
    let names: Vec<String> = run
        .scenario
        .vehicles
        .iter()
        .map(|v| v.name.clone())
        .collect();
    for (i, series) in run.vehicle_series.iter().enumerate() {
        write_atomic(&dir.join(format!("vehicle_{}.csv", names[i])), |w| {
            write_vehicle_csv(w, series, &names)
        })?;
    }
    for (i, j, series) in &run.pair_series {
        write_atomic(
            &dir.join(format!("pair_{}_{}.csv", names[*i], names[*j])),
            |w| write_pair_csv(w, series),
        )?;
    }
    write_text(&dir.join("scenario.toml"), &run.scenario.to_toml())?;
    // The run as a DAIDALUS encounter file (the first vehicle is the ownship),
    // for the field's tools; the scenario's units are read as m and m/s.
    let tracks: Vec<evade_daa::Track> = names
        .iter()
        .zip(&run.vehicle_series)
        .map(|(name, series)| evade_daa::Track {
            name: name.clone(),
            states: series
                .iter()
                .map(|s| evade_daa::State::new(s.t, s.position, s.velocity))
                .collect(),
        })
        .collect();
    match evade_daa::to_daa_string(&tracks) {
        Ok(text) => write_text(&dir.join("run.daa"), &text)?,
        Err(e) => eprintln!("note: no run.daa written: {e}"),
    }
    let mut s = summary(case, run);
    s["description"] = json!(run.scenario.description);
    s["steps"] = json!(run.steps);
    s["dt"] = json!(run.scenario.sim.dt);
    s["t_end"] = json!(run.scenario.sim.t_end);
    write_text(
        &dir.join("summary.json"),
        &serde_json::to_string_pretty(&s)?,
    )?;
    Ok(())
}

pub fn run(args: RunArgs) -> Result<()> {
    let (case, scenario) = load(&args)?;
    let out = match &args.out {
        Some(dir) => Some(output_dir(dir, args.force)?),
        None => None,
    };
    let run = simulate(&scenario)?;
    if let Some(out) = out {
        let dir = out.path();
        write_run(dir, case, &run)?;
        if !args.no_figures {
            let label = case
                .map(|n| format!("case {n}"))
                .unwrap_or_else(|| run.scenario.name.clone());
            crate::plot::draw_run(dir, case, &label, &run)?;
        }
        out.commit()?;
    }
    if args.json {
        crate::outln!("{}", serde_json::to_string(&summary(case, &run))?)?;
    } else {
        print_table(&[(case, &run)])?;
        if let Some(dir) = &args.out {
            eprintln!("wrote {}", dir.display());
        }
    }
    Ok(())
}

fn fmt_opt(x: Option<f64>) -> String {
    x.map(|t| format!("{t:.3}")).unwrap_or_else(|| "-".into())
}

/// Prints one row per vehicle and pair metric of each run.
pub fn print_table(runs: &[(Option<usize>, &Run)]) -> Result<()> {
    crate::outln!(
        "{:<4} {:<7} {:>10} {:>10} {:>10} {:>10} {:>8} | {:>8} {:>8} {:>8} {:>4} {:>5}",
        "case",
        "vehicle",
        "deflect°",
        "ΔKE",
        "∫u²dt",
        "∫|a|²dt",
        "speed",
        "min sep",
        "t(min)",
        "t(act)",
        "hit",
        "viol"
    )?;
    for (case, run) in runs {
        let c = case.map(|n| n.to_string()).unwrap_or_else(|| "-".into());
        for (k, v) in run.vehicles.iter().enumerate() {
            let pair = (k == 0).then(|| &run.pairs[0]);
            let right = pair
                .map(|p| {
                    format!(
                        "{:>8.3} {:>8.3} {:>8} {:>4} {:>5}",
                        p.min_separation,
                        p.t_min_separation,
                        fmt_opt(p.activation_time),
                        if p.hit { "yes" } else { "no" },
                        if p.clearance_violation { "yes" } else { "no" }
                    )
                })
                .unwrap_or_default();
            crate::outln!(
                "{:<4} {:<7} {:>10.4} {:>10.4} {:>10.5} {:>10.4} {:>8.4} | {}",
                if k == 0 { c.as_str() } else { "" },
                v.name,
                v.deflection_deg,
                v.ke_change,
                v.control_cost,
                v.accel_cost,
                v.final_speed,
                right
            )?;
        }
    }
    Ok(())
}

pub fn paper(args: PaperArgs) -> Result<()> {
    let out = output_dir(&args.out, args.force)?;
    let dir = out.path().to_path_buf();
    let steps = paper::CASE_COUNT as u64 * 2
        + if args.no_figures {
            0
        } else {
            crate::plot::paper_steps(true)
        };
    let progress = crate::progress::Progress::new("paper", steps);
    let mut runs = Vec::new();
    for (n, mut s) in paper::cases() {
        progress.message(&format!("simulating case {n}"));
        apply_overrides(&mut s, args.dt, args.t_end)?;
        s.validate().context("invalid options")?;
        runs.push((n, simulate(&s)?));
        progress.inc(1);
    }
    progress.message("writing the data");
    for (n, run) in &runs {
        write_run(&dir.join(format!("case{n}")), Some(*n), run)?;
        progress.inc(1);
    }
    if !args.no_figures {
        let sweep = crate::plot::Sweep::Run {
            dt: args.dt,
            t_end: args.t_end,
        };
        crate::plot::draw_paper(&dir, &runs, sweep, &progress)?;
    }
    progress.finish();
    let all: Vec<Value> = runs.iter().map(|(n, r)| summary(Some(*n), r)).collect();
    write_text(
        &dir.join("summary.json"),
        &serde_json::to_string_pretty(&all)?,
    )?;
    out.commit()?;
    if args.json {
        crate::outln!("{}", serde_json::to_string(&all)?)?;
    } else {
        let rows: Vec<(Option<usize>, &Run)> = runs.iter().map(|(n, r)| (Some(*n), r)).collect();
        print_table(&rows)?;
        if args.no_figures {
            eprintln!("wrote {}", args.out.display());
        } else {
            eprintln!("wrote {}", args.out.join("report.html").display());
        }
    }
    Ok(())
}
