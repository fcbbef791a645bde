//! Text over the 3-D view, through egui's painter: the paper's Fig. 2 coalition labels
//! (`S1{U1,U3}`) at each leader, `U3`/`T1` ids for small scenes (`U5*` for a selfish UAV), the
//! frame's title, a caption (a video's latest event) and, when asked, the legend. The window and
//! the offscreen path call the same [`paint`], so the PNG carries the same labels.
//!
//! Labels are decluttered ([`layout`]): the title, the caption and the legend are placed first,
//! then coalition labels, target ids and UAV ids, each at the first of a ring of positions
//! around its point that overlaps nothing placed before it and stays in view; a label that had
//! to move off its first position gets a leader line back to its point, and one that finds no
//! free position is not drawn. No two drawn labels overlap.

use super::{palette, Frame};
use crate::model::TaskId;
use crate::scene::{Scene, TargetStatus};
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

/// One label to place.
struct Want {
    kind: LabelKind,
    text: String,
    colour: Color32,
    font: f32,
    boxed: bool,
    /// The named point; the label's first position is `anchor` at `at`.
    at: Pos2,
    anchor: Align2,
}

/// Where to try a label whose text is `text` big, named at `at` (first the preferred `anchor`),
/// as rects `pad` larger than the text on every side.
fn candidates(at: Pos2, anchor: Align2, text: Vec2, pad: f32) -> Vec<Rect> {
    let first = anchor.anchor_size(at, text).expand(pad);
    let size = text + Vec2::splat(2.0 * pad);
    let mut out = vec![first];
    let gap = 6.0;
    for ring in 1..=4 {
        let r = ring as f32;
        let dx = size.x * 0.5 + gap * r;
        let dy = size.y * 0.5 + gap * r;
        let c = at;
        for (ox, oy) in [
            (0.0, -dy - size.y * (r - 1.0)),
            (dx, 0.0),
            (-dx, 0.0),
            (0.0, dy + size.y * (r - 1.0)),
            (dx, -dy),
            (-dx, -dy),
            (dx, dy),
            (-dx, dy),
        ] {
            out.push(Rect::from_center_size(c + Vec2::new(ox, oy), size));
        }
    }
    out
}

/// Every label of `frame` in a `size_pt` viewport, placed so that none overlaps another.
pub fn layout(painter: &Painter, frame: &Frame<'_>, size_pt: [f32; 2]) -> Vec<Placed> {
    layout_with_legend(painter, frame, size_pt).0
}

/// [`layout`], and the legend (when asked) whose corner the labels kept clear.
fn layout_with_legend(
    painter: &Painter,
    frame: &Frame<'_>,
    size_pt: [f32; 2],
) -> (Vec<Placed>, Option<Legend>) {
    let scene = frame.scene;
    let small = size_pt[1] < 300.0;
    let fs = if small { 10.0 } else { 14.0 };
    let mut wants = Vec::new();
    if frame.options.labels {
        wants.push(Want {
            kind: LabelKind::Title,
            text: scene.title.clone(),
            colour: Color32::from_gray(230),
            font: fs,
            boxed: true,
            at: Pos2::new(6.0, 6.0),
            anchor: Align2::LEFT_TOP,
        });
    }
    if let Some(text) = frame.caption {
        wants.push(Want {
            kind: LabelKind::Caption,
            text: text.to_string(),
            colour: Color32::from_gray(230),
            font: fs,
            boxed: true,
            at: Pos2::new(6.0, size_pt[1] - 6.0),
            anchor: Align2::LEFT_BOTTOM,
        });
    }
    if frame.options.labels {
        point_labels(frame, size_pt, fs, &mut wants);
    }
    let view = Rect::from_min_size(Pos2::ZERO, Vec2::new(size_pt[0], size_pt[1]));
    let mut placed: Vec<Placed> = Vec::new();
    let legend = frame
        .options
        .legend
        .then(|| legend(painter, scene, size_pt, fs));
    let mut taken: Vec<Rect> = legend.iter().map(|l| l.rect).collect();
    for w in wants {
        let galley = painter.layout_no_wrap(w.text.clone(), FontId::proportional(w.font), w.colour);
        let pad = if w.boxed { 2.0 } else { 0.0 };
        let text = galley.size();
        let fixed = matches!(w.kind, LabelKind::Title | LabelKind::Caption);
        let options = if fixed {
            vec![w.anchor.anchor_size(w.at, text).expand(pad)]
        } else {
            candidates(w.at, w.anchor, text, pad)
        };
        let free = options.iter().enumerate().find(|(_, r)| {
            view.contains_rect(**r) && !taken.iter().any(|t| t.intersects(r.expand(1.0)))
        });
        let Some((n, &rect)) = free else {
            continue;
        };
        taken.push(rect);
        placed.push(Placed {
            kind: w.kind,
            text: w.text,
            rect,
            leader_line: (n > 0).then_some(w.at),
            colour: w.colour,
            font: w.font,
            boxed: w.boxed,
        });
    }
    (placed, legend)
}

/// The coalition, target and UAV labels of `frame`, in the order they are placed.
fn point_labels(frame: &Frame<'_>, size_pt: [f32; 2], fs: f32, wants: &mut Vec<Want>) {
    let scene = frame.scene;
    let m = frame
        .camera
        .clip_from_world(size_pt[0] / size_pt[1].max(1.0));
    let lift = super::geometry::uav_size_m(scene) * 1.6;
    if scene.coalitions.len() <= COALITION_LABEL_MAX {
        for c in &scene.coalitions {
            let Some(leader) = scene.uav(c.leader) else {
                continue;
            };
            let p = leader.position.as_vec3() + Vec3::Z * lift;
            if let Some(p) = project(m, p, size_pt) {
                wants.push(Want {
                    kind: LabelKind::Coalition,
                    text: c.label(),
                    colour: palette::egui(palette::coalition(c.task)),
                    font: fs,
                    boxed: true,
                    at: p,
                    anchor: Align2::CENTER_BOTTOM,
                });
            }
        }
    }
    if !(frame.options.id_labels && scene.uavs.len() <= ID_LABEL_MAX_UAVS) {
        return;
    }
    for t in &scene.targets {
        if let Some(p) = project(m, t.position.as_vec3(), size_pt) {
            wants.push(Want {
                kind: LabelKind::Target,
                text: format!("T{}", t.id),
                colour: palette::egui(palette::status(t.status)),
                font: fs * 0.8,
                boxed: false,
                at: p + egui::vec2(6.0, 2.0),
                anchor: Align2::LEFT_TOP,
            });
        }
    }
    for u in &scene.uavs {
        if let Some(p) = project(m, u.position.as_vec3(), size_pt) {
            let (text, colour) = if u.selfish {
                (format!("U{}*", u.id), palette::egui(palette::SELFISH_LABEL))
            } else {
                (format!("U{}", u.id), Color32::from_gray(200))
            };
            wants.push(Want {
                kind: LabelKind::Uav,
                text,
                colour,
                font: fs * 0.8,
                boxed: false,
                at: p + egui::vec2(6.0, 4.0),
                anchor: Align2::LEFT_TOP,
            });
        }
    }
}

/// Paints the labels of `frame` (and its legend, when asked) into `painter`, over the 3-D view
/// drawn in `view` (egui points; the window's area beside its panels, or the whole image).
pub fn paint(painter: &Painter, frame: &Frame<'_>, view: Rect) {
    let size_pt = [view.width(), view.height()];
    let painter = &painter.with_clip_rect(view);
    let o = view.min.to_vec2();
    let (placed, legend) = layout_with_legend(painter, frame, size_pt);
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
            painter.rect_filled(rect, 2.0, Color32::from_rgba_unmultiplied(10, 12, 16, 190));
        }
        let pad = if p.boxed { 2.0 } else { 0.0 };
        painter.text(
            rect.min + Vec2::splat(pad),
            Align2::LEFT_TOP,
            p.text,
            FontId::proportional(p.font),
            p.colour,
        );
    }
    if let Some(l) = legend {
        paint_legend(painter, l, o);
    }
}

/// The legend's rows: a swatch and what it means.
fn legend_rows(scene: &Scene) -> Vec<(Swatch, String)> {
    let mut rows: Vec<(Swatch, String)> = scene
        .coalitions
        .iter()
        .take(4)
        .map(|c| {
            (
                Swatch::Dot(palette::egui(palette::coalition(c.task))),
                format!("coalition S{} (task {})", c.task, c.task),
            )
        })
        .collect();
    if scene.coalitions.len() > 4 {
        rows.push((
            Swatch::None,
            format!("… {} coalitions in all", scene.coalitions.len()),
        ));
    }
    rows.extend([
        (
            Swatch::Dot(palette::egui(palette::NEUTRAL)),
            "free UAV (searching)".to_string(),
        ),
        (
            Swatch::Dot(palette::egui(palette::NEGOTIATING)),
            "negotiating".to_string(),
        ),
        (
            Swatch::Ring(palette::egui(palette::LEADER_RING)),
            "leader".to_string(),
        ),
        (
            Swatch::Text(palette::egui(palette::SELFISH_LABEL), "U5*"),
            "selfish UAV".to_string(),
        ),
        (
            Swatch::Bar(palette::egui(palette::BASE)),
            "base station".to_string(),
        ),
        (
            Swatch::Line(palette::egui(palette::beam(TaskId(1)))),
            "beam: width ∝ relay power".to_string(),
        ),
    ]);
    for (s, name) in [
        (TargetStatus::Detected, "target detected"),
        (TargetStatus::Served, "target being served"),
        (TargetStatus::Done, "task completed"),
        (TargetStatus::Failed, "task fell short"),
    ] {
        rows.push((
            Swatch::Triangle(palette::egui(palette::status(s))),
            name.to_string(),
        ));
    }
    rows
}

#[derive(Clone, Copy)]
enum Swatch {
    None,
    Dot(Color32),
    Ring(Color32),
    Bar(Color32),
    Line(Color32),
    Triangle(Color32),
    Text(Color32, &'static str),
}

/// The legend's font size: `fs`, smaller where the rows would not fit the view's height.
fn legend_fs(rows: usize, size_pt: [f32; 2], fs: f32) -> f32 {
    let fit = (size_pt[1] - 16.0) / (rows.max(1) as f32 * 1.25);
    fs.min(fit).max(4.0)
}

/// The legend as laid out: where it goes, its font size and its rows.
struct Legend {
    rect: Rect,
    fs: f32,
    rows: Vec<(Swatch, String)>,
}

/// The legend of `scene` in the top-right corner of a `size_pt` view.
fn legend(painter: &Painter, scene: &Scene, size_pt: [f32; 2], fs: f32) -> Legend {
    let rows = legend_rows(scene);
    let fs = legend_fs(rows.len(), size_pt, fs);
    let font = FontId::proportional(fs * 0.85);
    let w = rows
        .iter()
        .map(|(_, t)| {
            painter
                .layout_no_wrap(t.clone(), font.clone(), Color32::WHITE)
                .size()
                .x
        })
        .fold(0.0, f32::max);
    let row_h = fs * 1.25;
    let size = Vec2::new(w + fs * 2.6 + 8.0, row_h * rows.len() as f32 + 8.0);
    Legend {
        rect: Align2::RIGHT_TOP.anchor_size(Pos2::new(size_pt[0] - 8.0, 8.0), size),
        fs,
        rows,
    }
}

fn paint_legend(painter: &Painter, legend: Legend, o: Vec2) {
    let (rect, fs) = (legend.rect.translate(o), legend.fs);
    painter.rect_filled(rect, 3.0, Color32::from_rgba_unmultiplied(10, 12, 16, 205));
    let font = FontId::proportional(fs * 0.85);
    let row_h = fs * 1.25;
    for (i, (swatch, text)) in legend.rows.into_iter().enumerate() {
        let y = rect.min.y + 4.0 + row_h * (i as f32 + 0.5);
        let c = Pos2::new(rect.min.x + 4.0 + fs * 0.9, y);
        let r = fs * 0.35;
        match swatch {
            Swatch::None => {}
            Swatch::Dot(col) => {
                painter.circle_filled(c, r, col);
            }
            Swatch::Ring(col) => {
                painter.circle_stroke(c, r * 1.3, egui::Stroke::new(1.5, col));
            }
            Swatch::Bar(col) => {
                painter.rect_filled(Rect::from_center_size(c, Vec2::new(r, r * 2.6)), 0.0, col);
            }
            Swatch::Line(col) => {
                let d = Vec2::new(r * 2.0, 0.0);
                painter.line_segment([c - d, c + d], egui::Stroke::new(3.0, col));
            }
            Swatch::Triangle(col) => {
                let pts = vec![
                    c + Vec2::new(0.0, -r * 1.2),
                    c + Vec2::new(r * 1.1, r * 0.9),
                    c + Vec2::new(-r * 1.1, r * 0.9),
                ];
                painter.add(egui::Shape::convex_polygon(pts, col, egui::Stroke::NONE));
            }
            Swatch::Text(col, t) => {
                painter.text(
                    c,
                    Align2::CENTER_CENTER,
                    t,
                    FontId::proportional(fs * 0.75),
                    col,
                );
            }
        }
        painter.text(
            Pos2::new(rect.min.x + 4.0 + fs * 2.4, y),
            Align2::LEFT_CENTER,
            text,
            font.clone(),
            Color32::from_gray(220),
        );
    }
}
