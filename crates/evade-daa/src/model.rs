//! The encounter model a `.daa` file is read into, the ownship-centred local
//! frame of each time step, and the per-pair metrics DAIDALUS reports.

use std::collections::HashMap;

use evade_core::{horizontal_closest_approach, Body, DVec3};

use crate::error::EncounterError;
use crate::geo::{linear_initial, EnuProjection, LatLonAlt};
pub use crate::wind::{AirData, Wind, WindSetting};

/// How the file gave positions.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PositionForm {
    /// `lat lon alt`: geodetic.
    Geodetic,
    /// `sx sy sz` (or `east north alt`): local Euclidean.
    Euclidean,
}

/// How the file gave velocities.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VelocityForm {
    /// `vx vy vz`: east, north and up components.
    Cartesian,
    /// `trk gs vs`: track clockwise from north, ground speed, vertical speed.
    TrackGroundSpeed,
}

/// A column of the file the reader did not interpret, kept as it is.
#[derive(Clone, Debug, PartialEq)]
pub struct ExtraColumn {
    /// Column name as written in the header.
    pub name: String,
    /// Unit as written on the units line (without brackets), if any.
    pub unit: Option<String>,
}

/// The value of an extra column in one row, in the file's own unit (extra
/// columns are not converted).
#[derive(Clone, Debug, PartialEq)]
pub enum ExtraValue {
    /// The field parses as a number.
    Number(f64),
    /// The field as written, when it is not a number.
    Text(String),
}

impl ExtraValue {
    /// The number, when the field is one.
    pub fn as_f64(&self) -> Option<f64> {
        match self {
            ExtraValue::Number(x) => Some(*x),
            ExtraValue::Text(_) => None,
        }
    }
}

/// The geodetic state a geodetic file gave, kept so that each time step can be
/// projected about the ownship as DAIDALUS does.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Geodetic {
    /// Position (radians, metres).
    pub position: LatLonAlt,
    /// Velocity in the local east, north, up axes at the aircraft, m/s.
    pub velocity_enu_mps: DVec3,
}

/// One aircraft state: one row of the file, in SI.
#[derive(Clone, Debug, PartialEq)]
pub struct State {
    /// Time, s (the row's index within its aircraft when the file has no
    /// `time` column).
    pub time_s: f64,
    /// Position in the encounter's world frame (x east, y north, z up), m.
    /// For a geodetic file this is the projection about
    /// [`Encounter::reference`]; use [`Encounter::steps`] for DAIDALUS's
    /// per-step projection.
    pub position_m: DVec3,
    /// Velocity in the world frame, m/s (projected like the position for a
    /// geodetic file).
    pub velocity_mps: DVec3,
    /// The geodetic state as the file gave it, for a geodetic file.
    pub geodetic: Option<Geodetic>,
    /// The air velocity the row gave (`heading` and `airspeed` columns, also
    /// kept among the extras), if any.
    pub air: Option<AirData>,
    /// Values of the extra columns, in the order of
    /// [`Encounter::extra_columns`] (empty for states built in code).
    pub extras: Vec<ExtraValue>,
    /// 1-based line of the file the state was read from (0 when built in code).
    pub line: usize,
}

impl State {
    /// A state in a Euclidean world frame, without extras.
    pub fn new(time_s: f64, position_m: DVec3, velocity_mps: DVec3) -> Self {
        Self {
            time_s,
            position_m,
            velocity_mps,
            geodetic: None,
            air: None,
            extras: Vec::new(),
            line: 0,
        }
    }

    /// The ground velocity in the aircraft's own east/north/up axes, m/s
    /// (for a geodetic state, as the file gave it; otherwise the world-frame
    /// velocity, whose axes are east, north, up).
    pub fn ground_velocity_enu_mps(&self) -> DVec3 {
        match &self.geodetic {
            Some(g) => g.velocity_enu_mps,
            None => self.velocity_mps,
        }
    }
}

/// The states of one aircraft, in increasing time (the reader sorts them).
#[derive(Clone, Debug, PartialEq)]
pub struct Track {
    /// Aircraft name.
    pub name: String,
    /// Its states.
    pub states: Vec<State>,
}

impl Track {
    /// The state at exactly `time_s`, if any.
    pub fn state_at(&self, time_s: f64) -> Option<&State> {
        self.states.iter().find(|s| s.time_s == time_s)
    }
}

/// A whole encounter file.
#[derive(Clone, Debug, PartialEq)]
pub struct Encounter {
    /// The aircraft in order of first appearance; the first is the ownship.
    pub aircraft: Vec<Track>,
    /// How the file gave positions.
    pub position_form: PositionForm,
    /// How the file gave velocities.
    pub velocity_form: VelocityForm,
    /// For a geodetic file, the origin of the world frame of
    /// [`State::position_m`]: the ownship's first position at altitude 0.
    pub reference: Option<LatLonAlt>,
    /// Whether the file had a `time` column.
    pub has_time: bool,
    /// The columns kept uninterpreted, in header order.
    pub extra_columns: Vec<ExtraColumn>,
}

/// A state in the ownship-centred local frame of one time step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LocalState {
    /// Index of the aircraft in [`Encounter::aircraft`].
    pub aircraft: usize,
    /// Position, m: x east and y north of the ownship, z altitude (for an
    /// intruder reported at another time, projected to the step's time).
    pub position_m: DVec3,
    /// The velocity DAIDALUS computes with, m/s: the *air* velocity (ground
    /// velocity minus the step's wind, in the aircraft's own axes, then
    /// projected), which is the ground velocity when the air is calm
    /// (`TrafficState.velocityXYZ`).
    pub velocity_mps: DVec3,
    /// The ground velocity, projected the same way, m/s.
    pub ground_velocity_mps: DVec3,
    /// Time of the recorded state this one comes from, s (the step's time,
    /// or an earlier one for an intruder extrapolated to it).
    pub source_time_s: f64,
}

impl LocalState {
    /// This state as an [`evade_core::Body`] with forbidden-sphere `radius_m`.
    pub fn to_body(&self, radius_m: f64) -> Body {
        Body::new(self.position_m, self.velocity_mps, radius_m)
    }
}

/// All aircraft at one time at which the ownship has a state, in the
/// ownship-centred local frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Step {
    /// Time, s.
    pub time_s: f64,
    /// The ownship.
    pub ownship: LocalState,
    /// Every other aircraft with a state usable at this time (see
    /// [`IntruderTiming`]), in aircraft order.
    pub intruders: Vec<LocalState>,
    /// The wind applied at this step, east/north/up, m/s.
    pub wind: Wind,
}

/// Which state of an intruder a step uses when it has none at exactly the
/// ownship's time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum IntruderTiming {
    /// Only a state at exactly the ownship's time, as `DaidalusFileWalker`
    /// reads a file (a window of one time: an aircraft missing at that time
    /// is not traffic at that step).
    Exact,
    /// The intruder's latest state at or before the ownship's time, if it is
    /// at most `max_age_s` old, projected linearly to the ownship's time along
    /// its ground velocity, as `Daidalus.addTrafficState(id, pos, vel, time)`
    /// does (`DaidalusCore.set_traffic_state`: `pos.linear(vel, t_own − t)`;
    /// geodetic states move along their great circle,
    /// [`crate::geo::linear_initial`]). A state at exactly the ownship's
    /// time is used as it is.
    Latest {
        /// Oldest state used, s (DAIDALUS leaves this to the host
        /// application; 10 s is about one radar scan plus a missed one).
        max_age_s: f64,
    },
}

impl Default for IntruderTiming {
    fn default() -> Self {
        IntruderTiming::Latest { max_age_s: 10.0 }
    }
}

/// How [`Encounter::steps_with`] builds each step: the wind and the timing of
/// intruder states. The default reads the file's wind and extrapolates
/// intruder states up to 10 s old.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepOptions {
    /// Where the wind comes from.
    pub wind: WindSetting,
    /// Which intruder states a step uses.
    pub intruder_timing: IntruderTiming,
}

/// A column of the file that nothing interprets, with the reason.
#[derive(Clone, Debug, PartialEq)]
pub struct UnusedColumn {
    /// The column as written in the header.
    pub name: String,
    /// Why it is not used.
    pub reason: String,
}

impl Step {
    /// The DAIDALUS metrics of the ownship against each intruder, in
    /// intruder order.
    pub fn metrics(&self) -> Vec<PairMetrics> {
        self.intruders
            .iter()
            .map(|i| PairMetrics::between(&self.ownship, i))
            .collect()
    }
}

/// The current-state quantities DAIDALUS reports for an ownship–intruder pair
/// (its `ConflictData`), in SI.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairMetrics {
    /// Relative position s = s_own − s_intruder, m.
    pub relative_position_m: DVec3,
    /// Relative velocity v = v_own − v_intruder, m/s.
    pub relative_velocity_mps: DVec3,
    /// Horizontal separation |s_xy|, m.
    pub horizontal_separation_m: f64,
    /// Vertical separation |s_z|, m.
    pub vertical_separation_m: f64,
    /// Horizontal closure rate as DAIDALUS defines it: the magnitude of the
    /// horizontal relative velocity |v_xy|, m/s (not the range rate).
    pub horizontal_closure_rate_mps: f64,
    /// Vertical closure rate |v_z|, m/s.
    pub vertical_closure_rate_mps: f64,
    /// Time to horizontal closest point of approach, s (0 once past it).
    pub tcpa_s: f64,
    /// Horizontal distance at closest approach, m.
    pub dcpa_m: f64,
}

impl PairMetrics {
    /// The metrics of `ownship` against `intruder` (both in one local frame).
    pub fn between(ownship: &LocalState, intruder: &LocalState) -> Self {
        let s = ownship.position_m - intruder.position_m;
        let v = ownship.velocity_mps - intruder.velocity_mps;
        let cpa = horizontal_closest_approach(s, v);
        Self {
            relative_position_m: s,
            relative_velocity_mps: v,
            horizontal_separation_m: libm::hypot(s.x, s.y),
            vertical_separation_m: s.z.abs(),
            horizontal_closure_rate_mps: libm::hypot(v.x, v.y),
            vertical_closure_rate_mps: v.z.abs(),
            tcpa_s: cpa.time_s,
            dcpa_m: cpa.distance,
        }
    }
}

/// One line of DAIDALUS-comparable output: a time, a pair, its metrics.
#[derive(Clone, Debug, PartialEq)]
pub struct DaidalusRow {
    /// Time, s.
    pub time_s: f64,
    /// Ownship name.
    pub ownship: String,
    /// Intruder name.
    pub intruder: String,
    /// Index of the intruder in [`Encounter::aircraft`].
    pub intruder_index: usize,
    /// The metrics.
    pub metrics: PairMetrics,
}

impl Encounter {
    /// The ownship (the first aircraft), if the encounter has any aircraft.
    pub fn ownship(&self) -> Option<&Track> {
        self.aircraft.first()
    }

    /// The aircraft other than the ownship.
    pub fn intruders(&self) -> &[Track] {
        self.aircraft.get(1..).unwrap_or(&[])
    }

    /// Index of the extra column named `name` (case-insensitive).
    pub fn extra_index(&self, name: &str) -> Option<usize> {
        self.extra_columns
            .iter()
            .position(|c| c.name.eq_ignore_ascii_case(name))
    }

    /// [`Encounter::steps_with`] with the default [`StepOptions`] (the
    /// file's wind; intruder states up to 10 s old extrapolated).
    pub fn steps(&self) -> Vec<Step> {
        self.steps_with(&StepOptions::default())
    }

    /// Every time step at which the ownship has a state, in increasing time,
    /// with the ownship and the intruders usable at that time (see
    /// [`IntruderTiming`]) in the ownship-centred local frame, and the wind
    /// (see [`WindSetting`]) applied to every velocity.
    ///
    /// A geodetic file is re-projected about the ownship at each step, as
    /// DAIDALUS does: the tangent plane touches the sphere under the ownship
    /// (at altitude 0), so the ownship sits at x = y = 0 and z is altitude.
    /// A Euclidean file is shifted so the ownship is at x = y = 0.
    pub fn steps_with(&self, options: &StepOptions) -> Vec<Step> {
        let Some(own_track) = self.ownship() else {
            return Vec::new();
        };
        let mut own_states: Vec<&State> = own_track.states.iter().collect();
        own_states.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
        // Each intruder's states by time (for exact matches; the last one
        // wins should a track built in code repeat a time) and in time order
        // (for the latest earlier state).
        let by_time: Vec<HashMap<u64, &State>> = self
            .aircraft
            .iter()
            .map(|t| t.states.iter().map(|s| (time_key(s.time_s), s)).collect())
            .collect();
        let sorted: Vec<Vec<&State>> = self
            .aircraft
            .iter()
            .map(|t| {
                let mut v: Vec<&State> = t.states.iter().collect();
                v.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
                v
            })
            .collect();
        let mut wind = Wind::CALM;
        own_states
            .into_iter()
            .map(|own| {
                wind = match options.wind {
                    WindSetting::Calm => Wind::CALM,
                    WindSetting::Fixed(w) => w,
                    WindSetting::FromFile => match own.air {
                        Some(air) => Wind::from_ground_and_air(own.ground_velocity_enu_mps(), air),
                        None => wind,
                    },
                };
                let local = Localizer::new(own, wind);
                let t = own.time_s;
                let intruders = (1..self.aircraft.len())
                    .filter_map(|k| {
                        let exact = by_time[k].get(&time_key(t)).copied();
                        let state = match options.intruder_timing {
                            IntruderTiming::Exact => exact,
                            IntruderTiming::Latest { max_age_s } => exact.or_else(|| {
                                let list = &sorted[k];
                                let n = list.partition_point(|s| s.time_s <= t);
                                let s = *list.get(n.checked_sub(1)?)?;
                                (t - s.time_s <= max_age_s).then_some(s)
                            }),
                        }?;
                        Some(local.apply(k, state, t))
                    })
                    .collect();
                Step {
                    time_s: t,
                    ownship: local.apply(0, own, t),
                    intruders,
                    wind,
                }
            })
            .collect()
    }

    /// [`Encounter::daidalus_rows_with`] with the default [`StepOptions`].
    pub fn daidalus_rows(&self) -> Vec<DaidalusRow> {
        self.daidalus_rows_with(&StepOptions::default())
    }

    /// The DAIDALUS-comparable rows: for each step, one row per intruder
    /// present (DAIDALUS's `DaidalusAlerting` output has one line per time and
    /// traffic aircraft).
    pub fn daidalus_rows_with(&self, options: &StepOptions) -> Vec<DaidalusRow> {
        let own_name = self.ownship().map(|t| t.name.clone()).unwrap_or_default();
        self.steps_with(options)
            .iter()
            .flat_map(|step| {
                let own_name = own_name.clone();
                step.intruders.iter().map(move |i| DaidalusRow {
                    time_s: step.time_s,
                    ownship: own_name.clone(),
                    intruder: self.aircraft[i.aircraft].name.clone(),
                    intruder_index: i.aircraft,
                    metrics: PairMetrics::between(&step.ownship, i),
                })
            })
            .collect()
    }

    /// Refuses an encounter that cannot be replayed as an ownship against
    /// intruders: one aircraft only, or no intruder state usable at any of
    /// the ownship's times under `options`.
    pub fn check_pairs(&self, options: &StepOptions) -> Result<(), EncounterError> {
        let Some(own) = self.ownship() else {
            return Err(EncounterError::NoIntruder {
                ownship: String::new(),
            });
        };
        if self.intruders().is_empty() {
            return Err(EncounterError::NoIntruder {
                ownship: own.name.clone(),
            });
        }
        if self
            .steps_with(options)
            .iter()
            .all(|s| s.intruders.is_empty())
        {
            let first_s = own.states.first().map_or(0.0, |s| s.time_s);
            let last_s = own.states.last().map_or(0.0, |s| s.time_s);
            let hint = match options.intruder_timing {
                IntruderTiming::Exact => String::new(),
                IntruderTiming::Latest { max_age_s } => {
                    format!(" (an intruder state is used up to {max_age_s} s after its time)")
                }
            };
            return Err(EncounterError::NoCommonTime {
                ownship: own.name.clone(),
                first_s,
                last_s,
                hint,
            });
        }
        Ok(())
    }

    /// The columns of the file that nothing interprets under `options`, each
    /// with the reason: every extra column but `heading` and `airspeed` when
    /// they give the wind (DAIDALUS's `alerter` and sensor-uncertainty
    /// columns are among them), and the air velocity of intruder rows, which
    /// DAIDALUS ignores.
    pub fn unused_columns(&self, options: &StepOptions) -> Vec<UnusedColumn> {
        let is_air =
            |n: &str| n.eq_ignore_ascii_case("heading") || n.eq_ignore_ascii_case("airspeed");
        let has_air =
            self.extra_index("heading").is_some() && self.extra_index("airspeed").is_some();
        let own_air = self
            .ownship()
            .is_some_and(|t| t.states.iter().any(|s| s.air.is_some()));
        let mut out = Vec::new();
        for c in &self.extra_columns {
            let reason = if is_air(&c.name) && has_air {
                match options.wind {
                    WindSetting::FromFile if own_air => continue,
                    WindSetting::FromFile => {
                        "no ownship row gives both `heading` and `airspeed`".to_string()
                    }
                    WindSetting::Calm => "the wind is set to calm".to_string(),
                    WindSetting::Fixed(_) => {
                        "the wind is set explicitly, overriding the file's".to_string()
                    }
                }
            } else if is_air(&c.name) {
                "the wind needs both `heading` and `airspeed`".to_string()
            } else {
                match c.name.to_ascii_lowercase().as_str() {
                    "alerter" => "DAIDALUS's alerter index: the replay has one law".to_string(),
                    n if n.ends_with("_std") => {
                        "sensor uncertainty (DAIDALUS's SUM): not modelled by the replay"
                            .to_string()
                    }
                    _ => "not a column the reader interprets".to_string(),
                }
            };
            out.push(UnusedColumn {
                name: c.name.clone(),
                reason,
            });
        }
        if has_air
            && self
                .intruders()
                .iter()
                .any(|t| t.states.iter().any(|s| s.air.is_some()))
        {
            out.push(UnusedColumn {
                name: "heading, airspeed (intruder rows)".to_string(),
                reason: "DAIDALUS reads the air velocity of the ownship only".to_string(),
            });
        }
        out
    }
}

/// A hashable key equal for equal times (0.0 and −0.0 alike).
pub(crate) fn time_key(t: f64) -> u64 {
    if t == 0.0 {
        0
    } else {
        t.to_bits()
    }
}

/// Maps the states of one step into the ownship-centred frame.
struct Localizer {
    /// DAIDALUS's projection about the ownship, for a geodetic ownship.
    projection: Option<EnuProjection>,
    /// The ownship's horizontal world position, subtracted from states that
    /// have no geodetic form.
    shift: DVec3,
    /// The step's wind, east/north/up, m/s.
    wind: DVec3,
}

impl Localizer {
    fn new(own: &State, wind: Wind) -> Self {
        Self {
            projection: own
                .geodetic
                .map(|g| EnuProjection::new(g.position.zero_alt())),
            shift: DVec3::new(own.position_m.x, own.position_m.y, 0.0),
            wind: wind.to_enu_mps,
        }
    }

    /// State `s` of aircraft `aircraft` at time `t` (projected there along
    /// its ground velocity when it was recorded at another time).
    fn apply(&self, aircraft: usize, s: &State, t: f64) -> LocalState {
        let dt = t - s.time_s;
        match (&self.projection, &s.geodetic) {
            (Some(p), Some(g)) => {
                let pos = if dt == 0.0 {
                    g.position
                } else {
                    linear_initial(g.position, g.velocity_enu_mps, dt)
                };
                let ground = g.velocity_enu_mps;
                LocalState {
                    aircraft,
                    position_m: p.project(pos),
                    velocity_mps: if self.wind == DVec3::ZERO {
                        p.project_velocity(pos, ground)
                    } else {
                        p.project_velocity(pos, ground - self.wind)
                    },
                    ground_velocity_mps: p.project_velocity(pos, ground),
                    source_time_s: s.time_s,
                }
            }
            // A Euclidean file, or states built in code that mix the forms:
            // the world frame shifted to the ownship.
            _ => LocalState {
                aircraft,
                position_m: if dt == 0.0 {
                    s.position_m - self.shift
                } else {
                    s.position_m + s.velocity_mps * dt - self.shift
                },
                velocity_mps: s.velocity_mps - self.wind,
                ground_velocity_mps: s.velocity_mps,
                source_time_s: s.time_s,
            },
        }
    }
}
