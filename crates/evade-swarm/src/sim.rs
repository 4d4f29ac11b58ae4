//! The swarm simulator: parallel, deterministic stepping and the metrics.

use crate::orca::OrcaParams;
use crate::scene::Scene;
use evade_core::DVec3;
use evade_sim::guidance::{Guidance, Route, WhenIdle};
use evade_sim::methods::{
    CrowdLaw, CrowdParams as CtsParams, Mode, Orca, PotentialField, VelocityObstacle,
};
use evade_sim::{Engine, EngineConfig, Integrator, VehicleLimits, VehicleSetup};
use rayon::prelude::*;
use std::time::Instant;

/// Which avoidance method drives the agents.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Method {
    /// The kinematic collision-threat law with avoid-and-recover.
    Cts(CtsParams),
    /// ORCA through `dodgy_3d`.
    Orca(OrcaParams),
    /// The velocity obstacle of the intruder entered first, within the
    /// sensing range (`evade_sim::methods::VelocityObstacle`).
    Vo(CrowdBaseline),
    /// The potential field summed over the intruders within the sensing
    /// range (`evade_sim::methods::PotentialField`).
    PotentialField(CrowdBaseline),
}

/// Parameters of the velocity obstacle and the potential field in crowds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CrowdBaseline {
    /// Sensing range, units.
    pub sensing_range: f64,
    /// Clearance added to the two radii, units.
    pub clearance: f64,
    /// VO: conflicts within this time are avoided, s.
    pub time_horizon: f64,
    /// Potential field: influence radius, units.
    pub influence_radius: f64,
    /// Potential field: repulsion gain, units⁴/s².
    pub repulsion_gain: f64,
    /// Largest acceleration, units/s² (as the law's).
    pub max_accel: f64,
    /// Time constant of velocity tracking, s (as the law's).
    pub tracking_time: f64,
}

impl Default for CrowdBaseline {
    /// The law's crowd settings (sensing range 10, clearance 0.5, 8 units/s²,
    /// 0.25 s), a 2 s horizon like its urgency gate, and the potential field
    /// of the campaign scaled to the Sphere's R = 3.5 (influence 4R).
    fn default() -> Self {
        let r: f64 = 3.5;
        Self {
            sensing_range: 10.0,
            clearance: 0.5,
            time_horizon: 2.0,
            influence_radius: (4.0 * r).min(10.0),
            repulsion_gain: 5.0e5 * (r / 25.0).powi(3),
            max_accel: 8.0,
            tracking_time: 0.25,
        }
    }
}

impl Method {
    /// Name as printed: `cts`, `orca`, `vo` or `potential-field`.
    pub fn name(&self) -> &'static str {
        match self {
            Method::Cts(_) => "cts",
            Method::Orca(_) => "orca",
            Method::Vo(_) => "vo",
            Method::PotentialField(_) => "potential-field",
        }
    }

    fn range(&self) -> f64 {
        match self {
            Method::Cts(p) => p.sensing_range.max(p.zone),
            Method::Orca(p) => p.neighbour_distance,
            Method::Vo(p) | Method::PotentialField(p) => p.sensing_range,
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
    /// Deepest overlap the method let happen, as a fraction of the radii
    /// sum: max over states and pairs of (r_i + r_j − d)/(r_i + r_j), not
    /// counting the inherited pairs (see `inherited_overlap_pair_steps`);
    /// 0 when there was none. A graze is ~0.001, a real intrusion > 0.1.
    pub deepest_overlap: f64,
    /// Overlap pair-steps (not inherited) deeper than 1 % of the radii
    /// sum: d < 0.99·(r_i + r_j).
    pub overlap_pair_steps_deeper_1pct: u64,
    /// Overlap pair-steps (not inherited) deeper than 10 % of the radii
    /// sum: d < 0.9·(r_i + r_j).
    pub overlap_pair_steps_deeper_10pct: u64,
    /// Smallest centre-to-centre distance of any pair over the run, units
    /// (pairs beyond the perception range are not examined; +∞ if none was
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
    /// Pairs overlapping in the scene's initial state (the Sphere: 3).
    pub initial_overlaps: usize,
    /// The part of `overlap_pair_steps` due to the initially overlapping
    /// pairs while they have overlapped continuously since t = 0.
    pub inherited_overlap_pair_steps: u64,
    /// Deepest overlap the method let happen, fraction of the radii sum
    /// (r_i + r_j − d)/(r_i + r_j) (not metres), inherited pairs excluded;
    /// 0 without any.
    pub deepest_overlap: f64,
    /// Overlap pair-steps (not inherited) deeper than 1 % of the radii sum.
    pub overlap_pair_steps_deeper_1pct: u64,
    /// Overlap pair-steps (not inherited) deeper than 10 % of the radii sum.
    pub overlap_pair_steps_deeper_10pct: u64,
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
            initial_overlaps: self.initial_overlaps,
            inherited_overlap_pair_steps: self.inherited_overlap_pair_steps,
            deepest_overlap: self.deepest_overlap,
            overlap_pair_steps_deeper_1pct: self.overlap_pair_steps_deeper_1pct,
            overlap_pair_steps_deeper_10pct: self.overlap_pair_steps_deeper_10pct,
            min_separation: self
                .min_separation
                .is_finite()
                .then_some(self.min_separation),
            mean_path_ratio: self.mean_path_ratio,
            step_time_us: self.step_time_us,
        }
    }
}

/// Metrics of one state, summed over agents (integer sums, minima and
/// maxima: the same whatever the order of the reduction).
#[derive(Clone, Copy)]
struct Observed {
    overlaps: u32,
    nearest: f64,
    arrived: bool,
    deepest: f64,
    deeper_1pct: u32,
    deeper_10pct: u32,
}

impl Observed {
    const EMPTY: Observed = Observed {
        overlaps: 0,
        nearest: f64::INFINITY,
        arrived: true,
        deepest: 0.0,
        deeper_1pct: 0,
        deeper_10pct: 0,
    };

    fn merge(self, o: Observed) -> Observed {
        Observed {
            overlaps: self.overlaps + o.overlaps,
            nearest: self.nearest.min(o.nearest),
            arrived: self.arrived & o.arrived,
            deepest: self.deepest.max(o.deepest),
            deeper_1pct: self.deeper_1pct + o.deeper_1pct,
            deeper_10pct: self.deeper_10pct + o.deeper_10pct,
        }
    }

    /// A pair at distance `d` whose radii sum to `hit`; `inherited` when it
    /// has overlapped since t = 0.
    #[inline]
    fn pair(&mut self, d: f64, hit: f64, inherited: impl FnOnce() -> bool) {
        self.nearest = self.nearest.min(d);
        if d < hit {
            self.overlaps += 1;
            if !inherited() {
                let depth = (hit - d) / hit;
                self.deepest = self.deepest.max(depth);
                self.deeper_1pct += (d < 0.99 * hit) as u32;
                self.deeper_10pct += (d < 0.9 * hit) as u32;
            }
        }
    }
}

/// The inverse of the permutation `order`.
fn invert(order: &[usize]) -> Vec<usize> {
    let mut rank = vec![0; order.len()];
    for (e, &k) in order.iter().enumerate() {
        rank[k] = e;
    }
    rank
}

/// Steps between two re-orderings of the agents by position (a matter of
/// speed: every output is the same for any schedule). Each re-ordering
/// builds a new engine; measured on the Sphere (instructions, callgrind,
/// one thread) 16, 32, 64, 128 and 256 steps gave 5.720e9, 5.556e9,
/// 5.491e9, 5.444e9 and 5.428e9 over its run, and random 100,000 on two
/// threads 36–41 ms a step at 16, 28–33 ms from 64 on.
pub const REORDER_EVERY: u64 = 64;

/// The Morton (Z-order) code of `p` in the box `lo..lo + extent`: 21 bits
/// per axis, interleaved.
fn morton(p: DVec3, lo: DVec3, scale: DVec3) -> u64 {
    fn spread(v: u64) -> u64 {
        // 21 bits to every third of 63.
        let mut x = v & 0x1f_ffff;
        x = (x | x << 32) & 0x001f_0000_0000_ffff;
        x = (x | x << 16) & 0x001f_0000_ff00_00ff;
        x = (x | x << 8) & 0x100f_00f0_0f00_f00f;
        x = (x | x << 4) & 0x10c3_0c30_c30c_30c3;
        x = (x | x << 2) & 0x1249_2492_4924_9249;
        x
    }
    let q = (p - lo) * scale;
    let c = |x: f64| x.clamp(0.0, 2_097_151.0) as u64; // `as` takes NaN to 0
    spread(c(q.x)) | spread(c(q.y)) << 1 | spread(c(q.z)) << 2
}

/// The order of `positions` along the Morton curve, ties by `tie[k]`:
/// `out[k]` is the index of the k-th position.
fn morton_order(positions: &[DVec3], tie: &[usize], out: &mut Vec<(u64, usize, usize)>) {
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for p in positions.iter().filter(|p| p.is_finite()) {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    let extent = (hi - lo).max(DVec3::splat(1e-9));
    let scale = DVec3::splat(2_097_151.0) / extent;
    out.clear();
    out.extend(
        positions
            .iter()
            .enumerate()
            .map(|(k, p)| (morton(*p, lo, scale), tie[k], k)),
    );
    out.sort_unstable();
}

/// A running swarm: the scene's agents on the engine
/// ([`evade_sim::Engine`], explicit step, perception through its uniform
/// grid, controllers evaluated on all cores), and the crowd metrics.
///
/// The engine holds the agents in Morton (Z-curve) order of their
/// positions, re-sorted every [`REORDER_EVERY`] steps
/// ([`Swarm::reorder_every`]), so that neighbours in space are neighbours
/// in memory; every output of the swarm is in the scene's order, and each
/// agent perceives the others in the scene's order too
/// ([`Engine::set_perception_order`]), so no output depends on when, or
/// whether, the agents are re-sorted.
pub struct Swarm {
    scene: Scene,
    method: Method,
    config: EngineConfig,
    engine: Engine<evade_sim::Method>,
    /// `order[e]`: the scene index of the engine's vehicle e.
    order: Vec<usize>,
    /// `rank[k]`: the engine index of the scene's agent k.
    rank: Vec<usize>,
    /// Steps taken by the engines before the current one.
    steps_before: u64,
    /// Path length of each agent (scene order).
    path: Vec<f64>,
    /// Positions before the step (engine order), kept between steps.
    before: Vec<DVec3>,
    /// Scratch of the re-ordering.
    sort_scratch: Vec<(u64, usize, usize)>,
    /// Steps between re-orderings (0: never).
    reorder_every: u64,
    done: bool,
    overlap_pair_steps: u64,
    /// Pairs (scene indices, ascending) overlapping continuously since t = 0.
    inherited: Vec<(usize, usize)>,
    initial_overlaps: usize,
    inherited_overlap_pair_steps: u64,
    deepest_overlap: f64,
    deeper_1pct: u64,
    deeper_10pct: u64,
    min_separation: f64,
    min_series: Vec<f64>,
    overlap_series: Vec<u32>,
    avoiding_series: Vec<u32>,
    elapsed_s: f64,
}

/// A new agent's controller for `method` (agents start alike, so it is
/// built once, its per-intruder law checked once, and cloned).
fn controller_of(method: &Method) -> evade_sim::Method {
    match method {
        Method::Cts(p) => evade_sim::Method::CrowdLaw(CrowdLaw::new(*p)),
        Method::Orca(p) => evade_sim::Method::Orca(Orca {
            time_horizon: p.time_horizon,
            neighbour_distance: p.neighbour_distance,
            max_neighbours: p.max_neighbours,
            clearance: 0.0,
            radius_margin: 0.0,
            reciprocal: true,
            time_step: None,
            deadband: 0.0,
        }),
        Method::Vo(p) => evade_sim::Method::VelocityObstacle(VelocityObstacle {
            time_horizon: p.time_horizon,
            clearance: p.clearance,
            radius_margin: 0.0,
        }),
        Method::PotentialField(p) => evade_sim::Method::PotentialField(PotentialField {
            influence_radius: p.influence_radius,
            repulsion_gain: p.repulsion_gain,
            clearance: p.clearance,
        }),
    }
}

/// The acceleration limit and the tracking time constant an agent flying
/// `method` has (ORCA's agents set their velocity at once: RVO2's).
fn limits_of(method: &Method, dt: f64) -> (f64, f64) {
    match method {
        Method::Cts(p) => (p.max_accel, p.tracking_time_constant),
        Method::Orca(_) => (f64::INFINITY, dt),
        Method::Vo(p) | Method::PotentialField(p) => (p.max_accel, p.tracking_time),
    }
}

/// The engine's vehicle for agent `a` flying `method` with `controller`
/// (a new agent's: [`controller_of`]).
fn vehicle(
    a: &crate::scene::AgentSpec,
    method: &Method,
    dt: f64,
    controller: evade_sim::Method,
) -> VehicleSetup<evade_sim::Method> {
    let (max_acceleration, tracking_time) = limits_of(method, dt);
    VehicleSetup {
        guidance: Guidance {
            route: Route::Goal {
                goal: a.goal,
                speed: a.preferred_speed,
            },
            when_idle: WhenIdle::Track,
            manoeuvre: None,
        },
        limits: Some(VehicleLimits {
            max_acceleration,
            max_speed: a.max_speed,
            ..VehicleLimits::UNLIMITED
        }),
        tracking_time,
        // The swarm's metrics read no agent's heading record.
        record_heading: false,
        ..VehicleSetup::new("agent", a.radius, a.start, DVec3::ZERO, controller)
    }
}

impl Swarm {
    /// A swarm at rest at the scene's starts.
    pub fn new(scene: &Scene, method: Method) -> Self {
        let n = scene.agents.len();
        let max_radius = scene.agents.iter().map(|a| a.radius).fold(0.0, f64::max);
        let config = EngineConfig {
            dt: scene.dt,
            integrator: Integrator::Explicit,
            pair_metrics: false,
            perception_range: method.range().max(2.0 * max_radius),
            parallel_from: 1,
            ..EngineConfig::default()
        };
        let starts: Vec<DVec3> = scene.agents.iter().map(|a| a.start).collect();
        let scene_index: Vec<usize> = (0..n).collect();
        let mut sort_scratch = Vec::with_capacity(n);
        morton_order(&starts, &scene_index, &mut sort_scratch);
        let order: Vec<usize> = sort_scratch.iter().map(|&(_, _, k)| k).collect();
        let controller = controller_of(&method);
        let vehicles = order
            .iter()
            .map(|&k| vehicle(&scene.agents[k], &method, scene.dt, controller.clone()))
            .collect();
        let mut s = Self {
            scene: scene.clone(),
            method,
            config,
            engine: Engine::new(config, vehicles),
            rank: invert(&order),
            order,
            steps_before: 0,
            path: vec![0.0; n],
            before: Vec::with_capacity(n),
            sort_scratch,
            reorder_every: REORDER_EVERY,
            done: false,
            overlap_pair_steps: 0,
            inherited: Vec::new(),
            initial_overlaps: 0,
            inherited_overlap_pair_steps: 0,
            deepest_overlap: 0.0,
            deeper_1pct: 0,
            deeper_10pct: 0,
            min_separation: f64::INFINITY,
            min_series: Vec::new(),
            overlap_series: Vec::new(),
            avoiding_series: Vec::new(),
            elapsed_s: 0.0,
        };
        s.perceive_in_scene_order();
        s.engine.ensure_grid();
        let grid = s.engine.grid();
        let (agents, order) = (&s.scene.agents, &s.order);
        for (e, b) in s.engine.bodies().iter().enumerate() {
            let i = order[e];
            grid.for_each_within(b.position, grid.cell_size(), |f, _, d2| {
                let j = order[f];
                if j > i && d2.sqrt() < agents[i].radius + agents[j].radius {
                    s.inherited.push((i, j));
                }
            });
        }
        s.inherited.sort_unstable();
        s.initial_overlaps = s.inherited.len();
        s
    }

    /// Values per engine vehicle, in the scene's order.
    fn in_scene_order<T: Copy + Default>(&self, f: impl Fn(usize) -> T) -> Vec<T> {
        let mut out = vec![T::default(); self.order.len()];
        for (e, &k) in self.order.iter().enumerate() {
            out[k] = f(e);
        }
        out
    }

    /// Current positions (scene order).
    pub fn positions(&self) -> Vec<DVec3> {
        let bodies = self.engine.bodies();
        self.in_scene_order(|e| bodies[e].position)
    }

    /// Current velocities (scene order).
    pub fn velocities(&self) -> Vec<DVec3> {
        let bodies = self.engine.bodies();
        self.in_scene_order(|e| bodies[e].velocity)
    }

    /// Current modes (scene order; all `Tracking` under ORCA).
    pub fn modes(&self) -> Vec<Mode> {
        let mut out = vec![Mode::Tracking; self.order.len()];
        for (e, &k) in self.order.iter().enumerate() {
            out[k] = self.engine.controller(e).mode();
        }
        out
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps_before + self.engine.steps()
    }

    /// True once every agent was within the arrival distance of its goal.
    pub fn is_done(&self) -> bool {
        self.done
    }

    /// The engine underneath (its vehicles in the current Morton order:
    /// [`Swarm::scene_index`] maps them to the scene's agents).
    pub fn engine(&self) -> &Engine<evade_sim::Method> {
        &self.engine
    }

    /// The scene index of the engine's vehicle `e`.
    pub fn scene_index(&self, e: usize) -> usize {
        self.order[e]
    }

    /// Re-sorts the engine's vehicles along the Morton curve of their
    /// current positions (a new engine at the current time, with the same
    /// states and controllers); nothing when the order holds.
    fn reorder(&mut self) {
        let bodies = self.engine.bodies();
        self.before.clear();
        self.before.extend(bodies.iter().map(|b| b.position));
        morton_order(&self.before, &self.order, &mut self.sort_scratch);
        if self
            .sort_scratch
            .iter()
            .enumerate()
            .all(|(k, &(_, _, e))| k == e)
        {
            return;
        }
        let vehicles = self
            .sort_scratch
            .iter()
            .map(|&(_, _, e)| {
                let a = &self.scene.agents[self.order[e]];
                VehicleSetup {
                    position: bodies[e].position,
                    velocity: bodies[e].velocity,
                    ..vehicle(
                        a,
                        &self.method,
                        self.scene.dt,
                        self.engine.controller(e).clone(),
                    )
                }
            })
            .collect();
        let order: Vec<usize> = self
            .sort_scratch
            .iter()
            .map(|&(_, _, e)| self.order[e])
            .collect();
        let config = EngineConfig {
            t0: self.engine.time(),
            ..self.config
        };
        self.steps_before += self.engine.steps();
        self.engine = Engine::new(config, vehicles);
        self.rank = invert(&order);
        self.order = order;
        self.perceive_in_scene_order();
    }

    /// The engine's vehicles perceive each other in the scene's order.
    fn perceive_in_scene_order(&mut self) {
        // `rank` is a permutation of the engine's indices by construction.
        let set = self.engine.set_perception_order(&self.rank);
        debug_assert!(set.is_ok());
    }

    /// Re-sort the agents by position every `steps` steps (0: never;
    /// default [`REORDER_EVERY`]). A matter of speed only: the outputs are
    /// the same for any schedule.
    pub fn reorder_every(mut self, steps: u64) -> Self {
        self.reorder_every = steps;
        self
    }

    /// Metrics of the current state (grid built over it): every pair within
    /// the perception range once (cell by cell, the forward half of each
    /// cell's neighbourhood), in parallel. Used where no step follows (the
    /// last state); a step's own perception gives them otherwise
    /// ([`Swarm::observe_stepped`]).
    fn observe(&mut self) {
        let pairs = self.pairs_by_grid();
        let arrived = self.arrived();
        self.before.clear();
        self.before
            .extend(self.engine.bodies().iter().map(|b| b.position));
        self.record(&Observed { arrived, ..pairs });
    }

    /// The pairs' metrics of the current state by a pass over the grid.
    fn pairs_by_grid(&mut self) -> Observed {
        self.engine.ensure_grid();
        let grid = self.engine.grid();
        let range = self.config.perception_range;
        let (agents, order, inherited) = (&self.scene.agents, &self.order, &self.inherited);
        let cell = |mut obs: Observed, c: usize| {
            grid.for_each_pair_from(c, range, |f, g, d2| {
                let (i, j) = (order[f], order[g]);
                let pair = (i.min(j), i.max(j));
                obs.pair(d2.sqrt(), agents[i].radius + agents[j].radius, || {
                    inherited.binary_search(&pair).is_ok()
                });
            });
            obs
        };
        // Counts and maxima: the same in any order. On one thread the pool
        // would only add a hand-over per region.
        if rayon::current_num_threads() > 1 {
            (0..grid.cell_count())
                .into_par_iter()
                .fold(|| Observed::EMPTY, cell)
                .reduce(|| Observed::EMPTY, Observed::merge)
        } else {
            (0..grid.cell_count()).fold(Observed::EMPTY, cell)
        }
    }

    /// True when every agent is within the arrival distance of its goal.
    fn arrived(&self) -> bool {
        let (agents, order) = (&self.scene.agents, &self.order);
        let arrival = self.scene.arrival_radii;
        let at_goal = |(f, b): (usize, &evade_core::Body)| {
            let a = &agents[order[f]];
            (b.position - a.goal).length() <= arrival * a.radius
        };
        let bodies = self.engine.bodies();
        if rayon::current_num_threads() > 1 {
            bodies.par_iter().enumerate().all(at_goal)
        } else {
            bodies.iter().enumerate().all(at_goal)
        }
    }

    /// Metrics of the state the last step started from (its positions in
    /// `before`), from what the step's perception found
    /// ([`Engine::crowding`]): the same as [`Swarm::observe`]'s pass over
    /// every pair, without a second neighbour query.
    fn observe_stepped(&mut self) {
        let crowding = self.engine.crowding();
        let (agents, order, inherited) = (&self.scene.agents, &self.order, &self.inherited);
        let mut o = Observed {
            arrived: false,
            nearest: crowding.nearest,
            ..Observed::EMPTY
        };
        for &(f, g, d) in &crowding.overlaps {
            let (i, j) = (order[f], order[g]);
            let pair = (i.min(j), i.max(j));
            o.pair(d, agents[i].radius + agents[j].radius, || {
                inherited.binary_search(&pair).is_ok()
            });
        }
        self.record(&o);
    }

    /// Records the metrics of one state (its positions in `before`, engine
    /// order).
    fn record(&mut self, o: &Observed) {
        self.overlap_pair_steps += o.overlaps as u64;
        self.deepest_overlap = self.deepest_overlap.max(o.deepest);
        self.deeper_1pct += o.deeper_1pct as u64;
        self.deeper_10pct += o.deeper_10pct as u64;
        if !self.inherited.is_empty() {
            let at_state = &self.before;
            let (agents, at) = (&self.scene.agents, &self.rank);
            self.inherited.retain(|&(i, j)| {
                (at_state[at[i]] - at_state[at[j]]).length() < agents[i].radius + agents[j].radius
            });
        }
        self.inherited_overlap_pair_steps += self.inherited.len() as u64;
        self.min_separation = self.min_separation.min(o.nearest);
        self.min_series.push(o.nearest);
        self.overlap_series.push(o.overlaps);
        self.done = o.arrived;
    }

    /// One step: index the current state, record its metrics, compute every
    /// new velocity from it in parallel, then integrate p += v·dt. When the
    /// state is complete (every agent arrived) nothing is integrated and
    /// [`Swarm::is_done`] becomes true. Every [`Swarm::reorder_every`]
    /// steps the agents are first re-sorted by position.
    pub fn advance(&mut self) {
        let t0 = Instant::now();
        let steps = self.steps();
        if steps > 0 && self.reorder_every > 0 && steps % self.reorder_every == 0 {
            self.reorder();
        }
        if self.arrived() {
            self.observe();
            return;
        }
        self.before.clear();
        self.before
            .extend(self.engine.bodies().iter().map(|b| b.position));
        self.engine.advance(1, &mut ());
        self.observe_stepped();
        let mut avoiding = 0;
        for (e, b) in self.engine.bodies().iter().enumerate() {
            self.path[self.order[e]] += (b.position - self.before[e]).length();
            avoiding += self.engine.controller(e).mode().is_avoiding() as u32;
        }
        self.avoiding_series.push(avoiding);
        self.elapsed_s += t0.elapsed().as_secs_f64();
    }

    /// Records the metrics of the current state without stepping (the
    /// final state of a run).
    fn observe_final(&mut self) {
        self.observe();
    }

    /// Runs until every agent has arrived or `options.max_steps`.
    pub fn run(mut self, options: &RunOptions) -> SwarmResult {
        let mut traj = Trajectories::default();
        let snap = |s: &Self, traj: &mut Trajectories| {
            traj.times.push(s.steps() as f64 * s.scene.dt);
            traj.frames
                .push(s.positions().iter().map(|p| p.to_array()).collect());
        };
        if options.record_every > 0 {
            snap(&self, &mut traj);
        }
        loop {
            if self.steps() >= options.max_steps {
                self.observe_final();
                break;
            }
            self.advance();
            if self.done {
                break;
            }
            if options.record_every > 0 && self.steps() % options.record_every == 0 {
                snap(&self, &mut traj);
            }
        }
        self.finish(traj)
    }

    fn finish(self, mut traj: Trajectories) -> SwarmResult {
        let steps = self.steps();
        if !traj.frames.is_empty() && traj.times.last() != Some(&(steps as f64 * self.scene.dt)) {
            traj.times.push(steps as f64 * self.scene.dt);
            traj.frames
                .push(self.positions().iter().map(|p| p.to_array()).collect());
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
            deepest_overlap: self.deepest_overlap,
            overlap_pair_steps_deeper_1pct: self.deeper_1pct,
            overlap_pair_steps_deeper_10pct: self.deeper_10pct,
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Depth by hand: radii sum 3. d = 2.985 is 0.5 % deep, d = 2.85 5 %,
    /// d = 2.5 16.7 %; an inherited pair counts as an overlap, not a depth.
    #[test]
    fn overlap_depth_by_hand() {
        let mut o = Observed::EMPTY;
        o.pair(3.5, 3.0, || false);
        assert_eq!((o.overlaps, o.nearest), (0, 3.5));
        o.pair(2.985, 3.0, || false);
        assert_eq!((o.overlaps, o.deeper_1pct, o.deeper_10pct), (1, 0, 0));
        assert!((o.deepest - 0.005).abs() < 1e-12);
        o.pair(2.85, 3.0, || false);
        assert_eq!((o.overlaps, o.deeper_1pct, o.deeper_10pct), (2, 1, 0));
        o.pair(2.5, 3.0, || false);
        assert_eq!((o.overlaps, o.deeper_1pct, o.deeper_10pct), (3, 2, 1));
        assert!((o.deepest - 0.5 / 3.0).abs() < 1e-12);
        o.pair(0.3, 3.0, || true);
        assert_eq!((o.overlaps, o.deeper_1pct, o.deeper_10pct), (4, 2, 1));
        assert!((o.deepest - 0.5 / 3.0).abs() < 1e-12);
        assert_eq!(o.nearest, 0.3);
        let m = o.merge(Observed::EMPTY);
        assert_eq!((m.overlaps, m.deeper_1pct, m.nearest), (4, 2, 0.3));
    }

    /// The eight corners of a cube in Z order: x first, then y, then z.
    #[test]
    fn morton_order_of_a_cube() {
        let corners: Vec<DVec3> = [
            (1.0, 1.0, 1.0),
            (0.0, 0.0, 0.0),
            (0.0, 1.0, 0.0),
            (1.0, 0.0, 0.0),
            (0.0, 0.0, 1.0),
            (1.0, 1.0, 0.0),
            (1.0, 0.0, 1.0),
            (0.0, 1.0, 1.0),
        ]
        .iter()
        .map(|&(x, y, z)| DVec3::new(x, y, z))
        .collect();
        let tie: Vec<usize> = (0..8).collect();
        let mut out = Vec::new();
        morton_order(&corners, &tie, &mut out);
        let order: Vec<usize> = out.iter().map(|&(_, _, k)| k).collect();
        assert_eq!(order, vec![1, 3, 2, 5, 4, 6, 7, 0]);
        assert_eq!(invert(&order)[1], 0);
        assert_eq!(
            morton(DVec3::new(f64::NAN, 0.0, 0.0), DVec3::ZERO, DVec3::ONE),
            0
        );
    }

    /// The metrics a step takes from its own perception
    /// ([`Engine::crowding`]) are those of the pass over every pair of the
    /// state it started from, bit for bit, at every state: the nearest
    /// distance, the overlaps, their depths and the inherited pairs (the
    /// Sphere starts with three), for the law and for ORCA (whose crowd
    /// grazes).
    #[test]
    fn a_steps_own_perception_gives_the_metrics_of_the_pass_over_every_pair() {
        let cases = [
            (
                crate::scene::sphere(),
                Method::Cts(CtsParams::default()),
                40,
            ),
            (
                crate::scene::sphere_n(250, 12.0),
                Method::Orca(OrcaParams::default()),
                300,
            ),
        ];
        for (scene, method, steps) in cases {
            let mut s = Swarm::new(&scene, method);
            let (mut overlaps, mut deep) = (0u64, 0u64);
            for _ in 0..steps {
                let expect = s.pairs_by_grid();
                let (d1, d10) = (s.deeper_1pct, s.deeper_10pct);
                let deepest = s.deepest_overlap.max(expect.deepest);
                s.advance();
                assert!(!s.is_done());
                let k = s.min_series.len() - 1;
                assert_eq!(
                    s.min_series[k].to_bits(),
                    expect.nearest.to_bits(),
                    "state {k}"
                );
                assert_eq!(s.overlap_series[k], expect.overlaps, "state {k}");
                assert_eq!(s.deeper_1pct - d1, expect.deeper_1pct as u64, "state {k}");
                assert_eq!(
                    s.deeper_10pct - d10,
                    expect.deeper_10pct as u64,
                    "state {k}"
                );
                assert_eq!(s.deepest_overlap.to_bits(), deepest.to_bits(), "state {k}");
                overlaps += expect.overlaps as u64;
                deep += expect.deeper_1pct as u64;
            }
            // The law's case reaches the inherited pairs, ORCA's overlaps
            // of its own, with a depth.
            if matches!(method, Method::Orca(_)) {
                assert!(deep > 0 && overlaps > s.inherited_overlap_pair_steps);
            } else {
                assert!(s.inherited_overlap_pair_steps > 0);
            }
        }
    }
}
