//! Determinism of the mission: the same scenario and seed give byte-identical
//! `events.jsonl` and `timeseries.csv` on repeat runs and with any thread count (point bodies,
//! and quadrotors beside them under ORCA); and the
//! `covey run` command line writes its files, benchmarks, and rejects bad input with exit 2.

mod common;

use common::cli::{covey, stderr, stdout};
use covey::runs::{run_to_dir, Request, RunOutput};
use covey::scenario::provenance::{Invocation, RunRecord};
use covey::scenario::{self, Overrides};

/// 120 UAVs in two templates, targets arriving every 2 s, random-walk targets, random-waypoint
/// search, collisions counted, credits updated on shortfalls too: enough traffic that any order
/// dependence would show.
const BUSY: &str = r#"
[scenario]
name = "busy"
seed = 11
[field]
radius_m = 600.0
altitude_min_m = 30.0
altitude_max_m = 60.0
[[resource]]
name = "a"
[[resource]]
name = "b"
[game]
kappa = 3.0
snr_threshold = 0.01
credit_on_shortfall = "update"
[mission]
duration_s = 40.0
search = "random_waypoint"
approach = "direct"
end_when_done = false
[[uav]]
count = 70
speed_mps = [8.0, 14.0]
resources = [[0.2, 1.0], [0.0, 0.5]]
sensing_radius_m = 90.0
[[uav]]
count = 50
resources = [[0.0, 0.4], [0.3, 1.2]]
behaviour = "selfish"
withholding = 0.5
sensing_radius_m = 90.0
[target_generator]
count = 20
interval_s = 2.0
requirement = [[0.5, 1.5], [0.5, 1.5]]
motion = { kind = "random_walk", sigma_mps = 0.5 }
"#;

fn run(threads: usize, dir: &std::path::Path) -> (Vec<u8>, Vec<u8>) {
    run_edited(threads, dir, |_| {})
}

/// [`run`] of BUSY edited by `edit`.
fn run_edited(
    threads: usize,
    dir: &std::path::Path,
    edit: impl FnOnce(&mut scenario::ScenarioFile),
) -> (Vec<u8>, Vec<u8>) {
    let s = scenario::parse(BUSY, "busy.toml")
        .unwrap()
        .edited(edit)
        .unwrap();
    let request = Request::new(s, &Overrides::default())
        .unwrap()
        .threads(threads, "threads")
        .unwrap();
    let record = RunRecord::new(
        request.scenario(),
        Invocation::Run {
            until_s: None,
            trajectories: true,
        },
        Vec::new(),
    );
    let out = RunOutput {
        dir,
        record: &record,
        trajectories: true,
        show_progress: false,
    };
    run_to_dir(&request, out, || false).unwrap();
    (
        std::fs::read(dir.join("events.jsonl")).unwrap(),
        [
            std::fs::read(dir.join("timeseries.csv")).unwrap(),
            std::fs::read(dir.join("trajectories.csv")).unwrap(),
        ]
        .concat(),
    )
}

#[test]
fn events_are_byte_identical_on_repeat_and_across_thread_counts() {
    let tmp = tempfile::tempdir().unwrap();
    let (e1, t1) = run(1, &tmp.path().join("a"));
    let (e2, t2) = run(1, &tmp.path().join("b"));
    let (e3, t3) = run(3, &tmp.path().join("c"));
    let lines = e1.iter().filter(|&&b| b == b'\n').count();
    assert!(
        lines > 200,
        "the scenario is busy enough to test anything: {lines} events"
    );
    let text = String::from_utf8(e1.clone()).unwrap();
    for kind in [
        "detection",
        "bid",
        "coalition",
        "arrival",
        "execution",
        "credit_update",
        "trust_update",
    ] {
        assert!(
            text.contains(&format!("\"kind\":\"{kind}\"")),
            "no {kind} event"
        );
    }
    assert!(e1 == e2 && t1 == t2, "repeat run differs");
    assert!(e1 == e3 && t1 == t3, "3 threads differ from 1");
}

#[test]
fn orca_and_quadrotors_are_byte_identical_on_repeat_and_across_thread_counts() {
    let tmp = tempfile::tempdir().unwrap();
    repeat_and_threads(&tmp, orca_and_quadrotors);
}

/// BUSY under ORCA for 15 s, half the fleet quadrotors (f450), half point bodies: both
/// controllers, one ORCA.
fn orca_and_quadrotors(f: &mut scenario::ScenarioFile) {
    f.mission.avoidance = scenario::Avoidance::Orca;
    f.mission.duration_s = 15.0;
    f.uav[1].model = Some(covey::physics::PhysicsModel::Quadrotor);
    f.uav[1].airframe = Some(scenario::AirframeChoice::Named(
        covey::physics::AirframeName::F450,
    ));
    f.uav[1].speed_mps = scenario::Amount::Fixed(10.0);
}

/// BUSY edited by `edit`, run twice on one thread and once on three: the same bytes. Returns
/// the events of the first run.
fn repeat_and_threads(
    tmp: &tempfile::TempDir,
    edit: impl Fn(&mut scenario::ScenarioFile) + Copy,
) -> Vec<u8> {
    let (e1, t1) = run_edited(1, &tmp.path().join("a"), edit);
    let (e2, t2) = run_edited(1, &tmp.path().join("b"), edit);
    let (e3, t3) = run_edited(3, &tmp.path().join("c"), edit);
    let text = String::from_utf8(e1.clone()).unwrap();
    assert!(text.contains("\"kind\":\"coalition\""), "busy enough");
    assert!(e1 == e2 && t1 == t2, "repeat run differs");
    assert!(e1 == e3 && t1 == t3, "3 threads differ from 1");
    e1
}

/// Level of detail on (issue 34): byte-identical on repeat and at any thread count, with point
/// bodies, quadrotors and ORCA together; and a run of the same kind as with it off.
#[test]
fn level_of_detail_is_byte_identical_on_repeat_and_across_thread_counts() {
    let tmp = tempfile::tempdir().unwrap();
    let edit = |f: &mut scenario::ScenarioFile| {
        orca_and_quadrotors(f);
        f.physics.level_of_detail = covey::physics::LevelOfDetail::Auto;
    };
    let e1 = repeat_and_threads(&tmp, edit);
    // The same run with level of detail off is another run (the free flight is covey's
    // integrator, not Rapier's solver: the last digits differ), of the same kind.
    let (off, _) = run_edited(1, &tmp.path().join("d"), |f| {
        edit(f);
        f.physics.level_of_detail = covey::physics::LevelOfDetail::Off;
    });
    assert!(
        e1 != off,
        "level of detail changed no bit: no UAV flew outside Rapier"
    );
    let count = |b: &[u8], kind: &str| {
        String::from_utf8_lossy(b)
            .matches(&format!("\"kind\":\"{kind}\""))
            .count()
    };
    for kind in ["detection", "coalition", "execution"] {
        let (a, o) = (count(&e1, kind), count(&off, kind));
        assert!(
            a.abs_diff(o) * 4 <= o.max(4),
            "{kind}: {a} with level of detail against {o} without"
        );
    }
}

#[test]
fn covey_run_writes_its_files_and_benchmarks() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("paper");
    let o = covey(&[
        "run",
        "paper",
        "--until",
        "60",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["scenario"], "paper");
    assert!((summary["sim_time_s"].as_f64().unwrap() - 60.0).abs() < 1e-6);
    let ts = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    assert!(ts.starts_with("t_s,searching,leading,waiting,flying"));
    assert_eq!(
        ts.lines().count(),
        1 + 61 + 1,
        "a row a second from 0 to 60, and the final row"
    );
    for line in std::fs::read_to_string(out.join("events.jsonl"))
        .unwrap()
        .lines()
    {
        let v: serde_json::Value = serde_json::from_str(line).unwrap();
        assert!(v["t"].is_f64() && v["kind"].is_string(), "{line}");
    }
    assert!(!out.join("events.jsonl.part").exists());

    let o = covey(&["run", "paper", "--bench", "--until", "5"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(text.contains("bare rapier"), "{text}");
    assert!(
        text.lines()
            .last()
            .unwrap()
            .starts_with("real-time factor: "),
        "{text}"
    );
    // Issue 34: with level of detail on and the naive loop, the three pinned lines are each the
    // only line holding their words, and the new figures have lines of their own.
    let o = covey(&[
        "run",
        "paper",
        "--bench",
        "--until",
        "5",
        "--level-of-detail",
        "auto",
        "--bench-naive",
        "0.5",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    let holding = |words: &str| text.lines().filter(|l| l.contains(words)).count();
    assert_eq!(holding("real-time factor: "), 1, "{text}");
    assert_eq!(holding("mission / bare wall time: "), 1, "{text}");
    assert_eq!(
        text.lines()
            .filter(|l| l.starts_with("mission (") && l.contains(" µs/step"))
            .count(),
        1,
        "{text}"
    );
    for line in [
        "level of detail: ",
        "naive rapier loop (8 balls",
        "mission against the naive loop: ",
    ] {
        assert_eq!(holding(line), 1, "{line}: {text}");
    }
}

#[test]
fn covey_run_rejects_bad_input_with_exit_2() {
    let tmp = tempfile::tempdir().unwrap();
    let bad = tmp.path().join("bad.toml");
    std::fs::write(&bad, "[scenario]\nname = \"x\"\n[physics]\ndt_s = 0.5\n[[resource]]\nname = \"r\"\n[[uav]]\nresources = [1.0]\n").unwrap();
    let o = covey(&[
        "run",
        bad.to_str().unwrap(),
        "--out",
        tmp.path().to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(
        err.contains("bad.toml:4:") && err.contains("physics.dt_s"),
        "{err}"
    );
    for args in [
        ["--until", "-3"],
        ["--threads", "0"],
        ["--approach", "sideways"],
    ] {
        let mut a = vec!["run", "paper"];
        a.extend(args);
        let o = covey(&a);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
    }
}
