//! `covey rounds`: the paper's operation rounds without physics, their tables and summary.

use crate::args::RoundsArgs;
use crate::interrupt::Stop;
use crate::load_scenario;
use covey::rounds::{self, RoundsResult};

/// `covey rounds`.
pub fn run(a: RoundsArgs) -> anyhow::Result<()> {
    let mut s = load_scenario(&a.scenario)?;
    if let Some(seed) = a.seed {
        s = s.with_seed(seed);
    }
    if let Some(trust) = a.trust {
        s.game.trust = trust;
    }
    let mut methods = vec![a.method];
    methods.extend(a.compare.filter(|c| *c != a.method));
    let stop = Stop::catch()?;
    let result: RoundsResult = rounds::run_until_stopped(&s, a.rounds, &methods, || stop.asked())?;
    if !a.quiet {
        for r in &result.coalitions {
            outln!("{}", rounds::format_table(r, &s.resources))?;
        }
    }
    result.write(&a.out)?;
    let played = methods
        .iter()
        .map(|&m| result.rounds_played(m))
        .min()
        .unwrap_or(0);
    out!("{}", result.summary_text(&s, played, &methods))?;
    outln!(
        "wrote {} and {}",
        a.out.join("rounds.csv").display(),
        a.out.join("credits.csv").display()
    )?;
    if played < a.rounds {
        stop.check(|| {
            let per: Vec<String> = methods
                .iter()
                .map(|&m| format!("{m} {} of {}", result.rounds_played(m), a.rounds))
                .collect();
            format!(
                "{} holds the rounds played, each complete ({})",
                a.out.display(),
                per.join(", ")
            )
        })?;
    }
    Ok(())
}
