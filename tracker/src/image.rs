//! The image buffers the detector reads: 8-bit BGR frames as cameras and
//! OpenCV's videoio deliver them, and masks.

/// A borrowed 8-bit BGR image, rows `stride` bytes apart.
#[derive(Debug, Clone, Copy)]
pub struct BgrImage<'a> {
    /// Pixels per row.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// Bytes from one row's start to the next (at least 3 x width).
    pub stride: usize,
    /// The pixels, B, G, R per pixel.
    pub data: &'a [u8],
}

/// An image that does not hold what its size says.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("a {width}x{height} BGR image with rows {stride} bytes apart needs {needed} bytes, the buffer has {len}")]
pub struct ImageSizeError {
    /// Pixels per row.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// Bytes per row.
    pub stride: usize,
    /// Bytes needed.
    pub needed: usize,
    /// Bytes given.
    pub len: usize,
}

impl<'a> BgrImage<'a> {
    /// A tightly packed image (stride 3 x width), checked against its buffer.
    pub fn new(width: usize, height: usize, data: &'a [u8]) -> Result<Self, ImageSizeError> {
        Self::with_stride(width, height, 3 * width, data)
    }

    /// An image with padded rows, checked against its buffer.
    pub fn with_stride(
        width: usize,
        height: usize,
        stride: usize,
        data: &'a [u8],
    ) -> Result<Self, ImageSizeError> {
        let needed = if height == 0 {
            0
        } else {
            stride * (height - 1) + 3 * width
        };
        if stride < 3 * width || data.len() < needed {
            return Err(ImageSizeError {
                width,
                height,
                stride,
                needed,
                len: data.len(),
            });
        }
        Ok(BgrImage {
            width,
            height,
            stride,
            data,
        })
    }

    /// Row `y`'s pixels (3 x width bytes).
    pub fn row(&self, y: usize) -> &'a [u8] {
        &self.data[y * self.stride..y * self.stride + 3 * self.width]
    }
}

/// A region of interest, pixels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Roi {
    /// Left column.
    pub x: usize,
    /// Top row.
    pub y: usize,
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
}

/// Which pixels to look at: non-zero = look (a black mask pixel hides,
/// for example, the reflective walls).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Mask {
    /// Pixels per row.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// One byte per pixel, row by row.
    pub data: Vec<u8>,
}

impl Mask {
    /// Whether pixel (x, y) is looked at.
    pub fn allows(&self, x: usize, y: usize) -> bool {
        self.data[y * self.width + x] != 0
    }
}
