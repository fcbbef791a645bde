//! `covey scenario`: print the annotated defaults, or check a scenario file (its warnings on
//! standard error, the exit code 0 all the same).

use crate::args::ScenarioAction;
use crate::{load_scenario, BadInput};

/// `covey scenario --defaults` or `covey scenario check FILE`.
pub fn run(defaults: bool, action: Option<ScenarioAction>) -> anyhow::Result<()> {
    match (defaults, action) {
        (true, None) => {
            out!("{}", covey::scenario::DEFAULTS_SCENARIO)?;
            Ok(())
        }
        (false, Some(ScenarioAction::Check { file })) => {
            let s = load_scenario(&file.display().to_string())?;
            let warnings = match s.warnings().len() {
                0 => String::new(),
                1 => ", 1 warning".into(),
                n => format!(", {n} warnings"),
            };
            outln!(
                "{}: ok — scenario `{}`, {} resource types, {} UAVs, {} targets{}{warnings}",
                file.display(),
                s.name(),
                s.resources().len(),
                s.fleet().len(),
                s.targets().len(),
                obstacles(&s)
            )?;
            Ok(())
        }
        (false, Some(ScenarioAction::List)) => {
            let width = covey::scenario::EMBEDDED
                .iter()
                .map(|e| e.name.len())
                .max()
                .unwrap_or(0);
            for e in covey::scenario::EMBEDDED {
                let s = load_scenario(e.name)?;
                outln!(
                    "{:width$}  {}  ({}; {} UAVs, {} targets{})",
                    e.name,
                    s.file().scenario.description,
                    e.file,
                    s.fleet().len(),
                    s.targets().len(),
                    obstacles(&s)
                )?;
            }
            Ok(())
        }
        _ => Err(BadInput(
            "use `covey scenario --defaults`, `covey scenario check FILE` or `covey scenario list`"
                .into(),
        )
        .into()),
    }
}

/// `", N obstacles (tallest M m)"` for a world with obstacles, else nothing.
fn obstacles(s: &covey::scenario::Scenario) -> String {
    let o = s.obstacles();
    match o.len() {
        0 => String::new(),
        n => format!(", {n} obstacles (tallest {:.0} m)", o.tallest_m()),
    }
}
