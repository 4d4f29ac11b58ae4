//! The campaign: vehicles and their limits, the encounter model, integration
//! settings, the methods and their parameters, and its TOML form.
//!
//! Every field has a default (the built-in campaign, [`Campaign::default`]);
//! a file sets only what it changes. Unknown fields are rejected, and every
//! error names the field and the line.

pub use evade_sim::methods::{CbfSettings, OrcaSettings, PotentialFieldSettings, VoSettings};
use evade_sim::{Preset, VehicleLimits};
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// A campaign that could not be used. The message names the field and, for
/// files, the line.
#[derive(Debug, Error, PartialEq)]
pub enum ConfigError {
    /// The TOML did not parse, or a field is unknown or of the wrong type.
    #[error("{message} (line {line})")]
    Toml {
        /// What is wrong, with the field's name.
        message: String,
        /// 1-based line of the file.
        line: usize,
    },
    /// A value is out of its domain.
    #[error("{field}: {message}{}", line.map(|l| format!(" (line {l})")).unwrap_or_default())]
    Invalid {
        /// Dotted path of the field, e.g. `encounter.own_speed`.
        field: String,
        /// What is wrong.
        message: String,
        /// 1-based line in the file, when known.
        line: Option<usize>,
    },
}

fn invalid(field: &str, message: impl Into<String>) -> ConfigError {
    ConfigError::Invalid {
        field: field.to_string(),
        message: message.into(),
        line: None,
    }
}

/// A method of collision avoidance run on every encounter.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Method {
    /// No avoidance: both vehicles fly their encounter unchanged (the
    /// unequipped reference of the risk ratio).
    None,
    /// The kinematic collision-threat law in its robust profile (MODEL §9:
    /// margin from the track and the delay, time-based activation,
    /// limit-aware plane, hysteresis), non-cooperative: the ownship evades,
    /// the intruder flies its encounter.
    Cts,
    /// The paper's profile of the law (MODEL §6: the sphere of radius R,
    /// the evasion zone, the unique plane), non-cooperative.
    CtsPaper,
    /// The robust law, cooperative: both vehicles evade with equal gains.
    CtsCoop,
    /// ORCA (optimal reciprocal collision avoidance) of the `dodgy_3d` crate,
    /// the ownship taking the whole responsibility.
    Orca,
    /// A velocity-obstacle (collision-cone) method: the velocity closest to the
    /// preferred one outside the collision cone of the protected sphere.
    Vo,
    /// A repulsive potential within an influence radius plus attraction to the
    /// original velocity.
    PotentialField,
    /// A control-barrier-function safety filter (`evade_sim::methods::Cbf`).
    Cbf,
}

impl Method {
    /// Every method, in output order.
    pub const ALL: [Method; 8] = [
        Method::None,
        Method::Cts,
        Method::CtsPaper,
        Method::CtsCoop,
        Method::Orca,
        Method::Vo,
        Method::PotentialField,
        Method::Cbf,
    ];

    /// The method's name in outputs.
    pub fn name(self) -> &'static str {
        match self {
            Method::None => "none",
            Method::Cts => "cts",
            Method::CtsPaper => "cts-paper",
            Method::CtsCoop => "cts-coop",
            Method::Orca => "orca",
            Method::Vo => "vo",
            Method::PotentialField => "potential-field",
            Method::Cbf => "cbf",
        }
    }

    /// The method of name `name`, if any.
    pub fn from_name(name: &str) -> Option<Method> {
        Method::ALL.into_iter().find(|m| m.name() == name)
    }
}

/// The vehicles (both the same): a preset of the simulator's
/// (`evade_sim::Preset`) with optional overrides. Its limits are applied
/// identically to every method (and to the intruder's own manoeuvres) with
/// `evade_sim::saturate`.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct VehicleConfig {
    /// `"multirotor"` (default) or `"fixed-wing"`.
    pub preset: String,
    /// Forbidden-sphere radius r_i, m (> 0); default the preset's.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    /// Overrides the preset's largest acceleration, m/s².
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_acceleration: Option<f64>,
    /// Overrides the preset's largest turn rate of the velocity, rad/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_turn_rate: Option<f64>,
    /// Overrides the preset's smallest speed, m/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min_speed: Option<f64>,
    /// Overrides the preset's largest speed, m/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_speed: Option<f64>,
    /// Overrides the preset's largest climb rate, m/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_climb_rate: Option<f64>,
    /// Overrides the preset's largest descent rate, m/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_descent_rate: Option<f64>,
}

impl Default for VehicleConfig {
    fn default() -> Self {
        Self {
            preset: Preset::Multirotor.name().into(),
            radius: None,
            max_acceleration: None,
            max_turn_rate: None,
            min_speed: None,
            max_speed: None,
            max_climb_rate: None,
            max_descent_rate: None,
        }
    }
}

impl VehicleConfig {
    /// The preset (multirotor when the name is unknown; [`Campaign::validate`]
    /// refuses unknown names).
    pub fn preset(&self) -> Preset {
        Preset::from_name(&self.preset).unwrap_or(Preset::Multirotor)
    }

    /// The limits: the preset's with the overrides.
    pub fn limits(&self) -> VehicleLimits {
        let mut l = self.preset().limits();
        let set = |x: &mut f64, o: Option<f64>| {
            if let Some(v) = o {
                *x = v;
            }
        };
        set(&mut l.max_acceleration, self.max_acceleration);
        set(&mut l.max_turn_rate, self.max_turn_rate);
        set(&mut l.min_speed, self.min_speed);
        set(&mut l.max_speed, self.max_speed);
        set(&mut l.max_climb_rate, self.max_climb_rate);
        set(&mut l.max_descent_rate, self.max_descent_rate);
        l
    }

    /// The forbidden-sphere radius, m.
    pub fn radius(&self) -> f64 {
        self.radius.unwrap_or_else(|| self.preset().radius())
    }
}

/// The encounter model: the distributions the generator draws from (see the
/// crate README for the full description).
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct EncounterModel {
    /// Clearance r_clear, m; the protected radius is R = 2·radius + clearance.
    pub clearance: f64,
    /// Miss distances at the closest point of approach are drawn on
    /// [0, miss_max_factor·R].
    pub miss_max_factor: f64,
    /// True: miss distance uniform on [0, miss_max] (the proposal) with weight
    /// prior/proposal; false: drawn from the prior itself, weight 1.
    pub importance_sampling: bool,
    /// Time from the start to the closest point of approach, s, uniform.
    pub time_to_cpa: [f64; 2],
    /// Simulated time after the closest point of approach, s.
    pub time_after_cpa: f64,
    /// Smallest distance between the vehicles at the start, m: the time to the
    /// closest point is raised to reach it when needed.
    pub min_start_separation: f64,
    /// Smallest relative speed, m/s: velocities are redrawn below it.
    pub min_relative_speed: f64,
    /// Ownship horizontal speed, m/s, uniform.
    pub own_speed: [f64; 2],
    /// Intruder horizontal speed, m/s, uniform.
    pub intruder_speed: [f64; 2],
    /// Ownship vertical rate, m/s, uniform.
    pub own_vertical_rate: [f64; 2],
    /// Intruder vertical rate, m/s, uniform.
    pub intruder_vertical_rate: [f64; 2],
    /// Probability that the intruder manoeuvres during the encounter.
    pub manoeuvre_probability: f64,
    /// Largest intruder turn rate, deg/s (uniform on ±this).
    pub max_turn_rate_deg: f64,
    /// Largest intruder target vertical rate of a manoeuvre, m/s (uniform on
    /// ±this).
    pub max_climb_rate: f64,
    /// Time constant of the intruder's vertical-rate change, s.
    pub climb_time_constant: f64,
}

impl Default for EncounterModel {
    fn default() -> Self {
        Self {
            clearance: 24.0,
            miss_max_factor: 2.0,
            importance_sampling: true,
            time_to_cpa: [25.0, 35.0],
            time_after_cpa: 20.0,
            min_start_separation: 200.0,
            min_relative_speed: 3.0,
            own_speed: [3.0, 12.0],
            intruder_speed: [3.0, 12.0],
            own_vertical_rate: [-2.0, 2.0],
            intruder_vertical_rate: [-2.0, 2.0],
            manoeuvre_probability: 0.25,
            max_turn_rate_deg: 10.0,
            max_climb_rate: 3.0,
            climb_time_constant: 2.0,
        }
    }
}

/// Integration and sensing settings shared by every method.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct SimSettings {
    /// Fixed RK4 step, s; every method is evaluated at every stage.
    pub dt: f64,
    /// Allowance for integration error when flagging a clearance violation,
    /// m: a violation is d < R − tolerance.
    pub violation_tolerance: f64,
    /// Time constant with which the velocity-command methods (orca, vo,
    /// potential-field attraction) track their velocity, s.
    pub tracking_time: f64,
    /// Coast the straight lines while the robust law (`cts`, `cts-coop`)
    /// waits for its time-based activation, for half the time it still has
    /// in hand, instead of evaluating it at every stage. Off by default.
    /// Every encounter's violation, hit and alert stay those of the
    /// fixed-step flight; the separation moves where the law's start does
    /// (1.4 % of 20,000 default encounters, up to 5.9 m;
    /// `tests/coast_while_waiting.rs`).
    pub coast_while_waiting: bool,
    /// Fly analytically where nothing can change (straight lines, and an
    /// intruder's manoeuvre while the evader is certainly idle: see the
    /// crate README, *The simulation loop*). Default true; false integrates
    /// every step (the fixed-step flight; `tests/coasting.rs` compares the
    /// two).
    pub coast: bool,
    /// The evaders' control period, s: 0 (default) evaluates every method
    /// at every RK4 stage (continuous-time control, the reference); a
    /// positive period evaluates it every `control_period` (rounded to
    /// whole steps, at least `dt`) and holds its command in between, as a
    /// flight computer running the law at a fixed rate does (1/20 s: the
    /// MAVLink companion's default `--rate 20`). The robust law counts the
    /// period in its delay. `tests/control_period.rs` measures what it
    /// changes.
    pub control_period: f64,
    /// Adaptive stepping (`evade_sim::Adaptive`): where the methods keep
    /// their mode, RK4 steps of up to `adaptive_max_step` whose embedded
    /// error estimate is within `adaptive_tolerance`; the fixed step `dt`
    /// elsewhere. Default true; false flies every integrated step at `dt`
    /// (`tests/adaptive.rs` compares the two).
    pub adaptive: bool,
    /// Largest error estimate of an adaptive step, m (position) and m/s
    /// (velocity) (> 0).
    pub adaptive_tolerance: f64,
    /// Longest adaptive step in which a vehicle accelerates, s (≥ dt;
    /// whole steps of dt).
    pub adaptive_max_step: f64,
    /// Longest adaptive step along straight lines (no vehicle accelerates
    /// in it), s (≥ dt; whole steps of dt; taken as at least
    /// `adaptive_max_step`): RK4 flies those exactly, so it bounds the cost
    /// of a step that must be shortened, not an error.
    pub adaptive_max_straight_step: f64,
    /// An adaptive step does not watch inside an idle method that judges
    /// at its start that it stays idle for at least the whole step and at
    /// its end for at least half of it (`evade_sim::Controller::idle_slack`
    /// along straight lines, `idle_slack_accelerating` where a vehicle
    /// accelerates: the robust law waiting for its activation, half the
    /// time it has in hand, not trusted with a covariance margin or on the
    /// envelope's boundary; MODEL §8.1). Default true; false watches every
    /// half step.
    pub adaptive_watch_within_slack: bool,
}

impl Default for SimSettings {
    fn default() -> Self {
        Self {
            dt: 0.01,
            violation_tolerance: 1e-3,
            tracking_time: 0.5,
            coast_while_waiting: false,
            coast: true,
            control_period: 0.0,
            adaptive: true,
            adaptive_tolerance: 1e-6,
            adaptive_max_step: 0.16,
            adaptive_max_straight_step: 1.28,
            adaptive_watch_within_slack: true,
        }
    }
}

/// How the evading vehicles know the other one.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SensorModel {
    /// The simulator's onboard sensor and tracker (`evade_sim::sensor`):
    /// noisy range/bearing/elevation measurements at the sensor's period,
    /// dropouts, latency, one extended Kalman filter per intruder; every
    /// method acts on the track's estimate.
    Onboard,
    /// The true relative state, at every RK4 stage, within the range (and
    /// field of view): the behaviour of the campaign before sensing was
    /// modelled. The noise, dropout, latency, period and tracker fields are
    /// not used.
    Ideal,
}

impl SensorModel {
    /// The model's name in the campaign file.
    pub fn name(self) -> &'static str {
        match self {
            SensorModel::Onboard => "onboard",
            SensorModel::Ideal => "ideal",
        }
    }
}

impl Serialize for SensorModel {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

impl<'de> Deserialize<'de> for SensorModel {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        match s.as_str() {
            "onboard" => Ok(SensorModel::Onboard),
            "ideal" => Ok(SensorModel::Ideal),
            _ => Err(serde::de::Error::custom(format!(
                "unknown sensor model \"{s}\" in `model`: expected onboard or ideal"
            ))),
        }
    }
}

/// The sensor of every evading vehicle (the ownship; both vehicles in
/// `cts-coop`): the fields of the simulator's `[vehicle.sensor]`
/// (`evade_sim::SensorSpec`), with a small-UAV radar as the default.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct SensorSettings {
    /// `"onboard"` (default) or `"ideal"`.
    pub model: SensorModel,
    /// Detection range, m.
    pub range: f64,
    /// Half-angle of the field-of-view cone about the own velocity, deg, in
    /// (0, 180]; 180 sees all around.
    pub fov_half_angle_deg: f64,
    /// Standard deviation of the range noise, m.
    pub range_std: f64,
    /// Standard deviation of the bearing noise, deg.
    pub bearing_std_deg: f64,
    /// Standard deviation of the elevation noise, deg.
    pub elevation_std_deg: f64,
    /// Probability that a detection is lost, in [0, 1).
    pub dropout: f64,
    /// Delay from a measurement to its arrival at the tracker, s (rounded to
    /// whole steps).
    pub latency: f64,
    /// Measurement period, s (≥ dt; rounded to whole steps).
    pub period: f64,
    /// Tracker: spectral density of the intruder's acceleration noise,
    /// m²/s³.
    pub process_noise: f64,
    /// Tracker: standard deviation of a new track's relative velocity per
    /// axis, m/s.
    pub initial_velocity_std: f64,
    /// A track without a measurement for this long is dropped, s.
    pub track_timeout: f64,
    /// Track confirmation: the methods see a track only once the standard
    /// deviation of its relative-velocity estimate is at most this, m/s
    /// (`inf`: at once; see `evade_sim::SensorSpec::confirm_velocity_std`).
    pub confirm_velocity_std: f64,
}

impl Default for SensorSettings {
    /// A small-UAV detect-and-avoid radar: 150 m, all around, range σ 0.5 m,
    /// bearing and elevation σ 1°, 5 % dropout, 20 Hz, 50 ms latency; the
    /// simulator's tracker defaults (q = 1 m²/s³, initial velocity σ 30 m/s,
    /// timeout 2 s); a track is used once its velocity σ is at most 2 m/s.
    fn default() -> Self {
        Self {
            model: SensorModel::Onboard,
            range: 150.0,
            fov_half_angle_deg: 180.0,
            range_std: 0.5,
            bearing_std_deg: 1.0,
            elevation_std_deg: 1.0,
            dropout: 0.05,
            latency: 0.05,
            period: 0.05,
            process_noise: 1.0,
            initial_velocity_std: 30.0,
            track_timeout: 2.0,
            confirm_velocity_std: 2.0,
        }
    }
}

impl SensorSettings {
    /// Ideal sensing within `range` all around (the former behaviour).
    pub fn ideal(range: f64) -> Self {
        Self {
            model: SensorModel::Ideal,
            range,
            ..Self::default()
        }
    }

    /// The simulator's sensor specification; `None` for ideal sensing.
    pub fn spec(&self) -> Option<evade_sim::SensorSpec> {
        (self.model == SensorModel::Onboard).then_some(evade_sim::SensorSpec {
            range_m: self.range,
            fov_half_angle_deg: self.fov_half_angle_deg,
            range_std: self.range_std,
            bearing_std_deg: self.bearing_std_deg,
            elevation_std_deg: self.elevation_std_deg,
            dropout: self.dropout,
            latency_s: self.latency,
            period_s: self.period,
            process_noise: self.process_noise,
            initial_velocity_std: self.initial_velocity_std,
            track_timeout_s: self.track_timeout,
            confirm_velocity_std: self.confirm_velocity_std,
        })
    }
}

/// Recorded encounters flown besides (or instead of) the generated ones:
/// in each file the first aircraft is the ownship and every other aircraft
/// an intruder, one encounter per intruder.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct RecordedSettings {
    /// `.daa` files (DAIDALUS or MIT LL tables), read with `evade_daa`;
    /// relative paths are taken from the working directory.
    pub files: Vec<String>,
    /// Protected radius R of the recorded encounters, m (500 ft = 152.4 m by
    /// default; 4000 ft = 1219.2 m suits DAIDALUS's horizontal well clear).
    pub protected_radius: f64,
    /// Hit radius of the recorded encounters, m (100 ft = 30.48 m by
    /// default: the airframes' touching, roughly).
    pub hit_radius: f64,
    /// Largest acceleration of the recorded ownship's manoeuvres (and of the
    /// intruder's evasion in `cts-coop`), m/s²; 0.5 g by default. The speed
    /// envelope is not limited; the law's actuation is speed-preserving (a
    /// fixed wing).
    pub max_acceleration: f64,
}

impl Default for RecordedSettings {
    fn default() -> Self {
        Self {
            files: Vec::new(),
            protected_radius: 152.4,
            hit_radius: 30.48,
            max_acceleration: 0.5 * 9.80665,
        }
    }
}

/// Parameters of the kinematic law (`cts`, `cts-paper`, `cts-coop`); the
/// fields after `zone_radius` are the robust profile's pieces (MODEL §9,
/// `evade_core::robust`), used by `cts` and `cts-coop`.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct CtsSettings {
    /// Gain k_CA of each evading vehicle \[32\].
    pub gain: f64,
    /// Evasion-zone radius D_zone, m; 0 means the model's default 2R. Capped at
    /// the sensor's range. With time-based activation, the largest distance
    /// at which the law acts.
    pub zone_radius: f64,
    /// Confidence multiple of the track's uncertainty of the miss in the
    /// margin; 0 turns the term off. Default 2.
    pub margin_sigmas: f64,
    /// Add the drift of the geometry during the sensing delay to the margin.
    /// Default true.
    pub delay_margin: bool,
    /// Propagate the track's velocity uncertainty only over the correction
    /// horizon (the time the vehicle needs to open the largest margin, times
    /// the activation factor) rather than to closest approach. Default true.
    pub margin_horizon: bool,
    /// While engaged, add the growth of the track's position error its model
    /// predicts from its process noise (q·t³/3, over the same time as the
    /// velocity uncertainty) to the uncertainty of the miss: the exit of the
    /// hysteresis (MODEL §9.1). Default true.
    pub margin_process_noise: bool,
    /// Fixed part of the margin, m. Default 0.
    pub margin_floor: f64,
    /// Largest margin as a multiple of R (> 0). Default 0.5.
    pub margin_max_fraction: f64,
    /// Turn in another plane containing v when the limits would remove the
    /// paper's. Default true.
    pub limit_aware_plane: bool,
    /// Start when the time needed approaches the time left instead of at
    /// the zone. Default true.
    pub time_activation: bool,
    /// Safety factor of the time-based activation (≥ 1). Default 1.5.
    pub activation_factor: f64,
    /// Hysteresis h: engaged, the law aims at (R + m)·(1 + h); 0 turns it
    /// off. Default 0.1.
    pub hysteresis: f64,
}

impl Default for CtsSettings {
    fn default() -> Self {
        let r = evade_core::RobustOptions::new(evade_core::LawOptions::default());
        Self {
            gain: 2.0,
            zone_radius: 150.0,
            margin_sigmas: r.margin.sigmas,
            delay_margin: r.margin.delay,
            margin_horizon: r.margin.horizon,
            margin_process_noise: r.margin.process_noise,
            margin_floor: r.margin.floor,
            margin_max_fraction: r.margin.max_fraction,
            limit_aware_plane: true,
            time_activation: true,
            activation_factor: 1.5,
            hysteresis: r.hysteresis,
        }
    }
}

impl CtsSettings {
    /// The robust options around the paper's `law`, with sensing delay
    /// `delay_s`.
    pub fn robust(&self, law: evade_core::LawOptions, delay_s: f64) -> evade_core::RobustOptions {
        use evade_core::{Activation, MarginOptions, PlaneChoice, RobustOptions};
        RobustOptions {
            law,
            margin: MarginOptions {
                sigmas: self.margin_sigmas,
                delay: self.delay_margin,
                horizon: self.margin_horizon,
                process_noise: self.margin_process_noise,
                floor: self.margin_floor,
                max_fraction: self.margin_max_fraction,
            },
            plane: if self.limit_aware_plane {
                PlaneChoice::LimitAware { candidates: 12 }
            } else {
                PlaneChoice::Unique
            },
            activation: if self.time_activation {
                Activation::Time {
                    factor: self.activation_factor,
                }
            } else {
                Activation::Zone
            },
            hysteresis: self.hysteresis,
            delay_s,
        }
    }
}

/// A whole campaign.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct Campaign {
    /// Short name.
    pub name: String,
    /// Number of encounters.
    pub encounters: u64,
    /// Campaign seed.
    pub seed: u64,
    /// Encounters per chunk written to the CSV at once.
    pub chunk: usize,
    /// Both vehicles: preset and limits.
    pub vehicle: VehicleConfig,
    /// The encounter model.
    pub encounter: EncounterModel,
    /// Integration.
    pub simulation: SimSettings,
    /// Sensing of the evading vehicles.
    pub sensor: SensorSettings,
    /// Recorded encounters.
    pub recorded: RecordedSettings,
    /// The methods run on every encounter (`none` is always run first: it is
    /// the reference of the risk ratio and of induced violations).
    pub methods: Vec<Method>,
    /// The kinematic law.
    pub cts: CtsSettings,
    /// ORCA.
    pub orca: OrcaSettings,
    /// The velocity obstacle.
    pub vo: VoSettings,
    /// The potential field.
    pub potential_field: PotentialFieldSettings,
    /// The control-barrier-function filter.
    pub cbf: CbfSettings,
}

impl Default for Campaign {
    fn default() -> Self {
        Self {
            name: "default".into(),
            encounters: 100_000,
            seed: 1,
            chunk: 128,
            vehicle: VehicleConfig::default(),
            encounter: EncounterModel::default(),
            simulation: SimSettings::default(),
            sensor: SensorSettings::default(),
            recorded: RecordedSettings::default(),
            methods: Method::ALL.to_vec(),
            cts: CtsSettings::default(),
            orca: OrcaSettings::default(),
            vo: VoSettings::default(),
            potential_field: PotentialFieldSettings::default(),
            cbf: CbfSettings::default(),
        }
    }
}

impl Campaign {
    /// The built-in campaign of recorded encounters (`evade campaign
    /// --recorded FILE ...` without a campaign file): no generated
    /// encounter, `files` with protected radius `protected_radius`, and
    /// settings of aircraft scale: an airborne detect-and-avoid radar (range
    /// 20 km all around, range σ 15 m, bearing and elevation σ 0.5°, 5 %
    /// dropout, 1 Hz, 0.5 s latency; tracker q = 2 m²/s³, initial velocity σ
    /// 300 m/s, timeout 5 s), the law's zone the sensor's range, ORCA and VO
    /// horizons 60 s, the potential field's influence radius 4R and gain
    /// 5·10⁵·(R/25 m)³ m⁴/s² (the default's scaled), velocity tracking 2 s.
    pub fn recorded_default(files: Vec<String>, protected_radius: f64) -> Self {
        let d = Self::default();
        Self {
            name: "recorded".into(),
            encounters: 0,
            simulation: SimSettings {
                tracking_time: 2.0,
                ..d.simulation
            },
            sensor: SensorSettings {
                model: SensorModel::Onboard,
                range: 20_000.0,
                fov_half_angle_deg: 180.0,
                range_std: 15.0,
                bearing_std_deg: 0.5,
                elevation_std_deg: 0.5,
                dropout: 0.05,
                latency: 0.5,
                period: 1.0,
                process_noise: 2.0,
                initial_velocity_std: 300.0,
                track_timeout: 5.0,
                confirm_velocity_std: f64::INFINITY,
            },
            recorded: RecordedSettings {
                files,
                protected_radius,
                ..RecordedSettings::default()
            },
            cts: CtsSettings {
                zone_radius: 20_000.0,
                ..d.cts
            },
            orca: OrcaSettings::aircraft(),
            vo: VoSettings::aircraft(),
            potential_field: PotentialFieldSettings::scaled(protected_radius),
            ..d
        }
    }

    /// Protected radius R = 2·radius + clearance, m.
    pub fn protected_radius(&self) -> f64 {
        2.0 * self.vehicle.radius() + self.encounter.clearance
    }

    /// Hit radius 2·radius, m.
    pub fn hit_radius(&self) -> f64 {
        2.0 * self.vehicle.radius()
    }

    /// The methods in output order, `none` first, without repeats.
    pub fn method_list(&self) -> Vec<Method> {
        let mut m = self.methods.clone();
        m.push(Method::None);
        m.sort();
        m.dedup();
        m
    }

    /// Parses a campaign from TOML text; fields left out keep their defaults.
    pub fn from_toml(text: &str) -> Result<Self, ConfigError> {
        let campaign: Campaign = toml::from_str(text).map_err(|e| {
            let offset = e.span().map(|s| s.start.min(text.len())).unwrap_or(0);
            let line = text[..offset].matches('\n').count() + 1;
            let message = e.message().trim().to_string();
            let message = match field_at(text, line) {
                Some(field) if !message.contains(&format!("`{}`", leaf(&field))) => {
                    format!("{field}: {message}")
                }
                _ => message,
            };
            ConfigError::Toml { message, line }
        })?;
        match campaign.validate() {
            Ok(()) => Ok(campaign),
            Err(ConfigError::Invalid { field, message, .. }) => Err(ConfigError::Invalid {
                line: locate(text, &field),
                field,
                message,
            }),
            Err(e) => Err(e),
        }
    }

    /// Checks every value's domain; the error names the field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if Preset::from_name(&self.vehicle.preset).is_none() {
            return Err(invalid(
                "vehicle.preset",
                format!(
                    "unknown preset \"{}\": expected multirotor or fixed-wing",
                    self.vehicle.preset
                ),
            ));
        }
        positive("vehicle.radius", self.vehicle.radius())?;
        let v = self.vehicle.limits();
        if let Err((field, message)) = v.validate() {
            return Err(invalid(&format!("vehicle.{field}"), message));
        }
        let e = &self.encounter;
        non_negative("encounter.clearance", e.clearance)?;
        positive("encounter.miss_max_factor", e.miss_max_factor)?;
        range("encounter.time_to_cpa", e.time_to_cpa, true)?;
        non_negative("encounter.time_after_cpa", e.time_after_cpa)?;
        non_negative("encounter.min_start_separation", e.min_start_separation)?;
        positive("encounter.min_relative_speed", e.min_relative_speed)?;
        range("encounter.own_speed", e.own_speed, true)?;
        range("encounter.intruder_speed", e.intruder_speed, true)?;
        range("encounter.own_vertical_rate", e.own_vertical_rate, false)?;
        range(
            "encounter.intruder_vertical_rate",
            e.intruder_vertical_rate,
            false,
        )?;
        if !(0.0..=1.0).contains(&e.manoeuvre_probability) {
            return Err(invalid(
                "encounter.manoeuvre_probability",
                format!("must be in [0, 1], found {}", e.manoeuvre_probability),
            ));
        }
        non_negative("encounter.max_turn_rate_deg", e.max_turn_rate_deg)?;
        non_negative("encounter.max_climb_rate", e.max_climb_rate)?;
        positive("encounter.climb_time_constant", e.climb_time_constant)?;
        // Every drawn velocity must lie inside the envelope.
        let h_max = e.own_speed[1].max(e.intruder_speed[1]);
        let h_min = e.own_speed[0].min(e.intruder_speed[0]);
        let up = e.own_vertical_rate[1].max(e.intruder_vertical_rate[1]);
        let down = -e.own_vertical_rate[0].min(e.intruder_vertical_rate[0]);
        let fastest = libm::hypot(h_max, up.max(down).max(0.0));
        if fastest > v.max_speed {
            return Err(invalid(
                "encounter.own_speed",
                format!(
                    "speeds up to {fastest:.3} m/s exceed the vehicle's max_speed = {}",
                    v.max_speed
                ),
            ));
        }
        if h_min < v.min_speed {
            return Err(invalid(
                "encounter.own_speed",
                format!(
                    "horizontal speeds down to {h_min} m/s are below the vehicle's min_speed = {}",
                    v.min_speed
                ),
            ));
        }
        if up > v.max_climb_rate || down > v.max_descent_rate {
            return Err(invalid(
                "encounter.own_vertical_rate",
                format!(
                    "vertical rates [{}, {up}] m/s exceed the vehicle's [-{}, {}]",
                    -down, v.max_descent_rate, v.max_climb_rate
                ),
            ));
        }
        let s = &self.simulation;
        positive("simulation.dt", s.dt)?;
        let z = &self.sensor;
        let spec = SensorSettings {
            model: SensorModel::Onboard,
            ..*z
        }
        .spec()
        .unwrap_or_default();
        if let Err((field, message)) = spec.validate() {
            return Err(invalid(&format!("sensor.{field}"), message));
        }
        if !z.range.is_finite() {
            return Err(invalid("sensor.range", "must be finite"));
        }
        if z.model == SensorModel::Onboard && z.period < s.dt {
            return Err(invalid(
                "sensor.period",
                format!(
                    "must be at least simulation.dt = {}, found {}",
                    s.dt, z.period
                ),
            ));
        }
        let r = &self.recorded;
        positive("recorded.protected_radius", r.protected_radius)?;
        positive("recorded.hit_radius", r.hit_radius)?;
        if r.hit_radius > r.protected_radius {
            return Err(invalid(
                "recorded.hit_radius",
                format!(
                    "must not exceed recorded.protected_radius = {}",
                    r.protected_radius
                ),
            ));
        }
        positive("recorded.max_acceleration", r.max_acceleration)?;
        if !r.files.is_empty()
            && self.potential_field.influence_radius <= r.protected_radius
            && self.methods.contains(&Method::PotentialField)
        {
            return Err(invalid(
                "potential_field.influence_radius",
                format!(
                    "must exceed the recorded encounters' protected radius {}",
                    r.protected_radius
                ),
            ));
        }
        non_negative("simulation.violation_tolerance", s.violation_tolerance)?;
        positive("simulation.tracking_time", s.tracking_time)?;
        non_negative("simulation.control_period", s.control_period)?;
        if s.control_period > 0.0 && s.control_period < s.dt {
            return Err(invalid(
                "simulation.control_period",
                format!(
                    "must be 0 (every stage) or at least simulation.dt = {}, found {}",
                    s.dt, s.control_period
                ),
            ));
        }
        positive("simulation.adaptive_tolerance", s.adaptive_tolerance)?;
        for (field, step) in [
            ("simulation.adaptive_max_step", s.adaptive_max_step),
            (
                "simulation.adaptive_max_straight_step",
                s.adaptive_max_straight_step,
            ),
        ] {
            if !(step.is_finite() && step >= s.dt) {
                return Err(invalid(
                    field,
                    format!("must be at least simulation.dt = {}, found {step}", s.dt),
                ));
            }
        }
        if s.coast_while_waiting && !s.coast {
            return Err(invalid(
                "simulation.coast_while_waiting",
                "coasts while the law waits, which needs simulation.coast = true",
            ));
        }
        let longest =
            e.time_to_cpa[1].max(e.min_start_separation / e.min_relative_speed) + e.time_after_cpa;
        if longest / s.dt > 1e7 {
            return Err(invalid(
                "simulation.dt",
                "more than 10^7 steps per encounter: use a larger dt",
            ));
        }
        if self.encounters == 0 && self.recorded.files.is_empty() {
            return Err(invalid(
                "encounters",
                "must be at least 1 (or give recorded.files)",
            ));
        }
        if self.chunk == 0 {
            return Err(invalid("chunk", "must be at least 1"));
        }
        if self.methods.is_empty() {
            return Err(invalid("methods", "must name at least one method"));
        }
        non_negative("cts.gain", self.cts.gain)?;
        non_negative("cts.zone_radius", self.cts.zone_radius)?;
        non_negative("cts.margin_sigmas", self.cts.margin_sigmas)?;
        non_negative("cts.margin_floor", self.cts.margin_floor)?;
        non_negative("cts.hysteresis", self.cts.hysteresis)?;
        positive("cts.margin_max_fraction", self.cts.margin_max_fraction)?;
        if !(self.cts.activation_factor >= 1.0 && self.cts.activation_factor.is_finite()) {
            return Err(invalid(
                "cts.activation_factor",
                format!(
                    "must be a finite number ≥ 1, found {}",
                    self.cts.activation_factor
                ),
            ));
        }
        let field = |e: evade_sim::files::FieldError| invalid(&e.field, e.message);
        self.cbf.validate().map_err(field)?;
        self.orca.validate().map_err(field)?;
        self.vo.validate().map_err(field)?;
        self.potential_field.validate().map_err(field)?;
        if self.potential_field.influence_radius <= self.protected_radius() {
            return Err(invalid(
                "potential_field.influence_radius",
                format!(
                    "must exceed the protected radius R = {}",
                    self.protected_radius()
                ),
            ));
        }
        Ok(())
    }

    /// The campaign as TOML text, readable by [`Campaign::from_toml`]: the
    /// structure read, serialised, every field written out.
    pub fn to_toml(&self) -> String {
        // Plain data: serialising cannot fail; an error would be a bug,
        // reported in the text rather than by a panic.
        toml::to_string(self).unwrap_or_else(|e| format!("# cannot serialise the campaign: {e}\n"))
    }
}

impl Serialize for Method {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

impl<'de> Deserialize<'de> for Method {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        Method::from_name(&s).ok_or_else(|| {
            let names: Vec<&str> = Method::ALL.iter().map(|m| m.name()).collect();
            serde::de::Error::custom(format!(
                "unknown method \"{s}\" in `methods`: expected one of {}",
                names.join(", ")
            ))
        })
    }
}

fn positive(field: &str, x: f64) -> Result<(), ConfigError> {
    if x.is_finite() && x > 0.0 {
        Ok(())
    } else {
        Err(invalid(
            field,
            format!("must be a positive finite number, found {x}"),
        ))
    }
}

fn non_negative(field: &str, x: f64) -> Result<(), ConfigError> {
    if x.is_finite() && x >= 0.0 {
        Ok(())
    } else {
        Err(invalid(
            field,
            format!("must be a non-negative finite number, found {x}"),
        ))
    }
}

fn range(field: &str, r: [f64; 2], non_negative: bool) -> Result<(), ConfigError> {
    if !(r[0].is_finite() && r[1].is_finite() && r[0] <= r[1]) {
        return Err(invalid(
            field,
            format!(
                "must be [low, high] with low ≤ high, found [{}, {}]",
                r[0], r[1]
            ),
        ));
    }
    if non_negative && r[0] < 0.0 {
        return Err(invalid(
            field,
            format!("must not be negative, found {}", r[0]),
        ));
    }
    Ok(())
}

/// The last part of a dotted path.
fn leaf(field: &str) -> &str {
    field.rsplit('.').next().unwrap_or(field)
}

/// The dotted path of the key set on 1-based line `line` (`section.key`),
/// if that line sets one.
fn field_at(text: &str, line: usize) -> Option<String> {
    let mut section: Option<String> = None;
    for (i, l) in text.lines().enumerate() {
        let t = l.trim();
        if t.starts_with('[') {
            section = Some(t.trim_matches(|c| c == '[' || c == ']').trim().to_string());
        }
        if i + 1 == line {
            let (key, _) = t.split_once('=')?;
            let key = key.trim();
            return Some(match &section {
                Some(s) => format!("{s}.{key}"),
                None => key.to_string(),
            });
        }
    }
    None
}

/// 1-based line of the key a dotted field path names (`section.key` in
/// `[section]`, or a top-level `key`).
fn locate(text: &str, field: &str) -> Option<usize> {
    let (section, key) = match field.split_once('.') {
        Some((s, k)) => (Some(s), k),
        None => (None, field),
    };
    let mut in_section = section.is_none();
    for (i, line) in text.lines().enumerate() {
        let t = line.trim();
        if t.starts_with('[') {
            in_section = section.is_some_and(|s| t.trim_matches(|c| c == '[' || c == ']') == s);
            continue;
        }
        if in_section && t.starts_with(key) && t[key.len()..].trim_start().starts_with('=') {
            return Some(i + 1);
        }
    }
    None
}
