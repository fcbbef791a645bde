//! The collision study's outputs: the rows of `raw.csv`, `summary.csv` and
//! `collision_cost.csv`, the plots, the table of what avoidance buys, the fitted collision-cost
//! curves and what the α5 term changes in the paper scenario.

use super::CollisionsStudy;
use crate::game::Method;
use crate::study::plot::{LinePlot, Series};
use crate::study::stats::summary;
use crate::study::StudyError;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// One row of `raw.csv`: one mission.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RawRow {
    /// Run index.
    pub run: usize,
    /// `point` or `quadrotor`.
    pub model: String,
    /// The airframe (empty for the point model).
    pub airframe: String,
    /// `none` or `orca`.
    pub avoidance: String,
    /// `direct` or `slots`.
    pub approach: String,
    /// Speed, m/s.
    pub speed_mps: f64,
    /// Radius, m.
    pub radius_m: f64,
    /// Coalition size asked for.
    pub size: usize,
    /// Replicate number.
    pub replicate: usize,
    /// Whether the task was executed.
    pub executed: bool,
    /// The coalition's size as counted by the mission.
    pub formed_size: usize,
    /// Collisions on the task.
    pub collisions: u32,
    /// Of those, with the ground, the base or a building (the rest are UAV–UAV).
    pub obstacle_collisions: u32,
    /// Near misses on the task.
    pub near_misses: u32,
    /// Every requirement met.
    pub completed: bool,
    /// Mean relative speed at impact of its collisions, m/s (empty: none had one).
    pub mean_impact_speed_mps: Option<f64>,
    /// Members lost (hardest impact above `loss_above_mps`).
    pub uavs_lost: u32,
    /// `open` or `city`: only when the study was given `--world`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub world: Option<String>,
}

/// One row of `summary.csv`: one setting and size, pooled over its executed tasks, with exact
/// 95 % Poisson (Garwood) intervals of the rates per task.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SummaryRow {
    /// `point` or `quadrotor`.
    pub model: String,
    /// The airframe (empty for the point model).
    pub airframe: String,
    /// `none` or `orca`.
    pub avoidance: String,
    /// `direct` or `slots`.
    pub approach: String,
    /// Speed, m/s.
    pub speed_mps: f64,
    /// Radius, m.
    pub radius_m: f64,
    /// Coalition size.
    pub size: usize,
    /// Executed tasks.
    pub tasks: usize,
    /// Collisions over those tasks.
    pub collisions: u64,
    /// Collisions per task.
    pub collisions_per_task: f64,
    /// Lower end of its 95 % Poisson interval.
    pub collisions_ci95_low: f64,
    /// Upper end.
    pub collisions_ci95_high: f64,
    /// Of `collisions`, those with the ground, the base or a building (the rest are UAV–UAV).
    pub obstacle_collisions: u64,
    /// `b` of the setting's growth law `E[collisions per task] = c · n^b` over its sizes, a
    /// Poisson regression with a log link on the per-task counts (empty: fewer than two sizes,
    /// no collision, or no finite fit); the same on every size's row of the setting.
    pub exponent: Option<f64>,
    /// Lower end of `b`'s 95 % interval (empty with fewer than three sizes).
    pub exponent_ci95_low: Option<f64>,
    /// Upper end.
    pub exponent_ci95_high: Option<f64>,
    /// Near misses over those tasks.
    pub near_misses: u64,
    /// Near misses per task.
    pub near_misses_per_task: f64,
    /// Lower end of its 95 % Poisson interval.
    pub near_misses_ci95_low: f64,
    /// Upper end.
    pub near_misses_ci95_high: f64,
    /// Collisions with a known impact speed.
    pub impacts: u64,
    /// Their mean relative speed at impact, m/s (empty: none).
    pub mean_impact_speed_mps: Option<f64>,
    /// Half-width of its 95 % t interval over the runs' own means (empty below two runs with
    /// impacts).
    pub impact_speed_ci95: Option<f64>,
    /// Members lost over the tasks.
    pub uavs_lost: u64,
    /// Members lost per task.
    pub uavs_lost_per_task: f64,
    /// Lower end of its 95 % Poisson interval.
    pub uavs_lost_ci95_low: f64,
    /// Upper end.
    pub uavs_lost_ci95_high: f64,
    /// `open` or `city`: only when the study was given `--world`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub world: Option<String>,
}

/// One row of `collision_cost.csv`: a setting's fitted `collision_cost(size)`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CostRow {
    /// `point` or `quadrotor`.
    pub model: String,
    /// The airframe (empty for the point model).
    pub airframe: String,
    /// `none` or `orca`.
    pub avoidance: String,
    /// `direct` or `slots`.
    pub approach: String,
    /// Speed, m/s.
    pub speed_mps: f64,
    /// Hull radius, m.
    pub radius_m: f64,
    /// Coalition size.
    pub size: usize,
    /// Fitted collisions per task (non-decreasing in size).
    pub collision_cost: f64,
    /// `open` or `city`: only when the study was given `--world`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub world: Option<String>,
}

/// What avoidance buys: for each setting flown both without avoidance and with ORCA, the
/// collisions, near misses and losses per task at each size side by side (empty when the
/// study flew only one of them).
pub(super) fn avoidance_table(rows: &[SummaryRow]) -> String {
    let key = |r: &SummaryRow| {
        (
            r.model.clone(),
            r.airframe.clone(),
            r.approach.clone(),
            r.speed_mps.to_bits(),
            r.radius_m.to_bits(),
            r.size,
        )
    };
    let orca: BTreeMap<_, &SummaryRow> = rows
        .iter()
        .filter(|r| r.avoidance == "orca")
        .map(|r| (key(r), r))
        .collect();
    let mut t = String::new();
    for none in rows.iter().filter(|r| r.avoidance == "none") {
        let Some(o) = orca.get(&key(none)) else {
            continue;
        };
        if t.is_empty() {
            t = String::from(
                "\n## What avoidance buys\n\nCollisions, near misses and members lost per task \
                 without avoidance → with ORCA, and the mean impact speed (m/s), per setting and \
                 size:\n\n\
                 | model | airframe | approach | speed m/s | size | collisions/task | near misses/task | lost/task | impact m/s |\n\
                 |---|---|---|---:|---:|---:|---:|---:|---:|\n",
            );
        }
        let sp = |v: Option<f64>| v.map_or_else(|| "–".to_string(), |v| format!("{v:.2}"));
        let _ =
            writeln!(
            t,
            "| {} | {} | {} | {} | {} | {:.2} → {:.2} | {:.2} → {:.2} | {:.2} → {:.2} | {} → {} |",
            none.model,
            if none.airframe.is_empty() { "–" } else { &none.airframe },
            none.approach,
            none.speed_mps,
            none.size,
            none.collisions_per_task,
            o.collisions_per_task,
            none.near_misses_per_task,
            o.near_misses_per_task,
            none.uavs_lost_per_task,
            o.uavs_lost_per_task,
            sp(none.mean_impact_speed_mps),
            sp(o.mean_impact_speed_mps),
        );
    }
    t
}

/// `collisions`, `near_misses`, `impact_speed` and `uavs_lost` (each `.{png,svg}` and
/// `_wide`): against coalition size, one series per setting.
pub(super) fn plot_per_task(
    panels: [BTreeMap<String, Series>; 4],
    dir: &Path,
    out: &mut Vec<PathBuf>,
) -> Result<(), StudyError> {
    let [coll, near, speed, lost] = panels;
    for (stem, y, series) in [
        ("collisions", "collisions per task", coll),
        ("near_misses", "near misses per task", near),
        ("impact_speed", "impact speed (m/s)", speed),
        ("uavs_lost", "UAVs lost per task", lost),
    ] {
        if series.is_empty() {
            continue;
        }
        let p = LinePlot {
            x_label: "coalition size (UAVs)".into(),
            y_label: y.into(),
            series: series.into_values().collect(),
            x_integer: true,
            y_floor: Some(0.0),
            ..Default::default()
        };
        out.extend(p.write(dir, stem)?);
    }
    Ok(())
}

/// `collision_cost(n)` for `n = 1..=max size`: measured means, made non-decreasing, linear
/// between measured sizes, 0 at `n = 1` (a single UAV cannot collide with its coalition).
pub fn fit_curve(points: &[(usize, f64)]) -> Vec<f64> {
    let mut pts: Vec<(usize, f64)> = vec![(1, 0.0)];
    pts.extend(points.iter().copied().filter(|p| p.0 > 1));
    pts.sort_by_key(|p| p.0);
    let max = pts.last().map_or(1, |p| p.0);
    let mut curve = Vec::with_capacity(max);
    for n in 1..=max {
        let hi = pts.iter().position(|p| p.0 >= n).unwrap_or(pts.len() - 1);
        let v = if pts[hi].0 == n || hi == 0 {
            pts[hi].1
        } else {
            let (a, b) = (pts[hi - 1], pts[hi]);
            a.1 + (b.1 - a.1) * (n - a.0) as f64 / (b.0 - a.0) as f64
        };
        let prev = curve.last().copied().unwrap_or(0.0);
        curve.push(v.max(prev));
    }
    curve
}

impl CollisionsStudy {
    /// What the fitted term changes: 30 rounds of the paper scenario with the fitted curve at
    /// α5 = 0, the study's α5 and ten times it.
    pub(super) fn effect(&self, curve: &[f64]) -> Result<String, StudyError> {
        let base = crate::scenario::resolve("paper").map_err(StudyError::Scenario)?;
        let rounds = 30;
        let mut rows = Vec::new();
        // The formations of α5 = 0, (round, task, members), that the others are told apart from.
        let mut reference: Option<std::collections::BTreeSet<(u32, u32, Vec<u32>)>> = None;
        for alpha5 in [0.0, self.config.alpha5, 10.0 * self.config.alpha5] {
            let s = base
                .edited(|f| {
                    f.game.alpha5 = alpha5;
                    f.game.collision_cost = curve.to_vec();
                })
                .map_err(|e| StudyError::CostEffect {
                    step: "scenario",
                    source: Box::new(e),
                })?;
            let r = crate::rounds::run(&s, rounds, &[Method::MergeSplit]).map_err(|e| {
                StudyError::CostEffect {
                    step: "run",
                    source: Box::new(e),
                }
            })?;
            let formed: Vec<_> = r.coalitions.iter().filter(|c| c.coalition.formed).collect();
            let these: std::collections::BTreeSet<(u32, u32, Vec<u32>)> = formed
                .iter()
                .map(|c| {
                    let members = c.coalition.members.iter().map(|m| m.get()).collect();
                    (c.round, c.coalition.task.get(), members)
                })
                .collect();
            let reference = reference.get_or_insert_with(|| these.clone());
            let changed = these.difference(reference).count();
            let sizes: Vec<f64> = formed
                .iter()
                .map(|c| c.coalition.members.len() as f64)
                .collect();
            let covers = formed.iter().filter(|c| c.coalition.covers).count();
            let expected: Vec<f64> = formed
                .iter()
                .map(|c| {
                    let n = c.coalition.members.len();
                    curve[n.clamp(1, curve.len()) - 1]
                })
                .collect();
            rows.push((
                alpha5,
                changed,
                summary(&sizes),
                covers,
                formed.len(),
                r.mean_efficiency_factor(Method::MergeSplit),
                summary(&expected).mean,
            ));
        }
        let mut t = String::from(
            "\n## What the α5 term changes\n\nThe paper scenario (`covey rounds paper`, seed 7, 30 rounds, merge-and-split) with the fitted \
             `collision_cost` and α5 = 0 (the paper's value function) against the study's α5 and ten times it; \
             *unlike α5 = 0* counts the formed coalitions (round, task, members) that α5 = 0 did not form, so 0 \
             there means the term was too small to change any formation:\n\n\
             | α5 | coalitions formed | unlike α5 = 0 | mean size | covering | mean E.F. | expected collisions per task (fitted curve) |\n\
             |---:|---:|---:|---:|---:|---:|---:|\n",
        );
        for (a, changed, s, c, f, ef, exp) in rows {
            let _ = writeln!(
                t,
                "| {a} | {f} | {changed} | {:.2} | {c} | {} | {exp:.3} |",
                s.mean,
                ef.map_or("n/a".into(), |e| format!("{e:.3}"))
            );
        }
        Ok(t)
    }
}
