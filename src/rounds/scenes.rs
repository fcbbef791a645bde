//! Rounds mode as a scene source: one [`Step`] per operation round, for the renderer and the
//! window. It depends on the rounds themselves, the game and the scene types, never on rendering.

use super::{play_round, problem_of, starting_standings, PlayedRound};
use crate::comms;
use crate::game::Method;
use crate::model::{Standing, TaskId, Uav, UavId};
use crate::scenario::Scenario;
use crate::scene::{
    Mark, Scene, SceneCoalition, SceneSource, SceneTarget, SceneUav, SourceError, Step,
    TargetStatus, UavState,
};
use glam::DVec3;
use std::collections::BTreeMap;

/// Rounds mode as a [`SceneSource`]: one [`Step`] per operation round, round `r` at
/// `time_s = r`, credits carried over exactly as [`run`] carries them.
///
/// UAV states: members of a formed coalition are `Executing`, the leader of an unformed one is
/// `Negotiating`, everyone else `Searching`. Target status: `Done` when the execution completed,
/// `Failed` when it fell short, `Detected` when no coalition formed. Each UAV's credit is the one
/// it formed with (before the round's update); the step's credits are those after it. Relay
/// powers come from `comms::solve` over the members' channels of the round.
pub struct RoundScenes {
    scenario: Scenario,
    method: Method,
    rounds: u32,
    next: u32,
    standings: BTreeMap<UavId, Standing>,
}

impl RoundScenes {
    /// A source of `rounds` operation rounds of `scenario` under `method`.
    pub fn new(scenario: Scenario, method: Method, rounds: u32) -> Self {
        RoundScenes {
            standings: starting_standings(&scenario),
            scenario,
            method,
            rounds,
            next: 1,
        }
    }

    /// The scene of a played round.
    fn scene(&self, round: u32, played: &PlayedRound) -> Result<Scene, SourceError> {
        let s = &self.scenario;
        let problem = problem_of(s, &played.uavs, &played.tasks, &played.channels);
        let mut coalitions = Vec::new();
        let mut membership: BTreeMap<UavId, (TaskId, bool, UavState)> = BTreeMap::new();
        let mut status: BTreeMap<TaskId, TargetStatus> = BTreeMap::new();
        for rc in &played.coalitions {
            let c = &rc.coalition;
            let members: Vec<&Uav> = c
                .members
                .iter()
                .map(|&id| problem.uav(id))
                .collect::<Result<_, _>>()?;
            let task = played
                .tasks
                .iter()
                .find(|t| t.id == c.task)
                .expect("a coalition's task is a task of the round");
            let relays = problem.relays(task, &members);
            let bf = comms::solve(&relays, s.base.noise, &s.comms).map_err(|error| {
                SourceError::Comms {
                    task: c.task,
                    error,
                }
            })?;
            let state = if c.formed {
                UavState::Executing
            } else {
                UavState::Negotiating
            };
            for &m in &c.members {
                membership.insert(m, (c.task, m == c.leader, state));
            }
            status.insert(
                c.task,
                match &rc.outcome {
                    Some(o) if o.completed() => TargetStatus::Done,
                    Some(_) => TargetStatus::Failed,
                    None => TargetStatus::Detected,
                },
            );
            if c.formed {
                coalitions.push(SceneCoalition {
                    task: c.task,
                    leader: c.leader,
                    members: c.members.clone(),
                    relay_power_w: bf.power_w,
                    snr: bf.snr,
                    efficiency_factor: c.efficiency_factor,
                    table: rc.table.clone(),
                    covers: c.covers,
                    value: c.value.total,
                    terms: c.value.terms,
                    why: rc.why.clone(),
                });
            }
        }
        coalitions.sort_by_key(|c| c.task);
        let mut uavs: Vec<SceneUav> = played
            .uavs
            .iter()
            .zip(&s.fleet)
            .map(|(u, plan)| {
                let m = membership.get(&u.id);
                SceneUav {
                    id: u.id,
                    position: u.position,
                    velocity: DVec3::ZERO,
                    state: m.map_or(UavState::Searching, |m| m.2),
                    coalition: m.filter(|m| m.2 == UavState::Executing).map(|m| m.0),
                    leader: m.is_some_and(|m| m.1),
                    sensing_radius_m: plan.sensing_radius_m,
                    resources: u.resources.clone(),
                    credit: u.credit,
                    selfish: u.behaviour.is_selfish(),
                    attitude: None,
                }
            })
            .collect();
        uavs.sort_by_key(|u| u.id);
        let mut targets: Vec<SceneTarget> = s
            .targets
            .iter()
            .map(|t| {
                let (position, requirement) = s.target_for_round(t, round);
                SceneTarget {
                    id: t.id,
                    position,
                    requirement,
                    status: status.get(&t.id).copied().unwrap_or(TargetStatus::Detected),
                }
            })
            .collect();
        targets.sort_by_key(|t| t.id);
        let title = format!("{} · round {round} · {}", s.name, self.method);
        Ok(Scene {
            uavs,
            targets,
            coalitions,
            ..Scene::header(round as f64, title, s.field, &s.base, &s.resources)
        })
    }
}

impl SceneSource for RoundScenes {
    fn next_step(&mut self) -> Result<Option<Step>, SourceError> {
        if self.next > self.rounds {
            return Ok(None);
        }
        let round = self.next;
        self.next += 1;
        let played = play_round(&self.scenario, round, self.method, &mut self.standings)?;
        let scene = self.scene(round, &played)?;
        let t = round as f64;
        let mut events = Vec::new();
        for rc in &played.coalitions {
            let c = &rc.coalition;
            let members: Vec<String> = c.members.iter().map(|m| format!("U{m}")).collect();
            let label = format!("S{}{{{}}}", c.task, members.join(","));
            let what = match &rc.outcome {
                Some(o) if o.completed() => "formed, task completed".to_string(),
                Some(o) => format!(
                    "formed, task failed ({} resources short)",
                    o.shortfall.len()
                ),
                None => "no feasible coalition".to_string(),
            };
            events.push((
                t,
                format!(
                    "round {round}: {label} {what}; v = {:.3}, SNR = {:.3}, E.F. = {:.2}",
                    c.value.total, c.value.snr, c.efficiency_factor
                ),
            ));
        }
        let credits = self.standings.iter().map(|(&u, s)| (u, s.credit)).collect();
        let trust = self
            .standings
            .iter()
            .map(|(&u, s)| (u, s.trust.value()))
            .collect();
        let mut marks = vec![(t, Mark::Detection)];
        if played.coalitions.iter().any(|rc| rc.coalition.formed) {
            marks.push((t, Mark::Formation));
        }
        if played.coalitions.iter().any(|rc| rc.outcome.is_some()) {
            marks.push((t, Mark::Execution));
        }
        Ok(Some(Step {
            marks,
            scene,
            events,
            credits,
            trust,
        }))
    }

    fn continuous(&self) -> bool {
        false
    }
}
