//! The companion against an in-process vehicle on a simulated clock (no
//! sockets, faster than real time): the state machine, the fail-safes and
//! the closed loop. The same encounters fly over UDP against pymavlink peers
//! in `tests/`.

use super::*;
use crate::modes::{copter, px4};
use mavlink::dialects::ardupilotmega::{
    AdsbAltitudeType, AdsbEmitterType, MavCmd, ADSB_VEHICLE_DATA, COMMAND_ACK_DATA,
    GLOBAL_POSITION_INT_DATA,
};

const DT: f64 = 0.01;

/// A multirotor that flies its mission velocity in AUTO and follows
/// velocity setpoints (with acceleration feed-forward) in its guided mode,
/// through a first-order lag of time constant `TAU` and the multirotor
/// limits; ArduPilot's GUIDED stops after 3 s without setpoints, PX4's
/// OFFBOARD needs setpoints before it is entered and falls back to
/// AUTO.LOITER after 1 s without them.
struct Sim {
    autopilot: Autopilot,
    t: f64,
    mode: u32,
    own_p: DVec3,
    own_v: DVec3,
    mission_v: DVec3,
    intruder_p: DVec3,
    intruder_v: DVec3,
    setpoint: Option<(f64, DVec3, DVec3)>,
    setpoint_times: VecDeque<f64>,
    frame: LocalFrame,
    seq: u8,
    min_separation: f64,
    modes: Vec<u32>,
    adsb_until: f64,
    link_down: Option<(f64, f64)>,
    setpoints_while_down: u32,
    /// Steps (of 100 per heartbeat) by which the HEARTBEAT lags the positions.
    heartbeat_phase: u64,
    /// HEARTBEATs sent in this time window are lost (other messages pass).
    heartbeats_lost: Option<(f64, f64)>,
    disarm_at: f64,
}

const TAU: f64 = 0.3;

impl Sim {
    fn new(autopilot: Autopilot, intruder_p: DVec3, intruder_v: DVec3) -> Self {
        let auto = match autopilot {
            Autopilot::ArduPilot => copter::AUTO,
            Autopilot::Px4 => px4::custom_mode(px4::MAIN_AUTO, px4::SUB_MISSION),
        };
        Self {
            autopilot,
            t: 0.0,
            mode: auto,
            own_p: DVec3::new(0.0, 0.0, 30.0),
            own_v: DVec3::new(0.0, 10.0, 0.0),
            mission_v: DVec3::new(0.0, 10.0, 0.0),
            intruder_p,
            intruder_v,
            setpoint: None,
            setpoint_times: VecDeque::new(),
            frame: LocalFrame::new(Geodetic {
                lat_deg: 47.397742,
                lon_deg: 8.545594,
                alt_m: 488.0,
            }),
            seq: 0,
            min_separation: f64::INFINITY,
            modes: vec![auto],
            adsb_until: f64::INFINITY,
            link_down: None,
            setpoints_while_down: 0,
            heartbeat_phase: 0,
            heartbeats_lost: None,
            disarm_at: f64::INFINITY,
        }
    }

    fn guided(&self) -> u32 {
        match self.autopilot {
            Autopilot::ArduPilot => copter::GUIDED,
            Autopilot::Px4 => px4::custom_mode(px4::MAIN_OFFBOARD, 0),
        }
    }

    fn link_is_down(&self) -> bool {
        self.link_down
            .is_some_and(|(a, b)| self.t >= a && self.t < b)
    }

    fn header(&mut self) -> MavHeader {
        self.seq = self.seq.wrapping_add(1);
        MavHeader {
            system_id: 1,
            component_id: 1,
            sequence: self.seq,
        }
    }

    fn set_mode(&mut self, mode: u32) {
        if mode != self.mode {
            self.mode = mode;
            self.modes.push(mode);
        }
    }

    fn step(&mut self) {
        let limits = Preset::Multirotor.limits();
        let guided = self.mode == self.guided();
        let target = if guided {
            match self.setpoint {
                Some((t0, v, a)) if self.t - t0 < 3.0 => Some((v + a * (self.t - t0), a)),
                _ => None,
            }
        } else {
            Some((self.mission_v, DVec3::ZERO))
        };
        if guided && self.autopilot == Autopilot::Px4 {
            let last = self.setpoint.map(|s| s.0).unwrap_or(-1.0);
            if self.t - last > 1.0 {
                self.set_mode(px4::custom_mode(px4::MAIN_AUTO, px4::SUB_LOITER));
            }
        }
        let (v_target, a_ff) = target.unwrap_or((DVec3::ZERO, DVec3::ZERO));
        let mut a = (v_target - self.own_v) / TAU + a_ff;
        if a.length() > limits.max_acceleration {
            a *= limits.max_acceleration / a.length();
        }
        self.own_v = limits.project_velocity(self.own_v + a * DT);
        self.own_p += self.own_v * DT;
        self.intruder_p += self.intruder_v * DT;
        self.t += DT;
        self.min_separation = self
            .min_separation
            .min((self.own_p - self.intruder_p).length());
    }

    fn heartbeat(&self) -> MavMessage {
        let (autopilot, mavtype) = match self.autopilot {
            Autopilot::ArduPilot => (
                MavAutopilot::MAV_AUTOPILOT_ARDUPILOTMEGA,
                MavType::MAV_TYPE_QUADROTOR,
            ),
            Autopilot::Px4 => (MavAutopilot::MAV_AUTOPILOT_PX4, MavType::MAV_TYPE_QUADROTOR),
        };
        MavMessage::HEARTBEAT(HEARTBEAT_DATA {
            custom_mode: self.mode,
            mavtype,
            autopilot,
            base_mode: if self.t < self.disarm_at {
                MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
                    | MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED
            } else {
                MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
            },
            system_status: MavState::MAV_STATE_ACTIVE,
            mavlink_version: 3,
        })
    }

    fn position(&self) -> MavMessage {
        let g = self.frame.to_geodetic(self.own_p);
        let v = enu_to_ned(self.own_v) * 100.0;
        MavMessage::GLOBAL_POSITION_INT(GLOBAL_POSITION_INT_DATA {
            time_boot_ms: (self.t * 1000.0).round() as u32 + 10_000,
            lat: (g.lat_deg * 1e7).round() as i32,
            lon: (g.lon_deg * 1e7).round() as i32,
            alt: (g.alt_m * 1000.0).round() as i32,
            relative_alt: (self.own_p.z * 1000.0) as i32,
            vx: v.x.round() as i16,
            vy: v.y.round() as i16,
            vz: v.z.round() as i16,
            hdg: 0,
        })
    }

    fn adsb(&self, icao: u32, p: DVec3, v: DVec3) -> MavMessage {
        let g = self.frame.to_geodetic(p);
        let course = libm::atan2(v.x, v.y).to_degrees().rem_euclid(360.0);
        MavMessage::ADSB_VEHICLE(ADSB_VEHICLE_DATA {
            ICAO_address: icao,
            lat: (g.lat_deg * 1e7).round() as i32,
            lon: (g.lon_deg * 1e7).round() as i32,
            altitude: (g.alt_m * 1000.0).round() as i32,
            heading: ((course * 100.0).round() as u16) % 36000,
            hor_velocity: ((v.x * v.x + v.y * v.y).sqrt() * 100.0).round() as u16,
            ver_velocity: (v.z * 100.0).round() as i16,
            flags: AdsbFlags::ADSB_FLAGS_VALID_COORDS
                | AdsbFlags::ADSB_FLAGS_VALID_ALTITUDE
                | AdsbFlags::ADSB_FLAGS_VALID_HEADING
                | AdsbFlags::ADSB_FLAGS_VALID_VELOCITY
                | AdsbFlags::ADSB_FLAGS_VERTICAL_VELOCITY_VALID,
            squawk: 1200,
            altitude_type: AdsbAltitudeType::ADSB_ALTITUDE_TYPE_GEOMETRIC,
            callsign: "INTR".into(),
            emitter_type: AdsbEmitterType::ADSB_EMITTER_TYPE_LIGHT,
            tslc: 0,
        })
    }

    /// What the companion sent, as the vehicle takes it.
    fn receive(&mut self, m: &MavMessage, c: &mut Companion) {
        if self.link_is_down() {
            if matches!(m, MavMessage::SET_POSITION_TARGET_LOCAL_NED(_)) {
                self.setpoints_while_down += 1;
            }
            return;
        }
        match m {
            MavMessage::SET_POSITION_TARGET_LOCAL_NED(s) => {
                assert_eq!(s.type_mask.bits(), 3079);
                assert_eq!(s.coordinate_frame, MavFrame::MAV_FRAME_LOCAL_NED);
                let v = ned_to_enu(DVec3::new(s.vx.into(), s.vy.into(), s.vz.into()));
                let a = ned_to_enu(DVec3::new(s.afx.into(), s.afy.into(), s.afz.into()));
                let l = Preset::Multirotor.limits();
                assert!(a.length() <= l.max_acceleration * (1.0 + 1e-6), "{a:?}");
                assert!(v.length() <= l.max_speed * (1.0 + 1e-6), "{v:?}");
                assert!(v.z <= l.max_climb_rate + 1e-6 && -v.z <= l.max_descent_rate + 1e-6);
                self.setpoint = Some((self.t, v, a));
                self.setpoint_times.push_back(self.t);
                while self
                    .setpoint_times
                    .front()
                    .is_some_and(|t| self.t - t > 1.0)
                {
                    self.setpoint_times.pop_front();
                }
            }
            MavMessage::COMMAND_LONG(cmd) if cmd.command == MavCmd::MAV_CMD_DO_SET_MODE => {
                let mode = match self.autopilot {
                    Autopilot::ArduPilot => cmd.param2 as u32,
                    Autopilot::Px4 => px4::custom_mode(cmd.param2 as u8, cmd.param3 as u8),
                };
                let ok = mode != self.guided()
                    || self.autopilot == Autopilot::ArduPilot
                    || self.setpoint_times.len() >= 3;
                if ok {
                    self.set_mode(mode);
                }
                let h = self.header();
                c.handle(
                    &h,
                    &MavMessage::COMMAND_ACK(COMMAND_ACK_DATA {
                        command: MavCmd::MAV_CMD_DO_SET_MODE,
                        result: if ok {
                            MavResult::MAV_RESULT_ACCEPTED
                        } else {
                            MavResult::MAV_RESULT_DENIED
                        },
                    }),
                    self.t,
                );
            }
            _ => {}
        }
    }
}

struct Outcome {
    sim: Sim,
    records: Vec<DecisionRecord>,
    events: Vec<EventRecord>,
    counters: Counters,
}

fn fly(mut sim: Sim, config: Config, duration_s: f64) -> Outcome {
    let mut c = Companion::new(config);
    let mut records = Vec::new();
    let mut events = Vec::new();
    let steps = (duration_s / DT).round() as u64;
    for k in 0..steps {
        let t = sim.t;
        let down = sim.link_is_down();
        let heartbeat_lost = sim.heartbeats_lost.is_some_and(|(a, b)| t >= a && t < b);
        if k % 100 == sim.heartbeat_phase && !down && !heartbeat_lost {
            let (h, m) = (sim.header(), sim.heartbeat());
            c.handle(&h, &m, t);
        }
        if k % 10 == 0 && !down {
            let (h, m) = (sim.header(), sim.position());
            c.handle(&h, &m, t);
        }
        if k % 20 == 0 && !down && t < sim.adsb_until {
            let m = sim.adsb(0xABC123, sim.intruder_p, sim.intruder_v);
            let h = sim.header();
            c.handle(&h, &m, t);
        }
        if k % 5 == 0 {
            let out = c.tick(t);
            for m in &out.messages {
                sim.receive(m, &mut c);
            }
            records.push(out.record);
            events.extend(out.events);
        }
        sim.step();
    }
    Outcome {
        sim,
        counters: c.counters.clone(),
        records,
        events,
    }
}

fn head_on(autopilot: Autopilot) -> Sim {
    Sim::new(
        autopilot,
        DVec3::new(0.0, 180.0, 30.0),
        DVec3::new(0.0, -10.0, 0.0),
    )
}

fn crossing(autopilot: Autopilot) -> Sim {
    Sim::new(
        autopilot,
        DVec3::new(-90.0, 90.0, 30.0),
        DVec3::new(10.0, 0.0, 0.0),
    )
}

fn config() -> Config {
    Config::new(Preset::Multirotor, 25.0)
}

fn assert_avoided_and_restored(o: &Outcome) {
    let auto = o.sim.modes[0];
    eprintln!(
        "min separation {:.2} m, modes {:?}, events {:?}",
        o.sim.min_separation,
        o.sim.modes,
        o.events
            .iter()
            .map(|e| (e.t_s, e.event.as_str()))
            .collect::<Vec<_>>()
    );
    assert!(
        o.sim.min_separation >= 25.0,
        "violation: min separation {:.2} m",
        o.sim.min_separation
    );
    assert!(
        o.sim.modes.contains(&o.sim.guided()),
        "modes {:?}",
        o.sim.modes
    );
    assert_eq!(o.sim.mode, auto, "mode not restored: {:?}", o.sim.modes);
    let kinds: Vec<&str> = o.events.iter().map(|e| e.event.as_str()).collect();
    assert!(
        kinds.contains(&"avoidance-start") && kinds.contains(&"avoidance-end"),
        "{kinds:?}"
    );
    assert!(o.counters.setpoints > 0);
}

#[test]
fn ardupilot_head_on_avoids_and_restores_auto() {
    let o = fly(head_on(Autopilot::ArduPilot), config(), 25.0);
    assert_avoided_and_restored(&o);
}

#[test]
fn ardupilot_crossing_avoids_and_restores_auto() {
    let o = fly(crossing(Autopilot::ArduPilot), config(), 25.0);
    assert_avoided_and_restored(&o);
}

#[test]
fn px4_head_on_streams_before_offboard() {
    let o = fly(head_on(Autopilot::Px4), config(), 25.0);
    assert_avoided_and_restored(&o);
    // The first OFFBOARD request came after setpoints had streamed for the
    // warm-up: the vehicle never refused it.
    assert_eq!(o.counters.mode_refusals, 0);
}

#[test]
fn px4_crossing_avoids_and_restores_mission() {
    let o = fly(crossing(Autopilot::Px4), config(), 25.0);
    assert_avoided_and_restored(&o);
}

#[test]
fn without_the_margin_the_lagging_vehicle_enters_r() {
    // The margin is what absorbs the vehicle's lag: with none, the law
    // grazes R in theory and the lagging vehicle crosses it.
    let mut c = config();
    c.law.profile = Profile::Paper;
    c.law.margin_m = 0.0;
    c.law.gain = 1.0;
    let o = fly(head_on(Autopilot::ArduPilot), c, 25.0);
    assert!(o.sim.min_separation < 25.0, "{}", o.sim.min_separation);
}

#[test]
fn the_robust_profile_keeps_the_lagging_vehicle_out_without_a_fixed_margin() {
    // The case above with the robust profile: its delay τ (the period and
    // the response time) makes it act in time, and its hysteresis holds
    // the turn until the miss clears (R + m)·1.1 — 38.4 m head-on and
    // 35.4 m crossing here, against 22.8 m and 25.0 m for the paper's law.
    for sim in [
        head_on(Autopilot::ArduPilot),
        crossing(Autopilot::ArduPilot),
    ] {
        let mut c = config();
        c.law.margin_m = 0.0;
        c.law.gain = 1.0;
        let o = fly(sim, c, 25.0);
        assert!(o.sim.min_separation > 27.5, "{}", o.sim.min_separation);
        assert_eq!(o.sim.mode, o.sim.modes[0], "modes {:?}", o.sim.modes);
    }
}

#[test]
fn guided_mode_confirmation_lost_is_not_a_refusal() {
    // Regression (seen under 20 % loss over UDP): the vehicle switched to
    // GUIDED at the first request but the HEARTBEATs that showed it were
    // lost; after the sixth request (3 s) the companion declared the mode
    // refused, stood down and left the vehicle in GUIDED, holding. It now
    // takes a refusal only from a HEARTBEAT that arrived a retry interval
    // after the last request and still shows another mode.
    let mut sim = head_on(Autopilot::ArduPilot);
    // The avoidance starts at 1.55 s; no HEARTBEAT arrives from 1.5 s to 5.5 s.
    sim.heartbeats_lost = Some((1.5, 5.5));
    let o = fly(sim, config(), 25.0);
    assert!(
        !o.events.iter().any(|e| e.event == "mode-refused"),
        "{:?}",
        o.events
    );
    assert!(o.sim.modes.contains(&copter::GUIDED), "{:?}", o.sim.modes);
    assert!(o.sim.min_separation > 25.0, "{}", o.sim.min_separation);
    assert_eq!(o.sim.mode, o.sim.modes[0], "modes {:?}", o.sim.modes);
}

#[test]
fn stale_traffic_stops_the_command_and_restores() {
    let mut sim = head_on(Autopilot::ArduPilot);
    // The intruder falls silent 2 s into the avoidance (it starts at ~3 s).
    sim.adsb_until = 5.0;
    let o = fly(sim, config(), 25.0);
    let stale = o
        .events
        .iter()
        .find(|e| e.event == "traffic-stale")
        .expect("a traffic-stale event");
    // Within the time-out (plus a period) of the last report.
    assert!(stale.t_s <= 5.0 + 1.5 + 0.06, "{}", stale.t_s);
    // After it, no command acts on the silent track.
    for r in o.records.iter().filter(|r| r.t_s > stale.t_s) {
        assert!(r.law.is_none(), "command at {} from stale traffic", r.t_s);
        if let Some(sp) = &r.setpoint {
            assert_eq!(sp.acceleration_ned_mps2, [0.0; 3]);
        }
    }
    assert_eq!(o.sim.mode, o.sim.modes[0], "modes {:?}", o.sim.modes);
}

#[test]
fn link_loss_mid_avoidance_stops_commanding() {
    let mut sim = head_on(Autopilot::Px4);
    // Link down from 5 s to 9 s, in the middle of the avoidance.
    sim.link_down = Some((5.0, 9.0));
    let o = fly(sim, config(), 25.0);
    let lost = o
        .events
        .iter()
        .find(|e| e.event == "link-lost")
        .expect("a link-lost event");
    assert!(lost.t_s <= 5.0 + 1.5 + 0.06, "{}", lost.t_s);
    // Nothing was sent from the loss on (setpoints before it may still have
    // been in flight in the first stale time-out).
    let after: Vec<_> = o
        .records
        .iter()
        .filter(|r| r.t_s > lost.t_s && r.t_s < 9.0)
        .collect();
    assert!(!after.is_empty());
    assert!(after
        .iter()
        .all(|r| r.setpoint.is_none() && r.phase == "link-lost"));
    // PX4's offboard-loss failsafe took the vehicle to AUTO.LOITER; the
    // companion stood down when the link came back instead of fighting it.
    let loiter = px4::custom_mode(px4::MAIN_AUTO, px4::SUB_LOITER);
    assert!(o.sim.modes.contains(&loiter), "{:?}", o.sim.modes);
    assert!(o.events.iter().any(|e| e.event == "link-restored"));
}

#[test]
fn link_back_before_a_heartbeat_acts_on_no_stale_mode() {
    // Regression: the link returned with positions first; the companion still
    // believed the vehicle in OFFBOARD (the last HEARTBEAT before the loss),
    // found the threat clear and asked for AUTO.MISSION, overriding the
    // failsafe's AUTO.LOITER. It now waits for a HEARTBEAT sent after the
    // link's return.
    // Down just after the closest approach, when the recovery clock had
    // started; back with positions 0.6 s before the next HEARTBEAT.
    // (The instants are those of the paper's profile, which acts as soon
    // as the intruder is in the zone.)
    let mut sim = crossing(Autopilot::Px4);
    sim.link_down = Some((9.3, 13.0));
    sim.heartbeat_phase = 60;
    let mut c = config();
    c.law.profile = Profile::Paper;
    let o = fly(sim, c, 25.0);
    let loiter = px4::custom_mode(px4::MAIN_AUTO, px4::SUB_LOITER);
    assert_eq!(o.sim.mode, loiter, "modes {:?}", o.sim.modes);
    assert!(o.events.iter().any(|e| e.event == "link-restored"));
}

#[test]
fn own_transponder_is_not_traffic() {
    // The intruder's reports carry the vehicle's own ICAO address: ignored.
    let mut c = config();
    c.own_icao = Some(0xABC123);
    let o = fly(head_on(Autopilot::ArduPilot), c, 6.0);
    assert!(o.records.iter().all(|r| r.intruders.is_empty()));
    assert!(o.events.iter().all(|e| e.event != "avoidance-start"));
}

#[test]
fn disarming_mid_avoidance_ends_the_episode() {
    let mut sim = head_on(Autopilot::ArduPilot);
    sim.disarm_at = 4.5;
    let o = fly(sim, config(), 12.0);
    let e = o
        .events
        .iter()
        .find(|e| e.event == "disarmed")
        .expect("a disarmed event");
    // Seen with the first HEARTBEAT after 4.5 s.
    assert!(e.t_s <= 5.05, "{}", e.t_s);
    assert!(o
        .records
        .iter()
        .filter(|r| r.t_s > e.t_s)
        .all(|r| r.setpoint.is_none()));
}

#[test]
fn foreign_duplicate_and_late_messages_are_counted_not_used() {
    let mut c = Companion::new(config());
    let sim = head_on(Autopilot::ArduPilot);
    let h = |system_id, sequence| MavHeader {
        system_id,
        component_id: 1,
        sequence,
    };
    c.handle(&h(1, 10), &sim.heartbeat(), 0.0);
    c.handle(&h(1, 11), &sim.position(), 0.0);
    c.handle(&h(1, 11), &sim.position(), 0.01); // duplicate
    c.handle(&h(1, 13), &sim.heartbeat(), 0.02); // 12 lost
    c.handle(&h(1, 12), &sim.heartbeat(), 0.03); // late
    c.handle(&h(7, 1), &sim.position(), 0.04); // another system
    assert_eq!(c.counters.duplicates, 1);
    assert_eq!(c.counters.late, 1);
    assert_eq!(c.counters.sequence_gaps, 1);
    assert_eq!(c.counters.foreign_system, 1);
    assert_eq!(c.counters.accepted, 3);
}

#[test]
fn bad_values_never_panic_nor_reach_the_law() {
    let mut c = Companion::new(config());
    let sim = head_on(Autopilot::ArduPilot);
    let mut seq = 0u8;
    let mut h = || {
        seq = seq.wrapping_add(1);
        MavHeader {
            system_id: 1,
            component_id: 1,
            sequence: seq,
        }
    };
    c.handle(&h(), &sim.heartbeat(), 0.0);
    let MavMessage::GLOBAL_POSITION_INT(mut p) = sim.position() else {
        unreachable!()
    };
    p.lat = i32::MAX;
    c.handle(&h(), &MavMessage::GLOBAL_POSITION_INT(p), 0.0);
    assert_eq!(c.counters.invalid_values, 1);
    c.handle(&h(), &sim.position(), 0.1);
    let MavMessage::ADSB_VEHICLE(mut a) = sim.adsb(1, DVec3::ZERO, DVec3::ZERO) else {
        unreachable!()
    };
    a.heading = 40000;
    c.handle(&h(), &MavMessage::ADSB_VEHICLE(a.clone()), 0.1);
    a.heading = 0;
    a.flags = AdsbFlags::ADSB_FLAGS_VALID_COORDS;
    c.handle(&h(), &MavMessage::ADSB_VEHICLE(a), 0.1);
    assert_eq!(c.counters.adsb_incomplete, 1);
    let out = c.tick(0.15);
    assert!(out.record.intruders.is_empty());
    assert!(out.record.own.is_some());
}

#[test]
fn obstacle_sensor_track_is_confirmed_then_avoided() {
    // A non-cooperative intruder seen by a sensor that reports its offset in
    // NED axes at 10 Hz (noise-free here): the EKF confirms it and the law
    // acts on it.
    let mut c = Companion::new(config());
    let mut sim = head_on(Autopilot::ArduPilot);
    let mut acted = false;
    for k in 0..600u64 {
        let t = sim.t;
        if k % 100 == 0 {
            let (h, m) = (sim.header(), sim.heartbeat());
            c.handle(&h, &m, t);
        }
        if k % 10 == 0 {
            let (h, m) = (sim.header(), sim.position());
            c.handle(&h, &m, t);
            let los = enu_to_ned(sim.intruder_p - sim.own_p);
            let m = MavMessage::OBSTACLE_DISTANCE_3D(
                mavlink::dialects::ardupilotmega::OBSTACLE_DISTANCE_3D_DATA {
                    time_boot_ms: (t * 1000.0).round() as u32 + 10_000,
                    x: los.x as f32,
                    y: los.y as f32,
                    z: los.z as f32,
                    min_distance: 0.5,
                    max_distance: 300.0,
                    obstacle_id: 3,
                    sensor_type:
                        mavlink::dialects::ardupilotmega::MavDistanceSensor::MAV_DISTANCE_SENSOR_RADAR,
                    frame: MavFrame::MAV_FRAME_LOCAL_OFFSET_NED,
                },
            );
            let h = sim.header();
            c.handle(&h, &m, t);
        }
        if k % 5 == 0 {
            let out = c.tick(t);
            acted |= out
                .record
                .law
                .as_ref()
                .is_some_and(|l| l.intruder == "obstacle:3");
            for m in &out.messages {
                sim.receive(m, &mut c);
            }
        }
        sim.step();
    }
    assert!(acted);
    assert!(sim.min_separation >= 25.0, "{}", sim.min_separation);
}

#[test]
fn logged_decisions_replay_exactly() {
    let o = fly(crossing(Autopilot::ArduPilot), config(), 20.0);
    let s = config().law;
    let mut replayed = 0;
    for r in &o.records {
        // Round trip through JSON, as a log reader would.
        let line =
            serde_json::to_string(&crate::log::LogLine::Decision(Box::new(r.clone()))).unwrap();
        let crate::log::LogLine::Decision(back) = serde_json::from_str(&line).unwrap() else {
            panic!("not a decision");
        };
        assert_eq!(*back, *r);
        let again = crate::log::replay(&back, &s);
        assert_eq!(again.as_ref().map(|a| &a.0), back.law.as_ref());
        if let (Some((_, sp)), Some(logged)) = (&again, &back.setpoint) {
            assert_eq!(sp, logged);
            replayed += 1;
        }
    }
    assert!(replayed > 10, "{replayed}");
}

#[test]
fn sequence_window_wraps() {
    let mut w = SequenceWindow::new(250, 0.0);
    for (s, expect_new) in [
        (252u8, true),
        (3, true),
        (251, false),
        (252, false),
        (4, true),
    ] {
        let v = w.check(s, 0.1);
        assert_eq!(matches!(v, SeqVerdict::New { .. }), expect_new, "seq {s}");
    }
}

#[test]
fn body_frame_rotation_by_hand() {
    // Yawed 90° (nose east): 10 m ahead is 10 m east.
    let v = body_to_ned(
        DVec3::new(10.0, 0.0, 0.0),
        0.0,
        0.0,
        core::f64::consts::FRAC_PI_2,
    );
    assert!((v - DVec3::new(0.0, 10.0, 0.0)).length() < 1e-12);
    // Pitched up 90°: ahead is up (−down).
    let v = body_to_ned(
        DVec3::new(10.0, 0.0, 0.0),
        0.0,
        core::f64::consts::FRAC_PI_2,
        0.0,
    );
    assert!((v - DVec3::new(0.0, 0.0, -10.0)).length() < 1e-12);
}

#[test]
fn config_errors_name_the_option() {
    let mut c = config();
    c.rate_hz = 0.0;
    assert!(c.validate().unwrap_err().to_string().contains("--rate"));
    let mut c = config();
    c.law.zone_radius_m = 20.0;
    assert!(c
        .validate()
        .unwrap_err()
        .to_string()
        .contains("--zone-radius"));
    assert!(config().validate().is_ok());
    assert_eq!(config().law.zone_radius_m, 150.0);
    assert_eq!(setpoint_type_mask().bits(), 3079);
}
