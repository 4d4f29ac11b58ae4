//! Where a vehicle wants to go, and what it does while its avoidance method
//! is idle: its route (a constant velocity, a goal, a recording), its
//! behaviour when idle (keep its velocity, or track the route's velocity),
//! and an optional scripted manoeuvre.

use evade_core::DVec3;
use std::sync::Arc;

/// A recorded trajectory: states at increasing times, interpolated by cubic
/// Hermite polynomials (exact for straight, unaccelerated flight).
#[derive(Clone, Debug, PartialEq)]
pub struct RecordedTrack {
    /// Times, s, strictly increasing.
    pub times: Vec<f64>,
    /// Positions, world frame, m.
    pub positions: Vec<DVec3>,
    /// Velocities, world frame, m/s.
    pub velocities: Vec<DVec3>,
}

impl RecordedTrack {
    /// A track from `(time, position, velocity)` states, which must be finite
    /// and strictly increasing in time; `None` otherwise or when empty.
    pub fn new(states: impl IntoIterator<Item = (f64, DVec3, DVec3)>) -> Option<Self> {
        let mut t = Self {
            times: Vec::new(),
            positions: Vec::new(),
            velocities: Vec::new(),
        };
        for (time, p, v) in states {
            let increasing = t.times.last().is_none_or(|&last| time > last);
            if !(time.is_finite() && p.is_finite() && v.is_finite() && increasing) {
                return None;
            }
            t.times.push(time);
            t.positions.push(p);
            t.velocities.push(v);
        }
        (!t.times.is_empty()).then_some(t)
    }

    /// First recorded time, s.
    pub fn start(&self) -> f64 {
        self.times[0]
    }

    /// Last recorded time, s.
    pub fn end(&self) -> f64 {
        self.times[self.times.len() - 1]
    }

    /// Position, velocity and acceleration at `t` (the Hermite interpolant
    /// and its derivatives), held at the ends (zero acceleration outside the
    /// recorded span).
    pub fn at(&self, t: f64) -> (DVec3, DVec3, DVec3) {
        let s = &self.times;
        let n = s.len();
        if n == 1 || !(t > s[0]) {
            return (self.positions[0], self.velocities[0], DVec3::ZERO);
        }
        if t >= s[n - 1] {
            return (self.positions[n - 1], self.velocities[n - 1], DVec3::ZERO);
        }
        let k = s.partition_point(|&x| x <= t).saturating_sub(1).min(n - 2);
        let h = s[k + 1] - s[k];
        let u = (t - s[k]) / h;
        let (p0, p1) = (self.positions[k], self.positions[k + 1]);
        let (m0, m1) = (self.velocities[k] * h, self.velocities[k + 1] * h);
        let u2 = u * u;
        let u3 = u2 * u;
        let p = p0 * (2.0 * u3 - 3.0 * u2 + 1.0)
            + m0 * (u3 - 2.0 * u2 + u)
            + p1 * (-2.0 * u3 + 3.0 * u2)
            + m1 * (u3 - u2);
        let dp = (p0 * (6.0 * u2 - 6.0 * u)
            + m0 * (3.0 * u2 - 4.0 * u + 1.0)
            + p1 * (-6.0 * u2 + 6.0 * u)
            + m1 * (3.0 * u2 - 2.0 * u))
            / h;
        let ddp = (p0 * (12.0 * u - 6.0)
            + m0 * (6.0 * u - 4.0)
            + p1 * (-12.0 * u + 6.0)
            + m1 * (6.0 * u - 2.0))
            / (h * h);
        (p, dp, ddp)
    }
}

/// Where the vehicle wants to go: the source of its preferred velocity.
#[derive(Clone, Debug, PartialEq)]
pub enum Route {
    /// A constant velocity, m/s (typically the initial one).
    Constant(DVec3),
    /// Toward `goal` at `speed`, slowing within one second of it (RVO2-3D's
    /// preferred velocity).
    Goal {
        /// The goal, world frame, m.
        goal: DVec3,
        /// Preferred speed, m/s.
        speed: f64,
    },
    /// A recording. The vehicle is *on* its recording (its state is the
    /// recording's) until its method first acts; afterwards its preferred
    /// velocity is the recorded one and the recorded acceleration is fed
    /// forward whenever it tracks it.
    Recording(Arc<RecordedTrack>),
}

impl Route {
    /// The reference position at `t` (the recording's), if the route has one.
    pub fn reference_position(&self, t: f64) -> Option<DVec3> {
        match self {
            Route::Recording(track) => Some(track.at(t).0),
            _ => None,
        }
    }

    /// The preferred velocity at `t` from `position`, and the feed-forward
    /// acceleration (the recording's; zero otherwise).
    pub fn preferred(&self, t: f64, position: DVec3) -> (DVec3, DVec3) {
        match self {
            Route::Constant(v) => (*v, DVec3::ZERO),
            Route::Goal { goal, speed } => {
                (preferred_velocity(position, *goal, *speed), DVec3::ZERO)
            }
            Route::Recording(track) => {
                let (_, v, a) = track.at(t);
                (v, a)
            }
        }
    }
}

/// The preferred velocity toward `goal` from `position`: straight at it at
/// `preferred_speed`, slowing inside one second of it (RVO2-3D's example).
pub fn preferred_velocity(position: DVec3, goal: DVec3, preferred_speed: f64) -> DVec3 {
    let to_goal = goal - position;
    let d = to_goal.length();
    if d > preferred_speed {
        to_goal * (preferred_speed / d)
    } else {
        to_goal
    }
}

/// What the vehicle flies while its method is idle.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum WhenIdle {
    /// Keep the current velocity (zero acceleration): the paper's vehicles,
    /// which keep the heading the avoidance left them on.
    #[default]
    Hold,
    /// Track the route's preferred velocity with the vehicle's tracking time
    /// constant (tracking – avoidance – tracking).
    Track,
    /// Track the route's velocity and rejoin its path: a critically damped
    /// return, a = a_ref + (2/τ)·(v_ref − v) + e⊥/τ², with e⊥ the part of the
    /// position error p_ref − p across the reference velocity (the path is
    /// rejoined, the lost along-track time is not made up) and τ the
    /// vehicle's tracking time. For a route that is a recording; on other
    /// routes it is [`WhenIdle::Track`].
    Rejoin,
}

/// A scripted manoeuvre: from `start`, a turn at `turn_rate` about the
/// vertical and a first-order change of the vertical rate toward
/// `climb_rate` (the campaign's manoeuvring intruders).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Manoeuvre {
    /// Time the manoeuvre starts, s.
    pub start: f64,
    /// Turn rate about +z, rad/s (positive: to the left, counter-clockwise
    /// seen from above).
    pub turn_rate: f64,
    /// Target vertical rate, m/s.
    pub climb_rate: f64,
    /// Time constant of the vertical-rate change, s.
    pub time_constant: f64,
}

impl Manoeuvre {
    /// The acceleration at time `t` with velocity `v`, m/s².
    pub fn acceleration(&self, t: f64, v: DVec3) -> DVec3 {
        if t < self.start {
            return DVec3::ZERO;
        }
        // ω ẑ × v turns the horizontal velocity at constant speed.
        DVec3::new(
            -self.turn_rate * v.y,
            self.turn_rate * v.x,
            (self.climb_rate - v.z) / self.time_constant,
        )
    }
}

/// A vehicle's guidance: route, idle behaviour, scripted manoeuvre.
#[derive(Clone, Debug, PartialEq)]
pub struct Guidance {
    /// Where it wants to go.
    pub route: Route,
    /// What it does while its method is idle.
    pub when_idle: WhenIdle,
    /// A scripted manoeuvre added to whatever it flies (held to its limits).
    pub manoeuvre: Option<Manoeuvre>,
}

impl Guidance {
    /// Keep flying `velocity` and hold the velocity the method leaves: the
    /// paper's vehicles.
    pub fn hold(velocity: DVec3) -> Self {
        Self {
            route: Route::Constant(velocity),
            when_idle: WhenIdle::Hold,
            manoeuvre: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hermite_is_exact_for_straight_flight() {
        let v = DVec3::new(3.0, -2.0, 0.5);
        let p0 = DVec3::new(1.0, 2.0, 3.0);
        let track = RecordedTrack::new((0..4).map(|k| (k as f64, p0 + v * k as f64, v))).unwrap();
        let (p, w, a) = track.at(1.37);
        assert!((p - (p0 + v * 1.37)).length() < 1e-12);
        assert!((w - v).length() < 1e-12);
        assert!(a.length() < 1e-12);
        // Held at the ends.
        assert_eq!(track.at(9.0).0, p0 + v * 3.0);
        assert_eq!(track.at(-1.0).0, p0);
    }

    #[test]
    fn unsorted_or_non_finite_tracks_are_refused() {
        let v = DVec3::X;
        assert!(RecordedTrack::new([(1.0, DVec3::ZERO, v), (0.0, DVec3::X, v)]).is_none());
        assert!(RecordedTrack::new([(0.0, DVec3::ZERO, v), (0.0, DVec3::X, v)]).is_none());
        assert!(RecordedTrack::new([(0.0, DVec3::splat(f64::NAN), v)]).is_none());
        assert!(RecordedTrack::new([]).is_none());
    }

    #[test]
    fn manoeuvre_turns_left_at_constant_speed() {
        let m = Manoeuvre {
            start: 1.0,
            turn_rate: 0.1,
            climb_rate: 0.0,
            time_constant: 2.0,
        };
        let v = DVec3::new(0.0, 10.0, 0.0);
        assert_eq!(m.acceleration(0.5, v), DVec3::ZERO);
        let a = m.acceleration(1.0, v);
        assert_eq!(a, DVec3::new(-1.0, 0.0, 0.0));
        assert_eq!(a.dot(v), 0.0);
    }
}
