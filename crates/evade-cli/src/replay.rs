//! `evade replay`: a recorded DAIDALUS/MIT LL encounter through the model.

use crate::output::write_atomic;
use anyhow::{Context, Result};
use clap::Args;
use evade_core::LawOptions;
use evade_daa::{
    closed_loop, read_daa_file, replay_with, ReplayOptions, ReplayRow, StepOptions, Wind,
    WindSetting,
};
use evade_sim::record::{csv_number, status_name};
use std::io::Write;
use std::path::PathBuf;

/// Options of `evade replay`.
#[derive(Args)]
pub struct ReplayArgs {
    /// A `.daa` file (DAIDALUS or MIT LL encounter format).
    #[arg(value_name = "FILE.daa")]
    pub file: PathBuf,
    /// Protected radius R, m (each aircraft is given R/2; the threat is d < R).
    /// Default 1,219.2 m = 4,000 ft, the horizontal well-clear distance.
    #[arg(long, default_value_t = 1219.2)]
    pub protected_radius: f64,
    /// CA gain of the ownship.
    #[arg(long, default_value_t = 1.0)]
    pub gain: f64,
    /// Evasion-zone radius, m (default 2R).
    #[arg(long)]
    pub zone_radius: Option<f64>,
    /// Print the per-step CSV to stdout instead of the table.
    #[arg(long, conflicts_with = "json")]
    pub csv: bool,
    /// Print exactly one JSON object: the file, the threat steps and, with
    /// --closed-loop, the separations, the activation and the deviation from
    /// the recording (lateral, vertical, heading, speed, extra path and
    /// time, the settling of the recovery).
    #[arg(long)]
    pub json: bool,
    /// Replace the --out directory even if it is not an earlier output of
    /// evade.
    #[arg(long)]
    pub force: bool,
    /// Write replay.csv (and closed_loop.csv with --closed-loop) and the
    /// figure replay.png/.svg into DIR.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Also fly the ownship under the law while the intruders follow their
    /// recorded tracks, and report the separation gained.
    #[arg(long)]
    pub closed_loop: bool,
    /// RK4 step of the closed-loop run, s.
    #[arg(long, default_value_t = 0.05)]
    pub dt: f64,
    /// Closed loop: the ownship's method (cts, orca, vo, potential-field, cbf or
    /// none).
    #[arg(long, default_value = "cts", value_name = "M")]
    pub method: String,
    /// Closed loop: time within which the ownship, once the method is idle,
    /// is back on its recorded course and track (a critically damped
    /// return; 0: keep the velocity the avoidance left), s.
    #[arg(long, default_value_t = 30.0)]
    pub recovery_time: f64,
    /// The wind, overriding the file's (which DAIDALUS derives from the
    /// ownship's `heading` and `airspeed` columns): `FROM_DEG,SPEED` — the
    /// direction it blows from, degrees clockwise from true north, as in a
    /// weather report and DAIDALUS's `setWindVelocityFrom` — and its speed in
    /// knots, or with a unit (`270,20`, `270,10m/s`); `calm` for none.
    #[arg(long, value_name = "FROM_DEG,SPEED")]
    pub wind: Option<String>,
    /// Closed loop: the law's profile, `robust` (MODEL §9, speed-preserving
    /// actuation, 0.5 g unless --max-acceleration says otherwise) or `paper`
    /// (the paper's law, unlimited unless --max-acceleration is given).
    #[arg(long, default_value = "robust")]
    pub profile: String,
    /// Closed loop: the ownship's largest acceleration, m/s².
    #[arg(long, value_name = "M/S2")]
    pub max_acceleration: Option<f64>,
}

/// Parses `--wind FROM_DEG,SPEED[unit]` or `calm`.
pub fn parse_wind(text: &str) -> Result<WindSetting> {
    let t = text.trim();
    if t.eq_ignore_ascii_case("calm") || t.eq_ignore_ascii_case("none") {
        return Ok(WindSetting::Calm);
    }
    let bad = |why: &str| {
        anyhow::anyhow!(
            "--wind {text:?}: {why}; expected FROM_DEG,SPEED (e.g. 270,20 for 20 kn from the west, 270,10m/s) or calm"
        )
    };
    let (from, speed) = t.split_once(',').ok_or_else(|| bad("no comma"))?;
    let from_deg: f64 = from
        .trim()
        .parse()
        .map_err(|_| bad("the direction is not a number"))?;
    let speed = speed.trim();
    let split = speed
        .find(|c: char| c.is_ascii_alphabetic() || c == '[')
        .unwrap_or(speed.len());
    let (number, unit) = speed.split_at(split);
    let value: f64 = number
        .trim()
        .parse()
        .map_err(|_| bad("the speed is not a number"))?;
    let unit = if unit.trim().is_empty() {
        evade_daa::units::KNOT
    } else {
        evade_daa::units::parse_unit(unit)
            .filter(|u| u.dimension == evade_daa::units::Dimension::Speed)
            .ok_or_else(|| bad(&format!("`{}` is not a unit of speed", unit.trim())))?
    };
    let speed_mps = unit.to_si(value);
    if !(from_deg.is_finite() && from_deg.abs() <= 360.0) {
        return Err(bad("the direction must be within ±360°"));
    }
    if !(speed_mps.is_finite() && (0.0..=evade_daa::limits::MAX_ABS_SPEED_MPS).contains(&speed_mps))
    {
        return Err(bad("the speed must be between 0 and 10,000 m/s"));
    }
    if speed_mps == 0.0 {
        return Ok(WindSetting::Calm);
    }
    Ok(WindSetting::Fixed(Wind::from_direction(
        from_deg.to_radians(),
        speed_mps,
    )))
}

/// Columns of the replay CSV.
pub const REPLAY_COLUMNS: &str = "time_s,ownship,intruder,horizontal_separation_m,vertical_separation_m,horizontal_closure_rate_mps,vertical_closure_rate_mps,tcpa_s,dcpa_m,distance_m,etc_s,encounter_angle_deg,miss_angle_deg,miss_distance_m,threat_state,threat,status,command_rate_rad_s,command_ax,command_ay,command_az,own_air_vx_mps,own_air_vy_mps,own_air_vz_mps,own_ground_vx_mps,own_ground_vy_mps,own_ground_vz_mps,intruder_air_vx_mps,intruder_air_vy_mps,intruder_air_vz_mps,intruder_ground_vx_mps,intruder_ground_vy_mps,intruder_ground_vz_mps,wind_east_mps,wind_north_mps";

/// The air and ground velocities of both aircraft and the wind, as CSV
/// fields.
fn velocity_columns(r: &ReplayRow) -> String {
    let (o, i) = (&r.ownship_state, &r.intruder_state);
    [
        o.velocity_mps,
        o.ground_velocity_mps,
        i.velocity_mps,
        i.ground_velocity_mps,
    ]
    .iter()
    .flat_map(|v| [v.x, v.y, v.z])
    .chain([r.wind.to_enu_mps.x, r.wind.to_enu_mps.y])
    .map(csv_number)
    .collect::<Vec<_>>()
    .join(",")
}

fn write_csv(w: &mut dyn Write, rows: &[ReplayRow]) -> std::io::Result<()> {
    writeln!(w, "{REPLAY_COLUMNS}")?;
    for r in rows {
        let m = &r.metrics;
        let a = &r.assessment;
        let c = &r.command;
        writeln!(
            w,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            csv_number(r.time_s),
            r.ownship,
            r.intruder,
            csv_number(m.horizontal_separation_m),
            csv_number(m.vertical_separation_m),
            csv_number(m.horizontal_closure_rate_mps),
            csv_number(m.vertical_closure_rate_mps),
            csv_number(m.tcpa_s),
            csv_number(m.dcpa_m),
            csv_number(a.screen.relative.distance),
            csv_number(a.screen.time_to_collide_s),
            csv_number(a.encounter_angle.to_degrees()),
            csv_number(a.miss_angle.to_degrees()),
            csv_number(a.screen.miss_distance),
            csv_number(a.screen.threat_state),
            a.needs_action() as u8,
            status_name(a.status()),
            csv_number(c.rate),
            csv_number(c.acceleration.x),
            csv_number(c.acceleration.y),
            csv_number(c.acceleration.z),
            velocity_columns(r),
        )?;
    }
    Ok(())
}

pub fn run(args: ReplayArgs) -> Result<()> {
    if !(args.protected_radius.is_finite() && args.protected_radius > 0.0) {
        anyhow::bail!("--protected-radius must be a positive number of metres");
    }
    if !(args.dt.is_finite() && args.dt > 0.0) {
        anyhow::bail!(
            "--dt must be a positive, finite number of seconds (got {})",
            args.dt
        );
    }
    let wind = match &args.wind {
        Some(w) => parse_wind(w)?,
        None => WindSetting::FromFile,
    };
    let steps = StepOptions {
        wind,
        ..StepOptions::default()
    };
    let encounter = read_daa_file(&args.file)?;
    encounter.check_pairs(&steps)?;
    for c in encounter.unused_columns(&steps) {
        eprintln!(
            "warning: column `{}` is present but unused: {}",
            c.name, c.reason
        );
    }
    if let Some(w) = encounter
        .steps_with(&steps)
        .iter()
        .map(|s| s.wind)
        .find(|w| !w.is_calm())
    {
        eprintln!(
            "wind: from {:.1}° at {:.2} kn ({:.3} m/s); velocities are relative to the air, as in DAIDALUS",
            w.from_rad().to_degrees(),
            w.speed_mps() / evade_daa::units::KNOT.to_si(1.0),
            w.speed_mps()
        );
    }
    for t in &encounter.aircraft {
        if let Some(d) = t.velocity_disagreement() {
            if d.max_heading_deg > 0.5 || d.max_speed_fraction.abs() > 0.005 {
                eprintln!(
                    "note: `{}`: recorded velocities disagree with its positions by up to {:.2}° in heading (t = {} s) and {:+.2} % in speed (t = {} s); mean speed ratio {:.4}",
                    t.name,
                    d.max_heading_deg,
                    d.max_heading_time_s,
                    d.max_speed_fraction * 100.0,
                    d.max_speed_time_s,
                    d.mean_speed_ratio
                );
            }
        }
    }
    crate::output::check_option("--gain", args.gain, 0.0, false)?;
    if let Some(z) = args.zone_radius {
        crate::output::check_option("--zone-radius", z, 0.0, true)?;
    }
    let mut law = LawOptions::with_gain(args.gain, 0.0);
    if let Some(z) = args.zone_radius {
        law.zone = evade_core::EvasionZone::Radius(z);
    }
    law.validate().context("invalid law options")?;
    if !(args.recovery_time.is_finite() && args.recovery_time >= 0.0) {
        anyhow::bail!("--recovery-time must be a non-negative number of seconds");
    }
    let Some(method) = evade_sim::MethodChoice::from_name(&args.method) else {
        anyhow::bail!(
            "--method {:?} is not a method: use cts, orca, vo, potential-field, cbf or none",
            args.method
        );
    };
    let Some(profile) = evade_sim::Profile::from_name(&args.profile) else {
        anyhow::bail!(
            "--profile {:?} is not a profile: use robust or paper",
            args.profile
        );
    };
    let base = match profile {
        evade_sim::Profile::Robust => ReplayOptions::default(),
        evade_sim::Profile::Paper => ReplayOptions::paper(),
    };
    if let Some(a) = args.max_acceleration {
        crate::output::check_option("--max-acceleration", a, 0.0, true)?;
    }
    let options = ReplayOptions {
        protected_radius_m: args.protected_radius,
        law,
        recovery_time_s: (args.recovery_time > 0.0).then_some(args.recovery_time),
        method,
        max_acceleration_mps2: args.max_acceleration.unwrap_or(base.max_acceleration_mps2),
        ..base
    };
    let rows = replay_with(&encounter, &options, &steps);
    let flown = if args.closed_loop {
        Some(closed_loop(&encounter, &options, args.dt)?)
    } else {
        None
    };
    let out = match &args.out {
        Some(dir) => Some(crate::output::output_dir(dir, args.force)?),
        None => None,
    };
    if let Some(out) = &out {
        let dir = out.path();
        write_atomic(&dir.join("replay.csv"), |w| write_csv(w, &rows))?;
        if let Some(f) = &flown {
            write_atomic(&dir.join("closed_loop.csv"), |w| {
                let mut csv = csv::Writer::from_writer(w);
                for s in &f.samples {
                    csv.serialize(ClosedLoopRow::from(s))
                        .map_err(std::io::Error::other)?;
                }
                csv.flush()
            })?;
        }
    }
    if let Some(out) = out {
        let dir = out.path();
        let title = args
            .file
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        evade_report::draw_replay(dir, &title, &rows, flown.as_ref(), args.protected_radius)?;
        let scene = evade_report::viewer::scene_of_replay(
            &title,
            &encounter,
            &rows,
            flown.as_ref(),
            args.protected_radius,
        );
        evade_report::viewer::write_viewer(dir, &title, &[scene])?;
        out.commit()?;
    }
    if args.json {
        let closed = flown.as_ref().map(|f| evade_daa::ClosedLoopRun {
            flown: f,
            method: &args.method,
            dt_s: args.dt,
            recovery_time_s: args.recovery_time,
        });
        crate::outln!(
            "{}",
            evade_daa::replay_json(
                &args.file.display().to_string(),
                args.protected_radius,
                &rows,
                closed,
            )
        )?;
        return Ok(());
    }
    if args.csv {
        let stdout = std::io::stdout();
        let mut lock = stdout.lock();
        write_csv(&mut lock, &rows)?;
    } else {
        crate::outln!(
            "{:>8} {:<10} {:>10} {:>9} {:>9} {:>10} {:>9} {:>7} {:>7} {:>10} {:>6}",
            "time_s",
            "intruder",
            "hsep_m",
            "vsep_m",
            "tcpa_s",
            "dcpa_m",
            "etc_s",
            "psi°",
            "miss°",
            "xi",
            "threat"
        )?;
        for r in &rows {
            let (m, a) = (&r.metrics, &r.assessment);
            crate::outln!(
                "{:>8.1} {:<10} {:>10.1} {:>9.1} {:>9.2} {:>10.1} {:>9.2} {:>7.2} {:>7.2} {:>10.3e} {:>6}",
                r.time_s, r.intruder, m.horizontal_separation_m, m.vertical_separation_m, m.tcpa_s,
                m.dcpa_m, a.screen.time_to_collide_s, a.encounter_angle.to_degrees(),
                a.miss_angle.to_degrees(), a.screen.threat_state, if a.needs_action() { "yes" } else { "no" }
            )?;
        }
    }
    if let Some(f) = &flown {
        eprintln!(
            "closed loop: min separation {:.1} m with {} vs {:.1} m recorded; deflection {:.2}°; {} active from {}",
            f.min_separation_m,
            args.method,
            f.recorded_min_separation_m,
            f.deflection_deg,
            args.method,
            f.activation_time_s.map(|t| format!("{t:.2} s")).unwrap_or_else(|| "never".into())
        );
    }
    Ok(())
}

/// One row of closed_loop.csv.
#[derive(serde::Serialize)]
struct ClosedLoopRow {
    time_s: f64,
    x_m: f64,
    y_m: f64,
    z_m: f64,
    vx_mps: f64,
    vy_mps: f64,
    vz_mps: f64,
    recorded_x_m: f64,
    recorded_y_m: f64,
    recorded_z_m: f64,
    min_distance_m: evade_sim::record::Num,
    recorded_min_distance_m: evade_sim::record::Num,
    u_rad_s: f64,
}

impl From<&evade_daa::replay::ClosedLoopSample> for ClosedLoopRow {
    fn from(s: &evade_daa::replay::ClosedLoopSample) -> Self {
        let (p, v, q) = (s.position_m, s.velocity_mps, s.recorded_position_m);
        Self {
            time_s: s.time_s,
            x_m: p.x,
            y_m: p.y,
            z_m: p.z,
            vx_mps: v.x,
            vy_mps: v.y,
            vz_mps: v.z,
            recorded_x_m: q.x,
            recorded_y_m: q.y,
            recorded_z_m: q.z,
            min_distance_m: evade_sim::record::Num(s.min_distance_m),
            recorded_min_distance_m: evade_sim::record::Num(s.recorded_min_distance_m),
            u_rad_s: s.rate,
        }
    }
}
