//! `covey rerun DIR/run.json --out NEW`: repeat a `run`, `rounds`, `render --out-dir` or study
//! from its provenance file alone. The scenario is the one recorded (checked against its
//! SHA-256), a study's settings are the ones recorded, so the same covey version writes the
//! same bytes.

use crate::args::{FolderFlags, RerunArgs};
use crate::rounds::{play, RoundsPlan};
use crate::run::{fly, resolve, MissionArgs};
use crate::BadInput;
use covey::runs::Request;
use covey::scenario::provenance::{Invocation, RunRecord, COVEY_VERSION};
use covey::scenario::Overrides;

/// `covey rerun`.
pub fn run(a: RerunArgs) -> anyhow::Result<()> {
    let FolderFlags { out, quiet } = a.output;
    let name = a.file.display().to_string();
    crate::refuse_output_over_input(&name, &out, "--out")?;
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
    let bad = |e: covey::scenario::provenance::ProvenanceError| BadInput(e.to_string());
    // The recorded method applied to the recorded scenario: a run.json of covey 0.x before
    // issue 45 kept `--method` beside an unedited scenario.
    let request = || {
        let method = record.method(&name).map_err(bad)?;
        resolve(
            record.scenario(&name).map_err(bad)?,
            &Overrides::method(method),
        )
    };
    let given = |key: &str| format!("{name}: invocation.{key}");
    match &record.invocation {
        Invocation::Study { study } => {
            let config: covey::study::StudyConfig = serde_json::from_value(study.clone())
                .map_err(|e| BadInput(format!("{name}: invocation.study: {e}")))?;
            let common = crate::args::Common {
                output: FolderFlags { out, quiet },
                shard: None,
                threads: None,
                seed: None,
            };
            crate::study::exec(config, &common)
        }
        &Invocation::Run {
            until_s,
            trajectories,
        } => fly(MissionArgs {
            request: request()?
                .until(until_s, &given("until_s"))
                .map_err(crate::run::bad)?,
            out,
            trajectories,
            bench: false,
            bench_naive_s: 0.0,
            quiet,
        }),
        Invocation::Rounds { rounds, compare } => play(RoundsPlan {
            request: request()?
                .rounds(*rounds, &compare.0, &given("rounds"))
                .map_err(crate::run::bad)?,
            out,
            quiet,
        }),
        Invocation::Render { render_argv, .. } => render(render_argv, request()?, out, &name),
    }
}

/// A frames folder again: its command line parsed anew, the recorded scenario in place of the
/// one it names, the frames into `out`.
#[cfg(feature = "render")]
fn render(
    argv: &[String],
    request: Request,
    out: std::path::PathBuf,
    name: &str,
) -> anyhow::Result<()> {
    use clap::Parser as _;
    let cli = crate::args::Cli::try_parse_from(argv).map_err(|e| {
        BadInput(format!(
            "{name}: render_argv is not a covey command line: {e}"
        ))
    })?;
    let Some(crate::args::Command::Render(mut r)) = cli.command else {
        return Err(BadInput(format!(
            "{name}: render_argv is not a `covey render` command line"
        ))
        .into());
    };
    r.out_dir = Some(out);
    let rerun = crate::frames::Rerun {
        scenario: request.scenario().clone(),
        render_argv: argv.to_vec(),
    };
    crate::render::render(*r, Some(rerun))
}

/// A frames folder needs the renderer.
#[cfg(not(feature = "render"))]
fn render(
    _argv: &[String],
    _request: Request,
    _out: std::path::PathBuf,
    name: &str,
) -> anyhow::Result<()> {
    Err(BadInput(format!(
        "{name} records a `covey render`, and this covey was built without the `render` feature"
    ))
    .into())
}
