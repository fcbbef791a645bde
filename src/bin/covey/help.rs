//! The defaults of the study flags and of the game flags, in their `--help`. Those flags are
//! `Option`s (a sweep file, the study's own config or the scenario fills what is not given), so
//! clap cannot print a default for them; this adds `[default: …]` from the configs' `Default`,
//! the one place the values live.

use covey::study::collisions::CollisionsConfig;
use covey::study::optimality::OptimalityConfig;
use covey::study::scale::ScaleConfig;
use covey::study::selfish::SelfishConfig;
use std::fmt::Display;

/// `values` as the command line writes them: `2,4,6`.
fn list<T: Display>(values: &[T]) -> String {
    values
        .iter()
        .map(ToString::to_string)
        .collect::<Vec<_>>()
        .join(",")
}

/// Every `(study, flag id, default)` whose flag has no clap default.
fn defaults() -> Vec<(&'static str, &'static str, String)> {
    let c = CollisionsConfig::default();
    let o = OptimalityConfig::default();
    let b = covey::study::baselines::BaselinesConfig::default();
    let sc = ScaleConfig::default();
    let se = SelfishConfig::default();
    let mut rows = vec![
        ("collisions", "seed", c.seed.to_string()),
        ("collisions", "sizes", list(&c.sizes)),
        ("collisions", "approaches", list(&c.approaches)),
        ("collisions", "speeds", list(&c.speeds_mps)),
        ("collisions", "radii", list(&c.radii_m)),
        ("collisions", "replicates", c.replicates.to_string()),
        ("collisions", "duration", c.duration_s.to_string()),
        ("collisions", "alpha5", c.alpha5.to_string()),
        ("collisions", "models", list(&c.models)),
        ("collisions", "airframes", list(&c.airframes)),
        ("collisions", "avoidance", list(&c.avoidance)),
        ("collisions", "loss_above", c.loss_above_mps.to_string()),
        ("collisions", "world", list(c.worlds())),
        (
            "collisions",
            "level_of_detail",
            c.level_of_detail.to_string(),
        ),
        ("optimality", "seed", o.seed.to_string()),
        ("optimality", "bidders", list(&o.bidders)),
        ("optimality", "paper_seeds", list(&o.paper_seeds)),
        ("baselines", "seed", b.seed.to_string()),
        ("baselines", "sizes", list(&b.sizes)),
        ("baselines", "methods", list(&b.methods)),
        ("scale", "seed", sc.seed.to_string()),
        ("scale", "fleet_sizes", list(&sc.fleet_sizes)),
        ("selfish", "seed", se.seed.to_string()),
        ("selfish", "fractions", list(&se.fractions)),
        ("selfish", "withholding", list(&se.withholding)),
        ("selfish", "trust", list(&se.trust)),
    ];
    rows.push((
        "paper",
        "seed",
        covey::study::paper::PaperConfig::default().seed.to_string(),
    ));
    rows.push(("sweep", "seed", crate::study::SWEEP_SEED.to_string()));
    rows
}

/// Every `(flag id, scenario key, default)` of the game flags ([`crate::args::GameFlags`]): what
/// a scenario that does not set the key gets.
fn game_defaults() -> [(&'static str, &'static str, &'static str); 2] {
    let g = covey::game::GameSettings::default();
    [
        ("method", "game.method", g.method.name()),
        ("trust", "game.trust", g.trust.name()),
    ]
}

/// `cmd` and every command under it, with the game flags' defaults in their help where it takes
/// them.
fn with_game_defaults(cmd: clap::Command) -> clap::Command {
    let mut cmd = cmd.mut_subcommands(with_game_defaults);
    let takes = |id: &str| cmd.get_arguments().any(|a| a.get_id() == id);
    if !game_defaults().iter().all(|(id, ..)| takes(id)) {
        return cmd;
    }
    for (id, key, value) in game_defaults() {
        cmd = cmd.mut_arg(id, |arg| {
            let help = arg.get_help().map(ToString::to_string).unwrap_or_default();
            arg.help(format!(
                "{help} [default: the scenario's {key}, {value} unless it says otherwise]"
            ))
        });
    }
    cmd
}

/// `cmd` with the study and game flags' defaults in their help, and the help of the flags
/// `render` and `view` share said for `view` in `view`'s own words.
pub fn with_defaults(cmd: clap::Command) -> clap::Command {
    let cmd = with_game_defaults(cmd).mut_subcommand("view", |view| {
        view.mut_arg("until", |arg| {
            arg.help(
                "Mission mode: produce the mission up to this time [default: the scenario's \
                 mission.duration_s]",
            )
        })
    });
    cmd.mut_subcommand("study", |mut study| {
        for (name, id, value) in defaults() {
            study = study.mut_subcommand(name, |sub| {
                sub.mut_arg(id, |arg| {
                    let help = arg.get_help().map(ToString::to_string).unwrap_or_default();
                    arg.help(format!("{help} [default: {value}]"))
                })
            });
        }
        study
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory as _;

    #[test]
    fn every_study_flag_without_a_clap_default_names_its_default() {
        let cmd = with_defaults(crate::args::Cli::command());
        let study = cmd.find_subcommand("study").expect("study");
        for (name, id, value) in defaults() {
            let sub = study.find_subcommand(name).expect(name);
            let arg = sub
                .get_arguments()
                .find(|a| a.get_id() == id)
                .unwrap_or_else(|| panic!("study {name} has no --{id}"));
            let help = arg.get_help().expect("help").to_string();
            assert!(help.ends_with(&format!("[default: {value}]")), "{help}");
        }
    }
}
