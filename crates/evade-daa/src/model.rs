//! The encounter model a `.daa` file is read into, the ownship-centred local
//! frame of each time step, and the per-pair metrics DAIDALUS reports.

use std::collections::HashMap;

use evade_core::{horizontal_closest_approach, Body, DVec3};

use crate::geo::{EnuProjection, LatLonAlt};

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
            extras: Vec::new(),
            line: 0,
        }
    }
}

/// The states of one aircraft, in file order.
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
    /// Position, m: x east and y north of the ownship, z altitude.
    pub position_m: DVec3,
    /// Velocity, m/s.
    pub velocity_mps: DVec3,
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
    /// Every other aircraft with a state at exactly this time, in aircraft
    /// order.
    pub intruders: Vec<LocalState>,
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
            horizontal_separation_m: s.x.hypot(s.y),
            vertical_separation_m: s.z.abs(),
            horizontal_closure_rate_mps: v.x.hypot(v.y),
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

    /// Every time step at which the ownship has a state, in increasing time,
    /// with the ownship and the intruders present at exactly that time in the
    /// ownship-centred local frame.
    ///
    /// A geodetic file is re-projected about the ownship at each step, as
    /// DAIDALUS does: the tangent plane touches the sphere under the ownship
    /// (at altitude 0), so the ownship sits at x = y = 0 and z is altitude.
    /// A Euclidean file is shifted so the ownship is at x = y = 0.
    pub fn steps(&self) -> Vec<Step> {
        let Some(own_track) = self.ownship() else {
            return Vec::new();
        };
        let mut own_states: Vec<&State> = own_track.states.iter().collect();
        own_states.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
        // Each intruder's states by time (the last one wins should a track
        // built in code repeat a time).
        let by_time: Vec<HashMap<u64, &State>> = self
            .aircraft
            .iter()
            .map(|t| t.states.iter().map(|s| (time_key(s.time_s), s)).collect())
            .collect();
        own_states
            .into_iter()
            .map(|own| {
                let local = Localizer::new(own);
                let key = time_key(own.time_s);
                let intruders = by_time
                    .iter()
                    .enumerate()
                    .skip(1)
                    .filter_map(|(k, m)| m.get(&key).map(|s| local.apply(k, s)))
                    .collect();
                Step {
                    time_s: own.time_s,
                    ownship: local.apply(0, own),
                    intruders,
                }
            })
            .collect()
    }

    /// The DAIDALUS-comparable rows: for each step, one row per intruder
    /// present (DAIDALUS's `DaidalusAlerting` output has one line per time and
    /// traffic aircraft).
    pub fn daidalus_rows(&self) -> Vec<DaidalusRow> {
        let own_name = self.ownship().map(|t| t.name.clone()).unwrap_or_default();
        self.steps()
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
}

impl Localizer {
    fn new(own: &State) -> Self {
        Self {
            projection: own
                .geodetic
                .map(|g| EnuProjection::new(g.position.zero_alt())),
            shift: DVec3::new(own.position_m.x, own.position_m.y, 0.0),
        }
    }

    fn apply(&self, aircraft: usize, s: &State) -> LocalState {
        match (&self.projection, &s.geodetic) {
            (Some(p), Some(g)) => LocalState {
                aircraft,
                position_m: p.project(g.position),
                velocity_mps: p.project_velocity(g.position, g.velocity_enu_mps),
            },
            // A Euclidean file, or states built in code that mix the forms:
            // the world frame shifted to the ownship.
            _ => LocalState {
                aircraft,
                position_m: s.position_m - self.shift,
                velocity_mps: s.velocity_mps,
            },
        }
    }
}
