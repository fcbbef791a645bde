//! The mission's event log: every step of the protocol and every physical incident, one JSON
//! object per line (`events.jsonl`), each with its sim time `t` in seconds and its `kind`.
//!
//! Each kind has a fixed set of fields (an absent id is `null`, never a missing key; only the
//! line-of-sight fields of a `bid` and a `formation` are written just where the world has
//! obstacles, and a `collision` with one names it as `obstacle`); ids are
//! integers named by what they are: `task` for a task or its target (the same id), `uav` for a
//! UAV, or a role (`leader`, `other`, `from`, `to`, `detector`, `without`) where one event names
//! several. `docs/events.schema.json` is the schema, checked against a run by
//! `tests/output_tidy.rs`.

use crate::game::{
    Alone, Answer, CreditUpdate, Filtered, FormationStep, Handover, NegotiationEvent, Request,
};
use crate::io::sink::RowSink;
use crate::model::{TaskId, UavId};
use crate::physics::{Impact, Part};
use serde::{Serialize, Serializer};
use std::fmt;

crate::names::closed_set! {
    /// What a UAV that is not flying free touched.
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    pub enum Obstacle {
        /// The ground.
        Ground = "ground",
        /// The base station's mast.
        Base = "base",
        /// One of the world's static obstacles (MODEL.md §8b).
        Obstacle = "obstacle",
    }
}

/// The `other` of a collision with a static obstacle: written `"obstacle"`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ObstacleTag;

impl Serialize for ObstacleTag {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str("obstacle")
    }
}

/// How a contact struck, as a collision event writes it (every field `null` when unknown).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct ImpactFields {
    /// The deepest contact point, metres.
    pub point_m: Option<[f64; 3]>,
    /// Approach speed along the contact normal at impact, m/s.
    pub normal_speed_mps: Option<f64>,
    /// Speed of the two bodies relative to each other at the contact point, m/s: the impact
    /// speed the mission's statistics use (a rotor disc's edge striking another's face has a
    /// nearly vertical normal, so its normal speed says little of how hard it hit).
    pub relative_speed_mps: Option<f64>,
    /// Largest contact force over the first two steps of the contact, newtons (Rapier's
    /// contact-force events; the event is logged at the end of the second).
    pub peak_force_n: Option<f64>,
}

impl From<Option<Impact>> for ImpactFields {
    fn from(i: Option<Impact>) -> Self {
        i.map_or_else(ImpactFields::default, |i| ImpactFields {
            point_m: Some(i.point_m.to_array()),
            normal_speed_mps: Some(i.normal_speed_mps),
            relative_speed_mps: Some(i.relative_speed_mps),
            peak_force_n: Some(i.peak_force_n),
        })
    }
}

/// A failure of a UAV's controller or body.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Fault {
    /// The controller's thrust was not finite (the force it asked for); the thrust is cut.
    ControllerOutput([f64; 3]),
    /// The body's state went non-finite and Rapier quarantined it.
    Quarantined,
}

impl fmt::Display for Fault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Fault::ControllerOutput(force) => {
                write!(f, "controller output is not finite ({force:?}); thrust cut")
            }
            Fault::Quarantined => f.write_str("body state went non-finite; Rapier quarantined it"),
        }
    }
}

/// Why a UAV dropped out of the mission.
#[derive(Clone, Debug, PartialEq)]
pub enum DisableReason {
    /// Its controller failed ([`Fault::ControllerOutput`]).
    ControllerFault,
    /// It collided with another UAV under `collisions = "disable"`.
    Collision,
    /// It hit the ground or the mast under `collisions = "disable"`.
    Obstacle(Obstacle),
    /// Its body state went non-finite ([`Fault::Quarantined`]).
    NonFiniteState,
    /// Taken out from outside ([`crate::mission::Mission::inject_fault`]), with the caller's words.
    Injected(String),
}

impl fmt::Display for DisableReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DisableReason::ControllerFault => f.write_str("controller fault"),
            DisableReason::Collision => f.write_str("collision"),
            DisableReason::Obstacle(with) => write!(f, "{with} collision"),
            DisableReason::NonFiniteState => f.write_str("non-finite body state"),
            DisableReason::Injected(why) => f.write_str(why),
        }
    }
}

/// Why a task changed leader.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum HandoverReason {
    /// The leader dropped out; a member takes over.
    Disabled,
    /// The detector's trust is below `game.trust_min` (MODEL.md §7b).
    Untrusted,
}

/// One member's trust after an execution (MODEL.md §7b).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct TrustChange {
    /// The member.
    pub uav: UavId,
    /// `o_i`: the share of its commitment it delivered.
    pub delivered: f64,
    /// `w_i`: the evidence weight (`o_i`, or 0 when the shortfall was its; MODEL.md §7b).
    pub w: f64,
    /// Whether the task fell short on a type its full delivery would have met.
    pub shortfall_theirs: bool,
    /// Its trust after.
    pub trust: f64,
    /// `s_i` after (promises kept).
    pub s: f64,
    /// `f_i` after (promises broken).
    pub f: f64,
    /// `t̂_i` after: its expected delivered share (MODEL.md §7c).
    pub expected: f64,
}

/// One member's credit after an execution (MODEL.md §7).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct CreditChange {
    /// The member.
    pub uav: UavId,
    /// `ΔC_i`: its gain.
    pub delta: f64,
    /// `C_i` after normalisation.
    pub credit: f64,
}

impl From<&CreditUpdate> for CreditChange {
    fn from(u: &CreditUpdate) -> CreditChange {
        CreditChange {
            uav: u.uav,
            delta: u.gain,
            credit: u.after,
        }
    }
}

crate::names::closed_set! {
    /// Why a mission ended, as `events.jsonl` and `summary.json` name it.
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    pub enum EndReason {
        /// It reached its duration (or the time it was run to).
        Duration = "duration",
        /// Every target appeared and was done, with `mission.end_when_done`.
        AllTargetsDone = "all targets done",
        /// Every target appeared and was done or abandoned (`mission.max_attempts_per_target`),
        /// at least one abandoned, with `mission.end_when_done`.
        AllTargetsSettled = "all targets done or abandoned",
        /// It was stopped from outside (SIGINT or SIGTERM to `covey run`) before any of the
        /// above; what was simulated up to then is complete.
        Interrupted = "interrupted",
    }
}

/// Serialises a value as the string its `Display` writes.
fn as_text<T: fmt::Display, S: Serializer>(value: &T, s: S) -> Result<S::Ok, S::Error> {
    s.collect_str(value)
}

impl Serialize for Fault {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        as_text(self, s)
    }
}

impl Serialize for DisableReason {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        as_text(self, s)
    }
}

crate::names::closed_set! {
    /// Why a coalition was released before executing.
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    pub enum ReleaseReason {
        /// A member got stuck twice on its way to its slot (MODEL.md §2c).
        Stuck = "stuck",
    }
}

/// Every `kind` a [`MissionEvent`] is written with, in the order `docs/events.schema.json`
/// lists them (one branch each; `tests/output_tidy.rs` checks the two agree).
pub const EVENT_KINDS: [&str; 34] = [
    "appear",
    "detection",
    "proposal",
    "bid",
    "formation",
    "request",
    "answer",
    "infeasible",
    "alone",
    "coalition",
    "arrival",
    "execution",
    "credit_update",
    "collision",
    "ground_collision",
    "ground_impact",
    "near_miss",
    "disabled",
    "fault",
    "reformation",
    "leader_handover",
    "unassigned",
    "filtered",
    "trust_update",
    "stuck",
    "coalition_released",
    "negotiation_lost",
    "target_abandoned",
    "abandoned",
    "left_field",
    "entered_field",
    "replenishing",
    "replenished",
    "end",
];

/// One thing that happened in a mission.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum MissionEvent {
    /// A target appeared (`task`: the target's id, which is its task's).
    Appear { task: TaskId, position: [f64; 3] },
    /// A free UAV's sensor found a target.
    Detection {
        uav: UavId,
        task: TaskId,
        distance_m: f64,
    },
    /// A leader broadcast a proposal (negotiation round `round`).
    Proposal {
        round: u32,
        task: TaskId,
        leader: UavId,
        bidders: usize,
    },
    /// A UAV bid for a task; where the world has obstacles, whether the target sees it and it
    /// sees the base where it is (MODEL.md §8b).
    Bid {
        round: u32,
        task: TaskId,
        uav: UavId,
        #[serde(skip_serializing_if = "Option::is_none")]
        los_target: Option<bool>,
        #[serde(skip_serializing_if = "Option::is_none")]
        los_base: Option<bool>,
    },
    /// A leader formed a coalition over its bidders; where the world has obstacles, each
    /// member's sight of the target and of the base, parallel to `members`.
    Formation {
        #[serde(flatten)]
        step: FormationStep,
        #[serde(skip_serializing_if = "Option::is_none")]
        los_target: Option<Vec<bool>>,
        #[serde(skip_serializing_if = "Option::is_none")]
        los_base: Option<Vec<bool>>,
    },
    /// A leader asked a follower to join.
    Request(Request),
    /// A follower answered a request.
    Answer(Answer),
    /// A leader found no feasible coalition; it waits and retries when UAVs free up. `reason`:
    /// the term that fails for every bidder together (MODEL.md §2c).
    Infeasible {
        task: TaskId,
        leader: UavId,
        reason: String,
    },
    /// The detector covers the task alone.
    Alone(Alone),
    /// The coalition that will serve a task, as finally agreed.
    Coalition {
        task: TaskId,
        leader: UavId,
        members: Vec<UavId>,
        value: f64,
        snr: f64,
        efficiency_factor: f64,
    },
    /// A member reached its service point.
    Arrival { task: TaskId, uav: UavId },
    /// Every member had arrived and the task was executed (MODEL.md §6).
    Execution {
        task: TaskId,
        members: Vec<UavId>,
        completed: bool,
        /// Names of the required types that fell short.
        shortfall: Vec<String>,
    },
    /// Credits after a task (MODEL.md §7): each member's gain and normalised credit.
    CreditUpdate {
        task: TaskId,
        /// Every member's gain and credit after.
        members: Vec<CreditChange>,
    },
    /// Two UAV hulls touched: `uav` and `other`, each with the task it flew for
    /// or served, and how they struck (`null` where Rapier gave no contact manifold).
    Collision {
        uav: UavId,
        other: UavId,
        task: Option<TaskId>,
        other_task: Option<TaskId>,
        #[serde(flatten)]
        impact: ImpactFields,
        /// The part of `uav` that touched.
        part: Option<Part>,
        /// The part of `other` that touched.
        other_part: Option<Part>,
    },
    /// A UAV touched static obstacle `obstacle` (MODEL.md §8b): `other` is `"obstacle"`, with
    /// the fields of a UAV collision (`other_task` and `other_part` are `null`).
    #[serde(rename = "collision")]
    ObstacleCollision {
        uav: UavId,
        other: ObstacleTag,
        obstacle: usize,
        task: Option<TaskId>,
        other_task: Option<TaskId>,
        #[serde(flatten)]
        impact: ImpactFields,
        /// The part of `uav` that touched.
        part: Option<Part>,
        /// Always `null`.
        other_part: Option<Part>,
    },
    /// A flying UAV touched the ground or the base station's mast (`with`).
    GroundCollision {
        uav: UavId,
        task: Option<TaskId>,
        with: Obstacle,
        #[serde(flatten)]
        impact: ImpactFields,
        /// The part of `uav` that touched.
        part: Option<Part>,
    },
    /// A UAV that had dropped out reached the ground.
    GroundImpact { uav: UavId },
    /// Two UAVs came within the safety distance and parted without touching.
    NearMiss {
        uav: UavId,
        other: UavId,
        min_gap_m: f64,
        task: Option<TaskId>,
        other_task: Option<TaskId>,
    },
    /// A UAV dropped out of the mission.
    Disabled { uav: UavId, reason: DisableReason },
    /// A fault: a controller output or body state that is not finite.
    Fault { uav: UavId, fault: Fault },
    /// A coalition lost a member and forms again without it.
    Reformation { task: TaskId, without: UavId },
    /// The task changed leader: the leader dropped out and a member takes over, or an
    /// untrusted detector handed it to the most trusted free UAV.
    LeaderHandover {
        task: TaskId,
        from: UavId,
        to: UavId,
        reason: HandoverReason,
    },
    /// An untrusted detector found no trusted free UAV to lead; it holds the task until one is.
    Unassigned { task: TaskId, detector: UavId },
    /// A UAV was left out of a task's bidders for the first time in the mission.
    Filtered(Filtered),
    /// Trust after a task (MODEL.md §7b), for every member that committed a consumable.
    TrustUpdate {
        task: TaskId,
        members: Vec<TrustChange>,
    },
    /// A member flying to its service point came no closer than 1 m in `stalled_s` seconds
    /// (`mission.stuck_after_s`, MODEL.md §2c): its coalition re-assigns the slots, or the
    /// second time is released.
    Stuck {
        task: TaskId,
        uav: UavId,
        distance_m: f64,
        stalled_s: f64,
    },
    /// A coalition was dissolved before executing: its members search again and its target
    /// can be detected again (an attempt).
    CoalitionReleased {
        task: TaskId,
        leader: UavId,
        members: Vec<UavId>,
        reason: ReleaseReason,
    },
    /// Over the radio (MODEL.md §8c), a step of a negotiation failed with `uav`: its `step`
    /// (request, answer or commit) was lost after its retries, timed out or declined, or the
    /// member was committed elsewhere; the leader negotiates again without it.
    NegotiationLost {
        task: TaskId,
        uav: UavId,
        step: String,
        why: String,
    },
    /// A target's attempts (shortfalls and released coalitions) reached
    /// `mission.max_attempts_per_target`: it is given up.
    TargetAbandoned { task: TaskId, attempts: u32 },
    /// A task lost every member; its target can be detected again.
    Abandoned { task: TaskId },
    /// A UAV left the field (beyond the margin).
    LeftField { uav: UavId, position: [f64; 3] },
    /// A UAV came back inside the field.
    EnteredField { uav: UavId },
    /// A UAV heads back to the base to refill.
    Replenishing { uav: UavId },
    /// A UAV refilled at the base.
    Replenished { uav: UavId },
    /// The mission ended.
    End {
        reason: EndReason,
        completed: u32,
        failed: u32,
    },
}

impl MissionEvent {
    /// This event with the sight of its bidder or members where `sight` has it (a `bid` and a
    /// `formation` in a world with obstacles, MODEL.md §8b); any other event as it is.
    pub fn with_sight(self, sight: &crate::game::Channels) -> MissionEvent {
        if sight.sight.is_empty() {
            return self;
        }
        match self {
            MissionEvent::Bid {
                round, task, uav, ..
            } => {
                let s = sight.sight_of(task, uav);
                MissionEvent::Bid {
                    round,
                    task,
                    uav,
                    los_target: Some(s.target),
                    los_base: Some(s.base),
                }
            }
            MissionEvent::Formation { step, .. } => {
                let s: Vec<_> = step
                    .members
                    .iter()
                    .map(|&m| sight.sight_of(step.task, m))
                    .collect();
                MissionEvent::Formation {
                    los_target: Some(s.iter().map(|x| x.target).collect()),
                    los_base: Some(s.iter().map(|x| x.base).collect()),
                    step,
                }
            }
            other => other,
        }
    }

    /// The events one step of a negotiation is logged as: a proposal and one bid per bidder, or
    /// the formation, request, answer or lone leader with the negotiation's own payload. An infeasible leader is logged
    /// once per coalition after the negotiation (with its leader), so it gives none here.
    pub fn from_negotiation(e: &NegotiationEvent) -> Vec<MissionEvent> {
        use NegotiationEvent as N;
        match e.clone() {
            N::Proposal {
                round,
                task,
                leader,
                bidders,
            } => std::iter::once(MissionEvent::Proposal {
                round,
                task,
                leader,
                bidders: bidders.len(),
            })
            .chain(bidders.into_iter().map(|uav| MissionEvent::Bid {
                round,
                task,
                uav,
                los_target: None,
                los_base: None,
            }))
            .collect(),
            N::Formation(step) => vec![MissionEvent::Formation {
                step,
                los_target: None,
                los_base: None,
            }],
            N::Request(r) => vec![MissionEvent::Request(r)],
            N::Answer(a) => vec![MissionEvent::Answer(a)],
            N::Alone(a) => vec![MissionEvent::Alone(a)],
            N::Infeasible { .. } => Vec::new(),
            N::Handover(Handover { task, from, to, .. }) => vec![MissionEvent::LeaderHandover {
                task,
                from,
                to,
                reason: HandoverReason::Untrusted,
            }],
            N::Unassigned { task, detector } => vec![MissionEvent::Unassigned { task, detector }],
            // The mission logs a UAV's first filtering only (`Mission::apply_negotiation`).
            N::Filtered(_) => Vec::new(),
        }
    }
}

/// One line of `events.jsonl`: the sim time, then the event's fields.
#[derive(Serialize)]
pub struct EventLine {
    /// Sim time, s.
    pub t: f64,
    /// The event.
    #[serde(flatten)]
    pub event: MissionEvent,
}

/// Where events go: a row sink (usually `events.jsonl`'s, from the layer above), with a count
/// and the first write error kept so that a full disk ends the run with a message instead of a
/// panic, and optionally every event kept in memory.
pub struct EventLog {
    out: Option<Box<dyn RowSink<EventLine>>>,
    written: u64,
    error: Option<std::io::Error>,
    keep: Option<Vec<(f64, MissionEvent)>>,
}

impl EventLog {
    /// A log handing every event to `out`.
    pub fn to(out: Box<dyn RowSink<EventLine>>) -> EventLog {
        EventLog {
            out: Some(out),
            written: 0,
            error: None,
            keep: None,
        }
    }

    /// A log that only counts, from `count` on (a closed log keeps its count).
    pub fn counted(count: u64) -> EventLog {
        EventLog {
            written: count,
            ..EventLog::discard()
        }
    }

    /// A log that only counts (benchmarks).
    pub fn discard() -> EventLog {
        EventLog {
            out: None,
            written: 0,
            error: None,
            keep: None,
        }
    }

    /// A log that keeps every event in memory (tests, the viewer).
    pub fn in_memory() -> EventLog {
        EventLog {
            out: None,
            written: 0,
            error: None,
            keep: Some(Vec::new()),
        }
    }

    /// Records `event` at sim time `t`.
    pub fn push(&mut self, t: f64, event: MissionEvent) {
        self.written += 1;
        let line = EventLine { t, event };
        if let Some(out) = self.out.as_mut() {
            if self.error.is_none() {
                if let Err(e) = out.row(&line) {
                    self.error = Some(e);
                }
            }
        }
        if let Some(keep) = self.keep.as_mut() {
            keep.push((t, line.event));
        }
    }

    /// Events recorded so far.
    pub fn count(&self) -> u64 {
        self.written
    }

    /// The events kept in memory (empty unless [`EventLog::in_memory`]).
    pub fn kept(&self) -> &[(f64, MissionEvent)] {
        self.keep.as_deref().unwrap_or(&[])
    }

    /// Takes the events kept in memory so far, leaving the log empty (a viewer's incremental
    /// read; the count is unchanged).
    pub fn drain_kept(&mut self) -> Vec<(f64, MissionEvent)> {
        self.keep.as_mut().map(std::mem::take).unwrap_or_default()
    }

    /// Flushes the writer and returns the first write error, if any.
    pub fn finish(&mut self) -> std::io::Result<()> {
        if let Some(e) = self.error.take() {
            return Err(e);
        }
        if let Some(out) = self.out.as_mut() {
            out.finish()?;
        }
        Ok(())
    }
}
