//! Vehicle limits and the saturation of the avoidance command.
//!
//! The law of MODEL §6 asks for an acceleration of any size. A real vehicle has
//! a maximum acceleration, a maximum turn rate of its velocity, a speed
//! envelope (a fixed wing stalls below its minimum speed) and climb and
//! descent rate limits. [`saturate`] turns the commanded acceleration into one
//! the vehicle can fly without changing what the command means:
//!
//! 1. **Envelope boundaries.** When the vehicle is at a boundary of its speed
//!    envelope or of its vertical-rate limits and the command pushes across it,
//!    only the component of the command along that boundary's normal (the
//!    velocity direction for the speed envelope, world up for the vertical
//!    limits) is removed. Every other component is kept. This is reported.
//! 2. **Magnitude.** The whole vector is then scaled by one factor
//!    `s ∈ (0, 1]` so that `|a| ≤ max_acceleration` and the turn rate of the
//!    velocity `|v × a| / |v|²` stays within `max_turn_rate`. A single scale
//!    factor keeps the direction, the sign and the evasion plane of the command
//!    exactly; no component is ever clipped on its own.
//!
//! Between two evaluations (an RK4 step) a vehicle near a boundary can still
//! cross it by O(dt²); [`VehicleLimits::project_velocity`] brings the velocity
//! back after each step, and the simulator reports the size of that
//! correction.

use evade_core::{Actuation, DVec3};

/// The physical limits of one vehicle, SI units. `f64::INFINITY` means "no
/// limit" for the maxima; 0 for `min_speed`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VehicleLimits {
    /// Largest magnitude of the commanded acceleration, m/s² (> 0).
    pub max_acceleration: f64,
    /// Largest rate of rotation of the velocity vector, |v × a| / |v|², rad/s
    /// (> 0). Not applied at zero speed (the direction is undefined there).
    pub max_turn_rate: f64,
    /// Smallest speed, m/s (≥ 0); a fixed wing's stall margin.
    pub min_speed: f64,
    /// Largest speed, m/s (≥ `min_speed`).
    pub max_speed: f64,
    /// Largest upward vertical speed, m/s (≥ 0).
    pub max_climb_rate: f64,
    /// Largest downward vertical speed (a positive number), m/s (≥ 0).
    pub max_descent_rate: f64,
}

/// A sampled controller of one vehicle: the law is evaluated every
/// `period_s` and its command applied `latency_s` later (a delay line), held
/// in between. Both are rounded to whole integration steps.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControlLoop {
    /// Control period, s (≥ dt).
    pub period_s: f64,
    /// Actuation latency: a command computed at t is applied from
    /// t + latency, s (≥ 0).
    pub latency_s: f64,
}

/// Named vehicle presets of the scenario files and of `evade envelope`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Preset {
    /// A small multirotor (about 1–2 kg class quadcopter).
    Multirotor,
    /// A small fixed wing (about 2–3 m span, 5–15 kg class).
    FixedWing,
}

impl Preset {
    /// Both presets, in order.
    pub const ALL: [Preset; 2] = [Preset::Multirotor, Preset::FixedWing];

    /// The preset's name in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::Multirotor => "multirotor",
            Self::FixedWing => "fixed-wing",
        }
    }

    /// The preset of a name, `None` for an unknown one.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|p| p.name() == name)
    }

    /// The preset's limits.
    ///
    /// - `multirotor`: max acceleration 5 m/s² (about 27° of tilt at full
    ///   thrust margin), turn rate 1.5 rad/s, speed 0–15 m/s, climb 5 m/s,
    ///   descent 3 m/s (descending into its own downwash limits a multirotor
    ///   more than climbing).
    /// - `fixed-wing`: max acceleration 4 m/s² (a load factor of about 1.08 g,
    ///   a gentle 22° bank), turn rate 0.5 rad/s, speed 12–30 m/s (stall
    ///   margin to maximum level speed), climb 4 m/s, descent 4 m/s.
    pub fn limits(self) -> VehicleLimits {
        match self {
            Self::Multirotor => VehicleLimits {
                max_acceleration: 5.0,
                max_turn_rate: 1.5,
                min_speed: 0.0,
                max_speed: 15.0,
                max_climb_rate: 5.0,
                max_descent_rate: 3.0,
            },
            Self::FixedWing => VehicleLimits {
                max_acceleration: 4.0,
                max_turn_rate: 0.5,
                min_speed: 12.0,
                max_speed: 30.0,
                max_climb_rate: 4.0,
                max_descent_rate: 4.0,
            },
        }
    }

    /// The actuation that suits the vehicle: relative for a multirotor (it can
    /// accelerate in any direction), speed-preserving for a fixed wing (it
    /// turns its velocity but can barely change its speed).
    pub fn actuation(self) -> Actuation {
        match self {
            Self::Multirotor => Actuation::Relative,
            Self::FixedWing => Actuation::SpeedPreserving {
                min_efficiency: 0.1,
            },
        }
    }

    /// A typical forbidden-sphere radius, m: 0.5 for the multirotor, 1.5 for
    /// the fixed wing (half its span).
    pub fn radius(self) -> f64 {
        match self {
            Self::Multirotor => 0.5,
            Self::FixedWing => 1.5,
        }
    }
}

/// Which limits shaped one saturated command (bit flags, also written as an
/// integer in the time-series CSV: bit 0 acceleration, 1 turn rate, 2 minimum
/// speed, 3 maximum speed, 4 climb, 5 descent).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct LimitFlags(pub u8);

impl LimitFlags {
    /// The acceleration magnitude limit scaled the command.
    pub const ACCELERATION: u8 = 1;
    /// The turn-rate limit scaled the command.
    pub const TURN_RATE: u8 = 2;
    /// At the minimum speed: the decelerating component was removed.
    pub const MIN_SPEED: u8 = 4;
    /// At the maximum speed: the accelerating component was removed.
    pub const MAX_SPEED: u8 = 8;
    /// At the climb limit: the upward component was removed.
    pub const CLIMB: u8 = 16;
    /// At the descent limit: the downward component was removed.
    pub const DESCENT: u8 = 32;

    /// True when no limit acted.
    pub fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// True when flag `bit` is set.
    pub fn has(self, bit: u8) -> bool {
        self.0 & bit != 0
    }

    /// True when an envelope boundary (speed or vertical rate) removed a
    /// component.
    pub fn envelope(self) -> bool {
        self.0 & (Self::MIN_SPEED | Self::MAX_SPEED | Self::CLIMB | Self::DESCENT) != 0
    }
}

/// The result of [`saturate`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Saturated {
    /// The acceleration the vehicle flies, m/s².
    pub acceleration: DVec3,
    /// The single scale factor of step 2, in (0, 1] (1 when not scaled).
    pub scale: f64,
    /// |applied| / |commanded| in [0, 1] (1 for a zero command).
    pub fraction: f64,
    /// Which limits acted.
    pub flags: LimitFlags,
}

impl Saturated {
    /// True when any limit changed the command.
    pub fn is_saturated(&self) -> bool {
        !self.flags.is_empty()
    }
}

/// Relative slack of the envelope boundaries: a state within this fraction of
/// a boundary counts as on it.
const BOUNDARY_SLACK: f64 = 1e-9;

impl VehicleLimits {
    /// No limits at all.
    pub const UNLIMITED: Self = Self {
        max_acceleration: f64::INFINITY,
        max_turn_rate: f64::INFINITY,
        min_speed: 0.0,
        max_speed: f64::INFINITY,
        max_climb_rate: f64::INFINITY,
        max_descent_rate: f64::INFINITY,
    };

    /// Checks every limit's domain; the error names the offending field.
    pub fn validate(&self) -> Result<(), (&'static str, String)> {
        let pos = |name: &'static str, x: f64| {
            if x > 0.0 && !x.is_nan() {
                Ok(())
            } else {
                Err((name, format!("must be positive, found {x}")))
            }
        };
        let nonneg = |name: &'static str, x: f64| {
            if x >= 0.0 && !x.is_nan() {
                Ok(())
            } else {
                Err((name, format!("must be non-negative, found {x}")))
            }
        };
        pos("max_acceleration", self.max_acceleration)?;
        pos("max_turn_rate", self.max_turn_rate)?;
        nonneg("max_climb_rate", self.max_climb_rate)?;
        nonneg("max_descent_rate", self.max_descent_rate)?;
        if !(self.min_speed.is_finite() && self.min_speed >= 0.0) {
            return Err((
                "min_speed",
                format!(
                    "must be a non-negative finite number, found {}",
                    self.min_speed
                ),
            ));
        }
        if !(self.max_speed >= self.min_speed && self.max_speed > 0.0) {
            return Err((
                "max_speed",
                format!(
                    "must be positive and at least min_speed = {}, found {}",
                    self.min_speed, self.max_speed
                ),
            ));
        }
        Ok(())
    }

    /// Why velocity `v` is outside the envelope, or `None` when inside
    /// (within a relative slack of 1e-9).
    pub fn envelope_violation(&self, v: DVec3) -> Option<String> {
        let speed = v.length();
        let tol = |x: f64| x * BOUNDARY_SLACK + 1e-12;
        if speed < self.min_speed - tol(self.min_speed) {
            return Some(format!("speed {speed} below min_speed {}", self.min_speed));
        }
        if speed > self.max_speed + tol(self.max_speed) {
            return Some(format!("speed {speed} above max_speed {}", self.max_speed));
        }
        if v.z > self.max_climb_rate + tol(self.max_climb_rate) {
            return Some(format!(
                "vertical speed {} above max_climb_rate {}",
                v.z, self.max_climb_rate
            ));
        }
        if -v.z > self.max_descent_rate + tol(self.max_descent_rate) {
            return Some(format!(
                "descent rate {} above max_descent_rate {}",
                -v.z, self.max_descent_rate
            ));
        }
        None
    }

    /// The velocity brought back into the envelope: the vertical speed clamped
    /// to [−descent, climb], then the speed to [min, max] (raising the speed
    /// through the horizontal component, so the vertical clamp holds). Returns
    /// `v` unchanged (bit for bit) when it is inside.
    pub fn project_velocity(&self, v: DVec3) -> DVec3 {
        let mut out = v;
        if out.z > self.max_climb_rate {
            out.z = self.max_climb_rate;
        } else if out.z < -self.max_descent_rate {
            out.z = -self.max_descent_rate;
        }
        let speed = out.length();
        if speed > self.max_speed {
            out *= self.max_speed / speed;
        } else if speed < self.min_speed {
            let h = DVec3::new(out.x, out.y, 0.0);
            let hl = h.length();
            let need = self.min_speed * self.min_speed - out.z * out.z;
            if hl > 0.0 && need > 0.0 {
                let k = need.sqrt() / hl;
                out.x *= k;
                out.y *= k;
            } else if speed > 0.0 {
                out *= self.min_speed / speed;
            }
        }
        out
    }
}

/// Removes from `a` its components along the unit normals `normals` (at most
/// two, Gram–Schmidt orthonormalised).
fn remove_components(a: DVec3, normals: &[DVec3]) -> DVec3 {
    let mut basis: [DVec3; 2] = [DVec3::ZERO; 2];
    let mut k = 0;
    for &n in normals {
        let mut e = n;
        for b in &basis[..k] {
            e -= *b * e.dot(*b);
        }
        let l = e.length();
        if l > 1e-12 && k < 2 {
            basis[k] = e / l;
            k += 1;
        }
    }
    let mut out = a;
    for b in &basis[..k] {
        out -= *b * out.dot(*b);
    }
    out
}

/// The acceleration a vehicle with `limits`, flying `velocity`, can apply for
/// the command `commanded` (see the module documentation). Never returns a
/// non-finite vector: a non-finite command gives zero.
pub fn saturate(limits: &VehicleLimits, velocity: DVec3, commanded: DVec3) -> Saturated {
    let zero = Saturated {
        acceleration: DVec3::ZERO,
        scale: 1.0,
        fraction: 1.0,
        flags: LimitFlags::default(),
    };
    if !commanded.is_finite() || !velocity.is_finite() {
        return Saturated {
            fraction: 0.0,
            ..zero
        };
    }
    if commanded == DVec3::ZERO {
        return zero;
    }
    if clearly_within(limits, velocity, commanded) {
        return Saturated {
            acceleration: commanded,
            ..zero
        };
    }
    saturate_on_boundaries(limits, velocity, commanded)
}

/// True when `commanded` is certainly flown as it is from `velocity` (what
/// [`saturate_on_boundaries`] would decide, without its square roots): off
/// the climb and descent limits or not pushing out of them, and, compared
/// on squares with a relative margin of 1e-9 (far beyond their rounding),
/// well inside the speed boundaries, the acceleration and the turn rate.
/// Numbers out of 1e-100..1e100 (where squares lose their precision) go to
/// the general path.
fn clearly_within(l: &VehicleLimits, v: DVec3, c: DVec3) -> bool {
    const MARGIN: f64 = 1e-9;
    let (s2, c2) = (v.length_squared(), c.length_squared());
    if !(s2 > 1e-100 && s2 < 1e100 && c2 < 1e100) {
        return false;
    }
    let at = |x: f64, bound: f64| x >= bound - (bound * BOUNDARY_SLACK + 1e-12);
    let b_max = l.max_speed - (l.max_speed * BOUNDARY_SLACK + 1e-12);
    let b_min = l.min_speed * (1.0 + BOUNDARY_SLACK);
    let below_max = b_max > 0.0 && s2 < b_max * b_max * (1.0 - MARGIN);
    let above_min = !(l.min_speed > 0.0) || s2 > b_min * b_min * (1.0 + MARGIN);
    let climb_free = !(at(v.z, l.max_climb_rate) && c.z > 0.0);
    let descent_free = !(at(-v.z, l.max_descent_rate) && c.z < 0.0);
    let magnitude_free = c2 < l.max_acceleration * l.max_acceleration * (1.0 - MARGIN);
    let turn = l.max_turn_rate * s2;
    let turn_free = v.cross(c).length_squared() < turn * turn * (1.0 - MARGIN);
    below_max && above_min && climb_free && descent_free && magnitude_free && turn_free
}

/// True when every velocity `manoeuvre` can reach from `v` lies clearly
/// inside `limits` and its acceleration is clearly within them, so that
/// [`saturate`] flies it as it is all along (with the margins of its
/// square-root-free check): the horizontal speed stays |v_h|, the vertical
/// rate between v_z and the target c, the acceleration's magnitude is
/// largest at the start
/// ([`crate::guidance::Manoeuvre::acceleration_bound`]) and the turn rate
/// at most |a|/|v|.
pub fn manoeuvre_within(
    limits: &VehicleLimits,
    manoeuvre: &crate::guidance::Manoeuvre,
    v: DVec3,
) -> bool {
    const MARGIN: f64 = 1e-9;
    let l = limits;
    let (lo_z, hi_z) = (v.z.min(manoeuvre.climb_rate), v.z.max(manoeuvre.climb_rate));
    let h2 = v.x * v.x + v.y * v.y;
    let z2_min = if lo_z <= 0.0 && hi_z >= 0.0 {
        0.0
    } else {
        (lo_z * lo_z).min(hi_z * hi_z)
    };
    let (s2_min, s2_max) = (h2 + z2_min, h2 + (lo_z * lo_z).max(hi_z * hi_z));
    let a = manoeuvre.acceleration_bound(v);
    if !(s2_min > 1e-100 && s2_max < 1e100 && a < 1e50) {
        return false;
    }
    // Below `at`'s boundary of a vertical-rate limit, with the margin.
    let below = |x: f64, bound: f64| {
        let b = bound - (bound * BOUNDARY_SLACK + 1e-12);
        x < b - (b.abs() * MARGIN + 1e-12)
    };
    let b_max = l.max_speed - (l.max_speed * BOUNDARY_SLACK + 1e-12);
    let b_min = l.min_speed * (1.0 + BOUNDARY_SLACK);
    b_max > 0.0
        && s2_max < b_max * b_max * (1.0 - MARGIN)
        && (!(l.min_speed > 0.0) || s2_min > b_min * b_min * (1.0 + MARGIN))
        && below(hi_z, l.max_climb_rate)
        && below(-lo_z, l.max_descent_rate)
        && a * a < l.max_acceleration * l.max_acceleration * (1.0 - MARGIN)
        && a * a < l.max_turn_rate * l.max_turn_rate * s2_min * (1.0 - MARGIN)
}

/// [`saturate`] for a finite, non-zero command that may meet a limit.
fn saturate_on_boundaries(limits: &VehicleLimits, velocity: DVec3, commanded: DVec3) -> Saturated {
    let mut flags = 0u8;
    let speed = velocity.length();
    let at = |x: f64, bound: f64| x >= bound - (bound * BOUNDARY_SLACK + 1e-12);
    let at_max_speed = speed > 0.0 && at(speed, limits.max_speed);
    let at_min_speed =
        speed > 0.0 && limits.min_speed > 0.0 && speed <= limits.min_speed * (1.0 + BOUNDARY_SLACK);
    // The direction of flight, needed only on the speed boundaries.
    let unit = if at_max_speed || at_min_speed {
        velocity / speed
    } else {
        DVec3::ZERO
    };
    // Step 1: envelope boundaries, active set grown until nothing pushes out.
    let mut normals: [DVec3; 2] = [DVec3::ZERO; 2];
    let mut count = 0;
    let mut a = commanded;
    for _ in 0..3 {
        let mut added = false;
        let checks: [(bool, DVec3, u8); 4] = [
            (at_max_speed, unit, LimitFlags::MAX_SPEED),
            (at_min_speed, -unit, LimitFlags::MIN_SPEED),
            (
                at(velocity.z, limits.max_climb_rate),
                DVec3::Z,
                LimitFlags::CLIMB,
            ),
            (
                at(-velocity.z, limits.max_descent_rate),
                -DVec3::Z,
                LimitFlags::DESCENT,
            ),
        ];
        for (active, outward, bit) in checks {
            if active && flags & bit == 0 && a.dot(outward) > 0.0 && count < 2 {
                normals[count] = outward;
                count += 1;
                flags |= bit;
                added = true;
                a = remove_components(commanded, &normals[..count]);
            }
        }
        if !added {
            break;
        }
    }
    // Step 2: one scale factor for the magnitude limits.
    let mut scale = 1.0f64;
    let mag = a.length();
    if mag > limits.max_acceleration {
        scale = limits.max_acceleration / mag;
        flags |= LimitFlags::ACCELERATION;
    }
    if speed > 0.0 {
        let turn = velocity.cross(a).length() / (speed * speed);
        let allowed = limits.max_turn_rate;
        if turn * scale > allowed {
            scale = allowed / turn;
            flags |= LimitFlags::TURN_RATE;
        }
    }
    // Nothing removed and nothing scaled: the command itself, all of it
    // (|c|/|c| is 1, or NaN where |c| overflows or underflows, which
    // min(1) makes 1).
    if count == 0 && !(scale < 1.0) {
        return Saturated {
            acceleration: commanded,
            scale,
            fraction: 1.0,
            flags: LimitFlags(flags),
        };
    }
    let out = if scale < 1.0 { a * scale } else { a };
    let fraction = (out.length() / commanded.length()).min(1.0);
    Saturated {
        acceleration: out,
        scale,
        fraction,
        flags: LimitFlags(flags),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// A value at `base` moved by `k` of a few relative steps around the
    /// boundary slack (1e-9), the fast path's margin (1e-9) and rounding.
    fn near(base: f64, k: i32, unit: u8) -> f64 {
        let rel = [1e-16, 1e-12, 5e-10, 1e-9, 2e-9, 1e-6, 1e-2][unit as usize % 7];
        base * (1.0 + f64::from(k) * rel)
    }

    proptest! {
        /// A manoeuvre `manoeuvre_within` accepts is flown as it is at every
        /// velocity it reaches: `saturate` returns its acceleration unchanged
        /// along the closed-form path, up to a minute of it.
        #[test]
        fn an_accepted_manoeuvre_is_never_saturated_along_its_path(
            preset in 0usize..2,
            speed in 0.0f64..1.1, heading in -3.2f64..3.2, vz in -1.1f64..1.1,
            turn in -0.6f64..0.6, climb in -1.1f64..1.1, tc in 0.3f64..5.0,
            times in prop::collection::vec(0.0f64..60.0, 12),
        ) {
            let l = Preset::ALL[preset].limits();
            let m = crate::guidance::Manoeuvre {
                start: 0.0,
                turn_rate: turn,
                climb_rate: climb * l.max_climb_rate,
                time_constant: tc,
            };
            let s = l.min_speed + speed * (l.max_speed - l.min_speed);
            let z = (vz * l.max_climb_rate).clamp(-0.9 * s, 0.9 * s);
            let h = (s * s - z * z).sqrt();
            let (sin, cos) = libm::sincos(heading);
            let v = DVec3::new(h * cos, h * sin, z);
            if manoeuvre_within(&l, &m, v) {
                for t in times {
                    let w = m.flown(v, t).1;
                    let a = m.acceleration(t, w);
                    let out = saturate(&l, w, a);
                    prop_assert_eq!(out.acceleration, a, "t {} w {:?}", t, w);
                    prop_assert_eq!(out.flags.0, 0);
                    prop_assert_eq!(l.project_velocity(w), w);
                }
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(20_000))]
        /// The square-root-free path (`clearly_within`) gives what the
        /// general one gives, bit for bit, with speeds, climb rates,
        /// accelerations and turn rates at and around every boundary.
        #[test]
        fn fast_path_of_saturate_gives_the_bits_of_the_general_path(
            preset in 0usize..2,
            heading in -3.2f64..3.2,
            ks in -4i32..5, us in 0u8..7, kz in -4i32..5, uz in 0u8..7,
            ka in -4i32..5, ua in 0u8..7, kt in -4i32..5, ut in 0u8..7,
            which in 0u8..4, climb_sign in prop::bool::ANY, along in -1.0f64..1.0,
        ) {
            let l = Preset::ALL[preset].limits();
            // A speed at (or near) the top, the bottom or inside the envelope,
            // a vertical rate at (or near) the climb or descent limit, or level.
            let speed = match which {
                0 => near(l.max_speed, ks, us),
                1 => near(l.min_speed.max(0.5), ks, us),
                _ => 0.5 * (l.min_speed + l.max_speed),
            };
            let vz_limit = if climb_sign { l.max_climb_rate } else { -l.max_descent_rate };
            let vz = if which == 3 { 0.0 } else { near(vz_limit, kz, uz).clamp(-speed, speed) };
            let h = (speed * speed - vz * vz).max(0.0).sqrt();
            let (sin, cos) = libm::sincos(heading);
            let v = DVec3::new(h * cos, h * sin, vz);
            // A command at (or near) the acceleration limit or the turn-rate
            // limit, across the velocity with a part along it and vertical.
            let across = DVec3::new(-sin, cos, 0.0);
            let dir = (across + v.normalize_or_zero() * along + DVec3::Z * (along * 0.3)).normalize();
            let by_turn = l.max_turn_rate * speed;
            let mag = if kt % 2 == 0 {
                near(l.max_acceleration, ka, ua)
            } else {
                near(by_turn, kt, ut)
            };
            let c = dir * mag;
            let fast = saturate(&l, v, c);
            let general = saturate_on_boundaries(&l, v, c);
            let bits = |s: &Saturated| (
                s.acceleration.to_array().map(f64::to_bits),
                s.scale.to_bits(),
                s.fraction.to_bits(),
                s.flags.0,
            );
            prop_assert_eq!(bits(&fast), bits(&general), "v {:?} c {:?}", v, c);
        }
    }

    #[test]
    fn scaling_keeps_the_direction() {
        let l = Preset::Multirotor.limits();
        let v = DVec3::new(0.0, 6.0, 0.0);
        let a = DVec3::new(20.0, 0.0, 1.0);
        let s = saturate(&l, v, a);
        assert!(s.flags.has(LimitFlags::ACCELERATION));
        assert!((s.acceleration.length() - 5.0).abs() < 1e-12);
        assert!(s.acceleration.cross(a).length() < 1e-12);
        assert!(s.acceleration.dot(a) > 0.0);
    }

    #[test]
    fn envelope_removes_only_the_violating_component() {
        let l = Preset::FixedWing.limits();
        // At max speed, level: a forward-and-sideways command loses its
        // forward part only.
        let v = DVec3::new(0.0, 30.0, 0.0);
        let s = saturate(&l, v, DVec3::new(1.0, 2.0, 0.0));
        assert!(s.flags.has(LimitFlags::MAX_SPEED));
        assert_eq!(s.acceleration, DVec3::new(1.0, 0.0, 0.0));
        // At the climb limit: the upward part goes.
        let v = DVec3::new(0.0, 20.0, 4.0);
        let s = saturate(&l, v, DVec3::new(1.0, 0.0, 1.0));
        assert!(s.flags.has(LimitFlags::CLIMB));
        assert_eq!(s.acceleration, DVec3::new(1.0, 0.0, 0.0));
    }

    #[test]
    fn projection_is_identity_inside() {
        let l = Preset::FixedWing.limits();
        let v = DVec3::new(3.0, 15.0, -2.0);
        assert_eq!(l.project_velocity(v), v);
        let p = l.project_velocity(DVec3::new(0.0, 5.0, 6.0));
        assert!((p.length() - 12.0).abs() < 1e-12 && p.z == 4.0);
        assert!(l.envelope_violation(p).is_none());
    }
}
