//! The companion against real MAVLink peers: `tests/python/peer.py`, a
//! pymavlink vehicle (ArduPilot-copter-like or PX4-like) with ADS-B traffic,
//! over UDP loopback, in real time.
//!
//! The peers need Python with pymavlink. The tests find the interpreter in
//! `EVADE_PYTHON` (CI sets it to its virtual environment's python). Without
//! it they are skipped with a message, except under CI (`CI` set), where a
//! missing interpreter is a failure. To run them locally:
//!
//! ```sh
//! python3 -m venv /tmp/evade-venv && /tmp/evade-venv/bin/pip install pymavlink
//! EVADE_PYTHON=/tmp/evade-venv/bin/python cargo test -p evade-mavlink --release --test pymavlink
//! ```

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use evade_mavlink::log::{read, DecisionRecord, LogLine};
use evade_mavlink::{run_on, Config, Counters, Endpoint, Link};
use evade_sim::Preset;
use serde_json::Value;

fn python() -> Option<PathBuf> {
    match std::env::var_os("EVADE_PYTHON") {
        Some(p) => Some(PathBuf::from(p)),
        None if std::env::var_os("CI").is_some() => {
            panic!("EVADE_PYTHON is not set: CI must provide a python with pymavlink")
        }
        None => {
            eprintln!("skipped: set EVADE_PYTHON to a python with pymavlink to run this test");
            None
        }
    }
}

struct Flight {
    peer: Value,
    log: Vec<LogLine>,
    counters: Counters,
}

impl Flight {
    fn decisions(&self) -> impl Iterator<Item = &DecisionRecord> {
        self.log.iter().filter_map(|l| match l {
            LogLine::Decision(d) => Some(d.as_ref()),
            _ => None,
        })
    }

    fn events(&self) -> Vec<(f64, String)> {
        self.log
            .iter()
            .filter_map(|l| match l {
                LogLine::Event(e) => Some((e.t_s, e.event.clone())),
                _ => None,
            })
            .collect()
    }

    fn f(&self, key: &str) -> f64 {
        self.peer[key]
            .as_f64()
            .unwrap_or_else(|| panic!("{key} missing in {}", self.peer))
    }

    fn texts(&self) -> Vec<String> {
        self.peer["statustexts"]
            .as_array()
            .map(|a| {
                a.iter()
                    .filter_map(|x| x[1].as_str().map(str::to_string))
                    .collect()
            })
            .unwrap_or_default()
    }

    fn modes(&self) -> Vec<String> {
        self.peer["modes"]
            .as_array()
            .map(|a| {
                a.iter()
                    .filter_map(|x| x[1].as_str().map(str::to_string))
                    .collect()
            })
            .unwrap_or_default()
    }
}

/// One flight of a test: `peer.py ARGS` against the companion with its
/// configuration, over UDP (the companion on `udpin`) or, with `tcp`, over
/// TCP (the peer a server, the companion on `tcpout`).
struct Spec {
    test: &'static str,
    args: &'static [&'static str],
    config: fn() -> Config,
    tcp: bool,
}

/// Every test's flight. They fly in real time (14–20 s each) and wait on
/// the clock, not on the processor (the eleven at once use about a fifth
/// of two cores), so the first test to ask for its flight starts those of
/// every selected test at once and each test then checks its own: 21 s for
/// the eleven instead of 99 s two at a time, as the test harness runs
/// tests on two cores.
const FLIGHTS: &[Spec] = &[
    Spec {
        test: "ardupilot_head_on",
        args: &["--autopilot", "ardupilot", "--scenario", "head-on"],
        config,
        tcp: false,
    },
    Spec {
        // The other transport and the other mode message: the companion
        // connects to the vehicle's TCP server and switches modes with
        // SET_MODE.
        test: "ardupilot_crossing_90_over_tcp_with_set_mode",
        args: &[
            "--autopilot",
            "ardupilot",
            "--scenario",
            "crossing",
            "--duration",
            "15",
        ],
        config: || {
            let mut c = config();
            c.mode_message = evade_mavlink::modes::ModeMessage::SetMode;
            c
        },
        tcp: true,
    },
    Spec {
        test: "px4_head_on_streams_setpoints_before_offboard",
        args: &["--autopilot", "px4", "--scenario", "head-on"],
        config,
        tcp: false,
    },
    Spec {
        test: "px4_crossing_90",
        args: &[
            "--autopilot",
            "px4",
            "--scenario",
            "crossing",
            "--duration",
            "15",
        ],
        config,
        tcp: false,
    },
    Spec {
        // No transponder: a radar on the vehicle reports the intruder's
        // offset (OBSTACLE_DISTANCE_3D, σ 1 m and 1°) at 10 Hz; the EKF
        // tracks it and the law acts once the track is confirmed.
        test: "non_cooperative_radar_track_head_on",
        args: &[
            "--autopilot",
            "ardupilot",
            "--sensor",
            "obstacle",
            "--seed",
            "11",
        ],
        config,
        tcp: false,
    },
    Spec {
        // 20 s, not 14: the mode is given back at 10-11 s and the companion
        // ends the episode on the HEARTBEAT that shows it; at 1 Hz with a
        // fifth of them lost, three lost in a row left the 14 s flight
        // ending before the confirmation (a CI failure: "avoidance-end"
        // missing, the vehicle already back in AUTO). Now nine HEARTBEATs
        // follow the restore; all nine lost: 0.2^9 ≈ 5e-7.
        test: "twenty_percent_loss_both_ways",
        args: &[
            "--autopilot",
            "ardupilot",
            "--loss",
            "0.2",
            "--seed",
            "7",
            "--duration",
            "20",
        ],
        config,
        tcp: false,
    },
    Spec {
        test: "duplicates_and_reordering_are_dropped",
        args: &[
            "--autopilot",
            "px4",
            "--scenario",
            "crossing",
            "--duration",
            "15",
            "--duplicate",
            "0.2",
            "--reorder",
            "0.1",
            "--seed",
            "3",
        ],
        config,
        tcp: false,
    },
    Spec {
        test: "garbage_bytes_corrupted_frames_and_a_foreign_system",
        args: &[
            "--autopilot",
            "ardupilot",
            "--garbage",
            "0.3",
            "--corrupt",
            "0.05",
            "--foreign",
            "--seed",
            "5",
        ],
        config,
        tcp: false,
    },
    Spec {
        // The intruder's ADS-B stops 4 s in, during the avoidance.
        test: "stale_traffic_gives_no_command_and_a_statustext",
        args: &[
            "--autopilot",
            "ardupilot",
            "--adsb-stop",
            "4.0",
            "--check-accel-after",
            "5.8",
        ],
        config,
        tcp: false,
    },
    Spec {
        // The link goes down both ways from 3 s to 7 s, mid-avoidance.
        test: "link_loss_mid_avoidance_stops_commanding",
        args: &["--autopilot", "px4", "--link-down", "3.0", "7.0"],
        config,
        tcp: false,
    },
    Spec {
        test: "hundred_simultaneous_adsb_tracks",
        args: &[
            "--autopilot",
            "ardupilot",
            "--scenario",
            "crossing",
            "--duration",
            "15",
            "--extra-tracks",
            "99",
        ],
        config,
        tcp: false,
    },
];

/// The flight of test `test` (from [`FLIGHTS`]), or `None` when no python
/// is given (the test is skipped). The first call starts the flights of
/// every test this run selects ([`selected`]); a flight that failed fails
/// its test with the flight's own panic message.
fn flight(test: &str) -> Option<Flight> {
    static FLYING: Mutex<Option<HashMap<&'static str, JoinHandle<Flight>>>> = Mutex::new(None);
    let python = python()?;
    let start = |s: &'static Spec| {
        let python = python.clone();
        std::thread::spawn(move || fly(&python, s))
    };
    let handle = {
        let mut flying = FLYING.lock().unwrap_or_else(|e| e.into_inner());
        let flying = flying.get_or_insert_with(|| {
            let chosen = selected();
            FLIGHTS
                .iter()
                .filter(|s| chosen(s.test))
                .map(|s| (s.test, start(s)))
                .collect()
        });
        match flying.remove(test) {
            Some(h) => h,
            None => start(
                FLIGHTS
                    .iter()
                    .find(|s| s.test == test)
                    .unwrap_or_else(|| panic!("no flight for {test} in FLIGHTS")),
            ),
        }
    };
    match handle.join() {
        Ok(f) => Some(f),
        // The flight's own message, panicked again in this test's thread,
        // so that the harness shows it with this test (the flight's thread
        // printed it where the test that started it writes).
        Err(panic) => {
            let message = panic
                .downcast_ref::<String>()
                .map(String::as_str)
                .or_else(|| panic.downcast_ref::<&str>().copied())
                .unwrap_or("(no message)");
            panic!("the flight of {test} failed: {message}")
        }
    }
}

/// Which tests the harness's command line selects: its filters (a test
/// whose name contains one, or equals one with `--exact`) less its
/// `--skip` patterns, as libtest reads them. Flags it does not name are
/// passed over, so at worst a flight is started that no test waits for.
fn selected() -> impl Fn(&str) -> bool {
    let (mut filters, mut skips, mut exact) = (Vec::new(), Vec::new(), false);
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--exact" => exact = true,
            "--skip" => skips.extend(args.next()),
            "--test-threads" | "--format" | "--color" | "--logfile" | "-Z" | "--shuffle-seed" => {
                args.next();
            }
            _ if a.starts_with('-') => {}
            _ => filters.push(a),
        }
    }
    move |test: &str| {
        let hit = |p: &String| {
            if exact {
                test == p
            } else {
                test.contains(p.as_str())
            }
        };
        (filters.is_empty() || filters.iter().any(hit)) && !skips.iter().any(hit)
    }
}

/// Flies `spec` with `python`.
fn fly(python: &Path, spec: &Spec) -> Flight {
    let dir = tempfile::tempdir().expect("a temporary directory");
    let log_path = dir.path().join("decisions.jsonl");
    let out_path = dir.path().join("peer.json");
    let (mut link, port) = if spec.tcp {
        // A free port for the peer's server.
        let port = std::net::TcpListener::bind("127.0.0.1:0")
            .and_then(|l| l.local_addr())
            .unwrap()
            .port();
        let link = Link::open(&Endpoint::TcpOut(format!("127.0.0.1:{port}"))).unwrap();
        (link, port)
    } else {
        let link = Link::open(&Endpoint::UdpIn("127.0.0.1:0".parse().unwrap())).unwrap();
        let port = link.local_udp_address().unwrap().port();
        (link, port)
    };
    let stop = Arc::new(AtomicBool::new(false));
    let companion = {
        let stop = stop.clone();
        let log_path = log_path.clone();
        let config = (spec.config)();
        std::thread::spawn(move || {
            run_on(
                config,
                &mut link,
                Some(&log_path),
                &stop,
                Some(Duration::from_secs(90)),
            )
        })
    };
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/peer.py");
    let mut child = Command::new(python)
        .arg(&script)
        .arg("--port")
        .arg(port.to_string())
        .arg("--out")
        .arg(&out_path)
        .args(spec.tcp.then_some("--tcp"))
        .args(spec.args)
        .spawn()
        .unwrap_or_else(|e| panic!("cannot start {}: {e}", python.display()));
    let deadline = Instant::now() + Duration::from_secs(80);
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            panic!("the peer did not finish in time");
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    stop.store(true, Ordering::Relaxed);
    let counters = companion
        .join()
        .expect("the companion thread")
        .expect("the companion run");
    assert!(status.success(), "peer failed: {status}");
    let peer: Value =
        serde_json::from_str(&std::fs::read_to_string(&out_path).expect("peer output")).unwrap();
    assert!(peer.get("error").is_none(), "peer: {}", peer["error"]);
    let log = read(&log_path).expect("a readable log");
    Flight {
        peer,
        log,
        counters,
    }
}

fn config() -> Config {
    Config::new(Preset::Multirotor, 25.0)
}

/// No violation of R at any peer step, the guided mode entered, the mission
/// mode back at the end, STATUSTEXT at start and end, every setpoint within
/// the multirotor limits with the velocity + acceleration type mask.
fn assert_encounter(f: &Flight, guided: &str) {
    assert_encounter_on(f, guided, true);
}

/// [`assert_encounter`]; on a lossy link a STATUSTEXT (sent once, as MAVLink
/// does) may be lost, so only the log's events are required.
fn assert_encounter_on(f: &Flight, guided: &str, texts_arrive: bool) {
    let sep = f.f("min_separation_m");
    eprintln!(
        "min separation {sep:.2} m, modes {}, texts {:?}, counters {:?}, events {:?}",
        f.peer["modes"],
        f.texts(),
        f.counters,
        f.events()
    );
    assert!(sep >= 25.0, "violation: {sep:.2} m < R = 25 m");
    let modes = f.modes();
    assert!(
        modes.iter().any(|m| m == guided),
        "never in {guided}: {modes:?}"
    );
    assert_eq!(
        f.peer["final_mode"], f.peer["initial_mode"],
        "mode not restored: {modes:?}"
    );
    let texts = f.texts();
    if texts_arrive {
        assert!(
            texts.iter().any(|t| t.starts_with("evade: avoiding")),
            "{texts:?}"
        );
        assert!(
            texts
                .iter()
                .any(|t| t.starts_with("evade: avoidance ended")),
            "{texts:?}"
        );
    }
    let events = f.events();
    assert!(
        events.iter().any(|(_, e)| e == "avoidance-start"),
        "{events:?}"
    );
    assert!(
        events.iter().any(|(_, e)| e == "avoidance-end"),
        "{events:?}"
    );
    assert!(f.f("setpoints") > 20.0);
    assert_eq!(f.f("bad_type_mask"), 0.0);
    assert_eq!(f.f("bad_frame"), 0.0);
    assert!(f.f("max_setpoint_accel_mps2") <= 5.0 + 1e-4);
    assert!(f.f("max_setpoint_speed_mps") <= 15.0 + 1e-4);
    assert!(f.f("max_setpoint_climb_mps") <= 5.0 + 1e-4);
    assert!(f.f("max_setpoint_descent_mps") <= 3.0 + 1e-4);
    // The companion's own HEARTBEAT: an onboard controller (18).
    assert!(f.f("companion_heartbeats") >= 8.0);
    assert_eq!(f.f("companion_heartbeat_type"), 18.0);
    // The log: a start line, decisions at the rate, an end line.
    assert!(matches!(f.log.first(), Some(LogLine::Start { .. })));
    assert!(matches!(f.log.last(), Some(LogLine::End(_))));
    // Every decision replays from its logged inputs, bit for bit.
    let Some(LogLine::Start { law, .. }) = f.log.first() else {
        panic!("no start line");
    };
    for d in f.decisions() {
        let again = evade_mavlink::log::replay(d, law);
        assert_eq!(
            again.as_ref().map(|a| &a.0),
            d.law.as_ref(),
            "at {} s",
            d.t_s
        );
        if let (Some((_, sp)), Some(logged)) = (&again, &d.setpoint) {
            assert_eq!(sp, logged, "at {} s", d.t_s);
        }
    }
    let n = f.decisions().count() as f64;
    let duration = f.f("overrun_s") + 14.0;
    assert!(n > 0.8 * 20.0 * duration.min(14.0), "{n} decisions");
}

#[test]
fn ardupilot_head_on() {
    let Some(f) = flight("ardupilot_head_on") else {
        return;
    };
    assert_encounter(&f, "GUIDED");
}

#[test]
fn ardupilot_crossing_90_over_tcp_with_set_mode() {
    let Some(f) = flight("ardupilot_crossing_90_over_tcp_with_set_mode") else {
        return;
    };
    assert_encounter(&f, "GUIDED");
    assert!(f.f("mode_requests") >= 2.0);
}

#[test]
fn px4_head_on_streams_setpoints_before_offboard() {
    let Some(f) = flight("px4_head_on_streams_setpoints_before_offboard") else {
        return;
    };
    assert_encounter(&f, "OFFBOARD");
    assert!(f.f("setpoints_before_first_offboard_request") >= 3.0);
    assert_eq!(f.f("refused_requests"), 0.0);
}

#[test]
fn px4_crossing_90() {
    let Some(f) = flight("px4_crossing_90") else {
        return;
    };
    assert_encounter(&f, "OFFBOARD");
}

#[test]
fn non_cooperative_radar_track_head_on() {
    let Some(f) = flight("non_cooperative_radar_track_head_on") else {
        return;
    };
    assert_encounter(&f, "GUIDED");
    assert!(f
        .decisions()
        .any(|d| d.law.as_ref().is_some_and(|l| l.intruder == "obstacle:7")));
    // One pass, one episode: the recovery is judged on the law's own
    // margin, so the mission given back is not taken again (a regression).
    let starts = f
        .events()
        .iter()
        .filter(|(_, e)| e == "avoidance-start")
        .count();
    assert_eq!(starts, 1, "{:?}", f.events());
    assert!(f.counters.obstacle_rejected == 0, "{:?}", f.counters);
}

#[test]
fn twenty_percent_loss_both_ways() {
    let Some(f) = flight("twenty_percent_loss_both_ways") else {
        return;
    };
    assert_encounter_on(&f, "GUIDED", false);
    // The companion saw the holes in the sequence.
    assert!(f.counters.sequence_gaps > 20, "{:?}", f.counters);
}

#[test]
fn duplicates_and_reordering_are_dropped() {
    let Some(f) = flight("duplicates_and_reordering_are_dropped") else {
        return;
    };
    assert_encounter(&f, "OFFBOARD");
    assert!(f.counters.duplicates > 20, "{:?}", f.counters);
    assert!(f.counters.late > 10, "{:?}", f.counters);
}

#[test]
fn garbage_bytes_corrupted_frames_and_a_foreign_system() {
    let Some(f) = flight("garbage_bytes_corrupted_frames_and_a_foreign_system") else {
        return;
    };
    assert_encounter(&f, "GUIDED");
    let c = &f.counters;
    assert!(c.decode.discarded_bytes() > 1000, "{c:?}");
    assert!(c.foreign_system > 100, "{c:?}");
    // The foreign vehicle 60 m east never became an intruder nor the
    // ownship.
    for d in f.decisions() {
        assert!(d.intruders.iter().all(|i| i.id.starts_with("adsb:")));
    }
}

#[test]
fn stale_traffic_gives_no_command_and_a_statustext() {
    let Some(f) = flight("stale_traffic_gives_no_command_and_a_statustext") else {
        return;
    };
    let texts = f.texts();
    assert!(
        texts.iter().any(|t| t.contains("stale")),
        "no stale STATUSTEXT: {texts:?}"
    );
    let events = f.events();
    let stale_t = events
        .iter()
        .find(|(_, e)| e == "traffic-stale")
        .map(|(t, _)| *t)
        .expect("a traffic-stale event");
    // After the stale event no decision commands against the silent track.
    for d in f.decisions().filter(|d| d.t_s > stale_t) {
        assert!(
            d.law.is_none(),
            "a command at {:.2} s from stale traffic",
            d.t_s
        );
    }
    // What the vehicle received after the time-out (1.5 s) plus transit held
    // the velocity: zero acceleration.
    assert_eq!(f.f("nonzero_accel_after"), 0.0);
    // The recovery then gave the vehicle back to AUTO.
    assert_eq!(f.peer["final_mode"], f.peer["initial_mode"]);
}

#[test]
fn link_loss_mid_avoidance_stops_commanding() {
    let Some(f) = flight("link_loss_mid_avoidance_stops_commanding") else {
        return;
    };
    let events = f.events();
    eprintln!("modes {:?}, events {events:?}", f.peer["modes"]);
    let lost = events
        .iter()
        .find(|(_, e)| e == "link-lost")
        .map(|(t, _)| *t)
        .expect("a link-lost event");
    // Nothing was sent between the companion noticing and the link's return.
    let sent_while_lost = f
        .decisions()
        .filter(|d| d.phase == "link-lost" && d.setpoint.is_some())
        .count();
    assert_eq!(sent_while_lost, 0);
    // The peer saw at most the setpoints of the stale time-out window.
    let window = 1.5 * 20.0 + 4.0;
    assert!(
        f.f("setpoints_during_outage") <= window,
        "{} setpoints during the outage",
        f.f("setpoints_during_outage")
    );
    // PX4's offboard-loss failsafe acted (AUTO.LOITER), and the companion
    // stood down when the link came back instead of fighting it.
    assert!(
        f.modes().iter().any(|m| m == "AUTO.LOITER"),
        "{:?}",
        f.modes()
    );
    assert!(events
        .iter()
        .any(|(t, e)| e == "link-restored" && *t > lost));
    assert_eq!(f.peer["final_mode"], "AUTO.LOITER");
}

#[test]
fn hundred_simultaneous_adsb_tracks() {
    let Some(f) = flight("hundred_simultaneous_adsb_tracks") else {
        return;
    };
    assert_encounter(&f, "GUIDED");
    let most = f.decisions().map(|d| d.intruders.len()).max().unwrap_or(0);
    assert_eq!(most, 100);
    let mut us: Vec<f64> = f.decisions().map(|d| d.compute_us).collect();
    us.sort_by(f64::total_cmp);
    let p99 = us[(us.len() * 99) / 100];
    eprintln!("tick with 100 tracks: p99 {p99:.0} µs (law, setpoint, sends)");
    assert!(p99 < 20_000.0, "p99 tick {p99} µs");
}
