//! The figure review (issue 49): every figure is drawn once more on a backend that records what
//! it draws instead of painting it, and checked as a referee would read it: every text (tick,
//! axis label, legend entry, tag) lies wholly inside the canvas, every legend entry the figure
//! declares is drawn, and every filled shape (bands, bars, swatches) lies inside the canvas.
//! [`super::write`] reviews each figure at both widths before writing it, so a figure that fails
//! is an error naming it and what is wrong, never a quietly clipped label.

use super::{Drawing, PlotError, Width};
use plotters::prelude::*;
use plotters_backend::{
    text_anchor::{HPos, VPos},
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingErrorKind,
};

/// A text as drawn: its string and its box on the canvas, pixels.
#[derive(Clone, Debug, PartialEq)]
pub struct DrawnText {
    /// The text.
    pub text: String,
    /// Its box's lowest corner (left, top).
    pub min: (i32, i32),
    /// Its box's highest corner (right, bottom).
    pub max: (i32, i32),
}

/// What a figure drew at one width.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Review {
    /// The canvas, pixels.
    pub size: (u32, u32),
    /// Every text, in drawing order.
    pub texts: Vec<DrawnText>,
    /// Every filled shape's bounding box (min, max).
    pub fills: Vec<((i32, i32), (i32, i32))>,
    /// The legend entries the figure declares ([`Drawing::legend`]).
    pub legend: Vec<String>,
}

impl Review {
    /// What a referee would send back, one line each; empty when the figure passes.
    pub fn problems(&self) -> Vec<String> {
        let (w, h) = (self.size.0 as i32, self.size.1 as i32);
        let inside = |min: (i32, i32), max: (i32, i32)| {
            // One pixel of slack for the rasteriser's rounding.
            min.0 >= -1 && min.1 >= -1 && max.0 <= w + 1 && max.1 <= h + 1
        };
        let mut out = Vec::new();
        for t in &self.texts {
            if !t.text.trim().is_empty() && !inside(t.min, t.max) {
                out.push(format!(
                    "the text \"{}\" runs past the {w}×{h} canvas (it spans {:?} to {:?})",
                    t.text, t.min, t.max
                ));
            }
        }
        for name in &self.legend {
            if !self.texts.iter().any(|t| &t.text == name) {
                out.push(format!("the legend entry \"{name}\" is not drawn"));
            }
        }
        for &(min, max) in &self.fills {
            if !inside(min, max) {
                out.push(format!(
                    "a filled shape spans {min:?} to {max:?}, outside the {w}×{h} canvas"
                ));
            }
        }
        out
    }
}

/// Draws `d` at `width` on the recording backend.
pub fn review<D: Drawing>(d: &D, width: Width) -> Result<Review, PlotError> {
    super::register_font();
    let (w, h) = d.size(width);
    let mut rec = Recorder {
        review: Review {
            size: (w, h),
            legend: d.legend(),
            ..Review::default()
        },
    };
    {
        let root = (&mut rec).into_drawing_area();
        d.draw(&root, width)?;
        root.present().map_err(super::draw_err)?;
    }
    Ok(rec.review)
}

/// The recording backend.
struct Recorder {
    review: Review,
}

/// A recording never fails.
#[derive(Debug)]
struct Never;

impl std::fmt::Display for Never {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("the figure review's recorder failed")
    }
}

impl std::error::Error for Never {}

fn bounds(points: impl IntoIterator<Item = BackendCoord>) -> Option<((i32, i32), (i32, i32))> {
    points.into_iter().fold(None, |acc, (x, y)| {
        Some(match acc {
            None => ((x, y), (x, y)),
            Some(((a, b), (c, d))) => ((a.min(x), b.min(y)), (c.max(x), d.max(y))),
        })
    })
}

impl DrawingBackend for &mut Recorder {
    type ErrorType = Never;

    fn get_size(&self) -> (u32, u32) {
        self.review.size
    }

    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<Never>> {
        Ok(())
    }

    fn present(&mut self) -> Result<(), DrawingErrorKind<Never>> {
        Ok(())
    }

    fn draw_pixel(
        &mut self,
        _: BackendCoord,
        _: BackendColor,
    ) -> Result<(), DrawingErrorKind<Never>> {
        Ok(())
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        a: BackendCoord,
        b: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Never>> {
        if fill && style.color().alpha > 0.0 {
            // The background fill covers the canvas exactly; anything else is checked.
            self.review.fills.extend(bounds([a, b]));
        }
        Ok(())
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Never>> {
        if style.color().alpha > 0.0 {
            self.review.fills.extend(bounds(vert));
        }
        Ok(())
    }

    fn draw_text<T: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &T,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<Never>> {
        if style.color().alpha == 0.0 {
            return Ok(());
        }
        let ((x0, y0), (x1, y1)) = style
            .layout_box(text)
            .map_err(|e| DrawingErrorKind::FontError(Box::new(e)))?;
        let (width, height) = (x1 - x0, y1 - y0);
        // As plotters' own `draw_text` places it: the anchor, then the rotation about `pos`.
        let dx = match style.anchor().h_pos {
            HPos::Left => 0,
            HPos::Right => -width,
            HPos::Center => -width / 2,
        };
        let dy = match style.anchor().v_pos {
            VPos::Top => 0,
            VPos::Center => -height / 2,
            VPos::Bottom => -height,
        };
        let t = style.transform();
        let corners = [(0, 0), (width, 0), (0, height), (width, height)].map(|(x, y)| {
            let (x, y) = t.transform(x + dx, y + dy);
            (pos.0 + x, pos.1 + y)
        });
        if let Some((min, max)) = bounds(corners) {
            self.review.texts.push(DrawnText {
                text: text.to_string(),
                min,
                max,
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::super::{LinePlot, Series};
    use super::*;

    fn plot(y_label: &str, names: usize) -> LinePlot {
        LinePlot {
            x_label: "coalition size (UAVs)".into(),
            y_label: y_label.into(),
            series: (0..names)
                .map(|k| Series {
                    name: format!("direct, point r 0.5 m, orca, 10 m/s, setting {k}"),
                    points: vec![(2.0, 0.0), (4.0, 1.0), (6.0, 2.5)],
                    band: vec![(2.0, 0.0, 1.2), (4.0, 0.2, 2.0), (6.0, 1.0, 4.0)],
                    ..Default::default()
                })
                .collect(),
            x_integer: true,
            y_floor: Some(0.0),
            ..Default::default()
        }
    }

    #[test]
    fn a_house_style_plot_passes_at_both_widths_with_a_long_legend() {
        for width in Width::ALL {
            let r = review(&plot("near misses per task", 8), width).unwrap();
            assert_eq!(r.problems(), Vec::<String>::new(), "{width:?}");
            assert!(r.texts.iter().any(|t| t.text == "near misses per task"));
            assert_eq!(r.legend.len(), 8);
        }
    }

    #[test]
    fn a_clipped_text_a_missing_entry_and_a_shape_outside_are_each_reported() {
        let mut r = review(&plot("y", 1), Width::Single).unwrap();
        assert!(r.problems().is_empty());
        r.texts.push(DrawnText {
            text: "near misses per tas".into(),
            min: (-40, 10),
            max: (20, 300),
        });
        r.legend.push("not drawn".into());
        r.fills.push(((0, 0), (5000, 10)));
        let p = r.problems();
        assert_eq!(p.len(), 3, "{p:?}");
        assert!(p[0].contains("runs past") && p[1].contains("not drawn"));
        assert!(p[2].contains("outside"));
    }
}
