//! What the radio negotiation says about itself (MODEL.md §8c): the protocol's message kinds and
//! their sizes, `messages.csv`'s rows and the summary's network block.

use serde::Serialize;

use crate::model::{TaskId, UavId};
use crate::network::{Done, Fate, FrameId};
use std::collections::BTreeMap;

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
    /// A broadcast: the UAVs it reached at −82 dBm or more (that could have received it alone;
    /// `received_by` of them did); a unicast frame: 1.
    pub in_range: u32,
    /// From queueing to its (first) delivery, s; empty when nobody received it.
    pub delay_s: Option<f64>,
    /// How it ended at the sender (`sent`, `acked`, `retry_limit`, `expired`, `queue_full`)
    /// and, where receivers that could have heard it did not, why (`collided`: their preamble
    /// was buried; `busy`: already receiving or transmitting; `corrupted`).
    pub outcome: String,
}

/// The summary's network block (MODEL.md §8c): what the negotiation cost on the channel.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct NetworkSummary {
    /// Frames of the protocol, those still queued or on the air at the end included.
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
    /// Unicast: the share delivered; broadcast: the share of the UAVs in range (−82 dBm) that
    /// received it, over all its frames (`null`: none sent, or nobody in range).
    pub delivery_ratio: Option<f64>,
}

impl NetworkSummary {
    /// The printed summary's line: frames, delivery by kind, the channel's share, latency.
    pub fn line(&self) -> String {
        let per = self
            .frames_per_task
            .map_or(String::new(), |f| format!(" ({f:.0} per executed task)"));
        let delivery: Vec<String> = self
            .by_kind
            .iter()
            .filter_map(|k| {
                k.delivery_ratio
                    .map(|r| format!("{} {:.2}", k.kind.name(), r))
            })
            .collect();
        let latency = match (
            self.negotiation_latency_mean_s,
            self.negotiation_latency_max_s,
        ) {
            (Some(m), Some(x)) => format!("; detection to formation {m:.2} s mean, {x:.2} s max"),
            _ => String::new(),
        };
        format!(
            "radio: {} frames{per}, delivery {}; channel busy {:.2} %{latency}; failed steps {}",
            self.frames,
            delivery.join(", "),
            100.0 * self.channel_busy_share,
            self.lost_steps
        )
    }
}

/// A frame of the protocol until its sender is done with it.
#[derive(Clone, Debug)]
pub(super) struct InFlight {
    pub(super) kind: MessageKind,
    /// An answer's Yes (every other kind: true).
    pub(super) yes: bool,
    pub(super) task: TaskId,
    pub(super) sender: UavId,
    pub(super) receiver: Option<UavId>,
    pub(super) received_by: u32,
    pub(super) first_delivery_s: Option<f64>,
    /// When it was handed to the channel, s, and its frame bytes.
    pub(super) queued_s: f64,
    pub(super) bytes: u32,
}

/// The radio's record: every frame done (`messages.csv`'s rows) or still in flight, the
/// latencies of the coalitions formed and the failed steps.
#[derive(Debug, Default)]
pub(super) struct Log {
    pub(super) frames: BTreeMap<FrameId, InFlight>,
    pub(super) rows: Vec<MessageRow>,
    /// Detection → formation latencies of the formed coalitions, s.
    pub(super) latencies_s: Vec<f64>,
    /// Failed negotiation steps.
    pub(super) lost_steps: usize,
}

impl Log {
    /// `messages.csv`'s rows, with the frames still queued or on the air when the run ended
    /// (outcome `in_flight`; their airtime and attempts so far are not known here).
    pub(super) fn take_rows(&mut self) -> Vec<MessageRow> {
        let mut rows = std::mem::take(&mut self.rows);
        rows.extend(self.in_flight_rows());
        self.frames.clear();
        rows
    }

    /// The rows of the frames not done yet.
    pub(super) fn in_flight_rows(&self) -> Vec<MessageRow> {
        let mut rows = Vec::new();
        for f in self.frames.values() {
            rows.push(MessageRow {
                t_s: f.queued_s,
                kind: f.kind,
                task: f.task,
                sender: f.sender,
                receiver: f.receiver.map_or("broadcast".into(), |r| r.0.to_string()),
                bytes: f.bytes,
                airtime_s: 0.0,
                attempts: 0,
                received_by: f.received_by,
                in_range: if f.receiver.is_none() {
                    f.received_by
                } else {
                    1
                },
                delay_s: f.first_delivery_s.map(|s| s - f.queued_s),
                outcome: IN_FLIGHT.to_string(),
            });
        }
        rows
    }

    pub(super) fn row(&mut self, d: &Done) -> Option<(InFlight, Fate)> {
        let f = self.frames.remove(&d.frame)?;
        let mut outcome = d.fate.name().to_string();
        let m = d.misses;
        let missed = m.total();
        if f.receiver.is_none() {
            for (n, why) in [
                (m.undetected, "collided"),
                (m.receiving + m.transmitting, "busy"),
                (m.corrupted, "corrupted"),
            ] {
                if n > 0 {
                    outcome.push_str(&format!(" {why}:{n}"));
                }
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
            in_range: if f.receiver.is_none() {
                f.received_by + missed
            } else {
                1
            },
            delay_s: f.first_delivery_s.map(|s| s - d.queued_s),
            outcome,
        });
        Some((f, d.fate))
    }

    /// The network block of the summary at `t_s`, with `executed` tasks.
    pub(super) fn summary(&self, t_s: f64, executed: usize, busy_s: f64) -> NetworkSummary {
        let in_flight = self.in_flight_rows();
        let all: Vec<&MessageRow> = self.rows.iter().chain(&in_flight).collect();
        let by_kind = MessageKind::ALL
            .iter()
            .map(|&kind| {
                let rows: Vec<&&MessageRow> = all.iter().filter(|r| r.kind == kind).collect();
                let got: u64 = rows
                    .iter()
                    .map(|r| u64::from(r.received_by.min(r.in_range)))
                    .sum();
                let could: u64 = rows.iter().map(|r| u64::from(r.in_range)).sum();
                KindSummary {
                    kind,
                    frames: rows.len(),
                    bytes: rows.iter().map(|r| u64::from(r.bytes)).sum(),
                    delivery_ratio: (could > 0).then(|| got as f64 / could as f64),
                }
            })
            .collect();
        let bytes: u64 = all.iter().map(|r| u64::from(r.bytes)).sum();
        let per = |x: f64| (executed > 0).then(|| x / executed as f64);
        let n = self.latencies_s.len();
        NetworkSummary {
            frames: all.len(),
            bytes,
            frames_per_task: per(all.len() as f64),
            bytes_per_task: per(bytes as f64),
            channel_busy_share: if t_s > 0.0 { busy_s / t_s } else { 0.0 },
            negotiation_latency_mean_s: (n > 0)
                .then(|| self.latencies_s.iter().sum::<f64>() / n as f64),
            negotiation_latency_max_s: self.latencies_s.iter().copied().reduce(f64::max),
            lost_steps: self.lost_steps,
            by_kind,
        }
    }
}

/// `messages.csv`'s outcome of a frame still queued or on the air when the run ended (beside
/// the [`Fate`] names of the frames done).
pub const IN_FLIGHT: &str = "in_flight";
