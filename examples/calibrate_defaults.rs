//! The measurement behind covey's calibrated defaults (MODEL.md §3c, §4, §10; docs/readings.md;
//! docs/scenarios.md "What the defaults do"): flies the scenarios a first-time author writes
//! from the README's example (`covey::study::authored`: no `[game]`, `[comms]`, `[mission]` or
//! `[physics]` section) for 900 s under candidate settings and prints, per candidate and set,
//! how many targets were completed, why the others were not, the efficiency factor of the
//! completed tasks, how much of the fleet the largest coalitions held, and the collisions
//! between two UAVs with no task.
//!
//! ```sh
//! cargo run --release --example calibrate_defaults                 # seeds 1..=20, both sets
//! cargo run --release --example calibrate_defaults -- 40 large     # seeds 1..=40, the large set
//! cargo run --release --example calibrate_defaults -- 12 small game.alpha5=0.05 game.method=merge-split
//! ```
//!
//! The sets: `small` is issue 26's (`authored`: 3–42 UAVs, two to six targets), `large` issue
//! 42's harder one (`authored_large`: 50–300 UAVs, three to ten targets needing every type,
//! one of them several UAVs' worth). A candidate is a list of `key=value` overrides
//! (`Scenario::with_settings`, the keys of `covey study sweep --set`) on top of the defaults;
//! the first row, with none, is the defaults as shipped. Extra arguments after the set are one
//! candidate of their own, flown alone.

use covey::mission::{EventLog, Mission, MissionEvent, Outcome, RunOptions};
use covey::scenario::{self, ScenarioFile};
use covey::study::authored::{authored, authored_large};
use rayon::prelude::*;

/// The candidates: overrides of the defaults.
const CANDIDATES: &[&[&str]] = &[
    &[],
    // Before issue 42: merge-and-split as printed, no collision cost.
    &["game.method=\"merge-split\"", "game.alpha5=0.0"],
    &["game.method=\"merge-split\""],
    &["game.alpha5=0.0"],
    &["game.alpha5=0.02"],
    &["game.alpha5=0.05"],
    &["game.alpha5=0.2"],
    // The request-response baseline: nearest bidders until covered, then every drop that keeps
    // coverage (what a coverage-first method reaches in E.F.).
    &["game.method=\"closest-prune\""],
];

/// What one run gave.
#[derive(Default)]
struct Tally {
    /// Completed, never detected, infeasible, abandoned, in progress.
    outcomes: [u32; 5],
    /// Of the infeasible: "the method found none".
    found_none: u32,
    /// Targets not completed without a reason.
    unexplained: u32,
    /// E.F. of each completed task.
    efficiency: Vec<f64>,
    /// Executed coalitions in fleets of ten or more, and those holding more than half of it.
    executed: u32,
    over_half: u32,
    /// The largest share of its fleet an executed coalition held.
    largest_share: f64,
    /// Collisions between two UAVs that had no task.
    taskless_collisions: u32,
    /// All UAV–UAV collisions.
    collisions: u32,
}

fn fly(f: ScenarioFile, overrides: &[&str]) -> Tally {
    let s = scenario::from_file(f, "authored").unwrap_or_else(|e| panic!("{e}"));
    let settings: Vec<(String, toml::Value)> = overrides
        .iter()
        .map(|kv| {
            let (k, v) = kv.split_once('=').expect("key=value");
            let v: toml::Table = toml::from_str(&format!("v = {v}")).expect("a TOML value");
            (k.to_string(), v["v"].clone())
        })
        .collect();
    let s = s.with_settings(&settings).unwrap_or_else(|e| panic!("{e}"));
    let fleet = s.fleet().len();
    let mut m = Mission::new(&s, RunOptions::default(), EventLog::in_memory());
    m.run(Some(900.0), |_| {}).unwrap_or_else(|e| panic!("{e}"));
    let mut t = Tally::default();
    for o in m.target_outcomes() {
        t.outcomes[match o.outcome {
            Outcome::Completed => 0,
            Outcome::NeverDetected => 1,
            Outcome::Infeasible => 2,
            Outcome::Abandoned => 3,
            Outcome::InProgress => 4,
        }] += 1;
        let reason = o.reason.unwrap_or_default();
        if o.outcome != Outcome::Completed && std::env::var_os("COVEY_CALIBRATE_VERBOSE").is_some()
        {
            eprintln!(
                "{}: target {} {}: {reason}",
                s.name(),
                o.id,
                o.outcome.name()
            );
        }
        if o.outcome != Outcome::Completed && reason.is_empty() {
            t.unexplained += 1;
        }
        if reason.contains("the method found none") {
            t.found_none += 1;
        }
    }
    for r in m.records() {
        if r.completed {
            t.efficiency.push(r.efficiency_factor);
        }
        if fleet >= 10 {
            t.executed += 1;
            let share = r.members.len() as f64 / fleet as f64;
            t.largest_share = t.largest_share.max(share);
            if 2 * r.members.len() > fleet {
                t.over_half += 1;
            }
        }
    }
    let verbose = std::env::var_os("COVEY_CALIBRATE_VERBOSE").is_some();
    for (at, e) in m.log().kept() {
        if let MissionEvent::Collision {
            uav,
            other,
            task,
            other_task,
            impact,
            ..
        } = e
        {
            t.collisions += 1;
            if task.is_none() && other_task.is_none() {
                t.taskless_collisions += 1;
                if verbose {
                    eprintln!(
                        "{}: {at:.1} s: {uav} and {other} (no task) at {:?}, {:?} m/s",
                        s.name(),
                        impact.point_m.map(|p| p.map(|x| x.round())),
                        impact.relative_speed_mps
                    );
                }
            }
        }
    }
    t
}

fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let i = ((sorted.len() - 1) as f64 * q).round() as usize;
    sorted[i]
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let seeds: u64 = args
        .first()
        .map_or(20, |s| s.parse().expect("the number of seeds"));
    let sets: Vec<&str> = match args.get(1).map(String::as_str) {
        None | Some("both") => vec!["small", "large"],
        Some(s @ ("small" | "large")) => vec![s],
        Some(other) => panic!("the set is small, large or both, not {other}"),
    };
    let own: Vec<&str> = args.iter().skip(2).map(String::as_str).collect();
    let candidates: Vec<&[&str]> = if own.is_empty() {
        CANDIDATES.to_vec()
    } else {
        vec![&own[..]]
    };
    println!(
        "authored scenarios, seeds 1..={seeds}, 900 s each, defaults plus the overrides shown"
    );
    println!(
        "{:<46} | {:>5} | {:>7} | {:>6} | {:>6} | {:>6} | {:>5} | {:>5} | {:>5} | {:>5} | {:>8} | {:>8} | {:>6} | {:>9}",
        "candidate (set: overrides)",
        "tgts",
        "compl.",
        "share",
        "unseen",
        "infeas",
        "none",
        "aband",
        "open",
        "E.F.50",
        "E.F.95",
        ">half",
        "largest",
        "coll. (no task)"
    );
    for set in &sets {
        for c in &candidates {
            let runs: Vec<Tally> = (1..=seeds)
                .into_par_iter()
                .map(|seed| {
                    let f = if *set == "small" {
                        authored(seed)
                    } else {
                        authored_large(seed)
                    };
                    fly(f, c)
                })
                .collect();
            let mut n = [0u32; 5];
            let mut ef = Vec::new();
            let (mut none, mut over, mut executed, mut largest) = (0, 0, 0, 0.0f64);
            let (mut coll, mut taskless, mut unexplained) = (0, 0, 0);
            for r in &runs {
                for (sum, &k) in n.iter_mut().zip(&r.outcomes) {
                    *sum += k;
                }
                ef.extend_from_slice(&r.efficiency);
                none += r.found_none;
                over += r.over_half;
                executed += r.executed;
                largest = largest.max(r.largest_share);
                coll += r.collisions;
                taskless += r.taskless_collisions;
                unexplained += r.unexplained;
            }
            ef.sort_by(f64::total_cmp);
            let total: u32 = n.iter().sum();
            let name = format!(
                "{set}: {}",
                if c.is_empty() {
                    "(the defaults)".to_string()
                } else {
                    c.join(" ")
                }
            );
            println!(
                "{:<46} | {:>5} | {:>7} | {:>5.1}% | {:>6} | {:>6} | {:>5} | {:>5} | {:>5} | {:>6.2} | {:>8.2} | {:>3}/{:<4} | {:>5.0}% | {:>4} ({})",
                name,
                total,
                n[0],
                100.0 * f64::from(n[0]) / f64::from(total.max(1)),
                n[1],
                n[2],
                none,
                n[3],
                n[4],
                quantile(&ef, 0.5),
                quantile(&ef, 0.95),
                over,
                executed,
                100.0 * largest,
                coll,
                taskless
            );
            if unexplained > 0 {
                println!("  {unexplained} targets not completed without a reason");
            }
        }
    }
}
