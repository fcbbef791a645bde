//! Issue 28, case 6: `--out` (and `--out-dir`) never names the working directory, a parent of it
//! or `/`. An output folder is replaced whole, so `covey run paper --out .` used to rename the
//! working directory aside and delete it. Each such folder is now refused at parse time (exit 2,
//! naming the folder and what it is) and nothing in it is touched; a folder of its own still
//! works.

mod common;

use common::cli::{covey_in, file_names, stderr};

#[test]
fn the_working_directory_and_its_parents_are_refused_as_output_folders() {
    let tmp = tempfile::tempdir().unwrap();
    let here = tmp.path().join("work");
    std::fs::create_dir(&here).unwrap();
    std::fs::write(here.join("notes.txt"), "mine").unwrap();
    let cases: &[&[&str]] = &[
        &["run", "paper", "--until", "1", "--quiet", "--out", "."],
        &["run", "paper", "--until", "1", "--quiet", "--out", ".."],
        &["run", "paper", "--until", "1", "--quiet", "--out", "/"],
        &[
            "run", "paper", "--until", "1", "--quiet", "--out", "../work",
        ],
        &["rounds", "paper", "--rounds", "1", "--quiet", "--out", "."],
        &[
            "render",
            "paper",
            "--every",
            "1",
            "--until",
            "1",
            "--out-dir",
            ".",
        ],
        &["study", "merge", "shard.jsonl", "--out", "."],
    ];
    for args in cases {
        let out = covey_in(&here, args);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains("working directory") && err.contains("replaced whole"),
            "{args:?}: {err}"
        );
        let left = file_names(&here);
        assert_eq!(left, ["notes.txt"], "{args:?} left the folder as it was");
    }
    let out = covey_in(
        &here,
        &["run", "paper", "--until", "1", "--quiet", "--out", "mine"],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(here.join("mine").join("summary.json").is_file());
    assert_eq!(
        std::fs::read_to_string(here.join("notes.txt")).unwrap(),
        "mine"
    );
}
