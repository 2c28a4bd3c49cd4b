//! The eframe application: the controls (left), the viewport (centre; two side by side in split
//! view), the probe panel (right) and the job bar (bottom). The viewport is the shared
//! [`Renderer`] drawing offscreen into a texture that egui shows, so the window, `velum render`
//! and the tests run the same passes. Repaints only when something changed (lavapipe needs
//! ~70–100 ms for the theatre); background jobs (DSR, bakes, exports) never block the UI.

use std::sync::Arc;
use std::time::Instant;

use eframe::{egui, egui_wgpu, wgpu};

use super::camera::{self, Camera, CameraPreset};
use super::compass::{self, PathPoint};
use super::jobs::{Baked, Job, bake_layers, derive_layers, progressive_dsr};
use super::renderer::{GpuScene, Layer, Renderer, Targets};
use super::session::{
    FALSE_COLOUR_LOG10_LUX, SceneVariant, camera_presets, dsr_options, ev100, frame_inputs,
    joint_bounds,
};
use super::settings::{Exposure, StudioSettings, format_minutes};
use super::sky_light::{LiveSky, PREVIEW_WIDTH};
use crate::bake::{BakeOptions, BakeScene, Lightmaps, SkyLight};
use crate::hdr::tonemap::{Operator, tonemap_to_srgb8};
use crate::panorama::Panorama;
use crate::prt::Transfer;

/// SH bands of the studio's sky and transfer.
pub const STUDIO_BANDS: usize = 3;

/// One scene variant with its GPU data and jobs.
pub struct ViewScene {
    /// The variant.
    pub variant: SceneVariant,
    gpu: Option<GpuScene>,
    dsr: Option<Job<Transfer>>,
    bake: Option<Job<Baked>>,
    upload: bool,
}

struct View {
    targets: Targets,
    texture: egui::TextureId,
}

/// The studio application.
pub struct StudioApp {
    /// What is shown.
    pub settings: StudioSettings,
    /// The live sky (None until the first compute, or after an error).
    pub sky: Option<LiveSky>,
    /// The last sky error, shown in the panel.
    pub sky_error: Option<String>,
    /// Loaded scenes: [main] or [main, split].
    pub scenes: Vec<ViewScene>,
    /// Current camera.
    pub camera: Camera,
    /// Camera presets of the scene.
    pub cameras: Vec<CameraPreset>,
    renderer: Option<Renderer>,
    views: Vec<View>,
    sky_dirty: bool,
    sky_upload: bool,
    frame_dirty: bool,
    /// Frames rendered so far (tests watch it).
    pub frames_rendered: u64,
    /// Milliseconds of the last frame (encode + GPU wait).
    pub last_frame_ms: f64,
    /// Day-lapse speed, local minutes per second (None: stopped).
    pub daylapse: Option<f64>,
    last_tick: Instant,
    path: Vec<PathPoint>,
    path_key: (String, String),
    probe_textures: Option<(egui::TextureHandle, egui::TextureHandle)>,
    export: Option<Job<String>>,
    status: String,
    new_camera_name: String,
    quit_at: Option<Instant>,
    texels_choice: f32,
    screenshot_to: Option<std::path::PathBuf>,
    screenshot_requested: bool,
    date_text: String,
    screenshots: std::sync::Arc<std::sync::Mutex<Vec<std::sync::Arc<egui::ColorImage>>>>,
    started: Instant,
    /// The last full bake of a present state (scene, texel density, scene and layers): a
    /// hypothesis switched to from it is derived from it (`bake::incremental`).
    base_bake: Option<(String, f32, Arc<BakeScene>, Lightmaps)>,
}

/// Whether a variant is the present state (what hypotheses are derived from).
fn is_present_state(hypothesis: &Option<String>) -> bool {
    hypothesis.as_deref().is_none_or(|h| h == "present-state")
}

impl StudioApp {
    /// Builds the app for `settings`; the GPU objects are made on the first frame.
    pub fn new(settings: StudioSettings) -> StudioApp {
        let texels_choice = if settings.texels_per_m > 0.0 {
            settings.texels_per_m
        } else {
            2.0
        };
        let mut app = StudioApp {
            settings,
            sky: None,
            sky_error: None,
            scenes: Vec::new(),
            base_bake: None,
            camera: Camera::looking(glam::Vec3::new(60.0, 40.0, 60.0), glam::Vec3::ZERO),
            cameras: Vec::new(),
            renderer: None,
            views: Vec::new(),
            sky_dirty: true,
            sky_upload: true,
            frame_dirty: true,
            frames_rendered: 0,
            last_frame_ms: 0.0,
            daylapse: None,
            last_tick: Instant::now(),
            path: Vec::new(),
            path_key: (String::new(), String::new()),
            probe_textures: None,
            export: None,
            status: String::new(),
            new_camera_name: String::new(),
            quit_at: None,
            texels_choice,
            screenshot_to: None,
            screenshot_requested: false,
            date_text: String::new(),
            screenshots: Default::default(),
            started: Instant::now(),
        };
        app.load_scenes();
        if let Some(c) = app.settings.camera {
            app.camera = c;
        }
        app.recompute_sky();
        app
    }

    /// Closes the window after `seconds` (smoke tests).
    pub fn quit_after(mut self, seconds: Option<f64>) -> StudioApp {
        self.quit_at = seconds.map(|s| Instant::now() + std::time::Duration::from_secs_f64(s));
        self
    }

    /// Takes a screenshot of the whole window into `path` once the viewport has rendered, then
    /// closes the window (README pictures, the Xvfb smoke test).
    pub fn screenshot_and_quit(mut self, path: Option<std::path::PathBuf>) -> StudioApp {
        self.screenshot_to = path;
        self
    }

    /// (Re)loads the main scene and, in split view, the second hypothesis.
    pub fn load_scenes(&mut self) {
        for s in &self.scenes {
            if let Some(j) = &s.dsr {
                j.cancel();
            }
            if let Some(j) = &s.bake {
                j.cancel();
            }
        }
        self.scenes.clear();
        let mut wanted = vec![self.settings.hypothesis.clone()];
        if let Some(h) = &self.settings.split_hypothesis {
            wanted.push(Some(h.clone()));
        }
        for h in wanted {
            match SceneVariant::load(&self.settings.scene, h.as_deref(), STUDIO_BANDS) {
                Ok(variant) => {
                    let mut scene = ViewScene {
                        variant,
                        gpu: None,
                        dsr: None,
                        bake: None,
                        upload: true,
                    };
                    if self.settings.prt_rays > 0 {
                        scene.dsr = Some(start_dsr(&scene.variant, self.settings.prt_rays));
                    }
                    self.scenes.push(scene);
                }
                Err(e) => self.status = format!("scene: {e:#}"),
            }
        }
        if let Some(first) = self.scenes.first() {
            self.cameras = camera_presets(&self.settings.scene, &first.variant.render);
            if self.settings.camera.is_none()
                && let Some(p) = self.cameras.first()
            {
                self.camera = p.camera;
            }
        }
        if self.settings.texels_per_m > 0.0 {
            self.start_bakes(false);
        }
        self.frame_dirty = true;
    }

    /// Recomputes the live sky for the current settings (the time slider's path: ≤ 100 ms at
    /// the preview width is the goal).
    pub fn recompute_sky(&mut self) {
        self.sky_dirty = false;
        let sky = self
            .settings
            .resolve_sky()
            .and_then(|r| LiveSky::compute(&r, PREVIEW_WIDTH, STUDIO_BANDS));
        match sky {
            Ok(sky) => {
                let moved = self
                    .sky
                    .as_ref()
                    .is_none_or(|old| old.sun.direction != sky.sun.direction);
                self.sky = Some(sky);
                self.sky_error = None;
                self.probe_textures = None;
                self.sky_upload = true;
                self.frame_dirty = true;
                if moved {
                    self.sun_moved();
                }
            }
            Err(e) => self.sky_error = Some(format!("{e:#}")),
        }
    }

    fn sun_moved(&mut self) {
        let Some(renderer) = &self.renderer else {
            return;
        };
        let mut rebake = false;
        for s in &mut self.scenes {
            if let (Some(gpu), Some(b)) = (&mut s.gpu, &s.variant.baked) {
                let now = self.sky.as_ref().map(|k| k.sun.direction);
                if now != Some(b.sun_direction) {
                    renderer.invalidate_sun_lightmap(gpu);
                    rebake = true;
                }
            }
        }
        if rebake && self.settings.texels_per_m > 0.0 {
            self.start_bakes(true);
        }
    }

    /// Starts the background bakes of every scene (`sun_only`: re-bake the sun layer only).
    fn start_bakes(&mut self, sun_only: bool) {
        let Some(sky) = &self.sky else {
            return;
        };
        let Ok(panorama) = Panorama::from_pixels(sky.width, sky.width / 2, sky.pixels.clone())
        else {
            return;
        };
        for s in &mut self.scenes {
            if s.bake.is_some() {
                // One at a time; a finished one re-checks the sun.
                continue;
            }
            let light = SkyLight {
                panorama: panorama.clone(),
                sun: sky.sun,
            };
            let previous = if sun_only {
                s.variant
                    .baked
                    .as_ref()
                    .map(|b| (b.scene.clone(), b.maps.clone()))
            } else {
                None
            };
            let mesh = s.variant.mesh.clone();
            let texels = self.settings.texels_per_m;
            let options = BakeOptions {
                bounces: self.settings.bounces,
                ..BakeOptions::default()
            };
            let base = match &self.base_bake {
                Some((scene, t, base, maps))
                    if previous.is_none()
                        && !is_present_state(&s.variant.hypothesis)
                        && *scene == self.settings.scene
                        && *t == texels =>
                {
                    Some((base.clone(), maps.clone()))
                }
                _ => None,
            };
            let label = if previous.is_some() {
                "sun re-bake"
            } else if base.is_some() {
                "lightmap bake (from the present state)"
            } else {
                "lightmap bake"
            };
            s.bake = Some(Job::spawn(label, move |p| match base {
                Some(base) => derive_layers(&mesh, &light, texels, &options, base, p),
                None => bake_layers(&mesh, &light, texels, &options, previous, p),
            }));
        }
    }

    fn poll_jobs(&mut self) {
        let mut sun_check = false;
        for s in &mut self.scenes {
            if let Some(job) = &mut s.dsr
                && let Some(result) = job.take()
            {
                match result {
                    Ok(t) => {
                        let label = format!(
                            "DSR {} rays (receivers), DUO (occluders)",
                            self.settings.prt_rays
                        );
                        s.variant.set_transfer(t, label);
                        s.upload = true;
                    }
                    Err(e) => self.status = format!("PRT: {e}"),
                }
                s.dsr = None;
            }
            if let Some(job) = &mut s.bake
                && let Some(result) = job.take()
            {
                match result {
                    Ok(b) => {
                        if is_present_state(&s.variant.hypothesis) && b.maps.direct_key != 0 {
                            self.base_bake = Some((
                                self.settings.scene.clone(),
                                self.settings.texels_per_m,
                                b.scene.clone(),
                                b.maps.clone(),
                            ));
                        }
                        s.variant.set_baked(b);
                        s.upload = true;
                        sun_check = true;
                    }
                    Err(e) => self.status = format!("bake: {e}"),
                }
                s.bake = None;
            }
        }
        if let Some(job) = &mut self.export
            && let Some(result) = job.take()
        {
            self.status = match result {
                Ok(m) => m,
                Err(e) => format!("export failed: {e}"),
            };
            self.export = None;
        }
        if sun_check {
            self.frame_dirty = true;
            self.sun_moved();
        }
    }

    fn busy(&self) -> bool {
        self.export.is_some()
            || self.daylapse.is_some()
            || self
                .scenes
                .iter()
                .any(|s| s.dsr.is_some() || s.bake.is_some())
    }

    /// Renders the views into their textures if anything changed.
    fn render_views(&mut self, render_state: &egui_wgpu::RenderState, size: egui::Vec2, ppp: f32) {
        let device = &render_state.device;
        let queue = &render_state.queue;
        let renderer = self.renderer.get_or_insert_with(|| {
            let wire = device
                .features()
                .contains(wgpu::Features::POLYGON_MODE_LINE);
            Renderer::new(device, queue, wire)
        });
        if self.views.is_empty()
            || self.views.len() != self.scenes.len()
            || self.views[0].targets.width != (size.x * ppp) as u32
            || self.views[0].targets.height != (size.y * ppp) as u32
        {
            let (w, h) = (
                ((size.x * ppp) as u32).max(16),
                ((size.y * ppp) as u32).max(16),
            );
            let mut egui_renderer = render_state.renderer.write();
            let old: Vec<egui::TextureId> = self.views.drain(..).map(|v| v.texture).collect();
            for id in old {
                egui_renderer.free_texture(&id);
            }
            for _ in 0..self.scenes.len() {
                let targets = renderer.targets(device, w, h);
                let texture = egui_renderer.register_native_texture(
                    device,
                    &targets.output_view,
                    wgpu::FilterMode::Linear,
                );
                self.views.push(View { targets, texture });
            }
            self.frame_dirty = true;
        }
        if let Some(sky) = &self.sky
            && self.sky_upload
        {
            renderer.set_sky(device, queue, sky.width, &sky.pixels);
            self.sky_upload = false;
        }
        for s in &mut self.scenes {
            if s.upload || s.gpu.is_none() {
                let baked = s.variant.baked.as_ref();
                let mut gpu = renderer.upload_with_lightmaps(
                    device,
                    queue,
                    &s.variant.render,
                    baked.map(|b| &b.maps),
                );
                if let Some(b) = baked {
                    let current = self.sky.as_ref().map(|k| k.sun.direction);
                    if current != Some(b.sun_direction) {
                        renderer.invalidate_sun_lightmap(&mut gpu);
                    }
                }
                s.gpu = Some(gpu);
                s.upload = false;
                self.frame_dirty = true;
            }
        }
        if !self.frame_dirty {
            return;
        }
        let Some(sky) = &self.sky else {
            return;
        };
        let start = Instant::now();
        let variants: Vec<&SceneVariant> = self.scenes.iter().map(|s| &s.variant).collect();
        let bounds = joint_bounds(&variants);
        let aspect = size.x / size.y.max(1.0);
        let inputs = frame_inputs(
            &self.settings,
            sky,
            &self.camera,
            aspect,
            bounds,
            STUDIO_BANDS * STUDIO_BANDS,
        );
        let gpus: Vec<&GpuScene> = self.scenes.iter().filter_map(|s| s.gpu.as_ref()).collect();
        renderer.prepare(queue, &gpus, &inputs);
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("StudioApp::frame"),
        });
        for (gpu, view) in gpus.iter().zip(&self.views) {
            renderer.encode(&mut encoder, gpu, &view.targets, &inputs);
        }
        queue.submit([encoder.finish()]);
        let _ = device.poll(wgpu::PollType::wait_indefinitely());
        self.last_frame_ms = start.elapsed().as_secs_f64() * 1e3;
        self.frames_rendered += 1;
        self.frame_dirty = false;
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

    fn controls(&mut self, ui: &mut egui::Ui) {
        let mut sky_changed = false;
        let mut scene_changed = false;
        ui.heading("Where and when");
        egui::ComboBox::from_label("site")
            .selected_text(self.settings.site.clone())
            .show_ui(ui, |ui| {
                for site in crate::site::bundled_sites() {
                    let key = site.name.clone();
                    if ui
                        .selectable_label(
                            self.settings.site == key,
                            format!(
                                "{} ({:.2}°, {:.2}°)",
                                site.title, site.latitude_deg, site.longitude_deg
                            ),
                        )
                        .clicked()
                    {
                        self.settings.site = key;
                        sky_changed = true;
                    }
                }
            });
        ui.horizontal(|ui| {
            let date_label = ui.label("date");
            let parsed = crate::time::parse_date(&self.settings.date)
                .ok()
                .and_then(|d| {
                    use chrono::Datelike;
                    jiff::civil::Date::new(d.year() as i16, d.month() as i8, d.day() as i8).ok()
                });
            if let Some(mut date) = parsed
                && ui
                    .add(
                        egui_extras::DatePickerButton::new(&mut date)
                            .id_salt("studio-date")
                            .show_icon(false),
                    )
                    .changed()
            {
                self.settings.date =
                    format!("{:04}-{:02}-{:02}", date.year(), date.month(), date.day());
                sky_changed = true;
            }
            // Typed dates cover what the calendar cannot (e.g. astronomical years).
            let response = ui
                .add(egui::TextEdit::singleline(&mut self.date_text).desired_width(96.0))
                .labelled_by(date_label.id);
            if response.lost_focus() {
                if self.date_text != self.settings.date
                    && crate::time::parse_date(&self.date_text).is_ok()
                {
                    self.settings.date = self.date_text.clone();
                    sky_changed = true;
                } else {
                    self.date_text = self.settings.date.clone();
                }
            } else if !response.has_focus() {
                self.date_text = self.settings.date.clone();
            }
        });
        let mut minutes = self.settings.minutes;
        let slider = egui::Slider::new(&mut minutes, 0.0..=(24.0 * 60.0 - 1.0))
            .text("time")
            .step_by(5.0)
            .custom_formatter(|m, _| format_minutes(m))
            .custom_parser(|t| {
                crate::time::parse_time_of_day(t)
                    .ok()
                    .map(|t| f64::from(chrono::Timelike::num_seconds_from_midnight(&t)) / 60.0)
            });
        if ui.add(slider).changed() {
            self.settings.minutes = minutes;
            sky_changed = true;
        }
        ui.horizontal(|ui| {
            let playing = self.daylapse.is_some();
            if ui
                .button(if playing {
                    "stop day-lapse"
                } else {
                    "play day-lapse"
                })
                .clicked()
            {
                self.daylapse = if playing { None } else { Some(60.0) };
                self.last_tick = Instant::now();
            }
            if let Some(speed) = &mut self.daylapse {
                ui.add(
                    egui::Slider::new(speed, 5.0..=240.0)
                        .text("min/s")
                        .logarithmic(true),
                );
            }
        });
        let key = (self.settings.site.clone(), self.settings.date.clone());
        if key != self.path_key {
            self.path = compass::sun_path(&key.0, &key.1, 10).unwrap_or_default();
            self.path_key = key;
        }
        let now = self
            .sky
            .as_ref()
            .map(|s| (s.sun_elevation_deg, s.sun_azimuth_deg));
        compass::draw(ui, &self.path, now, 150.0);
        ui.separator();
        ui.heading("Sky");
        egui::ComboBox::from_label("weather")
            .selected_text(self.settings.weather.clone())
            .show_ui(ui, |ui| {
                for w in crate::sky::weather::bundled_weather() {
                    if ui
                        .selectable_label(self.settings.weather == w.name, &w.name)
                        .clicked()
                    {
                        self.settings.weather = w.name.clone();
                        sky_changed = true;
                    }
                }
            });
        let model_text = self
            .settings
            .model
            .clone()
            .unwrap_or_else(|| "(weather's)".into());
        egui::ComboBox::from_label("model")
            .selected_text(model_text)
            .show_ui(ui, |ui| {
                if ui
                    .selectable_label(self.settings.model.is_none(), "(weather's)")
                    .clicked()
                {
                    self.settings.model = None;
                    sky_changed = true;
                }
                for m in crate::sky::models::MODEL_NAMES {
                    if m == "perez" {
                        continue;
                    }
                    if ui
                        .selectable_label(self.settings.model.as_deref() == Some(m), m)
                        .clicked()
                    {
                        self.settings.model = Some(m.to_string());
                        sky_changed = true;
                    }
                }
            });
        sky_changed |= optional_slider(
            ui,
            "turbidity",
            &mut self.settings.turbidity,
            1.0..=10.0,
            3.0,
        );
        sky_changed |= optional_slider(
            ui,
            "ground albedo",
            &mut self.settings.albedo,
            0.0..=1.0,
            0.2,
        );
        sky_changed |= optional_slider(
            ui,
            "cloud cover",
            &mut self.settings.cloud_cover,
            0.0..=1.0,
            0.0,
        );
        ui.separator();
        ui.heading("Exposure");
        let mut auto = self.settings.exposure == Exposure::Auto;
        if ui
            .checkbox(&mut auto, "auto (meter on the ground illuminance)")
            .changed()
        {
            let ev = self.sky.as_ref().map_or(14.0, |s| ev100(&self.settings, s));
            self.settings.exposure = if auto {
                Exposure::Auto
            } else {
                Exposure::Manual(ev)
            };
            self.frame_dirty = true;
        }
        if let Exposure::Manual(ev) = &mut self.settings.exposure {
            if ui
                .add(
                    egui::Slider::new(ev, -6.0..=20.0)
                        .text("EV100")
                        .step_by(0.1),
                )
                .changed()
            {
                self.frame_dirty = true;
            }
        } else if let Some(s) = &self.sky {
            ui.label(format!("EV100 {:.1}", ev100(&self.settings, s)));
        }
        egui::ComboBox::from_label("tone map")
            .selected_text(self.settings.operator.name())
            .show_ui(ui, |ui| {
                for op in [
                    Operator::Aces,
                    Operator::Agx,
                    Operator::Reinhard,
                    Operator::Linear,
                ] {
                    if ui
                        .selectable_label(self.settings.operator == op, op.name())
                        .clicked()
                    {
                        self.settings.operator = op;
                        self.frame_dirty = true;
                    }
                }
            });
        ui.separator();
        ui.heading("Scene");
        let hypotheses: Vec<String> =
            match crate::scene::preset::theatre_preset(&self.settings.scene) {
                Ok(Some(p)) => p.hypothesis.keys().cloned().collect(),
                _ => Vec::new(),
            };
        ui.label(format!("scene: {}", self.settings.scene));
        if !hypotheses.is_empty() {
            let current = self
                .settings
                .hypothesis
                .clone()
                .unwrap_or_else(|| "present-state".into());
            egui::ComboBox::from_label("hypothesis")
                .selected_text(current.clone())
                .show_ui(ui, |ui| {
                    for h in &hypotheses {
                        if ui.selectable_label(current == *h, h).clicked() {
                            self.settings.hypothesis = Some(h.clone());
                            scene_changed = true;
                        }
                    }
                });
            let mut split = self.settings.split_hypothesis.is_some();
            if ui
                .checkbox(&mut split, "split view: compare with")
                .changed()
            {
                self.settings.split_hypothesis = split.then(|| {
                    hypotheses
                        .iter()
                        .find(|h| Some(*h) != self.settings.hypothesis.as_ref())
                        .cloned()
                        .unwrap_or_else(|| hypotheses[0].clone())
                });
                scene_changed = true;
            }
            if let Some(other) = self.settings.split_hypothesis.clone() {
                egui::ComboBox::from_label("second hypothesis")
                    .selected_text(other.clone())
                    .show_ui(ui, |ui| {
                        for h in &hypotheses {
                            if ui.selectable_label(other == *h, h).clicked() {
                                self.settings.split_hypothesis = Some(h.clone());
                                scene_changed = true;
                            }
                        }
                    });
            }
        }
        egui::ComboBox::from_label("layer")
            .selected_text(self.settings.layer.label())
            .show_ui(ui, |ui| {
                for l in Layer::ALL {
                    if ui
                        .selectable_label(self.settings.layer == l, l.label())
                        .clicked()
                    {
                        self.settings.layer = l;
                        self.frame_dirty = true;
                    }
                }
            });
        if self.settings.layer == Layer::FalseColour {
            false_colour_legend(ui);
        }
        let wire_ok = self.renderer.as_ref().is_some_and(Renderer::has_wireframe);
        ui.add_enabled_ui(wire_ok, |ui| {
            if ui
                .checkbox(&mut self.settings.wireframe, "wireframe")
                .changed()
            {
                self.frame_dirty = true;
            }
        });
        ui.separator();
        ui.heading("Camera");
        let mut chosen = None;
        egui::ComboBox::from_label("view")
            .selected_text("presets")
            .show_ui(ui, |ui| {
                for p in &self.cameras {
                    if ui.selectable_label(false, &p.name).clicked() {
                        chosen = Some(p.camera);
                    }
                }
            });
        if let Some(c) = chosen {
            self.camera = c;
            self.frame_dirty = true;
        }
        ui.horizontal(|ui| {
            ui.add(
                egui::TextEdit::singleline(&mut self.new_camera_name)
                    .hint_text("name")
                    .desired_width(90.0),
            );
            if ui.button("save camera").clicked() && !self.new_camera_name.trim().is_empty() {
                self.save_camera();
            }
        });
        ui.small("drag: orbit · right/shift-drag: pan · wheel: zoom · W A S D Q E: fly");
        ui.separator();
        ui.heading("Lighting");
        ui.horizontal(|ui| {
            ui.add(
                egui::Slider::new(&mut self.texels_choice, 0.5..=10.0)
                    .text("texels/m")
                    .logarithmic(true),
            );
        });
        ui.horizontal(|ui| {
            if ui.button("bake lightmaps").clicked() {
                self.settings.texels_per_m = self.texels_choice;
                for s in &mut self.scenes {
                    s.variant.baked = None;
                }
                self.start_bakes(false);
            }
            if self.settings.texels_per_m > 0.0 && ui.button("shadow map only").clicked() {
                self.settings.texels_per_m = 0.0;
                for s in &mut self.scenes {
                    if let Some(j) = &s.bake {
                        j.cancel();
                    }
                    s.variant.baked = None;
                    s.variant
                        .set_transfer(s.variant.transfer.clone(), s.variant.transfer_label.clone());
                    s.upload = true;
                }
            }
        });
        ui.add(egui::Slider::new(&mut self.settings.bounces, 0..=4).text("bounces"));
        for s in &self.scenes {
            let name = s.variant.hypothesis.as_deref().unwrap_or("scene");
            ui.small(format!(
                "{name}: {} · sun from {}",
                s.variant.transfer_label,
                match (&s.gpu, &s.variant.baked) {
                    (Some(g), Some(_)) if g.sun_from_lightmap() => "the lightmap",
                    _ => "the shadow map",
                }
            ));
        }
        ui.separator();
        ui.heading("Export");
        ui.horizontal_wrapped(|ui| {
            if ui.button("probe (EXR, .hdr, cube, PNG)").clicked() {
                self.export_probe();
            }
            if ui.button("SH JSON").clicked() {
                self.export_sh();
            }
            if ui.button("lightmaps").clicked() {
                self.export_lightmaps();
            }
            if ui.button("screenshot").clicked() {
                self.status = "screenshot: see the next frame".into();
                self.request_screenshot(ui.ctx());
            }
            if ui.button("settings TOML").clicked() {
                let path = export_dir().join("studio-settings.toml");
                let mut s = self.settings.clone();
                s.camera = Some(self.camera);
                self.status = match s.save(&path) {
                    Ok(()) => format!("wrote {}", path.display()),
                    Err(e) => e,
                };
            }
        });
        if sky_changed {
            self.recompute_sky();
        }
        if scene_changed {
            self.load_scenes();
        }
    }

    fn save_camera(&mut self) {
        let name = self.new_camera_name.trim().to_string();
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

    fn export_probe(&mut self) {
        if self.export.is_some() {
            return;
        }
        let dir = export_dir();
        let sky = self.settings.sky_request();
        let outputs = crate::export::probe::ProbeOutputs {
            exr: dir.join("probe.exr"),
            png: Some(dir.join("probe.png")),
            hdr: Some(dir.join("probe.hdr")),
            cube: Some(dir.join("probe-cube")),
            json: Some(dir.join("probe.json")),
            ev100: None,
        };
        self.export = Some(Job::spawn("probe export", move |p| {
            p.set(0.1, "rendering the 2048×1024 probe");
            crate::export::probe::export_probe(
                &sky,
                None,
                2048,
                crate::sky::DiscMode::Burn,
                &outputs,
            )
            .map_err(|e| format!("{e:#}"))?;
            Ok(format!(
                "wrote {} (+ .hdr, .png, cube faces, .json)",
                outputs.exr.display()
            ))
        }));
    }

    fn export_sh(&mut self) {
        let Some(sky) = &self.sky else {
            return;
        };
        let path = export_dir().join("sky-sh.json");
        let json = serde_json::json!({
            "bands": sky.sh.bands,
            "convention": crate::sh::CONVENTION,
            "content": "radiance SH of the sky without the sun disc (cd/m²), preview probe",
            "coefficients": sky.sh.rgb,
            "sun_direction": sky.sun.direction.to_array(),
            "sun_normal_illuminance_lux": sky.sun.normal_illuminance_lux(),
        });
        self.status = match crate::io::atomic::write_atomically(&path, |w| {
            serde_json::to_writer_pretty(w, &json).map_err(std::io::Error::other)
        }) {
            Ok(()) => format!("wrote {}", path.display()),
            Err(e) => format!("{}: {e}", path.display()),
        };
    }

    fn export_lightmaps(&mut self) {
        let Some(b) = self.scenes.first().and_then(|s| s.variant.baked.as_ref()) else {
            self.status = "no lightmaps yet: press \"bake lightmaps\" first".into();
            return;
        };
        let dir = export_dir().join("lightmaps");
        let mut meta = crate::io::metadata::Metadata::velum();
        meta.text("scene", self.settings.scene.clone());
        self.status = match crate::bake::output::write_lightmaps(
            &dir,
            &b.maps,
            &meta,
            &serde_json::json!({}),
        ) {
            Ok(files) => format!("wrote {} files into {}", files.len(), dir.display()),
            Err(e) => format!("lightmaps: {e:#}"),
        };
    }

    fn probe_panel(&mut self, ui: &mut egui::Ui) {
        ui.heading("Probe");
        let Some(sky) = &self.sky else {
            if let Some(e) = &self.sky_error {
                ui.colored_label(egui::Color32::LIGHT_RED, e);
            }
            return;
        };
        if self.probe_textures.is_none() {
            let ev = ev100(&self.settings, sky);
            let scale = crate::hdr::exposure::exposure_scale(ev) as f32;
            let h = sky.width / 2;
            let image = |pixels: &[[f32; 3]]| {
                let rgb = tonemap_to_srgb8(pixels, scale, self.settings.operator);
                egui::ColorImage::from_rgb([sky.width, h], &rgb)
            };
            let reconstruction: Vec<[f32; 3]> = (0..h)
                .flat_map(|j| (0..sky.width).map(move |i| (i, j)))
                .map(|(i, j)| {
                    let d = crate::panorama::direction_of(i, j, sky.width, h);
                    sky.sh
                        .evaluate([f64::from(d.x), f64::from(d.y), f64::from(d.z)])
                        .map(|c| c.max(0.0) as f32)
                })
                .collect();
            let ctx = ui.ctx();
            self.probe_textures = Some((
                ctx.load_texture("probe", image(&sky.pixels), egui::TextureOptions::LINEAR),
                ctx.load_texture(
                    "probe-sh",
                    image(&reconstruction),
                    egui::TextureOptions::LINEAR,
                ),
            ));
        }
        let width = ui.available_width();
        if let Some((pano, recon)) = &self.probe_textures {
            ui.label("panorama (sun disc drawn in the viewport)");
            ui.image((pano.id(), egui::vec2(width, width / 2.0)));
            ui.label(format!("SH reconstruction, {} bands", sky.sh.bands));
            ui.image((recon.id(), egui::vec2(width, width / 2.0)));
        }
        egui::Grid::new("probe-numbers")
            .num_columns(2)
            .show(ui, |ui| {
                let mut row = |k: &str, v: String| {
                    ui.label(k);
                    ui.label(v);
                    ui.end_row();
                };
                row("sun elevation", format!("{:.2}°", sky.sun_elevation_deg));
                row("sun azimuth", format!("{:.2}°", sky.sun_azimuth_deg));
                row(
                    "E sun (horizontal)",
                    format!("{:.0} lx", sky.illuminance.e_sun_lux),
                );
                row(
                    "E sky (horizontal)",
                    format!("{:.0} lx", sky.illuminance.e_sky_lux),
                );
                row("E global", format!("{:.0} lx", sky.illuminance.e_total_lux));
                row(
                    "direct normal",
                    format!("{:.0} lx", sky.illuminance.direct_normal_lux),
                );
                row(
                    "zenith",
                    format!("{:.0} cd/m²", sky.illuminance.zenith_cdm2),
                );
                row("model", sky.model.clone());
                row("sky + SH", format!("{:.0} ms", sky.elapsed_ms));
                row("last frame", format!("{:.0} ms", self.last_frame_ms));
            });
    }

    fn job_bar(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            for s in &self.scenes {
                let name = s.variant.hypothesis.as_deref().unwrap_or("scene");
                for job in [
                    s.dsr
                        .as_ref()
                        .map(|j| (j.label.clone(), j.fraction(), j.phase(), j as &dyn Cancel)),
                    s.bake
                        .as_ref()
                        .map(|j| (j.label.clone(), j.fraction(), j.phase(), j as &dyn Cancel)),
                ]
                .into_iter()
                .flatten()
                {
                    let (label, fraction, phase, cancel) = job;
                    ui.add(
                        egui::ProgressBar::new(fraction)
                            .desired_width(160.0)
                            .text(format!("{name} {label}: {phase}")),
                    );
                    if ui.small_button("cancel").clicked() {
                        cancel.cancel_job();
                    }
                }
            }
            if let Some(j) = &self.export {
                ui.add(
                    egui::ProgressBar::new(j.fraction())
                        .desired_width(160.0)
                        .text(j.phase()),
                );
            }
            ui.label(&self.status);
        });
    }

    fn viewport(&mut self, ui: &mut egui::Ui, frame: &eframe::Frame) {
        let full = ui.available_size();
        let n = self.scenes.len().max(1) as f32;
        let size = egui::vec2((full.x / n - 4.0 * (n - 1.0)).max(16.0), full.y.max(16.0));
        if let Some(rs) = frame.wgpu_render_state() {
            let ppp = ui.ctx().pixels_per_point();
            self.render_views(rs, size, ppp);
        } else {
            ui.label("no wgpu render state: start with the wgpu renderer");
            return;
        }
        let views: Vec<(egui::TextureId, String)> = self
            .views
            .iter()
            .zip(&self.scenes)
            .map(|(v, s)| {
                let label = s
                    .variant
                    .hypothesis
                    .clone()
                    .unwrap_or_else(|| self.settings.scene.clone());
                (v.texture, label)
            })
            .collect();
        ui.horizontal(|ui| {
            for (texture, label) in views {
                let response =
                    ui.add(egui::Image::new((texture, size)).sense(egui::Sense::click_and_drag()));
                ui.painter().text(
                    response.rect.left_top() + egui::vec2(8.0, 8.0),
                    egui::Align2::LEFT_TOP,
                    label,
                    egui::FontId::proportional(14.0),
                    egui::Color32::WHITE,
                );
                self.camera_input(ui, &response);
            }
        });
    }

    fn camera_input(&mut self, ui: &egui::Ui, response: &egui::Response) {
        let d = response.drag_delta();
        let shift = ui.input(|i| i.modifiers.shift);
        if response.dragged_by(egui::PointerButton::Primary) && !shift && d != egui::Vec2::ZERO {
            self.camera.orbit(d.x * 0.3, d.y * 0.3);
            self.frame_dirty = true;
        } else if (response.dragged_by(egui::PointerButton::Secondary)
            || (shift && response.dragged_by(egui::PointerButton::Primary)))
            && d != egui::Vec2::ZERO
        {
            self.camera.pan(-d.x * 0.002, d.y * 0.002);
            self.frame_dirty = true;
        }
        if response.hovered() {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y);
            if scroll != 0.0 {
                self.camera.zoom((scroll * 0.002).clamp(-0.5, 0.5));
                self.frame_dirty = true;
            }
            let (f, r, u, dt) = ui.input(|i| {
                let k = |key| if i.key_down(key) { 1.0f32 } else { 0.0 };
                (
                    k(egui::Key::W) - k(egui::Key::S),
                    k(egui::Key::D) - k(egui::Key::A),
                    k(egui::Key::E) - k(egui::Key::Q),
                    i.stable_dt.min(0.1),
                )
            });
            if f != 0.0 || r != 0.0 || u != 0.0 {
                let speed = 15.0 * dt;
                self.camera.fly(f * speed, r * speed, u * speed);
                self.frame_dirty = true;
                ui.ctx().request_repaint();
            }
        }
    }

    fn request_screenshot(&self, ctx: &egui::Context) {
        let inbox = self.screenshots.clone();
        let repaint = ctx.clone();
        ctx.send_viewport_cmd(egui::ViewportCommand::Screenshot(
            egui::ScreenshotCallback::new(move |image| {
                if let Ok(mut v) = inbox.lock() {
                    v.push(image);
                }
                repaint.request_repaint();
            }),
        ));
    }

    fn handle_screenshot(&mut self) {
        let shots: Vec<std::sync::Arc<egui::ColorImage>> = match self.screenshots.lock() {
            Ok(mut v) => std::mem::take(&mut *v),
            Err(_) => Vec::new(),
        };
        for image in shots {
            let path = match self.screenshot_to.clone() {
                Some(p) => {
                    self.quit_at = Some(Instant::now());
                    p
                }
                None => export_dir().join("studio-screenshot.png"),
            };
            let rgb: Vec<u8> = image
                .pixels
                .iter()
                .flat_map(|p| [p.r(), p.g(), p.b()])
                .collect();
            self.status =
                match crate::io::ldr::write_png_rgb8(&path, image.size[0], image.size[1], &rgb) {
                    Ok(()) => format!("wrote {}", path.display()),
                    Err(e) => e.to_string(),
                };
        }
    }
}

trait Cancel {
    fn cancel_job(&self);
}

impl<T: Send + 'static> Cancel for Job<T> {
    fn cancel_job(&self) {
        self.cancel();
    }
}

fn start_dsr(variant: &SceneVariant, rays: usize) -> Job<Transfer> {
    let mesh = variant.mesh.clone();
    let options = dsr_options(rays, STUDIO_BANDS);
    Job::spawn("DSR", move |p| progressive_dsr(&mesh, &options, p))
}

/// Where UI exports go: `$VELUM_EXPORT_DIR`, else `./velum-export`.
pub fn export_dir() -> std::path::PathBuf {
    let dir = std::env::var_os("VELUM_EXPORT_DIR")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| std::path::PathBuf::from("velum-export"));
    let _ = std::fs::create_dir_all(&dir);
    dir
}

/// A checkbox that turns an override on (at `default`) with its slider.
fn optional_slider(
    ui: &mut egui::Ui,
    label: &str,
    value: &mut Option<f64>,
    range: std::ops::RangeInclusive<f64>,
    default: f64,
) -> bool {
    let mut changed = false;
    ui.horizontal(|ui| {
        let mut on = value.is_some();
        if ui.checkbox(&mut on, label).changed() {
            *value = on.then_some(default);
            changed = true;
        }
        match value {
            Some(v) => changed |= ui.add(egui::Slider::new(v, range)).changed(),
            None => {
                ui.weak("(weather's)");
            }
        }
    });
    changed
}

/// The false-colour scale: the shader's Turbo map over log10 lux.
fn false_colour_legend(ui: &mut egui::Ui) {
    let (lo, hi) = FALSE_COLOUR_LOG10_LUX;
    let (response, painter) =
        ui.allocate_painter(egui::vec2(ui.available_width(), 28.0), egui::Sense::hover());
    let r = response.rect;
    let steps = 64;
    for k in 0..steps {
        let t = k as f32 / steps as f32;
        let x0 = r.left() + r.width() * t;
        let x1 = r.left() + r.width() * (t + 1.0 / steps as f32);
        let c = turbo(t + 0.5 / steps as f32);
        painter.rect_filled(
            egui::Rect::from_min_max(egui::pos2(x0, r.top()), egui::pos2(x1, r.top() + 12.0)),
            0.0,
            egui::Color32::from_rgb(
                (c[0] * 255.0) as u8,
                (c[1] * 255.0) as u8,
                (c[2] * 255.0) as u8,
            ),
        );
    }
    for decade in 0..=5 {
        let t = (decade as f32 - lo) / (hi - lo);
        let x = r.left() + r.width() * t;
        painter.text(
            egui::pos2(x, r.top() + 14.0),
            egui::Align2::CENTER_TOP,
            format!("1e{decade}"),
            egui::FontId::proportional(9.0),
            ui.visuals().text_color(),
        );
    }
    ui.small("illuminance on the surface, lux (log scale)");
}

/// The Turbo colour map (polynomial fit), as `shaders/scene.wgsl`'s `turbo`.
pub fn turbo(t: f32) -> [f32; 3] {
    let t = t.clamp(0.0, 1.0);
    let v4 = [1.0, t, t * t, t * t * t];
    let v2 = [v4[2] * v4[2], v4[3] * v4[2]];
    let dot4 = |c: [f32; 4]| c[0] * v4[0] + c[1] * v4[1] + c[2] * v4[2] + c[3] * v4[3];
    let dot2 = |c: [f32; 2]| c[0] * v2[0] + c[1] * v2[1];
    [
        dot4([0.135_721_38, 4.615_392_6, -42.660_323, 132.131_08]) + dot2([-152.942_39, 59.286_38]),
        dot4([0.091_402_61, 2.194_188_4, 4.842_966_6, -14.185_033])
            + dot2([4.277_298_6, 2.829_566]),
        dot4([0.106_673_3, 12.641_946, -60.582_047, 110.362_77]) + dot2([-89.903_11, 27.348_25]),
    ]
    .map(|c| c.clamp(0.0, 1.0))
}

impl eframe::App for StudioApp {
    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        let ctx = ui.ctx().clone();
        self.poll_jobs();
        self.handle_screenshot();
        if let Some(speed) = self.daylapse {
            let dt = self.last_tick.elapsed().as_secs_f64().min(0.5);
            self.last_tick = Instant::now();
            self.set_minutes(self.settings.minutes + speed * dt);
        }
        if self.sky_dirty {
            self.recompute_sky();
        }
        egui::Panel::left("controls")
            .resizable(true)
            .default_size(300.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| self.controls(ui));
            });
        egui::Panel::right("probe")
            .resizable(true)
            .default_size(260.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| self.probe_panel(ui));
            });
        egui::Panel::bottom("jobs").show(ui, |ui| self.job_bar(ui));
        egui::CentralPanel::default().show(ui, |ui| self.viewport(ui, frame));
        if self.busy() {
            ctx.request_repaint_after(std::time::Duration::from_millis(100));
        }
        if self.screenshot_to.is_some()
            && !self.screenshot_requested
            && self.frames_rendered >= 2
            && self.started.elapsed().as_secs_f64() > 2.0
            && self
                .scenes
                .iter()
                .all(|s| s.dsr.is_none() && s.bake.is_none())
        {
            self.screenshot_requested = true;
            self.request_screenshot(&ctx);
        }
        if self.screenshot_to.is_some() {
            self.frame_dirty |= self.frames_rendered < 2;
            ctx.request_repaint_after(std::time::Duration::from_millis(100));
        }
        if let Some(t) = self.quit_at
            && Instant::now() >= t
        {
            ctx.send_viewport_cmd(egui::ViewportCommand::Close);
        } else if self.quit_at.is_some() {
            ctx.request_repaint_after(std::time::Duration::from_millis(200));
        }
    }
}

/// Opens the studio window.
pub fn run_window(
    settings: StudioSettings,
    quit_after_s: Option<f64>,
    screenshot: Option<std::path::PathBuf>,
) -> anyhow::Result<()> {
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("Velum studio")
            .with_inner_size([1400.0, 860.0]),
        renderer: eframe::Renderer::Wgpu,
        ..Default::default()
    };
    eframe::run_native(
        "Velum studio",
        options,
        Box::new(move |_cc| {
            Ok(Box::new(
                StudioApp::new(settings)
                    .quit_after(quit_after_s)
                    .screenshot_and_quit(screenshot),
            ))
        }),
    )
    .map_err(|e| anyhow::anyhow!("the studio window: {e}"))
}
