//! Scenario runs on the engine: a [`Scenario`] becomes an [`Engine`] of
//! vehicles flying their methods, and a recorder observes every step to
//! produce the [`Run`] (time series of the paper's figure, metrics).

use crate::control::{Decision, Demand};
use crate::engine::{Engine, EngineConfig, Integrator, Observer, Timing, VehicleSetup};
use crate::guidance::Guidance;
use crate::methods::Method;
use crate::record::{PairMetrics, PairSample, Run, VehicleMetrics, VehicleSample};
use crate::rng::mix64;
use crate::scenario::{ControllerTiming, Scenario, ScenarioError};
use crate::sensor::Onboard;
use crate::vehicle::Saturated;
use evade_core::energy::encounter_angle_rate;
use evade_core::{assess, CommandStatus, DVec3};

/// The command a vehicle applies at one instant (the law's view of a
/// [`Decision`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Applied {
    /// Acceleration asked of the vehicle before its limits, units/s²
    /// (zero when its method is idle).
    pub acceleration: DVec3,
    /// Commanded rate u, rad/s.
    pub rate: f64,
    /// Index of the intruder responded to, if any.
    pub target: Option<usize>,
    /// Status of the law's command against the target.
    pub status: Option<CommandStatus>,
}

impl Applied {
    /// No command.
    pub const NONE: Self = Self {
        acceleration: DVec3::ZERO,
        rate: 0.0,
        target: None,
        status: None,
    };

    fn from(d: &Decision) -> Self {
        Self {
            acceleration: match d.demand {
                Demand::Acceleration(a) => a,
                _ => DVec3::ZERO,
            },
            rate: d.rate,
            target: d.target,
            status: d.status,
        }
    }
}

/// Runs a scenario to its end and returns the recorded run.
pub fn simulate(scenario: &Scenario) -> Result<Run, ScenarioError> {
    scenario.validate()?;
    let mut sim = Simulator::new(scenario);
    sim.run();
    Ok(sim.finish())
}

/// The seed of vehicle `i`'s sensor noise in a scenario seeded `seed`.
pub fn noise_seed(seed: u64, i: usize) -> u64 {
    mix64(mix64(seed) ^ (i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15))
}

/// The engine's vehicles for a (valid) scenario.
pub fn vehicles_of(scenario: &Scenario) -> Result<Vec<VehicleSetup<Method>>, ScenarioError> {
    scenario
        .vehicles
        .iter()
        .enumerate()
        .map(|(i, v)| {
            let timing = match (v.control, scenario.sim.controller) {
                (Some(c), _) => Timing::Sampled {
                    period_s: c.period_s,
                    latency_s: c.latency_s,
                },
                (None, ControllerTiming::Sampled { period_s }) => Timing::Sampled {
                    period_s,
                    latency_s: 0.0,
                },
                (None, ControllerTiming::EveryStage) => Timing::EveryStage,
            };
            Ok(VehicleSetup {
                name: v.name.clone(),
                radius: v.radius,
                position: v.position,
                velocity: v.velocity,
                controller: scenario.method_of(i)?,
                guidance: Guidance {
                    when_idle: v.when_idle,
                    ..Guidance::hold(v.velocity)
                },
                limits: v.limits,
                timing,
                sensor: v.sensor,
                tracking_time: v.tracking_time,
                noise_seed: noise_seed(scenario.sim.seed, i),
                record_heading: true,
            })
        })
        .collect()
}

/// Records the time series of a run at every sample.
struct Recorder {
    sample_every: u64,
    clearance: f64,
    vehicles: Vec<Vec<VehicleSample>>,
    pairs: Vec<(usize, usize, Vec<PairSample>)>,
}

impl Recorder {
    fn record(&mut self, e: &Engine<Method>) {
        let t = e.time();
        let bodies = e.bodies();
        let flown: &[Saturated] = e.flown();
        let now: Vec<Applied> = e.decisions().iter().map(Applied::from).collect();
        for (i, series) in self.vehicles.iter_mut().enumerate() {
            let b = &bodies[i];
            let rec = e.vehicle_record(i);
            series.push(VehicleSample {
                t,
                position: b.position,
                velocity: b.velocity,
                acceleration: flown[i].acceleration,
                rate: now[i].rate,
                target: now[i].target,
                control_cost: rec.control_cost,
                accel_cost: rec.accel_cost,
                commanded_acceleration: now[i].acceleration,
                saturation: flown[i].fraction,
                limits: flown[i].flags,
                geometry_limited: now[i].status == Some(CommandStatus::GeometryLimited),
            });
        }
        for (i, j, series) in self.pairs.iter_mut() {
            let (i, j) = (*i, *j);
            let s = assess(&bodies[i], &bodies[j], self.clearance);
            let rel = &s.screen.relative;
            let rel_accel = flown[i].acceleration - flown[j].acceleration;
            let onboard: Option<&Onboard> = e.onboard(i);
            series.push(PairSample {
                t,
                relative_position: rel.own_in_intruder,
                relative_velocity: rel.own_velocity_in_intruder,
                relative_acceleration: rel_accel,
                distance: rel.distance,
                speed: rel.speed,
                radial_speed: rel.radial_speed,
                tangential_speed: rel.tangential_speed,
                time_to_collide_s: s.screen.time_to_collide_s,
                encounter_angle: s.encounter_angle,
                encounter_angle_rate: encounter_angle_rate(
                    rel.own_in_intruder,
                    rel.own_velocity_in_intruder,
                    rel_accel,
                ),
                miss_angle: s.miss_angle,
                miss_distance: s.screen.miss_distance,
                threat_state: s.screen.threat_state,
                rate: if now[i].target == Some(j) {
                    now[i].rate
                } else {
                    0.0
                },
                threat: s.needs_action(),
                status: s.status(),
                track: onboard.map(|o| o.snapshot(j, t, &bodies[i], &bodies[j])),
            });
        }
    }
}

impl Observer<Method> for Recorder {
    fn on_step(&mut self, e: &Engine<Method>) {
        if e.steps() % self.sample_every == 0 {
            self.record(e);
        }
    }
}

/// A running scenario (see [`simulate`] for the whole run at once).
pub struct Simulator {
    scenario: Scenario,
    engine: Engine<Method>,
    recorder: Recorder,
    steps_total: u64,
}

impl Simulator {
    /// A simulator at t = 0 (the scenario must be valid: see
    /// [`Scenario::validate`]; a method that cannot be built flies as
    /// `none`).
    pub fn new(scenario: &Scenario) -> Self {
        let n = scenario.vehicles.len();
        let dt = scenario.sim.dt;
        let vehicles = vehicles_of(scenario).unwrap_or_else(|_| {
            // Unreachable for validated scenarios; keep the vehicles, drop
            // their methods.
            scenario
                .vehicles
                .iter()
                .map(|v| VehicleSetup::new(&v.name, v.radius, v.position, v.velocity, Method::None))
                .collect()
        });
        let config = EngineConfig {
            dt,
            t0: 0.0,
            integrator: Integrator::Rk4,
            violation_tolerance: scenario.sim.violation_tolerance,
            clearance: scenario.law.clearance,
            pair_metrics: true,
            coast: false,
            perception_range: f64::INFINITY,
            parallel_from: usize::MAX,
            adaptive: None,
        };
        let mut pairs = Vec::new();
        for i in 0..n {
            for j in 0..n {
                if i != j {
                    pairs.push((i, j, Vec::new()));
                }
            }
        }
        Self {
            engine: Engine::new(config, vehicles),
            recorder: Recorder {
                sample_every: ((scenario.sim.sample_period / dt).round() as u64).max(1),
                clearance: scenario.law.clearance,
                vehicles: vec![Vec::new(); n],
                pairs,
            },
            steps_total: (scenario.sim.t_end / dt).round() as u64,
            scenario: scenario.clone(),
        }
    }

    /// Current time, s.
    pub fn time(&self) -> f64 {
        self.engine.time()
    }

    /// Current states of the vehicles.
    pub fn bodies(&self) -> &[evade_core::Body] {
        self.engine.bodies()
    }

    /// What each vehicle flew at the first stage of the last step: the
    /// acceleration after its limits, and which limits acted.
    pub fn flown(&self) -> &[Saturated] {
        self.engine.flown()
    }

    /// The law's command of each vehicle at the first stage of the last step
    /// (before the vehicle's limits).
    pub fn commanded(&self) -> Vec<Applied> {
        self.engine.decisions().iter().map(Applied::from).collect()
    }

    /// Vehicle `i`'s onboard sensing, if it has a sensor.
    pub fn onboard(&self, i: usize) -> Option<&Onboard> {
        self.engine.onboard(i)
    }

    /// The engine underneath.
    pub fn engine(&self) -> &Engine<Method> {
        &self.engine
    }

    /// One RK4 step of dt.
    pub fn advance(&mut self) {
        self.engine.advance(1, &mut self.recorder);
    }

    /// Runs every remaining step.
    pub fn run(&mut self) {
        while self.engine.steps() < self.steps_total {
            self.advance();
        }
        self.engine.observe_final();
        self.recorder.record(&self.engine);
    }

    /// The recorded run and its metrics.
    pub fn finish(self) -> Run {
        let e = &self.engine;
        let dt = self.scenario.sim.dt;
        let tolerance = self.scenario.sim.violation_tolerance;
        let vehicles = self
            .scenario
            .vehicles
            .iter()
            .enumerate()
            .map(|(i, spec)| {
                let rec = e.vehicle_record(i);
                let v0 = rec.initial_velocity;
                let v1 = e.bodies()[i].velocity;
                VehicleMetrics {
                    name: spec.name.clone(),
                    deflection_deg: e.deflection_deg(i),
                    ke_change: 0.5 * (v1.length_squared() - v0.length_squared()),
                    control_cost: rec.control_cost,
                    accel_cost: rec.accel_cost,
                    final_speed: v1.length(),
                    saturated_time_s: rec.saturated_steps as f64 * dt,
                    geometry_limited_time_s: rec.geometry_limited_steps as f64 * dt,
                    max_envelope_correction: rec.max_envelope_correction,
                }
            })
            .collect();
        let pairs = e
            .pairs()
            .iter()
            .map(|p| PairMetrics {
                a: self.scenario.vehicles[p.i].name.clone(),
                b: self.scenario.vehicles[p.j].name.clone(),
                min_separation: p.min_separation_at_steps,
                t_min_separation: p.t_min_separation_at_steps,
                activation_time: p.activation_time,
                hit: p.min_separation_at_steps < p.hit_radius,
                clearance_violation: p.min_separation_at_steps < p.protected_radius - tolerance,
                hit_radius: p.hit_radius,
                protected_radius: p.protected_radius,
            })
            .collect();
        Run {
            steps: e.steps(),
            vehicle_series: self.recorder.vehicles,
            pair_series: self.recorder.pairs,
            vehicles,
            pairs,
            scenario: self.scenario,
        }
    }
}
