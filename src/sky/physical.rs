//! The physical sky (default model): spectral single and multiple scattering in the spherical
//! shell of [`super::atmosphere`], after Hillaire 2020 ("A Scalable and Production Ready Sky and
//! Atmosphere Rendering Technique", EGSR), on the CPU.
//!
//! Why Hillaire rather than Bruneton 2017: its tables are small and quick to rebuild (the whole
//! sky for a new atmosphere costs tens of milliseconds here, which keeps `velum probe` and the
//! studio's time slider interactive), it handles the sun below the horizon, and its
//! multiple-scattering approximation is accurate for the clear and moderately hazy skies Velum
//! targets (the reference path tracer measures how accurate, `tradeoff`).
//!
//! Three tables, as in the paper:
//! 1. **Transmittance** `T(r, μ)` to the top of the atmosphere, 256 × 64, Bruneton's
//!    parameterisation, 64-step optical-depth quadrature (quadratic spacing). Depends on the atmosphere only.
//! 2. **Multiple scattering** `Ψ(r, μₛ)`, 32 × 32: second-order light at each point from 64
//!    directions × 20 steps with isotropic phase (ground bounce included), and all higher
//!    orders as the geometric series `1/(1 − f_ms)`, per unit extraterrestrial solar
//!    irradiance; built in the δ-Eddington-scaled medium (the aerosol's forward peak f, its
//!    phase function's second moment, counted as unscattered, with its own transmittance
//!    table, which also lights the sky's single scattering in the full march; the sun's disc
//!    keeps the true transmittance), so the isotropic term carries only the diffuse part of
//!    the forward aerosol light (BENCHMARKS.md, issue 3). Depends on the atmosphere only.
//! 3. **Sky view**, 192 × 108 over (azimuth from the sun 0…π, elevation 0…90° with a quadratic
//!    spacing that crowds texels at the horizon): the single-scattering ray march (30 steps,
//!    quadratic spacing) plus `Ψ·σₛ`, converted to RGB. Depends on the sun.
//!
//! Tables 1 and 2 hold nothing of the sun or the date: the solar spectrum (1/d² with the
//! Earth–Sun distance) multiplies the radiance at the end of each march. So one pair of tables
//! serves every hour and every day of an atmosphere; [`AtmosphereTables::cached`] keeps the last
//! few, and [`PhysicalSky::new`] takes its tables from there (the studio's time slider and a
//! `velum probe` sequence build them once).
//!
//! Quality mode marches every pixel (40 steps) instead of reading table 3: per panorama row the
//! azimuths from the sun 0…π at the panorama's own spacing (the sky is symmetric about the
//! sun's vertical), with everything that depends on the elevation alone (heights, extinction,
//! transmittance from the observer) computed once per row ([`PhysicalSky::march_row`]; the
//! sky-view table is built the same way). Sky radiance is
//! spectral in 20 bands of 20 nm (380–780 nm) and converted through the CIE 1931 matching
//! functions, so Y is in cd/m². The sun may stand down to −18° (and lower): twilight comes from
//! points high in the atmosphere that still see it.

use std::sync::{Arc, Mutex};

use glam::{Vec3, Vec3A};
use rayon::prelude::*;

use super::atmosphere::{
    Atmosphere, Bands, GROUND_RADIUS_M, MIE_SECOND_MOMENT, NL, TOP_RADIUS_M, mie_phase,
    rayleigh_phase,
};
use super::fastmath::exp;
use super::{SkyConditions, SkyError, SkyModel, SunLight};
use crate::io::metadata::Metadata;

const TRANSMITTANCE_W: usize = 256;
const TRANSMITTANCE_H: usize = 64;
const TRANSMITTANCE_STEPS: usize = 64;
const MS_SIZE: usize = 32;
const MS_DIRECTIONS_SQRT: usize = 8;
const MS_STEPS: usize = 20;
/// Sky-view table size (azimuth from the sun × elevation).
pub const SKY_VIEW_W: usize = 192;
/// Sky-view table height.
pub const SKY_VIEW_H: usize = 108;
const SKY_VIEW_STEPS: usize = 30;
const QUALITY_STEPS: usize = 40;
/// Atmospheres whose tables [`AtmosphereTables::cached`] keeps (about 1.4 MB each).
pub const CACHED_ATMOSPHERES: usize = 8;

/// The process's table cache, most recently used last.
static TABLE_CACHE: Mutex<Vec<Arc<AtmosphereTables>>> = Mutex::new(Vec::new());

/// How the physical sky evaluates each direction.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PhysicalQuality {
    /// Bilinear lookup in the sky-view table (fast).
    #[default]
    Lut,
    /// Ray-march every direction.
    Quality,
}

fn safe_sqrt(x: f32) -> f32 {
    x.max(0.0).sqrt()
}

/// Distance from radius `r` along direction cosine `mu` to the top of the atmosphere.
#[inline]
fn distance_to_top(r: f32, mu: f32) -> f32 {
    let rt = TOP_RADIUS_M as f32;
    (-r * mu + safe_sqrt(r * r * (mu * mu - 1.0) + rt * rt)).max(0.0)
}

/// Distance to the ground, if the ray hits it.
#[inline]
fn distance_to_ground(r: f32, mu: f32) -> Option<f32> {
    let rg = GROUND_RADIUS_M as f32;
    let disc = r * r * (mu * mu - 1.0) + rg * rg;
    if mu < 0.0 && disc >= 0.0 {
        Some((-r * mu - disc.sqrt()).max(0.0))
    } else {
        None
    }
}

/// The tables that depend on the atmosphere only (reused while only the sun moves).
#[derive(Debug)]
pub struct AtmosphereTables {
    /// The medium.
    pub atmosphere: Atmosphere,
    transmittance: Vec<Bands>,
    /// Transmittance of the δ-Eddington-scaled medium ([`delta_scaled`]): the sunlight that
    /// feeds the sky's in-scattering, the aerosol's forward peak counted as unscattered.
    scattering_transmittance: Vec<Bands>,
    multiple_scattering: Vec<Bands>,
}

/// The medium with the aerosol's forward peak f treated as unscattered (δ-Eddington, Joseph,
/// Wiscombe & Weinman 1976): σ_s' = (1 − f) σ_s, σ_t' = σ_t − f σ_s; the remaining scattering is
/// what Hillaire's isotropic multiple-scattering term can carry. f is the phase function's
/// second Legendre moment ([`MIE_SECOND_MOMENT`]; g² for Henyey–Greenstein).
fn delta_scaled(atmosphere: &Atmosphere) -> Atmosphere {
    let mut scaled = atmosphere.clone();
    let f = MIE_SECOND_MOMENT as f32;
    for k in 0..NL {
        scaled.mie_extinction[k] -= f * scaled.mie_scattering[k];
        scaled.mie_scattering[k] *= 1.0 - f;
    }
    scaled
}

/// The transmittance table of `atm`.
fn transmittance_table(atm: &Atmosphere) -> Vec<Bands> {
    (0..TRANSMITTANCE_W * TRANSMITTANCE_H)
        .into_par_iter()
        .map(|n| {
            let (i, j) = (n % TRANSMITTANCE_W, n / TRANSMITTANCE_W);
            let x_mu = i as f32 / (TRANSMITTANCE_W - 1) as f32;
            let x_r = j as f32 / (TRANSMITTANCE_H - 1) as f32;
            let (r, mu) = transmittance_uv_to_r_mu(x_mu, x_r);
            transmittance_to_top(atm, r, mu)
        })
        .collect()
}

impl AtmosphereTables {
    /// Builds the transmittance and multiple-scattering tables.
    pub fn new(atmosphere: Atmosphere) -> AtmosphereTables {
        // The multiple-scattering table is built in the δ-scaled medium throughout (its rays'
        // extinction and scattering, the sunlight and the ground's light reaching them).
        let scaled = delta_scaled(&atmosphere);
        let mut diffuse = AtmosphereTables {
            transmittance: transmittance_table(&scaled),
            atmosphere: scaled,
            scattering_transmittance: Vec::new(),
            multiple_scattering: Vec::new(),
        };
        diffuse.multiple_scattering = (0..MS_SIZE)
            .into_par_iter()
            .flat_map_iter(|j| diffuse.multiple_scattering_row(ms_radius(j)))
            .collect();
        AtmosphereTables {
            transmittance: transmittance_table(&atmosphere),
            atmosphere,
            scattering_transmittance: diffuse.transmittance,
            multiple_scattering: diffuse.multiple_scattering,
        }
    }

    /// The tables of `atmosphere` from the process's cache, built (and kept, evicting the least
    /// recently used of [`CACHED_ATMOSPHERES`]) on a miss. Equal atmospheres give the same
    /// tables, so the result is the one [`Self::new`] would build, bit for bit.
    pub fn cached(atmosphere: Atmosphere) -> Arc<AtmosphereTables> {
        let lock = || TABLE_CACHE.lock().unwrap_or_else(|e| e.into_inner());
        {
            let mut cache = lock();
            if let Some(i) = cache.iter().position(|t| t.atmosphere == atmosphere) {
                let tables = cache.remove(i);
                cache.push(Arc::clone(&tables));
                return tables;
            }
        }
        // Built outside the lock: a miss must not stall other threads' hits.
        let tables = Arc::new(AtmosphereTables::new(atmosphere));
        let mut cache = lock();
        if let Some(i) = cache.iter().position(|t| t.atmosphere == tables.atmosphere) {
            cache.remove(i);
        }
        cache.push(Arc::clone(&tables));
        if cache.len() > CACHED_ATMOSPHERES {
            cache.remove(0);
        }
        tables
    }

    /// Transmittance from radius `r` towards direction cosine `mu` to space, 0 if the planet is in
    /// the way; softened over the solar disc's angular radius at the planet's limb.
    #[inline(always)]
    pub fn sun_transmittance(&self, r: f32, mu_s: f32) -> Bands {
        let rg = GROUND_RADIUS_M as f32;
        let horizon = -safe_sqrt(1.0 - (rg / r).powi(2));
        let half = 0.004_65f32; // solar angular radius, rad ≈ its sine
        let visible = ((mu_s - horizon + half) / (2.0 * half)).clamp(0.0, 1.0);
        if visible <= 0.0 {
            return [0.0; NL];
        }
        let visible = visible * visible * (3.0 - 2.0 * visible);
        let t = self.transmittance_lookup(r, mu_s.max(horizon + 1e-4));
        t.map(|v| v * visible)
    }

    /// Prepares the lookups of a ray-march step at radius `a` for sun cosines in
    /// `mu_lo..=mu_hi` (every direction of a row): both tables' rows at that radius are
    /// interpolated once, into `rows`, over the columns those cosines read; each direction's
    /// lookup is then linear in μₛ ([`StepRows::sun_transmittance`], [`StepRows::multiple_scattering`]).
    fn step_rows(&self, a: &AtRadius, mu_lo: f32, mu_hi: f32, multiple: bool, rows: &mut StepRows) {
        let (xa, xb) = (a.transmittance_x(mu_lo), a.transmittance_x(mu_hi));
        rows.t_x = (xa.min(xb), xa.max(xb));
        rows.ms_x = (ms_x(mu_lo), ms_x(mu_hi));
        let blend = |table: &[Bands],
                     w: usize,
                     h: usize,
                     y: f32,
                     (x0, x1): (f32, f32),
                     out: &mut [Bands]| {
            let y = y.clamp(0.0, (h - 1) as f32);
            let y0 = y.floor() as usize;
            let y1 = (y0 + 1).min(h - 1);
            let fy = y - y0 as f32;
            let (c0, c1) = (x0 as usize, (x1 as usize + 1).min(w - 1));
            let (top, bottom) = (&table[y0 * w..y0 * w + w], &table[y1 * w..y1 * w + w]);
            for ((o, a), b) in out[c0..=c1]
                .iter_mut()
                .zip(&top[c0..=c1])
                .zip(&bottom[c0..=c1])
            {
                *o = std::array::from_fn(|k| a[k] * (1.0 - fy) + b[k] * fy);
            }
        };
        // With the multiple-scattering term the sunlight that feeds single scattering is that of
        // the δ-scaled medium: light scattered into the aerosol's forward peak still comes
        // from the sun (the isotropic Ψ no longer carries it); single scattering alone keeps
        // the true transmittance.
        let sunlight = if multiple {
            &self.scattering_transmittance
        } else {
            &self.transmittance
        };
        blend(
            sunlight,
            TRANSMITTANCE_W,
            TRANSMITTANCE_H,
            a.transmittance_y,
            rows.t_x,
            &mut rows.transmittance,
        );
        blend(
            &self.multiple_scattering,
            MS_SIZE,
            MS_SIZE,
            a.ms_y,
            rows.ms_x,
            &mut rows.multiple_scattering,
        );
        rows.at = *a;
    }

    #[inline]
    fn transmittance_lookup(&self, r: f32, mu: f32) -> Bands {
        let (x_mu, x_r) = transmittance_r_mu_to_uv(r, mu);
        bilinear(
            &self.transmittance,
            TRANSMITTANCE_W,
            TRANSMITTANCE_H,
            x_mu * (TRANSMITTANCE_W - 1) as f32,
            x_r * (TRANSMITTANCE_H - 1) as f32,
        )
    }

    #[cfg(test)]
    fn multiple_scattering_lookup(&self, r: f32, mu_s: f32) -> Bands {
        let x = (mu_s * 0.5 + 0.5) * MS_SIZE as f32 - 0.5;
        let y = (r - GROUND_RADIUS_M as f32) / (TOP_RADIUS_M - GROUND_RADIUS_M) as f32
            * MS_SIZE as f32
            - 0.5;
        bilinear(&self.multiple_scattering, MS_SIZE, MS_SIZE, x, y)
    }

    /// One row of the multiple-scattering table, Ψ_ms at radius `r` for the table's
    /// [`MS_SIZE`] sun cosines (Hillaire 2020 §5.5), per unit extraterrestrial solar irradiance
    /// (the sun's spectrum multiplies it where it is read); with AVX2 where the CPU has it (the
    /// same IEEE operations, so the same bits). The 64 rays × 20 steps (heights, extinction,
    /// throughput, f_ms) do not depend on the sun, so they are marched once for the row; per sun
    /// cosine remain the transmittance lookups.
    fn multiple_scattering_row(&self, r: f32) -> Vec<Bands> {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx2") {
                // SAFETY: the running CPU reports AVX2.
                return unsafe { self.multiple_scattering_row_avx2(r) };
            }
        }
        self.multiple_scattering_row_body(r)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn multiple_scattering_row_avx2(&self, r: f32) -> Vec<Bands> {
        self.multiple_scattering_row_body(r)
    }

    #[inline(always)]
    fn multiple_scattering_row_body(&self, r: f32) -> Vec<Bands> {
        /// A step of one of the 64 rays: where it is and its weights.
        struct Sample {
            p: Vec3A,
            rp: f32,
            /// throughput · σ_s · (1/4π) and ∫ e^{−σt} dt over the step.
            a: Bands,
            integral: Bands,
        }
        let atm = &self.atmosphere;
        let position = Vec3A::new(0.0, r, 0.0);
        let mut transfer = [0.0f32; NL];
        let n = MS_DIRECTIONS_SQRT;
        let uniform_phase = 1.0 / (4.0 * std::f32::consts::PI);
        let mut samples: Vec<Sample> = Vec::with_capacity(n * n * MS_STEPS);
        // Rays that hit the ground: where, and their throughput there.
        let mut grounds: Vec<(usize, Vec3A, Bands)> = Vec::new();
        for a in 0..n {
            for b in 0..n {
                let phi = std::f32::consts::TAU * (a as f32 + 0.5) / n as f32;
                let cos_theta = 1.0 - 2.0 * (b as f32 + 0.5) / n as f32;
                let sin_theta = safe_sqrt(1.0 - cos_theta * cos_theta);
                let dir = Vec3A::new(sin_theta * phi.cos(), cos_theta, sin_theta * phi.sin());
                let mu = cos_theta;
                let ground = distance_to_ground(r, mu);
                let t_max = ground.unwrap_or_else(|| distance_to_top(r, mu));
                let mut throughput = [1.0f32; NL];
                let dt = t_max / MS_STEPS as f32;
                for s in 0..MS_STEPS {
                    let t = (s as f32 + 0.5) * dt;
                    let p = position + dir * t;
                    let rp = p.length();
                    let h = rp - GROUND_RADIUS_M as f32;
                    let (dr, dm, _) = Atmosphere::densities(h);
                    let ext = atm.extinction(h);
                    let mut sample = Sample {
                        p,
                        rp,
                        a: [0.0; NL],
                        integral: [0.0; NL],
                    };
                    for k in 0..NL {
                        let scat = atm.rayleigh_scattering[k] * dr + atm.mie_scattering[k] * dm;
                        let step_t = exp(-ext[k] * dt);
                        let integral = if ext[k] > 0.0 {
                            (1.0 - step_t) / ext[k]
                        } else {
                            dt
                        };
                        sample.a[k] = throughput[k] * scat * uniform_phase;
                        sample.integral[k] = integral;
                        transfer[k] += throughput[k] * scat * integral;
                        throughput[k] *= step_t;
                    }
                    samples.push(sample);
                }
                if ground.is_some() {
                    let p = position + dir * t_max;
                    grounds.push((samples.len(), p.normalize(), throughput));
                }
            }
        }
        let count = (n * n) as f32;
        (0..MS_SIZE)
            .map(|i| {
                let mu_s = ms_sun_cosine(i);
                let sun = Vec3A::new(safe_sqrt(1.0 - mu_s * mu_s), mu_s, 0.0);
                let mut second_order = [0.0f32; NL];
                // The same sums in the same order as ray by ray, step by step.
                let mut next_ground = grounds.iter().peekable();
                for (index, s) in samples.iter().enumerate() {
                    let tsun = self.sun_transmittance(s.rp, s.p.dot(sun) / s.rp);
                    for k in 0..NL {
                        second_order[k] += s.a[k] * tsun[k] * s.integral[k];
                    }
                    if let Some((_, up, throughput)) =
                        next_ground.next_if(|(end, _, _)| *end == index + 1)
                    {
                        let cos_sun = up.dot(sun).max(0.0);
                        let tsun =
                            self.sun_transmittance(GROUND_RADIUS_M as f32 + 1.0, up.dot(sun));
                        for k in 0..NL {
                            second_order[k] +=
                                throughput[k] * tsun[k] * cos_sun * atm.ground_albedo
                                    / std::f32::consts::PI;
                        }
                    }
                }
                std::array::from_fn(|k| {
                    let l2 = second_order[k] / count;
                    let f = (transfer[k] / count).min(0.99);
                    l2 / (1.0 - f)
                })
            })
            .collect()
    }

    /// Ψ_ms at one point, ray by ray: the plain form of [`Self::multiple_scattering_row`], kept
    /// to check it.
    #[cfg(test)]
    #[inline(always)]
    fn multiple_scattering_body(&self, r: f32, mu_s: f32) -> Bands {
        let atm = &self.atmosphere;
        let sun = Vec3A::new(safe_sqrt(1.0 - mu_s * mu_s), mu_s, 0.0);
        let position = Vec3A::new(0.0, r, 0.0);
        let mut second_order = [0.0f32; NL];
        let mut transfer = [0.0f32; NL];
        let n = MS_DIRECTIONS_SQRT;
        let uniform_phase = 1.0 / (4.0 * std::f32::consts::PI);
        for a in 0..n {
            for b in 0..n {
                let phi = std::f32::consts::TAU * (a as f32 + 0.5) / n as f32;
                let cos_theta = 1.0 - 2.0 * (b as f32 + 0.5) / n as f32;
                let sin_theta = safe_sqrt(1.0 - cos_theta * cos_theta);
                let dir = Vec3A::new(sin_theta * phi.cos(), cos_theta, sin_theta * phi.sin());
                let mu = cos_theta;
                let ground = distance_to_ground(r, mu);
                let t_max = ground.unwrap_or_else(|| distance_to_top(r, mu));
                let mut throughput = [1.0f32; NL];
                let dt = t_max / MS_STEPS as f32;
                for s in 0..MS_STEPS {
                    let t = (s as f32 + 0.5) * dt;
                    let p = position + dir * t;
                    let rp = p.length();
                    let h = rp - GROUND_RADIUS_M as f32;
                    let (dr, dm, _) = Atmosphere::densities(h);
                    let ext = atm.extinction(h);
                    let mu_sp = p.dot(sun) / rp;
                    let tsun = self.sun_transmittance(rp, mu_sp);
                    for k in 0..NL {
                        let scat = atm.rayleigh_scattering[k] * dr + atm.mie_scattering[k] * dm;
                        let step_t = exp(-ext[k] * dt);
                        let integral = if ext[k] > 0.0 {
                            (1.0 - step_t) / ext[k]
                        } else {
                            dt
                        };
                        second_order[k] +=
                            throughput[k] * scat * uniform_phase * tsun[k] * integral;
                        transfer[k] += throughput[k] * scat * integral;
                        throughput[k] *= step_t;
                    }
                }
                if ground.is_some() {
                    let p = position + dir * t_max;
                    let up = p.normalize();
                    let cos_sun = up.dot(sun).max(0.0);
                    let tsun = self.sun_transmittance(GROUND_RADIUS_M as f32 + 1.0, up.dot(sun));
                    for k in 0..NL {
                        second_order[k] += throughput[k] * tsun[k] * cos_sun * atm.ground_albedo
                            / std::f32::consts::PI;
                    }
                }
            }
        }
        let count = (n * n) as f32;
        std::array::from_fn(|k| {
            let l2 = second_order[k] / count;
            let f = (transfer[k] / count).min(0.99);
            l2 / (1.0 - f)
        })
    }
}

/// What the table lookups need of one radius.
#[derive(Debug, Clone, Copy)]
struct AtRadius {
    r: f32,
    /// Cosine of the zenith angle of the geometric horizon.
    horizon: f32,
    d_min: f32,
    /// 1 / (d_max − d_min), 0 where the range is empty (at the top).
    inv_d_range: f32,
    /// Row coordinate in the transmittance table.
    transmittance_y: f32,
    /// Row coordinate in the multiple-scattering table.
    ms_y: f32,
}

fn at_radius(r: f32) -> AtRadius {
    let (rg, rt) = (GROUND_RADIUS_M as f32, TOP_RADIUS_M as f32);
    let horizon = -safe_sqrt(1.0 - (rg / r).powi(2));
    let rc = r.clamp(rg, rt);
    let h = safe_sqrt(rt * rt - rg * rg);
    let rho = safe_sqrt(rc * rc - rg * rg);
    AtRadius {
        r: rc,
        horizon,
        d_min: rt - rc,
        inv_d_range: if rho + h > rt - rc {
            1.0 / (rho + h - (rt - rc))
        } else {
            0.0
        },
        transmittance_y: (rho / h).clamp(0.0, 1.0) * (TRANSMITTANCE_H - 1) as f32,
        ms_y: (r - rg) / (rt - rg) * MS_SIZE as f32 - 0.5,
    }
}

impl AtRadius {
    /// Column coordinate in the transmittance table of the sun at cosine `mu_s` (clamped above
    /// the horizon, as [`AtmosphereTables::sun_transmittance`] looks it up).
    #[inline]
    fn transmittance_x(&self, mu_s: f32) -> f32 {
        let mu = mu_s.max(self.horizon + 1e-4);
        let d = distance_to_top(self.r, mu);
        let x_mu = ((d - self.d_min) * self.inv_d_range).clamp(0.0, 1.0);
        x_mu * (TRANSMITTANCE_W - 1) as f32
    }

    /// How much of the solar disc stands above the horizon at cosine `mu_s` (smoothed over its
    /// angular radius).
    #[inline]
    fn sun_visible(&self, mu_s: f32) -> f32 {
        const HALF: f32 = 0.004_65;
        const INV_WIDTH: f32 = 1.0 / (2.0 * HALF);
        let visible = ((mu_s - self.horizon + HALF) * INV_WIDTH).clamp(0.0, 1.0);
        visible * visible * (3.0 - 2.0 * visible)
    }
}

/// Radius of row `j` of the multiple-scattering table (texel centres, linear in height).
fn ms_radius(j: usize) -> f32 {
    GROUND_RADIUS_M as f32
        + ((j as f32 + 0.5) / MS_SIZE as f32) * (TOP_RADIUS_M - GROUND_RADIUS_M) as f32
}

/// Sun cosine of column `i` of the multiple-scattering table (texel centres).
fn ms_sun_cosine(i: usize) -> f32 {
    -1.0 + 2.0 * (i as f32 + 0.5) / MS_SIZE as f32
}

/// Column coordinate in the multiple-scattering table of the sun at cosine `mu_s`.
#[inline]
fn ms_x(mu_s: f32) -> f32 {
    ((mu_s * 0.5 + 0.5) * MS_SIZE as f32 - 0.5).clamp(0.0, (MS_SIZE - 1) as f32)
}

/// Linear interpolation in a table row at column `x` (clamped to `x_range`, inside the row).
#[inline(always)]
fn lerp_row(row: &[Bands], x: f32, (lo, hi): (f32, f32)) -> Bands {
    // max/min, not clamp: no check of lo ≤ hi in the inner loop (lo ≥ 0 by construction).
    let x = x.max(lo).min(hi);
    let x0 = x as i32 as usize;
    let x1 = (x0 + 1).min(row.len() - 1);
    let fx = x - x0 as f32;
    let (a, b) = (&row[x0], &row[x1]);
    std::array::from_fn(|k| a[k] * (1.0 - fx) + b[k] * fx)
}

/// One step of a row's ray march: what depends on the elevation only.
struct Step {
    /// The sun's direction cosine at the step is `mu_s0 + mu_s1 · cos φ`.
    mu_s0: f32,
    mu_s1: f32,
    at: AtRadius,
    /// throughput · ∫ e^{−σt} dt · σ_s for Rayleigh and Mie, and their sum.
    wr: Bands,
    wm: Bands,
    ws: Bands,
}

/// Adds one step's in-scattered light (per unit extraterrestrial irradiance) to every direction
/// of a row: `radiance[i]` for the direction with azimuth cosine `cos_phi[i]` and phase values
/// `phases[i]`. The inner loop of the physical sky; [`accumulate_step`] runs it with AVX2 where
/// the CPU has it (the same IEEE operations, so the same bits, eight bands at a time).
#[inline(always)]
fn accumulate_step_body(
    st: &Step,
    rows: &StepRows,
    cos_phi: &[f32],
    phases: &[(f32, f32)],
    multiple: bool,
    out: &mut [Bands],
) {
    for ((radiance, &cp), &(pr, pm)) in out.iter_mut().zip(cos_phi).zip(phases) {
        let mu_sp = st.mu_s0 + st.mu_s1 * cp;
        let tsun = rows.sun_transmittance(mu_sp);
        if multiple {
            let psi = rows.multiple_scattering(mu_sp);
            match tsun {
                Some(tsun) => {
                    for k in 0..NL {
                        radiance[k] +=
                            tsun[k] * (st.wr[k] * pr + st.wm[k] * pm) + psi[k] * st.ws[k];
                    }
                }
                None => {
                    for k in 0..NL {
                        radiance[k] += psi[k] * st.ws[k];
                    }
                }
            }
        } else if let Some(tsun) = tsun {
            for k in 0..NL {
                radiance[k] += tsun[k] * (st.wr[k] * pr + st.wm[k] * pm);
            }
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn accumulate_step_avx2(
    st: &Step,
    rows: &StepRows,
    cos_phi: &[f32],
    phases: &[(f32, f32)],
    multiple: bool,
    out: &mut [Bands],
) {
    accumulate_step_body(st, rows, cos_phi, phases, multiple, out);
}

/// [`accumulate_step_body`], with AVX2 when the running CPU reports it.
fn accumulate_step(
    st: &Step,
    rows: &StepRows,
    cos_phi: &[f32],
    phases: &[(f32, f32)],
    multiple: bool,
    out: &mut [Bands],
) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the running CPU reports AVX2.
            unsafe { accumulate_step_avx2(st, rows, cos_phi, phases, multiple, out) };
            return;
        }
    }
    accumulate_step_body(st, rows, cos_phi, phases, multiple, out);
}

/// Both tables at one ray-march radius, interpolated in r over the columns a row of directions
/// reads ([`AtmosphereTables::step_rows`]); reused from step to step.
struct StepRows {
    at: AtRadius,
    t_x: (f32, f32),
    ms_x: (f32, f32),
    transmittance: Vec<Bands>,
    multiple_scattering: Vec<Bands>,
}

impl StepRows {
    fn new() -> StepRows {
        StepRows {
            at: at_radius(GROUND_RADIUS_M as f32),
            t_x: (0.0, 0.0),
            ms_x: (0.0, 0.0),
            transmittance: vec![[0.0; NL]; TRANSMITTANCE_W],
            multiple_scattering: vec![[0.0; NL]; MS_SIZE],
        }
    }

    /// Transmittance to the sun at cosine `mu_s` (within the prepared range), disc visibility
    /// included; `None` when the disc is below the horizon.
    #[inline(always)]
    fn sun_transmittance(&self, mu_s: f32) -> Option<Bands> {
        let visible = self.at.sun_visible(mu_s);
        if visible <= 0.0 {
            return None;
        }
        let t = lerp_row(&self.transmittance, self.at.transmittance_x(mu_s), self.t_x);
        Some(t.map(|v| v * visible))
    }

    /// Ψ at cosine `mu_s` (within the prepared range), per unit extraterrestrial irradiance.
    #[inline(always)]
    fn multiple_scattering(&self, mu_s: f32) -> Bands {
        lerp_row(&self.multiple_scattering, ms_x(mu_s), self.ms_x)
    }
}

fn transmittance_uv_to_r_mu(x_mu: f32, x_r: f32) -> (f32, f32) {
    let (rg, rt) = (GROUND_RADIUS_M as f32, TOP_RADIUS_M as f32);
    let h = safe_sqrt(rt * rt - rg * rg);
    let rho = h * x_r;
    let r = safe_sqrt(rho * rho + rg * rg);
    let d_min = rt - r;
    let d_max = rho + h;
    let d = d_min + x_mu * (d_max - d_min);
    let mu = if d == 0.0 {
        1.0
    } else {
        ((h * h - rho * rho - d * d) / (2.0 * r * d)).clamp(-1.0, 1.0)
    };
    (r, mu)
}

#[inline]
fn transmittance_r_mu_to_uv(r: f32, mu: f32) -> (f32, f32) {
    let (rg, rt) = (GROUND_RADIUS_M as f32, TOP_RADIUS_M as f32);
    let r = r.clamp(rg, rt);
    let h = safe_sqrt(rt * rt - rg * rg);
    let rho = safe_sqrt(r * r - rg * rg);
    let d = distance_to_top(r, mu);
    let d_min = rt - r;
    let d_max = rho + h;
    let x_mu = if d_max > d_min {
        (d - d_min) / (d_max - d_min)
    } else {
        0.0
    };
    (x_mu.clamp(0.0, 1.0), (rho / h).clamp(0.0, 1.0))
}

/// Midpoints and lengths of `steps` segments of `[0, t_max]` with quadratic spacing: fine steps
/// where the ray starts, in the dense low air and aerosol.
pub fn quadratic_steps(t_max: f32, steps: usize) -> impl Iterator<Item = (f32, f32)> {
    (0..steps).map(move |s| {
        let (a, b) = (s as f32 / steps as f32, (s as f32 + 1.0) / steps as f32);
        let (t0, t1) = (t_max * a * a, t_max * b * b);
        (0.5 * (t0 + t1), t1 - t0)
    })
}

/// Transmittance from radius `r` along direction cosine `mu` to the top of the atmosphere
/// (ground ignored), with AVX2 where the CPU has it (the same bits).
fn transmittance_to_top(atm: &Atmosphere, r: f32, mu: f32) -> Bands {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the running CPU reports AVX2.
            return unsafe { transmittance_to_top_avx2(atm, r, mu) };
        }
    }
    transmittance_to_top_body(atm, r, mu)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn transmittance_to_top_avx2(atm: &Atmosphere, r: f32, mu: f32) -> Bands {
    transmittance_to_top_body(atm, r, mu)
}

#[inline(always)]
fn transmittance_to_top_body(atm: &Atmosphere, r: f32, mu: f32) -> Bands {
    let depth = optical_depth_to_top(atm, r, mu);
    std::array::from_fn(|k| exp(-depth[k]))
}

#[inline(always)]
fn optical_depth_to_top(atm: &Atmosphere, r: f32, mu: f32) -> Bands {
    let t_max = distance_to_top(r, mu);
    let mut depth = [0.0f32; NL];
    for (t, dt) in quadratic_steps(t_max, TRANSMITTANCE_STEPS) {
        let rp = safe_sqrt(r * r + t * t + 2.0 * r * mu * t);
        let ext = atm.extinction(rp - GROUND_RADIUS_M as f32);
        for k in 0..NL {
            depth[k] += ext[k] * dt;
        }
    }
    depth
}

#[inline]
fn bilinear<const N: usize>(table: &[[f32; N]], w: usize, h: usize, x: f32, y: f32) -> [f32; N] {
    let x = x.clamp(0.0, (w - 1) as f32);
    let y = y.clamp(0.0, (h - 1) as f32);
    let (x0, y0) = (x.floor() as usize, y.floor() as usize);
    let (x1, y1) = ((x0 + 1).min(w - 1), (y0 + 1).min(h - 1));
    let (fx, fy) = (x - x0 as f32, y - y0 as f32);
    let (a, b, c, d) = (
        &table[y0 * w + x0],
        &table[y0 * w + x1],
        &table[y1 * w + x0],
        &table[y1 * w + x1],
    );
    std::array::from_fn(|k| {
        (a[k] * (1.0 - fx) + b[k] * fx) * (1.0 - fy) + (c[k] * (1.0 - fx) + d[k] * fx) * fy
    })
}

/// The physical sky for one sun position.
pub struct PhysicalSky {
    tables: Arc<AtmosphereTables>,
    conditions: SkyConditions,
    quality: PhysicalQuality,
    observer_radius_m: f32,
    sun_local: Vec3A,
    sky_view: Vec<[f32; 3]>,
    /// Extraterrestrial solar spectrum at the date's Earth–Sun distance.
    solar_irradiance: Bands,
    sun: SunLight,
}

impl PhysicalSky {
    /// The sky for `conditions`, with the atmosphere's tables from the process's cache
    /// ([`AtmosphereTables::cached`]: built on the first use of an atmosphere).
    pub fn new(
        conditions: &SkyConditions,
        quality: PhysicalQuality,
    ) -> Result<PhysicalSky, SkyError> {
        validate(conditions)?;
        let tables = AtmosphereTables::cached(Atmosphere::new(conditions));
        PhysicalSky::with_tables(tables, conditions, quality)
    }

    /// The sky for `conditions` on given atmosphere tables (those of `Atmosphere::new` of
    /// conditions that differ from these at most in the sun and the date: turbidity/AOD, Ångström
    /// exponent, ozone, water vapour and albedo equal). Only the sky-view table is built.
    pub fn with_tables(
        tables: Arc<AtmosphereTables>,
        conditions: &SkyConditions,
        quality: PhysicalQuality,
    ) -> Result<PhysicalSky, SkyError> {
        validate(conditions)?;
        let observer_radius_m =
            (GROUND_RADIUS_M + conditions.altitude_m.clamp(1.0, 15_000.0)) as f32;
        let e = (conditions.sun_elevation_deg as f32).to_radians();
        let sun_local = Vec3A::new(e.cos(), e.sin(), 0.0);
        debug_assert!(
            tables.atmosphere == Atmosphere::new(conditions),
            "atmosphere tables of another atmosphere"
        );
        let mut sky = PhysicalSky {
            tables,
            conditions: conditions.clone(),
            quality,
            observer_radius_m,
            sun_local,
            sky_view: Vec::new(),
            solar_irradiance: super::atmosphere::solar_irradiance(conditions.earth_sun_distance_au),
            sun: SunLight::dark(conditions.sun_direction, conditions.earth_sun_distance_au),
        };
        sky.sun = sky.compute_sun();
        if quality == PhysicalQuality::Lut {
            let cos_phi: Vec<f32> = (0..SKY_VIEW_W)
                .map(|i| (std::f32::consts::PI * i as f32 / (SKY_VIEW_W - 1) as f32).cos())
                .collect();
            let rows: Vec<Vec<[f32; 3]>> = (0..SKY_VIEW_H)
                .into_par_iter()
                .map(|j| {
                    let v = j as f32 / (SKY_VIEW_H - 1) as f32;
                    let elevation = std::f32::consts::FRAC_PI_2 * v * v;
                    let mut bands = vec![[0.0f32; NL]; SKY_VIEW_W];
                    sky.march_row(
                        elevation.sin(),
                        elevation.cos(),
                        &cos_phi,
                        SKY_VIEW_STEPS,
                        true,
                        &mut bands,
                    );
                    bands
                        .iter()
                        .map(|b| sky.tables.atmosphere.to_rec709(b))
                        .collect()
                })
                .collect();
            sky.sky_view = rows.concat();
        }
        Ok(sky)
    }

    /// The atmosphere tables (for reuse).
    pub fn tables(&self) -> Arc<AtmosphereTables> {
        Arc::clone(&self.tables)
    }

    /// Extraterrestrial solar spectral irradiance at the conditions' Earth–Sun distance,
    /// W·m⁻²·nm⁻¹ per band.
    pub fn solar_irradiance(&self) -> &Bands {
        &self.solar_irradiance
    }

    fn compute_sun(&self) -> SunLight {
        let atm = &self.tables.atmosphere;
        let t = self
            .tables
            .sun_transmittance(self.observer_radius_m, self.sun_local.y);
        let distance = self.conditions.earth_sun_distance_au;
        let omega =
            super::sunlight::disc_solid_angle_sr(super::sunlight::angular_radius_rad(distance))
                as f32;
        let radiance: Bands = std::array::from_fn(|k| self.solar_irradiance[k] * t[k] / omega);
        let rgb = atm.to_rec709(&radiance).map(f64::from);
        SunLight::new(self.conditions.sun_direction, distance, rgb)
    }

    /// Spectral radiance arriving along local direction `dir` (y up, sun in the x–y plane).
    pub fn march(&self, dir: Vec3A, steps: usize) -> Bands {
        self.march_orders(dir, steps, true)
    }

    /// Single scattering only (no Ψ term): the limit the reference tracer checks.
    pub fn single_scattering(&self, dir: Vec3A, steps: usize) -> Bands {
        self.march_orders(dir, steps, false)
    }

    fn march_orders(&self, dir: Vec3A, steps: usize, multiple: bool) -> Bands {
        let cos_h = (dir.x * dir.x + dir.z * dir.z).sqrt();
        let cos_phi = if cos_h > 1e-6 { dir.x / cos_h } else { 1.0 };
        let mut out = [[0.0f32; NL]];
        self.march_row(dir.y, cos_h, &[cos_phi], steps, multiple, &mut out);
        out[0]
    }

    /// Spectral radiance along the local directions of one elevation (sine `sin_h`, cosine
    /// `cos_h`) at the azimuths from the sun whose cosines are `cos_phi`, into `out`. What
    /// depends on the elevation only (the ray's heights, densities, extinction, transmittance
    /// from the observer) is computed once for the row; then step by step, both tables' rows at
    /// the step's radius are interpolated once and every direction adds its in-scattering from
    /// two lookups linear in the sun's angle.
    pub fn march_row(
        &self,
        sin_h: f32,
        cos_h: f32,
        cos_phi: &[f32],
        steps: usize,
        multiple: bool,
        out: &mut [Bands],
    ) {
        let atm = &self.tables.atmosphere;
        let r0 = self.observer_radius_m;
        let t_max = distance_to_ground(r0, sin_h).unwrap_or_else(|| distance_to_top(r0, sin_h));
        let mut throughput = [1.0f32; NL];
        let (cos_e, sin_e) = (self.sun_local.x, self.sun_local.y);
        let row: Vec<Step> = quadratic_steps(t_max, steps)
            .map(|(t, dt)| {
                let y = r0 + sin_h * t;
                let ct = cos_h * t;
                let rp = (ct * ct + y * y).sqrt();
                let h = rp - GROUND_RADIUS_M as f32;
                let (dr, dm, _) = Atmosphere::densities(h);
                let ext = atm.extinction(h);
                let mut wr = [0.0f32; NL];
                let mut wm = [0.0f32; NL];
                for k in 0..NL {
                    let step_t = exp(-ext[k] * dt);
                    let integral = if ext[k] > 0.0 {
                        (1.0 - step_t) / ext[k]
                    } else {
                        dt
                    };
                    let w = throughput[k] * integral;
                    wr[k] = w * atm.rayleigh_scattering[k] * dr;
                    wm[k] = w * atm.mie_scattering[k] * dm;
                    throughput[k] *= step_t;
                }
                Step {
                    mu_s0: y * sin_e / rp,
                    mu_s1: ct * cos_e / rp,
                    at: at_radius(rp),
                    wr,
                    wm,
                    ws: std::array::from_fn(|k| wr[k] + wm[k]),
                }
            })
            .collect();
        // Step by step over every direction of the row (each step's table rows stay in cache),
        // per unit extraterrestrial irradiance; the sun's spectrum multiplies the sums.
        let phases: Vec<(f32, f32)> = cos_phi
            .iter()
            .map(|&cp| {
                let nu = (cos_h * cp * cos_e + sin_h * sin_e).clamp(-1.0, 1.0);
                (rayleigh_phase(nu), mie_phase(nu))
            })
            .collect();
        let (cp_lo, cp_hi) = cos_phi
            .iter()
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), &c| {
                (lo.min(c), hi.max(c))
            });
        let n = cos_phi.len().min(out.len());
        let out = &mut out[..n];
        out.fill([0.0; NL]);
        if out.is_empty() {
            return;
        }
        let mut rows = StepRows::new();
        for st in &row {
            let (a, b) = (st.mu_s0 + st.mu_s1 * cp_lo, st.mu_s0 + st.mu_s1 * cp_hi);
            self.tables
                .step_rows(&st.at, a.min(b), a.max(b), multiple, &mut rows);
            accumulate_step(st, &rows, cos_phi, &phases, multiple, out);
        }
        let solar = &self.solar_irradiance;
        for radiance in out.iter_mut() {
            *radiance = std::array::from_fn(|k| radiance[k] * solar[k]);
        }
    }

    /// World direction → local frame (y up, sun along +x).
    fn to_local(&self, direction: Vec3) -> Vec3A {
        sun_local_frame(direction, self.conditions.sun_direction)
    }
}

/// A world direction in the sun's local frame (y up, the sun in the x–y plane at +x): the frame
/// in which the physical sky and the reference tracer march, symmetric about the sun's vertical.
pub fn sun_local_frame(direction: Vec3, sun_direction: Vec3) -> Vec3A {
    let d = direction.normalize_or(Vec3::Y);
    let s_h = glam::Vec2::new(sun_direction.x, sun_direction.z);
    let d_h = glam::Vec2::new(d.x, d.z);
    let horizontal = d_h.length();
    let (cos_phi, sin_phi) = if s_h.length() < 1e-6 || horizontal < 1e-6 {
        (1.0, 0.0)
    } else {
        let a = s_h.normalize();
        let b = d_h / horizontal;
        (a.dot(b), a.perp_dot(b).abs())
    };
    Vec3A::new(horizontal * cos_phi, d.y, horizontal * sin_phi)
}

fn validate(c: &SkyConditions) -> Result<(), SkyError> {
    let range = |parameter, value: f64, lo: f64, hi: f64, range| {
        if value.is_finite() && (lo..=hi).contains(&value) {
            Ok(())
        } else {
            Err(SkyError::OutOfRange {
                model: "physical",
                parameter,
                value,
                range,
                advice: "",
            })
        }
    };
    range("turbidity", c.turbidity, 1.0, 10.0, "1..=10")?;
    range("aod", c.aod_550.unwrap_or(0.1), 0.0, 5.0, "0..=5")?;
    range("albedo", c.ground_albedo, 0.0, 1.0, "0..=1")?;
    range("altitude_m", c.altitude_m, 0.0, 15_000.0, "0..=15000 m")?;
    range("ozone_du", c.ozone_du, 0.0, 1000.0, "0..=1000 DU")?;
    range(
        "precipitable_water_cm",
        c.precipitable_water_cm,
        0.0,
        10.0,
        "0..=10 cm",
    )?;
    range(
        "sun_elevation_deg",
        c.sun_elevation_deg,
        -90.0,
        90.0,
        "-90..=90",
    )?;
    Ok(())
}

impl SkyModel for PhysicalSky {
    fn name(&self) -> &'static str {
        "physical"
    }

    fn radiance(&self, direction: Vec3) -> [f32; 3] {
        let local = self.to_local(direction);
        match self.quality {
            PhysicalQuality::Quality => {
                let r = self.march(local, QUALITY_STEPS);
                self.tables.atmosphere.to_rec709(&r)
            }
            PhysicalQuality::Lut => {
                let phi = local.z.atan2(local.x).abs();
                let elevation = local.y.clamp(0.0, 1.0).asin();
                let x = phi / std::f32::consts::PI * (SKY_VIEW_W - 1) as f32;
                let y = (elevation / std::f32::consts::FRAC_PI_2).sqrt() * (SKY_VIEW_H - 1) as f32;
                bilinear(&self.sky_view, SKY_VIEW_W, SKY_VIEW_H, x, y)
            }
        }
    }

    /// LUT mode: the sky-view table's two rows for this elevation are blended once, then each
    /// pixel is a 1-D lookup by its azimuth from the sun (no trigonometry per pixel). Quality
    /// mode: the same lookup in a row marched at the panorama's azimuth spacing ([`Self::march_row`]).
    fn radiance_row(
        &self,
        sin_h: f32,
        cos_h: f32,
        sin_az: &[f32],
        cos_az: &[f32],
        out: &mut [[f32; 3]],
    ) {
        let row: Vec<[f32; 3]> = if self.quality == PhysicalQuality::Quality {
            // The sky is symmetric about the sun's vertical: march the row's azimuths from the
            // sun 0…π at the panorama's own azimuth spacing, then interpolate each pixel.
            let n = (out.len() / 2 + 1).max(2);
            let cos_phi: Vec<f32> = (0..n)
                .map(|i| (std::f32::consts::PI * i as f32 / (n - 1) as f32).cos())
                .collect();
            let mut bands = vec![[0.0f32; NL]; n];
            self.march_row(
                sin_h.max(0.0),
                cos_h,
                &cos_phi,
                QUALITY_STEPS,
                true,
                &mut bands,
            );
            bands
                .iter()
                .map(|b| self.tables.atmosphere.to_rec709(b))
                .collect()
        } else {
            let elevation = sin_h.clamp(0.0, 1.0).asin();
            let y = ((elevation / std::f32::consts::FRAC_PI_2).sqrt() * (SKY_VIEW_H - 1) as f32)
                .clamp(0.0, (SKY_VIEW_H - 1) as f32);
            let y0 = y.floor() as usize;
            let y1 = (y0 + 1).min(SKY_VIEW_H - 1);
            let fy = y - y0 as f32;
            (0..SKY_VIEW_W)
                .map(|i| {
                    let (a, b) = (
                        self.sky_view[y0 * SKY_VIEW_W + i],
                        self.sky_view[y1 * SKY_VIEW_W + i],
                    );
                    std::array::from_fn(|c| a[c] * (1.0 - fy) + b[c] * fy)
                })
                .collect()
        };
        let last = row.len() - 1;
        let s = self.conditions.sun_direction;
        let horizontal = (s.x * s.x + s.z * s.z).sqrt();
        // Sun azimuth's sine and cosine in the panorama's convention d = (cos h sin A, ·, −cos h cos A).
        let (sin_sa, cos_sa) = if horizontal > 1e-6 {
            (s.x / horizontal, -s.z / horizontal)
        } else {
            (0.0, 1.0)
        };
        let scale = last as f32 / std::f32::consts::PI;
        // Two passes: the table coordinates of the whole row first (branch-free, vectorised),
        // then the lookups.
        let xs: Vec<f32> = sin_az
            .iter()
            .zip(cos_az)
            .map(|(sa, ca)| {
                let cos_phi = (ca * cos_sa + sa * sin_sa).clamp(-1.0, 1.0);
                (super::fastmath::acos(cos_phi) * scale).clamp(0.0, last as f32)
            })
            .collect();
        for (o, &x) in out.iter_mut().zip(&xs) {
            let x0 = x as i32 as usize;
            let x1 = (x0 + 1).min(last);
            let fx = x - x0 as f32;
            let (a, b) = (row[x0], row[x1]);
            *o = std::array::from_fn(|c| a[c] * (1.0 - fx) + b[c] * fx);
        }
    }

    fn sun(&self) -> SunLight {
        self.sun
    }

    fn describe(&self, m: &mut Metadata) {
        m.text("model", "physical");
        m.text(
            "quality",
            match self.quality {
                PhysicalQuality::Lut => "lut",
                PhysicalQuality::Quality => "quality",
            },
        );
        m.number("turbidity", self.conditions.turbidity);
        m.number("aod_550", self.tables.atmosphere.aod_550);
        m.number("angstrom_alpha", self.conditions.angstrom_alpha);
        m.number("ozone_du", self.conditions.ozone_du);
        m.number(
            "precipitable_water_cm",
            self.conditions.precipitable_water_cm,
        );
        m.number("ground_albedo", self.conditions.ground_albedo);
        m.number("altitude_m", self.conditions.altitude_m);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prepared_step_rows_equal_the_direct_lookups() {
        let c = SkyConditions::default();
        let tables = AtmosphereTables::new(Atmosphere::new(&c));
        let mut rows = StepRows::new();
        for r in [
            GROUND_RADIUS_M as f32 + 1.0,
            GROUND_RADIUS_M as f32 + 3_000.0,
            GROUND_RADIUS_M as f32 + 40_000.0,
            TOP_RADIUS_M as f32 - 10.0,
        ] {
            let a = at_radius(r);
            // Ranges as a row of directions spans them: the whole circle, and narrow ones.
            for (lo, hi) in [(-1.0f32, 1.0f32), (-0.32, -0.28), (0.0, 0.02), (0.65, 0.75)] {
                tables.step_rows(&a, lo, hi, false, &mut rows);
                for i in 0..=16 {
                    let mu = lo + (hi - lo) * i as f32 / 16.0;
                    let want = tables.sun_transmittance(r, mu);
                    let got = rows.sun_transmittance(mu).unwrap_or([0.0; NL]);
                    let (m1, m2) = (
                        tables.multiple_scattering_lookup(r, mu),
                        rows.multiple_scattering(mu),
                    );
                    for k in 0..NL {
                        assert!(
                            // f32 rounding of the column coordinate (a reciprocal
                            // multiply here, a division there) on steep grazing rows.
                            (want[k] - got[k]).abs() <= 1e-5 * want[k].max(1e-3),
                            "{r} {mu}: {} vs {}",
                            want[k],
                            got[k]
                        );
                        assert!(
                            (m1[k] - m2[k]).abs() <= 1e-6 * m1[k].abs().max(1e-9),
                            "{r} {mu}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn simd_code_paths_give_the_portable_bits() {
        // `accumulate_step`, `multiple_scattering_row` and `transmittance_to_top` dispatch to
        // AVX2 where the CPU has it; the `_body` functions called here are compiled for the
        // baseline target. The same IEEE operations in the same order: the same bits.
        let c = SkyConditions::default();
        let atm = Atmosphere::new(&c);
        let tables = AtmosphereTables::new(atm.clone());
        for (r, mu) in [(GROUND_RADIUS_M as f32 + 40.0, 0.3f32), (6_380_000.0, -0.2)] {
            assert_eq!(
                transmittance_to_top(&atm, r, mu).map(f32::to_bits),
                transmittance_to_top_body(&atm, r, mu).map(f32::to_bits)
            );
        }
        for j in [0, 7, MS_SIZE - 1] {
            let r = ms_radius(j);
            let (fast, plain) = (
                tables.multiple_scattering_row(r),
                tables.multiple_scattering_row_body(r),
            );
            for (i, (x, y)) in fast.iter().zip(&plain).enumerate() {
                assert_eq!(x.map(f32::to_bits), y.map(f32::to_bits));
                // And the row's shared march is the ray-by-ray sum, bit for bit.
                let point = tables.multiple_scattering_body(r, ms_sun_cosine(i));
                assert_eq!(x.map(f32::to_bits), point.map(f32::to_bits), "{j} {i}");
            }
        }
        let st = Step {
            mu_s0: 0.4,
            mu_s1: 0.5,
            at: at_radius(GROUND_RADIUS_M as f32 + 2_000.0),
            wr: std::array::from_fn(|k| 1e-3 * (k as f32 + 1.0)),
            wm: std::array::from_fn(|k| 2e-4 * (20.0 - k as f32)),
            ws: std::array::from_fn(|k| 1e-3 * (k as f32 + 1.0) + 2e-4 * (20.0 - k as f32)),
        };
        let mut rows = StepRows::new();
        tables.step_rows(&st.at, -0.1, 0.9, true, &mut rows);
        let cos_phi: Vec<f32> = (0..37).map(|i| (i as f32 * 0.0873).cos()).collect();
        let phases: Vec<(f32, f32)> = cos_phi
            .iter()
            .map(|&c| (rayleigh_phase(c), mie_phase(c)))
            .collect();
        for multiple in [true, false] {
            let mut a = vec![[0.5f32; NL]; cos_phi.len()];
            let mut b = a.clone();
            accumulate_step(&st, &rows, &cos_phi, &phases, multiple, &mut a);
            accumulate_step_body(&st, &rows, &cos_phi, &phases, multiple, &mut b);
            for (x, y) in a.iter().zip(&b) {
                assert_eq!(x.map(f32::to_bits), y.map(f32::to_bits));
            }
        }
    }
}
