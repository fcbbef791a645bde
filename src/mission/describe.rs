//! One line for people per mission event (the viewer's event log).

use super::events::{HandoverReason, MissionEvent};
use crate::game::{Alone, Answer, FilterReason, Filtered, FormationStep, Request};
use crate::model::UavId;

/// `U1,U3,U5`.
fn ids(v: &[UavId]) -> String {
    v.iter()
        .map(|u| format!("U{u}"))
        .collect::<Vec<_>>()
        .join(",")
}

impl MissionEvent {
    /// A negotiation's events (proposals, bids, formation steps, requests, answers, coalitions,
    /// re-formations, handovers, filtering); `None` for any other.
    fn describe_negotiation(&self) -> Option<String> {
        use MissionEvent as E;
        Some(match self {
            E::Proposal {
                round,
                task,
                leader,
                bidders,
            } => {
                format!("U{leader} proposes task {task} (round {round}): {bidders} bids")
            }
            E::Bid { task, uav, .. } => format!("U{uav} bids for task {task}"),
            E::Formation {
                step:
                    FormationStep {
                        round,
                        task,
                        members,
                        value,
                        feasible,
                    },
                ..
            } => format!(
                "task {task} round {round}: {{{}}} v = {value:.3}{}",
                ids(members),
                if *feasible { "" } else { " (infeasible)" }
            ),
            E::Request(Request { task, uav, .. }) => format!("task {task} asks U{uav}"),
            E::Answer(Answer { task, uav, yes, .. }) => {
                format!(
                    "U{uav} answers {} to task {task}",
                    if *yes { "yes" } else { "no" }
                )
            }
            E::Infeasible { task, leader, .. } => {
                format!("task {task}: no feasible coalition; U{leader} waits")
            }
            E::Alone(Alone { task, leader }) => format!("U{leader} handles task {task} alone"),
            E::Coalition {
                task,
                members,
                snr,
                efficiency_factor,
                ..
            } => format!(
                "S{task}{{{}}} agreed: SNR {snr:.3}, E.F. {efficiency_factor:.2}",
                ids(members)
            ),
            E::Reformation { task, without } => format!("task {task} re-forms without U{without}"),
            E::LeaderHandover {
                task,
                from,
                to,
                reason,
            } => match reason {
                HandoverReason::Disabled => format!("task {task}: U{to} takes over from U{from}"),
                HandoverReason::Untrusted => {
                    format!("task {task}: U{from} is untrusted; U{to} leads")
                }
            },
            E::Unassigned { task, detector } => {
                format!("task {task}: U{detector} is untrusted and no trusted UAV is free")
            }
            E::Filtered(Filtered {
                uav,
                reason,
                trust,
                credit,
                ..
            }) => match reason {
                FilterReason::Untrusted => {
                    format!("U{uav} filtered out: trust {trust:.2} below trust_min")
                }
                FilterReason::Credit => {
                    format!("U{uav} filtered out: credit {credit:.2} below min_credit")
                }
            },
            _ => return None,
        })
    }

    /// One line for people (the viewer's event log); a negotiation's events through
    /// [`MissionEvent::describe_negotiation`].
    pub fn describe(&self) -> String {
        use MissionEvent as E;
        match self {
            E::Appear { task, .. } => format!("target {task} appears"),
            E::Detection {
                uav,
                task,
                distance_m,
            } => {
                format!("U{uav} detects target {task} at {distance_m:.0} m")
            }
            E::Arrival { task, uav } => format!("U{uav} arrives at task {task}"),
            E::ObstacleCollision { uav, obstacle, .. } => {
                format!("U{uav} hits obstacle {obstacle}")
            }
            E::Execution {
                task,
                completed,
                shortfall,
                ..
            } => {
                if *completed {
                    format!("task {task} executed")
                } else {
                    format!("task {task} fell short of {}", shortfall.join(", "))
                }
            }
            E::CreditUpdate { task, .. } => format!("credits updated after task {task}"),
            E::Collision { uav, other, .. } => format!("U{uav} and U{other} collide"),
            E::GroundCollision { uav, with, .. } => format!("U{uav} hits the {with}"),
            E::GroundImpact { uav } => format!("disabled U{uav} reaches the ground"),
            E::NearMiss {
                uav,
                other,
                min_gap_m,
                ..
            } => {
                format!("near miss U{uav}–U{other} ({min_gap_m:.2} m)")
            }
            E::Disabled { uav, reason } => format!("U{uav} disabled: {reason}"),
            E::Fault { uav, fault } => format!("U{uav} fault: {fault}"),
            E::TrustUpdate { task, .. } => format!("trust updated after task {task}"),
            E::TargetAbandoned { task, attempts } => {
                format!("target {task} abandoned after {attempts} attempts")
            }
            E::Abandoned { task } => format!("task {task} abandoned"),
            E::Stuck {
                task,
                uav,
                distance_m,
                stalled_s,
            } => format!(
                "U{uav} stuck {distance_m:.1} m from its slot for task {task} ({stalled_s:.0} s)"
            ),
            E::CoalitionReleased {
                task,
                members,
                reason,
                ..
            } => format!(
                "coalition of task {task} released ({}): {}",
                reason.name(),
                ids(members)
            ),
            E::NegotiationLost {
                task,
                uav,
                step,
                why,
            } => format!("task {task}: {step} with U{uav} failed ({why}); the leader forms again"),
            E::LeftField { uav, .. } => format!("U{uav} left the field"),
            E::EnteredField { uav } => format!("U{uav} is back in the field"),
            E::Replenishing { uav } => format!("U{uav} returns to refill"),
            E::Replenished { uav } => format!("U{uav} refilled"),
            E::End {
                reason,
                completed,
                failed,
            } => {
                format!("mission ends ({reason}): {completed} done, {failed} short")
            }
            E::Proposal { .. }
            | E::Bid { .. }
            | E::Formation { .. }
            | E::Request(_)
            | E::Answer(_)
            | E::Infeasible { .. }
            | E::Alone(_)
            | E::Coalition { .. }
            | E::Reformation { .. }
            | E::LeaderHandover { .. }
            | E::Unassigned { .. }
            | E::Filtered(_) => self.describe_negotiation().unwrap_or_default(),
        }
    }
}
