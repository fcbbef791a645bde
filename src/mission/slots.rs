//! Service slots by assignment (MODEL.md §2c): members take the ring's slots so that the total
//! distance from where they are to their slots is least, not in list order, so their paths do
//! not cross needlessly. Pure geometry and one optimisation; no physics, no mission state.
//!
//! The assignment is the Hungarian method (Kuhn–Munkres with potentials, O(n³)) written here
//! rather than taken from a crate: the costs are `f64` distances (the crates that offer it want
//! integer weights), it is some forty lines, and ties break the same way on every machine
//! (lowest index first), which keeps runs byte-identical.

use glam::DVec3;

/// A point handed to [`assign`] is not finite: its distances could not be compared, and the
/// method's augmenting search would never end (issue 44, case 1).
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[error("the slot assignment was given a non-finite {what} position {index} ({point})")]
pub struct NonFinitePoint {
    /// `"member"` or `"slot"`.
    pub what: &'static str,
    /// Its index in the list.
    pub index: usize,
    /// The point.
    pub point: DVec3,
}

/// The slot of each member (`result[m]` is member `m`'s slot) that minimises the total distance
/// `Σ |from[m] − slots[result[m]]|`. `from` and `slots` have the same length. A non-finite point
/// is an error, checked before the search starts.
pub fn assign(from: &[DVec3], slots: &[DVec3]) -> Result<Vec<usize>, NonFinitePoint> {
    let n = from.len();
    debug_assert_eq!(n, slots.len());
    for (what, points) in [("member", from), ("slot", slots)] {
        if let Some(index) = points.iter().position(|x| !x.is_finite()) {
            return Err(NonFinitePoint {
                what,
                index,
                point: points[index],
            });
        }
    }
    if n == 0 {
        return Ok(Vec::new());
    }
    let cost = |i: usize, j: usize| from[i].distance(slots[j]);
    // Finite points can still be an overflowing distance apart (|x| near f64::MAX).
    for (i, &point) in from.iter().enumerate() {
        if (0..n).any(|j| !cost(i, j).is_finite()) {
            return Err(NonFinitePoint {
                what: "member",
                index: i,
                point,
            });
        }
    }
    // 1-based rows (members) and columns (slots); column 0 is the sentinel.
    let (mut u, mut v) = (vec![0.0f64; n + 1], vec![0.0f64; n + 1]);
    let mut row_of = vec![0usize; n + 1];
    let mut way = vec![0usize; n + 1];
    for i in 1..=n {
        row_of[0] = i;
        let mut j0 = 0usize;
        let mut min_to = vec![f64::INFINITY; n + 1];
        let mut used = vec![false; n + 1];
        loop {
            used[j0] = true;
            let i0 = row_of[j0];
            let (mut delta, mut j1) = (f64::INFINITY, 0usize);
            for j in 1..=n {
                if used[j] {
                    continue;
                }
                let c = cost(i0 - 1, j - 1) - u[i0] - v[j];
                if c < min_to[j] {
                    min_to[j] = c;
                    way[j] = j0;
                }
                if min_to[j] < delta {
                    delta = min_to[j];
                    j1 = j;
                }
            }
            for j in 0..=n {
                if used[j] {
                    u[row_of[j]] += delta;
                    v[j] -= delta;
                } else {
                    min_to[j] -= delta;
                }
            }
            j0 = j1;
            if row_of[j0] == 0 {
                break;
            }
        }
        loop {
            let j1 = way[j0];
            row_of[j0] = row_of[j1];
            j0 = j1;
            if j0 == 0 {
                break;
            }
        }
    }
    let mut slot_of = vec![0usize; n];
    for j in 1..=n {
        slot_of[row_of[j] - 1] = j - 1;
    }
    Ok(slot_of)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn total(from: &[DVec3], slots: &[DVec3], a: &[usize]) -> f64 {
        from.iter().zip(a).map(|(p, &j)| p.distance(slots[j])).sum()
    }

    /// Every permutation of `0..n`.
    fn permutations(n: usize) -> Vec<Vec<usize>> {
        if n == 0 {
            return vec![Vec::new()];
        }
        let mut out = Vec::new();
        for p in permutations(n - 1) {
            for k in 0..=p.len() {
                let mut q = p.clone();
                q.insert(k, n - 1);
                out.push(q);
            }
        }
        out
    }

    #[test]
    fn two_members_facing_their_slots_do_not_cross() {
        // Members west and east of a ring; in id order member 0 would take the east slot and
        // fly through member 1 to get there.
        let from = [DVec3::new(-50.0, 0.0, 40.0), DVec3::new(50.0, 0.0, 40.0)];
        let slots = [DVec3::new(8.0, 0.0, 20.0), DVec3::new(-8.0, 0.0, 20.0)];
        assert_eq!(assign(&from, &slots), Ok(vec![1, 0]));
    }

    #[test]
    fn the_assignment_is_the_least_total_distance() {
        let mut s = 12345u64;
        let mut next = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64) * 200.0 - 100.0
        };
        for n in 1..=6 {
            for _ in 0..20 {
                let from: Vec<DVec3> = (0..n).map(|_| DVec3::new(next(), next(), next())).collect();
                let slots: Vec<DVec3> = (0..n).map(|_| DVec3::new(next(), next(), 0.0)).collect();
                let a = assign(&from, &slots).unwrap();
                let mut seen = a.clone();
                seen.sort_unstable();
                assert_eq!(seen, (0..n).collect::<Vec<_>>(), "a permutation");
                let best = permutations(n)
                    .iter()
                    .map(|p| total(&from, &slots, p))
                    .fold(f64::INFINITY, f64::min);
                assert!((total(&from, &slots, &a) - best).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn a_non_finite_point_is_an_error_not_a_search_without_end() {
        // Issue 44, case 1: a target at 1e308 m (an overflowed random walk) made every distance
        // NaN and the augmenting search never found a column.
        let from = [DVec3::new(0.0, 0.0, 40.0), DVec3::new(f64::NAN, 0.0, 40.0)];
        let slots = [DVec3::ZERO, DVec3::X];
        let e = assign(&from, &slots).unwrap_err();
        assert_eq!((e.what, e.index), ("member", 1));
        let far = [DVec3::splat(-1e308), DVec3::ZERO];
        let e = assign(&far, &[DVec3::splat(1e308), DVec3::X]).unwrap_err();
        assert_eq!((e.what, e.index), ("member", 0), "an overflowing distance");
        let e = assign(&slots, &[DVec3::ZERO, DVec3::INFINITY]).unwrap_err();
        assert_eq!((e.what, e.index), ("slot", 1));
    }
}
