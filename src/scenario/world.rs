//! The static world of a scenario (MODEL.md §8b): `[[obstacle]]` boxes and cylinders as written,
//! and `[city]`, a seeded grid of blocks. `joined` is the one place the two become the obstacle
//! list a run uses (the explicit ones first, then the city's blocks in grid order); [`check`]
//! validates both with located findings and hands the build the world it checked, so a file's
//! blocks are computed once (and again only for another seed, [`obstacles`]).

use super::file::{City, ScenarioFile};
use super::problems::{num, Problems};
use super::FieldPath;
use crate::physics::{Obstacle, Obstacles};
use crate::rng::{self, Purpose};
use glam::DVec3;
use rand::seq::SliceRandom;

/// The most obstacles a world may hold (explicit and generated): the renderer draws each and the
/// line-of-sight BVH holds each.
pub const MAX_OBSTACLES: usize = 20_000;

/// The most lots a city's grid may lay out before choosing the built ones.
const MAX_LOTS: f64 = 1e6;

/// The default share of lots built.
pub const CITY_COVERAGE: f64 = 0.5;

impl City {
    /// The clear distance kept around the base and fixed targets and UAVs.
    fn clear_m(&self) -> f64 {
        self.clear_m.unwrap_or(self.street_m)
    }

    /// The tallest a block may be plus the clear distance: a fixed UAV above it needs no lot
    /// cleared under it.
    fn top_m(&self) -> f64 {
        self.height_m[1] + self.clear_m()
    }

    /// The distance between neighbouring blocks' centres.
    fn pitch_m(&self) -> f64 {
        self.block_m + self.street_m
    }

    /// Lots the grid lays out within `radius_m` (an estimate, before clearing), for the limit.
    fn lots_estimate(&self, radius_m: f64) -> f64 {
        let n = 2.0 * radius_m / self.pitch_m() + 1.0;
        n * n
    }

    /// The blocks of this city in a field of radius `field_radius_m`, clear of `clear` points
    /// (the base, fixed targets and fixed UAVs), drawn from `seed`: lots in grid order (x, then
    /// y), each a square block whose footprint lies inside the disc and keeps `clear_m` from
    /// every clear point; the built ones chosen by a seeded shuffle, their heights drawn in lot
    /// order. `Err` with the message when `blocks` asks for more lots than there are.
    fn blocks(
        &self,
        field_radius_m: f64,
        clear: &[DVec3],
        seed: u64,
    ) -> Result<Vec<Obstacle>, TooManyBlocks> {
        let radius = self.radius_m.unwrap_or(field_radius_m);
        let (pitch, half) = (self.pitch_m(), 0.5 * self.block_m);
        let keep = self.clear_m();
        let n = (radius / pitch).floor() as i64;
        let near = NearLots::of(n, pitch, half, keep, clear);
        let mut lots: Vec<[f64; 2]> = Vec::new();
        for i in -n..=n {
            for j in -n..=n {
                let (x, y) = (i as f64 * pitch, j as f64 * pitch);
                if (x.abs() + half).hypot(y.abs() + half) > radius {
                    continue;
                }
                if !near.marked(i, j) {
                    lots.push([x, y]);
                }
            }
        }
        let count = match (self.blocks, self.coverage) {
            (Some(b), _) => b as usize,
            (None, c) => (c.unwrap_or(CITY_COVERAGE) * lots.len() as f64).round() as usize,
        };
        if count > lots.len() {
            return Err(TooManyBlocks {
                lots: lots.len(),
                block_m: self.block_m,
                street_m: self.street_m,
                radius_m: radius,
            });
        }
        let mut s = rng::stream(seed, Purpose::City, &[]);
        let mut order: Vec<usize> = (0..lots.len()).collect();
        order.shuffle(&mut s);
        let mut chosen: Vec<usize> = order[..count].to_vec();
        chosen.sort_unstable();
        let [lo, hi] = self.height_m;
        Ok(chosen
            .into_iter()
            .map(|k| Obstacle::Box {
                centre: lots[k],
                size: [self.block_m, self.block_m, rng::uniform(&mut s, lo, hi)],
                yaw_deg: 0.0,
            })
            .collect())
    }
}

/// Whether the clear point `c` lies within `keep_m` of the footprint of the block of half-width
/// `half_m` centred at `(x, y)`: the one test of a lot against a clear point.
fn holds_clear(c: DVec3, x: f64, y: f64, half_m: f64, keep_m: f64) -> bool {
    // Distance from the point to the block's footprint (a NaN coordinate clamps to 0 here).
    let dx = ((c.x - x).abs() - half_m).max(0.0);
    let dy = ((c.y - y).abs() - half_m).max(0.0);
    dx.hypot(dy) < keep_m
}

/// The lot indices `k` in `-n..=n` whose centre `k · pitch_m` may lie within `reach_m` of `c`
/// along one axis, with a lot to spare at each end; every index for a NaN `c` (whose distance
/// [`holds_clear`] clamps to 0).
fn lot_span(c: f64, reach_m: f64, pitch_m: f64, n: i64) -> std::ops::RangeInclusive<i64> {
    if c.is_nan() {
        return -n..=n;
    }
    let lo = ((c - reach_m) / pitch_m).floor() - 1.0;
    let hi = ((c + reach_m) / pitch_m).ceil() + 1.0;
    // Clamped so that an empty span stays next to the grid; `max` and `min` take the bound
    // where `lo` or `hi` is NaN (∞ − ∞), so a NaN spans every index.
    let n_f = n as f64;
    let lo = lo.max(-n_f).min(n_f + 1.0);
    let hi = hi.min(n_f).max(-n_f - 1.0);
    (lo as i64)..=(hi as i64)
}

/// The lots of a city's `(2n + 1)²` grid that [`holds_clear`] puts near some clear point,
/// found from the points' side: each point tests only the lots its coordinates say could be
/// near it (the grid is regular, so its candidates are index ranges computed directly), and a
/// lot once marked is skipped, so a check costs time linear in the points and the lots rather
/// than their product (issue 44, case 9). Every lot outside a point's ranges fails the test by
/// a margin of a lot and a millionth of the clear distance, so the marks are the ones the
/// brute-force test of every lot against every point gives.
struct NearLots {
    n: i64,
    /// Lots a column (fixed `i`) holds, with one sentinel after them.
    stride: usize,
    /// Per column, for each lot `j`, the first lot at or after `j` not yet marked (a
    /// union-find by path halving; a lot is marked when it no longer points at itself).
    next: Vec<u32>,
}

impl NearLots {
    /// The lots of the grid `-n..=n` of pitch `pitch_m` and block half-width `half_m` within
    /// `keep_m` of a point of `clear`.
    fn of(n: i64, pitch_m: f64, half_m: f64, keep_m: f64, clear: &[DVec3]) -> NearLots {
        let side = (2 * n + 1) as usize;
        let stride = side + 1;
        let mut near = NearLots {
            n,
            stride,
            next: (0..side * stride).map(|k| (k % stride) as u32).collect(),
        };
        // The rounding a margin must cover: hypot's, relative to the distance.
        let spare = keep_m * 1e-6;
        for c in clear {
            for i in lot_span(c.x, half_m + keep_m + spare, pitch_m, n) {
                let x = i as f64 * pitch_m;
                let dx = ((c.x - x).abs() - half_m).max(0.0);
                // How far along y the clear disc reaches at this column's distance dx.
                let along = (keep_m * keep_m - dx * dx).max(0.0).sqrt();
                let span = lot_span(c.y, half_m + along + spare, pitch_m, n);
                if span.is_empty() {
                    continue;
                }
                let col = ((i + n) as usize) * stride;
                let end = (*span.end() + n) as usize;
                let mut j = near.unmarked(col, (*span.start() + n) as usize);
                while j <= end {
                    if holds_clear(*c, x, (j as i64 - n) as f64 * pitch_m, half_m, keep_m) {
                        near.next[col + j] = (j + 1) as u32;
                    }
                    j = near.unmarked(col, j + 1);
                }
            }
        }
        near
    }

    /// The first lot at or after `j` in the column starting at `col` not yet marked (the
    /// sentinel `stride - 1` when none is).
    fn unmarked(&mut self, col: usize, mut j: usize) -> usize {
        if j >= self.stride {
            return self.stride - 1;
        }
        loop {
            let up = self.next[col + j] as usize;
            if up == j {
                return j;
            }
            let upper = self.next[col + up];
            self.next[col + j] = upper;
            j = upper as usize;
        }
    }

    /// Whether lot `(i, j)` (indices in `-n..=n`) is near a clear point.
    fn marked(&self, i: i64, j: i64) -> bool {
        let (i, j) = ((i + self.n) as usize, (j + self.n) as usize);
        self.next[i * self.stride + j] as usize != j
    }
}

/// The points a city keeps clear: the base, fixed targets (on the ground) and fixed UAVs low
/// enough that a block could reach them (`top_m`: the tallest a block may be, plus the clear
/// distance).
fn clear_points(f: &ScenarioFile, top_m: f64) -> Vec<DVec3> {
    std::iter::once(f.base.position)
        .chain(
            f.target
                .iter()
                .filter_map(|t| t.position.map(DVec3::from_array)),
        )
        .chain(
            f.uav
                .iter()
                .filter_map(|u| u.position.map(DVec3::from_array))
                .filter(|p| p.z < top_m),
        )
        .collect()
}

/// The world's obstacles: `[[obstacle]]` as written, then `blocks` (`[city]`'s): the one place
/// the two are joined.
fn joined(f: &ScenarioFile, blocks: Vec<Obstacle>) -> Vec<Obstacle> {
    let mut out = f.obstacle.clone();
    out.extend(blocks);
    out
}

/// A `[city]` that asks for more blocks than its grid has lots.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error(
    "expected at most {lots} blocks: the grid of {} m blocks and {} m streets has {lots} lots \
     inside {} m clear of the base and fixed UAVs and targets",
    num(*.block_m),
    num(*.street_m),
    num(*.radius_m)
)]
pub(super) struct TooManyBlocks {
    /// Lots the grid has.
    lots: usize,
    /// The block side.
    block_m: f64,
    /// The street width.
    street_m: f64,
    /// The city's radius.
    radius_m: f64,
}

/// `[city]`'s blocks for `f` (none without a city); `Err` as [`City::blocks`].
fn city_blocks(f: &ScenarioFile) -> Result<Vec<Obstacle>, TooManyBlocks> {
    f.city.as_ref().map_or(Ok(Vec::new()), |c| {
        c.blocks(
            f.field.radius_m,
            &clear_points(f, c.top_m()),
            f.scenario.seed,
        )
    })
}

/// The world of a file [`check`] passed, computed afresh: for the same file under another seed
/// (the seed moves the blocks, never their lots' count, so the city still fits).
pub(super) fn obstacles(f: &ScenarioFile) -> Obstacles {
    let blocks = city_blocks(f).expect("a checked city has lots for its blocks under any seed");
    Obstacles::new(&joined(f, blocks))
}

fn positive(x: f64) -> bool {
    x.is_finite() && x > 0.0 && x <= super::limits::MAX_EXTENT_M
}

/// `[[obstacle]]` and `[city]`: sizes positive and finite, centres finite, within the limits;
/// no obstacle over the base or a fixed UAV or target; the tallest roof plus
/// `mission.obstacle_clearance_m` within the field's altitude band (UAVs cruise above it). An
/// obstacle outside the field is a warning. Returns the world it checked (`[city]`'s blocks
/// computed once, here) unless its own fields or its size are wrong: what the build uses.
pub(super) fn check(p: &mut Problems, f: &ScenarioFile) -> Option<Obstacles> {
    let before = p.errors.len();
    entries(p, f);
    let blocks = match &f.city {
        Some(c) => city(p, f, c),
        None => Some(Vec::new()),
    };
    match blocks {
        Some(blocks) if p.errors.len() == before => placement(p, f, joined(f, blocks)),
        _ => None,
    }
}

/// Each `[[obstacle]]` entry's own fields.
fn entries(p: &mut Problems, f: &ScenarioFile) {
    for (k, o) in f.obstacle.iter().enumerate() {
        let path = FieldPath::key("obstacle").i(k);
        let bad = |p: &mut Problems, key: &str, ok: bool, what: &str, got: f64| {
            if !ok {
                p.push(path.k(key), format!("expected {what}, got {}", num(got)));
            }
        };
        let c = o.centre();
        for (i, x) in c.iter().enumerate() {
            if !(x.is_finite() && x.abs() <= super::limits::MAX_EXTENT_M) {
                p.push(
                    path.k("centre").i(i),
                    format!(
                        "expected a finite coordinate within the extent, got {}",
                        num(*x)
                    ),
                );
            }
        }
        match *o {
            Obstacle::Box { size, yaw_deg, .. } => {
                for (i, x) in size.iter().enumerate() {
                    if !positive(*x) {
                        p.push(
                            path.k("size").i(i),
                            format!("expected a size > 0 m within the extent, got {}", num(*x)),
                        );
                    }
                }
                bad(p, "yaw_deg", yaw_deg.is_finite(), "a finite angle", yaw_deg);
            }
            Obstacle::Cylinder {
                radius_m, height_m, ..
            } => {
                bad(
                    p,
                    "radius_m",
                    positive(radius_m),
                    "a radius > 0 m",
                    radius_m,
                );
                bad(
                    p,
                    "height_m",
                    positive(height_m),
                    "a height > 0 m",
                    height_m,
                );
            }
        }
    }
}

/// `[city]`'s fields, its grid's size and its block count; its blocks when all of them are right.
fn city(p: &mut Problems, f: &ScenarioFile, c: &City) -> Option<Vec<Obstacle>> {
    let before = p.errors.len();
    let path = FieldPath::key("city");
    let need = |p: &mut Problems, key: &str, ok: bool, what: &str, got: String| {
        if !ok {
            p.push(path.k(key), format!("expected {what}, got {got}"));
        }
    };
    need(
        p,
        "block_m",
        positive(c.block_m),
        "a size > 0 m",
        num(c.block_m),
    );
    need(
        p,
        "street_m",
        positive(c.street_m),
        "a width > 0 m",
        num(c.street_m),
    );
    let [lo, hi] = c.height_m;
    need(
        p,
        "height_m",
        positive(lo) && positive(hi) && lo <= hi,
        "[min, max] heights > 0 m with min ≤ max",
        format!("[{}, {}]", num(lo), num(hi)),
    );
    if let Some(x) = c.coverage {
        need(
            p,
            "coverage",
            x > 0.0 && x <= 1.0,
            "a share in (0, 1]",
            num(x),
        );
    }
    if c.coverage.is_some() && c.blocks.is_some() {
        need(
            p,
            "blocks",
            false,
            "`blocks` or `coverage`, not both",
            "both".into(),
        );
    }
    if let Some(r) = c.radius_m {
        need(p, "radius_m", positive(r), "a radius > 0 m", num(r));
    }
    if let Some(x) = c.clear_m {
        need(
            p,
            "clear_m",
            x.is_finite() && x >= 0.0,
            "a distance ≥ 0 m",
            num(x),
        );
    }
    let radius = c.radius_m.unwrap_or(f.field.radius_m);
    if p.errors.len() == before && c.lots_estimate(radius) > MAX_LOTS {
        need(
            p,
            "block_m",
            false,
            "a grid of at most 1e6 lots (larger blocks or streets, or a smaller radius_m)",
            format!("{:.0} lots", c.lots_estimate(radius)),
        );
    }
    if p.errors.len() != before {
        return None;
    }
    city_blocks(f)
        .map_err(|e| p.push(path.k("blocks"), e.to_string()))
        .ok()
}

/// The obstacles `all` together: their count, and where they stand against the base, the fixed
/// UAVs and targets (each a query of the obstacles' BVH), the field's top and its rim; their
/// world unless there are too many.
fn placement(p: &mut Problems, f: &ScenarioFile, all: Vec<Obstacle>) -> Option<Obstacles> {
    if all.len() > MAX_OBSTACLES {
        p.push(
            FieldPath::key("obstacle"),
            format!(
                "expected at most {MAX_OBSTACLES} obstacles ([[obstacle]] and [city] together), \
                 got {}",
                all.len()
            ),
        );
        return None;
    }
    let world = Obstacles::new(&all);
    // Where an error names an obstacle: its [[obstacle]] entry, or the city.
    let at = |k: usize| {
        if k < f.obstacle.len() {
            FieldPath::key("obstacle").i(k)
        } else {
            FieldPath::key("city")
        }
    };
    let base = f.base.position;
    let [hx, hy, _] = crate::physics::BASE_MAST_HALF_EXTENTS_M;
    let mast = f64::from(hx.hypot(hy));
    if let Some(k) = world.holding(DVec3::new(base.x, base.y, 0.0), mast) {
        p.push(
            at(k),
            format!(
                "obstacle {k} stands over the base at [{}, {}] (its mast needs {mast:.1} m clear)",
                num(base.x),
                num(base.y)
            ),
        );
    }
    for (n, u) in f.uav.iter().enumerate() {
        let Some(x) = u.position else { continue };
        let r = u.radius_m.unwrap_or(f.physics.uav_radius_m);
        if let Some(k) = world.holding(DVec3::from_array(x), r) {
            p.push(
                FieldPath::key("uav").i(n).k("position"),
                format!(
                    "the UAV's body lies inside obstacle {k} ({}) at t = 0",
                    at(k)
                ),
            );
        }
    }
    for (n, t) in f.target.iter().enumerate() {
        let Some(x) = t.position else { continue };
        if let Some(k) = world.holding(DVec3::from_array(x), 0.0) {
            p.push(
                FieldPath::key("target").i(n).k("position"),
                format!(
                    "the target lies inside obstacle {k} ({}), where no sensor sees it",
                    at(k)
                ),
            );
        }
    }
    let roof = world.tallest_m() + f.mission.obstacle_clearance_m;
    if !all.is_empty() && roof > f.field.altitude_max_m {
        p.push(
            FieldPath::key("field").k("altitude_max_m"),
            format!(
                "expected at least {} m: UAVs cruise above the tallest roof ({} m) plus \
                 mission.obstacle_clearance_m ({} m)",
                num(roof),
                num(world.tallest_m()),
                num(f.mission.obstacle_clearance_m)
            ),
        );
    }
    for (k, o) in f.obstacle.iter().enumerate() {
        let c = o.centre();
        let beyond = c[0].hypot(c[1]) - o.reach_m() - f.field.radius_m;
        if beyond > 0.0 {
            p.warn(
                FieldPath::key("obstacle").i(k).k("centre"),
                format!(
                    "the obstacle lies {beyond:.1} m outside the field (field.radius_m = {}), \
                     where no UAV flies",
                    num(f.field.radius_m)
                ),
            );
        }
    }
    Some(world)
}
