//! `covey render --video`: a GIF of the right frame count and size, looping, with the palette's
//! key colours intact; MP4 and WebM through ffmpeg (scripts/test.sh installs it as root; without
//! it the test fails saying so, unless COVEY_SKIP_GPU_TESTS=1); a clear error naming the package
//! when ffmpeg is missing, and no partial file left by any failure.

#![cfg(feature = "render")]

mod common;

use common::cli::{command, file_names, stderr, stdout};
use std::path::Path;
use std::process::{Command, Output};

/// `covey ARGS`, with `PATH` set to `path_env` where one is given.
fn covey(args: &[&str], path_env: Option<&str>) -> Output {
    let mut c = command();
    c.args(args);
    if let Some(p) = path_env {
        c.env("PATH", p);
    }
    c.output().expect("covey runs")
}

/// Nothing but `name` in `dir` (no `.partial-` file left behind).
fn only(dir: &Path, names: &[&str]) {
    let found = file_names(dir);
    assert_eq!(found, names, "{}", dir.display());
}

#[test]
fn a_gif_has_every_frame_and_keeps_the_key_colours() {
    if common::gpu().is_none() {
        return;
    }
    let d = tempfile::tempdir().unwrap();
    let gif_path = d.path().join("paper.gif");
    let o = covey(
        &[
            "render",
            "paper",
            "--every",
            "2",
            "--until",
            "20",
            "--size",
            "320x180",
            "--legend",
            "--video",
            gif_path.to_str().unwrap(),
            "--fps",
            "5",
        ],
        None,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("11 frames, 320x180, 5 fps"));
    only(d.path(), &["paper.gif"]);
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::RGBA);
    let mut dec = opts
        .read_info(std::fs::File::open(&gif_path).unwrap())
        .unwrap();
    assert_eq!((dec.width(), dec.height()), (320, 180));
    let (mut frames, mut legend_grey) = (0, false);
    // The free UAVs' grey: drawn flat only in the legend's dot (the bodies are lit).
    let neutral = covey::render::palette::NEUTRAL.map(|c| (c * 255.0).round() as u8);
    assert!(covey::render::palette::keys().contains(&neutral));
    while let Some(f) = dec.read_next_frame().unwrap() {
        assert_eq!(f.delay, 20, "5 fps is 20 cs a frame");
        legend_grey |= f.buffer.chunks(4).any(|p| p[..3] == neutral);
        frames += 1;
    }
    assert_eq!(frames, 11);
    assert!(legend_grey, "the legend's grey dot kept its exact colour");
}

#[test]
fn mp4_and_webm_go_through_ffmpeg() {
    if common::gpu().is_none() {
        return;
    }
    let have = Command::new("ffmpeg")
        .arg("-version")
        .output()
        .is_ok_and(|o| o.status.success());
    assert!(
        have,
        "the MP4/WebM test needs ffmpeg: `apt-get install -y ffmpeg` (scripts/test.sh installs it as \
         root), or COVEY_SKIP_GPU_TESTS=1"
    );
    let d = tempfile::tempdir().unwrap();
    for (name, magic) in [
        ("a.mp4", &b"ftyp"[..]),
        ("a.webm", &[0x1a, 0x45, 0xdf, 0xa3][..]),
    ] {
        let p = d.path().join(name);
        let o = covey(
            &[
                "render",
                "paper",
                "--speed",
                "10",
                "--until",
                "12",
                "--size",
                "160x90",
                "--video",
                p.to_str().unwrap(),
            ],
            None,
        );
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        assert!(stdout(&o).contains("13 frames"), "{}", stdout(&o));
        let bytes = std::fs::read(&p).unwrap();
        let at = if name.ends_with(".mp4") { 4 } else { 0 };
        assert_eq!(&bytes[at..at + magic.len()], magic, "{name}");
    }
    only(d.path(), &["a.mp4", "a.webm"]);
}

#[test]
fn a_missing_ffmpeg_or_a_bad_name_is_a_clear_error_and_leaves_nothing() {
    if common::gpu().is_none() {
        return;
    }
    let d = tempfile::tempdir().unwrap();
    let mp4 = d.path().join("x.mp4");
    let o = covey(
        &[
            "render",
            "paper",
            "--every",
            "1",
            "--until",
            "3",
            "--size",
            "64x36",
            "--video",
            mp4.to_str().unwrap(),
        ],
        Some(d.path().to_str().unwrap()),
    );
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("apt-get install -y ffmpeg"),
        "{}",
        stderr(&o)
    );
    let avi = d.path().join("x.avi");
    let o = covey(
        &[
            "render",
            "paper",
            "--every",
            "1",
            "--video",
            avi.to_str().unwrap(),
        ],
        None,
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains(".gif, .mp4 or .webm"), "{}", stderr(&o));
    let o = covey(
        &[
            "render",
            "paper",
            "--video",
            d.path().join("y.gif").to_str().unwrap(),
        ],
        None,
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--every SECS"), "{}", stderr(&o));
    only(d.path(), &[]);
}
