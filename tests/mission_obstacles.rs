//! A world with obstacles (MODEL.md §8b, issue 33): the `[city]` generator is deterministic and
//! keeps the base clear; `[[obstacle]]` and `[city]` are checked with located errors; a UAV
//! against a wall logs a `collision` with `other = "obstacle"`; bids and formations carry each
//! UAV's line of sight and `summary.json` the NLOS share; a UAV bound across a block flies over
//! it and down its goal's open column, and a service slot inside a building moves out of it.

mod common;

use common::scenario::{build, field, one_target, uav};
use covey::mission::{EventLog, Mission, MissionEvent, RunOptions};
use covey::physics::Obstacle;
use covey::scenario::{self, City, ScenarioFile};
use glam::DVec3;

fn city(blocks: Option<u32>, coverage: Option<f64>) -> City {
    City {
        block_m: 40.0,
        street_m: 20.0,
        height_m: [10.0, 50.0],
        coverage,
        blocks,
        radius_m: None,
        clear_m: None,
    }
}

/// A 400 m field with a city and the base off the grid's crossings, one target at the origin.
fn city_file(seed: u64, c: City) -> ScenarioFile {
    let mut f = one_target("city", seed, field(400.0, 60.0, 120.0), 60.0, 0.5);
    f.base.position = DVec3::new(95.0, 5.0, 0.0);
    f.city = Some(c);
    f.uav.push(uav(1, [200.0, 200.0, 80.0], 1.0));
    f
}

#[test]
fn the_city_generator_is_deterministic_and_leaves_the_base_clear() {
    let a = build(city_file(4, city(Some(60), None)));
    let b = build(city_file(4, city(Some(60), None)));
    assert_eq!(
        a.obstacles().list(),
        b.obstacles().list(),
        "same seed, same city"
    );
    assert_eq!(a.obstacles().len(), 60);
    let other = build(city_file(5, city(Some(60), None)));
    assert_ne!(
        a.obstacles().list(),
        other.obstacles().list(),
        "another seed, another city"
    );
    let full = build(city_file(4, city(None, Some(1.0))));
    let half = build(city_file(4, city(None, None)));
    let lots = full.obstacles().len();
    assert_eq!(half.obstacles().len(), (0.5 * lots as f64).round() as usize);
    let base = a.base().position;
    for s in [&a, &other, &full] {
        for o in s.obstacles().list() {
            let Obstacle::Box { centre, size, .. } = *o else {
                panic!("a city is boxes: {o:?}")
            };
            assert!((10.0..=50.0).contains(&size[2]), "{o:?}");
            // Inside the field's disc, footprint corners included.
            assert!(
                (centre[0].abs() + 20.0).hypot(centre[1].abs() + 20.0) <= 400.0,
                "{o:?}"
            );
            // At least a street (the default clear distance) from the base and the target.
            for p in [base, DVec3::ZERO] {
                let dx = ((p.x - centre[0]).abs() - 20.0).max(0.0);
                let dy = ((p.y - centre[1]).abs() - 20.0).max(0.0);
                assert!(dx.hypot(dy) >= 20.0, "{o:?} too close to {p}");
            }
        }
        assert!(s.obstacles().holding(base, 5.0).is_none());
    }
    // The base clear in every seed's city, and the UAVs cruise above the tallest roof.
    let tallest = a.obstacles().tallest_m();
    assert_eq!(a.cruise_floor_m(), Some(tallest + 5.0));
}

fn error_of(text: &str) -> String {
    let full = format!(
        "[scenario]\nname = \"w\"\n[[resource]]\nname = \"r1\"\n[[uav]]\nposition = [200.0, 0.0, 80.0]\nresources = [1.0]\n{text}"
    );
    match scenario::parse(&full, "w.toml") {
        Ok(_) => panic!("accepted:\n{full}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn obstacles_and_cities_are_checked_with_located_errors() {
    let e = error_of(
        "[[obstacle]]\nkind = \"box\"\ncentre = [300.0, 0.0]\nsize = [10.0, -1.0, 20.0]\n",
    );
    assert!(
        e.contains("w.toml:11") && e.contains("obstacle[0].size[1]"),
        "{e}"
    );
    let e = error_of(
        "[[obstacle]]\nkind = \"cylinder\"\ncentre = [2.0, 1.0]\nradius_m = 6.0\nheight_m = 20.0\n",
    );
    assert!(
        e.contains("obstacle[0]") && e.contains("over the base"),
        "{e}"
    );
    let e = error_of(
        "[[obstacle]]\nkind = \"box\"\ncentre = [200.0, 0.0]\nsize = [10.0, 10.0, 160.0]\n",
    );
    assert!(
        e.contains("uav[0].position") && e.contains("inside obstacle 0"),
        "{e}"
    );
    assert!(
        e.contains("field.altitude_max_m") && e.contains("tallest roof (160 m)"),
        "{e}"
    );
    let e = error_of("[[obstacle]]\nkind = \"pyramid\"\ncentre = [0.0, 0.0]\n");
    assert!(
        e.contains("obstacle[0]") && e.contains("box") && e.contains("cylinder"),
        "{e}"
    );
    let e = error_of("[[target]]\nid = 1\nposition = [-100.0, 0.0, 0.0]\nrequirement = [0.5]\n[[obstacle]]\nkind = \"box\"\ncentre = [-100.0, 0.0]\nsize = [30.0, 30.0, 20.0]\n");
    assert!(
        e.contains("target[0].position") && e.contains("no sensor sees it"),
        "{e}"
    );
    let e = error_of(
        "[city]\nblock_m = 40.0\nstreet_m = 20.0\nheight_m = [10.0, 30.0]\nblocks = 100000\n",
    );
    assert!(
        e.contains("city.blocks") && e.contains("expected at most"),
        "{e}"
    );
    let e = error_of("[city]\nblock_m = 40.0\nstreet_m = 20.0\nheight_m = [30.0, 10.0]\ncoverage = 0.5\nblocks = 3\n");
    assert!(
        e.contains("city.height_m") && e.contains("city.blocks"),
        "{e}"
    );
    let e = error_of("[city]\nblock_m = 0.001\nstreet_m = 0.001\nheight_m = [10.0, 30.0]\n");
    assert!(e.contains("city.block_m") && e.contains("1e6 lots"), "{e}");
    let e = error_of("[comms]\nnlos_loss_db = -3.0\n");
    assert!(e.contains("comms.nlos_loss_db"), "{e}");
}

/// One UAV, one box between it and the target, the UAV fixed just outside the wall.
fn walled() -> ScenarioFile {
    let mut f = one_target("walled", 2, field(150.0, 40.0, 80.0), 120.0, 0.5);
    f.target[0].position = Some([-60.0, 0.0, 0.0]);
    f.base.position = DVec3::new(-100.0, -100.0, 0.0);
    f.obstacle.push(Obstacle::Box {
        centre: [0.0, 0.0],
        size: [20.0, 60.0, 30.0],
        yaw_deg: 0.0,
    });
    f.uav.push(uav(1, [60.0, 0.0, 20.0], 1.0));
    f.uav[0].sensing_radius_m = Some(150.0);
    f
}

#[test]
fn a_uav_against_a_wall_logs_an_obstacle_collision() {
    let s = build(walled());
    // Placed past validation with its hull in the wall's face (x = 10): Rapier's contact.
    let s = s.with_plans_unchecked(|p| p[0].position = Some(DVec3::new(10.2, 0.0, 15.0)));
    let mut m = Mission::new(&s, RunOptions::default(), EventLog::in_memory());
    for _ in 0..24 {
        m.step().unwrap();
    }
    let hit = m
        .log()
        .kept()
        .iter()
        .find(|(_, e)| matches!(e, MissionEvent::ObstacleCollision { .. }))
        .map(|(_, e)| serde_json::to_value(e).unwrap())
        .expect("an obstacle collision is logged");
    assert_eq!(hit["kind"], "collision", "{hit}");
    assert_eq!(hit["other"], "obstacle", "{hit}");
    assert_eq!(hit["obstacle"], 0, "{hit}");
    assert_eq!(hit["uav"], 1, "{hit}");
    for key in [
        "point_m",
        "normal_speed_mps",
        "relative_speed_mps",
        "peak_force_n",
        "part",
    ] {
        assert!(hit.get(key).is_some(), "{key} missing: {hit}");
    }
    assert!(m.totals().collisions >= 1);
}

#[test]
fn a_uav_bound_across_a_block_flies_over_it_and_serves_the_target_behind() {
    let s = build(walled());
    let mut m = Mission::new(&s, RunOptions::default(), EventLog::in_memory());
    // The box spans |x| ≤ 10, |y| ≤ 30, z ≤ 30: the UAV's closest approach to it.
    let mut closest = f64::INFINITY;
    while m.ended().is_none() && m.time_s() < 120.0 {
        m.step().unwrap();
        let p = m.uav_position(0);
        let gap = DVec3::new(
            (p.x.abs() - 10.0).max(0.0),
            (p.y.abs() - 30.0).max(0.0),
            (p.z - 30.0).max(0.0),
        )
        .length();
        closest = closest.min(gap);
    }
    assert_eq!(
        m.totals().completed,
        1,
        "the target behind the block is served"
    );
    assert_eq!(m.totals().collisions, 0);
    assert!(
        closest >= 4.0,
        "came {closest:.1} m from the block (clearance 5 m, less the tracking error)"
    );
    let sight: Vec<serde_json::Value> = m
        .log()
        .kept()
        .iter()
        .filter(|(_, e)| matches!(e, MissionEvent::Detection { .. }))
        .map(|(_, e)| serde_json::to_value(e).unwrap())
        .collect();
    assert_eq!(sight.len(), 1, "one detection, with line of sight");
    let summary = serde_json::to_value(m.summary()).unwrap();
    assert!(summary.get("nlos_share").is_some(), "{summary}");
}

#[test]
fn bids_and_formations_carry_line_of_sight_only_where_there_are_obstacles() {
    let run = |with_city: bool| {
        let s = if with_city {
            scenario::resolve("demo:city").unwrap()
        } else {
            scenario::resolve("demo:city")
                .unwrap()
                .edited(|f| f.city = None)
                .unwrap()
        };
        let mut m = Mission::new(&s, RunOptions::default(), EventLog::in_memory());
        m.run(None, |_| {}).unwrap();
        let events: Vec<serde_json::Value> = m
            .log()
            .kept()
            .iter()
            .map(|(_, e)| serde_json::to_value(e).unwrap())
            .collect();
        (events, serde_json::to_value(m.summary()).unwrap())
    };
    let (events, summary) = run(true);
    let schema: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string("docs/events.schema.json").unwrap()).unwrap();
    let (mut bids, mut seen) = (0usize, 0usize);
    for e in &events {
        let mut line = e.clone();
        line["t"] = serde_json::json!(1.0);
        common::schema::check(&schema, &line).unwrap_or_else(|err| panic!("{err}: {line}"));
        match e["kind"].as_str() {
            Some("bid") => {
                bids += 1;
                seen += usize::from(e["los_base"].as_bool().expect("a bool"));
                assert!(e["los_target"].is_boolean(), "{e}");
            }
            Some("formation") => {
                let n = e["members"].as_array().unwrap().len();
                assert_eq!(e["los_base"].as_array().unwrap().len(), n, "{e}");
                assert_eq!(e["los_target"].as_array().unwrap().len(), n, "{e}");
            }
            _ => {}
        }
    }
    assert!(
        bids > 0 && seen > 0 && seen < bids,
        "some bidders see the base, some do not"
    );
    // The must-hold of issue 33: coalitions take the relays that see the base, 20 points and
    // more above their share among the bids; and every target is completed.
    let (mut members, mut see) = (0usize, 0usize);
    for e in events.iter().filter(|e| e["kind"] == "formation") {
        for v in e["los_base"].as_array().unwrap() {
            members += 1;
            see += usize::from(v.as_bool().unwrap());
        }
    }
    let (f_share, b_share) = (see as f64 / members as f64, seen as f64 / bids as f64);
    eprintln!("demo:city: LOS to the base in formations {f_share:.3}, in bids {b_share:.3}");
    assert!(f_share >= b_share + 0.20, "{f_share:.3} vs {b_share:.3}");
    assert_eq!(summary["completed"], summary["target_count"], "{summary}");
    assert!(summary["nlos_share"].is_number(), "{summary}");
    let (open, summary) = run(false);
    for e in &open {
        assert!(
            e.get("los_base").is_none() && e.get("los_target").is_none(),
            "{e}"
        );
    }
    assert!(summary.get("nlos_share").is_none());
}

#[test]
fn service_slots_inside_buildings_move_out_into_the_street() {
    // A 14 m street between two blocks; four members on a ring of about 8 m would put two slots
    // in the walls.
    let mut f = one_target("street", 3, field(200.0, 50.0, 80.0), 200.0, 1.0);
    f.base.position = DVec3::new(0.0, -150.0, 0.0);
    for x in [-17.0, 17.0] {
        f.obstacle.push(Obstacle::Box {
            centre: [x, 0.0],
            size: [20.0, 80.0, 40.0],
            yaw_deg: 0.0,
        });
    }
    for k in 0..4 {
        let mut u = uav(k + 1, [0.0, 60.0 + 12.0 * k as f64, 60.0], 0.3);
        u.sensing_radius_m = Some(120.0);
        f.uav.push(u);
    }
    let s = build(f);
    let mut m = Mission::new(&s, RunOptions::default(), EventLog::in_memory());
    let executed = |m: &Mission| {
        m.log()
            .kept()
            .iter()
            .any(|(_, e)| matches!(e, MissionEvent::Execution { .. }))
    };
    while !executed(&m) && m.time_s() < 200.0 {
        m.step().unwrap();
    }
    assert!(executed(&m), "the target in the street is served");
    eprintln!("executed at {:.1} s", m.time_s());
    let members = &m.summary().tasks[0].members.clone();
    assert_eq!(members.len(), 4);
    for (i, u) in m.uavs().iter().enumerate() {
        if !members.contains(&u.uav.id) {
            continue;
        }
        let p = m.uav_position(i);
        // Serving 20 m up, below the roofs: in the street, clear of both walls by the clearance
        // less the arrival radius.
        assert!(p.z < 40.0, "U{} serves over the roofs at {p}", u.uav.id);
        assert!(
            p.x.abs() <= 7.0 - 5.0 + 1.5 + 0.1,
            "U{} at {p} is not in the street",
            u.uav.id
        );
    }
    assert_eq!(m.totals().collisions, 0);
}

#[test]
fn operation_rounds_cast_line_of_sight_too() {
    use covey::game::{FormBy, Method};
    let s = scenario::resolve("demo:city").unwrap();
    let mut standings = covey::rounds::starting_standings(&s);
    let played =
        covey::rounds::play_round(&s, 1, &FormBy::Covey(Method::MergeSplit), &mut standings)
            .unwrap();
    // Every UAV's sight of every task, some links blocked.
    let sight = &played.channels.sight;
    assert_eq!(sight.len(), played.uavs.len() * played.tasks.len());
    assert!(sight.values().any(|x| !x.base) && sight.values().any(|x| x.base));
    let open = s.edited(|f| f.city = None).unwrap();
    let mut standings = covey::rounds::starting_standings(&open);
    let played =
        covey::rounds::play_round(&open, 1, &FormBy::Covey(Method::MergeSplit), &mut standings)
            .unwrap();
    assert!(played.channels.sight.is_empty());
}

#[test]
fn a_target_no_sensor_can_see_says_buildings_blocked_it() {
    // The target at the bottom of a 1 m shaft between four 70 m blocks.
    let mut f = one_target("shaft", 1, field(200.0, 80.0, 100.0), 60.0, 0.5);
    f.base.position = DVec3::new(150.0, 0.0, 0.0);
    for (c, size) in [
        ([10.5, 0.0], [20.0, 22.0]),
        ([-10.5, 0.0], [20.0, 22.0]),
        ([0.0, 10.5], [22.0, 20.0]),
        ([0.0, -10.5], [22.0, 20.0]),
    ] {
        f.obstacle.push(Obstacle::Box {
            centre: c,
            size: [size[0], size[1], 70.0],
            yaw_deg: 0.0,
        });
    }
    let mut u = uav(1, [100.0, 0.0, 90.0], 1.0);
    u.sensing_radius_m = Some(150.0);
    f.uav.push(u);
    let s = build(f);
    let mut m = Mission::new(&s, RunOptions::default(), EventLog::in_memory());
    m.run(None, |_| {}).unwrap();
    let o = &m.target_outcomes()[0];
    let why = o.reason.clone().unwrap_or_default();
    assert!(
        why.contains("never detected") && why.contains("buildings blocked their line of sight"),
        "{why}"
    );
    assert!(why.contains("UAVs search at 80–100 m"), "{why}");
}
