//! Search patterns for free UAVs: the sector lawnmower and the random waypoint. Pure geometry;
//! the random pattern draws from the stream it is given.
//!
//! The lawnmower is computed on demand ([`Lawnmower`]): a UAV holds its pattern's few numbers and
//! a [`Sweep`] cursor, never the list of waypoints, whose length grows with
//! (field radius / footprint)² (issue 12, case 1). Its waypoints are bit-for-bit the ones the
//! materialised list had, in the same order.

use crate::model::Sensor;
use glam::DVec3;
use std::f64::consts::TAU;

/// The horizontal radius of the ground disc `sensor` sees from `altitude_m`
/// ([`Sensor::footprint_m`], MODEL.md §2b), never less than a quarter of the sensor's reach so
/// that sweep lines stay finite when a UAV flies where it sees no ground (the scenario check
/// warns about such a UAV).
pub fn footprint_m(sensor: &Sensor, altitude_m: f64) -> f64 {
    sensor.footprint_m(altitude_m).max(0.25 * sensor.reach_m())
}

/// The sector lawnmower of UAV `index` of `count` sweeping a field of radius `field_radius_m` at
/// `altitude_m`: the sector `[τ i / n, τ (i+1) / n)` is covered by arcs whose radii step by 1.8
/// footprints (10 % overlap), each arc flown in the opposite direction of the previous one, with
/// a waypoint at least every two footprints along it. After the last waypoint it starts over.
///
/// The arcs' radii are the running sum `r₀, r₀ + s, (r₀ + s) + s, …` (`s` the spacing) while
/// they stay within the field, then one arc half a footprint inside the rim if the last left a
/// gap there. Building one walks the arcs once (O(field radius / footprint), which the scenario
/// bounds: `scenario::limits::MAX_FIELD_PER_SENSING_RADIUS`); nothing is stored per waypoint.
#[derive(Clone, Debug, PartialEq)]
pub struct Lawnmower {
    a0: f64,
    a1: f64,
    footprint_m: f64,
    altitude_m: f64,
    spacing_m: f64,
    first_r: f64,
    /// Arcs of the running sum.
    regular: usize,
    /// The arc inside the rim, when the running sum left a gap there.
    rim_r: Option<f64>,
    /// How far inside its sector's edges each arc turns, metres ([`Lawnmower::inset`]).
    inset_m: f64,
}

/// A place in a [`Lawnmower`]: the arc (in flying order), its radius, and the waypoint along it
/// in flying order (0 is where the UAV enters the arc).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sweep {
    arc: usize,
    r: f64,
    along: usize,
}

impl Lawnmower {
    /// The pattern of UAV `index` of `count` (see the type's documentation).
    pub fn new(
        index: usize,
        count: usize,
        field_radius_m: f64,
        footprint_m: f64,
        altitude_m: f64,
    ) -> Lawnmower {
        let n = count.max(1) as f64;
        let (a0, a1) = (TAU * index as f64 / n, TAU * (index + 1) as f64 / n);
        let spacing_m = 1.8 * footprint_m;
        let first_r = footprint_m.min(0.5 * field_radius_m);
        let (mut regular, mut last) = (0usize, None);
        let mut r = first_r;
        while r <= field_radius_m {
            regular += 1;
            last = Some(r);
            let next = r + spacing_m;
            if next <= r {
                break; // a spacing lost in r's rounding: no further arc (the scenario forbids it)
            }
            r = next;
        }
        let rim_r = last
            .is_none_or(|l| l < field_radius_m - footprint_m)
            .then(|| (field_radius_m - 0.5 * footprint_m).max(0.0));
        Lawnmower {
            a0,
            a1,
            footprint_m,
            altitude_m,
            spacing_m,
            first_r,
            regular,
            rim_r,
            inset_m: 0.0,
        }
    }

    /// This pattern with every arc turning `inset_m` inside its sector's edges (along the arc;
    /// at most a quarter of the arc's angle), so that the sweeps of neighbouring sectors, which
    /// turn at the same edge flying opposite ways, stay `2 inset_m` apart there (MODEL.md §2d).
    /// A lone UAV (one sector, the whole disc) has no neighbour and no inset. 0 is the pattern
    /// as first written.
    pub fn inset(mut self, inset_m: f64, count: usize) -> Lawnmower {
        self.inset_m = if count > 1 { inset_m.max(0.0) } else { 0.0 };
        self
    }

    /// The angles the arc of radius `r` runs between.
    fn span(&self, r: f64) -> (f64, f64) {
        if self.inset_m > 0.0 && r > 0.0 {
            let d = (self.inset_m / r).min(0.25 * (self.a1 - self.a0));
            (self.a0 + d, self.a1 - d)
        } else {
            (self.a0, self.a1)
        }
    }

    /// The first waypoint: the start of the innermost arc.
    pub fn start(&self) -> Sweep {
        let r = if self.regular > 0 {
            self.first_r
        } else {
            self.rim_r.unwrap_or(0.0)
        };
        Sweep {
            arc: 0,
            r,
            along: 0,
        }
    }

    /// The arcs in flying order: (arc, radius).
    fn arcs(&self) -> impl Iterator<Item = (usize, f64)> + '_ {
        let regular = (0..self.regular).scan(None, move |r: &mut Option<f64>, k| {
            let next = r.map_or(self.first_r, |r| r + self.spacing_m);
            *r = Some(next);
            Some((k, next))
        });
        regular.chain(self.rim_r.map(|r| (self.regular, r)))
    }

    /// Waypoints on the arc of radius `r`, less one (the arc's segments).
    fn segments(&self, r: f64) -> usize {
        let (a0, a1) = self.span(r);
        ((r * (a1 - a0)) / (2.0 * self.footprint_m)).ceil().max(1.0) as usize
    }

    /// The waypoint at `at`.
    pub fn waypoint(&self, at: Sweep) -> DVec3 {
        let segments = self.segments(at.r);
        let s = if at.arc % 2 == 1 {
            segments - at.along
        } else {
            at.along
        };
        let (a0, a1) = self.span(at.r);
        let a = a0 + (a1 - a0) * s as f64 / segments as f64;
        DVec3::new(at.r * a.cos(), at.r * a.sin(), self.altitude_m)
    }

    /// The waypoint after `at`, the pattern starting over after its last.
    pub fn next(&self, at: Sweep) -> Sweep {
        if at.along < self.segments(at.r) {
            return Sweep {
                along: at.along + 1,
                ..at
            };
        }
        let arc = at.arc + 1;
        if arc < self.regular {
            Sweep {
                arc,
                r: at.r + self.spacing_m,
                along: 0,
            }
        } else if let (true, Some(r)) = (arc == self.regular, self.rim_r) {
            Sweep { arc, r, along: 0 }
        } else {
            self.start()
        }
    }

    /// The waypoint nearest to `here` (the first in flying order among equally near ones), found
    /// arc by arc without listing them: on each arc only the waypoints beside `here`'s bearing
    /// and at the arc's ends can be nearest, and arcs farther in radius than the best so far are
    /// skipped. Where `here` is within about 10⁻⁷ field radii of the centre every waypoint of an
    /// arc is equally near up to rounding, and another of those may be chosen.
    pub fn nearest(&self, here: DVec3) -> Sweep {
        const BESIDE: usize = 3;
        let rho = here.truncate().length();
        let bearing = here.y.atan2(here.x);
        let mut best: Option<(f64, Sweep)> = None;
        let mut candidates = Vec::with_capacity(6 * BESIDE + 3);
        for (arc, r) in self.arcs() {
            if let Some((d, _)) = best {
                // Every waypoint of the arc is at least |r − ρ| away; the margin covers rounding.
                let gap = (r - rho).abs() * (1.0 - 1e-12);
                if gap > d {
                    if r > rho {
                        break; // radii only grow from here
                    }
                    continue;
                }
            }
            let segments = self.segments(r);
            candidates.clear();
            let mut window = |centre: usize| {
                let lo = centre.saturating_sub(BESIDE);
                let hi = centre.saturating_add(BESIDE).min(segments);
                candidates.extend(lo..=hi);
            };
            window(0);
            window(segments);
            let (a0, a1) = self.span(r);
            let span = a1 - a0;
            let offset = (bearing - a0).rem_euclid(TAU);
            if offset <= span {
                window(((offset / span) * segments as f64).round() as usize);
            }
            for s in &mut candidates {
                if arc % 2 == 1 {
                    *s = segments - *s;
                }
            }
            candidates.sort_unstable();
            candidates.dedup();
            for &along in &candidates {
                let at = Sweep { arc, r, along };
                let d = self.waypoint(at).distance(here);
                if best.is_none_or(|(b, _)| d.total_cmp(&b).is_lt()) {
                    best = Some((d, at));
                }
            }
        }
        best.map_or_else(|| self.start(), |(_, at)| at)
    }

    /// One lap of the pattern, every waypoint in flying order (for tests and plots: its length
    /// grows with (field radius / footprint)²).
    pub fn lap(&self) -> impl Iterator<Item = DVec3> + '_ {
        self.arcs().flat_map(move |(arc, r)| {
            (0..=self.segments(r)).map(move |along| self.waypoint(Sweep { arc, r, along }))
        })
    }
}

/// The cruise altitude of the searching UAV of sector `index` of `count` in the band
/// `[lo_m, hi_m]` (MODEL.md §2d): the band holds `⌊(hi − lo) / spacing⌋ + 1` layers at least
/// `spacing_m` apart (a body plus a margin). A fleet no larger than that spreads evenly over the
/// whole band, one UAV a layer, sector `0` lowest; a larger one fills the layers in sector order,
/// `index mod layers`, so two UAVs share a layer only when their sectors are `layers` apart
/// (and, where the fleet closes the ring, the first and last sector do not: the layer count is
/// lowered by one when `count mod layers` would be 1). A band thinner than `spacing_m` is one
/// layer at its middle; there the sectors' insets alone keep neighbours apart.
pub fn layer_altitude_m(index: usize, count: usize, lo_m: f64, hi_m: f64, spacing_m: f64) -> f64 {
    let band = (hi_m - lo_m).max(0.0);
    let fit = layer_count(lo_m, hi_m, spacing_m);
    if fit <= 1 || count <= 1 {
        return lo_m + 0.5 * band;
    }
    if count <= fit {
        return lo_m + band * index as f64 / (count - 1) as f64;
    }
    let layers = if count % fit == 1 && fit > 2 {
        fit - 1
    } else {
        fit
    };
    lo_m + band * (index % layers) as f64 / (layers - 1) as f64
}

/// How many layers `spacing_m` apart the band `[lo_m, hi_m]` holds (at least one).
pub fn layer_count(lo_m: f64, hi_m: f64, spacing_m: f64) -> usize {
    let band = (hi_m - lo_m).max(0.0);
    if spacing_m > 0.0 && spacing_m.is_finite() {
        (band / spacing_m).floor().min(1e6) as usize + 1
    } else {
        1
    }
}

/// A uniform point of the field's disc at `altitude_m`.
pub fn random_point(rng: &mut impl rand::RngCore, field_radius_m: f64, altitude_m: f64) -> DVec3 {
    let r = field_radius_m * crate::rng::uniform(rng, 0.0, 1.0).sqrt();
    let a = crate::rng::uniform(rng, 0.0, TAU);
    DVec3::new(r * a.cos(), r * a.sin(), altitude_m)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The pattern as it was first written: the whole list, built up front. The lazy pattern
    /// must give exactly these waypoints, bit for bit, so that mission outputs do not move.
    fn listed(
        index: usize,
        count: usize,
        field_radius_m: f64,
        footprint_m: f64,
        altitude_m: f64,
        inset_m: f64,
    ) -> Vec<DVec3> {
        let n = count.max(1) as f64;
        let (a0, a1) = (TAU * index as f64 / n, TAU * (index + 1) as f64 / n);
        let spacing = 1.8 * footprint_m;
        let mut radii = Vec::new();
        let mut r = footprint_m.min(0.5 * field_radius_m);
        while r <= field_radius_m {
            radii.push(r);
            r += spacing;
        }
        if radii
            .last()
            .is_none_or(|&l| l < field_radius_m - footprint_m)
        {
            radii.push((field_radius_m - 0.5 * footprint_m).max(0.0));
        }
        let mut points = Vec::new();
        for (k, &r) in radii.iter().enumerate() {
            let d = if inset_m > 0.0 && count > 1 && r > 0.0 {
                (inset_m / r).min(0.25 * (a1 - a0))
            } else {
                0.0
            };
            let (a0, a1) = (a0 + d, a1 - d);
            let segments = ((r * (a1 - a0)) / (2.0 * footprint_m)).ceil().max(1.0) as usize;
            let mut arc: Vec<DVec3> = (0..=segments)
                .map(|s| {
                    let a = a0 + (a1 - a0) * s as f64 / segments as f64;
                    DVec3::new(r * a.cos(), r * a.sin(), altitude_m)
                })
                .collect();
            if k % 2 == 1 {
                arc.reverse();
            }
            points.extend(arc);
        }
        points
    }

    /// Fields and footprints of the shipped scenarios and some awkward ones: a footprint wider
    /// than the field, one UAV with the whole disc, many thin sectors.
    const CASES: [(usize, usize, f64, f64, f64); 9] = [
        (0, 8, 500.0, 160.0, 80.0),
        (3, 8, 500.0, 141.4, 120.0),
        (0, 1, 500.0, 37.5, 100.0),
        (1, 2, 400.0, 15.0, 60.0),
        (6, 7, 3000.0, 141.0, 50.0),
        (999, 1000, 9500.0, 120.0, 110.0),
        (0, 3, 100.0, 400.0, 90.0),
        (2, 5, 2e4, 12.5, 100.0),
        (0, 1, 333.3, 0.3, 51.0),
    ];

    fn lcg(state: &mut u64) -> f64 {
        *state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*state >> 11) as f64 / (1u64 << 53) as f64
    }

    #[test]
    fn the_lazy_pattern_is_the_listed_one_bit_for_bit() {
        for ((i, n, rho, f, h), inset) in CASES.into_iter().flat_map(|c| [(c, 0.0), (c, 6.0)]) {
            let p = Lawnmower::new(i, n, rho, f, h).inset(inset, n);
            let list = listed(i, n, rho, f, h, inset);
            assert_eq!(p.lap().collect::<Vec<_>>(), list, "{i}/{n} ρ {rho} f {f}");
            // Stepping with `next` walks the same list and starts over after it.
            let mut at = p.start();
            for k in 0..list.len() + 3 {
                assert_eq!(p.waypoint(at), list[k % list.len()], "step {k}");
                at = p.next(at);
            }
        }
    }

    #[test]
    fn nearest_is_the_first_nearest_of_the_list() {
        let mut seed = 12;
        for ((i, n, rho, f, h), inset) in CASES.into_iter().flat_map(|c| [(c, 0.0), (c, 6.0)]) {
            let p = Lawnmower::new(i, n, rho, f, h).inset(inset, n);
            let list = listed(i, n, rho, f, h, inset);
            // The list is scanned for each query: fewer queries on the long lists.
            let queries = (10_000_000 / list.len()).clamp(20, 300);
            for q in 0..queries {
                // Points in and around the field, some far outside, at several heights.
                let reach = if q % 10 == 0 { 3.0 } else { 1.2 } * rho;
                let here = DVec3::new(
                    reach * (2.0 * lcg(&mut seed) - 1.0),
                    reach * (2.0 * lcg(&mut seed) - 1.0),
                    200.0 * lcg(&mut seed),
                );
                let want = list
                    .iter()
                    .enumerate()
                    .min_by(|a, b| a.1.distance(here).total_cmp(&b.1.distance(here)))
                    .map(|(k, _)| k)
                    .unwrap();
                let got = p.nearest(here);
                assert_eq!(p.waypoint(got), list[want], "{i}/{n} ρ {rho} from {here}");
                // The cursor continues from there as the list would.
                assert_eq!(p.waypoint(p.next(got)), list[(want + 1) % list.len()]);
            }
        }
    }

    #[test]
    fn a_huge_field_costs_no_memory() {
        // 10⁶ m swept with a 25 m footprint: about 10⁹ waypoints, never listed.
        let p = Lawnmower::new(0, 1, 1e6, 25.0, 100.0);
        let far = p.nearest(DVec3::new(0.0, -9.99e5, 100.0));
        assert!(p.waypoint(far).truncate().length() > 9.9e5);
        let mut at = p.start();
        for _ in 0..1000 {
            at = p.next(at);
        }
        assert!(p.waypoint(at).truncate().length() < 2000.0);
    }

    #[test]
    fn footprint_is_the_ground_disc_under_the_sensor() {
        let ball = |radius_m| Sensor::Sphere { radius_m };
        assert!((footprint_m(&ball(200.0), 120.0) - 160.0).abs() < 1e-12);
        assert_eq!(footprint_m(&ball(50.0), 100.0), 12.5);
        // The default camera at 100 m sees a disc of 100 m (tan 45°); at 400 m, beyond its
        // range, the sweep keeps a quarter of the range.
        assert!((footprint_m(&Sensor::default(), 100.0) - 100.0).abs() < 1e-9);
        assert_eq!(footprint_m(&Sensor::default(), 400.0), 75.0);
    }

    #[test]
    fn sectors_stay_in_their_wedge_and_cover_the_radius() {
        let n = 8;
        for i in 0..n {
            let pts: Vec<DVec3> = Lawnmower::new(i, n, 500.0, 100.0, 80.0).lap().collect();
            assert!(pts.len() >= 4);
            let lo = TAU * i as f64 / n as f64;
            let hi = TAU * (i + 1) as f64 / n as f64;
            for p in &pts {
                let mut a = p.y.atan2(p.x);
                if a < 0.0 {
                    a += TAU;
                }
                assert!(a >= lo - 1e-9 && a <= hi + 1e-9, "{a} outside [{lo}, {hi}]");
                assert!(p.truncate().length() <= 500.0 + 1e-9);
                assert_eq!(p.z, 80.0);
            }
            let far = pts
                .iter()
                .map(|p| p.truncate().length())
                .fold(0.0, f64::max);
            assert!(
                far >= 500.0 - 100.0,
                "outermost arc {far} leaves a gap at the rim"
            );
        }
    }

    #[test]
    fn neighbouring_sweeps_turn_apart() {
        // Two neighbours of 8 on a 500 m field: with a 6 m inset every waypoint of one is at
        // least 2 × 6 m (less the chord's shortening) from every waypoint of the other.
        let (a, b) = (
            Lawnmower::new(2, 8, 500.0, 100.0, 80.0).inset(6.0, 8),
            Lawnmower::new(3, 8, 500.0, 100.0, 80.0).inset(6.0, 8),
        );
        let nearest = a
            .lap()
            .flat_map(|p| b.lap().map(move |q| p.truncate().distance(q.truncate())))
            .fold(f64::INFINITY, f64::min);
        assert!(nearest > 11.9, "{nearest}");
        // Without the inset they share their turning points.
        let (a, b) = (
            Lawnmower::new(2, 8, 500.0, 100.0, 80.0),
            Lawnmower::new(3, 8, 500.0, 100.0, 80.0),
        );
        let nearest = a
            .lap()
            .flat_map(|p| b.lap().map(move |q| p.distance(q)))
            .fold(f64::INFINITY, f64::min);
        assert!(nearest < 1e-9, "{nearest}");
    }

    #[test]
    fn layers_keep_neighbours_a_spacing_apart() {
        for (n, lo, hi, gap) in [
            (8, 50.0, 150.0, 3.0),
            (33, 50.0, 150.0, 3.0),
            (34, 50.0, 150.0, 3.0),
            (35, 50.0, 150.0, 3.0),
            (200, 50.0, 150.0, 3.0),
            (1000, 50.0, 150.0, 3.0),
            (69, 50.0, 150.0, 3.0),
            (300, 30.0, 60.0, 2.5),
        ] {
            let alt: Vec<f64> = (0..n)
                .map(|i| layer_altitude_m(i, n, lo, hi, gap))
                .collect();
            for i in 0..n {
                let next = alt[(i + 1) % n];
                assert!(
                    (alt[i] - next).abs() >= gap - 1e-9,
                    "{n} UAVs: sectors {i} and {} at {} and {next} m",
                    (i + 1) % n,
                    alt[i]
                );
                assert!(alt[i] >= lo && alt[i] <= hi);
            }
        }
        // A fleet that fits the band has a layer each; one UAV flies mid-band.
        let alt: Vec<f64> = (0..20)
            .map(|i| layer_altitude_m(i, 20, 50.0, 150.0, 3.0))
            .collect();
        let mut sorted = alt.clone();
        sorted.sort_by(f64::total_cmp);
        sorted.dedup();
        assert_eq!(sorted.len(), 20);
        assert_eq!(layer_altitude_m(0, 1, 50.0, 150.0, 3.0), 100.0);
        assert_eq!(layer_altitude_m(3, 9, 80.0, 80.0, 3.0), 80.0);
    }

    #[test]
    fn consecutive_arcs_alternate_direction() {
        let pts: Vec<DVec3> = Lawnmower::new(0, 4, 1000.0, 100.0, 50.0).lap().collect();
        // The first arc ends at the sector's far edge; the second starts there.
        let first_end = pts
            .iter()
            .position(|p| p.truncate().length() > 150.0)
            .unwrap()
            - 1;
        let a = |p: &DVec3| p.y.atan2(p.x);
        assert!((a(&pts[first_end]) - a(&pts[first_end + 1])).abs() < 1e-9);
    }
}
