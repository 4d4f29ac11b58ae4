//! The avoidance law, MODEL §6 \[30\]–\[35\]: gating, command u = k_CA·ξ \[32\],
//! angular rate ω = u·n \[31\] and the acceleration that realises it \[30\]\[34\]\[35\].

use crate::kinematics::Body;
use crate::math::{is_finite, norm, DVec3, Real, DEGENERATE_PLANE_EPSILON};
use crate::plane::{evasion_plane_of, DegenerateTurn, EvasionPlane, PlaneKind};
use crate::threat::{screen, screen_pair, InvalidInput, Screen, ThreatStatus};

/// How a vehicle realises its share of the commanded relative turn (MODEL §6
/// "Actuation").
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Actuation {
    /// dv_A/dt = ω_A × v_AB \[30\]: the vehicle applies its share of the rotation
    /// of the relative velocity. |v_AB| is kept; the vehicle's own speed may
    /// change. model default; how the paper's simulations behave.
    #[default]
    Relative,
    /// dv_A/dt = ω_A × v_A \[34\]\[35\]: the vehicle only rotates its own velocity
    /// (speed-preserving). The relative velocity then turns at a rate that
    /// depends on geometry (half the command for A alone against an equal-speed
    /// head-on intruder); [`Command::delivered_rate`] says how much.
    Gyroscopic,
    /// Speed-preserving, yet delivering the commanded turn of the relative
    /// velocity where geometry allows: the acceleration is perpendicular to the
    /// vehicle's own velocity and its component along the desired turn
    /// direction t̂ = n × v̂ equals u·|v|. Needs a turn rate of the own velocity
    /// inversely proportional to the efficiency e = 1 − (t̂·v̂_A)² ∈ [0, 1];
    /// below `min_efficiency` the vehicle cannot (t̂ almost along its own
    /// velocity: only a speed change would help) and the command is reduced to
    /// what `min_efficiency` allows, reported as [`CommandStatus::GeometryLimited`].
    SpeedPreserving {
        /// Smallest efficiency e accepted (0 < e ≤ 1); typical 0.1.
        min_efficiency: Real,
    },
}

/// Radius of the evasion zone D_zone inside which the law acts (MODEL §6
/// "Convention (when it acts)").
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum EvasionZone {
    /// D_zone = factor·R. model default: 2 (the spheres of radius R around both
    /// vehicles touch).
    ProtectedMultiple(Real),
    /// D_zone fixed, units.
    Radius(Real),
}

impl Default for EvasionZone {
    fn default() -> Self {
        Self::ProtectedMultiple(2.0)
    }
}

impl EvasionZone {
    /// D_zone for protected radius `protected_radius`, units.
    pub fn radius(&self, protected_radius: Real) -> Real {
        match *self {
            Self::ProtectedMultiple(k) => k * protected_radius,
            Self::Radius(r) => r,
        }
    }
}

/// Options of the avoidance law for one vehicle. Defaults are the model's.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct LawOptions {
    /// Controller gain k_CA ≥ 0 of this vehicle \[32\]; 0 means it does not evade
    /// (non-cooperative intruder). Paper: 1, 10, 50. \[28\] asks the pair's total
    /// gain to exceed 1.
    pub gain: Real,
    /// Clearance r_clear ≥ 0 added to the two radii, units \[13\]. Paper: 5.
    pub clearance: Real,
    /// Evasion-zone radius; default 2R.
    pub zone: EvasionZone,
    /// How the command is turned into an acceleration; default relative.
    pub actuation: Actuation,
    /// Convention for the degenerate (exact head-on) plane; default right turn.
    pub degenerate_turn: DegenerateTurn,
    /// Sine of the encounter angle below which the plane is degenerate;
    /// default [`DEGENERATE_PLANE_EPSILON`].
    pub plane_epsilon: Real,
    /// Largest commanded rate u, rad/s (> 0, finite). Default 100 rad/s, far
    /// above what the paper's cases ask; set it to the vehicle's limit.
    pub max_turn_rate: Real,
    /// Regularisation of the pole of ξ at d = R \[29\], units (> 0): the
    /// command uses ξ = |v|·(R − y)/(d·max(d − R, δ)), identical to \[29\]
    /// wherever d − R ≥ δ, continuous across d = R, and still turning away
    /// (R − y > 0) when integration error or sensing puts the vehicle inside
    /// R while closing. At a controlled graze R − y → 0 with d − R, so the
    /// regularised command stays small there. Default 1e-6.
    pub pole_margin: Real,
}

impl Default for LawOptions {
    fn default() -> Self {
        Self {
            gain: 1.0,
            clearance: 0.0,
            zone: EvasionZone::default(),
            actuation: Actuation::default(),
            degenerate_turn: DegenerateTurn::default(),
            plane_epsilon: DEGENERATE_PLANE_EPSILON,
            max_turn_rate: 100.0,
            pole_margin: 1e-6,
        }
    }
}

/// `Ok` when `ok`, otherwise the error naming `option` and its `requirement`.
pub(crate) fn check(
    ok: bool,
    option: &'static str,
    requirement: &'static str,
) -> Result<(), OptionError> {
    if ok {
        Ok(())
    } else {
        Err(OptionError {
            option,
            requirement,
        })
    }
}

impl LawOptions {
    /// Default options with gain `gain` and clearance `clearance`.
    pub fn with_gain(gain: Real, clearance: Real) -> Self {
        Self {
            gain,
            clearance,
            ..Self::default()
        }
    }

    /// Checks every option's domain; the error names the first option out
    /// of it.
    pub fn validate(&self) -> Result<(), OptionError> {
        let finite_non_negative = |x: Real| (0.0..Real::INFINITY).contains(&x);
        let finite_positive = |x: Real| (x > 0.0) & (x < Real::INFINITY);
        check(finite_non_negative(self.gain), "gain", FINITE_NON_NEGATIVE)?;
        check(
            finite_non_negative(self.clearance),
            "clearance",
            FINITE_NON_NEGATIVE,
        )?;
        match self.zone {
            EvasionZone::ProtectedMultiple(k) => {
                check(finite_non_negative(k), "zone_factor", FINITE_NON_NEGATIVE)?
            }
            EvasionZone::Radius(r) => {
                check(finite_non_negative(r), "zone_radius", FINITE_NON_NEGATIVE)?
            }
        }
        if let Actuation::SpeedPreserving { min_efficiency } = self.actuation {
            check(
                (min_efficiency > 0.0) & (min_efficiency <= 1.0),
                "min_efficiency",
                "a number in (0, 1]",
            )?;
        }
        check(
            finite_non_negative(self.plane_epsilon),
            "plane_epsilon",
            FINITE_NON_NEGATIVE,
        )?;
        check(
            finite_positive(self.max_turn_rate),
            "max_turn_rate",
            FINITE_POSITIVE,
        )?;
        check(
            finite_positive(self.pole_margin),
            "pole_margin",
            FINITE_POSITIVE,
        )
    }
}

const FINITE_NON_NEGATIVE: &str = "a finite number >= 0";
const FINITE_POSITIVE: &str = "a finite number > 0";

/// An option of the law out of its domain: which one, and what it must be.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct OptionError {
    /// The option's name as scenario files spell it, e.g. `max_turn_rate`.
    pub option: &'static str,
    /// What it must be, e.g. "a finite number > 0".
    pub requirement: &'static str,
}

impl core::fmt::Display for OptionError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "law option `{}` must be {}",
            self.option, self.requirement
        )
    }
}

#[cfg(feature = "std")]
impl std::error::Error for OptionError {}

/// The avoidance law of one vehicle with its options checked once: what hot
/// loops and integrators hold. Built by [`Law::new`], which refuses options
/// out of their domain with an error naming the option; every method is then
/// free of validation.
///
/// ```
/// use evade_core::{Body, DVec3, Law, LawOptions};
/// let law = Law::new(LawOptions::with_gain(1.0, 5.0)).unwrap();
/// let a = Body::new(DVec3::new(-2.5, -20.0, 0.0), DVec3::new(0.0, 6.0, 0.0), 10.0);
/// let b = Body::new(DVec3::new(2.5, 28.0, 0.0), DVec3::new(0.0, -6.0, 0.0), 10.0);
/// assert!(law.command(&a, &b).is_active());
/// let mut bad = LawOptions::default();
/// bad.max_turn_rate = -1.0;
/// assert_eq!(Law::new(bad).unwrap_err().option, "max_turn_rate");
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Law {
    options: LawOptions,
}

impl Law {
    /// The law with `options`, checked.
    pub fn new(options: LawOptions) -> Result<Self, OptionError> {
        options.validate()?;
        Ok(Self { options })
    }

    /// Its options.
    pub fn options(&self) -> &LawOptions {
        &self.options
    }

    /// The command of `own` (A) against `intruder` (B), both in the world
    /// frame. Never panics and never returns a non-finite number.
    #[inline]
    pub fn command(&self, own: &Body, intruder: &Body) -> Command {
        let threat = screen(own, intruder, self.options.clearance);
        self.command_screen(own.velocity, &threat)
    }

    /// The command from the relative state a tracker gives: `own_in_intruder`
    /// r = p_A − p_B \[3\], `own_velocity_in_intruder` v = v_A − v_B \[7\],
    /// the own velocity in the world frame (used by gyroscopic and
    /// speed-preserving actuation; the relative actuation needs only v) and
    /// the hit radius r_A + r_B (the protected radius adds the clearance,
    /// \[13\]).
    #[inline]
    pub fn command_relative(
        &self,
        own_in_intruder: DVec3,
        own_velocity_in_intruder: DVec3,
        own_velocity: DVec3,
        hit_radius: Real,
    ) -> Command {
        let threat = screen_pair(
            own_in_intruder,
            own_velocity_in_intruder,
            hit_radius,
            self.options.clearance,
        );
        if !is_finite(own_velocity) {
            return Command::idle(
                CommandStatus::InvalidInput(InvalidInput::NonFiniteState),
                threat.threat_state,
            );
        }
        self.command_screen(own_velocity, &threat)
    }

    /// The command of a vehicle flying `own_velocity` (world frame) from a
    /// screen already made against the intruder (for callers that screen
    /// once and use the screen for more than the command).
    #[inline(always)]
    pub fn command_screen(&self, own_velocity: DVec3, threat: &Screen) -> Command {
        command_validated(own_velocity, threat, &self.options)
    }

    /// The intruder with the greatest threat state ξ among those the law
    /// acts on, and the command against it (MODEL §6 "Multiple intruders");
    /// `Ok(None)` when the law acts on none. Ties go to the earlier
    /// intruder. An own state or an intruder that is not finite or has a
    /// bad radius is an error (naming the intruder's index), never "no
    /// threat". No allocation: `intruders` is any iterator of bodies.
    pub fn select_priority<'a, I>(
        &self,
        own: &Body,
        intruders: I,
    ) -> Result<Option<Priority>, PriorityError>
    where
        I: IntoIterator<Item = &'a Body>,
    {
        if !own.is_valid() {
            return Err(PriorityError::Own(
                if own.radius.is_finite() && own.radius > 0.0 {
                    InvalidInput::NonFiniteState
                } else {
                    InvalidInput::BadRadius
                },
            ));
        }
        let mut best: Option<Priority> = None;
        for (index, intruder) in intruders.into_iter().enumerate() {
            let threat = screen(own, intruder, self.options.clearance);
            if let ThreatStatus::InvalidInput(reason) = threat.status {
                return Err(PriorityError::Intruder { index, reason });
            }
            let c = self.command_screen(own.velocity, &threat);
            if !c.is_active() {
                continue;
            }
            let better = match &best {
                None => true,
                Some(b) => c.threat_state > b.command.threat_state,
            };
            if better {
                best = Some(Priority { index, command: c });
            }
        }
        Ok(best)
    }
}

/// Why [`Law::select_priority`] refused its input.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub enum PriorityError {
    /// The own vehicle's state or radius is invalid.
    Own(InvalidInput),
    /// Intruder `index` (in the order given) is invalid.
    Intruder {
        /// Its index.
        index: usize,
        /// What is wrong with it.
        reason: InvalidInput,
    },
    /// The options were out of their domain (free function
    /// [`crate::select_priority`] only).
    Options(OptionError),
}

impl core::fmt::Display for PriorityError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Own(e) => write!(f, "own vehicle: {e}"),
            Self::Intruder { index, reason } => write!(f, "intruder {index}: {reason}"),
            Self::Options(e) => e.fmt(f),
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for PriorityError {}

/// The intruder chosen by the priority rule and the command against it.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Priority {
    /// Index of the intruder in the order they were given.
    pub index: usize,
    /// The command against it (active: u > 0).
    pub command: Command,
}

/// Why the law gives no command.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum IdleReason {
    /// The intruder is outside the evasion zone, d ≥ D_zone.
    OutsideZone,
    /// No collision threat: the pair is diverging, clear, or has no relative
    /// motion (see the assessment's status).
    NoThreat,
    /// This vehicle's gain is zero: it does not evade.
    ZeroGain,
    /// A threat, but not yet: the robust profile's time-based activation
    /// ([`crate::robust::Activation::Time`]) says there is time left.
    NotYet,
}

/// What the command is, and which of its fields can be trusted (all are finite
/// in every case).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub enum CommandStatus {
    /// The input was refused; the command is zero.
    InvalidInput(InvalidInput),
    /// No action: u = 0, zero angular rate and acceleration.
    Idle(IdleReason),
    /// Evading in the plane spanned by r and v.
    Evading,
    /// Evading in the plane of the degenerate-plane convention (r ∥ v).
    EvadingDegeneratePlane,
    /// Already inside the protected sphere and closing: evading with the
    /// regularised threat state (see [`LawOptions::pole_margin`]).
    InsideProtectedSphere,
    /// Speed-preserving actuation could not deliver the commanded relative
    /// turn (efficiency below its minimum); the command was reduced.
    GeometryLimited,
}

/// The avoidance command of one vehicle against one intruder: the few numbers
/// a controller needs (the screen it came from is the caller's, see
/// [`Law::command_screen`]).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Command {
    /// What the command is.
    pub status: CommandStatus,
    /// Commanded rate of ψ, u = k_CA·ξ \[32\], rad/s; never negative, capped at
    /// `max_turn_rate`.
    pub rate: Real,
    /// True when k_CA·ξ exceeded `max_turn_rate` and was capped.
    pub saturated: bool,
    /// Unit axis n of the evasion plane (world frame); zero when no plane was
    /// needed.
    pub axis: DVec3,
    /// Acceleration to add to this vehicle's velocity, units/s² (world frame).
    pub acceleration: DVec3,
    /// Rate at which this acceleration turns the relative velocity toward
    /// larger ψ, rad/s: the component of the acceleration along n × v̂ over
    /// |v|. Equals `rate` in relative actuation.
    pub delivered_rate: Real,
    /// Threat state ξ \[29\] of the screen the command came from, rad/s (+∞
    /// inside the protected sphere while closing): the priority key.
    pub threat_state: Real,
}

impl Command {
    pub(crate) fn idle(status: CommandStatus, threat_state: Real) -> Self {
        Self {
            status,
            rate: 0.0,
            saturated: false,
            axis: DVec3::ZERO,
            acceleration: DVec3::ZERO,
            delivered_rate: 0.0,
            threat_state,
        }
    }

    /// True when the command asks for a manoeuvre (u > 0).
    pub fn is_active(&self) -> bool {
        self.rate > 0.0
    }

    /// Angular rate ω = u·n \[31\], rad/s (world frame).
    pub fn angular_rate(&self) -> DVec3 {
        self.axis * self.rate
    }
}

/// The command of `own` (A) against `intruder` (B) under `options`, checking
/// the options at every call (a convenience: hot loops build a [`Law`] once).
/// Options out of their domain give [`CommandStatus::InvalidInput`] with
/// [`InvalidInput::BadOption`]. Never panics and never returns a non-finite
/// number.
#[inline]
pub fn command(own: &Body, intruder: &Body, options: &LawOptions) -> Command {
    match Law::new(*options) {
        Ok(law) => law.command(own, intruder),
        Err(e) => Command::idle(CommandStatus::InvalidInput(InvalidInput::BadOption(e)), 0.0),
    }
}

/// The command for options already validated.
#[inline(always)]
fn command_validated(own_velocity: DVec3, threat: &Screen, options: &LawOptions) -> Command {
    if let ThreatStatus::InvalidInput(e) = threat.status {
        return Command::idle(CommandStatus::InvalidInput(e), 0.0);
    }
    let xi = threat.threat_state;
    let rel = &threat.relative;
    let zone = options.zone.radius(threat.protected_radius);
    if !(rel.distance < zone) {
        return Command::idle(CommandStatus::Idle(IdleReason::OutsideZone), xi);
    }
    if !threat.needs_action() {
        return Command::idle(CommandStatus::Idle(IdleReason::NoThreat), xi);
    }
    if options.gain == 0.0 {
        return Command::idle(CommandStatus::Idle(IdleReason::ZeroGain), xi);
    }
    let Some(plane) = evasion_plane_of(
        rel.own_in_intruder,
        rel.own_velocity_in_intruder,
        rel.distance,
        rel.speed,
        rel.tangential_speed * rel.distance,
        options.degenerate_turn,
        options.plane_epsilon,
    ) else {
        return Command::idle(CommandStatus::Idle(IdleReason::NoThreat), xi);
    };
    let inside = threat.status == ThreatStatus::InsideProtectedSphere;
    let wanted = options.gain * regularised_threat_state(threat, options.pole_margin);
    let saturated = !(wanted <= options.max_turn_rate);
    let rate = if saturated {
        options.max_turn_rate
    } else {
        wanted
    };
    let mut status = if inside {
        CommandStatus::InsideProtectedSphere
    } else if plane.kind == PlaneKind::Degenerate {
        CommandStatus::EvadingDegeneratePlane
    } else {
        CommandStatus::Evading
    };
    let (acceleration, limited) = actuate(
        own_velocity,
        rel.own_velocity_in_intruder,
        &plane,
        rate,
        options.actuation,
    );
    if limited && !inside {
        status = CommandStatus::GeometryLimited;
    }
    let delivered_rate = match options.actuation {
        // ω × v turns v at exactly u.
        Actuation::Relative => rate,
        _ if rel.speed > 0.0 => {
            acceleration.dot(plane.axis.cross(rel.own_velocity_in_intruder))
                / (rel.speed * rel.speed)
        }
        _ => 0.0,
    };
    Command {
        status,
        rate,
        saturated,
        axis: plane.axis,
        acceleration,
        delivered_rate,
        threat_state: xi,
    }
}

/// ξ = |v|·(R − y)/(d·max(d − R, δ)): \[29\] with its pole regularised
/// (see [`LawOptions::pole_margin`]); equal to the screen's ξ wherever
/// d − R ≥ δ. Never negative.
pub fn regularised_threat_state(threat: &Screen, pole_margin: Real) -> Real {
    let rel = &threat.relative;
    let r_p = threat.protected_radius;
    let d = rel.distance;
    if !(d > 0.0) {
        // Coincident: no geometry to scale by; the largest rate applies.
        return Real::INFINITY;
    }
    let gap = d - r_p;
    if gap >= pole_margin && threat.status == ThreatStatus::Threat {
        return threat.threat_state;
    }
    let xi = rel.speed * (r_p - threat.miss_distance) / (d * gap.max(pole_margin));
    xi.max(0.0)
}

/// The acceleration realising rate `rate` about `plane.axis` with `mode`
/// \[30\]\[34\]\[35\]; the flag says whether speed-preserving actuation was limited.
#[inline(always)]
pub(crate) fn actuate(
    own_velocity: DVec3,
    relative_velocity: DVec3,
    plane: &EvasionPlane,
    rate: Real,
    mode: Actuation,
) -> (DVec3, bool) {
    let omega = plane.axis * rate;
    match mode {
        Actuation::Relative => (omega.cross(relative_velocity), false),
        Actuation::Gyroscopic => (omega.cross(own_velocity), false),
        Actuation::SpeedPreserving { min_efficiency } => {
            let own_speed = norm(own_velocity);
            let own = Velocities {
                own: own_velocity,
                own_speed,
                own_unit: own_velocity / own_speed,
                relative: relative_velocity,
                rel_speed: norm(relative_velocity),
            };
            speed_preserving(&own, plane, rate, min_efficiency)
        }
    }
}

/// What [`actuate`] needs of the own and relative velocities, computed
/// once for the many planes a robust command compares: the norms and the
/// own unit vector (not finite when the own speed is 0, and then unused).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Velocities {
    pub(crate) own: DVec3,
    pub(crate) own_speed: Real,
    pub(crate) own_unit: DVec3,
    pub(crate) relative: DVec3,
    pub(crate) rel_speed: Real,
}

impl Velocities {
    pub(crate) fn new(own: DVec3, relative: DVec3) -> Self {
        let own_speed = norm(own);
        Self {
            own,
            own_speed,
            own_unit: own / own_speed,
            relative,
            rel_speed: norm(relative),
        }
    }
}

/// [`actuate`] with the velocities' norms already known: the same numbers.
#[inline(always)]
pub(crate) fn actuate_given(
    velocities: &Velocities,
    plane: &EvasionPlane,
    rate: Real,
    mode: Actuation,
) -> (DVec3, bool) {
    match mode {
        Actuation::SpeedPreserving { min_efficiency } => {
            speed_preserving(velocities, plane, rate, min_efficiency)
        }
        _ => actuate(velocities.own, velocities.relative, plane, rate, mode),
    }
}

/// Speed-preserving actuation \[35\]: the acceleration across the own
/// velocity that turns the relative velocity at `rate` about the plane's
/// axis, limited when the own velocity cannot deliver it efficiently.
#[inline(always)]
fn speed_preserving(
    velocities: &Velocities,
    plane: &EvasionPlane,
    rate: Real,
    min_efficiency: Real,
) -> (DVec3, bool) {
    let Velocities {
        own_speed,
        own_unit,
        relative: relative_velocity,
        rel_speed,
        ..
    } = *velocities;
    if !(own_speed > 0.0) || !(rel_speed > 0.0) {
        // A vehicle at rest cannot turn its velocity.
        return (DVec3::ZERO, true);
    }
    // Desired turn direction of v: t̂ = n × v̂.
    let t = plane.axis.cross(relative_velocity) / rel_speed;
    let along = t.dot(own_unit);
    let t_perp = t - own_unit * along;
    let efficiency = t_perp.length_squared();
    let limited = efficiency < min_efficiency;
    let e = if limited { min_efficiency } else { efficiency };
    // a·t̂ = λ·e must equal u·|v| (when not limited).
    let lambda = rate * rel_speed / e;
    let scale = if limited {
        // Keep the direction, deliver only what the minimum efficiency allows.
        efficiency / min_efficiency
    } else {
        1.0
    };
    (t_perp * (lambda * scale), limited)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn case1() -> (Body, Body) {
        (
            Body::new(DVec3::new(0.0, -46.0, 0.0), DVec3::new(0.0, 6.0, 0.0), 10.0),
            Body::new(DVec3::new(-46.0, 0.0, 0.0), DVec3::new(6.0, 0.0, 0.0), 10.0),
        )
    }

    #[test]
    fn outside_zone_is_idle() {
        let (a, b) = case1();
        let c = command(&a, &b, &LawOptions::with_gain(1.0, 5.0));
        // d = 46√2 = 65.05 > 2R = 50.
        assert_eq!(c.status, CommandStatus::Idle(IdleReason::OutsideZone));
        assert_eq!(c.rate, 0.0);
    }

    #[test]
    fn head_on_inside_zone_turns_right() {
        let (mut a, mut b) = case1();
        // 1.8 s later both have moved 10.8 units: d = 35.2·√2 = 49.78 < 50.
        a.position.y += 10.8;
        b.position.x += 10.8;
        let c = command(&a, &b, &LawOptions::with_gain(1.0, 5.0));
        assert_eq!(c.status, CommandStatus::EvadingDegeneratePlane);
        // ξ = |v|·R/(d·(d − R)) with y = 0.
        let d = 35.2 * core::f64::consts::SQRT_2;
        let speed = 6.0 * core::f64::consts::SQRT_2;
        let xi = speed * 25.0 / (d * (d - 25.0));
        assert!((c.rate - xi).abs() < 1e-12);
        // v = (−6, 6, 0) is horizontal, so n = −z; the turn is to the right of v.
        assert_eq!(c.axis, DVec3::new(0.0, 0.0, -1.0));
        assert!((c.acceleration - DVec3::new(6.0 * xi, 6.0 * xi, 0.0)).length() < 1e-12);
        assert!((c.delivered_rate - c.rate).abs() < 1e-12);
    }

    #[test]
    fn gyroscopic_halves_head_on_of_equal_speed() {
        let a = Body::new(DVec3::new(0.0, -40.0, 0.0), DVec3::new(0.0, 6.0, 0.0), 10.0);
        let b = Body::new(DVec3::new(0.0, 0.0, 0.0), DVec3::new(0.0, -6.0, 0.0), 10.0);
        let mut o = LawOptions::with_gain(1.0, 5.0);
        o.actuation = Actuation::Gyroscopic;
        let c = command(&a, &b, &o);
        assert!((c.delivered_rate - 0.5 * c.rate).abs() < 1e-12);
        assert!(c.acceleration.dot(a.velocity).abs() < 1e-12);
        o.actuation = Actuation::SpeedPreserving {
            min_efficiency: 0.1,
        };
        let c = command(&a, &b, &o);
        assert_eq!(c.status, CommandStatus::EvadingDegeneratePlane);
        assert!((c.delivered_rate - c.rate).abs() < 1e-12);
        assert!(c.acceleration.dot(a.velocity).abs() < 1e-12);
    }

    #[test]
    fn bad_options_are_refused() {
        let (a, b) = case1();
        let mut o = LawOptions::with_gain(Real::NAN, 5.0);
        let refused = |o: &LawOptions| match command(&a, &b, o).status {
            CommandStatus::InvalidInput(InvalidInput::BadOption(e)) => Some(e.option),
            _ => None,
        };
        assert_eq!(refused(&o), Some("gain"));
        assert_eq!(Law::new(o).unwrap_err().option, "gain");
        o.gain = 1.0;
        o.max_turn_rate = Real::INFINITY;
        assert_eq!(refused(&o), Some("max_turn_rate"));
        o.max_turn_rate = 1.0;
        o.zone = EvasionZone::Radius(Real::NAN);
        assert_eq!(refused(&o), Some("zone_radius"));
        o.zone = EvasionZone::default();
        assert_eq!(refused(&o), None);
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(1000))]
        /// The robust law's planes share one `Velocities` per command: the
        /// acceleration of every actuation is the bits of `actuate`'s, own
        /// velocity at rest and vanishing efficiency included.
        #[test]
        fn actuate_given_is_actuate(
            own in proptest::array::uniform3(proptest::prop_oneof![
                1 => proptest::strategy::Just(0.0), 4 => -30.0f64..30.0]),
            rel in proptest::array::uniform3(-60.0f64..60.0),
            axis in proptest::array::uniform3(-1.0f64..1.0),
            rate in proptest::prop_oneof![1 => proptest::strategy::Just(0.0), 4 => 0.0f64..2.0],
            min_efficiency in 0.0f64..1.0,
            mode in 0u8..3,
        ) {
            let (own, rel) = (DVec3::from_array(own), DVec3::from_array(rel));
            let plane = EvasionPlane {
                axis: DVec3::from_array(axis).normalize_or(DVec3::Z),
                kind: PlaneKind::Spanned,
            };
            let mode = match mode {
                0 => Actuation::Relative,
                1 => Actuation::Gyroscopic,
                _ => Actuation::SpeedPreserving { min_efficiency },
            };
            let (a, limited) = actuate(own, rel, &plane, rate, mode);
            let (b, limited_given) = actuate_given(&Velocities::new(own, rel), &plane, rate, mode);
            proptest::prop_assert_eq!(limited, limited_given);
            proptest::prop_assert_eq!(
                a.to_array().map(f64::to_bits),
                b.to_array().map(f64::to_bits)
            );
        }
    }
}
