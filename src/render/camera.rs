//! The orbit camera and its presets (`orbit`, `orbit:DEG`, `top`, `follow:K`).

use crate::model::TaskId;
use crate::scene::Scene;
use glam::{Mat4, Vec3};

/// A camera orbiting a point: yaw about z, pitch above the ground plane, distance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// The point looked at, metres.
    pub target: Vec3,
    /// Azimuth of the eye around `target`, radians (0: on the +x side).
    pub yaw_rad: f32,
    /// Elevation of the eye above the horizontal, radians.
    pub pitch_rad: f32,
    /// Eye distance from `target`, metres.
    pub distance_m: f32,
    /// Vertical field of view, radians.
    pub fov_y_rad: f32,
}

/// How the camera is placed for a frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CameraPreset {
    /// Orbit the field centre from this azimuth, degrees, at a 35° elevation.
    Orbit {
        /// Azimuth, degrees.
        yaw_deg: f32,
    },
    /// Straight down onto the field.
    TopDown,
    /// Orbit the centroid of coalition `S_k` (its members and target), closer in.
    Follow {
        /// The coalition's task.
        task: TaskId,
    },
}

impl Default for CameraPreset {
    fn default() -> Self {
        CameraPreset::Orbit { yaw_deg: -60.0 }
    }
}

/// What a camera preset frames.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Framing {
    /// The whole field's ground disc (and anything outside it): the same view all mission
    /// long, for what plays over time (the window, a video).
    Field,
    /// What is in the scene (UAVs, targets, the base), at least 0.4 of the field's radius around:
    /// for a still picture of one moment (`covey render`, Fig. 2's scene).
    Action,
}

/// The corners of the box around `points`.
fn bounds(points: &[Vec3]) -> (Vec3, Vec3) {
    points.iter().fold(
        (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)),
        |(lo, hi), p| (lo.min(*p), hi.max(*p)),
    )
}

/// Why a camera preset could not be parsed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("unknown camera preset `{given}`; expected `orbit`, `orbit:DEGREES`, `top` or `follow:K` (K a task id)")]
pub struct BadPreset {
    /// What was given.
    pub given: String,
}

impl std::str::FromStr for CameraPreset {
    type Err = BadPreset;
    fn from_str(s: &str) -> Result<Self, BadPreset> {
        let bad = || BadPreset { given: s.into() };
        match s.split_once(':') {
            None if s == "orbit" => Ok(CameraPreset::default()),
            None if s == "top" || s == "top-down" => Ok(CameraPreset::TopDown),
            Some(("orbit", a)) => a
                .parse::<f32>()
                .ok()
                .filter(|a| a.is_finite())
                .map(|yaw_deg| CameraPreset::Orbit { yaw_deg })
                .ok_or_else(bad),
            Some(("follow", k)) => k
                .parse::<TaskId>()
                .map(|task| CameraPreset::Follow { task })
                .map_err(|_| bad()),
            _ => Err(bad()),
        }
    }
}

impl Camera {
    /// The camera of `preset` for `scene` at `aspect` (width / height), framed by `framing`:
    /// what it shows fills the view, centred. `follow:K` always frames the coalition's members
    /// and target; following a coalition that is not in the scene falls back to the default
    /// orbit.
    pub fn preset(preset: CameraPreset, framing: Framing, scene: &Scene, aspect: f32) -> Camera {
        let r = scene.field.radius_m as f32;
        let fov_y_rad = 30f32.to_radians();
        let disc = |c: Vec3, radius: f32| {
            (0..48).map(move |k| {
                let a = k as f32 / 48.0 * std::f32::consts::TAU;
                Vec3::new(c.x + radius * a.cos(), c.y + radius * a.sin(), 0.0)
            })
        };
        // Every drawn solid's box (its corners) and each UAV's foot on the ground.
        let mut things: Vec<Vec3> = Vec::new();
        let size = super::geometry::uav_size_m(scene);
        for e in super::geometry::extents(scene, size) {
            things.extend([e.min, e.max, Vec3::new(e.min.x, e.max.y, e.max.z)]);
            things.push(Vec3::new(e.max.x, e.min.y, e.min.z));
        }
        things.extend(
            scene
                .uavs
                .iter()
                .map(|u| Vec3::new(u.position.x as f32, u.position.y as f32, 0.0)),
        );
        let field: Vec<Vec3> = match framing {
            // The field itself, the same all mission long: the ground disc, the ring of its
            // ceiling (`altitude_max_m`) and the base's mast; never the UAVs, so a video's or a
            // window's camera does not drift as they fly.
            Framing::Field => {
                let ceiling = scene.field.altitude_max_m as f32;
                let base = super::geometry::base_extent(scene, size);
                disc(Vec3::ZERO, r)
                    .chain(disc(Vec3::ZERO, r).map(|p| Vec3::new(p.x, p.y, ceiling)))
                    .chain([base.min, base.max])
                    .collect()
            }
            Framing::Action => {
                // At least 0.4 of the field's radius around the action's centre, so a frame
                // where the UAVs still stand together at the base is not magnified.
                let (lo, hi) = bounds(&things);
                let centre = 0.5 * (lo + hi);
                disc(centre, 0.4 * r).chain(things).collect()
            }
        };
        let (yaw_deg, pitch_deg, points) = match preset {
            CameraPreset::Orbit { yaw_deg } => (yaw_deg, 35.0, field),
            CameraPreset::TopDown => (-90.0, 89.9, field),
            CameraPreset::Follow { task } => {
                let Some(c) = scene.coalition(task) else {
                    return Camera::preset(CameraPreset::default(), framing, scene, aspect);
                };
                let mut pts: Vec<Vec3> = c
                    .members
                    .iter()
                    .filter_map(|m| scene.uav(*m))
                    .map(|u| u.position.as_vec3())
                    .collect();
                pts.extend(scene.target(task).map(|t| t.position.as_vec3()));
                // At least a tenth of the field's radius around them, so a tight coalition is
                // not magnified beyond reading.
                let centre = pts.iter().copied().sum::<Vec3>() / pts.len().max(1) as f32;
                let min = 0.1 * r;
                pts.extend([
                    centre + Vec3::new(min, 0.0, 0.0),
                    centre - Vec3::new(min, 0.0, 0.0),
                    centre + Vec3::new(0.0, min, 0.0),
                    centre - Vec3::new(0.0, min, 0.0),
                ]);
                (-60.0, 30.0, pts)
            }
        };
        let mut cam = Camera {
            target: Vec3::ZERO,
            yaw_rad: (yaw_deg as f32).to_radians(),
            pitch_rad: (pitch_deg as f32).to_radians(),
            distance_m: r.max(1.0),
            fov_y_rad,
        };
        cam.frame(&points, aspect);
        cam
    }

    /// Half the height of what the camera sees at its target's distance, metres.
    pub fn half_height_m(&self) -> f32 {
        self.distance_m * (self.fov_y_rad / 2.0).tan()
    }

    /// The camera's right, up and forward unit vectors (as `clip_from_world` orients them).
    fn axes(&self) -> (Vec3, Vec3, Vec3) {
        let (sy, cy) = self.yaw_rad.sin_cos();
        let (sp, cp) = self.pitch_rad.sin_cos();
        let forward = -Vec3::new(cp * cy, cp * sy, sp);
        let up_hint = if self.pitch_rad.abs() > 89f32.to_radians() {
            -Vec3::new(cy, sy, 0.0)
        } else {
            Vec3::Z
        };
        let right = forward.cross(up_hint).normalize();
        (right, right.cross(forward), forward)
    }

    /// Moves the target and distance (keeping yaw, pitch and field of view) so that every one
    /// of `points` is in view at `aspect` with an 8 % margin and their extent is centred: the
    /// distance each point needs is exact for a given target; the target is then moved by how
    /// far off centre the points' screen extent lies, a few times over.
    pub fn frame(&mut self, points: &[Vec3], aspect: f32) {
        if points.is_empty() {
            return;
        }
        let (right, up, forward) = self.axes();
        let tv = (self.fov_y_rad / 2.0).tan() * 0.92;
        let th = tv * aspect.max(0.05);
        let (lo, hi) = bounds(points);
        self.target = 0.5 * (lo + hi);
        let rel = |target: Vec3, p: &Vec3| {
            let d = *p - target;
            (d.dot(right), d.dot(up), d.dot(forward))
        };
        let need = |target: Vec3| {
            points
                .iter()
                .map(|p| {
                    let (x, y, z) = rel(target, p);
                    (x.abs() / th).max(y.abs() / tv) - z
                })
                .fold(1.0f32, f32::max)
        };
        for _ in 0..6 {
            self.distance_m = need(self.target);
            // Each point's place on screen, as a fraction of the half-view.
            let (mut x0, mut x1, mut y0, mut y1) = (f32::MAX, f32::MIN, f32::MAX, f32::MIN);
            for p in points {
                let (x, y, z) = rel(self.target, p);
                let depth = (self.distance_m + z).max(1e-3);
                let (sx, sy) = (x / (depth * th), y / (depth * tv));
                (x0, x1, y0, y1) = (x0.min(sx), x1.max(sx), y0.min(sy), y1.max(sy));
            }
            let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
            if cx.abs() < 1e-3 && cy.abs() < 1e-3 {
                break;
            }
            self.target += (right * cx * th + up * cy * tv) * self.distance_m;
        }
        self.distance_m = need(self.target);
    }

    /// The eye position.
    pub fn eye(&self) -> Vec3 {
        let (sy, cy) = self.yaw_rad.sin_cos();
        let (sp, cp) = self.pitch_rad.sin_cos();
        self.target + self.distance_m * Vec3::new(cp * cy, cp * sy, sp)
    }

    /// `clip_from_world` at `aspect`, depth 0..1.
    #[allow(deprecated)] // glam 0.33 moved these to `glam::camera`; same matrices.
    pub fn clip_from_world(&self, aspect: f32) -> Mat4 {
        let eye = self.eye();
        let up = if self.pitch_rad.abs() > 89f32.to_radians() {
            // Looking straight down: keep +y up on screen.
            let (sy, cy) = self.yaw_rad.sin_cos();
            -Vec3::new(cy, sy, 0.0)
        } else {
            Vec3::Z
        };
        let view = Mat4::look_at_rh(eye, self.target, up);
        let near = (self.distance_m * 0.01).max(0.1);
        let far = self.distance_m * 10.0 + 10.0;
        Mat4::perspective_rh(self.fov_y_rad, aspect, near, far) * view
    }

    /// Rotates the orbit by mouse motion (radians).
    pub fn orbit(&mut self, d_yaw: f32, d_pitch: f32) {
        self.yaw_rad += d_yaw;
        self.pitch_rad = (self.pitch_rad + d_pitch).clamp(2f32.to_radians(), 89.9f32.to_radians());
    }

    /// Moves the target in the ground plane by screen-space fractions of the view.
    pub fn pan(&mut self, dx: f32, dy: f32) {
        let (sy, cy) = self.yaw_rad.sin_cos();
        let right = Vec3::new(-sy, cy, 0.0);
        let forward = Vec3::new(-cy, -sy, 0.0);
        let s = self.distance_m * (self.fov_y_rad / 2.0).tan() * 2.0;
        self.target += (-dx * right + dy * forward) * s;
    }

    /// Zooms by `factor` (> 1: closer).
    pub fn zoom(&mut self, factor: f32) {
        self.distance_m = (self.distance_m / factor).clamp(1.0, 1e6);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[allow(unused_imports)]
    use crate::model::{TaskId, UavId};

    #[test]
    fn presets_parse_and_bad_ones_say_what_is_expected() {
        assert_eq!("top".parse(), Ok(CameraPreset::TopDown));
        assert_eq!(
            "orbit:30".parse(),
            Ok(CameraPreset::Orbit { yaw_deg: 30.0 })
        );
        assert_eq!(
            "follow:2".parse(),
            Ok(CameraPreset::Follow { task: TaskId(2) })
        );
        let e = "sideways".parse::<CameraPreset>().unwrap_err();
        assert!(e.to_string().contains("follow:K"), "{e}");
        assert!("orbit:x".parse::<CameraPreset>().is_err());
        assert!("follow:-1".parse::<CameraPreset>().is_err());
    }

    #[test]
    fn target_projects_to_the_centre() {
        let s = Scene::synthetic_swarm(10);
        for p in [CameraPreset::default(), CameraPreset::TopDown] {
            let c = Camera::preset(p, Framing::Field, &s, 16.0 / 9.0);
            let clip = c.clip_from_world(16.0 / 9.0) * c.target.extend(1.0);
            let ndc = clip.truncate() / clip.w;
            assert!(ndc.x.abs() < 1e-4 && ndc.y.abs() < 1e-4, "{p:?}: {ndc}");
            assert!((0.0..1.0).contains(&ndc.z));
        }
    }

    /// The field's framing does not follow the UAVs: a video's camera stays put as they fly.
    #[test]
    fn the_field_framing_is_the_same_wherever_the_uavs_are() {
        let a = Scene::synthetic_swarm(20);
        let mut b = a.clone();
        for u in &mut b.uavs {
            u.position.x = -u.position.x * 0.3;
            u.position.z += 40.0;
        }
        for p in [CameraPreset::default(), CameraPreset::TopDown] {
            let (ca, cb) = (
                Camera::preset(p, Framing::Field, &a, 16.0 / 9.0),
                Camera::preset(p, Framing::Field, &b, 16.0 / 9.0),
            );
            assert_eq!(ca.clip_from_world(1.5), cb.clip_from_world(1.5), "{p:?}");
        }
    }

    #[test]
    fn framing_puts_every_point_in_view_and_fills_it() {
        let s = Scene::synthetic_swarm(40);
        for (p, aspect) in [
            (CameraPreset::default(), 16.0 / 9.0),
            (CameraPreset::TopDown, 1.0),
            (CameraPreset::Orbit { yaw_deg: 10.0 }, 0.6),
        ] {
            let c = Camera::preset(p, Framing::Field, &s, aspect);
            let m = c.clip_from_world(aspect);
            let action = Camera::preset(p, Framing::Action, &s, aspect);
            let ma = action.clip_from_world(aspect);
            for u in &s.uavs {
                let q = ma * u.position.as_vec3().extend(1.0);
                let n = q.truncate() / q.w;
                assert!(
                    n.x.abs() <= 1.0 && n.y.abs() <= 1.0,
                    "{p:?}: U{} out of view",
                    u.id
                );
            }
            // The field's volume: the ground disc and the ring of its ceiling.
            let r = s.field.radius_m as f32;
            let ceiling = s.field.altitude_max_m as f32;
            let (mut x0, mut x1, mut y0, mut y1) = (9f32, -9f32, 9f32, -9f32);
            for k in 0..96 {
                let a = (k % 48) as f32 / 48.0 * std::f32::consts::TAU;
                let z = if k < 48 { 0.0 } else { ceiling };
                let q = m * Vec3::new(r * a.cos(), r * a.sin(), z).extend(1.0);
                let n = q.truncate() / q.w;
                (x0, x1, y0, y1) = (x0.min(n.x), x1.max(n.x), y0.min(n.y), y1.max(n.y));
            }
            assert!(
                x0 >= -1.0 - 1e-4 && x1 <= 1.0 + 1e-4 && y0 >= -1.0 - 1e-4 && y1 <= 1.0 + 1e-4,
                "{p:?}: out of view"
            );
            // The volume fills most of the view on one axis at least, near the centre.
            let fill = (x1 - x0).max(y1 - y0);
            assert!(fill > 1.6, "{p:?} at {aspect}: the field fills {fill} of 2");
            assert!(
                (x0 + x1).abs() < 0.2 && (y0 + y1).abs() < 0.2,
                "{p:?}: off centre"
            );
        }
    }
}
