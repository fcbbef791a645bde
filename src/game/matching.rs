//! `matching`: layered max-weight matching with stability eviction, after Sci. China 2024 (Xue et
//! al.; `solvers/csci2024.py` of houhuawei23/swarm-uav-task-assignment, `check_stability`): after
//! each matching, every member `i` of a coalition `S_p` is evicted when it would add more
//! elsewhere than it adds where it is, `v(S_q ∪ i) − v(S_q) > v(S_p) − v(S_p ∖ i)` for some
//! other task `q` it bid for (or `0 > v(S_p) − v(S_p ∖ i)`: no coalition, worth 0), ascending id
//! per task, re-evaluated after each eviction; the matching then runs again over the free
//! followers, until no member is evicted. An evicted follower may not rejoin the task it left, so
//! each eviction bars one (task, UAV) pair for good and the loop ends. [`LayeredMatching`] is the
//! start alone (`matching` without eviction, `switch` without switching). docs/formation.md.

use super::partition::Partition;
use super::{GameError, JointAllocator, TaskContext};
use crate::model::UavId;
use std::collections::BTreeSet;

/// The `matching` method.
pub struct Matching;

/// The layered max-weight matching alone, the start both 2024 ports share: `matching` without its
/// eviction and `switch` without its switching phase (an ablation: `form_coalitions_by(problem,
/// Former::Joint(&LayeredMatching))`).
pub struct LayeredMatching;

impl JointAllocator for LayeredMatching {
    fn assign(&self, tasks: &[TaskContext<'_>]) -> Result<Vec<Vec<usize>>, GameError> {
        let mut p = Partition::new(tasks)?;
        p.layered_matching(&BTreeSet::new())?;
        Ok(p.into_members())
    }
}

impl JointAllocator for Matching {
    fn assign(&self, tasks: &[TaskContext<'_>]) -> Result<Vec<Vec<usize>>, GameError> {
        let mut p = Partition::new(tasks)?;
        let mut barred: BTreeSet<(usize, UavId)> = BTreeSet::new();
        loop {
            p.layered_matching(&barred)?;
            let mut evicted = false;
            for (k, ctx) in tasks.iter().enumerate() {
                let mut members = p.members[k][1..].to_vec();
                members.sort_unstable();
                for i in members {
                    let id = ctx.candidates[i].id;
                    if better_elsewhere(&mut p, k, i, id)? {
                        p.leave(id)?;
                        barred.insert((k, id));
                        evicted = true;
                    }
                }
            }
            if !evicted {
                return Ok(p.into_members());
            }
        }
    }
}

/// Whether member `id` (candidate `i` of task `k`) would add more to another task it bid for, or
/// to no coalition (0), than its marginal value `v(S_k) − v(S_k ∖ i)` where it is.
fn better_elsewhere(
    p: &mut Partition<'_, '_>,
    k: usize,
    i: usize,
    id: UavId,
) -> Result<bool, GameError> {
    let here = -p.gain_without(k, i)?;
    if 0.0 - here > p.tolerance(&[k]) {
        return Ok(true);
    }
    for (q, j) in p.options[&id].clone() {
        if q != k && p.gain_with(q, j)? - here > p.tolerance(&[k, q]) {
            return Ok(true);
        }
    }
    Ok(false)
}
