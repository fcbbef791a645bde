//! The scale study in a small configuration: outputs exist and parse, every time is
//! positive, and the log-log plot and slopes are written, all in the `timings*` files (wall-clock)
//! while `raw.csv` and `report.md` hold only what is reproducible. No timing is asserted (STYLE.md:
//! benchmarks are never timed assertions).

use covey::study::{self, scale::ScaleConfig, ExecOptions, StudyConfig};

#[test]
fn scale_study_writes_times_and_slopes() {
    let dir = tempfile::tempdir().unwrap();
    let config = StudyConfig::Scale(ScaleConfig {
        seed: 2,
        fleet_sizes: vec![4, 16],
        sim_s: 1.0,
        formation_reps: 1,
        frames: false,
    });
    study::execute(&config, dir.path(), &ExecOptions::default()).expect("study runs");
    let raw = std::fs::read_to_string(dir.path().join("raw.csv")).unwrap();
    assert_eq!(raw, "run,fleet,steps\n0,4,240\n1,16,240\n");
    let raw = std::fs::read_to_string(dir.path().join("timings.csv")).unwrap();
    let rows: Vec<Vec<&str>> = raw
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 2);
    for r in &rows {
        assert!(r[2].parse::<f64>().unwrap() > 0.0 && r[3].parse::<f64>().unwrap() > 0.0);
        assert!(r[4].parse::<u64>().unwrap() > 0);
    }
    assert!(
        dir.path().join("timings_scale.png").is_file()
            && dir.path().join("timings_scale.svg").is_file()
    );
    let md = std::fs::read_to_string(dir.path().join("timings_report.md")).unwrap();
    assert!(md.contains("| formation |") && md.contains("| physics step |"));
}
