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
    /// The camera of `preset` for `scene` at `aspect` (width / height). Following a coalition
    /// that is not in the scene falls back to the field centre.
    pub fn preset(preset: CameraPreset, scene: &Scene, aspect: f32) -> Camera {
        let r = scene.field.radius_m as f32;
        let fov_y_rad = 40f32.to_radians();
        // Fit the field's disc: horizontally the half-width is tan(fov/2)·aspect.
        let fit = |radius: f32| {
            let half = (fov_y_rad / 2.0).tan() * aspect.clamp(0.2, 1.0);
            radius / half * 1.05
        };
        let mid_alt = 0.5 * (scene.field.altitude_min_m + scene.field.altitude_max_m) as f32;
        match preset {
            CameraPreset::Orbit { yaw_deg } => Camera {
                target: Vec3::new(0.0, 0.0, 0.3 * mid_alt),
                yaw_rad: yaw_deg.to_radians(),
                pitch_rad: 35f32.to_radians(),
                distance_m: fit(r) * 0.85,
                fov_y_rad,
            },
            CameraPreset::TopDown => Camera {
                target: Vec3::ZERO,
                yaw_rad: -90f32.to_radians(),
                pitch_rad: 89.9f32.to_radians(),
                distance_m: fit(r),
                fov_y_rad,
            },
            CameraPreset::Follow { task } => {
                let Some(c) = scene.coalition(task) else {
                    return Camera::preset(CameraPreset::default(), scene, aspect);
                };
                let mut pts: Vec<Vec3> = c
                    .members
                    .iter()
                    .filter_map(|m| scene.uav(*m))
                    .map(|u| u.position.as_vec3())
                    .collect();
                pts.extend(scene.target(task).map(|t| t.position.as_vec3()));
                let centre = pts.iter().copied().sum::<Vec3>() / pts.len().max(1) as f32;
                let spread = pts
                    .iter()
                    .map(|p| p.distance(centre))
                    .fold(0.0f32, f32::max)
                    .max(0.1 * r);
                Camera {
                    target: centre,
                    yaw_rad: -60f32.to_radians(),
                    pitch_rad: 30f32.to_radians(),
                    distance_m: fit(spread) * 1.2,
                    fov_y_rad,
                }
            }
        }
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
            let c = Camera::preset(p, &s, 16.0 / 9.0);
            let clip = c.clip_from_world(16.0 / 9.0) * c.target.extend(1.0);
            let ndc = clip.truncate() / clip.w;
            assert!(ndc.x.abs() < 1e-4 && ndc.y.abs() < 1e-4, "{p:?}: {ndc}");
            assert!((0.0..1.0).contains(&ndc.z));
        }
    }
}
