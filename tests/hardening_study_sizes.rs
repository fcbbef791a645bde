//! Issue 28, case 1: study sizes are counted before anything is allocated or written.
//! `--seeds 1000000000000` (also 4294967297), five `--set` axes of 100 values (10¹⁰ points) and a
//! `rerun` of a study record whose seeds were raised to 10¹² aborted on allocation and left
//! `runs/` and `study.json` behind. Each is now exit 2 naming the count and
//! `study::MAX_STUDY_RUNS`, and the output folder is not created.
//!
//! Issue 44, cases 5 and 10: every numeric flag of every study (fleet sizes, simulated seconds,
//! speeds, radii, durations, coalition sizes, bidders, instance sizes, node budgets) is checked
//! against its limit before anything is written: `study scale --fleet-sizes 1000000000` aborted
//! on allocation and `--sim-s 1e300`, `study collisions --speeds 1e308` failed with exit 1 after
//! writing. Each is now exit 2 naming the flag, the value and the limit, with no output folder.

mod common;

use common::cli::{covey_in, stderr};
use std::path::Path;

fn refused(dir: &Path, args: &[&str], out_dir: &str) {
    let out = covey_in(dir, args);
    let err = stderr(&out);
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
    let out = covey_in(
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
    assert!(out.status.success(), "{}", stderr(&out));
    let record = d.join("a").join("run.json");
    let mut v: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&record).unwrap()).unwrap();
    v["invocation"]["study"]["seeds"] = serde_json::json!(1_000_000_000_000u64);
    // Edited on purpose: the study's hash is set aside as its error message says.
    v["study_sha256"] = serde_json::Value::Null;
    std::fs::write(&record, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    refused(d, &["rerun", "a/run.json", "--quiet", "--out", "b"], "b");
}

/// Issue 44, cases 5 and 10: `covey ARGS --quiet --out o` in a fresh folder is exit 2 with a
/// message holding every one of `said` (the flag, the value, the limit's constant), and `o` is
/// not created.
fn refused_naming(args: &[&str], said: &[&str]) {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let mut all = args.to_vec();
    all.extend(["--quiet", "--out", "o"]);
    let out = covey_in(d, &all);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    for s in said {
        assert!(err.contains(s), "{args:?}: no {s:?} in: {err}");
    }
    assert!(!d.join("o").exists(), "{args:?} left o behind");
}

#[test]
fn every_study_size_flag_is_refused_past_its_limit_before_anything_is_written() {
    // Case 5: aborted on allocation (10⁹, 10⁷) or failed after 12 s of work (10⁶), leaving
    // runs/ and study.json.
    for n in ["1000000000", "10000000", "1000000"] {
        refused_naming(
            &["study", "scale", "--fleet-sizes", n],
            &["--fleet-sizes", n, "100000", "MAX_UAVS"],
        );
    }
    refused_naming(
        &["study", "scale", "--fleet-sizes", "1"],
        &["--fleet-sizes", "expected 2 to 100000"],
    );
    // One size alone is fine, the study's physics work is not.
    refused_naming(
        &[
            "study",
            "scale",
            "--fleet-sizes",
            "20000,20000",
            "--no-frames",
        ],
        &[
            "--fleet-sizes",
            "--sim-s",
            "UAV-steps",
            "MAX_SCALE_UAV_STEPS",
        ],
    );
    // Case 10: failed with exit 1 after writing.
    refused_naming(
        &["study", "scale", "--sim-s", "1e300"],
        &["--sim-s", "1e300", "MAX_PHYSICS_STEPS"],
    );
    refused_naming(
        &["study", "collisions", "--speeds", "1e308"],
        &["--speeds", "1e308", "speed_mps", "[1e-12, 1e12]"],
    );
    for value in ["nan", "0", "-1", "inf"] {
        let given = format!("--sim-s={value}");
        refused_naming(
            &["study", "scale", &given],
            &["--sim-s", "finite number > 0"],
        );
    }
    refused_naming(
        &["study", "collisions", "--speeds", "10,inf"],
        &["--speeds", "finite number > 0"],
    );
    refused_naming(
        &["study", "collisions", "--radii", "1e300"],
        &["--radii", "1e300", "MAX_EXTENT_M"],
    );
    refused_naming(
        &["study", "collisions", "--duration", "1e300"],
        &["--duration", "MAX_PHYSICS_STEPS"],
    );
    refused_naming(
        &["study", "collisions", "--sizes", "2,65"],
        &["--sizes", "65", "MAX_RING_SIZE"],
    );
    refused_naming(
        &["study", "collisions", "--alpha5", "1e308"],
        &["--alpha5", "1e308", "game.alpha5", "[0, 1e12]"],
    );
    refused_naming(
        &["study", "optimality", "--bidders", "4,1000000000"],
        &["--bidders", "1000000000", "MAX_BIDDERS"],
    );
    refused_naming(
        &["study", "baselines", "--sizes", "1000000x2"],
        &["--sizes", "1000000x2", "MAX_BASELINE_UAVS"],
    );
    for n in ["0", "1000000000"] {
        refused_naming(
            &["study", "baselines", "--bound-nodes", n],
            &["--bound-nodes", n, "MAX_BOUND_NODES"],
        );
    }
}
