//! `matching`: layered max-weight matching with stability eviction, after Sci. China 2024 (Xue et
//! al.): after the matching, every coalition evicts each member whose marginal value
//! `v(S) − v(S ∖ i)` is not positive (ascending id, re-evaluated after each eviction); an evicted
//! follower may not rejoin that task, and the matching runs again over the free followers, until
//! no member is evicted. Each eviction bars one (task, UAV) pair for good, so it ends.
//! docs/formation.md.

use super::partition::Partition;
use super::{GameError, JointAllocator, TaskContext};
use crate::model::UavId;
use std::collections::BTreeSet;

/// The `matching` method.
pub struct Matching;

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
                    let marginal = -p.gain_without(k, i)?;
                    if marginal <= p.tolerance(&[k]) {
                        let id = ctx.candidates[i].id;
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
