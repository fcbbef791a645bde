//! Rounds mode: the paper's experiment without physics (MODEL.md §9).
//!
//! An operation round places the UAVs and targets, draws resources and requirements, forms the
//! coalitions (every target's leader negotiating together), executes them and updates the credits.
//! Credits persist across rounds; everything else is redrawn unless the scenario fixes it. Each
//! method compared keeps its own credits but sees the same draws, so `--compare` is paired.

use crate::comms::{self, Relay};
use crate::game::{
    coverage_table, execute, form_coalitions, update_credits, Channels, Coalition, CoverageRow,
    GameError, Method, Outcome, Problem,
};
use crate::model::{ResourceType, Task, TaskId, Uav, UavId};
use crate::scenario::Scenario;
use crate::scene::{
    Scene, SceneCoalition, SceneSource, SceneTarget, SceneUav, SourceError, Step, TargetStatus,
    UavState,
};
use glam::DVec3;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

/// One coalition of one round under one method.
#[derive(Clone, Debug, PartialEq)]
pub struct RoundCoalition {
    /// Operation round, from 1.
    pub round: u32,
    /// The method that formed it.
    pub method: Method,
    /// The coalition.
    pub coalition: Coalition,
    /// Table 1's rows for it.
    pub table: Vec<CoverageRow>,
    /// The execution, when the coalition was formed.
    pub outcome: Option<Outcome>,
    /// Request rounds the negotiation took.
    pub negotiation_rounds: u32,
}

/// One UAV's credit after a round (round 0: the starting credits).
#[derive(Clone, Debug, PartialEq)]
pub struct CreditRow {
    /// Operation round.
    pub round: u32,
    /// The method whose credit trajectory this is.
    pub method: Method,
    /// The UAV.
    pub uav: UavId,
    /// Its credit.
    pub credit: f64,
    /// Whether it is selfish.
    pub selfish: bool,
}

/// Everything a rounds run produced.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RoundsResult {
    /// Per round, method and task.
    pub coalitions: Vec<RoundCoalition>,
    /// Per round, method and UAV.
    pub credits: Vec<CreditRow>,
}

impl RoundsResult {
    /// Mean E.F. of the formed coalitions of `method`, or `None` if none formed.
    pub fn mean_efficiency_factor(&self, method: Method) -> Option<f64> {
        let ef: Vec<f64> = self
            .coalitions
            .iter()
            .filter(|c| c.method == method && c.coalition.formed && !c.coalition.alone)
            .map(|c| c.coalition.efficiency_factor)
            .collect();
        (!ef.is_empty()).then(|| ef.iter().sum::<f64>() / ef.len() as f64)
    }

    /// Final credits of `method`, by UAV.
    pub fn final_credits(&self, method: Method) -> BTreeMap<UavId, f64> {
        let last = self
            .credits
            .iter()
            .filter(|c| c.method == method)
            .map(|c| c.round)
            .max()
            .unwrap_or(0);
        self.credits
            .iter()
            .filter(|c| c.method == method && c.round == last)
            .map(|c| (c.uav, c.credit))
            .collect()
    }

    /// `rounds.csv`: one row per round, method and coalition.
    pub fn rounds_csv(&self) -> String {
        let mut s = String::from(
            "round,method,task,leader,members,value,efficiency_factor,covers,formed,snr,completed,negotiation_rounds\n",
        );
        for r in &self.coalitions {
            let c = &r.coalition;
            let members: Vec<String> = c.members.iter().map(|m| m.to_string()).collect();
            let completed = r.outcome.as_ref().is_some_and(|o| o.completed());
            let _ = writeln!(
                s,
                "{},{},{},{},{},{},{},{},{},{},{},{}",
                r.round,
                r.method,
                c.task,
                c.leader,
                members.join(" "),
                c.value.total,
                c.efficiency_factor,
                c.covers,
                c.formed,
                c.value.snr,
                completed,
                r.negotiation_rounds
            );
        }
        s
    }

    /// `credits.csv`: one row per round, method and UAV.
    pub fn credits_csv(&self) -> String {
        let mut s = String::from("round,method,uav,credit,selfish\n");
        for c in &self.credits {
            let _ = writeln!(
                s,
                "{},{},{},{},{}",
                c.round, c.method, c.uav, c.credit, c.selfish
            );
        }
        s
    }

    /// Writes `rounds.csv` and `credits.csv` into `dir` (created if needed), each atomically.
    pub fn write(&self, dir: &Path) -> std::io::Result<()> {
        std::fs::create_dir_all(dir)?;
        write_atomic(&dir.join("rounds.csv"), &self.rounds_csv())?;
        write_atomic(&dir.join("credits.csv"), &self.credits_csv())
    }
}

/// Writes `text` to `path` through a temporary file and a rename.
pub fn write_atomic(path: &Path, text: &str) -> std::io::Result<()> {
    let tmp = path.with_extension("tmp");
    std::fs::write(&tmp, text)?;
    std::fs::rename(&tmp, path)
}

/// Runs `rounds` operation rounds of `scenario` with each of `methods`.
pub fn run(
    scenario: &Scenario,
    rounds: u32,
    methods: &[Method],
) -> Result<RoundsResult, GameError> {
    let mut out = RoundsResult::default();
    for &method in methods {
        let mut credits: BTreeMap<UavId, f64> =
            scenario.fleet.iter().map(|u| (u.id, u.credit)).collect();
        let selfish: BTreeMap<UavId, bool> = scenario
            .fleet
            .iter()
            .map(|u| (u.id, u.behaviour.is_selfish()))
            .collect();
        let push_credits = |out: &mut RoundsResult, round: u32, credits: &BTreeMap<UavId, f64>| {
            out.credits
                .extend(credits.iter().map(|(&uav, &credit)| CreditRow {
                    round,
                    method,
                    uav,
                    credit,
                    selfish: selfish[&uav],
                }));
        };
        push_credits(&mut out, 0, &credits);
        for round in 1..=rounds {
            let played = play_round(scenario, round, method, &mut credits)?;
            out.coalitions.extend(played.coalitions);
            push_credits(&mut out, round, &credits);
        }
    }
    Ok(out)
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
}

/// Plays operation round `round` with `method`: draws the fleet and tasks, forms and executes the
/// coalitions and updates `credits` in place (the body of [`run`], shared with [`RoundScenes`]).
pub fn play_round(
    scenario: &Scenario,
    round: u32,
    method: Method,
    credits: &mut BTreeMap<UavId, f64>,
) -> Result<PlayedRound, GameError> {
    let uavs = scenario.uavs_for_round(round, credits);
    let tasks = scenario.tasks_for_round(round, &uavs);
    let channels = Channels::drawn(scenario.seed, round);
    let problem = problem_of(scenario, &uavs, &tasks, &channels);
    let formation = form_coalitions(&problem, method)?;
    let mut outcomes = Vec::new();
    let mut coalitions = Vec::new();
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
        let table = coverage_table(task, &members, &scenario.resources);
        let outcome = c
            .formed
            .then(|| execute(task, &members, &scenario.resources));
        outcomes.extend(outcome.clone());
        coalitions.push(RoundCoalition {
            round,
            method,
            coalition: c,
            table,
            outcome,
            negotiation_rounds: formation.negotiation_rounds,
        });
    }
    let task_refs: Vec<&Task> = tasks.iter().collect();
    update_credits(
        credits,
        &outcomes,
        &task_refs,
        &scenario.resources,
        scenario.game.initial_credit,
    );
    Ok(PlayedRound {
        uavs,
        tasks,
        channels,
        coalitions,
    })
}

/// The formation problem of one round's draws.
fn problem_of<'a>(
    scenario: &'a Scenario,
    uavs: &'a [Uav],
    tasks: &'a [Task],
    channels: &'a Channels,
) -> Problem<'a> {
    Problem {
        resources: &scenario.resources,
        uavs,
        tasks,
        base: scenario.base,
        field_radius_m: scenario.field.radius_m,
        game: &scenario.game,
        comms: &scenario.comms,
        channels,
        busy: &[],
    }
}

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
    credits: BTreeMap<UavId, f64>,
}

impl RoundScenes {
    /// A source of `rounds` operation rounds of `scenario` under `method`.
    pub fn new(scenario: Scenario, method: Method, rounds: u32) -> Self {
        let credits = scenario.fleet.iter().map(|u| (u.id, u.credit)).collect();
        RoundScenes {
            scenario,
            method,
            rounds,
            next: 1,
            credits,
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
            let relays: Vec<Relay> = members
                .iter()
                .map(|u| {
                    let ch = problem.channel(task, u);
                    Relay {
                        h_tu: ch.h_tu,
                        h_ub: ch.h_ub,
                        noise: u.noise,
                        power_max_w: u.power_max_w,
                    }
                })
                .collect();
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
        Ok(Scene {
            time_s: round as f64,
            title: format!("{} · round {round} · {}", s.name, self.method),
            field: s.field,
            base: s.base.position,
            resource_names: s.resources.iter().map(|r| r.name.clone()).collect(),
            uavs,
            targets,
            coalitions,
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
        let played = play_round(&self.scenario, round, self.method, &mut self.credits)?;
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
        let credits = self.credits.iter().map(|(&u, &c)| (u, c)).collect();
        Ok(Some(Step {
            scene,
            events,
            credits,
        }))
    }

    fn continuous(&self) -> bool {
        false
    }
}

/// Table 1 for one coalition, as the paper prints it, followed by its E.F.
pub fn format_table(r: &RoundCoalition, resources: &[ResourceType]) -> String {
    let c = &r.coalition;
    let members: Vec<String> = c.members.iter().map(|m| format!("U{m}")).collect();
    let mut s = String::new();
    let status = if c.alone {
        "leader covers the task alone"
    } else if c.formed {
        "formed"
    } else {
        "no feasible coalition"
    };
    let _ = writeln!(
        s,
        "round {} · {} · task {} · S{} = {{{}}} · v = {:.3} · SNR = {:.3} · {}",
        r.round,
        r.method,
        c.task,
        c.task,
        members.join(", "),
        c.value.total,
        c.value.snr,
        status
    );
    if let Some(p) = &c.infeasible_proposal {
        let p: Vec<String> = p.iter().map(|m| format!("U{m}")).collect();
        let _ = writeln!(s, "  best proposal {{{}}} was infeasible", p.join(", "));
    }
    let _ = writeln!(
        s,
        "  {:<10} {:>10} {:>10} {:>3} {:>7}",
        "resource", "available", "required", "≥", "ratio"
    );
    for row in &r.table {
        let _ = writeln!(
            s,
            "  {:<10} {:>10.2} {:>10.2} {:>3} {:>7.2}",
            resources[row.resource].name,
            row.available,
            row.required,
            if row.covers { "✓" } else { "✗" },
            row.ratio
        );
    }
    let _ = writeln!(s, "  E.F. = {:.2}", c.efficiency_factor);
    s
}
