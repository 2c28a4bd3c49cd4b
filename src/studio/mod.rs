//! The studio: an egui/eframe window over a wgpu renderer that shows a scene under the sky of a
//! site, date, hour and weather, lit as docs/ARCHITECTURE.md, "Lighting terms", says —
//! `albedo · (Σ T_i L_i + (E_sun + E_bounce) / π)` — with PRT for the sky light per vertex and
//! lightmap layers (sun, bounce) per texel, multitextured in `shaders/scene.wgsl`.
//!
//! * [`renderer`]: pipelines and passes (shadow map, sky, scene, tone mapping; one file each,
//!   uniforms in `renderer::gpu_data`), shared by the window and headless rendering;
//!   [`render_mesh`]: the GPU layout of a mesh; [`readback`].
//! * [`sky_light`]: the live sky (preview probe, its SH, the sun); [`settings`]: what is shown;
//!   [`session`]: scenes and their transfer/lightmaps; [`jobs`]: background DSR and bakes.
//! * [`camera`]: orbit/fly camera and presets; [`headless`]: `velum render`; [`gpu`]: adapters;
//!   [`metering`]: the auto-exposure of a rendered view.
//! * [`app`]: the eframe application, wiring [`panels`] (one file per panel) over [`state`] (the
//!   studio apart from egui); [`orchestra`]: its background work (scene loads, sky, bakes,
//!   finished jobs); [`views`]: the viewports on the GPU; [`export`]: the exports;
//!   [`screenshot`]: window screenshots.
//!
//! The sun's shadows while a lightmap re-bakes: a real-time shadow map (4096², hardware PCF) is
//! always right for the current sun; a finished bake's sun layer replaces it for the sun it was
//! baked for, and is dropped as soon as the sun moves.

pub mod app;
pub mod camera;
pub mod compass;
pub mod daylapse;
pub mod export;
pub mod gpu;
pub mod headless;
pub mod jobs;
pub mod metering;
pub mod orchestra;
pub mod panels;
pub mod readback;
pub mod render_mesh;
pub mod renderer;
pub mod screenshot;
pub mod session;
pub mod settings;
pub mod sky_light;
pub mod state;
pub mod supersample;
pub mod views;
