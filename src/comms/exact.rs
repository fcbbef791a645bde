//! The exact optimum of the relay-SNR problem (MODEL.md §8, "The exact optimum").
//!
//! Only the phases of `k` and the magnitudes `x_i = |w_i|` matter: `arg w_i = arg k_i`. With
//! `a_i = |k_i|`, `b_i = D_ii`, `u_i = √(P_i^max / c_i)` the problem is
//! `max (Σ a_i x_i)² / (Σ b_i x_i² + σ²)` over `0 ≤ x_i ≤ u_i`, whose KKT conditions give
//! `x_i = min(u_i, λ a_i / b_i)`. Sorting by `ρ_i = u_i b_i / a_i`, the saturated set is a prefix
//! and `λ = (σ² + Σ_S b u²) / Σ_S a u` for the prefix with `ρ_last ≤ λ < ρ_next`.

use super::{upper_bound, Beamforming, Relay, SolverKind, Status, C64};

/// Per-relay magnitudes of the reduced problem.
#[derive(Clone, Copy, Debug)]
struct Reduced {
    index: usize,
    a: f64,
    b: f64,
    u: f64,
    rho: f64,
}

fn reduce(relays: &[Relay], out: &mut Vec<Reduced>) {
    out.clear();
    for (index, r) in relays.iter().enumerate() {
        let a = r.k().norm();
        let b = r.d();
        let u = r.weight_cap();
        // A relay with no usable channel, or no power, carries nothing: x_i = 0.
        if a > 0.0 && b > 0.0 && u > 0.0 {
            out.push(Reduced {
                index,
                a,
                b,
                u,
                rho: u * b / a,
            });
        }
    }
    out.sort_by(|p, q| p.rho.total_cmp(&q.rho).then(p.index.cmp(&q.index)));
}

/// Finds `(λ, number saturated)`; `λ = ∞` means "every relay saturated" is optimal.
fn threshold(sorted: &[Reduced], base_noise: f64) -> (f64, usize) {
    if base_noise == 0.0 {
        // Scale-invariant objective: x ∝ a/b is optimal at any scale; the largest feasible scale
        // saturates exactly the relay with the smallest ρ.
        return (sorted[0].rho, 0);
    }
    let mut num = base_noise; // σ² + Σ_S b u²
    let mut den = 0.0; // Σ_S a u
    for (s, r) in sorted.iter().enumerate() {
        num += r.b * r.u * r.u;
        den += r.a * r.u;
        let lambda = num / den;
        let next = sorted.get(s + 1).map_or(f64::INFINITY, |n| n.rho);
        if r.rho <= lambda && lambda < next {
            return (lambda, s + 1);
        }
    }
    // Rounding can leave no prefix satisfying both inequalities; the last prefix (all saturated)
    // is then the feasible point the scan converged to.
    (f64::INFINITY, sorted.len())
}

/// The exact optimal SNR with its weights and powers.
pub(super) fn solve(relays: &[Relay], base_noise: f64) -> Beamforming {
    let mut sorted = Vec::with_capacity(relays.len());
    reduce(relays, &mut sorted);
    let mut weights = vec![C64::new(0.0, 0.0); relays.len()];
    let mut saturated = 0;
    if !sorted.is_empty() {
        let (lambda, s) = threshold(&sorted, base_noise);
        saturated = s;
        for r in &sorted {
            let x = if lambda.is_finite() {
                (lambda * r.a / r.b).min(r.u)
            } else {
                r.u
            };
            let k = relays[r.index].k();
            // arg w_i = arg k_i, |w_i| = x_i.
            weights[r.index] = k / k.norm() * x;
        }
    }
    let power_w = relays
        .iter()
        .zip(&weights)
        .map(|(r, w)| (w.norm_sqr() * r.c()).min(r.power_max_w))
        .collect();
    Beamforming {
        snr: snr_split(&sorted, saturated, base_noise),
        weights,
        power_w,
        upper_bound: upper_bound(relays),
        solver: SolverKind::Exact,
        status: Status::Solved,
        bisection_steps: 0,
        solver_iterations: 0,
    }
}

/// The exact optimal SNR only.
pub(super) fn snr(relays: &[Relay], base_noise: f64) -> f64 {
    thread_local! {
        static BUF: std::cell::RefCell<Vec<Reduced>> = const { std::cell::RefCell::new(Vec::new()) };
    }
    BUF.with(|buf| {
        let mut sorted = buf.borrow_mut();
        reduce(relays, &mut sorted);
        if sorted.is_empty() {
            return 0.0;
        }
        let (_, saturated) = threshold(&sorted, base_noise);
        snr_split(&sorted, saturated, base_noise)
    })
}

/// `SNR* = (Σ_S a u)² / (σ² + Σ_S b u²) + Σ_{∉S} a² / b`, with the first `saturated` relays of
/// `sorted` in `S` (0 for no relay at all).
fn snr_split(sorted: &[Reduced], saturated: usize, base_noise: f64) -> f64 {
    let (sat, free) = sorted.split_at(saturated);
    let au: f64 = sat.iter().map(|r| r.a * r.u).sum();
    let bu2: f64 = sat.iter().map(|r| r.b * r.u * r.u).sum();
    let head = if sat.is_empty() {
        0.0
    } else {
        au / (base_noise + bu2) * au
    };
    // Σ a²/b written as Σ a·(a/b) to stay finite for magnitudes far from 1.
    head + free.iter().map(|r| r.a * (r.a / r.b)).sum::<f64>()
}

#[cfg(test)]
mod tests {
    use super::super::{snr_at, Relay, C64};
    use super::*;

    fn relay(h_tu: f64, h_ub: f64, noise: f64, p: f64) -> Relay {
        Relay {
            h_tu: C64::new(h_tu, 0.0),
            h_ub: C64::new(h_ub, 0.0),
            noise,
            power_max_w: p,
        }
    }

    /// One relay: h_tu = 1, h_ub = 1, σ_1² = 1, P = 2, σ² = 1.
    /// k = 1, D = 1, c = 1/1 + 1 = 2, u = √(2/2) = 1. The SNR rises with x, so x = u = 1:
    /// SNR = (1·1)² / (1·1² + 1) = 1/2. t_up = |k|²/D = 1.
    #[test]
    fn one_relay_by_hand() {
        let b = solve(&[relay(1.0, 1.0, 1.0, 2.0)], 1.0);
        assert!((b.snr - 0.5).abs() < 1e-15, "{}", b.snr);
        assert!((b.upper_bound - 1.0).abs() < 1e-15);
        assert!((b.power_w[0] - 2.0).abs() < 1e-12);
    }

    /// Two relays, σ² = 1, all noises 1:
    /// relay A: h_tu = 2, h_ub = 1, P = 5 → a = 2, b = 1, c = 5, u = 1, ρ = u b / a = 0.5.
    /// relay B: h_tu = 1, h_ub = 2, P = 200 → a = 2, b = 4, c = 2, u = 10, ρ = 10·4/2 = 20.
    /// Prefix {A}: λ = (1 + 1·1²)/(2·1) = 1; 0.5 ≤ 1 < 20 holds, so A saturates and B is free
    /// with x_B = λ a/b = 0.5 (< 10).
    /// SNR* = (2·1)²/(1 + 1) + 2²/4 = 2 + 1 = 3. Check at the weights: N = 2·1 + 2·0.5 = 3,
    /// Dn = 1·1 + 4·0.25 + 1 = 3, N²/Dn = 3. t_up = 4/1 + 4/4 = 5.
    #[test]
    fn two_relays_by_hand() {
        let relays = [relay(2.0, 1.0, 1.0, 5.0), relay(1.0, 2.0, 1.0, 200.0)];
        let b = solve(&relays, 1.0);
        assert!((b.snr - 3.0).abs() < 1e-12, "{}", b.snr);
        assert!((snr_at(&relays, &b.weights, 1.0) - 3.0).abs() < 1e-12);
        assert!((b.weights[0].norm() - 1.0).abs() < 1e-12);
        assert!((b.weights[1].norm() - 0.5).abs() < 1e-12);
        assert!((b.upper_bound - 5.0).abs() < 1e-12);
        assert!((snr(&relays, 1.0) - 3.0).abs() < 1e-12);
    }

    #[test]
    fn zero_channel_relay_gets_no_weight() {
        let relays = [relay(1.0, 1.0, 1.0, 2.0), relay(0.0, 1.0, 1.0, 2.0)];
        let b = solve(&relays, 1.0);
        assert_eq!(b.weights[1], C64::new(0.0, 0.0));
        assert!((b.snr - 0.5).abs() < 1e-15);
    }
}
