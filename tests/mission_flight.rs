//! Flight behaviours of the mission: a coalition chases a moving target and executes
//! where the target has got to, and members that spent their resources fly back to the base,
//! refill to what they started with, and return to the search.

mod common;

use common::scenario::{build, field, one_target, uav};
use covey::mission::{EventLog, Mission, MissionEvent, RunOptions, UavActivity};
use covey::model::TaskId;
use covey::scenario::{self, Motion, UavSpec};

#[test]
fn a_coalition_chases_a_moving_target() {
    let mut f = one_target("chase", 2, field(600.0, 30.0, 50.0), 200.0, 1.0);
    f.target[0].motion = Motion::ConstantVelocity {
        velocity_mps: [3.0, 1.0, 0.0],
    };
    for k in 0..4 {
        let a = std::f64::consts::TAU * k as f64 / 4.0;
        f.uav.push(UavSpec {
            sensing_radius_m: Some(120.0),
            ..uav(k + 1, [90.0 * a.cos(), 90.0 * a.sin(), 40.0], 0.4)
        });
    }
    let s = build(f);
    let mut m = Mission::new(&s, RunOptions::default(), EventLog::in_memory());
    let mut at_execution = None;
    while m.ended().is_none() && m.time_s() < 200.0 {
        m.step().unwrap();
        if at_execution.is_some() {
            continue;
        }
        let members = m.log().kept().iter().find_map(|(_, e)| match e {
            MissionEvent::Execution {
                task: TaskId(1),
                completed: true,
                members,
                ..
            } => Some(members.clone()),
            _ => None,
        });
        if let Some(members) = members {
            // The step that executed it: the members have not moved off yet.
            let target = m.targets()[0].position;
            let gaps: Vec<f64> = members
                .iter()
                .map(|id| {
                    let i = m.uavs().iter().position(|u| u.uav.id == *id).unwrap();
                    m.uav_position(i).truncate().distance(target.truncate())
                })
                .collect();
            at_execution = Some((target, members, gaps));
        }
    }
    let (p, members, gaps) = at_execution.expect("the moving target's task is completed");
    assert!(
        p.truncate().length() > 30.0,
        "the target moved away from the origin: {p}"
    );
    let ring = s.mission().slot_radius_m;
    for g in &gaps {
        assert!(
            *g <= ring + 2.0 * s.mission().arrival_radius_m + 5.0,
            "members kept up with the target: {gaps:?}"
        );
    }
    assert!(
        members.len() >= 3,
        "1.0 needs three of the 0.4 UAVs: {members:?}"
    );
}

#[test]
fn spent_members_refill_at_the_base_and_search_again() {
    let s = scenario::parse(scenario::PAPER_SCENARIO, "paper.toml").unwrap();
    assert!(s.mission().replenish);
    let mut m = Mission::new(&s, RunOptions::default(), EventLog::in_memory());
    m.run(Some(300.0), |_| {}).unwrap();
    let ev = m.log().kept();
    let (k, uav) = ev
        .iter()
        .enumerate()
        .find_map(|(k, (_, e))| match e {
            MissionEvent::Replenishing { uav } => Some((k, *uav)),
            _ => None,
        })
        .expect("some member goes to refill");
    assert!(
        ev[k..]
            .iter()
            .any(|(_, e)| matches!(e, MissionEvent::Replenished { uav: u } if *u == uav)),
        "U{uav} refills"
    );
    // Whoever refilled and has done nothing since holds what it started with.
    for u in m.uavs() {
        if u.activity == UavActivity::Searching && u.uav.resources == u.start_resources {
            return;
        }
    }
    panic!("no searching UAV holds its starting resources after refilling");
}
