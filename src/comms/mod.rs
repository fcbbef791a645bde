//! Relay beamforming (MODEL.md §8, paper §II-A and §III): channels, the relay SNR at the base
//! station, relay power, the upper bound `t_up`, and two solvers behind one interface —
//! [`SolverKind::Exact`] (covey's O(n log n) threshold rule, the default) and
//! [`SolverKind::Socp`] (the paper's bisection with one Clarabel solve per step).
//!
//! The game calls [`snr`] for every coalition value it evaluates, so this module is pure and
//! allocation-light. It depends on nothing but `nalgebra`'s complex type and `clarabel`
//! (the JSON front end of `covey beamform` is `crate::json::beamform`).

mod channel;
mod exact;
mod socp;

pub use channel::{channel_pair, variance, ChannelPair, Sight};
pub use nalgebra::Complex;

use serde::{Deserialize, Serialize};

/// A complex number with `f64` parts.
pub type C64 = Complex<f64>;

/// One relaying UAV as the beamformer sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Relay {
    /// `h_{TU,i}`: target → UAV channel.
    pub h_tu: C64,
    /// `h_{UB,i}`: UAV → base channel.
    pub h_ub: C64,
    /// `σ_i²`: the relay's receiver noise variance (> 0).
    pub noise: f64,
    /// `P_i^max`: the relay's power cap, watts (≥ 0).
    pub power_max_w: f64,
}

impl Relay {
    /// `k_i = conj(h_{UB,i}) · h_{TU,i} / σ_i`.
    pub fn k(&self) -> C64 {
        self.h_ub.conj() * self.h_tu / self.noise.sqrt()
    }

    /// `D_ii = |h_{UB,i}|²`.
    pub fn d(&self) -> f64 {
        self.h_ub.norm_sqr()
    }

    /// `c_i = |h_{TU,i}|² / σ_i² + 1`: relay power per unit `|w_i|²`.
    pub fn c(&self) -> f64 {
        self.h_tu.norm_sqr() / self.noise + 1.0
    }

    /// `u_i = √(P_i^max / c_i)`: the largest `|w_i|` the power cap allows.
    pub fn weight_cap(&self) -> f64 {
        (self.power_max_w / self.c()).sqrt()
    }
}

crate::names::closed_set! {
    /// Which solver computes the SNR.
    #[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
    pub enum SolverKind {
        /// The exact threshold rule of MODEL.md §8 (default).
        #[default]
        Exact = "exact",
        /// The paper's bisection on `t` with one Clarabel SOCP per step.
        Socp = "socp",
    }
}

/// The `[comms]` settings of a scenario (MODEL.md §10).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CommsSettings {
    /// `"exact"` or `"socp"`.
    pub solver: SolverKind,
    /// `δ`: bisection tolerance, relative to `t_up`.
    pub tolerance: f64,
    /// `η`: channel variance `(d₀/d)^η`.
    pub path_loss_exponent: f64,
    /// `d₀`: distance at which the channel variance is 1, metres.
    pub reference_distance_m: f64,
    /// `η_LOS` (MODEL.md §8b): the exponent of a link with line of sight (every link, where the
    /// world has no obstacles); default `path_loss_exponent`. Written only when set, so a
    /// scenario without it records the same bytes as before it existed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub path_loss_exponent_los: Option<f64>,
    /// `η_NLOS`: the exponent of a link an obstacle blocks; default `η_LOS + 1`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub path_loss_exponent_nlos: Option<f64>,
    /// The excess loss of a blocked link, dB: its variance is `10^(−loss/10)` times
    /// `(d₀/d)^η_NLOS`; default 20 dB.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub nlos_loss_db: Option<f64>,
}

impl Default for CommsSettings {
    fn default() -> Self {
        CommsSettings {
            solver: SolverKind::Exact,
            tolerance: 1e-7,
            path_loss_exponent: 1.0,
            reference_distance_m: 100.0,
            path_loss_exponent_los: None,
            path_loss_exponent_nlos: None,
            nlos_loss_db: None,
        }
    }
}

/// The default excess loss of a blocked link, dB (MODEL.md §8b).
pub const NLOS_LOSS_DB: f64 = 20.0;

impl CommsSettings {
    /// Every out-of-range setting, in key order.
    pub fn check(&self) -> Vec<crate::model::SettingError> {
        let mut errs = Vec::new();
        if !(self.tolerance.is_finite() && self.tolerance > 0.0 && self.tolerance < 1.0) {
            errs.push(("tolerance", "a number in (0, 1)").into());
        }
        // With η ≤ 6 and d₀ in [1 mm, 1000 km] a channel's variance (d₀/d)^η, d in [1 mm, the
        // field], stays below 1e54: every drawn part is within InputRange::Channel.
        if !(0.0..=6.0).contains(&self.path_loss_exponent) {
            errs.push(("path_loss_exponent", "a number in [0, 6]").into());
        }
        if !(1e-3..=1e6).contains(&self.reference_distance_m) {
            errs.push(("reference_distance_m", "a number in [1e-3, 1e6] m").into());
        }
        // A blocked link's variance is at most its unblocked one's times (d₀/d)^1: within the
        // same bound.
        if self
            .path_loss_exponent_los
            .is_some_and(|x| !(0.0..=6.0).contains(&x))
        {
            errs.push(("path_loss_exponent_los", "a number in [0, 6]").into());
        }
        if self
            .path_loss_exponent_nlos
            .is_some_and(|x| !(0.0..=7.0).contains(&x))
        {
            errs.push(("path_loss_exponent_nlos", "a number in [0, 7]").into());
        }
        if self
            .nlos_loss_db
            .is_some_and(|x| !(0.0..=100.0).contains(&x))
        {
            errs.push(("nlos_loss_db", "a number in [0, 100] dB").into());
        }
        errs
    }

    /// `η_LOS`: `path_loss_exponent_los`, else `path_loss_exponent`.
    pub fn exponent_los(&self) -> f64 {
        self.path_loss_exponent_los
            .unwrap_or(self.path_loss_exponent)
    }

    /// `η_NLOS`: `path_loss_exponent_nlos`, else `η_LOS + 1`.
    pub fn exponent_nlos(&self) -> f64 {
        self.path_loss_exponent_nlos
            .unwrap_or_else(|| self.exponent_los() + 1.0)
    }

    /// A blocked link's excess loss as a factor on its variance, `10^(−loss/10)`.
    pub fn nlos_factor(&self) -> f64 {
        10f64.powf(-self.nlos_loss_db.unwrap_or(NLOS_LOSS_DB) / 10.0)
    }
}

/// Whether a solve reached its answer.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// The returned weights are optimal (to the tolerance, for `socp`).
    Solved,
}

/// The beamforming solution for one coalition.
#[derive(Clone, Debug, PartialEq)]
pub struct Beamforming {
    /// `SNR_B(w)` at the returned weights, linear.
    pub snr: f64,
    /// The weights `w_i`, one per relay, in input order.
    pub weights: Vec<C64>,
    /// `P_i = |w_i|² c_i`, the power each relay uses.
    pub power_w: Vec<f64>,
    /// `t_up = Σ |k_i|² / D_ii` (paper Lemma 1).
    pub upper_bound: f64,
    /// Which solver produced it.
    pub solver: SolverKind,
    /// Always [`Status::Solved`]: anything else is an `Err`.
    pub status: Status,
    /// Bisection steps taken (0 for `exact`).
    pub bisection_steps: u32,
    /// Interior-point iterations summed over all steps (0 for `exact`).
    pub solver_iterations: u32,
}

/// Why a beamforming problem could not be solved.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CommsError {
    /// The input is malformed; `field` names what is wrong, e.g. `relay 3 noise`.
    #[error("invalid beamforming input: {field}: {expected}")]
    InvalidInput {
        /// The offending field, with its index.
        field: String,
        /// What was expected instead.
        expected: String,
    },
    /// Clarabel returned a status other than solved at some bisection step.
    #[error("SOCP solver stopped with status {status} at bisection step {step} (t = {t})")]
    Solver {
        /// Clarabel's status, as text.
        status: String,
        /// The bisection step, counted from 1.
        step: u32,
        /// The SNR level tested at that step.
        t: f64,
    },
}

/// The largest magnitude a channel part, a noise variance or a power cap may have, and the
/// smallest non-zero one (MODEL.md §8). Within `[MAGNITUDE_MIN, MAGNITUDE_MAX]` every product
/// the solvers form (`|k|²`, `c_i`, `(Σ a u)²`, `t_up`) stays a normal double, so an SNR is never
/// `inf`, `NaN` or silently rounded to 0; beyond it the input is rejected, never solved.
pub const MAGNITUDE_MAX: f64 = 1e30;
/// See [`MAGNITUDE_MAX`].
pub const MAGNITUDE_MIN: f64 = 1e-30;

/// The ranges of the beamforming inputs, one place for the solvers and the JSON reader.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InputRange {
    /// A channel's real or imaginary part: 0, or a magnitude in `[MAGNITUDE_MIN, MAGNITUDE_MAX]`.
    Channel,
    /// A relay's noise variance: in `[MAGNITUDE_MIN, MAGNITUDE_MAX]`.
    Noise,
    /// The base station's noise variance: 0, or in `[MAGNITUDE_MIN, MAGNITUDE_MAX]`.
    BaseNoise,
    /// A power cap: 0, or in `[MAGNITUDE_MIN, MAGNITUDE_MAX]`.
    Power,
}

impl InputRange {
    /// Whether `x` lies in the range.
    pub fn admits(self, x: f64) -> bool {
        let magnitude = x.abs();
        let normal = (MAGNITUDE_MIN..=MAGNITUDE_MAX).contains(&magnitude);
        x.is_finite()
            && match self {
                InputRange::Channel => x == 0.0 || normal,
                InputRange::Noise => x > 0.0 && normal,
                InputRange::BaseNoise | InputRange::Power => x == 0.0 || (x > 0.0 && normal),
            }
    }

    /// What the range is, for an error message.
    pub fn expected(self) -> &'static str {
        match self {
            InputRange::Channel => "0 or a number of magnitude in [1e-30, 1e30]",
            InputRange::Noise => "a number in [1e-30, 1e30]",
            InputRange::BaseNoise | InputRange::Power => "0 or a number in [1e-30, 1e30]",
        }
    }
}

/// Checks `relays` and `base_noise` for the forms every solver needs, with the ranges of
/// [`InputRange`].
pub fn validate(relays: &[Relay], base_noise: f64) -> Result<(), CommsError> {
    let bad = |field: String, expected: &str| CommsError::InvalidInput {
        field,
        expected: expected.to_string(),
    };
    if relays.is_empty() {
        return Err(bad("relays".into(), "at least one relay"));
    }
    if !InputRange::BaseNoise.admits(base_noise) {
        return Err(bad("base_noise".into(), InputRange::BaseNoise.expected()));
    }
    for (i, r) in relays.iter().enumerate() {
        for (name, v) in [
            ("h_tu.re", r.h_tu.re),
            ("h_tu.im", r.h_tu.im),
            ("h_ub.re", r.h_ub.re),
            ("h_ub.im", r.h_ub.im),
        ] {
            if !InputRange::Channel.admits(v) {
                return Err(bad(
                    format!("relay {i} {name}"),
                    InputRange::Channel.expected(),
                ));
            }
        }
        if !InputRange::Noise.admits(r.noise) {
            return Err(bad(
                format!("relay {i} noise"),
                InputRange::Noise.expected(),
            ));
        }
        if !InputRange::Power.admits(r.power_max_w) {
            return Err(bad(
                format!("relay {i} power_max"),
                InputRange::Power.expected(),
            ));
        }
    }
    Ok(())
}

/// `t_up = Σ_i |k_i|² / D_ii` over relays with a usable channel (paper Lemma 1).
pub fn upper_bound(relays: &[Relay]) -> f64 {
    relays
        .iter()
        .filter(|r| r.d() > 0.0)
        .map(|r| r.k().norm_sqr() / r.d())
        .sum()
}

/// `SNR_B(w) = |w^H k|² / (w^H D w + σ²)` for given weights.
pub fn snr_at(relays: &[Relay], weights: &[C64], base_noise: f64) -> f64 {
    let mut signal = C64::new(0.0, 0.0);
    let mut noise = base_noise;
    for (r, w) in relays.iter().zip(weights) {
        signal += w.conj() * r.k();
        noise += w.norm_sqr() * r.d();
    }
    if noise > 0.0 {
        signal.norm_sqr() / noise
    } else {
        0.0
    }
}

/// The optimal beamforming for `relays` with the chosen solver.
pub fn solve(
    relays: &[Relay],
    base_noise: f64,
    settings: &CommsSettings,
) -> Result<Beamforming, CommsError> {
    validate(relays, base_noise)?;
    match settings.solver {
        SolverKind::Exact => Ok(exact::solve(relays, base_noise)),
        SolverKind::Socp => socp::solve(relays, base_noise, settings.tolerance),
    }
}

/// The optimal SNR only; the hot path of coalition-value evaluation. Inputs are trusted to be
/// valid (the game validates them once per formation), and with the exact solver this does not
/// allocate beyond one small sort buffer.
pub fn snr(relays: &[Relay], base_noise: f64, settings: &CommsSettings) -> Result<f64, CommsError> {
    match settings.solver {
        SolverKind::Exact => Ok(exact::snr(relays, base_noise)),
        SolverKind::Socp => socp::solve(relays, base_noise, settings.tolerance).map(|b| b.snr),
    }
}
