//! A hot loop of the law for instruction counting (`valgrind --tool=callgrind`):
//! one million commands against one intruder, one million screens.
use evade_core::{command, screen, Body, DVec3, LawOptions};
use std::hint::black_box;

fn main() {
    let own = Body::new(
        DVec3::new(-2.5, -20.0, 0.0),
        DVec3::new(0.0, 6.0, 0.0),
        10.0,
    );
    let intruder = Body::new(DVec3::new(2.5, 28.0, 0.0), DVec3::new(0.0, -6.0, 0.0), 10.0);
    let options = LawOptions::with_gain(1.0, 5.0);
    let mut sum = 0.0;
    let what = std::env::args().nth(1).unwrap_or_default();
    for _ in 0..1_000_000 {
        if what == "screen" {
            sum += black_box(screen(black_box(&own), black_box(&intruder), 5.0)).threat_state;
        } else {
            sum += black_box(command(
                black_box(&own),
                black_box(&intruder),
                black_box(&options),
            ))
            .rate;
        }
    }
    println!("{sum}");
}
