//! Issue 12, case 6 (the output side): every CSV and JSON file covey writes holds finite numbers
//! only. A CSV field never reads `inf` or `NaN`; a JSON `null` (what serde_json writes for a
//! non-finite float) appears only where a value is absent by design, at the keys listed here.

mod common;

use common::cli::covey_ok;
use serde_json::Value;
use std::path::Path;

/// JSON keys whose value may be `null` by design: an absent value, not a failed number.
const NULLABLE: &[&str] = &[
    "mean_efficiency_factor",
    // No collision with a known impact speed: no mean (summary.json, per task and per size).
    "mean_impact_speed_mps",
    // A collision event whose contact had no manifold: where, how fast, how hard and which
    // part are unknown.
    "point_m",
    "normal_speed_mps",
    "relative_speed_mps",
    "peak_force_n",
    "part",
    "other_part",
];

/// Every field of a CSV text that reads as a float is finite (read with the `csv` crate: a
/// `members` cell is a quoted JSON array holding commas).
fn check_csv(name: &str, text: &str) {
    let mut r = csv::Reader::from_reader(text.as_bytes());
    let header: Vec<String> = r
        .headers()
        .expect("a header")
        .iter()
        .map(String::from)
        .collect();
    for (n, row) in r.records().enumerate() {
        let row = row.unwrap_or_else(|e| panic!("{name} row {}: {e}", n + 1));
        assert_eq!(row.len(), header.len(), "{name} row {}: {row:?}", n + 1);
        for (k, f) in row.iter().enumerate() {
            if let Ok(x) = f.trim().parse::<f64>() {
                assert!(x.is_finite(), "{name} row {} {}: {f}", n + 1, header[k]);
            }
        }
    }
}

/// Every number of a JSON value is finite (serde guarantees it once parsed) and `null` sits
/// only at [`NULLABLE`] keys.
fn check_json(name: &str, v: &Value, key: &str) {
    match v {
        Value::Null => assert!(NULLABLE.contains(&key), "{name}: null at key {key:?}"),
        Value::Array(a) => a.iter().for_each(|x| check_json(name, x, key)),
        Value::Object(o) => o.iter().for_each(|(k, x)| check_json(name, x, k)),
        Value::Number(n) => assert!(n.as_f64().is_some_and(f64::is_finite), "{name}: {n}"),
        Value::String(s) => assert!(
            !matches!(s.as_str(), "inf" | "-inf" | "NaN"),
            "{name}: {key} = {s}"
        ),
        Value::Bool(_) => {}
    }
}

/// Every number in `v` is finite.
fn check_numbers(name: &str, v: &Value) {
    match v {
        Value::Array(a) => a.iter().for_each(|x| check_numbers(name, x)),
        Value::Object(o) => o.values().for_each(|x| check_numbers(name, x)),
        Value::Number(n) => assert!(n.as_f64().is_some_and(f64::is_finite), "{name}: {n}"),
        _ => {}
    }
}

fn check_file(path: &Path) {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).unwrap();
    match path.extension().and_then(|e| e.to_str()) {
        Some("csv") => check_csv(&name, &text),
        // run.json's resolved scenario writes every optional key left unset as `null` by
        // design; its numbers must still be finite.
        Some("json") if path.ends_with("run.json") => {
            let v: Value = serde_json::from_str(&text).unwrap();
            check_numbers(&name, &v);
        }
        Some("json") => check_json(&name, &serde_json::from_str(&text).unwrap(), ""),
        Some("jsonl") => {
            for (n, line) in text.lines().enumerate() {
                let v: Value = serde_json::from_str(line)
                    .unwrap_or_else(|e| panic!("{name} line {}: {e}", n + 1));
                check_json(&format!("{name} line {}", n + 1), &v, "");
            }
        }
        _ => {}
    }
}

fn check_dir(dir: &Path) -> usize {
    let mut n = 0;
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            n += check_dir(&p);
        } else {
            check_file(&p);
            n += 1;
        }
    }
    n
}

#[test]
fn mission_and_rounds_outputs_are_finite() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    let rounds = dir.path().join("rounds");
    covey_ok(&[
        "run",
        "paper",
        "--until",
        "60",
        "--quiet",
        "--out",
        run.to_str().unwrap(),
    ]);
    covey_ok(&[
        "rounds",
        "paper",
        "--rounds",
        "6",
        "--out",
        rounds.to_str().unwrap(),
    ]);
    assert!(check_dir(&run) >= 3 && check_dir(&rounds) >= 2);
}

#[test]
fn solve_and_beamform_answers_are_finite() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/outputs");
    for (cmd, file) in [
        ("solve", "solve_hand.json"),
        ("beamform", "bf.json"),
        ("beamform", "bf_socp.json"),
    ] {
        let out = covey_ok(&[cmd, root.join(file).to_str().unwrap()]).stdout;
        let v: Value = serde_json::from_slice(&out).unwrap();
        check_json(file, &v, "");
    }
}

#[test]
fn the_checks_catch_what_they_look_for() {
    let caught = |f: fn()| std::panic::catch_unwind(f).is_err();
    assert!(caught(|| check_csv("t", "a,b\n1,inf\n")));
    assert!(caught(|| check_csv("t", "a,b\n1,NaN\n")));
    assert!(!caught(|| check_csv("t", "a,members\n1,\"[1,2]\"\n")));
    assert!(caught(|| check_json(
        "t",
        &serde_json::json!({"snr": null}),
        ""
    )));
    assert!(!caught(|| check_json(
        "t",
        &serde_json::json!({"mean_efficiency_factor": null}),
        ""
    )));
}
