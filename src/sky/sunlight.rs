//! The sun as a light of its own (always its own term: docs/ARCHITECTURE.md, "Lighting terms"): direction, disc
//! size, radiance after the atmosphere, and the irradiance it delivers.

use glam::Vec3;

use crate::color::luminance;

/// Mean solar radius, km (IAU 2015 nominal).
pub const SOLAR_RADIUS_KM: f64 = 695_700.0;
/// One astronomical unit, km.
pub const AU_KM: f64 = 149_597_870.7;

/// Angular radius of the solar disc seen from `distance_au`, radians (0.2666° at 1 AU).
pub fn angular_radius_rad(distance_au: f64) -> f64 {
    (SOLAR_RADIUS_KM / (AU_KM * distance_au.max(0.5))).asin()
}

/// Solid angle of a disc of angular radius `r`, steradians: 2π(1 − cos r).
pub fn disc_solid_angle_sr(angular_radius: f64) -> f64 {
    std::f64::consts::TAU * (1.0 - angular_radius.cos())
}

/// Limb darkening `I(μ)/I(1) = 1 − u (1 − μ)` with `μ = cos` of the emission angle on the solar
/// surface; u ≈ 0.56 over the visible (Neckel & Labs 1994 at 550 nm). The mean over the disc
/// is `1 − u/3`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LimbDarkening {
    /// Linear coefficient u.
    pub u: f64,
}

impl Default for LimbDarkening {
    fn default() -> Self {
        LimbDarkening { u: 0.56 }
    }
}

impl LimbDarkening {
    /// Radiance at fractional disc radius `rho` (0 centre, 1 limb) relative to the disc mean.
    pub fn relative_to_mean(&self, rho: f64) -> f64 {
        if !(0.0..=1.0).contains(&rho) {
            return 0.0;
        }
        let mu = (1.0 - rho * rho).sqrt();
        (1.0 - self.u * (1.0 - mu)) / (1.0 - self.u / 3.0)
    }
}

/// The solar disc as seen from the ground.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SunLight {
    /// Unit direction to the sun's (apparent) centre, world frame.
    pub direction: Vec3,
    /// Angular radius of the disc, radians.
    pub angular_radius_rad: f64,
    /// Solid angle of the disc, steradians.
    pub solid_angle_sr: f64,
    /// Disc-averaged radiance after the atmosphere (and clouds), linear Rec.709, Y in cd/m².
    pub radiance_rgb: [f64; 3],
    /// Limb-darkening law used when the disc is drawn.
    pub limb: LimbDarkening,
}

impl SunLight {
    /// A sun of given mean radiance at `distance_au`.
    pub fn new(direction: Vec3, distance_au: f64, radiance_rgb: [f64; 3]) -> SunLight {
        let r = angular_radius_rad(distance_au);
        SunLight {
            direction: direction.normalize_or(Vec3::Y),
            angular_radius_rad: r,
            solid_angle_sr: disc_solid_angle_sr(r),
            radiance_rgb: radiance_rgb.map(|c| c.max(0.0)),
            limb: LimbDarkening::default(),
        }
    }

    /// A sun that delivers nothing (below the horizon, or fully occluded).
    pub fn dark(direction: Vec3, distance_au: f64) -> SunLight {
        SunLight::new(direction, distance_au, [0.0; 3])
    }

    /// Mean luminance of the disc, cd/m².
    pub fn luminance_cdm2(&self) -> f64 {
        f64::from(luminance(self.radiance_rgb.map(|c| c as f32)))
    }

    /// Irradiance on a surface facing the sun, per channel (Y = direct normal illuminance, lux).
    pub fn normal_irradiance_rgb(&self) -> [f64; 3] {
        self.radiance_rgb.map(|c| c * self.solid_angle_sr)
    }

    /// Direct normal illuminance, lux.
    pub fn normal_illuminance_lux(&self) -> f64 {
        self.luminance_cdm2() * self.solid_angle_sr
    }

    /// Irradiance on a surface with unit normal `normal`, per channel (0 when the sun is behind
    /// it or below the horizon).
    pub fn irradiance_on(&self, normal: Vec3) -> [f64; 3] {
        let cos = f64::from(normal.dot(self.direction)).max(0.0);
        let above = self.direction.y > -(self.angular_radius_rad as f32);
        if !above {
            return [0.0; 3];
        }
        self.normal_irradiance_rgb().map(|c| c * cos)
    }

    /// Direct horizontal illuminance, lux.
    pub fn horizontal_illuminance_lux(&self) -> f64 {
        let e = self.irradiance_on(Vec3::Y);
        f64::from(luminance(e.map(|c| c as f32)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn disc_size_at_one_au() {
        let r = angular_radius_rad(1.0).to_degrees();
        assert!((r - 0.2664).abs() < 0.0005, "{r}");
        // 6.8e-5 sr at 1 AU.
        let omega = disc_solid_angle_sr(angular_radius_rad(1.0));
        assert!((omega - 6.80e-5).abs() < 0.02e-5, "{omega}");
    }

    #[test]
    fn limb_darkening_profile_has_unit_mean() {
        let l = LimbDarkening::default();
        // ∫₀¹ f(ρ) 2ρ dρ = 1 (area-weighted mean over the disc).
        let n = 100_000;
        let mean: f64 = (0..n)
            .map(|k| {
                let rho = (k as f64 + 0.5) / n as f64;
                l.relative_to_mean(rho) * 2.0 * rho / n as f64
            })
            .sum();
        assert!((mean - 1.0).abs() < 1e-6, "{mean}");
    }
}
