//! Message-in → setpoint-out latency of the companion.
//!
//! The companion is avoiding (ArduPilot, GUIDED) a head-on ADS-B intruder
//! 100 m ahead, with 0 or 99 further tracks far away. One iteration is what
//! the run loop does when a GLOBAL_POSITION_INT arrives and a law period is
//! due: decode the frame, handle the message, run the period (tracks,
//! priority, law, saturation, setpoint) and serialise the
//! SET_POSITION_TARGET_LOCAL_NED frame. `udp_loopback` adds the kernel: the
//! frame is sent from a socket to the companion's `udpin` link, and the
//! iteration ends when the setpoint datagram is back at that socket (both
//! ends on one thread). The decision log, written after the sends, is not
//! timed.
//!
//! Criterion reports the mean per iteration; p50 and p99 of the individual
//! iterations are printed after each benchmark.

use std::net::UdpSocket;
use std::time::{Duration, Instant};

use criterion::{criterion_group, criterion_main, Criterion};
use evade_core::DVec3;
use evade_mavlink::codec::{encode, Decoder};
use evade_mavlink::dialect::{
    AdsbAltitudeType, AdsbEmitterType, AdsbFlags, MavAutopilot, MavMessage, MavModeFlag, MavState,
    MavType, ADSB_VEHICLE_DATA, GLOBAL_POSITION_INT_DATA, HEARTBEAT_DATA,
};
use evade_mavlink::geo::{enu_to_ned, Geodetic, LocalFrame};
use evade_mavlink::{Companion, Config, Endpoint, Link, Phase};
use evade_sim::Preset;
use mavlink::MavHeader;

const ORIGIN: Geodetic = Geodetic {
    lat_deg: 47.397742,
    lon_deg: 8.545594,
    alt_m: 488.0,
};

fn header(sequence: u8) -> MavHeader {
    MavHeader {
        system_id: 1,
        component_id: 1,
        sequence,
    }
}

fn position(boot_ms: u32, p: DVec3, v: DVec3) -> MavMessage {
    let g = LocalFrame::new(ORIGIN).to_geodetic(p);
    let v = enu_to_ned(v) * 100.0;
    MavMessage::GLOBAL_POSITION_INT(GLOBAL_POSITION_INT_DATA {
        time_boot_ms: boot_ms,
        lat: (g.lat_deg * 1e7).round() as i32,
        lon: (g.lon_deg * 1e7).round() as i32,
        alt: (g.alt_m * 1000.0).round() as i32,
        relative_alt: 30_000,
        vx: v.x.round() as i16,
        vy: v.y.round() as i16,
        vz: v.z.round() as i16,
        hdg: 0,
    })
}

fn adsb(icao: u32, p: DVec3, course_deg: f64) -> MavMessage {
    let g = LocalFrame::new(ORIGIN).to_geodetic(p);
    MavMessage::ADSB_VEHICLE(ADSB_VEHICLE_DATA {
        ICAO_address: icao,
        lat: (g.lat_deg * 1e7).round() as i32,
        lon: (g.lon_deg * 1e7).round() as i32,
        altitude: (g.alt_m * 1000.0).round() as i32,
        heading: (course_deg * 100.0) as u16,
        hor_velocity: 1000,
        ver_velocity: 0,
        flags: AdsbFlags::ADSB_FLAGS_VALID_COORDS
            | AdsbFlags::ADSB_FLAGS_VALID_ALTITUDE
            | AdsbFlags::ADSB_FLAGS_VALID_HEADING
            | AdsbFlags::ADSB_FLAGS_VALID_VELOCITY,
        squawk: 1200,
        altitude_type: AdsbAltitudeType::ADSB_ALTITUDE_TYPE_GEOMETRIC,
        callsign: "BENCH".into(),
        emitter_type: AdsbEmitterType::ADSB_EMITTER_TYPE_LIGHT,
        tslc: 0,
    })
}

/// A companion avoiding the head-on intruder, with `extra` far tracks; the
/// clock at `t` s, the autopilot at boot time `boot_ms`.
fn avoiding(extra: u32) -> (Companion, f64, u32) {
    let mut c = Companion::new(Config::new(Preset::Multirotor, 25.0));
    let own_v = DVec3::new(0.0, 10.0, 0.0);
    let mut seq = 0u8;
    let mut feed = |c: &mut Companion, m: &MavMessage, t: f64| {
        seq = seq.wrapping_add(1);
        c.handle(&header(seq), m, t);
    };
    let hb = MavMessage::HEARTBEAT(HEARTBEAT_DATA {
        custom_mode: 4, // GUIDED
        mavtype: MavType::MAV_TYPE_QUADROTOR,
        autopilot: MavAutopilot::MAV_AUTOPILOT_ARDUPILOTMEGA,
        base_mode: MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
            | MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED,
        system_status: MavState::MAV_STATE_ACTIVE,
        mavlink_version: 3,
    });
    feed(&mut c, &hb, 0.0);
    feed(
        &mut c,
        &position(10_000, DVec3::new(0.0, 0.0, 30.0), own_v),
        0.0,
    );
    feed(&mut c, &adsb(1, DVec3::new(0.0, 100.0, 30.0), 180.0), 0.0);
    for k in 0..extra {
        let b = f64::from(k) * 0.063;
        let p = DVec3::new(800.0 * libm::sin(b), 800.0 * libm::cos(b), 60.0);
        feed(&mut c, &adsb(0x100 + k, p, 90.0), 0.0);
    }
    let _ = c.tick(0.001);
    assert_eq!(c.phase(), Phase::Avoiding);
    (c, 0.001, 10_000)
}

fn percentiles(name: &str, mut samples: Vec<Duration>) {
    samples.sort();
    if samples.is_empty() {
        return;
    }
    let at = |q: f64| samples[((samples.len() - 1) as f64 * q) as usize];
    eprintln!(
        "{name}: p50 {:.1} µs, p99 {:.1} µs, max {:.1} µs over {} iterations",
        at(0.5).as_secs_f64() * 1e6,
        at(0.99).as_secs_f64() * 1e6,
        at(1.0).as_secs_f64() * 1e6,
        samples.len()
    );
}

/// Each iteration: a fresh position frame 1 ms (boot time and clock) after
/// the previous; the state goes back to the prepared one every 500
/// iterations so the geometry stays that of the prepared encounter.
fn frames(prepared: &(Companion, f64, u32), i: u64) -> (Option<Companion>, f64, Vec<u8>) {
    let k = (i % 500) as u32 + 1;
    let reset = (i % 500 == 0).then(|| prepared.0.clone());
    let t = prepared.1 + f64::from(k) * 1e-3;
    let p = DVec3::new(0.0, 0.01 * f64::from(k), 30.0);
    let mut bytes = Vec::new();
    encode(
        &mut bytes,
        header((k % 256) as u8),
        &position(prepared.2 + k, p, DVec3::new(0.0, 10.0, 0.0)),
    );
    (reset, t, bytes)
}

fn in_process(c: &mut Criterion, extra: u32) {
    let name = format!("in_process/{}_tracks", extra + 1);
    let prepared = avoiding(extra);
    let mut samples = Vec::new();
    c.bench_function(&name, |b| {
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            let mut comp = prepared.0.clone();
            let mut decoder = Decoder::new();
            let mut out = Vec::with_capacity(256);
            for i in 0..iters {
                let (reset, t, bytes) = frames(&prepared, i);
                if let Some(r) = reset {
                    comp = r;
                }
                let start = Instant::now();
                decoder.push(&bytes);
                while let Some((h, m)) = decoder.next_message() {
                    comp.handle(&h, &m, t);
                }
                let result = comp.tick(t);
                out.clear();
                for m in &result.messages {
                    encode(&mut out, header(0), m);
                }
                let took = start.elapsed();
                assert!(!out.is_empty());
                total += took;
                samples.push(took);
                drop(result);
            }
            total
        })
    });
    percentiles(&name, samples);
}

fn udp_loopback(c: &mut Criterion, extra: u32) {
    let name = format!("udp_loopback/{}_tracks", extra + 1);
    let prepared = avoiding(extra);
    let mut link = Link::open(&Endpoint::UdpIn("127.0.0.1:0".parse().unwrap())).unwrap();
    let addr = link.local_udp_address().unwrap();
    let autopilot = UdpSocket::bind("127.0.0.1:0").unwrap();
    autopilot
        .set_read_timeout(Some(Duration::from_secs(1)))
        .unwrap();
    let mut samples = Vec::new();
    c.bench_function(&name, |b| {
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            let mut comp = prepared.0.clone();
            let mut decoder = Decoder::new();
            let mut out = Vec::with_capacity(256);
            let mut buf = vec![0u8; 2048];
            let mut back = [0u8; 512];
            for i in 0..iters {
                let (reset, t, bytes) = frames(&prepared, i);
                if let Some(r) = reset {
                    comp = r;
                }
                let start = Instant::now();
                autopilot.send_to(&bytes, addr).unwrap();
                let n = link.recv(&mut buf, Duration::from_secs(1)).unwrap();
                decoder.push(&buf[..n]);
                while let Some((h, m)) = decoder.next_message() {
                    comp.handle(&h, &m, t);
                }
                let result = comp.tick(t);
                for m in &result.messages {
                    out.clear();
                    encode(&mut out, header(0), m);
                    link.send(&out).unwrap();
                }
                // Every message the tick sent comes back (the setpoint).
                for _ in &result.messages {
                    autopilot.recv(&mut back).unwrap();
                }
                let took = start.elapsed();
                total += took;
                samples.push(took);
            }
            total
        })
    });
    percentiles(&name, samples);
}

fn benches(c: &mut Criterion) {
    for extra in [0, 99] {
        in_process(c, extra);
        udp_loopback(c, extra);
    }
}

criterion_group! {
    name = latency;
    config = Criterion::default()
        .sample_size(30)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    targets = benches
}
criterion_main!(latency);
