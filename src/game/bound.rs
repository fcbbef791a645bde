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
//! The search stops after `node_limit` branch-and-bound nodes or [`BOUND_LP_ITERATION_LIMIT`]
//! simplex iterations (`bound_work`) — work, not the clock, on one thread, so the same problem
//! gives the same answer on any machine. A search that stops there reports what it proved: its
//! best assignment (the incumbent), its dual bound (no assignment covers more) and the gap
//! between them, never the dual bound as the optimum. The incumbent is re-checked against the
//! requirements in exact arithmetic before it counts.

use super::{Coalition, GameError, Problem};
use serde::{Deserialize, Serialize};

/// What the bound proved (also a baselines study run's record of it).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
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
    /// Simplex iterations of every LP the search solved, its work (as HiGHS last reported it to
    /// the work-limit callback, or at the end).
    pub lp_iterations: u64,
    /// Branch-and-bound nodes the search used (as HiGHS last reported them).
    pub nodes: u64,
    /// The branch-and-bound node limit it ran under.
    pub node_limit: u64,
    /// The LP-iteration limit it ran under ([`BOUND_LP_ITERATION_LIMIT`], fewer for a large
    /// MILP: [`BOUND_COLUMN_ITERATIONS`]).
    pub lp_iteration_limit: u64,
    /// The limit that stopped the search before it proved the optimum (`optimal: false`);
    /// absent when proven.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stopped_by: Option<BoundLimit>,
}

/// A work limit of the bound's search.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BoundLimit {
    /// The branch-and-bound node limit (`--bound-nodes`).
    Nodes,
    /// The LP-iteration limit ([`BOUND_LP_ITERATION_LIMIT`]).
    LpIterations,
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

/// The most simplex iterations one bound search may run, all its LPs together (the root's cut
/// loop and heuristics included, which the node limit does not count): work, the same on every
/// machine. A MILP of more than [`BOUND_COLUMN_ITERATIONS`] / 60 000 columns gets fewer (an
/// iteration prices every column).
pub const BOUND_LP_ITERATION_LIMIT: u64 = 60_000;

/// The most LP iterations × MILP columns one bound search may run. Measured on this project's
/// 2-core machine (release, docs/performance.md): 300 UAVs × 150 tasks needing two followers
/// each (22 650 columns) proved its optimum in 41 000 iterations, 24 s; 450 × 220 (99 000
/// columns) ran 60 000 iterations in 60 s. With this, 99 000 columns get 20 000 iterations and
/// every input `covey solve --bound` accepts stays well within a minute.
pub const BOUND_COLUMN_ITERATIONS: u64 = 2_000_000_000;

/// The LP-iteration limit of a MILP of `columns` columns.
#[cfg(feature = "bound")]
fn lp_iteration_limit(columns: usize) -> u64 {
    BOUND_LP_ITERATION_LIMIT.min(BOUND_COLUMN_ITERATIONS / columns.max(1) as u64)
}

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

/// The MILP as built for HiGHS: per task its columns, every column, and the starting assignment
/// (one value per column) from the coalitions already known.
#[cfg(feature = "bound")]
struct Milp<'p> {
    lp: highs::RowProblem,
    tasks: Vec<TaskColumns<'p>>,
    cols: Vec<highs::Col>,
    start: Vec<f64>,
}

/// One task's part of the MILP: its `y` column, and per bidder its `x` column.
#[cfg(feature = "bound")]
struct TaskColumns<'p> {
    task: &'p crate::model::Task,
    y: usize,
    /// `(bidder, column)`.
    x: Vec<(crate::model::UavId, usize)>,
}

/// The error of a failed solve, on the problem's first task.
#[cfg(feature = "bound")]
fn failed(problem: &Problem<'_>, reason: String) -> GameError {
    GameError::BadTask {
        task: problem
            .tasks
            .first()
            .map_or(crate::model::TaskId(0), |t| t.id),
        reason: format!("the coverage bound's MILP (HiGHS): {reason}"),
    }
}

/// The columns (tasks by id, each one's bidders by id), the covering rows and the one-task-per-
/// follower rows of the module's MILP.
#[cfg(feature = "bound")]
fn milp<'p>(problem: &'p Problem<'_>, known: &[Coalition]) -> Result<Milp<'p>, GameError> {
    use super::bidders_for;
    use crate::model::UavId;
    use std::collections::{BTreeMap, BTreeSet};
    let mut sorted: Vec<&crate::model::Task> = problem.tasks.iter().collect();
    sorted.sort_by_key(|t| t.id);
    let mut m = Milp {
        lp: highs::RowProblem::default(),
        tasks: Vec::with_capacity(sorted.len()),
        cols: Vec::new(),
        start: Vec::new(),
    };
    let mut by_uav: BTreeMap<UavId, Vec<usize>> = BTreeMap::new();
    for t in sorted {
        let seed = known
            .iter()
            .find(|c| c.task == t.id && c.formed && c.covers && c.leader == t.leader);
        let y = m.cols.len();
        m.cols.push(m.lp.add_integer_column(1.0, 0..=1));
        m.start.push(if seed.is_some() { 1.0 } else { 0.0 });
        let mut x = Vec::new();
        for b in bidders_for(problem, t, &BTreeSet::new()) {
            let c = m.cols.len();
            m.cols.push(m.lp.add_integer_column(0.0, 0..=1));
            let member = seed.is_some_and(|s| s.members.contains(&b));
            m.start.push(if member { 1.0 } else { 0.0 });
            by_uav.entry(b).or_default().push(c);
            x.push((b, c));
        }
        m.tasks.push(TaskColumns { task: t, y, x });
    }
    for tc in &m.tasks {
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
                    row.push((m.cols[c], a));
                }
            }
            row.push((m.cols[tc.y], -need_y));
            m.lp.add_row(-has(leader.resources[j]).., row);
        }
    }
    for xs in by_uav.values().filter(|xs| xs.len() > 1) {
        let row: Vec<_> = xs.iter().map(|&c| (m.cols[c], 1.0)).collect();
        m.lp.add_row(..=1.0, row);
    }
    Ok(m)
}

/// The tasks the solver's assignment `values` covers as covey counts it: each task it chose,
/// its members' resources summed in f64 against the requirement (the solver's own tolerance is
/// 1e-6).
#[cfg(feature = "bound")]
fn covered_by(
    problem: &Problem<'_>,
    tasks: &[TaskColumns<'_>],
    values: &[f64],
) -> Result<usize, GameError> {
    let mut covered = 0;
    for tc in tasks {
        if values.get(tc.y).is_none_or(|&y| y < 0.5) {
            continue;
        }
        let mut members = vec![problem.uav(tc.task.leader)?];
        for &(b, c) in &tc.x {
            if values.get(c).is_some_and(|&x| x > 0.5) {
                members.push(problem.uav(b)?);
            }
        }
        let rows = super::coverage_table(tc.task, &members, problem.resources);
        covered += usize::from(rows.iter().all(|r| r.covers));
    }
    Ok(covered)
}

/// [`coverage_bound`] with the solver (feature `bound`). HiGHS 1.16 hands back the starting
/// assignment, not the one it found, when its presolve solves the whole problem: where the
/// re-checked incumbent falls short of the optimum HiGHS proved, the problem is solved once
/// more without a start (`tests/bound_exact.rs`).
#[cfg(feature = "bound")]
pub fn coverage_bound(
    problem: &Problem<'_>,
    node_limit: u64,
    known: &[Coalition],
) -> Result<CoverageBound, GameError> {
    let (b, proven) = solve(problem, node_limit, known)?;
    if proven.is_some_and(|optimum| b.incumbent < optimum) && !known.is_empty() {
        return Ok(solve(problem, node_limit, &[])?.0);
    }
    Ok(b)
}

/// One HiGHS solve: the bound, and the optimum HiGHS says it proved (status optimal).
#[cfg(feature = "bound")]
fn solve(
    problem: &Problem<'_>,
    node_limit: u64,
    known: &[Coalition],
) -> Result<(CoverageBound, Option<usize>), GameError> {
    use super::bound_work::{Interrupted, Work};
    use highs::{HighsModelStatus, Sense};
    let fail = |reason: String| failed(problem, reason);
    let Milp {
        lp,
        tasks,
        cols,
        start,
    } = milp(problem, known)?;
    let mut model = lp
        .try_optimise(Sense::Maximise)
        .map_err(|e| fail(format!("the model was refused ({e:?})")))?;
    model.make_quiet();
    let limit = i32::try_from(node_limit).unwrap_or(i32::MAX);
    for (option, value) in [("mip_rel_gap", 0.0), ("mip_abs_gap", 1e-6)] {
        model
            .try_set_option(option, value)
            .map_err(|e| fail(format!("option {option}: {e:?}")))?;
    }
    for (option, value) in [("threads", 1), ("mip_max_nodes", limit), ("random_seed", 0)] {
        model
            .try_set_option(option, value)
            .map_err(|e| fail(format!("option {option}: {e:?}")))?;
    }
    // One search worker whatever the machine's cores (HiGHS's MIP otherwise runs as many
    // workers as its global scheduler has threads): the same nodes, the same answer.
    model
        .try_set_option("parallel", "off")
        .map_err(|e| fail(format!("option parallel: {e:?}")))?;
    if start.iter().any(|&v| v > 0.0) {
        model
            .try_set_solution(Some(&start), None, None, None)
            .map_err(|e| fail(format!("the starting assignment was refused ({e:?})")))?;
    }
    let mut work = Work {
        lp_iteration_limit: lp_iteration_limit(cols.len()),
        stop: problem.stop.map(|s| s.0),
        nodes: 0,
        lp_iterations: 0,
        interrupted: None,
    };
    super::bound_work::install(&mut model, &mut work).map_err(|e| fail(e.to_string()))?;
    let solved = model
        .try_solve()
        .map_err(|e| fail(format!("the solve failed ({e:?})")))?;
    let status = solved.status();
    let stopped_by = match (status, work.interrupted) {
        (HighsModelStatus::Optimal | HighsModelStatus::ModelEmpty, _) => None,
        (HighsModelStatus::ReachedInterrupt, Some(Interrupted::Stopped)) => {
            return Err(GameError::Stopped)
        }
        (HighsModelStatus::ReachedInterrupt, Some(Interrupted::LpIterations)) => {
            Some(BoundLimit::LpIterations)
        }
        (HighsModelStatus::ReachedSolutionLimit, _) => Some(BoundLimit::Nodes),
        _ => return Err(fail(format!("stopped with status {status:?}"))),
    };
    let lp_iterations = solved
        .int_info_value(c"simplex_iteration_count")
        .map_err(|e| fail(format!("no simplex iteration count ({e:?})")))?
        .max(0) as u64;
    let lp_iterations = lp_iterations.max(work.lp_iterations);
    let values = solved.get_solution();
    let values = values.columns();
    let incumbent = if values.len() == cols.len() {
        covered_by(problem, &tasks, values)?
    } else {
        0
    };
    let dual = if status == HighsModelStatus::Optimal {
        solved.objective_value()
    } else {
        solved
            .double_info_value(c"mip_dual_bound")
            .map_err(|e| fail(format!("no dual bound ({e:?})")))?
    };
    if !dual.is_finite() {
        return Err(fail(format!("its dual bound is {dual}")));
    }
    // The objective counts tasks: the dual bound rounds down to the integer it proves.
    let dual_bound = ((dual + 1e-6).floor().max(0.0) as usize)
        .min(tasks.len())
        .max(incumbent);
    let proven = (status == HighsModelStatus::Optimal).then_some(dual_bound);
    Ok((
        CoverageBound {
            tasks: tasks.len(),
            optimal: incumbent == dual_bound,
            incumbent,
            dual_bound,
            gap: dual_bound - incumbent,
            lp_iterations,
            nodes: work.nodes,
            node_limit,
            lp_iteration_limit: work.lp_iteration_limit,
            stopped_by: if incumbent == dual_bound {
                None
            } else {
                stopped_by
            },
        },
        proven,
    ))
}
