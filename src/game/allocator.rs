//! The allocation methods behind one trait: how a leader picks its coalition from its bidders
//! (MODEL.md §4). Each method is one file implementing [`Allocator`]; [`Method`] names the closed
//! set and [`Method::allocator`](super::Method::allocator) maps a name to its implementation.
//!
//! Pure like the rest of the game: functions of a [`TaskContext`], no clock, no I/O.

use super::{Accumulator, GameError, TaskContext, Value};

/// A way for a leader to pick its coalition from the candidates of its task.
pub trait Allocator: Sync {
    /// The coalition for `ctx`'s task as candidate indices, always holding the leader (index 0)
    /// and `fixed` (followers that already said Yes).
    fn allocate(&self, ctx: &TaskContext<'_>, fixed: &[usize]) -> Result<Formed, GameError>;
}

/// The coalition a leader proposes, as candidate indices of its [`TaskContext`].
#[derive(Clone, Debug, PartialEq)]
pub struct Formed {
    /// Candidate indices, ascending; index 0 (the leader) is always present.
    pub members: Vec<usize>,
    /// `v(S_k)`.
    pub value: Value,
    /// Accepted merges.
    pub merges: u32,
    /// Accepted splits.
    pub splits: u32,
    /// Values computed to find the moves (1 for the allocators that form one set).
    pub evaluations: u64,
}

pub(super) fn formed(ctx: &TaskContext<'_>, mut members: Vec<usize>) -> Result<Formed, GameError> {
    members.sort_unstable();
    let value = ctx.value(&members)?;
    Ok(Formed {
        members,
        value,
        merges: 0,
        splits: 0,
        evaluations: 1,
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

/// The value accumulator of `members` (the running sums `v(S)` is computed from).
pub(super) fn accumulate(ctx: &TaskContext<'_>, members: &[usize]) -> Accumulator {
    Accumulator::of(ctx, members)
}
