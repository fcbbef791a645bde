//! Static obstacles and line of sight (MODEL.md §8b; issue 33, first part): boxes and cylinders
//! standing on the ground, kept as parry3d shapes under one bounding-volume hierarchy built once,
//! and [`Obstacles::line_of_sight`], one ray cast per link. The mission does not use it yet
//! (no scenario section holds obstacles): this is the geometry the channels, the sensors and the
//! flight will ask.

use glam::DVec3;
use parry3d::bounding_volume::Aabb;
use parry3d::math::{Pose, Vector};
use parry3d::partitioning::{Bvh, BvhBuildStrategy};
use parry3d::query::Ray;
use parry3d::shape::{Cuboid, Cylinder, Shape};

/// One obstacle, standing on the ground (z = 0 at its foot).
#[derive(Clone, Debug, PartialEq)]
pub enum Obstacle {
    /// A box: its footprint's centre `(x, y)`, its size `(x, y, height)` before the yaw, and the
    /// yaw about the vertical, degrees.
    Box {
        /// Footprint centre, metres.
        centre: [f64; 2],
        /// Size along x, along y, and height, metres.
        size: [f64; 3],
        /// Rotation about the vertical, degrees (counter-clockwise seen from above).
        yaw_deg: f64,
    },
    /// A vertical cylinder: its axis's foot `(x, y)`, its radius and height.
    Cylinder {
        /// Axis foot, metres.
        centre: [f64; 2],
        /// Radius, metres.
        radius_m: f64,
        /// Height, metres.
        height_m: f64,
    },
}

/// The obstacles of a world, queried through one BVH.
pub struct Obstacles {
    shapes: Vec<(Pose, Box<dyn Shape>)>,
    bvh: Bvh,
}

impl std::fmt::Debug for Obstacles {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Obstacles")
            .field("count", &self.shapes.len())
            .finish_non_exhaustive()
    }
}

impl Obstacles {
    /// The obstacles `list`, in order (their index is their position in it).
    pub fn new(list: &[Obstacle]) -> Obstacles {
        let shapes: Vec<(Pose, Box<dyn Shape>)> = list
            .iter()
            .map(|o| match *o {
                Obstacle::Box {
                    centre,
                    size,
                    yaw_deg,
                } => {
                    let pose = Pose::new(
                        Vector::new(centre[0] as f32, centre[1] as f32, 0.5 * size[2] as f32),
                        Vector::new(0.0, 0.0, yaw_deg.to_radians() as f32),
                    );
                    let half = Vector::new(
                        0.5 * size[0] as f32,
                        0.5 * size[1] as f32,
                        0.5 * size[2] as f32,
                    );
                    (pose, Box::new(Cuboid::new(half)) as Box<dyn Shape>)
                }
                Obstacle::Cylinder {
                    centre,
                    radius_m,
                    height_m,
                } => {
                    // parry's cylinders stand along y: turned a quarter about x to stand along z.
                    let pose = Pose::new(
                        Vector::new(centre[0] as f32, centre[1] as f32, 0.5 * height_m as f32),
                        Vector::new(std::f32::consts::FRAC_PI_2, 0.0, 0.0),
                    );
                    let c = Cylinder::new(0.5 * height_m as f32, radius_m as f32);
                    (pose, Box::new(c) as Box<dyn Shape>)
                }
            })
            .collect();
        let leaves: Vec<Aabb> = shapes.iter().map(|(p, s)| s.compute_aabb(p)).collect();
        Obstacles {
            bvh: Bvh::from_leaves(BvhBuildStrategy::default(), &leaves),
            shapes,
        }
    }

    /// Obstacles in the world.
    pub fn len(&self) -> usize {
        self.shapes.len()
    }

    /// Whether there are none (every link is LOS).
    pub fn is_empty(&self) -> bool {
        self.shapes.is_empty()
    }

    /// The first obstacle the segment from `a` to `b` passes through, if any.
    pub fn blocking(&self, a: DVec3, b: DVec3) -> Option<usize> {
        let d = b - a;
        let length = d.length();
        if self.shapes.is_empty() || length <= 0.0 {
            return None;
        }
        let ray = Ray::new(a.as_vec3(), (d / length).as_vec3());
        self.bvh
            .cast_ray(&ray, length as f32, |leaf, best| {
                let (pose, shape) = &self.shapes[leaf as usize];
                shape.cast_ray(pose, &ray, best, true)
            })
            .map(|(leaf, _)| leaf as usize)
    }

    /// Whether `a` sees `b`: no obstacle on the segment between them.
    pub fn line_of_sight(&self, a: DVec3, b: DVec3) -> bool {
        self.blocking(a, b).is_none()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn city() -> Obstacles {
        Obstacles::new(&[
            Obstacle::Box {
                centre: [0.0, 0.0],
                size: [20.0, 10.0, 30.0],
                yaw_deg: 0.0,
            },
            Obstacle::Cylinder {
                centre: [100.0, 0.0],
                radius_m: 5.0,
                height_m: 50.0,
            },
        ])
    }

    /// A ray through a box is NLOS, one over it LOS; a cylinder stands along z.
    #[test]
    fn a_ray_through_a_box_is_blocked_and_one_over_it_is_not() {
        let c = city();
        let (a, b) = (DVec3::new(-50.0, 0.0, 10.0), DVec3::new(50.0, 0.0, 10.0));
        assert_eq!(c.blocking(a, b), Some(0));
        assert!(!c.line_of_sight(a, b));
        assert!(
            c.line_of_sight(a + DVec3::Z * 25.0, b + DVec3::Z * 25.0),
            "over the roof"
        );
        assert!(
            c.line_of_sight(a + DVec3::Y * 8.0, b + DVec3::Y * 8.0),
            "beside it"
        );
        assert!(
            c.line_of_sight(a, DVec3::new(-11.0, 0.0, 10.0)),
            "stopping short of it"
        );
        let (p, q) = (
            DVec3::new(100.0, -20.0, 45.0),
            DVec3::new(100.0, 20.0, 45.0),
        );
        assert_eq!(
            c.blocking(p, q),
            Some(1),
            "through the cylinder near its top"
        );
        assert!(
            c.line_of_sight(p + DVec3::Z * 10.0, q + DVec3::Z * 10.0),
            "above it"
        );
        // Turned 90°, the box's long side lies along y.
        let turned = Obstacles::new(&[Obstacle::Box {
            centre: [0.0, 0.0],
            size: [20.0, 10.0, 30.0],
            yaw_deg: 90.0,
        }]);
        let (u, v) = (DVec3::new(-50.0, 8.0, 10.0), DVec3::new(50.0, 8.0, 10.0));
        assert!(!turned.line_of_sight(u, v) && city().line_of_sight(u, v));
        assert!(Obstacles::new(&[]).line_of_sight(a, b));
    }
}
