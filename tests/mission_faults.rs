//! Faults the mission survives: a UAV disabled mid-flight makes its coalition re-form
//! without it; a controller gain that overflows the thrust to NaN, and a UAV outside the field,
//! are reported as events and the run goes on to finish its tasks; a body whose state goes
//! non-finite stops the run with an error.

mod common;

use common::scenario::{build, field, one_target, uav};
use covey::mission::{
    DisableReason, EventLog, Fault, Mission, MissionEvent, RunOptions, UavActivity,
};
use covey::model::{TaskId, UavId};
use covey::scenario::{ScenarioFile, UavSpec};

/// Six UAVs around a static target that needs three of them (each carries 0.4 of 1.0).
fn six() -> ScenarioFile {
    let mut f = one_target("faults", 5, field(400.0, 30.0, 60.0), 300.0, 1.0);
    for k in 0..6 {
        let a = std::f64::consts::TAU * k as f64 / 6.0;
        let r = 80.0 + 30.0 * k as f64;
        f.uav.push(UavSpec {
            sensing_radius_m: Some(100.0),
            ..uav(k + 1, [r * a.cos(), r * a.sin(), 40.0], 0.4)
        });
    }
    f
}

fn kinds(m: &Mission) -> Vec<&MissionEvent> {
    m.log().kept().iter().map(|(_, e)| e).collect()
}

#[test]
fn a_member_disabled_in_flight_makes_its_coalition_reform_without_it() {
    let s = build(six());
    let mut m = Mission::new(&s, RunOptions::default(), EventLog::in_memory());
    // Fly until a coalition is on its way.
    let mut victim = None;
    for _ in 0..240 * 30 {
        m.step().unwrap();
        if let Some(a) = m.task(TaskId(1)) {
            if let Some(&f) = a.members.iter().find(|&&u| u != a.leader) {
                let i = m.uavs().iter().position(|u| u.uav.id == f).unwrap();
                if m.uavs()[i].activity == UavActivity::Flying(TaskId(1)) {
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
            |e| matches!(e, MissionEvent::Reformation { task: TaskId(1), without } if *without == victim),
        )
        .expect("the coalition re-forms");
    let again = ev[at..]
        .iter()
        .find_map(|e| match e {
            MissionEvent::Coalition {
                task: TaskId(1),
                members,
                ..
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
            task: TaskId(1),
            completed: true,
            ..
        }
    )));
    let i = m.uavs().iter().position(|u| u.uav.id == victim).unwrap();
    assert_eq!(m.uavs()[i].activity, UavActivity::Disabled);
    // Without thrust it falls and reaches the ground.
    assert!(m.uav_position(i).z < 2.0, "{}", m.uav_position(i));
}

#[test]
fn a_diverging_controller_is_a_fault_event_and_the_run_goes_on() {
    let mut f = six();
    f.uav.push(uav(7, [150.0, 150.0, 45.0], 0.0));
    // A gain of 1e308 is a scenario error now (physical bounds, issue 28); set past the check,
    // it stands for a controller that diverges at run time.
    let s = build(f).with_plans_unchecked(|plans| {
        let seventh = plans.iter_mut().find(|u| u.id == 7).unwrap();
        seventh.velocity_gain = 1e308;
    });
    let mut m = Mission::new(&s, RunOptions::default(), EventLog::in_memory());
    m.run(None, |_| {}).unwrap();
    let ev = kinds(&m);
    let fault = ev
        .iter()
        .position(
            |e| matches!(e, MissionEvent::Fault { uav: UavId(7), fault: Fault::ControllerOutput(f) } if !f.iter().all(|x| x.is_finite())),
        )
        .expect("the overflowing controller is reported");
    assert!(matches!(
        ev[fault + 1],
        MissionEvent::Disabled {
            uav: UavId(7),
            reason: DisableReason::ControllerFault
        }
    ));
    assert!(ev[fault..].iter().any(|e| matches!(
        e,
        MissionEvent::Execution {
            task: TaskId(1),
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
    let mut f = six();
    f.uav.push(uav(7, [600.0, 0.0, 45.0], 0.0));
    f.mission.end_when_done = false;
    let s = build(f);
    let mut m = Mission::new(&s, RunOptions::default(), EventLog::in_memory());
    m.run(Some(120.0), |_| {}).unwrap();
    let ev = kinds(&m);
    let left = ev
        .iter()
        .position(|e| matches!(e, MissionEvent::LeftField { uav: UavId(7), .. }))
        .expect("left_field is reported");
    assert!(ev[left..]
        .iter()
        .any(|e| matches!(e, MissionEvent::EnteredField { uav: UavId(7) })));
    assert!(ev.iter().any(|e| matches!(
        e,
        MissionEvent::Execution {
            task: TaskId(1),
            ..
        }
    )));
}

/// A body whose state goes non-finite in the physics (a mass of 1e-40 kg, past the checker)
/// stops the mission with an error that names the UAV and the time, rather than flying on with a
/// fleet that cannot move (issue 28, case 7); the fault is in the log first.
#[test]
fn a_body_that_goes_non_finite_stops_the_mission_with_an_error() {
    let s = build(six()).with_plans_unchecked(|plans| {
        for u in plans {
            u.mass_kg = 1e-40;
            if let covey::physics::BodyModel::Point { mass_kg, .. } = &mut u.body {
                *mass_kg = 1e-40;
            }
        }
    });
    let mut m = Mission::new(&s, RunOptions::default(), EventLog::in_memory());
    let e = m.run(None, |_| {}).unwrap_err();
    assert!(
        matches!(
            e,
            covey::mission::MissionError::NonFinite { uav: UavId(1), .. }
        ),
        "{e}"
    );
    let text = e.to_string();
    assert!(
        text.contains("UAV 1") && text.contains("non-finite"),
        "{text}"
    );
    assert!(kinds(&m).iter().any(|e| matches!(
        e,
        MissionEvent::Fault {
            uav: UavId(1),
            fault: Fault::Quarantined
        }
    )));
    assert!(
        m.time_s() < 0.1,
        "it stopped at once, at t = {}",
        m.time_s()
    );
}

/// `Mission::run` checks the end time it is given: a NaN, an infinity or a negative time is an
/// error, not a run that never ends by duration (issue 29: validation in the callee).
#[test]
fn a_run_to_a_time_that_is_not_a_number_is_an_error() {
    for bad in [f64::NAN, f64::INFINITY, -1.0] {
        let s = build(six());
        let mut m = Mission::new(&s, RunOptions::default(), EventLog::in_memory());
        let e = m.run(Some(bad), |_| {}).unwrap_err();
        assert!(
            matches!(e, covey::mission::MissionError::BadUntil { .. }),
            "{bad}: {e}"
        );
        assert_eq!(m.time_s(), 0.0, "nothing ran");
    }
}
