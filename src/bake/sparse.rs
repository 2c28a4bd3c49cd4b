//! Sparse evaluation of the smooth layers (sky, bounce), in the spirit of adaptive lightmap
//! subdivision and irradiance caching: the integrand runs at the texels of a grid of `stride`
//! in atlas space; a texel with at least two grid texels of its own chart and plane within
//! 1.5 strides, whose values agree within `tolerance` (relative spread of luminance), is
//! interpolated: bilinearly inside a complete grid cell, else by the mean weighted by
//! (1 − distance / 1.5 strides)²; every other texel — small charts,
//! creases, contact shadows — runs the integrand itself. Stride 1 evaluates every texel. A texel's value does not depend on
//! the stride when it is evaluated (the point id is its texel index).

use rayon::prelude::*;

use super::texels::{Texel, TexelSetup};
use crate::color::luminance;

/// How sparse a layer may be.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sparsity {
    /// Grid stride in texels (1: every texel).
    pub stride: usize,
    /// Largest (max − min) / mean luminance of the four corners for interpolation.
    pub tolerance: f32,
    /// Monte Carlo allowance: the bake adds `noise / √samples` (about this many relative
    /// standard errors of one texel's estimate) to `tolerance`, so that corners which differ
    /// only by sampling noise are interpolated (their mean is less noisy than a traced texel)
    /// instead of refined. 0: the plain `tolerance`.
    pub noise: f32,
}

impl Sparsity {
    /// The spread test's tolerance for an integrand of `samples` rays per texel.
    pub fn tolerance_for(&self, samples: usize) -> f32 {
        self.tolerance + self.noise / (samples.max(1) as f32).sqrt()
    }
}

/// Values per texel (texel order) of `f`, evaluated sparsely. `chart` is each triangle's chart;
/// `samples` is `f`'s rays per texel (for [`Sparsity::noise`]).
pub fn per_texel_sparse(
    texels: &TexelSetup,
    width: usize,
    height: usize,
    chart: &[u32],
    sparsity: Sparsity,
    samples: usize,
    f: impl Fn(&Texel, u64) -> [f32; 3] + Sync,
) -> Vec<[f32; 3]> {
    let s = sparsity.stride.max(1);
    let tolerance = sparsity.tolerance_for(samples);
    let list = &texels.texels;
    if s == 1 {
        return list
            .par_iter()
            .enumerate()
            .map(|(k, t)| f(t, k as u64))
            .collect();
    }
    let xy = |t: &Texel| (t.pixel as usize % width, t.pixel as usize / width);
    let is_anchor = |t: &Texel| {
        let (x, y) = xy(t);
        x % s == 0 && y % s == 0
    };
    let anchors: Vec<Option<[f32; 3]>> = list
        .par_iter()
        .enumerate()
        .map(|(k, t)| is_anchor(t).then(|| f(t, k as u64)))
        .collect();
    let reach = 1.5 * s as f32;
    list.par_iter()
        .enumerate()
        .map(|(k, t)| {
            if let Some(v) = anchors[k] {
                return v;
            }
            let (x, y) = xy(t);
            let (x0, y0) = ((x - x % s) as i64, (y - y % s) as i64);
            // Valid grid texels around: (weight index, distance, value); cell corners first.
            let mut found: Vec<(usize, f32, [f32; 3])> = Vec::with_capacity(16);
            for j in -1i64..=2 {
                for i in -1i64..=2 {
                    let (ax, ay) = (x0 + i * s as i64, y0 + j * s as i64);
                    if ax < 0 || ay < 0 || ax >= width as i64 || ay >= height as i64 {
                        continue;
                    }
                    let d = ((ax - x as i64).pow(2) as f32 + (ay - y as i64).pow(2) as f32).sqrt();
                    if d >= reach {
                        continue;
                    }
                    let a = texels.texel_of_pixel[ay as usize * width + ax as usize];
                    if a == u32::MAX {
                        continue;
                    }
                    let o = &list[a as usize];
                    let Some(v) = anchors[a as usize] else {
                        continue;
                    };
                    if chart[o.triangle as usize] == chart[t.triangle as usize]
                        && o.normal.dot(t.normal) > 0.999
                    {
                        let corner = (0..=1).contains(&i) && (0..=1).contains(&j);
                        let c = if corner { (i + 2 * j) as usize } else { 4 };
                        found.push((c, d, v));
                    }
                }
            }
            let corners = found.iter().filter(|f| f.0 < 4).count();
            // Bilinear inside a complete cell (exact for linear variation), else a tent mean.
            let (fx, fy) = (
                (x as i64 - x0) as f32 / s as f32,
                (y as i64 - y0) as f32 / s as f32,
            );
            let weight = |f: &(usize, f32, [f32; 3])| {
                if corners == 4 {
                    let (wx, wy) = (
                        if f.0 & 1 == 1 { fx } else { 1.0 - fx },
                        if f.0 & 2 == 2 { fy } else { 1.0 - fy },
                    );
                    if f.0 < 4 { wx * wy } else { 0.0 }
                } else {
                    (1.0 - f.1 / reach).powi(2)
                }
            };
            let used: Vec<(f32, [f32; 3])> = found
                .iter()
                .map(|f| (weight(f), f.2))
                .filter(|f| f.0 > 0.0)
                .collect();
            if used.len() >= 2 {
                let lum: Vec<f32> = used.iter().map(|u| luminance(u.1)).collect();
                let (lo, hi) = lum
                    .iter()
                    .fold((f32::MAX, f32::MIN), |(a, b), &l| (a.min(l), b.max(l)));
                let mean = lum.iter().sum::<f32>() / lum.len() as f32;
                if hi - lo <= tolerance * mean {
                    let wsum: f32 = used.iter().map(|u| u.0).sum();
                    return [0, 1, 2]
                        .map(|c| used.iter().map(|u| u.0 * u.1[c]).sum::<f32>() / wsum);
                }
            }
            f(t, k as u64)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn noise_allowance_widens_the_tolerance_by_standard_errors() {
        let plain = Sparsity {
            stride: 4,
            tolerance: 0.1,
            noise: 0.0,
        };
        assert_eq!(plain.tolerance_for(256), 0.1);
        // The sky default: 2 standard errors of a 256-ray estimate on top of 0.1.
        let sky = Sparsity {
            noise: 2.0,
            ..plain
        };
        assert!((sky.tolerance_for(256) - 0.225).abs() < 1e-6);
        // More rays, less noise to allow for; no rays is guarded, not a division by zero.
        assert!(sky.tolerance_for(1024) < sky.tolerance_for(256));
        assert!(sky.tolerance_for(0).is_finite());
    }
}
