//! The cooperation credit (MODEL.md §7, paper §II-B).
//!
//! `a_i = Σ_{j ∈ J_k} γ_1(contributed_i^j / τ_k^j)`, `ΔC_i = τ_k a_i / Σ_{l ∈ S_k} a_l`,
//! `C̃_i = C_i + ΔC_i` for members, then every credit is rescaled to `[0, C]`; if all `C̃` are
//! equal, every credit is reset to `C`. The paper updates "after completing a task": with
//! `game.credit_on_shortfall = "none"` (the default) outcomes with a shortfall are left out, and
//! a step that completed nothing changes no credit.

use super::{gamma_1, CreditOnShortfall, GameSettings, Outcome};
use crate::model::{ResourceType, Task, UavId};
use std::collections::BTreeMap;

/// One UAV's credit change in an update.
#[derive(Clone, Debug, PartialEq)]
pub struct CreditUpdate {
    /// The UAV.
    pub uav: UavId,
    /// `C_i` before.
    pub before: f64,
    /// `ΔC_i` (0 for non-members).
    pub gain: f64,
    /// `C_i` after normalisation.
    pub after: f64,
}

/// Applies the outcomes of the tasks executed in one step to `credits` (every UAV of the fleet)
/// and returns each UAV's change, by id; empty when no outcome counts (see the module doc).
/// `tasks` must hold each outcome's task.
pub fn update_credits(
    credits: &mut BTreeMap<UavId, f64>,
    outcomes: &[Outcome],
    tasks: &[&Task],
    resources: &[ResourceType],
    game: &GameSettings,
) -> Vec<CreditUpdate> {
    let counted: Vec<&Outcome> = outcomes
        .iter()
        .filter(|o| o.completed() || game.credit_on_shortfall == CreditOnShortfall::Update)
        .collect();
    if counted.is_empty() {
        return Vec::new();
    }
    let initial_credit = game.initial_credit;
    let mut gain: BTreeMap<UavId, f64> = BTreeMap::new();
    for o in counted {
        let Some(task) = tasks.iter().find(|t| t.id == o.task) else {
            continue;
        };
        let a: Vec<f64> = o
            .contributed
            .iter()
            .map(|c| {
                task.required_types()
                    .map(|j| {
                        if resources[j].consumable {
                            gamma_1(c[j] / task.requirement[j])
                        } else if c[j] > 0.0 {
                            1.0
                        } else {
                            0.0
                        }
                    })
                    .sum()
            })
            .collect();
        let total: f64 = a.iter().sum();
        for (m, &uav) in o.members.iter().enumerate() {
            let g = if total > 0.0 {
                o.task_value * a[m] / total
            } else {
                0.0
            };
            *gain.entry(uav).or_default() += g;
        }
    }
    let tilde: BTreeMap<UavId, f64> = credits
        .iter()
        .map(|(&u, &c)| (u, c + gain.get(&u).copied().unwrap_or(0.0)))
        .collect();
    let min = tilde.values().copied().fold(f64::INFINITY, f64::min);
    let max = tilde.values().copied().fold(f64::NEG_INFINITY, f64::max);
    let mut changes = Vec::with_capacity(credits.len());
    for (&u, c) in credits.iter_mut() {
        let before = *c;
        let t = tilde[&u];
        *c = if max > min {
            (initial_credit * (t - min) / (max - min)).clamp(0.0, initial_credit)
        } else {
            initial_credit
        };
        changes.push(CreditUpdate {
            uav: u,
            before,
            gain: gain.get(&u).copied().unwrap_or(0.0),
            after: *c,
        });
    }
    changes
}

#[cfg(test)]
mod tests {
    use super::super::execute;
    use super::super::fixtures::*;
    use super::*;
    use crate::model::Behaviour;

    const A: super::super::Attempt = super::super::Attempt {
        seed: 1,
        attempt: 0,
    };

    /// Fixture task τ = [2, 1] (τ_k = 3), members U1 (r = [1, 0]) and U2 (r = [1.5, 1]), all
    /// cooperative, credits all 1 for U1, U2, U3:
    /// a_1 = 0.5, a_2 = 1.75 (see `follower_utility_by_hand`), ΔC_1 = 3·0.5/2.25 = 2/3,
    /// ΔC_2 = 7/3, ΔC_3 = 0. C̃ = [5/3, 10/3, 1]; min 1, max 10/3, C = 1:
    /// C_1 = (2/3)/(7/3) = 2/7, C_2 = 1, C_3 = 0.
    #[test]
    fn credit_update_by_hand() {
        let (r, u, t) = (resources(), uavs(), task());
        let o = execute(&t, &[&u[0], &u[1]], &r, A);
        let mut credits: BTreeMap<UavId, f64> =
            [(UavId(1), 1.0), (UavId(2), 1.0), (UavId(3), 1.0)].into();
        let ch = update_credits(&mut credits, &[o], &[&t], &r, &update());
        assert!((ch[0].gain - 2.0 / 3.0).abs() < 1e-12);
        assert!((ch[1].gain - 7.0 / 3.0).abs() < 1e-12);
        assert_eq!(ch[2].gain, 0.0);
        assert!((credits[&1] - 2.0 / 7.0).abs() < 1e-12);
        assert!((credits[&2] - 1.0).abs() < 1e-12);
        assert_eq!(credits[&3], 0.0);
    }

    /// A selfish U2 with q = 1 contributes nothing: a_2 = 0, so ΔC_1 = 3·0.5/0.5 = 3, ΔC_2 = 0.
    /// C̃ = [4, 1, 1] → C = [1, 0, 0].
    #[test]
    fn selfish_member_earns_nothing() {
        let (r, mut u, t) = (resources(), uavs(), task());
        u[1].behaviour = Behaviour::selfish(1.0);
        let o = execute(&t, &[&u[0], &u[1]], &r, A);
        let mut credits: BTreeMap<UavId, f64> =
            [(UavId(1), 1.0), (UavId(2), 1.0), (UavId(3), 1.0)].into();
        let ch = update_credits(&mut credits, &[o], &[&t], &r, &update());
        assert!((ch[0].gain - 3.0).abs() < 1e-12);
        assert_eq!(ch[1].gain, 0.0);
        assert_eq!(
            credits.values().copied().collect::<Vec<_>>(),
            vec![1.0, 0.0, 0.0]
        );
    }

    /// Every credit counts shortfalls, as `credit_on_shortfall = "update"` says.
    fn update() -> GameSettings {
        GameSettings {
            credit_on_shortfall: CreditOnShortfall::Update,
            ..Default::default()
        }
    }

    /// All C̃ equal (nothing gained: the coalition's only required type is one nobody holds)
    /// → every credit resets to C = 1.
    #[test]
    fn all_equal_credits_reset() {
        let (r, u, mut t) = (resources(), uavs(), task());
        t.requirement = vec![0.0, 1.0];
        let o = execute(&t, &[&u[2]], &r, A);
        let mut credits: BTreeMap<UavId, f64> =
            [(UavId(1), 0.3), (UavId(2), 0.3), (UavId(3), 0.3)].into();
        update_credits(&mut credits, &[o], &[&t], &r, &update());
        assert_eq!(
            credits.values().copied().collect::<Vec<_>>(),
            vec![1.0, 1.0, 1.0]
        );
    }

    /// With the default `credit_on_shortfall = "none"`, a shortfall changes no credit: a selfish
    /// U2 with q = 1 leaves r2 short; with `"update"` U1 would get all of τ_k.
    #[test]
    fn shortfall_changes_no_credit_by_default() {
        let (r, mut u, t) = (resources(), uavs(), task());
        u[1].behaviour = Behaviour::selfish(1.0);
        let o = execute(&t, &[&u[0], &u[1]], &r, A);
        assert!(!o.completed());
        let mut credits: BTreeMap<UavId, f64> =
            [(UavId(1), 0.4), (UavId(2), 1.0), (UavId(3), 0.7)].into();
        let before = credits.clone();
        let ch = update_credits(
            &mut credits,
            std::slice::from_ref(&o),
            &[&t],
            &r,
            &GameSettings::default(),
        );
        assert!(ch.is_empty());
        assert_eq!(credits, before);
        let ch = update_credits(&mut credits, &[o], &[&t], &r, &update());
        assert!((ch[0].gain - 3.0).abs() < 1e-12);
    }
}
