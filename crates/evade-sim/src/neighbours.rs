//! A Verlet neighbour list: each point's candidates within the perception
//! range plus a skin, kept over several steps while no point has moved far
//! enough for a new neighbour to appear.
//!
//! Built from a [`Grid`] over the positions with the radius `range + skin`
//! and the positions of that instant (the anchors). Where every point has
//! since moved by at most `skin / 2` from its anchor (a little less, for
//! rounding: [`Neighbours::is_valid_for`]), two points within `range` of
//! each other were within `range + skin` of each other at the build, so
//! each point's list holds every point within `range` now: filtering the
//! list by the exact distance gives the same set as a query of the grid
//! over the current positions, at a fraction of the points read (a query
//! reads 27 cells of side `range` for a ball of radius `range`, about 6.4×
//! its volume; the list holds (1 + skin/range)³ of it). Each list is in
//! increasing index (or in an order given to [`Neighbours::rebuild_in`]),
//! so what a filter of it keeps is in that order too, whatever the grid's
//! order and whenever the list was built: the same on any number of
//! threads and at any rebuild schedule. Their
//! memory is bounded ([`MAX_ENTRIES_PER_POINT`]): a crowd too dense for
//! them is refused, and the engine queries the grid per point instead.

use evade_core::DVec3;
use rayon::prelude::*;

use crate::grid::Grid;

/// The skin, as a fraction of the perception range: lists 1.12³ = 1.40×
/// the ball, rebuilt once some point has moved 0.054·range (in the swarm
/// scenes, every 2–3 steps). Measured in whole swarm runs, one thread,
/// the builds alternated, in two sets: 0.2, 0.08, 0.12 and 0.15 gave the
/// Sphere 254, 244, 241 and 254 µs a step and 10,000 random agents 2.82,
/// 2.79, 2.64 and 2.89 ms; 0.2, 0.12 and 0.3 gave the Sphere 258, 248 and
/// 275 µs. Fewer candidates to cut at each step against more frequent
/// (but cheap) rebuilds.
pub const SKIN_FRACTION: f64 = 0.12;

/// Below this many points a build runs on one thread (the Sphere's 812
/// on two threads: 210 → 199 µs a step with the pair search shared).
const PARALLEL_FROM: usize = 256;

/// At most this many list entries per point on average (and at least
/// [`MIN_ENTRIES`] in all): a denser crowd is refused, and its step queries
/// the grid directly (the same perception, without lists). The swarm
/// scenes hold about 6–35 per point.
pub const MAX_ENTRIES_PER_POINT: usize = 64;

/// The least cap on the entries of a build, whatever the count of points.
pub const MIN_ENTRIES: usize = 1 << 20;

/// After a build refused for its size, builds are not tried again for this
/// many steps ([`Neighbours::may_rebuild`]).
pub const RETRY_AFTER: u32 = 64;

/// Each point's candidate neighbours (every other point within `range +
/// skin` of it at the build), in compressed rows.
#[derive(Clone, Debug, Default)]
pub struct Neighbours {
    /// The range the lists serve.
    range: f64,
    /// The skin they were built with.
    skin: f64,
    /// Positions at the build.
    anchors: Vec<DVec3>,
    /// `start[i]..start[i + 1]` indexes `ids` for point i.
    start: Vec<u32>,
    ids: Vec<u32>,
    /// Scratch of the rebuild: the pairs within reach, the rows in the
    /// pairs' order, the next free slot of each row.
    pairs: Vec<(u32, u32)>,
    rows: Vec<u32>,
    fill: Vec<u32>,
    /// Steps left before a refused build is tried again.
    wait: u32,
}

impl Neighbours {
    /// Empty lists (valid for nothing).
    pub fn new() -> Self {
        Self::default()
    }

    /// The skin for perception range `range`.
    pub fn skin_for(range: f64) -> f64 {
        range * SKIN_FRACTION
    }

    /// Radius a grid must cover (its cell at least this) to build lists
    /// for `range`.
    pub fn reach_for(range: f64) -> f64 {
        range + Self::skin_for(range)
    }

    /// True when the lists, built for `range`, still hold every point of
    /// `positions` within `range` of every other: same number of points,
    /// each within 0.45·skin of its anchor (0.05·skin per point left for
    /// the rounding of the distances). Non-finite displacements
    /// invalidate.
    pub fn is_valid_for(
        &self,
        positions: impl ExactSizeIterator<Item = DVec3>,
        range: f64,
    ) -> bool {
        if self.range != range || positions.len() != self.anchors.len() || self.start.is_empty() {
            return false;
        }
        let lim = 0.45 * self.skin;
        let lim2 = lim * lim;
        let mut valid = true;
        for (p, a) in positions.zip(&self.anchors) {
            // A NaN compares false.
            valid &= (p - *a).length_squared() <= lim2;
        }
        valid
    }

    /// Rebuilds the lists for `range` from `grid`, built over `positions`
    /// (point i of the grid is the i-th position) with a cell of at least
    /// [`Neighbours::reach_for`]`(range)`. Every pair within reach is found
    /// once, through the grid's forward half-neighbourhoods
    /// ([`Grid::for_each_pair_from`]: half the distances of a query per
    /// point), and written to both its rows; the rows are then put in
    /// increasing index by reading them back in increasing index (the
    /// transpose of a symmetric relation is itself, with sorted rows),
    /// instead of a sort per row. `parallel`: the pairs found on all cores
    /// (the same lists).
    ///
    /// Memory is bounded: a build that would hold more than
    /// [`MAX_ENTRIES_PER_POINT`] entries per point (at least
    /// [`MIN_ENTRIES`]) is refused — false, the lists left invalid, and
    /// [`Neighbours::may_rebuild`] false for the next [`RETRY_AFTER`]
    /// calls — so that a crowd packed into one cell costs no more memory
    /// than a direct query of the grid per point would.
    pub fn rebuild(
        &mut self,
        grid: &Grid,
        positions: impl Iterator<Item = DVec3>,
        range: f64,
        parallel: bool,
    ) -> bool {
        self.rebuild_in(grid, positions, range, parallel, None)
    }

    /// [`Neighbours::rebuild`] with each list in the order of `order`
    /// (every point's index once; `None`: increasing index) instead of in
    /// increasing index: the rows are read back in that order, so the
    /// order costs one pass over the points per build. An `order` that is
    /// not each point's index once is refused like a build too large
    /// (false, the lists invalid).
    pub fn rebuild_in(
        &mut self,
        grid: &Grid,
        positions: impl Iterator<Item = DVec3>,
        range: f64,
        parallel: bool,
        order: Option<&[u32]>,
    ) -> bool {
        let skin = Self::skin_for(range);
        let reach = range + skin;
        self.range = range;
        self.skin = skin;
        self.anchors.clear();
        self.anchors.extend(positions);
        let n = self.anchors.len();
        debug_assert!(grid.len() == n && !(grid.cell_size() < reach));
        let Self {
            start,
            ids,
            pairs,
            rows,
            fill,
            ..
        } = self;
        // Every pair within reach, once, up to the cap (each pair is two
        // entries; u32 rows).
        let cap = (MAX_ENTRIES_PER_POINT * n)
            .max(MIN_ENTRIES)
            .min(u32::MAX as usize)
            / 2;
        pairs.clear();
        let cells = grid.cell_count();
        let find = |cells: std::ops::Range<usize>, out: &mut Vec<(u32, u32)>| -> bool {
            let mut fits = true;
            for c in cells {
                grid.for_each_pair_from(c, reach, |i, j, _| {
                    if out.len() < cap {
                        out.push((i as u32, j as u32));
                    } else {
                        fits = false;
                    }
                });
            }
            fits
        };
        if parallel && n > PARALLEL_FROM {
            let per_task = cells.div_ceil(4 * rayon::current_num_threads()).max(1);
            let parts: Vec<(bool, Vec<(u32, u32)>)> = (0..cells.div_ceil(per_task))
                .into_par_iter()
                .map(|k| {
                    let mut out = Vec::new();
                    let fits = find(k * per_task..((k + 1) * per_task).min(cells), &mut out);
                    (fits, out)
                })
                .collect();
            let fits = parts.iter().all(|(f, _)| *f)
                && parts.iter().map(|(_, p)| p.len()).sum::<usize>() <= cap;
            if fits {
                for (_, part) in parts {
                    pairs.extend_from_slice(&part);
                }
            } else {
                return self.refuse();
            }
        } else if !find(0..cells, pairs) {
            return self.refuse();
        }
        // Row lengths (each pair in both rows), then the rows in any order.
        start.clear();
        start.resize(n + 1, 0);
        for &(i, j) in pairs.iter() {
            start[i as usize + 1] += 1;
            start[j as usize + 1] += 1;
        }
        for i in 0..n {
            start[i + 1] += start[i];
        }
        let total = start[n] as usize;
        fill.clear();
        fill.extend_from_slice(&start[..n]);
        // Every slot of `rows` (and below of `ids`) is written exactly once,
        // so the last build's entries are written over instead of zeroed
        // first (a `memset` of the whole lists at each build).
        rows.resize(total, 0);
        for &(i, j) in pairs.iter() {
            let (i, j) = (i as usize, j as usize);
            rows[fill[i] as usize] = j as u32;
            fill[i] += 1;
            rows[fill[j] as usize] = i as u32;
            fill[j] += 1;
        }
        // `order` must list every point once (checked with `fill` as the
        // marks, before it counts the rows' slots).
        if let Some(order) = order {
            fill.clear();
            fill.resize(n, 0);
            let mut each_once = order.len() == n;
            for &i in order {
                match fill.get_mut(i as usize) {
                    Some(mark) if *mark == 0 => *mark = 1,
                    _ => each_once = false,
                }
            }
            if !each_once {
                return self.refuse();
            }
        }
        // Read back in increasing index (or in `order`): row j receives
        // its entries i in that order.
        fill.clear();
        fill.extend_from_slice(&start[..n]);
        ids.resize(total, 0);
        let mut read = |i: usize| {
            for &j in &rows[start[i] as usize..start[i + 1] as usize] {
                let slot = &mut fill[j as usize];
                ids[*slot as usize] = i as u32;
                *slot += 1;
            }
        };
        match order {
            None => (0..n).for_each(read),
            Some(order) => order.iter().for_each(|&i| read(i as usize)),
        }
        true
    }

    /// A refused build: the lists invalid, the scratch released, builds
    /// paused for [`RETRY_AFTER`] calls of [`Neighbours::may_rebuild`].
    pub(crate) fn refuse(&mut self) -> bool {
        self.start.clear();
        self.pairs = Vec::new();
        self.wait = RETRY_AFTER;
        false
    }

    /// Makes the lists invalid (the next [`Neighbours::is_valid_for`] is
    /// false), keeping their memory.
    pub fn invalidate(&mut self) {
        self.start.clear();
    }

    /// True when a build may be tried now; after a refused one, false for
    /// the next [`RETRY_AFTER`] calls (the crowd may still be as dense).
    pub fn may_rebuild(&mut self) -> bool {
        if self.wait > 0 {
            self.wait -= 1;
            false
        } else {
            true
        }
    }

    /// Point i's candidates: every other point within `range + skin` of it
    /// at the build, in increasing index.
    #[inline]
    pub fn candidates(&self, i: usize) -> &[u32] {
        &self.ids[self.start[i] as usize..self.start[i + 1] as usize]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::cloud;

    fn build(pts: &[DVec3], range: f64, parallel: bool) -> Neighbours {
        let mut g = Grid::new();
        g.rebuild(pts, Neighbours::reach_for(range));
        let mut nb = Neighbours::new();
        nb.rebuild(&g, pts.iter().copied(), range, parallel);
        nb
    }

    /// Within range by the list (filtered, in increasing index) is within
    /// range by the grid at the build and at every later state while the
    /// list is valid.
    #[test]
    fn a_valid_list_holds_every_neighbour_within_range() {
        let range = 4.0;
        let mut pts = cloud(3000, 40.0, 3);
        let nb = build(&pts, range, false);
        let mut drift = cloud(3000, 1.0, 9);
        let mut states_checked = 0;
        for _ in 0..50 {
            if !nb.is_valid_for(pts.iter().copied(), range) {
                break;
            }
            let mut g = Grid::new();
            g.rebuild(&pts, range);
            for (i, p) in pts.iter().enumerate() {
                let mut by_grid: Vec<u32> = Vec::new();
                g.extend_within(*p, range, &mut by_grid);
                by_grid.retain(|&j| j as usize != i);
                let by_list: Vec<u32> = nb
                    .candidates(i)
                    .iter()
                    .copied()
                    .filter(|&j| (pts[j as usize] - *p).length_squared() < range * range)
                    .collect();
                by_grid.sort_unstable();
                assert_eq!(by_list, by_grid, "point {i}");
            }
            states_checked += 1;
            // Every point drifts by up to 0.15·skin per state, each its own way.
            let skin = Neighbours::skin_for(range);
            for (p, d) in pts.iter_mut().zip(&mut drift) {
                *p += (*d - DVec3::splat(0.5)) * (0.3 * skin / 3f64.sqrt());
                *d = DVec3::new(d.y, d.z, d.x);
            }
        }
        assert!(states_checked >= 3, "{states_checked}");
        assert!(!nb.is_valid_for(pts.iter().copied(), range));
    }

    /// The worst case: pairs just beyond `range + skin` at the build, each
    /// point then moved straight at its partner by as much as validity
    /// allows. Each pair must stay out of range (if the bound were looser
    /// than skin / 2 per point, they would meet inside it unlisted).
    #[test]
    fn the_largest_valid_drift_brings_no_unlisted_neighbour_in_range() {
        let range = 3.0;
        let reach = Neighbours::reach_for(range);
        let dirs = cloud(40, 2.0, 21);
        let mut pts = Vec::new();
        for (k, d) in dirs.iter().enumerate() {
            let u = (*d - DVec3::ONE).normalize();
            let a = DVec3::new(100.0 * k as f64, 7.0, -3.0);
            pts.push(a);
            pts.push(a + u * (reach * (1.0 + 1e-12)));
        }
        let nb = build(&pts, range, false);
        for i in 0..pts.len() {
            assert!(nb.candidates(i).is_empty(), "{i}");
        }
        // The largest step each may take, by bisection on validity.
        let (mut lo, mut hi) = (0.0, range);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            let moved: Vec<DVec3> = pts
                .chunks(2)
                .flat_map(|p| {
                    let u = (p[1] - p[0]).normalize();
                    [p[0] + u * mid, p[1] - u * mid]
                })
                .collect();
            if nb.is_valid_for(moved.iter().copied(), range) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        assert!(lo > 0.4 * Neighbours::skin_for(range), "{lo}");
        for p in pts.chunks(2) {
            let u = (p[1] - p[0]).normalize();
            let (a, b) = (p[0] + u * lo, p[1] - u * lo);
            assert!((b - a).length() >= range, "{}", (b - a).length());
        }
    }

    #[test]
    fn parallel_and_serial_builds_are_the_same_lists() {
        let pts = cloud(3 * PARALLEL_FROM + 17, 25.0, 5);
        let a = build(&pts, 3.0, false);
        let b = build(&pts, 3.0, true);
        assert_eq!(a.start, b.start);
        assert_eq!(a.ids, b.ids);
        assert!(a.ids.len() > pts.len(), "{}", a.ids.len());
        // Each row is the grid's query at the reach, sorted, without itself.
        let mut g = Grid::new();
        g.rebuild(&pts, Neighbours::reach_for(3.0));
        for (i, p) in pts.iter().enumerate() {
            let mut q = Vec::new();
            g.extend_within(*p, Neighbours::reach_for(3.0), &mut q);
            q.retain(|&j| j as usize != i);
            q.sort_unstable();
            assert_eq!(a.candidates(i), &q[..], "point {i}");
        }
    }

    /// A build over a larger one's buffers (which it writes over without
    /// zeroing them) holds exactly the lists of a build from nothing.
    #[test]
    fn a_build_over_a_denser_one_keeps_nothing_of_it() {
        let dense = cloud(2000, 12.0, 4);
        let sparse = cloud(1200, 30.0, 6);
        for parallel in [false, true] {
            let mut g = Grid::new();
            g.rebuild(&dense, Neighbours::reach_for(3.0));
            let mut nb = Neighbours::new();
            assert!(nb.rebuild(&g, dense.iter().copied(), 3.0, parallel));
            let before = nb.ids.len();
            g.rebuild(&sparse, Neighbours::reach_for(3.0));
            assert!(nb.rebuild(&g, sparse.iter().copied(), 3.0, parallel));
            let fresh = build(&sparse, 3.0, parallel);
            assert!(fresh.ids.len() < before / 4, "{} {before}", fresh.ids.len());
            assert_eq!(nb.start, fresh.start);
            assert_eq!(nb.rows, fresh.rows);
            assert_eq!(nb.ids, fresh.ids);
        }
    }

    /// Rows in a given order are the rows in increasing index, reordered;
    /// an order that is not each index once is refused.
    #[test]
    fn rows_follow_the_order_they_are_built_in() {
        let pts = cloud(500, 20.0, 3);
        let plain = build(&pts, 3.0, false);
        let order: Vec<u32> = (0..500u32).map(|k| (k * 7) % 500).collect();
        let place: Vec<usize> = {
            let mut p = vec![0; 500];
            for (k, &i) in order.iter().enumerate() {
                p[i as usize] = k;
            }
            p
        };
        let mut g = Grid::new();
        g.rebuild(&pts, Neighbours::reach_for(3.0));
        let mut nb = Neighbours::new();
        for parallel in [false, true] {
            assert!(nb.rebuild_in(&g, pts.iter().copied(), 3.0, parallel, Some(&order)));
            for i in 0..pts.len() {
                let mut expected = plain.candidates(i).to_vec();
                expected.sort_by_key(|&j| place[j as usize]);
                assert_eq!(nb.candidates(i), &expected[..], "point {i}");
            }
        }
        let mut twice = order.clone();
        twice[3] = twice[4];
        assert!(!nb.rebuild_in(&g, pts.iter().copied(), 3.0, false, Some(&twice)));
        assert!(!nb.is_valid_for(pts.iter().copied(), 3.0));
        assert!(!nb.rebuild_in(&g, pts.iter().copied(), 3.0, false, Some(&order[1..])));
    }

    /// A crowd packed into one cell: every pair within reach, 2.25 M
    /// entries, over the cap (1,500 × 64 and 2²⁰): refused on one thread
    /// and on all, builds paused, then built again once the crowd spreads.
    #[test]
    fn a_build_too_large_is_refused_then_tried_again_later() {
        let range = 2.0;
        let packed = cloud(1500, 1.0, 8);
        assert!(1500 * 1499 > (MAX_ENTRIES_PER_POINT * 1500).max(MIN_ENTRIES));
        let mut g = Grid::new();
        g.rebuild(&packed, Neighbours::reach_for(range));
        let mut nb = Neighbours::new();
        for parallel in [false, true] {
            assert!(nb.may_rebuild());
            assert!(!nb.rebuild(&g, packed.iter().copied(), range, parallel));
            assert!(!nb.is_valid_for(packed.iter().copied(), range));
            // What was found before the cap is released.
            assert_eq!(nb.pairs.capacity(), 0);
            for _ in 0..RETRY_AFTER {
                assert!(!nb.may_rebuild());
            }
        }
        assert!(nb.may_rebuild());
        let spread = cloud(1500, 200.0, 8);
        g.rebuild(&spread, Neighbours::reach_for(range));
        assert!(nb.rebuild(&g, spread.iter().copied(), range, false));
        assert!(nb.is_valid_for(spread.iter().copied(), range));
    }

    #[test]
    fn validity_is_refused_for_another_range_count_or_a_non_finite_point() {
        let mut pts = cloud(100, 10.0, 1);
        let nb = build(&pts, 2.0, false);
        assert!(nb.is_valid_for(pts.iter().copied(), 2.0));
        assert!(!nb.is_valid_for(pts.iter().copied(), 2.5));
        assert!(!nb.is_valid_for(pts[1..].iter().copied(), 2.0));
        // Just inside 0.45·skin, then just outside.
        let lim = 0.45 * Neighbours::skin_for(2.0);
        pts[7].x += 0.999 * lim;
        assert!(nb.is_valid_for(pts.iter().copied(), 2.0));
        pts[7].x += 0.002 * lim;
        assert!(!nb.is_valid_for(pts.iter().copied(), 2.0));
        pts[7].x = f64::NAN;
        assert!(!nb.is_valid_for(pts.iter().copied(), 2.0));
        // Never built: valid for nothing, not even no points at its range.
        assert!(!Neighbours::new().is_valid_for(pts[..0].iter().copied(), 0.0));
    }
}
