//! The Hosek–Wilkie analytic sky (L. Hosek & A. Wilkie, "An Analytic Model for Full Spectral
//! Sky-Dome Radiance", SIGGRAPH 2012) with its solar disc ("Adding a Solar Radiance Function to
//! the Hosek Skylight Model", IEEE CG&A 2013), coefficient set 1.4a (`data/hosek_wilkie_1.4a.json`,
//! BSD licence in `data/README.md` and `LICENSE-THIRD-PARTY.md`).
//!
//! Sky radiance is an extended Perez function times a mean radiance `L_M`:
//! `F = (1 + A·e^{B/(cos θ + 0.01)}) · (C + D·e^{Eγ} + F·cos²γ + G·χ(H, γ) + I·√cos θ)`,
//! `χ(g, α) = (1 + cos²α) / (1 + g² − 2g cos α)^{3/2}`, θ the view's zenith angle, γ its angle to
//! the sun. The nine coefficients (stored A, B, C, D, E, F, G, **I, H**) and `L_M` are quintic
//! Bézier curves in `x = (h/(π/2))^{1/3}` of the solar elevation h, interpolated linearly in
//! turbidity (integers 1…10) and ground albedo (fits at 0 and 1). They are cooked once per
//! [`SkyConditions`]. The elevation terms are computed once per panorama row
//! ([`SkyModel::radiance_row`]); a pixel then costs one `acos` and, per channel, one `exp`, a
//! square root and a division, with inlined kernels ([`super::fastmath`]) so the row vectorises.
//!
//! - [`HosekVariant::Rgb`] (`hosek`): the authors' separate linear-sRGB fit; R, G, B = 683 × its
//!   radiance, so Y is in cd/m².
//! - [`HosekVariant::Spectral`] (`hosek-spectral`): the 11-band fit (320…720 nm), interpolated
//!   linearly between band centres onto Velum's 10 nm bins exactly as the authors' code does
//!   (fading to zero between 720 and 760 nm), then integrated with the CIE 1931 matching
//!   functions. Because the interpolation is linear in the bands, it is folded into one 11×3
//!   matrix per model, so a pixel costs 10 Perez evaluations (the 320 nm band never reaches
//!   Velum's first bin) and a 10×3 product.
//!
//! The sun is the 2013 solar radiance function: spectral radiance from the piecewise cubic tables
//! (per turbidity and band) and the fifth-order limb-darkening polynomial `P(μ)` (P(1) = 1).
//! The authors' code multiplies the two, treating the table as the disc *centre*; but then the
//! disc delivers only the polynomial's mean `∫₀¹ P(μ) 2μ dμ = Σ 2cᵢ/(i+2)` ≈ 0.8 of the table's
//! radiance, and at turbidity 1 (no aerosol) the direct normal illuminance comes out 22 % below
//! Beer–Lambert through the Rayleigh and ozone columns (91 vs 118 klx, sun overhead), while the
//! table itself is within 4 % of it (114 klx) (`tests/sky_analytic.rs`). Velum therefore reads the table as the disc-**mean** radiance of
//! [`SunLight`] (so the disc delivers it) and the polynomial as the profile about that mean: the
//! centre is the table ÷ the mean of `P`. The fit stops at 720 nm; bins above carry no sun
//! (< 0.05 % of Y). The fit's
//! disc is 0.51° wide; Velum keeps the radiance and takes the disc's size from the Earth–Sun
//! distance. The linear limb law drawn by the renderer gets the same centre-to-mean ratio.
//! The sky radiance scales as 1/r² with the Earth–Sun distance (the fit is for 1 AU); the disc's
//! radiance does not (its solid angle does).
//!
//! Validity (refused outside, never extrapolated): solar elevation 0…90°, turbidity 1…10, ground
//! albedo 0…1, sea-level observer (the altitude is not a parameter of the fit and is ignored),
//! upper hemisphere. Twilight belongs to the physical model.

use std::f64::consts::{FRAC_PI_2, PI};
use std::sync::LazyLock;

use glam::Vec3;
use serde::Deserialize;

use super::fastmath;
use super::spectrum::{self, BINS, Spectrum, TABLES};
use super::sunlight::LimbDarkening;
use super::{SkyConditions, SkyError, SkyModel, SunLight};
use crate::color::{KM_LM_PER_W, XYZ_TO_REC709, luminance};
use crate::io::metadata::Metadata;

/// Number of spectral bands of the fit.
pub const SPECTRAL_BANDS: usize = 11;
/// Centre wavelength of band `k`, nm (320, 360, …, 720).
pub fn band_centre_nm(k: usize) -> f64 {
    320.0 + 40.0 * k as f64
}

/// First band with any weight on Velum's bins (360 nm; the 320 nm band only reaches below).
const FIRST_USED_BAND: usize = 1;

/// Which of the fits.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HosekVariant {
    /// The linear-sRGB fit (`hosek`).
    Rgb,
    /// The 11-band spectral fit through the CIE matching functions (`hosek-spectral`).
    Spectral,
}

/// The coefficient tables, parsed once from the shipped JSON.
struct HosekData {
    rgb: [Vec<f64>; 3],
    rgb_radiance: [Vec<f64>; 3],
    spectral: [Vec<f64>; SPECTRAL_BANDS],
    spectral_radiance: [Vec<f64>; SPECTRAL_BANDS],
    solar: [Vec<f64>; SPECTRAL_BANDS],
    limb: [[f64; 6]; SPECTRAL_BANDS],
}

#[derive(Deserialize)]
struct HosekJson {
    version: String,
    arrays: std::collections::HashMap<String, Vec<f64>>,
}

static DATA: LazyLock<HosekData> = LazyLock::new(|| {
    let json: HosekJson = serde_json::from_str(include_str!("data/hosek_wilkie_1.4a.json"))
        .expect("shipped Hosek–Wilkie JSON parses");
    assert_eq!(json.version, "1.4a", "Hosek–Wilkie data version");
    let take = |name: String, len: usize| -> Vec<f64> {
        let v = json
            .arrays
            .get(&name)
            .unwrap_or_else(|| panic!("Hosek–Wilkie array {name} missing"))
            .clone();
        assert_eq!(v.len(), len, "Hosek–Wilkie array {name} length");
        v
    };
    let band = |k: usize| band_centre_nm(k) as u32;
    HosekData {
        rgb: std::array::from_fn(|c| take(format!("datasetRGB{}", c + 1), 1080)),
        rgb_radiance: std::array::from_fn(|c| take(format!("datasetRGBRad{}", c + 1), 120)),
        spectral: std::array::from_fn(|k| take(format!("dataset{}", band(k)), 1080)),
        spectral_radiance: std::array::from_fn(|k| take(format!("datasetRad{}", band(k)), 120)),
        solar: std::array::from_fn(|k| take(format!("solarDataset{}", band(k)), 1800)),
        limb: std::array::from_fn(|k| {
            let v = take(format!("limbDarkeningDataset{}", band(k)), 6);
            std::array::from_fn(|i| v[i])
        }),
    }
});

/// Quintic Bernstein polynomial with control points `ctrl(k)` at `x`.
fn bezier(x: f64, ctrl: impl Fn(usize) -> f64) -> f64 {
    const BINOMIAL: [f64; 6] = [1.0, 5.0, 10.0, 10.0, 5.0, 1.0];
    (0..6)
        .map(|k| BINOMIAL[k] * (1.0 - x).powi(5 - k as i32) * x.powi(k as i32) * ctrl(k))
        .sum()
}

/// Cooks `N` values per Bézier control point of `dataset` (N = 9 for the Perez coefficients,
/// 1 for the mean radiance) at the given state: Bézier in elevation, then linear in turbidity
/// and albedo, as in the paper's reference implementation.
fn cook<const N: usize>(
    dataset: &[f64],
    turbidity: f64,
    albedo: f64,
    elevation_rad: f64,
) -> [f64; N] {
    let x = (elevation_rad.clamp(0.0, FRAC_PI_2) / FRAC_PI_2).cbrt();
    let t_low = (turbidity.floor() as usize).clamp(1, 10);
    let t_frac = turbidity - t_low as f64;
    let stride = 6 * N;
    let mut out = [0.0; N];
    for (a_index, a_weight) in [(0usize, 1.0 - albedo), (1, albedo)] {
        for (t, t_weight) in [(t_low, 1.0 - t_frac), (t_low + 1, t_frac)] {
            if t_weight == 0.0 || a_weight == 0.0 || t > 10 {
                continue;
            }
            let base = a_index * 10 * stride + (t - 1) * stride;
            for (i, slot) in out.iter_mut().enumerate() {
                *slot += a_weight * t_weight * bezier(x, |k| dataset[base + k * N + i]);
            }
        }
    }
    out
}

/// One channel's cooked state, f32 for the pixel loop.
#[derive(Debug, Clone, Copy, Default)]
struct Channel {
    a: f32,
    b: f32,
    c: f32,
    d: f32,
    e: f32,
    f: f32,
    g: f32,
    i: f32,
    /// 1 + H² of the anisotropy H.
    one_plus_h2: f32,
    /// 2H.
    two_h: f32,
    /// Mean radiance `L_M` times any output scale.
    scale: f32,
}

impl Channel {
    fn cooked(sky: &[f64], radiance: &[f64], state: &State, scale: f64) -> Channel {
        let p: [f64; 9] = cook(sky, state.turbidity, state.albedo, state.elevation_rad);
        let [lm]: [f64; 1] = cook(radiance, state.turbidity, state.albedo, state.elevation_rad);
        // Storage order A, B, C, D, E, F, G, I, H.
        let h = p[8];
        Channel {
            a: p[0] as f32,
            b: p[1] as f32,
            c: p[2] as f32,
            d: p[3] as f32,
            e: p[4] as f32,
            f: p[5] as f32,
            g: p[6] as f32,
            i: p[7] as f32,
            one_plus_h2: (1.0 + h * h) as f32,
            two_h: (2.0 * h) as f32,
            scale: (lm * scale) as f32,
        }
    }

    /// The terms of one elevation: `(1 + A·e^{B/(cos θ + 0.01)}) · L_M · scale` and
    /// `C + I·√cos θ`.
    #[inline(always)]
    fn row(&self, cos_theta: f32) -> RowTerms {
        let cos_theta = cos_theta.max(0.0);
        RowTerms {
            zenith: (1.0 + self.a * fastmath::exp(self.b / (cos_theta + 0.01))) * self.scale,
            constant: self.c + self.i * cos_theta.sqrt(),
        }
    }

    /// `F(θ, γ) · L_M · scale` from the row's terms and the angle to the sun.
    #[inline(always)]
    fn eval(&self, row: &RowTerms, v: &Gamma) -> f32 {
        let q = (self.one_plus_h2 - self.two_h * v.cos_gamma).max(1e-6);
        let mie = v.one_plus_cos2 / (q * q.sqrt());
        let rest = row.constant
            + self.d * fastmath::exp(self.e * v.gamma)
            + self.f * v.cos2_gamma
            + self.g * mie;
        row.zenith * rest
    }
}

/// A channel's terms that depend on the view's elevation only.
#[derive(Debug, Clone, Copy, Default)]
struct RowTerms {
    zenith: f32,
    constant: f32,
}

/// Per-direction quantities of the angle γ to the sun, shared by every channel.
struct Gamma {
    cos_gamma: f32,
    cos2_gamma: f32,
    one_plus_cos2: f32,
    gamma: f32,
}

impl Gamma {
    #[inline(always)]
    fn new(cos_gamma: f32) -> Gamma {
        let cos_gamma = cos_gamma.clamp(-1.0, 1.0);
        let cos2_gamma = cos_gamma * cos_gamma;
        Gamma {
            cos_gamma,
            cos2_gamma,
            one_plus_cos2: 1.0 + cos2_gamma,
            gamma: fastmath::acos(cos_gamma),
        }
    }
}

/// The validated state the fit is evaluated at.
#[derive(Debug, Clone, Copy)]
struct State {
    elevation_rad: f64,
    turbidity: f64,
    albedo: f64,
}

/// How the cooked channels become linear Rec.709 (Y in cd/m²).
// One per model, never in a collection: boxing the larger variant would only add a pointer chase
// to the pixel loop.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
enum Channels {
    /// R, G, B directly (683 and 1/r² folded into `scale`).
    Rgb([Channel; 3]),
    /// 11 bands and the band → RGB matrix (CMFs, 683, bin width, XYZ→Rec.709, 1/r² folded in).
    /// Band 0 (320 nm) never reaches Velum's first bin (360–370 nm) and is skipped.
    Spectral {
        bands: [Channel; SPECTRAL_BANDS],
        to_rgb: [[f32; 3]; SPECTRAL_BANDS],
    },
}

/// The Hosek–Wilkie sky for one set of conditions.
#[derive(Debug, Clone)]
pub struct HosekWilkie {
    variant: HosekVariant,
    state: State,
    sun_direction: Vec3,
    sun_azimuth_deg: f64,
    channels: Channels,
    sun: SunLight,
    sun_centre_luminance_cdm2: f64,
}

const MODEL_RGB: &str = "hosek";
const MODEL_SPECTRAL: &str = "hosek-spectral";

impl HosekWilkie {
    /// Cooks the model for `conditions`; refuses what the fit does not cover.
    pub fn new(conditions: &SkyConditions, variant: HosekVariant) -> Result<HosekWilkie, SkyError> {
        let model = match variant {
            HosekVariant::Rgb => MODEL_RGB,
            HosekVariant::Spectral => MODEL_SPECTRAL,
        };
        let state = validate(conditions, model)?;
        let distance = conditions.earth_sun_distance_au;
        let sky_scale = 1.0 / (distance * distance);
        let data = &*DATA;
        let channels = match variant {
            HosekVariant::Rgb => Channels::Rgb(std::array::from_fn(|c| {
                Channel::cooked(
                    &data.rgb[c],
                    &data.rgb_radiance[c],
                    &state,
                    KM_LM_PER_W * sky_scale,
                )
            })),
            HosekVariant::Spectral => {
                let bands = std::array::from_fn(|k| {
                    Channel::cooked(
                        &data.spectral[k],
                        &data.spectral_radiance[k],
                        &state,
                        sky_scale,
                    )
                });
                let matrix = band_to_rgb_matrix();
                debug_assert!(matrix[0].iter().all(|v| *v == 0.0));
                let to_rgb = matrix.map(|row| row.map(|v| v as f32));
                Channels::Spectral { bands, to_rgb }
            }
        };
        let (centre, mean) = solar_disc_spectra(state.turbidity, state.elevation_rad);
        let mean_rgb = spectrum::spectrum_to_rec709(&mean);
        let centre_y = spectrum::spectrum_to_xyz(&centre)[1];
        let mean_y = spectrum::spectrum_to_xyz(&mean)[1];
        let sun_direction = conditions.sun_direction.normalize_or(Vec3::Y);
        let mut sun = SunLight::new(sun_direction, distance, mean_rgb);
        if centre_y > 0.0 && mean_y > 0.0 {
            // Linear law 1 − u(1 − μ) has mean/centre = 1 − u/3: match the fit's ratio.
            sun.limb = LimbDarkening {
                u: (3.0 * (1.0 - mean_y / centre_y)).clamp(0.0, 1.0),
            };
        }
        Ok(HosekWilkie {
            variant,
            state,
            sun_direction,
            sun_azimuth_deg: conditions.sun_azimuth_deg,
            channels,
            sun,
            sun_centre_luminance_cdm2: centre_y,
        })
    }

    /// Luminance at the centre of the solar disc, cd/m² (the 2013 table ÷ its limb law's mean).
    pub fn sun_centre_luminance_cdm2(&self) -> f64 {
        self.sun_centre_luminance_cdm2
    }

    /// Which fit this is.
    pub fn variant(&self) -> HosekVariant {
        self.variant
    }

    /// Every channel's elevation terms for a view with `cos θ = cos_theta`.
    #[inline(always)]
    fn rows(&self, cos_theta: f32) -> [RowTerms; SPECTRAL_BANDS] {
        let mut rows = [RowTerms::default(); SPECTRAL_BANDS];
        match &self.channels {
            Channels::Rgb(ch) => {
                for k in 0..3 {
                    rows[k] = ch[k].row(cos_theta);
                }
            }
            Channels::Spectral { bands, .. } => {
                for k in FIRST_USED_BAND..SPECTRAL_BANDS {
                    rows[k] = bands[k].row(cos_theta);
                }
            }
        }
        rows
    }

    /// Linear Rec.709 radiance from the row terms and `cos γ`.
    #[inline(always)]
    fn pixel(&self, rows: &[RowTerms; SPECTRAL_BANDS], cos_gamma: f32) -> [f32; 3] {
        match &self.channels {
            Channels::Rgb(ch) => rgb_pixel(ch, rows, cos_gamma),
            Channels::Spectral { bands, to_rgb } => spectral_pixel(bands, to_rgb, rows, cos_gamma),
        }
    }
}

/// Non-negative and finite.
#[inline(always)]
fn clean(rgb: [f32; 3]) -> [f32; 3] {
    rgb.map(|c| if c.is_finite() { c.max(0.0) } else { 0.0 })
}

#[inline(always)]
fn rgb_pixel(ch: &[Channel; 3], rows: &[RowTerms; SPECTRAL_BANDS], cos_gamma: f32) -> [f32; 3] {
    let v = Gamma::new(cos_gamma);
    clean([
        ch[0].eval(&rows[0], &v),
        ch[1].eval(&rows[1], &v),
        ch[2].eval(&rows[2], &v),
    ])
}

#[inline(always)]
fn spectral_pixel(
    bands: &[Channel; SPECTRAL_BANDS],
    to_rgb: &[[f32; 3]; SPECTRAL_BANDS],
    rows: &[RowTerms; SPECTRAL_BANDS],
    cos_gamma: f32,
) -> [f32; 3] {
    let v = Gamma::new(cos_gamma);
    let mut rgb = [0.0f32; 3];
    for k in FIRST_USED_BAND..SPECTRAL_BANDS {
        let l = bands[k].eval(&rows[k], &v);
        let m = &to_rgb[k];
        rgb[0] += l * m[0];
        rgb[1] += l * m[1];
        rgb[2] += l * m[2];
    }
    clean(rgb)
}

/// Checks `conditions` against the range of the fit (sun elevation 0–90°, turbidity 1–10,
/// albedo 0–1, Earth–Sun distance 0.9–1.1 AU), naming `model` in the error. The models that take
/// their level or their sun from this fit (Preetham, CIE) check with it first.
pub fn validate_conditions(
    conditions: &SkyConditions,
    model: &'static str,
) -> Result<(), SkyError> {
    validate(conditions, model).map(|_| ())
}

fn validate(conditions: &SkyConditions, model: &'static str) -> Result<State, SkyError> {
    let distance = conditions.earth_sun_distance_au;
    if !(distance.is_finite() && (0.9..=1.1).contains(&distance)) {
        return Err(SkyError::OutOfRange {
            model,
            parameter: "earth_sun_distance_au",
            value: distance,
            range: "[0.9, 1.1]",
            advice: "",
        });
    }
    let h = conditions.sun_elevation_deg;
    if !(h.is_finite() && (0.0..=90.0).contains(&h)) {
        return Err(SkyError::OutOfRange {
            model,
            parameter: "sun_elevation_deg",
            value: h,
            range: "[0, 90]",
            advice: " (no twilight in this model: use the physical model below the horizon)",
        });
    }
    let t = conditions.turbidity;
    if !(t.is_finite() && (1.0..=10.0).contains(&t)) {
        return Err(SkyError::OutOfRange {
            model,
            parameter: "turbidity",
            value: t,
            range: "[1, 10]",
            advice: "",
        });
    }
    let a = conditions.ground_albedo;
    if !(a.is_finite() && (0.0..=1.0).contains(&a)) {
        return Err(SkyError::OutOfRange {
            model,
            parameter: "ground_albedo",
            value: a,
            range: "[0, 1]",
            advice: "",
        });
    }
    Ok(State {
        elevation_rad: h.to_radians(),
        turbidity: t,
        albedo: a,
    })
}

/// Weight of band `k` at wavelength `nm` in the authors' interpolation: linear between band
/// centres, and beyond 720 nm a fade to zero at 760 nm.
fn band_weight(k: usize, nm: f64) -> f64 {
    let pos = (nm - 320.0) / 40.0;
    let low = pos.floor();
    if low < 0.0 || low >= SPECTRAL_BANDS as f64 {
        return 0.0;
    }
    let low = low as usize;
    let frac = pos - low as f64;
    if k == low {
        1.0 - frac
    } else if k == low + 1 {
        frac
    } else {
        0.0
    }
}

/// Matrix taking the 11 band radiances (W·m⁻²·sr⁻¹·nm⁻¹) to linear Rec.709 with Y in cd/m².
/// The bands' knots fall on bin edges, so the centre value is the bin's exact mean.
fn band_to_rgb_matrix() -> [[f64; 3]; SPECTRAL_BANDS] {
    let cmf = &TABLES.cmf;
    std::array::from_fn(|k| {
        let mut xyz = [0.0; 3];
        for (i, bin) in cmf.iter().enumerate() {
            let w = band_weight(k, spectrum::bin_centre_nm(i));
            for c in 0..3 {
                xyz[c] += w * bin[c] * KM_LM_PER_W * spectrum::BIN_NM;
            }
        }
        crate::color::mul3(&XYZ_TO_REC709, xyz)
    })
}

/// Disc-centre radiance of the 2013 fit for turbidity index `t` (0…9), band `k`, elevation.
fn solar_piece(t: usize, k: usize, elevation_rad: f64) -> f64 {
    const PIECES: usize = 45;
    let data = &DATA.solar[k];
    let pos = (((2.0 * elevation_rad / PI).cbrt() * PIECES as f64) as usize).min(PIECES - 1);
    let start = (pos as f64 / PIECES as f64).powi(3) * FRAC_PI_2;
    let c = &data[4 * PIECES * t + 4 * pos..4 * PIECES * t + 4 * pos + 4];
    let x = elevation_rad - start;
    ((c[0] * x + c[1]) * x + c[2]) * x + c[3]
}

/// Disc-centre spectral radiance at `nm` (320…720) and the disc mean of its limb darkening.
fn solar_at(turbidity: f64, elevation_rad: f64, nm: f64) -> (f64, f64) {
    let mut t_low = turbidity as usize - 1;
    let mut t_frac = turbidity - (t_low + 1) as f64;
    if t_low >= 9 {
        t_low = 8;
        t_frac = 1.0;
    }
    let pos = (nm - 320.0) / 40.0;
    let mut wl_low = pos.floor() as usize;
    let mut wl_frac = pos - wl_low as f64;
    if wl_low >= 10 {
        wl_low = 9;
        wl_frac = 1.0;
    }
    let at = |t: usize| {
        (1.0 - wl_frac) * solar_piece(t, wl_low, elevation_rad)
            + wl_frac * solar_piece(t, wl_low + 1, elevation_rad)
    };
    let centre = (1.0 - t_frac) * at(t_low) + t_frac * at(t_low + 1);
    let limb = &DATA.limb;
    let mean_limb: f64 = (0..6)
        .map(|i| {
            let c = (1.0 - wl_frac) * limb[wl_low][i] + wl_frac * limb[wl_low + 1][i];
            2.0 * c / (i as f64 + 2.0)
        })
        .sum();
    (centre.max(0.0), mean_limb.max(0.0))
}

/// Disc-centre and disc-mean spectral radiance of the sun on Velum's bins. The fitted value is
/// read as the disc **mean** (module doc), so the centre is it divided by the limb law's mean.
fn solar_disc_spectra(turbidity: f64, elevation_rad: f64) -> (Spectrum, Spectrum) {
    let mut centre = [0.0; BINS];
    let mut mean = [0.0; BINS];
    for i in 0..BINS {
        let nm = spectrum::bin_centre_nm(i);
        if nm <= 720.0 {
            let (fit, limb_mean) = solar_at(turbidity, elevation_rad, nm);
            mean[i] = fit;
            centre[i] = if limb_mean > 0.0 {
                fit / limb_mean
            } else {
                fit
            };
        }
    }
    (centre, mean)
}

impl SkyModel for HosekWilkie {
    fn name(&self) -> &'static str {
        match self.variant {
            HosekVariant::Rgb => MODEL_RGB,
            HosekVariant::Spectral => MODEL_SPECTRAL,
        }
    }

    #[inline]
    fn radiance(&self, direction: Vec3) -> [f32; 3] {
        let rows = self.rows(direction.y);
        self.pixel(&rows, direction.dot(self.sun_direction))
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
        // cos γ = d·s with d = (cos h sin A, sin h, −cos h cos A).
        let s = self.sun_direction;
        let (kx, kz, k0) = (cos_h * s.x, -cos_h * s.z, sin_h * s.y);
        // One loop per variant, so that each vectorises.
        match &self.channels {
            Channels::Rgb(ch) => {
                for ((o, sa), ca) in out.iter_mut().zip(sin_az).zip(cos_az) {
                    *o = rgb_pixel(ch, &rows, kx * sa + kz * ca + k0);
                }
            }
            Channels::Spectral { bands, to_rgb } => {
                // Band-outer over chunks of the row, so the pixel loop (not the 10-band loop)
                // is the inner one and vectorises; same operations in the same order as
                // `spectral_pixel`.
                const CHUNK: usize = 256;
                let chunks = out
                    .chunks_mut(CHUNK)
                    .zip(sin_az.chunks(CHUNK))
                    .zip(cos_az.chunks(CHUNK));
                for ((o, sa), ca) in chunks {
                    let n = o.len();
                    let mut gammas = [0.0f32; CHUNK];
                    for i in 0..n {
                        gammas[i] = kx * sa[i] + kz * ca[i] + k0;
                    }
                    let mut acc = [[0.0f32; 3]; CHUNK];
                    for k in FIRST_USED_BAND..SPECTRAL_BANDS {
                        let (band, row, m) = (&bands[k], &rows[k], &to_rgb[k]);
                        for i in 0..n {
                            let l = band.eval(row, &Gamma::new(gammas[i]));
                            acc[i][0] += l * m[0];
                            acc[i][1] += l * m[1];
                            acc[i][2] += l * m[2];
                        }
                    }
                    for i in 0..n {
                        o[i] = clean(acc[i]);
                    }
                }
            }
        }
    }

    fn sun(&self) -> SunLight {
        self.sun
    }

    fn describe(&self, metadata: &mut Metadata) {
        metadata
            .text("model", self.name())
            .text(
                "model_reference",
                "Hosek & Wilkie 2012, solar disc 2013, data 1.4a",
            )
            .number("turbidity", self.state.turbidity)
            .number("ground_albedo", self.state.albedo)
            .number("sun_elevation_deg", self.state.elevation_rad.to_degrees())
            .number("sun_azimuth_deg", self.sun_azimuth_deg)
            .number("sun_centre_luminance_cdm2", self.sun_centre_luminance_cdm2)
            .number(
                "sun_luminance_cdm2",
                f64::from(luminance(self.sun.radiance_rgb.map(|c| c as f32))),
            );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn data_tables_have_the_documented_shape() {
        let d = &*DATA;
        // Limb darkening is normalised to 1 at the disc centre (μ = 1) in every band.
        for k in 0..SPECTRAL_BANDS {
            let p1: f64 = d.limb[k].iter().sum();
            assert!((p1 - 1.0).abs() < 2e-3, "band {k}: P(1) = {p1}");
        }
    }

    #[test]
    fn band_weights_partition_unity_inside_the_fit() {
        for nm in [365.0, 400.0, 555.0, 719.0] {
            let s: f64 = (0..SPECTRAL_BANDS).map(|k| band_weight(k, nm)).sum();
            assert!((s - 1.0).abs() < 1e-12, "{nm}: {s}");
        }
        assert_eq!(band_weight(10, 760.0), 0.0);
        assert!((band_weight(10, 740.0) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn bezier_reproduces_its_end_points() {
        let ctrl = [2.0, -1.0, 3.0, 0.5, 7.0, 4.0];
        assert!((bezier(0.0, |k| ctrl[k]) - 2.0).abs() < 1e-12);
        assert!((bezier(1.0, |k| ctrl[k]) - 4.0).abs() < 1e-12);
        // Bernstein weights sum to one.
        assert!((bezier(0.37, |_| 1.0) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn integer_turbidity_uses_one_table() {
        // Turbidity 10 has no upper neighbour; 9.999 must approach it continuously.
        let a: [f64; 9] = cook(&DATA.rgb[1], 10.0, 0.5, 0.7);
        let b: [f64; 9] = cook(&DATA.rgb[1], 9.9999, 0.5, 0.7);
        for i in 0..9 {
            assert!((a[i] - b[i]).abs() < 1e-3 * (1.0 + a[i].abs()), "{i}");
        }
    }
}
