//! The discrete-event channel of MODEL.md §8c: frames on one shared 802.11a channel between
//! nodes at fixed positions (the mission moves them between physics steps). Each transmission
//! reaches every node whose received power is at least the sensitivity (−101 dBm) after its
//! propagation delay; a node locks onto the strongest frame whose preamble it detects 4 µs after
//! it starts (≥ −82 dBm, SINR ≥ 4 dB) unless it is transmitting or already receiving (no
//! capture); the locked frame's SIGNAL field and payload succeed with the packet-error curve
//! ([`super::per`]) applied per chunk of constant SINR. The DCF MAC ([`super::mac`]) decides when
//! each node transmits.
//!
//! Time is kept in integer picoseconds so that nodes that see the same medium event at the same
//! instant (the same slot) transmit at exactly the same time, as ns-3 has them do.

use std::collections::BinaryHeap;

use glam::DVec3;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

use super::mac::{Frame, Mac, CW_MIN};
pub(super) use super::queue::{Entry, Ev};
use super::{
    noise_floor_dbm, PathLoss, Rate, ACK_BYTES, CCA_THRESHOLD_DBM, DETECTION_THRESHOLD_DBM,
    RX_SENSITIVITY_DBM, SPEED_OF_LIGHT_MPS,
};

/// Simulated time, picoseconds.
pub type Ps = i64;

/// Seconds as picoseconds (rounded).
pub fn ps(seconds: f64) -> Ps {
    (seconds * 1e12).round() as Ps
}

/// Picoseconds as seconds.
pub fn seconds(t: Ps) -> f64 {
    t as f64 * 1e-12
}

pub(super) const SLOT: Ps = 9_000_000;
pub(super) const SIFS: Ps = 16_000_000;
pub(super) const DIFS: Ps = SIFS + 2 * SLOT;
/// EIFS after an errored reception: SIFS + an ACK at 6 Mb/s (44 µs) + DIFS.
pub(super) const EIFS: Ps = SIFS + 44_000_000 + DIFS;
/// A preamble is detected (or not) this long after it starts.
pub(super) const DETECTION: Ps = 4_000_000;
/// The SIGNAL field spans [16 µs, 20 µs) of a frame; the payload starts at 20 µs.
pub(super) const SIGNAL_START: Ps = 16_000_000;
pub(super) const PAYLOAD_START: Ps = 20_000_000;
/// A sender waiting for an ACK gives up this long after its frame ended (ns-3: SIFS + slot +
/// the ACK's preamble and SIGNAL).
pub(super) const ACK_TIMEOUT: Ps = SIFS + SLOT + PAYLOAD_START;

/// Where a frame goes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Dest {
    /// Every node that receives it; sent once, without ACK.
    Broadcast,
    /// One node; acknowledged and retried.
    Unicast(usize),
}

/// A frame handed to the channel ([`Channel::send`]), numbered in the order they were sent.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct FrameId(pub u64);

/// The radio every node has (MODEL.md §8c's `[network]` settings).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Radio {
    /// Transmit power and log-distance loss.
    pub path: PathLoss,
    /// The rate of every data frame.
    pub rate: Rate,
    /// Extra loss of a link without line of sight, dB.
    pub nlos_loss_db: f64,
}

crate::names::closed_set! {
    /// How a frame left its sender's MAC, named as `messages.csv` writes it.
    #[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
    pub enum Fate {
        /// A broadcast, sent once.
        Sent = "sent",
        /// A unicast frame its receiver acknowledged.
        Acked = "acked",
        /// A unicast frame not acknowledged after 7 transmissions.
        RetryLimit = "retry_limit",
        /// Dropped after waiting 500 ms in its sender's queue.
        Expired = "expired",
        /// Dropped because its sender's queue held 500 frames.
        QueueFull = "queue_full",
    }
}

/// Why receivers that could have heard a frame (power ≥ −82 dBm) did not, counted over them.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Misses {
    /// Transmitting themselves when it arrived.
    pub transmitting: u32,
    /// Already receiving another frame (no capture), or a stronger preamble won.
    pub receiving: u32,
    /// Its preamble's SINR under 4 dB.
    pub undetected: u32,
    /// Locked on, but its SIGNAL field or payload was corrupted.
    pub corrupted: u32,
}

impl Misses {
    /// Adds `other`'s counts.
    pub fn add(&mut self, other: Misses) {
        self.transmitting += other.transmitting;
        self.receiving += other.receiving;
        self.undetected += other.undetected;
        self.corrupted += other.corrupted;
    }

    /// Every receiver in range that missed it.
    pub fn total(&self) -> u32 {
        self.transmitting + self.receiving + self.undetected + self.corrupted
    }
}

/// A frame done at its sender: broadcast once, acknowledged, or dropped.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Done {
    /// The frame.
    pub frame: FrameId,
    /// Its sender.
    pub src: usize,
    /// Its destination.
    pub dest: Dest,
    /// Frame bytes (payload and the 64 bytes of headers).
    pub bytes: u32,
    /// How it ended.
    pub fate: Fate,
    /// When it was handed to the channel, s.
    pub queued_s: f64,
    /// When it was done, s.
    pub done_s: f64,
    /// Transmissions of it (0 when dropped from the queue).
    pub transmissions: u32,
    /// Its airtime, all transmissions together, s.
    pub airtime_s: f64,
    /// Why nodes that could have heard it did not (every transmission).
    pub misses: Misses,
}

/// A frame received by a node (the first copy of a unicast frame only).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Delivery {
    /// The frame.
    pub frame: FrameId,
    /// Its sender.
    pub src: usize,
    /// The node that received it.
    pub to: usize,
    /// When its last bit arrived, s.
    pub at_s: f64,
}

/// What the channel did since it was last asked ([`Channel::drain`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Reports {
    /// Frames received, in time order.
    pub delivered: Vec<Delivery>,
    /// Frames done at their senders, in time order.
    pub done: Vec<Done>,
}

#[derive(Clone, Copy, Debug)]
pub(super) enum TxKind {
    Data { frame: FrameId, dest: Dest },
    Ack { to: usize, frame: FrameId },
}

/// One transmission on the air.
#[derive(Clone, Debug)]
pub(super) struct Tx {
    pub(super) src: usize,
    pub(super) kind: TxKind,
    pub(super) rate: Rate,
    pub(super) duration: Ps,
    /// Receivers whose signal has not ended yet, and whether the sender is still on the air.
    pub(super) pending: u32,
    pub(super) misses: Misses,
    /// A broadcast's report, sent once its last receiver is done with it.
    pub(super) finished: Option<Done>,
}

/// A signal on the air at a node.
#[derive(Clone, Copy, Debug)]
pub(super) struct Sig {
    pub(super) tx: u32,
    pub(super) mw: f64,
    pub(super) start: Ps,
    pub(super) mature: bool,
    /// Whether its maturity (4 µs on) is an event: always for an audible signal; for a weak one
    /// only once the energy present could reach the carrier-sense threshold (before that its
    /// maturity cannot change anything, and most arrivals in a large field are weak).
    pub(super) timed: bool,
    /// Could it have been received alone (≥ −82 dBm)?
    pub(super) audible: bool,
}

/// The frame a node is receiving.
#[derive(Clone, Copy, Debug)]
pub(super) struct Lock {
    pub(super) tx: u32,
    pub(super) mw: f64,
    pub(super) start: Ps,
    pub(super) end: Ps,
    /// Time up to which its chunks are accounted for.
    pub(super) last: Ps,
    pub(super) header_log: f64,
    pub(super) payload_log: f64,
    pub(super) header_done: bool,
}

#[derive(Clone, Debug, Default)]
pub(super) struct Phy {
    pub(super) present: Vec<Sig>,
    /// Energy of the signals older than 4 µs, mW.
    pub(super) mature_mw: f64,
    /// Energy of every signal present, mW.
    pub(super) total_mw: f64,
    /// Frames in their preamble-detection window, with their power.
    pub(super) pending: Vec<(u32, f64)>,
    pub(super) lock: Option<Lock>,
    pub(super) transmitting: Option<u32>,
}

/// The channel and every node's PHY and MAC.
pub struct Channel {
    pub(super) radio: Radio,
    pub(super) noise_mw: f64,
    pub(super) detect_mw: f64,
    pub(super) cca_mw: f64,
    pub(super) sensitivity_m: f64,
    pub(super) positions: Vec<DVec3>,
    pub(super) phy: Vec<Phy>,
    pub(super) mac: Vec<Mac>,
    /// A reused buffer of the arrivals' maturities to schedule.
    pub(super) scratch: Vec<(Ps, u32)>,
    /// Frames handed over for a later time, until then.
    pub(super) later: std::collections::BTreeMap<FrameId, (usize, Frame)>,
    /// Why receivers missed each data frame, until its sender is done with it.
    pub(super) frame_misses: std::collections::HashMap<FrameId, Misses>,
    pub(super) txs: Vec<Option<Tx>>,
    pub(super) free_txs: Vec<u32>,
    pub(super) events: BinaryHeap<Entry>,
    pub(super) seq: u64,
    pub(super) now: Ps,
    pub(super) next_frame: u64,
    pub(super) rng: ChaCha8Rng,
    pub(super) reports: Reports,
    pub(super) busy_ps: Ps,
    pub(super) on_air: u32,
    pub(super) busy_since: Ps,
}

pub(super) fn dbm_to_mw(dbm: f64) -> f64 {
    10f64.powf(dbm / 10.0)
}

impl Channel {
    /// A channel of `positions.len()` nodes with `radio`, its draws (backoff, packet errors)
    /// from `rng`.
    pub fn new(radio: Radio, positions: Vec<DVec3>, rng: ChaCha8Rng) -> Channel {
        let n = positions.len();
        let mut mac: Vec<Mac> = (0..n).map(|_| Mac::default()).collect();
        let mut rng = rng;
        // ns-3 draws each node's first backoff when it starts.
        for m in &mut mac {
            m.slots = rng.random_range(0..=CW_MIN);
        }
        Channel {
            radio,
            noise_mw: dbm_to_mw(noise_floor_dbm()),
            detect_mw: dbm_to_mw(DETECTION_THRESHOLD_DBM),
            cca_mw: dbm_to_mw(CCA_THRESHOLD_DBM),
            sensitivity_m: radio.path.range_m(RX_SENSITIVITY_DBM),
            positions,
            phy: vec![Phy::default(); n],
            mac,
            frame_misses: std::collections::HashMap::new(),
            later: std::collections::BTreeMap::new(),
            scratch: Vec::new(),
            txs: Vec::new(),
            free_txs: Vec::new(),
            events: BinaryHeap::new(),
            seq: 0,
            now: 0,
            next_frame: 0,
            rng,
            reports: Reports::default(),
            busy_ps: 0,
            on_air: 0,
            busy_since: 0,
        }
    }

    /// The radio.
    pub fn radio(&self) -> Radio {
        self.radio
    }

    /// The number of nodes.
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// Whether the channel has no nodes.
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// The current time, s.
    pub fn now_s(&self) -> f64 {
        seconds(self.now)
    }

    /// Moves node `i` (frames already on the air keep the powers they started with).
    pub fn set_position(&mut self, i: usize, p: DVec3) {
        self.positions[i] = p;
    }

    /// How long some frame was on the air, s, since the start.
    pub fn busy_s(&self) -> f64 {
        let open = if self.on_air > 0 {
            self.now - self.busy_since
        } else {
            0
        };
        seconds(self.busy_ps + open)
    }

    /// Hands a frame of `payload_bytes` (the 64 bytes of headers are added) from `src` to
    /// `dest` to `src`'s MAC at `at_s` (now, if that is earlier; a later time is an event of
    /// the channel's).
    pub fn send(&mut self, at_s: f64, src: usize, dest: Dest, payload_bytes: u32) -> FrameId {
        let at = ps(at_s).max(self.now);
        let frame = FrameId(self.next_frame);
        self.next_frame += 1;
        let f = Frame {
            id: frame,
            dest,
            bytes: payload_bytes + super::FRAME_OVERHEAD_BYTES,
            queued: at,
            transmissions: 0,
            airtime: 0,
        };
        if at > self.now {
            self.later.insert(frame, (src, f));
            self.schedule(at, Ev::Enqueue { frame: frame.0 });
        } else {
            self.enqueue(src, f);
        }
        frame
    }

    /// Runs every event up to and including `t_s`; `los(a, b)` says whether nodes `a` and `b`
    /// see each other (for transmissions that start before `t_s`).
    pub fn run_until(&mut self, t_s: f64, los: &dyn Fn(usize, usize) -> bool) {
        self.run_until_ps(ps(t_s), los);
    }

    /// Runs events up to `t_s` but stops right after the first that reported something (a frame
    /// received or done): returns its time, s, so that the caller can answer at that instant;
    /// `None` once `t_s` is reached.
    pub fn step_until(&mut self, t_s: f64, los: &dyn Fn(usize, usize) -> bool) -> Option<f64> {
        let t = ps(t_s);
        while let Some(e) = self.events.peek() {
            if e.at() > t {
                break;
            }
            let Some(e) = self.events.pop() else {
                break;
            };
            let (at, ev) = (e.at(), e.ev);
            self.now = at;
            self.handle(ev, los);
            if !self.reports.delivered.is_empty() || !self.reports.done.is_empty() {
                return Some(seconds(at));
            }
        }
        self.now = self.now.max(t);
        None
    }

    /// Takes what happened since the last call.
    pub fn drain(&mut self) -> Reports {
        std::mem::take(&mut self.reports)
    }

    /// Whether nothing is on the air, queued or pending.
    pub fn idle(&self) -> bool {
        self.on_air == 0 && self.later.is_empty() && self.mac.iter().all(|m| m.queue.is_empty())
    }

    fn run_until_ps(&mut self, t: Ps, los: &dyn Fn(usize, usize) -> bool) {
        while let Some(e) = self.events.peek() {
            if e.at() > t {
                break;
            }
            let Some(e) = self.events.pop() else {
                break;
            };
            let (at, ev) = (e.at(), e.ev);
            self.now = at;
            self.handle(ev, los);
        }
        self.now = self.now.max(t);
    }

    pub(super) fn schedule(&mut self, at: Ps, ev: Ev) {
        self.seq += 1;
        self.events.push(Entry {
            key: (u128::from(at.max(0) as u64) << 64) | u128::from(self.seq),
            ev,
        });
    }

    fn handle(&mut self, ev: Ev, los: &dyn Fn(usize, usize) -> bool) {
        match ev {
            Ev::Arrive { node, tx, mw_bits } => {
                self.arrive(node as usize, tx, f64::from_bits(mw_bits))
            }
            Ev::Mature { node, tx } => self.mature(node as usize, tx),
            Ev::HeaderEnd { node, tx } => self.header_end(node as usize, tx),
            Ev::SigEnd { node, tx } => self.signal_end(node as usize, tx),
            Ev::TxEnd { node, tx } => self.tx_end(node as usize, tx),
            Ev::Grant { node, gen } => {
                if self.mac[node as usize].grant_gen == gen {
                    self.grant(node as usize, los);
                }
            }
            Ev::AckTimeout { node, gen } => self.ack_timeout(node as usize, gen),
            Ev::SendAck { node, to, frame } => {
                self.send_ack(node as usize, to as usize, FrameId(frame), los)
            }
            Ev::NavEnd { node } => self.settle(node as usize),
            Ev::Enqueue { frame } => {
                if let Some((src, f)) = self.later.remove(&FrameId(frame)) {
                    self.enqueue(src, f);
                }
            }
        }
    }

    /// Puts a transmission of `kind` from `src` on the air now and schedules its arrivals.
    fn transmit(
        &mut self,
        src: usize,
        kind: TxKind,
        bytes: u32,
        rate: Rate,
        los: &dyn Fn(usize, usize) -> bool,
    ) -> Ps {
        let duration = ps(rate.airtime_s(bytes));
        let id = match self.free_txs.pop() {
            Some(id) => id,
            None => {
                self.txs.push(None);
                (self.txs.len() - 1) as u32
            }
        };
        // Transmitting aborts whatever this node was receiving.
        let phy = &mut self.phy[src];
        phy.lock = None;
        phy.pending.clear();
        phy.transmitting = Some(id);
        let from = self.positions[src];
        let mut pending = 1;
        let reach2 = self.sensitivity_m * self.sensitivity_m;
        for j in 0..self.positions.len() {
            if j == src {
                continue;
            }
            let d2 = from.distance_squared(self.positions[j]);
            if d2 > reach2 {
                continue;
            }
            let d = d2.sqrt();
            let mut dbm = self.radio.path.rx_power_dbm(d);
            if !los(src, j) {
                dbm -= self.radio.nlos_loss_db;
            }
            if dbm < RX_SENSITIVITY_DBM {
                continue;
            }
            let delay = ps(d / SPEED_OF_LIGHT_MPS);
            let mw_bits = dbm_to_mw(dbm).to_bits();
            self.schedule(
                self.now + delay,
                Ev::Arrive {
                    node: j as u32,
                    tx: id,
                    mw_bits,
                },
            );
            pending += 1;
        }
        self.txs[id as usize] = Some(Tx {
            src,
            kind,
            rate,
            duration,
            pending,
            misses: Misses::default(),
            finished: None,
        });
        if self.on_air == 0 {
            self.busy_since = self.now;
        }
        self.on_air += 1;
        self.schedule(
            self.now + duration,
            Ev::TxEnd {
                node: src as u32,
                tx: id,
            },
        );
        self.settle(src);
        duration
    }

    pub(super) fn tx(&self, id: u32) -> &Tx {
        self.txs[id as usize]
            .as_ref()
            .expect("a transmission on the air")
    }

    pub(super) fn release_tx(&mut self, id: u32) {
        let tx = self.txs[id as usize]
            .as_mut()
            .expect("a transmission on the air");
        tx.pending -= 1;
        if tx.pending > 0 {
            return;
        }
        let tx = self.txs[id as usize]
            .take()
            .expect("a transmission on the air");
        self.free_txs.push(id);
        if let TxKind::Data { frame, .. } = tx.kind {
            self.frame_misses.entry(frame).or_default().add(tx.misses);
            if let Some(mut done) = tx.finished {
                done.misses = self.frame_misses.remove(&frame).unwrap_or_default();
                self.reports.done.push(done);
            }
        }
    }

    /// Why receivers missed `frame`, all its transmissions so far.
    pub(super) fn take_misses(&mut self, frame: FrameId) -> Misses {
        self.frame_misses.remove(&frame).unwrap_or_default()
    }

    /// Holds `done` until transmission `tx`'s last receiver is done with it.
    pub(super) fn finish_with(&mut self, tx: u32, done: Done) {
        if let Some(t) = self.txs[tx as usize].as_mut() {
            t.finished = Some(done);
        }
    }

    pub(super) fn miss(&mut self, tx: u32, why: fn(&mut Misses) -> &mut u32) {
        if let Some(t) = self.txs[tx as usize].as_mut() {
            *why(&mut t.misses) += 1;
        }
    }

    fn send_ack(
        &mut self,
        j: usize,
        to: usize,
        frame: FrameId,
        los: &dyn Fn(usize, usize) -> bool,
    ) {
        if self.phy[j].transmitting.is_some() {
            return;
        }
        let rate = self.radio.rate.ack_rate();
        self.transmit(j, TxKind::Ack { to, frame }, ACK_BYTES, rate, los);
    }

    /// The ACK `j` was locked on is lost: if `j` waited for it past its timeout, the frame
    /// failed.
    pub(super) fn lost_ack(&mut self, j: usize, tx: u32) {
        if let TxKind::Ack { to, .. } = self.tx(tx).kind {
            if to == j && self.mac[j].ack_overdue() {
                self.ack_failed(j);
            }
        }
    }

    fn ack_timeout(&mut self, j: usize, gen: u32) {
        if !self.mac[j].waiting(gen) {
            return;
        }
        // An ACK being received from the destination is waited for.
        let receiving_ack = self.phy[j]
            .lock
            .is_some_and(|l| matches!(self.tx(l.tx).kind, TxKind::Ack { to, .. } if to == j));
        if receiving_ack {
            self.mac[j].set_ack_overdue();
        } else {
            self.ack_failed(j);
        }
    }

    /// Whether node `j` senses the medium busy now.
    fn sensed_busy(&self, j: usize) -> bool {
        let phy = &self.phy[j];
        phy.transmitting.is_some()
            || phy.lock.is_some()
            || phy.mature_mw >= self.cca_mw * (1.0 - 1e-9)
            || self.now < self.mac[j].nav_end
            || self.mac[j].waiting_ack()
    }

    /// Re-reads node `j`'s medium and lets its MAC react to a change.
    pub(super) fn settle(&mut self, j: usize) {
        let busy = self.sensed_busy(j);
        let now = self.now;
        let mac = &mut self.mac[j];
        if busy != mac.busy {
            if busy {
                mac.update_backoff(now);
                mac.busy = true;
                mac.cancel_grant();
            } else {
                mac.busy = false;
                mac.access_start = mac.access_start.max(now + DIFS);
            }
        }
        if !busy {
            self.request_access(j);
        }
    }

    pub(super) fn now(&self) -> Ps {
        self.now
    }

    pub(super) fn new_backoff(&mut self, j: usize) {
        let cw = self.mac[j].cw;
        let slots = self.rng.random_range(0..=cw);
        let now = self.now;
        self.mac[j].start_backoff(slots, now);
    }

    pub(super) fn start_transmission(&mut self, j: usize, los: &dyn Fn(usize, usize) -> bool) {
        let Some(f) = self.mac[j].queue.front().copied() else {
            return;
        };
        let duration = self.transmit(
            j,
            TxKind::Data {
                frame: f.id,
                dest: f.dest,
            },
            f.bytes,
            self.radio.rate,
            los,
        );
        let head = self.mac[j].queue.front_mut().expect("the frame being sent");
        head.transmissions += 1;
        head.airtime += duration;
    }
}

impl Rate {
    /// 6 Mb/s, the rate of every SIGNAL field.
    pub const BASIC: Rate = Rate { mbps: 6 };
}
