//! Texture readback: the one place that knows about `COPY_BYTES_PER_ROW_ALIGNMENT`.
//!
//! A texture-to-buffer copy needs each row padded to a multiple of 256 bytes; [`RowLayout`] says
//! how, and [`RowLayout::unpad`] turns the padded buffer back into tightly packed rows.

/// How the rows of a `width × height` image with `bytes_per_pixel` lie in a copy buffer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RowLayout {
    /// Pixels per row.
    pub width: u32,
    /// Rows.
    pub height: u32,
    /// Bytes of one pixel.
    pub bytes_per_pixel: u32,
}

impl RowLayout {
    /// The layout of a `width × height` RGBA8 image.
    pub fn rgba8(width: u32, height: u32) -> Self {
        RowLayout {
            width,
            height,
            bytes_per_pixel: 4,
        }
    }

    /// Bytes of one row without padding.
    pub fn unpadded_bytes_per_row(&self) -> u32 {
        self.width * self.bytes_per_pixel
    }

    /// Bytes of one row in the copy buffer: rounded up to `COPY_BYTES_PER_ROW_ALIGNMENT` (256).
    pub fn padded_bytes_per_row(&self) -> u32 {
        let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        self.unpadded_bytes_per_row().div_ceil(align) * align
    }

    /// Size of the copy buffer.
    pub fn buffer_size(&self) -> u64 {
        self.padded_bytes_per_row() as u64 * self.height as u64
    }

    /// The tightly packed rows of a padded copy buffer.
    pub fn unpad(&self, padded: &[u8]) -> Vec<u8> {
        let (src, dst) = (
            self.padded_bytes_per_row() as usize,
            self.unpadded_bytes_per_row() as usize,
        );
        let mut out = Vec::with_capacity(dst * self.height as usize);
        for row in padded.chunks(src).take(self.height as usize) {
            out.extend_from_slice(&row[..dst]);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_pad_to_256_bytes() {
        // 320 px × 4 B = 1280 B = 5 × 256: no padding. 100 px × 4 = 400 → 512. 1 px → 256.
        assert_eq!(RowLayout::rgba8(320, 1).padded_bytes_per_row(), 1280);
        assert_eq!(RowLayout::rgba8(100, 1).padded_bytes_per_row(), 512);
        assert_eq!(RowLayout::rgba8(1, 1).padded_bytes_per_row(), 256);
        assert_eq!(RowLayout::rgba8(100, 3).buffer_size(), 1536);
    }

    #[test]
    fn unpad_drops_the_padding_of_every_row() {
        // 3 × 2 RGBA image: rows of 12 bytes padded to 256.
        let l = RowLayout::rgba8(3, 2);
        let mut padded = vec![0xEE; l.buffer_size() as usize];
        for y in 0..2 {
            for x in 0..12 {
                padded[y * 256 + x] = (y * 12 + x) as u8;
            }
        }
        let out = l.unpad(&padded);
        assert_eq!(out, (0..24).collect::<Vec<u8>>());
    }
}
