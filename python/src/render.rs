//! `covey.render` and the env's `render_mode="rgb_array"`: a scene drawn offscreen with wgpu, as
//! RGBA8 bytes. Without the `render` feature both raise a `CoveyError` saying how to build it.

use pyo3::prelude::*;

/// How to get a build that draws.
#[cfg_attr(feature = "render", allow(dead_code))]
const NO_RENDER: &str = "drawing needs the package built with its `render` feature: \
     MATURIN_PEP517_ARGS=\"--features render\" pip install ./python";

/// Flies `scenario` to `at` seconds and draws that moment at `width × height` from `camera`
/// (`orbit`, `orbit:DEGREES`, `top`, `follow:K`): `(rgba bytes, width, height)`.
#[pyfunction]
#[pyo3(signature = (scenario, at, width = 960, height = 540, method = None, camera = "orbit"))]
pub fn render_rgba<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyAny>,
    at: f64,
    width: u32,
    height: u32,
    method: Option<String>,
    camera: &str,
) -> PyResult<(Bound<'py, pyo3::types::PyBytes>, u32, u32)> {
    imp::render(py, scenario, at, width, height, method, camera)
}

/// `scene` drawn at `width × height` from the orbit camera, framed on what is in it.
pub fn scene_rgba<'py>(
    py: Python<'py>,
    scene: covey::scene::Scene,
    width: u32,
    height: u32,
) -> PyResult<(Bound<'py, pyo3::types::PyBytes>, u32, u32)> {
    imp::scene(py, scene, width, height)
}

#[cfg(feature = "render")]
mod imp {
    use crate::errors::{bad_argument, CoveyError};
    use crate::run::method_named;
    use crate::scenario::scenario_of;
    use covey::mission::{MissionScenes, RunOptions};
    use covey::render::{CameraPreset, DrawOptions, Framing, Gpu, Headless};
    use covey::scene::{FrameSchedule, Scene, SceneSource, When};
    use pyo3::prelude::*;
    use pyo3::types::PyBytes;

    /// A headless target of `width × height` (checked against the adapter's limit).
    fn target(width: u32, height: u32) -> Result<Headless, String> {
        let gpu = Gpu::headless().map_err(|e| e.to_string())?;
        let size = covey::render::parse_size(&format!("{width}x{height}"), gpu.max_texture_side())
            .map_err(|e| e.to_string())?;
        Ok(Headless::new(gpu, size))
    }

    fn checked_size(width: u32, height: u32) -> PyResult<[u32; 2]> {
        covey::render::parse_size(&format!("{width}x{height}"), 8192)
            .map_err(|e| bad_argument("size", e.to_string()))
    }

    pub fn scene<'py>(
        py: Python<'py>,
        scene: Scene,
        width: u32,
        height: u32,
    ) -> PyResult<(Bound<'py, PyBytes>, u32, u32)> {
        let size = checked_size(width, height)?;
        let px = py.detach(|| -> Result<Vec<u8>, String> {
            target(size[0], size[1])?
                .rgba(
                    &scene,
                    &[],
                    (CameraPreset::default(), Framing::Action),
                    DrawOptions::default(),
                    None,
                )
                .map_err(|e| e.to_string())
        });
        let px = px.map_err(CoveyError::new_err)?;
        Ok((PyBytes::new(py, &px), size[0], size[1]))
    }

    pub fn render<'py>(
        py: Python<'py>,
        scenario: &Bound<'py, PyAny>,
        at: f64,
        width: u32,
        height: u32,
        method: Option<String>,
        camera: &str,
    ) -> PyResult<(Bound<'py, PyBytes>, u32, u32)> {
        let s = scenario_of(scenario)?;
        if !(at.is_finite() && at >= 0.0) {
            return Err(bad_argument(
                "at",
                format!("expected a time ≥ 0 seconds, got {at}"),
            ));
        }
        let preset: CameraPreset = camera
            .parse()
            .map_err(|e: covey::render::BadPreset| bad_argument("camera", e.to_string()))?;
        let overrides = covey::scenario::Overrides {
            method: method.as_deref().map(method_named).transpose()?,
            ..Default::default()
        };
        let s = covey::runs::Request::new(s, &overrides)
            .map_err(crate::run::request_error)?
            .scenario()
            .clone();
        let size = checked_size(width, height)?;
        let until = at.max(s.physics().dt_s);
        covey::scenario::limits::check_run_length(until, s.physics().dt_s)
            .map_err(|e| bad_argument("at", e))?;
        let px = py.detach(|| -> Result<Vec<u8>, String> {
            let mut src = MissionScenes::new(&s, RunOptions::default(), 0.5, until);
            let draw = DrawOptions::default();
            let mut schedule = FrameSchedule::new(When::At(at), draw.trail_frames + 1);
            let mut out = target(size[0], size[1])?;
            loop {
                let next = src.next_step().map_err(|e| e.to_string())?.map(|s| s.scene);
                let end = next.is_none();
                let due = schedule.feed(next).map_err(|e| e.to_string())?;
                if !due.numbers.is_empty() {
                    let (scene, history) = due.frames.split_last().expect("a frame to draw");
                    return out
                        .rgba(scene, history, (preset, Framing::Action), draw, None)
                        .map_err(|e| e.to_string());
                }
                if end {
                    return Err(format!("the mission ended before t = {at} s"));
                }
            }
        });
        let px = px.map_err(CoveyError::new_err)?;
        Ok((PyBytes::new(py, &px), size[0], size[1]))
    }
}

#[cfg(not(feature = "render"))]
mod imp {
    use pyo3::prelude::*;
    use pyo3::types::PyBytes;

    pub fn scene<'py>(
        _py: Python<'py>,
        _scene: covey::scene::Scene,
        _width: u32,
        _height: u32,
    ) -> PyResult<(Bound<'py, PyBytes>, u32, u32)> {
        Err(crate::CoveyError::new_err(super::NO_RENDER))
    }

    pub fn render<'py>(
        _py: Python<'py>,
        _scenario: &Bound<'py, PyAny>,
        _at: f64,
        _width: u32,
        _height: u32,
        _method: Option<String>,
        _camera: &str,
    ) -> PyResult<(Bound<'py, PyBytes>, u32, u32)> {
        Err(crate::CoveyError::new_err(super::NO_RENDER))
    }
}
