//! A static layout and its UDP traffic over the channel (`covey network FILE.toml`, issue 46's
//! comparison with ns-3): each sender (each unicast flow) starts at U[0, interval) drawn from the
//! seed, packet k goes at start + k·interval + U[0, jitter), packets are made in
//! [0, duration_s) and the channel then drains for 1 s. The result is one row per link, as
//! `tests/ns3/reference.cc` prints it.

use glam::DVec3;

use super::channel::{Channel, Dest, Radio};
use crate::rng::{stream, uniform, Purpose};

/// Whether every sender broadcasts or flows go to one node each.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// Each sender's packets go to every other node, once, without ACK.
    Broadcast,
    /// Each flow's packets go to its destination, acknowledged and retried.
    Unicast,
}

/// One unicast flow.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Flow {
    /// Sender.
    pub src: usize,
    /// Destination.
    pub dst: usize,
    /// Its packets' interval, s.
    pub interval_s: f64,
}

/// The traffic of a layout.
#[derive(Clone, Debug, PartialEq)]
pub struct Traffic {
    /// Broadcast or unicast.
    pub mode: Mode,
    /// UDP payload bytes of every packet.
    pub packet_bytes: u32,
    /// Every broadcaster's interval, s.
    pub interval_s: f64,
    /// Each packet's time has U[0, jitter_s) added.
    pub jitter_s: f64,
    /// Packets are made in [0, duration_s).
    pub duration_s: f64,
    /// The seed of the start times, the jitter, backoffs and packet errors.
    pub seed: u64,
    /// The broadcasters (broadcast mode).
    pub senders: Vec<usize>,
    /// The flows (unicast mode).
    pub flows: Vec<Flow>,
}

/// A layout: nodes at fixed positions, their radio and their traffic.
#[derive(Clone, Debug, PartialEq)]
pub struct Layout {
    /// Every node's radio.
    pub radio: Radio,
    /// Node positions, m (index = node).
    pub nodes: Vec<DVec3>,
    /// What they send.
    pub traffic: Traffic,
}

/// What one link carried.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkRow {
    /// Sender.
    pub src: usize,
    /// Receiver.
    pub dst: usize,
    /// Their distance, m.
    pub distance_m: f64,
    /// Packets sent to the receiver.
    pub sent: u64,
    /// Packets it received.
    pub received: u64,
    /// Mean delay from the application's send to its receive, s (NaN when none arrived).
    pub mean_delay_s: f64,
    /// Unicast: data-frame transmissions after each packet's first, dropped packets included.
    pub mac_retries: Option<u64>,
}

/// The channel's seconds of draining after the last packet is made.
pub const DRAIN_S: f64 = 1.0;

/// One packet to send: when, from where, to where, and which link rows it counts for.
struct Packet {
    at_s: f64,
    src: usize,
    dest: Dest,
}

fn schedule(t: &Traffic, key: u64, src: usize, dest: Dest, interval_s: f64, out: &mut Vec<Packet>) {
    let mut rng = stream(t.seed, Purpose::NetworkTraffic, &[key]);
    let start = uniform(&mut rng, 0.0, interval_s);
    for k in 0.. {
        let base = start + f64::from(k) * interval_s;
        if base >= t.duration_s {
            break;
        }
        let jitter = if t.jitter_s > 0.0 {
            uniform(&mut rng, 0.0, t.jitter_s)
        } else {
            0.0
        };
        out.push(Packet {
            at_s: base + jitter,
            src,
            dest,
        });
    }
}

/// Runs `layout`'s traffic and returns its link rows: in broadcast one per (sender, other
/// node), in unicast one per flow, in the order ns-3's reference prints them.
pub fn run(layout: &Layout) -> Vec<LinkRow> {
    let t = &layout.traffic;
    let mut packets = Vec::new();
    match t.mode {
        Mode::Broadcast => {
            for &s in &t.senders {
                schedule(t, s as u64, s, Dest::Broadcast, t.interval_s, &mut packets);
            }
        }
        Mode::Unicast => {
            for (k, f) in t.flows.iter().enumerate() {
                schedule(
                    t,
                    k as u64,
                    f.src,
                    Dest::Unicast(f.dst),
                    f.interval_s,
                    &mut packets,
                );
            }
        }
    }
    packets.sort_by(|a, b| a.at_s.total_cmp(&b.at_s).then(a.src.cmp(&b.src)));
    let mut channel = Channel::new(
        layout.radio,
        layout.nodes.clone(),
        stream(t.seed, Purpose::Network, &[]),
    );
    let n = layout.nodes.len();
    // Frame ids count up from 0 in the order sent: one slot each. Links by src · n + dst.
    let mut sent_at: Vec<f64> = Vec::with_capacity(packets.len());
    let mut sent = vec![0u64; n * n];
    let mut got = vec![(0u64, 0.0f64); n * n];
    let mut transmissions = vec![0u64; n * n];
    let los = |_: usize, _: usize| true;
    let tally = |channel: &mut Channel,
                 sent_at: &[f64],
                 got: &mut [(u64, f64)],
                 transmissions: &mut [u64]| {
        let r = channel.drain();
        for d in r.delivered {
            let e = &mut got[d.src * n + d.to];
            e.0 += 1;
            e.1 += d.at_s - sent_at[d.frame.0 as usize];
        }
        for d in r.done {
            if let Dest::Unicast(dst) = d.dest {
                transmissions[d.src * n + dst] += u64::from(d.transmissions);
            }
        }
    };
    for p in &packets {
        channel.run_until(p.at_s, &los);
        tally(&mut channel, &sent_at, &mut got, &mut transmissions);
        let id = channel.send(p.at_s, p.src, p.dest, t.packet_bytes);
        debug_assert_eq!(id.0 as usize, sent_at.len());
        sent_at.push(p.at_s);
        match p.dest {
            Dest::Broadcast => {
                for d in (0..n).filter(|&d| d != p.src) {
                    sent[p.src * n + d] += 1;
                }
            }
            Dest::Unicast(d) => sent[p.src * n + d] += 1,
        }
    }
    channel.run_until(t.duration_s + DRAIN_S, &los);
    tally(&mut channel, &sent_at, &mut got, &mut transmissions);
    let row = |src: usize, dst: usize, retries: Option<u64>| {
        let s = sent[src * n + dst];
        let (r, delay) = got[src * n + dst];
        LinkRow {
            src,
            dst,
            distance_m: layout.nodes[src].distance(layout.nodes[dst]),
            sent: s,
            received: r,
            mean_delay_s: if r > 0 { delay / r as f64 } else { f64::NAN },
            mac_retries: retries,
        }
    };
    match t.mode {
        Mode::Broadcast => t
            .senders
            .iter()
            .flat_map(|&s| (0..n).filter(move |&d| d != s).map(move |d| (s, d)))
            .map(|(s, d)| row(s, d, None))
            .collect(),
        Mode::Unicast => {
            // Flows sharing a (src, dst) pair share their tallies, as in the reference.
            t.flows
                .iter()
                .map(|f| {
                    let s = sent[f.src * n + f.dst];
                    let tx = transmissions[f.src * n + f.dst];
                    row(f.src, f.dst, Some(tx.saturating_sub(s)))
                })
                .collect()
        }
    }
}

/// The rows as CSV, header first: `src,dst,distance_m,sent,received,mean_delay_s` and, in
/// unicast, `mac_retries`.
pub fn csv(mode: Mode, rows: &[LinkRow]) -> String {
    let mut out = String::from("src,dst,distance_m,sent,received,mean_delay_s");
    if mode == Mode::Unicast {
        out.push_str(",mac_retries");
    }
    out.push('\n');
    for r in rows {
        let delay = if r.mean_delay_s.is_nan() {
            "nan".to_string()
        } else {
            format!("{:.9}", r.mean_delay_s)
        };
        out.push_str(&format!(
            "{},{},{:.3},{},{},{}",
            r.src, r.dst, r.distance_m, r.sent, r.received, delay
        ));
        if let Some(m) = r.mac_retries {
            out.push_str(&format!(",{m}"));
        }
        out.push('\n');
    }
    out
}

/// The layout as `tests/ns3/reference.cc` reads it on stdin (one setting a line), so that the
/// same layout runs in ns-3 (`covey network FILE.toml --ns3-input | target/ns3-reference`).
pub fn ns3_input(layout: &Layout) -> String {
    let t = &layout.traffic;
    let r = &layout.radio;
    let mut s = format!(
        "mode {}\nrate_mbps {}\ntx_power_dbm {}\npath_loss_exponent {}\nreference_loss_db {}\n\
         packet_bytes {}\ninterval_s {}\njitter_s {}\nduration_s {}\nseed {}\n",
        match t.mode {
            Mode::Broadcast => "broadcast",
            Mode::Unicast => "unicast",
        },
        r.rate.mbps(),
        r.path.tx_power_dbm,
        r.path.exponent,
        r.path.reference_loss_db,
        t.packet_bytes,
        t.interval_s,
        t.jitter_s,
        t.duration_s,
        t.seed
    );
    for p in &layout.nodes {
        s += &format!("node {} {} {}\n", p.x, p.y, p.z);
    }
    match t.mode {
        Mode::Broadcast => {
            for i in &t.senders {
                s += &format!("sender {i}\n");
            }
        }
        Mode::Unicast => {
            for f in &t.flows {
                s += &format!("flow {} {} {}\n", f.src, f.dst, f.interval_s);
            }
        }
    }
    s
}
