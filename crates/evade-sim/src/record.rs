//! What a run records: the time series of the paper's 13-panel figure per
//! vehicle and per ordered pair (SPEC §8), and the metrics.

use crate::scenario::Scenario;
use crate::sensor::TrackSnapshot;
use crate::tracker::TrackStatus;
use crate::vehicle::LimitFlags;
use evade_core::{DVec3, ThreatStatus};
use serde::Serialize;
use std::io::{self, BufRead, Write};

/// One vehicle at one sample time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VehicleSample {
    /// Time, s.
    pub t: f64,
    /// Position, world frame, units.
    pub position: DVec3,
    /// Velocity, units/s.
    pub velocity: DVec3,
    /// Commanded acceleration, units/s².
    pub acceleration: DVec3,
    /// Commanded rate u, rad/s.
    pub rate: f64,
    /// Index of the intruder responded to.
    pub target: Option<usize>,
    /// ∫u² dt so far, rad²/s.
    pub control_cost: f64,
    /// ∫|dv/dt|² dt so far, units²/s³.
    pub accel_cost: f64,
    /// The law's acceleration before the vehicle's limits, units/s²; equal
    /// to `acceleration` for a vehicle without limits.
    pub commanded_acceleration: DVec3,
    /// |acceleration| / |commanded_acceleration| in [0, 1]; 1 when no limit
    /// acted.
    pub saturation: f64,
    /// Which limits acted on the command.
    pub limits: LimitFlags,
    /// Speed-preserving actuation could not deliver the commanded relative
    /// turn ([`evade_core::CommandStatus::GeometryLimited`]).
    pub geometry_limited: bool,
}

/// One ordered pair (A, B), seen from A, at one sample time: panels 2–13 of
/// the paper's figure.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairSample {
    /// Time, s.
    pub t: f64,
    /// r = p_A − p_B: A's position in B's frame, units.
    pub relative_position: DVec3,
    /// v = v_A − v_B: relative velocity in B's frame, units/s.
    pub relative_velocity: DVec3,
    /// dv/dt = a_A − a_B, units/s².
    pub relative_acceleration: DVec3,
    /// d, units.
    pub distance: f64,
    /// |v|, units/s.
    pub speed: f64,
    /// v_r, units/s.
    pub radial_speed: f64,
    /// v_t, units/s.
    pub tangential_speed: f64,
    /// ETC, s (+∞ when not closing).
    pub time_to_collide_s: f64,
    /// ψ, rad.
    pub encounter_angle: f64,
    /// dψ/dt, rad/s (`None` at ψ = 0).
    pub encounter_angle_rate: Option<f64>,
    /// ψ_miss, rad.
    pub miss_angle: f64,
    /// y, units.
    pub miss_distance: f64,
    /// ξ, rad/s.
    pub threat_state: f64,
    /// u of A against B, rad/s (0 when A responds to another intruder or not at all).
    pub rate: f64,
    /// A collision threat (or inside R and closing).
    pub threat: bool,
    /// The assessment's status.
    pub status: ThreatStatus,
    /// What A's sensor and tracker know of B (`None` when A has no sensor).
    pub track: Option<TrackSnapshot>,
}

/// Metrics of one vehicle over the run (names as SPEC §8 gives them).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct VehicleMetrics {
    /// Vehicle name.
    pub name: String,
    /// Angle between final and initial velocity, degrees.
    pub deflection_deg: f64,
    /// ½(|v_end|² − |v_start|²), units²/s².
    pub ke_change: f64,
    /// ∫u² dt, rad²/s.
    pub control_cost: f64,
    /// ∫|dv/dt|² dt, units²/s³.
    pub accel_cost: f64,
    /// |v_end|, units/s.
    pub final_speed: f64,
    /// Time during which a vehicle limit reduced or reshaped the command, s.
    pub saturated_time_s: f64,
    /// Time during which speed-preserving actuation was limited by geometry, s.
    pub geometry_limited_time_s: f64,
    /// Largest correction of the velocity made after a step to keep it in
    /// the speed and vertical-rate envelope (an O(dt²) integration effect),
    /// units/s.
    pub max_envelope_correction: f64,
}

/// Metrics of one unordered pair over the run, from the separation at every
/// integration step.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PairMetrics {
    /// First vehicle's name.
    pub a: String,
    /// Second vehicle's name.
    pub b: String,
    /// Smallest distance over every step, units.
    pub min_separation: f64,
    /// Time of the smallest distance, s.
    pub t_min_separation: f64,
    /// First time either vehicle's command against the other was non-zero, s.
    pub activation_time: Option<f64>,
    /// The distance went below r_a + r_b at some step.
    pub hit: bool,
    /// The distance went below R (less the scenario's `violation_tolerance`)
    /// at some step.
    pub clearance_violation: bool,
    /// r_a + r_b, units.
    #[serde(skip)]
    pub hit_radius: f64,
    /// R = r_a + r_b + r_clear, units.
    #[serde(skip)]
    pub protected_radius: f64,
}

/// A finished run.
#[derive(Clone, Debug)]
pub struct Run {
    /// The scenario that was run.
    pub scenario: Scenario,
    /// Integration steps taken.
    pub steps: u64,
    /// Time series per vehicle, in scenario order.
    pub vehicle_series: Vec<Vec<VehicleSample>>,
    /// Time series per ordered pair (i, j), i ≠ j.
    pub pair_series: Vec<(usize, usize, Vec<PairSample>)>,
    /// Metrics per vehicle.
    pub vehicles: Vec<VehicleMetrics>,
    /// Metrics per unordered pair (i < j).
    pub pairs: Vec<PairMetrics>,
}

impl Run {
    /// Time series of the ordered pair (`from`, `to`) by vehicle index.
    pub fn pair(&self, from: usize, to: usize) -> Option<&[PairSample]> {
        self.pair_series
            .iter()
            .find(|(i, j, _)| *i == from && *j == to)
            .map(|(_, _, s)| s.as_slice())
    }
}

/// Name of a threat status in outputs.
pub fn status_name(s: ThreatStatus) -> &'static str {
    match s {
        ThreatStatus::InvalidInput(_) => "invalid-input",
        ThreatStatus::InsideProtectedSphere => "inside-protected-sphere",
        ThreatStatus::NoRelativeMotion => "no-relative-motion",
        ThreatStatus::Diverging => "diverging",
        ThreatStatus::Clear => "clear",
        ThreatStatus::Threat => "threat",
    }
}

fn status_from_name(s: &str) -> Option<ThreatStatus> {
    Some(match s {
        "invalid-input" => ThreatStatus::InvalidInput(evade_core::InvalidInput::NonFiniteState),
        "inside-protected-sphere" => ThreatStatus::InsideProtectedSphere,
        "no-relative-motion" => ThreatStatus::NoRelativeMotion,
        "diverging" => ThreatStatus::Diverging,
        "clear" => ThreatStatus::Clear,
        "threat" => ThreatStatus::Threat,
        _ => return None,
    })
}

/// Columns of a vehicle time-series CSV.
pub const VEHICLE_COLUMNS: &str =
    "t_s,x,y,z,vx,vy,vz,speed,ax,ay,az,accel,u_rad_s,target,control_cost,accel_cost,cmd_ax,cmd_ay,cmd_az,saturation,limit_flags,geometry_limited";

/// Columns of a pair time-series CSV.
pub const PAIR_COLUMNS: &str = "t_s,rx,ry,rz,vx,vy,vz,ax,ay,az,distance,speed,radial_speed,tangential_speed,accel,etc_s,encounter_angle_rad,encounter_angle_rate_rad_s,miss_angle_rad,to_evade_angle_rad,miss_distance,threat_state,u_rad_s,threat,status,est_rx,est_ry,est_rz,est_vx,est_vy,est_vz,est_position_std,track_status";

/// A number as written in evade's CSV files: shortest round-trip decimal,
/// `inf`/`-inf`, and empty for NaN (read back by the CSV readers).
pub fn csv_number(x: f64) -> String {
    if x.is_finite() {
        format!("{x}")
    } else if x.is_nan() {
        String::new()
    } else if x > 0.0 {
        "inf".into()
    } else {
        "-inf".into()
    }
}

/// Writes a vehicle's time series as CSV (header [`VEHICLE_COLUMNS`]);
/// `names` gives the target's name.
pub fn write_vehicle_csv<W: Write>(
    mut w: W,
    series: &[VehicleSample],
    names: &[String],
) -> io::Result<()> {
    writeln!(w, "{VEHICLE_COLUMNS}")?;
    for s in series {
        let p = s.position;
        let v = s.velocity;
        let a = s.acceleration;
        let target = s
            .target
            .and_then(|i| names.get(i))
            .map(String::as_str)
            .unwrap_or("");
        writeln!(
            w,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            csv_number(s.t),
            csv_number(p.x),
            csv_number(p.y),
            csv_number(p.z),
            csv_number(v.x),
            csv_number(v.y),
            csv_number(v.z),
            csv_number(v.length()),
            csv_number(a.x),
            csv_number(a.y),
            csv_number(a.z),
            csv_number(a.length()),
            csv_number(s.rate),
            target,
            csv_number(s.control_cost),
            csv_number(s.accel_cost),
            csv_number(s.commanded_acceleration.x),
            csv_number(s.commanded_acceleration.y),
            csv_number(s.commanded_acceleration.z),
            csv_number(s.saturation),
            s.limits.0,
            s.geometry_limited as u8
        )?;
    }
    Ok(())
}

/// Writes a pair's time series as CSV (header [`PAIR_COLUMNS`]).
pub fn write_pair_csv<W: Write>(mut w: W, series: &[PairSample]) -> io::Result<()> {
    writeln!(w, "{PAIR_COLUMNS}")?;
    for s in series {
        let r = s.relative_position;
        let v = s.relative_velocity;
        let a = s.relative_acceleration;
        writeln!(
            w,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            csv_number(s.t),
            csv_number(r.x),
            csv_number(r.y),
            csv_number(r.z),
            csv_number(v.x),
            csv_number(v.y),
            csv_number(v.z),
            csv_number(a.x),
            csv_number(a.y),
            csv_number(a.z),
            csv_number(s.distance),
            csv_number(s.speed),
            csv_number(s.radial_speed),
            csv_number(s.tangential_speed),
            csv_number(a.length()),
            csv_number(s.time_to_collide_s),
            csv_number(s.encounter_angle),
            s.encounter_angle_rate.map(csv_number).unwrap_or_default(),
            csv_number(s.miss_angle),
            csv_number(s.miss_angle - s.encounter_angle),
            csv_number(s.miss_distance),
            csv_number(s.threat_state),
            csv_number(s.rate),
            s.threat as u8,
            status_name(s.status),
            track_fields(s.track.as_ref())
        )?;
    }
    Ok(())
}

/// Name of a track status in outputs.
pub fn track_status_name(s: TrackStatus) -> &'static str {
    match s {
        TrackStatus::Empty => "empty",
        TrackStatus::Initialised => "initialised",
        TrackStatus::Updated => "updated",
        TrackStatus::RejectedNonFinite => "rejected-non-finite",
        TrackStatus::RejectedSingular => "rejected-singular",
    }
}

fn track_status_from_name(s: &str) -> Option<TrackStatus> {
    [
        TrackStatus::Empty,
        TrackStatus::Initialised,
        TrackStatus::Updated,
        TrackStatus::RejectedNonFinite,
        TrackStatus::RejectedSingular,
    ]
    .into_iter()
    .find(|t| track_status_name(*t) == s)
}

/// The eight track columns of a pair row (empty without a sensor).
fn track_fields(t: Option<&TrackSnapshot>) -> String {
    let Some(t) = t else {
        return ",,,,,,,".into();
    };
    let v = |x: Option<DVec3>| match x {
        Some(v) => format!(
            "{},{},{}",
            csv_number(v.x),
            csv_number(v.y),
            csv_number(v.z)
        ),
        None => ",,".into(),
    };
    format!(
        "{},{},{},{}",
        v(t.relative_position),
        v(t.relative_velocity),
        csv_number(t.position_std),
        track_status_name(t.status)
    )
}

/// An error reading a saved time series back. Occurs when a CSV file is not
/// one this module wrote (wrong header, bad number, short row).
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// Reading failed.
    #[error("{0}")]
    Io(#[from] io::Error),
    /// The content is not what was expected.
    #[error("line {line}: {message}")]
    Format {
        /// 1-based line.
        line: usize,
        /// What is wrong.
        message: String,
    },
}

fn fields(line: &str, n: usize, at: usize) -> Result<Vec<&str>, ReadError> {
    let f: Vec<&str> = line.split(',').collect();
    if f.len() != n {
        return Err(ReadError::Format {
            line: at,
            message: format!("expected {n} fields, found {}", f.len()),
        });
    }
    Ok(f)
}

fn parse_num(s: &str, at: usize, column: &str) -> Result<f64, ReadError> {
    match s {
        "" => Ok(f64::NAN),
        "inf" => Ok(f64::INFINITY),
        "-inf" => Ok(f64::NEG_INFINITY),
        _ => s.parse().map_err(|_| ReadError::Format {
            line: at,
            message: format!("column {column}: not a number: {s:?}"),
        }),
    }
}

fn check_header(first: Option<io::Result<String>>, expected: &str) -> Result<(), ReadError> {
    match first {
        Some(Ok(h)) if h.trim_end() == expected => Ok(()),
        Some(Ok(h)) => Err(ReadError::Format {
            line: 1,
            message: format!("unexpected header {h:?}"),
        }),
        Some(Err(e)) => Err(e.into()),
        None => Err(ReadError::Format {
            line: 1,
            message: "empty file".into(),
        }),
    }
}

/// Reads a vehicle time series written by [`write_vehicle_csv`]; the target is
/// looked up in `names`.
pub fn read_vehicle_csv<R: BufRead>(
    r: R,
    names: &[String],
) -> Result<Vec<VehicleSample>, ReadError> {
    let cols: Vec<&str> = VEHICLE_COLUMNS.split(',').collect();
    let mut lines = r.lines();
    check_header(lines.next(), VEHICLE_COLUMNS)?;
    let mut out = Vec::new();
    for (k, line) in lines.enumerate() {
        let at = k + 2;
        let line = line?;
        let f = fields(&line, cols.len(), at)?;
        let g = |i: usize| parse_num(f[i], at, cols[i]);
        out.push(VehicleSample {
            t: g(0)?,
            position: DVec3::new(g(1)?, g(2)?, g(3)?),
            velocity: DVec3::new(g(4)?, g(5)?, g(6)?),
            acceleration: DVec3::new(g(8)?, g(9)?, g(10)?),
            rate: g(12)?,
            target: names.iter().position(|n| n == f[13]),
            control_cost: g(14)?,
            accel_cost: g(15)?,
            commanded_acceleration: DVec3::new(g(16)?, g(17)?, g(18)?),
            saturation: g(19)?,
            limits: LimitFlags(f[20].parse().map_err(|_| ReadError::Format {
                line: at,
                message: format!("column limit_flags: not a flag set: {:?}", f[20]),
            })?),
            geometry_limited: f[21] == "1",
        });
    }
    Ok(out)
}

/// Reads a pair time series written by [`write_pair_csv`].
pub fn read_pair_csv<R: BufRead>(r: R) -> Result<Vec<PairSample>, ReadError> {
    let cols: Vec<&str> = PAIR_COLUMNS.split(',').collect();
    let mut lines = r.lines();
    check_header(lines.next(), PAIR_COLUMNS)?;
    let mut out = Vec::new();
    for (k, line) in lines.enumerate() {
        let at = k + 2;
        let line = line?;
        let f = fields(&line, cols.len(), at)?;
        let g = |i: usize| parse_num(f[i], at, cols[i]);
        let rate_of_psi = g(17)?;
        out.push(PairSample {
            t: g(0)?,
            relative_position: DVec3::new(g(1)?, g(2)?, g(3)?),
            relative_velocity: DVec3::new(g(4)?, g(5)?, g(6)?),
            relative_acceleration: DVec3::new(g(7)?, g(8)?, g(9)?),
            distance: g(10)?,
            speed: g(11)?,
            radial_speed: g(12)?,
            tangential_speed: g(13)?,
            time_to_collide_s: g(15)?,
            encounter_angle: g(16)?,
            encounter_angle_rate: (!rate_of_psi.is_nan()).then_some(rate_of_psi),
            miss_angle: g(18)?,
            miss_distance: g(20)?,
            threat_state: g(21)?,
            rate: g(22)?,
            threat: f[23] == "1",
            status: status_from_name(f[24]).ok_or_else(|| ReadError::Format {
                line: at,
                message: format!("unknown status {:?}", f[24]),
            })?,
            track: if f[32].is_empty() {
                None
            } else {
                let v = |i: usize| -> Result<Option<DVec3>, ReadError> {
                    Ok(if f[i].is_empty() {
                        None
                    } else {
                        Some(DVec3::new(g(i)?, g(i + 1)?, g(i + 2)?))
                    })
                };
                Some(TrackSnapshot {
                    status: track_status_from_name(f[32]).ok_or_else(|| ReadError::Format {
                        line: at,
                        message: format!("unknown track status {:?}", f[32]),
                    })?,
                    relative_position: v(25)?,
                    relative_velocity: v(28)?,
                    position_std: g(31)?,
                })
            },
        });
    }
    Ok(out)
}
