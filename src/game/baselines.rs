//! The baselines covey measures merge-and-split against (MODEL.md §4): `closest` (the paper's
//! Fig. 3 comparison), `closest-prune` (the request–response lineage of Sujit et al. and
//! Manathara et al.) and `exhaustive` (the optimum over every subset of bidders).

use super::merge_split::accumulate;
use super::{Formed, GameError, TaskContext, Value};

/// The most bidders `exhaustive` enumerates (`2^20` subsets).
pub const EXHAUSTIVE_MAX_BIDDERS: usize = 20;

fn formed(ctx: &TaskContext<'_>, mut members: Vec<usize>) -> Result<Formed, GameError> {
    members.sort_unstable();
    let value = ctx.value(&members)?;
    Ok(Formed {
        members,
        value,
        merges: 0,
        splits: 0,
    })
}

fn with_fixed(ctx: &TaskContext<'_>, fixed: &[usize]) -> (Vec<usize>, Vec<bool>) {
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
