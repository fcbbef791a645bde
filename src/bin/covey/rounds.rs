//! `covey rounds`: the paper's operation rounds without physics, their tables and summary.

use crate::args::RoundsArgs;
use crate::load_scenario;
use anyhow::Context as _;
use covey::game::Method;
use covey::rounds::{self, RoundsResult};
use covey::scenario::Scenario;

/// `covey rounds`.
pub fn run(a: RoundsArgs) -> anyhow::Result<()> {
    let mut s = load_scenario(&a.scenario)?;
    if let Some(seed) = a.seed {
        s = s.with_seed(seed);
    }
    let mut methods = vec![a.method];
    methods.extend(a.compare.filter(|c| *c != a.method));
    let result: RoundsResult = rounds::run(&s, a.rounds, &methods)?;
    if !a.quiet {
        for r in &result.coalitions {
            println!("{}", rounds::format_table(r, &s.resources));
        }
    }
    result
        .write(&a.out)
        .with_context(|| format!("writing results to {}", a.out.display()))?;
    print_summary(&s, a.rounds, &methods, &result);
    println!(
        "wrote {} and {}",
        a.out.join("rounds.csv").display(),
        a.out.join("credits.csv").display()
    );
    Ok(())
}

/// The summary after the tables: per method, coalitions formed, the mean E.F. and final credits.
fn print_summary(s: &Scenario, rounds: u32, methods: &[Method], result: &RoundsResult) {
    println!(
        "scenario `{}`, seed {}, {} operation rounds",
        s.name, s.seed, rounds
    );
    for &m in methods {
        let formed = result
            .coalitions
            .iter()
            .filter(|c| c.method == m && c.coalition.formed)
            .count();
        let total = result.coalitions.iter().filter(|c| c.method == m).count();
        let ef = result
            .mean_efficiency_factor(m)
            .map_or("n/a".to_string(), |e| format!("{e:.3}"));
        println!("  {m:<14} coalitions formed {formed}/{total}, mean E.F. {ef}");
        let credits = result.final_credits(m);
        let line: Vec<String> = s
            .fleet
            .iter()
            .map(|u| {
                let tag = if u.behaviour.is_selfish() { "*" } else { "" };
                format!(
                    "U{}{tag} {:.2}",
                    u.id,
                    credits.get(&u.id).copied().unwrap_or(0.0)
                )
            })
            .collect();
        println!(
            "  {:<14} final credits: {}   (* selfish)",
            "",
            line.join(", ")
        );
    }
}
