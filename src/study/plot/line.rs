//! Line plots in the house style (see the parent module): spread bands drawn first, then the
//! reference line, the lines, error bars and markers; the legend in rows below the axes; integer
//! ticks where an axis is integer. A [`Figure`] stacks its panels at one-column width and sets
//! them side by side at two-column width.

use super::{
    color, draw_err, font, pt, px, tick_label, ticks, Axis, Drawing, PlotError, Width, GREY,
    LABEL_PT, TEXT_PT,
};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// How a series' line is drawn.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Line {
    /// A plain 1 pt line.
    #[default]
    Solid,
    /// A bold dashed line: the series the figure is about (e.g. the selfish UAVs).
    Emphasis,
    /// A thin dashed line: a fitted line or a guide.
    Fit,
    /// No line: markers and error bars only.
    Hidden,
}

impl Line {
    /// Its stroke width, points, and its dash and gap lengths (`None`: solid), so that the
    /// legend's swatch is drawn as the line is.
    fn stroke(self) -> Option<(f64, Option<(f64, f64)>)> {
        match self {
            Line::Solid => Some((1.0, None)),
            Line::Emphasis => Some((1.8, Some((4.0, 2.0)))),
            Line::Fit => Some((0.7, Some((2.5, 1.5)))),
            Line::Hidden => None,
        }
    }
}

/// One line of a plot.
#[derive(Clone, Debug, Default)]
pub struct Series {
    /// Legend entry (empty: none).
    pub name: String,
    /// `(x, y)` in drawing order.
    pub points: Vec<(f64, f64)>,
    /// Optional spread band `(x, low, high)`, drawn translucent under every line.
    pub band: Vec<(f64, f64, f64)>,
    /// Optional capped error bars `(x, low, high)`.
    pub errors: Vec<(f64, f64, f64)>,
    /// Draw a marker at each point.
    pub markers: bool,
    /// How the line is drawn.
    pub line: Line,
    /// Palette index (`None`: the series' position in the plot), so that one method keeps its
    /// colour across panels.
    pub color: Option<usize>,
    /// Marks points of another series (a bound's unproven sizes): drawn at its own x, never
    /// moved apart from the others.
    pub anchored: bool,
}

/// A line plot (one panel). No title: the caption goes in the study's report.
#[derive(Clone, Debug, Default)]
pub struct LinePlot {
    /// Panel tag drawn at the top left, e.g. `(a)` (empty: none).
    pub tag: String,
    /// x axis label.
    pub x_label: String,
    /// y axis label.
    pub y_label: String,
    /// The lines.
    pub series: Vec<Series>,
    /// A horizontal reference line (e.g. E.F. = 1).
    pub reference_y: Option<f64>,
    /// The x axis counts whole things (rounds, UAVs): whole-number ticks only.
    pub x_integer: bool,
    /// The y axis counts whole things.
    pub y_integer: bool,
    /// Fixed y range (e.g. a share in `[0, 1]`); `None`: the data's, padded.
    pub y_range: Option<(f64, f64)>,
    /// The y axis of a magnitude starts here (0: counts, rates, speeds), whatever the data.
    pub y_floor: Option<f64>,
}

/// A legend swatch's length, points: three dashes of a dashed line.
const SWATCH_PT: f64 = 18.0;

/// The height of one panel, inches, at each width.
fn panel_height_in(width: Width) -> f64 {
    match width {
        Width::Single => 2.6,
        Width::Double => 3.0,
    }
}

impl LinePlot {
    fn ranges(&self) -> ((f64, f64), (f64, f64)) {
        let mut xs = Vec::new();
        let mut ys = Vec::new();
        for s in &self.series {
            for &(x, y) in &s.points {
                xs.push(x);
                ys.push(y);
            }
            for &(x, lo, hi) in s.band.iter().chain(&s.errors) {
                xs.push(x);
                ys.push(lo);
                ys.push(hi);
            }
        }
        ys.extend(self.reference_y);
        let span = |v: &[f64]| {
            let finite = || v.iter().copied().filter(|x| x.is_finite());
            let lo = finite().fold(f64::INFINITY, f64::min);
            let hi = finite().fold(f64::NEG_INFINITY, f64::max);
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
        let y = self.y_range.unwrap_or_else(|| {
            let (lo, hi) = span(&ys);
            match self.y_floor {
                Some(f) => (f, hi.max(f + 1e-9)),
                None => (lo, hi),
            }
        });
        (span(&xs), y)
    }

    fn color_of(&self, i: usize) -> RGBColor {
        color(self.series[i].color.unwrap_or(i))
    }

    /// Draws the panel into `area`, keeping room for at least `legend_rows` legend rows (so that
    /// panels side by side share their axes' height).
    fn draw_on<DB: DrawingBackend<ErrorType: 'static>>(
        &self,
        area: &DrawingArea<DB, Shift>,
        legend_rows: usize,
    ) -> Result<(), PlotError> {
        let (w, h) = area.dim_in_pixel();
        let legend = self.legend_rows(w)?;
        let legend_h = legend.len().max(legend_rows) as i32 * pt(TEXT_PT * 1.5) + pt(2.0);
        let (plot_area, legend_area) = area.split_vertically(h as i32 - legend_h);
        let ((x0, x1), (y0, y1)) = self.ranges();
        let (xt, xd) = ticks(x0, x1, self.x_integer, if w < px(3.0) { 6 } else { 8 });
        let (yt, yd) = ticks(y0, y1, self.y_integer, 6);
        let y_label_w = yt
            .iter()
            .map(|&v| {
                area.estimate_text_size(&tick_label(v, yd), &TextStyle::from(font(TEXT_PT)))
                    .map_or(0, |s| s.0)
            })
            .max()
            .unwrap_or(0) as i32;
        let tag_room = if self.tag.is_empty() { 4.0 } else { 12.0 };
        let mut chart = ChartBuilder::on(&plot_area)
            .margin_top(pt(tag_room))
            .margin_right(pt(8.0))
            .margin_left(pt(2.0))
            .x_label_area_size(pt(TEXT_PT * 1.3 + LABEL_PT * 1.3 + 5.0))
            .y_label_area_size(y_label_w + pt(LABEL_PT * 1.3 + 7.0))
            .build_cartesian_2d(Axis::new(x0, x1, xt.clone()), Axis::new(y0, y1, yt.clone()))
            .map_err(draw_err)?;
        let fmt_x = |v: &f64| tick_label(*v, xd);
        let fmt_y = |v: &f64| tick_label(*v, yd);
        chart
            .configure_mesh()
            .x_desc(self.x_label.as_str())
            .y_desc(self.y_label.as_str())
            .x_labels(xt.len())
            .y_labels(yt.len())
            .x_label_formatter(&fmt_x)
            .y_label_formatter(&fmt_y)
            .label_style(font(TEXT_PT))
            .axis_desc_style(font(LABEL_PT))
            .bold_line_style(BLACK.mix(0.1).stroke_width(pt(0.4) as u32))
            .light_line_style(TRANSPARENT)
            .axis_style(BLACK.stroke_width(pt(0.6) as u32))
            .set_all_tick_mark_size(pt(2.5))
            .draw()
            .map_err(draw_err)?;
        if !self.tag.is_empty() {
            area.draw_text(
                &self.tag,
                &font(LABEL_PT).into_text_style(area),
                (pt(2.0), pt(2.0)),
            )
            .map_err(draw_err)?;
        }
        // Bands first, so that no band tints a line. Series whose bands are identical (the
        // same interval around the same zero counts, say) share one grey band: drawn once per
        // series they would stack into an opaque block of the last one's colour.
        let keys: Vec<Vec<[u64; 3]>> = self
            .series
            .iter()
            .map(|s| {
                s.band
                    .iter()
                    .map(|&(x, lo, hi)| [x.to_bits(), lo.to_bits(), hi.to_bits()])
                    .collect()
            })
            .collect();
        for (i, s) in self.series.iter().enumerate() {
            // Drawn once, by the first series with this band.
            if s.band.is_empty() || keys[..i].contains(&keys[i]) {
                continue;
            }
            let shared = keys[i + 1..].contains(&keys[i]);
            let colour = if shared { GREY } else { self.color_of(i) };
            let mut poly: Vec<(f64, f64)> = s.band.iter().map(|b| (b.0, b.2)).collect();
            // A magnitude's band stops at its floor (a small sample's interval may pass it).
            let floor = self.y_floor.unwrap_or(f64::NEG_INFINITY);
            poly.extend(s.band.iter().rev().map(|b| (b.0, b.1.max(floor))));
            chart
                .draw_series(std::iter::once(Polygon::new(
                    poly,
                    colour.mix(0.2).filled(),
                )))
                .map_err(draw_err)?;
        }
        if let Some(r) = self.reference_y {
            chart
                .draw_series(DashedLineSeries::new(
                    [(x0, r), (x1, r)],
                    pt(3.0),
                    pt(2.0),
                    GREY.stroke_width(pt(0.6) as u32),
                ))
                .map_err(draw_err)?;
        }
        self.draw_lines(&mut chart, x1 - x0, y1 - y0)?;
        self.draw_legend(&legend_area, &legend)
    }

    /// Every series' line, error bars and markers (`x_span`, `y_span`: the axes' extents, for
    /// the bars' caps and [`LinePlot::dodge`]).
    fn draw_lines<DB: DrawingBackend<ErrorType: 'static>>(
        &self,
        chart: &mut ChartContext<'_, DB, Cartesian2d<super::Axis, super::Axis>>,
        x_span: f64,
        y_span: f64,
    ) -> Result<(), PlotError> {
        let (pw, _) = chart.plotting_area().dim_in_pixel();
        let cap = pt(2.0) as f64 * x_span / pw.max(1) as f64;
        let offsets = self.dodge(x_span, y_span);
        for (i, s) in self.series.iter().enumerate() {
            let c = self.color_of(i);
            let dx = offsets[i];
            let pts: Vec<(f64, f64)> = s.points.iter().map(|&(x, y)| (x + dx, y)).collect();
            match s.line.stroke() {
                Some((w, None)) => chart
                    .draw_series(LineSeries::new(pts.clone(), c.stroke_width(pt(w) as u32)))
                    .map(|_| ()),
                Some((w, Some((dash, gap)))) => chart
                    .draw_series(DashedLineSeries::new(
                        pts.clone(),
                        pt(dash),
                        pt(gap),
                        c.stroke_width(pt(w) as u32),
                    ))
                    .map(|_| ()),
                None => Ok(()),
            }
            .map_err(draw_err)?;
            let bar = c.stroke_width(pt(0.7) as u32);
            for &(x, lo, hi) in &s.errors {
                let x = x + dx;
                let lo = lo.max(self.y_floor.unwrap_or(f64::NEG_INFINITY));
                chart
                    .draw_series([
                        PathElement::new(vec![(x, lo), (x, hi)], bar),
                        PathElement::new(vec![(x - cap, lo), (x + cap, lo)], bar),
                        PathElement::new(vec![(x - cap, hi), (x + cap, hi)], bar),
                    ])
                    .map_err(draw_err)?;
            }
            if s.markers {
                chart
                    .draw_series(pts.iter().map(|&p| Circle::new(p, pt(1.8), c.filled())))
                    .map_err(draw_err)?;
            }
        }
        Ok(())
    }

    /// Each series' x offset: none, unless two series with markers or error bars lie on top of
    /// each other (at least half of the x values they share within 1 % of the y range), then
    /// the series with markers or error bars are spread 1.2 % of the x range apart so that each
    /// stays visible; a series drawn as a line alone, or anchored to another's points, keeps its x.
    fn dodge(&self, x_span: f64, y_span: f64) -> Vec<f64> {
        let n = self.series.len();
        let tol = 0.01 * y_span.abs().max(1e-12);
        let visible = |s: &Series| (s.markers || !s.errors.is_empty()) && !s.anchored;
        let overlap = (0..n).any(|i| {
            (i + 1..n).any(|j| {
                let (a, b) = (&self.series[i], &self.series[j]);
                if !(visible(a) && visible(b)) {
                    return false;
                }
                let shared: Vec<bool> = a
                    .points
                    .iter()
                    .filter_map(|&(x, ya)| {
                        let yb = b.points.iter().find(|p| (p.0 - x).abs() < 1e-9)?.1;
                        Some((ya - yb).abs() <= tol)
                    })
                    .collect();
                !shared.is_empty() && 2 * shared.iter().filter(|&&s| s).count() >= shared.len()
            })
        });
        if !overlap {
            return vec![0.0; n];
        }
        // Only the series drawn as points move; a line alone (a bound, a fit) stays at its x.
        let step = 0.012 * x_span;
        (0..n)
            .map(|i| {
                if visible(&self.series[i]) {
                    (i as f64 - (n as f64 - 1.0) / 2.0) * step
                } else {
                    0.0
                }
            })
            .collect()
    }

    /// The legend's rows (series indices), filling `width` pixels left to right, laid out from
    /// the font alone (no drawing area: the figure's size depends on it).
    fn legend_rows(&self, width: u32) -> Result<Vec<Vec<(usize, i32)>>, PlotError> {
        super::register_font();
        let mut rows: Vec<Vec<(usize, i32)>> = Vec::new();
        let mut x = pt(4.0);
        for (i, s) in self.series.iter().enumerate() {
            if s.name.is_empty() {
                continue;
            }
            let text_w = font(TEXT_PT)
                .box_size(&s.name)
                .map_err(|e| PlotError::Draw(Box::new(e)))?
                .0 as i32;
            let entry = pt(SWATCH_PT + 4.0) + text_w + pt(8.0);
            if rows.is_empty() || (x + entry > width as i32 && x > pt(4.0)) {
                rows.push(Vec::new());
                x = pt(4.0);
            }
            if let Some(r) = rows.last_mut() {
                r.push((i, x));
            }
            x += entry;
        }
        Ok(rows)
    }

    /// Inches the panel grows by for legend rows beyond the first at `width_px`, so that a long
    /// legend takes room of its own instead of the axes' (a one-row legend: none).
    fn legend_growth_in(&self, width_px: u32) -> f64 {
        let rows = self.legend_rows(width_px).map_or(0, |r| r.len());
        rows.saturating_sub(1) as f64 * TEXT_PT * 1.5 / 72.0
    }

    fn draw_legend<DB: DrawingBackend<ErrorType: 'static>>(
        &self,
        area: &DrawingArea<DB, Shift>,
        rows: &[Vec<(usize, i32)>],
    ) -> Result<(), PlotError> {
        let row_h = pt(TEXT_PT * 1.5);
        let text = font(TEXT_PT)
            .into_text_style(area)
            .pos(plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Left,
                plotters::style::text_anchor::VPos::Center,
            ));
        for (r, row) in rows.iter().enumerate() {
            let y = r as i32 * row_h + row_h / 2;
            for &(i, x) in row {
                let s = &self.series[i];
                let c = self.color_of(i);
                let (a, b) = (x, x + pt(SWATCH_PT));
                if !s.band.is_empty() {
                    area.draw(&Rectangle::new(
                        [(a, y - pt(3.0)), (b, y + pt(3.0))],
                        c.mix(0.2).filled(),
                    ))
                    .map_err(draw_err)?;
                }
                // The swatch is the line as drawn: its width, dashes and gaps, a dash centred
                // under the marker so that the gaps either side stay visible.
                if let Some((w, dashes)) = s.line.stroke() {
                    let style = c.stroke_width(pt(w) as u32);
                    let (dash, gap) = dashes.map_or((b - a, 0), |(d, g)| (pt(d), pt(g)));
                    let period = (dash + gap).max(1);
                    let mid = (a + b) / 2;
                    let mut p = a + (mid - dash / 2 - a).rem_euclid(period) - period;
                    while p < b {
                        let (from, to) = (p.max(a), (p + dash.max(1)).min(b));
                        if to > from {
                            area.draw(&PathElement::new(vec![(from, y), (to, y)], style))
                                .map_err(draw_err)?;
                        }
                        p += period;
                    }
                }
                if !s.errors.is_empty() {
                    let m = (a + b) / 2;
                    area.draw(&PathElement::new(
                        vec![(m, y - pt(3.0)), (m, y + pt(3.0))],
                        c.stroke_width(pt(0.7) as u32),
                    ))
                    .map_err(draw_err)?;
                }
                if s.markers {
                    area.draw(&Circle::new(((a + b) / 2, y), pt(1.8), c.filled()))
                        .map_err(draw_err)?;
                }
                area.draw_text(&s.name, &text, (b + pt(3.0), y))
                    .map_err(draw_err)?;
            }
        }
        Ok(())
    }

    /// Writes the plot as `dir/stem{,_wide}.{png,svg}`; returns the paths.
    pub fn write(&self, dir: &Path, stem: &str) -> Result<Vec<PathBuf>, super::StudyError> {
        super::write(self, dir, stem)
    }
}

impl Drawing for LinePlot {
    fn legend(&self) -> Vec<String> {
        self.series
            .iter()
            .filter(|s| !s.name.is_empty())
            .map(|s| s.name.clone())
            .collect()
    }

    fn size(&self, width: Width) -> (u32, u32) {
        let grow = self.legend_growth_in(width.px());
        (width.px(), px(panel_height_in(width) + grow))
    }

    fn draw<DB: DrawingBackend<ErrorType: 'static>>(
        &self,
        root: &DrawingArea<DB, Shift>,
        _width: Width,
    ) -> Result<(), PlotError> {
        root.fill(&WHITE).map_err(draw_err)?;
        self.draw_on(root, 0)
    }
}

/// Panels of one figure: stacked at one-column width, side by side at two-column width.
#[derive(Clone, Debug, Default)]
pub struct Figure {
    /// The panels, top to bottom (left to right).
    pub panels: Vec<LinePlot>,
}

impl Figure {
    /// Writes the figure as `dir/stem{,_wide}.{png,svg}`; returns the paths.
    pub fn write(&self, dir: &Path, stem: &str) -> Result<Vec<PathBuf>, super::StudyError> {
        super::write(self, dir, stem)
    }
}

impl Drawing for Figure {
    fn legend(&self) -> Vec<String> {
        self.panels.iter().flat_map(|p| p.legend()).collect()
    }

    fn size(&self, width: Width) -> (u32, u32) {
        let k = self.panels.len().max(1);
        match width {
            // Stacked panels split the height evenly: each gets the room the fullest legend needs.
            Width::Single => {
                let grow = self
                    .panels
                    .iter()
                    .map(|p| p.legend_growth_in(width.px()))
                    .fold(0.0, f64::max);
                (width.px(), px(k as f64 * (panel_height_in(width) + grow)))
            }
            Width::Double => {
                let each = width.px() / k as u32;
                let grow = self
                    .panels
                    .iter()
                    .map(|p| p.legend_growth_in(each))
                    .fold(0.0, f64::max);
                (width.px(), px(panel_height_in(width) + grow))
            }
        }
    }

    fn draw<DB: DrawingBackend<ErrorType: 'static>>(
        &self,
        root: &DrawingArea<DB, Shift>,
        width: Width,
    ) -> Result<(), PlotError> {
        root.fill(&WHITE).map_err(draw_err)?;
        let k = self.panels.len().max(1);
        let areas = match width {
            Width::Single => root.split_evenly((k, 1)),
            Width::Double => root.split_evenly((1, k)),
        };
        // Side by side, every panel keeps as much legend room as the fullest one.
        let rows = match width {
            Width::Single => 0,
            Width::Double => {
                let mut rows = 0;
                for (panel, area) in self.panels.iter().zip(&areas) {
                    rows = rows.max(panel.legend_rows(area.dim_in_pixel().0)?.len());
                }
                rows
            }
        };
        for (panel, area) in self.panels.iter().zip(&areas) {
            panel.draw_on(area, rows)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::super::{png, svg};
    use super::*;

    pub(super) fn plot() -> LinePlot {
        LinePlot {
            tag: "(a)".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            series: vec![Series {
                name: "a".into(),
                points: vec![(0.0, 1.0), (1.0, 2.0)],
                band: vec![(0.0, 0.5, 1.5), (1.0, 1.5, 2.5)],
                markers: true,
                ..Default::default()
            }],
            reference_y: Some(1.0),
            x_integer: true,
            ..Default::default()
        }
    }

    #[test]
    fn a_plot_renders_to_png_and_svg_in_inches() {
        let p = plot();
        let png = png(&p, Width::Single).unwrap();
        assert_eq!(&png[1..4], b"PNG");
        let svg = svg(&p, Width::Single).unwrap();
        assert!(svg.starts_with("<svg width=\"3.5in\" height=\"2.6in\" viewBox=\"0 0 1050 780\""));
        // Tick and legend text is 8 pt, axis labels 9 pt.
        assert!(svg.contains("font-size=\"33.33333333333333\""), "8 pt text");
        assert!(svg.contains("font-size=\"37.5\""), "9 pt text");
        // The band is drawn before the line: its polygon comes first in the file.
        let band = svg
            .find("<polygon opacity=\"0.2\" fill=\"#0072B2\"")
            .unwrap();
        let line = svg.find("stroke=\"#0072B2\"").unwrap();
        assert!(band < line);
    }

    #[test]
    fn the_legend_wraps_below_the_axes() {
        let mut p = plot();
        for k in 0..8 {
            p.series.push(Series {
                name: format!("a rather long legend entry {k}"),
                points: vec![(0.0, 0.0)],
                ..Default::default()
            });
        }
        let svg1 = svg(&p, Width::Single).unwrap();
        assert!(svg1.contains("a rather long legend entry 7"));
        let root_rows = p.legend_rows(1050).unwrap().len();
        assert!(root_rows >= 3, "{root_rows} rows");
    }

    #[test]
    fn overlapping_markers_move_apart_and_an_anchored_mark_stays_on_its_line() {
        let marks = |name: &str| Series {
            name: name.into(),
            points: vec![(0.0, 1.0), (1.0, 2.0)],
            markers: true,
            ..Default::default()
        };
        let mut p = plot();
        p.series = vec![
            marks("a"),
            marks("b"),
            Series {
                anchored: true,
                ..marks("the bound's unproven sizes")
            },
        ];
        let dx = p.dodge(1.0, 1.0);
        assert!(dx[0] != dx[1], "{dx:?}");
        assert_eq!(dx[2], 0.0);
        // Anchored marks alone do not count as overlapping: nothing moves.
        p.series[1].anchored = true;
        assert_eq!(p.dodge(1.0, 1.0), vec![0.0; 3]);
    }
}
