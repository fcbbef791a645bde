//! `covey run` and plain `covey`: fly a physics mission and write its outputs, or time it
//! (`--bench`).

use crate::args::RunArgs;
use crate::{load_scenario, BadInput};
use covey::mission::{self, RunOptions};
use covey::scenario::Scenario;
use std::path::{Path, PathBuf};

/// What a mission run was asked for, after the scenario overrides are applied.
struct MissionArgs {
    until: Option<f64>,
    out: PathBuf,
    options: RunOptions,
    bench: bool,
    quiet: bool,
}

/// Plain `covey`: the embedded paper scenario flown as a physics mission into out/paper.
pub fn default_mission() -> anyhow::Result<()> {
    let s = load_scenario("paper")?;
    fly(
        &s,
        MissionArgs {
            until: None,
            out: PathBuf::from("out/paper"),
            options: RunOptions::default(),
            bench: false,
            quiet: false,
        },
    )
}

/// `covey run`.
pub fn run(a: RunArgs) -> anyhow::Result<()> {
    let mut s = load_scenario(&a.scenario)?;
    if let Some(seed) = a.seed {
        s = s.with_seed(seed);
    }
    if let Some(trust) = a.trust {
        s.game.trust = trust;
    }
    if let Some(approach) = a.approach {
        s.mission.approach = approach;
    }
    if let Some(c) = a.collisions {
        s.mission.collisions = c;
    }
    let out = a.out.unwrap_or_else(|| Path::new("out").join(&s.name));
    fly(
        &s,
        MissionArgs {
            until: a.until,
            out,
            options: RunOptions {
                method: a.method,
                threads: a.threads,
            },
            bench: a.bench,
            quiet: a.quiet,
        },
    )
}

fn fly(s: &Scenario, a: MissionArgs) -> anyhow::Result<()> {
    if let Some(u) = a.until {
        if !(u.is_finite() && u > 0.0) {
            return Err(BadInput(format!("--until: expected seconds > 0, got {u}")).into());
        }
    }
    crate::check_threads(a.options.threads)?;
    if a.bench {
        let report = mission::bench(s, a.options, a.until.unwrap_or(60.0))?;
        out!("{}", report.text(s, a.options.threads))?;
        return Ok(());
    }
    let summary = mission::run_to_dir(s, a.options, a.until, &a.out, !a.quiet)?;
    if !a.quiet {
        out!("{}", summary.text())?;
        outln!(
            "wrote {}, {} and {}",
            a.out.join("events.jsonl").display(),
            a.out.join("timeseries.csv").display(),
            a.out.join("summary.json").display()
        )?;
    }
    Ok(())
}
