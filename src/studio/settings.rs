//! What the studio shows, as one value: site, date and time, weather and sky model, exposure,
//! scene and hypothesis, layer and camera. It is what the controls edit, what `velum render`
//! builds from its flags, and what "save settings" writes as a preset TOML (read back with
//! `velum studio --settings FILE` or `velum render --settings FILE`).

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::camera::Camera;
use super::jobs::SUN_LAYER_MIN_TEXELS_PER_M;
use super::renderer::Layer;
use crate::hdr::tonemap::Operator;
use crate::site::PlaceRequest;
use crate::sky::request::{ResolvedSky, SkyRequest};
use crate::time::{Fold, WhenRequest};

/// Exposure: a fixed EV100 or the auto-exposure of the view (`super::metering`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", tag = "mode", content = "ev100")]
pub enum Exposure {
    /// Manual EV100.
    Manual(f64),
    /// The auto-exposure of the picture shown (`hdr::auto_exposure`: log-average luminance
    /// of the view, key 0.18, clamped percentiles, a night floor), compensated by
    /// [`StudioSettings::ev_comp`].
    Auto,
}

/// The studio's settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct StudioSettings {
    /// Site preset name or .toml path.
    pub site: String,
    /// Local date, YYYY-MM-DD (astronomical years allowed).
    pub date: String,
    /// Local time of day, minutes after midnight.
    pub minutes: f64,
    /// Weather preset name or .toml path.
    pub weather: String,
    /// Sky model (None: the weather preset's, else physical).
    pub model: Option<String>,
    /// Turbidity override.
    pub turbidity: Option<f64>,
    /// Ground albedo override.
    pub albedo: Option<f64>,
    /// Cloud cover override.
    pub cloud_cover: Option<f64>,
    /// Exposure.
    pub exposure: Exposure,
    /// Exposure compensation of the auto-exposure, stops (+ brighter).
    pub ev_comp: f64,
    /// Tone-mapping operator.
    pub operator: Operator,
    /// Scene preset or path.
    pub scene: String,
    /// Restoration hypothesis (theatre presets).
    pub hypothesis: Option<String>,
    /// Level of detail of a theatre preset (None: the preset's).
    pub lod: Option<crate::scene::theatre::Lod>,
    /// Second hypothesis for the split view (None: single view).
    pub split_hypothesis: Option<String>,
    /// Layer shown.
    pub layer: Layer,
    /// Wireframe overlay.
    pub wireframe: bool,
    /// Camera.
    pub camera: Option<Camera>,
    /// Rays per vertex of the background DSR (0: DUO only).
    pub prt_rays: usize,
    /// Lightmap texel density of the background bake (0: no bake, no bounced light). The
    /// default, [`DEFAULT_TEXELS_PER_M`], is a coarse bake made on load for the bounce layer
    /// (the sun then comes from the shadow map, which is sharper at that density).
    pub texels_per_m: f32,
    /// Bounces of the background bake.
    pub bounces: usize,
    /// Where the receivers' sky term comes from once a bake is in.
    pub sky_term: SkyTerm,
}

/// Where the receivers' sky term comes from (docs/ARCHITECTURE.md, "Lighting terms").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SkyTerm {
    /// The bake's sky layer (traced per texel, no SH band limit), relit by the per-vertex
    /// transfer's ratio `Σ T_i L_i(now) / Σ T_i L_i(baked)` as the sky changes; the transfer
    /// alone until a bake is in.
    #[default]
    Baked,
    /// The per-vertex transfer alone, `Σ T_i L_i` (three SH bands: too bright in narrow shade).
    Transfer,
}

crate::named_enum!(SkyTerm {
    Baked => "baked", "The bake's sky layer, relit by the per-vertex transfer as the sky changes";
    Transfer => "transfer", "The per-vertex transfer alone (3-band SH: too bright in narrow shade)";
});

impl Default for StudioSettings {
    fn default() -> Self {
        StudioSettings {
            site: "aspendos".into(),
            date: "2025-06-21".into(),
            minutes: 9.0 * 60.0,
            weather: "clear".into(),
            model: None,
            turbidity: None,
            albedo: None,
            cloud_cover: None,
            exposure: Exposure::Auto,
            ev_comp: 0.0,
            operator: Operator::Aces,
            scene: "aspendos".into(),
            hypothesis: Some("present-state".into()),
            lod: None,
            split_hypothesis: None,
            layer: Layer::Combined,
            wireframe: false,
            camera: None,
            prt_rays: 128,
            texels_per_m: DEFAULT_TEXELS_PER_M,
            bounces: 1,
            sky_term: SkyTerm::Baked,
        }
    }
}

/// The texel density of the bake every default picture carries, texels per metre: one texel
/// per square metre of receiver resolves bounced light (smooth: a sum over a hemisphere of
/// other surfaces) and costs about 2 s of CPU for the theatre (BENCHMARKS.md, "Default
/// lighting"); the studio then refines to [`REFINED_TEXELS_PER_M`] in the background.
pub const DEFAULT_TEXELS_PER_M: f32 = 1.0;

/// The coarse bake's sun sub-points a side over each texel (`bake::BakeOptions::sun_footprint`;
/// 1: the texel's centre; 2, the default: the mean of 2 × 2 over its footprint).
pub const FOOTPRINT: usize = 2;

/// The density the studio refines a default bake to, texels per metre.
pub const REFINED_TEXELS_PER_M: f32 = 4.0;

/// "HH:MM" of minutes after midnight.
pub fn format_minutes(minutes: f64) -> String {
    let m = minutes.clamp(0.0, 24.0 * 60.0 - 1.0).round() as i64;
    format!("{:02}:{:02}", m / 60, m % 60)
}

impl StudioSettings {
    /// The sky these settings ask for, as `velum probe` resolves it.
    pub fn sky_request(&self) -> SkyRequest {
        SkyRequest {
            place: PlaceRequest {
                site: Some(self.site.clone()),
                ..PlaceRequest::default()
            },
            when: WhenRequest {
                utc: None,
                date: Some(self.date.clone()),
                time: Some(format_minutes(self.minutes)),
                fold: Fold::Earlier,
            },
            weather: self.weather.clone(),
            model: self.model.clone(),
            turbidity: self.turbidity,
            albedo: self.albedo,
            cloud_cover: self.cloud_cover,
            ..SkyRequest::default()
        }
    }

    /// Resolves site, instant and weather into the sky (same code as `velum probe`).
    pub fn resolve_sky(&self) -> anyhow::Result<ResolvedSky> {
        self.sky_request().resolve()
    }

    /// The options of the background bake: `bounces` iterations; at a coarse density the
    /// bounce layer gathered at every lightmap texel (a third of 1 texel/m would be 3 m
    /// texels: blotches), else at the default third of the density.
    pub fn bake_options(&self) -> crate::bake::BakeOptions {
        let defaults = crate::bake::BakeOptions::default();
        crate::bake::BakeOptions {
            bounces: self.bounces,
            bounce_resolution: if self.texels_per_m < 3.0 {
                1.0
            } else {
                defaults.bounce_resolution
            },
            // Each texel's sun the mean over its footprint (2 × 2 sub-points): a point sample
            // takes or misses a tread's sunlit strip whole, and the gather copied those rows into
            // blotches on the risers above. With the receivers' sky from the sky layer the render
            // holds to `velum illuminance` with it (tests/render_radiance.rs: 29 of 248 points
            // outside 10 %, against 23 at the texel's centre; BENCHMARKS.md).
            sun_footprint: if self.texels_per_m < SUN_LAYER_MIN_TEXELS_PER_M {
                FOOTPRINT
            } else {
                1
            },
            ..defaults
        }
    }

    /// The hypothesis argument for scene loading (None for a plain mesh or present state).
    pub fn hypothesis_arg(&self) -> Option<&str> {
        self.hypothesis.as_deref()
    }

    /// Reads settings from a TOML file; unknown keys and bad values are errors naming the file.
    pub fn load(path: &Path) -> Result<StudioSettings, String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
        let settings: StudioSettings =
            toml::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
        settings
            .check()
            .map_err(|e| format!("{}: {e}", path.display()))?;
        Ok(settings)
    }

    /// Refuses an exposure outside [`crate::hdr::exposure::EV100_RANGE`] and more DSR rays
    /// than [`crate::prt::MAX_RAYS`].
    pub fn check(&self) -> Result<(), String> {
        if let Exposure::Manual(ev) = self.exposure {
            crate::hdr::exposure::check_ev100(ev).map_err(|e| format!("exposure: {e}"))?;
        }
        if !(self.ev_comp.is_finite() && (-10.0..=10.0).contains(&self.ev_comp)) {
            return Err(format!(
                "ev_comp = {}: expected a compensation of -10 to 10 stops",
                self.ev_comp
            ));
        }
        if self.prt_rays > crate::prt::MAX_RAYS {
            return Err(format!(
                "prt_rays = {}: expected 0 to {}",
                self.prt_rays,
                crate::prt::MAX_RAYS
            ));
        }
        Ok(())
    }

    /// Writes the settings as TOML, atomically.
    pub fn save(&self, path: &Path) -> Result<(), String> {
        let text = toml::to_string_pretty(self).map_err(|e| e.to_string())?;
        crate::io::atomic::write_atomically(path, |w| {
            use std::io::Write;
            w.write_all(
                format!("# Velum studio settings (velum studio --settings FILE)\n{text}")
                    .as_bytes(),
            )
        })
        .map_err(|e| format!("{}: {e}", path.display()))
    }
}

/// EV100 for `exposure` before its view is metered (or where `metered` is the view's auto
/// EV100, that): a manual EV100 as it is; auto, the one rule (`hdr::auto_exposure`) applied to
/// a grey card (albedo 0.18) under the sky's horizontal illuminance `horizontal_lux`, a first
/// guess the metering of the rendered view then corrects.
pub fn ev100_for(
    exposure: Exposure,
    ev_comp: f64,
    horizontal_lux: f64,
    metered: Option<f64>,
) -> f64 {
    match (exposure, metered) {
        (Exposure::Manual(ev), _) => ev,
        (Exposure::Auto, Some(ev)) => ev,
        (Exposure::Auto, None) => {
            let grey = (0.18 * horizontal_lux / std::f64::consts::PI) as f32;
            crate::hdr::auto_exposure::auto_ev100(&[[grey; 3]], None, ev_comp)
        }
    }
}
