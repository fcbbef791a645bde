//! Trust (MODEL.md §7b, covey extension): Beta evidence of what each member delivered against
//! what it committed. After every execution, completed or short, each member that committed a
//! positive amount of at least one required consumable type observes
//! `o_i = mean_j contributed_i^j / committed_i^j` and its evidence becomes
//! `s ← λ s + o`, `f ← λ f + (1 − o)`. Capabilities cannot be withheld, so they give no evidence.

use super::Outcome;
use crate::model::{ResourceType, Trust, UavId};
use serde::Serialize;
use std::collections::BTreeMap;

/// One member's trust change after an execution.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct TrustUpdate {
    /// The member.
    pub uav: UavId,
    /// `o_i`: the share of its commitment it delivered.
    pub delivered: f64,
    /// The evidence before.
    pub before: Trust,
    /// The evidence after.
    pub after: Trust,
}

/// `o_i` of member `m` of `outcome`: the mean over the required consumable types it committed a
/// positive amount of, of contributed / committed. `None` when it committed no consumable.
pub fn delivered_share(outcome: &Outcome, m: usize, resources: &[ResourceType]) -> Option<f64> {
    let (mut sum, mut n) = (0.0, 0usize);
    for (j, r) in resources.iter().enumerate() {
        let committed = outcome.committed[m][j];
        if r.consumable && committed > 0.0 {
            sum += (outcome.contributed[m][j] / committed).clamp(0.0, 1.0);
            n += 1;
        }
    }
    (n > 0).then(|| sum / n as f64)
}

/// Applies the executions of one step to `trust` (every UAV of the fleet; members not in it
/// start from no evidence) and returns the members' changes, in outcome and member order.
pub fn update_trust(
    trust: &mut BTreeMap<UavId, Trust>,
    outcomes: &[Outcome],
    resources: &[ResourceType],
    forgetting: f64,
) -> Vec<TrustUpdate> {
    let mut changes = Vec::new();
    for o in outcomes {
        for (m, &uav) in o.members.iter().enumerate() {
            let Some(delivered) = delivered_share(o, m, resources) else {
                continue;
            };
            let entry = trust.entry(uav).or_default();
            let before = *entry;
            *entry = before.observed(delivered, forgetting);
            changes.push(TrustUpdate {
                uav,
                delivered,
                before,
                after: *entry,
            });
        }
    }
    changes
}

#[cfg(test)]
mod tests {
    use super::super::fixtures::*;
    use super::super::{execute, GameSettings};
    use super::*;
    use crate::model::Behaviour;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-12
    }

    /// Never observed: 0.5. One cooperative task: 2/3. One fully withheld task: 1/3.
    #[test]
    fn one_task_moves_trust_from_a_half() {
        assert_eq!(Trust::default().value(), 0.5);
        assert!(close(
            Trust::default().observed(1.0, 1.0).value(),
            2.0 / 3.0
        ));
        assert!(close(
            Trust::default().observed(0.0, 1.0).value(),
            1.0 / 3.0
        ));
    }

    /// Fixture task τ = [2, 1], both types consumable. A selfish U2 with q = 0.5 commits
    /// [1.5, 1] and contributes [0.75, 0.5]: o = 0.5, so s = f = 0.5 and t stays 0.5. U1
    /// committed only r1 (it holds no r2): o = 1.
    #[test]
    fn partial_withholding_observes_the_share_delivered() {
        let (r, mut u, t) = (resources(), uavs(), task());
        u[1].behaviour = Behaviour::Selfish { withholding: 0.5 };
        let o = execute(&t, &[&u[0], &u[1]], &r);
        let mut trust = BTreeMap::new();
        let ch = update_trust(&mut trust, &[o], &r, 1.0);
        assert_eq!(ch.len(), 2);
        assert!(close(ch[0].delivered, 1.0));
        assert!(close(ch[1].delivered, 0.5));
        assert!(close(trust[&2].s, 0.5) && close(trust[&2].f, 0.5));
        assert!(close(trust[&2].value(), 0.5));
    }

    /// A member that committed only a capability gets no evidence; a consumable and a
    /// capability together: only the consumable counts.
    #[test]
    fn capabilities_give_no_evidence() {
        let (mut r, mut u, t) = (resources(), uavs(), task());
        r[1].consumable = false;
        u[1].behaviour = Behaviour::Selfish { withholding: 1.0 };
        u[0].resources = vec![0.0, 1.0];
        let o = execute(&t, &[&u[0], &u[1]], &r);
        let mut trust = BTreeMap::new();
        let ch = update_trust(&mut trust, &[o], &r, 1.0);
        assert_eq!(ch.len(), 1, "U1 committed only the capability: {ch:?}");
        assert_eq!(ch[0].uav, 2);
        assert!(close(ch[0].delivered, 0.0));
        assert!(!trust.contains_key(&1));
    }

    /// With λ = 0.5, evidence decays: after a withheld task then a delivered one,
    /// s = 0.5·0 + 1 = 1, f = 0.5·1 + 0 = 0.5, t = 2/3.5.
    #[test]
    fn forgetting_discounts_old_evidence() {
        let t = Trust::default().observed(0.0, 0.5).observed(1.0, 0.5);
        assert!(close(t.s, 1.0) && close(t.f, 0.5));
        assert!(close(t.value(), 2.0 / 3.5));
        let no_forgetting = Trust::default().observed(0.0, 1.0).observed(1.0, 1.0);
        assert!(close(no_forgetting.value(), 0.5));
    }

    use super::super::{form_coalitions, Method, NegotiationEvent};
    use crate::comms::CommsSettings;
    use crate::model::Uav;

    /// The fixture fleet plus U4 at 20 m holding [1, 1]; U1 (the detector) has withheld once.
    fn fleet(u2_trust: Trust, u4_at: [f64; 3]) -> Vec<Uav> {
        let mut u = uavs();
        u[0].trust = Trust { s: 0.0, f: 1.0 };
        u[1].trust = u2_trust;
        u.push(uav(4, u4_at, [1.0, 1.0], 1.0));
        u
    }

    fn handover_to(uavs: &[Uav]) -> (Option<UavId>, Vec<NegotiationEvent>, bool) {
        let (r, t, g, c, ch) = (
            resources(),
            vec![task()],
            game(),
            CommsSettings::default(),
            channels(),
        );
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
        assert_eq!(to, Some(4));
        // The detector is left out of the bidders, and the event says why.
        assert!(events.iter().any(|e| matches!(
            e,
            NegotiationEvent::Filtered(f)
                if f.uav == 1 && f.reason == super::super::FilterReason::Untrusted
        )));
        // U2 more trusted (2/3) wins although it is farther.
        let (to, _, _) = handover_to(&fleet(Trust { s: 1.0, f: 0.0 }, [0.0, 20.0, 0.0]));
        assert_eq!(to, Some(2));
        // Equal trust, equal distance (40 m): the lower id.
        let (to, _, _) = handover_to(&fleet(Trust::default(), [0.0, -40.0, 0.0]));
        assert_eq!(to, Some(2));
    }

    /// No trusted UAV holds a required type: the task stays unassigned and is not formed.
    #[test]
    fn no_trusted_uav_leaves_the_task_unassigned() {
        let mut u = fleet(Trust { s: 0.0, f: 1.0 }, [0.0, 20.0, 0.0]);
        u[3].trust = Trust { s: 0.0, f: 2.0 };
        let (to, events, unassigned) = handover_to(&u);
        assert_eq!(to, None);
        assert!(unassigned);
        assert!(events.iter().any(|e| matches!(
            e,
            NegotiationEvent::Unassigned {
                task: 1,
                detector: 1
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
        let u = fleet(Trust { s: 0.0, f: 3.0 }, [0.0, 20.0, 0.0]);
        let p = problem(&r, &u, &t, &g, &c, &ch);
        let f = form_coalitions(&p, Method::MergeSplit).unwrap();
        assert_eq!(f.coalitions[0].leader, 1);
        assert!(f.events.iter().all(|e| !matches!(
            e,
            NegotiationEvent::Filtered(_) | NegotiationEvent::Handover(_)
        )));
    }
}
