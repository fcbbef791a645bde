//! `covey run` and plain `covey`: fly a physics mission and write its outputs, or time it
//! (`--bench`).

use crate::args::{RunArgs, Switch};
use crate::interrupt::Stop;
use crate::{load_scenario, BadInput};
use covey::mission;
use covey::runs::{self, Request, RequestError, RunOutput};
use covey::scenario::provenance::Invocation;
use covey::scenario::{Overrides, Scenario};
use std::path::{Path, PathBuf};

/// What a mission run was asked for: the resolved request and what to do with it.
pub struct MissionArgs {
    /// The scenario with its overrides, the end time and threads, checked.
    pub request: Request,
    pub out: PathBuf,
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
    let request = resolve(load_scenario("paper")?, &Overrides::default())?;
    let s = request.scenario();
    fly(MissionArgs {
        out: default_out(s, "run"),
        trajectories: trajectories(s, Switch::Auto),
        request,
        bench: false,
        bench_naive_s: 0.0,
        quiet: false,
    })
}

/// The request of `scenario` with `overrides` applied; a refused override is bad input.
pub fn resolve(scenario: Scenario, overrides: &Overrides) -> anyhow::Result<Request> {
    Request::new(scenario, overrides).map_err(bad)
}

/// A refused request is bad input.
pub fn bad(e: RequestError) -> anyhow::Error {
    BadInput(e.to_string()).into()
}

/// Whether `--trajectories switch` writes trajectories.csv for `s`.
fn trajectories(s: &Scenario, switch: Switch) -> bool {
    switch.is_on(s.fleet().len() <= mission::TRAJECTORIES_AUTO_MAX_UAVS)
}

/// `covey run`.
pub fn run(a: RunArgs) -> anyhow::Result<()> {
    let request = resolve(load_scenario(&a.scenario)?, &a.overrides())?
        .until(a.until.until, "--until")
        .and_then(|r| r.threads(a.threads, "--threads"))
        .map_err(bad)?;
    let s = request.scenario();
    let out = a.output.out.unwrap_or_else(|| default_out(s, "run"));
    crate::refuse_output_over_input(&a.scenario, &out, "--out")?;
    fly(MissionArgs {
        trajectories: trajectories(s, a.trajectories),
        request,
        out,
        bench: a.bench,
        bench_naive_s: a.bench_naive,
        quiet: a.output.quiet,
    })
}

/// Flies the request of `a` and writes its folder (or times it, `--bench`).
pub fn fly(a: MissionArgs) -> anyhow::Result<()> {
    let r = &a.request;
    if a.bench {
        let report = runs::bench(r, r.until_s().unwrap_or(60.0), a.bench_naive_s)?;
        out!("{}", report.text(r.scenario(), r.options().threads.count()))?;
        return Ok(());
    }
    let record = r.record(
        Invocation::Run {
            until_s: r.until_s(),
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
    let (summary, written) = runs::run_to_dir(r, output, || stop.asked())?;
    out!("{}", summary.text())?;
    outln!("wrote {written}")?;
    if summary.ended == Some(mission::EndReason::Interrupted) {
        stop.check(|| {
            format!(
                "stopped at t = {:.3} s; {} holds the complete run up to then, marked \"ended\": \"interrupted\"",
                summary.sim_time_s,
                written.dir.display()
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
