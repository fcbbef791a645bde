//! The PHY side of the channel (MODEL.md §8c): a signal arriving at a node, its preamble
//! detected 4 µs later (the strongest pending one, ≥ −82 dBm and SINR ≥ 4 dB, unless the node is
//! transmitting or already receiving: no capture), the locked frame's chunks of constant SINR
//! accounted as interference starts and ends, its SIGNAL field and payload drawn separately, and
//! what a node does with a frame it received whole.

use rand::Rng;

use super::channel::{
    ps, seconds, Channel, Delivery, Dest, Ev, Lock, Ps, Sig, TxKind, DETECTION, DIFS, EIFS,
    PAYLOAD_START, SIFS, SIGNAL_START,
};
use super::per::chunk_success;
use super::{Rate, ACK_BYTES, DETECTION_SINR_DB};

impl Channel {
    pub(super) fn arrive(&mut self, j: usize, tx: u32, mw: f64) {
        let duration = self.tx(tx).duration;
        self.close_chunk(j);
        let audible = mw >= self.detect_mw;
        let phy = &mut self.phy[j];
        phy.present.push(Sig {
            tx,
            mw,
            start: self.now,
            mature: false,
            timed: false,
            audible,
        });
        phy.total_mw += mw;
        if phy.transmitting.is_some() {
            if audible {
                self.miss(tx, |m| &mut m.transmitting);
            }
        } else if phy.lock.is_some() {
            if audible {
                self.miss(tx, |m| &mut m.receiving);
            }
        } else if audible {
            phy.pending.push((tx, mw));
        }
        // Every signal's maturity counts once the energy here could make carrier sense busy.
        let cca_mw = self.cca_mw;
        let phy = &mut self.phy[j];
        let energetic = phy.total_mw >= cca_mw * (1.0 - 1e-9);
        let mut due = std::mem::take(&mut self.scratch);
        for s in phy
            .present
            .iter_mut()
            .filter(|s| !s.timed && (energetic || s.tx == tx && audible))
        {
            s.timed = true;
            due.push((s.start + DETECTION, s.tx));
        }
        for &(at, t) in &due {
            self.schedule(
                at.max(self.now),
                Ev::Mature {
                    node: j as u32,
                    tx: t,
                },
            );
        }
        due.clear();
        self.scratch = due;
        self.schedule(self.now + duration, Ev::SigEnd { node: j as u32, tx });
    }

    pub(super) fn mature(&mut self, j: usize, tx: u32) {
        let phy = &mut self.phy[j];
        let Some(s) = phy.present.iter_mut().find(|s| s.tx == tx) else {
            return;
        };
        s.mature = true;
        let (mw, start, audible) = (s.mw, s.start, s.audible);
        phy.mature_mw += mw;
        if let Some(k) = phy.pending.iter().position(|p| p.0 == tx) {
            phy.pending.swap_remove(k);
            let strongest = phy.pending.iter().all(|other| other.1 <= mw);
            if !strongest {
                if audible {
                    self.miss(tx, |m| &mut m.receiving);
                }
            } else if phy.lock.is_none() && phy.transmitting.is_none() {
                let others = (phy.total_mw - mw).max(0.0);
                let sinr = mw / (self.noise_mw + others);
                if mw >= self.detect_mw && 10.0 * sinr.log10() >= DETECTION_SINR_DB {
                    let end = start + self.tx(tx).duration;
                    for (p, p_mw) in std::mem::take(&mut self.phy[j].pending) {
                        if p_mw >= self.detect_mw {
                            self.miss(p, |m| &mut m.receiving);
                        }
                    }
                    self.phy[j].lock = Some(Lock {
                        tx,
                        mw,
                        start,
                        end,
                        last: self.now,
                        header_log: 0.0,
                        payload_log: 0.0,
                        header_done: false,
                    });
                    self.schedule(start + PAYLOAD_START, Ev::HeaderEnd { node: j as u32, tx });
                } else if audible {
                    self.miss(tx, |m| &mut m.undetected);
                }
            }
        }
        self.settle(j);
    }

    /// Accounts the locked frame's chunk since its last change of SINR up to now.
    pub(super) fn close_chunk(&mut self, j: usize) {
        let now = self.now;
        let phy = &self.phy[j];
        let Some(lock) = phy.lock else {
            return;
        };
        if now <= lock.last {
            return;
        }
        let others = (phy.total_mw - lock.mw).max(0.0);
        let sinr = lock.mw / (self.noise_mw + others);
        let rate = self.tx(lock.tx).rate;
        let overlap = |a: Ps, b: Ps| (now.min(b) - lock.last.max(a)).max(0);
        let header = overlap(lock.start + SIGNAL_START, lock.start + PAYLOAD_START);
        let payload = overlap(lock.start + PAYLOAD_START, lock.end);
        let mut l = lock;
        if header > 0 {
            let bits = seconds(header) * 6e6;
            l.header_log += chunk_success(Rate::BASIC, sinr, bits).ln();
        }
        if payload > 0 {
            let bits = seconds(payload) * f64::from(rate.mbps()) * 1e6;
            l.payload_log += chunk_success(rate, sinr, bits).ln();
        }
        l.last = now;
        self.phy[j].lock = Some(l);
    }

    pub(super) fn header_end(&mut self, j: usize, tx: u32) {
        if self.phy[j].lock.map(|l| l.tx) != Some(tx) {
            return;
        }
        self.close_chunk(j);
        let Some(mut lock) = self.phy[j].lock else {
            return;
        };
        let ok = self.rng.random::<f64>() < lock.header_log.exp();
        if ok {
            lock.header_done = true;
            self.phy[j].lock = Some(lock);
        } else {
            self.phy[j].lock = None;
            self.miss(tx, |m| &mut m.corrupted);
            self.lost_ack(j, tx);
        }
        self.settle(j);
    }

    pub(super) fn signal_end(&mut self, j: usize, tx: u32) {
        let locked = self.phy[j].lock.filter(|l| l.tx == tx);
        if locked.is_some() {
            self.close_chunk(j);
        }
        let phy = &mut self.phy[j];
        if let Some(k) = phy.present.iter().position(|s| s.tx == tx) {
            let s = phy.present.swap_remove(k);
            if s.mature {
                phy.mature_mw -= s.mw;
            }
            phy.total_mw -= s.mw;
        }
        if phy.present.is_empty() {
            phy.mature_mw = 0.0;
            phy.total_mw = 0.0;
        }
        if let Some(k) = phy.pending.iter().position(|p| p.0 == tx) {
            phy.pending.swap_remove(k);
        }
        if let Some(lock) = locked {
            self.phy[j].lock = None;
            let ok = lock.header_done && self.rng.random::<f64>() < lock.payload_log.exp();
            let mac = &mut self.mac[j];
            mac.access_start = mac
                .access_start
                .max(self.now + if ok { DIFS } else { EIFS });
            if ok {
                self.received(j, tx);
            } else {
                self.miss(tx, |m| &mut m.corrupted);
                self.lost_ack(j, tx);
            }
        }
        self.settle(j);
        self.release_tx(tx);
    }

    pub(super) fn tx_end(&mut self, src: usize, tx: u32) {
        self.phy[src].transmitting = None;
        self.on_air -= 1;
        if self.on_air == 0 {
            self.busy_ps += self.now - self.busy_since;
        }
        let mac = &mut self.mac[src];
        mac.access_start = mac.access_start.max(self.now + DIFS);
        if let TxKind::Data { dest, .. } = self.tx(tx).kind {
            self.data_sent(src, dest, tx);
        }
        self.settle(src);
        self.release_tx(tx);
    }

    /// A frame `j` received whole.
    pub(super) fn received(&mut self, j: usize, tx: u32) {
        let t = self.tx(tx).clone();
        match t.kind {
            TxKind::Data {
                frame,
                dest: Dest::Broadcast,
            } => {
                self.reports.delivered.push(Delivery {
                    frame,
                    src: t.src,
                    to: j,
                    at_s: seconds(self.now),
                });
            }
            TxKind::Data {
                frame,
                dest: Dest::Unicast(to),
            } if to == j => {
                self.schedule(
                    self.now + SIFS,
                    Ev::SendAck {
                        node: j as u32,
                        to: t.src as u32,
                        frame: frame.0,
                    },
                );
                if self.mac[j].first_copy(t.src, frame) {
                    self.reports.delivered.push(Delivery {
                        frame,
                        src: t.src,
                        to: j,
                        at_s: seconds(self.now),
                    });
                }
            }
            TxKind::Data { .. } => {
                // Another node's unicast frame: defer for its ACK (the frame's Duration field).
                let ack = ps(t.rate.ack_rate().airtime_s(ACK_BYTES));
                let end = self.now + SIFS + ack;
                if end > self.mac[j].nav_end {
                    self.mac[j].nav_end = end;
                    self.schedule(end, Ev::NavEnd { node: j as u32 });
                }
            }
            TxKind::Ack { to, frame } if to == j => self.acked(j, frame),
            TxKind::Ack { .. } => {}
        }
    }
}
