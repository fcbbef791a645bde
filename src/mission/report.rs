//! What a mission leaves behind: per-task records, the timeseries, and the summary with
//! collisions per task by coalition size.

use super::outcome::{NotYet, Outcome, TargetOutcome};
use super::{EndReason, ImpactTally, Mission, TargetProgress, UavActivity};
use crate::io::IdList;
use crate::model::{Role, TaskId, UavId};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// One executed task.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TaskRecord {
    /// The task.
    pub task: TaskId,
    /// Which attempt at its target this was, from 1 (a target that fell short is tried again).
    pub attempt: u32,
    /// Its leader at execution.
    pub leader: UavId,
    /// Members at execution, ascending.
    pub members: Vec<UavId>,
    /// The largest size its coalition had (what its collisions are counted against).
    pub size: usize,
    /// When its target was detected, s.
    pub detected_s: f64,
    /// When its coalition was agreed, s.
    pub formed_s: f64,
    /// When it was executed, s.
    pub executed_s: f64,
    /// Every requirement met.
    pub completed: bool,
    /// E.F. of the agreed coalition.
    pub efficiency_factor: f64,
    /// Collisions involving its members between formation and execution.
    pub collisions: u32,
    /// Near misses involving its members between formation and execution.
    pub near_misses: u32,
    /// Of `collisions`, those with the ground, the base or a building (the rest are UAV–UAV);
    /// written only when some were.
    #[serde(skip_serializing_if = "is_zero_u32")]
    pub obstacle_collisions: u32,
    /// Relative speeds at impact of those collisions; written as their mean,
    /// `mean_impact_speed_mps`, m/s (`null`: no collision with a known impact speed).
    #[serde(rename = "mean_impact_speed_mps", serialize_with = "tally_mean")]
    pub impacts: ImpactTally,
}

fn is_zero_u32(n: &u32) -> bool {
    *n == 0
}

/// One row of `timeseries.csv`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeseriesRow {
    /// Sim time, s.
    pub t_s: f64,
    /// UAVs searching.
    pub searching: u32,
    /// UAVs leading a task that is negotiating (`trajectories.csv`'s state `leading`).
    pub leading: u32,
    /// UAVs leading a task whose best coalition was infeasible (state `waiting`).
    pub waiting: u32,
    /// UAVs flying to a task.
    pub flying: u32,
    /// UAVs at their service point.
    pub serving: u32,
    /// UAVs flying to the base to refill.
    pub returning: u32,
    /// UAVs out of the mission.
    pub disabled: u32,
    /// Targets in the field not yet done.
    pub open_tasks: u32,
    /// Targets detected so far.
    pub detected: u32,
    /// Tasks completed so far.
    pub completed: u32,
    /// Executions that fell short so far.
    pub failed: u32,
    /// Collisions so far.
    pub collisions: u64,
    /// Near misses so far.
    pub near_misses: u64,
}

/// Collisions per task for one coalition size.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CoalitionSizeRow {
    /// Coalition size (members, leader included).
    pub size: usize,
    /// Tasks executed with it.
    pub tasks: u32,
    /// Collisions over those tasks.
    pub collisions: u32,
    /// Near misses over those tasks.
    pub near_misses: u32,
    /// Collisions per task.
    pub collisions_per_task: f64,
    /// Near misses per task.
    pub near_misses_per_task: f64,
    /// Mean relative speed at impact of those collisions, m/s (`null`: none had one).
    pub mean_impact_speed_mps: Option<f64>,
}

/// One UAV's credit at the end of a mission.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct UavCredit {
    /// The UAV.
    pub uav: UavId,
    /// Its cooperation credit (MODEL.md §7a).
    pub credit: f64,
}

/// One UAV's trust at the end of a mission.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct UavTrust {
    /// The UAV.
    pub uav: UavId,
    /// `(s + 1) / (s + f + 2)`.
    pub trust: f64,
    /// `s_i`: delivered evidence.
    pub s: f64,
    /// `f_i`: withheld evidence.
    pub f: f64,
}

/// Targets lost to the clock: they appear at or after `mission.duration_s`, where the run
/// ended (`summary.json`'s `never_appeared`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct NeverAppeared {
    /// How many.
    pub targets: usize,
    /// `mission.duration_s`.
    pub duration_s: f64,
}

impl NeverAppeared {
    /// The targets of `m` not appeared at its end that appear at or after `mission.duration_s`;
    /// `None` when there are none.
    fn of(m: &Mission) -> Option<NeverAppeared> {
        let targets = m
            .targets
            .iter()
            .filter(|t| {
                t.progress == TargetProgress::Pending
                    && matches!(m.not_yet(t.appear_s), NotYet::AfterDuration { .. })
            })
            .count();
        (targets > 0).then(|| NeverAppeared {
            targets,
            duration_s: m.scenario().mission().duration_s,
        })
    }
}

/// Targets not completed that the printed summary lists, one line each.
pub const UNDONE_SHOWN: usize = 10;

/// The end-of-run summary (`summary.json`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    /// Scenario name.
    pub scenario: String,
    /// Scenario seed.
    pub seed: u64,
    /// Formation method.
    pub method: String,
    /// Sim time reached, s.
    pub sim_time_s: f64,
    /// Physics steps taken.
    pub steps: u64,
    /// Why it ended (`"running"` while it has not).
    #[serde(serialize_with = "ended_name")]
    pub ended: Option<EndReason>,
    /// UAVs in the fleet.
    pub uavs: usize,
    /// Targets in the scenario.
    pub target_count: usize,
    /// Every target's outcome, with a reason for each one not completed (MODEL.md §2c).
    pub targets: Vec<TargetOutcome>,
    /// Targets that appeared.
    pub appeared: usize,
    /// Targets that never appeared because they appear at or after `mission.duration_s`, where
    /// the run ended; absent when none did.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub never_appeared: Option<NeverAppeared>,
    /// Targets detected at least once.
    pub detected: usize,
    /// Tasks completed.
    pub completed: u32,
    /// Executions that fell short.
    pub failed: u32,
    /// Mean E.F. of the completed tasks' coalitions.
    pub mean_efficiency_factor: Option<f64>,
    /// Every collision (UAV–UAV and UAV–ground, searching UAVs included).
    pub collisions: u64,
    /// Their mean relative speed at impact, m/s (`null`: none had one).
    pub mean_impact_speed_mps: Option<f64>,
    /// Every near miss.
    pub near_misses: u64,
    /// Where the world has obstacles (MODEL.md §8b): the share of the formed coalitions'
    /// members (leaders included) that lacked line of sight to the target or to the base when
    /// they formed (`null`: none formed); absent in a world without obstacles.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub nlos_share: Option<Option<f64>>,
    /// UAVs out of the mission at the end.
    pub disabled: usize,
    /// Collisions per task by coalition size.
    pub by_coalition_size: Vec<CoalitionSizeRow>,
    /// Final credits, by UAV (`{uav, credit}`, the shape of `final_trust`).
    pub final_credits: Vec<UavCredit>,
    /// `game.trust`: `"off"` or `"filter"`.
    pub trust_mode: String,
    /// Final trust (MODEL.md §7b), by UAV.
    pub final_trust: Vec<UavTrust>,
    /// The selfish UAVs, by id.
    pub selfish: Vec<UavId>,
    /// Targets given up after `mission.max_attempts_per_target` shortfalls.
    pub abandoned: usize,
    /// Over the radio (MODEL.md §8c): frames, bytes, delivery and latency; absent with the
    /// ideal network.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub network: Option<super::NetworkSummary>,
    /// Executed tasks.
    pub tasks: Vec<TaskRecord>,
}

impl Summary {
    pub(super) fn new(m: &Mission) -> Summary {
        let totals = m.totals();
        let done: Vec<&TaskRecord> = m.out.records.iter().filter(|r| r.completed).collect();
        let mut by: BTreeMap<usize, (u32, u32, u32, ImpactTally)> = BTreeMap::new();
        for r in &m.out.records {
            let e = by.entry(r.size).or_default();
            e.0 += 1;
            e.1 += r.collisions;
            e.2 += r.near_misses;
            e.3.absorb(r.impacts);
        }
        Summary {
            scenario: m.scenario().name().to_string(),
            seed: m.scenario().seed(),
            method: m.method_name().to_string(),
            sim_time_s: m.time_s(),
            steps: m.world().steps(),
            ended: m.ended(),
            uavs: m.uavs.len(),
            target_count: m.targets.len(),
            targets: m.target_outcomes(),
            appeared: m.appeared,
            never_appeared: NeverAppeared::of(m),
            detected: m.detected().len(),
            completed: totals.completed,
            failed: totals.failed,
            mean_efficiency_factor: (!done.is_empty())
                .then(|| done.iter().map(|r| r.efficiency_factor).sum::<f64>() / done.len() as f64),
            collisions: totals.collisions,
            mean_impact_speed_mps: totals.impacts.mean(),
            near_misses: totals.near_misses,
            nlos_share: (!m.scenario().obstacles().is_empty()).then(|| {
                (totals.formed_members > 0)
                    .then(|| totals.formed_nlos as f64 / totals.formed_members as f64)
            }),
            disabled: m
                .uavs
                .iter()
                .filter(|u| u.activity == UavActivity::Disabled)
                .count(),
            by_coalition_size: by
                .into_iter()
                .map(|(size, (tasks, c, n, imp))| CoalitionSizeRow {
                    size,
                    tasks,
                    collisions: c,
                    near_misses: n,
                    collisions_per_task: f64::from(c) / f64::from(tasks),
                    near_misses_per_task: f64::from(n) / f64::from(tasks),
                    mean_impact_speed_mps: imp.mean(),
                })
                .collect(),
            final_credits: m
                .credits()
                .into_iter()
                .map(|(uav, credit)| UavCredit { uav, credit })
                .collect(),
            trust_mode: m.scenario().game().trust.name().to_string(),
            final_trust: m
                .trust()
                .into_iter()
                .map(|(uav, t)| UavTrust {
                    uav,
                    trust: m.scenario().game().trust_of(t),
                    s: t.s,
                    f: t.f,
                })
                .collect(),
            selfish: m
                .uavs
                .iter()
                .filter(|u| u.uav.behaviour.is_selfish())
                .map(|u| u.uav.id)
                .collect(),
            abandoned: m
                .targets
                .iter()
                .filter(|x| x.progress == TargetProgress::Abandoned)
                .count(),
            network: m
                .radio
                .as_ref()
                .map(|r| r.summary(m.time_s(), m.out.records.len())),
            tasks: m.out.records.clone(),
        }
    }

    /// The summary as people read it.
    pub fn text(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "mission `{}` (seed {}, {}): {:.1} s simulated in {} steps, ended: {}",
            self.scenario,
            self.seed,
            self.method,
            self.sim_time_s,
            self.steps,
            self.ended.map_or("running", EndReason::name)
        );
        self.targets_text(&mut s);
        match self.mean_efficiency_factor {
            Some(ef) => {
                let _ = writeln!(s, "mean E.F. of completed tasks: {ef:.3}");
            }
            None => {
                let _ = writeln!(s, "mean E.F.: no task completed");
            }
        }
        let speed = |v: Option<f64>| v.map_or_else(|| "-".to_string(), |v| format!("{v:.2}"));
        let impact = match self.mean_impact_speed_mps {
            Some(v) => format!(" (mean impact {v:.2} m/s)"),
            None => String::new(),
        };
        let _ = writeln!(
            s,
            "collisions: {}{impact}, near misses: {}, UAVs disabled: {}",
            self.collisions, self.near_misses, self.disabled
        );
        if let Some(Some(x)) = self.nlos_share {
            let _ = writeln!(
                s,
                "line of sight: {:.0} % of the formed coalitions' members lacked it to the target or the base",
                100.0 * x
            );
        }
        if let Some(n) = &self.network {
            let _ = writeln!(s, "{}", n.line());
        }
        if !self.by_coalition_size.is_empty() {
            let _ = writeln!(
                s,
                "coalition size | tasks | collisions/task | near misses/task | impact m/s"
            );
            for r in &self.by_coalition_size {
                let _ = writeln!(
                    s,
                    "{:>14} | {:>5} | {:>15.3} | {:>16.3} | {:>10}",
                    r.size,
                    r.tasks,
                    r.collisions_per_task,
                    r.near_misses_per_task,
                    speed(r.mean_impact_speed_mps)
                );
            }
        }
        let tag = |u: &UavId| if self.selfish.contains(u) { "*" } else { "" };
        let more = self.final_credits.len().saturating_sub(24);
        let more = if more > 0 {
            format!(" … and {more} more (summary.json)")
        } else {
            String::new()
        };
        let shown: Vec<String> = self
            .final_credits
            .iter()
            .take(24)
            .map(|c| format!("U{}{} {:.2}", c.uav, tag(&c.uav), c.credit))
            .collect();
        let _ = write!(s, "final credits: {}{more}", shown.join(", "));
        if !self.selfish.is_empty() {
            s.push_str("   (* selfish)");
        }
        s.push('\n');
        let shown: Vec<String> = self
            .final_trust
            .iter()
            .take(24)
            .map(|t| format!("U{}{} {:.2}", t.uav, tag(&t.uav), t.trust))
            .collect();
        let _ = writeln!(
            s,
            "final trust:   {}{more}   (game.trust = {})",
            shown.join(", "),
            self.trust_mode
        );
        s
    }

    /// The summary's targets line and each target not completed, with its reason.
    fn targets_text(&self, s: &mut String) {
        let clock = match self.never_appeared {
            Some(n) => format!(
                " ({} {} after mission.duration_s = {} s)",
                n.targets,
                if n.targets == 1 { "appears" } else { "appear" },
                n.duration_s
            ),
            None => String::new(),
        };
        let _ = write!(
            s,
            "targets: {} of {} appeared{clock}, {} detected; tasks completed {}, failed \
             (shortfall) {}",
            self.appeared, self.target_count, self.detected, self.completed, self.failed
        );
        if self.abandoned > 0 {
            let _ = write!(s, ", targets abandoned {}", self.abandoned);
        }
        s.push('\n');
        let undone: Vec<&TargetOutcome> = self
            .targets
            .iter()
            .filter(|t| t.outcome != Outcome::Completed)
            .collect();
        for t in undone.iter().take(UNDONE_SHOWN) {
            let _ = writeln!(
                s,
                "  target {} {}: {}",
                t.id,
                t.outcome.name(),
                t.reason.as_deref().unwrap_or("")
            );
        }
        if undone.len() > UNDONE_SHOWN {
            // Targets still to appear are among the undone: say how many, not only how many more.
            let unseen = self.target_count.saturating_sub(self.appeared);
            let unseen = match unseen {
                0 => String::new(),
                n => format!(
                    "; of the {} not completed, {n} {} not appeared",
                    undone.len(),
                    if n == 1 { "has" } else { "have" }
                ),
            };
            let _ = writeln!(
                s,
                "  … and {} more targets not completed (targets.csv){unseen}",
                undone.len() - UNDONE_SHOWN
            );
        }
    }
}

/// Writes a mission's end as its name, or `"running"`.
fn tally_mean<S: serde::Serializer>(t: &ImpactTally, s: S) -> Result<S::Ok, S::Error> {
    serde::Serialize::serialize(&t.mean(), s)
}

fn ended_name<S: serde::Serializer>(e: &Option<EndReason>, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(e.map_or("running", EndReason::name))
}

/// What a finished mission hands its tables ([`super::Mission::finished`]).
#[derive(Clone, Debug)]
pub struct Finished {
    /// The end-of-run summary, the targets' outcomes in it.
    pub summary: Summary,
    /// `timeseries.csv`'s rows.
    pub timeseries: Vec<TimeseriesRow>,
    /// The executed tasks, in order.
    pub records: Vec<TaskRecord>,
    /// `messages.csv`'s rows: every frame of the negotiation over the radio (`None`: ideal).
    pub messages: Option<Vec<super::MessageRow>>,
}

/// One row of `tasks.csv`: an executed task ([`TaskRecord`] with its members as a JSON array).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskCsvRow {
    /// The task.
    pub task: TaskId,
    /// Which attempt at its target this was, from 1: `(task, attempt)` names a row.
    pub attempt: u32,
    /// Its leader at execution.
    pub leader: UavId,
    /// Members at execution, ascending, as a JSON array (`"[1,4,5]"`).
    pub members: IdList<UavId>,
    /// The largest size its coalition had.
    pub size: usize,
    /// When its target was detected, s.
    pub detected_s: f64,
    /// When its coalition was agreed, s.
    pub formed_s: f64,
    /// When it was executed, s.
    pub executed_s: f64,
    /// Every requirement met.
    pub completed: bool,
    /// E.F. of the agreed coalition.
    pub efficiency_factor: f64,
    /// Collisions involving its members between formation and execution.
    pub collisions: u32,
    /// Near misses involving its members between formation and execution.
    pub near_misses: u32,
    /// Mean relative speed at impact of those collisions, m/s (empty: none had one).
    pub mean_impact_speed_mps: Option<f64>,
    /// How its target ended (`targets.csv`): a shortfall's row says whether the target was
    /// completed later.
    pub target_outcome: Outcome,
}

/// One row of the mission's `members.csv`: one member of one executed task.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskMemberRow {
    /// The task.
    pub task: TaskId,
    /// The attempt (`tasks.csv`'s `attempt`): `(task, attempt)` joins the two tables.
    pub attempt: u32,
    /// When it was executed, s (a target that fell short can be executed again).
    pub executed_s: f64,
    /// The member.
    pub uav: UavId,
    /// Leader or follower.
    pub role: Role,
}

/// `tasks.csv`'s rows for `records`, each with its target's outcome from `outcomes`.
pub fn task_rows(records: &[TaskRecord], outcomes: &[TargetOutcome]) -> Vec<TaskCsvRow> {
    let outcome = |task: TaskId| {
        outcomes
            .binary_search_by_key(&task, |o| o.id)
            .map_or(Outcome::InProgress, |k| outcomes[k].outcome)
    };
    records
        .iter()
        .map(|r| TaskCsvRow {
            target_outcome: outcome(r.task),
            task: r.task,
            attempt: r.attempt,
            leader: r.leader,
            members: IdList(r.members.clone()),
            size: r.size,
            detected_s: r.detected_s,
            formed_s: r.formed_s,
            executed_s: r.executed_s,
            completed: r.completed,
            efficiency_factor: r.efficiency_factor,
            collisions: r.collisions,
            near_misses: r.near_misses,
            mean_impact_speed_mps: r.impacts.mean(),
        })
        .collect()
}

/// `members.csv`'s rows for `records`: the long form of `tasks.csv`'s `members`.
pub fn member_rows(records: &[TaskRecord]) -> Vec<TaskMemberRow> {
    records
        .iter()
        .flat_map(|r| {
            r.members.iter().map(move |&uav| TaskMemberRow {
                task: r.task,
                attempt: r.attempt,
                executed_s: r.executed_s,
                uav,
                role: Role::of(uav, r.leader),
            })
        })
        .collect()
}
