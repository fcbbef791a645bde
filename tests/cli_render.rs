//! The `covey render` command line: bad input (a malformed `--size`, an unknown `--camera`
//! preset, a negative `--at`, a missing scenario, a time beyond `--rounds`) exits 2 with a message
//! saying what is expected, before any GPU work; `--at` writes one PNG of the requested size and
//! `--every` a numbered sequence, both deterministic (GPU parts fail without an adapter unless
//! `COVEY_SKIP_GPU_TESTS=1`).

#![cfg(feature = "render")]

mod common;

use common::cli::{covey, stderr};

/// Renders the paper scenario with `extra` flags, a 64x36 frame every 2 s, into `seq`; returns the
/// frame file names written, sorted (after checking that the folder's other file is its
/// `run.json`).
fn every_2s(seq: &std::path::Path, extra: &[&str]) -> Vec<String> {
    let mut args = vec!["render", "paper"];
    args.extend(extra);
    let seq_arg = seq.to_str().unwrap();
    args.extend(["--every", "2", "--size", "64x36", "--out-dir", seq_arg]);
    let o = covey(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let mut names: Vec<String> = std::fs::read_dir(seq)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names.last().map(String::as_str),
        Some("run.json"),
        "{names:?}"
    );
    names.pop();
    names
}

#[test]
fn bad_input_exits_2_with_a_clear_message() {
    for (args, expect) in [
        (vec!["render", "paper", "--size", "12x"], "WIDTHxHEIGHT"),
        (
            vec!["render", "paper", "--size", "100000x10"],
            "between 16 and",
        ),
        (vec!["render", "paper", "--camera", "sideways"], "follow:K"),
        (
            vec!["render", "paper", "--camera", "orbit:north"],
            "orbit:DEGREES",
        ),
        (vec!["render", "paper", "--at=-1"], "≥ 0"),
        (
            vec![
                "render", "paper", "--mode", "rounds", "--at", "9", "--rounds", "3",
            ],
            "beyond --rounds",
        ),
        (
            vec!["render", "paper", "--until=-1"],
            "--until: expected seconds > 0",
        ),
        (
            vec!["render", "paper", "--at", "50", "--until", "10"],
            "beyond --until 10",
        ),
        (
            vec!["render", "paper", "--frame-s", "0"],
            "--frame-s must be > 0",
        ),
        (
            vec!["render", "paper", "--mode", "sideways"],
            "invalid value",
        ),
        // Issue 13: no silent t = 1 s.
        (vec!["render", "paper"], "render needs --at SECS"),
        (vec!["render", "no/such/file.toml"], "cannot read"),
    ] {
        let o = covey(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(expect), "{args:?}: {}", stderr(&o));
        assert!(!stderr(&o).contains("panicked"), "{args:?}: {}", stderr(&o));
    }
}

/// Issue 13: a time past the mission's end is an error naming the end, not a silent clamp.
#[test]
fn at_past_the_missions_end_names_the_end() {
    if common::gpu().is_none() {
        return;
    }
    let o = covey(&["render", "paper", "--at", "5000", "--size", "64x36"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("--at 5000 s is past the end of the mission at "),
        "{}",
        stderr(&o)
    );
}

#[test]
fn at_writes_one_png_and_every_a_sequence() {
    if common::gpu().is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let a = dir.path().join("a.png");
    let b = dir.path().join("b.png");
    for p in [&a, &b] {
        let o = covey(&[
            "render",
            "paper",
            "--at",
            "3",
            "--size",
            "160x90",
            "--out",
            p.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let (size, _) = covey::render::read_png(&a).unwrap();
    assert_eq!(size, [160, 90]);
    assert_eq!(
        std::fs::read(&a).unwrap(),
        std::fs::read(&b).unwrap(),
        "not deterministic"
    );

    let names = every_2s(
        &dir.path().join("seq"),
        &["--mode", "rounds", "--rounds", "5"],
    );
    // Rounds 1, 3 and 5 (t = 1, 3, 5 s).
    assert_eq!(
        names,
        ["frame_0001.png", "frame_0002.png", "frame_0003.png"]
    );
}

#[test]
fn mission_frames_are_simulated_time() {
    if common::gpu().is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let n = every_2s(&dir.path().join("seq"), &["--until", "4"]).len();
    assert_eq!(n, 3, "frames at t = 0, 2 and 4 s of the mission");
}

/// `--trust off` is recorded as run: `run.json`'s scenario says `"trust": "off"` (issue 29: it
/// used to record the scenario's own mode).
#[test]
fn render_records_the_trust_it_ran_with() {
    let tmp = tempfile::tempdir().unwrap();
    let seq = tmp.path().join("seq");
    every_2s(&seq, &["--trust", "off", "--until", "2"]);
    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(seq.join("run.json")).unwrap()).unwrap();
    assert_eq!(record["scenario"]["game"]["trust"], "off", "{record}");
}

/// Like `run` and `rounds`, `render` with no scenario renders the embedded paper scenario
/// (issue 30).
#[test]
fn render_defaults_to_the_paper_scenario() {
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("t1.png");
    let o = covey(&[
        "render",
        "--at",
        "1",
        "--size",
        "64x36",
        "--out",
        png.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(png.is_file());
}
