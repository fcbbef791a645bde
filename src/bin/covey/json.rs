//! `covey solve` and `covey beamform`: one problem in as JSON, its answer out as JSON. A solver
//! failure on valid input exits 1; anything wrong with the input exits 2.

use crate::BadInput;
use std::path::Path;

/// Reads `file` (`-` for stdin) and names it for messages.
fn read_input(file: &Path) -> anyhow::Result<(String, String)> {
    let text = if file == Path::new("-") {
        covey::input::read_stdin()
    } else {
        covey::input::read_file(file)
    }
    .map_err(|e| BadInput(e.to_string()))?;
    let name = if file == Path::new("-") {
        "<stdin>".to_string()
    } else {
        file.display().to_string()
    };
    warn_deprecated(&text, &name);
    Ok((text, name))
}

/// Prints one warning per renamed key the input still uses to standard error.
fn warn_deprecated(text: &str, name: &str) {
    let mut err = std::io::stderr().lock();
    for w in covey::json::deprecations(text, name) {
        // A closed standard error loses the warning, never the command.
        let _ = std::io::Write::write_fmt(&mut err, format_args!("{w}\n"));
    }
}

/// `covey solve FILE [--bound]`.
pub fn solve(file: &Path, bound: Option<u64>) -> anyhow::Result<()> {
    let (text, name) = read_input(file)?;
    let out = covey::json::solve::solve_json_with(&text, &name, bound).map_err(|e| match e {
        covey::json::solve::SolveError::Game { .. } => anyhow::Error::from(e),
        other => BadInput(other.to_string()).into(),
    })?;
    outln!("{}", serde_json::to_string_pretty(&out)?)?;
    Ok(())
}

/// `covey beamform FILE` (`-` reads stdin, as `solve` does).
pub fn beamform(file: &Path) -> anyhow::Result<()> {
    use covey::json::beamform::BeamformInputError as E;
    let out = if file == Path::new("-") {
        let (text, _) = read_input(file)?;
        covey::json::beamform::run_json(&text).map_err(|e| E::InFile {
            path: "<stdin>".into(),
            source: Box::new(e),
        })
    } else {
        if let Ok(text) = covey::input::read_file(file) {
            warn_deprecated(&text, &file.display().to_string());
        }
        covey::json::beamform::run_file(file)
    };
    let out = out.map_err(|e| match &e {
        // A solver failure on valid input is not the input's fault: exit code 1.
        E::InFile { source, .. } if matches!(**source, E::Solve(_)) => anyhow::anyhow!("{e}"),
        _ => BadInput(e.to_string()).into(),
    })?;
    outln!("{}", out.trim_end())?;
    Ok(())
}
