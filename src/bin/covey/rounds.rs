//! `covey rounds`: the paper's operation rounds without physics, their tables and summary.

use crate::args::RoundsArgs;
use crate::interrupt::Stop;
use crate::load_scenario;
use crate::run::{argv, bad, default_out, resolve};
use covey::rounds::{self, RoundsResult};
use covey::runs::{self, Request};
use covey::scenario::provenance::{Compared, Invocation};
use std::path::PathBuf;

/// What a rounds run was asked for: the resolved request (rounds and methods checked) and
/// where it goes.
pub struct RoundsPlan {
    pub request: Request,
    pub out: PathBuf,
    pub quiet: bool,
}

/// `covey rounds`.
pub fn run(a: RoundsArgs) -> anyhow::Result<()> {
    let request = resolve(load_scenario(&a.scenario)?, &a.game.overrides())?
        .rounds(a.rounds, &a.compare, "--rounds")
        .map_err(bad)?;
    let out = a
        .output
        .out
        .unwrap_or_else(|| default_out(request.scenario(), "rounds"));
    crate::refuse_output_over_input(&a.scenario, &out, "--out")?;
    play(RoundsPlan {
        request,
        out,
        quiet: a.output.quiet,
    })
}

/// Plays the request of `a` and writes its folder.
pub fn play(a: RoundsPlan) -> anyhow::Result<()> {
    let (s, rounds) = (a.request.scenario(), a.request.rounds_count());
    let methods = a.request.methods();
    let mut record = a.request.record(
        Invocation::Rounds {
            rounds,
            compare: Compared(a.request.compared().to_vec()),
        },
        argv(),
    );
    let stop = Stop::catch()?;
    let result: RoundsResult = rounds::run_until_stopped(s, rounds, &methods, || stop.asked())?;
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
    if played < rounds {
        let per: Vec<String> = methods
            .iter()
            .map(|&m| format!("{m} {} of {rounds}", result.rounds_played(m)))
            .collect();
        record.interrupted = Some(format!("rounds played, each complete: {}", per.join(", ")));
    }
    let written = runs::rounds_to_dir(&result, &a.out, &record)?;
    out!("{}", result.summary_text(s, played, &methods))?;
    outln!("wrote {written}")?;
    if played < rounds {
        stop.check(|| {
            let per: Vec<String> = methods
                .iter()
                .map(|&m| format!("{m} {} of {rounds}", result.rounds_played(m)))
                .collect();
            format!(
                "{} holds the rounds played, each complete ({})",
                written.dir.display(),
                per.join(", ")
            )
        })?;
    }
    Ok(())
}
