//! Shared helpers of the GPU tests: find an adapter or fail saying what to install, and compare
//! an image with its golden under `tests/snapshots/`.

use covey::render::snapshot::{compare, Tolerance};
use covey::render::{read_png, write_png, Gpu};
use std::path::{Path, PathBuf};

/// The tolerance of every snapshot, set on Mesa lavapipe 22.3.6 (llvmpipe, LLVM 15, 2-core
/// x86_64), measured by `the_tolerance_catches_a_turned_camera_and_a_moved_uav` in
/// `tests/render_snapshots.rs`: two renders there are byte-identical (0 differing pixels); turning
/// the camera by 1° differs in 4 805 of 57 600 pixels (8.3 %) of the paper scene at 320×180, and
/// moving one UAV by 2 % of the field radius in 167 (0.29 %). A channel step of 16/255 forgives
/// rounding and antialiasing differences of other adapters; 0.05 % of the pixels (28 at 320×180)
/// still catches one moved UAV with a margin of 6×.
pub const TOLERANCE: Tolerance = Tolerance {
    channel: 16,
    max_fraction: 0.0005,
};

/// A headless GPU, or `None` when the run opted out with `COVEY_SKIP_GPU_TESTS=1`; with no adapter
/// and no opt-out it panics saying what to install. Never a silent pass.
pub fn gpu() -> Option<Gpu> {
    match Gpu::headless() {
        Ok(g) => Some(g),
        Err(e) if skip() => {
            eprintln!("COVEY_SKIP_GPU_TESTS=1: skipping a GPU test ({e})");
            None
        }
        Err(e) => panic!(
            "{e}\nThe GPU tests need a Vulkan adapter. On Debian/Ubuntu: \
             `apt-get install -y mesa-vulkan-drivers` (software lavapipe, no GPU needed); \
             or set COVEY_SKIP_GPU_TESTS=1 to skip them explicitly."
        ),
    }
}

/// Whether the run opted out of GPU tests.
pub fn skip() -> bool {
    std::env::var("COVEY_SKIP_GPU_TESTS").is_ok_and(|v| v == "1")
}

fn snapshots() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/snapshots")
}

/// Compares `rgba` (`size`) with `tests/snapshots/NAME.png`; with `UPDATE_SNAPSHOTS=1` it writes
/// the golden instead (a missing golden fails otherwise). On failure writes
/// `NAME.actual.png` and `NAME.diff.png` to `tests/snapshots/failures/` and panics saying how to
/// update.
pub fn check_snapshot(name: &str, size: [u32; 2], rgba: &[u8]) {
    let golden = snapshots().join(format!("{name}.png"));
    if std::env::var("UPDATE_SNAPSHOTS").is_ok_and(|v| v == "1") {
        write_png(&golden, size, rgba).unwrap();
        eprintln!("updated {}", golden.display());
        return;
    }
    let failures = snapshots().join("failures");
    let fail = |why: String, diff: Option<&[u8]>| -> ! {
        std::fs::create_dir_all(&failures).unwrap();
        let actual = failures.join(format!("{name}.actual.png"));
        write_png(&actual, size, rgba).unwrap();
        if let Some(d) = diff {
            write_png(&failures.join(format!("{name}.diff.png")), size, d).unwrap();
        }
        panic!(
            "snapshot `{name}`: {why}\n  actual: {}\n  diff:   {}\n  If the change is intended, \
             update the goldens with `UPDATE_SNAPSHOTS=1 cargo test` and commit tests/snapshots/.",
            actual.display(),
            failures.join(format!("{name}.diff.png")).display()
        )
    };
    let (gsize, expected) = match read_png(&golden) {
        Ok(g) => g,
        Err(e) => fail(format!("no golden ({e})"), None),
    };
    if gsize != size {
        fail(format!("size {size:?}, golden {gsize:?}"), None);
    }
    let c = compare(rgba, &expected, TOLERANCE);
    if !c.passes(TOLERANCE) {
        fail(
            format!(
                "{} of {} pixels ({:.3} %) differ by more than {}/255 (allowed {:.3} %); \
                 max channel difference {}, mean {:.3}",
                c.differing,
                c.total,
                100.0 * c.fraction(),
                TOLERANCE.channel,
                100.0 * TOLERANCE.max_fraction,
                c.max_channel_diff,
                c.mean_abs_diff
            ),
            Some(&c.diff_image),
        );
    }
}
