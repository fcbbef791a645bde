//! The two relay-beamforming solvers (MODEL.md §8) at 4, 16, 64 and 256 relays on seeded random
//! instances (issue "Relay beamforming"): `exact` (the O(n log n) threshold rule, full solution),
//! `exact_snr` (the SNR only, the game's hot path) and `socp` (the paper's bisection, one Clarabel
//! solve per step, at the default tolerance 1e-7).
//! Run: `cargo bench --bench beamforming -- --warm-up-time 1 --measurement-time 3`.
//! With `--bench` it also prints the socp / exact time ratio per size, measured in the same run.

use covey::comms::{self, CommsSettings, Relay, SolverKind, C64};
use covey::rng::{self, Purpose};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;
use std::time::{Duration, Instant};

const SIZES: [usize; 4] = [4, 16, 64, 256];

fn log_uniform(r: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
    rng::uniform(r, lo.ln(), hi.ln()).exp()
}

fn complex_normal(r: &mut ChaCha8Rng, var: f64) -> C64 {
    let sd = (var / 2.0).sqrt();
    C64::new(sd * rng::standard_normal(r), sd * rng::standard_normal(r))
}

/// `n` relays with channel variances over two decades (as path loss over 10× distance would
/// give), unit relay noise, caps from 0.1 to 10 W, and base noise 1: some relays saturate and
/// some do not.
fn instance(n: usize) -> (Vec<Relay>, f64) {
    let mut r = rng::stream(2024, Purpose::Channel, &[n as u64]);
    let relays = (0..n)
        .map(|_| {
            let var_tu = log_uniform(&mut r, 0.1, 10.0);
            let var_ub = log_uniform(&mut r, 0.1, 10.0);
            Relay {
                h_tu: complex_normal(&mut r, var_tu),
                h_ub: complex_normal(&mut r, var_ub),
                noise: 1.0,
                power_max_w: log_uniform(&mut r, 0.1, 10.0),
            }
        })
        .collect();
    (relays, 1.0)
}

fn exact() -> CommsSettings {
    CommsSettings::default()
}

fn socp() -> CommsSettings {
    CommsSettings {
        solver: SolverKind::Socp,
        ..CommsSettings::default()
    }
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("beamforming/exact");
    for n in SIZES {
        let (relays, base_noise) = instance(n);
        g.bench_with_input(BenchmarkId::from_parameter(n), &relays, |b, relays| {
            b.iter(|| comms::solve(black_box(relays), base_noise, &exact()).unwrap())
        });
    }
    g.finish();

    let mut g = c.benchmark_group("beamforming/exact_snr");
    for n in SIZES {
        let (relays, base_noise) = instance(n);
        g.bench_with_input(BenchmarkId::from_parameter(n), &relays, |b, relays| {
            b.iter(|| comms::snr(black_box(relays), base_noise, &exact()).unwrap())
        });
    }
    g.finish();

    let mut g = c.benchmark_group("beamforming/socp");
    g.sample_size(10);
    for n in SIZES {
        let (relays, base_noise) = instance(n);
        g.bench_with_input(BenchmarkId::from_parameter(n), &relays, |b, relays| {
            b.iter(|| comms::solve(black_box(relays), base_noise, &socp()).unwrap())
        });
    }
    g.finish();

    if std::env::args().any(|a| a == "--bench") {
        print_ratios();
    }
}

/// The median time of `f` over `runs` runs.
fn median(runs: usize, mut f: impl FnMut()) -> Duration {
    let mut times: Vec<Duration> = (0..runs)
        .map(|_| {
            let start = Instant::now();
            f();
            start.elapsed()
        })
        .collect();
    times.sort();
    times[runs / 2]
}

/// socp / exact (full solution) median times, measured back to back here, with the SNRs.
fn print_ratios() {
    println!(
        "\nsize  exact (median)  socp (median)  socp/exact  exact SNR  socp SNR  steps  iterations"
    );
    for n in SIZES {
        let (relays, base_noise) = instance(n);
        let e = comms::solve(&relays, base_noise, &exact()).unwrap();
        let s = comms::solve(&relays, base_noise, &socp()).unwrap();
        let t_exact = median(2001, || {
            black_box(comms::solve(black_box(&relays), base_noise, &exact()).unwrap());
        });
        let t_socp = median(11, || {
            black_box(comms::solve(black_box(&relays), base_noise, &socp()).unwrap());
        });
        println!(
            "{n:>4}  {t_exact:>14.2?}  {t_socp:>13.2?}  {:>10.0}  {:>9.6}  {:>8.6}  {:>5}  {:>10}",
            t_socp.as_secs_f64() / t_exact.as_secs_f64(),
            e.snr,
            s.snr,
            s.bisection_steps,
            s.solver_iterations
        );
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
