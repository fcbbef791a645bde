//! `covey study collisions`: physics missions in which `n` UAVs on a ring converge on one target
//! that needs all of them (each carries 0.1 of the resource; the target needs `0.1·n − 0.05`),
//! sweeping coalition size `n`, body (the point model with each radius, quadrotor airframes),
//! approach (`direct`/`slots`), avoidance (`none`/ORCA) and speed, with replicates whose ring is
//! jittered by the run seed. Outputs: `raw.csv` (every run), `summary.csv` (collisions, near
//! misses and UAVs lost per task with exact 95 % Poisson intervals, mean impact speed with a t
//! interval, per setting and size), `collisions`, `near_misses`, `impact_speed` and `uavs_lost`
//! (`.{png,svg}`), and with `fit` each setting's collision-cost curve (`collision_cost.csv`) and
//! the first one in the form the value function's α5 term reads (`collision_cost.toml`, MODEL.md
//! §3) with a rounds run of the paper scenario showing what the term changes in the coalitions
//! formed; `report.md` also says what avoidance buys at each size.

mod output;
mod ring;
mod tally;

pub use output::{fit_curve, CostRow, RawRow, SummaryRow};
pub use ring::{check_size, ring_of, ring_scenario, RingSizeError, MAX_RING_SIZE};

use super::stats::PowerLaw;
use super::sweep::grid;
use super::{write_csv, write_output, Study, StudyError};
use crate::mission::{EventLog, Mission, RunOptions};
use crate::model::TaskId;
use crate::physics::{AirframeName, PhysicsModel};
use crate::scenario::{self, Approach, Avoidance};
use output::{avoidance_table, plot_per_task};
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
    /// Body models: `point` (with each of `radii_m`) and/or `quadrotor` (with each of
    /// `airframes`).
    pub models: Vec<PhysicsModel>,
    /// Airframes flown under the `quadrotor` model.
    pub airframes: Vec<AirframeName>,
    /// Local avoidance: `none` and/or `orca`.
    pub avoidance: Vec<Avoidance>,
    /// A member counts as lost when it struck something faster than this (relative speed at
    /// impact, m/s); the mission itself flies on (`mission.collisions = "count"`), so the
    /// counts stay comparable across settings.
    pub loss_above_mps: f64,
    /// The worlds flown (`--world open,city`): open air, or the ring's target among the
    /// blocks of [`city_around`] (MODEL.md §8b). Not given: open air only, and the outputs
    /// have no `world` column.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub worlds: Option<Vec<World>>,
    /// `physics.level_of_detail` of every mission flown (`--level-of-detail`; default off).
    #[serde(skip_serializing_if = "crate::physics::LevelOfDetail::is_off")]
    pub level_of_detail: crate::physics::LevelOfDetail,
}

crate::names::closed_set! {
    /// Where the collision study's coalitions fly.
    #[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
    pub enum World {
        /// Open air: nothing but the UAVs, the ground and the base.
        Open = "open",
        /// The target in a cleared lot among blocks of [`city_around`].
        City = "city",
    }
}

/// The city of the collision study's `city` world: 20 m blocks 14 m apart, 12–28 m tall, 70 %
/// of the lots built within 150 m of the field's centre, 2 m kept clear around the target. With
/// it the ring and its target move by [`CITY_OFFSET_M`], so the target stands in a street
/// crossing; the ring's UAVs start above the roofs, and members serve 20 m above the target,
/// below them, in slots moved out of the blocks into the streets where the ring would put them
/// inside one.
pub fn city_around() -> crate::scenario::City {
    crate::scenario::City {
        block_m: 20.0,
        street_m: 14.0,
        height_m: [12.0, 28.0],
        coverage: Some(0.7),
        blocks: None,
        radius_m: Some(150.0),
        clear_m: Some(2.0),
    }
}

/// How far the `city` world moves the ring and its target along x and y: half a block and
/// street, to a street crossing.
pub const CITY_OFFSET_M: f64 = 17.0;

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
            models: vec![PhysicsModel::Point],
            airframes: vec![AirframeName::Cf2x],
            avoidance: vec![Avoidance::None],
            loss_above_mps: 2.0,
            worlds: None,
            level_of_detail: crate::physics::LevelOfDetail::Off,
        }
    }
}

impl CollisionsConfig {
    /// The worlds flown: the given ones, else open air.
    pub fn worlds(&self) -> &[World] {
        self.worlds.as_deref().unwrap_or(&[World::Open])
    }
}

/// One body setting of the study: the point model with a radius, or a quadrotor airframe.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Body {
    /// A ball of this radius (`f64` bits, for ordering).
    Point(u64),
    /// A quadrotor of this airframe.
    Quadrotor(AirframeName),
}

impl Body {
    /// `point` or `quadrotor`.
    pub fn model(self) -> PhysicsModel {
        match self {
            Body::Point(_) => PhysicsModel::Point,
            Body::Quadrotor(_) => PhysicsModel::Quadrotor,
        }
    }

    /// The airframe's name, empty for the point model.
    pub fn airframe(self) -> &'static str {
        match self {
            Body::Point(_) => "",
            Body::Quadrotor(a) => a.name(),
        }
    }

    /// Hull radius, metres: the ball's, or the airframe's rotor span radius.
    pub fn radius_m(self) -> f64 {
        match self {
            Body::Point(r) => f64::from_bits(r),
            Body::Quadrotor(a) => a.airframe().span_radius_m(),
        }
    }

    /// The speed a UAV of this body flies when `asked_mps` is asked ([`Airframe::flown_speed_mps`]
    /// for a quadrotor, as the scenario builder plans it).
    ///
    /// [`Airframe::flown_speed_mps`]: crate::physics::Airframe::flown_speed_mps
    pub fn flown_mps(self, asked_mps: f64) -> f64 {
        match self {
            Body::Point(_) => asked_mps,
            Body::Quadrotor(a) => a.airframe().flown_speed_mps(asked_mps),
        }
    }

    /// The legend's name of the body.
    fn label(self) -> String {
        match self {
            Body::Point(r) => format!("point r {} m", f64::from_bits(r)),
            Body::Quadrotor(a) => a.name().to_string(),
        }
    }
}

/// One mission.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CollisionRecord {
    /// Body model.
    pub model: PhysicsModel,
    /// Airframe (quadrotor only).
    pub airframe: Option<AirframeName>,
    /// Local avoidance.
    pub avoidance: Avoidance,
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
    /// Of those, with the ground, the base or a building (absent from a run recorded before it
    /// was counted: 0).
    #[serde(default)]
    pub obstacle_collisions: u32,
    /// Near misses on the task.
    pub near_misses: u32,
    /// Every requirement met.
    pub completed: bool,
    /// Collisions on the task with a known impact speed, and the sum of those speeds, m/s.
    pub impacts: u32,
    /// Σ impact speed, m/s.
    pub impact_speed_sum_mps: f64,
    /// Members whose hardest impact was above `loss_above_mps`.
    pub uavs_lost: u32,
    /// The world flown, when the study was given worlds.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub world: Option<World>,
}

/// A setting without its size: body, approach, avoidance and speed (`f64` bits).
type Setting = (Body, Approach, Avoidance, u64, Option<World>);

/// What `finish` pools per setting and size.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
struct Key {
    world: Option<World>,
    body: Body,
    approach: Approach,
    avoidance: Avoidance,
    speed: u64,
    size: usize,
}

/// The executed tasks of one setting and size, pooled.
#[derive(Clone, Debug, Default)]
struct Group {
    tasks: usize,
    collisions: u64,
    /// Of those, with the ground, the base or a building.
    obstacle_collisions: u64,
    near_misses: u64,
    lost: u64,
    impacts: u64,
    impact_sum: f64,
    /// Each run's own mean impact speed (runs with an impact).
    run_means: Vec<f64>,
}

/// The collision study.
pub struct CollisionsStudy {
    config: CollisionsConfig,
    /// The body settings, from the config (see [`CollisionsStudy::bodies`]).
    bodies: Vec<Body>,
}

impl CollisionsStudy {
    /// Checks the settings.
    pub fn new(config: CollisionsConfig) -> Result<Self, StudyError> {
        use crate::study::SettingsError as E;
        let bad = |e: E| Err(StudyError::settings("collisions", e));
        let none = |flag, what| bad(E::NoValues { flag, what });
        let expected = |flag, value: String, expected| {
            bad(E::Expected {
                flag,
                value,
                expected,
            })
        };
        if config.sizes.is_empty() {
            return none("--sizes", "coalition size");
        }
        for &n in &config.sizes {
            check_size(n).map_err(|e| {
                StudyError::settings(
                    "collisions",
                    E::Limit {
                        flag: "--sizes (sizes)",
                        value: n.to_string(),
                        source: e.into(),
                    },
                )
            })?;
        }
        if config.approaches.is_empty() {
            return none("--approaches", "approach");
        }
        if config.replicates == 0 {
            return expected("--replicates (replicates)", "0".into(), "at least 1");
        }
        for (flag, values) in [
            ("--speeds (speeds_mps)", &config.speeds_mps),
            ("--radii (radii_m)", &config.radii_m),
        ] {
            if values.is_empty() {
                return none(flag, "value");
            }
            if let Some(x) = values.iter().find(|x| !(x.is_finite() && **x > 0.0)) {
                return expected(flag, x.to_string(), "a finite number > 0");
            }
        }
        let dt_s = crate::physics::PhysicsSettings::default().dt_s;
        if let Err(e) = crate::scenario::limits::check_until(config.duration_s, dt_s) {
            return bad(E::Limit {
                flag: "--duration (duration_s)",
                value: config.duration_s.to_string(),
                source: e.into(),
            });
        }
        if !(config.alpha5.is_finite() && config.alpha5 >= 0.0) {
            return expected(
                "--alpha5 (alpha5)",
                config.alpha5.to_string(),
                "a finite number ≥ 0",
            );
        }
        if config.models.is_empty() {
            return none("--models", "body model");
        }
        if config.avoidance.is_empty() {
            return bad(E::Rule("--avoidance: give at least one"));
        }
        if config.models.contains(&PhysicsModel::Quadrotor) && config.airframes.is_empty() {
            return bad(E::Rule(
                "--airframes: the quadrotor model needs at least one airframe",
            ));
        }
        if !(config.loss_above_mps.is_finite() && config.loss_above_mps >= 0.0) {
            return expected(
                "--loss-above (loss_above_mps)",
                config.loss_above_mps.to_string(),
                "a finite number ≥ 0",
            );
        }
        if config.worlds.as_ref().is_some_and(|w| w.is_empty()) {
            return bad(E::Rule("give at least one world"));
        }
        let bodies = config
            .models
            .iter()
            .flat_map(|m| match m {
                PhysicsModel::Point => config
                    .radii_m
                    .iter()
                    .map(|r| Body::Point(r.to_bits()))
                    .collect::<Vec<_>>(),
                PhysicsModel::Quadrotor => config
                    .airframes
                    .iter()
                    .map(|&a| Body::Quadrotor(a))
                    .collect(),
            })
            .collect();
        let study = CollisionsStudy { config, bodies };
        study.check_missions()?;
        Ok(study)
    }

    /// The body settings: the point model with each radius, a quadrotor of each airframe.
    pub fn bodies(&self) -> &[Body] {
        &self.bodies
    }

    /// The lengths of the run grid's axes: world (slowest), approach, avoidance, speed, body,
    /// size, replicate (fastest), so that with one world, one model and one avoidance the runs
    /// keep the order they had before any of them existed.
    fn axes(&self) -> [usize; 7] {
        let c = &self.config;
        [
            c.worlds().len(),
            c.approaches.len(),
            c.avoidance.len(),
            c.speeds_mps.len(),
            self.bodies().len(),
            c.sizes.len(),
            c.replicates,
        ]
    }
}

impl Study for CollisionsStudy {
    type Record = CollisionRecord;
    type Timing = ();

    fn seed(&self) -> u64 {
        self.config.seed
    }

    fn runs(&self) -> usize {
        grid::size(&self.axes())
    }

    fn run(&self, index: usize, seed: u64) -> Result<(CollisionRecord, Option<()>), StudyError> {
        let c = &self.config;
        let mut at = [0; 7];
        grid::point_into(&self.axes(), index, &mut at);
        let [w, a, v, sp, b, n, rep] = at;
        let world = c.worlds.as_ref().map(|_| c.worlds()[w]);
        let body = self.bodies()[b];
        let (speed, size) = (c.speeds_mps[sp], c.sizes[n]);
        let file = self.file_at(&at, seed);
        let s = scenario::from_file(file, "ring scenario").map_err(StudyError::run(index))?;
        let mut m = Mission::new(&s, RunOptions::default(), EventLog::discard());
        m.run(None, |_| {}).map_err(StudyError::run(index))?;
        let summary = m.summary();
        let task = summary.tasks.iter().find(|t| t.task == TaskId(1));
        let uavs_lost = task.map_or(0, |t| {
            t.members
                .iter()
                .filter_map(|&id| m.uavs().iter().position(|u| u.uav.id == id))
                .filter(|&i| m.hardest_impact_mps(i) > c.loss_above_mps)
                .count() as u32
        });
        Ok((
            CollisionRecord {
                model: body.model(),
                airframe: match body {
                    Body::Quadrotor(a) => Some(a),
                    Body::Point(_) => None,
                },
                avoidance: c.avoidance[v],
                approach: c.approaches[a],
                speed_mps: speed,
                radius_m: body.radius_m(),
                size,
                replicate: rep,
                executed: task.is_some(),
                formed_size: task.map_or(0, |t| t.size),
                collisions: task.map_or(0, |t| t.collisions),
                obstacle_collisions: task.map_or(0, |t| t.obstacle_collisions),
                near_misses: task.map_or(0, |t| t.near_misses),
                completed: task.is_some_and(|t| t.completed),
                impacts: task.map_or(0, |t| t.impacts.count),
                impact_speed_sum_mps: task.map_or(0.0, |t| t.impacts.sum_mps),
                uavs_lost,
                world,
            },
            None,
        ))
    }

    fn finish(&self, records: &[CollisionRecord], dir: &Path) -> Result<Vec<PathBuf>, StudyError> {
        let mut out = Vec::new();
        let (raw, groups) = tally::group(records);
        out.push(write_csv(dir, "raw.csv", &raw)?);
        let worlds: Vec<Option<World>> = match &self.config.worlds {
            Some(w) => w.iter().map(|&w| Some(w)).collect(),
            None => vec![None],
        };
        let combos: Vec<(Body, Approach, Option<World>)> = worlds
            .iter()
            .flat_map(|&w| {
                self.bodies
                    .iter()
                    .flat_map(move |&b| self.config.approaches.iter().map(move |&a| (b, a, w)))
            })
            .collect();
        let tally::Tally {
            sum,
            panels,
            fits,
            laws,
        } = tally::tally(&groups, &combos);
        out.push(write_csv(dir, "summary.csv", &sum)?);
        plot_per_task(panels, dir, &mut out)?;
        let mut report = answers(&fits, &laws);
        report += &self.report_head();
        report += &avoidance_table(&sum);
        if self.config.fit && !fits.is_empty() {
            report += &self.write_fits(&fits, dir, &mut out)?;
        }
        out.push(write_output(dir, "report.md", &report)?);
        Ok(out)
    }
}

/// The report's first lines: per setting, how collisions per task grow with coalition size.
fn answers(
    fits: &BTreeMap<Setting, Vec<(usize, f64)>>,
    laws: &BTreeMap<Setting, PowerLaw>,
) -> String {
    let mut r = String::from("# Collisions against coalition size\n\n");
    for (setting @ (body, approach, avoidance, speed, world), points) in fits {
        let name = format!(
            "{} approach, {}, avoidance {}, {} m/s{}",
            approach.name(),
            body.label(),
            avoidance.name(),
            f64::from_bits(*speed),
            world.map_or(String::new(), |w| format!(", {w} world"))
        );
        let sizes = points.len();
        let _ = match laws.get(setting) {
            Some(l) => match l.b_ci95 {
                Some((lo, hi)) => writeln!(
                    r,
                    "- {name}: collisions per task grow as n^{:.2} [{lo:.2}, {hi:.2}] ({:.3} · n^b \
                     over {sizes} sizes)",
                    l.b, l.c
                ),
                None => writeln!(
                    r,
                    "- {name}: collisions per task grow as n^{:.2} ({sizes} sizes: too few for an \
                     interval)",
                    l.b
                ),
            },
            None if points.iter().all(|p| p.1 == 0.0) => writeln!(
                r,
                "- {name}: no collision at any of its {sizes} sizes (no growth law to fit)"
            ),
            None if sizes < 2 => writeln!(r, "- {name}: one size only (no growth law to fit)"),
            None => writeln!(
                r,
                "- {name}: no finite growth law (every collision at one extreme size)"
            ),
        };
    }
    r += "\nThe exponent `b` of `E[collisions per task] = c · n^b` is a Poisson regression with a \
          log link of the tasks' collision counts on `ln n` (maximum likelihood, so sizes without \
          a collision count), its interval the Wald 95 % interval; `summary.csv` has it per \
          setting (`exponent`, `exponent_ci95_low`, `exponent_ci95_high`).\n\n";
    r
}

impl CollisionsStudy {
    /// What every figure shows and how the counts are made.
    fn report_head(&self) -> String {
        let mut report = String::new();
        let _ = writeln!(
            report,
            "Each run: `n` UAVs on a ring of 50–70 m around one target that needs all of them; \
             {} replicates per setting (ring jittered by the run seed). A setting is a body \
             (the point model with a radius, or a quadrotor airframe), an approach, an avoidance \
             (`none` or ORCA) and a speed. Counts are of the task's members between formation \
             and execution (Rapier contact events). Intervals of rates are exact 95 % Poisson \
             (Garwood) intervals of the rate per task from the pooled count over the setting's \
             executed tasks, so a setting with no collision still has an upper bound; the mean \
             impact speed's is a t interval over the runs' own means. A member is lost when it \
             struck something faster than {} m/s (the missions fly on: `mission.collisions = \
             \"count\"`). A near miss is two members' hulls coming closer than \
             `mission.safety_distance_m` ({} m here) without touching, counted once per approach \
             of the pair; a pair that touches is a collision instead. See `summary.csv`.\n\n\
             - **`collisions`**: collisions per executed task against coalition size, one line \
             per setting; the band is the 95 % interval.\n\
             - **`near_misses`**: the same for near misses.\n\
             - **`impact_speed`**: mean relative speed at impact (at the contact point) of those collisions, m/s.\n\
             - **`uavs_lost`**: members lost per task.\n\n\
             Each figure is `NAME.{{svg,png}}` (3.5 in) and `NAME_wide.{{svg,png}}` (7.16 in), \
             PNG at 300 dpi.\n",
            self.config.replicates,
            self.config.loss_above_mps,
            crate::scenario::MissionSettings::default().safety_distance_m
        );
        report
    }

    /// `collision_cost.csv` (every setting's fitted curve) and `collision_cost.toml` (the
    /// primary setting's, ready for `[game]`), and the report's section on the cost's effect.
    fn write_fits(
        &self,
        fits: &BTreeMap<Setting, Vec<(usize, f64)>>,
        dir: &Path,
        out: &mut Vec<PathBuf>,
    ) -> Result<String, StudyError> {
        let mut rows = Vec::new();
        for ((body, approach, avoidance, speed, world), points) in fits {
            for (n, cost) in fit_curve(points).into_iter().enumerate() {
                rows.push(CostRow {
                    world: world.map(|w| w.name().to_string()),
                    model: body.model().name().into(),
                    airframe: body.airframe().into(),
                    avoidance: avoidance.name().into(),
                    approach: approach.name().into(),
                    speed_mps: f64::from_bits(*speed),
                    radius_m: body.radius_m(),
                    size: n + 1,
                    collision_cost: cost,
                });
            }
        }
        out.push(write_csv(dir, "collision_cost.csv", &rows)?);
        let c = &self.config;
        let primary = (
            self.bodies()[0],
            Approach::Direct,
            c.avoidance[0],
            c.speeds_mps[0].to_bits(),
            c.worlds.as_ref().map(|_| c.worlds()[0]),
        );
        if let Some(points) = fits.get(&primary) {
            let curve = fit_curve(points);
            let list: Vec<String> = curve.iter().map(|c| format!("{c:?}")).collect();
            let toml = format!(
                "# Collision cost fitted by `covey study collisions` (approach direct, {}, \
                 avoidance {}, {} m/s):\n\
                 # mean collisions per task by coalition size n = 1, 2, …, made non-decreasing,\n\
                 # linear between measured sizes. Paste under [game] (MODEL.md §3: − α5 · collision_cost(|S|)).\n\
                 # Every setting's curve is in collision_cost.csv.\n\
                 [game]\nalpha5 = {:?}\ncollision_cost = [{}]\n",
                primary.0.label(),
                primary.2.name(),
                c.speeds_mps[0],
                c.alpha5,
                list.join(", ")
            );
            out.push(write_output(dir, "collision_cost.toml", &toml)?);
            return self.effect(&curve);
        }
        Ok(String::new())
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
}
