//! Text over the 3-D view, through egui's painter: the paper's Fig. 2 coalition labels
//! (`S1{U1,U3}`) at each leader, `U3`/`T1` ids for small scenes (`U5*` for a selfish UAV), the
//! frame's title and a caption (a video's latest event); the legend, when asked, has its own
//! column beside the view ([`super::legend`]). The window and the offscreen path call the same
//! [`paint`], so the PNG carries the same labels.
//!
//! Labels are decluttered ([`layout`]): the title and the caption are placed first, then
//! coalition labels, target ids and UAV ids, each at the first of a ring of positions around what
//! it names that overlaps no label placed before it, no drawn drone, rotor, cone or mast
//! ([`super::geometry::extents`]), and stays in view; where every position touches some
//! geometry, the first that overlaps no label is taken. A label that had to move off its first
//! position gets a leader line back to its thing, and one that finds no free position is not
//! drawn. No two drawn labels overlap. Target ids are boxed so they read on any background.

use super::{geometry, legend, palette, Frame};
use egui::{Align2, Color32, FontId, Painter, Pos2, Rect, Vec2};
use glam::{Mat4, Vec3};

/// At most this many UAVs get `U3` id labels.
pub const ID_LABEL_MAX_UAVS: usize = 64;
/// At most this many coalitions get `S1{..}` labels (the rest would be unreadable).
pub const COALITION_LABEL_MAX: usize = 60;

/// Projects a world point to egui points in a `size_pt` viewport; `None` behind the camera.
pub fn project(clip_from_world: Mat4, p: Vec3, size_pt: [f32; 2]) -> Option<Pos2> {
    let c = clip_from_world * p.extend(1.0);
    if c.w <= 1e-6 {
        return None;
    }
    let n = c.truncate() / c.w;
    if !(0.0..=1.0).contains(&n.z) {
        return None;
    }
    Some(Pos2::new(
        (n.x * 0.5 + 0.5) * size_pt[0],
        (0.5 - n.y * 0.5) * size_pt[1],
    ))
}

/// What a label is of (the order they are placed in).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LabelKind {
    /// The frame's title, top left.
    Title,
    /// The caption, bottom left.
    Caption,
    /// `S1{U1,U3}` above a coalition's leader.
    Coalition,
    /// `T1` beside a target.
    Target,
    /// `U3` beside a UAV.
    Uav,
}

/// A label as placed.
#[derive(Clone, Debug, PartialEq)]
pub struct Placed {
    /// What it labels.
    pub kind: LabelKind,
    /// Its text.
    pub text: String,
    /// Where it is drawn (its box, for boxed labels), egui points.
    pub rect: Rect,
    /// The point it names, when it moved away from it (a leader line is drawn to it).
    pub leader_line: Option<Pos2>,
    colour: Color32,
    font: f32,
    boxed: bool,
}

/// Where a label goes first, beside the thing it names.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Side {
    /// Fixed at its anchor (the title, the caption).
    Fixed(Align2),
    /// Centred above the thing (a coalition's label above its leader).
    Above,
    /// To the right of the thing, centred on it (ids).
    Right,
}

/// One label to place.
struct Want {
    kind: LabelKind,
    text: String,
    colour: Color32,
    font: f32,
    boxed: bool,
    /// What it names on screen: the thing's box (zero-sized at a point); for a fixed label,
    /// its anchor point.
    around: Rect,
    side: Side,
}

/// Where to try a label `text` big beside `around` (first on its `side`), as rects `pad` larger
/// than the text on every side: then a ring of eight positions around the box, four times, each
/// ring further out.
fn candidates(around: Rect, side: Side, text: Vec2, pad: f32) -> Vec<Rect> {
    let size = text + Vec2::splat(2.0 * pad);
    let gap = 3.0;
    let first = match side {
        Side::Fixed(anchor) => return vec![anchor.anchor_size(around.min, text).expand(pad)],
        Side::Above => Align2::CENTER_BOTTOM
            .anchor_size(Pos2::new(around.center().x, around.min.y - gap), size),
        Side::Right => {
            Align2::LEFT_CENTER.anchor_size(Pos2::new(around.max.x + gap, around.center().y), size)
        }
    };
    let mut out = vec![first];
    for ring in 1..=4 {
        let r = ring as f32;
        let b = around.expand(gap * 2.0 * r + (r - 1.0) * 0.5 * size.y);
        let c = b.center();
        let (w, h) = (0.5 * size.x, 0.5 * size.y);
        for at in [
            Pos2::new(c.x, b.min.y - h),
            Pos2::new(b.max.x + w, c.y),
            Pos2::new(b.min.x - w, c.y),
            Pos2::new(c.x, b.max.y + h),
            Pos2::new(b.max.x + w, b.min.y - h),
            Pos2::new(b.min.x - w, b.min.y - h),
            Pos2::new(b.max.x + w, b.max.y + h),
            Pos2::new(b.min.x - w, b.max.y + h),
        ] {
            out.push(Rect::from_center_size(at, size));
        }
    }
    out
}

/// Every label of `frame` in a `size_pt` view, placed so that none overlaps another nor any
/// of the `reserved` boxes (the scale bar's).
pub fn layout(
    painter: &Painter,
    frame: &Frame<'_>,
    size_pt: [f32; 2],
    reserved: &[Rect],
) -> Vec<Placed> {
    let scene = frame.scene;
    let surface = palette::surface(frame.options.theme);
    let fs = font_size(size_pt) * surface.font_scale;
    let mut wants = Vec::new();
    if frame.options.labels {
        wants.push(Want {
            kind: LabelKind::Title,
            text: scene.title.clone(),
            colour: surface.text(),
            font: fs,
            boxed: true,
            around: Rect::from_min_size(Pos2::new(6.0, 6.0), Vec2::ZERO),
            side: Side::Fixed(Align2::LEFT_TOP),
        });
    }
    if let Some(text) = frame.caption {
        wants.push(Want {
            kind: LabelKind::Caption,
            text: text.to_string(),
            colour: surface.text(),
            font: fs,
            boxed: true,
            around: Rect::from_min_size(Pos2::new(6.0, size_pt[1] - 6.0), Vec2::ZERO),
            side: Side::Fixed(Align2::LEFT_BOTTOM),
        });
    }
    let m = frame
        .camera
        .clip_from_world(size_pt[0] / size_pt[1].max(1.0));
    let boxes: Vec<Option<Rect>> = if frame.options.labels {
        geometry::extents(scene, geometry::drawn_uav_size_m(scene, &frame.camera))
            .iter()
            .map(|e| screen_box(m, e, size_pt))
            .collect()
    } else {
        Vec::new()
    };
    let view = Rect::from_min_size(Pos2::ZERO, Vec2::new(size_pt[0], size_pt[1]));
    let solids = Solids::new(boxes.iter().flatten().copied(), view);
    if frame.options.labels {
        point_labels(frame, &boxes, fs, &surface, &mut wants);
    }
    let mut placed: Vec<Placed> = Vec::new();
    let mut taken: Vec<Rect> = reserved.to_vec();
    for w in wants {
        let galley = painter.layout_no_wrap(w.text.clone(), FontId::proportional(w.font), w.colour);
        let pad = if w.boxed { 2.0 } else { 1.0 };
        let options = candidates(w.around, w.side, galley.size(), pad);
        let clear_of =
            |r: &Rect, rects: &[Rect]| !rects.iter().any(|t| t.intersects(r.expand(1.0)));
        let fits = |r: &Rect| view.contains_rect(*r) && clear_of(r, &taken);
        let free = options
            .iter()
            .position(|r| fits(r) && !solids.touch(r.expand(1.0)))
            .or_else(|| options.iter().position(fits));
        let Some(n) = free else {
            continue;
        };
        let rect = options[n];
        taken.push(rect);
        placed.push(Placed {
            kind: w.kind,
            text: w.text,
            rect,
            leader_line: (n > 0).then(|| w.around.clamp(rect.center())),
            colour: w.colour,
            font: w.font,
            boxed: w.boxed,
        });
    }
    placed
}

/// The drawn solids' screen boxes, bucketed in a grid over the view so that a candidate is
/// tested against the few boxes near it, not every drone of a swarm (the window lays labels out
/// every frame).
struct Solids {
    rects: Vec<Rect>,
    /// Per cell, row-major, the indices of the boxes that reach into it.
    cells: Vec<Vec<usize>>,
    columns: usize,
    rows: usize,
}

impl Solids {
    /// The side of a cell, points.
    const CELL: f32 = 48.0;

    fn new(rects: impl Iterator<Item = Rect>, view: Rect) -> Solids {
        let columns = (view.width() / Self::CELL).ceil().max(1.0) as usize;
        let rows = (view.height() / Self::CELL).ceil().max(1.0) as usize;
        let mut s = Solids {
            rects: rects.collect(),
            cells: vec![Vec::new(); columns * rows],
            columns,
            rows,
        };
        for i in 0..s.rects.len() {
            let (cx, cy) = s.span(s.rects[i]);
            for y in cy.clone() {
                for x in cx.clone() {
                    s.cells[y * columns + x].push(i);
                }
            }
        }
        s
    }

    /// The cell columns and rows `r` reaches, clamped to the grid (a box beyond the view lands
    /// in the edge cells, so two rects that intersect always share a cell: the grid only
    /// filters, the test stays exact).
    fn span(
        &self,
        r: Rect,
    ) -> (
        std::ops::RangeInclusive<usize>,
        std::ops::RangeInclusive<usize>,
    ) {
        let cell = |v: f32, n: usize| ((v / Self::CELL).floor().max(0.0) as usize).min(n - 1);
        let x = cell(r.min.x, self.columns)..=cell(r.max.x, self.columns);
        let y = cell(r.min.y, self.rows)..=cell(r.max.y, self.rows);
        (x, y)
    }

    /// Whether `r` intersects any box.
    fn touch(&self, r: Rect) -> bool {
        let (cx, cy) = self.span(r);
        cy.flat_map(|y| cx.clone().map(move |x| y * self.columns + x))
            .any(|c| self.cells[c].iter().any(|&i| self.rects[i].intersects(r)))
    }
}

/// The labels' font size in a `size_pt` view, points.
fn font_size(size_pt: [f32; 2]) -> f32 {
    if size_pt[1] < 300.0 {
        10.0
    } else {
        14.0
    }
}

/// The screen box (egui points) of world box `e`, from its eight corners; `None` when any is
/// behind the camera.
fn screen_box(m: Mat4, e: &geometry::Extent, size_pt: [f32; 2]) -> Option<Rect> {
    let mut r: Option<Rect> = None;
    for k in 0..8 {
        let p = Vec3::new(
            if k & 1 == 0 { e.min.x } else { e.max.x },
            if k & 2 == 0 { e.min.y } else { e.max.y },
            if k & 4 == 0 { e.min.z } else { e.max.z },
        );
        let q = project(m, p, size_pt)?;
        r = Some(r.map_or(Rect::from_min_max(q, q), |r| {
            r.union(Rect::from_min_max(q, q))
        }));
    }
    r
}

/// The coalition, target and UAV labels of `frame`, in the order they are placed, each beside
/// the screen box of what it names (`boxes`: [`geometry::extents`] on screen, `None` where
/// behind the camera).
fn point_labels(
    frame: &Frame<'_>,
    boxes: &[Option<Rect>],
    fs: f32,
    surface: &palette::Surface,
    wants: &mut Vec<Want>,
) {
    let scene = frame.scene;
    let n_uavs = scene.uavs.len();
    // `extents` lists the UAVs, then the targets, then the base.
    let uav_box = |i: usize| boxes[i];
    let target_box = |i: usize| boxes[n_uavs + i];
    let index_of = |id| {
        scene
            .uavs
            .binary_search_by_key(&id, |u: &crate::scene::SceneUav| u.id)
    };
    if scene.coalitions.len() <= COALITION_LABEL_MAX {
        for c in &scene.coalitions {
            let Some(around) = index_of(c.leader).ok().and_then(uav_box) else {
                continue;
            };
            wants.push(Want {
                kind: LabelKind::Coalition,
                text: c.label(),
                colour: surface.ink(palette::coalition(c.colour)),
                font: fs,
                boxed: true,
                around,
                side: Side::Above,
            });
        }
    }
    if !(frame.options.id_labels && n_uavs <= ID_LABEL_MAX_UAVS) {
        return;
    }
    for (i, t) in scene.targets.iter().enumerate() {
        if let Some(around) = target_box(i) {
            wants.push(Want {
                kind: LabelKind::Target,
                text: format!("T{}", t.id),
                colour: surface.ink(surface.status(t.status)),
                font: fs * 0.85,
                boxed: true,
                around,
                side: Side::Right,
            });
        }
    }
    for (i, u) in scene.uavs.iter().enumerate() {
        if let Some(around) = uav_box(i) {
            let (text, colour) = if u.selfish {
                (format!("U{}*", u.id), surface.ink(palette::SELFISH_LABEL))
            } else {
                (format!("U{}", u.id), surface.text())
            };
            wants.push(Want {
                kind: LabelKind::Uav,
                text,
                colour,
                font: fs * 0.8,
                boxed: false,
                around,
                side: Side::Right,
            });
        }
    }
}

/// Paints the labels of `frame` over the 3-D view, and its legend (when asked) in the column
/// beside it: `area` is where the picture goes (egui points; the window's area beside its
/// panels, or the whole image), split by [`legend::split`].
pub fn paint(painter: &Painter, frame: &Frame<'_>, area: Rect) {
    let (view, column) = legend::split(area, &frame.options);
    let size_pt = [view.width(), view.height()];
    let surface = palette::surface(frame.options.theme);
    if let Some(column) = column {
        let fs = font_size(size_pt) * surface.font_scale;
        legend::paint(painter, frame.scene, &surface, column, fs);
    }
    let painter = &painter.with_clip_rect(view);
    let o = view.min.to_vec2();
    let bar = frame
        .options
        .labels
        .then(|| {
            let fs = font_size(size_pt) * surface.font_scale;
            scale_bar_layout(painter, frame, size_pt, fs)
        })
        .flatten();
    let reserved: Vec<Rect> = bar.iter().map(|b| b.rect).collect();
    let placed = layout(painter, frame, size_pt, &reserved);
    if let Some(bar) = bar {
        paint_scale_bar(painter, bar, o, &surface);
    }
    for p in placed {
        let rect = p.rect.translate(o);
        if let Some(at) = p.leader_line {
            let at = at + o;
            painter.line_segment(
                [at, rect.clamp(at)],
                egui::Stroke::new(1.0, p.colour.gamma_multiply(0.7)),
            );
        }
        if p.boxed {
            painter.rect_filled(rect, 2.0, surface.text_box());
        }
        let pad = if p.boxed { 2.0 } else { 1.0 };
        painter.text(
            rect.min + Vec2::splat(pad),
            Align2::LEFT_TOP,
            p.text,
            FontId::proportional(p.font),
            p.colour,
        );
    }
}

/// The scale bar's length (metres) and its width (points) for a view `view_pt` points wide
/// showing `pt_per_m` points per metre: a round length near a sixth of the width.
pub fn scale_bar_length(pt_per_m: f32, view_pt: f32) -> Option<(f64, f32)> {
    if !(pt_per_m > 0.0) || !pt_per_m.is_finite() {
        return None;
    }
    let want_m = f64::from(0.18 * view_pt / pt_per_m);
    let len_m = super::nice_step(0.45 * want_m);
    Some((len_m, (len_m as f32) * pt_per_m))
}

/// `500 m`, `2 km`, `1.5 km`.
fn metres(len_m: f64) -> String {
    if len_m >= 1000.0 {
        format!("{} km", len_m / 1000.0)
    } else if len_m >= 1.0 {
        format!("{len_m:.0} m")
    } else {
        format!("{len_m} m")
    }
}

/// A scale bar laid out at the bottom right of a view: its box, the bar's length in points,
/// its length in words and the "UAVs drawn ×N" note under it.
struct ScaleBar {
    rect: Rect,
    len_pt: f32,
    label: String,
    note: Option<String>,
    font: FontId,
    text_h: f32,
}

/// The inner margin of the scale bar's box, points.
const BAR_PAD: f32 = 4.0;

/// Lays out `frame`'s scale bar in a `size_pt` view (origin at 0, 0): a round length in metres
/// measured where the camera looks (across the screen, so unforeshortened there), and below it
/// how many times larger than their hulls the UAVs are drawn. `None` when the view has no
/// length to show.
fn scale_bar_layout(
    painter: &Painter,
    frame: &Frame<'_>,
    size_pt: [f32; 2],
    fs: f32,
) -> Option<ScaleBar> {
    let m = frame
        .camera
        .clip_from_world(size_pt[0] / size_pt[1].max(1.0));
    let c = frame.camera.target;
    let yaw = frame.camera.yaw_rad;
    let across = Vec3::new(-yaw.sin(), yaw.cos(), 0.0);
    let probe = frame.scene.field.radius_m as f32 * 0.1;
    let a = project(m, c, size_pt)?;
    let b = project(m, c + across * probe, size_pt)?;
    let (len_m, len_pt) = scale_bar_length((b - a).length() / probe, size_pt[0])?;
    let font = FontId::proportional(fs * 0.8);
    let note = geometry::uav_enlargement(
        frame.scene,
        geometry::drawn_uav_size_m(frame.scene, &frame.camera),
    )
    .filter(|k| *k >= 1.5)
    .map(|k| format!("UAVs drawn ×{}", round_factor(k)));
    let text_h = fs * 0.8 * 1.2;
    let note_w = note
        .as_ref()
        .map(|n| {
            painter
                .layout_no_wrap(n.clone(), font.clone(), Color32::WHITE)
                .size()
                .x
        })
        .unwrap_or(0.0);
    let w = len_pt.max(note_w) + 2.0 * BAR_PAD;
    let h = text_h * if note.is_some() { 2.0 } else { 1.0 } + 8.0 + 2.0 * BAR_PAD;
    let rect = Rect::from_min_size(
        Pos2::new(size_pt[0] - w - 6.0, size_pt[1] - h - 6.0),
        Vec2::new(w, h),
    );
    Some(ScaleBar {
        rect,
        len_pt,
        label: metres(len_m),
        note,
        font,
        text_h,
    })
}

/// Paints `bar`, its box moved by `o` (the view's corner).
fn paint_scale_bar(painter: &Painter, bar: ScaleBar, o: Vec2, surface: &palette::Surface) {
    let rect = bar.rect.translate(o);
    painter.rect_filled(rect, 2.0, surface.text_box());
    let ink = surface.text();
    let len_pt = bar.len_pt;
    let x0 = rect.max.x - BAR_PAD - len_pt;
    let y = rect.min.y + BAR_PAD + bar.text_h + 3.0;
    let stroke = egui::Stroke::new(2.0, ink);
    painter.line_segment([Pos2::new(x0, y), Pos2::new(x0 + len_pt, y)], stroke);
    for x in [x0, x0 + len_pt] {
        painter.line_segment([Pos2::new(x, y - 4.0), Pos2::new(x, y + 4.0)], stroke);
    }
    painter.text(
        Pos2::new(x0 + 0.5 * len_pt, y - 3.0),
        Align2::CENTER_BOTTOM,
        bar.label,
        bar.font.clone(),
        ink,
    );
    if let Some(n) = bar.note {
        painter.text(
            Pos2::new(rect.max.x - BAR_PAD, y + 5.0),
            Align2::RIGHT_TOP,
            n,
            bar.font,
            ink,
        );
    }
}

/// A drawn-size factor to two significant digits: 3.4, 40, 120.
fn round_factor(k: f32) -> String {
    if k < 10.0 {
        format!("{:.1}", k)
    } else {
        let p = 10f32.powf(k.log10().floor() - 1.0);
        format!("{:.0}", (k / p).round() * p)
    }
}

#[cfg(test)]
mod scale_tests {
    use super::*;

    #[test]
    fn the_scale_bar_is_a_round_length_near_a_sixth_of_the_view() {
        // 0.5 points per metre in a 960-point view: a sixth is ~350 m, so 200 m or 500 m.
        let (len, pt) = scale_bar_length(0.5, 960.0).unwrap();
        assert!([100.0, 200.0, 500.0].contains(&len), "{len}");
        assert!((pt - len as f32 * 0.5).abs() < 1e-3);
        assert!(pt > 0.05 * 960.0 && pt < 0.25 * 960.0, "{pt}");
        assert_eq!(scale_bar_length(0.0, 960.0), None);
        assert_eq!(metres(1500.0), "1.5 km");
        assert_eq!(metres(200.0), "200 m");
        assert_eq!(round_factor(123.0), "120");
        assert_eq!(round_factor(3.44), "3.4");
        assert_eq!(crate::render::nice_step(0.3), 0.5);
        assert_eq!(crate::render::nice_step(7.0), 10.0);
    }

    #[test]
    fn labels_keep_clear_of_the_scale_bar() {
        use crate::render::{Camera, CameraPreset, DrawOptions, Framing};
        let scene = crate::scene::Scene::synthetic_swarm(40);
        let size_pt = [320.0, 180.0];
        let frame = Frame {
            scene: &scene,
            history: &[],
            camera: Camera::preset(CameraPreset::default(), Framing::Field, &scene, 16.0 / 9.0),
            options: DrawOptions::default(),
            selected: None,
            caption: None,
        };
        let ctx = egui::Context::default();
        ctx.set_fonts(crate::render::egui_fonts());
        let input = egui::RawInput {
            screen_rect: Some(Rect::from_min_size(Pos2::ZERO, Vec2::new(320.0, 180.0))),
            ..Default::default()
        };
        let mut checked = None;
        let mut output = ctx.run_pass(input, |ctx| {
            let painter = ctx.layer_painter(egui::LayerId::background());
            let bar = scale_bar_layout(&painter, &frame, size_pt, font_size(size_pt))
                .expect("a scale bar");
            let free = layout(&painter, &frame, size_pt, &[]);
            let kept = layout(&painter, &frame, size_pt, &[bar.rect]);
            checked = Some((
                free.iter().filter(|p| p.rect.intersects(bar.rect)).count(),
                kept.iter().filter(|p| p.rect.intersects(bar.rect)).count(),
            ));
        });
        output.textures_delta.clear();
        let (free, kept) = checked.expect("the pass ran");
        // The swarm's labels crowd the bar's corner when nothing reserves it.
        assert!(
            free > 0,
            "no label reaches the bar's corner: the test shows nothing"
        );
        assert_eq!(kept, 0);
    }
}
