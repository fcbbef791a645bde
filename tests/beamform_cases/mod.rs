//! Beamforming instances and settings shared by the solver tests and the JSON front-end tests.

use covey::comms::{CommsSettings, Relay, SolverKind, C64};

/// The exact solver at the defaults.
pub fn exact() -> CommsSettings {
    CommsSettings::default()
}

/// The SOCP bisection at `tolerance`.
pub fn socp(tolerance: f64) -> CommsSettings {
    CommsSettings {
        solver: SolverKind::Socp,
        tolerance,
        ..CommsSettings::default()
    }
}

/// A relay from `(re, im)` channel parts.
pub fn relay(h_tu: (f64, f64), h_ub: (f64, f64), noise: f64, power_max_w: f64) -> Relay {
    Relay {
        h_tu: C64::new(h_tu.0, h_tu.1),
        h_ub: C64::new(h_ub.0, h_ub.1),
        noise,
        power_max_w,
    }
}

/// Two relays worked by hand, with complex channels, σ² = 1:
///
/// * A: h_tu = 1 + i, h_ub = 1, σ_A² = 2, P_A = 18 → k_A = (1 + i)/√2, a = 1, D = 1,
///   c = 2/2 + 1 = 2, u = √(18/2) = 3, ρ = u D / a = 3.
/// * B: h_tu = 2, h_ub = i, σ_B² = 4, P_B = 0.5 → k_B = conj(i)·2/2 = −i, a = 1, D = 1,
///   c = 4/4 + 1 = 2, u = √(0.5/2) = 0.5, ρ = 0.5.
///
/// Sorted by ρ: B, A. Prefix {B}: λ = (1 + 1·0.5²)/(1·0.5) = 2.5, and 0.5 ≤ 2.5 < 3 holds, so B
/// saturates (x_B = 0.5) and A is free with x_A = λ a/D = 2.5 (< 3).
/// SNR* = (1·0.5)²/(1 + 0.25) + 1²/1 = 0.2 + 1 = 1.2. At the weights w_A = 2.5 e^{iπ/4},
/// w_B = −0.5i: w^H k = 2.5 + 0.5 = 3, w^H D w + σ² = 6.25 + 0.25 + 1 = 7.5, 9/7.5 = 1.2.
/// t_up = 1 + 1 = 2. Power: A uses 6.25·2 = 12.5 of 18, B 0.25·2 = 0.5 of 0.5.
pub fn two_relays() -> [Relay; 2] {
    [
        relay((1.0, 1.0), (1.0, 0.0), 2.0, 18.0),
        relay((2.0, 0.0), (0.0, 1.0), 4.0, 0.5),
    ]
}
