//! Joint formation: methods that arrange the whole partition of the followers among the leaders at
//! once (`switch`, `matching`), beside the per-leader [`Allocator`]s whose conflicts the
//! negotiation settles.
//!
//! A [`JointAllocator`] is shown one [`TaskContext`] per task still to form (leader at index 0,
//! its bidders after it: `bidders_for` already applied, so busy UAVs, declines and the credit and
//! trust screens are respected) and returns each task's members. [`form_jointly`] checks the
//! answer (the leader in its own coalition, each follower in at most one, only bidders) and turns
//! it into the same [`Formation`] a negotiation returns, with one request round in which every
//! member says Yes.

use super::{Allocator, Formed, GameError, TaskContext};

/// A way to form every pending task's coalition together.
pub trait JointAllocator: Sync {
    /// For each of `tasks` (same order), its members as candidate indices of that context, the
    /// leader (index 0) included. A UAV may be a member of at most one task.
    fn assign(&self, tasks: &[TaskContext<'_>]) -> Result<Vec<Vec<usize>>, GameError>;
}

/// How a method forms coalitions: each leader on its own (the negotiation settles conflicts), or
/// all together.
#[derive(Clone, Copy)]
pub enum Former<'a> {
    /// Each leader picks from its bidders; followers asked twice choose (MODEL.md §2, §5).
    Each(&'a dyn Allocator),
    /// One partition of the followers for every pending task.
    Joint(&'a dyn JointAllocator),
}

impl Former<'_> {
    /// One task's coalition alone (`fixed`: none): a joint method given only this task.
    pub fn form_one(&self, ctx: &TaskContext<'_>) -> Result<Formed, GameError> {
        match self {
            Former::Each(a) => a.allocate(ctx, &[]),
            Former::Joint(j) => {
                let mut members = j.assign(std::slice::from_ref(ctx))?;
                let m = members.pop().ok_or_else(|| GameError::BadTask {
                    task: ctx.task.id,
                    reason: "the joint method returned no coalition".into(),
                })?;
                super::allocator::formed(ctx, m)
            }
        }
    }
}

/// Checks a joint method's answer: one member list per task, each holding the leader, indices in
/// range, no index twice, and no UAV in two coalitions. Returns the lists sorted.
pub(super) fn checked(
    tasks: &[TaskContext<'_>],
    mut answer: Vec<Vec<usize>>,
) -> Result<Vec<Vec<usize>>, GameError> {
    let bad = |ctx: &TaskContext<'_>, reason: String| GameError::BadTask {
        task: ctx.task.id,
        reason: format!("the joint method's coalition: {reason}"),
    };
    if answer.len() != tasks.len() {
        let ctx = tasks.first().ok_or_else(|| GameError::BadTask {
            task: crate::model::TaskId(0),
            reason: "the joint method returned coalitions for no task".into(),
        })?;
        return Err(bad(
            ctx,
            format!("{} coalitions for {} tasks", answer.len(), tasks.len()),
        ));
    }
    let mut owner = std::collections::BTreeMap::new();
    for (ctx, members) in tasks.iter().zip(&mut answer) {
        members.sort_unstable();
        if members.first() != Some(&0) {
            return Err(bad(ctx, "the leader (index 0) is missing".into()));
        }
        if members.windows(2).any(|w| w[0] == w[1]) {
            return Err(bad(ctx, "a member is listed twice".into()));
        }
        if let Some(&i) = members.iter().find(|&&i| i >= ctx.len()) {
            return Err(bad(
                ctx,
                format!("candidate {i} is not one of its {}", ctx.len()),
            ));
        }
        for &i in &members[1..] {
            let id = ctx.candidates[i].id;
            if let Some(other) = owner.insert(id, ctx.task.id) {
                return Err(bad(
                    ctx,
                    format!("UAV {id} is also in task {other}'s coalition"),
                ));
            }
        }
    }
    Ok(answer)
}
