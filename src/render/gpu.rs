//! The wgpu side: the device ([`Gpu`]) and the [`Renderer`] with its pipelines and buffers.

use super::geometry::{self, FlatVertex, Geometry, Instance};
use super::mesh::{self, Mesh, MeshVertex};
use super::{labels, palette, Frame, RenderError};
use bytemuck::{Pod, Zeroable};
use wgpu::util::DeviceExt as _;

/// The colour format the renderer draws offscreen: gamma-space RGBA8, as egui's renderer expects.
pub const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// An adapter, its device and queue.
pub struct Gpu {
    /// The wgpu instance (the window creates its surface from it).
    pub instance: wgpu::Instance,
    /// The adapter in use.
    pub adapter: wgpu::Adapter,
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
}

impl Gpu {
    /// A device with no surface: any adapter, software (lavapipe) included.
    pub fn headless() -> Result<Gpu, RenderError> {
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle());
        Gpu::from_instance(instance, None)
    }

    /// A device on `instance` able to present to `surface`, if given.
    pub fn from_instance(
        instance: wgpu::Instance,
        surface: Option<&wgpu::Surface<'_>>,
    ) -> Result<Gpu, RenderError> {
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            force_fallback_adapter: false,
            compatible_surface: surface,
            apply_limit_buckets: false,
        }))
        .map_err(|source| RenderError::NoAdapter { source })?;
        let (device, queue) =
            pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
                label: Some("covey"),
                required_features: wgpu::Features::empty(),
                required_limits:
                    wgpu::Limits::downlevel_defaults().using_resolution(adapter.limits()),
                ..Default::default()
            }))?;
        Ok(Gpu {
            instance,
            adapter,
            device,
            queue,
        })
    }

    /// "name (backend, device type)" of the adapter.
    pub fn adapter_summary(&self) -> String {
        let i = self.adapter.get_info();
        format!("{} ({:?}, {:?})", i.name, i.backend, i.device_type)
    }

    /// The largest texture side the device allows.
    pub fn max_texture_side(&self) -> u32 {
        self.device.limits().max_texture_dimension_2d
    }
}

/// The uniform block shared by both shaders (`Globals` in `shaders/*.wgsl`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct Globals {
    view_proj: [[f32; 4]; 4],
    eye: [f32; 4],
    light: [f32; 4],
    params: [f32; 4],
    fog_color: [f32; 4],
}

struct GpuMesh {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    count: u32,
}

impl GpuMesh {
    fn new(device: &wgpu::Device, m: &Mesh, label: &str) -> Self {
        GpuMesh {
            vertices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: bytemuck::cast_slice(&m.vertices),
                usage: wgpu::BufferUsages::VERTEX,
            }),
            indices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: bytemuck::cast_slice(&m.indices),
                usage: wgpu::BufferUsages::INDEX,
            }),
            count: m.indices.len() as u32,
        }
    }
}

/// A vertex buffer that grows to fit what is written.
struct Growable {
    buffer: Option<wgpu::Buffer>,
    len: u32,
    label: &'static str,
}

impl Growable {
    fn new(label: &'static str) -> Self {
        Growable {
            buffer: None,
            len: 0,
            label,
        }
    }

    fn write<T: Pod>(&mut self, gpu: &Gpu, data: &[T]) {
        self.len = data.len() as u32;
        let bytes: &[u8] = bytemuck::cast_slice(data);
        if bytes.is_empty() {
            return;
        }
        let need = bytes.len() as u64;
        if self.buffer.as_ref().is_none_or(|b| b.size() < need) {
            self.buffer = Some(gpu.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(self.label),
                size: need.next_power_of_two().max(1024),
                usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }));
        }
        if let Some(b) = &self.buffer {
            gpu.queue.write_buffer(b, 0, bytes);
        }
    }

    fn slice(&self) -> Option<wgpu::BufferSlice<'_>> {
        (self.len > 0).then(|| self.buffer.as_ref().map(|b| b.slice(..)))?
    }
}

/// Pipelines, meshes and per-frame buffers; draws [`Frame`]s into texture views of one format.
pub struct Renderer {
    format: wgpu::TextureFormat,
    pipelines: Pipelines,
    globals: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    uav_mesh: GpuMesh,
    target_mesh: GpuMesh,
    base_mesh: GpuMesh,
    instances: Growable,
    counts: [u32; 3],
    lines: Growable,
    ground: Growable,
    beams: Growable,
    depth: Option<(wgpu::Texture, wgpu::TextureView)>,
    /// Where in the target the 3-D view goes, `[x, y, width, height]` pixels (`None`: all of it).
    viewport: Option<[f32; 4]>,
    /// The clear colour of the frame prepared (its theme's background).
    clear: [f32; 3],
    /// egui's renderer for the labels (and the window's panels).
    pub egui: egui_wgpu::Renderer,
    label_ctx: egui::Context,
}

/// The four pipelines, one per kind of draw list.
struct Pipelines {
    mesh: wgpu::RenderPipeline,
    line: wgpu::RenderPipeline,
    ground: wgpu::RenderPipeline,
    beam: wgpu::RenderPipeline,
}

/// How one pipeline differs from the others.
struct PipelineSpec<'a> {
    label: &'a str,
    shader: &'a wgpu::ShaderModule,
    buffers: &'a [Option<wgpu::VertexBufferLayout<'a>>],
    topology: wgpu::PrimitiveTopology,
    cull: Option<wgpu::Face>,
    depth_write: bool,
    blend: bool,
}

/// The uniform buffer of [`Globals`], its bind group layout and bind group.
fn globals_binding(
    device: &wgpu::Device,
) -> (wgpu::Buffer, wgpu::BindGroupLayout, wgpu::BindGroup) {
    let globals = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("globals"),
        size: std::mem::size_of::<Globals>() as u64,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("globals"),
        entries: &[wgpu::BindGroupLayoutEntry {
            binding: 0,
            visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        }],
    });
    let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("globals"),
        layout: &layout,
        entries: &[wgpu::BindGroupEntry {
            binding: 0,
            resource: globals.as_entire_binding(),
        }],
    });
    (globals, layout, bind_group)
}

/// One render pipeline drawing into `format` with the shared depth buffer.
fn pipeline(
    device: &wgpu::Device,
    layout: &wgpu::PipelineLayout,
    format: wgpu::TextureFormat,
    spec: PipelineSpec<'_>,
) -> wgpu::RenderPipeline {
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(spec.label),
        layout: Some(layout),
        vertex: wgpu::VertexState {
            module: spec.shader,
            entry_point: Some("vs_main"),
            compilation_options: Default::default(),
            buffers: spec.buffers,
        },
        primitive: wgpu::PrimitiveState {
            topology: spec.topology,
            cull_mode: spec.cull,
            ..Default::default()
        },
        depth_stencil: Some(wgpu::DepthStencilState {
            format: DEPTH_FORMAT,
            depth_write_enabled: Some(spec.depth_write),
            depth_compare: Some(wgpu::CompareFunction::LessEqual),
            stencil: Default::default(),
            bias: Default::default(),
        }),
        multisample: Default::default(),
        fragment: Some(wgpu::FragmentState {
            module: spec.shader,
            entry_point: Some("fs_main"),
            compilation_options: Default::default(),
            targets: &[Some(wgpu::ColorTargetState {
                format,
                blend: spec.blend.then_some(wgpu::BlendState::ALPHA_BLENDING),
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        multiview_mask: None,
        cache: None,
    })
}

impl Pipelines {
    /// The mesh, line, ground and beam pipelines over the globals `layout`, drawing into `format`.
    fn new(
        device: &wgpu::Device,
        layout: &wgpu::BindGroupLayout,
        format: wgpu::TextureFormat,
    ) -> Pipelines {
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("covey"),
            bind_group_layouts: &[Some(layout)],
            immediate_size: 0,
        });
        let mesh_shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("mesh.wgsl"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../../shaders/mesh.wgsl").into()),
        });
        let flat_shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("flat.wgsl"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../../shaders/flat.wgsl").into()),
        });
        let mesh_buffers = [
            Some(wgpu::VertexBufferLayout {
                array_stride: std::mem::size_of::<MeshVertex>() as u64,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3],
            }),
            Some(wgpu::VertexBufferLayout {
                array_stride: std::mem::size_of::<Instance>() as u64,
                step_mode: wgpu::VertexStepMode::Instance,
                attributes: &wgpu::vertex_attr_array![2 => Float32x3, 3 => Float32, 4 => Float32x4],
            }),
        ];
        let flat_buffers = [Some(wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<FlatVertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x4],
        })];
        use wgpu::PrimitiveTopology::{LineList, TriangleList};
        let flat = |label, topology, depth_write, blend| PipelineSpec {
            label,
            shader: &flat_shader,
            buffers: &flat_buffers,
            topology,
            cull: None,
            depth_write,
            blend,
        };
        let make = |spec| pipeline(device, &pipeline_layout, format, spec);
        Pipelines {
            mesh: make(PipelineSpec {
                label: "mesh",
                shader: &mesh_shader,
                buffers: &mesh_buffers,
                topology: TriangleList,
                cull: Some(wgpu::Face::Back),
                depth_write: true,
                blend: false,
            }),
            line: make(flat("lines", LineList, false, true)),
            ground: make(flat("ground", TriangleList, true, false)),
            beam: make(flat("beams", TriangleList, false, true)),
        }
    }
}

impl Renderer {
    /// A renderer drawing into views of `format` (use a non-sRGB format: colours are gamma-space).
    pub fn new(gpu: &Gpu, format: wgpu::TextureFormat) -> Renderer {
        let device = &gpu.device;
        let (globals, layout, bind_group) = globals_binding(device);
        let pipelines = Pipelines::new(device, &layout, format);
        let egui =
            egui_wgpu::Renderer::new(device, format, egui_wgpu::RendererOptions::PREDICTABLE);
        let label_ctx = egui::Context::default();
        label_ctx.set_fonts(super::egui_fonts());
        Renderer {
            format,
            pipelines,
            globals,
            bind_group,
            uav_mesh: GpuMesh::new(device, &mesh::multirotor(), "multirotor"),
            target_mesh: GpuMesh::new(device, &mesh::target(), "target"),
            base_mesh: GpuMesh::new(device, &mesh::base_station(), "base"),
            instances: Growable::new("instances"),
            counts: [0; 3],
            lines: Growable::new("lines"),
            ground: Growable::new("ground"),
            beams: Growable::new("beams"),
            depth: None,
            viewport: None,
            clear: palette::BACKGROUND,
            egui,
            label_ctx,
        }
    }

    /// The colour format this renderer draws into.
    pub fn format(&self) -> wgpu::TextureFormat {
        self.format
    }

    /// Builds and uploads the draw lists of `frame` for a `size` target.
    pub fn prepare(&mut self, gpu: &Gpu, frame: &Frame<'_>, size: [u32; 2]) {
        self.prepare_in(gpu, frame, size, None);
    }

    /// [`Renderer::prepare`] for a 3-D view that fills only `viewport` (`[x, y, width, height]`
    /// pixels of the `size` target: the window's area beside its panels); the camera's aspect is
    /// the viewport's.
    pub fn prepare_in(
        &mut self,
        gpu: &Gpu,
        frame: &Frame<'_>,
        size: [u32; 2],
        viewport: Option<[f32; 4]>,
    ) {
        let viewport = viewport.map(|[x, y, w, h]| {
            let (x, y) = (x.clamp(0.0, size[0] as f32), y.clamp(0.0, size[1] as f32));
            [
                x,
                y,
                w.clamp(1.0, size[0] as f32 - x),
                h.clamp(1.0, size[1] as f32 - y),
            ]
        });
        self.viewport = viewport.filter(|v| v[2] >= 1.0 && v[3] >= 1.0);
        self.clear = palette::surface(frame.options.theme).background;
        let g: Geometry = geometry::build(frame);
        let aspect = match self.viewport {
            Some([_, _, w, h]) => w / h,
            None => size[0] as f32 / size[1].max(1) as f32,
        };
        let eye = frame.camera.eye();
        let r = frame.scene.field.radius_m as f32;
        let d = frame.camera.distance_m;
        let globals = Globals {
            view_proj: frame.camera.clip_from_world(aspect).to_cols_array_2d(),
            eye: eye.extend(1.0).into(),
            light: glam::Vec3::new(0.35, 0.25, 0.9)
                .normalize()
                .extend(0.0)
                .into(),
            params: [
                d + 0.5 * r,
                d + 4.0 * r,
                frame.scene.field.altitude_max_m as f32,
                0.0,
            ],
            fog_color: [self.clear[0], self.clear[1], self.clear[2], 1.0],
        };
        gpu.queue
            .write_buffer(&self.globals, 0, bytemuck::bytes_of(&globals));
        self.counts = [
            g.uavs.len() as u32,
            g.targets.len() as u32,
            g.bases.len() as u32,
        ];
        let mut inst = g.uavs;
        inst.extend(g.targets);
        inst.extend(g.bases);
        self.instances.write(gpu, &inst);
        self.lines.write(gpu, &g.lines);
        self.ground.write(gpu, &g.ground);
        self.beams.write(gpu, &g.beams);
        if self
            .depth
            .as_ref()
            .is_none_or(|(t, _)| t.width() != size[0] || t.height() != size[1])
        {
            let t = gpu.device.create_texture(&wgpu::TextureDescriptor {
                label: Some("depth"),
                size: wgpu::Extent3d {
                    width: size[0],
                    height: size[1],
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: DEPTH_FORMAT,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                view_formats: &[],
            });
            let v = t.create_view(&Default::default());
            self.depth = Some((t, v));
        }
    }

    /// Records the 3-D pass (clearing `target`) of what [`Renderer::prepare`] uploaded.
    pub fn draw_scene(&self, encoder: &mut wgpu::CommandEncoder, target: &wgpu::TextureView) {
        let Some((_, depth)) = &self.depth else {
            return;
        };
        let [r, g, b] = self.clear;
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("scene"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: target,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color {
                        r: r as f64,
                        g: g as f64,
                        b: b as f64,
                        a: 1.0,
                    }),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: depth,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        if let Some([x, y, w, h]) = self.viewport {
            pass.set_viewport(x, y, w, h, 0.0, 1.0);
        }
        pass.set_bind_group(0, &self.bind_group, &[]);
        if let Some(s) = self.ground.slice() {
            pass.set_pipeline(&self.pipelines.ground);
            pass.set_vertex_buffer(0, s);
            pass.draw(0..self.ground.len, 0..1);
        }
        if let Some(inst) = self.instances.slice() {
            pass.set_pipeline(&self.pipelines.mesh);
            pass.set_vertex_buffer(1, inst);
            let mut first = 0;
            for (m, &n) in [&self.uav_mesh, &self.target_mesh, &self.base_mesh]
                .into_iter()
                .zip(&self.counts)
            {
                if n > 0 {
                    pass.set_vertex_buffer(0, m.vertices.slice(..));
                    pass.set_index_buffer(m.indices.slice(..), wgpu::IndexFormat::Uint32);
                    pass.draw_indexed(0..m.count, 0, first..first + n);
                }
                first += n;
            }
        }
        if let Some(s) = self.lines.slice() {
            pass.set_pipeline(&self.pipelines.line);
            pass.set_vertex_buffer(0, s);
            pass.draw(0..self.lines.len, 0..1);
        }
        if let Some(s) = self.beams.slice() {
            pass.set_pipeline(&self.pipelines.beam);
            pass.set_vertex_buffer(0, s);
            pass.draw(0..self.beams.len, 0..1);
        }
    }

    /// Records egui's output (labels, panels) over `target`, uploading its textures first.
    pub fn draw_egui(
        &mut self,
        gpu: &Gpu,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        size: [u32; 2],
        ctx: &egui::Context,
        mut output: egui::FullOutput,
    ) {
        let mut textures = std::mem::take(&mut output.textures_delta);
        for (id, deltas) in &textures.set {
            for delta in deltas {
                self.egui
                    .update_texture(&gpu.device, &gpu.queue, *id, delta);
            }
        }
        let jobs = ctx.tessellate(output.shapes, output.pixels_per_point);
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: size,
            pixels_per_point: output.pixels_per_point,
        };
        let extra = self
            .egui
            .update_buffers(&gpu.device, &gpu.queue, encoder, &jobs, &screen);
        if !extra.is_empty() {
            gpu.queue.submit(extra);
        }
        {
            let pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("egui"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: target,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Load,
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            self.egui
                .render(&mut pass.forget_lifetime(), &jobs, &screen);
        }
        for id in &textures.free {
            self.egui.free_texture(id);
        }
        textures.clear();
    }

    /// Draws `frame` into `target` (`size` pixels) with its labels and submits the work: the
    /// path shared by the PNG output and anything else without its own egui context.
    pub fn render(
        &mut self,
        gpu: &Gpu,
        frame: &Frame<'_>,
        target: &wgpu::TextureView,
        size: [u32; 2],
    ) {
        let size_pt = [size[0] as f32, size[1] as f32];
        let area = egui::Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(size_pt[0], size_pt[1]));
        let (view, _) = super::legend::split(area, &frame.options);
        let viewport = [view.min.x, view.min.y, view.width(), view.height()];
        self.prepare_in(gpu, frame, size, Some(viewport));
        let mut encoder = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("frame"),
            });
        self.draw_scene(&mut encoder, target);
        let ctx = self.label_ctx.clone();
        let input = egui::RawInput {
            screen_rect: Some(egui::Rect::from_min_size(
                egui::Pos2::ZERO,
                egui::vec2(size_pt[0], size_pt[1]),
            )),
            max_texture_side: Some(gpu.max_texture_side() as usize),
            ..Default::default()
        };
        let output = ctx.run_pass(input, |ctx| {
            let painter = ctx.layer_painter(egui::LayerId::background());
            labels::paint(&painter, frame, area);
        });
        self.draw_egui(gpu, &mut encoder, target, size, &ctx, output);
        gpu.queue.submit([encoder.finish()]);
    }
}
