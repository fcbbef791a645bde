//! The packet-error curve of MODEL.md §8c: the probability that a chunk of a frame at constant
//! SINR is received whole, as ns-3 3.37's `TableBasedErrorRateModel` computes it for 802.11a's
//! BCC rates — a waterfall in SINR per modulation and code rate, for a small (32-byte) and a
//! large (1 458-byte) reference frame, the small one used for chunks under 400 bytes, scaled to
//! the chunk's size by `PER = 1 − (1 − PER_ref)^(size / ref)` (IEEE 11-14/0803r1), and PERs under
//! 1e-5 taken as 0.
//!
//! covey does not copy ns-3's tables (they are GPL-2 data; covey is MIT/Apache). Each curve here
//! is a logistic in SINR (dB), `PER_ref(s) = 1 / (1 + e^((s − s₅₀) / w))`, whose two parameters
//! were fitted (minimax, on a 0.05 dB grid) to the curve ns-3 uses, scaled to the chunk sizes that
//! occur: 16–400 bytes for the small curve (worst PER error 0.055–0.085 over the rates) and
//! 400–2 332 bytes for the large one (0.13–0.18; a one-parameter-pair curve cannot follow ns-3's
//! linear interpolation between its table points at every size). A chunk's PER errs most where it
//! is between 0.2 and 0.8; `docs/network.md` has what that does to delivery ratios. 9 Mb/s (BPSK 3/4) has no table in ns-3, which falls
//! back to its Yans model there; covey places that curve between 6 and 12 Mb/s (BPSK needs
//! about 1.8 dB more for rate 3/4 than for 1/2), an estimate ns-3 was not compared on.

use super::Rate;

/// Chunks of at least this many bytes use the large reference frame's curve.
const LARGE_FROM_BYTES: f64 = 400.0;
/// The small reference frame, bytes.
const SMALL_REF_BYTES: f64 = 32.0;
/// The large reference frame, bytes.
const LARGE_REF_BYTES: f64 = 1458.0;
/// A PER under this is 0, as in ns-3.
const PER_FLOOR: f64 = 1e-5;

/// One fitted waterfall: the SINR of 50 % PER and the logistic's width, dB.
#[derive(Clone, Copy, Debug)]
struct Waterfall {
    s50_db: f64,
    width_db: f64,
}

impl Waterfall {
    fn per(self, sinr_db: f64) -> f64 {
        let x = (sinr_db - self.s50_db) / self.width_db;
        if x > 700.0 {
            0.0
        } else {
            1.0 / (1.0 + x.exp())
        }
    }
}

const fn w(s50_db: f64, width_db: f64) -> Waterfall {
    Waterfall { s50_db, width_db }
}

/// (small frame, large frame) curves by rate.
fn curves(rate: Rate) -> (Waterfall, Waterfall) {
    match rate.mbps() {
        6 => (w(-1.282, 0.395), w(0.344, 0.177)),
        9 => (w(0.20, 0.39), w(1.85, 0.18)),
        12 => (w(1.719, 0.391), w(3.342, 0.181)),
        18 => (w(4.230, 0.384), w(5.816, 0.184)),
        24 => (w(7.039, 0.448), w(8.975, 0.200)),
        36 => (w(10.269, 0.414), w(12.073, 0.167)),
        48 => (w(14.147, 0.487), w(16.271, 0.234)),
        _ => (w(15.494, 0.476), w(17.592, 0.218)),
    }
}

/// The probability that `bits` sent at `rate` with SINR `sinr` (a ratio, not dB) are all
/// received (ns-3's chunk success rate).
pub fn chunk_success(rate: Rate, sinr: f64, bits: f64) -> f64 {
    if bits <= 0.0 {
        return 1.0;
    }
    let bytes = (bits / 8.0).floor().max(1.0);
    let sinr_db = if sinr > 0.0 {
        // ns-3 rounds the SINR to 0.01 dB before it reads its table.
        (10.0 * sinr.log10() * 100.0 + 0.5).floor() / 100.0
    } else {
        -1000.0
    };
    let (small, large) = curves(rate);
    let (curve, reference) = if bytes < LARGE_FROM_BYTES {
        (small, SMALL_REF_BYTES)
    } else {
        (large, LARGE_REF_BYTES)
    };
    let per_ref = curve.per(sinr_db);
    // 1 − (1 − p)^e ≤ max(e, 1)·p: far above the waterfall the floor applies without a power.
    if per_ref * (bytes / reference).max(1.0) < PER_FLOOR {
        return 1.0;
    }
    let per = if bytes == reference {
        per_ref
    } else {
        1.0 - (1.0 - per_ref).powf(bytes / reference)
    };
    if per < PER_FLOOR {
        1.0
    } else {
        1.0 - per
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn db(x: f64) -> f64 {
        10f64.powf(x / 10.0)
    }

    #[test]
    fn the_waterfall_falls_with_sinr_and_rises_with_rate_and_size() {
        let r6 = Rate::new(6.0).unwrap();
        let r54 = Rate::new(54.0).unwrap();
        // ns-3's large-frame table for BPSK 1/2: PER 0.2908 at 0.5 dB, 0.0663 at 1 dB.
        let large = 1458.0 * 8.0;
        assert!((1.0 - chunk_success(r6, db(0.5), large) - 0.2908).abs() < 0.03);
        assert!((1.0 - chunk_success(r6, db(1.0), large) - 0.0663).abs() < 0.05);
        // Far above the waterfall nothing is lost; far below everything is.
        assert_eq!(chunk_success(r6, db(10.0), large), 1.0);
        assert!(chunk_success(r6, db(-5.0), large) < 1e-6);
        // 12 dB (the range edge's SNR) carries a 264-byte frame at 6 Mb/s but not at 54.
        assert_eq!(chunk_success(r6, db(12.0), 2136.0), 1.0);
        assert!(chunk_success(r54, db(12.0), 2136.0) < 0.01);
        // A longer chunk at the same SINR is lost more often.
        let s = db(-1.0);
        assert!(chunk_success(r6, s, 100.0 * 8.0) < chunk_success(r6, s, 32.0 * 8.0));
        // The 24-bit SIGNAL field at 6 Mb/s survives where the payload does not.
        assert!(chunk_success(r6, db(0.0), 24.0) > chunk_success(r6, db(0.0), 2136.0));
        assert_eq!(chunk_success(r6, 0.0, 0.0), 1.0);
        assert!(chunk_success(r6, 0.0, 24.0) < 1e-9);
    }

    #[test]
    fn every_rate_orders_its_thresholds() {
        let mut last = f64::NEG_INFINITY;
        for mbps in super::super::RATES_MBPS {
            let (small, large) = curves(Rate::new(f64::from(mbps)).unwrap());
            assert!(large.s50_db > last, "{mbps}");
            assert!(small.s50_db < large.s50_db, "{mbps}");
            last = large.s50_db;
        }
    }
}
