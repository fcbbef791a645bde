//! The running sums of a coalition, so that `v(S ∪ {u})` and `v(S \ T)` cost `O(|J_k|)` each
//! (MODEL.md §3; the SNR term as `relay_snr` describes) instead of a pass over `S`.
//!
//! Every term of `v(S)` decomposes: the followers' credits and each resource total are sums
//! (kept exact on the task context's grids, so one more or one fewer member is one integer
//! addition and rounds to the double a from-scratch sum gives); a non-consumable is present
//! when its planned shares sum to 0.5 (a sum too, `TaskContext::present`); the deadline is a maximum (the members kept by travel
//! time, longest first, so dropping a few finds the next); the collision term depends on `|S|`
//! only; the SNR is `relay_snr`'s. With the `socp` solver the SNR is solved anew for each set.
//!
//! Pure; depends on the task context only.

use super::relay_snr::RelaySet;
use super::value::gamma;
use super::{GameError, TaskContext, Terms, Value};
use crate::comms;

/// Running sums of a coalition: adding or dropping members and re-evaluating is cheap, and gives
/// the same bits as [`TaskContext::value`] of the resulting set.
#[derive(Clone, Debug)]
pub struct Accumulator {
    /// `Σ_{followers} C_i` on the credit grid.
    credit: i128,
    /// `R^j` on each type's grid.
    sums: Vec<i128>,
    /// The members, longest travel time first (ties by candidate index) once settled.
    members: Vec<usize>,
    relays: RelaySet,
    /// Members changed since the last settle.
    dirty: bool,
    /// Per-type sums of the set being evaluated.
    scratch: Vec<i128>,
}

impl Accumulator {
    /// The empty coalition.
    pub fn new(ctx: &TaskContext<'_>) -> Self {
        let types = ctx.required.len();
        Accumulator {
            credit: 0,
            sums: vec![0; types],
            members: Vec::with_capacity(16),
            relays: RelaySet::default(),
            dirty: true,
            scratch: vec![0; types],
        }
    }

    /// The coalition of the candidate indices `members`.
    pub fn of(ctx: &TaskContext<'_>, members: &[usize]) -> Self {
        let mut acc = Accumulator::new(ctx);
        for &i in members {
            acc.add(ctx, i);
        }
        acc
    }

    /// Adds candidate `i` (not a member).
    pub fn add(&mut self, ctx: &TaskContext<'_>, i: usize) {
        if i != 0 {
            self.credit += ctx.fixed_credits[i];
        }
        for (s, &f) in self.sums.iter_mut().zip(ctx.fixed_amounts(i)) {
            *s += f;
        }
        self.members.push(i);
        if let Some(table) = &ctx.relay_table {
            self.relays.insert(table, i);
        }
        self.dirty = true;
    }

    /// Removes member `i`.
    pub fn remove(&mut self, ctx: &TaskContext<'_>, i: usize) {
        let Some(k) = self.members.iter().position(|&m| m == i) else {
            return;
        };
        self.members.remove(k);
        if i != 0 {
            self.credit -= ctx.fixed_credits[i];
        }
        for (s, &f) in self.sums.iter_mut().zip(ctx.fixed_amounts(i)) {
            *s -= f;
        }
        if let Some(table) = &ctx.relay_table {
            self.relays.remove(table, i);
        }
        self.dirty = true;
    }

    /// Sorts the members by travel time and settles the relay set: O(|S|) after a few changes.
    fn settle(&mut self, ctx: &TaskContext<'_>) {
        if !self.dirty {
            return;
        }
        // A stable sort of a sorted run plus a few appended members is linear.
        self.members.sort_by(|&p, &q| {
            let (a, b) = (ctx.candidates[p].travel_s, ctx.candidates[q].travel_s);
            b.total_cmp(&a).then(p.cmp(&q))
        });
        if let Some(table) = &ctx.relay_table {
            self.relays.settle(table);
        }
        self.dirty = false;
    }

    /// Settles the coalition and returns what the pruning bounds need of it (`pruning`).
    pub(super) fn settled(&mut self, ctx: &TaskContext<'_>) -> Settled {
        self.settle(ctx);
        Settled {
            credit: self.credit,
            max_travel_s: self.max_travel_without(ctx, &[]),
            longest: self.members.first().copied(),
            size: self.members.len(),
            snr: self.relays.snr(),
        }
    }

    /// `R^j` on its grid, for required type `j`'s position in `J_k`.
    pub(super) fn sum(&self, j: usize) -> i128 {
        self.sums[j]
    }

    /// `max_{i ∈ S} δ_{i,k}` with `drop` left out (0 for no member).
    fn max_travel_without(&self, ctx: &TaskContext<'_>, drop: &[usize]) -> f64 {
        self.members
            .iter()
            .find(|i| !drop.contains(i))
            .map_or(0.0, |&i| ctx.candidates[i].travel_s)
    }

    /// The SNR with the `socp` solver, solved anew for the members (ascending index) plus
    /// `with` minus `without`.
    fn solved_snr(
        &self,
        ctx: &TaskContext<'_>,
        with: Option<usize>,
        without: &[usize],
    ) -> Result<f64, GameError> {
        let mut set: Vec<usize> = self
            .members
            .iter()
            .copied()
            .chain(with)
            .filter(|i| !without.contains(i))
            .collect();
        if set.is_empty() {
            return Ok(0.0);
        }
        set.sort_unstable();
        let relays: Vec<comms::Relay> = set.iter().map(|&i| ctx.candidates[i].relay).collect();
        comms::snr(&relays, ctx.base_noise, ctx.comms).map_err(|error| GameError::Comms {
            task: ctx.task.id,
            error,
        })
    }

    /// `v(S)` of the accumulated coalition.
    pub fn value(&mut self, ctx: &TaskContext<'_>) -> Result<Value, GameError> {
        self.settle(ctx);
        let snr = match &ctx.relay_table {
            Some(_) => self.relays.snr(),
            None => self.solved_snr(ctx, None, &[])?,
        };
        let travel = self.max_travel_without(ctx, &[]);
        Ok(evaluate(
            ctx,
            self.credit,
            travel,
            &self.sums,
            snr,
            self.members.len(),
        ))
    }

    /// `v(S ∪ {i})` without changing the coalition (`i` must not be a member).
    pub fn value_with(&mut self, ctx: &TaskContext<'_>, i: usize) -> Result<Value, GameError> {
        self.settle(ctx);
        for (j, &f) in ctx.fixed_amounts(i).iter().enumerate() {
            self.scratch[j] = self.sums[j] + f;
        }
        let credit = self.credit + if i != 0 { ctx.fixed_credits[i] } else { 0 };
        let travel = self
            .max_travel_without(ctx, &[])
            .max(ctx.candidates[i].travel_s);
        let snr = match &ctx.relay_table {
            Some(table) => self.relays.snr_with(table, i),
            None => self.solved_snr(ctx, Some(i), &[])?,
        };
        Ok(evaluate(
            ctx,
            credit,
            travel,
            &self.scratch,
            snr,
            self.members.len() + 1,
        ))
    }

    /// `v(S \ drop)` without changing the coalition (`drop`: distinct members).
    pub fn value_without(
        &mut self,
        ctx: &TaskContext<'_>,
        drop: &[usize],
    ) -> Result<Value, GameError> {
        self.settle(ctx);
        self.scratch.copy_from_slice(&self.sums);
        let mut credit = self.credit;
        for &i in drop {
            if i != 0 {
                credit -= ctx.fixed_credits[i];
            }
            for (j, &f) in ctx.fixed_amounts(i).iter().enumerate() {
                self.scratch[j] -= f;
            }
        }
        let travel = self.max_travel_without(ctx, drop);
        let snr = match &ctx.relay_table {
            Some(table) => self.relays.snr_without(table, drop),
            None => self.solved_snr(ctx, None, drop)?,
        };
        Ok(evaluate(
            ctx,
            credit,
            travel,
            &self.scratch,
            snr,
            self.members.len() - drop.len(),
        ))
    }

    /// Whether the accumulated resources cover the task.
    pub fn covers(&self, ctx: &TaskContext<'_>) -> bool {
        self.sums
            .iter()
            .zip(ctx.grids.iter().zip(&ctx.tau).zip(&ctx.consumable))
            .enumerate()
            .all(|(j, (&s, ((g, &t), &c)))| {
                if c {
                    g.float(s) >= t
                } else {
                    ctx.present(j, s)
                }
            })
    }
}

/// What the pruning bounds need of a settled coalition (`Accumulator::settled`).
#[derive(Clone, Copy, Debug)]
pub(super) struct Settled {
    /// `Σ_{followers} C_i` on the credit grid.
    pub credit: i128,
    /// `max_{i ∈ S} δ_{i,k}`.
    pub max_travel_s: f64,
    /// The member with the longest travel time (ties: the lowest index).
    pub longest: Option<usize>,
    /// `|S|`.
    pub size: usize,
    /// The SNR (exact solver; meaningless with `socp`).
    pub snr: f64,
}

/// The resource term of required type `j` (its position in `J_k`) for a coalition whose sum is
/// `s` on the type's grid: `γ_{−L,ε}(τ^j / R^j)`, `−L` when short, and for a non-consumable `1`
/// when present or `−L` (MODEL.md §3).
#[inline]
pub(super) fn resource_term(ctx: &TaskContext<'_>, j: usize, s: i128) -> f64 {
    let (l, eps) = (ctx.game.big_l, ctx.game.gamma_epsilon);
    if !ctx.consumable[j] {
        if ctx.present(j, s) {
            1.0
        } else {
            gamma(f64::INFINITY, -l, eps)
        }
    } else if s < ctx.short_below[j] {
        // Clearly short: τ/R > 1 + ε whatever the rounding, so −L as the ratio would give.
        gamma(f64::INFINITY, -l, eps)
    } else if s > 0 {
        gamma(ctx.tau[j] / ctx.grids[j].float(s), -l, eps)
    } else {
        gamma(f64::INFINITY, -l, eps)
    }
}

/// `v(S)` from the coalition's sums (MODEL.md §3).
fn evaluate(
    ctx: &TaskContext<'_>,
    credit: i128,
    max_travel_s: f64,
    sums: &[i128],
    snr: f64,
    size: usize,
) -> Value {
    let g = ctx.game;
    let (l, eps) = (g.big_l, g.gamma_epsilon);
    let mut feasible = true;
    // Resource coverage with the inverted ratio τ/R (MODEL.md §3 "Reading taken").
    let mut resources = 0.0;
    for (j, &s) in sums.iter().enumerate() {
        let term = resource_term(ctx, j, s);
        if term == -l {
            feasible = false;
        }
        resources += term;
    }
    let mut penalised = |x: f64, penalty: f64| -> f64 {
        let y = gamma(x, penalty, eps);
        if y == penalty && x > 1.0 + eps {
            feasible = false;
        }
        y
    };
    let snr_ratio = if snr > 0.0 {
        g.snr_threshold / snr
    } else {
        f64::INFINITY
    };
    let terms = Terms {
        credit: g.alpha1 * ctx.credit_grid.float(credit),
        snr: g.alpha2 * penalised(snr_ratio, -l),
        resources: g.alpha3 * resources,
        deadline: -penalised(max_travel_s / ctx.f_delta_s, l),
        collision: g.collision_term(size),
    };
    let total = terms.credit + terms.snr + terms.resources + terms.deadline + terms.collision;
    Value {
        total,
        terms,
        snr,
        feasible,
    }
}
