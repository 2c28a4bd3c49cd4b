//! Supersampling of offline renders (`velum render`): the view drawn at `factor` times the
//! width and height and box-filtered down. The theatre's seat rows, lips and stairway steps
//! are finer than a pixel from the top row or the aerial view, and with one sample a pixel
//! they alias into a regular dot pattern (moiré); 4× MSAA in the scene pass fixes that but made
//! a lavapipe frame 4–6× slower in the studio, while an offline render can afford one larger
//! frame. The tone-mapped pixels are averaged in linear light (sRGB decoded, averaged, encoded:
//! the resolve after tone mapping, so one bright sample does not outweigh the rest), the exposed
//! HDR pixels as they are.

use crate::color::{srgb_decode, srgb_encode};

/// The largest supersampling factor (16 samples a pixel).
pub const MAX_FACTOR: u32 = 4;

/// The factor `velum render` draws at by default: 2 (4 samples a pixel).
pub const DEFAULT_FACTOR: u32 = 2;

/// The factor that fits `width` × `height` within `max_side` pixels a side, at most `factor`
/// (at least 1).
pub fn fitting_factor(factor: u32, width: u32, height: u32, max_side: u32) -> u32 {
    let most = max_side / width.max(height).max(1);
    factor.min(most).max(1)
}

/// `rgba8` (sRGB, `factor·width` × `factor·height`) box-filtered to `width` × `height` in linear
/// light; alpha averaged as it is.
pub fn downsample_rgba8(rgba8: &[u8], width: usize, height: usize, factor: usize) -> Vec<u8> {
    let lut: Vec<f32> = (0..256).map(|v| srgb_decode(v as f32 / 255.0)).collect();
    let linear: Vec<[f32; 4]> = rgba8
        .chunks_exact(4)
        .map(|p| {
            [
                lut[p[0] as usize],
                lut[p[1] as usize],
                lut[p[2] as usize],
                f32::from(p[3]),
            ]
        })
        .collect();
    let code = |v: f32| v.round().clamp(0.0, 255.0) as u8;
    downsample_hdr(&linear, width, height, factor)
        .into_iter()
        .flat_map(|p| {
            [
                code(srgb_encode(p[0]) * 255.0),
                code(srgb_encode(p[1]) * 255.0),
                code(srgb_encode(p[2]) * 255.0),
                code(p[3]),
            ]
        })
        .collect()
}

/// `hdr` (`factor·width` × `factor·height`) box-filtered to `width` × `height`.
pub fn downsample_hdr(
    hdr: &[[f32; 4]],
    width: usize,
    height: usize,
    factor: usize,
) -> Vec<[f32; 4]> {
    let big_w = width * factor;
    let n = (factor * factor) as f32;
    let mut out = vec![[0.0f32; 4]; width * height];
    for y in 0..height {
        for x in 0..width {
            let mut sum = [0.0f32; 4];
            for dy in 0..factor {
                let row = (y * factor + dy) * big_w;
                for dx in 0..factor {
                    let p = hdr[row + x * factor + dx];
                    for c in 0..4 {
                        sum[c] += p[c];
                    }
                }
            }
            out[y * width + x] = sum.map(|s| s / n);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_black_and_white_checker_averages_to_mid_grey_in_linear_light() {
        // 2 × 2 blocks of black and white: linear 0.5, which sRGB encodes as 188 (not 128,
        // the average of the codes).
        let mut big = Vec::new();
        for y in 0..4 {
            for x in 0..4 {
                let v = if (x + y) % 2 == 0 { 255 } else { 0 };
                big.extend([v, v, v, 255]);
            }
        }
        let small = downsample_rgba8(&big, 2, 2, 2);
        for p in small.chunks_exact(4) {
            assert_eq!(&p[..3], &[188, 188, 188]);
            assert_eq!(p[3], 255);
        }
        // A flat picture is unchanged.
        let flat = vec![77u8; 6 * 12 * 4];
        assert!(downsample_rgba8(&flat, 2, 4, 3).iter().all(|&v| v == 77));
        let hdr = vec![[2.0f32, 4.0, 6.0, 1.0]; 16];
        assert!(
            downsample_hdr(&hdr, 2, 2, 2)
                .iter()
                .all(|p| *p == [2.0, 4.0, 6.0, 1.0])
        );
    }

    #[test]
    fn the_factor_fits_the_texture_limit() {
        assert_eq!(fitting_factor(2, 1280, 720, 8192), 2);
        assert_eq!(fitting_factor(2, 5000, 100, 8192), 1);
        assert_eq!(fitting_factor(4, 2048, 1024, 8192), 4);
        assert_eq!(fitting_factor(0, 10, 10, 8192), 1);
    }
}
