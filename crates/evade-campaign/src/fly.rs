//! One encounter flown with one method: a lean two-vehicle fixed-step RK4
//! loop, every method evaluated at every stage, the same vehicle limits for
//! all, and the separation followed between steps.

use crate::config::{Campaign, Method};
use crate::encounter::Encounter;
use crate::methods::{hold_to_limits, orca, potential_field, track, velocity_obstacle};
use evade_core::math::angle_between;
use evade_core::{command, Body, DVec3, EvasionZone, LawOptions};
use evade_sim::VehicleLimits;

/// What one method made of one encounter (ownship metrics for A).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outcome {
    /// Smallest distance between the vehicles, m, over the whole encounter
    /// (between steps the relative position is taken as linear, which is
    /// exact for unaccelerated flight).
    pub min_separation: f64,
    /// Time of the smallest distance, s.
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
/// law itself decides every borderline case).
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

/// The campaign's settings prepared for flying encounters.
#[derive(Clone, Debug)]
pub struct Flyer {
    campaign: Campaign,
    limits: VehicleLimits,
    radius: f64,
    law: LawOptions,
    protected_radius: f64,
    hit_radius: f64,
    sensing2: f64,
}

impl Flyer {
    /// Prepares `campaign` (assumed valid).
    pub fn new(campaign: &Campaign) -> Self {
        let r = campaign.protected_radius();
        let zone = if campaign.cts.zone_radius > 0.0 {
            campaign.cts.zone_radius
        } else {
            EvasionZone::default().radius(r)
        }
        .min(campaign.simulation.sensing_range);
        let law = LawOptions {
            gain: campaign.cts.gain,
            clearance: campaign.encounter.clearance,
            zone: EvasionZone::Radius(zone),
            actuation: campaign.vehicle.preset().actuation(),
            ..LawOptions::default()
        };
        Self {
            campaign: campaign.clone(),
            limits: campaign.vehicle.limits(),
            radius: campaign.vehicle.radius(),
            law,
            protected_radius: r,
            hit_radius: campaign.hit_radius(),
            sensing2: campaign.simulation.sensing_range.powi(2),
        }
    }

    /// The law's options used by `cts` and `cts-coop`.
    pub fn law_options(&self) -> &LawOptions {
        &self.law
    }

    /// Derivative of the state at time `t`, and whether a method acts.
    fn derivative(&self, method: Method, enc: &Encounter, t: f64, y: &State) -> (State, bool) {
        let c = &self.campaign;
        let limits = &self.limits;
        let pref = enc.own_velocity;
        let to_intruder = y.pb - y.pa;
        let sensed = to_intruder.length_squared() < self.sensing2;
        let mut a_b = match &enc.manoeuvre {
            Some(m) => m.acceleration(t, y.vb),
            None => DVec3::ZERO,
        };
        let tau = c.simulation.tracking_time;
        let (a_a, alert) = match method {
            Method::None => (DVec3::ZERO, false),
            Method::Cts | Method::CtsCoop => {
                if sensed && may_threaten(-to_intruder, y.va - y.vb, self.protected_radius) {
                    let a = Body::new(y.pa, y.va, self.radius);
                    let b = Body::new(y.pb, y.vb, self.radius);
                    let ca = command(&a, &b, &self.law);
                    let mut alert = ca.is_active();
                    if method == Method::CtsCoop {
                        let cb = command(&b, &a, &self.law);
                        alert |= cb.is_active();
                        a_b += cb.acceleration;
                    }
                    (ca.acceleration, alert)
                } else {
                    (DVec3::ZERO, false)
                }
            }
            Method::Orca => {
                let (v, act) = if sensed {
                    orca(
                        to_intruder,
                        y.va,
                        y.vb,
                        pref,
                        self.protected_radius * (1.0 + c.orca.radius_margin),
                        limits.max_speed,
                        c.orca.time_horizon,
                        tau,
                    )
                } else {
                    (pref, false)
                };
                (track(y.va, v, tau), act)
            }
            Method::Vo => {
                let (v, act) = if sensed {
                    velocity_obstacle(
                        to_intruder,
                        y.vb,
                        pref,
                        self.protected_radius * (1.0 + c.vo.radius_margin),
                        c.vo.time_horizon,
                        limits.max_speed,
                    )
                } else {
                    (pref, false)
                };
                (track(y.va, v, tau), act)
            }
            Method::PotentialField => {
                if sensed {
                    potential_field(
                        to_intruder,
                        y.va,
                        pref,
                        self.protected_radius,
                        c.potential_field.influence_radius,
                        c.potential_field.repulsion_gain,
                        tau,
                    )
                } else {
                    (track(y.va, pref, tau), false)
                }
            }
        };
        let (a_a, _) = hold_to_limits(y.va, a_a, limits);
        let (a_b, _) = hold_to_limits(y.vb, a_b, limits);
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
    /// relative velocity `v`) while staying out of sensing range at every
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

    /// Flies `enc` with `method` to its end.
    pub fn fly(&self, enc: &Encounter, method: Method) -> Outcome {
        let dt = self.campaign.simulation.dt;
        let tolerance = self.campaign.simulation.violation_tolerance;
        let steps = (enc.duration / dt).ceil() as u64;
        let mut y = State {
            pa: enc.own_position,
            va: enc.own_velocity,
            pb: enc.intruder_position,
            vb: enc.intruder_velocity,
        };
        let v0 = enc.own_velocity;
        let v0_len = v0.length();
        let mut min_d = (y.pa - y.pb).length();
        let mut t_min = 0.0;
        let mut min_cos: f64 = 1.0;
        let mut alert = false;
        let range = self.campaign.simulation.sensing_range;
        let mut step = 0;
        while step < steps {
            let t = step as f64 * dt;
            let (k1, a1) = self.derivative(method, enc, t, &y);
            let r0 = y.pa - y.pb;
            // Coasting: nobody accelerates and the vehicles stay out of
            // sensing range: jump along the straight lines (exact).
            if !a1 && k1.va == DVec3::ZERO && k1.vb == DVec3::ZERO {
                let v = y.va - y.vb;
                // On straight lines `none` never acts, nor does the law once
                // there is no threat (the miss distance stays what it is);
                // the other methods act within sensing range.
                let free = match method {
                    Method::None => true,
                    Method::Cts | Method::CtsCoop => !may_threaten(r0, v, self.protected_radius),
                    _ => false,
                };
                let skip = self
                    .coast_steps(enc, t, r0, v, (!free).then_some(range), dt)
                    .min(steps - step);
                if skip >= 2 {
                    let h = skip as f64 * dt;
                    y.pa += y.va * h;
                    y.pb += y.vb * h;
                    let (d, s) = segment_min(r0, y.pa - y.pb);
                    if d < min_d {
                        min_d = d;
                        t_min = t + s * h;
                    }
                    step += skip;
                    continue;
                }
            }
            let (k2, a2) = self.derivative(method, enc, t + 0.5 * dt, &y.plus(&k1, 0.5 * dt));
            let (k3, a3) = self.derivative(method, enc, t + 0.5 * dt, &y.plus(&k2, 0.5 * dt));
            let (k4, a4) = self.derivative(method, enc, t + dt, &y.plus(&k3, dt));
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
            let (d, s) = segment_min(r0, y.pa - y.pb);
            if d < min_d {
                min_d = d;
                t_min = t + s * dt;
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
}
