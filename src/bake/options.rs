//! What a bake takes besides the scene and the light: samples per layer, bounces, the sparse
//! evaluation of the sky and bounce layers, the bounce layer's density; and their checks.

use super::error::BakeError;
use super::sparse::Sparsity;

/// Samples and bounces.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BakeOptions {
    /// Stratified samples over the solar disc per texel.
    pub sun_samples: usize,
    /// The sun layer's sub-points a side over each texel's footprint
    /// ([`super::texels::footprint_origins`]; 1: the texel's centre alone), the disc's samples
    /// shared out among them: a coarse bake's sun is then each texel's mean over its area, as
    /// the bounce it lights needs (the studio's coarse bake takes 2).
    pub sun_footprint: usize,
    /// Cosine-weighted sky rays per texel.
    pub sky_samples: usize,
    /// Gather rays per texel per bounce iteration.
    pub bounce_samples: usize,
    /// Largest number of bounce iterations (0: no bounce pass).
    pub bounces: usize,
    /// Stop iterating when an iteration adds less than this fraction of the total (luminance).
    pub tolerance: f32,
    /// Sample jitter seed.
    pub seed: u64,
    /// Sparse evaluation of the sky layer ([`super::sparse`]; stride 1: every texel).
    pub sky_sparsity: Sparsity,
    /// Sparse evaluation of each bounce iteration (on the bounce layout).
    pub bounce_sparsity: Sparsity,
    /// Texel density the bounce layer is gathered at, as a fraction of the lightmap's
    /// ([`super::bounce_grid`]; 1: at every lightmap texel; 1/3, the default: a third of the density,
    /// 1/9 of the gathers, transferred to the lightmap bilinearly within each chart).
    pub bounce_resolution: f32,
    /// Where the bounce is gathered at every lightmap texel (`bounce_resolution` ≥ 1): the
    /// spacing of the irradiance cache's records ([`super::bounce_cache`]), in texels (1.5: a
    /// record every 1.5 texels on a plane, each texel a fit over the nearest records it sees);
    /// 0, the default, gathers at every texel for itself. Off by default: on the theatre's
    /// seat rows at 1 texel/m every texel of a riser lies on one of its edges, and a record
    /// taken at the concave edge stands for the whole riser, 25 % darker than its middle
    /// (`tests/render_radiance.rs`; BENCHMARKS, "The default picture's artefacts").
    pub bounce_record_spacing: f32,
}

impl Default for BakeOptions {
    fn default() -> Self {
        BakeOptions {
            sun_samples: 64,
            sun_footprint: 1,
            sky_samples: 256,
            bounce_samples: 256,
            bounces: 1,
            tolerance: 1e-3,
            seed: 0x5EED_0001,
            sky_sparsity: Sparsity {
                stride: 2,
                tolerance: 0.1,
                noise: 2.0,
            },
            // Every texel of the coarse bounce layout: its charts are too small for the sparse
            // grid, which there costs more error than it saves (BENCHMARKS, 2026-12-13; at
            // full resolution, stride 4 was the default).
            bounce_sparsity: Sparsity {
                stride: 1,
                tolerance: 0.25,
                // Measured (BENCHMARKS, 2026-12-13): an allowance here costs the bounce layer
                // more error than the sky, whose interpolation error stays below its noise.
                noise: 0.0,
            },
            // A third of the density: 1/9 of the gathers (BENCHMARKS, 2026-12-13).
            bounce_resolution: 1.0 / 3.0,
            bounce_record_spacing: 0.0,
        }
    }
}

/// Most samples per texel of any layer.
pub const MAX_SAMPLES: usize = 1 << 16;

/// Most bounce iterations.
pub const MAX_BOUNCES: usize = 64;

impl BakeOptions {
    /// Refuses options that give an all-zero or meaningless layer (no sky or bounce samples,
    /// a sparse stride of 0, a non-finite or negative noise allowance or tolerance) or an
    /// unbounded amount of work, naming the option and its value. `sun_samples` 0 is allowed:
    /// it leaves the sun out (a sky-only bake).
    pub fn check(&self) -> Result<(), BakeError> {
        for (name, n) in [
            ("sun_samples", self.sun_samples),
            ("sky_samples", self.sky_samples),
            ("bounce_samples", self.bounce_samples),
        ] {
            let needed = match name {
                "sun_samples" => false,
                "bounce_samples" => self.bounces > 0,
                _ => true,
            };
            if (needed && n == 0) || n > MAX_SAMPLES {
                return Err(BakeError::Options(format!(
                    "{name} {n}: expected 1 to {MAX_SAMPLES} samples per texel (0 gives an all-zero layer)"
                )));
            }
        }
        if self.bounces > MAX_BOUNCES {
            return Err(BakeError::Options(format!(
                "bounces {}: expected 0 to {MAX_BOUNCES}",
                self.bounces
            )));
        }
        if !(self.tolerance.is_finite() && self.tolerance >= 0.0) {
            return Err(BakeError::Options(format!(
                "tolerance {}: expected a finite fraction ≥ 0",
                self.tolerance
            )));
        }
        for (name, sp) in [
            ("sky_sparsity", self.sky_sparsity),
            ("bounce_sparsity", self.bounce_sparsity),
        ] {
            if sp.stride == 0 || sp.stride > 64 {
                return Err(BakeError::Options(format!(
                    "{name} stride {}: expected 1 (every texel) to 64 texels",
                    sp.stride
                )));
            }
            if !(sp.noise.is_finite() && sp.noise >= 0.0) {
                return Err(BakeError::Options(format!(
                    "{name} noise {}: expected a finite allowance ≥ 0 (standard errors)",
                    sp.noise
                )));
            }
            if !(sp.tolerance.is_finite() && sp.tolerance >= 0.0) {
                return Err(BakeError::Options(format!(
                    "{name} tolerance {}: expected a finite fraction ≥ 0",
                    sp.tolerance
                )));
            }
        }
        if !(self.bounce_resolution.is_finite() && self.bounce_resolution > 0.0) {
            return Err(BakeError::Options(format!(
                "bounce resolution {}: expected a positive fraction of the texel density",
                self.bounce_resolution
            )));
        }
        if !(1..=8).contains(&self.sun_footprint) {
            return Err(BakeError::Options(format!(
                "sun footprint {}: expected 1 (the texel's centre) to 8 sub-points a side",
                self.sun_footprint
            )));
        }
        if !(self.bounce_record_spacing.is_finite()
            && (0.0..=16.0).contains(&self.bounce_record_spacing))
        {
            return Err(BakeError::Options(format!(
                "bounce record spacing {}: expected 0 (every texel gathers) to 16 texels",
                self.bounce_record_spacing
            )));
        }
        Ok(())
    }
}

pub(super) fn check(options: &BakeOptions) -> Result<(), BakeError> {
    options.check()
}
