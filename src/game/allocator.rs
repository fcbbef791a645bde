//! The allocation methods behind one trait: how a leader picks its coalition from its bidders
//! (MODEL.md §4). Each method is one file implementing [`Allocator`] (or, for the joint methods,
//! [`super::JointAllocator`]); [`Method`] names the closed set and
//! [`Method::former`](super::Method::former) maps a name to its implementation.
//!
//! Pure like the rest of the game: functions of a [`TaskContext`], no clock, no I/O.

use super::{Accumulator, GameError, TaskContext, Value};
use crate::model::UavId;
use std::sync::Arc;

/// A way for a leader to pick its coalition from the candidates of its task.
pub trait Allocator: Sync {
    /// The coalition for `ctx`'s task as candidate indices, always holding the leader (index 0)
    /// and `fixed` (followers that already said Yes).
    fn allocate(&self, ctx: &TaskContext<'_>, fixed: &[usize]) -> Result<Formed, GameError>;
}

/// A formation method supplied by the caller instead of one of covey's [`super::Method`]s: a
/// named [`Allocator`] or [`super::JointAllocator`] (a Python function through
/// `covey.run(..., method=f)` or `method=covey.joint(f)`, or any Rust type). The runners record
/// `name` where they record a method's name.
#[derive(Clone)]
pub struct CustomMethod {
    /// The name the outputs record (`summary.json`'s `method`).
    pub name: String,
    /// The allocator.
    pub allocator: CustomAllocator,
}

/// The caller's allocator: one leader at a time, or every pending task together.
#[derive(Clone)]
pub enum CustomAllocator {
    /// Each leader's coalition; the negotiation settles conflicts.
    Each(Arc<dyn Allocator + Send + Sync>),
    /// One partition of the followers for every pending task.
    Joint(Arc<dyn super::JointAllocator + Send + Sync>),
}

impl CustomMethod {
    /// How the leaders form with it.
    pub fn former(&self) -> super::Former<'_> {
        match &self.allocator {
            CustomAllocator::Each(a) => super::Former::Each(&**a),
            CustomAllocator::Joint(j) => super::Former::Joint(&**j),
        }
    }
}

impl std::fmt::Debug for CustomMethod {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CustomMethod")
            .field("name", &self.name)
            .finish_non_exhaustive()
    }
}

/// Which method forms the coalitions: one of covey's, or the caller's own.
#[derive(Clone, Debug)]
pub enum FormBy {
    /// One of covey's methods.
    Covey(super::Method),
    /// An allocator of the caller's, under its name.
    Custom(CustomMethod),
}

impl FormBy {
    /// How the leaders form.
    pub fn former(&self) -> super::Former<'_> {
        match self {
            FormBy::Covey(m) => m.former(),
            FormBy::Custom(c) => c.former(),
        }
    }

    /// The name the tables record it under.
    pub fn label(&self) -> MethodLabel {
        match self {
            FormBy::Covey(m) => MethodLabel::Covey(*m),
            FormBy::Custom(c) => MethodLabel::Custom(c.name.clone()),
        }
    }
}

impl From<super::Method> for FormBy {
    fn from(m: super::Method) -> Self {
        FormBy::Covey(m)
    }
}

/// A method as the tables record it: one of covey's by its name, or a custom one's name. It
/// compares equal to the [`super::Method`] it names, so `row.method == Method::MergeSplit`
/// reads as before.
#[derive(Clone, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(untagged)]
pub enum MethodLabel {
    /// One of covey's methods.
    Covey(super::Method),
    /// A custom method's name.
    Custom(String),
}

impl PartialEq<super::Method> for MethodLabel {
    fn eq(&self, other: &super::Method) -> bool {
        matches!(self, MethodLabel::Covey(m) if m == other)
    }
}

impl Default for MethodLabel {
    fn default() -> Self {
        MethodLabel::Covey(super::Method::default())
    }
}

impl From<super::Method> for MethodLabel {
    fn from(m: super::Method) -> Self {
        MethodLabel::Covey(m)
    }
}

impl std::fmt::Display for MethodLabel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            MethodLabel::Covey(m) => f.pad(m.name()),
            MethodLabel::Custom(name) => f.pad(name),
        }
    }
}

/// The coalition `ids` of `ctx`'s task chosen by the allocator `name` outside the game, valued:
/// the leader and `fixed` are added where absent, an id given twice is an error, and an id that
/// is not the leader or one of the task's bidders is an error naming it.
pub fn formed_from_ids(
    ctx: &TaskContext<'_>,
    fixed: &[usize],
    ids: &[UavId],
    name: &str,
) -> Result<Formed, GameError> {
    let index: std::collections::HashMap<UavId, usize> = ctx
        .candidates
        .iter()
        .enumerate()
        .map(|(i, c)| (c.id, i))
        .collect();
    let mut strangers: Vec<UavId> = ids
        .iter()
        .copied()
        .filter(|id| !index.contains_key(id))
        .collect();
    if !strangers.is_empty() {
        strangers.sort_unstable();
        strangers.dedup();
        let list: Vec<String> = strangers.iter().map(|u| u.to_string()).collect();
        return Err(GameError::Allocator {
            name: name.to_string(),
            task: ctx.task.id,
            leader: ctx.task.leader,
            reason: format!(
                "it returned UAV(s) {} that did not bid for this task (bidders: {})",
                list.join(", "),
                ctx.candidates[1..]
                    .iter()
                    .map(|c| c.id.to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        });
    }
    let mut seen = std::collections::BTreeSet::new();
    let twice: std::collections::BTreeSet<UavId> =
        ids.iter().copied().filter(|id| !seen.insert(*id)).collect();
    if !twice.is_empty() {
        let twice: Vec<String> = twice.iter().map(|u| u.to_string()).collect();
        return Err(GameError::Allocator {
            name: name.to_string(),
            task: ctx.task.id,
            leader: ctx.task.leader,
            reason: format!(
                "it returned UAV(s) {} more than once (a coalition holds each member once)",
                twice.join(", ")
            ),
        });
    }
    let mut members: Vec<usize> = std::iter::once(0)
        .chain(fixed.iter().copied())
        .chain(ids.iter().map(|id| index[id]))
        .collect();
    members.sort_unstable();
    members.dedup();
    formed(ctx, members)
}

/// The coalition a leader proposes, as candidate indices of its [`TaskContext`].
#[derive(Clone, Debug, PartialEq)]
pub struct Formed {
    /// Candidate indices, ascending; index 0 (the leader) is always present.
    pub members: Vec<usize>,
    /// `v(S_k)`.
    pub value: Value,
    /// Accepted merges.
    pub merges: u32,
    /// Accepted splits.
    pub splits: u32,
    /// Values computed to find the moves (1 for the allocators that form one set).
    pub evaluations: u64,
    /// The moves accepted, in order (merge-and-split's merges and splits; empty for the
    /// allocators that form one set), for "why this coalition".
    pub moves: Vec<Move>,
}

/// One accepted move of merge-and-split, with `v(S)` after it.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case", tag = "move")]
pub enum Move {
    /// A UAV joined.
    Merge {
        /// The UAV.
        uav: UavId,
        /// `v(S)` after.
        value: f64,
    },
    /// Followers were split off.
    Split {
        /// The UAVs dropped, ascending.
        uavs: Vec<UavId>,
        /// `v(S)` after.
        value: f64,
    },
}

pub(super) fn formed(ctx: &TaskContext<'_>, mut members: Vec<usize>) -> Result<Formed, GameError> {
    members.sort_unstable();
    let value = ctx.value(&members)?;
    Ok(Formed {
        members,
        value,
        merges: 0,
        splits: 0,
        evaluations: 1,
        moves: Vec::new(),
    })
}

pub(super) fn with_fixed(ctx: &TaskContext<'_>, fixed: &[usize]) -> (Vec<usize>, Vec<bool>) {
    let mut is_member = vec![false; ctx.len()];
    is_member[0] = true;
    for &f in fixed {
        is_member[f] = true;
    }
    (
        (0..ctx.len()).filter(|&i| is_member[i]).collect(),
        is_member,
    )
}

/// The value accumulator of `members` (the running sums `v(S)` is computed from).
pub(super) fn accumulate(ctx: &TaskContext<'_>, members: &[usize]) -> Accumulator {
    Accumulator::of(ctx, members)
}
