//! The one place that calls evade's avoidance law: the multi-intruder
//! priority, the per-intruder threat screen for the log and the recovery
//! test, the saturation to the vehicle's limits and the setpoint. When the
//! core's API or the law's profile changes, this module is what changes.
//!
//! - **Geometry.** Own vehicle and intruders are bodies of radius
//!   [`BODY_RADIUS_M`] in the local ENU frame, and the law's clearance is
//!   R + margin − 2·[`BODY_RADIUS_M`], so the protected radius the law steers
//!   around is R_law = r_A + r_B + r_clear = R + margin \[13\]. The margin
//!   absorbs what the paper's law does not model
//!   (MODEL §9): the vehicle's response lag, the control period, the age of
//!   the data. Violations are still judged against R.
//! - **Profile** ([`Profile`], `--profile`). `robust` (the default) is the
//!   robust profile of MODEL §9.1, as the campaigns' `cts` flies it: the
//!   margin m = `margin_m` + k·σ_y (the tracker's uncertainty of the miss;
//!   obstacle tracks carry their covariance, ADS-B reports none) + v_t·τ
//!   (the drift during the delay τ = the law's period + the vehicle's
//!   response time), capped at `margin_m` + R/2; time-based activation
//!   (inside the zone and once 1.5·(T + τ) ≥ t_c); hysteresis 0.1 on the
//!   intruder it is engaged with; the limit-aware plane. `paper` is the
//!   paper's law on R_law = R + `margin_m`: it acts on every collision
//!   course inside the zone, in the unique plane.
//! - **Gate.** The law acts on an intruder inside the evasion zone D_zone
//!   (a fixed radius here, [`LawSettings::zone_radius_m`]) on a collision
//!   course (MODEL §6 "when it acts"), with the robust profile only once
//!   the time left calls for it.
//! - **Priority.** The greatest threat state ξ \[29\] (MODEL §6 "Multiple
//!   intruders"), ties to the earlier intruder.
//! - **Plane.** With the robust profile the limit-aware plane (MODEL §9.1):
//!   the paper's plane whenever the preset's limits let the vehicle deliver
//!   it.
//! - **Command.** u = k_CA·ξ \[32\], ω = u·n \[31\], dv/dt = ω × v \[30\] in the
//!   preset's actuation, then `evade_sim::saturate` to the preset's limits
//!   (one scale factor; the evasion plane is kept).
//! - **Setpoint.** The velocity to hold over the next period T = 1/rate:
//!   v_sp = v + a·T, brought inside the speed and vertical-rate envelope
//!   (`VehicleLimits::project_velocity`), with a as the acceleration
//!   feed-forward.

use evade_core::{
    Actuation, Body, Covariance, DVec3, EvasionZone, LawOptions, MarginOptions, Memory,
    RobustCommand, RobustLaw, RobustOptions,
};
use evade_sim::{saturate, LimitFlags, VehicleLimits};

/// The law's settings, fixed for a run.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LawSettings {
    /// Protected radius R, m: a separation below it is a violation. Typical 25.
    pub protected_radius_m: f64,
    /// Margin added to R for the law, m (R_law = R + margin). Typical 5.
    pub margin_m: f64,
    /// Evasion-zone radius D_zone, m: the law acts on intruders closer than
    /// this. Typical 150 for a multirotor.
    pub zone_radius_m: f64,
    /// Controller gain k_CA \[32\]. Typical 5.
    pub gain: f64,
    /// Extra miss distance the recovery test asks for beyond R_law, m.
    pub recovery_margin_m: f64,
    /// The vehicle's limits (from the preset).
    #[serde(with = "limits_serde")]
    pub limits: VehicleLimits,
    /// How the command becomes an acceleration (from the preset).
    #[serde(with = "actuation_serde")]
    pub actuation: Actuation,
    /// The law's period T = 1/rate, s. Typical 0.05.
    pub period_s: f64,
    /// The law's profile.
    pub profile: Profile,
    /// Time the vehicle takes to follow a setpoint (the time constant of
    /// the autopilot's velocity loop), s; with the period it is the robust
    /// profile's delay τ. Typical 0.5.
    pub response_time_s: f64,
}

/// Which profile of the law the companion flies (`--profile`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Profile {
    /// The robust profile (MODEL §9.1; see the module documentation).
    #[default]
    Robust,
    /// The paper's law on R_law = R + margin.
    Paper,
}

impl Profile {
    /// The profile named `robust` or `paper`.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "robust" => Some(Self::Robust),
            "paper" => Some(Self::Paper),
            _ => None,
        }
    }
}

/// One intruder as the law is given it: its body (local ENU), the
/// tracker's covariance of it when there is one, and what the law
/// remembers of it (engaged at the last period).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Input {
    /// The intruder.
    pub body: Body,
    /// Its tracker's covariance (obstacle tracks; ADS-B reports none).
    pub covariance: Option<Covariance>,
    /// The law was acting against it at the last period.
    pub memory: Memory,
}

mod limits_serde {
    //! `evade_sim::VehicleLimits` field by field.
    use evade_sim::VehicleLimits;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    #[derive(Serialize, Deserialize)]
    struct Repr {
        max_acceleration: f64,
        max_turn_rate: f64,
        min_speed: f64,
        max_speed: f64,
        max_climb_rate: f64,
        max_descent_rate: f64,
    }

    pub fn serialize<S: Serializer>(l: &VehicleLimits, s: S) -> Result<S::Ok, S::Error> {
        Repr {
            max_acceleration: l.max_acceleration,
            max_turn_rate: l.max_turn_rate,
            min_speed: l.min_speed,
            max_speed: l.max_speed,
            max_climb_rate: l.max_climb_rate,
            max_descent_rate: l.max_descent_rate,
        }
        .serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<VehicleLimits, D::Error> {
        let r = Repr::deserialize(d)?;
        Ok(VehicleLimits {
            max_acceleration: r.max_acceleration,
            max_turn_rate: r.max_turn_rate,
            min_speed: r.min_speed,
            max_speed: r.max_speed,
            max_climb_rate: r.max_climb_rate,
            max_descent_rate: r.max_descent_rate,
        })
    }
}

mod actuation_serde {
    //! Actuation as `"relative"`, `"gyroscopic"` or `{"speed_preserving": e}`.
    use evade_core::Actuation;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    #[derive(Serialize, Deserialize)]
    #[serde(rename_all = "snake_case")]
    enum Repr {
        Relative,
        Gyroscopic,
        SpeedPreserving(f64),
    }

    pub fn serialize<S: Serializer>(a: &Actuation, s: S) -> Result<S::Ok, S::Error> {
        match *a {
            Actuation::Relative => Repr::Relative,
            Actuation::Gyroscopic => Repr::Gyroscopic,
            Actuation::SpeedPreserving { min_efficiency } => Repr::SpeedPreserving(min_efficiency),
        }
        .serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Actuation, D::Error> {
        Ok(match Repr::deserialize(d)? {
            Repr::Relative => Actuation::Relative,
            Repr::Gyroscopic => Actuation::Gyroscopic,
            Repr::SpeedPreserving(min_efficiency) => Actuation::SpeedPreserving { min_efficiency },
        })
    }
}

impl LawSettings {
    /// R_law = R + margin, m.
    pub fn law_radius_m(&self) -> f64 {
        self.protected_radius_m + self.margin_m
    }

    /// The law's clearance r_clear = R_law − 2·[`BODY_RADIUS_M`], m.
    pub fn clearance_m(&self) -> f64 {
        self.law_radius_m() - 2.0 * BODY_RADIUS_M
    }

    fn options(&self) -> LawOptions {
        LawOptions {
            gain: self.gain,
            clearance: self.clearance_m(),
            zone: EvasionZone::Radius(self.zone_radius_m),
            actuation: self.actuation,
            ..LawOptions::default()
        }
    }

    /// The robust profile's delay τ = T + response time, s.
    pub fn delay_s(&self) -> f64 {
        self.period_s + self.response_time_s
    }

    /// The checked law of these settings (`None` when they are invalid;
    /// [`crate::Config::validate`] refuses such settings with the option's
    /// name).
    pub fn law(&self) -> Option<RobustLaw> {
        let options = match self.profile {
            Profile::Paper => RobustOptions::paper(self.options()),
            Profile::Robust => {
                // The core's R is the bodies' radii plus its clearance: R
                // itself, so the margin (`margin_m` fixed, the rest from the
                // tracks and the delay) is the core's, capped at
                // `margin_m` + R/2.
                let r = self.protected_radius_m;
                RobustOptions {
                    law: LawOptions {
                        clearance: self.clearance_m() - self.margin_m,
                        ..self.options()
                    },
                    margin: MarginOptions {
                        floor: self.margin_m,
                        max_fraction: 0.5 + self.margin_m / r,
                        ..MarginOptions::default()
                    },
                    delay_s: self.delay_s(),
                    ..RobustOptions::new(self.options())
                }
            }
        };
        RobustLaw::new(options).ok()
    }
}

/// The radius given to every body, m: the core needs a positive one; its
/// only effect is the "hit" distance 2·0.5 = 1 m (the protected radius is
/// R_law whatever it is).
pub const BODY_RADIUS_M: f64 = 0.5;

/// A body for the law.
pub fn point(position_m: DVec3, velocity_mps: DVec3) -> Body {
    Body::new(position_m, velocity_mps, BODY_RADIUS_M)
}

/// The threat screen of one intruder, for the log and the recovery test.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Screened {
    /// The core's threat status (`Threat`, `Diverging`, `Clear`, …).
    pub status: String,
    /// Distance d, m.
    pub distance_m: f64,
    /// Range rate v_r \[16\], m/s (negative while closing).
    pub range_rate_mps: f64,
    /// Miss distance y \[24\], m.
    pub miss_distance_m: f64,
    /// Threat state ξ \[29\], rad/s; `None` when infinite (the core's value
    /// for a pair already inside R_law and closing, the most urgent).
    pub threat_state_radps: Option<f64>,
    /// Time to collide \[13\], s; `None` when not closing.
    pub time_to_collide_s: Option<f64>,
}

/// The screen of `intruder` from `own` against R_law.
pub fn screen(own: &Body, intruder: &Body, s: &LawSettings) -> Screened {
    let c = evade_core::screen(own, intruder, s.clearance_m());
    Screened {
        status: format!("{:?}", c.status),
        distance_m: c.relative.distance,
        range_rate_mps: c.relative.radial_speed,
        miss_distance_m: c.miss_distance,
        threat_state_radps: c.threat_state.is_finite().then_some(c.threat_state),
        time_to_collide_s: c
            .time_to_collide_s
            .is_finite()
            .then_some(c.time_to_collide_s),
    }
}

/// The intruder the law responds to (index into `intruders`) and the
/// command against it; `None` when the law acts on none. The greatest
/// threat state ξ first, ties to the earlier intruder (MODEL §6 "Multiple
/// intruders"); the profile is [`LawSettings::profile`].
pub fn decide(own: &Body, intruders: &[Input], s: &LawSettings) -> Option<(usize, RobustCommand)> {
    let law = s.law()?;
    let capability = evade_sim::methods::capability(Some(&s.limits));
    // Tracks are finite by construction (non-finite message fields are
    // refused upstream); a body that is not gets an inactive command and
    // is passed over rather than allowed to hide the valid ones.
    if !own.is_valid() {
        return None;
    }
    let candidates = intruders
        .iter()
        .enumerate()
        .map(|(i, x)| (i, x.body, x.covariance, x.memory));
    law.select_priority(own, &capability, candidates)
}

/// True when nothing calls for avoidance any more with hysteresis: every
/// intruder is outside the zone, diverging, or passes at least the radius
/// the law would aim at if it met it afresh — R + m, its margin from the
/// track as it is now (R_law with the paper's profile) — plus the recovery
/// margin away. Judged on the law's own margin, so that a vehicle given
/// back its mission is not taken again by the law on the same pass.
pub fn is_clear(own: &Body, intruders: &[Input], s: &LawSettings) -> bool {
    let Some(law) = s.law() else {
        return false;
    };
    let capability = evade_sim::methods::capability(Some(&s.limits));
    intruders.iter().all(|x| {
        let c = evade_core::screen(own, &x.body, s.clearance_m());
        let r = &c.relative;
        let fresh = law.command(
            own,
            &x.body,
            x.covariance.as_ref(),
            &capability,
            Memory::default(),
        );
        !(r.distance < s.zone_radius_m)
            || r.radial_speed >= 0.0
            || c.miss_distance >= fresh.aim_radius + s.recovery_margin_m
    })
}

/// What is sent to the autopilot for one period.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Setpoint {
    /// Velocity to hold, ENU, m/s (inside the speed and vertical envelope).
    pub velocity_enu_mps: DVec3,
    /// Acceleration feed-forward, ENU, m/s² (within the acceleration and
    /// turn-rate limits).
    pub acceleration_enu_mps2: DVec3,
    /// Which limits shaped the command.
    pub limit_flags: LimitFlags,
    /// |delivered| / |commanded| of the acceleration.
    pub fraction: f64,
}

/// The setpoint realising the law's acceleration `commanded_enu_mps2` from
/// the own velocity `velocity_enu_mps` (zero acceleration: hold the
/// velocity).
pub fn setpoint(velocity_enu_mps: DVec3, commanded_enu_mps2: DVec3, s: &LawSettings) -> Setpoint {
    let sat = saturate(&s.limits, velocity_enu_mps, commanded_enu_mps2);
    let velocity = s
        .limits
        .project_velocity(velocity_enu_mps + sat.acceleration * s.period_s);
    Setpoint {
        velocity_enu_mps: velocity,
        acceleration_enu_mps2: sat.acceleration,
        limit_flags: sat.flags,
        fraction: sat.fraction,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use evade_sim::Preset;

    /// Intruders with no covariance, not engaged.
    fn bare(bodies: &[Body]) -> Vec<Input> {
        bodies
            .iter()
            .map(|&body| Input {
                body,
                covariance: None,
                memory: Memory::default(),
            })
            .collect()
    }

    /// The settings below with the robust profile.
    fn robust() -> LawSettings {
        LawSettings {
            profile: Profile::Robust,
            ..settings()
        }
    }

    fn diagonal(x: f64) -> [[f64; 3]; 3] {
        [[x, 0.0, 0.0], [0.0, x, 0.0], [0.0, 0.0, x]]
    }

    fn settings() -> LawSettings {
        LawSettings {
            protected_radius_m: 25.0,
            margin_m: 5.0,
            zone_radius_m: 150.0,
            gain: 3.0,
            recovery_margin_m: 5.0,
            limits: Preset::Multirotor.limits(),
            actuation: Preset::Multirotor.actuation(),
            period_s: 0.05,
            profile: Profile::Paper,
            response_time_s: 0.5,
        }
    }

    #[test]
    fn head_on_by_hand() {
        // Own at the origin flying north at 10 m/s, intruder 100 m north
        // flying south at 10 m/s: d = 100, |v| = 20, y = 0, R_law = 30,
        // ξ = |v|·R_law/(d(d − R_law)) = 20·30/(100·70) = 0.085 714 rad/s,
        // u = 3ξ = 0.257 14 rad/s, |a| = u·|v| = 5.142 9 m/s² before the
        // 5 m/s² limit.
        let s = settings();
        let own = point(DVec3::ZERO, DVec3::new(0.0, 10.0, 0.0));
        let intruder = point(DVec3::new(0.0, 100.0, 0.0), DVec3::new(0.0, -10.0, 0.0));
        let (i, c) = decide(&own, &bare(&[intruder]), &s).unwrap();
        assert_eq!(i, 0);
        assert!((c.command.rate - 3.0 * 20.0 * 30.0 / 7000.0).abs() < 1e-12);
        assert!((c.command.acceleration.length() - c.command.rate * 20.0).abs() < 1e-9);
        // Degenerate plane: a right turn (east) for a northbound vehicle.
        assert!(c.command.acceleration.x > 0.0);
        let sp = setpoint(own.velocity, c.command.acceleration, &s);
        assert!((sp.acceleration_enu_mps2.length() - 5.0).abs() < 1e-9);
        assert!(sp.limit_flags.has(LimitFlags::ACCELERATION));
        assert!((sp.velocity_enu_mps - DVec3::new(0.25, 10.0, 0.0)).length() < 1e-9);
        let sc = screen(&own, &intruder, &s);
        assert_eq!(sc.status, "Threat");
        assert_eq!(sc.time_to_collide_s, Some(70.0 / 20.0));
        assert!(!is_clear(&own, &bare(&[intruder]), &s));
    }

    #[test]
    fn a_climb_the_limits_remove_becomes_a_turn() {
        // The intruder passes 3 m below the own line, so the paper's plane
        // asks for a climb; at the multirotor's climb limit (5 m/s) it
        // cannot climb, and the law turns instead.
        let s = robust();
        let intruder = point(DVec3::new(0.0, 60.0, -3.0), DVec3::new(0.0, -10.0, 0.0));
        let free = decide(
            &point(DVec3::ZERO, DVec3::new(0.0, 10.0, 0.0)),
            &bare(&[intruder]),
            &s,
        )
        .unwrap()
        .1;
        assert!(
            free.command.acceleration.z > 0.0,
            "{}",
            free.command.acceleration
        );
        let climbing = point(DVec3::ZERO, DVec3::new(0.0, 10.0, 5.0));
        let (_, c) = decide(&climbing, &bare(&[intruder]), &s).unwrap();
        assert!(
            c.command.acceleration.z <= 1e-9,
            "{}",
            c.command.acceleration
        );
        assert!(
            c.command.acceleration.x.abs() > 0.1,
            "{}",
            c.command.acceleration
        );
    }

    #[test]
    fn the_robust_profile_waits_until_the_time_left_calls_for_it() {
        // Own flying north at 10 m/s at a standing obstacle on its line:
        // t_c = (d − 30)/10 s to R_law = 30 m. The paper's profile acts as
        // soon as the obstacle is in the zone (150 m); the robust one once
        // 1.5·(T + τ) ≥ t_c, τ = 0.05 + 0.5 s, T the time it needs to open
        // the miss under the limits — between 90 m (t_c = 6 s) and 100 m
        // (7 s) here.
        let robust = robust();
        assert_eq!(robust.law().unwrap().options().delay_s, 0.05 + 0.5);
        let own = point(DVec3::ZERO, DVec3::new(0.0, 10.0, 0.0));
        let at = |d: f64| bare(&[point(DVec3::new(0.0, d, 0.0), DVec3::ZERO)]);
        assert!(decide(&own, &at(100.0), &settings()).is_some());
        assert!(decide(&own, &at(100.0), &robust).is_none());
        let (_, c) = decide(&own, &at(90.0), &robust).unwrap();
        assert!(c.command.is_active());
        let start = 1.5 * (c.time_needed + 0.55);
        assert!((6.0..7.0).contains(&start), "{start}");
        // No tangential speed and no covariance: the margin is margin_m.
        assert_eq!(c.margin, 5.0);
    }

    #[test]
    fn a_track_covariance_widens_the_robust_margin_and_the_memory_the_aim() {
        // An obstacle track with σ = 2 m across the line of sight, in 60 m
        // ahead, closing at 20 m/s: m = 5 + 2·√(4 + t²·σ_v²) at least 9 m
        // (below the cap 5 + R/2 = 17.5 m); engaged, the aim is
        // (R + m)·1.1.
        let robust = robust();
        let own = point(DVec3::ZERO, DVec3::new(0.0, 10.0, 0.0));
        let intruder = point(DVec3::new(0.0, 60.0, 0.0), DVec3::new(0.0, -10.0, 0.0));
        let tracked = Input {
            body: intruder,
            covariance: Some(Covariance {
                position: diagonal(4.0),
                velocity: diagonal(0.25),
                process_noise: 0.0,
            }),
            memory: Memory::default(),
        };
        let (_, c) = decide(&own, &[tracked], &robust).unwrap();
        assert!(c.margin >= 9.0 && c.margin <= 17.5, "{}", c.margin);
        assert!((c.aim_radius - (25.0 + c.margin)).abs() < 1e-9);
        let engaged = Input {
            memory: Memory { engaged: true },
            ..tracked
        };
        let (_, e) = decide(&own, &[engaged], &robust).unwrap();
        assert!((e.aim_radius - (25.0 + e.margin) * 1.1).abs() < 1e-9);
    }

    #[test]
    fn recovery_is_judged_on_the_laws_own_margin() {
        // Regression (a radar track over UDP): the recovery test asked for
        // R_law + 5 = 35 m while the robust law, meeting the same track
        // afresh, aimed at R + m = 42.5 m (margin at its cap); the mission
        // was given back and the law took the vehicle again on the same
        // pass. An intruder 100 m ahead passing 40 m abeam, closing at
        // 20 m/s: v_t = 20·40/√(40² + 100²) = 7.428 m/s.
        let robust = robust();
        let own = point(DVec3::ZERO, DVec3::new(0.0, 10.0, 0.0));
        let body = point(DVec3::new(40.0, 100.0, 0.0), DVec3::new(0.0, -10.0, 0.0));
        // The paper's profile: 40 ≥ 30 + 5.
        assert!(is_clear(&own, &bare(&[body]), &settings()));
        // Robust, no covariance: m = 5 + 7.428·0.55 = 9.085, 40 ≥ 34.085 + 5.
        assert!(is_clear(&own, &bare(&[body]), &robust));
        // Robust, a track known to 10 m: m at its cap 5 + 12.5, 40 < 42.5 + 5.
        let uncertain = Input {
            covariance: Some(Covariance {
                position: diagonal(100.0),
                velocity: diagonal(1.0),
                process_noise: 0.0,
            }),
            ..bare(&[body])[0]
        };
        assert!(!is_clear(&own, &[uncertain], &robust));
    }

    #[test]
    fn the_greatest_threat_state_has_priority() {
        // Two intruders closing head-on: the nearer one has the greater ξ
        // (20·30/(60·30) = 0.333 against 20·30/(120·90) = 0.056 rad/s) and
        // is the one responded to, whatever the order.
        let s = settings();
        let own = point(DVec3::ZERO, DVec3::new(0.0, 10.0, 0.0));
        let far = point(DVec3::new(0.0, 120.0, 0.0), DVec3::new(0.0, -10.0, 0.0));
        let near = point(DVec3::new(0.0, -60.0, 0.0), DVec3::new(0.0, 30.0, 0.0));
        let (i, c) = decide(&own, &bare(&[far, near]), &s).unwrap();
        assert_eq!(i, 1);
        assert!((c.command.threat_state - 20.0 * 30.0 / (60.0 * 30.0)).abs() < 1e-12);
        let (i, _) = decide(&own, &bare(&[near, far]), &s).unwrap();
        assert_eq!(i, 0);
    }

    #[test]
    fn outside_the_zone_and_diverging_are_clear() {
        let s = settings();
        let own = point(DVec3::ZERO, DVec3::new(0.0, 10.0, 0.0));
        let far = point(DVec3::new(0.0, 200.0, 0.0), DVec3::new(0.0, -10.0, 0.0));
        let behind = point(DVec3::new(0.0, -40.0, 0.0), DVec3::new(0.0, -10.0, 0.0));
        assert!(decide(&own, &bare(&[far, behind]), &s).is_none());
        assert!(is_clear(&own, &bare(&[far, behind]), &s));
    }

    #[test]
    fn inside_r_law_and_closing_logs_without_infinities() {
        // ξ is +∞ for a pair inside R_law and closing: the screen says None,
        // and the record reads back (JSON has no infinity).
        let s = settings();
        let own = point(DVec3::ZERO, DVec3::new(0.0, 10.0, 0.0));
        let close = point(DVec3::new(0.0, 20.0, 0.0), DVec3::new(0.0, -10.0, 0.0));
        let sc = screen(&own, &close, &s);
        assert_eq!(sc.status, "InsideProtectedSphere");
        let json = serde_json::to_string(&sc).unwrap();
        let back: Screened = serde_json::from_str(&json).unwrap();
        assert_eq!(back, sc);
    }

    #[test]
    fn setpoint_never_leaves_the_envelope() {
        let s = settings();
        // At the maximum speed, a command along the velocity cannot speed
        // the vehicle up; at the climb limit it cannot climb faster.
        let v = DVec3::new(0.0, 15.0, 0.0);
        let sp = setpoint(v, DVec3::new(0.0, 4.0, 0.0), &s);
        assert!(sp.velocity_enu_mps.length() <= 15.0 + 1e-12);
        let v = DVec3::new(0.0, 5.0, 5.0);
        let sp = setpoint(v, DVec3::new(0.0, 0.0, 3.0), &s);
        assert!(sp.velocity_enu_mps.z <= 5.0 + 1e-12);
        // A non-finite command is no command.
        let sp = setpoint(v, DVec3::new(f64::NAN, 0.0, 0.0), &s);
        assert_eq!(sp.acceleration_enu_mps2, DVec3::ZERO);
        assert_eq!(sp.velocity_enu_mps, v);
    }
}
