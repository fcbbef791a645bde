//! Collision cost of the approach: twelve members converging on one crowded target
//! collide when they all fly to the same service point (`direct`), and do not, or measurably
//! less, when each takes its own slot on a ring (`slots`). Counted from Rapier's contact events.

use covey::mission::{EventLog, Mission, MissionEvent, RunOptions};
use covey::scenario;
use covey::scenario::Approach;

/// Twelve UAVs on a 60 m ring around a target that needs all of them (each carries 0.1 of the
/// 1.15 required).
fn crowded() -> String {
    let mut s = String::from(
        r#"
[scenario]
name = "crowded"
seed = 3
[field]
radius_m = 300.0
altitude_min_m = 20.0
altitude_max_m = 60.0
[[resource]]
name = "r1"
[game]
kappa = 10.0
snr_threshold = 0.001
[mission]
duration_s = 120.0
service_time_s = 10.0
[[target]]
id = 1
position = [0.0, 0.0, 0.0]
requirement = [1.15]
"#,
    );
    for k in 0..12 {
        let a = std::f64::consts::TAU * k as f64 / 12.0;
        s += &format!(
            "[[uav]]\nid = {}\nposition = [{:.3}, {:.3}, 40.0]\nresources = [0.1]\nsensing_radius_m = 100.0\n",
            k + 1,
            60.0 * a.cos(),
            60.0 * a.sin()
        );
    }
    s
}

fn collisions_with(approach: Approach) -> (usize, bool) {
    let mut s = scenario::parse(&crowded(), "crowded.toml").expect("valid scenario");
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
                MissionEvent::Collision {
                    task_a: Some(1),
                    ..
                } | MissionEvent::Collision {
                    task_b: Some(1),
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
