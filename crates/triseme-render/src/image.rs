//! A minimal owned RGB image: the renderer's output, the encoders' input.

/// An 8-bit RGB image, row-major, 3 bytes a pixel, top row first.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RgbImage {
    width: u32,
    height: u32,
    data: Vec<u8>,
}

impl RgbImage {
    /// A `width × height` image filled with `colour`.
    pub fn new(width: u32, height: u32, colour: [u8; 3]) -> RgbImage {
        let n = width as usize * height as usize;
        let mut data = Vec::with_capacity(n * 3);
        for _ in 0..n {
            data.extend_from_slice(&colour);
        }
        RgbImage { width, height, data }
    }

    /// Wraps row-major RGB bytes; `None` unless `data.len() == width * height * 3`.
    pub fn from_raw(width: u32, height: u32, data: Vec<u8>) -> Option<RgbImage> {
        (data.len() == width as usize * height as usize * 3).then_some(RgbImage { width, height, data })
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// The pixel at column `x`, row `y`.
    ///
    /// # Panics
    /// If `(x, y)` is outside the image.
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 3] {
        assert!(x < self.width && y < self.height, "pixel ({x}, {y}) outside {}x{}", self.width, self.height);
        let i = (y as usize * self.width as usize + x as usize) * 3;
        [self.data[i], self.data[i + 1], self.data[i + 2]]
    }

    /// Sets the pixel at `(x, y)`; pixels outside the image are ignored (clipping).
    pub fn put_pixel(&mut self, x: i64, y: i64, colour: [u8; 3]) {
        if x < 0 || y < 0 || x >= i64::from(self.width) || y >= i64::from(self.height) {
            return;
        }
        let i = (y as usize * self.width as usize + x as usize) * 3;
        self.data[i..i + 3].copy_from_slice(&colour);
    }

    /// Copies `other` into this image with its top-left corner at `(x0, y0)`, clipping.
    pub fn blit(&mut self, other: &RgbImage, x0: u32, y0: u32) {
        for y in 0..other.height {
            let ty = y0 + y;
            if ty >= self.height {
                break;
            }
            let w = other.width.min(self.width.saturating_sub(x0)) as usize;
            if w == 0 {
                return;
            }
            let src = y as usize * other.width as usize * 3;
            let dst = (ty as usize * self.width as usize + x0 as usize) * 3;
            self.data[dst..dst + w * 3].copy_from_slice(&other.data[src..src + w * 3]);
        }
    }

    /// All bytes, row-major RGB.
    pub fn as_raw(&self) -> &[u8] {
        &self.data
    }

    /// Consumes the image, returning its bytes.
    pub fn into_raw(self) -> Vec<u8> {
        self.data
    }

    /// Pixels, row-major.
    pub fn pixels(&self) -> impl ExactSizeIterator<Item = [u8; 3]> + '_ {
        self.data.chunks_exact(3).map(|c| [c[0], c[1], c[2]])
    }
}
