//! The detection-range envelope: for a vehicle with given limits, the
//! smallest detection range at which the law still avoids a non-cooperative
//! intruder, as a function of closing speed, found by simulation and
//! bisection.
//!
//! The encounter: the own vehicle A (with the limits, the preset's actuation,
//! a sampled controller with latency and an ideal sensor of range D) and a
//! non-cooperative intruder B (no limits, does not evade), on an exact
//! collision course, starting far enough apart that B is outside D for at
//! least one second. The law's evasion zone is set to D, so the law acts as
//! soon as the sensor sees B.
//!
//! - *Head-on* ([`Geometry::HeadOn`]): B comes straight at A. A flies
//!   `clamp(V/2, min_speed, max_speed)`, B the rest of the closing speed V.
//! - *Crossing* ([`Geometry::Crossing90`]): B crosses A's path at 90°. A flies
//!   `clamp(V/√2, min, max)`, B `√(V² − v_A²)`; V is the relative speed.
//!
//! A closing speed A cannot take part in (its minimum speed above V) gives no
//! row value (`None`). Success is judged by [`Criterion`]: by default *no hit*
//! (the separation never below r_A + r_B, while the law protects
//! R = r_A + r_B + clearance). The bisection assumes that a larger detection
//! range never hurts; it stops within `tolerance_m`.

use crate::scenario::{LawConfig, Scenario, SimConfig, VehicleSpec};
use crate::sensor::SensorSpec;
use crate::vehicle::{ControlLoop, Preset, VehicleLimits};
use crate::world::simulate;
use evade_core::{Actuation, DVec3, EvasionZone};
use serde::Serialize;

/// The encounter geometry.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Geometry {
    /// The intruder flies straight at the own vehicle.
    HeadOn,
    /// The intruder crosses the own vehicle's path at 90°.
    Crossing90,
}

impl Geometry {
    /// Both geometries.
    pub const ALL: [Geometry; 2] = [Geometry::HeadOn, Geometry::Crossing90];

    /// Name in outputs: `head-on`, `crossing-90`.
    pub fn name(self) -> &'static str {
        match self {
            Self::HeadOn => "head-on",
            Self::Crossing90 => "crossing-90",
        }
    }
}

/// What counts as avoiding.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Criterion {
    /// The separation never goes below r_A + r_B (default).
    #[default]
    NoHit,
    /// The separation never goes below R = r_A + r_B + clearance.
    NoClearanceViolation,
}

/// Settings of the envelope search.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnvelopeConfig {
    /// The own vehicle's limits.
    pub limits: VehicleLimits,
    /// The own vehicle's actuation.
    pub actuation: Actuation,
    /// The own vehicle's radius, m.
    pub radius: f64,
    /// The intruder's radius, m.
    pub intruder_radius: f64,
    /// Clearance of the law, m.
    pub clearance: f64,
    /// The own vehicle's gain k_CA.
    pub gain: f64,
    /// The own vehicle's control loop (`None`: the law at every RK4 stage).
    pub control: Option<ControlLoop>,
    /// The sensor; its `range_m` is what the search varies.
    pub sensor: SensorSpec,
    /// Integration step, s.
    pub dt: f64,
    /// What counts as avoiding.
    pub criterion: Criterion,
    /// Bisection stops when the bracket is narrower than this, m.
    pub tolerance_m: f64,
    /// Largest detection range tried, m; beyond it the row has no value.
    pub max_range_m: f64,
    /// Seed of the sensor noise (irrelevant for an ideal sensor).
    pub seed: u64,
    /// The law's profile; default robust.
    pub profile: crate::scenario::Profile,
}

impl EnvelopeConfig {
    /// The defaults for `preset`: its limits, actuation and radius, an
    /// intruder of the same radius, clearance 5 m, gain 10, a 50 Hz controller
    /// with 50 ms of latency, an ideal all-round sensor, dt = 2 ms, no-hit
    /// criterion, tolerance 0.5 m, ranges up to 5 km, the robust profile.
    pub fn for_preset(preset: Preset) -> Self {
        Self {
            limits: preset.limits(),
            actuation: preset.actuation(),
            radius: preset.radius(),
            intruder_radius: preset.radius(),
            clearance: 5.0,
            gain: 10.0,
            control: Some(ControlLoop {
                period_s: 0.02,
                latency_s: 0.05,
            }),
            sensor: SensorSpec::default(),
            dt: 0.002,
            criterion: Criterion::NoHit,
            tolerance_m: 0.5,
            max_range_m: 5000.0,
            seed: 0,
            profile: crate::scenario::Profile::Robust,
        }
    }
}

/// One row of the envelope.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EnvelopeRow {
    /// Closing (relative) speed, m/s.
    pub closing_speed_mps: f64,
    /// `head-on` or `crossing-90`.
    pub geometry: &'static str,
    /// Smallest detection range that avoids, m; `None` (JSON null) when the
    /// vehicle cannot fly this closing speed or no range up to
    /// `max_range_m` avoids.
    pub min_detection_range_m: Option<f64>,
}

/// The speeds of the own vehicle and of the intruder for closing speed `v`,
/// or `None` when the own vehicle cannot fly it.
pub fn speeds(limits: &VehicleLimits, geometry: Geometry, v: f64) -> Option<(f64, f64)> {
    if !(v > 0.0 && v.is_finite()) {
        return None;
    }
    let share = match geometry {
        Geometry::HeadOn => v / 2.0,
        Geometry::Crossing90 => v / core::f64::consts::SQRT_2,
    };
    let own = share.clamp(limits.min_speed, limits.max_speed.max(limits.min_speed));
    if own > v || (own == v && geometry == Geometry::Crossing90) || own <= 0.0 {
        return None;
    }
    let intruder = match geometry {
        Geometry::HeadOn => v - own,
        Geometry::Crossing90 => (v * v - own * own).sqrt(),
    };
    Some((own, intruder))
}

/// The encounter at closing speed `v` with detection range `range` (see the
/// module documentation), or `None` when the own vehicle cannot fly `v`.
pub fn encounter(
    config: &EnvelopeConfig,
    geometry: Geometry,
    v: f64,
    range: f64,
) -> Option<Scenario> {
    let (va, vb) = speeds(&config.limits, geometry, v)?;
    // Both reach the origin at t_c; they start range + 1 s·V + 20 m apart.
    let d0 = range + v + 20.0;
    let t_c = d0 / v;
    let mut a = VehicleSpec::new(
        "own",
        config.radius,
        DVec3::new(0.0, -va * t_c, 0.0),
        DVec3::new(0.0, va, 0.0),
        config.gain,
    );
    a.actuation = config.actuation;
    a.limits = Some(config.limits);
    a.control = config.control;
    a.sensor = Some(SensorSpec {
        range_m: range,
        ..config.sensor
    });
    let (pb, vel_b) = match geometry {
        Geometry::HeadOn => (DVec3::new(0.0, vb * t_c, 0.0), DVec3::new(0.0, -vb, 0.0)),
        Geometry::Crossing90 => (DVec3::new(-vb * t_c, 0.0, 0.0), DVec3::new(vb, 0.0, 0.0)),
    };
    let b = VehicleSpec::new("intruder", config.intruder_radius, pb, vel_b, 0.0);
    let dt = config.dt;
    Some(Scenario {
        name: format!("envelope {} at {v} m/s, range {range} m", geometry.name()),
        description: "detection-range envelope encounter".into(),
        vehicles: vec![a, b],
        law: LawConfig {
            clearance: config.clearance,
            zone: EvasionZone::Radius(range),
            profile: config.profile,
            ..LawConfig::default()
        },
        sim: SimConfig {
            dt,
            t_end: ((t_c + 5.0) / dt).ceil() * dt,
            sample_period: (0.1 / dt).round().max(1.0) * dt,
            seed: config.seed,
            ..SimConfig::default()
        },
        ..Scenario::default()
    })
}

/// Whether the law avoids at detection range `range`; `None` when the own
/// vehicle cannot fly `v` (or the scenario is invalid).
pub fn avoids(config: &EnvelopeConfig, geometry: Geometry, v: f64, range: f64) -> Option<bool> {
    let s = encounter(config, geometry, v, range)?;
    let run = simulate(&s).ok()?;
    let p = &run.pairs[0];
    Some(match config.criterion {
        Criterion::NoHit => !p.hit,
        Criterion::NoClearanceViolation => !p.hit && !p.clearance_violation,
    })
}

/// The smallest detection range that avoids at closing speed `v`, within
/// `tolerance_m` (the upper end of the final bracket, so it does avoid).
pub fn min_detection_range(config: &EnvelopeConfig, geometry: Geometry, v: f64) -> Option<f64> {
    let mut lo = 0.0;
    let mut hi = 25.0f64.min(config.max_range_m);
    loop {
        if avoids(config, geometry, v, hi)? {
            break;
        }
        if hi >= config.max_range_m {
            return None;
        }
        lo = hi;
        hi = (hi * 2.0).min(config.max_range_m);
    }
    while hi - lo > config.tolerance_m {
        let mid = 0.5 * (lo + hi);
        if avoids(config, geometry, v, mid)? {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Some(hi)
}

/// The envelope over `closing_speeds` for both geometries, head-on rows
/// first.
pub fn envelope(config: &EnvelopeConfig, closing_speeds: &[f64]) -> Vec<EnvelopeRow> {
    let mut rows = Vec::new();
    for g in Geometry::ALL {
        for &v in closing_speeds {
            rows.push(EnvelopeRow {
                closing_speed_mps: v,
                geometry: g.name(),
                min_detection_range_m: min_detection_range(config, g, v),
            });
        }
    }
    rows
}
