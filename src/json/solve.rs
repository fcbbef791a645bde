//! `covey solve`: one formation problem in as JSON, the coalitions out as JSON. Setting names and
//! defaults are MODEL.md §10's. It depends on the game, comms and model, and on the scenario's
//! limits.

use super::locate::{at_text, locate};
use crate::comms::{ChannelPair, CommsSettings, InputRange, C64};
use crate::game::{
    coverage_bound, form_coalitions, Channels, CoverageBound, Filtered, GameError, GameSettings,
    Handover, Method, NegotiationEvent, Problem, Terms,
};
use crate::model::{
    amount_ok, coordinate_ok, Base, Behaviour, ResourceType, Task, TaskId, Trust, Uav, UavId,
    AMOUNT_EXPECTED,
};
use glam::DVec3;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};

/// `"field"`: only the radius matters to the game.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FieldInput {
    /// `ρ`, metres.
    #[serde(default = "radius_default")]
    pub radius_m: f64,
}

fn radius_default() -> f64 {
    500.0
}

impl Default for FieldInput {
    fn default() -> Self {
        FieldInput {
            radius_m: radius_default(),
        }
    }
}

fn f_one() -> f64 {
    1.0
}
fn f_ten() -> f64 {
    10.0
}

/// One UAV of the input.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UavInput {
    /// Id.
    pub id: UavId,
    /// Position, metres.
    pub position: [f64; 3],
    /// Max speed, m/s (default 10).
    #[serde(default = "f_ten")]
    pub speed_mps: f64,
    /// One amount per resource type.
    pub resources: Vec<f64>,
    /// Credit (default `game.initial_credit`).
    #[serde(default)]
    pub credit: Option<f64>,
    /// `P_i^max`, watts (default 1); the old key `power_max` is accepted with a warning
    /// ([`super::deprecations`]).
    #[serde(default = "f_one", alias = "power_max")]
    pub power_max_w: f64,
    /// `σ_i²` (default 1).
    #[serde(default = "f_one")]
    pub noise: f64,
    /// Selfish withholding fraction `q_i`, if selfish.
    #[serde(default)]
    pub withholding: Option<f64>,
    /// Trust evidence `{"s": …, "f": …}` (MODEL.md §7b; default none: trust 0.5).
    #[serde(default)]
    pub trust: Trust,
}

/// One task of the input.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskInput {
    /// Id.
    pub id: TaskId,
    /// The detecting UAV.
    pub leader: UavId,
    /// Target position, metres.
    pub position: [f64; 3],
    /// One amount per resource type.
    pub requirement: Vec<f64>,
}

/// An explicit channel pair.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChannelInput {
    /// The task.
    pub task: TaskId,
    /// The UAV.
    pub uav: UavId,
    /// `h_{TU}` as `[re, im]`.
    pub h_tu: [f64; 2],
    /// `h_{UB}` as `[re, im]`.
    pub h_ub: [f64; 2],
}

/// The whole input.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolveInput {
    /// The resource types.
    pub resources: Vec<ResourceType>,
    /// Game settings (omitted keys take the defaults).
    #[serde(default)]
    pub game: GameSettings,
    /// Comms settings (omitted keys take the defaults).
    #[serde(default)]
    pub comms: CommsSettings,
    /// The field.
    #[serde(default)]
    pub field: FieldInput,
    /// The base station.
    #[serde(default)]
    pub base: Base,
    /// The fleet.
    pub uavs: Vec<UavInput>,
    /// The tasks negotiated together.
    pub tasks: Vec<TaskInput>,
    /// Channels; pairs not listed are drawn from `seed` (MODEL.md §8).
    #[serde(default)]
    pub channels: Vec<ChannelInput>,
    /// Formation method (default: `game.method`, merge-split unless it says otherwise).
    #[serde(default)]
    pub method: Option<Method>,
    /// Seed of drawn channels.
    #[serde(default)]
    pub seed: u64,
}

/// One coalition of the output.
#[derive(Clone, Debug, Serialize)]
pub struct CoalitionOutput {
    /// Task.
    pub task: TaskId,
    /// Leader.
    pub leader: UavId,
    /// Members, ascending, leader included.
    pub members: Vec<UavId>,
    /// `v(S_k)`.
    pub value: f64,
    /// Its weighted terms (they add up to `value`).
    pub terms: Terms,
    /// Relay SNR, linear.
    pub snr: f64,
    /// E.F.
    pub efficiency_factor: f64,
    /// Whether the members' resources cover the task.
    pub covers: bool,
    /// Feasible (or the leader alone covers it): the coalition goes ahead.
    pub formed: bool,
    /// The leader covered the task alone.
    pub alone: bool,
    /// When not formed: the best (infeasible) proposal.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub infeasible_proposal: Option<Vec<UavId>>,
    /// The untrusted detector that handed the task to `leader` (MODEL.md §7b).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub handed_over_from: Option<UavId>,
    /// The detector is untrusted and no trusted UAV could lead: not formed.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub unassigned: bool,
}

/// The whole output.
#[derive(Clone, Debug, Serialize)]
pub struct SolveOutput {
    /// One per task, by task id.
    pub coalitions: Vec<CoalitionOutput>,
    /// Request rounds the negotiation took.
    pub negotiation_rounds: u32,
    /// No answers given (`m_s`).
    pub no_answers: u32,
    /// UAVs that hold a required type but did not bid, with why (credit or trust).
    pub filtered: Vec<Filtered>,
    /// Leadership handovers from untrusted detectors.
    pub handovers: Vec<Handover>,
    /// Each UAV's trust `(s + 1) / (s + f + 2)`, by id.
    pub trust: BTreeMap<UavId, f64>,
    /// With `--bound`: the most tasks any assignment can cover (one task per UAV, leaders
    /// fixed), whether that is proven optimal, and the search's size.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bound: Option<CoverageBound>,
}

/// Why a `solve` input was rejected or could not be solved.
#[derive(Debug, thiserror::Error)]
pub enum SolveError {
    /// The text is not JSON of the expected shape (serde's message carries line and column).
    #[error("{file}: {error}")]
    Json {
        /// The input's name.
        file: String,
        /// The parse error.
        error: serde_json::Error,
    },
    /// A field holds a value out of range or inconsistent with the rest.
    #[error("{file}: {field}: expected {expected}{}", at_text(.at))]
    Invalid {
        /// The input's name.
        file: String,
        /// The field, e.g. `uavs[2].resources`.
        field: String,
        /// What it must be.
        expected: String,
        /// Line and column of the field's value in the input, where it can be found.
        at: Option<(usize, usize)>,
    },
    /// The game failed.
    #[error("{file}: {error}")]
    Game {
        /// The input's name.
        file: String,
        /// The error.
        error: GameError,
    },
}

fn check(problems: &mut Vec<(String, String)>, ok: bool, field: String, expected: &str) {
    if !ok {
        problems.push((field, expected.to_string()));
    }
}

/// The most UAV–task pairs `covey solve` takes (`uavs` × `tasks`): the game's tables hold a
/// channel and a value per pair (issue 44, case 4: 20 000 UAVs × 5 000 tasks aborted at 3.5 GB).
pub const MAX_SOLVE_PAIRS: usize = 1_000_000;

/// The most UAV–task pairs `covey solve --bound` takes: the MILP has a column per pair, and
/// HiGHS's presolve alone ran 40 s on 750 000 of them (measured, docs/performance.md).
pub const MAX_BOUND_PAIRS: usize = 100_000;

/// The size limits of `i` (checked before anything else is built), as `(field, expected)`.
fn sizes(i: &SolveInput, bound: bool) -> Vec<(String, String)> {
    let pairs = i.uavs.len().saturating_mul(i.tasks.len());
    let mut p = Vec::new();
    if i.resources.len() > crate::scenario::limits::MAX_RESOURCE_TYPES {
        p.push((
            "resources".into(),
            format!(
                "at most {} resource types (scenario::limits::MAX_RESOURCE_TYPES), got {}",
                crate::scenario::limits::MAX_RESOURCE_TYPES,
                i.resources.len()
            ),
        ));
    }
    let (limit, name, what) = if bound {
        (MAX_BOUND_PAIRS, "MAX_BOUND_PAIRS", " with --bound")
    } else {
        (MAX_SOLVE_PAIRS, "MAX_SOLVE_PAIRS", "")
    };
    if pairs > limit {
        p.push((
            "tasks".into(),
            format!(
                "at most {limit} UAV–task pairs{what} (json::solve::{name}), got {} UAVs × {} \
                 tasks = {pairs}; split the problem{}",
                i.uavs.len(),
                i.tasks.len(),
                if bound {
                    ", or solve it without --bound"
                } else {
                    ""
                }
            ),
        ));
    }
    if i.channels.len() > MAX_SOLVE_PAIRS {
        p.push((
            "channels".into(),
            format!(
                "at most {MAX_SOLVE_PAIRS} channels, one per UAV–task pair, got {}",
                i.channels.len()
            ),
        ));
    }
    p
}

/// Every problem of `i`, as `(field, expected)`, in the order the fields are written.
fn validate(i: &SolveInput) -> Vec<(String, String)> {
    let mut p = Vec::new();
    validate_settings(&mut p, i);
    let ids = validate_uavs(&mut p, i);
    let tids = validate_tasks(&mut p, i, &ids);
    validate_channels(&mut p, i, &ids, &tids);
    p
}

/// `resources`, `game`, `comms`, `field` and `base`.
fn validate_settings(p: &mut Vec<(String, String)>, i: &SolveInput) {
    let nr = i.resources.len();
    check(p, nr > 0, "resources".into(), "at least one resource type");
    for e in i.game.check() {
        p.push((format!("game.{}", e.key_path()), e.expected.to_string()));
    }
    for e in i.comms.check() {
        p.push((format!("comms.{}", e.key_path()), e.expected.to_string()));
    }
    check(
        p,
        i.field.radius_m > 0.0 && coordinate_ok(i.field.radius_m),
        "field.radius_m".into(),
        "a number in (0, 1e6] m",
    );
    check(
        p,
        i.base.noise > 0.0 && InputRange::BaseNoise.admits(i.base.noise),
        "base.noise".into(),
        InputRange::Noise.expected(),
    );
}

/// `uavs`; returns their ids.
fn validate_uavs(p: &mut Vec<(String, String)>, i: &SolveInput) -> BTreeSet<UavId> {
    let nr = i.resources.len();
    check(p, !i.uavs.is_empty(), "uavs".into(), "at least one UAV");
    let mut ids = BTreeSet::new();
    for (n, u) in i.uavs.iter().enumerate() {
        let f = |k: &str| format!("uavs[{n}].{k}");
        check(
            p,
            ids.insert(u.id),
            f("id"),
            "an id not used by another UAV",
        );
        check(
            p,
            u.position.iter().all(|&x| coordinate_ok(x)),
            f("position"),
            "three coordinates, each in [-1e6, 1e6] m",
        );
        check(
            p,
            (1e-6..=1e6).contains(&u.speed_mps),
            f("speed_mps"),
            "a number in [1e-6, 1e6] m/s",
        );
        check(
            p,
            u.resources.len() == nr,
            f("resources"),
            &format!("{nr} amounts, one per resource type"),
        );
        for (j, &r) in u.resources.iter().enumerate() {
            check(
                p,
                amount_ok(r),
                format!("uavs[{n}].resources[{j}]"),
                AMOUNT_EXPECTED,
            );
        }
        if let Some(c) = u.credit {
            check(
                p,
                c.is_finite() && (0.0..=i.game.initial_credit).contains(&c),
                f("credit"),
                "a number in [0, game.initial_credit]",
            );
        }
        check(
            p,
            InputRange::Power.admits(u.power_max_w),
            f("power_max_w"),
            InputRange::Power.expected(),
        );
        check(
            p,
            InputRange::Noise.admits(u.noise),
            f("noise"),
            InputRange::Noise.expected(),
        );
        for (name, x) in [("s", u.trust.s), ("f", u.trust.f)] {
            check(
                p,
                (0.0..=1e12).contains(&x),
                format!("uavs[{n}].trust.{name}"),
                "a number in [0, 1e12]",
            );
        }
        // `d` (the delivered shares of MODEL.md §7c) is optional: absent, it is `s`.
        check(
            p,
            (0.0..=u.trust.s + u.trust.f).contains(&u.trust.d),
            format!("uavs[{n}].trust.d"),
            "a number in [0, s + f] (the discounted delivered shares)",
        );
        if let Some(q) = u.withholding {
            check(
                p,
                q > 0.0 && q <= 1.0,
                f("withholding"),
                "a fraction in (0, 1]",
            );
        }
    }
    ids
}

/// `tasks`, against the UAV ids; returns the task ids.
fn validate_tasks(
    p: &mut Vec<(String, String)>,
    i: &SolveInput,
    ids: &BTreeSet<UavId>,
) -> BTreeSet<TaskId> {
    let nr = i.resources.len();
    check(p, !i.tasks.is_empty(), "tasks".into(), "at least one task");
    let (mut tids, mut leaders) = (BTreeSet::new(), BTreeSet::new());
    for (n, t) in i.tasks.iter().enumerate() {
        let f = |k: &str| format!("tasks[{n}].{k}");
        check(
            p,
            tids.insert(t.id),
            f("id"),
            "an id not used by another task",
        );
        check(
            p,
            ids.contains(&t.leader),
            f("leader"),
            "the id of a UAV in `uavs`",
        );
        check(
            p,
            leaders.insert(t.leader),
            f("leader"),
            "a UAV that leads no other task",
        );
        check(
            p,
            t.position.iter().all(|&x| coordinate_ok(x)),
            f("position"),
            "three coordinates, each in [-1e6, 1e6] m",
        );
        check(
            p,
            t.requirement.len() == nr,
            f("requirement"),
            &format!("{nr} amounts, one per resource type"),
        );
        for (j, &r) in t.requirement.iter().enumerate() {
            check(
                p,
                amount_ok(r),
                format!("tasks[{n}].requirement[{j}]"),
                AMOUNT_EXPECTED,
            );
        }
        check(
            p,
            t.requirement.iter().any(|&r| r > 0.0),
            f("requirement"),
            "at least one amount > 0",
        );
    }
    tids
}

/// `channels`, against the task and UAV ids.
fn validate_channels(
    p: &mut Vec<(String, String)>,
    i: &SolveInput,
    ids: &BTreeSet<UavId>,
    tids: &BTreeSet<TaskId>,
) {
    for (n, c) in i.channels.iter().enumerate() {
        let f = |k: &str| format!("channels[{n}].{k}");
        check(
            p,
            tids.contains(&c.task),
            f("task"),
            "the id of a task in `tasks`",
        );
        check(
            p,
            ids.contains(&c.uav),
            f("uav"),
            "the id of a UAV in `uavs`",
        );
        check(
            p,
            c.h_tu
                .iter()
                .chain(&c.h_ub)
                .all(|&x| InputRange::Channel.admits(x)),
            f("h_tu"),
            "[re, im] pairs, each part 0 or of magnitude in [1e-30, 1e30]",
        );
    }
}

/// The UAVs and tasks of a solve input as the game's model.
fn model_of(i: &SolveInput) -> (Vec<Uav>, Vec<Task>) {
    let uavs: Vec<Uav> = i
        .uavs
        .iter()
        .map(|u| Uav {
            id: u.id,
            position: DVec3::from_array(u.position),
            speed_mps: u.speed_mps,
            resources: u.resources.clone(),
            credit: u.credit.unwrap_or(i.game.initial_credit),
            power_max_w: u.power_max_w,
            noise: u.noise,
            behaviour: u
                .withholding
                .map_or(Behaviour::Cooperative, Behaviour::selfish),
            trust: u.trust,
        })
        .collect();
    let tasks: Vec<Task> = i
        .tasks
        .iter()
        .map(|t| Task {
            id: t.id,
            leader: t.leader,
            position: DVec3::from_array(t.position),
            requirement: t.requirement.clone(),
        })
        .collect();
    (uavs, tasks)
}

/// Solves the problem in `input` (JSON text); `file` names it in errors.
pub fn solve_json(input: &str, file: &str) -> Result<SolveOutput, SolveError> {
    solve_json_with(input, file, None)
}

/// [`solve_json`], and with `bound = Some(nodes)` the exact coverage bound of the same problem
/// (`covey solve --bound`; [`crate::game::coverage_bound`] with at most `nodes` branch-and-bound
/// nodes, seeded with the coalitions just formed) in the output's `bound`.
pub fn solve_json_with(
    input: &str,
    file: &str,
    bound: Option<u64>,
) -> Result<SolveOutput, SolveError> {
    let i: SolveInput = serde_json::from_str(input).map_err(|error| SolveError::Json {
        file: file.into(),
        error,
    })?;
    let sizes = sizes(&i, bound.is_some());
    if let Some((field, expected)) = sizes.into_iter().chain(validate(&i)).next() {
        return Err(SolveError::Invalid {
            file: file.into(),
            at: locate(input, &field),
            field,
            expected,
        });
    }
    let (uavs, tasks) = model_of(&i);
    let given: BTreeMap<(TaskId, UavId), ChannelPair> = i
        .channels
        .iter()
        .map(|c| {
            let pair = ChannelPair {
                h_tu: C64::new(c.h_tu[0], c.h_tu[1]),
                h_ub: C64::new(c.h_ub[0], c.h_ub[1]),
            };
            ((c.task, c.uav), pair)
        })
        .collect();
    let channels = Channels {
        given,
        ..Channels::drawn(i.seed, 0)
    };
    let problem = Problem {
        resources: &i.resources,
        uavs: &uavs,
        tasks: &tasks,
        base: i.base,
        field_radius_m: i.field.radius_m,
        game: &i.game,
        comms: &i.comms,
        channels: &channels,
        busy: &[],
        declines: &[],
        stop: None,
        time_s: 0.0,
        first_contact: None,
    };
    let f = form_coalitions(&problem, i.method.unwrap_or(i.game.method)).map_err(|error| {
        SolveError::Game {
            file: file.into(),
            error,
        }
    })?;
    let filtered = f
        .events
        .iter()
        .filter_map(|e| match e {
            NegotiationEvent::Filtered(x) => Some(x.clone()),
            _ => None,
        })
        .collect();
    let handovers = f
        .events
        .iter()
        .filter_map(|e| match e {
            NegotiationEvent::Handover(x) => Some(x.clone()),
            _ => None,
        })
        .collect();
    let bound = bound
        .map(|nodes| coverage_bound(&problem, nodes, &f.coalitions))
        .transpose()
        .map_err(|error| SolveError::Game {
            file: file.into(),
            error,
        })?;
    Ok(SolveOutput {
        bound,
        filtered,
        handovers,
        trust: uavs
            .iter()
            .map(|u| (u.id, i.game.trust_of(u.trust)))
            .collect(),
        coalitions: f
            .coalitions
            .into_iter()
            .map(|c| CoalitionOutput {
                task: c.task,
                leader: c.leader,
                members: c.members,
                value: c.value.total,
                terms: c.value.terms,
                snr: c.value.snr,
                efficiency_factor: c.efficiency_factor,
                covers: c.covers,
                formed: c.formed,
                alone: c.alone,
                infeasible_proposal: c.infeasible_proposal,
                handed_over_from: c.handed_over_from,
                unassigned: c.unassigned,
            })
            .collect(),
        negotiation_rounds: f.negotiation_rounds,
        no_answers: f.no_answers,
    })
}
