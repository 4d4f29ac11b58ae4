//! One encounter flown with one method: a lean two-vehicle fixed-step RK4
//! loop, every method evaluated at every stage on what its vehicle senses,
//! the same vehicle limits for all, and the separation followed between
//! steps.

use crate::config::{Campaign, Method};
use crate::encounter::Encounter;
use crate::methods::{hold_to_limits, orca, potential_field, track, velocity_obstacle};
use crate::recorded::RecordedEncounter;
use crate::rng::{encounter_seed, mix64};
use evade_core::math::angle_between;
use evade_core::{command, Actuation, Body, DVec3, EvasionZone, LawOptions};
use evade_daa::replay::track_kinematics;
use evade_sim::rng::Rng;
use evade_sim::sensor::Onboard;
use evade_sim::{SensorSpec, VehicleLimits};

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

#[derive(Clone, Copy)]
struct State {
    pa: DVec3,
    va: DVec3,
    pb: DVec3,
    vb: DVec3,
}

impl State {
    fn plus(&self, k: &State, h: f64) -> State {
        State {
            pa: self.pa + k.pa * h,
            va: self.va + k.va * h,
            pb: self.pb + k.pb * h,
            vb: self.vb + k.vb * h,
        }
    }
}

/// False only where the law is certainly idle: not closing, or closing on a
/// line that misses the protected sphere with room (a necessary condition of
/// a collision threat, SPEC §4, checked with a relative margin of 1e-9 so the
/// law itself decides every borderline case). Constant along a straight
/// line.
fn may_threaten(r: DVec3, v: DVec3, protected_radius: f64) -> bool {
    let rv = r.dot(v);
    if rv >= 0.0 {
        return false;
    }
    let r2 = r.length_squared();
    let rp2 = protected_radius * protected_radius;
    if r2 <= rp2 {
        return true;
    }
    // y² = |r × v|²/|v|² < R²
    r.cross(v).length_squared() < rp2 * (1.0 + 1e-9) * v.length_squared()
}

/// Smallest distance on the segment from `r0` to `r1`, and where (0..1).
fn segment_min(r0: DVec3, r1: DVec3) -> (f64, f64) {
    let dr = r1 - r0;
    let dr2 = dr.length_squared();
    let s = if dr2 > 0.0 {
        (-r0.dot(dr) / dr2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    ((r0 + dr * s).length(), s)
}

/// `a`, or zero when any component is not finite: no estimate, however bad,
/// turns into a NaN command.
fn finite_or_zero(a: DVec3) -> DVec3 {
    if a.is_finite() {
        a
    } else {
        DVec3::ZERO
    }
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

/// The onboard sensing of the evading vehicles during one flight.
struct Sensing {
    /// The ownship's sensor (it tracks vehicle 1).
    own: Onboard,
    /// The intruder's sensor in `cts-coop` (it tracks vehicle 0).
    other: Option<Onboard>,
    seeds: [u64; 2],
    every: u64,
    latency_steps: u64,
    /// Last step at which a detection was made (pending packets until
    /// `latency_steps` later).
    last_detection: Option<u64>,
}

impl Sensing {
    fn sense(&mut self, step: u64, t: f64, bodies: &[Body; 2]) {
        let tick = step % self.every == 0;
        for (k, o) in std::iter::once(&mut self.own)
            .chain(self.other.as_mut())
            .enumerate()
        {
            if tick {
                o.set_rng(Rng::stream(self.seeds[k], step));
            }
            let before = o.detections;
            o.sense(step, t, bodies);
            if o.detections != before {
                self.last_detection = Some(step);
            }
        }
    }

    fn pending(&self, step: u64) -> bool {
        self.last_detection
            .is_some_and(|d| step <= d + self.latency_steps)
    }

    /// The next step after `step` at which the sensor measures or delivers.
    fn next_event(&self, step: u64) -> u64 {
        let e = self.every;
        let tick = (step / e + 1) * e;
        let off = self.latency_steps % e;
        let base = step - step % e + off;
        let delivery = if base > step { base } else { base + e };
        tick.min(delivery)
    }
}

/// The encounter being flown: generated, or recorded.
#[derive(Clone, Copy)]
enum Scene<'a> {
    Generated(&'a Encounter),
    Recorded(&'a RecordedEncounter),
}

impl Scene<'_> {
    fn index(&self) -> u64 {
        match self {
            Scene::Generated(e) => e.index,
            Scene::Recorded(r) => r.index,
        }
    }
}

/// The campaign's settings prepared for flying encounters.
#[derive(Clone, Debug)]
pub struct Flyer {
    campaign: Campaign,
    limits: VehicleLimits,
    radius: f64,
    law: LawOptions,
    protected_radius: f64,
    hit_radius: f64,
    range: f64,
    sensing2: f64,
    spec: Option<SensorSpec>,
    every: u64,
    latency_steps: u64,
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
        )
    }

    fn with(
        campaign: &Campaign,
        protected_radius: f64,
        radius: f64,
        clearance: f64,
        limits: VehicleLimits,
        actuation: Actuation,
    ) -> Self {
        let r = protected_radius;
        let range = campaign.sensor.range;
        let zone = if campaign.cts.zone_radius > 0.0 {
            campaign.cts.zone_radius
        } else {
            EvasionZone::default().radius(r)
        }
        .min(range);
        let law = LawOptions {
            gain: campaign.cts.gain,
            clearance,
            zone: EvasionZone::Radius(zone),
            actuation,
            ..LawOptions::default()
        };
        let spec = campaign.sensor.spec();
        let dt = campaign.simulation.dt;
        let (every, latency_steps) = match &spec {
            Some(s) => (
                ((s.period_s / dt).round() as u64).max(1),
                (s.latency_s / dt).round() as u64,
            ),
            None => (1, 0),
        };
        Self {
            campaign: campaign.clone(),
            limits,
            radius,
            law,
            protected_radius: r,
            hit_radius: 2.0 * radius,
            range,
            sensing2: range * range,
            spec,
            every,
            latency_steps,
        }
    }

    /// The law's options used by `cts` and `cts-coop`.
    pub fn law_options(&self) -> &LawOptions {
        &self.law
    }

    /// What the vehicle `own` perceives of the other, `truth`, at time `t`:
    /// the true state within range (and field of view) with ideal sensing,
    /// else the track of its onboard sensor `onboard` (tracking vehicle
    /// `j`); `None` when it sees nothing (no track, or a track whose estimate
    /// is not finite).
    fn seen(
        &self,
        onboard: Option<&Onboard>,
        j: usize,
        t: f64,
        own: &Body,
        truth: &Body,
    ) -> Option<Body> {
        match onboard {
            None => {
                let los = truth.position - own.position;
                let fov = self.campaign.sensor.fov_half_angle_deg;
                let inside = los.length_squared() < self.sensing2
                    && (fov >= 180.0 || {
                        let v = own.velocity;
                        let axis = if v.length() > 1e-9 {
                            v.normalize()
                        } else {
                            DVec3::Y
                        };
                        los.dot(axis) >= los.length() * fov.to_radians().cos()
                    });
                inside.then_some(*truth)
            }
            Some(o) => o.perceive(j, t, own, truth),
        }
    }

    /// The ownship's preferred velocity and its rate at `t`: the initial
    /// velocity of a generated encounter; the recorded one (and the
    /// recorded acceleration) of a recorded encounter.
    fn plan(&self, scene: Scene, t: f64) -> (DVec3, Option<DVec3>) {
        match scene {
            Scene::Generated(e) => (e.own_velocity, None),
            Scene::Recorded(r) => match track_kinematics(&r.ownship, r.clamp(t)) {
                Some((_, v, a)) => (v, Some(a)),
                None => (DVec3::ZERO, Some(DVec3::ZERO)),
            },
        }
    }

    /// Derivative of the state at time `t`, and whether a method acts.
    fn derivative(
        &self,
        method: Method,
        scene: Scene,
        sensing: Option<&Sensing>,
        t: f64,
        y: &State,
    ) -> (State, bool) {
        let c = &self.campaign;
        let limits = &self.limits;
        let (pref, a_pref) = self.plan(scene, t);
        let own = Body::new(y.pa, y.va, self.radius);
        let other = Body::new(y.pb, y.vb, self.radius);
        let tau = c.simulation.tracking_time;
        // The intruder's own flight: its manoeuvre, or its recording (its
        // recorded acceleration, tracking its recorded velocity).
        let mut a_b = match scene {
            Scene::Generated(e) => match &e.manoeuvre {
                Some(m) => m.acceleration(t, y.vb),
                None => DVec3::ZERO,
            },
            Scene::Recorded(r) => track_kinematics(&r.intruder, r.clamp(t))
                .map(|(_, v, a)| a + hold_to_limits(y.vb, track(y.vb, v, tau), limits).0)
                .unwrap_or(DVec3::ZERO),
        };
        let recorded = matches!(scene, Scene::Recorded(_));
        let mut own_active = false;
        let seen = if method == Method::None {
            None
        } else {
            self.seen(sensing.map(|s| &s.own), 1, t, &own, &other)
        };
        let (a_a, alert) = match method {
            Method::None => (DVec3::ZERO, false),
            Method::Cts | Method::CtsCoop => {
                let mut a = DVec3::ZERO;
                let mut alert = false;
                if let Some(b) = seen {
                    if may_threaten(
                        own.position - b.position,
                        own.velocity - b.velocity,
                        self.protected_radius,
                    ) {
                        let ca = command(&own, &b, &self.law);
                        alert = ca.is_active();
                        own_active = alert;
                        a = finite_or_zero(ca.acceleration);
                    }
                }
                if method == Method::CtsCoop {
                    let onboard = sensing.and_then(|s| s.other.as_ref());
                    if let Some(a_seen) = self.seen(onboard, 0, t, &other, &own) {
                        if may_threaten(
                            other.position - a_seen.position,
                            other.velocity - a_seen.velocity,
                            self.protected_radius,
                        ) {
                            let cb = command(&other, &a_seen, &self.law);
                            alert |= cb.is_active();
                            let cb = finite_or_zero(cb.acceleration);
                            if !recorded {
                                a_b += cb;
                            } else if cb != DVec3::ZERO {
                                // A recorded intruder evading leaves its
                                // recording (and recovers it when idle).
                                a_b = hold_to_limits(y.vb, cb, limits).0;
                            }
                        }
                    }
                }
                (a, alert)
            }
            Method::Orca => {
                let (v, act) = match seen {
                    Some(b) => orca(
                        b.position - y.pa,
                        y.va,
                        b.velocity,
                        pref,
                        self.protected_radius * (1.0 + c.orca.radius_margin),
                        limits.max_speed.min(1e6),
                        c.orca.time_horizon,
                        tau,
                    ),
                    None => (pref, false),
                };
                (track(y.va, v, tau), act)
            }
            Method::Vo => {
                let (v, act) = match seen {
                    Some(b) => velocity_obstacle(
                        b.position - y.pa,
                        b.velocity,
                        pref,
                        self.protected_radius * (1.0 + c.vo.radius_margin),
                        c.vo.time_horizon,
                        limits.max_speed,
                    ),
                    None => (pref, false),
                };
                (track(y.va, v, tau), act)
            }
            Method::PotentialField => match seen {
                Some(b) => potential_field(
                    b.position - y.pa,
                    y.va,
                    pref,
                    self.protected_radius,
                    c.potential_field.influence_radius,
                    c.potential_field.repulsion_gain,
                    tau,
                ),
                None => (track(y.va, pref, tau), false),
            },
        };
        let mut a_pref = a_pref;
        let mut a_a = a_a;
        if recorded && matches!(method, Method::Cts | Method::CtsCoop) {
            if own_active {
                // The law alone while it acts ...
                a_pref = None;
            } else {
                // ... the recorded flight, tracking the recorded velocity,
                // while it is idle (as `evade_daa::closed_loop` with a
                // recovery time).
                a_a = track(y.va, pref, tau);
            }
        }
        let (mut a_a, _) = hold_to_limits(y.va, finite_or_zero(a_a), limits);
        if let Some(ap) = a_pref {
            // A recorded ownship keeps flying its recorded manoeuvres; the
            // limits hold the method's part (the recording is what the
            // aircraft did).
            a_a += ap;
        }
        let a_b = match scene {
            Scene::Generated(_) => hold_to_limits(y.vb, finite_or_zero(a_b), limits).0,
            Scene::Recorded(_) => a_b,
        };
        (
            State {
                pa: y.va,
                va: a_a,
                pb: y.vb,
                vb: a_b,
            },
            alert,
        )
    }

    /// Whole steps the pair can coast from time `t` (relative position `r`,
    /// relative velocity `v`) while staying out of range `range` at every
    /// RK4 stage and before a pending intruder manoeuvre.
    /// With no `range` the pair coasts to the end (or the manoeuvre).
    fn coast_steps(
        &self,
        enc: &Encounter,
        t: f64,
        r: DVec3,
        v: DVec3,
        range: Option<f64>,
        dt: f64,
    ) -> u64 {
        let mut t_free = f64::INFINITY;
        if let Some(range) = range {
            let v2 = v.length_squared();
            let guard = range + 2.0 * v2.sqrt() * dt;
            let r2 = r.length_squared();
            if r2 <= guard * guard {
                return 0;
            }
            let rv = r.dot(v);
            let disc = rv * rv - v2 * (r2 - guard * guard);
            if !(rv >= 0.0 || disc < 0.0 || v2 == 0.0) {
                t_free = (-rv - disc.sqrt()) / v2;
            }
        }
        if let Some(m) = &enc.manoeuvre {
            if m.start > t {
                t_free = t_free.min(m.start - t);
            } else {
                return 0;
            }
        }
        let n = if t_free.is_finite() {
            (t_free / dt).floor() - 1.0
        } else {
            f64::MAX
        };
        if n >= 1.0 {
            n.min(u64::MAX as f64 / 2.0) as u64
        } else {
            0
        }
    }

    /// The onboard sensing of a flight of `method` in encounter `index`
    /// starting with velocities `va`, `vb`; `None` with ideal sensing or for
    /// `none`.
    fn sensing(&self, method: Method, index: u64, va: DVec3, vb: DVec3) -> Option<Sensing> {
        let spec = self.spec?;
        if method == Method::None {
            return None;
        }
        let dt = self.campaign.simulation.dt;
        let seed = self.campaign.seed;
        // The stream is replaced at every measurement (see `sensor_seed`).
        let placeholder = Rng::new(0);
        Some(Sensing {
            own: Onboard::new(spec, 0, 2, placeholder.clone(), dt, va),
            other: (method == Method::CtsCoop)
                .then(|| Onboard::new(spec, 1, 2, placeholder, dt, vb)),
            seeds: [sensor_seed(seed, index, 0), sensor_seed(seed, index, 1)],
            every: self.every,
            latency_steps: self.latency_steps,
            last_detection: None,
        })
    }

    /// Flies generated encounter `enc` with `method` to its end.
    pub fn fly(&self, enc: &Encounter, method: Method) -> Outcome {
        self.fly_scene(Scene::Generated(enc), method)
    }

    /// Flies recorded encounter `rec` with `method` to its end (use a flyer
    /// made by [`Flyer::recorded`]). The intruder flies its recorded track
    /// (except in `cts-coop`, where it adds its evasion to its recorded
    /// acceleration); the ownship starts from its recorded state and adds
    /// the method's manoeuvre to its recorded acceleration; under `none` it
    /// replays its recording exactly.
    pub fn fly_recorded(&self, rec: &RecordedEncounter, method: Method) -> Outcome {
        self.fly_scene(Scene::Recorded(rec), method)
    }

    fn fly_scene(&self, scene: Scene, method: Method) -> Outcome {
        let dt = self.campaign.simulation.dt;
        let tolerance = self.campaign.simulation.violation_tolerance;
        let (t0, duration, mut y) = match scene {
            Scene::Generated(enc) => (
                0.0,
                enc.duration,
                State {
                    pa: enc.own_position,
                    va: enc.own_velocity,
                    pb: enc.intruder_position,
                    vb: enc.intruder_velocity,
                },
            ),
            Scene::Recorded(r) => {
                let (pa, va) = r.own_at(r.start);
                let (pb, vb) = r.intruder_at(r.start);
                (r.start, r.end - r.start, State { pa, va, pb, vb })
            }
        };
        let generated = match scene {
            Scene::Generated(e) => Some(e),
            Scene::Recorded(_) => None,
        };

        let steps = (duration / dt).ceil() as u64;
        let mut sensing = self.sensing(method, scene.index(), y.va, y.vb);
        let v0 = y.va;
        let v0_len = v0.length();
        let mut min_d = (y.pa - y.pb).length();
        let mut t_min = 0.0;
        let mut min_cos: f64 = 1.0;
        let mut alert = false;
        let mut step = 0;
        while step < steps {
            let t = t0 + step as f64 * dt;
            if let Some(s) = sensing.as_mut() {
                let bodies = [
                    Body::new(y.pa, y.va, self.radius),
                    Body::new(y.pb, y.vb, self.radius),
                ];
                s.sense(step, t, &bodies);
            }
            let (k1, a1) = self.derivative(method, scene, sensing.as_ref(), t, &y);
            let r0 = y.pa - y.pb;
            // Coasting: nobody accelerates and nothing the methods see can
            // change before the next event: jump along the straight lines
            // (exact).
            if let Some(enc) = generated {
                if !a1 && k1.va == DVec3::ZERO && k1.vb == DVec3::ZERO {
                    let skip = self.coast(method, enc, sensing.as_ref(), step, t, &y, steps - step);
                    if skip >= 1 {
                        let h = skip as f64 * dt;
                        y.pa += y.va * h;
                        y.pb += y.vb * h;
                        let (d, s) = segment_min(r0, y.pa - y.pb);
                        if d < min_d {
                            min_d = d;
                            t_min = t - t0 + s * h;
                        }
                        step += skip;
                        continue;
                    }
                }
            }
            let s = sensing.as_ref();
            let (k2, a2) = self.derivative(method, scene, s, t + 0.5 * dt, &y.plus(&k1, 0.5 * dt));
            let (k3, a3) = self.derivative(method, scene, s, t + 0.5 * dt, &y.plus(&k2, 0.5 * dt));
            let (k4, a4) = self.derivative(method, scene, s, t + dt, &y.plus(&k3, dt));
            alert |= a1 | a2 | a3 | a4;
            let w = dt / 6.0;
            y = State {
                pa: y.pa + (k1.pa + (k2.pa + k3.pa) * 2.0 + k4.pa) * w,
                // Back into the envelope after the step, as the simulator
                // does (unchanged, bit for bit, when inside).
                va: self
                    .limits
                    .project_velocity(y.va + (k1.va + (k2.va + k3.va) * 2.0 + k4.va) * w),
                pb: y.pb + (k1.pb + (k2.pb + k3.pb) * 2.0 + k4.pb) * w,
                vb: self
                    .limits
                    .project_velocity(y.vb + (k1.vb + (k2.vb + k3.vb) * 2.0 + k4.vb) * w),
            };
            if let Scene::Recorded(r) = scene {
                // Until its method first acts, a recorded vehicle is where
                // its recording says (always, for the ownship under `none`
                // and the intruder unless it evades in `cts-coop`).
                let t1 = t0 + (step + 1) as f64 * dt;
                if method == Method::None || !alert {
                    (y.pa, y.va) = r.own_at(t1);
                }
                if method != Method::CtsCoop || !alert {
                    (y.pb, y.vb) = r.intruder_at(t1);
                }
            }
            let (d, s) = segment_min(r0, y.pa - y.pb);
            if d < min_d {
                min_d = d;
                t_min = t - t0 + s * dt;
            }
            let speed = y.va.length();
            if speed > 0.0 && v0_len > 0.0 {
                min_cos = min_cos.min(y.va.dot(v0) / (speed * v0_len));
            }
            step += 1;
        }
        let v1 = y.va;
        let deflection = if v0_len > 0.0 && v1.length() > 0.0 {
            angle_between(v0, v1).to_degrees()
        } else {
            0.0
        };
        Outcome {
            min_separation: min_d,
            t_min_separation: t_min,
            hit: min_d < self.hit_radius,
            violation: min_d < self.protected_radius - tolerance,
            alert,
            deflection_deg: deflection,
            max_deflection_deg: min_cos.clamp(-1.0, 1.0).acos().to_degrees().max(deflection),
            ke_change: 0.5 * (v1.length_squared() - v0.length_squared()),
        }
    }

    /// Steps a generated encounter may coast from `step` (nobody
    /// accelerates at its start).
    #[allow(clippy::too_many_arguments)]
    fn coast(
        &self,
        method: Method,
        enc: &Encounter,
        sensing: Option<&Sensing>,
        step: u64,
        t: f64,
        y: &State,
        remaining: u64,
    ) -> u64 {
        let dt = self.campaign.simulation.dt;
        let r0 = y.pa - y.pb;
        let v = y.va - y.vb;
        let Some(s) = sensing else {
            // Ideal sensing (or `none`). On straight lines `none` never
            // acts, nor does the law once there is no threat (the miss
            // distance stays what it is); the other methods act within
            // sensing range.
            let free = match method {
                Method::None => true,
                Method::Cts | Method::CtsCoop => !may_threaten(r0, v, self.protected_radius),
                _ => false,
            };
            let skip = self
                .coast_steps(enc, t, r0, v, (!free).then_some(self.range), dt)
                .min(remaining);
            // Single steps are integrated (as before sensing was modelled).
            return if skip >= 2 { skip } else { 0 };
        };
        let own = Body::new(y.pa, y.va, self.radius);
        let other = Body::new(y.pb, y.vb, self.radius);
        let seen_a = s.own.perceive(1, t, &own, &other);
        let seen_b = s
            .other
            .as_ref()
            .and_then(|o| o.perceive(0, t, &other, &own));
        if seen_a.is_none() && seen_b.is_none() && !s.pending(step) {
            // No track and nothing on its way: nothing changes until the
            // intruder comes within range.
            let skip = self
                .coast_steps(enc, t, r0, v, Some(self.range), dt)
                .min(remaining);
            return if skip >= 2 { skip } else { 0 };
        }
        if matches!(method, Method::Cts | Method::CtsCoop) {
            // Tracks that are straight lines without a threat stay so until
            // the sensor next measures or delivers.
            let quiet = |own: &Body, b: Option<Body>| {
                b.is_none_or(|b| {
                    !may_threaten(
                        own.position - b.position,
                        own.velocity - b.velocity,
                        self.protected_radius,
                    )
                })
            };
            if quiet(&own, seen_a) && quiet(&other, seen_b) {
                let manoeuvre = self.coast_steps(enc, t, r0, v, None, dt);
                if enc.manoeuvre.is_none() || manoeuvre >= 1 {
                    return (s.next_event(step) - step)
                        .min(manoeuvre.max(1))
                        .min(remaining);
                }
            }
        }
        0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_method_meets_the_same_noise() {
        // The sensing of two methods fed the same truth gives the same
        // tracks: the noise depends on the encounter and the instant only.
        let c = Campaign::default();
        let f = Flyer::new(&c);
        let va = DVec3::new(0.0, 10.0, 0.0);
        let vb = DVec3::new(0.0, -10.0, 0.0);
        let mut a = f.sensing(Method::Cts, 7, va, vb).unwrap();
        let mut b = f.sensing(Method::Orca, 7, va, vb).unwrap();
        let mut other = f.sensing(Method::Cts, 8, va, vb).unwrap();
        let mut seen = 0;
        for step in 0..300u64 {
            let t = step as f64 * 0.01;
            let bodies = [
                Body::new(DVec3::new(0.0, -60.0, 0.0) + va * t, va, 0.5),
                Body::new(DVec3::new(3.0, 60.0, 0.0) + vb * t, vb, 0.5),
            ];
            a.sense(step, t, &bodies);
            b.sense(step, t, &bodies);
            other.sense(step, t, &bodies);
            let pa = a.own.perceive(1, t, &bodies[0], &bodies[1]);
            assert_eq!(pa, b.own.perceive(1, t, &bodies[0], &bodies[1]));
            // Once the track is confirmed, another encounter's noise differs.
            if let (Some(p), Some(q)) = (pa, other.own.perceive(1, t, &bodies[0], &bodies[1])) {
                assert_ne!(p, q);
                seen += 1;
            }
        }
        assert!(seen > 200, "confirmed for {seen} of 300 steps");
    }

    #[test]
    fn events_are_ticks_and_deliveries() {
        let c = Campaign::default();
        let f = Flyer::new(&c);
        let mut s = f.sensing(Method::Cts, 0, DVec3::Y, DVec3::X).unwrap();
        // 20 Hz at dt 0.01: every 5 steps, latency 5 steps.
        assert_eq!((s.every, s.latency_steps), (5, 5));
        assert_eq!(s.next_event(0), 5);
        assert_eq!(s.next_event(7), 10);
        s.latency_steps = 7;
        assert_eq!(s.next_event(0), 2);
        assert_eq!(s.next_event(2), 5);
        assert_eq!(s.next_event(5), 7);
    }
}
