//! Issue 44, cases 1 and 8: every motion and controller parameter has a physical bound, checked
//! with a located error at its key. A target's `random_walk` with `sigma_mps = 1e308` passed
//! (only "finite and ≥ 0" was asked), its position overflowed and the slot assignment looped on
//! NaN distances past SIGTERM; `physics.control_hz = 1e-12` held the first thrust for ever and
//! the UAVs accelerated without end. Now each is exit 2 at the key, before anything runs.

mod common;

use common::cli::{covey, text};

const MIXED: &str = include_str!("../scenarios/small-mixed.toml");

/// small-mixed.toml with `line` added after the first line matching `after`.
fn with(after: &str, line: &str) -> String {
    let at = MIXED.find(after).expect("anchor") + after.len();
    format!("{}\n{line}{}", &MIXED[..at], &MIXED[at..])
}

/// `covey scenario check` of `text`: (exit code, stderr).
fn check(text_: &str) -> (Option<i32>, String) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("mine.toml");
    std::fs::write(&path, text_).unwrap();
    let o = covey(&["scenario", "check", path.to_str().unwrap()]);
    (o.status.code(), text(&o.stderr))
}

/// The file is refused, the error located at a line holding `key` and naming `expected`.
fn refused_at(text_: &str, key: &str, expected: &str) {
    let (code, err) = check(text_);
    assert_eq!(code, Some(2), "{err}");
    let first = err
        .lines()
        .find(|l| l.starts_with("error:"))
        .unwrap_or_else(|| panic!("no error line: {err}"));
    assert!(first.contains(key), "not at {key}: {err}");
    assert!(err.contains(expected), "does not say {expected}: {err}");
    assert!(
        err.lines()
            .any(|l| l.contains(" | ") && l.contains(key.rsplit('.').next().unwrap())),
        "no source line under the message: {err}"
    );
}

const TARGET_1: &str = "requirement = { fuel = 2.0, camera = 1 }";

#[test]
fn a_random_walk_faster_than_sound_is_refused_at_sigma() {
    for sigma in ["1e308", "341", "-0.5"] {
        let f = with(
            TARGET_1,
            &format!("motion = {{ kind = \"random_walk\", sigma_mps = {sigma} }}"),
        );
        refused_at(&f, "target[0].motion.sigma_mps", "MAX_SPEED_MPS");
    }
    let ok = with(
        TARGET_1,
        "motion = { kind = \"random_walk\", sigma_mps = 340 }",
    );
    assert_eq!(check(&ok).0, Some(0), "{}", check(&ok).1);
}

#[test]
fn target_velocities_and_waypoint_speeds_are_bounded() {
    let f = with(
        TARGET_1,
        "motion = { kind = \"constant_velocity\", velocity_mps = [300.0, 300.0, 0.0] }",
    );
    refused_at(&f, "target[0].motion.velocity_mps", "at most 340 m/s");
    let f = with(
        TARGET_1,
        "motion = { kind = \"waypoints\", points = [[0.0, 0.0, 0.0]], speed_mps = 1e12 }",
    );
    refused_at(&f, "target[0].motion.speed_mps", "(0, 340] m/s");
}

#[test]
fn a_uav_faster_than_sound_is_refused_at_its_speed() {
    let f = MIXED.replace("speed_mps = [8.0, 12.0]", "speed_mps = [8.0, 1e12]");
    assert_ne!(f, MIXED);
    refused_at(&f, "uav[1].speed_mps", "MAX_SPEED_MPS");
}

#[test]
fn absurd_point_controller_values_are_refused_at_their_keys() {
    for (key, value, expected) in [
        ("control_hz", "1e-12", "at least 1 Hz"),
        ("max_accel_mps2", "1e-12", "[0.1, 100] m/s²"),
        ("max_accel_mps2", "1e9", "[0.1, 100] m/s²"),
        ("max_climb_mps", "1e-12", "[0.1, 50] m/s"),
        ("gravity_mps2", "1e12", "[0, 100] m/s²"),
    ] {
        let f = format!("{MIXED}\n[physics]\n{key} = {value}\n");
        refused_at(&f, &format!("physics.{key}"), expected);
    }
}

#[test]
fn a_run_of_the_walk_at_its_bound_ends_cleanly() {
    // The fastest walk accepted flies, is detected and served or released, and the run ends
    // by its duration with finite positions (no NaN in the events).
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("walk.toml");
    let f = with(
        TARGET_1,
        "motion = { kind = \"random_walk\", sigma_mps = 340 }",
    );
    std::fs::write(&path, f).unwrap();
    let out = dir.path().join("run");
    let o = covey(&[
        "run",
        path.to_str().unwrap(),
        "--until",
        "20",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let events = std::fs::read_to_string(out.join("events.jsonl")).unwrap();
    assert!(
        !events.contains("null") && !events.contains("NaN"),
        "{events}"
    );
}
