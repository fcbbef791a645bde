//! `covey rerun DIR/run.json --out NEW`: repeat a `run`, `rounds`, `render --out-dir` or study
//! from its provenance file alone. The scenario is the one recorded (checked against its
//! SHA-256), a study's settings are the ones recorded, so the same covey version writes the
//! same bytes.

use crate::args::RerunArgs;
use crate::rounds::{play, RoundsPlan};
use crate::run::{fly, MissionArgs};
use crate::BadInput;
use covey::mission::RunOptions;
use covey::scenario::provenance::{Invocation, RunRecord, COVEY_VERSION};

/// `covey rerun`.
pub fn run(a: RerunArgs) -> anyhow::Result<()> {
    let name = a.file.display().to_string();
    crate::refuse_output_over_input(&name, &a.out, "--out")?;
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
    let scenario = || record.scenario(&name).map_err(bad);
    let method = || record.method(&name).map_err(bad);
    match &record.invocation {
        Invocation::Study { study } => {
            let config: covey::study::StudyConfig = serde_json::from_value(study.clone())
                .map_err(|e| BadInput(format!("{name}: invocation.study: {e}")))?;
            crate::study::exec(
                config,
                &crate::args::Common {
                    out: a.out,
                    shard: None,
                    threads: None,
                    seed: None,
                    quiet: a.quiet,
                },
            )
        }
        &Invocation::Run {
            until_s,
            trajectories,
        } => fly(
            &scenario()?,
            MissionArgs {
                until: until_s,
                until_given_as: format!("{name}: invocation.until_s"),
                out: a.out,
                options: RunOptions {
                    method: Some(method()?),
                    threads: 1,
                },
                trajectories,
                bench: false,
                bench_naive_s: 0.0,
                quiet: a.quiet,
            },
        ),
        Invocation::Rounds { rounds, compare } => play(
            &scenario()?,
            RoundsPlan {
                rounds: *rounds,
                rounds_given_as: format!("{name}: invocation.rounds"),
                method: method()?,
                compare: compare.0.clone(),
                out: a.out,
                quiet: a.quiet,
            },
        ),
        Invocation::Render { render_argv, .. } => render(render_argv, scenario()?, a.out, &name),
    }
}

/// A frames folder again: its command line parsed anew, the recorded scenario in place of the
/// one it names, the frames into `out`.
#[cfg(feature = "render")]
fn render(
    argv: &[String],
    s: covey::scenario::Scenario,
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
        scenario: s,
        render_argv: argv.to_vec(),
    };
    crate::render::render(*r, Some(rerun))
}

/// A frames folder needs the renderer.
#[cfg(not(feature = "render"))]
fn render(
    _argv: &[String],
    _s: covey::scenario::Scenario,
    _out: std::path::PathBuf,
    name: &str,
) -> anyhow::Result<()> {
    Err(BadInput(format!(
        "{name} records a `covey render`, and this covey was built without the `render` feature"
    ))
    .into())
}
