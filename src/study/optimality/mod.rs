//! `covey study optimality`: merge-and-split and merge-split-plus against `exhaustive`, `closest`
//! and `closest-prune`, on two kinds of run:
//!
//! - **random one-task instances** with 4 to 20 bidders: value gap to the best coalition found
//!   (the optimum wherever `exhaustive` ran), E.F., coverage rate, and coverage of the instances
//!   that `exhaustive` covers;
//! - **the paper scenario's rounds** (`scenarios/paper.toml` with trust off, so every UAV bids in
//!   every round), one run per seed: tasks covered, tasks covered where `exhaustive` covers the
//!   same round's task, and mean E.F.
//!
//! Each run's draws come from its seed only, so `raw.csv`, `summary.csv`, `paper.csv`,
//! `report.md` and the `optimality_*` plots are the same bytes from run to run. Run times are
//! wall-clock, measured on the machine that ran the study and not reproducible: they are kept out
//! of the run records (an [`OptimalityTiming`] beside each) and written only to `timings.csv`,
//! `timings_paper.csv`, `timings_summary.csv` and `timings_optimality.{png,svg}`.

mod output;
mod paper;

pub use output::{PaperRow, RawRow, SummaryRow, TimingPaperRow, TimingRow, TimingSummaryRow};

use super::{Study, StudyError};
use crate::game::{random_instance, InstanceTask, Method, TaskContext, EXHAUSTIVE_MAX_BIDDERS};
use crate::model::UavId;
use crate::rng::{stream, Purpose};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Settings of the optimality study.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OptimalityConfig {
    /// Study seed.
    pub seed: u64,
    /// Bidder counts to sweep.
    pub bidders: Vec<usize>,
    /// Random instances per bidder count.
    pub instances: usize,
    /// Seeds of the paper scenario's rounds (one run each; empty: none).
    #[serde(default = "default_paper_seeds")]
    pub paper_seeds: Vec<u64>,
    /// Rounds per paper-scenario run.
    #[serde(default = "default_paper_rounds")]
    pub paper_rounds: u32,
}

fn default_paper_seeds() -> Vec<u64> {
    vec![7, 11, 23, 42]
}

fn default_paper_rounds() -> u32 {
    30
}

impl Default for OptimalityConfig {
    fn default() -> Self {
        OptimalityConfig {
            seed: 1,
            bidders: vec![4, 8, 12, 16, 20],
            instances: 20,
            paper_seeds: default_paper_seeds(),
            paper_rounds: default_paper_rounds(),
        }
    }
}

/// One method on one random instance.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MethodPoint {
    /// Method name.
    pub method: String,
    /// `v(S)`.
    pub value: f64,
    /// Members, leader included.
    pub size: usize,
    /// E.F. of the coalition.
    pub efficiency_factor: f64,
    /// Whether it covers the task.
    pub covers: bool,
}

/// One random instance.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct InstanceRecord {
    /// Bidders (leader excluded).
    pub bidders: usize,
    /// Per method, in [`METHODS`] order (`exhaustive` absent above its limit).
    pub methods: Vec<MethodPoint>,
}

/// One method over one seed of the paper scenario's rounds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PaperPoint {
    /// Method name.
    pub method: String,
    /// Tasks negotiated (rounds × targets).
    pub tasks: usize,
    /// Tasks whose coalition covers the task.
    pub covered: usize,
    /// Tasks whose `exhaustive` coalition (same round, same task) covers it.
    pub exhaustive_covered: usize,
    /// Of those, the tasks this method covers too.
    pub covered_where_exhaustive_covers: usize,
    /// Coalitions formed (the leader not alone): what the mean E.F. is over.
    pub formed: usize,
    /// Mean E.F. of the coalitions formed (none formed: `None`).
    pub mean_efficiency_factor: Option<f64>,
}

/// One seed of the paper scenario's rounds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PaperRecord {
    /// The scenario seed.
    pub seed: u64,
    /// Per method, in [`METHODS`] order.
    pub methods: Vec<PaperPoint>,
}

/// One run of the study.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum OptimalityRecord {
    /// A random one-task instance.
    Instance(InstanceRecord),
    /// A seed of the paper scenario's rounds.
    Paper(PaperRecord),
}

/// The wall-clock run times of one run (not reproducible).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OptimalityTiming {
    /// Microseconds per method, in the order of the record's methods.
    pub time_us: Vec<f64>,
}

/// The methods compared.
pub const METHODS: [Method; 5] = [
    Method::MergeSplit,
    Method::MergeSplitPlus,
    Method::Exhaustive,
    Method::Closest,
    Method::ClosestPrune,
];

/// Most bidders of one random instance (`--bidders`): the instance holds them and its leader,
/// a fleet of at most [`MAX_UAVS`](crate::scenario::limits::MAX_UAVS).
pub const MAX_BIDDERS: usize = crate::scenario::limits::MAX_UAVS as usize - 1;

/// A bidder count out of range; the message names the limit (the caller the flag).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error(
    "expected 1 to {MAX_BIDDERS} bidders (study::optimality::MAX_BIDDERS: with the leader, \
     scenario::limits::MAX_UAVS), got {given}"
)]
pub struct BiddersError {
    /// The count given.
    pub given: usize,
}

/// A bidder count is 1 to [`MAX_BIDDERS`]; the message names the limit (the caller the flag).
pub fn check_bidders(n: usize) -> Result<usize, BiddersError> {
    if !(1..=MAX_BIDDERS).contains(&n) {
        return Err(BiddersError { given: n });
    }
    Ok(n)
}

/// The optimality study.
pub struct OptimalityStudy {
    config: OptimalityConfig,
}

impl OptimalityStudy {
    /// Checks the settings.
    pub fn new(config: OptimalityConfig) -> Result<Self, StudyError> {
        use crate::study::SettingsError as E;
        let bad = |e: E| StudyError::settings("optimality", e);
        if config.bidders.is_empty() {
            return Err(bad(E::NoValues {
                flag: "--bidders",
                what: "bidder count",
            }));
        }
        if config.instances == 0 {
            return Err(bad(E::Expected {
                flag: "--instances (instances)",
                value: "0".into(),
                expected: "at least 1",
            }));
        }
        for &n in &config.bidders {
            check_bidders(n).map_err(|e| {
                bad(E::Limit {
                    flag: "--bidders (bidders)",
                    value: n.to_string(),
                    source: e.into(),
                })
            })?;
        }
        if !config.paper_seeds.is_empty() {
            crate::scenario::limits::check_rounds(config.paper_rounds).map_err(|e| {
                bad(E::Limit {
                    flag: "--paper-rounds (paper_rounds)",
                    value: config.paper_rounds.to_string(),
                    source: e.into(),
                })
            })?;
        }
        Ok(OptimalityStudy { config })
    }

    /// Runs on random instances (the paper-scenario runs come after them).
    fn instance_runs(&self) -> usize {
        self.config
            .bidders
            .len()
            .saturating_mul(self.config.instances)
    }

    /// Random instance `index` with `n` bidders.
    fn instance(
        &self,
        index: usize,
        seed: u64,
    ) -> Result<(OptimalityRecord, Option<OptimalityTiming>), StudyError> {
        let n = self.config.bidders[index / self.config.instances];
        let mut rng = stream(seed, Purpose::TargetGenerator, &[n as u64]);
        let instance = random_instance(&mut rng, n + 1, 400.0, InstanceTask::Drawn, seed);
        let problem = instance.problem();
        let bidders: Vec<UavId> = (2..=n as u32 + 1).map(UavId).collect();
        let ctx = TaskContext::new(&problem, instance.task(), &bidders)
            .map_err(StudyError::run(index))?;
        let mut methods = Vec::new();
        let mut time_us = Vec::new();
        for m in METHODS {
            if m == Method::Exhaustive && n > EXHAUSTIVE_MAX_BIDDERS {
                continue;
            }
            let t0 = Instant::now();
            let formed = m.former().form_one(&ctx).map_err(StudyError::run(index))?;
            time_us.push(t0.elapsed().as_secs_f64() * 1e6);
            let (ef, covers) = coverage(&ctx, &formed.members);
            methods.push(MethodPoint {
                method: m.name().into(),
                value: formed.value.total,
                size: formed.members.len(),
                efficiency_factor: ef,
                covers,
            });
        }
        Ok((
            OptimalityRecord::Instance(InstanceRecord {
                bidders: n,
                methods,
            }),
            Some(OptimalityTiming { time_us }),
        ))
    }
}

/// E.F. and coverage of candidate set `members` of `ctx` (MODEL.md §9; all types consumable).
fn coverage(ctx: &TaskContext<'_>, members: &[usize]) -> (f64, bool) {
    let nj = ctx.required.len();
    if nj == 0 {
        return (0.0, true);
    }
    let mut covers = true;
    let mut sum = 0.0;
    for j in 0..nj {
        let have: f64 = members.iter().map(|&i| ctx.amounts(i)[j]).sum();
        let ratio = if ctx.consumable[j] {
            have / ctx.tau[j]
        } else if have > 0.0 {
            1.0
        } else {
            0.0
        };
        covers &= ratio >= 1.0 - 1e-12;
        sum += ratio;
    }
    (sum / nj as f64, covers)
}

impl Study for OptimalityStudy {
    type Record = OptimalityRecord;
    type Timing = OptimalityTiming;

    fn seed(&self) -> u64 {
        self.config.seed
    }

    fn runs(&self) -> usize {
        self.instance_runs()
            .saturating_add(self.config.paper_seeds.len())
    }

    fn run(
        &self,
        index: usize,
        seed: u64,
    ) -> Result<(OptimalityRecord, Option<OptimalityTiming>), StudyError> {
        match index.checked_sub(self.instance_runs()) {
            None => self.instance(index, seed),
            Some(k) => paper::run(index, self.config.paper_seeds[k], self.config.paper_rounds),
        }
    }

    fn finish(&self, records: &[OptimalityRecord], dir: &Path) -> Result<Vec<PathBuf>, StudyError> {
        output::write(records, self.config.paper_rounds, dir)
    }

    fn finish_timings(
        &self,
        records: &[OptimalityRecord],
        timings: &[Option<OptimalityTiming>],
        dir: &Path,
    ) -> Result<Vec<PathBuf>, StudyError> {
        output::timings(records, timings, dir)
    }
}
