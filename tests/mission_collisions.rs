//! Collision cost of the approach: twelve members converging on one crowded target
//! collide when they all fly to the same service point (`direct`), and do not, or measurably
//! less, when each takes its own slot on a ring (`slots`). Counted from Rapier's contact events.
//! Under ORCA the twelve `direct` members (balls, and f450 quadrotors) still arrive — the
//! cluster rule — and execute, with at least five times fewer collisions; every event of these
//! runs validates against `docs/events.schema.json`, collisions carrying parts and speeds.

mod common;

use common::scenario::{build, field, one_target, uav};
use covey::mission::{EventLog, Mission, MissionEvent, RunOptions};
use covey::model::TaskId;
use covey::scenario::{Approach, Scenario, UavSpec};

/// Twelve UAVs on a 60 m ring around a target that needs all of them (each carries 0.1 of the
/// 1.15 required).
fn crowded() -> Scenario {
    let mut f = one_target("crowded", 3, field(300.0, 20.0, 60.0), 120.0, 1.15);
    f.mission.service_time_s = 10.0;
    for k in 0..12 {
        let a = std::f64::consts::TAU * k as f64 / 12.0;
        f.uav.push(UavSpec {
            sensing_radius_m: Some(100.0),
            ..uav(k + 1, [60.0 * a.cos(), 60.0 * a.sin(), 40.0], 0.1)
        });
    }
    build(f)
}

fn collisions_with(approach: Approach) -> (usize, bool) {
    let s = crowded()
        .edited(|f| f.mission.approach = approach)
        .expect("crowded scenario");
    let mut m = Mission::new(&s, RunOptions::default(), EventLog::in_memory());
    m.run(None, |_| {}).expect("mission runs");
    let ev = m.log().kept();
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
                    task: Some(TaskId(1)),
                    ..
                } | MissionEvent::Collision {
                    other_task: Some(TaskId(1)),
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

/// The crowded mission with `edit` applied, its events written as `events.jsonl` lines.
fn events_of(edit: impl FnOnce(&mut covey::scenario::ScenarioFile)) -> Vec<serde_json::Value> {
    let s = crowded()
        .edited(edit)
        .expect("the edited scenario validates");
    let tmp = tempfile::NamedTempFile::new().unwrap();
    let file = std::fs::File::create(tmp.path()).unwrap();
    let mut m = Mission::new(
        &s,
        RunOptions::default(),
        EventLog::to(Box::new(covey::io::sink::JsonLines(file))),
    );
    m.run(None, |_| {}).expect("mission runs");
    drop(m);
    std::fs::read_to_string(tmp.path())
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

fn kind<'a>(ev: &'a [serde_json::Value], k: &str) -> Vec<&'a serde_json::Value> {
    ev.iter().filter(|e| e["kind"] == k).collect()
}

#[test]
fn orca_lets_twelve_direct_members_arrive_without_colliding_point_and_quadrotor() {
    let schema: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/events.schema.json"),
        )
        .unwrap(),
    )
    .unwrap();
    for quad in [false, true] {
        let body = |f: &mut covey::scenario::ScenarioFile| {
            f.mission.approach = Approach::Direct;
            if quad {
                f.physics.model = covey::physics::PhysicsModel::Quadrotor;
                f.physics.airframe = covey::physics::AirframeName::F450;
                for u in &mut f.uav {
                    u.radius_m = None;
                }
            }
        };
        let none = events_of(body);
        let orca = events_of(|f| {
            body(f);
            f.mission.avoidance = covey::scenario::Avoidance::Orca;
        });
        for ev in [&none, &orca] {
            for e in ev.iter() {
                common::schema::check(&schema, e).unwrap_or_else(|m| panic!("{m}: {e}"));
            }
        }
        let hits = kind(&none, "collision");
        assert!(
            hits.len() >= 3,
            "quad {quad}: direct without avoidance collides"
        );
        for h in &hits {
            assert!(
                h["part"].is_string() && h["relative_speed_mps"].as_f64() > Some(0.0),
                "{h}"
            );
        }
        if quad {
            assert!(hits.iter().any(|h| h["part"] == "rotor"), "rotors strike");
        }
        let done = kind(&orca, "execution");
        assert!(
            done.iter().any(|e| e["completed"] == true),
            "quad {quad}: under ORCA the twelve still arrive and execute"
        );
        let arrivals = kind(&orca, "arrival").len();
        assert!(arrivals >= 12, "quad {quad}: {arrivals} arrivals");
        let with = kind(&orca, "collision").len();
        assert!(
            with * 5 <= hits.len(),
            "quad {quad}: ORCA cuts collisions at least fivefold: {} → {with}",
            hits.len()
        );
    }
}

#[test]
fn disable_above_mps_spares_the_uavs_of_slower_impacts() {
    let disabled = |above: f64| {
        let ev = events_of(|f| {
            f.mission.approach = Approach::Direct;
            f.mission.collisions = covey::scenario::CollisionPolicy::Disable;
            f.mission.disable_above_mps = above;
        });
        let hits = kind(&ev, "collision");
        let fastest = hits
            .iter()
            .filter_map(|h| h["relative_speed_mps"].as_f64())
            .fold(0.0, f64::max);
        let lost = kind(&ev, "disabled")
            .iter()
            .filter(|e| e["reason"] == "collision")
            .count();
        (hits.len(), fastest, lost)
    };
    let (hits, fastest, lost) = disabled(0.0);
    assert!(
        hits > 0 && lost > 0,
        "every contact disables: {hits} hits, {lost} lost"
    );
    // Above the fastest impact of that run, no contact is fast enough to disable.
    let (hits_high, _, lost_high) = disabled(fastest + 50.0);
    assert!(hits_high > 0, "still collides");
    assert_eq!(lost_high, 0, "a graze below the threshold is not a loss");
}
