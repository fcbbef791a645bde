//! The collision study in a small configuration: its outputs exist and parse, under
//! `direct` collisions per task do not decrease with coalition size, and the fitted
//! collision-cost curve is written in the form the value function's α5 term reads
//! (`[game] collision_cost = [..]`, MODEL.md §3), non-decreasing, with the effect run reported.

mod common;

use common::cli::read_csv;
use covey::scenario::Approach;
use covey::study::collisions::{CollisionsConfig, RawRow, SummaryRow};
use covey::study::{self, ExecOptions, StudyConfig};

/// Reads a CSV strictly into its row struct: every column typed, every row complete.

#[test]
fn collisions_per_task_grow_with_coalition_size_under_direct() {
    let dir = tempfile::tempdir().unwrap();
    let config = StudyConfig::Collisions(CollisionsConfig {
        seed: 3,
        sizes: vec![2, 8],
        approaches: vec![Approach::Direct],
        speeds_mps: vec![10.0],
        radii_m: vec![0.5],
        replicates: 2,
        duration_s: 90.0,
        fit: true,
        alpha5: 0.05,
        ..CollisionsConfig::default()
    });
    let r = study::execute(&config, dir.path(), &ExecOptions::default()).expect("study runs");
    assert_eq!(r.runs, 4);
    for f in [
        "raw.csv",
        "summary.csv",
        "collisions.png",
        "collisions.svg",
        "near_misses.png",
        "report.md",
        "collision_cost.toml",
    ] {
        assert!(dir.path().join(f).is_file(), "{f} written");
    }
    let raw: Vec<RawRow> = read_csv(&dir.path().join("raw.csv"));
    assert_eq!(raw.len(), 4);
    for r in &raw {
        assert!(r.executed, "every mission executed its task: {r:?}");
    }
    let summary: Vec<SummaryRow> = read_csv(&dir.path().join("summary.csv"));
    for s in &summary {
        // Exact Poisson intervals: never zero-width, and around the rate.
        assert!(s.collisions_ci95_low <= s.collisions_per_task);
        assert!(s.collisions_ci95_high > s.collisions_per_task, "{s:?}");
        assert!(s.near_misses_ci95_high > s.near_misses_per_task, "{s:?}");
        assert_eq!(s.tasks, 2);
    }
    let per_task: Vec<(usize, f64)> = summary
        .iter()
        .map(|s| (s.size, s.collisions_per_task))
        .collect();
    assert_eq!(per_task.len(), 2);
    assert!(per_task[0].0 == 2 && per_task[1].0 == 8);
    assert!(
        per_task[1].1 >= per_task[0].1,
        "collisions per task by size: {per_task:?}"
    );
    assert!(
        per_task[1].1 > 0.0,
        "eight members on one point collide: {per_task:?}"
    );
    // The growth law: one exponent per setting, on each of its rows; two sizes give no interval.
    assert_eq!(summary[0].exponent, summary[1].exponent);
    assert!(summary.iter().all(|s| s.exponent_ci95_low.is_none()));
    let report = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
    let answer = report.lines().nth(2).expect("the report's first answer");
    assert!(
        answer.starts_with("- direct approach, point r 0.5 m, avoidance none, 10 m/s: "),
        "{answer}"
    );
    match summary[0].exponent {
        Some(b) => {
            assert!(b > 0.0, "collisions grow with size: b = {b}");
            assert!(answer.contains(&format!("n^{b:.2}")), "{answer}");
        }
        None => assert!(answer.contains("growth law"), "{answer}"),
    }

    let fitted: toml::Table =
        toml::from_str(&std::fs::read_to_string(dir.path().join("collision_cost.toml")).unwrap())
            .unwrap();
    let cost: Vec<f64> = fitted["game"]["collision_cost"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_float().unwrap())
        .collect();
    assert_eq!(cost.len(), 8);
    assert_eq!(cost[0], 0.0);
    assert!(cost.windows(2).all(|w| w[1] >= w[0]), "{cost:?}");
    // The curve is accepted by the scenario loader as the α5 term's table.
    let mut text = covey::scenario::PAPER_SCENARIO.to_string();
    assert!(text.contains("alpha5 = 0.0 "), "paper.toml states α5");
    text = text.replacen(
        "alpha5 = 0.0 ",
        &format!("alpha5 = 0.05\ncollision_cost = {:?} ", cost),
        1,
    );
    covey::scenario::parse(&text, "paper+cost.toml")
        .expect("the fitted curve is valid scenario input");
    let report = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
    assert!(report.contains("What the α5 term changes"));
}

#[test]
fn models_airframes_and_avoidance_each_get_a_line_and_orca_buys_fewer_collisions() {
    use covey::physics::{AirframeName, PhysicsModel};
    use covey::scenario::Avoidance;
    let dir = tempfile::tempdir().unwrap();
    let config = StudyConfig::Collisions(CollisionsConfig {
        seed: 5,
        sizes: vec![6],
        approaches: vec![Approach::Direct],
        replicates: 1,
        duration_s: 90.0,
        fit: false,
        models: vec![PhysicsModel::Point, PhysicsModel::Quadrotor],
        airframes: vec![AirframeName::F450],
        avoidance: vec![Avoidance::None, Avoidance::Orca],
        ..CollisionsConfig::default()
    });
    let r = study::execute(&config, dir.path(), &ExecOptions::default()).expect("study runs");
    assert_eq!(r.runs, 4, "(point, f450) × (none, orca)");
    let summary: Vec<SummaryRow> = read_csv(&dir.path().join("summary.csv"));
    assert_eq!(summary.len(), 4, "{summary:?}");
    for model in ["point", "quadrotor"] {
        let row = |avoidance: &str| {
            summary
                .iter()
                .find(|s| s.model == model && s.avoidance == avoidance)
                .unwrap_or_else(|| panic!("no {model}/{avoidance} row"))
        };
        let (none, orca) = (row("none"), row("orca"));
        assert_eq!(none.airframe, if model == "point" { "" } else { "f450" });
        assert!(
            none.collisions > 0,
            "{model}: six direct members collide: {none:?}"
        );
        assert!(
            orca.collisions * 3 <= none.collisions,
            "{model}: ORCA cuts collisions: {} → {}",
            none.collisions,
            orca.collisions
        );
        assert!(none.mean_impact_speed_mps.is_some_and(|v| v > 0.0));
        assert!(none.uavs_lost_ci95_high > none.uavs_lost_per_task);
    }
    let report = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
    assert!(report.contains("## What avoidance buys"), "{report}");
    for f in ["impact_speed.svg", "uavs_lost.svg", "collisions.png"] {
        assert!(dir.path().join(f).is_file(), "{f}");
    }
}

/// Issue 49: the referee's run (sizes 2, 4, 6 × 3 replicates × point and quadrotor with cf2x and
/// f450 × none and ORCA) writes every figure past the figure review (`plot::write` reviews each
/// at both widths: no text outside the canvas, every legend entry drawn), the cf2x's legend
/// says the speed it flies, and identical zero-count bands are drawn once, in grey.
#[test]
fn the_referees_collisions_run_passes_the_figure_review() {
    use covey::physics::{AirframeName, PhysicsModel};
    use covey::scenario::Avoidance;
    let dir = tempfile::tempdir().unwrap();
    let config = StudyConfig::Collisions(CollisionsConfig {
        sizes: vec![2, 4, 6],
        approaches: vec![Approach::Direct],
        replicates: 3,
        models: vec![PhysicsModel::Point, PhysicsModel::Quadrotor],
        airframes: vec![AirframeName::Cf2x, AirframeName::F450],
        avoidance: vec![Avoidance::None, Avoidance::Orca],
        ..CollisionsConfig::default()
    });
    study::execute(&config, dir.path(), &ExecOptions::default()).expect("every figure passes");
    let svg = std::fs::read_to_string(dir.path().join("near_misses.svg")).unwrap();
    assert!(
        svg.contains("cf2x, none, 8.33 m/s (asked 10)"),
        "the cf2x flies 8.33 m/s"
    );
    assert!(svg.contains("f450, none, 10 m/s"));
    assert!(svg.contains("near misses per task"));
    let summary: Vec<SummaryRow> = read_csv(&dir.path().join("summary.csv"));
    for s in &summary {
        assert!(s.obstacle_collisions <= s.collisions, "{s:?}");
    }
    let png = std::fs::read(dir.path().join("uavs_lost.png")).unwrap();
    assert!(png.windows(4).any(|w| w == b"pHYs"), "300 dpi metadata");
}
