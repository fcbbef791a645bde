//! The scale study in a small configuration: outputs exist and parse, every time is
//! positive, and the log-log plot and slopes are written, all in the `timings*` files (wall-clock)
//! while `raw.csv` and `report.md` hold only what is reproducible. No timing is asserted (STYLE.md:
//! benchmarks are never timed assertions).

use covey::study::scale::{ScaleConfig, TimingRow};
use covey::study::{self, ExecOptions, StudyConfig};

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
    let rows: Vec<TimingRow> = csv::Reader::from_path(dir.path().join("timings.csv"))
        .unwrap()
        .deserialize()
        .collect::<Result<_, _>>()
        .expect("timings.csv reads into its typed rows");
    assert_eq!(rows.len(), 2);
    for r in &rows {
        assert!(r.formation_s > 0.0 && r.step_s > 0.0 && r.steps > 0);
        assert_eq!(r.frame_s, None, "frames off: empty cell");
    }
    for f in [
        "timings_scale.png",
        "timings_scale.svg",
        "timings_scale_wide.png",
        "timings_scale_wide.svg",
    ] {
        assert!(dir.path().join(f).is_file(), "{f}");
    }
    let md = std::fs::read_to_string(dir.path().join("timings_report.md")).unwrap();
    assert!(md.contains("| formation |") && md.contains("| physics step |"));
    assert!(md.contains("standard error") && md.contains("R²"));
}
