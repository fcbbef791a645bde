//! Targets no sensor can ever see (MODEL.md §2b): each `[[uav]]` entry's search altitudes
//! against its sensor's reach and the target's height.

use super::{listed, sig, written, OrdF64};
use crate::model::{Sensor, TaskId};
use crate::scenario::file::{ScenarioFile, UavSpec};
use crate::scenario::problems::Finding;
use crate::scenario::{FieldPath, Scenario};
use std::collections::BTreeMap;

/// The target heights one `[[uav]]` entry can see: `z` in the open interval `(lo, hi)`, where
/// some cruise altitude of the entry is at a height above `z` from which its sensor's footprint
/// is wider than a point (a camera: `0 < h < range`; a sphere: `|h| < radius`).
#[derive(Clone, Copy, Debug)]
struct Sight {
    lo: f64,
    hi: f64,
    entry: usize,
}

/// The heights above a point from which `sensor` sees a disc around it: `(low, high)`, open.
fn seen_heights(sensor: &Sensor) -> (f64, f64) {
    let r = sensor.reach_m();
    match sensor {
        Sensor::Cone { .. } => (0.0, r),
        Sensor::Sphere { .. } => (-r, r),
    }
}

/// The altitudes an entry's UAVs search at: its fixed position's altitude clamped to the band,
/// or (drawn each round) the whole band.
fn cruise_band(u: &UavSpec, s: &Scenario) -> (f64, f64) {
    let (lo, hi) = (s.field.altitude_min_m, s.field.altitude_max_m);
    match u.position {
        Some(x) => {
            let z = x[2].clamp(lo, hi);
            (z, z)
        }
        None => (lo, hi),
    }
}

/// Whose sight is nearest to a height none sees, and on which side.
struct Nearest {
    sight: Sight,
    /// The UAVs search too high above it (else too low).
    too_high: bool,
    /// How far from seeing it, metres.
    gap_m: f64,
}

/// Every entry's sight, sorted two ways for O(log n) look-ups.
struct Sights {
    by_lo: Vec<Sight>,
    /// `max hi` over `by_lo[..=i]`.
    hi_up_to: Vec<f64>,
    by_hi: Vec<Sight>,
}

impl Sights {
    fn new(s: &Scenario) -> Self {
        let mut by_lo: Vec<Sight> = s
            .file
            .uav
            .iter()
            .enumerate()
            .map(|(entry, u)| {
                let (za, zb) = cruise_band(u, s);
                let (low, high) = seen_heights(&u.sensor());
                Sight {
                    lo: za - high,
                    hi: zb - low,
                    entry,
                }
            })
            .collect();
        let mut by_hi = by_lo.clone();
        by_lo.sort_by(|a, b| a.lo.total_cmp(&b.lo).then(a.entry.cmp(&b.entry)));
        by_hi.sort_by(|a, b| a.hi.total_cmp(&b.hi).then(a.entry.cmp(&b.entry)));
        let hi_up_to = by_lo
            .iter()
            .scan(f64::NEG_INFINITY, |m, x| {
                *m = m.max(x.hi);
                Some(*m)
            })
            .collect();
        Sights {
            by_lo,
            hi_up_to,
            by_hi,
        }
    }

    /// Whether some entry sees a target at height `z`.
    fn sees(&self, z: f64) -> bool {
        let k = self.by_lo.partition_point(|x| x.lo < z);
        k > 0 && self.hi_up_to[k - 1] > z
    }

    /// The entry nearest to seeing a target at height `z` that none sees.
    fn nearest(&self, z: f64) -> Option<Nearest> {
        // Every sight misses `z`: it ends at or below it, or starts at or above it.
        let below = {
            let j = self.by_hi.partition_point(|x| x.hi <= z);
            (j > 0).then(|| {
                let top = self.by_hi[j - 1].hi;
                self.by_hi[self.by_hi.partition_point(|x| x.hi < top)]
            })
        };
        let above = self.by_lo.get(self.by_lo.partition_point(|x| x.lo < z));
        let low = below.map(|x| Nearest {
            sight: x,
            too_high: false,
            gap_m: z - x.hi,
        });
        let high = above.map(|&x| Nearest {
            sight: x,
            too_high: true,
            gap_m: x.lo - z,
        });
        match (low, high) {
            (Some(l), Some(h)) if l.gap_m < h.gap_m => Some(l),
            (Some(l), None) => Some(l),
            (_, h) => h,
        }
    }
}

pub(super) fn unseeable(s: &Scenario, out: &mut Vec<Finding>) {
    let sights = Sights::new(s);
    // Targets by height (drawn ones sit on the ground): one warning per height none sees.
    let mut unseen: BTreeMap<OrdF64, Vec<TaskId>> = BTreeMap::new();
    for t in &s.targets {
        let z = t.position.map_or(0.0, |p| p.z);
        if !sights.sees(z) {
            unseen.entry(OrdF64(z)).or_default().push(t.id);
        }
    }
    let entries = entry_ids(&s.file);
    for (OrdF64(z), ids) in unseen {
        let Some(n) = sights.nearest(z) else {
            continue;
        };
        out.push(unseen_warning(s, z, &ids, &n, &entries));
    }
}

fn unseen_warning(
    s: &Scenario,
    z: f64,
    ids: &[TaskId],
    n: &Nearest,
    entries: &[(u32, u32)],
) -> Finding {
    let e = n.sight.entry;
    let spec = &s.file.uav[e];
    let sensor = spec.sensor();
    let (low, high) = seen_heights(&sensor);
    let (za, zb) = cruise_band(spec, s);
    let up = FieldPath::key("uav").i(e);
    let fixed = spec.position.map(|x| x[2]);
    let field = FieldPath::key("field");
    // The key that sets the altitude the warning is about, and how it is set.
    let (key, key_text, why) = match (n.too_high, fixed) {
        (true, Some(x)) if x > s.field.altitude_min_m => (
            up.k("position").i(2),
            format!("uav[{e}].position's altitude"),
            format!("its fixed altitude, {} m, in the band", written(za)),
        ),
        (false, Some(x)) if x < s.field.altitude_max_m => (
            up.k("position").i(2),
            format!("uav[{e}].position's altitude"),
            format!("its fixed altitude, {} m, in the band", written(zb)),
        ),
        (true, _) => (
            field.k("altitude_min_m"),
            "field.altitude_min_m".to_string(),
            format!(
                "field.altitude_min_m = {} m",
                written(s.field.altitude_min_m)
            ),
        ),
        (false, _) => (
            field.k("altitude_max_m"),
            "field.altitude_max_m".to_string(),
            format!(
                "field.altitude_max_m = {} m",
                written(s.field.altitude_max_m)
            ),
        ),
    };
    let who = format!(
        "the {} of {} (uav[{e}])",
        describe(&sensor),
        uavs(entries[e])
    );
    let them = if ids.len() == 1 { "it" } else { "them" };
    let place = if z == 0.0 {
        "on the ground".to_string()
    } else {
        format!("at z = {} m", written(z))
    };
    let head = format!("{} ({place}) can be seen by no UAV", listed("target", ids));
    let message = if n.too_high {
        let h = za - z;
        format!(
            "{head}: the best placed sensor, {who}, searches no lower than {} m above {them} \
             ({why}), where its footprint is {} m: it sees only what lies less than {} m below \
             it; lower {key_text} below {} m or give a sensor that reaches farther than {} m",
            sig(h),
            sig(sensor.footprint_m(h)),
            sig(high),
            sig(z + high),
            sig(h)
        )
    } else {
        let looks = match sensor {
            Sensor::Cone { .. } => "looks only down".to_string(),
            Sensor::Sphere { .. } => format!("sees only what lies less than {} m away", sig(-low)),
        };
        format!(
            "{head}: the best placed sensor, {who}, searches no higher than {} m ({why}), {} m \
             below {them}, and {looks}; raise {key_text} above {} m",
            sig(zb),
            sig(z - zb),
            sig(z + low)
        )
    };
    // A sensor written in the file is what to change when the UAVs search too high.
    let path = match (n.too_high, spec.sensing, spec.sensing_radius_m) {
        (true, Some(_), _) => up.k("sensing"),
        (true, None, Some(_)) => up.k("sensing_radius_m"),
        _ => key,
    };
    Finding { path, message }
}

/// `(first id, count)` of every `[[uav]]` entry, as the build assigns them.
fn entry_ids(f: &ScenarioFile) -> Vec<(u32, u32)> {
    let mut next = 1u64;
    f.uav
        .iter()
        .map(|u| {
            let first = u.id.map_or(next, u64::from);
            next = first + u64::from(u.count);
            (first as u32, u.count)
        })
        .collect()
}

fn uavs((first, count): (u32, u32)) -> String {
    if count <= 1 {
        format!("UAV {first}")
    } else {
        format!(
            "UAVs {first} to {}",
            u64::from(first) + u64::from(count) - 1
        )
    }
}

fn describe(sensor: &Sensor) -> String {
    match *sensor {
        Sensor::Cone { fov_deg, range_m } => {
            format!(
                "camera ({} m range, {}° field of view)",
                sig(range_m),
                sig(fov_deg)
            )
        }
        Sensor::Sphere { radius_m } => format!("sphere sensor of {} m", sig(radius_m)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seen_heights_match_the_footprints() {
        // A 300 m camera sees a disc from 0 < h < 300 (footprint(300) = 0); a 50 m sphere
        // from |h| < 50 (footprint(50) = 0).
        let cam = Sensor::default();
        assert_eq!(seen_heights(&cam), (0.0, 300.0));
        assert!(cam.footprint_m(299.0) > 0.0 && cam.footprint_m(300.0) == 0.0);
        let ball = Sensor::Sphere { radius_m: 50.0 };
        assert_eq!(seen_heights(&ball), (-50.0, 50.0));
        assert!(ball.footprint_m(49.0) > 0.0 && ball.footprint_m(50.0) == 0.0);
    }
}
