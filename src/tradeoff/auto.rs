//! "Model only what the scene requires": the automatic choices, each derived from what
//! `velum tradeoff` measures and documented next to that measurement.
//!
//! * SH bands for irradiance ([`irradiance_bands`]): from the probe's own frequency content.
//!   By Parseval, truncating after band `b−1` leaves an irradiance error field whose RMS over
//!   the sphere, relative to the mean irradiance, is exactly
//!   `√(Σ_{l≥b} A_l² Σ_m L_lm²) / (A_0 L_00)` (Ramamoorthi–Hanrahan `A_l`), computed here from
//!   a high-band projection: the fewest bands under the wanted error. The `sh` stage reports
//!   this pick next to the measured error (notes of docs/tradeoff/report.md).
//! * Rays per vertex ([`rays_for_error`]): DSR's Monte Carlo error falls as `k/√N`; the `prt`
//!   stage fits `k` on the scene, and `N = (k/ε)²`, rounded up to a power of two.
//! * No DSR where nothing can shadow ([`crate::prt::unshadowable::unshadowable_vertices`],
//!   used by `TransferKind::Auto`): exact, the rays would all miss.
//! * Already in the stages, and checked by the tradeoff runs: no bounce pass for
//!   `bounces = 0` ([`crate::bake::bake_bounces`] returns at once), no cloud march in a clear
//!   sky ([`crate::sky::models::build_model`] wraps a cloud layer only when `cloud_cover > 0`),
//!   DUO (no rays) for occluders.

use crate::color::LUMINANCE_WEIGHTS;
pub use crate::prt::unshadowable::unshadowable_vertices;
use crate::sh::{ShCoefficients, band_of, cosine_lobe_a};

/// Predicted relative RMS irradiance error of truncating `radiance` to `bands` bands, from its
/// higher bands' energy (luminance).
pub fn truncation_error(radiance: &ShCoefficients, bands: usize) -> f64 {
    let y = |c: &[f64; 3]| {
        (0..3)
            .map(|k| f64::from(LUMINANCE_WEIGHTS[k]) * c[k])
            .sum::<f64>()
    };
    let mean = cosine_lobe_a(0) * y(&radiance.rgb[0]);
    let tail: f64 = radiance
        .rgb
        .iter()
        .enumerate()
        .filter(|(i, _)| band_of(*i) >= bands)
        .map(|(i, c)| (cosine_lobe_a(band_of(i)) * y(c)).powi(2))
        .sum();
    if mean <= 0.0 {
        return if tail > 0.0 { f64::INFINITY } else { 0.0 };
    }
    tail.sqrt() / mean
}

/// The fewest bands (1 ≤ b ≤ `radiance.bands`) whose truncation error is at most `tolerance`.
pub fn irradiance_bands(radiance: &ShCoefficients, tolerance: f64) -> usize {
    (1..=radiance.bands)
        .find(|&b| truncation_error(radiance, b) <= tolerance)
        .unwrap_or(radiance.bands)
}

/// Rays per vertex for a wanted relative error `tolerance` given the fitted constant `k`
/// (error ≈ k/√rays): `(k/ε)²` rounded up to a power of two, at least 16.
pub fn rays_for_error(k: f64, tolerance: f64) -> usize {
    if !(k.is_finite() && tolerance > 0.0) {
        return 16;
    }
    let n = (k / tolerance).powi(2).ceil().min(f64::from(1u32 << 20));
    (n as usize).max(16).next_power_of_two()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bands_follow_the_content() {
        // A constant sky: every band above 0 is empty, one band is exact.
        let mut c = ShCoefficients::zero(6).unwrap();
        c.rgb[0] = [1.0; 3];
        assert_eq!(irradiance_bands(&c, 1e-9), 1);
        // A linear gradient (band 1) of a quarter of the mean: two bands needed, A_1/A_0 = 2/3.
        c.rgb[crate::sh::index(1, 0)] = [0.25; 3];
        let e1 = truncation_error(&c, 1);
        assert!((e1 - 0.25 * 2.0 / 3.0).abs() < 1e-12, "{e1}");
        assert_eq!(irradiance_bands(&c, 0.01), 2);
        // Odd bands above 1 do not reach irradiance at all (A_3 = 0).
        c.rgb[crate::sh::index(3, 1)] = [5.0; 3];
        assert_eq!(irradiance_bands(&c, 0.01), 2);
    }

    #[test]
    fn rays_scale_with_the_inverse_square_of_the_error() {
        assert_eq!(rays_for_error(1.0, 0.1), 128); // 100 → 128
        assert_eq!(rays_for_error(1.0, 0.05), 512); // 400 → 512
        assert_eq!(rays_for_error(0.0, 0.05), 16);
    }
}
