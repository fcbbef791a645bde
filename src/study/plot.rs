//! Line plots with spread bands, as PNG and SVG, drawn by plotters with the font shipped in
//! `assets/fonts/` (DejaVu Sans, registered with plotters' `ab_glyph` backend): no system font
//! and no GPU needed.

use super::StudyError;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// The plots' font, shipped under `assets/fonts/`.
static FONT: &[u8] = crate::assets::DEJAVU_SANS;

fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The font is shipped and valid; a failure here is a build defect.
        plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
            .map_err(|_| ())
            .expect("assets/fonts/DejaVuSans.ttf is a valid font");
    });
}

/// One line of a plot.
#[derive(Clone, Debug, Default)]
pub struct Series {
    /// Legend entry.
    pub name: String,
    /// `(x, y)` in drawing order.
    pub points: Vec<(f64, f64)>,
    /// Optional spread band `(x, low, high)`, drawn translucent under the line.
    pub band: Vec<(f64, f64, f64)>,
    /// Draw a marker at each point.
    pub markers: bool,
    /// Dashed-looking thin line (drawn thinner, for e.g. selfish UAVs or fitted lines).
    pub thin: bool,
}

/// A line plot.
#[derive(Clone, Debug, Default)]
pub struct LinePlot {
    /// Title.
    pub title: String,
    /// x axis label.
    pub x_label: String,
    /// y axis label.
    pub y_label: String,
    /// The lines.
    pub series: Vec<Series>,
    /// A horizontal reference line (e.g. E.F. = 1).
    pub reference_y: Option<f64>,
}

const COLORS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

/// Pixel size of every plot.
pub const SIZE: (u32, u32) = (800, 500);

impl LinePlot {
    fn ranges(&self) -> ((f64, f64), (f64, f64)) {
        let mut xs = Vec::new();
        let mut ys = Vec::new();
        for s in &self.series {
            for &(x, y) in &s.points {
                xs.push(x);
                ys.push(y);
            }
            for &(x, lo, hi) in &s.band {
                xs.push(x);
                ys.push(lo);
                ys.push(hi);
            }
        }
        ys.extend(self.reference_y);
        let span = |v: &[f64]| {
            let lo = v
                .iter()
                .copied()
                .filter(|x| x.is_finite())
                .fold(f64::INFINITY, f64::min);
            let hi = v
                .iter()
                .copied()
                .filter(|x| x.is_finite())
                .fold(f64::NEG_INFINITY, f64::max);
            if !lo.is_finite() {
                return (0.0, 1.0);
            }
            let pad = if hi > lo {
                0.05 * (hi - lo)
            } else {
                0.5_f64.max(lo.abs() * 0.1)
            };
            (lo - pad, hi + pad)
        };
        (span(&xs), span(&ys))
    }

    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), String> {
        let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        root.fill(&WHITE).map_err(e)?;
        let ((x0, x1), (y0, y1)) = self.ranges();
        let mut chart = ChartBuilder::on(&root)
            .caption(&self.title, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(65)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_desc(self.x_label.as_str())
            .y_desc(self.y_label.as_str())
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(e)?;
        if let Some(r) = self.reference_y {
            chart
                .draw_series(LineSeries::new(
                    [(x0, r), (x1, r)],
                    BLACK.mix(0.4).stroke_width(1),
                ))
                .map_err(e)?;
        }
        for (i, s) in self.series.iter().enumerate() {
            let color = COLORS[i % COLORS.len()];
            if !s.band.is_empty() {
                let mut poly: Vec<(f64, f64)> = s.band.iter().map(|b| (b.0, b.2)).collect();
                poly.extend(s.band.iter().rev().map(|b| (b.0, b.1)));
                chart
                    .draw_series(std::iter::once(Polygon::new(
                        poly,
                        color.mix(0.18).filled(),
                    )))
                    .map_err(e)?;
            }
            let width = if s.thin { 1 } else { 2 };
            chart
                .draw_series(LineSeries::new(
                    s.points.iter().copied(),
                    color.stroke_width(width),
                ))
                .map_err(e)?
                .label(s.name.as_str())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(width))
                });
            if s.markers {
                chart
                    .draw_series(s.points.iter().map(|&p| Circle::new(p, 3, color.filled())))
                    .map_err(e)?;
            }
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.5))
            .label_font(("sans-serif", 14))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(e)?;
        root.present().map_err(e)?;
        Ok(())
    }

    /// The plot as SVG text.
    pub fn svg(&self) -> Result<String, String> {
        register_font();
        let mut s = String::new();
        self.draw(SVGBackend::with_string(&mut s, SIZE).into_drawing_area())?;
        Ok(s)
    }

    /// The plot as PNG bytes.
    pub fn png(&self) -> Result<Vec<u8>, String> {
        register_font();
        let (w, h) = SIZE;
        let mut rgb = vec![255u8; (w * h * 3) as usize];
        self.draw(BitMapBackend::with_buffer(&mut rgb, SIZE).into_drawing_area())?;
        encode_png(w, h, &rgb)
    }

    /// Writes `dir/stem.png` and `dir/stem.svg` atomically; returns both paths.
    pub fn write(&self, dir: &Path, stem: &str) -> Result<Vec<PathBuf>, StudyError> {
        let png_path = dir.join(format!("{stem}.png"));
        let svg_path = dir.join(format!("{stem}.svg"));
        let fail = |path: &Path| {
            let path = path.to_path_buf();
            move |message| StudyError::Plot { path, message }
        };
        let png = self.png().map_err(fail(&png_path))?;
        let svg = self.svg().map_err(fail(&svg_path))?;
        write_bytes_atomic(&png_path, &png)?;
        write_bytes_atomic(&svg_path, svg.as_bytes())?;
        Ok(vec![png_path, svg_path])
    }
}

/// Plots side by side in one image (e.g. a figure's panels (a) and (b)), each [`SIZE`].
#[derive(Clone, Debug, Default)]
pub struct Figure {
    /// The panels, left to right.
    pub panels: Vec<LinePlot>,
}

impl Figure {
    fn size(&self) -> (u32, u32) {
        (SIZE.0 * self.panels.len().max(1) as u32, SIZE.1)
    }

    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), String> {
        let areas = root.split_evenly((1, self.panels.len().max(1)));
        for (panel, area) in self.panels.iter().zip(areas) {
            panel.draw(area)?;
        }
        Ok(())
    }

    /// Writes `dir/stem.png` and `dir/stem.svg` atomically; returns both paths.
    pub fn write(&self, dir: &Path, stem: &str) -> Result<Vec<PathBuf>, StudyError> {
        register_font();
        let png_path = dir.join(format!("{stem}.png"));
        let svg_path = dir.join(format!("{stem}.svg"));
        let fail = |path: &Path| {
            let path = path.to_path_buf();
            move |message| StudyError::Plot { path, message }
        };
        let (w, h) = self.size();
        let mut rgb = vec![255u8; (w * h * 3) as usize];
        self.draw(BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area())
            .map_err(fail(&png_path))?;
        let png = encode_png(w, h, &rgb).map_err(fail(&png_path))?;
        let mut svg = String::new();
        self.draw(SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area())
            .map_err(fail(&svg_path))?;
        write_bytes_atomic(&png_path, &png)?;
        write_bytes_atomic(&svg_path, svg.as_bytes())?;
        Ok(vec![png_path, svg_path])
    }
}

/// RGB8 pixels to PNG bytes.
pub fn encode_png(w: u32, h: u32, rgb: &[u8]) -> Result<Vec<u8>, String> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut wr = enc.write_header().map_err(|e| e.to_string())?;
        wr.write_image_data(rgb).map_err(|e| e.to_string())?;
    }
    Ok(out)
}

/// Writes bytes through a temporary file and a rename.
pub fn write_bytes_atomic(path: &Path, bytes: &[u8]) -> Result<(), StudyError> {
    let tmp = path.with_extension("tmp");
    std::fs::write(&tmp, bytes)
        .and_then(|_| std::fs::rename(&tmp, path))
        .map_err(|source| StudyError::Io {
            path: path.to_path_buf(),
            source,
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_plot_renders_to_png_and_svg_with_the_shipped_font() {
        let p = LinePlot {
            title: "test".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            series: vec![Series {
                name: "a".into(),
                points: vec![(0.0, 1.0), (1.0, 2.0)],
                band: vec![(0.0, 0.5, 1.5), (1.0, 1.5, 2.5)],
                markers: true,
                thin: false,
            }],
            reference_y: Some(1.0),
        };
        let png = p.png().unwrap();
        assert_eq!(&png[1..4], b"PNG");
        let svg = p.svg().unwrap();
        assert!(svg.starts_with("<svg") && svg.contains("test"));
    }
}
