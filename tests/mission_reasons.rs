//! Reasons that name the real cause (MODEL.md §2c): a target never detected while one
//! coalition held the whole fleet says for how long no UAV searched and which coalition held
//! them, instead of a closest approach that reads as a sensor fault; with searchers about, the
//! reason is the closest approach alone.

mod common;

use common::scenario::{build, field, one_target, uav};
use covey::mission::{EventLog, Mission, Outcome, RunOptions};
use covey::scenario::{ResourceVector, Scenario, TargetSpec};

/// Ten UAVs around target 1 at the origin, which needs all of them (0.1 each of 0.95) and holds
/// them for `service_s`; target 2 appears at 5 s 250 m away.
fn held(service_s: f64) -> Scenario {
    let mut f = one_target("held", 2, field(300.0, 20.0, 40.0), 150.0, 0.95);
    f.mission.service_time_s = service_s;
    for k in 0..10 {
        let a = std::f64::consts::TAU * k as f64 / 10.0;
        f.uav
            .push(uav(k + 1, [20.0 * a.cos(), 20.0 * a.sin(), 30.0], 0.1));
    }
    let mut far = TargetSpec::new(2, ResourceVector::fixed(&[0.05]));
    far.position = Some([250.0, 0.0, 0.0]);
    far.time_s = 5.0;
    f.target.push(far);
    build(f)
}

fn reason_of_target_2(s: &Scenario) -> (Outcome, String) {
    let mut m = Mission::new(s, RunOptions::default(), EventLog::discard());
    m.run(None, |_| {}).unwrap();
    let t = m
        .target_outcomes()
        .into_iter()
        .find(|t| t.id.get() == 2)
        .unwrap();
    (t.outcome, t.reason.unwrap_or_default())
}

#[test]
fn never_detected_while_the_fleet_was_held_says_so() {
    let (outcome, reason) = reason_of_target_2(&held(400.0));
    assert_eq!(outcome, Outcome::NeverDetected, "{reason}");
    assert!(reason.contains("no UAV searched"), "{reason}");
    assert!(
        reason.contains("held by the coalition of target 1 (10 UAVs)"),
        "{reason}"
    );
    // The seconds without a searcher are most of the target's life (it appeared at 5 s).
    let unsearched: f64 = reason
        .split("for ")
        .nth(1)
        .and_then(|r| r.split(" s of it no UAV searched").next())
        .and_then(|x| x.parse().ok())
        .unwrap_or_else(|| panic!("a duration in: {reason}"));
    assert!(unsearched >= 100.0, "{reason}");
}

#[test]
fn with_searchers_about_the_reason_is_the_closest_approach() {
    // A short service: the ten go back to searching, and whatever becomes of target 2, no
    // scarcity is reported for it.
    let (_, reason) = reason_of_target_2(&held(2.0));
    assert!(!reason.contains("no UAV searched"), "{reason}");
}
