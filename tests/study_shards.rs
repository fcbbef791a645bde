//! Study execution: a study run in 3 shards and merged writes the same bytes as the
//! unsharded run; a study stopped midway (the test hook, and deleted run files) and restarted
//! gives the same bytes as one run straight through, redoing only the missing runs; the thread
//! count changes nothing; the CLI merges shards and rejects a folder of another study (exit 2).

mod common;

use common::cli::{command, stderr};
use covey::study::{self, paper::PaperConfig, ExecOptions, Shard, StudyConfig};
use std::collections::BTreeMap;
use std::path::Path;

fn config() -> StudyConfig {
    StudyConfig::Paper(PaperConfig {
        scenario: "paper".into(),
        seed: 11,
        seeds: 5,
        rounds: 6,
        render: false,
    })
}

/// Every file under `dir` (relative path → bytes), shard files left out.
fn files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    common::cli::files_except(dir, &["shard-"])
}

/// Asserts two file sets are equal, naming the files that differ.
fn same(a: &BTreeMap<String, Vec<u8>>, b: &BTreeMap<String, Vec<u8>>) {
    let ka: Vec<&String> = a.keys().collect();
    let kb: Vec<&String> = b.keys().collect();
    assert_eq!(ka, kb, "the same files");
    let differ: Vec<&String> = a.keys().filter(|k| a[*k] != b[*k]).collect();
    assert!(differ.is_empty(), "files differ: {differ:?}");
}

fn straight(threads: usize) -> (tempfile::TempDir, BTreeMap<String, Vec<u8>>) {
    let dir = tempfile::tempdir().unwrap();
    let opts = ExecOptions {
        threads: Some(threads),
        ..Default::default()
    };
    study::execute(&config(), dir.path(), &opts).unwrap();
    let f = files(dir.path());
    (dir, f)
}

#[test]
fn three_shards_merged_equal_the_unsharded_run_byte_for_byte() {
    let (_d, whole) = straight(2);
    assert!(whole.contains_key("report.md") && whole.contains_key("fig3_efficiency.svg"));
    let shards = tempfile::tempdir().unwrap();
    let mut inputs = Vec::new();
    for k in 1..=3 {
        let d = shards.path().join(format!("job{k}"));
        let r = study::execute(
            &config(),
            &d,
            &ExecOptions {
                shard: Some(Shard { k, n: 3 }),
                ..Default::default()
            },
        )
        .unwrap();
        assert_eq!(r.outputs, vec![d.join(format!("shard-{k}-of-3.jsonl"))]);
        assert!(
            !d.join("report.md").exists(),
            "a shard writes no final outputs"
        );
        inputs.push(d);
    }
    let merged = tempfile::tempdir().unwrap();
    study::merge(&inputs, merged.path(), &ExecOptions::default()).unwrap();
    same(&files(merged.path()), &whole);

    // A missing shard is an error naming the missing runs and the shard they belong to.
    let e = study::merge(
        &inputs[..2],
        &shards.path().join("partial"),
        &ExecOptions::default(),
    )
    .unwrap_err();
    let text = e.to_string();
    assert!(text.contains("in none of the shards"), "{text}");
    assert!(
        text.contains("shard(s) 3 (missing) of 3 not done"),
        "{text}"
    );
}

#[test]
fn a_killed_study_resumes_to_the_same_bytes() {
    let (_d, whole) = straight(1);
    let dir = tempfile::tempdir().unwrap();
    let stop = ExecOptions {
        stop_after: Some(2),
        ..Default::default()
    };
    let r = study::execute(&config(), dir.path(), &stop).unwrap();
    assert_eq!(
        (r.ran, r.outputs.len()),
        (2, 0),
        "stopped after two runs, nothing final"
    );
    assert!(!dir.path().join("report.md").exists());
    let r = study::execute(&config(), dir.path(), &ExecOptions::default()).unwrap();
    assert_eq!(
        (r.ran, r.reused),
        (3, 2),
        "only the missing runs are redone"
    );
    same(&files(dir.path()), &whole);

    // A lost run file (killed mid-write leaves no file: writes are atomic) is redone.
    std::fs::remove_file(dir.path().join("runs/000003.json")).unwrap();
    let r = study::execute(&config(), dir.path(), &ExecOptions::default()).unwrap();
    assert_eq!((r.ran, r.reused), (1, 4));
    same(&files(dir.path()), &whole);
}

#[test]
fn thread_count_changes_nothing() {
    same(&straight(1).1, &straight(3).1);
}

#[test]
fn the_cli_merges_shards_and_refuses_another_study_s_folder() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("s");
    for k in 1..=2 {
        let st = command()
            .args([
                "study",
                "paper",
                "--seeds",
                "2",
                "--rounds",
                "3",
                "--no-render",
                "--quiet",
            ])
            .arg("--out")
            .arg(&dir)
            .args(["--shard", &format!("{k}/2")])
            .status()
            .unwrap();
        assert!(st.success());
    }
    let merged = root.path().join("m");
    let st = command()
        .args(["study", "merge"])
        .arg(&dir)
        .arg("--out")
        .arg(&merged)
        .status()
        .unwrap();
    assert!(st.success());
    assert!(merged.join("report.md").is_file());
    // Same folder, different settings: bad input.
    let out = command()
        .args([
            "study",
            "paper",
            "--seeds",
            "3",
            "--rounds",
            "3",
            "--no-render",
            "--quiet",
        ])
        .arg("--out")
        .arg(&dir)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let bad = command()
        .args(["study", "paper", "--shard", "4/3", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
}
