//! The robust profile of the law (MODEL §9): the paper's command u = k_CA·ξ
//! \[32\] about the evasion plane \[31\], aimed at a sphere of radius R + m
//! instead of R, started when the time the vehicle needs to open the miss
//! approaches the time left, kept on with hysteresis, and turned to another
//! plane containing v only when the vehicle's limits would remove the
//! paper's one.
//!
//! Each piece is an option of [`RobustOptions`]; with every piece off the
//! command is the paper's ([`Law::command`]) exactly.
//!
//! The pieces, and where they come from in the model:
//!
//! - **Margin** m ([`MarginOptions`]): R enters the threat test (y < R \[22\]),
//!   ψ_miss and ξ \[29\] only through the protected radius, so replacing it by
//!   R + m moves the graze the paper's law converges to (MODEL §9) from R to
//!   R + m. m is the sum of (a) a confidence multiple of the tracker's
//!   uncertainty of the miss at closest approach, σ_y² = λ_max(P_r⊥ +
//!   t_cpa²·P_v⊥), the relative position and velocity covariance projected
//!   on the plane across v (the miss vector's plane); (b) the distance the
//!   line of sight turns during the delay τ between a measurement and the
//!   command acting on it, v_t·τ (v_t the tangential speed \[19\]); (c) a
//!   fixed floor. It is capped at a multiple of R, so that a track that has
//!   not settled cannot make the law act on everything. The velocity term
//!   counts over the correction horizon t_h rather than to closest
//!   approach ([`RobustLaw::correction_horizon`]), and once engaged σ_y²
//!   also holds the growth q·t³/3 the track's model predicts from its
//!   process noise q, the intruder's own unpredicted motion (the exit of
//!   the hysteresis; [`RobustLaw::margin`]).
//! - **Time-based activation** ([`Activation::Time`]): with the own
//!   acceleration a applied across v for the time t_go left to closest
//!   approach, the closest-approach point moves by D = ½·a·t_go² (less once
//!   the vehicle reaches a boundary of its velocity envelope, see
//!   [`Capability`]); the time needed T to move it from y to R + m is the
//!   inverse, the least over the planes compared (see below). The law
//!   starts when `factor`·(T + τ) ≥ t_c, the time to
//!   collide with the sphere of radius R + m on the straight line (ETC
//!   \[13\] of that sphere; t_cpa when the line misses it), instead of at a
//!   fixed D_zone, and once started commands at least the rate that opens
//!   the miss by then, u ≥ 2·D/(|v|·t_go²) with t_go = t_c − τ.
//! - **Limit-aware plane** ([`PlaneChoice::LimitAware`]): every plane
//!   containing v turns v; the paper's plane (spanned by r and v) is the
//!   one that turns the miss vector directly outward, so without limits it
//!   opens the miss fastest and is the unique answer (MODEL §6). When the
//!   vehicle's limits would remove part of its command (a climb at the
//!   climb-rate limit, an acceleration along v at the maximum speed), the
//!   planes obtained by rotating the paper's axis about v are compared by
//!   the miss their *delivered* acceleration reaches at closest approach,
//!   and the paper's plane is kept whenever it reaches R + m. With a
//!   margin, the reference plane (the first candidate, the one the others
//!   rotate from) pushes the closest point along ŷ + m·ĉ rather than along
//!   the estimated miss ŷ, ĉ the level direction right of v: near a
//!   collision course the direction of ŷ is the tracker's noise, and
//!   following it would reverse the push between evaluations.
//! - **Hysteresis** ([`RobustOptions::hysteresis`]): once engaged, the law
//!   aims at (R + m)·(1 + h) and stays engaged until that sphere is cleared
//!   or the pair diverges, so that a noisy estimate at the threshold does not
//!   toggle the command.

#[cfg(test)]
use crate::candidates::{displacement, time_for};
use crate::candidates::{
    evaluate_lanes, evaluate_plane, needed_shift, score_bound, time_bound, Candidate, Shared, LANES,
};
use crate::kinematics::{Body, Relative};
use crate::law::{
    actuate, check, Actuation, Command, CommandStatus, IdleReason, Law, OptionError, Velocities,
};
use crate::math::is_finite;
use crate::math::{cos, norm, sin, sqrt, DVec3, Real};
use crate::plane::{evasion_plane_of, EvasionPlane};
use crate::threat::{screen, screen_pair, InvalidInput, Screen};

/// What a vehicle can deliver: the limits a command is saturated to (the
/// simulator's vehicle limits, in the core's terms). `Real::INFINITY`
/// means no limit for the maxima.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Capability {
    /// Largest acceleration, m/s².
    pub max_acceleration: Real,
    /// Largest turn rate of the own velocity, rad/s.
    pub max_turn_rate: Real,
    /// Smallest speed, m/s.
    pub min_speed: Real,
    /// Largest speed, m/s.
    pub max_speed: Real,
    /// Largest climb rate, m/s.
    pub max_climb_rate: Real,
    /// Largest descent rate (positive), m/s.
    pub max_descent_rate: Real,
}

impl Capability {
    /// No limit at all.
    pub const UNLIMITED: Self = Self {
        max_acceleration: Real::INFINITY,
        max_turn_rate: Real::INFINITY,
        min_speed: 0.0,
        max_speed: Real::INFINITY,
        max_climb_rate: Real::INFINITY,
        max_descent_rate: Real::INFINITY,
    };

    /// The largest change of the own velocity `velocity` along unit `dir`
    /// that stays inside the velocity envelope (vertical-rate slab, speed
    /// shell), m/s; +∞ when nothing bounds it. With `preserves_speed` (an
    /// actuation that only turns the velocity) the speed shell is not a
    /// bound: the velocity turns on it.
    pub fn velocity_room(&self, velocity: DVec3, dir: DVec3, preserves_speed: bool) -> Real {
        let mut room = Real::INFINITY;
        if dir.z > 0.0 {
            room = room.min(((self.max_climb_rate - velocity.z) / dir.z).max(0.0));
        } else if dir.z < 0.0 {
            room = room.min(((-self.max_descent_rate - velocity.z) / dir.z).max(0.0));
        }
        if preserves_speed {
            return room;
        }
        let b = velocity.dot(dir);
        let v2 = velocity.length_squared();
        if self.max_speed < Real::INFINITY {
            // |v + s·dir| = max_speed, the positive root.
            let disc = b * b - v2 + self.max_speed * self.max_speed;
            let s = if disc > 0.0 { -b + sqrt(disc) } else { 0.0 };
            room = room.min(s.max(0.0));
        }
        if self.min_speed > 0.0 {
            // Entering the ball |v| < min_speed: the first root, if ahead.
            let disc = b * b - v2 + self.min_speed * self.min_speed;
            if disc > 0.0 {
                let s = -b - sqrt(disc);
                if s >= 0.0 {
                    room = room.min(s);
                }
            }
        }
        room
    }

    /// True when `velocity` is on a boundary of the velocity envelope (at
    /// or beyond its climb or descent rate, at or beyond its largest
    /// speed, at or below a positive least speed): there
    /// [`Capability::deliverable`] removes an acceleration's component
    /// across that boundary by the sign of the component alone, so what a
    /// direction delivers, and the time a plane needs, jump as the
    /// direction turns through the boundary's tangent plane. Strictly
    /// inside the envelope they change continuously with the direction.
    pub fn on_boundary(&self, velocity: DVec3) -> bool {
        let speed = norm(velocity);
        velocity.z >= self.max_climb_rate
            || -velocity.z >= self.max_descent_rate
            || speed >= self.max_speed
            || (self.min_speed > 0.0 && speed <= self.min_speed)
    }

    /// What of acceleration `a` the vehicle flying `velocity` delivers at
    /// a boundary of its velocity envelope: the component that would take
    /// the velocity across the vertical-rate slab, then across the speed
    /// shell, is removed (as the vehicle's saturation does); unchanged
    /// inside the envelope.
    pub fn deliverable(&self, velocity: DVec3, a: DVec3) -> DVec3 {
        let speed = norm(velocity);
        self.deliverable_at(velocity, speed, velocity / speed, a)
    }

    /// [`Capability::deliverable`] with the speed and the unit velocity
    /// (`velocity / speed`, unused when the speed is 0) already known.
    #[inline(always)]
    pub(crate) fn deliverable_at(&self, velocity: DVec3, speed: Real, u: DVec3, a: DVec3) -> DVec3 {
        let mut a = a;
        if (a.z > 0.0 && velocity.z >= self.max_climb_rate)
            || (a.z < 0.0 && -velocity.z >= self.max_descent_rate)
        {
            a.z = 0.0;
        }
        if speed > 0.0 {
            let along = a.dot(u);
            if (along > 0.0 && speed >= self.max_speed)
                || (along < 0.0 && self.min_speed > 0.0 && speed <= self.min_speed)
            {
                a -= u * along;
            }
        }
        a
    }

    /// The largest acceleration the vehicle flying `velocity` can apply
    /// along unit `dir` (its magnitude limit, and its turn-rate limit for
    /// the part across the velocity), m/s².
    pub fn acceleration_along(&self, velocity: DVec3, dir: DVec3) -> Real {
        self.acceleration_along_at(velocity, norm(velocity), dir)
    }

    /// [`Capability::acceleration_along`] with the speed already known.
    #[inline(always)]
    pub(crate) fn acceleration_along_at(&self, velocity: DVec3, speed: Real, dir: DVec3) -> Real {
        let mut a = self.max_acceleration;
        if speed > 0.0 && self.max_turn_rate < Real::INFINITY {
            let across = norm(dir - velocity * (dir.dot(velocity) / (speed * speed)));
            if across > 0.0 {
                a = a.min(self.max_turn_rate * speed / across);
            }
        }
        a
    }
}

impl Default for Capability {
    fn default() -> Self {
        Self::UNLIMITED
    }
}

/// The covariance of a tracked relative state (position and velocity of the
/// intruder relative to the own vehicle; the sign does not matter), SI
/// units, row-major 3×3.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Covariance {
    /// Relative position covariance, m².
    pub position: [[Real; 3]; 3],
    /// Relative velocity covariance, (m/s)².
    pub velocity: [[Real; 3]; 3],
    /// Spectral density q of the white acceleration noise in the track's
    /// constant-velocity model, m²/s³ (≥ 0; 0 when the model has none or it
    /// is not known): over a further time t the model expects the position
    /// error to grow by q·t³/3 per axis, the intruder's own unpredicted
    /// acceleration (see [`RobustLaw::margin`]).
    #[cfg_attr(feature = "serde", serde(default))]
    pub process_noise: Real,
}

/// Where the margin m comes from (each term can be turned off).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct MarginOptions {
    /// Confidence multiple of σ_y, the tracker's uncertainty of the miss at
    /// closest approach; 0 turns the term off. Default 2 (a one-sided 97.7 %
    /// bound for a Gaussian error along the miss direction).
    pub sigmas: Real,
    /// Add v_t·τ, the drift of the geometry during the delay τ
    /// ([`RobustOptions::delay_s`]). Default on.
    pub delay: bool,
    /// Propagate the velocity uncertainty only over the correction horizon
    /// t_h rather than to closest approach (see [`RobustLaw::margin`]):
    /// σ_y² = λ_max(P_r⊥ + min(t_cpa, t_h)²·P_v⊥). Default on.
    pub horizon: bool,
    /// While engaged, count in σ_y the growth of the position error the
    /// track's model predicts from its process noise, q·t³/3
    /// ([`Covariance::process_noise`]): the engaged law aims to clear, and
    /// lets the intruder go only once the miss clears, what the intruder's
    /// unpredicted acceleration can take back before the vehicle could act
    /// again (see [`RobustLaw::margin`]). Default on.
    #[cfg_attr(feature = "serde", serde(default))]
    pub process_noise: bool,
    /// Fixed part of the margin, m (≥ 0). Default 0.
    pub floor: Real,
    /// Largest margin as a multiple of R (> 0). Default ½: a track whose
    /// uncertainty of the miss exceeds R/2 cannot tell a collision course
    /// from a miss by 1.5·R, and a larger margin would make the law act on
    /// most passes within the sensor's range.
    pub max_fraction: Real,
}

impl Default for MarginOptions {
    fn default() -> Self {
        Self {
            sigmas: 2.0,
            delay: true,
            horizon: true,
            process_noise: true,
            floor: 0.0,
            max_fraction: 0.5,
        }
    }
}

impl MarginOptions {
    /// No margin: the paper's sphere.
    pub const NONE: Self = Self {
        sigmas: 0.0,
        delay: false,
        horizon: false,
        process_noise: false,
        floor: 0.0,
        max_fraction: 1.0,
    };
}

/// Which plane containing v the law turns in.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum PlaneChoice {
    /// The paper's plane spanned by r and v (or its degenerate convention).
    Unique,
    /// The paper's plane when the vehicle can deliver it, otherwise the
    /// plane, among `candidates` rotations of its axis about v evenly
    /// spaced, whose delivered acceleration opens the miss furthest.
    LimitAware {
        /// Number of planes compared (≥ 4); default 12 (every 30°).
        candidates: u32,
    },
}

/// When the law starts acting.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Activation {
    /// Inside the law's evasion zone D_zone (the paper's rule).
    Zone,
    /// Inside the evasion zone and once `factor`·(T + τ) ≥ t_c (see the
    /// module documentation); `factor` ≥ 1, default 1.5: the law starts
    /// while two thirds of the time left would still be enough.
    Time {
        /// Safety factor on the time needed.
        factor: Real,
    },
}

/// Options of the robust profile.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct RobustOptions {
    /// The paper's options: gain, clearance, zone (with time-based
    /// activation, the largest distance at which the law acts), actuation,
    /// conventions.
    pub law: crate::law::LawOptions,
    /// The margin m.
    pub margin: MarginOptions,
    /// The plane.
    pub plane: PlaneChoice,
    /// When to start.
    pub activation: Activation,
    /// Hysteresis h ≥ 0: once engaged the law aims at (R + m)·(1 + h).
    /// Default 0.1; 0 turns it off.
    pub hysteresis: Real,
    /// Delay τ between the instant a state is measured and the instant the
    /// command computed from it acts, s (≥ 0): the sensor's latency plus
    /// its period (the age of the newest measurement is between 0 and one
    /// period) plus the control loop's latency. Set by the vehicle.
    pub delay_s: Real,
}

impl RobustOptions {
    /// Every piece on, with its default, around the paper's `law` options.
    pub fn new(law: crate::law::LawOptions) -> Self {
        Self {
            law,
            margin: MarginOptions::default(),
            plane: PlaneChoice::LimitAware { candidates: 12 },
            activation: Activation::Time { factor: 1.5 },
            hysteresis: 0.1,
            delay_s: 0.0,
        }
    }

    /// Every piece off: the paper's law exactly.
    pub fn paper(law: crate::law::LawOptions) -> Self {
        Self {
            law,
            margin: MarginOptions::NONE,
            plane: PlaneChoice::Unique,
            activation: Activation::Zone,
            hysteresis: 0.0,
            delay_s: 0.0,
        }
    }

    /// Checks every option; the error names the first one out of its domain.
    pub fn validate(&self) -> Result<(), OptionError> {
        self.law.validate()?;
        let fin_nn = |x: Real| (0.0..Real::INFINITY).contains(&x);
        check(
            fin_nn(self.margin.sigmas),
            "margin_sigmas",
            "a finite number ≥ 0",
        )?;
        check(
            fin_nn(self.margin.floor),
            "margin_floor",
            "a finite number ≥ 0",
        )?;
        check(
            self.margin.max_fraction > 0.0 && self.margin.max_fraction < Real::INFINITY,
            "margin_max_fraction",
            "a finite number > 0",
        )?;
        if let PlaneChoice::LimitAware { candidates } = self.plane {
            check(
                (4..=360).contains(&candidates),
                "plane_candidates",
                "an integer from 4 to 360",
            )?;
        }
        if let Activation::Time { factor } = self.activation {
            check(
                (1.0..Real::INFINITY).contains(&factor),
                "activation_factor",
                "a finite number ≥ 1",
            )?;
        }
        check(fin_nn(self.hysteresis), "hysteresis", "a finite number ≥ 0")?;
        check(
            fin_nn(self.delay_s),
            "delay",
            "a finite number of seconds ≥ 0",
        )?;
        Ok(())
    }
}

/// What the law remembers of the intruder it is engaged with (kept by the
/// caller between evaluations: the core has no state).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Memory {
    /// The law was acting against this intruder at the last accepted
    /// instant.
    pub engaged: bool,
}

/// The robust command and what it was made from.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct RobustCommand {
    /// The command (as the paper's law gives it, about the chosen plane).
    pub command: Command,
    /// Margin m beyond R the law aimed at, m.
    pub margin: Real,
    /// Radius aimed at, (R + m)·(1 + h) when engaged, m.
    pub aim_radius: Real,
    /// Time to closest approach t_cpa = −r·v/|v|², s (+∞ when not closing).
    pub time_to_cpa: Real,
    /// Time to collide with the aim sphere on the straight line, s (+∞
    /// when not closing; t_cpa when the line misses it).
    pub time_to_collide: Real,
    /// Time the vehicle needs to open the miss to the aim radius under its
    /// limits, s (+∞ when it cannot; 0 when it need not): the least over
    /// the planes ([`RobustLaw::command_or_wait`] may stop at a plane whose
    /// time is longer, see there).
    pub time_needed: Real,
    /// The plane turned in: 0 the reference plane (the paper's; with a
    /// margin, the one pushing along ŷ + m·ĉ), k its rotation about v by
    /// k candidate steps.
    pub plane: u32,
}

impl RobustCommand {
    /// The memory to keep after this command was accepted.
    pub fn memory(&self) -> Memory {
        Memory {
            engaged: self.command.is_active(),
        }
    }
}

/// The checked robust law.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RobustLaw {
    options: RobustOptions,
    law: Law,
}

/// sin and cos of the twelve default candidate rotations 2π·k/12 exactly as
/// libm computes them (the plane search asked for the same 22 numbers at
/// every evaluation); a test checks every bit. Other candidate counts
/// compute theirs.
const TWELVE: [(Real, Real); 12] = [
    (
        f64::from_bits(0x0000000000000000),
        f64::from_bits(0x3ff0000000000000),
    ), // k = 0
    (
        f64::from_bits(0x3fdfffffffffffff),
        f64::from_bits(0x3febb67ae8584cab),
    ), // k = 1
    (
        f64::from_bits(0x3febb67ae8584caa),
        f64::from_bits(0x3fe0000000000001),
    ), // k = 2
    (
        f64::from_bits(0x3ff0000000000000),
        f64::from_bits(0x3c91a62633145c07),
    ), // k = 3
    (
        f64::from_bits(0x3febb67ae8584cab),
        f64::from_bits(0xbfdffffffffffffc),
    ), // k = 4
    (
        f64::from_bits(0x3fdfffffffffffff),
        f64::from_bits(0xbfebb67ae8584cab),
    ), // k = 5
    (
        f64::from_bits(0x3ca1a62633145c07),
        f64::from_bits(0xbff0000000000000),
    ), // k = 6
    (
        f64::from_bits(0xbfdffffffffffffb),
        f64::from_bits(0xbfebb67ae8584cac),
    ), // k = 7
    (
        f64::from_bits(0xbfebb67ae8584ca9),
        f64::from_bits(0xbfe0000000000004),
    ), // k = 8
    (
        f64::from_bits(0xbff0000000000000),
        f64::from_bits(0xbcaa79394c9e8a0a),
    ), // k = 9
    (
        f64::from_bits(0xbfebb67ae8584caa),
        f64::from_bits(0x3fe0000000000001),
    ), // k = 10
    (
        f64::from_bits(0xbfe0000000000004),
        f64::from_bits(0x3febb67ae8584ca8),
    ), // k = 11
];

/// The angle of candidate plane `k` of `candidates`.
#[inline]
fn rotation_angle(k: u32, candidates: u32) -> Real {
    2.0 * core::f64::consts::PI * (k as Real) / (candidates as Real)
}

/// Largest eigenvalue of the symmetric 2×2 [[a, b], [b, c]].
fn max_eigen2(a: Real, b: Real, c: Real) -> Real {
    let h = 0.5 * (a + c);
    let d = 0.5 * (a - c);
    h + sqrt(d * d + b * b)
}

/// eᵀ·P·f for 3×3 P.
fn quad(p: &[[Real; 3]; 3], e: DVec3, f: DVec3) -> Real {
    let pe = DVec3::new(
        p[0][0] * f.x + p[0][1] * f.y + p[0][2] * f.z,
        p[1][0] * f.x + p[1][1] * f.y + p[1][2] * f.z,
        p[2][0] * f.x + p[2][1] * f.y + p[2][2] * f.z,
    );
    e.dot(pe)
}

impl RobustLaw {
    /// The robust law with `options`, checked once.
    pub fn new(options: RobustOptions) -> Result<Self, OptionError> {
        options.validate()?;
        Ok(Self {
            options,
            law: Law::new(options.law)?,
        })
    }

    /// Its options.
    pub fn options(&self) -> &RobustOptions {
        &self.options
    }

    /// The paper's law it is built on.
    pub fn paper(&self) -> &Law {
        &self.law
    }

    /// The intruder of greatest threat state ξ among those the robust law
    /// acts on, and the command against it (MODEL §6 "Multiple
    /// intruders", ties to the earlier one); `None` when it acts on none.
    /// Each intruder comes with the caller's id for it, the tracker's
    /// uncertainty and the memory kept of it. An intruder the law refuses
    /// (not finite, bad radius) gets an inactive command and is passed
    /// over. The command is [`RobustLaw::command_or_wait`]'s. No
    /// allocation.
    pub fn select_priority<I>(
        &self,
        own: &Body,
        capability: &Capability,
        intruders: I,
    ) -> Option<(usize, RobustCommand)>
    where
        I: IntoIterator<Item = (usize, Body, Option<Covariance>, Memory)>,
    {
        let mut best: Option<(usize, RobustCommand)> = None;
        for (id, intruder, uncertainty, memory) in intruders {
            // An inactive command is passed over, so the waiting one need
            // not compare the planes past the first that shows the wait:
            // an active command is the full evaluation's, bit for bit (its
            // time needed at least the law's).
            let c = self.command_or_wait(own, &intruder, uncertainty.as_ref(), capability, memory);
            if c.command.is_active()
                && best.is_none_or(|(_, b)| c.command.threat_state > b.command.threat_state)
            {
                best = Some((id, c));
            }
        }
        best
    }

    /// The correction horizon t_h (MODEL §9.1), s: the time the vehicle
    /// needs at full authority to move the closest-approach point by the
    /// largest margin the law can ask for (the cap, `max_fraction`·R),
    /// plus the delay τ, times the activation factor. The acceleration is
    /// the capability's largest, bounded by its turn rate times the own
    /// speed (|v × a|/|v|² ≤ ω). An error of the estimated miss that the
    /// tracker removes before t_h from closest approach is corrected by a
    /// later evaluation of the law; only the error the vehicle has no time
    /// left to correct needs a margin. +∞ when the vehicle cannot move it.
    pub fn correction_horizon(
        &self,
        own_velocity: DVec3,
        capability: &Capability,
        protected_radius: Real,
    ) -> Real {
        let o = &self.options;
        let factor = match o.activation {
            Activation::Time { factor } => factor,
            Activation::Zone => 1.0,
        };
        let a = capability
            .max_acceleration
            .min(capability.max_turn_rate * norm(own_velocity));
        let largest = o.margin.max_fraction * protected_radius;
        if !(a > 0.0) {
            return Real::INFINITY;
        }
        factor * (sqrt(2.0 * largest / a) + o.delay_s)
    }

    /// The margin m for relative state `rel` (MODEL §9), m, before the cap:
    /// the floor, plus `sigmas`·σ_y with σ_y² = λ_max(P_r⊥ + t²·P_v⊥) the
    /// tracker's uncertainty of the miss across v, t = min(t_cpa,
    /// `horizon`) (the [`RobustLaw::correction_horizon`] with
    /// [`MarginOptions::horizon`], +∞ to propagate to closest approach),
    /// plus v_t·τ. While `engaged` (the law was acting on this intruder),
    /// with [`MarginOptions::process_noise`], σ_y² also holds q·t³/3, the
    /// growth of the position error the track's own model predicts over t
    /// from the intruder's unpredicted acceleration
    /// ([`Covariance::process_noise`]; MODEL §9.1): the covariance says how
    /// well the intruder's present state is known, the process noise how
    /// far from the straight line it may move before the vehicle can no
    /// longer correct. It sizes the engaged law's sphere (the exit of the
    /// hysteresis), not the entry: before acting, a manoeuvre the tracker
    /// sees is met by a later evaluation, with the time the activation
    /// keeps in hand; a release near closest approach is not revisited in
    /// time.
    pub fn margin(
        &self,
        rel: &Relative,
        uncertainty: Option<&Covariance>,
        horizon: Real,
        engaged: bool,
    ) -> Real {
        let m = &self.options.margin;
        let mut margin = m.floor;
        let v = rel.own_velocity_in_intruder;
        if m.sigmas > 0.0 && rel.speed > 0.0 {
            if let Some(cov) = uncertainty {
                let t_cpa = (-rel.own_in_intruder.dot(v) / (rel.speed * rel.speed)).max(0.0);
                let t = t_cpa.min(horizon);
                // An orthonormal basis (e1, e2) of the plane across v.
                let w = v / rel.speed;
                let helper = if w.x.abs() < 0.9 { DVec3::X } else { DVec3::Y };
                let e1 = w.cross(helper).normalize();
                let e2 = w.cross(e1);
                let t2 = t * t;
                let p =
                    |e: DVec3, f: DVec3| quad(&cov.position, e, f) + t2 * quad(&cov.velocity, e, f);
                let mut var = max_eigen2(p(e1, e1), p(e1, e2), p(e2, e2));
                // Isotropic, so it adds to the largest eigenvalue as it is.
                if engaged && m.process_noise && !(cov.process_noise <= 0.0) {
                    var += cov.process_noise * t2 * t / 3.0;
                }
                // An uncertainty that is not a number, or infinite, says
                // nothing of the miss: the margin takes its cap.
                if var.is_nan() || var == Real::INFINITY {
                    margin = Real::INFINITY;
                } else if var > 0.0 {
                    margin += m.sigmas * sqrt(var);
                }
            }
        }
        if m.delay {
            margin += rel.tangential_speed.abs() * self.options.delay_s;
        }
        margin
    }

    /// The command of `own` against `intruder` (world frame; the intruder
    /// as estimated), with the tracker's `uncertainty` of it, what the own
    /// vehicle can deliver and what the law remembers of this intruder.
    /// Never panics, never returns a non-finite number. With every piece
    /// off ([`RobustOptions::paper`]) it returns [`Law::command`] exactly.
    pub fn command(
        &self,
        own: &Body,
        intruder: &Body,
        uncertainty: Option<&Covariance>,
        capability: &Capability,
        memory: Memory,
    ) -> RobustCommand {
        self.command_between::<false>(own, intruder, uncertainty, capability, memory)
    }

    fn command_between<const WAITS: bool>(
        &self,
        own: &Body,
        intruder: &Body,
        uncertainty: Option<&Covariance>,
        capability: &Capability,
        memory: Memory,
    ) -> RobustCommand {
        self.command_of::<WAITS>(
            Relative::between(own, intruder),
            own.velocity,
            own.radius + intruder.radius,
            uncertainty,
            capability,
            memory,
            |clearance| screen(own, intruder, clearance),
        )
    }

    /// True when [`RobustLaw::command`] with the same arguments is certain
    /// not to act (it is idle, or waits for its time-based activation),
    /// found at the cost of the reference plane alone where the law waits
    /// on it, and of the planes up to the first that shows the wait
    /// otherwise; false when it acts.
    pub fn idle_for(
        &self,
        own: &Body,
        intruder: &Body,
        uncertainty: Option<&Covariance>,
        capability: &Capability,
        memory: Memory,
    ) -> bool {
        !self
            .command_or_wait(own, intruder, uncertainty, capability, memory)
            .command
            .is_active()
    }

    /// [`RobustLaw::command`], except where the law waits for its
    /// time-based activation: there it stops at the first candidate plane
    /// that shows the wait (the reference plane first) and returns the
    /// idle command with that plane's time needed, at least the law's (the
    /// least over the planes), so that its [`RobustLaw::slack`] is at most
    /// the law's. An active command is [`RobustLaw::command`]'s, bit for
    /// bit (the command, margin, aim, times to closest approach and to
    /// collide, plane), but for its time needed: the planes past the
    /// reference are compared only where one of them could replace it (a
    /// bound on every plane's miss, |y| + ½·a·t_go², a the most the command
    /// or the vehicle gives) or show the wait (engaged, or with an
    /// activation other than time, none can; otherwise a bound on every
    /// plane's time needed, √(2·(aim − |y|)/a_max), shows whether one can),
    /// and where none can do either the time needed is the reference's, at
    /// least the law's. It is what [`RobustLaw::select_priority`]
    /// evaluates.
    pub fn command_or_wait(
        &self,
        own: &Body,
        intruder: &Body,
        uncertainty: Option<&Covariance>,
        capability: &Capability,
        memory: Memory,
    ) -> RobustCommand {
        self.command_between::<true>(own, intruder, uncertainty, capability, memory)
    }

    /// The time the law has in hand before its time-based activation, s
    /// (MODEL §9.1): t_c − factor·(T + τ), t_c the time to collide with
    /// the aim sphere and T the time needed, for a command that waits
    /// (`Idle(NotYet)`); `None` for any other command, or with another
    /// activation.
    pub fn slack(&self, c: &RobustCommand) -> Option<Real> {
        match self.options.activation {
            Activation::Time { factor }
                if c.command.status == CommandStatus::Idle(IdleReason::NotYet) =>
            {
                Some(c.time_to_collide - factor * (c.time_needed + self.options.delay_s))
            }
            _ => None,
        }
    }

    /// [`RobustLaw::command`] from the relative state a tracker gives:
    /// r = p_A − p_B \[3\] (`own_in_intruder`), v = v_A − v_B \[7\]
    /// (`own_velocity_in_intruder`), the own world-frame velocity (for the
    /// actuation and the limits) and the hit radius r_A + r_B; the
    /// protected radius is that plus the law's clearance. The input is
    /// checked as [`crate::screen_pair`] checks it (and the own velocity
    /// must be finite).
    #[allow(clippy::too_many_arguments)]
    pub fn command_relative(
        &self,
        own_in_intruder: DVec3,
        own_velocity_in_intruder: DVec3,
        own_velocity: DVec3,
        hit_radius: Real,
        uncertainty: Option<&Covariance>,
        capability: &Capability,
        memory: Memory,
    ) -> RobustCommand {
        let (r, v) = (own_in_intruder, own_velocity_in_intruder);
        self.command_of::<false>(
            Relative::from_vectors(r, v),
            own_velocity,
            hit_radius,
            uncertainty,
            capability,
            memory,
            |clearance| {
                if is_finite(own_velocity) {
                    screen_pair(r, v, hit_radius, clearance)
                } else {
                    Screen::invalid(InvalidInput::NonFiniteState)
                }
            },
        )
    }

    /// The command for relative state `rel`, the own velocity, the hit
    /// radius, and `screen_with(clearance)` the screen against the sphere
    /// of radius hit + clearance (which checks the input).
    /// With `WAITS`, it returns as soon as one plane shows that the law
    /// waits (the time-based activation: the time needed is the least over
    /// the planes, so at most that plane's), the reference plane first,
    /// with that plane's time needed; otherwise it is the full evaluation.
    #[allow(clippy::too_many_arguments)]
    fn command_of<const WAITS: bool>(
        &self,
        rel: Relative,
        own_velocity: DVec3,
        hit_radius: Real,
        uncertainty: Option<&Covariance>,
        capability: &Capability,
        memory: Memory,
        screen_with: impl Fn(Real) -> Screen,
    ) -> RobustCommand {
        let o = &self.options;
        let base_clearance = o.law.clearance;
        let r_p = hit_radius + base_clearance;
        let speed2 = rel.speed * rel.speed;
        let closing_dot = rel.own_in_intruder.dot(rel.own_velocity_in_intruder);
        let t_cpa = if closing_dot < 0.0 && speed2 > 0.0 {
            -closing_dot / speed2
        } else {
            Real::INFINITY
        };
        let cap = o.margin.max_fraction * r_p;
        let margin = {
            let horizon = if o.margin.horizon && uncertainty.is_some() {
                self.correction_horizon(own_velocity, capability, r_p)
            } else {
                Real::INFINITY
            };
            let m = self.margin(&rel, uncertainty, horizon, memory.engaged);
            if m.is_nan() || !r_p.is_finite() {
                0.0
            } else {
                m.min(cap).max(0.0)
            }
        };
        let engaged = memory.engaged && o.hysteresis > 0.0;
        let aim = if engaged {
            (r_p + margin) * (1.0 + o.hysteresis)
        } else {
            r_p + margin
        };
        let clearance = base_clearance + (aim - r_p);
        let threat = screen_with(clearance);
        let mut command = self.law.command_screen(own_velocity, &threat);
        let mut out = RobustCommand {
            command,
            margin,
            aim_radius: aim,
            time_to_cpa: t_cpa,
            time_to_collide: t_cpa,
            time_needed: 0.0,
            plane: 0,
        };
        if !command.is_active() {
            return out;
        }
        let time_activation = matches!(o.activation, Activation::Time { .. });
        let limit_aware = matches!(o.plane, PlaneChoice::LimitAware { .. });
        if !time_activation && !limit_aware && !(margin > 0.0) {
            return out;
        }
        let v = rel.own_velocity_in_intruder;
        let r = rel.own_in_intruder;
        let w = v / rel.speed;
        // The miss vector at closest approach (straight flight): r + v·t_cpa.
        let y = if t_cpa.is_finite() {
            r + v * t_cpa
        } else {
            r - w * r.dot(w)
        };
        // Time to collide with the aim sphere on the straight line (its
        // entry, \[13\] for the sphere of radius R + m): the miss must be
        // open by then, not by closest approach.
        let y_len = norm(y);
        let t_collide = if t_cpa.is_finite() && y_len < aim {
            (t_cpa - sqrt(aim * aim - y_len * y_len) / rel.speed).max(0.0)
        } else {
            t_cpa
        };
        let t_go = if t_collide.is_finite() {
            (t_collide - o.delay_s).max(0.0)
        } else {
            0.0
        };
        let Some(paper_plane) = evasion_plane_of(
            r,
            v,
            rel.distance,
            rel.speed,
            rel.tangential_speed * rel.distance,
            o.law.degenerate_turn,
            o.law.plane_epsilon,
        ) else {
            return out;
        };
        // The reference plane: the paper's pushes the closest point along
        // the estimated miss vector ŷ, whose direction is the tracker's
        // noise when |ŷ| is within the margin (near a collision course).
        // With a margin, the push is along ŷ + m·ĉ instead, ĉ the unit
        // direction right of v, level (v × up, made across v): the paper's
        // plane when |ŷ| ≫ m, a convention both vehicles share when
        // |ŷ| ≪ m, and smooth in between, so that noise cannot reverse the
        // push. It is odd in (r, v), as ŷ is: two vehicles running the law
        // push each other apart.
        let mut reference = paper_plane.axis;
        if margin > 0.0 {
            let c = DVec3::new(v.y, -v.x, 0.0);
            let c = c - w * c.dot(w);
            let c_len = norm(c);
            let s = y + c * (margin / c_len.max(Real::MIN_POSITIVE));
            let s_len = norm(s);
            if c_len > 0.0 && s_len > 0.0 {
                // n × v̂ = ŝ for n = v̂ × ŝ (ŝ ⊥ v̂).
                reference = w.cross(s / s_len);
            }
        }
        let candidates = match o.plane {
            PlaneChoice::LimitAware { candidates } => candidates,
            PlaneChoice::Unique => 1,
        };
        // Right of the own heading (ENU: v × up), the tie-break that makes
        // two vehicles running this law pick complementary planes.
        let right = DVec3::new(own_velocity.y, -own_velocity.x, 0.0);
        let right_len = norm(right) + Real::MIN_POSITIVE;
        // What every plane shares: the velocities' norms, the geometry.
        let shared = Shared {
            reference,
            w,
            velocities: Velocities::new(own_velocity, v),
            rate: command.rate,
            actuation: o.law.actuation,
            capability: *capability,
            y,
            t_go,
            aim,
            right,
            right_len,
        };
        // The sine and cosine of candidate k's rotation about v.
        let turn = |k: u32| {
            if candidates == 12 {
                TWELVE[k as usize]
            } else {
                let angle = rotation_angle(k, candidates);
                (sin(angle), cos(angle))
            }
        };
        let rate = command.rate;
        let (mut best_k, mut best) = (0u32, evaluate_plane(&shared, None));
        // With `WAITS`: a plane whose time needed shows that the law waits.
        // factor ≥ 0: factor·(t + τ) grows with t, so the least time over
        // the planes waits whenever one plane's does.
        let wait_factor = match o.activation {
            Activation::Time { factor } if WAITS && !engaged && factor >= 0.0 => Some(factor),
            _ => None,
        };
        let proves_wait = |t_needed: Real| {
            wait_factor.is_some_and(|factor| factor * (t_needed + o.delay_s) < t_collide)
        };
        let waiting = |mut out: RobustCommand, t_needed: Real| {
            out.time_needed = t_needed;
            out.time_to_collide = t_collide;
            out.command = Command::idle(
                CommandStatus::Idle(IdleReason::NotYet),
                command.threat_state,
            );
            out
        };
        if proves_wait(best.time_needed) {
            return waiting(out, best.time_needed);
        }
        // The time needed is the least over the planes compared: the
        // vehicle can open the miss in whichever plane its limits favour,
        // so the law need not start before the fastest of them requires.
        let mut time_needed = best.time_needed;
        // Another plane must open the miss clearly further (1 % of the aim)
        // to replace the reference.
        let mut best_score = best.score + 0.01 * aim;
        // With `WAITS`, the others need not be compared where none can
        // score above the reference's bar nor show the wait (every plane's
        // time needed is too long for it, or the time decides nothing:
        // engaged, or another activation): the command is the same, and the
        // time needed the reference's, at least the least.
        let settled = |best_score: Real| {
            WAITS
                && best_score >= score_bound(&shared, y_len)
                && (engaged
                    || !time_activation
                    || wait_factor
                        .is_some_and(|f| f * (time_bound(&shared, y_len) + o.delay_s) >= t_collide))
        };
        if limit_aware && !(best.reached >= aim) && !settled(best_score) {
            // The reference plane does not reach the aim: compare the others.
            // Each plane judged in its order; Some when it shows the wait.
            let mut judge = |k: u32, e: &Candidate| {
                time_needed = time_needed.min(e.time_needed);
                if proves_wait(e.time_needed) {
                    return Some(e.time_needed);
                }
                if e.score > best_score {
                    best_score = e.score;
                    best = *e;
                    best_k = k;
                }
                None
            };
            // Where a plane may show the wait, one at a time (most waits
            // show at the first planes); where every plane is compared,
            // LANES at a time (the same bits).
            if wait_factor.is_some() {
                for k in 1..candidates {
                    if let Some(t) = judge(k, &evaluate_plane(&shared, Some(turn(k)))) {
                        return waiting(out, t);
                    }
                }
            } else {
                for first in (1..candidates).step_by(LANES) {
                    let n = ((candidates - first) as usize).min(LANES);
                    let (mut sines, mut cosines) = ([0.0; LANES], [1.0; LANES]);
                    for l in 0..n {
                        (sines[l], cosines[l]) = turn(first + l as u32);
                    }
                    let planes = evaluate_lanes(&shared, &sines, &cosines, &[false; LANES]);
                    for (k, e) in (first..).zip(&planes[..n]) {
                        if let Some(t) = judge(k, e) {
                            return waiting(out, t);
                        }
                    }
                }
            }
        }
        out.time_needed = time_needed;
        out.time_to_collide = t_collide;
        if let Activation::Time { factor } = o.activation {
            if !engaged && factor * (time_needed + o.delay_s) < t_collide {
                out.command = Command::idle(
                    CommandStatus::Idle(IdleReason::NotYet),
                    command.threat_state,
                );
                return out;
            }
            // At least the rate that opens the miss in the time left.
            if t_go > 0.0 {
                let dir = best.acceleration / norm(best.acceleration).max(Real::MIN_POSITIVE);
                let across = norm(dir - w * dir.dot(w)).max(1e-3);
                let s_need = {
                    let s = (dir - w * dir.dot(w)) / across;
                    needed_shift(y, s, aim)
                };
                let a_need = 2.0 * s_need / (t_go * t_go) / across;
                let per_rate = norm(best.acceleration) / rate.max(Real::MIN_POSITIVE);
                if per_rate > 0.0 {
                    let rate_need = a_need / per_rate;
                    if rate_need > command.rate {
                        let capped = rate_need.min(o.law.max_turn_rate);
                        command.saturated |= rate_need > o.law.max_turn_rate;
                        command.rate = capped;
                        best.acceleration *= capped / rate;
                    }
                }
            }
        }
        let plane = EvasionPlane {
            axis: best.axis,
            kind: paper_plane.kind,
        };
        if best_k != 0 || reference != paper_plane.axis || command.rate != rate {
            let (acc, _) = actuate(own_velocity, v, &plane, command.rate, o.law.actuation);
            command.axis = best.axis;
            let delivered = capability.deliverable(own_velocity, acc);
            command.acceleration = delivered;
            command.delivered_rate = match o.law.actuation {
                Actuation::Relative if delivered == acc => command.rate,
                _ => delivered.dot(best.axis.cross(v)) / speed2,
            };
        }
        out.command = command;
        out.plane = best_k;
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{rotate_about, rotate_about_by};

    fn candidate_bits(c: &Candidate) -> [u64; 9] {
        [
            c.axis.x,
            c.axis.y,
            c.axis.z,
            c.acceleration.x,
            c.acceleration.y,
            c.acceleration.z,
            c.reached,
            c.time_needed,
            c.score,
        ]
        .map(f64::to_bits)
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(3000))]
        /// The planes evaluated LANES at a time are each the one-plane
        /// evaluation (the comparison's branches, taken), bit for bit:
        /// every actuation, the own vehicle at rest, every envelope
        /// boundary (at the climb, descent, speed and turn limits, or
        /// none), misses inside and outside the aim, the reference lane
        /// among turned ones.
        #[test]
        fn candidate_lanes_are_the_one_plane_evaluation(
            own in proptest::array::uniform3(proptest::prop_oneof![
                1 => proptest::strategy::Just(0.0), 4 => -20.0f64..20.0]),
            rel in proptest::array::uniform3(-40.0f64..40.0),
            reference in proptest::array::uniform3(-1.0f64..1.0),
            y in proptest::array::uniform3(-30.0f64..30.0),
            rate in proptest::prop_oneof![1 => proptest::strategy::Just(0.0), 4 => 0.0f64..2.0],
            mode in 0u8..3,
            min_efficiency in 0.0f64..1.0,
            limits in proptest::array::uniform6(proptest::prop_oneof![
                1 => proptest::strategy::Just(f64::INFINITY),
                1 => proptest::strategy::Just(0.0),
                3 => 0.0f64..20.0]),
            t_go in proptest::prop_oneof![1 => proptest::strategy::Just(0.0), 4 => 0.0f64..30.0],
            aim in 1.0f64..40.0,
            angles in proptest::collection::vec(0.0f64..6.3, LANES),
            reference_lane in 0usize..LANES + 1,
        ) {
            let (own, rel) = (DVec3::from_array(own), DVec3::from_array(rel));
            let w = rel.normalize_or(DVec3::X);
            let actuation = match mode {
                0 => Actuation::Relative,
                1 => Actuation::Gyroscopic,
                _ => Actuation::SpeedPreserving { min_efficiency },
            };
            let right = DVec3::new(own.y, -own.x, 0.0);
            let capability = Capability {
                max_acceleration: limits[0],
                max_turn_rate: limits[1],
                // The smallest speed a fraction of the largest.
                min_speed: if limits[2].is_finite() { limits[2] * 0.2 } else { 0.0 },
                max_speed: limits[3],
                max_climb_rate: limits[4],
                max_descent_rate: limits[5],
            };
            let shared = Shared {
                reference: DVec3::from_array(reference).normalize_or(DVec3::Z),
                w,
                velocities: Velocities::new(own, rel),
                rate,
                actuation,
                capability,
                y: DVec3::from_array(y),
                t_go,
                aim,
                right,
                right_len: norm(right) + Real::MIN_POSITIVE,
            };
            let s: [Real; LANES] = core::array::from_fn(|l| sin(angles[l]));
            let c: [Real; LANES] = core::array::from_fn(|l| cos(angles[l]));
            let is_reference = core::array::from_fn(|l| l == reference_lane);
            let lanes = evaluate_lanes::<LANES>(&shared, &s, &c, &is_reference);
            for l in 0..LANES {
                let turn = (!is_reference[l]).then_some((s[l], c[l]));
                let expected = evaluate_plane(&shared, turn);
                proptest::prop_assert_eq!(candidate_bits(&lanes[l]), candidate_bits(&expected), "lane {}", l);
            }
            // No plane scores above the bound that lets the law keep the
            // reference without comparing the others.
            let bound = score_bound(&shared, norm(shared.y));
            let relative_or_gyroscopic = mode < 2;
            proptest::prop_assert!(
                !bound.is_nan() || !(limits[0].is_finite() || relative_or_gyroscopic),
                "a finite rate and limits give a bound: {}", bound
            );
            // Nor does any need less time than the bound that lets a law
            // that the reference does not show waiting act without them.
            let least = time_bound(&shared, norm(shared.y));
            proptest::prop_assert!(!least.is_nan() || !(limits[0] > 0.0), "a finite miss and a largest acceleration give a bound: {}", least);
            for (l, plane) in lanes.iter().enumerate() {
                proptest::prop_assert!(!(plane.score > bound), "lane {}: {} above {}", l, plane.score, bound);
                proptest::prop_assert!(!(plane.time_needed < least), "lane {}: {} below {}", l, plane.time_needed, least);
            }
        }
    }

    /// The plane that pushes the closest point straight outward with no
    /// limit in the way reaches |y| + ½·a·t², gets the whole tie-break
    /// (its acceleration points right of the heading) and needs the least
    /// time there is: the bounds hold it, by their allowances. Own and
    /// relative velocity north at 10 m/s, the miss 5 m east, n = −z: a =
    /// rate·|n × v| = 0.2·10 = 2 m/s² east; t_go = 3 s gives 5 + ½·2·9 =
    /// 14 m; with the largest acceleration, 5 m/s², the 25 m to the aim of
    /// 30 m take √(2·25/5) s.
    #[test]
    fn the_outward_plane_is_within_the_bounds_by_their_allowances() {
        let v = DVec3::new(0.0, 10.0, 0.0);
        let right = DVec3::new(v.y, -v.x, 0.0);
        let aim = 30.0;
        let shared = Shared {
            reference: DVec3::new(0.0, 0.0, -1.0),
            w: v / 10.0,
            velocities: Velocities::new(v, v),
            rate: 0.2,
            actuation: Actuation::Relative,
            capability: Capability {
                max_acceleration: 5.0,
                ..Capability::UNLIMITED
            },
            y: DVec3::new(5.0, 0.0, 0.0),
            t_go: 3.0,
            aim,
            right,
            right_len: norm(right) + Real::MIN_POSITIVE,
        };
        let plane = evaluate_plane(&shared, None);
        // Its time needed is the least there can be: the whole largest
        // acceleration outward, no bound on the room, 25 m to open.
        assert_eq!(plane.time_needed, sqrt(2.0 * 25.0 / 5.0));
        assert_eq!(
            time_bound(&shared, norm(shared.y)),
            sqrt(10.0) * (1.0 - 1e-9)
        );
        assert!(plane.time_needed >= time_bound(&shared, norm(shared.y)));
        assert_eq!(plane.reached, 14.0);
        assert_eq!(plane.score, 14.0 + 1e-9 * aim);
        let bound = score_bound(&shared, norm(shared.y));
        assert_eq!(bound, 14.0 * (1.0 + 1e-9) + 2e-9 * aim);
        assert!(plane.score <= bound);
        // The command's own acceleration bounds it below the vehicle's:
        // with rate 1 (10 m/s² asked) the vehicle's 5 m/s² is the bound.
        let fast = Shared {
            rate: 1.0,
            ..shared
        };
        assert_eq!(
            score_bound(&fast, norm(fast.y)),
            (5.0 + 0.5 * 5.0 * 9.0) * (1.0 + 1e-9) + 2e-9 * aim
        );
        // Not finite: no bound, and no comparison with it holds.
        let lost = Shared {
            y: DVec3::new(Real::NAN, 0.0, 0.0),
            ..shared
        };
        assert!(score_bound(&lost, norm(lost.y)).is_nan());
    }

    use crate::law::LawOptions;

    fn law(o: RobustOptions) -> RobustLaw {
        RobustLaw::new(o).unwrap()
    }

    /// A head-on pass at 10 m/s each from 400 m, the intruder `offset` m to
    /// the side, with σ_r² = 1 m², σ_v² = 0.25 (m/s)² on every axis and
    /// process noise `q`, and 5 m/s², 1 rad/s of the own vehicle.
    fn head_on(offset: Real, q: Real) -> (Body, Body, Covariance, Capability) {
        let own = Body::new(
            DVec3::new(0.0, -400.0, 0.0),
            DVec3::new(0.0, 10.0, 0.0),
            0.5,
        );
        let intruder = Body::new(
            DVec3::new(offset, 0.0, 0.0),
            DVec3::new(0.0, -10.0, 0.0),
            0.5,
        );
        let cov = Covariance {
            position: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            velocity: [[0.25, 0.0, 0.0], [0.0, 0.25, 0.0], [0.0, 0.0, 0.25]],
            process_noise: q,
        };
        let cap = Capability {
            max_acceleration: 5.0,
            max_turn_rate: 1.0,
            ..Capability::UNLIMITED
        };
        (own, intruder, cov, cap)
    }

    #[test]
    fn every_piece_off_is_the_paper_law() {
        let a = Body::new(DVec3::new(0.0, -30.0, 0.0), DVec3::new(0.0, 6.0, 0.0), 10.0);
        let b = Body::new(DVec3::new(-28.0, 0.0, 1.0), DVec3::new(6.0, 0.0, 0.0), 10.0);
        let o = LawOptions::with_gain(1.0, 5.0);
        let robust = law(RobustOptions::paper(o));
        let c = robust.command(&a, &b, None, &Capability::UNLIMITED, Memory::default());
        assert_eq!(c.command, Law::new(o).unwrap().command(&a, &b));
        assert_eq!(c.margin, 0.0);
        assert_eq!(c.aim_radius, 25.0);
    }

    #[test]
    fn time_needed_inverts_displacement() {
        for &(a, room, t) in &[(5.0, 100.0, 3.0), (5.0, 2.0, 3.0), (1.0, 0.5, 10.0)] {
            let d = displacement(a, room, t);
            assert!((time_for(a, room, d) - t).abs() < 1e-12, "{a} {room} {t}");
        }
        // ½·5·2² = 10 m within the room; beyond it, room·(t − room/2a).
        assert_eq!(displacement(5.0, 100.0, 2.0), 10.0);
        assert_eq!(displacement(5.0, 2.0, 3.0), 2.0 * (3.0 - 0.2));
        assert_eq!(time_for(5.0, 0.0, 1.0), Real::INFINITY);
    }

    #[test]
    fn velocity_room_of_the_envelope() {
        let c = Capability {
            max_climb_rate: 5.0,
            max_descent_rate: 3.0,
            max_speed: 15.0,
            ..Capability::UNLIMITED
        };
        let v = DVec3::new(10.0, 0.0, -2.0);
        assert_eq!(c.velocity_room(v, DVec3::Z, false), 7.0);
        assert_eq!(c.velocity_room(v, -DVec3::Z, false), 1.0);
        // Along +y: |(10, s, −2)| = 15 → s = √(225 − 104) = 11.
        assert!((c.velocity_room(v, DVec3::Y, false) - 121.0_f64.sqrt()).abs() < 1e-12);
        // Turning on the speed shell, only the vertical slab bounds it.
        assert_eq!(c.velocity_room(v, DVec3::Y, true), Real::INFINITY);
    }

    #[test]
    fn the_margin_is_reported_and_moves_the_aim() {
        let a = Body::new(DVec3::new(0.0, -80.0, 0.0), DVec3::new(0.0, 10.0, 0.0), 0.5);
        let b = Body::new(DVec3::new(5.0, 0.0, 0.0), DVec3::ZERO, 0.5);
        let mut o = RobustOptions::new(LawOptions::with_gain(2.0, 24.0));
        o.activation = Activation::Zone;
        o.law.zone = crate::law::EvasionZone::Radius(150.0);
        o.delay_s = 0.1;
        let i = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        let cov = Covariance {
            position: i,
            velocity: [[0.0; 3]; 3],
            process_noise: 0.0,
        };
        let c = law(o).command(
            &a,
            &b,
            Some(&cov),
            &Capability::UNLIMITED,
            Memory::default(),
        );
        // σ_y = 1 m → 2 m; v_t·τ = 10·sin ψ·0.1 with sin ψ = 5/√(6425).
        let vt = 10.0 * 5.0 / (6425.0_f64).sqrt();
        assert!((c.margin - (2.0 + vt * 0.1)).abs() < 1e-12, "{}", c.margin);
        assert!((c.aim_radius - (25.0 + c.margin)).abs() < 1e-12);
        assert!(c.command.is_active());
    }

    #[test]
    fn time_activation_waits_then_acts() {
        let b = Body::new(DVec3::ZERO, DVec3::ZERO, 0.5);
        let mut o = RobustOptions::new(LawOptions::with_gain(2.0, 24.0));
        o.law.zone = crate::law::EvasionZone::Radius(150.0);
        o.margin = MarginOptions::NONE;
        let cap = Capability {
            max_acceleration: 5.0,
            ..Capability::UNLIMITED
        };
        let l = law(o);
        // Head-on at 10 m/s: needs 25 m of shift, T = √(2·25/5) = √10 s.
        let far = Body::new(
            DVec3::new(0.0, -140.0, 0.0),
            DVec3::new(0.0, 10.0, 0.0),
            0.5,
        );
        let c = l.command(&far, &b, None, &cap, Memory::default());
        assert_eq!(c.command.status, CommandStatus::Idle(IdleReason::NotYet));
        assert!(
            (c.time_needed - 10.0_f64.sqrt()).abs() < 1e-9,
            "{}",
            c.time_needed
        );
        let near = Body::new(DVec3::new(0.0, -60.0, 0.0), DVec3::new(0.0, 10.0, 0.0), 0.5);
        let c = l.command(&near, &b, None, &cap, Memory::default());
        assert!(c.command.is_active());
        // It asks at least for what opens the miss in the time left.
        assert!(c.command.rate * 10.0 >= 2.0 * 25.0 / 36.0 - 1e-9);
    }

    #[test]
    fn a_removed_climb_turns_the_plane() {
        // The miss is vertical (B below the line of v), and the vehicle is at
        // its descent... climb limit: the paper's plane asks for a climb.
        let own = Body::new(DVec3::new(0.0, -60.0, 0.0), DVec3::new(0.0, 10.0, 0.0), 0.5);
        let b = Body::new(DVec3::new(0.0, 0.0, -3.0), DVec3::ZERO, 0.5);
        let mut o = RobustOptions::new(LawOptions::with_gain(2.0, 24.0));
        o.law.zone = crate::law::EvasionZone::Radius(150.0);
        o.margin = MarginOptions::NONE;
        o.activation = Activation::Zone;
        let free = law(o).command(&own, &b, None, &Capability::UNLIMITED, Memory::default());
        assert_eq!(free.plane, 0);
        assert!(free.command.acceleration.z > 0.0);
        let no_climb = Capability {
            max_acceleration: 5.0,
            max_climb_rate: 0.0,
            ..Capability::UNLIMITED
        };
        let limited = law(o).command(&own, &b, None, &no_climb, Memory::default());
        assert_ne!(limited.plane, 0);
        assert!(
            limited.command.acceleration.z <= 1e-9,
            "{}",
            limited.command.acceleration
        );
        assert!(limited.command.acceleration.length() > 0.0);
    }

    /// Fixed-wing campaign encounter 5235: near a collision course the
    /// direction of the estimated miss ŷ is the tracker's noise, and the
    /// paper's plane (push along ŷ) reversed the push from one evaluation
    /// to the next (the vehicle's acceleration chattered and the intruder
    /// hit it). With a margin the push is along ŷ + m·ĉ: two estimates a
    /// few centimetres apart on either side of the line of v push the same
    /// way.
    #[test]
    fn regression_fixed_wing_5235_noise_reverses_the_push() {
        let own = Body::new(DVec3::new(0.0, -60.0, 0.0), DVec3::new(0.0, 10.0, 0.0), 0.5);
        let mut o = RobustOptions::new(LawOptions::with_gain(2.0, 24.0));
        o.law.zone = crate::law::EvasionZone::Radius(150.0);
        o.activation = Activation::Zone;
        o.plane = PlaneChoice::Unique;
        o.margin = MarginOptions {
            floor: 5.0,
            ..MarginOptions::NONE
        };
        let sense = |l: &RobustLaw, z: Real| {
            let b = Body::new(DVec3::new(0.0, 0.0, z), DVec3::ZERO, 0.5);
            let c = l.command(&own, &b, None, &Capability::UNLIMITED, Memory::default());
            assert!(c.command.is_active());
            c.command.axis.cross(DVec3::Y)
        };
        let robust = law(o);
        let (up, down) = (sense(&robust, 0.05), sense(&robust, -0.05));
        assert!(up.dot(down) > 0.99, "{up} {down}");
        // Both push right of v (east for v north), the shared convention.
        assert!(up.x > 0.99, "{up}");
        // The paper's plane reverses between the two estimates.
        let paper = law(RobustOptions::paper(o.law));
        let (up, down) = (sense(&paper, 0.05), sense(&paper, -0.05));
        assert!(up.dot(down) < -0.99, "{up} {down}");
    }

    /// The table of the twelve default rotations is libm's sin and cos,
    /// bit for bit, and rotates to the same bits as computing them.
    #[test]
    fn the_twelve_rotations_are_libms() {
        use crate::math::{cos, sin};
        let (v, axis) = (
            DVec3::new(0.3, -1.2, 0.7),
            DVec3::new(1.0, 2.0, -0.5).normalize(),
        );
        for (k, &(s, c)) in TWELVE.iter().enumerate() {
            let angle = rotation_angle(k as u32, 12);
            assert_eq!(
                (s.to_bits(), c.to_bits()),
                (sin(angle).to_bits(), cos(angle).to_bits()),
                "k = {k}"
            );
            let (a, b) = (rotate_about_by(v, axis, s, c), rotate_about(v, axis, angle));
            assert_eq!(
                a.to_array().map(Real::to_bits),
                b.to_array().map(Real::to_bits)
            );
        }
    }

    /// The velocity uncertainty counts only over the correction horizon:
    /// a head-on at 20 m/s from 400 m (t_cpa = 20 s), R = 25 m, isotropic
    /// covariances 1 m² and 0.25 (m/s)², a vehicle of 5 m/s² and 1 rad/s
    /// flying 10 m/s (a = min(5, 1·10) = 5), τ = 0.1 s, factor 1.5: t_h =
    /// 1.5·(√(2·12.5/5) + 0.1) = 3.504 s, σ_y² = 1 + t_h²·0.25, m = 2σ_y
    /// plus v_t·τ (v_t = 0) = 4.0347… m; to closest approach it would be
    /// 2·√(1 + 400·0.25) = 20.1 m, capped at R/2 = 12.5 m (the fixed-wing
    /// campaign's excess alerts came from such capped margins on young
    /// tracks, with t_cpa of 15–25 s).
    #[test]
    fn the_velocity_uncertainty_counts_over_the_correction_horizon() {
        let (own, intruder, cov, cap) = head_on(0.0, 0.0);
        let mut o = RobustOptions::new(LawOptions::with_gain(2.0, 24.0));
        o.law.zone = crate::law::EvasionZone::Radius(1000.0);
        o.delay_s = 0.1;
        let t_h = 1.5 * (sqrt(2.0 * 12.5 / 5.0) + 0.1);
        let l = law(o);
        assert!((l.correction_horizon(own.velocity, &cap, 25.0) - t_h).abs() < 1e-12);
        let c = l.command(&own, &intruder, Some(&cov), &cap, Memory::default());
        let want = 2.0 * sqrt(1.0 + t_h * t_h * 0.25);
        assert!((c.margin - want).abs() < 1e-12, "{} {want}", c.margin);
        assert!((want - 4.034_7).abs() < 1e-4);
        o.margin.horizon = false;
        let c = law(o).command(&own, &intruder, Some(&cov), &cap, Memory::default());
        assert_eq!(c.margin, 12.5);
    }

    /// A covariance (or, engaged, a process noise) that is not finite says
    /// nothing of the miss: the margin takes its cap R/2 (it took none, the
    /// paper's sphere, before).
    #[test]
    fn non_finite_covariance_means_the_cap_not_no_margin() {
        let mut o = RobustOptions::new(LawOptions::with_gain(2.0, 24.0));
        o.law.zone = crate::law::EvasionZone::Radius(1000.0);
        for bad in [Real::NAN, Real::INFINITY] {
            for k in 0..4 {
                let (own, intruder, mut cov, _) = head_on(0.0, 0.0);
                match k {
                    0 => cov.position[0][0] = bad,
                    1 => cov.velocity[2][2] = bad,
                    2 => cov.position[0][1] = bad,
                    _ => cov.process_noise = bad,
                }
                let engaged = Memory { engaged: true };
                let unlimited = Capability::UNLIMITED;
                let c = law(o).command(&own, &intruder, Some(&cov), &unlimited, engaged);
                assert_eq!(c.margin, 12.5, "{bad} in entry {k}");
            }
        }
    }

    /// Engaged, the law's margin also counts the growth q·t_h³/3 of the
    /// track's model over the correction horizon (the intruder's
    /// unpredicted acceleration; isotropic, so the largest eigenvalue grows
    /// by it), and it lets the intruder go only once that sphere is clear. A head-on pass
    /// missing by 32 m, R = 25 m, σ_r² = 1 m², σ_v² = 0.25 (m/s)², q = 1
    /// m²/s³, zone activation (factor 1), t_h = √(2·12.5/5) + 0.1 = 2.336 s:
    /// entry margin 2·√(1 + 0.25·t_h²) = 3.075 m, aim engaged (25 +
    /// 3.075)·1.1 = 30.88 m < 32 m, so the entry margin would let it go;
    /// the engaged margin 2·√(1 + 0.25·t_h² + t_h³/3) = 5.143 m, aim 33.16
    /// m > 32 m, holds it. Not engaged, off, or q = 0: idle.
    #[test]
    fn the_process_noise_widens_the_exit_over_the_correction_horizon() {
        let (own, intruder, mut cov, cap) = head_on(32.0, 1.0);
        let mut o = RobustOptions::new(LawOptions::with_gain(2.0, 24.0));
        o.law.zone = crate::law::EvasionZone::Radius(1000.0);
        o.activation = Activation::Zone;
        o.margin.delay = false;
        o.delay_s = 0.1;
        let t_h = sqrt(2.0 * 12.5 / 5.0) + 0.1;
        let entry = 2.0 * sqrt(1.0 + 0.25 * t_h * t_h);
        let exit = 2.0 * sqrt(1.0 + 0.25 * t_h * t_h + t_h * t_h * t_h / 3.0);
        assert!((entry - 3.0753).abs() < 1e-4 && (exit - 5.1435).abs() < 1e-4);
        assert!((25.0 + entry) * 1.1 < 32.0 && (25.0 + exit) * 1.1 > 32.0);
        let engaged = Memory { engaged: true };
        let c = law(o).command(&own, &intruder, Some(&cov), &cap, engaged);
        assert!(c.command.is_active(), "{:?}", c.command.status);
        assert!((c.margin - exit).abs() < 1e-12, "{} {exit}", c.margin);
        assert!((c.aim_radius - (25.0 + exit) * 1.1).abs() < 1e-12);
        let c = law(o).command(&own, &intruder, Some(&cov), &cap, Memory::default());
        assert!(!c.command.is_active());
        assert!((c.margin - entry).abs() < 1e-12, "entry: {}", c.margin);
        o.margin.process_noise = false;
        let c = law(o).command(&own, &intruder, Some(&cov), &cap, engaged);
        assert!(!c.command.is_active());
        assert!((c.margin - entry).abs() < 1e-12);
        o.margin.process_noise = true;
        cov.process_noise = 0.0;
        let c = law(o).command(&own, &intruder, Some(&cov), &cap, engaged);
        assert!(!c.command.is_active());
        assert!((c.margin - entry).abs() < 1e-12);
    }

    /// 200 m apart, closing at 20 m/s, 3 m off along x, the own vehicle at
    /// 10 m/s under a 5 m/s² and 15 m/s envelope: the aim is the protected
    /// radius 2 + 5 plus the floor 3; t_cpa = 10 s and the line meets the
    /// aim sphere at t_c = 10 − √(10² − 3²)/20 = 9.523030 s; the reference
    /// plane pushes along x, the shift needed is 10 − 3 = 7 m, the room
    /// along x is √(15² − 10²) = 11.18 m/s, and 7 ≤ 11.18²/(2·5), so the
    /// time needed is √(2·7/5) = 1.673320 s; the slack is t_c − 1.5·(T +
    /// 0.1) = 6.863050 s.
    #[test]
    fn slack_is_the_time_to_the_aim_less_the_time_needed_and_the_delay() {
        let mut o = RobustOptions::new(LawOptions::with_gain(2.0, 5.0));
        o.delay_s = 0.1;
        o.margin.floor = 3.0;
        o.margin.delay = false;
        o.activation = Activation::Time { factor: 1.5 };
        o.law.zone = crate::law::EvasionZone::Radius(1000.0);
        let law = RobustLaw::new(o).unwrap();
        let own = Body::new(DVec3::ZERO, DVec3::new(0.0, 10.0, 0.0), 1.0);
        let intruder = Body::new(
            DVec3::new(3.0, 200.0, 0.0),
            DVec3::new(0.0, -10.0, 0.0),
            1.0,
        );
        let cap = Capability {
            max_acceleration: 5.0,
            max_speed: 15.0,
            ..Capability::UNLIMITED
        };
        let c = law.command_or_wait(&own, &intruder, None, &cap, Memory::default());
        assert_eq!(c.command.status, CommandStatus::Idle(IdleReason::NotYet));
        assert_eq!(c.aim_radius, 10.0);
        let t_c = 10.0 - 91.0_f64.sqrt() / 20.0;
        assert!(
            (c.time_to_collide - t_c).abs() < 1e-12,
            "{}",
            c.time_to_collide
        );
        let t_needed = 2.8_f64.sqrt();
        assert!(
            (c.time_needed - t_needed).abs() < 1e-12,
            "{}",
            c.time_needed
        );
        let s = law.slack(&c).unwrap();
        assert!((s - (t_c - 1.5 * (t_needed + 0.1))).abs() < 1e-12, "{s}");
        assert!((s - 6.863_050).abs() < 1e-6, "{s}");
        // The full evaluation waits with the same slack: the reference
        // plane is the fastest here.
        let full = law.command(&own, &intruder, None, &cap, Memory::default());
        assert_eq!(law.slack(&full), Some(s));
        // Engaged, the law acts: no slack.
        let engaged = law.command_or_wait(&own, &intruder, None, &cap, Memory { engaged: true });
        assert!(engaged.command.is_active());
        assert_eq!(law.slack(&engaged), None);
        // Zone activation: no slack either.
        let mut z = o;
        z.activation = Activation::Zone;
        let zoned = RobustLaw::new(z).unwrap();
        assert_eq!(zoned.slack(&c), None);
    }

    /// The envelope's boundaries, where `deliverable` cuts by a sign: the
    /// climb rate 5, the descent rate 3, the speed 15, the least speed 4.
    #[test]
    fn on_boundary_is_where_deliverable_cuts() {
        let cap = Capability {
            max_acceleration: 5.0,
            max_turn_rate: 1.5,
            min_speed: 4.0,
            max_speed: 15.0,
            max_climb_rate: 5.0,
            max_descent_rate: 3.0,
        };
        let inside = DVec3::new(8.0, 0.0, 1.0);
        assert!(!cap.on_boundary(inside));
        assert!(cap.on_boundary(DVec3::new(8.0, 0.0, 5.0)));
        assert!(cap.on_boundary(DVec3::new(8.0, 0.0, -3.0)));
        assert!(!cap.on_boundary(DVec3::new(8.0, 0.0, -2.999)));
        assert!(cap.on_boundary(DVec3::new(12.0, 9.0, 0.0))); // |v| = 15
        assert!(cap.on_boundary(DVec3::new(4.0, 0.0, 0.0)));
        assert!(!cap.on_boundary(DVec3::new(4.001, 0.0, 0.0)));
        assert!(!Capability::UNLIMITED.on_boundary(inside));
        // At every boundary a component across it is removed by its sign;
        // inside nothing is.
        let up = DVec3::new(0.0, 0.0, 1.0);
        assert_eq!(cap.deliverable(inside, up), up);
        assert_eq!(cap.deliverable(DVec3::new(8.0, 0.0, 5.0), up), DVec3::ZERO);
        assert_eq!(
            cap.deliverable(DVec3::new(8.0, 0.0, -3.0), -up),
            DVec3::ZERO
        );
        assert_eq!(
            cap.deliverable(DVec3::new(4.0, 0.0, 0.0), DVec3::new(-1.0, 0.0, 0.0)),
            DVec3::ZERO
        );
    }

    #[test]
    fn time_needed_is_that_of_the_fastest_plane() {
        let own = Body::new(
            DVec3::new(0.0, -100.0, 0.0),
            DVec3::new(0.0, 10.0, 0.0),
            0.5,
        );
        let b = Body::new(DVec3::new(0.0, 0.0, -3.0), DVec3::ZERO, 0.5);
        let mut o = RobustOptions::new(LawOptions::with_gain(2.0, 24.0));
        o.law.zone = crate::law::EvasionZone::Radius(150.0);
        o.margin = MarginOptions::NONE;
        o.hysteresis = 0.0;
        let cap = Capability {
            max_acceleration: 5.0,
            max_climb_rate: 0.0,
            ..Capability::UNLIMITED
        };
        let c = law(o).command(&own, &b, None, &cap, Memory::default());
        let d: Real = (625.0_f64 - 9.0).sqrt();
        assert!(
            (c.time_needed - (2.0 * d / 5.0).sqrt()).abs() < 1e-9,
            "{}",
            c.time_needed
        );
        // t_c = t_cpa − √(R² − y²)/|v| = 10 − 2.482 s > 1.5 · 3.151 s.
        assert!((c.time_to_collide - (10.0 - d / 10.0)).abs() < 1e-9);
        assert_eq!(c.command.status, CommandStatus::Idle(IdleReason::NotYet));
    }

    #[test]
    fn deliverable_removes_what_crosses_the_envelope() {
        let c = Capability {
            max_climb_rate: 5.0,
            max_descent_rate: 3.0,
            max_speed: 15.0,
            ..Capability::UNLIMITED
        };
        let a = DVec3::new(1.0, 2.0, 3.0);
        // Inside the envelope: unchanged.
        assert_eq!(c.deliverable(DVec3::new(0.0, 10.0, 0.0), a), a);
        // At the climb limit the climb goes, a descent stays.
        assert_eq!(
            c.deliverable(DVec3::new(0.0, 10.0, 5.0), a),
            DVec3::new(1.0, 2.0, 0.0)
        );
        assert_eq!(c.deliverable(DVec3::new(0.0, 10.0, 5.0), -a), -a);
        // At the maximum speed (15 m/s along y) the push along v goes.
        assert_eq!(
            c.deliverable(DVec3::new(0.0, 15.0, 0.0), a),
            DVec3::new(1.0, 0.0, 3.0)
        );
    }

    /// The evasion-plane test of the MAVLink companion with its 5 m margin:
    /// the intruder passes below, the own vehicle climbs at its limit. The
    /// reference plane (ŷ + m·ĉ, 74° above level) and its 30° rotations all
    /// have a climb in them except those that push down; judged by what
    /// the vehicle delivers (the climb removed), a level turn opens the
    /// miss and is chosen, and the command asks for no climb.
    #[test]
    fn a_removed_climb_with_a_margin_turns_level() {
        let own = Body::new(DVec3::ZERO, DVec3::new(0.0, 10.0, 5.0), 0.5);
        let b = Body::new(
            DVec3::new(0.0, 60.0, -3.0),
            DVec3::new(0.0, -10.0, 0.0),
            0.5,
        );
        let mut o = RobustOptions::new(LawOptions::with_gain(3.0, 24.0));
        o.law.zone = crate::law::EvasionZone::Radius(150.0);
        o.margin = MarginOptions {
            floor: 5.0,
            max_fraction: 1e9,
            ..MarginOptions::NONE
        };
        o.activation = Activation::Zone;
        o.hysteresis = 0.0;
        let cap = Capability {
            max_acceleration: 5.0,
            max_turn_rate: 1.5,
            max_speed: 15.0,
            max_climb_rate: 5.0,
            max_descent_rate: 3.0,
            ..Capability::UNLIMITED
        };
        let c = law(o).command(&own, &b, None, &cap, Memory::default());
        assert_ne!(c.plane, 0);
        assert_eq!(c.command.acceleration.z, 0.0, "{}", c.command.acceleration);
        assert!(
            c.command.acceleration.x.abs() > 0.1,
            "{}",
            c.command.acceleration
        );
    }
}
