//! A city with many fixed UAVs (issue 44, case 9): checking it took time in UAVs × lots (1 000
//! UAVs 24 s, 10 000 over 120 s), its blocks computed three times. Now each clear point (the
//! base, fixed targets, fixed UAVs low enough for a roof to reach) tests only the lots its
//! coordinates say could be near it, the blocks are computed once by the check and reused by
//! the build. This guards that the index changes nothing: with 2 000 fixed UAVs (on lot
//! centres, on footprint edges, at exactly the clear distance from a corner, in the streets,
//! above the roofs, at and past the field's rim) the blocks, the "expected at most N blocks"
//! error and the "inside obstacle" errors equal a brute-force reference that tests every lot
//! against every point. (The time itself is `docs/performance.md`'s, never asserted here.)

mod common;

use common::scenario::{build, field, one_target, uav};
use covey::physics::Obstacle;
use covey::scenario::{self, City, ScenarioFile};
use glam::DVec3;

/// Blocks of 10 m and streets of 5 m (a 15 m pitch) over the whole 600 m field, 10–30 m tall,
/// every lot built (so the blocks are exactly the lots clear of the points), clear distance
/// `clear_m`.
fn city(clear_m: Option<f64>) -> City {
    City {
        block_m: 10.0,
        street_m: 5.0,
        height_m: [10.0, 30.0],
        coverage: Some(1.0),
        blocks: None,
        radius_m: None,
        clear_m,
    }
}

/// Offsets from a lot's centre, metres: the centre, the footprint's edges (±5), inside it, the
/// streets (7.5, 8, 9) and, with x = 8 and y = 9, exactly 5 m (3-4-5) from its corner. Each
/// set spans under 14 m, so UAVs of neighbouring lots keep 1 m apart (no overlaps).
const X_OFFSETS: [f64; 7] = [-5.0, -2.0, 0.0, 3.0, 5.0, 7.5, 8.0];
const Y_OFFSETS: [f64; 6] = [-4.0, 0.0, 5.0, 9.0, 6.5, -1.0];

/// The city file with `uavs` fixed UAVs (at most 2 187), one in each of `uavs` lots spread
/// over the 81 × 81 grid's lots that `(i + 2j) mod 3 = 0` picks (the rim's lots and the
/// square's corners past it included), each at an offset picked by its lot and at 20 m (below
/// the tallest roof plus the default clear distance, so the city keeps clear of it) or, one in
/// four, 40 m (above it, unless the clear distance is over 10 m).
fn fleet_file(uavs: usize, clear_m: Option<f64>) -> ScenarioFile {
    let mut f = one_target("city-fixed", 3, field(600.0, 10.0, 120.0), 60.0, 0.5);
    f.city = Some(city(clear_m));
    let pitch = 15.0;
    let cells: Vec<(i64, i64)> = (-40i64..=40)
        .flat_map(|i| (-40i64..=40).map(move |j| (i, j)))
        .filter(|(i, j)| (i + 2 * j).rem_euclid(3) == 0)
        .collect();
    let step = cells.len() / uavs;
    for (k, &(i, j)) in cells.iter().step_by(step).take(uavs).enumerate() {
        let h = (i * 31 + j * 17).rem_euclid(97) as usize;
        let x = i as f64 * pitch + X_OFFSETS[h % X_OFFSETS.len()];
        let y = j as f64 * pitch + Y_OFFSETS[(h / 7) % Y_OFFSETS.len()];
        let z = if h % 4 == 3 { 40.0 } else { 20.0 };
        f.uav.push(uav(k as u32 + 1, [x, y, z], 1.0));
    }
    assert_eq!(f.uav.len(), uavs, "the grid picks enough lots");
    f
}

/// The brute-force reference: every lot of `f`'s city whose footprint lies inside the city's
/// disc and keeps the clear distance from every clear point (the base, fixed targets, fixed
/// UAVs below the tallest roof plus the clear distance), in grid order (x, then y), testing
/// each lot against each point.
fn reference_lots(f: &ScenarioFile) -> Vec<[f64; 2]> {
    let c = f.city.as_ref().expect("a city");
    let radius = c.radius_m.unwrap_or(f.field.radius_m);
    let (pitch, half) = (c.block_m + c.street_m, 0.5 * c.block_m);
    let keep = c.clear_m.unwrap_or(c.street_m);
    let top = c.height_m[1] + keep;
    let clear: Vec<DVec3> = std::iter::once(f.base.position)
        .chain(
            f.target
                .iter()
                .filter_map(|t| t.position.map(DVec3::from_array)),
        )
        .chain(
            f.uav
                .iter()
                .filter_map(|u| u.position.map(DVec3::from_array))
                .filter(|p| p.z < top),
        )
        .collect();
    let n = (radius / pitch).floor() as i64;
    let mut lots = Vec::new();
    for i in -n..=n {
        for j in -n..=n {
            let (x, y) = (i as f64 * pitch, j as f64 * pitch);
            if (x.abs() + half).hypot(y.abs() + half) > radius {
                continue;
            }
            let near = clear.iter().any(|p| {
                let dx = ((p.x - x).abs() - half).max(0.0);
                let dy = ((p.y - y).abs() - half).max(0.0);
                dx.hypot(dy) < keep
            });
            if !near {
                lots.push([x, y]);
            }
        }
    }
    lots
}

/// The messages of `f`'s validation errors about `field`, panicking when it validates.
fn errors_at(f: ScenarioFile, field: impl Fn(&str) -> bool) -> Vec<(String, String)> {
    let e = scenario::from_file(f, "test").expect_err("the file is invalid");
    e.issues()
        .iter()
        .filter(|i| field(&i.field))
        .map(|i| (i.field.clone(), i.message.clone()))
        .collect()
}

#[test]
fn the_blocks_of_a_city_of_many_fixed_uavs_are_the_brute_force_ones() {
    // The street's width (5 m, the default), less than any UAV's distance to a footprint it is
    // not in (so a UAV in a footprint clears only its own lot), and a clear distance of several
    // lots (for fewer UAVs, which would clear every lot else).
    for (uavs, clear_m) in [(2000, None), (2000, Some(0.75)), (150, Some(37.0))] {
        let f = fleet_file(uavs, clear_m);
        let want = reference_lots(&f);
        let s = build(f);
        let got: Vec<[f64; 2]> = s
            .obstacles()
            .list()
            .iter()
            .map(|o| {
                let Obstacle::Box { centre, size, .. } = *o else {
                    panic!("a city is boxes: {o:?}")
                };
                assert_eq!([size[0], size[1]], [10.0, 10.0], "a block's footprint");
                centre
            })
            .collect();
        assert!(
            want.len() > 100 && want.len() < 81 * 81,
            "clear_m {clear_m:?}: some lots are built and some kept clear ({} built)",
            want.len()
        );
        assert_eq!(
            got, want,
            "clear_m {clear_m:?}: the blocks are the lots clear of every point"
        );
    }
}

#[test]
fn too_many_blocks_names_the_brute_force_lot_count() {
    let mut f = fleet_file(2000, None);
    // A UAV with a NaN x: the footprint test clamps its distance to 0 along x, so it clears a
    // whole row of lots (and is an error of its own).
    f.uav[5].position = Some([f64::NAN, 90.0, 20.0]);
    let lots = reference_lots(&f).len();
    if let Some(c) = &mut f.city {
        c.coverage = None;
        c.blocks = Some(lots as u32 + 1);
    }
    let found = errors_at(f, |field| field == "city.blocks");
    assert_eq!(found.len(), 1, "{found:?}");
    let want = format!(
        "expected at most {lots} blocks: the grid of 10 m blocks and 5 m streets has {lots} lots \
         inside 600 m clear of the base and fixed UAVs and targets"
    );
    assert_eq!(found[0].1, want);
}

#[test]
fn fixed_uavs_inside_buildings_are_the_brute_force_ones_in_order() {
    let mut f = fleet_file(2000, None);
    // A 2 m × 2 m tower over every 50th UAV away from the base and target at the origin.
    let towers: Vec<usize> = (7..f.uav.len())
        .step_by(50)
        .filter(|&n| {
            let p = f.uav[n].position.expect("fixed");
            p[0].hypot(p[1]) > 20.0
        })
        .collect();
    for &n in &towers {
        let p = f.uav[n].position.expect("fixed");
        f.obstacle.push(Obstacle::Box {
            centre: [p[0], p[1]],
            size: [2.0, 2.0, 60.0],
            yaw_deg: 0.0,
        });
    }
    let radius = f.physics.uav_radius_m;
    let want: Vec<(String, String)> = f
        .uav
        .iter()
        .enumerate()
        .filter_map(|(n, u)| {
            let p = DVec3::from_array(u.position.expect("fixed"));
            let k = f
                .obstacle
                .iter()
                .position(|o| o.exit(p, radius, true).is_some())?;
            Some((
                format!("uav[{n}].position"),
                format!(
                    "the UAV's body lies inside obstacle {k} (obstacle[{k}]) at t = 0 \
                     (uav[{n}] is U{})",
                    n + 1
                ),
            ))
        })
        .collect();
    assert_eq!(
        want.len(),
        towers.len(),
        "each tower holds its own UAV only"
    );
    let found = errors_at(f, |_| true);
    assert_eq!(
        found, want,
        "the errors are the UAVs inside towers, in order"
    );
}
