//! Data files built into the binary from `assets/` (see `assets/README.md`).

/// DejaVu Sans (Bitstream Vera / Arev licence, `assets/fonts/DejaVuSans-LICENSE.txt`): the study
/// plots' font and the renderer's fallback behind egui's default fonts, so no system font is
/// needed anywhere.
pub static DEJAVU_SANS: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");
