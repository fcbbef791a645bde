//! The paper's operation rounds with the followers' answers chosen from outside: the stepping
//! core of the Python package's PettingZoo environment (`covey.env.CoalitionEnv`).
//!
//! Each step is one operation round. Before it, [`Episode::offer`] shows every UAV the proposals
//! it could answer (the round's tasks whose bidder screen it passes: it holds a required type,
//! has the credit, and with `trust = "filter"` the trust). The caller answers at most one per
//! UAV; the UAV declines every other proposal ([`super::play_round_declining`]), the leaders
//! form their coalitions over the bidders that answered them with the episode's method, the
//! coalitions execute and credits and trust are updated as in [`super::run`]. A UAV that
//! answers none takes part in nothing this round. With every UAV answering every proposal it
//! could, a step is exactly a round of [`super::run`].

use super::scenes::round_scene;
use super::{play_round_declining, starting_standings, PlayedRound, RoundCoalition};
use crate::game::{bidders_for, pair_terms, FormBy, GameError};
use crate::model::{Standing, Task, TaskId, Uav, UavId};
use crate::scenario::Scenario;
use crate::scene::{Scene, SourceError};
use std::collections::{BTreeMap, BTreeSet};

/// What a follower is rewarded with after a round.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Reward {
    /// `ΔC_i`: the credit the round's executions gave it (MODEL.md §7a).
    #[default]
    Credit,
    /// The paper's follower utility, realised: `ΔC_i − α4 · δ_{i,k}` for the coalition `k` it
    /// served in (MODEL.md §5); `ΔC_i` alone where it served in none.
    Utility,
}

impl Reward {
    /// Parses `credit` or `utility`.
    pub fn from_name(s: &str) -> Option<Reward> {
        match s {
            "credit" => Some(Reward::Credit),
            "utility" => Some(Reward::Utility),
            _ => None,
        }
    }
}

/// One proposal a UAV could answer.
#[derive(Clone, Debug, PartialEq)]
pub struct Proposal {
    /// The task.
    pub task: TaskId,
    /// Its leader (the detector).
    pub leader: UavId,
    /// `τ_k`, by resource type.
    pub requirement: Vec<f64>,
    /// The UAV's distance to the target, metres.
    pub distance_m: f64,
    /// `δ_{i,k}`: that distance over the UAV's speed, seconds.
    pub travel_s: f64,
    /// The offer's terms: the credit `ΔC_i` the UAV would gain serving with the leader alone
    /// (the most this proposal can pay it; [`crate::game::pair_terms`]).
    pub pay: f64,
    /// Its share `a_i / (a_leader + a_i)` of the task's value in that pair.
    pub share: f64,
}

/// A round's draws before it is played, and the proposals each UAV could answer.
#[derive(Clone, Debug)]
pub struct Offer {
    /// The operation round (1-based).
    pub round: u32,
    /// The fleet as drawn (credits and trust as before the round), by id.
    pub uavs: Vec<Uav>,
    /// The round's tasks with their leaders.
    pub tasks: Vec<Task>,
    /// Per UAV, the proposals it could answer, by task id (empty for leaders).
    pub proposals: BTreeMap<UavId, Vec<Proposal>>,
}

/// What one step played.
#[derive(Clone, Debug)]
pub struct StepResult {
    /// The round played.
    pub round: u32,
    /// Per UAV, its reward.
    pub rewards: BTreeMap<UavId, f64>,
    /// Per UAV, `ΔC_i`.
    pub credit_gain: BTreeMap<UavId, f64>,
    /// The round's coalitions.
    pub coalitions: Vec<RoundCoalition>,
    /// Whether this was the last round of the episode.
    pub done: bool,
}

/// Operation rounds whose followers' answers are chosen by the caller.
#[derive(Clone, Debug)]
pub struct Episode {
    scenario: Scenario,
    method: FormBy,
    reward: Reward,
    rounds: u32,
    standings: BTreeMap<UavId, Standing>,
    offer: Offer,
    /// The last round played, for [`Episode::scene`].
    last: Option<(u32, PlayedRound)>,
}

impl Episode {
    /// An episode of `rounds` rounds of `scenario`, its leaders forming coalitions with
    /// `method` (one of covey's, or the caller's own: [`FormBy`]), standing before round 1.
    pub fn new(
        scenario: &Scenario,
        method: impl Into<FormBy>,
        rounds: u32,
        reward: Reward,
    ) -> Episode {
        let method = method.into();
        let standings = starting_standings(scenario);
        let offer = offer_of(scenario, 1, &standings);
        Episode {
            scenario: scenario.clone(),
            method,
            reward,
            rounds,
            standings,
            offer,
            last: None,
        }
    }

    /// The last round played as a scene, as `covey render` draws rounds (the UAVs where the
    /// round drew them, the formed coalitions, targets by outcome); before the first step, the
    /// round about to be played with no coalition yet.
    pub fn scene(&self) -> Result<Scene, SourceError> {
        let label = self.method.label().to_string();
        match &self.last {
            Some((round, played)) => round_scene(
                &self.scenario,
                &label,
                *round,
                played,
                &played.explanations(),
            ),
            None => {
                let o = &self.offer;
                let unplayed = PlayedRound {
                    uavs: o.uavs.clone(),
                    tasks: o.tasks.clone(),
                    channels: self.scenario.channels(o.round, &o.uavs, &o.tasks, &[]),
                    coalitions: Vec::new(),
                    events: Vec::new(),
                    moves: Vec::new(),
                    trust_changes: Vec::new(),
                    credit_changes: Vec::new(),
                };
                round_scene(&self.scenario, &label, o.round, &unplayed, &BTreeMap::new())
            }
        }
    }

    /// The round about to be played.
    pub fn offer(&self) -> &Offer {
        &self.offer
    }

    /// Rounds in the episode.
    pub fn rounds(&self) -> u32 {
        self.rounds
    }

    /// Every UAV's credit and trust now.
    pub fn standings(&self) -> &BTreeMap<UavId, Standing> {
        &self.standings
    }

    /// The scenario.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// Plays the offered round with each UAV of `answers` answering that task's proposal only
    /// and every other UAV answering none, then offers the next round. An answer to a task the
    /// UAV was not offered is an error naming both.
    pub fn step(&mut self, answers: &BTreeMap<UavId, TaskId>) -> Result<StepResult, GameError> {
        let offer = &self.offer;
        for (&uav, &task) in answers {
            let offered = offer
                .proposals
                .get(&uav)
                .is_some_and(|ps| ps.iter().any(|p| p.task == task));
            if !offered {
                return Err(GameError::BadTask {
                    task,
                    reason: format!("UAV {uav} answered a proposal it was not offered"),
                });
            }
        }
        let declines: Vec<(TaskId, UavId)> = offer
            .proposals
            .iter()
            .flat_map(|(&uav, ps)| {
                ps.iter()
                    .filter(move |p| answers.get(&uav) != Some(&p.task))
                    .map(move |p| (p.task, uav))
            })
            .collect();
        let round = offer.round;
        let before = self.standings.clone();
        let played = play_round_declining(
            &self.scenario,
            round,
            &self.method,
            &declines,
            &mut self.standings,
        )?;
        let credit_gain: BTreeMap<UavId, f64> = self
            .standings
            .iter()
            .map(|(&u, s)| (u, s.credit - before[&u].credit))
            .collect();
        let mut rewards = credit_gain.clone();
        if self.reward == Reward::Utility {
            let alpha4 = self.scenario.game().alpha4;
            for c in played.coalitions.iter().filter(|c| c.outcome.is_some()) {
                let Some(task) = played.tasks.iter().find(|t| t.id == c.coalition.task) else {
                    continue;
                };
                for &m in c
                    .coalition
                    .members
                    .iter()
                    .filter(|&&m| m != c.coalition.leader)
                {
                    if let Some(u) = played.uavs.iter().find(|u| u.id == m) {
                        let travel_s = u.position.distance(task.position) / u.speed_mps;
                        *rewards.entry(m).or_default() -= alpha4 * travel_s;
                    }
                }
            }
        }
        let done = round >= self.rounds;
        self.offer = offer_of(&self.scenario, round + 1, &self.standings);
        let coalitions = played.coalitions.clone();
        self.last = Some((round, played));
        Ok(StepResult {
            round,
            rewards,
            credit_gain,
            coalitions,
            done,
        })
    }
}

/// The draws of `round` and the proposals each UAV could answer.
fn offer_of(scenario: &Scenario, round: u32, standings: &BTreeMap<UavId, Standing>) -> Offer {
    let uavs = scenario.uavs_for_round(round, standings);
    let tasks = scenario.tasks_for_round(round, &uavs);
    let channels = scenario.channels(round, &uavs, &tasks, &[]);
    let problem = scenario.problem(&uavs, &tasks, &channels);
    let mut proposals: BTreeMap<UavId, Vec<Proposal>> =
        uavs.iter().map(|u| (u.id, Vec::new())).collect();
    let mut by_id: Vec<&Task> = tasks.iter().collect();
    by_id.sort_by_key(|t| t.id);
    for t in by_id {
        for b in bidders_for(&problem, t, &BTreeSet::new()) {
            let Some(u) = uavs.iter().find(|u| u.id == b) else {
                continue;
            };
            let Some(leader) = uavs.iter().find(|l| l.id == t.leader) else {
                continue;
            };
            let distance_m = u.position.distance(t.position);
            let (pay, share) = pair_terms(t, leader, u, scenario.resources());
            proposals.entry(b).or_default().push(Proposal {
                task: t.id,
                leader: t.leader,
                requirement: t.requirement.clone(),
                distance_m,
                travel_s: distance_m / u.speed_mps,
                pay,
                share,
            });
        }
    }
    Offer {
        round,
        uavs,
        tasks,
        proposals,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::game::Method;
    use crate::scenario::resolve;

    /// Without declines a round is `rounds::run`'s; a UAV that answers nothing serves in
    /// nothing; the same answers give the same rewards.
    #[test]
    fn declines_are_the_only_difference() {
        let s = resolve("paper").unwrap();
        let reference = super::super::run(&s, 1, &[Method::MergeSplit]).unwrap();
        let mut standings = starting_standings(&s);
        let by = FormBy::from(Method::MergeSplit);
        let played = play_round_declining(&s, 1, &by, &[], &mut standings).unwrap();
        let members = |cs: &[RoundCoalition]| -> Vec<Vec<UavId>> {
            cs.iter().map(|c| c.coalition.members.clone()).collect()
        };
        assert_eq!(members(&played.coalitions), members(&reference.coalitions));
        let mut e = Episode::new(&s, Method::MergeSplit, 3, Reward::Utility);
        let none = e.clone().step(&BTreeMap::new()).unwrap();
        assert!(none
            .coalitions
            .iter()
            .all(|c| c.coalition.members.len() == 1));
        let mut twin = e.clone();
        for round in 1..=3 {
            let answers: BTreeMap<UavId, TaskId> = e
                .offer()
                .proposals
                .iter()
                .filter_map(|(&u, ps)| ps.first().map(|p| (u, p.task)))
                .collect();
            let (a, b) = (e.step(&answers).unwrap(), twin.step(&answers).unwrap());
            assert_eq!(a.round, round);
            assert_eq!(a.done, round == 3);
            assert_eq!(a.rewards, b.rewards);
            for c in &a.coalitions {
                for m in &c.coalition.members {
                    assert!(*m == c.coalition.leader || answers.get(m) == Some(&c.coalition.task));
                }
            }
        }
    }

    #[test]
    fn an_answer_not_offered_is_an_error() {
        let s = resolve("paper").unwrap();
        let mut e = Episode::new(&s, Method::MergeSplit, 2, Reward::Credit);
        let leader = e.offer().tasks[0].leader;
        let task = e.offer().tasks[0].id;
        let err = e.step(&BTreeMap::from([(leader, task)])).unwrap_err();
        assert!(err.to_string().contains(&format!("UAV {leader}")), "{err}");
    }
}
