//! What one run of the selfish study measures, in rounds mode (from [`crate::rounds::run`]'s
//! coalitions, executions and trust rows) and in mission mode (stepping the mission and
//! re-deriving each execution's commitments with [`crate::game::execute`], which is pure, from
//! the members as they were when their coalition was agreed).

use crate::game::{execute_spending, Attempt, GameSettings, Method, Outcome};
use crate::mission::{EventLog, Mission, RunOptions};
use crate::model::{ResourceType, Task, TaskId, Trust, Uav, UavId};
use crate::scenario::Scenario;
use glam::DVec3;
use std::collections::{BTreeMap, BTreeSet};

/// One run's counts and sums (see [`super::SelfishRecord`] for each field).
#[derive(Clone, Debug, Default, PartialEq)]
pub(super) struct Measured {
    pub(super) tasks: u32,
    pub(super) completed: u32,
    pub(super) formed: u32,
    pub(super) formed_selfish: u32,
    pub(super) formed_late: u32,
    pub(super) formed_late_selfish: u32,
    pub(super) withheld: f64,
    pub(super) wasted_cooperative: f64,
    pub(super) identified_after: Option<u32>,
    pub(super) units: u32,
    pub(super) targets: u32,
    pub(super) targets_done: u32,
    pub(super) sim_time_s: f64,
}

impl Measured {
    /// A coalition with `members` was formed; `late`: after the warm-up.
    fn formed(&mut self, members: &[UavId], selfish: &BTreeSet<UavId>, late: bool) {
        let has = members.iter().any(|m| selfish.contains(m));
        self.formed += 1;
        self.formed_selfish += u32::from(has);
        if late {
            self.formed_late += 1;
            self.formed_late_selfish += u32::from(has);
        }
    }

    /// An execution: what selfish members withheld of what they committed (consumable types;
    /// capabilities are never spent) and, when it fell short, what cooperative members spent.
    fn executed(&mut self, o: &Outcome, selfish: &BTreeSet<UavId>, resources: &[ResourceType]) {
        self.completed += u32::from(o.completed());
        for (m, uav) in o.members.iter().enumerate() {
            if selfish.contains(uav) {
                self.withheld += resources
                    .iter()
                    .enumerate()
                    .filter(|(_, r)| r.consumable)
                    .map(|(j, _)| o.committed[m][j] - o.contributed[m][j])
                    .sum::<f64>();
            } else if !o.completed() {
                self.wasted_cooperative += o.spent[m].iter().sum::<f64>();
            }
        }
    }
}

/// The selfish UAVs of `s`.
fn selfish_of(s: &Scenario) -> BTreeSet<UavId> {
    s.fleet()
        .iter()
        .filter(|u| u.behaviour.is_selfish())
        .map(|u| u.id)
        .collect()
}

/// Whether every selfish UAV's trust is below `trust_min` (with none selfish: yes).
fn all_below<'a>(
    trust: impl IntoIterator<Item = (&'a UavId, &'a Trust)>,
    selfish: &BTreeSet<UavId>,
    game: &GameSettings,
) -> bool {
    trust
        .into_iter()
        .filter(|(u, _)| selfish.contains(*u))
        .all(|(_, t)| !game.trusted(*t))
}

/// The first unit `k` from which `below[k..]` holds to the end of the run (`below[k]`: after
/// `k` units); `None` when it does not hold at the end (censored).
pub(super) fn settled(below: &[bool]) -> Option<u32> {
    if !below.last().copied().unwrap_or(false) {
        return None;
    }
    let k = below.iter().rposition(|b| !b).map_or(0, |i| i + 1);
    Some(k as u32)
}

/// Why a selfish-study run could not be measured.
#[derive(Debug, thiserror::Error)]
pub enum MeasureError {
    /// The operation rounds failed.
    #[error(transparent)]
    Game(#[from] crate::game::GameError),
    /// The mission failed.
    #[error(transparent)]
    Mission(#[from] crate::mission::MissionError),
    /// The mission executed a task whose coalition was never seen agreed.
    #[error("task {task} executed without an agreed coalition seen")]
    NotAgreed {
        /// The task.
        task: TaskId,
    },
    /// The mission executed a task with other members than agreed.
    #[error("task {task}: executed by {executed:?}, agreed as {agreed:?}")]
    OtherMembers {
        /// The task.
        task: TaskId,
        /// Who executed it.
        executed: Vec<UavId>,
        /// Who agreed to.
        agreed: Vec<UavId>,
    },
    /// Re-deriving an execution gave another result than the mission's.
    #[error("task {task}: the re-derived execution disagrees with the mission's")]
    Disagrees {
        /// The task.
        task: TaskId,
    },
}

/// `rounds` operation rounds of `s` with merge-and-split.
pub(super) fn rounds(s: &Scenario, rounds: u32, warmup: u32) -> Result<Measured, MeasureError> {
    let r = crate::rounds::run(s, rounds, &[Method::MergeSplit])?;
    let selfish = selfish_of(s);
    let mut m = Measured::default();
    for c in &r.coalitions {
        m.tasks += 1;
        if c.coalition.formed {
            m.formed(&c.coalition.members, &selfish, c.round > warmup);
        }
        if let Some(o) = &c.outcome {
            m.executed(o, &selfish, s.resources());
        }
    }
    let mut by_round: BTreeMap<u32, BTreeMap<UavId, Trust>> = BTreeMap::new();
    for row in &r.credits {
        by_round
            .entry(row.round)
            .or_default()
            .insert(row.uav, row.trust);
    }
    let below: Vec<bool> = (0..=rounds)
        .map(|k| {
            by_round
                .get(&k)
                .is_some_and(|t| all_below(t, &selfish, s.game()))
        })
        .collect();
    m.identified_after = settled(&below);
    m.units = rounds;
    m.targets = m.tasks;
    m.targets_done = m.completed;
    Ok(m)
}

/// A coalition as agreed: its members and their state then, and the task's requirement.
struct Agreed {
    members: Vec<UavId>,
    uavs: Vec<Uav>,
    requirement: Vec<f64>,
    /// The target's attempt (what the withheld capabilities' draws are keyed by).
    attempt: u64,
}

/// The mission of `s` (merge-and-split, the scenario's mission settings), stepped to its end
/// as [`Mission::run`] does; each execution is a unit.
pub(super) fn mission(s: &Scenario, warmup: u32) -> Result<Measured, MeasureError> {
    let selfish = selfish_of(s);
    let mut mission = Mission::new(s, RunOptions::default(), EventLog::discard());
    let (dt, end) = (s.physics().dt_s, s.mission().duration_s);
    let mut m = Measured::default();
    let mut agreed: BTreeMap<TaskId, Agreed> = BTreeMap::new();
    let mut below = vec![all_below(&mission.trust(), &selfish, s.game())];
    let mut seen = 0usize;
    while mission.ended().is_none() && mission.time_s() + 0.5 * dt < end {
        mission.step()?;
        for rec in &mission.records()[seen..] {
            let a = agreed
                .remove(&rec.task)
                .ok_or(MeasureError::NotAgreed { task: rec.task })?;
            if a.members != rec.members {
                return Err(MeasureError::OtherMembers {
                    task: rec.task,
                    executed: rec.members.clone(),
                    agreed: a.members,
                });
            }
            let task = Task {
                id: rec.task,
                leader: rec.leader,
                position: DVec3::ZERO,
                requirement: a.requirement,
            };
            let members: Vec<&Uav> = a.uavs.iter().collect();
            let o = execute_spending(
                &task,
                &members,
                s.resources(),
                Attempt {
                    seed: s.seed(),
                    attempt: a.attempt,
                },
                s.game().shortfall_spends,
            );
            if o.completed() != rec.completed {
                return Err(MeasureError::Disagrees { task: rec.task });
            }
            m.tasks += 1;
            m.formed(&rec.members, &selfish, m.tasks > warmup);
            m.executed(&o, &selfish, s.resources());
        }
        if mission.records().len() > seen {
            seen = mission.records().len();
            let b = all_below(&mission.trust(), &selfish, s.game());
            below.resize(seen + 1, b);
        }
        for (&task, a) in mission.active_tasks() {
            if a.coalition.is_none() || agreed.get(&task).is_some_and(|g| g.members == a.members) {
                continue;
            }
            let uavs = a
                .members
                .iter()
                .filter_map(|id| mission.uavs().iter().find(|u| u.uav.id == *id))
                .map(|u| u.uav.clone())
                .collect();
            agreed.insert(
                task,
                Agreed {
                    members: a.members.clone(),
                    uavs,
                    requirement: mission.targets()[a.target].requirement.clone(),
                    attempt: u64::from(mission.targets()[a.target].attempts()),
                },
            );
        }
    }
    m.identified_after = settled(&below);
    m.units = m.tasks;
    m.targets = mission.targets().len() as u32;
    m.targets_done = mission.totals().completed;
    m.sim_time_s = mission.time_s();
    Ok(m)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settled_is_the_first_unit_from_which_it_holds() {
        assert_eq!(settled(&[true]), Some(0));
        assert_eq!(settled(&[false, false, true, true]), Some(2));
        assert_eq!(settled(&[false, true, false, true]), Some(3));
        assert_eq!(settled(&[false, true, true, false]), None);
        assert_eq!(settled(&[]), None);
    }
}
