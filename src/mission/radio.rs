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

use super::messages::{InFlight, Log, MessageKind, NetworkSummary};
use super::tasks::Negotiated;
use super::{Mission, MissionError, MissionEvent, UavActivity};
use crate::model::{TaskId, UavId};
use crate::network::{Channel, Delivery, Dest, Done, Fate, FrameId, NetworkSettings};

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
    pub(super) channel: Channel,
    /// The jitter of proposals and bids (its own stream: the channel's draws stay as they are).
    jitter: rand_chacha::ChaCha8Rng,
    settings: NetworkSettings,
    resource_types: usize,
    /// Every frame of the run, done or in flight, and the negotiations' latencies.
    pub(super) log: Log,
    rounds: BTreeMap<TaskId, Stage>,
    /// UAVs that said Yes, each held for its leader's task until a commit or its timeout.
    held: BTreeMap<UavId, (TaskId, f64)>,
    /// Members a leader forms without next time (they said No or were lost).
    excluded: BTreeMap<TaskId, BTreeSet<UavId>>,
    /// When each task's first proposal went out (negotiation latency).
    proposed: BTreeMap<TaskId, f64>,
}

impl RadioNet {
    pub(super) fn new(
        settings: NetworkSettings,
        radio: crate::network::Radio,
        positions: Vec<DVec3>,
        resource_types: usize,
        seed: u64,
    ) -> RadioNet {
        RadioNet {
            channel: Channel::new(
                radio,
                positions,
                crate::rng::stream(seed, crate::rng::Purpose::Network, &[]),
            ),
            jitter: crate::rng::stream(seed, crate::rng::Purpose::Network, &[1]),
            settings,
            resource_types,
            log: Log::default(),
            rounds: BTreeMap::new(),
            held: BTreeMap::new(),
            excluded: BTreeMap::new(),
            proposed: BTreeMap::new(),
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

    /// The network block of the summary at `t_s`, with `executed` tasks.
    pub(super) fn summary(&self, t_s: f64, executed: usize) -> NetworkSummary {
        self.log.summary(t_s, executed, self.busy_s())
    }

    /// The channel's busy time so far, s.
    pub(super) fn busy_s(&self) -> f64 {
        self.channel.busy_s()
    }

    fn send(
        &mut self,
        at_s: f64,
        kind: MessageKind,
        task: TaskId,
        from: (UavId, usize),
        to: Option<(UavId, usize)>,
        members: usize,
    ) -> FrameId {
        let dest = to.map_or(Dest::Broadcast, |(_, i)| Dest::Unicast(i));
        let bytes = kind.payload_bytes(self.resource_types, members);
        let id = self.channel.send(at_s, from.1, dest, bytes);
        self.log.frames.insert(
            id,
            InFlight {
                kind,
                yes: true,
                task,
                sender: from.0,
                receiver: to.map(|t| t.0),
                received_by: 0,
                first_delivery_s: None,
                queued_s: at_s.max(self.channel.now_s()),
                bytes: bytes + crate::network::FRAME_OVERHEAD_BYTES,
            },
        );
        id
    }

    /// `at_s` plus U[0, `network.jitter_s`).
    fn jittered(&mut self, at_s: f64) -> f64 {
        at_s + crate::rng::uniform(&mut self.jitter, 0.0, self.settings.jitter_s)
    }
}

/// What the radio needs the mission to do after a delivery or a frame done.
enum Reaction {
    None,
    Bid {
        task: TaskId,
        uav: UavId,
    },
    Answer {
        task: TaskId,
        uav: UavId,
        yes: bool,
    },
    Heard {
        task: TaskId,
        uav: UavId,
    },
    Lost {
        task: TaskId,
        uav: UavId,
        step: MessageKind,
        why: &'static str,
    },
    Committed {
        task: TaskId,
        uav: UavId,
    },
    /// `uav` heard standings: a coalition it can reach just finished, its members are free.
    Freed {
        uav: UavId,
    },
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
        let positions: Vec<DVec3> = (0..self.uavs.len())
            .map(|i| self.world.uav_position(i))
            .collect();
        for (i, &p) in positions.iter().enumerate() {
            radio.channel.set_position(i, p);
        }
        let scenario = std::sync::Arc::clone(&self.scenario);
        let obstacles = scenario.obstacles();
        let los = |a: usize, b: usize| {
            obstacles.is_empty() || obstacles.line_of_sight(positions[a], positions[b])
        };
        loop {
            let radio = self.radio.as_mut().expect("the radio");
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
        let Some(f) = radio.log.frames.get_mut(&d.frame) else {
            return Reaction::None;
        };
        f.received_by += 1;
        f.first_delivery_s.get_or_insert(d.at_s);
        let (kind, task, sender, yes) = (f.kind, f.task, f.sender, f.yes);
        let to = self.uavs[d.to].uav.id;
        match kind {
            MessageKind::Proposal => Reaction::Bid { task, uav: to },
            MessageKind::Bid => Reaction::Heard { task, uav: sender },
            MessageKind::Request => Reaction::Answer {
                task,
                uav: to,
                yes: true,
            },
            MessageKind::Answer if yes => Reaction::Heard { task, uav: sender },
            MessageKind::Answer => Reaction::Lost {
                task,
                uav: sender,
                step: kind,
                why: "declined",
            },
            MessageKind::Commit => Reaction::Committed { task, uav: to },
            MessageKind::Standings => Reaction::Freed { uav: to },
        }
    }

    fn radio_done(&mut self, d: &Done) -> Reaction {
        let radio = self.radio.as_mut().expect("the radio");
        let Some((f, fate)) = radio.log.row(d) else {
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
                let free = self.uavs[i].activity == UavActivity::Searching
                    && !radio.held.contains_key(&uav);
                let bidding = matches!(radio.rounds.get(&task), Some(Stage::Bidding { .. }));
                let Some(a) = self.active.get(&task) else {
                    return;
                };
                let req = self.task_now(a).requirement;
                let holds = req
                    .iter()
                    .zip(&self.uavs[i].uav.resources)
                    .any(|(&need, &has)| need > 0.0 && has > 0.0);
                if free && bidding && holds && uav != a.leader {
                    let (from, to) = (self.radio_index(uav), self.radio_index(a.leader));
                    let radio = self.radio.as_mut().expect("the radio");
                    let at = radio.jittered(at);
                    radio.send(at, MessageKind::Bid, task, from, Some(to), 0);
                }
            }
            Reaction::Heard { task, uav } => {
                let radio = self.radio.as_mut().expect("the radio");
                match radio.rounds.get_mut(&task) {
                    Some(Stage::Bidding { bids, .. }) => {
                        bids.insert(uav);
                    }
                    Some(Stage::Asking {
                        waiting,
                        deadline_s,
                        ..
                    }) => {
                        if at > *deadline_s {
                            self.radio_failed(at, task, uav, MessageKind::Answer, "timeout");
                        } else {
                            waiting.remove(&uav);
                        }
                    }
                    _ => {}
                }
            }
            Reaction::Answer { task, uav, yes } => {
                let i = self.uav_index[&uav];
                let radio = self.radio.as_mut().expect("the radio");
                let free = self.uavs[i].activity == UavActivity::Searching
                    && radio.held.get(&uav).is_none_or(|h| h.0 == task);
                let Some(leader) = self.active.get(&task).map(|a| a.leader) else {
                    return;
                };
                let yes = yes && free;
                if yes {
                    let until = at + radio.settings.commit_timeout_s;
                    radio.held.insert(uav, (task, until));
                }
                let (from, to) = (self.radio_index(uav), self.radio_index(leader));
                let radio = self.radio.as_mut().expect("the radio");
                let id = radio.send(at, MessageKind::Answer, task, from, Some(to), 0);
                if let Some(f) = radio.log.frames.get_mut(&id) {
                    // A No: the leader forms again without it when the answer arrives.
                    f.yes = yes;
                }
            }
            Reaction::Lost {
                task,
                uav,
                step,
                why,
            } => self.radio_failed(at, task, uav, step, why),
            Reaction::Freed { uav } => {
                let i = self.uav_index[&uav];
                if let UavActivity::Waiting(task) = self.uavs[i].activity {
                    self.queue.to_negotiate.insert(task);
                    self.queue.negotiation_close_s.get_or_insert(at);
                }
            }
            Reaction::Committed { task, uav } => {
                let radio = self.radio.as_mut().expect("the radio");
                if let Some(Stage::Committing { waiting, .. }) = radio.rounds.get_mut(&task) {
                    waiting.remove(&uav);
                }
            }
        }
    }

    /// A step of `task`'s negotiation with `uav` failed: the leader negotiates again without it.
    fn radio_failed(
        &mut self,
        at: f64,
        task: TaskId,
        uav: UavId,
        step: MessageKind,
        why: &'static str,
    ) {
        let radio = self.radio.as_mut().expect("the radio");
        if !matches!(
            radio.rounds.get(&task),
            Some(Stage::Asking { .. } | Stage::Committing { .. })
        ) {
            return;
        }
        radio.excluded.entry(task).or_default().insert(uav);
        radio.log.lost_steps += 1;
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
                Stage::Asking {
                    waiting,
                    deadline_s,
                    ..
                } if *deadline_s <= t => waiting.first().map(|&u| (k, u)),
                _ => None,
            })
            .collect();
        for (task, uav) in late {
            self.radio_failed(t, task, uav, MessageKind::Answer, "timeout");
        }
    }

    /// Opens the radio negotiation of `tasks` at `t`: each leader broadcasts its proposal.
    pub(super) fn radio_propose(&mut self, t: f64, tasks: BTreeSet<TaskId>) {
        let positions: Vec<DVec3> = (0..self.uavs.len())
            .map(|i| self.world.uav_position(i))
            .collect();
        let window = self
            .radio
            .as_ref()
            .expect("the radio")
            .settings
            .bid_window_s;
        for task in tasks {
            let Some(leader) = self.active.get(&task).map(|a| a.leader) else {
                continue;
            };
            let from = self.radio_index(leader);
            let radio = self.radio.as_mut().expect("the radio");
            radio.proposed.entry(task).or_insert(t);
            let at = radio.jittered(t);
            radio.send(at, MessageKind::Proposal, task, from, None, 0);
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
    pub(super) fn radio_close(
        &mut self,
        t: f64,
        stop: Option<crate::game::StopCheck<'_>>,
    ) -> Result<(), MissionError> {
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
            if let Some(Stage::Bidding {
                bids,
                proposed_s: p,
                positions,
                ..
            }) = radio.rounds.remove(k)
            {
                let excluded = radio.excluded.remove(k).unwrap_or_default();
                heard.insert(
                    *k,
                    bids.difference(&excluded).copied().collect::<BTreeSet<_>>(),
                );
                proposed_s = proposed_s.min(p);
                snapshot = positions;
            }
        }
        let tasks: BTreeSet<TaskId> = due.iter().copied().collect();
        let attempt = self.begin_attempt_at(&snapshot);
        let agreed = self.negotiation(proposed_s, &tasks, attempt, stop, Some(&heard))?;
        let (now, held) = agreed.split();
        self.apply_negotiation(t, now)?;
        let window = self
            .radio
            .as_ref()
            .expect("the radio")
            .settings
            .answer_timeout_s;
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
                self.radio.as_mut().expect("the radio").send(
                    t,
                    MessageKind::Request,
                    task,
                    from,
                    Some(to),
                    0,
                );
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
            let Some(Stage::Asking {
                agreed, members, ..
            }) = radio.rounds.remove(&task)
            else {
                continue;
            };
            let Some(leader) = self.active.get(&task).map(|a| a.leader) else {
                continue;
            };
            let from = self.radio_index(leader);
            let n = members.len() + 1;
            for &m in &members {
                let to = self.radio_index(m);
                self.radio.as_mut().expect("the radio").send(
                    t,
                    MessageKind::Commit,
                    task,
                    from,
                    Some(to),
                    n,
                );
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
            // The mission's truth: a member that is no longer free cannot join.
            let gone = match self.radio.as_ref().and_then(|r| r.rounds.get(&task)) {
                Some(Stage::Committing { members, .. }) => members
                    .iter()
                    .copied()
                    .find(|m| self.uavs[self.uav_index[m]].activity != UavActivity::Searching),
                _ => continue,
            };
            if let Some(gone) = gone {
                self.radio_failed(t, task, gone, MessageKind::Commit, "committed elsewhere");
                continue;
            }
            let radio = self.radio.as_mut().expect("the radio");
            let Some(Stage::Committing { agreed, .. }) = radio.rounds.remove(&task) else {
                continue;
            };
            radio.held.retain(|_, h| h.0 != task);
            self.radio_formed(t, task, agreed)?;
        }
        Ok(())
    }

    fn radio_formed(
        &mut self,
        t: f64,
        task: TaskId,
        agreed: Negotiated,
    ) -> Result<(), MissionError> {
        let radio = self.radio.as_mut().expect("the radio");
        if let Some(p) = radio.proposed.remove(&task) {
            radio.log.latencies_s.push(t - p);
        }
        self.apply_negotiation(t, agreed)
    }

    /// After an execution the leader broadcasts the standings of its `members`.
    pub(super) fn radio_standings(&mut self, t: f64, task: TaskId, leader: UavId, members: usize) {
        if self.radio.is_none() {
            return;
        }
        let from = self.radio_index(leader);
        self.radio.as_mut().expect("the radio").send(
            t,
            MessageKind::Standings,
            task,
            from,
            None,
            members,
        );
    }
}
