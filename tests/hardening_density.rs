//! Issue 28, case 2: a dense swarm the checker accepted exhausted memory. 3 000 UAVs drawn in a
//! field of radius 1 mm with altitudes 50 to 50.000001 m (`random_waypoint`) aborted at 3.6 GB;
//! 2 000 reached 2.3 GB. Bodies drawn at random may now fill at most
//! `scenario::limits::MAX_BODY_FILL` (10 %) of the space they are drawn in: more is a located
//! error at `field.radius_m` naming the count and the share, and every shipped scenario is far
//! below it.

use covey::scenario;

fn swarm(count: u32, radius_m: f64, band: (f64, f64)) -> String {
    format!(
        "[scenario]\nname = \"dense\"\n[field]\nradius_m = {radius_m}\naltitude_min_m = {}\n\
         altitude_max_m = {}\n[[resource]]\nname = \"fuel\"\n[mission]\nsearch = \"random_waypoint\"\n\
         [[uav]]\ncount = {count}\nresources = [1.0]\n[[target]]\nid = 1\nrequirement = [1.0]\n",
        band.0, band.1
    )
}

#[test]
fn a_swarm_packed_into_its_field_is_an_error() {
    for (count, radius_m, band) in [
        (3000, 0.001, (50.0, 50.000001)),
        (2000, 0.001, (50.0, 50.000001)),
        (1000, 5.0, (50.0, 51.0)),
    ] {
        let err = scenario::parse(&swarm(count, radius_m, band), "dense.toml")
            .expect_err("too dense")
            .to_string();
        assert!(err.contains("dense.toml:4:12: field.radius_m"), "{err}");
        assert!(
            err.contains(&format!("{count} UAVs drawn at random would fill")),
            "{err}"
        );
        assert!(err.contains("MAX_BODY_FILL"), "{err}");
    }
    // 1 000 balls of 0.5 m in a 300 m field between 40 and 120 m fill 0.002 %.
    assert!(scenario::parse(&swarm(1000, 300.0, (40.0, 120.0)), "ok.toml").is_ok());
    for e in scenario::EMBEDDED {
        let s = scenario::parse(e.text, e.file).unwrap();
        let fill: f64 = s
            .fleet()
            .iter()
            .filter(|u| u.position.is_none())
            .map(|u| 4.0 / 3.0 * std::f64::consts::PI * u.radius_m.powi(3))
            .sum::<f64>()
            / (std::f64::consts::PI
                * s.field().radius_m.powi(2)
                * (s.field().altitude_max_m - s.field().altitude_min_m));
        assert!(
            fill < 0.01 * scenario::limits::MAX_BODY_FILL,
            "{}: {fill}",
            e.name
        );
    }
}
