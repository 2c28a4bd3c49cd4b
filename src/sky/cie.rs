//! The CIE standard general sky (ISO 15469:2004 = CIE S 011/E:2003), all 15 types, for weather.
//!
//! Relative luminance `L/L_z = f(χ)·φ(Z) / (f(Z_s)·φ(0))` with the gradation
//! `φ(Z) = 1 + a·exp(b / cos Z)` (φ = 1 at the horizon) and the indicatrix
//! `f(χ) = 1 + c·[exp(dχ) − exp(dπ/2)] + e·cos²χ`; Z the view's zenith angle, χ its angle to the
//! sun, Z_s the sun's zenith angle. The parameters are the standard's own Table 1 (six gradation
//! groups I–VI × six indicatrix groups 1–6). **A second table circulates in public code for types
//! 6–15** (from the earlier Darula & Kittler 2002 proposal, e.g. type 6 with a = 2.0, b = −0.15,
//! type 7 with d = −2.2); it is not the standard's and is not used here. In the standard, types
//! 5–8 share gradation III (a = 0, b = −1), 9–11 gradation IV (−1, −0.55), 12–13 V (−1, −0.32)
//! and 14–15 VI (−1, −0.15).
//!
//! The standard gives relative luminance only. Velum adds, documented and overridable:
//! - **Level**: the diffuse horizontal illuminance `D_v` from a model for the type's class —
//!   overcast (1–5): Krochmann & Seidl 1974, `D_v = 300 + 21 000·sin h` lux; clear (12–15): the
//!   Hosek–Wilkie RGB clear sky's diffuse horizontal illuminance at the same sun, turbidity and
//!   albedo; partly cloudy (6–11): the mean of the two (an interpolation with no better footing).
//!   Then `L_z = D_v / ∫ (L/L_z) cos Z dΩ`, the integral taken on the rendering path itself. A given `horizontal_illuminance_lux` (global) instead
//!   scales sky and sun together so that `D_v + E_sun,h` equals it.
//! - **Sun**: the types whose description has a visible sun (7, 8, 10–15: "brighter circumsolar
//!   region", "solar corona", clear) get the clear-sky beam of [`super::beam`] (Preetham 1999's
//!   transmittance with the conditions' turbidity and ozone); overcast types 1–6 and type 9
//!   ("partly cloudy, with the obscured sun") have none.
//! - **Colour**: uniform over the sky, a CIE daylight spectrum at a class CCT: 6500 K (D65) for
//!   overcast, 7500 K (D75, north-sky daylight) for partly cloudy, 10 000 K for clear (the diffuse
//!   light of a clear blue sky is 10–20 kK).
//!
//! Validity: sun elevation 0…90° (the standard's formulas need the sun up), types 1–15, turbidity
//! 1–10 and albedo 0–1 (used by the clear-sky level and beam).

use glam::Vec3;

use super::beam::clear_sky_sun_radiance;
use super::fastmath;
use super::hosek::{HosekVariant, HosekWilkie};
use super::quadrature::sky_horizontal_illuminance_lux;
use super::spectrum::{daylight_spd, spectrum_to_rec709};
use super::{SkyConditions, SkyError, SkyModel, SunLight};
use crate::color::luminance;
use crate::io::metadata::Metadata;

const MODEL: &str = "cie";

/// The five parameters of one standard sky type.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CieParameters {
    /// Gradation a.
    pub a: f64,
    /// Gradation b.
    pub b: f64,
    /// Indicatrix c.
    pub c: f64,
    /// Indicatrix d.
    pub d: f64,
    /// Indicatrix e.
    pub e: f64,
}

/// Gradation groups I–VI: (a, b).
const GRADATION: [(f64, f64); 6] = [
    (4.0, -0.70),
    (1.1, -0.80),
    (0.0, -1.00),
    (-1.0, -0.55),
    (-1.0, -0.32),
    (-1.0, -0.15),
];
/// Indicatrix groups 1–6: (c, d, e).
const INDICATRIX: [(f64, f64, f64); 6] = [
    (0.0, -1.0, 0.00),
    (2.0, -1.5, 0.15),
    (5.0, -2.5, 0.30),
    (10.0, -3.0, 0.45),
    (16.0, -3.0, 0.30),
    (24.0, -2.8, 0.15),
];
/// ISO 15469:2004 Table 1: (gradation group, indicatrix group) of types 1–15, and the
/// standard's description.
const TYPES: [(usize, usize, &str); 15] = [
    (
        1,
        1,
        "CIE standard overcast sky, steep gradation, azimuthal uniformity",
    ),
    (
        1,
        2,
        "overcast, steep gradation, slight brightening towards the sun",
    ),
    (2, 1, "overcast, moderately graded, azimuthal uniformity"),
    (
        2,
        2,
        "overcast, moderately graded, slight brightening towards the sun",
    ),
    (3, 1, "sky of uniform luminance"),
    (
        3,
        2,
        "partly cloudy, no gradation towards zenith, slight brightening towards the sun",
    ),
    (
        3,
        3,
        "partly cloudy, no gradation towards zenith, brighter circumsolar region",
    ),
    (
        3,
        4,
        "partly cloudy, no gradation towards zenith, distinct solar corona",
    ),
    (4, 2, "partly cloudy, with the obscured sun"),
    (4, 3, "partly cloudy, with brighter circumsolar region"),
    (4, 4, "white-blue sky with distinct solar corona"),
    (5, 4, "CIE standard clear sky, low luminance turbidity"),
    (5, 5, "CIE standard clear sky, polluted atmosphere"),
    (6, 5, "cloudless turbid sky with broad solar corona"),
    (6, 6, "white-blue turbid sky with broad solar corona"),
];

/// Sky class of a type, for the level, the sun and the colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CieClass {
    /// Types 1–5.
    Overcast,
    /// Types 6–11.
    PartlyCloudy,
    /// Types 12–15.
    Clear,
}

impl CieClass {
    /// Class of standard type `sky_type` (1–15).
    pub fn of(sky_type: u8) -> CieClass {
        match sky_type {
            1..=5 => CieClass::Overcast,
            6..=11 => CieClass::PartlyCloudy,
            _ => CieClass::Clear,
        }
    }

    /// Correlated colour temperature of the sky's light, K.
    pub fn cct_k(self) -> f64 {
        match self {
            CieClass::Overcast => 6500.0,
            CieClass::PartlyCloudy => 7500.0,
            CieClass::Clear => 10_000.0,
        }
    }
}

/// The standard's parameters of type `sky_type` (1–15).
pub fn parameters(sky_type: u8) -> Option<CieParameters> {
    let (g, i, _) = *TYPES.get(usize::from(sky_type).checked_sub(1)?)?;
    let (a, b) = GRADATION[g - 1];
    let (c, d, e) = INDICATRIX[i - 1];
    Some(CieParameters { a, b, c, d, e })
}

/// The standard's description of type `sky_type`.
pub fn description(sky_type: u8) -> Option<&'static str> {
    Some(TYPES.get(usize::from(sky_type).checked_sub(1)?)?.2)
}

/// Whether the sun's disc is visible in type `sky_type`.
pub fn has_sun(sky_type: u8) -> bool {
    matches!(sky_type, 7 | 8 | 10..=15)
}

/// Gradation `φ(Z) = 1 + a·exp(b / cos Z)`, 1 at and below the horizon.
pub fn gradation(p: &CieParameters, cos_z: f64) -> f64 {
    if cos_z <= 0.0 {
        1.0
    } else {
        1.0 + p.a * (p.b / cos_z).exp()
    }
}

/// Indicatrix `f(χ) = 1 + c·[exp(dχ) − exp(dπ/2)] + e·cos²χ`.
pub fn indicatrix(p: &CieParameters, chi_rad: f64) -> f64 {
    1.0 + p.c * ((p.d * chi_rad).exp() - (p.d * std::f64::consts::FRAC_PI_2).exp())
        + p.e * chi_rad.cos().powi(2)
}

/// `L/L_z` of the standard for a view at zenith angle `z_rad`, angle `chi_rad` from the sun,
/// sun at zenith angle `zs_rad` (f64, for checks and set-up).
pub fn relative_luminance(p: &CieParameters, z_rad: f64, chi_rad: f64, zs_rad: f64) -> f64 {
    indicatrix(p, chi_rad) * gradation(p, z_rad.cos()) / (indicatrix(p, zs_rad) * gradation(p, 1.0))
}

/// Krochmann & Seidl 1974 diffuse horizontal illuminance of the overcast sky, lux.
pub fn overcast_diffuse_lux(sun_elevation_deg: f64) -> f64 {
    300.0 + 21_000.0 * sun_elevation_deg.to_radians().sin().max(0.0)
}

/// How the level was set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CieLevel {
    /// From the class's illuminance model (diffuse horizontal lux).
    Model(f64),
    /// From the given global horizontal illuminance (lux).
    GlobalHorizontal(f64),
}

/// A CIE standard general sky for one set of conditions.
#[derive(Debug, Clone)]
pub struct CieSky {
    sky_type: u8,
    params: CieParameters,
    sun_elevation_deg: f64,
    sun_azimuth_deg: f64,
    sun_direction: Vec3,
    /// Zenith luminance, cd/m².
    zenith_cdm2: f64,
    diffuse_lux: f64,
    level: CieLevel,
    /// RGB per cd/m² times L_z / (f(Z_s)·φ(0)), per channel.
    rgb_scale: [f32; 3],
    a: f32,
    b: f32,
    c: f32,
    d: f32,
    e: f32,
    /// c·exp(dπ/2), hoisted.
    c_exp_d_half_pi: f32,
    sun: SunLight,
}

impl CieSky {
    /// Sets the sky up for `conditions.cie_type` (validating the conditions) and its level.
    pub fn new(conditions: &SkyConditions) -> Result<CieSky, SkyError> {
        let sky_type = conditions.cie_type;
        let params = parameters(sky_type).ok_or(SkyError::OutOfRange {
            model: MODEL,
            parameter: "cie_type",
            value: f64::from(sky_type),
            range: "1..=15",
            advice: "",
        })?;
        super::hosek::validate_conditions(conditions, MODEL)?;
        let h = conditions.sun_elevation_deg;
        if let Some(e) = conditions.horizontal_illuminance_lux
            && !(e.is_finite() && e > 0.0)
        {
            return Err(SkyError::OutOfRange {
                model: MODEL,
                parameter: "horizontal_illuminance_lux",
                value: e,
                range: "(0, ∞)",
                advice: "",
            });
        }
        let class = CieClass::of(sky_type);
        let sun_direction = conditions.sun_direction.normalize_or(Vec3::Y);
        let zs = (90.0 - h).to_radians();
        // Validates turbidity, albedo and distance for every type, so one set of conditions is
        // accepted or refused alike whatever the type.
        let hosek = HosekWilkie::new(conditions, HosekVariant::Rgb)?;
        let diffuse_model = match class {
            CieClass::Overcast => overcast_diffuse_lux(h),
            CieClass::Clear | CieClass::PartlyCloudy => {
                let clear = sky_horizontal_illuminance_lux(&hosek);
                if class == CieClass::Clear {
                    clear
                } else {
                    0.5 * (clear + overcast_diffuse_lux(h))
                }
            }
        };
        let mut sun = if has_sun(sky_type) {
            let spectrum = clear_sky_sun_radiance(h, conditions.turbidity, conditions.ozone_du);
            SunLight::new(
                sun_direction,
                conditions.earth_sun_distance_au,
                spectrum_to_rec709(&spectrum),
            )
        } else {
            SunLight::dark(sun_direction, conditions.earth_sun_distance_au)
        };
        let (diffuse_lux, level) = match conditions.horizontal_illuminance_lux {
            None => (diffuse_model, CieLevel::Model(diffuse_model)),
            Some(global) => {
                let k = global / (diffuse_model + sun.horizontal_illuminance_lux());
                sun.radiance_rgb = sun.radiance_rgb.map(|c| c * k);
                (diffuse_model * k, CieLevel::GlobalHorizontal(global))
            }
        };
        let colour = spectrum_to_rec709(&daylight_spd(class.cct_k()));
        let colour_y = f64::from(luminance(colour.map(|c| c as f32)));
        // First with L_z = 1 cd/m²: its diffuse illuminance, measured on the very f32 path that
        // renders, gives L_z = D_v / ∫ (L/L_z) cos Z dΩ.
        let per_zenith = 1.0 / (indicatrix(&params, zs) * gradation(&params, 1.0));
        let mut sky = CieSky {
            sky_type,
            params,
            sun_elevation_deg: h,
            sun_azimuth_deg: conditions.sun_azimuth_deg,
            sun_direction,
            zenith_cdm2: 1.0,
            diffuse_lux,
            level,
            rgb_scale: colour.map(|c| (c / colour_y * per_zenith) as f32),
            a: params.a as f32,
            b: params.b as f32,
            c: params.c as f32,
            d: params.d as f32,
            e: params.e as f32,
            c_exp_d_half_pi: (params.c * (params.d * std::f64::consts::FRAC_PI_2).exp()) as f32,
            sun,
        };
        let zenith_cdm2 = diffuse_lux / sky_horizontal_illuminance_lux(&sky);
        sky.zenith_cdm2 = zenith_cdm2;
        sky.rgb_scale = colour.map(|c| (c / colour_y * per_zenith * zenith_cdm2) as f32);
        Ok(sky)
    }

    /// The standard type, 1–15.
    pub fn sky_type(&self) -> u8 {
        self.sky_type
    }

    /// The standard's parameters in use.
    pub fn parameters(&self) -> CieParameters {
        self.params
    }

    /// Zenith luminance, cd/m².
    pub fn zenith_luminance_cdm2(&self) -> f64 {
        self.zenith_cdm2
    }

    /// Diffuse horizontal illuminance the sky was scaled to, lux.
    pub fn diffuse_horizontal_lux(&self) -> f64 {
        self.diffuse_lux
    }

    /// How the level was set.
    pub fn level(&self) -> CieLevel {
        self.level
    }

    /// φ(Z) from cos Z; exp(b / cos Z) → 0 at the horizon (b < 0 in every type).
    #[inline(always)]
    fn gradation_f32(&self, cos_z: f32) -> f32 {
        1.0 + self.a * fastmath::exp(self.b / cos_z.max(1e-6))
    }

    /// Radiance from the row's gradation and cos χ.
    #[inline(always)]
    fn pixel(&self, phi: f32, cos_chi: f32) -> [f32; 3] {
        let cos_chi = cos_chi.clamp(-1.0, 1.0);
        let chi = fastmath::acos(cos_chi);
        let f = 1.0 + self.c * fastmath::exp(self.d * chi) - self.c_exp_d_half_pi
            + self.e * cos_chi * cos_chi;
        let l = (f * phi).max(0.0);
        [
            l * self.rgb_scale[0],
            l * self.rgb_scale[1],
            l * self.rgb_scale[2],
        ]
    }
}

impl SkyModel for CieSky {
    fn name(&self) -> &'static str {
        MODEL
    }

    #[inline]
    fn radiance(&self, direction: Vec3) -> [f32; 3] {
        let phi = self.gradation_f32(direction.y);
        self.pixel(phi, direction.dot(self.sun_direction))
    }

    fn radiance_row(
        &self,
        sin_h: f32,
        cos_h: f32,
        sin_az: &[f32],
        cos_az: &[f32],
        out: &mut [[f32; 3]],
    ) {
        let phi = self.gradation_f32(sin_h);
        let s = self.sun_direction;
        let (kx, kz, k0) = (cos_h * s.x, -cos_h * s.z, sin_h * s.y);
        for ((o, sa), ca) in out.iter_mut().zip(sin_az).zip(cos_az) {
            *o = self.pixel(phi, kx * sa + kz * ca + k0);
        }
    }

    fn sun(&self) -> SunLight {
        self.sun
    }

    fn describe(&self, metadata: &mut Metadata) {
        let p = self.params;
        metadata
            .text("model", MODEL)
            .text(
                "model_reference",
                "ISO 15469:2004 / CIE S 011/E:2003, Table 1",
            )
            .number("cie_type", f64::from(self.sky_type))
            .text("cie_description", description(self.sky_type).unwrap_or(""))
            .number("cie_a", p.a)
            .number("cie_b", p.b)
            .number("cie_c", p.c)
            .number("cie_d", p.d)
            .number("cie_e", p.e)
            .number("sun_elevation_deg", self.sun_elevation_deg)
            .number("sun_azimuth_deg", self.sun_azimuth_deg)
            .number("zenith_luminance_cdm2", self.zenith_cdm2)
            .number("diffuse_horizontal_lux", self.diffuse_lux)
            .number("cct_k", CieClass::of(self.sky_type).cct_k());
        match self.level {
            CieLevel::Model(_) => metadata.text("level", "class illuminance model"),
            CieLevel::GlobalHorizontal(e) => metadata
                .text("level", "given global horizontal illuminance")
                .number("level_lux", e),
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_matches_the_standard_for_named_types() {
        // notes/sky.md: type 1 = (4, −0.7, 0, −1, 0); 12 = (−1, −0.32, 10, −3, 0.45);
        // 15 = (−1, −0.15, 24, −2.8, 0.15); type 5 uniform (a = 0, c = 0, e = 0).
        let t = |n| parameters(n).unwrap();
        let as_array = |p: CieParameters| [p.a, p.b, p.c, p.d, p.e];
        assert_eq!(as_array(t(1)), [4.0, -0.7, 0.0, -1.0, 0.0]);
        assert_eq!(as_array(t(12)), [-1.0, -0.32, 10.0, -3.0, 0.45]);
        assert_eq!(as_array(t(15)), [-1.0, -0.15, 24.0, -2.8, 0.15]);
        assert_eq!(as_array(t(5)), [0.0, -1.0, 0.0, -1.0, 0.0]);
        // The standard's types 6–8 have no gradation (a = 0), unlike the circulating variant.
        for n in 6..=8 {
            assert_eq!(t(n).a, 0.0, "type {n}");
        }
        assert_eq!(as_array(t(9)), [-1.0, -0.55, 2.0, -1.5, 0.15]);
        assert!(parameters(0).is_none() && parameters(16).is_none());
    }

    #[test]
    fn krochmann_overcast_levels() {
        assert_eq!(overcast_diffuse_lux(0.0), 300.0);
        assert!((overcast_diffuse_lux(90.0) - 21_300.0).abs() < 1e-9);
        assert!((overcast_diffuse_lux(30.0) - 10_800.0).abs() < 1e-6);
    }
}
