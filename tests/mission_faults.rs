//! Faults the mission survives: a UAV disabled mid-flight makes its coalition re-form
//! without it; a controller gain that overflows the thrust to NaN, and a UAV outside the field,
//! are reported as events and the run goes on to finish its tasks.

use covey::mission::{
    DisableReason, EventLog, Fault, Mission, MissionEvent, RunOptions, UavActivity,
};
use covey::scenario;

/// Six UAVs around a static target that needs three of them (each carries 0.4 of 1.0).
fn field(extra: &str) -> String {
    let mut s = String::from(
        r#"
[scenario]
name = "faults"
seed = 5
[field]
radius_m = 400.0
altitude_min_m = 30.0
altitude_max_m = 60.0
[[resource]]
name = "r1"
[game]
kappa = 10.0
snr_threshold = 0.001
[mission]
duration_s = 300.0
[[target]]
id = 1
position = [0.0, 0.0, 0.0]
requirement = [1.0]
"#,
    );
    for k in 0..6 {
        let a = std::f64::consts::TAU * k as f64 / 6.0;
        let r = 80.0 + 30.0 * k as f64;
        s += &format!(
            "[[uav]]\nid = {}\nposition = [{:.3}, {:.3}, 40.0]\nresources = [0.4]\nsensing_radius_m = 100.0\n",
            k + 1,
            r * a.cos(),
            r * a.sin()
        );
    }
    s + extra
}

fn kinds(m: &Mission) -> Vec<&MissionEvent> {
    m.log.kept().iter().map(|(_, e)| e).collect()
}

#[test]
fn a_member_disabled_in_flight_makes_its_coalition_reform_without_it() {
    let s = scenario::parse(&field(""), "faults.toml").unwrap();
    let mut m = Mission::new(&s, RunOptions::default(), EventLog::in_memory());
    // Fly until a coalition is on its way.
    let mut victim = None;
    for _ in 0..240 * 30 {
        m.step().unwrap();
        if let Some(a) = m.task(1) {
            if let Some(&f) = a.members.iter().find(|&&u| u != a.leader) {
                let i = m.uavs.iter().position(|u| u.uav.id == f).unwrap();
                if m.uavs[i].activity == UavActivity::Flying(1) {
                    victim = Some(f);
                    break;
                }
            }
        }
    }
    let victim = victim.expect("a follower is flying to the target");
    for _ in 0..240 {
        m.step().unwrap();
    }
    assert!(m.inject_fault(victim, "injected motor failure"));
    assert!(
        !m.inject_fault(victim, "twice"),
        "a disabled UAV cannot fail again"
    );
    m.run(None, |_| {}).unwrap();
    let ev = kinds(&m);
    let at = ev
        .iter()
        .position(
            |e| matches!(e, MissionEvent::Reformation { task: 1, without } if *without == victim),
        )
        .expect("the coalition re-forms");
    let again = ev[at..]
        .iter()
        .find_map(|e| match e {
            MissionEvent::Coalition {
                task: 1, members, ..
            } => Some(members.clone()),
            _ => None,
        })
        .expect("a new coalition is agreed");
    assert!(
        !again.contains(&victim),
        "{again:?} still holds the disabled U{victim}"
    );
    assert!(ev[at..].iter().any(|e| matches!(
        e,
        MissionEvent::Execution {
            task: 1,
            completed: true,
            ..
        }
    )));
    let i = m.uavs.iter().position(|u| u.uav.id == victim).unwrap();
    assert_eq!(m.uavs[i].activity, UavActivity::Disabled);
    // Without thrust it falls and reaches the ground.
    assert!(m.uav_position(i).z < 2.0, "{}", m.uav_position(i));
}

#[test]
fn a_diverging_controller_is_a_fault_event_and_the_run_goes_on() {
    let extra = "[[uav]]\nid = 7\nposition = [150.0, 150.0, 45.0]\nresources = [0.0]\nvelocity_gain = 1e308\n";
    let s = scenario::parse(&field(extra), "faults.toml").unwrap();
    let mut m = Mission::new(&s, RunOptions::default(), EventLog::in_memory());
    m.run(None, |_| {}).unwrap();
    let ev = kinds(&m);
    let fault = ev
        .iter()
        .position(
            |e| matches!(e, MissionEvent::Fault { uav: 7, fault: Fault::ControllerOutput(f) } if !f.iter().all(|x| x.is_finite())),
        )
        .expect("the overflowing controller is reported");
    assert!(matches!(
        ev[fault + 1],
        MissionEvent::Disabled {
            uav: 7,
            reason: DisableReason::ControllerFault
        }
    ));
    assert!(ev[fault..].iter().any(|e| matches!(
        e,
        MissionEvent::Execution {
            task: 1,
            completed: true,
            ..
        }
    )));
    assert!(
        m.uav_position(6).is_finite(),
        "the body never took the NaN force"
    );
}

#[test]
fn a_uav_outside_the_field_is_reported_and_flies_back() {
    let extra = "[[uav]]\nid = 7\nposition = [600.0, 0.0, 45.0]\nresources = [0.0]\n";
    let mut s = scenario::parse(&field(extra), "faults.toml").unwrap();
    s.mission.end_when_done = false;
    let mut m = Mission::new(&s, RunOptions::default(), EventLog::in_memory());
    m.run(Some(120.0), |_| {}).unwrap();
    let ev = kinds(&m);
    let left = ev
        .iter()
        .position(|e| matches!(e, MissionEvent::LeftField { uav: 7, .. }))
        .expect("left_field is reported");
    assert!(ev[left..]
        .iter()
        .any(|e| matches!(e, MissionEvent::EnteredField { uav: 7 })));
    assert!(ev
        .iter()
        .any(|e| matches!(e, MissionEvent::Execution { task: 1, .. })));
}
