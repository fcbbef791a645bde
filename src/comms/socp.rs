//! The paper's solver (MODEL.md §8, "The paper's solver"): bisection on `t ∈ [0, t_up]` with one
//! Clarabel second-order-cone program per step.
//!
//! Each step is posed robustly, as MODEL.md says: instead of the feasibility problem
//! `Re(w^H k) ≥ √t ‖[D^{1/2} w ; σ]‖` (which sits on the edge of infeasibility near the optimum),
//! it solves the always-feasible
//!
//! ```text
//! maximise  Re(w^H k) − √t ‖[D^{1/2} w ; σ]‖
//! s.t.      Im(w^H k) = 0,  |w_i| ≤ u_i = √(P_i^max / c_i)
//! ```
//!
//! and calls the step feasible when the maximiser it returns, clamped into its box and evaluated
//! in plain `f64`, reaches `SNR_B(w) ≥ t`. That is the test "the optimum is ≥ 0" made exact: the
//! returned point is a certificate, so the bisection's lower end is always an SNR that some
//! feasible weight vector achieves (and with `σ = 0`, where `w = 0` makes the optimum 0 at every
//! `t`, the literal test would accept every step).
//!
//! Conditioning, so that channel magnitudes from 1e-12 to 1e12 do not break Clarabel:
//!
//! * Relays with no usable channel or no power are left out (weight 0), and so are the weakest
//!   relays while their `Σ |k_i|²/D_ii` (the most SNR they could add) stays within 1/16 of the
//!   tolerance; the bisection's stopping width shrinks by what they could have added.
//! * Each relay's variable is scaled, `w_i = m_i v_i`, by `m_i = min(u_i, λ₁ a_i / D_ii)`, an upper
//!   bound on its optimal `|w_i|` from MODEL.md §8's KKT structure; the box stays `|w_i| ≤ u_i`
//!   (`|v_i| ≤ u_i / m_i`), so the scaling changes the conditioning and not the problem.
//! * `k` is divided by `K = max_i m_i |k_i|` and the norm by `S = max(σ, max_i m_i √D_ii)`.
//! * A step with `t > (Σ a_i u_i)² / σ²` is infeasible without a solve (no weights reach it), and
//!   counts as a step with no solver iterations; there `√t` would dwarf every other coefficient.
//!
//! The problem is set up once; between steps only the objective's `√t` coefficient changes
//! (`update_q`), so each step costs one interior-point solve and no new factorisation pattern.
//!
//! Depends on `clarabel` only; no I/O, no clock.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};

use super::{snr_at, upper_bound, Beamforming, CommsError, Relay, SolverKind, Status, C64};

/// One relay that takes part in the SOCP, in the scaled variable `v_i = w_i / m_i`.
#[derive(Clone, Copy, Debug)]
struct Active {
    /// Position in the caller's relay slice.
    index: usize,
    /// `m_i`, the relay's scale.
    m: f64,
    /// `u_i`, the weight cap.
    u: f64,
    /// `k̂_i = m_i k_i / K`.
    k: C64,
    /// `ĝ_i = m_i √D_ii / S`.
    g: f64,
}

/// The scaled problem: the active relays, the scales and the bounds the bisection uses.
struct Scaled {
    active: Vec<Active>,
    /// `K`.
    k_scale: f64,
    /// `S`.
    norm_scale: f64,
    /// `(Σ a_i u_i / σ)²`: no weights reach a higher SNR (`|w^H k| ≤ Σ a_i u_i`, noise ≥ σ²).
    snr_cap: f64,
    /// `Σ a_i²/b_i` over the usable relays left out: the most SNR they could add.
    dropped: f64,
}

/// Solves the relay-SNR problem by bisection to within `tolerance · t_up` of the optimum.
///
/// Every Clarabel status other than `Solved` is returned as [`CommsError::Solver`] with the step
/// and the `t` it was testing: `AlmostSolved` too, because its reduced accuracy (gap 5e-5) is
/// far coarser than the bisection tolerance and would make an "infeasible" verdict unreliable.
pub(super) fn solve(
    relays: &[Relay],
    base_noise: f64,
    tolerance: f64,
) -> Result<Beamforming, CommsError> {
    if !(tolerance.is_finite() && tolerance > 0.0) {
        return Err(CommsError::InvalidInput {
            field: "tolerance".into(),
            expected: format!("a finite number > 0, got {tolerance}"),
        });
    }
    let t_up = upper_bound(relays);
    let mut weights = vec![C64::new(0.0, 0.0); relays.len()];
    let mut result = Beamforming {
        snr: 0.0,
        weights: Vec::new(),
        power_w: Vec::new(),
        upper_bound: t_up,
        solver: SolverKind::Socp,
        status: Status::Solved,
        bisection_steps: 0,
        solver_iterations: 0,
    };

    // Relays left out may cost up to 1/16 of the tolerance; the bisection gets the rest.
    let width = tolerance * t_up.max(f64::MIN_POSITIVE);
    let scaled = scale(relays, base_noise, width / 16.0);
    if !scaled.active.is_empty() {
        let mut step = Step::new(&scaled, base_noise)?;
        let mut trial = weights.clone();
        let (mut lo, mut hi) = (0.0_f64, t_up);
        let width = width - scaled.dropped;
        while hi - lo > width {
            let t = 0.5 * (lo + hi);
            if !(lo < t && t < hi) {
                break; // the interval is down to adjacent doubles
            }
            result.bisection_steps += 1;
            if t > scaled.snr_cap {
                // Infeasible without a solve; Clarabel would see √t dwarf every other
                // coefficient here and can misreport the (bounded) problem as dual infeasible.
                hi = t;
                continue;
            }
            let iterations = step
                .solve(t, &mut trial)
                .map_err(|status| CommsError::Solver {
                    status: format!("{status:?}"),
                    step: result.bisection_steps,
                    t,
                })?;
            result.solver_iterations += iterations;
            if snr_at(relays, &trial, base_noise) >= t {
                lo = t;
                weights.copy_from_slice(&trial);
            } else {
                hi = t;
            }
        }
    }

    result.snr = snr_at(relays, &weights, base_noise);
    result.power_w = relays
        .iter()
        .zip(&weights)
        .map(|(r, w)| (w.norm_sqr() * r.c()).min(r.power_max_w))
        .collect();
    result.weights = weights;
    Ok(result)
}

/// The relays that take part, scaled as the module docs say; `drop_budget` is the SNR the weakest
/// relays left out may cost at most.
fn scale(relays: &[Relay], base_noise: f64, drop_budget: f64) -> Scaled {
    // (index, a, b, u) of the relays that can carry signal.
    let mut usable: Vec<(usize, f64, f64, f64)> = relays
        .iter()
        .enumerate()
        .map(|(i, r)| (i, r.k().norm(), r.d(), r.weight_cap()))
        .filter(|&(_, a, b, u)| a > 0.0 && b > 0.0 && u > 0.0)
        .collect();
    // A set R of relays adds at most Σ_R a_i²/b_i to the optimal SNR (Cauchy–Schwarz:
    // (N₁ + N₂)²/(D₁ + D₂) ≤ N₁²/D₁ + N₂²/D₂). Leave out the weakest while that sum stays
    // within the budget: they would put coefficients 1e-20 beside 1 into Clarabel's problem.
    usable.sort_by(|p, q| {
        (p.1 * (p.1 / p.2))
            .total_cmp(&(q.1 * (q.1 / q.2)))
            .then(p.0.cmp(&q.0))
    });
    let mut dropped = 0.0;
    let mut keep_from = 0;
    while keep_from + 1 < usable.len() {
        let (_, a, b, _) = usable[keep_from];
        if dropped + a * (a / b) > drop_budget {
            break;
        }
        dropped += a * (a / b);
        keep_from += 1;
    }
    usable.drain(..keep_from);
    usable.sort_by_key(|p| p.0);
    // λ₁ = ρ_min + σ² / (a u) of the relay with the smallest ρ = u b / a bounds the optimum's λ
    // from above (MODEL.md §8: the scan's λ falls from λ₁ towards ρ_min), so no optimal |w_i|
    // exceeds m_i = min(u_i, λ₁ a_i / b_i). The m_i only scale the variables: the box stays u_i.
    let lambda_1 = usable
        .iter()
        .map(|&(_, a, b, u)| (u * b / a, a * u))
        .min_by(|p, q| p.0.total_cmp(&q.0))
        .map_or(0.0, |(rho, au)| rho + base_noise / au);
    let mut active: Vec<Active> = usable
        .iter()
        .map(|&(index, a, b, u)| {
            let r = &relays[index];
            let m = u.min(lambda_1 * (a / b));
            // √D_ii · m_i as |h_UB| · m_i, so no square can overflow.
            Active {
                index,
                m,
                u,
                k: r.k() * m,
                g: r.h_ub.norm() * m,
            }
        })
        .collect();
    let k_scale = active.iter().map(|a| a.k.norm()).fold(0.0, f64::max);
    let norm_scale = active.iter().map(|a| a.g).fold(base_noise.sqrt(), f64::max);
    for a in &mut active {
        a.k /= k_scale;
        a.g /= norm_scale;
    }
    let signal_max: f64 = usable.iter().map(|&(_, a, _, u)| a * u).sum();
    let snr_cap = if base_noise > 0.0 {
        (signal_max / base_noise.sqrt()).powi(2)
    } else {
        f64::INFINITY
    };
    Scaled {
        active,
        k_scale,
        norm_scale,
        snr_cap,
        dropped,
    }
}

/// The Clarabel problem of one bisection step, built once; steps differ only in `q`.
///
/// Variables `x = [Re v ; Im v ; s]` (`2m + 1` reals for `m` active relays). Clarabel minimises
/// `q'x` subject to `A x + z = b`, `z ∈ K`; with `k̂_i = m_i k_i / K` and `ĝ_i = m_i √D_ii / S`:
///
/// * `q = [−Re k̂ ; −Im k̂ ; β]` with `β = √t · S / K`: minimising `−Re(v^H k̂) + β s` is
///   maximising `(Re(w^H k) − √t · S s) / K`.
/// * `ZeroCone(1)`: `Im(v^H k̂) = Σ Re v_i Im k̂_i − Im v_i Re k̂_i = 0`.
/// * `SecondOrderCone(2m + 2)`: `(s, ĝ ∘ Re v, ĝ ∘ Im v, σ/S)`, i.e. `S s ≥ ‖[D^{1/2} w ; σ]‖`
///   (the last entry is left out when `σ = 0`).
/// * `SecondOrderCone(3)` per relay: `(u_i/m_i, Re v_i, Im v_i)`, i.e. `|w_i| ≤ u_i`.
struct Step<'a> {
    active: &'a [Active],
    solver: DefaultSolver<f64>,
    /// `S / K`, so that `β = √t · beta_per_sqrt_t`.
    beta_per_sqrt_t: f64,
    q: Vec<f64>,
}

impl<'a> Step<'a> {
    /// Builds the problem for the rescaled relays.
    fn new(scaled: &'a Scaled, base_noise: f64) -> Result<Self, CommsError> {
        let active = &scaled.active[..];
        let (k_scale, norm_scale) = (scaled.k_scale, scaled.norm_scale);
        let m = active.len();
        let n = 2 * m + 1;
        let s_col = 2 * m;
        let sigma_scaled = base_noise.sqrt() / norm_scale;

        let (mut rows, mut cols, mut vals) = (Vec::new(), Vec::new(), Vec::new());
        let mut push = |r: usize, c: usize, v: f64| {
            if v != 0.0 {
                rows.push(r);
                cols.push(c);
                vals.push(v);
            }
        };
        let mut b = Vec::new();
        let mut cones = Vec::new();

        // Im(v^H k̂) = 0.
        for (i, a) in active.iter().enumerate() {
            push(0, i, a.k.im);
            push(0, m + i, -a.k.re);
        }
        b.push(0.0);
        cones.push(SupportedConeT::ZeroConeT(1));

        // s ≥ ‖[ĝ ∘ v ; σ/S]‖.
        let soc = b.len();
        push(soc, s_col, -1.0);
        b.push(0.0);
        for (i, a) in active.iter().enumerate() {
            push(soc + 1 + i, i, -a.g);
            push(soc + 1 + m + i, m + i, -a.g);
        }
        b.extend(std::iter::repeat_n(0.0, 2 * m));
        let soc_dim = if sigma_scaled > 0.0 {
            b.push(sigma_scaled);
            2 * m + 2
        } else {
            2 * m + 1
        };
        cones.push(SupportedConeT::SecondOrderConeT(soc_dim));

        // |v_i| ≤ u_i / m_i (≥ 1).
        for (i, a) in active.iter().enumerate() {
            let row = b.len();
            b.extend([a.u / a.m, 0.0, 0.0]);
            push(row + 1, i, -1.0);
            push(row + 2, m + i, -1.0);
            cones.push(SupportedConeT::SecondOrderConeT(3));
        }

        let a_mat = CscMatrix::new_from_triplets(b.len(), n, rows, cols, vals);
        let p_mat = CscMatrix::zeros((n, n));
        let mut q: Vec<f64> = active.iter().map(|a| -a.k.re).collect();
        q.extend(active.iter().map(|a| -a.k.im));
        q.push(0.0);
        let settings = DefaultSettingsBuilder::default()
            .verbose(false)
            // Keep the problem's structure so that `update_q` is allowed between steps.
            .presolve_enable(false)
            .build()
            .map_err(|e| setup_error(e.to_string()))?;
        let solver = DefaultSolver::new(&p_mat, &q, &a_mat, &b, &cones, settings)
            .map_err(|e| setup_error(e.to_string()))?;
        Ok(Step {
            active,
            solver,
            beta_per_sqrt_t: norm_scale / k_scale,
            q,
        })
    }

    /// Solves the step for `t`, writes the (clamped, unscaled) weights into `weights` and returns
    /// Clarabel's iteration count, or its status when that is not `Solved`.
    fn solve(&mut self, t: f64, weights: &mut [C64]) -> Result<u32, SolverStatus> {
        let m = self.active.len();
        self.q[2 * m] = t.sqrt() * self.beta_per_sqrt_t;
        // Same length as the problem's q, so this cannot fail.
        self.solver
            .update_q(&self.q)
            .map_err(|_| SolverStatus::Unsolved)?;
        self.solver.solve();
        let solution = &self.solver.solution;
        if solution.status != SolverStatus::Solved {
            return Err(solution.status);
        }
        let x = &solution.x;
        for (i, a) in self.active.iter().enumerate() {
            let mut w = C64::new(x[i], x[m + i]) * a.m;
            if !(w.re.is_finite() && w.im.is_finite()) {
                return Err(SolverStatus::NumericalError);
            }
            let r = w.norm();
            if r > a.u {
                w *= a.u / r; // interior-point points may sit a hair outside the box
            }
            weights[a.index] = w;
        }
        Ok(solution.iterations)
    }
}

fn setup_error(message: String) -> CommsError {
    CommsError::Solver {
        status: format!("setup failed: {message}"),
        step: 0,
        t: 0.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn relay(h_tu: C64, h_ub: C64, noise: f64, power_max_w: f64) -> Relay {
        Relay {
            h_tu,
            h_ub,
            noise,
            power_max_w,
        }
    }

    /// The two-relay instance of `tests/comms_solvers.rs`, σ² = 1:
    /// A: h_tu = 1 + i, h_ub = 1, σ² = 2, P = 18 → a = 1, D = 1, u = 3, ρ = 3.
    /// B: h_tu = 2, h_ub = i, σ² = 4, P = 0.5 → a = 1, D = 1, u = 0.5, ρ = 0.5.
    fn two() -> [Relay; 2] {
        [
            relay(C64::new(1.0, 1.0), C64::new(1.0, 0.0), 2.0, 18.0),
            relay(C64::new(2.0, 0.0), C64::new(0.0, 1.0), 4.0, 0.5),
        ]
    }

    /// B has the smallest ρ, so λ₁ = 0.5 + σ²/(a_B u_B) = 0.5 + 1/0.5 = 2.5 (here the optimum's
    /// λ itself, B being the only saturated relay). m_A = min(3, 2.5·1/1) = 2.5 (= x*_A),
    /// m_B = min(0.5, 2.5) = 0.5. K = max m|k| = 2.5, S = max(σ = 1, max m √D = 2.5) = 2.5,
    /// so k̂ = (1, 0.2) in modulus and ĝ = (1, 0.2). The SNR cap is (3·1 + 0.5·1)²/1 = 12.25.
    #[test]
    fn scales_by_hand() {
        let s = scale(&two(), 1.0, 0.0);
        assert_eq!(s.active.len(), 2);
        let (a, b) = (s.active[0], s.active[1]);
        assert!(
            (a.m - 2.5).abs() < 1e-15 && (b.m - 0.5).abs() < 1e-15,
            "{} {}",
            a.m,
            b.m
        );
        assert!((s.k_scale - 2.5).abs() < 1e-15 && (s.norm_scale - 2.5).abs() < 1e-15);
        assert!((a.k.norm() - 1.0).abs() < 1e-15 && (b.k.norm() - 0.2).abs() < 1e-15);
        assert!((a.g - 1.0).abs() < 1e-15 && (b.g - 0.2).abs() < 1e-15);
        assert!((s.snr_cap - 12.25).abs() < 1e-12, "{}", s.snr_cap);
        assert_eq!(s.dropped, 0.0);
    }

    /// A third relay with |h_tu|²/σ² = 1e-12 (h_tu = 1e-6, h_ub = 1, σ² = 1) could add at most
    /// 1e-12 to the SNR; with a budget of 1e-9 it is left out and `dropped` says so. The relay
    /// with the largest |k|²/D always stays, whatever the budget.
    #[test]
    fn leaves_out_the_weakest_within_the_budget() {
        let mut relays = two().to_vec();
        relays.push(relay(C64::new(1e-6, 0.0), C64::new(1.0, 0.0), 1.0, 1.0));
        let s = scale(&relays, 1.0, 1e-9);
        assert_eq!(s.active.iter().map(|a| a.index).collect::<Vec<_>>(), [0, 1]);
        assert!((s.dropped - 1e-12).abs() < 1e-24, "{}", s.dropped);
        let s = scale(&relays, 1.0, 1e9);
        assert_eq!(s.active.len(), 1);
    }

    /// One relay h_tu = 10, h_ub = 1, σ_1² = 1, P = 1.01, σ² = 1: a = 10, D = 1, c = 101,
    /// u = √(1.01/101) = 0.1, so SNR* = (10·0.1)²/(1·0.01 + 1) = 1/1.01 = 0.990099…, while
    /// t_up = 100 and the SNR cap is (10·0.1)²/1 = 1. Steps at t = 50, 25, …, 1.5625 (six of them)
    /// are above the cap and need no solve; 24 halvings bring the interval below 1e-7·t_up.
    #[test]
    fn one_relay_by_bisection() {
        let relays = [relay(C64::new(10.0, 0.0), C64::new(1.0, 0.0), 1.0, 1.01)];
        let b = solve(&relays, 1.0, 1e-7).unwrap();
        assert!((b.upper_bound - 100.0).abs() < 1e-12);
        assert!(
            b.snr <= 1.0 / 1.01 + 1e-12 && b.snr >= 1.0 / 1.01 - 1e-5,
            "{}",
            b.snr
        );
        assert_eq!(b.bisection_steps, 24);
        assert!(b.solver_iterations > 0);
        assert!((b.power_w[0] - 1.01).abs() < 1e-6, "{:?}", b.power_w);
    }
}
