//! The command line's help names every value of a closed set from the set's one list: `covey run`
//! and `covey rounds` list all the formation methods, in the order of [`Method::ALL`], both in
//! the short help (`-h`, `[possible values: …]`) and in the long help (`--help`, one line per
//! method with its description), so a new method cannot be left out of the help.

mod common;

use common::cli::{covey, text};
use covey::game::Method;

/// What `covey ARGS` prints about `--method`: from its name to the next flag.
fn method_help(args: &[&str]) -> String {
    let out = covey(args);
    assert!(
        out.status.success(),
        "covey {args:?}: {}",
        text(&out.stderr)
    );
    let help = text(&out.stdout);
    let start = help
        .find("--method <METHOD>")
        .unwrap_or_else(|| panic!("covey {args:?} has no --method:\n{help}"));
    let section = &help[start..];
    section[..section.find("\n      --").unwrap_or(section.len())].to_string()
}

#[test]
fn run_and_rounds_list_every_method_in_their_short_help() {
    let names: Vec<&str> = Method::ALL.iter().map(|m| m.name()).collect();
    let listed = format!("[possible values: {}]", names.join(", "));
    for command in ["run", "rounds"] {
        let section = method_help(&[command, "-h"]);
        assert!(section.contains(&listed), "covey {command} -h: {section}");
    }
}

#[test]
fn run_and_rounds_describe_every_method_in_their_long_help() {
    for command in ["run", "rounds"] {
        let section = method_help(&[command, "--help"]);
        for m in Method::ALL {
            assert!(
                section.contains(&format!("- {}:", m.name())),
                "covey {command} --help does not list `{m}` under --method:\n{section}"
            );
        }
    }
}

/// Issue 49: `covey run --help` names every file a run can write (`targets.csv` was left out).
#[test]
fn run_help_names_every_file_a_run_writes() {
    let out = covey(&["run", "--help"]);
    let help = text(&out.stdout);
    let first = help.split("\n\n").next().unwrap_or("");
    let covey::io::Contents::Files(names) = covey::runs::RUN_FILES else {
        panic!("a run's folder is a list of files");
    };
    for name in names {
        assert!(
            first.contains(name),
            "covey run --help leaves out {name}:\n{first}"
        );
    }
}
