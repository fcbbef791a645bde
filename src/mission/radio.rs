//! The negotiation over the radio (MODEL.md §8c, `network.model = "radio"`): each message of the
//! protocol is a frame on the channel of [`crate::network`], and each UAV acts on what it heard.
//!
//! A leader's proposal is a broadcast; a free UAV that hears it and holds a required type bids
//! (unicast to the leader); the leader forms, after `network.bid_window_s`, over the bids it
//! received (the rest count as declining), with the positions as of its proposal; it asks each
//! member (a request, unicast); a member answers Yes when it is free in its own view and then
//! holds itself for that leader; after every Yes the leader commits each member (unicast); when
//! every commit is acknowledged the coalition flies. A request unanswered in
//! `network.answer_timeout_s`, a No, a frame dropped after its retries, or a member no longer
//! free when the commits land count as No: the leader negotiates again without that member, so
//! §2c's liveness holds under any loss. A member that said Yes and hears no commit in
//! `network.commit_timeout_s` frees itself. After an execution the leader broadcasts the
//! standings (credits and trust).

use std::collections::{BTreeMap, BTreeSet};

use glam::DVec3;
use serde::Serialize;

use super::tasks::Negotiated;
use super::{Mission, MissionError, MissionEvent, UavActivity};
use crate::model::{TaskId, UavId};
use crate::network::{Channel, Delivery, Dest, Done, Fate, FrameId, NetworkSettings};

crate::names::closed_set! {
    /// A message of the protocol (MODEL.md §8c; sizes in docs/network.md).
    #[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord)]
    pub enum MessageKind {
        /// A leader's proposal: task, position, requirement, deadline (broadcast).
        #[default]
        Proposal = "proposal",
        /// A bid: resources, position, credit and trust (unicast to the leader).
        Bid = "bid",
        /// A leader asks a selected member (unicast).
        Request = "request",
        /// The member's Yes or No (unicast to the leader).
        Answer = "answer",
        /// The final coalition, to each member (unicast).
        Commit = "commit",
        /// Credits and trust after an execution (broadcast).
        Standings = "standings",
    }
}

/// Bytes of every message's header: kind, flags, task, sender, sequence.
const HEADER_BYTES: u32 = 8;

impl MessageKind {
    /// The payload of this message with `j` resource types and `m` members, bytes
    /// (docs/network.md has the table).
    pub fn payload_bytes(self, j: usize, m: usize) -> u32 {
        let (j, m) = (j as u32, m as u32);
        HEADER_BYTES
            + match self {
                MessageKind::Proposal => 12 + 4 * j + 4,
                MessageKind::Bid => 12 + 4 * j + 4 + 4,
                MessageKind::Request => 2 + 4,
                MessageKind::Answer => 1,
                MessageKind::Commit => 1 + 2 * m,
                MessageKind::Standings => 10 * m,
            }
    }
}

/// One row of `messages.csv`: a frame of the protocol, from queueing to done.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct MessageRow {
    /// When the sender queued it, s.
    pub t_s: f64,
    /// What it carries.
    pub kind: MessageKind,
    /// The task it is about.
    pub task: TaskId,
    /// Its sender.
    pub sender: UavId,
    /// Its receiver's id, or `broadcast`.
    pub receiver: String,
    /// Frame bytes (payload and 64 bytes of headers).
    pub bytes: u32,
    /// Its airtime, every transmission together, s.
    pub airtime_s: f64,
    /// Transmissions.
    pub attempts: u32,
    /// UAVs that received it (a unicast frame: 1 when delivered, else 0).
    pub received_by: u32,
    /// From queueing to its (first) delivery, s; empty when nobody received it.
    pub delay_s: Option<f64>,
    /// How it ended at the sender (`sent`, `acked`, `retry_limit`, `expired`, `queue_full`)
    /// and, where receivers that could have heard it did not, why (`collided`: their preamble
    /// was buried; `busy`: already receiving or transmitting; `corrupted`).
    pub outcome: String,
}

#[derive(Clone, Debug)]
struct InFlight {
    kind: MessageKind,
    task: TaskId,
    sender: UavId,
    receiver: Option<UavId>,
    received_by: u32,
    first_delivery_s: Option<f64>,
}

/// Where one task's negotiation is.
enum Stage {
    /// Collecting bids until `close_s`.
    Bidding {
        close_s: f64,
        proposed_s: f64,
        bids: BTreeSet<UavId>,
        positions: Vec<DVec3>,
    },
    /// Formed; asking the members. `waiting`: no answer yet; `deadline_s`: answers due.
    Asking {
        agreed: Negotiated,
        members: Vec<UavId>,
        waiting: BTreeSet<UavId>,
        deadline_s: f64,
    },
    /// Every member said Yes; committing them. `waiting`: commits not yet acknowledged.
    Committing {
        agreed: Negotiated,
        members: Vec<UavId>,
        waiting: BTreeSet<UavId>,
    },
}

/// The mission's radio: the channel and the protocol state of every open negotiation.
pub(super) struct RadioNet {
    channel: Channel,
    settings: NetworkSettings,
    resource_types: usize,
    frames: BTreeMap<FrameId, InFlight>,
    rounds: BTreeMap<TaskId, Stage>,
    /// UAVs that said Yes, each held for its leader's task until a commit or its timeout.
    held: BTreeMap<UavId, (TaskId, f64)>,
    /// Members a leader forms without next time (they said No or were lost).
    excluded: BTreeMap<TaskId, BTreeSet<UavId>>,
    /// When each task's first proposal went out (negotiation latency).
    proposed: BTreeMap<TaskId, f64>,
    pub(super) rows: Vec<MessageRow>,
    /// Detection → formation latencies of the formed coalitions, s.
    pub(super) latencies_s: Vec<f64>,
    /// Failed negotiation steps.
    lost_steps: usize,
}

impl RadioNet {
    pub(super) fn new(settings: NetworkSettings, radio: crate::network::Radio, positions: Vec<DVec3>, resource_types: usize, seed: u64) -> RadioNet {
        RadioNet {
            channel: Channel::new(
                radio,
                positions,
                crate::rng::stream(seed, crate::rng::Purpose::Network, &[]),
            ),
            settings,
            resource_types,
            frames: BTreeMap::new(),
            rounds: BTreeMap::new(),
            held: BTreeMap::new(),
            excluded: BTreeMap::new(),
            proposed: BTreeMap::new(),
            rows: Vec::new(),
            latencies_s: Vec::new(),
            lost_steps: 0,
        }
    }

    /// Whether `task` is being negotiated over the radio.
    pub(super) fn open(&self, task: TaskId) -> bool {
        self.rounds.contains_key(&task)
    }

    /// UAVs held for some leader (no other leader may ask them).
    pub(super) fn held(&self) -> impl Iterator<Item = UavId> + '_ {
        self.held.keys().copied()
    }

    /// The channel's busy time so far, s.
    pub(super) fn busy_s(&self) -> f64 {
        self.channel.busy_s()
    }

    fn send(&mut self, at_s: f64, kind: MessageKind, task: TaskId, from: (UavId, usize), to: Option<(UavId, usize)>, members: usize) {
        let dest = to.map_or(Dest::Broadcast, |(_, i)| Dest::Unicast(i));
        let bytes = kind.payload_bytes(self.resource_types, members);
        let id = self.channel.send(at_s, from.1, dest, bytes);
        self.frames.insert(
            id,
            InFlight {
                kind,
                task,
                sender: from.0,
                receiver: to.map(|t| t.0),
                received_by: 0,
                first_delivery_s: None,
            },
        );
    }

    fn row(&mut self, d: &Done) -> Option<(InFlight, Fate)> {
        let f = self.frames.remove(&d.frame)?;
        let mut outcome = fate_name(d.fate).name().to_string();
        let m = d.misses;
        for (n, why) in [(m.undetected, "collided"), (m.receiving + m.transmitting, "busy"), (m.corrupted, "corrupted")] {
            if n > 0 {
                outcome.push_str(&format!(" {why}:{n}"));
            }
        }
        self.rows.push(MessageRow {
            t_s: d.queued_s,
            kind: f.kind,
            task: f.task,
            sender: f.sender,
            receiver: f.receiver.map_or("broadcast".into(), |r| r.0.to_string()),
            bytes: d.bytes,
            airtime_s: d.airtime_s,
            attempts: d.transmissions,
            received_by: f.received_by,
            delay_s: f.first_delivery_s.map(|s| s - d.queued_s),
            outcome,
        });
        Some((f, d.fate))
    }
}

/// The summary's network block (MODEL.md §8c): what the negotiation cost on the channel.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct NetworkSummary {
    /// Frames of the protocol sent (done at their senders).
    pub frames: usize,
    /// Their bytes.
    pub bytes: u64,
    /// Frames and bytes per executed task (every frame of the run over the executed tasks;
    /// `null` when none executed).
    pub frames_per_task: Option<f64>,
    /// … bytes.
    pub bytes_per_task: Option<f64>,
    /// The share of the run during which some frame was on the air.
    pub channel_busy_share: f64,
    /// Detection (first proposal) to formation, s, over the coalitions formed: mean and
    /// largest (`null`: none formed).
    pub negotiation_latency_mean_s: Option<f64>,
    /// … largest.
    pub negotiation_latency_max_s: Option<f64>,
    /// Failed negotiation steps (a request, answer or commit lost, timed out or declined).
    pub lost_steps: usize,
    /// By message kind, in the order of [`MessageKind::ALL`].
    pub by_kind: Vec<KindSummary>,
}

/// One message kind's frames in [`NetworkSummary`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct KindSummary {
    /// The kind.
    pub kind: MessageKind,
    /// Frames.
    pub frames: usize,
    /// Bytes.
    pub bytes: u64,
    /// Unicast: the share acknowledged; broadcast: the share of the other UAVs that received
    /// it, on average (`null`: none sent).
    pub delivery_ratio: Option<f64>,
}

impl RadioNet {
    /// The network block of the summary at `t_s`, with `executed` tasks.
    pub(super) fn summary(&self, t_s: f64, executed: usize) -> NetworkSummary {
        let others = self.channel.len().saturating_sub(1).max(1) as f64;
        let by_kind = MessageKind::ALL
            .iter()
            .map(|&kind| {
                let rows: Vec<&MessageRow> = self.rows.iter().filter(|r| r.kind == kind).collect();
                let ratio = |r: &&MessageRow| {
                    if r.receiver == "broadcast" {
                        f64::from(r.received_by) / others
                    } else {
                        f64::from(u8::from(r.received_by > 0))
                    }
                };
                KindSummary {
                    kind,
                    frames: rows.len(),
                    bytes: rows.iter().map(|r| u64::from(r.bytes)).sum(),
                    delivery_ratio: (!rows.is_empty())
                        .then(|| rows.iter().map(ratio).sum::<f64>() / rows.len() as f64),
                }
            })
            .collect();
        let bytes: u64 = self.rows.iter().map(|r| u64::from(r.bytes)).sum();
        let per = |x: f64| (executed > 0).then(|| x / executed as f64);
        let n = self.latencies_s.len();
        NetworkSummary {
            frames: self.rows.len(),
            bytes,
            frames_per_task: per(self.rows.len() as f64),
            bytes_per_task: per(bytes as f64),
            channel_busy_share: if t_s > 0.0 { self.busy_s() / t_s } else { 0.0 },
            negotiation_latency_mean_s: (n > 0).then(|| self.latencies_s.iter().sum::<f64>() / n as f64),
            negotiation_latency_max_s: self.latencies_s.iter().copied().reduce(f64::max),
            lost_steps: self.lost_steps,
            by_kind,
        }
    }
}

crate::names::closed_set! {
    /// How a frame ended at its sender, as `messages.csv` spells it.
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    pub enum FateName {
        /// A broadcast sent once.
        Sent = "sent",
        /// Acknowledged.
        Acked = "acked",
        /// Not acknowledged after 7 transmissions.
        RetryLimit = "retry_limit",
        /// Waited 500 ms in the queue.
        Expired = "expired",
        /// The queue was full.
        QueueFull = "queue_full",
    }
}

fn fate_name(f: Fate) -> FateName {
    match f {
        Fate::Sent => FateName::Sent,
        Fate::Acked => FateName::Acked,
        Fate::RetryLimit => FateName::RetryLimit,
        Fate::Expired => FateName::Expired,
        Fate::QueueFull => FateName::QueueFull,
    }
}

/// What the radio needs the mission to do after a delivery or a frame done.
enum Reaction {
    None,
    Bid { task: TaskId, uav: UavId },
    Answer { task: TaskId, uav: UavId, yes: bool },
    Heard { task: TaskId, uav: UavId },
    Lost { task: TaskId, uav: UavId, step: MessageKind, why: &'static str },
    Committed { task: TaskId, uav: UavId },
}

impl Negotiated {
    /// The negotiation's events and the coalitions that did not form (settled at once), and
    /// each formed coalition alone (asked over the radio first).
    fn split(self) -> (Negotiated, Vec<Negotiated>) {
        let (formed, rest): (Vec<_>, Vec<_>) =
            self.coalitions.into_iter().partition(|a| a.coalition.formed);
        let held = formed
            .into_iter()
            .map(|a| Negotiated {
                events: Vec::new(),
                coalitions: vec![a],
                channels: self.channels.clone(),
            })
            .collect();
        let now = Negotiated {
            events: self.events,
            coalitions: rest,
            channels: self.channels,
        };
        (now, held)
    }

    /// The task, leader and members of a negotiation holding one formed coalition.
    fn formed_coalition(&self) -> (TaskId, UavId, Vec<UavId>) {
        let c = &self.coalitions[0].coalition;
        (c.task, c.leader, c.members.clone())
    }
}

impl Mission {
    fn radio_index(&self, id: UavId) -> (UavId, usize) {
        (id, self.uav_index[&id])
    }

    /// The radio phase: moves the radios to where the physics has the UAVs, runs the channel to
    /// `t` and lets each UAV react to what it heard, at the instant it heard it.
    pub(super) fn radio_step(&mut self, t: f64) {
        let Some(radio) = self.radio.as_mut() else {
            return;
        };
        if radio.channel.idle() && radio.rounds.is_empty() && radio.held.is_empty() {
            radio.channel.run_until(t, &|_, _| true);
            return;
        }
        for i in 0..self.uavs.len() {
            radio.channel.set_position(i, self.world.uav_position(i));
        }
        loop {
            let radio = self.radio.as_mut().expect("the radio");
            let obstacles = self.scenario.obstacles();
            let positions: Vec<DVec3> = (0..self.uavs.len()).map(|i| self.world.uav_position(i)).collect();
            let los = |a: usize, b: usize| obstacles.is_empty() || obstacles.line_of_sight(positions[a], positions[b]);
            let Some(at) = radio.channel.step_until(t, &los) else {
                break;
            };
            let reports = radio.channel.drain();
            for d in reports.delivered {
                let r = self.radio_delivered(&d);
                self.radio_react(at, r);
            }
            for d in reports.done {
                let r = self.radio_done(&d);
                self.radio_react(at, r);
            }
        }
        self.radio_timeouts(t);
    }

    fn radio_delivered(&mut self, d: &Delivery) -> Reaction {
        let radio = self.radio.as_mut().expect("the radio");
        let Some(f) = radio.frames.get_mut(&d.frame) else {
            return Reaction::None;
        };
        f.received_by += 1;
        f.first_delivery_s.get_or_insert(d.at_s);
        let (kind, task, sender) = (f.kind, f.task, f.sender);
        let to = self.uavs[d.to].uav.id;
        match kind {
            MessageKind::Proposal => Reaction::Bid { task, uav: to },
            MessageKind::Bid => Reaction::Heard { task, uav: sender },
            MessageKind::Request => Reaction::Answer { task, uav: to, yes: true },
            MessageKind::Answer => Reaction::Heard { task, uav: sender },
            MessageKind::Commit => Reaction::Committed { task, uav: to },
            MessageKind::Standings => Reaction::None,
        }
    }

    fn radio_done(&mut self, d: &Done) -> Reaction {
        let radio = self.radio.as_mut().expect("the radio");
        let Some((f, fate)) = radio.row(d) else {
            return Reaction::None;
        };
        let lost = !matches!(fate, Fate::Sent | Fate::Acked);
        match (f.kind, f.receiver) {
            (MessageKind::Request | MessageKind::Commit, Some(uav)) if lost => Reaction::Lost {
                task: f.task,
                uav,
                step: f.kind,
                why: "lost",
            },
            (MessageKind::Answer, Some(_)) if lost => Reaction::Lost {
                task: f.task,
                uav: f.sender,
                step: f.kind,
                why: "lost",
            },
            (MessageKind::Commit, Some(uav)) => Reaction::Committed { task: f.task, uav },
            _ => Reaction::None,
        }
    }

    fn radio_react(&mut self, at: f64, r: Reaction) {
        match r {
            Reaction::None => {}
            Reaction::Bid { task, uav } => {
                let i = self.uav_index[&uav];
                let radio = self.radio.as_ref().expect("the radio");
                let free = self.uavs[i].activity == UavActivity::Searching && !radio.held.contains_key(&uav);
                let bidding = matches!(radio.rounds.get(&task), Some(Stage::Bidding { .. }));
                let Some(a) = self.active.get(&task) else { return };
                let req = self.task_now(a).requirement;
                let holds = req
                    .iter()
                    .zip(&self.uavs[i].uav.resources)
                    .any(|(&need, &has)| need > 0.0 && has > 0.0);
                if free && bidding && holds && uav != a.leader {
                    let (from, to) = (self.radio_index(uav), self.radio_index(a.leader));
                    self.radio.as_mut().expect("the radio").send(at, MessageKind::Bid, task, from, Some(to), 0);
                }
            }
            Reaction::Heard { task, uav } => {
                let radio = self.radio.as_mut().expect("the radio");
                match radio.rounds.get_mut(&task) {
                    Some(Stage::Bidding { bids, .. }) => {
                        bids.insert(uav);
                    }
                    Some(Stage::Asking { waiting, .. }) => {
                        waiting.remove(&uav);
                    }
                    _ => {}
                }
            }
            Reaction::Answer { task, uav, yes } => {
                let i = self.uav_index[&uav];
                let radio = self.radio.as_mut().expect("the radio");
                let free = self.uavs[i].activity == UavActivity::Searching
                    && radio.held.get(&uav).is_none_or(|h| h.0 == task);
                let Some(leader) = self.active.get(&task).map(|a| a.leader) else { return };
                if yes && free {
                    let until = at + radio.settings.commit_timeout_s;
                    radio.held.insert(uav, (task, until));
                    let (from, to) = (self.radio_index(uav), self.radio_index(leader));
                    self.radio.as_mut().expect("the radio").send(at, MessageKind::Answer, task, from, Some(to), 0);
                } else {
                    // A No: the leader re-forms without it when the answers are due.
                    self.radio_failed(at, task, uav, MessageKind::Answer, "declined");
                }
            }
            Reaction::Lost { task, uav, step, why } => self.radio_failed(at, task, uav, step, why),
            Reaction::Committed { task, uav } => {
                let radio = self.radio.as_mut().expect("the radio");
                if let Some(Stage::Committing { waiting, .. }) = radio.rounds.get_mut(&task) {
                    waiting.remove(&uav);
                }
            }
        }
    }

    /// A step of `task`'s negotiation with `uav` failed: the leader negotiates again without it.
    fn radio_failed(&mut self, at: f64, task: TaskId, uav: UavId, step: MessageKind, why: &'static str) {
        let radio = self.radio.as_mut().expect("the radio");
        if !matches!(radio.rounds.get(&task), Some(Stage::Asking { .. } | Stage::Committing { .. })) {
            return;
        }
        radio.excluded.entry(task).or_default().insert(uav);
        radio.lost_steps += 1;
        radio.rounds.remove(&task);
        radio.held.retain(|_, h| h.0 != task);
        self.out.log.push(
            at,
            MissionEvent::NegotiationLost {
                task,
                uav,
                step: step.name().to_string(),
                why: why.to_string(),
            },
        );
        self.queue.to_negotiate.insert(task);
        self.queue.negotiation_close_s.get_or_insert(at);
    }

    fn radio_timeouts(&mut self, t: f64) {
        let radio = self.radio.as_mut().expect("the radio");
        radio.held.retain(|_, h| h.1 > t);
        let late: Vec<(TaskId, UavId)> = radio
            .rounds
            .iter()
            .filter_map(|(&k, s)| match s {
                Stage::Asking { waiting, deadline_s, .. } if *deadline_s <= t => waiting.first().map(|&u| (k, u)),
                _ => None,
            })
            .collect();
        for (task, uav) in late {
            self.radio_failed(t, task, uav, MessageKind::Answer, "timeout");
        }
    }

    /// Opens the radio negotiation of `tasks` at `t`: each leader broadcasts its proposal.
    pub(super) fn radio_propose(&mut self, t: f64, tasks: BTreeSet<TaskId>) {
        let positions: Vec<DVec3> = (0..self.uavs.len()).map(|i| self.world.uav_position(i)).collect();
        let window = self.radio.as_ref().expect("the radio").settings.bid_window_s;
        for task in tasks {
            let Some(leader) = self.active.get(&task).map(|a| a.leader) else { continue };
            let from = self.radio_index(leader);
            let radio = self.radio.as_mut().expect("the radio");
            radio.proposed.entry(task).or_insert(t);
            radio.send(t, MessageKind::Proposal, task, from, None, 0);
            radio.rounds.insert(
                task,
                Stage::Bidding {
                    close_s: t + window,
                    proposed_s: t,
                    bids: BTreeSet::new(),
                    positions: positions.clone(),
                },
            );
        }
    }

    /// Closes the bid windows due by `t`: the leaders form over the bids they heard, with the
    /// positions as of their proposals, and ask their members; a leader alone or with no
    /// feasible coalition is settled at once.
    pub(super) fn radio_close(&mut self, t: f64, stop: Option<crate::game::StopCheck<'_>>) -> Result<(), MissionError> {
        let radio = self.radio.as_mut().expect("the radio");
        let due: Vec<TaskId> = radio
            .rounds
            .iter()
            .filter(|(_, s)| matches!(s, Stage::Bidding { close_s, .. } if *close_s <= t + 1e-12))
            .map(|(&k, _)| k)
            .collect();
        if due.is_empty() {
            return Ok(());
        }
        let mut heard = BTreeMap::new();
        let mut proposed_s = t;
        let mut snapshot = Vec::new();
        for k in &due {
            if let Some(Stage::Bidding { bids, proposed_s: p, positions, .. }) = radio.rounds.remove(k) {
                let excluded = radio.excluded.remove(k).unwrap_or_default();
                heard.insert(*k, bids.difference(&excluded).copied().collect::<BTreeSet<_>>());
                proposed_s = proposed_s.min(p);
                snapshot = positions;
            }
        }
        let tasks: BTreeSet<TaskId> = due.iter().copied().collect();
        let attempt = self.begin_attempt_at(&snapshot);
        let agreed = self.negotiation(proposed_s, &tasks, attempt, stop, Some(&heard))?;
        let (now, held) = agreed.split();
        self.apply_negotiation(t, now)?;
        let window = self.radio.as_ref().expect("the radio").settings.answer_timeout_s;
        for one in held {
            let (task, leader, members) = one.formed_coalition();
            let asked: Vec<UavId> = members.iter().copied().filter(|&m| m != leader).collect();
            if asked.is_empty() {
                self.radio_formed(t, task, one)?;
                continue;
            }
            let from = self.radio_index(leader);
            for &m in &asked {
                let to = self.radio_index(m);
                self.radio.as_mut().expect("the radio").send(t, MessageKind::Request, task, from, Some(to), 0);
            }
            self.radio.as_mut().expect("the radio").rounds.insert(
                task,
                Stage::Asking {
                    agreed: one,
                    members: asked.clone(),
                    waiting: asked.into_iter().collect(),
                    deadline_s: t + window,
                },
            );
        }
        Ok(())
    }

    /// Advances the asking and committing stages that completed by `t`.
    pub(super) fn radio_progress(&mut self, t: f64) -> Result<(), MissionError> {
        let radio = self.radio.as_mut().expect("the radio");
        let answered: Vec<TaskId> = radio
            .rounds
            .iter()
            .filter(|(_, s)| matches!(s, Stage::Asking { waiting, .. } if waiting.is_empty()))
            .map(|(&k, _)| k)
            .collect();
        for task in answered {
            let radio = self.radio.as_mut().expect("the radio");
            let Some(Stage::Asking { agreed, members, .. }) = radio.rounds.remove(&task) else { continue };
            let Some(leader) = self.active.get(&task).map(|a| a.leader) else { continue };
            let from = self.radio_index(leader);
            let n = members.len() + 1;
            for &m in &members {
                let to = self.radio_index(m);
                self.radio.as_mut().expect("the radio").send(t, MessageKind::Commit, task, from, Some(to), n);
            }
            self.radio.as_mut().expect("the radio").rounds.insert(
                task,
                Stage::Committing {
                    agreed,
                    waiting: members.iter().copied().collect(),
                    members,
                },
            );
        }
        let radio = self.radio.as_mut().expect("the radio");
        let committed: Vec<TaskId> = radio
            .rounds
            .iter()
            .filter(|(_, s)| matches!(s, Stage::Committing { waiting, .. } if waiting.is_empty()))
            .map(|(&k, _)| k)
            .collect();
        for task in committed {
            let radio = self.radio.as_mut().expect("the radio");
            let Some(Stage::Committing { agreed, members, .. }) = radio.rounds.remove(&task) else { continue };
            radio.held.retain(|_, h| h.0 != task);
            // The mission's truth: a member that is no longer free cannot join.
            let gone = members
                .iter()
                .find(|&&m| self.uavs[self.uav_index[&m]].activity != UavActivity::Searching);
            if let Some(&gone) = gone {
                self.radio_failed_now(t, task, gone);
                continue;
            }
            self.radio_formed(t, task, agreed)?;
        }
        Ok(())
    }

    fn radio_failed_now(&mut self, t: f64, task: TaskId, uav: UavId) {
        let radio = self.radio.as_mut().expect("the radio");
        radio.excluded.entry(task).or_default().insert(uav);
        radio.lost_steps += 1;
        self.out.log.push(
            t,
            MissionEvent::NegotiationLost {
                task,
                uav,
                step: MessageKind::Commit.name().to_string(),
                why: "committed elsewhere".to_string(),
            },
        );
        self.queue.to_negotiate.insert(task);
        self.queue.negotiation_close_s.get_or_insert(t);
    }

    fn radio_formed(&mut self, t: f64, task: TaskId, agreed: Negotiated) -> Result<(), MissionError> {
        let radio = self.radio.as_mut().expect("the radio");
        if let Some(p) = radio.proposed.remove(&task) {
            radio.latencies_s.push(t - p);
        }
        self.apply_negotiation(t, agreed)
    }

    /// After an execution the leader broadcasts the standings of its `members`.
    pub(super) fn radio_standings(&mut self, t: f64, task: TaskId, leader: UavId, members: usize) {
        if self.radio.is_none() {
            return;
        }
        let from = self.radio_index(leader);
        self.radio.as_mut().expect("the radio").send(t, MessageKind::Standings, task, from, None, members);
    }
}
