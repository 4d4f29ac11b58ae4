//! Speed of the model: one command, one full assessment, priority over 1,000
//! intruders, and the batch entry points against a loop of scalar calls on
//! the same intruders (`batch/*`, per-intruder throughput). Run with
//! `cargo bench -p evade-core --bench core`.

// The scalar loops index the batch and the output by the same k.
#![allow(clippy::needless_range_loop)]

use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use evade_core::{
    assess, command, screen_pair, select_priority, threat::threat_state, Body, Capability, Command,
    DVec3, Law, LawOptions, LeanCommand, Memory, RelativeBatch, RobustLaw, RobustOptions,
};

/// Deterministic intruders around the ownship (a simple LCG, no dependency).
fn intruders(n: usize) -> Vec<Body> {
    let mut s: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut next = move || {
        s = s
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        ((s >> 11) as f64) / ((1u64 << 53) as f64) * 2.0 - 1.0
    };
    (0..n)
        .map(|_| {
            Body::new(
                DVec3::new(next() * 60.0, next() * 60.0, next() * 20.0),
                DVec3::new(next() * 8.0, next() * 8.0, next() * 2.0),
                10.0,
            )
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let own = Body::new(
        DVec3::new(-2.5, -20.0, 0.0),
        DVec3::new(0.0, 6.0, 0.0),
        10.0,
    );
    let intruder = Body::new(DVec3::new(2.5, 28.0, 0.0), DVec3::new(0.0, -6.0, 0.0), 10.0);
    let options = LawOptions::with_gain(1.0, 5.0);

    c.bench_function("threat_state_only", |b| {
        b.iter(|| {
            let r = black_box(own.position) - black_box(intruder.position);
            let v = black_box(own.velocity) - black_box(intruder.velocity);
            let d = r.length();
            let speed = v.length();
            let y = r.cross(v).length() / speed;
            threat_state(speed, d, y, 25.0)
        })
    });
    c.bench_function("command_one_intruder", |b| {
        b.iter(|| command(black_box(&own), black_box(&intruder), black_box(&options)))
    });
    let law = Law::new(options).expect("valid options");
    c.bench_function("law_command_one_intruder", |b| {
        b.iter(|| black_box(&law).command(black_box(&own), black_box(&intruder)))
    });
    // The robust law (the default profile) under limits its reference
    // plane cannot meet in the time left: it compares its twelve planes.
    let robust = RobustLaw::new(RobustOptions::new(options)).expect("valid options");
    let limits = Capability {
        max_acceleration: 3.0,
        max_turn_rate: 0.3,
        max_climb_rate: 2.0,
        max_descent_rate: 2.0,
        ..Capability::UNLIMITED
    };
    let reply = robust.command(&own, &intruder, None, &limits, Memory::default());
    assert!(reply.command.is_active(), "{reply:?}");
    c.bench_function("robust_command_limit_aware", |b| {
        b.iter(|| {
            black_box(&robust).command(
                black_box(&own),
                black_box(&intruder),
                None,
                black_box(&limits),
                Memory::default(),
            )
        })
    });
    // Engaged on a pass whose reference plane the limits leave whole but
    // which it does not open to the aim in the time left: `command`
    // compares the twelve planes; `command_or_wait`, which the
    // controllers evaluate, finds that none can replace the reference.
    let multirotor = Capability {
        max_acceleration: 5.0,
        max_turn_rate: 1.5,
        max_speed: 15.0,
        max_climb_rate: 5.0,
        max_descent_rate: 3.0,
        ..Capability::UNLIMITED
    };
    let (pass_own, pass_intruder) = (
        Body::new(DVec3::ZERO, DVec3::new(0.0, 10.0, 0.0), 10.0),
        Body::new(DVec3::new(3.0, 45.0, 0.0), DVec3::new(0.0, -5.0, 0.0), 10.0),
    );
    let engaged = Memory { engaged: true };
    let full = robust.command(&pass_own, &pass_intruder, None, &multirotor, engaged);
    let first = robust.command_or_wait(&pass_own, &pass_intruder, None, &multirotor, engaged);
    assert!(
        full.command.is_active() && full.command == first.command,
        "{full:?}"
    );
    for (name, or_wait) in [
        ("robust_engaged_command", false),
        ("robust_engaged_command_or_wait", true),
    ] {
        c.bench_function(name, |b| {
            b.iter(|| {
                let (own, intruder) = (black_box(&pass_own), black_box(&pass_intruder));
                let law = black_box(&robust);
                if or_wait {
                    law.command_or_wait(own, intruder, None, black_box(&multirotor), engaged)
                } else {
                    law.command(own, intruder, None, black_box(&multirotor), engaged)
                }
            })
        });
    }
    c.bench_function("law_command_relative", |b| {
        b.iter(|| {
            black_box(&law).command_relative(
                black_box(own.position - intruder.position),
                black_box(own.velocity - intruder.velocity),
                black_box(own.velocity),
                black_box(20.0),
            )
        })
    });
    c.bench_function("law_lean_command", |b| {
        b.iter(|| {
            black_box(&law).lean_command(
                black_box(own.position - intruder.position),
                black_box(own.velocity - intruder.velocity),
                black_box(own.velocity),
                black_box(20.0),
            )
        })
    });
    c.bench_function("screen_no_angles", |b| {
        b.iter(|| evade_core::screen(black_box(&own), black_box(&intruder), black_box(5.0)))
    });
    c.bench_function("assess_full", |b| {
        b.iter(|| assess(black_box(&own), black_box(&intruder), black_box(5.0)))
    });
    let crowd = intruders(1000);
    c.bench_function("priority_1000_intruders", |b| {
        b.iter(|| select_priority(black_box(&own), black_box(&crowd), black_box(&options)))
    });
}

/// Intruders all inside the evasion zone (d in (R, 2R), R = 25) and on a
/// collision course: every one takes the law's whole path.
fn threats(n: usize) -> Vec<Body> {
    let own_position = DVec3::new(-2.5, -20.0, 0.0);
    let mut s: u64 = 0x2545_F491_4F6C_DD1D;
    let mut next = move || {
        s = s
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        ((s >> 11) as f64) / ((1u64 << 53) as f64)
    };
    (0..n)
        .map(|_| {
            let d = 26.0 + 23.0 * next();
            let lateral = 20.0 * next() - 10.0;
            let position = own_position + DVec3::new(lateral * 0.6, d * 0.99, lateral * 0.4);
            Body::new(position, DVec3::new(0.0, -6.0 - 4.0 * next(), 0.0), 10.0)
        })
        .collect()
}

/// The structure of arrays of `intruders` seen from `own`: r, v, hit radius.
struct Soa {
    r: [Vec<f64>; 3],
    v: [Vec<f64>; 3],
    hit: Vec<f64>,
}

impl Soa {
    fn of(own: &Body, intruders: &[Body]) -> Self {
        let col = |f: &dyn Fn(&Body) -> f64| intruders.iter().map(f).collect::<Vec<f64>>();
        Self {
            r: [
                col(&|b| own.position.x - b.position.x),
                col(&|b| own.position.y - b.position.y),
                col(&|b| own.position.z - b.position.z),
            ],
            v: [
                col(&|b| own.velocity.x - b.velocity.x),
                col(&|b| own.velocity.y - b.velocity.y),
                col(&|b| own.velocity.z - b.velocity.z),
            ],
            hit: col(&|b| own.radius + b.radius),
        }
    }

    fn batch(&self) -> RelativeBatch<'_> {
        RelativeBatch::new(
            [&self.r[0], &self.r[1], &self.r[2]],
            [&self.v[0], &self.v[1], &self.v[2]],
            &self.hit,
        )
        .expect("equal lengths")
    }
}

fn batch(c: &mut Criterion) {
    let own = Body::new(
        DVec3::new(-2.5, -20.0, 0.0),
        DVec3::new(0.0, 6.0, 0.0),
        10.0,
    );
    let law = Law::new(LawOptions::with_gain(1.0, 5.0)).expect("valid options");
    for (set, make) in [
        ("mixed", intruders as fn(usize) -> Vec<Body>),
        ("threats", threats as fn(usize) -> Vec<Body>),
    ] {
        let mut group = c.benchmark_group(format!("batch_{set}"));
        for &n in &[1usize, 16, 256, 4096] {
            let crowd = make(n);
            let soa = Soa::of(&own, &crowd);
            let rel = soa.batch();
            group.throughput(Throughput::Elements(n as u64));
            let mut out = vec![Command::IDLE; n];
            let mut xi = vec![0.0; n];
            group.bench_with_input(
                BenchmarkId::new("scalar_command_relative", n),
                &n,
                |b, _| {
                    b.iter(|| {
                        for k in 0..n {
                            let (r, v, h) = rel.get(k).expect("in range");
                            out[k] = black_box(&law).command_relative(r, v, own.velocity, h);
                        }
                        black_box(&out);
                    })
                },
            );
            group.bench_with_input(BenchmarkId::new("commands_relative", n), &n, |b, _| {
                b.iter(|| {
                    black_box(&law)
                        .commands_relative(black_box(&rel), own.velocity, &mut out)
                        .expect("lengths");
                    black_box(&out);
                })
            });
            let mut lean = vec![LeanCommand::IDLE; n];
            group.bench_with_input(BenchmarkId::new("lean_commands", n), &n, |b, _| {
                b.iter(|| {
                    black_box(&law)
                        .lean_commands(black_box(&rel), own.velocity, &mut lean)
                        .expect("lengths");
                    black_box(&lean);
                })
            });
            group.bench_with_input(BenchmarkId::new("scalar_lean_command", n), &n, |b, _| {
                b.iter(|| {
                    for k in 0..n {
                        let (r, v, h) = rel.get(k).expect("in range");
                        lean[k] = black_box(&law).lean_command(r, v, own.velocity, h);
                    }
                    black_box(&lean);
                })
            });
            group.bench_with_input(BenchmarkId::new("commands_bodies", n), &n, |b, _| {
                b.iter(|| {
                    black_box(&law)
                        .commands(black_box(&own), black_box(&crowd), &mut out)
                        .expect("lengths");
                    black_box(&out);
                })
            });
            group.bench_with_input(BenchmarkId::new("scalar_screen_xi", n), &n, |b, _| {
                b.iter(|| {
                    for k in 0..n {
                        let (r, v, h) = rel.get(k).expect("in range");
                        xi[k] = screen_pair(r, v, h, black_box(5.0)).threat_state;
                    }
                    black_box(&xi);
                })
            });
            group.bench_with_input(BenchmarkId::new("threat_states", n), &n, |b, _| {
                b.iter(|| {
                    black_box(&law)
                        .threat_states(black_box(&rel), &mut xi)
                        .expect("lengths");
                    black_box(&xi);
                })
            });
        }
        group.finish();
    }
}

criterion_group!(benches, bench, batch);
criterion_main!(benches);
