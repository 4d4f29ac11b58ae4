//! `evade mavlink --connect URL`: the real-time MAVLink companion for
//! ArduPilot and PX4 (see `crates/evade-mavlink/README.md`).

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use anyhow::{bail, Context, Result};
use clap::Args;
use evade_mavlink::companion::default_zone_radius_m;
use evade_mavlink::law::Profile;
use evade_mavlink::modes::{Autopilot, ModeMessage};
use evade_mavlink::{Config, Endpoint};
use evade_sim::Preset;

/// Options of `evade mavlink`.
#[derive(Args)]
pub struct MavlinkArgs {
    /// The link: udpin:HOST:PORT, udpout:HOST:PORT, tcpout:HOST:PORT or
    /// serial:DEVICE:BAUD.
    #[arg(long, value_name = "URL")]
    pub connect: String,
    /// Protected radius R, m: a separation below it is a violation.
    #[arg(long, default_value_t = 25.0, value_name = "M")]
    pub protected_radius: f64,
    /// The law's rate (and the setpoint rate), Hz.
    #[arg(long, default_value_t = 20.0, value_name = "HZ")]
    pub rate: f64,
    /// The autopilot, `ardupilot` or `px4` (default: from its HEARTBEAT).
    #[arg(long)]
    pub autopilot: Option<String>,
    /// Vehicle limits: `multirotor` or `fixed-wing`.
    #[arg(long, default_value = "multirotor")]
    pub preset: String,
    /// Own state or traffic older than this is stale, and no message from
    /// the vehicle for this long is a lost link, s.
    #[arg(long, default_value_t = 1.5, value_name = "S")]
    pub stale_timeout: f64,
    /// Write every decision (inputs, threat state, command) to FILE (JSONL).
    #[arg(long, value_name = "FILE.jsonl")]
    pub log: Option<PathBuf>,
    /// The law's profile: `robust` (margin from the tracks and the delay,
    /// time-based activation, hysteresis, limit-aware plane) or `paper`
    /// (the paper's law on R + margin).
    #[arg(long, default_value = "robust")]
    pub profile: String,
    /// The vehicle's response time to a setpoint (its velocity loop's time
    /// constant), s: with the law's period, the robust profile's delay.
    #[arg(long, default_value_t = 0.5, value_name = "S")]
    pub response_time: f64,
    /// Margin added to R for the law, m (the robust profile's fixed part).
    #[arg(long, default_value_t = 5.0, value_name = "M")]
    pub margin: f64,
    /// Evasion-zone radius, m (default: max(2(R + margin), 10 s at the
    /// preset's maximum speed): 150 m multirotor, 300 m fixed wing).
    #[arg(long, value_name = "M")]
    pub zone_radius: Option<f64>,
    /// Controller gain k_CA.
    #[arg(long, default_value_t = 5.0)]
    pub gain: f64,
    /// Time the recovery criterion must hold before the mode is restored, s.
    #[arg(long, default_value_t = 2.0, value_name = "S")]
    pub recovery_time: f64,
    /// Extra miss distance beyond R + margin the recovery asks for, m.
    #[arg(long, default_value_t = 5.0, value_name = "M")]
    pub recovery_margin: f64,
    /// PX4: time setpoints stream before OFFBOARD is requested, s.
    #[arg(long, default_value_t = 0.3, value_name = "S")]
    pub offboard_warmup: f64,
    /// How modes are requested: `command-long` (MAV_CMD_DO_SET_MODE) or
    /// `set-mode` (SET_MODE).
    #[arg(long, default_value = "command-long")]
    pub mode_message: String,
    /// The vehicle's system id (default: the first autopilot heard).
    #[arg(long, value_name = "ID")]
    pub target_system: Option<u8>,
    /// The companion's system id (default: the vehicle's).
    #[arg(long, value_name = "ID")]
    pub system_id: Option<u8>,
    /// The companion's component id (191: onboard computer).
    #[arg(long, default_value_t = 191, value_name = "ID")]
    pub component_id: u8,
    /// Accept ADSB_VEHICLE and OBSTACLE_DISTANCE_3D from other systems too.
    #[arg(long)]
    pub traffic_from_any_system: bool,
    /// The vehicle's own ICAO address (hexadecimal): its own ADS-B reports
    /// are not traffic.
    #[arg(long, value_name = "HEX")]
    pub own_icao: Option<String>,
    /// Stop after S seconds (default: run until interrupted).
    #[arg(long, value_name = "S")]
    pub duration: Option<f64>,
}

static STOP: AtomicBool = AtomicBool::new(false);

#[cfg(unix)]
extern "C" fn on_signal(_: libc::c_int) {
    STOP.store(true, Ordering::Relaxed);
}

/// Ends the loop cleanly (the log's last line, the counters) on SIGINT and
/// SIGTERM.
#[allow(unsafe_code)] // two libc calls, see the SAFETY note
fn stop_on_signals() {
    #[cfg(unix)]
    // SAFETY: the handler only stores to an atomic, which is
    // async-signal-safe; installing it has no other precondition.
    unsafe {
        let handler = on_signal as extern "C" fn(libc::c_int) as libc::sighandler_t;
        libc::signal(libc::SIGINT, handler);
        libc::signal(libc::SIGTERM, handler);
    }
}

fn config(args: &MavlinkArgs) -> Result<Config> {
    let Some(preset) = Preset::from_name(&args.preset) else {
        bail!(
            "--preset: unknown preset {:?}: use multirotor or fixed-wing",
            args.preset
        );
    };
    let mut c = Config::new(preset, args.protected_radius);
    c.rate_hz = args.rate;
    c.law.margin_m = args.margin;
    c.law.profile = Profile::from_name(&args.profile)
        .with_context(|| format!("--profile: {:?} is not robust or paper", args.profile))?;
    c.law.response_time_s = args.response_time;
    c.law.zone_radius_m = args
        .zone_radius
        .unwrap_or_else(|| default_zone_radius_m(preset, args.protected_radius, args.margin));
    c.law.gain = args.gain;
    c.law.recovery_margin_m = args.recovery_margin;
    c.stale_timeout_s = args.stale_timeout;
    c.recovery_s = args.recovery_time;
    c.offboard_warmup_s = args.offboard_warmup;
    c.autopilot = match args.autopilot.as_deref() {
        None => None,
        Some(name) => Some(
            Autopilot::from_name(name)
                .with_context(|| format!("--autopilot: {name:?} is not ardupilot or px4"))?,
        ),
    };
    c.mode_message = match args.mode_message.as_str() {
        "command-long" => ModeMessage::CommandLong,
        "set-mode" => ModeMessage::SetMode,
        other => bail!("--mode-message: {other:?} is not command-long or set-mode"),
    };
    c.target_system = args.target_system;
    c.system_id = args.system_id;
    c.component_id = args.component_id;
    c.traffic_from_any_system = args.traffic_from_any_system;
    c.own_icao = match args.own_icao.as_deref() {
        None => None,
        Some(hex) => Some(
            u32::from_str_radix(hex.trim_start_matches("0x"), 16)
                .ok()
                .filter(|v| *v <= 0xFF_FFFF)
                .with_context(|| {
                    format!("--own-icao: {hex:?} is not a 24-bit hexadecimal address")
                })?,
        ),
    };
    c.validate()?;
    Ok(c)
}

/// Runs `evade mavlink`.
pub fn mavlink(args: MavlinkArgs) -> Result<()> {
    let config = config(&args)?;
    let endpoint = Endpoint::parse(&args.connect)?;
    let duration = match args.duration {
        None => None,
        Some(s) if s.is_finite() && s > 0.0 => Some(Duration::from_secs_f64(s)),
        Some(s) => bail!("--duration must be a positive number of seconds, found {s}"),
    };
    stop_on_signals();
    eprintln!(
        "evade mavlink: {} | {} profile, R {} m (law {} m), zone {} m, gain {}, {} Hz, preset {}",
        args.connect,
        args.profile,
        config.law.protected_radius_m,
        config.law.law_radius_m(),
        config.law.zone_radius_m,
        config.law.gain,
        config.rate_hz,
        args.preset
    );
    let counters = evade_mavlink::run(config, &endpoint, args.log.as_deref(), &STOP, duration)?;
    println!("{}", serde_json::to_string(&counters)?);
    Ok(())
}
