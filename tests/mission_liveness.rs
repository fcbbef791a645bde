//! Missions that never stall (MODEL.md §2c). Two members sent across each other's paths meet
//! head-on and push against each other: the `stuck` rule re-assigns their slots and they arrive
//! (point model and quadrotors, with and without ORCA); stuck again after the re-assignment, the
//! coalition is released (`coalition_released`, reason `stuck`), the target counts an attempt
//! and is served later. A leader that waits because every UAV it needs is busy is retried as soon
//! as another coalition's execution frees them, not only by the clock. Slots are assigned by
//! least total distance, so a coalition left alone never crosses. The paper mission with trust
//! off, on the seeds that used to fall silent for 420–790 s, never goes 150 s without an event.

mod common;

use common::scenario::{build, field, one_target, uav};
use covey::mission::{EventLog, Mission, MissionEvent, ReleaseReason, RunOptions};
use covey::model::TaskId;
use covey::physics::PhysicsModel;
use covey::scenario::{Avoidance, Scenario, ScenarioFile, TargetSpec, UavSpec};

/// Two UAVs 60 m west and east of a target that needs both (0.6 each of 1.0), at the service
/// altitude, so that each one's path to the other's slot is the line through the other.
fn pair() -> ScenarioFile {
    let mut f = one_target("pair", 11, field(300.0, 10.0, 60.0), 200.0, 1.0);
    for (id, x) in [(1, -60.0), (2, 60.0)] {
        f.uav.push(UavSpec {
            sensing_radius_m: Some(100.0),
            ..uav(id, [x, 0.0, 20.0], 0.6)
        });
    }
    f
}

/// Flies until task 1's coalition is agreed, then sends its members across each other (member
/// 1, in the west, to the east slot; member 2 to the west slot) and, when `reassigned`, marks
/// its one re-assignment as spent. Returns the mission run to its end.
fn crossed(s: &Scenario, reassigned: bool) -> Mission {
    let mut m = Mission::new(s, RunOptions::default(), EventLog::in_memory());
    for _ in 0..240 * 5 {
        m.step().unwrap();
        if m.task(TaskId(1)).is_some_and(|a| a.coalition.is_some()) {
            break;
        }
    }
    let a = m
        .task_mut_unchecked(TaskId(1))
        .expect("task 1's coalition is agreed");
    assert_eq!(a.members, vec![1, 2]);
    // The least-distance assignment gave each the slot on its own side (slot 0 is east).
    assert_eq!(a.slots, vec![1, 0], "west member west, east member east");
    a.slots = vec![0, 1];
    a.reassigned = reassigned;
    m.run(None, |_| {}).unwrap();
    m
}

fn events(m: &Mission) -> Vec<&MissionEvent> {
    m.log().kept().iter().map(|(_, e)| e).collect()
}

fn completed(m: &Mission) -> bool {
    events(m).iter().any(|e| {
        matches!(
            e,
            MissionEvent::Execution {
                task: TaskId(1),
                completed: true,
                ..
            }
        )
    })
}

#[test]
fn a_stuck_pair_is_unstuck_by_reassigning_its_slots() {
    for (model, avoidance) in [
        (PhysicsModel::Point, Avoidance::None),
        (PhysicsModel::Point, Avoidance::Orca),
        (PhysicsModel::Quadrotor, Avoidance::None),
    ] {
        let s = build(pair())
            .edited(|f| {
                f.physics.model = model;
                f.mission.avoidance = avoidance;
            })
            .unwrap();
        let m = crossed(&s, false);
        let ev = events(&m);
        let stuck = ev
            .iter()
            .filter(|e| {
                matches!(
                    e,
                    MissionEvent::Stuck {
                        task: TaskId(1),
                        ..
                    }
                )
            })
            .count();
        let released = ev
            .iter()
            .any(|e| matches!(e, MissionEvent::CoalitionReleased { .. }));
        assert!(completed(&m), "{model:?} {avoidance:?}: the task is done");
        assert!(!released, "{model:?} {avoidance:?}: no release was needed");
        if avoidance == Avoidance::None && model == PhysicsModel::Point {
            // Head-on balls at the same height stop each other dead: exactly the stall.
            assert_eq!(
                stuck, 1,
                "one stuck event, then the re-assignment frees them"
            );
        }
        assert!(
            m.time_s() < 120.0,
            "{model:?} {avoidance:?}: done at {:.1} s, not stalled",
            m.time_s()
        );
    }
}

#[test]
fn stuck_again_after_reassignment_releases_the_coalition() {
    let s = build(pair());
    let m = crossed(&s, true);
    let ev = events(&m);
    let at = ev
        .iter()
        .position(|e| {
            matches!(
                e,
                MissionEvent::CoalitionReleased {
                    task: TaskId(1),
                    reason: ReleaseReason::Stuck,
                    ..
                }
            )
        })
        .expect("the coalition is released");
    assert!(matches!(
        ev[at - 1],
        MissionEvent::Stuck {
            task: TaskId(1),
            ..
        }
    ));
    // The target is unassigned again: detected anew and then served.
    assert!(ev[at..].iter().any(|e| matches!(
        e,
        MissionEvent::Detection {
            task: TaskId(1),
            ..
        }
    )));
    assert!(completed(&m));
    assert_eq!(
        m.targets()[0].released,
        1,
        "the release counts as an attempt"
    );
    assert_eq!(m.targets()[0].attempts(), 1);
}

/// Target 1 needs UAVs 1 and 2 (1.9 of their 1.0 each; UAV 3, 400 m away, would only add
/// excess); target 2 appears at 0.5 s next to UAV 3, which holds 0.62 of the 0.65 it needs: UAVs 1
/// and 2 are then busy, so UAV 3 waits until their execution frees them with 0.05 each left.
fn busy_then_free() -> ScenarioFile {
    let mut f = one_target("retry", 5, field(400.0, 30.0, 60.0), 300.0, 1.9);
    f.target[0].position = Some([-100.0, 0.0, 0.0]);
    f.uav.push(uav(1, [-100.0, 10.0, 40.0], 1.0));
    f.uav.push(uav(2, [-100.0, -10.0, 40.0], 1.0));
    f.uav.push(UavSpec {
        sensing_radius_m: Some(50.0),
        ..uav(3, [300.0, 0.0, 40.0], 0.62)
    });
    let mut t2 = TargetSpec::new(2, covey::scenario::ResourceVector::fixed(&[0.65]));
    t2.position = Some([300.0, 0.0, 0.0]);
    t2.time_s = 0.5;
    f.target.push(t2);
    // Only executions may retry it here, not the clock.
    f.mission.retry_interval_s = 1e6;
    f
}

#[test]
fn a_waiting_leader_is_retried_when_another_coalition_frees_uavs() {
    let s = build(busy_then_free());
    let mut m = Mission::new(&s, RunOptions::default(), EventLog::in_memory());
    m.run(None, |_| {}).unwrap();
    let kept = m.log().kept();
    let time_of = |pred: &dyn Fn(&MissionEvent) -> bool| {
        kept.iter()
            .find(|(_, e)| pred(e))
            .map(|(t, _)| *t)
            .unwrap_or_else(|| panic!("no such event in {kept:#?}"))
    };
    let waited = time_of(&|e| {
        matches!(
            e,
            MissionEvent::Infeasible {
                task: TaskId(2),
                ..
            }
        )
    });
    let freed = time_of(&|e| {
        matches!(
            e,
            MissionEvent::Execution {
                task: TaskId(1),
                ..
            }
        )
    });
    let formed = time_of(&|e| {
        matches!(
            e,
            MissionEvent::Coalition {
                task: TaskId(2),
                ..
            }
        )
    });
    assert!(waited < freed, "UAV 3 waits while 1 and 2 serve task 1");
    assert!(
        formed >= freed && formed < freed + 0.1,
        "retried at the execution ({freed:.2} s), formed at {formed:.2} s"
    );
    assert!(kept.iter().any(|(_, e)| matches!(
        e,
        MissionEvent::Execution {
            task: TaskId(2),
            completed: true,
            ..
        }
    )));
    // The waiting leader said why it waited: every UAV that could bid was short.
    let reason = kept
        .iter()
        .find_map(|(_, e)| match e {
            MissionEvent::Infeasible {
                task: TaskId(2),
                reason,
                ..
            } => Some(reason.clone()),
            _ => None,
        })
        .unwrap();
    assert!(
        reason.starts_with("resources:") && reason.contains("short of r1 by 0.03"),
        "{reason}"
    );
}

#[test]
fn a_waiting_leader_is_retried_by_the_clock() {
    // Target 2 needs 2.0, more than UAV 3 and the others' leftovers ever hold: no execution
    // frees enough, and the clock retries UAV 3 every retry_interval_s all the same.
    let s = build(busy_then_free())
        .edited(|f| {
            f.target[1].requirement = covey::scenario::ResourceVector::fixed(&[2.0]);
            f.mission.retry_interval_s = 15.0;
            f.mission.duration_s = 100.0;
        })
        .unwrap();
    let mut m = Mission::new(&s, RunOptions::default(), EventLog::in_memory());
    m.run(None, |_| {}).unwrap();
    let times: Vec<f64> = m
        .log()
        .kept()
        .iter()
        .filter(|(_, e)| {
            matches!(
                e,
                MissionEvent::Infeasible {
                    task: TaskId(2),
                    ..
                }
            )
        })
        .map(|(t, _)| *t)
        .collect();
    assert!(
        times.len() >= 6,
        "0.5 s, the execution, then every 15 s: {times:?}"
    );
    for w in times.windows(2) {
        assert!(
            w[1] - w[0] <= 15.0 + 0.1,
            "retried within the interval: {times:?}"
        );
    }
}

#[test]
fn the_paper_mission_with_trust_off_never_falls_silent() {
    // Seeds 1, 3, 4 and 6 fell silent for 420–790 s before slots were assigned, stuck members
    // released and waiting leaders retried by the clock (issue 26).
    let paper = covey::scenario::resolve("paper").unwrap();
    for seed in [1u64, 3, 4, 6] {
        let s = paper
            .edited(|f| {
                f.scenario.seed = seed;
                f.game.trust = covey::game::TrustMode::Off;
            })
            .unwrap();
        let mut m = Mission::new(&s, RunOptions::default(), EventLog::in_memory());
        m.run(None, |_| {}).unwrap();
        let times: Vec<f64> = m.log().kept().iter().map(|(t, _)| *t).collect();
        let (gap, at) = times
            .windows(2)
            .map(|w| (w[1] - w[0], w[0]))
            .fold((0.0, 0.0), |a, b| if b.0 > a.0 { b } else { a });
        assert!(
            gap <= 150.0,
            "seed {seed}: silent for {gap:.1} s from {at:.1} s"
        );
    }
}
