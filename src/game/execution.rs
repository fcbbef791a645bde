//! Execution of a task by its coalition (MODEL.md §6): commitments, selfish withholding of
//! consumables and capabilities, proportional consumption and shortfall.

use super::ShortfallSpends;
use crate::model::{ResourceType, Task, TaskId, Uav, UavId};
use crate::rng::{stream, uniform, Purpose};
use serde::Serialize;

/// Which execution this is, for the draws of withheld capabilities (MODEL.md §6): the stream is
/// keyed by (seed, task, UAV, attempt).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Attempt {
    /// The scenario seed.
    pub seed: u64,
    /// The task's attempt: its formation attempt in a mission, the round in rounds mode.
    pub attempt: u64,
}

/// What happened when a coalition executed its task.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Outcome {
    /// The task.
    pub task: TaskId,
    /// `τ_k`, the task's value.
    pub task_value: f64,
    /// `Γ_k`: `τ_k^j` per resource type (0 for types not required).
    pub requirement: Vec<f64>,
    /// The members, ascending.
    pub members: Vec<UavId>,
    /// Per member (same order) and resource type: what it committed (its amount of each required
    /// type; 0 for types not required).
    pub committed: Vec<Vec<f64>>,
    /// Per member and resource type: what it actually contributed (`1 − q_i` of a consumable
    /// for a selfish member; a capability all or nothing).
    pub contributed: Vec<Vec<f64>>,
    /// Per member and resource type: what was spent (non-consumables: never).
    pub spent: Vec<Vec<f64>>,
    /// The required types whose contributions fell short of `τ_k^j`.
    pub shortfall: Vec<usize>,
}

impl Outcome {
    /// Whether every requirement was met.
    pub fn completed(&self) -> bool {
        self.shortfall.is_empty()
    }
}

/// Executes `task` with `members`: each member commits its amount of every required type; a
/// selfish one (past its cooperative executions) contributes `1 − q` of each consumable and
/// withholds each capability with probability `q`. Each consumable required type spends exactly
/// `τ_k^j` drawn from contributors in proportion to what they contributed, or all contributions
/// when they fall short. Members are sorted by id.
pub fn execute(
    task: &Task,
    members: &[&Uav],
    resources: &[ResourceType],
    attempt: Attempt,
) -> Outcome {
    execute_spending(task, members, resources, attempt, ShortfallSpends::All)
}

/// [`execute`], with `spends` saying what a task that falls short spends (MODEL.md §6).
pub fn execute_spending(
    task: &Task,
    members: &[&Uav],
    resources: &[ResourceType],
    attempt: Attempt,
    spends: ShortfallSpends,
) -> Outcome {
    let mut members: Vec<&Uav> = members.to_vec();
    members.sort_by_key(|u| u.id);
    let nr = resources.len();
    let required: Vec<usize> = task.required_types().collect();
    let mut committed = vec![vec![0.0; nr]; members.len()];
    let mut contributed = vec![vec![0.0; nr]; members.len()];
    let mut spent = vec![vec![0.0; nr]; members.len()];
    for (m, u) in members.iter().enumerate() {
        let q = u.behaviour.withholding_at(u.trust.executions);
        // One draw per required capability it holds, in type order, whatever q: the draws of
        // one UAV never depend on another's.
        let mut rng = stream(
            attempt.seed,
            Purpose::Withholding,
            &[u64::from(task.id), u64::from(u.id), attempt.attempt],
        );
        for &j in &required {
            let r = u.resources[j];
            committed[m][j] = r;
            contributed[m][j] = if resources[j].consumable {
                r * (1.0 - q)
            } else if r > 0.0 && uniform(&mut rng, 0.0, 1.0) < q {
                0.0
            } else {
                r
            };
        }
    }
    let mut shortfall = Vec::new();
    for &j in &required {
        let total: f64 = contributed.iter().map(|c| c[j]).sum();
        let tau = task.requirement[j];
        if resources[j].consumable {
            if total >= tau {
                for m in 0..members.len() {
                    spent[m][j] = tau * contributed[m][j] / total;
                }
            } else {
                for m in 0..members.len() {
                    spent[m][j] = contributed[m][j];
                }
                shortfall.push(j);
            }
        } else if total <= 0.0 {
            shortfall.push(j);
        }
    }
    if spends == ShortfallSpends::Nothing && !shortfall.is_empty() {
        spent.iter_mut().flatten().for_each(|x| *x = 0.0);
    }
    Outcome {
        task: task.id,
        task_value: task.value(resources),
        requirement: task.requirement.clone(),
        members: members.iter().map(|u| u.id).collect(),
        committed,
        contributed,
        spent,
        shortfall,
    }
}

#[cfg(test)]
mod tests {
    use super::super::fixtures::*;
    use super::*;
    use crate::model::Behaviour;

    const A: Attempt = Attempt {
        seed: 1,
        attempt: 0,
    };

    /// τ = [2, 1]; U1 contributes [1, 0], U2 [1.5, 1]: r1 total 2.5 ≥ 2, so U1 spends
    /// 2·1/2.5 = 0.8 and U2 2·1.5/2.5 = 1.2; r2: U2 spends 1. No shortfall.
    #[test]
    fn proportional_consumption_by_hand() {
        let (r, u, t) = (resources(), uavs(), task());
        let o = execute(&t, &[&u[1], &u[0]], &r, A);
        assert_eq!(o.members, vec![1, 2]);
        assert!((o.spent[0][0] - 0.8).abs() < 1e-12);
        assert!((o.spent[1][0] - 1.2).abs() < 1e-12);
        assert!((o.spent[1][1] - 1.0).abs() < 1e-12);
        assert!(o.completed());
    }

    /// A selfish U2 with q = 0.5 contributes [0.75, 0.5]: r1 total 1.75 < 2 and r2 0.5 < 1,
    /// both short; everything contributed is spent.
    #[test]
    fn withholding_causes_shortfall() {
        let (r, mut u, t) = (resources(), uavs(), task());
        u[1].behaviour = Behaviour::selfish(0.5);
        let o = execute(&t, &[&u[0], &u[1]], &r, A);
        assert_eq!(o.shortfall, vec![0, 1]);
        assert!((o.spent[1][0] - 0.75).abs() < 1e-12);
        assert!((o.committed[1][0] - 1.5).abs() < 1e-12);
    }
}
