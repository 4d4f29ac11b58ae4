//! Realism: vehicle limits, sampled controllers with latency, onboard sensing
//! and tracking, the detection-range envelope.

use evade_core::{command, Actuation, Body, DVec3, LawOptions};
use evade_sim::envelope::{avoids, min_detection_range, EnvelopeConfig, Geometry};
use evade_sim::rng::Rng;
use evade_sim::tracker::{spherical, Measurement, TrackerConfig};
use evade_sim::{
    paper, saturate, simulate, ControlLoop, LimitFlags, Preset, Run, Scenario, ScenarioError,
    SensorSpec, Simulator, TrackStatus, Tracker, VehicleLimits, VehicleSpec,
};
use proptest::prelude::*;

const SLACK: f64 = 1e-9;

/// Every limit of `l` holds for acceleration `a` flown at velocity `v`.
fn check_acceleration(l: &VehicleLimits, v: DVec3, a: DVec3, what: &str) {
    assert!(a.is_finite(), "{what}: {a:?}");
    assert!(
        a.length() <= l.max_acceleration * (1.0 + SLACK),
        "{what}: |a| = {} > {}",
        a.length(),
        l.max_acceleration
    );
    let speed = v.length();
    if speed > 0.0 {
        let turn = v.cross(a).length() / (speed * speed);
        assert!(
            turn <= l.max_turn_rate * (1.0 + SLACK),
            "{what}: turn rate {turn} > {}",
            l.max_turn_rate
        );
    }
}

fn check_velocity(l: &VehicleLimits, v: DVec3, what: &str) {
    assert!(
        l.envelope_violation(v).is_none(),
        "{what}: {:?}",
        l.envelope_violation(v)
    );
}

/// Scenarios that push on every limit: the paper's cases (multirotor limits)
/// and SI encounters of a fixed wing flown with relative actuation (so its
/// speed and climb rate are asked to change).
fn limited_scenarios() -> Vec<Scenario> {
    let mut out = Vec::new();
    for n in [2, 3, 4, 6, 8] {
        let mut s = paper::case(n).unwrap();
        s.sim.t_end = 15.0;
        for v in &mut s.vehicles {
            let mut l = Preset::Multirotor.limits();
            if n == 6 {
                // Case 6 climbs to 4.92: a 4 m/s climb limit binds.
                l.max_climb_rate = 4.0;
            }
            v.limits = Some(l);
        }
        out.push(s);
    }
    // A fixed wing at its minimum speed, an intruder crossing from above and
    // behind: the law asks it to slow down and climb.
    let fw = Preset::FixedWing.limits();
    // (actuation, A's vertical speed, B's height, B's vertical speed, B from
    // the east): from the east the right turn slows A down; the last two are
    // mirror images in z.
    for (actuation, vz, bz, bvz, east) in [
        (Actuation::Relative, 3.0, 23.0, -1.6, 1.0),
        (Preset::FixedWing.actuation(), -3.5, -9.5, -1.6, -1.0),
        (Preset::FixedWing.actuation(), 3.5, 9.5, 1.6, -1.0),
    ] {
        let mut a = VehicleSpec::new(
            "A",
            1.5,
            DVec3::new(0.0, -60.0, 0.0),
            DVec3::new(0.0, 12.0, vz),
            5.0,
        );
        a.actuation = actuation;
        a.limits = Some(fw);
        let b = VehicleSpec::new(
            "B",
            1.5,
            DVec3::new(70.0 * east, 0.0, bz),
            DVec3::new(-14.0 * east, 0.0, bvz),
            0.0,
        );
        out.push(Scenario {
            name: "fixed wing".into(),
            description: String::new(),
            vehicles: vec![a, b],
            law: evade_sim::LawConfig {
                clearance: 5.0,
                zone: evade_core::EvasionZone::Radius(60.0),
                ..Default::default()
            },
            sim: evade_sim::SimConfig {
                t_end: 12.0,
                ..Default::default()
            },
            ..Scenario::default()
        });
    }
    out
}

#[test]
fn no_limit_is_exceeded_in_any_sample_or_step() {
    let mut flags_seen = 0u8;
    for s in limited_scenarios() {
        let run = simulate(&s).unwrap();
        for (i, series) in run.vehicle_series.iter().enumerate() {
            let Some(l) = s.vehicles[i].limits else {
                continue;
            };
            for x in series {
                let what = format!("{} vehicle {i} sample t = {}", s.name, x.t);
                check_acceleration(&l, x.velocity, x.acceleration, &what);
                check_velocity(&l, x.velocity, &what);
                assert!((0.0..=1.0).contains(&x.saturation), "{what}");
                flags_seen |= x.limits.0;
            }
        }
        // And by hand, step by step, independently of the recorder.
        let mut sim = Simulator::new(&s);
        let steps = (s.sim.t_end / s.sim.dt).round() as u64;
        for _ in 0..steps {
            let before: Vec<DVec3> = sim.bodies().iter().map(|b| b.velocity).collect();
            sim.advance();
            for (i, b) in sim.bodies().iter().enumerate() {
                let Some(l) = s.vehicles[i].limits else {
                    continue;
                };
                let what = format!("{} vehicle {i} step at t = {}", s.name, sim.time());
                check_velocity(&l, b.velocity, &what);
                check_acceleration(&l, before[i], sim.flown()[i].acceleration, &what);
                flags_seen |= sim.flown()[i].flags.0;
            }
        }
    }
    // The scenarios did push on every limit.
    for bit in [
        LimitFlags::ACCELERATION,
        LimitFlags::TURN_RATE,
        LimitFlags::MIN_SPEED,
        LimitFlags::CLIMB,
        LimitFlags::DESCENT,
    ] {
        assert!(
            flags_seen & bit != 0,
            "limit {bit} never acted ({flags_seen:#b})"
        );
    }
}

#[test]
fn saturation_is_reported_per_vehicle_and_as_a_metric() {
    let mut s = paper::case(3).unwrap();
    s.vehicles[0].limits = Some(Preset::Multirotor.limits());
    let run = simulate(&s).unwrap();
    let a = &run.vehicles[0];
    assert!(a.saturated_time_s > 0.1, "{}", a.saturated_time_s);
    assert_eq!(run.vehicles[1].saturated_time_s, 0.0);
    let saturated: Vec<_> = run.vehicle_series[0]
        .iter()
        .filter(|x| x.saturation < 1.0)
        .collect();
    assert!(!saturated.is_empty());
    for x in saturated {
        assert!(x.limits.has(LimitFlags::ACCELERATION) || x.limits.has(LimitFlags::TURN_RATE));
        // Scaled, not clipped: same direction as the command.
        let c = x.commanded_acceleration;
        assert!(x.acceleration.cross(c).length() <= 1e-9 * c.length() * x.acceleration.length());
        assert!(x.acceleration.dot(c) > 0.0);
    }
    assert!(!run.pairs[0].hit);
}

fn with_ideal_sensors(mut s: Scenario) -> Scenario {
    for v in &mut s.vehicles {
        v.sensor = Some(SensorSpec::default());
    }
    s
}

fn assert_runs_equal(a: &Run, b: &Run, what: &str) {
    assert_eq!(a.pairs, b.pairs, "{what}");
    assert_eq!(a.vehicles, b.vehicles, "{what}");
    for (x, y) in a.vehicle_series.iter().zip(&b.vehicle_series) {
        assert_eq!(x.len(), y.len());
        for (p, q) in x.iter().zip(y) {
            assert_eq!(p.position, q.position, "{what} t = {}", p.t);
            assert_eq!(p.velocity, q.velocity, "{what} t = {}", p.t);
            assert_eq!(p.acceleration, q.acceleration, "{what} t = {}", p.t);
        }
    }
}

#[test]
fn ideal_sensing_equals_the_ideal_simulator_exactly() {
    for n in [1, 4, 7, 8] {
        let s = paper::case(n).unwrap();
        let truth = simulate(&s).unwrap();
        let sensed = simulate(&with_ideal_sensors(s.clone())).unwrap();
        assert_runs_equal(&truth, &sensed, &format!("case {n}, law at every stage"));
        // Limits that never bind and a sampled controller without latency
        // change nothing either.
        let mut limited = s.clone();
        for v in &mut limited.vehicles {
            v.limits = Some(VehicleLimits::UNLIMITED);
        }
        assert_runs_equal(
            &truth,
            &simulate(&limited).unwrap(),
            &format!("case {n}, unlimited"),
        );
        let mut sampled = s.clone();
        sampled.sim.controller = evade_sim::ControllerTiming::Sampled { period_s: 0.01 };
        let mut own = s.clone();
        for v in &mut own.vehicles {
            v.control = Some(ControlLoop {
                period_s: 0.01,
                latency_s: 0.0,
            });
            v.limits = Some(Preset::Multirotor.limits());
        }
        let mut own_sensed = with_ideal_sensors(own.clone());
        own_sensed.sim.seed = 99;
        assert_runs_equal(
            &simulate(&own).unwrap(),
            &simulate(&own_sensed).unwrap(),
            &format!("case {n}, sampled and limited"),
        );
        // Per-vehicle period without latency = the scenario-wide period.
        let mut per_vehicle = s.clone();
        for v in &mut per_vehicle.vehicles {
            v.control = Some(ControlLoop {
                period_s: 0.01,
                latency_s: 0.0,
            });
        }
        assert_runs_equal(
            &simulate(&sampled).unwrap(),
            &simulate(&per_vehicle).unwrap(),
            &format!("case {n}, per-vehicle period"),
        );
    }
}

#[test]
fn actuation_latency_delays_the_command_by_its_latency() {
    let mut s = paper::case(1).unwrap();
    s.sim.t_end = 8.0;
    let first_active = |latency: f64| {
        let mut s = s.clone();
        s.vehicles[0].control = Some(ControlLoop {
            period_s: 0.02,
            latency_s: latency,
        });
        let run = simulate(&s).unwrap();
        run.pairs[0].activation_time.unwrap()
    };
    let t0 = first_active(0.0);
    let t1 = first_active(0.15);
    assert!((t1 - t0 - 0.15).abs() < 1e-9, "{t0} {t1}");
    // The law was sampled: activation on the 0.02 s grid.
    assert!((t0 / 0.02 - (t0 / 0.02).round()).abs() < 1e-6, "{t0}");
}

#[test]
fn speed_preserving_under_fixed_wing_limits_keeps_speed_and_reports_geometry() {
    // A slow fixed wing crossed by a fast intruder: the wanted turn of the
    // relative velocity lies almost along its own velocity (efficiency
    // ≈ 0.08 < 0.1), which only a speed change could deliver.
    let mut a = VehicleSpec::new(
        "A",
        1.5,
        DVec3::new(0.0, -72.0, 0.0),
        DVec3::new(0.0, 12.0, 0.0),
        3.0,
    );
    a.actuation = Preset::FixedWing.actuation();
    a.limits = Some(Preset::FixedWing.limits());
    let b = VehicleSpec::new(
        "B",
        1.5,
        DVec3::new(-240.0, 0.0, 0.0),
        DVec3::new(40.0, 0.0, 0.0),
        0.0,
    );
    let s = Scenario {
        name: "fast crossing".into(),
        description: String::new(),
        vehicles: vec![a, b],
        law: evade_sim::LawConfig {
            zone: evade_core::EvasionZone::Radius(150.0),
            ..Default::default()
        },
        sim: evade_sim::SimConfig {
            t_end: 10.0,
            ..Default::default()
        },
        ..Scenario::default()
    };
    let run = simulate(&s).unwrap();
    let m = &run.vehicles[0];
    assert!(m.geometry_limited_time_s > 0.0, "{m:?}");
    assert!(run.vehicle_series[0].iter().any(|x| x.geometry_limited));
    for x in &run.vehicle_series[0] {
        // Speed-preserving: the acceleration is perpendicular to the velocity.
        assert!(x.acceleration.dot(x.velocity).abs() <= 1e-9 * x.velocity.length().max(1.0));
        assert!(
            (x.velocity.length() - 12.0).abs() < 0.05,
            "t = {}: {}",
            x.t,
            x.velocity.length()
        );
    }
}

// ------------------------------------------------------------------ tracker

fn tracker_config() -> TrackerConfig {
    tracker_config_q(0.5)
}

fn tracker_config_q(process_noise: f64) -> TrackerConfig {
    TrackerConfig {
        range_std: 1.0,
        bearing_std: 0.5f64.to_radians(),
        elevation_std: 0.5f64.to_radians(),
        process_noise,
        initial_velocity_std: 10.0,
    }
}

/// One seeded run of the tracker on a truth that follows its own model
/// (white-acceleration intruder) while the own vehicle manoeuvres; returns
/// (NEES, squared position error, squared velocity error) after each update.
fn tracker_run(seed: u64, updates: usize, c: TrackerConfig) -> Vec<(f64, f64, f64)> {
    let mut rng = Rng::new(seed);
    let dt = 0.1;
    let q = c.process_noise;
    // Cholesky factor of the per-axis discrete process noise.
    let l11 = (q * dt * dt * dt / 3.0).sqrt();
    let l21 = if q > 0.0 {
        (q * dt * dt / 2.0) / l11
    } else {
        0.0
    };
    let l22 = (q * dt - l21 * l21).max(0.0).sqrt();
    let mut p_b = DVec3::new(40.0, 180.0, 15.0);
    let mut v_b = DVec3::new(
        -3.0 + rng.gaussian(c.initial_velocity_std),
        -10.0 + rng.gaussian(c.initial_velocity_std),
        rng.gaussian(c.initial_velocity_std),
    );
    let own = |t: f64| {
        // A known weave: p = (5 sin t, 8 t, 0), v = (5 cos t, 8, 0).
        (
            DVec3::new(5.0 * libm::sin(t), 8.0 * t, 0.0),
            DVec3::new(5.0 * libm::cos(t), 8.0, 0.0),
        )
    };
    // The prior's velocity is zero relative: shift the truth so its relative
    // velocity is drawn from the prior.
    v_b += own(0.0).1 - DVec3::new(-3.0, -10.0, 0.0);
    let mut tracker = Tracker::new(c);
    let mut out = Vec::new();
    for k in 0..updates {
        let t = k as f64 * dt;
        if k > 0 {
            let mut w = [0.0; 6];
            for axis in 0..3 {
                let (z1, z2) = (rng.normal(), rng.normal());
                w[axis] = l11 * z1;
                w[axis + 3] = l21 * z1 + l22 * z2;
            }
            p_b += v_b * dt + DVec3::new(w[0], w[1], w[2]);
            v_b += DVec3::new(w[3], w[4], w[5]);
        }
        let (p_a, v_a) = own(t);
        let los = p_b - p_a;
        let (r, b, e) = spherical(los);
        let z = Measurement {
            t,
            range: r + rng.gaussian(c.range_std),
            bearing: b + rng.gaussian(c.bearing_std),
            elevation: e + rng.gaussian(c.elevation_std),
            own_position: p_a,
            own_velocity: v_a,
        };
        let status = tracker.update(&z);
        assert!(
            matches!(status, TrackStatus::Initialised | TrackStatus::Updated),
            "{status:?}"
        );
        let est = tracker.estimate(t, p_a, v_a).unwrap();
        let nees = est.nees(los, v_b - v_a).unwrap();
        out.push((
            nees,
            (est.intruder_in_own_m - los).length_squared(),
            (est.intruder_velocity_in_own_mps - (v_b - v_a)).length_squared(),
        ));
    }
    out
}

#[test]
fn tracker_error_shrinks_with_more_measurements() {
    // A truth without process noise (a constant-velocity intruder) and a
    // filter that knows it: the error keeps shrinking, like 1/k for the
    // velocity variance.
    let runs: Vec<_> = (0..40)
        .map(|s| tracker_run(1000 + s, 80, tracker_config_q(0.0)))
        .collect();
    let mean = |k: usize, f: fn(&(f64, f64, f64)) -> f64| {
        runs.iter().map(|r| f(&r[k])).sum::<f64>() / runs.len() as f64
    };
    let (pos3, pos20, pos79) = (mean(2, |x| x.1), mean(19, |x| x.1), mean(79, |x| x.1));
    let (vel3, vel20, vel79) = (mean(2, |x| x.2), mean(19, |x| x.2), mean(79, |x| x.2));
    assert!(
        pos20 < pos3 && pos79 < 0.7 * pos20,
        "{pos3} {pos20} {pos79}"
    );
    assert!(
        vel20 < 0.5 * vel3 && vel79 < 0.5 * vel20,
        "{vel3} {vel20} {vel79}"
    );
}

/// Wilson–Hilferty approximation of the p-quantile of χ² with k degrees of
/// freedom (z the standard normal quantile).
fn chi2_quantile(k: f64, z: f64) -> f64 {
    let a = 2.0 / (9.0 * k);
    k * (1.0 - a + z * a.sqrt()).powi(3)
}

#[test]
fn tracker_nees_is_within_its_chi_square_bounds() {
    let m = 50;
    let runs: Vec<_> = (0..m)
        .map(|s| tracker_run(7 + s as u64, 100, tracker_config()))
        .collect();
    // Average NEES over M runs: M·ANEES ~ χ²(6M); two-sided 95 % interval.
    let dof = 6.0 * m as f64;
    let (lo, hi) = (
        chi2_quantile(dof, -1.96) / m as f64,
        chi2_quantile(dof, 1.96) / m as f64,
    );
    for k in [30, 60, 99] {
        let anees = runs.iter().map(|r| r[k].0).sum::<f64>() / m as f64;
        assert!(
            anees > lo && anees < hi,
            "step {k}: ANEES {anees} outside [{lo}, {hi}]"
        );
    }
}

#[test]
fn non_finite_measurements_are_rejected_with_a_status() {
    let c = tracker_config();
    let mut t = Tracker::new(c);
    let z = Measurement {
        t: 0.0,
        range: 100.0,
        bearing: 0.1,
        elevation: 0.0,
        own_position: DVec3::ZERO,
        own_velocity: DVec3::new(0.0, 10.0, 0.0),
    };
    assert_eq!(
        t.update(&Measurement {
            range: f64::NAN,
            ..z
        }),
        TrackStatus::RejectedNonFinite
    );
    assert!(!t.is_initialised());
    assert_eq!(t.update(&z), TrackStatus::Initialised);
    for bad in [
        Measurement {
            t: 0.1,
            bearing: f64::INFINITY,
            ..z
        },
        Measurement {
            t: 0.1,
            elevation: f64::NAN,
            ..z
        },
        Measurement {
            t: 0.1,
            own_position: DVec3::new(f64::NAN, 0.0, 0.0),
            ..z
        },
    ] {
        assert_eq!(t.update(&bad), TrackStatus::RejectedNonFinite);
        let e = t.estimate(0.2, DVec3::ZERO, z.own_velocity).unwrap();
        assert!(e.intruder_in_own_m.is_finite() && e.intruder_velocity_in_own_mps.is_finite());
    }
    assert_eq!(t.updates, 1);
    assert_eq!(t.update(&Measurement { t: 0.1, ..z }), TrackStatus::Updated);
}

// ------------------------------------------------------------- sensed runs

fn noisy_encounter(seed: u64) -> Scenario {
    let mut a = VehicleSpec::new(
        "A",
        0.5,
        DVec3::new(0.0, -150.0, 0.0),
        DVec3::new(0.0, 10.0, 0.0),
        5.0,
    );
    a.limits = Some(Preset::Multirotor.limits());
    a.control = Some(ControlLoop {
        period_s: 0.02,
        latency_s: 0.05,
    });
    a.sensor = Some(SensorSpec {
        range_m: 100.0,
        fov_half_angle_deg: 60.0,
        range_std: 0.5,
        bearing_std_deg: 0.5,
        elevation_std_deg: 0.5,
        dropout: 0.1,
        latency_s: 0.04,
        period_s: 0.05,
        ..SensorSpec::default()
    });
    let b = VehicleSpec::new(
        "B",
        0.5,
        DVec3::new(1.0, 150.0, 0.0),
        DVec3::new(0.0, -10.0, 0.0),
        0.0,
    );
    Scenario {
        name: "noisy head-on".into(),
        description: String::new(),
        vehicles: vec![a, b],
        law: evade_sim::LawConfig {
            clearance: 5.0,
            zone: evade_core::EvasionZone::Radius(100.0),
            ..Default::default()
        },
        sim: evade_sim::SimConfig {
            dt: 0.002,
            t_end: 20.0,
            seed,
            ..Default::default()
        },
        ..Scenario::default()
    }
}

#[test]
fn noisy_sensing_is_seeded_reproducible_and_still_avoids() {
    let a = simulate(&noisy_encounter(1)).unwrap();
    let b = simulate(&noisy_encounter(1)).unwrap();
    let c = simulate(&noisy_encounter(2)).unwrap();
    assert_runs_equal(&a, &b, "same seed");
    assert_ne!(a.vehicles[0], c.vehicles[0]);
    for run in [&a, &c] {
        assert!(!run.pairs[0].hit, "{:?}", run.pairs[0]);
        let series = run.pair(0, 1).unwrap();
        // The tracker sees B and its estimate is close to the truth.
        let tracked: Vec<_> = series
            .iter()
            .filter(|s| s.track.is_some_and(|t| t.relative_position.is_some()))
            .collect();
        assert!(!tracked.is_empty());
        for s in &tracked {
            let t = s.track.unwrap();
            let err = (t.relative_position.unwrap() - s.relative_position).length();
            assert!(err < 10.0, "t = {}: error {err}", s.t);
        }
        for x in &run.vehicle_series[0] {
            assert!(x.acceleration.is_finite() && x.rate.is_finite());
        }
    }
}

#[test]
fn the_law_only_acts_once_the_sensor_sees_the_intruder() {
    let mut s = paper::case(7).unwrap();
    // A sees only 35 units ahead (inside its 50-unit evasion zone).
    s.vehicles[0].sensor = Some(SensorSpec {
        range_m: 35.0,
        ..SensorSpec::default()
    });
    let run = simulate(&s).unwrap();
    let t = run.pairs[0].activation_time.unwrap();
    // d(t) = √(25 + (100 − 12t)²) = 35 at t = (100 − √1200)/12.
    let expected = (100.0 - 1200f64.sqrt()) / 12.0;
    assert!(t >= expected && t < expected + 0.002, "{t} vs {expected}");
}

// ------------------------------------------------------------- saturation

proptest! {
    /// Inside the envelope: the output is the command times one factor in
    /// (0, 1], so its sign and its plane (the evasion plane ⊥ n) are kept.
    #[test]
    fn saturation_keeps_sign_and_plane_of_the_evasive_command(
        acc in 0.2f64..20.0, turn in 0.05f64..3.0,
        vmin in 0.0f64..10.0, span in 1.0f64..30.0,
        climb in 0.5f64..8.0, descent in 0.5f64..8.0,
        frac in 0.05f64..0.95, heading in 0.0f64..std::f64::consts::TAU, pitch in -0.3f64..0.3,
        dist in 20.0f64..150.0, az in 0.0f64..std::f64::consts::TAU, el in -0.5f64..0.5,
        closing in 1.0f64..40.0, ox in -1.0f64..1.0, oy in -1.0f64..1.0, oz in -1.0f64..1.0,
        gain in 0.5f64..50.0,
    ) {
        let l = VehicleLimits {
            max_acceleration: acc,
            max_turn_rate: turn,
            min_speed: vmin,
            max_speed: vmin + span,
            max_climb_rate: climb,
            max_descent_rate: descent,
        };
        let speed = vmin + frac * span;
        let mut v = DVec3::new(
            libm::sin(heading) * libm::cos(pitch),
            libm::cos(heading) * libm::cos(pitch),
            libm::sin(pitch),
        ) * speed;
        v.z = v.z.clamp(-0.9 * descent, 0.9 * climb);
        prop_assume!(l.envelope_violation(v).is_none() && v.length() > vmin * (1.0 + 1e-6) && v.length() < l.max_speed * (1.0 - 1e-6));
        let own = Body::new(DVec3::ZERO, v, 1.0);
        // The intruder at distance `dist`, the relative velocity pointing at
        // it up to an offset within the collision cone (R = 7).
        let los = DVec3::new(libm::sin(az) * libm::cos(el), libm::cos(az) * libm::cos(el), libm::sin(el));
        let offset = DVec3::new(ox, oy, oz) * (0.5 * 7.0 / dist);
        let v_rel = (los + offset) * closing;
        let intruder = Body::new(los * dist, v - v_rel, 1.0);
        let mut o = LawOptions::with_gain(gain, 5.0);
        o.zone = evade_core::EvasionZone::Radius(1e6);
        let c = command(&own, &intruder, &o);
        prop_assume!(c.is_active());
        let a = c.acceleration;
        let s = saturate(&l, v, a);
        let out = s.acceleration;
        prop_assert!(out.is_finite());
        prop_assert!(s.scale > 0.0 && s.scale <= 1.0);
        prop_assert!(!s.flags.envelope());
        // Same direction, same sign.
        prop_assert!(out.cross(a).length() <= 1e-12 * a.length() * out.length() + 1e-300);
        prop_assert!(out.dot(a) > 0.0);
        // Same plane: no component along the evasion-plane axis n.
        prop_assert!(out.dot(c.axis).abs() <= 1e-9 * out.length());
        // Same delivered turn sense, only slower.
        let turn_dir = c.axis.cross(own.velocity - intruder.velocity);
        prop_assert!(out.dot(turn_dir) >= 0.0);
        check_acceleration(&l, v, out, "proptest");
    }

    /// On an envelope boundary: only the violating component goes; the
    /// result never points against the command.
    #[test]
    fn saturation_on_a_boundary_never_reverses_the_command(
        ax in -20.0f64..20.0, ay in -20.0f64..20.0, az in -20.0f64..20.0,
        which in 0usize..4, heading in 0.0f64..std::f64::consts::TAU,
    ) {
        let l = Preset::FixedWing.limits();
        let h = DVec3::new(libm::sin(heading), libm::cos(heading), 0.0);
        let v = match which {
            0 => h * 12.0,
            1 => h * 30.0,
            2 => h * 20.0 + DVec3::Z * 4.0,
            _ => h * 20.0 - DVec3::Z * 4.0,
        };
        let a = DVec3::new(ax, ay, az);
        let s = saturate(&l, v, a);
        let out = s.acceleration;
        prop_assert!(out.dot(a) >= -1e-12 * a.length_squared());
        prop_assert!(out.length() <= a.length() * (1.0 + 1e-12));
        let u = v.normalize();
        match which {
            0 => prop_assert!(out.dot(u) >= -1e-9),
            1 => prop_assert!(out.dot(u) <= 1e-9),
            2 => prop_assert!(out.z <= 1e-9),
            _ => prop_assert!(out.z >= -1e-9),
        }
        check_acceleration(&l, v, out, "boundary proptest");
    }
}

// ------------------------------------------------------------- scenario file

const FILE: &str = r#"
name = "realism"
[simulation]
dt = 0.002
t_end = 20
seed = 42
[law]
clearance = 5
zone_radius = 100
[[vehicle]]
name = "A"
radius = 0.5
position = [0, -150, 0]
velocity = [0, 10, 0]
gain = 5
control_period = 0.02
latency = 0.05
[vehicle.limits]
preset = "multirotor"
max_acceleration = 4.0
[vehicle.sensor]
range = 100
fov_half_angle_deg = 60
range_std = 0.5
bearing_std_deg = 0.5
elevation_std_deg = 0.5
dropout = 0.1
latency = 0.04
period = 0.05
[[vehicle]]
name = "B"
radius = 0.5
position = [1, 150, 0]
velocity = [0, -10, 0]
"#;

#[test]
fn scenario_files_carry_every_realism_option() {
    let s = Scenario::from_toml(FILE).unwrap();
    let a = &s.vehicles[0];
    let l = a.limits.unwrap();
    assert_eq!(l.max_acceleration, 4.0);
    assert_eq!(l.max_turn_rate, Preset::Multirotor.limits().max_turn_rate);
    assert_eq!(
        a.control,
        Some(ControlLoop {
            period_s: 0.02,
            latency_s: 0.05
        })
    );
    assert_eq!(a.sensor.unwrap().dropout, 0.1);
    assert_eq!(s.sim.seed, 42);
    assert!(s.vehicles[1].limits.is_none() && s.vehicles[1].sensor.is_none());
    assert_eq!(Scenario::from_toml(&s.to_toml()).unwrap(), s);
    // The file is the noisy encounter above, up to the limit override.
    let mut expected = noisy_encounter(42);
    expected.name = "realism".into();
    expected.vehicles[0]
        .limits
        .as_mut()
        .unwrap()
        .max_acceleration = 4.0;
    assert_eq!(s, expected);
}

#[test]
fn scenario_file_errors_name_field_and_line() {
    let e = Scenario::from_toml(&FILE.replace("max_acceleration = 4.0", "max_accel = 4.0"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("max_accel") && e.contains("line 20"), "{e}");
    let e = Scenario::from_toml(&FILE.replace("dropout = 0.1", "dropout = 1.5")).unwrap_err();
    match e {
        ScenarioError::Invalid { field, line, .. } => {
            assert_eq!(field, "vehicle[0].sensor.dropout");
            assert_eq!(line, Some(27));
        }
        e => panic!("{e}"),
    }
    let e = Scenario::from_toml(&FILE.replace("preset = \"multirotor\"", "preset = \"blimp\""))
        .unwrap_err()
        .to_string();
    assert!(e.contains("blimp"), "{e}");
    // A fixed wing cannot start below its minimum speed.
    let e =
        Scenario::from_toml(&FILE.replace("preset = \"multirotor\"", "preset = \"fixed-wing\""))
            .unwrap_err()
            .to_string();
    assert!(
        e.contains("vehicle[0].velocity") && e.contains("min_speed"),
        "{e}"
    );
    let e = Scenario::from_toml(&FILE.replace("control_period = 0.02\n", ""))
        .unwrap_err()
        .to_string();
    assert!(e.contains("vehicle[0].latency"), "{e}");
}

// ------------------------------------------------------------------ envelope

#[test]
fn envelope_finds_the_smallest_avoiding_range() {
    let c = EnvelopeConfig::for_preset(Preset::Multirotor);
    let r20 = min_detection_range(&c, Geometry::HeadOn, 20.0).unwrap();
    let r60 = min_detection_range(&c, Geometry::HeadOn, 60.0).unwrap();
    assert!(r20 > 5.0 && r20 < 40.0, "{r20}");
    assert!(r60 > r20, "{r20} {r60}");
    assert_eq!(avoids(&c, Geometry::HeadOn, 20.0, r20), Some(true));
    assert_eq!(
        avoids(&c, Geometry::HeadOn, 20.0, r20 - 2.0 * c.tolerance_m),
        Some(false)
    );
    // A fixed wing (minimum speed 12 m/s) cannot take part in a 10 m/s
    // head-on.
    let f = EnvelopeConfig::for_preset(Preset::FixedWing);
    assert_eq!(min_detection_range(&f, Geometry::HeadOn, 10.0), None);
    assert!(min_detection_range(&f, Geometry::HeadOn, 20.0).is_some());
}

/// Track confirmation: with `confirm_velocity_std` the law waits until the
/// track's velocity estimate has settled, so it acts later (never earlier)
/// than on the raw track, and still avoids.
#[test]
fn confirmation_delays_the_law_until_the_track_has_settled() {
    let raw = simulate(&noisy_encounter(3)).unwrap();
    let mut s = noisy_encounter(3);
    if let Some(sensor) = s.vehicles[0].sensor.as_mut() {
        sensor.confirm_velocity_std = 1.0;
    }
    let gated = simulate(&s).unwrap();
    let t_raw = raw.pairs[0].activation_time.unwrap();
    let t_gated = gated.pairs[0].activation_time.unwrap();
    assert!(t_gated > t_raw, "{t_gated} vs {t_raw}");
    assert!(!gated.pairs[0].hit);
    // The gate is a named, validated option.
    if let Some(sensor) = s.vehicles[0].sensor.as_mut() {
        sensor.confirm_velocity_std = 0.0;
    }
    assert!(simulate(&s).is_err());
}

#[test]
fn track_velocity_uncertainty_shrinks_with_measurements() {
    use evade_sim::tracker::{Measurement, Tracker, TrackerConfig};
    let mut t = Tracker::new(TrackerConfig {
        range_std: 0.5,
        bearing_std: 0.01,
        elevation_std: 0.01,
        process_noise: 1.0,
        initial_velocity_std: 30.0,
    });
    assert_eq!(t.velocity_std(), None);
    let mut last = f64::INFINITY;
    for k in 0..20 {
        let time = k as f64 * 0.05;
        t.update(&Measurement {
            t: time,
            range: 100.0 - 10.0 * time,
            bearing: 0.0,
            elevation: 0.0,
            own_position: DVec3::ZERO,
            own_velocity: DVec3::ZERO,
        });
        let s = t.velocity_std().unwrap();
        assert!(s <= last + 1e-12, "step {k}: {s} > {last}");
        last = s;
    }
    assert!(last < 5.0, "{last}");
}
