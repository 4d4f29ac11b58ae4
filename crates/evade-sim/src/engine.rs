//! The one simulation engine: N vehicles, each with a controller (its
//! avoidance method), a guidance (route and idle behaviour), optional limits,
//! a sampled control loop with latency and an onboard sensor with trackers,
//! stepped together with fixed-step RK4 (the law evaluated at every stage or
//! sampled) or with the explicit first-order step of crowd simulators.
//!
//! Every front end flies on it: scenario files ([`crate::Simulator`]), the
//! Monte Carlo campaigns, the closed-loop replay of recordings and the swarms.
//! The engine knows nothing of files; what it records is up to an
//! [`Observer`].
//!
//! One step of RK4 (MODEL §8):
//! 1. every onboard sensor measures on its schedule and delivers what is due;
//! 2. sampled controllers decide at their control instants (the decision is
//!    applied `latency` later and held);
//! 3. at each of the four stages every vehicle's decision (fresh for
//!    every-stage controllers, held otherwise) becomes an acceleration —
//!    the demand, or the guidance when idle, plus a scripted manoeuvre — held
//!    to its limits ([`saturate`]); the first stage's decisions are committed
//!    (controllers with memory move it forward there) and observed;
//! 4. the states advance by the RK4 combination, velocities are brought back
//!    into their envelopes, vehicles still on their recordings are put back
//!    on them, and the separation of every pair is followed along the step
//!    (linear between the step's ends).
//!
//! When every controller is certainly idle until what it perceives changes
//! ([`Controller::quiet`]) and nobody accelerates, or only vehicles flying
//! their scripted manoeuvre inside their limits ([`Manoeuvre::flown`], in
//! closed form; the controllers then judge with the others' acceleration
//! bounded, [`Controller::quiet_accelerating`]), the engine can coast
//! analytically to the next event (a sensor measurement or delivery, a
//! vehicle coming into sensing range, a manoeuvre's start, the end of what
//! the bound allows), following the pairs' separation step by step as
//! integrated steps do.
//!
//! With [`Adaptive`] stepping, a step spans several steps of dt where no
//! event falls inside it, no decision changes its mode and the embedded
//! error estimate is small (MODEL §8.1); elsewhere it is the fixed step.

use crate::control::{Controller, Decision, Demand, Perceived, Quiet, View};
use crate::grid::Grid;
use crate::guidance::{Guidance, Manoeuvre, Route, WhenIdle};
use crate::neighbours::Neighbours;
use crate::rng::Rng;
use crate::sensor::{Onboard, SensorSpec};
use crate::vehicle::{manoeuvre_within, saturate, LimitFlags, Saturated, VehicleLimits};
use evade_core::math::angle_between;
use evade_core::{Body, CommandStatus, DVec3};
use rayon::prelude::*;
use std::collections::VecDeque;

/// How the states advance.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Integrator {
    /// Fixed-step classical Runge–Kutta of order 4, controllers evaluated at
    /// every stage (or held, when sampled): the reference (MODEL §8).
    #[default]
    Rk4,
    /// The explicit first-order step of crowd simulators (RVO2): each
    /// vehicle's new velocity from its decision at the start of the step,
    /// then p += v·dt. Velocity demands are tracked in discrete time,
    /// v + cap((w − v)·min(dt/τ, 1), a_max·dt); accelerations are capped
    /// at a_max and the new speed at the maximum speed.
    Explicit,
}

/// When a vehicle's controller decides.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Timing {
    /// At every RK4 stage (continuous-time control; the reference).
    #[default]
    EveryStage,
    /// Every `period_s` (rounded to whole steps), applied `latency_s` later
    /// (rounded to whole steps) and held in between.
    Sampled {
        /// Control period, s (≥ dt).
        period_s: f64,
        /// Latency from decision to application, s (≥ 0).
        latency_s: f64,
    },
}

/// One vehicle as the engine is given it.
#[derive(Clone, Debug)]
pub struct VehicleSetup<C> {
    /// Name (for outputs).
    pub name: String,
    /// Forbidden-sphere radius, m (> 0).
    pub radius: f64,
    /// Initial position, world frame (ENU), m.
    pub position: DVec3,
    /// Initial velocity, m/s.
    pub velocity: DVec3,
    /// Its avoidance method.
    pub controller: C,
    /// Its route and what it does while the method is idle.
    pub guidance: Guidance,
    /// Physical limits; `None`: unlimited.
    pub limits: Option<VehicleLimits>,
    /// When its controller decides.
    pub timing: Timing,
    /// Its onboard sensor and trackers; `None`: it sees the truth of every
    /// other vehicle.
    pub sensor: Option<SensorSpec>,
    /// Time constant with which velocity demands and the route are
    /// tracked, s (> 0).
    pub tracking_time: f64,
    /// Seed of its sensor noise: the measurement taken at step k draws from
    /// `Rng::stream(noise_seed, k)`, so the noise depends on the vehicle and
    /// the instant only (common random numbers across methods).
    pub noise_seed: u64,
    /// Follow its heading against the initial one at every step
    /// ([`VehicleRecord::min_heading_cos`], a root and a division a step,
    /// also along every dt of a coast that turns it); false leaves that
    /// NaN (a run that reads no deflection of this vehicle's). The final
    /// [`Engine::deflection_deg`] is there either way.
    pub record_heading: bool,
}

impl<C> VehicleSetup<C> {
    /// A vehicle flying `velocity` from `position` with `controller`: no
    /// limits, no sensor, every-stage control, holding the velocity its
    /// method leaves it (the paper's vehicles).
    pub fn new(name: &str, radius: f64, position: DVec3, velocity: DVec3, controller: C) -> Self {
        Self {
            name: name.to_string(),
            radius,
            position,
            velocity,
            controller,
            guidance: Guidance::hold(velocity),
            limits: None,
            timing: Timing::EveryStage,
            sensor: None,
            tracking_time: 0.5,
            noise_seed: 0,
            record_heading: true,
        }
    }
}

/// Settings of a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EngineConfig {
    /// Integration step, s (> 0).
    pub dt: f64,
    /// Time at the start, s.
    pub t0: f64,
    /// How the states advance.
    pub integrator: Integrator,
    /// A pair violates clearance when d < R − this, m (≥ 0). R = r_a + r_b +
    /// `clearance`.
    pub violation_tolerance: f64,
    /// Clearance r_clear of the protected radius used by the pair metrics, m.
    pub clearance: f64,
    /// Follow every pair's separation (O(N²) per step; off for crowds).
    pub pair_metrics: bool,
    /// Coast analytically (straight lines, scripted manoeuvres) when nothing
    /// can change.
    pub coast: bool,
    /// Perception radius of vehicles without a sensor, m: with a finite
    /// value they see only the others within it, in increasing index, found
    /// through neighbour lists over a uniform grid (crowds;
    /// [`crate::neighbours`]); `f64::INFINITY`: every other vehicle.
    pub perception_range: f64,
    /// Evaluate controllers on all cores when there are at least this many
    /// vehicles (explicit integrator only; results do not depend on it).
    pub parallel_from: usize,
    /// Longer RK4 steps where every controller keeps its mode, with an
    /// error estimate ([`Adaptive`]); `None`: every step is `dt`.
    pub adaptive: Option<Adaptive>,
}

/// Adaptive stepping (RK4 only): a step of m·dt (m whole) is taken where
/// it changes nothing discrete and its estimated error is small, and the
/// fixed step `dt` otherwise (MODEL §8.1).
///
/// A step of m > 1 is accepted when
/// - it reaches no event: a sensor measurement or delivery, a sampled
///   controller's instant or due decision, a manoeuvre's start (recorded
///   routes are always flown at `dt`);
/// - at its four stages and at its end every vehicle's decision has the
///   mode of its first stage (alert, target, command status, kind of
///   demand, the controller's memo) and its limits shape it the same way,
///   and its end velocity lies inside its envelope;
/// - an idle controller stays idle at every half step inside (where fixed
///   steps would evaluate it), on the cubic through the step's ends: an
///   activation is latched when committed, so a brief one between the
///   stages would be lost — unless, with `watch_within_slack`, the
///   controller judges at the step's start that it stays idle for at least
///   the whole step and at its end for at least half of it, what the
///   start's judgement falls to along straight lines
///   ([`Controller::idle_slack`]; where a vehicle accelerates in the step,
///   [`Controller::idle_slack_accelerating`]). Along straight lines the
///   step is then also no longer than the least such slack at its
///   start (when that is at least 2·dt), and those controllers' decisions
///   at its stages are taken as the first stage's, not asked (their end is
///   decided; a judgement that does not cover the step, or an acceleration
///   after all, has the step evaluated stage by stage);
/// - the embedded third-order estimate of its error, the difference
///   between RK4 and the third-order method that shares its stages and
///   evaluates the end (b̂ = (1/6, 1/3, 1/3, 0, 1/6)): h/6·|f(t+h, y₁) −
///   k₄|, is at most `tolerance` for every vehicle's position (m) and
///   velocity (m/s, over one second).
///
/// Otherwise the step is shortened — halved when a mode changes, to
/// m·max(0.2, 0.9·(tolerance/estimate)^(1/5)) when the estimate is too
/// large, to `max_steps` when a vehicle accelerates in a step longer than
/// that (one that started along straight lines, up to
/// `max_straight_steps`) — down to 1, the fixed step, which is the
/// reference bit for bit. The next step asks for
/// m·min(2, 0.9·(tolerance/estimate)^(1/5)), at least 2 (the local error of a fourth-order step grows as its length to
/// the fifth; a step of one dt has no estimate to grow from).
/// Controllers commit once per step, at its start;
/// the separation is followed over every `dt` inside a long step along the
/// cubic through its ends' positions and velocities — or, when no vehicle
/// accelerates in it, over the one segment of the straight lines, as a
/// coast follows it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Adaptive {
    /// Largest error estimate accepted per step, m and m/s (> 0).
    pub tolerance: f64,
    /// Longest step in which a vehicle accelerates, in steps of `dt`
    /// (≥ 1): where the error estimate is not the whole error.
    pub max_steps: u64,
    /// Longest step along straight lines (no vehicle accelerates at a
    /// stage or at the end), in steps of `dt` (≥ 1; taken as at least
    /// `max_steps`): RK4 flies them exactly and the separation's minimum
    /// over one is that of one segment, so only the events, the watch and
    /// the cost of a step that must be shortened bound it.
    pub max_straight_steps: u64,
    /// Do not watch an idle controller inside a step when its
    /// [`Controller::idle_slack`] (where a vehicle accelerates at a stage
    /// or at the end, [`Controller::idle_slack_accelerating`]) is at least
    /// the step's length at its start and at least half of it at its end
    /// (true); watch it at every half step (false).
    pub watch_within_slack: bool,
}

/// Why a long step is shortened or tried again ([`Adaptive`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Shortened {
    /// A mode changes inside or at the end, or the end leaves an envelope.
    ModeChanges,
    /// The stage decisions presumed idle are not vouched for by the
    /// judgement at the step's ends (or the step is not straight).
    NotVouched,
}

impl Default for EngineConfig {
    fn default() -> Self {
        Self {
            dt: 0.001,
            t0: 0.0,
            integrator: Integrator::Rk4,
            violation_tolerance: 1e-6,
            clearance: 0.0,
            pair_metrics: true,
            coast: false,
            perception_range: f64::INFINITY,
            parallel_from: 256,
            adaptive: None,
        }
    }
}

/// What the last explicit step's perception found in the state it started
/// from, through its neighbour lists (a finite
/// [`EngineConfig::perception_range`]): the crowd's closeness at no extra
/// neighbour query.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Crowding {
    /// Smallest centre-to-centre distance of any pair within the perception
    /// range (+∞ when there is none).
    pub nearest: f64,
    /// Every pair within the perception range closer than the sum of its
    /// radii, as (i, j, distance) with i < j, in ascending order.
    pub overlaps: Vec<(usize, usize, f64)>,
}

/// [`Engine::set_perception_order`] was given something other than each
/// vehicle's index once.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("a perception order must list each vehicle's index once")]
pub struct NotAnOrder;

/// Pieces of the explicit step per thread of the pool (each piece
/// consecutive vehicles with a scratch of its own).
const PIECES_PER_THREAD: usize = 8;

/// What the explicit step computes for one vehicle from the state it starts
/// from.
#[derive(Clone, Copy, Debug)]
struct Explicit {
    decision: Decision,
    /// The new velocity.
    velocity: DVec3,
    /// The route's preferred velocity the decision saw.
    preferred: DVec3,
    closest: Closest,
}

impl Explicit {
    /// A slot not yet written.
    const NONE: Self = Self {
        decision: Decision::IDLE,
        velocity: DVec3::ZERO,
        preferred: DVec3::ZERO,
        closest: Closest {
            d2: f64::INFINITY,
            overlap: false,
        },
    };
}

/// A perception's scratch in the explicit step: the perceived intruders
/// and the ids of a grid query.
type Scratch = (Vec<Perceived>, Vec<u32>);

/// A vehicle's nearest neighbour as its explicit step's perception saw it.
#[derive(Clone, Copy, Debug)]
struct Closest {
    d2: f64,
    overlap: bool,
}

/// The separation record of one unordered pair (i < j).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairRecord {
    /// Lower index.
    pub i: usize,
    /// Higher index.
    pub j: usize,
    /// r_i + r_j, m.
    pub hit_radius: f64,
    /// r_i + r_j + clearance, m.
    pub protected_radius: f64,
    /// Smallest distance so far, m, followed along every step (linear
    /// between its ends: exact for unaccelerated flight).
    pub min_separation: f64,
    /// When it occurred, s.
    pub t_min_separation: f64,
    /// Smallest distance at the step instants only, m.
    pub min_separation_at_steps: f64,
    /// When it occurred, s.
    pub t_min_separation_at_steps: f64,
    /// First time one of the two acted against the other (u ≠ 0 or an
    /// active method targeting it), s.
    pub activation_time: Option<f64>,
}

impl PairRecord {
    /// d < r_i + r_j at some time.
    pub fn hit(&self) -> bool {
        self.min_separation < self.hit_radius
    }

    /// d < R − `tolerance` at some time.
    pub fn violation(&self, tolerance: f64) -> bool {
        self.min_separation < self.protected_radius - tolerance
    }
}

/// What one vehicle did over the run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VehicleRecord {
    /// Initial velocity, m/s.
    pub initial_velocity: DVec3,
    /// ∫u² dt (the law's control cost), rad²/s.
    pub control_cost: f64,
    /// ∫|dv/dt|² dt, m²/s³.
    pub accel_cost: f64,
    /// Steps at which its limits shaped its command.
    pub saturated_steps: u64,
    /// Steps at which speed-preserving actuation was geometry-limited.
    pub geometry_limited_steps: u64,
    /// Largest correction of its velocity back into the envelope, m/s.
    pub max_envelope_correction: f64,
    /// Its method acted at some evaluation (an alert).
    pub alerted: bool,
    /// Smallest cosine between its velocity and the initial one (NaN where
    /// [`VehicleSetup::record_heading`] is false).
    pub min_heading_cos: f64,
}

impl VehicleRecord {
    /// Largest angle between the velocity and the initial one, deg.
    pub fn max_deflection_deg(&self) -> f64 {
        libm::acos(self.min_heading_cos.clamp(-1.0, 1.0)).to_degrees()
    }
}

/// Receives the engine's state once per step (after the first stage's
/// decisions) and at the end.
pub trait Observer<C> {
    /// Called at the start of every integrated step (not while coasting),
    /// with the state at that instant and the decisions made there.
    fn on_step(&mut self, _engine: &Engine<C>) {}
}

/// An observer that records nothing.
impl<C> Observer<C> for () {}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Schedule {
    EveryStage,
    Sampled { every: u64, latency: u64 },
}

struct Vehicle<C> {
    name: String,
    controller: C,
    guidance: Guidance,
    limits: Option<VehicleLimits>,
    schedule: Schedule,
    onboard: Option<Onboard>,
    sensor_every: u64,
    sensor_latency: u64,
    last_detection: Option<u64>,
    tracking_time: f64,
    noise_seed: u64,
    delay: VecDeque<(u64, Decision)>,
    held: Decision,
    /// Still on its recording (its method has not acted yet).
    pinned: bool,
    record: VehicleRecord,
    /// |record.initial_velocity|, for the heading each step.
    initial_speed: f64,
    /// [`VehicleSetup::record_heading`].
    record_heading: bool,
}

const UNSATURATED: Saturated = Saturated {
    acceleration: DVec3::ZERO,
    scale: 1.0,
    fraction: 1.0,
    flags: LimitFlags(0),
};

fn steps_in(period: f64, dt: f64) -> u64 {
    ((period / dt).round() as u64).max(1)
}

/// The engine (see the module documentation).
pub struct Engine<C> {
    config: EngineConfig,
    vehicles: Vec<Vehicle<C>>,
    states: Vec<Body>,
    stage: Vec<Body>,
    /// First-stage decision of the current step, per vehicle.
    decisions: Vec<Decision>,
    /// First-stage flown acceleration, per vehicle.
    flown: Vec<Saturated>,
    k_pos: [Vec<DVec3>; 4],
    k_vel: [Vec<DVec3>; 4],
    k_u2: [Vec<f64>; 4],
    k_a2: [Vec<f64>; 4],
    scratch: Vec<Perceived>,
    alerted: Vec<bool>,
    r0: Vec<DVec3>,
    /// The explicit step's results, one per vehicle, and its queries of
    /// the grid (kept from step to step: no allocation per step).
    explicit: Vec<Explicit>,
    ids: Vec<u32>,
    /// The same scratches for each piece of a step on all threads.
    pieces: Vec<Scratch>,
    /// The order in which each vehicle perceives the others (every index
    /// once), and each index's place in it; both empty for increasing
    /// index ([`Engine::set_perception_order`]).
    perception: Vec<u32>,
    perception_rank: Vec<u32>,
    pairs: Vec<PairRecord>,
    grid: Grid,
    /// The grid is built over the current positions.
    grid_current: bool,
    /// The explicit step's neighbour lists (perception range plus a skin),
    /// kept while valid for the current positions.
    neighbours: Neighbours,
    /// What the last explicit step perceived.
    crowding: Crowding,
    step: u64,
    /// Adaptive stepping: the step length to try next, in steps of dt.
    macro_steps: u64,
    /// Adaptive stepping: fixed steps left before a long one is tried again.
    macro_cooldown: u64,
    /// Adaptive stepping: the states at the start of a long step.
    macro_start: Vec<Body>,
    /// Adaptive stepping: the states at the end of a long step, kept while
    /// the steps of dt inside it are followed ([`Engine::after_long_step`]).
    macro_end: Vec<Body>,
    /// Adaptive stepping: the last long step [`Engine::macro_error`]
    /// accepted flies every vehicle along a straight line.
    macro_straight: bool,
    /// Per vehicle, whether a long step watches it inside ([`Adaptive`]).
    watched: Vec<bool>,
    /// Adaptive stepping: the decisions at the end of the last long step
    /// accepted, made on its end states at t + h, and those states.
    ends: Vec<Decision>,
    ends_states: Vec<Body>,
    /// The step `ends` stand for, until that step's start takes them.
    ends_at: Option<u64>,
    /// Adaptive stepping: each vehicle's [`Controller::idle_slack`] at the
    /// end of the last long step accepted, where it was asked (NaN
    /// otherwise), standing for the next step's start with `ends`.
    ends_slack: Vec<f64>,
    /// Adaptive stepping: each vehicle's idle slack at the current step's
    /// start, once asked (NaN before).
    start_slack: Vec<f64>,
    /// Adaptive stepping: the alerts of the first stage.
    alerted0: Vec<bool>,
    /// Per pair, the closest approach found by [`Engine::follow_step`] and
    /// not yet written to its record: squared distance, time.
    closest: Vec<(f64, f64)>,
}

/// The same vector to the bit (unlike `==`, which equates 0 and −0).
fn same_bits(a: DVec3, b: DVec3) -> bool {
    a.to_array().map(f64::to_bits) == b.to_array().map(f64::to_bits)
}

fn finite_or_zero(a: DVec3) -> DVec3 {
    if a.is_finite() {
        a
    } else {
        DVec3::ZERO
    }
}

fn cap(v: DVec3, limit: f64) -> DVec3 {
    // Well inside the limit needs no root: |v|² < limit²·(1 − 10⁻¹²) in
    // floating point makes the rounded |v| at most the limit, as below.
    if limit >= 0.0 && v.length_squared() < limit * limit * (1.0 - 1e-12) {
        return v;
    }
    let l = v.length();
    if l > limit {
        v * (limit / l)
    } else {
        v
    }
}

/// The whole steps a coast of at most `t_free` s may take (one step short
/// of it, all of `max_steps` when it covers them: an exact bound such as
/// the next sensor event), 0 when fewer than two.
fn whole_steps(t_free: f64, dt: f64, max_steps: u64) -> u64 {
    let k = (t_free / dt).floor();
    let k = if k >= max_steps as f64 {
        max_steps
    } else {
        (k - 1.0).max(0.0) as u64
    };
    if k >= 2 {
        k
    } else {
        0
    }
}

/// The pairs' relative positions p_i − p_j in `states`, into `out` (in
/// place: called at every step of dt inside long steps and coasts).
fn pair_offsets(pairs: &[PairRecord], states: &[Body], out: &mut Vec<DVec3>) {
    out.resize(pairs.len(), DVec3::ZERO);
    for (r, p) in out.iter_mut().zip(pairs) {
        *r = states[p.i].position - states[p.j].position;
    }
}

/// Position and velocity at fraction `s` of a step of `h` on the cubic
/// through the step's ends (their positions and velocities).
fn hermite(b0: &Body, b1: &Body, h: f64, s: f64) -> (DVec3, DVec3) {
    let (s2, s3) = (s * s, s * s * s);
    let p = b0.position * (2.0 * s3 - 3.0 * s2 + 1.0)
        + b0.velocity * (h * (s3 - 2.0 * s2 + s))
        + b1.position * (3.0 * s2 - 2.0 * s3)
        + b1.velocity * (h * (s3 - s2));
    let v = (b0.position - b1.position) * ((6.0 * s2 - 6.0 * s) / h)
        + b0.velocity * (3.0 * s2 - 4.0 * s + 1.0)
        + b1.velocity * (3.0 * s2 - 2.0 * s);
    (p, v)
}

/// The length, in steps of dt, of a step scaled from one of `m` whose
/// error estimate is `e` for tolerance `tol`, between 1 and `most`: the
/// error of a fourth-order step grows as its length to the fifth
/// ([`Adaptive`]).
fn scaled_steps(m: u64, e: f64, tol: f64, most: u64) -> u64 {
    let f = if e > 0.0 {
        0.9 * libm::pow(tol / e, 0.2)
    } else {
        2.0
    };
    ((m as f64 * f.clamp(0.2, 2.0)).floor() as u64).clamp(1, most)
}

/// The length to try after a step of `m` accepted with error `e`: scaled,
/// and at least 2 (where `most` allows) — a step of one dt gives no
/// estimate to grow from, so asking for 1 would keep every later step at
/// dt.
fn steps_after(m: u64, e: f64, tol: f64, most: u64) -> u64 {
    scaled_steps(m, e, tol, most).max(2.min(most))
}

/// The least squared length of the segment from `r0` to `r1`, and where
/// along it (0..1). Still closing at the end (−r0·dr ≥ |dr|²) it is the end:
/// the quotient's clamp without the division.
fn segment_min2(r0: DVec3, r1: DVec3) -> (f64, f64) {
    let dr = r1 - r0;
    let dr2 = dr.length_squared();
    let s = if dr2 > 0.0 {
        let x = -r0.dot(dr);
        if x >= dr2 {
            1.0
        } else {
            (x / dr2).clamp(0.0, 1.0)
        }
    } else {
        0.0
    };
    ((r0 + dr * s).length_squared(), s)
}

/// How a pair's offset moves over the chords of a long step
/// ([`Engine::after_long_step`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum PairPass {
    /// It comes nearer at every chord and is still closing at each one's
    /// end: each chord's least distance is its end's, below the last
    /// chord's start.
    Closing,
    /// Every chord stays beyond the closest approach so far.
    Apart,
    /// Neither is certain: every chord is followed.
    Near,
}

/// How the offset r(s), s ∈ [0, 1], of a pair moves over a long step of
/// `h` followed in `m` chords: the cubic through its ends (offsets `r0`,
/// `r1` and relative velocities `w0`, `w1`) that [`hermite`] gives each
/// vehicle; `m2` the squared closest approach so far. With g = r1 − r0
/// and w̄ = g/h, the cubic's derivative r′(s) (per unit of s) is g plus
/// h·(h₁₀′(s)·(w0 − w̄) + h₁₁′(s)·(w1 − w̄)), the Hermite basis'
/// derivatives summing to zero against g's; |h₁₀′|, |h₁₁′| ≤ 1 on [0, 1],
/// so |r′ − g| ≤ E = h·(|w0 − w̄| + |w1 − w̄|) and |r′| ≤ V = |g| + E, and
/// r moves by at most V over the step.
/// - `Closing` when r(a)·r′(b) < 0 for every a, b a chord apart, bounded
///   by r0·g + |r0|·E + V² + V²/m, with 1e-9·(|r0| + V)² to spare, and
///   1e-13·m·(|r0| + V)·`scale` for the rounding of the positions the
///   offsets are taken from (`scale` their size, m): at each chord's end
///   r·(r_j − r_{j−1}) < 0 (the chord is still closing there) and |r|²
///   falls along every chord by far more than its rounding.
/// - `Apart` when |r0| − V exceeds √m2 by a millionth: no point of the
///   step, so of any chord, comes that near.
#[allow(clippy::too_many_arguments)]
fn pair_pass(
    r0: DVec3,
    r1: DVec3,
    w0: DVec3,
    w1: DVec3,
    h: f64,
    m: u64,
    m2: f64,
    scale: f64,
) -> PairPass {
    let g = r1 - r0;
    let mean = g / h;
    let e = h * ((w0 - mean).length() + (w1 - mean).length());
    let v = g.length() + e;
    let r_len = r0.length();
    if !(e.is_finite() && v.is_finite() && r_len.is_finite() && scale.is_finite()) {
        return PairPass::Near;
    }
    let bound = r0.dot(g) + r_len * e + v * v * (1.0 + 1.0 / m as f64);
    let spare = 1e-9 * (r_len + v) * (r_len + v) + 1e-13 * m as f64 * (r_len + v) * scale;
    if bound < -spare {
        return PairPass::Closing;
    }
    let beyond = r_len - v;
    if beyond > 0.0 && beyond * beyond > m2 * (1.0 + 1e-6) {
        return PairPass::Apart;
    }
    PairPass::Near
}

/// Whole steps over which an offset `r`, moving by at most `reach` a step,
/// certainly stays beyond the squared distance `m2` along every segment
/// between its steps ([`segment_min2`] of each at least `m2`): the k-th
/// segment from now lies within k·reach of `r`, so while
/// k·reach < |r| − m (with a millionth of m to spare for rounding). 0
/// where `r` is not clearly beyond.
fn steps_beyond(r: DVec3, m2: f64, reach: f64) -> u64 {
    let d2 = r.length_squared();
    if !(d2 > m2 * (1.0 + 1e-5)) {
        return 0;
    }
    let gap = d2.sqrt() - m2.sqrt() * (1.0 + 1e-6);
    (gap / reach * (1.0 - 1e-9)).floor() as u64
}

/// Whole steps of dt, at most `most`, over which an offset `r` with
/// relative velocity `w` certainly closes in at every step and is still
/// closing at each one's end, the offset moving by at most `reach` a step
/// and the relative velocity changing by at most `accel` (m/s²): every
/// step's least distance ([`segment_min2`]) is its end's, and each is
/// below the one before. Over L steps the offset stays within D = L·reach
/// of `r` and the velocity within A = accel·L·dt of `w`, so that
/// r(x)·w(y) ≤ r·w + |r|·A + D·(|w| + A) at any two instants of them;
/// the L kept makes that negative by (1e-9·F² + 1e-13·F·`scale`)/dt,
/// F = |r| + most·reach, to spare for rounding (`scale` the size of the
/// positions the offsets are taken from, m). 0 when `r` is not closing so.
fn steps_closing(
    r: DVec3,
    w: DVec3,
    reach: f64,
    accel: f64,
    dt: f64,
    most: u64,
    scale: f64,
) -> u64 {
    let (r_len, w_len) = (r.length(), w.length());
    let far = r_len + most as f64 * reach;
    let spare = (1e-9 * far * far + 1e-13 * far * scale) / dt;
    if !spare.is_finite() {
        return 0;
    }
    let bound = |l: f64| {
        let (d, a) = (l * reach, accel * l * dt);
        r.dot(w) + r_len * a + d * (w_len + a) + spare
    };
    if !(bound(0.0) < 0.0) {
        return 0;
    }
    // The root of the quadratic a2·L² + a1·L + a0 in L.
    let (a2, a1, a0) = (
        reach * accel * dt,
        r_len * accel * dt + reach * w_len,
        bound(0.0),
    );
    let root = if a2 > 0.0 {
        (-a1 + (a1 * a1 - 4.0 * a2 * a0).sqrt()) / (2.0 * a2)
    } else if a1 > 0.0 {
        -a0 / a1
    } else {
        most as f64
    };
    let l = (root * (1.0 - 1e-9)).floor().clamp(0.0, most as f64);
    if !(bound(l) < 0.0) {
        return 0;
    }
    l as u64
}

// The step loops index several per-vehicle arrays (states, stages, the
// RK4 slopes) at once, and the stage index the tableau too.
#[allow(clippy::needless_range_loop)]
impl<C: Controller> Engine<C> {
    /// An engine at `config.t0` with `vehicles` (their values must be
    /// valid: the front ends check them with errors that name the field).
    pub fn new(config: EngineConfig, vehicles: Vec<VehicleSetup<C>>) -> Self {
        let n = vehicles.len();
        let dt = config.dt;
        let states: Vec<Body> = vehicles
            .iter()
            .map(|v| Body::new(v.position, v.velocity, v.radius))
            .collect();
        let mut pairs = Vec::new();
        if config.pair_metrics {
            for i in 0..n {
                for j in (i + 1)..n {
                    let hit = states[i].radius + states[j].radius;
                    let d = f64::INFINITY;
                    pairs.push(PairRecord {
                        i,
                        j,
                        hit_radius: hit,
                        protected_radius: hit + config.clearance,
                        min_separation: d,
                        t_min_separation: config.t0,
                        min_separation_at_steps: f64::INFINITY,
                        t_min_separation_at_steps: config.t0,
                        activation_time: None,
                    });
                }
            }
        }
        let vehicles: Vec<Vehicle<C>> = vehicles
            .into_iter()
            .enumerate()
            .map(|(i, v)| {
                let schedule = match v.timing {
                    Timing::EveryStage => Schedule::EveryStage,
                    Timing::Sampled {
                        period_s,
                        latency_s,
                    } => Schedule::Sampled {
                        every: steps_in(period_s, dt),
                        latency: (latency_s / dt).round() as u64,
                    },
                };
                let (sensor_every, sensor_latency) = match &v.sensor {
                    Some(s) => (steps_in(s.period_s, dt), (s.latency_s / dt).round() as u64),
                    None => (1, 0),
                };
                let pinned = matches!(v.guidance.route, Route::Recording(_));
                Vehicle {
                    onboard: v
                        .sensor
                        .map(|spec| Onboard::new(spec, i, n, Rng::new(0), dt, v.velocity)),
                    name: v.name,
                    controller: v.controller,
                    guidance: v.guidance,
                    limits: v.limits,
                    schedule,
                    sensor_every,
                    sensor_latency,
                    last_detection: None,
                    tracking_time: v.tracking_time,
                    noise_seed: v.noise_seed,
                    delay: VecDeque::new(),
                    held: Decision::IDLE,
                    pinned,
                    record: VehicleRecord {
                        initial_velocity: v.velocity,
                        control_cost: 0.0,
                        accel_cost: 0.0,
                        saturated_steps: 0,
                        geometry_limited_steps: 0,
                        max_envelope_correction: 0.0,
                        alerted: false,
                        min_heading_cos: if v.record_heading { 1.0 } else { f64::NAN },
                    },
                    initial_speed: v.velocity.length(),
                    record_heading: v.record_heading,
                }
            })
            .collect();
        let zeros3 = || vec![DVec3::ZERO; n];
        let zeros = || vec![0.0; n];
        let mut engine = Self {
            config,
            vehicles,
            stage: states.clone(),
            states,
            decisions: vec![Decision::IDLE; n],
            flown: vec![UNSATURATED; n],
            k_pos: [zeros3(), zeros3(), zeros3(), zeros3()],
            k_vel: [zeros3(), zeros3(), zeros3(), zeros3()],
            k_u2: [zeros(), zeros(), zeros(), zeros()],
            k_a2: [zeros(), zeros(), zeros(), zeros()],
            scratch: Vec::with_capacity(n),
            alerted: vec![false; n],
            r0: Vec::new(),
            explicit: Vec::new(),
            ids: Vec::new(),
            pieces: Vec::new(),
            perception: Vec::new(),
            perception_rank: Vec::new(),
            pairs,
            grid: Grid::new(),
            grid_current: false,
            neighbours: Neighbours::new(),
            crowding: Crowding {
                nearest: f64::INFINITY,
                overlaps: Vec::new(),
            },
            step: 0,
            macro_steps: config.adaptive.map_or(1, |a| a.max_steps.max(1)),
            macro_cooldown: 0,
            macro_start: Vec::new(),
            macro_end: Vec::new(),
            macro_straight: false,
            watched: Vec::new(),
            ends: Vec::new(),
            ends_states: Vec::new(),
            ends_at: None,
            ends_slack: Vec::new(),
            start_slack: Vec::new(),
            alerted0: Vec::new(),
            closest: Vec::new(),
        };
        engine.pin_recorded(config.t0);
        engine
    }

    // ------------------------------------------------------------ access

    /// The settings.
    pub fn config(&self) -> &EngineConfig {
        &self.config
    }

    /// Steps taken (coasted steps included).
    pub fn steps(&self) -> u64 {
        self.step
    }

    /// Current time, s.
    pub fn time(&self) -> f64 {
        self.time_at(self.step)
    }

    /// The time of step `step`, s.
    fn time_at(&self, step: u64) -> f64 {
        self.config.t0 + step as f64 * self.config.dt
    }

    /// Number of vehicles.
    pub fn len(&self) -> usize {
        self.states.len()
    }

    /// True without vehicles.
    pub fn is_empty(&self) -> bool {
        self.states.is_empty()
    }

    /// Current states (position, velocity, radius).
    pub fn bodies(&self) -> &[Body] {
        &self.states
    }

    /// Vehicle `i`'s name.
    pub fn name(&self, i: usize) -> &str {
        &self.vehicles[i].name
    }

    /// The decision of each vehicle at the first stage of the current step
    /// (after [`Engine::evaluate_now`] at the end of a run).
    pub fn decisions(&self) -> &[Decision] {
        &self.decisions
    }

    /// What each vehicle flies at the first stage of the current step: the
    /// acceleration after its limits, and which limits acted.
    pub fn flown(&self) -> &[Saturated] {
        &self.flown
    }

    /// Vehicle `i`'s controller.
    pub fn controller(&self, i: usize) -> &C {
        &self.vehicles[i].controller
    }

    /// Vehicle `i`'s onboard sensing, if it has a sensor.
    pub fn onboard(&self, i: usize) -> Option<&Onboard> {
        self.vehicles[i].onboard.as_ref()
    }

    /// Vehicle `i`'s limits.
    pub fn limits(&self, i: usize) -> Option<&VehicleLimits> {
        self.vehicles[i].limits.as_ref()
    }

    /// What vehicle `i` did so far.
    pub fn vehicle_record(&self, i: usize) -> &VehicleRecord {
        &self.vehicles[i].record
    }

    /// The pair records (empty unless `pair_metrics`), i < j in
    /// lexicographic order.
    pub fn pairs(&self) -> &[PairRecord] {
        &self.pairs
    }

    /// Angle between vehicle `i`'s current and initial velocity, deg (0
    /// when either is zero).
    pub fn deflection_deg(&self, i: usize) -> f64 {
        let v0 = self.vehicles[i].record.initial_velocity;
        let v1 = self.states[i].velocity;
        if v0.length() > 0.0 && v1.length() > 0.0 {
            angle_between(v0, v1).to_degrees()
        } else {
            0.0
        }
    }

    // ------------------------------------------------------------ stepping

    /// Runs until `t_end` (whole steps; the last step ends at or after it
    /// within half a step), calling `observer` at every integrated step.
    pub fn run_until<O: Observer<C>>(&mut self, t_end: f64, observer: &mut O) {
        let total = ((t_end - self.config.t0) / self.config.dt).round().max(0.0) as u64;
        while self.step < total {
            self.advance(total - self.step, observer);
        }
    }

    /// One step (or, when coasting is on and possible, up to `max_steps`
    /// coasted steps at once). Returns the number of steps taken.
    pub fn advance<O: Observer<C>>(&mut self, max_steps: u64, observer: &mut O) -> u64 {
        match self.config.integrator {
            Integrator::Rk4 => self.step_rk4(max_steps.max(1), observer),
            Integrator::Explicit => {
                self.step_explicit(observer);
                1
            }
        }
    }

    /// Evaluates the decisions and flown accelerations at the current state
    /// without committing or stepping (the last instant of a run).
    pub fn evaluate_now(&mut self) {
        let t = self.time();
        for i in 0..self.states.len() {
            let d = match self.vehicles[i].schedule {
                Schedule::EveryStage => self.decide(i, t, false),
                Schedule::Sampled { .. } => self.vehicles[i].held,
            };
            self.flown[i] = self.resolve(i, &d, t, &self.states[i].clone());
            self.decisions[i] = d;
        }
    }

    fn sense(&mut self) {
        let t = self.time();
        let step = self.step;
        let states = &self.states;
        for v in self.vehicles.iter_mut() {
            let every = v.sensor_every;
            let seed = v.noise_seed;
            if let Some(o) = v.onboard.as_mut() {
                if step % every == 0 {
                    o.set_rng(Rng::stream(seed, step));
                }
                let before = o.detections;
                o.sense(step, t, states);
                if o.detections != before {
                    v.last_detection = Some(step);
                }
            }
        }
    }

    /// True when vehicle `i` exists at `t`: always, except for a vehicle on
    /// a recording outside the recorded span (it is not there to be seen).
    pub fn present(&self, i: usize, t: f64) -> bool {
        present(&self.vehicles[i], t)
    }

    /// What vehicle `i` perceives at time `t` in `states`, into `out`.
    /// The others in `order` (empty: increasing index).
    fn perceive_into(
        vehicles: &[Vehicle<C>],
        (i, order): (usize, &[u32]),
        t: f64,
        states: &[Body],
        uncertainty: bool,
        out: &mut Vec<Perceived>,
    ) {
        let at = (i, t, states);
        if order.is_empty() {
            Self::perceive_each(vehicles, at, 0..states.len(), uncertainty, out);
        } else {
            let others = order.iter().map(|&j| j as usize);
            Self::perceive_each(vehicles, at, others, uncertainty, out);
        }
    }

    /// [`Engine::perceive_into`] over `others`, in their order (a loop of
    /// its own for each kind of order).
    #[inline(always)]
    fn perceive_each(
        vehicles: &[Vehicle<C>],
        (i, t, states): (usize, f64, &[Body]),
        others: impl Iterator<Item = usize>,
        uncertainty: bool,
        out: &mut Vec<Perceived>,
    ) {
        let own = &states[i];
        let onboard = vehicles[i].onboard.as_ref();
        let mut kept = 0;
        for j in others {
            let truth = &states[j];
            if j == i || !present(&vehicles[j], t) {
                continue;
            }
            match onboard {
                None => put_perceived(out, kept, j, truth, None),
                Some(o) => match o.perceive(j, t, own, truth) {
                    Some(b) if uncertainty => {
                        // Written in place, over the entry's own.
                        put_perceived_with(out, kept, j, &b, |slot| o.uncertainty_into(j, t, slot));
                    }
                    Some(b) => put_perceived(out, kept, j, &b, None),
                    None => continue,
                },
            }
            kept += 1;
        }
        out.truncate(kept);
    }

    /// What vehicle `i` perceives at `t` of the stage states (`on_stage`)
    /// or the step-start states, with the uncertainty if its controller
    /// wants it, into `out`.
    #[inline]
    fn perceive_for(&self, i: usize, t: f64, on_stage: bool, out: &mut Vec<Perceived>) {
        let states = if on_stage { &self.stage } else { &self.states };
        let wants = self.vehicles[i].controller.wants_uncertainty();
        Self::perceive_into(&self.vehicles, (i, &self.perception), t, states, wants, out);
    }

    fn view<'a>(&'a self, i: usize, t: f64, state: &Body, intruders: &'a [Perceived]) -> View<'a> {
        let v = &self.vehicles[i];
        view_of(
            &v.guidance,
            v.tracking_time,
            v.limits.as_ref(),
            (i, t, self.config.dt),
            state,
            intruders,
        )
    }

    /// Vehicle `i`'s decision at `t` on the stage states (`on_stage`) or
    /// the step-start states; committed when `commit`.
    fn decide_on(&mut self, i: usize, t: f64, on_stage: bool, commit: bool) -> Decision {
        self.decide_or_commit(i, t, on_stage, commit, None)
    }

    /// True when vehicle `i` perceives the other vehicles as they are (no
    /// sensor, or an ideal one): its perception is a function of the
    /// states alone.
    fn senses_truth(&self, i: usize) -> bool {
        self.vehicles[i]
            .onboard
            .as_ref()
            .is_none_or(|o| o.spec().is_ideal())
    }

    /// [`Engine::decide_on`], with the decision already `known` (then only
    /// committed when `commit`).
    fn decide_or_commit(
        &mut self,
        i: usize,
        t: f64,
        on_stage: bool,
        commit: bool,
        known: Option<Decision>,
    ) -> Decision {
        if self.vehicles[i].controller.is_inert() {
            return Decision::IDLE;
        }
        let mut scratch = std::mem::take(&mut self.scratch);
        self.perceive_for(i, t, on_stage, &mut scratch);
        let state = if on_stage {
            &self.stage[i]
        } else {
            &self.states[i]
        };
        let dt = self.config.dt;
        let v = &mut self.vehicles[i];
        let view = view_of(
            &v.guidance,
            v.tracking_time,
            v.limits.as_ref(),
            (i, t, dt),
            state,
            &scratch,
        );
        let d = known.unwrap_or_else(|| v.controller.decide(&view));
        if commit {
            v.controller.commit(&view, &d);
        }
        self.scratch = scratch;
        d
    }

    fn decide(&mut self, i: usize, t: f64, on_stage: bool) -> Decision {
        self.decide_on(i, t, on_stage, false)
    }

    /// The acceleration vehicle `i` flies for decision `d` at `t` in state
    /// `state` (RK4): the demand, or the guidance when idle, plus its
    /// manoeuvre, held to its limits.
    fn resolve(&self, i: usize, d: &Decision, t: f64, state: &Body) -> Saturated {
        let v = &self.vehicles[i];
        let vel = state.velocity;
        let recorded = matches!(v.guidance.route, Route::Recording(_));
        let track = |w: DVec3| {
            let a = (w - vel) / v.tracking_time;
            if recorded {
                a + v.guidance.route.preferred(t, state.position).1
            } else {
                a
            }
        };
        let method = match d.demand {
            Demand::Idle => match v.guidance.when_idle {
                WhenIdle::Hold => None,
                WhenIdle::Track => Some(track(v.guidance.route.preferred(t, state.position).0)),
                WhenIdle::Rejoin => {
                    let (w, ff) = v.guidance.route.preferred(t, state.position);
                    match v.guidance.route.reference_position(t) {
                        Some(p_ref) => {
                            let tau = v.tracking_time;
                            let e = p_ref - state.position;
                            let along = match w.try_normalize() {
                                Some(u) => u * e.dot(u),
                                None => DVec3::ZERO,
                            };
                            Some(ff + (w - vel) * (2.0 / tau) + (e - along) / (tau * tau))
                        }
                        None => Some(track(w)),
                    }
                }
            },
            Demand::Acceleration(a) => Some(a),
            Demand::Velocity(w) => Some(track(w)),
        };
        let a = match (method, &v.guidance.manoeuvre) {
            (None, None) => return UNSATURATED,
            (Some(a), None) => a,
            (None, Some(m)) => m.acceleration(t, vel),
            (Some(a), Some(m)) => m.acceleration(t, vel) + finite_or_zero(a),
        };
        let a = finite_or_zero(a);
        match &v.limits {
            None => Saturated {
                acceleration: a,
                ..UNSATURATED
            },
            Some(l) => {
                if a == DVec3::ZERO {
                    Saturated {
                        acceleration: a,
                        ..UNSATURATED
                    }
                } else {
                    saturate(l, vel, a)
                }
            }
        }
    }

    fn pin_recorded(&mut self, t: f64) {
        for (i, v) in self.vehicles.iter().enumerate() {
            if v.pinned {
                if let Route::Recording(track) = &v.guidance.route {
                    let (p, w, _) = track.at(t);
                    self.states[i].position = p;
                    self.states[i].velocity = w;
                }
            }
        }
    }

    fn step_rk4<O: Observer<C>>(&mut self, max_steps: u64, observer: &mut O) -> u64 {
        let dt = self.config.dt;
        let n = self.states.len();
        let t = self.time();
        self.sense();
        for i in 0..n {
            if let Schedule::Sampled { every, latency } = self.vehicles[i].schedule {
                if self.step % every == 0 {
                    let d = self.decide_on(i, t, false, true);
                    let due = self.step + latency;
                    self.vehicles[i].delay.push_back((due, d));
                }
                let v = &mut self.vehicles[i];
                while let Some(&(due, d)) = v.delay.front() {
                    if due > self.step {
                        break;
                    }
                    v.held = d;
                    v.delay.pop_front();
                }
            }
        }
        let mut alerted = std::mem::take(&mut self.alerted);
        alerted.clear();
        alerted.resize(n, false);
        // The first stage: the step's decisions, committed and observed. A
        // vehicle that senses the truth decides here what it decided at
        // the end of the long step that led here, on the same states at the
        // same instant with the same memory (decisions are pure): that
        // decision, committed.
        let ends = self.ends_at.take() == Some(self.step)
            && self.ends_states.len() == n
            && self.ends_states.iter().zip(&self.states).all(|(a, b)| {
                same_bits(a.position, b.position) && same_bits(a.velocity, b.velocity)
            });
        for i in 0..n {
            let d = match self.vehicles[i].schedule {
                Schedule::EveryStage if ends && self.senses_truth(i) => {
                    let d = self.ends[i];
                    self.decide_or_commit(i, t, false, true, Some(d))
                }
                Schedule::EveryStage => self.decide_on(i, t, false, true),
                Schedule::Sampled { .. } => self.vehicles[i].held,
            };
            let flown = self.resolve(i, &d, t, &self.states[i]);
            alerted[i] |= d.active;
            self.k_pos[0][i] = self.states[i].velocity;
            self.k_vel[0][i] = flown.acceleration;
            self.k_u2[0][i] = d.rate * d.rate;
            self.k_a2[0][i] = flown.acceleration.length_squared();
            self.decisions[i] = d;
            self.flown[i] = flown;
        }
        // The idle slacks asked at the end of that long step stand for this
        // start too (the same states, instant and memory; an idle decision
        // leaves a controller's memory as it was).
        self.start_slack.clear();
        self.start_slack.resize(n, f64::NAN);
        if ends && self.ends_slack.len() == n {
            for i in 0..n {
                if self.senses_truth(i) {
                    self.start_slack[i] = self.ends_slack[i];
                }
            }
        }
        if self.config.coast && max_steps > 1 {
            let k = self.coast_steps(max_steps);
            if k >= 1 {
                self.alerted = alerted;
                self.coast(k);
                return k;
            }
        }
        self.observe_step();
        observer.on_step(self);
        // The other three stages over m steps of dt: m = 1 unless adaptive
        // stepping accepts a longer step.
        // A step that starts with a vehicle accelerating is held to
        // `max_steps`; one that starts along straight lines may reach
        // `max_straight_steps`, and is held to `max_steps` below if a
        // vehicle accelerates in it after all.
        let straight_start = self.k_vel[0].iter().all(|a| *a == DVec3::ZERO);
        let mut m = match self.config.adaptive {
            Some(a) if max_steps > 1 && self.macro_cooldown == 0 => {
                let cap = if straight_start {
                    a.max_straight_steps.max(a.max_steps)
                } else {
                    a.max_steps
                };
                self.macro_steps.min(cap).min(self.macro_limit(max_steps))
            }
            _ => 1,
        };
        self.macro_cooldown = self.macro_cooldown.saturating_sub(1);
        // Along straight lines, a long step is sized by the idle slack of
        // the vehicles it would watch (at most the least of them, so that it
        // is covered from its start), and their decisions at the stages
        // inside are presumed to be the first stage's: the judgement at the
        // step's end that lets the watch skip the half steps vouches for
        // them, or the step is evaluated in full. A slack shorter than two
        // steps of dt leaves the step as it is (watched inside).
        let mut presume = false;
        if m > 1
            && self.config.adaptive.is_some_and(|a| a.watch_within_slack)
            && self.k_vel[0].iter().all(|a| *a == DVec3::ZERO)
        {
            let (mut least, mut any) = (f64::INFINITY, false);
            for i in 0..n {
                if self.watchable(i) {
                    any = true;
                    least = least.min(self.start_slack_of(i, t));
                }
            }
            if any && least >= 2.0 * dt {
                if least.is_finite() {
                    m = m.min((least / dt) as u64);
                }
                presume = true;
            }
        }
        if m > 1 {
            self.alerted0.clone_from(&alerted);
        }
        loop {
            let h = m as f64 * dt;
            if m == 1 {
                self.later_stages(t, h, &mut alerted, false, false);
                break;
            }
            let adaptive = self.config.adaptive.unwrap_or(Adaptive {
                tolerance: 0.0,
                max_steps: 1,
                max_straight_steps: 1,
                watch_within_slack: false,
            });
            let accelerating_most = adaptive.max_steps.max(1);
            let tol = adaptive.tolerance;
            let most = adaptive.max_straight_steps.max(accelerating_most);
            let error = if self.later_stages(t, h, &mut alerted, true, presume) {
                self.macro_error(t, m, presume)
            } else {
                Err(Shortened::ModeChanges)
            };
            match error {
                Ok(e) if e <= tol && (self.macro_straight || m <= accelerating_most) => {
                    self.macro_steps = steps_after(m, e, tol, most);
                    break;
                }
                // A vehicle accelerates in a step longer than such a step
                // may be.
                Ok(e) if e <= tol => m = accelerating_most,
                // Too long for the tolerance (an estimate above zero: a
                // vehicle accelerates).
                Ok(e) => m = scaled_steps(m, e, tol, accelerating_most).min(m - 1),
                // A mode changes inside.
                Err(Shortened::ModeChanges) => m /= 2,
                // The presumed stages are not vouched for: the same step,
                // evaluated.
                Err(Shortened::NotVouched) => {
                    presume = false;
                    alerted.clone_from(&self.alerted0);
                    continue;
                }
            }
            alerted.clone_from(&self.alerted0);
            self.macro_steps = m.max(1);
            if m <= 1 {
                // Where modes switch, try again only after a few steps.
                m = 1;
                self.macro_steps = 2;
                self.macro_cooldown = 8;
            }
        }
        let h = m as f64 * dt;
        if m > 1 {
            self.macro_start.clone_from(&self.states);
        }
        let mut r0 = std::mem::take(&mut self.r0);
        pair_offsets(&self.pairs, &self.states, &mut r0);
        for i in 0..n {
            let w =
                |k: &[Vec<DVec3>; 4]| (k[0][i] + (k[1][i] + k[2][i]) * 2.0 + k[3][i]) * (h / 6.0);
            let ws =
                |k: &[Vec<f64>; 4]| (k[0][i] + 2.0 * (k[1][i] + k[2][i]) + k[3][i]) * (h / 6.0);
            let dp = w(&self.k_pos);
            let dv = w(&self.k_vel);
            let v = &mut self.vehicles[i];
            self.states[i].position += dp;
            self.states[i].velocity += dv;
            v.record.control_cost += ws(&self.k_u2);
            v.record.accel_cost += ws(&self.k_a2);
            if self.flown[i].is_saturated() {
                v.record.saturated_steps += m;
            }
            if self.decisions[i].status == Some(CommandStatus::GeometryLimited) {
                v.record.geometry_limited_steps += m;
            }
            if let Some(l) = &v.limits {
                let vel = self.states[i].velocity;
                let p = l.project_velocity(vel);
                if p != vel {
                    v.record.max_envelope_correction =
                        v.record.max_envelope_correction.max((p - vel).length());
                    self.states[i].velocity = p;
                }
            }
            if alerted[i] {
                v.record.alerted = true;
                v.pinned = false;
            }
        }
        self.alerted = alerted;
        self.grid_current = false;
        self.step += m;
        let t1 = self.time();
        self.pin_recorded(t1);
        if m == 1 || self.macro_straight {
            // Along straight lines the separation's minimum over the step
            // is that of one segment, and the headings do not turn: as a
            // coast follows them.
            self.after_step(&r0, t, h);
        } else {
            self.after_long_step(&mut r0, t, m);
        }
        self.r0 = r0;
        m
    }

    /// RK4's stages 2–4 over a step of `h` from the first stage's slopes;
    /// with `same_mode`, false as soon as a decision leaves the first
    /// stage's mode; with `presume`, the vehicles a long step would watch
    /// keep their first stage's decision instead of deciding
    /// ([`Adaptive`]: their judgement at the step's ends vouches for it in
    /// [`Engine::macro_error`]).
    fn later_stages(
        &mut self,
        t: f64,
        h: f64,
        alerted: &mut [bool],
        same_mode: bool,
        presume: bool,
    ) -> bool {
        const C: [f64; 4] = [0.0, 0.5, 0.5, 1.0];
        let n = self.states.len();
        for s in 1..4 {
            let ts = t + C[s] * h;
            // Stage 3 sits where stage 2 does, at the same instant, when
            // every vehicle's second slopes are its first to the bit (no one
            // accelerates at the first two stages): the same states, the
            // same perception, the same (pure) decisions — its slopes are
            // stage 2's.
            if s == 2
                && (0..n).all(|i| {
                    same_bits(self.k_pos[1][i], self.k_pos[0][i])
                        && same_bits(self.k_vel[1][i], self.k_vel[0][i])
                })
            {
                let [_, k1, k2, _] = &mut self.k_pos;
                k2.clone_from(k1);
                let [_, k1, k2, _] = &mut self.k_vel;
                k2.clone_from(k1);
                let [_, k1, k2, _] = &mut self.k_u2;
                k2.clone_from(k1);
                let [_, k1, k2, _] = &mut self.k_a2;
                k2.clone_from(k1);
                continue;
            }
            for i in 0..n {
                let b = self.states[i];
                self.stage[i] = Body {
                    position: b.position + self.k_pos[s - 1][i] * (h * C[s]),
                    velocity: b.velocity + self.k_vel[s - 1][i] * (h * C[s]),
                    radius: b.radius,
                };
            }
            for i in 0..n {
                let d = match self.vehicles[i].schedule {
                    Schedule::EveryStage if presume && self.watchable(i) => self.decisions[i],
                    Schedule::EveryStage => self.decide_on(i, ts, true, false),
                    Schedule::Sampled { .. } => self.vehicles[i].held,
                };
                // By reference: a copy of the body read back field by field
                // stalls on store forwarding.
                let flown = self.resolve(i, &d, ts, &self.stage[i]);
                if same_mode && !self.keeps_mode(i, &d, &flown) {
                    return false;
                }
                alerted[i] |= d.active;
                self.k_pos[s][i] = self.stage[i].velocity;
                self.k_vel[s][i] = flown.acceleration;
                self.k_u2[s][i] = d.rate * d.rate;
                self.k_a2[s][i] = flown.acceleration.length_squared();
            }
        }
        true
    }

    /// Decision `d` flown as `flown` has the mode of vehicle `i`'s first
    /// stage.
    fn keeps_mode(&self, i: usize, d: &Decision, flown: &Saturated) -> bool {
        self.keeps_mode_of(i, d) && flown.flags == self.flown[i].flags
    }

    /// Decision `d` has the mode of vehicle `i`'s first-stage decision.
    fn keeps_mode_of(&self, i: usize, d: &Decision) -> bool {
        let d0 = &self.decisions[i];
        d.active == d0.active
            && d.target == d0.target
            && d.status == d0.status
            && d.memo == d0.memo
            && std::mem::discriminant(&d.demand) == std::mem::discriminant(&d0.demand)
    }

    /// The error estimate of the step of `m` steps of dt whose stages are
    /// in place (the largest over the vehicles, m and m/s), or why it is
    /// shortened: its end or an idle controller inside changes a mode, or
    /// its end leaves an envelope ([`Adaptive`]); or, with `presumed` (the
    /// idle vehicles' stage decisions taken as their first), the step is not
    /// straight or their judgement at its ends does not cover it.
    fn macro_error(&mut self, t: f64, m: u64, presumed: bool) -> Result<f64, Shortened> {
        self.macro_straight = false;
        let n = self.states.len();
        let dt = self.config.dt;
        let h = m as f64 * dt;
        let t_end = t + h;
        self.ends_at = None;
        self.ends.resize(n, Decision::IDLE);
        for i in 0..n {
            let w =
                |k: &[Vec<DVec3>; 4]| (k[0][i] + (k[1][i] + k[2][i]) * 2.0 + k[3][i]) * (h / 6.0);
            let b = self.states[i];
            let end = Body {
                position: b.position + w(&self.k_pos),
                velocity: b.velocity + w(&self.k_vel),
                radius: b.radius,
            };
            if let Some(l) = &self.vehicles[i].limits {
                if l.project_velocity(end.velocity) != end.velocity {
                    return Err(Shortened::ModeChanges);
                }
            }
            self.stage[i] = end;
        }
        let mut err: f64 = 0.0;
        // Every vehicle unaccelerated at every stage and at the end: the
        // step flies straight lines.
        let mut straight = self
            .k_vel
            .iter()
            .all(|k| k.iter().all(|a| *a == DVec3::ZERO));
        for i in 0..n {
            let d = match self.vehicles[i].schedule {
                Schedule::EveryStage => self.decide_on(i, t_end, true, false),
                Schedule::Sampled { .. } => self.vehicles[i].held,
            };
            self.ends[i] = d;
            let flown = self.resolve(i, &d, t_end, &self.stage[i]);
            if !self.keeps_mode(i, &d, &flown) {
                return Err(Shortened::ModeChanges);
            }
            straight &= flown.acceleration == DVec3::ZERO;
            let e_pos = (self.stage[i].velocity - self.k_pos[3][i]).length() * (h / 6.0);
            let e_vel = (flown.acceleration - self.k_vel[3][i]).length() * (h / 6.0);
            err = err.max(e_pos).max(e_vel);
        }
        if !err.is_finite() {
            return Err(Shortened::ModeChanges);
        }
        if presumed && !straight {
            return Err(Shortened::NotVouched);
        }
        self.ends_states.clone_from(&self.stage);
        self.ends_slack.clear();
        self.ends_slack.resize(n, f64::NAN);
        // An idle controller's activation is latched where it is committed:
        // it is looked for at every half step inside, where fixed steps
        // would evaluate it, on the cubic through the ends.
        if (0..n).any(|i| self.watchable(i)) {
            // A vehicle whose controller judges that it stays idle over the
            // whole step (`slack_covers`) is not watched inside.
            let mut watched = std::mem::take(&mut self.watched);
            watched.clear();
            let within_slack = self.config.adaptive.is_some_and(|a| a.watch_within_slack);
            for i in 0..n {
                let w =
                    self.watchable(i) && !(within_slack && self.slack_covers(i, t, h, straight));
                watched.push(w);
            }
            if presumed && watched.contains(&true) {
                self.watched = watched;
                return Err(Shortened::NotVouched);
            }
            let mut end = std::mem::take(&mut self.macro_start);
            end.clone_from(&self.stage);
            let mut same = true;
            // Nothing watched: no half step to place the vehicles at.
            let halves = if watched.contains(&true) { 2 * m } else { 1 };
            'inside: for j in 1..halves {
                let s = j as f64 / (2 * m) as f64;
                for i in 0..n {
                    let (p, v) = hermite(&self.states[i], &end[i], h, s);
                    self.stage[i].position = p;
                    self.stage[i].velocity = v;
                }
                for i in 0..n {
                    if watched[i] && !self.stays_idle(i, t + j as f64 * (0.5 * dt)) {
                        same = false;
                        break 'inside;
                    }
                }
            }
            self.macro_start = end;
            self.watched = watched;
            if !same {
                return Err(Shortened::ModeChanges);
            }
        }
        self.macro_straight = straight;
        // The end's decisions stand for the next step's first where the end
        // is that step's instant to the bit.
        if t_end.to_bits() == self.time_at(self.step + m).to_bits() {
            self.ends_at = Some(self.step + m);
        }
        Ok(err)
    }

    /// Vehicle `i` is one a long step watches inside unless its slack
    /// covers the step: evaluated at every stage, idle at the first, not
    /// inert.
    fn watchable(&self, i: usize) -> bool {
        let v = &self.vehicles[i];
        matches!(v.schedule, Schedule::EveryStage)
            && !self.decisions[i].active
            && !v.controller.is_inert()
    }

    /// Vehicle `i`'s idle slack at the step's start `t` (on the step-start
    /// states), asked once per step.
    fn start_slack_of(&mut self, i: usize, t: f64) -> f64 {
        if self.start_slack[i].is_nan() {
            self.start_slack[i] = self.idle_slack(i, t, false);
        }
        self.start_slack[i]
    }

    /// `f` of vehicle `i`'s controller and what it perceives at `t` on the
    /// stage states (`on_stage`) or the step-start states.
    fn viewed<R>(
        &mut self,
        i: usize,
        t: f64,
        on_stage: bool,
        f: impl FnOnce(&C, &View<'_>) -> R,
    ) -> R {
        let mut scratch = std::mem::take(&mut self.scratch);
        self.perceive_for(i, t, on_stage, &mut scratch);
        let state = if on_stage {
            &self.stage[i]
        } else {
            &self.states[i]
        };
        let v = &self.vehicles[i];
        let view = view_of(
            &v.guidance,
            v.tracking_time,
            v.limits.as_ref(),
            (i, t, self.config.dt),
            state,
            &scratch,
        );
        let r = f(&v.controller, &view);
        self.scratch = scratch;
        r
    }

    /// Vehicle `i`'s [`Controller::idle_slack`] at `t`, on the stage states
    /// (`on_stage`) or the step-start states.
    fn idle_slack(&mut self, i: usize, t: f64, on_stage: bool) -> f64 {
        self.viewed(i, t, on_stage, |c, view| c.idle_slack(view))
    }

    /// Vehicle `i`'s controller judges that it stays idle over the step of
    /// `h` from `t` (the end's states on the stage): its slack at the start
    /// covers the step, and its slack at the end is still at least what
    /// the start's falls to at the rate of straight lines, h/2 (the robust
    /// law's slack is half the time it has in hand, which falls at 1 s/s
    /// there: [`Controller::idle_slack`]). Along `straight` lines by
    /// [`Controller::idle_slack`] (the end's slack kept for the next
    /// step's start), by [`Controller::idle_slack_accelerating`] otherwise.
    fn slack_covers(&mut self, i: usize, t: f64, h: f64, straight: bool) -> bool {
        let t_end = t + h;
        if straight {
            let end = self.idle_slack(i, t_end, true);
            self.ends_slack[i] = end;
            return end >= 0.5 * h && self.start_slack_of(i, t) >= h;
        }
        let slack = |c: &C, view: &View<'_>| c.idle_slack_accelerating(view);
        self.viewed(i, t_end, true, slack) >= 0.5 * h && self.viewed(i, t, false, slack) >= h
    }

    /// Vehicle `i`, idle at the step's start, decides idle at `t` on the
    /// stage states: [`Controller::certainly_idle`], or its decision.
    fn stays_idle(&mut self, i: usize, t: f64) -> bool {
        let decided = self.viewed(i, t, true, |c, view| {
            (!c.certainly_idle(view)).then(|| c.decide(view))
        });
        decided.is_none_or(|d| self.keeps_mode_of(i, &d))
    }

    /// The most steps of dt the next step may span without reaching an
    /// event ([`Adaptive`]).
    fn macro_limit(&self, max_steps: u64) -> u64 {
        let dt = self.config.dt;
        let t = self.time();
        let mut limit = max_steps;
        for v in &self.vehicles {
            if v.pinned || matches!(v.guidance.route, Route::Recording(_)) {
                return 1;
            }
            if let Schedule::Sampled { every, .. } = v.schedule {
                let next = (self.step / every + 1) * every;
                limit = limit.min(next - self.step);
                if let Some(&(due, _)) = v.delay.front() {
                    limit = limit.min(due.saturating_sub(self.step).max(1));
                }
            }
            if v.onboard.as_ref().is_some_and(|o| !o.spec().is_ideal()) {
                let next = next_sensor_event(self.step, v.sensor_every, v.sensor_latency);
                limit = limit.min(next.saturating_sub(self.step).max(1));
            }
            if let Some(m) = &v.guidance.manoeuvre {
                if m.start > t {
                    // Every stage before the start (the step that holds it
                    // is a fixed one), even when it falls on a step's end.
                    let k = ((m.start - t) / dt).ceil() - 1.0;
                    limit = limit.min((k as u64).max(1));
                }
            }
        }
        limit.max(1)
    }

    /// The separation and headings over a long step of `m` steps of dt just
    /// taken (from the states in `macro_start`), followed over each dt
    /// along the cubic through its ends ([`Adaptive`]); a step along
    /// straight lines is followed as one segment instead.
    fn after_long_step(&mut self, r0: &mut Vec<DVec3>, t: f64, m: u64) {
        let dt = self.config.dt;
        let h = m as f64 * dt;
        // The end is set aside in a buffer kept from step to step, and the
        // states inside are written over the end's own vector.
        let mut end = std::mem::take(&mut self.macro_end);
        end.clone_from(&self.states);
        // Where every pair closes in at every chord, or stays beyond its
        // closest approach at every one, the chords before the last change
        // nothing (`pair_pass`): only the headings are followed over them.
        let skip = self.chords_decided(&end, t, h, m);
        let mut at = std::mem::take(&mut self.states);
        for j in 1..=m {
            let pairs_here = !skip || j + 1 >= m;
            if j == m {
                at.clone_from(&end);
            } else {
                let s = j as f64 / m as f64;
                for (i, ((a, b0), b1)) in at.iter_mut().zip(&self.macro_start).zip(&end).enumerate()
                {
                    if pairs_here || self.vehicles[i].record_heading {
                        let (p, v) = hermite(b0, b1, h, s);
                        a.position = p;
                        a.velocity = v;
                    }
                }
            }
            self.states = std::mem::take(&mut at);
            if pairs_here && !(skip && j + 1 == m) {
                self.follow_step(r0, t + (j - 1) as f64 * dt, dt, None);
            } else {
                self.record_headings(None);
            }
            if pairs_here {
                // The next step's offsets in a pass of their own: written
                // in the loop that follows the pairs, each went through the
                // stack in pieces and was read back whole (a stall on
                // store forwarding, a third of that loop's time).
                pair_offsets(&self.pairs, &self.states, r0);
            }
            at = std::mem::take(&mut self.states);
        }
        self.states = at;
        self.macro_end = end;
        self.write_closest();
    }

    /// True when every pair either closes in at every chord of the long
    /// step from `macro_start` to `end` (`h` in `m` chords of dt, from `t`)
    /// or stays beyond its closest approach so far at every one
    /// ([`pair_pass`]): the chords before the last then change no pair's
    /// closest approach, and the last decides it.
    fn chords_decided(&self, end: &[Body], t: f64, h: f64, m: u64) -> bool {
        self.pairs.iter().enumerate().all(|(k, p)| {
            let (vi, vj) = (&self.vehicles[p.i], &self.vehicles[p.j]);
            if !(present(vi, t) && present(vj, t) && present(vi, t + h) && present(vj, t + h)) {
                return false;
            }
            let held = self.closest.get(k).map_or(f64::INFINITY, |c| c.0);
            let m2 = (p.min_separation * p.min_separation).min(held);
            let (a0, b0) = (&self.macro_start[p.i], &self.macro_start[p.j]);
            let (a1, b1) = (&end[p.i], &end[p.j]);
            let scale = [a0, b0, a1, b1].iter().map(|b| b.position.length()).sum();
            let pass = pair_pass(
                a0.position - b0.position,
                a1.position - b1.position,
                a0.velocity - b0.velocity,
                a1.velocity - b1.velocity,
                h,
                m,
                m2,
                scale,
            );
            pass != PairPass::Near
        })
    }

    /// Separation along the step just taken (from the relative positions
    /// `r0` at its start), headings.
    fn after_step(&mut self, r0: &[DVec3], t: f64, h: f64) {
        self.follow_step(r0, t, h, None);
        self.write_closest();
    }

    /// [`Engine::after_step`] with the pairs' new closest approaches held
    /// as squared distances ([`Engine::write_closest`] takes their roots):
    /// a run of steps that close in on each other takes one root, not one
    /// per step. The headings are those of every vehicle, or of `turning`
    /// alone (the others' velocities unchanged since their last heading).
    fn follow_step(&mut self, r0: &[DVec3], t: f64, h: f64, turning: Option<&[usize]>) {
        let t1 = t + h;
        self.closest
            .resize(self.pairs.len(), (f64::INFINITY, f64::NAN));
        for (k, p) in self.pairs.iter().enumerate() {
            let r1 = self.states[p.i].position - self.states[p.j].position;
            let r = r0[k];
            let (vi, vj) = (&self.vehicles[p.i], &self.vehicles[p.j]);
            if !(present(vi, t) && present(vj, t) && present(vi, t1) && present(vj, t1)) {
                continue;
            }
            let held = &mut self.closest[k];
            let m2 = (p.min_separation * p.min_separation).min(held.0);
            // The step comes no nearer than |r0| − |r1 − r0|, and
            // |r0|² > 2·(m² + |r1 − r0|²) makes that more than the minimum
            // m so far (with a margin over rounding): it stands.
            if r.length_squared() > 2.0 * (m2 + (r1 - r).length_squared()) * (1.0 + 1e-9) {
                continue;
            }
            let (d2, s) = segment_min2(r, r1);
            if d2 < m2 {
                *held = (d2, t + s * h);
            }
        }
        self.record_headings(turning);
    }

    /// The headings of every vehicle, or of `turning` alone, into their
    /// records.
    fn record_headings(&mut self, turning: Option<&[usize]>) {
        match turning {
            None => (0..self.vehicles.len()).for_each(|i| self.record_heading(i)),
            Some(ids) => ids.iter().for_each(|&i| self.record_heading(i)),
        }
    }

    /// The least [`steps_beyond`] over the pairs, from their offsets `r0`
    /// now and their closest approaches so far: steps over which
    /// [`Engine::follow_step`] would find nothing new.
    fn steps_apart(&self, r0: &[DVec3], reach: f64) -> u64 {
        let mut steps = u64::MAX;
        for (p, (r, held)) in self.pairs.iter().zip(r0.iter().zip(&self.closest)) {
            let m2 = (p.min_separation * p.min_separation).min(held.0);
            steps = steps.min(steps_beyond(*r, m2, reach));
            if steps == 0 {
                break;
            }
        }
        steps
    }

    /// Steps of dt, at most `most`, over which every pair either stays
    /// beyond its closest approach so far ([`steps_beyond`]) or closes in
    /// at every step and is still closing at each one's end
    /// ([`steps_closing`]), from its offset `r0` and relative velocity now,
    /// each offset moving by at most `reach` a step and each relative
    /// velocity changing by at most `accel` (m/s²): the steps before the
    /// last of them change no pair's closest approach, which the last
    /// decides. 1 or 0 where nothing is certain.
    fn steps_decided(&self, r0: &[DVec3], reach: f64, accel: f64, most: u64) -> u64 {
        let dt = self.config.dt;
        let mut steps = most;
        for (p, (r, held)) in self.pairs.iter().zip(r0.iter().zip(&self.closest)) {
            let m2 = (p.min_separation * p.min_separation).min(held.0);
            let (a, b) = (&self.states[p.i], &self.states[p.j]);
            let w = a.velocity - b.velocity;
            let scale = a.position.length() + b.position.length() + most as f64 * reach;
            let closing = steps_closing(*r, w, reach, accel, dt, most, scale);
            let k = steps_beyond(*r, m2, reach).max(closing);
            steps = steps.min(k);
            if steps <= 1 {
                return 0;
            }
        }
        steps
    }

    /// Vehicle `i`'s heading now against its initial one, into its record.
    fn record_heading(&mut self, i: usize) {
        let v = &mut self.vehicles[i];
        if !v.record_heading {
            return;
        }
        let v0 = v.record.initial_velocity;
        let v1 = self.states[i].velocity;
        let (l0, l1) = (v.initial_speed, v1.length());
        if l0 > 0.0 && l1 > 0.0 {
            v.record.min_heading_cos = v.record.min_heading_cos.min(v1.dot(v0) / (l0 * l1));
        }
    }

    /// The closest approaches [`Engine::follow_step`] holds, written to the
    /// pairs' records.
    fn write_closest(&mut self) {
        for (p, held) in self.pairs.iter_mut().zip(&mut self.closest) {
            if held.0 < f64::INFINITY {
                let d = held.0.sqrt();
                if d < p.min_separation {
                    p.min_separation = d;
                    p.t_min_separation = held.1;
                }
                *held = (f64::INFINITY, f64::NAN);
            }
        }
    }

    /// Metrics at the step instant (before the step): separation at the
    /// instant, activation.
    fn observe_step(&mut self) {
        let t = self.time();
        for p in self.pairs.iter_mut() {
            if !(present(&self.vehicles[p.i], t) && present(&self.vehicles[p.j], t)) {
                continue;
            }
            let d = (self.states[p.i].position - self.states[p.j].position).length();
            if d < p.min_separation_at_steps {
                p.min_separation_at_steps = d;
                p.t_min_separation_at_steps = t;
            }
            if p.activation_time.is_none() {
                let (di, dj) = (&self.decisions[p.i], &self.decisions[p.j]);
                let acts = (di.rate > 0.0 && di.target == Some(p.j))
                    || (dj.rate > 0.0 && dj.target == Some(p.i));
                if acts {
                    p.activation_time = Some(t);
                }
            }
        }
    }

    /// Records the separation at the current instant (the last of a run).
    pub fn observe_final(&mut self) {
        self.evaluate_now();
        self.observe_step();
    }

    // ------------------------------------------------------------ coasting

    /// The manoeuvre vehicle `i` flies alone now, in closed form: idle,
    /// holding its velocity otherwise, its manoeuvre started and inside its
    /// limits from here on ([`manoeuvre_within`]).
    fn coasting_manoeuvre(&self, i: usize) -> Option<&Manoeuvre> {
        let v = &self.vehicles[i];
        let m = v.guidance.manoeuvre.as_ref()?;
        let idle = matches!(self.decisions[i].demand, Demand::Idle) && !self.decisions[i].active;
        let holds = v.guidance.when_idle == WhenIdle::Hold
            && !matches!(v.guidance.route, Route::Recording(_));
        let vel = self.states[i].velocity;
        let within = v
            .limits
            .as_ref()
            .is_none_or(|l| manoeuvre_within(l, m, vel));
        (idle && holds && m.start <= self.time() && m.is_analytic() && within).then_some(m)
    }

    /// Whole steps the vehicles may coast from now (0: integrate this one).
    fn coast_steps(&self, max_steps: u64) -> u64 {
        let n = self.states.len();
        let dt = self.config.dt;
        let t = self.time();
        // The largest relative acceleration of any pair while coasting.
        let mut accel = 0.0;
        for i in 0..n {
            // A sampled controller may coast while it holds an idle
            // decision with nothing in its delay line: its evaluations in
            // between would be the idle ones its quiet promises.
            let v = &self.vehicles[i];
            let sampled_busy = matches!(v.schedule, Schedule::Sampled { .. })
                && (!v.delay.is_empty() || v.held.active || !matches!(v.held.demand, Demand::Idle));
            if v.pinned || sampled_busy {
                return 0;
            }
            if self.flown[i].acceleration != DVec3::ZERO {
                match self.coasting_manoeuvre(i) {
                    Some(m) => accel += m.acceleration_bound(self.states[i].velocity),
                    None => return 0,
                }
            }
        }
        let mut t_free = (max_steps as f64) * dt;
        // Whole steps to the next sensor event: exact, so the coast may end
        // on it (the event happens at the start of that step).
        let mut to_event = max_steps;
        // A sensor with tracks or a delivery pending limits the coast to its
        // next event whatever the controllers say: when that leaves fewer
        // than two steps, nobody need be asked (perceiving with the
        // uncertainty and the robust law's wait cost as much as a step).
        for v in &self.vehicles {
            if let Some(o) = v.onboard.as_ref().filter(|o| !o.spec().is_ideal()) {
                let pending = v
                    .last_detection
                    .is_some_and(|d| self.step <= d + v.sensor_latency);
                if pending || o.has_tracks() {
                    let next = next_sensor_event(self.step, v.sensor_every, v.sensor_latency);
                    to_event = to_event.min(next - self.step);
                }
            }
        }
        if whole_steps(t_free, dt, to_event) == 0 {
            return 0;
        }
        let mut scratch = Vec::new();
        // Every controller certain to stay idle until what it perceives
        // changes (not for an estimated time only, `Quiet::For`).
        let mut certain = true;
        for i in 0..n {
            let v = &self.vehicles[i];
            if let Some(m) = &v.guidance.manoeuvre {
                if m.start > t {
                    t_free = t_free.min(m.start - t);
                }
            }
            let wants = v.controller.quiet_wants_uncertainty();
            Self::perceive_into(
                &self.vehicles,
                (i, &self.perception),
                t,
                &self.states,
                wants,
                &mut scratch,
            );
            let view = self.view(i, t, &self.states[i], &scratch);
            let quiet = if accel > 0.0 {
                v.controller.quiet_accelerating(&view, accel)
            } else {
                v.controller.quiet(&view)
            };
            match quiet {
                Quiet::No => return 0,
                Quiet::For(s) => {
                    t_free = t_free.min(s);
                    certain = false;
                }
                Quiet::UntilPerceptionChanges => {}
            }
            // Until what it perceives can change.
            let own = &self.states[i];
            match &v.onboard {
                None => {}
                Some(o) if o.spec().is_ideal() => {
                    let range = o.spec().range_m;
                    for (j, b) in self.states.iter().enumerate() {
                        if j != i && !scratch.iter().any(|p| p.id == j) {
                            t_free = t_free.min(entry_time_accelerating(
                                own.position - b.position,
                                own.velocity - b.velocity,
                                range,
                                dt,
                                accel,
                            ));
                        }
                    }
                    if !scratch.is_empty() {
                        // In range: the field of view may change with the
                        // geometry only if it is not all around.
                        if o.spec().fov_half_angle_deg < 180.0 {
                            return 0;
                        }
                    }
                }
                Some(o) => {
                    let pending = v
                        .last_detection
                        .is_some_and(|d| self.step <= d + v.sensor_latency);
                    if scratch.is_empty() && !pending && !o.has_tracks() {
                        let range = o.spec().range_m;
                        for (j, b) in self.states.iter().enumerate() {
                            if j != i {
                                t_free = t_free.min(entry_time_accelerating(
                                    own.position - b.position,
                                    own.velocity - b.velocity,
                                    range,
                                    dt,
                                    accel,
                                ));
                            }
                        }
                    } else {
                        let next = next_sensor_event(self.step, v.sensor_every, v.sensor_latency);
                        to_event = to_event.min(next - self.step);
                    }
                }
            }
        }
        if certain {
            whole_steps(t_free, dt, to_event)
        } else {
            // An estimated quiet time keeps its step of guard before the
            // event too (the robust law's slack can fall fast while the
            // intruder turns).
            whole_steps(t_free.min(to_event as f64 * dt), dt, max_steps)
        }
    }

    /// Flies `k` steps along the straight lines, and the manoeuvres of the
    /// vehicles flying one alone ([`Engine::coasting_manoeuvre`]) in closed
    /// form; with a manoeuvre the separation and the headings are followed
    /// over each of the `k` steps, as integrated steps follow them.
    fn coast(&mut self, k: u64) {
        let dt = self.config.dt;
        let h = k as f64 * dt;
        let t = self.time();
        let mut r0 = std::mem::take(&mut self.r0);
        pair_offsets(&self.pairs, &self.states, &mut r0);
        self.observe_step();
        let turning: Vec<(usize, Manoeuvre)> = (0..self.states.len())
            .filter(|&i| self.flown[i].acceleration != DVec3::ZERO)
            .filter_map(|i| self.coasting_manoeuvre(i).map(|m| (i, *m)))
            .collect();
        if turning.is_empty() {
            for s in self.states.iter_mut() {
                s.position += s.velocity * h;
            }
            self.after_step(&r0, t, h);
        } else {
            let start = self.states.clone();
            let ids: Vec<usize> = turning.iter().map(|(i, _)| *i).collect();
            // The closed form over one step, applied step after step.
            let mut turns: Vec<_> = turning
                .iter()
                .map(|(i, m)| (*i, m.over(dt), start[*i].position, start[*i].velocity))
                .collect();
            // The most a pair's offset moves in a step: the largest
            // relative speed at the start plus what the manoeuvres can add
            // over the coast (their accelerations' bound, as coast_steps
            // takes it).
            let accel: f64 = turning
                .iter()
                .map(|(i, m)| m.acceleration_bound(start[*i].velocity))
                .sum();
            let speed = self
                .pairs
                .iter()
                .map(|p| (start[p.i].velocity - start[p.j].velocity).length())
                .fold(0.0, f64::max);
            let reach = (speed + accel * h) * dt * (1.0 + 1e-9);
            self.closest
                .resize(self.pairs.len(), (f64::INFINITY, f64::NAN));
            // Steps up to this one need no following: every pair stays
            // beyond its closest approach so far.
            let mut apart_until = 0;
            // Steps before this one need no following either: every pair
            // closes in at each of them (or stays beyond), so the step at
            // it, followed, finds the least distance of them all.
            let mut closing_until = 0;
            for j in 1..=k {
                let hj = j as f64 * dt;
                for (s, b) in self.states.iter_mut().zip(&start) {
                    s.position = b.position + b.velocity * hj;
                }
                for (i, step, p, v) in turns.iter_mut() {
                    let (dp, w) = step.apply(*v);
                    *p += dp;
                    *v = w;
                    self.states[*i].position = *p;
                    self.states[*i].velocity = w;
                }
                // The others fly straight: their headings, taken at the
                // first step, stay as they are.
                let only = (j > 1).then_some(&ids[..]);
                if j <= apart_until || j < closing_until {
                    self.record_headings(only);
                } else {
                    self.follow_step(&r0, t + (j - 1) as f64 * dt, dt, only);
                }
                // The offsets at the start of a step that is followed.
                if j >= apart_until && j + 1 >= closing_until {
                    pair_offsets(&self.pairs, &self.states, &mut r0);
                    if j >= closing_until {
                        apart_until = j.saturating_add(self.steps_apart(&r0, reach));
                        if apart_until == j {
                            let closing = self.steps_decided(&r0, reach, accel, k - j);
                            closing_until = j + closing;
                        }
                    }
                }
            }
            if k < apart_until || k + 1 < closing_until {
                pair_offsets(&self.pairs, &self.states, &mut r0);
            }
            self.write_closest();
            for (i, m) in &turning {
                self.vehicles[*i].record.accel_cost += m.acceleration_cost(start[*i].velocity, h);
            }
        }
        self.r0 = r0;
        self.grid_current = false;
        self.step += k;
    }

    // ------------------------------------------------------------ explicit

    /// Every vehicle perceives the others in the order of `order` (each
    /// vehicle's index once) instead of in increasing index: the order of
    /// the intruders a controller is given, which decides the order of its
    /// sums and its ties. A caller that permutes the vehicles (a swarm
    /// re-ordered by position for locality) keeps every decision the same
    /// by giving their original order here. The lists are rebuilt in it
    /// at the next explicit step. Refused, and nothing changed, when
    /// `order` is not each index once.
    pub fn set_perception_order(&mut self, order: &[usize]) -> Result<(), NotAnOrder> {
        let n = self.vehicles.len();
        if order.len() != n {
            return Err(NotAnOrder);
        }
        let mut rank = vec![u32::MAX; n];
        for (k, &i) in order.iter().enumerate() {
            match rank.get_mut(i) {
                Some(r) if *r == u32::MAX => *r = k as u32,
                _ => return Err(NotAnOrder),
            }
        }
        if order.iter().enumerate().all(|(k, &i)| k == i) {
            self.perception.clear();
            self.perception_rank.clear();
        } else {
            self.perception = order.iter().map(|&i| i as u32).collect();
            self.perception_rank = rank;
        }
        self.neighbours.invalidate();
        Ok(())
    }

    /// Builds the uniform grid over the current positions (cells of at
    /// least the perception range plus the neighbour lists' skin,
    /// [`Neighbours::reach_for`]; no-op when already built for this state).
    pub fn ensure_grid(&mut self) {
        if !self.grid_current {
            let cell = if self.config.perception_range.is_finite() {
                Neighbours::reach_for(self.config.perception_range)
            } else {
                1.0
            };
            self.grid
                .rebuild_from(self.states.iter().map(|b| b.position), cell);
            self.grid_current = true;
        }
    }

    /// The grid over the current positions ([`Engine::ensure_grid`] first).
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// What the last explicit step perceived in the state it started from
    /// (nothing before the first, or without a finite perception range):
    /// the nearest pair within the range and the overlapping pairs, found
    /// by the step's own neighbour queries.
    pub fn crowding(&self) -> &Crowding {
        &self.crowding
    }

    fn step_explicit<O: Observer<C>>(&mut self, observer: &mut O) {
        let n = self.states.len();
        let t = self.time();
        let dt = self.config.dt;
        let range = self.config.perception_range;
        let use_grid = range.is_finite();
        // On one thread the pool only adds a hand-over per region.
        let parallel = n >= self.config.parallel_from && rayon::current_num_threads() > 1;
        // The neighbour lists, kept or rebuilt; where a crowd is too dense
        // for them (`Neighbours::rebuild` refuses), a query of the grid per
        // vehicle, which perceives the same.
        let lists = use_grid
            && (self
                .neighbours
                .is_valid_for(self.states.iter().map(|b| b.position), range)
                || (self.neighbours.may_rebuild() && {
                    self.ensure_grid();
                    self.neighbours.rebuild_in(
                        &self.grid,
                        self.states.iter().map(|b| b.position),
                        range,
                        parallel,
                        (!self.perception.is_empty()).then_some(&self.perception[..]),
                    )
                }));
        if use_grid && !lists {
            self.ensure_grid();
        }
        let mut out = std::mem::take(&mut self.explicit);
        let mut scratch = (
            std::mem::take(&mut self.scratch),
            std::mem::take(&mut self.ids),
        );
        let mut pieces = std::mem::take(&mut self.pieces);
        let this = &*self;
        let r2 = range * range;
        let decide_one = |i: usize, (scratch, ids): &mut Scratch, slot: &mut Explicit| {
            let own = &this.states[i];
            // The nearest neighbour's squared distance, and whether one
            // may overlap (a test a little wide: the overlaps are found
            // exactly afterwards).
            let mut closest = Closest {
                d2: f64::INFINITY,
                overlap: false,
            };
            let seen = if use_grid {
                // The others within range, in the perception order
                // (increasing id unless one was set): the neighbour list's
                // candidates (built in that order) cut to the range, which
                // is the grid's query — or that query itself, sorted into
                // that order. The scratch only grows: its first `kept`
                // entries are overwritten (`put_perceived`).
                let candidates = if lists {
                    this.neighbours.candidates(i)
                } else {
                    ids.clear();
                    this.grid.extend_within(own.position, range, ids);
                    ids.retain(|&j| j as usize != i);
                    if this.perception_rank.is_empty() {
                        ids.sort_unstable();
                    } else {
                        ids.sort_unstable_by_key(|&j| this.perception_rank[j as usize]);
                    }
                    &ids[..]
                };
                let mut kept = 0;
                for &j in candidates {
                    let b = &this.states[j as usize];
                    let d2 = (b.position - own.position).length_squared();
                    if d2 < r2 {
                        closest.d2 = closest.d2.min(d2);
                        let hit = own.radius + b.radius;
                        closest.overlap |= d2 < hit * hit * (1.0 + 1e-9);
                        put_perceived(scratch, kept, j as usize, b, None);
                        kept += 1;
                    }
                }
                &scratch[..kept]
            } else {
                Self::perceive_into(
                    &this.vehicles,
                    (i, &this.perception),
                    t,
                    &this.states,
                    false,
                    scratch,
                );
                &scratch[..]
            };
            let view = this.view(i, t, own, seen);
            // Written into the slot field by field: a result returned
            // whole was copied into it by a call of `memcpy` per vehicle.
            slot.decision = this.vehicles[i].controller.decide(&view);
            slot.velocity = this.explicit_velocity(i, &slot.decision, t);
            slot.preferred = view.preferred;
            slot.closest = closest;
        };
        // Written over the last step's (each result is built in its slot;
        // a collect into a new vector copied each one there). On all
        // threads, in pieces of consecutive vehicles (eight a thread, for
        // the pool to balance), each with a scratch of its own kept from
        // step to step.
        out.resize(n, Explicit::NONE);
        if parallel {
            let per = n.div_ceil(PIECES_PER_THREAD * rayon::current_num_threads());
            pieces.resize_with(n.div_ceil(per), Default::default);
            out.par_chunks_mut(per)
                .zip(pieces.par_iter_mut())
                .enumerate()
                .for_each(|(c, (slots, scratch))| {
                    for (k, o) in slots.iter_mut().enumerate() {
                        decide_one(c * per + k, scratch, o);
                    }
                });
        } else {
            out.iter_mut()
                .enumerate()
                .for_each(|(i, o)| decide_one(i, &mut scratch, o));
        }
        for (i, o) in out.iter().enumerate() {
            self.decisions[i] = o.decision;
        }
        if use_grid {
            self.record_crowding(&out, lists);
        }
        self.observe_step();
        observer.on_step(self);
        // Commit (controllers with memory), then integrate.
        {
            let states = &self.states;
            let vehicles = &mut self.vehicles;
            let commit = |(i, v): (usize, &mut Vehicle<C>)| {
                let view = view_preferring(
                    out[i].preferred,
                    v.tracking_time,
                    v.limits.as_ref(),
                    (i, t, dt),
                    &states[i],
                    &[],
                );
                v.controller.commit(&view, &out[i].decision);
                if out[i].decision.active {
                    v.record.alerted = true;
                }
            };
            if parallel {
                vehicles.par_iter_mut().enumerate().for_each(commit);
            } else {
                vehicles.iter_mut().enumerate().for_each(commit);
            }
        }
        let mut r0 = std::mem::take(&mut self.r0);
        pair_offsets(&self.pairs, &self.states, &mut r0);
        for (i, &Explicit { velocity: v, .. }) in out.iter().enumerate() {
            self.states[i].velocity = v;
            self.states[i].position += v * dt;
        }
        self.explicit = out;
        (self.scratch, self.ids) = scratch;
        self.pieces = pieces;
        self.grid_current = false;
        self.step += 1;
        self.after_step(&r0, t, dt);
        self.r0 = r0;
    }

    /// [`Engine::crowding`] of the current state from what each vehicle's
    /// perception found: the least distance, and the overlapping pairs,
    /// found again (exactly, through the neighbour lists cut to the range
    /// or the grid, as the perception was: `lists`) around the vehicles
    /// that may overlap.
    fn record_crowding(&mut self, out: &[Explicit], lists: bool) {
        let least = out
            .iter()
            .map(|o| o.closest.d2)
            .fold(f64::INFINITY, f64::min);
        let (states, neighbours, grid) = (&self.states, &self.neighbours, &self.grid);
        let range = self.config.perception_range;
        let r2 = range * range;
        let c = &mut self.crowding;
        c.nearest = least.sqrt();
        c.overlaps.clear();
        for (i, o) in out.iter().enumerate() {
            if !o.closest.overlap {
                continue;
            }
            let own = &states[i];
            let mut found = |j: usize, d2: f64| {
                let d = d2.sqrt();
                if j > i && d < own.radius + states[j].radius {
                    c.overlaps.push((i, j, d));
                }
            };
            if lists {
                for &j in neighbours.candidates(i) {
                    let j = j as usize;
                    let d2 = (states[j].position - own.position).length_squared();
                    if d2 < r2 {
                        found(j, d2);
                    }
                }
            } else {
                grid.for_each_within(own.position, range, |j, _, d2| found(j, d2));
            }
        }
        c.overlaps.sort_unstable_by_key(|&(i, j, _)| (i, j));
    }

    /// The new velocity of vehicle `i` under the explicit step.
    fn explicit_velocity(&self, i: usize, d: &Decision, t: f64) -> DVec3 {
        let veh = &self.vehicles[i];
        let own = &self.states[i];
        let v = own.velocity;
        let dt = self.config.dt;
        let (a_max, v_max) = match &veh.limits {
            Some(l) => (l.max_acceleration, l.max_speed),
            None => (f64::INFINITY, f64::INFINITY),
        };
        let track = |w: DVec3| {
            let k = (dt / veh.tracking_time).min(1.0);
            if k >= 1.0 && a_max == f64::INFINITY {
                // Velocity set directly (RVO2's agents).
                w
            } else {
                v + cap((w - v) * k, a_max * dt)
            }
        };
        let new_v = match d.demand {
            Demand::Idle => match veh.guidance.when_idle {
                WhenIdle::Hold => v,
                WhenIdle::Track | WhenIdle::Rejoin => {
                    track(veh.guidance.route.preferred(t, own.position).0)
                }
            },
            Demand::Acceleration(a) => v + cap(finite_or_zero(a), a_max) * dt,
            Demand::Velocity(w) => track(finite_or_zero(w)),
        };
        cap(new_v, v_max)
    }
}

/// Makes `out[k]` (k ≤ `out.len()`) vehicle `id` perceived as `body` with
/// `uncertainty`. An entry already there is overwritten field by field: a
/// whole `Perceived` is 224 bytes, most of them the covariance that ideal
/// sensing never has, and a push of one is a copy of all of them.
#[inline(always)]
fn put_perceived(
    out: &mut Vec<Perceived>,
    k: usize,
    id: usize,
    body: &Body,
    uncertainty: Option<crate::control::Uncertainty>,
) {
    // Without one, only the discriminant is written (an assignment of the
    // whole option copies its 160 bytes).
    put_perceived_with(out, k, id, body, |slot| match uncertainty {
        Some(u) => *slot = Some(u),
        None => *slot = None,
    });
}

/// [`put_perceived`] with the uncertainty written by `fill` into the
/// entry's own (`None` in a new entry).
#[inline(always)]
fn put_perceived_with(
    out: &mut Vec<Perceived>,
    k: usize,
    id: usize,
    body: &Body,
    fill: impl FnOnce(&mut Option<crate::control::Uncertainty>),
) {
    if let Some(p) = out.get_mut(k) {
        p.id = id;
        p.position = body.position;
        p.velocity = body.velocity;
        p.radius = body.radius;
        fill(&mut p.uncertainty);
    } else {
        let mut p = Perceived {
            id,
            position: body.position,
            velocity: body.velocity,
            radius: body.radius,
            uncertainty: None,
        };
        fill(&mut p.uncertainty);
        out.push(p);
    }
}

fn present<C>(v: &Vehicle<C>, t: f64) -> bool {
    match &v.guidance.route {
        Route::Recording(track) => t >= track.start() && t <= track.end(),
        _ => true,
    }
}

/// Time until a pair at relative position `r` closing with relative
/// velocity `v` comes within `range` (plus a guard of two steps of
/// travel); 0 when already inside, +∞ when it never does.
fn entry_time(r: DVec3, v: DVec3, range: f64, dt: f64) -> f64 {
    let v2 = v.length_squared();
    let guard = range + 2.0 * v2.sqrt() * dt;
    let r2 = r.length_squared();
    if r2 <= guard * guard {
        return 0.0;
    }
    let rv = r.dot(v);
    let disc = rv * rv - v2 * (r2 - guard * guard);
    if rv >= 0.0 || disc < 0.0 || v2 == 0.0 {
        f64::INFINITY
    } else {
        (-rv - disc.sqrt()) / v2
    }
}

/// A lower bound of the time until a pair at `r`, closing with `v`, its
/// relative acceleration at most `accel`, comes within `range` (plus the
/// guard of two steps): the distance falls at most as |v|·t + accel·t²/2.
/// [`entry_time`] when nothing accelerates.
fn entry_time_accelerating(r: DVec3, v: DVec3, range: f64, dt: f64, accel: f64) -> f64 {
    if !(accel > 0.0) {
        return entry_time(r, v, range, dt);
    }
    let s = v.length();
    let gap = r.length() - range - 2.0 * (s + accel * dt) * dt;
    if !(gap > 0.0) {
        return 0.0;
    }
    // The positive root of accel·t²/2 + s·t = gap, without cancellation.
    2.0 * gap / (s + (s * s + 2.0 * accel * gap).sqrt())
}

/// The next step after `step` at which a sensor of period `every` steps and
/// latency `latency` steps measures or delivers.
pub fn next_sensor_event(step: u64, every: u64, latency: u64) -> u64 {
    let e = every;
    let tick = (step / e + 1) * e;
    let off = latency % e;
    let base = step - step % e + off;
    let delivery = if base > step { base } else { base + e };
    tick.min(delivery)
}

/// The view of a vehicle with `guidance`, tracking time, limits, at
/// (index, time, dt), in `state`, perceiving `intruders`.
fn view_of<'a>(
    guidance: &Guidance,
    tracking_time: f64,
    limits: Option<&'a VehicleLimits>,
    (index, t, dt): (usize, f64, f64),
    state: &Body,
    intruders: &'a [Perceived],
) -> View<'a> {
    let preferred = guidance.route.preferred(t, state.position).0;
    view_preferring(
        preferred,
        tracking_time,
        limits,
        (index, t, dt),
        state,
        intruders,
    )
}

/// [`view_of`] with the route's preferred velocity already known.
fn view_preferring<'a>(
    preferred: DVec3,
    tracking_time: f64,
    limits: Option<&'a VehicleLimits>,
    (index, t, dt): (usize, f64, f64),
    state: &Body,
    intruders: &'a [Perceived],
) -> View<'a> {
    View {
        t,
        dt,
        index,
        position: state.position,
        velocity: state.velocity,
        radius: state.radius,
        intruders,
        preferred,
        tracking_time,
        limits,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    proptest::proptest! {
        /// Over the steps `steps_beyond` grants, an offset moved by any
        /// steps of at most `reach` — straight at the origin, or in random
        /// directions — never has a segment whose closest point
        /// (`segment_min2`, as the following computes it) comes within the
        /// minimum: skipping them leaves the record as it was.
        #[test]
        fn the_steps_beyond_the_minimum_never_reach_it(
            r in proptest::array::uniform3(-300.0f64..300.0),
            fraction in 0.0f64..1.0, reach in 0.001f64..5.0,
            straight in proptest::bool::ANY,
            dirs in proptest::collection::vec((proptest::array::uniform3(-1.0f64..1.0), 0.0f64..1.0), 64),
        ) {
            let r = DVec3::from_array(r);
            let m2 = (r.length() * fraction).powi(2);
            let n = steps_beyond(r, m2, reach).min(4000);
            let mut at = r;
            for k in 0..n {
                let step = if straight {
                    -r.normalize_or_zero() * reach
                } else {
                    let (d, scale) = dirs[k as usize % dirs.len()];
                    DVec3::from_array(d).normalize_or_zero() * (reach * scale)
                };
                let next = at + step;
                let (d2, _) = segment_min2(at, next);
                proptest::prop_assert!(d2 >= m2, "step {} of {}: {} < {}", k, n, d2, m2);
                at = next;
            }
        }
    }

    /// The chords of a pair's cubic over a long step, as
    /// [`Engine::after_long_step`] follows them: the other vehicle still
    /// at `o`, the first at `o` plus the pair's offset, each on its own
    /// cubic and the offsets taken between them (with their rounding).
    #[allow(clippy::too_many_arguments)]
    fn chords_of(
        o: DVec3,
        r0: DVec3,
        r1: DVec3,
        w0: DVec3,
        w1: DVec3,
        h: f64,
        m: u64,
    ) -> Vec<(f64, f64)> {
        let (a0, a1) = (Body::new(o + r0, w0, 0.5), Body::new(o + r1, w1, 0.5));
        let still = Body::new(o, DVec3::ZERO, 0.5);
        let at = |j: u64| {
            if j == m {
                a1.position - still.position
            } else {
                let s = j as f64 / m as f64;
                hermite(&a0, &a1, h, s).0 - hermite(&still, &still, h, s).0
            }
        };
        (1..=m).map(|j| segment_min2(at(j - 1), at(j))).collect()
    }

    proptest::prop_compose! {
        /// A pair about to close in or pass: where it is (up to 10,000 km
        /// from the origin, so that the offsets, taken between positions,
        /// carry their rounding), its offset (up to 300 m, or 3 m) and a
        /// relative velocity of up to 40 m/s toward it or across it.
        fn a_pair()(
            r in proptest::array::uniform3(-300.0f64..300.0),
            toward in -1.0f64..1.0, speed in 0.0f64..40.0,
            side in proptest::array::uniform3(-1.0f64..1.0),
            far_off in proptest::sample::select(vec![0.0, 1e3, 1e5, 1e7]),
            off in proptest::array::uniform3(-1.0f64..1.0),
            near in proptest::sample::select(vec![1.0, 0.01]),
        ) -> (DVec3, DVec3, DVec3) {
            let o = DVec3::from_array(off) * far_off;
            let r0 = DVec3::from_array(r) * near;
            let w0 = (-r0.normalize_or_zero() * toward + DVec3::from_array(side)) * speed;
            (o, r0, w0)
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(2000))]
        /// What `pair_pass` says of a long step holds of every chord the
        /// following would take: closing, each chord ends still closing
        /// (its least distance its end's) and nearer than the one before;
        /// apart, none comes within the closest approach so far. The
        /// relative velocity turns by up to a quarter turn a second, so
        /// that the three answers all come up.
        #[test]
        fn a_pair_pass_holds_at_every_chord(
            (o, r0, w0) in a_pair(),
            turn in proptest::array::uniform3(-10.0f64..10.0),
            wobble in proptest::array::uniform3(-0.05f64..0.05),
            m in 2u64..160, fraction in 0.0f64..1.2,
        ) {
            let h = m as f64 * 0.01;
            let w1 = w0 + DVec3::from_array(turn) * h;
            let r1 = r0 + (w0 + w1) * (0.5 * h) + DVec3::from_array(wobble) * h;
            let m2 = (r0.length() * fraction).powi(2);
            let chords = chords_of(o, r0, r1, w0, w1, h, m);
            // The offsets as the engine takes them, between the positions.
            let (r0, r1) = ((o + r0) - o, (o + r1) - o);
            let scale = 2.0 * (o.length() + r0.length().max(r1.length()));
            match pair_pass(r0, r1, w0, w1, h, m, m2, scale) {
                PairPass::Closing => {
                    let mut last = r0.length_squared();
                    for (j, &(d2, s)) in chords.iter().enumerate() {
                        proptest::prop_assert!(s == 1.0 && d2 < last, "chord {} of {}: {} at {} after {}", j + 1, m, d2, s, last);
                        last = d2;
                    }
                }
                PairPass::Apart => {
                    for (j, &(d2, _)) in chords.iter().enumerate() {
                        proptest::prop_assert!(d2 > m2, "chord {} of {}: {} within {}", j + 1, m, d2, m2);
                    }
                }
                PairPass::Near => {}
            }
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(2000))]
        /// An offset that `steps_closing` says closes for L steps does, at
        /// every one of them, along any path within its bounds: the
        /// relative velocity turned by up to `accel` at each step in any
        /// direction, or by all of it in one (linear between the steps),
        /// the offset moving by it.
        /// Each step ends still closing and nearer than the one before.
        #[test]
        fn the_steps_closing_close_at_every_step(
            (o, r0, w0) in a_pair(),
            accel in 0.0f64..8.0, most in 1u64..3000,
            pushes in proptest::collection::vec(proptest::array::uniform3(-1.0f64..1.0), 64),
            steady in proptest::bool::ANY,
        ) {
            let dt = 0.01;
            let reach = (w0.length() + accel * most as f64 * dt) * dt * (1.0 + 1e-9);
            let scale = 2.0 * o.length() + r0.length() + most as f64 * reach;
            let l = steps_closing(r0, w0, reach, accel, dt, most, scale);
            proptest::prop_assert!(l <= most);
            // The first vehicle at o + its offset, the other still at o:
            // the offsets as the engine takes them, with their rounding.
            let off_o = |x: DVec3| (o + x) - o;
            let (mut at, mut w) = (r0, w0);
            for n in 0..l {
                // A steady push (the whole bound, one way) or a new one
                // at every step.
                let push = if steady {
                    DVec3::from_array(pushes[0]).normalize_or_zero()
                } else {
                    DVec3::from_array(pushes[n as usize % pushes.len()]).clamp_length_max(1.0)
                };
                let w1 = w + push * (accel * dt);
                let next = at + (w + w1) * (0.5 * dt);
                let (a, b) = (off_o(at), off_o(next));
                let (d2, s) = segment_min2(a, b);
                proptest::prop_assert!(s == 1.0 && d2 < a.length_squared(), "step {} of {}: {} at {}", n + 1, l, d2, s);
                at = next;
                w = w1;
            }
        }
    }

    #[test]
    fn steps_closing_by_hand() {
        // 100 m out, closing head-on at 20 m/s, 0.2 m a step: straight on,
        // it closes for every step it has (reach no more than its own).
        let (r, w) = (DVec3::new(100.0, 0.0, 0.0), DVec3::new(-20.0, 0.0, 0.0));
        assert_eq!(steps_closing(r, w, 0.2, 0.0, 0.01, 400, 0.0), 400);
        // Turning at up to 5 m/s²: the bound r·w + |r|·A + D·(|w| + A) =
        // −2000 + 100·0.05·L + 0.2·L·(20 + 0.05·L) = −2000 + 9·L + 0.01·L²
        // (m²/s) stays negative up to L = 184.4.
        assert_eq!(steps_closing(r, w, 0.2, 5.0, 0.01, 400, 0.0), 184);
        // Abeam, or moving away: not closing.
        assert_eq!(
            steps_closing(r, DVec3::new(0.0, 20.0, 0.0), 0.2, 0.0, 0.01, 400, 0.0),
            0
        );
        assert_eq!(steps_closing(r, -w, 0.2, 0.0, 0.01, 400, 0.0), 0);
    }

    #[test]
    fn pair_passes_by_hand() {
        // 100 m apart, closing head-on at 20 m/s over 0.16 s in 16 chords:
        // 3.2 m nearer, every chord closing.
        let (r0, w) = (DVec3::new(100.0, 0.0, 0.0), DVec3::new(-20.0, 0.0, 0.0));
        let r1 = r0 + w * 0.16;
        assert_eq!(
            pair_pass(r0, r1, w, w, 0.16, 16, 0.0, 0.0),
            PairPass::Closing
        );
        // Passing abeam (closest point now) is neither, with the closest
        // approach so far at 99.5 m; 3.2 m of travel from 100 m out stays
        // beyond 90 m.
        let (r0, w) = (DVec3::new(0.0, 100.0, 0.0), DVec3::new(20.0, 0.0, 0.0));
        let r1 = r0 + w * 0.16;
        assert_eq!(
            pair_pass(r0, r1, w, w, 0.16, 16, 9900.0, 0.0),
            PairPass::Near
        );
        assert_eq!(
            pair_pass(r0, r1, w, w, 0.16, 16, 8100.0, 0.0),
            PairPass::Apart
        );
        // Not finite: every chord followed.
        let nan = DVec3::splat(f64::NAN);
        assert_eq!(
            pair_pass(r0, r1, nan, w, 0.16, 16, 0.0, 0.0),
            PairPass::Near
        );
    }

    #[test]
    fn steps_beyond_by_hand() {
        // 100 m out, the minimum 40 m, 1 m a step: 60 m of room less a
        // millionth of 40 m, so 59 whole steps (the 60th could end on the
        // minimum); 0.5 m a step, 119; at or inside the minimum, none.
        let r = DVec3::new(100.0, 0.0, 0.0);
        assert_eq!(steps_beyond(r, 1600.0, 1.0), 59);
        assert_eq!(steps_beyond(r, 1600.0, 0.5), 119);
        assert_eq!(steps_beyond(r, 10_000.0, 1.0), 0);
        assert_eq!(steps_beyond(r, f64::INFINITY, 1.0), 0);
        assert_eq!(steps_beyond(r, 1600.0, 0.0), u64::MAX);
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(2000))]
        /// The cap that skips the root well inside the limit gives the bits
        /// of the cap that always takes it: near the limit (within a few
        /// ulps of it), far inside and outside, at limits 0, ∞, negative
        /// and NaN.
        #[test]
        fn cap_without_a_root_is_the_cap(
            v in proptest::array::uniform3(-50.0f64..50.0),
            limit in proptest::prop_oneof![
                4 => 0.0f64..100.0,
                1 => proptest::sample::select(vec![0.0, f64::INFINITY, -1.0, f64::NAN]),
            ],
            near in proptest::prop_oneof![2 => proptest::strategy::Just(false), 1 => proptest::strategy::Just(true)],
            ulps in -4i64..4,
        ) {
            let always = |v: DVec3, limit: f64| {
                let l = v.length();
                if l > limit {
                    v * (limit / l)
                } else {
                    v
                }
            };
            let v = DVec3::from_array(v);
            // Scaled to a length a few ulps from the limit.
            let v = if near && limit > 0.0 && limit.is_finite() && v.length() > 0.0 {
                let l = f64::from_bits((limit.to_bits() as i64 + ulps) as u64);
                v * (l / v.length())
            } else {
                v
            };
            proptest::prop_assert_eq!(
                cap(v, limit).to_array().map(f64::to_bits),
                always(v, limit).to_array().map(f64::to_bits)
            );
        }
    }

    #[test]
    fn events_are_ticks_and_deliveries() {
        // 20 Hz at dt 0.01: every 5 steps, latency 5 steps.
        assert_eq!(next_sensor_event(0, 5, 5), 5);
        assert_eq!(next_sensor_event(7, 5, 5), 10);
        assert_eq!(next_sensor_event(0, 5, 7), 2);
        assert_eq!(next_sensor_event(2, 5, 7), 5);
        assert_eq!(next_sensor_event(5, 5, 7), 7);
    }

    #[test]
    fn entry_time_of_a_head_on_pair() {
        // 1000 m apart closing at 10 m/s, range 150: enters after 85 s less
        // the guard of two steps (0.2 m at dt 0.01).
        let t = entry_time(
            DVec3::new(0.0, -1000.0, 0.0),
            DVec3::new(0.0, 10.0, 0.0),
            150.0,
            0.01,
        );
        assert!((t - (850.0 - 0.2) / 10.0).abs() < 1e-9, "{t}");
        assert_eq!(
            entry_time(
                DVec3::new(0.0, -1000.0, 0.0),
                DVec3::new(0.0, -10.0, 0.0),
                150.0,
                0.01
            ),
            f64::INFINITY
        );
    }

    #[test]
    fn the_cubic_through_a_step_is_a_constant_acceleration_exactly() {
        // p = v0·t + a·t²/2 with v0 = (1, 0, 0), a = (0, 1, 0), h = 2:
        // at t = 1, p = (1, 0.5, 0) and v = (1, 1, 0).
        let b0 = Body::new(DVec3::ZERO, DVec3::X, 0.5);
        let b1 = Body::new(DVec3::new(2.0, 2.0, 0.0), DVec3::new(1.0, 2.0, 0.0), 0.5);
        let (p, v) = hermite(&b0, &b1, 2.0, 0.5);
        assert!((p - DVec3::new(1.0, 0.5, 0.0)).length() < 1e-15, "{p}");
        assert!((v - DVec3::new(1.0, 1.0, 0.0)).length() < 1e-15, "{v}");
        // The ends are the ends.
        assert_eq!(hermite(&b0, &b1, 2.0, 1.0).0, b1.position);
        assert_eq!(hermite(&b0, &b1, 2.0, 0.0).1, b0.velocity);
    }

    /// Accelerates along x at `a` while closer than `until` to the origin
    /// (a mode change the adaptive step must not step over).
    #[derive(Clone, Copy, Debug)]
    struct Push {
        a: f64,
        until: f64,
    }

    impl Controller for Push {
        fn decide(&self, view: &View<'_>) -> Decision {
            if view.position.length() < self.until {
                Decision {
                    demand: Demand::Acceleration(DVec3::new(self.a, 0.0, 0.0)),
                    active: true,
                    ..Decision::IDLE
                }
            } else {
                Decision::IDLE
            }
        }
    }

    /// Counts the integrated steps (the observer sees each once).
    struct Count(u64);

    impl Observer<Push> for Count {
        fn on_step(&mut self, _: &Engine<Push>) {
            self.0 += 1;
        }
    }

    /// A vehicle pushed along x at `a` from speed `v0` while within
    /// `until` of the origin, beside a still one at (`post`, 3, 0), over
    /// 5 s at `dt`.
    fn pushed_past(
        a: f64,
        v0: f64,
        until: f64,
        post: f64,
        dt: f64,
        adaptive: Option<Adaptive>,
    ) -> Engine<Push> {
        let config = EngineConfig {
            dt,
            adaptive,
            ..EngineConfig::default()
        };
        let pushed = VehicleSetup::new("a", 0.5, DVec3::ZERO, DVec3::X * v0, Push { a, until });
        let still = Push {
            a: 0.0,
            until: -1.0,
        };
        let post = VehicleSetup::new("b", 0.5, DVec3::new(post, 3.0, 0.0), DVec3::ZERO, still);
        let mut e = Engine::new(config, vec![pushed, post]);
        e.run_until(5.0, &mut ());
        e
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(300))]
        /// Piecewise-constant acceleration is what RK4 flies exactly, so
        /// long steps change nothing as long as none strides over the
        /// push's end: the same end state, the same separation record,
        /// whatever the step, the longest step and a tolerance that alone
        /// would accept anything.
        #[test]
        fn long_steps_never_stride_over_a_change_of_mode(
            a in 0.1f64..5.0,
            v0 in 0.5f64..5.0,
            until in 1.0f64..40.0,
            post in 0.0f64..40.0,
            dt in proptest::sample::select(vec![0.005, 0.01, 0.02]),
            max_steps in 2u64..32,
            straight_beyond in 0u64..96,
        ) {
            let fixed = pushed_past(a, v0, until, post, dt, None);
            let max_straight_steps = max_steps + straight_beyond;
            let long = pushed_past(a, v0, until, post, dt, Some(Adaptive { tolerance: 1.0, max_steps, max_straight_steps, watch_within_slack: false }));
            proptest::prop_assert_eq!(fixed.steps(), long.steps());
            let (p0, p1) = (fixed.bodies()[0], long.bodies()[0]);
            let scale = 1.0 + p0.position.length();
            proptest::prop_assert!((p0.position - p1.position).length() < 1e-9 * scale);
            proptest::prop_assert!((p0.velocity - p1.velocity).length() < 1e-9 * scale);
            let (s0, s1) = (fixed.pairs()[0], long.pairs()[0]);
            proptest::prop_assert!((s0.min_separation - s1.min_separation).abs() < 1e-9 * scale,
                "{} {}", s0.min_separation, s1.min_separation);
            proptest::prop_assert!((s0.t_min_separation - s1.t_min_separation).abs() < 1e-6);
        }
    }

    /// Active from the start, with an acceleration across its path that
    /// is zero until x = `from` and then grows as k·(x − from): a step
    /// that starts along a straight line keeps its mode as the vehicle
    /// starts to turn.
    #[derive(Clone, Copy, Debug)]
    struct Ramp {
        from: f64,
        k: f64,
    }

    impl Controller for Ramp {
        fn decide(&self, view: &View<'_>) -> Decision {
            let across = self.k * (view.position.x - self.from).max(0.0);
            Decision {
                demand: Demand::Acceleration(DVec3::new(0.0, across, 0.0)),
                active: true,
                ..Decision::IDLE
            }
        }
    }

    /// The step at each start and the own velocity there.
    struct Starts(Vec<(u64, DVec3)>);

    impl Observer<Ramp> for Starts {
        fn on_step(&mut self, e: &Engine<Ramp>) {
            self.0.push((e.steps(), e.bodies()[0].velocity));
        }
    }

    #[test]
    fn regression_a_step_that_starts_straight_and_turns_is_held_to_max_steps() {
        // One cap above 0.16 s for every step let steps in which a vehicle
        // turns run long, their error estimate within the tolerance, and
        // moved a campaign's deflection by 6e-3° from the fixed step's
        // (the paper law against a turning intruder): the straight steps'
        // longer cap must not reach a step that starts straight and turns
        // inside. A tolerance that accepts anything isolates the caps:
        // straight steps reach past `max_steps`, and a step in which the
        // velocity changes does not.
        let config = EngineConfig {
            dt: 0.01,
            adaptive: Some(Adaptive {
                tolerance: 1.0,
                max_steps: 4,
                max_straight_steps: 64,
                watch_within_slack: false,
            }),
            ..EngineConfig::default()
        };
        let ramp = Ramp { from: 5.0, k: 0.5 };
        let v = VehicleSetup::new("a", 0.5, DVec3::ZERO, DVec3::X, ramp);
        let mut e = Engine::new(config, vec![v]);
        let mut starts = Starts(Vec::new());
        e.run_until(12.0, &mut starts);
        starts.0.push((e.steps(), e.bodies()[0].velocity));
        let (mut straight_longest, mut turning) = (0, 0);
        for w in starts.0.windows(2) {
            let ((s0, v0), (s1, v1)) = (w[0], w[1]);
            let m = s1 - s0;
            if v0 == v1 {
                straight_longest = straight_longest.max(m);
            } else {
                turning += 1;
                assert!(m <= 4, "a turning step of {m} dt from step {s0}");
            }
        }
        assert!(
            straight_longest > 4,
            "straight steps up to {straight_longest} dt"
        );
        assert!(turning > 100, "{turning} turning steps");
    }

    /// Vehicles at rest at (x, 7, 0) of radius r for each (x, r), under the
    /// explicit step (dt 0.1, perception range 5).
    fn still_on_a_line(at: &[(f64, f64)]) -> Engine<Push> {
        let config = EngineConfig {
            dt: 0.1,
            integrator: Integrator::Explicit,
            perception_range: 5.0,
            ..EngineConfig::default()
        };
        let still = Push {
            a: 0.0,
            until: -1.0,
        };
        let vehicles = at
            .iter()
            .map(|&(x, r)| VehicleSetup::new("v", r, DVec3::new(x, 7.0, 0.0), DVec3::ZERO, still))
            .collect();
        Engine::new(config, vehicles)
    }

    /// By hand: radii 1, 1, 0.5 and 1 at x = 0, 1.5, 2.9 and 20 (pairs at
    /// 1.5 and 1.4 overlap, radii sums 2 and 1.5; 0–2 at 2.9 does not,
    /// sum 1.5; the fourth is beyond the range 5 of everyone).
    #[test]
    fn an_explicit_step_records_the_crowding_it_perceived() {
        let mut e = still_on_a_line(&[(0.0, 1.0), (1.5, 1.0), (2.9, 0.5), (20.0, 1.0)]);
        assert_eq!(e.crowding().nearest, f64::INFINITY);
        e.advance(1, &mut ());
        let c = e.crowding();
        assert!((c.nearest - 1.4).abs() < 1e-12, "{}", c.nearest);
        let pairs: Vec<(usize, usize)> = c.overlaps.iter().map(|o| (o.0, o.1)).collect();
        assert_eq!(pairs, vec![(0, 1), (1, 2)]);
        assert!((c.overlaps[0].2 - 1.5).abs() < 1e-12 && (c.overlaps[1].2 - 1.4).abs() < 1e-12);
        // Alone in range: nothing.
        let mut lone = still_on_a_line(&[(0.0, 1.0), (20.0, 1.0)]);
        lone.advance(1, &mut ());
        assert_eq!(
            lone.crowding(),
            &Crowding {
                nearest: f64::INFINITY,
                overlaps: vec![]
            }
        );
    }

    /// The explicit step writes its results and its perceptions over the
    /// last step's: after the first step, the same buffers serve every
    /// later one (a step used to collect its results into a new vector).
    #[test]
    fn explicit_steps_reuse_their_buffers() {
        let line: Vec<(f64, f64)> = (0..40).map(|k| (1.2 * k as f64, 0.5)).collect();
        let mut e = still_on_a_line(&line);
        e.advance(1, &mut ());
        assert_eq!(e.explicit.len(), 40);
        assert!(!e.scratch.is_empty());
        let buffers = |e: &Engine<Push>| (e.explicit.as_ptr(), e.scratch.as_ptr());
        let first = buffers(&e);
        for _ in 0..5 {
            e.advance(1, &mut ());
            assert_eq!(buffers(&e), first);
        }
        // Each step's results are its own: the last one's closest pair.
        assert!(
            (e.crowding().nearest - 1.2).abs() < 1e-12,
            "{}",
            e.crowding().nearest
        );
        // And on two threads, in pieces, each piece's scratch kept.
        let line: Vec<(f64, f64)> = (0..600).map(|k| (1.2 * k as f64, 0.5)).collect();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        pool.install(|| {
            let mut e = still_on_a_line(&line);
            e.advance(1, &mut ());
            assert_eq!(e.pieces.len(), 2 * PIECES_PER_THREAD);
            let scratches = |e: &Engine<Push>| -> Vec<_> {
                e.pieces
                    .iter()
                    .map(|(p, ids)| (p.as_ptr(), ids.as_ptr()))
                    .collect()
            };
            let first = scratches(&e);
            assert!(e.pieces.iter().all(|(p, _)| !p.is_empty()));
            for _ in 0..5 {
                e.advance(1, &mut ());
                assert_eq!(scratches(&e), first);
            }
            assert!((e.crowding().nearest - 1.2).abs() < 1e-12);
        });
    }

    /// Remembers what it perceived at its last decision: an FNV-1a hash
    /// of the intruders' ids in the order given, and their count.
    #[derive(Clone, Copy, Default)]
    struct Seen {
        hash: u64,
    }

    fn hash_ids(ids: impl Iterator<Item = usize>) -> u64 {
        ids.fold(0xcbf2_9ce4_8422_2325, |h, id| {
            (h ^ id as u64).wrapping_mul(0x0000_0100_0000_01b3)
        })
    }

    impl Controller for Seen {
        fn decide(&self, view: &View<'_>) -> Decision {
            Decision {
                memo: hash_ids(view.intruders.iter().map(|p| p.id)),
                ..Decision::IDLE
            }
        }
        fn commit(&mut self, _: &View<'_>, decision: &Decision) {
            self.hash = decision.memo;
        }
    }

    /// `Seen` vehicles of radius 0.02 at rest at `points`, under the
    /// explicit step with perception range `range`.
    fn seeing(points: &[DVec3], range: f64) -> Engine<Seen> {
        let config = EngineConfig {
            dt: 0.1,
            integrator: Integrator::Explicit,
            pair_metrics: false,
            perception_range: range,
            ..EngineConfig::default()
        };
        let vehicles = points
            .iter()
            .map(|p| VehicleSetup::new("v", 0.02, *p, DVec3::ZERO, Seen::default()))
            .collect();
        Engine::new(config, vehicles)
    }

    /// A crowd packed so tight that its neighbour lists would hold more
    /// than `MAX_ENTRIES_PER_POINT` per vehicle (and `MIN_ENTRIES` in
    /// all): the build is refused and the step queries the grid per
    /// vehicle. Each vehicle must still perceive every other within range
    /// in increasing id (the crowd spans several cells, so the grid's
    /// order is not the ids'), and the crowding must be the pairs' own.
    #[test]
    fn a_crowd_too_dense_for_the_lists_is_perceived_by_queries() {
        use crate::neighbours::{MAX_ENTRIES_PER_POINT, MIN_ENTRIES};
        let (n, range) = (3000, 5.0);
        let points = crate::grid::cloud(n, 12.0, 4);
        let mut e = seeing(&points, range);
        e.advance(1, &mut ());
        let mut nearest = f64::INFINITY;
        let mut overlaps = Vec::new();
        let mut entries = 0;
        for i in 0..n {
            let within = (0..n)
                .filter(|&j| j != i && (points[j] - points[i]).length_squared() < range * range);
            entries += within.clone().count();
            assert_eq!(e.controller(i).hash, hash_ids(within), "vehicle {i}");
            for j in (i + 1)..n {
                let d2 = (points[j] - points[i]).length_squared();
                if d2 < range * range {
                    nearest = nearest.min(d2);
                    if d2.sqrt() < 0.04 {
                        overlaps.push((i, j, d2.sqrt()));
                    }
                }
            }
        }
        // Within range alone, more entries than a build may hold.
        assert!(
            entries > (MAX_ENTRIES_PER_POINT * n).max(MIN_ENTRIES),
            "{entries}"
        );
        assert!(!overlaps.is_empty());
        assert_eq!(e.crowding().nearest, nearest.sqrt());
        assert_eq!(e.crowding().overlaps, overlaps);
    }

    /// Each vehicle perceives the others in the order given, through the
    /// neighbour lists, through the grid's queries (a crowd too dense for
    /// the lists) and without a grid (an infinite range); an order that is
    /// not each index once is refused and changes nothing.
    #[test]
    fn vehicles_perceive_each_other_in_the_order_given() {
        let (n, range) = (60, 4.0);
        let points = crate::grid::cloud(n, 6.0, 9);
        // Every third index first, then the rest, each part backwards.
        let mut order: Vec<usize> = (0..n).rev().filter(|j| j % 3 == 0).collect();
        order.extend((0..n).rev().filter(|j| j % 3 != 0));
        for (range, lists) in [(range, true), (range, false), (f64::INFINITY, false)] {
            let mut e = seeing(&points, range);
            assert_eq!(e.set_perception_order(&order[1..]), Err(NotAnOrder));
            let mut twice = order.clone();
            twice[1] = twice[0];
            assert_eq!(e.set_perception_order(&twice), Err(NotAnOrder));
            let mut beyond = order.clone();
            beyond[1] = n;
            assert_eq!(e.set_perception_order(&beyond), Err(NotAnOrder));
            assert!(e.perception.is_empty());
            e.set_perception_order(&order).unwrap();
            if !lists {
                // Builds refused as for a crowd too dense: the grid's queries.
                e.neighbours.refuse();
            }
            e.advance(1, &mut ());
            for i in 0..n {
                let within = order.iter().copied().filter(|&j| {
                    j != i && (points[j] - points[i]).length_squared() < range * range
                });
                assert_eq!(e.controller(i).hash, hash_ids(within), "vehicle {i}");
            }
            assert_eq!(
                e.neighbours.is_valid_for(points.iter().copied(), range),
                lists
            );
        }
    }

    fn pushed(adaptive: Option<Adaptive>) -> (Engine<Push>, u64) {
        let config = EngineConfig {
            dt: 0.01,
            adaptive,
            ..EngineConfig::default()
        };
        let push = Push { a: 2.0, until: 9.0 };
        let v = VehicleSetup::new("a", 0.5, DVec3::ZERO, DVec3::X, push);
        let mut e = Engine::new(config, vec![v]);
        let mut count = Count(0);
        e.run_until(5.0, &mut count);
        (e, count.0)
    }

    /// Always idle, judging itself idle for `slack` s; counts the watch's
    /// questions ([`Controller::certainly_idle`] is asked by it alone) and
    /// its decisions.
    struct Watched {
        slack: f64,
        asked: std::sync::Arc<std::sync::atomic::AtomicU64>,
        decided: std::sync::Arc<std::sync::atomic::AtomicU64>,
    }

    impl Controller for Watched {
        fn decide(&self, _: &View<'_>) -> Decision {
            self.decided
                .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            Decision::IDLE
        }
        fn certainly_idle(&self, _: &View<'_>) -> bool {
            self.asked
                .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            true
        }
        fn idle_slack(&self, _: &View<'_>) -> f64 {
            self.slack
        }
    }

    /// The watch's questions over 2 s of steps of up to 0.16 s, the
    /// vehicle's end state and its decisions.
    fn watched(slack: f64, watch_within_slack: bool) -> (u64, Body, u64) {
        let asked = std::sync::Arc::new(std::sync::atomic::AtomicU64::new(0));
        let decided = std::sync::Arc::new(std::sync::atomic::AtomicU64::new(0));
        let config = EngineConfig {
            dt: 0.01,
            adaptive: Some(Adaptive {
                tolerance: 1.0,
                max_steps: 16,
                max_straight_steps: 16,
                watch_within_slack,
            }),
            ..EngineConfig::default()
        };
        let controller = Watched {
            slack,
            asked: asked.clone(),
            decided: decided.clone(),
        };
        let v = VehicleSetup::new("a", 0.5, DVec3::ZERO, DVec3::X, controller);
        let mut e = Engine::new(config, vec![v]);
        e.run_until(2.0, &mut ());
        (
            asked.load(std::sync::atomic::Ordering::Relaxed),
            e.bodies()[0],
            decided.load(std::sync::atomic::Ordering::Relaxed),
        )
    }

    /// Regression: a step of 2 dt accepted with an estimate above
    /// 0.59 of the tolerance asked for floor(2·0.9·(tol/e)^(1/5)) = 1 next,
    /// and a step of one dt has no estimate to change that: every later
    /// step of the run was a fixed one.
    #[test]
    fn regression_a_step_of_two_accepted_near_the_tolerance_keeps_long_steps() {
        // 0.9·(1/0.8)^0.2 = 0.9410: 2 × 0.9410 = 1.88, rounded down to 1.
        assert_eq!(scaled_steps(2, 0.8, 1.0, 16), 1);
        assert_eq!(steps_after(2, 0.8, 1.0, 16), 2);
        // Elsewhere the scaled length: 8 × 0.9 × 2^0.2 = 8.27 → 8, and
        // doubling at most, within the longest step.
        assert_eq!(steps_after(8, 0.5, 1.0, 16), 8);
        assert_eq!(steps_after(8, 0.0, 1.0, 12), 12);
        // Long steps off (at most one dt): one.
        assert_eq!(steps_after(1, 0.0, 1.0, 1), 1);
    }

    /// Idle, judging itself idle for `slack(t)` s along straight lines and
    /// for `accelerating` s otherwise, or (`push` > 0) pushed along x at
    /// `push`; counts the watch's questions.
    struct Judged {
        slack: fn(f64) -> f64,
        accelerating: f64,
        push: f64,
        asked: std::sync::Arc<std::sync::atomic::AtomicU64>,
    }

    impl Controller for Judged {
        fn decide(&self, _: &View<'_>) -> Decision {
            if self.push > 0.0 {
                return Decision {
                    demand: Demand::Acceleration(DVec3::new(self.push, 0.0, 0.0)),
                    active: true,
                    ..Decision::IDLE
                };
            }
            Decision::IDLE
        }
        fn certainly_idle(&self, _: &View<'_>) -> bool {
            self.asked
                .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            true
        }
        fn idle_slack(&self, view: &View<'_>) -> f64 {
            (self.slack)(view.t)
        }
        fn idle_slack_accelerating(&self, _: &View<'_>) -> f64 {
            self.accelerating
        }
    }

    /// The watch's questions to an idle vehicle over 2 s of steps of
    /// 4·dt = 0.25 s (every instant exact), with a second vehicle pushed at
    /// `push` (0: idle too, judging itself idle for ever).
    fn judged(slack: fn(f64) -> f64, accelerating: f64, push: f64) -> u64 {
        let asked = std::sync::Arc::new(std::sync::atomic::AtomicU64::new(0));
        let config = EngineConfig {
            dt: 0.0625,
            adaptive: Some(Adaptive {
                tolerance: 1.0,
                max_steps: 4,
                max_straight_steps: 4,
                watch_within_slack: true,
            }),
            ..EngineConfig::default()
        };
        let watched = Judged {
            slack,
            accelerating,
            push: 0.0,
            asked: asked.clone(),
        };
        let other = Judged {
            slack: |_| f64::INFINITY,
            accelerating: f64::INFINITY,
            push,
            asked: std::sync::Arc::new(std::sync::atomic::AtomicU64::new(0)),
        };
        let a = VehicleSetup::new("a", 0.5, DVec3::ZERO, DVec3::X, watched);
        let b = VehicleSetup::new("b", 0.5, DVec3::new(0.0, 50.0, 0.0), DVec3::X, other);
        let mut e = Engine::new(config, vec![a, b]);
        e.run_until(2.0, &mut ());
        asked.load(std::sync::atomic::Ordering::Relaxed)
    }

    /// A slack that falls as the robust law's does along straight lines
    /// (half the time in hand, which falls at 1 s/s: 0.5 s/s) covers the
    /// steps it sizes: the end's is what the start's falls to. One that
    /// falls twice as fast is watched.
    #[test]
    fn the_watch_trusts_a_slack_that_falls_as_straight_lines_make_it() {
        // 1 − t/2: every step of 0.25 s up to t = 1.5 starts with at least
        // 0.25 and ends with at least 0.125; at 1.75 the slack (0.125) sizes
        // a step of 2·dt, which ends with 0.0625; the last step (from 1.875,
        // two steps of dt left, a slack of 0.0625 < 2·dt) is watched at its
        // 3 half steps inside. Requiring the whole step's slack at the end
        // would watch the steps from 1.5 and 1.75 as well (7 + 3 more).
        assert_eq!(judged(|t| 1.0 - 0.5 * t, 0.0, 0.0), 3);
        // 1 − t: the step from 0.75 starts with 0.25 but ends with 0 (less
        // than half the step): watched, and so is every later one: 5 steps
        // of 7 half steps.
        assert_eq!(judged(|t| (1.0 - t).max(0.0), 0.0, 0.0), 5 * 7);
    }

    /// Where a vehicle accelerates in the step, the watch is skipped by the
    /// judgement that takes no straight-line argument
    /// (`Controller::idle_slack_accelerating`), not by `idle_slack`.
    #[test]
    fn an_accelerating_step_is_covered_by_the_accelerating_judgement_alone() {
        let never = |_: f64| f64::INFINITY;
        // Both idle: straight lines, covered by `idle_slack`.
        assert_eq!(judged(never, 0.0, 0.0), 0);
        // The other pushed at 1 m/s² (RK4 flies it exactly: steps of 4·dt):
        // eight steps of 7 half steps, whatever `idle_slack` says …
        assert_eq!(judged(never, 0.0, 1.0), 8 * 7);
        // … unless the accelerating judgement covers them.
        assert_eq!(judged(never, f64::INFINITY, 1.0), 0);
        assert_eq!(judged(never, 0.25, 1.0), 0);
        // Its end must hold half the step, and its start all of it.
        assert_eq!(judged(never, 0.2, 1.0), 8 * 7);
    }

    #[test]
    fn the_watch_skips_a_step_that_the_idle_slack_covers_from_both_ends() {
        let (every, end, decided_every) = watched(f64::INFINITY, false);
        // 2 s in twelve steps of 16 dt (31 half steps inside each) and one
        // of 8 (15).
        assert_eq!(every, 12 * 31 + 15);
        // Covered from both ends: not asked, and the stages inside are
        // the first stage's: two decisions fewer in each of the 13 steps
        // (stages 2 and 4; stage 3 is stage 2 where nothing accelerates).
        let (covered, covered_end, decided) = watched(0.16, true);
        assert_eq!(covered, 0);
        assert_eq!(decided_every - decided, 2 * 13);
        // A slack shorter than the longest step sizes the steps (0.15 s:
        // fourteen steps of dt, as the quotient rounds down), still
        // covered; one shorter than two steps of dt leaves them watched as
        // without the option.
        let (short, short_end, short_decided) = watched(0.15, true);
        assert_eq!(short, 0);
        // Fifteen steps (14 × 14 dt and 4 dt): their ends, and a first
        // stage where an end's instant is not the next step's to the bit.
        assert!(
            (15..=1 + 2 * 15).contains(&short_decided),
            "{short_decided}"
        );
        assert_eq!(watched(0.079, true).0, 0);
        assert_eq!(watched(0.019, true).0, every);
        assert_eq!(watched(0.0, true).0, every);
        // An idle controller flies the same either way.
        assert_eq!(format!("{end:?}"), format!("{covered_end:?}"));
        assert!((short_end.position - end.position).length() < 1e-12);
    }

    /// Regression: a long step along straight lines followed its
    /// separation and headings over each dt on the cubic through its ends,
    /// whose velocities are the straight line's only up to rounding — a
    /// vehicle that never turned reported a deflection of about 1e-6°.
    /// Along straight lines the step is one segment, as a coast is: the
    /// headings are the fixed steps' exactly, the separation to rounding.
    #[test]
    fn regression_a_straight_long_step_turns_no_heading() {
        let idle = || Push {
            a: 0.0,
            until: -1.0,
        };
        let fly = |adaptive: Option<Adaptive>| {
            let config = EngineConfig {
                dt: 0.01,
                adaptive,
                ..EngineConfig::default()
            };
            let a = VehicleSetup::new("a", 0.5, DVec3::ZERO, DVec3::new(3.7, -1.3, 0.4), idle());
            let b = VehicleSetup::new(
                "b",
                0.5,
                DVec3::new(40.0, -30.0, 6.0),
                DVec3::new(-2.9, 2.3, -0.7),
                idle(),
            );
            let mut e = Engine::new(config, vec![a, b]);
            let mut count = Count(0);
            e.run_until(20.0, &mut count);
            (e, count.0)
        };
        let (fixed, n_fixed) = fly(None);
        let (long, n_long) = fly(Some(Adaptive {
            tolerance: 1e-6,
            max_steps: 64,
            max_straight_steps: 64,
            watch_within_slack: true,
        }));
        assert!(16 * n_long <= n_fixed, "{n_long} of {n_fixed}");
        for i in 0..2 {
            let (h0, h1) = (
                fixed.vehicle_record(i).min_heading_cos,
                long.vehicle_record(i).min_heading_cos,
            );
            assert_eq!(h0.to_bits(), h1.to_bits(), "vehicle {i}: {h0} {h1}");
        }
        let (s0, s1) = (fixed.pairs()[0], long.pairs()[0]);
        assert!(s0.min_separation < 30.0, "{}", s0.min_separation);
        assert!((s0.min_separation - s1.min_separation).abs() < 1e-9);
        assert!((s0.t_min_separation - s1.t_min_separation).abs() < 1e-9);
    }

    /// The perception is written over the entries of the last one: a
    /// shorter one must leave none of them behind, and an entry written
    /// over must take the new uncertainty (none) with it.
    #[test]
    fn a_perception_over_a_longer_one_leaves_no_stale_entry() {
        let config = EngineConfig {
            dt: 0.01,
            ..EngineConfig::default()
        };
        let v = DVec3::new(0.0, 1.0, 0.0);
        let a = VehicleSetup::new("a", 0.5, DVec3::ZERO, v, Push { a: 0.0, until: 0.0 });
        let b = VehicleSetup::new(
            "b",
            0.5,
            DVec3::new(0.0, 50.0, 0.0),
            v,
            Push { a: 0.0, until: 0.0 },
        );
        let e = Engine::new(config, vec![a, b]);
        let stale = Perceived {
            id: 7,
            position: DVec3::splat(9.0),
            velocity: DVec3::splat(9.0),
            radius: 9.0,
            uncertainty: Some(crate::control::Uncertainty {
                position: [[1.0; 3]; 3],
                velocity: [[1.0; 3]; 3],
                process_noise: 1.0,
            }),
        };
        let mut out = vec![stale; 3];
        Engine::perceive_into(&e.vehicles, (0, &[]), 0.0, &e.states, true, &mut out);
        assert_eq!(out.len(), 1);
        assert_eq!(out[0].id, 1);
        assert_eq!(out[0].position, DVec3::new(0.0, 50.0, 0.0));
        assert_eq!(out[0].velocity, v);
        assert_eq!(out[0].radius, 0.5);
        assert!(out[0].uncertainty.is_none());
        // And a longer one grows it.
        let mut empty = Vec::new();
        Engine::perceive_into(&e.vehicles, (1, &[]), 0.0, &e.states, true, &mut empty);
        assert_eq!(empty.len(), 1);
        assert_eq!(empty[0].id, 0);
    }

    /// A vehicle whose heading is not followed leaves its record's least
    /// heading cosine NaN and changes nothing else: the other's record and
    /// every state are those of the run that follows both.
    #[test]
    fn a_heading_not_followed_leaves_its_cosine_nan_and_nothing_else() {
        let fly = |follow_b: bool| {
            let config = EngineConfig {
                dt: 0.01,
                ..EngineConfig::default()
            };
            let turned = DVec3::new(0.0, 1.0, 0.0);
            let a = VehicleSetup::new("a", 0.5, DVec3::ZERO, turned, Push { a: 1.0, until: 9.0 });
            let b = VehicleSetup {
                record_heading: follow_b,
                ..VehicleSetup::new(
                    "b",
                    0.5,
                    DVec3::new(0.0, 50.0, 0.0),
                    turned,
                    Push {
                        a: 2.0,
                        until: 60.0,
                    },
                )
            };
            let mut e = Engine::new(config, vec![a, b]);
            e.run_until(3.0, &mut ());
            e
        };
        let (both, one) = (fly(true), fly(false));
        // Pushed across its initial heading, b turned: followed, its cosine
        // fell below 1; not followed, NaN, and so is its largest deflection.
        assert!(both.vehicle_record(1).min_heading_cos < 0.99);
        assert!(one.vehicle_record(1).min_heading_cos.is_nan());
        assert!(one.vehicle_record(1).max_deflection_deg().is_nan());
        assert_eq!(one.deflection_deg(1), both.deflection_deg(1));
        assert_eq!(
            format!("{:?}", one.vehicle_record(0)),
            format!("{:?}", both.vehicle_record(0))
        );
        assert_eq!(
            format!("{:?}", one.bodies()),
            format!("{:?}", both.bodies())
        );
    }

    /// Pushed along x at `a` (0: idle); counts its decisions.
    struct Counted {
        a: f64,
        decided: std::sync::Arc<std::sync::atomic::AtomicU64>,
    }

    impl Controller for Counted {
        fn decide(&self, _: &View<'_>) -> Decision {
            self.decided
                .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            if self.a == 0.0 {
                return Decision::IDLE;
            }
            Decision {
                demand: Demand::Acceleration(DVec3::new(self.a, 0.0, 0.0)),
                active: true,
                ..Decision::IDLE
            }
        }
    }

    #[test]
    fn stage_three_is_decided_only_where_it_differs_from_stage_two() {
        let decisions = |a: f64| {
            let decided = std::sync::Arc::new(std::sync::atomic::AtomicU64::new(0));
            let config = EngineConfig {
                dt: 0.01,
                ..EngineConfig::default()
            };
            let c = Counted {
                a,
                decided: decided.clone(),
            };
            let v = VehicleSetup::new("a", 0.5, DVec3::ZERO, DVec3::X, c);
            let mut e = Engine::new(config, vec![v]);
            e.run_until(1.0, &mut ());
            decided.load(std::sync::atomic::Ordering::Relaxed)
        };
        // 100 fixed steps: the first stage, stage 2 and stage 4 of a
        // straight flight; all four stages of an accelerating one.
        assert_eq!(decisions(0.0), 300);
        assert_eq!(decisions(1.0), 400);
    }

    #[test]
    fn a_long_steps_end_decision_is_the_next_steps_first() {
        let decisions = |dt: f64, max_steps: u64, until: f64| {
            let decided = std::sync::Arc::new(std::sync::atomic::AtomicU64::new(0));
            let config = EngineConfig {
                dt,
                adaptive: Some(Adaptive {
                    tolerance: 1.0,
                    max_steps,
                    max_straight_steps: max_steps,
                    watch_within_slack: true,
                }),
                ..EngineConfig::default()
            };
            let c = Counted {
                a: 0.0,
                decided: decided.clone(),
            };
            let v = VehicleSetup::new("a", 0.5, DVec3::ZERO, DVec3::X, c);
            let mut e = Engine::new(config, vec![v]);
            e.run_until(until, &mut ());
            decided.load(std::sync::atomic::Ordering::Relaxed)
        };
        // dt = 1/16 s, every instant exact: eight straight steps of 4 dt,
        // each deciding stages 2 and 4, the end and every half step inside
        // (7; the controller judges no slack); the first stage only at the
        // first step, after which it is the last end's decision.
        assert_eq!(decisions(0.0625, 4, 2.0), 1 + 8 * (2 + 1 + 7));
        // dt = 0.01 s: twelve steps of 16 dt and one of 8; the end's
        // decision stands only where t + h is the next step's instant to the
        // bit, and is decided again where it is not.
        let inexact = (0..12u64)
            .filter(|k| {
                let (t, h) = ((16 * k) as f64 * 0.01, 16.0 * 0.01);
                (t + h).to_bits() != ((16 * (k + 1)) as f64 * 0.01).to_bits()
            })
            .count() as u64;
        assert!(inexact > 0 && inexact < 12, "{inexact}");
        assert_eq!(
            decisions(0.01, 16, 2.0),
            1 + 12 * (2 + 1 + 31) + (2 + 1 + 15) + inexact
        );
    }

    #[test]
    fn long_steps_fly_a_constant_acceleration_and_stop_at_its_end() {
        let (fixed, n_fixed) = pushed(None);
        // A tolerance that a constant acceleration cannot exceed (RK4 flies
        // it exactly): the mode alone ends the long steps at the push's end.
        let adaptive = Adaptive {
            tolerance: 1.0,
            max_steps: 16,
            max_straight_steps: 16,
            watch_within_slack: false,
        };
        let (long, n_long) = pushed(Some(adaptive));
        assert_eq!(n_fixed, 500);
        assert_eq!(long.steps(), 500);
        // x = t + t² while x < 9 (until t = (−1 + √37)/2 = 2.541 s), then
        // straight: the long steps end at the fixed step that crosses x = 9
        // (the mode changes inside it), which both flights integrate alike.
        let (x0, x1) = (fixed.bodies()[0].position.x, long.bodies()[0].position.x);
        let (v0, v1) = (fixed.bodies()[0].velocity.x, long.bodies()[0].velocity.x);
        assert!((x0 - x1).abs() < 1e-9, "{x0} {x1}");
        assert!((v0 - v1).abs() < 1e-12, "{v0} {v1}");
        // The accelerating stretch and the straight one in long steps: at
        // least 4× fewer integrated steps.
        assert!(4 * n_long <= n_fixed, "{n_long}");
        // Its control cost is the same integral.
        let (c0, c1) = (
            fixed.vehicle_record(0).accel_cost,
            long.vehicle_record(0).accel_cost,
        );
        assert!((c0 - c1).abs() < 1e-9 * c0, "{c0} {c1}");
    }
}
