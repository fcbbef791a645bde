//! Issue 28, case 1: study sizes are counted before anything is allocated or written.
//! `--seeds 1000000000000` (also 4294967297), five `--set` axes of 100 values (10¹⁰ points) and a
//! `rerun` of a study record whose seeds were raised to 10¹² aborted on allocation and left
//! `runs/` and `study.json` behind. Each is now exit 2 naming the count and
//! `study::MAX_STUDY_RUNS`, and the output folder is not created.

use std::path::Path;
use std::process::{Command, Output};

fn covey(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_covey"))
        .current_dir(dir)
        .args(args)
        .output()
        .expect("covey runs")
}

fn refused(dir: &Path, args: &[&str], out_dir: &str) {
    let out = covey(dir, args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert!(
        err.contains("runs (replicates × points), more than the limit of 1e6")
            && err.contains("MAX_STUDY_RUNS"),
        "{args:?}: {err}"
    );
    assert!(
        !dir.join(out_dir).exists(),
        "{args:?} left {out_dir} behind"
    );
}

#[test]
fn oversized_studies_are_refused_before_anything_is_written() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    for seeds in ["1000000000000", "4294967297"] {
        refused(
            d,
            &[
                "study",
                "sweep",
                "paper",
                "--set",
                "game.alpha1=0.1",
                "--seeds",
                seeds,
                "--mode",
                "rounds",
                "--rounds",
                "1",
                "--quiet",
                "--out",
                "sw",
            ],
            "sw",
        );
    }
    refused(
        d,
        &[
            "study",
            "paper",
            "--seeds",
            "1000000000000",
            "--quiet",
            "--out",
            "pp",
        ],
        "pp",
    );
    let hundred: Vec<String> = (1..=100)
        .map(|k| format!("{}", k as f64 / 1000.0))
        .collect();
    let values = hundred.join(",");
    let mut args: Vec<String> = ["study", "sweep", "paper"].map(String::from).to_vec();
    for key in ["alpha1", "alpha2", "alpha3", "alpha4", "alpha5"] {
        args.push("--set".into());
        args.push(format!("game.{key}={values}"));
    }
    args.extend(
        [
            "--mode", "rounds", "--rounds", "1", "--quiet", "--out", "grid",
        ]
        .map(String::from),
    );
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    refused(d, &args, "grid");
}

#[test]
fn a_rerun_of_an_oversized_study_record_is_refused_too() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let out = covey(
        d,
        &[
            "study",
            "sweep",
            "paper",
            "--set",
            "game.alpha1=0.1",
            "--seeds",
            "1",
            "--mode",
            "rounds",
            "--rounds",
            "1",
            "--quiet",
            "--out",
            "a",
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let record = d.join("a").join("run.json");
    let mut v: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&record).unwrap()).unwrap();
    v["invocation"]["study"]["seeds"] = serde_json::json!(1_000_000_000_000u64);
    // Edited on purpose: the study's hash is set aside as its error message says.
    v["study_sha256"] = serde_json::Value::Null;
    std::fs::write(&record, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    refused(d, &["rerun", "a/run.json", "--quiet", "--out", "b"], "b");
}
