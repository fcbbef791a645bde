//! `covey solve` and `covey beamform` speak the JSON that `docs/*.schema.json` describe: every
//! shipped input (`scripts/outputs/`) is valid against its input schema, and what covey answers
//! to it (with `--bound` too) against the output schema; a key the schema does not know fails
//! both the schema and covey.

mod common;

use common::schema::check;
use serde_json::Value;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn schema(name: &str) -> Value {
    let p = root().join("docs").join(format!("{name}.schema.json"));
    let text = std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// The shipped inputs whose file name starts with `prefix`, with their text.
fn inputs(prefix: &str) -> Vec<(PathBuf, String)> {
    let mut out: Vec<(PathBuf, String)> = std::fs::read_dir(root().join("scripts/outputs"))
        .expect("scripts/outputs")
        .map(|e| e.expect("an entry").path())
        .filter(|p| {
            p.extension().is_some_and(|x| x == "json")
                && p.file_name()
                    .and_then(|n| n.to_str())
                    .is_some_and(|n| n.starts_with(prefix))
        })
        .map(|p| {
            let text = std::fs::read_to_string(&p).unwrap();
            (p, text)
        })
        .collect();
    out.sort();
    assert!(!out.is_empty(), "no {prefix}*.json in scripts/outputs");
    out
}

fn valid(schema: &Value, doc: &Value, what: &Path) {
    if let Err(e) = check(schema, doc) {
        panic!("{}: {e}", what.display());
    }
}

#[test]
fn solve_inputs_and_answers_match_their_schemas() {
    let (input, output) = (schema("solve.input"), schema("solve.output"));
    for (path, text) in inputs("solve_") {
        let doc: Value = serde_json::from_str(&text).unwrap();
        valid(&input, &doc, &path);
        let answer = covey::json::solve::solve_json(&text, "input").expect("covey solves it");
        valid(&output, &serde_json::to_value(&answer).unwrap(), &path);
        // With the bound (`covey solve --bound`): its object too, proven on these small inputs.
        let bounded = covey::json::solve::solve_json_with(&text, "input", Some(1_000))
            .expect("covey solves it with the bound");
        let b = bounded.bound.as_ref().expect("the bound");
        assert!(b.optimal && b.gap == 0, "{}: {b:?}", path.display());
        valid(&output, &serde_json::to_value(&bounded).unwrap(), &path);
        // `trust` maps ids (string keys) to numbers, which the schema cannot say.
        let v = serde_json::to_value(&answer).unwrap();
        for (k, t) in v["trust"].as_object().unwrap() {
            assert!(k.parse::<u32>().is_ok() && t.is_number(), "{k}: {t}");
        }
    }
    // An unknown key: the schema and covey both refuse it.
    let (path, text) = &inputs("solve_")[0];
    let mut doc: Value = serde_json::from_str(text).unwrap();
    doc["uavs"][0]["sped_mps"] = Value::from(10.0);
    assert!(check(&input, &doc).is_err(), "{}", path.display());
    assert!(covey::json::solve::solve_json(&doc.to_string(), "input").is_err());
}

#[test]
fn beamform_inputs_and_answers_match_their_schemas() {
    let (input, output) = (schema("beamform.input"), schema("beamform.output"));
    for (path, text) in inputs("bf") {
        let doc: Value = serde_json::from_str(&text).unwrap();
        valid(&input, &doc, &path);
        let answer = covey::json::beamform::run_json(&text).expect("covey solves it");
        valid(&output, &serde_json::from_str(&answer).unwrap(), &path);
    }
    let (_, text) = &inputs("bf")[0];
    let mut doc: Value = serde_json::from_str(text).unwrap();
    let power = doc["power_max_w"].take();
    doc.as_object_mut().unwrap().remove("power_max_w");
    assert!(check(&input, &doc).is_err(), "the power caps are required");
    doc["power_max"] = power;
    assert!(check(&input, &doc).is_ok(), "under their older name too");
    assert!(covey::json::beamform::run_json(&doc.to_string()).is_ok());
    doc["tolerance_db"] = Value::from(1.0);
    assert!(check(&input, &doc).is_err());
    assert!(covey::json::beamform::run_json(&doc.to_string()).is_err());
}
