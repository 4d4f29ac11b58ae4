//! Onboard sensing: a range/bearing/elevation sensor (a radar or lidar) per
//! vehicle, and a track per intruder, so the law runs on estimates.
//!
//! Every `period_s` the sensor looks at each other vehicle. It detects one
//! that is within `range_m` and inside the field of view, a cone of half-angle
//! `fov_half_angle_deg` about the own velocity (the last non-zero velocity when
//! hovering). A detection is lost with probability `dropout`; otherwise it
//! gives a measurement ([`Measurement`]) with Gaussian noise on range,
//! bearing and elevation, delivered `latency_s` later to the intruder's
//! [`Tracker`]. A track that has had no measurement for `track_timeout_s` is
//! dropped. The law uses the track's estimate extrapolated to the time it is
//! evaluated.
//!
//! Two special cases, both without any filter:
//! - *exact* sensing (all three noise deviations 0): each delivered detection
//!   is the true relative position and velocity at the time it was taken,
//!   extrapolated at constant intruder velocity;
//! - *ideal* sensing (exact, no latency, no dropout): the law sees the true
//!   state of every intruder inside range and field of view at the very
//!   instant (and RK4 stage) it is evaluated, so a run with an ideal sensor
//!   whose range and field of view cover the encounter is bit-identical to
//!   one without a sensor.
//!
//! Noise is drawn from the vehicle's own stream ([`Rng::stream`]) of the
//! scenario's seed: runs are reproducible.

use crate::rng::Rng;
use crate::tracker::{spherical, Estimate, Measurement, TrackStatus, Tracker, TrackerConfig};
use evade_core::{Body, DVec3};
use std::collections::VecDeque;

/// The sensor of one vehicle and the tuning of its trackers (SI units;
/// angles in degrees, as in the scenario file).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorSpec {
    /// Detection range, m (> 0; may be +∞).
    pub range_m: f64,
    /// Half-angle of the field-of-view cone about the own velocity, degrees,
    /// in (0, 180]; 180 sees all around.
    pub fov_half_angle_deg: f64,
    /// Standard deviation of the range noise, m (≥ 0).
    pub range_std: f64,
    /// Standard deviation of the bearing noise, degrees (≥ 0).
    pub bearing_std_deg: f64,
    /// Standard deviation of the elevation noise, degrees (≥ 0).
    pub elevation_std_deg: f64,
    /// Probability that a detection is lost, in [0, 1).
    pub dropout: f64,
    /// Delay between a measurement and its arrival at the tracker, s (≥ 0;
    /// rounded to whole steps).
    pub latency_s: f64,
    /// Measurement period, s (≥ dt; rounded to whole steps).
    pub period_s: f64,
    /// Tracker: spectral density of the intruder's acceleration noise,
    /// m²/s³ (≥ 0).
    pub process_noise: f64,
    /// Tracker: standard deviation of a new track's relative velocity per
    /// axis, m/s (> 0).
    pub initial_velocity_std: f64,
    /// A track with no measurement for this long is dropped, s (> 0).
    pub track_timeout_s: f64,
    /// Track confirmation: a track is handed to the law only once the
    /// standard deviation of its relative-velocity estimate (largest axis, at
    /// its last update) is at most this, m/s (> 0). A new track starts with a
    /// zero velocity of σ `initial_velocity_std`, so without confirmation its
    /// first estimates make the law act on noise. +∞ (default): at once.
    pub confirm_velocity_std: f64,
}

impl Default for SensorSpec {
    /// An ideal sensor that sees everything: infinite range, all around, no
    /// noise, no dropout, no latency, 20 Hz; tracker q = 1 m²/s³, initial
    /// velocity σ 30 m/s, timeout 2 s.
    fn default() -> Self {
        Self {
            range_m: f64::INFINITY,
            fov_half_angle_deg: 180.0,
            range_std: 0.0,
            bearing_std_deg: 0.0,
            elevation_std_deg: 0.0,
            dropout: 0.0,
            latency_s: 0.0,
            period_s: 0.05,
            process_noise: 1.0,
            initial_velocity_std: 30.0,
            track_timeout_s: 2.0,
            confirm_velocity_std: f64::INFINITY,
        }
    }
}

impl SensorSpec {
    /// No measurement noise: tracks are the truth at the measurement time.
    pub fn is_exact(&self) -> bool {
        self.range_std == 0.0 && self.bearing_std_deg == 0.0 && self.elevation_std_deg == 0.0
    }

    /// Exact, no latency, no dropout: the law sees the true state (within
    /// range and field of view) at the instant it is evaluated.
    pub fn is_ideal(&self) -> bool {
        self.is_exact() && self.latency_s == 0.0 && self.dropout == 0.0
    }

    /// Checks every value's domain; the error names the field.
    pub fn validate(&self) -> Result<(), (&'static str, String)> {
        let check = |name: &'static str, ok: bool, what: &str, x: f64| {
            if ok {
                Ok(())
            } else {
                Err((name, format!("{what}, found {x}")))
            }
        };
        check(
            "range",
            self.range_m > 0.0,
            "must be positive",
            self.range_m,
        )?;
        check(
            "fov_half_angle_deg",
            self.fov_half_angle_deg > 0.0 && self.fov_half_angle_deg <= 180.0,
            "must be in (0, 180] degrees",
            self.fov_half_angle_deg,
        )?;
        for (name, x) in [
            ("range_std", self.range_std),
            ("bearing_std_deg", self.bearing_std_deg),
            ("elevation_std_deg", self.elevation_std_deg),
            ("latency", self.latency_s),
            ("process_noise", self.process_noise),
        ] {
            check(
                name,
                x.is_finite() && x >= 0.0,
                "must be a non-negative finite number",
                x,
            )?;
        }
        let zeros = [self.range_std, self.bearing_std_deg, self.elevation_std_deg]
            .iter()
            .filter(|x| **x == 0.0)
            .count();
        check(
            "range_std",
            zeros == 0 || zeros == 3,
            "the three noise deviations (range_std, bearing_std_deg, elevation_std_deg) must all be positive, or all 0 for exact sensing",
            self.range_std,
        )?;
        check(
            "dropout",
            (0.0..1.0).contains(&self.dropout),
            "must be in [0, 1)",
            self.dropout,
        )?;
        check(
            "period",
            self.period_s.is_finite() && self.period_s > 0.0,
            "must be a positive finite number",
            self.period_s,
        )?;
        check(
            "initial_velocity_std",
            self.initial_velocity_std.is_finite() && self.initial_velocity_std > 0.0,
            "must be a positive finite number",
            self.initial_velocity_std,
        )?;
        check(
            "track_timeout",
            self.track_timeout_s > 0.0,
            "must be positive",
            self.track_timeout_s,
        )?;
        check(
            "confirm_velocity_std",
            self.confirm_velocity_std > 0.0,
            "must be positive (inf: no confirmation)",
            self.confirm_velocity_std,
        )?;
        Ok(())
    }

    /// True when an intruder at line of sight `los` (p_B − p_A) is inside the
    /// range and the cone of half-angle `fov_half_angle_deg` about `axis` (a
    /// unit vector).
    pub fn detects(&self, los: DVec3, axis: DVec3) -> bool {
        self.detects_along(los, || axis)
    }

    /// [`SensorSpec::detects`] with the axis computed only where the field
    /// of view is a cone, and no root well inside the range all around:
    /// |los|² < range²·(1 − 10⁻¹²) makes the rounded |los| at most the
    /// range (the rounding of the square, the product and the root is far
    /// below 10⁻¹²).
    #[inline]
    fn detects_along(&self, los: DVec3, axis: impl FnOnce() -> DVec3) -> bool {
        let all_around = self.fov_half_angle_deg >= 180.0;
        if all_around && los.length_squared() < self.range_m * self.range_m * (1.0 - 1e-12) {
            return true;
        }
        let d = los.length();
        if !(d <= self.range_m) {
            return false;
        }
        if all_around {
            return true;
        }
        los.dot(axis()) >= d * libm::cos(self.fov_half_angle_deg.to_radians())
    }

    fn tracker_config(&self) -> TrackerConfig {
        TrackerConfig {
            range_std: self.range_std,
            bearing_std: self.bearing_std_deg.to_radians(),
            elevation_std: self.elevation_std_deg.to_radians(),
            process_noise: self.process_noise,
            initial_velocity_std: self.initial_velocity_std,
        }
    }
}

/// The state of one intruder as the own vehicle knows it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackSnapshot {
    /// Status of the last measurement processed (or `Empty`).
    pub status: TrackStatus,
    /// Estimated r = p_A − p_B (the model's sign), m; `None` without a track.
    pub relative_position: Option<DVec3>,
    /// Estimated v = v_A − v_B, m/s.
    pub relative_velocity: Option<DVec3>,
    /// Standard deviation of the position estimate, m (0 for exact sensing).
    pub position_std: f64,
}

#[derive(Clone, Copy, Debug)]
struct ExactState {
    t: f64,
    los: DVec3,
    rate: DVec3,
    own_position: DVec3,
    own_velocity: DVec3,
}

#[derive(Clone, Debug)]
enum Track {
    Filter(Box<Tracker>),
    Exact(Option<ExactState>),
}

#[derive(Clone, Copy, Debug)]
enum Packet {
    Spherical(Measurement),
    Exact(ExactState),
}

/// The sensor, delay line and tracks of one vehicle during a run.
#[derive(Clone, Debug)]
pub struct Onboard {
    spec: SensorSpec,
    own: usize,
    rng: Rng,
    every: u64,
    latency_steps: u64,
    queue: VecDeque<(u64, usize, Packet)>,
    tracks: Vec<Track>,
    axis: DVec3,
    /// Detections made so far (before dropout).
    pub detections: u64,
    /// Measurements lost to dropout so far.
    pub dropped: u64,
}

fn unit_or(v: DVec3, fallback: DVec3) -> DVec3 {
    let l = v.length();
    if l > 1e-9 && l.is_finite() {
        v / l
    } else {
        fallback
    }
}

impl Onboard {
    /// The sensing of vehicle `own` of `n`, with noise stream `rng`, at step
    /// `dt`; `initial_velocity` gives the first field-of-view axis.
    pub fn new(
        spec: SensorSpec,
        own: usize,
        n: usize,
        rng: Rng,
        dt: f64,
        initial_velocity: DVec3,
    ) -> Self {
        let track = if spec.is_exact() {
            Track::Exact(None)
        } else {
            Track::Filter(Box::new(Tracker::new(spec.tracker_config())))
        };
        Self {
            spec,
            own,
            rng,
            every: ((spec.period_s / dt).round() as u64).max(1),
            latency_steps: (spec.latency_s / dt).round() as u64,
            queue: VecDeque::new(),
            tracks: vec![track; n],
            axis: unit_or(initial_velocity, DVec3::Y),
            detections: 0,
            dropped: 0,
        }
    }

    /// Replaces the noise stream (e.g. one stream per measurement instant,
    /// so that runs flown differently still draw the same noise at the same
    /// instant: common random numbers across compared controllers).
    pub fn set_rng(&mut self, rng: Rng) {
        self.rng = rng;
    }

    /// True while some track is held (a filter that has been initialised,
    /// or an exact state), or a packet is on its way.
    pub fn has_tracks(&self) -> bool {
        !self.queue.is_empty()
            || self.tracks.iter().any(|t| match t {
                Track::Filter(f) => f.is_initialised(),
                Track::Exact(e) => e.is_some(),
            })
    }

    /// The sensor's configuration.
    pub fn spec(&self) -> &SensorSpec {
        &self.spec
    }

    /// The field-of-view axis for own velocity `v`.
    pub fn axis_for(&self, v: DVec3) -> DVec3 {
        unit_or(v, self.axis)
    }

    /// Measures (on the sensor's schedule), delivers what is due and drops
    /// stale tracks, at step `step` and time `t` with the true `bodies`.
    pub fn sense(&mut self, step: u64, t: f64, bodies: &[Body]) {
        let own = bodies[self.own];
        self.axis = self.axis_for(own.velocity);
        if self.spec.is_ideal() {
            return;
        }
        if step % self.every == 0 {
            for (j, b) in bodies.iter().enumerate() {
                if j == self.own {
                    continue;
                }
                let los = b.position - own.position;
                if !self.spec.detects(los, self.axis) {
                    continue;
                }
                self.detections += 1;
                if self.spec.dropout > 0.0 && self.rng.uniform() < self.spec.dropout {
                    self.dropped += 1;
                    continue;
                }
                let packet = if self.spec.is_exact() {
                    Packet::Exact(ExactState {
                        t,
                        los,
                        rate: b.velocity - own.velocity,
                        own_position: own.position,
                        own_velocity: own.velocity,
                    })
                } else {
                    let (r, be, el) = spherical(los);
                    Packet::Spherical(Measurement {
                        t,
                        range: r + self.rng.gaussian(self.spec.range_std),
                        bearing: be + self.rng.gaussian(self.spec.bearing_std_deg.to_radians()),
                        elevation: el + self.rng.gaussian(self.spec.elevation_std_deg.to_radians()),
                        own_position: own.position,
                        own_velocity: own.velocity,
                    })
                };
                self.queue.push_back((step + self.latency_steps, j, packet));
            }
        }
        while let Some(&(due, j, packet)) = self.queue.front() {
            if due > step {
                break;
            }
            self.queue.pop_front();
            match (&mut self.tracks[j], packet) {
                (Track::Filter(f), Packet::Spherical(z)) => {
                    f.update(&z);
                }
                (Track::Exact(e), Packet::Exact(s)) => *e = Some(s),
                _ => {}
            }
        }
        for tr in &mut self.tracks {
            match tr {
                Track::Filter(f) => {
                    if f.last_update()
                        .is_some_and(|u| t - u > self.spec.track_timeout_s)
                    {
                        f.reset();
                    }
                }
                Track::Exact(e) => {
                    if e.is_some_and(|s| t - s.t > self.spec.track_timeout_s) {
                        *e = None;
                    }
                }
            }
        }
    }

    /// The intruder `j` as the law sees it at time `t` from `own` (the own
    /// state at that instant, e.g. an RK4 stage), given its true state
    /// `truth` (used only by ideal sensing); `None` when it is not seen.
    /// Never returns a non-finite body.
    pub fn perceive(&self, j: usize, t: f64, own: &Body, truth: &Body) -> Option<Body> {
        let (los, rate) = if self.spec.is_ideal() {
            let los = truth.position - own.position;
            if !self.spec.detects_along(los, || self.axis_for(own.velocity)) {
                return None;
            }
            return Some(*truth);
        } else {
            match &self.tracks[j] {
                Track::Filter(f) => {
                    // Not yet confirmed: the law does not see it.
                    if !(f.velocity_std()? <= self.spec.confirm_velocity_std) {
                        return None;
                    }
                    f.estimate_mean(t, own.position, own.velocity)?
                }
                Track::Exact(e) => {
                    let s = (*e)?;
                    let dt = t - s.t;
                    let p_b = s.own_position + s.los + (s.own_velocity + s.rate) * dt;
                    let v_b = s.own_velocity + s.rate;
                    (p_b - own.position, v_b - own.velocity)
                }
            }
        };
        let body = Body::new(own.position + los, own.velocity + rate, truth.radius);
        body.is_valid().then_some(body)
    }

    /// The filter's estimate of intruder `j` at `t` from `own`, for
    /// consistency checks; `None` for exact sensing or without a track.
    pub fn estimate(&self, j: usize, t: f64, own: &Body) -> Option<Estimate> {
        match &self.tracks[j] {
            Track::Filter(f) => f.estimate(t, own.position, own.velocity),
            Track::Exact(_) => None,
        }
    }

    /// The uncertainty of the filter's estimate of intruder `j` at `t`
    /// (that of [`Onboard::estimate`], bit for bit, without the rest of
    /// it); `None` for exact sensing or without a track.
    pub fn uncertainty(&self, j: usize, t: f64) -> Option<crate::control::Uncertainty> {
        let mut u = None;
        self.uncertainty_into(j, t, &mut u);
        u
    }

    /// [`Onboard::uncertainty`] written into `slot`, over the one there
    /// ([`crate::tracker::Tracker::uncertainty_into`]).
    pub fn uncertainty_into(
        &self,
        j: usize,
        t: f64,
        slot: &mut Option<crate::control::Uncertainty>,
    ) {
        match &self.tracks[j] {
            Track::Filter(f) => f.uncertainty_into(t, slot),
            Track::Exact(_) => *slot = None,
        }
    }

    /// What the own vehicle knows of intruder `j` at `t` (for the recorder).
    pub fn snapshot(&self, j: usize, t: f64, own: &Body, truth: &Body) -> TrackSnapshot {
        let (status, std) = match &self.tracks[j] {
            Track::Filter(f) => (
                f.status,
                self.estimate(j, t, own)
                    .map(|e| e.position_std())
                    .unwrap_or(f64::INFINITY),
            ),
            Track::Exact(e) => (
                if e.is_some() || self.spec.is_ideal() {
                    TrackStatus::Updated
                } else {
                    TrackStatus::Empty
                },
                0.0,
            ),
        };
        let seen = self.perceive(j, t, own, truth);
        TrackSnapshot {
            status: if seen.is_none() && self.spec.is_ideal() {
                TrackStatus::Empty
            } else {
                status
            },
            relative_position: seen.map(|b| own.position - b.position),
            relative_velocity: seen.map(|b| own.velocity - b.velocity),
            position_std: if seen.is_some() { std } else { f64::INFINITY },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The detection test with its root, as written before the shortcut.
    fn detects_with_root(spec: &SensorSpec, los: DVec3, axis: DVec3) -> bool {
        let d = los.length();
        if !(d <= spec.range_m) {
            return false;
        }
        if spec.fov_half_angle_deg >= 180.0 {
            return true;
        }
        los.dot(axis) >= d * libm::cos(spec.fov_half_angle_deg.to_radians())
    }

    proptest! {
        /// The detection without a root well inside the range is the test
        /// with it, at lengths within a few ulps of the range and far from
        /// it, ranges 0, finite and ∞, all around and in a cone.
        #[test]
        fn detection_without_a_root_is_the_detection(
            range in prop_oneof![Just(0.0), Just(f64::INFINITY), 1e-3..1e6f64],
            ulps in -8i64..8,
            scale in prop_oneof![Just(1.0), 0.0..2.0f64],
            dir in proptest::array::uniform3(-1.0..1.0f64),
            fov in prop_oneof![Just(180.0), Just(200.0), 1.0..179.0f64],
        ) {
            let unit = DVec3::from_array(dir).normalize_or(DVec3::X);
            let length = if range.is_finite() {
                let at = range * scale;
                f64::from_bits((at.to_bits() as i64 + ulps).max(0) as u64)
            } else {
                1e300 * scale
            };
            let los = unit * length;
            let spec = SensorSpec { range_m: range, fov_half_angle_deg: fov, ..SensorSpec::default() };
            prop_assert_eq!(spec.detects(los, DVec3::Y), detects_with_root(&spec, los, DVec3::Y));
        }
    }
}
