//! The companion's state machine, free of any I/O: messages in (with their
//! arrival time), a tick at the law's rate out (the messages to send and the
//! decision record). The run loop ([`crate::run()`]) feeds it from the link and
//! the wall clock; tests can feed it any clock.
//!
//! # Inputs
//! - The vehicle is the first system whose autopilot component sends a
//!   HEARTBEAT with autopilot ArduPilot or PX4 (or `target_system`). Its
//!   HEARTBEAT gives the mode and the armed flag; GLOBAL_POSITION_INT the
//!   own position (the first fix is the origin of the local ENU frame) and
//!   velocity; LOCAL_POSITION_NED, when present, a finer velocity; ATTITUDE
//!   the rotation of body-frame obstacle measurements.
//! - Traffic: ADSB_VEHICLE (cooperative) is held as reported — its own GNSS
//!   position and velocity, timestamped at arrival less its
//!   time-since-last-communication, extrapolated at constant velocity. An
//!   estimator on converted range and bearing would throw the reported
//!   velocity away and start from an unknown one. OBSTACLE_DISTANCE_3D (a
//!   non-cooperative sensor; frames MAV_FRAME_LOCAL_OFFSET_NED or
//!   MAV_FRAME_BODY_FRD) goes through `evade_sim::tracker::Tracker`, the
//!   simulator's constant-velocity EKF on range, bearing and elevation, one per
//!   obstacle id, with the measurement's own timestamp, and is handed to the law
//!   once its velocity σ is at most `confirm_velocity_std_mps`.
//! - Timestamps: the autopilot's `time_boot_ms` is mapped to the companion's
//!   clock by the smallest (arrival − boot time) of the last 64 messages (the
//!   least-delayed one), reset when the boot time jumps back (a reboot).
//!
//! # What is ignored, and counted
//! Messages of other systems (traffic too, unless `traffic_from_any_system`);
//! a frame whose sequence number repeats one already seen from its sender
//! (a duplicate) or lies behind the newest one (late: older information —
//! for ADS-B, whose payload carries no time, the only way to tell); a
//! position or attitude whose `time_boot_ms` is not newer than the last;
//! out-of-range values (latitude beyond ±90°, NaN); ADS-B without valid
//! coordinates, altitude, heading and velocity; obstacles in an unsupported
//! frame. Sequence gaps are counted as lost frames.
//!
//! # Phases (tracking → avoidance → tracking)
//! - `monitoring`: the law runs on every fresh track. When it acts, the
//!   vehicle is armed and in a mode the companion may take over from
//!   ([`crate::modes::may_engage_from`]), the mode is remembered and the
//!   vehicle asked to switch to its guided mode: at once for ArduPilot
//!   (GUIDED); for PX4 after `offboard_warmup_s` of setpoints, as OFFBOARD
//!   requires. STATUSTEXT "evade: avoiding …".
//! - `engaging` → `avoiding` when the HEARTBEAT shows the guided mode; a
//!   SET_POSITION_TARGET_LOCAL_NED (velocity and acceleration) every period.
//!   While the law is idle the setpoint holds the current velocity.
//! - Recovery criterion: the law idle for every intruder and every intruder
//!   outside the zone, diverging, or passing at least the radius the law
//!   would aim at meeting it afresh (R + m) plus the recovery margin away
//!   ([`crate::law::is_clear`]), continuously for `recovery_s`. Then
//!   `restoring`: the remembered mode is requested (setpoints continue until the
//!   HEARTBEAT shows it), and back to `monitoring`. STATUSTEXT "evade:
//!   avoidance ended …".
//! - A mode the companion did not ask for (the pilot, the autopilot's own
//!   failsafe or its own avoidance), or the vehicle disarming, ends the
//!   episode at once: no more
//!   setpoints, no mode is restored, STATUSTEXT, and `standby` — no new
//!   engagement until the law has been idle for `recovery_s`.
//! - Mode requests are repeated every `mode_retry_s`, at most
//!   `mode_attempts` times; a vehicle whose HEARTBEAT, a retry interval after
//!   the last request, still shows another mode ends in `standby` (with its
//!   HEARTBEATs lost the request stands up to three stale time-outs longer:
//!   the switch may have happened).
//!
//! # Fail-safes
//! - Own state older than `stale_timeout_s`: the law is not run, no setpoint
//!   is sent, STATUSTEXT once.
//! - A track older than `stale_timeout_s` leaves the law's input (it gives no
//!   command); STATUSTEXT once when it was inside the zone. While avoiding,
//!   the setpoint then holds the velocity, and the recovery criterion is
//!   judged on the tracks still fresh.
//! - Link loss: no message from the vehicle for `stale_timeout_s` during an
//!   episode → `link-lost`: nothing more is commanded (no setpoint, no mode
//!   request), so the autopilot's own failsafe acts (ArduCopter: the GUIDED
//!   velocity time-out stops the vehicle; PX4: the offboard-loss failsafe,
//!   COM_OF_LOSS_T then COM_OBL_RC_ACT). When the link returns with the
//!   vehicle still in its guided mode the episode continues; in any other mode
//!   it ends as above (`standby`).
//! - Nothing a message carries can panic the companion: every field is
//!   checked, every output is finite.

use std::collections::{BTreeMap, HashMap, VecDeque};

use evade_core::{Body, Covariance, DVec3, Memory};
use evade_sim::tracker::{spherical, Measurement, TrackStatus, Tracker, TrackerConfig};
use evade_sim::Preset;
use mavlink::dialects::ardupilotmega::{
    AdsbFlags, MavAutopilot, MavFrame, MavMessage, MavModeFlag, MavResult, MavSeverity, MavState,
    MavType, PositionTargetTypemask, HEARTBEAT_DATA, SET_POSITION_TARGET_LOCAL_NED_DATA,
    STATUSTEXT_DATA,
};
use mavlink::MavHeader;
use serde::{Deserialize, Serialize};

use crate::error::Error;
use crate::geo::{enu_to_ned, ned_to_enu, Geodetic, LocalFrame};
use crate::law::{self, LawSettings, Profile};
use crate::log::{
    law_record, setpoint_record, v3, BodyRecord, DecisionRecord, EventRecord, IntruderRecord,
};
use crate::modes::{self, Airframe, Autopilot, ModeMessage};

/// MAVLink component id of the autopilot (MAV_COMP_ID_AUTOPILOT1).
pub const AUTOPILOT_COMPONENT: u8 = 1;
/// MAVLink component id of an onboard computer (MAV_COMP_ID_ONBOARD_COMPUTER).
pub const ONBOARD_COMPUTER_COMPONENT: u8 = 191;

/// The non-cooperative sensor's noise and the tracker's tuning.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ObstacleConfig {
    /// Range noise σ, m (> 0). Typical 1.
    pub range_std_m: f64,
    /// Bearing noise σ, degrees (> 0). Typical 1.
    pub bearing_std_deg: f64,
    /// Elevation noise σ, degrees (> 0). Typical 1.
    pub elevation_std_deg: f64,
    /// Spectral density of the intruder's acceleration noise, m²/s³ (≥ 0).
    pub process_noise: f64,
    /// Initial relative-velocity σ of a new track per axis, m/s (> 0).
    pub initial_velocity_std_mps: f64,
    /// A track is handed to the law once its velocity σ is at most this, m/s.
    pub confirm_velocity_std_mps: f64,
}

impl Default for ObstacleConfig {
    fn default() -> Self {
        Self {
            range_std_m: 1.0,
            bearing_std_deg: 1.0,
            elevation_std_deg: 1.0,
            process_noise: 1.0,
            initial_velocity_std_mps: 30.0,
            confirm_velocity_std_mps: 2.0,
        }
    }
}

/// The companion's configuration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Config {
    /// The law's settings (R, margin, zone, gain, limits, actuation, period).
    pub law: LawSettings,
    /// The law's rate, Hz (also the setpoint rate). Default 20.
    pub rate_hz: f64,
    /// The autopilot family; `None`: from the vehicle's HEARTBEAT.
    pub autopilot: Option<Autopilot>,
    /// Own state or traffic older than this is stale; no message from the
    /// vehicle for this long is a lost link, s. Default 1.5.
    pub stale_timeout_s: f64,
    /// Time the recovery criterion must hold before the mode is restored, s.
    /// Default 2.
    pub recovery_s: f64,
    /// PX4: time setpoints stream before OFFBOARD is requested, s. Default 0.3
    /// (six setpoints at 20 Hz; PX4 asks for a stream above 2 Hz).
    pub offboard_warmup_s: f64,
    /// How modes are requested.
    pub mode_message: ModeMessage,
    /// Time between repeated mode requests, s. Default 0.5.
    pub mode_retry_s: f64,
    /// Mode requests before giving up. Default 6.
    pub mode_attempts: u32,
    /// The vehicle's system id; `None`: the first autopilot heard.
    pub target_system: Option<u8>,
    /// The companion's system id; `None`: the vehicle's.
    pub system_id: Option<u8>,
    /// The companion's component id. Default 191 (onboard computer).
    pub component_id: u8,
    /// Accept traffic messages from other systems (e.g. an ADS-B receiver
    /// with a system id of its own).
    pub traffic_from_any_system: bool,
    /// The own vehicle's ICAO address: its own ADS-B reports (a receiver
    /// hearing the vehicle's transponder) are not traffic.
    pub own_icao: Option<u32>,
    /// The non-cooperative sensor and its tracker.
    pub obstacle: ObstacleConfig,
}

impl Config {
    /// The defaults for `preset` and protected radius R: the robust
    /// profile, margin 5 m, gain 5, zone max(2·(R + margin), 5 s at twice
    /// the preset's maximum speed), response time 0.5 s, rate 20 Hz, stale
    /// time-out 1.5 s, recovery 2 s.
    pub fn new(preset: Preset, protected_radius_m: f64) -> Self {
        let margin_m = 5.0;
        let limits = preset.limits();
        let rate_hz = 20.0;
        Self {
            law: LawSettings {
                protected_radius_m,
                margin_m,
                zone_radius_m: default_zone_radius_m(preset, protected_radius_m, margin_m),
                gain: 5.0,
                recovery_margin_m: 5.0,
                limits,
                actuation: preset.actuation(),
                period_s: 1.0 / rate_hz,
                profile: Profile::Robust,
                response_time_s: 0.5,
            },
            rate_hz,
            autopilot: None,
            stale_timeout_s: 1.5,
            recovery_s: 2.0,
            offboard_warmup_s: 0.3,
            mode_message: ModeMessage::CommandLong,
            mode_retry_s: 0.5,
            mode_attempts: 6,
            target_system: None,
            system_id: None,
            component_id: ONBOARD_COMPUTER_COMPONENT,
            traffic_from_any_system: false,
            own_icao: None,
            obstacle: ObstacleConfig::default(),
        }
    }

    /// The configuration with the law's period set from the rate,
    /// T = 1/rate (the two cannot disagree).
    pub fn normalized(mut self) -> Self {
        self.law.period_s = 1.0 / self.rate_hz;
        self
    }

    /// Checks every option; the error names it.
    pub fn validate(&self) -> Result<(), Error> {
        let bad = |option: &'static str, why: &str, x: f64| {
            Err(Error::BadOption {
                option,
                why: format!("{why}, found {x}"),
            })
        };
        let positive = |x: f64| x.is_finite() && x > 0.0;
        let non_negative = |x: f64| x.is_finite() && x >= 0.0;
        let l = &self.law;
        if !positive(l.protected_radius_m) {
            return bad(
                "--protected-radius",
                "must be a positive number of metres",
                l.protected_radius_m,
            );
        }
        if !non_negative(l.margin_m) {
            return bad(
                "--margin",
                "must be a non-negative number of metres",
                l.margin_m,
            );
        }
        if !(positive(l.zone_radius_m) && l.zone_radius_m > l.law_radius_m()) {
            return bad(
                "--zone-radius",
                "must exceed the protected radius plus the margin",
                l.zone_radius_m,
            );
        }
        if !positive(l.gain) {
            return bad("--gain", "must be positive", l.gain);
        }
        if !non_negative(l.recovery_margin_m) {
            return bad(
                "--recovery-margin",
                "must be non-negative",
                l.recovery_margin_m,
            );
        }
        if !non_negative(l.response_time_s) {
            return bad(
                "--response-time",
                "must be a non-negative number of seconds",
                l.response_time_s,
            );
        }
        if !(positive(self.rate_hz) && self.rate_hz <= 1000.0) {
            return bad("--rate", "must be in (0, 1000] Hz", self.rate_hz);
        }
        if !positive(self.stale_timeout_s) {
            return bad(
                "--stale-timeout",
                "must be a positive number of seconds",
                self.stale_timeout_s,
            );
        }
        if !non_negative(self.recovery_s) {
            return bad("--recovery-time", "must be non-negative", self.recovery_s);
        }
        if !non_negative(self.offboard_warmup_s) {
            return bad(
                "--offboard-warmup",
                "must be non-negative",
                self.offboard_warmup_s,
            );
        }
        if !positive(self.mode_retry_s) {
            return bad("--mode-retry", "must be positive", self.mode_retry_s);
        }
        let o = &self.obstacle;
        for (name, x) in [
            ("--obstacle-range-std", o.range_std_m),
            ("--obstacle-bearing-std", o.bearing_std_deg),
            ("--obstacle-elevation-std", o.elevation_std_deg),
            (
                "--obstacle-initial-velocity-std",
                o.initial_velocity_std_mps,
            ),
            (
                "--obstacle-confirm-velocity-std",
                o.confirm_velocity_std_mps,
            ),
        ] {
            if !positive(x) {
                return bad(name, "must be positive", x);
            }
        }
        if !non_negative(o.process_noise) {
            return bad(
                "--obstacle-process-noise",
                "must be non-negative",
                o.process_noise,
            );
        }
        l.limits
            .validate()
            .map_err(|(field, why)| Error::BadOption {
                option: "--preset",
                why: format!("{field} {why}"),
            })
    }
}

/// The default evasion-zone radius: max(2·(R + margin), 5 s · 2 · v_max),
/// 150 m for the multirotor, 300 m for the fixed wing.
pub fn default_zone_radius_m(preset: Preset, protected_radius_m: f64, margin_m: f64) -> f64 {
    let look_ahead = 5.0 * 2.0 * preset.limits().max_speed;
    (2.0 * (protected_radius_m + margin_m)).max(look_ahead)
}

/// What the companion has counted.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Counters {
    /// Messages handed in.
    pub messages: u64,
    /// Messages used.
    pub accepted: u64,
    /// Frames whose sequence number repeated one already seen.
    pub duplicates: u64,
    /// Frames behind the newest sequence number of their sender.
    pub late: u64,
    /// Frames missing from the sequence (lost on the way).
    pub sequence_gaps: u64,
    /// Messages of other systems (and any message before the vehicle's first
    /// HEARTBEAT).
    pub foreign_system: u64,
    /// Own-system messages of no use here (other components, other types).
    pub unused: u64,
    /// Positions, attitudes, obstacles not newer than the last.
    pub stale_timestamp: u64,
    /// Values out of range (coordinates, NaN, infinite).
    pub invalid_values: u64,
    /// ADS-B reports without valid coordinates, altitude, heading or velocity.
    pub adsb_incomplete: u64,
    /// Obstacles in a frame not supported (or body frame without attitude).
    pub obstacle_unsupported: u64,
    /// Obstacle measurements the tracker rejected.
    pub obstacle_rejected: u64,
    /// Mode requests sent.
    pub mode_requests: u64,
    /// Mode requests acknowledged as refused.
    pub mode_refusals: u64,
    /// Setpoints sent.
    pub setpoints: u64,
    /// STATUSTEXTs sent.
    pub statustexts: u64,
    /// Law periods run.
    pub ticks: u64,
    /// Frame decoding (filled in by the run loop).
    pub decode: crate::codec::DecodeCounters,
    /// Law periods the run loop started late by more than a period.
    pub overruns: u64,
}

/// The companion's phase.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Phase {
    /// Tracking; the law runs, nothing is commanded.
    Monitoring,
    /// The law acts; the guided mode is being requested (setpoints stream).
    Engaging,
    /// In the guided mode; setpoints every period.
    Avoiding,
    /// Recovered; the previous mode is being requested.
    Restoring,
    /// The link was lost during an episode; nothing is commanded.
    LinkLost,
    /// An episode ended without the companion (override, refusal); no new
    /// engagement until the law has been idle for the recovery time.
    Standby,
}

impl Phase {
    /// The phase's name in the log.
    pub fn name(self) -> &'static str {
        match self {
            Self::Monitoring => "monitoring",
            Self::Engaging => "engaging",
            Self::Avoiding => "avoiding",
            Self::Restoring => "restoring",
            Self::LinkLost => "link-lost",
            Self::Standby => "standby",
        }
    }
}

/// Maps the autopilot's boot time to the companion's clock.
#[derive(Clone, Debug, Default)]
struct ClockSync {
    offsets: VecDeque<f64>,
    last_boot_s: Option<f64>,
}

impl ClockSync {
    const WINDOW: usize = 64;

    /// Records a message sent at `boot_s` (autopilot) and received at
    /// `arrival_s` (companion); returns its time on the companion's clock.
    fn observe(&mut self, boot_s: f64, arrival_s: f64) -> f64 {
        if self.last_boot_s.is_some_and(|b| boot_s + 5.0 < b) {
            self.offsets.clear();
        }
        self.last_boot_s = Some(boot_s);
        if self.offsets.len() == Self::WINDOW {
            self.offsets.pop_front();
        }
        self.offsets.push_back(arrival_s - boot_s);
        boot_s + self.offset()
    }

    fn offset(&self) -> f64 {
        self.offsets.iter().copied().fold(f64::INFINITY, f64::min)
    }

    /// A boot time on the companion's clock, clamped to `arrival_s` (a
    /// message cannot be from the future).
    fn map(&self, boot_s: f64, arrival_s: f64) -> f64 {
        let o = self.offset();
        if o.is_finite() {
            (boot_s + o).min(arrival_s)
        } else {
            arrival_s
        }
    }
}

/// Duplicate and reordering detection on one sender's sequence numbers.
#[derive(Clone, Debug)]
struct SequenceWindow {
    newest: u8,
    seen: [bool; 256],
    last_arrival_s: f64,
}

enum SeqVerdict {
    New { gap: u8 },
    Duplicate,
    Late,
}

impl SequenceWindow {
    fn new(seq: u8, arrival_s: f64) -> Self {
        let mut seen = [false; 256];
        seen[usize::from(seq)] = true;
        Self {
            newest: seq,
            seen,
            last_arrival_s: arrival_s,
        }
    }

    fn check(&mut self, seq: u8, arrival_s: f64) -> SeqVerdict {
        // A sender silent for a second may have restarted: start again.
        if arrival_s - self.last_arrival_s > 1.0 {
            *self = Self::new(seq, arrival_s);
            return SeqVerdict::New { gap: 0 };
        }
        let ahead = seq.wrapping_sub(self.newest);
        if ahead == 0 || (ahead >= 128 && self.seen[usize::from(seq)]) {
            return SeqVerdict::Duplicate;
        }
        if ahead >= 128 {
            self.seen[usize::from(seq)] = true;
            return SeqVerdict::Late;
        }
        // Advance: forget the numbers that now lie 128 or more behind.
        for k in 1..=ahead {
            let s = self.newest.wrapping_add(k);
            self.seen[usize::from(s.wrapping_sub(128))] = false;
        }
        self.newest = seq;
        self.seen[usize::from(seq)] = true;
        self.last_arrival_s = arrival_s;
        SeqVerdict::New { gap: ahead - 1 }
    }
}

/// The own vehicle's navigation fix, on the companion's clock.
#[derive(Clone, Copy, Debug)]
struct Fix {
    t_s: f64,
    boot_ms: u32,
    position_enu_m: DVec3,
    velocity_enu_mps: DVec3,
}

#[derive(Clone, Debug, Default)]
struct Vehicle {
    system_id: Option<u8>,
    component_id: u8,
    autopilot: Option<Autopilot>,
    airframe: Option<Airframe>,
    custom_mode: Option<u32>,
    armed: bool,
    last_rx_s: Option<f64>,
    last_heartbeat_s: Option<f64>,
    frame: Option<LocalFrame>,
    fix: Option<Fix>,
    local_velocity: Option<(f64, u32, DVec3)>,
    attitude: Option<(u32, f64, f64, f64)>,
    clock: ClockSync,
}

#[derive(Clone, Debug)]
enum TrackKind {
    Adsb {
        t_s: f64,
        position_enu_m: DVec3,
        velocity_enu_mps: DVec3,
    },
    Obstacle {
        tracker: Box<Tracker>,
        last_boot_ms: u32,
    },
}

#[derive(Clone, Debug)]
struct Track {
    id: String,
    kind: TrackKind,
    last_s: f64,
    stale_reported: bool,
}

/// A fresh track as the law is given it.
#[derive(Clone, Debug)]
struct Traffic {
    id: String,
    body: Body,
    age_s: f64,
    covariance: Option<Covariance>,
}

/// Track keys sort ADS-B before obstacles, then by id: a fixed order, so the
/// priority's tie-break does not depend on arrival order.
type TrackKey = (u8, u32);

#[derive(Clone, Copy, Debug)]
struct ModeRequest {
    mode: u32,
    next_s: f64,
    attempts: u32,
}

#[derive(Clone, Debug)]
struct Episode {
    previous_mode: u32,
    guided_mode: u32,
    started_s: f64,
    clear_since_s: Option<f64>,
    request: Option<ModeRequest>,
    link_lost_s: Option<f64>,
}

/// What one tick produced.
#[derive(Clone, Debug)]
pub struct TickOutput {
    /// Messages to send, in order.
    pub messages: Vec<MavMessage>,
    /// The decision record.
    pub record: DecisionRecord,
    /// Events of this tick.
    pub events: Vec<EventRecord>,
}

/// The companion.
#[derive(Clone)]
pub struct Companion {
    config: Config,
    vehicle: Vehicle,
    sequences: HashMap<(u8, u8), SequenceWindow>,
    tracks: BTreeMap<TrackKey, Track>,
    phase: Phase,
    episode: Option<Episode>,
    /// The mode to restore after an episode whose switch to the guided
    /// mode was taken for refused (its confirmation lost) while the vehicle
    /// may have switched: a new episode found in the guided mode restores
    /// this one, not the guided mode.
    resume_mode: Option<u32>,
    idle_since_s: Option<f64>,
    /// The track the law acted against at the last period (its memory).
    engaged_track: Option<String>,
    own_stale_reported: bool,
    commanded_acceleration_enu: DVec3,
    start_boot_ms: u32,
    events: Vec<EventRecord>,
    outbox: Vec<MavMessage>,
    /// What has been counted.
    pub counters: Counters,
}

fn finite3(v: DVec3) -> bool {
    v.is_finite()
}

impl Companion {
    /// A companion with `config` (validated by the caller; the law's period
    /// is set from the rate).
    pub fn new(config: Config) -> Self {
        Self {
            config: config.normalized(),
            vehicle: Vehicle::default(),
            sequences: HashMap::new(),
            tracks: BTreeMap::new(),
            phase: Phase::Monitoring,
            episode: None,
            resume_mode: None,
            idle_since_s: None,
            engaged_track: None,
            own_stale_reported: false,
            commanded_acceleration_enu: DVec3::ZERO,
            start_boot_ms: 0,
            events: Vec::new(),
            outbox: Vec::new(),
            counters: Counters::default(),
        }
    }

    /// The configuration.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// The current phase.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// The number of tracks held (fresh or stale).
    pub fn track_count(&self) -> usize {
        self.tracks.len()
    }

    /// The header of the companion's own messages.
    pub fn header(&self, sequence: u8) -> MavHeader {
        MavHeader {
            system_id: self
                .config
                .system_id
                .or(self.vehicle.system_id)
                .unwrap_or(1),
            component_id: self.config.component_id,
            sequence,
        }
    }

    /// The companion's HEARTBEAT (an onboard controller, no autopilot), to
    /// send once a second.
    pub fn heartbeat(&self) -> MavMessage {
        MavMessage::HEARTBEAT(HEARTBEAT_DATA {
            custom_mode: 0,
            mavtype: MavType::MAV_TYPE_ONBOARD_CONTROLLER,
            autopilot: MavAutopilot::MAV_AUTOPILOT_INVALID,
            base_mode: MavModeFlag::empty(),
            system_status: MavState::MAV_STATE_ACTIVE,
            mavlink_version: 3,
        })
    }

    fn autopilot(&self) -> Option<Autopilot> {
        self.config.autopilot.or(self.vehicle.autopilot)
    }

    fn event(&mut self, t_s: f64, event: &str, text: String, statustext: Option<MavSeverity>) {
        if let Some(severity) = statustext {
            let msg = MavMessage::STATUSTEXT(STATUSTEXT_DATA {
                severity,
                text: text.as_str().into(),
            });
            self.outbox.push(msg);
            self.counters.statustexts += 1;
        }
        self.events.push(EventRecord {
            t_s,
            event: event.to_string(),
            text,
        });
    }

    fn is_vehicle_heartbeat(&self, header: &MavHeader, hb: &HEARTBEAT_DATA) -> bool {
        if Autopilot::from_heartbeat(hb.autopilot).is_none() && self.config.autopilot.is_none() {
            return false;
        }
        if matches!(
            hb.mavtype,
            MavType::MAV_TYPE_GCS | MavType::MAV_TYPE_ONBOARD_CONTROLLER | MavType::MAV_TYPE_ADSB
        ) {
            return false;
        }
        match self.config.target_system.or(self.vehicle.system_id) {
            Some(s) => header.system_id == s && header.component_id == self.vehicle_component(),
            None => header.component_id == AUTOPILOT_COMPONENT,
        }
    }

    fn vehicle_component(&self) -> u8 {
        if self.vehicle.system_id.is_some() {
            self.vehicle.component_id
        } else {
            AUTOPILOT_COMPONENT
        }
    }

    /// Handles one message received at `arrival_s` (companion clock, s).
    pub fn handle(&mut self, header: &MavHeader, message: &MavMessage, arrival_s: f64) {
        self.counters.messages += 1;
        // Adopt the vehicle from its first autopilot HEARTBEAT.
        if self.vehicle.system_id.is_none() {
            if let MavMessage::HEARTBEAT(hb) = message {
                if self.is_vehicle_heartbeat(header, hb) {
                    self.vehicle.system_id = Some(header.system_id);
                    self.vehicle.component_id = header.component_id;
                }
            }
        }
        let Some(vehicle_system) = self.vehicle.system_id else {
            self.counters.foreign_system += 1;
            return;
        };
        let is_traffic = matches!(
            message,
            MavMessage::ADSB_VEHICLE(_) | MavMessage::OBSTACLE_DISTANCE_3D(_)
        );
        if header.system_id != vehicle_system
            && !(is_traffic && self.config.traffic_from_any_system)
        {
            self.counters.foreign_system += 1;
            return;
        }
        // Sequence numbers, per sender.
        let key = (header.system_id, header.component_id);
        match self.sequences.get_mut(&key) {
            None => {
                self.sequences
                    .insert(key, SequenceWindow::new(header.sequence, arrival_s));
            }
            Some(w) => match w.check(header.sequence, arrival_s) {
                SeqVerdict::New { gap } => self.counters.sequence_gaps += u64::from(gap),
                SeqVerdict::Duplicate => {
                    self.counters.duplicates += 1;
                    return;
                }
                SeqVerdict::Late => {
                    self.counters.late += 1;
                    return;
                }
            },
        }
        let from_autopilot =
            header.system_id == vehicle_system && header.component_id == self.vehicle.component_id;
        if from_autopilot {
            self.vehicle.last_rx_s = Some(arrival_s);
        }
        let used = match message {
            MavMessage::HEARTBEAT(hb) if from_autopilot => {
                self.vehicle.last_heartbeat_s = Some(arrival_s);
                self.on_heartbeat(hb)
            }
            MavMessage::GLOBAL_POSITION_INT(p) if from_autopilot => {
                self.on_global_position(p, arrival_s)
            }
            MavMessage::LOCAL_POSITION_NED(p) if from_autopilot => {
                self.on_local_position(p, arrival_s)
            }
            MavMessage::ATTITUDE(a) if from_autopilot => self.on_attitude(a),
            MavMessage::ADSB_VEHICLE(a) => self.on_adsb(a, arrival_s),
            MavMessage::OBSTACLE_DISTANCE_3D(o) => self.on_obstacle(o, arrival_s),
            MavMessage::COMMAND_ACK(ack) if from_autopilot => {
                if ack.command == mavlink::dialects::ardupilotmega::MavCmd::MAV_CMD_DO_SET_MODE
                    && !matches!(
                        ack.result,
                        MavResult::MAV_RESULT_ACCEPTED | MavResult::MAV_RESULT_IN_PROGRESS
                    )
                {
                    self.counters.mode_refusals += 1;
                }
                true
            }
            _ => {
                self.counters.unused += 1;
                return;
            }
        };
        if used {
            self.counters.accepted += 1;
        }
    }

    fn on_heartbeat(&mut self, hb: &HEARTBEAT_DATA) -> bool {
        if let Some(a) = Autopilot::from_heartbeat(hb.autopilot) {
            self.vehicle.autopilot = Some(a);
        }
        self.vehicle.airframe = Some(Airframe::from_mav_type(hb.mavtype));
        self.vehicle.custom_mode = Some(hb.custom_mode);
        self.vehicle.armed = hb
            .base_mode
            .contains(MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED);
        true
    }

    fn on_global_position(
        &mut self,
        p: &mavlink::dialects::ardupilotmega::GLOBAL_POSITION_INT_DATA,
        arrival_s: f64,
    ) -> bool {
        if self
            .vehicle
            .fix
            .is_some_and(|f| p.time_boot_ms <= f.boot_ms)
        {
            // A reboot restarts time_boot_ms: accept a jump back of over 5 s.
            let rebooted = self
                .vehicle
                .fix
                .is_some_and(|f| f.boot_ms > p.time_boot_ms.saturating_add(5000));
            if !rebooted {
                self.counters.stale_timestamp += 1;
                return false;
            }
        }
        let Some(g) = Geodetic::from_mavlink(p.lat, p.lon, p.alt) else {
            self.counters.invalid_values += 1;
            return false;
        };
        let frame = *self.vehicle.frame.get_or_insert_with(|| LocalFrame::new(g));
        let position = frame.to_local(&g);
        let velocity = ned_to_enu(DVec3::new(
            f64::from(p.vx),
            f64::from(p.vy),
            f64::from(p.vz),
        )) * 0.01;
        if !(finite3(position) && finite3(velocity)) {
            self.counters.invalid_values += 1;
            return false;
        }
        let t_s = self
            .vehicle
            .clock
            .observe(f64::from(p.time_boot_ms) * 1e-3, arrival_s);
        self.vehicle.fix = Some(Fix {
            t_s,
            boot_ms: p.time_boot_ms,
            position_enu_m: position,
            velocity_enu_mps: velocity,
        });
        true
    }

    fn on_local_position(
        &mut self,
        p: &mavlink::dialects::ardupilotmega::LOCAL_POSITION_NED_DATA,
        arrival_s: f64,
    ) -> bool {
        if self.vehicle.local_velocity.is_some_and(|(_, b, _)| {
            p.time_boot_ms <= b && b <= p.time_boot_ms.saturating_add(5000)
        }) {
            self.counters.stale_timestamp += 1;
            return false;
        }
        let v = ned_to_enu(DVec3::new(
            f64::from(p.vx),
            f64::from(p.vy),
            f64::from(p.vz),
        ));
        if !finite3(v) || v.length() > 1000.0 {
            self.counters.invalid_values += 1;
            return false;
        }
        let t_s = self
            .vehicle
            .clock
            .map(f64::from(p.time_boot_ms) * 1e-3, arrival_s);
        self.vehicle.local_velocity = Some((t_s, p.time_boot_ms, v));
        true
    }

    fn on_attitude(&mut self, a: &mavlink::dialects::ardupilotmega::ATTITUDE_DATA) -> bool {
        let (r, p, y) = (f64::from(a.roll), f64::from(a.pitch), f64::from(a.yaw));
        if !(r.is_finite() && p.is_finite() && y.is_finite()) {
            self.counters.invalid_values += 1;
            return false;
        }
        if self
            .vehicle
            .attitude
            .is_some_and(|(b, ..)| a.time_boot_ms <= b && b <= a.time_boot_ms.saturating_add(5000))
        {
            self.counters.stale_timestamp += 1;
            return false;
        }
        self.vehicle.attitude = Some((a.time_boot_ms, r, p, y));
        true
    }

    fn on_adsb(
        &mut self,
        a: &mavlink::dialects::ardupilotmega::ADSB_VEHICLE_DATA,
        arrival_s: f64,
    ) -> bool {
        if self.config.own_icao == Some(a.ICAO_address) {
            self.counters.unused += 1;
            return false;
        }
        let need = AdsbFlags::ADSB_FLAGS_VALID_COORDS
            | AdsbFlags::ADSB_FLAGS_VALID_ALTITUDE
            | AdsbFlags::ADSB_FLAGS_VALID_HEADING
            | AdsbFlags::ADSB_FLAGS_VALID_VELOCITY;
        if !a.flags.contains(need) {
            self.counters.adsb_incomplete += 1;
            return false;
        }
        let Some(frame) = self.vehicle.frame else {
            // No own fix yet: nothing to place it relative to.
            self.counters.unused += 1;
            return false;
        };
        let Some(g) = Geodetic::from_mavlink(a.lat, a.lon, a.altitude) else {
            self.counters.invalid_values += 1;
            return false;
        };
        if a.heading >= 36000 {
            self.counters.invalid_values += 1;
            return false;
        }
        let course = (f64::from(a.heading) * 0.01).to_radians();
        let speed = f64::from(a.hor_velocity) * 0.01;
        let climb = if a
            .flags
            .contains(AdsbFlags::ADSB_FLAGS_VERTICAL_VELOCITY_VALID)
        {
            f64::from(a.ver_velocity) * 0.01
        } else {
            0.0
        };
        let (sin, cos) = libm::sincos(course);
        let velocity = DVec3::new(speed * sin, speed * cos, climb);
        let position = frame.to_local(&g);
        if !(finite3(position) && finite3(velocity)) {
            self.counters.invalid_values += 1;
            return false;
        }
        let t_s = arrival_s - f64::from(a.tslc);
        let key = (0u8, a.ICAO_address);
        let track = self.tracks.entry(key).or_insert_with(|| Track {
            id: format!("adsb:{:06X}", a.ICAO_address),
            kind: TrackKind::Adsb {
                t_s,
                position_enu_m: position,
                velocity_enu_mps: velocity,
            },
            last_s: t_s,
            stale_reported: false,
        });
        if let TrackKind::Adsb { t_s: last, .. } = track.kind {
            if t_s < last {
                self.counters.stale_timestamp += 1;
                return false;
            }
        }
        track.kind = TrackKind::Adsb {
            t_s,
            position_enu_m: position,
            velocity_enu_mps: velocity,
        };
        track.last_s = t_s;
        track.stale_reported = false;
        true
    }

    /// The own state at `t_s`: the last fix extrapolated with its velocity
    /// (the finer LOCAL_POSITION_NED velocity when at least as recent) and the
    /// acceleration being commanded.
    fn own_at(&self, t_s: f64) -> Option<(Body, f64)> {
        let fix = self.vehicle.fix?;
        let mut velocity = fix.velocity_enu_mps;
        let mut v_time = fix.t_s;
        if let Some((t, _, v)) = self.vehicle.local_velocity {
            if t >= fix.t_s - 0.05 {
                velocity = v;
                v_time = t;
            }
        }
        let dt = (t_s - fix.t_s).max(0.0);
        let a = self.commanded_acceleration_enu;
        let position = fix.position_enu_m + velocity * dt + a * (0.5 * dt * dt);
        let velocity = velocity + a * (t_s - v_time).max(0.0);
        let body = law::point(position, velocity);
        body.is_valid().then_some((body, t_s - fix.t_s))
    }

    fn on_obstacle(
        &mut self,
        o: &mavlink::dialects::ardupilotmega::OBSTACLE_DISTANCE_3D_DATA,
        arrival_s: f64,
    ) -> bool {
        let raw = DVec3::new(f64::from(o.x), f64::from(o.y), f64::from(o.z));
        if !finite3(raw) {
            self.counters.invalid_values += 1;
            return false;
        }
        let ned = match o.frame {
            MavFrame::MAV_FRAME_LOCAL_OFFSET_NED => raw,
            MavFrame::MAV_FRAME_BODY_FRD => {
                let Some((_, roll, pitch, yaw)) = self.vehicle.attitude else {
                    self.counters.obstacle_unsupported += 1;
                    return false;
                };
                body_to_ned(raw, roll, pitch, yaw)
            }
            _ => {
                self.counters.obstacle_unsupported += 1;
                return false;
            }
        };
        let los = ned_to_enu(ned);
        let range = los.length();
        let (min_d, max_d) = (f64::from(o.min_distance), f64::from(o.max_distance));
        if !(range > 0.0) || (max_d > 0.0 && range > max_d) || (min_d > 0.0 && range < min_d) {
            self.counters.invalid_values += 1;
            return false;
        }
        let t_s = self
            .vehicle
            .clock
            .map(f64::from(o.time_boot_ms) * 1e-3, arrival_s);
        let Some((own, _)) = self.own_at(t_s) else {
            self.counters.unused += 1;
            return false;
        };
        let cfg = self.config.obstacle;
        let key = (1u8, u32::from(o.obstacle_id));
        let track = self.tracks.entry(key).or_insert_with(|| Track {
            id: format!("obstacle:{}", o.obstacle_id),
            kind: TrackKind::Obstacle {
                tracker: Box::new(Tracker::new(TrackerConfig {
                    range_std: cfg.range_std_m,
                    bearing_std: cfg.bearing_std_deg.to_radians(),
                    elevation_std: cfg.elevation_std_deg.to_radians(),
                    process_noise: cfg.process_noise,
                    initial_velocity_std: cfg.initial_velocity_std_mps,
                })),
                last_boot_ms: 0,
            },
            last_s: t_s,
            stale_reported: false,
        });
        let TrackKind::Obstacle {
            tracker,
            last_boot_ms,
        } = &mut track.kind
        else {
            return false;
        };
        if tracker.is_initialised() && o.time_boot_ms <= *last_boot_ms {
            self.counters.stale_timestamp += 1;
            return false;
        }
        let (rho, bearing, elevation) = spherical(los);
        let status = tracker.update(&Measurement {
            t: t_s,
            range: rho,
            bearing,
            elevation,
            own_position: own.position,
            own_velocity: own.velocity,
        });
        if !matches!(status, TrackStatus::Initialised | TrackStatus::Updated) {
            self.counters.obstacle_rejected += 1;
            return false;
        }
        *last_boot_ms = o.time_boot_ms;
        track.last_s = t_s;
        track.stale_reported = false;
        true
    }

    /// Fresh tracks as bodies at `t_s`, in track order, with their ids and
    /// ages; tracks that just went stale are reported.
    fn traffic_at(&mut self, t_s: f64, own: Option<&Body>) -> Vec<Traffic> {
        let stale = self.config.stale_timeout_s;
        let zone = self.config.law.zone_radius_m;
        let mut out = Vec::with_capacity(self.tracks.len());
        let mut went_stale = Vec::new();
        self.tracks
            .retain(|_, tr| t_s - tr.last_s <= 20.0 * stale.max(1.0));
        for tr in self.tracks.values_mut() {
            let age = t_s - tr.last_s;
            let body = match &tr.kind {
                TrackKind::Adsb {
                    t_s: t0,
                    position_enu_m,
                    velocity_enu_mps,
                } => Some((
                    law::point(
                        *position_enu_m + *velocity_enu_mps * (t_s - t0).max(0.0),
                        *velocity_enu_mps,
                    ),
                    None,
                )),
                TrackKind::Obstacle { tracker, .. } => own.and_then(|own| {
                    let confirmed = tracker
                        .velocity_std()
                        .is_some_and(|s| s <= self.config.obstacle.confirm_velocity_std_mps);
                    if !confirmed {
                        return None;
                    }
                    let e = tracker.estimate(t_s, own.position, own.velocity)?;
                    let covariance = e.uncertainty().covariance();
                    Some((
                        law::point(
                            own.position + e.intruder_in_own_m,
                            own.velocity + e.intruder_velocity_in_own_mps,
                        ),
                        Some(covariance),
                    ))
                }),
            };
            let Some((body, covariance)) = body.filter(|(b, _)| b.is_valid()) else {
                continue;
            };
            if age > stale {
                let near = own.is_some_and(|o| (o.position - body.position).length() < zone);
                if !tr.stale_reported && near {
                    went_stale.push(tr.id.clone());
                }
                tr.stale_reported = true;
                continue;
            }
            out.push(Traffic {
                id: tr.id.clone(),
                body,
                age_s: age,
                covariance,
            });
        }
        for id in went_stale {
            self.event(
                t_s,
                "traffic-stale",
                format!("evade: traffic {id} stale, ignored"),
                Some(MavSeverity::MAV_SEVERITY_WARNING),
            );
        }
        out
    }

    fn request_mode(&mut self, mode: u32) {
        let (Some(ap), Some(sys)) = (self.autopilot(), self.vehicle.system_id) else {
            return;
        };
        let msg = modes::set_mode_message(
            ap,
            self.config.mode_message,
            sys,
            self.vehicle.component_id,
            mode,
        );
        self.outbox.push(msg);
        self.counters.mode_requests += 1;
    }

    /// Sends the pending mode request when due; false when its attempts are
    /// exhausted.
    fn service_request(&mut self, now_s: f64) -> bool {
        let Some(ep) = self.episode.as_mut() else {
            return true;
        };
        let Some(req) = ep.request.as_mut() else {
            return true;
        };
        if now_s < req.next_s {
            return true;
        }
        if req.attempts >= self.config.mode_attempts {
            // A refusal is taken from evidence only: a HEARTBEAT that
            // arrived a retry interval after the last request and still
            // shows another mode (one showing the mode ends the request
            // before this). While the HEARTBEATs are lost the switch may
            // have happened, so the request stands, for at most three stale
            // time-outs.
            let seen = self
                .vehicle
                .last_heartbeat_s
                .is_some_and(|t| t >= req.next_s);
            let waited = now_s >= req.next_s + 3.0 * self.config.stale_timeout_s;
            return !(seen || waited);
        }
        req.attempts += 1;
        req.next_s = now_s + self.config.mode_retry_s;
        let mode = req.mode;
        self.request_mode(mode);
        true
    }

    fn mode_is(&self, mode: u32) -> bool {
        match (self.autopilot(), self.vehicle.custom_mode) {
            (Some(ap), Some(m)) => modes::same_mode(ap, m, mode),
            _ => false,
        }
    }

    fn mode_name(&self, mode: u32) -> String {
        match self.autopilot() {
            Some(ap) => modes::mode_name(
                ap,
                self.vehicle.airframe.unwrap_or(Airframe::Multirotor),
                mode,
            ),
            None => format!("mode {mode}"),
        }
    }

    fn end_episode(&mut self, now_s: f64, phase: Phase) {
        self.episode = None;
        self.phase = phase;
        self.idle_since_s = Some(now_s);
        self.commanded_acceleration_enu = DVec3::ZERO;
    }

    /// Runs one law period at `now_s` (companion clock, s).
    pub fn tick(&mut self, now_s: f64) -> TickOutput {
        self.counters.ticks += 1;
        let stale = self.config.stale_timeout_s;
        let law_s = self.config.law;
        let link_ok = self.vehicle.last_rx_s.is_some_and(|t| now_s - t <= stale);
        let own = self.own_at(now_s);
        let own_fresh = own.is_some_and(|(_, age)| age <= stale);
        let own_body = own.map(|(b, _)| b);
        let traffic = self.traffic_at(now_s, own_body.as_ref());
        let inputs: Vec<law::Input> = traffic
            .iter()
            .map(|x| law::Input {
                body: x.body,
                covariance: x.covariance,
                memory: Memory {
                    engaged: self.engaged_track.as_deref() == Some(x.id.as_str()),
                },
            })
            .collect();
        let mut reason: Option<String> = None;

        if own.is_some() && !own_fresh && !self.own_stale_reported {
            self.own_stale_reported = true;
            self.event(
                now_s,
                "own-state-stale",
                "evade: own position stale, no command".into(),
                Some(MavSeverity::MAV_SEVERITY_WARNING),
            );
        }
        if own_fresh {
            self.own_stale_reported = false;
        }

        let decision = match own_body {
            Some(ref o) if own_fresh => law::decide(o, &inputs, &law_s),
            _ => None,
        };
        // The memory of the engagement: the intruder the law acted against
        // this period (MODEL §9.1, hysteresis).
        self.engaged_track = decision.as_ref().map(|(i, _)| traffic[*i].id.clone());
        let clear = match own_body {
            Some(ref o) if own_fresh => decision.is_none() && law::is_clear(o, &inputs, &law_s),
            _ => false,
        };
        if decision.is_some() {
            self.idle_since_s = None;
        } else if own_fresh && self.idle_since_s.is_none() {
            self.idle_since_s = Some(now_s);
        }
        let idle_long = self
            .idle_since_s
            .is_some_and(|t| now_s - t >= self.config.recovery_s);

        // Phase transitions.
        let in_episode = matches!(
            self.phase,
            Phase::Engaging | Phase::Avoiding | Phase::Restoring
        );
        if in_episode && !link_ok {
            self.phase = Phase::LinkLost;
            self.commanded_acceleration_enu = DVec3::ZERO;
            if let Some(e) = self.episode.as_mut() {
                e.link_lost_s = Some(now_s);
                e.clear_since_s = None;
                e.request = None;
            }
            self.event(
                now_s,
                "link-lost",
                "evade: link lost, stopped commanding".into(),
                Some(MavSeverity::MAV_SEVERITY_CRITICAL),
            );
        }
        let current_mode = self.vehicle.custom_mode;
        match self.phase {
            Phase::LinkLost => {
                // The mode is known again only from a HEARTBEAT sent after
                // the link came back.
                let lost_s = self.episode.as_ref().and_then(|e| e.link_lost_s);
                let fresh_mode = self
                    .vehicle
                    .last_heartbeat_s
                    .zip(lost_s)
                    .is_some_and(|(h, l)| h > l);
                if link_ok && !fresh_mode {
                    reason = Some("link back, waiting for a HEARTBEAT".into());
                } else if link_ok {
                    let guided = self.episode.as_ref().map(|e| e.guided_mode);
                    if guided.is_some_and(|g| self.mode_is(g)) {
                        self.phase = Phase::Avoiding;
                        self.event(
                            now_s,
                            "link-restored",
                            "evade: link back, avoiding".into(),
                            Some(MavSeverity::MAV_SEVERITY_WARNING),
                        );
                    } else {
                        let m = current_mode.map(|m| self.mode_name(m)).unwrap_or_default();
                        self.end_episode(now_s, Phase::Standby);
                        self.event(
                            now_s,
                            "link-restored",
                            format!("evade: link back in {m}, standing down"),
                            Some(MavSeverity::MAV_SEVERITY_WARNING),
                        );
                    }
                } else {
                    reason = Some("link lost".into());
                }
            }
            Phase::Standby => {
                if idle_long {
                    self.phase = Phase::Monitoring;
                }
            }
            Phase::Monitoring => {
                if let (Some((index, _)), Some(mode), Some(ap)) =
                    (decision.as_ref(), current_mode, self.autopilot())
                {
                    let airframe = self.vehicle.airframe.unwrap_or(Airframe::Other);
                    let guided = modes::guided_mode(ap, airframe);
                    if let Some(guided) = guided.filter(|_| {
                        self.vehicle.armed && modes::may_engage_from(ap, airframe, mode)
                    }) {
                        let first_request_s = match ap {
                            Autopilot::ArduPilot => now_s,
                            Autopilot::Px4 => now_s + self.config.offboard_warmup_s,
                        };
                        let already_guided = modes::same_mode(ap, mode, guided);
                        let previous_mode = match self.resume_mode.take() {
                            Some(m) if already_guided => m,
                            _ => mode,
                        };
                        self.episode = Some(Episode {
                            previous_mode,
                            guided_mode: guided,
                            started_s: now_s,
                            clear_since_s: None,
                            link_lost_s: None,
                            request: (!already_guided).then_some(ModeRequest {
                                mode: guided,
                                next_s: first_request_s,
                                attempts: 0,
                            }),
                        });
                        self.phase = if already_guided {
                            Phase::Avoiding
                        } else {
                            Phase::Engaging
                        };
                        let id = traffic[*index].id.clone();
                        let from = self.mode_name(mode);
                        self.event(
                            now_s,
                            "avoidance-start",
                            format!("evade: avoiding {id} (from {from})"),
                            Some(MavSeverity::MAV_SEVERITY_WARNING),
                        );
                    } else {
                        reason = Some(format!(
                            "law acts but not engaged (armed {}, mode {})",
                            self.vehicle.armed,
                            self.mode_name(mode)
                        ));
                    }
                }
            }
            Phase::Engaging | Phase::Avoiding | Phase::Restoring if !self.vehicle.armed => {
                self.end_episode(now_s, Phase::Standby);
                self.event(
                    now_s,
                    "disarmed",
                    "evade: vehicle disarmed, standing down".into(),
                    Some(MavSeverity::MAV_SEVERITY_WARNING),
                );
            }
            Phase::Engaging => {
                let (guided, previous) = self
                    .episode
                    .as_ref()
                    .map(|e| (e.guided_mode, e.previous_mode))
                    .unwrap_or((0, 0));
                if self.mode_is(guided) {
                    if let Some(e) = self.episode.as_mut() {
                        e.request = None;
                    }
                    self.phase = Phase::Avoiding;
                    let name = self.mode_name(guided);
                    self.event(now_s, "guided", format!("evade: in {name}"), None);
                } else if !self.mode_is(previous) {
                    let m = current_mode.map(|m| self.mode_name(m)).unwrap_or_default();
                    self.end_episode(now_s, Phase::Standby);
                    self.event(
                        now_s,
                        "override",
                        format!("evade: {m} selected, standing down"),
                        Some(MavSeverity::MAV_SEVERITY_WARNING),
                    );
                } else if !self.service_request(now_s) {
                    let name = self.mode_name(guided);
                    // The switch may have happened with its report lost:
                    // keep the mode to come back to.
                    self.resume_mode = Some(previous);
                    self.end_episode(now_s, Phase::Standby);
                    self.event(
                        now_s,
                        "mode-refused",
                        format!("evade: {name} refused, not avoiding"),
                        Some(MavSeverity::MAV_SEVERITY_ERROR),
                    );
                }
            }
            Phase::Avoiding | Phase::Restoring => {
                let (guided, previous) = self
                    .episode
                    .as_ref()
                    .map(|e| (e.guided_mode, e.previous_mode))
                    .unwrap_or((0, 0));
                if self.phase == Phase::Restoring && self.mode_is(previous) {
                    let name = self.mode_name(previous);
                    let took = self
                        .episode
                        .as_ref()
                        .map(|e| now_s - e.started_s)
                        .unwrap_or(0.0);
                    self.end_episode(now_s, Phase::Monitoring);
                    self.event(
                        now_s,
                        "avoidance-end",
                        format!("evade: avoidance ended, {name} restored ({took:.1} s)"),
                        Some(MavSeverity::MAV_SEVERITY_NOTICE),
                    );
                } else if !self.mode_is(guided) {
                    let m = current_mode.map(|m| self.mode_name(m)).unwrap_or_default();
                    self.end_episode(now_s, Phase::Standby);
                    self.event(
                        now_s,
                        "override",
                        format!("evade: {m} selected, standing down"),
                        Some(MavSeverity::MAV_SEVERITY_WARNING),
                    );
                } else if decision.is_some() {
                    if let Some(e) = self.episode.as_mut() {
                        e.clear_since_s = None;
                        if self.phase == Phase::Restoring {
                            e.request = None;
                        }
                    }
                    self.phase = Phase::Avoiding;
                } else if self.phase == Phase::Avoiding {
                    let recovery = self.config.recovery_s;
                    let mut restore = false;
                    if let Some(e) = self.episode.as_mut() {
                        if clear {
                            let since = *e.clear_since_s.get_or_insert(now_s);
                            if now_s - since >= recovery {
                                restore = true;
                                e.request = Some(ModeRequest {
                                    mode: e.previous_mode,
                                    next_s: now_s,
                                    attempts: 0,
                                });
                            }
                        } else {
                            e.clear_since_s = None;
                        }
                    }
                    if restore {
                        self.phase = Phase::Restoring;
                        let _ = self.service_request(now_s);
                    }
                } else if !self.service_request(now_s) {
                    let name = self.mode_name(previous);
                    self.end_episode(now_s, Phase::Standby);
                    self.event(
                        now_s,
                        "mode-refused",
                        format!("evade: cannot restore {name}"),
                        Some(MavSeverity::MAV_SEVERITY_ERROR),
                    );
                }
            }
        }

        // The setpoint.
        let mut setpoint = None;
        let streaming = matches!(
            self.phase,
            Phase::Engaging | Phase::Avoiding | Phase::Restoring
        );
        if streaming {
            match own_body {
                Some(ref o) if own_fresh => {
                    let commanded = decision
                        .as_ref()
                        .map(|(_, c)| c.command.acceleration)
                        .unwrap_or(DVec3::ZERO);
                    let sp = law::setpoint(o.velocity, commanded, &law_s);
                    self.commanded_acceleration_enu = sp.acceleration_enu_mps2;
                    self.outbox.push(self.setpoint_message(now_s, &sp));
                    self.counters.setpoints += 1;
                    setpoint = Some(setpoint_record(&sp));
                }
                _ => {
                    self.commanded_acceleration_enu = DVec3::ZERO;
                    reason = Some("own state stale".into());
                }
            }
        }

        let record = DecisionRecord {
            t_s: now_s,
            phase: self.phase.name().to_string(),
            mode: current_mode.map(|m| self.mode_name(m)),
            armed: self.vehicle.armed,
            link_ok,
            own: own.map(|(b, age)| BodyRecord {
                position_enu_m: v3(b.position),
                velocity_enu_mps: v3(b.velocity),
                age_s: age,
            }),
            intruders: match own_body {
                Some(ref o) => traffic
                    .iter()
                    .zip(&inputs)
                    .map(|(x, input)| IntruderRecord {
                        id: x.id.clone(),
                        body: BodyRecord {
                            position_enu_m: v3(x.body.position),
                            velocity_enu_mps: v3(x.body.velocity),
                            age_s: x.age_s,
                        },
                        covariance: x.covariance,
                        engaged: input.memory.engaged,
                        screen: law::screen(o, &x.body, &law_s),
                    })
                    .collect(),
                None => Vec::new(),
            },
            law: decision
                .as_ref()
                .map(|(i, c)| law_record(&traffic[*i].id, c)),
            setpoint,
            reason: if own_fresh || own.is_none() {
                reason
            } else {
                reason.or(Some("own state stale".into()))
            },
            compute_us: 0.0,
        };
        TickOutput {
            messages: std::mem::take(&mut self.outbox),
            record,
            events: std::mem::take(&mut self.events),
        }
    }

    /// Messages queued outside a tick (none today; kept for symmetry).
    fn setpoint_message(&self, now_s: f64, sp: &law::Setpoint) -> MavMessage {
        let v = enu_to_ned(sp.velocity_enu_mps);
        let a = enu_to_ned(sp.acceleration_enu_mps2);
        MavMessage::SET_POSITION_TARGET_LOCAL_NED(SET_POSITION_TARGET_LOCAL_NED_DATA {
            time_boot_ms: self
                .start_boot_ms
                .wrapping_add((now_s.max(0.0) * 1000.0) as u32),
            x: 0.0,
            y: 0.0,
            z: 0.0,
            vx: v.x as f32,
            vy: v.y as f32,
            vz: v.z as f32,
            afx: a.x as f32,
            afy: a.y as f32,
            afz: a.z as f32,
            yaw: 0.0,
            yaw_rate: 0.0,
            type_mask: setpoint_type_mask(),
            target_system: self.vehicle.system_id.unwrap_or(1),
            target_component: self.vehicle.component_id,
            coordinate_frame: MavFrame::MAV_FRAME_LOCAL_NED,
        })
    }
}

/// The type mask of the setpoints: position, yaw and yaw rate ignored;
/// velocity and acceleration used (bit 9, force, clear): 0b1100_0000_0111 =
/// 3079.
pub fn setpoint_type_mask() -> PositionTargetTypemask {
    PositionTargetTypemask::POSITION_TARGET_TYPEMASK_X_IGNORE
        | PositionTargetTypemask::POSITION_TARGET_TYPEMASK_Y_IGNORE
        | PositionTargetTypemask::POSITION_TARGET_TYPEMASK_Z_IGNORE
        | PositionTargetTypemask::POSITION_TARGET_TYPEMASK_YAW_IGNORE
        | PositionTargetTypemask::POSITION_TARGET_TYPEMASK_YAW_RATE_IGNORE
}

/// A body-frame (forward, right, down) vector in NED axes, for attitude
/// roll, pitch, yaw (rad, the aerospace Z-Y-X sequence of ATTITUDE).
pub fn body_to_ned(v: DVec3, roll: f64, pitch: f64, yaw: f64) -> DVec3 {
    let (sr, cr) = libm::sincos(roll);
    let (sp, cp) = libm::sincos(pitch);
    let (sy, cy) = libm::sincos(yaw);
    DVec3::new(
        cp * cy * v.x + (sr * sp * cy - cr * sy) * v.y + (cr * sp * cy + sr * sy) * v.z,
        cp * sy * v.x + (sr * sp * sy + cr * cy) * v.y + (cr * sp * sy - sr * cy) * v.z,
        -sp * v.x + sr * cp * v.y + cr * cp * v.z,
    )
}

#[cfg(test)]
mod tests;
