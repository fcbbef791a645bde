//! The wgpu renderer (feature `render`): draws a [`Scene`] into any `wgpu::TextureView`, so the
//! window and the offscreen PNG path share everything but the target.
//!
//! - [`geometry`] turns a [`Frame`] into draw lists on the CPU (instances, lines, ribbons);
//! - [`Renderer`] owns the pipelines (`shaders/*.wgsl`) and draws them, then the labels (the
//!   paper's Fig. 2 `S1{U1,U3}`) through egui's painter and egui-wgpu, in the PNG too;
//! - [`offscreen`] renders to a texture, reads it back ([`readback`]) and writes PNGs
//!   ([`Headless::png`]);
//! - [`snapshot`] compares images for the snapshot tests.
//!
//! It reads `scene` and nothing of the simulation's internals; nothing in the simulation
//! modules depends on it.

pub mod bench;
mod buildings;
pub mod camera;
pub mod geometry;
mod gpu;
pub mod labels;
pub mod legend;
pub mod mesh;
pub mod offscreen;
pub mod readback;
pub mod snapshot;
pub mod video;

pub use camera::{BadPreset, Camera, CameraPreset, Framing};
pub use gpu::{Gpu, Renderer, COLOR_FORMAT};
pub use offscreen::{
    parse_size, read_png, render_rgba, write_png, write_png_at, Headless, Offscreen,
};
pub use video::{VideoError, VideoFormat, VideoProblem, VideoWriter};

use crate::model::UavId;
use crate::scene::Scene;
use std::path::PathBuf;

/// What to draw besides the UAVs, targets and base.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DrawOptions {
    /// The ground grid.
    pub grid: bool,
    /// Beam links target → member → base.
    pub beams: bool,
    /// Sensing radii (footprint circles on the ground).
    pub sensing: bool,
    /// Flight trails from earlier frames.
    pub trails: bool,
    /// How many earlier frames a trail spans.
    pub trail_frames: usize,
    /// Coalition labels (`S1{U1,U3}`) and the title.
    pub labels: bool,
    /// `U3` / `T1` labels beside UAVs and targets (only drawn for small scenes).
    pub id_labels: bool,
    /// The legend of colours and shapes, in a column at the right.
    pub legend: bool,
    /// Dark for a screen, light with larger labels for a printed page.
    pub theme: Theme,
}

crate::names::closed_set! {
    /// What a picture is drawn for.
    #[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
    pub enum Theme {
        /// A dark background, labels at screen size (the window's look).
        #[default]
        Screen = "screen",
        /// A white page, a light ground, dark text and labels 1.6 times larger (figures in a
        /// paper).
        Print = "print",
    }
}

impl Default for DrawOptions {
    fn default() -> Self {
        DrawOptions {
            grid: true,
            beams: true,
            sensing: false,
            trails: true,
            trail_frames: 40,
            labels: true,
            id_labels: true,
            legend: false,
            theme: Theme::Screen,
        }
    }
}

/// One frame to draw: the scene, the frames before it (for trails), the camera and the options.
#[derive(Clone, Copy, Debug)]
pub struct Frame<'a> {
    /// The scene.
    pub scene: &'a Scene,
    /// Earlier scenes, oldest first (trails are drawn through their positions).
    pub history: &'a [Scene],
    /// The camera.
    pub camera: Camera,
    /// What to draw.
    pub options: DrawOptions,
    /// A UAV to highlight.
    pub selected: Option<UavId>,
    /// A line drawn along the bottom of the frame (a video's latest event).
    pub caption: Option<&'a str>,
}

/// Why rendering failed.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// No wgpu adapter (GPU or software) was found.
    #[error("no GPU adapter found ({source}); {NO_ADAPTER_HINT}")]
    NoAdapter {
        /// wgpu's reason.
        source: wgpu::RequestAdapterError,
    },
    /// The adapter refused to create a device.
    #[error("creating the GPU device: {0}")]
    Device(#[from] wgpu::RequestDeviceError),
    /// An image size that is not `WIDTHxHEIGHT` within the adapter's limits.
    #[error("bad image size `{given}`: {problem}")]
    BadSize {
        /// What was given.
        given: String,
        /// What is wrong.
        problem: SizeProblem,
    },
    /// Mapping the readback buffer failed.
    #[error("reading the frame back from the GPU: {0}")]
    Readback(#[from] ReadbackError),
    /// Encoding a PNG failed.
    #[error("writing {}: {source}", path.display())]
    Png {
        /// The file.
        path: PathBuf,
        /// The encoder's error.
        source: png::EncodingError,
    },
    /// Writing a file failed.
    #[error(transparent)]
    Write(#[from] crate::io::WriteError),
    /// Reading a PNG failed.
    #[error("reading {}: {problem}", path.display())]
    ReadPng {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        problem: ReadPngProblem,
    },
    /// The window surface failed.
    #[error("window surface: {0}")]
    Surface(#[from] SurfaceError),
    /// Writing a video failed (a bad name, ffmpeg missing or failing, the disk).
    #[error("video {0}")]
    Video(#[from] VideoError),
}

/// What is wrong with an image size.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum SizeProblem {
    /// No `x` between two sides.
    #[error("expected WIDTHxHEIGHT, e.g. 1280x720")]
    NotWidthByHeight,
    /// A side that is not a whole number.
    #[error("`{0}` is not a whole number of pixels; expected WIDTHxHEIGHT")]
    NotWhole(String),
    /// A side out of range.
    #[error("each side must be between 16 and {max_side} pixels")]
    OutOfRange {
        /// The largest side the adapter (or the caller) allows.
        max_side: u32,
    },
}

/// Why a rendered frame could not be read back from the GPU.
#[derive(Debug, thiserror::Error)]
pub enum ReadbackError {
    /// Waiting for the GPU failed.
    #[error("{0}")]
    Poll(wgpu::PollError),
    /// The map callback was dropped without an answer.
    #[error("{0}")]
    Lost(std::sync::mpsc::RecvError),
    /// Mapping the buffer failed.
    #[error("{0}")]
    Map(wgpu::BufferAsyncError),
    /// The mapped range could not be viewed.
    #[error("{0}")]
    Range(wgpu::MapRangeError),
}

/// Why a PNG could not be read.
#[derive(Debug, thiserror::Error)]
pub enum ReadPngProblem {
    /// Opening the file.
    #[error("{0}")]
    Io(std::io::Error),
    /// Not a PNG, or a damaged one.
    #[error("{0}")]
    Decode(png::DecodingError),
    /// A PNG of another pixel format.
    #[error("expected 8-bit RGBA, found {color:?} {depth:?}")]
    Format {
        /// Its colour type.
        color: png::ColorType,
        /// Its bit depth.
        depth: png::BitDepth,
    },
}

/// Why the window's surface could not be set up.
#[derive(Debug, thiserror::Error)]
pub enum SurfaceError {
    /// wgpu could not create it.
    #[error("{0}")]
    Create(#[from] wgpu::CreateSurfaceError),
    /// It offers no texture format.
    #[error("the surface supports no format")]
    NoFormat,
    /// The adapter cannot present to it.
    #[error("the adapter cannot present to it")]
    CannotPresent,
}

/// What to install when there is no adapter (Debian/Ubuntu: Mesa's lavapipe software Vulkan).
pub const NO_ADAPTER_HINT: &str = "install a Vulkan driver; with no GPU, Mesa's software \
     rasteriser lavapipe: `apt-get install -y mesa-vulkan-drivers` (Debian/Ubuntu)";

/// The round step (1, 2 or 5 × 10ⁿ) nearest above `raw`, for axis ticks and scale bars; 1 for
/// a step that is not a positive number.
pub fn nice_step(raw: f64) -> f64 {
    if !(raw > 0.0) || !raw.is_finite() {
        return 1.0;
    }
    let p = 10f64.powf(raw.log10().floor());
    let m = raw / p;
    let k = if m <= 1.0 {
        1.0
    } else if m <= 2.0 {
        2.0
    } else if m <= 5.0 {
        5.0
    } else {
        10.0
    };
    k * p
}

/// Colours, in gamma space.
pub mod palette {
    use crate::scene::TargetStatus;

    /// Background (clear) colour.
    pub const BACKGROUND: [f32; 3] = [0.055, 0.063, 0.082];
    /// The ground disc.
    pub const GROUND: [f32; 3] = [0.13, 0.155, 0.145];
    /// Grid lines.
    pub const GRID: [f32; 3] = [0.22, 0.26, 0.245];
    /// The field boundary.
    pub const BOUNDARY: [f32; 3] = [0.45, 0.58, 0.55];
    /// The base station.
    pub const BASE: [f32; 3] = [0.92, 0.92, 0.96];
    /// Searching UAVs (in no coalition).
    pub const NEUTRAL: [f32; 3] = [0.62, 0.64, 0.68];
    /// UAVs negotiating without a coalition.
    pub const NEGOTIATING: [f32; 3] = [0.80, 0.76, 0.55];
    /// The ring marking leaders.
    pub const LEADER_RING: [f32; 3] = [1.0, 1.0, 1.0];
    /// The ring marking the selected UAV.
    pub const SELECTED: [f32; 3] = [1.0, 0.92, 0.2];

    const COALITIONS: [[f32; 3]; 10] = [
        [0.27, 0.60, 0.96],
        [0.96, 0.45, 0.20],
        [0.35, 0.80, 0.40],
        [0.85, 0.35, 0.75],
        [0.95, 0.80, 0.25],
        [0.30, 0.85, 0.85],
        [0.90, 0.30, 0.35],
        [0.60, 0.50, 0.95],
        [0.70, 0.85, 0.30],
        [0.95, 0.60, 0.70],
    ];

    /// How many distinct coalition colours there are: the ten base colours, then five variants
    /// of each (lighter, darker, a blend with another base colour, …).
    pub const COALITION_COLOURS: u32 = 60;

    /// The colour of coalition slot `slot` ([`crate::scene::SceneCoalition::colour`]): the ten
    /// base colours first, then their variants, distinct up to [`COALITION_COLOURS`] slots.
    pub fn coalition(slot: u32) -> [f32; 3] {
        let n = COALITIONS.len() as u32;
        let base = COALITIONS[(slot % n) as usize];
        let other = COALITIONS[((slot + n / 2 + 1) % n) as usize];
        let lighten = |c: [f32; 3], k: f32| c.map(|x| x + (1.0 - x) * k);
        let darken = |c: [f32; 3], k: f32| c.map(|x| x * k);
        match (slot / n) % (COALITION_COLOURS / n) {
            0 => base,
            1 => lighten(base, 0.5),
            2 => darken(base, 0.62),
            3 => [0, 1, 2].map(|i| 0.5 * (base[i] + other[i])),
            4 => lighten(base, 0.78),
            _ => darken(lighten(base, 0.2), 0.45),
        }
    }

    /// The `n`-th colour (1-based) of a numbered series (a UAV's line in the trust chart): the
    /// base colours in turn.
    pub fn series(n: u32) -> [f32; 3] {
        COALITIONS[(n.wrapping_sub(1) as usize) % COALITIONS.len()]
    }

    /// A beam's colour: its coalition's (slot `slot`), lightened.
    pub fn beam(slot: u32) -> [f32; 3] {
        coalition(slot).map(|c| c + (1.0 - c) * 0.35)
    }

    /// A target's status colour.
    pub fn status(s: TargetStatus) -> [f32; 3] {
        match s {
            TargetStatus::Undetected => [0.45, 0.45, 0.48],
            TargetStatus::Detected => [1.0, 0.62, 0.12],
            TargetStatus::Served => [0.95, 0.95, 0.95],
            TargetStatus::Done => [0.30, 0.88, 0.38],
            TargetStatus::Failed => [0.92, 0.18, 0.18],
        }
    }

    /// Every flat colour the labels, legend and marks are drawn in, as 8-bit RGB: the colours a
    /// video's palette keeps exactly.
    pub fn keys() -> Vec<[u8; 3]> {
        let mut v: Vec<[f32; 3]> = COALITIONS.to_vec();
        v.extend([NEUTRAL, NEGOTIATING, LEADER_RING, SELECTED, BASE]);
        v.extend(
            [
                TargetStatus::Undetected,
                TargetStatus::Detected,
                TargetStatus::Served,
                TargetStatus::Done,
                TargetStatus::Failed,
            ]
            .map(status),
        );
        v.push(SELFISH_LABEL);
        v.into_iter()
            .map(|c| c.map(|x| (x.clamp(0.0, 1.0) * 255.0).round() as u8))
            .collect()
    }

    /// A selfish UAV's id label (`U5*`).
    pub const SELFISH_LABEL: [f32; 3] = [0.94, 0.43, 0.35];

    /// The colours a picture's [`super::Theme`] changes: what it is drawn on, and its text.
    #[derive(Clone, Copy, Debug, PartialEq)]
    pub struct Surface {
        /// The clear colour (and the fog's).
        pub background: [f32; 3],
        /// The ground disc.
        pub ground: [f32; 3],
        /// Grid lines.
        pub grid: [f32; 3],
        /// The field boundary.
        pub boundary: [f32; 3],
        /// The base station.
        pub base: [f32; 3],
        /// Searching UAVs.
        pub neutral: [f32; 3],
        /// Buildings and other static obstacles (shaded by the light).
        pub building: [f32; 3],
        /// The ring marking leaders.
        pub leader_ring: [f32; 3],
        /// Label text.
        pub text: [u8; 3],
        /// The box behind boxed labels and the legend, RGBA.
        pub text_box: [u8; 4],
        /// Label sizes relative to the screen's.
        pub font_scale: f32,
        /// Coalition and status colours in text are multiplied by this (1: as drawn).
        pub ink: f32,
    }

    /// The surface of `theme`.
    pub fn surface(theme: super::Theme) -> Surface {
        match theme {
            super::Theme::Screen => Surface {
                background: BACKGROUND,
                ground: GROUND,
                grid: GRID,
                boundary: BOUNDARY,
                base: BASE,
                neutral: NEUTRAL,
                building: [0.46, 0.48, 0.53],
                leader_ring: LEADER_RING,
                text: [220, 220, 220],
                text_box: [10, 12, 16, 195],
                font_scale: 1.0,
                ink: 1.0,
            },
            super::Theme::Print => Surface {
                background: [1.0, 1.0, 1.0],
                ground: [0.93, 0.945, 0.935],
                grid: [0.80, 0.82, 0.81],
                boundary: [0.35, 0.42, 0.40],
                base: [0.30, 0.31, 0.34],
                neutral: [0.42, 0.44, 0.48],
                building: [0.78, 0.76, 0.72],
                leader_ring: [0.05, 0.05, 0.05],
                text: [20, 20, 24],
                text_box: [255, 255, 255, 215],
                font_scale: 1.6,
                ink: 0.72,
            },
        }
    }

    impl Surface {
        /// A target's status colour on this surface: [`status`], but a served target (white on
        /// a screen) is near-black on paper.
        pub fn status(&self, s: TargetStatus) -> [f32; 3] {
            match s {
                TargetStatus::Served if self.background[0] > 0.5 => [0.15, 0.15, 0.17],
                _ => status(s),
            }
        }

        /// `c` as text on this surface (darkened on paper so that light colours read).
        pub fn ink(&self, c: [f32; 3]) -> egui::Color32 {
            egui(c.map(|x| x * self.ink))
        }

        /// Label text.
        pub fn text(&self) -> egui::Color32 {
            let [r, g, b] = self.text;
            egui::Color32::from_rgb(r, g, b)
        }

        /// The box behind boxed labels.
        pub fn text_box(&self) -> egui::Color32 {
            let [r, g, b, a] = self.text_box;
            egui::Color32::from_rgba_unmultiplied(r, g, b, a)
        }
    }

    /// A disabled UAV's colour.
    pub fn dim(c: [f32; 3]) -> [f32; 3] {
        c.map(|x| x * 0.3 + 0.04)
    }

    /// As egui's colour.
    pub fn egui(c: [f32; 3]) -> egui::Color32 {
        let [r, g, b] = c.map(|x| (x.clamp(0.0, 1.0) * 255.0).round() as u8);
        egui::Color32::from_rgb(r, g, b)
    }
}

/// DejaVu Sans, shipped under `assets/fonts/` (licence beside it): egui's default fonts lack
/// symbols such as ✓, so this is added as their fallback in the labels and the window.
pub const FALLBACK_FONT: &[u8] = crate::assets::DEJAVU_SANS;

/// egui's default fonts with [`FALLBACK_FONT`] behind them in every family.
pub fn egui_fonts() -> egui::FontDefinitions {
    let mut fonts = egui::FontDefinitions::default();
    fonts.font_data.insert(
        "dejavu-sans".to_owned(),
        std::sync::Arc::new(egui::FontData::from_static(FALLBACK_FONT)),
    );
    for family in fonts.families.values_mut() {
        family.push("dejavu-sans".to_owned());
    }
    fonts
}
