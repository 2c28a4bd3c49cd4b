//! The studio's state apart from egui: what is shown (settings, camera), the live sky, the
//! loaded scenes with their GPU data and background jobs, the day-lapse, what must be redone
//! (dirty flags) and the status line. The window's panels edit it; [`super::orchestra`] runs its
//! jobs; [`super::views`] draws it; [`super::export`] writes it out.

use std::sync::Arc;
use std::time::Instant;

use super::camera::{self, Camera, CameraPreset};
use super::jobs::{Baked, Job};
use super::renderer::GpuScene;
use super::session::SceneVariant;
use super::settings::StudioSettings;
use super::sky_light::LiveSky;
use crate::bake::{BakeScene, Lightmaps};
use crate::prt::Transfer;

/// SH bands of the studio's sky and transfer.
pub const STUDIO_BANDS: usize = 3;

/// One scene variant with its GPU data and jobs.
pub struct ViewScene {
    /// The variant.
    pub variant: SceneVariant,
    /// Its upload (None until the first frame after a load).
    pub(super) gpu: Option<GpuScene>,
    /// The running DSR of its receivers.
    pub(super) dsr: Option<Job<Transfer>>,
    /// The running lightmap bake.
    pub(super) bake: Option<Job<Baked>>,
    /// The variant changed since its upload.
    pub(super) upload: bool,
}

/// The day-lapse: the clock advancing by itself.
pub struct DayLapse {
    /// Speed, local minutes per second (None: stopped).
    pub speed: Option<f64>,
    /// When the clock last advanced.
    pub last_tick: Instant,
}

/// The studio's state.
pub struct StudioState {
    /// What is shown.
    pub settings: StudioSettings,
    /// The live sky (None until the first compute, or after an error).
    pub sky: Option<LiveSky>,
    /// Counts the skies computed: a view of the sky (the probe panel) redraws when it changes.
    pub sky_version: u64,
    /// The last sky error, shown in the panel.
    pub sky_error: Option<String>,
    /// Loaded scenes: [main] or [main, split].
    pub scenes: Vec<ViewScene>,
    /// Current camera.
    pub camera: Camera,
    /// Camera presets of the scene.
    pub cameras: Vec<CameraPreset>,
    /// The day-lapse.
    pub daylapse: DayLapse,
    /// The running export.
    pub(super) export: Option<Job<String>>,
    /// The status line (last result or error).
    pub status: String,
    /// The texel density the next "bake lightmaps" uses, texels per metre.
    pub texels_choice: f32,
    /// Frames rendered so far (tests watch it).
    pub frames_rendered: u64,
    /// Milliseconds of the last frame (encode + GPU wait).
    pub last_frame_ms: f64,
    /// The auto-exposure the main view last metered to (`super::metering`), EV100.
    pub metered_ev100: Option<f64>,
    /// The size, pixels, of the view it was metered on.
    pub metered_size: (u32, u32),
    /// The sky must be recomputed.
    pub(super) sky_dirty: bool,
    /// The sky must be uploaded to the renderer.
    pub(super) sky_upload: bool,
    /// The views must be redrawn.
    pub(super) frame_dirty: bool,
    /// The last full bake of a present state (scene, texel density, scene and layers): a
    /// hypothesis switched to from it is derived from it (`bake::incremental`).
    pub(super) base_bake: Option<(String, f32, Arc<BakeScene>, Lightmaps)>,
    /// The default coarse bake has been refined once (progressive lighting).
    pub(super) refined: bool,
}

impl StudioState {
    /// The state for `settings`, before any scene or sky is loaded.
    pub(super) fn empty(settings: StudioSettings) -> StudioState {
        let texels_choice = if settings.texels_per_m > 0.0 {
            settings.texels_per_m
        } else {
            2.0
        };
        StudioState {
            settings,
            sky: None,
            sky_version: 0,
            sky_error: None,
            scenes: Vec::new(),
            camera: Camera::looking(glam::Vec3::new(60.0, 40.0, 60.0), glam::Vec3::ZERO),
            cameras: Vec::new(),
            daylapse: DayLapse {
                speed: None,
                last_tick: Instant::now(),
            },
            export: None,
            status: String::new(),
            texels_choice,
            frames_rendered: 0,
            last_frame_ms: 0.0,
            metered_ev100: None,
            metered_size: (0, 0),
            sky_dirty: true,
            sky_upload: true,
            frame_dirty: true,
            base_bake: None,
            refined: false,
        }
    }

    /// Loads the scenes and computes the sky of `settings` (the camera of the settings, else
    /// the scene's first preset).
    pub fn new(settings: StudioSettings) -> StudioState {
        let mut state = StudioState::empty(settings);
        // The sky first: loading the scenes starts their coarse bake, which is lit by it (with
        // no sky yet the bake would not start and the studio would show no bounced light).
        state.recompute_sky();
        state.load_scenes();
        if let Some(c) = state.settings.camera {
            state.camera = c;
        }
        state
    }

    /// Whether every scene shows all its lighting terms: no DSR runs and, unless the texel
    /// density is 0, a bake has arrived (a refinement may still run in the background).
    pub fn lighting_complete(&self) -> bool {
        self.scenes.iter().all(|s| {
            s.dsr.is_none()
                && (self.settings.texels_per_m <= 0.0
                    || (s.variant.baked.is_some() || s.bake.is_none()))
        })
    }

    /// Marks the views for redrawing.
    pub fn redraw(&mut self) {
        self.frame_dirty = true;
    }

    /// Sets the local time and recomputes the sky.
    pub fn set_minutes(&mut self, minutes: f64) {
        self.settings.minutes = minutes.rem_euclid(24.0 * 60.0);
        self.recompute_sky();
    }

    /// Switches the main hypothesis and reloads.
    pub fn set_hypothesis(&mut self, hypothesis: Option<String>) {
        self.settings.hypothesis = hypothesis;
        self.load_scenes();
    }

    /// Advances the clock by the day-lapse's speed × the time since the last tick (at most
    /// half a second of it).
    pub fn tick_daylapse(&mut self) {
        if let Some(speed) = self.daylapse.speed {
            let dt = self.daylapse.last_tick.elapsed().as_secs_f64().min(0.5);
            self.daylapse.last_tick = Instant::now();
            self.set_minutes(self.settings.minutes + speed * dt);
        }
    }

    /// Saves the current camera as `name` among the scene's saved cameras (and its presets).
    pub fn save_camera(&mut self, name: &str) {
        let name = name.trim().to_string();
        let Some(path) = camera::saved_cameras_path(&self.settings.scene) else {
            self.status = "no config directory ($HOME) to save cameras in".into();
            return;
        };
        let mut saved = camera::load_saved(&path).unwrap_or_default();
        saved.retain(|c| c.name != name);
        saved.push(CameraPreset {
            name: name.clone(),
            camera: self.camera,
        });
        self.status = match camera::save(&path, &saved) {
            Ok(()) => {
                self.cameras.retain(|c| c.name != name);
                self.cameras.push(CameraPreset {
                    name,
                    camera: self.camera,
                });
                format!("camera saved to {}", path.display())
            }
            Err(e) => e,
        };
    }
}
