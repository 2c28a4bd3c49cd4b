//! The Perez all-weather sky (Perez, Seals & Michalsky 1993, "All-weather model for sky
//! luminance distribution — preliminary configuration and validation", Solar Energy
//! 50(3):235–245, with the erratum in Solar Energy 51(5):423), driven by measured direct normal
//! and diffuse horizontal irradiance (or illuminance), as Radiance's `gendaylit -W` / `-L`.
//!
//! * Sky state: clearness `ε = ((DHI + DNI)/DHI + κZ³) / (1 + κZ³)`, κ = 1.041, Z the solar
//!   zenith in radians; brightness `Δ = DHI · m / E₀ₙ`, m the Kasten & Young (1989) air mass,
//!   E₀ₙ = 1367 W/m² / r² the extraterrestrial normal irradiance.
//! * Shape: `L/L_ref = (1 + a·exp(b / cos ζ)) · (1 + c·exp(d·γ) + e·cos²γ)`, ζ the element's
//!   zenith angle, γ its angle from the sun. Each of a…e is `x₁ + x₂Z + Δ(x₃ + x₄Z)` with the
//!   table of the 1993 paper ([`COEFFICIENTS`], the published values as Radiance's `gendaylit.c`
//!   lists them), except in the first bin where `c = exp((Δ(c₁ + c₂Z))^c₃) − c₄` and
//!   `d = −exp(Δ(d₁ + d₂Z)) + d₃ + Δd₄`. As in `gendaylit`, Δ is raised to 0.2 in the bins
//!   1.065 < ε < 2.8 (the paper's recommended guard against unphysical shapes), ε is capped at
//!   12 and Δ kept within [0.01, 0.6]; any clamp is recorded in the metadata.
//! * Absolute level: the relative distribution is scaled so that its integral over the upper
//!   hemisphere, `∫ L cos ζ dΩ`, equals the diffuse horizontal illuminance — the measured one
//!   when given, else DHI × the Perez 1990 diffuse efficacy ([`super::efficacy`]). The sun's
//!   normal illuminance is the measured one, else DNI × the direct efficacy.
//! * Colour: CIE daylight ([`super::spectrum::daylight_spd`]). The sky's CCT rises with
//!   clearness, linearly in ln ε from 6500 K at ε = 1 (overcast, as Radiance's 6415 K grey sky) to
//!   12 000 K at ε ≥ 6.2 (clear blue sky); the sun's CCT is 5500 K (D55) at elevations ≥ 15°,
//!   falling linearly to 4000 K (the lowest CIE daylight) at the horizon.
//! * Sun at or below the horizon: the beam is dropped (a DNI > 0 there is recorded as dropped);
//!   a DHI > 0 keeps its measured level with the shape the model gives for the sun on the
//!   horizon (Z = 90°); DHI = 0 gives a black sky.

use glam::Vec3;

use super::efficacy::{DEFAULT_PRECIPITABLE_WATER_CM, EfficacyInputs};
use super::spectrum::{daylight_spd, spectrum_to_rec709};
use super::{SkyConditions, SkyError, SkyModel, SunLight};
use crate::io::metadata::Metadata;

/// Lower edges of the eight clearness bins, and +∞.
pub const CLEARNESS_BIN_EDGES: [f64; 9] = [
    1.0,
    1.065,
    1.230,
    1.500,
    1.950,
    2.800,
    4.500,
    6.200,
    f64::INFINITY,
];

/// Perez 1993 Table 1: per ε bin, `[[a₁..a₄], [b₁..b₄], [c₁..c₄], [d₁..d₄], [e₁..e₄]]`.
pub const COEFFICIENTS: [[[f64; 4]; 5]; 8] = [
    [
        [1.3525, -0.2576, -0.2690, -1.4366],
        [-0.7670, 0.0007, 1.2734, -0.1233],
        [2.8000, 0.6004, 1.2375, 1.0000],
        [1.8734, 0.6297, 0.9738, 0.2809],
        [0.0356, -0.1246, -0.5718, 0.9938],
    ],
    [
        [-1.2219, -0.7730, 1.4148, 1.1016],
        [-0.2054, 0.0367, -3.9128, 0.9156],
        [6.9750, 0.1774, 6.4477, -0.1239],
        [-1.5798, -0.5081, -1.7812, 0.1080],
        [0.2624, 0.0672, -0.2190, -0.4285],
    ],
    [
        [-1.1000, -0.2515, 0.8952, 0.0156],
        [0.2782, -0.1812, -4.5000, 1.1766],
        [24.7219, -13.0812, -37.7000, 34.8438],
        [-5.0000, 1.5218, 3.9229, -2.6204],
        [-0.0156, 0.1597, 0.4199, -0.5562],
    ],
    [
        [-0.5484, -0.6654, -0.2672, 0.7117],
        [0.7234, -0.6219, -5.6812, 2.6297],
        [33.3389, -18.3000, -62.2500, 52.0781],
        [-3.5000, 0.0016, 1.1477, 0.1062],
        [0.4659, -0.3296, -0.0876, -0.0329],
    ],
    [
        [-0.6000, -0.3566, -2.5000, 2.3250],
        [0.2937, 0.0496, -5.6812, 1.8415],
        [21.0000, -4.7656, -21.5906, 7.2492],
        [-3.5000, -0.1554, 1.4062, 0.3988],
        [0.0032, 0.0766, -0.0656, -0.1294],
    ],
    [
        [-1.0156, -0.3670, 1.0078, 1.4051],
        [0.2875, -0.5328, -3.8500, 3.3750],
        [14.0000, -0.9999, -7.1406, 7.5469],
        [-3.4000, -0.1078, -1.0750, 1.5702],
        [-0.0672, 0.4016, 0.3017, -0.4844],
    ],
    [
        [-1.0000, 0.0211, 0.5025, -0.5119],
        [-0.3000, 0.1922, 0.7023, -1.6317],
        [19.0000, -5.0000, 1.2438, -1.9094],
        [-4.0000, 0.0250, 0.3844, 0.2656],
        [1.0468, -0.3788, -2.4517, 1.4656],
    ],
    [
        [-1.0500, 0.0289, 0.4260, 0.3590],
        [-0.3250, 0.1156, 0.7781, 0.0025],
        [31.0625, -14.5000, -46.1148, 55.3750],
        [-7.2312, 0.4050, 13.3500, 0.6234],
        [1.5000, -0.6426, 1.8564, 0.5636],
    ],
];

/// κ of the clearness formula.
pub const KAPPA: f64 = 1.041;
/// Solar constant used for Δ, W/m² (as `gendaylit`).
pub const SOLAR_CONSTANT_WM2: f64 = 1367.0;
/// Luminous solar constant used to turn illuminance into a first irradiance guess, lux.
pub const SOLAR_CONSTANT_LUX: f64 = 127_500.0;
/// Largest ε the model takes (gendaylit's `skyclearsup` less a margin).
pub const MAX_CLEARNESS: f64 = 12.0;
/// Range of Δ the model takes.
pub const BRIGHTNESS_RANGE: (f64, f64) = (0.01, 0.6);

/// The ε bin, 0–7 (bin `i` is `[edge i, edge i+1)`; ε < 1 counts as bin 0).
pub fn clearness_bin(clearness: f64) -> usize {
    (1..8)
        .rev()
        .find(|&i| clearness >= CLEARNESS_BIN_EDGES[i])
        .unwrap_or(0)
}

/// Sky clearness ε from diffuse horizontal and direct normal irradiance (any one unit) and the
/// solar zenith in radians.
pub fn sky_clearness(dhi: f64, dni: f64, zenith_rad: f64) -> f64 {
    let k = KAPPA * zenith_rad.powi(3);
    ((dhi + dni) / dhi + k) / (1.0 + k)
}

/// Relative optical air mass, Kasten & Young (1989); the zenith is clamped to 90°.
pub fn air_mass(zenith_deg: f64) -> f64 {
    let z = zenith_deg.clamp(0.0, 90.0);
    1.0 / (z.to_radians().cos() + 0.50572 * (96.07995 - z).powf(-1.6364))
}

/// Sky brightness Δ = DHI · m / E₀ₙ.
pub fn sky_brightness(dhi_wm2: f64, zenith_deg: f64, earth_sun_distance_au: f64) -> f64 {
    dhi_wm2 * air_mass(zenith_deg) / extraterrestrial_normal_wm2(earth_sun_distance_au)
}

/// Extraterrestrial normal irradiance at `distance_au`, W/m².
pub fn extraterrestrial_normal_wm2(distance_au: f64) -> f64 {
    SOLAR_CONSTANT_WM2 / (distance_au.max(0.5) * distance_au.max(0.5))
}

/// The five shape parameters `[a, b, c, d, e]` for ε, Δ (as given: no clamping here) and the
/// solar zenith Z in radians.
pub fn shape_parameters(clearness: f64, brightness: f64, zenith_rad: f64) -> [f64; 5] {
    let bin = clearness_bin(clearness);
    let x = &COEFFICIENTS[bin];
    let (z, dl) = (zenith_rad, brightness);
    let lin = |r: &[f64; 4]| r[0] + r[1] * z + dl * (r[2] + r[3] * z);
    let mut p = [lin(&x[0]), lin(&x[1]), lin(&x[2]), lin(&x[3]), lin(&x[4])];
    if bin == 0 {
        p[2] = (dl * (x[2][0] + x[2][1] * z)).powf(x[2][2]).exp() - x[2][3];
        p[3] = -(dl * (x[3][0] + x[3][1] * z)).exp() + x[3][2] + dl * x[3][3];
    }
    p
}

/// Relative luminance of a sky element at zenith angle ζ (through `cos_zeta`, floored at 0.01 so
/// the horizon stays finite) and angle γ from the sun, radians.
#[inline]
pub fn relative_luminance(p: &[f64; 5], cos_zeta: f64, gamma: f64) -> f64 {
    let cg = gamma.cos();
    (1.0 + p[0] * (p[1] / cos_zeta.max(0.01)).exp())
        * (1.0 + p[2] * (p[3] * gamma).exp() + p[4] * cg * cg)
}

/// `∫ L_rel cos ζ dΩ` over the upper hemisphere for the sun at zenith Z: midpoint rule on a
/// 0.25° grid in ζ (exact ring weights) and 0.5° in azimuth from the sun, using the symmetry
/// about the sun's vertical.
pub fn horizontal_integral(p: &[f64; 5], zenith_rad: f64) -> f64 {
    const NZ: usize = 360;
    const NA: usize = 360;
    let (sz, cz) = zenith_rad.sin_cos();
    let dz = std::f64::consts::FRAC_PI_2 / NZ as f64;
    let da = std::f64::consts::PI / NA as f64;
    let mut total = 0.0;
    for i in 0..NZ {
        let (z0, z1) = (i as f64 * dz, (i + 1) as f64 * dz);
        let ring = 0.5 * (z1.sin().powi(2) - z0.sin().powi(2)); // ∫ cos ζ sin ζ dζ
        let zeta = 0.5 * (z0 + z1);
        let (s, c) = zeta.sin_cos();
        let mut row = 0.0;
        for k in 0..NA {
            let phi = (k as f64 + 0.5) * da;
            let cos_gamma = (cz * c + sz * s * phi.cos()).clamp(-1.0, 1.0);
            row += relative_luminance(p, c, cos_gamma.acos());
        }
        total += ring * row * da * 2.0;
    }
    total
}

/// Measured weather for one sky: at least DNI and DHI in W/m², or both in lux.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MeasuredSky {
    /// Direct normal irradiance, W/m².
    pub dni_wm2: Option<f64>,
    /// Diffuse horizontal irradiance, W/m².
    pub dhi_wm2: Option<f64>,
    /// Global horizontal irradiance, W/m² (checked against DHI when given).
    pub ghi_wm2: Option<f64>,
    /// Direct normal illuminance, lux (sets the sun's level when given).
    pub dni_lux: Option<f64>,
    /// Diffuse horizontal illuminance, lux (sets the sky's level when given).
    pub dhi_lux: Option<f64>,
    /// Precipitable water, cm (efficacies); None = 2 cm.
    pub precipitable_water_cm: Option<f64>,
    /// Where the values come from, for the metadata.
    pub source: String,
}

/// The sky state derived from a [`MeasuredSky`] and the sun.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PerezState {
    /// Sky clearness ε as used (after clamping).
    pub clearness: f64,
    /// Sky brightness Δ as used (after clamping).
    pub brightness: f64,
    /// Solar zenith used by the model, degrees (90 when the sun is at or below the horizon).
    pub zenith_deg: f64,
    /// DNI used, W/m².
    pub dni_wm2: f64,
    /// DHI used, W/m².
    pub dhi_wm2: f64,
    /// Diffuse horizontal illuminance the sky integrates to, lux.
    pub dhi_lux: f64,
    /// Direct normal illuminance of the sun, lux.
    pub dni_lux: f64,
    /// Diffuse efficacy, lm/W.
    pub diffuse_efficacy: f64,
    /// Direct efficacy, lm/W.
    pub direct_efficacy: f64,
    /// Whether ε or Δ had to be clamped into the model's range.
    pub clamped: bool,
    /// Whether a DNI > 0 was dropped because the sun is not above the horizon.
    pub dni_dropped: bool,
}

fn bad(message: String) -> SkyError {
    SkyError::Other(format!("perez: {message}"))
}

fn check_value(name: &str, v: Option<f64>, max: f64) -> Result<Option<f64>, SkyError> {
    match v {
        None => Ok(None),
        Some(x) if !x.is_finite() => Err(bad(format!("{name} = {x} is not a number"))),
        Some(x) if x < 0.0 => Err(bad(format!("{name} = {x} is negative"))),
        Some(x) if x > max => Err(bad(format!(
            "{name} = {x} exceeds {max}, more than the sun delivers outside the atmosphere"
        ))),
        Some(x) => Ok(Some(x)),
    }
}

impl MeasuredSky {
    /// Checks the inputs and derives ε, Δ and the illuminances for the sun at `elevation_deg`.
    pub fn state(&self, elevation_deg: f64, distance_au: f64) -> Result<PerezState, SkyError> {
        let e0 = extraterrestrial_normal_wm2(distance_au);
        let dni_w = check_value("DNI (W/m²)", self.dni_wm2, e0 * 1.01)?;
        let dhi_w = check_value("DHI (W/m²)", self.dhi_wm2, e0)?;
        let ghi_w = check_value("GHI (W/m²)", self.ghi_wm2, e0 * 1.01)?;
        let dni_l = check_value("DNI (lux)", self.dni_lux, 140_000.0)?;
        let dhi_l = check_value("DHI (lux)", self.dhi_lux, 140_000.0)?;
        let water = self
            .precipitable_water_cm
            .unwrap_or(DEFAULT_PRECIPITABLE_WATER_CM);
        if !(water.is_finite() && (0.0..=15.0).contains(&water)) {
            return Err(bad(format!(
                "precipitable water {water} cm is outside [0, 15]"
            )));
        }
        if let (Some(d), Some(g)) = (dhi_w, ghi_w)
            && d > g * 1.02 + 5.0
        {
            return Err(bad(format!(
                "diffuse horizontal {d} W/m² exceeds global horizontal {g} W/m²: the diffuse part cannot exceed the whole"
            )));
        }
        let above = elevation_deg > 0.0;
        let zenith_deg = if above { 90.0 - elevation_deg } else { 90.0 };
        let z = zenith_deg.to_radians();
        // Irradiances: given, or from illuminances by gendaylit's fixed-point iteration.
        let (mut dni, dhi) = match (dni_w, dhi_w, dni_l, dhi_l) {
            (Some(n), Some(d), _, _) => (n, d),
            (_, _, Some(nl), Some(dl)) => {
                let mut d = dl * SOLAR_CONSTANT_WM2 / SOLAR_CONSTANT_LUX;
                let mut n = nl * SOLAR_CONSTANT_WM2 / SOLAR_CONSTANT_LUX;
                for _ in 0..8 {
                    if d <= 0.0 {
                        break;
                    }
                    let eff = self.efficacies(d, n, z, zenith_deg, distance_au, water);
                    d = dl / eff.diffuse_lm_per_w().max(1.0);
                    let k = eff.direct_lm_per_w();
                    n = if k > 1.0 { nl / k } else { 0.0 };
                }
                (n, d)
            }
            _ => {
                return Err(bad(
                    "needs direct normal and diffuse horizontal values: --dni-wm2 and --dhi-wm2, or --dni-lux and --dhi-lux".into(),
                ));
            }
        };
        let dni_dropped = !above && (dni > 0.0 || dni_l.unwrap_or(0.0) > 0.0);
        if !above {
            dni = 0.0;
        }
        if dhi <= 0.0 {
            if dni > 0.0 {
                return Err(bad(format!(
                    "DHI = 0 with DNI = {dni} W/m²: a sunlit sky always has a diffuse part"
                )));
            }
            return Ok(PerezState {
                clearness: 1.0,
                brightness: BRIGHTNESS_RANGE.0,
                zenith_deg,
                dni_wm2: 0.0,
                dhi_wm2: 0.0,
                dhi_lux: 0.0,
                dni_lux: 0.0,
                diffuse_efficacy: 0.0,
                direct_efficacy: 0.0,
                clamped: false,
                dni_dropped,
            });
        }
        let eps_raw = sky_clearness(dhi, dni, z);
        let delta_raw = sky_brightness(dhi, zenith_deg, distance_au);
        let eps = eps_raw.clamp(1.0, MAX_CLEARNESS);
        let delta = delta_raw.clamp(BRIGHTNESS_RANGE.0, BRIGHTNESS_RANGE.1);
        let eff = EfficacyInputs {
            clearness: eps,
            brightness: delta,
            zenith_rad: z,
            precipitable_water_cm: water,
        };
        let diffuse_efficacy = eff.diffuse_lm_per_w();
        let direct_efficacy = eff.direct_lm_per_w();
        let dhi_lux = dhi_l.unwrap_or(dhi * diffuse_efficacy);
        let dni_lux = if above {
            dni_l.unwrap_or(dni * direct_efficacy)
        } else {
            0.0
        };
        Ok(PerezState {
            clearness: eps,
            brightness: delta,
            zenith_deg,
            dni_wm2: dni,
            dhi_wm2: dhi,
            dhi_lux,
            dni_lux,
            diffuse_efficacy,
            direct_efficacy,
            clamped: eps != eps_raw || delta != delta_raw,
            dni_dropped,
        })
    }

    fn efficacies(
        &self,
        dhi: f64,
        dni: f64,
        z: f64,
        zenith_deg: f64,
        distance_au: f64,
        water: f64,
    ) -> EfficacyInputs {
        EfficacyInputs {
            clearness: sky_clearness(dhi, dni, z).clamp(1.0, MAX_CLEARNESS),
            brightness: sky_brightness(dhi, zenith_deg, distance_au)
                .clamp(BRIGHTNESS_RANGE.0, BRIGHTNESS_RANGE.1),
            zenith_rad: z,
            precipitable_water_cm: water,
        }
    }
}

/// Correlated colour temperature of the sky, K, by the rule in the module doc.
pub fn sky_cct_k(clearness: f64) -> f64 {
    let t = (clearness.clamp(1.0, 6.2).ln() / 6.2f64.ln()).clamp(0.0, 1.0);
    6500.0 + t * (12_000.0 - 6500.0)
}

/// Correlated colour temperature of the sun, K, by the rule in the module doc.
pub fn sun_cct_k(elevation_deg: f64) -> f64 {
    4000.0 + 1500.0 * (elevation_deg / 15.0).clamp(0.0, 1.0)
}

/// Linear Rec.709 of CIE daylight at `cct_k`, scaled to unit luminance.
pub fn daylight_chroma(cct_k: f64) -> [f64; 3] {
    let rgb = spectrum_to_rec709(&daylight_spd(cct_k));
    let y = crate::color::luminance(rgb.map(|c| c as f32)) as f64;
    rgb.map(|c| (c / y).max(0.0))
}

/// The Perez sky as a [`SkyModel`].
pub struct PerezSky {
    state: PerezState,
    params: [f64; 5],
    /// cd/m² per unit relative luminance.
    scale: f64,
    sun_dir: Vec3,
    sky_rgb_per_cdm2: [f32; 3],
    sun: SunLight,
    source: String,
}

impl PerezSky {
    /// Builds the sky for `conditions`, whose `measured` must be set.
    pub fn new(conditions: &SkyConditions) -> Result<PerezSky, SkyError> {
        let measured = conditions.measured.as_ref().ok_or_else(|| {
            bad("needs measured weather: --dni-wm2 D --dhi-wm2 H (or --dni-lux/--dhi-lux), or --epw FILE".into())
        })?;
        let state = measured.state(
            conditions.sun_elevation_deg,
            conditions.earth_sun_distance_au,
        )?;
        let z = state.zenith_deg.to_radians();
        let (mut delta, eps) = (state.brightness, state.clearness);
        if eps > 1.065 && eps < 2.8 {
            delta = delta.max(0.2);
        }
        let params = shape_parameters(eps, delta, z);
        let integral = horizontal_integral(&params, z);
        let scale = if state.dhi_lux > 0.0 && integral > 0.0 {
            state.dhi_lux / integral
        } else {
            0.0
        };
        // The model's sun: on the horizon at its azimuth when it is below.
        let sun_dir =
            crate::sun::world_direction(90.0 - state.zenith_deg, conditions.sun_azimuth_deg)
                .as_vec3();
        let chroma_sky = daylight_chroma(sky_cct_k(eps));
        let chroma_sun = daylight_chroma(sun_cct_k(conditions.sun_elevation_deg));
        let omega = super::sunlight::disc_solid_angle_sr(super::sunlight::angular_radius_rad(
            conditions.earth_sun_distance_au,
        ));
        let sun_l = state.dni_lux / omega;
        let sun = SunLight::new(
            conditions.sun_direction,
            conditions.earth_sun_distance_au,
            chroma_sun.map(|c| c * sun_l),
        );
        Ok(PerezSky {
            state,
            params,
            scale,
            sun_dir,
            sky_rgb_per_cdm2: chroma_sky.map(|c| c as f32),
            sun,
            source: measured.source.clone(),
        })
    }

    /// The derived sky state.
    pub fn state(&self) -> &PerezState {
        &self.state
    }

    /// The shape parameters a…e in use.
    pub fn shape(&self) -> [f64; 5] {
        self.params
    }

    /// Sky luminance toward `direction`, cd/m².
    pub fn luminance_cdm2(&self, direction: Vec3) -> f64 {
        if self.scale == 0.0 {
            return 0.0;
        }
        let d = direction.normalize_or(Vec3::Y);
        let cos_gamma = f64::from(d.dot(self.sun_dir)).clamp(-1.0, 1.0);
        self.scale * relative_luminance(&self.params, f64::from(d.y), cos_gamma.acos()).max(0.0)
    }
}

impl SkyModel for PerezSky {
    fn name(&self) -> &'static str {
        "perez"
    }

    fn radiance(&self, direction: Vec3) -> [f32; 3] {
        let l = self.luminance_cdm2(direction) as f32;
        self.sky_rgb_per_cdm2.map(|c| c * l)
    }

    fn sun(&self) -> SunLight {
        self.sun
    }

    fn describe(&self, m: &mut Metadata) {
        let s = &self.state;
        m.text("model", "perez")
            .text(
                "model_reference",
                "Perez, Seals & Michalsky 1993 all-weather sky (Table 1 as in Radiance gendaylit.c); Perez et al. 1990 luminous efficacy",
            )
            .text("measured_source", self.source.clone())
            .number("perez_clearness", s.clearness)
            .number("perez_brightness", s.brightness)
            .number("perez_zenith_deg", s.zenith_deg)
            .number("perez_bin", clearness_bin(s.clearness) as f64 + 1.0)
            .number("dni_wm2", s.dni_wm2)
            .number("dhi_wm2", s.dhi_wm2)
            .number("dni_lux", s.dni_lux)
            .number("dhi_lux", s.dhi_lux)
            .number("diffuse_efficacy_lm_per_w", s.diffuse_efficacy)
            .number("direct_efficacy_lm_per_w", s.direct_efficacy)
            .number("sky_cct_k", sky_cct_k(s.clearness))
            .text("perez_clamped", if s.clamped { "yes" } else { "no" });
        if s.dni_dropped {
            m.text(
                "perez_note",
                "sun at or below the horizon: the measured direct beam was dropped",
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bins_follow_the_published_edges() {
        assert_eq!(clearness_bin(1.0), 0);
        assert_eq!(clearness_bin(1.0649), 0);
        assert_eq!(clearness_bin(1.065), 1);
        assert_eq!(clearness_bin(1.23), 2);
        assert_eq!(clearness_bin(1.5), 3);
        assert_eq!(clearness_bin(1.95), 4);
        assert_eq!(clearness_bin(2.8), 5);
        assert_eq!(clearness_bin(4.5), 6);
        assert_eq!(clearness_bin(6.2), 7);
        assert_eq!(clearness_bin(11.0), 7);
    }

    #[test]
    fn integral_is_converged() {
        let z = 40f64.to_radians();
        let p = shape_parameters(4.0, 0.2, z);
        // Uniform sky: ∫ cos ζ dΩ = π exactly.
        let uniform = horizontal_integral(&[0.0, 0.0, 0.0, 0.0, 0.0], z);
        assert!(
            (uniform / std::f64::consts::PI - 1.0).abs() < 1e-9,
            "{uniform}"
        );
        assert!(horizontal_integral(&p, z) > 0.0);
    }
}
