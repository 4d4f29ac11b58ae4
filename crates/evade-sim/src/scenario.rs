//! Scenarios: the vehicles, the law's conventions and the integration settings
//! of one simulation, and their TOML form.
//!
//! Every convention of the model is a named option here with the model's
//! default, so a scenario file that leaves them out reproduces the paper.

use crate::files;
use crate::guidance::WhenIdle;
use crate::methods::{
    Cbf, CbfSettings, LawController, Method, Orca, OrcaSettings, PotentialField,
    PotentialFieldSettings, RobustController, VelocityObstacle, VoSettings,
};
use crate::sensor::SensorSpec;
use crate::vehicle::{ControlLoop, Preset, VehicleLimits};
use evade_core::{
    Actuation, DVec3, DegenerateTurn, EvasionZone, Law, LawOptions, RobustLaw, RobustOptions,
};
use serde::{Deserialize, Deserializer, Serialize};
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
    /// Its avoidance method; default the kinematic law (`cts`) with `gain`.
    pub method: MethodChoice,
    /// What it flies while its method is idle; default: keep its velocity
    /// (the paper's vehicles).
    pub when_idle: WhenIdle,
    /// Time constant with which it tracks velocity demands (orca, vo,
    /// potential-field attraction) and, with `when_idle = "track"`, its
    /// initial velocity, s. Default 0.5.
    pub tracking_time: f64,
}

/// The avoidance method a scenario vehicle flies (its parameters are the
/// scenario's `[law]`, `[orca]`, `[vo]`, `[potential_field]`, `[cbf]` sections).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum MethodChoice {
    /// The kinematic collision-threat law with the vehicle's `gain` (0: it
    /// does not evade).
    #[default]
    Cts,
    /// No avoidance.
    None,
    /// ORCA (`dodgy_3d`).
    Orca,
    /// A velocity obstacle.
    Vo,
    /// A potential field.
    PotentialField,
    /// A control-barrier-function safety filter.
    Cbf,
}

impl MethodChoice {
    /// Every choice, in the order of the documentation.
    pub const ALL: [MethodChoice; 6] = [
        MethodChoice::Cts,
        MethodChoice::None,
        MethodChoice::Orca,
        MethodChoice::Vo,
        MethodChoice::PotentialField,
        MethodChoice::Cbf,
    ];

    /// Its name in files.
    pub fn name(self) -> &'static str {
        match self {
            MethodChoice::Cts => "cts",
            MethodChoice::None => "none",
            MethodChoice::Orca => "orca",
            MethodChoice::Vo => "vo",
            MethodChoice::PotentialField => "potential-field",
            MethodChoice::Cbf => "cbf",
        }
    }

    /// The choice named `name`.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.name() == name)
    }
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
            method: MethodChoice::Cts,
            when_idle: WhenIdle::Hold,
            tracking_time: 0.5,
        }
    }
}

/// Options of the law shared by every vehicle of a scenario (MODEL §6).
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
    /// The law's profile for `method = "cts"`: the paper's (default in
    /// scenario files, so that the paper's cases are what the paper flew)
    /// or the robust one (MODEL §9), with its default pieces and the delay
    /// of the vehicle's sensor and control loop.
    pub profile: Profile,
}

/// The profile of the law (`[law] profile` in scenario files).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Profile {
    /// The paper's law (MODEL §6), bit for bit.
    #[default]
    Paper,
    /// The robust profile (MODEL §9, `evade_core::robust`).
    Robust,
}

impl Profile {
    /// Its name in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Profile::Paper => "paper",
            Profile::Robust => "robust",
        }
    }

    /// The profile of `name`, if any.
    pub fn from_name(name: &str) -> Option<Self> {
        [Profile::Paper, Profile::Robust]
            .into_iter()
            .find(|p| p.name() == name)
    }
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
            profile: Profile::default(),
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
    /// A controlled encounter grazes the protected sphere (MODEL §8), and at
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
    /// Parameters of vehicles flying `orca`.
    pub orca: OrcaSettings,
    /// Parameters of vehicles flying `vo`.
    pub vo: VoSettings,
    /// Parameters of vehicles flying `potential-field`.
    pub potential_field: PotentialFieldSettings,
    /// Parameters of vehicles flying `cbf`.
    pub cbf: CbfSettings,
}

impl Default for Scenario {
    /// No vehicles, the model's law and integration defaults, the methods'
    /// default parameters.
    fn default() -> Self {
        Self {
            name: String::new(),
            description: String::new(),
            vehicles: Vec::new(),
            law: LawConfig::default(),
            sim: SimConfig::default(),
            orca: OrcaSettings::default(),
            vo: VoSettings::default(),
            potential_field: PotentialFieldSettings::default(),
            cbf: CbfSettings::default(),
        }
    }
}

/// Largest position coordinate or radius accepted, m (10⁸ m: a quarter of
/// the distance to the Moon); beyond it products of positions overflow the
/// model's arithmetic into infinities.
pub const MAX_POSITION_M: f64 = 1e8;
/// Largest velocity component accepted, m/s.
pub const MAX_SPEED_MPS: f64 = 1e5;
/// Largest recording a run may hold in memory, bytes (4 GiB).
pub const MAX_RECORDING_BYTES: f64 = 4.0 * GIB;
const GIB: f64 = (1u64 << 30) as f64;

impl Scenario {
    /// Samples of the recorded time series (every `sample_period`, plus the
    /// last instant).
    pub fn samples(&self) -> u64 {
        let steps = (self.sim.t_end / self.sim.dt).round();
        let every = (self.sim.sample_period / self.sim.dt).round().max(1.0);
        (steps / every).floor() as u64 + 1
    }

    /// Memory the run's recording will take, bytes (the time series of
    /// every vehicle and ordered pair): refused above
    /// [`MAX_RECORDING_BYTES`] before anything runs.
    pub fn memory_estimate_bytes(&self) -> f64 {
        let n = self.vehicles.len() as f64;
        let per_sample = n * std::mem::size_of::<crate::record::VehicleSample>() as f64
            + n * (n - 1.0).max(0.0) * std::mem::size_of::<crate::record::PairSample>() as f64;
        self.samples() as f64 * per_sample
    }

    /// Time the run will take on one core, s (an estimate: about 60 ns per
    /// ordered pair and RK4 stage).
    pub fn time_estimate_s(&self) -> f64 {
        let n = self.vehicles.len() as f64;
        let steps = (self.sim.t_end / self.sim.dt).round();
        steps * 4.0 * n * (n - 1.0).max(1.0) * 60e-9
    }

    /// The controller of vehicle `i` (its method with the scenario's
    /// parameters); the error names the option out of its domain.
    pub fn method_of(&self, i: usize) -> Result<Method, ScenarioError> {
        let v = &self.vehicles[i];
        let clearance = self.law.clearance;
        Ok(match v.method {
            MethodChoice::None => Method::None,
            MethodChoice::Cts => {
                let law = Law::new(self.law.options_for(v.gain, v.actuation)).map_err(|e| {
                    let field = match e.option {
                        "gain" | "min_efficiency" => format!("vehicle[{i}].{}", e.option),
                        other => format!("law.{other}"),
                    };
                    ScenarioError::invalid(field, format!("must be {}", e.requirement))
                })?;
                match self.law.profile {
                    Profile::Paper => Method::Law(LawController::new(law)),
                    Profile::Robust => {
                        // The delay between a measurement and the command
                        // acting on it: the sensor's latency and period, the
                        // control loop's latency and period.
                        let sensing = v.sensor.map_or(0.0, |s| s.latency_s + s.period_s);
                        let control = v.control.map_or(0.0, |c| c.latency_s + c.period_s);
                        let options = RobustOptions {
                            delay_s: sensing + control,
                            ..RobustOptions::new(*law.options())
                        };
                        match RobustLaw::new(options) {
                            Ok(l) => Method::Robust(RobustController::new(l)),
                            Err(e) => {
                                return Err(ScenarioError::invalid(
                                    format!("law.{}", e.option),
                                    format!("must be {}", e.requirement),
                                ))
                            }
                        }
                    }
                }
            }
            MethodChoice::Orca => Method::Orca(Orca {
                time_horizon: self.orca.time_horizon,
                neighbour_distance: f64::INFINITY,
                max_neighbours: usize::MAX,
                clearance,
                radius_margin: self.orca.radius_margin,
                reciprocal: false,
                time_step: Some(v.tracking_time),
                deadband: 1e-3,
            }),
            MethodChoice::Vo => Method::VelocityObstacle(VelocityObstacle {
                time_horizon: self.vo.time_horizon,
                clearance,
                radius_margin: self.vo.radius_margin,
            }),
            MethodChoice::PotentialField => Method::PotentialField(PotentialField {
                influence_radius: self.potential_field.influence_radius,
                repulsion_gain: self.potential_field.repulsion_gain,
                clearance,
            }),
            MethodChoice::Cbf => Method::Cbf(Cbf {
                gamma: self.cbf.gamma,
                clearance,
                radius_margin: self.cbf.radius_margin,
                unlimited_acceleration: self.cbf.unlimited_acceleration,
            }),
        })
    }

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
        if s.dt > s.t_end {
            return Err(ScenarioError::invalid(
                "simulation.dt",
                format!(
                    "{} s is longer than t_end = {} s: the run would take no step",
                    s.dt, s.t_end
                ),
            ));
        }
        let bytes = self.memory_estimate_bytes();
        if bytes > MAX_RECORDING_BYTES {
            return Err(ScenarioError::invalid(
                "simulation.sample_period",
                format!(
                    "the recording would take about {:.1} GiB ({} samples of {} vehicles and {} ordered pairs), more than the limit of {} GiB: raise sample_period, shorten t_end or fly fewer vehicles",
                    bytes / GIB,
                    self.samples(),
                    self.vehicles.len(),
                    self.vehicles.len() * self.vehicles.len().saturating_sub(1),
                    MAX_RECORDING_BYTES / GIB
                ),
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
        self.orca.validate()?;
        self.vo.validate()?;
        self.potential_field.validate()?;
        self.cbf.validate()?;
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
            check_name(&f("name"), &v.name)?;
            positive(&f("tracking_time"), v.tracking_time)?;
            positive(&f("radius"), v.radius)?;
            non_negative(&f("gain"), v.gain)?;
            finite3(&f("position"), v.position, MAX_POSITION_M)?;
            finite3(&f("velocity"), v.velocity, MAX_SPEED_MPS)?;
            if !(v.radius <= MAX_POSITION_M) {
                return Err(ScenarioError::invalid(
                    f("radius"),
                    format!("must be at most {MAX_POSITION_M:e}, found {}", v.radius),
                ));
            }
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
            if let Some((j, o)) = self.vehicles[..i]
                .iter()
                .enumerate()
                .find(|(_, o)| (o.position - v.position).length() < o.radius + v.radius)
            {
                return Err(ScenarioError::invalid(
                    f("position"),
                    format!(
                        "\"{}\" starts {:.3} from \"{}\" (vehicle[{j}]), inside their combined radius {}: the run would start in a collision",
                        v.name,
                        (o.position - v.position).length(),
                        o.name,
                        o.radius + v.radius
                    ),
                ));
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
        let scenario = file.into_scenario();
        match scenario.and_then(|s| s.validate().map(|()| s)) {
            Ok(scenario) => Ok(scenario),
            Err(ScenarioError::Invalid {
                field,
                message,
                line: None,
            }) => {
                // Point at the line of the offending vehicle or section.
                let line = files::locate_line(text, &field);
                Err(ScenarioError::Invalid {
                    field,
                    message,
                    line,
                })
            }
            Err(e) => Err(e),
        }
    }

    /// The scenario as TOML text, readable by [`Scenario::from_toml`]: the
    /// file structure this crate reads, serialised, with every option
    /// written out.
    pub fn to_toml(&self) -> String {
        // Serialising plain data with finite numbers cannot fail; an error
        // would be a bug, reported in the text rather than by a panic.
        toml::to_string(&ScenarioFile::from_scenario(self))
            .unwrap_or_else(|e| format!("# could not serialise the scenario: {e}\n"))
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

/// Vehicle names become file names (`vehicle_A.csv`, `pair_A_B.csv`) and CSV
/// fields: letters, digits, `-` and `.` only (no `_`, the separator of pair
/// file names, so no two pairs can share a file), at most 64 characters.
fn check_name(field: &str, name: &str) -> Result<(), ScenarioError> {
    let ok_char = |c: char| c.is_alphanumeric() || c == '-' || c == '.';
    if name.is_empty()
        || name.chars().count() > 64
        || !name.chars().all(ok_char)
        || name.starts_with('.')
    {
        return Err(ScenarioError::invalid(
            field,
            format!(
                "{name:?} is not a vehicle name: use 1 to 64 letters, digits, '-' or '.' (not first), \
                 no '_', ',' or spaces (names become file names and CSV fields)"
            ),
        ));
    }
    Ok(())
}

fn positive(field: &str, x: f64) -> Result<(), ScenarioError> {
    files::positive(field, x).map_err(ScenarioError::from)
}

fn non_negative(field: &str, x: f64) -> Result<(), ScenarioError> {
    files::non_negative(field, x).map_err(ScenarioError::from)
}

fn finite3(field: &str, v: DVec3, bound: f64) -> Result<(), ScenarioError> {
    for x in v.to_array() {
        if !(x.is_finite() && x.abs() <= bound) {
            return Err(ScenarioError::invalid(
                field,
                format!(
                    "must be three finite numbers of magnitude at most {bound:e}, found [{}, {}, {}]",
                    v.x, v.y, v.z
                ),
            ));
        }
    }
    Ok(())
}

impl From<files::FieldError> for ScenarioError {
    fn from(e: files::FieldError) -> Self {
        ScenarioError::invalid(e.field, e.message)
    }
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

fn vec3<'de, D: Deserializer<'de>>(d: D) -> Result<[f64; 3], D::Error> {
    let v = <[f64; 3]>::deserialize(d)?;
    if v.iter().all(|x| x.is_finite()) {
        Ok(v)
    } else {
        Err(serde::de::Error::custom(format!(
            "must be three finite numbers, found {v:?}"
        )))
    }
}

#[derive(Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct ScenarioFile {
    name: String,
    #[serde(default)]
    description: String,
    #[serde(default)]
    simulation: SimulationFile,
    #[serde(default)]
    law: LawFile,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    orca: Option<OrcaSettings>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    vo: Option<VoSettings>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    potential_field: Option<PotentialFieldSettings>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    cbf: Option<CbfSettings>,
    #[serde(rename = "vehicle")]
    vehicles: Vec<VehicleFile>,
}

#[derive(Deserialize, Serialize, Default)]
#[serde(deny_unknown_fields)]
struct SimulationFile {
    #[serde(
        default,
        deserialize_with = "finite_opt",
        skip_serializing_if = "Option::is_none"
    )]
    dt: Option<f64>,
    #[serde(
        default,
        deserialize_with = "finite_opt",
        skip_serializing_if = "Option::is_none"
    )]
    t_end: Option<f64>,
    #[serde(
        default,
        deserialize_with = "finite_opt",
        skip_serializing_if = "Option::is_none"
    )]
    sample_period: Option<f64>,
    #[serde(
        default,
        deserialize_with = "finite_opt",
        skip_serializing_if = "Option::is_none"
    )]
    control_period: Option<f64>,
    #[serde(
        default,
        deserialize_with = "finite_opt",
        skip_serializing_if = "Option::is_none"
    )]
    violation_tolerance: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    seed: Option<u64>,
}

#[derive(Deserialize, Serialize, Default)]
#[serde(deny_unknown_fields)]
struct LawFile {
    #[serde(
        default,
        deserialize_with = "finite_opt",
        skip_serializing_if = "Option::is_none"
    )]
    clearance: Option<f64>,
    #[serde(
        default,
        deserialize_with = "finite_opt",
        skip_serializing_if = "Option::is_none"
    )]
    zone_factor: Option<f64>,
    #[serde(
        default,
        deserialize_with = "finite_opt",
        skip_serializing_if = "Option::is_none"
    )]
    zone_radius: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    degenerate_turn: Option<TurnFile>,
    #[serde(
        default,
        deserialize_with = "finite_opt",
        skip_serializing_if = "Option::is_none"
    )]
    max_turn_rate: Option<f64>,
    #[serde(
        default,
        deserialize_with = "finite_opt",
        skip_serializing_if = "Option::is_none"
    )]
    pole_margin: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    multi_intruder: Option<MultiFile>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    profile: Option<Profile>,
}

#[derive(Deserialize, Serialize, Clone, Copy)]
#[serde(rename_all = "kebab-case")]
enum TurnFile {
    Right,
    Left,
    Climb,
    Descend,
}

#[derive(Deserialize, Serialize, Clone, Copy)]
#[serde(rename_all = "kebab-case")]
enum MultiFile {
    GreatestThreat,
}

#[derive(Deserialize, Serialize, Clone, Copy, Default, PartialEq)]
#[serde(rename_all = "kebab-case")]
enum ActuationFile {
    #[default]
    Relative,
    Gyroscopic,
    SpeedPreserving,
}

#[derive(Deserialize, Serialize, Clone, Copy, Default, PartialEq)]
#[serde(rename_all = "kebab-case")]
enum MethodFile {
    #[default]
    Cts,
    None,
    Orca,
    Vo,
    PotentialField,
    Cbf,
}

#[derive(Deserialize, Serialize, Clone, Copy, Default, PartialEq)]
#[serde(rename_all = "kebab-case")]
enum WhenIdleFile {
    #[default]
    Hold,
    Track,
}

#[derive(Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct VehicleFile {
    name: String,
    #[serde(deserialize_with = "finite")]
    radius: f64,
    #[serde(deserialize_with = "vec3")]
    position: [f64; 3],
    #[serde(deserialize_with = "vec3")]
    velocity: [f64; 3],
    #[serde(
        default,
        deserialize_with = "finite_opt",
        skip_serializing_if = "Option::is_none"
    )]
    gain: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    method: Option<MethodFile>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    actuation: Option<ActuationFile>,
    #[serde(
        default,
        deserialize_with = "finite_opt",
        skip_serializing_if = "Option::is_none"
    )]
    min_efficiency: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    when_idle: Option<WhenIdleFile>,
    #[serde(
        default,
        deserialize_with = "finite_opt",
        skip_serializing_if = "Option::is_none"
    )]
    tracking_time: Option<f64>,
    #[serde(
        default,
        deserialize_with = "finite_opt",
        skip_serializing_if = "Option::is_none"
    )]
    control_period: Option<f64>,
    #[serde(
        default,
        deserialize_with = "finite_opt",
        skip_serializing_if = "Option::is_none"
    )]
    latency: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    limits: Option<LimitsFile>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    sensor: Option<SensorFile>,
}

#[derive(Deserialize, Serialize, Clone, Copy)]
#[serde(rename_all = "kebab-case")]
enum PresetFile {
    Multirotor,
    FixedWing,
}

#[derive(Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct LimitsFile {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    preset: Option<PresetFile>,
    #[serde(
        default,
        deserialize_with = "finite_opt",
        skip_serializing_if = "Option::is_none"
    )]
    max_acceleration: Option<f64>,
    #[serde(
        default,
        deserialize_with = "finite_opt",
        skip_serializing_if = "Option::is_none"
    )]
    max_turn_rate: Option<f64>,
    #[serde(
        default,
        deserialize_with = "finite_opt",
        skip_serializing_if = "Option::is_none"
    )]
    min_speed: Option<f64>,
    #[serde(
        default,
        deserialize_with = "finite_opt",
        skip_serializing_if = "Option::is_none"
    )]
    max_speed: Option<f64>,
    #[serde(
        default,
        deserialize_with = "finite_opt",
        skip_serializing_if = "Option::is_none"
    )]
    max_climb_rate: Option<f64>,
    #[serde(
        default,
        deserialize_with = "finite_opt",
        skip_serializing_if = "Option::is_none"
    )]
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

#[derive(Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct SensorFile {
    #[serde(
        default,
        deserialize_with = "finite_opt",
        skip_serializing_if = "Option::is_none"
    )]
    range: Option<f64>,
    #[serde(
        default,
        deserialize_with = "finite_opt",
        skip_serializing_if = "Option::is_none"
    )]
    fov_half_angle_deg: Option<f64>,
    #[serde(
        default,
        deserialize_with = "finite_opt",
        skip_serializing_if = "Option::is_none"
    )]
    range_std: Option<f64>,
    #[serde(
        default,
        deserialize_with = "finite_opt",
        skip_serializing_if = "Option::is_none"
    )]
    bearing_std_deg: Option<f64>,
    #[serde(
        default,
        deserialize_with = "finite_opt",
        skip_serializing_if = "Option::is_none"
    )]
    elevation_std_deg: Option<f64>,
    #[serde(
        default,
        deserialize_with = "finite_opt",
        skip_serializing_if = "Option::is_none"
    )]
    dropout: Option<f64>,
    #[serde(
        default,
        deserialize_with = "finite_opt",
        skip_serializing_if = "Option::is_none"
    )]
    latency: Option<f64>,
    #[serde(
        default,
        deserialize_with = "finite_opt",
        skip_serializing_if = "Option::is_none"
    )]
    period: Option<f64>,
    #[serde(
        default,
        deserialize_with = "finite_opt",
        skip_serializing_if = "Option::is_none"
    )]
    process_noise: Option<f64>,
    #[serde(
        default,
        deserialize_with = "finite_opt",
        skip_serializing_if = "Option::is_none"
    )]
    initial_velocity_std: Option<f64>,
    #[serde(
        default,
        deserialize_with = "finite_opt",
        skip_serializing_if = "Option::is_none"
    )]
    track_timeout: Option<f64>,
    #[serde(
        default,
        deserialize_with = "finite_opt",
        skip_serializing_if = "Option::is_none"
    )]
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

impl SensorFile {
    fn from_spec(z: &SensorSpec) -> Self {
        let f = |x: f64| x.is_finite().then_some(x);
        Self {
            range: f(z.range_m),
            fov_half_angle_deg: f(z.fov_half_angle_deg),
            range_std: f(z.range_std),
            bearing_std_deg: f(z.bearing_std_deg),
            elevation_std_deg: f(z.elevation_std_deg),
            dropout: f(z.dropout),
            latency: f(z.latency_s),
            period: f(z.period_s),
            process_noise: f(z.process_noise),
            initial_velocity_std: f(z.initial_velocity_std),
            track_timeout: f(z.track_timeout_s),
            confirm_velocity_std: f(z.confirm_velocity_std),
        }
    }
}

impl LimitsFile {
    fn from_limits(l: &VehicleLimits) -> Self {
        let f = |x: f64| x.is_finite().then_some(x);
        Self {
            preset: None,
            max_acceleration: f(l.max_acceleration),
            max_turn_rate: f(l.max_turn_rate),
            min_speed: f(l.min_speed),
            max_speed: f(l.max_speed),
            max_climb_rate: f(l.max_climb_rate),
            max_descent_rate: f(l.max_descent_rate),
        }
    }
}

impl ScenarioFile {
    /// The file form of `s`, every option written out.
    fn from_scenario(s: &Scenario) -> Self {
        let (zone_factor, zone_radius) = match s.law.zone {
            EvasionZone::ProtectedMultiple(k) => (Some(k), None),
            EvasionZone::Radius(r) => (None, Some(r)),
        };
        let uses = |m: MethodChoice| s.vehicles.iter().any(|v| v.method == m);
        Self {
            name: s.name.clone(),
            description: s.description.clone(),
            simulation: SimulationFile {
                dt: Some(s.sim.dt),
                t_end: Some(s.sim.t_end),
                sample_period: Some(s.sim.sample_period),
                control_period: match s.sim.controller {
                    ControllerTiming::Sampled { period_s } => Some(period_s),
                    ControllerTiming::EveryStage => None,
                },
                violation_tolerance: Some(s.sim.violation_tolerance),
                seed: (s.sim.seed != 0).then_some(s.sim.seed),
            },
            law: LawFile {
                clearance: Some(s.law.clearance),
                zone_factor,
                zone_radius,
                degenerate_turn: Some(match s.law.degenerate_turn {
                    DegenerateTurn::Right => TurnFile::Right,
                    DegenerateTurn::Left => TurnFile::Left,
                    DegenerateTurn::Climb => TurnFile::Climb,
                    DegenerateTurn::Descend => TurnFile::Descend,
                }),
                max_turn_rate: Some(s.law.max_turn_rate),
                pole_margin: Some(s.law.pole_margin),
                multi_intruder: Some(MultiFile::GreatestThreat),
                profile: (s.law.profile != Profile::Paper).then_some(s.law.profile),
            },
            orca: uses(MethodChoice::Orca).then_some(s.orca),
            vo: uses(MethodChoice::Vo).then_some(s.vo),
            potential_field: uses(MethodChoice::PotentialField).then_some(s.potential_field),
            cbf: uses(MethodChoice::Cbf).then_some(s.cbf),
            vehicles: s
                .vehicles
                .iter()
                .map(|v| {
                    let (actuation, min_efficiency) = match v.actuation {
                        Actuation::Relative => (ActuationFile::Relative, None),
                        Actuation::Gyroscopic => (ActuationFile::Gyroscopic, None),
                        Actuation::SpeedPreserving { min_efficiency } => {
                            (ActuationFile::SpeedPreserving, Some(min_efficiency))
                        }
                    };
                    VehicleFile {
                        name: v.name.clone(),
                        radius: v.radius,
                        position: v.position.to_array(),
                        velocity: v.velocity.to_array(),
                        gain: Some(v.gain),
                        method: Some(match v.method {
                            MethodChoice::Cts => MethodFile::Cts,
                            MethodChoice::None => MethodFile::None,
                            MethodChoice::Orca => MethodFile::Orca,
                            MethodChoice::Vo => MethodFile::Vo,
                            MethodChoice::PotentialField => MethodFile::PotentialField,
                            MethodChoice::Cbf => MethodFile::Cbf,
                        }),
                        actuation: Some(actuation),
                        min_efficiency,
                        when_idle: (v.when_idle != WhenIdle::Hold).then_some(WhenIdleFile::Track),
                        tracking_time: (v.tracking_time != 0.5).then_some(v.tracking_time),
                        control_period: v.control.map(|c| c.period_s),
                        latency: v.control.map(|c| c.latency_s),
                        limits: v.limits.as_ref().map(LimitsFile::from_limits),
                        sensor: v.sensor.as_ref().map(SensorFile::from_spec),
                    }
                })
                .collect(),
        }
    }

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
            profile: self.law.profile.unwrap_or_default(),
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
                position: DVec3::from_array(v.position),
                velocity: DVec3::from_array(v.velocity),
                gain: v.gain.unwrap_or(0.0),
                actuation: match v.actuation.unwrap_or_default() {
                    ActuationFile::Relative => Actuation::Relative,
                    ActuationFile::Gyroscopic => Actuation::Gyroscopic,
                    ActuationFile::SpeedPreserving => Actuation::SpeedPreserving {
                        min_efficiency: v.min_efficiency.unwrap_or(0.1),
                    },
                },
                limits: v.limits.map(LimitsFile::into_limits),
                control,
                sensor: v.sensor.map(SensorFile::into_spec),
                method: match v.method.unwrap_or_default() {
                    MethodFile::Cts => MethodChoice::Cts,
                    MethodFile::None => MethodChoice::None,
                    MethodFile::Orca => MethodChoice::Orca,
                    MethodFile::Vo => MethodChoice::Vo,
                    MethodFile::PotentialField => MethodChoice::PotentialField,
                    MethodFile::Cbf => MethodChoice::Cbf,
                },
                when_idle: match v.when_idle.unwrap_or_default() {
                    WhenIdleFile::Hold => WhenIdle::Hold,
                    WhenIdleFile::Track => WhenIdle::Track,
                },
                tracking_time: v.tracking_time.unwrap_or(0.5),
            });
        }
        Ok(Scenario {
            name: self.name,
            description: self.description,
            vehicles,
            law,
            sim,
            orca: self.orca.unwrap_or_default(),
            vo: self.vo.unwrap_or_default(),
            potential_field: self.potential_field.unwrap_or_default(),
            cbf: self.cbf.unwrap_or_default(),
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
