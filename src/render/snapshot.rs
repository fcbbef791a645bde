//! Image comparison for snapshot tests: a per-pixel tolerance metric and the diff image.
//!
//! Two RGBA8 images of the same size are compared pixel by pixel; a pixel *differs* when any
//! channel differs by more than [`Tolerance::channel`]. The comparison passes when the fraction of
//! differing pixels is at most [`Tolerance::max_fraction`]. This forgives antialiasing and
//! rasteriser rounding differences between adapters while catching anything that moved.

/// What the comparison forgives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerance {
    /// Largest per-channel difference (0–255) still counted as equal.
    pub channel: u8,
    /// Largest fraction of differing pixels that still passes.
    pub max_fraction: f64,
}

/// The result of comparing two images.
#[derive(Clone, Debug, PartialEq)]
pub struct Comparison {
    /// Pixels whose largest channel difference exceeds the tolerance.
    pub differing: usize,
    /// All pixels.
    pub total: usize,
    /// Largest channel difference anywhere.
    pub max_channel_diff: u8,
    /// Mean absolute channel difference over all channels, 0–255.
    pub mean_abs_diff: f64,
    /// RGBA8 image: the expected image dimmed, with differing pixels in red.
    pub diff_image: Vec<u8>,
}

impl Comparison {
    /// Fraction of differing pixels.
    pub fn fraction(&self) -> f64 {
        self.differing as f64 / self.total.max(1) as f64
    }

    /// Whether the comparison passes `tol`.
    pub fn passes(&self, tol: Tolerance) -> bool {
        self.fraction() <= tol.max_fraction
    }
}

/// Compares two RGBA8 images of equal length (the caller checks the sizes).
pub fn compare(actual: &[u8], expected: &[u8], tol: Tolerance) -> Comparison {
    assert_eq!(actual.len(), expected.len(), "images of different sizes");
    let mut differing = 0;
    let mut max_channel_diff = 0u8;
    let mut sum = 0u64;
    let mut diff_image = Vec::with_capacity(actual.len());
    for (a, e) in actual.chunks_exact(4).zip(expected.chunks_exact(4)) {
        let d = (0..4).map(|c| a[c].abs_diff(e[c])).max().unwrap_or(0);
        sum += (0..4).map(|c| a[c].abs_diff(e[c]) as u64).sum::<u64>();
        max_channel_diff = max_channel_diff.max(d);
        if d > tol.channel {
            differing += 1;
            diff_image.extend_from_slice(&[255, 0, 0, 255]);
        } else {
            diff_image.extend_from_slice(&[e[0] / 3, e[1] / 3, e[2] / 3, 255]);
        }
    }
    Comparison {
        differing,
        total: actual.len() / 4,
        max_channel_diff,
        mean_abs_diff: sum as f64 / actual.len().max(1) as f64,
        diff_image,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TOL: Tolerance = Tolerance {
        channel: 10,
        max_fraction: 0.25,
    };

    #[test]
    fn identical_images_pass_with_no_difference() {
        let img = vec![7u8; 4 * 4];
        let c = compare(&img, &img, TOL);
        assert_eq!(
            (c.differing, c.max_channel_diff, c.mean_abs_diff),
            (0, 0, 0.0)
        );
        assert!(c.passes(TOL));
    }

    #[test]
    fn small_differences_are_forgiven_and_large_ones_counted() {
        // 4 pixels: one off by 10 (forgiven), one off by 11 in one channel (differs).
        let e = vec![100u8; 16];
        let mut a = e.clone();
        a[0] = 110;
        a[5] = 89;
        let c = compare(&a, &e, TOL);
        assert_eq!(c.differing, 1);
        assert_eq!(c.total, 4);
        assert_eq!(c.max_channel_diff, 11);
        assert!((c.mean_abs_diff - 21.0 / 16.0).abs() < 1e-12);
        assert!(c.passes(TOL)); // 1/4 = 0.25 ≤ 0.25
        a[8] = 0; // a second differing pixel: 2/4 > 0.25
        assert!(!compare(&a, &e, TOL).passes(TOL));
        assert_eq!(&compare(&a, &e, TOL).diff_image[4..8], &[255, 0, 0, 255]);
    }
}
