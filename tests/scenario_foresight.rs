//! The scenario checker's foresight (issue 26): a built scenario warns, once per cause and naming
//! the targets or UAV and the numbers, about a target no sensor can ever see (its UAVs' search
//! altitudes against the sensors' reach), a requirement beyond what the whole fleet holds, a
//! `game.snr_threshold` above the exact SNR* of every UAV relaying at full power (MODEL.md §8)
//! and a `game.kappa` under which the slowest UAV cannot cross the field in time (§3). The
//! warnings keep `covey scenario check` at exit 0, and the shipped scenarios give none. `game.kappa` and `game.snr_threshold` are set
//! explicitly in every scenario here: their defaults are calibrated elsewhere.

mod common;

use covey::model::{ResourceType, Sensor};
use covey::scenario::{self, ResourceVector, Scenario, ScenarioFile, TargetSpec, UavSpec};
use glam::DVec3;
use std::path::{Path, PathBuf};

/// One resource `r1`, the default field (ρ = 500 m, band 50–150 m) and base, a generous game
/// (`kappa = 10`, `snr_threshold = 0.001`), `uavs` UAVs drawn in the field with 1 of `r1` and
/// the default camera, and targets `1..=targets` placed at random needing 1.
fn base(uavs: u32, targets: u32) -> ScenarioFile {
    let mut f = ScenarioFile::new("foresight", 3);
    f.resource.push(ResourceType::new("r1"));
    f.game.kappa = 10.0;
    f.game.snr_threshold = 0.001;
    let mut u = UavSpec::new(ResourceVector::fixed(&[1.0]));
    u.count = uavs;
    f.uav.push(u);
    for id in 1..=targets {
        f.target
            .push(TargetSpec::new(id, ResourceVector::fixed(&[1.0])));
    }
    f
}

fn build(f: ScenarioFile) -> Scenario {
    scenario::from_file(f, "test").unwrap_or_else(|e| panic!("{e}"))
}

/// `(field, message)` of every warning.
fn warnings(s: &Scenario) -> Vec<(String, String)> {
    s.warnings()
        .iter()
        .map(|w| (w.issue.field.clone(), w.issue.message.clone()))
        .collect()
}

fn has(message: &str, parts: &[&str]) {
    for p in parts {
        assert!(message.contains(p), "`{p}` missing from: {message}");
    }
}

#[test]
fn a_generous_scenario_gives_no_warning() {
    assert_eq!(warnings(&build(base(4, 3))), vec![]);
}

#[test]
fn six_ground_targets_under_a_short_sphere_give_one_warning() {
    // The old default: a 50 m sphere searching 50–150 m up sees no ground (its footprint at
    // 50 m is 0 m).
    let mut f = base(20, 6);
    f.uav[0].sensing_radius_m = Some(50.0);
    let w = warnings(&build(f.clone()));
    assert_eq!(w.len(), 1, "{w:?}");
    assert_eq!(w[0].0, "uav[0].sensing_radius_m");
    has(
        &w[0].1,
        &[
            "targets 1, 2, 3, 4, 5 and 6 (on the ground) can be seen by no UAV",
            "sphere sensor of 50 m of UAVs 1 to 20",
            "no lower than 50 m above them",
            "lower field.altitude_min_m below 50 m",
            "reaches farther than 50 m",
        ],
    );
    // Twelve targets: ten ids and a count.
    let mut more = f.clone();
    for id in 7..=12 {
        more.target
            .push(TargetSpec::new(id, ResourceVector::fixed(&[1.0])));
    }
    let w = warnings(&build(more));
    assert_eq!(w.len(), 1, "{w:?}");
    has(
        &w[0].1,
        &["targets 1, 2, 3, 4, 5, 6, 7, 8, 9, 10 and 2 more"],
    );
    // Searching from 40 m, the same sphere sees a disc of 30 m: no warning.
    f.field.altitude_min_m = 40.0;
    assert_eq!(warnings(&build(f.clone())), vec![]);
    // One UAV that sees the ground is enough for every target.
    let mut mixed = base(1, 6);
    let mut blind = UavSpec::new(ResourceVector::fixed(&[1.0]));
    blind.sensing = Some(Sensor::Sphere { radius_m: 10.0 });
    blind.count = 5;
    mixed.uav.insert(0, blind);
    assert_eq!(warnings(&build(mixed)), vec![]);
}

#[test]
fn a_target_above_the_band_is_out_of_a_downward_cameras_sight() {
    let mut f = base(3, 1);
    f.target[0].position = Some([0.0, 0.0, 200.0]);
    let w = warnings(&build(f.clone()));
    assert_eq!(w.len(), 1, "{w:?}");
    assert_eq!(w[0].0, "field.altitude_max_m");
    has(
        &w[0].1,
        &[
            "target 1 (at z = 200 m) can be seen by no UAV",
            "no higher than 150 m",
            "50 m below it",
            "looks only down",
            "raise field.altitude_max_m above 200 m",
        ],
    );
    // A camera that reaches 300 m down sees a target at z = −200 m (250 m below the band's
    // bottom) but not one at z = −300 m (350 m below it).
    f.target[0].position = Some([0.0, 0.0, -200.0]);
    assert_eq!(warnings(&build(f.clone())), vec![]);
    f.target[0].position = Some([0.0, 0.0, -300.0]);
    let w = warnings(&build(f));
    assert_eq!(w.len(), 1, "{w:?}");
    has(
        &w[0].1,
        &["350 m above it", "lower field.altitude_min_m below 0 m"],
    );
}

#[test]
fn a_requirement_of_a_million_names_the_target_and_the_type() {
    let mut f = base(4, 3);
    f.target[1].requirement = ResourceVector::fixed(&[1e6]);
    let w = warnings(&build(f.clone()));
    assert_eq!(w.len(), 1, "{w:?}");
    assert_eq!(w[0].0, "target[1].requirement[0]");
    has(
        &w[0].1,
        &[
            "target 2 needs at least 1e6 of `r1`",
            "the whole fleet holds at most 4",
            "lower the requirement to 4 or less",
        ],
    );
    // Ranges: the requirement's minimum against the sum of the UAVs' maxima (4 × 1.5 = 6).
    f.uav[0].resources = ResourceVector::List(vec![scenario::Amount::Range(0.5, 1.5)]);
    f.target[1].requirement = ResourceVector::List(vec![scenario::Amount::Range(6.0, 9.0)]);
    assert_eq!(warnings(&build(f.clone())), vec![]);
    f.target[1].requirement = ResourceVector::List(vec![scenario::Amount::Range(6.5, 9.0)]);
    let w = warnings(&build(f));
    assert_eq!(w.len(), 1, "{w:?}");
    has(&w[0].1, &["at least 6.5 of `r1`", "at most 6 "]);
}

#[test]
fn targets_short_of_one_type_share_one_warning_and_a_missing_capability_has_its_own() {
    let mut f = base(2, 0);
    f.resource.push(ResourceType {
        name: "camera".into(),
        consumable: false,
    });
    f.uav[0].resources = ResourceVector::fixed(&[1.0, 0.0]);
    for id in 1..=4 {
        let need = [3.0 + id as f64, 1.0];
        let mut t = TargetSpec::new(id, ResourceVector::fixed(&need));
        t.position = Some([10.0 * id as f64, 0.0, 0.0]);
        f.target.push(t);
    }
    let mut g = scenario::TargetGenerator::new(
        5,
        ResourceVector::Named(vec![("r1".into(), scenario::Amount::Fixed(2.5))]),
    );
    g.first_id = Some(10);
    f.target_generator = Some(g);
    let w = warnings(&build(f));
    assert_eq!(w.len(), 2, "{w:?}");
    assert_eq!(w[0].0, "target[0].requirement[0]");
    has(
        &w[0].1,
        &[
            "targets 1, 2, 3, 4, 10, 11, 12, 13 and 14 need at least 2.5 to 7 of `r1`",
            "at most 2 ",
        ],
    );
    assert_eq!(w[1].0, "target[0].requirement[1]");
    has(
        &w[1].1,
        &["targets 1, 2, 3 and 4 need `camera`", "no UAV has it"],
    );
}

#[test]
fn an_snr_threshold_of_1e9_is_out_of_reach_of_every_target() {
    let mut f = base(4, 2);
    f.game.snr_threshold = 1e9;
    let w = warnings(&build(f));
    assert_eq!(w.len(), 1, "{w:?}");
    assert_eq!(w[0].0, "game.snr_threshold");
    has(
        &w[0].1,
        &[
            "game.snr_threshold = 1e9 (90.0 dB) at every target",
            "all 4 UAVs",
            "SNR* = ",
        ],
    );
}

/// One UAV of 1 W and noise 1, 50 m straight above a target at the base (σ² = 1, d₀ = 100 m,
/// η = 1): both channels have variance 100/50 = 2, so a = |h_UB||h_TU|/σ_i = 2, b = 2,
/// c = 2 + 1 = 3, u² = 1/3; the one relay saturates: SNR* = (a u)² / (b u² + σ²) =
/// (4/3) / (5/3) = 0.8 (−0.97 dB).
#[test]
fn the_snr_bound_is_the_exact_optimum_worked_by_hand() {
    let mut f = base(1, 1);
    let s = build(f.clone());
    let at_base = scenario::snr_bound(&s, DVec3::ZERO).unwrap();
    assert!((at_base - 0.8).abs() < 1e-12, "{at_base}");
    assert_eq!(scenario::favourable_point(&s), DVec3::ZERO);
    f.game.snr_threshold = 0.79;
    assert_eq!(warnings(&build(f.clone())), vec![]);
    f.game.snr_threshold = 0.81;
    let w = warnings(&build(f.clone()));
    assert_eq!(w.len(), 1, "{w:?}");
    has(
        &w[0].1,
        &[
            "game.snr_threshold = 0.81 (-0.9 dB) at every target",
            "the fleet's one UAV",
            "SNR* = 0.8 (-1.0 dB)",
            "the field's point nearest the base, [0, 0, 0]",
            "lower game.snr_threshold to 0.8 or less",
        ],
    );
    // Ten such UAVs are ten times the signal power over ten times the relay noise plus σ²:
    // (10·2/√3)² / (10·2/3 + 1) = (400/3) / (23/3) = 400/23.
    f.uav[0].count = 10;
    let ten = scenario::snr_bound(&build(f.clone()), DVec3::ZERO).unwrap();
    assert!((ten - 400.0 / 23.0).abs() < 1e-9, "{ten}");
    // A base outside the field: the favourable point is the field's edge towards it.
    f.base.position = DVec3::new(0.0, 1000.0, 0.0);
    assert_eq!(
        scenario::favourable_point(&build(f)),
        DVec3::new(0.0, 500.0, 0.0)
    );
}

#[test]
fn fixed_targets_too_far_from_the_base_are_named() {
    let mut f = base(3, 0);
    for (id, x) in [(1, 0.0), (2, 100.0), (3, 300.0), (4, 450.0), (5, -450.0)] {
        let mut t = TargetSpec::new(id, ResourceVector::fixed(&[1.0]));
        t.position = Some([x, 0.0, 0.0]);
        f.target.push(t);
    }
    let s = build(f.clone());
    let at = |x: f64| scenario::snr_bound(&s, DVec3::new(x, 0.0, 0.0)).unwrap();
    assert!(at(0.0) > at(100.0) && at(100.0) > at(300.0) && at(300.0) > at(450.0));
    // Three significant digits of a bound in [1, 10) are two decimals.
    assert!((1.0..10.0).contains(&at(300.0)), "{}", at(300.0));
    // A threshold between the bounds at 100 m and 300 m.
    f.game.snr_threshold = 0.5 * (at(100.0) + at(300.0));
    let w = warnings(&build(f));
    assert_eq!(w.len(), 1, "{w:?}");
    has(
        &w[0].1,
        &[
            "at targets 3, 4 and 5:",
            "(target 3, the best of them)",
            &format!("SNR* = {:.2}", at(300.0)),
        ],
    );
}

#[test]
fn a_deadline_the_slowest_uav_cannot_meet_names_it() {
    // UAVs of 20, 5 and 5 m/s: v̄ = 10 m/s; d_max = √(1000² + 150²) = 1011.19 m; the least κ
    // is 10 · 1011.19 / (500 · 5) = 4.0448 (UAV 2, the lowest id of the slowest).
    let mut f = base(0, 1);
    f.uav.clear();
    for (id, v) in [(1, 20.0), (2, 5.0), (3, 5.0)] {
        let mut u = UavSpec::new(ResourceVector::fixed(&[1.0]));
        u.id = Some(id);
        u.speed_mps = scenario::Amount::Fixed(v);
        f.uav.push(u);
    }
    let need = scenario::kappa_needed(&build(f.clone())).unwrap();
    assert_eq!((need.slowest.get(), need.slowest_speed_mps), (2, 5.0));
    assert!((need.mean_speed_mps - 10.0).abs() < 1e-12);
    assert!((need.d_max_m - 1022500f64.sqrt()).abs() < 1e-9);
    assert!((need.kappa - 4.0448).abs() < 1e-4, "{}", need.kappa);
    f.game.kappa = 4.05;
    assert_eq!(warnings(&build(f.clone())), vec![]);
    f.game.kappa = 4.0;
    let w = warnings(&build(f));
    assert_eq!(w.len(), 1, "{w:?}");
    assert_eq!(w[0].0, "game.kappa");
    has(
        &w[0].1,
        &[
            "game.kappa = 4 gives a deadline f_δ = κρ/v̄ = 200 s",
            "UAV 2, the slowest at 5 m/s, needs 202 s",
            "d_max = √((2ρ)² + altitude_max²) = 1011 m",
            "raise game.kappa to 4.05 or more",
        ],
    );
}

fn toml_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            toml_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "toml") {
            out.push(p);
        }
    }
}

#[test]
fn no_shipped_scenario_gives_a_warning() {
    // Issue 49: every file under scenarios/ and every embedded scenario passes `scenario check`
    // without a warning (the swarm scenarios' κ was 2, under which their 8 m/s UAVs could not
    // cross the field in time; small-mixed's likewise).
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    toml_files(&root.join("scenarios"), &mut files);
    files.sort();
    let mut found: Vec<(String, String)> = Vec::new();
    for f in &files {
        let s = scenario::load(f).unwrap_or_else(|e| panic!("{e}"));
        let rel = f.strip_prefix(root).unwrap().to_str().unwrap().to_string();
        found.extend(
            s.warnings()
                .iter()
                .map(|w| (rel.clone(), w.issue.field.clone())),
        );
    }
    assert_eq!(found, Vec::<(String, String)>::new());
    for e in scenario::EMBEDDED {
        let s = scenario::resolve(e.name).unwrap_or_else(|err| panic!("{err}"));
        let got: Vec<String> = s.warnings().iter().map(|w| w.issue.field.clone()).collect();
        assert_eq!(got, Vec::<String>::new(), "{}", e.name);
    }
}

#[test]
fn scenario_check_prints_the_warning_and_exits_0() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("blind.toml");
    // Line 9: `sensing_radius_m = 50.0`, the value at column 20.
    let text = "[scenario]\nname = \"blind\"\n[[resource]]\nname = \"r1\"\n[game]\nkappa = 10.0\n\
                snr_threshold = 0.001\n[[uav]]\nsensing_radius_m = 50.0\nresources = [1.0]\n\
                [[target]]\nid = 1\nrequirement = [1.0]\n";
    std::fs::write(&path, text).unwrap();
    let shown = path.display().to_string();
    let out = common::cli::covey(&["scenario", "check", &shown]);
    let (stdout, stderr) = (common::cli::stdout(&out), common::cli::stderr(&out));
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    assert!(
        stdout.contains(": ok") && stdout.contains("1 warning"),
        "{stdout}"
    );
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    has(
        &stderr,
        &[
            &format!("warning: {shown}:9:20: uav[0].sensing_radius_m: target 1 (on the ground) can be seen by no UAV"),
            "sphere sensor of 50 m of UAV 1",
        ],
    );
}

/// A `trust_min` that filters a UAV for keeping its first promise is an error located at the
/// key (MODEL.md §7b: above (1 + a₀)/(1 + a₀ + b₀) = 2/3 with the defaults); 2/3 itself is
/// accepted without a warning.
#[test]
fn a_trust_min_that_filters_a_kept_promise_is_rejected_at_its_line() {
    let line = covey::scenario::PAPER_SCENARIO
        .lines()
        .position(|l| l.starts_with("trust_min = 0.5"))
        .expect("paper.toml sets trust_min")
        + 1;
    let text = covey::scenario::PAPER_SCENARIO.replace("trust_min = 0.5", "trust_min = 0.7");
    let e = covey::scenario::parse(&text, "paper.toml")
        .unwrap_err()
        .to_string();
    has(
        &e,
        &[
            &format!("paper.toml:{line}:"),
            "game.trust_min",
            "0.7",
            "kept its first promise",
        ],
    );
    let text = covey::scenario::PAPER_SCENARIO.replace("trust_min = 0.5", "trust_min = 0.6666");
    let s = covey::scenario::parse(&text, "paper.toml").expect("2/3 is accepted");
    assert!(warnings(&s).iter().all(|(f, _)| f != "game.trust_min"));
}
