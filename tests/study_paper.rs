//! The paper study in a small configuration: its outputs exist and parse, Table 1 has
//! a row per required resource, merge-and-split's E.F. is closer to 1 than `closest`'s, the
//! selfish followers end with less credit than the cooperative ones, every CSV reads into its typed
//! row struct, every figure is written at both widths, and (with a GPU adapter, or Mesa lavapipe)
//! Fig. 2's scene picture is rendered.

#[cfg(feature = "render")]
mod common;

use common::cli::read_csv;

/// Whether Fig. 2 can be rendered: with the `render` feature, a GPU adapter or an explicit
/// `COVEY_SKIP_GPU_TESTS=1` opt-out (no adapter and no opt-out fails, saying what to install).
fn render_available() -> bool {
    #[cfg(feature = "render")]
    return common::gpu().is_some();
    #[cfg(not(feature = "render"))]
    return false;
}

use covey::study::paper::{CreditRow, Fig3Row, PairedRow, PaperConfig, TableRow};
use covey::study::{self, ExecOptions, StudyConfig};
use std::collections::BTreeMap;

/// Reads a CSV strictly into its row struct: every column typed, every row complete.

#[test]
fn the_paper_study_points_the_paper_s_way() {
    let render = render_available();
    let dir = tempfile::tempdir().unwrap();
    let config = StudyConfig::Paper(PaperConfig {
        scenario: "paper".into(),
        seed: 7,
        seeds: 3,
        rounds: 30,
        render,
    });
    let r = study::execute(&config, dir.path(), &ExecOptions::default()).expect("study runs");
    assert_eq!((r.runs, r.ran, r.reused), (3, 3, 0));
    for f in [
        "table1.md",
        "table1.csv",
        "fig2_coalitions.png",
        "fig2_coalitions.svg",
        "fig2_coalitions_wide.png",
        "fig2_coalitions_wide.svg",
        "fig3_efficiency.csv",
        "fig3_paired.csv",
        "fig3_efficiency.png",
        "fig3_efficiency.svg",
        "fig3_efficiency_wide.png",
        "fig3_efficiency_wide.svg",
        "fig4_credits.csv",
        "fig4_selfish_share.csv",
        "fig4_credits.png",
        "fig4_credits.svg",
        "fig4_credits_wide.png",
        "fig4_credits_wide.svg",
        "report.md",
    ] {
        let p = dir.path().join(f);
        assert!(p.is_file(), "{f} written");
        if f.ends_with(".png") {
            assert_eq!(&std::fs::read(&p).unwrap()[1..4], b"PNG", "{f} is a PNG");
        }
        if f.ends_with(".svg") {
            assert!(std::fs::read_to_string(&p).unwrap().starts_with("<svg"));
        }
    }
    #[cfg(feature = "render")]
    if render {
        let (size, _) = covey::render::read_png(&dir.path().join("fig2_scene.png"))
            .expect("Fig. 2's scene picture is a PNG");
        assert_eq!(size, [1600, 900], "Fig. 2's scene is rendered for print");
    }

    // Table 1: five resources per coalition, ratios = available / required.
    let table: Vec<TableRow> = read_csv(&dir.path().join("table1.csv"));
    assert!(
        table.len() >= 5 && table.len() % 5 == 0,
        "{} rows",
        table.len()
    );
    for row in &table {
        assert!((row.available / row.required - row.ratio).abs() < 1e-9);
        // The label keeps its commas: the writer quotes the cell.
        assert!(row.coalition.starts_with('S') && row.coalition.contains("{U"));
    }
    assert!(table.iter().any(|r| r.coalition.contains(',')), "{table:?}");

    // Fig. 3: the proposed E.F. is closer to 1 than closest's.
    let mut ef: BTreeMap<String, Vec<f64>> = BTreeMap::new();
    for row in read_csv::<Fig3Row>(&dir.path().join("fig3_efficiency.csv")) {
        if let Some(e) = row.efficiency_factor {
            ef.entry(row.method.clone()).or_default().push(e);
        }
    }
    let paired: Vec<PairedRow> = read_csv(&dir.path().join("fig3_paired.csv"));
    assert_eq!(paired.len(), 30, "a paired difference per round");
    assert!(paired
        .iter()
        .all(|p| p.runs <= 3 && (p.ci95 > 0.0 || p.all_equal || p.runs < 2)));
    let dist = |m: &str| {
        let v = &ef[m];
        v.iter().map(|e| (e - 1.0).abs()).sum::<f64>() / v.len() as f64
    };
    assert!(
        dist("merge-split") < dist("closest"),
        "mean |E.F. − 1|: merge-split {} vs closest {}",
        dist("merge-split"),
        dist("closest")
    );

    // Fig. 4: selfish followers' final credits below the cooperative ones'.
    let rows: Vec<CreditRow> = read_csv(&dir.path().join("fig4_credits.csv"));
    let last = rows.iter().map(|r| r.round).max().unwrap();
    assert_eq!(last, 30);
    let mean = |selfish: bool| {
        let v: Vec<f64> = rows
            .iter()
            .filter(|r| r.round == last && r.selfish == selfish)
            .map(|r| r.credit)
            .collect();
        assert!(!v.is_empty());
        v.iter().sum::<f64>() / v.len() as f64
    };
    assert!(
        mean(true) < mean(false),
        "selfish {} vs cooperative {}",
        mean(true),
        mean(false)
    );
    let uavs: std::collections::BTreeSet<covey::model::UavId> =
        rows.iter().map(|r| r.uav).collect();
    assert_eq!(uavs.len(), 6, "the six followers");

    let report = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
    assert!(report.contains("1.11") && report.contains("1.00, 1.03, 1.16, 1.02, 1.33"));
}

/// Issue 49: with 3 seeds Fig. 3's intervals are wider than the difference they show, and the
/// report says so first, with the seeds that would do; with 20 it does not.
#[test]
fn the_report_warns_when_too_few_seeds_leave_the_bands_wider_than_the_effect() {
    let report = |seeds: usize| {
        let dir = tempfile::tempdir().unwrap();
        let config = StudyConfig::Paper(PaperConfig {
            scenario: "paper".into(),
            seed: 7,
            seeds,
            rounds: 30,
            render: false,
        });
        study::execute(&config, dir.path(), &ExecOptions::default()).expect("study runs");
        std::fs::read_to_string(dir.path().join("report.md")).unwrap()
    };
    let few = report(3);
    let warning = few
        .lines()
        .find(|l| l.starts_with("**Too few seeds for Fig. 3's intervals.**"))
        .unwrap_or_else(|| panic!("no warning:\n{few}"));
    assert!(
        warning.contains("With 3 seeds") && warning.contains("`--seeds "),
        "{warning}"
    );
    assert!(!report(20).contains("Too few seeds"));
}

/// Issue 49: `fig4_rescale` and `raw_credit` show what the min–max rescale does to Fig. 4a:
/// never rescaled, a selfish follower (who delivers nothing, so earns nothing) keeps its
/// starting credit and every follower's credit only grows, while the rescaled one stays in
/// [0, 1] and puts the selfish at 0 from round 4 on.
#[test]
fn fig4_rescale_shows_the_credit_before_and_after_the_rescale() {
    let dir = tempfile::tempdir().unwrap();
    let config = StudyConfig::Paper(PaperConfig {
        scenario: "paper".into(),
        seed: 7,
        seeds: 3,
        rounds: 12,
        render: false,
    });
    study::execute(&config, dir.path(), &ExecOptions::default()).expect("study runs");
    for f in [
        "fig4_rescale.png",
        "fig4_rescale.svg",
        "fig4_rescale_wide.png",
    ] {
        assert!(dir.path().join(f).is_file(), "{f}");
    }
    let rows: Vec<CreditRow> = read_csv(&dir.path().join("fig4_credits.csv"));
    let mut last: std::collections::BTreeMap<(usize, u32), f64> = Default::default();
    let mut grew = false;
    for r in &rows {
        assert!((0.0..=1.0).contains(&r.credit), "{r:?}");
        if r.selfish {
            assert_eq!(r.raw_credit, 1.0, "a selfish follower earns nothing: {r:?}");
        }
        if r.selfish && r.round >= 4 {
            assert_eq!(r.credit, 0.0, "{r:?}");
        }
        if let Some(&before) = last.get(&(r.run, r.uav.get())) {
            assert!(
                r.raw_credit >= before - 1e-12,
                "never rescaled, it only grows: {r:?}"
            );
            grew |= r.raw_credit > before;
        }
        last.insert((r.run, r.uav.get()), r.raw_credit);
    }
    assert!(grew, "cooperative followers earn");
}
