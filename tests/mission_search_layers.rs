//! Search without collisions (MODEL.md §2d): a fleet denser than its altitude band's layers
//! (here 60 UAVs in a 30 m band, eleven layers 3 m apart, so about five UAVs a layer) sweeps
//! its sectors for minutes, point balls and cf2x quadrotors, and no two UAVs that have no task
//! ever touch. Layers a body plus the safety distance apart keep neighbouring sectors apart in
//! height, and sweeps that turn inside their sectors keep them apart where they meet. Counted
//! from Rapier's contact events; the target needs more than the fleet holds, so nobody leaves
//! the search for long.

mod common;

use common::scenario::{build, field, one_target};
use covey::mission::{EventLog, Mission, MissionEvent, RunOptions};
use covey::physics::PhysicsModel;
use covey::scenario::{ResourceVector, Scenario, UavSpec};

/// `count` UAVs drawn at random in a 400 m field with a 50–80 m band, searching for `duration_s`.
fn dense(count: u32, model: PhysicsModel, duration_s: f64) -> Scenario {
    let mut f = one_target("dense search", 5, field(400.0, 50.0, 80.0), duration_s, 1e3);
    f.physics.model = model;
    let mut u = UavSpec::new(ResourceVector::fixed(&[0.5]));
    u.count = count;
    f.uav.push(u);
    build(f)
}

/// Collisions between two UAVs with no task, and all UAV–UAV collisions.
fn collisions(s: &Scenario) -> (usize, usize, Vec<String>) {
    let mut m = Mission::new(s, RunOptions::default(), EventLog::in_memory());
    m.run(None, |_| {}).expect("the mission runs");
    let (mut taskless, mut all, mut which) = (0, 0, Vec::new());
    for (t, e) in m.log().kept() {
        if let MissionEvent::Collision {
            uav,
            other,
            task,
            other_task,
            ..
        } = e
        {
            all += 1;
            if task.is_none() && other_task.is_none() {
                taskless += 1;
                which.push(format!("{uav} and {other} at {t:.1} s"));
            }
        }
    }
    (taskless, all, which)
}

#[test]
fn a_dense_fleet_of_balls_searches_without_a_collision() {
    let s = dense(60, PhysicsModel::Point, 240.0);
    let (taskless, _, which) = collisions(&s);
    assert_eq!(taskless, 0, "searching balls collided: {which:?}");
}

#[test]
fn a_dense_fleet_of_quadrotors_searches_without_a_collision() {
    let s = dense(40, PhysicsModel::Quadrotor, 150.0);
    let (taskless, _, which) = collisions(&s);
    assert_eq!(taskless, 0, "searching quadrotors collided: {which:?}");
}
