//! `covey study collisions`: physics missions in which `n` UAVs on a ring converge on one target
//! that needs all of them (each carries 0.1 of the resource; the target needs `0.1·n − 0.05`),
//! sweeping coalition size `n`, approach (`direct`/`slots`), speed and UAV radius, with
//! replicates whose ring is jittered by the run seed. Outputs: `raw.csv` (every run),
//! `summary.csv` (collisions and near misses per task with exact 95 % Poisson intervals, per
//! setting and size), `collisions*.{png,svg}`, `near_misses*.{png,svg}`, and with `fit` a collision-cost curve in the
//! form the value function's α5 term reads (`collision_cost.toml`, MODEL.md §3) with a rounds run
//! of the paper scenario showing what the term changes in the coalitions formed (`report.md`).

use super::plot::{LinePlot, Series};
use super::stats::{poisson_rate_ci95, summary};
use super::{write_csv, write_output, Study, StudyError};
use crate::game::Method;
use crate::mission::{EventLog, Mission, RunOptions};
use crate::model::ResourceType;
use crate::rng::{stream, uniform, Purpose};
use crate::scenario::{self, Amount, Approach, ResourceVector, ScenarioFile, TargetSpec, UavSpec};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Settings of the collision study.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CollisionsConfig {
    /// Study seed.
    pub seed: u64,
    /// Coalition sizes (members, leader included), each ≥ 2.
    pub sizes: Vec<usize>,
    /// Approaches: `direct` and/or `slots`.
    pub approaches: Vec<Approach>,
    /// UAV max speeds, m/s.
    pub speeds_mps: Vec<f64>,
    /// UAV collider radii, m.
    pub radii_m: Vec<f64>,
    /// Replicates per setting.
    pub replicates: usize,
    /// Mission length, s.
    pub duration_s: f64,
    /// Fit a collision-cost curve (from `direct`, first speed and radius) and show its effect.
    pub fit: bool,
    /// α5 for the effect run.
    pub alpha5: f64,
}

impl Default for CollisionsConfig {
    fn default() -> Self {
        CollisionsConfig {
            seed: 1,
            sizes: vec![2, 4, 6, 8, 10, 12],
            approaches: vec![Approach::Direct, Approach::Slots],
            speeds_mps: vec![10.0],
            radii_m: vec![0.5],
            replicates: 5,
            duration_s: 120.0,
            fit: true,
            alpha5: 0.05,
        }
    }
}

/// One mission.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CollisionRecord {
    /// How the members approached the target.
    pub approach: Approach,
    /// Speed, m/s.
    pub speed_mps: f64,
    /// Radius, m.
    pub radius_m: f64,
    /// Coalition size asked for.
    pub size: usize,
    /// Replicate number.
    pub replicate: usize,
    /// Whether the task was executed (a coalition formed and arrived in time).
    pub executed: bool,
    /// The coalition's size as counted by the mission.
    pub formed_size: usize,
    /// Collisions on the task between formation and execution.
    pub collisions: u32,
    /// Near misses on the task.
    pub near_misses: u32,
    /// Every requirement met.
    pub completed: bool,
}

/// One row of `raw.csv`: one mission.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RawRow {
    /// Run index.
    pub run: usize,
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
    /// Near misses on the task.
    pub near_misses: u32,
    /// Every requirement met.
    pub completed: bool,
}

/// One row of `summary.csv`: one setting and size, pooled over its executed tasks, with exact
/// 95 % Poisson (Garwood) intervals of the rates per task.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SummaryRow {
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
    /// Near misses over those tasks.
    pub near_misses: u64,
    /// Near misses per task.
    pub near_misses_per_task: f64,
    /// Lower end of its 95 % Poisson interval.
    pub near_misses_ci95_low: f64,
    /// Upper end.
    pub near_misses_ci95_high: f64,
}

/// The collision study.
pub struct CollisionsStudy {
    config: CollisionsConfig,
}

impl CollisionsStudy {
    /// Checks the settings.
    pub fn new(config: CollisionsConfig) -> Result<Self, StudyError> {
        let bad = |m: &str| Err(StudyError::Invalid(format!("collisions study: {m}")));
        if config.sizes.is_empty() || config.sizes.iter().any(|&n| !(2..=64).contains(&n)) {
            return bad("sizes must be 2 to 64");
        }
        if config.approaches.is_empty() || config.replicates == 0 {
            return bad("give at least one approach and one replicate");
        }
        let pos = |v: &[f64]| !v.is_empty() && v.iter().all(|x| x.is_finite() && *x > 0.0);
        if !pos(&config.speeds_mps) || !pos(&config.radii_m) {
            return bad("speeds and radii must be > 0");
        }
        if !(config.duration_s.is_finite() && config.duration_s > 0.0) {
            return bad("duration_s must be > 0");
        }
        if !(config.alpha5.is_finite() && config.alpha5 >= 0.0) {
            return bad("alpha5 must be ≥ 0");
        }
        Ok(CollisionsStudy { config })
    }

    /// Run `index` as (approach, speed, radius, size, replicate) indices.
    fn decode(&self, index: usize) -> (usize, usize, usize, usize, usize) {
        let c = &self.config;
        let rep = index % c.replicates;
        let rest = index / c.replicates;
        let n = rest % c.sizes.len();
        let rest = rest / c.sizes.len();
        let r = rest % c.radii_m.len();
        let rest = rest / c.radii_m.len();
        let s = rest % c.speeds_mps.len();
        (rest / c.speeds_mps.len(), s, r, n, rep)
    }
}

/// The scenario of one run: `n` UAVs on a jittered ring around a target that needs them all.
pub fn ring_scenario(
    seed: u64,
    n: usize,
    speed_mps: f64,
    radius_m: f64,
    duration_s: f64,
) -> ScenarioFile {
    let mut r = stream(seed, Purpose::UavPlacement, &[n as u64]);
    let mut f = ScenarioFile::new(format!("ring-{n}"), seed);
    f.field.radius_m = 300.0;
    f.field.altitude_min_m = 20.0;
    f.field.altitude_max_m = 60.0;
    f.resource.push(ResourceType::new("r1"));
    f.game.kappa = 10.0;
    f.game.snr_threshold = 0.001;
    f.mission.duration_s = duration_s;
    f.mission.service_time_s = 10.0;
    let mut target = TargetSpec::new(1, ResourceVector::fixed(&[0.1 * n as f64 - 0.05]));
    target.position = Some([0.0; 3]);
    f.target.push(target);
    let ring_m = uniform(&mut r, 50.0, 70.0);
    let phase = uniform(&mut r, 0.0, std::f64::consts::TAU);
    for k in 0..n {
        let jitter = uniform(&mut r, -0.3, 0.3) / n as f64;
        let a = phase + std::f64::consts::TAU * (k as f64 + jitter) / n as f64;
        let z = uniform(&mut r, 35.0, 45.0);
        let mut uav = UavSpec::new(ResourceVector::fixed(&[0.1]));
        uav.id = Some(k as u32 + 1);
        uav.position = Some([ring_m * a.cos(), ring_m * a.sin(), z].map(millimetres));
        uav.sensing_radius_m = 100.0;
        uav.speed_mps = Amount::Fixed(speed_mps);
        uav.radius_m = Some(radius_m);
        f.uav.push(uav);
    }
    f
}

/// `x` metres rounded to the millimetre, as the ring's positions have always been written.
fn millimetres(x: f64) -> f64 {
    (x * 1e3).round() / 1e3
}

impl Study for CollisionsStudy {
    type Record = CollisionRecord;
    type Timing = ();

    fn seed(&self) -> u64 {
        self.config.seed
    }

    fn runs(&self) -> usize {
        let c = &self.config;
        c.approaches.len() * c.speeds_mps.len() * c.radii_m.len() * c.sizes.len() * c.replicates
    }

    fn run(&self, index: usize, seed: u64) -> Result<(CollisionRecord, Option<()>), StudyError> {
        let c = &self.config;
        let (a, sp, ra, n, rep) = self.decode(index);
        let (speed, radius, size) = (c.speeds_mps[sp], c.radii_m[ra], c.sizes[n]);
        let file = ring_scenario(seed, size, speed, radius, c.duration_s);
        let fail = |message: String| StudyError::Run { index, message };
        let mut s = scenario::from_file(file, "ring scenario").map_err(|e| fail(e.to_string()))?;
        s.mission.approach = c.approaches[a];
        let mut m = Mission::new(&s, RunOptions::default(), EventLog::discard());
        m.run(None, |_| {}).map_err(|e| fail(e.to_string()))?;
        let summary = m.summary();
        let task = summary.tasks.iter().find(|t| t.task == 1);
        Ok((
            CollisionRecord {
                approach: c.approaches[a],
                speed_mps: speed,
                radius_m: radius,
                size,
                replicate: rep,
                executed: task.is_some(),
                formed_size: task.map_or(0, |t| t.size),
                collisions: task.map_or(0, |t| t.collisions),
                near_misses: task.map_or(0, |t| t.near_misses),
                completed: task.is_some_and(|t| t.completed),
            },
            None,
        ))
    }

    fn finish(&self, records: &[CollisionRecord], dir: &Path) -> Result<Vec<PathBuf>, StudyError> {
        let mut out = Vec::new();
        type Key = (Approach, u64, u64, usize);
        let mut groups: BTreeMap<Key, (usize, u64, u64)> = BTreeMap::new();
        let mut raw = Vec::with_capacity(records.len());
        for (i, r) in records.iter().enumerate() {
            raw.push(RawRow {
                run: i,
                approach: r.approach.name().into(),
                speed_mps: r.speed_mps,
                radius_m: r.radius_m,
                size: r.size,
                replicate: r.replicate,
                executed: r.executed,
                formed_size: r.formed_size,
                collisions: r.collisions,
                near_misses: r.near_misses,
                completed: r.completed,
            });
            if r.executed {
                let g = groups
                    .entry((
                        r.approach,
                        r.speed_mps.to_bits(),
                        r.radius_m.to_bits(),
                        r.size,
                    ))
                    .or_default();
                g.0 += 1;
                g.1 += u64::from(r.collisions);
                g.2 += u64::from(r.near_misses);
            }
        }
        out.push(write_csv(dir, "raw.csv", &raw)?);
        let mut sum = Vec::new();
        let mut coll: BTreeMap<String, Series> = BTreeMap::new();
        let mut near: BTreeMap<String, Series> = BTreeMap::new();
        let mut fit_points: Vec<(usize, f64)> = Vec::new();
        for ((a, sp, ra, n), &(tasks, c, nm)) in &groups {
            let (sp, ra) = (f64::from_bits(*sp), f64::from_bits(*ra));
            // `tasks ≥ 1`: a group exists only once a task was executed.
            let (Some(ci), Some(ni)) = (poisson_rate_ci95(c, tasks), poisson_rate_ci95(nm, tasks))
            else {
                continue;
            };
            sum.push(SummaryRow {
                approach: a.name().into(),
                speed_mps: sp,
                radius_m: ra,
                size: *n,
                tasks,
                collisions: c,
                collisions_per_task: ci.estimate,
                collisions_ci95_low: ci.low,
                collisions_ci95_high: ci.high,
                near_misses: nm,
                near_misses_per_task: ni.estimate,
                near_misses_ci95_low: ni.low,
                near_misses_ci95_high: ni.high,
            });
            let name = format!("{}, {sp} m/s, r {ra} m", a.name());
            for (map, iv) in [(&mut coll, ci), (&mut near, ni)] {
                let k = map.len();
                let s = map.entry(name.clone()).or_insert_with(|| Series {
                    name: name.clone(),
                    markers: true,
                    color: Some(k),
                    ..Default::default()
                });
                s.points.push((*n as f64, iv.estimate));
                s.band.push((*n as f64, iv.low, iv.high));
            }
            if *a == Approach::Direct
                && sp == self.config.speeds_mps[0]
                && ra == self.config.radii_m[0]
            {
                fit_points.push((*n, ci.estimate));
            }
        }
        out.push(write_csv(dir, "summary.csv", &sum)?);
        plot_per_task(coll, near, dir, &mut out)?;
        let mut report = String::from("# Collisions against coalition size\n\n");
        let _ = writeln!(
            report,
            "Each run: `n` UAVs on a ring of 50–70 m around one target that needs all of them; \
             {} replicates per setting (ring jittered by the run seed). Counts are of the task's \
             members between formation and execution (Rapier contact events). Intervals are exact \
             95 % Poisson (Garwood) intervals of the rate per task from the pooled count over \
             the setting's executed tasks, so a setting with no collision still has an upper \
             bound. See `summary.csv`.\n\n\
             - **`collisions`**: collisions per executed task against coalition size, one line \
             per approach, speed and radius; the band is the 95 % Poisson interval.\n\
             - **`near_misses`**: the same for near misses.\n\n\
             Each figure is `NAME.{{svg,png}}` (3.5 in) and `NAME_wide.{{svg,png}}` (7.16 in), \
             PNG at 300 dpi.\n",
            self.config.replicates
        );
        if self.config.fit && !fit_points.is_empty() {
            let curve = fit_curve(&fit_points);
            let list: Vec<String> = curve.iter().map(|c| format!("{c:?}")).collect();
            let toml = format!(
                "# Collision cost fitted by `covey study collisions` (approach direct, {} m/s, radius {} m):\n\
                 # mean collisions per task by coalition size n = 1, 2, …, made non-decreasing,\n\
                 # linear between measured sizes. Paste under [game] (MODEL.md §3: − α5 · collision_cost(|S|)).\n\
                 [game]\nalpha5 = {:?}\ncollision_cost = [{}]\n",
                self.config.speeds_mps[0],
                self.config.radii_m[0],
                self.config.alpha5,
                list.join(", ")
            );
            out.push(write_output(dir, "collision_cost.toml", &toml)?);
            report += &self.effect(&curve)?;
        }
        out.push(write_output(dir, "report.md", &report)?);
        Ok(out)
    }
}

/// `collisions.{png,svg}` and `near_misses.{png,svg}`: per task against coalition size, one
/// series per setting.
fn plot_per_task(
    coll: BTreeMap<String, Series>,
    near: BTreeMap<String, Series>,
    dir: &Path,
    out: &mut Vec<PathBuf>,
) -> Result<(), StudyError> {
    for (stem, y, series) in [
        ("collisions", "collisions per task", coll),
        ("near_misses", "near misses per task", near),
    ] {
        let p = LinePlot {
            x_label: "coalition size (UAVs)".into(),
            y_label: y.into(),
            series: series.into_values().collect(),
            x_integer: true,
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
    fn effect(&self, curve: &[f64]) -> Result<String, StudyError> {
        let base =
            crate::scenario::resolve("paper").map_err(|e| StudyError::Invalid(e.to_string()))?;
        let rounds = 30;
        let mut rows = Vec::new();
        for alpha5 in [0.0, self.config.alpha5, 10.0 * self.config.alpha5] {
            let mut s = base.clone();
            s.game.alpha5 = alpha5;
            s.game.collision_cost = curve.to_vec();
            let r = crate::rounds::run(&s, rounds, &[Method::MergeSplit])
                .map_err(|e| StudyError::Invalid(format!("collision-cost effect run: {e}")))?;
            let formed: Vec<_> = r.coalitions.iter().filter(|c| c.coalition.formed).collect();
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
                summary(&sizes),
                covers,
                formed.len(),
                r.mean_efficiency_factor(Method::MergeSplit),
                summary(&expected).mean,
            ));
        }
        let mut t = String::from(
            "\n## What the α5 term changes\n\nThe paper scenario (`covey rounds paper`, seed 7, 30 rounds, merge-and-split) with the fitted \
             `collision_cost` and α5 = 0 (the paper's value function) against the study's α5 and ten times it:\n\n\
             | α5 | coalitions formed | mean size | covering | mean E.F. | expected collisions per task (fitted curve) |\n\
             |---:|---:|---:|---:|---:|---:|\n",
        );
        for (a, s, c, f, ef, exp) in rows {
            let _ = writeln!(
                t,
                "| {a} | {f} | {:.2} | {c} | {} | {exp:.3} |",
                s.mean,
                ef.map_or("n/a".into(), |e| format!("{e:.3}"))
            );
        }
        Ok(t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fitted_curve_is_non_decreasing_and_interpolates() {
        // Sizes 2 → 1.0, 4 → 0.5 (a dip), 6 → 3.0: c = [0, 1, 1, 1, 2, 3].
        let c = fit_curve(&[(2, 1.0), (4, 0.5), (6, 3.0)]);
        assert_eq!(c, vec![0.0, 1.0, 1.0, 1.0, 1.75, 3.0]);
    }

    #[test]
    fn millimetres_round_as_three_decimals_written_and_read_back() {
        let mut r = stream(1, Purpose::UavPlacement, &[0]);
        for _ in 0..100_000 {
            let x = uniform(&mut r, -80.0, 80.0);
            let written: f64 = format!("{x:.3}").parse().unwrap();
            assert_eq!(millimetres(x).to_bits(), written.to_bits(), "{x:?}");
        }
    }
}
