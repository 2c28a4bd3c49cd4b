//! Tone mapping: scene-linear RGB (cd/m²) → exposure → operator → sRGB 8-bit.
//!
//! The same operators run in the studio's shader (`shaders/`), so a PNG preview and the studio
//! agree. All operators take the exposed signal `x = L · exposure_scale(EV100)` (1.0 = sensor
//! saturation) per channel and return display-linear values in [0, 1].

use rayon::prelude::*;

use crate::color::srgb_encode;

/// A tone-mapping operator.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Operator {
    /// Clip at 1.
    Linear,
    /// Reinhard 2002, x / (1 + x).
    Reinhard,
    /// Reinhard 2002 with white point `white` (in exposed units) mapping to 1.
    ReinhardExtended { white: f32 },
    /// ACES filmic fit (Narkowicz 2015), applied to 0.6 × x as in the original fit.
    #[default]
    Aces,
}

impl Operator {
    /// Maps one exposed channel value to display-linear [0, 1].
    #[inline]
    pub fn apply(self, x: f32) -> f32 {
        let x = x.max(0.0);
        let y = match self {
            Operator::Linear => x,
            Operator::Reinhard => x / (1.0 + x),
            Operator::ReinhardExtended { white } => {
                let w2 = (white * white).max(1e-12);
                x * (1.0 + x / w2) / (1.0 + x)
            }
            Operator::Aces => {
                let x = 0.6 * x;
                (x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14)
            }
        };
        if y.is_finite() {
            y.clamp(0.0, 1.0)
        } else {
            1.0
        }
    }

    /// Short name, as on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Operator::Linear => "linear",
            Operator::Reinhard => "reinhard",
            Operator::ReinhardExtended { .. } => "reinhard-extended",
            Operator::Aces => "aces",
        }
    }
}

/// Tone-maps linear RGB pixels to 8-bit sRGB (row-major RGB bytes), in parallel.
pub fn tonemap_to_srgb8(pixels: &[[f32; 3]], exposure_scale: f32, operator: Operator) -> Vec<u8> {
    let mut out = vec![0u8; pixels.len() * 3];
    out.par_chunks_mut(3)
        .zip(pixels.par_iter())
        .for_each(|(o, p)| {
            for c in 0..3 {
                let v = srgb_encode(operator.apply(p[c] * exposure_scale));
                o[c] = (v * 255.0 + 0.5) as u8;
            }
        });
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn operators_are_monotonic_bounded_and_black_at_zero() {
        for op in [
            Operator::Linear,
            Operator::Reinhard,
            Operator::ReinhardExtended { white: 4.0 },
            Operator::Aces,
        ] {
            assert_eq!(op.apply(0.0), 0.0, "{op:?}");
            let mut last = 0.0;
            for k in 0..2000 {
                let y = op.apply(k as f32 * 0.01);
                assert!((0.0..=1.0).contains(&y) && y >= last, "{op:?} at {k}");
                last = y;
            }
            assert!(op.apply(f32::INFINITY) <= 1.0 && op.apply(f32::NAN).is_finite());
        }
        assert!((Operator::ReinhardExtended { white: 4.0 }.apply(4.0) - 1.0).abs() < 1e-6);
    }

    #[test]
    fn srgb8_output_has_three_bytes_per_pixel() {
        let px = vec![[0.0, 0.5, 1e9]; 5];
        let out = tonemap_to_srgb8(&px, 1.0, Operator::Linear);
        assert_eq!(out.len(), 15);
        assert_eq!(&out[0..3], &[0, 188, 255]);
    }
}
