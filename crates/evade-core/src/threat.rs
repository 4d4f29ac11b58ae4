//! Angles of the encounter, threat detection and the threat state: MODEL §4–5,
//! equations \[22\]–\[29\].

use crate::kinematics::{Body, Relative};
use crate::math::{asin, atan2, is_finite, DVec3, Real, MIN_DISTANCE, MIN_RELATIVE_SPEED};

/// Why an input was refused. Occurs when a caller (or a sensor) hands the model
/// numbers it cannot use; the model then answers with this instead of a number.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub enum InvalidInput {
    /// A position or velocity component is NaN or infinite.
    NonFiniteState,
    /// A radius is NaN, infinite, zero or negative.
    BadRadius,
    /// The clearance is NaN, infinite or negative.
    BadClearance,
    /// An option of the law (gain, zone radius, rate limit) is NaN, negative or
    /// otherwise out of its domain.
    BadOption(crate::law::OptionError),
}

impl core::fmt::Display for InvalidInput {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            Self::NonFiniteState => "a position or velocity is not finite",
            Self::BadRadius => "a radius is not a positive finite number",
            Self::BadClearance => "the clearance is not a non-negative finite number",
            Self::BadOption(e) => return e.fmt(f),
        })
    }
}

#[cfg(feature = "std")]
impl std::error::Error for InvalidInput {}

/// What the pair's geometry says, in the order the model checks it.
///
/// Which fields of [`Assessment`] can be trusted depends on it; each variant says.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub enum ThreatStatus {
    /// The input was refused. Every number of the assessment is NaN except
    /// `threat_state`, which is 0.
    InvalidInput(InvalidInput),
    /// d ≤ R: already inside the protected sphere (or the positions coincide).
    /// Distances, speeds and ETC (0 when closing) are valid; the angles are
    /// valid when d > 0 (ψ_miss = π/2); `threat_state` is +∞ when closing
    /// (the pole of \[29\] has been crossed) and 0 otherwise.
    InsideProtectedSphere,
    /// |v| ≈ 0: the geometry does not change, no collision ahead. ψ is
    /// undefined (reported as 0), ETC is +∞, ξ = 0.
    NoRelativeMotion,
    /// v_r ≥ 0: not closing, no collision ahead \[1\]. All fields valid; ETC +∞,
    /// ξ = 0.
    Diverging,
    /// Closing, but the miss distance is at least R (ψ ≥ ψ_miss): the straight
    /// line misses the protected sphere. All fields valid; ξ = 0.
    Clear,
    /// Closing and ψ < ψ_miss (y < R): a collision course \[1\]\[22\]\[23\]. All
    /// fields valid; ξ > 0 \[29\].
    Threat,
}

/// The threat screen of a pair seen from A: everything of MODEL §3–5 that
/// takes no transcendental function (relative kinematics, ETC, miss distance,
/// threat flag, threat state ξ). It is what the avoidance law needs, and what
/// the law computes at every step; the angles follow from it on demand
/// ([`Screen::encounter_angle`], [`Screen::miss_angle`], [`Screen::assessment`]).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Screen {
    /// What the geometry says; tells which fields below can be trusted.
    pub status: ThreatStatus,
    /// The relative kinematics \[13\]–\[21\].
    pub relative: Relative,
    /// Distance at which the bodies touch, r_A + r_B, units.
    pub hit_radius: Real,
    /// Protected radius R = r_A + r_B + r_clear \[13\], units. Paper: 25.
    pub protected_radius: Real,
    /// Estimated time to collide (d − R)/(−v_r) \[13\], s; +∞ when not closing.
    pub time_to_collide_s: Real,
    /// Miss distance y = d·sin ψ \[24\]: distance from B to the line of v, units.
    pub miss_distance: Real,
    /// Threat state ξ \[29\] in the singularity-free form of MODEL §5, rad/s;
    /// positive under threat, 0 when there is none.
    pub threat_state: Real,
}

impl Screen {
    /// True when A is on a collision course with B, or already inside R and
    /// still closing: the two situations the law must act on.
    pub fn needs_action(&self) -> bool {
        match self.status {
            ThreatStatus::Threat => true,
            ThreatStatus::InsideProtectedSphere => self.relative.is_closing(),
            _ => false,
        }
    }

    /// Encounter angle ψ ∈ [0, π] between the line of sight −r and v, rad
    /// (MODEL §4): atan2(v_t, −v_r); 0 without relative motion, NaN for
    /// invalid input.
    pub fn encounter_angle(&self) -> Real {
        if let ThreatStatus::InvalidInput(_) = self.status {
            return Real::NAN;
        }
        let rel = &self.relative;
        if rel.speed < MIN_RELATIVE_SPEED || rel.distance < MIN_DISTANCE {
            0.0
        } else {
            atan2(rel.tangential_speed, -rel.radial_speed)
        }
    }

    /// Miss angle ψ_miss = asin(min(1, R/d)) ∈ (0, π/2], rad; NaN for invalid
    /// input.
    pub fn miss_angle(&self) -> Real {
        if let ThreatStatus::InvalidInput(_) = self.status {
            return Real::NAN;
        }
        if self.relative.distance <= self.protected_radius {
            core::f64::consts::FRAC_PI_2
        } else {
            asin(self.protected_radius / self.relative.distance)
        }
    }

    /// The full assessment: this screen with its angles.
    pub fn assessment(&self) -> Assessment {
        let encounter_angle = self.encounter_angle();
        let miss_angle = self.miss_angle();
        Assessment {
            screen: *self,
            encounter_angle,
            miss_angle,
            to_evade_angle: miss_angle - encounter_angle,
        }
    }

    pub(crate) fn invalid(reason: InvalidInput) -> Self {
        let nan = Real::NAN;
        let nan3 = DVec3::splat(nan);
        Self {
            status: ThreatStatus::InvalidInput(reason),
            relative: Relative {
                own_in_intruder: nan3,
                own_velocity_in_intruder: nan3,
                distance: nan,
                speed: nan,
                radial_speed: nan,
                tangential_speed: nan,
                radial_unit: nan3,
            },
            hit_radius: nan,
            protected_radius: nan,
            time_to_collide_s: nan,
            miss_distance: nan,
            threat_state: 0.0,
        }
    }
}

/// The threat assessment of a pair seen from A: MODEL §3–5 in one value, the
/// [`Screen`] with its angles (which cost an `atan2` and an `asin`).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Assessment {
    /// Everything but the angles; its status tells which fields can be
    /// trusted (the angles are NaN exactly when it is `InvalidInput`).
    pub screen: Screen,
    /// Encounter angle ψ ∈ [0, π] between the line of sight −r and v, rad
    /// (MODEL §4 convention; 0 = flying straight at B) \[22\].
    pub encounter_angle: Real,
    /// Miss angle ψ_miss = asin(min(1, R/d)) ∈ (0, π/2], rad \[23\].
    pub miss_angle: Real,
    /// To-evade angle ψ_eva = ψ_miss − ψ, rad; positive under threat.
    pub to_evade_angle: Real,
}

impl Assessment {
    /// What the geometry says (the screen's status).
    pub fn status(&self) -> ThreatStatus {
        self.screen.status
    }

    /// True when A is on a collision course with B, or already inside R and
    /// still closing: the two situations the law must act on.
    pub fn needs_action(&self) -> bool {
        self.screen.needs_action()
    }
}

/// Assess the pair (own = A, intruder = B) with clearance `clearance`
/// (r_clear, units, ≥ 0): relative kinematics, ETC, angles, miss distance,
/// threat flag and threat state.
///
/// Never panics; non-finite numbers or a non-positive radius give
/// [`ThreatStatus::InvalidInput`].
pub fn assess(own: &Body, intruder: &Body, clearance: Real) -> Assessment {
    screen(own, intruder, clearance).assessment()
}

/// [`assess`] without the angles: the cheap part the law needs.
#[inline(always)]
pub fn screen(own: &Body, intruder: &Body, clearance: Real) -> Screen {
    if !(is_finite(own.position)
        & is_finite(own.velocity)
        & is_finite(intruder.position)
        & is_finite(intruder.velocity))
    {
        return Screen::invalid(InvalidInput::NonFiniteState);
    }
    let radius_ok = |r: Real| (r > 0.0) & (r < Real::INFINITY);
    if !(radius_ok(own.radius) & radius_ok(intruder.radius)) {
        return Screen::invalid(InvalidInput::BadRadius);
    }
    if !(clearance.is_finite() && clearance >= 0.0) {
        return Screen::invalid(InvalidInput::BadClearance);
    }
    let hit_radius = own.radius + intruder.radius;
    let protected_radius = hit_radius + clearance;
    let relative = Relative::between(own, intruder);
    screen_relative(relative, hit_radius, protected_radius)
}

/// The screen of the relative state a tracker gives: `own_in_intruder`
/// r = p_A − p_B \[3\], `own_velocity_in_intruder` v = v_A − v_B \[7\], the hit
/// radius r_A + r_B (> 0) and the clearance r_clear (≥ 0): R = r_A + r_B +
/// r_clear \[13\]. Checks its input like [`screen`].
#[inline(always)]
pub fn screen_pair(
    own_in_intruder: DVec3,
    own_velocity_in_intruder: DVec3,
    hit_radius: Real,
    clearance: Real,
) -> Screen {
    if !(is_finite(own_in_intruder) & is_finite(own_velocity_in_intruder)) {
        return Screen::invalid(InvalidInput::NonFiniteState);
    }
    if !((hit_radius > 0.0) & (hit_radius < Real::INFINITY)) {
        return Screen::invalid(InvalidInput::BadRadius);
    }
    if !(clearance.is_finite() && clearance >= 0.0) {
        return Screen::invalid(InvalidInput::BadClearance);
    }
    let relative = Relative::from_vectors(own_in_intruder, own_velocity_in_intruder);
    screen_relative(relative, hit_radius, hit_radius + clearance)
}

/// [`assess`] from an already computed relative state and radii (both finite,
/// `protected_radius ≥ hit_radius > 0`; the caller checks).
pub fn assess_relative(relative: Relative, hit_radius: Real, protected_radius: Real) -> Assessment {
    screen_relative(relative, hit_radius, protected_radius).assessment()
}

/// [`screen`] from an already computed relative state and radii.
#[inline(always)]
pub fn screen_relative(relative: Relative, hit_radius: Real, protected_radius: Real) -> Screen {
    if !(relative.distance.is_finite() && relative.speed.is_finite()) {
        return Screen::invalid(InvalidInput::NonFiniteState);
    }
    let d = relative.distance;
    let r_p = protected_radius;
    let speed = relative.speed;
    let time_to_collide_s = relative.time_to_collide(r_p);
    // [24] y = d·sin ψ = |r × v|/|v| = d·v_t/|v|.
    let miss_distance = if speed < MIN_RELATIVE_SPEED {
        d
    } else {
        d * relative.tangential_speed / speed
    };
    let mut a = Screen {
        status: ThreatStatus::Clear,
        relative,
        hit_radius,
        protected_radius: r_p,
        time_to_collide_s,
        miss_distance,
        threat_state: 0.0,
    };
    if d <= r_p {
        a.status = ThreatStatus::InsideProtectedSphere;
        a.threat_state = if relative.is_closing() {
            Real::INFINITY
        } else {
            0.0
        };
        return a;
    }
    if speed < MIN_RELATIVE_SPEED {
        a.status = ThreatStatus::NoRelativeMotion;
        a.time_to_collide_s = Real::INFINITY;
        return a;
    }
    if !relative.is_closing() {
        a.status = ThreatStatus::Diverging;
        return a;
    }
    if miss_distance >= r_p {
        a.status = ThreatStatus::Clear;
        return a;
    }
    a.status = ThreatStatus::Threat;
    a.threat_state = threat_state(speed, d, miss_distance, r_p);
    a
}

/// Threat state ξ = |v|·(R − y)/(d·(d − R)) \[29\], MODEL §5's singularity-free
/// form, rad/s. Valid for d > R; positive when y < R.
#[inline]
pub fn threat_state(
    speed: Real,
    distance: Real,
    miss_distance: Real,
    protected_radius: Real,
) -> Real {
    speed * (protected_radius - miss_distance) / (distance * (distance - protected_radius))
}

/// Threat state in the paper's original form
/// ξ = (−v_r)/(d − R)·(sin ψ_miss − sin ψ)/cos ψ \[29\], rad/s. Divides by
/// cos ψ: only for checking [`threat_state`] where cos ψ is not small.
pub fn threat_state_eq29(
    radial_speed: Real,
    distance: Real,
    protected_radius: Real,
    encounter_angle: Real,
    miss_angle: Real,
) -> Real {
    use crate::math::{cos, sin};
    (-radial_speed) / (distance - protected_radius) * (sin(miss_angle) - sin(encounter_angle))
        / cos(encounter_angle)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::sqrt;

    /// Paper case 7 at t = 0 (MODEL §8): A (−2.5, −46, 0) at (0, 6, 0), B (2.5, 54, 0)
    /// at (0, −6, 0), radii 10, clearance 5. By hand:
    /// r = (−5, −100, 0), v = (0, 12, 0), d = √10025 = 100.1249…,
    /// v_r = −1200/d = −11.985028…, v_t = |r × v|/d = 60/d = 0.599251…,
    /// ETC = (d − 25)/(−v_r) = 6.268231…, ψ = atan(5/100) = 0.0499584…,
    /// ψ_miss = asin(25/d) = 0.252358…, y = 5 (the lateral offset),
    /// ξ = 12·(25 − 5)/(d·(d − 25)) = 0.0319069….
    #[test]
    fn case7_initial_state_by_hand() {
        let a = Body::new(
            DVec3::new(-2.5, -46.0, 0.0),
            DVec3::new(0.0, 6.0, 0.0),
            10.0,
        );
        let b = Body::new(DVec3::new(2.5, 54.0, 0.0), DVec3::new(0.0, -6.0, 0.0), 10.0);
        let s = assess(&a, &b, 5.0);
        let d = sqrt(10025.0);
        assert_eq!(s.status(), ThreatStatus::Threat);
        assert!((s.screen.relative.distance - 100.124_921_972_503_9).abs() < 1e-12);
        assert!((s.screen.relative.radial_speed - (-1200.0 / d)).abs() < 1e-12);
        assert!((s.screen.relative.radial_speed - (-11.985_028_066_534)).abs() < 1e-11);
        assert!((s.screen.relative.tangential_speed - 0.599_251_403_326_7).abs() < 1e-12);
        assert!((s.screen.time_to_collide_s - 6.268_230_792_239_5).abs() < 1e-11);
        assert!((s.encounter_angle - 0.049_958_395_721_94).abs() < 1e-13);
        assert!((s.miss_angle - 0.252_358_123_816_45).abs() < 1e-13);
        assert!((s.screen.miss_distance - 5.0).abs() < 1e-12);
        assert!((s.screen.threat_state - 0.031_906_929_822_62).abs() < 1e-14);
        assert_eq!(s.screen.hit_radius, 20.0);
        assert_eq!(s.screen.protected_radius, 25.0);
    }

    #[test]
    fn invalid_input_is_reported() {
        let a = Body::new(DVec3::new(Real::NAN, 0.0, 0.0), DVec3::ZERO, 1.0);
        let b = Body::new(DVec3::ZERO, DVec3::ZERO, 1.0);
        assert_eq!(
            assess(&a, &b, 0.0).status(),
            ThreatStatus::InvalidInput(InvalidInput::NonFiniteState)
        );
        let a = Body::new(DVec3::X * 10.0, DVec3::ZERO, -1.0);
        assert_eq!(
            assess(&a, &b, 0.0).status(),
            ThreatStatus::InvalidInput(InvalidInput::BadRadius)
        );
        let a = Body::new(DVec3::X * 10.0, DVec3::ZERO, 1.0);
        assert_eq!(
            assess(&a, &b, -1.0).status(),
            ThreatStatus::InvalidInput(InvalidInput::BadClearance)
        );
    }

    #[test]
    fn statuses_in_order() {
        let b = Body::new(DVec3::ZERO, DVec3::ZERO, 10.0);
        let inside = Body::new(DVec3::X * 20.0, -DVec3::X, 10.0);
        assert_eq!(
            assess(&inside, &b, 5.0).status(),
            ThreatStatus::InsideProtectedSphere
        );
        let still = Body::new(DVec3::X * 100.0, DVec3::ZERO, 10.0);
        assert_eq!(
            assess(&still, &b, 5.0).status(),
            ThreatStatus::NoRelativeMotion
        );
        let away = Body::new(DVec3::X * 100.0, DVec3::X, 10.0);
        assert_eq!(assess(&away, &b, 5.0).status(), ThreatStatus::Diverging);
        // closing, miss distance 30 > 25
        let wide = Body::new(DVec3::new(100.0, 30.0, 0.0), -DVec3::X, 10.0);
        assert_eq!(assess(&wide, &b, 5.0).status(), ThreatStatus::Clear);
        let course = Body::new(DVec3::new(100.0, 20.0, 0.0), -DVec3::X, 10.0);
        let s = assess(&course, &b, 5.0);
        assert_eq!(s.status(), ThreatStatus::Threat);
        assert!(s.screen.threat_state > 0.0);
        assert!(s.to_evade_angle > 0.0);
    }
}
