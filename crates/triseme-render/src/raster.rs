//! The z-buffered triangle rasteriser behind every panel.
//!
//! Screen space: `x` to the right, `y` down, pixel `(i, j)` covers `[i, i+1) × [j, j+1)` and is
//! sampled at its centre. Depth grows towards the camera, so the nearest surface has the largest
//! depth. A pixel whose centre lies on an edge belongs to both triangles; the depth test keeps
//! the first of equal depths, so the output does not depend on which one wins a tie.

use crate::RgbImage;

/// A colour and depth buffer, rendered at `supersample ×` the output resolution.
pub(crate) struct Canvas {
    width: usize,
    height: usize,
    colour: Vec<[u8; 3]>,
    depth: Vec<f32>,
}

/// One screen-space corner: `[x, y, depth]`.
pub(crate) type ScreenVertex = [f32; 3];

fn edge(a: [f32; 2], b: [f32; 2], p: [f32; 2]) -> f32 {
    (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])
}

impl Canvas {
    pub(crate) fn new(width: usize, height: usize, background: [u8; 3]) -> Canvas {
        Canvas {
            width,
            height,
            colour: vec![background; width * height],
            depth: vec![f32::NEG_INFINITY; width * height],
        }
    }

    /// Fills the triangle `v` with `base` colour scaled by the per-corner `intensity`
    /// (interpolated linearly in screen space: Gouraud; equal corners give flat shading).
    /// Returns the number of pixels written.
    pub(crate) fn triangle(&mut self, v: [ScreenVertex; 3], intensity: [f32; 3], base: [f32; 3]) -> usize {
        let [a, b, c] = v.map(|p| [p[0], p[1]]);
        let area = edge(a, b, c);
        if !area.is_finite() || area.abs() < 1e-9 {
            return 0;
        }
        let min_x = a[0].min(b[0]).min(c[0]).floor().max(0.0);
        let max_x = a[0].max(b[0]).max(c[0]).ceil().min(self.width as f32);
        let min_y = a[1].min(b[1]).min(c[1]).floor().max(0.0);
        let max_y = a[1].max(b[1]).max(c[1]).ceil().min(self.height as f32);
        if min_x >= max_x || min_y >= max_y {
            return 0;
        }
        let inv = 1.0 / area;
        let mut written = 0;
        for y in min_y as usize..max_y as usize {
            let py = y as f32 + 0.5;
            for x in min_x as usize..max_x as usize {
                let p = [x as f32 + 0.5, py];
                let w0 = edge(b, c, p) * inv;
                let w1 = edge(c, a, p) * inv;
                let w2 = edge(a, b, p) * inv;
                if w0 < 0.0 || w1 < 0.0 || w2 < 0.0 {
                    continue;
                }
                let z = w0 * v[0][2] + w1 * v[1][2] + w2 * v[2][2];
                let i = y * self.width + x;
                if z <= self.depth[i] {
                    continue;
                }
                self.depth[i] = z;
                let shade = (w0 * intensity[0] + w1 * intensity[1] + w2 * intensity[2]).clamp(0.0, 1.0);
                self.colour[i] = base.map(|ch| (ch * shade).round().clamp(0.0, 255.0) as u8);
                written += 1;
            }
        }
        written
    }

    /// Box-filters `factor × factor` blocks down to an image (`factor` divides both sides).
    pub(crate) fn downsample(&self, factor: usize) -> RgbImage {
        assert!(factor > 0 && self.width.is_multiple_of(factor) && self.height.is_multiple_of(factor));
        let (w, h) = (self.width / factor, self.height / factor);
        let n = (factor * factor) as u32;
        let mut data = Vec::with_capacity(w * h * 3);
        for y in 0..h {
            for x in 0..w {
                let mut sum = [0u32; 3];
                for dy in 0..factor {
                    let row = (y * factor + dy) * self.width + x * factor;
                    for px in &self.colour[row..row + factor] {
                        for ch in 0..3 {
                            sum[ch] += u32::from(px[ch]);
                        }
                    }
                }
                data.extend(sum.map(|s| ((s + n / 2) / n) as u8));
            }
        }
        RgbImage::from_raw(w as u32, h as u32, data).expect("downsample: size")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearer_triangle_wins_in_either_drawing_order() {
        let far = [[0.0, 0.0, 1.0], [10.0, 0.0, 1.0], [0.0, 10.0, 1.0]];
        let near = [[0.0, 0.0, 2.0], [10.0, 0.0, 2.0], [0.0, 10.0, 2.0]];
        for order in [[far, near], [near, far]] {
            let mut c = Canvas::new(10, 10, [255; 3]);
            c.triangle(
                order[0],
                [1.0; 3],
                if order[0] == far { [255.0, 0.0, 0.0] } else { [0.0, 0.0, 255.0] },
            );
            c.triangle(
                order[1],
                [1.0; 3],
                if order[1] == far { [255.0, 0.0, 0.0] } else { [0.0, 0.0, 255.0] },
            );
            assert_eq!(c.colour[2 * 10 + 2], [0, 0, 255]);
        }
    }

    #[test]
    fn winding_does_not_matter_and_shared_edges_leave_no_gap() {
        // Two triangles tiling a square, one clockwise, one counter-clockwise.
        let mut c = Canvas::new(8, 8, [255; 3]);
        let n1 = c.triangle([[0.0, 0.0, 0.0], [8.0, 0.0, 0.0], [8.0, 8.0, 0.0]], [1.0; 3], [0.0; 3]);
        let n2 = c.triangle([[0.0, 0.0, 0.0], [0.0, 8.0, 0.0], [8.0, 8.0, 0.0]], [1.0; 3], [0.0; 3]);
        assert!(c.colour.iter().all(|p| *p == [0; 3]));
        // Diagonal pixel centres lie on the shared edge: drawn once (equal depth keeps the first).
        assert_eq!(n1 + n2, 64);
    }

    #[test]
    fn downsample_averages_blocks() {
        let mut c = Canvas::new(4, 2, [0; 3]);
        c.colour[0] = [255, 255, 255];
        c.colour[1] = [255, 255, 255];
        let img = c.downsample(2);
        assert_eq!((img.width(), img.height()), (2, 1));
        assert_eq!(img.pixel(0, 0), [128; 3]);
        assert_eq!(img.pixel(1, 0), [0; 3]);
    }
}
