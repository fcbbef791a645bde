//! The radio network of MODEL.md §8c: the 802.11a OFDM PHY at ns-3 3.37's defaults — frame
//! sizes, airtime, log-distance received power, the thermal noise floor, the preamble-detection,
//! carrier-sense and interference thresholds, the packet-error curve ([`per`]) — the
//! discrete-event channel between nodes ([`Channel`]) with the DCF MAC, and static layouts with
//! their traffic ([`traffic`], `covey network FILE.toml`). The mission sends its negotiation
//! through a [`Channel`] when `network.model = "radio"`.
//!
//! Plain functions of plain data, checked against ns-3 (`tests/ns3/reference.cc`); it never
//! depends on the mission, physics' world or rendering.

mod channel;
#[cfg(test)]
mod channel_tests;
mod mac;
pub mod per;
mod phy;
mod queue;
mod settings;
pub mod traffic;

pub use channel::{
    ps, seconds, Channel, Delivery, Dest, Done, Fate, FrameId, Misses, Ps, Radio, Reports,
};
pub use mac::{MAX_TRANSMISSIONS, QUEUE_FRAMES};
pub use settings::{NetworkModel, NetworkSettings};

/// Bytes every frame carries on top of its payload: MAC header 24, FCS 4, LLC/SNAP 8, IPv4 20,
/// UDP 8 (a 200-byte payload is a 264-byte frame).
pub const FRAME_OVERHEAD_BYTES: u32 = 24 + 4 + 8 + 20 + 8;

/// The 802.11a OFDM preamble (short and long training, 16 µs) and SIGNAL symbol (4 µs), s.
pub const PREAMBLE_S: f64 = 20e-6;
/// One OFDM symbol, s.
pub const SYMBOL_S: f64 = 4e-6;
/// The MAC's slot, s.
pub const SLOT_S: f64 = 9e-6;
/// SIFS, s.
pub const SIFS_S: f64 = 16e-6;
/// DIFS = SIFS + 2 slots, s.
pub const DIFS_S: f64 = SIFS_S + 2.0 * SLOT_S;
/// The speed of light ns-3's constant-speed propagation delay uses, m/s.
pub const SPEED_OF_LIGHT_MPS: f64 = 299_792_458.0;

/// A receiver locks onto a frame whose power is at least this, dBm (and whose SINR is at least
/// [`DETECTION_SINR_DB`]), 4 µs after it starts.
pub const DETECTION_THRESHOLD_DBM: f64 = -82.0;
/// The SINR a preamble needs to be detected, dB.
pub const DETECTION_SINR_DB: f64 = 4.0;
/// The channel is busy for carrier sense while the total Wi-Fi energy is at least this, dBm.
pub const CCA_THRESHOLD_DBM: f64 = -82.0;
/// Signals under this are ignored (neither received nor interference), dBm.
pub const RX_SENSITIVITY_DBM: f64 = -101.0;
/// The receiver's noise figure, dB.
pub const NOISE_FIGURE_DB: f64 = 7.0;
/// The channel's bandwidth, Hz (802.11a, 20 MHz).
pub const BANDWIDTH_HZ: f64 = 20e6;

/// The 802.11a data rates, Mb/s.
pub const RATES_MBPS: [u32; 8] = [6, 9, 12, 18, 24, 36, 48, 54];

/// Why a radio setting is refused.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum RadioError {
    /// Not an 802.11a rate.
    #[error("expected one of the 802.11a rates {RATES_MBPS:?} Mb/s, got {0}")]
    Rate(f64),
}

/// An 802.11a data rate.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rate {
    mbps: u32,
}

impl Rate {
    /// The rate of `mbps` Mb/s, one of [`RATES_MBPS`].
    pub fn new(mbps: f64) -> Result<Rate, RadioError> {
        RATES_MBPS
            .iter()
            .find(|&&r| f64::from(r) == mbps)
            .map(|&r| Rate { mbps: r })
            .ok_or(RadioError::Rate(mbps))
    }

    /// Mb/s.
    pub fn mbps(self) -> u32 {
        self.mbps
    }

    /// Data bits per OFDM symbol (`4 R`: 24 at 6 Mb/s).
    pub fn bits_per_symbol(self) -> u32 {
        4 * self.mbps
    }

    /// The airtime of a frame of `frame_bytes` (MAC header to FCS) at this rate, s: the
    /// preamble and SIGNAL, then ⌈(16 service bits + 8·bytes + 6 tail bits) / bits per symbol⌉
    /// symbols (MODEL.md §8c; a 264-byte frame at 6 Mb/s: 20 + 89 × 4 = 376 µs).
    pub fn airtime_s(self, frame_bytes: u32) -> f64 {
        let bits = 16 + 8 * frame_bytes + 6;
        let symbols = bits.div_ceil(self.bits_per_symbol());
        PREAMBLE_S + f64::from(symbols) * SYMBOL_S
    }

    /// The rate an ACK to a frame at this rate goes at: the highest basic rate (6, 12, 24 Mb/s)
    /// not above it.
    pub fn ack_rate(self) -> Rate {
        let mbps = [24, 12, 6]
            .into_iter()
            .find(|&b| b <= self.mbps)
            .unwrap_or(6);
        Rate { mbps }
    }
}

/// The bytes of an ACK frame.
pub const ACK_BYTES: u32 = 14;

/// How a radio's power falls with distance: the log-distance model ns-3's
/// `LogDistancePropagationLossModel` uses, from 1 m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathLoss {
    /// Transmit power, dBm (`network.tx_power_dbm`).
    pub tx_power_dbm: f64,
    /// Loss at 1 m, dB (`network.reference_loss_db`; 46.6777 is free space at 5.15 GHz).
    pub reference_loss_db: f64,
    /// Exponent n (`network.path_loss_exponent`).
    pub exponent: f64,
}

impl Default for PathLoss {
    fn default() -> Self {
        PathLoss {
            tx_power_dbm: 20.0,
            reference_loss_db: 46.6777,
            exponent: 2.0,
        }
    }
}

impl PathLoss {
    /// Received power at `distance_m`, dBm: `P_tx − PL₀ − 10 n log10(d / 1 m)`, and
    /// `P_tx − PL₀` within 1 m.
    pub fn rx_power_dbm(&self, distance_m: f64) -> f64 {
        let far = 10.0 * self.exponent * distance_m.max(1.0).log10();
        self.tx_power_dbm - self.reference_loss_db - far
    }

    /// The distance at which the received power falls to `dbm`, m (the broadcast range edge at
    /// [`DETECTION_THRESHOLD_DBM`]: 583.6 m at the defaults).
    pub fn range_m(&self, dbm: f64) -> f64 {
        10f64.powf((self.tx_power_dbm - self.reference_loss_db - dbm) / (10.0 * self.exponent))
    }
}

/// The thermal noise floor with the receiver's noise figure, dBm: kTB at 290 K over
/// [`BANDWIDTH_HZ`] plus [`NOISE_FIGURE_DB`] (−93.97 dBm).
pub fn noise_floor_dbm() -> f64 {
    let k_j_per_k = 1.3803e-23;
    let watts = k_j_per_k * 290.0 * BANDWIDTH_HZ;
    10.0 * (watts * 1e3).log10() + NOISE_FIGURE_DB
}

/// When a frame queued on an idle channel arrives at a receiver `distance_m` away, s after it
/// was queued: DIFS (no backoff is due on a medium idle that long), the airtime, the
/// propagation delay (410 µs at 100 m for a 200-byte payload at 6 Mb/s).
pub fn idle_channel_delay_s(rate: Rate, payload_bytes: u32, distance_m: f64) -> f64 {
    DIFS_S + rate.airtime_s(payload_bytes + FRAME_OVERHEAD_BYTES) + distance_m / SPEED_OF_LIGHT_MPS
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn airtimes_follow_the_ofdm_symbol_count() {
        let r6 = Rate::new(6.0).unwrap();
        // 264 bytes: 16 + 2112 + 6 = 2134 bits, 89 symbols of 24 bits: 20 + 356 µs.
        assert!((r6.airtime_s(264) - 376e-6).abs() < 1e-12);
        // An ACK at 6 Mb/s: 16 + 112 + 6 = 134 bits, 6 symbols: 44 µs.
        assert!((r6.airtime_s(ACK_BYTES) - 44e-6).abs() < 1e-12);
        let r54 = Rate::new(54.0).unwrap();
        // 2134 bits at 216 a symbol: 10 symbols, 60 µs.
        assert!((r54.airtime_s(264) - 60e-6).abs() < 1e-12);
        assert_eq!(r54.ack_rate().mbps(), 24);
        assert_eq!(Rate::new(18.0).unwrap().ack_rate().mbps(), 12);
        assert_eq!(Rate::new(7.0), Err(RadioError::Rate(7.0)));
    }

    /// ns-3 3.37 (`tests/ns3/reference.cc`, two nodes 100 m apart, one 200-byte UDP packet
    /// every 10 ms): mean delay 0.000410334 s.
    #[test]
    fn one_frame_on_an_idle_channel_takes_difs_airtime_and_flight() {
        let d = idle_channel_delay_s(Rate::new(6.0).unwrap(), 200, 100.0);
        assert!((d - 410.334e-6).abs() < 1e-9, "{d}");
    }

    #[test]
    fn the_range_edge_and_the_noise_floor_are_the_models() {
        let p = PathLoss::default();
        let edge = p.range_m(DETECTION_THRESHOLD_DBM);
        assert!((edge - 583.6).abs() < 0.1, "{edge}");
        assert!((p.rx_power_dbm(edge) - DETECTION_THRESHOLD_DBM).abs() < 1e-9);
        assert_eq!(p.rx_power_dbm(0.5), p.rx_power_dbm(1.0));
        assert!(
            (noise_floor_dbm() - (-93.97)).abs() < 0.01,
            "{}",
            noise_floor_dbm()
        );
    }
}
