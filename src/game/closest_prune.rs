//! `closest-prune`: the request–response lineage of Sujit et al. and Manathara et al. `closest`,
//! then drop members whose removal keeps coverage. Pure; depends only on the game's task context.

use super::allocator::{formed, with_fixed, Allocator};
use super::{closest, Formed, GameError, TaskContext};

/// [`closest_prune`] as an [`Allocator`].
pub struct ClosestPrune;

impl Allocator for ClosestPrune {
    fn allocate(&self, ctx: &TaskContext<'_>, fixed: &[usize]) -> Result<Formed, GameError> {
        closest_prune(ctx, fixed)
    }
}

/// `closest-prune`: `closest`, then repeatedly drop the member whose removal keeps coverage,
/// the largest contributor (`Σ_j r^j / τ^j`) first, ties by id.
pub fn closest_prune(ctx: &TaskContext<'_>, fixed: &[usize]) -> Result<Formed, GameError> {
    let start = closest(ctx, fixed)?;
    let (_, is_fixed) = with_fixed(ctx, fixed);
    let mut members = start.members;
    if !ctx.covers(&members) {
        return formed(ctx, members);
    }
    let size = |i: usize| -> f64 {
        ctx.amounts(i)
            .iter()
            .zip(&ctx.tau)
            .map(|(r, t)| r / t)
            .sum()
    };
    loop {
        let mut order: Vec<usize> = members.iter().copied().filter(|&i| !is_fixed[i]).collect();
        order.sort_by(|&p, &q| {
            size(q)
                .total_cmp(&size(p))
                .then(ctx.candidates[p].id.cmp(&ctx.candidates[q].id))
        });
        let Some(drop) = order.into_iter().find(|&d| {
            let rest: Vec<usize> = members.iter().copied().filter(|&i| i != d).collect();
            ctx.covers(&rest)
        }) else {
            break;
        };
        members.retain(|&i| i != drop);
    }
    formed(ctx, members)
}
