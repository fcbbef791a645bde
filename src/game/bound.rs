//! The exact coverage bound: the most tasks whose coalitions can cover them, each UAV in at most
//! one coalition, every leader fixed in its own — a MILP solved by branch and bound (`microlp`,
//! pure Rust). It is a reference for the methods, not a method: v(S)'s SNR and deadline terms are
//! left out, so it bounds the number of *covering* coalitions any method can form on the same
//! problem (each formed coalition that covers is a feasible point of it).
//!
//! ```text
//! max Σ_k y_k
//! s.t. Σ_{i ∈ B_k} r_i^j x_ik + r_{l_k}^j ≥ τ_k^j y_k     every task k, consumable j ∈ J_k
//!      Σ_{i ∈ B_k} [r_i^j > 0] x_ik + [r_{l_k}^j > 0] ≥ y_k   every task k, capability j ∈ J_k
//!      Σ_k x_ik ≤ 1                                       every follower i
//!      x_ik, y_k ∈ {0, 1}                                 (B_k: `bidders_for` of task k)
//! ```
//!
//! The search stops after `node_limit` branch-and-bound nodes (a count, so the same problem gives
//! the same answer on any machine); a stopped search reports its proven dual bound and says it
//! is not optimal.

use super::{Coalition, GameError, Problem};
use serde::Serialize;

/// What the bound proved.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CoverageBound {
    /// Tasks in the problem.
    pub tasks: usize,
    /// No assignment covers more tasks than this (the optimum when `optimal`).
    pub covered: usize,
    /// Whether `covered` is the proven optimum (the search finished within its node limit).
    pub optimal: bool,
    /// The best assignment found covers this many (`None`: none found before the limit).
    pub incumbent: Option<usize>,
    /// Branch-and-bound nodes solved.
    pub nodes: u64,
}

impl CoverageBound {
    /// `covered / tasks` (1 with no task).
    pub fn completion(&self) -> f64 {
        if self.tasks == 0 {
            1.0
        } else {
            self.covered as f64 / self.tasks as f64
        }
    }
}

/// The default node limit of [`coverage_bound`].
pub const BOUND_NODE_LIMIT: u64 = 20_000;

/// Solves the coverage MILP of `problem` (its tasks with their leaders, its bidders) with at most
/// `node_limit` branch-and-bound nodes. `known`: coalitions already formed on this problem (one
/// formation's, so disjoint); those that cover seed the search's incumbent, so that an
/// assignment as good as the LP bound proves optimality at once. They change only how soon the
/// search ends, never what it proves. Built without the `bound` feature (the lean Python wheel):
/// an error saying how to build it.
#[cfg(not(feature = "bound"))]
pub fn coverage_bound(
    problem: &Problem<'_>,
    _node_limit: u64,
    _known: &[Coalition],
) -> Result<CoverageBound, GameError> {
    Err(GameError::BadTask {
        task: problem
            .tasks
            .first()
            .map_or(crate::model::TaskId(0), |t| t.id),
        reason: "the coverage bound needs covey built with its `bound` feature (the CLI has it; \
                 for Python: MATURIN_PEP517_ARGS=\"--features bound\" pip install ./python)"
            .into(),
    })
}

/// [`coverage_bound`] with the solver (feature `bound`).
#[cfg(feature = "bound")]
pub fn coverage_bound(
    problem: &Problem<'_>,
    node_limit: u64,
    known: &[Coalition],
) -> Result<CoverageBound, GameError> {
    use super::bidders_for;
    use crate::model::UavId;
    use microlp::{ComparisonOp, OptimizationDirection, SolveOptions, SolveOutcome};
    use std::collections::{BTreeMap, BTreeSet};
    let failed = |reason: String| GameError::BadTask {
        task: problem
            .tasks
            .first()
            .map_or(crate::model::TaskId(0), |t| t.id),
        reason: format!("the coverage bound's MILP: {reason}"),
    };
    let mut lp = microlp::Problem::new(OptimizationDirection::Maximize);
    let mut tasks: Vec<&crate::model::Task> = problem.tasks.iter().collect();
    tasks.sort_by_key(|t| t.id);
    let mut by_uav: BTreeMap<UavId, Vec<microlp::Variable>> = BTreeMap::new();
    let mut hint: Vec<(microlp::Variable, f64)> = Vec::new();
    for t in &tasks {
        let leader = problem.uav(t.leader)?;
        let y = lp.add_binary_var(1.0);
        let seed = known
            .iter()
            .find(|c| c.task == t.id && c.formed && c.covers && c.leader == t.leader);
        hint.push((y, if seed.is_some() { 1.0 } else { 0.0 }));
        let bidders = bidders_for(problem, t, &BTreeSet::new());
        let mut xs = Vec::with_capacity(bidders.len());
        for &b in &bidders {
            let x = lp.add_binary_var(0.0);
            by_uav.entry(b).or_default().push(x);
            xs.push((problem.uav(b)?, x));
            let member = seed.is_some_and(|c| c.members.contains(&b));
            hint.push((x, if member { 1.0 } else { 0.0 }));
        }
        for j in t.required_types() {
            let need = t.requirement[j];
            let consumable = problem.resources[j].consumable;
            let has = |r: f64| {
                if consumable {
                    r
                } else if r > 0.0 {
                    1.0
                } else {
                    0.0
                }
            };
            // Σ has_i x_i − need_y y ≥ −has_leader; a hair of slack so rounding never cuts off
            // a coalition `covers` accepts (the bound may only get weaker).
            let need_y = if consumable {
                need * (1.0 - 1e-9)
            } else {
                1.0 - 1e-9
            };
            let mut expr: Vec<(microlp::Variable, f64)> = xs
                .iter()
                .filter_map(|(u, x)| {
                    let a = has(u.resources[j]);
                    (a > 0.0).then_some((*x, a))
                })
                .collect();
            expr.push((y, -need_y));
            lp.add_constraint(expr.as_slice(), ComparisonOp::Ge, -has(leader.resources[j]));
        }
    }
    for xs in by_uav.values().filter(|xs| xs.len() > 1) {
        let expr: Vec<(microlp::Variable, f64)> = xs.iter().map(|&x| (x, 1.0)).collect();
        lp.add_constraint(expr.as_slice(), ComparisonOp::Le, 1.0);
    }
    let mut options = SolveOptions::default();
    options.node_limit = Some(node_limit);
    options.warm_start = Some(hint);
    let outcome = lp
        .solve_with(options)
        .map_err(|e| failed(format!("{e:?}")))?;
    let stats = outcome.stats();
    let optimal = outcome.is_optimal();
    let incumbent = match &outcome {
        SolveOutcome::Solution(s) => Some(s.objective().round() as usize),
        SolveOutcome::Interrupted(_) => None,
    };
    let covered = if optimal {
        incumbent.expect("an optimal outcome holds its solution")
    } else {
        let b = stats
            .best_bound
            .ok_or_else(|| failed("stopped at its node limit with no proven bound".into()))?;
        // The objective counts tasks: the bound rounds down to the integer it proves.
        (b + 1e-6).floor().max(0.0) as usize
    };
    Ok(CoverageBound {
        tasks: tasks.len(),
        covered: covered.min(tasks.len()),
        optimal,
        incumbent,
        nodes: stats.nodes_solved,
    })
}
