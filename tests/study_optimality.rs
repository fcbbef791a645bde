//! The optimality study in a small configuration: outputs exist and parse,
//! `exhaustive` is never beaten (gap 0 up to rounding), no method's value exceeds the optimum,
//! every method has a row per instance, and the run times are only in the `timings*` files. (No ordering of merge-and-split against the
//! baselines is asserted: as a local optimum it can miss coverage that `closest` reaches.)

mod common;

use common::cli::read_csv;
use covey::study::optimality::{
    OptimalityConfig, PaperRow, RawRow, SummaryRow, TimingPaperRow, TimingRow,
};
use covey::study::{self, ExecOptions, StudyConfig};

/// Reads a CSV strictly into its row struct: every column typed, every row complete.
use std::collections::BTreeMap;

#[test]
fn merge_and_split_against_the_optimum() {
    let dir = tempfile::tempdir().unwrap();
    let config = StudyConfig::Optimality(OptimalityConfig {
        seed: 5,
        bidders: vec![4, 7],
        instances: 4,
        paper_seeds: vec![7],
        paper_rounds: 3,
    });
    let r = study::execute(&config, dir.path(), &ExecOptions::default()).expect("study runs");
    assert_eq!(r.runs, 9);
    for f in [
        "raw.csv",
        "summary.csv",
        "report.md",
        "optimality_gap.png",
        "optimality_gap.svg",
        "optimality_ef.png",
        "optimality_coverage.svg",
        "optimality_coverage_of_exhaustive.png",
        "paper.csv",
        "timings_paper.csv",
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
    assert_eq!(summary.len(), 5 * 2);
    for s in &summary {
        assert!(
            s.ef_ci95 > 0.0 || s.ef_all_equal,
            "a zero-width CI says why: {s:?}"
        );
    }
    assert_eq!(gap.len(), 5);
    assert!(gap.values().all(|v| v.len() == 8));
    assert!(!dir.path().join("optimality_time.png").exists());
    // merge-split-plus is never below merge-split on the same instance.
    for (ms, plus) in raw
        .iter()
        .filter(|r| r.method == "merge-split")
        .zip(raw.iter().filter(|r| r.method == "merge-split-plus"))
    {
        assert_eq!(ms.run, plus.run);
        assert!(plus.value >= ms.value, "{plus:?} below {ms:?}");
    }
    let paper: Vec<PaperRow> = read_csv(&dir.path().join("paper.csv"));
    assert_eq!(paper.len(), 5, "one row per method for the one seed");
    for p in &paper {
        assert_eq!((p.seed, p.rounds), (7, 3));
        assert!(p.covered <= p.tasks && p.covered_where_exhaustive_covers <= p.exhaustive_covered);
        if p.method == "exhaustive" {
            assert_eq!(p.covered, p.exhaustive_covered);
        }
    }
    let report = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
    assert!(
        report.contains("## The paper scenario's rounds"),
        "{report}"
    );
    let timed: Vec<TimingPaperRow> = read_csv(&dir.path().join("timings_paper.csv"));
    assert_eq!(timed.len(), 5);
    for f in ["raw.csv", "summary.csv", "paper.csv", "report.md"] {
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

/// The must-hold in small: on random instances (bidders 4, 8, 12; 60 each)
/// merge-split-plus covers at least 99 % of what `exhaustive` covers, with median gap 0. The
/// full-size figure (bidders 4–20, 200 each) is in docs/studies.md, from a release run.
#[test]
fn merge_split_plus_covers_what_exhaustive_covers() {
    let dir = tempfile::tempdir().unwrap();
    let config = StudyConfig::Optimality(OptimalityConfig {
        seed: 1,
        bidders: vec![4, 8, 12],
        instances: 60,
        paper_seeds: vec![],
        paper_rounds: 30,
    });
    study::execute(&config, dir.path(), &ExecOptions::default()).expect("study runs");
    let summary: Vec<SummaryRow> = read_csv(&dir.path().join("summary.csv"));
    let row = |m: &str, n: usize| {
        summary
            .iter()
            .find(|s| s.method == m && s.bidders == n)
            .unwrap_or_else(|| panic!("{m} {n}"))
            .clone()
    };
    let (mut covered, mut of) = (0.0, 0usize);
    for n in [4, 8, 12] {
        let plus = row("merge-split-plus", n);
        let ms = row("merge-split", n);
        let k = plus.exhaustive_covered.expect("exhaustive ran");
        if let Some(r) = plus.coverage_of_exhaustive {
            covered += r * k as f64;
            of += k;
        }
        assert_eq!(plus.median_value_gap, 0.0, "{plus:?}");
        assert!(
            plus.mean_value_gap <= ms.mean_value_gap,
            "{plus:?} vs {ms:?}"
        );
    }
    assert!(of > 20, "too few covered instances to say anything: {of}");
    assert!(
        covered >= 0.99 * of as f64,
        "merge-split-plus covers {covered} of the {of} instances exhaustive covers"
    );
}
