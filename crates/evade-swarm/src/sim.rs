//! The swarm simulator: parallel, deterministic stepping and the metrics.

use crate::cts::{preferred_velocity, step_agent, CtsParams, Mode};
use crate::grid::Grid;
use crate::orca::{agent, orca_velocity, OrcaParams};
use crate::scene::Scene;
use evade_core::{Body, DVec3};
use rayon::prelude::*;
use std::borrow::Cow;
use std::time::Instant;

/// Which avoidance method drives the agents.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Method {
    /// The kinematic collision-threat law with avoid-and-recover.
    Cts(CtsParams),
    /// ORCA through `dodgy_3d`.
    Orca(OrcaParams),
}

impl Method {
    /// Name as printed: `cts` or `orca`.
    pub fn name(&self) -> &'static str {
        match self {
            Method::Cts(_) => "cts",
            Method::Orca(_) => "orca",
        }
    }

    fn range(&self) -> f64 {
        match self {
            Method::Cts(p) => p.sensing_range.max(p.zone),
            Method::Orca(p) => p.neighbour_distance,
        }
    }
}

/// Options of a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunOptions {
    /// Stop after this many steps even if not every agent has arrived.
    pub max_steps: u64,
    /// Record the positions every this many steps (0: never). The first and
    /// the last state are always recorded when it is non-zero.
    pub record_every: u64,
}

impl Default for RunOptions {
    fn default() -> Self {
        Self {
            max_steps: 20_000,
            record_every: 0,
        }
    }
}

/// Positions of every agent at recorded instants, for figures.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Trajectories {
    /// Time of each frame, s.
    pub times: Vec<f64>,
    /// `frames[k][i]`: position of agent i at `times[k]`, units.
    pub frames: Vec<Vec<[f64; 3]>>,
}

/// The outcome of a run: the summary metrics and the series behind them.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SwarmResult {
    /// Scene name.
    pub scene: String,
    /// Number of agents.
    pub agents: usize,
    /// `cts` or `orca`.
    pub method: String,
    /// Steps taken.
    pub steps: u64,
    /// Time at which every agent was within the arrival distance of its
    /// goal, s; `None` when the run stopped first.
    pub completion_time: Option<f64>,
    /// Pairs closer than the sum of their radii, summed over every state
    /// (initial and after each step).
    pub overlap_pair_steps: u64,
    /// The part of `overlap_pair_steps` due to pairs that overlap in the
    /// scene's initial state, counted for as long as they have overlapped
    /// continuously since t = 0 (the Sphere construction puts 3 such pairs
    /// on the first and last agent of some rings). The rest are overlaps the
    /// method let happen.
    pub inherited_overlap_pair_steps: u64,
    /// Pairs overlapping in the initial state.
    pub initial_overlaps: usize,
    /// Smallest centre-to-centre distance of any pair over the run, units
    /// (pairs beyond the index range are not examined; +∞ if none was
    /// ever within it).
    pub min_separation: f64,
    /// Mean over agents of path length over straight-line start–goal
    /// distance.
    pub mean_path_ratio: f64,
    /// Mean wall time of one step (neighbour index, law, integration and
    /// the per-state metrics), µs.
    pub step_time_us: f64,
    /// Smallest pair distance at every state, units (index k: after k steps).
    pub min_separation_series: Vec<f64>,
    /// Overlapping pairs at every state.
    pub overlap_series: Vec<u32>,
    /// Agents in collision avoidance at every step (CTS; 0 for ORCA).
    pub avoiding_series: Vec<u32>,
    /// Goals of the agents, units.
    pub goals: Vec<[f64; 3]>,
    /// Radii of the agents, units.
    pub radii: Vec<f64>,
    /// Recorded positions (see [`RunOptions::record_every`]).
    pub trajectories: Trajectories,
}

/// The JSON summary printed by `evade swarm --json`: exactly these keys.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Summary {
    /// Number of agents.
    pub agents: usize,
    /// `cts` or `orca`.
    pub method: String,
    /// Steps taken.
    pub steps: u64,
    /// Completion time, s (null when not completed).
    pub completion_time: Option<f64>,
    /// Overlapping pair-steps.
    pub overlap_pair_steps: u64,
    /// Smallest pair distance, units (null when no pair was ever in range).
    pub min_separation: Option<f64>,
    /// Mean path ratio.
    pub mean_path_ratio: f64,
    /// Mean wall time per step, µs.
    pub step_time_us: f64,
}

impl SwarmResult {
    /// The summary metrics.
    pub fn summary(&self) -> Summary {
        Summary {
            agents: self.agents,
            method: self.method.clone(),
            steps: self.steps,
            completion_time: self.completion_time,
            overlap_pair_steps: self.overlap_pair_steps,
            min_separation: self
                .min_separation
                .is_finite()
                .then_some(self.min_separation),
            mean_path_ratio: self.mean_path_ratio,
            step_time_us: self.step_time_us,
        }
    }
}

/// Per-agent metrics of one state.
#[derive(Clone, Copy)]
struct Observed {
    overlaps: u32,
    nearest: f64,
    arrived: bool,
}

impl Observed {
    fn new(p: DVec3, a: &crate::scene::AgentSpec, arrival_radii: f64) -> Self {
        Self {
            overlaps: 0,
            nearest: f64::INFINITY,
            arrived: (p - a.goal).length() <= arrival_radii * a.radius,
        }
    }

    /// Agent j at distance `d` from agent i; `hit` the sum of radii; pairs
    /// beyond `range` are not counted (so the result does not depend on
    /// which cells the grid happened to visit).
    #[inline]
    fn see(&mut self, i: usize, j: usize, d: f64, hit: f64, range: f64) {
        if d < range {
            self.nearest = self.nearest.min(d);
            if j > i && d < hit {
                self.overlaps += 1;
            }
        }
    }
}

/// A running swarm.
pub struct Swarm {
    scene: Scene,
    method: Method,
    positions: Vec<DVec3>,
    velocities: Vec<DVec3>,
    modes: Vec<Mode>,
    path: Vec<f64>,
    grid: Grid,
    step: u64,
    done: bool,
    overlap_pair_steps: u64,
    inherited: Vec<(usize, usize)>,
    initial_overlaps: usize,
    inherited_overlap_pair_steps: u64,
    min_separation: f64,
    min_series: Vec<f64>,
    overlap_series: Vec<u32>,
    avoiding_series: Vec<u32>,
    elapsed_s: f64,
}

impl Swarm {
    /// A swarm at rest at the scene's starts.
    pub fn new(scene: &Scene, method: Method) -> Self {
        let n = scene.agents.len();
        let mut s = Self {
            scene: scene.clone(),
            method,
            positions: scene.agents.iter().map(|a| a.start).collect(),
            velocities: vec![DVec3::ZERO; n],
            modes: vec![Mode::Tracking; n],
            path: vec![0.0; n],
            grid: Grid::new(),
            step: 0,
            done: false,
            overlap_pair_steps: 0,
            inherited: Vec::new(),
            initial_overlaps: 0,
            inherited_overlap_pair_steps: 0,
            min_separation: f64::INFINITY,
            min_series: Vec::new(),
            overlap_series: Vec::new(),
            avoiding_series: Vec::new(),
            elapsed_s: 0.0,
        };
        s.rebuild();
        for i in 0..n {
            let p = s.positions[i];
            let ri = s.scene.agents[i].radius;
            s.grid.for_each_near(p, |j| {
                if j > i && (s.positions[j] - p).length() < ri + s.scene.agents[j].radius {
                    s.inherited.push((i, j));
                }
            });
        }
        s.inherited.sort_unstable();
        s.initial_overlaps = s.inherited.len();
        s
    }

    /// Current positions.
    pub fn positions(&self) -> &[DVec3] {
        &self.positions
    }

    /// Current velocities.
    pub fn velocities(&self) -> &[DVec3] {
        &self.velocities
    }

    /// Current modes (all `Tracking` under ORCA).
    pub fn modes(&self) -> &[Mode] {
        &self.modes
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.step
    }

    /// True once every agent was within the arrival distance of its goal.
    pub fn is_done(&self) -> bool {
        self.done
    }

    /// Metrics of the current state from the grid built over it.
    fn observe_one(&self, i: usize) -> Observed {
        let p = self.positions[i];
        let a = &self.scene.agents[i];
        let mut obs = Observed::new(p, a, self.scene.arrival_radii);
        let range = self.grid.cell_size();
        self.grid.for_each_near(p, |j| {
            if j != i {
                let d = (self.positions[j] - p).length();
                obs.see(i, j, d, a.radius + self.scene.agents[j].radius, range);
            }
        });
        obs
    }

    /// Records the metrics of the current state (grid already built over it).
    fn record(&mut self, observed: &[Observed]) {
        let mut overlaps = 0u32;
        let mut nearest = f64::INFINITY;
        let mut arrived = true;
        for o in observed {
            overlaps += o.overlaps;
            nearest = nearest.min(o.nearest);
            arrived &= o.arrived;
        }
        self.overlap_pair_steps += overlaps as u64;
        let (pos, agents) = (&self.positions, &self.scene.agents);
        self.inherited
            .retain(|&(i, j)| (pos[i] - pos[j]).length() < agents[i].radius + agents[j].radius);
        self.inherited_overlap_pair_steps += self.inherited.len() as u64;
        self.min_separation = self.min_separation.min(nearest);
        self.min_series.push(nearest);
        self.overlap_series.push(overlaps);
        self.done = arrived;
    }

    fn rebuild(&mut self) {
        let range = self.method.range().max(
            2.0 * self
                .scene
                .agents
                .iter()
                .map(|a| a.radius)
                .fold(0.0, f64::max),
        );
        self.grid.rebuild(&self.positions, range);
    }

    /// One step: index the current state, record its metrics, compute every
    /// new velocity from it in parallel, then integrate p += v·dt. When the
    /// state is complete (every agent arrived) nothing is integrated and
    /// [`Swarm::is_done`] becomes true.
    pub fn advance(&mut self) {
        let t0 = Instant::now();
        self.rebuild();
        let n = self.positions.len();
        let dt = self.scene.dt;
        let range = self.method.range();
        let cell = self.grid.cell_size();
        let this = &*self;
        let out: Vec<(DVec3, Mode, Observed)> = match self.method {
            Method::Cts(params) => (0..n)
                .into_par_iter()
                .map_init(Vec::new, |near: &mut Vec<Body>, i| {
                    let p = this.positions[i];
                    let a = &this.scene.agents[i];
                    let mut obs = Observed::new(p, a, this.scene.arrival_radii);
                    near.clear();
                    this.grid.for_each_near(p, |j| {
                        if j == i {
                            return;
                        }
                        let q = this.positions[j];
                        let d = (q - p).length();
                        let rj = this.scene.agents[j].radius;
                        obs.see(i, j, d, a.radius + rj, cell);
                        if d < range {
                            near.push(Body::new(q, this.velocities[j], rj));
                        }
                    });
                    let own = Body::new(p, this.velocities[i], a.radius);
                    let (v, m) = step_agent(
                        &own,
                        a.goal,
                        a.preferred_speed,
                        a.max_speed,
                        this.modes[i],
                        near.iter(),
                        &params,
                        dt,
                    );
                    (v, m, obs)
                })
                .collect(),
            Method::Orca(params) => {
                let agents: Vec<dodgy_3d::Agent> = (0..n)
                    .into_par_iter()
                    .map(|i| {
                        agent(
                            this.positions[i],
                            this.velocities[i],
                            this.scene.agents[i].radius,
                        )
                    })
                    .collect();
                let agents = &agents;
                (0..n)
                    .into_par_iter()
                    .map_init(Vec::new, |near: &mut Vec<(f64, usize)>, i| {
                        let p = this.positions[i];
                        let a = &this.scene.agents[i];
                        let mut obs = Observed::new(p, a, this.scene.arrival_radii);
                        near.clear();
                        this.grid.for_each_near(p, |j| {
                            if j == i {
                                return;
                            }
                            let d2 = (this.positions[j] - p).length_squared();
                            let rj = this.scene.agents[j].radius;
                            obs.see(i, j, d2.sqrt(), a.radius + rj, cell);
                            if d2 < range * range {
                                near.push((d2, j));
                            }
                        });
                        near.sort_unstable_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
                        near.truncate(params.max_neighbours);
                        let neighbours: Vec<Cow<'_, dodgy_3d::Agent>> = near
                            .iter()
                            .map(|&(_, j)| Cow::Borrowed(&agents[j]))
                            .collect();
                        let pref = preferred_velocity(p, a.goal, a.preferred_speed);
                        let v =
                            orca_velocity(&agents[i], &neighbours, pref, a.max_speed, dt, &params);
                        (v, Mode::Tracking, obs)
                    })
                    .collect()
            }
        };
        let observed: Vec<Observed> = out.iter().map(|o| o.2).collect();
        self.record(&observed);
        if self.done {
            // This state is complete: it is the last one, nothing to integrate.
            return;
        }
        let mut avoiding = 0;
        for (i, (v, m, _)) in out.into_iter().enumerate() {
            let dp = v * dt;
            self.positions[i] += dp;
            self.path[i] += dp.length();
            self.velocities[i] = v;
            self.modes[i] = m;
            avoiding += m.is_avoiding() as u32;
        }
        self.avoiding_series.push(avoiding);
        self.step += 1;
        self.elapsed_s += t0.elapsed().as_secs_f64();
    }

    /// Records the metrics of the current state without stepping (the
    /// final state of a run).
    fn observe_final(&mut self) {
        self.rebuild();
        let this = &*self;
        let observed: Vec<Observed> = (0..this.positions.len())
            .into_par_iter()
            .map(|i| this.observe_one(i))
            .collect();
        self.record(&observed);
    }

    /// Runs until every agent has arrived or `options.max_steps`.
    pub fn run(mut self, options: &RunOptions) -> SwarmResult {
        let mut traj = Trajectories::default();
        let snap = |s: &Self, traj: &mut Trajectories| {
            traj.times.push(s.step as f64 * s.scene.dt);
            traj.frames
                .push(s.positions.iter().map(|p| p.to_array()).collect());
        };
        if options.record_every > 0 {
            snap(&self, &mut traj);
        }
        loop {
            if self.step >= options.max_steps {
                self.observe_final();
                break;
            }
            self.advance();
            if self.done {
                break;
            }
            if options.record_every > 0 && self.step % options.record_every == 0 {
                snap(&self, &mut traj);
            }
        }
        self.finish(traj)
    }

    fn finish(self, mut traj: Trajectories) -> SwarmResult {
        let steps = self.step;
        if !traj.frames.is_empty() && traj.times.last() != Some(&(steps as f64 * self.scene.dt)) {
            traj.times.push(steps as f64 * self.scene.dt);
            traj.frames
                .push(self.positions.iter().map(|p| p.to_array()).collect());
        }
        let mut ratio_sum = 0.0;
        let mut counted = 0usize;
        for (i, a) in self.scene.agents.iter().enumerate() {
            let straight = (a.goal - a.start).length();
            if straight > 0.0 {
                ratio_sum += self.path[i] / straight;
                counted += 1;
            }
        }
        SwarmResult {
            scene: self.scene.name.clone(),
            agents: self.scene.agents.len(),
            method: self.method.name().into(),
            steps,
            completion_time: self.done.then_some(steps as f64 * self.scene.dt),
            overlap_pair_steps: self.overlap_pair_steps,
            inherited_overlap_pair_steps: self.inherited_overlap_pair_steps,
            initial_overlaps: self.initial_overlaps,
            min_separation: self.min_separation,
            mean_path_ratio: if counted > 0 {
                ratio_sum / counted as f64
            } else {
                1.0
            },
            step_time_us: if steps > 0 {
                self.elapsed_s / steps as f64 * 1e6
            } else {
                0.0
            },
            min_separation_series: self.min_series,
            overlap_series: self.overlap_series,
            avoiding_series: self.avoiding_series,
            goals: self
                .scene
                .agents
                .iter()
                .map(|a| a.goal.to_array())
                .collect(),
            radii: self.scene.agents.iter().map(|a| a.radius).collect(),
            trajectories: traj,
        }
    }
}

/// Runs `scene` under `method` to completion or `options.max_steps`.
pub fn run(scene: &Scene, method: Method, options: &RunOptions) -> SwarmResult {
    Swarm::new(scene, method).run(options)
}
