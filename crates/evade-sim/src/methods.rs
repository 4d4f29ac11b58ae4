//! Every avoidance method as a [`Controller`], in one place: the kinematic
//! law ([`LawController`]: the paper's rule of the greatest threat; the crowd
//! composition with avoid-and-recover, [`CrowdLaw`]), ORCA through `dodgy_3d`
//! ([`Orca`]), a velocity obstacle ([`VelocityObstacle`]), a potential field
//! ([`PotentialField`]) and no avoidance. [`Method`] is the closed set the
//! front ends fly (scenario files, campaigns, replays, swarms).

use crate::control::{Controller, Decision, Demand, Perceived, Quiet, View};
use crate::files::{non_negative, positive, FieldError};
use crate::vehicle::VehicleLimits;
use evade_core::{
    screen, Activation, Body, Capability, Covariance, DVec3, EvasionZone, Law, LawOptions, Memory,
    RobustLaw, Screen,
};
use serde::{Deserialize, Serialize};
use std::borrow::Cow;

/// Parameters of ORCA in scenario and campaign files (`[orca]`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OrcaSettings {
    /// Time horizon τ of the velocity obstacle, s. Default 10.
    pub time_horizon: f64,
    /// The protected radius is inflated by this fraction. Default 0.05.
    pub radius_margin: f64,
}

impl OrcaSettings {
    /// Checks the values of `[orca]` (errors name `orca.<field>`).
    pub fn validate(&self) -> Result<(), FieldError> {
        positive("orca.time_horizon", self.time_horizon)?;
        non_negative("orca.radius_margin", self.radius_margin)
    }

    /// Aircraft scale (DAIDALUS and MIT LL encounters): a 60 s horizon.
    pub fn aircraft() -> Self {
        Self {
            time_horizon: 60.0,
            ..Self::default()
        }
    }
}

impl Default for OrcaSettings {
    fn default() -> Self {
        Self {
            time_horizon: 10.0,
            radius_margin: 0.05,
        }
    }
}

/// Parameters of the control-barrier-function safety filter in files
/// (`[cbf]`); see [`Cbf`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CbfSettings {
    /// Gain γ of the linear class-K function α(h) = γ·h, 1/s. Default 1.
    pub gamma: f64,
    /// The protected radius is inflated by this fraction (as ORCA's and
    /// VO's). Default 0.05.
    pub radius_margin: f64,
    /// Braking acceleration the barrier assumes, m/s², when the vehicle
    /// has no acceleration limit. Default 5.
    pub unlimited_acceleration: f64,
}

impl CbfSettings {
    /// Checks the values of `[cbf]` (errors name `cbf.<field>`).
    pub fn validate(&self) -> Result<(), FieldError> {
        positive("cbf.gamma", self.gamma)?;
        non_negative("cbf.radius_margin", self.radius_margin)?;
        positive("cbf.unlimited_acceleration", self.unlimited_acceleration)
    }
}

impl Default for CbfSettings {
    fn default() -> Self {
        Self {
            gamma: 1.0,
            radius_margin: 0.05,
            unlimited_acceleration: 5.0,
        }
    }
}

/// Parameters of the velocity-obstacle method in files (`[vo]`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct VoSettings {
    /// Only conflicts within this time are avoided, s. Default 10.
    pub time_horizon: f64,
    /// The protected radius is inflated by this fraction. Default 0.05.
    pub radius_margin: f64,
}

impl VoSettings {
    /// Checks the values of `[vo]` (errors name `vo.<field>`).
    pub fn validate(&self) -> Result<(), FieldError> {
        positive("vo.time_horizon", self.time_horizon)?;
        non_negative("vo.radius_margin", self.radius_margin)
    }

    /// Aircraft scale: conflicts within 60 s.
    pub fn aircraft() -> Self {
        Self {
            time_horizon: 60.0,
            ..Self::default()
        }
    }
}

impl Default for VoSettings {
    fn default() -> Self {
        Self {
            time_horizon: 10.0,
            radius_margin: 0.05,
        }
    }
}

/// Parameters of the potential field in files (`[potential_field]`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PotentialFieldSettings {
    /// Distance within which the repulsion acts, m (> R). Default 100.
    pub influence_radius: f64,
    /// Gain k of the repulsive acceleration k·(1/ρ − 1/ρ₀)/ρ², m⁴/s², with
    /// ρ = d − R the gap to the protected sphere and ρ₀ the gap at the
    /// influence radius. Default 5·10⁵.
    pub repulsion_gain: f64,
}

impl PotentialFieldSettings {
    /// Checks the values of `[potential_field]` (errors name
    /// `potential_field.<field>`; that the influence radius exceeds R is
    /// the caller's to check, R being its own).
    pub fn validate(&self) -> Result<(), FieldError> {
        positive("potential_field.influence_radius", self.influence_radius)?;
        non_negative("potential_field.repulsion_gain", self.repulsion_gain)
    }

    /// The defaults (made for R = 25 m) scaled to protected radius `r_m`:
    /// influence radius 4R and the gain scaled by (R/25 m)³, so the
    /// repulsion at the same fraction of R is the same acceleration.
    pub fn scaled(r_m: f64) -> Self {
        let d = Self::default();
        Self {
            influence_radius: 4.0 * r_m,
            repulsion_gain: d.repulsion_gain * (r_m / 25.0).powi(3),
        }
    }
}

impl Default for PotentialFieldSettings {
    fn default() -> Self {
        Self {
            influence_radius: 100.0,
            repulsion_gain: 5.0e5,
        }
    }
}

/// False only where the law is certainly idle against an intruder at
/// relative position `r` (own − intruder) and velocity `v`: not closing, or
/// closing on a line that misses the protected sphere with room (a necessary
/// condition of a collision threat, MODEL §4, with a relative margin of 1e-9
/// so the law itself decides every borderline case). Constant along
/// straight lines.
pub fn may_threaten(r: DVec3, v: DVec3, protected_radius: f64) -> bool {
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

/// How long the pair at `r`, `v` (own minus intruder) stays certainly out
/// of the law's reach, s, its relative acceleration at most `accel` (> 0):
/// the law acts only on intruders inside its evasion zone (radius `zone`;
/// MODEL §6) that are closing (MODEL §4), so the pair is out of reach while
/// either holds:
/// - outside the zone: the distance falls at most as |v|·t + accel·t²/2;
/// - not closing (r·v ≥ 0): d(r·v)/dt = |v|² + r·a ≥ (|v| − accel·t)² −
///   accel·(d + |v|·t + accel·t²/2), positive up to the smaller root of
///   accel²·t²/2 − 3·accel·|v|·t + |v|² − accel·d, so r·v stays ≥ 0.
///
/// 0 when neither holds.
fn out_of_reach_for(r: DVec3, v: DVec3, zone: f64, accel: f64) -> f64 {
    let (d, s) = (r.length(), v.length());
    let gap = d - zone;
    let outside = if gap > 0.0 {
        2.0 * gap / (s + (s * s + 2.0 * accel * gap).sqrt())
    } else {
        0.0
    };
    let room = s * s - accel * d;
    let opening = if r.dot(v) >= 0.0 && room > 0.0 {
        2.0 * room / (accel * (3.0 * s + (7.0 * s * s + 2.0 * accel * d).sqrt()))
    } else {
        0.0
    };
    // Rounding: a millionth less.
    outside.max(opening) * (1.0 - 1e-6)
}

/// How long the pair at `r`, `v` (own − intruder), its relative
/// acceleration at most `accel` (> 0), certainly stays on lines that miss
/// the sphere of radius `largest(s)` about the intruder, s after now
/// (`largest` non-decreasing): a law that acts only on a line entering
/// that sphere (MODEL §4) stays idle so long. After s, v_s = v + δv with
/// |δv| ≤ accel·s and r_s = r + v·s + δr with |δr| ≤ accel·s²/2, so
/// r_s × v_s = r × v + r × δv + s·v × δv + δr × v + δr × δv (v × v = 0)
/// and |r_s × v_s| ≥ |r × v| − accel·s·(|r| + 1.5·|v|·s + accel·s²/2),
/// while |v_s| ≤ |v| + accel·s: the miss |r_s × v_s|/|v_s| is at least
/// their ratio, which only falls with s (and |r_s| is at least the miss).
/// The last s where that ratio still clears `largest(s)` (with a
/// millionth of room for rounding) is found by bisection below
/// |r × v|/(accel·|r|), past which the bound is negative. 0 when the line
/// does not clear it now.
fn missing_for(r: DVec3, v: DVec3, accel: f64, largest: impl Fn(f64) -> f64) -> f64 {
    let (c, d, w) = (r.cross(v).length(), r.length(), v.length());
    let clears = |s: f64| {
        let across = c - accel * s * (d + 1.5 * w * s + 0.5 * accel * s * s);
        across > largest(s) * (1.0 + 1e-6) * (w + accel * s)
    };
    if !(accel > 0.0) || !clears(0.0) {
        return 0.0;
    }
    let (mut lo, mut hi) = (0.0, c / (accel * d));
    for _ in 0..24 {
        let mid = 0.5 * (lo + hi);
        if clears(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// [`Controller::quiet_accelerating`] of the laws: idle against every
/// perceived intruder for the least time it stays out of reach — outside
/// the zone `zone_of` gives, or not closing ([`out_of_reach_for`]), or on
/// lines that miss the largest sphere the law could act on
/// ([`missing_for`]; `sphere_at(p, speed)` its radius at relative speed at
/// most `speed`, +∞ where the law's sphere is not bounded by the geometry
/// alone).
fn quiet_out_of_reach(
    view: &View<'_>,
    accel: f64,
    zone_of: impl Fn(&Perceived) -> f64,
    sphere_at: impl Fn(&Perceived, f64) -> f64,
) -> Quiet {
    let mut least = f64::INFINITY;
    for p in view.intruders {
        let (r, v) = (view.position - p.position, view.velocity - p.velocity);
        let speed = v.length();
        let outside = out_of_reach_for(r, v, zone_of(p), accel);
        let missing = missing_for(r, v, accel, |s| sphere_at(p, speed + accel * s));
        let t = outside.max(missing);
        if !(t > 0.0) {
            return Quiet::No;
        }
        least = least.min(t);
    }
    Quiet::For(least)
}

/// The tracker's uncertainty of `p` as the core's covariance.
fn covariance(p: &Perceived) -> Option<Covariance> {
    p.uncertainty.map(|u| u.covariance())
}

fn body(p: &Perceived) -> Body {
    Body::new(p.position, p.velocity, p.radius)
}

// ------------------------------------------------------------------ the law

/// The kinematic law on one vehicle (MODEL §6): respond to the intruder of
/// greatest threat state ξ \[29\] ([`Law::select_priority`]) with
/// u = k_CA·ξ \[32\]; idle otherwise. Cooperative avoidance is this
/// controller on both vehicles.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LawController {
    /// The checked law.
    pub law: Law,
}

impl LawController {
    /// The law with `options` (already checked by [`Law::new`]).
    pub fn new(law: Law) -> Self {
        Self { law }
    }
}

impl Controller for LawController {
    fn decide(&self, view: &View<'_>) -> Decision {
        if self.law.options().gain == 0.0 || view.intruders.is_empty() {
            return Decision::IDLE;
        }
        let own = Body::new(view.position, view.velocity, view.radius);
        let clearance = self.law.options().clearance;
        // Only intruders that may threaten can be chosen; screening them
        // first saves the law's work and never changes its answer.
        let candidates = view.intruders.iter().filter(|p| {
            may_threaten(
                own.position - p.position,
                own.velocity - p.velocity,
                own.radius + p.radius + clearance,
            )
        });
        let mut best: Option<(usize, evade_core::Command)> = None;
        for p in candidates {
            let c = self.law.command(&own, &body(p));
            if !c.is_active() {
                continue;
            }
            if best.is_none_or(|(_, b)| c.threat_state > b.threat_state) {
                best = Some((p.id, c));
            }
        }
        match best {
            None => Decision::IDLE,
            Some((id, c)) => Decision {
                demand: Demand::Acceleration(c.acceleration),
                active: true,
                rate: c.rate,
                target: Some(id),
                status: Some(c.status),
                margin: 0.0,
                memo: 0,
            },
        }
    }

    fn quiet(&self, view: &View<'_>) -> Quiet {
        let clearance = self.law.options().clearance;
        let threat = view.intruders.iter().any(|p| {
            self.law.options().gain > 0.0
                && may_threaten(
                    view.position - p.position,
                    view.velocity - p.velocity,
                    view.radius + p.radius + clearance,
                )
        });
        if threat {
            Quiet::No
        } else {
            Quiet::UntilPerceptionChanges
        }
    }

    fn quiet_accelerating(&self, view: &View<'_>, accel: f64) -> Quiet {
        let o = self.law.options();
        if o.gain == 0.0 {
            return Quiet::UntilPerceptionChanges;
        }
        // The paper's law acts only on a line entering R (MODEL §4).
        let sphere = |p: &Perceived| view.radius + p.radius + o.clearance;
        quiet_out_of_reach(view, accel, |p| o.zone.radius(sphere(p)), |p, _| sphere(p))
    }
}

// ----------------------------------------------------------- robust law

/// The robust profile of the law on one vehicle (MODEL §9,
/// [`evade_core::robust`]): margin from the track's uncertainty and the
/// delay, time-based activation and limit-aware plane under the vehicle's
/// limits, hysteresis. Responds to the intruder of greatest threat state
/// among those it acts on; remembers the one it is engaged with.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RobustController {
    /// The checked robust law.
    pub law: RobustLaw,
    /// The intruder engaged at the last accepted instant, and the memory
    /// kept of it.
    pub engaged: Option<(usize, Memory)>,
    /// Let the engine coast while the law waits for its time-based
    /// activation (see [`Controller::quiet`] below). Default off: the law
    /// is evaluated at every stage while an intruder may threaten.
    pub coast_while_waiting: bool,
}

impl RobustController {
    /// The controller with `law`, not engaged.
    pub fn new(law: RobustLaw) -> Self {
        Self {
            law,
            engaged: None,
            coast_while_waiting: false,
        }
    }

    /// How long the law is taken to keep waiting against every intruder
    /// that may threaten, s, all flying straight: each is `Idle(NotYet)`
    /// with slack s = t_c − factor·(T + τ) > 0, and half the least slack
    /// is returned (t_c falls at 1 s/s on straight lines; T and the margin
    /// drift slowly, and the law is evaluated again when it ends — a
    /// judgement, not a bound: the campaign's tests measure what it moves);
    /// `None` when it acts on one or may soon. With `first_wait`, each
    /// slack is that of the first plane that shows the wait
    /// ([`RobustLaw::command_or_wait`]: at most the law's, at the cost of
    /// one plane); otherwise the full command's. Not `straight` (a
    /// vehicle accelerates), every intruder must show the wait: none is
    /// left out because its straight line cannot threaten.
    fn waiting_for(
        &self,
        view: &View<'_>,
        own: &Body,
        first_wait: bool,
        straight: bool,
    ) -> Option<f64> {
        let o = self.law.options();
        let Activation::Time { .. } = o.activation else {
            return None;
        };
        let cap = capability(view.limits);
        let mut least = f64::INFINITY;
        let intruders = view
            .intruders
            .iter()
            .filter(|p| !straight || self.screens_in(view.radius, own, p));
        for p in intruders {
            if straight && self.never_acted_on(view, own, p) {
                continue;
            }
            let cov = covariance(p);
            let (intruder, memory) = (body(p), Memory::default());
            let c = if first_wait {
                self.law
                    .command_or_wait(own, &intruder, cov.as_ref(), &cap, memory)
            } else {
                self.law.command(own, &intruder, cov.as_ref(), &cap, memory)
            };
            match self.law.slack(&c) {
                Some(slack) if slack > 0.0 => least = least.min(0.5 * slack),
                _ => return None,
            }
        }
        Some(least)
    }

    /// True when the un-engaged law never acts on `p` while both fly
    /// straight lines: without a covariance the margin is its floor plus
    /// v_t·τ (MODEL §9.1), at most its cap, and v_t ≤ |v|, so on straight
    /// lines (the miss distance y and |v| fixed) a pass that misses the
    /// largest such sphere is never a threat (MODEL §4).
    fn never_acted_on(&self, view: &View<'_>, own: &Body, p: &Perceived) -> bool {
        if self.margin_from_covariance(p) {
            return false;
        }
        let (r, v) = (own.position - p.position, own.velocity - p.velocity);
        !may_threaten(r, v, self.largest_aim(view, p, v.length()))
    }

    /// True when the law's margin against `p` may hold a term from the
    /// tracker's covariance (not bounded by the geometry alone).
    fn margin_from_covariance(&self, p: &Perceived) -> bool {
        p.uncertainty.is_some() && self.law.options().margin.sigmas > 0.0
    }

    /// The largest sphere the un-engaged law aims at against `p` without a
    /// covariance, at relative speed at most `speed`: R plus the margin's
    /// floor plus v_t·τ (v_t ≤ |v|), at most its cap (MODEL §9.1).
    fn largest_aim(&self, view: &View<'_>, p: &Perceived, speed: f64) -> f64 {
        let o = self.law.options();
        let r_p = view.radius + p.radius + o.law.clearance;
        let drift = if o.margin.delay {
            speed * o.delay_s
        } else {
            0.0
        };
        r_p + (o.margin.floor + drift).min(o.margin.max_fraction * r_p)
    }

    /// The largest radius the law can aim at against `p` (margin at its
    /// cap, hysteresis on): the screen that leaves out intruders that
    /// cannot threaten.
    fn reach(&self, own_radius: f64, p: &Perceived) -> f64 {
        let o = self.law.options();
        let r = own_radius + p.radius + o.law.clearance;
        let m = &o.margin;
        let can_have_margin = m.sigmas > 0.0 || m.delay || m.floor > 0.0;
        let margin = if can_have_margin { m.max_fraction } else { 0.0 };
        r * (1.0 + margin) * (1.0 + o.hysteresis)
    }

    /// The intruders of `view` the law may act on (`own` is the view's own
    /// body): the others cannot threaten within the largest sphere it
    /// could aim at.
    fn screened<'a>(
        &'a self,
        view: &'a View<'_>,
        own: Body,
    ) -> impl Iterator<Item = &'a Perceived> {
        view.intruders
            .iter()
            .filter(move |p| self.screens_in(view.radius, &own, p))
    }

    /// `p` may threaten `own` (of radius `own_radius`) on straight lines
    /// within the largest sphere the law could aim at ([`Self::screened`]).
    fn screens_in(&self, own_radius: f64, own: &Body, p: &Perceived) -> bool {
        may_threaten(
            own.position - p.position,
            own.velocity - p.velocity,
            self.reach(own_radius, p),
        )
    }

    /// [`Controller::idle_slack`] along `straight` lines, or
    /// [`Controller::idle_slack_accelerating`].
    fn slack_judgement(&self, view: &View<'_>, straight: bool) -> f64 {
        if self.law.options().law.gain == 0.0 || view.intruders.is_empty() {
            return f64::INFINITY;
        }
        if self.engaged.is_some() {
            return 0.0;
        }
        // No judgement where the slack can fall fast along straight lines:
        // on a boundary of the envelope the time a plane needs jumps as the
        // geometry turns (`Capability::on_boundary`), and a margin from the
        // tracker's covariance grows between measurements (the prediction)
        // by tenths of a metre in a sensor period, and falls at each.
        if capability(view.limits).on_boundary(view.velocity) {
            return 0.0;
        }
        let own = Body::new(view.position, view.velocity, view.radius);
        let tracked = |p: &Perceived| p.uncertainty.is_some();
        if self.law.options().margin.sigmas > 0.0
            && (if straight {
                self.screened(view, own).any(tracked)
            } else {
                view.intruders.iter().any(tracked)
            })
        {
            return 0.0;
        }
        self.waiting_for(view, &own, true, straight).unwrap_or(0.0)
    }

    fn memory_of(&self, id: usize) -> Memory {
        match self.engaged {
            Some((e, m)) if e == id => m,
            _ => Memory::default(),
        }
    }
}

/// What the core's robust law needs of the simulator's limits.
pub fn capability(limits: Option<&VehicleLimits>) -> Capability {
    match limits {
        None => Capability::UNLIMITED,
        Some(l) => Capability {
            max_acceleration: l.max_acceleration,
            max_turn_rate: l.max_turn_rate,
            min_speed: l.min_speed,
            max_speed: l.max_speed,
            max_climb_rate: l.max_climb_rate,
            max_descent_rate: l.max_descent_rate,
        },
    }
}

impl Controller for RobustController {
    fn certainly_idle(&self, view: &View<'_>) -> bool {
        if self.law.options().law.gain == 0.0 || view.intruders.is_empty() {
            return true;
        }
        let own = Body::new(view.position, view.velocity, view.radius);
        let cap = capability(view.limits);
        // `decide` is idle exactly when no intruder it screens in gets an
        // active command; `idle_for` is that command's inactivity, through
        // the reference plane alone while the law waits.
        self.screened(view, own).all(|p| {
            self.law.idle_for(
                &own,
                &body(p),
                covariance(p).as_ref(),
                &cap,
                self.memory_of(p.id),
            )
        })
    }

    fn idle_slack(&self, view: &View<'_>) -> f64 {
        self.slack_judgement(view, true)
    }

    fn idle_slack_accelerating(&self, view: &View<'_>) -> f64 {
        // Half the time in hand of a law that waits on every intruder it
        // perceives: the ends of the step see where the accelerations take
        // the geometry, as they do along straight lines; the screens that
        // leave out an intruder on its straight line do not hold.
        self.slack_judgement(view, false)
    }

    fn decide(&self, view: &View<'_>) -> Decision {
        if self.law.options().law.gain == 0.0 || view.intruders.is_empty() {
            return Decision::IDLE;
        }
        let own = Body::new(view.position, view.velocity, view.radius);
        let cap = capability(view.limits);
        let candidates = self
            .screened(view, own)
            .map(|p| (p.id, body(p), covariance(p), self.memory_of(p.id)));
        let best = self.law.select_priority(&own, &cap, candidates);
        match best {
            None => Decision::IDLE,
            Some((id, c)) => Decision {
                demand: Demand::Acceleration(c.command.acceleration),
                active: true,
                rate: c.command.rate,
                target: Some(id),
                status: Some(c.command.status),
                margin: c.margin,
                memo: 0,
            },
        }
    }

    fn commit(&mut self, _view: &View<'_>, decision: &Decision) {
        self.engaged = match (decision.active, decision.target) {
            (true, Some(id)) => Some((id, Memory { engaged: true })),
            _ => None,
        };
    }

    fn quiet(&self, view: &View<'_>) -> Quiet {
        if self.engaged.is_some() {
            return Quiet::No;
        }
        let own = Body::new(view.position, view.velocity, view.radius);
        let threat = self.law.options().law.gain > 0.0
            && self
                .screened(view, own)
                .any(|p| !self.never_acted_on(view, &own, p));
        if !threat {
            return Quiet::UntilPerceptionChanges;
        }
        if !self.coast_while_waiting || self.law.options().law.gain == 0.0 {
            return Quiet::No;
        }
        match self.waiting_for(view, &own, false, true) {
            Some(s) => Quiet::For(s),
            None => Quiet::No,
        }
    }

    fn quiet_accelerating(&self, view: &View<'_>, accel: f64) -> Quiet {
        if self.law.options().law.gain == 0.0 {
            return Quiet::UntilPerceptionChanges;
        }
        if self.engaged.is_some() {
            return Quiet::No;
        }
        // The largest zone the law can use: its radius at the largest aim.
        // Inside it, an intruder without a covariance whose lines keep
        // missing the largest sphere the law could aim at stays out of its
        // reach too (`never_acted_on`, under the bounded acceleration).
        let zone = &self.law.options().law.zone;
        quiet_out_of_reach(
            view,
            accel,
            |p| zone.radius(self.reach(view.radius, p)),
            |p, speed| {
                if self.margin_from_covariance(p) {
                    f64::INFINITY
                } else {
                    self.largest_aim(view, p, speed)
                }
            },
        )
    }

    fn wants_uncertainty(&self) -> bool {
        self.law.options().margin.sigmas > 0.0
    }

    fn quiet_wants_uncertainty(&self) -> bool {
        // The screen of the intruders it never acts on trusts only those
        // without a covariance.
        self.wants_uncertainty()
    }
}

// ------------------------------------------------------------ crowd law

/// How the commands against several intruders in range become one (crowds).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Composition {
    /// The paper's rule (MODEL §6 "Multiple intruders"): respond to the
    /// intruder of greatest threat state ξ only.
    GreatestThreat,
    /// Superposition: the sum of the per-intruder commands
    /// a = Σ_j ω_j × v_ij with ω_j = k·ξ_j·n_j, so each threat weighs in
    /// proportion to its own ξ_j, plus the radial braking term (see
    /// [`CrowdParams::radial_gain`]) summed the same way.
    ThreatSum,
}

/// Mode of one crowd agent: tracking its goal or avoiding, never both.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Mode {
    /// Flying toward the goal with the tracking controller.
    #[default]
    Tracking,
    /// Collision avoidance: the law's command only. `quiet_steps` counts the
    /// consecutive steps without a threat (with the exit margin); the agent
    /// returns to tracking when it reaches [`CrowdParams::hold_steps`].
    Avoiding {
        /// Consecutive steps without a threat so far.
        quiet_steps: u32,
    },
}

impl Mode {
    /// True in collision avoidance.
    pub fn is_avoiding(&self) -> bool {
        matches!(self, Mode::Avoiding { .. })
    }

    fn to_memo(self) -> u64 {
        match self {
            Mode::Tracking => 0,
            Mode::Avoiding { quiet_steps } => 1 + quiet_steps as u64,
        }
    }

    fn from_memo(m: u64) -> Self {
        if m == 0 {
            Mode::Tracking
        } else {
            Mode::Avoiding {
                quiet_steps: (m - 1) as u32,
            }
        }
    }
}

/// Parameters of the many-intruder law and of avoid-and-recover (see
/// `crates/evade-swarm/README.md` for the design).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CrowdParams {
    /// How the commands against several intruders combine.
    pub composition: Composition,
    /// Controller gain k_CA of every agent \[32\] (all cooperate, all equal).
    pub gain: f64,
    /// Clearance r_clear added to the two radii \[13\], units.
    pub clearance: f64,
    /// Evasion-zone radius D_zone, units: the law acts on intruders closer
    /// than this. Must not exceed `sensing_range`.
    pub zone: f64,
    /// Urgency gate, s: the law acts on a threat only when its estimated
    /// time to collide ETC = (d − R)/(−v_r) \[13\] is below this (+∞: the
    /// the model's zone gate alone). In a converging crowd every pair is on a
    /// collision course at once; the gate leaves the distant, slowly closing
    /// ones to later steps, as ORCA's time horizon does.
    pub time_horizon: f64,
    /// Sensing range, units: intruders farther away are not seen (the cell
    /// size of the spatial index).
    pub sensing_range: f64,
    /// Largest commanded turn rate u per intruder, rad/s.
    pub max_turn_rate: f64,
    /// Gain of the radial braking term (0 = off): against a threat closing at
    /// radial speed v_r < 0 at gap d − R, the agent adds its share
    /// g·½·v_r²/(d − R) of the deceleration that would bring the closing to
    /// rest at d = R, along î_r (away from the intruder). It keeps
    /// d̈ ≥ 0 > −(2/d)·ḋ² while it acts, so the radial condition \[65\] holds.
    pub radial_gain: f64,
    /// Gain of the separation term, 1/s² (0 = off): inside the protected
    /// sphere (d < R) the law acts only while closing; a pair that is inside
    /// R and not closing would stay there. This term pushes the agent out
    /// along î_r with acceleration g·(R − d), whether or not the pair is
    /// closing, and counts as a threat.
    pub separation_gain: f64,
    /// Largest acceleration of the avoidance command, units/s².
    pub max_accel: f64,
    /// Hysteresis: leaving avoidance needs this many consecutive steps
    /// without a threat.
    pub hold_steps: u32,
    /// Hysteresis: while avoiding, a threat is judged with the clearance
    /// increased by this margin, units (enter at R, leave only when clear of
    /// R + margin).
    pub exit_margin: f64,
    /// Time constant of the tracking controller, s.
    pub tracking_time_constant: f64,
    /// The profile of the per-intruder command: the robust law (MODEL
    /// §9.1, the default) with time-based activation and the limit-aware
    /// plane under `max_accel`, or the paper's. Its margin is zero here (the
    /// crowd perceives its neighbours exactly and acts at every stage) and
    /// its hysteresis is the crowd's own (`exit_margin`, `hold_steps`).
    pub profile: crate::scenario::Profile,
}

impl CrowdParams {
    /// Defaults for a composition. Tuned on the Sphere scene (radius 1.5,
    /// speeds 1–2, dt 0.125).
    pub fn new(composition: Composition) -> Self {
        Self {
            composition,
            gain: 5.0,
            clearance: 0.5,
            zone: 10.0,
            time_horizon: 2.0,
            sensing_range: 10.0,
            max_turn_rate: 4.0,
            radial_gain: match composition {
                Composition::GreatestThreat => 0.0,
                Composition::ThreatSum => 1.0,
            },
            separation_gain: 4.0,
            max_accel: 8.0,
            hold_steps: 4,
            exit_margin: 0.5,
            tracking_time_constant: 0.25,
            profile: crate::scenario::Profile::Robust,
        }
    }

    /// The core law's options for clearance `clearance`.
    pub fn law_options(&self, clearance: f64) -> LawOptions {
        LawOptions {
            gain: self.gain,
            clearance,
            zone: EvasionZone::Radius(self.zone),
            max_turn_rate: self.max_turn_rate,
            ..LawOptions::default()
        }
    }
}

impl Default for CrowdParams {
    fn default() -> Self {
        Self::new(Composition::ThreatSum)
    }
}

/// What the crowd law sees of the threats around one agent.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Avoidance {
    /// At least one intruder is a threat at clearance r_clear.
    pub threatened: bool,
    /// At least one intruder is a threat at clearance r_clear + exit margin.
    pub near_threat: bool,
    /// The composed avoidance acceleration (before the acceleration cap).
    pub acceleration: DVec3,
}

/// The radial braking term against one threat (see
/// [`CrowdParams::radial_gain`]): half the deceleration that stops the
/// closing at R (the other half is the intruder's, who runs the same law).
fn brake(a: &Screen, params: &CrowdParams) -> DVec3 {
    let rel = &a.relative;
    let vr = rel.radial_speed;
    if !(vr < 0.0) {
        return DVec3::ZERO;
    }
    let gap = (rel.distance - a.protected_radius).max(1e-3);
    let mag = (params.radial_gain * 0.5 * 0.5 * vr * vr / gap).min(params.max_accel);
    rel.radial_unit * mag
}

/// The per-intruder law of a crowd agent for `params`, checked once: the
/// robust law of the paper's law with options
/// [`CrowdParams::law_options`] at the clearance, no margin and no
/// hysteresis of its own (the paper's profile uses the law inside it).
/// None when the options are refused.
fn crowd_robust_law(params: &CrowdParams) -> Option<RobustLaw> {
    let mut o = evade_core::RobustOptions::new(params.law_options(params.clearance));
    o.margin = evade_core::MarginOptions::NONE;
    o.hysteresis = 0.0;
    RobustLaw::new(o).ok()
}

/// The composed avoidance command of `own` against `intruders` (all within
/// the sensing range, in the order they are perceived: it decides ties).
pub fn crowd_avoidance(own: &Body, intruders: &[Perceived], params: &CrowdParams) -> Avoidance {
    match crowd_robust_law(params) {
        Some(law) => crowd_avoidance_with(own, intruders, params, &law),
        None => Avoidance {
            threatened: false,
            near_threat: false,
            acceleration: DVec3::ZERO,
        },
    }
}

/// The pieces of one pair's cheap screen: r = p_A − p_B, v = v_A − v_B,
/// r·v, |r|, |v|² and |r × v|² (MODEL \[3\], \[7\]).
struct Pair {
    d2: f64,
    d: f64,
    rv: f64,
    v2: f64,
    cross2: f64,
}

impl Pair {
    #[inline(always)]
    fn new(r: DVec3, v: DVec3, d2: f64) -> Self {
        Self {
            d2,
            d: d2.sqrt(),
            rv: r.dot(v),
            v2: v.length_squared(),
            cross2: r.cross(v).length_squared(),
        }
    }

    /// The cheap screen before the law: a closing intruder can be a threat
    /// to the sphere of radius `big_r` only when it is inside it, or urgent
    /// enough (it would reach it within `horizon` closing at its present
    /// range rate) and its straight-line miss distance |r × v|/|v| is below
    /// `big_r`. Branch-free, so that the first pass can take it for every
    /// intruder.
    #[inline(always)]
    fn candidate(&self, big_r: f64, horizon: f64) -> bool {
        let r2 = big_r * big_r;
        (self.d2 <= r2)
            | (((self.d - big_r) * self.d < horizon * -self.rv) & (self.cross2 < r2 * self.v2))
    }
}

/// [`crowd_avoidance`] with the law of `params` already checked
/// (`crowd_robust_law`).
fn crowd_avoidance_with(
    own: &Body,
    intruders: &[Perceived],
    params: &CrowdParams,
    checked: &RobustLaw,
) -> Avoidance {
    let law = checked.paper();
    let robust = match params.profile {
        crate::scenario::Profile::Paper => None,
        crate::scenario::Profile::Robust => {
            let cap = Capability {
                max_acceleration: params.max_accel,
                ..Capability::UNLIMITED
            };
            Some((checked, cap))
        }
    };
    let wide_clearance = params.clearance + params.exit_margin;
    let mut near_threat = false;
    let mut separation = DVec3::ZERO;
    let mut inside = false;
    let mut threatened = false;
    let mut acceleration = DVec3::ZERO;
    let mut best: Option<(f64, DVec3)> = None;
    // Two passes over each chunk of intruders: the separation term and,
    // without a branch, which intruders can be threats at the wider of the
    // two clearances (closing inside the zone and passing the cheap screen
    // `Pair::candidate`: one in fifteen in the Sphere, in no order a
    // predictor could follow); then the law over those alone. The two
    // sums are independent, so each keeps the intruders' order and the
    // result is the same as one pass. Every test of the screen is looser
    // with a larger radius, so an intruder the second pass would screen
    // in at either clearance passes the first. (With a negative exit
    // margin the wider is the clearance; a NaN one takes the clearance
    // too, and screens nothing in at itself.)
    let first_clearance = if wide_clearance >= params.clearance {
        wide_clearance
    } else {
        params.clearance
    };
    const CHUNK: usize = 64;
    let mut closing = [0u32; CHUNK];
    let zone2 = params.zone * params.zone;
    for chunk in intruders.chunks(CHUNK) {
        let mut n = 0;
        for (k, p) in chunk.iter().enumerate() {
            let r = own.position - p.position;
            let d2 = r.length_squared();
            if params.separation_gain > 0.0 {
                let big_r = own.radius + p.radius + params.clearance;
                // d ≥ big_r for sure above this: no root for the far ones.
                if d2 < big_r * big_r * (1.0 + 1e-12) {
                    let d = r.length();
                    if d < big_r {
                        inside = true;
                        let dir = if d > 1e-9 {
                            r / d
                        } else if own.position.x < p.position.x {
                            -DVec3::X
                        } else {
                            DVec3::X
                        };
                        separation += dir * (params.separation_gain * (big_r - d));
                    }
                }
            }
            let pair = Pair::new(r, own.velocity - p.velocity, d2);
            let wide = own.radius + p.radius + first_clearance;
            closing[n] = k as u32;
            n += ((pair.rv < 0.0) & (d2 < zone2) & pair.candidate(wide, params.time_horizon))
                as usize;
        }
        for &k in &closing[..n] {
            let b = body(&chunk[k as usize]);
            let r = own.position - b.position;
            let pair = Pair::new(r, own.velocity - b.velocity, r.length_squared());
            if !near_threat
                && pair.candidate(own.radius + b.radius + wide_clearance, params.time_horizon)
            {
                near_threat = screen(own, &b, wide_clearance).needs_action();
            }
            let big_r = own.radius + b.radius + params.clearance;
            if !pair.candidate(big_r, params.time_horizon) {
                continue;
            }
            // The robust law stops at the first plane that shows it waits
            // (an active command is `command`'s, bit for bit), and the
            // screen for the braking term is made only for an acting law.
            let (c, threat) = match &robust {
                None => {
                    let threat = screen(own, &b, params.clearance);
                    (law.command_screen(own.velocity, &threat), Some(threat))
                }
                Some((r, cap)) => {
                    let c = r.command_or_wait(own, &b, None, cap, Memory::default());
                    (c.command, None)
                }
            };
            if !c.is_active() {
                continue;
            }
            threatened = true;
            let brake_term = if params.radial_gain > 0.0 {
                brake(
                    &threat.unwrap_or_else(|| screen(own, &b, params.clearance)),
                    params,
                )
            } else {
                DVec3::ZERO
            };
            match params.composition {
                Composition::ThreatSum => acceleration += c.acceleration + brake_term,
                Composition::GreatestThreat => {
                    if best.is_none_or(|(xi, _)| c.threat_state > xi) {
                        best = Some((c.threat_state, c.acceleration + brake_term));
                    }
                }
            }
        }
    }
    if let Some((_, a)) = best {
        acceleration = a;
    }
    Avoidance {
        threatened: threatened || inside,
        near_threat: near_threat || inside,
        acceleration: acceleration + separation,
    }
}

fn cap(v: DVec3, limit: f64) -> DVec3 {
    let l = v.length();
    if l > limit {
        v * (limit / l)
    } else {
        v
    }
}

/// The kinematic law for crowds, with avoid-and-recover: tracking its goal
/// until threatened, then the composed law only, back to tracking after
/// `hold_steps` quiet steps judged with the exit margin (hysteresis).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CrowdLaw {
    /// Its parameters.
    pub params: CrowdParams,
    /// Its current mode.
    pub mode: Mode,
    /// Its per-intruder law, checked once for `params` (parameters changed
    /// afterwards are honoured: the law is checked again at each decision).
    checked: Option<RobustLaw>,
}

impl CrowdLaw {
    /// A crowd agent in tracking mode.
    pub fn new(params: CrowdParams) -> Self {
        Self {
            params,
            mode: Mode::Tracking,
            checked: crowd_robust_law(&params),
        }
    }
}

impl Controller for CrowdLaw {
    fn decide(&self, view: &View<'_>) -> Decision {
        let own = Body::new(view.position, view.velocity, view.radius);
        let options = self.params.law_options(self.params.clearance);
        let av = match &self.checked {
            Some(law) if law.paper().options() == &options => {
                crowd_avoidance_with(&own, view.intruders, &self.params, law)
            }
            _ => crowd_avoidance(&own, view.intruders, &self.params),
        };
        let avoid = Demand::Acceleration(cap(av.acceleration, self.params.max_accel));
        let track = Demand::Velocity(view.preferred);
        let (demand, mode) = match (self.mode, av.threatened) {
            (_, true) => (avoid, Mode::Avoiding { quiet_steps: 0 }),
            (Mode::Tracking, false) => (track, Mode::Tracking),
            (Mode::Avoiding { quiet_steps }, false) => {
                let q = if av.near_threat { 0 } else { quiet_steps + 1 };
                if q >= self.params.hold_steps {
                    (track, Mode::Tracking)
                } else {
                    (
                        Demand::Acceleration(DVec3::ZERO),
                        Mode::Avoiding { quiet_steps: q },
                    )
                }
            }
        };
        Decision {
            demand,
            active: mode.is_avoiding(),
            rate: 0.0,
            target: None,
            status: None,
            margin: 0.0,
            memo: mode.to_memo(),
        }
    }

    fn commit(&mut self, _view: &View<'_>, decision: &Decision) {
        self.mode = Mode::from_memo(decision.memo);
    }
}

// ------------------------------------------------------------------- ORCA

/// ORCA (optimal reciprocal collision avoidance) of the `dodgy_3d` crate, a
/// port of RVO2-3D: the new velocity closest to the preferred one outside
/// the union of the half-spaces its neighbours impose, computed in single
/// precision in a frame centred on the own vehicle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Orca {
    /// Time horizon, s (RVO2 `timeHorizon`).
    pub time_horizon: f64,
    /// Neighbours farther than this are ignored, m (RVO2 `neighborDist`).
    pub neighbour_distance: f64,
    /// At most this many nearest neighbours (RVO2 `maxNeighbors`).
    pub max_neighbours: usize,
    /// Clearance added to the two radii, m.
    pub clearance: f64,
    /// The combined radius (r_a + r_b + clearance) is inflated by this
    /// fraction and split equally between the two agents.
    pub radius_margin: f64,
    /// True: every neighbour takes half the avoidance (RVO2's reciprocity);
    /// false: the neighbours take none (a non-cooperative intruder).
    pub reciprocal: bool,
    /// The time step ORCA assumes for its collision-within-a-step case, s
    /// (`None`: the engine's step).
    pub time_step: Option<f64>,
    /// A velocity within this distance of the preferred one counts as the
    /// preferred one (no alert, the preferred velocity flown), m/s; 0 flies
    /// ORCA's answer as it is.
    pub deadband: f64,
}

impl Default for Orca {
    fn default() -> Self {
        Self {
            time_horizon: 10.0,
            neighbour_distance: 15.0,
            max_neighbours: 10,
            clearance: 0.0,
            radius_margin: 0.0,
            reciprocal: true,
            time_step: None,
            deadband: 0.0,
        }
    }
}

impl Controller for Orca {
    fn decide(&self, view: &View<'_>) -> Decision {
        use dodgy_3d::{Agent, AvoidanceOptions, Vec3};
        let f = |v: DVec3| Vec3::new(v.x as f32, v.y as f32, v.z as f32);
        let mut near: Vec<(f64, usize)> = view
            .intruders
            .iter()
            .enumerate()
            .filter_map(|(k, p)| {
                let d2 = (p.position - view.position).length_squared();
                (d2 < self.neighbour_distance * self.neighbour_distance).then_some((d2, k))
            })
            .collect();
        if near.is_empty() {
            return Decision {
                demand: Demand::Velocity(view.preferred),
                ..Decision::IDLE
            };
        }
        near.sort_unstable_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
        near.truncate(self.max_neighbours);
        let share = |r_other: f64| {
            (view.radius + r_other + self.clearance) * (1.0 + self.radius_margin) * 0.5
        };
        let own = Agent {
            position: Vec3::ZERO,
            velocity: f(view.velocity),
            radius: share(view.radius) as f32,
            avoidance_responsibility: 1.0,
        };
        let neighbours: Vec<Cow<'_, Agent>> = near
            .iter()
            .map(|&(_, k)| {
                let p = &view.intruders[k];
                Cow::Owned(Agent {
                    position: f(p.position - view.position),
                    velocity: f(p.velocity),
                    radius: share(p.radius) as f32,
                    avoidance_responsibility: if self.reciprocal { 1.0 } else { 0.0 },
                })
            })
            .collect();
        let max_speed = view.limits.map_or(1e6, |l| l.max_speed.min(1e6));
        let out = own.compute_avoiding_velocity(
            &neighbours,
            f(view.preferred),
            max_speed as f32,
            self.time_step.unwrap_or(view.dt) as f32,
            &AvoidanceOptions {
                time_horizon: self.time_horizon as f32,
            },
        );
        let v = DVec3::new(out.x as f64, out.y as f64, out.z as f64);
        if !v.is_finite() {
            return Decision {
                demand: Demand::Velocity(view.preferred),
                ..Decision::IDLE
            };
        }
        let changed = (v - view.preferred).length() > self.deadband.max(1e-3);
        let keep = (v - view.preferred).length() <= self.deadband;
        Decision {
            demand: Demand::Velocity(if keep { view.preferred } else { v }),
            active: changed,
            target: changed.then(|| view.intruders[near[0].1].id),
            ..Decision::IDLE
        }
    }

    fn quiet(&self, view: &View<'_>) -> Quiet {
        if view.intruders.is_empty() {
            Quiet::UntilPerceptionChanges
        } else {
            Quiet::No
        }
    }
}

// ---------------------------------------------------------- velocity obstacle

/// A velocity obstacle (collision cone): when the preferred velocity would
/// bring the own vehicle into the sphere of radius R·(1 + margin) about an
/// intruder within `time_horizon`, fly the velocity closest to it on the
/// surface of that intruder's collision cone (apex at the own vehicle,
/// half-angle asin(R/d)), in the plane of the cone's axis and the preferred
/// relative velocity; against several, the one entered first. Exact head-on:
/// the rightward horizontal turn (the law's convention); inside the sphere:
/// straight away.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VelocityObstacle {
    /// Conflicts are those entered within this time, s.
    pub time_horizon: f64,
    /// Clearance added to the two radii, m.
    pub clearance: f64,
    /// The protected radius is inflated by this fraction.
    pub radius_margin: f64,
}

/// The unit vector perpendicular to `axis` used when a direction of escape is
/// undefined (exact head-on): a right turn in the horizontal plane, the
/// rules of the air (as the law's degenerate-plane convention, MODEL §6);
/// east when `axis` is vertical.
fn right_of(axis: DVec3) -> DVec3 {
    let h = DVec3::new(axis.y, -axis.x, 0.0);
    if h.length() > 1e-9 {
        h.normalize()
    } else {
        DVec3::X
    }
}

/// Time at which flying relative velocity `w` from `to_intruder` (p_B − p_A)
/// enters the sphere of `radius`: `None` when it never does (or not
/// closing); 0 inside while closing.
fn entry(to_intruder: DVec3, w: DVec3, radius: f64) -> Option<f64> {
    let d = to_intruder.length();
    let w_speed = w.length();
    if d <= 0.0 || w_speed <= 0.0 {
        return None;
    }
    let axis = to_intruder / d;
    let along = w.dot(axis);
    if along <= 0.0 {
        return None;
    }
    if d <= radius {
        return Some(0.0);
    }
    let perp = w - axis * along;
    let miss = d * perp.length() / w_speed;
    if miss >= radius {
        return None;
    }
    let half_chord = (radius * radius - miss * miss).sqrt();
    Some((d * along / w_speed - half_chord) / w_speed)
}

/// The velocity-obstacle answer against one intruder (see
/// [`VelocityObstacle`]); `to_intruder` = p_B − p_A. Returns the desired
/// velocity and whether it differs from the preferred one.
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
        return (cap(away, max_speed), true);
    }
    let along = w.dot(axis);
    if along <= 0.0 {
        return (preferred, false);
    }
    let perp = w - axis * along;
    let miss = d * perp.length() / w_speed;
    if miss >= radius {
        return (preferred, false);
    }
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
    (cap(intruder_velocity + w_new, max_speed), true)
}

impl Controller for VelocityObstacle {
    fn decide(&self, view: &View<'_>) -> Decision {
        let radius =
            |p: &Perceived| (view.radius + p.radius + self.clearance) * (1.0 + self.radius_margin);
        // The intruder whose sphere the preferred velocity enters first.
        let first = view
            .intruders
            .iter()
            .filter_map(|p| {
                entry(
                    p.position - view.position,
                    view.preferred - p.velocity,
                    radius(p),
                )
                .map(|t| (t, p))
            })
            .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.id.cmp(&b.1.id)));
        let Some((_, p)) = first else {
            return Decision {
                demand: Demand::Velocity(view.preferred),
                ..Decision::IDLE
            };
        };
        let max_speed = view.limits.map_or(f64::INFINITY, |l| l.max_speed);
        let (v, act) = velocity_obstacle(
            p.position - view.position,
            p.velocity,
            view.preferred,
            radius(p),
            self.time_horizon,
            max_speed,
        );
        Decision {
            demand: Demand::Velocity(v),
            active: act,
            target: act.then_some(p.id),
            ..Decision::IDLE
        }
    }

    fn quiet(&self, view: &View<'_>) -> Quiet {
        if view.intruders.is_empty() {
            Quiet::UntilPerceptionChanges
        } else {
            Quiet::No
        }
    }
}

// ------------------------------------------------------------ potential field

/// A potential field: attraction to the preferred velocity with the
/// vehicle's tracking time constant plus, within `influence_radius` of each
/// intruder, the repulsion k·(1/ρ − 1/ρ₀)/ρ² directed away from it,
/// ρ = d − R the gap to the protected sphere (floored at 1 % of R),
/// ρ₀ = influence_radius − R.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PotentialField {
    /// Influence radius, m.
    pub influence_radius: f64,
    /// Repulsion gain k, m⁴/s².
    pub repulsion_gain: f64,
    /// Clearance added to the two radii, m.
    pub clearance: f64,
}

/// The potential field's acceleration against one intruder (see
/// [`PotentialField`]); `to_intruder` = p_B − p_A. Returns the acceleration
/// (before limits) and whether the repulsion acts.
pub fn potential_field(
    to_intruder: DVec3,
    velocity: DVec3,
    preferred: DVec3,
    protected_radius: f64,
    influence_radius: f64,
    gain: f64,
    tracking_time: f64,
) -> (DVec3, bool) {
    let attraction = (preferred - velocity) / tracking_time;
    let (rep, acts) = repulsion(to_intruder, protected_radius, influence_radius, gain);
    (attraction + rep, acts)
}

fn repulsion(
    to_intruder: DVec3,
    protected_radius: f64,
    influence: f64,
    gain: f64,
) -> (DVec3, bool) {
    let d = to_intruder.length();
    if d >= influence || d <= 0.0 || gain == 0.0 {
        return (DVec3::ZERO, false);
    }
    let rho0 = influence - protected_radius;
    let rho = (d - protected_radius).max(0.01 * protected_radius);
    let magnitude = gain * (1.0 / rho - 1.0 / rho0).max(0.0) / (rho * rho);
    (-to_intruder / d * magnitude, magnitude > 0.0)
}

impl Controller for PotentialField {
    fn decide(&self, view: &View<'_>) -> Decision {
        let attraction = (view.preferred - view.velocity) / view.tracking_time;
        let mut a = attraction;
        let mut acts = false;
        let mut target = None;
        for p in view.intruders {
            let r = view.radius + p.radius + self.clearance;
            let (rep, on) = repulsion(
                p.position - view.position,
                r,
                self.influence_radius,
                self.repulsion_gain,
            );
            if on {
                a += rep;
                acts = true;
                target.get_or_insert(p.id);
            }
        }
        Decision {
            demand: Demand::Acceleration(a),
            active: acts,
            target,
            ..Decision::IDLE
        }
    }

    fn quiet(&self, view: &View<'_>) -> Quiet {
        if view.intruders.is_empty() && view.preferred == view.velocity {
            Quiet::UntilPerceptionChanges
        } else {
            Quiet::No
        }
    }
}

// ------------------------------------------------------------------ CBF

/// A control-barrier-function safety filter: the preferred acceleration
/// (tracking the preferred velocity with the vehicle's time constant),
/// minimally changed so that the braking-distance barrier of Wang, Ames and
/// Egerstedt ("Safety barrier certificates for collisions-free multirobot
/// systems", IEEE T-RO 2017) stays non-negative for the intruder of
/// smallest barrier:
///
/// h = √(2·a_max·(d − R)) + ḋ, with ḋ = r·v/d,
///
/// the own vehicle alone responsible (a non-cooperative intruder), a_max its
/// acceleration limit: h ≥ 0 says it can still stop the closing before R.
/// The condition ḣ ≥ −γ·h is linear in the own acceleration a:
///
/// (r/d)·a ≥ −γ·h − a_max·ḋ/√(2·a_max·(d − R)) − (|v|² − ḋ²)/d,
///
/// and the filter solves min |a − a_pref|² under it and |a| ≤ a_max in
/// closed form (a projection on a half-space, then on its intersection with
/// the ball). Inside R it brakes away at a_max. The vehicle's other limits
/// act afterwards, as for every method.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cbf {
    /// γ, 1/s.
    pub gamma: f64,
    /// Clearance added to the two radii, m.
    pub clearance: f64,
    /// Inflation of the protected radius.
    pub radius_margin: f64,
    /// a_max when the vehicle has no limit, m/s².
    pub unlimited_acceleration: f64,
}

/// The closest point to `p` in {a : n·a ≥ b, |a| ≤ a_max}, n a unit vector;
/// the largest push along n when the set is empty.
pub fn project_half_space_ball(p: DVec3, n: DVec3, b: f64, a_max: f64) -> DVec3 {
    if b > a_max {
        return n * a_max;
    }
    let slack = n.dot(p) - b;
    let q = if slack >= 0.0 { p } else { p - n * slack };
    if q.length() <= a_max {
        return q;
    }
    // On the sphere: the preferred direction, if it satisfies the constraint.
    let on_sphere = if p.length() > 0.0 {
        p * (a_max / p.length())
    } else {
        n * a_max
    };
    if n.dot(on_sphere) >= b {
        return on_sphere;
    }
    // Both active: the circle n·a = b on the sphere, nearest to p.
    let centre = n * b;
    let rho = (a_max * a_max - b * b).max(0.0).sqrt();
    let across = p - n * n.dot(p);
    let l = across.length();
    let dir = if l > 0.0 {
        across / l
    } else {
        n.any_orthonormal_vector()
    };
    centre + dir * rho
}

impl Cbf {
    /// The barrier h and the bound b of the constraint (r/d)·a ≥ b against
    /// an intruder at relative position `r` (own − intruder) and velocity
    /// `v`, for protected radius `radius` and braking `a_max`; `None` inside
    /// the protected sphere.
    pub fn barrier(&self, r: DVec3, v: DVec3, radius: f64, a_max: f64) -> Option<(f64, f64)> {
        let d = r.length();
        let gap = d - radius;
        if !(gap > 0.0) {
            return None;
        }
        let ddot = r.dot(v) / d;
        let root = (2.0 * a_max * gap).sqrt();
        let h = root + ddot;
        let b = -self.gamma * h - a_max * ddot / root - (v.length_squared() - ddot * ddot) / d;
        Some((h, b))
    }
}

impl Controller for Cbf {
    fn decide(&self, view: &View<'_>) -> Decision {
        let a_max = match view.limits {
            Some(l) if l.max_acceleration.is_finite() => l.max_acceleration,
            _ => self.unlimited_acceleration,
        };
        let preferred = (view.preferred - view.velocity) / view.tracking_time.max(1e-6);
        let mut worst: Option<(usize, f64, DVec3, f64)> = None;
        for p in view.intruders {
            let r = view.position - p.position;
            let v = view.velocity - p.velocity;
            let radius = (view.radius + p.radius + self.clearance) * (1.0 + self.radius_margin);
            let d = r.length();
            if !(d > 0.0) {
                continue;
            }
            let n = r / d;
            match self.barrier(r, v, radius, a_max) {
                None => {
                    // Inside: brake away at full authority.
                    worst = Some((p.id, f64::NEG_INFINITY, n, a_max));
                    break;
                }
                Some((h, b)) => {
                    if n.dot(preferred) < b && worst.is_none_or(|w| h < w.1) {
                        worst = Some((p.id, h, n, b));
                    }
                }
            }
        }
        match worst {
            None => Decision::IDLE,
            Some((id, _, n, b)) => {
                let a = project_half_space_ball(preferred, n, b, a_max);
                Decision {
                    demand: Demand::Acceleration(a),
                    active: true,
                    target: Some(id),
                    ..Decision::IDLE
                }
            }
        }
    }

    fn quiet(&self, view: &View<'_>) -> Quiet {
        // Diverging pairs stay diverging along straight lines, and the
        // barrier's bound is negative for them.
        let diverging = view
            .intruders
            .iter()
            .all(|p| (view.position - p.position).dot(view.velocity - p.velocity) >= 0.0);
        if diverging && view.preferred == view.velocity {
            Quiet::UntilPerceptionChanges
        } else {
            Quiet::No
        }
    }
}

// ------------------------------------------------------------------ Method

/// Every method a vehicle can fly (the closed set the front ends offer).
#[derive(Clone, Debug, PartialEq)]
pub enum Method {
    /// No avoidance: the vehicle flies its guidance.
    None,
    /// The kinematic law (MODEL §6), greatest-threat priority.
    Law(LawController),
    /// The robust profile of the law (MODEL §9).
    Robust(RobustController),
    /// The kinematic law for crowds, with avoid-and-recover.
    CrowdLaw(CrowdLaw),
    /// ORCA (`dodgy_3d`).
    Orca(Orca),
    /// A velocity obstacle.
    VelocityObstacle(VelocityObstacle),
    /// A potential field.
    PotentialField(PotentialField),
    /// A control-barrier-function safety filter.
    Cbf(Cbf),
}

impl Method {
    /// The method's name in files and outputs.
    pub fn name(&self) -> &'static str {
        match self {
            Method::None => "none",
            Method::Law(_) => "cts",
            Method::Robust(_) => "cts",
            Method::CrowdLaw(_) => "cts",
            Method::Orca(_) => "orca",
            Method::VelocityObstacle(_) => "vo",
            Method::PotentialField(_) => "potential-field",
            Method::Cbf(_) => "cbf",
        }
    }

    /// The crowd agent's mode, for crowd laws.
    pub fn mode(&self) -> Mode {
        match self {
            Method::CrowdLaw(c) => c.mode,
            _ => Mode::Tracking,
        }
    }
}

impl Controller for Method {
    fn decide(&self, view: &View<'_>) -> Decision {
        match self {
            Method::None => Decision::IDLE,
            Method::Law(c) => c.decide(view),
            Method::Robust(c) => c.decide(view),
            Method::CrowdLaw(c) => c.decide(view),
            Method::Orca(c) => c.decide(view),
            Method::VelocityObstacle(c) => c.decide(view),
            Method::PotentialField(c) => c.decide(view),
            Method::Cbf(c) => c.decide(view),
        }
    }

    fn is_inert(&self) -> bool {
        matches!(self, Method::None)
    }

    fn commit(&mut self, view: &View<'_>, decision: &Decision) {
        match self {
            Method::CrowdLaw(c) => c.commit(view, decision),
            Method::Robust(c) => c.commit(view, decision),
            _ => {}
        }
    }

    fn certainly_idle(&self, view: &View<'_>) -> bool {
        match self {
            Method::None => true,
            Method::Robust(c) => c.certainly_idle(view),
            _ => false,
        }
    }

    fn idle_slack(&self, view: &View<'_>) -> f64 {
        match self {
            Method::None => f64::INFINITY,
            Method::Robust(c) => c.idle_slack(view),
            _ => 0.0,
        }
    }

    fn idle_slack_accelerating(&self, view: &View<'_>) -> f64 {
        match self {
            Method::None => f64::INFINITY,
            Method::Robust(c) => c.idle_slack_accelerating(view),
            _ => 0.0,
        }
    }

    fn quiet(&self, view: &View<'_>) -> Quiet {
        match self {
            Method::None => Quiet::UntilPerceptionChanges,
            Method::Law(c) => c.quiet(view),
            Method::Robust(c) => c.quiet(view),
            Method::CrowdLaw(c) => c.quiet(view),
            Method::Orca(c) => c.quiet(view),
            Method::VelocityObstacle(c) => c.quiet(view),
            Method::PotentialField(c) => c.quiet(view),
            Method::Cbf(c) => c.quiet(view),
        }
    }

    fn quiet_accelerating(&self, view: &View<'_>, accel: f64) -> Quiet {
        match self {
            Method::None => Quiet::UntilPerceptionChanges,
            Method::Law(c) => c.quiet_accelerating(view, accel),
            Method::Robust(c) => c.quiet_accelerating(view, accel),
            _ => Quiet::No,
        }
    }

    fn wants_uncertainty(&self) -> bool {
        match self {
            Method::Robust(c) => c.wants_uncertainty(),
            _ => false,
        }
    }

    fn quiet_wants_uncertainty(&self) -> bool {
        match self {
            Method::Robust(c) => c.quiet_wants_uncertainty(),
            _ => false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// While `out_of_reach_for` says so, a pair whose relative
        /// acceleration is any constant vector of length at most the bound —
        /// toward the other vehicle, against the relative velocity, or any
        /// direction — is outside the zone or not closing at every instant.
        #[test]
        fn a_pair_out_of_reach_stays_outside_the_zone_or_opening(
            r in prop::array::uniform3(-400.0f64..400.0),
            v in prop::array::uniform3(-40.0f64..40.0),
            accel in 0.05f64..8.0, zone in 20.0f64..200.0,
            kind in 0u8..3, dir in prop::array::uniform3(-1.0f64..1.0), scale in 0.0f64..1.0,
        ) {
            let (r, v) = (DVec3::from_array(r), DVec3::from_array(v));
            let t_max = out_of_reach_for(r, v, zone, accel);
            prop_assume!(t_max > 0.0);
            let a = match kind {
                0 => -r.normalize_or_zero() * accel,
                1 => -v.normalize_or_zero() * accel,
                _ => DVec3::from_array(dir).normalize_or_zero() * (accel * scale),
            };
            for k in 0..=400 {
                let t = t_max * f64::from(k) / 400.0;
                let (rt, vt) = (r + v * t + a * (0.5 * t * t), v + a * t);
                prop_assert!(
                    rt.length() > zone || rt.dot(vt) >= 0.0,
                    "t {} of {}: d {} r.v {}", t, t_max, rt.length(), rt.dot(vt)
                );
            }
        }
    }

    proptest! {
        /// While `missing_for` says so, a pair whose relative acceleration
        /// is at most the bound — constant toward the other vehicle,
        /// against the relative velocity, across it, or any direction, and
        /// switched to another at a random instant — never passes
        /// `may_threaten` for the sphere it was given (here R + κ·|v|, as
        /// the delay margin grows with the speed).
        #[test]
        fn a_pair_missing_the_sphere_never_threatens_under_bounded_acceleration(
            r in prop::array::uniform3(-300.0f64..300.0),
            v in prop::array::uniform3(-30.0f64..30.0),
            accel in 0.05f64..6.0, radius in 5.0f64..60.0, kappa in 0.0f64..0.5,
            kinds in (0u8..4, 0u8..4), dirs in (prop::array::uniform3(-1.0f64..1.0), prop::array::uniform3(-1.0f64..1.0)),
            scale in 0.0f64..1.0, switch in 0.0f64..1.0,
        ) {
            let (r, v) = (DVec3::from_array(r), DVec3::from_array(v));
            let t_max = missing_for(r, v, accel, |s| radius + kappa * (v.length() + accel * s));
            prop_assume!(t_max > 0.0);
            let pick = |kind: u8, dir: [f64; 3], r: DVec3, v: DVec3| match kind {
                0 => -r.normalize_or_zero() * accel,
                1 => -v.normalize_or_zero() * accel,
                2 => v.cross(r).cross(v).normalize_or_zero() * -accel,
                _ => DVec3::from_array(dir).normalize_or_zero() * (accel * scale),
            };
            let a0 = pick(kinds.0, dirs.0, r, v);
            let t1 = t_max * switch;
            let (r1, v1) = (r + v * t1 + a0 * (0.5 * t1 * t1), v + a0 * t1);
            let a1 = pick(kinds.1, dirs.1, r1, v1);
            for k in 0..=400 {
                let t = t_max * f64::from(k) / 400.0;
                let (rt, vt) = if t <= t1 {
                    (r + v * t + a0 * (0.5 * t * t), v + a0 * t)
                } else {
                    let u = t - t1;
                    (r1 + v1 * u + a1 * (0.5 * u * u), v1 + a1 * u)
                };
                let sphere = radius + kappa * vt.length();
                prop_assert!(
                    !may_threaten(rt, vt, sphere),
                    "t {} of {}: d {} miss {} sphere {}",
                    t, t_max, rt.length(), rt.cross(vt).length() / vt.length(), sphere
                );
            }
        }
    }

    /// The crowd law as one pass over the intruders, as it was written
    /// before its screen moved into the branch-free first pass: the
    /// reference `crowd_avoidance` must equal bit for bit.
    fn crowd_avoidance_one_pass(
        own: &Body,
        intruders: &[Perceived],
        params: &CrowdParams,
    ) -> Avoidance {
        let checked = crowd_robust_law(params).unwrap();
        let cap = Capability {
            max_acceleration: params.max_accel,
            ..Capability::UNLIMITED
        };
        let wide_clearance = params.clearance + params.exit_margin;
        let (mut near_threat, mut inside, mut threatened) = (false, false, false);
        let (mut separation, mut acceleration) = (DVec3::ZERO, DVec3::ZERO);
        let mut best: Option<(f64, DVec3)> = None;
        for p in intruders {
            let b = body(p);
            let r = own.position - b.position;
            let d = r.length();
            let big_r = own.radius + b.radius + params.clearance;
            if params.separation_gain > 0.0 && d < big_r {
                inside = true;
                let dir = if d > 1e-9 {
                    r / d
                } else if own.position.x < b.position.x {
                    -DVec3::X
                } else {
                    DVec3::X
                };
                separation += dir * (params.separation_gain * (big_r - d));
            }
            let v = own.velocity - b.velocity;
            let rv = r.dot(v);
            let d2 = r.length_squared();
            if !(rv < 0.0 && d2 < params.zone * params.zone) {
                continue;
            }
            let candidate = |clearance: f64| {
                let big_r = own.radius + b.radius + clearance;
                d2 <= big_r * big_r
                    || ((d - big_r) * d < params.time_horizon * -rv
                        && r.cross(v).length_squared() < big_r * big_r * v.length_squared())
            };
            if !near_threat && candidate(wide_clearance) {
                near_threat = screen(own, &b, wide_clearance).needs_action();
            }
            if !candidate(params.clearance) {
                continue;
            }
            let threat = screen(own, &b, params.clearance);
            let c = match params.profile {
                crate::scenario::Profile::Paper => {
                    checked.paper().command_screen(own.velocity, &threat)
                }
                crate::scenario::Profile::Robust => {
                    checked
                        .command(own, &b, None, &cap, Memory::default())
                        .command
                }
            };
            if !c.is_active() {
                continue;
            }
            threatened = true;
            let brake_term = if params.radial_gain > 0.0 {
                brake(&threat, params)
            } else {
                DVec3::ZERO
            };
            match params.composition {
                Composition::ThreatSum => acceleration += c.acceleration + brake_term,
                Composition::GreatestThreat => {
                    if best.is_none_or(|(xi, _)| c.threat_state > xi) {
                        best = Some((c.threat_state, c.acceleration + brake_term));
                    }
                }
            }
        }
        if let Some((_, a)) = best {
            acceleration = a;
        }
        Avoidance {
            threatened: threatened || inside,
            near_threat: near_threat || inside,
            acceleration: acceleration + separation,
        }
    }

    proptest! {
        /// The two-pass crowd law (the screen at the wider clearance taken
        /// branch-free for every intruder, the law only over those that
        /// pass it, the robust law stopped where it waits) is the one-pass
        /// law bit for bit: crowds of up to 150 around the own vehicle
        /// (more than two chunks), both rules and both profiles, and exit
        /// margins negative (the wider clearance is then the clearance)
        /// and NaN as well as the default.
        #[test]
        fn the_two_pass_crowd_law_is_the_one_pass_law(
            own_v in prop::array::uniform3(-2.0f64..2.0),
            crowd in prop::collection::vec(
                (prop::array::uniform3(-12.0f64..12.0), prop::array::uniform3(-2.0f64..2.0), 0.5f64..2.0),
                0..150,
            ),
            greatest in any::<bool>(), paper in any::<bool>(),
            margins in prop_oneof![
                Just((0.5, 0.5)),
                (0.0f64..1.5, -1.0f64..1.5),
                (0.0f64..1.0, Just(f64::NAN)),
            ],
        ) {
            let own = Body::new(DVec3::ZERO, DVec3::from_array(own_v), 1.5);
            let intruders: Vec<Perceived> = crowd
                .iter()
                .enumerate()
                .map(|(id, &(p, v, radius))| Perceived {
                    id,
                    position: DVec3::from_array(p),
                    velocity: DVec3::from_array(v),
                    radius,
                    uncertainty: None,
                })
                .collect();
            let mut params = CrowdParams::new(if greatest {
                Composition::GreatestThreat
            } else {
                Composition::ThreatSum
            });
            if paper {
                params.profile = crate::scenario::Profile::Paper;
            }
            (params.clearance, params.exit_margin) = margins;
            let got = crowd_avoidance(&own, &intruders, &params);
            let want = crowd_avoidance_one_pass(&own, &intruders, &params);
            prop_assert_eq!(got.threatened, want.threatened);
            prop_assert_eq!(got.near_threat, want.near_threat);
            prop_assert_eq!(got.acceleration.to_array().map(f64::to_bits), want.acceleration.to_array().map(f64::to_bits));
        }
    }

    #[test]
    fn missing_for_by_hand() {
        // r = (−100, 50, 0), v = (10, 0, 0): |r × v| = 500, |r| = √12500,
        // |v| = 10; the miss 50 m against a sphere of 30 m, 1 m/s² at most.
        // The bound clears the sphere while
        // 500 − s·(√12500 + 15·s + s²/2) > 30·(10 + s), i.e. up to the root
        // of s³/2 + 15·s² + (√12500 + 30)·s = 200: s = 1.2408078 s (the
        // millionth of room for rounding takes 1.9e-6 s off it).
        let abeam = |y: f64, accel: f64| {
            missing_for(
                DVec3::new(-100.0, y, 0.0),
                DVec3::new(10.0, 0.0, 0.0),
                accel,
                |_| 30.0,
            )
        };
        let t = abeam(50.0, 1.0);
        let root = {
            let f = |s: f64| s * s * s / 2.0 + 15.0 * s * s + (12500f64.sqrt() + 30.0) * s - 200.0;
            let (mut lo, mut hi) = (0.0, 2.0);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if f(mid) < 0.0 {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            lo
        };
        assert!((root - 1.2408078).abs() < 1e-6, "{root}");
        assert!(t <= root && t > root - 1e-5, "{t} against {root}");
        // A line through the sphere now (miss 20 m): no time at all; nor
        // without a bound on the acceleration.
        assert_eq!(abeam(20.0, 1.0), 0.0);
        assert_eq!(abeam(50.0, 0.0), 0.0);
    }

    #[test]
    fn out_of_reach_by_hand() {
        // 300 m apart closing head-on at 20 m/s, zone 150, 2 m/s² at most:
        // 150 = 20·t + t², t = −10 + √250 = 5.811 s.
        let t = out_of_reach_for(
            DVec3::new(300.0, 0.0, 0.0),
            DVec3::new(-20.0, 0.0, 0.0),
            150.0,
            2.0,
        );
        assert!((t - (-10.0 + 250f64.sqrt())).abs() < 1e-5, "{t}");
        // Opening at 20 m/s from 50 m, 2 m/s²: |v|² − a·d = 300 > 0, the root
        // 2·300/(2·(60 + √(2800 + 200))) = 2.5404 s.
        let t = out_of_reach_for(
            DVec3::new(50.0, 0.0, 0.0),
            DVec3::new(20.0, 0.0, 0.0),
            150.0,
            2.0,
        );
        assert!(
            (t - 600.0 / (2.0 * (60.0 + 3000f64.sqrt()))).abs() < 1e-5,
            "{t}"
        );
        // Closing inside the zone: no time at all.
        assert_eq!(
            out_of_reach_for(
                DVec3::new(50.0, 0.0, 0.0),
                DVec3::new(-1.0, 0.0, 0.0),
                150.0,
                2.0
            ),
            0.0
        );
    }

    fn view<'a>(p: DVec3, v: DVec3, pref: DVec3, intruders: &'a [Perceived]) -> View<'a> {
        View {
            t: 0.0,
            dt: 0.01,
            index: 0,
            position: p,
            velocity: v,
            radius: 0.5,
            intruders,
            preferred: pref,
            tracking_time: 0.5,
            limits: None,
        }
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
        let (v, act) = velocity_obstacle(p * 10.0, vb, pref, 25.0, 10.0, 20.0);
        assert!(!act);
        assert_eq!(v, pref);
    }

    #[test]
    fn orca_turns_away_head_on() {
        let b = [Perceived {
            id: 1,
            position: DVec3::new(1.0, 100.0, 0.0),
            velocity: DVec3::new(0.0, -10.0, 0.0),
            radius: 0.5,
            uncertainty: None,
        }];
        let o = Orca {
            clearance: 24.0,
            reciprocal: false,
            neighbour_distance: f64::INFINITY,
            time_step: Some(0.5),
            deadband: 1e-3,
            ..Orca::default()
        };
        let v0 = DVec3::new(0.0, 10.0, 0.0);
        let d = o.decide(&view(DVec3::ZERO, v0, v0, &b));
        assert!(d.active);
        match d.demand {
            Demand::Velocity(v) => assert!(v.x < 0.0, "{v}"),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn law_acts_on_the_greatest_threat_and_is_quiet_without_one() {
        let law = LawController::new(Law::new(LawOptions::with_gain(1.0, 5.0)).unwrap());
        let p = |id, y: f64| Perceived {
            id,
            position: DVec3::new(0.0, y, 0.0),
            velocity: DVec3::ZERO,
            radius: 10.0,
            uncertainty: None,
        };
        let intruders = [p(1, 45.0), p(2, -30.0), p(3, 30.0)];
        let v = DVec3::new(0.0, 5.0, 0.0);
        let mut w = view(DVec3::ZERO, v, v, &intruders);
        w.radius = 10.0;
        let d = law.decide(&w);
        assert_eq!(d.target, Some(3));
        assert!(d.active && d.rate > 0.0);
        assert_eq!(law.quiet(&w), Quiet::No);
        let behind = [p(2, -30.0)];
        let w = View {
            intruders: &behind,
            ..w
        };
        assert_eq!(law.decide(&w), Decision::IDLE);
        assert_eq!(law.quiet(&w), Quiet::UntilPerceptionChanges);
    }

    /// The robust law (gain 2, clearance 24 m, τ = 0.1 s, a 150 m zone), a
    /// standing obstacle of radius 0.5 m 90 m along +y, the multirotor's
    /// limits.
    fn waiting_setup() -> (RobustLaw, Perceived, VehicleLimits) {
        let mut options = evade_core::RobustOptions::new(LawOptions::with_gain(2.0, 24.0));
        options.delay_s = 0.1;
        options.law.zone = EvasionZone::Radius(150.0);
        let obstacle = Perceived {
            id: 1,
            position: DVec3::new(0.0, 90.0, 0.0),
            velocity: DVec3::ZERO,
            radius: 0.5,
            uncertainty: None,
        };
        let law = RobustLaw::new(options).unwrap();
        (law, obstacle, crate::Preset::Multirotor.limits())
    }

    #[test]
    fn the_waiting_robust_law_is_quiet_for_half_its_slack() {
        // A standing obstacle (radius 0.5, R = 1 + 24 = 25 m) 90 m ahead
        // of a vehicle at 5 m/s under the multirotor limits, inside a
        // 150 m zone: the robust law waits (t_c = (90 − 25)/5 =
        // 13 s, beyond 1.5·(T + τ)); with
        // the option the controller is quiet for half the slack the law
        // itself reports, without it not at all, and never while engaged.
        let (law, obstacle, limits) = waiting_setup();
        let obstacle = [obstacle];
        let v = DVec3::new(0.0, 5.0, 0.0);
        let w = View {
            limits: Some(&limits),
            ..view(DVec3::ZERO, v, v, &obstacle)
        };
        let mut c = RobustController::new(law);
        assert_eq!(c.decide(&w), Decision::IDLE);
        assert_eq!(c.quiet(&w), Quiet::No);
        c.coast_while_waiting = true;
        let own = Body::new(DVec3::ZERO, v, 0.5);
        let wait = law.command(
            &own,
            &body(&obstacle[0]),
            None,
            &capability(Some(&limits)),
            Memory::default(),
        );
        assert_eq!(wait.time_to_collide, 13.0);
        let slack = 13.0 - 1.5 * (wait.time_needed + 0.1);
        assert!(slack > 0.0, "{slack}");
        assert_eq!(c.quiet(&w), Quiet::For(0.5 * slack));
        c.engaged = Some((1, Memory { engaged: true }));
        assert_eq!(c.quiet(&w), Quiet::No);
    }

    /// Without `coast_while_waiting` the robust law is still quiet where
    /// it can never act along straight lines: an obstacle whose straight
    /// line misses the largest sphere it could aim at without a
    /// covariance (R + v_t·τ ≤ 25 + 5 × 0.1 = 25.5 m) though it is inside
    /// the wide screen (R at the margin's cap and hysteresis on, 37.5 m
    /// at least). While the vehicles accelerate (at most `accel`, the
    /// intruder on its manoeuvre) it is quiet for as long as their lines
    /// keep missing that sphere ([`missing_for`]), inside the zone and
    /// closing. Not with a covariance (the margin could reach the cap),
    /// not inside that sphere, not while engaged.
    #[test]
    fn the_robust_law_is_quiet_where_it_never_acts() {
        let (law, obstacle, limits) = waiting_setup();
        let v = DVec3::new(0.0, 5.0, 0.0);
        let at = |x: f64| Perceived {
            position: DVec3::new(x, 90.0, 0.0),
            ..obstacle
        };
        let wide = [at(30.0)];
        let w = View {
            limits: Some(&limits),
            ..view(DVec3::ZERO, v, v, &wide)
        };
        let mut c = RobustController::new(law);
        assert!(!c.coast_while_waiting);
        let own = Body::new(DVec3::ZERO, v, 0.5);
        assert!(
            c.screened(&w, own).next().is_some(),
            "inside the wide screen"
        );
        assert_eq!(c.decide(&w), Decision::IDLE);
        assert_eq!(c.quiet(&w), Quiet::UntilPerceptionChanges);
        assert!(c.quiet_wants_uncertainty());
        // Accelerating: inside the zone and closing, so only the miss
        // keeps it quiet — 30 m against 25.5 m, about
        // 22.5/(|r| + 26) = 0.19 s at 1 m/s², less at 4 m/s².
        let zone = c.law.options().law.zone.radius(c.reach(w.radius, &wide[0]));
        let (r, rel) = (-wide[0].position, v - wide[0].velocity);
        assert!(r.length() < zone && r.dot(rel) < 0.0);
        assert_eq!(out_of_reach_for(r, rel, zone, 1.0), 0.0);
        let bound = missing_for(r, rel, 1.0, |s| {
            c.largest_aim(&w, &wide[0], rel.length() + s)
        });
        assert!(bound > 0.15 && bound < 0.2, "{bound}");
        assert_eq!(c.quiet_accelerating(&w, 1.0), Quiet::For(bound));
        match c.quiet_accelerating(&w, 4.0) {
            Quiet::For(t) => assert!(t > 0.0 && t < bound, "{t}"),
            q => panic!("{q:?}"),
        }
        // Inside the largest sphere: waiting, not quiet.
        let near = [at(20.0)];
        let w_near = View {
            intruders: &near,
            ..w
        };
        assert_eq!(c.decide(&w_near), Decision::IDLE);
        assert_eq!(c.quiet(&w_near), Quiet::No);
        assert_eq!(c.quiet_accelerating(&w_near, 1.0), Quiet::No);
        // A covariance behind the margin: not judged.
        let tracked = [Perceived {
            uncertainty: Some(crate::control::Uncertainty {
                position: [[4.0, 0.0, 0.0], [0.0, 4.0, 0.0], [0.0, 0.0, 4.0]],
                velocity: [[0.1, 0.0, 0.0], [0.0, 0.1, 0.0], [0.0, 0.0, 0.1]],
                process_noise: 1.0,
            }),
            ..at(30.0)
        }];
        let w_tracked = View {
            intruders: &tracked,
            ..w
        };
        assert_eq!(c.quiet(&w_tracked), Quiet::No);
        assert_eq!(c.quiet_accelerating(&w_tracked, 1.0), Quiet::No);
        c.engaged = Some((1, Memory { engaged: true }));
        assert_eq!(c.quiet(&w), Quiet::No);
        assert_eq!(c.quiet_accelerating(&w, 1.0), Quiet::No);
    }

    /// The slack the watch of adaptive steps may trust (whatever
    /// `coast_while_waiting`): half that of the first plane that shows the
    /// wait, none where the slack can fall fast on straight lines — a
    /// margin from the tracker's covariance (it grows between measurements;
    /// trusted, encounter 3151 of the seed-7 campaign moved by 1.48 m) and
    /// a velocity on the envelope's boundary (trusted there, an onboard
    /// encounter descending at its limit moved by 0.22 m) — and none while
    /// engaged.
    #[test]
    fn the_idle_slack_is_not_trusted_where_the_slack_falls_fast() {
        let (law, obstacle, limits) = waiting_setup();
        assert!(law.options().margin.sigmas > 0.0);
        let v = DVec3::new(0.0, 5.0, 0.0);
        let ideal = [obstacle];
        let w = View {
            limits: Some(&limits),
            ..view(DVec3::ZERO, v, v, &ideal)
        };
        let mut c = RobustController::new(law);
        let own = Body::new(DVec3::ZERO, v, 0.5);
        let cap = capability(Some(&limits));
        let first = law.command_or_wait(&own, &body(&obstacle), None, &cap, Memory::default());
        let full = law.command(&own, &body(&obstacle), None, &cap, Memory::default());
        let s = law.slack(&first).unwrap();
        assert!(s > 0.0 && s <= law.slack(&full).unwrap());
        assert_eq!(c.idle_slack(&w), 0.5 * s);
        // With a covariance behind the margin: no judgement.
        let tracked = [Perceived {
            uncertainty: Some(crate::control::Uncertainty {
                position: [[4.0, 0.0, 0.0], [0.0, 4.0, 0.0], [0.0, 0.0, 4.0]],
                velocity: [[0.1, 0.0, 0.0], [0.0, 0.1, 0.0], [0.0, 0.0, 0.1]],
                process_noise: 1.0,
            }),
            ..obstacle
        }];
        let tracked_view = View {
            intruders: &tracked,
            ..w
        };
        assert_eq!(c.decide(&tracked_view), Decision::IDLE);
        assert_eq!(c.idle_slack(&tracked_view), 0.0);
        // Descending at the envelope's descent rate onto an obstacle on its
        // line: waiting, but no judgement either.
        let descending = DVec3::new(0.0, 5.0, -limits.max_descent_rate);
        let below = [Perceived {
            position: descending * 18.0,
            ..obstacle
        }];
        let on_boundary = View {
            velocity: descending,
            preferred: descending,
            intruders: &below,
            ..w
        };
        let own_descending = Body::new(DVec3::ZERO, descending, 0.5);
        let waits = law.command_or_wait(
            &own_descending,
            &body(&below[0]),
            None,
            &cap,
            Memory::default(),
        );
        assert!(law.slack(&waits).is_some_and(|s| s > 0.0), "{waits:?}");
        assert_eq!(c.idle_slack(&on_boundary), 0.0);
        // Nothing perceived: never acts.
        let alone = View {
            intruders: &[],
            ..w
        };
        assert_eq!(c.idle_slack(&alone), f64::INFINITY);
        c.engaged = Some((1, Memory { engaged: true }));
        assert_eq!(c.idle_slack(&w), 0.0);
    }

    /// Where a vehicle accelerates, the judgement is the law's wait on
    /// every intruder: one that a straight line leaves out (behind, or
    /// missing every sphere the law could aim at) could turn into a threat,
    /// so it gives no slack instead of none to wait for.
    #[test]
    fn the_accelerating_judgement_leaves_no_intruder_out_for_its_straight_line() {
        let (law, obstacle, limits) = waiting_setup();
        let v = DVec3::new(0.0, 5.0, 0.0);
        let c = RobustController::new(law);
        let waiting = [obstacle];
        let w = View {
            limits: Some(&limits),
            ..view(DVec3::ZERO, v, v, &waiting)
        };
        // Waiting on the obstacle ahead: the same judgement both ways.
        let s = c.idle_slack(&w);
        assert!(s > 0.0 && s.is_finite(), "{s}");
        assert_eq!(c.idle_slack_accelerating(&w), s);
        // Behind the vehicle (receding), and abeam 60 m off its line
        // (beyond R·(1 + margin cap)·(1 + hysteresis)): along straight lines
        // the law never acts on them; accelerating, no judgement.
        for position in [DVec3::new(0.0, -90.0, 0.0), DVec3::new(60.0, 90.0, 0.0)] {
            let other = [Perceived {
                position,
                ..obstacle
            }];
            let w = View {
                intruders: &other,
                ..w
            };
            assert_eq!(c.idle_slack(&w), f64::INFINITY, "{position}");
            assert_eq!(c.idle_slack_accelerating(&w), 0.0, "{position}");
            // With the waiting one too: its slack along straight lines.
            let both = [
                obstacle,
                Perceived {
                    id: 2,
                    position,
                    ..obstacle
                },
            ];
            let w = View {
                intruders: &both,
                ..w
            };
            assert_eq!(c.idle_slack(&w), s, "{position}");
            assert_eq!(c.idle_slack_accelerating(&w), 0.0, "{position}");
        }
        // Nothing perceived: never acts, accelerating or not.
        let alone = View {
            intruders: &[],
            ..w
        };
        assert_eq!(c.idle_slack_accelerating(&alone), f64::INFINITY);
    }
}
