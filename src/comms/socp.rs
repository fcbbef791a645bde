//! The paper's solver: bisection on `t ∈ [0, t_up]`, one Clarabel SOCP per step (MODEL.md §8).
//! Being written for the beamforming issue; until then `socp` reports itself unavailable as an
//! error value.

use super::{Beamforming, CommsError, Relay};

pub(super) fn solve(_relays: &[Relay], _base_noise: f64, _tolerance: f64) -> Result<Beamforming, CommsError> {
    Err(CommsError::Solver { status: "not yet implemented".into(), step: 0, t: 0.0 })
}
