//! Why a coalition is what it is: from a negotiation's events, for one task, the UAVs that
//! could have joined and what became of each (member, left out by the formation method, refused
//! the request, answered another leader, filtered by credit or trust), and the leader's
//! formation step by request round. Pure: a function of a [`Formation`]'s data. The window's
//! "why this coalition" panel shows it beside the coalition's value terms.

use super::{Coalition, FilterReason, Formation, FormationStep, NegotiationEvent};
use crate::model::{TaskId, UavId};
use serde::Serialize;
use std::collections::{BTreeMap, BTreeSet};

/// What became of one UAV that could have joined a coalition.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case", tag = "fate")]
pub enum Fate {
    /// It is a member.
    Member,
    /// It bid, but the formation method never took it in (no merge with it paid, or a baseline
    /// chose others).
    LeftOut,
    /// Merge-and-split took it in and later split it off (the coalition was worth more without
    /// it).
    SplitOff,
    /// The leader asked it and it said No (it preferred another leader's offer).
    Refused,
    /// It said Yes to another leader, whose task is given.
    AnsweredOther {
        /// The task it joined instead.
        task: TaskId,
    },
    /// It holds a required type but was not allowed to bid.
    Filtered {
        /// Credit below `min_credit`, or trust below `trust_min`.
        reason: FilterReason,
    },
}

impl Fate {
    /// A short phrase for panels and logs.
    pub fn describe(self) -> String {
        match self {
            Fate::Member => "member".into(),
            Fate::LeftOut => "bid; never taken in".into(),
            Fate::SplitOff => "merged, then split off".into(),
            Fate::Refused => "asked; said no".into(),
            Fate::AnsweredOther { task } => format!("joined task {task} instead"),
            Fate::Filtered {
                reason: FilterReason::Credit,
            } => "filtered: credit below min_credit".into(),
            Fate::Filtered {
                reason: FilterReason::Untrusted,
            } => "filtered: untrusted".into(),
        }
    }
}

/// Why a task's coalition is what it is.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Explanation {
    /// The task.
    pub task: TaskId,
    /// Its leader.
    pub leader: UavId,
    /// Every UAV that bid or was filtered, ascending, with its fate (the leader is not listed).
    pub candidates: Vec<(UavId, Fate)>,
    /// The leader's formation in each request round, in order; the last is what was agreed.
    pub steps: Vec<FormationStep>,
    /// For each of `steps`, the merge-and-split moves that formed it, in order.
    pub moves: Vec<Vec<super::Move>>,
    /// The No answers the leader received, by request round.
    pub refusals: BTreeMap<u32, Vec<UavId>>,
}

/// The explanation of task `task`'s coalition in `formation`, if it has one.
pub fn explain(formation: &Formation, task: TaskId) -> Option<Explanation> {
    let coalitions: Vec<&Coalition> = formation.coalitions.iter().collect();
    explain_parts(&coalitions, &formation.events, &formation.moves, task)
}

/// [`explain`] from a formation's parts, once its coalitions have been moved elsewhere (the
/// rounds keep them in their `RoundCoalition`s).
pub fn explain_parts(
    coalitions: &[&Coalition],
    events: &[NegotiationEvent],
    moves: &[(u32, TaskId, Vec<super::Move>)],
    task: TaskId,
) -> Option<Explanation> {
    let c: &Coalition = coalitions.iter().copied().find(|c| c.task == task)?;
    let members: BTreeSet<UavId> = c.members.iter().copied().collect();
    let joined_elsewhere: BTreeMap<UavId, TaskId> = coalitions
        .iter()
        .copied()
        .filter(|o| o.task != task && o.formed)
        .flat_map(|o| o.members.iter().map(move |&m| (m, o.task)))
        .collect();
    let (mut bid, mut refused, mut filtered) = (BTreeSet::new(), BTreeSet::new(), BTreeMap::new());
    let mut steps = Vec::new();
    let mut refusals: BTreeMap<u32, Vec<UavId>> = BTreeMap::new();
    for e in events {
        match e {
            NegotiationEvent::Proposal {
                task: t, bidders, ..
            } if *t == task => bid.extend(bidders.iter().copied()),
            NegotiationEvent::Formation(f) if f.task == task => steps.push(f.clone()),
            NegotiationEvent::Answer(a) if a.task == task && !a.yes => {
                refused.insert(a.uav);
                refusals.entry(a.round).or_default().push(a.uav);
            }
            NegotiationEvent::Filtered(f) if f.task == task => {
                filtered.insert(f.uav, f.reason);
            }
            _ => {}
        }
    }
    // Who was split off in the agreed formation (its last request round).
    let last_round = steps.last().map(|s: &FormationStep| s.round);
    let split_off: BTreeSet<UavId> = moves
        .iter()
        .filter(|(r, t, _)| *t == task && Some(*r) == last_round)
        .flat_map(|(_, _, ms)| ms.iter())
        .filter_map(|m| match m {
            super::Move::Split { uavs, .. } => Some(uavs.iter().copied()),
            super::Move::Merge { .. } => None,
        })
        .flatten()
        .collect();
    let mut candidates: Vec<(UavId, Fate)> = bid
        .iter()
        .chain(filtered.keys())
        .copied()
        .filter(|&u| u != c.leader)
        .collect::<BTreeSet<UavId>>()
        .into_iter()
        .map(|u| {
            let fate = if members.contains(&u) {
                Fate::Member
            } else if let Some(&reason) = filtered.get(&u) {
                Fate::Filtered { reason }
            } else if let Some(&other) = joined_elsewhere.get(&u) {
                Fate::AnsweredOther { task: other }
            } else if refused.contains(&u) {
                Fate::Refused
            } else if split_off.contains(&u) {
                Fate::SplitOff
            } else {
                Fate::LeftOut
            };
            (u, fate)
        })
        .collect();
    // Members that never bid (the leader aside) cannot happen; keep the list ascending.
    candidates.sort_by_key(|x| x.0);
    let moves = steps
        .iter()
        .map(|s| {
            moves
                .iter()
                .find(|(r, t, _)| *r == s.round && *t == task)
                .map(|m| m.2.clone())
                .unwrap_or_default()
        })
        .collect();
    Some(Explanation {
        task,
        leader: c.leader,
        candidates,
        steps,
        moves,
        refusals,
    })
}

#[cfg(test)]
mod tests {
    use super::super::fixtures::*;
    use super::*;
    use crate::comms::CommsSettings;
    use crate::game::{form_coalitions, Method};

    #[test]
    fn every_bidder_has_one_fate_and_members_are_the_coalition() {
        let (resources, uavs, tasks) = (resources(), uavs(), vec![task()]);
        let (game, comms, channels) = (game(), CommsSettings::default(), channels());
        let p = problem(&resources, &uavs, &tasks, &game, &comms, &channels);
        let f = form_coalitions(&p, Method::MergeSplit).unwrap();
        let c = &f.coalitions[0];
        let e = explain(&f, c.task).unwrap();
        let members: Vec<UavId> = e
            .candidates
            .iter()
            .filter(|x| x.1 == Fate::Member)
            .map(|x| x.0)
            .collect();
        let followers: Vec<UavId> = c
            .members
            .iter()
            .copied()
            .filter(|&m| m != c.leader)
            .collect();
        assert_eq!(members, followers);
        assert!(!e.steps.is_empty());
        assert_eq!(e.steps.last().unwrap().value, c.value.total);
        // U3 carries nothing the task needs: it cannot bid and is no candidate.
        assert!(e.candidates.iter().all(|x| x.0 != 3));
        assert!(explain(&f, TaskId(99)).is_none());
        // The agreed step's moves rebuild its members from the leader: merges add, splits drop.
        let mut members = vec![c.leader];
        for m in e.moves.last().unwrap() {
            match m {
                crate::game::Move::Merge { uav, .. } => members.push(*uav),
                crate::game::Move::Split { uavs, .. } => members.retain(|u| !uavs.contains(u)),
            }
        }
        members.sort_unstable();
        assert_eq!(members, c.members);
    }
}
