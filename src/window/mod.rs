//! `covey view`: a winit window playing a [`SceneSource`] with the renderer and egui panels.
//!
//! Every frame is drawn offscreen by the same [`Renderer`] path as the PNGs (3-D pass, then egui:
//! labels on the background layer and the panels), then copied to the surface; so
//! `--screenshot` reads back exactly what the window shows. Frames are pulled from the source as
//! playback needs them, so a live simulation can feed it; the time slider ranges over the frames
//! produced so far.
//!
//! Controls: left drag orbits, right (or middle) drag pans, the wheel zooms, a click selects the
//! UAV under the pointer.

use crate::model::UavId;
use crate::render::{
    self, labels, palette, Camera, CameraPreset, DrawOptions, Frame, Gpu, Offscreen, RenderError,
    Renderer,
};
use crate::scene::{Scene, SceneSource, SourceError, Timeline};
use std::path::PathBuf;
use std::sync::Arc;
use winit::application::ApplicationHandler;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, EventLoop};
use winit::window::{Window, WindowId};

/// What `covey view` was asked for.
pub struct ViewConfig {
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
    /// Capture to this PNG after this many frames, then exit (starts paused, for scripted checks).
    pub screenshot: Option<(PathBuf, u32)>,
}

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

/// Playback and UI state.
struct Player {
    source: Box<dyn SceneSource>,
    exhausted: bool,
    timeline: Timeline,
    time_s: f64,
    playing: bool,
    speed: f64,
    options: DrawOptions,
    camera: Camera,
    preset: CameraPreset,
    camera_placed: bool,
    selected: Option<UavId>,
    screenshot: Option<(PathBuf, u32)>,
    frames_drawn: u32,
}

impl Player {
    /// Pulls steps until a frame at or after `time_s` exists (at most `budget` steps).
    fn produce_until(&mut self, time_s: f64, budget: usize) -> Result<(), SourceError> {
        for _ in 0..budget {
            if self.exhausted
                || self
                    .timeline
                    .frames
                    .last()
                    .is_some_and(|f| f.time_s >= time_s - 1e-9)
            {
                break;
            }
            match self.source.next_step()? {
                Some(s) => self.timeline.push(s),
                None => self.exhausted = true,
            }
        }
        Ok(())
    }

    fn index(&self) -> Option<usize> {
        self.timeline.index_at(self.time_s)
    }

    fn step_forward(&mut self) -> Result<(), SourceError> {
        let i = self.index().map_or(0, |i| i + 1);
        if i >= self.timeline.frames.len() && !self.exhausted {
            self.produce_until(f64::INFINITY, 1)?;
        }
        if let Some(f) = self.timeline.frames.get(i) {
            self.time_s = f.time_s;
        }
        Ok(())
    }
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
            .with_title("covey view")
            .with_inner_size(winit::dpi::PhysicalSize::new(cfg.size[0], cfg.size[1]));
        let window = Arc::new(
            el.create_window(attrs)
                .map_err(|e| WindowError::Os(e.to_string()))?,
        );
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle());
        let surface = instance
            .create_surface(window.clone())
            .map_err(|e| RenderError::Surface(e.to_string()))?;
        let gpu = Gpu::from_instance(instance, Some(&surface))?;
        let caps = surface.get_capabilities(&gpu.adapter);
        // Colours are gamma-space: prefer a non-sRGB surface format.
        let format = caps
            .formats
            .iter()
            .copied()
            .find(|f| !f.is_srgb())
            .or_else(|| caps.formats.first().copied())
            .ok_or_else(|| RenderError::Surface("the surface supports no format".into()))?;
        let size = window.inner_size();
        let mut config = surface
            .get_default_config(&gpu.adapter, size.width.max(1), size.height.max(1))
            .ok_or_else(|| RenderError::Surface("the adapter cannot present to it".into()))?;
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
        let mut player = Player {
            source: cfg.source,
            exhausted: false,
            timeline: Timeline::default(),
            time_s: 0.0,
            playing: screenshot.is_none() && cfg.start_time_s.is_none(),
            speed: 1.0,
            options: cfg.options,
            camera: Camera::preset(CameraPreset::default(), &Scene::synthetic_swarm(1), 1.0),
            preset: cfg.camera,
            camera_placed: false,
            selected: None,
            screenshot,
            frames_drawn: 0,
        };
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

    /// Selects the UAV drawn nearest to `p` (points), within 14 points.
    fn pick(&mut self, p: egui::Pos2) {
        let Some(i) = self.player.index() else { return };
        let scene = &self.player.timeline.frames[i];
        let ppp = self.window.scale_factor() as f32;
        let size = [
            self.config.width as f32 / ppp,
            self.config.height as f32 / ppp,
        ];
        let m = self
            .player
            .camera
            .clip_from_world(size[0] / size[1].max(1.0));
        self.player.selected = scene
            .uavs
            .iter()
            .filter_map(|u| {
                labels::project(m, u.position.as_vec3(), size).map(|q| (u.id, q.distance(p)))
            })
            .filter(|(_, d)| *d < 14.0)
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(id, _)| id);
    }

    /// Draws one frame; `Ok(true)` when the screenshot was taken and the window should close.
    fn redraw(&mut self) -> Result<bool, WindowError> {
        let now = std::time::Instant::now();
        let dt = now.duration_since(self.last).as_secs_f64().min(0.25);
        self.last = now;
        let p = &mut self.player;
        if p.playing {
            p.time_s += dt * p.speed;
            p.produce_until(p.time_s, 4)?;
            if p.exhausted
                && p.timeline
                    .frames
                    .last()
                    .is_some_and(|f| p.time_s > f.time_s)
            {
                p.time_s = p.timeline.frames.last().map_or(0.0, |f| f.time_s);
                p.playing = false;
            }
        }
        let size = [self.config.width, self.config.height];
        let Some(idx) = self.player.index() else {
            // Nothing produced yet: just clear.
            return Ok(false);
        };
        if !self.player.camera_placed {
            let scene = &self.player.timeline.frames[idx];
            self.player.camera = Camera::preset(
                self.player.preset,
                scene,
                size[0] as f32 / size[1].max(1) as f32,
            );
            self.player.camera_placed = true;
        }
        let input = self.egui.take_egui_input(&self.window);
        let ctx = self.ctx.clone();
        let mut action = UiAction::default();
        let output = {
            let p = &mut self.player;
            ctx.run_ui(input, |ui| {
                // Labels first: panels painted after them on the same layer cover them.
                {
                    let scene = &p.timeline.frames[idx];
                    let frame = Frame {
                        scene,
                        history: &p.timeline.frames[..idx],
                        camera: p.camera,
                        options: p.options,
                        selected: p.selected,
                    };
                    let rect = ui.ctx().content_rect();
                    let painter = ui.ctx().layer_painter(egui::LayerId::background());
                    labels::paint(&painter, &frame, [rect.width(), rect.height()]);
                }
                panels(ui, p, idx, &mut action);
            })
        };
        self.egui
            .handle_platform_output(&self.window, output.platform_output.clone());
        if action.step {
            self.player.step_forward()?;
        }
        if action.reset_camera {
            self.player.camera_placed = false;
        }
        let p = &self.player;
        let scene = &p.timeline.frames[idx];
        let frame = Frame {
            scene,
            history: &p.timeline.frames[..idx],
            camera: p.camera,
            options: p.options,
            selected: p.selected,
        };
        self.renderer.prepare(&self.gpu, &frame, size);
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
            &ctx,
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
        self.player.frames_drawn += 1;
        if let Some((path, n)) = &self.player.screenshot {
            if self.player.frames_drawn >= *n {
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
                return Ok(true);
            }
        }
        Ok(false)
    }
}

/// What the panels asked for that needs more than `&mut Player`.
#[derive(Default)]
struct UiAction {
    step: bool,
    reset_camera: bool,
}

/// The egui panels: playback, toggles, the coalition table, credits, SNR, events, the selection.
fn panels(ui: &mut egui::Ui, p: &mut Player, idx: usize, action: &mut UiAction) {
    let first = p.timeline.frames.first().map_or(0.0, |f| f.time_s);
    let last = p.timeline.frames.last().map_or(0.0, |f| f.time_s);
    egui::Panel::left("controls")
        .resizable(false)
        .default_size(300.0)
        .show(ui, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| {
                ui.heading("covey");
                ui.horizontal(|ui| {
                    if ui
                        .button(if p.playing { "pause" } else { "play" })
                        .clicked()
                    {
                        p.playing = !p.playing;
                    }
                    if ui.button("step").clicked() {
                        p.playing = false;
                        action.step = true;
                    }
                    if ui.button("reset camera").clicked() {
                        action.reset_camera = true;
                    }
                });
                ui.add(
                    egui::Slider::new(&mut p.speed, 0.1..=20.0)
                        .logarithmic(true)
                        .text("speed ×"),
                );
                let mut t = p.time_s;
                let more = if p.exhausted { "" } else { " (producing…)" };
                if ui
                    .add(
                        egui::Slider::new(&mut t, first..=last.max(first))
                            .text(format!("t, s{more}")),
                    )
                    .changed()
                {
                    p.time_s = t;
                }
                ui.label(format!(
                    "frame {}/{} · t = {:.2} s",
                    idx + 1,
                    p.timeline.frames.len(),
                    p.timeline.frames[idx].time_s
                ));
                ui.separator();
                ui.label("draw");
                ui.horizontal_wrapped(|ui| {
                    ui.checkbox(&mut p.options.beams, "beams");
                    ui.checkbox(&mut p.options.sensing, "sensing radii");
                    ui.checkbox(&mut p.options.trails, "trails");
                    ui.checkbox(&mut p.options.grid, "grid");
                    ui.checkbox(&mut p.options.labels, "labels");
                    ui.checkbox(&mut p.options.id_labels, "ids");
                });
                ui.separator();
                let scene = &p.timeline.frames[idx];
                coalition_tables(ui, scene);
                ui.separator();
                ui.collapsing("credits over time", |ui| credit_chart(ui, &p.timeline, idx));
                if let Some(id) = p.selected {
                    ui.separator();
                    selection(ui, scene, id);
                }
            });
        });
    egui::Panel::bottom("events")
        .resizable(false)
        .default_size(120.0)
        .show(ui, |ui| {
            ui.label("event log");
            egui::ScrollArea::vertical()
                .stick_to_bottom(true)
                .show(ui, |ui| {
                    let now = p.timeline.frames[idx].time_s;
                    for (t, e) in p.timeline.events.iter().filter(|(t, _)| *t <= now + 1e-9) {
                        ui.monospace(format!("{t:>8.2}  {e}"));
                    }
                });
        });
}

/// Table 1 per coalition: per resource available vs required, ✓, ratio; E.F. and the relay SNR.
fn coalition_tables(ui: &mut egui::Ui, scene: &Scene) {
    ui.label(format!("coalitions ({})", scene.coalitions.len()));
    for c in scene.coalitions.iter().take(20) {
        let color = palette::egui(palette::coalition(c.task));
        ui.colored_label(color, c.label());
        egui::Grid::new(("table", c.task))
            .striped(true)
            .show(ui, |ui| {
                for h in ["resource", "available", "required", "covers", "ratio"] {
                    ui.label(h);
                }
                ui.end_row();
                for row in &c.table {
                    let name = scene
                        .resource_names
                        .get(row.resource)
                        .map_or("?", String::as_str);
                    ui.label(name);
                    ui.label(format!("{:.2}", row.available));
                    ui.label(format!("{:.2}", row.required));
                    ui.label(if row.covers { "✓" } else { "✗" });
                    ui.label(format!("{:.2}", row.ratio));
                    ui.end_row();
                }
            });
        let snr_db = 10.0 * c.snr.max(1e-12).log10();
        ui.label(format!(
            "E.F. = {:.2} · SNR = {:.3} ({snr_db:.1} dB) · max relay {:.2} W",
            c.efficiency_factor,
            c.snr,
            c.max_power_w()
        ));
    }
    if scene.coalitions.len() > 20 {
        ui.label(format!("… and {} more", scene.coalitions.len() - 20));
    }
}

/// Credits over time, one line per UAV (selfish ones dashed darker), up to frame `idx`.
fn credit_chart(ui: &mut egui::Ui, t: &Timeline, idx: usize) {
    let (rect, _) = ui.allocate_exact_size(
        egui::vec2(ui.available_width(), 140.0),
        egui::Sense::hover(),
    );
    let painter = ui.painter_at(rect);
    painter.rect_filled(rect, 2.0, egui::Color32::from_gray(20));
    let upto = t.frames.get(idx).map_or(0.0, |f| f.time_s);
    let hist: Vec<&(f64, Vec<(UavId, f64)>)> = t
        .credits
        .iter()
        .filter(|(time, _)| *time <= upto + 1e-9)
        .collect();
    let (Some(first), Some(last)) = (t.credits.first(), t.credits.last()) else {
        return;
    };
    let (t0, t1) = (first.0, last.0.max(first.0 + 1e-9));
    let c_max = t
        .credits
        .iter()
        .flat_map(|(_, v)| v.iter().map(|x| x.1))
        .fold(1e-9, f64::max);
    let to_screen = |time: f64, c: f64| {
        egui::pos2(
            rect.left() + 4.0 + (rect.width() - 8.0) * ((time - t0) / (t1 - t0)) as f32,
            rect.bottom() - 4.0 - (rect.height() - 8.0) * (c / c_max) as f32,
        )
    };
    let n_uavs = hist.first().map_or(0, |h| h.1.len());
    if n_uavs > 64 {
        ui.label("(more than 64 UAVs: chart omitted)");
        return;
    }
    let selfish: std::collections::BTreeSet<UavId> = t
        .frames
        .first()
        .map(|f| f.uavs.iter().filter(|u| u.selfish).map(|u| u.id).collect())
        .unwrap_or_default();
    for k in 0..n_uavs {
        let id = hist[0].1[k].0;
        let pts: Vec<egui::Pos2> = hist
            .iter()
            .filter_map(|(time, v)| v.get(k).map(|x| to_screen(*time, x.1)))
            .collect();
        let color = if selfish.contains(&id) {
            egui::Color32::from_rgb(230, 80, 80)
        } else {
            palette::egui(palette::coalition(id))
        };
        painter.add(egui::Shape::line(pts, egui::Stroke::new(1.5, color)));
    }
    ui.label(format!("0 … {c_max:.2} credit; red: selfish UAVs"));
}

/// The selected UAV: resources, credit, state, coalition.
fn selection(ui: &mut egui::Ui, scene: &Scene, id: UavId) {
    let Some(u) = scene.uav(id) else {
        ui.label(format!("U{id}: not in this frame"));
        return;
    };
    ui.label(format!(
        "U{} · {}{}",
        u.id,
        u.state.name(),
        if u.selfish { " · selfish" } else { "" }
    ));
    ui.label(format!("credit {:.3}", u.credit));
    let coalition = u.coalition.and_then(|k| scene.coalition(k));
    ui.label(match coalition {
        Some(c) => format!("{}{}", c.label(), if u.leader { " (leader)" } else { "" }),
        None => "no coalition".into(),
    });
    let res: Vec<String> = u
        .resources
        .iter()
        .enumerate()
        .map(|(j, r)| {
            let name = scene.resource_names.get(j).map_or("?", String::as_str);
            format!("{name} {r:.2}")
        })
        .collect();
    ui.label(format!("resources: {}", res.join(", ")));
    ui.label(format!(
        "position ({:.0}, {:.0}, {:.0}) m",
        u.position.x, u.position.y, u.position.z
    ));
}

/// The pass that copies the offscreen frame to the surface.
struct Blit {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    bind_group: wgpu::BindGroup,
}

impl Blit {
    fn new(gpu: &Gpu, format: wgpu::TextureFormat, src: &Offscreen) -> Blit {
        let device = &gpu.device;
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("blit"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Float { filterable: false },
                    view_dimension: wgpu::TextureViewDimension::D2,
                    multisampled: false,
                },
                count: None,
            }],
        });
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("blit.wgsl"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../../shaders/blit.wgsl").into()),
        });
        let pl = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("blit"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("blit"),
            layout: Some(&pl),
            vertex: wgpu::VertexState {
                module: &shader,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[],
            },
            primitive: Default::default(),
            depth_stencil: None,
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: &shader,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format,
                    blend: None,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
        let bind_group = Self::bind(gpu, &layout, src);
        Blit {
            pipeline,
            layout,
            bind_group,
        }
    }

    fn bind(gpu: &Gpu, layout: &wgpu::BindGroupLayout, src: &Offscreen) -> wgpu::BindGroup {
        gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("blit"),
            layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::TextureView(&src.view),
            }],
        })
    }

    fn rebind(&mut self, gpu: &Gpu, src: &Offscreen) {
        self.bind_group = Self::bind(gpu, &self.layout, src);
    }

    fn draw(&self, encoder: &mut wgpu::CommandEncoder, target: &wgpu::TextureView) {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("blit"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: target,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &self.bind_group, &[]);
        pass.draw(0..3, 0..1);
    }
}
