//! `evade envelope`: the minimum detection range that still avoids a head-on
//! and a 90° crossing intruder, as a function of closing speed.

use anyhow::{bail, Result};
use clap::Args;
use evade_sim::envelope::{envelope as search, Criterion, EnvelopeConfig};
use evade_sim::{ControlLoop, Preset};

/// Options of `evade envelope`.
#[derive(Args)]
pub struct EnvelopeArgs {
    /// Vehicle limits: `multirotor` or `fixed-wing`.
    #[arg(long, default_value = "multirotor")]
    pub preset: String,
    /// Closing speeds, m/s, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "10,20,30,40,50,60,70,80")]
    pub speeds: Vec<f64>,
    /// The own vehicle's gain k_CA.
    #[arg(long)]
    pub gain: Option<f64>,
    /// The law's profile: `robust` (MODEL §9) or `paper`.
    #[arg(long, default_value = "robust")]
    pub profile: String,
    /// Control period, s (0: the law at every RK4 stage).
    #[arg(long)]
    pub control_period: Option<f64>,
    /// Actuation latency, s.
    #[arg(long)]
    pub latency: Option<f64>,
    /// Clearance of the law, m.
    #[arg(long)]
    pub clearance: Option<f64>,
    /// Count entering R = r_A + r_B + clearance as a failure (default: only a
    /// hit, d < r_A + r_B).
    #[arg(long)]
    pub no_violation: bool,
    /// Print a JSON array of {"closing_speed_mps", "geometry",
    /// "min_detection_range_m"} rows instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Write `envelope.json` and the chart (`envelope.png`, `.svg`) into DIR.
    #[arg(long, value_name = "DIR")]
    pub out: Option<std::path::PathBuf>,
    /// Replace the --out directory even if it is not an earlier output of
    /// evade.
    #[arg(long)]
    pub force: bool,
}

/// What the envelope assumes, for the figure.
fn assumptions(config: &EnvelopeConfig, preset: Preset) -> Vec<String> {
    let l = &config.limits;
    vec![
        format!(
            "Vehicle limits ({}): acceleration {} m/s², turn rate {} rad/s, speed {}–{} m/s; radii {} m and {} m, clearance {} m, gain k_CA = {}.",
            preset.name(), l.max_acceleration, l.max_turn_rate, l.min_speed, l.max_speed,
            config.radius, config.intruder_radius, config.clearance, config.gain
        ),
        format!(
            "{}; sensor: {} (field of view ±{}°); success = {}; the intruder does not evade; bisection to {} m.",
            match config.control {
                Some(c) => format!("law every {} s with {} s latency", c.period_s, c.latency_s),
                None => "law at every integration stage".into(),
            },
            if config.sensor.range_std == 0.0 && config.sensor.bearing_std_deg == 0.0 {
                "ideal"
            } else {
                "noisy, tracked"
            },
            config.sensor.fov_half_angle_deg,
            match config.criterion {
                Criterion::NoClearanceViolation => "never inside R = r_A + r_B + clearance",
                _ => "no hit (d ≥ r_A + r_B)",
            },
            config.tolerance_m
        ),
    ]
}

/// Runs `evade envelope`.
pub fn envelope(args: EnvelopeArgs) -> Result<()> {
    let Some(preset) = Preset::from_name(&args.preset) else {
        bail!(
            "unknown preset {:?}: use multirotor or fixed-wing",
            args.preset
        );
    };
    let mut config = EnvelopeConfig::for_preset(preset);
    config.profile = evade_sim::Profile::from_name(&args.profile).ok_or_else(|| {
        anyhow::anyhow!(
            "--profile: unknown profile {:?}: use robust or paper",
            args.profile
        )
    })?;
    if let Some(k) = args.gain {
        if !(k.is_finite() && k > 0.0) {
            bail!("--gain must be positive, found {k}");
        }
        config.gain = k;
    }
    let mut control = config.control.unwrap_or(ControlLoop {
        period_s: 0.02,
        latency_s: 0.0,
    });
    if let Some(p) = args.control_period {
        if !(p.is_finite() && p >= 0.0) {
            bail!("--control-period must be non-negative, found {p}");
        }
        control.period_s = p;
    }
    if let Some(l) = args.latency {
        if !(l.is_finite() && l >= 0.0) {
            bail!("--latency must be non-negative, found {l}");
        }
        control.latency_s = l;
    }
    config.control = if control.period_s == 0.0 {
        if control.latency_s > 0.0 {
            bail!("--latency needs a control period");
        }
        None
    } else {
        if control.period_s < config.dt {
            bail!("--control-period must be at least dt = {}", config.dt);
        }
        Some(control)
    };
    if let Some(c) = args.clearance {
        if !(c.is_finite() && c >= 0.0) {
            bail!("--clearance must be non-negative, found {c}");
        }
        config.clearance = c;
    }
    if args.no_violation {
        config.criterion = Criterion::NoClearanceViolation;
    }
    if let Some(v) = args.speeds.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
        bail!("closing speeds must be positive, found {v}");
    }
    let rows = search(&config, &args.speeds);
    if let Some(target) = &args.out {
        let out = crate::output::output_dir(target, args.force)?;
        let dir = out.path();
        crate::output::write_text(
            &dir.join("envelope.json"),
            &serde_json::to_string_pretty(&rows)?,
        )?;
        evade_report::draw_envelope(
            dir,
            &format!("Detection envelope, {}", preset.name()),
            &rows,
            &assumptions(&config, preset),
        )?;
        out.commit()?;
    }
    if args.json {
        crate::outln!("{}", serde_json::to_string(&rows)?)?;
        return Ok(());
    }
    crate::outln!(
        "{} (max accel {} m/s², turn {} rad/s, speed {}–{} m/s), gain {}, {}",
        preset.name(),
        config.limits.max_acceleration,
        config.limits.max_turn_rate,
        config.limits.min_speed,
        config.limits.max_speed,
        config.gain,
        match config.control {
            Some(c) => format!("control period {} s, latency {} s", c.period_s, c.latency_s),
            None => "law at every stage".into(),
        }
    )?;
    crate::outln!(
        "{:>16} {:>14} {:>22}",
        "closing m/s",
        "geometry",
        "min detection range m"
    )?;
    for r in &rows {
        let range = r
            .min_detection_range_m
            .map(|x| format!("{x:.1}"))
            .unwrap_or_else(|| "-".into());
        crate::outln!(
            "{:>16} {:>14} {:>22}",
            r.closing_speed_mps,
            r.geometry,
            range
        )?;
    }
    Ok(())
}
