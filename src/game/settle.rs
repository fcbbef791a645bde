//! The end of the protocol (MODEL.md §6–§7): once a step's coalitions have executed, every UAV's
//! credit (§7a) and then its trust (§7b) move, and are written back. Missions and rounds both
//! settle through [`settle`], so the order and the rules live in one place.

use super::{update_credits, update_trust, CreditUpdate, GameSettings, Outcome, TrustUpdate};
use crate::model::{ResourceType, Standing, Task, UavId};
use std::collections::BTreeMap;

/// What settling one step changed.
#[derive(Clone, Debug, PartialEq)]
pub struct Settled {
    /// Every UAV's credit change, by id; empty when no outcome counts for credit.
    pub credits: Vec<CreditUpdate>,
    /// The trust changes of the members that committed something, in outcome and member order.
    pub trust: Vec<TrustUpdate>,
}

/// Applies `outcomes` (the executions of one step; `tasks` holds each one's task) to
/// `standings`, which holds every UAV of the fleet: credits first, then trust.
pub fn settle(
    standings: &mut BTreeMap<UavId, Standing>,
    outcomes: &[Outcome],
    tasks: &[&Task],
    resources: &[ResourceType],
    game: &GameSettings,
) -> Settled {
    let mut credits: BTreeMap<UavId, f64> = standings.iter().map(|(&u, s)| (u, s.credit)).collect();
    let mut trust = standings.iter().map(|(&u, s)| (u, s.trust)).collect();
    let credit_updates = update_credits(&mut credits, outcomes, tasks, resources, game);
    let trust_changes = update_trust(&mut trust, outcomes, resources, game.trust_forgetting);
    for (u, s) in standings.iter_mut() {
        s.credit = credits[u];
        s.trust = trust[u];
    }
    Settled {
        credits: credit_updates,
        trust: trust_changes,
    }
}
