//! A uniform grid over the agents' positions: neighbour queries in O(1)
//! cells instead of an O(N²) scan.
//!
//! Built serially each step with a stable counting sort, so the order in which
//! a query visits neighbours depends only on the positions, never on the
//! number of threads that later read it. Cells are numbered x fastest, so the
//! three cells of a query along x are one contiguous run of the sorted
//! points: a query reads 9 runs, not 27 cells. The grid keeps a copy of the
//! positions in its own order ([`Grid::for_each_within`] reads them
//! contiguously) and keeps its buffers between rebuilds: after the first, a
//! rebuild allocates nothing unless the number of points or cells grows.

use evade_core::DVec3;

/// A uniform grid of cubic cells over a set of points.
#[derive(Clone, Debug, Default)]
pub struct Grid {
    cell: f64,
    origin: DVec3,
    dims: [usize; 3],
    /// `start[c]..start[c + 1]` indexes `items` and `points` for cell c.
    start: Vec<u32>,
    /// Point indices sorted by cell, ascending index within a cell.
    items: Vec<u32>,
    /// Their positions.
    points: Vec<DVec3>,
    /// Scratch of the rebuild: cell of each point.
    cell_of: Vec<u32>,
    /// Scratch of the rebuild: next free slot of each cell.
    fill: Vec<u32>,
}

impl Grid {
    /// An empty grid; fill it with [`Grid::rebuild`].
    pub fn new() -> Self {
        Self::default()
    }

    /// Side of a cell, units (at least the `min_cell` last asked for).
    pub fn cell_size(&self) -> f64 {
        self.cell
    }

    /// Number of points indexed.
    pub fn len(&self) -> usize {
        self.items.len()
    }

    /// True when no point is indexed.
    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    /// Rebuilds the grid over `positions` with cells of side at least
    /// `min_cell` (> 0). Cells grow when the bounding box would need more
    /// than 8 cells per point, so memory stays O(N) for sparse scenes.
    pub fn rebuild(&mut self, positions: &[DVec3], min_cell: f64) {
        self.rebuild_from(positions.iter().copied(), min_cell);
    }

    /// [`Grid::rebuild`] over the positions an iterator yields (walked
    /// three times: e.g. `bodies.iter().map(|b| b.position)`), so that the
    /// caller needs no buffer of its own.
    pub fn rebuild_from<I>(&mut self, positions: I, min_cell: f64)
    where
        I: Iterator<Item = DVec3> + Clone,
    {
        let mut lo = DVec3::splat(f64::INFINITY);
        let mut hi = DVec3::splat(f64::NEG_INFINITY);
        let mut n = 0usize;
        for p in positions.clone() {
            n += 1;
            if p.is_finite() {
                lo = lo.min(p);
                hi = hi.max(p);
            }
        }
        if !(lo.x <= hi.x) {
            lo = DVec3::ZERO;
            hi = DVec3::ZERO;
        }
        let extent = hi - lo;
        let cap = (8 * n).max(64) as f64;
        let mut cell = if min_cell > 0.0 && min_cell.is_finite() {
            min_cell
        } else {
            1.0
        };
        let dims_for = |c: f64| {
            [
                (extent.x / c).floor() as usize + 1,
                (extent.y / c).floor() as usize + 1,
                (extent.z / c).floor() as usize + 1,
            ]
        };
        let mut dims = dims_for(cell);
        while (dims[0] as f64) * (dims[1] as f64) * (dims[2] as f64) > cap {
            cell *= 1.5;
            dims = dims_for(cell);
        }
        self.cell = cell;
        self.origin = lo;
        self.dims = dims;
        let cells = dims[0] * dims[1] * dims[2];
        self.start.clear();
        self.start.resize(cells + 1, 0);
        self.cell_of.clear();
        for p in positions.clone() {
            let c = self.cell_index(p);
            self.cell_of.push(c as u32);
            self.start[c + 1] += 1;
        }
        for c in 0..cells {
            self.start[c + 1] += self.start[c];
        }
        self.fill.clear();
        self.fill.extend_from_slice(&self.start[..cells]);
        self.items.clear();
        self.items.resize(n, 0);
        self.points.clear();
        self.points.resize(n, DVec3::ZERO);
        for (i, p) in positions.enumerate() {
            let slot = &mut self.fill[self.cell_of[i] as usize];
            let s = *slot as usize;
            *slot += 1;
            self.items[s] = i as u32;
            self.points[s] = p;
        }
    }

    fn coords(&self, p: DVec3) -> [usize; 3] {
        let q = (p - self.origin) / self.cell;
        let clamp = |x: f64, d: usize| {
            // ⌊x⌋ clamped to the grid: `as` truncates toward zero and
            // saturates (negative and NaN → 0), which is ⌊x⌋ for x ≥ 0 and
            // the clamp's 0 below, without a call to `floor`.
            (x as usize).min(d - 1)
        };
        [
            clamp(q.x, self.dims[0]),
            clamp(q.y, self.dims[1]),
            clamp(q.z, self.dims[2]),
        ]
    }

    fn cell_index(&self, p: DVec3) -> usize {
        let [x, y, z] = self.coords(p);
        (z * self.dims[1] + y) * self.dims[0] + x
    }

    /// Calls `visit(a, b)` for the slots `a..b` of the 27 cells around `p`,
    /// one run per (z, y) row of cells.
    #[inline]
    fn for_each_run(&self, p: DVec3, mut visit: impl FnMut(usize, usize)) {
        if self.items.is_empty() {
            return;
        }
        let [cx, cy, cz] = self.coords(p);
        let range = |c: usize, d: usize| c.saturating_sub(1)..(c + 2).min(d);
        let (x0, x1) = (cx.saturating_sub(1), (cx + 2).min(self.dims[0]));
        for z in range(cz, self.dims[2]) {
            for y in range(cy, self.dims[1]) {
                let row = (z * self.dims[1] + y) * self.dims[0];
                let (a, b) = (self.start[row + x0] as usize, self.start[row + x1] as usize);
                if a < b {
                    visit(a, b);
                }
            }
        }
    }

    /// Calls `f(j)` for every point j in the 27 cells around `p`: a superset
    /// of the points within [`Grid::cell_size`] of `p` (the caller filters by
    /// distance). The order is fixed by the positions alone.
    pub fn for_each_near(&self, p: DVec3, mut f: impl FnMut(usize)) {
        self.for_each_run(p, |a, b| {
            for &j in &self.items[a..b] {
                f(j as usize);
            }
        });
    }

    /// Number of cells (the domain of [`Grid::for_each_pair_from`]).
    pub fn cell_count(&self) -> usize {
        self.start.len().saturating_sub(1)
    }

    /// Calls `f(i, j, d²)` once for every pair of points {i, j} closer than
    /// `radius` (at most [`Grid::cell_size`]; larger radii are cut to it)
    /// whose first point, in the grid's order, lies in cell `c`: the points
    /// after it in its cell and those of the 13 cells that follow it (the
    /// half of its neighbourhood with a larger cell index). Over every
    /// cell, each pair within `radius` is seen exactly once, with half the
    /// distance computations of a query per point; cells can be visited in
    /// parallel. The order within a cell is fixed by the positions alone.
    pub fn for_each_pair_from(&self, c: usize, radius: f64, mut f: impl FnMut(usize, usize, f64)) {
        let (a, b) = (self.start[c] as usize, self.start[c + 1] as usize);
        if a == b {
            return;
        }
        let radius = radius.min(self.cell);
        let r2 = radius * radius;
        let [dx, dy, dz] = self.dims;
        let (x, y, z) = (c % dx, (c / dx) % dy, c / (dx * dy));
        let row_run = |zz: usize, yy: usize, x0: usize, x1: usize| -> (usize, usize) {
            let row = (zz * dy + yy) * dx;
            (self.start[row + x0] as usize, self.start[row + x1] as usize)
        };
        let (xl, xr) = (x.saturating_sub(1), (x + 2).min(dx));
        // Runs of the forward half: cell x + 1 of this row; row y + 1 of
        // this slab; rows y − 1 ..= y + 1 of slab z + 1.
        let mut runs = [(0usize, 0usize); 5];
        let mut k = 0;
        if x + 1 < dx {
            runs[k] = row_run(z, y, x + 1, x + 2);
            k += 1;
        }
        if y + 1 < dy {
            runs[k] = row_run(z, y + 1, xl, xr);
            k += 1;
        }
        if z + 1 < dz {
            for yy in y.saturating_sub(1)..(y + 2).min(dy) {
                runs[k] = row_run(z + 1, yy, xl, xr);
                k += 1;
            }
        }
        for s in a..b {
            let (p, i) = (self.points[s], self.items[s] as usize);
            for t in (s + 1)..b {
                let d2 = (self.points[t] - p).length_squared();
                if d2 < r2 {
                    f(i, self.items[t] as usize, d2);
                }
            }
            for &(ra, rb) in &runs[..k] {
                for (q, &j) in self.points[ra..rb].iter().zip(&self.items[ra..rb]) {
                    let d2 = (*q - p).length_squared();
                    if d2 < r2 {
                        f(i, j as usize, d2);
                    }
                }
            }
        }
    }

    /// Appends to `out` every point j with |q_j − p| < `radius` (at most
    /// [`Grid::cell_size`]; larger radii are cut to it), in the order of
    /// [`Grid::for_each_within`]. The distance test does not branch: each
    /// run of a cell row is written to `out` whole and cut to its hits (in
    /// a crowd a fifth of the points read are hits, in no order a branch
    /// predictor could follow).
    pub fn extend_within(&self, p: DVec3, radius: f64, out: &mut Vec<u32>) {
        let radius = radius.min(self.cell);
        let r2 = radius * radius;
        self.for_each_run(p, |a, b| {
            let base = out.len();
            out.resize(base + (b - a), 0);
            let dst = &mut out[base..];
            let mut n = 0;
            for (q, &j) in self.points[a..b].iter().zip(&self.items[a..b]) {
                dst[n] = j;
                n += ((*q - p).length_squared() < r2) as usize;
            }
            out.truncate(base + n);
        });
    }

    /// Calls `f(j, q, d²)` for every point j at q with |q − p|² = d² <
    /// radius² (`radius` at most [`Grid::cell_size`]; larger radii are cut
    /// to it), reading the positions the grid holds (contiguous, in cell
    /// order). The order is fixed by the positions alone.
    pub fn for_each_within(&self, p: DVec3, radius: f64, mut f: impl FnMut(usize, DVec3, f64)) {
        let radius = radius.min(self.cell);
        let r2 = radius * radius;
        self.for_each_run(p, |a, b| {
            for (q, &j) in self.points[a..b].iter().zip(&self.items[a..b]) {
                let d2 = (*q - p).length_squared();
                if d2 < r2 {
                    f(j as usize, *q, d2);
                }
            }
        });
    }
}

/// `n` points uniform in a cube of side `side` (a fixed LCG: tests).
#[cfg(test)]
pub(crate) fn cloud(n: usize, side: f64, seed: u64) -> Vec<DVec3> {
    let mut seed = seed;
    (0..n)
        .map(|_| {
            let mut r = || {
                seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1);
                (seed >> 11) as f64 / (1u64 << 53) as f64 * side
            };
            DVec3::new(r(), r(), r())
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_every_point_within_a_cell_size() {
        let pts = cloud(500, 50.0, 7);
        let mut g = Grid::new();
        g.rebuild(&pts, 4.0);
        for (i, p) in pts.iter().enumerate() {
            let mut found = Vec::new();
            g.for_each_near(*p, |j| found.push(j));
            let mut within = Vec::new();
            g.for_each_within(*p, 4.0, |j, q, d2| {
                assert_eq!(q, pts[j]);
                assert_eq!(d2, (q - *p).length_squared());
                within.push(j);
            });
            for (j, q) in pts.iter().enumerate() {
                let near = (*p - *q).length() < 4.0;
                if near {
                    assert!(found.contains(&j), "{i} misses {j}");
                }
                assert_eq!(within.contains(&j), near, "{i} and {j}");
            }
            // Each point once.
            let mut sorted = found.clone();
            sorted.sort_unstable();
            sorted.dedup();
            assert_eq!(sorted.len(), found.len());
        }
    }

    /// The branch-free list is the callback's, in the same order, for
    /// radii below, at and above the cell.
    #[test]
    fn extend_within_lists_what_for_each_within_visits() {
        let pts = cloud(3000, 30.0, 17);
        let mut g = Grid::new();
        g.rebuild(&pts, 3.0);
        let mut listed = vec![7u32];
        for radius in [1.0, 3.0, 5.0] {
            for p in pts.iter().step_by(7) {
                let mut visited = vec![7u32];
                g.for_each_within(*p, radius, |j, _, _| visited.push(j as u32));
                listed.truncate(1);
                g.extend_within(*p, radius, &mut listed);
                assert_eq!(listed, visited, "at {p}, radius {radius}");
            }
        }
        assert!(listed.len() > 10, "{}", listed.len());
    }

    /// A sparse cloud (rows grown past the query radius), points outside the
    /// box of the build and points that are not finite.
    #[test]
    fn sparse_outside_and_non_finite_points() {
        let mut pts = cloud(200, 5000.0, 3);
        pts.push(DVec3::new(f64::NAN, 1.0, 1.0));
        pts.push(DVec3::new(2.0, f64::INFINITY, 1.0));
        pts.push(pts[0] + DVec3::new(0.5, 0.5, 0.5));
        let mut g = Grid::new();
        g.rebuild(&pts, 3.0);
        assert_eq!(g.len(), pts.len());
        for (i, p) in pts.iter().enumerate() {
            let mut found = Vec::new();
            g.for_each_near(*p, |j| found.push(j));
            for (j, q) in pts.iter().enumerate() {
                if (*p - *q).length() < 3.0 {
                    assert!(found.contains(&j), "{i} misses {j}");
                }
            }
        }
        // Queries from outside the box (clamped rows).
        let far = pts[0] + DVec3::new(0.0, -1e4, 0.0);
        let mut hits = 0;
        g.for_each_within(far, 3.0, |_, _, _| hits += 1);
        assert_eq!(hits, 0);
    }

    /// Every pair within the radius once, and no other, over every cell.
    #[test]
    fn pairs_from_every_cell_are_every_pair_once() {
        let pts = cloud(400, 40.0, 5);
        let mut g = Grid::new();
        g.rebuild(&pts, 6.0);
        let mut seen = Vec::new();
        for c in 0..g.cell_count() {
            g.for_each_pair_from(c, 5.0, |i, j, d2| {
                assert_eq!(d2, (pts[j] - pts[i]).length_squared());
                seen.push((i.min(j), i.max(j)));
            });
        }
        let mut expected = Vec::new();
        for i in 0..pts.len() {
            for j in (i + 1)..pts.len() {
                if (pts[i] - pts[j]).length_squared() < 25.0 {
                    expected.push((i, j));
                }
            }
        }
        seen.sort_unstable();
        let n = seen.len();
        seen.dedup();
        assert_eq!(n, seen.len(), "a pair seen twice");
        assert_eq!(seen, expected);
    }

    #[test]
    fn order_depends_on_positions_only_and_rebuild_reuses() {
        let pts = cloud(300, 30.0, 11);
        let mut a = Grid::new();
        a.rebuild(&pts, 5.0);
        let mut b = Grid::new();
        b.rebuild(&cloud(50, 10.0, 1), 2.0);
        b.rebuild_from(pts.iter().copied(), 5.0);
        for p in &pts {
            let (mut x, mut y) = (Vec::new(), Vec::new());
            a.for_each_near(*p, |j| x.push(j));
            b.for_each_near(*p, |j| y.push(j));
            assert_eq!(x, y);
        }
    }
}
