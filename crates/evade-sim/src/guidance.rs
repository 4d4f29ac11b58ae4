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

    /// True when the manoeuvre has a closed form ([`Manoeuvre::flown`]):
    /// finite rates and a positive, finite time constant.
    pub fn is_analytic(&self) -> bool {
        self.turn_rate.is_finite()
            && self.climb_rate.is_finite()
            && self.time_constant > 0.0
            && self.time_constant.is_finite()
    }

    /// The displacement and the velocity after flying the started manoeuvre
    /// (unlimited) for `h` s from velocity `v`, in closed form: the
    /// horizontal velocity turned by ω·h at its speed, the vertical rate
    /// c + (v_z − c)·e^(−h/T) ([`Manoeuvre::over`]`(h)` applied to `v`).
    pub fn flown(&self, v: DVec3, h: f64) -> (DVec3, DVec3) {
        self.over(h).apply(v)
    }

    /// The closed form of the manoeuvre over `h` s, its sines and
    /// exponentials computed once, to apply step after step. The turn's
    /// integrals are sin(ωh)/ω and (1 − cos ωh)/ω = 2·sin²(ωh/2)/ω, h and 0
    /// for ω = 0.
    pub fn over(&self, h: f64) -> ManoeuvreStep {
        let (w, tc) = (self.turn_rate, self.time_constant);
        let (sin, cos) = libm::sincos(w * h);
        let (along, across) = if w == 0.0 {
            (h, 0.0)
        } else {
            let half = libm::sin(0.5 * w * h);
            (sin / w, 2.0 * half * half / w)
        };
        ManoeuvreStep {
            h,
            sin,
            cos,
            along,
            across,
            // 1 − e^(−h/T), exact for short h.
            relaxed: -libm::expm1(-h / tc),
            climb_rate: self.climb_rate,
            time_constant: tc,
        }
    }

    /// The largest acceleration the manoeuvre asks for from velocity `v` on,
    /// m/s²: |ω|·|v_h| + |c − v_z|/T (the vertical term only decays).
    pub fn acceleration_bound(&self, v: DVec3) -> f64 {
        self.turn_rate.abs() * libm::hypot(v.x, v.y)
            + (self.climb_rate - v.z).abs() / self.time_constant
    }

    /// ∫|a|² dt over `h` s of the manoeuvre from velocity `v` (its
    /// acceleration cost): ω²·|v_h|²·h + (c − v_z)²·(1 − e^(−2h/T))/(2T).
    pub fn acceleration_cost(&self, v: DVec3, h: f64) -> f64 {
        let (w, c, tc) = (self.turn_rate, self.climb_rate, self.time_constant);
        let gap = c - v.z;
        w * w * (v.x * v.x + v.y * v.y) * h + gap * gap * (-libm::expm1(-2.0 * h / tc)) / (2.0 * tc)
    }
}

/// A manoeuvre's closed form over a fixed time ([`Manoeuvre::over`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ManoeuvreStep {
    h: f64,
    sin: f64,
    cos: f64,
    along: f64,
    across: f64,
    relaxed: f64,
    climb_rate: f64,
    time_constant: f64,
}

impl ManoeuvreStep {
    /// The displacement and the velocity after the step from velocity `v`.
    pub fn apply(&self, v: DVec3) -> (DVec3, DVec3) {
        let (c, tc) = (self.climb_rate, self.time_constant);
        let displacement = DVec3::new(
            v.x * self.along - v.y * self.across,
            v.y * self.along + v.x * self.across,
            c * self.h + (v.z - c) * tc * self.relaxed,
        );
        let velocity = DVec3::new(
            v.x * self.cos - v.y * self.sin,
            v.x * self.sin + v.y * self.cos,
            c + (v.z - c) * (1.0 - self.relaxed),
        );
        (displacement, velocity)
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

    fn turning() -> Manoeuvre {
        Manoeuvre {
            start: 0.0,
            turn_rate: std::f64::consts::PI / 10.0,
            climb_rate: 2.0,
            time_constant: 2.0,
        }
    }

    #[test]
    fn a_quarter_turn_in_closed_form() {
        // ω = π/10 rad/s for 5 s from (10, 0, 0): a quarter circle of radius
        // 10/ω = 31.83 m, to (31.83, 31.83) flying (0, 10); the vertical rate
        // 2 − 2·e^(−2.5) = 1.83583, the height 2·5 − 2·2·(1 − e^(−2.5)) = 6.32834.
        let (dp, v) = turning().flown(DVec3::new(10.0, 0.0, 0.0), 5.0);
        let r = 100.0 / std::f64::consts::PI;
        assert!((dp.x - r).abs() < 1e-12 && (dp.y - r).abs() < 1e-12, "{dp}");
        assert!((dp.z - 6.328_339_8).abs() < 1e-6, "{dp}");
        assert!(v.x.abs() < 1e-12 && (v.y - 10.0).abs() < 1e-12, "{v}");
        assert!((v.z - 1.835_830_0).abs() < 1e-6, "{v}");
    }

    #[test]
    fn the_closed_form_is_what_rk4_integrates() {
        // RK4 of the manoeuvre's acceleration at 1 ms for 30 s against the
        // closed form, and the acceleration cost against the RK4 sum of |a|².
        let m = Manoeuvre {
            turn_rate: -0.17,
            climb_rate: -1.5,
            ..turning()
        };
        let (mut p, mut v, mut cost) = (DVec3::ZERO, DVec3::new(12.0, -5.0, 0.8), 0.0);
        let v0 = v;
        let h = 1e-3;
        for _ in 0..30_000 {
            let a = |v: DVec3| m.acceleration(1.0, v);
            let (k1, l1) = (v, a(v));
            let (k2, l2) = (v + l1 * (h / 2.0), a(v + l1 * (h / 2.0)));
            let (k3, l3) = (v + l2 * (h / 2.0), a(v + l2 * (h / 2.0)));
            let (k4, l4) = (v + l3 * h, a(v + l3 * h));
            cost += (l1.length_squared()
                + 2.0 * (l2.length_squared() + l3.length_squared())
                + l4.length_squared())
                * (h / 6.0);
            p += (k1 + (k2 + k3) * 2.0 + k4) * (h / 6.0);
            v += (l1 + (l2 + l3) * 2.0 + l4) * (h / 6.0);
        }
        let (dp, w) = m.flown(v0, 30.0);
        assert!((dp - p).length() < 1e-9, "{dp} {p}");
        assert!((w - v).length() < 1e-12, "{w} {v}");
        let c = m.acceleration_cost(v0, 30.0);
        assert!((c - cost).abs() < 1e-9 * cost, "{c} {cost}");
        // Flying straight (no turn, already at the target rate).
        let still = Manoeuvre {
            turn_rate: 0.0,
            climb_rate: 0.8,
            ..m
        };
        assert_eq!(still.flown(v0, 3.0), (v0 * 3.0, v0));
        assert_eq!(still.acceleration_cost(v0, 3.0), 0.0);
    }
}
