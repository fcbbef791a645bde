//! `merge-split-plus`: merge-and-split that does not stop one step short of covering the task
//! (docs/formation.md).
//!
//! Merge-and-split's moves are single merges and splits. Under the value's step terms (a type
//! short of `τ^j` is worth `−L` whatever is missing) no single merge gains while covering a type
//! needs two more members at once, so the search stops with the task uncovered; and where it
//! covers, its end point can differ from the optimum by two members out and two in. This method
//! keeps the objective `v(S)` and the stability notion and searches further:
//!
//! 1. Merge-and-split from the leader and the fixed followers, as `merge-split` does: `A`.
//! 2. Exchange descent ([`improve`]): at a merge-and-split end point, the best exchange of at most
//!    two members for at most two bidders over bounded pools ([`best_exchange`]; it contains the
//!    pair merge), and merge-and-split again from it when it gains, at most `IMPROVE_ROUNDS` times.
//! 3. Only if that is still infeasible: seeds from a greedy coverage-first repair ([`repair`]) of
//!    `A` and of the bare leader under two keys, each polished by merge-and-split; the best, if
//!    better, goes through step 2 too.
//! 4. If nothing beat `v(A)` strictly, `A` itself.
//!
//! Every answer is the end of a merge-and-split run, so no single merge or split of at most
//! `split_max` members improves it (D_hp-stable). Every step replaces the coalition only by a
//! strictly better value and step 4 falls back to `A`, so `v` is never below merge-split's. Every
//! choice is by value, then candidate index (ascending id), so the result is independent of bid
//! order.
//!
//! Pure; depends only on the game's task context.

use super::allocator::{Allocator, Formed};
use super::merge_split::{merge_split, merge_split_from};
use super::pruning::Scan;
use super::{Accumulator, GameError, TaskContext};

/// [`merge_split_plus`] as an [`Allocator`].
pub struct MergeSplitPlus;

impl Allocator for MergeSplitPlus {
    fn allocate(&self, ctx: &TaskContext<'_>, fixed: &[usize]) -> Result<Formed, GameError> {
        merge_split_plus(ctx, fixed)
    }
}

/// How many outside bidders the exchanges choose from, per ranking ([`outside_pool`]).
const OUT_POOL: usize = 16;
/// How many members the exchanges may drop from ([`best_exchange`]).
const IN_POOL: usize = 8;
/// ... in a coalition of more than `LARGE` members.
const IN_POOL_LARGE: usize = 2;
/// The coalition size above which the exchanges drop from `IN_POOL_LARGE` members only.
const LARGE: usize = 64;
/// The most exchange rounds per merge-and-split end point.
const IMPROVE_ROUNDS: usize = 8;
/// The over-spend floor of the per-over-spend key, in units of a type's requirement: a bidder
/// that wastes nothing is preferred, but not by an infinite ratio.
const OVERSPEND_FLOOR: f64 = 0.1;

/// How [`repair`] ranks the bidders it may add.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Key {
    /// The largest reduction of the summed shortfall `Σ_j max(0, τ^j − R^j) / τ^j`.
    Shortfall,
    /// The largest reduction per unit of over-spend (what the bidder brings beyond the
    /// shortfall, in the same units), the over-spend floored at `OVERSPEND_FLOOR`.
    PerOverspend,
}

/// `merge-split-plus`: see the module documentation. The result holds the leader and `fixed`,
/// is D_hp-stable, and its value is at least [`merge_split`]'s (its coalition where nothing
/// strictly better is found).
pub fn merge_split_plus(ctx: &TaskContext<'_>, fixed: &[usize]) -> Result<Formed, GameError> {
    let a = merge_split(ctx, fixed)?;
    let eps = ctx.game().value_epsilon;
    let mut evaluations = a.evaluations;
    let mut best = improve(ctx, fixed, a.clone(), &mut evaluations)?;
    if !best.value.feasible {
        let bare: Vec<usize> = Vec::new();
        let mut seeds: Vec<Vec<usize>> = Vec::new();
        for from in [&a.members, &bare] {
            for key in [Key::Shortfall, Key::PerOverspend] {
                let seed = repair(ctx, fixed, from, key);
                if seed != a.members && !seeds.contains(&seed) {
                    seeds.push(seed);
                }
            }
        }
        // Polish every seed, then improve the best of them (the first on ties) if it beats
        // what the descent from `A` reached.
        let mut polished: Option<Formed> = None;
        for seed in seeds {
            let f = merge_split_from(ctx, fixed, &seed, Scan::Bounded)?;
            evaluations += f.evaluations;
            if polished
                .as_ref()
                .is_none_or(|p| f.value.total > p.value.total)
            {
                polished = Some(f);
            }
        }
        if let Some(f) = polished.filter(|f| f.value.total > best.value.total + eps) {
            best = improve(ctx, fixed, f, &mut evaluations)?;
        }
    }
    if best.value.total <= a.value.total {
        // Nothing strictly better: merge-split's own coalition, bit for bit.
        best = a;
    }
    best.evaluations = evaluations;
    Ok(best)
}

/// Variable-neighbourhood descent from the merge-and-split end point `f`: the best exchange of
/// at most two members for at most two bidders ([`best_exchange`]), when it gains more than
/// `ε_v`, followed by merge-and-split from the moved set. At most `IMPROVE_ROUNDS` rounds; every
/// round's result is a merge-and-split end point, so `f` stays D_hp-stable.
fn improve(
    ctx: &TaskContext<'_>,
    fixed: &[usize],
    mut f: Formed,
    evaluations: &mut u64,
) -> Result<Formed, GameError> {
    let eps = ctx.game().value_epsilon;
    for _ in 0..IMPROVE_ROUNDS {
        ctx.check_stop()?;
        let Some((v, set)) = best_exchange(ctx, fixed, &f, evaluations)? else {
            break;
        };
        if v <= f.value.total + eps {
            break;
        }
        let g = merge_split_from(ctx, fixed, &set, Scan::Bounded)?;
        *evaluations += g.evaluations;
        if g.value.total <= f.value.total + eps {
            break;
        }
        f = Formed {
            merges: f.merges + g.merges + 1,
            splits: f.splits + g.splits,
            ..g
        };
    }
    Ok(f)
}

/// The greedy coverage-first repair of `from` (candidate indices; the leader and `fixed` are
/// added): while some required type is short, add the bidder that `key` ranks first among those
/// that reduce the shortfall and arrive in time (`δ ≤ (1 + ε) f_δ`), ties by the lower index.
/// Returns the repaired set, ascending.
fn repair(ctx: &TaskContext<'_>, fixed: &[usize], from: &[usize], key: Key) -> Vec<usize> {
    let n = ctx.len();
    let g = ctx.game();
    let mut in_s = vec![false; n];
    in_s[0] = true;
    for &i in fixed.iter().chain(from) {
        in_s[i] = true;
    }
    let members: Vec<usize> = (0..n).filter(|&i| in_s[i]).collect();
    let mut acc = Accumulator::of(ctx, &members);
    let types = ctx.required.len();
    let mut short = vec![0.0; types];
    let in_time = |i: usize| ctx.candidates[i].travel_s / ctx.f_delta_s <= 1.0 + g.gamma_epsilon;
    while !acc.covers(ctx) {
        shortfalls(ctx, &acc, &mut short);
        let mut best: Option<(usize, f64)> = None;
        for u in (1..n).filter(|&u| !in_s[u] && in_time(u)) {
            let (mut reduction, mut over) = (0.0, 0.0);
            for (j, &r) in ctx.amounts(u).iter().enumerate() {
                let b = brought(ctx, j, r);
                let useful = b.min(short[j]);
                reduction += useful;
                over += b - useful;
            }
            if reduction <= 0.0 {
                continue;
            }
            let rank = match key {
                Key::Shortfall => reduction,
                Key::PerOverspend => reduction / over.max(OVERSPEND_FLOOR),
            };
            if best.is_none_or(|(_, b)| rank > b) {
                best = Some((u, rank));
            }
        }
        let Some((u, _)) = best else { break };
        in_s[u] = true;
        acc.add(ctx, u);
    }
    (0..n).filter(|&i| in_s[i]).collect()
}

/// What an amount `r` of required type `j` (its position in `J_k`) brings toward covering it, in
/// units of `τ^j`: `r / τ^j`, and for a non-consumable 1 if `r > 0` (else 0).
fn brought(ctx: &TaskContext<'_>, j: usize, r: f64) -> f64 {
    if ctx.consumable[j] {
        r / ctx.tau[j]
    } else if r > 0.0 {
        1.0
    } else {
        0.0
    }
}

/// Each required type's shortfall in `acc`'s coalition, into `short`:
/// `max(0, τ^j − R^j) / τ^j`, and for a non-consumable 1 while nobody holds it (else 0).
fn shortfalls(ctx: &TaskContext<'_>, acc: &Accumulator, short: &mut [f64]) {
    for (j, s) in short.iter_mut().enumerate() {
        *s = if ctx.consumable[j] {
            let have = ctx.grids[j].float(acc.sum(j));
            ((ctx.tau[j] - have) / ctx.tau[j]).max(0.0)
        } else if !ctx.present(j, acc.sum(j)) {
            1.0
        } else {
            0.0
        };
    }
}

/// The outside bidders the exchanges choose from: the `OUT_POOL` with the largest single-merge
/// value `v(S ∪ {u})` and the `OUT_POOL` bringing most to the types still short, ties by the
/// lower index; ascending.
fn outside_pool(
    ctx: &TaskContext<'_>,
    acc: &mut Accumulator,
    in_s: &[bool],
    evaluations: &mut u64,
) -> Result<Vec<usize>, GameError> {
    let mut by_value = Vec::new();
    let mut by_shortfall = Vec::new();
    // Which types are short is a property of S: found once, not per bidder.
    let mut short = vec![0.0; ctx.required.len()];
    shortfalls(ctx, acc, &mut short);
    for u in (1..ctx.len()).filter(|&u| !in_s[u]) {
        *evaluations += 1;
        by_value.push((acc.value_with(ctx, u)?.total, u));
        let to_short: f64 = ctx
            .amounts(u)
            .iter()
            .enumerate()
            .filter(|&(j, _)| short[j] > 0.0)
            .map(|(j, &r)| brought(ctx, j, r))
            .sum();
        if to_short > 0.0 {
            by_shortfall.push((to_short, u));
        }
    }
    let mut pool = top(&mut by_value, OUT_POOL);
    pool.extend(top(&mut by_shortfall, OUT_POOL));
    pool.sort_unstable();
    pool.dedup();
    Ok(pool)
}

/// The first `k` of `(key, index)` pairs by descending key, ties by the lower index (a total
/// order, so selecting the first `k` and sorting them gives what a full sort would).
fn top(v: &mut [(f64, usize)], k: usize) -> Vec<usize> {
    let order = |a: &(f64, usize), b: &(f64, usize)| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1));
    if v.len() > k {
        v.select_nth_unstable_by(k, order);
    }
    let keep = k.min(v.len());
    let first = &mut v[..keep];
    first.sort_by(order);
    first.iter().map(|&(_, u)| u).collect()
}

/// The best exchange `S \ D ∪ A` of `f`'s coalition with `|D| ≤ 2` members out and `|A| ≤ 2`
/// bidders in, other than the single merges and the splits merge-and-split already tried (so
/// `|A| = 2`, or `|D| ≥ 1` and `|A| ≥ 1`): `(v, set)`, the set ascending. `D` comes from the
/// removable members (not the leader, not fixed): all of them up to `IN_POOL` (`IN_POOL_LARGE`
/// in a coalition of more than `LARGE`), else that many whose single drop costs least; `A` from [`outside_pool`]. Ties by the first met in
/// (`D`, `A`) lexicographic order of ascending indices.
fn best_exchange(
    ctx: &TaskContext<'_>,
    fixed: &[usize],
    f: &Formed,
    evaluations: &mut u64,
) -> Result<Option<(f64, Vec<usize>)>, GameError> {
    let n = ctx.len();
    let mut in_s = vec![false; n];
    for &i in &f.members {
        in_s[i] = true;
    }
    let mut acc = Accumulator::of(ctx, &f.members);
    let outside = outside_pool(ctx, &mut acc, &in_s, evaluations)?;
    if outside.is_empty() {
        return Ok(None);
    }
    let mut removable: Vec<usize> = f
        .members
        .iter()
        .copied()
        .filter(|&i| i != 0 && !fixed.contains(&i))
        .collect();
    // Each exchange tried re-settles the coalition's running sums (O(|S|)), so a large
    // coalition drops from fewer members.
    let in_pool = if f.members.len() > LARGE {
        IN_POOL_LARGE
    } else {
        IN_POOL
    };
    if removable.len() > in_pool {
        let mut by_loss = Vec::with_capacity(removable.len());
        for &x in &removable {
            *evaluations += 1;
            by_loss.push((acc.value_without(ctx, &[x])?.total, x));
        }
        removable = top(&mut by_loss, in_pool);
        removable.sort_unstable();
    }
    let mut drops: Vec<Vec<usize>> = vec![Vec::new()];
    for (k, &x) in removable.iter().enumerate() {
        drops.push(vec![x]);
        drops.extend(removable[k + 1..].iter().map(|&y| vec![x, y]));
    }
    let mut best: Option<(f64, Vec<usize>, [usize; 2])> = None;
    let none = usize::MAX;
    let mut consider = |v: f64, d: &[usize], a: [usize; 2]| {
        if best.as_ref().is_none_or(|(b, _, _)| v > *b) {
            best = Some((v, d.to_vec(), a));
        }
    };
    for d in &drops {
        for &x in d {
            acc.remove(ctx, x);
        }
        for (k, &u) in outside.iter().enumerate() {
            if !d.is_empty() {
                *evaluations += 1;
                consider(acc.value_with(ctx, u)?.total, d, [u, none]);
            }
            acc.add(ctx, u);
            for &w in &outside[k + 1..] {
                *evaluations += 1;
                consider(acc.value_with(ctx, w)?.total, d, [u, w]);
            }
            acc.remove(ctx, u);
        }
        for &x in d {
            acc.add(ctx, x);
        }
    }
    Ok(best.map(|(v, d, a)| {
        let mut s: Vec<usize> = f
            .members
            .iter()
            .copied()
            .filter(|i| !d.contains(i))
            .chain(a.into_iter().filter(|&u| u != none))
            .collect();
        s.sort_unstable();
        (v, s)
    }))
}

#[cfg(test)]
mod tests {
    use super::super::fixtures::*;
    use super::*;
    use crate::comms::CommsSettings;
    use crate::model::UavId;

    /// On the hand-worked fixture merge-and-split already covers, and the plus method returns
    /// the same coalition.
    #[test]
    fn same_as_merge_split_when_feasible() {
        let (r, u, t, g, c, ch) = (
            resources(),
            uavs(),
            vec![task()],
            game(),
            CommsSettings::default(),
            channels(),
        );
        let p = problem(&r, &u, &t, &g, &c, &ch);
        let ctx = TaskContext::new(&p, &t[0], &[UavId(2), UavId(3)]).unwrap();
        let a = merge_split(&ctx, &[]).unwrap();
        let b = merge_split_plus(&ctx, &[]).unwrap();
        assert_eq!(a.members, b.members);
        assert_eq!(a.value.total.to_bits(), b.value.total.to_bits());
    }
}
