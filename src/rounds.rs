//! Rounds mode: the paper's experiment without physics (MODEL.md §9).
//!
//! An operation round places the UAVs and targets, draws resources and requirements, forms the
//! coalitions (every target's leader negotiating together), executes them and updates the credits.
//! Credits persist across rounds; everything else is redrawn unless the scenario fixes it. Each
//! method compared keeps its own credits but sees the same draws, so `--compare` is paired.

use crate::game::{
    coverage_table, execute, form_coalitions, update_credits, Channels, Coalition, CoverageRow,
    GameError, Method, Outcome, Problem,
};
use crate::model::{ResourceType, Task, UavId};
use crate::scenario::Scenario;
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
            let uavs = scenario.uavs_for_round(round, &credits);
            let tasks = scenario.tasks_for_round(round, &uavs);
            let channels = Channels::drawn(scenario.seed, round);
            let problem = Problem {
                resources: &scenario.resources,
                uavs: &uavs,
                tasks: &tasks,
                base: scenario.base,
                field_radius_m: scenario.field.radius_m,
                game: &scenario.game,
                comms: &scenario.comms,
                channels: &channels,
                busy: &[],
            };
            let formation = form_coalitions(&problem, method)?;
            let mut outcomes = Vec::new();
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
                out.coalitions.push(RoundCoalition {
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
                &mut credits,
                &outcomes,
                &task_refs,
                &scenario.resources,
                scenario.game.initial_credit,
            );
            push_credits(&mut out, round, &credits);
        }
    }
    Ok(out)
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
