//! A small driver for instruction counts of the batch entry points beside
//! the scalar path (no timing, no criterion):
//!
//! ```sh
//! cargo build --release -p evade-core --example batch_instructions
//! valgrind --tool=callgrind --callgrind-out-file=/tmp/cg.out \
//!     target/release/examples/batch_instructions lean 4096 100
//! ```
//!
//! Modes: `scalar` (a loop of `Law::command_relative`), `commands`
//! (`Law::commands_relative`), `lean` (`Law::lean_commands`), `xi`
//! (`Law::threat_states`), `scalar-xi` (a loop of `screen_pair`), `none`
//! (the set-up alone, to subtract). Arguments: mode, intruders per batch,
//! repetitions. Prints a checksum so that nothing is optimised away.

// The scalar loops index the batch and the output by the same k.
#![allow(clippy::needless_range_loop)]

use evade_core::{screen_pair, Command, DVec3, Law, LawOptions, LeanCommand, RelativeBatch};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let mode = args.get(1).map(String::as_str).unwrap_or("lean");
    let n: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(4096);
    let reps: usize = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(100);
    // The intruders of the benchmark's "mixed" set, seen from its ownship.
    let mut s: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut next = move || {
        s = s
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        ((s >> 11) as f64) / ((1u64 << 53) as f64) * 2.0 - 1.0
    };
    let own_p = DVec3::new(-2.5, -20.0, 0.0);
    let own_v = DVec3::new(0.0, 6.0, 0.0);
    let mut cols: [Vec<f64>; 7] = Default::default();
    for _ in 0..n {
        let p = DVec3::new(next() * 60.0, next() * 60.0, next() * 20.0);
        let v = DVec3::new(next() * 8.0, next() * 8.0, next() * 2.0);
        let (r, w) = (own_p - p, own_v - v);
        for (c, x) in cols.iter_mut().zip([r.x, r.y, r.z, w.x, w.y, w.z, 20.0]) {
            c.push(x);
        }
    }
    let [rx, ry, rz, vx, vy, vz, hit] = &cols;
    let batch = RelativeBatch::new([rx, ry, rz], [vx, vy, vz], hit).expect("equal lengths");
    let law = Law::new(LawOptions::with_gain(1.0, 5.0)).expect("valid options");
    let mut out = vec![Command::IDLE; n];
    let mut lean = vec![LeanCommand::IDLE; n];
    let mut xi = vec![0.0; n];
    let mut sum = 0.0;
    for _ in 0..reps {
        match mode {
            "scalar" => {
                for k in 0..n {
                    let (r, v, h) = batch.get(k).expect("in range");
                    out[k] = law.command_relative(r, v, own_v, h);
                }
                sum += out.iter().map(|c| c.rate).sum::<f64>();
            }
            "commands" => {
                law.commands_relative(&batch, own_v, &mut out)
                    .expect("lengths");
                sum += out.iter().map(|c| c.rate).sum::<f64>();
            }
            "lean" => {
                law.lean_commands(&batch, own_v, &mut lean)
                    .expect("lengths");
                sum += lean.iter().map(|c| c.rate).sum::<f64>();
            }
            "xi" => {
                law.threat_states(&batch, &mut xi).expect("lengths");
                sum += xi.iter().sum::<f64>();
            }
            "scalar-xi" => {
                for k in 0..n {
                    let (r, v, h) = batch.get(k).expect("in range");
                    xi[k] = screen_pair(r, v, h, 5.0).threat_state;
                }
                sum += xi.iter().sum::<f64>();
            }
            _ => {}
        }
    }
    println!("{mode} {n}×{reps}: checksum {sum}");
}
