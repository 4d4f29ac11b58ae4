//! One encounter flown with one method, on the simulator's engine
//! ([`evade_sim::Engine`]): the ownship (vehicle 0) flies the method, the
//! intruder (vehicle 1) its encounter (its manoeuvre, or its recording; in
//! `cts-coop` it runs the law too), both under the same limits, each method
//! on what its vehicle senses. The engine follows the separation along every
//! step and coasts straight lines analytically when nothing can change.

use crate::config::{Campaign, Method};
use crate::encounter::Encounter;
use crate::recorded::RecordedEncounter;
use evade_core::RobustLaw;
use evade_core::{Actuation, DVec3, EvasionZone, Law, LawOptions};
use evade_sim::guidance::{Guidance, RecordedTrack, Route, WhenIdle};
use evade_sim::methods::{
    Cbf, LawController, Orca, PotentialField, RobustController, VelocityObstacle,
};
use evade_sim::rng::{encounter_seed, mix64};
use evade_sim::{
    Adaptive, Engine, EngineConfig, Integrator, Observer, SensorSpec, Timing, VehicleLimits,
    VehicleSetup,
};
use std::sync::Arc;

/// What one method made of one encounter (ownship metrics for A).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outcome {
    /// Smallest distance between the vehicles, m, over the whole encounter
    /// (between steps the relative position is taken as linear, which is
    /// exact for unaccelerated flight).
    pub min_separation: f64,
    /// Time of the smallest distance, s (from the encounter's start).
    pub t_min_separation: f64,
    /// d < r_A + r_B at some time.
    pub hit: bool,
    /// d < R − tolerance at some time.
    pub violation: bool,
    /// The method manoeuvred at some time (asked for an acceleration or a
    /// velocity other than the preferred one).
    pub alert: bool,
    /// Angle between the ownship's final and initial velocity, deg.
    pub deflection_deg: f64,
    /// Largest angle between the ownship's velocity and its initial one
    /// during the encounter, deg.
    pub max_deflection_deg: f64,
    /// Ownship specific kinetic-energy change ½(|v_end|² − |v_start|²), m²/s².
    pub ke_change: f64,
}

/// The seed of the sensor noise of `vehicle` (0 the ownship, 1 the
/// intruder) in encounter `index` of a campaign seeded `campaign_seed`. The
/// noise of the measurement taken at step k is drawn from
/// `evade_sim::rng::Rng::stream(sensor_seed, k)`, so it depends on the
/// encounter and the instant only: every method meets the same noise draws
/// (common random numbers), whatever the thread.
pub fn sensor_seed(campaign_seed: u64, index: u64, vehicle: u64) -> u64 {
    mix64(encounter_seed(campaign_seed, index) ^ 0x5E45_0000_0000_0000 ^ vehicle)
}

/// The encounter being flown: generated, or recorded.
#[derive(Clone, Copy)]
enum Scene<'a> {
    Generated(&'a Encounter),
    Recorded(&'a RecordedEncounter),
}

/// The campaign's settings prepared for flying encounters.
#[derive(Clone, Debug)]
pub struct Flyer {
    campaign: Campaign,
    limits: VehicleLimits,
    radius: f64,
    law: LawOptions,
    clearance: f64,
    spec: SensorSpec,
    recorded: bool,
}

impl Flyer {
    /// Prepares `campaign` (assumed valid) for its generated encounters.
    pub fn new(campaign: &Campaign) -> Self {
        Self::with(
            campaign,
            campaign.protected_radius(),
            campaign.vehicle.radius(),
            campaign.encounter.clearance,
            campaign.vehicle.limits(),
            campaign.vehicle.preset().actuation(),
            false,
        )
    }

    /// Prepares `campaign` (assumed valid) for its recorded encounters:
    /// protected and hit radii and limits of `[recorded]`, speed-preserving
    /// actuation of the law.
    pub fn recorded(campaign: &Campaign) -> Self {
        let r = &campaign.recorded;
        let limits = VehicleLimits {
            max_acceleration: r.max_acceleration,
            ..VehicleLimits::UNLIMITED
        };
        Self::with(
            campaign,
            r.protected_radius,
            r.hit_radius / 2.0,
            r.protected_radius - r.hit_radius,
            limits,
            evade_sim::Preset::FixedWing.actuation(),
            true,
        )
    }

    fn with(
        campaign: &Campaign,
        protected_radius: f64,
        radius: f64,
        clearance: f64,
        limits: VehicleLimits,
        actuation: Actuation,
        recorded: bool,
    ) -> Self {
        let range = campaign.sensor.range;
        let zone = if campaign.cts.zone_radius > 0.0 {
            campaign.cts.zone_radius
        } else {
            EvasionZone::default().radius(protected_radius)
        }
        .min(range);
        let law = LawOptions {
            gain: campaign.cts.gain,
            clearance,
            zone: EvasionZone::Radius(zone),
            actuation,
            ..LawOptions::default()
        };
        let spec = campaign.sensor.spec().unwrap_or(SensorSpec {
            // Ideal sensing: the truth within range and field of view.
            range_m: range,
            fov_half_angle_deg: campaign.sensor.fov_half_angle_deg,
            range_std: 0.0,
            bearing_std_deg: 0.0,
            elevation_std_deg: 0.0,
            dropout: 0.0,
            latency_s: 0.0,
            period_s: campaign.simulation.dt,
            ..SensorSpec::default()
        });
        Self {
            campaign: campaign.clone(),
            limits,
            radius,
            law,
            clearance,
            spec,
            recorded,
        }
    }

    /// The law's options used by `cts` and `cts-coop`.
    pub fn law_options(&self) -> &LawOptions {
        &self.law
    }

    /// The controller of `method` for a vehicle of this campaign.
    fn controller(&self, method: Method) -> evade_sim::Method {
        let c = &self.campaign;
        let law = || match Law::new(self.law) {
            Ok(l) => evade_sim::Method::Law(LawController::new(l)),
            // Campaign validation refuses such options; fly nothing.
            Err(_) => evade_sim::Method::None,
        };
        let robust = || {
            // The delay between a measurement and the command acting on it:
            // the sensor's latency plus its period (the age of the newest
            // measurement), plus the control period when the law's command
            // is held between evaluations (at every stage: none).
            let delay = self.spec.latency_s + self.spec.period_s + c.simulation.control_period;
            match RobustLaw::new(c.cts.robust(self.law, delay)) {
                Ok(l) => evade_sim::Method::Robust(RobustController {
                    coast_while_waiting: c.simulation.coast_while_waiting,
                    ..RobustController::new(l)
                }),
                Err(_) => evade_sim::Method::None,
            }
        };
        match method {
            Method::None => evade_sim::Method::None,
            Method::Cts | Method::CtsCoop => robust(),
            Method::CtsPaper => law(),
            Method::Cbf => evade_sim::Method::Cbf(Cbf {
                gamma: c.cbf.gamma,
                clearance: self.clearance,
                radius_margin: c.cbf.radius_margin,
                unlimited_acceleration: c.cbf.unlimited_acceleration,
            }),
            Method::Orca => evade_sim::Method::Orca(Orca {
                time_horizon: c.orca.time_horizon,
                neighbour_distance: f64::INFINITY,
                max_neighbours: usize::MAX,
                clearance: self.clearance,
                radius_margin: c.orca.radius_margin,
                reciprocal: false,
                time_step: Some(c.simulation.tracking_time),
                deadband: 1e-3,
            }),
            Method::Vo => evade_sim::Method::VelocityObstacle(VelocityObstacle {
                time_horizon: c.vo.time_horizon,
                clearance: self.clearance,
                radius_margin: c.vo.radius_margin,
            }),
            Method::PotentialField => evade_sim::Method::PotentialField(PotentialField {
                influence_radius: c.potential_field.influence_radius,
                repulsion_gain: c.potential_field.repulsion_gain,
                clearance: self.clearance,
            }),
        }
    }

    /// Flies generated encounter `enc` with `method` to its end.
    pub fn fly(&self, enc: &Encounter, method: Method) -> Outcome {
        self.fly_scene(Scene::Generated(enc), method, &mut ())
    }

    /// Flies generated encounter `enc` with `method` as [`Flyer::fly`] does,
    /// showing every integrated step to `observer` (to trace one encounter
    /// of a campaign: its state, the decisions and the margins).
    pub fn fly_observed<O: Observer<evade_sim::Method>>(
        &self,
        enc: &Encounter,
        method: Method,
        observer: &mut O,
    ) -> Outcome {
        self.fly_scene(Scene::Generated(enc), method, observer)
    }

    /// Flies recorded encounter `rec` with `method` to its end (use a flyer
    /// made by [`Flyer::recorded`]). The intruder flies its recorded track
    /// (in `cts-coop` it leaves it while it evades and tracks the recorded
    /// velocity again when idle); the ownship stays on its recording until
    /// its method first acts, then flies the method, tracking its recorded
    /// velocity (with the recorded acceleration fed forward) whenever the
    /// method is idle; under `none` it replays its recording exactly.
    pub fn fly_recorded(&self, rec: &RecordedEncounter, method: Method) -> Outcome {
        self.fly_scene(Scene::Recorded(rec), method, &mut ())
    }

    fn fly_scene<O: Observer<evade_sim::Method>>(
        &self,
        scene: Scene,
        method: Method,
        observer: &mut O,
    ) -> Outcome {
        let c = &self.campaign;
        let dt = c.simulation.dt;
        let (index, t0, duration) = match scene {
            Scene::Generated(e) => (e.index, 0.0, e.duration),
            Scene::Recorded(r) => (r.index, r.start, r.end - r.start),
        };
        let sensed = (method != Method::None).then_some(self.spec);
        let base =
            |name: &str, p: DVec3, v: DVec3, controller, guidance, vehicle: u64| VehicleSetup {
                name: name.to_string(),
                radius: self.radius,
                position: p,
                velocity: v,
                controller,
                guidance,
                limits: Some(self.limits),
                timing: if c.simulation.control_period > 0.0 {
                    Timing::Sampled {
                        period_s: c.simulation.control_period,
                        latency_s: 0.0,
                    }
                } else {
                    Timing::EveryStage
                },
                sensor: None,
                tracking_time: c.simulation.tracking_time,
                noise_seed: sensor_seed(c.seed, index, vehicle),
                // The outcome reads the own vehicle's deflection alone.
                record_heading: vehicle == 0,
            };
        let own_controller = self.controller(method);
        let intruder_controller = if method == Method::CtsCoop {
            self.controller(Method::CtsCoop)
        } else {
            evade_sim::Method::None
        };
        let (mut own, mut intruder) = match scene {
            Scene::Generated(e) => (
                base(
                    "ownship",
                    e.own_position,
                    e.own_velocity,
                    own_controller,
                    Guidance::hold(e.own_velocity),
                    0,
                ),
                base(
                    "intruder",
                    e.intruder_position,
                    e.intruder_velocity,
                    intruder_controller,
                    Guidance {
                        manoeuvre: e.manoeuvre,
                        ..Guidance::hold(e.intruder_velocity)
                    },
                    1,
                ),
            ),
            Scene::Recorded(r) => {
                let (a, b) = (&r.own_track, &r.intruder_track);
                let (pa, va, _) = a.at(r.start);
                let (pb, vb, _) = b.at(r.start);
                let recorded = |track: &Arc<RecordedTrack>| Guidance {
                    route: Route::Recording(track.clone()),
                    when_idle: WhenIdle::Track,
                    manoeuvre: None,
                };
                (
                    base("ownship", pa, va, own_controller, recorded(a), 0),
                    base("intruder", pb, vb, intruder_controller, recorded(b), 1),
                )
            }
        };
        own.sensor = sensed;
        if method == Method::CtsCoop {
            intruder.sensor = sensed;
        }
        let config = EngineConfig {
            dt,
            t0,
            integrator: Integrator::Rk4,
            violation_tolerance: c.simulation.violation_tolerance,
            clearance: self.clearance,
            pair_metrics: true,
            coast: c.simulation.coast && !self.recorded,
            perception_range: f64::INFINITY,
            parallel_from: usize::MAX,
            adaptive: (c.simulation.adaptive && !self.recorded).then(|| {
                // A length in whole steps of dt (at least one).
                let steps = |s: f64| ((s / dt) * (1.0 + 1e-12)).floor().max(1.0) as u64;
                Adaptive {
                    tolerance: c.simulation.adaptive_tolerance,
                    max_steps: steps(c.simulation.adaptive_max_step),
                    max_straight_steps: steps(c.simulation.adaptive_max_straight_step),
                    watch_within_slack: c.simulation.adaptive_watch_within_slack,
                }
            }),
        };
        let mut engine = Engine::new(config, vec![own, intruder]);
        let steps = (duration / dt).ceil() as u64;
        while engine.steps() < steps {
            engine.advance(steps - engine.steps(), observer);
        }
        let pair = engine.pairs()[0];
        let rec = engine.vehicle_record(0);
        let v0 = rec.initial_velocity;
        let v1 = engine.bodies()[0].velocity;
        let deflection = engine.deflection_deg(0);
        Outcome {
            min_separation: pair.min_separation,
            t_min_separation: pair.t_min_separation - t0,
            hit: pair.hit(),
            violation: pair.violation(c.simulation.violation_tolerance),
            alert: rec.alerted || engine.vehicle_record(1).alerted,
            deflection_deg: deflection,
            max_deflection_deg: rec.max_deflection_deg().max(deflection),
            ke_change: 0.5 * (v1.length_squared() - v0.length_squared()),
        }
    }
}
