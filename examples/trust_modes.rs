//! The measurement behind `game.trust`'s default (MODEL.md §7c, README "Trust"): the paper
//! fleet in rounds mode, seeds 1–10, 30 rounds (600 tasks), with `paper.toml`'s trust lines
//! removed so that the defaults speak; U5 and U6 withhold `q`. Prints completed tasks per trust
//! mode, for the fleet without U5 and U6, and for an all-cooperative fleet.
//!
//! `cargo run --release --example trust_modes`

use covey::game::{Method, TrustMode};
use covey::rounds;
use covey::scenario::{self, BehaviourName, Scenario, ScenarioFile};

const MODES: [TrustMode; 3] = [TrustMode::Off, TrustMode::Filter, TrustMode::Expect];

fn completed(s: &Scenario) -> u32 {
    let r = rounds::run(s, 30, &[Method::MergeSplit]).expect("rounds run");
    r.completed(Method::MergeSplit) as u32
}

fn main() {
    let text: String = scenario::PAPER_SCENARIO
        .lines()
        .filter(|l| !l.starts_with("trust"))
        .map(|l| format!("{l}\n"))
        .collect();
    let base = scenario::parse(&text, "paper.toml without its trust lines").expect("paper");
    // U5 and U6 are the file's one selfish `[[uav]]` entry.
    let selfish = |u: &scenario::UavSpec| u.behaviour == BehaviourName::Selfish;
    let total = |edit: &dyn Fn(&mut ScenarioFile)| -> u32 {
        (1..=10)
            .map(|seed| {
                let s = base.edited(|f| {
                    f.scenario.seed = seed;
                    edit(f);
                });
                completed(&s.expect("edited scenario"))
            })
            .sum()
    };
    println!("| q | off | filter | expect | without U5, U6 |");
    println!("|---:|---:|---:|---:|---:|");
    let without = total(&|f| f.uav.retain(|u| !selfish(u)));
    for q in [0.1, 0.25, 0.5, 0.75, 1.0] {
        let by_mode: Vec<u32> = MODES
            .iter()
            .map(|&mode| {
                total(&|f| {
                    f.game.trust = mode;
                    for u in f.uav.iter_mut().filter(|u| selfish(u)) {
                        u.withholding = Some(q);
                    }
                })
            })
            .collect();
        println!(
            "| {q} | {} | {} | {} | {without} |",
            by_mode[0], by_mode[1], by_mode[2]
        );
    }
    let coop: Vec<u32> = MODES
        .iter()
        .map(|&mode| {
            total(&|f| {
                f.game.trust = mode;
                for u in &mut f.uav {
                    u.behaviour = BehaviourName::Cooperative;
                    u.withholding = None;
                }
            })
        })
        .collect();
    println!(
        "| all cooperative | {} | {} | {} | |",
        coop[0], coop[1], coop[2]
    );
}
