//! Flight behaviours of the mission: a coalition chases a moving target and executes
//! where the target has got to, and members that spent their resources fly back to the base,
//! refill to what they started with, and return to the search.

use covey::mission::{EventLog, Mission, MissionEvent, RunOptions, UavActivity};
use covey::scenario;

#[test]
fn a_coalition_chases_a_moving_target() {
    let mut text = String::from(
        r#"
[scenario]
name = "chase"
seed = 2
[field]
radius_m = 600.0
altitude_min_m = 30.0
altitude_max_m = 50.0
[[resource]]
name = "r1"
[game]
kappa = 10.0
snr_threshold = 0.001
[mission]
duration_s = 200.0
[[target]]
id = 1
position = [0.0, 0.0, 0.0]
requirement = [1.0]
motion = { kind = "constant_velocity", velocity_mps = [3.0, 1.0, 0.0] }
"#,
    );
    for k in 0..4 {
        let a = std::f64::consts::TAU * k as f64 / 4.0;
        text += &format!(
            "[[uav]]\nid = {}\nposition = [{:.3}, {:.3}, 40.0]\nresources = [0.4]\nsensing_radius_m = 120.0\n",
            k + 1,
            90.0 * a.cos(),
            90.0 * a.sin()
        );
    }
    let s = scenario::parse(&text, "chase.toml").unwrap();
    let mut m = Mission::new(&s, RunOptions::default(), EventLog::in_memory());
    let mut at_execution = None;
    while m.ended().is_none() && m.time_s() < 200.0 {
        m.step().unwrap();
        if at_execution.is_some() {
            continue;
        }
        let members = m.log.kept().iter().find_map(|(_, e)| match e {
            MissionEvent::Execution {
                task: 1,
                completed: true,
                members,
                ..
            } => Some(members.clone()),
            _ => None,
        });
        if let Some(members) = members {
            // The step that executed it: the members have not moved off yet.
            let target = m.targets[0].position;
            let gaps: Vec<f64> = members
                .iter()
                .map(|id| {
                    let i = m.uavs.iter().position(|u| u.uav.id == *id).unwrap();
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
    let ring = s.mission.slot_radius_m;
    for g in &gaps {
        assert!(
            *g <= ring + 2.0 * s.mission.arrival_radius_m + 5.0,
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
    assert!(s.mission.replenish);
    let mut m = Mission::new(&s, RunOptions::default(), EventLog::in_memory());
    m.run(Some(300.0), |_| {}).unwrap();
    let ev = m.log.kept();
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
    for u in &m.uavs {
        if u.activity == UavActivity::Searching && u.uav.resources == u.start_resources {
            return;
        }
    }
    panic!("no searching UAV holds its starting resources after refilling");
}
