//! The Preetham, Shirley & Smits 1999 analytic daylight ("A Practical Analytic Model for
//! Daylight", SIGGRAPH 99): Velum's cheap baseline.
//!
//! Luminance Y and chromaticity x, y each follow a Perez distribution
//! `F(θ, γ) = (1 + A·e^{B/cos θ}) · (1 + C·e^{Dγ} + E·cos²γ)`, with A…E linear in turbidity T
//! (the paper's Appendix A.2), scaled by its zenith value: `Y = Y_z · F(θ, γ) / F(0, θ_s)`, and
//! likewise x and y from the zenith chromaticity polynomials in T and θ_s. xyY → XYZ → Rec.709.
//!
//! **Absolute level.** The paper's zenith luminance runs 1.5–3.5× high (notes/sky.md), so it
//! never sets the level: the sky is scaled so that its diffuse horizontal illuminance equals
//! that of the Hosek–Wilkie RGB sky at the same sun, turbidity and albedo ([`super::hosek`]); or,
//! when `horizontal_illuminance_lux` is given, sky and sun together are scaled so that their
//! global horizontal illuminance equals it. Only the shape and colour are Preetham's.
//!
//! **Sun.** The paper's own spectral transmittance (Rayleigh, Ångström aerosol from T, ozone),
//! [`super::beam`], applied to the ASTM G173 spectrum; absolute unless the user's illuminance
//! rescales it.
//!
//! Validity: sun elevation 0…90° (no twilight), turbidity 1.7…10. The fit is reported to fail
//! below T ≈ 1.3 (its luminance B coefficient changes sign at T ≈ 1.2), so Velum refuses
//! T < 1.7; high turbidity and low sun are its documented weak points (Hosek 2012,
//! Zotti et al. 2007). Ground albedo 0…1 (used by the Hosek reference level only).

use glam::Vec3;

use super::beam::clear_sky_sun_radiance;
use super::fastmath;
use super::hosek::{HosekVariant, HosekWilkie};
use super::quadrature::sky_horizontal_illuminance_lux;
use super::spectrum::spectrum_to_rec709;
use super::{SkyConditions, SkyError, SkyModel, SunLight};
use crate::color::XYZ_TO_REC709;
use crate::io::metadata::Metadata;

const MODEL: &str = "preetham";

/// Lowest turbidity accepted.
pub const MIN_TURBIDITY: f64 = 1.7;

/// Perez coefficients A…E (f64 for set-up, f32 for pixels).
#[derive(Debug, Clone, Copy)]
struct Perez {
    a: f32,
    b: f32,
    c: f32,
    d: f32,
    e: f32,
}

impl Perez {
    /// Coefficients `slope · T + offset` of the paper's Appendix A.2.
    fn linear(turbidity: f64, table: [[f64; 2]; 5]) -> Perez {
        let v = table.map(|[slope, offset]| (slope * turbidity + offset) as f32);
        Perez {
            a: v[0],
            b: v[1],
            c: v[2],
            d: v[3],
            e: v[4],
        }
    }

    /// The elevation factor `1 + A·e^{B/cos θ}` (cos θ clamped above the horizon).
    #[inline(always)]
    fn row(&self, cos_theta: f32) -> f32 {
        1.0 + self.a * fastmath::exp(self.b / cos_theta.max(1e-4))
    }

    /// The sun factor `1 + C·e^{Dγ} + E·cos²γ`.
    #[inline(always)]
    fn sun_factor(&self, gamma: f32, cos_gamma: f32) -> f32 {
        1.0 + self.c * fastmath::exp(self.d * gamma) + self.e * cos_gamma * cos_gamma
    }

    fn eval64(&self, cos_theta: f64, gamma: f64) -> f64 {
        let inv = 1.0 / cos_theta.max(1e-4);
        (1.0 + f64::from(self.a) * (f64::from(self.b) * inv).exp())
            * (1.0
                + f64::from(self.c) * (f64::from(self.d) * gamma).exp()
                + f64::from(self.e) * gamma.cos().powi(2))
    }
}

/// Luminance distribution coefficients (Appendix A.2, Y).
const PEREZ_Y: [[f64; 2]; 5] = [
    [0.1787, -1.4630],
    [-0.3554, 0.4275],
    [-0.0227, 5.3251],
    [0.1206, -2.5771],
    [-0.0670, 0.3703],
];
/// Chromaticity x distribution coefficients.
const PEREZ_X: [[f64; 2]; 5] = [
    [-0.0193, -0.2592],
    [-0.0665, 0.0008],
    [-0.0004, 0.2125],
    [-0.0641, -0.8989],
    [-0.0033, 0.0452],
];
/// Chromaticity y distribution coefficients.
const PEREZ_CY: [[f64; 2]; 5] = [
    [-0.0167, -0.2608],
    [-0.0950, 0.0092],
    [-0.0079, 0.2102],
    [-0.0441, -1.6537],
    [-0.0109, 0.0529],
];

/// Zenith luminance of the paper, kcd/m²: `(4.0453T − 4.9710) tan χ − 0.2155T + 2.4192`,
/// `χ = (4/9 − T/120)(π − 2θ_s)`.
pub fn zenith_luminance_kcdm2(turbidity: f64, sun_zenith_rad: f64) -> f64 {
    let chi = (4.0 / 9.0 - turbidity / 120.0) * (std::f64::consts::PI - 2.0 * sun_zenith_rad);
    (4.0453 * turbidity - 4.9710) * chi.tan() - 0.2155 * turbidity + 2.4192
}

/// Zenith chromaticity (x, y) of the paper: `[T², T, 1] · M · [θ_s³, θ_s², θ_s, 1]ᵀ`.
pub fn zenith_chromaticity(turbidity: f64, sun_zenith_rad: f64) -> [f64; 2] {
    const MX: [[f64; 4]; 3] = [
        [0.00166, -0.00375, 0.00209, 0.0],
        [-0.02903, 0.06377, -0.03202, 0.00394],
        [0.11693, -0.21196, 0.06052, 0.25886],
    ];
    const MY: [[f64; 4]; 3] = [
        [0.00275, -0.00610, 0.00317, 0.0],
        [-0.04214, 0.08970, -0.04153, 0.00516],
        [0.15346, -0.26756, 0.06670, 0.26688],
    ];
    let t = [turbidity * turbidity, turbidity, 1.0];
    let s = sun_zenith_rad;
    let th = [s * s * s, s * s, s, 1.0];
    let apply = |m: &[[f64; 4]; 3]| -> f64 {
        (0..3)
            .map(|r| t[r] * (0..4).map(|c| m[r][c] * th[c]).sum::<f64>())
            .sum()
    };
    [apply(&MX), apply(&MY)]
}

/// How the absolute level was set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PreethamLevel {
    /// Sky matched to the Hosek–Wilkie RGB sky's diffuse horizontal illuminance (lux).
    HosekDiffuse(f64),
    /// Sky and sun matched to a given global horizontal illuminance (lux).
    GlobalHorizontal(f64),
}

/// The Preetham sky for one set of conditions.
#[derive(Debug, Clone)]
pub struct Preetham {
    turbidity: f64,
    sun_elevation_deg: f64,
    sun_azimuth_deg: f64,
    sun_direction: Vec3,
    perez_y: Perez,
    perez_x: Perez,
    perez_cy: Perez,
    /// Zenith Y (after scaling) / F_Y(0, θ_s), and zenith x, y / F(0, θ_s).
    y_norm: f32,
    x_norm: f32,
    cy_norm: f32,
    scale: f64,
    level: PreethamLevel,
    sun: SunLight,
}

impl Preetham {
    /// Sets the model up for `conditions` (validating them) and normalises its level.
    pub fn new(conditions: &SkyConditions) -> Result<Preetham, SkyError> {
        super::hosek::validate_conditions(conditions, MODEL)?;
        let h = conditions.sun_elevation_deg;
        let t = conditions.turbidity;
        if !(t.is_finite() && (MIN_TURBIDITY..=10.0).contains(&t)) {
            return Err(SkyError::OutOfRange {
                model: MODEL,
                parameter: "turbidity",
                value: t,
                range: "[1.7, 10]",
                advice: " (the fit fails below T ≈ 1.3; use hosek or physical for very clear skies)",
            });
        }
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
        // The reference level (validates albedo and distance too).
        let hosek = HosekWilkie::new(conditions, HosekVariant::Rgb)?;

        let sun_zenith = (90.0 - h).to_radians();
        let perez_y = Perez::linear(t, PEREZ_Y);
        let perez_x = Perez::linear(t, PEREZ_X);
        let perez_cy = Perez::linear(t, PEREZ_CY);
        let yz = zenith_luminance_kcdm2(t, sun_zenith).max(1e-6) * 1000.0;
        let [xz, cyz] = zenith_chromaticity(t, sun_zenith);
        let mut model = Preetham {
            turbidity: t,
            sun_elevation_deg: h,
            sun_azimuth_deg: conditions.sun_azimuth_deg,
            sun_direction: conditions.sun_direction.normalize_or(Vec3::Y),
            perez_y,
            perez_x,
            perez_cy,
            y_norm: (yz / perez_y.eval64(1.0, sun_zenith)) as f32,
            x_norm: (xz / perez_x.eval64(1.0, sun_zenith)) as f32,
            cy_norm: (cyz / perez_cy.eval64(1.0, sun_zenith)) as f32,
            scale: 1.0,
            level: PreethamLevel::HosekDiffuse(0.0),
            sun: SunLight::dark(conditions.sun_direction, conditions.earth_sun_distance_au),
        };
        let sun_spectrum = clear_sky_sun_radiance(h, t, conditions.ozone_du);
        let mut sun = SunLight::new(
            model.sun_direction,
            conditions.earth_sun_distance_au,
            spectrum_to_rec709(&sun_spectrum),
        );
        let own_diffuse = sky_horizontal_illuminance_lux(&model);
        let (scale, level) = match conditions.horizontal_illuminance_lux {
            None => {
                let target = sky_horizontal_illuminance_lux(&hosek);
                (target / own_diffuse, PreethamLevel::HosekDiffuse(target))
            }
            Some(global) => {
                let k = global / (own_diffuse + sun.horizontal_illuminance_lux());
                sun.radiance_rgb = sun.radiance_rgb.map(|c| c * k);
                (k, PreethamLevel::GlobalHorizontal(global))
            }
        };
        let scale = if scale.is_finite() { scale } else { 0.0 };
        model.scale = scale;
        model.y_norm *= scale as f32;
        model.level = level;
        model.sun = sun;
        Ok(model)
    }

    /// How the level was set.
    pub fn level(&self) -> PreethamLevel {
        self.level
    }

    /// Y, x, y elevation factors times their zenith normalisations.
    #[inline(always)]
    fn rows(&self, cos_theta: f32) -> [f32; 3] {
        [
            self.y_norm * self.perez_y.row(cos_theta),
            self.x_norm * self.perez_x.row(cos_theta),
            self.cy_norm * self.perez_cy.row(cos_theta),
        ]
    }

    /// Linear Rec.709 radiance from the row factors and cos γ.
    #[inline(always)]
    fn pixel(&self, rows: [f32; 3], cos_gamma: f32) -> [f32; 3] {
        let cos_gamma = cos_gamma.clamp(-1.0, 1.0);
        let gamma = fastmath::acos(cos_gamma);
        let y = rows[0] * self.perez_y.sun_factor(gamma, cos_gamma);
        let x = rows[1] * self.perez_x.sun_factor(gamma, cos_gamma);
        let cy = (rows[2] * self.perez_cy.sun_factor(gamma, cos_gamma)).max(1e-4);
        let xyz = [x / cy * y, y, (1.0 - x - cy) / cy * y];
        let m = &XYZ_TO_REC709;
        let rgb: [f32; 3] = std::array::from_fn(|r| {
            m[r][0] as f32 * xyz[0] + m[r][1] as f32 * xyz[1] + m[r][2] as f32 * xyz[2]
        });
        rgb.map(|c| if c.is_finite() { c.max(0.0) } else { 0.0 })
    }

    /// Factor applied to the paper's own luminance (zenith formula) to reach the level.
    pub fn scale_to_paper(&self) -> f64 {
        self.scale
    }

    /// Relative luminance `F_Y(θ, γ) / F_Y(0, θ_s)` in f64, for checks.
    pub fn relative_luminance(&self, cos_theta: f64, gamma_rad: f64) -> f64 {
        let sun_zenith = (90.0 - self.sun_elevation_deg).to_radians();
        self.perez_y.eval64(cos_theta, gamma_rad) / self.perez_y.eval64(1.0, sun_zenith)
    }
}

impl SkyModel for Preetham {
    fn name(&self) -> &'static str {
        MODEL
    }

    #[inline]
    fn radiance(&self, direction: Vec3) -> [f32; 3] {
        let rows = self.rows(direction.y);
        self.pixel(rows, direction.dot(self.sun_direction))
    }

    fn radiance_row(
        &self,
        sin_h: f32,
        cos_h: f32,
        sin_az: &[f32],
        cos_az: &[f32],
        out: &mut [[f32; 3]],
    ) {
        let rows = self.rows(sin_h);
        let s = self.sun_direction;
        let (kx, kz, k0) = (cos_h * s.x, -cos_h * s.z, sin_h * s.y);
        for ((o, sa), ca) in out.iter_mut().zip(sin_az).zip(cos_az) {
            *o = self.pixel(rows, kx * sa + kz * ca + k0);
        }
    }

    fn sun(&self) -> SunLight {
        self.sun
    }

    fn describe(&self, metadata: &mut Metadata) {
        metadata
            .text("model", MODEL)
            .text("model_reference", "Preetham, Shirley & Smits 1999")
            .number("turbidity", self.turbidity)
            .number("sun_elevation_deg", self.sun_elevation_deg)
            .number("sun_azimuth_deg", self.sun_azimuth_deg)
            .number("preetham_scale_to_paper", self.scale);
        match self.level {
            PreethamLevel::HosekDiffuse(e) => metadata
                .text("level", "diffuse horizontal illuminance of the hosek sky")
                .number("level_lux", e),
            PreethamLevel::GlobalHorizontal(e) => metadata
                .text("level", "given global horizontal illuminance")
                .number("level_lux", e),
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_zenith_luminance_runs_high() {
        // notes/sky.md: 10.4 kcd/m² at T = 3, sun 60° (θ_s = 30°).
        let yz = zenith_luminance_kcdm2(3.0, 30f64.to_radians());
        assert!((yz - 10.4).abs() < 0.2, "{yz}");
    }

    #[test]
    fn zenith_chromaticity_matches_hand_arithmetic() {
        // T = 2, θ_s = π/4: θ³ = 0.484473, θ² = 0.616850, θ = 0.785398.
        // x: T² row 0.00166·θ³ − 0.00375·θ² + 0.00209·θ = 0.000132 (× 4 = 0.000529)
        //    T row −0.02903·θ³ + 0.06377·θ² − 0.03202·θ + 0.00394 = 0.004066 (× 2 = 0.008132)
        //    1 row 0.11693·θ³ − 0.21196·θ² + 0.06052·θ + 0.25886 = 0.232291
        //    x_z = 0.240952: bluer than D65's 0.3127, as the paper's clear zenith is.
        let [x, y] = zenith_chromaticity(2.0, std::f64::consts::FRAC_PI_4);
        assert!((x - 0.240_952).abs() < 2e-6, "{x}");
        assert!((y - 0.243_722).abs() < 2e-6, "{y}");
    }
}
