//! `covey view`: a winit window playing a [`SceneSource`] with the renderer and egui panels.
//!
//! Every frame is drawn offscreen by the same [`Renderer`] path as the PNGs (3-D pass, then egui:
//! labels on the background layer and the panels), then copied to the surface; so
//! `--screenshot` reads back exactly what the window shows. Frames are pulled from the source as
//! playback needs them, so a live simulation can feed it; only the newest frames are kept
//! ([`kept_frames`]: memory is bounded by what is drawn, not by how far the source has run), and
//! the time slider ranges over those.
//!
//! Controls: left drag orbits, right (or middle) drag pans, the wheel zooms, a click selects the
//! UAV under the pointer.
//!
//! `player.rs` holds the playback state, `panels.rs` draws the egui panels, `blit.rs` copies the
//! frame to the surface. The simulation modules never depend on this one.

mod blit;
mod charts;
mod panels;
mod player;

use crate::render::{
    self, labels, CameraPreset, DrawOptions, Gpu, Offscreen, RenderError, Renderer, SurfaceError,
};
use crate::scene::{SceneSource, SourceError};
use blit::Blit;
use panels::{hover, panels, toggles, UiAction};
use player::Player;
pub use player::{kept_frames, KEPT_EVENTS, KEPT_ITEMS, MAX_KEPT_FRAMES};
use std::path::PathBuf;
use std::sync::Arc;
use winit::application::ApplicationHandler;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, EventLoop};
use winit::window::{Window, WindowId};

/// What `covey view` was asked for.
pub struct ViewConfig {
    /// The window's title (the scenario's name and what it shows).
    pub title: String,
    /// What the scenario shows, in the panel (a screenshot has no title bar).
    pub about: String,
    /// Where the frames come from.
    pub source: Box<dyn SceneSource>,
    /// Initial inner size, pixels.
    pub size: [u32; 2],
    /// The initial camera.
    pub camera: CameraPreset,
    /// What to draw (the panel's toggles start here).
    pub options: DrawOptions,
    /// Start at this time instead of the first frame (paused).
    pub start_time_s: Option<f64>,
    /// Capture to this PNG after this many frames, then exit. It plays (from `start_time_s`,
    /// else the start) on a fixed clock, [`SCREENSHOT_FRAME_S`] × the speed per frame, so the
    /// same arguments give the same picture.
    pub screenshot: Option<(PathBuf, u32)>,
}

/// The playback clock's step per frame when taking a screenshot, wall seconds: a 60 Hz display.
pub const SCREENSHOT_FRAME_S: f64 = 1.0 / 60.0;

/// Why the window failed.
#[derive(Debug, thiserror::Error)]
pub enum WindowError {
    /// No display, or the event loop failed.
    #[error("window event loop: {0} (is a display available? set DISPLAY or run under xvfb-run)")]
    EventLoop(#[from] winit::error::EventLoopError),
    /// The window could not be created.
    #[error("creating the window: {0}")]
    Os(String),
    /// Rendering failed.
    #[error(transparent)]
    Render(#[from] RenderError),
    /// The scene source failed.
    #[error(transparent)]
    Source(#[from] SourceError),
}

/// Opens the window and plays `cfg.source` until the window is closed (or the screenshot taken).
pub fn run(cfg: ViewConfig) -> Result<(), WindowError> {
    let event_loop = EventLoop::new()?;
    let mut app = App {
        cfg: Some(cfg),
        state: None,
        error: None,
    };
    event_loop.run_app(&mut app)?;
    match app.error {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

struct App {
    cfg: Option<ViewConfig>,
    state: Option<State>,
    error: Option<WindowError>,
}

struct State {
    window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    gpu: Gpu,
    renderer: Renderer,
    offscreen: Offscreen,
    blit: Blit,
    egui: egui_winit::State,
    ctx: egui::Context,
    player: Player,
    drag: Option<(MouseButton, egui::Pos2)>,
    pointer: egui::Pos2,
    press: Option<egui::Pos2>,
    last: std::time::Instant,
}

impl ApplicationHandler for App {
    fn resumed(&mut self, el: &ActiveEventLoop) {
        if self.state.is_some() {
            return;
        }
        let Some(cfg) = self.cfg.take() else { return };
        match State::new(el, cfg) {
            Ok(s) => {
                s.window.request_redraw();
                self.state = Some(s);
            }
            Err(e) => {
                self.error = Some(e);
                el.exit();
            }
        }
    }

    fn window_event(&mut self, el: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(s) = self.state.as_mut() else { return };
        let response = s.egui.on_window_event(&s.window, &event);
        match event {
            WindowEvent::CloseRequested => el.exit(),
            WindowEvent::Resized(size) => s.resize([size.width, size.height]),
            WindowEvent::RedrawRequested => match s.redraw() {
                Ok(true) => el.exit(),
                Ok(false) => s.window.request_redraw(),
                Err(e) => {
                    self.error = Some(e);
                    el.exit();
                }
            },
            WindowEvent::CursorMoved { position, .. } => {
                let ppp = s.window.scale_factor() as f32;
                let p = egui::pos2(position.x as f32 / ppp, position.y as f32 / ppp);
                if let Some((button, from)) = s.drag {
                    let size = s.window.inner_size();
                    let h = size.height as f32 / ppp;
                    let d = p - from;
                    match button {
                        MouseButton::Left => s.player.camera.orbit(-d.x * 0.008, d.y * 0.008),
                        _ => s.player.camera.pan(d.x / h.max(1.0), d.y / h.max(1.0)),
                    }
                    s.drag = Some((button, p));
                }
                s.pointer = p;
            }
            WindowEvent::MouseInput { state, button, .. } => match state {
                ElementState::Pressed if !response.consumed && !s.ctx.is_pointer_over_egui() => {
                    s.drag = Some((button, s.pointer));
                    s.press = (button == MouseButton::Left).then_some(s.pointer);
                }
                ElementState::Released => {
                    if let Some(p) = s.press.take() {
                        if p.distance(s.pointer) < 4.0 {
                            s.pick(p);
                        }
                    }
                    s.drag = None;
                }
                _ => {}
            },
            WindowEvent::MouseWheel { delta, .. } if !s.ctx.is_pointer_over_egui() => {
                let lines = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y,
                    MouseScrollDelta::PixelDelta(p) => p.y as f32 / 40.0,
                };
                s.player.camera.zoom(1.1f32.powf(lines));
            }
            _ => {}
        }
    }
}

impl State {
    fn new(el: &ActiveEventLoop, cfg: ViewConfig) -> Result<State, WindowError> {
        let attrs = Window::default_attributes()
            .with_title(cfg.title.clone())
            .with_inner_size(winit::dpi::PhysicalSize::new(cfg.size[0], cfg.size[1]));
        let window = Arc::new(
            el.create_window(attrs)
                .map_err(|e| WindowError::Os(e.to_string()))?,
        );
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle());
        let surface = instance
            .create_surface(window.clone())
            .map_err(|e| RenderError::Surface(e.into()))?;
        let gpu = Gpu::from_instance(instance, Some(&surface))?;
        let caps = surface.get_capabilities(&gpu.adapter);
        // Colours are gamma-space: prefer a non-sRGB surface format.
        let format = caps
            .formats
            .iter()
            .copied()
            .find(|f| !f.is_srgb())
            .or_else(|| caps.formats.first().copied())
            .ok_or(RenderError::Surface(SurfaceError::NoFormat))?;
        let size = window.inner_size();
        let mut config = surface
            .get_default_config(&gpu.adapter, size.width.max(1), size.height.max(1))
            .ok_or(RenderError::Surface(SurfaceError::CannotPresent))?;
        config.format = format;
        config.present_mode = wgpu::PresentMode::AutoVsync;
        surface.configure(&gpu.device, &config);
        let renderer = Renderer::new(&gpu, render::COLOR_FORMAT);
        let offscreen = Offscreen::new(&gpu, [config.width, config.height]);
        let blit = Blit::new(&gpu, format, &offscreen);
        let ctx = egui::Context::default();
        ctx.set_fonts(render::egui_fonts());
        let egui = egui_winit::State::new(
            ctx.clone(),
            egui::ViewportId::ROOT,
            &window,
            Some(window.scale_factor() as f32),
            None,
            Some(gpu.max_texture_side() as usize),
        );
        let screenshot = cfg.screenshot;
        let mut player = Player::new(cfg.source, cfg.options, cfg.camera);
        // A screenshot plays (on the fixed clock); a window opened at --at starts paused there.
        player.playing = screenshot.is_some() || cfg.start_time_s.is_none();
        player.screenshot = screenshot;
        player.about = cfg.about;
        let start = cfg.start_time_s.unwrap_or(f64::NEG_INFINITY);
        player.produce_until(start, usize::MAX)?;
        player.time_s = match player.timeline.index_at(start) {
            Some(i) => player.timeline.frames[i].time_s,
            None => 0.0,
        };
        Ok(State {
            window,
            surface,
            config,
            gpu,
            renderer,
            offscreen,
            blit,
            egui,
            ctx,
            player,
            drag: None,
            pointer: egui::Pos2::ZERO,
            press: None,
            last: std::time::Instant::now(),
        })
    }

    fn resize(&mut self, size: [u32; 2]) {
        if size[0] == 0 || size[1] == 0 {
            return;
        }
        self.config.width = size[0];
        self.config.height = size[1];
        self.surface.configure(&self.gpu.device, &self.config);
        self.offscreen = Offscreen::new(&self.gpu, size);
        self.blit.rebind(&self.gpu, &self.offscreen);
    }

    /// Selects the UAV drawn nearest to `p` (points), within 14 points, in the 3-D view.
    fn pick(&mut self, p: egui::Pos2) {
        let Some(i) = self.player.index() else { return };
        if self.player.view.contains(p) {
            self.player.selected = self.player.uav_at(i, p);
        }
    }

    /// Draws one frame; `Ok(true)` when the screenshot was taken and the window should close.
    fn redraw(&mut self) -> Result<bool, WindowError> {
        let now = std::time::Instant::now();
        let dt = match self.player.screenshot {
            Some(_) => SCREENSHOT_FRAME_S,
            None => now.duration_since(self.last).as_secs_f64().min(0.25),
        };
        self.last = now;
        self.player.advance(dt)?;
        let size = [self.config.width, self.config.height];
        let Some(idx) = self.player.index() else {
            // Nothing produced yet: just clear.
            return Ok(false);
        };
        let ctx = self.ctx.clone();
        let output = self.run_ui(&ctx, idx)?;
        self.draw(idx, size, &ctx, output);
        self.player.frames_drawn += 1;
        self.screenshot(size)
    }

    /// Runs egui for frame `idx`: the panels, then the labels over the 3-D view in the area they
    /// leave (the camera placed for that area); applies what the panels asked for and returns
    /// egui's output to draw.
    fn run_ui(&mut self, ctx: &egui::Context, idx: usize) -> Result<egui::FullOutput, WindowError> {
        let input = self.egui.take_egui_input(&self.window);
        let mut action = UiAction::default();
        let p = &mut self.player;
        let output = ctx.run_ui(input, |ui| {
            panels(ui, p, idx, &mut action);
            // The 3-D view fills what the panels leave (less the legend's column when it is
            // shown); its labels are clipped to it.
            let area = ui.available_rect_before_wrap();
            let (view, _) = crate::render::legend::split(area, &p.options);
            p.view = view;
            p.place_camera(idx, view.width() / view.height().max(1.0));
            let painter = ui.ctx().layer_painter(egui::LayerId::background());
            labels::paint(&painter, &p.frame(idx), area);
            toggles(ui, p, view);
            hover(ui, p, idx);
        });
        self.egui
            .handle_platform_output(&self.window, output.platform_output.clone());
        if action.step {
            self.player.step_forward()?;
        }
        if action.reset_camera {
            self.player.camera_placed = false;
        }
        Ok(output)
    }

    /// Draws frame `idx` and egui's `output` offscreen, then copies it to the surface.
    fn draw(&mut self, idx: usize, size: [u32; 2], ctx: &egui::Context, output: egui::FullOutput) {
        let ppp = ctx.pixels_per_point();
        let v = self.player.view;
        let viewport = [
            v.min.x * ppp,
            v.min.y * ppp,
            v.width() * ppp,
            v.height() * ppp,
        ];
        self.renderer
            .prepare_in(&self.gpu, &self.player.frame(idx), size, Some(viewport));
        let mut encoder = self
            .gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("view"),
            });
        self.renderer.draw_scene(&mut encoder, &self.offscreen.view);
        self.renderer.draw_egui(
            &self.gpu,
            &mut encoder,
            &self.offscreen.view,
            size,
            ctx,
            output,
        );
        let surface_texture = match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t)
            | wgpu::CurrentSurfaceTexture::Suboptimal(t) => Some(t),
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                self.surface.configure(&self.gpu.device, &self.config);
                None
            }
            _ => None,
        };
        if let Some(t) = &surface_texture {
            let view = t.texture.create_view(&Default::default());
            self.blit.draw(&mut encoder, &view);
        }
        self.gpu.queue.submit([encoder.finish()]);
        if let Some(t) = surface_texture {
            self.window.pre_present_notify();
            self.gpu.queue.present(t);
        }
    }

    /// Writes the screenshot once its frame count is reached: `Ok(true)` when it was written.
    fn screenshot(&self, size: [u32; 2]) -> Result<bool, WindowError> {
        let Some((path, n)) = &self.player.screenshot else {
            return Ok(false);
        };
        if self.player.frames_drawn < *n {
            return Ok(false);
        }
        let px = self.offscreen.read(&self.gpu)?;
        render::write_png(path, size, &px)?;
        println!(
            "wrote {} ({}x{}) after {} frames on {}",
            path.display(),
            size[0],
            size[1],
            n,
            self.gpu.adapter_summary()
        );
        Ok(true)
    }
}
