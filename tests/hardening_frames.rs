//! Issue 28, case 4: a frame sequence is counted before anything is drawn. `covey render paper
//! --every 1e-300 --until 2 --out-dir D` drew nothing and ignored SIGTERM for ten minutes; now
//! a sequence or video of more than `scenario::limits::MAX_FRAMES` frames is refused at once
//! (exit 2, the message naming the count and the limit) and no folder or file is left.

mod common;

use common::cli::{covey_in, stderr};

#[test]
fn too_many_frames_are_refused_before_the_first_is_drawn() {
    let tmp = tempfile::tempdir().unwrap();
    let cases: &[&[&str]] = &[
        &[
            "render",
            "paper",
            "--every",
            "1e-300",
            "--until",
            "2",
            "--out-dir",
            "D",
        ],
        &[
            "render", "paper", "--every", "1e-300", "--until", "2", "--video", "v.gif",
        ],
        &[
            "render",
            "paper",
            "--mode",
            "rounds",
            "--every",
            "0.0001",
            "--out-dir",
            "D",
        ],
    ];
    for args in cases {
        let out = covey_in(tmp.path(), args);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains("frames, more than the limit of 1e5"),
            "{args:?}: {err}"
        );
        assert!(err.contains("MAX_FRAMES"), "{err}");
        assert!(
            std::fs::read_dir(tmp.path()).unwrap().next().is_none(),
            "{args:?} left nothing behind"
        );
    }
    let limits = covey::scenario::limits::check_frame_count(1.0, 99_999.0, "x");
    assert!(limits.is_ok(), "100 000 frames is the limit itself");
    assert!(covey::scenario::limits::check_frame_count(1.0, 100_000.0, "x").is_err());
    assert!(covey::scenario::limits::check_frame_count(f64::MIN_POSITIVE, 1.0, "x").is_err());
}
