//! The window's charts of the timeline: credits and trust over sim time, one line per UAV, with
//! value ticks, a time axis and a caption that says what this scenario's chart draws.

use crate::model::UavId;
use crate::render::palette;
use crate::scene::Timeline;

/// The collapsible "credit and trust over time" section: both charts up to frame `idx`.
pub(super) fn credit_and_trust(ui: &mut egui::Ui, t: &Timeline, idx: usize) {
    egui::CollapsingHeader::new("credit and trust over time")
        .default_open(true)
        .show(ui, |ui| {
            history_chart(ui, t, &t.credits, idx, "credit (§7a)", None, false);
            history_chart(ui, t, &t.trust, idx, "trust (§7b)", Some(1.0), true);
        });
}

/// One history of the timeline (credits or trust) over time, one line per UAV (selfish ones
/// red), up to frame `idx`, from 0 to `y_max` (default: the largest value). With `evidence`,
/// each trust update is a dot on its UAV's line: filled when the shortfall was the UAV's
/// (`w = 0`), hollow when it delivered in part (`0 < w < 1`); full deliveries draw no dot.
fn history_chart(
    ui: &mut egui::Ui,
    t: &Timeline,
    series: &[(f64, Vec<(UavId, f64)>)],
    idx: usize,
    what: &str,
    y_max: Option<f64>,
    evidence: bool,
) {
    let (outer, _) = ui.allocate_exact_size(
        egui::vec2(ui.available_width(), 150.0),
        egui::Sense::hover(),
    );
    let painter = ui.painter_at(outer);
    painter.rect_filled(outer, 2.0, egui::Color32::from_gray(20));
    let upto = t.frames.get(idx).map_or(0.0, |f| f.time_s);
    let hist: Vec<&(f64, Vec<(UavId, f64)>)> = series
        .iter()
        .filter(|(time, _)| *time <= upto + 1e-9)
        .collect();
    let (Some(first), Some(last)) = (series.first(), series.last()) else {
        return;
    };
    let (t0, t1) = (first.0, last.0.max(first.0 + 1e-9));
    let c_max = y_max.unwrap_or_else(|| {
        series
            .iter()
            .flat_map(|(_, v)| v.iter().map(|x| x.1))
            .fold(1e-9, f64::max)
    });
    let rect = chart_axes(&painter, outer, (t0, t1), c_max);
    let to_screen = |time: f64, c: f64| {
        egui::pos2(
            rect.left() + rect.width() * ((time - t0) / (t1 - t0)) as f32,
            rect.bottom() - rect.height() * (c / c_max) as f32,
        )
    };
    let n_uavs = hist.first().map_or(0, |h| h.1.len());
    if n_uavs > 64 {
        ui.label("(more than 64 UAVs: chart omitted)");
        return;
    }
    let selfish: std::collections::BTreeSet<UavId> = t
        .frames
        .first()
        .map(|f| f.uavs.iter().filter(|u| u.selfish).map(|u| u.id).collect())
        .unwrap_or_default();
    for k in 0..n_uavs {
        let id = hist[0].1[k].0;
        let pts: Vec<egui::Pos2> = hist
            .iter()
            .filter_map(|(time, v)| v.get(k).map(|x| to_screen(*time, x.1)))
            .collect();
        let color = if selfish.contains(&id) {
            egui::Color32::from_rgb(230, 80, 80)
        } else {
            palette::egui(palette::series(id.get()))
        };
        painter.add(egui::Shape::line(pts, egui::Stroke::new(1.5, color)));
    }
    // The caption says what this chart draws in this scenario, nothing more.
    let lines = if selfish.is_empty() {
        "one line per UAV in its colour".to_string()
    } else {
        format!(
            "one line per UAV in its colour, red for the {} selfish",
            selfish.len()
        )
    };
    if !evidence {
        ui.label(format!("{what} against sim time (s): {lines}"));
        return;
    }
    let mark = egui::Color32::from_rgb(255, 200, 60);
    // Both are in time order, and each step's values in UAV order: binary searches, not scans,
    // on this per-frame path.
    let shown = t.evidence.partition_point(|(time, _)| *time <= upto + 1e-9);
    let mut dots = 0usize;
    for (time, e) in &t.evidence[..shown] {
        if e.w >= 1.0 && !e.theirs {
            continue;
        }
        // The trust just after the update: the first step at or after it.
        let after = hist
            .get(hist.partition_point(|(ts, _)| *ts + 1e-9 < *time))
            .and_then(|(ts, v)| {
                v.binary_search_by_key(&e.uav, |x| x.0)
                    .ok()
                    .map(|k| (*ts, v[k].1))
            });
        let Some((ts, value)) = after else { continue };
        let at = to_screen(ts, value);
        dots += 1;
        if e.theirs {
            painter.circle_filled(at, 3.0, mark);
        } else {
            painter.circle_stroke(at, 3.0, egui::Stroke::new(1.2, mark));
        }
    }
    let dots = if dots == 0 {
        String::new()
    } else {
        "; dots: broken promises (filled: the shortfall was the UAV's, w = 0; hollow: \
         delivered in part)"
            .to_string()
    };
    ui.label(format!("{what} against sim time (s): {lines}{dots}"));
}

/// Axes of a chart over `outer`: value ticks at 0, half and `y_max` on the left, sim-time ticks
/// at a round step along the bottom, faint grid lines. Returns the plotting area inside them.
fn chart_axes(
    painter: &egui::Painter,
    outer: egui::Rect,
    (t0, t1): (f64, f64),
    y_max: f64,
) -> egui::Rect {
    let rect = egui::Rect::from_min_max(
        outer.min + egui::vec2(36.0, 6.0),
        outer.max - egui::vec2(8.0, 16.0),
    );
    let font = egui::FontId::proportional(10.0);
    let text = egui::Color32::from_gray(170);
    let grid = egui::Stroke::new(0.5, egui::Color32::from_gray(55));
    let axis = egui::Stroke::new(1.0, egui::Color32::from_gray(120));
    for f in [0.0, 0.5, 1.0] {
        let y = rect.bottom() - rect.height() * f as f32;
        painter.line_segment(
            [egui::pos2(rect.left(), y), egui::pos2(rect.right(), y)],
            grid,
        );
        painter.text(
            egui::pos2(rect.left() - 4.0, y),
            egui::Align2::RIGHT_CENTER,
            format!("{:.2}", y_max * f),
            font.clone(),
            text,
        );
    }
    let step = crate::render::nice_step((t1 - t0) / 5.0);
    let decimals = (-step.log10().floor()).max(0.0) as usize;
    let mut tick = (t0 / step).ceil() * step;
    while tick <= t1 + 1e-9 {
        let x = rect.left() + rect.width() * ((tick - t0) / (t1 - t0)) as f32;
        painter.line_segment(
            [egui::pos2(x, rect.top()), egui::pos2(x, rect.bottom())],
            grid,
        );
        painter.text(
            egui::pos2(x, rect.bottom() + 2.0),
            egui::Align2::CENTER_TOP,
            format!("{tick:.decimals$}"),
            font.clone(),
            text,
        );
        tick += step;
    }
    painter.line_segment([rect.left_bottom(), rect.right_bottom()], axis);
    painter.line_segment([rect.left_bottom(), rect.left_top()], axis);
    rect
}
