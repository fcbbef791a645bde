//! `covey study baselines`: covey's methods against the 2024 coalition-formation methods ported
//! to covey's coalition value (`switch`: IROS 2024's switching from a layered matching;
//! `matching`: Sci. China 2024's layered matching with stability eviction), with the exact
//! coverage bound (HiGHS, proven optimal or marked), on instances where coalitions are needed
//! ([`baseline_instance`]: three types, UAVs holding 1–10 of each, tasks requiring 6–14 of
//! each).
//!
//! One run is one instance of one size (`UAVs × tasks`): every method forms every task's
//! coalition together (the negotiation of MODEL.md §2 for the per-leader methods, one joint
//! partition for the joint ones) from the same leaders — each task's nearest UAV not already
//! leading — and the MILP bound is solved on the same problem. A run's record depends on the
//! study seed and its index only (deterministic B&B node limit, no clock), so shards, resume and
//! merge give the same bytes; the formation times go to `timings.csv` only.

mod output;

pub use output::{sign_test, RawRow, SummaryRow, TimingRow};

use super::{Study, StudyError};
use crate::game::{
    baseline_instance, coverage_bound, coverage_table, form_coalitions, Coalition, CoverageBound,
    Formation, Instance, Method,
};
use crate::rng::{stream, Purpose};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// One instance size.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Size {
    /// UAVs (leaders included).
    pub uavs: usize,
    /// Tasks (one leader each).
    pub tasks: usize,
}

impl std::fmt::Display for Size {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}x{}", self.uavs, self.tasks)
    }
}

/// An instance size that is not `UAVSxTASKS` within the limits; the message names it.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum SizeError {
    /// Not `UAVSxTASKS`.
    #[error("`{given}`: expected UAVSxTASKS with more UAVs than tasks, e.g. 50x20")]
    Syntax {
        /// What was given.
        given: String,
    },
    /// No task, no more UAVs than tasks, or more than [`MAX_BASELINE_UAVS`] UAVs.
    #[error(
        "`{size}`: expected UAVSxTASKS with at least one task, more UAVs than tasks and at most \
         {MAX_BASELINE_UAVS} UAVs (study::baselines::MAX_BASELINE_UAVS), e.g. 50x20"
    )]
    OutOfRange {
        /// The size.
        size: Size,
    },
}

/// A node budget out of range; the message names the limit.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("expected 1 to {MAX_BOUND_NODES} nodes (study::baselines::MAX_BOUND_NODES), got {given}")]
pub struct BoundNodesError {
    /// The budget given.
    pub given: u64,
}

impl std::str::FromStr for Size {
    type Err = SizeError;

    /// `UAVSxTASKS`, e.g. `50x20`, within [`Size::check`].
    fn from_str(s: &str) -> Result<Size, SizeError> {
        let bad = || SizeError::Syntax { given: s.into() };
        let (u, t) = s.trim().split_once(['x', 'X', '×']).ok_or_else(bad)?;
        let uavs: usize = u.trim().parse().map_err(|_| bad())?;
        let tasks: usize = t.trim().parse().map_err(|_| bad())?;
        Size { uavs, tasks }.check()
    }
}

/// Most UAVs of one baselines instance (`--sizes`): the exact bound is a MIP over every UAV
/// and task, and the `switch` and `matching` baselines iterate over all pairs.
pub const MAX_BASELINE_UAVS: usize = 10_000;

/// Most branch-and-bound nodes the bound may use per instance (`--bound-nodes`): 50 times
/// [`BOUND_NODE_LIMIT`](crate::game::BOUND_NODE_LIMIT), the default.
pub const MAX_BOUND_NODES: u64 = 1_000_000;

impl Size {
    /// At least one task, more UAVs than tasks and at most [`MAX_BASELINE_UAVS`] UAVs; the
    /// message names the size and the limit.
    pub fn check(self) -> Result<Size, SizeError> {
        if self.tasks == 0 || self.uavs <= self.tasks || self.uavs > MAX_BASELINE_UAVS {
            return Err(SizeError::OutOfRange { size: self });
        }
        Ok(self)
    }
}

/// A branch-and-bound node budget is 1 to [`MAX_BOUND_NODES`]; the message names the limit.
pub fn check_bound_nodes(n: u64) -> Result<u64, BoundNodesError> {
    if !(1..=MAX_BOUND_NODES).contains(&n) {
        return Err(BoundNodesError { given: n });
    }
    Ok(n)
}

/// Settings of the baselines study.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BaselinesConfig {
    /// Study seed.
    pub seed: u64,
    /// Instance sizes.
    pub sizes: Vec<Size>,
    /// Instances per size.
    pub seeds: usize,
    /// The methods compared (the first is the reference of the paired tests).
    pub methods: Vec<Method>,
    /// Branch-and-bound nodes the bound may use per instance.
    pub bound_nodes: u64,
}

impl Default for BaselinesConfig {
    fn default() -> Self {
        BaselinesConfig {
            seed: 1,
            sizes: ["10x3", "50x10", "50x20", "100x40"]
                .iter()
                .map(|s| s.parse().expect("a valid size"))
                .collect(),
            seeds: 30,
            methods: vec![
                Method::MergeSplitPlus,
                Method::MergeSplit,
                Method::Switch,
                Method::Matching,
                Method::Closest,
                Method::ClosestPrune,
            ],
            bound_nodes: crate::game::BOUND_NODE_LIMIT,
        }
    }
}

/// One method on one instance.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MethodResult {
    /// Method name.
    pub method: String,
    /// Tasks whose coalition was formed and covers the task.
    pub covered: usize,
    /// Over the covering coalitions: `1 − surplus / contributed` of the required types (`None`
    /// with none).
    pub resource_use: Option<f64>,
    /// Members (leader included) per covering coalition (`None` with none).
    pub members_per_covered: Option<f64>,
    /// Σ over the covering coalitions' members of the distance to their target, metres.
    pub distance_m: f64,
}

/// One run: one instance.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BaselinesRecord {
    /// Its size.
    pub size: Size,
    /// Instance number within the size.
    pub replicate: usize,
    /// Per method, in the config's order.
    pub methods: Vec<MethodResult>,
    /// The exact bound.
    pub bound: CoverageBound,
}

/// Wall-clock times of one run (not reproducible).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BaselinesTiming {
    /// Microseconds per formation, per method in the config's order.
    pub formation_us: Vec<f64>,
    /// Microseconds of the bound's solve.
    pub bound_us: f64,
}

/// The baselines study.
pub struct BaselinesStudy {
    config: BaselinesConfig,
}

impl BaselinesStudy {
    /// Checks the settings.
    pub fn new(config: BaselinesConfig) -> Result<Self, StudyError> {
        use crate::study::SettingsError as E;
        let bad = |e: E| StudyError::settings("baselines", e);
        if config.sizes.is_empty() || config.seeds == 0 {
            return Err(bad(E::Rule("give at least one --sizes and --seeds ≥ 1")));
        }
        for size in &config.sizes {
            size.check().map_err(|e| {
                bad(E::Invalid {
                    flag: "--sizes (sizes)",
                    source: e.into(),
                })
            })?;
        }
        check_bound_nodes(config.bound_nodes).map_err(|e| {
            bad(E::Limit {
                flag: "--bound-nodes (bound_nodes)",
                value: config.bound_nodes.to_string(),
                source: e.into(),
            })
        })?;
        if config.methods.is_empty() {
            return Err(bad(E::Rule("give at least one method")));
        }
        if config.methods.contains(&Method::Exhaustive) {
            return Err(bad(E::Rule(
                "--methods exhaustive: it is limited to 20 bidders a task; these instances have more",
            )));
        }
        let mut seen = std::collections::BTreeSet::new();
        if let Some(m) = config.methods.iter().find(|m| !seen.insert(m.name())) {
            return Err(bad(E::Twice {
                flag: "--methods",
                value: m.to_string(),
            }));
        }
        super::check_runs(config.sizes.len() as f64 * config.seeds as f64)?;
        Ok(BaselinesStudy { config })
    }

    /// The instance of run `index`, drawn from its seed.
    pub fn instance(&self, index: usize, seed: u64) -> (Size, usize, Instance) {
        let size = self.config.sizes[index / self.config.seeds];
        let mut rng = stream(
            seed,
            Purpose::TargetGenerator,
            &[size.uavs as u64, size.tasks as u64],
        );
        (
            size,
            index % self.config.seeds,
            baseline_instance(&mut rng, size.uavs, size.tasks, seed),
        )
    }
}

/// The figures of one formation on `instance`.
pub fn measured(method: Method, instance: &Instance, f: &Formation) -> MethodResult {
    let covering: Vec<&Coalition> = f
        .coalitions
        .iter()
        .filter(|c| c.formed && c.covers)
        .collect();
    let (mut contributed, mut surplus, mut distance, mut members) = (0.0, 0.0, 0.0, 0usize);
    for c in &covering {
        let Some(task) = instance.tasks.iter().find(|t| t.id == c.task) else {
            continue;
        };
        let uavs: Vec<_> = instance
            .uavs
            .iter()
            .filter(|u| c.members.contains(&u.id))
            .collect();
        members += uavs.len();
        for row in coverage_table(task, &uavs, &instance.resources) {
            contributed += row.available;
            surplus += (row.available - row.required).max(0.0);
        }
        distance += uavs
            .iter()
            .map(|u| u.position.distance(task.position))
            .sum::<f64>();
    }
    let n = covering.len();
    MethodResult {
        method: method.name().into(),
        covered: n,
        resource_use: (contributed > 0.0).then(|| 1.0 - surplus / contributed),
        members_per_covered: (n > 0).then(|| members as f64 / n as f64),
        distance_m: distance,
    }
}

impl Study for BaselinesStudy {
    type Record = BaselinesRecord;
    type Timing = BaselinesTiming;

    fn seed(&self) -> u64 {
        self.config.seed
    }

    fn runs(&self) -> usize {
        self.config.sizes.len().saturating_mul(self.config.seeds)
    }

    fn run(
        &self,
        index: usize,
        seed: u64,
    ) -> Result<(BaselinesRecord, Option<BaselinesTiming>), StudyError> {
        let (size, replicate, instance) = self.instance(index, seed);
        let problem = instance.problem();
        let mut methods = Vec::new();
        let mut formation_us = Vec::new();
        // The formation covering the most tasks seeds the bound's search.
        let mut best: Option<(usize, Formation)> = None;
        for &m in &self.config.methods {
            let t0 = Instant::now();
            let f = form_coalitions(&problem, m).map_err(StudyError::run(index))?;
            formation_us.push(t0.elapsed().as_secs_f64() * 1e6);
            let r = measured(m, &instance, &f);
            if best.as_ref().is_none_or(|b| r.covered > b.0) {
                best = Some((r.covered, f));
            }
            methods.push(r);
        }
        let known = best.map(|b| b.1.coalitions).unwrap_or_default();
        let t0 = Instant::now();
        let b = coverage_bound(&problem, self.config.bound_nodes, &known)
            .map_err(StudyError::run(index))?;
        let bound_us = t0.elapsed().as_secs_f64() * 1e6;
        Ok((
            BaselinesRecord {
                size,
                replicate,
                methods,
                bound: b,
            },
            Some(BaselinesTiming {
                formation_us,
                bound_us,
            }),
        ))
    }

    fn finish(&self, records: &[BaselinesRecord], dir: &Path) -> Result<Vec<PathBuf>, StudyError> {
        output::write(&self.config, records, dir)
    }

    fn finish_timings(
        &self,
        records: &[BaselinesRecord],
        timings: &[Option<BaselinesTiming>],
        dir: &Path,
    ) -> Result<Vec<PathBuf>, StudyError> {
        output::timings(&self.config, records, timings, dir)
    }
}
