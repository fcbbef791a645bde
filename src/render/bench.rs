//! `covey render --bench`: frames per second of offscreen rendering including readback, for the
//! paper scenario and synthetic swarms. It prints figures; nothing asserts on them (STYLE.md).

use super::{
    Camera, CameraPreset, DrawOptions, Frame, Framing, Gpu, Offscreen, RenderError, Renderer,
};
use crate::scene::Scene;
use std::time::Instant;

/// One benchmark case's result.
#[derive(Clone, Debug, PartialEq)]
pub struct BenchRow {
    /// What was drawn.
    pub name: String,
    /// UAVs in the scene.
    pub uavs: usize,
    /// Beam links drawn (two per coalition member).
    pub beams: usize,
    /// Frames timed (after one warm-up frame).
    pub frames: u32,
    /// Mean seconds per frame, geometry + draw + readback.
    pub secs_per_frame: f64,
}

impl BenchRow {
    /// Frames per second.
    pub fn fps(&self) -> f64 {
        1.0 / self.secs_per_frame
    }
}

/// Times `frames` renders of `scene` at `size` (camera orbiting a little each frame so nothing is
/// cached), after one warm-up frame.
pub fn time_scene(
    gpu: &Gpu,
    renderer: &mut Renderer,
    target: &Offscreen,
    name: &str,
    scene: &Scene,
    frames: u32,
) -> Result<BenchRow, RenderError> {
    let size = target.size();
    let aspect = size[0] as f32 / size[1] as f32;
    let base = Camera::preset(CameraPreset::default(), Framing::Field, scene, aspect);
    let frame = |i: u32| {
        let mut camera = base;
        camera.orbit(0.01 * i as f32, 0.0);
        Frame {
            scene,
            history: &[],
            camera,
            options: DrawOptions::default(),
            selected: None,
            caption: None,
        }
    };
    super::render_rgba(gpu, renderer, target, &frame(0))?;
    let t0 = Instant::now();
    for i in 1..=frames {
        let px = super::render_rgba(gpu, renderer, target, &frame(i))?;
        std::hint::black_box(px);
    }
    let secs = t0.elapsed().as_secs_f64() / frames.max(1) as f64;
    Ok(BenchRow {
        name: name.into(),
        uavs: scene.uavs.len(),
        beams: 2 * scene
            .coalitions
            .iter()
            .map(|c| c.members.len())
            .sum::<usize>(),
        frames,
        secs_per_frame: secs,
    })
}
