//! The multi-leader negotiation (MODEL.md §2 steps 2–7, paper Algorithm 1 lines 17–25) and the
//! follower choice (MODEL.md §5).
//!
//! Each round, every leader still negotiating forms its proposed coalition over the UAVs still
//! available to it; followers asked by several leaders say Yes to the one that maximises
//! `v_p = ΔC_i − α4 δ_{i,k}` (ties: the smaller leader id) and No to the rest. A leader that got a
//! No keeps its Yes members, excludes the No responders and forms again. Every round after the
//! first is caused by at least one No, so the loop ends within `1 + m_s` rounds.

use super::{
    efficiency_factor, Allocator, Former, GameError, JointAllocator, Problem, TaskContext, Value,
};
use crate::model::{covers_alone, Task, TaskId, UavId};
use serde::Serialize;
use std::collections::{BTreeMap, BTreeSet};

/// One coalition as formed for a task.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Coalition {
    /// The task.
    pub task: TaskId,
    /// Its leader.
    pub leader: UavId,
    /// Members by id, ascending; the leader included. Just the leader when no feasible coalition
    /// was found.
    pub members: Vec<UavId>,
    /// `v(S_k)` of `members`.
    pub value: Value,
    /// The efficiency factor of `members` (MODEL.md §9).
    pub efficiency_factor: f64,
    /// Whether `members`' resources cover the task.
    pub covers: bool,
    /// Whether the coalition is to be executed: feasible, or the leader covers the task alone.
    pub formed: bool,
    /// The leader covered the task alone and needed no followers (MODEL.md §2 step 2).
    pub alone: bool,
    /// When no feasible coalition exists: the best proposal, which was not requested.
    pub infeasible_proposal: Option<Vec<UavId>>,
    /// When no feasible coalition exists: the term that fails for every bidder together.
    pub infeasibility: Option<super::Infeasibility>,
    /// The detector that handed the task to `leader` because it was untrusted (MODEL.md §7b).
    pub handed_over_from: Option<UavId>,
    /// The detector is untrusted and no trusted UAV was free to lead: the task stays unassigned
    /// (`leader` is the detector, `formed` is false).
    pub unassigned: bool,
}

/// A leader formed a coalition over its bidders in negotiation round `round` (merge-and-split or
/// a baseline); `feasible` is false when the best it found was not feasible.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FormationStep {
    pub round: u32,
    pub task: TaskId,
    pub members: Vec<UavId>,
    pub value: f64,
    pub feasible: bool,
}

/// A leader asked follower `uav` to join task `task`'s coalition.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Request {
    pub round: u32,
    pub task: TaskId,
    pub uav: UavId,
}

/// Follower `uav` answered task `task`'s request.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Answer {
    pub round: u32,
    pub task: TaskId,
    pub uav: UavId,
    pub yes: bool,
}

/// The detector covered the task alone (MODEL.md §2 step 2).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Alone {
    pub task: TaskId,
    pub leader: UavId,
}

/// Why a UAV that holds a required type did not bid.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FilterReason {
    /// Its credit is below `game.min_credit` (MODEL.md §2 step 4).
    Credit,
    /// Its trust is below `game.trust_min` (MODEL.md §7b).
    Untrusted,
}

/// A UAV left out of task `task`'s bidders in the first request round.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Filtered {
    /// The task whose bidders it was left out of.
    pub task: TaskId,
    /// The UAV.
    pub uav: UavId,
    /// Why.
    pub reason: FilterReason,
    /// Its credit (MODEL.md §7a).
    pub credit: f64,
    /// Its trust (MODEL.md §7b).
    pub trust: f64,
}

/// An untrusted detector handed task `task` to the most trusted free UAV (MODEL.md §7b).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Handover {
    /// The task.
    pub task: TaskId,
    /// The untrusted detector.
    pub from: UavId,
    /// The new leader.
    pub to: UavId,
    /// The detector's trust.
    pub from_trust: f64,
    /// The new leader's trust.
    pub to_trust: f64,
}

/// What happened during a negotiation, in order, for event logs. The mission logs the
/// formation, request, answer and lone-leader steps with these same payloads.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum NegotiationEvent {
    /// A leader broadcast a proposal and received these bids.
    Proposal {
        round: u32,
        task: TaskId,
        leader: UavId,
        bidders: Vec<UavId>,
    },
    /// A leader formed a coalition.
    Formation(FormationStep),
    /// A leader asked a follower to join.
    Request(Request),
    /// A follower answered.
    Answer(Answer),
    /// A leader found no feasible coalition and released its bidders.
    Infeasible { round: u32, task: TaskId },
    /// The detector covered the task alone.
    Alone(Alone),
    /// An untrusted detector handed its task over.
    Handover(Handover),
    /// An untrusted detector found no trusted free UAV to hand its task to.
    Unassigned { task: TaskId, detector: UavId },
    /// A UAV that holds a required type was left out of the bidders.
    Filtered(Filtered),
}

/// The result of negotiating a set of tasks together.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Formation {
    /// One coalition per task, in task-id order.
    pub coalitions: Vec<Coalition>,
    /// Request rounds taken (0 when no leader needed followers).
    pub negotiation_rounds: u32,
    /// `m_s`: the number of No answers.
    pub no_answers: u32,
    /// What happened, in order.
    pub events: Vec<NegotiationEvent>,
    /// Each leader's accepted merge-and-split moves, by (request round, task), in order (not in
    /// the event log; "why this coalition" shows them).
    #[serde(skip)]
    pub moves: Vec<(u32, TaskId, Vec<super::Move>)>,
}

/// The UAVs that could answer `task`'s proposal before any filter: not leaders, not excluded,
/// not busy, holding at least one required type; in `problem.uavs` order.
fn reachable<'u>(
    problem: &'u Problem<'_>,
    task: &'u Task,
    excluded: &'u BTreeSet<UavId>,
) -> impl Iterator<Item = &'u crate::model::Uav> + 'u {
    let leaders: BTreeSet<UavId> = problem.tasks.iter().map(|t| t.leader).collect();
    // A set, not a scan of the list per UAV: a mission's busy list can hold most of the fleet.
    // A list in id order (a mission's) is searched as it stands, with nothing built.
    let busy = problem.busy;
    let set: Option<std::collections::HashSet<UavId>> =
        (!busy.is_sorted()).then(|| busy.iter().copied().collect());
    let is_busy = move |id: &UavId| match &set {
        Some(set) => set.contains(id),
        None => busy.binary_search(id).is_ok(),
    };
    let declined: BTreeSet<UavId> = problem
        .declines
        .iter()
        .filter(|d| d.0 == task.id)
        .map(|d| d.1)
        .collect();
    problem
        .uavs
        .iter()
        .filter(move |u| {
            !leaders.contains(&u.id)
                && !excluded.contains(&u.id)
                && !is_busy(&u.id)
                && !declined.contains(&u.id)
        })
        .filter(move |u| task.required_types().any(|j| u.resources[j] > 0.0))
}

/// Why `u` may not bid, if it may not: credit below `min_credit`, or (with `trust = "filter"`)
/// trust below `trust_min`.
fn screened(problem: &Problem<'_>, u: &crate::model::Uav) -> Option<FilterReason> {
    if u.credit < problem.game.min_credit {
        Some(FilterReason::Credit)
    } else if !problem.game.trusted(u.trust) && !problem.game.trust_probation {
        Some(FilterReason::Untrusted)
    } else {
        None
    }
}

/// The bidders of `task` (MODEL.md §2 step 4, §7b): UAVs that are not leaders, not unavailable,
/// hold at least one required type, have at least `min_credit` and, with `trust = "filter"`, at
/// least `trust_min` trust; by id.
pub fn bidders_for(problem: &Problem<'_>, task: &Task, excluded: &BTreeSet<UavId>) -> Vec<UavId> {
    screen(problem, task, excluded).0
}

/// One pass over the UAVs that could answer `task`'s proposal: the bidders and the ones the
/// credit or trust filter leaves out, both by id.
fn screen(
    problem: &Problem<'_>,
    task: &Task,
    excluded: &BTreeSet<UavId>,
) -> (Vec<UavId>, Vec<Filtered>) {
    let (mut bidders, mut filtered) = (Vec::new(), Vec::new());
    for u in reachable(problem, task, excluded) {
        match screened(problem, u) {
            None => bidders.push(u.id),
            Some(reason) => filtered.push(Filtered {
                task: task.id,
                uav: u.id,
                reason,
                credit: u.credit,
                trust: problem.game.trust_of(u.trust),
            }),
        }
    }
    bidders.sort_unstable();
    filtered.sort_by_key(|f| f.uav);
    (bidders, filtered)
}

/// Leadership handover (MODEL.md §7b): with `trust = "filter"`, each task (by id) whose detector
/// is untrusted goes to the most trusted UAV that could bid for it (ties: nearest to the target,
/// then lowest id), which then leads. Returns the tasks as they will be negotiated, the tasks
/// left unassigned because no such UAV is free, and the events.
fn hand_over(problem: &Problem<'_>) -> (Vec<Task>, Vec<Task>, Vec<NegotiationEvent>) {
    let mut tasks: Vec<Task> = problem.tasks.to_vec();
    tasks.sort_by_key(|t| t.id);
    let (mut kept, mut unassigned, mut events) = (Vec::new(), Vec::new(), Vec::new());
    for i in 0..tasks.len() {
        let t = &tasks[i];
        let Some(detector) = problem.uavs.iter().find(|u| u.id == t.leader) else {
            kept.push(t.clone());
            continue;
        };
        let unobserved = problem.game.hands_over_unobserved(detector.trust);
        if problem.game.trusted(detector.trust) && !unobserved {
            kept.push(t.clone());
            continue;
        }
        let current = Problem {
            tasks: &tasks,
            ..problem.clone()
        };
        let none = BTreeSet::new();
        let best = reachable(&current, t, &none)
            .filter(|u| screened(&current, u).is_none() && current.game.trusted(u.trust))
            .filter(|u| !unobserved || u.trust.evidence() > 0.0)
            .min_by(|a, b| {
                current
                    .game
                    .trust_of(b.trust)
                    .total_cmp(&current.game.trust_of(a.trust))
                    .then(
                        a.position
                            .distance(t.position)
                            .total_cmp(&b.position.distance(t.position)),
                    )
                    .then(a.id.cmp(&b.id))
            })
            .map(|u| (u.id, current.game.trust_of(u.trust)));
        match best {
            Some((to, to_trust)) => {
                events.push(NegotiationEvent::Handover(Handover {
                    task: t.id,
                    from: t.leader,
                    to,
                    from_trust: problem.game.trust_of(detector.trust),
                    to_trust,
                }));
                tasks[i].leader = to;
                kept.push(tasks[i].clone());
            }
            None if unobserved && problem.game.trusted(detector.trust) => kept.push(t.clone()),
            None => {
                events.push(NegotiationEvent::Unassigned {
                    task: t.id,
                    detector: t.leader,
                });
                unassigned.push(t.clone());
            }
        }
    }
    (kept, unassigned, events)
}

fn coalition_of(
    ctx: &TaskContext<'_>,
    problem: &Problem<'_>,
    idx: &[usize],
) -> Result<Coalition, GameError> {
    let value = ctx.value(idx)?;
    let mut members: Vec<UavId> = idx.iter().map(|&i| ctx.candidates[i].id).collect();
    members.sort_unstable();
    let uavs: Vec<_> = members
        .iter()
        .map(|&id| problem.uav(id))
        .collect::<Result<_, _>>()?;
    Ok(Coalition {
        task: ctx.task.id,
        leader: ctx.task.leader,
        efficiency_factor: efficiency_factor(ctx.task, &uavs, problem.resources),
        covers: ctx.covers(idx),
        formed: value.feasible,
        alone: false,
        infeasible_proposal: None,
        infeasibility: None,
        handed_over_from: None,
        unassigned: false,
        members,
        value,
    })
}

/// The coalition of a leader whose best proposal `ids` (of value `total`) is infeasible: the
/// leader alone, not formed, with the proposal and the term that fails for every bidder.
fn infeasible_coalition(
    ctx: &TaskContext<'_>,
    problem: &Problem<'_>,
    ids: Vec<UavId>,
    total: f64,
) -> Result<Coalition, GameError> {
    let mut c = coalition_of(ctx, problem, &[0])?;
    c.formed = false;
    c.infeasible_proposal = Some(ids);
    c.infeasibility = Some(super::diagnose(ctx, total)?);
    Ok(c)
}

/// One negotiation of `problem`'s tasks (MODEL.md §2, §4); [`super::form_coalitions_by`] runs
/// it once, or twice for the wary first contact of MODEL.md §7c.
pub(super) fn form_once(problem: &Problem<'_>, former: Former<'_>) -> Result<Formation, GameError> {
    let mut seen = BTreeSet::new();
    for t in problem.tasks {
        problem.uav(t.leader)?;
        if !seen.insert(t.leader) {
            return Err(GameError::BadTask {
                task: t.id,
                reason: format!("UAV {} already leads another task", t.leader),
            });
        }
    }
    let (negotiated, unassigned, events) = hand_over(problem);
    let detectors: BTreeMap<TaskId, UavId> =
        problem.tasks.iter().map(|t| (t.id, t.leader)).collect();
    let handed = Problem {
        tasks: &negotiated,
        ..problem.clone()
    };
    let problem = &handed;
    let mut n = Negotiation::new(problem);
    n.events = events;
    for t in &unassigned {
        let ctx = TaskContext::new(problem, t, &[])?;
        let mut c = coalition_of(&ctx, problem, &[0])?;
        c.formed = false;
        c.unassigned = true;
        n.result.insert(t.id, c);
    }
    let mut pending = n.leaders_alone(negotiated.iter().collect())?;
    match former {
        Former::Joint(joint) => n.jointly(joint, &pending)?,
        Former::Each(allocator) => {
            while !pending.is_empty() {
                if let Some(stop) = problem.stop {
                    stop.check()?;
                }
                n.rounds += 1;
                let proposals = n.propose(allocator, &pending)?;
                let got_no = n.request_and_answer(&proposals);
                let mut next = Vec::new();
                for (p, (t, ctx, members)) in proposals.iter().enumerate() {
                    if got_no[p] {
                        next.push(*t);
                    } else {
                        n.result.insert(t.id, coalition_of(ctx, problem, members)?);
                    }
                }
                pending = next;
            }
        }
    }
    let mut coalitions: Vec<Coalition> = n.result.into_values().collect();
    for c in &mut coalitions {
        if detectors.get(&c.task).is_some_and(|&d| d != c.leader) {
            c.handed_over_from = detectors.get(&c.task).copied();
        }
    }
    Ok(Formation {
        coalitions,
        negotiation_rounds: n.rounds,
        no_answers: n.no_answers,
        events: n.events,
        moves: n.moves,
    })
}

/// A leader's proposal of one request round: its task, the task's context and the proposed
/// members (candidate indices).
type Proposal<'a> = (&'a Task, TaskContext<'a>, Vec<usize>);

/// The state of a negotiation between request rounds.
struct Negotiation<'p, 'a> {
    problem: &'p Problem<'a>,
    events: Vec<NegotiationEvent>,
    moves: Vec<(u32, TaskId, Vec<super::Move>)>,
    result: BTreeMap<TaskId, Coalition>,
    /// UAVs that said Yes to some leader.
    committed: BTreeSet<UavId>,
    /// Per task, the members that said Yes.
    kept: BTreeMap<TaskId, Vec<UavId>>,
    /// Per task, the responders that said No.
    excluded: BTreeMap<TaskId, BTreeSet<UavId>>,
    rounds: u32,
    no_answers: u32,
}

impl<'p, 'a> Negotiation<'p, 'a> {
    fn new(problem: &'p Problem<'a>) -> Self {
        Negotiation {
            problem,
            events: Vec::new(),
            moves: Vec::new(),
            result: BTreeMap::new(),
            committed: BTreeSet::new(),
            kept: BTreeMap::new(),
            excluded: BTreeMap::new(),
            rounds: 0,
            no_answers: 0,
        }
    }

    /// Settles the tasks whose leader covers them alone (MODEL.md §2 step 2); returns the rest.
    fn leaders_alone<'t>(&mut self, tasks: Vec<&'t Task>) -> Result<Vec<&'t Task>, GameError> {
        let problem = self.problem;
        let mut pending = Vec::new();
        let unobserved = problem.unobserved_share();
        for t in tasks {
            let leader = problem.uav(t.leader)?;
            if covers_alone(
                leader,
                t,
                problem.resources,
                problem.planned_share(leader, unobserved),
            ) {
                let ctx = TaskContext::new(problem, t, &[])?;
                let mut c = coalition_of(&ctx, problem, &[0])?;
                c.alone = true;
                c.formed = true;
                self.events.push(NegotiationEvent::Alone(Alone {
                    task: t.id,
                    leader: t.leader,
                }));
                self.result.insert(t.id, c);
            } else {
                pending.push(t);
            }
        }
        Ok(pending)
    }

    /// Joint formation (MODEL.md §4, the joint methods): every pending leader proposes to its
    /// bidders at once, `joint` partitions them, and each member of a feasible coalition is asked
    /// and says Yes in one request round; an infeasible coalition is settled unformed.
    fn jointly(&mut self, joint: &dyn JointAllocator, pending: &[&Task]) -> Result<(), GameError> {
        if pending.is_empty() {
            return Ok(());
        }
        let problem = self.problem;
        self.rounds = 1;
        let none = BTreeSet::new();
        let mut contexts = Vec::with_capacity(pending.len());
        for &t in pending {
            let (bidders, filtered) = screen(problem, t, &none);
            self.events
                .extend(filtered.into_iter().map(NegotiationEvent::Filtered));
            self.events.push(NegotiationEvent::Proposal {
                round: 1,
                task: t.id,
                leader: t.leader,
                bidders: bidders.clone(),
            });
            contexts.push(TaskContext::new(problem, t, &bidders)?);
        }
        if let Some(stop) = problem.stop {
            stop.check()?;
        }
        let answer = super::joint::checked(&contexts, joint.assign(&contexts)?)?;
        for (ctx, members) in contexts.iter().zip(answer) {
            let task = ctx.task.id;
            let c = coalition_of(ctx, problem, &members)?;
            let ids: Vec<UavId> = members.iter().map(|&i| ctx.candidates[i].id).collect();
            self.events.push(NegotiationEvent::Formation(FormationStep {
                round: 1,
                task,
                members: ids.clone(),
                value: c.value.total,
                feasible: c.value.feasible,
            }));
            if !c.value.feasible {
                self.events
                    .push(NegotiationEvent::Infeasible { round: 1, task });
                let c = infeasible_coalition(ctx, problem, ids, c.value.total)?;
                self.result.insert(task, c);
                continue;
            }
            for &uav in &ids[1..] {
                self.events.push(NegotiationEvent::Request(Request {
                    round: 1,
                    task,
                    uav,
                }));
                self.events.push(NegotiationEvent::Answer(Answer {
                    round: 1,
                    task,
                    uav,
                    yes: true,
                }));
            }
            self.result.insert(task, c);
        }
        Ok(())
    }

    /// Formation: each pending leader proposes over what is still available to it. A leader
    /// with no feasible coalition is settled here and makes no proposal.
    fn propose<'t>(
        &mut self,
        allocator: &dyn Allocator,
        pending: &[&'t Task],
    ) -> Result<Vec<Proposal<'t>>, GameError>
    where
        'p: 't,
        'a: 't,
    {
        let problem = self.problem;
        let round = self.rounds;
        let mut proposals = Vec::new();
        for &t in pending {
            let mut unavailable = self.committed.clone();
            unavailable.extend(self.excluded.get(&t.id).into_iter().flatten().copied());
            let keep = self.kept.get(&t.id).cloned().unwrap_or_default();
            unavailable.retain(|u| !keep.contains(u));
            let (bidders, filtered) = screen(problem, t, &unavailable);
            if round == 1 {
                self.events
                    .extend(filtered.into_iter().map(NegotiationEvent::Filtered));
            }
            self.events.push(NegotiationEvent::Proposal {
                round,
                task: t.id,
                leader: t.leader,
                bidders: bidders.clone(),
            });
            let ctx = TaskContext::new(problem, t, &bidders)?;
            let fixed: Vec<usize> = (1..ctx.len())
                .filter(|&i| keep.contains(&ctx.candidates[i].id))
                .collect();
            let mut formed = allocator.allocate(&ctx, &fixed)?;
            self.moves
                .push((round, t.id, std::mem::take(&mut formed.moves)));
            let ids: Vec<UavId> = formed
                .members
                .iter()
                .map(|&i| ctx.candidates[i].id)
                .collect();
            self.events.push(NegotiationEvent::Formation(FormationStep {
                round,
                task: t.id,
                members: ids.clone(),
                value: formed.value.total,
                feasible: formed.value.feasible,
            }));
            if !formed.value.feasible {
                // The leader tells its bidders and releases anyone it kept (MODEL.md §2 step 8).
                self.events
                    .push(NegotiationEvent::Infeasible { round, task: t.id });
                for k in self.kept.remove(&t.id).unwrap_or_default() {
                    self.committed.remove(&k);
                }
                let c = infeasible_coalition(&ctx, problem, ids, formed.value.total)?;
                self.result.insert(t.id, c);
                continue;
            }
            proposals.push((t, ctx, formed.members));
        }
        Ok(proposals)
    }

    /// Requests and answers: each follower asked by several leaders says Yes to the best `v_p`
    /// (ties: the smaller leader id) and No to the rest. Returns, per proposal, whether it got
    /// a No.
    fn request_and_answer(&mut self, proposals: &[Proposal<'_>]) -> Vec<bool> {
        let round = self.rounds;
        let mut asked: BTreeMap<UavId, Vec<(usize, f64)>> = BTreeMap::new();
        for (p, (t, ctx, members)) in proposals.iter().enumerate() {
            let utilities = ctx.follower_utilities(members);
            for (&i, &utility) in members.iter().zip(&utilities).skip(1) {
                let id = ctx.candidates[i].id;
                if self.kept.get(&t.id).is_some_and(|k| k.contains(&id)) {
                    continue;
                }
                self.events.push(NegotiationEvent::Request(Request {
                    round,
                    task: t.id,
                    uav: id,
                }));
                asked.entry(id).or_default().push((p, utility));
            }
        }
        let mut got_no = vec![false; proposals.len()];
        for (&uav, offers) in &asked {
            let winner = offers
                .iter()
                .max_by(|a, b| {
                    a.1.total_cmp(&b.1)
                        .then(proposals[b.0].0.leader.cmp(&proposals[a.0].0.leader))
                })
                .map(|o| o.0);
            for &(p, _) in offers {
                let task = proposals[p].0.id;
                let yes = Some(p) == winner;
                self.events.push(NegotiationEvent::Answer(Answer {
                    round,
                    task,
                    uav,
                    yes,
                }));
                if yes {
                    self.committed.insert(uav);
                    self.kept.entry(task).or_default().push(uav);
                } else {
                    self.no_answers += 1;
                    got_no[p] = true;
                    self.excluded.entry(task).or_default().insert(uav);
                }
            }
        }
        got_no
    }
}
