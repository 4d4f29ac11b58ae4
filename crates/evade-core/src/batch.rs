//! Many intruders at once: the threat state ξ \[29\] and the command of MODEL §6
//! for N relative states held as a structure of arrays, written into slices the
//! caller provides (no allocation, no validation per intruder beyond the
//! scalar path's own input checks).
//!
//! Every result is **bit-identical** to the scalar path on the same input:
//! [`Law::threat_states`] to `screen_pair(..).threat_state`,
//! [`Law::commands_relative`] to [`Law::command_relative`] and
//! [`Law::commands`] to [`Law::command`] (tested over random and non-finite
//! inputs). The batch only removes what a loop of isolated calls repeats: the
//! options are the law's (checked once, when it was built), the own velocity
//! is checked once per batch, and [`Law::threat_states`] computes ξ without a
//! branch per intruder, so that N of them cost N times the arithmetic.
//!
//! ```
//! use evade_core::{DVec3, Law, LawOptions, RelativeBatch};
//! let law = Law::new(LawOptions::with_gain(1.0, 5.0)).unwrap();
//! // Two intruders: the paper's case 7 when the zones meet, and one behind.
//! let (rx, ry, rz) = ([-5.0, 0.0], [-48.0, 40.0], [0.0, 0.0]);
//! let (vx, vy, vz) = ([0.0, 0.0], [12.0, 12.0], [0.0, 0.0]);
//! let hit = [20.0, 20.0];
//! let batch = RelativeBatch::new([&rx, &ry, &rz], [&vx, &vy, &vz], &hit).unwrap();
//! let mut xi = [0.0; 2];
//! law.threat_states(&batch, &mut xi).unwrap();
//! assert!(xi[0] > 0.0 && xi[1] == 0.0);
//! let mut out = [evade_core::Command::IDLE; 2];
//! law.commands_relative(&batch, DVec3::new(0.0, 6.0, 0.0), &mut out).unwrap();
//! assert!(out[0].is_active() && !out[1].is_active());
//! assert_eq!(out[0].threat_state, xi[0]);
//! ```

use crate::kinematics::Body;
use crate::lanes::{relative_lane, LaneRelative};
use crate::law::{Command, CommandStatus, IdleReason, Law};
use crate::math::{is_finite, DVec3, Real, MIN_RELATIVE_SPEED};
use crate::threat::InvalidInput;
use crate::wide::{widths, Width};

/// N relative states of one own vehicle A against N intruders B_k, as a
/// structure of arrays (one slice per component, all of the same length):
/// `own_in_intruder` r_k = p_A − p_B_k \[3\] (units), `own_velocity_in_intruder`
/// v_k = v_A − v_B_k \[7\] (units/s) and the hit radius r_A + r_B_k (units,
/// > 0; the protected radius adds the law's clearance, \[13\]).
#[derive(Clone, Copy, Debug)]
pub struct RelativeBatch<'a> {
    own_in_intruder: [&'a [Real]; 3],
    own_velocity_in_intruder: [&'a [Real]; 3],
    hit_radius: &'a [Real],
}

/// Why a batch was refused: slices of different lengths.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub enum BatchError {
    /// Occurs when the slice `field` does not have the `expected` length
    /// (that of `own_in_intruder_x`, or of the batch for an output).
    LengthMismatch {
        /// The slice's name, e.g. `own_velocity_in_intruder_y` or `out`.
        field: &'static str,
        /// The length it must have.
        expected: usize,
        /// Its length.
        found: usize,
    },
}

impl core::fmt::Display for BatchError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::LengthMismatch {
                field,
                expected,
                found,
            } => write!(f, "`{field}` has {found} elements, expected {expected}"),
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for BatchError {}

fn same_length(field: &'static str, slice_len: usize, expected: usize) -> Result<(), BatchError> {
    if slice_len == expected {
        Ok(())
    } else {
        Err(BatchError::LengthMismatch {
            field,
            expected,
            found: slice_len,
        })
    }
}

impl<'a> RelativeBatch<'a> {
    /// The columns r_x, r_y, r_z, v_x, v_y, v_z and the hit radius, each
    /// re-sliced to the batch's length, so that a loop over `0..len` needs
    /// no bounds check.
    #[inline(always)]
    fn columns(&self) -> [&'a [Real]; 7] {
        let n = self.len();
        let [rx, ry, rz] = self.own_in_intruder;
        let [vx, vy, vz] = self.own_velocity_in_intruder;
        [
            &rx[..n],
            &ry[..n],
            &rz[..n],
            &vx[..n],
            &vy[..n],
            &vz[..n],
            &self.hit_radius[..n],
        ]
    }

    /// The batch of `own_in_intruder` = [x, y, z] slices,
    /// `own_velocity_in_intruder` = [x, y, z] slices and `hit_radius`; every
    /// slice must have the length of `own_in_intruder[0]` (the error names
    /// the first that does not).
    pub fn new(
        own_in_intruder: [&'a [Real]; 3],
        own_velocity_in_intruder: [&'a [Real]; 3],
        hit_radius: &'a [Real],
    ) -> Result<Self, BatchError> {
        let n = own_in_intruder[0].len();
        same_length("own_in_intruder_y", own_in_intruder[1].len(), n)?;
        same_length("own_in_intruder_z", own_in_intruder[2].len(), n)?;
        same_length(
            "own_velocity_in_intruder_x",
            own_velocity_in_intruder[0].len(),
            n,
        )?;
        same_length(
            "own_velocity_in_intruder_y",
            own_velocity_in_intruder[1].len(),
            n,
        )?;
        same_length(
            "own_velocity_in_intruder_z",
            own_velocity_in_intruder[2].len(),
            n,
        )?;
        same_length("hit_radius", hit_radius.len(), n)?;
        Ok(Self {
            own_in_intruder,
            own_velocity_in_intruder,
            hit_radius,
        })
    }

    /// Number of intruders N.
    pub fn len(&self) -> usize {
        self.hit_radius.len()
    }

    /// True when N = 0.
    pub fn is_empty(&self) -> bool {
        self.hit_radius.is_empty()
    }

    /// Intruder `k`'s relative state (r_k, v_k, r_A + r_B_k); `None` past the
    /// end.
    pub fn get(&self, k: usize) -> Option<(DVec3, DVec3, Real)> {
        let [rx, ry, rz] = self.own_in_intruder;
        let [vx, vy, vz] = self.own_velocity_in_intruder;
        Some((
            DVec3::new(*rx.get(k)?, *ry.get(k)?, *rz.get(k)?),
            DVec3::new(*vx.get(k)?, *vy.get(k)?, *vz.get(k)?),
            *self.hit_radius.get(k)?,
        ))
    }
}

/// ξ of one relative state, the scalar path's arithmetic (MODEL §3–5,
/// `Relative::from_vectors` then `screen_relative`) with every branch turned
/// into a select: the same operations on the same operands, hence the same
/// bits, and no data-dependent jump.
#[inline(always)]
fn threat_state_lane(r: DVec3, v: DVec3, hit_radius: Real, clearance: Real) -> Real {
    let valid = is_finite(r) & is_finite(v) & (hit_radius > 0.0) & (hit_radius < Real::INFINITY);
    // [13]–[21] as in `Relative::from_vectors`.
    let LaneRelative {
        distance,
        speed,
        radial_speed,
        tangential_speed,
        ..
    } = relative_lane(r, v);
    // `screen_relative`.
    let valid = valid & distance.is_finite() & speed.is_finite();
    let protected_radius = hit_radius + clearance;
    let moving = !(speed < MIN_RELATIVE_SPEED);
    // [24] y = d·v_t/|v|.
    let miss_far = distance * tangential_speed / speed;
    let miss_distance = if moving { miss_far } else { distance };
    let closing = radial_speed < 0.0;
    let inside = distance <= protected_radius;
    // [29] in MODEL §5's form.
    let xi =
        speed * (protected_radius - miss_distance) / (distance * (distance - protected_radius));
    let threat = moving & closing & !(miss_distance >= protected_radius);
    let outside = if threat { xi } else { 0.0 };
    let inside_xi = if closing { Real::INFINITY } else { 0.0 };
    let screened = if inside { inside_xi } else { outside };
    if valid {
        screened
    } else {
        0.0
    }
}

impl Command {
    /// The zero command (`Idle(NoThreat)`, ξ = 0): a filler for output slices.
    pub const IDLE: Command = Command {
        status: CommandStatus::Idle(IdleReason::NoThreat),
        rate: 0.0,
        saturated: false,
        axis: DVec3::ZERO,
        acceleration: DVec3::ZERO,
        delivered_rate: 0.0,
        threat_state: 0.0,
    };
}

/// What a [`LeanCommand`] is: [`CommandStatus`] without the payloads, one
/// byte.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[repr(u8)]
pub enum LeanStatus {
    /// A position or velocity is not finite ([`InvalidInput::NonFiniteState`]).
    NonFiniteState,
    /// The hit radius is not a positive finite number ([`InvalidInput::BadRadius`]).
    BadRadius,
    /// [`IdleReason::OutsideZone`].
    OutsideZone,
    /// [`IdleReason::NoThreat`].
    NoThreat,
    /// [`IdleReason::ZeroGain`].
    ZeroGain,
    /// [`CommandStatus::Evading`].
    Evading,
    /// [`CommandStatus::EvadingDegeneratePlane`].
    EvadingDegeneratePlane,
    /// [`CommandStatus::InsideProtectedSphere`].
    InsideProtectedSphere,
    /// [`CommandStatus::GeometryLimited`].
    GeometryLimited,
    /// [`IdleReason::NotYet`] (the robust profile's time-based activation).
    NotYet,
}

impl LeanStatus {
    /// The full status.
    pub fn status(self) -> CommandStatus {
        match self {
            Self::NonFiniteState => CommandStatus::InvalidInput(InvalidInput::NonFiniteState),
            Self::BadRadius => CommandStatus::InvalidInput(InvalidInput::BadRadius),
            Self::OutsideZone => CommandStatus::Idle(IdleReason::OutsideZone),
            Self::NoThreat => CommandStatus::Idle(IdleReason::NoThreat),
            Self::ZeroGain => CommandStatus::Idle(IdleReason::ZeroGain),
            Self::NotYet => CommandStatus::Idle(IdleReason::NotYet),
            Self::Evading => CommandStatus::Evading,
            Self::EvadingDegeneratePlane => CommandStatus::EvadingDegeneratePlane,
            Self::InsideProtectedSphere => CommandStatus::InsideProtectedSphere,
            Self::GeometryLimited => CommandStatus::GeometryLimited,
        }
    }

    /// The lean form of `status`; `None` for a refused option (a [`Law`]
    /// never gives one).
    pub fn of(status: CommandStatus) -> Option<Self> {
        Some(match status {
            CommandStatus::InvalidInput(InvalidInput::NonFiniteState) => Self::NonFiniteState,
            CommandStatus::InvalidInput(InvalidInput::BadRadius) => Self::BadRadius,
            CommandStatus::InvalidInput(_) => return None,
            CommandStatus::Idle(IdleReason::OutsideZone) => Self::OutsideZone,
            CommandStatus::Idle(IdleReason::NoThreat) => Self::NoThreat,
            CommandStatus::Idle(IdleReason::ZeroGain) => Self::ZeroGain,
            CommandStatus::Idle(IdleReason::NotYet) => Self::NotYet,
            CommandStatus::Evading => Self::Evading,
            CommandStatus::EvadingDegeneratePlane => Self::EvadingDegeneratePlane,
            CommandStatus::InsideProtectedSphere => Self::InsideProtectedSphere,
            CommandStatus::GeometryLimited => Self::GeometryLimited,
        })
    }
}

/// The command against one intruder in 72 bytes, for hot loops: the
/// numbers of [`Command`] (bit for bit) with a one-byte status.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct LeanCommand {
    /// Acceleration to add to this vehicle's velocity, units/s² (world
    /// frame): [`Command::acceleration`].
    pub acceleration: DVec3,
    /// Unit axis n of the evasion plane: [`Command::axis`].
    pub axis: DVec3,
    /// u = k_CA·ξ \[32\], rad/s, capped: [`Command::rate`].
    pub rate: Real,
    /// ξ \[29\], rad/s: [`Command::threat_state`].
    pub threat_state: Real,
    /// [`Command::delivered_rate`], rad/s.
    pub delivered_rate: Real,
    /// What the command is.
    pub status: LeanStatus,
    /// [`Command::saturated`].
    pub saturated: bool,
}

impl LeanCommand {
    /// The zero command (`NoThreat`, ξ = 0): a filler for output slices.
    pub const IDLE: LeanCommand = LeanCommand {
        acceleration: DVec3::ZERO,
        axis: DVec3::ZERO,
        rate: 0.0,
        threat_state: 0.0,
        delivered_rate: 0.0,
        status: LeanStatus::NoThreat,
        saturated: false,
    };

    /// True when the command asks for a manoeuvre (u > 0).
    pub fn is_active(&self) -> bool {
        self.rate > 0.0
    }

    /// The lean form of `command` (`None` for a refused option).
    pub fn of(command: &Command) -> Option<Self> {
        Some(Self {
            acceleration: command.acceleration,
            axis: command.axis,
            rate: command.rate,
            threat_state: command.threat_state,
            delivered_rate: command.delivered_rate,
            status: LeanStatus::of(command.status)?,
            saturated: command.saturated,
        })
    }

    /// The full command.
    pub fn command(&self) -> Command {
        Command {
            status: self.status.status(),
            rate: self.rate,
            saturated: self.saturated,
            axis: self.axis,
            acceleration: self.acceleration,
            delivered_rate: self.delivered_rate,
            threat_state: self.threat_state,
        }
    }
}

/// The screen of one lane as the law's gates need it (see [`lean_lane`]).
#[derive(Clone, Copy, Default)]
struct LaneScreen {
    distance: Real,
    speed: Real,
    tangential_speed: Real,
    miss_distance: Real,
    protected_radius: Real,
    threat_state: Real,
    /// A [`LeanStatus`] as a byte; `Evading` means "the plane is needed".
    status: u8,
    threat: bool,
    inside: bool,
}

/// First part of [`lean_lane`]: `screen_pair` and the law's gates, with
/// every branch a select (so that a chunk of lanes vectorises).
#[inline(always)]
fn lean_screen(law: &Law, r: DVec3, v: DVec3, hit_radius: Real) -> LaneScreen {
    let o = law.options();
    let finite = is_finite(r) & is_finite(v);
    let radius_ok = (hit_radius > 0.0) & (hit_radius < Real::INFINITY);
    let LaneRelative {
        distance,
        speed,
        radial_speed,
        tangential_speed,
        ..
    } = relative_lane(r, v);
    let lengths_finite = distance.is_finite() & speed.is_finite();
    let protected_radius = hit_radius + o.clearance;
    let moving = !(speed < MIN_RELATIVE_SPEED);
    let miss_far = distance * tangential_speed / speed;
    let miss_distance = if moving { miss_far } else { distance };
    let closing = radial_speed < 0.0;
    let inside = distance <= protected_radius;
    let xi_threat =
        speed * (protected_radius - miss_distance) / (distance * (distance - protected_radius));
    let threat = !inside & moving & closing & !(miss_distance >= protected_radius);
    let xi_inside = if closing { Real::INFINITY } else { 0.0 };
    let xi_outside = if threat { xi_threat } else { 0.0 };
    let xi = if inside { xi_inside } else { xi_outside };
    let valid = finite & radius_ok & lengths_finite;
    let zone = o.zone.radius(protected_radius);
    let in_zone = distance < zone;
    let needs_action = threat | (inside & closing);
    let has_plane = (speed > 0.0) & speed.is_finite();
    // The gates in the scalar order, last test first.
    let mut status = LeanStatus::Evading as u8;
    status = if has_plane {
        status
    } else {
        LeanStatus::NoThreat as u8
    };
    status = if o.gain == 0.0 {
        LeanStatus::ZeroGain as u8
    } else {
        status
    };
    status = if needs_action {
        status
    } else {
        LeanStatus::NoThreat as u8
    };
    status = if in_zone {
        status
    } else {
        LeanStatus::OutsideZone as u8
    };
    // `screen_pair` checks the components, then the radius, then
    // `screen_relative` the lengths (which can overflow).
    status = if lengths_finite {
        status
    } else {
        LeanStatus::NonFiniteState as u8
    };
    status = if radius_ok {
        status
    } else {
        LeanStatus::BadRadius as u8
    };
    status = if finite {
        status
    } else {
        LeanStatus::NonFiniteState as u8
    };
    LaneScreen {
        distance,
        speed,
        tangential_speed,
        miss_distance,
        protected_radius,
        threat_state: if valid { xi } else { 0.0 },
        status,
        threat,
        inside,
    }
}

/// Second part of [`lean_lane`] for a lane whose gates let the law act:
/// plane \[30\]\[31\], regularised ξ, u = k·ξ \[32\] and a = ω × v \[30\].
#[inline(always)]
fn lean_act(law: &Law, r: DVec3, v: DVec3, s: &LaneScreen) -> LeanCommand {
    let o = law.options();
    let (distance, speed) = (s.distance, s.speed);
    // `evasion_plane_of` with |v × r| = v_t·d.
    let cross = v.cross(r);
    let cross_norm = s.tangential_speed * distance;
    let spanned = cross_norm.is_finite()
        && cross_norm > o.plane_epsilon * speed * distance
        && cross_norm > 0.0;
    let axis = if spanned {
        cross * (1.0 / cross_norm)
    } else {
        crate::plane::degenerate_axis(v / speed, o.degenerate_turn)
    };
    // `regularised_threat_state`.
    let gap = distance - s.protected_radius;
    let regularised = if !(distance > 0.0) {
        Real::INFINITY
    } else if gap >= o.pole_margin && s.threat {
        s.threat_state
    } else {
        (speed * (s.protected_radius - s.miss_distance) / (distance * gap.max(o.pole_margin)))
            .max(0.0)
    };
    let wanted = o.gain * regularised;
    let saturated = !(wanted <= o.max_turn_rate);
    let rate = if saturated { o.max_turn_rate } else { wanted };
    let status = if s.inside {
        LeanStatus::InsideProtectedSphere
    } else if spanned {
        LeanStatus::Evading
    } else {
        LeanStatus::EvadingDegeneratePlane
    };
    LeanCommand {
        acceleration: (axis * rate).cross(v),
        axis,
        rate,
        threat_state: s.threat_state,
        delivered_rate: rate,
        status,
        saturated,
    }
}

/// The idle command of a lane the gates stopped.
#[inline(always)]
fn lean_idle(s: &LaneScreen) -> LeanCommand {
    const STATUSES: [LeanStatus; 9] = [
        LeanStatus::NonFiniteState,
        LeanStatus::BadRadius,
        LeanStatus::OutsideZone,
        LeanStatus::NoThreat,
        LeanStatus::ZeroGain,
        LeanStatus::Evading,
        LeanStatus::EvadingDegeneratePlane,
        LeanStatus::InsideProtectedSphere,
        LeanStatus::GeometryLimited,
    ];
    LeanCommand {
        threat_state: s.threat_state,
        status: STATUSES[s.status as usize],
        ..LeanCommand::IDLE
    }
}

/// The command of one relative state under relative actuation: the scalar
/// path's arithmetic (`screen_pair`, then the law's gates, plane
/// \[30\]\[31\], regularised ξ and u = k·ξ \[32\], a = ω × v \[30\]) in the
/// same operations on the same operands.
#[inline(always)]
fn lean_lane(law: &Law, r: DVec3, v: DVec3, hit_radius: Real) -> LeanCommand {
    let s = lean_screen(law, r, v, hit_radius);
    if s.status == LeanStatus::Evading as u8 {
        lean_act(law, r, v, &s)
    } else {
        lean_idle(&s)
    }
}

/// Lanes screened at once by [`Law::lean_commands`] (on the stack).
const CHUNK: usize = 32;

widths! {
/// The loop of [`Law::threat_states`] (lengths checked by the caller).
fn threat_states_into(
    clearance: Real,
    batch: &RelativeBatch<'_>,
    out: &mut [Real],
) {
    let n = batch.len();
    let [rx, ry, rz, vx, vy, vz, hit] = batch.columns();
    let out = &mut out[..n];
    for k in 0..n {
        out[k] = threat_state_lane(
            DVec3::new(rx[k], ry[k], rz[k]),
            DVec3::new(vx[k], vy[k], vz[k]),
            hit[k],
            clearance,
        );
    }
}
}

widths! {
/// The loops of [`Law::lean_commands`] (lengths checked by the caller).
fn lean_commands_into(
    law: &Law,
    batch: &RelativeBatch<'_>,
    own_velocity: DVec3,
    out: &mut [LeanCommand],
) {
    let n = batch.len();
    let [rx, ry, rz, vx, vy, vz, hit] = batch.columns();
    let out = &mut out[..n];
    let relative = law.options().actuation == crate::law::Actuation::Relative;
    if relative && is_finite(own_velocity) && n < CHUNK / 4 {
        // Too few lanes to pay for the chunk's arrays.
        for k in 0..n {
            out[k] = lean_lane(
                law,
                DVec3::new(rx[k], ry[k], rz[k]),
                DVec3::new(vx[k], vy[k], vz[k]),
                hit[k],
            );
        }
    } else if relative && is_finite(own_velocity) {
        // Screen a chunk without a branch per lane, then finish the few
        // lanes the law acts on.
        // One array per field, so that the screening loop vectorises.
        let mut distance = [0.0; CHUNK];
        let mut speed = [0.0; CHUNK];
        let mut tangential_speed = [0.0; CHUNK];
        let mut miss_distance = [0.0; CHUNK];
        let mut protected_radius = [0.0; CHUNK];
        let mut threat_state = [0.0; CHUNK];
        let mut status = [0u8; CHUNK];
        let mut threat = [false; CHUNK];
        let mut inside = [false; CHUNK];
        let mut base = 0;
        while base < n {
            let m = CHUNK.min(n - base);
            for j in 0..m {
                let k = base + j;
                let s = lean_screen(
                    law,
                    DVec3::new(rx[k], ry[k], rz[k]),
                    DVec3::new(vx[k], vy[k], vz[k]),
                    hit[k],
                );
                distance[j] = s.distance;
                speed[j] = s.speed;
                tangential_speed[j] = s.tangential_speed;
                miss_distance[j] = s.miss_distance;
                protected_radius[j] = s.protected_radius;
                threat_state[j] = s.threat_state;
                status[j] = s.status;
                threat[j] = s.threat;
                inside[j] = s.inside;
            }
            for j in 0..m {
                let k = base + j;
                let s = LaneScreen {
                    distance: distance[j],
                    speed: speed[j],
                    tangential_speed: tangential_speed[j],
                    miss_distance: miss_distance[j],
                    protected_radius: protected_radius[j],
                    threat_state: threat_state[j],
                    status: status[j],
                    threat: threat[j],
                    inside: inside[j],
                };
                out[k] = if s.status == LeanStatus::Evading as u8 {
                    lean_act(
                        law,
                        DVec3::new(rx[k], ry[k], rz[k]),
                        DVec3::new(vx[k], vy[k], vz[k]),
                        &s,
                    )
                } else {
                    lean_idle(&s)
                };
            }
            base += m;
        }
    } else {
        for k in 0..n {
            let c = law.command_relative(
                DVec3::new(rx[k], ry[k], rz[k]),
                DVec3::new(vx[k], vy[k], vz[k]),
                own_velocity,
                hit[k],
            );
            out[k] = LeanCommand::of(&c).unwrap_or(LeanCommand::IDLE);
        }
    }
}
}

impl Law {
    /// The threat state ξ \[29\] of every intruder of `batch` into `out`
    /// (length N), with the law's clearance: `out[k]` has the bits of
    /// `screen_pair(r_k, v_k, hit_k, clearance).threat_state` (0 for input
    /// the scalar path refuses, +∞ inside the protected sphere while
    /// closing). No branch per intruder.
    pub fn threat_states(
        &self,
        batch: &RelativeBatch<'_>,
        out: &mut [Real],
    ) -> Result<(), BatchError> {
        same_length("out", out.len(), batch.len())?;
        let width = Width::for_lanes(batch.len());
        threat_states_into(width, self.options().clearance, batch, out);
        Ok(())
    }

    /// The command against every intruder of `batch` into `out` (length N)
    /// in the lean form: `out[k]` has the numbers of
    /// `self.command_relative(r_k, v_k, own_velocity, hit_k)` bit for bit
    /// (and its status). Relative actuation (the default) takes the
    /// branch-light path; the other actuations, which need the own
    /// velocity, go through the scalar one.
    pub fn lean_commands(
        &self,
        batch: &RelativeBatch<'_>,
        own_velocity: DVec3,
        out: &mut [LeanCommand],
    ) -> Result<(), BatchError> {
        same_length("out", out.len(), batch.len())?;
        let width = Width::for_lanes(batch.len());
        lean_commands_into(width, self, batch, own_velocity, out);
        Ok(())
    }

    /// One intruder's lean command: [`Law::lean_commands`] for N = 1, the
    /// isolated call for hot loops that meet intruders one at a time.
    #[inline]
    pub fn lean_command(
        &self,
        own_in_intruder: DVec3,
        own_velocity_in_intruder: DVec3,
        own_velocity: DVec3,
        hit_radius: Real,
    ) -> LeanCommand {
        if self.options().actuation == crate::law::Actuation::Relative && is_finite(own_velocity) {
            lean_lane(self, own_in_intruder, own_velocity_in_intruder, hit_radius)
        } else {
            let c = self.command_relative(
                own_in_intruder,
                own_velocity_in_intruder,
                own_velocity,
                hit_radius,
            );
            LeanCommand::of(&c).unwrap_or(LeanCommand::IDLE)
        }
    }

    /// The command against every intruder of `batch` into `out` (length N)
    /// for a vehicle flying `own_velocity` (world frame): `out[k]` is
    /// bit-identical to `self.command_relative(r_k, v_k, own_velocity,
    /// hit_k)`.
    pub fn commands_relative(
        &self,
        batch: &RelativeBatch<'_>,
        own_velocity: DVec3,
        out: &mut [Command],
    ) -> Result<(), BatchError> {
        let n = batch.len();
        same_length("out", out.len(), n)?;
        let own_finite = is_finite(own_velocity);
        let clearance = self.options().clearance;
        let [rx, ry, rz, vx, vy, vz, hit] = batch.columns();
        let out = &mut out[..n];
        for k in 0..n {
            let threat = crate::threat::screen_pair(
                DVec3::new(rx[k], ry[k], rz[k]),
                DVec3::new(vx[k], vy[k], vz[k]),
                hit[k],
                clearance,
            );
            out[k] = if own_finite {
                self.command_screen(own_velocity, &threat)
            } else {
                Command {
                    status: CommandStatus::InvalidInput(InvalidInput::NonFiniteState),
                    threat_state: threat.threat_state,
                    ..Command::IDLE
                }
            };
        }
        Ok(())
    }

    /// The command of `own` against every body of `intruders` into `out`
    /// (same length): `out[k]` is bit-identical to `self.command(own,
    /// &intruders[k])`.
    pub fn commands(
        &self,
        own: &Body,
        intruders: &[Body],
        out: &mut [Command],
    ) -> Result<(), BatchError> {
        same_length("out", out.len(), intruders.len())?;
        for (slot, intruder) in out.iter_mut().zip(intruders) {
            *slot = self.command(own, intruder);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use crate::law::{Actuation, LawOptions};
    use crate::threat::screen_pair;
    use crate::wide::WIDE_FROM;
    use proptest::prelude::*;

    /// Every number of a command as raw bits, with its status and flag.
    fn bits(c: &Command) -> (CommandStatus, bool, [u64; 9]) {
        let f = |x: Real| x.to_bits();
        (
            c.status,
            c.saturated,
            [
                f(c.rate),
                f(c.axis.x),
                f(c.axis.y),
                f(c.axis.z),
                f(c.acceleration.x),
                f(c.acceleration.y),
                f(c.acceleration.z),
                f(c.delivered_rate),
                f(c.threat_state),
            ],
        )
    }

    /// Mostly plain numbers, some of every awkward kind.
    fn any_real(range: Real) -> impl Strategy<Value = Real> {
        prop_oneof![
            8 => -range..range,
            1 => Just(0.0),
            1 => Just(-0.0),
            1 => Just(Real::NAN),
            1 => Just(Real::INFINITY),
            1 => Just(1e-13),
            1 => any::<Real>(),
        ]
    }

    fn radius() -> impl Strategy<Value = Real> {
        prop_oneof![
            8 => 0.5..30.0f64,
            1 => Just(0.0),
            1 => Just(-1.0),
            1 => Just(Real::NAN),
            1 => Just(1e-14),
        ]
    }

    fn actuation() -> impl Strategy<Value = Actuation> {
        prop_oneof![
            Just(Actuation::Relative),
            Just(Actuation::Gyroscopic),
            (0.01..1.0f64).prop_map(|e| Actuation::SpeedPreserving { min_efficiency: e }),
        ]
    }

    /// Intruder k: r, v, hit radius; a third of them near the protected
    /// sphere on a collision course, so that every branch is taken.
    fn lanes() -> impl Strategy<Value = std::vec::Vec<(DVec3, DVec3, Real)>> {
        let plain = (
            (any_real(80.0), any_real(80.0), any_real(80.0)),
            (any_real(20.0), any_real(20.0), any_real(20.0)),
            radius(),
        )
            .prop_map(|((x, y, z), (a, b, c), h)| (DVec3::new(x, y, z), DVec3::new(a, b, c), h));
        let threat = (1.0..60.0f64, -3.0..3.0f64, 0.5..20.0f64, 5.0..30.0f64).prop_map(
            |(d, lateral, speed, h)| {
                (
                    DVec3::new(lateral, -d, 0.3 * lateral),
                    DVec3::new(0.0, speed, 0.0),
                    h,
                )
            },
        );
        proptest::collection::vec(prop_oneof![2 => plain, 1 => threat], 0..40)
    }

    fn soa(lanes: &[(DVec3, DVec3, Real)]) -> [std::vec::Vec<Real>; 7] {
        let col = |f: &dyn Fn(&(DVec3, DVec3, Real)) -> Real| lanes.iter().map(f).collect();
        [
            col(&|l| l.0.x),
            col(&|l| l.0.y),
            col(&|l| l.0.z),
            col(&|l| l.1.x),
            col(&|l| l.1.y),
            col(&|l| l.1.z),
            col(&|l| l.2),
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(512))]

        #[test]
        fn batch_is_bit_identical_to_the_scalar_path(
            lanes in lanes(),
            own_velocity in (any_real(20.0), any_real(20.0), any_real(20.0)),
            gain in prop_oneof![Just(0.0), 0.1..60.0f64],
            clearance in prop_oneof![Just(0.0), 0.0..10.0f64],
            actuation in actuation(),
        ) {
            let options = LawOptions { actuation, ..LawOptions::with_gain(gain, clearance) };
            let law = Law::new(options).unwrap();
            let own_velocity = DVec3::new(own_velocity.0, own_velocity.1, own_velocity.2);
            let [rx, ry, rz, vx, vy, vz, hit] = soa(&lanes);
            let batch = RelativeBatch::new([&rx, &ry, &rz], [&vx, &vy, &vz], &hit).unwrap();
            let mut xi = std::vec![1.0; lanes.len()];
            law.threat_states(&batch, &mut xi).unwrap();
            let mut out = std::vec![Command::IDLE; lanes.len()];
            law.commands_relative(&batch, own_velocity, &mut out).unwrap();
            let mut lean = std::vec![LeanCommand::IDLE; lanes.len()];
            law.lean_commands(&batch, own_velocity, &mut lean).unwrap();
            for (k, &(r, v, h)) in lanes.iter().enumerate() {
                let screen = screen_pair(r, v, h, clearance);
                prop_assert_eq!(xi[k].to_bits(), screen.threat_state.to_bits(), "lane {}", k);
                let scalar = law.command_relative(r, v, own_velocity, h);
                prop_assert_eq!(bits(&out[k]), bits(&scalar), "lane {}", k);
                prop_assert_eq!(bits(&lean[k].command()), bits(&scalar), "lean lane {}", k);
                let one = law.lean_command(r, v, own_velocity, h);
                prop_assert_eq!(bits(&one.command()), bits(&scalar), "isolated lane {}", k);
            }
            // Each compiled width the CPU has, not only the one dispatched.
            for width in Width::available() {
                let mut xi = std::vec![1.0; lanes.len()];
                threat_states_into(width, clearance, &batch, &mut xi);
                let mut lean = std::vec![LeanCommand::IDLE; lanes.len()];
                lean_commands_into(width, &law, &batch, own_velocity, &mut lean);
                for (k, &(r, v, h)) in lanes.iter().enumerate() {
                    let screen = screen_pair(r, v, h, clearance);
                    prop_assert_eq!(
                        xi[k].to_bits(), screen.threat_state.to_bits(), "{:?} lane {}", width, k
                    );
                    let scalar = law.command_relative(r, v, own_velocity, h);
                    prop_assert_eq!(
                        bits(&lean[k].command()), bits(&scalar), "{:?} lean lane {}", width, k
                    );
                }
            }
        }

        #[test]
        fn body_batch_is_bit_identical_to_the_scalar_path(
            lanes in lanes(),
            own_radius in radius(),
            gain in 0.0..60.0f64,
        ) {
            let law = Law::new(LawOptions::with_gain(gain, 5.0)).unwrap();
            let own = Body::new(DVec3::new(1.0, -2.0, 3.0), DVec3::new(0.0, 6.0, 0.5), own_radius);
            let intruders: std::vec::Vec<Body> = lanes
                .iter()
                .map(|&(r, v, h)| Body::new(own.position - r, own.velocity - v, h))
                .collect();
            let mut out = std::vec![Command::IDLE; intruders.len()];
            law.commands(&own, &intruders, &mut out).unwrap();
            for (k, b) in intruders.iter().enumerate() {
                prop_assert_eq!(bits(&out[k]), bits(&law.command(&own, b)), "intruder {}", k);
            }
        }
    }

    #[test]
    fn batches_of_a_vector_or_more_run_at_the_widest_width() {
        assert_eq!(Width::for_lanes(WIDE_FROM - 1), Width::Baseline);
        assert_eq!(Width::for_lanes(WIDE_FROM), Width::widest());
        assert!(Width::available().contains(&Width::widest()));
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            assert!(Width::available().contains(&Width::Avx2));
            assert_ne!(Width::widest(), Width::Baseline);
        }
    }

    #[test]
    fn lengths_are_checked_by_name() {
        let a = [1.0, 2.0];
        let b = [1.0];
        let err = RelativeBatch::new([&a, &a, &a], [&a, &b, &a], &a).unwrap_err();
        assert_eq!(
            err,
            BatchError::LengthMismatch {
                field: "own_velocity_in_intruder_y",
                expected: 2,
                found: 1
            }
        );
        let batch = RelativeBatch::new([&a, &a, &a], [&a, &a, &a], &a).unwrap();
        let law = Law::new(LawOptions::default()).unwrap();
        let mut short = [0.0; 1];
        match law.threat_states(&batch, &mut short) {
            Err(BatchError::LengthMismatch { field: "out", .. }) => {}
            other => panic!("{other:?}"),
        }
    }

    /// Paper case 7 at t = 0 by hand (see `threat::tests`): ξ = 12·20/(d·(d − 25))
    /// with d = √10025.
    #[test]
    fn case7_threat_state_by_hand() {
        let law = Law::new(LawOptions::with_gain(1.0, 5.0)).unwrap();
        let batch = RelativeBatch::new(
            [&[-5.0], &[-100.0], &[0.0]],
            [&[0.0], &[12.0], &[0.0]],
            &[20.0],
        )
        .unwrap();
        let mut xi = [0.0];
        law.threat_states(&batch, &mut xi).unwrap();
        assert!((xi[0] - 0.031_906_929_822_62).abs() < 1e-14);
        assert_eq!(batch.get(0).unwrap().2, 20.0);
        assert!(batch.get(1).is_none());
    }
}
