//! `switch`: the layered max-weight matching, then single-follower moves accepted when they raise
//! `v(S_p ∖ i) + v(S_q ∪ i)` above `v(S_p) + v(S_q)` (a move to no coalition counts `v(∅) = 0`
//! change on that side). The IROS 2024 altruistic switching rule (L. Zhang et al.) on covey's
//! coalition value: each accepted move raises `Σ_k v(S_k)` strictly, an exact potential, so the
//! moves stop at a partition no single move improves (Nash-stable). docs/formation.md.

use super::partition::Partition;
use super::{GameError, JointAllocator, TaskContext};
use crate::model::UavId;
use std::collections::BTreeSet;

/// The `switch` method.
pub struct Switch;

impl JointAllocator for Switch {
    fn assign(&self, tasks: &[TaskContext<'_>]) -> Result<Vec<Vec<usize>>, GameError> {
        let mut p = Partition::new(tasks)?;
        p.layered_matching(&BTreeSet::new())?;
        switch_until_stable(&mut p)?;
        Ok(p.into_members())
    }
}

/// A follower's move and its gain in `Σ v`: to (task, candidate index), or `None`, out of every
/// coalition.
type Switch1 = (f64, Option<(usize, usize)>);

/// Where follower `id` should go: the best single move, if any beats the tolerance.
fn best_move(p: &mut Partition<'_, '_>, id: UavId) -> Result<Option<Switch1>, GameError> {
    let here = p.at.get(&id).copied();
    let leave = match here {
        Some((k, i)) => p.gain_without(k, i)?,
        None => 0.0,
    };
    let mut best: Option<Switch1> = None;
    if let Some((k, _)) = here {
        if leave > p.tolerance(&[k]) {
            best = Some((leave, None));
        }
    }
    for (q, i) in p.options[&id].clone() {
        if here.is_some_and(|(k, _)| k == q) {
            continue;
        }
        let gain = leave + p.gain_with(q, i)?;
        let mut ks = vec![q];
        ks.extend(here.map(|h| h.0));
        if gain > p.tolerance(&ks) && best.is_none_or(|b| gain > b.0) {
            best = Some((gain, Some((q, i))));
        }
    }
    Ok(best)
}

/// Sweeps the followers by id, moving each to its best single move, until a sweep moves none.
fn switch_until_stable(p: &mut Partition<'_, '_>) -> Result<(), GameError> {
    let ids: Vec<UavId> = p.options.keys().copied().collect();
    loop {
        if let Some(ctx) = p.tasks.first() {
            ctx.check_stop()?;
        }
        let mut moved = false;
        for &id in &ids {
            if let Some((_, to)) = best_move(p, id)? {
                p.leave(id)?;
                if let Some((q, i)) = to {
                    p.join(id, q, i)?;
                }
                moved = true;
            }
        }
        if !moved {
            return Ok(());
        }
    }
}
