//! What a UAV's sensor sees (MODEL.md §2b): a downward camera (a spherical sector: within
//! `fov/2` of straight down and within `range_m` slant range) or a sphere (the first model,
//! `sensing_radius_m`). Pure geometry in the UAV's level frame (the camera is gimbal-stabilised:
//! it points straight down whatever the body's attitude); no physics, no I/O.
//!
//! The broad phase (Rapier, a ball of [`Sensor::reach_m`] around each target) proposes pairs;
//! [`Sensor::sees`] is the exact test for each pair it reports.

use glam::DVec3;

/// The default camera's full apex angle, degrees.
pub const DEFAULT_FOV_DEG: f64 = 90.0;
/// The default camera's slant range, metres.
pub const DEFAULT_RANGE_M: f64 = 300.0;

fn default_fov_deg() -> f64 {
    DEFAULT_FOV_DEG
}
fn default_range_m() -> f64 {
    DEFAULT_RANGE_M
}

crate::names::closed_set! {
    /// A UAV's sensor: `sensing = { kind = "cone", fov_deg, range_m }` or `{ kind = "sphere",
    /// radius_m }` in a scenario.
    #[derive(Clone, Copy, Debug, PartialEq)]
    #[serde(tag = "kind", deny_unknown_fields)]
    pub enum Sensor with kind SensorKind {
        /// A downward camera: a target is seen within `fov_deg / 2` of straight down and within
        /// `range_m` slant range (a spherical sector, not a flat-based cone).
        Cone {
            /// Full apex angle, degrees, in (0, 180).
            #[serde(default = "default_fov_deg")]
            fov_deg: f64,
            /// Slant range, metres.
            #[serde(default = "default_range_m")]
            range_m: f64,
        } = "cone",
        /// Every direction up to `radius_m`.
        Sphere {
            /// Radius, metres.
            radius_m: f64,
        } = "sphere",
    }
}

impl Default for Sensor {
    /// The downward camera of 90° and 300 m.
    fn default() -> Self {
        Sensor::Cone {
            fov_deg: DEFAULT_FOV_DEG,
            range_m: DEFAULT_RANGE_M,
        }
    }
}

impl Sensor {
    /// The farthest it sees in any direction, metres (the broad phase's ball radius).
    pub fn reach_m(&self) -> f64 {
        match *self {
            Sensor::Cone { range_m, .. } => range_m,
            Sensor::Sphere { radius_m } => radius_m,
        }
    }

    /// Whether a point at `offset` from the sensor (target − UAV, metres, z up) is seen: the
    /// exact test of every pair the broad phase reports, each physics step, so it compares
    /// instead of measuring how far off it is ([`Sensor::miss_m`]).
    pub fn sees(&self, offset: DVec3) -> bool {
        let d = offset.length();
        match *self {
            Sensor::Sphere { radius_m } => d <= radius_m,
            // Within fov/2 of straight down: −z ≥ d·cos(fov/2).
            Sensor::Cone { fov_deg, range_m } => {
                d <= range_m && -offset.z >= d * (0.5 * fov_deg.to_radians()).cos()
            }
        }
    }

    /// How far a point at `offset` is from being seen, metres: 0 when it is seen, else the
    /// distance from the point to the sensed volume (for the cone, to the spherical sector).
    pub fn miss_m(&self, offset: DVec3) -> f64 {
        let d = offset.length();
        match *self {
            Sensor::Sphere { radius_m } => (d - radius_m).max(0.0),
            Sensor::Cone { fov_deg, range_m } => {
                if d == 0.0 {
                    return 0.0;
                }
                let half = 0.5 * fov_deg.to_radians();
                // Angle from straight down.
                let phi = (-offset.z / d).clamp(-1.0, 1.0).acos();
                if phi <= half {
                    return (d - range_m).max(0.0);
                }
                let off = phi - half;
                if off >= std::f64::consts::FRAC_PI_2 {
                    return d; // nearest to the apex
                }
                // Distance to the sector's edge ray (length range_m) at angle `half`.
                let along = d * off.cos();
                if along <= range_m {
                    d * off.sin()
                } else {
                    (d * d + range_m * range_m - 2.0 * d * range_m * off.cos())
                        .max(0.0)
                        .sqrt()
                }
            }
        }
    }

    /// The radius of the ground disc it sees from `height_m` above the ground, metres:
    /// `min(h·tan(fov/2), √(range² − h²))` for the cone, `√(R² − h²)` for the sphere; 0 when
    /// it sees no ground from there.
    pub fn footprint_m(&self, height_m: f64) -> f64 {
        let h = height_m.max(0.0);
        match *self {
            Sensor::Cone { fov_deg, range_m } => {
                let slant = (range_m * range_m - h * h).max(0.0).sqrt();
                (h * (0.5 * fov_deg.to_radians()).tan()).min(slant)
            }
            Sensor::Sphere { radius_m } => (radius_m * radius_m - h * h).max(0.0).sqrt(),
        }
    }

    /// Every out-of-range value: `(key, expected)`.
    pub fn check(&self) -> Vec<(&'static str, &'static str)> {
        let mut errs = Vec::new();
        match *self {
            Sensor::Cone { fov_deg, range_m } => {
                if !(fov_deg.is_finite() && fov_deg > 0.0 && fov_deg < 180.0) {
                    errs.push(("fov_deg", "degrees in (0, 180)"));
                }
                if !(range_m.is_finite() && range_m > 0.0) {
                    errs.push(("range_m", "a finite number > 0"));
                }
            }
            Sensor::Sphere { radius_m } => {
                if !(radius_m.is_finite() && radius_m > 0.0) {
                    errs.push(("radius_m", "a finite number > 0"));
                }
            }
        }
        errs
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const CAMERA: Sensor = Sensor::Cone {
        fov_deg: 90.0,
        range_m: 300.0,
    };

    #[test]
    fn the_camera_sees_a_spherical_sector_below() {
        // Straight down, 299 m: seen; 301 m: 1 m short.
        assert!(CAMERA.sees(DVec3::new(0.0, 0.0, -299.0)));
        assert!((CAMERA.miss_m(DVec3::new(0.0, 0.0, -301.0)) - 1.0).abs() < 1e-9);
        // 44° off the axis at 250 m: seen (a flat-based cone of height 300 would not see it
        // past its base; the sector does).
        let a = 44f64.to_radians();
        assert!(CAMERA.sees(DVec3::new(250.0 * a.sin(), 0.0, -250.0 * a.cos())));
        // 46° off the axis at 100 m: outside by 100·sin 1° = 1.745 m.
        let b = 46f64.to_radians();
        let miss = CAMERA.miss_m(DVec3::new(100.0 * b.sin(), 0.0, -100.0 * b.cos()));
        assert!(
            (miss - 100.0 * 1f64.to_radians().sin()).abs() < 1e-9,
            "{miss}"
        );
        // Level with the UAV or above it: never seen; a point straight above is its distance away.
        assert!(!CAMERA.sees(DVec3::new(10.0, 0.0, 0.0)));
        assert!((CAMERA.miss_m(DVec3::new(0.0, 0.0, 20.0)) - 20.0).abs() < 1e-9);
    }

    #[test]
    fn sees_is_a_miss_of_zero() {
        // The comparison `sees` and the distance `miss_m` agree on a grid around both sensors
        // (the points are off the boundaries by more than rounding).
        let ball = Sensor::Sphere { radius_m: 50.0 };
        for sensor in [CAMERA, ball] {
            for x in (-400..=400).step_by(37) {
                for z in (-400..=400).step_by(29) {
                    let p = DVec3::new(f64::from(x), 13.0, f64::from(z));
                    assert_eq!(sensor.sees(p), sensor.miss_m(p) <= 0.0, "{sensor:?} {p}");
                }
            }
        }
    }

    #[test]
    fn footprints_follow_the_formula() {
        // h = 100: min(100·tan 45°, √(300² − 100²) = 282.8) = 100.
        assert!((CAMERA.footprint_m(100.0) - 100.0).abs() < 1e-9);
        // h = 250: min(250, √(90000 − 62500) = 165.8).
        assert!((CAMERA.footprint_m(250.0) - 27500f64.sqrt()).abs() < 1e-9);
        assert_eq!(CAMERA.footprint_m(300.0), 0.0);
        let ball = Sensor::Sphere { radius_m: 50.0 };
        assert!((ball.footprint_m(30.0) - 40.0).abs() < 1e-9);
        assert_eq!(ball.footprint_m(60.0), 0.0);
        assert_eq!(ball.miss_m(DVec3::new(0.0, 60.0, 0.0)), 10.0);
    }

    #[test]
    fn a_sensing_table_parses_with_defaults() {
        let s: Sensor = toml::from_str("kind = \"cone\"").unwrap();
        assert_eq!(s, Sensor::default());
        let s: Sensor = toml::from_str("kind = \"sphere\"\nradius_m = 40.0").unwrap();
        assert_eq!(s, Sensor::Sphere { radius_m: 40.0 });
        assert!(toml::from_str::<Sensor>("kind = \"cone\"\nradius_m = 4.0").is_err());
        assert!(CAMERA.check().is_empty());
        let bad = Sensor::Cone {
            fov_deg: 180.0,
            range_m: -1.0,
        };
        assert_eq!(bad.check().len(), 2);
    }
}
