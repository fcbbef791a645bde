//! Issue 44, case 6: a study folder's finished runs are never deleted or replaced silently. A
//! sweep over `game.alpha1=0.1,0.2,0.3` × 3 seeds rerun into the same `--out` with
//! `game.alpha1=0.3 --seeds 2` exited 0 saying "0 run now, 2 found done" and 7 finished runs were
//! gone; other values of the same key replaced them all. Now a grid that lacks a finished run's
//! point or replicate is refused with exit 2 before any file is touched, naming `--out`, the
//! folder's grid and how to go on, every file left byte-identical; a grid that holds them all
//! (more values, more seeds) extends the folder and reuses every finished run. The other studies
//! refuse any other settings in a folder the same way (exit 2, nothing changed). Cases 5 and 10
//! (the size flags) are `hardening_study_sizes.rs`'s.

mod common;

use common::cli::{covey, files_except, text};
use std::path::Path;

/// `covey study sweep paper --set game.alpha1=VALUES --seeds SEEDS` in rounds mode, 2 rounds,
/// into `out`.
fn sweep(out: &Path, values: &str, seeds: &str) -> std::process::Output {
    let set = format!("game.alpha1={values}");
    covey(&[
        "study",
        "sweep",
        "paper",
        "--set",
        &set,
        "--seeds",
        seeds,
        "--mode",
        "rounds",
        "--rounds",
        "2",
        "--quiet",
        "--out",
        out.to_str().expect("utf-8 temp path"),
    ])
}

#[test]
fn a_sweep_rerun_that_would_drop_finished_runs_is_refused_and_one_that_holds_them_extends() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("sw");
    let first = sweep(&out, "0.1,0.2,0.3", "3");
    assert!(first.status.success(), "{}", text(&first.stderr));
    let before = files_except(&out, &[]);
    assert_eq!(
        before.keys().filter(|k| k.starts_with("runs/")).count(),
        9,
        "{:?}",
        before.keys()
    );
    for (values, seeds) in [
        ("0.3", "2"),         // the issue's: fewer values and fewer seeds
        ("0.5", "3"),         // other values of the same key
        ("0.1,0.2,0.3", "2"), // fewer seeds
        ("0.1,0.3,0.4", "5"), // more seeds, but one value left out
    ] {
        let o = sweep(&out, values, seeds);
        let err = text(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{values} × {seeds}: {err}");
        for said in [
            "--out",
            "--set game.alpha1=0.1,0.2,0.3 --seeds 3",
            "finished run",
            "another --out",
        ] {
            assert!(
                err.contains(said),
                "{values} × {seeds}: no {said:?} in {err}"
            );
        }
        assert_eq!(
            files_except(&out, &[]),
            before,
            "{values} × {seeds} changed the folder"
        );
    }
    let grown = sweep(&out, "0.1,0.2,0.3,0.4", "4");
    let said = text(&grown.stdout);
    assert!(grown.status.success(), "{}", text(&grown.stderr));
    assert!(said.contains("16 runs (7 run now, 9 found done)"), "{said}");
}

#[test]
fn another_study_refuses_other_settings_in_its_folder_and_changes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("op");
    let o = out.to_str().unwrap();
    let optimality = |instances: &str| {
        covey(&[
            "study",
            "optimality",
            "--bidders",
            "4",
            "--instances",
            instances,
            "--no-paper",
            "--quiet",
            "--out",
            o,
        ])
    };
    let first = optimality("3");
    assert!(first.status.success(), "{}", text(&first.stderr));
    let before = files_except(&out, &[]);
    let fewer = optimality("2");
    let err = text(&fewer.stderr);
    assert_eq!(fewer.status.code(), Some(2), "{err}");
    assert!(
        err.contains("--out") && err.contains("holds a different study"),
        "{err}"
    );
    assert_eq!(
        files_except(&out, &[]),
        before,
        "the refused rerun changed the folder"
    );
}
