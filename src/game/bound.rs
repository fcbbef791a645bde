//! The exact coverage bound: the most tasks whose coalitions can cover them, each UAV in at most
//! one coalition, every leader fixed in its own — a MILP solved to proven optimality by HiGHS
//! (branch and cut, through the `highs` crate; feature `bound`). It is a reference for the
//! methods, not a method: v(S)'s SNR and deadline terms are left out, so it bounds the number of
//! *covering* coalitions any method can form on the same problem (each formed coalition that
//! covers is a feasible point of it).
//!
//! ```text
//! max Σ_k y_k
//! s.t. Σ_{i ∈ B_k} r_i^j x_ik + r_{l_k}^j ≥ τ_k^j y_k     every task k, consumable j ∈ J_k
//!      Σ_{i ∈ B_k} [r_i^j > 0] x_ik + [r_{l_k}^j > 0] ≥ y_k   every task k, capability j ∈ J_k
//!      Σ_k x_ik ≤ 1                                       every follower i
//!      x_ik, y_k ∈ {0, 1}                                 (B_k: `bidders_for` of task k)
//! ```
//!
//! The search stops after `node_limit` branch-and-bound nodes — work, not the clock, on one
//! thread, so the same problem gives the same answer on any machine. A search that stops there
//! reports what it proved: its best assignment (the incumbent), its dual bound (no assignment
//! covers more) and the gap between them, never the dual bound as the optimum. The incumbent is
//! re-checked against the requirements in exact arithmetic before it counts.

use super::{Coalition, GameError, Problem};
use serde::Serialize;

/// What the bound proved.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CoverageBound {
    /// Tasks in the problem.
    pub tasks: usize,
    /// Whether the optimum is proven: `incumbent == dual_bound`, the most tasks any assignment
    /// covers. False: the search stopped at its node limit; the two bracket the optimum.
    pub optimal: bool,
    /// The best assignment found covers this many (re-checked against the requirements).
    pub incumbent: usize,
    /// Proven: no assignment covers more than this many.
    pub dual_bound: usize,
    /// `dual_bound − incumbent`, tasks (0 when proven).
    pub gap: usize,
    /// Simplex iterations of every LP the search solved (its work; the `highs` crate does not
    /// expose HiGHS's 64-bit node count).
    pub lp_iterations: u64,
    /// The branch-and-bound node limit it ran under (`optimal: false`: reached).
    pub node_limit: u64,
}

impl CoverageBound {
    /// The proven optimum, if the search proved it.
    pub fn optimum(&self) -> Option<usize> {
        self.optimal.then_some(self.incumbent)
    }

    /// `dual_bound / tasks` (1 with no task): the proven upper bound on any method's completion,
    /// the optimum's completion when proven.
    pub fn completion(&self) -> f64 {
        if self.tasks == 0 {
            1.0
        } else {
            self.dual_bound as f64 / self.tasks as f64
        }
    }
}

/// The default node limit of [`coverage_bound`].
pub const BOUND_NODE_LIMIT: u64 = 20_000;

/// Solves the coverage MILP of `problem` (its tasks with their leaders, its bidders) with at most
/// `node_limit` branch-and-bound nodes. `known`: coalitions already formed on this problem (one
/// formation's, so disjoint); those that cover are handed to the solver as a starting
/// assignment. They change only how soon the search ends, never what it proves. Built without the
/// `bound` feature (the lean Python wheel): an error saying how to build it.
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

/// One task's part of the MILP: its `y` column, and per bidder its `x` column.
#[cfg(feature = "bound")]
struct TaskColumns<'p> {
    task: &'p crate::model::Task,
    y: usize,
    /// `(bidder, column)`.
    x: Vec<(crate::model::UavId, usize)>,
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
    use highs::{HighsModelStatus, RowProblem, Sense};
    use std::collections::{BTreeMap, BTreeSet};
    let first = problem
        .tasks
        .first()
        .map_or(crate::model::TaskId(0), |t| t.id);
    let failed = |reason: String| GameError::BadTask {
        task: first,
        reason: format!("the coverage bound's MILP (HiGHS): {reason}"),
    };
    let mut tasks: Vec<&crate::model::Task> = problem.tasks.iter().collect();
    tasks.sort_by_key(|t| t.id);
    let mut lp = RowProblem::default();
    let mut columns: Vec<TaskColumns<'_>> = Vec::with_capacity(tasks.len());
    let mut cols = Vec::new();
    let mut start: Vec<f64> = Vec::new();
    let mut by_uav: BTreeMap<UavId, Vec<usize>> = BTreeMap::new();
    for t in &tasks {
        let seed = known
            .iter()
            .find(|c| c.task == t.id && c.formed && c.covers && c.leader == t.leader);
        let y = cols.len();
        cols.push(lp.add_integer_column(1.0, 0..=1));
        start.push(if seed.is_some() { 1.0 } else { 0.0 });
        let mut x = Vec::new();
        for b in bidders_for(problem, t, &BTreeSet::new()) {
            let c = cols.len();
            cols.push(lp.add_integer_column(0.0, 0..=1));
            let member = seed.is_some_and(|s| s.members.contains(&b));
            start.push(if member { 1.0 } else { 0.0 });
            by_uav.entry(b).or_default().push(c);
            x.push((b, c));
        }
        columns.push(TaskColumns { task: t, y, x });
    }
    for tc in &columns {
        let t = tc.task;
        let leader = problem.uav(t.leader)?;
        for j in t.required_types() {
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
                t.requirement[j] * (1.0 - 1e-9)
            } else {
                1.0 - 1e-9
            };
            let mut row = Vec::with_capacity(tc.x.len() + 1);
            for &(b, c) in &tc.x {
                let a = has(problem.uav(b)?.resources[j]);
                if a > 0.0 {
                    row.push((cols[c], a));
                }
            }
            row.push((cols[tc.y], -need_y));
            lp.add_row(-has(leader.resources[j]).., row);
        }
    }
    for xs in by_uav.values().filter(|xs| xs.len() > 1) {
        let row: Vec<_> = xs.iter().map(|&c| (cols[c], 1.0)).collect();
        lp.add_row(..=1.0, row);
    }
    let mut model = lp
        .try_optimise(Sense::Maximise)
        .map_err(|e| failed(format!("the model was refused ({e:?})")))?;
    model.make_quiet();
    let limit = i32::try_from(node_limit).unwrap_or(i32::MAX);
    for (option, value) in [("mip_rel_gap", 0.0), ("mip_abs_gap", 1e-6)] {
        model
            .try_set_option(option, value)
            .map_err(|e| failed(format!("option {option}: {e:?}")))?;
    }
    for (option, value) in [("threads", 1), ("mip_max_nodes", limit), ("random_seed", 0)] {
        model
            .try_set_option(option, value)
            .map_err(|e| failed(format!("option {option}: {e:?}")))?;
    }
    // One search worker whatever the machine's cores (HiGHS's MIP otherwise runs as many
    // workers as its global scheduler has threads): the same nodes, the same answer.
    model
        .try_set_option("parallel", "off")
        .map_err(|e| failed(format!("option parallel: {e:?}")))?;
    if !columns.is_empty() {
        model
            .try_set_solution(Some(&start), None, None, None)
            .map_err(|e| failed(format!("the starting assignment was refused ({e:?})")))?;
    }
    let solved = model
        .try_solve()
        .map_err(|e| failed(format!("the solve failed ({e:?})")))?;
    let status = solved.status();
    if !matches!(
        status,
        HighsModelStatus::Optimal
            | HighsModelStatus::ReachedSolutionLimit
            | HighsModelStatus::ModelEmpty
    ) {
        return Err(failed(format!("stopped with status {status:?}")));
    }
    let info = |name: &std::ffi::CStr| {
        solved
            .int_info_value(name)
            .map_err(|e| failed(format!("no {name:?} ({e:?})")))
    };
    let lp_iterations = info(c"simplex_iteration_count")?.max(0) as u64;
    let values = solved.get_solution();
    let values = values.columns();
    // The incumbent as covey counts it: each task the solver chose, its members' resources
    // summed in f64 against the requirement (the solver's own tolerance is 1e-6).
    let mut incumbent = 0usize;
    if values.len() == cols.len() {
        for tc in &columns {
            if values[tc.y] < 0.5 {
                continue;
            }
            let mut members = vec![problem.uav(tc.task.leader)?];
            for &(b, c) in &tc.x {
                if values[c] > 0.5 {
                    members.push(problem.uav(b)?);
                }
            }
            let rows = super::coverage_table(tc.task, &members, problem.resources);
            incumbent += usize::from(rows.iter().all(|r| r.covers));
        }
    }
    let dual = if status == HighsModelStatus::Optimal {
        solved.objective_value()
    } else {
        solved
            .double_info_value(c"mip_dual_bound")
            .map_err(|e| failed(format!("no dual bound ({e:?})")))?
    };
    if !dual.is_finite() {
        return Err(failed(format!("its dual bound is {dual}")));
    }
    // The objective counts tasks: the dual bound rounds down to the integer it proves.
    let dual_bound = ((dual + 1e-6).floor().max(0.0) as usize)
        .min(tasks.len())
        .max(incumbent);
    Ok(CoverageBound {
        tasks: tasks.len(),
        optimal: incumbent == dual_bound,
        incumbent,
        dual_bound,
        gap: dual_bound - incumbent,
        lp_iterations,
        node_limit,
    })
}
