//! Offscreen rendering with the studio's renderer: `velum render` and the GPU tests. Loads the
//! scene, computes its transfer (and lightmaps if asked) and the sky exactly as the window does,
//! renders one view and reads it back — the same pipeline, without a window.

use std::time::Instant;

use super::camera::Camera;
use super::gpu::{Gpu, describe, headless};
use super::metering;
use super::readback::{read_hdr, read_output};
use super::renderer::{FrameInputs, GpuScene, Renderer, Targets};
use super::session::{SceneVariant, default_camera, ev100, frame_inputs, joint_bounds};
use super::settings::StudioSettings;
use super::sky_light::{LiveSky, PREVIEW_WIDTH};
use super::supersample;
use crate::bake::SkyLight;
use crate::panorama::Panorama;

/// A rendered view.
pub struct Shot {
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// Tone-mapped sRGB, RGBA8.
    pub rgba8: Vec<u8>,
    /// Exposed linear HDR (before tone mapping), RGBA.
    pub hdr: Vec<[f32; 4]>,
    /// The adapter, in words.
    pub adapter: String,
    /// The inputs of the frame.
    pub inputs: FrameInputs,
    /// Milliseconds per frame (GPU submit + wait), mean over the timed frames.
    pub frame_ms: Option<f64>,
    /// Triangles drawn.
    pub triangles: u32,
    /// The EV100 it was exposed at (metered, or the manual one); `None` from
    /// [`Offscreen::shoot`], which takes its inputs' exposure as given.
    pub ev100: Option<f64>,
}

/// An offscreen renderer with its device.
pub struct Offscreen {
    /// The device.
    pub gpu: Gpu,
    /// The renderer.
    pub renderer: Renderer,
}

impl Offscreen {
    /// Opens the default adapter and builds the pipelines.
    pub fn new() -> Result<Offscreen, super::gpu::GpuError> {
        let gpu = headless()?;
        let renderer = Renderer::new(&gpu.device, &gpu.queue, gpu.wireframe);
        Ok(Offscreen { gpu, renderer })
    }

    /// The adapter in words.
    pub fn adapter(&self) -> String {
        describe(&self.gpu.adapter_info)
    }

    /// Uploads a laid-out mesh (no lightmaps).
    pub fn upload_mesh(&self, mesh: &super::render_mesh::RenderMesh) -> GpuScene {
        self.renderer
            .upload(&self.gpu.device, &self.gpu.queue, mesh)
    }

    /// Uploads a variant (with its lightmaps, if baked; the sun layer only where it is
    /// sharper than the shadow map, [`super::jobs::Baked::sun_layer_for`]).
    pub fn upload(&self, variant: &SceneVariant) -> GpuScene {
        let mut scene = self.renderer.upload_with_lightmaps(
            &self.gpu.device,
            &self.gpu.queue,
            &variant.render,
            variant.baked.as_ref(),
        );
        if let Some(b) = &variant.baked
            && !b.sun_layer_for(Some(b.sun_direction))
        {
            scene.invalidate_sun_lightmap();
        }
        scene
    }

    /// Renders `scene` with `inputs` into fresh `width` × `height` targets and reads them back;
    /// with `timed_frames` > 0 also measures that many further frames.
    pub fn shoot(
        &mut self,
        scene: &GpuScene,
        inputs: FrameInputs,
        width: u32,
        height: u32,
        timed_frames: usize,
    ) -> Result<Shot, String> {
        let targets: Targets = self.renderer.targets(&self.gpu.device, width, height);
        let device = &self.gpu.device;
        let queue = &self.gpu.queue;
        let frame = |renderer: &Renderer| -> Result<(), String> {
            renderer.prepare(queue, &[scene], &inputs);
            let mut encoder = device.create_command_encoder(&Default::default());
            renderer.encode(&mut encoder, scene, &targets, &inputs);
            queue.submit([encoder.finish()]);
            device
                .poll(eframe::wgpu::PollType::wait_indefinitely())
                .map(|_| ())
                .map_err(|e| format!("waiting for the GPU: {e}"))
        };
        frame(&self.renderer)?;
        let frame_ms = if timed_frames > 0 {
            let start = Instant::now();
            for _ in 0..timed_frames {
                frame(&self.renderer)?;
            }
            Some(start.elapsed().as_secs_f64() * 1e3 / timed_frames as f64)
        } else {
            None
        };
        let rgba8 = read_output(
            device,
            queue,
            &targets.output,
            targets.width,
            targets.height,
        )?;
        let hdr = read_hdr(device, queue, &targets.hdr, targets.width, targets.height)?;
        Ok(Shot {
            width: targets.width,
            height: targets.height,
            rgba8,
            hdr,
            adapter: self.adapter(),
            inputs,
            frame_ms,
            triangles: scene.triangle_count(),
            ev100: None,
        })
    }

    /// Uploads the sky's background panorama.
    pub fn set_sky(&mut self, sky: &LiveSky) {
        self.renderer
            .set_sky(&self.gpu.device, &self.gpu.queue, sky.width, &sky.pixels);
    }
}

/// What `velum render` asks for besides the settings.
#[derive(Debug, Clone)]
pub struct RenderRequest {
    /// Settings (scene, hypothesis, sky, exposure, layer, camera).
    pub settings: StudioSettings,
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// SH bands of sky and transfer.
    pub bands: usize,
    /// Frames to time after the first (0: none).
    pub timed_frames: usize,
    /// The final view drawn at this many times the width and height and box-filtered down
    /// ([`super::supersample`]; 1: one sample a pixel). The exposure is metered at 1.
    pub supersample: u32,
}

/// The scene and sky of `request`, prepared as the window prepares them (DSR and bake run to
/// completion here instead of in the background).
pub fn prepare(request: &RenderRequest) -> anyhow::Result<(SceneVariant, LiveSky, Camera)> {
    let s = &request.settings;
    let resolved = s.resolve_sky()?;
    let sky = LiveSky::compute(&resolved, PREVIEW_WIDTH.max(512), request.bands)?;
    let mut variant = SceneVariant::load_at(&s.scene, s.hypothesis_arg(), s.lod, request.bands)?;
    variant.compute_dsr(s.prt_rays, request.bands)?;
    if s.texels_per_m > 0.0 {
        let light = SkyLight {
            panorama: Panorama::from_pixels(sky.width, sky.width / 2, sky.pixels.clone())?,
            sun: sky.sun,
        };
        let options = s.bake_options();
        let job = super::jobs::Job::spawn("bake", {
            let mesh = variant.mesh.clone();
            let texels = s.texels_per_m;
            move |p| super::jobs::bake_layers(&mesh, &light, texels, &options, None, p)
        });
        variant.set_baked(job.wait().map_err(anyhow::Error::msg)?);
    }
    let camera = s
        .camera
        .unwrap_or_else(|| default_camera(&s.scene, &variant.render));
    Ok((variant, sky, camera))
}

/// Renders `request` headless, metering its auto-exposure on the view itself
/// ([`super::metering`]: drawn at a first guess, metered, drawn again until settled).
pub fn render(request: &RenderRequest) -> anyhow::Result<Shot> {
    let (variant, sky, camera) = prepare(request)?;
    let mut offscreen = Offscreen::new()?;
    offscreen.set_sky(&sky);
    let mut scene = offscreen.upload(&variant);
    let s = &request.settings;
    if s.sky_term == super::settings::SkyTerm::Transfer {
        scene.drop_sky_lightmap();
    }
    let inputs_at = |ev: f64| {
        frame_inputs(
            s,
            &sky,
            &camera,
            request.width as f32 / request.height.max(1) as f32,
            joint_bounds(&[&variant]),
            request.bands * request.bands,
            ev,
        )
    };
    let (w, h) = (request.width, request.height);
    let guess = ev100(s, &sky, None);
    let (ev, mut shot) = if metering::is_metered(s) {
        settle(&mut offscreen, &scene, &inputs_at, (w, h), guess, s.ev_comp)?
    } else {
        let shot = offscreen
            .shoot(&scene, inputs_at(guess), w, h, 0)
            .map_err(anyhow::Error::msg)?;
        (guess, shot)
    };
    let factor = supersample::fitting_factor(request.supersample, w, h, MAX_TARGET_SIDE);
    if request.timed_frames > 0 {
        // The studio's frame time: timed at one sample a pixel.
        shot = offscreen
            .shoot(&scene, inputs_at(ev), w, h, request.timed_frames)
            .map_err(anyhow::Error::msg)?;
    }
    if factor > 1 {
        let frame_ms = shot.frame_ms;
        shot = offscreen
            .shoot(&scene, inputs_at(ev), w * factor, h * factor, 0)
            .map_err(anyhow::Error::msg)?;
        shot.frame_ms = frame_ms;
        let f = factor as usize;
        shot.rgba8 = supersample::downsample_rgba8(&shot.rgba8, w as usize, h as usize, f);
        shot.hdr = supersample::downsample_hdr(&shot.hdr, w as usize, h as usize, f);
        shot.width = w;
        shot.height = h;
    }
    shot.ev100 = Some(ev);
    Ok(shot)
}

/// The largest render target side a supersampled view is drawn at, pixels (wgpu's default
/// limit on a 2-D texture).
pub const MAX_TARGET_SIDE: u32 = 8192;

/// The auto-exposure of a view ([`super::metering`]): drawn at `guess` EV100, metered, drawn
/// again at the metered EV100 until the two agree (at most `metering::MAX_DRAWS` draws). Returns
/// the EV100 and the last shot.
pub fn settle(
    offscreen: &mut Offscreen,
    scene: &GpuScene,
    inputs_at: &dyn Fn(f64) -> FrameInputs,
    (w, h): (u32, u32),
    guess: f64,
    ev_comp: f64,
) -> anyhow::Result<(f64, Shot)> {
    let mut ev = guess;
    let mut shot = offscreen
        .shoot(scene, inputs_at(ev), w, h, 0)
        .map_err(anyhow::Error::msg)?;
    for _ in 1..metering::MAX_DRAWS {
        let metered = metering::meter_view(&shot.hdr, shot.inputs.exposure_scale, ev_comp);
        if metering::settled(ev, metered) {
            break;
        }
        ev = metered;
        shot = offscreen
            .shoot(scene, inputs_at(ev), w, h, 0)
            .map_err(anyhow::Error::msg)?;
    }
    Ok((ev, shot))
}

/// Drops the alpha of RGBA8 pixels.
pub fn rgb8(rgba8: &[u8]) -> Vec<u8> {
    rgba8
        .chunks_exact(4)
        .flat_map(|p| [p[0], p[1], p[2]])
        .collect()
}
