//! The reference sky: a brute-force spectral Monte Carlo path tracer through the same spherical
//! shell as [`super::physical`], all scattering orders, used to score every other model
//! (`velum tradeoff`, tests). Offline: minutes at low resolution.
//!
//! Method: per path one wavelength band chosen uniformly (estimates are per band and weighted by
//! the band count); free flights by delta tracking against the band's majorant (every absorber and
//! scatterer at its peak density, an upper bound everywhere); at a real
//! collision the throughput takes the single-scattering albedo, next-event estimation adds the
//! sun (`E_λ · phase · T`, with `T` by a 96-step quadrature of the optical depth towards the sun,
//! zero when the planet is in the way), and the new direction is sampled from the phase function
//! (Rayleigh exactly, Cornette–Shanks through Henyey–Greenstein with the ratio as weight); the
//! Lambertian ground does NEE and cosine-sampled bounces. Russian roulette after 6 events.
//! Nothing here reads the physical model's tables, so the two are independent but for the medium.

use glam::Vec3A;
use rayon::prelude::*;

use super::atmosphere::{
    Atmosphere, Bands, GROUND_RADIUS_M, MIE_G, NL, TOP_RADIUS_M, mie_phase, rayleigh_phase,
};
use super::{SkyConditions, SkyModel, SunLight};
use crate::io::metadata::Metadata;

/// Settings of the reference tracer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferenceSettings {
    /// Paths per direction.
    pub paths: usize,
    /// Largest number of scattering events per path (1 = single scattering).
    pub max_events: usize,
    /// Seed.
    pub seed: u64,
}

impl Default for ReferenceSettings {
    fn default() -> Self {
        ReferenceSettings {
            paths: 256,
            max_events: 64,
            seed: 1,
        }
    }
}

/// A small fast RNG (PCG-XSH-RR 64/32).
struct Pcg(u64);

impl Pcg {
    fn new(seed: u64, stream: u64) -> Pcg {
        let mut p = Pcg(seed
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(stream | 1));
        p.next();
        p
    }
    fn next(&mut self) -> f32 {
        let old = self.0;
        self.0 = old
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        let xorshifted = (((old >> 18) ^ old) >> 27) as u32;
        let rot = (old >> 59) as u32;
        (xorshifted.rotate_right(rot) >> 8) as f32 / (1u32 << 24) as f32
    }
}

/// The reference tracer for one set of conditions.
pub struct ReferenceSky {
    conditions: SkyConditions,
    atmosphere: Atmosphere,
    /// Extraterrestrial solar spectrum at the conditions' Earth–Sun distance.
    solar_irradiance: Bands,
    observer_radius_m: f32,
    sun: Vec3A,
    settings: ReferenceSettings,
}

fn orthonormal(n: Vec3A) -> (Vec3A, Vec3A) {
    let a = if n.x.abs() > 0.9 { Vec3A::Y } else { Vec3A::X };
    let t = n.cross(a).normalize();
    (t, n.cross(t))
}

impl ReferenceSky {
    /// Prepares the tracer.
    pub fn new(conditions: &SkyConditions, settings: ReferenceSettings) -> ReferenceSky {
        let e = (conditions.sun_elevation_deg as f32).to_radians();
        ReferenceSky {
            conditions: conditions.clone(),
            atmosphere: Atmosphere::new(conditions),
            solar_irradiance: super::atmosphere::solar_irradiance(conditions.earth_sun_distance_au),
            observer_radius_m: (GROUND_RADIUS_M + conditions.altitude_m.clamp(1.0, 15_000.0))
                as f32,
            sun: Vec3A::new(e.cos(), e.sin(), 0.0),
            settings,
        }
    }

    /// The medium.
    pub fn atmosphere(&self) -> &Atmosphere {
        &self.atmosphere
    }

    fn transmittance_to_sun(&self, p: Vec3A, k: usize) -> f32 {
        let r = p.length();
        let mu = p.dot(self.sun) / r;
        let rg = GROUND_RADIUS_M as f32;
        let rt = TOP_RADIUS_M as f32;
        if mu < 0.0 && r * r * (mu * mu - 1.0) + rg * rg >= 0.0 {
            return 0.0;
        }
        let t_max = -r * mu + (r * r * (mu * mu - 1.0) + rt * rt).max(0.0).sqrt();
        let mut depth = 0.0;
        for (t, dt) in super::physical::quadratic_steps(t_max, 96) {
            let h = (p + self.sun * t).length() - rg;
            depth += self.atmosphere.extinction_band(h, k) * dt;
        }
        (-depth).exp()
    }

    /// Spectral radiance arriving along local direction `dir` (y up, sun in the x–y plane).
    pub fn radiance(&self, dir: Vec3A, stream: u64) -> Bands {
        let mut rng = Pcg::new(self.settings.seed, stream);
        let atm = &self.atmosphere;
        let rg = GROUND_RADIUS_M as f32;
        let rt = TOP_RADIUS_M as f32;
        let mut sum = [0.0f64; NL];
        for _ in 0..self.settings.paths {
            let k = ((rng.next() * NL as f32) as usize).min(NL - 1);
            let majorant = atm.majorant(k);
            let mut p = Vec3A::new(0.0, self.observer_radius_m, 0.0);
            let mut d = dir;
            let mut throughput = NL as f32;
            let mut events = 0;
            let mut radiance = 0.0f32;
            'path: loop {
                // Distance to ground or top along d.
                let r = p.length();
                let mu = p.dot(d) / r;
                let disc_g = r * r * (mu * mu - 1.0) + rg * rg;
                let t_ground = if mu < 0.0 && disc_g >= 0.0 {
                    Some(-r * mu - disc_g.sqrt())
                } else {
                    None
                };
                let t_top = -r * mu + (r * r * (mu * mu - 1.0) + rt * rt).max(0.0).sqrt();
                let t_end = t_ground.unwrap_or(t_top);
                // Delta tracking to the next real collision.
                let mut t = 0.0;
                let collided = loop {
                    t -= (1.0 - rng.next()).max(1e-12).ln() / majorant;
                    if t >= t_end {
                        break false;
                    }
                    let h = (p + d * t).length() - rg;
                    let sigma_t = atm.extinction_band(h, k);
                    if rng.next() * majorant < sigma_t {
                        break true;
                    }
                };
                if !collided {
                    if t_ground.is_none() {
                        break 'path; // escaped to space (the disc itself is not part of the sky)
                    }
                    // Ground: Lambertian NEE and bounce.
                    p += d * t_end;
                    let n = p.normalize();
                    p = n * (rg + 0.01);
                    let cos_sun = n.dot(self.sun);
                    if cos_sun > 0.0 {
                        radiance += throughput * atm.ground_albedo / std::f32::consts::PI
                            * cos_sun
                            * self.solar_irradiance[k]
                            * self.transmittance_to_sun(p, k);
                    }
                    throughput *= atm.ground_albedo;
                    let (u, v) = (rng.next(), rng.next());
                    let (tx, ty) = orthonormal(n);
                    let (rad, phi) = (u.sqrt(), std::f32::consts::TAU * v);
                    d = (tx * (rad * phi.cos())
                        + ty * (rad * phi.sin())
                        + n * (1.0 - u).max(0.0).sqrt())
                    .normalize();
                } else {
                    p += d * t;
                    let h = p.length() - rg;
                    let (dr, dm, _) = Atmosphere::densities(h);
                    let sr = atm.rayleigh_scattering[k] * dr;
                    let sm = atm.mie_scattering[k] * dm;
                    let st = atm.extinction_band(h, k);
                    throughput *= (sr + sm) / st;
                    let rayleigh = rng.next() * (sr + sm) < sr;
                    let nu = d.dot(self.sun);
                    let phase = if rayleigh {
                        rayleigh_phase(nu)
                    } else {
                        mie_phase(nu)
                    };
                    radiance += throughput
                        * phase
                        * self.solar_irradiance[k]
                        * self.transmittance_to_sun(p, k);
                    d = if rayleigh {
                        sample_rayleigh(d, &mut rng)
                    } else {
                        let (nd, weight) = sample_mie(d, &mut rng);
                        throughput *= weight;
                        nd
                    };
                }
                events += 1;
                if events >= self.settings.max_events {
                    break;
                }
                if events > 6 {
                    let q = throughput.clamp(0.05, 1.0);
                    if rng.next() > q {
                        break;
                    }
                    throughput /= q;
                }
            }
            sum[k] += f64::from(radiance);
        }
        std::array::from_fn(|k| (sum[k] / self.settings.paths as f64) as f32)
    }

    /// Radiance for many local directions in parallel (stream seeded by index).
    pub fn radiance_many(&self, dirs: &[Vec3A]) -> Vec<Bands> {
        dirs.par_iter()
            .enumerate()
            .map(|(i, d)| self.radiance(*d, i as u64))
            .collect()
    }
}

fn sample_rayleigh(d: Vec3A, rng: &mut Pcg) -> Vec3A {
    // Inverse CDF of (3/8)(1 + μ²) on [−1, 1]: solve μ³ + 3μ = 4(2ξ − 1).
    let z = 4.0 * (2.0 * rng.next() - 1.0);
    let s = (z * z / 4.0 + 1.0).sqrt();
    let mu = (z / 2.0 + s).cbrt() + (z / 2.0 - s).cbrt();
    rotate(d, mu.clamp(-1.0, 1.0), std::f32::consts::TAU * rng.next())
}

fn sample_mie(d: Vec3A, rng: &mut Pcg) -> (Vec3A, f32) {
    let g = MIE_G as f32;
    let xi = rng.next();
    let s = (1.0 - g * g) / (1.0 + g - 2.0 * g * xi);
    let mu = ((1.0 + g * g - s * s) / (2.0 * g)).clamp(-1.0, 1.0);
    let hg = (1.0 - g * g) / (4.0 * std::f32::consts::PI * (1.0 + g * g - 2.0 * g * mu).powf(1.5));
    (
        rotate(d, mu, std::f32::consts::TAU * rng.next()),
        mie_phase(mu) / hg,
    )
}

fn rotate(d: Vec3A, mu: f32, phi: f32) -> Vec3A {
    let (t, b) = orthonormal(d);
    let sin = (1.0 - mu * mu).max(0.0).sqrt();
    (t * (sin * phi.cos()) + b * (sin * phi.sin()) + d * mu).normalize()
}

impl SkyModel for ReferenceSky {
    fn name(&self) -> &'static str {
        "physical"
    }

    fn radiance(&self, direction: glam::Vec3) -> [f32; 3] {
        let d = direction.normalize_or(glam::Vec3::Y);
        let local = super::physical::sun_local_frame(d, self.conditions.sun_direction);
        // One stream per direction, from its bits, so results do not depend on thread order.
        let stream = u64::from(d.x.to_bits())
            ^ (u64::from(d.y.to_bits()) << 21)
            ^ (u64::from(d.z.to_bits()) << 42);
        self.atmosphere.to_rec709(&self.radiance(local, stream))
    }

    fn sun(&self) -> SunLight {
        let origin = Vec3A::new(0.0, self.observer_radius_m, 0.0);
        let distance = self.conditions.earth_sun_distance_au;
        let omega =
            super::sunlight::disc_solid_angle_sr(super::sunlight::angular_radius_rad(distance))
                as f32;
        let radiance: Bands = std::array::from_fn(|k| {
            self.solar_irradiance[k] * self.transmittance_to_sun(origin, k) / omega
        });
        SunLight::new(
            self.conditions.sun_direction,
            distance,
            self.atmosphere.to_rec709(&radiance).map(f64::from),
        )
    }

    fn describe(&self, m: &mut Metadata) {
        m.text("model", "physical");
        m.text(
            "quality",
            "reference (spectral Monte Carlo path tracer, all orders)",
        );
        m.number("reference_paths_per_pixel", self.settings.paths as f64);
        m.number("turbidity", self.conditions.turbidity);
        m.number("aod_550", self.atmosphere.aod_550);
        m.number("ground_albedo", self.conditions.ground_albedo);
        m.number("altitude_m", self.conditions.altitude_m);
    }
}
