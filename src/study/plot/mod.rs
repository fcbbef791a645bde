//! The studies' figures, drawn by plotters with the font shipped in `assets/fonts/` (DejaVu Sans,
//! registered with plotters' `ab_glyph` backend): no system font and no GPU needed.
//!
//! One style for every figure, sized for a journal: each figure is written at the single-column
//! width (3.5 in, `NAME.{svg,png}`) and the double-column width (7.16 in, `NAME_wide.{svg,png}`),
//! as SVG (sized in inches, vector) and PNG at 300 dpi (with its `pHYs` chunk saying so). Text is
//! 8 pt (ticks, legend) and 9 pt (axis labels) at that size; colours are the Okabe–Ito palette
//! (safe for colour-blind readers); legends sit outside the data, below the axes; figures carry
//! no title (captions go in the study's `report.md`). [`line`] draws line plots (bands drawn
//! before lines, integer ticks on integer axes); other modules draw their own figures on the
//! same [`Drawing`] trait and style helpers.
//!
//! Must not depend on the renderer (wgpu): figures are vector drawings of plain data.

mod line;
pub mod review;

pub use line::{Figure, Line, LinePlot, Series};

use super::StudyError;
use crate::io::write_atomic;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// Why a figure could not be drawn.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The drawing backend failed: plotters' error, whose type depends on the backend (bitmap or
    /// SVG), hence boxed.
    #[error("{0}")]
    Draw(Box<dyn std::error::Error + Send + Sync>),
    /// The PNG could not be encoded.
    #[error("{0}")]
    Png(#[from] png::EncodingError),
    /// The scene a figure shows could not be made.
    #[error("{0}")]
    Scene(#[from] crate::scene::SourceError),
    /// The run of a figure's scene produced none.
    #[error("the round produced no scene")]
    NoScene,
    /// The figure review found what a referee would send back (a covey defect: please report
    /// it); the study's tables were written before it.
    #[error("the figure review failed: {0}")]
    Review(String),
}

/// A plotters drawing error as a [`PlotError`] (for `map_err`).
pub fn draw_err<E: std::error::Error + Send + Sync + 'static>(
    e: DrawingAreaErrorKind<E>,
) -> PlotError {
    PlotError::Draw(Box::new(e))
}

/// The plots' font, shipped under `assets/fonts/`.
static FONT: &[u8] = crate::assets::DEJAVU_SANS;

pub(super) fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The font is shipped and valid; a failure here is a build defect.
        plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
            .map_err(|_| ())
            .expect("assets/fonts/DejaVuSans.ttf is a valid font");
    });
}

/// Pixels per inch of the PNGs (and the unit of the SVGs' view box).
pub const DPI: f64 = 300.0;

/// Tick labels and legend entries, points.
pub const TEXT_PT: f64 = 8.0;
/// Axis labels, points.
pub const LABEL_PT: f64 = 9.0;

/// A journal's figure width.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Width {
    /// One column, 3.5 in: `NAME.{svg,png}`.
    Single,
    /// Both columns, 7.16 in: `NAME_wide.{svg,png}`.
    Double,
}

impl Width {
    /// Both widths, in the order they are written.
    pub const ALL: [Width; 2] = [Width::Single, Width::Double];

    /// The width in inches.
    pub fn inches(self) -> f64 {
        match self {
            Width::Single => 3.5,
            Width::Double => 7.16,
        }
    }

    /// The width in pixels at [`DPI`].
    pub fn px(self) -> u32 {
        px(self.inches())
    }

    /// What follows `NAME` in the file name.
    pub fn suffix(self) -> &'static str {
        match self {
            Width::Single => "",
            Width::Double => "_wide",
        }
    }
}

/// `inches` in pixels at [`DPI`].
pub fn px(inches: f64) -> u32 {
    (inches * DPI).round() as u32
}

/// A length of `points` (1/72 in) in pixels at [`DPI`].
pub fn pt(points: f64) -> i32 {
    (points / 72.0 * DPI).round() as i32
}

/// The shipped font at `points` (plotters sizes a font by 1.24 em; the SVG's `font-size` comes
/// out as exactly `points` at the figure's printed size).
pub fn font(points: f64) -> FontDesc<'static> {
    ("sans-serif", points / 72.0 * DPI * 1.24).into_font()
}

/// The Okabe–Ito palette without its yellow (too light on white): blue, vermillion, bluish
/// green, orange, reddish purple, sky blue, black.
pub const PALETTE: [RGBColor; 7] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(230, 159, 0),
    RGBColor(204, 121, 167),
    RGBColor(86, 180, 233),
    RGBColor(0, 0, 0),
];

/// Grey for what is not part of any group (free UAVs, reference lines).
pub const GREY: RGBColor = RGBColor(140, 140, 140);

/// The `i`-th palette colour (cycling).
pub fn color(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// Tick positions for `[lo, hi]`: steps of 1, 2 or 5 × 10^k giving at most `max` ticks, whole
/// numbers only when `integer`; with the decimals their labels need.
pub fn ticks(lo: f64, hi: f64, integer: bool, max: usize) -> (Vec<f64>, usize) {
    let span = (hi - lo).max(f64::MIN_POSITIVE);
    let raw = span / max.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let mut step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| span / s <= max as f64)
        .unwrap_or(10.0 * mag);
    if integer {
        step = step.max(1.0).round();
    }
    let decimals = if integer {
        0
    } else {
        (-step.log10().floor()).max(0.0) as usize
    };
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    let v = (first..=last).map(|k| k as f64 * step).collect();
    (v, decimals)
}

/// A tick label: `v` with `decimals` decimals, `−0` written `0`.
pub fn tick_label(v: f64, decimals: usize) -> String {
    let s = format!("{v:.decimals$}");
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        s.trim_start_matches('-').to_string()
    } else {
        s.replacen('-', "−", 1)
    }
}

/// A continuous axis whose ticks are exactly the given values (see [`ticks`]), formatted by the
/// plot's own label formatter.
#[derive(Clone)]
pub struct Axis {
    inner: plotters::coord::types::RangedCoordf64,
    ticks: Vec<f64>,
}

impl Axis {
    /// `[lo, hi]` with ticks at `ticks`.
    pub fn new(lo: f64, hi: f64, ticks: Vec<f64>) -> Self {
        Axis {
            inner: (lo..hi).into(),
            ticks,
        }
    }
}

impl plotters::coord::ranged1d::Ranged for Axis {
    type FormatOption = plotters::coord::ranged1d::DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        self.inner.map(value, limit)
    }

    fn key_points<Hint: plotters::coord::ranged1d::KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            Vec::new()
        } else {
            self.ticks.clone()
        }
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.inner.range()
    }
}

/// A figure that can be drawn at either width.
pub trait Drawing {
    /// Its size in pixels at `width`.
    fn size(&self, width: Width) -> (u32, u32);
    /// Draws it on `root` (already of [`Drawing::size`]).
    fn draw<DB: DrawingBackend<ErrorType: 'static>>(
        &self,
        root: &DrawingArea<DB, Shift>,
        width: Width,
    ) -> Result<(), PlotError>;
    /// The legend entries it draws (the figure review checks each is drawn); none by default.
    fn legend(&self) -> Vec<String> {
        Vec::new()
    }
}

/// The figure as SVG text at `width`, sized in inches (the view box in pixels at [`DPI`]).
pub fn svg<D: Drawing>(d: &D, width: Width) -> Result<String, PlotError> {
    register_font();
    let (w, h) = d.size(width);
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, (w, h)).into_drawing_area();
        d.draw(&root, width)?;
        root.present().map_err(draw_err)?;
    }
    let from = format!("width=\"{w}\" height=\"{h}\"");
    let to = format!(
        "width=\"{}in\" height=\"{}in\"",
        w as f64 / DPI,
        h as f64 / DPI
    );
    Ok(s.replacen(&from, &to, 1))
}

/// The figure as PNG bytes at `width`, 300 dpi.
pub fn png<D: Drawing>(d: &D, width: Width) -> Result<Vec<u8>, PlotError> {
    register_font();
    let (w, h) = d.size(width);
    let mut rgb = vec![255u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        d.draw(&root, width)?;
        root.present().map_err(draw_err)?;
    }
    encode_png(w, h, &rgb)
}

/// Writes `dir/stem.{png,svg}` (3.5 in) and `dir/stem_wide.{png,svg}` (7.16 in) atomically;
/// returns the paths.
pub fn write<D: Drawing>(d: &D, dir: &Path, stem: &str) -> Result<Vec<PathBuf>, StudyError> {
    let mut out = Vec::new();
    for width in Width::ALL {
        let png_path = dir.join(format!("{stem}{}.png", width.suffix()));
        let svg_path = dir.join(format!("{stem}{}.svg", width.suffix()));
        let fail = |path: &Path| {
            let path = path.to_path_buf();
            move |source| StudyError::Plot { path, source }
        };
        let problems = review::review(d, width)
            .map_err(fail(&png_path))?
            .problems();
        if !problems.is_empty() {
            return Err(fail(&png_path)(PlotError::Review(problems.join("; "))));
        }
        let png = png(d, width).map_err(fail(&png_path))?;
        let svg = svg(d, width).map_err(fail(&svg_path))?;
        write_atomic(&png_path, &png)?;
        write_atomic(&svg_path, svg.as_bytes())?;
        out.extend([png_path, svg_path]);
    }
    Ok(out)
}

/// RGB8 pixels to PNG bytes, marked 300 dpi.
pub fn encode_png(w: u32, h: u32, rgb: &[u8]) -> Result<Vec<u8>, PlotError> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        // 300 dpi = 11 811 pixels per metre.
        let ppm = (DPI / 0.0254).round() as u32;
        enc.set_pixel_dims(Some(png::PixelDimensions {
            xppu: ppm,
            yppu: ppm,
            unit: png::Unit::Meter,
        }));
        let mut wr = enc.write_header()?;
        wr.write_image_data(rgb)?;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integer_axes_get_whole_ticks() {
        // Rounds 1..30: steps of 5 (at most 7 ticks), no decimals.
        let (t, d) = ticks(0.5, 30.5, true, 7);
        assert_eq!(t, vec![5.0, 10.0, 15.0, 20.0, 25.0, 30.0]);
        assert_eq!(d, 0);
        // Rounds 1..5: never 2.5.
        let (t, _) = ticks(0.8, 5.2, true, 7);
        assert_eq!(t, vec![1.0, 2.0, 3.0, 4.0, 5.0]);
        // 1..2 on an integer axis with room for 7 ticks: 1 and 2 only.
        assert_eq!(ticks(0.9, 2.1, true, 7).0, vec![1.0, 2.0]);
        // A continuous axis 0..1: steps of 0.2, one decimal.
        let (t, d) = ticks(0.0, 1.0, false, 6);
        assert_eq!(t.len(), 6);
        assert_eq!(d, 1);
        assert_eq!(tick_label(-0.0, 1), "0.0");
        assert_eq!(tick_label(-0.5, 1), "−0.5");
    }

    #[test]
    fn sizes_follow_the_journal_widths() {
        assert_eq!(Width::Single.px(), 1050);
        assert_eq!(Width::Double.px(), 2148);
        // 8 pt at 300 dpi is 33 px.
        assert_eq!(pt(8.0), 33);
    }
}
