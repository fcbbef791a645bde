//! Fig. 2's oblique view (`fig2_oblique.{svg,png}`): the same round as the top-down figure,
//! seen from the south-west and 30° above the ground, so that the UAVs' altitudes show. An
//! orthographic projection drawn by plotters: the ground grid (labelled in metres along its
//! south and west edges), the field's edge, a stem from each UAV down to the ground, the same markers,
//! colours and non-overlapping `S_i{U_j}` labels as [`super::Fig2`]. The legend is the top-down
//! figure's.
//!
//! Reads a [`Scene`] (plain data); must not depend on the renderer.

use super::fig2::Fig2;
use crate::scene::Scene;
use crate::study::plot::{font, pt, px, tick_label, ticks, Drawing, Width, GREY, TEXT_PT};
use glam::DVec3;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// Fig. 2 seen obliquely.
pub struct Fig2Oblique<'a> {
    /// The round's scene.
    pub scene: &'a Scene,
}

/// Azimuth of the view (from the south-west) and elevation above the ground, radians.
const AZIMUTH: f64 = -0.6;
const ELEVATION: f64 = 0.52;

/// World metres to the view plane `(u, v)`, `v` up.
fn project(p: DVec3) -> (f64, f64) {
    let (s, c) = AZIMUTH.sin_cos();
    let xr = p.x * c - p.y * s;
    let yr = p.x * s + p.y * c;
    (xr, yr * ELEVATION.sin() + p.z * ELEVATION.cos())
}

impl Drawing for Fig2Oblique<'_> {
    fn size(&self, width: Width) -> (u32, u32) {
        match width {
            Width::Single => (width.px(), px(2.8)),
            Width::Double => (width.px(), px(3.6)),
        }
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        _width: Width,
    ) -> Result<(), String> {
        let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        root.fill(&WHITE).map_err(e)?;
        let s = self.scene;
        let r = s.field.radius_m.max(1.0);
        let (grid, _) = ticks(-r, r, false, 6);
        // Everything that is drawn, in the view plane, to fit the area.
        let mut pts: Vec<(f64, f64)> = Vec::new();
        for a in 0..72 {
            let t = std::f64::consts::TAU * a as f64 / 72.0;
            pts.push(project(DVec3::new(r * t.cos(), r * t.sin(), 0.0)));
        }
        pts.extend(s.uavs.iter().map(|u| project(u.position)));
        pts.extend(s.targets.iter().map(|t| project(t.position)));
        pts.push(project(s.base));
        for (x, y) in [(-1.4, -1.4), (1.2, -1.4), (-1.4, 1.2), (1.0, 1.0)] {
            pts.push(project(DVec3::new(x * r, y * r, 0.0)));
        }
        let (mut u0, mut u1, mut v0, mut v1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for &(u, v) in &pts {
            u0 = u0.min(u);
            u1 = u1.max(u);
            v0 = v0.min(v);
            v1 = v1.max(v);
        }
        let (w, h) = root.dim_in_pixel();
        let margin = pt(14.0) as f64;
        let scale = ((w as f64 - 2.0 * margin) / (u1 - u0).max(1.0))
            .min((h as f64 - 2.0 * margin) / (v1 - v0).max(1.0));
        let (cu, cv) = ((u0 + u1) / 2.0, (v0 + v1) / 2.0);
        let at = |p: DVec3| -> (i32, i32) {
            let (u, v) = project(p);
            (
                (w as f64 / 2.0 + (u - cu) * scale).round() as i32,
                (h as f64 / 2.0 - (v - cv) * scale).round() as i32,
            )
        };
        // Ground grid inside the field's square, labelled in metres outside its south and west
        // edges (the labels are obstacles for the UAVs' labels).
        let thin = BLACK.mix(0.12).stroke_width(pt(0.4) as u32);
        let centred = TextStyle::from(font(TEXT_PT)).pos(Pos::new(HPos::Center, VPos::Center));
        let mut obstacles = Vec::new();
        let off = 0.12 * r;
        let mut text_at = |text: &str, p: DVec3| -> Result<(), String> {
            let q = at(p);
            let (tw, th) = root.estimate_text_size(text, &centred).map_err(e)?;
            let (tw, th) = (tw as i32, th as i32);
            obstacles.push((q.0 - tw / 2, q.1 - th / 2, q.0 + tw / 2, q.1 + th / 2));
            root.draw_text(text, &centred, q).map_err(e)
        };
        for &g in grid.iter().filter(|g| g.abs() < r) {
            root.draw(&PathElement::new(
                vec![at(DVec3::new(g, -r, 0.0)), at(DVec3::new(g, r, 0.0))],
                thin,
            ))
            .map_err(e)?;
            root.draw(&PathElement::new(
                vec![at(DVec3::new(-r, g, 0.0)), at(DVec3::new(r, g, 0.0))],
                thin,
            ))
            .map_err(e)?;
            text_at(&tick_label(g, 0), DVec3::new(g, -r - off, 0.0))?;
            text_at(&tick_label(g, 0), DVec3::new(-r - off, g, 0.0))?;
        }
        text_at("east, m", DVec3::new(r + 0.5 * off, -r - 2.5 * off, 0.0))?;
        text_at("north, m", DVec3::new(-r - 2.5 * off, r + 0.5 * off, 0.0))?;
        // The field's edge.
        let edge: Vec<(i32, i32)> = (0..=120)
            .map(|a| {
                let t = std::f64::consts::TAU * a as f64 / 120.0;
                at(DVec3::new(r * t.cos(), r * t.sin(), 0.0))
            })
            .collect();
        root.draw(&PathElement::new(edge, GREY.stroke_width(pt(0.5) as u32)))
            .map_err(e)?;
        let fig2 = Fig2 { scene: s };
        // Stems and member links.
        for u in &s.uavs {
            let ground = DVec3::new(u.position.x, u.position.y, 0.0);
            root.draw(&PathElement::new(
                vec![at(ground), at(u.position)],
                GREY.stroke_width(pt(0.4) as u32),
            ))
            .map_err(e)?;
            root.draw(&Circle::new(at(ground), pt(0.8), GREY.filled()))
                .map_err(e)?;
        }
        for c in &s.coalitions {
            let Some(t) = s.targets.iter().find(|t| t.id == c.task) else {
                continue;
            };
            let col = fig2.coalition_color(c.task);
            for u in s.uavs.iter().filter(|u| c.members.contains(&u.id)) {
                root.draw(&PathElement::new(
                    vec![at(u.position), at(t.position)],
                    col.mix(0.6).stroke_width(pt(0.6) as u32),
                ))
                .map_err(e)?;
            }
        }
        fig2.draw_marks(root, &at, obstacles, (0, 0, w as i32, h as i32))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_oblique_view_draws_and_lifts_the_uavs() {
        let scene = Scene::synthetic_swarm(20);
        let svg = crate::study::plot::svg(&Fig2Oblique { scene: &scene }, Width::Single).unwrap();
        assert!(svg.starts_with("<svg width=\"3.5in\""));
        // A point 100 m up sits higher in the view than the same point on the ground.
        let (_, v_ground) = project(DVec3::new(10.0, 20.0, 0.0));
        let (_, v_up) = project(DVec3::new(10.0, 20.0, 100.0));
        assert!(v_up > v_ground);
    }
}
