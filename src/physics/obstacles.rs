//! Static obstacles and line of sight (MODEL.md §8b): boxes and cylinders standing on the
//! ground, kept as parry3d shapes under one bounding-volume hierarchy built once, and
//! [`Obstacles::line_of_sight`], one ray cast per link; the channels, the sensors and the flight
//! ask it. [`Obstacle`] is also the scenario's `[[obstacle]]` entry as written.

use glam::DVec3;
use parry3d::bounding_volume::Aabb;
use parry3d::math::{Pose, Vector};
use parry3d::partitioning::{Bvh, BvhBuildStrategy};
use parry3d::query::Ray;
use parry3d::shape::{Cuboid, Cylinder, SharedShape};

/// One obstacle, standing on the ground (z = 0 at its foot): a scenario's `[[obstacle]]` entry,
/// `kind = "box"` or `"cylinder"`.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Obstacle {
    /// A box: its footprint's centre `(x, y)`, its size `(x, y, height)` before the yaw, and the
    /// yaw about the vertical, degrees.
    Box {
        /// Footprint centre, metres.
        centre: [f64; 2],
        /// Size along x, along y, and height, metres.
        size: [f64; 3],
        /// Rotation about the vertical, degrees (counter-clockwise seen from above; default 0).
        #[serde(default)]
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

impl Obstacle {
    /// Its footprint's centre `(x, y)`, metres.
    pub fn centre(&self) -> [f64; 2] {
        match *self {
            Obstacle::Box { centre, .. } | Obstacle::Cylinder { centre, .. } => centre,
        }
    }

    /// Its height (the roof's altitude), metres.
    pub fn height_m(&self) -> f64 {
        match *self {
            Obstacle::Box { size, .. } => size[2],
            Obstacle::Cylinder { height_m, .. } => height_m,
        }
    }

    /// The radius of the smallest vertical cylinder about its centre that holds it, metres.
    pub fn reach_m(&self) -> f64 {
        match *self {
            Obstacle::Box { size, .. } => 0.5 * size[0].hypot(size[1]),
            Obstacle::Cylinder { radius_m, .. } => radius_m,
        }
    }

    /// Where `p` leaves this obstacle grown by `margin_m` on every side and on top: the nearest
    /// point of the grown shape's surface, out through a wall or (with `roof`) over the roof;
    /// `None` when `p` is already outside it.
    pub fn exit(&self, p: DVec3, margin_m: f64, roof: bool) -> Option<DVec3> {
        let top = self.height_m() + margin_m;
        if p.z >= top {
            return None;
        }
        let c = self.centre();
        let (dx, dy) = (p.x - c[0], p.y - c[1]);
        let over = DVec3::new(p.x, p.y, top);
        match *self {
            Obstacle::Box { size, yaw_deg, .. } => {
                let (s, co) = yaw_deg.to_radians().sin_cos();
                // Into the box's frame: rotated back by the yaw.
                let (lx, ly) = (co * dx + s * dy, -s * dx + co * dy);
                let (hx, hy) = (0.5 * size[0] + margin_m, 0.5 * size[1] + margin_m);
                if lx.abs() >= hx || ly.abs() >= hy {
                    return None;
                }
                let (ex, ey) = (hx - lx.abs(), hy - ly.abs());
                let up = top - p.z;
                if roof && up <= ex && up <= ey {
                    return Some(over);
                }
                let (nx, ny) = if ex <= ey {
                    (hx.copysign(lx), ly)
                } else {
                    (lx, hy.copysign(ly))
                };
                // Back to the world frame.
                Some(DVec3::new(
                    c[0] + co * nx - s * ny,
                    c[1] + s * nx + co * ny,
                    p.z,
                ))
            }
            Obstacle::Cylinder { radius_m, .. } => {
                let r = dx.hypot(dy);
                let grown = radius_m + margin_m;
                if r >= grown {
                    return None;
                }
                if roof && top - p.z <= grown - r {
                    return Some(over);
                }
                let (ux, uy) = if r > 0.0 {
                    (dx / r, dy / r)
                } else {
                    (1.0, 0.0)
                };
                Some(DVec3::new(c[0] + ux * grown, c[1] + uy * grown, p.z))
            }
        }
    }
}

/// The obstacles of a world, queried through one BVH.
#[derive(Clone)]
pub struct Obstacles {
    list: Vec<Obstacle>,
    tallest_m: f64,
    /// Each obstacle's pose and shape (shared: the colliders of a world are these same shapes).
    shapes: Vec<(Pose, SharedShape)>,
    bvh: Bvh,
}

impl PartialEq for Obstacles {
    /// The same obstacles (the shapes and the BVH follow from them).
    fn eq(&self, other: &Self) -> bool {
        self.list == other.list
    }
}

impl Default for Obstacles {
    fn default() -> Self {
        Obstacles::new(&[])
    }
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
        let shapes: Vec<(Pose, SharedShape)> = list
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
                    (pose, SharedShape::new(Cuboid::new(half)))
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
                    (pose, SharedShape::new(c))
                }
            })
            .collect();
        let leaves: Vec<Aabb> = shapes.iter().map(|(p, s)| s.compute_aabb(p)).collect();
        Obstacles {
            bvh: Bvh::from_leaves(BvhBuildStrategy::default(), &leaves),
            shapes,
            tallest_m: list.iter().map(Obstacle::height_m).fold(0.0, f64::max),
            list: list.to_vec(),
        }
    }

    /// Each obstacle's pose and parry3d shape, in order: what [`super::World::add_obstacles`]
    /// makes its colliders of.
    pub fn shapes(&self) -> &[(Pose, SharedShape)] {
        &self.shapes
    }

    /// The obstacles, in order.
    pub fn list(&self) -> &[Obstacle] {
        &self.list
    }

    /// The tallest roof, metres (0 with no obstacles).
    pub fn tallest_m(&self) -> f64 {
        self.tallest_m
    }

    /// The obstacle whose shape grown by `margin_m` holds `p`, if any (the first in order).
    pub fn holding(&self, p: DVec3, margin_m: f64) -> Option<usize> {
        if self.list.is_empty() {
            return None;
        }
        let probe = Aabb::new(
            (p - DVec3::splat(margin_m)).as_vec3(),
            (p + DVec3::splat(margin_m)).as_vec3(),
        );
        let mut found: Option<usize> = None;
        for leaf in self.bvh.intersect_aabb(&probe) {
            let i = leaf as usize;
            if self.list[i].exit(p, margin_m, true).is_some() {
                found = Some(found.map_or(i, |f| f.min(i)));
            }
        }
        found
    }

    /// The nearest point to `p` outside every obstacle grown by `margin_m` (`p` itself when it
    /// is outside all of them): out through the nearest wall or (with `roof`) over the roof,
    /// repeated while that lands in a neighbour (a street narrower than two margins); failing
    /// that, over the tallest roof (with `roof`) or `None`.
    pub fn free_point(&self, p: DVec3, margin_m: f64, roof: bool) -> Option<DVec3> {
        let mut q = p;
        for _ in 0..8 {
            match self.holding(q, margin_m) {
                None => return Some(q),
                // A hair past the grown surface, so the point is outside it exactly.
                Some(i) => {
                    let e = self.list[i].exit(q, margin_m, roof).unwrap_or(q);
                    q = e + (e - q).normalize_or_zero() * 1e-6;
                }
            }
        }
        roof.then(|| DVec3::new(p.x, p.y, p.z.max(self.tallest_m() + margin_m)))
    }

    /// Where a UAV at `p` bound for `goal` should head now so that its path keeps `margin_m`
    /// from every obstacle (MODEL.md §8b): `goal` itself when the straight path is clear (cast
    /// along it and along it shifted down and to either side by the margin); otherwise up its
    /// own column to `transit_m` (above every roof plus the margin), across at that altitude
    /// to above `goal`, and down into `goal`'s open column.
    pub fn route(&self, p: DVec3, goal: DVec3, margin_m: f64, transit_m: f64) -> DVec3 {
        // Both ends above every roof plus the margin: nothing to cast.
        let roofs = self.tallest_m() + margin_m;
        if self.list.is_empty() || p.z.min(goal.z) >= roofs || self.path_clear(p, goal, margin_m) {
            return goal;
        }
        let above_goal = DVec3::new(goal.x, goal.y, transit_m.max(goal.z));
        if (p - above_goal).truncate().length() <= margin_m {
            // Over the goal's column (or in it): straight down.
            return goal;
        }
        if p.z < transit_m - 0.5 && !self.path_clear(p, above_goal, margin_m) {
            return DVec3::new(p.x, p.y, transit_m);
        }
        above_goal
    }

    /// Whether the segment `a`–`b` and its copies shifted down and sideways by `margin_m` all
    /// miss every obstacle.
    fn path_clear(&self, a: DVec3, b: DVec3, margin_m: f64) -> bool {
        let d = b - a;
        let side = DVec3::new(-d.y, d.x, 0.0).normalize_or_zero() * margin_m;
        let down = DVec3::Z * margin_m;
        [DVec3::ZERO, -down, side, -side]
            .iter()
            .all(|&o| self.line_of_sight(a + o, b + o))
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

    /// Every obstacle the segment from `a` to `b` passes through, ascending.
    pub fn all_blocking(&self, a: DVec3, b: DVec3) -> Vec<usize> {
        let d = b - a;
        let length = d.length();
        if self.shapes.is_empty() || length <= 0.0 {
            return Vec::new();
        }
        let ray = Ray::new(a.as_vec3(), (d / length).as_vec3());
        let hits = std::cell::RefCell::new(Vec::new());
        // The check answers no hit, so the traversal visits every leaf the ray's box meets.
        self.bvh.cast_ray(&ray, length as f32, |leaf, best| {
            let (pose, shape) = &self.shapes[leaf as usize];
            if shape.cast_ray(pose, &ray, best, true).is_some() {
                hits.borrow_mut().push(leaf as usize);
            }
            None
        });
        let mut hits = hits.into_inner();
        hits.sort_unstable();
        hits.dedup();
        hits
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
