//! `covey run` and plain `covey`: fly a physics mission and write its outputs, or time it
//! (`--bench`).

use crate::args::RunArgs;
use crate::interrupt::Stop;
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
    let out = a
        .out
        .unwrap_or_else(|| Path::new("out").join(slug(&s.name)));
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
        covey::scenario::limits::check_run_length(u, s.physics.dt_s)
            .map_err(|e| BadInput(format!("--until: {e}")))?;
    }
    crate::check_threads(a.options.threads)?;
    if a.bench {
        let report = mission::bench(s, a.options, a.until.unwrap_or(60.0))?;
        out!("{}", report.text(s, a.options.threads))?;
        return Ok(());
    }
    let stop = Stop::catch()?;
    let summary = mission::run_to_dir(s, a.options, a.until, &a.out, !a.quiet, || stop.asked())?;
    if !a.quiet {
        out!("{}", summary.text())?;
        outln!(
            "wrote {}, {} and {}",
            a.out.join("events.jsonl").display(),
            a.out.join("timeseries.csv").display(),
            a.out.join("summary.json").display()
        )?;
    }
    if summary.ended == Some(mission::EndReason::Interrupted) {
        stop.check(|| {
            format!(
                "stopped at t = {:.3} s; {} holds the complete run up to then, marked \"ended\": \"interrupted\"",
                summary.sim_time_s,
                a.out.display()
            )
        })?;
    }
    Ok(())
}

/// The scenario name as one safe path component for `out/<name>`: ASCII letters, digits, `-`,
/// `_` and `.` kept, anything else (`/`, `\`, spaces, …) turned into `_`, leading dots dropped, so
/// `name = "../../x"` or an absolute path cannot write outside `out/` (issue 12, case 9).
fn slug(name: &str) -> String {
    let s: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.') {
                c
            } else {
                '_'
            }
        })
        .collect();
    let s = s.trim_start_matches('.');
    if s.is_empty() {
        "scenario".into()
    } else {
        s.into()
    }
}

#[cfg(test)]
mod tests {
    use super::slug;

    #[test]
    fn scenario_names_become_one_safe_path_component() {
        assert_eq!(slug("paper"), "paper");
        assert_eq!(slug("swarm-1k v2"), "swarm-1k_v2");
        assert_eq!(slug("../../../x"), "_.._.._x");
        assert_eq!(slug("/etc/passwd"), "_etc_passwd");
        assert_eq!(slug(".."), "scenario");
        assert_eq!(slug(""), "scenario");
    }
}
