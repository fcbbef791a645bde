//! The 802.11 DCF of MODEL.md §8c (no RTS/CTS), as ns-3 3.37's `ChannelAccessManager` and
//! `Txop` run it for a non-QoS station: a frame queued on a medium that is idle goes a DIFS
//! later (or an EIFS after an errored reception); otherwise, and after every transmission, a
//! backoff of U{0..CW} slots counts down while the medium stays idle past DIFS; CW starts at 15
//! and doubles (to 1023) after each missing ACK; a unicast frame is sent up to 7 times; the
//! queue holds 500 frames and drops one that waited 500 ms.

use std::collections::{HashMap, VecDeque};

use super::channel::{
    seconds, Channel, Dest, Done, Ev, Fate, FrameId, Ps, ACK_TIMEOUT, DIFS, SLOT,
};

pub(super) const CW_MIN: u32 = 15;
const CW_MAX: u32 = 1023;
/// Transmissions of a unicast frame before it is dropped.
pub const MAX_TRANSMISSIONS: u32 = 7;
/// Frames a node's queue holds.
pub const QUEUE_FRAMES: usize = 500;
/// A frame that waited this long in its queue is dropped, ps (500 ms).
const QUEUE_DELAY: Ps = 500_000_000_000;

/// A frame in its sender's queue.
#[derive(Clone, Copy, Debug)]
pub(super) struct Frame {
    pub(super) id: FrameId,
    pub(super) dest: Dest,
    pub(super) bytes: u32,
    pub(super) queued: Ps,
    pub(super) transmissions: u32,
    pub(super) airtime: Ps,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Wait {
    None,
    /// Waiting for the ACK of the head frame; overdue once its timeout passed while an ACK
    /// was being received.
    Ack {
        gen: u32,
        overdue: bool,
    },
}

/// One node's DCF state.
#[derive(Clone, Debug)]
pub(super) struct Mac {
    pub(super) queue: VecDeque<Frame>,
    pub(super) cw: u32,
    pub(super) slots: u32,
    backoff_start: Ps,
    /// The earliest time the medium counts as idle long enough (last busy end + DIFS or EIFS).
    pub(super) access_start: Ps,
    pub(super) busy: bool,
    pub(super) grant_gen: u32,
    grant_pending: bool,
    wait: Wait,
    ack_gen: u32,
    pub(super) nav_end: Ps,
    /// The last unicast frame received from each sender (duplicates of a retry are not
    /// delivered twice).
    last_from: HashMap<usize, FrameId>,
}

impl Default for Mac {
    fn default() -> Self {
        Mac {
            queue: VecDeque::new(),
            cw: CW_MIN,
            slots: 0,
            backoff_start: 0,
            access_start: 0,
            busy: false,
            grant_gen: 0,
            grant_pending: false,
            wait: Wait::None,
            ack_gen: 0,
            nav_end: 0,
            last_from: HashMap::new(),
        }
    }
}

impl Mac {
    /// Counts the idle slots since the backoff (re)started, up to now.
    pub(super) fn update_backoff(&mut self, now: Ps) {
        if self.busy {
            return;
        }
        let start = self.backoff_start.max(self.access_start);
        if now > start {
            let n = (((now - start) / SLOT) as u32).min(self.slots);
            self.slots -= n;
            self.backoff_start = start + Ps::from(n) * SLOT;
        }
    }

    pub(super) fn start_backoff(&mut self, slots: u32, now: Ps) {
        self.slots = slots;
        self.backoff_start = now;
    }

    pub(super) fn cancel_grant(&mut self) {
        self.grant_gen = self.grant_gen.wrapping_add(1);
        self.grant_pending = false;
    }

    pub(super) fn waiting_ack(&self) -> bool {
        self.wait != Wait::None
    }

    pub(super) fn waiting(&self, gen: u32) -> bool {
        matches!(self.wait, Wait::Ack { gen: g, .. } if g == gen)
    }

    pub(super) fn ack_overdue(&self) -> bool {
        matches!(self.wait, Wait::Ack { overdue: true, .. })
    }

    pub(super) fn set_ack_overdue(&mut self) {
        if let Wait::Ack { gen, .. } = self.wait {
            self.wait = Wait::Ack { gen, overdue: true };
        }
    }

    /// Whether `frame` from `src` is the first copy received.
    pub(super) fn first_copy(&mut self, src: usize, frame: FrameId) -> bool {
        self.last_from.insert(src, frame) != Some(frame)
    }
}

impl Channel {
    /// `f` joins `j`'s queue (MODEL.md §8c; ns-3's `NeedBackoffUponAccess`).
    pub(super) fn enqueue(&mut self, j: usize, f: Frame) {
        let now = self.now();
        if self.mac[j].queue.len() >= QUEUE_FRAMES {
            self.report_done(j, f, Fate::QueueFull);
            return;
        }
        let was_empty = self.mac[j].queue.is_empty();
        self.mac[j].queue.push_back(f);
        if !was_empty {
            return;
        }
        self.mac[j].update_backoff(now);
        if self.mac[j].slots == 0 {
            if self.mac[j].busy {
                self.new_backoff(j);
            } else {
                // Immediate access: a DIFS from now if the medium stays idle.
                self.mac[j].backoff_start = now + DIFS;
            }
        }
        self.request_access(j);
    }

    /// Schedules `j`'s access when it has a frame, is idle and has none scheduled.
    pub(super) fn request_access(&mut self, j: usize) {
        let now = self.now();
        let mac = &mut self.mac[j];
        if mac.busy || mac.grant_pending || mac.waiting_ack() || mac.queue.is_empty() {
            return;
        }
        let start = mac.backoff_start.max(mac.access_start);
        let at = (start + Ps::from(mac.slots) * SLOT).max(now);
        mac.grant_pending = true;
        let gen = mac.grant_gen;
        self.schedule(
            at,
            Ev::Grant {
                node: j as u32,
                gen,
            },
        );
    }

    /// `j`'s backoff ran out on an idle medium: it sends its head frame, dropping the ones
    /// that waited too long.
    pub(super) fn grant(&mut self, j: usize, los: &dyn Fn(usize, usize) -> bool) {
        let now = self.now();
        self.mac[j].grant_pending = false;
        self.mac[j].update_backoff(now);
        while let Some(f) = self.mac[j].queue.front().copied() {
            if f.transmissions == 0 && now - f.queued > QUEUE_DELAY {
                self.mac[j].queue.pop_front();
                self.report_done(j, f, Fate::Expired);
            } else {
                break;
            }
        }
        if self.mac[j].queue.is_empty() {
            return;
        }
        self.start_transmission(j, los);
    }

    /// `j`'s data frame left the antenna.
    pub(super) fn data_sent(&mut self, j: usize, dest: Dest, tx: u32) {
        if self.mac[j].queue.is_empty() {
            return;
        }
        match dest {
            Dest::Broadcast => {
                let f = self.mac[j].queue.pop_front().expect("the frame sent");
                let done = self.done(j, f, Fate::Sent);
                self.finish_with(tx, done);
                self.mac[j].cw = CW_MIN;
                self.new_backoff(j);
            }
            Dest::Unicast(_) => {
                let mac = &mut self.mac[j];
                mac.ack_gen = mac.ack_gen.wrapping_add(1);
                let gen = mac.ack_gen;
                mac.wait = Wait::Ack {
                    gen,
                    overdue: false,
                };
                let at = self.now() + ACK_TIMEOUT;
                self.schedule(
                    at,
                    Ev::AckTimeout {
                        node: j as u32,
                        gen,
                    },
                );
            }
        }
    }

    /// `j` received the ACK of `frame`.
    pub(super) fn acked(&mut self, j: usize, frame: FrameId) {
        let matches =
            self.mac[j].waiting_ack() && self.mac[j].queue.front().is_some_and(|f| f.id == frame);
        if !matches {
            return;
        }
        self.end_wait(j);
        let f = self.mac[j]
            .queue
            .pop_front()
            .expect("the frame acknowledged");
        self.report_done(j, f, Fate::Acked);
        self.mac[j].cw = CW_MIN;
        self.new_backoff(j);
        self.settle(j);
    }

    /// `j`'s head frame got no ACK: retried with a doubled window, or dropped.
    pub(super) fn ack_failed(&mut self, j: usize) {
        self.end_wait(j);
        let transmissions = self.mac[j].queue.front().map_or(0, |f| f.transmissions);
        if transmissions >= MAX_TRANSMISSIONS {
            let f = self.mac[j].queue.pop_front().expect("the frame dropped");
            self.report_done(j, f, Fate::RetryLimit);
            self.mac[j].cw = CW_MIN;
        } else {
            let mac = &mut self.mac[j];
            mac.cw = (2 * mac.cw + 1).min(CW_MAX);
        }
        self.new_backoff(j);
        self.settle(j);
    }

    fn end_wait(&mut self, j: usize) {
        let now = self.now();
        let mac = &mut self.mac[j];
        mac.wait = Wait::None;
        mac.access_start = mac.access_start.max(now + DIFS);
    }

    fn report_done(&mut self, j: usize, f: Frame, fate: Fate) {
        let mut done = self.done(j, f, fate);
        done.misses = self.take_misses(f.id);
        self.reports.done.push(done);
    }

    fn done(&self, j: usize, f: Frame, fate: Fate) -> Done {
        let now = self.now();
        Done {
            frame: f.id,
            src: j,
            dest: f.dest,
            bytes: f.bytes,
            fate,
            queued_s: seconds(f.queued),
            done_s: seconds(now),
            transmissions: f.transmissions,
            airtime_s: seconds(f.airtime),
            misses: Default::default(),
        }
    }
}
