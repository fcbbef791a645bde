//! The negotiation over the radio in a mission (issue 46, MODEL.md §8c): with the ideal network
//! nothing of the radio shows; with strong links and light traffic the radio reaches the ideal
//! network's outcome (completions, coalitions, credits, trust), later by its bid window; at the
//! defaults the paper mission completes what the ideal one does; a request nobody can answer in
//! time counts as No and the mission goes on; under random loss no UAV ever serves two
//! coalitions at once (property test); `messages.csv` and the summary's network block read
//! back strictly.

mod common;

use common::cli::covey_ok;
use proptest::prelude::*;
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::Path;

/// A scenario of a user's own: 8 UAVs in a 300 m field (every link within the 583.6 m edge),
/// two targets apart in time.
const MINE: &str = r#"
[scenario]
name = "my-field"
seed = 4

[field]
radius_m = 300.0

[[resource]]
name = "battery"
[[resource]]
name = "lidar"
consumable = false

[[uav]]
count = 8
resources = [[0.4, 1.0], 1.0]

[[target]]
id = 1
position = [100.0, 50.0, 0.0]
requirement = [1.8, 1.0]

[[target]]
id = 2
time_s = 20.0
requirement = [1.2, 1.0]
"#;

fn run(dir: &Path, name: &str, scenario: &str) -> std::path::PathBuf {
    let file = dir.join(format!("{name}.toml"));
    std::fs::write(&file, scenario).unwrap();
    let out = dir.join(name);
    covey_ok(&[
        "run",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    out
}

fn summary(out: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap()
}

fn events(out: &Path) -> Vec<Value> {
    std::fs::read_to_string(out.join("events.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

/// Each executed task's members, the completions, the final credits and trust.
fn outcome(s: &Value) -> (Value, Value, Value, Value) {
    let tasks: Vec<Value> = s["tasks"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| serde_json::json!([t["task"], t["members"], t["completed"]]))
        .collect();
    (
        Value::from(tasks),
        s["completed"].clone(),
        s["final_credits"].clone(),
        s["final_trust"].clone(),
    )
}

#[derive(Debug, serde::Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(dead_code)]
struct MessageCsv {
    t_s: f64,
    kind: String,
    task: u32,
    sender: u32,
    receiver: String,
    bytes: u32,
    airtime_s: f64,
    attempts: u32,
    received_by: u32,
    in_range: u32,
    delay_s: Option<f64>,
    outcome: String,
}

#[test]
fn strong_links_reach_the_ideal_outcome_a_bid_window_later() {
    let dir = tempfile::tempdir().unwrap();
    let ideal = run(dir.path(), "ideal", MINE);
    let radio = run(
        dir.path(),
        "radio",
        &format!("{MINE}\n[network]\nmodel = \"radio\"\n"),
    );
    // The ideal network leaves no trace of the radio.
    assert!(!ideal.join("messages.csv").exists());
    assert!(summary(&ideal).get("network").is_none());
    assert_eq!(outcome(&summary(&ideal)), outcome(&summary(&radio)));
    assert_eq!(summary(&radio)["completed"], 2);

    // Formation comes a bid window (0.5 s) and the exchange (milliseconds) later.
    let formed = |out: &Path| -> Vec<f64> {
        events(out)
            .iter()
            .filter(|e| e["kind"] == "coalition")
            .map(|e| e["t"].as_f64().unwrap())
            .collect()
    };
    for (a, b) in formed(&ideal).iter().zip(formed(&radio)) {
        assert!(b - a > 0.5 && b - a < 0.6, "ideal {a}, radio {b}");
    }

    let s = summary(&radio);
    let net = &s["network"];
    assert_eq!(net["lost_steps"], 0);
    assert!(net["frames"].as_u64().unwrap() > 10);
    let latency = net["negotiation_latency_mean_s"].as_f64().unwrap();
    assert!(latency > 0.5 && latency < 0.6, "{latency}");
    let rows: Vec<MessageCsv> = common::cli::read_csv(&radio.join("messages.csv"));
    assert_eq!(rows.len() as u64, net["frames"].as_u64().unwrap());
    for kind in [
        "proposal",
        "bid",
        "request",
        "answer",
        "commit",
        "standings",
    ] {
        assert!(rows.iter().any(|r| r.kind == kind), "no {kind} frame");
    }
    for r in &rows {
        if r.outcome == "in_flight" {
            // The last standings, queued as the mission ended with its last execution.
            assert_eq!(r.kind, "standings", "{r:?}");
            continue;
        }
        assert!(
            r.bytes > 64 && r.airtime_s > 0.0 && r.attempts >= 1,
            "{r:?}"
        );
        if r.receiver != "broadcast" {
            assert!(r.outcome.starts_with("acked"), "{r:?}");
            assert_eq!(r.received_by, 1, "{r:?}");
        }
    }
}

#[test]
fn the_paper_mission_over_the_default_radio_completes_what_the_ideal_one_does() {
    let dir = tempfile::tempdir().unwrap();
    let paper =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper.toml"))
            .unwrap();
    let ideal = run(dir.path(), "ideal", &paper);
    let radio = run(
        dir.path(),
        "radio",
        &format!("{paper}\n[network]\nmodel = \"radio\"\n"),
    );
    assert_eq!(summary(&ideal)["completed"], summary(&radio)["completed"]);
}

#[test]
fn a_request_unanswered_in_time_counts_as_no_and_the_mission_goes_on() {
    let dir = tempfile::tempdir().unwrap();
    // 50 µs is shorter than any answer's round trip.
    let out = run(
        dir.path(),
        "late",
        &format!(
            "{MINE}\n[mission]\nduration_s = 60.0\n[network]\nmodel = \"radio\"\nanswer_timeout_s = 5e-5\n"
        ),
    );
    let lost: Vec<Value> = events(&out)
        .into_iter()
        .filter(|e| e["kind"] == "negotiation_lost")
        .collect();
    assert!(!lost.is_empty());
    assert!(
        lost.iter()
            .all(|e| e["why"] == "timeout" && e["step"] == "answer"),
        "{lost:?}"
    );
    assert!(summary(&out)["network"]["lost_steps"].as_u64().unwrap() >= lost.len() as u64);
    // Nobody answered in time, so no coalition of more than its leader formed.
    assert!(events(&out)
        .iter()
        .filter(|e| e["kind"] == "coalition")
        .all(|e| e["members"].as_array().unwrap().len() == 1));
}

/// Every UAV's coalitions, from formation to execution or release, never overlap.
fn no_double_commitment(out: &Path) -> Result<(), String> {
    let mut serving: BTreeMap<u64, u64> = BTreeMap::new();
    for e in events(out) {
        let task = e["task"].as_u64();
        match e["kind"].as_str().unwrap() {
            "coalition" => {
                for m in e["members"].as_array().unwrap() {
                    let m = m.as_u64().unwrap();
                    if let Some(other) = serving.insert(m, task.unwrap()) {
                        return Err(format!("U{m} joins task {task:?} while in task {other}"));
                    }
                }
            }
            "execution" | "coalition_released" | "abandoned" => {
                serving.retain(|_, k| Some(*k) != task);
            }
            "reformation" | "disabled" => {
                // A task forming again frees its members first.
                serving.retain(|_, k| Some(*k) != task);
            }
            _ => {}
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3, .. ProptestConfig::default() })]
    /// Weak radios (a 58 m edge at 0 dBm; 30 dBm less than the default) lose bids, requests,
    /// answers and commits at random; no UAV is ever in two coalitions.
    #[test]
    fn no_uav_serves_two_coalitions_under_random_loss(seed in 0u64..1000, power in -2.0f64..6.0) {
        let dir = tempfile::tempdir().unwrap();
        let scenario = MINE.replace("seed = 4", &format!("seed = {seed}"));
        let out = run(
            dir.path(),
            "lossy",
            &format!("{scenario}\n[mission]\nduration_s = 90.0\n[network]\nmodel = \"radio\"\ntx_power_dbm = {power}\n"),
        );
        prop_assert_eq!(no_double_commitment(&out), Ok(()));
        let s = summary(&out);
        prop_assert!(s["network"]["frames"].as_u64().unwrap() > 0);
    }
}
