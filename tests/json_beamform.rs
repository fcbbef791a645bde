//! Guards the JSON front end of `covey beamform` (`run_json`, `run_file`): the two-relay
//! instance worked by hand in `beamform_cases` solves to the solver's own numbers with the keys in
//! order and the same bytes every time, each malformed field is named in its error with what was
//! expected and where, and file errors name the path.

mod beamform_cases;

use beamform_cases::{exact, socp, two_relays};
use covey::comms;
use covey::json::beamform::{run_json, BeamformInputError};

const GOOD_JSON: &str = r#"{
  "h_tu": [[1, 1], [2, 0]],
  "h_ub": [[1, 0], [0, 1]],
  "relay_noise": [2, 4],
  "base_noise": 1,
  "power_max_w": [18, 0.5]
}"#;

fn json_error(input: &str) -> String {
    let err: BeamformInputError = run_json(input).expect_err(input);
    err.to_string()
}

/// Replaces `from` by `to` in [`GOOD_JSON`], asserting it was there.
fn edit(from: &str, to: &str) -> String {
    assert!(GOOD_JSON.contains(from), "{from}");
    GOOD_JSON.replacen(from, to, 1)
}

#[test]
fn run_json_solves_the_two_relay_instance() {
    for (solver, extra) in [
        ("exact", ""),
        ("socp", r#", "solver": "socp", "tolerance": 1e-8"#),
    ] {
        let input = GOOD_JSON.replacen("[18, 0.5]", &format!("[18, 0.5]{extra}"), 1);
        let out = run_json(&input).unwrap();
        assert_eq!(run_json(&input).unwrap(), out, "deterministic");
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        let settings = if solver == "exact" {
            exact()
        } else {
            socp(1e-8)
        };
        let b = comms::solve(&two_relays(), 1.0, &settings).unwrap();
        assert_eq!(v["snr"].as_f64().unwrap(), b.snr, "{out}");
        assert!((b.snr - 1.2).abs() < 1e-7);
        assert_eq!(v["solver"], solver);
        assert_eq!(v["status"], "solved");
        assert_eq!(v["upper_bound"].as_f64().unwrap(), b.upper_bound);
        assert_eq!(
            v["bisection_steps"].as_u64().unwrap(),
            b.bisection_steps as u64
        );
        assert_eq!(
            v["solver_iterations"].as_u64().unwrap(),
            b.solver_iterations as u64
        );
        let weights = v["weights"].as_array().unwrap();
        assert_eq!(weights.len(), 2);
        for (w, expected) in weights.iter().zip(&b.weights) {
            assert_eq!(w[0].as_f64().unwrap(), expected.re);
            assert_eq!(w[1].as_f64().unwrap(), expected.im);
        }
        let power: Vec<f64> = v["power"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p.as_f64().unwrap())
            .collect();
        assert_eq!(power, b.power_w);
        let keys: Vec<&str> = v.as_object().unwrap().keys().map(String::as_str).collect();
        let mut expected = [
            "snr",
            "weights",
            "power",
            "upper_bound",
            "solver",
            "status",
            "bisection_steps",
            "solver_iterations",
        ];
        expected.sort_unstable(); // serde_json's Value map is sorted
        assert_eq!(keys, expected);
    }
}

#[test]
fn run_json_names_the_field_of_each_error() {
    let cases = [
        (
            edit("[2, 4]", "[2, 4, 1]"),
            "relay_noise: expected 2 entries, as many as h_tu, got 3",
        ),
        (
            edit("[[1, 0], [0, 1]]", "[[1, 0]]"),
            "h_ub: expected 2 entries, as many as h_tu, got 1",
        ),
        (edit("[18, 0.5]", "[18]"), "power_max_w: expected 2 entries"),
        (
            edit("[[1, 1], [2, 0]]", "[]")
                .replace("[[1, 0], [0, 1]]", "[]")
                .replace("[2, 4]", "[]")
                .replace("[18, 0.5]", "[]"),
            "h_tu: expected at least one relay, got []",
        ),
        (
            edit("[2, 4]", "[2, -4]"),
            "relay_noise[1]: expected a number in [1e-30, 1e30], got -4",
        ),
        (
            edit("[2, 4]", "[0, 4]"),
            "relay_noise[0]: expected a number in [1e-30, 1e30], got 0",
        ),
        (
            edit("\"base_noise\": 1", "\"base_noise\": -1"),
            "base_noise: expected 0 or a number in [1e-30, 1e30], got -1",
        ),
        // The position is just past the offending element: line 6 holds power_max_w.
        (
            edit("[18, 0.5]", "[18, -1]"),
            "power_max_w[1]: expected 0 or a number in [1e-30, 1e30], got -1 at line 6 column 25",
        ),
        (
            edit("\"base_noise\": 1", "\"base_noise\": [1]"),
            "base_noise: expected 0 or a number in [1e-30, 1e30], got [1] at line 5",
        ),
        (
            edit("[[1, 1], [2, 0]]", "3"),
            "h_tu: expected an array of [re, im] pairs, got 3 at line 2",
        ),
        (
            edit("[18, 0.5]", "[18, \"lots\"]"),
            "power_max_w[1]: expected 0 or a number in [1e-30, 1e30], got \"lots\"",
        ),
        (
            edit("[18, 0.5]", "[null, 0.5]"),
            "power_max_w[0]: expected 0 or a number in [1e-30, 1e30], got null",
        ),
        (
            edit("[[1, 1], [2, 0]]", "[[1, 1], [2, \"NaN\"]]"),
            "h_tu[1][1]: expected 0 or a number of magnitude in [1e-30, 1e30], got \"NaN\"",
        ),
        (
            edit("[[1, 1], [2, 0]]", "[[1, 1], [2]]"),
            "h_tu[1]: expected [re, im] with two numbers, each 0 or a number of magnitude in [1e-30, 1e30], got [2]",
        ),
        (
            edit("[[1, 0], [0, 1]]", "[[1, 0], [1e999, 1]]"),
            "number out of range",
        ),
        (
            edit("\"base_noise\": 1", "\"base_noise\": NaN"),
            "expected value",
        ),
        (
            edit("\"base_noise\": 1", "\"base_noise\": 1, \"gain\": 2"),
            "unknown field `gain`",
        ),
        (edit("\"base_noise\": 1,", ""), "missing field `base_noise`"),
        (
            edit("[18, 0.5]", "[18, 0.5], \"solver\": \"magic\""),
            "unknown variant `magic`",
        ),
        (
            edit("[18, 0.5]", "[18, 0.5], \"tolerance\": 0"),
            "tolerance: expected a number in (0, 1), got 0",
        ),
        (
            edit("[18, 0.5]", "[18, 0.5], \"tolerance\": 1"),
            "tolerance: expected a number in (0, 1), got 1",
        ),
        ("{\"h_tu\": [[1, 1]".to_string(), "EOF while parsing"),
    ];
    for (input, expected) in &cases {
        let message = json_error(input);
        assert!(
            message.contains(expected),
            "expected {expected:?} in {message:?}"
        );
        // The position (serde_json's, or found after parsing for lengths), so a user can find
        // the spot.
        assert!(
            message.contains(" at line ") && message.contains(" column "),
            "{message}"
        );
    }
}

#[test]
fn run_file_prefixes_errors_with_the_path() {
    use covey::json::beamform::run_file;
    let dir = tempfile::tempdir().unwrap();
    let good = dir.path().join("good.json");
    std::fs::write(&good, GOOD_JSON).unwrap();
    assert_eq!(run_file(&good).unwrap(), run_json(GOOD_JSON).unwrap());
    let bad = dir.path().join("bad.json");
    std::fs::write(&bad, edit("[18, 0.5]", "[18, -1]")).unwrap();
    let message = run_file(&bad).unwrap_err().to_string();
    assert!(
        message.starts_with(&format!("{}: power_max_w[1]", bad.display())),
        "{message}"
    );
    let missing = dir.path().join("missing.json");
    let message = run_file(&missing).unwrap_err().to_string();
    assert!(
        message.starts_with(&format!("{}: cannot read", missing.display())),
        "{message}"
    );
}

/// Issue 13: the power cap is `power_max_w` in JSON as in TOML; the old key `power_max` still
/// reads the same (the binary warns on standard error, `covey::json::deprecations`).
#[test]
fn the_old_power_key_still_solves_the_same() {
    let old = GOOD_JSON.replace("\"power_max_w\"", "\"power_max\"");
    assert_ne!(old, GOOD_JSON);
    assert_eq!(run_json(&old).unwrap(), run_json(GOOD_JSON).unwrap());
    assert_eq!(covey::json::deprecations(&old, "bf.json").len(), 1);
    assert!(covey::json::deprecations(GOOD_JSON, "bf.json").is_empty());
}
