//! The window's egui panels: playback, draw toggles, the coalition tables (Table 1), credits over
//! time, the event log and the selected UAV. They read the [`Player`] and change only its
//! playback and options; anything more is returned as a [`UiAction`].

use super::player::Player;
use crate::model::UavId;
use crate::render::palette;
use crate::scene::{Mark, Scene, Timeline};

/// What the panels asked for that needs more than `&mut Player`.
#[derive(Default)]
pub(super) struct UiAction {
    pub(super) step: bool,
    pub(super) reset_camera: bool,
}

/// The egui panels: playback, toggles, the coalition table, credits, SNR, events, the selection.
pub(super) fn panels(ui: &mut egui::Ui, p: &mut Player, idx: usize, action: &mut UiAction) {
    let first = p.timeline.frames.first().map_or(0.0, |f| f.time_s);
    let last = p.timeline.frames.last().map_or(0.0, |f| f.time_s);
    let mut open = p.panel_open;
    egui::Panel::left("controls")
        .resizable(false)
        .default_size(300.0)
        .show_collapsible(ui, &mut open, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| {
                ui.heading("covey");
                if !p.about.is_empty() {
                    ui.label(egui::RichText::new(&p.about).small());
                }
                ui.horizontal(|ui| {
                    if ui
                        .button(if p.playing { "pause" } else { "play" })
                        .clicked()
                    {
                        p.playing = !p.playing;
                    }
                    if ui.button("step").clicked() {
                        p.playing = false;
                        action.step = true;
                    }
                    if ui.button("reset camera").clicked() {
                        action.reset_camera = true;
                    }
                });
                ui.add(
                    egui::Slider::new(&mut p.speed, 0.1..=20.0)
                        .logarithmic(true)
                        .text("speed ×"),
                );
                let mut t = p.time_s;
                let more = if p.exhausted { "" } else { " (producing…)" };
                let slider = ui.add(
                    egui::Slider::new(&mut t, first..=last.max(first))
                        .fixed_decimals(1)
                        .text(format!("t, s{more}")),
                );
                // Only the user moves the clock here: the slider also reports a change when it
                // rounds the value to its decimals, which at 60 frames a second would hold the
                // clock at 0.0 for ever.
                if slider.changed() && (slider.dragged() || slider.clicked() || slider.has_focus())
                {
                    p.time_s = t;
                }
                if let Some(t) = bookmarks(ui, &p.timeline, first, last.max(first)) {
                    p.time_s = t;
                    p.playing = false;
                }
                ui.label(format!(
                    "frame {}/{} · t = {:.1} s",
                    idx + 1,
                    p.timeline.frames.len(),
                    p.timeline.frames[idx].time_s
                ));
                ui.separator();
                ui.label("draw");
                ui.horizontal_wrapped(|ui| {
                    ui.checkbox(&mut p.options.beams, "beams");
                    ui.checkbox(&mut p.options.sensing, "sensing radii");
                    ui.checkbox(&mut p.options.trails, "trails");
                    ui.checkbox(&mut p.options.grid, "grid");
                    ui.checkbox(&mut p.options.labels, "labels");
                    ui.checkbox(&mut p.options.id_labels, "ids");
                    ui.checkbox(&mut p.options.legend, "legend");
                });
                ui.separator();
                let scene = &p.timeline.frames[idx];
                if let Some(k) = coalition_tables(ui, scene, p.coalition) {
                    p.coalition = if p.coalition == Some(k) {
                        None
                    } else {
                        Some(k)
                    };
                    // A newly chosen coalition starts at its agreed (last) step.
                    p.why_step = usize::MAX;
                }
                if let Some(c) = p.coalition.and_then(|k| scene.coalition(k)) {
                    ui.separator();
                    why(ui, c, &mut p.why_step);
                }
                ui.separator();
                super::charts::credit_and_trust(ui, &p.timeline, idx);
                if let Some(id) = p.selected {
                    ui.separator();
                    selection(ui, scene, id, p.trust_of(idx, id), p.evidence_of(idx, id));
                }
            });
        });
    p.panel_open = open;
    let mut open = p.log_open;
    egui::Panel::bottom("events")
        .resizable(false)
        .default_size(120.0)
        .show_collapsible(ui, &mut open, |ui| {
            ui.label("event log");
            egui::ScrollArea::vertical()
                .stick_to_bottom(true)
                .show(ui, |ui| {
                    let now = p.timeline.frames[idx].time_s;
                    for (t, e) in p.timeline.events.iter().filter(|(t, _)| *t <= now + 1e-9) {
                        ui.monospace(format!("{t:>8.1}  {e}"));
                    }
                });
        });
    p.log_open = open;
}

/// A card by the pointer when it hovers a UAV in the 3-D view: its credit, trust, state and
/// coalition.
pub(super) fn hover(ui: &mut egui::Ui, p: &Player, idx: usize) {
    let Some(at) = ui.ctx().pointer_hover_pos() else {
        return;
    };
    let scene = &p.timeline.frames[idx];
    let Some(u) = p.uav_at(idx, at).and_then(|id| scene.uav(id)) else {
        return;
    };
    let trust = p.trust_of(idx, u.id);
    let evidence = p.evidence_of(idx, u.id);
    egui::Area::new(egui::Id::unique("uav hover"))
        .fixed_pos(at + egui::vec2(14.0, 10.0))
        .order(egui::Order::Tooltip)
        .fade_in(false)
        .show(ui.ctx(), |ui| {
            egui::Frame::popup(ui.style()).show(ui, |ui| {
                ui.label(format!(
                    "U{}{} · {}",
                    u.id,
                    if u.selfish { " (selfish)" } else { "" },
                    u.state.name()
                ));
                let trust = trust.map_or(String::new(), |t| format!(" · trust {t:.2}"));
                ui.label(format!("credit {:.2}{trust}", u.credit));
                if let Some((t, e)) = evidence {
                    ui.label(format!("last task ({t:.1} s): {}", e.describe()));
                }
                if let Some(c) = u.coalition.and_then(|k| scene.coalition(k)) {
                    ui.label(format!(
                        "{}{}",
                        c.label(),
                        if u.leader { " (leader)" } else { "" }
                    ));
                }
            });
        });
}

/// The colour of a bookmark.
fn mark_colour(m: Mark) -> egui::Color32 {
    match m {
        Mark::Detection => palette::egui(palette::status(crate::scene::TargetStatus::Detected)),
        Mark::Formation => palette::egui(palette::series(1)),
        Mark::Execution => palette::egui(palette::status(crate::scene::TargetStatus::Done)),
        Mark::Collision => palette::egui(palette::status(crate::scene::TargetStatus::Failed)),
    }
}

/// The bookmarks under the time slider: a tick per detection, formation, execution and
/// collision between `t0` and `t1`; clicking near one returns its time (the player jumps there).
fn bookmarks(ui: &mut egui::Ui, t: &Timeline, t0: f64, t1: f64) -> Option<f64> {
    let (rect, response) =
        ui.allocate_exact_size(egui::vec2(ui.available_width(), 14.0), egui::Sense::click());
    let painter = ui.painter_at(rect);
    painter.rect_filled(rect, 2.0, egui::Color32::from_gray(24));
    let span = (t1 - t0).max(1e-9);
    let x_of = |time: f64| rect.left() + 3.0 + (rect.width() - 6.0) * ((time - t0) / span) as f32;
    for &(time, m) in &t.marks {
        if time < t0 - 1e-9 || time > t1 + 1e-9 {
            continue;
        }
        let x = x_of(time);
        let (y0, y1) = match m {
            Mark::Detection => (rect.top() + 1.0, rect.center().y),
            Mark::Formation => (rect.top() + 3.0, rect.bottom() - 3.0),
            Mark::Execution => (rect.center().y, rect.bottom() - 1.0),
            Mark::Collision => (rect.top() + 1.0, rect.bottom() - 1.0),
        };
        painter.line_segment(
            [egui::pos2(x, y0), egui::pos2(x, y1)],
            egui::Stroke::new(2.0, mark_colour(m)),
        );
    }
    let hovered = response.hover_pos().and_then(|p| {
        t.marks
            .iter()
            .filter(|(time, _)| *time >= t0 - 1e-9 && *time <= t1 + 1e-9)
            .map(|&(time, m)| (time, m, (x_of(time) - p.x).abs()))
            .filter(|x| x.2 < 6.0)
            .min_by(|a, b| a.2.total_cmp(&b.2))
    });
    if let Some((time, m, _)) = hovered {
        response
            .clone()
            .on_hover_text(format!("{} at {time:.1} s: click to jump", m.name()));
        if response.clicked() {
            return Some(time);
        }
    }
    None
}

/// The buttons over the 3-D view's bottom-left corner that show and hide the panels.
pub(super) fn toggles(ui: &mut egui::Ui, p: &mut Player, view: egui::Rect) {
    // No fade-in: the buttons are drawn whole from the first frame (screenshots are taken a
    // fixed number of frames in, whatever the wall time between them).
    egui::Area::new(egui::Id::unique("panel toggles"))
        .fixed_pos(view.left_bottom() + egui::vec2(6.0, -30.0))
        .fade_in(false)
        .show(ui.ctx(), |ui| {
            ui.horizontal(|ui| {
                let panel = if p.panel_open {
                    "hide panel"
                } else {
                    "show panel"
                };
                if ui.small_button(panel).clicked() {
                    p.panel_open = !p.panel_open;
                }
                let log = if p.log_open { "hide log" } else { "show log" };
                if ui.small_button(log).clicked() {
                    p.log_open = !p.log_open;
                }
            });
        });
}

/// Table 1 per coalition: per resource available vs required, ✓, ratio (a capability: held or
/// not, needed); E.F. and the relay SNR.
/// Each coalition's label selects it for "why this coalition"; returns the one clicked.
fn coalition_tables(
    ui: &mut egui::Ui,
    scene: &Scene,
    selected: Option<crate::model::TaskId>,
) -> Option<crate::model::TaskId> {
    ui.label(format!(
        "coalitions ({}) · click one for why",
        scene.coalitions.len()
    ));
    let mut clicked = None;
    for c in scene.coalitions.iter().take(20) {
        let color = palette::egui(palette::coalition(c.colour));
        let text = egui::RichText::new(c.label()).color(color);
        if ui
            .selectable_label(selected == Some(c.task), text)
            .clicked()
        {
            clicked = Some(c.task);
        }
        egui::Grid::new(("table", c.task))
            .striped(true)
            .show(ui, |ui| {
                // Once executed, what was delivered beside what was committed: ✓ only where the
                // delivery covers (a selfish member commits what it then withholds).
                let heads: &[&str] = match c.delivered {
                    Some(_) => &[
                        "resource",
                        "committed",
                        "delivered",
                        "required",
                        "covers",
                        "ratio",
                    ],
                    None => &["resource", "available", "required", "covers", "ratio"],
                };
                for h in heads {
                    ui.label(*h);
                }
                ui.end_row();
                for row in &c.table {
                    let name = scene
                        .resource_names
                        .get(row.resource)
                        .map_or("?", String::as_str);
                    ui.label(name);
                    let delivered = c.delivered.as_ref().and_then(|d| d.get(row.resource));
                    if row.consumable {
                        ui.label(format!("{:.2}", row.available));
                        if let Some(d) = delivered {
                            ui.label(format!("{d:.2}"));
                        }
                        ui.label(format!("{:.2}", row.required));
                    } else {
                        // A capability is held or not: no amounts to add up.
                        let held = |x: f64| if x > 0.0 { "held" } else { "not held" };
                        ui.label(held(row.available));
                        if let Some(&d) = delivered {
                            ui.label(held(d));
                        }
                        ui.label("needed");
                    }
                    let covers = match delivered {
                        Some(&d) if row.consumable => d + 1e-9 >= row.required,
                        Some(&d) => d > 0.0,
                        None => row.covers,
                    };
                    ui.label(if covers { "✓" } else { "✗" });
                    ui.label(if row.consumable {
                        format!("{:.2}", row.ratio)
                    } else {
                        "—".to_string()
                    });
                    ui.end_row();
                }
            });
        let snr_db = 10.0 * c.snr.max(1e-12).log10();
        ui.label(format!(
            "E.F. = {:.2} · SNR = {:.3} ({snr_db:.1} dB) · max relay {:.2} W",
            c.efficiency_factor,
            c.snr,
            c.max_power_w()
        ));
    }
    if scene.coalitions.len() > 20 {
        ui.label(format!("… and {} more", scene.coalitions.len() - 20));
    }
    clicked
}

/// Why coalition `c` is what it is: `v(S)` and its terms, every candidate's fate, and the
/// leader's formation steps, which `step` walks through.
fn why(ui: &mut egui::Ui, c: &crate::scene::SceneCoalition, step: &mut usize) {
    let color = palette::egui(palette::coalition(c.colour));
    ui.colored_label(color, format!("why {}", c.label()));
    let t = c.terms;
    egui::Grid::new(("why terms", c.task))
        .striped(true)
        .show(ui, |ui| {
            for (name, v) in [
                ("credit  α1·ΣC", t.credit),
                ("SNR  α2·γ(SNR_thr/SNR)", t.snr),
                ("resources  α3·Σγ(τ/R)", t.resources),
                ("deadline  −γ(δ/f_δ)", t.deadline),
                ("collision  −α5·cost", t.collision),
            ] {
                ui.label(name);
                ui.label(format!("{v:+.3}"));
                ui.end_row();
            }
            ui.strong("v(S)");
            ui.strong(format!("{:+.3}", c.value));
            ui.end_row();
        });
    let Some(w) = &c.why else {
        ui.label("(no negotiation record for this coalition)");
        return;
    };
    ui.label(format!("candidates ({})", w.candidates.len()));
    for (u, fate) in &w.candidates {
        ui.label(format!("  U{u}: {}", fate.describe()));
    }
    if w.steps.is_empty() {
        return;
    }
    let n = w.steps.len();
    if *step >= n {
        *step = n - 1;
    }
    ui.horizontal(|ui| {
        ui.label(format!("formation step {}/{n}", *step + 1));
        if ui.small_button("◀").clicked() && *step > 0 {
            *step -= 1;
        }
        if ui.small_button("▶").clicked() && *step + 1 < n {
            *step += 1;
        }
    });
    for (i, s) in w.steps.iter().enumerate() {
        let members: Vec<String> = s.members.iter().map(|m| format!("U{m}")).collect();
        let refused = w
            .refusals
            .get(&s.round)
            .map(|r| {
                let r: Vec<String> = r.iter().map(|u| format!("U{u}")).collect();
                format!("; refused: {}", r.join(", "))
            })
            .unwrap_or_default();
        let text = format!(
            "request round {}: {{{}}} v = {:.3}{}{refused}",
            s.round,
            members.join(","),
            s.value,
            if s.feasible { "" } else { " (infeasible)" }
        );
        if ui.selectable_label(i == *step, text).clicked() {
            *step = i;
        }
    }
    if let Some(moves) = w.moves.get(*step).filter(|m| !m.is_empty()) {
        ui.label(format!(
            "merge-and-split, from the leader U{} (and those who already said yes):",
            c.leader
        ));
        for m in moves {
            ui.label(match m {
                crate::game::Move::Merge { uav, value } => {
                    format!("  merge U{uav} → v = {value:.3}")
                }
                crate::game::Move::Split { uavs, value } => {
                    let u: Vec<String> = uavs.iter().map(|u| format!("U{u}")).collect();
                    format!("  split {{{}}} → v = {value:.3}", u.join(","))
                }
            });
        }
    }
}

/// The selected UAV: resources, credit and trust, state, coalition.
fn selection(
    ui: &mut egui::Ui,
    scene: &Scene,
    id: UavId,
    trust: Option<f64>,
    evidence: Option<(f64, crate::scene::Evidence)>,
) {
    let Some(u) = scene.uav(id) else {
        ui.label(format!("U{id}: not in this frame"));
        return;
    };
    ui.label(format!(
        "U{} · {}{}",
        u.id,
        u.state.name(),
        if u.selfish { " · selfish" } else { "" }
    ));
    match trust {
        Some(t) => ui.label(format!("credit {:.3} · trust {t:.3}", u.credit)),
        None => ui.label(format!("credit {:.3}", u.credit)),
    };
    if let Some((t, e)) = evidence {
        ui.label(format!("last task ({t:.1} s): {}", e.describe()));
    }
    let coalition = u.coalition.and_then(|k| scene.coalition(k));
    ui.label(match coalition {
        Some(c) => format!("{}{}", c.label(), if u.leader { " (leader)" } else { "" }),
        None => "no coalition".into(),
    });
    let res: Vec<String> = u
        .resources
        .iter()
        .enumerate()
        .map(|(j, r)| {
            let name = scene.resource_names.get(j).map_or("?", String::as_str);
            format!("{name} {r:.2}")
        })
        .collect();
    ui.label(format!("resources: {}", res.join(", ")));
    ui.label(format!(
        "position ({:.0}, {:.0}, {:.0}) m",
        u.position.x, u.position.y, u.position.z
    ));
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::{CameraPreset, DrawOptions};
    use egui_kittest::kittest::Queryable;
    use egui_kittest::Harness;

    /// A click on a coalition's label shows why it is what it is: its value terms, the fate of
    /// every candidate and the formation steps; a second click hides it.
    #[test]
    fn clicking_a_coalition_shows_its_value_terms_and_candidates() {
        let s = crate::scenario::resolve("paper").unwrap();
        let source = crate::rounds::RoundScenes::new(s, crate::game::Method::MergeSplit, 2);
        let mut player = Player::new(
            Box::new(source),
            DrawOptions::default(),
            CameraPreset::default(),
        );
        player.produce_until(1.0, 10).unwrap();
        player.time_s = 1.0;
        let idx = player.index().unwrap();
        let scene = player.timeline.frames[idx].clone();
        let c = scene
            .coalitions
            .first()
            .expect("round 1 forms a coalition")
            .clone();
        let mut h = Harness::builder()
            .with_size(egui::vec2(1280.0, 900.0))
            .with_context_setup(|ctx| ctx.set_fonts(crate::render::egui_fonts()))
            .build_ui_state(
                move |ui, p: &mut Player| {
                    let mut action = UiAction::default();
                    panels(ui, p, idx, &mut action);
                },
                player,
            );
        h.run();
        assert!(
            h.query_by_label_contains("v(S)").is_none(),
            "no why before a click"
        );
        h.get_by_label(&c.label()).click();
        h.run();
        assert_eq!(h.state().coalition, Some(c.task));
        h.get_by_label(&format!("why {}", c.label()));
        h.get_by_label("credit  α1·ΣC");
        h.get_by_label(&format!("{:+.3}", c.terms.credit));
        h.get_by_label(&format!("{:+.3}", c.value));
        let why = c.why.as_ref().expect("the rounds record why");
        for (u, fate) in &why.candidates {
            h.get_by_label(&format!("  U{u}: {}", fate.describe()));
        }
        h.get_by_label_contains("request round 1:");
        let step = why.steps.len() - 1;
        let merges = why.moves[step]
            .iter()
            .filter(|m| matches!(m, crate::game::Move::Merge { .. }))
            .count();
        assert!(merges > 0);
        assert_eq!(h.get_all_by_label_contains("  merge U").count(), merges);
        h.get_by_label(&c.label()).click();
        h.run();
        assert_eq!(h.state().coalition, None);
        assert!(h.query_by_label_contains("v(S)").is_none());
    }
}
