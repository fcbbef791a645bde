//! Channel draws (MODEL.md §8): `h ~ CN(0, (d₀/d)^η)`, each from a stream keyed by
//! (scenario seed, task id, UAV id, formation attempt), so a coalition's SNR is a pure function of
//! its members.

use super::{CommsSettings, C64};
use crate::model::{TaskId, UavId};
use crate::rng::{self, Purpose};

/// The two channels of one relay: target → UAV and UAV → base.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChannelPair {
    /// `h_{TU,i}`.
    pub h_tu: C64,
    /// `h_{UB,i}`.
    pub h_ub: C64,
}

/// The variance `(d₀/d)^η` at distance `d_m`; distances below 1 mm are clamped to 1 mm.
pub fn variance(d_m: f64, settings: &CommsSettings) -> f64 {
    (settings.reference_distance_m / d_m.max(1e-3)).powf(settings.path_loss_exponent)
}

/// Draws the channel pair of `uav` for `task` at formation `attempt`, given its distances to the
/// target and to the base.
pub fn channel_pair(
    seed: u64,
    task: TaskId,
    uav: UavId,
    attempt: u32,
    distance_to_target_m: f64,
    distance_to_base_m: f64,
    settings: &CommsSettings,
) -> ChannelPair {
    let mut s = rng::stream(
        seed,
        Purpose::Channel,
        &[u64::from(task), u64::from(uav), attempt as u64],
    );
    let mut cn = |var: f64| {
        // CN(0, v): real and imaginary parts each N(0, v/2).
        let sd = (var / 2.0).sqrt();
        // A part below MAGNITUDE_MIN carries no signal a double can square: it is 0, so
        // every drawn channel lies in InputRange::Channel (the variance bound does the top).
        let part = |x: f64| {
            if x.abs() < super::MAGNITUDE_MIN {
                0.0
            } else {
                x
            }
        };
        C64::new(
            part(sd * rng::standard_normal(&mut s)),
            part(sd * rng::standard_normal(&mut s)),
        )
    };
    let h_tu = cn(variance(distance_to_target_m, settings));
    let h_ub = cn(variance(distance_to_base_m, settings));
    ChannelPair { h_tu, h_ub }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[allow(unused_imports)]
    use crate::model::{TaskId, UavId};

    #[test]
    fn variance_follows_the_path_loss() {
        let s = CommsSettings {
            reference_distance_m: 100.0,
            path_loss_exponent: 1.0,
            ..Default::default()
        };
        assert!((variance(100.0, &s) - 1.0).abs() < 1e-15);
        assert!((variance(400.0, &s) - 0.25).abs() < 1e-15);
        let s2 = CommsSettings {
            path_loss_exponent: 2.0,
            ..s
        };
        assert!((variance(200.0, &s2) - 0.25).abs() < 1e-15);
    }

    #[test]
    fn empirical_variance_matches() {
        let s = CommsSettings::default();
        let n = 20_000;
        let mean: f64 = (0..n)
            .map(|i| {
                channel_pair(3, TaskId(1), UavId(i), 0, 200.0, 50.0, &s)
                    .h_tu
                    .norm_sqr()
            })
            .sum::<f64>()
            / n as f64;
        assert!((mean - 0.5).abs() < 0.02, "{mean}");
    }

    #[test]
    fn same_key_same_channel() {
        let s = CommsSettings::default();
        assert_eq!(
            channel_pair(1, TaskId(2), UavId(3), 4, 10.0, 20.0, &s),
            channel_pair(1, TaskId(2), UavId(3), 4, 10.0, 20.0, &s)
        );
        assert_ne!(
            channel_pair(1, TaskId(2), UavId(3), 4, 10.0, 20.0, &s),
            channel_pair(1, TaskId(2), UavId(3), 5, 10.0, 20.0, &s)
        );
    }
}
