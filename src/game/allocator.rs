//! The allocation methods behind one trait: how a leader picks its coalition from its bidders
//! (MODEL.md §4). Each method is one file implementing [`Allocator`]; [`Method`] names the closed
//! set and [`Method::allocator`] maps a name to its implementation.
//!
//! Pure like the rest of the game: functions of a [`TaskContext`], no clock, no I/O.

use super::{Formed, GameError, Method, TaskContext};

/// A way for a leader to pick its coalition from the candidates of its task.
pub trait Allocator: Sync {
    /// The coalition for `ctx`'s task as candidate indices, always holding the leader (index 0)
    /// and `fixed` (followers that already said Yes).
    fn allocate(&self, ctx: &TaskContext<'_>, fixed: &[usize]) -> Result<Formed, GameError>;
}

impl Method {
    /// The implementation of this method.
    pub fn allocator(self) -> &'static dyn Allocator {
        match self {
            Method::MergeSplit => &super::merge_split::MergeSplit,
            Method::Closest => &super::closest::Closest,
            Method::ClosestPrune => &super::closest_prune::ClosestPrune,
            Method::Exhaustive => &super::exhaustive::Exhaustive,
        }
    }
}

pub(super) fn formed(ctx: &TaskContext<'_>, mut members: Vec<usize>) -> Result<Formed, GameError> {
    members.sort_unstable();
    let value = ctx.value(&members)?;
    Ok(Formed {
        members,
        value,
        merges: 0,
        splits: 0,
    })
}

pub(super) fn with_fixed(ctx: &TaskContext<'_>, fixed: &[usize]) -> (Vec<usize>, Vec<bool>) {
    let mut is_member = vec![false; ctx.len()];
    is_member[0] = true;
    for &f in fixed {
        is_member[f] = true;
    }
    (
        (0..ctx.len()).filter(|&i| is_member[i]).collect(),
        is_member,
    )
}
