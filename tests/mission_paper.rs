//! The paper scenario flown as a physics mission to the end: every target is detected
//! and prosecuted, coalition members arrive before their task is executed, and the credits move
//! as MODEL.md §7 says (selfish members gain nothing, credits stay in [0, C], the update
//! normalises).

use covey::mission::{CreditChange, EventLog, Mission, MissionEvent, RunOptions};
use covey::model::{TaskId, UavId};
use covey::scenario;
use std::collections::{BTreeMap, BTreeSet};

#[test]
fn the_paper_mission_detects_prosecutes_and_credits_every_target() {
    let s = scenario::parse(scenario::PAPER_SCENARIO, "paper.toml").expect("paper scenario");
    let mut m = Mission::new(&s, RunOptions::default(), EventLog::in_memory());
    m.run(None, |_| {}).expect("mission runs");
    let events = m.log().kept();
    let selfish: BTreeSet<UavId> = s
        .fleet()
        .iter()
        .filter(|u| u.behaviour.is_selfish())
        .map(|u| u.id)
        .collect();
    assert_eq!(selfish, BTreeSet::from([UavId(5), UavId(6)]));

    let mut detected = BTreeSet::new();
    let mut executed = BTreeSet::new();
    let mut coalition: BTreeMap<TaskId, Vec<UavId>> = BTreeMap::new();
    let mut arrived: BTreeMap<TaskId, BTreeSet<UavId>> = BTreeMap::new();
    let mut updates = 0;
    for (t, e) in events {
        match e {
            MissionEvent::Detection { task, .. } => {
                detected.insert(*task);
            }
            MissionEvent::Coalition { task, members, .. } => {
                coalition.insert(*task, members.clone());
                arrived.insert(*task, BTreeSet::new());
            }
            MissionEvent::Arrival { task, uav } => {
                assert!(
                    coalition[task].contains(uav),
                    "U{uav} arrived for task {task} it is not in"
                );
                arrived.get_mut(task).unwrap().insert(*uav);
            }
            MissionEvent::Execution { task, members, .. } => {
                assert_eq!(
                    &coalition[task], members,
                    "task {task} executed by its coalition"
                );
                let all: BTreeSet<UavId> = members.iter().copied().collect();
                assert_eq!(
                    arrived[task], all,
                    "t = {t}: task {task} executed before every member arrived"
                );
                executed.insert(*task);
            }
            MissionEvent::CreditUpdate { members, .. } => {
                updates += 1;
                for &CreditChange {
                    uav,
                    delta: gain,
                    credit: after,
                } in members
                {
                    assert!(
                        (0.0..=1.0).contains(&after),
                        "U{uav} credit {after} outside [0, C]"
                    );
                    assert!(gain >= 0.0);
                    if selfish.contains(&uav) {
                        assert_eq!(
                            gain, 0.0,
                            "selfish U{uav} (q = 1) contributed nothing, so gains nothing"
                        );
                    }
                }
            }
            _ => {}
        }
    }
    let targets: BTreeSet<TaskId> = s.targets().iter().map(|t| t.id).collect();
    assert_eq!(detected, targets, "every target is detected");
    assert_eq!(executed, targets, "every target is prosecuted");
    assert!(updates >= 2);
    // After the first update some UAV gained, so the normalisation puts the selfish at 0 and
    // some cooperative UAV at C.
    let summary = m.summary();
    let credits: BTreeMap<UavId, f64> = summary
        .final_credits
        .iter()
        .map(|c| (c.uav, c.credit))
        .collect();
    for u in &selfish {
        assert_eq!(credits[u], 0.0, "selfish U{u} ends at the bottom");
    }
    let best = credits.values().copied().fold(0.0, f64::max);
    assert_eq!(
        best, 1.0,
        "the normalisation puts the best UAV at C: {credits:?}"
    );
    assert!(summary.steps > 0 && !m.timeseries().is_empty());
}
