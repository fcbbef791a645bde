//! The selfish study's CSV rows (`raw.csv`, `summary.csv`), written through the `csv` crate from
//! these structs: the header is the field names. A count that may not have happened within the
//! run is an [`OrNever`]: the number, or `never` (censored). The selfish UAVs' ids are one
//! cell holding a JSON array, `[3,5]`.

use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// A value, or `never` when what it measures did not happen within the run (censored).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum OrNever<T> {
    /// The value.
    Value(T),
    /// Censored: written `never`.
    #[default]
    Never,
}

impl<T: Serialize> Serialize for OrNever<T> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            OrNever::Value(v) => v.serialize(s),
            OrNever::Never => s.serialize_str("never"),
        }
    }
}

impl<'de, T: std::str::FromStr> Deserialize<'de> for OrNever<T>
where
    T::Err: std::fmt::Display,
{
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        if s == "never" {
            return Ok(OrNever::Never);
        }
        s.parse().map(OrNever::Value).map_err(|e| {
            serde::de::Error::custom(format!("`{s}`: {e} (expected a number or `never`)"))
        })
    }
}

impl<T> From<Option<T>> for OrNever<T> {
    fn from(v: Option<T>) -> Self {
        v.map_or(OrNever::Never, OrNever::Value)
    }
}

/// One row of `raw.csv`: one run.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RawRow {
    /// Run index.
    pub run: usize,
    /// `rounds` or `mission`.
    pub mode: String,
    /// The fleet: `paper`, `half`, `nearest`, `50`, `50-half`, or the scenario.
    pub fleet_name: String,
    /// UAVs in the fleet.
    pub fleet: usize,
    /// The selfish fraction asked for.
    pub fraction: f64,
    /// Selfish UAVs.
    pub selfish_count: usize,
    /// `q` of the selfish UAVs.
    pub withholding: f64,
    /// `m`: selfish UAVs cooperate for their first `m` executions (on-off attackers).
    pub defect_after: u32,
    /// `mission.replenish` of the run.
    pub replenish: bool,
    /// `off`, `filter` or `expect`; `without`: the fleet without its selfish UAVs.
    pub trust: String,
    /// Replicate number.
    pub replicate: usize,
    /// The scenario seed.
    pub scenario_seed: u64,
    /// The selfish UAVs' ids as a JSON array, `[3,5]`.
    pub selfish: String,
    /// Tasks (or executions).
    pub tasks: u32,
    /// Of those, completed.
    pub completed: u32,
    /// Completed / tasks (empty without tasks).
    pub completion: Option<f64>,
    /// Coalitions formed.
    pub formed: u32,
    /// Of those, with a selfish member.
    pub formed_selfish: u32,
    /// formed_selfish / formed (empty without coalitions).
    pub selfish_share: Option<f64>,
    /// Coalitions formed after the warm-up.
    pub formed_late: u32,
    /// Of those, with a selfish member.
    pub formed_late_selfish: u32,
    /// formed_late_selfish / formed_late.
    pub selfish_share_late: Option<f64>,
    /// Resources withheld by selfish members.
    pub withheld: f64,
    /// Resources cooperative members spent on tasks that fell short.
    pub wasted_cooperative: f64,
    /// Units until every selfish UAV is excluded, or `never`.
    pub excluded_after: OrNever<u32>,
    /// `excluded_after` is censored.
    pub excluded_censored: bool,
    /// Units until every selfish UAV is identified, or `never`.
    pub identified_after: OrNever<u32>,
    /// `identified_after` is censored.
    pub identified_censored: bool,
    /// Targets.
    pub targets: u32,
    /// Targets done.
    pub targets_done: u32,
    /// Simulated seconds.
    pub sim_time_s: f64,
}

/// One row of `summary.csv`: one point of the grid, over its replicates.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SummaryRow {
    /// `rounds` or `mission`.
    pub mode: String,
    /// The fleet: `paper`, `half`, `nearest`, `50`, `50-half`, or the scenario.
    pub fleet_name: String,
    /// UAVs in the fleet.
    pub fleet: usize,
    /// The selfish fraction asked for.
    pub fraction: f64,
    /// Selfish UAVs.
    pub selfish_count: usize,
    /// `q`.
    pub withholding: f64,
    /// `m`: selfish UAVs cooperate for their first `m` executions (on-off attackers).
    pub defect_after: u32,
    /// `mission.replenish` of the point.
    pub replenish: bool,
    /// `off`, `filter` or `expect`; `without`: the fleet without its selfish UAVs.
    pub trust: String,
    /// Runs (replicates).
    pub runs: usize,
    /// Mean completion: completed / tasks (empty: no run has it).
    pub completion_mean: Option<f64>,
    /// Its 95 % CI half-width (Student's t).
    pub completion_ci95: Option<f64>,
    /// Every run's value is the same (the CI is 0 for that reason).
    pub completion_all_equal: bool,
    /// Mean share of formed coalitions with a selfish member (empty: no run has it).
    pub selfish_share_mean: Option<f64>,
    /// Its 95 % CI half-width (Student's t).
    pub selfish_share_ci95: Option<f64>,
    /// Every run's value is the same (the CI is 0 for that reason).
    pub selfish_share_all_equal: bool,
    /// Mean the same after the warm-up (empty: no run has it).
    pub selfish_share_late_mean: Option<f64>,
    /// Its 95 % CI half-width (Student's t).
    pub selfish_share_late_ci95: Option<f64>,
    /// Every run's value is the same (the CI is 0 for that reason).
    pub selfish_share_late_all_equal: bool,
    /// Mean resources withheld by selfish members (empty: no run has it).
    pub withheld_mean: Option<f64>,
    /// Its 95 % CI half-width (Student's t).
    pub withheld_ci95: Option<f64>,
    /// Every run's value is the same (the CI is 0 for that reason).
    pub withheld_all_equal: bool,
    /// Mean resources cooperative members wasted (empty: no run has it).
    pub wasted_cooperative_mean: Option<f64>,
    /// Its 95 % CI half-width (Student's t).
    pub wasted_cooperative_ci95: Option<f64>,
    /// Every run's value is the same (the CI is 0 for that reason).
    pub wasted_cooperative_all_equal: bool,
    /// Mean units until every selfish UAV is excluded over the uncensored runs (`never`: every run censored).
    pub excluded_after_mean: OrNever<f64>,
    /// Its 95 % CI half-width (empty when every run is censored).
    pub excluded_after_ci95: Option<f64>,
    /// Runs where that happened.
    pub excluded_runs: usize,
    /// Runs where it did not (censored).
    pub excluded_censored: usize,
    /// Mean units until every selfish UAV is identified over the uncensored runs (`never`: every run censored).
    pub identified_after_mean: OrNever<f64>,
    /// Its 95 % CI half-width (empty when every run is censored).
    pub identified_after_ci95: Option<f64>,
    /// Runs where that did not happen (censored).
    pub identified_censored: usize,
    /// Mean targets done (empty: no run has it).
    pub targets_done_mean: Option<f64>,
    /// Its 95 % CI half-width (Student's t).
    pub targets_done_ci95: Option<f64>,
    /// Every run's value is the same (the CI is 0 for that reason).
    pub targets_done_all_equal: bool,
    /// Mean simulated seconds (empty: no run has it).
    pub sim_time_s_mean: Option<f64>,
    /// Its 95 % CI half-width (Student's t).
    pub sim_time_s_ci95: Option<f64>,
    /// Every run's value is the same (the CI is 0 for that reason).
    pub sim_time_s_all_equal: bool,
}
