//! The sky as the studio lights with it, for one instant: a preview probe without its sun disc
//! (the background), its radiance SH (the PRT term; the sun is always its own term: docs/ARCHITECTURE.md, "Lighting terms")
//! and the sun as a light. Built by the same library calls as `velum probe` and
//! `velum sh project`; this is what a drag of the time slider recomputes.

use std::time::Instant;

use crate::sh::{ShCoefficients, project::project_panorama};
use crate::sky::probe::{Illuminance, ProbeQuality, ProbeRequest, make_probe};
use crate::sky::request::ResolvedSky;
use crate::sky::{DiscMode, SunLight};

/// Width of the studio's preview panorama (height = width / 2).
pub const PREVIEW_WIDTH: usize = 256;

/// One instant's sky light.
#[derive(Debug, Clone)]
pub struct LiveSky {
    /// Panorama width; pixels are row-major RGB cd/m², `width × width/2`, disc left out.
    pub width: usize,
    /// The panorama.
    pub pixels: Vec<[f32; 3]>,
    /// Radiance SH of the sky without the disc.
    pub sh: ShCoefficients,
    /// The sun.
    pub sun: SunLight,
    /// Sun elevation and azimuth, degrees.
    pub sun_elevation_deg: f64,
    /// Sun azimuth clockwise from north, degrees.
    pub sun_azimuth_deg: f64,
    /// What the probe delivers.
    pub illuminance: Illuminance,
    /// Model name.
    pub model: String,
    /// Milliseconds the probe and its projection took.
    pub elapsed_ms: f64,
}

impl LiveSky {
    /// Renders the preview probe of `sky` at `width` and projects `bands` SH bands.
    pub fn compute(sky: &ResolvedSky, width: usize, bands: usize) -> anyhow::Result<LiveSky> {
        let start = Instant::now();
        let probe = make_probe(&ProbeRequest {
            conditions: sky.conditions.clone(),
            model: sky.model.clone(),
            quality: ProbeQuality::Standard,
            width,
            disc: DiscMode::Omit,
        })?;
        let sh = project_panorama(&probe.panorama, bands)?;
        Ok(LiveSky {
            width: probe.panorama.width(),
            pixels: probe.panorama.pixels().to_vec(),
            sh,
            sun: probe.sun,
            sun_elevation_deg: sky.conditions.sun_elevation_deg,
            sun_azimuth_deg: sky.conditions.sun_azimuth_deg,
            illuminance: probe.illuminance,
            model: sky.model.clone(),
            elapsed_ms: start.elapsed().as_secs_f64() * 1e3,
        })
    }

    /// SH coefficients as f32 RGB, at most `count`.
    pub fn sh_rgb(&self, count: usize) -> Vec<[f32; 3]> {
        self.sh
            .rgb
            .iter()
            .take(count)
            .map(|c| c.map(|v| v as f32))
            .collect()
    }

    /// Sun normal irradiance RGB (Y lux), zero below the horizon.
    pub fn sun_irradiance(&self) -> [f32; 3] {
        let above = self.sun.direction.y > -(self.sun.angular_radius_rad as f32);
        if above {
            self.sun.normal_irradiance_rgb().map(|c| c as f32)
        } else {
            [0.0; 3]
        }
    }
}
