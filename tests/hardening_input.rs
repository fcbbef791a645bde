//! Issue 12, cases 6 and 13 (the input side): every input is read with a size cap, every
//! message names where the problem is (the checks after parsing too), quotes what it found
//! without echoing megabytes, and says each thing once.

mod common;

use common::cli::covey;
use std::process::Output;

/// Standard error of a run, which must not have panicked.
fn stderr(out: &Output) -> String {
    let err = common::cli::stderr(out);
    assert!(!err.contains("panicked"), "{err}");
    err
}

/// Reading `/dev/zero` stops at the cap with a message naming it, for every reader.
#[test]
fn an_endless_input_is_refused_at_the_cap() {
    for args in [
        &["scenario", "check", "/dev/zero"][..],
        &["solve", "/dev/zero"],
        &["beamform", "/dev/zero"],
        &["run", "/dev/zero", "--until", "1"],
    ] {
        let out = covey(args);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains("/dev/zero: larger than 256 MiB"),
            "{args:?}: {err}"
        );
    }
}

/// A bad value on a 2 MB line is shown as a window around it, not the whole line.
#[test]
fn a_long_bad_line_is_not_echoed_whole() {
    let dir = tempfile::tempdir().unwrap();
    let paper = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper.toml"),
    )
    .unwrap();
    let padding = " ".repeat(2_000_000);
    let bad = paper.replacen("seed = ", &format!("seed = {padding}\"x\" #"), 1);
    assert_ne!(bad, paper, "the scenario has a seed line");
    let file = dir.path().join("long.toml");
    std::fs::write(&file, bad).unwrap();
    let out = covey(&["scenario", "check", file.to_str().unwrap()]);
    let err = stderr(&out);
    assert_eq!(
        out.status.code(),
        Some(2),
        "{}",
        &err[..err.len().min(2000)]
    );
    assert!(err.len() < 4000, "{} bytes of message", err.len());
    assert!(err.contains("seed") && err.contains('…'), "{err}");
}

/// `solve`'s checks after parsing (ids, references, lengths, ranges) give a line and column as
/// serde's do.
#[test]
fn solve_errors_after_parsing_are_located() {
    let input = r#"{"resources":[{"name":"r1"}],
"uavs":[{"id":1,"position":[0,0,100],"resources":[1.0]},
        {"id":1,"position":[0,0,100],"resources":[1.0]}],
"tasks":[{"id":1,"leader":1,"position":[0,0,0],"requirement":[0.5]}]}"#;
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("dup.json");
    std::fs::write(&file, input).unwrap();
    let out = covey(&["solve", file.to_str().unwrap()]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("uavs[1].id") && err.contains("at line 3 column 15"),
        "{err}"
    );

    // A resource amount of 1e308 would give E.F. = inf: refused, located.
    let huge = input.replace(
        "{\"id\":1,\"position\":[0,0,100],\"resources\":[1.0]}]",
        "{\"id\":2,\"position\":[0,0,100],\"resources\":[1e308]}]",
    );
    std::fs::write(&file, huge).unwrap();
    let out = covey(&["solve", file.to_str().unwrap()]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("uavs[1].resources[0]")
            && err.contains("[1e-12, 1e12]")
            && err.contains("line 3"),
        "{err}"
    );
}

/// An error whose message holds its cause prints the cause once ("X: X" was printed before).
#[test]
fn messages_say_each_thing_once() {
    let dir = tempfile::tempdir().unwrap();
    let blocker = dir.path().join("a-file");
    std::fs::write(&blocker, "x").unwrap();
    let out_dir = blocker.join("run");
    let out = covey(&[
        "run",
        "paper",
        "--until",
        "0.5",
        "--quiet",
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{err}");
    let line = err.lines().next().unwrap_or_default();
    let parts: Vec<&str> = line.split(": ").collect();
    for w in parts.windows(2) {
        assert_ne!(w[0], w[1], "repeated: {line}");
    }
    assert!(line.contains("a-file"), "names the path: {line}");
    assert_eq!(
        line.matches("(os error").count(),
        1,
        "repeated cause: {line}"
    );
}

/// A resource of 1e308 in a scenario would print `mean E.F. inf`: refused at check, located, and
/// the number written as a reader writes it (1e308, not 309 digits).
#[test]
fn a_huge_resource_is_refused_at_check() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("huge.toml");
    std::fs::write(
        &file,
        "[scenario]\nname = \"huge\"\n[[resource]]\nname = \"r1\"\n[[uav]]\nresources = [1e308]\n",
    )
    .unwrap();
    let out = covey(&["scenario", "check", file.to_str().unwrap()]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains(
            ":6:14: uav[0].resources[0]: expected 0 or a number in [1e-12, 1e12], got 1e308"
        ),
        "{err}"
    );
}
