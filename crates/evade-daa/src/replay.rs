//! Replaying a recorded encounter through the model: open loop (the threat
//! assessment and the command the law would give at every recorded step,
//! beside DAIDALUS-comparable quantities) and closed loop (the ownship flies
//! the law while the intruders follow their recorded tracks).

use crate::consistency::VelocityFit;
use crate::model::{Encounter, LocalState, PairMetrics, StepOptions, Track, Wind};
use evade_core::math::angle_between;
use evade_core::{
    assess, command, Assessment, Command, DVec3, Law, LawOptions, RobustLaw, RobustOptions,
};
use evade_sim::guidance::{Guidance, RecordedTrack, Route, WhenIdle};
use evade_sim::methods::{
    LawController, Method, Orca, OrcaSettings, PotentialField, PotentialFieldSettings,
    RobustController, VelocityObstacle, VoSettings,
};
use evade_sim::MethodChoice;
use evade_sim::{Engine, EngineConfig, Integrator, Observer, VehicleSetup};
use std::sync::Arc;

/// How a recorded encounter is assessed: sizes and the law's options.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReplayOptions {
    /// Protected radius R, m: the two aircraft are given radius R/2 each and
    /// the law's clearance is 0, so the threat is d < R. Typical: 1,219.2 m
    /// (4,000 ft, the horizontal well-clear distance of DO-365).
    pub protected_radius_m: f64,
    /// The law's options (gain, zone, actuation, conventions); its `clearance`
    /// is ignored (see `protected_radius_m`).
    pub law: LawOptions,
    /// Closed loop only: while the law is idle the ownship tracks its
    /// recorded velocity, dv/dt = a_rec + (v_rec − v)/τ with this time
    /// constant τ, s (tracking – avoidance – tracking; it resumes the recorded
    /// course without flying back to the recorded track). `None`: after an
    /// avoidance it keeps the velocity it has. Typical: 5 s.
    pub recovery_time_s: Option<f64>,
    /// Closed loop only: the method the ownship flies (default the law;
    /// ORCA, VO and the potential field with their aircraft-scale
    /// parameters: 60 s horizons, influence radius 4R).
    pub method: MethodChoice,
    /// Closed loop only: the largest acceleration of the ownship's
    /// manoeuvres and recovery, m/s² (`f64::INFINITY`: unlimited). Default
    /// 0.5 g.
    pub max_acceleration_mps2: f64,
    /// Closed loop only: fly against the recording's positions with
    /// velocities consistent with them (a local fit of ±2 s,
    /// [`crate::consistency::VelocityFit`]) instead of the recorded velocity
    /// columns, which some recordings quantise or update only once a second
    /// (MIT LL's tables disagree with their positions by up to 3.8°).
    /// Default true.
    pub position_consistent: bool,
    /// Closed loop only: the law's profile for `method = cts`. Robust (the
    /// default): MODEL §9 with speed-preserving actuation (an aircraft turns
    /// its velocity), against the 0.5 g limit of the default options, acting
    /// when time says (the evasion zone bounds it only when set to other than
    /// the model's default 2R: a replay has no sensor range); paper:
    /// the paper's law, as earlier versions flew it.
    pub profile: evade_sim::Profile,
}

impl Default for ReplayOptions {
    /// R = 4,000 ft, the robust law with gain 1 under a 0.5 g limit, recovery
    /// in 30 s.
    fn default() -> Self {
        Self {
            protected_radius_m: 1219.2,
            law: LawOptions::with_gain(1.0, 0.0),
            recovery_time_s: Some(30.0),
            method: MethodChoice::Cts,
            max_acceleration_mps2: 0.5 * G_MPS2,
            position_consistent: true,
            profile: evade_sim::Profile::Robust,
        }
    }
}

impl ReplayOptions {
    /// The paper's law with no acceleration limit: the closed loop of
    /// earlier versions.
    pub fn paper() -> Self {
        Self {
            profile: evade_sim::Profile::Paper,
            max_acceleration_mps2: f64::INFINITY,
            ..Self::default()
        }
    }
}

/// Standard gravity, m/s².
pub const G_MPS2: f64 = 9.806_65;

impl ReplayOptions {
    /// Radius of each body for protected radius R.
    fn body_radius(&self) -> f64 {
        self.protected_radius_m / 2.0
    }

    fn law(&self) -> LawOptions {
        LawOptions {
            clearance: 0.0,
            ..self.law
        }
    }
}

/// One row of an open-loop replay: one time step and one intruder.
#[derive(Clone, Debug, PartialEq)]
pub struct ReplayRow {
    /// Time, s.
    pub time_s: f64,
    /// Ownship name.
    pub ownship: String,
    /// Intruder name.
    pub intruder: String,
    /// DAIDALUS-comparable quantities.
    pub metrics: PairMetrics,
    /// Our threat assessment of the pair.
    pub assessment: Assessment,
    /// The command our law would give the ownship against this intruder.
    pub command: Command,
    /// The ownship in the step's local frame: position, air velocity (what
    /// DAIDALUS and the model use) and ground velocity.
    pub ownship_state: LocalState,
    /// The intruder in the same frame.
    pub intruder_state: LocalState,
    /// The wind applied at this step.
    pub wind: Wind,
}

/// The open-loop replay of every step and intruder of `encounter`, with the
/// default [`StepOptions`] (the file's wind, intruder states up to 10 s old
/// extrapolated).
pub fn replay(encounter: &Encounter, options: &ReplayOptions) -> Vec<ReplayRow> {
    replay_with(encounter, options, &StepOptions::default())
}

/// The open-loop replay of every step and intruder of `encounter`, the steps
/// built with `steps` ([`Encounter::steps_with`]): with wind, the model sees
/// the air velocities DAIDALUS computes with (their difference is the
/// relative velocity over the ground up to the projection).
pub fn replay_with(
    encounter: &Encounter,
    options: &ReplayOptions,
    steps: &StepOptions,
) -> Vec<ReplayRow> {
    let r = options.body_radius();
    let law = options.law();
    encounter
        .daidalus_rows_with(steps)
        .into_iter()
        .zip(encounter.steps_with(steps).iter().flat_map(|s| {
            s.intruders
                .iter()
                .map(move |i| (s.ownship, *i, s.wind))
                .collect::<Vec<_>>()
        }))
        .map(|(row, (own_state, intruder_state, wind))| {
            let (own, intruder) = (own_state.to_body(r), intruder_state.to_body(r));
            ReplayRow {
                assessment: assess(&own, &intruder, 0.0),
                command: command(&own, &intruder, &law),
                ownship_state: own_state,
                intruder_state,
                wind,
                time_s: row.time_s,
                ownship: row.ownship,
                intruder: row.intruder,
                metrics: row.metrics,
            }
        })
        .collect()
}

/// The engine's recorded track of `track` (cubic Hermite between its
/// states); `None` when it has no state or its times do not increase.
pub fn recorded_track(track: &Track) -> Option<RecordedTrack> {
    RecordedTrack::new(
        track
            .states
            .iter()
            .map(|s| (s.time_s, s.position_m, s.velocity_mps)),
    )
}

/// Position and velocity of a recorded track at time `t`: cubic Hermite
/// interpolation between the bracketing states (exact for straight flight).
/// `None` outside the recorded span.
pub fn track_state(track: &Track, t: f64) -> Option<(DVec3, DVec3)> {
    track_kinematics(track, t).map(|(p, v, _)| (p, v))
}

/// Position, velocity and acceleration of a recorded track at time `t`
/// (the cubic Hermite interpolant and its first two derivatives); `None`
/// outside the recorded span.
pub fn track_kinematics(track: &Track, t: f64) -> Option<(DVec3, DVec3, DVec3)> {
    let first = track.states.first()?;
    let last = track.states.last()?;
    if !(t >= first.time_s && t <= last.time_s) {
        return None;
    }
    Some(recorded_track(track)?.at(t))
}

/// One sample of a closed-loop replay.
#[derive(Clone, Debug, PartialEq)]
pub struct ClosedLoopSample {
    /// Time, s.
    pub time_s: f64,
    /// Ownship position flown under the law, m (the file's world frame).
    pub position_m: DVec3,
    /// Ownship velocity, m/s.
    pub velocity_mps: DVec3,
    /// Recorded ownship position at this time, m.
    pub recorded_position_m: DVec3,
    /// Smallest distance to any intruder, flown, m.
    pub min_distance_m: f64,
    /// Smallest distance to any intruder, recorded, m.
    pub recorded_min_distance_m: f64,
    /// Commanded rate u, rad/s.
    pub rate: f64,
}

/// Result of a closed-loop replay.
#[derive(Clone, Debug, PartialEq)]
pub struct ClosedLoop {
    /// Samples at every recorded ownship time.
    pub samples: Vec<ClosedLoopSample>,
    /// Minimum separation to any intruder with the law, over every step, m.
    pub min_separation_m: f64,
    /// Minimum separation in the recording, over the same steps, m.
    pub recorded_min_separation_m: f64,
    /// Angle between the ownship's final and initial velocity, degrees.
    pub deflection_deg: f64,
    /// First time the ownship's method acted, s.
    pub activation_time_s: Option<f64>,
    /// The flight measured against the reference (the recording), not the
    /// recording's own turns.
    pub deviation: Deviation,
}

/// How far the flown ownship departed from its reference (its recording,
/// with position-consistent velocities) over a closed loop.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Deviation {
    /// Largest horizontal distance across the reference track, m.
    pub max_lateral_m: f64,
    /// Largest vertical distance from the reference, m.
    pub max_vertical_m: f64,
    /// Largest angle between the flown and the reference horizontal
    /// velocity, deg.
    pub max_heading_deg: f64,
    /// Largest difference of speed from the reference, m/s.
    pub max_speed_mps: f64,
    /// Path flown less the reference's path, over the same time, m.
    pub extra_path_m: f64,
    /// Time the ownship is behind its reference at the end (the along-track
    /// distance over the reference speed), s.
    pub extra_time_s: f64,
    /// Heading difference at the end, deg.
    pub final_heading_deg: f64,
    /// Distance from the reference track at the end, m.
    pub final_offset_m: f64,
    /// Largest acceleration flown after the method first acted, m/s².
    pub max_acceleration_mps2: f64,
    /// Last time the method acted, s.
    pub last_action_s: Option<f64>,
    /// Time from the last action until the heading stays within 2° of the
    /// reference to the end, s; `None` when it never does.
    pub heading_settled_after_s: Option<f64>,
}

/// Why a closed-loop replay cannot be flown.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ClosedLoopError {
    /// The file has no aircraft.
    #[error("the file has no aircraft")]
    NoOwnship,
    /// The file has an ownship only.
    #[error("the file has only one aircraft ({0}): a closed loop needs an intruder")]
    NoIntruder(String),
    /// A track's times are not strictly increasing or a state is not finite.
    #[error("track {0}: its times must increase strictly and its states be finite")]
    BadTrack(String),
    /// No intruder is recorded at any time the ownship is.
    #[error("no intruder is recorded while the ownship {0} is")]
    NoCommonTime(String),
    /// The step is not a positive finite number.
    #[error("--dt must be a positive finite number of seconds, found {0}")]
    BadStep(f64),
    /// The span over the step would take too many steps.
    #[error("the ownship's span of {span_s} s at --dt {dt_s} s takes {steps:.3e} steps, more than the limit of {limit:.0e}: use a larger --dt or a shorter file")]
    TooManySteps {
        /// Recorded span, s.
        span_s: f64,
        /// The step, s.
        dt_s: f64,
        /// Steps it would take.
        steps: f64,
        /// The largest number of steps accepted.
        limit: f64,
    },
}

/// Largest number of closed-loop steps accepted (seconds of work).
pub const MAX_CLOSED_LOOP_STEPS: f64 = 1.0e7;

/// Records the closed-loop samples at the recorded ownship times.
struct Sampler<'a> {
    times: &'a [f64],
    next: usize,
    own: &'a RecordedTrack,
    intruders: &'a [RecordedTrack],
    samples: Vec<ClosedLoopSample>,
    min_sep: f64,
    rec_min: f64,
    activation: Option<f64>,
    deviation: Deviation,
    last_t: Option<f64>,
    /// Since when the heading has been within 2° (after the last action).
    within_since: Option<f64>,
}

/// Heading tolerance of a settled recovery, deg.
const SETTLED_HEADING_DEG: f64 = 2.0;

impl Sampler<'_> {
    fn distance(&self, t: f64, p: DVec3) -> f64 {
        self.intruders
            .iter()
            .filter(|tr| t >= tr.start() && t <= tr.end())
            .map(|tr| (p - tr.at(t).0).length())
            .fold(f64::INFINITY, f64::min)
    }

    fn deviate(&mut self, e: &Engine<Method>, t: f64, p: DVec3, v: DVec3) {
        let (q, w, _) = self.own.at(t);
        let horizontal = |x: DVec3| DVec3::new(x.x, x.y, 0.0);
        let d = p - q;
        let wh = horizontal(w);
        let across = match wh.try_normalize() {
            Some(u) => horizontal(d) - u * horizontal(d).dot(u),
            None => horizontal(d),
        };
        let heading = match (horizontal(v).try_normalize(), wh.try_normalize()) {
            (Some(a), Some(b)) => angle_between(a, b).to_degrees(),
            _ => 0.0,
        };
        let dev = &mut self.deviation;
        dev.max_lateral_m = dev.max_lateral_m.max(across.length());
        dev.max_vertical_m = dev.max_vertical_m.max(d.z.abs());
        dev.max_heading_deg = dev.max_heading_deg.max(heading);
        dev.max_speed_mps = dev.max_speed_mps.max((v.length() - w.length()).abs());
        if let Some(t0) = self.last_t {
            dev.extra_path_m += (v.length() - w.length()) * (t - t0);
        }
        self.last_t = Some(t);
        dev.final_heading_deg = heading;
        dev.final_offset_m = (across + DVec3::new(0.0, 0.0, d.z)).length();
        dev.extra_time_s = match w.try_normalize() {
            Some(u) if w.length() > 0.0 => -d.dot(u) / w.length(),
            _ => 0.0,
        };
        if self.activation.is_some() {
            dev.max_acceleration_mps2 = dev
                .max_acceleration_mps2
                .max(e.flown()[0].acceleration.length());
        }
        if e.decisions()[0].active {
            dev.last_action_s = Some(t);
            self.within_since = None;
        } else if self.activation.is_some() {
            if heading <= SETTLED_HEADING_DEG {
                self.within_since.get_or_insert(t);
            } else {
                self.within_since = None;
            }
        }
        dev.heading_settled_after_s = match (dev.last_action_s, self.within_since) {
            (Some(a), Some(w)) => Some((w - a).max(0.0)),
            _ => None,
        };
    }

    fn observe(&mut self, e: &Engine<Method>, last: bool) {
        let t = e.time();
        let own = e.bodies()[0];
        let rate = e.decisions()[0].rate;
        if e.decisions()[0].active && self.activation.is_none() {
            self.activation = Some(t);
        }
        self.deviate(e, t, own.position, own.velocity);
        let d = self.distance(t, own.position);
        self.min_sep = self.min_sep.min(d);
        let recorded = self.own.at(t).0;
        let d_rec = self.distance(t, recorded);
        self.rec_min = self.rec_min.min(d_rec);
        while self.next < self.times.len() && (self.times[self.next] <= t + 1e-9 || last) {
            self.samples.push(ClosedLoopSample {
                time_s: t,
                position_m: own.position,
                velocity_mps: own.velocity,
                recorded_position_m: recorded,
                min_distance_m: d,
                recorded_min_distance_m: d_rec,
                rate,
            });
            self.next += 1;
            if last {
                break;
            }
        }
    }
}

impl Observer<Method> for Sampler<'_> {
    fn on_step(&mut self, e: &Engine<Method>) {
        self.observe(e, false);
    }
}

/// Flies the ownship of `encounter` under the law on the simulator's engine
/// (fixed-step RK4 of `dt_s`, the law at every stage, responding to the
/// intruder of greatest threat state) while every intruder follows its
/// recorded track (and is seen only within its recorded span). The ownship
/// is on its recording until the law first acts; afterwards, while the law
/// is idle, it tracks its recorded velocity with the recorded acceleration
/// fed forward (see [`ReplayOptions::recovery_time_s`]). Uses the file's
/// world frame (for a geodetic file, one projection centred on the first
/// ownship position).
pub fn closed_loop(
    encounter: &Encounter,
    options: &ReplayOptions,
    dt_s: f64,
) -> Result<ClosedLoop, ClosedLoopError> {
    if !(dt_s > 0.0 && dt_s.is_finite()) {
        return Err(ClosedLoopError::BadStep(dt_s));
    }
    let consistent;
    let encounter = if options.position_consistent {
        consistent = encounter.with_position_consistent_velocities(&VelocityFit::default());
        &consistent
    } else {
        encounter
    };
    let own_track = encounter.ownship().ok_or(ClosedLoopError::NoOwnship)?;
    let own = recorded_track(own_track)
        .ok_or_else(|| ClosedLoopError::BadTrack(own_track.name.clone()))?;
    if encounter.intruders().is_empty() {
        return Err(ClosedLoopError::NoIntruder(own_track.name.clone()));
    }
    let mut intruders = Vec::new();
    for tr in encounter.intruders() {
        intruders
            .push(recorded_track(tr).ok_or_else(|| ClosedLoopError::BadTrack(tr.name.clone()))?);
    }
    let (start, end) = (own.start(), own.end());
    if !intruders
        .iter()
        .any(|t| t.end() >= start && t.start() <= end)
    {
        return Err(ClosedLoopError::NoCommonTime(own_track.name.clone()));
    }
    let steps = ((end - start) / dt_s).ceil();
    if !(steps <= MAX_CLOSED_LOOP_STEPS) {
        return Err(ClosedLoopError::TooManySteps {
            span_s: end - start,
            dt_s,
            steps,
            limit: MAX_CLOSED_LOOP_STEPS,
        });
    }
    let radius = options.body_radius();
    let r_protected = options.protected_radius_m;
    // A critically damped return settles (to a few per cent) in about six
    // time constants: within the recovery time.
    let tracking = options
        .recovery_time_s
        .filter(|t| *t > 0.0)
        .map_or(1.0, |t| t / 6.0);
    let controller = match options.method {
        MethodChoice::Cts => match options.profile {
            evade_sim::Profile::Paper => match Law::new(options.law()) {
                Ok(l) => Method::Law(LawController::new(l)),
                Err(_) => Method::None,
            },
            evade_sim::Profile::Robust => {
                // Time decides when the robust law acts; with no sensor in
                // a replay, the zone only bounds it when it was set.
                let zone = if options.law.zone == evade_core::EvasionZone::default() {
                    evade_core::EvasionZone::Radius(1.0e7)
                } else {
                    options.law.zone
                };
                let law = LawOptions {
                    actuation: evade_sim::Preset::FixedWing.actuation(),
                    zone,
                    ..options.law()
                };
                match RobustLaw::new(RobustOptions::new(law)) {
                    Ok(l) => Method::Robust(RobustController::new(l)),
                    Err(_) => Method::None,
                }
            }
        },
        MethodChoice::None => Method::None,
        MethodChoice::Orca => {
            let o = OrcaSettings::aircraft();
            Method::Orca(Orca {
                time_horizon: o.time_horizon,
                neighbour_distance: f64::INFINITY,
                max_neighbours: usize::MAX,
                clearance: 0.0,
                radius_margin: o.radius_margin,
                reciprocal: false,
                time_step: Some(tracking),
                deadband: 1e-3,
            })
        }
        MethodChoice::Vo => {
            let o = VoSettings::aircraft();
            Method::VelocityObstacle(VelocityObstacle {
                time_horizon: o.time_horizon,
                clearance: 0.0,
                radius_margin: o.radius_margin,
            })
        }
        MethodChoice::Cbf => {
            let o = evade_sim::methods::CbfSettings::default();
            Method::Cbf(evade_sim::methods::Cbf {
                gamma: o.gamma,
                clearance: 0.0,
                radius_margin: o.radius_margin,
                unlimited_acceleration: o.unlimited_acceleration,
            })
        }
        MethodChoice::PotentialField => {
            let o = PotentialFieldSettings::scaled(r_protected);
            Method::PotentialField(PotentialField {
                influence_radius: o.influence_radius,
                repulsion_gain: o.repulsion_gain,
                clearance: 0.0,
            })
        }
    };
    let own = Arc::new(own);
    let (p0, v0, _) = own.at(start);
    let mut vehicles = vec![VehicleSetup {
        guidance: Guidance {
            route: Route::Recording(own.clone()),
            when_idle: if options.recovery_time_s.is_some_and(|t| t > 0.0) {
                WhenIdle::Rejoin
            } else {
                WhenIdle::Hold
            },
            manoeuvre: None,
        },
        limits: options
            .max_acceleration_mps2
            .is_finite()
            .then_some(evade_sim::VehicleLimits {
                max_acceleration: options.max_acceleration_mps2,
                ..evade_sim::VehicleLimits::UNLIMITED
            }),
        tracking_time: tracking,
        ..VehicleSetup::new(&own_track.name, radius, p0, v0, controller)
    }];
    for (tr, track) in encounter.intruders().iter().zip(&intruders) {
        let (p, v, _) = track.at(start);
        vehicles.push(VehicleSetup {
            guidance: Guidance {
                route: Route::Recording(Arc::new(track.clone())),
                when_idle: WhenIdle::Track,
                manoeuvre: None,
            },
            ..VehicleSetup::new(&tr.name, radius, p, v, Method::None)
        });
    }
    let config = EngineConfig {
        dt: dt_s,
        t0: start,
        integrator: Integrator::Rk4,
        violation_tolerance: 0.0,
        clearance: 0.0,
        pair_metrics: false,
        coast: false,
        perception_range: f64::INFINITY,
        parallel_from: usize::MAX,
        adaptive: None,
    };
    let mut engine = Engine::new(config, vehicles);
    let times: Vec<f64> = own_track.states.iter().map(|s| s.time_s).collect();
    let mut sampler = Sampler {
        times: &times,
        next: 0,
        own: &own,
        intruders: &intruders,
        samples: Vec::new(),
        min_sep: f64::INFINITY,
        rec_min: f64::INFINITY,
        activation: None,
        deviation: Deviation::default(),
        last_t: None,
        within_since: None,
    };
    let total = steps as u64;
    while engine.steps() < total {
        engine.advance(1, &mut sampler);
    }
    engine.evaluate_now();
    sampler.observe(&engine, true);
    Ok(ClosedLoop {
        deflection_deg: engine.deflection_deg(0),
        samples: sampler.samples,
        min_separation_m: sampler.min_sep,
        recorded_min_separation_m: sampler.rec_min,
        activation_time_s: sampler.activation,
        deviation: sampler.deviation,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::State;

    #[test]
    fn hermite_is_exact_for_straight_flight() {
        let v = DVec3::new(3.0, -2.0, 0.5);
        let track = Track {
            name: "x".into(),
            states: (0..4)
                .map(|k| State::new(k as f64, DVec3::new(1.0, 2.0, 3.0) + v * k as f64, v))
                .collect(),
        };
        let (p, w) = track_state(&track, 1.37).unwrap();
        assert!((p - (DVec3::new(1.0, 2.0, 3.0) + v * 1.37)).length() < 1e-12);
        assert!((w - v).length() < 1e-12);
        assert!(track_state(&track, 3.5).is_none());
    }
}

/// How a closed loop was flown, for [`replay_json`].
#[derive(Clone, Copy, Debug)]
pub struct ClosedLoopRun<'a> {
    /// The flight.
    pub flown: &'a ClosedLoop,
    /// The ownship's method by name (`cts`, `orca`, …).
    pub method: &'a str,
    /// RK4 step, s.
    pub dt_s: f64,
    /// Recovery time, s (0: none).
    pub recovery_time_s: f64,
}

/// A replay as the one JSON object `evade replay --json` prints: the file,
/// R, the number of rows and of rows under threat, and the closed loop
/// (null without one).
pub fn replay_json(
    file: &str,
    protected_radius_m: f64,
    rows: &[ReplayRow],
    closed: Option<ClosedLoopRun<'_>>,
) -> serde_json::Value {
    let threat_rows = rows.iter().filter(|r| r.assessment.needs_action()).count();
    let closed = closed.map(|c| {
        serde_json::json!({
            "method": c.method,
            "dt_s": c.dt_s,
            "recovery_time_s": c.recovery_time_s,
            "min_separation_m": c.flown.min_separation_m,
            "recorded_min_separation_m": c.flown.recorded_min_separation_m,
            "deflection_deg": c.flown.deflection_deg,
            "activation_time_s": c.flown.activation_time_s,
            "deviation": c.flown.deviation,
        })
    });
    serde_json::json!({
        "file": file,
        "protected_radius_m": protected_radius_m,
        "rows": rows.len(),
        "threat_rows": threat_rows,
        "closed_loop": closed,
    })
}
