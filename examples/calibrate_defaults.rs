//! The measurement behind covey's calibrated defaults (MODEL.md §10, docs/scenarios.md "What the defaults
//! do"): flies the scenarios a first-time author writes from the README's example
//! (`covey::study::authored`, no `[game]`, `[comms]`, `[mission]` or `[physics]` section) for
//! 900 s under candidate settings and prints, per candidate, how many targets were completed
//! and why the others were not.
//!
//! ```sh
//! cargo run --release --example calibrate_defaults            # seeds 1..=20, every candidate
//! cargo run --release --example calibrate_defaults -- 40      # seeds 1..=40
//! ```
//!
//! A candidate is a list of `key=value` overrides (`scenario::settings::set`) on top of the
//! defaults; the first row, with none, is the defaults as shipped.

use covey::mission::{EventLog, Mission, Outcome, RunOptions};
use covey::scenario::{self, ScenarioFile};
use covey::study::authored::authored;
use rayon::prelude::*;

/// The candidates: overrides of the defaults.
const CANDIDATES: &[&[(&str, &str)]] = &[
    &[],
    // The old defaults: a 50 m sphere, SNR threshold 1 (0 dB), κ = 1.
    &[
        ("sensing", "sphere50"),
        ("game.snr_threshold", "1.0"),
        ("game.kappa", "1.0"),
    ],
    &[("game.snr_threshold", "1.0"), ("game.kappa", "1.0")],
    &[("game.snr_threshold", "1.0")],
    &[("game.snr_threshold", "0.5")],
    &[("game.snr_threshold", "0.3")],
    &[("game.snr_threshold", "0.1")],
    &[("game.snr_threshold", "0.03")],
    &[("game.snr_threshold", "0.01")],
    &[("game.kappa", "1.0")],
    &[("game.kappa", "2.0")],
    &[("game.kappa", "3.0")],
    &[("game.kappa", "4.0")],
    &[
        ("field.altitude_min_m", "30.0"),
        ("field.altitude_max_m", "100.0"),
    ],
    &[
        ("field.altitude_min_m", "80.0"),
        ("field.altitude_max_m", "200.0"),
    ],
];

fn with(mut f: ScenarioFile, overrides: &[(&str, &str)]) -> ScenarioFile {
    for &(key, value) in overrides {
        if key == "sensing" {
            for u in &mut f.uav {
                u.sensing_radius_m = Some(50.0);
            }
            continue;
        }
        let v: f64 = value.parse().expect("a number");
        match key {
            "game.snr_threshold" => f.game.snr_threshold = v,
            "game.kappa" => f.game.kappa = v,
            "field.altitude_min_m" => f.field.altitude_min_m = v,
            "field.altitude_max_m" => f.field.altitude_max_m = v,
            _ => panic!("unknown key {key}"),
        }
    }
    f
}

/// Outcome counts: completed, never detected, infeasible, abandoned, in progress.
fn fly(f: ScenarioFile) -> [u32; 5] {
    let s = scenario::from_file(f, "authored").unwrap_or_else(|e| panic!("{e}"));
    let mut m = Mission::new(&s, RunOptions::default(), EventLog::discard());
    m.run(Some(900.0), |_| {}).unwrap_or_else(|e| panic!("{e}"));
    let mut n = [0u32; 5];
    for t in m.target_outcomes() {
        n[match t.outcome {
            Outcome::Completed => 0,
            Outcome::NeverDetected => 1,
            Outcome::Infeasible => 2,
            Outcome::Abandoned => 3,
            Outcome::InProgress => 4,
        }] += 1;
    }
    n
}

fn main() {
    let seeds: u64 = std::env::args()
        .nth(1)
        .map_or(20, |s| s.parse().expect("the number of seeds"));
    println!(
        "{} authored scenarios (seeds 1..={seeds}), 900 s each, merge-split",
        seeds
    );
    println!(
        "{:<62} | {:>7} | {:>9} | {:>8} | {:>10} | {:>9} | {:>9} | {:>11}",
        "candidate (overrides of the defaults)",
        "targets",
        "completed",
        "share",
        "never seen",
        "infeasib.",
        "abandoned",
        "in progress"
    );
    for c in CANDIDATES {
        let runs: Vec<[u32; 5]> = (1..=seeds)
            .into_par_iter()
            .map(|seed| fly(with(authored(seed), c)))
            .collect();
        let mut n = [0u32; 5];
        for r in &runs {
            for k in 0..5 {
                n[k] += r[k];
            }
        }
        let total: u32 = n.iter().sum();
        let name = if c.is_empty() {
            "(the defaults)".to_string()
        } else {
            c.iter()
                .map(|(k, v)| format!("{k}={v}"))
                .collect::<Vec<_>>()
                .join(" ")
        };
        println!(
            "{:<62} | {:>7} | {:>9} | {:>7.1}% | {:>10} | {:>9} | {:>9} | {:>11}",
            name,
            total,
            n[0],
            100.0 * f64::from(n[0]) / f64::from(total.max(1)),
            n[1],
            n[2],
            n[3],
            n[4]
        );
    }
}
