//! The avoidance law, SPEC §6 \[30\]–\[35\]: gating, command u = k_CA·ξ \[32\],
//! angular rate ω = u·n \[31\] and the acceleration that realises it \[30\]\[34\]\[35\].

use crate::kinematics::Body;
use crate::math::{norm, DVec3, Real, DEGENERATE_PLANE_EPSILON};
use crate::plane::{evasion_plane_of, DegenerateTurn, EvasionPlane, PlaneKind};
use crate::threat::{screen, Assessment, InvalidInput, Screen, ThreatStatus};

/// How a vehicle realises its share of the commanded relative turn (SPEC §6
/// "Actuation").
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Actuation {
    /// dv_A/dt = ω_A × v_AB \[30\]: the vehicle applies its share of the rotation
    /// of the relative velocity. |v_AB| is kept; the vehicle's own speed may
    /// change. SPEC default; how the paper's simulations behave.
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

/// Radius of the evasion zone D_zone inside which the law acts (SPEC §6
/// "Convention (when it acts)").
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum EvasionZone {
    /// D_zone = factor·R. SPEC default: 2 (the spheres of radius R around both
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

/// Options of the avoidance law for one vehicle. Defaults are the SPEC's.
#[derive(Clone, Copy, Debug, PartialEq)]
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

impl LawOptions {
    /// Default options with gain `gain` and clearance `clearance`.
    pub fn with_gain(gain: Real, clearance: Real) -> Self {
        Self {
            gain,
            clearance,
            ..Self::default()
        }
    }

    /// Checks every option's domain.
    #[inline]
    pub fn validate(&self) -> Result<(), InvalidInput> {
        // Evaluated on every command: written without short circuits, so it
        // compiles to a few branch-free comparisons. `x < INF` is false for
        // +∞ and NaN; `x >= 0` is false for NaN and negatives.
        let finite_non_negative = |x: Real| (0.0..Real::INFINITY).contains(&x);
        let finite_positive = |x: Real| (x > 0.0) & (x < Real::INFINITY);
        if !finite_non_negative(self.clearance) {
            return Err(InvalidInput::BadClearance);
        }
        let zone = match self.zone {
            EvasionZone::ProtectedMultiple(k) => k,
            EvasionZone::Radius(r) => r,
        };
        let efficiency_ok = match self.actuation {
            Actuation::SpeedPreserving { min_efficiency } => {
                (min_efficiency > 0.0) & (min_efficiency <= 1.0)
            }
            _ => true,
        };
        let ok = finite_non_negative(self.gain)
            & finite_non_negative(zone)
            & efficiency_ok
            & finite_non_negative(self.plane_epsilon)
            & finite_positive(self.max_turn_rate)
            & finite_positive(self.pole_margin);
        if ok {
            Ok(())
        } else {
            Err(InvalidInput::BadOption)
        }
    }
}

/// Why the law gives no command.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum IdleReason {
    /// The intruder is outside the evasion zone, d ≥ D_zone.
    OutsideZone,
    /// No collision threat: the pair is diverging, clear, or has no relative
    /// motion (see the assessment's status).
    NoThreat,
    /// This vehicle's gain is zero: it does not evade.
    ZeroGain,
}

/// What the command is, and which of its fields can be trusted (all are finite
/// in every case).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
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

/// The avoidance command of one vehicle against one intruder.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Command {
    /// What the command is.
    pub status: CommandStatus,
    /// Commanded rate of ψ, u = k_CA·ξ \[32\], rad/s; never negative, capped at
    /// `max_turn_rate`.
    pub rate: Real,
    /// True when k_CA·ξ exceeded `max_turn_rate` and was capped.
    pub saturated: bool,
    /// Unit axis n of the evasion plane; zero when no plane was needed.
    pub axis: DVec3,
    /// Angular rate ω = u·n \[31\], rad/s.
    pub angular_rate: DVec3,
    /// Acceleration to add to this vehicle's velocity, units/s² (world frame).
    pub acceleration: DVec3,
    /// Rate at which this acceleration turns the relative velocity toward
    /// larger ψ, rad/s: the component of the acceleration along n × v̂ over
    /// |v|. Equals `rate` in relative actuation.
    pub delivered_rate: Real,
    /// The threat screen the command was computed from (the angles follow
    /// with [`Command::assessment`]).
    pub threat: Screen,
}

impl Command {
    fn idle(status: CommandStatus, threat: Screen) -> Self {
        Self {
            status,
            rate: 0.0,
            saturated: false,
            axis: DVec3::ZERO,
            angular_rate: DVec3::ZERO,
            acceleration: DVec3::ZERO,
            delivered_rate: 0.0,
            threat,
        }
    }

    /// True when the command asks for a manoeuvre (u > 0).
    pub fn is_active(&self) -> bool {
        self.rate > 0.0
    }

    /// The full threat assessment (the screen with its angles).
    pub fn assessment(&self) -> Assessment {
        self.threat.assessment()
    }
}

/// The command of `own` (A) against `intruder` (B) under `options`.
/// Never panics and never returns a non-finite number.
#[inline]
pub fn command(own: &Body, intruder: &Body, options: &LawOptions) -> Command {
    let threat = screen(own, intruder, options.clearance);
    command_from(own, &threat, options)
}

/// The command of `own` from a screen already made against the intruder
/// (for callers that screen once and command several times).
#[inline(always)]
pub fn command_from(own: &Body, threat: &Screen, options: &LawOptions) -> Command {
    if let ThreatStatus::InvalidInput(e) = threat.status {
        return Command::idle(CommandStatus::InvalidInput(e), *threat);
    }
    if let Err(e) = options.validate() {
        return Command::idle(CommandStatus::InvalidInput(e), *threat);
    }
    command_validated(own, threat, options)
}

/// [`command_from`] for options already validated (callers that command many
/// intruders with one set of options validate once).
#[inline(always)]
pub(crate) fn command_validated(own: &Body, threat: &Screen, options: &LawOptions) -> Command {
    if let ThreatStatus::InvalidInput(e) = threat.status {
        return Command::idle(CommandStatus::InvalidInput(e), *threat);
    }
    let rel = &threat.relative;
    let zone = options.zone.radius(threat.protected_radius);
    if !(rel.distance < zone) {
        return Command::idle(CommandStatus::Idle(IdleReason::OutsideZone), *threat);
    }
    if !threat.needs_action() {
        return Command::idle(CommandStatus::Idle(IdleReason::NoThreat), *threat);
    }
    if options.gain == 0.0 {
        return Command::idle(CommandStatus::Idle(IdleReason::ZeroGain), *threat);
    }
    let Some(plane) = evasion_plane_of(
        rel.position,
        rel.velocity,
        rel.distance,
        rel.speed,
        rel.tangential_speed * rel.distance,
        options.degenerate_turn,
        options.plane_epsilon,
    ) else {
        return Command::idle(CommandStatus::Idle(IdleReason::NoThreat), *threat);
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
    let (acceleration, limited) =
        actuate(own.velocity, rel.velocity, &plane, rate, options.actuation);
    if limited && !inside {
        status = CommandStatus::GeometryLimited;
    }
    let delivered_rate = match options.actuation {
        // ω × v turns v at exactly u.
        Actuation::Relative => rate,
        _ if rel.speed > 0.0 => {
            acceleration.dot(plane.axis.cross(rel.velocity)) / (rel.speed * rel.speed)
        }
        _ => 0.0,
    };
    Command {
        status,
        rate,
        saturated,
        axis: plane.axis,
        angular_rate: plane.axis * rate,
        acceleration,
        delivered_rate,
        threat: *threat,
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
fn actuate(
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
            let rel_speed = norm(relative_velocity);
            if !(own_speed > 0.0) || !(rel_speed > 0.0) {
                // A vehicle at rest cannot turn its velocity.
                return (DVec3::ZERO, true);
            }
            let own_unit = own_velocity / own_speed;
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
    }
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
        assert_eq!(
            command(&a, &b, &o).status,
            CommandStatus::InvalidInput(InvalidInput::BadOption)
        );
        o.gain = 1.0;
        o.max_turn_rate = Real::INFINITY;
        assert_eq!(
            command(&a, &b, &o).status,
            CommandStatus::InvalidInput(InvalidInput::BadOption)
        );
    }
}
