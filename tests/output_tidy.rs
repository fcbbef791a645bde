//! Issue 13, tidy outputs: every CSV a `covey run` and a `covey rounds` write loads with a strict
//! reader (the header exactly the documented columns, every row into typed fields, list-valued
//! `members` a JSON array), every line of `events.jsonl` validates against
//! `docs/events.schema.json` (one branch per kind, no extra field, integer ids), and `run.json`
//! holds the provenance keys. `tests/output_rerun.rs` repeats a run from that file.

mod common;

use common::cli::{covey_ok, file_names};
use covey::mission::{TaskCsvRow, TaskMemberRow, TimeseriesRow, TrajectoryRow};
use covey::model::{TaskId, UavId};
use covey::rounds::{CreditCsvRow, RoundMemberRow, RoundsCsvRow};
use serde::de::DeserializeOwned;
use std::collections::BTreeSet;
use std::path::Path;

/// Reads `dir/name` strictly: the header must be `header`, and every row must deserialise into
/// `T` (typed columns; an empty cell only where `T` has an `Option`).
fn table<T: DeserializeOwned>(dir: &Path, name: &str, header: &str) -> Vec<T> {
    let path = dir.join(name);
    let mut r = csv::ReaderBuilder::new()
        .flexible(false)
        .from_path(&path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let got: Vec<String> = r.headers().unwrap().iter().map(str::to_string).collect();
    assert_eq!(got.join(","), header, "{name}'s header");
    r.deserialize()
        .enumerate()
        .map(|(i, row)| row.unwrap_or_else(|e| panic!("{name} row {}: {e}", i + 1)))
        .collect()
}

fn run_json(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("run.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    for key in [
        "covey_version",
        "scenario",
        "scenario_sha256",
        "seed",
        "method",
        "invocation",
        "argv",
    ] {
        assert!(v.get(key).is_some(), "run.json lacks {key}: {text}");
    }
    assert_eq!(v["covey_version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(v["scenario_sha256"].as_str().map(str::len), Some(64));
    // The resolved scenario: every section written out, defaults included.
    for section in ["field", "base", "game", "comms", "physics", "mission"] {
        assert!(v["scenario"][section].is_object(), "scenario.{section}");
    }
    assert!(v["scenario"]["mission"]["trajectory_interval_s"].is_number());
    v
}

#[test]
fn a_mission_writes_tidy_tables_and_schema_valid_events() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    let d = dir.to_str().unwrap();
    covey_ok(&["run", "paper", "--until", "150", "--quiet", "--out", d]);
    assert_eq!(
        file_names(&dir),
        [
            "events.jsonl",
            "members.csv",
            "run.json",
            "summary.json",
            "targets.csv",
            "tasks.csv",
            "timeseries.csv",
            "trajectories.csv"
        ]
    );
    let ts: Vec<TimeseriesRow> = table(
        &dir,
        "timeseries.csv",
        "t_s,searching,leading,waiting,flying,serving,returning,disabled,open_tasks,detected,\
         completed,failed,collisions,near_misses",
    );
    assert!(ts.len() >= 140, "{} timeseries rows", ts.len());
    let tasks: Vec<TaskCsvRow> = table(
        &dir,
        "tasks.csv",
        "task,attempt,leader,members,size,detected_s,formed_s,executed_s,completed,efficiency_factor,\
         collisions,near_misses,mean_impact_speed_mps,target_outcome",
    );
    assert!(!tasks.is_empty(), "no task executed by t = 150 s");
    // Every target once, in id order, a reason for each one not completed, and each task row's
    // target_outcome its target's.
    let targets: Vec<covey::mission::TargetOutcome> =
        table(&dir, "targets.csv", "id,outcome,reason");
    let summary_json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(
        targets.len() as u64,
        summary_json["target_count"].as_u64().unwrap()
    );
    assert_eq!(
        serde_json::to_value(&targets).unwrap(),
        summary_json["targets"],
        "targets.csv is summary.json's targets"
    );
    for t in &targets {
        assert_eq!(
            t.reason.is_none(),
            t.outcome == covey::mission::Outcome::Completed,
            "{t:?}"
        );
    }
    for row in &tasks {
        let target = targets.iter().find(|t| t.id == row.task).unwrap();
        assert_eq!(row.target_outcome, target.outcome);
    }
    let members: Vec<TaskMemberRow> =
        table(&dir, "members.csv", "task,attempt,executed_s,uav,role");
    // The long table is exactly the wide one's `members`, the leader marked.
    let wide: usize = tasks.iter().map(|t| t.members.0.len()).sum();
    assert_eq!(members.len(), wide);
    // `(task, attempt)` names a task row: unique, and the members' integer join key.
    let keys: BTreeSet<(TaskId, u32)> = tasks.iter().map(|t| (t.task, t.attempt)).collect();
    assert_eq!(keys.len(), tasks.len(), "(task, attempt) repeats");
    assert!(tasks.iter().all(|t| t.attempt >= 1));
    for t in &tasks {
        assert!(t.members.0.contains(&t.leader));
        let leaders: Vec<UavId> = members
            .iter()
            .filter(|m| (m.task, m.attempt) == (t.task, t.attempt))
            .filter(|m| m.role == covey::model::Role::Leader)
            .map(|m| m.uav)
            .collect();
        assert_eq!(leaders, [t.leader]);
    }
    let traj: Vec<TrajectoryRow> = table(
        &dir,
        "trajectories.csv",
        "t_s,uav,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,roll_deg,pitch_deg,yaw_deg,state,task",
    );
    // Every UAV sampled every mission.trajectory_interval_s = 1 s, as often as the timeseries
    // (which has one more row, at the end).
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("summary.json")).unwrap()).unwrap();
    let n = summary["uavs"].as_u64().unwrap() as usize;
    let uavs: BTreeSet<UavId> = traj.iter().map(|r| r.uav).collect();
    assert_eq!(uavs.len(), n);
    assert_eq!(
        traj.len(),
        n * (ts.len() - 1),
        "one sample per UAV per second"
    );
    assert!(traj.iter().any(|r| r.task.is_some()));

    let schema: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(
            Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/events.schema.json"),
        )
        .unwrap(),
    )
    .unwrap();
    let mut kinds = BTreeSet::new();
    let text = std::fs::read_to_string(dir.join("events.jsonl")).unwrap();
    for (i, line) in text.lines().enumerate() {
        let v: serde_json::Value = serde_json::from_str(line).unwrap();
        common::schema::check(&schema, &v)
            .unwrap_or_else(|e| panic!("events.jsonl line {}: {e}\n{line}", i + 1));
        kinds.insert(v["kind"].as_str().unwrap().to_string());
    }
    // The schema's kinds are covey's list of them, in the same order.
    let documented: Vec<String> = schema["oneOf"]
        .as_array()
        .unwrap()
        .iter()
        .map(|b| {
            let b = match b.get("$ref").and_then(|r| r.as_str()) {
                Some(r) => &schema["$defs"][r.trim_start_matches("#/$defs/")],
                None => b,
            };
            b["properties"]["kind"]["const"]
                .as_str()
                .unwrap()
                .to_string()
        })
        .collect();
    assert_eq!(
        documented,
        covey::mission::EVENT_KINDS.map(String::from).to_vec()
    );
    for k in [
        "appear",
        "detection",
        "coalition",
        "execution",
        "credit_update",
        "end",
    ] {
        assert!(kinds.contains(k), "no {k} event: {kinds:?}");
    }
    let r = run_json(&dir);
    assert_eq!(r["invocation"]["command"], "run");
    assert_eq!(r["invocation"]["trajectories"], true);
}

#[test]
fn the_schema_rejects_what_the_old_log_wrote() {
    let schema: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(
            Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/events.schema.json"),
        )
        .unwrap(),
    )
    .unwrap();
    let check = |line: &str| common::schema::check(&schema, &serde_json::from_str(line).unwrap());
    assert_eq!(
        check(r#"{"t":1.0,"kind":"appear","task":3,"position":[0.0,1.0,0.0]}"#),
        Ok(())
    );
    for old in [
        // `target` where every other kind says `task`.
        r#"{"t":1.0,"kind":"appear","target":3,"position":[0.0,1.0,0.0]}"#,
        // Positional credit triples.
        r#"{"t":1.0,"kind":"credit_update","task":3,"members":[[1,0.5,1.2]]}"#,
        // An id as a float.
        r#"{"t":1.0,"kind":"arrival","task":3.0,"uav":1}"#,
        // A field that is not the kind's.
        r#"{"t":1.0,"kind":"arrival","task":3,"uav":1,"extra":0}"#,
        r#"{"t":1.0,"kind":"no_such_kind"}"#,
    ] {
        assert!(check(old).is_err(), "accepted {old}");
    }
}

#[test]
fn rounds_write_tidy_tables() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("rounds");
    let d = dir.to_str().unwrap();
    covey_ok(&[
        "rounds",
        "paper",
        "--rounds",
        "3",
        "--compare",
        "closest",
        "--quiet",
        "--out",
        d,
    ]);
    assert_eq!(
        file_names(&dir),
        ["credits.csv", "members.csv", "rounds.csv", "run.json"]
    );
    let rounds: Vec<RoundsCsvRow> = table(
        &dir,
        "rounds.csv",
        "round,method,task,leader,handed_over_from,members,value,efficiency_factor,covers,\
         formed,snr,completed,negotiation_rounds",
    );
    assert!(!rounds.is_empty());
    let text = std::fs::read_to_string(dir.join("rounds.csv")).unwrap();
    assert!(
        text.lines()
            .skip(1)
            .all(|l| l.contains(",\"[") || l.contains(",[")),
        "members as a JSON array: {text}"
    );
    let members: Vec<RoundMemberRow> = table(&dir, "members.csv", "round,method,task,uav,role");
    let wide: usize = rounds.iter().map(|r| r.members.0.len()).sum();
    assert_eq!(members.len(), wide);
    let credits: Vec<CreditCsvRow> = table(
        &dir,
        "credits.csv",
        "round,method,uav,credit,trust,s,f,expected,selfish",
    );
    // Rounds 0..=3 for both methods, the paper's eight UAVs each.
    assert_eq!(credits.len(), 2 * 4 * 8);
    let r = run_json(&dir);
    assert_eq!(r["invocation"]["command"], "rounds");
    assert_eq!(r["invocation"]["compare"], "closest");
}

#[test]
fn trajectories_are_on_for_small_fleets_and_follow_the_flag() {
    let tmp = tempfile::tempdir().unwrap();
    let at = |name: &str| tmp.path().join(name);
    let has = |name: &str| at(name).join("trajectories.csv").is_file();
    // swarm-1k: 1 000 UAVs, above the automatic limit of 100.
    let big = at("big");
    covey_ok(&[
        "run",
        "scenarios/swarm-1k.toml",
        "--until",
        "0.2",
        "--quiet",
        "--out",
        big.to_str().unwrap(),
    ]);
    assert!(!has("big") && big.join("events.jsonl").is_file());
    assert_eq!(run_json(&big)["invocation"]["trajectories"], false);
    let off = at("off");
    covey_ok(&[
        "run",
        "paper",
        "--until",
        "1",
        "--trajectories",
        "off",
        "--quiet",
        "--out",
        off.to_str().unwrap(),
    ]);
    assert!(!has("off"));
    let on = at("on");
    covey_ok(&[
        "run",
        "scenarios/swarm-1k.toml",
        "--until",
        "0.2",
        "--trajectories",
        "on",
        "--quiet",
        "--out",
        on.to_str().unwrap(),
    ]);
    let rows: Vec<TrajectoryRow> = table(
        &on,
        "trajectories.csv",
        "t_s,uav,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,roll_deg,pitch_deg,yaw_deg,state,task",
    );
    assert_eq!(rows.len(), 1000, "one sample (t = dt) of every UAV");
}
