//! Text over the 3-D view, through egui's painter: the paper's Fig. 2 coalition labels
//! (`S1{U1,U3}`) at each leader, `U3`/`T1` ids for small scenes, and the frame's title. The
//! window and the offscreen path call the same [`paint`], so the PNG carries the same labels.

use super::{palette, Frame};
use egui::{Align2, Color32, FontId, Painter, Pos2};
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

fn boxed(painter: &Painter, pos: Pos2, anchor: Align2, text: String, size: f32, color: Color32) {
    let galley = painter.layout_no_wrap(text, FontId::proportional(size), color);
    let rect = anchor.anchor_size(pos, galley.size());
    painter.rect_filled(
        rect.expand(2.0),
        2.0,
        Color32::from_rgba_unmultiplied(10, 12, 16, 190),
    );
    painter.galley(rect.min, galley, color);
}

/// Paints the labels of `frame` into `painter`, for a viewport of `size_pt` points.
pub fn paint(painter: &Painter, frame: &Frame<'_>, size_pt: [f32; 2]) {
    let scene = frame.scene;
    if !frame.options.labels {
        return;
    }
    let m = frame
        .camera
        .clip_from_world(size_pt[0] / size_pt[1].max(1.0));
    let small = size_pt[1] < 300.0;
    let fs = if small { 10.0 } else { 14.0 };
    let lift = super::geometry::uav_size_m(scene) * 1.6;
    if frame.options.id_labels && scene.uavs.len() <= ID_LABEL_MAX_UAVS {
        for u in &scene.uavs {
            if let Some(p) = project(m, u.position.as_vec3(), size_pt) {
                painter.text(
                    p + egui::vec2(6.0, 4.0),
                    Align2::LEFT_TOP,
                    format!("U{}", u.id),
                    FontId::proportional(fs * 0.8),
                    Color32::from_gray(200),
                );
            }
        }
        for t in &scene.targets {
            if let Some(p) = project(m, t.position.as_vec3(), size_pt) {
                painter.text(
                    p + egui::vec2(6.0, 2.0),
                    Align2::LEFT_TOP,
                    format!("T{}", t.id),
                    FontId::proportional(fs * 0.8),
                    palette::egui(palette::status(t.status)),
                );
            }
        }
    }
    if scene.coalitions.len() <= COALITION_LABEL_MAX {
        for c in &scene.coalitions {
            let Some(leader) = scene.uav(c.leader) else {
                continue;
            };
            let p = leader.position.as_vec3() + Vec3::Z * lift;
            if let Some(p) = project(m, p, size_pt) {
                boxed(
                    painter,
                    p,
                    Align2::CENTER_BOTTOM,
                    c.label(),
                    fs,
                    palette::egui(palette::coalition(c.task)),
                );
            }
        }
    }
    boxed(
        painter,
        Pos2::new(6.0, 6.0),
        Align2::LEFT_TOP,
        scene.title.clone(),
        fs,
        Color32::from_gray(230),
    );
}
