//! Rounds mode: the paper's experiment without physics (MODEL.md §9).
//!
//! An operation round places the UAVs and targets, draws resources and requirements, forms the
//! coalitions (every target's leader negotiating together), executes them and updates the credits.
//! Credits persist across rounds; everything else is redrawn unless the scenario fixes it. Each
//! method compared keeps its own credits but sees the same draws, so `--compare` is paired.
//! It depends on the scenario, the game and the scene types; never on physics, the mission or
//! rendering.

mod episode;
mod result;
mod scenes;

pub use episode::{Episode, Offer, Proposal, Reward, StepResult};
pub use result::{
    format_table, CreditCsvRow, CreditRow, RoundCoalition, RoundMemberRow, RoundsCsvRow,
    RoundsResult,
};
pub use scenes::RoundScenes;

use crate::game::{
    coverage_table, execute_spending, explain_parts, form_coalitions_by, settle, Attempt, Channels,
    Coalition, Explanation, FormBy, GameError, Method, Move, NegotiationEvent, Problem, StopCheck,
    TrustUpdate,
};
use crate::model::{Standing, Task, TaskId, Trust, Uav, UavId};
use crate::scenario::Scenario;
use std::collections::BTreeMap;

/// Runs `rounds` operation rounds of `scenario` with each of `methods`.
pub fn run(
    scenario: &Scenario,
    rounds: u32,
    methods: &[Method],
) -> Result<RoundsResult, GameError> {
    run_until_stopped(scenario, rounds, methods, || false)
}

/// [`run`] that asks `stop` before every round and inside each round's negotiation (before every
/// merge-and-split move and request round, so a round over 100 000 UAVs stops within about a
/// second) and, once it says true, returns the rounds played so far, each complete: a round
/// stopped midway is dropped whole (`covey rounds` on SIGINT/SIGTERM; see
/// [`RoundsResult::rounds_played`]). The methods run one after another, so a later method may
/// have played fewer rounds, or none.
pub fn run_until_stopped(
    scenario: &Scenario,
    rounds: u32,
    methods: &[Method],
    stop: impl Fn() -> bool + Sync,
) -> Result<RoundsResult, GameError> {
    let by: Vec<FormBy> = methods.iter().copied().map(FormBy::from).collect();
    run_by(scenario, rounds, &by, stop)
}

/// [`run_until_stopped`] with any formation methods, covey's or the caller's own
/// ([`FormBy::Custom`]: a Python function through `covey.rounds(compare=[f])`); each is
/// recorded under its [`FormBy::label`].
pub fn run_by(
    scenario: &Scenario,
    rounds: u32,
    methods: &[FormBy],
    stop: impl Fn() -> bool + Sync,
) -> Result<RoundsResult, GameError> {
    let mut out = RoundsResult::default();
    for by in methods {
        if stop() {
            break;
        }
        let method = by.label();
        let mut standings = starting_standings(scenario);
        let selfish: BTreeMap<UavId, bool> = scenario
            .fleet()
            .iter()
            .map(|u| (u.id, u.behaviour.is_selfish()))
            .collect();
        // Each UAV's starting credit plus every `ΔC_i` since, never rescaled.
        let mut raw: BTreeMap<UavId, f64> = standings.iter().map(|(&u, s)| (u, s.credit)).collect();
        let push_credits = |out: &mut RoundsResult,
                            round: u32,
                            standings: &BTreeMap<UavId, Standing>,
                            raw: &BTreeMap<UavId, f64>| {
            let pooled = crate::game::pooled_share(
                scenario.game().expect_prior,
                standings.iter().map(|(&u, s)| (u, s.trust)),
            );
            out.credits
                .extend(standings.iter().map(|(&uav, s)| CreditRow {
                    round,
                    method: method.clone(),
                    uav,
                    credit: s.credit,
                    raw_credit: raw[&uav],
                    trust: s.trust,
                    trust_value: scenario.game().trust_of(s.trust),
                    expected: s.trust.expected().unwrap_or(pooled),
                    selfish: selfish[&uav],
                }));
        };
        push_credits(&mut out, 0, &standings, &raw);
        for round in 1..=rounds {
            if stop() {
                break;
            }
            let played = match play(
                scenario,
                round,
                by,
                &[],
                &mut standings,
                Some(StopCheck(&stop)),
            ) {
                Err(GameError::Stopped) => break,
                played => played?,
            };
            out.coalitions.extend(played.coalitions);
            for c in &played.credit_changes {
                *raw.entry(c.uav).or_default() += c.gain;
            }
            push_credits(&mut out, round, &standings, &raw);
        }
    }
    Ok(out)
}

/// Every UAV's credit and trust before the first round: the plan's credit, no trust evidence.
pub fn starting_standings(scenario: &Scenario) -> BTreeMap<UavId, Standing> {
    scenario
        .fleet()
        .iter()
        .map(|u| {
            (
                u.id,
                Standing {
                    credit: u.credit,
                    trust: Trust::default(),
                },
            )
        })
        .collect()
}

/// One operation round as played: the draws, the coalitions and the credits before it.
#[derive(Clone, Debug)]
pub struct PlayedRound {
    /// The fleet as drawn for the round (credits as before the round).
    pub uavs: Vec<Uav>,
    /// The round's tasks with their leaders.
    pub tasks: Vec<Task>,
    /// The channel source of the round.
    pub channels: Channels,
    /// Per task, the coalition, its table and its execution.
    pub coalitions: Vec<RoundCoalition>,
    /// The negotiation's events, in order (what "why this coalition" is built from).
    pub events: Vec<NegotiationEvent>,
    /// The leaders' accepted merge-and-split moves, by (request round, task).
    pub moves: Vec<(u32, TaskId, Vec<Move>)>,
    /// The members' trust changes after the executions (MODEL.md §7b), in coalition order.
    pub trust_changes: Vec<TrustUpdate>,
    /// Every UAV's credit change (MODEL.md §7a): `ΔC_i` before the min–max rescale beside the
    /// credit after it; empty when nothing counted for credit.
    pub credit_changes: Vec<crate::game::CreditUpdate>,
}

impl PlayedRound {
    /// Why task `task`'s coalition is what it is (built on demand: only scenes draw it).
    pub fn explain(&self, task: TaskId) -> Option<Explanation> {
        let coalitions: Vec<&Coalition> = self.coalitions.iter().map(|rc| &rc.coalition).collect();
        explain_parts(&coalitions, &self.events, &self.moves, task)
    }

    /// Every coalition's explanation, by task (what a scene's "why this coalition" shows).
    pub fn explanations(&self) -> BTreeMap<TaskId, Explanation> {
        self.coalitions
            .iter()
            .filter_map(|rc| {
                let task = rc.coalition.task;
                self.explain(task).map(|e| (task, e))
            })
            .collect()
    }
}

/// Plays operation round `round` with `method`: draws the fleet and tasks, forms and executes the
/// coalitions and updates the credits and trust of `standings` in place (the body of [`run`],
/// shared with [`RoundScenes`]).
pub fn play_round(
    scenario: &Scenario,
    round: u32,
    method: &FormBy,
    standings: &mut BTreeMap<UavId, Standing>,
) -> Result<PlayedRound, GameError> {
    play_round_declining(scenario, round, method, &[], standings)
}

/// [`play_round`] with the followers of `declines` not answering those tasks' proposals (the
/// choices of learning followers, [`Episode`]).
pub fn play_round_declining(
    scenario: &Scenario,
    round: u32,
    method: &FormBy,
    declines: &[(TaskId, UavId)],
    standings: &mut BTreeMap<UavId, Standing>,
) -> Result<PlayedRound, GameError> {
    play(scenario, round, method, declines, standings, None)
}

/// The body of [`play_round_declining`], asking `stop` inside the negotiation; `standings` are
/// untouched when it stops ([`GameError::Stopped`]).
fn play(
    scenario: &Scenario,
    round: u32,
    method: &FormBy,
    declines: &[(TaskId, UavId)],
    standings: &mut BTreeMap<UavId, Standing>,
    stop: Option<StopCheck<'_>>,
) -> Result<PlayedRound, GameError> {
    let uavs = scenario.uavs_for_round(round, standings);
    let tasks = scenario.tasks_for_round(round, &uavs);
    let channels = scenario.channels(round, &uavs, &tasks, &[]);
    let problem = Problem {
        declines,
        stop,
        time_s: f64::from(round),
        ..scenario.problem(&uavs, &tasks, &channels)
    };
    let formation = form_coalitions_by(&problem, method.former())?;
    let mut outcomes = Vec::new();
    let mut coalitions = Vec::new();
    let (events, moves) = (formation.events, formation.moves);
    for c in formation.coalitions {
        let members: Vec<_> = c
            .members
            .iter()
            .map(|&id| problem.uav(id))
            .collect::<Result<_, _>>()?;
        let task = tasks
            .iter()
            .find(|t| t.id == c.task)
            .expect("a coalition's task is a task of the round");
        let table = coverage_table(task, &members, scenario.resources());
        let outcome = c.formed.then(|| {
            execute_spending(
                task,
                &members,
                scenario.resources(),
                Attempt {
                    seed: scenario.seed(),
                    attempt: u64::from(round),
                },
                scenario.game().shortfall_spends,
            )
        });
        outcomes.extend(outcome.clone());
        coalitions.push(RoundCoalition {
            round,
            method: method.label(),
            coalition: c,
            table,
            outcome,
            negotiation_rounds: formation.negotiation_rounds,
        });
    }
    let task_refs: Vec<&Task> = tasks.iter().collect();
    let settled = settle(
        standings,
        &outcomes,
        &task_refs,
        scenario.resources(),
        scenario.game(),
    );
    Ok(PlayedRound {
        uavs,
        tasks,
        channels,
        coalitions,
        events,
        moves,
        trust_changes: settled.trust,
        credit_changes: settled.credits,
    })
}
