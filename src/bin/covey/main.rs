//! The `covey` command line: parse arguments ([`args`]), call the library through one module per
//! command family, map errors to exit codes (0 success, 2 bad input, 1 anything else).

mod args;
mod json;
#[cfg(feature = "render")]
mod render;
mod rounds;
mod run;
mod scenario;
mod study;

use args::{Cli, Command};
use clap::Parser as _;
use covey::scenario::Scenario;
use std::process::ExitCode;

/// An error that is the input's fault: exit code 2.
#[derive(Debug)]
pub struct BadInput(pub String);

impl std::fmt::Display for BadInput {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for BadInput {}

/// Loads scenario `name` (`paper` for the embedded one); a bad scenario is bad input.
pub fn load_scenario(name: &str) -> anyhow::Result<Scenario> {
    covey::scenario::resolve(name).map_err(|e| BadInput(e.to_string()).into())
}

fn dispatch(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        None => run::default_mission(),
        Some(Command::Run(a)) => run::run(a),
        Some(Command::Scenario { defaults, action }) => scenario::run(defaults, action),
        Some(Command::Rounds(a)) => rounds::run(a),
        Some(Command::Solve { file }) => json::solve(&file),
        Some(Command::Beamform { file }) => json::beamform(&file),
        Some(Command::Study(c)) => study::run(c),
        #[cfg(feature = "render")]
        Some(Command::Render(a)) => render::render(*a),
        #[cfg(feature = "window")]
        Some(Command::View(a)) => render::view(*a),
    }
}

fn main() -> ExitCode {
    match dispatch(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            if e.downcast_ref::<BadInput>().is_some() {
                ExitCode::from(2)
            } else {
                ExitCode::FAILURE
            }
        }
    }
}
