//! Scoring one sky panorama against another (normally the reference path tracer's), with the
//! metrics of notes/sky.md §3: solid-angle-weighted relative RMSE of luminance over the upper
//! hemisphere with the sun's unresolved aureole (γ < 2°) left out, the same for the band near the
//! horizon (elevation < 10°), the error of the diffuse horizontal illuminance, and Δu′v′ (mean,
//! luminance-weighted mean and 95th percentile). Pure arithmetic on two panoramas of the same
//! size: knows nothing of how they were made.

use glam::Vec3;

use crate::color::{luminance, rec709_to_xyz, uv_prime};
use crate::panorama::Panorama;

/// Half-angle around the sun left out of the scores, degrees.
pub const SUN_EXCLUSION_DEG: f64 = 2.0;
/// Elevation below which a pixel also counts in the horizon band, degrees.
pub const HORIZON_BAND_DEG: f64 = 10.0;

/// How a sky panorama differs from a reference panorama.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SkyScore {
    /// √(Σ Ω (Y − Y_ref)²) / √(Σ Ω Y_ref²) over the upper hemisphere, sun aureole excluded.
    pub rel_rmse_luminance: f64,
    /// The same over the band below [`HORIZON_BAND_DEG`] only.
    pub rel_rmse_horizon: f64,
    /// Diffuse horizontal illuminance of the model, lux (Y, upper hemisphere, aureole included).
    pub horizontal_illuminance_lux: f64,
    /// That of the reference, lux.
    pub reference_horizontal_illuminance_lux: f64,
    /// (E − E_ref) / E_ref.
    pub horizontal_illuminance_rel_error: f64,
    /// Solid-angle-weighted mean Δu′v′ (aureole excluded).
    pub mean_delta_uv: f64,
    /// Solid-angle × luminance-weighted mean Δu′v′ (what a viewer of the bright parts sees).
    pub luminance_weighted_delta_uv: f64,
    /// 95th percentile (by solid angle) of Δu′v′.
    pub p95_delta_uv: f64,
}

/// Why two panoramas cannot be compared.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum CompareError {
    /// Different sizes.
    #[error("panoramas differ in size: model {model_w}×{model_h}, reference {ref_w}×{ref_h}")]
    SizeMismatch {
        model_w: usize,
        model_h: usize,
        ref_w: usize,
        ref_h: usize,
    },
    /// The reference is black (or not finite) over the scored region.
    #[error("the reference panorama has no finite positive luminance above the horizon")]
    DarkReference,
}

/// Scores `model` against `reference` (same size, same directions), leaving out the pixels
/// within [`SUN_EXCLUSION_DEG`] of `sun_direction` from the RMSE and colour metrics.
pub fn score(
    model: &Panorama,
    reference: &Panorama,
    sun_direction: Vec3,
) -> Result<SkyScore, CompareError> {
    let (w, h) = (reference.width(), reference.height());
    if model.width() != w || model.height() != h {
        return Err(CompareError::SizeMismatch {
            model_w: model.width(),
            model_h: model.height(),
            ref_w: w,
            ref_h: h,
        });
    }
    let sun = sun_direction.normalize_or(Vec3::Y);
    let cos_exclude = SUN_EXCLUSION_DEG.to_radians().cos() as f32;
    let sin_horizon = HORIZON_BAND_DEG.to_radians().sin() as f32;
    let (mut num, mut den, mut num_h, mut den_h) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let (mut e, mut e_ref) = (0.0f64, 0.0f64);
    let (mut uv_sum, mut uv_w, mut uv_lum_sum, mut uv_lum_w) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let mut uv_samples: Vec<(f64, f64)> = Vec::new();
    for j in 0..h / 2 {
        let omega = reference.pixel_solid_angle(j);
        for i in 0..w {
            let d = reference.direction(i, j);
            let (a, b) = (clean(model.get(i, j)), clean(reference.get(i, j)));
            let (y, y_ref) = (f64::from(luminance(a)), f64::from(luminance(b)));
            let cos_theta = f64::from(d.y.max(0.0));
            e += y * cos_theta * omega;
            e_ref += y_ref * cos_theta * omega;
            if d.dot(sun) > cos_exclude {
                continue;
            }
            let diff2 = (y - y_ref).powi(2) * omega;
            num += diff2;
            den += y_ref * y_ref * omega;
            if d.y < sin_horizon {
                num_h += diff2;
                den_h += y_ref * y_ref * omega;
            }
            if y_ref > 0.0 {
                let uv = uv_prime(rec709_to_xyz(a.map(f64::from)));
                let uv_ref = uv_prime(rec709_to_xyz(b.map(f64::from)));
                let duv = ((uv[0] - uv_ref[0]).powi(2) + (uv[1] - uv_ref[1]).powi(2)).sqrt();
                uv_sum += duv * omega;
                uv_w += omega;
                uv_lum_sum += duv * omega * y_ref;
                uv_lum_w += omega * y_ref;
                uv_samples.push((duv, omega));
            }
        }
    }
    if den <= 0.0 || !den.is_finite() || e_ref <= 0.0 {
        return Err(CompareError::DarkReference);
    }
    uv_samples.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut p95 = uv_samples.last().map_or(0.0, |s| s.0);
    let mut acc = 0.0;
    for (duv, omega) in &uv_samples {
        acc += omega;
        if acc >= 0.95 * uv_w {
            p95 = *duv;
            break;
        }
    }
    Ok(SkyScore {
        rel_rmse_luminance: (num / den).sqrt(),
        rel_rmse_horizon: if den_h > 0.0 {
            (num_h / den_h).sqrt()
        } else {
            0.0
        },
        horizontal_illuminance_lux: e,
        reference_horizontal_illuminance_lux: e_ref,
        horizontal_illuminance_rel_error: e / e_ref - 1.0,
        mean_delta_uv: if uv_w > 0.0 { uv_sum / uv_w } else { 0.0 },
        luminance_weighted_delta_uv: if uv_lum_w > 0.0 {
            uv_lum_sum / uv_lum_w
        } else {
            0.0
        },
        p95_delta_uv: p95,
    })
}

fn clean(rgb: [f32; 3]) -> [f32; 3] {
    rgb.map(|c| if c.is_finite() && c > 0.0 { c } else { 0.0 })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sky(width: usize, f: impl Fn(Vec3) -> [f32; 3] + Sync) -> Panorama {
        Panorama::from_fn(width, |d| if d.y >= 0.0 { f(d) } else { [0.0; 3] }).unwrap()
    }

    #[test]
    fn identical_panoramas_score_zero() {
        let p = sky(64, |d| [1000.0 + 500.0 * d.y, 1200.0, 1500.0 * (1.0 + d.x)]);
        let s = score(&p, &p, Vec3::Y).unwrap();
        assert_eq!(s.rel_rmse_luminance, 0.0);
        assert_eq!(s.horizontal_illuminance_rel_error, 0.0);
        assert_eq!((s.mean_delta_uv, s.p95_delta_uv), (0.0, 0.0));
    }

    #[test]
    fn a_uniform_scale_error_gives_that_error_and_no_colour_shift() {
        // Y' = 1.1 Y everywhere: relRMSE = 0.1 exactly, E error 0.1, Δu′v′ = 0 (same chromaticity).
        let f = |d: Vec3| [800.0 + 300.0 * d.y, 1000.0, 1400.0];
        let reference = sky(128, f);
        let model = sky(128, |d| f(d).map(|c| 1.1 * c));
        let sun = crate::sun::world_direction(30.0, 180.0).as_vec3();
        let s = score(&model, &reference, sun).unwrap();
        assert!((s.rel_rmse_luminance - 0.1).abs() < 1e-6, "{s:?}");
        assert!((s.rel_rmse_horizon - 0.1).abs() < 1e-6, "{s:?}");
        assert!((s.horizontal_illuminance_rel_error - 0.1).abs() < 1e-6);
        assert!(s.p95_delta_uv < 1e-6);
        // A uniform sky of 1000 cd/m² lights the horizontal with π·1000 lx (to the grid's exactness).
        let uniform = sky(256, |_| [1000.0; 3]);
        let s = score(&uniform, &uniform, Vec3::Y).unwrap();
        let want = std::f64::consts::PI * 1000.0;
        assert!((s.horizontal_illuminance_lux / want - 1.0).abs() < 1e-3);
    }

    #[test]
    fn colour_error_is_the_cie_1976_distance() {
        // Reference: D65 white (u′v′ = 0.1978, 0.4683); model: pure Rec.709 green's
        // chromaticity (0.125, 0.5625) everywhere: Δu′v′ = 0.1192 at every pixel.
        let reference = sky(32, |_| [100.0; 3]);
        let model = sky(32, |_| [0.0, 100.0, 0.0]);
        let s = score(&model, &reference, Vec3::Y).unwrap();
        let want = ((0.125f64 - 0.19784).powi(2) + (0.5625f64 - 0.46832).powi(2)).sqrt();
        assert!((s.mean_delta_uv - want).abs() < 1e-3, "{s:?} vs {want}");
        assert!((s.p95_delta_uv - want).abs() < 1e-3);
    }

    #[test]
    fn the_sun_aureole_and_mismatched_sizes_are_handled() {
        // A spike within 2° of the sun does not count in the RMSE.
        let sun = crate::sun::world_direction(40.0, 90.0).as_vec3();
        let reference = sky(256, |_| [1000.0; 3]);
        let model = sky(256, |d| {
            if d.dot(sun) > 1.5f32.to_radians().cos() {
                [1e7; 3]
            } else {
                [1000.0; 3]
            }
        });
        let s = score(&model, &reference, sun).unwrap();
        assert_eq!(s.rel_rmse_luminance, 0.0);
        assert!(s.horizontal_illuminance_rel_error > 0.0);
        let small = sky(64, |_| [1.0; 3]);
        assert!(matches!(
            score(&small, &reference, sun),
            Err(CompareError::SizeMismatch { .. })
        ));
        let black = sky(256, |_| [0.0; 3]);
        assert_eq!(
            score(&reference, &black, sun),
            Err(CompareError::DarkReference)
        );
    }
}
