//! The channel's behaviour on small layouts, each with the number ns-3 3.37 gives or the rule
//! MODEL.md §8c states: one frame on an idle channel, the preamble-detection edge, carrier sense,
//! two frames in the same slot, an ACK and the retries when none comes.

use glam::DVec3;
use rand::SeedableRng;

use super::channel::{Channel, Dest, Fate, Radio, Reports};
use super::{PathLoss, Rate, DETECTION_THRESHOLD_DBM};

fn radio() -> Radio {
    Radio {
        path: PathLoss::default(),
        rate: Rate::new(6.0).unwrap(),
        nlos_loss_db: 20.0,
    }
}

fn channel(xs: &[f64]) -> Channel {
    let positions = xs.iter().map(|&x| DVec3::new(x, 0.0, 0.0)).collect();
    Channel::new(
        radio(),
        positions,
        rand_chacha::ChaCha8Rng::seed_from_u64(1),
    )
}

fn run(c: &mut Channel, until_s: f64) -> Reports {
    c.run_until(until_s, &|_, _| true);
    c.drain()
}

#[test]
fn one_frame_on_an_idle_channel_arrives_after_difs_airtime_and_flight() {
    let mut c = channel(&[0.0, 100.0]);
    let f = c.send(0.01, 0, Dest::Broadcast, 200);
    let r = run(&mut c, 0.02);
    assert_eq!(r.delivered.len(), 1);
    let d = r.delivered[0];
    assert_eq!((d.frame, d.src, d.to), (f, 0, 1));
    // ns-3: 0.000410334 s (DIFS 34 µs + 376 µs of a 264-byte frame + 333.6 ns).
    assert!(
        (d.at_s - 0.01 - 410.334e-6).abs() < 1e-9,
        "{}",
        d.at_s - 0.01
    );
    assert_eq!(r.done.len(), 1);
    assert_eq!(r.done[0].fate, Fate::Sent);
    assert!((r.done[0].airtime_s - 376e-6).abs() < 1e-12);
}

#[test]
fn a_preamble_under_minus_82_dbm_is_not_received() {
    let edge = PathLoss::default().range_m(DETECTION_THRESHOLD_DBM);
    let mut c = channel(&[0.0, edge - 2.0, edge + 2.0]);
    c.send(0.01, 0, Dest::Broadcast, 200);
    let r = run(&mut c, 0.02);
    let to: Vec<usize> = r.delivered.iter().map(|d| d.to).collect();
    assert_eq!(to, vec![1], "the edge is at {edge:.1} m");
}

/// A node that senses the medium busy defers; one whose only signal is under the carrier-sense
/// threshold sends as on an idle channel.
#[test]
fn carrier_sense_defers_above_minus_82_dbm_only() {
    // Node 0 sends a long frame; node 1 (near, busy) and node 3 (far: about −85 dBm from node 0,
    // idle) queue a frame 100 µs later, each heard by a close neighbour.
    let far = PathLoss::default().range_m(-85.0);
    for (sender, neighbour, busy) in [(1usize, 2usize, true), (3, 4, false)] {
        let mut c = channel(&[0.0, 50.0, 51.0, far, far + 1.0]);
        c.send(0.01, 0, Dest::Broadcast, 1500);
        c.run_until(0.0101, &|_, _| true);
        let f = c.send(0.0101, sender, Dest::Broadcast, 200);
        let r = run(&mut c, 0.05);
        let at = r
            .delivered
            .iter()
            .find(|d| d.frame == f && d.to == neighbour)
            .expect("its neighbour receives it")
            .at_s;
        let delay = at - 0.0101;
        if busy {
            // After node 0's 2 032 µs frame, DIFS and a backoff.
            assert!(delay > 1.9e-3, "{sender}: {delay}");
        } else {
            assert!((delay - 410e-6).abs() < 1e-6, "{sender}: {delay}");
        }
    }
}

#[test]
fn two_frames_in_the_same_slot_are_both_lost() {
    // Both senders get a frame at the same instant on an idle medium: both go a DIFS later.
    let mut c = channel(&[-100.0, 0.0, 100.0]);
    c.send(0.01, 0, Dest::Broadcast, 200);
    c.send(0.01, 2, Dest::Broadcast, 200);
    let r = run(&mut c, 0.02);
    assert!(r.delivered.iter().all(|d| d.to != 1), "{:?}", r.delivered);
    let undetected: u32 = r.done.iter().map(|d| d.misses.undetected).sum();
    assert_eq!(undetected, 2, "{:?}", r.done);
}

#[test]
fn a_unicast_frame_is_acknowledged_or_retried_seven_times() {
    let mut c = channel(&[0.0, 100.0, 900.0]);
    let near = c.send(0.01, 0, Dest::Unicast(1), 200);
    let r = run(&mut c, 0.02);
    let done = r.done.iter().find(|d| d.frame == near).unwrap();
    assert_eq!((done.fate, done.transmissions), (Fate::Acked, 1));
    // The ACK comes a SIFS after the frame and takes 44 µs at 6 Mb/s.
    let acked_after = done.done_s - 0.01;
    let expected = 410.334e-6 + 16e-6 + 44e-6 + 333.6e-9;
    assert!((acked_after - expected).abs() < 1e-8, "{acked_after}");

    let far = c.send(0.03, 0, Dest::Unicast(2), 200);
    let r = run(&mut c, 0.2);
    let done = r.done.iter().find(|d| d.frame == far).unwrap();
    assert_eq!((done.fate, done.transmissions), (Fate::RetryLimit, 7));
    assert!(r.delivered.iter().all(|d| d.frame != far));
    // Seven frames, each followed by the ACK timeout, with growing backoffs between.
    assert!(
        done.done_s - 0.03 > 7.0 * (376e-6 + 45e-6),
        "{}",
        done.done_s
    );
}

#[test]
fn the_same_seed_gives_the_same_channel() {
    let go = || {
        let mut c = channel(&[0.0, 3.0, 6.0, 9.0]);
        for k in 0..50 {
            for s in 0..4 {
                c.send(0.001 * f64::from(k), s, Dest::Broadcast, 100);
            }
        }
        run(&mut c, 1.0)
    };
    assert_eq!(go(), go());
}
