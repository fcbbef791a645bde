//! What the collision study's runs add up to: the raw table, the executed tasks grouped by
//! setting, and per group the summary row, the figures' points and the cost fit's points.

use super::{Body, CollisionRecord, Group, Key, RawRow, Setting, SummaryRow, World};
use crate::physics::AirframeName;
use crate::scenario::{Approach, Avoidance};
use crate::study::plot::{Line, Series};
use crate::study::stats::{poisson_power_law, poisson_rate_ci95, summary, PowerLaw};
use std::collections::BTreeMap;

/// The raw table, one row per run, and the executed tasks grouped by setting.
pub(super) fn group(records: &[CollisionRecord]) -> (Vec<RawRow>, BTreeMap<Key, Group>) {
    let mut groups: BTreeMap<Key, Group> = BTreeMap::new();
    let mut raw = Vec::with_capacity(records.len());
    for (i, r) in records.iter().enumerate() {
        raw.push(RawRow {
            run: i,
            model: r.model.name().into(),
            airframe: r.airframe.map_or("", AirframeName::name).into(),
            avoidance: r.avoidance.name().into(),
            approach: r.approach.name().into(),
            speed_mps: r.speed_mps,
            radius_m: r.radius_m,
            size: r.size,
            replicate: r.replicate,
            executed: r.executed,
            formed_size: r.formed_size,
            collisions: r.collisions,
            obstacle_collisions: r.obstacle_collisions,
            near_misses: r.near_misses,
            completed: r.completed,
            mean_impact_speed_mps: (r.impacts > 0)
                .then(|| r.impact_speed_sum_mps / f64::from(r.impacts)),
            uavs_lost: r.uavs_lost,
            world: r.world.map(|w| w.name().to_string()),
        });
        if r.executed {
            let body = match r.airframe {
                Some(a) => Body::Quadrotor(a),
                None => Body::Point(r.radius_m.to_bits()),
            };
            let g = groups
                .entry(Key {
                    world: r.world,
                    body,
                    approach: r.approach,
                    avoidance: r.avoidance,
                    speed: r.speed_mps.to_bits(),
                    size: r.size,
                })
                .or_default();
            g.tasks += 1;
            g.collisions += u64::from(r.collisions);
            g.obstacle_collisions += u64::from(r.obstacle_collisions);
            g.near_misses += u64::from(r.near_misses);
            g.lost += u64::from(r.uavs_lost);
            g.impacts += u64::from(r.impacts);
            g.impact_sum += r.impact_speed_sum_mps;
            if r.impacts > 0 {
                g.run_means
                    .push(r.impact_speed_sum_mps / f64::from(r.impacts));
            }
        }
    }
    (raw, groups)
}

/// What the groups add up to.
pub(super) struct Tally {
    /// `summary.csv`, one row per setting and size.
    pub sum: Vec<SummaryRow>,
    /// The four per-task figures' series: collisions, near misses, impact speed, UAVs lost.
    pub panels: [BTreeMap<String, Series>; 4],
    /// Per setting, (size, collisions per task): the points the cost curve is fitted to.
    pub fits: BTreeMap<Setting, Vec<(usize, f64)>>,
    /// Per setting, the growth law of collisions per task with coalition size.
    pub laws: BTreeMap<Setting, PowerLaw>,
}

/// Per setting, the Poisson regression of its tasks' collision counts on coalition size.
pub(super) fn laws(groups: &BTreeMap<Key, Group>) -> BTreeMap<Setting, PowerLaw> {
    let mut points: BTreeMap<Setting, Vec<(f64, usize, u64)>> = BTreeMap::new();
    for (k, g) in groups {
        points
            .entry((k.body, k.approach, k.avoidance, k.speed, k.world))
            .or_default()
            .push((k.size as f64, g.tasks, g.collisions));
    }
    points
        .into_iter()
        .filter_map(|(s, p)| poisson_power_law(&p).map(|l| (s, l)))
        .collect()
}

/// Sums up `groups`; `combos` (body, approach, world) in the study's order gives each its
/// colour.
pub(super) fn tally(
    groups: &BTreeMap<Key, Group>,
    combos: &[(Body, Approach, Option<World>)],
) -> Tally {
    let mut sum = Vec::new();
    let mut panels: [BTreeMap<String, Series>; 4] = Default::default();
    let mut fits: BTreeMap<Setting, Vec<(usize, f64)>> = BTreeMap::new();
    let laws = laws(groups);
    for (k, g) in groups {
        let setting = (k.body, k.approach, k.avoidance, k.speed, k.world);
        let law = laws.get(&setting).copied();
        let sp = f64::from_bits(k.speed);
        // `tasks ≥ 1`: a group exists only once a task was executed.
        let (Some(ci), Some(ni), Some(li)) = (
            poisson_rate_ci95(g.collisions, g.tasks),
            poisson_rate_ci95(g.near_misses, g.tasks),
            poisson_rate_ci95(g.lost, g.tasks),
        ) else {
            continue;
        };
        let speeds = summary(&g.run_means);
        let mean_impact = (g.impacts > 0).then(|| g.impact_sum / g.impacts as f64);
        let impact_ci = (speeds.n >= 2).then_some(speeds.ci95);
        sum.push(SummaryRow {
            world: k.world.map(|w| w.name().to_string()),
            model: k.body.model().name().into(),
            airframe: k.body.airframe().into(),
            avoidance: k.avoidance.name().into(),
            approach: k.approach.name().into(),
            speed_mps: sp,
            radius_m: k.body.radius_m(),
            size: k.size,
            tasks: g.tasks,
            collisions: g.collisions,
            collisions_per_task: ci.estimate,
            collisions_ci95_low: ci.low,
            collisions_ci95_high: ci.high,
            obstacle_collisions: g.obstacle_collisions,
            exponent: law.map(|l| l.b),
            exponent_ci95_low: law.and_then(|l| l.b_ci95).map(|i| i.0),
            exponent_ci95_high: law.and_then(|l| l.b_ci95).map(|i| i.1),
            near_misses: g.near_misses,
            near_misses_per_task: ni.estimate,
            near_misses_ci95_low: ni.low,
            near_misses_ci95_high: ni.high,
            impacts: g.impacts,
            mean_impact_speed_mps: mean_impact,
            impact_speed_ci95: impact_ci,
            uavs_lost: g.lost,
            uavs_lost_per_task: li.estimate,
            uavs_lost_ci95_low: li.low,
            uavs_lost_ci95_high: li.high,
        });
        // The speed it flies: an airframe caps the speed asked for at its own maximum.
        let flown = k.body.flown_mps(sp);
        let speed = if flown < sp {
            format!("{} m/s (asked {sp})", crate::io::significant(flown))
        } else {
            format!("{sp} m/s")
        };
        let name = format!(
            "{}, {}, {}, {speed}{}",
            k.approach.name(),
            k.body.label(),
            k.avoidance.name(),
            k.world.map_or(String::new(), |w| format!(", {w}"))
        );
        let x = k.size as f64;
        // One colour per body and approach, in the order the study lists them; ORCA's line
        // bold and dashed beside the same colour's plain line without avoidance.
        let colour = combos
            .iter()
            .position(|&c| c == (k.body, k.approach, k.world))
            .unwrap_or(0);
        let line = match k.avoidance {
            Avoidance::None => Line::Solid,
            Avoidance::Orca => Line::Emphasis,
        };
        let speed_iv = mean_impact.map(|m| {
            // A speed is never negative: the interval's lower end stops at 0.
            let h = impact_ci.unwrap_or(0.0);
            (m, (m - h).max(0.0), m + h)
        });
        let values = [
            Some((ci.estimate, ci.low, ci.high)),
            Some((ni.estimate, ni.low, ni.high)),
            speed_iv,
            Some((li.estimate, li.low, li.high)),
        ];
        for (map, iv) in panels.iter_mut().zip(values) {
            let Some((y, lo, hi)) = iv else {
                continue;
            };
            let s = map.entry(name.clone()).or_insert_with(|| Series {
                name: name.clone(),
                markers: true,
                color: Some(colour),
                line,
                ..Default::default()
            });
            s.points.push((x, y));
            s.band.push((x, lo, hi));
        }
        fits.entry(setting).or_default().push((k.size, ci.estimate));
    }
    Tally {
        sum,
        panels,
        fits,
        laws,
    }
}
