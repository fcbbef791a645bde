//! Bounds that let merge-and-split skip moves that cannot win (MODEL.md §4), so that a task that
//! needs most of 1 000 bidders evaluates thousands of moves instead of about 10⁶.
//!
//! Both searches return exactly what trying every move returns ([`Scan::Every`]): the same move,
//! hence the same coalition and the same bits of `v`. A move is skipped only when an upper bound
//! on its value is below the best value found so far, or cannot beat `v(S) + ε_v`; ties are
//! evaluated and broken as the full scan breaks them.
//!
//! - **Merges.** `v(S ∪ {u})` is the rounded sum of five terms. Given `S`, every term but the
//!   credit term has a bound that holds for every `u` (the SNR only grows with a relay more, each
//!   resource ratio `τ/R` only falls, the deadline term only falls, the collision term depends on
//!   `|S|`), and the credit term grows with `C_u`. Non-members are tried in descending `C_u`
//!   order, each against its own bound (with its exact deadline term), and the scan stops at the
//!   first whose bound for any later candidate is too low. The bounds are the same expressions
//!   as the value's in the same order, so rounding cannot put a value above its bound (IEEE
//!   rounding is monotone); the SNR bound alone allows a relative 10⁻⁹ for the solver's rounding.
//!   While a term of `S` is at `−L` and one more member could lift it, the bound is about `L`
//!   too high for most candidates and the step scans every candidate instead.
//! - **Splits** of one or two members. Every single drop is evaluated. For a pair `{x, w}`,
//!   `v(S \ {x, w}) ≤ v(S \ {x}) + key(w) + after(x)`: `key(w)` is what dropping `w` from `S`
//!   does to the credit and resource terms (a resource term `w`'s drop sends to `−L` counted in
//!   full, valid when `x`'s drop sends none there); `after(x)` bounds the SNR term from
//!   `SNR(S \ {x, w}) ≥ SNR(S \ {x}) − max a²/b` (dropping a relay costs the optimum at most
//!   its free term, by Cauchy–Schwarz) and adds the curvature of `τ/R` (convex in what is
//!   removed), the collision term's change and a margin of 10⁻⁹ of the magnitudes involved.
//!   For each `x` the others are tried in descending key order until the bound is too low.
//!   Pairs with the longest traveller (which change the deadline term) are evaluated.
//!
//! The bounds need the exact SNR solver (with `socp` every move is tried), non-negative weights,
//! credits and amounts, and at most pairs (`split_max ≤ 2`); otherwise every move is tried.
//!
//! Pure; depends on the task context and the accumulator only.

use super::accumulator::{resource_term, Settled};
use super::value::gamma;
use super::{Accumulator, GameError, TaskContext, Value};

/// How merge-and-split searches for its next move.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Scan {
    /// Evaluate every merge and every split of up to `split_max` members.
    Every,
    /// Skip the moves whose upper bound shows they cannot win; the same result as
    /// [`Scan::Every`], with far fewer evaluations in large coalitions.
    #[default]
    Bounded,
}

/// The relative allowance on the SNR of `S ∪ {u}` against that of `S` (it cannot be lower in
/// exact arithmetic; this covers the solver's rounding).
const SNR_SLACK: f64 = 1e-9;
/// The pair bound's margin, relative to the magnitudes of the terms involved.
const PAIR_MARGIN: f64 = 1e-9;

/// Whether `(v, id)` beats the best so far for merges: a larger total, ties by the lower index.
fn better_merge(v: &Value, u: usize, best: &Option<(usize, Value)>) -> bool {
    match best {
        None => !v.total.is_nan(),
        Some((b, bv)) => v.total > bv.total || (v.total == bv.total && u < *b),
    }
}

/// Whether `(drop, v)` beats the best split so far: a larger total, ties by fewer members, then
/// by the lexicographically first drop (the order in which [`Scan::Every`] meets them).
pub(super) fn better_split(drop: &[usize], v: &Value, best: &Option<(Vec<usize>, Value)>) -> bool {
    match best {
        None => !v.total.is_nan(),
        Some((d, bv)) => {
            v.total > bv.total
                || (v.total == bv.total
                    && (drop.len() < d.len() || (drop.len() == d.len() && drop < d.as_slice())))
        }
    }
}

/// [`Bounds::best_merge`]'s answer.
pub(super) enum Merge {
    /// The best merge (see [`Bounds::best_merge`]).
    Found(Option<(usize, Value)>),
    /// The bounds would skip nothing: scan every candidate.
    Uninformative,
}

/// What the bounds need of a task context, computed once per merge-and-split.
pub(super) struct Bounds {
    /// Bidders (candidate indices ≥ 1) by descending `C_i`, ties by index (sorted when first
    /// needed).
    by_credit: std::cell::OnceCell<Vec<usize>>,
    /// Per required type: the largest amount any candidate holds, on the type's grid.
    max_amount: Vec<i128>,
}

impl Bounds {
    /// The bounds of `ctx`, or `None` where they do not apply (the `socp` solver, a negative
    /// weight or amount, `L` not positive).
    pub fn new(ctx: &TaskContext<'_>) -> Option<Self> {
        let g = ctx.game();
        let usable = ctx.relay_table.is_some()
            && g.alpha1 >= 0.0
            && g.alpha2 >= 0.0
            && g.alpha3 >= 0.0
            && g.alpha5 >= 0.0
            && g.big_l > 0.0
            && g.gamma_epsilon >= 0.0
            && ctx.fixed_credits.iter().all(|&c| c >= 0)
            && ctx.fixed_amounts.iter().all(|&a| a >= 0);
        if !usable {
            return None;
        }
        let n = ctx.len();
        let types = ctx.required.len();
        let max_amount = (0..types)
            .map(|j| (0..n).map(|i| ctx.fixed_amounts(i)[j]).max().unwrap_or(0))
            .collect();
        Some(Bounds {
            by_credit: std::cell::OnceCell::new(),
            max_amount,
        })
    }

    /// The best merge `(u, v(S ∪ {u}))` as [`Scan::Every`] finds it, when its total exceeds
    /// `floor`; otherwise any candidate or `None` (no merge is accepted either way). `evaluations`
    /// counts the values computed. [`Merge::Uninformative`] when a term of `S` is at `−L` and
    /// one more member could lift it: the bound is then about `L` too high for every candidate
    /// that does not, nothing would be skipped, and a plain scan is faster.
    pub fn best_merge(
        &self,
        ctx: &TaskContext<'_>,
        acc: &mut Accumulator,
        in_s: &[bool],
        floor: f64,
        evaluations: &mut u64,
    ) -> Result<Merge, GameError> {
        let g = ctx.game();
        let (l, eps) = (g.big_l, g.gamma_epsilon);
        let s = acc.settled(ctx);
        // The SNR term: `α2 γ_{−L}(SNR_thr / SNR(S ∪ {u}))` with `SNR(S ∪ {u}) ≥ SNR(S)`.
        let snr_lo = s.snr * (1.0 - SNR_SLACK);
        let ratio_hi = if snr_lo > 0.0 {
            g.snr_threshold / snr_lo
        } else {
            f64::INFINITY
        };
        if ratio_hi > 1.0 + eps && g.alpha2 > 0.0 {
            return Ok(Merge::Uninformative);
        }
        let snr_ub = (g.alpha2 * ratio_hi.min(1.0 + eps)).max(g.alpha2 * -l);
        // The resource term: each `R^j` only grows, by at most the largest amount.
        let mut resources = 0.0;
        for j in 0..ctx.required.len() {
            let sum = acc.sum(j);
            let ub = if !ctx.consumable[j] {
                if !ctx.present(j, sum) && g.alpha3 > 0.0 {
                    return Ok(Merge::Uninformative);
                }
                1.0
            } else if sum + self.max_amount[j] < ctx.short_below[j] {
                -l
            } else {
                let now = resource_term(ctx, j, sum);
                if now == -l && g.alpha3 > 0.0 {
                    return Ok(Merge::Uninformative);
                }
                now
            };
            resources += ub.max(-l);
        }
        let resources_ub = g.alpha3 * resources;
        let collision = g.collision_term(s.size + 1);
        let deadline = |travel_s: f64| -gamma(s.max_travel_s.max(travel_s) / ctx.f_delta_s, l, eps);
        // No later candidate's deadline term exceeds this (the term falls with the travel time).
        let deadline_ub = deadline(0.0).max(-l);

        let by_credit = self.by_credit.get_or_init(|| {
            let mut order: Vec<usize> = (1..ctx.len()).collect();
            order.sort_by(|&p, &q| {
                ctx.fixed_credits[q]
                    .cmp(&ctx.fixed_credits[p])
                    .then(p.cmp(&q))
            });
            order
        });
        let mut best: Option<(usize, Value)> = None;
        for &u in by_credit {
            if in_s[u] {
                continue;
            }
            let credit = g.alpha1 * ctx.credit_grid.float(s.credit + ctx.fixed_credits[u]);
            let best_total = best.as_ref().map_or(f64::NEG_INFINITY, |b| b.1.total);
            let any_later = credit + snr_ub + resources_ub + deadline_ub + collision;
            if any_later < best_total || any_later <= floor {
                break;
            }
            let own =
                credit + snr_ub + resources_ub + deadline(ctx.candidates[u].travel_s) + collision;
            if own < best_total || own <= floor {
                continue;
            }
            *evaluations += 1;
            let v = acc.value_with(ctx, u)?;
            if better_merge(&v, u, &best) {
                best = Some((u, v));
            }
        }
        Ok(Merge::Found(best))
    }

    /// The best split of one or two of `removable` (non-fixed members, ascending) as
    /// [`Scan::Every`] with `split_max ≤ 2` finds it, when its total exceeds `floor`; otherwise
    /// any candidate or `None`. `None` is also returned for an empty `removable`.
    #[allow(clippy::too_many_arguments)]
    pub fn best_split(
        &self,
        ctx: &TaskContext<'_>,
        acc: &mut Accumulator,
        value: &Value,
        removable: &[usize],
        pairs: bool,
        floor: f64,
        evaluations: &mut u64,
    ) -> Result<Option<(Vec<usize>, Value)>, GameError> {
        let s = acc.settled(ctx);
        let types = ctx.required.len();
        let now: Vec<f64> = (0..types)
            .map(|j| resource_term(ctx, j, acc.sum(j)))
            .collect();
        let (mut best, drops) = single_drops(ctx, acc, value, removable, &now, evaluations)?;
        if !pairs || removable.len() < 2 {
            return Ok(best);
        }
        let evaluate = |acc: &mut Accumulator,
                        a: usize,
                        b: usize,
                        best: &mut Option<(Vec<usize>, Value)>,
                        evaluations: &mut u64| {
            let drop = [a.min(b), a.max(b)];
            *evaluations += 1;
            let v = acc.value_without(ctx, &drop)?;
            if better_split(&drop, &v, best) {
                *best = Some((drop.to_vec(), v));
            }
            Ok::<(), GameError>(())
        };
        let beaten = |bound: f64, best: &Option<(Vec<usize>, Value)>| {
            bound <= floor || best.as_ref().is_some_and(|b| bound < b.1.total)
        };
        // Pairs with the longest traveller change the deadline term: evaluated.
        let longest = drops.iter().position(|d| Some(d.u) == s.longest);
        if let Some(k) = longest {
            for d in &drops {
                if d.u != drops[k].u {
                    evaluate(acc, drops[k].u, d.u, &mut best, evaluations)?;
                }
            }
        }
        let Some(common) = self.pair_common(ctx, acc, &s, &now, &drops) else {
            // The curvature cannot be bounded: every pair is evaluated.
            for a in 0..drops.len() {
                for b in a + 1..drops.len() {
                    if Some(a) != longest && Some(b) != longest {
                        evaluate(acc, drops[a].u, drops[b].u, &mut best, evaluations)?;
                    }
                }
            }
            return Ok(best);
        };
        let others: Vec<usize> = (0..drops.len()).filter(|&k| Some(k) != longest).collect();
        // `v(S \ {x, w}) ≤ v(S \ {x}) + key(w) + after(x)` for a first member `x` whose drop
        // sends no resource term to `−L` (a clean one); `key` counts `w`'s penalty in full.
        let mut by_key = others.clone();
        let key = |d: &Drop| d.credit + d.gain + d.penalty;
        by_key.sort_by(|&p, &q| key(&drops[q]).total_cmp(&key(&drops[p])).then(p.cmp(&q)));
        let clean = |d: &Drop| d.penalty == 0.0;
        let after: Vec<f64> = drops.iter().map(|d| common.after(ctx, d)).collect();
        for &a in &others {
            let x = &drops[a];
            if !clean(x) {
                continue;
            }
            for &b in &by_key {
                if b == a {
                    continue;
                }
                let y = &drops[b];
                if beaten(x.value.total + key(y) + after[a], &best) {
                    break;
                }
                // A pair of two clean members is tried from the lower index only, and only when
                // the bound from the other side allows it too.
                if clean(y) && (y.u < x.u || beaten(y.value.total + key(x) + after[b], &best)) {
                    continue;
                }
                evaluate(acc, x.u, y.u, &mut best, evaluations)?;
            }
        }
        // Pairs of two members that each cost a penalty: bounded from either one, the other's
        // penalty left out (they may share it).
        let costly: Vec<usize> = others
            .iter()
            .copied()
            .filter(|&k| !clean(&drops[k]))
            .collect();
        let max_plain = costly
            .iter()
            .map(|&k| drops[k].credit + drops[k].gain)
            .fold(f64::NEG_INFINITY, f64::max);
        for (i, &a) in costly.iter().enumerate() {
            let x = &drops[a];
            if beaten(x.value.total + max_plain + after[a], &best) {
                continue;
            }
            for &b in &costly[i + 1..] {
                let y = &drops[b];
                if !beaten(x.value.total + y.credit + y.gain + after[a], &best) {
                    evaluate(acc, x.u, y.u, &mut best, evaluations)?;
                }
            }
        }
        Ok(best)
    }

    /// What bounds a second drop after a first: the curvature of the resource terms, the
    /// collision term's change, the margin, and the SNR's bound. `None` when the curvature
    /// cannot be bounded (a sum could fall to zero within two drops).
    fn pair_common(
        &self,
        ctx: &TaskContext<'_>,
        acc: &Accumulator,
        s: &Settled,
        now: &[f64],
        drops: &[Drop],
    ) -> Option<PairCommon> {
        let g = ctx.game();
        let l = g.big_l;
        let table = ctx.relay_table.as_ref()?;
        // `f(X − a − b) − f(X − a) ≤ (f(X − b) − f(X)) + a b · 2c / (X − 2 max)³`, `f(x) = c/x`.
        let mut curvature = 0.0;
        for (j, &before) in now.iter().enumerate() {
            if before == -l || !ctx.consumable[j] {
                continue;
            }
            let grid = &ctx.grids[j];
            let max = drops
                .iter()
                .map(|d| grid.float(ctx.fixed_amounts(d.u)[j]))
                .fold(0.0, f64::max);
            let left = grid.float(acc.sum(j)) - 2.0 * max;
            if left <= 0.0 {
                return None;
            }
            curvature += g.alpha3 * max * max * 2.0 * ctx.tau[j] / (left * left * left);
        }
        let collision = |n: usize| g.collision_term(n);
        let size = s.size;
        let collision_change =
            collision(size.saturating_sub(2)) - collision(size.saturating_sub(1));
        let max_free = drops
            .iter()
            .map(|d| table.free_term(d.u))
            .fold(0.0, f64::max);
        let magnitude = 1.0
            + s.snr.abs().min(1e300)
            + g.alpha1 * ctx.credit_grid.float(s.credit).abs()
            + g.alpha2 * (l + 2.0)
            + g.alpha3 * ctx.required.len() as f64 * (l + 2.0)
            + (l + 2.0)
            + collision(size).abs()
            + collision(size.saturating_sub(2)).abs()
            + curvature;
        let constant = curvature + collision_change + PAIR_MARGIN * magnitude;
        constant.is_finite().then_some(PairCommon {
            constant,
            max_free: max_free * (1.0 + SNR_SLACK),
        })
    }
}

/// One member's single drop: its value and what it does to the credit and resource terms.
struct Drop {
    u: usize,
    value: Value,
    /// The credit term's change.
    credit: f64,
    /// The resource terms' changes where the term stays finite (`α3`-weighted, ≥ 0).
    gain: f64,
    /// The resource terms' changes where the term falls to `−L` (`α3`-weighted, ≤ 0).
    penalty: f64,
}

/// [`Bounds::pair_common`]'s result.
struct PairCommon {
    constant: f64,
    /// The largest free term `a²/b` of a removable member: dropping a relay from any coalition
    /// lowers its optimal SNR by at most that relay's free term (Cauchy–Schwarz).
    max_free: f64,
}

impl PairCommon {
    /// The most that a second drop can add to `v(S \ {x})` beyond its key: the SNR term's
    /// rise (the SNR of `S \ {x, w}` is at least `SNR(S \ {x}) − max a²/b`) plus the constant.
    fn after(&self, ctx: &TaskContext<'_>, x: &Drop) -> f64 {
        let g = ctx.game();
        let (l, eps) = (g.big_l, g.gamma_epsilon);
        let failed = g.alpha2 * -l;
        let snr = if x.value.terms.snr == failed {
            // At `−L`: a smaller coalition's SNR is no higher, so it stays there unless rounding
            // alone put the SNR of `S \ {x}` below the threshold.
            if x.value.snr * (1.0 + SNR_SLACK) < g.snr_threshold / (1.0 + eps) {
                0.0
            } else {
                g.alpha2 * (1.0 + eps) - failed
            }
        } else {
            let lo = x.value.snr * (1.0 - SNR_SLACK) - self.max_free;
            let ratio = if lo > 0.0 {
                g.snr_threshold / lo
            } else {
                f64::INFINITY
            };
            g.alpha2 * ratio.min(1.0 + eps) - x.value.terms.snr
        };
        snr + self.constant
    }
}
/// Every single drop of `removable` evaluated: the best as a split, and what each member's drop
/// does to the credit and resource terms (`now`: the resource terms before), for the pairs'
/// bounds.
fn single_drops(
    ctx: &TaskContext<'_>,
    acc: &mut Accumulator,
    value: &Value,
    removable: &[usize],
    now: &[f64],
    evaluations: &mut u64,
) -> Result<(Option<(Vec<usize>, Value)>, Vec<Drop>), GameError> {
    let g = ctx.game();
    let l = g.big_l;
    let s = acc.settled(ctx);
    // Every single drop, and what each member's drop does to the credit and resource terms.
    let mut best: Option<(Vec<usize>, Value)> = None;
    let mut drops: Vec<Drop> = Vec::with_capacity(removable.len());
    for &u in removable {
        *evaluations += 1;
        let v = acc.value_without(ctx, &[u])?;
        if better_split(&[u], &v, &best) {
            best = Some((vec![u], v));
        }
        let (mut gain, mut penalty) = (0.0, 0.0);
        for (j, &before) in now.iter().enumerate() {
            if before == -l {
                continue;
            }
            let sum = acc.sum(j) - ctx.fixed_amounts(u)[j];
            let after = resource_term(ctx, j, sum);
            if after == -l {
                penalty += after - before;
            } else {
                gain += after - before;
            }
        }
        let credit = g.alpha1 * ctx.credit_grid.float(s.credit - ctx.fixed_credits[u]);
        drops.push(Drop {
            u,
            value: v,
            credit: credit - value.terms.credit,
            gain: g.alpha3 * gain,
            penalty: g.alpha3 * penalty,
        });
    }
    Ok((best, drops))
}
