//! `covey rounds`: the paper's operation rounds without physics, their tables and summary.

use crate::args::RoundsArgs;
use crate::interrupt::Stop;
use crate::load_scenario;
use crate::run::{argv, default_out, written};
use covey::game::Method;
use covey::rounds::{self, RoundsResult, ROUNDS_FILES};
use covey::scenario::provenance::{Compared, Invocation, RunRecord};
use covey::scenario::Scenario;
use std::path::PathBuf;

/// What a rounds run was asked for, after the scenario overrides are applied.
pub struct RoundsPlan {
    pub rounds: u32,
    /// Where `rounds` was given, for its error (`--rounds`, or a run.json's `invocation.rounds`).
    pub rounds_given_as: String,
    pub method: Method,
    pub compare: Vec<Method>,
    pub out: PathBuf,
    pub quiet: bool,
}

/// `covey rounds`.
pub fn run(a: RoundsArgs) -> anyhow::Result<()> {
    let s = a.game.apply(load_scenario(&a.scenario)?)?;
    let out = a.out.unwrap_or_else(|| default_out(&s, "rounds"));
    crate::refuse_output_over_input(&a.scenario, &out, "--out")?;
    play(
        &s,
        RoundsPlan {
            rounds: a.rounds,
            rounds_given_as: "--rounds".into(),
            method: a.game.method(&s),
            compare: a.compare,
            out,
            quiet: a.quiet,
        },
    )
}

/// Plays `s` as `a` asks and writes its folder.
pub fn play(s: &Scenario, a: RoundsPlan) -> anyhow::Result<()> {
    let mut methods = vec![a.method];
    for &c in &a.compare {
        if !methods.contains(&c) {
            methods.push(c);
        }
    }
    // Issue 44, case 2: a million rounds held their rows until they aborted at 3.9 GB.
    covey::scenario::limits::check_round_rows(a.rounds, s.fleet().len(), methods.len())
        .map_err(|e| crate::BadInput(format!("{}: {e}", a.rounds_given_as)))?;
    let mut record = RunRecord::new(
        s,
        a.method,
        Invocation::Rounds {
            rounds: a.rounds,
            compare: Compared(a.compare.clone()),
        },
        argv(),
    );
    let stop = Stop::catch()?;
    let result: RoundsResult = rounds::run_until_stopped(s, a.rounds, &methods, || stop.asked())?;
    if !a.quiet {
        for r in &result.coalitions {
            outln!("{}", rounds::format_table(r, s.resources()))?;
        }
    }
    let played = methods
        .iter()
        .map(|&m| result.rounds_played(m))
        .min()
        .unwrap_or(0);
    if played < a.rounds {
        let per: Vec<String> = methods
            .iter()
            .map(|&m| format!("{m} {} of {}", result.rounds_played(m), a.rounds))
            .collect();
        record.interrupted = Some(format!("rounds played, each complete: {}", per.join(", ")));
    }
    result.write(&a.out, &record)?;
    out!("{}", result.summary_text(s, played, &methods))?;
    outln!("wrote {}", written(&a.out, ROUNDS_FILES, false))?;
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
