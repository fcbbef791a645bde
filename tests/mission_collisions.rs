//! Collision cost of the approach: twelve members converging on one crowded target
//! collide when they all fly to the same service point (`direct`), and do not, or measurably
//! less, when each takes its own slot on a ring (`slots`). Counted from Rapier's contact events.

mod common;

use common::scenario::{build, field, one_target, uav};
use covey::mission::{EventLog, Mission, MissionEvent, RunOptions};
use covey::scenario::{Approach, Scenario, UavSpec};

/// Twelve UAVs on a 60 m ring around a target that needs all of them (each carries 0.1 of the
/// 1.15 required).
fn crowded() -> Scenario {
    let mut f = one_target("crowded", 3, field(300.0, 20.0, 60.0), 120.0, 1.15);
    f.mission.service_time_s = 10.0;
    for k in 0..12 {
        let a = std::f64::consts::TAU * k as f64 / 12.0;
        f.uav.push(UavSpec {
            sensing_radius_m: 100.0,
            ..uav(k + 1, [60.0 * a.cos(), 60.0 * a.sin(), 40.0], 0.1)
        });
    }
    build(f)
}

fn collisions_with(approach: Approach) -> (usize, bool) {
    let mut s = crowded();
    s.mission.approach = approach;
    let mut m = Mission::new(&s, RunOptions::default(), EventLog::in_memory());
    m.run(None, |_| {}).expect("mission runs");
    let ev = m.log.kept();
    let formed = ev
        .iter()
        .any(|(_, e)| matches!(e, MissionEvent::Coalition { members, .. } if members.len() == 12));
    assert!(formed, "{approach:?}: the coalition of all twelve forms");
    let executed = ev.iter().any(|(_, e)| {
        matches!(
            e,
            MissionEvent::Execution {
                completed: true,
                ..
            }
        )
    });
    let n = ev
        .iter()
        .filter(|(_, e)| {
            matches!(
                e,
                MissionEvent::Collision { task: Some(1), .. }
                    | MissionEvent::Collision {
                        other_task: Some(1),
                        ..
                    }
            )
        })
        .count();
    (n, executed)
}

#[test]
fn direct_approach_collides_and_slots_do_not() {
    let (direct, direct_done) = collisions_with(Approach::Direct);
    let (slots, slots_done) = collisions_with(Approach::Slots);
    assert!(
        direct_done && slots_done,
        "both approaches complete the task"
    );
    assert!(
        direct >= 3,
        "twelve members converging on one point collide: {direct}"
    );
    assert!(
        slots * 3 <= direct,
        "slots cut the collisions at least threefold: direct {direct}, slots {slots}"
    );
}
