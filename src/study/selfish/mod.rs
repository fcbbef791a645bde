//! `covey study selfish`: how much selfish UAVs cost and whether trust (MODEL.md §7b) gets them
//! out. The fleets (`--fleet`, [`Fleet`]): the paper scenario's 8 UAVs (its two targets and
//! fixed cooperative leaders U1, U2 per round; the selfish UAVs drawn among the followers
//! U3–U8), the same with half of them selfish (`half`) or with each target led by its nearest
//! free UAV (`nearest`, the selfish-leader arm), a 50-UAV fleet with 6 targets per round, each
//! led by its nearest free UAV (`50`, `50-half`), all with the paper's resource and requirement
//! distributions; or a scenario with its own selfish UAVs. A fraction `f` of the fleet is
//! selfish with withholding `q` (on-off attackers: cooperative for their first `m` executions);
//! `game.trust` is `off`, `filter` or `expect`, and a control arm plays the same fleet without
//! its selfish UAVs, so that the cost of lost capacity can be read off. `--set KEY=VALUE` puts
//! any scenario setting in place for every run; in mission mode `--replenish` plays the
//! mission with and without refuelling.
//!
//! Runs are paired: replicate `r` plays scenario seed `run_seed(study seed, r)` at every point,
//! and its selfish UAVs are a prefix of one permutation drawn from that seed, so off and filter
//! see the same draws and the same selfish UAVs, and a larger fraction adds UAVs to a smaller
//! one's. In rounds mode a run is `rounds` operation rounds; in mission mode it is the paper's
//! mission (physics), with each task execution as the unit in place of a round.
//!
//! Outputs (`output`): `raw.csv` (every run), `summary.csv` (per point: means and 95 % CI
//! half-widths; the rounds until every selfish UAV is excluded with its censored count),
//! `completion_<n>uav_q<q>.{png,svg}` (completion against the selfish fraction, one line per
//! arm, one file per fleet and withholding), `completion_vs_q_<n>uav_f<f>.{png,svg}` (completion
//! against `q`, one file per fleet and selfish fraction, when several `q` are given), and
//! `report.md`.
//! No wgpu, winit or egui here.

mod fleet;
mod measure;
mod output;
mod resolve;
mod rows;

pub use rows::{OrNever, RawRow, SummaryRow};

pub use fleet::{fleet_scenario, selfish_count, selfish_ids, Fleet};

use super::{Study, StudyError};
use crate::game::TrustMode;
use crate::model::Behaviour;
use crate::scenario::{self, ScenarioFile};
use serde::{Deserialize, Serialize};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

crate::names::closed_set! {
    /// What one run plays.
    #[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
    pub enum SelfishMode {
        /// Operation rounds without physics (MODEL.md §9): the unit is a round.
        #[default]
        Rounds = "rounds",
        /// The physics mission with the paper's mission settings: the unit is a task execution.
        Mission = "mission",
    }
}

impl SelfishMode {
    /// What the unit of time is called in outputs.
    pub fn unit(self) -> &'static str {
        match self {
            SelfishMode::Rounds => "round",
            SelfishMode::Mission => "execution",
        }
    }
}

/// One line of the study's figures: a trust mode, or the control (the fleet without its selfish
/// UAVs, trust as the default).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Arm {
    /// The fleet as drawn, with `game.trust` set to this mode.
    Trust(TrustMode),
    /// The fleet without its selfish UAVs.
    Without,
}

impl Arm {
    /// The name in CSV: the trust mode's, or `without`.
    pub fn name(self) -> &'static str {
        match self {
            Arm::Trust(t) => t.name(),
            Arm::Without => "without",
        }
    }

    /// The legend of its line.
    pub fn label(self) -> String {
        match self {
            Arm::Trust(t) => format!("trust = {}", t.name()),
            Arm::Without => "without the selfish UAVs".into(),
        }
    }
}

/// Settings of the selfish study.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SelfishConfig {
    /// Study seed (the replicates' scenario seeds derive from it).
    pub seed: u64,
    /// The fleets played, in order.
    pub fleets: Vec<Fleet>,
    /// Fractions of the fleet that are selfish, each in `[0, 1]` (at most 6/8 for the paper
    /// fleet, whose selfish UAVs are followers; `half`, `50-half` and scenarios play their own).
    pub fractions: Vec<f64>,
    /// Withholding `q` of the selfish UAVs, each in `(0, 1]`.
    pub withholding: Vec<f64>,
    /// Trust modes compared.
    pub trust: Vec<TrustMode>,
    /// On-off attackers: selfish UAVs behave cooperatively for their first `m` executions, one
    /// value per point (0: selfish from the first).
    pub defect_after: Vec<u32>,
    /// Whether a control arm plays each point's fleet without its selfish UAVs.
    pub control: bool,
    /// Replicates (scenario seeds) per point.
    pub seeds: usize,
    /// Rounds or mission.
    pub mode: SelfishMode,
    /// Operation rounds per run (rounds mode).
    pub rounds: u32,
    /// The selfish share of coalitions is also reported after this many units (rounds or
    /// executions).
    pub warmup: u32,
    /// Mission mode: `mission.replenish` values played, each a point (empty: the scenario's own).
    pub replenish: Vec<bool>,
    /// `KEY=VALUE` settings put in every run's scenario before the fleet is built (a sweep's
    /// `--set` with one value).
    pub set: Vec<String>,
}

impl Default for SelfishConfig {
    fn default() -> Self {
        SelfishConfig {
            seed: 1,
            fleets: Fleet::DEFAULT.to_vec(),
            fractions: vec![0.0, 0.125, 0.25, 0.5],
            withholding: vec![1.0, 0.5],
            trust: vec![TrustMode::Off, TrustMode::Filter, TrustMode::Expect],
            defect_after: vec![0],
            control: true,
            seeds: 10,
            mode: SelfishMode::Rounds,
            rounds: 30,
            warmup: 5,
            replenish: Vec::new(),
            set: Vec::new(),
        }
    }
}

/// One run: one point, one replicate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SelfishRecord {
    /// The fleet's name (`paper`, `half`, `nearest`, `50`, `50-half`, or the scenario).
    #[serde(default)]
    pub fleet_name: String,
    /// UAVs in the fleet.
    pub fleet: usize,
    /// `mission.replenish` of the run.
    #[serde(default)]
    pub replenish: bool,
    /// The fraction asked for.
    pub fraction: f64,
    /// `q` of the selfish UAVs.
    pub withholding: f64,
    /// `m` of the selfish UAVs (cooperative for their first `m` executions).
    pub defect_after: u32,
    /// `game.trust`, or the control without the selfish UAVs.
    pub trust: Arm,
    /// Replicate number.
    pub replicate: usize,
    /// The scenario seed.
    pub scenario_seed: u64,
    /// The selfish UAVs, ascending.
    pub selfish: Vec<u32>,
    /// Tasks (rounds mode: targets × rounds) or executions (mission mode).
    pub tasks: u32,
    /// Of those, completed with every requirement met.
    pub completed: u32,
    /// Coalitions formed (rounds) or executed (mission).
    pub formed: u32,
    /// Of those, with at least one selfish member (leader included).
    pub formed_selfish: u32,
    /// Coalitions formed after the first `warmup` units.
    pub formed_late: u32,
    /// Of those, with a selfish member.
    pub formed_late_selfish: u32,
    /// Resources committed but withheld by selfish members (consumable types, summed).
    pub withheld: f64,
    /// Resources spent by cooperative members on tasks that fell short.
    pub wasted_cooperative: f64,
    /// Units until every selfish UAV is excluded (trust below `trust_min` with `trust =
    /// filter`) for good; `None`: censored (not within the run, or `trust = off`).
    pub excluded_after: Option<u32>,
    /// Units until every selfish UAV's trust is below `trust_min` for good, whatever the mode
    /// (with `off`: when trust would have excluded them); `None`: censored.
    pub identified_after: Option<u32>,
    /// Units played (rounds, or executions in the mission).
    pub units: u32,
    /// Targets in the mission (rounds mode: tasks).
    pub targets: u32,
    /// Targets done in the mission (rounds mode: tasks completed).
    pub targets_done: u32,
    /// Simulated seconds (rounds mode: 0).
    pub sim_time_s: f64,
}

impl SelfishRecord {
    /// Completed tasks per task; `None` without tasks.
    pub fn completion(&self) -> Option<f64> {
        ratio(self.completed, self.tasks)
    }

    /// Share of formed coalitions with a selfish member; `None` without coalitions.
    pub fn selfish_share(&self) -> Option<f64> {
        ratio(self.formed_selfish, self.formed)
    }

    /// The same after the warm-up.
    pub fn selfish_share_late(&self) -> Option<f64> {
        ratio(self.formed_late_selfish, self.formed_late)
    }
}

fn ratio(a: u32, b: u32) -> Option<f64> {
    (b > 0).then(|| f64::from(a) / f64::from(b))
}

/// One fleet as the study plays it: its base scenario file (`--set` applied), its size, the
/// fractions it plays and, for a scenario, its own selfish UAVs.
pub(crate) struct FleetPlan {
    pub(crate) fleet: Fleet,
    base: ScenarioFile,
    pub(crate) size: usize,
    pub(crate) fractions: Vec<f64>,
    own: Option<BTreeSet<u32>>,
    /// File-name tag: `8uav`, `8uav_half`, `8uav_nearest`, `50uav`, `50uav_half`, or the
    /// scenario's name.
    pub(crate) tag: String,
    /// How the report names it.
    pub(crate) title: String,
}

/// The selfish study.
pub struct SelfishStudy {
    config: SelfishConfig,
    pub(crate) plans: Vec<FleetPlan>,
}

/// One point of the grid, as indices into the config's (and its fleet's) lists.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) struct Point {
    pub(crate) fleet: usize,
    pub(crate) fraction: usize,
    pub(crate) withholding: usize,
    pub(crate) defect: usize,
    pub(crate) replenish: usize,
    pub(crate) trust: usize,
}

/// `--set KEY=VALUE` pairs.
fn assignments(set: &[String]) -> Result<Vec<(&str, &str)>, StudyError> {
    use crate::study::SettingsError as E;
    set.iter()
        .map(|kv| {
            kv.split_once('=')
                .filter(|(k, _)| !k.trim().is_empty())
                .map(|(k, v)| (k.trim(), v.trim()))
                .ok_or_else(|| {
                    StudyError::settings(
                        "selfish",
                        E::Expected {
                            flag: "--set (set)",
                            value: kv.clone(),
                            expected: "KEY=VALUE, e.g. game.trust_min=0.55",
                        },
                    )
                })
        })
        .collect()
}

/// `file` with `set` applied (and its own seed kept).
fn with_sets(file: &ScenarioFile, set: &[(&str, &str)]) -> Result<ScenarioFile, StudyError> {
    if set.is_empty() {
        return Ok(file.clone());
    }
    let table = toml::Table::try_from(file).expect("a scenario file is a TOML table");
    crate::study::sweep::grid::apply(&table, set, file.scenario.seed).map_err(|e| {
        StudyError::settings(
            "selfish",
            crate::study::SettingsError::Invalid {
                flag: "--set (set)",
                source: e.into(),
            },
        )
    })
}

impl FleetPlan {
    fn new(
        fleet: &Fleet,
        paper: &ScenarioFile,
        config: &SelfishConfig,
        set: &[(&str, &str)],
    ) -> Result<FleetPlan, StudyError> {
        use crate::study::SettingsError as E;
        let Fleet::Scenario(name) = fleet else {
            let size = fleet.preset_size().expect("a preset has a size");
            let fractions = fleet.fractions(&config.fractions);
            for &f in &fractions {
                if selfish_count(f, size) > fleet.eligible().len() {
                    return Err(StudyError::settings(
                        "selfish",
                        E::TooManySelfish {
                            fraction: f,
                            selfish: selfish_count(f, size),
                            fleet: size,
                            eligible: fleet.eligible().len(),
                        },
                    ));
                }
            }
            let (tag, title) = match fleet {
                Fleet::Paper => ("8uav", "8 UAVs (the paper fleet)"),
                Fleet::Half => ("8uav_half", "8 UAVs, half of them selfish"),
                Fleet::Nearest => (
                    "8uav_nearest",
                    "8 UAVs, each target led by its nearest free UAV",
                ),
                Fleet::Large => ("50uav", "50 UAVs"),
                _ => ("50uav_half", "50 UAVs, half of them selfish"),
            };
            return Ok(FleetPlan {
                fleet: fleet.clone(),
                base: with_sets(paper, set)?,
                size,
                fractions,
                own: None,
                tag: tag.into(),
                title: title.into(),
            });
        };
        let file = scenario::resolve(name)
            .map_err(StudyError::Scenario)?
            .file()
            .clone();
        let base = with_sets(&file, set)?;
        let built = scenario::from_file(base.clone(), name).map_err(StudyError::Scenario)?;
        let own: BTreeSet<u32> = built
            .fleet()
            .iter()
            .filter(|u| u.behaviour.is_selfish())
            .map(|u| u.id.get())
            .collect();
        let size = built.fleet().len();
        let tag: String = base
            .scenario
            .name
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || c == '-' {
                    c
                } else {
                    '_'
                }
            })
            .collect();
        Ok(FleetPlan {
            fleet: fleet.clone(),
            fractions: vec![own.len() as f64 / size.max(1) as f64],
            title: format!("{name}: {size} UAVs, {} of them selfish", own.len()),
            base,
            size,
            own: Some(own),
            tag,
        })
    }

    /// The selfish UAVs of a run with scenario seed `seed` at `fraction`.
    fn selfish(&self, seed: u64, fraction: f64) -> BTreeSet<u32> {
        match &self.own {
            Some(own) => own.clone(),
            None => selfish_ids(seed, &self.fleet, self.size, fraction),
        }
    }
}

impl SelfishStudy {
    /// Checks the settings and loads the embedded paper scenario and the fleets' scenarios.
    pub fn new(config: SelfishConfig) -> Result<Self, StudyError> {
        use crate::study::SettingsError as E;
        let bad = |e: E| Err(StudyError::settings("selfish", e));
        let none = |flag, what| bad(E::NoValues { flag, what });
        if config.seeds == 0 {
            return bad(E::Expected {
                flag: "--seeds (seeds)",
                value: "0".into(),
                expected: "at least 1",
            });
        }
        if config.fleets.is_empty() {
            return none("--fleet", "fleet");
        }
        if config.trust.is_empty() {
            return none("--trust", "trust mode");
        }
        if config.defect_after.is_empty() {
            return none("--defect-after", "value");
        }
        if config.mode == SelfishMode::Rounds {
            if !config.replenish.is_empty() {
                return bad(E::Rule(
                    "--replenish is for --mode mission: rounds mode redraws every UAV's \
                     resources each round",
                ));
            }
            if let Err(e) = crate::scenario::limits::check_rounds(config.rounds) {
                return bad(E::Limit {
                    flag: "--rounds (rounds)",
                    value: config.rounds.to_string(),
                    source: e.into(),
                });
            }
        }
        if config.fractions.is_empty() {
            return none("--fractions", "fraction");
        }
        if let Some(f) = config
            .fractions
            .iter()
            .find(|f| !(f.is_finite() && (0.0..=1.0).contains(*f)))
        {
            return bad(E::Expected {
                flag: "--fractions (fractions)",
                value: f.to_string(),
                expected: "a fraction in [0, 1]",
            });
        }
        if config.withholding.is_empty() {
            return none("--withholding", "value");
        }
        if let Some(q) = config
            .withholding
            .iter()
            .find(|q| !(q.is_finite() && **q > 0.0 && **q <= 1.0))
        {
            return bad(E::Expected {
                flag: "--withholding (withholding)",
                value: q.to_string(),
                expected: "a share in (0, 1]",
            });
        }
        let set = assignments(&config.set)?;
        let paper = scenario::resolve("paper")
            .map_err(StudyError::Scenario)?
            .file()
            .clone();
        let plans = config
            .fleets
            .iter()
            .map(|f| FleetPlan::new(f, &paper, &config, &set))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(SelfishStudy { config, plans })
    }

    /// The lines of every figure: the trust modes, then the control.
    pub fn arms(&self) -> Vec<Arm> {
        let c = &self.config;
        let mut arms: Vec<Arm> = c.trust.iter().copied().map(Arm::Trust).collect();
        if c.control {
            arms.push(Arm::Without);
        }
        arms
    }

    /// The `mission.replenish` values played (`None`: the scenario's own).
    fn replenish_values(&self) -> Vec<Option<bool>> {
        if self.config.replenish.is_empty() {
            vec![None]
        } else {
            self.config.replenish.iter().copied().map(Some).collect()
        }
    }

    /// The points in run order (fleet, fraction, withholding, defect-after, replenish, arm;
    /// replicates innermost).
    pub(crate) fn points(&self) -> Vec<Point> {
        let c = &self.config;
        let arms = self.arms().len();
        let refuel = self.replenish_values().len();
        let mut out = Vec::new();
        for (fleet, plan) in self.plans.iter().enumerate() {
            for fraction in 0..plan.fractions.len() {
                for withholding in 0..c.withholding.len() {
                    for defect in 0..c.defect_after.len() {
                        for replenish in 0..refuel {
                            for trust in 0..arms {
                                out.push(Point {
                                    fleet,
                                    fraction,
                                    withholding,
                                    defect,
                                    replenish,
                                    trust,
                                });
                            }
                        }
                    }
                }
            }
        }
        out
    }

    /// Run `index` as (point, replicate).
    fn decode(&self, index: usize) -> (Point, usize) {
        let seeds = self.config.seeds;
        (self.points()[index / seeds], index % seeds)
    }

    /// The scenario seed of replicate `r`, shared by every point.
    pub fn replicate_seed(&self, r: usize) -> u64 {
        super::run_seed(self.config.seed, r)
    }
}

impl Study for SelfishStudy {
    type Record = SelfishRecord;
    type Timing = ();

    fn seed(&self) -> u64 {
        self.config.seed
    }

    fn runs(&self) -> usize {
        self.points().len().saturating_mul(self.config.seeds)
    }

    fn run(&self, index: usize, _seed: u64) -> Result<(SelfishRecord, Option<()>), StudyError> {
        let c = &self.config;
        let (p, replicate) = self.decode(index);
        let plan = &self.plans[p.fleet];
        let (fraction, q, defect_after, arm) = (
            plan.fractions[p.fraction],
            c.withholding[p.withholding],
            c.defect_after[p.defect],
            self.arms()[p.trust],
        );
        let seed = self.replicate_seed(replicate);
        let selfish = plan.selfish(seed, fraction);
        let behaviour = Behaviour::Selfish {
            withholding: q,
            defect_after_tasks: defect_after,
        };
        let mut file = fleet_scenario(&plan.base, &plan.fleet, seed, &selfish, behaviour, arm);
        if let Some(r) = self.replenish_values()[p.replenish] {
            file.mission.replenish = r;
        }
        let replenish = file.mission.replenish;
        let s =
            scenario::from_file(file, "selfish study scenario").map_err(StudyError::run(index))?;
        let m = match c.mode {
            SelfishMode::Rounds => measure::rounds(&s, c.rounds, c.warmup),
            SelfishMode::Mission => measure::mission(&s, c.warmup),
        }
        .map_err(StudyError::run(index))?;
        Ok((
            SelfishRecord {
                fleet_name: plan.fleet.name().to_string(),
                fleet: plan.size,
                replenish,
                fraction,
                withholding: q,
                defect_after,
                trust: arm,
                replicate,
                scenario_seed: seed,
                selfish: selfish.iter().copied().collect(),
                tasks: m.tasks,
                completed: m.completed,
                formed: m.formed,
                formed_selfish: m.formed_selfish,
                formed_late: m.formed_late,
                formed_late_selfish: m.formed_late_selfish,
                withheld: m.withheld,
                wasted_cooperative: m.wasted_cooperative,
                // No selfish UAV (or none left, in the control): nothing to exclude.
                excluded_after: if selfish.is_empty() || arm == Arm::Without {
                    Some(0)
                } else if arm != Arm::Trust(TrustMode::Off) {
                    m.identified_after
                } else {
                    None
                },
                identified_after: m.identified_after,
                units: m.units,
                targets: m.targets,
                targets_done: m.targets_done,
                sim_time_s: m.sim_time_s,
            },
            None,
        ))
    }

    fn finish(&self, records: &[SelfishRecord], dir: &Path) -> Result<Vec<PathBuf>, StudyError> {
        output::finish(self, records, dir)
    }
}
