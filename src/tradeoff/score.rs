//! The scores the stages share: relative RMSE of luminance over a set of solid-angle-weighted
//! directions, horizontal illuminance error, the luminance-weighted mean chromaticity distance
//! Δu′v′ (CIE 1976 UCS), relative RMS of a set of values, and the angle between two directions.
//! Pure arithmetic on slices: nothing here renders or times anything.

use crate::color::{luminance, rec709_to_xyz, uv_prime};

/// Relative RMSE of luminance: `√(Σ w (Y − Y_ref)² / Σ w) / (Σ w Y_ref / Σ w)`, with weights
/// `w` (solid angles). Zero for identical inputs; 1 for a black model of a lit reference.
pub fn relative_rmse_luminance(model: &[[f32; 3]], reference: &[[f32; 3]], w: &[f64]) -> f64 {
    let (mut se, mut sum_ref, mut sum_w) = (0.0, 0.0, 0.0);
    for ((m, r), &w) in model.iter().zip(reference).zip(w) {
        let (ym, yr) = (f64::from(luminance(*m)), f64::from(luminance(*r)));
        se += w * (ym - yr) * (ym - yr);
        sum_ref += w * yr;
        sum_w += w;
    }
    if sum_ref <= 0.0 || sum_w <= 0.0 {
        return if se > 0.0 { f64::INFINITY } else { 0.0 };
    }
    (se / sum_w).sqrt() / (sum_ref / sum_w)
}

/// Horizontal illuminance `Σ Y · cos θ · dω` (lux when Y is in cd/m²) of directions whose
/// sines of elevation are `sin_h` and solid angles `w`.
pub fn horizontal_illuminance(rgb: &[[f32; 3]], sin_h: &[f64], w: &[f64]) -> f64 {
    rgb.iter()
        .zip(sin_h)
        .zip(w)
        .map(|((c, s), w)| f64::from(luminance(*c)) * s.max(0.0) * w)
        .sum()
}

/// |E − E_ref| / E_ref (0 when both vanish).
pub fn relative_error(value: f64, reference: f64) -> f64 {
    if reference == 0.0 {
        return if value == 0.0 { 0.0 } else { f64::INFINITY };
    }
    ((value - reference) / reference).abs()
}

/// Luminance-weighted mean Δu′v′ between model and reference colours (pixels with no
/// luminance in the reference carry no weight).
pub fn mean_delta_uv(model: &[[f32; 3]], reference: &[[f32; 3]], w: &[f64]) -> f64 {
    let (mut sum, mut sum_w) = (0.0, 0.0);
    for ((m, r), &w) in model.iter().zip(reference).zip(w) {
        let xr = rec709_to_xyz(r.map(f64::from));
        let xm = rec709_to_xyz(m.map(f64::from));
        if xr[1] <= 0.0 || xm[1] <= 0.0 {
            continue;
        }
        let (a, b) = (uv_prime(xm), uv_prime(xr));
        let d = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
        if d.is_finite() {
            sum += w * xr[1] * d;
            sum_w += w * xr[1];
        }
    }
    if sum_w > 0.0 { sum / sum_w } else { 0.0 }
}

/// Relative RMS difference of two value lists: `√(mean (a − b)²) / mean |b|`.
pub fn relative_rms(values: &[f64], reference: &[f64]) -> f64 {
    let n = values.len().min(reference.len());
    if n == 0 {
        return 0.0;
    }
    let se: f64 = values
        .iter()
        .zip(reference)
        .map(|(a, b)| (a - b) * (a - b))
        .sum();
    let scale = reference.iter().map(|b| b.abs()).sum::<f64>() / n as f64;
    if scale <= 0.0 {
        return if se > 0.0 { f64::INFINITY } else { 0.0 };
    }
    (se / n as f64).sqrt() / scale
}

/// Angle between two directions, degrees (robust near 0° and 180°: atan2 of |a×b| and a·b).
pub fn angle_deg(a: glam::DVec3, b: glam::DVec3) -> f64 {
    a.cross(b).length().atan2(a.dot(b)).to_degrees()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scores_of_known_cases() {
        let r = [[1.0f32, 1.0, 1.0], [2.0, 2.0, 2.0]];
        let w = [1.0, 1.0];
        assert_eq!(relative_rmse_luminance(&r, &r, &w), 0.0);
        // Doubling every value: errors 1 and 2, RMSE √2.5 over a mean reference of 1.5.
        let m = [[2.0f32, 2.0, 2.0], [4.0, 4.0, 4.0]];
        let expected = 2.5f64.sqrt() / 1.5;
        assert!((relative_rmse_luminance(&m, &r, &w) - expected).abs() < 1e-6);
        // A grey of any level has the same chromaticity.
        assert!(mean_delta_uv(&m, &r, &w) < 1e-9);
        // D65 white vs pure Rec.709 green: far apart in u′v′.
        assert!(mean_delta_uv(&[[0.0, 1.0, 0.0]], &[[1.0, 1.0, 1.0]], &[1.0]) > 0.05);
        assert!((relative_rms(&[1.0, 3.0], &[2.0, 2.0]) - 0.5).abs() < 1e-12);
        let d = angle_deg(glam::DVec3::X, glam::DVec3::new(1.0, 1e-9, 0.0));
        assert!((d - 1e-9f64.to_degrees()).abs() < 1e-15);
        // Uniform unit sky over a hemisphere of exact solid angles: E = π.
        let (n, mut rgb, mut s, mut ww) = (4096, vec![], vec![], vec![]);
        for j in 0..n {
            let (h0, h1) = (
                std::f64::consts::FRAC_PI_2 * j as f64 / n as f64,
                std::f64::consts::FRAC_PI_2 * (j + 1) as f64 / n as f64,
            );
            rgb.push([1.0f32; 3]);
            s.push(((h0 + h1) / 2.0).sin());
            ww.push(std::f64::consts::TAU * (h1.sin() - h0.sin()));
        }
        let e = horizontal_illuminance(&rgb, &s, &ww);
        assert!((e - std::f64::consts::PI).abs() < 1e-5, "{e}");
    }
}
