//! The checker and the clock (issue 42, deliverable 5): a target that appears at or after
//! `mission.duration_s` never appears, and every layer says so. `scenario check` warns at the
//! target's `time_s` line (and at a generator's `start_s` or `interval_s`) naming
//! `mission.duration_s`; the run's summary gives the reason "not yet appeared … after the
//! mission's end … raise mission.duration_s" and counts the lost targets on its `targets:` line,
//! while a run merely stopped early by `--until` names that end instead; a sweep's report says
//! how many targets in how many runs the clock took. A run that loses none writes what it always
//! wrote (no `never_appeared` in `summary.json`, no clock line in the report).

mod common;

use common::cli::{covey, text};
use common::scenario::{build, field, one_target, uav};
use covey::mission::{EventLog, Mission, RunOptions, Summary};
use covey::scenario::{self, ResourceVector, ScenarioFile, TargetSpec};
use covey::study::sweep::{SweepConfig, SweepMode};
use covey::study::{self, ExecOptions, StudyConfig};

/// A scenario whose clock cuts off target 5 (line 22) and the last generated target, id 9
/// (the generator's `interval_s`, line 27); target 4 at 599 s is in time.
const CLOCK: &str = "\
[scenario]
name = \"clock\"

[[resource]]
name = \"fuel\"

[mission]
duration_s = 600.0

[[uav]]
count = 3
resources = [1.0]

[[target]]
id = 4
requirement = [1.0]
time_s = 599.0

[[target]]
id = 5
requirement = [1.0]
time_s = 700.0

[target_generator]
count = 4
start_s = 300.0
interval_s = 100.0
requirement = [1.0]
";

/// `(line, column, field, message)` of each warning of `src` about the clock.
fn clock_warnings(src: &str) -> Vec<(usize, usize, String, String)> {
    let s = scenario::parse(src, "clock.toml").unwrap_or_else(|e| panic!("{e}"));
    s.warnings()
        .iter()
        .filter(|w| w.issue.message.contains("mission.duration_s"))
        .map(|w| {
            let l = w.issue.location.as_ref().expect("a located warning");
            (
                l.line,
                l.column,
                w.issue.field.clone(),
                w.issue.message.clone(),
            )
        })
        .collect()
}

#[test]
fn the_checker_warns_at_the_time_s_of_a_target_the_mission_ends_before() {
    let w = clock_warnings(CLOCK);
    assert_eq!(w.len(), 2, "{w:#?}");
    assert_eq!(
        (w[0].0, w[0].1, w[0].2.as_str()),
        (22, 10, "target[1].time_s")
    );
    assert!(
        w[0].3.starts_with(
            "target 5 appears at 700 s, at or after mission.duration_s = 600 s: it will never \
             appear in a mission; raise mission.duration_s above 700 s"
        ),
        "{}",
        w[0].3
    );
    assert_eq!(
        (w[1].0, w[1].1, w[1].2.as_str()),
        (27, 14, "target_generator.interval_s")
    );
    assert!(
        w[1].3.starts_with(
            "the generator's last 1 of 4 targets (target 9) appear from 600 s, at or after \
             mission.duration_s = 600 s"
        ),
        "{}",
        w[1].3
    );

    // The default duration (600 s) counts too, and a generator entirely after it is a warning
    // at its `start_s`.
    let src = CLOCK
        .replace("[mission]\nduration_s = 600.0\n", "")
        .replace("start_s = 300.0", "start_s = 650.0");
    let w = clock_warnings(&src);
    assert_eq!(w.len(), 2, "{w:#?}");
    // Two lines fewer: target 5's `time_s` on line 20, the generator's `start_s` on line 24.
    assert_eq!((w[0].0, w[0].2.as_str()), (20, "target[1].time_s"));
    assert!(w[0].3.contains("mission.duration_s = 600 s"), "{}", w[0].3);
    assert_eq!((w[1].0, w[1].1), (24, 11));
    assert_eq!(w[1].2, "target_generator.start_s");
    assert!(
        w[1].3.starts_with(
            "the generator's 4 targets appear from 650 s, at or after mission.duration_s = 600 s: \
             none will appear in a mission"
        ),
        "{}",
        w[1].3
    );

    // A longer mission takes every target: no warning.
    assert!(clock_warnings(&CLOCK.replace("600.0", "701.0")).is_empty());

    // `scenario check` prints it located and counts it; warnings keep exit 0.
    let dir = std::env::temp_dir().join(format!("covey-clock-check-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("clock.toml");
    std::fs::write(&path, CLOCK).unwrap();
    let out = covey(&["scenario", "check", path.to_str().unwrap()]);
    let err = text(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(
        err.contains("clock.toml:22:10: target[1].time_s: target 5 appears at 700 s"),
        "{err}"
    );
    assert!(
        err.contains("clock.toml:27:14: target_generator.interval_s: the generator's last 1"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The tests' one-target scenario over a mission of `duration_s`: two UAVs above target 1 at
/// t = 0, and target 2 appearing at `late_s`.
fn late_target(duration_s: f64, late_s: f64) -> ScenarioFile {
    let mut f = one_target("clock", 3, field(100.0, 10.0, 30.0), duration_s, 0.5);
    f.uav.push(uav(1, [0.0, 5.0, 20.0], 1.0));
    f.uav.push(uav(2, [5.0, 0.0, 20.0], 1.0));
    let mut t = TargetSpec::new(2, ResourceVector::fixed(&[0.5]));
    t.position = Some([20.0, 20.0, 0.0]);
    t.time_s = late_s;
    f.target.push(t);
    f
}

fn run(f: ScenarioFile, until_s: Option<f64>) -> Summary {
    let s = build(f);
    let mut m = Mission::new(&s, RunOptions::default(), EventLog::discard());
    m.run(until_s, |_| {}).unwrap();
    m.summary()
}

fn reason(s: &Summary, id: u32) -> String {
    let t = s.targets.iter().find(|t| t.id.0 == id).unwrap();
    t.reason.clone().unwrap_or_default()
}

#[test]
fn the_summary_says_the_mission_ended_before_a_target_appeared() {
    // Target 2 at 8 s, the mission 5 s long: the clock.
    let s = run(late_target(5.0, 8.0), None);
    assert_eq!(
        reason(&s, 2),
        "not yet appeared: appears at 8.0 s, after the mission's end at 5.0 s; raise \
         mission.duration_s"
    );
    let text = s.text();
    assert!(
        text.contains("targets: 1 of 2 appeared (1 appears after mission.duration_s = 5 s), "),
        "{text}"
    );
    assert!(text.contains("  target 2 in_progress: not yet appeared: appears at 8.0 s, after"));
    let json = serde_json::to_value(&s).unwrap();
    assert_eq!(
        json["never_appeared"],
        serde_json::json!({"targets": 1, "duration_s": 5.0})
    );

    // Stopped early by `--until` before the target's time, in a mission that would reach it:
    // the run's end, not the duration, and no clause on the `targets:` line.
    let s = run(late_target(10.0, 8.0), Some(5.0));
    assert_eq!(
        reason(&s, 2),
        "not yet appeared: appears at 8.0 s, after the run's end at 5.0 s (--until)"
    );
    assert!(s.never_appeared.is_none());
    assert!(
        s.text().contains("targets: 1 of 2 appeared, "),
        "{}",
        s.text()
    );

    // Stopped early, but the target is past the duration anyway: the duration is the cause.
    let s = run(late_target(10.0, 12.0), Some(5.0));
    assert!(reason(&s, 2).ends_with("after the mission's end at 10.0 s; raise mission.duration_s"));

    // Every target in time: no `never_appeared` in summary.json.
    let s = run(late_target(5.0, 1.0), None);
    assert!(s.never_appeared.is_none());
    let json = serde_json::to_string(&s).unwrap();
    assert!(!json.contains("never_appeared"), "{json}");
    assert!(!s.text().contains("mission.duration_s"), "{}", s.text());
}

fn sweep(dir: &std::path::Path, late_s: f64) -> String {
    let c = SweepConfig {
        scenario_name: "clock".into(),
        scenario: build(late_target(5.0, late_s)).to_toml(),
        axes: vec!["mission.duration_s=4,6".parse().unwrap()],
        seeds: 2,
        mode: SweepMode::Mission,
        rounds: 1,
        metrics: vec!["sim_time_s".into()],
        seed: 1,
    };
    let opts = ExecOptions {
        threads: Some(2),
        ..Default::default()
    };
    study::execute(&StudyConfig::Sweep(c), dir, &opts).unwrap();
    std::fs::read_to_string(dir.join("report.md")).unwrap()
}

#[test]
fn a_sweep_that_loses_targets_to_the_clock_says_so_in_its_report() {
    let tmp = std::env::temp_dir().join(format!("covey-clock-sweep-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    // Target 2 at 5 s: lost in both runs of duration 4 (runs 0 and 1), not in those of 6.
    let report = sweep(&tmp.join("lost"), 5.0);
    assert!(
        report.contains(
            "**The clock:** 2 targets in 2 runs never appeared: they appear at or after \
             mission.duration_s, where the runs end, so the figures above count only the \
             targets before it; raise mission.duration_s (runs 0, 1)."
        ),
        "{report}"
    );
    // Target 2 at 1 s: every run sees it, and the report has no such line.
    let report = sweep(&tmp.join("kept"), 1.0);
    assert!(!report.contains("The clock"), "{report}");
    let raw = std::fs::read_to_string(tmp.join("kept").join("runs").join("000000.json")).unwrap();
    assert!(!raw.contains("never_appeared"), "{raw}");
    let _ = std::fs::remove_dir_all(&tmp);
}
