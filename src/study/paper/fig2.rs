//! Fig. 2 as the paper draws it: the coalitions of run 0's first operation round in the field,
//! seen from above with axes in metres (`fig2_coalitions.{svg,png}`, vector, by plotters). One
//! marker per UAV labelled `S_i{U_j}` (a free UAV `U_j`), the labels placed so that none overlaps
//! another label or a marker; leaders ringed, selfish UAVs drawn as triangles, members joined to
//! their target, targets as squares (filled: done; crossed: failed) and the base, with a legend
//! and Table 1 of `S1` as an inset beside the map. The same round in perspective is a scene render
//! for print (`fig2_scene.png`, feature `render`).
//!
//! Reads a [`Scene`] (plain data); must not depend on the renderer.

use crate::model::TaskId;
use crate::scene::{Scene, SceneUav, TargetStatus};
use crate::study::plot::{
    color, draw_err, font, pt, px, tick_label, ticks, Axis, Drawing, PlotError, Width, GREY,
    LABEL_PT, TEXT_PT,
};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// Fig. 2: the scene of one round, drawn from above.
pub struct Fig2<'a> {
    /// The round's scene.
    pub scene: &'a Scene,
}

/// A box in pixels: `(x0, y0, x1, y1)`.
type Box2 = (i32, i32, i32, i32);

fn overlap_area(a: Box2, b: Box2) -> i64 {
    let w = (a.2.min(b.2) - a.0.max(b.0)).max(0) as i64;
    let h = (a.3.min(b.3) - a.1.max(b.1)).max(0) as i64;
    w * h
}

/// Places boxes of `sizes` next to the anchors `at` (pixels) so that none overlaps another or
/// an obstacle, inside `bounds`: for each in turn, the first free spot among eight directions
/// at distances `clear`, `clear + gap`, …, else the spot with the least overlap. Returns each
/// box and whether it sits beyond the first ring (then a leader line is drawn). Deterministic.
pub fn place_labels(
    at: &[(i32, i32)],
    sizes: &[(i32, i32)],
    obstacles: &[Box2],
    bounds: Box2,
    clear: i32,
    gap: i32,
) -> Vec<(Box2, bool)> {
    let mut placed: Vec<Box2> = Vec::new();
    let mut out = Vec::new();
    for (&(x, y), &(w, h)) in at.iter().zip(sizes) {
        let mut best: Option<(i64, Box2, bool)> = None;
        'rings: for ring in 1..=6 {
            let d = clear + gap * (ring - 1);
            // Right, left, above, below, then the diagonals.
            let spots = [
                (x + d, y - h / 2),
                (x - d - w, y - h / 2),
                (x - w / 2, y - d - h),
                (x - w / 2, y + d),
                (x + d, y - d - h),
                (x - d - w, y - d - h),
                (x + d, y + d),
                (x - d - w, y + d),
            ];
            for (bx, by) in spots {
                let b = (bx, by, bx + w, by + h);
                let outside = b.0 < bounds.0 || b.1 < bounds.1 || b.2 > bounds.2 || b.3 > bounds.3;
                let cost: i64 = placed
                    .iter()
                    .chain(obstacles)
                    .map(|o| overlap_area(b, *o))
                    .sum::<i64>()
                    + if outside { i64::MAX / 4 } else { 0 };
                if best.is_none_or(|(c, _, _)| cost < c) {
                    best = Some((cost, b, ring > 1));
                }
                if cost == 0 {
                    break 'rings;
                }
            }
        }
        if let Some((_, b, far)) = best {
            placed.push(b);
            out.push((b, far));
        }
    }
    out
}

/// The label of a UAV: `S1{U3}` for a member of coalition 1, `U7` for a free UAV.
pub fn uav_label(u: &SceneUav) -> String {
    match u.coalition {
        Some(task) => format!("S{task}{{U{}}}", u.id),
        None => format!("U{}", u.id),
    }
}

impl Fig2<'_> {
    /// The palette index of coalition `task` (coalitions in the scene's order).
    fn coalition_color(&self, task: TaskId) -> RGBColor {
        let i = self
            .scene
            .coalitions
            .iter()
            .position(|c| c.task == task)
            .unwrap_or(0);
        color(i)
    }

    /// The map's data bounds `(x0, x1, y0, y1)`, metres, with room around every item, stretched
    /// to the aspect `w / h` so that a metre is as long on both axes.
    fn bounds(&self, w: f64, h: f64) -> (f64, f64, f64, f64) {
        let s = self.scene;
        let pts = s
            .uavs
            .iter()
            .map(|u| u.position)
            .chain(s.targets.iter().map(|t| t.position))
            .chain([s.base]);
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for p in pts {
            x0 = x0.min(p.x);
            x1 = x1.max(p.x);
            y0 = y0.min(p.y);
            y1 = y1.max(p.y);
        }
        if x0 > x1 {
            (x0, x1, y0, y1) = (-1.0, 1.0, -1.0, 1.0);
        }
        let pad = 0.12 * (x1 - x0).max(y1 - y0).max(1.0);
        // The whole field's edge is in view (a figure that cuts the field's circle reads as a
        // field that ends there).
        let edge = 1.03 * s.field.radius_m;
        let (mut x0, mut x1, mut y0, mut y1) = (
            (x0 - pad).min(-edge),
            (x1 + pad).max(edge),
            (y0 - pad).min(-edge),
            (y1 + pad).max(edge),
        );
        let (dx, dy) = (x1 - x0, y1 - y0);
        if dx / dy < w / h {
            let grow = (dy * w / h - dx) / 2.0;
            x0 -= grow;
            x1 += grow;
        } else {
            let grow = (dx * h / w - dy) / 2.0;
            y0 -= grow;
            y1 += grow;
        }
        (x0, x1, y0, y1)
    }

    fn draw_map<DB: DrawingBackend<ErrorType: 'static>>(
        &self,
        root: &DrawingArea<DB, Shift>,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<(), PlotError> {
        let s = self.scene;
        let (aw, ah) = area.dim_in_pixel();
        let (xa, ya) = (pt(38.0), pt(TEXT_PT * 1.3 + LABEL_PT * 1.3 + 5.0));
        let (m_top, m_right) = (pt(4.0), pt(6.0));
        let (x0, x1, y0, y1) = self.bounds(
            (aw as i32 - xa - m_right) as f64,
            (ah as i32 - ya - m_top) as f64,
        );
        let (xt, xd) = ticks(x0, x1, false, 6);
        let (yt, yd) = ticks(y0, y1, false, 6);
        let mut chart = ChartBuilder::on(area)
            .margin_top(m_top)
            .margin_right(m_right)
            .x_label_area_size(ya)
            .y_label_area_size(xa)
            .build_cartesian_2d(Axis::new(x0, x1, xt.clone()), Axis::new(y0, y1, yt.clone()))
            .map_err(draw_err)?;
        let fx = |v: &f64| tick_label(*v, xd);
        let fy = |v: &f64| tick_label(*v, yd);
        chart
            .configure_mesh()
            .x_desc("east, m")
            .y_desc("north, m")
            .x_labels(xt.len())
            .y_labels(yt.len())
            .x_label_formatter(&fx)
            .y_label_formatter(&fy)
            .label_style(font(TEXT_PT))
            .axis_desc_style(font(LABEL_PT))
            .bold_line_style(BLACK.mix(0.08).stroke_width(pt(0.4) as u32))
            .light_line_style(TRANSPARENT)
            .axis_style(BLACK.stroke_width(pt(0.6) as u32))
            .set_all_tick_mark_size(pt(2.5))
            .draw()
            .map_err(draw_err)?;
        // The field's edge, where it is in view.
        let r = s.field.radius_m;
        let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
        for k in 0..=360 {
            let a = std::f64::consts::TAU * k as f64 / 360.0;
            let (x, y) = (r * a.cos(), r * a.sin());
            if x >= x0 && x <= x1 && y >= y0 && y <= y1 {
                if let Some(run) = runs.last_mut() {
                    run.push((x, y));
                }
            } else if runs.last().is_some_and(|run| !run.is_empty()) {
                runs.push(Vec::new());
            }
        }
        for run in runs.into_iter().filter(|run| run.len() > 1) {
            chart
                .draw_series(DashedLineSeries::new(
                    run,
                    pt(2.0),
                    pt(2.0),
                    GREY.stroke_width(pt(0.5) as u32),
                ))
                .map_err(draw_err)?;
        }
        let at = |p: glam::DVec3| chart.backend_coord(&(p.x, p.y));
        // Members to their target.
        for c in &s.coalitions {
            let Some(t) = s.targets.iter().find(|t| t.id == c.task) else {
                continue;
            };
            let col = self.coalition_color(c.task);
            for m in &c.members {
                if let Some(u) = s.uavs.iter().find(|u| u.id == *m) {
                    root.draw(&PathElement::new(
                        vec![at(u.position), at(t.position)],
                        col.mix(0.6).stroke_width(pt(0.6) as u32),
                    ))
                    .map_err(draw_err)?;
                }
            }
        }
        let plot = chart.plotting_area();
        let (px0, py0) = plot.get_base_pixel();
        let (pw, ph) = plot.dim_in_pixel();
        let bounds = (px0, py0, px0 + pw as i32, py0 + ph as i32);
        self.draw_marks(root, &at, Vec::new(), bounds)
    }

    /// Draws the base, the targets and the UAVs at their view positions `at`, then the targets'
    /// and UAVs' labels placed without overlap inside `bounds`, clear of the markers and of
    /// `obstacles` (whatever else the view has drawn).
    fn draw_marks<DB: DrawingBackend<ErrorType: 'static>>(
        &self,
        root: &DrawingArea<DB, Shift>,
        at: &dyn Fn(glam::DVec3) -> (i32, i32),
        mut obstacles: Vec<Box2>,
        bounds: Box2,
    ) -> Result<(), PlotError> {
        let s = self.scene;
        let r_uav = pt(2.6);
        // The base.
        let b = at(s.base);
        draw_base(root, b, pt(3.5)).map_err(draw_err)?;
        obstacles.push((b.0 - pt(4.0), b.1 - pt(4.0), b.0 + pt(4.0), b.1 + pt(4.0)));
        // Targets.
        let mut anchors = Vec::new();
        let mut texts = Vec::new();
        for t in &s.targets {
            let p = at(t.position);
            draw_target(root, p, pt(3.2), t.status).map_err(draw_err)?;
            obstacles.push((p.0 - pt(3.5), p.1 - pt(3.5), p.0 + pt(3.5), p.1 + pt(3.5)));
            anchors.push(p);
            texts.push(format!("T{}", t.id));
        }
        // UAVs.
        for u in &s.uavs {
            let p = at(u.position);
            let col = u.coalition.map_or(GREY, |t| self.coalition_color(t));
            draw_uav(root, p, r_uav, col, u.leader, u.selfish).map_err(draw_err)?;
            let o = r_uav + pt(1.5);
            obstacles.push((p.0 - o, p.1 - o, p.0 + o, p.1 + o));
            anchors.push(p);
            texts.push(uav_label(u));
        }
        let style = TextStyle::from(font(TEXT_PT)).pos(Pos::new(HPos::Left, VPos::Top));
        let sizes: Vec<(i32, i32)> = texts
            .iter()
            .map(|t| {
                root.estimate_text_size(t, &style)
                    .map(|(w, h)| (w as i32, h as i32))
            })
            .collect::<Result<_, _>>()
            .map_err(draw_err)?;
        let boxes = place_labels(&anchors, &sizes, &obstacles, bounds, pt(5.0), pt(3.5));
        for ((text, &anchor), (bx, far)) in texts.iter().zip(&anchors).zip(boxes) {
            if far {
                let cx = anchor.0.clamp(bx.0, bx.2);
                let cy = anchor.1.clamp(bx.1, bx.3);
                root.draw(&PathElement::new(
                    vec![anchor, (cx, cy)],
                    BLACK.mix(0.5).stroke_width(pt(0.4) as u32),
                ))
                .map_err(draw_err)?;
            }
            root.draw_text(text, &style, (bx.0, bx.1))
                .map_err(draw_err)?;
        }
        Ok(())
    }

    /// The legend, one entry a row from the top of `area`.
    fn draw_legend<DB: DrawingBackend<ErrorType: 'static>>(
        &self,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<(), PlotError> {
        let columns = 1usize;
        let s = self.scene;
        let style = TextStyle::from(font(TEXT_PT)).pos(Pos::new(HPos::Left, VPos::Center));
        let row = pt(TEXT_PT * 1.45);
        let (aw, _) = area.dim_in_pixel();
        let sym = pt(6.0);
        let col_w = (aw as i32 - sym) / columns.max(1) as i32;
        let mut entries: Vec<(String, Symbol)> = s
            .coalitions
            .iter()
            .map(|c| {
                (
                    format!("member of S{} (task T{})", c.task, c.task),
                    Symbol::Member(self.coalition_color(c.task)),
                )
            })
            .collect();
        entries.extend([
            ("free UAV".to_string(), Symbol::Free),
            ("leader (ringed)".to_string(), Symbol::Leader),
            ("selfish UAV (triangle)".to_string(), Symbol::Selfish),
            (
                "target, task done".to_string(),
                Symbol::Target(TargetStatus::Done),
            ),
            (
                "target, task failed".to_string(),
                Symbol::Target(TargetStatus::Failed),
            ),
            ("base station".to_string(), Symbol::Base),
        ]);
        let per_col = entries.len().div_ceil(columns.max(1));
        let top = pt(8.0);
        for (k, (text, symbol)) in entries.iter().enumerate() {
            let (c, r) = (k / per_col, k % per_col);
            let p = (sym + c as i32 * col_w, top + r as i32 * row);
            match *symbol {
                Symbol::Member(col) => draw_uav(area, p, pt(2.6), col, false, false),
                Symbol::Free => draw_uav(area, p, pt(2.6), GREY, false, false),
                Symbol::Leader => draw_uav(area, p, pt(2.6), GREY, true, false),
                Symbol::Selfish => draw_uav(area, p, pt(2.6), GREY, false, true),
                Symbol::Target(st) => draw_target(area, p, pt(3.2), st),
                Symbol::Base => draw_base(area, p, pt(3.5)),
            }
            .map_err(draw_err)?;
            area.draw_text(text, &style, (p.0 + pt(7.0), p.1))
                .map_err(draw_err)?;
        }
        Ok(())
    }

    /// Table 1 of `S1` from the top of `area`.
    fn draw_table<DB: DrawingBackend<ErrorType: 'static>>(
        &self,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<(), PlotError> {
        let s = self.scene;
        let style = TextStyle::from(font(TEXT_PT)).pos(Pos::new(HPos::Left, VPos::Center));
        let row = pt(TEXT_PT * 1.45);
        let (aw, _) = area.dim_in_pixel();
        let sym = pt(6.0);
        let mut y = pt(8.0);
        // Table 1 of S1.
        let Some(s1) = s.coalitions.iter().find(|c| c.task == TaskId(1)) else {
            return Ok(());
        };
        area.draw_text(&format!("Table 1: {}", s1.label()), &style, (sym, y))
            .map_err(draw_err)?;
        y += row;
        let cols = [sym, sym + (aw as i32 - sym) * 2 / 5];
        let col_w = (aw as i32 - cols[1]) / 3;
        let right = TextStyle::from(font(TEXT_PT)).pos(Pos::new(HPos::Right, VPos::Center));
        let header = ["resource", "R", "τ", "R/τ"];
        for (k, h) in header.iter().enumerate() {
            if k == 0 {
                area.draw_text(h, &style, (cols[0], y)).map_err(draw_err)?;
            } else {
                area.draw_text(h, &right, (cols[1] + col_w * k as i32 - pt(4.0), y))
                    .map_err(draw_err)?;
            }
        }
        area.draw(&PathElement::new(
            vec![(sym, y + row / 2), (aw as i32 - pt(4.0), y + row / 2)],
            BLACK.stroke_width(pt(0.5) as u32),
        ))
        .map_err(draw_err)?;
        y += row;
        for r in &s1.table {
            let name = s
                .resource_names
                .get(r.resource)
                .cloned()
                .unwrap_or_else(|| format!("#{}", r.resource));
            area.draw_text(&name, &style, (cols[0], y))
                .map_err(draw_err)?;
            for (k, v) in [r.available, r.required, r.ratio].iter().enumerate() {
                area.draw_text(
                    &format!("{v:.2}"),
                    &right,
                    (cols[1] + col_w * (k as i32 + 1) - pt(4.0), y),
                )
                .map_err(draw_err)?;
            }
            y += row;
        }
        area.draw_text(
            &format!("E.F. {:.2}", s1.efficiency_factor),
            &style,
            (cols[0], y),
        )
        .map_err(draw_err)?;
        Ok(())
    }
}

/// A legend symbol.
#[derive(Clone, Copy)]
enum Symbol {
    Member(RGBColor),
    Free,
    Leader,
    Selfish,
    Target(TargetStatus),
    Base,
}

/// A UAV: a filled circle (selfish: a triangle), ringed when it leads.
fn draw_uav<DB: DrawingBackend<ErrorType: 'static>>(
    area: &DrawingArea<DB, Shift>,
    p: (i32, i32),
    r: i32,
    col: RGBColor,
    leader: bool,
    selfish: bool,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    if selfish {
        let h = r + r / 3;
        area.draw(&Polygon::new(
            vec![(p.0, p.1 - h), (p.0 - h, p.1 + r), (p.0 + h, p.1 + r)],
            col.filled(),
        ))?;
        area.draw(&PathElement::new(
            vec![
                (p.0, p.1 - h),
                (p.0 - h, p.1 + r),
                (p.0 + h, p.1 + r),
                (p.0, p.1 - h),
            ],
            BLACK.stroke_width(pt(0.4) as u32),
        ))?;
    } else {
        area.draw(&Circle::new(p, r, col.filled()))?;
        area.draw(&Circle::new(p, r, BLACK.stroke_width(pt(0.4) as u32)))?;
    }
    if leader {
        area.draw(&Circle::new(
            p,
            r + pt(1.6),
            BLACK.stroke_width(pt(0.6) as u32),
        ))?;
    }
    Ok(())
}

/// A target: a square, filled when done, crossed when failed, hollow otherwise.
fn draw_target<DB: DrawingBackend<ErrorType: 'static>>(
    area: &DrawingArea<DB, Shift>,
    p: (i32, i32),
    r: i32,
    status: TargetStatus,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let corners = [(p.0 - r, p.1 - r), (p.0 + r, p.1 + r)];
    let line = BLACK.stroke_width(pt(0.6) as u32);
    area.draw(&Rectangle::new(corners, WHITE.filled()))?;
    match status {
        TargetStatus::Done => area.draw(&Rectangle::new(corners, BLACK.filled()))?,
        TargetStatus::Failed => {
            area.draw(&PathElement::new(
                vec![(p.0 - r, p.1 - r), (p.0 + r, p.1 + r)],
                line,
            ))?;
            area.draw(&PathElement::new(
                vec![(p.0 - r, p.1 + r), (p.0 + r, p.1 - r)],
                line,
            ))?;
        }
        _ => {}
    }
    area.draw(&Rectangle::new(corners, line))
}

/// The base: a black diamond.
fn draw_base<DB: DrawingBackend<ErrorType: 'static>>(
    area: &DrawingArea<DB, Shift>,
    p: (i32, i32),
    r: i32,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    area.draw(&Polygon::new(
        vec![
            (p.0, p.1 - r),
            (p.0 + r, p.1),
            (p.0, p.1 + r),
            (p.0 - r, p.1),
        ],
        BLACK.filled(),
    ))
}

impl Drawing for Fig2<'_> {
    fn size(&self, width: Width) -> (u32, u32) {
        match width {
            Width::Single => (width.px(), px(5.0)),
            Width::Double => (width.px(), px(3.6)),
        }
    }

    fn draw<DB: DrawingBackend<ErrorType: 'static>>(
        &self,
        root: &DrawingArea<DB, Shift>,
        width: Width,
    ) -> Result<(), PlotError> {
        root.fill(&WHITE).map_err(draw_err)?;
        let (map, legend, table) = match width {
            Width::Single => {
                let (map, side) = root.split_vertically(px(3.4) as i32);
                let (legend, table) = side.split_horizontally(px(1.75) as i32);
                (map, legend, table)
            }
            Width::Double => {
                let (map, side) = root.split_horizontally(px(4.6) as i32);
                let (legend, table) = side.split_vertically(px(1.75) as i32);
                (map, legend, table)
            }
        };
        self.draw_map(root, &map)?;
        self.draw_legend(&legend)?;
        self.draw_table(&table)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn overlaps(a: Box2, b: Box2) -> bool {
        a.0 < b.2 && b.0 < a.2 && a.1 < b.3 && b.1 < a.3
    }

    #[test]
    fn a_crowded_scene_draws_at_both_widths() {
        // 60 UAVs, no coalition: every label still gets a box, and both widths draw.
        let scene = Scene::synthetic_swarm(60);
        let fig = Fig2 { scene: &scene };
        for w in Width::ALL {
            let svg = crate::study::plot::svg(&fig, w).unwrap();
            assert!(svg.contains("east, m"));
            assert!(svg.matches("U1").count() >= 1);
        }
        // An empty scene (no UAV, target or coalition) is drawn, not a panic.
        let mut empty = scene.clone();
        empty.uavs.clear();
        empty.targets.clear();
        empty.coalitions.clear();
        assert!(crate::study::plot::svg(&Fig2 { scene: &empty }, Width::Single).is_ok());
    }

    #[test]
    fn labels_do_not_overlap_each_other_or_the_markers() {
        // Five markers stacked on one spot: every label finds its own place.
        let at = vec![(100, 100); 5];
        let sizes = vec![(60, 20); 5];
        let obstacles = vec![(92, 92, 108, 108)];
        let boxes = place_labels(&at, &sizes, &obstacles, (0, 0, 400, 400), 10, 12);
        assert_eq!(boxes.len(), 5);
        for (i, a) in boxes.iter().enumerate() {
            assert!(!overlaps(a.0, obstacles[0]), "label {i} on the marker");
            for b in &boxes[i + 1..] {
                assert!(!overlaps(a.0, b.0), "labels overlap: {a:?} {b:?}");
            }
        }
    }
}
