//! The legend of colours and shapes: a column of its own at the right of the picture, beside the
//! 3-D view rather than over it ([`split`]), whose entries are what the scene holds (its
//! coalitions in their colours, its selfish UAVs by id, undetected targets when there are some).

use super::{palette, DrawOptions};
use crate::scene::{Scene, TargetStatus, UavState};
use egui::{Align2, Color32, FontId, Painter, Pos2, Rect, Vec2};

/// The legend column's width for a picture `width` points wide: a fifth of it, 120 to 240 points.
pub fn column_width(width: f32) -> f32 {
    (0.2 * width).clamp(120.0, 240.0).min(0.45 * width)
}

/// Splits `area` into the 3-D view and, when `options` asks for the legend, the column at its
/// right that the legend fills.
pub fn split(area: Rect, options: &DrawOptions) -> (Rect, Option<Rect>) {
    if !options.legend {
        return (area, None);
    }
    let w = column_width(area.width());
    let view = Rect::from_min_max(area.min, Pos2::new(area.max.x - w, area.max.y));
    let column = Rect::from_min_max(Pos2::new(area.max.x - w, area.min.y), area.max);
    (view, Some(column))
}

/// A legend row's symbol.
#[derive(Clone, Debug, PartialEq)]
pub enum Swatch {
    /// No symbol (a note such as "… 40 coalitions in all").
    None,
    /// A filled dot: a UAV's body colour.
    Dot(Color32),
    /// A ring: the leader's.
    Ring(Color32),
    /// A bar: the base station.
    Bar(Color32),
    /// A thick line: a beam.
    Line(Color32),
    /// A triangle: a target's cone.
    Triangle(Color32),
    /// A piece of text in a colour: a selfish UAV's label.
    Text(Color32, String),
}

/// The legend's rows for `scene`: a symbol and what it means, only for what the scene holds
/// (the base always).
pub fn rows(scene: &Scene, surface: &palette::Surface) -> Vec<(Swatch, String)> {
    let mut rows: Vec<(Swatch, String)> = scene
        .coalitions
        .iter()
        .take(4)
        .map(|c| {
            (
                Swatch::Dot(palette::egui(palette::coalition(c.colour))),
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
    let free = scene
        .uavs
        .iter()
        .any(|u| u.coalition.is_none() && u.state != UavState::Negotiating);
    let negotiating = scene
        .uavs
        .iter()
        .any(|u| u.coalition.is_none() && u.state == UavState::Negotiating);
    if free {
        rows.push((
            Swatch::Dot(palette::egui(surface.neutral)),
            "free UAV (searching)".into(),
        ));
    }
    if negotiating {
        rows.push((
            Swatch::Dot(palette::egui(palette::NEGOTIATING)),
            "negotiating".into(),
        ));
    }
    if scene.uavs.iter().any(|u| u.leader) {
        rows.push((
            Swatch::Ring(palette::egui(surface.leader_ring)),
            "leader".into(),
        ));
    }
    let selfish: Vec<String> = scene
        .uavs
        .iter()
        .filter(|u| u.selfish)
        .map(|u| format!("U{}", u.id))
        .collect();
    if let Some(first) = selfish.first() {
        let ids = if selfish.len() <= 4 {
            selfish.join(", ")
        } else {
            format!("{} … {} in all", selfish[..3].join(", "), selfish.len())
        };
        rows.push((
            Swatch::Text(surface.ink(palette::SELFISH_LABEL), format!("{first}*")),
            format!("selfish UAV ({ids})"),
        ));
    }
    rows.push((
        Swatch::Bar(palette::egui(surface.base)),
        "base station".into(),
    ));
    if !scene.coalitions.is_empty() {
        rows.push((
            Swatch::Line(palette::egui(palette::beam(scene.coalitions[0].colour))),
            "beam: width ∝ relay power".into(),
        ));
        if !scene.obstacles.is_empty() {
            rows.push((Swatch::None, "dashed beam: no line of sight".into()));
        }
    }
    if !scene.obstacles.is_empty() {
        rows.push((
            Swatch::Bar(palette::egui(surface.building)),
            "building (see-through if hiding a coalition)".into(),
        ));
    }
    for (s, name) in [
        (TargetStatus::Undetected, "target not yet detected"),
        (TargetStatus::Detected, "target detected"),
        (TargetStatus::Served, "target being served"),
        (TargetStatus::Done, "task completed"),
        (TargetStatus::Failed, "task fell short"),
    ] {
        let Some(t) = scene.targets.iter().find(|t| t.status == s) else {
            continue;
        };
        // As the scene draws it: a served target's cone takes its coalition's colour.
        match scene.coalition(t.id).filter(|_| s == TargetStatus::Served) {
            Some(c) => rows.push((
                Swatch::Triangle(palette::egui(palette::coalition(c.colour))),
                format!("{name} (its coalition's colour)"),
            )),
            None => rows.push((
                Swatch::Triangle(palette::egui(surface.status(s))),
                name.into(),
            )),
        }
    }
    rows
}

/// Paints the legend of `scene` on `surface` into `column`: the rows from the top, at `fs`
/// points or smaller, as the column's width and height need.
pub fn paint(painter: &Painter, scene: &Scene, surface: &palette::Surface, column: Rect, fs: f32) {
    let rows = rows(scene, surface);
    let pad = 6.0;
    let widest = |fs: f32| {
        rows.iter()
            .map(|(_, t)| {
                painter
                    .layout_no_wrap(t.clone(), FontId::proportional(fs * 0.85), Color32::WHITE)
                    .size()
                    .x
                    + fs * 2.4
            })
            .fold(0.0, f32::max)
    };
    let room = column.width() - 2.0 * pad - 8.0;
    let fs = fs.min(fs * room / widest(fs).max(1.0));
    let fs = fs
        .min((column.height() - 2.0 * pad) / (rows.len().max(1) as f32 * 1.25))
        .max(4.0);
    let row_h = fs * 1.25;
    let size = Vec2::new(
        widest(fs) + 2.0 * pad,
        row_h * rows.len() as f32 + 2.0 * pad,
    );
    let rect = Align2::LEFT_TOP.anchor_size(column.min + Vec2::new(2.0, 8.0), size);
    painter.rect_filled(rect, 3.0, surface.text_box());
    let font = FontId::proportional(fs * 0.85);
    for (i, (swatch, text)) in rows.into_iter().enumerate() {
        let y = rect.min.y + pad + row_h * (i as f32 + 0.5);
        let c = Pos2::new(rect.min.x + pad + fs * 0.9, y);
        symbol(painter, &swatch, c, fs);
        painter.text(
            Pos2::new(rect.min.x + pad + fs * 2.4, y),
            Align2::LEFT_CENTER,
            text,
            font.clone(),
            surface.text(),
        );
    }
}

/// Draws `swatch` centred at `c`, for rows of `fs` points.
fn symbol(painter: &Painter, swatch: &Swatch, c: Pos2, fs: f32) {
    let r = fs * 0.35;
    match swatch {
        Swatch::None => {}
        Swatch::Dot(col) => {
            painter.circle_filled(c, r, *col);
        }
        Swatch::Ring(col) => {
            painter.circle_stroke(c, r * 1.3, egui::Stroke::new(1.5, *col));
        }
        Swatch::Bar(col) => {
            painter.rect_filled(Rect::from_center_size(c, Vec2::new(r, r * 2.6)), 0.0, *col);
        }
        Swatch::Line(col) => {
            let d = Vec2::new(r * 2.0, 0.0);
            painter.line_segment([c - d, c + d], egui::Stroke::new(3.0, *col));
        }
        Swatch::Triangle(col) => {
            let pts = vec![
                c + Vec2::new(0.0, -r * 1.2),
                c + Vec2::new(r * 1.1, r * 0.9),
                c + Vec2::new(-r * 1.1, r * 0.9),
            ];
            painter.add(egui::Shape::convex_polygon(pts, *col, egui::Stroke::NONE));
        }
        Swatch::Text(col, t) => {
            painter.text(
                c,
                Align2::CENTER_CENTER,
                t,
                FontId::proportional(fs * 0.75),
                *col,
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_legend_takes_a_column_beside_the_view() {
        let area = Rect::from_min_size(Pos2::ZERO, Vec2::new(1280.0, 720.0));
        let on = DrawOptions {
            legend: true,
            ..DrawOptions::default()
        };
        let (view, column) = split(area, &on);
        let column = column.unwrap();
        assert_eq!(view.max.x, column.min.x);
        assert!(!view.intersects(column.shrink(0.5)));
        assert_eq!(column.width(), 240.0);
        assert_eq!(split(area, &DrawOptions::default()), (area, None));
    }

    #[test]
    fn rows_come_from_the_scene() {
        let mut s = Scene::synthetic_swarm(30);
        s.uavs.iter_mut().for_each(|u| u.selfish = false);
        s.uavs[4].selfish = true;
        s.uavs[8].selfish = true;
        let screen = palette::surface(crate::render::Theme::Screen);
        let rows = rows(&s, &screen);
        let text: Vec<&str> = rows.iter().map(|(_, t)| t.as_str()).collect();
        assert!(
            text.contains(&"selfish UAV (U5, U9)"),
            "the real selfish ids: {text:?}"
        );
        assert!(rows.contains(&(
            Swatch::Text(screen.ink(palette::SELFISH_LABEL), "U5*".into()),
            "selfish UAV (U5, U9)".into()
        )));
        assert!(
            !text.contains(&"task completed"),
            "no target is done: {text:?}"
        );
        s.targets[0].status = TargetStatus::Undetected;
        let text: Vec<String> = super::rows(&s, &screen)
            .into_iter()
            .map(|(_, t)| t)
            .collect();
        assert!(
            text.iter().any(|t| t == "target not yet detected"),
            "{text:?}"
        );
        s.uavs.iter_mut().for_each(|u| u.selfish = false);
        assert!(!super::rows(&s, &screen)
            .iter()
            .any(|(_, t)| t.starts_with("selfish")));
    }
}
