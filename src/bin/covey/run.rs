//! `covey run` and plain `covey`: fly a physics mission and write its outputs, or time it
//! (`--bench`).

use crate::args::{RunArgs, Switch};
use crate::interrupt::Stop;
use crate::{load_scenario, BadInput};
use covey::io::Contents;
use covey::mission::{self, RunOptions};
use covey::runs::{self, RunOutput};
use covey::scenario::provenance::{Invocation, RunRecord};
use covey::scenario::Scenario;
use std::path::{Path, PathBuf};

/// What a mission run was asked for, after the scenario overrides are applied.
pub struct MissionArgs {
    pub until: Option<f64>,
    /// Where `until` was given, for its error (`--until`, or a run.json's `invocation.until_s`).
    pub until_given_as: String,
    pub out: PathBuf,
    pub options: RunOptions,
    pub trajectories: bool,
    pub bench: bool,
    /// With `bench`: simulated seconds of the naive bare-Rapier loop (0: none).
    pub bench_naive_s: f64,
    pub quiet: bool,
}

/// The default output folder of `command` for scenario `s`: `out/<scenario name>/<command>`,
/// the one convention of every command that writes a folder.
pub fn default_out(s: &Scenario, command: &str) -> PathBuf {
    Path::new("out").join(slug(s.name())).join(command)
}

/// The command line as given, program name first (`run.json`'s `argv`).
pub fn argv() -> Vec<String> {
    std::env::args_os()
        .map(|a| a.to_string_lossy().into_owned())
        .collect()
}

/// Plain `covey`: the embedded paper scenario flown as a physics mission into out/paper/run.
pub fn default_mission() -> anyhow::Result<()> {
    let s = load_scenario("paper")?;
    let trajectories = trajectories(&s, Switch::Auto);
    fly(
        &s,
        MissionArgs {
            until: None,
            until_given_as: "--until".into(),
            out: default_out(&s, "run"),
            options: RunOptions::default(),
            trajectories,
            bench: false,
            bench_naive_s: 0.0,
            quiet: false,
        },
    )
}

/// Whether `--trajectories switch` writes trajectories.csv for `s`.
fn trajectories(s: &Scenario, switch: Switch) -> bool {
    switch.is_on(s.fleet().len() <= mission::TRAJECTORIES_AUTO_MAX_UAVS)
}

/// `covey run`.
pub fn run(a: RunArgs) -> anyhow::Result<()> {
    let mut s = a.game.apply(load_scenario(&a.scenario)?)?;
    if a.approach.is_some()
        || a.collisions.is_some()
        || a.model.is_some()
        || a.airframe.is_some()
        || a.avoidance.is_some()
        || a.level_of_detail.is_some()
    {
        s = s
            .edited(|f| {
                if let Some(approach) = a.approach {
                    f.mission.approach = approach;
                }
                if let Some(c) = a.collisions {
                    f.mission.collisions = c;
                }
                if let Some(m) = a.model {
                    f.physics.model = m;
                }
                if let Some(af) = a.airframe {
                    f.physics.airframe = af;
                }
                if let Some(v) = a.avoidance {
                    f.mission.avoidance = v;
                }
                if let Some(l) = a.level_of_detail {
                    f.physics.level_of_detail = l;
                }
            })
            .map_err(|e| BadInput(e.to_string()))?;
    }
    let out = a.out.unwrap_or_else(|| default_out(&s, "run"));
    crate::refuse_output_over_input(&a.scenario, &out, "--out")?;
    let trajectories = trajectories(&s, a.trajectories);
    fly(
        &s,
        MissionArgs {
            until: a.until,
            until_given_as: "--until".into(),
            out,
            options: RunOptions {
                method: Some(a.game.method(&s)),
                threads: a.threads,
            },
            trajectories,
            bench: a.bench,
            bench_naive_s: a.bench_naive,
            quiet: a.quiet,
        },
    )
}

/// Flies `s` as `a` asks and writes its folder (or times it, `--bench`).
pub fn fly(s: &Scenario, a: MissionArgs) -> anyhow::Result<()> {
    if let Some(u) = a.until {
        covey::scenario::limits::check_until(u, s.physics().dt_s)
            .map_err(|e| BadInput(format!("{}: {e}", a.until_given_as)))?;
    }
    crate::check_threads(a.options.threads)?;
    if a.bench {
        let report = runs::bench(s, a.options, a.until.unwrap_or(60.0), a.bench_naive_s)?;
        out!("{}", report.text(s, a.options.threads))?;
        return Ok(());
    }
    let record = RunRecord::new(
        s,
        a.options.method.unwrap_or(s.game().method),
        Invocation::Run {
            until_s: a.until,
            trajectories: a.trajectories,
        },
        argv(),
    );
    let stop = Stop::catch()?;
    let output = RunOutput {
        dir: &a.out,
        record: &record,
        trajectories: a.trajectories,
        show_progress: !a.quiet,
    };
    let summary = runs::run_to_dir(s, a.options, a.until, output, || stop.asked())?;
    out!("{}", summary.text())?;
    outln!("wrote {}", written(&a.out, runs::RUN_FILES, a.trajectories))?;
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

/// `DIR/{a, b, …}`: the files an output folder got (trajectories.csv only when written).
pub fn written(dir: &Path, files: Contents, trajectories: bool) -> String {
    let Contents::Files(names) = files else {
        return dir.display().to_string();
    };
    let names: Vec<&str> = names
        .iter()
        .copied()
        .filter(|n| trajectories || *n != "trajectories.csv")
        .collect();
    format!("{}/{{{}}}", dir.display(), names.join(", "))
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
