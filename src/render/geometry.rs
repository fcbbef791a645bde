//! Scene → draw lists, on the CPU: mesh instances, line segments, ground triangles and beam
//! ribbons. Pure functions of the [`Frame`]; the GPU side only uploads what this returns.

use super::palette;
use super::Frame;
use crate::model::Sensor;
use crate::model::TaskId;
use crate::scene::{Scene, SceneCoalition, TargetStatus, UavState};
use bytemuck::{Pod, Zeroable};
use glam::{DVec3, Vec3};

/// One instance of a mesh: where, how big, what colour.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct Instance {
    /// World position of the mesh origin, metres.
    pub position: [f32; 3],
    /// Uniform scale, metres per mesh unit.
    pub scale: f32,
    /// Linear RGBA in gamma space.
    pub color: [f32; 4],
}

/// A vertex of the unlit line and triangle lists.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct FlatVertex {
    /// World position, metres.
    pub position: [f32; 3],
    /// RGBA in gamma space.
    pub color: [f32; 4],
}

/// Everything the GPU draws for one frame.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Geometry {
    /// UAV mesh instances.
    pub uavs: Vec<Instance>,
    /// Target mesh instances.
    pub targets: Vec<Instance>,
    /// Base-station mesh instances.
    pub bases: Vec<Instance>,
    /// Opaque triangles: the ground disc.
    pub ground: Vec<FlatVertex>,
    /// Line list: grid, boundary, rings, drop lines, sensing radii, trails.
    pub lines: Vec<FlatVertex>,
    /// Alpha-blended triangles: the beam ribbons.
    pub beams: Vec<FlatVertex>,
}

/// The drawn size of a UAV in a view of the whole field, metres: 8 % of the field radius, but
/// at most 45 % of the mean spacing between UAVs so that dense swarms stay legible.
pub fn uav_size_m(scene: &Scene) -> f32 {
    let r = scene.field.radius_m as f32;
    let n = scene.uavs.len().max(1) as f32;
    let spacing = (std::f32::consts::PI * r * r / n).sqrt();
    (0.08 * r).min(0.45 * spacing).max(0.5)
}

/// A view whose half-height (at the camera's target) is at least this many field radii sees
/// the whole field: any whole-field view (orbit or top, at any aspect) is at least this tall.
const FIELD_VIEW: f32 = 0.5;

/// The drawn size of a UAV seen by `camera`, metres: [`uav_size_m`] in a view of the whole
/// field; a closer view (`follow:K`, a zoomed window) shrinks it in proportion, so a glyph
/// keeps the size on screen it has in the whole field rather than growing wider than the
/// streets and blocks around it. Never below the UAVs' hull radius (nor above the field's
/// size).
pub fn drawn_uav_size_m(scene: &Scene, camera: &super::Camera) -> f32 {
    let field = uav_size_m(scene);
    let whole = FIELD_VIEW * scene.field.radius_m as f32;
    let shrink = if whole > 0.0 {
        (camera.half_height_m() / whole).min(1.0)
    } else {
        1.0
    };
    let hull = (scene.uav_radius_m as f32).max(0.0).min(field);
    (field * shrink).max(hull)
}

/// How many times larger than its hull a UAV is drawn at `size` metres: the drawn half-width
/// (a point-model glyph's body, a quadrotor's rotors) over the scene's mean hull radius; `None`
/// without UAVs or a radius.
pub fn uav_enlargement(scene: &Scene, size: f32) -> Option<f32> {
    let first = scene.uavs.first()?;
    let r = scene.uav_radius_m as f32;
    if !(r > 0.0) {
        return None;
    }
    Some(glyph_half_m(first, size) / r)
}

/// Half the width a UAV's glyph is drawn at `scale` metres: a point-model body, or a
/// quadrotor's rotors (twice as wide).
fn glyph_half_m(u: &crate::scene::SceneUav, scale: f32) -> f32 {
    (if u.attitude.is_some() { 1.1 } else { 0.55 }) * scale
}

/// A drawn thing's box in the world, metres: what labels keep clear of.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Extent {
    /// The lowest corner.
    pub min: Vec3,
    /// The highest corner.
    pub max: Vec3,
}

/// The drawn base station's and targets' size, in UAV sizes.
const MARK_SCALE: f32 = 1.2;

/// The world boxes of everything [`build`] draws as a solid: each UAV (a quadrotor's rotors and
/// a leader's ring included), each target's cone, the base's mast, UAVs drawn at `size`
/// metres.
pub fn extents(scene: &Scene, size: f32) -> Vec<Extent> {
    let mut out = Vec::with_capacity(scene.uavs.len() + scene.targets.len() + 1);
    for u in &scene.uavs {
        let scale = if u.leader { size * 1.35 } else { size };
        let half = glyph_half_m(u, scale);
        let half = if u.leader { half.max(0.9 * size) } else { half };
        let p = v3(u.position);
        out.push(Extent {
            min: p - Vec3::new(half, half, 0.25 * half),
            max: p + Vec3::new(half, half, 0.25 * half),
        });
    }
    let mark = size * MARK_SCALE;
    for t in &scene.targets {
        let p = v3(t.position);
        out.push(Extent {
            min: p - Vec3::new(0.5 * mark, 0.5 * mark, 0.0),
            max: p + Vec3::new(0.5 * mark, 0.5 * mark, mark),
        });
    }
    out.push(base_extent(scene, size));
    out
}

/// The world box of the base station's mast, UAVs drawn at `size` metres.
pub fn base_extent(scene: &Scene, size: f32) -> Extent {
    let mark = size * MARK_SCALE;
    let b = v3(scene.base);
    Extent {
        min: b - Vec3::new(0.5 * mark, 0.5 * mark, 0.0),
        max: b + Vec3::new(0.5 * mark, 0.5 * mark, 2.2 * mark),
    }
}

fn v3(p: DVec3) -> Vec3 {
    p.as_vec3()
}

fn with_alpha(c: [f32; 3], a: f32) -> [f32; 4] {
    [c[0], c[1], c[2], a]
}

fn line(out: &mut Vec<FlatVertex>, a: Vec3, b: Vec3, color: [f32; 4]) {
    out.push(FlatVertex {
        position: a.into(),
        color,
    });
    out.push(FlatVertex {
        position: b.into(),
        color,
    });
}

fn circle(out: &mut Vec<FlatVertex>, c: Vec3, r: f32, segments: usize, color: [f32; 4]) {
    let p = |k: usize| {
        let a = k as f32 / segments as f32 * std::f32::consts::TAU;
        c + r * Vec3::new(a.cos(), a.sin(), 0.0)
    };
    for k in 0..segments {
        line(out, p(k), p(k + 1), color);
    }
}

/// A quadrotor's X frame at `c`, attitude `q`: four arms of length `0.8 · size` at 45° + k·90°
/// to body x and a rotor ring of radius `0.3 · size` at each arm end, in the body's x–y plane.
fn quad_frame(out: &mut Vec<FlatVertex>, c: Vec3, q: glam::Quat, size: f32, color: [f32; 4]) {
    let (x, y) = (q * Vec3::X, q * Vec3::Y);
    for k in 0..4 {
        let a = std::f32::consts::FRAC_PI_4 + k as f32 * std::f32::consts::FRAC_PI_2;
        let arm = (x * a.cos() + y * a.sin()) * (0.8 * size);
        line(out, c, c + arm, color);
        let hub = c + arm;
        let r = 0.3 * size;
        let ring = |t: f32| {
            let t = t * std::f32::consts::TAU;
            hub + r * (x * t.cos() + y * t.sin())
        };
        for s in 0..12 {
            line(
                out,
                ring(s as f32 / 12.0),
                ring((s + 1) as f32 / 12.0),
                color,
            );
        }
    }
}

/// A camera-facing ribbon from `a` to `b`, `width` metres wide.
fn ribbon(out: &mut Vec<FlatVertex>, a: Vec3, b: Vec3, eye: Vec3, width: f32, color: [f32; 4]) {
    let dir = b - a;
    let side = dir.cross(eye - 0.5 * (a + b)).normalize_or_zero() * (0.5 * width);
    let q = [a - side, a + side, b + side, b - side];
    for i in [0, 1, 2, 0, 2, 3] {
        out.push(FlatVertex {
            position: q[i].into(),
            color,
        });
    }
}

/// A "nice" grid step near `r / 5`: 1, 2 or 5 times a power of ten.
fn grid_step(r: f32) -> f32 {
    let raw = (r / 5.0).max(1e-3);
    let p = 10f32.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * p)
        .find(|s| *s >= raw)
        .unwrap_or(raw)
}

/// Builds the draw lists of `frame`: the field, the base, the targets, the UAVs, their trails and
/// the beams, in that order (later lines draw over earlier ones).
pub fn build(frame: &Frame<'_>) -> Geometry {
    let scene = frame.scene;
    let size = drawn_uav_size_m(scene, &frame.camera);
    let mut g = Geometry::default();
    let surface = palette::surface(frame.options.theme);
    field(&mut g, scene, frame.options.grid, &surface);
    // Base station.
    let base = v3(scene.base);
    let base_scale = size * MARK_SCALE;
    g.bases.push(Instance {
        position: base.into(),
        scale: base_scale,
        color: with_alpha(surface.base, 1.0),
    });
    let base_top = base + Vec3::Z * (2.0 * base_scale);
    let target_scale = size * MARK_SCALE;
    targets(&mut g, scene, target_scale, &surface);
    // Each coalition's colour by task, looked up once per UAV rather than searched for.
    let slots: std::collections::HashMap<TaskId, u32> = scene
        .coalitions
        .iter()
        .map(|c| (c.task, c.colour))
        .collect();
    let colour = |k: TaskId| {
        palette::coalition(
            slots
                .get(&k)
                .copied()
                .unwrap_or_else(|| SceneCoalition::own_colour(k)),
        )
    };
    uavs(&mut g, frame, size, &surface, &colour);
    if frame.options.trails && !frame.history.is_empty() {
        trails(&mut g, frame, &surface, &colour);
    }
    // The scenario's own BVH for this frame's casts (none without obstacles).
    let obstacles = (!scene.obstacles.is_empty()).then_some(&*scene.obstacles);
    if let Some(o) = &obstacles {
        let watched: Vec<DVec3> = scene
            .coalitions
            .iter()
            .flat_map(|c| {
                c.members
                    .iter()
                    .filter_map(|m| scene.uav(*m).map(|u| u.position))
                    .chain(scene.target(c.task).map(|t| t.position + DVec3::Z))
            })
            .collect();
        let eye = frame.camera.eye().as_dvec3();
        // Opaque faces with the ground (drawn first, depth-written); see-through ones blended,
        // before the beams.
        for f in super::buildings::faces_of(o, eye, &watched, surface.building) {
            let out = if f.see_through {
                &mut g.beams
            } else {
                &mut g.ground
            };
            for i in [0, 1, 2, 0, 2, 3] {
                out.push(FlatVertex {
                    position: f.corners[i].into(),
                    color: f.color,
                });
            }
        }
    }
    if frame.options.beams {
        let target_top = |p: DVec3| v3(p) + Vec3::Z * target_scale;
        beams(&mut g, frame, size, target_top, base_top, obstacles);
    }
    g
}

/// The ground disc, the grid (if `grid`) and the field boundary.
fn field(g: &mut Geometry, scene: &Scene, grid: bool, surface: &palette::Surface) {
    let r = scene.field.radius_m as f32;
    let top = scene.field.altitude_max_m as f32;
    // Ground disc, just below z = 0 so the grid lines on it win the depth test.
    let gz = -0.002 * r;
    let segs = 96;
    for k in 0..segs {
        let a0 = k as f32 / segs as f32 * std::f32::consts::TAU;
        let a1 = (k + 1) as f32 / segs as f32 * std::f32::consts::TAU;
        for p in [
            Vec3::new(0.0, 0.0, gz),
            Vec3::new(r * a0.cos(), r * a0.sin(), gz),
            Vec3::new(r * a1.cos(), r * a1.sin(), gz),
        ] {
            g.ground.push(FlatVertex {
                position: p.into(),
                color: with_alpha(surface.ground, 1.0),
            });
        }
    }
    if grid {
        let step = grid_step(r);
        let n = (r / step).floor() as i32;
        for i in -n..=n {
            let c = i as f32 * step;
            let h = (r * r - c * c).max(0.0).sqrt();
            let col = with_alpha(surface.grid, 1.0);
            line(
                &mut g.lines,
                Vec3::new(c, -h, 0.0),
                Vec3::new(c, h, 0.0),
                col,
            );
            line(
                &mut g.lines,
                Vec3::new(-h, c, 0.0),
                Vec3::new(h, c, 0.0),
                col,
            );
        }
    }
    // Field boundary: the ground circle, the ceiling circle and eight posts between them.
    circle(
        &mut g.lines,
        Vec3::ZERO,
        r,
        128,
        with_alpha(surface.boundary, 1.0),
    );
    circle(
        &mut g.lines,
        Vec3::new(0.0, 0.0, top),
        r,
        128,
        with_alpha(surface.boundary, 0.35),
    );
    for k in 0..8 {
        let a = k as f32 / 8.0 * std::f32::consts::TAU;
        let p = Vec3::new(r * a.cos(), r * a.sin(), 0.0);
        line(
            &mut g.lines,
            p,
            p + Vec3::Z * top,
            with_alpha(surface.boundary, 0.35),
        );
    }
}

/// Targets, `scale` metres, with a status ring on the ground.
fn targets(g: &mut Geometry, scene: &Scene, scale: f32, surface: &palette::Surface) {
    for t in &scene.targets {
        let p = v3(t.position);
        let coalition = scene.coalition(t.id);
        let status = surface.status(t.status);
        let color = match (coalition, t.status) {
            (Some(c), TargetStatus::Served) => palette::coalition(c.colour),
            _ => status,
        };
        g.targets.push(Instance {
            position: p.into(),
            scale,
            color: with_alpha(color, 1.0),
        });
        circle(
            &mut g.lines,
            Vec3::new(p.x, p.y, 0.0),
            scale * 0.9,
            24,
            with_alpha(status, 1.0),
        );
    }
}

/// UAVs, `size` metres: body colour by coalition, leaders larger with a ring, disabled dimmed; a
/// drop line to the ground and a cross at its foot to read the altitude; the selection ring and
/// the sensors (a sphere's radius, a camera's ground footprint).
fn uavs(
    g: &mut Geometry,
    frame: &Frame<'_>,
    size: f32,
    surface: &palette::Surface,
    colour: &dyn Fn(TaskId) -> [f32; 3],
) {
    let scene = frame.scene;
    // Drop lines read altitudes in a small fleet; in a swarm they are noise, so they fade
    // with the fleet's size and go above 300 UAVs.
    let n = scene.uavs.len();
    let (drop_alpha, foot_alpha) = match n {
        0..=64 => (0.22, 0.4),
        65..=300 => (0.1, 0.18),
        _ => (0.0, 0.0),
    };
    for u in &scene.uavs {
        let p = v3(u.position);
        let mut c = match u.coalition {
            Some(k) => colour(k),
            None if u.state == UavState::Negotiating => palette::NEGOTIATING,
            None => surface.neutral,
        };
        if u.state == UavState::Disabled {
            c = palette::dim(c);
        }
        let scale = if u.leader { size * 1.35 } else { size };
        match u.attitude {
            None => g.uavs.push(Instance {
                position: p.into(),
                scale,
                color: with_alpha(c, 1.0),
            }),
            Some(q) => {
                // A quadrotor: a smaller hub, its X arms and four rotor rings in the body frame,
                // so its tilt and heading read at a glance (drawn at the UAV's drawn size, not
                // its true span).
                g.uavs.push(Instance {
                    position: p.into(),
                    scale: 0.45 * scale,
                    color: with_alpha(c, 1.0),
                });
                quad_frame(&mut g.lines, p, q.as_quat(), scale, with_alpha(c, 0.95));
            }
        }
        let foot = Vec3::new(p.x, p.y, 0.0);
        if drop_alpha > 0.0 {
            line(&mut g.lines, foot, p, with_alpha(c, drop_alpha));
            let s = size * 0.25;
            line(
                &mut g.lines,
                foot - Vec3::X * s,
                foot + Vec3::X * s,
                with_alpha(c, foot_alpha),
            );
            line(
                &mut g.lines,
                foot - Vec3::Y * s,
                foot + Vec3::Y * s,
                with_alpha(c, foot_alpha),
            );
        }
        if u.leader {
            circle(
                &mut g.lines,
                p,
                size * 0.9,
                24,
                with_alpha(surface.leader_ring, 1.0),
            );
        }
        if frame.selected == Some(u.id) {
            for k in [1.3, 1.4] {
                circle(
                    &mut g.lines,
                    p,
                    size * k,
                    32,
                    with_alpha(palette::SELECTED, 1.0),
                );
            }
        }
        if frame.options.sensing {
            // A sphere as the circle of its radius; a camera as the ground disc it sees from
            // where the UAV is (MODEL.md §2b), nothing when it sees no ground.
            let (r, segments) = match u.sensor {
                Sensor::Sphere { radius_m } => (radius_m, 32),
                cone @ Sensor::Cone { .. } => (cone.footprint_m(u.position.z), 48),
            };
            if r > 0.0 {
                circle(&mut g.lines, foot, r as f32, segments, with_alpha(c, 0.45));
            }
        }
    }
}

/// Trails through the UAVs' positions in earlier frames, fading with age.
fn trails(
    g: &mut Geometry,
    frame: &Frame<'_>,
    surface: &palette::Surface,
    colour: &dyn Fn(TaskId) -> [f32; 3],
) {
    let start = frame
        .history
        .len()
        .saturating_sub(frame.options.trail_frames);
    let hist = &frame.history[start..];
    for u in &frame.scene.uavs {
        let c = u.coalition.map_or(surface.neutral, colour);
        let mut prev: Option<Vec3> = None;
        let n = hist.len() + 1;
        let points = hist
            .iter()
            .filter_map(|s| s.uav(u.id).map(|x| v3(x.position)))
            .chain(std::iter::once(v3(u.position)));
        for (i, p) in points.enumerate() {
            if let Some(q) = prev {
                let a = 0.15 + 0.7 * (i as f32 / n as f32);
                line(&mut g.lines, q, p, with_alpha(c, a));
            }
            prev = Some(p);
        }
    }
}

/// Beam links target → member and member → base (ribbons facing the camera), wider and brighter
/// with the relay's power; `target_top` maps a target's position to where its beams start. A
/// link an obstacle blocks where the UAV is now (MODEL.md §8b) is drawn dashed.
fn beams(
    g: &mut Geometry,
    frame: &Frame<'_>,
    size: f32,
    target_top: impl Fn(DVec3) -> Vec3,
    base_top: Vec3,
    obstacles: Option<&crate::physics::Obstacles>,
) {
    let scene = frame.scene;
    let eye = frame.camera.eye();
    let p_max = scene
        .coalitions
        .iter()
        .map(|c| c.max_power_w())
        .fold(0.0, f64::max)
        .max(1e-12);
    for c in &scene.coalitions {
        let Some(t) = scene.target(c.task) else {
            continue;
        };
        let tp = target_top(t.position);
        let col = palette::beam(c.colour);
        for (m, &pw) in c.members.iter().zip(&c.relay_power_w) {
            let Some(u) = scene.uav(*m) else { continue };
            let f = (pw / p_max).clamp(0.0, 1.0) as f32;
            let width = size * (0.04 + 0.16 * f);
            let color = with_alpha(col, 0.20 + 0.70 * f);
            let up = v3(u.position);
            let clear = |a: DVec3, b: DVec3| obstacles.is_none_or(|o| o.line_of_sight(a, b));
            for (a, b, los) in [
                (tp, up, clear(t.position, u.position)),
                (up, base_top, clear(u.position, scene.base)),
            ] {
                if los {
                    ribbon(&mut g.beams, a, b, eye, width, color);
                } else {
                    for (p, q) in super::buildings::dashes(a, b) {
                        ribbon(&mut g.beams, p, q, eye, width, color);
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::{Camera, CameraPreset, DrawOptions, Framing};

    #[test]
    fn grid_steps_are_nice() {
        assert_eq!(grid_step(500.0), 100.0);
        assert_eq!(grid_step(1200.0), 500.0);
        assert_eq!(grid_step(40.0), 10.0);
    }

    #[test]
    fn beams_come_two_per_member() {
        let s = Scene::synthetic_swarm(100);
        let f = Frame {
            scene: &s,
            history: &[],
            camera: Camera::preset(CameraPreset::default(), Framing::Field, &s, 1.0),
            options: DrawOptions::default(),
            selected: None,
            caption: None,
        };
        let g = build(&f);
        let members: usize = s.coalitions.iter().map(|c| c.members.len()).sum();
        assert_eq!(g.beams.len(), members * 2 * 6);
        assert_eq!(g.uavs.len(), 100);
        assert_eq!(g.targets.len(), s.targets.len());
    }

    #[test]
    fn a_tilted_quadrotor_is_drawn_tilted_and_a_point_uav_as_before() {
        let mut scene = Scene::synthetic_swarm(4);
        let frame = |s: &Scene| {
            build(&Frame {
                scene: s,
                history: &[],
                camera: Camera::preset(CameraPreset::default(), Framing::Field, s, 1.0),
                options: DrawOptions::default(),
                selected: None,
                caption: None,
            })
        };
        let before = frame(&scene);
        let q = glam::DQuat::from_rotation_x(30f64.to_radians());
        scene.uavs[0].attitude = Some(q);
        let after = frame(&scene);
        // Four arms and four 12-segment rings: 52 more lines, the hub smaller.
        assert_eq!(after.lines.len(), before.lines.len() + 2 * 52);
        assert!(after.uavs[0].scale < before.uavs[0].scale);
        let p = scene.uavs[0].position.as_vec3();
        let dz = after
            .lines
            .iter()
            .map(|v| (Vec3::from(v.position) - p).z.abs())
            .fold(0.0f32, f32::max);
        // Rolled 30°: the frame rises and falls by sin 30° of its extent, far from flat.
        assert!(dz > 0.2 * uav_size_m(&scene), "{dz}");
    }

    #[test]
    fn a_close_view_draws_uavs_smaller_than_the_whole_field_does() {
        let s = Scene::synthetic_swarm(1000);
        let field = Camera::preset(CameraPreset::default(), Framing::Field, &s, 16.0 / 9.0);
        let task = s.coalitions[0].task;
        let close = Camera::preset(
            CameraPreset::Follow { task },
            Framing::Field,
            &s,
            16.0 / 9.0,
        );
        assert!(close.half_height_m() < 0.3 * field.half_height_m());
        // The whole field keeps the field's rule; the close view shrinks glyphs in proportion to
        // what it sees, so the UAVs' size on screen does not grow as the view closes in.
        assert_eq!(drawn_uav_size_m(&s, &field), uav_size_m(&s));
        let near = drawn_uav_size_m(&s, &close);
        assert!(near < 0.5 * uav_size_m(&s), "{near} vs {}", uav_size_m(&s));
        let at = |camera: Camera| {
            build(&Frame {
                scene: &s,
                history: &[],
                camera,
                options: DrawOptions::default(),
                selected: None,
                caption: None,
            })
        };
        let (whole, zoomed) = (at(field), at(close));
        let i = s.uavs.iter().position(|u| !u.leader).expect("a follower");
        assert!(zoomed.uavs[i].scale < 0.5 * whole.uavs[i].scale);
        let k = uav_enlargement(&s, near).expect("a hull radius");
        assert!(k < uav_enlargement(&s, uav_size_m(&s)).expect("a hull radius"));
    }
}
