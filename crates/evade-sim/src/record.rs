//! What a run records: the time series of the paper's 13-panel figure per
//! vehicle and per ordered pair (MODEL §8), and the metrics.

use crate::scenario::Scenario;
use crate::sensor::TrackSnapshot;
use crate::tracker::TrackStatus;
use crate::vehicle::LimitFlags;
use evade_core::{DVec3, ThreatStatus};
use serde::{Deserialize, Serialize};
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

/// Metrics of one vehicle over the run (names as MODEL §8 gives them).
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
    /// The run's metrics as the one JSON object `evade run --json` prints:
    /// `{"case", "name", "vehicles", "pairs"}` (`case` null for a scenario
    /// file).
    pub fn summary_json(&self, case: Option<usize>) -> serde_json::Value {
        serde_json::json!({
            "case": case,
            "name": self.scenario.name,
            "vehicles": self.vehicles,
            "pairs": self.pairs,
        })
    }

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

/// A CSV number field: written by [`csv_number`], read back from the same
/// forms (empty is NaN, `inf`, `-inf`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Num(pub f64);

impl Serialize for Num {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&csv_number(self.0))
    }
}

impl<'de> Deserialize<'de> for Num {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let text = <std::borrow::Cow<'de, str>>::deserialize(d)?;
        match text.trim() {
            "" => Ok(Num(f64::NAN)),
            "inf" => Ok(Num(f64::INFINITY)),
            "-inf" => Ok(Num(f64::NEG_INFINITY)),
            t => t
                .parse()
                .map(Num)
                .map_err(|_| serde::de::Error::custom(format!("not a number: {t:?}"))),
        }
    }
}

/// One row of a vehicle time-series CSV (columns [`VEHICLE_COLUMNS`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct VehicleRow {
    t_s: Num,
    x: Num,
    y: Num,
    z: Num,
    vx: Num,
    vy: Num,
    vz: Num,
    speed: Num,
    ax: Num,
    ay: Num,
    az: Num,
    accel: Num,
    u_rad_s: Num,
    target: String,
    control_cost: Num,
    accel_cost: Num,
    cmd_ax: Num,
    cmd_ay: Num,
    cmd_az: Num,
    saturation: Num,
    limit_flags: u8,
    geometry_limited: u8,
}

impl VehicleRow {
    fn from_sample(s: &VehicleSample, names: &[String]) -> Self {
        let (p, v, a, c) = (
            s.position,
            s.velocity,
            s.acceleration,
            s.commanded_acceleration,
        );
        Self {
            t_s: Num(s.t),
            x: Num(p.x),
            y: Num(p.y),
            z: Num(p.z),
            vx: Num(v.x),
            vy: Num(v.y),
            vz: Num(v.z),
            speed: Num(v.length()),
            ax: Num(a.x),
            ay: Num(a.y),
            az: Num(a.z),
            accel: Num(a.length()),
            u_rad_s: Num(s.rate),
            target: s
                .target
                .and_then(|i| names.get(i))
                .cloned()
                .unwrap_or_default(),
            control_cost: Num(s.control_cost),
            accel_cost: Num(s.accel_cost),
            cmd_ax: Num(c.x),
            cmd_ay: Num(c.y),
            cmd_az: Num(c.z),
            saturation: Num(s.saturation),
            limit_flags: s.limits.0,
            geometry_limited: s.geometry_limited as u8,
        }
    }

    fn into_sample(self, names: &[String]) -> VehicleSample {
        VehicleSample {
            t: self.t_s.0,
            position: DVec3::new(self.x.0, self.y.0, self.z.0),
            velocity: DVec3::new(self.vx.0, self.vy.0, self.vz.0),
            acceleration: DVec3::new(self.ax.0, self.ay.0, self.az.0),
            rate: self.u_rad_s.0,
            target: names.iter().position(|n| *n == self.target),
            control_cost: self.control_cost.0,
            accel_cost: self.accel_cost.0,
            commanded_acceleration: DVec3::new(self.cmd_ax.0, self.cmd_ay.0, self.cmd_az.0),
            saturation: self.saturation.0,
            limits: LimitFlags(self.limit_flags),
            geometry_limited: self.geometry_limited == 1,
        }
    }
}

/// One row of a pair time-series CSV (columns [`PAIR_COLUMNS`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PairRow {
    t_s: Num,
    rx: Num,
    ry: Num,
    rz: Num,
    vx: Num,
    vy: Num,
    vz: Num,
    ax: Num,
    ay: Num,
    az: Num,
    distance: Num,
    speed: Num,
    radial_speed: Num,
    tangential_speed: Num,
    accel: Num,
    etc_s: Num,
    encounter_angle_rad: Num,
    encounter_angle_rate_rad_s: Num,
    miss_angle_rad: Num,
    to_evade_angle_rad: Num,
    miss_distance: Num,
    threat_state: Num,
    u_rad_s: Num,
    threat: u8,
    status: String,
    est_rx: Num,
    est_ry: Num,
    est_rz: Num,
    est_vx: Num,
    est_vy: Num,
    est_vz: Num,
    est_position_std: Num,
    track_status: String,
}

impl PairRow {
    fn from_sample(s: &PairSample) -> Self {
        let (r, v, a) = (
            s.relative_position,
            s.relative_velocity,
            s.relative_acceleration,
        );
        let nan3 = DVec3::splat(f64::NAN);
        let (er, ev, std, ts) = match &s.track {
            Some(t) => (
                t.relative_position.unwrap_or(nan3),
                t.relative_velocity.unwrap_or(nan3),
                t.position_std,
                track_status_name(t.status).to_string(),
            ),
            None => (nan3, nan3, f64::NAN, String::new()),
        };
        Self {
            t_s: Num(s.t),
            rx: Num(r.x),
            ry: Num(r.y),
            rz: Num(r.z),
            vx: Num(v.x),
            vy: Num(v.y),
            vz: Num(v.z),
            ax: Num(a.x),
            ay: Num(a.y),
            az: Num(a.z),
            distance: Num(s.distance),
            speed: Num(s.speed),
            radial_speed: Num(s.radial_speed),
            tangential_speed: Num(s.tangential_speed),
            accel: Num(a.length()),
            etc_s: Num(s.time_to_collide_s),
            encounter_angle_rad: Num(s.encounter_angle),
            encounter_angle_rate_rad_s: Num(s.encounter_angle_rate.unwrap_or(f64::NAN)),
            miss_angle_rad: Num(s.miss_angle),
            to_evade_angle_rad: Num(s.miss_angle - s.encounter_angle),
            miss_distance: Num(s.miss_distance),
            threat_state: Num(s.threat_state),
            u_rad_s: Num(s.rate),
            threat: s.threat as u8,
            status: status_name(s.status).to_string(),
            est_rx: Num(er.x),
            est_ry: Num(er.y),
            est_rz: Num(er.z),
            est_vx: Num(ev.x),
            est_vy: Num(ev.y),
            est_vz: Num(ev.z),
            est_position_std: Num(std),
            track_status: ts,
        }
    }

    fn into_sample(self) -> Result<PairSample, String> {
        let status = status_from_name(&self.status)
            .ok_or_else(|| format!("unknown status {:?}", self.status))?;
        let track = if self.track_status.is_empty() {
            None
        } else {
            let v = |x: Num, y: Num, z: Num| (!x.0.is_nan()).then(|| DVec3::new(x.0, y.0, z.0));
            Some(TrackSnapshot {
                status: track_status_from_name(&self.track_status)
                    .ok_or_else(|| format!("unknown track status {:?}", self.track_status))?,
                relative_position: v(self.est_rx, self.est_ry, self.est_rz),
                relative_velocity: v(self.est_vx, self.est_vy, self.est_vz),
                position_std: self.est_position_std.0,
            })
        };
        let rate = self.encounter_angle_rate_rad_s.0;
        Ok(PairSample {
            t: self.t_s.0,
            relative_position: DVec3::new(self.rx.0, self.ry.0, self.rz.0),
            relative_velocity: DVec3::new(self.vx.0, self.vy.0, self.vz.0),
            relative_acceleration: DVec3::new(self.ax.0, self.ay.0, self.az.0),
            distance: self.distance.0,
            speed: self.speed.0,
            radial_speed: self.radial_speed.0,
            tangential_speed: self.tangential_speed.0,
            time_to_collide_s: self.etc_s.0,
            encounter_angle: self.encounter_angle_rad.0,
            encounter_angle_rate: (!rate.is_nan()).then_some(rate),
            miss_angle: self.miss_angle_rad.0,
            miss_distance: self.miss_distance.0,
            threat_state: self.threat_state.0,
            rate: self.u_rad_s.0,
            threat: self.threat == 1,
            status,
            track,
        })
    }
}

/// Writes a vehicle's time series as CSV (header [`VEHICLE_COLUMNS`]);
/// `names` gives the target's name (quoted by the CSV writer when needed).
pub fn write_vehicle_csv<W: Write>(
    w: W,
    series: &[VehicleSample],
    names: &[String],
) -> io::Result<()> {
    let mut out = csv::Writer::from_writer(w);
    for s in series {
        out.serialize(VehicleRow::from_sample(s, names))
            .map_err(io::Error::other)?;
    }
    out.flush()
}

/// Writes a pair's time series as CSV (header [`PAIR_COLUMNS`]).
pub fn write_pair_csv<W: Write>(w: W, series: &[PairSample]) -> io::Result<()> {
    let mut out = csv::Writer::from_writer(w);
    for s in series {
        out.serialize(PairRow::from_sample(s))
            .map_err(io::Error::other)?;
    }
    out.flush()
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

fn csv_error(e: csv::Error) -> ReadError {
    let line = e.position().map(|p| p.line() as usize).unwrap_or(1);
    let message = match e.kind() {
        csv::ErrorKind::UnequalLengths {
            expected_len, len, ..
        } => format!("expected {expected_len} fields, found {len}"),
        csv::ErrorKind::Deserialize { err, .. } => match err.field() {
            Some(k) => format!("column {}: {}", k + 1, err.kind()),
            None => err.kind().to_string(),
        },
        csv::ErrorKind::Io(e) => return ReadError::Io(io::Error::new(e.kind(), e.to_string())),
        csv::ErrorKind::Utf8 { err, .. } => format!("not UTF-8: {err}"),
        _ => e.to_string(),
    };
    ReadError::Format { line, message }
}

fn read_rows<R: io::Read, T: serde::de::DeserializeOwned>(
    r: R,
    expected: &str,
) -> Result<Vec<(usize, T)>, ReadError> {
    let mut rd = csv::ReaderBuilder::new().from_reader(r);
    let header = rd.headers().map_err(csv_error)?.clone();
    let got: Vec<&str> = header.iter().collect();
    if got.is_empty() || (got.len() == 1 && got[0].is_empty()) {
        return Err(ReadError::Format {
            line: 1,
            message: "empty file".into(),
        });
    }
    if got.join(",") != expected {
        return Err(ReadError::Format {
            line: 1,
            message: format!("unexpected header {:?}", got.join(",")),
        });
    }
    let mut out = Vec::new();
    for row in rd.deserialize() {
        let row: T = row.map_err(csv_error)?;
        out.push((out.len() + 2, row));
    }
    Ok(out)
}

/// Reads a vehicle time series written by [`write_vehicle_csv`]; the target is
/// looked up in `names`.
pub fn read_vehicle_csv<R: BufRead>(
    r: R,
    names: &[String],
) -> Result<Vec<VehicleSample>, ReadError> {
    Ok(read_rows::<_, VehicleRow>(r, VEHICLE_COLUMNS)?
        .into_iter()
        .map(|(_, row)| row.into_sample(names))
        .collect())
}

/// Reads a pair time series written by [`write_pair_csv`].
pub fn read_pair_csv<R: BufRead>(r: R) -> Result<Vec<PairSample>, ReadError> {
    read_rows::<_, PairRow>(r, PAIR_COLUMNS)?
        .into_iter()
        .map(|(line, row)| {
            row.into_sample()
                .map_err(|message| ReadError::Format { line, message })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(target: Option<usize>) -> VehicleSample {
        VehicleSample {
            t: 0.5,
            position: DVec3::new(1.0, -2.0, 3.0),
            velocity: DVec3::new(0.0, 6.0, 0.0),
            acceleration: DVec3::new(0.1, 0.0, 0.0),
            rate: 0.25,
            target,
            control_cost: 1e-3,
            accel_cost: f64::INFINITY,
            commanded_acceleration: DVec3::new(0.1, 0.0, f64::NAN),
            saturation: 1.0,
            limits: LimitFlags(5),
            geometry_limited: true,
        }
    }

    #[test]
    fn vehicle_rows_round_trip_with_quoted_names() {
        // A target name with a comma (refused by scenario validation, but
        // the CSV layer must not corrupt it either).
        let names = vec!["A".to_string(), "B,y".to_string()];
        let series = vec![sample(Some(1)), sample(None)];
        let mut buf = Vec::new();
        write_vehicle_csv(&mut buf, &series, &names).unwrap();
        let text = String::from_utf8(buf.clone()).unwrap();
        assert!(text.starts_with(VEHICLE_COLUMNS));
        assert!(text.contains("\"B,y\""));
        let back = read_vehicle_csv(&buf[..], &names).unwrap();
        assert_eq!(back[0].target, Some(1));
        assert_eq!(back[1].target, None);
        assert_eq!(back[0].accel_cost, f64::INFINITY);
        assert!(back[0].commanded_acceleration.z.is_nan());
        assert_eq!(back[0].position, series[0].position);
        assert_eq!(back[0].limits, LimitFlags(5));
    }

    #[test]
    fn a_short_row_names_its_line() {
        let mut buf = Vec::new();
        write_vehicle_csv(&mut buf, &[sample(None)], &[]).unwrap();
        let mut text = String::from_utf8(buf).unwrap();
        text.push_str("1,2,3\n");
        match read_vehicle_csv(text.as_bytes(), &[]) {
            Err(ReadError::Format { line, message }) => {
                assert_eq!(line, 3);
                assert!(message.contains("expected 22 fields, found 3"), "{message}");
            }
            other => panic!("{other:?}"),
        }
    }
}
