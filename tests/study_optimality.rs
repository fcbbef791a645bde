//! The optimality study in a small configuration: outputs exist and parse,
//! `exhaustive` is never beaten (gap 0 up to rounding), no method's value exceeds the optimum,
//! every method has a row per instance, and the run times are only in the `timings*` files. (No ordering of merge-and-split against the
//! baselines is asserted: as a local optimum it can miss coverage that `closest` reaches.)

use covey::study::{self, optimality::OptimalityConfig, ExecOptions, StudyConfig};
use std::collections::BTreeMap;

#[test]
fn merge_and_split_against_the_optimum() {
    let dir = tempfile::tempdir().unwrap();
    let config = StudyConfig::Optimality(OptimalityConfig {
        seed: 5,
        bidders: vec![4, 7],
        instances: 4,
    });
    let r = study::execute(&config, dir.path(), &ExecOptions::default()).expect("study runs");
    assert_eq!(r.runs, 8);
    for f in [
        "raw.csv",
        "summary.csv",
        "report.md",
        "optimality_gap.png",
        "optimality_gap.svg",
        "optimality_ef.png",
        "optimality_coverage.svg",
        "timings.csv",
        "timings_summary.csv",
        "timings_optimality.png",
        "timings_optimality.svg",
    ] {
        assert!(dir.path().join(f).is_file(), "{f} written");
    }
    let raw = std::fs::read_to_string(dir.path().join("raw.csv")).unwrap();
    let mut gap: BTreeMap<String, Vec<f64>> = BTreeMap::new();
    for l in raw.lines().skip(1) {
        let c: Vec<&str> = l.split(',').collect();
        assert_eq!(c.len(), 9, "{l}");
        let g: f64 = c[4].parse().unwrap();
        assert!(g >= 0.0, "{l}");
        if c[2] == "exhaustive" {
            assert!(g < 1e-9, "nothing beats the optimum (up to rounding): {l}");
        }
        gap.entry(c[2].to_string()).or_default().push(g);
    }
    assert_eq!(gap.len(), 4);
    assert!(gap.values().all(|v| v.len() == 8));
    assert!(!dir.path().join("optimality_time.png").exists());
    for f in ["raw.csv", "summary.csv", "report.md"] {
        let text = std::fs::read_to_string(dir.path().join(f)).unwrap();
        assert!(
            !text.contains("time_us") && !text.contains("µs"),
            "{f}: {text}"
        );
    }
    let timings = std::fs::read_to_string(dir.path().join("timings.csv")).unwrap();
    let rows: Vec<&str> = timings.lines().skip(1).collect();
    assert_eq!(rows.len(), raw.lines().count() - 1, "a time per raw row");
    assert!(rows
        .iter()
        .all(|l| l.rsplit(',').next().unwrap().parse::<f64>().unwrap() >= 0.0));
}
