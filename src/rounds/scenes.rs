//! Rounds mode as a scene source: one [`Step`] per operation round, for the renderer and the
//! window. It depends on the rounds themselves, the game and the scene types, never on rendering.

use super::{play_round, starting_standings, PlayedRound};
use crate::comms;
use crate::game::{Explanation, FormBy, Method};
use crate::model::{Standing, TaskId, Uav, UavId};
use crate::scenario::Scenario;
use crate::scene::{
    Evidence, Mark, Scene, SceneCoalition, SceneSource, SceneTarget, SceneUav, SourceError, Step,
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
    /// Whether each round is preceded by a frame per negotiation (request) round.
    negotiation_steps: bool,
    /// Steps made but not yet returned (a round's negotiation frames, then the round).
    queued: std::collections::VecDeque<Step>,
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
            negotiation_steps: false,
            queued: std::collections::VecDeque::new(),
        }
    }

    /// This source with a frame for each request round of each operation round's negotiation
    /// before the round itself: request round `k` of `K` of round `r` at `t = r − 1 + k / (K + 1)`,
    /// each leader's proposal of that request round drawn as its coalition (negotiating).
    pub fn with_negotiation_steps(mut self) -> Self {
        self.negotiation_steps = true;
        self
    }

    /// The frames of round `round`'s negotiation: one per request round, built on the round's
    /// scene with each leader's proposal of that request round as its coalition.
    fn negotiation(
        &self,
        round: u32,
        played: &PlayedRound,
        whys: &BTreeMap<TaskId, Explanation>,
        scene: &Scene,
        credits: &[(UavId, f64)],
        trust: &[(UavId, f64)],
    ) -> Result<Vec<Step>, SourceError> {
        let s = &self.scenario;
        let problem = s.problem(&played.uavs, &played.tasks, &played.channels);
        let k_max = played
            .coalitions
            .iter()
            .filter_map(|rc| whys.get(&rc.coalition.task).map(|w| w.steps.len()))
            .max()
            .unwrap_or(0);
        let mut out = Vec::new();
        for k in 0..k_max {
            let mut coalitions = Vec::new();
            let mut proposed: BTreeMap<UavId, (TaskId, bool)> = BTreeMap::new();
            for rc in &played.coalitions {
                let why = whys.get(&rc.coalition.task);
                let Some(step) = why.and_then(|w| w.steps.get(k)) else {
                    continue;
                };
                let mut members = step.members.clone();
                members.sort_unstable();
                let uavs: Vec<&Uav> = members
                    .iter()
                    .map(|&id| problem.uav(id))
                    .collect::<Result<_, _>>()?;
                let Some(task) = played.tasks.iter().find(|t| t.id == step.task) else {
                    continue;
                };
                let bf = comms::solve(&problem.relays(task, &uavs), s.base().noise, s.comms())
                    .map_err(|error| SourceError::Comms {
                        task: step.task,
                        error,
                    })?;
                for &m in &members {
                    proposed.insert(m, (step.task, m == rc.coalition.leader));
                }
                let table = crate::game::coverage_table(task, &uavs, s.resources());
                coalitions.push(SceneCoalition {
                    task: step.task,
                    leader: rc.coalition.leader,
                    covers: table.iter().all(|r| r.covers),
                    members,
                    relay_power_w: bf.power_w,
                    snr: bf.snr,
                    efficiency_factor: crate::game::efficiency_factor(task, &uavs, s.resources()),
                    table,
                    delivered: None,
                    value: step.value,
                    terms: Default::default(),
                    why: why.cloned(),
                    colour: SceneCoalition::own_colour(step.task),
                });
            }
            let t = round as f64 - 1.0 + (k + 1) as f64 / (k_max + 1) as f64;
            let mut sc = scene.clone();
            sc.time_s = t;
            sc.title = format!(
                "{} · round {round} · negotiation step {}/{k_max} · {}",
                s.name(),
                k + 1,
                self.method
            );
            for u in &mut sc.uavs {
                let p = proposed.get(&u.id);
                u.state = if p.is_some() {
                    UavState::Negotiating
                } else {
                    UavState::Searching
                };
                u.coalition = p.map(|p| p.0);
                u.leader = p.is_some_and(|p| p.1);
            }
            for target in &mut sc.targets {
                target.status = TargetStatus::Detected;
            }
            sc.coalitions = coalitions;
            out.push(Step {
                marks: Vec::new(),
                scene: sc,
                events: vec![(t, format!("round {round}: request round {}", k + 1))],
                credits: credits.to_vec(),
                trust: trust.to_vec(),
                evidence: Vec::new(),
            });
        }
        Ok(out)
    }

    /// The scene of a played round, its coalitions explained by `whys`.
    fn scene(
        &self,
        round: u32,
        played: &PlayedRound,
        whys: &BTreeMap<TaskId, Explanation>,
    ) -> Result<Scene, SourceError> {
        round_scene(
            &self.scenario,
            &self.method.to_string(),
            round,
            played,
            whys,
        )
    }
}

/// The scene of round `round` of `s` as played (`played`), its coalitions explained by `whys`,
/// titled with the method's name `method` (see [`RoundScenes`] for the states drawn).
pub fn round_scene(
    s: &Scenario,
    method: &str,
    round: u32,
    played: &PlayedRound,
    whys: &BTreeMap<TaskId, Explanation>,
) -> Result<Scene, SourceError> {
    let problem = s.problem(&played.uavs, &played.tasks, &played.channels);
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
        let bf = comms::solve(&relays, s.base().noise, s.comms()).map_err(|error| {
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
                delivered: rc.outcome.as_ref().map(delivered),
                covers: c.covers,
                value: c.value.total,
                terms: c.value.terms,
                why: whys.get(&c.task).cloned(),
                colour: SceneCoalition::own_colour(c.task),
            });
        }
    }
    coalitions.sort_by_key(|c| c.task);
    let mut uavs: Vec<SceneUav> = played
        .uavs
        .iter()
        .zip(s.fleet())
        .map(|(u, plan)| {
            let m = membership.get(&u.id);
            SceneUav {
                id: u.id,
                position: u.position,
                velocity: DVec3::ZERO,
                state: m.map_or(UavState::Searching, |m| m.2),
                coalition: m.filter(|m| m.2 == UavState::Executing).map(|m| m.0),
                leader: m.is_some_and(|m| m.1),
                sensor: plan.sensor,
                resources: u.resources.clone(),
                credit: u.credit,
                selfish: u.behaviour.is_selfish(),
                attitude: None,
            }
        })
        .collect();
    uavs.sort_by_key(|u| u.id);
    let mut targets: Vec<SceneTarget> = s
        .targets()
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
    let title = format!("{} · round {round} · {method}", s.name());
    Ok(Scene {
        uavs,
        targets,
        coalitions,
        ..Scene::header(
            round as f64,
            title,
            *s.field(),
            s.base(),
            s.resources(),
            s.shared_obstacles(),
            s.mean_uav_radius_m(),
        )
    })
}

impl SceneSource for RoundScenes {
    fn next_step(&mut self) -> Result<Option<Step>, SourceError> {
        if let Some(step) = self.queued.pop_front() {
            return Ok(Some(step));
        }
        if self.next > self.rounds {
            return Ok(None);
        }
        let round = self.next;
        self.next += 1;
        let before_credits: Vec<(UavId, f64)> =
            self.standings.iter().map(|(&u, s)| (u, s.credit)).collect();
        let before_trust: Vec<(UavId, f64)> = self
            .standings
            .iter()
            .map(|(&u, s)| (u, self.scenario.game().trust_of(s.trust)))
            .collect();
        let played = play_round(
            &self.scenario,
            round,
            &FormBy::from(self.method),
            &mut self.standings,
        )?;
        let whys = played.explanations();
        let scene = self.scene(round, &played, &whys)?;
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
            .map(|(&u, s)| (u, self.scenario.game().trust_of(s.trust)))
            .collect();
        let mut marks = vec![(t, Mark::Detection)];
        if played.coalitions.iter().any(|rc| rc.coalition.formed) {
            marks.push((t, Mark::Formation));
        }
        if played.coalitions.iter().any(|rc| rc.outcome.is_some()) {
            marks.push((t, Mark::Execution));
        }
        let evidence = played
            .trust_changes
            .iter()
            .map(|c| {
                (
                    t,
                    Evidence {
                        uav: c.uav,
                        delivered: c.delivered,
                        w: c.weight,
                        theirs: c.blamed,
                    },
                )
            })
            .collect();
        let last = Step {
            marks,
            scene,
            events,
            credits,
            trust,
            evidence,
        };
        if !self.negotiation_steps {
            return Ok(Some(last));
        }
        let mut steps = self.negotiation(
            round,
            &played,
            &whys,
            &last.scene,
            &before_credits,
            &before_trust,
        )?;
        steps.push(last);
        self.queued.extend(steps);
        Ok(self.queued.pop_front())
    }

    fn continuous(&self) -> bool {
        false
    }
}

/// Per resource type, what an execution's members delivered, summed.
fn delivered(o: &crate::game::Outcome) -> Vec<f64> {
    let types = o.contributed.first().map_or(0, Vec::len);
    (0..types)
        .map(|j| o.contributed.iter().map(|m| m[j]).sum())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::collect;

    /// With negotiation steps every round is preceded by its request rounds' frames; the round
    /// frames themselves are the plain source's, and the steps' proposals are negotiating.
    #[test]
    fn negotiation_steps_come_before_each_round_and_leave_the_rounds_as_they_were() {
        let s = crate::scenario::resolve("paper").unwrap();
        let plain = collect(&mut RoundScenes::new(s.clone(), Method::MergeSplit, 3), 100).unwrap();
        let mut src = RoundScenes::new(s, Method::MergeSplit, 3).with_negotiation_steps();
        let steps = collect(&mut src, 100).unwrap();
        assert!(steps.frames.len() > plain.frames.len());
        assert!(steps.frames.windows(2).all(|w| w[0].time_s < w[1].time_s));
        let rounds: Vec<&Scene> = steps
            .frames
            .iter()
            .filter(|f| f.time_s.fract() == 0.0)
            .collect();
        assert_eq!(rounds.len(), 3);
        for (a, b) in rounds.iter().zip(&plain.frames) {
            assert_eq!(*a, b);
        }
        let between: Vec<&Scene> = steps
            .frames
            .iter()
            .filter(|f| f.time_s.fract() != 0.0)
            .collect();
        assert!(!between.is_empty());
        for f in between {
            assert!(f.title.contains("negotiation step"), "{}", f.title);
            for c in &f.coalitions {
                for m in &c.members {
                    assert_eq!(f.uav(*m).unwrap().state, UavState::Negotiating);
                }
            }
        }
    }
}
