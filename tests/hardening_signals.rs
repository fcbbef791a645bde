//! Signals in heavy runs (issue 28, case 3): the stop a signal sets is asked inside every
//! negotiation (before each merge-and-split move and request round), not only between rounds or
//! physics steps, so a round over 100 000 bidders stops within about a second. These tests count
//! the questions instead of timing them: a run that is asked to stop on the first question inside
//! its first round keeps no round, and a mission's negotiations ask as well as its steps.

mod common;

use common::cli::{covey, text};
use covey::game::{form_coalitions, GameError, Method, StopCheck};
use covey::mission::{EventLog, Mission, RunOptions};
use covey::rounds;
use covey::scenario;
use std::sync::atomic::{AtomicUsize, Ordering};

fn paper() -> covey::scenario::Scenario {
    scenario::parse(scenario::PAPER_SCENARIO, "paper.toml").expect("paper scenario")
}

#[test]
fn a_negotiation_asked_to_stop_returns_stopped() {
    let s = paper();
    let standings = rounds::starting_standings(&s);
    let uavs = s.uavs_for_round(1, &standings);
    let tasks = s.tasks_for_round(1, &uavs);
    let channels = covey::game::Channels::drawn(s.seed(), 1);
    let always = || true;
    let problem = covey::game::Problem {
        stop: Some(StopCheck(&always)),
        ..s.problem(&uavs, &tasks, &channels)
    };
    for method in [Method::MergeSplit, Method::MergeSplitPlus] {
        let e = form_coalitions(&problem, method).unwrap_err();
        assert!(matches!(e, GameError::Stopped), "{method}: {e}");
    }
}

#[test]
fn rounds_asked_inside_the_first_round_keep_no_round_and_later_ones_keep_the_rounds_before() {
    let s = paper();
    // Unstopped: how often a 3-round run asks.
    let calls = AtomicUsize::new(0);
    let whole = rounds::run_until_stopped(&s, 3, &[Method::MergeSplit], || {
        calls.fetch_add(1, Ordering::Relaxed);
        false
    })
    .unwrap();
    let asked = calls.load(Ordering::Relaxed);
    assert_eq!(whole.rounds_played(Method::MergeSplit), 3);
    assert!(
        asked > 3,
        "asked {asked} times: only between rounds, never inside one"
    );
    // Stop on the second question: the first is before round 1, the second inside it.
    let calls = AtomicUsize::new(0);
    let stopped = rounds::run_until_stopped(&s, 3, &[Method::MergeSplit], || {
        calls.fetch_add(1, Ordering::Relaxed) + 1 >= 2
    })
    .unwrap();
    assert_eq!(stopped.rounds_played(Method::MergeSplit), 0);
    assert!(stopped.coalitions.is_empty());
    assert!(
        stopped.credits.iter().all(|c| c.round == 0),
        "only the starting credits"
    );
    // Stop on the last question: the rounds before the one it falls in are kept whole.
    let calls = AtomicUsize::new(0);
    let late = rounds::run_until_stopped(&s, 3, &[Method::MergeSplit], || {
        calls.fetch_add(1, Ordering::Relaxed) + 1 >= asked
    })
    .unwrap();
    let played = late.rounds_played(Method::MergeSplit);
    assert_eq!(played, 2, "stopped inside round 3");
    assert_eq!(
        covey::runs::rounds_in_memory(&late)["rounds.csv"]
            .split(|&b| b == b'\n')
            .filter(|l| !l.is_empty())
            .count(),
        1 + 2 * 2,
        "two complete rounds"
    );
    assert!(covey::runs::rounds_in_memory(&whole)["rounds.csv"]
        .starts_with(&covey::runs::rounds_in_memory(&late)["rounds.csv"]));
}

#[test]
fn a_missions_negotiations_ask_as_well_as_its_steps() {
    let s = paper();
    let until = 60.0;
    let mut m = Mission::new(&s, RunOptions::default(), EventLog::discard());
    let calls = AtomicUsize::new(0);
    m.run_until_stopped(
        Some(until),
        || {
            calls.fetch_add(1, Ordering::Relaxed);
            false
        },
        |_| {},
    )
    .unwrap();
    let steps = (until / s.physics().dt_s).round() as usize;
    let asked = calls.load(Ordering::Relaxed);
    assert!(
        asked > steps,
        "asked {asked} times in {steps} steps: the negotiations never asked"
    );
    // Asked to stop on its last question (inside a negotiation or at a step), it ends
    // interrupted and its summary says so.
    let mut m = Mission::new(&s, RunOptions::default(), EventLog::discard());
    let calls = AtomicUsize::new(0);
    m.run_until_stopped(
        Some(until),
        || calls.fetch_add(1, Ordering::Relaxed) + 1 >= asked,
        |_| {},
    )
    .unwrap();
    assert_eq!(
        m.summary().ended,
        Some(covey::mission::EndReason::Interrupted)
    );
}

/// A second signal ends `covey` at once, leaving its hidden staging folder; the next run to the
/// same folder removes such leftovers of processes that no longer run (never an `.old-` folder,
/// which may hold a previous output, and never one of a live process).
#[test]
fn the_next_run_removes_the_staging_folders_of_dead_processes() {
    let dir = tempfile::tempdir().unwrap();
    let dead = (900_000u32..)
        .find(|p| !std::path::Path::new(&format!("/proc/{p}")).exists())
        .unwrap();
    let leftover = dir.path().join(format!(".run.tmp-{dead}"));
    std::fs::create_dir(&leftover).unwrap();
    std::fs::write(leftover.join("events.jsonl"), "").unwrap();
    let old = dir.path().join(format!(".run.old-{dead}"));
    std::fs::create_dir(&old).unwrap();
    let live = dir.path().join(format!(".run.tmp-{}", std::process::id()));
    std::fs::create_dir(&live).unwrap();
    let run = dir.path().join("run");
    let out = covey(&[
        "run",
        "paper",
        "--until",
        "1",
        "--quiet",
        "--out",
        run.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(dir.path().join("run/summary.json").is_file());
    if cfg!(target_os = "linux") {
        assert!(
            !leftover.exists(),
            "a dead process's staging folder is removed"
        );
    }
    assert!(old.exists(), "an .old- folder is never removed");
    assert!(
        live.exists(),
        "a live process's staging folder is never removed"
    );
}
