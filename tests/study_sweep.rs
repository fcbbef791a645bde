//! `covey study sweep`: a grid over scenario keys. Sharded and merged equals unsharded byte for
//! byte; extending a folder with more seeds and more values reuses every finished run and gives
//! the bytes of a fresh folder; a point that does not validate is a failed run listed in the
//! report with its reason; unknown keys and metrics are refused up front; the CSVs load with a
//! strict reader.

use covey::study::sweep::{Axis, SweepConfig, SweepMode};
use covey::study::{self, ExecOptions, Shard, StudyConfig, StudyError};
use std::path::Path;

fn config(alpha1: &str, seeds: usize) -> SweepConfig {
    SweepConfig {
        scenario_name: "paper".into(),
        scenario: covey::scenario::PAPER_SCENARIO.into(),
        axes: vec![
            alpha1.parse::<Axis>().unwrap(),
            "game.trust=off,filter".parse().unwrap(),
        ],
        seeds,
        mode: SweepMode::Rounds,
        rounds: 4,
        metrics: Vec::new(),
        seed: 3,
    }
}

fn quiet() -> ExecOptions {
    ExecOptions {
        threads: Some(2),
        ..Default::default()
    }
}

/// Every output file (not the run files or shard files), by name, with its bytes.
fn outputs(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut files: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .map(|p| (p.file_name().unwrap().to_string_lossy().into_owned(), p))
        .filter(|(n, _)| !n.starts_with("shard-") && !n.starts_with("timings"))
        .map(|(n, p)| (n, std::fs::read(p).unwrap()))
        .collect();
    files.sort();
    files
}

#[test]
fn sharded_equals_unsharded_and_extending_reuses_every_run() {
    let tmp = tempdir("sweep-shards");
    let whole = tmp.join("whole");
    let c = StudyConfig::Sweep(config("game.alpha1=0.1,0.4", 3));
    let r = study::execute(&c, &whole, &quiet()).unwrap();
    assert_eq!((r.runs, r.ran, r.reused), (12, 12, 0));
    let names: Vec<String> = outputs(&whole).into_iter().map(|(n, _)| n).collect();
    for name in ["raw.csv", "summary.csv", "report.md", "study.json"] {
        assert!(
            names.contains(&name.to_string()),
            "{name} missing: {names:?}"
        );
    }
    assert!(
        names.contains(&"tasks_completed.svg".to_string()),
        "{names:?}"
    );

    // Three shards, merged.
    let sharded = tmp.join("sharded");
    for k in 1..=3 {
        let opts = ExecOptions {
            shard: Some(Shard { k, n: 3 }),
            ..quiet()
        };
        study::execute(&c, &sharded, &opts).unwrap();
    }
    let merged = tmp.join("merged");
    study::merge(&[sharded], &merged, &quiet()).unwrap();
    assert_eq!(outputs(&merged), outputs(&whole));

    // Extended: more values of both kinds and more seeds. Only the new runs run, and the folder
    // ends as a fresh one would.
    let bigger = StudyConfig::Sweep(config("game.alpha1=0.1,0.2,0.4", 5));
    let r = study::execute(&bigger, &whole, &quiet()).unwrap();
    assert_eq!((r.runs, r.reused, r.ran), (30, 12, 18));
    assert!(r.redone.is_empty(), "{:?}", r.redone);
    let fresh = tmp.join("fresh");
    study::execute(&bigger, &fresh, &quiet()).unwrap();
    assert_eq!(outputs(&whole), outputs(&fresh));

    // Another scenario in the same folder is refused, not mixed in.
    let mut other = config("game.alpha1=0.1", 1);
    other.rounds = 5;
    assert!(matches!(
        study::execute(&StudyConfig::Sweep(other), &whole, &quiet()),
        Err(StudyError::ConfigMismatch { .. })
    ));
}

#[test]
fn failed_points_are_listed_and_the_csvs_are_strict() {
    let tmp = tempdir("sweep-failed");
    let mut c = config("game.alpha1=0.2", 2);
    c.axes.push("game.alpha5=0,-1".parse().unwrap());
    study::execute(&StudyConfig::Sweep(c.clone()), &tmp, &quiet()).unwrap();
    let report = std::fs::read_to_string(tmp.join("report.md")).unwrap();
    assert!(
        report.contains("**failed**: paper: game.alpha5: expected a number in [0, 1e12]"),
        "{report}"
    );
    // raw.csv: the header names every axis and metric; each cell parses as its type.
    let mut raw = csv::Reader::from_path(tmp.join("raw.csv")).unwrap();
    let header: Vec<String> = raw.headers().unwrap().iter().map(String::from).collect();
    let metrics = SweepMode::Rounds.metrics();
    assert_eq!(
        &header[..9],
        [
            "point",
            "game.alpha1",
            "game.trust",
            "game.alpha5",
            "replicate",
            "scenario_seed",
            "status",
            "executed",
            "reason"
        ]
    );
    assert_eq!(&header[9..], metrics);
    let (mut ok, mut failed) = (0, 0);
    for row in raw.records() {
        let row = row.unwrap();
        assert_eq!(row.len(), header.len());
        row[0].parse::<usize>().unwrap();
        row[4].parse::<usize>().unwrap();
        row[5].parse::<u64>().unwrap();
        match &row[6] {
            "ok" => {
                ok += 1;
                row[7].parse::<u32>().unwrap();
                assert!(row[8].is_empty());
                for cell in row.iter().skip(9) {
                    assert!(cell.is_empty() || cell.parse::<f64>().unwrap().is_finite());
                }
                assert!(!row[9].is_empty(), "tasks is always defined");
            }
            "failed" => {
                failed += 1;
                assert_eq!(&row[3], "-1");
                assert!(row[8].contains("alpha5"));
                assert!(row.iter().skip(9).all(str::is_empty));
            }
            s => panic!("status {s}"),
        }
    }
    assert_eq!((ok, failed), (4, 4));
    // summary.csv: one row per point and metric, the failed points with n = 0.
    let mut sum = csv::Reader::from_path(tmp.join("summary.csv")).unwrap();
    let rows: Vec<csv::StringRecord> = sum.records().map(|r| r.unwrap()).collect();
    assert_eq!(rows.len(), 4 * metrics.len());
    for row in &rows {
        let failed: usize = row[6].parse().unwrap();
        let n: usize = row[7].parse().unwrap();
        assert_eq!(n + failed, 2, "{row:?}");
        if n > 0 {
            let (mean, lo, hi): (f64, f64, f64) = (
                row[8].parse().unwrap(),
                row[10].parse().unwrap(),
                row[11].parse().unwrap(),
            );
            assert!(lo <= mean && mean <= hi, "{row:?}");
        }
    }
}

#[test]
fn bad_keys_values_and_metrics_are_refused_up_front() {
    let tmp = tempdir("sweep-bad");
    let run = |c: SweepConfig| study::execute(&StudyConfig::Sweep(c), &tmp, &quiet());
    let e = run(config("game.alpah1=0.1", 1)).unwrap_err().to_string();
    assert!(
        e.contains("--set game.alpah1=0.1: unknown field `alpah1`"),
        "{e}"
    );
    let e = run(config("game.alpha1=abc", 1)).unwrap_err().to_string();
    assert!(e.contains("--set game.alpha1=abc: invalid type"), "{e}");
    let mut c = config("game.alpha1=0.1", 1);
    c.metrics = vec!["collisions".into()];
    let e = run(c).unwrap_err().to_string();
    assert!(
        e.contains("--metric collisions: not a rounds metric"),
        "{e}"
    );
    let e = run(config("scenario.seed=1,2", 1)).unwrap_err().to_string();
    assert!(e.contains("--set scenario.seed"), "{e}");
    assert!("uav.id=1".parse::<Axis>().is_ok());
    let e = run(config("uav.id=1", 1)).unwrap_err().to_string();
    assert!(e.contains("is not a table"), "{e}");
    assert!(!tmp.join("raw.csv").exists());
}

#[test]
fn a_mission_sweep_runs_the_physics() {
    let tmp = tempdir("sweep-mission");
    let c = SweepConfig {
        axes: vec!["mission.duration_s=20,40".parse().unwrap()],
        mode: SweepMode::Mission,
        seeds: 1,
        metrics: vec!["sim_time_s".into(), "targets_detected".into()],
        ..config("game.alpha1=0.2", 1)
    };
    study::execute(&StudyConfig::Sweep(c), &tmp, &quiet()).unwrap();
    let text = std::fs::read_to_string(tmp.join("raw.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "point,mission.duration_s,replicate,scenario_seed,status,executed,reason,sim_time_s,targets_detected"
    );
    let ends: Vec<f64> = lines
        .map(|l| l.split(',').nth(7).unwrap().parse().unwrap())
        .collect();
    assert_eq!(ends.len(), 2);
    assert!(
        (ends[0] - 20.0).abs() < 0.1 && (ends[1] - 40.0).abs() < 0.1,
        "{ends:?}"
    );
}

fn tempdir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("covey-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Issue 49: with too few seeds to tell the points apart the report says so per metric, with
/// the seeds that would do; a metric whose points do not differ at all (the tasks drawn, the
/// same at every point) gets no warning.
#[test]
fn the_report_warns_per_metric_when_the_intervals_hide_the_differences() {
    let dir = tempfile::tempdir().unwrap();
    let r = study::execute(
        &StudyConfig::Sweep(config("game.alpha1=0.5,2", 3)),
        dir.path(),
        &quiet(),
    );
    r.expect("sweep runs");
    let report = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
    let warned: Vec<&str> = report
        .lines()
        .filter(|l| l.starts_with("**Too few seeds for `"))
        .collect();
    assert!(!warned.is_empty(), "{report}");
    for w in &warned {
        assert!(w.contains("With 3 seeds") && w.contains("seeds"), "{w}");
    }
    assert!(
        !report.contains("**Too few seeds for `tasks`.**"),
        "the tasks drawn are the same at every point: {report}"
    );
}
