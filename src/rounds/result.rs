//! The results of a rounds run: per round, method and task the coalition with its Table-1 rows
//! and execution, the credit trajectories, the rows of their tables (written by the layer above,
//! `runs::tables`), Table 1 as the paper prints it and the run's summary.
//!
//! Plain data and text; no I/O.

use crate::game::{Coalition, CoverageRow, MethodLabel, Outcome};
use crate::io;
use crate::model::{ResourceType, Role, TaskId, Trust, UavId};
use crate::scenario::Scenario;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// One row of `rounds.csv`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RoundsCsvRow {
    /// Operation round, from 1.
    pub round: u32,
    /// The method that formed the coalition.
    pub method: MethodLabel,
    /// The task.
    pub task: TaskId,
    /// Its leader.
    pub leader: UavId,
    /// The untrusted detector that handed the task over, if one did (empty otherwise).
    pub handed_over_from: Option<UavId>,
    /// Members, leader included, ascending, as a JSON array (`"[1,4,5]"`).
    pub members: io::IdList<UavId>,
    /// Coalition value `v(S)`.
    pub value: f64,
    /// E.F. of the coalition.
    pub efficiency_factor: f64,
    /// Every requirement covered.
    pub covers: bool,
    /// A coalition was formed.
    pub formed: bool,
    /// Relay SNR.
    pub snr: f64,
    /// Executed with every requirement met.
    pub completed: bool,
    /// Request rounds the negotiation took.
    pub negotiation_rounds: u32,
}

/// One row of the rounds' `members.csv`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RoundMemberRow {
    /// Operation round.
    pub round: u32,
    /// The method.
    pub method: MethodLabel,
    /// The task.
    pub task: TaskId,
    /// The member.
    pub uav: UavId,
    /// Leader or follower.
    pub role: Role,
}

/// One row of `credits.csv`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CreditCsvRow {
    /// Operation round (0: the starting credits).
    pub round: u32,
    /// The method whose credit trajectory this is.
    pub method: MethodLabel,
    /// The UAV.
    pub uav: UavId,
    /// Its credit (MODEL.md §7a).
    pub credit: f64,
    /// Its trust `(s + a₀) / (s + f + a₀ + b₀)` (MODEL.md §7b).
    pub trust: f64,
    /// `s_i`: promises kept (discounted evidence weights).
    pub s: f64,
    /// `f_i`: promises broken.
    pub f: f64,
    /// `t̂_i`: the expected delivered share (MODEL.md §7c).
    pub expected: f64,
    /// Whether it is selfish.
    pub selfish: bool,
}

/// One coalition of one round under one method.
#[derive(Clone, Debug, PartialEq)]
pub struct RoundCoalition {
    /// Operation round, from 1.
    pub round: u32,
    /// The method that formed it.
    pub method: MethodLabel,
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
    pub method: MethodLabel,
    /// The UAV.
    pub uav: UavId,
    /// Its credit (MODEL.md §7a).
    pub credit: f64,
    /// Its starting credit plus every `ΔC_i` since, never min–max rescaled: what the rescale
    /// does to `credit` (the paper study's `fig4_rescale`). Not written to `credits.csv`.
    pub raw_credit: f64,
    /// Its trust evidence (MODEL.md §7b).
    pub trust: Trust,
    /// Its trust `t_i` under the scenario's prior (MODEL.md §7b).
    pub trust_value: f64,
    /// Its expected delivered share `t̂_i` (MODEL.md §7c).
    pub expected: f64,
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
    /// The coalitions `method` formed with at least one follower (the leader not alone): what
    /// the mean E.F. is over.
    pub fn formed(&self, method: impl Into<MethodLabel>) -> impl Iterator<Item = &RoundCoalition> {
        let method = method.into();
        self.coalitions
            .iter()
            .filter(move |c| c.method == method && c.coalition.formed && !c.coalition.alone)
    }

    /// Mean E.F. of the formed coalitions of `method`, or `None` if none formed.
    pub fn mean_efficiency_factor(&self, method: impl Into<MethodLabel>) -> Option<f64> {
        let ef: Vec<f64> = self
            .formed(method)
            .map(|c| c.coalition.efficiency_factor)
            .collect();
        (!ef.is_empty()).then(|| ef.iter().sum::<f64>() / ef.len() as f64)
    }

    /// Final credits of `method`, by UAV.
    pub fn final_credits(&self, method: impl Into<MethodLabel>) -> BTreeMap<UavId, f64> {
        self.final_rows(method).map(|c| (c.uav, c.credit)).collect()
    }

    /// Final trust of `method`, by UAV.
    pub fn final_trust(&self, method: impl Into<MethodLabel>) -> BTreeMap<UavId, Trust> {
        self.final_rows(method).map(|c| (c.uav, c.trust)).collect()
    }

    /// Tasks of `method` whose coalition executed with every requirement met.
    pub fn completed(&self, method: impl Into<MethodLabel>) -> usize {
        let method = method.into();
        self.coalitions
            .iter()
            .filter(|c| c.method == method && c.outcome.as_ref().is_some_and(|o| o.completed()))
            .count()
    }

    fn final_rows(&self, method: impl Into<MethodLabel>) -> impl Iterator<Item = &CreditRow> {
        let method = method.into();
        let last = self
            .credits
            .iter()
            .filter(|c| c.method == method)
            .map(|c| c.round)
            .max()
            .unwrap_or(0);
        self.credits
            .iter()
            .filter(move |c| c.method == method && c.round == last)
    }

    /// `rounds.csv`'s rows: one per round, method and coalition.
    pub fn round_rows(&self) -> Vec<RoundsCsvRow> {
        self.coalitions
            .iter()
            .map(|r| {
                let c = &r.coalition;
                RoundsCsvRow {
                    round: r.round,
                    method: r.method.clone(),
                    task: c.task,
                    leader: c.leader,
                    handed_over_from: c.handed_over_from,
                    members: io::IdList(c.members.clone()),
                    value: c.value.total,
                    efficiency_factor: c.efficiency_factor,
                    covers: c.covers,
                    formed: c.formed,
                    snr: c.value.snr,
                    completed: r.outcome.as_ref().is_some_and(|o| o.completed()),
                    negotiation_rounds: r.negotiation_rounds,
                }
            })
            .collect()
    }

    /// `members.csv`'s rows: the long form of `rounds.csv`'s `members`, one per round, method,
    /// task and member, the leader's role `leader`.
    pub fn member_rows(&self) -> Vec<RoundMemberRow> {
        self.coalitions
            .iter()
            .flat_map(|r| {
                let c = &r.coalition;
                c.members.iter().map(move |&uav| RoundMemberRow {
                    round: r.round,
                    method: r.method.clone(),
                    task: c.task,
                    uav,
                    role: Role::of(uav, c.leader),
                })
            })
            .collect()
    }

    /// `credits.csv`'s rows: one per round, method and UAV.
    pub fn credit_rows(&self) -> Vec<CreditCsvRow> {
        self.credits
            .iter()
            .map(|c| CreditCsvRow {
                round: c.round,
                method: c.method.clone(),
                uav: c.uav,
                credit: c.credit,
                trust: c.trust_value,
                s: c.trust.s,
                f: c.trust.f,
                expected: c.expected,
                selfish: c.selfish,
            })
            .collect()
    }

    /// The rounds `method` has played (its last credit row's round; 0 before the first).
    pub fn rounds_played(&self, method: impl Into<MethodLabel>) -> u32 {
        let method = method.into();
        self.credits
            .iter()
            .filter(|c| c.method == method)
            .map(|c| c.round)
            .max()
            .unwrap_or(0)
    }

    /// The summary printed after a run of `rounds` rounds of `scenario` with `methods`: per method
    /// the coalitions formed, the mean E.F. and the final credits.
    pub fn summary_text<M: Clone + Into<MethodLabel>>(
        &self,
        scenario: &Scenario,
        rounds: u32,
        methods: &[M],
    ) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "scenario `{}`, seed {}, {} operation rounds",
            scenario.name(),
            scenario.seed(),
            rounds
        );
        for m in methods {
            let m: MethodLabel = m.clone().into();
            let formed = self
                .coalitions
                .iter()
                .filter(|c| c.method == m && c.coalition.formed)
                .count();
            let total = self.coalitions.iter().filter(|c| c.method == m).count();
            let ef = self
                .mean_efficiency_factor(m.clone())
                .map_or("n/a".to_string(), |e| format!("{e:.3}"));
            let completed = self.completed(m.clone());
            let _ = writeln!(
                s,
                "  {m:<14} coalitions formed {formed}/{total}, tasks completed {completed}/{total}, mean E.F. {ef}"
            );
            let credits = self.final_credits(m.clone());
            let trust = self.final_trust(m.clone());
            // At most CREDITS_SHOWN UAVs a line, as a mission's summary prints them; the rest
            // are in credits.csv (a 16 000-UAV fleet printed 16 000 on one line).
            let more = scenario.fleet().len().saturating_sub(CREDITS_SHOWN);
            let more = if more > 0 {
                format!(" … and {more} more (credits.csv)")
            } else {
                String::new()
            };
            let line: Vec<String> = scenario
                .fleet()
                .iter()
                .take(CREDITS_SHOWN)
                .map(|u| {
                    let tag = if u.behaviour.is_selfish() { "*" } else { "" };
                    format!(
                        "U{}{tag} {:.2}",
                        u.id,
                        credits.get(&u.id).copied().unwrap_or(0.0)
                    )
                })
                .collect();
            let _ = writeln!(
                s,
                "  {:<14} final credits: {}{more}   (* selfish)",
                "",
                line.join(", ")
            );
            let line: Vec<String> = scenario
                .fleet()
                .iter()
                .take(CREDITS_SHOWN)
                .map(|u| {
                    let tag = if u.behaviour.is_selfish() { "*" } else { "" };
                    let t = trust.get(&u.id).copied().unwrap_or_default();
                    format!("U{}{tag} {:.2}", u.id, scenario.game().trust_of(t))
                })
                .collect();
            let _ = writeln!(
                s,
                "  {:<14} final trust:   {}{more}   (game.trust = {})",
                "",
                line.join(", "),
                scenario.game().trust
            );
        }
        s
    }
}

/// UAVs whose final credit and trust the printed summary shows, per line.
pub const CREDITS_SHOWN: usize = 24;

/// Table 1 for one coalition, as the paper prints it, followed by its E.F.
pub fn format_table(r: &RoundCoalition, resources: &[ResourceType]) -> String {
    let c = &r.coalition;
    let members: Vec<String> = c.members.iter().map(|m| format!("U{m}")).collect();
    let mut s = String::new();
    let status = if c.unassigned {
        "unassigned: the detector is untrusted and no trusted UAV was free"
    } else if c.alone {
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
    if let Some(from) = c.handed_over_from {
        let _ = writeln!(
            s,
            "  U{from} detected the target but is untrusted: U{} leads",
            c.leader
        );
    }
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
