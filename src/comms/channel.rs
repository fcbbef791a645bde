//! Channel draws (MODEL.md §8): `h ~ CN(0, (d₀/d)^η)`, each from a stream keyed by
//! (scenario seed, task id, UAV id, formation attempt), so a coalition's SNR is a pure function of
//! its members and where they are; a link an obstacle blocks (MODEL.md §8b) has the NLOS
//! variance, drawn from the same stream.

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

/// Which of a relay's two links have line of sight (MODEL.md §8b): target → UAV and UAV → base.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Sight {
    /// The target sees the UAV.
    pub target: bool,
    /// The UAV sees the base.
    pub base: bool,
}

impl Sight {
    /// Both links clear: every link of a world without obstacles.
    pub const CLEAR: Sight = Sight {
        target: true,
        base: true,
    };
}

/// The variance at distance `d_m` of a link with line of sight (`los`), `(d₀/d)^η_LOS`, or one
/// an obstacle blocks, `10^(−loss/10) (d₀/d)^η_NLOS`; distances below 1 mm are clamped to 1 mm.
pub fn variance(d_m: f64, los: bool, settings: &CommsSettings) -> f64 {
    let ratio = settings.reference_distance_m / d_m.max(1e-3);
    if los {
        ratio.powf(settings.exponent_los())
    } else {
        settings.nlos_factor() * ratio.powf(settings.exponent_nlos())
    }
}

/// Draws the channel pair of `uav` for `task` at formation `attempt`, given its distances to the
/// target and to the base and which of the two links are clear.
#[allow(clippy::too_many_arguments)]
pub fn channel_pair(
    seed: u64,
    task: TaskId,
    uav: UavId,
    attempt: u32,
    distance_to_target_m: f64,
    distance_to_base_m: f64,
    sight: Sight,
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
    let h_tu = cn(variance(distance_to_target_m, sight.target, settings));
    let h_ub = cn(variance(distance_to_base_m, sight.base, settings));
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
        assert!((variance(100.0, true, &s) - 1.0).abs() < 1e-15);
        assert!((variance(400.0, true, &s) - 0.25).abs() < 1e-15);
        let s2 = CommsSettings {
            path_loss_exponent: 2.0,
            ..s
        };
        assert!((variance(200.0, true, &s2) - 0.25).abs() < 1e-15);
    }

    /// An NLOS link's variance is the LOS variance times the loss, at the NLOS exponent
    /// (MODEL.md §8b); with the defaults η_NLOS = η_LOS + 1 and 20 dB.
    #[test]
    fn an_nlos_variance_is_the_los_variance_times_the_loss() {
        let s = CommsSettings {
            path_loss_exponent_los: Some(2.0),
            path_loss_exponent_nlos: Some(2.0),
            nlos_loss_db: Some(13.0),
            ..Default::default()
        };
        for d in [30.0, 100.0, 450.0] {
            let (los, nlos) = (variance(d, true, &s), variance(d, false, &s));
            assert!(
                (nlos / los - 10f64.powf(-1.3)).abs() < 1e-12,
                "{d}: {los} {nlos}"
            );
        }
        let d = CommsSettings::default();
        assert!(
            (variance(200.0, false, &d) / variance(200.0, true, &d) - 0.01 * 0.5).abs() < 1e-15
        );
        // Drawn from the same stream: the NLOS draw is the LOS draw scaled by √(ratio).
        let (a, b) = (
            channel_pair(1, TaskId(2), UavId(3), 0, 80.0, 90.0, Sight::CLEAR, &s),
            channel_pair(
                1,
                TaskId(2),
                UavId(3),
                0,
                80.0,
                90.0,
                Sight {
                    target: false,
                    base: true,
                },
                &s,
            ),
        );
        assert_eq!(a.h_ub, b.h_ub);
        assert!((b.h_tu.norm_sqr() / a.h_tu.norm_sqr() - 10f64.powf(-1.3)).abs() < 1e-9);
    }

    #[test]
    fn empirical_variance_matches() {
        let s = CommsSettings::default();
        let n = 20_000;
        let mean: f64 = (0..n)
            .map(|i| {
                channel_pair(3, TaskId(1), UavId(i), 0, 200.0, 50.0, Sight::CLEAR, &s)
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
            channel_pair(1, TaskId(2), UavId(3), 4, 10.0, 20.0, Sight::CLEAR, &s),
            channel_pair(1, TaskId(2), UavId(3), 4, 10.0, 20.0, Sight::CLEAR, &s)
        );
        assert_ne!(
            channel_pair(1, TaskId(2), UavId(3), 4, 10.0, 20.0, Sight::CLEAR, &s),
            channel_pair(1, TaskId(2), UavId(3), 5, 10.0, 20.0, Sight::CLEAR, &s)
        );
    }
}
