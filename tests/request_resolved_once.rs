//! Issue 45, resolve once: every override of a command line goes through one request
//! (`covey::runs::Request`), so `run.json` records the scenario that ran — `run --method
//! closest` writes `closest` in `scenario.game.method` as well as in `method`, and its rerun
//! flies closest again — and `--until` and `--threads` are refused with one message each,
//! whichever command is given them.

mod common;

use common::cli::{covey, text};
use std::path::Path;

fn run_json(dir: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(dir.join("run.json")).unwrap()).unwrap()
}

#[test]
fn run_method_is_recorded_in_the_scenario_it_ran() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    let out = covey(
        &[
            "run", "paper", "--method", "closest", "--until", "30", "--quiet", "--out",
        ]
        .iter()
        .copied()
        .chain([a.to_str().unwrap()])
        .collect::<Vec<_>>(),
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    let r = run_json(&a);
    assert_eq!(r["method"], "closest");
    assert_eq!(r["scenario"]["game"]["method"], "closest", "{r:#}");
    // The rerun flies the recorded scenario, closest included, to the same bytes.
    let rerun = covey(&[
        "rerun",
        a.join("run.json").to_str().unwrap(),
        "--out",
        b.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(rerun.status.success(), "{}", text(&rerun.stderr));
    for f in ["events.jsonl", "tasks.csv", "summary.json"] {
        assert!(
            std::fs::read(a.join(f)).unwrap() == std::fs::read(b.join(f)).unwrap(),
            "{f} differs in the rerun"
        );
    }
    assert_eq!(run_json(&b)["scenario"]["game"]["method"], "closest");
}

#[test]
fn rounds_method_is_recorded_in_the_scenario_it_ran() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("r");
    let out = covey(&[
        "rounds",
        "paper",
        "--rounds",
        "2",
        "--method",
        "closest-prune",
        "--compare",
        "closest",
        "--quiet",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let r = run_json(&dir);
    assert_eq!(r["method"], "closest-prune");
    assert_eq!(r["scenario"]["game"]["method"], "closest-prune");
}

#[test]
fn until_and_threads_are_refused_with_one_message_whoever_is_given_them() {
    let bad_until = covey(&["run", "paper", "--until", "nan", "--quiet"]);
    assert_eq!(bad_until.status.code(), Some(2));
    let message = text(&bad_until.stderr);
    assert!(
        message.contains("--until: expected seconds > 0, got NaN"),
        "{message}"
    );
    let threads = covey(&["run", "paper", "--threads", "0", "--until", "1", "--quiet"]);
    assert_eq!(threads.status.code(), Some(2));
    let message = text(&threads.stderr);
    assert!(message.contains("--threads: expected 1 to "), "{message}");
}
