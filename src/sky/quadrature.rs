//! Hemispherical quadrature for the models that set their level from an illuminance (Preetham,
//! CIE): `E_h = ∫ L(d) · cos θ dΩ` over the upper hemisphere.
//!
//! Rows of equal elevation step, each cell weighted by the exact integral of `cos θ dΩ` over it,
//! `Δφ · (sin²h_top − sin²h_bottom) / 2`, and sampled at its centre, so a uniform sky of
//! luminance L gives πL to rounding. The default grid (0.35° × 0.7°) resolves the circumsolar
//! peaks of the Perez-type models to better than 0.1 %.

use glam::Vec3;

use super::SkyModel;
use crate::color::luminance;

/// Rows over the 90° of elevation.
pub const ROWS: usize = 256;
/// Columns over the 360° of azimuth.
pub const COLUMNS: usize = 512;

/// `∫ f(d) · cos θ dΩ` over the upper hemisphere on a `rows × columns` grid (f64 accumulation).
pub fn horizontal_integral_on(rows: usize, columns: usize, f: impl Fn(Vec3) -> f64) -> f64 {
    let dh = std::f64::consts::FRAC_PI_2 / rows as f64;
    let dphi = std::f64::consts::TAU / columns as f64;
    let mut total = 0.0;
    for j in 0..rows {
        let (h0, h1) = (j as f64 * dh, (j + 1) as f64 * dh);
        let weight = dphi * (h1.sin().powi(2) - h0.sin().powi(2)) / 2.0;
        let (sh, ch) = ((j as f64 + 0.5) * dh).sin_cos();
        let mut row = 0.0;
        for i in 0..columns {
            let (sa, ca) = ((i as f64 + 0.5) * dphi).sin_cos();
            let d = Vec3::new((ch * sa) as f32, sh as f32, (-ch * ca) as f32);
            row += f(d);
        }
        total += row * weight;
    }
    total
}

/// [`horizontal_integral_on`] at the default grid.
pub fn horizontal_integral(f: impl Fn(Vec3) -> f64) -> f64 {
    horizontal_integral_on(ROWS, COLUMNS, f)
}

/// Diffuse horizontal illuminance of `model`'s sky (lux, from Y) on the default grid, evaluated
/// row by row through [`SkyModel::radiance_row`] (the models' vectorised path).
pub fn sky_horizontal_illuminance_lux(model: &dyn SkyModel) -> f64 {
    let dh = std::f64::consts::FRAC_PI_2 / ROWS as f64;
    let dphi = std::f64::consts::TAU / COLUMNS as f64;
    let (sin_az, cos_az): (Vec<f32>, Vec<f32>) = (0..COLUMNS)
        .map(|i| {
            let (s, c) = ((i as f64 + 0.5) * dphi).sin_cos();
            (s as f32, c as f32)
        })
        .unzip();
    let mut row = vec![[0.0f32; 3]; COLUMNS];
    let mut total = 0.0;
    for j in 0..ROWS {
        let (h0, h1) = (j as f64 * dh, (j + 1) as f64 * dh);
        let weight = dphi * (h1.sin().powi(2) - h0.sin().powi(2)) / 2.0;
        let (sh, ch) = ((j as f64 + 0.5) * dh).sin_cos();
        model.radiance_row(sh as f32, ch as f32, &sin_az, &cos_az, &mut row);
        let sum: f64 = row.iter().map(|p| f64::from(luminance(*p))).sum();
        total += sum * weight;
    }
    total
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn row_path_equals_the_per_direction_integral() {
        let c = crate::sky::SkyConditions::default();
        let m =
            crate::sky::hosek::HosekWilkie::new(&c, crate::sky::hosek::HosekVariant::Rgb).unwrap();
        let rows = sky_horizontal_illuminance_lux(&m);
        let per_direction = horizontal_integral(|d| f64::from(luminance(m.radiance(d))));
        assert!(
            (rows / per_direction - 1.0).abs() < 1e-5,
            "{rows} vs {per_direction}"
        );
    }

    #[test]
    fn uniform_and_cosine_skies() {
        let pi = std::f64::consts::PI;
        assert!((horizontal_integral(|_| 1.0) / pi - 1.0).abs() < 1e-12);
        // L = cos θ: ∫ cos²θ dΩ = 2π/3.
        let e = horizontal_integral(|d| f64::from(d.y));
        assert!((e / (2.0 * pi / 3.0) - 1.0).abs() < 1e-4, "{e}");
        // Traditional overcast (1 + 2 cos θ)/3: 7π/9 (notes/sky.md).
        let e = horizontal_integral(|d| (1.0 + 2.0 * f64::from(d.y)) / 3.0);
        assert!((e / (7.0 * pi / 9.0) - 1.0).abs() < 1e-4, "{e}");
    }
}
