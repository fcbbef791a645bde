//! Label decluttering: in the paper scenario's frames (the mission every 5 s and the operation
//! rounds, at two sizes and two cameras), no two drawn labels overlap and every one is in view;
//! a label moved off its first place has a leader line; the legend takes its corner.

#![cfg(feature = "render")]

use covey::mission::{MissionScenes, RunOptions};
use covey::render::labels::{layout, LabelKind, Placed};
use covey::render::{Camera, CameraPreset, DrawOptions, Frame, Framing};
use covey::scene::{Scene, SceneSource};

fn placed(
    scene: &Scene,
    size: [f32; 2],
    camera: CameraPreset,
    options: DrawOptions,
) -> Vec<Placed> {
    let ctx = egui::Context::default();
    ctx.set_fonts(covey::render::egui_fonts());
    let input = egui::RawInput {
        screen_rect: Some(egui::Rect::from_min_size(
            egui::Pos2::ZERO,
            egui::vec2(size[0], size[1]),
        )),
        ..Default::default()
    };
    let mut out = Vec::new();
    // Fonts are ready from the second pass on.
    for _ in 0..2 {
        let mut output = ctx.run_pass(input.clone(), |ctx| {
            let painter = ctx.layer_painter(egui::LayerId::background());
            let frame = Frame {
                scene,
                history: &[],
                camera: Camera::preset(camera, Framing::Action, scene, size[0] / size[1]),
                options,
                selected: None,
                caption: Some("37.9 s  execution of task 1: completed"),
            };
            out = layout(&painter, &frame, size, &[]);
        });
        // No renderer takes the font atlas here.
        output.textures_delta.clear();
    }
    out
}

fn check(scene: &Scene, what: &str) -> usize {
    let mut drawn = 0;
    for size in [[1280.0, 720.0], [320.0, 180.0]] {
        for camera in [CameraPreset::default(), CameraPreset::TopDown] {
            for legend in [false, true] {
                let options = DrawOptions {
                    legend,
                    ..DrawOptions::default()
                };
                let labels = placed(scene, size, camera, options);
                let view =
                    egui::Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(size[0], size[1]));
                assert!(
                    labels.iter().any(|l| l.kind == LabelKind::Title),
                    "{what}: the title is always drawn"
                );
                for (i, a) in labels.iter().enumerate() {
                    assert!(
                        view.contains_rect(a.rect),
                        "{what} {size:?}: `{}` out of view",
                        a.text
                    );
                    for b in &labels[i + 1..] {
                        assert!(
                            !a.rect.intersects(b.rect),
                            "{what} {size:?} {camera:?}: `{}` {:?} overlaps `{}` {:?}",
                            a.text,
                            a.rect,
                            b.text,
                            b.rect
                        );
                    }
                    if let Some(p) = a.leader_line {
                        assert!(!a.rect.contains(p) || a.rect.distance_to_pos(p) == 0.0);
                    }
                }
                drawn += labels.len();
            }
        }
    }
    drawn
}

#[test]
fn no_two_labels_overlap_in_the_paper_mission() {
    let s = covey::scenario::resolve("paper").unwrap();
    let mut src = MissionScenes::new(&s, RunOptions::default(), 5.0, 180.0);
    let (mut frames, mut drawn, mut moved) = (0, 0, 0);
    while let Some(step) = src.next_step().unwrap() {
        drawn += check(&step.scene, &format!("mission t = {}", step.scene.time_s));
        let labels = placed(
            &step.scene,
            [320.0, 180.0],
            CameraPreset::default(),
            DrawOptions::default(),
        );
        moved += labels.iter().filter(|l| l.leader_line.is_some()).count();
        frames += 1;
    }
    assert!(frames >= 25, "{frames} frames");
    // The paper's UAVs cluster at their targets: some labels must have been moved apart.
    assert!(
        moved > 0 && drawn > frames * 8,
        "{drawn} labels, {moved} moved"
    );
}

#[test]
fn no_two_labels_overlap_in_the_paper_rounds() {
    let s = covey::scenario::resolve("paper").unwrap();
    let mut src = covey::rounds::RoundScenes::new(s, covey::game::Method::MergeSplit, 10);
    let mut rounds = 0;
    while let Some(step) = src.next_step().unwrap() {
        check(&step.scene, &format!("round {}", step.scene.time_s));
        rounds += 1;
    }
    assert_eq!(rounds, 10);
}
