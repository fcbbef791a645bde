//! `covey rerun DIR/run.json --out NEW`: repeat a `run` or `rounds` from its provenance file
//! alone. The scenario is the one recorded (checked against its SHA-256), so the same covey
//! version writes the same bytes.

use crate::args::RerunArgs;
use crate::rounds::{play, RoundsPlan};
use crate::run::{fly, MissionArgs};
use crate::BadInput;
use covey::mission::RunOptions;
use covey::scenario::provenance::{Invocation, RunRecord, COVEY_VERSION};

/// `covey rerun`.
pub fn run(a: RerunArgs) -> anyhow::Result<()> {
    let name = a.file.display().to_string();
    let text = covey::input::read_file(&a.file).map_err(|e| BadInput(e.to_string()))?;
    let record = RunRecord::from_json(&text, &name).map_err(|e| BadInput(e.to_string()))?;
    if record.covey_version != COVEY_VERSION {
        // A closed standard error loses the warning, never the command.
        let _ = std::io::Write::write_fmt(
            &mut std::io::stderr().lock(),
            format_args!(
                "warning: {name} was written by covey {}, this is {COVEY_VERSION}: the outputs may differ\n",
                record.covey_version
            ),
        );
    }
    let s = record
        .scenario(&name)
        .map_err(|e| BadInput(e.to_string()))?;
    match record.invocation {
        Invocation::Run {
            until_s,
            trajectories,
        } => fly(
            &s,
            MissionArgs {
                until: until_s,
                out: a.out,
                options: RunOptions {
                    method: record.method,
                    threads: 1,
                },
                trajectories,
                bench: false,
                quiet: a.quiet,
            },
        ),
        Invocation::Rounds { rounds, compare } => play(
            &s,
            RoundsPlan {
                rounds,
                method: record.method,
                compare,
                out: a.out,
                quiet: a.quiet,
            },
        ),
    }
}
