//! Alignment of hand-held brackets by median threshold bitmaps (Ward, "Fast, Robust Image
//! Registration for Compositing High Dynamic Range Photographs from Hand-Held Exposures",
//! Journal of Graphics Tools 8(2), 2003). Translation only, as in the paper and OpenCV's AlignMTB.
//!
//! Each image's grey is thresholded at its own median, which is (nearly) exposure-invariant;
//! pixels within ±4 codes of the median are excluded. Offsets are searched coarse to fine over an
//! image pyramid (±1 pixel per level, so `levels` = 6 reaches ±63 pixels), minimising the XOR
//! count of the bitmaps against the reference, and the images are shifted by whole pixels
//! (edges replicated).

use super::ldr::{Codes, LdrImage};

/// Grey (0–255) of an image: (54 R + 183 G + 19 B) / 256, as in Ward's paper.
fn grey(img: &LdrImage) -> Vec<u8> {
    let n = img.width * img.height;
    let codes = img.codes_u8();
    (0..n)
        .map(|k| {
            let (r, g, b) = (
                u32::from(codes[3 * k]),
                u32::from(codes[3 * k + 1]),
                u32::from(codes[3 * k + 2]),
            );
            ((54 * r + 183 * g + 19 * b) >> 8) as u8
        })
        .collect()
}

fn median(grey: &[u8]) -> u8 {
    let mut hist = [0usize; 256];
    for &v in grey {
        hist[usize::from(v)] += 1;
    }
    let half = grey.len() / 2;
    let mut acc = 0;
    for (v, n) in hist.iter().enumerate() {
        acc += n;
        if acc > half {
            return v as u8;
        }
    }
    255
}

fn downsample(grey: &[u8], w: usize, h: usize) -> (Vec<u8>, usize, usize) {
    let (w2, h2) = ((w / 2).max(1), (h / 2).max(1));
    let mut out = vec![0u8; w2 * h2];
    for y in 0..h2 {
        for x in 0..w2 {
            let mut s = 0u32;
            for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                let (xx, yy) = ((2 * x + dx).min(w - 1), (2 * y + dy).min(h - 1));
                s += u32::from(grey[yy * w + xx]);
            }
            out[y * w2 + x] = (s / 4) as u8;
        }
    }
    (out, w2, h2)
}

struct Bitmaps {
    threshold: Vec<bool>,
    exclusion: Vec<bool>,
}

fn bitmaps(grey: &[u8]) -> Bitmaps {
    let m = i32::from(median(grey));
    Bitmaps {
        threshold: grey.iter().map(|&v| i32::from(v) > m).collect(),
        exclusion: grey.iter().map(|&v| (i32::from(v) - m).abs() > 4).collect(),
    }
}

fn xor_count(a: &Bitmaps, b: &Bitmaps, w: usize, h: usize, dx: i64, dy: i64) -> usize {
    let mut n = 0;
    for y in 0..h as i64 {
        let ys = y - dy;
        if ys < 0 || ys >= h as i64 {
            continue;
        }
        for x in 0..w as i64 {
            let xs = x - dx;
            if xs < 0 || xs >= w as i64 {
                continue;
            }
            let (i, j) = (
                (y as usize) * w + x as usize,
                (ys as usize) * w + xs as usize,
            );
            if a.exclusion[i] && b.exclusion[j] && a.threshold[i] != b.threshold[j] {
                n += 1;
            }
        }
    }
    n
}

/// The shift `(dx, dy)` that, applied to `image`, best aligns it with `reference`:
/// `aligned(x, y) = image(x − dx, y − dy)`.
pub fn mtb_offset(reference: &LdrImage, image: &LdrImage, levels: u32) -> (i64, i64) {
    let mut pyr_a = vec![(grey(reference), reference.width, reference.height)];
    let mut pyr_b = vec![(grey(image), image.width, image.height)];
    for _ in 1..levels.max(1) {
        let (g, w, h) = pyr_a.last().unwrap();
        if *w < 16 || *h < 16 {
            break;
        }
        let next = downsample(g, *w, *h);
        pyr_a.push(next);
        let (g, w, h) = pyr_b.last().unwrap();
        let next = downsample(g, *w, *h);
        pyr_b.push(next);
    }
    let (mut dx, mut dy) = (0i64, 0i64);
    for level in (0..pyr_a.len()).rev() {
        let (ga, w, h) = &pyr_a[level];
        let (gb, _, _) = &pyr_b[level];
        let (a, b) = (bitmaps(ga), bitmaps(gb));
        let (cx, cy) = (dx * 2, dy * 2);
        let mut best = (usize::MAX, cx, cy);
        for oy in -1..=1 {
            for ox in -1..=1 {
                let n = xor_count(&a, &b, *w, *h, cx + ox, cy + oy);
                if n < best.0 {
                    best = (n, cx + ox, cy + oy);
                }
            }
        }
        (dx, dy) = (best.1, best.2);
    }
    // The top level started from 0, so the finest offsets are the answer.
    (dx, dy)
}

/// Shifts an image by whole pixels, replicating the edges.
pub fn shift(image: &LdrImage, dx: i64, dy: i64) -> LdrImage {
    let (w, h) = (image.width as i64, image.height as i64);
    let src = |x: i64, y: i64| -> usize {
        let xs = (x - dx).clamp(0, w - 1);
        let ys = (y - dy).clamp(0, h - 1);
        (ys * w + xs) as usize
    };
    let codes = match &image.codes {
        Codes::U8(v) => {
            let mut out = vec![0u8; v.len()];
            for y in 0..h {
                for x in 0..w {
                    let (d, s) = ((y * w + x) as usize, src(x, y));
                    out[3 * d..3 * d + 3].copy_from_slice(&v[3 * s..3 * s + 3]);
                }
            }
            Codes::U8(out)
        }
        Codes::U16(v) => {
            let mut out = vec![0u16; v.len()];
            for y in 0..h {
                for x in 0..w {
                    let (d, s) = ((y * w + x) as usize, src(x, y));
                    out[3 * d..3 * d + 3].copy_from_slice(&v[3 * s..3 * s + 3]);
                }
            }
            Codes::U16(out)
        }
    };
    LdrImage {
        codes,
        ..image.clone()
    }
}

/// Smallest width and height alignment accepts, pixels: below, the ±1-pixel search and the
/// median threshold have too few pixels to mean anything (a 1 × 1 image "aligns" anywhere).
pub const MIN_ALIGN_SIZE: usize = 8;

/// Why brackets could not be aligned.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum AlignError {
    /// An image is too small to align.
    #[error(
        "{width}×{height} images are too small to align: expected at least {MIN_ALIGN_SIZE}×{MIN_ALIGN_SIZE} pixels"
    )]
    TooSmall { width: usize, height: usize },
}

/// Aligned images and the shift `(dx, dy)` applied to each.
pub type Aligned = (Vec<LdrImage>, Vec<(i64, i64)>);

/// Aligns every image to `images[reference]`; returns the aligned images and their shifts, or
/// an error for images under [`MIN_ALIGN_SIZE`] on a side.
pub fn align_all(
    images: &[LdrImage],
    reference: usize,
    levels: u32,
) -> Result<Aligned, AlignError> {
    if let Some(img) = images
        .iter()
        .find(|i| i.width < MIN_ALIGN_SIZE || i.height < MIN_ALIGN_SIZE)
    {
        return Err(AlignError::TooSmall {
            width: img.width,
            height: img.height,
        });
    }
    let mut out = Vec::with_capacity(images.len());
    let mut shifts = Vec::with_capacity(images.len());
    for (j, img) in images.iter().enumerate() {
        if j == reference {
            out.push(img.clone());
            shifts.push((0, 0));
            continue;
        }
        let (dx, dy) = mtb_offset(&images[reference], img, levels);
        out.push(shift(img, dx, dy));
        shifts.push((dx, dy));
    }
    Ok((out, shifts))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene(w: usize, h: usize, dx: i64, dy: i64, gain: f64) -> LdrImage {
        let mut v = vec![0u8; w * h * 3];
        for y in 0..h {
            for x in 0..w {
                let (xs, ys) = (x as f64 - dx as f64, y as f64 - dy as f64);
                let s = 0.5
                    + 0.25 * (xs * 0.21).sin() * (ys * 0.13).cos()
                    + 0.2 * ((xs + ys) * 0.05).sin();
                let z = (255.0 * (s * gain).clamp(0.0, 1.0)).round() as u8;
                v[3 * (y * w + x)..3 * (y * w + x) + 3].fill(z);
            }
        }
        LdrImage::from_u8("t", w, h, v)
    }

    #[test]
    fn images_too_small_to_align_are_refused() {
        let tiny = scene(4, 4, 0, 0, 1.0);
        assert_eq!(
            align_all(&[tiny.clone(), tiny], 0, 6).unwrap_err(),
            AlignError::TooSmall {
                width: 4,
                height: 4
            }
        );
    }

    #[test]
    fn recovers_a_known_shift_across_exposures() {
        let a = scene(160, 120, 0, 0, 1.0);
        let b = scene(160, 120, 7, -5, 0.6);
        assert_eq!(mtb_offset(&a, &b, 5), (-7, 5));
        let (aligned, shifts) = align_all(&[a, b], 0, 5).unwrap();
        assert_eq!(shifts[1], (-7, 5));
        assert_eq!(aligned.len(), 2);
    }
}
