//! [`Lightmaps`], a bake's result: the sun, sky and bounce layers (RGB irradiance, Y in lux,
//! atlas-sized), what the sky layer traced, and [`direct_key`], the fingerprint of the light and
//! options its direct layers were made under; with each phase's timings.

use super::irradiance::SkyLight;
use super::options::BakeOptions;

/// Baked layers, one RGB irradiance image per term, atlas-sized, dilated.
#[derive(Debug, Clone)]
pub struct Lightmaps {
    /// Width, texels.
    pub width: usize,
    /// Height, texels.
    pub height: usize,
    /// Direct sun.
    pub sun: Vec<[f32; 3]>,
    /// Direct sky.
    pub sky: Vec<[f32; 3]>,
    /// Bounced (indirect light of both).
    pub bounce: Vec<[f32; 3]>,
    /// Bounce iterations run.
    pub bounce_iterations: usize,
    /// Per texel (texel order): whether the sky layer traced it (the others were interpolated,
    /// [`super::sparse`]); empty when the sky layer was not baked. A derived bake reuses a texel's sky
    /// only where it was traced ([`super::incremental`]).
    pub sky_traced: Vec<bool>,
    /// Per texel, `⌈sky_samples / 64⌉` words: bit `i` set when the texel's sky ray `i` was
    /// blocked (traced texels only). A derived bake tests only the open rays, and only against
    /// the added parts.
    pub sky_blocked: Vec<u64>,
    /// What the sun and sky layers depend on besides the geometry ([`direct_key`]): a derived
    /// bake refuses a base baked under another light or with other samples. 0 after a sun-only
    /// re-bake (its layers are then of two lights).
    pub direct_key: u64,
    /// Wall time of each phase.
    pub timings: BakeTimings,
}

/// Wall seconds per phase of a bake (for reports and benchmarks).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct BakeTimings {
    /// Sun layer.
    pub sun_s: f64,
    /// Sky layer.
    pub sky_s: f64,
    /// Texels whose sky was traced (the others interpolated, [`super::sparse`]).
    pub sky_texels_traced: usize,
    /// Texels whose sun value was taken from the base's bake instead of traced (a hypothesis
    /// derived from its base, [`super::incremental`]; 0 in a full bake). The rest were recomputed.
    pub sun_texels_reused: usize,
    /// Of the `sky_texels_traced`, those whose rays were answered from the base's bake (the
    /// base's blocked rays, the open ones tested against the added parts alone).
    pub sky_texels_reused: usize,
    /// Each bounce iteration.
    pub bounce_s: Vec<f64>,
    /// Texels traced in each bounce iteration.
    pub bounce_texels_traced: Vec<usize>,
}

impl Lightmaps {
    /// sun + sky + bounce.
    pub fn total(&self) -> Vec<[f32; 3]> {
        (0..self.sun.len())
            .map(|i| [0, 1, 2].map(|c| self.sun[i][c] + self.sky[i][c] + self.bounce[i][c]))
            .collect()
    }
}

/// A fingerprint of what the sun and sky layers depend on besides the geometry: the light
/// (sun and panorama) and the direct options (samples, seed, sky sparsity).
pub fn direct_key(light: &SkyLight, options: &BakeOptions) -> u64 {
    use std::hash::{Hash, Hasher};
    let mut h = std::collections::hash_map::DefaultHasher::new();
    let sun = &light.sun;
    let s = options.sky_sparsity;
    (
        options.sun_samples,
        options.sky_samples,
        options.seed,
        s.stride,
    )
        .hash(&mut h);
    for x in [s.tolerance, s.noise]
        .into_iter()
        .chain(sun.direction.to_array())
    {
        x.to_bits().hash(&mut h);
    }
    for x in [sun.angular_radius_rad, sun.solid_angle_sr, sun.limb.u]
        .into_iter()
        .chain(sun.radiance_rgb)
    {
        x.to_bits().hash(&mut h);
    }
    let p = &light.panorama;
    (p.width(), p.height()).hash(&mut h);
    for px in p.pixels() {
        px.map(f32::to_bits).hash(&mut h);
    }
    h.finish()
}
