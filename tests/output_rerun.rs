//! Issue 13, provenance: `run.json` alone repeats a run. `covey rerun DIR/run.json --out NEW`
//! of a mission (with a seed and an override that only the resolved scenario keeps) and of a
//! rounds run writes every file byte for byte as the first did, and `run.json` itself the same
//! but for `argv`; a `run.json` whose scenario was edited is refused, naming the file.

use std::path::Path;
use std::process::{Command, Output};

fn covey(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_covey"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(args)
        .output()
        .expect("covey runs")
}

fn ok(args: &[&str]) {
    let out = covey(args);
    assert!(
        out.status.success(),
        "covey {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Every file of `a` and `b` is the same, `run.json` compared without `argv`.
fn same_outputs(a: &Path, b: &Path) {
    let names = |d: &Path| {
        let mut v: Vec<String> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    };
    assert_eq!(names(a), names(b));
    for name in names(a) {
        let (x, y) = (
            std::fs::read(a.join(&name)).unwrap(),
            std::fs::read(b.join(&name)).unwrap(),
        );
        if name == "run.json" {
            let strip = |bytes: &[u8]| {
                let mut v: serde_json::Value = serde_json::from_slice(bytes).unwrap();
                v.as_object_mut().unwrap().remove("argv");
                v
            };
            assert_eq!(strip(&x), strip(&y), "run.json without argv");
        } else {
            assert!(x == y, "{name} differs between the run and its rerun");
        }
    }
}

#[test]
fn a_mission_reruns_from_its_run_json_to_the_same_bytes() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    ok(&[
        "run",
        "paper",
        "--until",
        "40",
        "--seed",
        "11",
        "--approach",
        "direct",
        "--method",
        "closest",
        "--quiet",
        "--out",
        a.to_str().unwrap(),
    ]);
    let record = a.join("run.json");
    ok(&[
        "rerun",
        record.to_str().unwrap(),
        "--quiet",
        "--out",
        b.to_str().unwrap(),
    ]);
    same_outputs(&a, &b);
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&record).unwrap()).unwrap();
    assert_eq!(v["seed"], 11);
    assert_eq!(v["method"], "closest");
    assert_eq!(v["scenario"]["mission"]["approach"], "direct");
}

#[test]
fn rounds_rerun_from_their_run_json_to_the_same_bytes() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    ok(&[
        "rounds",
        "paper",
        "--rounds",
        "4",
        "--trust",
        "filter",
        "--compare",
        "exhaustive",
        "--quiet",
        "--out",
        a.to_str().unwrap(),
    ]);
    let record = a.join("run.json");
    ok(&[
        "rerun",
        record.to_str().unwrap(),
        "--quiet",
        "--out",
        b.to_str().unwrap(),
    ]);
    same_outputs(&a, &b);
}

#[test]
fn an_edited_run_json_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let a = tmp.path().join("a");
    ok(&[
        "rounds",
        "paper",
        "--rounds",
        "1",
        "--quiet",
        "--out",
        a.to_str().unwrap(),
    ]);
    let record = a.join("run.json");
    let text = std::fs::read_to_string(&record).unwrap();
    let edited = text.replacen("\"initial_credit\": ", "\"initial_credit\": 1", 1);
    assert_ne!(edited, text);
    std::fs::write(&record, edited).unwrap();
    let out = covey(&[
        "rerun",
        record.to_str().unwrap(),
        "--out",
        tmp.path().join("b").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("run.json: scenario_sha256 is "), "{err}");
}
