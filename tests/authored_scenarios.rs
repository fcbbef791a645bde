//! Scenarios nobody here wrote work (issue 26): the scenarios a first-time author writes from the
//! README's example alone (`covey::study::authored`: no `[game]`, `[comms]`, `[mission]` or
//! `[physics]` section) complete their targets under the calibrated defaults, and every target
//! not completed says why. With the first sensor model's default (a 50 m sphere, which never
//! sees the ground from the 50–150 m altitude band) nothing is detected, `scenario check` warns
//! and each target's reason gives the closest approach. The full measurement over many seeds is
//! `cargo run --release --example calibrate_defaults` (docs/scenarios.md, "What the defaults do").

use covey::mission::{EventLog, Mission, Outcome, RunOptions};
use covey::scenario::{self, Scenario};
use covey::study::authored::authored;

/// The first `n` authored scenarios (from seed 1) with at most `max_uavs` UAVs, so the debug
/// test stays short.
fn small(n: usize, max_uavs: usize) -> Vec<Scenario> {
    (1..)
        .map(|seed| scenario::from_file(authored(seed), "authored").unwrap())
        .filter(|s| s.fleet().len() <= max_uavs)
        .take(n)
        .collect()
}

fn fly(s: &Scenario) -> Mission {
    let mut m = Mission::new(s, RunOptions::default(), EventLog::discard());
    m.run(Some(900.0), |_| {}).unwrap();
    m
}

#[test]
fn authored_scenarios_complete_their_targets_and_explain_the_rest() {
    let (mut targets, mut done) = (0, 0);
    for s in small(4, 12) {
        assert!(
            s.warnings().is_empty(),
            "{}: the defaults raise no warning: {:?}",
            s.name(),
            s.warnings()
        );
        let m = fly(&s);
        for t in m.target_outcomes() {
            targets += 1;
            if t.outcome == Outcome::Completed {
                done += 1;
                assert!(t.reason.is_none());
            } else {
                let reason = t.reason.as_deref().unwrap_or("");
                assert!(
                    !reason.is_empty(),
                    "{}: target {} has a reason",
                    s.name(),
                    t.id
                );
            }
        }
    }
    assert!(
        done * 100 >= targets * 85,
        "at least 85 % completed: {done} of {targets}"
    );
}

#[test]
fn the_old_sphere_sees_nothing_and_every_target_says_how_close_it_came() {
    let s = &small(1, 12)[0];
    let old = s
        .edited(|f| {
            for u in &mut f.uav {
                u.sensing_radius_m = Some(50.0);
            }
            f.mission.duration_s = 120.0;
        })
        .unwrap();
    // The checker predicts it, once for all the targets on the ground.
    let unseen: Vec<_> = old
        .warnings()
        .iter()
        .filter(|w| w.to_string().contains("can be seen by no UAV"))
        .collect();
    assert_eq!(unseen.len(), 1, "{:?}", old.warnings());
    let m = fly(&old);
    for t in m.target_outcomes() {
        assert_eq!(t.outcome, Outcome::NeverDetected, "target {}", t.id);
        let reason = t.reason.unwrap();
        let closest: f64 = reason
            .split("the closest any sensor came was ")
            .nth(1)
            .and_then(|r| r.split(" m").next())
            .and_then(|x| x.parse().ok())
            .unwrap_or_else(|| panic!("a closest approach in: {reason}"));
        // Flying at 50 m or higher, a 50 m sphere never comes within 0 m of the ground.
        assert!(closest > 0.0 && closest < 200.0, "{reason}");
    }
}
