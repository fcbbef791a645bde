//! Issue 13, provenance: `run.json` alone repeats a run. `covey rerun DIR/run.json --out NEW`
//! of a mission (with a seed and an override that only the resolved scenario keeps) and of a
//! rounds run writes every file byte for byte as the first did, and `run.json` itself the same
//! but for `argv`; so do a study folder (with and without a base scenario) and a frames folder
//! (and a rerun of its rerun); a `run.json` whose scenario was edited is refused, naming the file.

mod common;

use common::cli::{covey, covey_ok, file_names, stderr};
use std::path::Path;

/// Every file of `a` and `b` is the same, `run.json` compared without `argv`.
fn same_outputs(a: &Path, b: &Path) {
    assert_eq!(file_names(a), file_names(b));
    for name in file_names(a) {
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
    covey_ok(&[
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
    covey_ok(&[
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
    covey_ok(&[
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
    covey_ok(&[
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
    covey_ok(&[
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
    let err = stderr(&out);
    assert!(err.contains("run.json: scenario_sha256 is "), "{err}");
}

/// Every file of `a` and `b` but the `timings*` ones (wall clock) is the same, `run.json`
/// compared without `argv`; the `runs/` folders hold the same run files.
fn same_study(a: &Path, b: &Path) {
    let keep = |d: &Path| {
        let t = tempfile::tempdir().unwrap();
        for e in std::fs::read_dir(d).unwrap() {
            let e = e.unwrap();
            let name = e.file_name().to_string_lossy().into_owned();
            if e.path().is_file() && !name.starts_with("timings") {
                std::fs::copy(e.path(), t.path().join(&name)).unwrap();
            }
        }
        t
    };
    for (a, b) in [
        (a.to_path_buf(), b.to_path_buf()),
        (a.join("runs"), b.join("runs")),
    ] {
        let (x, y) = (keep(&a), keep(&b));
        same_outputs(x.path(), y.path());
    }
}

#[test]
fn a_study_folder_reruns_from_its_run_json_to_the_same_bytes() {
    let tmp = tempfile::tempdir().unwrap();
    for (study, args, base) in [
        (
            "sweep",
            &[
                "paper",
                "--set",
                "game.alpha1=0.1,0.3",
                "--seeds",
                "2",
                "--mode",
                "rounds",
                "--rounds",
                "3",
            ][..],
            true,
        ),
        (
            "optimality",
            &["--bidders", "4", "--instances", "2"][..],
            false,
        ),
    ] {
        let (a, b) = (
            tmp.path().join(format!("{study}-a")),
            tmp.path().join(format!("{study}-b")),
        );
        let mut line = vec!["study", study];
        line.extend(args);
        line.extend(["--quiet", "--out", a.to_str().unwrap()]);
        covey_ok(&line);
        let record = a.join("run.json");
        let v: serde_json::Value =
            serde_json::from_slice(&std::fs::read(&record).unwrap()).unwrap();
        let keys: Vec<&str> = v.as_object().unwrap().keys().map(String::as_str).collect();
        for k in [
            "covey_version",
            "scenario",
            "scenario_sha256",
            "seed",
            "method",
            "argv",
        ] {
            assert!(keys.contains(&k), "{study}: run.json lacks {k}: {keys:?}");
        }
        assert_eq!(v["invocation"]["command"], "study", "{study}");
        assert_eq!(v["invocation"]["study"]["study"], study);
        assert_eq!(v["method"], serde_json::Value::Null, "{study}");
        assert_eq!(
            v["scenario"].is_object(),
            base,
            "{study}: {}",
            v["scenario"]
        );
        assert_eq!(v["scenario_sha256"].is_string(), base, "{study}");
        covey_ok(&[
            "rerun",
            record.to_str().unwrap(),
            "--quiet",
            "--out",
            b.to_str().unwrap(),
        ]);
        same_study(&a, &b);
    }
}

#[cfg(feature = "render")]
#[test]
fn a_frames_folder_reruns_from_its_run_json_and_so_does_its_rerun() {
    #[path = "common/gpu.rs"]
    #[allow(dead_code)]
    mod gpu;
    if gpu::gpu().is_none() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let dirs: Vec<_> = ["a", "b", "c"].iter().map(|d| tmp.path().join(d)).collect();
    covey_ok(&[
        "render",
        "paper",
        "--seed",
        "3",
        "--every",
        "2",
        "--until",
        "4",
        "--size",
        "64x36",
        "--out-dir",
        dirs[0].to_str().unwrap(),
    ]);
    for k in 1..3 {
        covey_ok(&[
            "rerun",
            dirs[k - 1].join("run.json").to_str().unwrap(),
            "--out",
            dirs[k].to_str().unwrap(),
        ]);
        same_outputs(&dirs[0], &dirs[k]);
    }
    let v: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dirs[2].join("run.json")).unwrap()).unwrap();
    assert_eq!(v["invocation"]["command"], "render");
    assert_eq!(v["invocation"]["frames"], 3);
    assert_eq!(v["seed"], 3);
    assert_eq!(v["invocation"]["render_argv"][1], "render");
    assert_eq!(v["argv"][1], "rerun");
}

/// Issue 28, case 5: a study's `run.json` carries its scenario as text in
/// `invocation.study.scenario`, which `scenario_sha256` does not cover. Editing `alpha4` there
/// (and keeping every hash) reran the edited study; `study_sha256` now covers the study's
/// settings whole, so the rerun exits 2 and writes nothing.
#[test]
fn an_edited_scenario_text_in_a_study_record_fails_its_rerun() {
    let tmp = tempfile::tempdir().unwrap();
    let a = tmp.path().join("a");
    covey_ok(&[
        "study",
        "sweep",
        "paper",
        "--set",
        "game.alpha1=0.1,0.3",
        "--seeds",
        "1",
        "--mode",
        "rounds",
        "--rounds",
        "1",
        "--quiet",
        "--out",
        a.to_str().unwrap(),
    ]);
    let record = a.join("run.json");
    let mut v: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&record).unwrap()).unwrap();
    assert_eq!(v["study_sha256"].as_str().map(str::len), Some(64));
    let text = v["invocation"]["study"]["scenario"]
        .as_str()
        .unwrap()
        .to_string();
    let edited = text.replacen("alpha4 = ", "alpha4 = 9", 1);
    assert_ne!(edited, text, "the paper scenario states alpha4");
    v["invocation"]["study"]["scenario"] = serde_json::Value::String(edited);
    std::fs::write(&record, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    let b = tmp.path().join("b");
    let out = covey(&[
        "rerun",
        record.to_str().unwrap(),
        "--out",
        b.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = stderr(&out);
    assert!(err.contains("run.json: study_sha256 is "), "{err}");
    assert!(!b.exists(), "nothing written");
}
