//! Formation entry points (MODEL.md §2, §4) and the wary first contact of MODEL.md §7c (as
//! docs/readings.md reads it): once the fleet's pooled share is below 1, leaders first plan
//! every never-observed member at `game.first_contact_share`, and the tasks that leaves unformed
//! are negotiated again, with the UAVs no coalition took, at the pooled share. A fleet whose
//! promises were all kept negotiates once, as before.

use super::negotiation::{form_once, Formation, NegotiationEvent};
use super::{Former, GameError, Method, Problem};
use crate::model::{Task, UavId};

/// Negotiates every task of `problem` together with `method` and returns the coalitions.
pub fn form_coalitions(problem: &Problem<'_>, method: Method) -> Result<Formation, GameError> {
    form_coalitions_by(problem, method.former())
}

/// [`form_coalitions`] with any [`Former`]: an [`super::Allocator`] picking each leader's
/// coalition (one of covey's methods, or one the caller supplies: [`super::CustomMethod`]), or a
/// [`super::JointAllocator`] forming every pending task's coalition together (one request round,
/// every member saying Yes).
pub fn form_coalitions_by(
    problem: &Problem<'_>,
    former: Former<'_>,
) -> Result<Formation, GameError> {
    if problem.first_contact.is_some() {
        return form_once(problem, former);
    }
    // The pooled share, once: every task context of the negotiation takes it from here rather
    // than summing the fleet again.
    let pooled = problem.unobserved_share();
    if !problem.game.wary_first_contact(pooled) {
        return form_once(
            &Problem {
                first_contact: Some(pooled),
                ..problem.clone()
            },
            former,
        );
    }
    // The wary first pass (MODEL.md §7c): never-observed members planned at ω.
    let first = form_once(
        &Problem {
            first_contact: Some(problem.game.first_contact_share),
            ..problem.clone()
        },
        former,
    )?;
    let again: Vec<Task> = first
        .coalitions
        .iter()
        .filter(|c| !c.formed && !c.unassigned)
        .filter_map(|c| problem.tasks.iter().find(|t| t.id == c.task).cloned())
        .collect();
    if again.is_empty() {
        return Ok(first);
    }
    // The tasks it left unformed, at the pooled share, with the UAVs no coalition took.
    let mut busy: Vec<UavId> = problem.busy.to_vec();
    busy.extend(
        first
            .coalitions
            .iter()
            .filter(|c| c.formed)
            .flat_map(|c| c.members.iter().copied()),
    );
    let second = form_once(
        &Problem {
            tasks: &again,
            busy: &busy,
            first_contact: Some(pooled),
            ..problem.clone()
        },
        former,
    )?;
    let mut out = first;
    for c in second.coalitions {
        if let Some(slot) = out.coalitions.iter_mut().find(|x| x.task == c.task) {
            *slot = c;
        }
    }
    out.negotiation_rounds += second.negotiation_rounds;
    out.no_answers += second.no_answers;
    // The second pass screens the same bidders and hands over the same detectors: those events
    // are said once.
    for e in second.events {
        let again = matches!(
            e,
            NegotiationEvent::Filtered(_)
                | NegotiationEvent::Handover(_)
                | NegotiationEvent::Unassigned { .. }
        ) && out.events.contains(&e);
        if !again {
            out.events.push(e);
        }
    }
    out.moves.extend(second.moves);
    Ok(out)
}
