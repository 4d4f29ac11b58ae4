//! What a vehicle's avoidance method is to the engine: a [`Controller`] that
//! looks at a [`View`] (its own state, what it perceives of the others, where
//! it wants to go) and returns a [`Decision`].
//!
//! The split follows the pure-core-plus-hooks pattern: a controller's
//! [`Controller::decide`] is a pure function of the view (the engine calls it
//! at every RK4 stage, on trial states), and [`Controller::commit`] is where a
//! controller with memory (hysteresis, avoid-and-recover modes) moves its
//! state forward, once per accepted step or control instant.

use evade_core::{CommandStatus, DVec3};

use crate::vehicle::VehicleLimits;

/// What a vehicle knows of one other vehicle: its estimated world state.
/// The own state is known exactly (its navigation), so the relative state is
/// `own − intruder` of these.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Perceived {
    /// Index of the other vehicle in the engine.
    pub id: usize,
    /// Estimated position, world frame (ENU), m.
    pub position: DVec3,
    /// Estimated velocity, world frame, m/s.
    pub velocity: DVec3,
    /// Its forbidden-sphere radius, m.
    pub radius: f64,
    /// The tracker's covariance of the estimate; `None` when the vehicle
    /// sees the truth (no sensor, or an exact one).
    pub uncertainty: Option<Uncertainty>,
}

/// The uncertainty of a tracked estimate (from the tracker's covariance of
/// the relative state, line of sight p_B − p_A and its rate).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Uncertainty {
    /// Covariance of the relative position (p_B − p_A), m², row-major 3×3.
    pub position: [[f64; 3]; 3],
    /// Covariance of the relative velocity, (m/s)², row-major 3×3.
    pub velocity: [[f64; 3]; 3],
    /// Spectral density q of the white acceleration noise of the track's
    /// model, m²/s³ ([`crate::tracker::Estimate::process_noise`]).
    pub process_noise: f64,
}

impl Uncertainty {
    /// The same as the core's covariance of a tracked relative state (the
    /// margin of the robust law, MODEL §9.1; the sign of the relative state
    /// does not matter to it).
    pub fn covariance(&self) -> evade_core::Covariance {
        evade_core::Covariance {
            position: self.position,
            velocity: self.velocity,
            process_noise: self.process_noise,
        }
    }
}

/// Everything a controller sees at one evaluation.
#[derive(Clone, Copy, Debug)]
pub struct View<'a> {
    /// Time of the evaluation, s (an RK4 stage time or a control instant).
    pub t: f64,
    /// The engine's integration step, s.
    pub dt: f64,
    /// Index of the own vehicle.
    pub index: usize,
    /// Own position, world frame, m.
    pub position: DVec3,
    /// Own velocity, world frame, m/s.
    pub velocity: DVec3,
    /// Own forbidden-sphere radius, m.
    pub radius: f64,
    /// The other vehicles this one perceives, in increasing `id` unless
    /// the engine was given another order ([`crate::Engine::set_perception_order`]).
    pub intruders: &'a [Perceived],
    /// The velocity the vehicle would fly without a threat (its route:
    /// constant, toward a goal, or its recording), m/s.
    pub preferred: DVec3,
    /// Time constant with which the vehicle tracks velocity demands, s.
    pub tracking_time: f64,
    /// Its physical limits, when it has any.
    pub limits: Option<&'a VehicleLimits>,
}

/// What the controller asks of the vehicle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Demand {
    /// Nothing: the vehicle flies as its guidance says when idle (keeps its
    /// velocity, or tracks its preferred velocity, or flies its recording).
    Idle,
    /// This acceleration, world frame, m/s² (before the vehicle's limits).
    Acceleration(DVec3),
    /// This velocity, tracked with the vehicle's tracking time constant.
    Velocity(DVec3),
}

/// One evaluation's outcome.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Decision {
    /// What to fly.
    pub demand: Demand,
    /// True when the method manoeuvres (an alert): the law's u > 0, a
    /// velocity other than the preferred one, an active repulsion.
    pub active: bool,
    /// The law's commanded rate u, rad/s (0 for other methods): its square
    /// is the control cost's integrand.
    pub rate: f64,
    /// The intruder responded to, if one.
    pub target: Option<usize>,
    /// The law's command status against the target, if the law ran.
    pub status: Option<CommandStatus>,
    /// The margin the law aimed beyond the protected radius, m (0 for the
    /// paper's law and for other methods).
    pub margin: f64,
    /// A value the controller computed for its own [`Controller::commit`]
    /// (e.g. its next mode); opaque to the engine.
    pub memo: u64,
}

impl Decision {
    /// Nothing to do.
    pub const IDLE: Self = Self {
        demand: Demand::Idle,
        active: false,
        rate: 0.0,
        target: None,
        status: None,
        margin: 0.0,
        memo: 0,
    };
}

/// How long a controller is certain to stay idle, if its vehicles and
/// intruders fly straight lines (no one accelerates).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Quiet {
    /// It may act now or soon: integrate step by step.
    No,
    /// Idle as long as what it perceives stays the same straight lines (the
    /// engine coasts to the next change of perception: a sensor event, or
    /// another vehicle coming into range).
    UntilPerceptionChanges,
    /// Idle for this long, s, as the controller judges it from how far it
    /// is from acting (the robust law waiting for its activation: half the
    /// time it has in hand), while what it perceives stays the same
    /// straight lines; at most until perception changes.
    For(f64),
}

/// A vehicle's avoidance method (see the module documentation).
pub trait Controller: Send + Sync {
    /// The decision at `view` (pure: may be called on trial states).
    fn decide(&self, view: &View<'_>) -> Decision;

    /// True for a controller that decides [`Decision::IDLE`] whatever it
    /// sees and keeps no state (no method): the engine then skips its
    /// perception and view. Default: no.
    fn is_inert(&self) -> bool {
        false
    }

    /// True when [`Controller::decide`] at `view` is certain to be
    /// [`Decision::IDLE`], found more cheaply than by deciding (the engine
    /// watches an idle controller at every half step inside a long step).
    /// Default: no (the engine decides).
    fn certainly_idle(&self, _view: &View<'_>) -> bool {
        false
    }

    /// Moves the controller's own state forward at an accepted instant
    /// (the start of a step, or a control instant), with the decision made
    /// there. Default: stateless.
    fn commit(&mut self, _view: &View<'_>, _decision: &Decision) {}

    /// How long, s, the controller judges that it stays idle at `view`
    /// from how far it is from acting, as what it perceives flies on (the
    /// robust law waiting for its activation: half the time it has in
    /// hand, as for [`Quiet::For`], but whatever `coast_while_waiting`);
    /// 0 when it may act at any moment (the default), +∞ when it never
    /// acts. Adaptive steps along straight lines do not watch inside a
    /// step an idle controller for which this is at least the step's
    /// length at its start and at least half of it at its end (what a
    /// slack that is half the time in hand falls to over the step)
    /// ([`crate::engine::Adaptive::watch_within_slack`]).
    fn idle_slack(&self, _view: &View<'_>) -> f64 {
        0.0
    }

    /// [`Controller::idle_slack`] for a step in which a vehicle accelerates
    /// (the lines are not straight): a judgement that rests on no
    /// straight-line argument (an intruder whose line misses what the
    /// controller could act on is not left out for it). Adaptive steps do
    /// not watch inside such a step an idle controller for which this is at
    /// least the step's length at its start and half of it at its end.
    /// Default: 0 (no judgement).
    fn idle_slack_accelerating(&self, _view: &View<'_>) -> f64 {
        0.0
    }

    /// Whether the controller is certainly idle while perception does not
    /// change (used to coast along straight lines). Default: [`Quiet::No`].
    fn quiet(&self, _view: &View<'_>) -> Quiet {
        Quiet::No
    }

    /// [`Controller::quiet`] while the others (or this vehicle, on its
    /// scripted manoeuvre) may accelerate: every pair's relative
    /// acceleration is at most `accel`, m/s², and the lines are no longer
    /// straight. Default: [`Quiet::No`].
    fn quiet_accelerating(&self, _view: &View<'_>, _accel: f64) -> Quiet {
        Quiet::No
    }

    /// Whether [`Controller::quiet`] needs [`Perceived::uncertainty`].
    /// Default: no.
    fn quiet_wants_uncertainty(&self) -> bool {
        false
    }

    /// Whether [`Perceived::uncertainty`] should be filled (it costs a
    /// covariance propagation per intruder and evaluation). Default: no.
    fn wants_uncertainty(&self) -> bool {
        false
    }
}
