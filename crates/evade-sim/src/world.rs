//! The simulator: N vehicles under the avoidance law, integrated together with
//! fixed-step RK4 (SPEC §8), the law evaluated at every stage or sampled.

use crate::record::{PairMetrics, PairSample, Run, VehicleMetrics, VehicleSample};
use crate::scenario::{ControllerTiming, Scenario, ScenarioError};
use evade_core::energy::encounter_angle_rate;
use evade_core::math::angle_between;
use evade_core::{command, select_priority, Body, Command, CommandStatus, DVec3, LawOptions};

/// The command a vehicle applies at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Applied {
    /// Acceleration added to the vehicle's velocity, units/s².
    pub acceleration: DVec3,
    /// Commanded rate u, rad/s.
    pub rate: f64,
    /// Index of the intruder responded to, if any.
    pub target: Option<usize>,
    /// Status of the command against the target (or `Idle` without one).
    pub status: Option<CommandStatus>,
}

impl Applied {
    const NONE: Self = Self {
        acceleration: DVec3::ZERO,
        rate: 0.0,
        target: None,
        status: None,
    };
}

/// The law of every vehicle at one instant: vehicle i responds to the
/// intruder of greatest threat state among all others ([`select_priority`]).
pub fn evaluate_law(bodies: &[Body], options: &[LawOptions], out: &mut [Applied]) {
    for (i, own) in bodies.iter().enumerate() {
        out[i] = Applied::NONE;
        if options[i].gain == 0.0 {
            continue;
        }
        let others = bodies
            .iter()
            .enumerate()
            .filter(|(j, _)| *j != i)
            .map(|(_, b)| b);
        if let Some(p) = select_priority(own, others, &options[i]) {
            let j = if p.index >= i { p.index + 1 } else { p.index };
            out[i] = Applied {
                acceleration: p.command.acceleration,
                rate: p.command.rate,
                target: Some(j),
                status: Some(p.command.status),
            };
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

/// A running simulation (see [`simulate`] for the whole run at once).
pub struct Simulator {
    scenario: Scenario,
    options: Vec<LawOptions>,
    bodies: Vec<Body>,
    initial_velocity: Vec<DVec3>,
    control_cost: Vec<f64>,
    accel_cost: Vec<f64>,
    applied: Vec<Applied>,
    held: Vec<Applied>,
    // RK4 scratch
    stage: Vec<Body>,
    k_pos: [Vec<DVec3>; 4],
    k_vel: [Vec<DVec3>; 4],
    k_u2: [Vec<f64>; 4],
    k_a2: [Vec<f64>; 4],
    step: u64,
    steps_total: u64,
    sample_every: u64,
    control_every: Option<u64>,
    vehicles: Vec<Vec<VehicleSample>>,
    pairs: Vec<(usize, usize, Vec<PairSample>)>,
    pair_metrics: Vec<PairMetrics>,
}

fn steps_in(period: f64, dt: f64) -> u64 {
    ((period / dt).round() as u64).max(1)
}

impl Simulator {
    /// A simulator at t = 0 (the scenario must be valid).
    pub fn new(scenario: &Scenario) -> Self {
        let n = scenario.vehicles.len();
        let options = scenario
            .vehicles
            .iter()
            .map(|v| scenario.law.options_for(v.gain, v.actuation))
            .collect();
        let bodies: Vec<Body> = scenario
            .vehicles
            .iter()
            .map(|v| Body::new(v.position, v.velocity, v.radius))
            .collect();
        let dt = scenario.sim.dt;
        let mut pairs = Vec::new();
        let mut pair_metrics = Vec::new();
        for i in 0..n {
            for j in 0..n {
                if i != j {
                    pairs.push((i, j, Vec::new()));
                }
                if i < j {
                    let hit = bodies[i].radius + bodies[j].radius;
                    pair_metrics.push(PairMetrics {
                        a: scenario.vehicles[i].name.clone(),
                        b: scenario.vehicles[j].name.clone(),
                        hit_radius: hit,
                        protected_radius: hit + scenario.law.clearance,
                        min_separation: f64::INFINITY,
                        t_min_separation: 0.0,
                        activation_time: None,
                        hit: false,
                        clearance_violation: false,
                    });
                }
            }
        }
        let zeros3 = || vec![DVec3::ZERO; n];
        let zeros = || vec![0.0; n];
        Self {
            scenario: scenario.clone(),
            options,
            initial_velocity: bodies.iter().map(|b| b.velocity).collect(),
            stage: bodies.clone(),
            bodies,
            control_cost: zeros(),
            accel_cost: zeros(),
            applied: vec![Applied::NONE; n],
            held: vec![Applied::NONE; n],
            k_pos: [zeros3(), zeros3(), zeros3(), zeros3()],
            k_vel: [zeros3(), zeros3(), zeros3(), zeros3()],
            k_u2: [zeros(), zeros(), zeros(), zeros()],
            k_a2: [zeros(), zeros(), zeros(), zeros()],
            step: 0,
            steps_total: (scenario.sim.t_end / dt).round() as u64,
            sample_every: steps_in(scenario.sim.sample_period, dt),
            control_every: match scenario.sim.controller {
                ControllerTiming::EveryStage => None,
                ControllerTiming::Sampled { period_s } => Some(steps_in(period_s, dt)),
            },
            vehicles: vec![Vec::new(); n],
            pairs,
            pair_metrics,
        }
    }

    /// Current time, s.
    pub fn time(&self) -> f64 {
        self.step as f64 * self.scenario.sim.dt
    }

    /// Current states of the vehicles.
    pub fn bodies(&self) -> &[Body] {
        &self.bodies
    }

    /// Runs every remaining step.
    pub fn run(&mut self) {
        while self.step < self.steps_total {
            self.advance();
        }
        self.law_at(0);
        self.observe(true);
    }

    /// The law's output at a stage state: fresh at every stage, or the held one.
    fn law_at(&mut self, stage_index: usize) {
        match self.control_every {
            None => {
                let (bodies, applied) = if stage_index == 0 {
                    (&self.bodies, &mut self.applied)
                } else {
                    (&self.stage, &mut self.applied)
                };
                evaluate_law(bodies, &self.options, applied);
            }
            Some(_) => self.applied.copy_from_slice(&self.held),
        }
    }

    /// One RK4 step of dt.
    pub fn advance(&mut self) {
        if let Some(every) = self.control_every {
            if self.step % every == 0 {
                evaluate_law(&self.bodies, &self.options, &mut self.held);
            }
        }
        let dt = self.scenario.sim.dt;
        let n = self.bodies.len();
        const C: [f64; 4] = [0.0, 0.5, 0.5, 1.0];
        #[allow(clippy::needless_range_loop)] // s indexes the stage arrays too
        for s in 0..4 {
            if s > 0 {
                for i in 0..n {
                    let b = &self.bodies[i];
                    self.stage[i] = Body {
                        position: b.position + self.k_pos[s - 1][i] * (dt * C[s]),
                        velocity: b.velocity + self.k_vel[s - 1][i] * (dt * C[s]),
                        radius: b.radius,
                    };
                }
            }
            self.law_at(s);
            if s == 0 {
                self.observe(false);
            }
            for i in 0..n {
                let v = if s == 0 {
                    self.bodies[i].velocity
                } else {
                    self.stage[i].velocity
                };
                let a = self.applied[i];
                self.k_pos[s][i] = v;
                self.k_vel[s][i] = a.acceleration;
                self.k_u2[s][i] = a.rate * a.rate;
                self.k_a2[s][i] = a.acceleration.length_squared();
            }
        }
        for i in 0..n {
            let w =
                |k: &[Vec<DVec3>; 4]| (k[0][i] + (k[1][i] + k[2][i]) * 2.0 + k[3][i]) * (dt / 6.0);
            let ws =
                |k: &[Vec<f64>; 4]| (k[0][i] + 2.0 * (k[1][i] + k[2][i]) + k[3][i]) * (dt / 6.0);
            self.bodies[i].position += w(&self.k_pos);
            self.bodies[i].velocity += w(&self.k_vel);
            self.control_cost[i] += ws(&self.k_u2);
            self.accel_cost[i] += ws(&self.k_a2);
        }
        self.step += 1;
    }

    /// Separation metrics at every step; time series at every sample. Reads
    /// the command of this instant from `self.applied` (stage 0).
    fn observe(&mut self, last: bool) {
        let t = self.time();
        let n = self.bodies.len();
        let tolerance = self.scenario.sim.violation_tolerance;
        let mut k = 0;
        for i in 0..n {
            for j in (i + 1)..n {
                let d = (self.bodies[i].position - self.bodies[j].position).length();
                let m = &mut self.pair_metrics[k];
                if d < m.min_separation {
                    m.min_separation = d;
                    m.t_min_separation = t;
                }
                m.hit |= d < m.hit_radius;
                m.clearance_violation |= d < m.protected_radius - tolerance;
                k += 1;
            }
        }
        let sample = last || self.step % self.sample_every == 0;
        // The command at this instant (the one applied at the first stage).
        let now = &self.applied;
        let mut k = 0;
        for i in 0..n {
            for j in (i + 1)..n {
                let m = &mut self.pair_metrics[k];
                let acts = (now[i].rate > 0.0 && now[i].target == Some(j))
                    || (now[j].rate > 0.0 && now[j].target == Some(i));
                if acts && m.activation_time.is_none() {
                    m.activation_time = Some(t);
                }
                k += 1;
            }
        }
        if !sample {
            return;
        }
        for (i, series) in self.vehicles.iter_mut().enumerate() {
            let b = &self.bodies[i];
            series.push(VehicleSample {
                t,
                position: b.position,
                velocity: b.velocity,
                acceleration: now[i].acceleration,
                rate: now[i].rate,
                target: now[i].target,
                control_cost: self.control_cost[i],
                accel_cost: self.accel_cost[i],
            });
        }
        for (i, j, series) in self.pairs.iter_mut() {
            let (i, j) = (*i, *j);
            let c: Command = command(&self.bodies[i], &self.bodies[j], &self.options[i]);
            let s = c.assessment;
            let rel_accel = now[i].acceleration - now[j].acceleration;
            series.push(PairSample {
                t,
                relative_position: s.relative.position,
                relative_velocity: s.relative.velocity,
                relative_acceleration: rel_accel,
                distance: s.relative.distance,
                speed: s.relative.speed,
                radial_speed: s.relative.radial_speed,
                tangential_speed: s.relative.tangential_speed,
                time_to_collide_s: s.time_to_collide_s,
                encounter_angle: s.encounter_angle,
                encounter_angle_rate: encounter_angle_rate(
                    s.relative.position,
                    s.relative.velocity,
                    rel_accel,
                ),
                miss_angle: s.miss_angle,
                miss_distance: s.miss_distance,
                threat_state: s.threat_state,
                rate: if now[i].target == Some(j) {
                    now[i].rate
                } else {
                    0.0
                },
                threat: s.needs_action(),
                status: s.status,
            });
        }
    }

    /// The recorded run and its metrics.
    pub fn finish(self) -> Run {
        let vehicles = self
            .scenario
            .vehicles
            .iter()
            .enumerate()
            .map(|(i, spec)| {
                let v0 = self.initial_velocity[i];
                let v1 = self.bodies[i].velocity;
                let deflection = if v0.length() > 0.0 && v1.length() > 0.0 {
                    angle_between(v0, v1).to_degrees()
                } else {
                    0.0
                };
                VehicleMetrics {
                    name: spec.name.clone(),
                    deflection_deg: deflection,
                    ke_change: 0.5 * (v1.length_squared() - v0.length_squared()),
                    control_cost: self.control_cost[i],
                    accel_cost: self.accel_cost[i],
                    final_speed: v1.length(),
                }
            })
            .collect();
        Run {
            steps: self.step,
            vehicle_series: self.vehicles,
            pair_series: self.pairs,
            vehicles,
            pairs: self.pair_metrics,
            scenario: self.scenario,
        }
    }
}
