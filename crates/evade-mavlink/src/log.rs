//! The decision log: one JSON object per line (JSONL), written as the
//! companion runs and flushed line by line, so a killed process leaves every
//! completed line readable.
//!
//! Lines carry a `kind`:
//! - `start`: the settings of the run (the law's, the rate, the time-outs);
//! - `decision`: one per law period: the inputs exactly as the law saw them
//!   (the own body and every intruder body in the local ENU frame, with their
//!   ages), each intruder's threat screen, the priority and the law's
//!   command, and what was sent (the setpoint, or why nothing was);
//! - `event`: a phase change, a fail-safe, a STATUSTEXT;
//! - `end`: the counters of the run.
//!
//! Floating-point numbers are written in the shortest form that reads back to
//! the same bits, so [`replay`] recomputes every logged command exactly.

use std::fs::File;
use std::io::{BufRead, BufReader, BufWriter, Write};
use std::path::{Path, PathBuf};

use evade_core::{Covariance, DVec3, Memory, RobustCommand};
use serde::{Deserialize, Serialize};

use crate::error::Error;
use crate::law::{self, LawSettings, Screened};

/// A vector as `[x, y, z]`.
pub type Vec3 = [f64; 3];

/// `[x, y, z]` of a vector.
pub fn v3(v: DVec3) -> Vec3 {
    [v.x, v.y, v.z]
}

/// The vector of `[x, y, z]`.
pub fn dv(v: Vec3) -> DVec3 {
    DVec3::new(v[0], v[1], v[2])
}

/// A body as the law saw it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BodyRecord {
    /// Position in the local ENU frame, m.
    pub position_enu_m: Vec3,
    /// Velocity, ENU, m/s.
    pub velocity_enu_mps: Vec3,
    /// Age of the data it was extrapolated from, s.
    pub age_s: f64,
}

/// An intruder as the law saw it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct IntruderRecord {
    /// Track id: `adsb:ICAO` (hexadecimal) or `obstacle:ID`.
    pub id: String,
    /// The body.
    #[serde(flatten)]
    pub body: BodyRecord,
    /// Its tracker's covariance (obstacle tracks; `null` for ADS-B), as the
    /// robust profile's margin used it.
    pub covariance: Option<Covariance>,
    /// The law was engaged with it at the period before (its memory).
    pub engaged: bool,
    /// Its threat screen against R_law.
    pub screen: Screened,
}

/// The law's command against the priority intruder.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LawRecord {
    /// The priority intruder's id.
    pub intruder: String,
    /// The core's command status (`Evading`, `EvadingDegeneratePlane`, …).
    pub status: String,
    /// Commanded rate u = k_CA·ξ \[32\], rad/s.
    pub rate_radps: f64,
    /// Commanded acceleration before the limits, ENU, m/s².
    pub acceleration_enu_mps2: Vec3,
    /// The margin m beyond R the law aimed at, m (MODEL §9.1; `margin_m`
    /// with the paper's profile).
    pub margin_m: f64,
    /// The radius aimed at, (R + m)·(1 + h) when engaged, m.
    pub aim_radius_m: f64,
    /// The plane turned in: 0 the reference plane, k its k-th rotation
    /// about the relative velocity (the limit-aware plane).
    pub plane: u32,
}

/// The record of the robust law's command against intruder `id`.
pub fn law_record(id: &str, c: &RobustCommand) -> LawRecord {
    LawRecord {
        intruder: id.to_string(),
        status: format!("{:?}", c.command.status),
        rate_radps: c.command.rate,
        acceleration_enu_mps2: v3(c.command.acceleration),
        margin_m: c.margin,
        aim_radius_m: c.aim_radius,
        plane: c.plane,
    }
}

/// What was sent for the period.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SetpointRecord {
    /// Velocity setpoint, NED, m/s (as sent).
    pub velocity_ned_mps: Vec3,
    /// Acceleration feed-forward, NED, m/s² (as sent).
    pub acceleration_ned_mps2: Vec3,
    /// Limits that shaped it (bit flags of `evade_sim::LimitFlags`).
    pub limit_flags: u8,
    /// |delivered| / |commanded| of the acceleration.
    pub fraction: f64,
}

/// One law period.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DecisionRecord {
    /// Companion time, s since start.
    pub t_s: f64,
    /// The companion's phase after this period.
    pub phase: String,
    /// The vehicle's mode, by name.
    pub mode: Option<String>,
    /// Whether the vehicle is armed.
    pub armed: bool,
    /// Whether the link is up (a message from the vehicle within the stale
    /// time-out).
    pub link_ok: bool,
    /// The own vehicle, when its state is known.
    pub own: Option<BodyRecord>,
    /// Every fresh track.
    pub intruders: Vec<IntruderRecord>,
    /// The law's command, when it acts.
    pub law: Option<LawRecord>,
    /// The setpoint sent, if any.
    pub setpoint: Option<SetpointRecord>,
    /// Why no setpoint was sent while avoiding, or why the law was not run.
    pub reason: Option<String>,
    /// Time from the period's start to the last message sent, µs (filled in
    /// by the run loop; 0 in-process).
    pub compute_us: f64,
}

/// An event.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EventRecord {
    /// Companion time, s.
    pub t_s: f64,
    /// What happened (`avoidance-start`, `link-lost`, `traffic-stale`, …).
    pub event: String,
    /// Details (the STATUSTEXT's text when one was sent).
    pub text: String,
}

/// One line of the log.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum LogLine {
    /// The settings of the run.
    Start {
        /// The law's settings.
        law: LawSettings,
        /// The law's rate, Hz.
        rate_hz: f64,
        /// The stale time-out, s.
        stale_timeout_s: f64,
        /// The recovery time, s.
        recovery_s: f64,
    },
    /// One law period.
    Decision(Box<DecisionRecord>),
    /// An event.
    Event(EventRecord),
    /// The counters of the run.
    End(Box<crate::companion::Counters>),
}

/// A JSONL writer.
pub struct LogWriter {
    path: PathBuf,
    out: BufWriter<File>,
}

impl LogWriter {
    /// Creates (truncates) the log at `path`.
    pub fn create(path: &Path) -> Result<Self, Error> {
        let file = File::create(path).map_err(|e| Error::Log {
            path: path.display().to_string(),
            source: e,
        })?;
        Ok(Self {
            path: path.to_path_buf(),
            out: BufWriter::new(file),
        })
    }

    /// Writes one line and flushes it.
    pub fn write(&mut self, line: &LogLine) -> Result<(), Error> {
        let err = |e: std::io::Error| Error::Log {
            path: self.path.display().to_string(),
            source: e,
        };
        serde_json::to_writer(&mut self.out, line).map_err(|e| err(e.into()))?;
        self.out.write_all(b"\n").map_err(err)?;
        self.out.flush().map_err(err)
    }
}

/// Reads a log; the error names the line that does not parse.
pub fn read(path: &Path) -> Result<Vec<LogLine>, String> {
    let file = File::open(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut out = Vec::new();
    for (i, line) in BufReader::new(file).lines().enumerate() {
        let line = line.map_err(|e| format!("{}:{}: {e}", path.display(), i + 1))?;
        if line.trim().is_empty() {
            continue;
        }
        out.push(
            serde_json::from_str(&line)
                .map_err(|e| format!("{}:{}: {e}", path.display(), i + 1))?,
        );
    }
    Ok(out)
}

/// Recomputes a decision from its logged inputs: the law's command against
/// the priority intruder and the setpoint it gives (`None` when the law does
/// not act). A log replays when this equals what was logged.
pub fn replay(
    record: &DecisionRecord,
    settings: &LawSettings,
) -> Option<(LawRecord, SetpointRecord)> {
    let own = record.own.as_ref()?;
    let own_body = law::point(dv(own.position_enu_m), dv(own.velocity_enu_mps));
    let inputs: Vec<_> = record
        .intruders
        .iter()
        .map(|i| law::Input {
            body: law::point(dv(i.body.position_enu_m), dv(i.body.velocity_enu_mps)),
            covariance: i.covariance,
            memory: Memory { engaged: i.engaged },
        })
        .collect();
    let (index, c) = law::decide(&own_body, &inputs, settings)?;
    let sp = law::setpoint(own_body.velocity, c.command.acceleration, settings);
    Some((
        law_record(&record.intruders[index].id, &c),
        setpoint_record(&sp),
    ))
}

/// The record of a setpoint (NED, as sent).
pub fn setpoint_record(sp: &law::Setpoint) -> SetpointRecord {
    SetpointRecord {
        velocity_ned_mps: v3(crate::geo::enu_to_ned(sp.velocity_enu_mps)),
        acceleration_ned_mps2: v3(crate::geo::enu_to_ned(sp.acceleration_enu_mps2)),
        limit_flags: sp.limit_flags.0,
        fraction: sp.fraction,
    }
}
