//! `velum render` (the studio's pipeline offscreen, to a PNG) and `velum studio` (the window).

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use clap::Args;

use crate::hdr::tonemap::Operator;
use crate::io::clobber::Outputs;
use crate::io::ldr::write_png_rgb8;
use crate::studio::camera::Camera;
use crate::studio::daylapse::LapseExposure;
use crate::studio::headless::{RenderRequest, render, rgb8};
use crate::studio::renderer::Layer;
use crate::studio::session::camera_presets;
use crate::studio::settings::{Exposure, StudioSettings};

/// The view and sky flags `render` and `studio` share.
#[derive(Debug, Clone, Args)]
pub struct ViewArgs {
    /// Scene preset (aspendos) or a .glb/.gltf/.obj/.toml path.
    pub scene: Option<String>,
    /// Restoration hypothesis (theatre presets): present-state, velum-izenour, velum-debernardi,
    /// roof-lanckoronski.
    #[arg(long)]
    pub hypothesis: Option<String>,
    /// Level of detail of a theatre preset: preview (about a third of the fine counts) or full
    /// (over the preset's `lod`).
    #[arg(long)]
    pub lod: Option<crate::scene::theatre::Lod>,
    /// Settings TOML saved by the studio; the flags below override it.
    #[arg(long)]
    pub settings: Option<PathBuf>,
    /// Site preset name or .toml path.
    #[arg(long)]
    pub site: Option<String>,
    /// Local date, YYYY-MM-DD.
    #[arg(long, allow_hyphen_values = true)]
    pub date: Option<String>,
    /// Local time, HH:MM.
    #[arg(long)]
    pub time: Option<String>,
    /// Weather preset or .toml path.
    #[arg(long)]
    pub weather: Option<String>,
    /// Sky model.
    #[arg(long)]
    pub model: Option<String>,
    /// Turbidity, 1–10.
    #[arg(long)]
    pub turbidity: Option<f64>,
    /// Ground albedo, 0–1.
    #[arg(long)]
    pub albedo: Option<f64>,
    /// Cloud cover, 0–1.
    #[arg(long = "cloud-cover")]
    pub cloud_cover: Option<f64>,
    /// Exposure EV100 (default: the auto-exposure of the rendered view: log-average
    /// luminance at key 0.18, with a night floor; see `hdr::auto_exposure`).
    #[arg(long, allow_negative_numbers = true)]
    pub ev100: Option<f64>,
    /// Exposure compensation of the auto-exposure, stops (+ brighter), -10 to 10.
    #[arg(
        long = "ev-comp",
        allow_negative_numbers = true,
        conflicts_with = "ev100"
    )]
    pub ev_comp: Option<f64>,
    /// Tone-mapping operator: linear, reinhard, aces, agx.
    #[arg(long)]
    pub operator: Option<String>,
    /// Layer shown.
    #[arg(long, value_enum)]
    pub layer: Option<Layer>,
    /// Camera preset name (see `--camera list`).
    #[arg(long, conflicts_with_all = ["eye", "target"])]
    pub camera: Option<String>,
    /// Camera position x,y,z (metres, world frame), with --target.
    #[arg(long, requires = "target", allow_hyphen_values = true)]
    pub eye: Option<String>,
    /// Point looked at x,y,z, with --eye.
    #[arg(long, requires = "eye", allow_hyphen_values = true)]
    pub target: Option<String>,
    /// Rays per vertex of the receivers' shadowed transfer (0: unshadowed DUO only).
    #[arg(long = "prt-rays")]
    pub prt_rays: Option<usize>,
    /// Bake lightmaps at this density, texels per metre (default 1: a coarse bake for the
    /// bounced light, the sun from the shadow map; from 10 the sun layer too; 0: no bake and
    /// no bounced light).
    #[arg(long = "texels-per-m")]
    pub texels_per_m: Option<f32>,
    /// Bounces of the lightmap bake.
    #[arg(long)]
    pub bounces: Option<usize>,
    /// The receivers' sky term: the bake's sky layer relit by the transfer (default), or the
    /// per-vertex transfer alone.
    #[arg(long = "sky-term", value_enum)]
    pub sky_term: Option<crate::studio::settings::SkyTerm>,
}

fn parse_vec3(flag: &str, text: &str) -> Result<[f32; 3]> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        bail!("{flag} {text}: expected x,y,z (three numbers, metres)");
    }
    let mut out = [0.0f32; 3];
    for (o, p) in out.iter_mut().zip(&parts) {
        *o = p
            .parse::<f32>()
            .ok()
            .filter(|v| v.is_finite())
            .with_context(|| format!("{flag} {text}: '{p}' is not a number"))?;
    }
    Ok(out)
}

/// Parses an operator name.
pub fn parse_operator(name: &str) -> Result<Operator> {
    Ok(match name {
        "linear" => Operator::Linear,
        "reinhard" => Operator::Reinhard,
        "aces" => Operator::Aces,
        "agx" => Operator::Agx,
        other => bail!("--operator {other}: expected linear, reinhard, aces or agx"),
    })
}

impl ViewArgs {
    /// The settings these flags describe (over `--settings`, over the defaults).
    pub fn settings(&self) -> Result<StudioSettings> {
        let mut s = match &self.settings {
            Some(path) => StudioSettings::load(path).map_err(anyhow::Error::msg)?,
            None => StudioSettings::default(),
        };
        if let Some(scene) = &self.scene {
            if *scene != s.scene {
                s.hypothesis = None;
                s.camera = None;
            }
            s.scene = scene.clone();
        }
        if self.hypothesis.is_some() {
            s.hypothesis = self.hypothesis.clone();
        }
        if self.lod.is_some() {
            s.lod = self.lod;
        }
        if let Some(v) = &self.site {
            s.site = v.clone();
        }
        if let Some(v) = &self.date {
            s.date = v.clone();
        }
        if let Some(t) = &self.time {
            let time = crate::time::parse_time_of_day(t)?;
            s.minutes = f64::from(chrono::Timelike::num_seconds_from_midnight(&time)) / 60.0;
        }
        if let Some(v) = &self.weather {
            s.weather = v.clone();
        }
        if self.model.is_some() {
            s.model = self.model.clone();
        }
        s.turbidity = self.turbidity.or(s.turbidity);
        s.albedo = self.albedo.or(s.albedo);
        s.cloud_cover = self.cloud_cover.or(s.cloud_cover);
        if let Some(ev) = self.ev100 {
            if crate::hdr::exposure::check_ev100(ev).is_err() {
                bail!("--ev100 {ev}: expected a finite EV100 in [-20, 40]");
            }
            s.exposure = Exposure::Manual(ev);
        }
        if let Some(comp) = self.ev_comp {
            if !(comp.is_finite() && (-10.0..=10.0).contains(&comp)) {
                bail!("--ev-comp {comp}: expected a compensation of -10 to 10 stops");
            }
            s.ev_comp = comp;
            s.exposure = Exposure::Auto;
        }
        if let Some(op) = &self.operator {
            s.operator = parse_operator(op)?;
        }
        if let Some(layer) = self.layer {
            s.layer = layer;
        }
        if let (Some(eye), Some(target)) = (&self.eye, &self.target) {
            s.camera = Some(Camera {
                eye: parse_vec3("--eye", eye)?,
                target: parse_vec3("--target", target)?,
                fov_deg: 50.0,
            });
        }
        if let Some(r) = self.prt_rays {
            if r > crate::prt::MAX_RAYS {
                bail!(
                    "--prt-rays {r}: expected 0 (DUO only) to {} rays per vertex ({r} rays would need {} bytes per thread)",
                    crate::prt::MAX_RAYS,
                    r.saturating_mul(std::mem::size_of::<glam::Vec3>() + 1)
                );
            }
            s.prt_rays = r;
        }
        if let Some(t) = self.texels_per_m {
            if !(0.0..=50.0).contains(&t) {
                bail!("--texels-per-m {t}: expected 0 (no bake) to 50");
            }
            s.texels_per_m = t;
        }
        if let Some(b) = self.bounces {
            s.bounces = b;
        }
        if let Some(t) = self.sky_term {
            s.sky_term = t;
        }
        if let Some(name) = self.camera.as_deref().filter(|n| *n != "list") {
            s.camera = Some(camera_preset(&s, name)?);
        }
        Ok(s)
    }
}

/// The camera of preset `name` of the settings' scene (and hypothesis), or an error naming
/// `--camera`, the scene and its presets.
fn camera_preset(settings: &StudioSettings, name: &str) -> Result<Camera> {
    let variant = crate::studio::session::SceneVariant::load_at(
        &settings.scene,
        settings.hypothesis_arg(),
        settings.lod,
        1,
    )?;
    let presets = camera_presets(&settings.scene, &variant.render);
    match presets.iter().find(|p| p.name == name) {
        Some(p) => Ok(p.camera),
        None => bail!(
            "--camera {name}: no such preset for {}; presets: {}",
            settings.scene,
            presets
                .iter()
                .map(|p| format!("'{}'", p.name))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// `velum render`.
#[derive(Debug, Args)]
pub struct RenderArgs {
    #[command(flatten)]
    pub view: ViewArgs,
    /// Image width, pixels.
    #[arg(long, default_value_t = 1280)]
    pub width: u32,
    /// Image height, pixels.
    #[arg(long, default_value_t = 720)]
    pub height: u32,
    /// SH bands of the sky and the transfer.
    #[arg(long, default_value_t = 3)]
    pub bands: usize,
    /// Also time this many frames after the first and print the mean frame time.
    #[arg(long, default_value_t = 0)]
    pub bench: usize,
    /// Supersampling: draw the picture at N times the width and height and box-filter it down
    /// (N² samples a pixel; 1: one). The seat rows are finer than a pixel from afar and alias
    /// with one sample.
    #[arg(long, default_value_t = crate::studio::supersample::DEFAULT_FACTOR)]
    pub supersample: u32,
    /// Output PNG (needed unless `--camera list`); with `--from`, the day-lapse's directory.
    #[arg(short = 'o', long)]
    pub output: Option<PathBuf>,
    /// Day-lapse: first local time, HH:MM (with `--to` and `--every`; `--hypothesis a,b` puts
    /// two side by side). Writes `frame-HHMM.png` per frame, `contact-sheet.png` and
    /// `animation.png` (APNG) into the `-o` directory.
    #[arg(long, conflicts_with = "time")]
    pub from: Option<String>,
    /// Day-lapse: last local time, HH:MM (inclusive).
    #[arg(long, requires = "from")]
    pub to: Option<String>,
    /// Day-lapse: the step between frames, e.g. 15m, 1h, 90 (minutes).
    #[arg(long, requires = "from")]
    pub every: Option<String>,
    /// Day-lapse exposure: `fixed` (one EV100 for the day, metered on the brightest frame's
    /// sky, so the light's change shows) or `per-frame` (each frame metered on its own sky).
    #[arg(long, value_enum, default_value_t = LapseExposure::Fixed)]
    pub exposure: LapseExposure,
}

/// Runs `velum render`.
pub fn run_render(args: &RenderArgs) -> Result<()> {
    if args.view.camera.as_deref() == Some("list") {
        return list_cameras(args);
    }
    if args.from.is_some() || args.every.is_some() || args.to.is_some() {
        return super::daylapse::run(args);
    }
    let Some(output) = &args.output else {
        bail!("velum render needs -o FILE.png, the image to write (or --camera list)");
    };
    super::require_extension("-o", output, &["png"], "an 8-bit PNG", "")?;
    let v = &args.view;
    let mut inputs =
        super::named_files([v.scene.as_deref(), v.site.as_deref(), v.weather.as_deref()]);
    inputs.extend(args.view.settings.iter().cloned());
    Outputs::new().file("-o", output).check(&inputs)?;
    let settings = args.view.settings()?;
    check_size(args)?;
    let layer = settings.layer;
    let shot = render(&RenderRequest {
        settings,
        width: args.width,
        height: args.height,
        bands: args.bands,
        timed_frames: args.bench,
        supersample: args.supersample,
    })?;
    finish_render(args, output, &shot, layer)
}

/// Refuses a band count or image size out of range.
pub fn check_size(args: &RenderArgs) -> Result<()> {
    if !(1..=8).contains(&args.bands) {
        bail!("--bands {}: expected 1 to 8", args.bands);
    }
    let most = crate::studio::supersample::MAX_FACTOR;
    if !(1..=most).contains(&args.supersample) {
        bail!(
            "--supersample {}: expected 1 (one sample a pixel) to {most}",
            args.supersample
        );
    }
    if args.width == 0 || args.height == 0 || args.width > 8192 || args.height > 8192 {
        bail!(
            "--width/--height {}×{}: expected 1 to 8192",
            args.width,
            args.height
        );
    }
    Ok(())
}

fn finish_render(
    args: &RenderArgs,
    output: &std::path::Path,
    shot: &crate::studio::headless::Shot,
    layer: Layer,
) -> Result<()> {
    eprintln!("adapter: {}", shot.adapter);
    let mut rgb = rgb8(&shot.rgba8);
    if layer == Layer::FalseColour {
        crate::hdr::false_colour::burn_legend(&mut rgb, shot.width, shot.height)
            .map_err(anyhow::Error::msg)?;
    }
    write_png_rgb8(output, shot.width as usize, shot.height as usize, &rgb)?;
    let exposure = match (layer.is_display(), shot.ev100) {
        (true, _) => format!("{} (no exposure)", layer.label()),
        (false, Some(ev)) => format!("EV100 {ev:.2}"),
        (false, None) => String::new(),
    };
    super::stdout::print_line(&format!(
        "wrote {} ({}×{}, {} triangles, {exposure})",
        output.display(),
        shot.width,
        shot.height,
        shot.triangles
    ))?;
    if let Some(ms) = shot.frame_ms {
        super::stdout::print_line(&format!(
            "frame: {ms:.2} ms mean over {} frames ({:.1} fps)",
            args.bench,
            1e3 / ms
        ))?;
    }
    Ok(())
}

/// `velum render --camera list`: the scene's camera presets, one name a line on standard
/// output (a listing, so success).
fn list_cameras(args: &RenderArgs) -> Result<()> {
    let settings = args.view.settings()?;
    let variant = crate::studio::session::SceneVariant::load_at(
        &settings.scene,
        settings.hypothesis_arg(),
        settings.lod,
        1,
    )?;
    let presets = camera_presets(&settings.scene, &variant.render);
    let mut text = String::new();
    for p in &presets {
        text.push_str(&p.name);
        text.push('\n');
    }
    super::stdout::write_all(text.as_bytes())?;
    Ok(())
}

/// `velum studio`.
#[derive(Debug, Args)]
pub struct StudioArgs {
    #[command(flatten)]
    pub view: ViewArgs,
    /// Close the window after this many seconds (smoke tests, screenshots).
    #[arg(long = "quit-after-s")]
    pub quit_after_s: Option<f64>,
    /// Once the viewport has rendered, save a screenshot of the window to this PNG and quit.
    #[arg(long)]
    pub screenshot: Option<PathBuf>,
}

/// Runs `velum studio`.
pub fn run_studio(args: &StudioArgs) -> Result<()> {
    let settings = args.view.settings()?;
    crate::studio::app::run_window(settings, args.quit_after_s, args.screenshot.clone())
}
