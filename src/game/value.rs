//! The coalition value `v(S_k)` (MODEL.md §3, paper eq. LeaderUtility) and the γ functions.
//!
//! A [`TaskContext`] holds, for one task, everything a value evaluation needs about the leader and
//! its bidders (credits, travel times, resource amounts of the required types, relay channels),
//! laid out flat so that merge-and-split can evaluate `v(S ∪ {u})` for every bidder `u` in
//! `O(|J_k| + |S|)` each through an [`Accumulator`].

use super::{GameError, GameSettings, Problem};
use crate::comms::{self, CommsSettings, Relay};
use crate::model::{Task, UavId};
use serde::Serialize;

/// `γ_{L,ε}(x) = x` if `x ≤ 1 + ε`, else `L` (paper §I notation). `γ_{−L,ε}` is `gamma(x, −L, ε)`.
pub fn gamma(x: f64, l: f64, eps: f64) -> f64 {
    if x <= 1.0 + eps {
        x
    } else {
        l
    }
}

/// `γ_1(x) = min(x, 1)` (MODEL.md §7).
pub fn gamma_1(x: f64) -> f64 {
    x.min(1.0)
}

/// The weighted terms of `v(S)`, which add up to its total.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Terms {
    /// `α1 Σ_{followers} C_i`.
    pub credit: f64,
    /// `α2 γ_{−L}(SNR_thr / SNR)`.
    pub snr: f64,
    /// `α3 Σ_{j ∈ J_k} γ_{−L}(τ^j / R^j)`.
    pub resources: f64,
    /// `−γ_L(max_i δ_{i,k} / f_δ(ρ))`.
    pub deadline: f64,
    /// `−α5 collision_cost(|S|)`.
    pub collision: f64,
}

/// `v(S)` with its terms.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Value {
    /// `v(S)`.
    pub total: f64,
    /// Its weighted terms.
    pub terms: Terms,
    /// The coalition's optimal relay SNR at the base, linear.
    pub snr: f64,
    /// No term is at its `±L` penalty: resources cover the task, the SNR meets the threshold and
    /// every member arrives within `f_δ(ρ)`.
    pub feasible: bool,
}

/// One candidate member (the leader or a bidder) as the value function sees it.
#[derive(Clone, Debug, PartialEq)]
pub struct Candidate {
    /// The UAV.
    pub id: UavId,
    /// `C_i`.
    pub credit: f64,
    /// `δ_{i,k}`: straight-line distance to the target over `v_i`, seconds.
    pub travel_s: f64,
    /// Distance to the target, metres.
    pub distance_m: f64,
    /// The relay's channels, noise and power cap for this task.
    pub relay: Relay,
}

/// Everything `v(S)` needs for one task, with the leader at index 0 and bidders after it in
/// ascending id order.
#[derive(Clone, Debug)]
pub struct TaskContext<'a> {
    /// The task.
    pub task: &'a Task,
    /// `J_k`: the required types.
    pub required: Vec<usize>,
    /// For each required type (same order): consumable or not.
    pub consumable: Vec<bool>,
    /// For each required type: `τ_k^j`.
    pub tau: Vec<f64>,
    /// `τ_k`, the task's value.
    pub task_value: f64,
    /// Leader first, then bidders by id.
    pub candidates: Vec<Candidate>,
    /// `r_i^j` for candidate `i` and required type `j`, row-major (`i · |J| + j`).
    amounts: Vec<f64>,
    /// `f_δ(ρ) = κ ρ / v̄`.
    pub f_delta_s: f64,
    game: &'a GameSettings,
    comms: &'a CommsSettings,
    base_noise: f64,
}

impl<'a> TaskContext<'a> {
    /// Builds the context of `task` over `bidders` (the leader is added and must not be among
    /// them; any order; duplicates are an error).
    pub fn new(
        problem: &Problem<'a>,
        task: &'a Task,
        bidders: &[UavId],
    ) -> Result<Self, GameError> {
        let required: Vec<usize> = task.required_types().collect();
        let consumable = required
            .iter()
            .map(|&j| problem.resources[j].consumable)
            .collect();
        let tau = required.iter().map(|&j| task.requirement[j]).collect();
        let mut ids: Vec<UavId> = bidders
            .iter()
            .copied()
            .filter(|&b| b != task.leader)
            .collect();
        ids.sort_unstable();
        ids.dedup();
        let mut ctx = TaskContext {
            task,
            task_value: task.value(problem.resources),
            required,
            consumable,
            tau,
            candidates: Vec::with_capacity(ids.len() + 1),
            amounts: Vec::new(),
            f_delta_s: problem.f_delta_s(),
            game: problem.game,
            comms: problem.comms,
            base_noise: problem.base.noise,
        };
        let index: std::collections::HashMap<UavId, usize> = problem
            .uavs
            .iter()
            .enumerate()
            .map(|(i, u)| (u.id, i))
            .collect();
        for id in std::iter::once(task.leader).chain(ids) {
            let uav = &problem.uavs[*index.get(&id).ok_or(GameError::UnknownUav { id })?];
            let distance_m = uav.position.distance(task.position);
            ctx.candidates.push(Candidate {
                id,
                credit: uav.credit,
                travel_s: distance_m / uav.speed_mps,
                distance_m,
                relay: problem.relay(task, uav),
            });
            ctx.amounts
                .extend(ctx.required.iter().map(|&j| uav.resources[j]));
        }
        Ok(ctx)
    }

    /// Number of candidates (leader included).
    pub fn len(&self) -> usize {
        self.candidates.len()
    }

    /// Whether there is no bidder besides the leader.
    pub fn is_empty(&self) -> bool {
        self.candidates.len() <= 1
    }

    /// `r_i^j` of candidate `i` for the required types.
    pub fn amounts(&self, i: usize) -> &[f64] {
        let n = self.required.len();
        &self.amounts[i * n..(i + 1) * n]
    }

    /// The game settings in force.
    pub fn game(&self) -> &GameSettings {
        self.game
    }

    /// `v(S)` for the candidate indices `members` (which must contain 0, the leader).
    pub fn value(&self, members: &[usize]) -> Result<Value, GameError> {
        let mut acc = Accumulator::new(self);
        for &i in members {
            acc.add(self, i);
        }
        acc.value(self)
    }

    /// Whether the members' resources cover the task (every `j ∈ J_k`: `R^j ≥ τ^j`, or someone
    /// has it for a non-consumable).
    pub fn covers(&self, members: &[usize]) -> bool {
        let mut acc = Accumulator::new(self);
        for &i in members {
            acc.add(self, i);
        }
        acc.covers(self)
    }

    /// `a_i = Σ_{j ∈ J_k} γ_1(r_i^j / τ^j)` for candidate `i` if it contributed all it has
    /// (non-consumable: 1 if it has the type) — MODEL.md §5 and §7.
    pub fn effective_contribution(&self, i: usize) -> f64 {
        self.amounts(i)
            .iter()
            .zip(&self.tau)
            .zip(&self.consumable)
            .map(|((&r, &t), &c)| {
                if c {
                    gamma_1(r / t)
                } else if r > 0.0 {
                    1.0
                } else {
                    0.0
                }
            })
            .sum()
    }

    /// `v_p(U_i, S_k) = ΔC_i − α4 δ_{i,k}` for candidate `i` in `members` (MODEL.md §5).
    pub fn follower_utility(&self, i: usize, members: &[usize]) -> f64 {
        let total: f64 = members
            .iter()
            .map(|&m| self.effective_contribution(m))
            .sum();
        let delta_c = if total > 0.0 {
            self.task_value * self.effective_contribution(i) / total
        } else {
            0.0
        };
        delta_c - self.game.alpha4 * self.candidates[i].travel_s
    }
}

/// Running sums of a coalition, so that adding one candidate and re-evaluating is cheap.
#[derive(Clone, Debug)]
pub struct Accumulator {
    follower_credit: f64,
    max_travel_s: f64,
    sums: Vec<f64>,
    relays: Vec<Relay>,
    size: usize,
}

impl Accumulator {
    /// The empty coalition.
    pub fn new(ctx: &TaskContext<'_>) -> Self {
        Accumulator {
            follower_credit: 0.0,
            max_travel_s: 0.0,
            sums: vec![0.0; ctx.required.len()],
            relays: Vec::with_capacity(16),
            size: 0,
        }
    }

    /// Adds candidate `i`.
    pub fn add(&mut self, ctx: &TaskContext<'_>, i: usize) {
        let c = &ctx.candidates[i];
        if i != 0 {
            self.follower_credit += c.credit;
        }
        self.max_travel_s = self.max_travel_s.max(c.travel_s);
        for (s, r) in self.sums.iter_mut().zip(ctx.amounts(i)) {
            *s += r;
        }
        self.relays.push(c.relay);
        self.size += 1;
    }

    /// `v(S)` of the accumulated coalition.
    pub fn value(&mut self, ctx: &TaskContext<'_>) -> Result<Value, GameError> {
        evaluate(
            ctx,
            self.follower_credit,
            self.max_travel_s,
            &self.sums,
            &self.relays,
            self.size,
        )
    }

    /// `v(S ∪ {i})` without changing the accumulator (`i` must not be a member).
    pub fn value_with(&mut self, ctx: &TaskContext<'_>, i: usize) -> Result<Value, GameError> {
        let c = &ctx.candidates[i];
        let credit = self.follower_credit + if i != 0 { c.credit } else { 0.0 };
        let travel = self.max_travel_s.max(c.travel_s);
        for (s, r) in self.sums.iter_mut().zip(ctx.amounts(i)) {
            *s += r;
        }
        self.relays.push(c.relay);
        let v = evaluate(ctx, credit, travel, &self.sums, &self.relays, self.size + 1);
        self.relays.pop();
        for (s, r) in self.sums.iter_mut().zip(ctx.amounts(i)) {
            *s -= r;
        }
        v
    }

    /// Whether the accumulated resources cover the task.
    pub fn covers(&self, ctx: &TaskContext<'_>) -> bool {
        self.sums
            .iter()
            .zip(&ctx.tau)
            .zip(&ctx.consumable)
            .all(|((&r, &t), &c)| if c { r >= t } else { r > 0.0 })
    }
}

fn evaluate(
    ctx: &TaskContext<'_>,
    follower_credit: f64,
    max_travel_s: f64,
    sums: &[f64],
    relays: &[Relay],
    size: usize,
) -> Result<Value, GameError> {
    let g = ctx.game;
    let (l, eps) = (g.big_l, g.gamma_epsilon);
    let mut feasible = true;
    let mut penalised = |x: f64, penalty: f64| -> f64 {
        let y = gamma(x, penalty, eps);
        if y == penalty && x > 1.0 + eps {
            feasible = false;
        }
        y
    };
    // Resource coverage with the inverted ratio τ/R (MODEL.md §3 "Reading taken").
    let mut resources = 0.0;
    for ((&r, &t), &c) in sums.iter().zip(&ctx.tau).zip(&ctx.consumable) {
        resources += if !c {
            if r > 0.0 {
                1.0
            } else {
                penalised(f64::INFINITY, -l)
            }
        } else if r > 0.0 {
            penalised(t / r, -l)
        } else {
            penalised(f64::INFINITY, -l)
        };
    }
    let snr = if relays.is_empty() {
        0.0
    } else {
        comms::snr(relays, ctx.base_noise, ctx.comms).map_err(|error| GameError::Comms {
            task: ctx.task.id,
            error,
        })?
    };
    let snr_ratio = if snr > 0.0 {
        g.snr_threshold / snr
    } else {
        f64::INFINITY
    };
    let terms = Terms {
        credit: g.alpha1 * follower_credit,
        snr: g.alpha2 * penalised(snr_ratio, -l),
        resources: g.alpha3 * resources,
        deadline: -penalised(max_travel_s / ctx.f_delta_s, l),
        collision: 0.0 - g.alpha5 * g.collision_cost_of(size),
    };
    let total = terms.credit + terms.snr + terms.resources + terms.deadline + terms.collision;
    Ok(Value {
        total,
        terms,
        snr,
        feasible,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gamma_by_hand() {
        // γ_{L,ε}(x) = x when x ≤ 1 + ε, else L.
        assert_eq!(gamma(0.5, 1000.0, 0.0), 0.5);
        assert_eq!(gamma(1.0, 1000.0, 0.0), 1.0);
        assert_eq!(gamma(1.01, 1000.0, 0.0), 1000.0);
        assert_eq!(gamma(1.01, 1000.0, 0.02), 1.01);
        assert_eq!(gamma(2.0, -1000.0, 0.0), -1000.0);
        assert_eq!(gamma(f64::INFINITY, -7.0, 0.0), -7.0);
        // γ_1(x) = min(x, 1).
        assert_eq!(gamma_1(0.25), 0.25);
        assert_eq!(gamma_1(3.0), 1.0);
    }
}

#[cfg(test)]
mod value_tests {
    use super::super::fixtures::*;
    use crate::comms::CommsSettings;

    /// v({U1, U2}) on the fixture (see `fixtures`):
    /// credit α1·C_2 = 0.2·0.5 = 0.1 (the leader's credit is excluded);
    /// SNR of two relays with a = b = u = 1, σ² = 1: prefix {1}: λ = 2 but ρ_2 = 1 < 2, so both
    /// saturate: SNR = (1+1)²/(1+2) = 4/3; term α2·γ_{−L}(0.5/(4/3)) = 0.375;
    /// resources R = [2.5, 1]: γ(2/2.5) + γ(1/1) = 0.8 + 1 = 1.8;
    /// deadline −γ_L(max(3, 4)/10) = −0.4; collision −0·1 = 0. Total 0.1 + 0.375 + 1.8 − 0.4 = 1.875.
    #[test]
    fn value_of_a_covering_coalition_by_hand() {
        let (r, u, t, g, c, ch) = (
            resources(),
            uavs(),
            vec![task()],
            game(),
            CommsSettings::default(),
            channels(),
        );
        let p = problem(&r, &u, &t, &g, &c, &ch);
        let ctx = super::TaskContext::new(&p, &t[0], &[2, 3]).unwrap();
        let v = ctx.value(&[0, 1]).unwrap();
        assert!((v.snr - 4.0 / 3.0).abs() < 1e-12, "{}", v.snr);
        assert!((v.terms.credit - 0.1).abs() < 1e-12);
        assert!((v.terms.snr - 0.375).abs() < 1e-12);
        assert!((v.terms.resources - 1.8).abs() < 1e-12);
        assert!((v.terms.deadline + 0.4).abs() < 1e-12);
        assert_eq!(v.terms.collision, 0.0);
        assert!((v.total - 1.875).abs() < 1e-12);
        assert!(v.feasible);
    }

    /// v({U1}): SNR = 1/(1+1) = 0.5, term γ(0.5/0.5) = 1; resources: 2/1 = 2 > 1 → −L, and
    /// R² = 0 → −L: −2000; deadline −3/10. Total 1 − 2000 − 0.3 = −1999.3, infeasible.
    #[test]
    fn value_of_the_lone_leader_by_hand() {
        let (r, u, t, g, c, ch) = (
            resources(),
            uavs(),
            vec![task()],
            game(),
            CommsSettings::default(),
            channels(),
        );
        let p = problem(&r, &u, &t, &g, &c, &ch);
        let ctx = super::TaskContext::new(&p, &t[0], &[2]).unwrap();
        let v = ctx.value(&[0]).unwrap();
        assert!((v.terms.snr - 1.0).abs() < 1e-12);
        assert!((v.terms.resources + 2000.0).abs() < 1e-12);
        assert!((v.total + 1999.3).abs() < 1e-9);
        assert!(!v.feasible);
    }

    /// The collision term with α5 = 0.1 and the default pairs cost: size 2 → 1 pair → −0.1.
    /// The deadline beyond f_δ: κ = 0.35 makes f_δ = 3.5 s < δ_2 = 4 s → −L.
    /// An SNR under the threshold: SNR_thr = 2 > 4/3 → α2·(−L).
    #[test]
    fn collision_deadline_and_snr_penalties_by_hand() {
        let (r, u, t, c, ch) = (
            resources(),
            uavs(),
            vec![task()],
            CommsSettings::default(),
            channels(),
        );
        let g = super::GameSettings {
            alpha5: 0.1,
            kappa: 0.35,
            snr_threshold: 2.0,
            ..game()
        };
        let p = problem(&r, &u, &t, &g, &c, &ch);
        let ctx = super::TaskContext::new(&p, &t[0], &[2]).unwrap();
        let v = ctx.value(&[0, 1]).unwrap();
        assert!((v.terms.collision + 0.1).abs() < 1e-12);
        assert_eq!(v.terms.deadline, -1000.0);
        assert_eq!(v.terms.snr, -1000.0);
        assert!(!v.feasible);
    }

    /// A non-consumable required type scores 1 when some member has it and −L when none does.
    #[test]
    fn non_consumable_term() {
        let mut r = resources();
        r[1].consumable = false;
        let (u, t, g, c, ch) = (
            uavs(),
            vec![task()],
            game(),
            CommsSettings::default(),
            channels(),
        );
        let p = problem(&r, &u, &t, &g, &c, &ch);
        let ctx = super::TaskContext::new(&p, &t[0], &[2]).unwrap();
        // {U1,U2}: 2/2.5 + 1 (U2 has r2) = 1.8; {U1}: −L (2/1 > 1) + −L (nobody has r2).
        assert!((ctx.value(&[0, 1]).unwrap().terms.resources - 1.8).abs() < 1e-12);
        assert!((ctx.value(&[0]).unwrap().terms.resources + 2000.0).abs() < 1e-12);
    }

    /// v_p(U2, {U1, U2}) = ΔC_2 − α4 δ_2. a_1 = γ1(1/2) + γ1(0/1) = 0.5,
    /// a_2 = γ1(1.5/2) + γ1(1/1) = 1.75, Σ = 2.25, τ_k = 3: ΔC_2 = 3·1.75/2.25 = 7/3;
    /// v_p = 7/3 − 0.01·4 = 2.29333….
    #[test]
    fn follower_utility_by_hand() {
        let (r, u, t, g, c, ch) = (
            resources(),
            uavs(),
            vec![task()],
            game(),
            CommsSettings::default(),
            channels(),
        );
        let p = problem(&r, &u, &t, &g, &c, &ch);
        let ctx = super::TaskContext::new(&p, &t[0], &[2]).unwrap();
        assert!((ctx.effective_contribution(0) - 0.5).abs() < 1e-12);
        assert!((ctx.effective_contribution(1) - 1.75).abs() < 1e-12);
        assert!((ctx.follower_utility(1, &[0, 1]) - (7.0 / 3.0 - 0.04)).abs() < 1e-12);
    }

    /// Merge-and-split on the fixture picks {U1, U2}: U3 holds no required type and is no bidder;
    /// adding U2 raises v from −1999.3 to 1.875.
    #[test]
    fn merge_split_on_the_fixture() {
        let (r, u, t, g, c, ch) = (
            resources(),
            uavs(),
            vec![task()],
            game(),
            CommsSettings::default(),
            channels(),
        );
        let p = problem(&r, &u, &t, &g, &c, &ch);
        let f = super::super::form_coalitions(&p, super::super::Method::MergeSplit).unwrap();
        assert_eq!(f.coalitions.len(), 1);
        assert_eq!(f.coalitions[0].members, vec![1, 2]);
        assert!((f.coalitions[0].value.total - 1.875).abs() < 1e-12);
        assert_eq!(f.negotiation_rounds, 1);
    }
}
