//! The avoidance methods other than the kinematic law, each a pure function
//! from the two states to the ownship's desired velocity or acceleration, and
//! the vehicle limits every method is held to.

use evade_core::DVec3;
use evade_sim::{saturate, VehicleLimits};
use std::borrow::Cow;

/// The acceleration `a` asked of a vehicle with velocity `v`, held to
/// `limits` by the simulator's `evade_sim::saturate` (envelope boundaries
/// first, then one scale factor for the acceleration and turn-rate limits, so
/// the direction of the command is kept). Returns the held acceleration and
/// whether any limit acted.
pub fn hold_to_limits(v: DVec3, a: DVec3, limits: &VehicleLimits) -> (DVec3, bool) {
    if a == DVec3::ZERO {
        // Nothing to hold (and the commonest case by far).
        return (a, false);
    }
    let s = saturate(limits, v, a);
    (s.acceleration, s.is_saturated())
}

/// The acceleration that tracks `desired` from `v` with time constant
/// `tracking_time` (before limits).
pub fn track(v: DVec3, desired: DVec3, tracking_time: f64) -> DVec3 {
    (desired - v) / tracking_time
}

/// The unit vector perpendicular to `axis` used when a direction of escape is
/// undefined (exact head-on): a right turn in the horizontal plane, the
/// rules of the air (as the law's degenerate-plane convention, SPEC §6);
/// east when `axis` is vertical.
fn right_of(axis: DVec3) -> DVec3 {
    let h = DVec3::new(axis.y, -axis.x, 0.0);
    if h.length() > 1e-9 {
        h.normalize()
    } else {
        DVec3::X
    }
}

/// Velocity obstacle: the ownship velocity closest to `preferred` whose
/// relative velocity lies outside the collision cone of the sphere of radius
/// `radius` about the intruder, when the preferred one would enter the sphere
/// within `horizon` s; `preferred` otherwise. `to_intruder` = p_B − p_A.
///
/// The cone has its apex at the ownship, axis toward the intruder and
/// half-angle asin(radius/d); the closest velocity outside is the projection
/// of the preferred relative velocity onto the cone's surface in the plane of
/// the axis and that velocity (the cap of the truncated cone is not used).
/// Inside the sphere the answer is to fly straight away at the preferred
/// relative speed. Returns the desired velocity and whether it differs from
/// the preferred one.
pub fn velocity_obstacle(
    to_intruder: DVec3,
    intruder_velocity: DVec3,
    preferred: DVec3,
    radius: f64,
    horizon: f64,
    max_speed: f64,
) -> (DVec3, bool) {
    let d = to_intruder.length();
    let w = preferred - intruder_velocity;
    let w_speed = w.length();
    if d <= 0.0 || w_speed <= 0.0 {
        return (preferred, false);
    }
    let axis = to_intruder / d;
    if d <= radius {
        let closing = w.dot(axis) > 0.0;
        if !closing {
            return (preferred, false);
        }
        let away = intruder_velocity - axis * w_speed;
        return (clamp_speed(away, max_speed), true);
    }
    let along = w.dot(axis);
    if along <= 0.0 {
        return (preferred, false);
    }
    let perp = w - axis * along;
    // Distance from the intruder to the line of w: d·sin(angle(w, axis)).
    let miss = d * perp.length() / w_speed;
    if miss >= radius {
        return (preferred, false);
    }
    // Time to reach the sphere along the straight line.
    let half_chord = (radius * radius - miss * miss).sqrt();
    let t_enter = (d * along / w_speed - half_chord) / w_speed;
    if t_enter > horizon {
        return (preferred, false);
    }
    let side = if perp.length() > 1e-9 * w_speed {
        perp.normalize()
    } else {
        right_of(axis)
    };
    let sin_a = radius / d;
    let cos_a = (1.0 - sin_a * sin_a).max(0.0).sqrt();
    let boundary = axis * cos_a + side * sin_a;
    let w_new = boundary * w.dot(boundary).max(0.0);
    (clamp_speed(intruder_velocity + w_new, max_speed), true)
}

fn clamp_speed(v: DVec3, max_speed: f64) -> DVec3 {
    let s = v.length();
    if s > max_speed {
        v * (max_speed / s)
    } else {
        v
    }
}

/// Potential field: attraction to `preferred` with time constant
/// `tracking_time` plus, within `influence_radius` of the intruder, the
/// repulsion k·(1/ρ − 1/ρ₀)/ρ² directed away from it, ρ = d − R the gap to
/// the protected sphere (floored at 1% of R), ρ₀ = influence_radius − R.
/// `to_intruder` = p_B − p_A. Returns the acceleration (before limits) and
/// whether the repulsion acts.
#[allow(clippy::too_many_arguments)]
pub fn potential_field(
    to_intruder: DVec3,
    velocity: DVec3,
    preferred: DVec3,
    protected_radius: f64,
    influence_radius: f64,
    gain: f64,
    tracking_time: f64,
) -> (DVec3, bool) {
    let attraction = track(velocity, preferred, tracking_time);
    let d = to_intruder.length();
    if d >= influence_radius || d <= 0.0 || gain == 0.0 {
        return (attraction, false);
    }
    let rho0 = influence_radius - protected_radius;
    let rho = (d - protected_radius).max(0.01 * protected_radius);
    let magnitude = gain * (1.0 / rho - 1.0 / rho0).max(0.0) / (rho * rho);
    let away = -to_intruder / d;
    (attraction + away * magnitude, magnitude > 0.0)
}

/// ORCA of the `dodgy_3d` crate for the ownship against one intruder that
/// takes no responsibility: the new velocity, computed in single precision
/// in a frame centred on the ownship (so large coordinates lose nothing).
/// `to_intruder` = p_B − p_A; `radius` is the combined radius to keep
/// (split equally between the two agents). Returns the desired velocity and
/// whether it differs from the preferred one by more than 1 mm/s.
#[allow(clippy::too_many_arguments)]
pub fn orca(
    to_intruder: DVec3,
    velocity: DVec3,
    intruder_velocity: DVec3,
    preferred: DVec3,
    radius: f64,
    max_speed: f64,
    time_horizon: f64,
    time_step: f64,
) -> (DVec3, bool) {
    use dodgy_3d::{Agent, AvoidanceOptions, Vec3};
    let f = |v: DVec3| Vec3::new(v.x as f32, v.y as f32, v.z as f32);
    let own = Agent {
        position: Vec3::ZERO,
        velocity: f(velocity),
        radius: (radius * 0.5) as f32,
        avoidance_responsibility: 1.0,
    };
    let intruder = Agent {
        position: f(to_intruder),
        velocity: f(intruder_velocity),
        radius: (radius * 0.5) as f32,
        avoidance_responsibility: 0.0,
    };
    let out = own.compute_avoiding_velocity(
        &[Cow::Owned(intruder)],
        f(preferred),
        max_speed as f32,
        time_step as f32,
        &AvoidanceOptions {
            time_horizon: time_horizon as f32,
        },
    );
    let v = DVec3::new(out.x as f64, out.y as f64, out.z as f64);
    if !v.is_finite() {
        return (preferred, false);
    }
    let changed = (v - preferred).length() > 1e-3;
    (if changed { v } else { preferred }, changed)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limits_keep_direction() {
        let l = evade_sim::Preset::Multirotor.limits();
        let (a, cut) = hold_to_limits(DVec3::new(0.0, 10.0, 0.0), DVec3::new(30.0, 40.0, 0.0), &l);
        assert!(cut);
        assert!(a.length() <= 5.0 + 1e-12);
        assert!((a.normalize() - DVec3::new(0.6, 0.8, 0.0)).length() < 1e-12);
    }

    #[test]
    fn vo_leaves_the_cone() {
        let p = DVec3::new(0.0, 100.0, 0.0);
        let vb = DVec3::new(0.0, -10.0, 0.0);
        let pref = DVec3::new(0.5, 10.0, 0.0);
        let (v, act) = velocity_obstacle(p, vb, pref, 25.0, 10.0, 20.0);
        assert!(act);
        let w = v - vb;
        let miss = (w - p.normalize() * w.dot(p.normalize())).length() / w.length() * 100.0;
        assert!(miss >= 25.0 - 1e-9, "miss {miss}");
        // Not a conflict beyond the horizon.
        let (v, act) = velocity_obstacle(p * 10.0, vb, pref, 25.0, 10.0, 20.0);
        assert!(!act);
        assert_eq!(v, pref);
    }

    #[test]
    fn orca_turns_away_head_on() {
        let (v, act) = orca(
            DVec3::new(1.0, 100.0, 0.0),
            DVec3::new(0.0, 10.0, 0.0),
            DVec3::new(0.0, -10.0, 0.0),
            DVec3::new(0.0, 10.0, 0.0),
            25.0,
            20.0,
            10.0,
            0.5,
        );
        assert!(act);
        assert!(v.x < 0.0, "{v}");
    }
}
