//! The window: `covey view paper --screenshot out.png --frames N` opens a winit window under
//! Xvfb, draws N frames of the paper scenario (rounds mode, paused at round 2; and the mission
//! at t = 30 s, at two window sizes) with its egui panels and captures exactly what it shows: the
//! 3-D view fills the area the panels leave, so the whole field is beside the panel. The
//! captures are compared with `tests/snapshots/window_paper_r2.png`,
//! `window_paper_mission_t30.png` and `window_paper_mission_t30_large.png`. It fails when
//! `xvfb-run` or a Vulkan adapter is missing (saying what to install) unless
//! `COVEY_SKIP_GPU_TESTS=1`.

#![cfg(feature = "window")]

mod common;

use std::process::Command;

#[test]
fn view_screenshot_matches_its_golden() {
    shot(
        &[
            "view", "paper", "--mode", "rounds", "--at", "2", "--size", "640x400", "--frames", "4",
        ],
        "window_paper_r2",
        [640, 400],
    );
}

#[test]
fn view_screenshot_of_the_mission_matches_its_golden() {
    shot(
        &[
            "view", "paper", "--at", "30", "--size", "640x400", "--frames", "4",
        ],
        "window_paper_mission_t30",
        [640, 400],
    );
}

#[test]
fn view_screenshot_at_a_larger_size_matches_its_golden() {
    shot(
        &[
            "view", "paper", "--at", "30", "--size", "1280x720", "--frames", "4",
        ],
        "window_paper_mission_t30_large",
        [1280, 720],
    );
}

fn shot(args: &[&str], golden: &str, expect: [u32; 2]) {
    if common::gpu().is_none() {
        return;
    }
    let have_xvfb = Command::new("sh")
        .args(["-c", "command -v xvfb-run"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !have_xvfb {
        assert!(
            common::skip(),
            "the window test needs Xvfb: `apt-get install -y xvfb` (or COVEY_SKIP_GPU_TESTS=1)"
        );
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let shot = dir.path().join("shot.png");
    let o = Command::new("xvfb-run")
        .args(["-a", "-s", "-screen 0 1600x1000x24"])
        .arg(common::cli::EXE)
        .args(args)
        .arg("--screenshot")
        .arg(&shot)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("xvfb-run runs");
    assert!(
        o.status.success(),
        "covey view failed ({:?}):\n{}\n{}",
        o.status,
        common::cli::stdout(&o),
        common::cli::stderr(&o)
    );
    let (size, px) = covey::render::read_png(&shot).unwrap();
    assert_eq!(size, expect);
    common::check_snapshot(golden, size, &px);
}
