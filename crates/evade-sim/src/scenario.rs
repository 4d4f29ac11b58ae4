//! Scenarios: the vehicles, the law's conventions and the integration settings
//! of one simulation, and their TOML form.
//!
//! Every convention of the model is a named option here with the SPEC's
//! default, so a scenario file that leaves them out reproduces the paper.

use crate::sensor::SensorSpec;
use crate::vehicle::{ControlLoop, Preset, VehicleLimits};
use evade_core::{Actuation, DVec3, DegenerateTurn, EvasionZone, LawOptions};
use serde::{Deserialize, Deserializer};
use thiserror::Error;

/// A scenario that could not be used. Occurs when a TOML file is malformed or a
/// value is out of its domain; the message names the field and, for files,
/// the line.
#[derive(Debug, Error, PartialEq)]
pub enum ScenarioError {
    /// The TOML did not parse or a field was missing, unknown or invalid.
    /// The message is toml's, which names the line, column and field.
    #[error("{0}")]
    Toml(String),
    /// A value is out of its domain.
    #[error("{field}: {message}{}", line.map(|l| format!(" (line {l})")).unwrap_or_default())]
    Invalid {
        /// Dotted path of the field, e.g. `vehicle[1].radius`.
        field: String,
        /// What is wrong.
        message: String,
        /// 1-based line in the file, when known.
        line: Option<usize>,
    },
}

impl ScenarioError {
    fn invalid(field: impl Into<String>, message: impl Into<String>) -> Self {
        Self::Invalid {
            field: field.into(),
            message: message.into(),
            line: None,
        }
    }
}

/// When the avoidance law is evaluated.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum ControllerTiming {
    /// At every RK4 stage: the continuous-time law, for reference accuracy
    /// (default).
    #[default]
    EveryStage,
    /// Every `period_s` seconds, the command held in between (a sampled
    /// controller, as on board). The period is rounded to a whole number of
    /// steps.
    Sampled {
        /// Control period, s (≥ dt).
        period_s: f64,
    },
}

/// How a vehicle with several intruders in its zone composes its command.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum MultiIntruderRule {
    /// The paper's rule: respond to the intruder with the greatest threat
    /// state ξ \[29\] (default).
    #[default]
    GreatestThreat,
}

/// One vehicle of a scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct VehicleSpec {
    /// Unique name ("A", "B" in the paper's cases).
    pub name: String,
    /// Forbidden-sphere radius r_i, units (> 0). Paper: 10.
    pub radius: f64,
    /// Initial position, world frame (x east, y north, z up), units.
    pub position: DVec3,
    /// Initial velocity, units/s.
    pub velocity: DVec3,
    /// CA gain k_i ≥ 0; 0 means the vehicle does not evade.
    pub gain: f64,
    /// Actuation mode of this vehicle; default relative.
    pub actuation: Actuation,
    /// Physical limits ([`crate::vehicle`]); `None` (default): unlimited, as
    /// in the paper.
    pub limits: Option<VehicleLimits>,
    /// This vehicle's own sampled controller with latency; `None` (default):
    /// the scenario's [`SimConfig::controller`].
    pub control: Option<ControlLoop>,
    /// Onboard sensor and trackers ([`crate::sensor`]); `None` (default): the
    /// law sees the true state of every other vehicle.
    pub sensor: Option<SensorSpec>,
}

impl VehicleSpec {
    /// A vehicle with the given state and gain, relative actuation, no
    /// limits, no own controller, no sensor.
    pub fn new(name: &str, radius: f64, position: DVec3, velocity: DVec3, gain: f64) -> Self {
        Self {
            name: name.to_string(),
            radius,
            position,
            velocity,
            gain,
            actuation: Actuation::Relative,
            limits: None,
            control: None,
            sensor: None,
        }
    }
}

/// Options of the law shared by every vehicle of a scenario (SPEC §6).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LawConfig {
    /// Clearance r_clear ≥ 0, units. Paper: 5.
    pub clearance: f64,
    /// Evasion-zone radius; default 2R.
    pub zone: EvasionZone,
    /// Degenerate-plane convention; default right turn.
    pub degenerate_turn: DegenerateTurn,
    /// Cap on the commanded rate, rad/s (see [`LawOptions::max_turn_rate`]).
    pub max_turn_rate: f64,
    /// Regularisation of the pole of ξ at d = R, units (see
    /// [`LawOptions::pole_margin`]); default 1e-3.
    pub pole_margin: f64,
    /// Multi-intruder composition; default greatest threat state.
    pub multi_intruder: MultiIntruderRule,
}

impl Default for LawConfig {
    fn default() -> Self {
        let d = LawOptions::default();
        Self {
            clearance: 5.0,
            zone: d.zone,
            degenerate_turn: d.degenerate_turn,
            max_turn_rate: d.max_turn_rate,
            pole_margin: d.pole_margin,
            multi_intruder: MultiIntruderRule::default(),
        }
    }
}

impl LawConfig {
    /// The core's options for a vehicle of gain `gain` and actuation `actuation`.
    pub fn options_for(&self, gain: f64, actuation: Actuation) -> LawOptions {
        LawOptions {
            gain,
            clearance: self.clearance,
            zone: self.zone,
            actuation,
            degenerate_turn: self.degenerate_turn,
            max_turn_rate: self.max_turn_rate,
            pole_margin: self.pole_margin,
            ..LawOptions::default()
        }
    }
}

/// Integration and recording settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimConfig {
    /// Fixed RK4 step, s (> 0). Paper reference: 0.001.
    pub dt: f64,
    /// Simulated time, s (> 0). Paper: 30.
    pub t_end: f64,
    /// Period of the recorded time series, s (≥ dt; rounded to whole steps).
    /// Default 0.01.
    pub sample_period: f64,
    /// When the law is evaluated; default at every RK4 stage.
    pub controller: ControllerTiming,
    /// Allowance for integration error when flagging a clearance violation,
    /// units: a pair violates clearance when d < R − tolerance at some step.
    /// A controlled encounter grazes the protected sphere (SPEC §8), and at
    /// the reference dt = 0.001 RK4 places the graze within about 1e-7 of R
    /// on either side; default 1e-6. Hits (d < r_a + r_b) use no allowance.
    /// The raw `min_separation` is always reported.
    pub violation_tolerance: f64,
    /// Seed of the sensor noise; vehicle i draws from stream i of it
    /// ([`crate::rng::Rng::stream`]). Default 0.
    pub seed: u64,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            dt: 0.001,
            t_end: 30.0,
            sample_period: 0.01,
            controller: ControllerTiming::EveryStage,
            violation_tolerance: 1e-6,
            seed: 0,
        }
    }
}

/// A whole simulation: vehicles, law options, integration settings.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// Short name.
    pub name: String,
    /// What the scenario shows.
    pub description: String,
    /// The vehicles, at least two.
    pub vehicles: Vec<VehicleSpec>,
    /// Law options.
    pub law: LawConfig,
    /// Integration settings.
    pub sim: SimConfig,
}

impl Scenario {
    /// Checks every value's domain; the error names the field.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        let s = &self.sim;
        positive("simulation.dt", s.dt)?;
        positive("simulation.t_end", s.t_end)?;
        positive("simulation.sample_period", s.sample_period)?;
        non_negative("simulation.violation_tolerance", s.violation_tolerance)?;
        if s.sample_period < s.dt {
            return Err(ScenarioError::invalid(
                "simulation.sample_period",
                format!("must be at least dt = {}", s.dt),
            ));
        }
        if s.t_end / s.dt > 1e9 {
            return Err(ScenarioError::invalid(
                "simulation.dt",
                "more than 10^9 steps: use a larger dt or a shorter t_end",
            ));
        }
        if let ControllerTiming::Sampled { period_s } = s.controller {
            positive("simulation.control_period", period_s)?;
            if period_s < s.dt {
                return Err(ScenarioError::invalid(
                    "simulation.control_period",
                    format!("must be at least dt = {}", s.dt),
                ));
            }
        }
        let l = &self.law;
        non_negative("law.clearance", l.clearance)?;
        positive("law.max_turn_rate", l.max_turn_rate)?;
        positive("law.pole_margin", l.pole_margin)?;
        match l.zone {
            EvasionZone::ProtectedMultiple(k) => non_negative("law.zone_factor", k)?,
            EvasionZone::Radius(r) => non_negative("law.zone_radius", r)?,
        }
        if self.vehicles.len() < 2 {
            return Err(ScenarioError::invalid(
                "vehicle",
                format!("needs at least two vehicles, found {}", self.vehicles.len()),
            ));
        }
        for (i, v) in self.vehicles.iter().enumerate() {
            let f = |name: &str| format!("vehicle[{i}].{name}");
            if v.name.trim().is_empty() {
                return Err(ScenarioError::invalid(f("name"), "must not be empty"));
            }
            positive(&f("radius"), v.radius)?;
            non_negative(&f("gain"), v.gain)?;
            finite3(&f("position"), v.position)?;
            finite3(&f("velocity"), v.velocity)?;
            if let Actuation::SpeedPreserving { min_efficiency } = v.actuation {
                if !(min_efficiency > 0.0 && min_efficiency <= 1.0) {
                    return Err(ScenarioError::invalid(
                        f("min_efficiency"),
                        "must be in (0, 1]",
                    ));
                }
            }
            if let Some(l) = &v.limits {
                l.validate()
                    .map_err(|(k, m)| ScenarioError::invalid(f(&format!("limits.{k}")), m))?;
                if let Some(why) = l.envelope_violation(v.velocity) {
                    return Err(ScenarioError::invalid(
                        f("velocity"),
                        format!("outside the vehicle's limits: {why}"),
                    ));
                }
            }
            if let Some(c) = &v.control {
                positive(&f("control_period"), c.period_s)?;
                if c.period_s < s.dt {
                    return Err(ScenarioError::invalid(
                        f("control_period"),
                        format!("must be at least dt = {}", s.dt),
                    ));
                }
                non_negative(&f("latency"), c.latency_s)?;
            }
            if let Some(sensor) = &v.sensor {
                sensor
                    .validate()
                    .map_err(|(k, m)| ScenarioError::invalid(f(&format!("sensor.{k}")), m))?;
                if sensor.period_s < s.dt {
                    return Err(ScenarioError::invalid(
                        f("sensor.period"),
                        format!("must be at least dt = {}", s.dt),
                    ));
                }
            }
            if let Some(j) = self.vehicles[..i].iter().position(|o| o.name == v.name) {
                return Err(ScenarioError::invalid(
                    f("name"),
                    format!("\"{}\" is also the name of vehicle[{j}]", v.name),
                ));
            }
        }
        Ok(())
    }

    /// Parses a scenario from TOML text (see the README for the format).
    /// Unknown fields are rejected; errors name the field and the line.
    pub fn from_toml(text: &str) -> Result<Self, ScenarioError> {
        let file: ScenarioFile =
            toml::from_str(text).map_err(|e| ScenarioError::Toml(e.to_string()))?;
        let line_of =
            |offset: usize| Some(text[..offset.min(text.len())].matches('\n').count() + 1);
        let scenario = file.into_scenario();
        match scenario.and_then(|s| s.validate().map(|()| s)) {
            Ok(scenario) => Ok(scenario),
            Err(ScenarioError::Invalid {
                field,
                message,
                line: None,
            }) => {
                // Point at the line of the offending vehicle or section.
                let line = locate(text, &field).and_then(line_of);
                Err(ScenarioError::Invalid {
                    field,
                    message,
                    line,
                })
            }
            Err(e) => Err(e),
        }
    }

    /// The scenario as TOML text, readable by [`Scenario::from_toml`].
    pub fn to_toml(&self) -> String {
        let mut s = String::new();
        use std::fmt::Write;
        let _ = writeln!(s, "name = {:?}", self.name);
        let _ = writeln!(s, "description = {:?}", self.description);
        let _ = writeln!(s, "\n[simulation]");
        let _ = writeln!(s, "dt = {:?}", self.sim.dt);
        let _ = writeln!(s, "t_end = {:?}", self.sim.t_end);
        let _ = writeln!(s, "sample_period = {:?}", self.sim.sample_period);
        if let ControllerTiming::Sampled { period_s } = self.sim.controller {
            let _ = writeln!(s, "control_period = {period_s:?}");
        }
        let _ = writeln!(
            s,
            "violation_tolerance = {:?}",
            self.sim.violation_tolerance
        );
        if self.sim.seed != 0 {
            let _ = writeln!(s, "seed = {}", self.sim.seed);
        }
        let _ = writeln!(s, "\n[law]");
        let _ = writeln!(s, "clearance = {:?}", self.law.clearance);
        match self.law.zone {
            EvasionZone::ProtectedMultiple(k) => {
                let _ = writeln!(s, "zone_factor = {k:?}");
            }
            EvasionZone::Radius(r) => {
                let _ = writeln!(s, "zone_radius = {r:?}");
            }
        }
        let _ = writeln!(
            s,
            "degenerate_turn = \"{}\"",
            turn_name(self.law.degenerate_turn)
        );
        let _ = writeln!(s, "max_turn_rate = {:?}", self.law.max_turn_rate);
        let _ = writeln!(s, "pole_margin = {:?}", self.law.pole_margin);
        let _ = writeln!(s, "multi_intruder = \"greatest-threat\"");
        for v in &self.vehicles {
            let _ = writeln!(s, "\n[[vehicle]]");
            let _ = writeln!(s, "name = {:?}", v.name);
            let _ = writeln!(s, "radius = {:?}", v.radius);
            let p = v.position;
            let u = v.velocity;
            let _ = writeln!(s, "position = [{:?}, {:?}, {:?}]", p.x, p.y, p.z);
            let _ = writeln!(s, "velocity = [{:?}, {:?}, {:?}]", u.x, u.y, u.z);
            let _ = writeln!(s, "gain = {:?}", v.gain);
            let (name, eff) = actuation_name(v.actuation);
            let _ = writeln!(s, "actuation = \"{name}\"");
            if let Some(e) = eff {
                let _ = writeln!(s, "min_efficiency = {e:?}");
            }
            if let Some(c) = &v.control {
                let _ = writeln!(s, "control_period = {:?}", c.period_s);
                let _ = writeln!(s, "latency = {:?}", c.latency_s);
            }
            let field = |s: &mut String, k: &str, x: f64| {
                if x.is_finite() {
                    let _ = writeln!(s, "{k} = {x:?}");
                }
            };
            if let Some(l) = &v.limits {
                let _ = writeln!(s, "\n[vehicle.limits]");
                field(&mut s, "max_acceleration", l.max_acceleration);
                field(&mut s, "max_turn_rate", l.max_turn_rate);
                field(&mut s, "min_speed", l.min_speed);
                field(&mut s, "max_speed", l.max_speed);
                field(&mut s, "max_climb_rate", l.max_climb_rate);
                field(&mut s, "max_descent_rate", l.max_descent_rate);
            }
            if let Some(z) = &v.sensor {
                let _ = writeln!(s, "\n[vehicle.sensor]");
                field(&mut s, "range", z.range_m);
                field(&mut s, "fov_half_angle_deg", z.fov_half_angle_deg);
                field(&mut s, "range_std", z.range_std);
                field(&mut s, "bearing_std_deg", z.bearing_std_deg);
                field(&mut s, "elevation_std_deg", z.elevation_std_deg);
                field(&mut s, "dropout", z.dropout);
                field(&mut s, "latency", z.latency_s);
                field(&mut s, "period", z.period_s);
                field(&mut s, "process_noise", z.process_noise);
                field(&mut s, "initial_velocity_std", z.initial_velocity_std);
                field(&mut s, "track_timeout", z.track_timeout_s);
                field(&mut s, "confirm_velocity_std", z.confirm_velocity_std);
            }
        }
        s
    }
}

/// TOML name of a degenerate-plane convention.
pub fn turn_name(t: DegenerateTurn) -> &'static str {
    match t {
        DegenerateTurn::Right => "right",
        DegenerateTurn::Left => "left",
        DegenerateTurn::Climb => "climb",
        DegenerateTurn::Descend => "descend",
    }
}

/// TOML name of an actuation mode (and its efficiency floor when it has one).
pub fn actuation_name(a: Actuation) -> (&'static str, Option<f64>) {
    match a {
        Actuation::Relative => ("relative", None),
        Actuation::Gyroscopic => ("gyroscopic", None),
        Actuation::SpeedPreserving { min_efficiency } => ("speed-preserving", Some(min_efficiency)),
    }
}

fn positive(field: &str, x: f64) -> Result<(), ScenarioError> {
    if x.is_finite() && x > 0.0 {
        Ok(())
    } else {
        Err(ScenarioError::invalid(
            field,
            format!("must be a positive finite number, found {x}"),
        ))
    }
}

fn non_negative(field: &str, x: f64) -> Result<(), ScenarioError> {
    if x.is_finite() && x >= 0.0 {
        Ok(())
    } else {
        Err(ScenarioError::invalid(
            field,
            format!("must be a non-negative finite number, found {x}"),
        ))
    }
}

fn finite3(field: &str, v: DVec3) -> Result<(), ScenarioError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(ScenarioError::invalid(
            field,
            format!("must be finite, found [{}, {}, {}]", v.x, v.y, v.z),
        ))
    }
}

/// Byte offset of the line a field path refers to, for error messages:
/// `vehicle[i].key` → the `key` line of the i-th `[[vehicle]]` table (or the
/// table header); `section.key` → that key in `[section]`.
fn locate(text: &str, field: &str) -> Option<usize> {
    let (head, key) = field.split_once('.').unwrap_or((field, ""));
    if let (Some((table, _)), Some((sub, subkey))) = (head.split_once('['), key.split_once('.')) {
        // `vehicle[i].limits.key`: the `[vehicle.limits]` table of the i-th vehicle.
        let start = locate(text, head)?;
        let header = format!("[{table}.{sub}]");
        let array = format!("[[{table}]]");
        let mut o = start;
        let mut found = None;
        for (k, line) in text[start..].split_inclusive('\n').enumerate() {
            let t = line.trim();
            if k > 0 && t.starts_with(&array) {
                break;
            }
            if t.starts_with(&header) {
                found = Some(o);
            } else if found.is_some() && t.starts_with('[') {
                break;
            } else if found.is_some()
                && t.starts_with(subkey)
                && t[subkey.len()..].trim_start().starts_with('=')
            {
                return Some(o);
            }
            o += line.len();
        }
        return found.or(Some(start));
    }
    let mut offset = 0;
    let mut start: Option<usize> = None;
    let mut end = text.len();
    let (header, index) = match head.split_once('[') {
        Some((name, rest)) => (
            format!("[[{name}]]"),
            rest.trim_end_matches(']').parse::<usize>().ok(),
        ),
        None => (format!("[{head}]"), Some(0)),
    };
    let mut seen = 0;
    for line in text.split_inclusive('\n') {
        let t = line.trim();
        if start.is_some() && t.starts_with('[') {
            end = offset;
            break;
        }
        if t.starts_with(&header) {
            if Some(seen) == index {
                start = Some(offset);
            }
            seen += 1;
        }
        offset += line.len();
    }
    let start = start?;
    let mut o = start;
    for line in text[start..end].split_inclusive('\n') {
        let t = line.trim_start();
        if !key.is_empty() && t.starts_with(key) && t[key.len()..].trim_start().starts_with('=') {
            return Some(o);
        }
        o += line.len();
    }
    Some(start)
}

// ---------------------------------------------------------------- TOML form

fn finite<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    let x = f64::deserialize(d)?;
    if x.is_finite() {
        Ok(x)
    } else {
        Err(serde::de::Error::custom(format!(
            "must be finite, found {x}"
        )))
    }
}

fn finite_opt<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
    finite(d).map(Some)
}

fn vec3<'de, D: Deserializer<'de>>(d: D) -> Result<DVec3, D::Error> {
    let v = <[f64; 3]>::deserialize(d)?;
    if v.iter().all(|x| x.is_finite()) {
        Ok(DVec3::from_array(v))
    } else {
        Err(serde::de::Error::custom(format!(
            "must be three finite numbers, found {v:?}"
        )))
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ScenarioFile {
    name: String,
    #[serde(default)]
    description: String,
    #[serde(default)]
    simulation: SimulationFile,
    #[serde(default)]
    law: LawFile,
    #[serde(rename = "vehicle")]
    vehicles: Vec<VehicleFile>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct SimulationFile {
    #[serde(default, deserialize_with = "finite_opt")]
    dt: Option<f64>,
    #[serde(default, deserialize_with = "finite_opt")]
    t_end: Option<f64>,
    #[serde(default, deserialize_with = "finite_opt")]
    sample_period: Option<f64>,
    #[serde(default, deserialize_with = "finite_opt")]
    control_period: Option<f64>,
    #[serde(default, deserialize_with = "finite_opt")]
    violation_tolerance: Option<f64>,
    #[serde(default)]
    seed: Option<u64>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct LawFile {
    #[serde(default, deserialize_with = "finite_opt")]
    clearance: Option<f64>,
    #[serde(default, deserialize_with = "finite_opt")]
    zone_factor: Option<f64>,
    #[serde(default, deserialize_with = "finite_opt")]
    zone_radius: Option<f64>,
    #[serde(default)]
    degenerate_turn: Option<TurnFile>,
    #[serde(default, deserialize_with = "finite_opt")]
    max_turn_rate: Option<f64>,
    #[serde(default, deserialize_with = "finite_opt")]
    pole_margin: Option<f64>,
    #[serde(default)]
    multi_intruder: Option<MultiFile>,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "kebab-case")]
enum TurnFile {
    Right,
    Left,
    Climb,
    Descend,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "kebab-case")]
enum MultiFile {
    GreatestThreat,
}

#[derive(Deserialize, Clone, Copy, Default)]
#[serde(rename_all = "kebab-case")]
enum ActuationFile {
    #[default]
    Relative,
    Gyroscopic,
    SpeedPreserving,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct VehicleFile {
    name: String,
    #[serde(deserialize_with = "finite")]
    radius: f64,
    #[serde(deserialize_with = "vec3")]
    position: DVec3,
    #[serde(deserialize_with = "vec3")]
    velocity: DVec3,
    #[serde(default, deserialize_with = "finite_opt")]
    gain: Option<f64>,
    #[serde(default)]
    actuation: ActuationFile,
    #[serde(default, deserialize_with = "finite_opt")]
    min_efficiency: Option<f64>,
    #[serde(default, deserialize_with = "finite_opt")]
    control_period: Option<f64>,
    #[serde(default, deserialize_with = "finite_opt")]
    latency: Option<f64>,
    #[serde(default)]
    limits: Option<LimitsFile>,
    #[serde(default)]
    sensor: Option<SensorFile>,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "kebab-case")]
enum PresetFile {
    Multirotor,
    FixedWing,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LimitsFile {
    #[serde(default)]
    preset: Option<PresetFile>,
    #[serde(default, deserialize_with = "finite_opt")]
    max_acceleration: Option<f64>,
    #[serde(default, deserialize_with = "finite_opt")]
    max_turn_rate: Option<f64>,
    #[serde(default, deserialize_with = "finite_opt")]
    min_speed: Option<f64>,
    #[serde(default, deserialize_with = "finite_opt")]
    max_speed: Option<f64>,
    #[serde(default, deserialize_with = "finite_opt")]
    max_climb_rate: Option<f64>,
    #[serde(default, deserialize_with = "finite_opt")]
    max_descent_rate: Option<f64>,
}

impl LimitsFile {
    fn into_limits(self) -> VehicleLimits {
        let base = match self.preset {
            None => VehicleLimits::UNLIMITED,
            Some(PresetFile::Multirotor) => Preset::Multirotor.limits(),
            Some(PresetFile::FixedWing) => Preset::FixedWing.limits(),
        };
        VehicleLimits {
            max_acceleration: self.max_acceleration.unwrap_or(base.max_acceleration),
            max_turn_rate: self.max_turn_rate.unwrap_or(base.max_turn_rate),
            min_speed: self.min_speed.unwrap_or(base.min_speed),
            max_speed: self.max_speed.unwrap_or(base.max_speed),
            max_climb_rate: self.max_climb_rate.unwrap_or(base.max_climb_rate),
            max_descent_rate: self.max_descent_rate.unwrap_or(base.max_descent_rate),
        }
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SensorFile {
    #[serde(default, deserialize_with = "finite_opt")]
    range: Option<f64>,
    #[serde(default, deserialize_with = "finite_opt")]
    fov_half_angle_deg: Option<f64>,
    #[serde(default, deserialize_with = "finite_opt")]
    range_std: Option<f64>,
    #[serde(default, deserialize_with = "finite_opt")]
    bearing_std_deg: Option<f64>,
    #[serde(default, deserialize_with = "finite_opt")]
    elevation_std_deg: Option<f64>,
    #[serde(default, deserialize_with = "finite_opt")]
    dropout: Option<f64>,
    #[serde(default, deserialize_with = "finite_opt")]
    latency: Option<f64>,
    #[serde(default, deserialize_with = "finite_opt")]
    period: Option<f64>,
    #[serde(default, deserialize_with = "finite_opt")]
    process_noise: Option<f64>,
    #[serde(default, deserialize_with = "finite_opt")]
    initial_velocity_std: Option<f64>,
    #[serde(default, deserialize_with = "finite_opt")]
    track_timeout: Option<f64>,
    #[serde(default, deserialize_with = "finite_opt")]
    confirm_velocity_std: Option<f64>,
}

impl SensorFile {
    fn into_spec(self) -> SensorSpec {
        let d = SensorSpec::default();
        SensorSpec {
            range_m: self.range.unwrap_or(d.range_m),
            fov_half_angle_deg: self.fov_half_angle_deg.unwrap_or(d.fov_half_angle_deg),
            range_std: self.range_std.unwrap_or(d.range_std),
            bearing_std_deg: self.bearing_std_deg.unwrap_or(d.bearing_std_deg),
            elevation_std_deg: self.elevation_std_deg.unwrap_or(d.elevation_std_deg),
            dropout: self.dropout.unwrap_or(d.dropout),
            latency_s: self.latency.unwrap_or(d.latency_s),
            period_s: self.period.unwrap_or(d.period_s),
            process_noise: self.process_noise.unwrap_or(d.process_noise),
            initial_velocity_std: self.initial_velocity_std.unwrap_or(d.initial_velocity_std),
            track_timeout_s: self.track_timeout.unwrap_or(d.track_timeout_s),
            confirm_velocity_std: self.confirm_velocity_std.unwrap_or(d.confirm_velocity_std),
        }
    }
}

impl ScenarioFile {
    fn into_scenario(self) -> Result<Scenario, ScenarioError> {
        let sim_default = SimConfig::default();
        let law_default = LawConfig::default();
        let sim = SimConfig {
            dt: self.simulation.dt.unwrap_or(sim_default.dt),
            t_end: self.simulation.t_end.unwrap_or(sim_default.t_end),
            sample_period: self
                .simulation
                .sample_period
                .unwrap_or(sim_default.sample_period),
            controller: match self.simulation.control_period {
                Some(p) => ControllerTiming::Sampled { period_s: p },
                None => ControllerTiming::EveryStage,
            },
            violation_tolerance: self
                .simulation
                .violation_tolerance
                .unwrap_or(sim_default.violation_tolerance),
            seed: self.simulation.seed.unwrap_or(sim_default.seed),
        };
        let zone = match (self.law.zone_radius, self.law.zone_factor) {
            (Some(r), _) => EvasionZone::Radius(r),
            (None, Some(k)) => EvasionZone::ProtectedMultiple(k),
            (None, None) => law_default.zone,
        };
        let law = LawConfig {
            clearance: self.law.clearance.unwrap_or(law_default.clearance),
            zone,
            degenerate_turn: match self.law.degenerate_turn {
                None => law_default.degenerate_turn,
                Some(TurnFile::Right) => DegenerateTurn::Right,
                Some(TurnFile::Left) => DegenerateTurn::Left,
                Some(TurnFile::Climb) => DegenerateTurn::Climb,
                Some(TurnFile::Descend) => DegenerateTurn::Descend,
            },
            max_turn_rate: self.law.max_turn_rate.unwrap_or(law_default.max_turn_rate),
            pole_margin: self.law.pole_margin.unwrap_or(law_default.pole_margin),
            multi_intruder: match self.law.multi_intruder {
                None | Some(MultiFile::GreatestThreat) => MultiIntruderRule::GreatestThreat,
            },
        };
        let mut vehicles = Vec::new();
        for (i, v) in self.vehicles.into_iter().enumerate() {
            let control = match (v.control_period, v.latency) {
                (Some(p), l) => Some(ControlLoop {
                    period_s: p,
                    latency_s: l.unwrap_or(0.0),
                }),
                (None, None) => None,
                (None, Some(l)) => match sim.controller {
                    ControllerTiming::Sampled { period_s } => Some(ControlLoop {
                        period_s,
                        latency_s: l,
                    }),
                    ControllerTiming::EveryStage => {
                        return Err(ScenarioError::invalid(
                            format!("vehicle[{i}].latency"),
                            "needs a control period (vehicle control_period or simulation.control_period)",
                        ))
                    }
                },
            };
            vehicles.push(VehicleSpec {
                name: v.name,
                radius: v.radius,
                position: v.position,
                velocity: v.velocity,
                gain: v.gain.unwrap_or(0.0),
                actuation: match v.actuation {
                    ActuationFile::Relative => Actuation::Relative,
                    ActuationFile::Gyroscopic => Actuation::Gyroscopic,
                    ActuationFile::SpeedPreserving => Actuation::SpeedPreserving {
                        min_efficiency: v.min_efficiency.unwrap_or(0.1),
                    },
                },
                limits: v.limits.map(LimitsFile::into_limits),
                control,
                sensor: v.sensor.map(SensorFile::into_spec),
            });
        }
        Ok(Scenario {
            name: self.name,
            description: self.description,
            vehicles,
            law,
            sim,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = r#"
name = "t"
[law]
clearance = 5
[[vehicle]]
name = "A"
radius = 10
position = [0, -46, 0]
velocity = [0, 6, 0]
gain = 1
[[vehicle]]
name = "B"
radius = 10
position = [-46, 0, 0]
velocity = [6, 0, 0]
"#;

    #[test]
    fn parses_with_defaults() {
        let s = Scenario::from_toml(GOOD).unwrap();
        assert_eq!(s.vehicles.len(), 2);
        assert_eq!(s.vehicles[1].gain, 0.0);
        assert_eq!(s.sim.dt, 0.001);
        assert_eq!(s.law.zone, EvasionZone::ProtectedMultiple(2.0));
    }

    #[test]
    fn round_trips_through_toml() {
        let s = Scenario::from_toml(GOOD).unwrap();
        let again = Scenario::from_toml(&s.to_toml()).unwrap();
        assert_eq!(s, again);
    }

    #[test]
    fn typo_names_field_and_line() {
        let bad = GOOD.replace("gain = 1", "gian = 1");
        let e = Scenario::from_toml(&bad).unwrap_err().to_string();
        assert!(e.contains("gian") && e.contains("line 10"), "{e}");
    }

    #[test]
    fn missing_field_is_named() {
        let bad = GOOD.replace("radius = 10\nposition = [-46", "position = [-46");
        let e = Scenario::from_toml(&bad).unwrap_err().to_string();
        assert!(e.contains("radius"), "{e}");
    }

    #[test]
    fn negative_radius_names_field_and_line() {
        let bad = GOOD.replace(
            "radius = 10\nposition = [-46",
            "radius = -10\nposition = [-46",
        );
        let e = Scenario::from_toml(&bad).unwrap_err();
        assert_eq!(
            e,
            ScenarioError::Invalid {
                field: "vehicle[1].radius".into(),
                message: "must be a positive finite number, found -10".into(),
                line: Some(13),
            }
        );
    }

    #[test]
    fn nan_and_bad_dt_and_duplicate_names() {
        let e = Scenario::from_toml(&GOOD.replace("[0, 6, 0]", "[0, nan, 0]"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("velocity") && e.contains("finite"), "{e}");
        let e = Scenario::from_toml(&format!("{GOOD}\n[simulation]\ndt = 0\n"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("simulation.dt") && e.contains("line 18"), "{e}");
        let e = Scenario::from_toml(&GOOD.replace("name = \"B\"", "name = \"A\""))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("vehicle[1].name") && e.contains("line 12"),
            "{e}"
        );
    }
}
