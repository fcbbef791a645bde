//! `covey rounds`: the paper's operation rounds without physics, their tables and summary.

use crate::args::RoundsArgs;
use crate::load_scenario;
use anyhow::Context as _;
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
    let result: RoundsResult = rounds::run(&s, a.rounds, &methods)?;
    if !a.quiet {
        for r in &result.coalitions {
            outln!("{}", rounds::format_table(r, &s.resources))?;
        }
    }
    result
        .write(&a.out)
        .with_context(|| format!("writing results to {}", a.out.display()))?;
    out!("{}", result.summary_text(&s, a.rounds, &methods))?;
    outln!(
        "wrote {} and {}",
        a.out.join("rounds.csv").display(),
        a.out.join("credits.csv").display()
    )?;
    Ok(())
}
