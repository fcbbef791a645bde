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
                "{}: ok — scenario `{}`, {}, {}, {}{}{warnings}",
                file.display(),
                s.name(),
                counted(s.resources().len(), "resource type"),
                counted(s.fleet().len(), "UAV"),
                counted(s.targets().len(), "target"),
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
                    "{:width$}  {}  ({}; {}, {}{})",
                    e.name,
                    s.file().scenario.description,
                    e.file,
                    counted(s.fleet().len(), "UAV"),
                    counted(s.targets().len(), "target"),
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

/// `"1 target"`, `"3 targets"`.
fn counted(n: usize, noun: &str) -> String {
    if n == 1 {
        format!("1 {noun}")
    } else {
        format!("{n} {noun}s")
    }
}

/// `", N obstacles (tallest M m)"` for a world with obstacles, else nothing.
fn obstacles(s: &covey::scenario::Scenario) -> String {
    let o = s.obstacles();
    match o.len() {
        0 => String::new(),
        n => format!(
            ", {} (tallest {:.0} m)",
            counted(n, "obstacle"),
            o.tallest_m()
        ),
    }
}
