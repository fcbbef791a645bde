//! Issue 44, cases 2–4: every size a command is given has a checked limit, refused with exit 2
//! naming the flag (or the field) and the limit's constant before anything is written.
//! `covey rounds --rounds 1000000` aborted at 3.9 GB; the same count got through `rerun` of an
//! edited `invocation.rounds`; `covey solve` of 20 000 UAVs × 5 000 tasks aborted at 3.5 GB, and
//! `--bound` on 500 × 150 ran out of memory under microlp (HiGHS now stops on a work limit too:
//! tests/bound_exact.rs).

mod common;

use common::cli::{covey, text};
use serde_json::{json, Value};

#[test]
fn rounds_past_the_limit_are_refused_before_a_folder_exists() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r");
    let o = out.to_str().unwrap();
    for n in ["100001", "1000000", "4294967295", "0"] {
        let r = covey(&["rounds", "paper", "--rounds", n, "--out", o]);
        let err = text(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "--rounds {n}: {err}");
        assert!(
            err.contains("--rounds") && err.contains("MAX_ROUNDS"),
            "--rounds {n}: {err}"
        );
        assert!(!out.exists(), "--rounds {n} left {o}");
    }
    for study in ["paper", "selfish"] {
        let r = covey(&["study", study, "--rounds", "1000000", "--out", o]);
        assert_eq!(
            r.status.code(),
            Some(2),
            "study {study}: {}",
            text(&r.stderr)
        );
        assert!(text(&r.stderr).contains("MAX_ROUNDS"));
        assert!(!out.exists());
    }
}

#[test]
fn a_fleet_whose_rounds_hold_too_many_rows_is_refused_naming_the_product() {
    // 100 000 rounds are allowed, but not of 300 UAVs: 3·10⁷ credit rows held until written.
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("fleet.toml");
    let paper = include_str!("../scenarios/paper.toml");
    // The last [[uav]] template, so that no later entry's ids collide.
    let at = paper.rfind("count = 2\n").expect("a template");
    let big = format!(
        "{}count = 300\n{}",
        &paper[..at],
        &paper[at + "count = 2\n".len()..]
    );
    assert_ne!(big, paper);
    std::fs::write(&file, big).unwrap();
    let out = dir.path().join("r");
    let r = covey(&[
        "rounds",
        file.to_str().unwrap(),
        "--rounds",
        "100000",
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = text(&r.stderr);
    assert_eq!(r.status.code(), Some(2), "{err}");
    assert!(
        err.contains("--rounds") && err.contains("MAX_ROUND_ROWS"),
        "{err}"
    );
    assert!(!out.exists());
}

/// Runs `covey ARGS --quiet --out DIR/first`, sets `invocation.KEY = value` in its run.json and
/// reruns it into `DIR/again`: the rerun's (exit code, stderr) and whether `again` exists.
fn rerun_edited(args: &[&str], key: &str, value: Value) -> (Option<i32>, String, bool) {
    let dir = tempfile::tempdir().unwrap();
    let first = dir.path().join("first");
    let mut a = args.to_vec();
    a.extend(["--quiet", "--out", first.to_str().unwrap()]);
    let r = covey(&a);
    assert_eq!(r.status.code(), Some(0), "{}", text(&r.stderr));
    let run_json = first.join("run.json");
    let mut record: Value =
        serde_json::from_str(&std::fs::read_to_string(&run_json).unwrap()).unwrap();
    record["invocation"][key] = value;
    std::fs::write(&run_json, serde_json::to_string(&record).unwrap()).unwrap();
    let again = dir.path().join("again");
    let r = covey(&[
        "rerun",
        run_json.to_str().unwrap(),
        "--out",
        again.to_str().unwrap(),
    ]);
    (r.status.code(), text(&r.stderr), again.exists())
}

#[test]
fn rerun_of_an_edited_count_names_the_field_of_run_json() {
    let (code, err, written) = rerun_edited(
        &["rounds", "paper", "--rounds", "1"],
        "rounds",
        json!(1_000_000u64),
    );
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("invocation.rounds") && err.contains("MAX_ROUNDS"),
        "{err}"
    );
    assert!(!written);

    // A run's edited end time blames run.json's invocation.until_s, not a --until never given.
    let (code, err, written) =
        rerun_edited(&["run", "paper", "--until", "1"], "until_s", json!(1e300));
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("invocation.until_s") && !err.contains("--until"),
        "{err}"
    );
    assert!(!written);
}

/// A solve input of `uavs` UAVs and `tasks` tasks, each task led by its own UAV.
fn problem(uavs: usize, tasks: usize) -> Value {
    let us: Vec<Value> = (1..=uavs)
        .map(|i| json!({"id": i, "position": [i as f64 % 500.0, 0.0, 50.0], "resources": [1.0]}))
        .collect();
    let ts: Vec<Value> = (1..=tasks)
        .map(|k| json!({"id": k, "leader": k, "position": [0.0, k as f64 % 500.0, 0.0], "requirement": [2.0]}))
        .collect();
    json!({"resources": [{"name": "a"}], "field": {"radius_m": 1000.0}, "uavs": us, "tasks": ts})
}

/// `covey solve FILE [extra]` of `p`: (exit code, stdout, stderr).
fn solve(p: &Value, extra: &[&str]) -> (Option<i32>, String, String) {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("p.json");
    std::fs::write(&file, serde_json::to_string(p).unwrap()).unwrap();
    let mut args = vec!["solve", file.to_str().unwrap()];
    args.extend(extra);
    let o = covey(&args);
    (o.status.code(), text(&o.stdout), text(&o.stderr))
}

#[test]
fn solve_refuses_more_pairs_than_its_limits_naming_the_constant() {
    let (code, out, err) = solve(&problem(2_001, 500), &[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(out.is_empty());
    assert!(
        err.contains("tasks") && err.contains("MAX_SOLVE_PAIRS") && err.contains("2001 UAVs"),
        "{err}"
    );
    let (code, _, err) = solve(&problem(401, 250), &["--bound"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("MAX_BOUND_PAIRS") && err.contains("without --bound"),
        "{err}"
    );
    // Under the limits both answer (the leaders alone: one unit each of two needed).
    let (code, out, err) = solve(&problem(40, 20), &["--bound"]);
    assert_eq!(code, Some(0), "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    let b = &v["bound"];
    assert_eq!(b["optimal"], true, "{b}");
    assert!(
        b.get("stopped_by").is_none(),
        "proven: no limit stopped it: {b}"
    );
    assert!(b["lp_iteration_limit"].as_u64().unwrap() > 0, "{b}");
}
