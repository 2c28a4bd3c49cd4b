//! A cloud layer over any clear sky: a horizontal slab (base altitude, thickness) whose coverage
//! comes from seeded fractal value noise, ray-marched per direction.
//!
//! Light model (a UE/Frostbite-style layer, Hillaire 2016 and Wrenninge's multiple-scattering
//! octaves): extinction σ = density × coverage mask; per march step the cloud scatters the sun
//! (dual-lobe Henyey–Greenstein, g = 0.6 forward / −0.3 back) attenuated towards the sun inside
//! the slab (Beer–Lambert on the local density), plus five further octaves standing for multiple
//! scattering (σ × 0.35, contribution × 0.6 and g × 0.6 per octave), plus ambient sky light (the clear
//! sky's mean radiance from above and the ground's from below, isotropic). Behind the cloud the
//! clear sky shows through with the view transmittance. The direct sun of later stages is
//! attenuated by the slab along the sun's ray from the observer. Flat-layer geometry; the layer
//! stops at 85° from the zenith where it would reach the horizon (the clear model's horizon
//! shows below that, dimmed by the layer's mean transmittance).

use glam::{Vec2, Vec3};

use super::{SkyModel, SunLight};
use crate::color::luminance;
use crate::io::metadata::Metadata;

/// The layer's parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CloudLayer {
    /// Fraction of the sky covered, 0–1.
    pub coverage: f64,
    /// Height of the cloud base above the observer, m.
    pub base_m: f64,
    /// Thickness of the layer, m.
    pub thickness_m: f64,
    /// Extinction coefficient inside a cloud, m⁻¹ (0.05 m⁻¹: a 500 m cumulus has optical depth 25).
    pub extinction_per_m: f64,
    /// Seed of the coverage pattern.
    pub seed: u32,
    /// March steps per ray (draft 6, more for quality).
    pub steps: usize,
}

impl Default for CloudLayer {
    fn default() -> Self {
        CloudLayer {
            coverage: 0.5,
            base_m: 1500.0,
            thickness_m: 600.0,
            extinction_per_m: 0.05,
            seed: 7,
            steps: 6,
        }
    }
}

/// A clear sky seen through a cloud layer.
pub struct CloudySky {
    clear: Box<dyn SkyModel>,
    layer: CloudLayer,
    /// Noise value above which a point at mid-height is cloud: the (1 − coverage) quantile.
    threshold: f32,
    sun_clear: SunLight,
    sun: SunLight,
    ambient_above: [f32; 3],
    ambient_below: [f32; 3],
}

fn hash(x: i32, y: i32, seed: u32) -> f32 {
    let mut h = (x as u32).wrapping_mul(0x8da6_b343)
        ^ (y as u32).wrapping_mul(0xd816_3841)
        ^ seed.wrapping_mul(0xcb1a_b31f);
    h ^= h >> 13;
    h = h.wrapping_mul(0x5bd1_e995);
    h ^= h >> 15;
    (h & 0x00ff_ffff) as f32 / 0x00ff_ffff as f32
}

fn value_noise(p: Vec2, seed: u32) -> f32 {
    let i = p.floor();
    let f = p - i;
    let u = f * f * (Vec2::splat(3.0) - 2.0 * f);
    let (x, y) = (i.x as i32, i.y as i32);
    let a = hash(x, y, seed);
    let b = hash(x + 1, y, seed);
    let c = hash(x, y + 1, seed);
    let d = hash(x + 1, y + 1, seed);
    (a + (b - a) * u.x) + ((c + (d - c) * u.x) - (a + (b - a) * u.x)) * u.y
}

/// Fractal noise in [0, 1] at horizontal position `p` (metres).
fn fbm(p: Vec2, seed: u32) -> f32 {
    let mut sum = 0.0;
    let mut amplitude = 0.5;
    let mut q = p / 2500.0;
    for octave in 0..4 {
        sum += amplitude * value_noise(q, seed.wrapping_add(octave));
        q *= 2.03;
        amplitude *= 0.5;
    }
    sum / 0.9375
}

fn henyey_greenstein(cos_theta: f32, g: f32) -> f32 {
    (1.0 - g * g) / (4.0 * std::f32::consts::PI * (1.0 + g * g - 2.0 * g * cos_theta).powf(1.5))
}

impl CloudySky {
    /// Puts `layer` over `clear`.
    pub fn new(clear: Box<dyn SkyModel>, layer: CloudLayer) -> CloudySky {
        let sun_clear = clear.sun();
        // Ambient: the clear sky's mean radiance over the upper hemisphere (cosine-weighted).
        let mut above = [0.0f32; 3];
        let n = 16;
        for a in 0..n {
            for b in 0..n {
                let cos_t = ((b as f32 + 0.5) / n as f32).sqrt();
                let sin_t = (1.0 - cos_t * cos_t).sqrt();
                let phi = std::f32::consts::TAU * (a as f32 + 0.5) / n as f32;
                let r = clear.radiance(Vec3::new(sin_t * phi.cos(), cos_t, sin_t * phi.sin()));
                for c in 0..3 {
                    above[c] += r[c] / (n * n) as f32;
                }
            }
        }
        let e_sun = sun_clear.irradiance_on(Vec3::Y);
        let below: [f32; 3] =
            std::array::from_fn(|c| 0.2 * (above[c] + e_sun[c] as f32 / std::f32::consts::PI));
        // The noise is not uniform: take the threshold from its own distribution so the covered
        // fraction is the coverage asked for.
        let mut samples: Vec<f32> = (0..4096)
            .map(|k| {
                fbm(
                    Vec2::new((k % 64) as f32 * 1733.0, (k / 64) as f32 * 2111.0),
                    layer.seed,
                )
            })
            .collect();
        samples.sort_by(f32::total_cmp);
        let q =
            ((1.0 - layer.coverage.clamp(0.0, 1.0)) * (samples.len() - 1) as f64).round() as usize;
        let threshold = samples[q];
        let mut sky = CloudySky {
            clear,
            layer,
            threshold,
            sun_clear,
            sun: sun_clear,
            ambient_above: above,
            ambient_below: below,
        };
        let t = sky.transmittance_along(sun_clear.direction);
        let mut sun = sun_clear;
        sun.radiance_rgb = sun_clear.radiance_rgb.map(|c| c * f64::from(t));
        sky.sun = sun;
        sky
    }

    /// Density mask (0–1) at horizontal position `p` and relative height `h01` in the slab.
    fn mask(&self, p: Vec2, h01: f32) -> f32 {
        let coverage = self.layer.coverage as f32;
        if coverage <= 0.0 {
            return 0.0;
        }
        if coverage >= 1.0 {
            return 1.0;
        }
        let n = fbm(p, self.layer.seed);
        // Rounded tops and flat bases: the threshold rises towards the top of the slab.
        let threshold = self.threshold + 0.1 * (h01 * h01 - 0.25);
        ((n - threshold) / 0.03 + 0.5).clamp(0.0, 1.0)
    }

    fn slab_span(&self, direction: Vec3) -> Option<(f32, f32)> {
        if direction.y < 0.087 {
            return None;
        }
        let base = self.layer.base_m as f32;
        let top = base + self.layer.thickness_m as f32;
        Some((base / direction.y, top / direction.y))
    }

    /// Transmittance of the slab along `direction` from the observer.
    fn transmittance_along(&self, direction: Vec3) -> f32 {
        let Some((t0, t1)) = self.slab_span(direction) else {
            return 1.0 - 0.8 * self.layer.coverage as f32;
        };
        let steps = self.layer.steps.max(2);
        let dt = (t1 - t0) / steps as f32;
        let sigma = self.layer.extinction_per_m as f32;
        let mut depth = 0.0;
        for s in 0..steps {
            let t = t0 + (s as f32 + 0.5) * dt;
            let p = direction * t;
            depth += sigma * self.mask(Vec2::new(p.x, p.z), (s as f32 + 0.5) / steps as f32) * dt;
        }
        (-depth).exp()
    }
}

impl SkyModel for CloudySky {
    fn name(&self) -> &'static str {
        self.clear.name()
    }

    fn radiance(&self, direction: Vec3) -> [f32; 3] {
        let behind = self.clear.radiance(direction);
        let Some((t0, t1)) = self.slab_span(direction) else {
            let t = 1.0 - 0.8 * self.layer.coverage as f32;
            return behind.map(|c| c * t);
        };
        let steps = self.layer.steps.max(2);
        let dt = (t1 - t0) / steps as f32;
        let sigma = self.layer.extinction_per_m as f32;
        let sun_dir = self.sun_clear.direction;
        let cos_theta = direction.dot(sun_dir);
        let sun_rgb = self.sun_clear.normal_irradiance_rgb();
        let mu_s = sun_dir.y.max(0.05);
        let thickness = self.layer.thickness_m as f32;
        let mut transmittance = 1.0f32;
        let mut light = [0.0f32; 3];
        for s in 0..steps {
            let h01 = (s as f32 + 0.5) / steps as f32;
            let p = direction * (t0 + h01 * (t1 - t0));
            let m = self.mask(Vec2::new(p.x, p.z), h01);
            if m <= 0.0 {
                continue;
            }
            let sigma_t = sigma * m;
            let step_t = (-sigma_t * dt).exp();
            // Six octaves: σ × 0.35ⁿ, contribution × 0.6ⁿ, g × 0.6ⁿ (Wrenninge 2015's scheme).
            let depth_to_sun = sigma_t * (1.0 - h01) * thickness / mu_s;
            let mut sun_scatter = 0.0;
            let (mut a, mut b, mut c) = (1.0f32, 1.0f32, 1.0f32);
            for _ in 0..6 {
                let phase = 0.7 * henyey_greenstein(cos_theta, 0.6 * c)
                    + 0.3 * henyey_greenstein(cos_theta, -0.3 * c);
                sun_scatter += b * phase * (-depth_to_sun * a).exp();
                a *= 0.35;
                b *= 0.6;
                c *= 0.6;
            }
            let ambient_mix = 1.0 - h01 * 0.5;
            let integral = (1.0 - step_t) * transmittance;
            for k in 0..3 {
                let ambient = self.ambient_above[k] * (1.0 - ambient_mix)
                    + self.ambient_below[k] * ambient_mix;
                light[k] += integral * (sun_rgb[k] as f32 * sun_scatter + ambient * 0.9);
            }
            transmittance *= step_t;
            if transmittance < 1e-3 {
                break;
            }
        }
        std::array::from_fn(|k| light[k] + behind[k] * transmittance)
    }

    fn sun(&self) -> SunLight {
        self.sun
    }

    fn describe(&self, m: &mut Metadata) {
        self.clear.describe(m);
        m.number("cloud_cover", self.layer.coverage)
            .number("cloud_base_m", self.layer.base_m)
            .number("cloud_thickness_m", self.layer.thickness_m)
            .number("cloud_extinction_per_m", self.layer.extinction_per_m)
            .number("cloud_seed", f64::from(self.layer.seed))
            .number("sun_cloud_transmittance", {
                let clear = luminance(self.sun_clear.radiance_rgb.map(|c| c as f32)) as f64;
                if clear > 0.0 {
                    self.sun.luminance_cdm2() / clear
                } else {
                    0.0
                }
            });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Flat;
    impl SkyModel for Flat {
        fn name(&self) -> &'static str {
            "flat"
        }
        fn radiance(&self, _: Vec3) -> [f32; 3] {
            [1000.0, 2000.0, 4000.0]
        }
        fn sun(&self) -> SunLight {
            SunLight::new(Vec3::new(0.0, 0.8, 0.6).normalize(), 1.0, [1.5e9; 3])
        }
        fn describe(&self, _: &mut Metadata) {}
    }

    #[test]
    fn no_cover_changes_nothing_and_full_cover_hides_the_sun() {
        let clear = CloudySky::new(
            Box::new(Flat),
            CloudLayer {
                coverage: 0.0,
                ..CloudLayer::default()
            },
        );
        assert_eq!(clear.radiance(Vec3::Y), [1000.0, 2000.0, 4000.0]);
        assert_eq!(clear.sun().radiance_rgb, Flat.sun().radiance_rgb);
        let full = CloudySky::new(
            Box::new(Flat),
            CloudLayer {
                coverage: 1.0,
                ..CloudLayer::default()
            },
        );
        assert!(full.sun().luminance_cdm2() < 1e-6 * Flat.sun().luminance_cdm2());
        // Overcast: grey, not blue.
        let z = full.radiance(Vec3::new(0.3, 0.9, 0.1).normalize());
        assert!(z[2] / z[0] < 2.0, "{z:?}");
    }

    #[test]
    fn coverage_fraction_is_roughly_what_was_asked() {
        for coverage in [0.2, 0.5, 0.8] {
            let sky = CloudySky::new(
                Box::new(Flat),
                CloudLayer {
                    coverage,
                    ..CloudLayer::default()
                },
            );
            let n = 4000;
            let covered = (0..n)
                .filter(|k| {
                    let p = Vec2::new((*k % 63) as f32 * 917.0, (*k / 63) as f32 * 1311.0);
                    sky.mask(p, 0.5) > 0.5
                })
                .count() as f64
                / n as f64;
            assert!((covered - coverage).abs() < 0.2, "{coverage}: {covered}");
        }
    }
}
