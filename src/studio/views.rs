//! The window's viewports on the GPU: the shared [`Renderer`] (made on the first frame from
//! eframe's device), one set of offscreen [`Targets`] per scene registered as an egui texture,
//! and the frame: upload what changed (sky, scenes with their lightmaps), prepare, encode every
//! view, wait. Draws only when the state says something changed.

use std::time::Instant;

use eframe::{egui, egui_wgpu, wgpu};

use super::metering;
use super::readback::read_hdr;
use super::renderer::{GpuScene, Renderer, Targets};
use super::session::{SceneVariant, ev100, frame_inputs, joint_bounds};
use super::state::{STUDIO_BANDS, StudioState};

/// One viewport: its targets and the egui texture showing their output.
pub struct View {
    targets: Targets,
    /// The texture egui draws.
    pub texture: egui::TextureId,
}

/// The renderer and the viewports.
#[derive(Default)]
pub struct Views {
    renderer: Option<Renderer>,
    /// One per scene (main, split).
    pub views: Vec<View>,
}

impl Views {
    /// Whether the wireframe overlay is available (false before the first frame).
    pub fn has_wireframe(&self) -> bool {
        self.renderer.as_ref().is_some_and(Renderer::has_wireframe)
    }

    /// Renders `state`'s scenes into the views' textures (`size` points each at `ppp` pixels
    /// per point) if anything changed: (re)makes the renderer and targets as needed, uploads
    /// a new sky and changed scenes.
    pub fn render(
        &mut self,
        state: &mut StudioState,
        render_state: &egui_wgpu::RenderState,
        size: egui::Vec2,
        ppp: f32,
    ) {
        let device = &render_state.device;
        let queue = &render_state.queue;
        let renderer = self.renderer.get_or_insert_with(|| {
            let wire = device
                .features()
                .contains(wgpu::Features::POLYGON_MODE_LINE);
            Renderer::new(device, queue, wire)
        });
        if self.views.is_empty()
            || self.views.len() != state.scenes.len()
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
            for _ in 0..state.scenes.len() {
                let targets = renderer.targets(device, w, h);
                let texture = egui_renderer.register_native_texture(
                    device,
                    &targets.output_view,
                    wgpu::FilterMode::Linear,
                );
                self.views.push(View { targets, texture });
            }
            state.frame_dirty = true;
        }
        if let Some(sky) = &state.sky
            && state.sky_upload
        {
            renderer.set_sky(device, queue, sky.width, &sky.pixels);
            state.sky_upload = false;
        }
        for s in &mut state.scenes {
            if s.upload || s.gpu.is_none() {
                let baked = s.variant.baked.as_ref();
                let mut gpu =
                    renderer.upload_with_lightmaps(device, queue, &s.variant.render, baked);
                if let Some(b) = baked
                    && !b.sun_layer_for(state.sky.as_ref().map(|k| k.sun.direction))
                {
                    gpu.invalidate_sun_lightmap();
                }
                if state.settings.sky_term == crate::studio::settings::SkyTerm::Transfer {
                    gpu.drop_sky_lightmap();
                }
                s.gpu = Some(gpu);
                s.upload = false;
                state.frame_dirty = true;
            }
        }
        if !state.frame_dirty {
            return;
        }
        let Some(sky) = &state.sky else {
            return;
        };
        let start = Instant::now();
        let variants: Vec<&SceneVariant> = state.scenes.iter().map(|s| &s.variant).collect();
        let bounds = joint_bounds(&variants);
        let aspect = size.x / size.y.max(1.0);
        let gpus: Vec<&GpuScene> = state.scenes.iter().filter_map(|s| s.gpu.as_ref()).collect();
        // Drawn at the last metered EV100 (or the first guess), metered on the main view and
        // drawn again until settled (`metering`): the exposure of the picture shown.
        let mut ev = ev100(&state.settings, sky, state.metered_ev100);
        let mut metered = None;
        for _ in 0..metering::MAX_DRAWS {
            let inputs = frame_inputs(
                &state.settings,
                sky,
                &state.camera,
                aspect,
                bounds,
                STUDIO_BANDS * STUDIO_BANDS,
                ev,
            );
            renderer.prepare(queue, &gpus, &inputs);
            let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("StudioApp::frame"),
            });
            for (gpu, view) in gpus.iter().zip(&self.views) {
                renderer.encode(&mut encoder, gpu, &view.targets, &inputs);
            }
            queue.submit([encoder.finish()]);
            let _ = device.poll(wgpu::PollType::wait_indefinitely());
            let Some(main) = self
                .views
                .first()
                .filter(|_| metering::is_metered(&state.settings))
            else {
                break;
            };
            let t = &main.targets;
            let Ok(hdr) = read_hdr(device, queue, &t.hdr, t.width, t.height) else {
                break;
            };
            let m = metering::meter_view(&hdr, inputs.exposure_scale, state.settings.ev_comp);
            metered = Some((m, t.width, t.height));
            if metering::settled(ev, m) {
                break;
            }
            ev = m;
        }
        if let Some((m, w, h)) = metered {
            state.metered_ev100 = Some(m);
            state.metered_size = (w, h);
        }
        state.last_frame_ms = start.elapsed().as_secs_f64() * 1e3;
        state.frames_rendered += 1;
        state.frame_dirty = false;
    }
}
