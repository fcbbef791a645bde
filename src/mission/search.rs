//! Search patterns for free UAVs : the sector lawnmower and the
//! random waypoint. Pure geometry; the random pattern draws from the stream it is given.

use glam::DVec3;
use std::f64::consts::TAU;

/// The horizontal radius of the ground disc a sensor of `sensing_radius_m` sees from
/// `altitude_m` (`√(R² − h²)`), never less than a quarter of the sensing radius so that sweep
/// lines stay finite when a UAV flies above its range.
pub fn footprint_m(sensing_radius_m: f64, altitude_m: f64) -> f64 {
    (sensing_radius_m.powi(2) - altitude_m.powi(2))
        .max(0.0)
        .sqrt()
        .max(0.25 * sensing_radius_m)
}

/// The waypoints of UAV `index` of `count` sweeping its sector of a field of radius
/// `field_radius_m` at `altitude_m`: the sector `[τ i / n, τ (i+1) / n)` is covered by arcs
/// whose radii step by 1.8 footprints (10 % overlap), each arc flown in the opposite direction
/// of the previous one, with a waypoint at least every two footprints along it.
pub fn lawnmower(
    index: usize,
    count: usize,
    field_radius_m: f64,
    footprint_m: f64,
    altitude_m: f64,
) -> Vec<DVec3> {
    let n = count.max(1) as f64;
    let (a0, a1) = (TAU * index as f64 / n, TAU * (index + 1) as f64 / n);
    let spacing = 1.8 * footprint_m;
    let mut radii = Vec::new();
    let mut r = footprint_m.min(0.5 * field_radius_m);
    while r <= field_radius_m {
        radii.push(r);
        r += spacing;
    }
    if radii
        .last()
        .is_none_or(|&l| l < field_radius_m - footprint_m)
    {
        radii.push((field_radius_m - 0.5 * footprint_m).max(0.0));
    }
    let mut points = Vec::new();
    for (k, &r) in radii.iter().enumerate() {
        let segments = ((r * (a1 - a0)) / (2.0 * footprint_m)).ceil().max(1.0) as usize;
        let mut arc: Vec<DVec3> = (0..=segments)
            .map(|s| {
                let a = a0 + (a1 - a0) * s as f64 / segments as f64;
                DVec3::new(r * a.cos(), r * a.sin(), altitude_m)
            })
            .collect();
        if k % 2 == 1 {
            arc.reverse();
        }
        points.extend(arc);
    }
    points
}

/// A uniform point of the field's disc at `altitude_m`.
pub fn random_point(rng: &mut impl rand::RngCore, field_radius_m: f64, altitude_m: f64) -> DVec3 {
    let r = field_radius_m * crate::rng::uniform(rng, 0.0, 1.0).sqrt();
    let a = crate::rng::uniform(rng, 0.0, TAU);
    DVec3::new(r * a.cos(), r * a.sin(), altitude_m)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn footprint_is_the_ground_disc_under_the_sensor() {
        assert!((footprint_m(200.0, 120.0) - 160.0).abs() < 1e-12);
        assert_eq!(footprint_m(50.0, 100.0), 12.5);
    }

    #[test]
    fn sectors_stay_in_their_wedge_and_cover_the_radius() {
        let n = 8;
        for i in 0..n {
            let pts = lawnmower(i, n, 500.0, 100.0, 80.0);
            assert!(pts.len() >= 4);
            let lo = TAU * i as f64 / n as f64;
            let hi = TAU * (i + 1) as f64 / n as f64;
            for p in &pts {
                let mut a = p.y.atan2(p.x);
                if a < 0.0 {
                    a += TAU;
                }
                assert!(a >= lo - 1e-9 && a <= hi + 1e-9, "{a} outside [{lo}, {hi}]");
                assert!(p.truncate().length() <= 500.0 + 1e-9);
                assert_eq!(p.z, 80.0);
            }
            let far = pts
                .iter()
                .map(|p| p.truncate().length())
                .fold(0.0, f64::max);
            assert!(
                far >= 500.0 - 100.0,
                "outermost arc {far} leaves a gap at the rim"
            );
        }
    }

    #[test]
    fn consecutive_arcs_alternate_direction() {
        let pts = lawnmower(0, 4, 1000.0, 100.0, 50.0);
        // The first arc ends at the sector's far edge; the second starts there.
        let first_end = pts
            .iter()
            .position(|p| p.truncate().length() > 150.0)
            .unwrap()
            - 1;
        let a = |p: &DVec3| p.y.atan2(p.x);
        assert!((a(&pts[first_end]) - a(&pts[first_end + 1])).abs() < 1e-9);
    }
}
