//! The coalition value `v(S_k)` (MODEL.md §3, paper eq. LeaderUtility) and the γ functions.
//!
//! A [`TaskContext`] holds, for one task, everything a value evaluation needs about the leader and
//! its bidders (credits, travel times, resource amounts of the required types, relay channels),
//! laid out flat, with each sum's terms on an exact [`Grid`] and the relays reduced once, so that
//! merge-and-split can evaluate `v(S ∪ {u})` and `v(S \ T)` through an [`Accumulator`] in
//! `O(|J_k|)` each (plus the SNR's saturated prefix; see `relay_snr`), bit for bit equal to
//! [`TaskContext::value`] from scratch.

use super::exact_sum::Grid;
use super::relay_snr::RelayTable;
use super::{Accumulator, GameError, GameSettings, Problem};
use crate::comms::{CommsSettings, Relay, SolverKind};
use crate::model::{ResourceType, Task, Uav, UavId};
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
    /// Which of its two links are clear (MODEL.md §8b; both in a world without obstacles).
    pub sight: crate::comms::Sight,
}

/// `a_i = Σ_{j ∈ J_k} γ_1(r^j / τ^j)` over the required types (non-consumable: 1 if held), with
/// `held`, `tau` and `consumable` in the order of `J_k` (MODEL.md §5 and §7).
fn contribution(held: impl Iterator<Item = f64>, tau: &[f64], consumable: &[bool]) -> f64 {
    held.zip(tau)
        .zip(consumable)
        .map(|((r, &t), &c)| {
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

/// What `task`'s leader pays `uav` for serving with it alone: `(ΔC_i, share)` with
/// `share = a_i / (a_leader + a_i)` and `ΔC_i = τ_k · share` (MODEL.md §7a with `S = {leader,
/// i}`, each contributing all it holds; `(0, 0)` when neither holds a required type). More
/// members only lower it: the most a proposal can pay, its terms as a follower sees them.
pub fn pair_terms(task: &Task, leader: &Uav, uav: &Uav, resources: &[ResourceType]) -> (f64, f64) {
    let required: Vec<usize> = task.required_types().collect();
    let tau: Vec<f64> = required.iter().map(|&j| task.requirement[j]).collect();
    let consumable: Vec<bool> = required.iter().map(|&j| resources[j].consumable).collect();
    let a = |u: &Uav| contribution(required.iter().map(|&j| u.resources[j]), &tau, &consumable);
    let (mine, leaders) = (a(uav), a(leader));
    if mine + leaders <= 0.0 {
        return (0.0, 0.0);
    }
    let share = mine / (mine + leaders);
    (task.value(resources) * share, share)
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
    /// The candidates' UAVs as the problem gives them (same order as `candidates`): what an
    /// allocator outside the game (Python's `covey.Uav`) is shown.
    pub uavs: Vec<&'a Uav>,
    /// The problem's resource types (indices of `Uav::resources` and `Task::requirement`).
    pub resources: &'a [ResourceType],
    /// Every task negotiated together, this one among them (what an allocator outside the game,
    /// `covey.Task.open_tasks`, is shown).
    pub tasks: &'a [Task],
    /// When the negotiation happens ([`super::Problem::time_s`]).
    pub time_s: f64,
    /// What the leader plans with of candidate `i` for required type `j`, row-major
    /// (`i · |J| + j`): `t̂_i r_i^j` for a consumable and `t̂_i` for a held capability (0 if not
    /// held), with `t̂_i = 1` unless `trust = "expect"` (MODEL.md §7c).
    amounts: Vec<f64>,
    /// `r_i^j` as held, laid out as `amounts`.
    held: Vec<f64>,
    /// `f_δ(ρ) = κ ρ / v̄`.
    pub f_delta_s: f64,
    /// For each required type: the grid its sums are exact on.
    pub(super) grids: Vec<Grid>,
    /// `r_i^j` on the grid of type `j`, laid out as `amounts`.
    pub(super) fixed_amounts: Vec<i128>,
    /// The grid of the followers' credit sum.
    pub(super) credit_grid: Grid,
    /// `C_i` on `credit_grid`.
    pub(super) fixed_credits: Vec<i128>,
    /// For each required type: sums below this (on its grid) are short of `τ^j / (1 + ε)` by a
    /// margin no rounding closes, so the term is `−L` without dividing (0 for non-consumables).
    pub(super) short_below: Vec<i128>,
    /// The reduced relays (the exact solver; `None` with `socp`, which solves each set anew).
    pub(super) relay_table: Option<RelayTable>,
    pub(super) game: &'a GameSettings,
    pub(super) comms: &'a CommsSettings,
    pub(super) base_noise: f64,
    pub(super) stop: Option<super::StopCheck<'a>>,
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
            uavs: Vec::with_capacity(ids.len() + 1),
            resources: problem.resources,
            tasks: problem.tasks,
            time_s: problem.time_s,
            amounts: Vec::new(),
            held: Vec::new(),
            f_delta_s: problem.f_delta_s(),
            grids: Vec::new(),
            fixed_amounts: Vec::new(),
            credit_grid: Grid::fitted([]),
            fixed_credits: Vec::new(),
            short_below: Vec::new(),
            relay_table: None,
            game: problem.game,
            comms: problem.comms,
            base_noise: problem.base.noise,
            stop: problem.stop,
        };
        let members: Vec<UavId> = std::iter::once(task.leader).chain(ids).collect();
        let at = problem.uav_indices(members.iter().copied())?;
        let unobserved = problem.unobserved_share();
        for (&id, &k) in members.iter().zip(&at) {
            let uav = &problem.uavs[k];
            let distance_m = uav.position.distance(task.position);
            ctx.candidates.push(Candidate {
                id,
                credit: uav.credit,
                travel_s: distance_m / uav.speed_mps,
                distance_m,
                relay: problem.relay(task, uav),
                sight: problem.channels.sight_of(task.id, id),
            });
            ctx.uavs.push(uav);
            let share = problem.planned_share(uav, unobserved);
            for &j in &ctx.required {
                let r = uav.resources[j];
                ctx.held.push(r);
                ctx.amounts
                    .push(match (problem.resources[j].consumable, r > 0.0) {
                        (true, _) => share * r,
                        (false, true) => share,
                        (false, false) => 0.0,
                    });
            }
            let held = ctx.required.iter().map(|&j| uav.resources[j]);
            if !(uav.credit.is_finite() && uav.credit >= 0.0)
                || held.into_iter().any(|r| !(r.is_finite() && r >= 0.0))
            {
                return Err(GameError::BadTask {
                    task: task.id,
                    reason: format!(
                        "UAV {id}: credit and resource amounts must be finite numbers ≥ 0"
                    ),
                });
            }
        }
        ctx.fit_grids();
        Ok(ctx)
    }

    /// Fits every sum's grid to the candidates and puts their terms on it.
    fn fit_grids(&mut self) {
        let types = self.required.len();
        self.grids = (0..types)
            .map(|j| Grid::fitted((0..self.len()).map(|i| self.amounts(i)[j])))
            .collect();
        self.fixed_amounts = (0..self.len())
            .flat_map(|i| (0..types).map(move |j| (i, j)))
            .map(|(i, j)| self.grids[j].fix(self.amounts(i)[j]))
            .collect();
        let eps = self.game.gamma_epsilon;
        self.short_below = (0..types)
            .map(|j| {
                let lower = self.tau[j] / (1.0 + eps) * (1.0 - 2f64.powi(-30));
                if self.consumable[j] && lower.is_finite() && lower > 0.0 {
                    self.grids[j].fix(lower)
                } else {
                    0
                }
            })
            .collect();
        self.credit_grid = Grid::fitted(self.candidates.iter().skip(1).map(|c| c.credit));
        self.fixed_credits = self
            .candidates
            .iter()
            .map(|c| self.credit_grid.fix(c.credit))
            .collect();
        self.relay_table = (self.comms.solver == SolverKind::Exact)
            .then(|| RelayTable::new(self.candidates.iter().map(|c| &c.relay), self.base_noise));
    }

    /// `r_i^j` of candidate `i` on the grids, for the required types.
    pub(super) fn fixed_amounts(&self, i: usize) -> &[i128] {
        let n = self.required.len();
        &self.fixed_amounts[i * n..(i + 1) * n]
    }

    /// Number of candidates (leader included).
    pub fn len(&self) -> usize {
        self.candidates.len()
    }

    /// Whether there is no bidder besides the leader.
    pub fn is_empty(&self) -> bool {
        self.candidates.len() <= 1
    }

    /// What the leader plans with of candidate `i` for the required types: `r_i^j` for a
    /// consumable and 1 for a held capability (0 if not), times `t̂_i` with `trust = "expect"`
    /// (MODEL.md §7c). A capability is present when these sum to at least 0.5.
    pub fn amounts(&self, i: usize) -> &[f64] {
        let n = self.required.len();
        &self.amounts[i * n..(i + 1) * n]
    }

    /// `r_i^j` of candidate `i` for the required types, as it holds them.
    pub fn held(&self, i: usize) -> &[f64] {
        let n = self.required.len();
        &self.held[i * n..(i + 1) * n]
    }

    /// Whether a capability (required type at position `j` of `J_k`) is present in a coalition
    /// whose planned amounts sum to `s` on its grid.
    pub(super) fn present(&self, j: usize, s: i128) -> bool {
        s > 0 && self.grids[j].float(s) >= crate::model::CAPABILITY_PRESENT * (1.0 - 1e-12)
    }

    /// The game settings in force.
    pub fn game(&self) -> &GameSettings {
        self.game
    }

    /// `Err(GameError::Stopped)` once the problem's [`super::StopCheck`] says stop: allocators
    /// ask it before every move.
    pub fn check_stop(&self) -> Result<(), GameError> {
        self.stop.map_or(Ok(()), super::StopCheck::check)
    }

    /// `v(S)` for the candidate indices `members` (which must contain 0, the leader), from
    /// scratch. A function of the set: the order of `members` cannot change a bit of it.
    pub fn value(&self, members: &[usize]) -> Result<Value, GameError> {
        Accumulator::of(self, members).value(self)
    }

    /// Whether the members' resources cover the task (every `j ∈ J_k`: `R^j ≥ τ^j`, or someone
    /// has it for a non-consumable).
    pub fn covers(&self, members: &[usize]) -> bool {
        Accumulator::of(self, members).covers(self)
    }

    /// `a_i = Σ_{j ∈ J_k} γ_1(r_i^j / τ^j)` for candidate `i` if it contributed all it has
    /// (non-consumable: 1 if it has the type) — MODEL.md §5 and §7.
    pub fn effective_contribution(&self, i: usize) -> f64 {
        contribution(self.held(i).iter().copied(), &self.tau, &self.consumable)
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

    /// [`TaskContext::follower_utility`] of each of `members`, in order, with the total
    /// contribution summed once: the same bits, in O(|S|) for all of them.
    pub fn follower_utilities(&self, members: &[usize]) -> Vec<f64> {
        let total: f64 = members
            .iter()
            .map(|&m| self.effective_contribution(m))
            .sum();
        members
            .iter()
            .map(|&i| {
                let delta_c = if total > 0.0 {
                    self.task_value * self.effective_contribution(i) / total
                } else {
                    0.0
                };
                delta_c - self.game.alpha4 * self.candidates[i].travel_s
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[allow(unused_imports)]
    use crate::model::{TaskId, UavId};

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
        let ctx =
            super::TaskContext::new(&p, &t[0], &[crate::model::UavId(2), crate::model::UavId(3)])
                .unwrap();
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
        let ctx = super::TaskContext::new(&p, &t[0], &[crate::model::UavId(2)]).unwrap();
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
        let ctx = super::TaskContext::new(&p, &t[0], &[crate::model::UavId(2)]).unwrap();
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
        let ctx = super::TaskContext::new(&p, &t[0], &[crate::model::UavId(2)]).unwrap();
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
        let ctx = super::TaskContext::new(&p, &t[0], &[crate::model::UavId(2)]).unwrap();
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
