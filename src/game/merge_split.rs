//! Merge-and-split for one leader with the leader fixed (MODEL.md §4, paper Algorithm 1).
//!
//! A coalition without the leader is worth 0, so the only merges are a singleton `{u}` joining the
//! leader's coalition `S_k`, and the only splits drop a subset `T` of followers from `S_k`.
//! Best merge first (largest gain; ties by UAV id), best split first (largest gain; ties by fewer
//! members dropped, then by id order), repeated until neither changes `v(S_k)` by more than `ε_v`.

use super::allocator::{Allocator, Formed, Move};
use super::pruning::{Bounds, Merge, Scan};
use super::{Accumulator, GameError, TaskContext, Value};

/// [`merge_split`] as an [`Allocator`].
pub struct MergeSplit;

impl Allocator for MergeSplit {
    fn allocate(&self, ctx: &TaskContext<'_>, fixed: &[usize]) -> Result<Formed, GameError> {
        merge_split(ctx, fixed)
    }
}

/// Upper bound on accepted merges plus splits. Each one raises `v(S_k)` by more than `ε_v`, so
/// the loop ends on its own; the cap only guards against `ε_v = 0` with rounding noise.
const MAX_STEPS: u32 = 100_000;

/// Runs merge-and-split over every candidate of `ctx`, keeping `fixed` (candidate indices, e.g.
/// followers that already said Yes) and the leader in the coalition.
///
/// Each candidate move is evaluated from the coalition's running sums ([`Accumulator`]):
/// `O(|J_k|)` per merge or split tried rather than a pass over `S`, with the same bits as
/// [`TaskContext::value`] of the resulting set; moves that provably cannot win are skipped
/// ([`Scan::Bounded`], the same result as trying them all).
pub fn merge_split(ctx: &TaskContext<'_>, fixed: &[usize]) -> Result<Formed, GameError> {
    merge_split_with(ctx, fixed, Scan::Bounded)
}

/// [`merge_split`] with the search chosen: [`Scan::Every`] tries every move (the reference the
/// bounded search is tested against), [`Scan::Bounded`] skips the ones that cannot win.
pub fn merge_split_with(
    ctx: &TaskContext<'_>,
    fixed: &[usize],
    scan: Scan,
) -> Result<Formed, GameError> {
    merge_split_from(ctx, fixed, &[], scan)
}

/// [`merge_split_with`] started from the coalition of the leader, `fixed` and `start` (candidate
/// indices) instead of the leader and `fixed` alone. Members of `start` that are not fixed may be
/// split off like any other. `merge-split-plus` polishes its repaired seeds with it.
pub(super) fn merge_split_from(
    ctx: &TaskContext<'_>,
    fixed: &[usize],
    start: &[usize],
    scan: Scan,
) -> Result<Formed, GameError> {
    let n = ctx.len();
    let bounds = match scan {
        Scan::Every => None,
        Scan::Bounded => Bounds::new(ctx),
    };
    let mut evaluations = 0u64;
    let eps = ctx.game().value_epsilon;
    let mut is_fixed = vec![false; n];
    is_fixed[0] = true;
    for &f in fixed {
        is_fixed[f] = true;
    }
    let mut in_s = is_fixed.clone();
    for &i in start {
        in_s[i] = true;
    }
    let first: Vec<usize> = (0..n).filter(|&i| in_s[i]).collect();
    let mut acc = Accumulator::of(ctx, &first);
    let mut value = acc.value(ctx)?;
    let (mut merges, mut splits) = (0u32, 0u32);
    let mut moves = Vec::new();

    while merges + splits < MAX_STEPS {
        // Merge: the singleton with the largest gain joins, while any gain exceeds ε_v.
        loop {
            ctx.check_stop()?;
            let floor = value.total + eps;
            let bounded = match &bounds {
                Some(b) => b.best_merge(ctx, &mut acc, &in_s, floor, &mut evaluations)?,
                None => Merge::Uninformative,
            };
            let best = match bounded {
                Merge::Found(best) => best,
                Merge::Uninformative => every_merge(ctx, &mut acc, &in_s, &mut evaluations)?,
            };
            match best {
                Some((u, v)) if v.total > value.total + eps && merges + splits < MAX_STEPS => {
                    in_s[u] = true;
                    acc.add(ctx, u);
                    value = v;
                    merges += 1;
                    moves.push(Move::Merge {
                        uav: ctx.candidates[u].id,
                        value: v.total,
                    });
                }
                _ => break,
            }
        }
        // Split: drop the subset T of non-fixed followers whose removal gains most.
        ctx.check_stop()?;
        let size = in_s.iter().filter(|&&m| m).count();
        let removable: Vec<usize> = (0..n).filter(|&i| in_s[i] && !is_fixed[i]).collect();
        let g = ctx.game();
        let bounded = bounds
            .as_ref()
            .filter(|_| size >= g.split_exhaustive_below && g.split_max <= 2);
        let best = match bounded {
            Some(b) => b.best_split(
                ctx,
                &mut acc,
                &value,
                &removable,
                g.split_max == 2,
                value.total + eps,
                &mut evaluations,
            )?,
            None => best_split(ctx, &mut acc, size, &removable, &mut evaluations)?,
        };
        let Some((drop, v)) = best else {
            break;
        };
        if v.total <= value.total + eps {
            break;
        }
        for &d in &drop {
            in_s[d] = false;
            acc.remove(ctx, d);
        }
        value = v;
        splits += 1;
        let mut uavs: Vec<_> = drop.iter().map(|&d| ctx.candidates[d].id).collect();
        uavs.sort_unstable();
        moves.push(Move::Split {
            uavs,
            value: v.total,
        });
    }
    Ok(Formed {
        members: (0..n).filter(|&i| in_s[i]).collect(),
        value,
        merges,
        splits,
        evaluations,
        moves,
    })
}

/// The best merge over every non-member, ties by the lower index.
fn every_merge(
    ctx: &TaskContext<'_>,
    acc: &mut Accumulator,
    in_s: &[bool],
    evaluations: &mut u64,
) -> Result<Option<(usize, Value)>, GameError> {
    let mut best: Option<(usize, Value)> = None;
    for u in (1..ctx.len()).filter(|&u| !in_s[u]) {
        *evaluations += 1;
        let v = acc.value_with(ctx, u)?;
        if best.as_ref().is_none_or(|(_, b)| v.total > b.total) {
            best = Some((u, v));
        }
    }
    Ok(best)
}

/// The best `(T, v(S \ T))` over the subsets merge-and-split tries, or `None` when nothing is
/// removable. `size` is `|S|`; `removable` its non-fixed followers, ascending.
fn best_split(
    ctx: &TaskContext<'_>,
    acc: &mut Accumulator,
    size: usize,
    removable: &[usize],
    evaluations: &mut u64,
) -> Result<Option<(Vec<usize>, Value)>, GameError> {
    let m = removable.len();
    if m == 0 {
        return Ok(None);
    }
    let g = ctx.game();
    let mut best: Option<(Vec<usize>, Value)> = None;
    let mut consider = |drop: &[usize]| -> Result<(), GameError> {
        *evaluations += 1;
        let v = acc.value_without(ctx, drop)?;
        let better = match &best {
            None => true,
            Some((d, b)) => v.total > b.total || (v.total == b.total && drop.len() < d.len()),
        };
        if better {
            best = Some((drop.to_vec(), v));
        }
        Ok(())
    };
    if size < g.split_exhaustive_below {
        // Every non-empty subset of the removable followers, smallest masks first.
        let mut drop = Vec::with_capacity(m);
        for mask in 1u64..(1u64 << m) {
            drop.clear();
            drop.extend((0..m).filter(|b| mask >> b & 1 == 1).map(|b| removable[b]));
            consider(&drop)?;
        }
    } else {
        // Subsets of at most `split_max` followers, in lexicographic order.
        fn walk(
            start: usize,
            removable: &[usize],
            stack: &mut Vec<usize>,
            max: usize,
            f: &mut dyn FnMut(&[usize]) -> Result<(), GameError>,
        ) -> Result<(), GameError> {
            for i in start..removable.len() {
                stack.push(removable[i]);
                f(stack)?;
                if stack.len() < max {
                    walk(i + 1, removable, stack, max, f)?;
                }
                stack.pop();
            }
            Ok(())
        }
        walk(0, removable, &mut Vec::new(), g.split_max, &mut consider)?;
    }
    Ok(best)
}
