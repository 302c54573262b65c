//! PNG and animated GIF encoding, written atomically.
//!
//! The GIF has one global palette for the whole animation, found by median cut over the colour
//! histogram of every frame (exact when there are at most 256 colours; pure white and pure black
//! always get exact entries), without dithering, so equal frames give equal bytes. Frame delays
//! are whole hundredths of a second: frame `i` waits `round(100 (i+1) / fps) − round(100 i / fps)`,
//! which carries each rounding error into the next delay, so the total is `round(100 T / fps)`.
//! Each frame after the first stores only the box of pixels whose palette index changed, with the
//! unchanged pixels inside it transparent (disposal: keep), which shrinks a GRID preview by ~15%.
//! The palette therefore holds at most 255 colours and one transparent entry.

use std::borrow::Cow;
use std::collections::HashMap;
use std::fs;
use std::path::{Path, PathBuf};

use crate::{RenderError, RgbImage};

/// Writes `bytes` to `path` atomically (`triseme_util::atomic`: a reader sees the old file or
/// the new one, never half of one).
fn write_file(path: &Path, bytes: &[u8]) -> Result<(), RenderError> {
    triseme_util::atomic::write_atomic(path, bytes)
        .map_err(|source| RenderError::Io { path: path.to_path_buf(), source })
}

/// Encodes an image as an 8-bit RGB PNG.
pub fn encode_png(image: &RgbImage) -> Result<Vec<u8>, RenderError> {
    let err = |e: png::EncodingError| RenderError::Encode { format: "PNG", message: e.to_string() };
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, image.width(), image.height());
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut w = enc.write_header().map_err(err)?;
        w.write_image_data(image.as_raw()).map_err(err)?;
        w.finish().map_err(err)?;
    }
    Ok(out)
}

/// Writes one PNG atomically.
pub fn write_png(path: &Path, image: &RgbImage) -> Result<(), RenderError> {
    write_file(path, &encode_png(image)?)
}

/// Writes `frames` as `dir/frame_0000.png`, `frame_0001.png`, ... (0-based, at least four
/// digits), creating `dir` if needed, and returns the paths. Files of an earlier, longer
/// render in `dir` are left alone.
pub fn write_png_folder(dir: &Path, frames: &[RgbImage]) -> Result<Vec<PathBuf>, RenderError> {
    if frames.is_empty() {
        return Err(RenderError::NoImages);
    }
    fs::create_dir_all(dir).map_err(|source| RenderError::Io { path: dir.to_path_buf(), source })?;
    let digits = (frames.len() - 1).to_string().len().max(4);
    let mut paths = Vec::with_capacity(frames.len());
    for (i, f) in frames.iter().enumerate() {
        let p = dir.join(format!("frame_{i:0digits$}.png"));
        write_png(&p, f)?;
        paths.push(p);
    }
    Ok(paths)
}

/// GIF delays (hundredths of a second) of `frames` frames at `fps`, with the rounding error
/// carried so the total is `round(100 frames / fps)`.
///
/// `fps` must be finite and in `(0, 50]`: players stretch delays under 2/100 s, so a faster
/// GIF would play slow; and no single delay may exceed 65535.
pub fn gif_delays(frames: usize, fps: f64) -> Result<Vec<u16>, RenderError> {
    if !fps.is_finite() || fps <= 0.0 || fps > 50.0 || 100.0 / fps > f64::from(u16::MAX) - 1.0 {
        return Err(RenderError::FrameRate { fps });
    }
    let at = |i: usize| (100.0 * i as f64 / fps).round() as u64;
    Ok((0..frames).map(|i| (at(i + 1) - at(i)) as u16).collect())
}

/// Encodes `frames` as an endlessly looping animated GIF at `fps` frames a second.
pub fn encode_gif(frames: &[RgbImage], fps: f64) -> Result<Vec<u8>, RenderError> {
    let first = frames.first().ok_or(RenderError::NoImages)?;
    let (w, h) = (first.width(), first.height());
    for (index, f) in frames.iter().enumerate() {
        if (f.width(), f.height()) != (w, h) {
            return Err(RenderError::FrameSizeMismatch {
                index,
                width: f.width(),
                height: f.height(),
                first_width: w,
                first_height: h,
            });
        }
    }
    if w == 0 || h == 0 || w > u32::from(u16::MAX) || h > u32::from(u16::MAX) {
        return Err(RenderError::TooLargeForGif { width: w, height: h });
    }
    let delays = gif_delays(frames.len(), fps)?;
    let (palette, lookup) = quantise(frames, 255);
    // One more entry, never a colour: "unchanged since the previous frame" (transparent).
    let transparent = palette.len() as u8;
    let mut flat = Vec::with_capacity(palette.len() * 3 + 3);
    for c in &palette {
        flat.extend_from_slice(c);
    }
    flat.extend_from_slice(&[255, 0, 255]);
    // Every frame as palette indices.
    let indexed: Vec<Vec<u8>> = frames
        .iter()
        .map(|f| {
            let mut last = (u32::MAX, 0u8);
            f.pixels()
                .map(|px| {
                    let key = pack(px);
                    if key != last.0 {
                        last = (key, lookup[&key]);
                    }
                    last.1
                })
                .collect()
        })
        .collect();
    let err = |e: gif::EncodingError| RenderError::Encode { format: "GIF", message: e.to_string() };
    let mut out = Vec::new();
    {
        let mut enc = gif::Encoder::new(&mut out, w as u16, h as u16, &flat).map_err(err)?;
        enc.set_repeat(gif::Repeat::Infinite).map_err(err)?;
        let mut previous: Option<&[u8]> = None;
        for (f, &delay) in indexed.iter().zip(&delays) {
            let (x0, y0, x1, y1) = match previous {
                None => (0, 0, w, h),
                Some(p) => changed_box(p, f, w).unwrap_or((0, 0, 1, 1)),
            };
            let mut buffer = Vec::with_capacity(((x1 - x0) * (y1 - y0)) as usize);
            for y in y0..y1 {
                let span = (y * w + x0) as usize..(y * w + x1) as usize;
                match previous {
                    None => buffer.extend_from_slice(&f[span]),
                    Some(p) => buffer.extend(
                        f[span.clone()]
                            .iter()
                            .zip(&p[span])
                            .map(|(&i, &j)| if i == j { transparent } else { i }),
                    ),
                }
            }
            let frame = gif::Frame {
                delay,
                dispose: gif::DisposalMethod::Keep,
                transparent: previous.map(|_| transparent),
                left: x0 as u16,
                top: y0 as u16,
                width: (x1 - x0) as u16,
                height: (y1 - y0) as u16,
                buffer: Cow::Owned(buffer),
                ..gif::Frame::default()
            };
            enc.write_frame(&frame).map_err(err)?;
            previous = Some(f);
        }
        enc.into_inner().map_err(err)?;
    }
    Ok(out)
}

/// Writes an animated GIF atomically (see [`encode_gif`]).
pub fn write_gif(path: &Path, frames: &[RgbImage], fps: f64) -> Result<(), RenderError> {
    write_file(path, &encode_gif(frames, fps)?)
}

/// The bounding box `[x0, x1) × [y0, y1)` of the indices that differ, or `None` when none do.
fn changed_box(a: &[u8], b: &[u8], w: u32) -> Option<(u32, u32, u32, u32)> {
    let (mut x0, mut y0, mut x1, mut y1) = (u32::MAX, u32::MAX, 0, 0);
    for (i, (pa, pb)) in a.iter().zip(b).enumerate() {
        if pa != pb {
            let (x, y) = (i as u32 % w, i as u32 / w);
            x0 = x0.min(x);
            x1 = x1.max(x + 1);
            y0 = y0.min(y);
            y1 = y1.max(y + 1);
        }
    }
    (x1 > 0).then_some((x0, y0, x1, y1))
}

fn pack(c: [u8; 3]) -> u32 {
    (u32::from(c[0]) << 16) | (u32::from(c[1]) << 8) | u32::from(c[2])
}

fn unpack(k: u32) -> [u8; 3] {
    [(k >> 16) as u8, (k >> 8) as u8, k as u8]
}

/// A palette of at most `size` colours for all frames and the index of every colour that occurs.
pub(crate) fn quantise(frames: &[RgbImage], size: usize) -> (Vec<[u8; 3]>, HashMap<u32, u8>) {
    let mut histogram: HashMap<u32, u64> = HashMap::new();
    for f in frames {
        let mut run = (u32::MAX, 0u64);
        for px in f.pixels() {
            let key = pack(px);
            if key == run.0 {
                run.1 += 1;
            } else {
                if run.1 > 0 {
                    *histogram.entry(run.0).or_insert(0) += run.1;
                }
                run = (key, 1);
            }
        }
        if run.1 > 0 {
            *histogram.entry(run.0).or_insert(0) += run.1;
        }
    }
    let mut colours: Vec<(u32, u64)> = histogram.into_iter().collect();
    colours.sort_unstable();
    let palette: Vec<[u8; 3]> = if colours.len() <= size {
        colours.iter().map(|&(k, _)| unpack(k)).collect()
    } else {
        let reserved: Vec<u32> = [0xFF_FF_FF, 0]
            .into_iter()
            .filter(|k| colours.binary_search_by_key(k, |c| c.0).is_ok())
            .collect();
        let rest: Vec<(u32, u64)> = colours.iter().copied().filter(|c| !reserved.contains(&c.0)).collect();
        let mut palette: Vec<[u8; 3]> = reserved.iter().map(|&k| unpack(k)).collect();
        palette.extend(median_cut(rest, size - reserved.len()));
        palette
    };
    let lookup = colours
        .iter()
        .map(|&(k, _)| {
            let c = unpack(k);
            let mut best = (u32::MAX, 0u8);
            for (i, p) in palette.iter().enumerate() {
                let d: u32 = (0..3).map(|ch| (i32::from(c[ch]) - i32::from(p[ch])).pow(2) as u32).sum();
                if d < best.0 {
                    best = (d, i as u8);
                }
            }
            (k, best.1)
        })
        .collect();
    (palette, lookup)
}

/// Median cut of a sorted, weighted colour list into at most `boxes` representative colours:
/// repeatedly split the box with the largest `range × population` along its widest channel at
/// the weighted median; each box is represented by its weighted mean.
fn median_cut(colours: Vec<(u32, u64)>, boxes: usize) -> Vec<[u8; 3]> {
    struct ColourBox {
        colours: Vec<(u32, u64)>,
    }
    impl ColourBox {
        fn widest(&self) -> (usize, u32) {
            let mut lo = [255u32; 3];
            let mut hi = [0u32; 3];
            for &(k, _) in &self.colours {
                let c = unpack(k);
                for ch in 0..3 {
                    lo[ch] = lo[ch].min(u32::from(c[ch]));
                    hi[ch] = hi[ch].max(u32::from(c[ch]));
                }
            }
            (0..3).map(|ch| (ch, hi[ch] - lo[ch])).max_by_key(|&(ch, r)| (r, std::cmp::Reverse(ch))).unwrap()
        }
        fn score(&self) -> u64 {
            if self.colours.len() < 2 {
                return 0;
            }
            u64::from(self.widest().1) * self.colours.iter().map(|c| c.1).sum::<u64>()
        }
    }
    let mut list = vec![ColourBox { colours }];
    while list.len() < boxes {
        let (best, score) = list
            .iter()
            .enumerate()
            .map(|(i, b)| (i, b.score()))
            .fold((0, 0), |a, b| if b.1 > a.1 { b } else { a });
        if score == 0 {
            break;
        }
        let b = list.swap_remove(best);
        let (ch, _) = b.widest();
        let mut cs = b.colours;
        cs.sort_unstable_by_key(|&(k, _)| (unpack(k)[ch], k));
        let total: u64 = cs.iter().map(|c| c.1).sum();
        let mut acc = 0;
        let mut cut = cs.len() - 1;
        for (i, c) in cs.iter().enumerate() {
            acc += c.1;
            if 2 * acc >= total {
                cut = i + 1;
                break;
            }
        }
        let cut = cut.clamp(1, cs.len() - 1);
        let right = cs.split_off(cut);
        list.push(ColourBox { colours: cs });
        list.push(ColourBox { colours: right });
    }
    list.iter()
        .map(|b| {
            let n: u64 = b.colours.iter().map(|c| c.1).sum();
            let mut sum = [0u64; 3];
            for &(k, w) in &b.colours {
                let c = unpack(k);
                for ch in 0..3 {
                    sum[ch] += u64::from(c[ch]) * w;
                }
            }
            sum.map(|s| ((s + n / 2) / n) as u8)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn few_colours_are_kept_exactly() {
        let mut img = RgbImage::new(4, 4, [255; 3]);
        img.put_pixel(1, 1, [10, 20, 30]);
        img.put_pixel(2, 2, [0, 0, 0]);
        let (palette, lookup) = quantise(&[img.clone()], 256);
        assert_eq!(palette.len(), 3);
        for px in img.pixels() {
            assert_eq!(palette[lookup[&pack(px)] as usize], px);
        }
    }

    #[test]
    fn many_colours_fit_256_with_white_and_black_exact() {
        let mut img = RgbImage::new(64, 64, [255; 3]);
        for y in 0..64u32 {
            for x in 0..64u32 {
                if (x + y) % 7 != 0 {
                    img.put_pixel(
                        i64::from(x),
                        i64::from(y),
                        [(x * 4) as u8, (y * 4) as u8, ((x + y) * 2) as u8],
                    );
                }
            }
        }
        img.put_pixel(0, 1, [0, 0, 0]);
        let (palette, lookup) = quantise(&[img.clone()], 256);
        assert_eq!(palette.len(), 256);
        assert_eq!(palette[lookup[&pack([255; 3])] as usize], [255; 3]);
        assert_eq!(palette[lookup[&pack([0; 3])] as usize], [0; 3]);
        let worst = img
            .pixels()
            .map(|px| {
                let q = palette[lookup[&pack(px)] as usize];
                (0..3).map(|c| (i32::from(px[c]) - i32::from(q[c])).abs()).max().unwrap()
            })
            .max()
            .unwrap();
        // 4096 distinct colours spread over a 256^3 cube: 256 boxes leave each within ~16 levels.
        assert!(worst <= 24, "worst channel error {worst}");
    }

    #[test]
    fn delays_carry_rounding() {
        assert_eq!(gif_delays(3, 25.0).unwrap(), vec![4, 4, 4]);
        let d = gif_delays(30, 30.0).unwrap();
        assert_eq!(d.iter().map(|&x| u64::from(x)).sum::<u64>(), 100);
        assert!(d.iter().all(|&x| x == 3 || x == 4));
        assert!(gif_delays(1, 60.0).is_err());
        assert!(gif_delays(1, f64::NAN).is_err());
        assert!(gif_delays(1, 0.0).is_err());
    }
}
