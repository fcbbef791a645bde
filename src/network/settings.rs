//! The `[network]` settings of a scenario and of a `covey network` layout (MODEL.md §8c, §10).

use serde::{Deserialize, Serialize};

use super::channel::Radio;
use super::{PathLoss, Rate, RATES_MBPS};
use crate::model::SettingError;

crate::names::closed_set! {
    /// How the negotiation's messages travel.
    #[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
    pub enum NetworkModel {
        /// At once and without loss to every UAV within `mission.comms_range_m` (the paper).
        #[default]
        Ideal = "ideal",
        /// As 802.11a frames over one shared channel (MODEL.md §8c).
        Radio = "radio",
    }
}

/// `[network]` (MODEL.md §10).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NetworkSettings {
    /// `"ideal"` or `"radio"`.
    pub model: NetworkModel,
    /// Every radio's transmit power, dBm.
    pub tx_power_dbm: f64,
    /// The 802.11a rate of every data frame, Mb/s.
    pub rate_mbps: f64,
    /// The radio's log-distance exponent n (not §8's relay channel).
    pub path_loss_exponent: f64,
    /// Loss at 1 m, dB.
    pub reference_loss_db: f64,
    /// Proposals and bids wait U[0, jitter_s) before they go (RFC 5148's broadcast jitter: the
    /// UAVs that hear one proposal would otherwise all bid in the same slot), s.
    pub jitter_s: f64,
    /// How long a leader collects bids after its proposal, s.
    pub bid_window_s: f64,
    /// A request unanswered this long counts as No, s.
    pub answer_timeout_s: f64,
    /// A follower that said Yes and hears no final coalition this long returns to search, s.
    pub commit_timeout_s: f64,
}

impl Default for NetworkSettings {
    fn default() -> Self {
        NetworkSettings {
            model: NetworkModel::Ideal,
            tx_power_dbm: 20.0,
            rate_mbps: 6.0,
            path_loss_exponent: 2.0,
            reference_loss_db: 46.6777,
            jitter_s: 0.05,
            bid_window_s: 0.5,
            answer_timeout_s: 0.25,
            commit_timeout_s: 1.0,
        }
    }
}

impl NetworkSettings {
    /// Whether every key has its default (the scenario then records no `[network]`, so files
    /// written before it existed keep their bytes).
    pub fn is_default(&self) -> bool {
        *self == NetworkSettings::default()
    }

    /// Every out-of-range setting, in key order.
    pub fn check(&self) -> Vec<SettingError> {
        let mut errs = Vec::new();
        if !(-30.0..=40.0).contains(&self.tx_power_dbm) {
            errs.push(("tx_power_dbm", "a number in [-30, 40] dBm").into());
        }
        if !RATES_MBPS.iter().any(|&r| f64::from(r) == self.rate_mbps) {
            errs.push(
                (
                    "rate_mbps",
                    "one of the 802.11a rates 6, 9, 12, 18, 24, 36, 48, 54",
                )
                    .into(),
            );
        }
        if !(1.0..=6.0).contains(&self.path_loss_exponent) {
            errs.push(("path_loss_exponent", "a number in [1, 6]").into());
        }
        if !(0.0..=120.0).contains(&self.reference_loss_db) {
            errs.push(("reference_loss_db", "a number in [0, 120] dB").into());
        }
        if !(self.jitter_s.is_finite() && (0.0..=1.0).contains(&self.jitter_s)) {
            errs.push(("jitter_s", "a number of seconds in [0, 1]").into());
        }
        if self.jitter_s >= self.bid_window_s {
            errs.push(
                (
                    "jitter_s",
                    "less than bid_window_s (bids are jittered within it)",
                )
                    .into(),
            );
        }
        for (key, v) in [
            ("bid_window_s", self.bid_window_s),
            ("answer_timeout_s", self.answer_timeout_s),
            ("commit_timeout_s", self.commit_timeout_s),
        ] {
            if !(v.is_finite() && v > 0.0 && v <= 60.0) {
                errs.push((key, "a number of seconds in (0, 60]").into());
            }
        }
        errs
    }

    /// The radio these settings give, with `nlos_loss_db` for blocked links; `None` where the
    /// rate is not an 802.11a one ([`NetworkSettings::check`] reports it).
    pub fn radio(&self, nlos_loss_db: f64) -> Option<Radio> {
        Some(Radio {
            path: PathLoss {
                tx_power_dbm: self.tx_power_dbm,
                reference_loss_db: self.reference_loss_db,
                exponent: self.path_loss_exponent,
            },
            rate: Rate::new(self.rate_mbps).ok()?,
            nlos_loss_db,
        })
    }
}
