//! Invariants of the model over random inputs (MODEL §3–6).

use evade_core::math::{angle_between, rotate_about};
use evade_core::threat::{threat_state_eq29, ThreatStatus};
use evade_core::{assess, command, Actuation, Body, CommandStatus, DVec3, LawOptions};
use proptest::prelude::*;

fn vec3(range: f64) -> impl Strategy<Value = DVec3> {
    (-range..range, -range..range, -range..range).prop_map(|(x, y, z)| DVec3::new(x, y, z))
}

/// Any f64, non-finite ones included.
fn any_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -1e3..1e3f64,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(0.0),
        1 => any::<f64>(),
    ]
}

fn any_vec3() -> impl Strategy<Value = DVec3> {
    (any_f64(), any_f64(), any_f64()).prop_map(|(x, y, z)| DVec3::new(x, y, z))
}

fn body(range: f64, speed: f64) -> impl Strategy<Value = Body> {
    (vec3(range), vec3(speed), 0.5..15.0f64).prop_map(|(p, v, r)| Body::new(p, v, r))
}

/// A pair on a collision course inside the evasion zone, by construction: B
/// anywhere, A at a distance in (R, 2R), the relative velocity inside the miss
/// cone (ψ < ψ_miss), in a random plane. Clearance 5.
fn threat_pair() -> impl Strategy<Value = (Body, Body)> {
    threat_pair_at(1.02..1.98, 0.0..0.98)
}

/// [`threat_pair`] with A at `zone`·R from B and ψ at `frac`·ψ_miss.
fn threat_pair_at(
    zone: std::ops::Range<f64>,
    frac: std::ops::Range<f64>,
) -> impl Strategy<Value = (Body, Body)> {
    (
        body(100.0, 20.0),
        vec3(1.0),
        vec3(1.0),
        0.5..15.0f64,
        zone,
        frac,
        0.5..30.0f64,
    )
        .prop_filter_map(
            "degenerate direction",
            |(b, dir, side, ra, zone, frac, speed)| {
                let r_hat = dir.try_normalize()?;
                let protected = ra + b.radius + 5.0;
                let d = zone * protected;
                let miss = libm::asin(protected / d);
                let psi = frac * miss;
                let axis = r_hat.cross(side).try_normalize()?;
                // v at angle ψ from the line of sight −r̂.
                let v = rotate_about(-r_hat, axis, psi) * speed;
                let a = Body::new(b.position + r_hat * d, b.velocity + v, ra);
                Some((a, b))
            },
        )
}

fn actuation() -> impl Strategy<Value = Actuation> {
    prop_oneof![
        Just(Actuation::Relative),
        Just(Actuation::Gyroscopic),
        Just(Actuation::SpeedPreserving {
            min_efficiency: 0.1
        }),
    ]
}

fn finite3(v: DVec3) -> bool {
    v.x.is_finite() && v.y.is_finite() && v.z.is_finite()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    /// The singularity-free ξ of MODEL §5 equals [29] wherever |cos ψ| is not small.
    #[test]
    fn simplified_threat_state_equals_eq29((a, b) in threat_pair()) {
        let s = assess(&a, &b, 5.0);
        prop_assume!(s.status() == ThreatStatus::Threat);
        prop_assume!(libm::cos(s.encounter_angle).abs() > 0.05);
        let original = threat_state_eq29(s.screen.relative.radial_speed, s.screen.relative.distance,
            s.screen.protected_radius, s.encounter_angle, s.miss_angle);
        let tol = 1e-9 * (1.0 + original.abs());
        prop_assert!((s.screen.threat_state - original).abs() <= tol, "{} vs {}", s.screen.threat_state, original);
    }

    /// A and B compute the same evasion axis.
    #[test]
    fn both_vehicles_agree_on_the_axis((a, b) in threat_pair()) {
        let o = LawOptions { gain: 1.0, clearance: 5.0, ..LawOptions::default() };
        let ca = command(&a, &b, &o);
        let cb = command(&b, &a, &o);
        prop_assert_eq!(ca.status, cb.status);
        if ca.is_active() {
            prop_assert!((ca.axis - cb.axis).length() < 1e-12);
            prop_assert!((ca.rate - cb.rate).abs() <= 1e-12 * (1.0 + ca.rate));
        }
    }

    /// Rotating v about +n increases ψ.
    #[test]
    fn rotation_about_axis_increases_encounter_angle((a, b) in threat_pair(), angle in 1e-4..0.05f64) {
        let o = LawOptions { gain: 1.0, clearance: 5.0, ..LawOptions::default() };
        let c = command(&a, &b, &o);
        prop_assume!(c.status == CommandStatus::Evading || c.status == CommandStatus::EvadingDegeneratePlane);
        let r = a.position - b.position;
        let v = a.velocity - b.velocity;
        let before = angle_between(-r, v);
        let after = angle_between(-r, rotate_about(v, c.axis, angle));
        prop_assert!(after > before, "{} -> {}", before, after);
    }

    /// Relative actuation is perpendicular to the relative velocity; gyroscopic
    /// and speed-preserving to the vehicle's own velocity.
    #[test]
    fn accelerations_are_perpendicular((a, b) in threat_pair(), act in actuation()) {
        let o = LawOptions { gain: 3.0, clearance: 5.0, actuation: act, ..LawOptions::default() };
        let c = command(&a, &b, &o);
        prop_assume!(c.is_active());
        let reference = match act {
            Actuation::Relative => a.velocity - b.velocity,
            _ => a.velocity,
        };
        let scale = c.acceleration.length() * reference.length();
        prop_assert!(c.acceleration.dot(reference).abs() <= 1e-9 * (1.0 + scale));
    }

    /// The cooperative shares add up to the full relative turn rate (k_A + k_B)·ξ.
    #[test]
    fn cooperative_shares_add_up((a, b) in threat_pair(), ka in 0.0..5.0f64, kb in 0.0..5.0f64) {
        let oa = LawOptions { gain: ka, clearance: 5.0, ..LawOptions::default() };
        let ob = LawOptions { gain: kb, clearance: 5.0, ..LawOptions::default() };
        let ca = command(&a, &b, &oa);
        let cb = command(&b, &a, &ob);
        let s = assess(&a, &b, 5.0);
        prop_assume!(s.status() == ThreatStatus::Threat && ca.rate + cb.rate > 0.0);
        prop_assume!(!ca.saturated && !cb.saturated);
        let v = a.velocity - b.velocity;
        // d(v_A − v_B)/dt = (ω_A + ω_B) × v
        let relative_accel = ca.acceleration - cb.acceleration;
        let n = if ca.is_active() { ca.axis } else { cb.axis };
        let expected = n.cross(v) * ((ka + kb) * s.screen.threat_state);
        prop_assert!((relative_accel - expected).length() <= 1e-9 * (1.0 + expected.length()));
    }

    /// u ≥ 0 always, and every output is finite for finite inputs.
    #[test]
    fn command_is_nonnegative_and_finite(a in body(100.0, 30.0), b in body(100.0, 30.0), k in 0.0..60.0f64, act in actuation()) {
        let o = LawOptions { gain: k, clearance: 5.0, actuation: act, ..LawOptions::default() };
        let c = command(&a, &b, &o);
        prop_assert!(c.rate >= 0.0 && c.rate.is_finite());
        prop_assert!(finite3(c.acceleration) && finite3(c.angular_rate()) && finite3(c.axis));
        prop_assert!(c.delivered_rate.is_finite());
        let s = assess(&a, &b, 5.0);
        prop_assert!(s.screen.relative.distance.is_finite() && s.encounter_angle.is_finite());
        prop_assert!(s.miss_angle.is_finite() && s.screen.miss_distance.is_finite());
        prop_assert!(s.screen.threat_state >= 0.0);
        prop_assert!(s.screen.time_to_collide_s >= 0.0);
    }

    /// Bad input never panics and never gives a non-finite command.
    #[test]
    fn bad_input_gives_a_status(pa in any_vec3(), va in any_vec3(), pb in any_vec3(), vb in any_vec3(),
                                ra in any_f64(), rb in any_f64(), clear in any_f64(), k in any_f64()) {
        let a = Body::new(pa, va, ra);
        let b = Body::new(pb, vb, rb);
        let o = LawOptions { gain: k, clearance: clear, ..LawOptions::default() };
        let c = command(&a, &b, &o);
        prop_assert!(c.rate.is_finite() && c.rate >= 0.0);
        prop_assert!(finite3(c.acceleration) && finite3(c.angular_rate()));
        let finite_input = finite3(pa) && finite3(va) && finite3(pb) && finite3(vb)
            && ra.is_finite() && rb.is_finite() && ra > 0.0 && rb > 0.0 && clear.is_finite() && clear >= 0.0;
        if !finite_input {
            prop_assert!(matches!(c.status, CommandStatus::InvalidInput(_)), "{:?}", c.status);
        }
    }
}

/// Coincident positions and zero relative velocity are statuses, not NaNs.
#[test]
fn coincident_and_motionless_pairs() {
    let o = LawOptions::with_gain(1.0, 5.0);
    let a = Body::new(DVec3::ZERO, DVec3::X, 10.0);
    let b = Body::new(DVec3::ZERO, -DVec3::X, 10.0);
    let c = command(&a, &b, &o);
    assert_eq!(
        assess(&a, &b, 5.0).status(),
        ThreatStatus::InsideProtectedSphere
    );
    assert!(c.rate.is_finite() && finite3(c.acceleration));
    let a = Body::new(DVec3::new(30.0, 0.0, 0.0), DVec3::X, 10.0);
    let b = Body::new(DVec3::ZERO, DVec3::X, 10.0);
    let c = command(&a, &b, &o);
    assert_eq!(assess(&a, &b, 5.0).status(), ThreatStatus::NoRelativeMotion);
    assert_eq!(c.rate, 0.0);
}

mod robust_profile {
    use super::*;
    use evade_core::{Capability, Memory, RobustLaw, RobustOptions};

    /// `command_or_wait` against the full `command` (the two properties
    /// above).
    fn or_wait_against_the_command(
        law: &RobustLaw,
        a: &Body,
        b: &Body,
        cov: Option<&evade_core::Covariance>,
        cap: &Capability,
        memory: Memory,
    ) -> Result<(), TestCaseError> {
        let full = law.command(a, b, cov, cap, memory);
        let first = law.command_or_wait(a, b, cov, cap, memory);
        match law.slack(&full) {
            None => {
                prop_assert_eq!(but_time_needed(&first), but_time_needed(&full));
                prop_assert!(law.slack(&first).is_none());
                if first.command.is_active() {
                    prop_assert!(
                        first.time_needed >= full.time_needed,
                        "{} below {}",
                        first.time_needed,
                        full.time_needed
                    );
                } else {
                    prop_assert_eq!(first.time_needed.to_bits(), full.time_needed.to_bits());
                }
            }
            Some(s) => {
                prop_assert!(s > 0.0, "a waiting command has time in hand: {}", s);
                prop_assert_eq!(first.command.status, full.command.status);
                let s_first = law.slack(&first);
                prop_assert!(
                    s_first.is_some_and(|f| f > 0.0 && f <= s),
                    "{:?} against {}",
                    s_first,
                    s
                );
            }
        }
        Ok(())
    }

    /// Every field of a robust command but its time needed, to the bit.
    fn but_time_needed(c: &evade_core::RobustCommand) -> String {
        let c = evade_core::RobustCommand {
            time_needed: 0.0,
            ..*c
        };
        format!("{c:?}")
    }

    /// The robust law with time-based activation (`factor`, delay, zone
    /// radius), limits it meets in turns and climbs, and a covariance with
    /// cross terms.
    fn time_activated(
        factor: f64,
        delay: f64,
        zone: f64,
    ) -> (RobustLaw, Capability, evade_core::Covariance) {
        let mut o = RobustOptions::new(LawOptions::with_gain(2.0, 5.0));
        o.delay_s = delay;
        o.activation = evade_core::Activation::Time { factor };
        o.law.zone = evade_core::EvasionZone::Radius(zone);
        let cap = Capability {
            max_acceleration: 5.0,
            max_turn_rate: 1.5,
            max_climb_rate: 5.0,
            max_descent_rate: 3.0,
            max_speed: 15.0,
            ..Capability::UNLIMITED
        };
        let cov = evade_core::Covariance {
            position: [[4.0, 0.5, 0.0], [0.5, 3.0, 0.0], [0.0, 0.0, 1.0]],
            velocity: [[0.2, 0.0, 0.0], [0.0, 0.3, 0.1], [0.0, 0.1, 0.1]],
            process_noise: 0.5,
        };
        (RobustLaw::new(o).unwrap(), cap, cov)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2000))]

        /// With every piece off the robust profile is the paper's law, bit
        /// for bit (the paper's cases depend on it).
        #[test]
        fn every_piece_off_is_the_paper_law((a, b) in threat_pair(), gain in 0.0..50.0f64, act in actuation()) {
            let o = LawOptions { actuation: act, ..LawOptions::with_gain(gain, 5.0) };
            let robust = RobustLaw::new(RobustOptions::paper(o)).unwrap();
            let c = robust.command(&a, &b, None, &Capability::UNLIMITED, Memory::default());
            prop_assert_eq!(c.command, command(&a, &b, &o));
        }

        /// The robust command is always finite, and never asks for more
        /// than the law's rate cap.
        #[test]
        fn robust_commands_are_finite((a, b) in threat_pair(), engaged in any::<bool>()) {
            let mut o = RobustOptions::new(LawOptions::with_gain(2.0, 5.0));
            o.delay_s = 0.1;
            let cap = Capability { max_acceleration: 5.0, max_climb_rate: 1.0, max_descent_rate: 1.0, max_speed: 15.0, ..Capability::UNLIMITED };
            let c = RobustLaw::new(o).unwrap().command(&a, &b, None, &cap, Memory { engaged });
            prop_assert!(finite3(c.command.acceleration));
            prop_assert!(c.command.rate.is_finite() && c.command.rate >= 0.0);
            prop_assert!(c.command.rate <= o.law.max_turn_rate);
            prop_assert!(c.margin >= 0.0 && c.margin <= 0.5 * (a.radius + b.radius + 5.0) + 1e-9);
        }

        /// The command from the relative state (as a tracker gives it) is
        /// the command of the two bodies, bit for bit, with every piece on.
        #[test]
        fn command_relative_is_the_command_of_the_bodies((a, b) in threat_pair(), engaged in any::<bool>(), floor in 0.0..10.0f64) {
            let mut o = RobustOptions::new(LawOptions::with_gain(2.0, 5.0));
            o.delay_s = 0.1;
            o.margin.floor = floor;
            let law = RobustLaw::new(o).unwrap();
            let cap = Capability { max_acceleration: 5.0, max_climb_rate: 1.0, max_descent_rate: 1.0, max_speed: 15.0, ..Capability::UNLIMITED };
            let cov = evade_core::Covariance {
                position: [[4.0, 0.5, 0.0], [0.5, 3.0, 0.0], [0.0, 0.0, 1.0]],
                velocity: [[0.2, 0.0, 0.0], [0.0, 0.3, 0.1], [0.0, 0.1, 0.1]],
                process_noise: 0.5,
            };
            let memory = Memory { engaged };
            let bodies = law.command(&a, &b, Some(&cov), &cap, memory);
            let relative = law.command_relative(
                a.position - b.position,
                a.velocity - b.velocity,
                a.velocity,
                a.radius + b.radius,
                Some(&cov),
                &cap,
                memory,
            );
            prop_assert_eq!(format!("{bodies:?}"), format!("{relative:?}"));
        }

        /// `idle_for` says the law is idle exactly when its command is
        /// (its shortcut through the reference plane included), with every
        /// piece on, engaged or not, with and without an uncertainty.
        #[test]
        fn idle_for_is_the_command_not_acting(
            (a, b) in threat_pair(),
            engaged in any::<bool>(),
            factor in 1.0..3.0f64,
            delay in 0.0..0.5f64,
            zone in 30.0..400.0f64,
            with_cov in any::<bool>(),
        ) {
            let (law, cap, cov) = time_activated(factor, delay, zone);
            let cov = with_cov.then_some(cov);
            let memory = Memory { engaged };
            let c = law.command(&a, &b, cov.as_ref(), &cap, memory);
            prop_assert_eq!(law.idle_for(&a, &b, cov.as_ref(), &cap, memory), !c.command.is_active());
        }

        /// `command_or_wait` is the command bit for bit except where the
        /// law waits and in the time needed of an active command; where
        /// the law waits it waits too, with a slack in (0, the law's]: the
        /// time needed of the plane that showed the wait is at least the
        /// least over the planes; active, the time needed is the least or,
        /// where no other plane could replace the reference nor show a
        /// wait, the reference's.
        #[test]
        fn command_or_wait_is_the_command_or_waits_with_less_slack(
            (a, b) in threat_pair_at(1.02..12.0, 0.0..1.2),
            engaged in any::<bool>(),
            factor in 1.0..3.0f64,
            delay in 0.0..0.5f64,
            with_cov in any::<bool>(),
        ) {
            let (law, cap, cov) = time_activated(factor, delay, 300.0);
            let cov = with_cov.then_some(cov);
            or_wait_against_the_command(&law, &a, &b, cov.as_ref(), &cap, Memory { engaged })?;
        }

        /// The same, for a multirotor whose law starts or is about to: a
        /// pass drawn at any time before closest approach (where the law
        /// waits, starts, or acts), the own vehicle inside its envelope or
        /// on one of its boundaries (climbing or descending at the limit,
        /// at the largest speed), where the planes past the reference are
        /// what shows the wait or not.
        #[test]
        fn command_or_wait_is_the_command_about_the_activation(
            heading in 0.0..std::f64::consts::TAU,
            own_speed in 3.0..15.0f64,
            climb in prop_oneof![1 => Just(5.0), 1 => Just(-3.0), 3 => -3.0..5.0f64],
            at_largest_speed in any::<bool>(),
            intruder in vec3(12.0),
            miss in 0.0..40.0f64,
            side in vec3(1.0),
            t_cpa in 0.2..12.0f64,
            engaged in any::<bool>(),
            with_cov in any::<bool>(),
        ) {
            let (law, cap, cov) = time_activated(1.5, 0.1, 300.0);
            let level = DVec3::new(libm::sin(heading), libm::cos(heading), 0.0);
            let horizontal = if at_largest_speed {
                (15.0f64 * 15.0 - climb * climb).max(0.0).sqrt()
            } else {
                own_speed
            };
            let own_velocity = level * horizontal + DVec3::Z * climb;
            let v = own_velocity - intruder;
            let w = v.try_normalize();
            let across = w.and_then(|w| (side - w * side.dot(w)).try_normalize());
            prop_assume!(w.is_some() && across.is_some());
            // r = p_A − p_B: the miss vector now, less t_cpa of v.
            let r = across.unwrap() * miss - v * t_cpa;
            // R = 10 + 10 + 5 m, a miss of up to 1.6 R.
            let (own, other) = (
                Body::new(r, own_velocity, 10.0),
                Body::new(DVec3::ZERO, intruder, 10.0),
            );
            let cov = with_cov.then_some(cov);
            or_wait_against_the_command(&law, &own, &other, cov.as_ref(), &cap, Memory { engaged })?;
        }

        /// `select_priority` (which stops a waiting command at the first
        /// plane that shows the wait) picks the intruder and the command
        /// that the full evaluation of every intruder's command picks, bit
        /// for bit: the first of greatest ξ among the active ones.
        #[test]
        fn select_priority_is_the_greatest_active_full_command(
            (own, first) in threat_pair_at(1.02..12.0, 0.0..1.2),
            others in proptest::collection::vec((threat_pair_at(1.02..12.0, 0.0..1.2), any::<bool>(), any::<bool>()), 0..5),
            first_cov in any::<bool>(),
            first_engaged in any::<bool>(),
            factor in 1.0..3.0f64,
            delay in 0.0..0.5f64,
        ) {
            let (law, cap, cov) = time_activated(factor, delay, 300.0);
            // Every intruder's pair carried over to the own vehicle: its
            // relative state to `own` is the one its pair was built with.
            let crowd = std::iter::once(((own, first), first_cov, first_engaged)).chain(others);
            let list: Vec<_> = crowd
                .enumerate()
                .map(|(id, ((a, b), with_cov, engaged))| {
                    let b = Body::new(own.position + (b.position - a.position), own.velocity + (b.velocity - a.velocity), b.radius);
                    (id, b, with_cov.then_some(cov), Memory { engaged })
                })
                .collect();
            let mut expected: Option<(usize, evade_core::RobustCommand)> = None;
            for (id, b, c, m) in &list {
                let full = law.command(&own, b, c.as_ref(), &cap, *m);
                if full.command.is_active()
                    && expected.as_ref().is_none_or(|(_, e)| full.command.threat_state > e.command.threat_state)
                {
                    expected = Some((*id, full));
                }
            }
            let got = law.select_priority(&own, &cap, list.iter().copied());
            let without_time = |c: &Option<(usize, evade_core::RobustCommand)>| c.as_ref().map(|(id, c)| (*id, but_time_needed(c)));
            prop_assert_eq!(without_time(&got), without_time(&expected));
            if let (Some((_, g)), Some((_, e))) = (&got, &expected) {
                prop_assert!(g.time_needed >= e.time_needed, "{} below {}", g.time_needed, e.time_needed);
            }
        }

        /// Two vehicles running the robust law against each other push the
        /// closest point apart: B's sense is the opposite of A's (the
        /// reference plane's push ŷ + m·ĉ is odd in (r, v)).
        #[test]
        fn two_vehicles_push_apart((a, b) in threat_pair(), floor in 0.0..20.0f64) {
            let mut o = RobustOptions::new(LawOptions::with_gain(2.0, 5.0));
            o.margin.floor = floor;
            o.margin.max_fraction = 1.0;
            o.activation = evade_core::Activation::Zone;
            o.plane = evade_core::PlaneChoice::Unique;
            o.law.zone = evade_core::EvasionZone::Radius(1e9);
            let law = RobustLaw::new(o).unwrap();
            let ca = law.command(&a, &b, None, &Capability::UNLIMITED, Memory::default());
            let cb = law.command(&b, &a, None, &Capability::UNLIMITED, Memory::default());
            prop_assume!(ca.command.is_active() && cb.command.is_active());
            let w = (a.velocity - b.velocity).normalize();
            let sa = ca.command.axis.cross(w);
            let sb = cb.command.axis.cross(-w);
            prop_assert!((sa + sb).length() < 1e-6, "A {} B {}", sa, sb);
        }
    }
}
