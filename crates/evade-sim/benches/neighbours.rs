//! Speed of the swarm step's neighbour lists: a build of the grid over the
//! positions and of the lists from it (every pair within the range plus
//! the skin, found once), for crowds as dense as the Sphere's middle
//! (about 15 others within reach of each). Run with
//! `cargo bench -p evade-sim --bench neighbours`.

use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion};
use evade_core::DVec3;
use evade_sim::grid::Grid;
use evade_sim::neighbours::Neighbours;

/// `n` points uniform in a cube sized for about 15 others within the
/// reach of a unit perception range (splitmix64, fixed seed).
fn crowd(n: usize) -> Vec<DVec3> {
    let reach = Neighbours::reach_for(1.0);
    let side = libm::cbrt(n as f64 * 4.0 / 3.0 * std::f64::consts::PI * reach.powi(3) / 15.0);
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = || {
        state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        (z ^ (z >> 31)) as f64 / u64::MAX as f64 * side
    };
    (0..n).map(|_| DVec3::new(next(), next(), next())).collect()
}

fn rebuild(c: &mut Criterion) {
    let mut group = c.benchmark_group("neighbours_rebuild");
    // One thread, and the 100,000 also on all (the pairs found per cell
    // range in parallel).
    for (n, parallel) in [
        (812usize, false),
        (10_000, false),
        (100_000, false),
        (100_000, true),
    ] {
        let points = crowd(n);
        let mut grid = Grid::new();
        let mut lists = Neighbours::new();
        let name = if parallel {
            "all_threads"
        } else {
            "one_thread"
        };
        group.bench_with_input(BenchmarkId::new(name, n), &points, |b, points| {
            b.iter(|| {
                grid.rebuild(black_box(points), Neighbours::reach_for(1.0));
                lists.rebuild(&grid, points.iter().copied(), 1.0, parallel)
            })
        });
    }
    group.finish();
}

criterion_group!(benches, rebuild);
criterion_main!(benches);
