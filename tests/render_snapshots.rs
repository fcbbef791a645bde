//! Guards what the renderer draws: the paper scenario in rounds mode at rounds 1 and 5, the paper
//! mission at t = 20 s and 60 s (with flight trails), and a 1 000-UAV synthetic swarm, rendered offscreen at 320×180 and compared with the goldens in
//! `tests/snapshots/` (tolerance and how it was set: `tests/common/mod.rs`). Also guards that
//! rendering is deterministic: the same scene gives the same bytes on the same adapter.

#![cfg(feature = "render")]

mod common;

use covey::game::Method;
use covey::mission::{MissionScenes, RunOptions};
use covey::render::{
    render_rgba, Camera, CameraPreset, DrawOptions, Frame, Framing, Offscreen, Renderer,
    COLOR_FORMAT,
};
use covey::rounds::RoundScenes;
use covey::scenario::{self, PAPER_SCENARIO};
use covey::scene::{collect, Scene, Timeline};

const SIZE: [u32; 2] = [320, 180];

fn paper_timeline(rounds: u32) -> Timeline {
    let s = scenario::parse(PAPER_SCENARIO, "paper.toml").unwrap();
    collect(
        &mut RoundScenes::new(s, Method::MergeSplit, rounds),
        usize::MAX,
    )
    .unwrap()
}

fn render(
    gpu: &covey::render::Gpu,
    scene: &Scene,
    history: &[Scene],
    preset: CameraPreset,
) -> Vec<u8> {
    let mut r = Renderer::new(gpu, COLOR_FORMAT);
    let target = Offscreen::new(gpu, SIZE);
    let frame = Frame {
        scene,
        history,
        camera: Camera::preset(
            preset,
            Framing::Action,
            scene,
            SIZE[0] as f32 / SIZE[1] as f32,
        ),
        options: DrawOptions {
            trails: false,
            sensing: true,
            ..DrawOptions::default()
        },
        selected: None,
        caption: None,
    };
    render_rgba(gpu, &mut r, &target, &frame).unwrap()
}

#[test]
fn paper_rounds_1_and_5_match_their_goldens() {
    let Some(gpu) = common::gpu() else { return };
    let t = paper_timeline(5);
    for round in [1usize, 5] {
        let i = t.index_at(round as f64).unwrap();
        assert_eq!(t.frames[i].time_s, round as f64);
        let px = render(&gpu, &t.frames[i], &t.frames[..i], CameraPreset::default());
        common::check_snapshot(&format!("paper_rounds_r{round}"), SIZE, &px);
    }
}

#[test]
fn paper_round_1_top_down_matches_its_golden() {
    let Some(gpu) = common::gpu() else { return };
    let t = paper_timeline(1);
    let px = render(&gpu, &t.frames[0], &[], CameraPreset::TopDown);
    common::check_snapshot("paper_rounds_r1_top", SIZE, &px);
}

#[test]
fn swarm_of_1000_matches_its_golden() {
    let Some(gpu) = common::gpu() else { return };
    let s = Scene::synthetic_swarm(1000);
    let px = render(&gpu, &s, &[], CameraPreset::default());
    common::check_snapshot("swarm_1000", SIZE, &px);
}

#[test]
fn the_same_scene_gives_the_same_bytes() {
    let Some(gpu) = common::gpu() else { return };
    let t = paper_timeline(2);
    let a = render(&gpu, &t.frames[1], &t.frames[..1], CameraPreset::default());
    let b = render(&gpu, &t.frames[1], &t.frames[..1], CameraPreset::default());
    assert!(a == b, "two renders of one scene differ");
}

#[test]
fn the_tolerance_catches_a_turned_camera_and_a_moved_uav() {
    // The metric must not forgive a real change: turning the camera by 1°, or moving one UAV by
    // 2 % of the field radius, fails the comparison.
    let Some(gpu) = common::gpu() else { return };
    let t = paper_timeline(1);
    let s = &t.frames[0];
    let a = render(&gpu, s, &[], CameraPreset::Orbit { yaw_deg: -60.0 });
    let turned = render(&gpu, s, &[], CameraPreset::Orbit { yaw_deg: -59.0 });
    let mut moved = s.clone();
    moved.uavs[7].position.x += 0.02 * s.field.radius_m;
    let moved = render(&gpu, &moved, &[], CameraPreset::Orbit { yaw_deg: -60.0 });
    for (what, b) in [("1° turn", turned), ("one UAV moved 2 %", moved)] {
        let c = covey::render::snapshot::compare(&a, &b, common::TOLERANCE);
        eprintln!(
            "{what}: {} pixels ({:.3} %) differ",
            c.differing,
            100.0 * c.fraction()
        );
        assert!(!c.passes(common::TOLERANCE), "{what} passes the tolerance");
    }
}

#[test]
fn paper_mission_at_20_and_60_s_matches_its_goldens() {
    let Some(gpu) = common::gpu() else { return };
    let s = scenario::parse(PAPER_SCENARIO, "paper.toml").unwrap();
    let t = collect(
        &mut MissionScenes::new(&s, RunOptions::default(), 1.0, 60.0),
        usize::MAX,
    )
    .unwrap();
    for at in [20.0, 60.0] {
        let i = t.index_at(at).unwrap();
        assert!((t.frames[i].time_s - at).abs() < 1e-6);
        let mut r = Renderer::new(&gpu, COLOR_FORMAT);
        let target = Offscreen::new(&gpu, SIZE);
        let scene = &t.frames[i];
        let frame = Frame {
            scene,
            history: &t.frames[..i],
            camera: Camera::preset(
                CameraPreset::default(),
                Framing::Action,
                scene,
                SIZE[0] as f32 / SIZE[1] as f32,
            ),
            options: DrawOptions {
                trails: true,
                sensing: false,
                ..DrawOptions::default()
            },
            selected: None,
            caption: None,
        };
        let px = render_rgba(&gpu, &mut r, &target, &frame).unwrap();
        common::check_snapshot(&format!("paper_mission_t{at:.0}"), SIZE, &px);
    }
}

/// `demo:city` at 30 s (MODEL.md §8b): the lit blocks, the base in its crossing, coalition S2's
/// solid link to its target and dashed one to the base it does not see.
#[test]
fn demo_city_at_30_s_matches_its_golden() {
    let Some(gpu) = common::gpu() else { return };
    let s = scenario::resolve("demo:city").unwrap();
    let t = collect(
        &mut MissionScenes::new(&s, RunOptions::default(), 1.0, 30.0),
        usize::MAX,
    )
    .unwrap();
    let i = t.index_at(30.0).unwrap();
    let scene = &t.frames[i];
    assert!(!scene.obstacles.is_empty() && !scene.coalitions.is_empty());
    const CITY: [u32; 2] = [480, 270];
    let mut r = Renderer::new(&gpu, COLOR_FORMAT);
    let target = Offscreen::new(&gpu, CITY);
    let frame = Frame {
        scene,
        history: &t.frames[..i],
        camera: Camera::preset(
            CameraPreset::default(),
            Framing::Field,
            scene,
            CITY[0] as f32 / CITY[1] as f32,
        ),
        options: DrawOptions::default(),
        selected: None,
        caption: None,
    };
    let px = render_rgba(&gpu, &mut r, &target, &frame).unwrap();
    common::check_snapshot("demo_city_t30", CITY, &px);
}
