//! Trust (MODEL.md §7b, covey extension): evidence of what each member delivered against what it
//! committed. After every execution, completed or short, each member that committed a positive
//! amount of at least one required type observes its delivered share
//! `o_i = mean_j contributed_i^j / committed_i^j` (a capability: 1 or 0) and an evidence weight
//! `w_i`: 0 when the task fell short on a type where it held back and the full delivery of the
//! members who held back there would have met that type (the shortfall was theirs), `o_i`
//! otherwise. Its evidence becomes
//! `s ← λ s + w`, `f ← λ f + (1 − w)`, `d ← λ d + o`. Every member's execution count grows.

use super::Outcome;
use crate::model::{ResourceType, Trust, UavId};
use serde::Serialize;
use std::collections::BTreeMap;

/// The fleet's pooled delivered share `(Σ_i d_i + a₀) / (Σ_i (s_i + f_i) + a₀ + b₀)` under the
/// prior `[a₀, b₀]`, summed in id order (MODEL.md §7c): what a leader plans a never-observed
/// member to deliver. A fleet whose members always delivered pools to exactly 1 under the
/// default prior `[1, 0]`.
pub fn pooled_share(prior: [f64; 2], fleet: impl IntoIterator<Item = (UavId, Trust)>) -> f64 {
    let mut ev: Vec<(UavId, f64, f64)> = fleet
        .into_iter()
        .map(|(u, t)| (u, t.d, t.evidence()))
        .collect();
    if !ev.is_sorted_by_key(|e| e.0) {
        ev.sort_unstable_by_key(|e| e.0);
    }
    let (d, e) = ev.iter().fold((0.0, 0.0), |(d, e), x| (d + x.1, e + x.2));
    let [a, b] = prior;
    ((d + a) / (e + a + b)).clamp(0.0, 1.0)
}

/// One member's trust change after an execution.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct TrustUpdate {
    /// The member.
    pub uav: UavId,
    /// `o_i`: the share of its commitment it delivered.
    pub delivered: f64,
    /// `w_i`: the evidence weight (`o_i`, or 0 when the shortfall was its).
    pub weight: f64,
    /// Whether the task fell short on a type its full delivery would have met.
    pub blamed: bool,
    /// The evidence before.
    pub before: Trust,
    /// The evidence after.
    pub after: Trust,
}

/// `o_i` of member `m` of `outcome`: the mean over the required types it committed a positive
/// amount of, of contributed / committed (a capability: 1 if it used it, else 0). `None` when it
/// committed nothing required.
pub fn delivered_share(outcome: &Outcome, m: usize, resources: &[ResourceType]) -> Option<f64> {
    let (mut sum, mut n) = (0.0, 0usize);
    for (j, r) in resources.iter().enumerate() {
        let committed = outcome.committed[m][j];
        if outcome.requirement[j] > 0.0 && committed > 0.0 {
            sum += if r.consumable {
                (outcome.contributed[m][j] / committed).clamp(0.0, 1.0)
            } else if outcome.contributed[m][j] > 0.0 {
                1.0
            } else {
                0.0
            };
            n += 1;
        }
    }
    (n > 0).then(|| sum / n as f64)
}

/// Whether member `m` caused a shortfall of `outcome` (MODEL.md §7b): a type `j` fell short on
/// which it contributed less than it committed, and the members who held back on `j` (itself
/// among them) would together have met it by delivering in full
/// (`Σ_l contributed_l^j + Σ_{l held back} (committed_l^j − contributed_l^j) ≥ τ^j`). A lone
/// withholder is the case of one; two who shield each other are both blamed. A capability: it
/// withheld one it committed.
pub fn caused_shortfall(outcome: &Outcome, m: usize, resources: &[ResourceType]) -> bool {
    outcome.shortfall.iter().any(|&j| {
        let held_back = |l: usize| outcome.committed[l][j] - outcome.contributed[l][j];
        if held_back(m) <= 0.0 {
            return false;
        }
        if !resources[j].consumable {
            return outcome.committed[m][j] > 0.0;
        }
        let total: f64 = outcome.contributed.iter().map(|c| c[j]).sum();
        let withheld: f64 = (0..outcome.members.len())
            .map(held_back)
            .filter(|&h| h > 0.0)
            .sum();
        total + withheld >= outcome.requirement[j]
    })
}

/// Applies the executions of one step to `trust` (every UAV of the fleet; members not in it
/// start from no evidence) and returns the changes of the members that committed something, in
/// outcome and member order. Every member's execution count grows by one.
pub fn update_trust(
    trust: &mut BTreeMap<UavId, Trust>,
    outcomes: &[Outcome],
    resources: &[ResourceType],
    forgetting: f64,
) -> Vec<TrustUpdate> {
    let mut changes = Vec::new();
    for o in outcomes {
        for (m, &uav) in o.members.iter().enumerate() {
            let entry = trust.entry(uav).or_default();
            let before = *entry;
            *entry = match delivered_share(o, m, resources) {
                Some(delivered) => {
                    let blamed = caused_shortfall(o, m, resources);
                    let weight = if blamed { 0.0 } else { delivered };
                    let after = before.observed(delivered, weight, forgetting).executed();
                    changes.push(TrustUpdate {
                        uav,
                        delivered,
                        weight,
                        blamed,
                        before,
                        after,
                    });
                    after
                }
                None => before.executed(),
            };
        }
    }
    changes
}

#[cfg(test)]
mod tests {
    use super::super::fixtures::*;
    use super::super::{execute, GameSettings};
    use super::*;
    use crate::model::{Behaviour, TaskId};

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-12
    }

    const A: super::super::Attempt = super::super::Attempt {
        seed: 1,
        attempt: 0,
    };
    const PRIOR: [f64; 2] = [1.0, 1.0];

    /// Never observed: 0.5 under Beta(1, 1). One promise kept: 2/3. One broken: 1/3.
    #[test]
    fn one_task_moves_trust_from_a_half() {
        assert_eq!(Trust::default().value(PRIOR), 0.5);
        let kept = Trust::default().observed(1.0, 1.0, 1.0);
        assert!(close(kept.value(PRIOR), 2.0 / 3.0));
        let broken = Trust::default().observed(0.0, 0.0, 1.0);
        assert!(close(broken.value(PRIOR), 1.0 / 3.0));
    }

    /// Fixture task τ = [2, 1], both consumable. A selfish U2 with q = 0.5 commits [1.5, 1]
    /// and contributes [0.75, 0.5]: r1 totals 1.75 < 2 and its full delivery 2.5 would have met
    /// it, so the shortfall is its: o = 0.5, w = 0, s = 0, f = 1, d = 0.5, t = 1/3, and
    /// t̂ = d / (s + f) = 0.5. U1 delivered all it committed: o = w = 1.
    #[test]
    fn a_broken_promise_that_caused_the_shortfall_is_a_full_failure() {
        let (r, mut u, t) = (resources(), uavs(), task());
        u[1].behaviour = Behaviour::selfish(0.5);
        let o = execute(&t, &[&u[0], &u[1]], &r, A);
        let mut trust = BTreeMap::new();
        let ch = update_trust(&mut trust, &[o], &r, 1.0);
        assert_eq!(ch.len(), 2);
        assert!(close(ch[0].delivered, 1.0) && close(ch[0].weight, 1.0) && !ch[0].blamed);
        assert!(close(ch[1].delivered, 0.5) && close(ch[1].weight, 0.0) && ch[1].blamed);
        let t2 = trust[&2];
        assert!(close(t2.s, 0.0) && close(t2.f, 1.0) && close(t2.d, 0.5));
        assert!(close(t2.value(PRIOR), 1.0 / 3.0));
        assert_eq!(t2.expected(), Some(0.5));
        assert_eq!(Trust::default().expected(), None, "never observed");
        assert_eq!((t2.executions, trust[&1].executions), (1, 1));
    }

    /// τ = [3, 2]: even U2's full delivery (r1: 1 + 1.5 = 2.5 < 3; r2: 1 < 2) would not have
    /// met either type, so it is not blamed in full: w = o = 0.5, t stays 0.5.
    #[test]
    fn a_withholder_whose_full_delivery_would_not_have_met_the_type_is_not_blamed_in_full() {
        let (r, mut u, mut t) = (resources(), uavs(), task());
        t.requirement = vec![3.0, 2.0];
        u[1].behaviour = Behaviour::selfish(0.5);
        let o = execute(&t, &[&u[0], &u[1]], &r, A);
        assert_eq!(o.shortfall, vec![0, 1]);
        let mut trust = BTreeMap::new();
        let ch = update_trust(&mut trust, &[o], &r, 1.0);
        assert!(!ch[1].blamed && close(ch[1].weight, 0.5));
        assert!(close(trust[&2].s, 0.5) && close(trust[&2].f, 0.5));
        assert!(close(trust[&2].value(PRIOR), 0.5));
    }

    /// Two withholders who shield each other (MODEL.md §7b). τ = [3.4, 0]: cooperative U1 holds
    /// r1 = 1, selfish U2 (q = 0.5) 1.5, selfish U4 (q = 0.5) 1.5. Contributions 1 + 0.75 +
    /// 0.75 = 2.5 < 3.4. U2's full delivery alone would give 3.25 < 3.4, and so would U4's:
    /// neither is blamed alone. Together they held back 1.5, and 2.5 + 1.5 = 4 ≥ 3.4: both are
    /// blamed (w = 0, s = 0, f = 1, trust 1/3); U1 delivered in full (w = 1).
    #[test]
    fn withholders_who_would_together_have_met_the_type_are_each_blamed() {
        let (r, mut u, mut t) = (resources(), uavs(), task());
        t.requirement = vec![3.4, 0.0];
        u[1].behaviour = Behaviour::selfish(0.5);
        let mut u4 = uav(4, [0.0, 0.0, 60.0], [1.5, 0.0], 1.0);
        u4.behaviour = Behaviour::selfish(0.5);
        let o = execute(&t, &[&u[0], &u[1], &u4], &r, A);
        assert_eq!(o.shortfall, vec![0]);
        let total: f64 = o.contributed.iter().map(|c| c[0]).sum();
        assert!(close(total, 2.5));
        for m in [1, 2] {
            let alone = total + o.committed[m][0] - o.contributed[m][0];
            assert!(
                close(alone, 3.25) && alone < 3.4,
                "one alone would not have met it"
            );
        }
        let mut trust = BTreeMap::new();
        let ch = update_trust(&mut trust, &[o], &r, 1.0);
        assert_eq!(ch.iter().map(|c| c.uav).collect::<Vec<_>>(), [1, 2, 4]);
        assert!(!ch[0].blamed && close(ch[0].weight, 1.0));
        for c in &ch[1..] {
            assert!(
                c.blamed && close(c.delivered, 0.5) && close(c.weight, 0.0),
                "{c:?}"
            );
            assert!(close(c.after.value(PRIOR), 1.0 / 3.0));
        }
        // Had they together still fallen short (τ = 4.2 > 4), neither would be blamed in full.
        t.requirement = vec![4.2, 0.0];
        let o = execute(&t, &[&u[0], &u[1], &u4], &r, A);
        let ch = update_trust(&mut BTreeMap::new(), &[o], &r, 1.0);
        assert!(ch.iter().all(|c| !c.blamed));
        assert!(close(ch[1].weight, 0.5) && close(ch[2].weight, 0.5));
    }

    /// Redemption on probation (MODEL.md §7b), by hand with λ = 0.9 and the default
    /// trust_min 0.55: a UAV that withholds 10 % is blamed once (s = 0, f = 1, t = 1/3) and
    /// filtered; on probation it is planned at nothing, so its 10 % cannot sink a task and each
    /// task it joins is absorbed (w = o = 0.9): s 0.9, f 1.0, t = 1.9/3.9 = 0.487; then s 1.71,
    /// f 1.0, t = 2.71/4.71 = 0.575: trusted again after two tasks, and planned at t̂ = 0.9.
    #[test]
    fn a_uav_that_withholds_ten_percent_earns_its_way_back_on_probation() {
        let g = GameSettings::default();
        assert!(g.trust_probation && g.trust_min == 0.55);
        let blamed = Trust::default().observed(0.9, 0.0, 0.9);
        assert!(!g.trusted(blamed));
        assert_eq!(
            g.planned_share(blamed, 1.0),
            0.0,
            "on probation: planned at nothing"
        );
        let once = blamed.observed(0.9, 0.9, 0.9);
        assert!(close(once.s, 0.9) && close(once.f, 1.0));
        assert!(close(g.trust_of(once), 1.9 / 3.9) && !g.trusted(once));
        let twice = once.observed(0.9, 0.9, 0.9);
        assert!(close(g.trust_of(twice), 2.71 / 4.71) && g.trusted(twice));
        assert!(
            close(g.planned_share(twice, 1.0), 0.9),
            "planned at what it delivers"
        );
        // Without probation the filtered UAV is not a bidder at all, so nothing would come.
        let strict = GameSettings {
            trust_probation: false,
            ..g.clone()
        };
        assert!(!strict.trusted(blamed));
        // An attacker that delivers nothing stays under trust_min on probation.
        let attacker = (0..10).fold(blamed, |t, _| t.observed(0.0, 0.0, 0.9));
        assert!(!g.trusted(attacker));
    }

    /// A hand-worked sequence with λ = 0.9: kept, broken (blamed), kept.
    /// s: 1 → 0.9 → 1.81; f: 0 → 1 → 0.9; d: 1 → 0.9 → 1.81; t = 2.81/4.71.
    #[test]
    fn forgetting_discounts_old_evidence_by_hand() {
        let t = Trust::default()
            .observed(1.0, 1.0, 0.9)
            .observed(0.0, 0.0, 0.9)
            .observed(1.0, 1.0, 0.9);
        assert!(close(t.s, 1.81) && close(t.f, 0.9) && close(t.d, 1.81));
        assert!(close(t.value(PRIOR), 2.81 / 4.71));
        // Without forgetting, one kept promise balances one broken one.
        let no_forgetting = Trust::default()
            .observed(0.0, 0.0, 1.0)
            .observed(1.0, 1.0, 1.0);
        assert!(close(no_forgetting.value(PRIOR), 0.5));
        // With λ = 0.9, a long run of kept promises tends to (1 + 10)/(2 + 10) = 11/12.
        let long = (0..400).fold(Trust::default(), |t, _| t.observed(1.0, 1.0, 0.9));
        assert!((long.value(PRIOR) - 11.0 / 12.0).abs() < 1e-9);
        let g = GameSettings::default();
        assert!(close(g.trust_ceiling(), 11.0 / 12.0));
    }

    /// A UAV never observed is never filtered, whatever `trust_min`; once its evidence reaches
    /// `trust_min_evidence` it is judged.
    #[test]
    fn an_unobserved_uav_is_never_filtered() {
        let g = GameSettings {
            trust: super::super::TrustMode::Filter,
            trust_min: 0.6,
            ..GameSettings::default()
        };
        assert!(g.check().is_empty());
        assert!(
            g.trusted(Trust::default()),
            "unobserved: 0.5 < 0.6 yet trusted"
        );
        let broken = Trust::default().observed(0.0, 0.0, 0.9);
        assert!(!g.trusted(broken));
        let patient = GameSettings {
            trust_min_evidence: 2.0,
            ..g.clone()
        };
        assert!(patient.trusted(broken), "evidence 1 < 2: not yet observed");
        assert!(
            !patient.trusted(broken.observed(0.0, 0.0, 1.0)),
            "evidence 1 + 1 ≥ 2"
        );
    }

    /// U2 holds the capability r2 and withholds everything (q = 1): r2 falls short and U2 is
    /// blamed, o = mean(0/1.5, 0) = 0. With q = 0.5 it withholds the capability in about half
    /// the attempts, the same ones every time.
    #[test]
    fn a_withheld_capability_is_evidence() {
        let (mut r, mut u, t) = (resources(), uavs(), task());
        r[1].consumable = false;
        u[1].behaviour = Behaviour::selfish(1.0);
        let o = execute(&t, &[&u[0], &u[1]], &r, A);
        assert_eq!(o.shortfall, vec![0, 1]);
        let mut trust = BTreeMap::new();
        let ch = update_trust(&mut trust, &[o], &r, 1.0);
        assert_eq!(ch[1].uav, 2);
        assert!(close(ch[1].delivered, 0.0) && ch[1].blamed);
        // q = 0.5: the capability alone (U1 holds r1 = 2 so r1 is met).
        u[0].resources = vec![2.0, 0.0];
        u[1].behaviour = Behaviour::selfish(0.5);
        u[1].resources = vec![0.0, 1.0];
        let withheld = |attempt: u64| {
            let a = super::super::Attempt { seed: 7, attempt };
            let o = execute(&t, &[&u[0], &u[1]], &r, a);
            o.contributed[1][1] == 0.0
        };
        let n = (0..2000).filter(|&a| withheld(a)).count();
        assert!((900..1100).contains(&n), "withheld {n} of 2000");
        assert!((0..50).all(|a| withheld(a) == withheld(a)));
        let o = execute(&t, &[&u[0], &u[1]], &r, A);
        let mut trust = BTreeMap::new();
        let ch = update_trust(&mut trust, &[o.clone()], &r, 1.0);
        let expect = if o.contributed[1][1] > 0.0 { 1.0 } else { 0.0 };
        assert!(close(ch[1].delivered, expect));
        assert_eq!(ch[1].blamed, expect == 0.0);
    }

    /// An on-off attacker (m = 2) delivers in full in its first two executions, then withholds.
    #[test]
    fn an_on_off_attacker_defects_after_its_cooperative_executions() {
        let (r, mut u, t) = (resources(), uavs(), task());
        u[1].behaviour = Behaviour::Selfish {
            withholding: 1.0,
            defect_after_tasks: 2,
        };
        let mut trust = BTreeMap::new();
        let mut delivered = Vec::new();
        for _ in 0..4 {
            u[1].trust = trust.get(&2).copied().unwrap_or_default();
            let o = execute(&t, &[&u[0], &u[1]], &r, A);
            let ch = update_trust(&mut trust, &[o], &r, 0.9);
            delivered.push(ch[1].delivered);
        }
        assert_eq!(delivered, [1.0, 1.0, 0.0, 0.0]);
        assert_eq!(trust[&2].executions, 4);
    }

    /// With `expect`, the leader plans with t̂: U2 (s = 0, f = 1, d = 0.5: t̂ = 0.5) brings
    /// [0.75, 0.5], so {U1, U2} no longer covers r2 (0.5 < 1); with `filter` it does.
    #[test]
    fn expect_plans_with_the_expected_delivery() {
        let (r, mut u, t, c, ch) = (
            resources(),
            uavs(),
            vec![task()],
            CommsSettings::default(),
            channels(),
        );
        u[1].trust = Trust {
            s: 0.0,
            f: 1.0,
            d: 0.5,
            executions: 1,
        };
        let covers = |mode| {
            let g = GameSettings {
                trust: mode,
                trust_min: 0.3,
                ..game()
            };
            let p = problem(&r, &u, &t, &g, &c, &ch);
            let ctx = super::super::TaskContext::new(&p, &t[0], &[UavId(2)]).unwrap();
            (ctx.covers(&[0, 1]), ctx.amounts(1).to_vec())
        };
        let (yes, held) = covers(super::super::TrustMode::Filter);
        assert!(yes && held == [1.5, 1.0]);
        let (no, planned) = covers(super::super::TrustMode::Expect);
        assert!(!no);
        assert!(close(planned[0], 0.75) && close(planned[1], 0.5));
    }

    use super::super::{form_coalitions, Method, NegotiationEvent};
    use crate::comms::CommsSettings;
    use crate::model::Uav;

    /// The fixture fleet plus U4 at 20 m holding [1, 1]; U1 (the detector) has withheld once.
    fn fleet(u2_trust: Trust, u4_at: [f64; 3]) -> Vec<Uav> {
        let mut u = uavs();
        u[0].trust = Trust::new(0.0, 1.0);
        u[1].trust = u2_trust;
        u.push(uav(4, u4_at, [1.0, 1.0], 1.0));
        u
    }

    fn handover_to(uavs: &[Uav]) -> (Option<UavId>, Vec<NegotiationEvent>, bool) {
        handover_with(uavs, false)
    }

    fn handover_with(
        uavs: &[Uav],
        probation: bool,
    ) -> (Option<UavId>, Vec<NegotiationEvent>, bool) {
        let (r, t, c, ch) = (
            resources(),
            vec![task()],
            CommsSettings::default(),
            channels(),
        );
        let g = GameSettings {
            trust_probation: probation,
            ..game()
        };
        let p = problem(&r, uavs, &t, &g, &c, &ch);
        let f = form_coalitions(&p, Method::MergeSplit).unwrap();
        let to = f.events.iter().find_map(|e| match e {
            NegotiationEvent::Handover(h) => Some(h.to),
            _ => None,
        });
        (to, f.events, f.coalitions[0].unassigned)
    }

    /// An untrusted detector hands over to the most trusted free bidder; among equal trust the
    /// nearest to the target wins, then the lowest id. U3 holds no required type, so it can
    /// never lead this task.
    #[test]
    fn handover_goes_to_the_most_trusted_then_nearest_then_lowest_id() {
        // Equal trust 0.5: U4 (20 m) is nearer than U2 (40 m).
        let (to, events, _) = handover_to(&fleet(Trust::default(), [0.0, 20.0, 0.0]));
        assert_eq!(to, Some(UavId(4)));
        // Without probation the detector is left out of the bidders, and the event says why.
        assert!(events.iter().any(|e| matches!(
            e,
            NegotiationEvent::Filtered(f)
                if f.uav == 1 && f.reason == super::super::FilterReason::Untrusted
        )));
        // On probation it still hands over, and may bid: nobody is filtered.
        let (to, events, _) = handover_with(&fleet(Trust::default(), [0.0, 20.0, 0.0]), true);
        assert_eq!(to, Some(UavId(4)));
        assert!(!events
            .iter()
            .any(|e| matches!(e, NegotiationEvent::Filtered(_))));
        // U2 more trusted (2/3) wins although it is farther.
        let (to, _, _) = handover_to(&fleet(Trust::new(1.0, 0.0), [0.0, 20.0, 0.0]));
        assert_eq!(to, Some(UavId(2)));
        // Equal trust, equal distance (40 m): the lower id.
        let (to, _, _) = handover_to(&fleet(Trust::default(), [0.0, -40.0, 0.0]));
        assert_eq!(to, Some(UavId(2)));
    }

    /// No trusted UAV holds a required type: the task stays unassigned and is not formed.
    #[test]
    fn no_trusted_uav_leaves_the_task_unassigned() {
        let mut u = fleet(Trust::new(0.0, 1.0), [0.0, 20.0, 0.0]);
        u[3].trust = Trust::new(0.0, 2.0);
        let (to, events, unassigned) = handover_to(&u);
        assert_eq!(to, None);
        assert!(unassigned);
        assert!(events.iter().any(|e| matches!(
            e,
            NegotiationEvent::Unassigned {
                task: TaskId(1),
                detector: UavId(1)
            }
        )));
    }

    /// With `trust = "off"` nobody is filtered and the detector leads.
    #[test]
    fn trust_off_filters_nobody() {
        let (r, t, c, ch) = (
            resources(),
            vec![task()],
            CommsSettings::default(),
            channels(),
        );
        let g = GameSettings {
            trust: super::super::TrustMode::Off,
            ..game()
        };
        let u = fleet(Trust::new(0.0, 3.0), [0.0, 20.0, 0.0]);
        let p = problem(&r, &u, &t, &g, &c, &ch);
        let f = form_coalitions(&p, Method::MergeSplit).unwrap();
        assert_eq!(f.coalitions[0].leader, 1);
        assert!(f.events.iter().all(|e| !matches!(
            e,
            NegotiationEvent::Filtered(_) | NegotiationEvent::Handover(_)
        )));
    }
}
