//! Named, portable random streams (STYLE.md "Determinism").
//!
//! Every random draw in covey comes from a ChaCha8 stream keyed by the scenario seed, a
//! [`Purpose`] and the ids of the entities involved, so a draw never depends on how many other
//! draws happened before it, on iteration order or on the thread count.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// What a stream is for; part of its key so that different uses never share draws.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u64)]
pub enum Purpose {
    /// Channel coefficients (MODEL.md §8): keyed by (task, UAV, formation attempt).
    Channel = 1,
    /// UAV placement in rounds mode: keyed by (round, UAV).
    UavPlacement = 2,
    /// UAV resources in rounds mode: keyed by (round, UAV).
    UavResources = 3,
    /// Target placement: keyed by (round, target).
    TargetPlacement = 4,
    /// Target requirements: keyed by (round, target).
    TargetRequirement = 5,
    /// Fleet template draws that stay fixed for a whole run (speed, power): keyed by UAV.
    UavStatic = 6,
    /// Generated targets: keyed by (target index).
    TargetGenerator = 7,
    /// Mission search waypoints (random-waypoint pattern): keyed by (UAV, waypoint number).
    SearchWaypoint = 8,
    /// Mission target motion (random walk): keyed by (target).
    TargetMotion = 9,
    /// Study runs: each run's seed, keyed by (run index).
    StudyRun = 10,
    /// Scenarios as a first-time author writes them (`study::authored`): keyed by nothing.
    AuthoredScenario = 11,
    /// Capabilities a selfish member withholds at an execution (MODEL.md §6): keyed by (task,
    /// UAV, attempt).
    Withholding = 12,
    /// A scenario's `[city]`: which lots are built and their heights, keyed by nothing.
    City = 13,
    /// The naive bare-Rapier loop of `covey run --bench` (`physics::naive_balls`): keyed by
    /// ball.
    Benchmark = 14,
    /// The radio channel (MODEL.md §8c): backoffs and packet errors, keyed by nothing (one
    /// stream per run, drawn in event order).
    Network = 15,
    /// A `covey network` layout's traffic: start times and jitter, keyed by sender or flow.
    NetworkTraffic = 16,
}

/// SplitMix64 finaliser: a bijective, well-mixing map on `u64`.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The stream for `(seed, purpose, keys)`.
pub fn stream(seed: u64, purpose: Purpose, keys: &[u64]) -> ChaCha8Rng {
    let mut h = mix(seed ^ mix(purpose as u64));
    for &k in keys {
        h = mix(h ^ k.wrapping_mul(0xD6E8_FEB8_6659_FD93));
    }
    let mut key = [0u8; 32];
    for (i, chunk) in key.chunks_mut(8).enumerate() {
        chunk.copy_from_slice(&mix(h.wrapping_add(i as u64)).to_le_bytes());
    }
    ChaCha8Rng::from_seed(key)
}

/// A uniform draw in `[lo, hi)` (or exactly `lo` when `hi == lo`), portable across platforms.
pub fn uniform(rng: &mut impl rand::RngCore, lo: f64, hi: f64) -> f64 {
    // 53 random bits to a double in [0, 1).
    let u = (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
    lo + (hi - lo) * u
}

/// The seed of run `index` of a study seeded `seed` (the studies' runs, and the replicates of a
/// sweep from the CLI or from Python).
pub fn run_seed(seed: u64, index: usize) -> u64 {
    rand::RngCore::next_u64(&mut stream(seed, Purpose::StudyRun, &[index as u64]))
}

/// A standard normal draw by Box–Muller (portable; no table-driven sampler).
pub fn standard_normal(rng: &mut impl rand::RngCore) -> f64 {
    let u1 = 1.0 - uniform(rng, 0.0, 1.0); // (0, 1]
    let u2 = uniform(rng, 0.0, 1.0);
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::RngCore;

    #[test]
    fn streams_differ_by_every_key_part() {
        let a = stream(7, Purpose::Channel, &[1, 2, 3]).next_u64();
        assert_ne!(a, stream(8, Purpose::Channel, &[1, 2, 3]).next_u64());
        assert_ne!(a, stream(7, Purpose::UavPlacement, &[1, 2, 3]).next_u64());
        assert_ne!(a, stream(7, Purpose::Channel, &[1, 3, 2]).next_u64());
        assert_eq!(a, stream(7, Purpose::Channel, &[1, 2, 3]).next_u64());
    }

    #[test]
    fn uniform_stays_in_range() {
        let mut r = stream(1, Purpose::UavResources, &[]);
        for _ in 0..10_000 {
            let x = uniform(&mut r, -2.0, 3.0);
            assert!((-2.0..3.0).contains(&x));
        }
    }
}
