//! The paper study's figures are the same bytes for a fixed seed: Fig. 2, Fig. 3 and Fig. 4 at
//! one-column width (3.5 in) are compared byte for byte with golden SVGs in `tests/snapshots/`
//! (SVG is text: no tolerance is needed, and none is used). `UPDATE_SNAPSHOTS=1 cargo test --test
//! study_figures` rewrites the goldens; a mismatch writes `NAME.actual.svg` to
//! `tests/snapshots/failures/` and says how to update. Also checks what the figures must show:
//! sizes in inches, no title, Fig. 2's per-UAV `S_i{U_j}` labels, Fig. 3's paired panel and
//! Fig. 4's bold dashed selfish lines.

use covey::study::{self, paper::PaperConfig, ExecOptions, StudyConfig};
use std::path::{Path, PathBuf};

fn snapshots() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/snapshots")
}

/// Compares `actual` with `tests/snapshots/NAME.svg` byte for byte.
fn check_svg(name: &str, actual: &str) {
    let golden = snapshots().join(format!("{name}.svg"));
    if std::env::var("UPDATE_SNAPSHOTS").is_ok_and(|v| v == "1") {
        std::fs::write(&golden, actual).unwrap();
        eprintln!("updated {}", golden.display());
        return;
    }
    let expected = std::fs::read_to_string(&golden).unwrap_or_default();
    if expected != actual {
        let failures = snapshots().join("failures");
        std::fs::create_dir_all(&failures).unwrap();
        let out = failures.join(format!("{name}.actual.svg"));
        std::fs::write(&out, actual).unwrap();
        let line = expected
            .lines()
            .zip(actual.lines())
            .position(|(a, b)| a != b)
            .map_or("(lengths differ)".to_string(), |i| {
                format!("line {}", i + 1)
            });
        panic!(
            "golden `{name}.svg` differs at {line} (or is missing)\n  actual: {}\n  If the change \
             is intended, update the goldens with `UPDATE_SNAPSHOTS=1 cargo test --test \
             study_figures` and commit tests/snapshots/.",
            out.display()
        );
    }
}

#[test]
fn the_paper_figures_match_their_goldens() {
    let dir = tempfile::tempdir().unwrap();
    let config = StudyConfig::Paper(PaperConfig {
        scenario: "paper".into(),
        seed: 7,
        seeds: 3,
        rounds: 8,
        render: false,
    });
    study::execute(&config, dir.path(), &ExecOptions::default()).expect("study runs");
    let read = |f: &str| std::fs::read_to_string(dir.path().join(f)).unwrap();
    for stem in ["fig2_coalitions", "fig3_efficiency", "fig4_credits"] {
        let single = read(&format!("{stem}.svg"));
        let wide = read(&format!("{stem}_wide.svg"));
        assert!(single.starts_with("<svg width=\"3.5in\""), "{stem}: 3.5 in");
        assert!(wide.starts_with("<svg width=\"7.16in\""), "{stem}: 7.16 in");
        assert!(!single.contains("Fig."), "{stem}: no title in the figure");
        // 8 pt text at the printed size (a view box at 300 dpi).
        assert!(
            single.contains("font-size=\"33.33333333333333\""),
            "{stem}: 8 pt"
        );
        for f in [format!("{stem}.png"), format!("{stem}_wide.png")] {
            let bytes = std::fs::read(dir.path().join(&f)).unwrap();
            assert_eq!(&bytes[1..4], b"PNG", "{f}");
            // The pHYs chunk: 11 811 pixels per metre (300 dpi).
            let phys = bytes.windows(4).position(|w| w == b"pHYs").expect("pHYs");
            assert_eq!(&bytes[phys + 4..phys + 8], &11811u32.to_be_bytes(), "{f}");
        }
        check_svg(stem, &single);
    }
    let fig2 = read("fig2_coalitions.svg");
    assert!(
        fig2.contains("east, m") && fig2.contains("north, m"),
        "axes in metres"
    );
    for label in ["S1{U1}", "S2{U2}"] {
        assert!(fig2.contains(label), "per-UAV labels: the leaders {label}");
    }
    assert!(fig2.contains("Table 1: S1{"), "the Table 1 inset");
    let fig3 = read("fig3_efficiency.svg");
    assert!(
        fig3.contains("paired E.F. difference"),
        "Fig. 3's paired panel"
    );
    let fig4 = read("fig4_credits.svg");
    assert!(
        fig4.contains("selfish followers"),
        "selfish followers in the legend"
    );
}
