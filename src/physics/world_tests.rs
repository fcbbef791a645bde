//! The world's own tests: contacts, sensors, the mast and walls, and the level of detail.

use super::*;

fn body(x: f64, z: f64) -> UavBody {
    UavBody {
        position: DVec3::new(x, 0.0, z),
        radius_m: 0.5,
        mass_kg: 1.5,
    }
}

#[test]
fn hovering_bodies_stay_put_and_free_ones_fall() {
    let s = PhysicsSettings::default();
    let mut w = World::new(&s, 100.0, &[body(0.0, 10.0), body(10.0, 10.0)]);
    w.set_force(0, DVec3::new(0.0, 0.0, 1.5 * 9.81));
    for _ in 0..240 {
        w.step();
    }
    assert!(
        (w.uav_position(0).z - 10.0).abs() < 1e-3,
        "{}",
        w.uav_position(0)
    );
    // Free fall for 1 s: 10 − g/2 ≈ 5.1 m (symplectic Euler: within a step's worth).
    assert!((w.uav_position(1).z - (10.0 - 0.5 * 9.81)).abs() < 0.05);
}

#[test]
fn uav_contacts_and_sensor_entries_are_reported() {
    let s = PhysicsSettings {
        gravity_mps2: 0.0,
        ..Default::default()
    };
    let mut w = World::new(
        &s,
        100.0,
        &[body(0.0, 10.0), body(3.0, 10.0), body(50.0, 10.0)],
    );
    w.add_target(0, DVec3::new(0.0, 0.0, 0.0), 20.0);
    w.set_force(0, DVec3::new(30.0, 0.0, 0.0));
    let mut seen = Vec::new();
    for _ in 0..480 {
        w.step();
        seen.extend_from_slice(w.contacts());
    }
    assert!(seen.contains(&Contact::SensorEnter { target: 0, uav: 0 }));
    assert!(seen.contains(&Contact::SensorEnter { target: 0, uav: 1 }));
    assert!(seen.contains(&Contact::UavUav(0, 1)), "{seen:?}");
    assert!(!seen
        .iter()
        .any(|c| matches!(c, Contact::SensorEnter { uav: 2, .. })));
    let mut near = Vec::new();
    w.uavs_near(2, 100.0, &mut near);
    assert!(!near.is_empty());
}

#[test]
fn the_base_mast_is_solid_to_uavs() {
    let s = PhysicsSettings {
        gravity_mps2: 0.0,
        ..Default::default()
    };
    let mut w = World::new(&s, 100.0, &[body(-10.0, 5.0)]);
    w.add_base(DVec3::ZERO);
    w.set_velocity(0, DVec3::new(10.0, 0.0, 0.0));
    let mut hit = false;
    for _ in 0..480 {
        w.step();
        hit |= w.contacts().contains(&Contact::UavBase(0));
    }
    assert!(hit, "flying into the mast is a contact");
    assert!(
        w.uav_position(0).x < 0.0,
        "and the mast stops it: {}",
        w.uav_position(0)
    );
}

/// A UAV flying into a wall: Rapier reports the contact with the obstacle's index and how
/// it struck, and the wall stops it.
#[test]
fn a_uav_flying_into_a_wall_touches_that_obstacle() {
    let s = PhysicsSettings {
        gravity_mps2: 0.0,
        ..Default::default()
    };
    let mut w = World::new(&s, 100.0, &[body(-20.0, 5.0)]);
    w.add_obstacles(std::sync::Arc::new(Obstacles::new(&[
        Obstacle::Cylinder {
            centre: [0.0, 60.0],
            radius_m: 3.0,
            height_m: 20.0,
        },
        Obstacle::Box {
            centre: [0.0, 0.0],
            size: [10.0, 40.0, 30.0],
            yaw_deg: 15.0,
        },
    ])));
    w.set_velocity(0, DVec3::new(10.0, 0.0, 0.0));
    let mut hit = None;
    for _ in 0..480 {
        w.step();
        if hit.is_none() {
            hit = w
                .contacts()
                .iter()
                .position(|c| *c == Contact::UavObstacle(0, 1));
            if let Some(k) = hit {
                let imp = w.impacts()[k].expect("a wall strike has an impact");
                assert!(imp.relative_speed_mps > 5.0, "{imp:?}");
                assert_eq!(imp.part_b, None);
            }
        }
    }
    assert!(
        hit.is_some(),
        "flying into the wall is a contact with obstacle 1"
    );
    assert!(
        w.uav_position(0).x < -4.0,
        "the wall stops it: {}",
        w.uav_position(0)
    );
}

#[test]
fn owners_round_trip() {
    for o in [Owner::Uav(7), Owner::Target(3), Owner::Ground, Owner::Base] {
        assert_eq!(Owner::decode(o.encode()), Some(o));
    }
}

fn with_detail(s: PhysicsSettings) -> PhysicsSettings {
    PhysicsSettings {
        level_of_detail: LevelOfDetail::Auto,
        ..s
    }
}

/// Far from everything, UAVs fly outside Rapier, and their flight is Rapier's: a hovering
/// body stays put and a falling one falls as it does in Rapier, to a micrometre.
#[test]
fn free_uavs_fly_as_rapier_flies_them() {
    let bodies = [body(0.0, 50.0), body(40.0, 50.0)];
    let mut runs = Vec::new();
    for s in [
        PhysicsSettings::default(),
        with_detail(PhysicsSettings::default()),
    ] {
        let mut w = World::new(&s, 100.0, &bodies);
        w.set_force(0, DVec3::new(0.0, 0.0, 1.5 * 9.81));
        w.set_force(1, DVec3::new(3.0, -1.5, 0.0));
        for _ in 0..240 {
            w.step();
        }
        runs.push([w.uav_state(0), w.uav_state(1)]);
        if let Some(d) = w.detail_stats() {
            assert_eq!(
                d.free_uav_steps, d.uav_steps,
                "both flew free all along: {d:?}"
            );
        }
    }
    for k in 0..2 {
        let ((p, v), (q, u)) = (runs[0][k], runs[1][k]);
        assert!(
            (p - q).length() < 1e-4 && (v - u).length() < 1e-4,
            "{p} {v} / {q} {u}"
        );
    }
}

/// Two UAVs flying at each other from far apart: both leave Rapier, re-enter it before they
/// meet, and the contact is reported with its impact as without level of detail.
#[test]
fn free_uavs_re_enter_rapier_before_they_touch() {
    let s = with_detail(PhysicsSettings {
        gravity_mps2: 0.0,
        ..Default::default()
    });
    let mut w = World::new(
        &s,
        100.0,
        &[body(-30.0, 20.0), body(30.0, 20.0), body(0.0, 80.0)],
    );
    w.set_velocity(0, DVec3::new(12.0, 0.0, 0.0));
    w.set_velocity(1, DVec3::new(-12.0, 0.0, 0.0));
    let mut hit = None;
    for _ in 0..720 {
        w.step();
        if let Some(k) = w
            .contacts()
            .iter()
            .position(|c| *c == Contact::UavUav(0, 1))
        {
            hit = hit.or(w.impacts()[k]);
        }
    }
    let d = w.detail_stats().unwrap();
    assert!(d.exits >= 3 && d.entries >= 2, "{d:?}");
    let imp = hit.expect("the collision is reported");
    assert!(imp.relative_speed_mps > 20.0, "{imp:?}");
    assert!(
        w.uav_position(0).x < w.uav_position(1).x,
        "and Rapier kept them apart"
    );
}

/// A free UAV falling onto the ground, one flying into a wall and one into a target's sensor:
/// each re-enters Rapier in time for the contact or the sensor entry.
#[test]
fn free_uavs_meet_the_ground_walls_and_sensors() {
    let s = with_detail(PhysicsSettings::default());
    let mut w = World::new(
        &s,
        200.0,
        &[body(0.0, 30.0), body(-60.0, 5.0), body(80.0, 40.0)],
    );
    w.add_obstacles(std::sync::Arc::new(Obstacles::new(&[Obstacle::Box {
        centre: [-20.0, 0.0],
        size: [10.0, 40.0, 30.0],
        yaw_deg: 0.0,
    }])));
    w.add_target(0, DVec3::new(140.0, 0.0, 0.0), 45.0);
    // UAV 0 falls; 1 holds its height and pushes into the wall; 2 cruises at the sensor.
    w.set_force(1, DVec3::new(4.0, 0.0, 1.5 * 9.81));
    w.set_force(2, DVec3::new(3.0, 0.0, 1.5 * 9.81));
    let mut seen = Vec::new();
    for _ in 0..2400 {
        w.step();
        seen.extend_from_slice(w.contacts());
    }
    assert!(seen.contains(&Contact::UavGround(0)), "{seen:?}");
    assert!(seen.contains(&Contact::UavObstacle(1, 0)), "{seen:?}");
    assert!(
        seen.contains(&Contact::SensorEnter { target: 0, uav: 2 }),
        "{seen:?}"
    );
    assert!(
        w.uav_position(1).x < -25.0,
        "the wall stopped it: {}",
        w.uav_position(1)
    );
    let d = w.detail_stats().unwrap();
    assert!(d.free_uav_steps > 0 && d.entries >= 3, "{d:?}");
}

/// `uavs_near` answers the same with some UAVs outside the broad phase as with all inside.
#[test]
fn neighbours_are_the_same_with_and_without_detail() {
    let bodies: Vec<UavBody> = (0..40)
        .map(|k| body(7.0 * (k % 8) as f64, 40.0 + 6.0 * (k / 8) as f64))
        .collect();
    let near = |s: PhysicsSettings| {
        let mut w = World::new(&s, 100.0, &bodies);
        for i in 0..bodies.len() {
            w.set_force(i, DVec3::new(0.5 * (i % 3) as f64, 0.0, 1.5 * 9.81));
        }
        for _ in 0..37 {
            w.step();
        }
        let mut all = Vec::new();
        let mut found = Vec::new();
        for i in 0..bodies.len() {
            w.uavs_near(i, 6.5, &mut found);
            all.push(found.iter().map(|x| x.0).collect::<Vec<_>>());
        }
        all
    };
    let off = near(PhysicsSettings::default());
    assert!(off.iter().any(|n| !n.is_empty()) && off.iter().any(|n| n.len() < 3));
    assert_eq!(off, near(with_detail(PhysicsSettings::default())));
}

/// A target appearing over a free UAV: the UAV is back in Rapier at once, and the next step
/// reports it entering the sensor, as without level of detail.
#[test]
fn a_sensor_appearing_over_a_free_uav_sees_it_at_once() {
    for s in [
        PhysicsSettings::default(),
        with_detail(PhysicsSettings::default()),
    ] {
        let mut w = World::new(&s, 200.0, &[body(0.0, 40.0), body(150.0, 40.0)]);
        for i in 0..2 {
            w.set_force(i, DVec3::new(0.0, 0.0, 1.5 * 9.81));
        }
        for _ in 0..7 {
            w.step();
        }
        w.add_target(0, DVec3::new(5.0, 0.0, 0.0), 60.0);
        w.step();
        assert_eq!(w.contacts(), &[Contact::SensorEnter { target: 0, uav: 0 }]);
    }
}
