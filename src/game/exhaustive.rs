//! `exhaustive`: the optimum over every subset of bidders, the yardstick merge-and-split is
//! measured against. Pure; depends only on the game's task context.

use super::allocator::{accumulate, formed, with_fixed, Allocator};
use super::{Formed, GameError, TaskContext, Value};

/// The most bidders `exhaustive` enumerates (`2^20` subsets).
pub const EXHAUSTIVE_MAX_BIDDERS: usize = 20;

/// [`exhaustive`] as an [`Allocator`].
pub struct Exhaustive;

impl Allocator for Exhaustive {
    fn allocate(&self, ctx: &TaskContext<'_>, fixed: &[usize]) -> Result<Formed, GameError> {
        exhaustive(ctx, fixed)
    }
}

/// `exhaustive`: the best `v(S)` over every subset of the bidders that contains the leader and
/// `fixed`. Ties go to the smaller coalition, then to the first in id order.
pub fn exhaustive(ctx: &TaskContext<'_>, fixed: &[usize]) -> Result<Formed, GameError> {
    let (base, is_member) = with_fixed(ctx, fixed);
    let free: Vec<usize> = (1..ctx.len()).filter(|&i| !is_member[i]).collect();
    if free.len() > EXHAUSTIVE_MAX_BIDDERS {
        return Err(GameError::TooManyBidders {
            task: ctx.task.id,
            bidders: free.len(),
            max: EXHAUSTIVE_MAX_BIDDERS,
        });
    }
    let mut best: Option<(u64, u32, Value)> = None;
    let mut members = Vec::with_capacity(ctx.len());
    for mask in 0u64..(1u64 << free.len()) {
        members.clear();
        members.extend_from_slice(&base);
        members.extend(
            (0..free.len())
                .filter(|b| mask >> b & 1 == 1)
                .map(|b| free[b]),
        );
        let v = accumulate(ctx, &members).value(ctx)?;
        let size = mask.count_ones();
        let better = match &best {
            None => true,
            Some((_, s, b)) => v.total > b.total || (v.total == b.total && size < *s),
        };
        if better {
            best = Some((mask, size, v));
        }
    }
    let (mask, _, _) = best.expect("the empty subset is always enumerated");
    let mut members = base;
    members.extend(
        (0..free.len())
            .filter(|b| mask >> b & 1 == 1)
            .map(|b| free[b]),
    );
    formed(ctx, members)
}
