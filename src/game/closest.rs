//! `closest`: the paper's Fig. 3 comparison. The bidders nearest the target join first, whatever
//! they carry, until the task is covered. Pure; depends only on the game's task context.

use super::allocator::{accumulate, formed, with_fixed, Allocator};
use super::{Formed, GameError, TaskContext};

/// [`closest`] as an [`Allocator`].
pub struct Closest;

impl Allocator for Closest {
    fn allocate(&self, ctx: &TaskContext<'_>, fixed: &[usize]) -> Result<Formed, GameError> {
        closest(ctx, fixed)
    }
}

/// `closest`: add the bidders nearest the target first (ties by id), without looking at what they
/// carry, until the coalition covers the task or the bidders run out.
pub fn closest(ctx: &TaskContext<'_>, fixed: &[usize]) -> Result<Formed, GameError> {
    let (mut members, is_member) = with_fixed(ctx, fixed);
    let mut acc = accumulate(ctx, &members);
    let mut order: Vec<usize> = (1..ctx.len()).filter(|&i| !is_member[i]).collect();
    order.sort_by(|&p, &q| {
        let (a, b) = (&ctx.candidates[p], &ctx.candidates[q]);
        a.distance_m.total_cmp(&b.distance_m).then(a.id.cmp(&b.id))
    });
    for i in order {
        if acc.covers(ctx) {
            break;
        }
        acc.add(ctx, i);
        members.push(i);
    }
    formed(ctx, members)
}
