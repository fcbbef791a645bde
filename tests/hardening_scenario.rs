//! Issue 12, cases 1–4: no scenario that `covey scenario check` accepts may blow up memory or
//! hang. Huge fields and tiny sensors, huge counts, UAVs piled on one spot and tiny physics
//! steps are each rejected at check time by a located error naming the field and the limit
//! (`covey::scenario::limits`), or run in bounded memory (the lawnmower is computed on demand);
//! and a fixed UAV or target outside the field is a warning, printed, with exit 0.
//!
//! Memory is bounded by running the binary under `ulimit -v`: the allocations these inputs
//! used to make (gigabytes up front) then fail the run instead of passing slowly.

mod common;

use common::cli::{covey, text, under_sh};
use covey::scenario::{self, limits};
use std::process::Output;

const PAPER: &str = include_str!("../scenarios/paper.toml");

/// Address space allowed to a capped run, KiB (1 GiB): a mission of the paper's fleet runs in
/// under 400 MB of it (thread stacks and allocator arenas included) and 15 MB resident; the
/// inputs of cases 1 and 2 used to ask for 1 GB to 170 GB.
const CAP_KIB: u64 = 1 << 20;

/// `covey ARGS` with its address space capped at [`CAP_KIB`].
fn covey_capped(args: &[&str]) -> Output {
    under_sh(&format!("ulimit -v {CAP_KIB} && exec \"$0\" \"$@\""))
        .args(args)
        .output()
        .expect("sh runs")
}

/// The paper scenario with `from` replaced by `to` (every occurrence), written to `dir`.
fn paper_with(dir: &tempfile::TempDir, from: &str, to: &str) -> String {
    assert!(PAPER.contains(from), "paper.toml has no `{from}`");
    let path = dir.path().join("s.toml");
    std::fs::write(&path, PAPER.replace(from, to)).unwrap();
    path.display().to_string()
}

fn write(dir: &tempfile::TempDir, source: &str) -> String {
    let path = dir.path().join("s.toml");
    std::fs::write(&path, source).unwrap();
    path.display().to_string()
}

/// Exit 2 with an error at `file:line:` naming `field` and each of `words`.
fn rejected(out: &Output, file: &str, line: usize, field: &str, words: &[&str]) {
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    let located = format!("{file}:{line}:");
    let hit = err
        .lines()
        .find(|l| l.contains(&located) && l.contains(&format!(": {field}: ")));
    let Some(hit) = hit else {
        panic!("no error at {located} naming {field}:\n{err}");
    };
    for w in words {
        assert!(hit.contains(w), "`{w}` missing from: {hit}");
    }
}

const HEAD: &str = "[scenario]\nname = \"h\"\n\n[[resource]]\nname = \"r1\"\n\n\
                    [[target]]\nid = 1\nrequirement = [1.0]\n";

/// A deadline and an SNR threshold every fleet here meets (their defaults are calibrated
/// elsewhere), appended to the files whose warnings are counted.
const GAME: &str = "\n[game]\nkappa = 10.0\nsnr_threshold = 0.01\n";

#[test]
fn a_field_too_wide_for_single_precision_is_rejected_at_check() {
    // paper.toml line 11: `radius_m = 500.0`.
    for radius in ["1e9", "1e308", "4294967297"] {
        let dir = tempfile::tempdir().unwrap();
        let f = paper_with(&dir, "radius_m = 500.0", &format!("radius_m = {radius}"));
        let out = covey_capped(&["scenario", "check", &f]);
        rejected(&out, &f, 11, "field.radius_m", &["MAX_EXTENT_M", "1e6 m"]);
        // The field's limit is the one error: the sweep check does not repeat it per UAV.
        assert!(
            !text(&out.stderr).contains("sensing_radius_m"),
            "{}",
            text(&out.stderr)
        );
        // Every command that loads the scenario stops there, before anything is built.
        let run = covey_capped(&[
            "run",
            &f,
            "--until",
            "3",
            "--quiet",
            "--out",
            dir.path().to_str().unwrap(),
        ]);
        rejected(&run, &f, 11, "field.radius_m", &["MAX_EXTENT_M"]);
    }
}

#[test]
fn a_sensor_too_small_for_the_field_is_rejected_at_check() {
    // The first `sensing_radius_m = 200.0` is uav[0]'s.
    let line = 1 + PAPER
        .lines()
        .position(|l| l.starts_with("sensing_radius_m = 200.0"))
        .expect("paper.toml gives uav[0] a sensor");
    let dir = tempfile::tempdir().unwrap();
    let f = paper_with(&dir, "sensing_radius_m = 200.0", "sensing_radius_m = 1e-12");
    let out = covey_capped(&["scenario", "check", &f]);
    rejected(
        &out,
        &f,
        line,
        "uav[0].sensing_radius_m",
        &["MAX_FIELD_PER_SENSING_RADIUS", "0.05 m", "random_waypoint"],
    );
    // The same sensor with the random-waypoint search draws no pattern: accepted.
    let random = PAPER
        .replace("sensing_radius_m = 200.0", "sensing_radius_m = 1e-12")
        .replace("[mission]\n", "[mission]\nsearch = \"random_waypoint\"\n");
    let f = write(&dir, &random);
    let out = covey(&["scenario", "check", &f]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
}

/// Fields and sensors inside the limits whose lawnmower used to be listed up front: radius 10⁶ m
/// with 100 m sensors is about 10⁹ waypoints (the list aborted the run under a 3 GiB cap);
/// sensors of 0.3 m in the paper's field took 920 MB resident (aborted under the 1 GiB cap).
/// Both now run three seconds within the cap.
#[test]
fn a_wide_sweep_inside_the_limits_runs_in_bounded_memory() {
    for (from, to) in [
        ("radius_m = 500.0", "radius_m = 1e6"),
        ("sensing_radius_m = 200.0", "sensing_radius_m = 0.3"),
    ] {
        let dir = tempfile::tempdir().unwrap();
        let mut source = PAPER.replace(from, to);
        if to.starts_with("radius_m") {
            source = source.replace("sensing_radius_m = 200.0", "sensing_radius_m = 100.0");
        }
        let f = write(&dir, &source);
        let check = covey(&["scenario", "check", &f]);
        assert_eq!(
            check.status.code(),
            Some(0),
            "{to}: {}",
            text(&check.stderr)
        );
        let out_dir = dir.path().join("out");
        let run = covey_capped(&[
            "run",
            &f,
            "--until",
            "3",
            "--quiet",
            "--out",
            out_dir.to_str().unwrap(),
        ]);
        assert_eq!(run.status.code(), Some(0), "{to}: {}", text(&run.stderr));
        assert!(out_dir.join("summary.json").is_file(), "{to}: no summary");
    }
}

#[test]
fn a_billion_uavs_are_rejected_without_allocating_them() {
    let dir = tempfile::tempdir().unwrap();
    // Line 11 `[[uav]]`, 12 the count.
    let f = write(
        &dir,
        &format!("{HEAD}\n[[uav]]\ncount = 1000000000\nresources = [1.0]\n"),
    );
    let out = covey_capped(&["scenario", "check", &f]);
    rejected(
        &out,
        &f,
        12,
        "uav[0].count",
        &["MAX_UAVS", "100000", "1000000000"],
    );
    // Many entries that pass the limit together: the entry that crosses it is named.
    let f = write(
        &dir,
        &format!("{HEAD}\n[[uav]]\ncount = 60000\nresources = [1.0]\n\n[[uav]]\ncount = 60000\nresources = [1.0]\n"),
    );
    let out = covey_capped(&["scenario", "check", &f]);
    rejected(&out, &f, 16, "uav[1].count", &["120000 UAVs", "MAX_UAVS"]);
}

#[test]
fn a_hundred_million_generated_targets_are_rejected() {
    let dir = tempfile::tempdir().unwrap();
    // Line 11 `[[uav]]`, 12 resources, 13 blank, 14 `[target_generator]`, 15 the count.
    let f = write(
        &dir,
        &format!("{HEAD}\n[[uav]]\nresources = [1.0]\n\n[target_generator]\ncount = 100000000\nrequirement = [1.0]\n"),
    );
    let out = covey_capped(&["scenario", "check", &f]);
    rejected(
        &out,
        &f,
        15,
        "target_generator.count",
        &["MAX_TARGETS", "99999", "100000000"],
    );
}

#[test]
fn a_thousand_uavs_on_one_spot_are_rejected() {
    let dir = tempfile::tempdir().unwrap();
    let mut source = HEAD.to_string();
    for _ in 0..1000 {
        source.push_str("\n[[uav]]\nposition = [0.0, 0.0, 100.0]\nresources = [1.0]\n");
    }
    let f = write(&dir, &source);
    let out = covey(&["scenario", "check", &f]);
    // uav[1]'s position is on line 16 (each entry is four lines from line 11).
    rejected(
        &out,
        &f,
        16,
        "uav[1].position",
        &[
            "UAV 2 overlaps UAV 1 (uav[0])",
            "radius 0.5 m",
            "at least 1 m apart",
        ],
    );
    let err = text(&out.stderr);
    assert!(err.contains("999 fixed UAVs overlap"), "{err}");
    // Ten shown one by one, then the count: the message stays short for any fleet.
    assert_eq!(err.matches("overlaps UAV").count(), 10, "{err}");
}

/// The grid finds the one overlap of a packed lattice: 40 000 bodies touching their neighbours
/// (1 m apart, radius 0.5 m, which is no overlap) and one more between two of them.
#[test]
fn a_packed_lattice_has_exactly_its_one_overlap() {
    let mut f = scenario::ScenarioFile::new("lattice", 1);
    f.resource.push(covey::model::ResourceType::new("r1"));
    let uav = |x: f64, y: f64| {
        let mut u = scenario::UavSpec::new(scenario::ResourceVector::fixed(&[1.0]));
        u.position = Some([x, y, 100.0]);
        u
    };
    for i in 0..200 {
        for j in 0..200 {
            f.uav.push(uav(i as f64, j as f64));
        }
    }
    let ok = scenario::from_file(f.clone(), "lattice").expect("touching bodies do not overlap");
    assert_eq!(ok.fleet().len(), 40_000);
    f.uav.push(uav(10.5, 10.0));
    let e = scenario::from_file(f, "lattice").unwrap_err();
    assert_eq!(e.issues().len(), 1, "{e}");
    assert_eq!(e.issues()[0].field, "uav[40000].position");
    assert!(e.issues()[0].message.contains("0.5 m apart"), "{e}");
}

#[test]
fn a_tiny_physics_step_is_rejected_at_check() {
    let dir = tempfile::tempdir().unwrap();
    // Line 11 `[[uav]]`, 12 resources, 13 blank, 14 `[physics]`, 15 dt_s.
    let uav = "\n[[uav]]\nresources = [1.0]\n";
    let f = write(&dir, &format!("{HEAD}{uav}\n[physics]\ndt_s = 1e-12\n"));
    let out = covey(&["scenario", "check", &f]);
    rejected(
        &out,
        &f,
        15,
        "physics.dt_s",
        &["MIN_DT_S", "1e-6 s", "1e-12"],
    );
    // A step above the floor that still needs too many steps for the mission's duration.
    let f = write(
        &dir,
        &format!("{HEAD}{uav}\n[physics]\ndt_s = 1e-5\ncontrol_hz = 60.0\n\n[mission]\nduration_s = 1e4\n"),
    );
    let out = covey(&["scenario", "check", &f]);
    rejected(
        &out,
        &f,
        15,
        "physics.dt_s",
        &["MAX_PHYSICS_STEPS", "1.000e9", "duration_s"],
    );
    // `--until` is held to the same number of steps.
    let out = covey(&["run", "paper", "--until", "1e9", "--quiet"]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    assert!(
        text(&out.stderr).contains("--until"),
        "{}",
        text(&out.stderr)
    );
    assert!(
        text(&out.stderr).contains("MAX_PHYSICS_STEPS"),
        "{}",
        text(&out.stderr)
    );
}

#[test]
fn a_timeseries_row_per_step_is_rejected_at_check() {
    let dir = tempfile::tempdir().unwrap();
    let f = write(
        &dir,
        &format!("{HEAD}\n[[uav]]\nresources = [1.0]\n\n[mission]\ntimeseries_interval_s = 1e-9\n"),
    );
    let out = covey(&["scenario", "check", &f]);
    rejected(
        &out,
        &f,
        15,
        "mission.timeseries_interval_s",
        &["MAX_TIMESERIES_ROWS"],
    );
}

#[test]
fn a_target_outside_the_field_is_a_warning_and_exit_0() {
    let dir = tempfile::tempdir().unwrap();
    // Line 11 `[[uav]]`, 12 position, 13 resources; a second [[target]] on 15, position on 18.
    let source = format!(
        "{HEAD}\n[[uav]]\nposition = [0.0, 0.0, 100.0]\nresources = [1.0]\n\n[[target]]\nid = 2\n\
         requirement = [1.0]\nposition = [2000.0, 0.0, 0.0]\n{GAME}"
    );
    let f = write(&dir, &source);
    let out = covey(&["scenario", "check", &f]);
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{err}");
    assert!(text(&out.stdout).contains("ok"), "{}", text(&out.stdout));
    assert!(
        text(&out.stdout).contains("1 warning"),
        "{}",
        text(&out.stdout)
    );
    let want =
        format!("warning: {f}:18:12: target[1].position: [2000, 0, 0] lies 1500.0 m outside");
    assert!(err.starts_with(&want), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    // `rounds` loads the same way and prints it too, still exit 0.
    let out_dir = dir.path().join("rounds");
    let out = covey(&[
        "rounds",
        &f,
        "--rounds",
        "1",
        "--quiet",
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert!(
        text(&out.stderr).contains("warning:"),
        "{}",
        text(&out.stderr)
    );
}

#[test]
fn a_fixed_uav_outside_the_field_is_a_warning() {
    let source =
        format!("{HEAD}\n[[uav]]\nposition = [0.0, 600.0, 10.0]\nresources = [1.0]\n{GAME}");
    let s = scenario::parse(&source, "u.toml").expect("a warning is no error");
    let w: Vec<String> = s.warnings().iter().map(|w| w.to_string()).collect();
    assert_eq!(w.len(), 2, "{w:?}");
    assert!(
        w[0].starts_with("warning: u.toml:12:12: uav[0].position: "),
        "{w:?}"
    );
    assert!(w[0].contains("100.0 m outside the field"), "{w:?}");
    assert!(w[1].contains("uav[0].position[2]: altitude 10 m"), "{w:?}");
    assert!(w[1].contains("[50, 150]"), "{w:?}");
    // The shipped scenarios place nothing outside their fields.
    for name in [
        "paper.toml",
        "small-mixed.toml",
        "swarm-1k.toml",
        "swarm-10k.toml",
    ] {
        let s = scenario::load(
            &std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("scenarios")
                .join(name),
        )
        .unwrap_or_else(|e| panic!("{e}"));
        // Only the placement warnings: the others are tests/scenario_foresight.rs's.
        let placed: Vec<_> = s
            .warnings()
            .iter()
            .filter(|w| w.issue.field.contains("position"))
            .collect();
        assert!(placed.is_empty(), "{name}: {placed:?}");
    }
}

/// The limits hold together: the defaults sit well inside each one.
#[test]
fn the_defaults_are_inside_every_limit() {
    let s = scenario::parse(scenario::DEFAULTS_SCENARIO, "defaults.toml").unwrap();
    assert!(s.mission().duration_s / s.physics().dt_s < limits::MAX_PHYSICS_STEPS);
    assert!(s.physics().dt_s > limits::MIN_DT_S);
    assert!(s.field().radius_m < limits::MAX_EXTENT_M);
    assert!(
        s.field().radius_m / s.fleet()[0].sensor.reach_m() < limits::MAX_FIELD_PER_SENSING_RADIUS
    );
    assert!(s.warnings().is_empty());
}

/// Ids are checked as ranges, so two big templates that share ids give one message naming the
/// shared range, not one per id.
#[test]
fn overlapping_templates_name_the_shared_ids_once() {
    let source = format!(
        "{HEAD}\n[[uav]]\nid = 1\ncount = 50000\nresources = [1.0]\n\n[[uav]]\nid = 40001\ncount = 20000\nresources = [1.0]\n"
    );
    let e = scenario::parse(&source, "d.toml").unwrap_err();
    assert_eq!(e.issues().len(), 1, "{e}");
    assert_eq!(e.issues()[0].field, "uav[1].id");
    assert_eq!(
        e.issues()[0].message,
        "duplicate UAV ids 40001 to 50000 (already used by uav[0])"
    );
}
