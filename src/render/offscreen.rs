//! Offscreen rendering: a colour texture, its readback to tightly packed RGBA8, and PNG files.
//! [`Headless::png`] is the one way a scene becomes a PNG (the CLI's frames, the paper's Fig. 2).

use super::readback::RowLayout;
use super::{
    Camera, CameraPreset, DrawOptions, Frame, Framing, Gpu, ReadPngProblem, ReadbackError,
    RenderError, Renderer, SizeProblem, COLOR_FORMAT,
};
use crate::scene::Scene;
use std::path::Path;

/// Parses `WIDTHxHEIGHT` (e.g. `1280x720`): both at least 16 and at most `max_side`.
pub fn parse_size(s: &str, max_side: u32) -> Result<[u32; 2], RenderError> {
    let bad = |problem| RenderError::BadSize {
        given: s.into(),
        problem,
    };
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| bad(SizeProblem::NotWidthByHeight))?;
    let parse = |v: &str| {
        v.trim()
            .parse::<u32>()
            .map_err(|_| bad(SizeProblem::NotWhole(v.into())))
    };
    let (w, h) = (parse(w)?, parse(h)?);
    for v in [w, h] {
        if !(16..=max_side).contains(&v) {
            return Err(bad(SizeProblem::OutOfRange { max_side }));
        }
    }
    Ok([w, h])
}

/// An offscreen colour target with its readback buffer.
pub struct Offscreen {
    /// The colour texture.
    pub texture: wgpu::Texture,
    /// Its view: what the renderer draws into.
    pub view: wgpu::TextureView,
    readback: wgpu::Buffer,
    layout: RowLayout,
}

impl Offscreen {
    /// A `size` target in [`COLOR_FORMAT`].
    pub fn new(gpu: &Gpu, size: [u32; 2]) -> Offscreen {
        let texture = gpu.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("offscreen"),
            size: wgpu::Extent3d {
                width: size[0],
                height: size[1],
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: COLOR_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                | wgpu::TextureUsages::COPY_SRC
                | wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        });
        let view = texture.create_view(&Default::default());
        let layout = RowLayout::rgba8(size[0], size[1]);
        let readback = gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: layout.buffer_size(),
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        Offscreen {
            texture,
            view,
            readback,
            layout,
        }
    }

    /// The target's size.
    pub fn size(&self) -> [u32; 2] {
        [self.layout.width, self.layout.height]
    }

    /// Copies the texture out and returns tightly packed RGBA8 rows, top row first.
    pub fn read(&self, gpu: &Gpu) -> Result<Vec<u8>, RenderError> {
        let mut encoder = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("readback"),
            });
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &self.texture,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &self.readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(self.layout.padded_bytes_per_row()),
                    rows_per_image: Some(self.layout.height),
                },
            },
            self.texture.size(),
        );
        gpu.queue.submit([encoder.finish()]);
        let (tx, rx) = std::sync::mpsc::channel();
        self.readback.map_async(wgpu::MapMode::Read, .., move |r| {
            let _ = tx.send(r);
        });
        gpu.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(ReadbackError::Poll)?;
        rx.recv()
            .map_err(ReadbackError::Lost)?
            .map_err(ReadbackError::Map)?;
        let out = {
            let view = self
                .readback
                .get_mapped_range(..)
                .map_err(ReadbackError::Range)?;
            self.layout.unpad(&view)
        };
        self.readback.unmap();
        Ok(out)
    }
}

/// Renders `frame` at `size` and returns its RGBA8 pixels (a one-shot helper).
pub fn render_rgba(
    gpu: &Gpu,
    renderer: &mut Renderer,
    target: &Offscreen,
    frame: &Frame<'_>,
) -> Result<Vec<u8>, RenderError> {
    renderer.render(gpu, frame, &target.view, target.size());
    target.read(gpu)
}

/// A device, a renderer and an offscreen target of one size: everything writing PNGs needs, made
/// once and reused for every frame.
pub struct Headless {
    /// The device.
    pub gpu: Gpu,
    /// The renderer, drawing in [`COLOR_FORMAT`].
    pub renderer: Renderer,
    /// The target every frame is drawn into.
    pub target: Offscreen,
}

impl Headless {
    /// A renderer and a `size` target on `gpu`.
    pub fn new(gpu: Gpu, size: [u32; 2]) -> Headless {
        let renderer = Renderer::new(&gpu, COLOR_FORMAT);
        let target = Offscreen::new(&gpu, size);
        Headless {
            gpu,
            renderer,
            target,
        }
    }

    /// Draws `scene` (trails through `history`, oldest first) from `camera` framed by
    /// `framing` with `options`, and `caption` along the bottom, into the target and reads it
    /// back as RGBA8 pixels.
    pub fn rgba(
        &mut self,
        scene: &Scene,
        history: &[Scene],
        (camera, framing): (CameraPreset, Framing),
        options: DrawOptions,
        caption: Option<&str>,
    ) -> Result<Vec<u8>, RenderError> {
        let size = self.target.size();
        let area =
            egui::Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(size[0] as f32, size[1] as f32));
        let (view, _) = super::legend::split(area, &options);
        let frame = Frame {
            scene,
            history,
            camera: Camera::preset(camera, framing, scene, view.width() / view.height()),
            options,
            selected: None,
            caption,
        };
        render_rgba(&self.gpu, &mut self.renderer, &self.target, &frame)
    }

    /// [`Headless::rgba`] without a caption, written to `path` as a PNG.
    pub fn png(
        &mut self,
        scene: &Scene,
        history: &[Scene],
        camera: (CameraPreset, Framing),
        options: DrawOptions,
        path: &Path,
    ) -> Result<(), RenderError> {
        let size = self.target.size();
        let px = self.rgba(scene, history, camera, options, None)?;
        write_png(path, size, &px)
    }
}

/// Writes RGBA8 pixels as a PNG, atomically ([`crate::io::write_atomic`]: a failed write leaves
/// the old file and no temporary).
pub fn write_png(path: &Path, size: [u32; 2], rgba: &[u8]) -> Result<(), RenderError> {
    write_png_at(path, size, rgba, None)
}

/// [`write_png`] marked `dpi` dots per inch (the PNG's `pHYs` chunk) when given: a frame meant
/// for print (the paper study's `fig2_scene.png`).
pub fn write_png_at(
    path: &Path,
    size: [u32; 2],
    rgba: &[u8],
    dpi: Option<f64>,
) -> Result<(), RenderError> {
    let err = |source| RenderError::Png {
        path: path.to_path_buf(),
        source,
    };
    let mut bytes = Vec::new();
    let mut enc = png::Encoder::new(&mut bytes, size[0], size[1]);
    enc.set_color(png::ColorType::Rgba);
    enc.set_depth(png::BitDepth::Eight);
    if let Some(dpi) = dpi {
        let ppm = (dpi / 0.0254).round() as u32;
        enc.set_pixel_dims(Some(png::PixelDimensions {
            xppu: ppm,
            yppu: ppm,
            unit: png::Unit::Meter,
        }));
    }
    let mut w = enc.write_header().map_err(err)?;
    w.write_image_data(rgba).map_err(err)?;
    w.finish().map_err(err)?;
    Ok(crate::io::write_atomic(path, &bytes)?)
}

/// Reads a PNG as RGBA8: its size and pixels.
pub fn read_png(path: &Path) -> Result<([u32; 2], Vec<u8>), RenderError> {
    let err = |problem| RenderError::ReadPng {
        path: path.to_path_buf(),
        problem,
    };
    let file = std::fs::File::open(path).map_err(|e| err(ReadPngProblem::Io(e)))?;
    let mut dec = png::Decoder::new(std::io::BufReader::new(file));
    dec.set_transformations(png::Transformations::EXPAND | png::Transformations::ALPHA);
    let mut reader = dec
        .read_info()
        .map_err(|e| err(ReadPngProblem::Decode(e)))?;
    let mut buf = vec![0; reader.output_buffer_size().unwrap_or(0)];
    let info = reader
        .next_frame(&mut buf)
        .map_err(|e| err(ReadPngProblem::Decode(e)))?;
    buf.truncate(info.buffer_size());
    if info.color_type != png::ColorType::Rgba || info.bit_depth != png::BitDepth::Eight {
        return Err(err(ReadPngProblem::Format {
            color: info.color_type,
            depth: info.bit_depth,
        }));
    }
    Ok(([info.width, info.height], buf))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_and_bad_ones_are_explained() {
        assert_eq!(parse_size("1280x720", 8192).unwrap(), [1280, 720]);
        assert_eq!(parse_size("320X180", 8192).unwrap(), [320, 180]);
        for bad in ["1280", "x720", "0x720", "1280x-1", "99999x10", "axb"] {
            let e = parse_size(bad, 8192).unwrap_err().to_string();
            assert!(e.contains(bad), "{e}");
        }
    }

    #[test]
    fn png_round_trips() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.png");
        let px: Vec<u8> = (0..4 * 6).map(|i| i as u8 * 9).collect();
        write_png(&p, [3, 2], &px).unwrap();
        assert_eq!(read_png(&p).unwrap(), ([3, 2], px));
    }
}
