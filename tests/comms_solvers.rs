//! Guards the two relay-beamforming solvers of MODEL.md §8 against each other and against the
//! problem itself: on 1024 seeded random instances (1 to 64 relays) the exact threshold rule is
//! never beaten by random feasible weights or by perturbations of its own optimum and never
//! exceeds `t_up`; the paper's SOCP bisection (Clarabel) agrees with it to the bisection tolerance;
//! no solver breaks a power cap. Edge cases (one relay, zero channels, every / all but one relay
//! saturated, channel magnitudes from 1e-12 to 1e12, zero base noise) and a two-relay instance
//! worked by hand are covered too; the JSON front end is `tests/json_beamform.rs`.
//!
//! The SOCP runs ~24 Clarabel solves per instance. Clarabel is generic over its float type, so its
//! code is compiled with covey's own (debug: unoptimised) profile and runs ~20× slower in a debug
//! build; there the agreement test takes every 8th instance (128), and all 1024 under `--release`.

mod beamform_cases;

use beamform_cases::{exact, relay, socp, two_relays};
use covey::comms::{self, Beamforming, Relay, C64};
use covey::rng::{self, Purpose};
use rand::RngCore;
use rand_chacha::ChaCha8Rng;

/// Random instances in the agreement and optimality tests.
const INSTANCES: u64 = 1024;
/// Seed of the instance streams.
const SEED: u64 = 0x5eed_beaf;
/// The bisection tolerance of the agreement test (the scenario default).
const TOLERANCE: f64 = 1e-7;
/// Rounding slack, relative to `t_up`: each SNR is a ratio of sums of at most 64 terms, so two
/// evaluations of the same optimum differ by a few hundred ulps at most (64·2⁻⁵² ≈ 1.4e-14);
/// 1e-12 leaves room without hiding a solver error (those show at the 1e-8 level).
const SLACK: f64 = 1e-12;

/// A log-uniform draw in `[lo, hi)`.
fn log_uniform(r: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
    rng::uniform(r, lo.ln(), hi.ln()).exp()
}

/// A `CN(0, var)` draw.
fn complex_normal(r: &mut ChaCha8Rng, var: f64) -> C64 {
    let sd = (var / 2.0).sqrt();
    C64::new(sd * rng::standard_normal(r), sd * rng::standard_normal(r))
}

/// Instance `index`: 1 to 64 relays, channel variances over four decades, noises over two, and a
/// per-instance power scale over six decades so that some instances saturate every relay and some
/// almost none. One relay in 32 has a zero channel and one in 32 no power.
fn instance(index: u64) -> (Vec<Relay>, f64) {
    let mut r = rng::stream(SEED, Purpose::Channel, &[index]);
    let n = 1 + (r.next_u64() % 64) as usize;
    let power_scale = log_uniform(&mut r, 1e-3, 1e3);
    let relays = (0..n)
        .map(|_| {
            let var_tu = log_uniform(&mut r, 1e-2, 1e2);
            let var_ub = log_uniform(&mut r, 1e-2, 1e2);
            let mut h_tu = complex_normal(&mut r, var_tu);
            let mut h_ub = complex_normal(&mut r, var_ub);
            let noise = log_uniform(&mut r, 0.1, 10.0);
            let mut power_max_w = power_scale * log_uniform(&mut r, 0.1, 10.0);
            match r.next_u64() % 32 {
                0 => h_tu = C64::new(0.0, 0.0),
                1 => h_ub = C64::new(0.0, 0.0),
                2 => power_max_w = 0.0,
                _ => {}
            }
            Relay {
                h_tu,
                h_ub,
                noise,
                power_max_w,
            }
        })
        .collect();
    (relays, log_uniform(&mut r, 1e-2, 10.0))
}

/// `|w_i|² c_i ≤ P_i (1 + 1e-9)` for every relay, and the reported power matches the weights.
fn assert_power_caps(relays: &[Relay], b: &Beamforming, what: &str) {
    assert_eq!(b.weights.len(), relays.len(), "{what}");
    assert_eq!(b.power_w.len(), relays.len(), "{what}");
    for (i, (r, w)) in relays.iter().zip(&b.weights).enumerate() {
        let used = w.norm_sqr() * r.c();
        assert!(
            used <= r.power_max_w * (1.0 + 1e-9),
            "{what}: relay {i} uses {used} > {}",
            r.power_max_w
        );
        assert!(
            b.power_w[i] <= r.power_max_w * (1.0 + 1e-9),
            "{what}: relay {i} reports {}",
            b.power_w[i]
        );
        assert!(
            (b.power_w[i] - used).abs() <= 1e-9 * r.power_max_w,
            "{what}: relay {i}"
        );
    }
}

/// Everything a solution must satisfy whatever the solver: finite, within `[0, t_up]`, the SNR is
/// the SNR of the weights, and the power caps hold.
fn assert_sane(relays: &[Relay], base_noise: f64, b: &Beamforming, what: &str) {
    assert!(b.snr.is_finite() && b.snr >= 0.0, "{what}: snr {}", b.snr);
    assert!(b.upper_bound.is_finite(), "{what}: t_up {}", b.upper_bound);
    assert!(
        b.weights
            .iter()
            .all(|w| w.re.is_finite() && w.im.is_finite()),
        "{what}: {:?}",
        b.weights
    );
    assert!(
        b.snr <= b.upper_bound * (1.0 + 1e-12),
        "{what}: snr {} > t_up {}",
        b.snr,
        b.upper_bound
    );
    let at = comms::snr_at(relays, &b.weights, base_noise);
    assert!(
        (at - b.snr).abs() <= SLACK * b.upper_bound,
        "{what}: snr {} but snr_at {at}",
        b.snr
    );
    assert_power_caps(relays, b, what);
}

/// Both solvers agree: `0 ≤ exact − socp ≤ δ t_up`, each side with the rounding slack. The SOCP's
/// SNR is that of feasible weights, so it can only fall short of the optimum, and by at most the
/// final bisection interval `δ t_up`.
fn assert_agree(e: &Beamforming, s: &Beamforming, tolerance: f64, what: &str) {
    let t_up = e.upper_bound;
    assert_eq!(s.upper_bound, t_up, "{what}");
    let gap = e.snr - s.snr;
    assert!(
        gap <= (tolerance + SLACK) * t_up,
        "{what}: exact {} socp {} t_up {t_up}: gap {:e} t_up",
        e.snr,
        s.snr,
        gap / t_up
    );
    assert!(
        gap >= -SLACK * t_up,
        "{what}: socp {} beats exact {} (t_up {t_up})",
        s.snr,
        e.snr
    );
}

/// Random weights within the caps: magnitudes `u_i · U(0,1)`, phases random or (`aligned`) those of
/// `k_i`, the phases the optimum uses.
fn random_weights(r: &mut ChaCha8Rng, relays: &[Relay], aligned: bool) -> Vec<C64> {
    relays
        .iter()
        .map(|relay| {
            let x = relay.weight_cap() * rng::uniform(r, 0.0, 1.0);
            let phase = if aligned {
                relay.k().arg()
            } else {
                rng::uniform(r, 0.0, std::f64::consts::TAU)
            };
            C64::from_polar(x, phase)
        })
        .collect()
}

#[test]
fn exact_beats_random_weights_and_stays_below_the_upper_bound() {
    let mut checked = 0;
    for index in 0..INSTANCES {
        let (relays, base_noise) = instance(index);
        let what = format!("instance {index} ({} relays)", relays.len());
        let e = comms::solve(&relays, base_noise, &exact()).unwrap();
        assert_sane(&relays, base_noise, &e, &what);
        assert_eq!(
            comms::snr(&relays, base_noise, &exact()).unwrap(),
            e.snr,
            "{what}"
        );
        let best = e.snr * (1.0 + 1e-12);
        let mut r = rng::stream(SEED, Purpose::UavStatic, &[index]);
        for trial in 0..32 {
            let w = random_weights(&mut r, &relays, trial % 2 == 0);
            let s = comms::snr_at(&relays, &w, base_noise);
            assert!(
                s <= best,
                "{what}: random weights {trial} reach {s} > exact {}",
                e.snr
            );
            checked += 1;
        }
        // Every relay at its cap with the optimal phases, and the optimum nudged per relay: no
        // feasible neighbour is better (local optimality of the threshold rule).
        let caps: Vec<C64> = relays
            .iter()
            .map(|r| C64::from_polar(r.weight_cap(), r.k().arg()))
            .collect();
        assert!(
            comms::snr_at(&relays, &caps, base_noise) <= best,
            "{what}: all saturated beats exact"
        );
        for i in 0..relays.len() {
            for factor in [0.999, 1.001] {
                let mut w = e.weights.clone();
                let x = (w[i].norm() * factor).min(relays[i].weight_cap());
                w[i] = C64::from_polar(x, relays[i].k().arg());
                let s = comms::snr_at(&relays, &w, base_noise);
                assert!(
                    s <= best,
                    "{what}: relay {i} ×{factor} reaches {s} > {}",
                    e.snr
                );
                checked += 1;
            }
        }
    }
    assert!(checked > 32 * INSTANCES as usize);
}

#[test]
fn socp_agrees_with_exact_on_random_instances() {
    let every = if cfg!(debug_assertions) { 8 } else { 1 };
    let (mut worst, mut steps, mut solved) = (0.0_f64, 0_u32, 0);
    for index in (0..INSTANCES).step_by(every) {
        let (relays, base_noise) = instance(index);
        let what = format!("instance {index} ({} relays)", relays.len());
        let e = comms::solve(&relays, base_noise, &exact()).unwrap();
        let s = comms::solve(&relays, base_noise, &socp(TOLERANCE))
            .unwrap_or_else(|err| panic!("{what}: {err}"));
        assert_sane(&relays, base_noise, &s, &what);
        assert_agree(&e, &s, TOLERANCE, &what);
        worst = worst.max((e.snr - s.snr) / e.upper_bound);
        steps = steps.max(s.bisection_steps);
        solved += 1;
    }
    // 24 halvings of [0, t_up] bring it under 1e-7 · t_up (2⁻²⁴ ≈ 6e-8).
    assert!(steps <= 24, "{steps} bisection steps");
    println!("{solved} instances, worst shortfall {worst:e} · t_up");
}

/// One relay (MODEL.md §8): h_tu = 3i, h_ub = 2, σ_1² = 9, P = 4, σ² = 2.
/// k = conj(2)·3i/3 = 2i, a = 2, D = 4, c = 9/9 + 1 = 2, u = √(4/2) = √2.
/// The SNR (2x)²/(4x² + 2) rises with x, so x = u = √2: SNR = 8/(8 + 2) = 0.8; t_up = 4/4 = 1.
/// The weight carries k's phase: w = √2·i; its power is 2·2 = 4 = P.
#[test]
fn one_relay() {
    let relays = [relay((0.0, 3.0), (2.0, 0.0), 9.0, 4.0)];
    let e = comms::solve(&relays, 2.0, &exact()).unwrap();
    assert!((e.snr - 0.8).abs() < 1e-15, "{}", e.snr);
    assert!((e.upper_bound - 1.0).abs() < 1e-15);
    assert!(
        (e.weights[0] - C64::new(0.0, 2f64.sqrt())).norm() < 1e-15,
        "{:?}",
        e.weights
    );
    assert!((e.power_w[0] - 4.0).abs() < 1e-12);
    let s = comms::solve(&relays, 2.0, &socp(TOLERANCE)).unwrap();
    assert_sane(&relays, 2.0, &s, "socp");
    assert_agree(&e, &s, TOLERANCE, "one relay");
}

#[test]
fn two_relays_by_hand() {
    let relays = two_relays();
    let e = comms::solve(&relays, 1.0, &exact()).unwrap();
    assert!((e.snr - 1.2).abs() < 1e-14, "{}", e.snr);
    assert!((e.upper_bound - 2.0).abs() < 1e-14);
    let w_a = C64::from_polar(2.5, std::f64::consts::FRAC_PI_4);
    assert!((e.weights[0] - w_a).norm() < 1e-14, "{:?}", e.weights);
    assert!(
        (e.weights[1] - C64::new(0.0, -0.5)).norm() < 1e-14,
        "{:?}",
        e.weights
    );
    assert!(
        (e.power_w[0] - 12.5).abs() < 1e-12 && (e.power_w[1] - 0.5).abs() < 1e-12,
        "{:?}",
        e.power_w
    );

    let s = comms::solve(&relays, 1.0, &socp(TOLERANCE)).unwrap();
    assert_sane(&relays, 1.0, &s, "socp");
    assert!((s.snr - 1.2).abs() <= TOLERANCE * 2.0, "{}", s.snr);
    assert!(s.bisection_steps > 0 && s.solver_iterations >= s.bisection_steps);
    // The SOCP finds the phases itself; near the optimum its weights are close to the exact ones.
    assert!((s.weights[0] - w_a).norm() < 1e-2, "{:?}", s.weights);
    assert!(
        (s.weights[1] - C64::new(0.0, -0.5)).norm() < 1e-2,
        "{:?}",
        s.weights
    );
}

/// A relay with h_tu = 0 and one with h_ub = 0 carry nothing: weight 0, and the SNR is that of the
/// two-relay instance alone.
#[test]
fn zero_channel_relays_get_no_weight() {
    let mut relays = two_relays().to_vec();
    relays.insert(1, relay((0.0, 0.0), (1.0, 1.0), 1.0, 10.0));
    relays.push(relay((1.0, -1.0), (0.0, 0.0), 1.0, 10.0));
    for settings in [exact(), socp(TOLERANCE)] {
        let b = comms::solve(&relays, 1.0, &settings).unwrap();
        let what = settings.solver.name();
        assert_sane(&relays, 1.0, &b, what);
        assert_eq!(b.weights[1], C64::new(0.0, 0.0), "{what}");
        assert_eq!(b.weights[3], C64::new(0.0, 0.0), "{what}");
        assert!(
            (b.snr - 1.2).abs() <= TOLERANCE * b.upper_bound,
            "{what}: {}",
            b.snr
        );
        // h_ub = 0 adds nothing to t_up; h_tu = 0 adds |k|²/D = 0.
        assert!((b.upper_bound - 2.0).abs() < 1e-14, "{what}");
    }
}

/// Three relays with every channel 1 and every noise 1 (a = D = 1, c = 2), σ² = 1, caps P = 2·u².
/// Every relay saturated: u = 0.1 each, ρ = 0.1, and λ = (1 + 3·0.01)/(3·0.1) = 3.43 ≥ 0.1, so
/// SNR* = 0.3²/1.03 = 0.0873786…; the weights sit at their caps.
#[test]
fn every_relay_saturated() {
    let relays = [relay((1.0, 0.0), (1.0, 0.0), 1.0, 0.02); 3];
    let e = comms::solve(&relays, 1.0, &exact()).unwrap();
    assert!((e.snr - 0.09 / 1.03).abs() < 1e-15, "{}", e.snr);
    for settings in [exact(), socp(TOLERANCE)] {
        let b = comms::solve(&relays, 1.0, &settings).unwrap();
        let what = settings.solver.name();
        assert_sane(&relays, 1.0, &b, what);
        assert_agree(&e, &b, TOLERANCE, what);
        for (i, p) in b.power_w.iter().enumerate() {
            assert!(
                (p - 0.02).abs() <= 1e-6 * 0.02,
                "{what}: relay {i} uses {p} of 0.02"
            );
        }
    }
}

/// Same channels, u = (1, 10, 10) (P = 2, 200, 200), σ² = 1: ρ = (1, 10, 10). Prefix {0}:
/// λ = (1 + 1)/1 = 2 and 1 ≤ 2 < 10, so only relay 0 saturates; relays 1 and 2 take
/// x = λ a/D = 2. SNR* = 1²/2 + 1 + 1 = 2.5 (check: (1 + 2 + 2)²/(1 + 4 + 4 + 1) = 25/10).
#[test]
fn all_but_one_relay_free() {
    let relays = [
        relay((1.0, 0.0), (1.0, 0.0), 1.0, 2.0),
        relay((1.0, 0.0), (1.0, 0.0), 1.0, 200.0),
        relay((1.0, 0.0), (1.0, 0.0), 1.0, 200.0),
    ];
    let e = comms::solve(&relays, 1.0, &exact()).unwrap();
    assert!((e.snr - 2.5).abs() < 1e-14, "{}", e.snr);
    assert!((e.power_w[0] - 2.0).abs() < 1e-12, "{:?}", e.power_w);
    assert!((e.weights[1].norm() - 2.0).abs() < 1e-14 && (e.weights[2].norm() - 2.0).abs() < 1e-14);
    let s = comms::solve(&relays, 1.0, &socp(TOLERANCE)).unwrap();
    assert_sane(&relays, 1.0, &s, "socp");
    assert_agree(&e, &s, TOLERANCE, "all but one free");
    assert!(
        s.power_w[1] < 200.0 * 0.5 && s.power_w[2] < 200.0 * 0.5,
        "{:?}",
        s.power_w
    );
}

/// The SNR is unchanged when every h_tu is scaled by α with the relay noises by α², and every
/// h_ub by β with σ² by β² (k and c do not change, D and σ² scale together). So the two-relay
/// instance must give 1.2 with channels from 1e-12 to 1e12, for both solvers.
#[test]
fn channel_magnitudes_from_1e_minus_12_to_1e12() {
    for alpha in [1e-12, 1e-6, 1.0, 1e6, 1e12] {
        for beta in [1e-12, 1e-6, 1.0, 1e6, 1e12] {
            let relays: Vec<Relay> = two_relays()
                .iter()
                .map(|r| Relay {
                    h_tu: r.h_tu * alpha,
                    h_ub: r.h_ub * beta,
                    noise: r.noise * alpha * alpha,
                    ..*r
                })
                .collect();
            let base_noise = beta * beta;
            for settings in [exact(), socp(TOLERANCE)] {
                let what = format!("{} α = {alpha:e} β = {beta:e}", settings.solver.name());
                let b = comms::solve(&relays, base_noise, &settings)
                    .unwrap_or_else(|e| panic!("{what}: {e}"));
                assert_sane(&relays, base_noise, &b, &what);
                assert!(
                    (b.snr - 1.2).abs() <= (TOLERANCE + SLACK) * 2.0,
                    "{what}: {}",
                    b.snr
                );
            }
        }
    }
}

/// Instances whose relays each have channel magnitudes drawn log-uniformly from 1e-12 to 1e12, so
/// that one problem holds D_ii from about 1e-25 to 1e24: both solvers stay finite and sane and the
/// SOCP solves every step. Clarabel resolves such a problem less finely than a well-scaled one: on
/// 300 of these instances two fell short of the exact SNR by 2.5e-6 and 5.8e-6 · t_up, a relay
/// that adds a 4e-6 share of the signal being left below its optimal weight; hence the looser
/// 1e-5 here. (Instances whose magnitudes are all scaled alike meet the 1e-7 tolerance: above.)
#[test]
fn mixed_channel_magnitudes_within_one_instance() {
    let mut beyond_tolerance = 0;
    for seed in 0..64 {
        let mut r = rng::stream(SEED, Purpose::TargetGenerator, &[seed]);
        let relays: Vec<Relay> = (0..12)
            .map(|_| {
                let m_tu = log_uniform(&mut r, 1e-12, 1e12);
                let m_ub = log_uniform(&mut r, 1e-12, 1e12);
                Relay {
                    h_tu: complex_normal(&mut r, 1.0) * m_tu,
                    h_ub: complex_normal(&mut r, 1.0) * m_ub,
                    noise: log_uniform(&mut r, 0.1, 10.0),
                    power_max_w: log_uniform(&mut r, 0.1, 10.0),
                }
            })
            .collect();
        let base_noise = log_uniform(&mut r, 1e-3, 1e3);
        let what = format!("seed {seed}");
        let e = comms::solve(&relays, base_noise, &exact()).unwrap();
        assert_sane(&relays, base_noise, &e, &what);
        let s = comms::solve(&relays, base_noise, &socp(TOLERANCE))
            .unwrap_or_else(|err| panic!("{what}: {err}"));
        assert_sane(&relays, base_noise, &s, &what);
        assert_agree(&e, &s, 1e-5, &what);
        if e.snr - s.snr > TOLERANCE * e.upper_bound {
            beyond_tolerance += 1;
        }
    }
    println!("{beyond_tolerance} of 64 mixed-magnitude instances beyond the 1e-7 tolerance");
}

/// σ² = 0: the SNR is scale-invariant and the optimum is the bound over the relays that have power
/// (the zero-power relay's |k|²/D = 1 counts in t_up but not in the SNR): 1.2's instance gives
/// t_up = 2 + 1 = 3 and SNR* = 2.
#[test]
fn zero_base_noise_reaches_the_bound_of_the_powered_relays() {
    let mut relays = two_relays().to_vec();
    relays.push(relay((1.0, 0.0), (1.0, 0.0), 1.0, 0.0));
    for settings in [exact(), socp(TOLERANCE)] {
        let what = settings.solver.name();
        let b = comms::solve(&relays, 0.0, &settings).unwrap();
        assert_sane(&relays, 0.0, &b, what);
        assert!((b.upper_bound - 3.0).abs() < 1e-14, "{what}");
        assert!(
            (b.snr - 2.0).abs() <= (TOLERANCE + SLACK) * 3.0,
            "{what}: {}",
            b.snr
        );
        assert_eq!(b.weights[2], C64::new(0.0, 0.0), "{what}");
    }
}

#[test]
fn no_powered_relay_gives_zero() {
    let relays = [
        relay((1.0, 0.0), (1.0, 0.0), 1.0, 0.0),
        relay((0.0, 0.0), (1.0, 0.0), 1.0, 5.0),
    ];
    for settings in [exact(), socp(TOLERANCE)] {
        let b = comms::solve(&relays, 1.0, &settings).unwrap();
        assert_eq!(b.snr, 0.0, "{}", settings.solver.name());
        assert_eq!(b.bisection_steps, 0);
        assert!(b.weights.iter().all(|w| *w == C64::new(0.0, 0.0)));
    }
}

#[test]
fn socp_rejects_a_tolerance_that_cannot_stop_the_bisection() {
    for tolerance in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let err = comms::solve(&two_relays(), 1.0, &socp(tolerance)).unwrap_err();
        assert!(
            matches!(&err, comms::CommsError::InvalidInput { field, .. } if field == "tolerance"),
            "{err}"
        );
    }
}
