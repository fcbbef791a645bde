//! A uniform grid over the horizontal plane, hashed into buckets: where the level of detail
//! looks for what could reach a UAV, and where [`super::World::uavs_near`] finds neighbours
//! when UAVs fly outside Rapier's broad phase.
//!
//! Built by a counting sort (one pass to count per bucket, one to place, in index order), so a
//! build allocates nothing once its buffers have grown and every query visits entries in the
//! same order on every run. Cells are columns: the fleets covey flies spread over a field
//! hundreds of metres wide and a band a hundred metres tall, so the third axis would multiply
//! the cells a query visits by three for little filtering.
//!
//! Written here rather than taken from a crate: what is needed is a build that reuses its
//! buffers each step and a query by radius in a fixed order, a few dozen lines.

use glam::Vec3;

/// The grid: items (UAV indices) by the bucket of their cell.
#[derive(Debug, Default)]
pub(super) struct Grid {
    cell_m: f32,
    inv_cell: f32,
    mask: usize,
    /// `start[b]..start[b + 1]` are bucket `b`'s entries in `items`.
    start: Vec<u32>,
    /// Each bucket's items with their cell (for telling apart two cells that share a bucket)
    /// and where they were at the build, side by side: a query reads each bucket's run of
    /// memory once instead of looking every item up in fleet-ordered arrays (at 100 000 UAVs
    /// those lookups miss the cache).
    items: Vec<Entry>,
    /// Scratch of the build: each item's cell, by item.
    cell_of: Vec<(i32, i32)>,
    /// Scratch of the build: each bucket's next free entry.
    fill: Vec<u32>,
    built: bool,
}

/// One item of a bucket: its index, its cell and its position at the build.
#[derive(Clone, Copy, Debug)]
struct Entry {
    index: u32,
    cell: (i32, i32),
    at: Vec3,
}

/// The bucket of a cell: the cells of one column (`cx`, consecutive `cy`) in consecutive
/// buckets, each column started at a scattered offset (`cx` times the golden ratio's odd
/// multiplier). The items in bucket order are then in space order within columns
/// ([`Grid::items`]), and a query walks runs of buckets. Which bucket a cell lands in decides
/// nothing but speed: a query visits each cell's items in index order whatever the hash.
fn bucket(cell: (i32, i32), mask: usize) -> usize {
    let h = (cell.0 as u32)
        .wrapping_mul(0x9E37_79B9)
        .wrapping_add(cell.1 as u32);
    h as usize & mask
}

impl Grid {
    /// The cell of a point.
    fn cell(&self, p: Vec3) -> (i32, i32) {
        // floor without a libm call (x86-64's baseline has no rounding instruction).
        let floor = |x: f32| {
            let i = x as i32;
            i - i32::from(x < i as f32)
        };
        (floor(p.x * self.inv_cell), floor(p.y * self.inv_cell))
    }

    /// A cell for `points`: the side of the square each would have if they shared their
    /// bounding rectangle evenly (so a cell holds about one), within `[least_m, most_m]`.
    pub fn fitting_cell(points: &[Option<Vec3>], least_m: f32, most_m: f32) -> f32 {
        let (mut lo, mut hi, mut n) = (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN), 0usize);
        for p in points.iter().flatten() {
            lo = lo.min(*p);
            hi = hi.max(*p);
            n += 1;
        }
        if n < 2 {
            return most_m.max(least_m);
        }
        let area = ((hi.x - lo.x) * (hi.y - lo.y)).max(1.0);
        (area / n as f32).sqrt().clamp(least_m, most_m.max(least_m))
    }

    /// Rebuilds over `points` (`None`: an item left out, such as a UAV no longer simulated),
    /// with square cells of `cell_m`.
    pub fn build(&mut self, cell_m: f32, points: &[Option<Vec3>]) {
        self.cell_m = cell_m.max(1e-3);
        self.inv_cell = 1.0 / self.cell_m;
        let buckets = (2 * points.len()).next_power_of_two().max(16);
        self.mask = buckets - 1;
        self.start.clear();
        self.start.resize(buckets + 1, 0);
        self.cell_of.clear();
        self.cell_of.resize(points.len(), (i32::MIN, i32::MIN));
        for (i, p) in points.iter().enumerate() {
            if let Some(p) = p {
                let c = self.cell(*p);
                self.cell_of[i] = c;
                self.start[bucket(c, self.mask) + 1] += 1;
            }
        }
        for b in 0..buckets {
            self.start[b + 1] += self.start[b];
        }
        let total = self.start[buckets] as usize;
        self.items.clear();
        self.items.resize(
            total,
            Entry {
                index: 0,
                cell: (0, 0),
                at: Vec3::ZERO,
            },
        );
        // Place in index order: `fill` counts up from each bucket's start.
        self.fill.clear();
        self.fill.extend_from_slice(&self.start[..buckets]);
        for (i, p) in points.iter().enumerate() {
            if let Some(p) = p {
                let cell = self.cell_of[i];
                let b = bucket(cell, self.mask);
                self.items[self.fill[b] as usize] = Entry {
                    index: i as u32,
                    cell,
                    at: *p,
                };
                self.fill[b] += 1;
            }
        }
        self.built = true;
    }

    /// Calls `f` with every item whose cell lies within `radius_m` of `p` horizontally (a
    /// superset of the items within that distance; the caller measures), cell by cell in a
    /// fixed order, each item once.
    pub fn for_each_within(&self, p: Vec3, radius_m: f32, mut f: impl FnMut(usize)) {
        self.for_each_within_at(p, radius_m, |i, _| f(i));
    }

    /// Every item with its position at the build, bucket by bucket: neighbours in space come
    /// near each other, so a pass over the fleet in this order finds the buckets its queries
    /// read still in the cache.
    pub fn items(&self) -> impl Iterator<Item = (usize, Vec3)> + '_ {
        self.items.iter().map(|e| (e.index as usize, e.at))
    }

    /// [`Grid::for_each_within`] with each item's position at the build.
    pub fn for_each_within_at(&self, p: Vec3, radius_m: f32, mut f: impl FnMut(usize, Vec3)) {
        if !self.built {
            return;
        }
        let lo = self.cell(p - Vec3::splat(radius_m));
        let hi = self.cell(p + Vec3::splat(radius_m));
        let cells =
            (i64::from(hi.0) - i64::from(lo.0) + 1) * (i64::from(hi.1) - i64::from(lo.1) + 1);
        if cells > self.items.len() as i64 {
            // A probe wider than the fleet has members: every item, bucket by bucket, is cheaper.
            for e in &self.items {
                let (cx, cy) = e.cell;
                if (lo.0..=hi.0).contains(&cx) && (lo.1..=hi.1).contains(&cy) {
                    f(e.index as usize, e.at);
                }
            }
            return;
        }
        for cx in lo.0..=hi.0 {
            for cy in lo.1..=hi.1 {
                let b = bucket((cx, cy), self.mask);
                for e in &self.items[self.start[b] as usize..self.start[b + 1] as usize] {
                    if e.cell == (cx, cy) {
                        f(e.index as usize, e.at);
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_query_finds_exactly_the_items_of_its_cells_once_each() {
        let mut pts = Vec::new();
        for k in 0..500 {
            let a = k as f32 * 0.7;
            pts.push(Some(Vec3::new(
                300.0 * a.cos() * (k as f32 / 500.0),
                300.0 * a.sin(),
                50.0,
            )));
        }
        pts[7] = None;
        let mut g = Grid::default();
        g.build(8.0, &pts);
        for (probe, r) in [
            (Vec3::ZERO, 30.0),
            (Vec3::new(100.0, -40.0, 0.0), 30.0),
            (Vec3::new(-250.0, 3.0, 9.0), 30.0),
            // Wider than the fleet has members: the scan over every item.
            (Vec3::new(10.0, 10.0, 0.0), 400.0),
        ] {
            let mut found = Vec::new();
            g.for_each_within(probe, r, |i| found.push(i));
            let mut sorted = found.clone();
            sorted.sort_unstable();
            sorted.dedup();
            assert_eq!(sorted.len(), found.len(), "each item once");
            for (i, p) in pts.iter().enumerate() {
                let Some(p) = p else {
                    assert!(!found.contains(&i));
                    continue;
                };
                let d = (p.truncate() - probe.truncate()).length();
                if d <= r {
                    assert!(found.contains(&i), "item {i} at {d} m missed");
                }
            }
        }
    }

    #[test]
    fn a_query_gives_each_item_where_it_was_at_the_build() {
        let pts: Vec<Option<Vec3>> = (0..300)
            .map(|k| {
                let a = k as f32 * 0.37;
                (k % 7 != 3).then(|| Vec3::new(90.0 * a.cos(), 90.0 * a.sin(), k as f32))
            })
            .collect();
        let mut g = Grid::default();
        g.build(8.0, &pts);
        // A narrow probe (bucket by bucket) and one wider than the fleet (every item).
        for r in [25.0, 1000.0] {
            let mut seen = 0;
            g.for_each_within_at(Vec3::new(85.0, 10.0, 0.0), r, |i, at| {
                assert_eq!(Some(at), pts[i], "item {i}");
                seen += 1;
            });
            assert!(seen > 0);
        }
    }
}
