//! The optimality study in a small configuration: outputs exist and parse,
//! `exhaustive` is never beaten (gap 0 up to rounding), no method's value exceeds the optimum,
//! every method has a row per instance, and the run times are only in the `timings*` files. (No ordering of merge-and-split against the
//! baselines is asserted: as a local optimum it can miss coverage that `closest` reaches.)

use covey::study::optimality::{OptimalityConfig, RawRow, SummaryRow, TimingRow};
use covey::study::{self, ExecOptions, StudyConfig};

/// Reads a CSV strictly into its row struct: every column typed, every row complete.
fn read_csv<R: serde::de::DeserializeOwned>(path: &std::path::Path) -> Vec<R> {
    csv::Reader::from_path(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .deserialize()
        .collect::<Result<_, _>>()
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}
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
    let raw: Vec<RawRow> = read_csv(&dir.path().join("raw.csv"));
    let mut gap: BTreeMap<String, Vec<f64>> = BTreeMap::new();
    for r in &raw {
        assert!(r.value_gap >= 0.0, "{r:?}");
        if r.method == "exhaustive" {
            assert!(
                r.value_gap < 1e-9,
                "nothing beats the optimum (up to rounding): {r:?}"
            );
        }
        gap.entry(r.method.clone()).or_default().push(r.value_gap);
    }
    let summary: Vec<SummaryRow> = read_csv(&dir.path().join("summary.csv"));
    assert_eq!(summary.len(), 4 * 2);
    for s in &summary {
        assert!(
            s.ef_ci95 > 0.0 || s.ef_all_equal,
            "a zero-width CI says why: {s:?}"
        );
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
    let rows: Vec<TimingRow> = read_csv(&dir.path().join("timings.csv"));
    assert_eq!(rows.len(), raw.len(), "a time per raw row");
    assert!(rows.iter().all(|r| r.time_us >= 0.0));
}
