//! Ramamoorthi–Hanrahan (2001) irradiance: convolve radiance SH with the clamped cosine.
//!
//! `E_lm = A_l L_lm` with `A_0 = π`, `A_1 = 2π/3`, `A_l = 0` for odd `l > 1` and, for even `l`,
//! `A_l = 2π (−1)^{l/2−1} / ((l+2)(l−1)) · C(l, l/2) / 2^l`, computed by a running product (no
//! factorials). The clamped cosine's own zonal coefficients are `A_l √((2l+1)/4π)`.

use super::{ShCoefficients, band_of};

/// `A_l` of the clamped-cosine lobe max(0, cos θ).
pub fn cosine_lobe_a(l: usize) -> f64 {
    use std::f64::consts::PI;
    match l {
        0 => PI,
        1 => 2.0 * PI / 3.0,
        _ if l % 2 == 1 => 0.0,
        _ => {
            // C(l, l/2) / 2^l as a product of (2k−1)/(2k), k = 1..l/2.
            let half = l / 2;
            let ratio: f64 = (1..=half)
                .map(|k| (2 * k - 1) as f64 / (2 * k) as f64)
                .product();
            let sign = if (half - 1).is_multiple_of(2) { 1.0 } else { -1.0 };
            2.0 * PI * sign / (((l + 2) * (l - 1)) as f64) * ratio
        }
    }
}

/// Zonal SH coefficient `c_l0` of max(0, cos θ) about +z.
pub fn cosine_lobe_zonal(l: usize) -> f64 {
    cosine_lobe_a(l) * ((2 * l + 1) as f64 / (4.0 * std::f64::consts::PI)).sqrt()
}

/// Irradiance SH coefficients `A_l L_lm` from radiance coefficients.
pub fn irradiance_coefficients(radiance: &ShCoefficients) -> ShCoefficients {
    let mut out = radiance.clone();
    for (i, v) in out.rgb.iter_mut().enumerate() {
        let a = cosine_lobe_a(band_of(i));
        for k in v.iter_mut() {
            *k *= a;
        }
    }
    out
}

/// Irradiance on a surface with normal `n` from radiance coefficients: Σ A_l L_lm Y_lm(n).
pub fn irradiance_at(radiance: &ShCoefficients, n: [f64; 3]) -> [f64; 3] {
    irradiance_coefficients(radiance).evaluate(n)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn a_l_matches_the_known_values() {
        let want = [
            PI,
            2.0 * PI / 3.0,
            PI / 4.0,
            0.0,
            -PI / 24.0,
            0.0,
            PI / 64.0,
            0.0,
            -PI / 128.0,
        ];
        for (l, w) in want.iter().enumerate() {
            assert!((cosine_lobe_a(l) - w).abs() < 1e-15, "A_{l}");
        }
        let zonal = [
            PI.sqrt() / 2.0,
            (PI / 3.0).sqrt(),
            (5.0 * PI).sqrt() / 8.0,
            0.0,
            -PI.sqrt() / 16.0,
            0.0,
            (13.0 * PI).sqrt() / 128.0,
            0.0,
            -(17.0 * PI).sqrt() / 256.0,
        ];
        for (l, w) in zonal.iter().enumerate() {
            assert!((cosine_lobe_zonal(l) - w).abs() < 1e-15, "zonal {l}");
        }
        assert!(cosine_lobe_a(400).is_finite());
    }
}
