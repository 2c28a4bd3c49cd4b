//! Day-lapses: a scene through the hours of one day as frames, a contact sheet and an animated
//! PNG — what `velum render --from --to --every` writes and the studio's "export day-lapse"
//! runs. The scene is loaded and its transfer (PRT) computed once per hypothesis; per frame
//! only the sky (probe and SH) is recomputed, the sun re-baked (sun layer only, when lightmaps
//! are asked for; else the shadow map follows it) and the view rendered. Exposure is one for
//! the whole sequence (metered on the brightest frame's sky, so the light's change shows) or
//! each frame's own; two hypotheses render side by side, each half labelled.
//! Exposure comes from the settings' own metering ([`super::settings::ev100_for`]): this file
//! only picks which frame meters.

use std::path::{Path, PathBuf};

use glam::Vec3;

use super::camera::Camera;
use super::headless::{Offscreen, rgb8, settle};
use super::jobs::{Baked, Progress, bake_layers};
use super::renderer::GpuScene;
use super::session::{SceneVariant, default_camera, frame_inputs, joint_bounds};
use super::settings::{Exposure, StudioSettings, ev100_for, format_minutes};
use super::sky_light::{LiveSky, PREVIEW_WIDTH};
use crate::bake::{BakeOptions, SkyLight};
use crate::io::atomic::{OutputSet, write_bytes_atomically};
use crate::io::chart::encode_png;
use crate::panorama::Panorama;

/// How the sequence is exposed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LapseExposure {
    /// One EV100 for every frame, metered on the brightest frame's sky (or the settings'
    /// manual EV100): dawn is dark, noon bright.
    Fixed,
    /// Each frame metered on its own sky (the studio's auto-exposure).
    PerFrame,
}

crate::named_enum!(LapseExposure {
    Fixed => "fixed", "One EV100 for every frame, metered on the brightest frame: dawn is dark, noon bright";
    PerFrame => "per-frame", "Each frame metered on its own";
});

/// A day-lapse to render.
#[derive(Debug, Clone)]
pub struct LapseRequest {
    /// Scene, hypothesis, site, date, weather, camera, layer, operator (the time is ignored).
    pub settings: StudioSettings,
    /// A second hypothesis, rendered beside the first.
    pub beside: Option<String>,
    /// Local minutes of each frame ([`frame_minutes`]).
    pub minutes: Vec<u32>,
    /// Frame width (both halves together when side by side), pixels.
    pub width: u32,
    /// Frame height, pixels.
    pub height: u32,
    /// SH bands.
    pub bands: usize,
    /// Exposure.
    pub exposure: LapseExposure,
}

/// One rendered frame, labelled.
#[derive(Debug, Clone)]
pub struct Frame {
    /// Local minutes after midnight.
    pub minutes: u32,
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// sRGB, 3 bytes a pixel.
    pub rgb: Vec<u8>,
    /// EV100 it was exposed at.
    pub ev100: f64,
}

/// Where the time went, seconds.
#[derive(Debug, Clone, Copy, Default)]
pub struct LapseTimings {
    /// Scene loads and PRT (once).
    pub prt_s: f64,
    /// Sky probes and their SH (per frame).
    pub sky_s: f64,
    /// Lightmap bakes: the first in full, then the sun layer per frame.
    pub sun_bake_s: f64,
    /// Rendering and read-back.
    pub raster_s: f64,
}

/// The frame times from `from` to `to` (local minutes, inclusive) every `every` minutes:
/// `every` must be 1 minute to 24 hours and `to` not before `from`.
pub fn frame_minutes(from: u32, to: u32, every: u32) -> Result<Vec<u32>, String> {
    if every == 0 || every > 24 * 60 {
        return Err(format!(
            "--every {every} minutes: expected 1 minute to 24 hours"
        ));
    }
    if from >= 24 * 60 || to >= 24 * 60 {
        return Err("--from/--to: expected times of day 00:00–23:59".into());
    }
    if to < from {
        return Err(format!(
            "--to {} is before --from {}",
            format_minutes(f64::from(to)),
            format_minutes(f64::from(from))
        ));
    }
    Ok((from..=to).step_by(every as usize).collect())
}

/// Parses a step: `15m`, `1h`, `90` (minutes), `1h30m`; refuses 0, negative and anything else,
/// naming `flag`.
pub fn parse_step(flag: &str, text: &str) -> Result<u32, String> {
    let bad = || format!("{flag} {text}: expected a step such as 15m, 1h or 90 (minutes)");
    let t = text.trim();
    let (h, m) = match t.split_once('h') {
        Some((h, m)) => (h, m.trim_end_matches('m')),
        None => ("0", t.trim_end_matches('m')),
    };
    let h: u32 = h.parse().map_err(|_| bad())?;
    let m: u32 = if m.is_empty() {
        0
    } else {
        m.parse().map_err(|_| bad())?
    };
    let total = h
        .checked_mul(60)
        .and_then(|h| h.checked_add(m))
        .ok_or_else(bad)?;
    if total == 0 {
        return Err(format!("{flag} {text}: a step of zero never advances"));
    }
    Ok(total)
}

/// Renders the day-lapse; `progress` hears each frame.
pub fn render_day(
    request: &LapseRequest,
    progress: &Progress,
) -> anyhow::Result<(Vec<Frame>, LapseTimings)> {
    let mut timings = LapseTimings::default();
    let s = &request.settings;
    let start = std::time::Instant::now();
    let mut names = vec![s.hypothesis.clone()];
    if let Some(b) = &request.beside {
        names.push(Some(b.clone()));
    }
    let mut variants = Vec::new();
    for h in &names {
        progress.set(
            0.0,
            &format!("{}: transfer", h.as_deref().unwrap_or("scene")),
        );
        let mut v = SceneVariant::load_at(&s.scene, h.as_deref(), s.lod, request.bands)?;
        v.compute_dsr(s.prt_rays, request.bands)?;
        variants.push(v);
    }
    timings.prt_s = start.elapsed().as_secs_f64();
    // The skies first: the fixed exposure meters on the brightest.
    let start = std::time::Instant::now();
    let mut skies = Vec::new();
    for (i, &m) in request.minutes.iter().enumerate() {
        progress.set(
            0.1 * i as f32 / request.minutes.len() as f32,
            &format!("sky at {}", format_minutes(f64::from(m))),
        );
        let mut at = s.clone();
        at.minutes = f64::from(m);
        skies.push(LiveSky::compute(
            &at.resolve_sky()?,
            PREVIEW_WIDTH.max(512),
            request.bands,
        )?);
    }
    timings.sky_s = start.elapsed().as_secs_f64();
    let mut offscreen = Offscreen::new()?;
    let camera = s
        .camera
        .unwrap_or_else(|| default_camera(&s.scene, &variants[0].render));
    let half = if variants.len() > 1 {
        request.width / 2
    } else {
        request.width
    };
    let bounds = joint_bounds(&variants.iter().collect::<Vec<_>>());
    let view = View {
        camera: &camera,
        aspect: half as f32 / request.height.max(1) as f32,
        bounds,
        sh_count: request.bands * request.bands,
        size: (half, request.height),
    };
    // Fixed: the view metered once, at the frame whose sky is brightest (as `headless::render`
    // meters a still); per-frame: each frame's view metered in the loop.
    let fixed_ev = match (request.exposure, s.exposure) {
        (_, Exposure::Manual(ev)) => Some(ev),
        (LapseExposure::Fixed, Exposure::Auto) => {
            let brightest = (0..skies.len())
                .max_by(|&a, &b| {
                    let lux = |i: usize| skies[i].illuminance.e_total_lux;
                    lux(a).total_cmp(&lux(b))
                })
                .unwrap_or(0);
            let mut at = s.clone();
            at.minutes = f64::from(request.minutes[brightest]);
            offscreen.set_sky(&skies[brightest]);
            let scene = offscreen.upload(&variants[0]);
            Some(metered_ev(
                &mut offscreen,
                &scene,
                &at,
                &skies[brightest],
                &view,
            )?)
        }
        (LapseExposure::PerFrame, Exposure::Auto) => None,
    };
    let options = BakeOptions {
        bounces: s.bounces,
        ..BakeOptions::default()
    };
    let mut frames = Vec::new();
    let mut gpu_scenes: Vec<Option<super::renderer::GpuScene>> =
        variants.iter().map(|_| None).collect();
    for (i, (&m, sky)) in request.minutes.iter().zip(&skies).enumerate() {
        let label = format_minutes(f64::from(m));
        progress.set(
            0.1 + 0.9 * i as f32 / request.minutes.len() as f32,
            &format!("frame {} of {} ({label})", i + 1, request.minutes.len()),
        );
        let mut settings = s.clone();
        settings.minutes = f64::from(m);
        let start = std::time::Instant::now();
        if s.texels_per_m > 0.0 {
            let light = SkyLight {
                panorama: Panorama::from_pixels(sky.width, sky.width / 2, sky.pixels.clone())?,
                sun: sky.sun,
            };
            for (v, g) in variants.iter_mut().zip(&mut gpu_scenes) {
                let previous: Option<Baked> = v.baked.take();
                let baked = bake_layers(
                    &v.mesh,
                    &light,
                    s.texels_per_m,
                    &options,
                    previous,
                    progress,
                )
                .map_err(anyhow::Error::msg)?;
                v.set_baked(baked);
                *g = None;
            }
        }
        timings.sun_bake_s += start.elapsed().as_secs_f64();
        let start = std::time::Instant::now();
        offscreen.set_sky(sky);
        let ev = match fixed_ev {
            Some(ev) => ev,
            None => {
                let scene = gpu_scenes[0].get_or_insert_with(|| offscreen.upload(&variants[0]));
                metered_ev(&mut offscreen, scene, &settings, sky, &view)?
            }
        };
        settings.exposure = Exposure::Manual(ev);
        let mut rgb = vec![0u8; (request.width * request.height * 3) as usize];
        for (k, (v, g)) in variants.iter().zip(&mut gpu_scenes).enumerate() {
            let scene = g.get_or_insert_with(|| offscreen.upload(v));
            let inputs = frame_inputs(
                &settings,
                sky,
                &camera,
                view.aspect,
                bounds,
                view.sh_count,
                ev,
            );
            let shot = offscreen
                .shoot(scene, inputs, half, request.height, 0)
                .map_err(anyhow::Error::msg)?;
            let mut part = rgb8(&shot.rgba8);
            let mut text = label.clone();
            if variants.len() > 1 {
                text = format!("{label}  {}", names[k].as_deref().unwrap_or("scene"));
            }
            draw_label(&mut part, half, request.height, &text);
            for y in 0..request.height as usize {
                let row = &part[y * half as usize * 3..(y + 1) * half as usize * 3];
                let at = (y * request.width as usize + k * half as usize) * 3;
                rgb[at..at + row.len()].copy_from_slice(row);
            }
        }
        timings.raster_s += start.elapsed().as_secs_f64();
        frames.push(Frame {
            minutes: m,
            width: request.width,
            height: request.height,
            rgb,
            ev100: ev,
        });
    }
    Ok((frames, timings))
}

/// A frame's view: its camera, shape and the scene's bounds.
struct View<'a> {
    camera: &'a Camera,
    aspect: f32,
    bounds: (Vec3, Vec3),
    sh_count: usize,
    size: (u32, u32),
}

/// The auto-exposure of `settings`' view under `sky` (`headless::settle`, from the grey-card
/// guess), as a still's.
fn metered_ev(
    offscreen: &mut Offscreen,
    scene: &GpuScene,
    settings: &StudioSettings,
    sky: &LiveSky,
    view: &View,
) -> anyhow::Result<f64> {
    let guess = ev100_for(
        Exposure::Auto,
        settings.ev_comp,
        sky.illuminance.e_total_lux,
        None,
    );
    let inputs_at = |ev: f64| {
        frame_inputs(
            settings,
            sky,
            view.camera,
            view.aspect,
            view.bounds,
            view.sh_count,
            ev,
        )
    };
    Ok(settle(
        offscreen,
        scene,
        &inputs_at,
        view.size,
        guess,
        settings.ev_comp,
    )?
    .0)
}

/// Draws `text` in white on a dark box at the top left of an RGB image.
pub fn draw_label(rgb: &mut [u8], width: u32, height: u32, text: &str) {
    use plotters::prelude::*;
    crate::io::chart::register_sans_serif();
    let size = (height as f64 / 14.0).clamp(10.0, 36.0);
    let root = BitMapBackend::with_buffer(rgb, (width, height)).into_drawing_area();
    let font = ("sans-serif", size).into_font().color(&WHITE);
    let (tw, th) = root.estimate_text_size(text, &font).unwrap_or((0, 0));
    let pad = (size / 4.0) as i32;
    let _ = root.draw(&Rectangle::new(
        [(0, 0), (tw as i32 + 3 * pad, th as i32 + 2 * pad)],
        RGBAColor(0, 0, 0, 0.6).filled(),
    ));
    let _ = root.draw(&Text::new(text.to_string(), (pad + pad / 2, pad), font));
    let _ = root.present();
}

/// A grid of the frames scaled to `thumb_width`, `columns` across, in order (row-major), each
/// keeping its label: width, height, RGB.
pub fn contact_sheet(frames: &[Frame], columns: usize, thumb_width: u32) -> (u32, u32, Vec<u8>) {
    let Some(first) = frames.first() else {
        return (0, 0, Vec::new());
    };
    let columns = columns.clamp(1, frames.len());
    let rows = frames.len().div_ceil(columns);
    let tw = thumb_width.clamp(1, first.width);
    let th = (u64::from(first.height) * u64::from(tw) / u64::from(first.width)).max(1) as u32;
    let gap = 4u32;
    let (w, h) = (
        columns as u32 * (tw + gap) + gap,
        rows as u32 * (th + gap) + gap,
    );
    let mut sheet = vec![40u8; (w * h * 3) as usize];
    for (i, f) in frames.iter().enumerate() {
        let (cx, cy) = ((i % columns) as u32, (i / columns) as u32);
        let (x0, y0) = (gap + cx * (tw + gap), gap + cy * (th + gap));
        for y in 0..th {
            for x in 0..tw {
                // Box filter over the source pixels this thumbnail pixel covers.
                let (sx0, sx1) = (
                    x * f.width / tw,
                    ((x + 1) * f.width / tw).max(x * f.width / tw + 1),
                );
                let (sy0, sy1) = (
                    y * f.height / th,
                    ((y + 1) * f.height / th).max(y * f.height / th + 1),
                );
                let mut sum = [0u32; 3];
                for sy in sy0..sy1.min(f.height) {
                    for sx in sx0..sx1.min(f.width) {
                        let p = ((sy * f.width + sx) * 3) as usize;
                        for c in 0..3 {
                            sum[c] += u32::from(f.rgb[p + c]);
                        }
                    }
                }
                let n = (sy1.min(f.height) - sy0) * (sx1.min(f.width) - sx0);
                let q = (((y0 + y) * w + x0 + x) * 3) as usize;
                for c in 0..3 {
                    sheet[q + c] = (sum[c] / n.max(1)) as u8;
                }
            }
        }
    }
    (w, h, sheet)
}

/// The frames as an animated PNG (APNG), `delay_ms` each, looping forever.
pub fn encode_apng(frames: &[Frame], delay_ms: u16) -> Result<Vec<u8>, String> {
    let first = frames.first().ok_or("no frames to animate")?;
    let mut out = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut out, first.width, first.height);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        encoder
            .set_animated(frames.len() as u32, 0)
            .map_err(|e| format!("APNG: {e}"))?;
        encoder
            .set_frame_delay(delay_ms, 1000)
            .map_err(|e| format!("APNG: {e}"))?;
        let mut writer = encoder.write_header().map_err(|e| format!("APNG: {e}"))?;
        for f in frames {
            if (f.width, f.height) != (first.width, first.height) {
                return Err("APNG: frames of different sizes".into());
            }
            writer
                .write_image_data(&f.rgb)
                .map_err(|e| format!("APNG: {e}"))?;
        }
        writer.finish().map_err(|e| format!("APNG: {e}"))?;
    }
    Ok(out)
}

/// The files a day-lapse writes into `dir`: `frame-HHMM.png` per frame, `contact-sheet.png`
/// and `animation.png` (APNG).
pub fn lapse_paths(dir: &Path, minutes: &[u32]) -> Vec<PathBuf> {
    let mut paths: Vec<PathBuf> = minutes
        .iter()
        .map(|m| dir.join(format!("frame-{:02}{:02}.png", m / 60, m % 60)))
        .collect();
    paths.push(dir.join("contact-sheet.png"));
    paths.push(dir.join("animation.png"));
    paths
}

/// Writes the frames, the contact sheet and the animation into `dir` as one set (all or
/// none), creating `dir`.
pub fn write_lapse(dir: &Path, frames: &[Frame]) -> Result<Vec<PathBuf>, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let minutes: Vec<u32> = frames.iter().map(|f| f.minutes).collect();
    let paths = lapse_paths(dir, &minutes);
    let set = OutputSet::open();
    let write = |p: &Path, bytes: &[u8]| {
        write_bytes_atomically(p, bytes).map_err(|e| format!("writing {}: {e}", p.display()))
    };
    for (f, p) in frames.iter().zip(&paths) {
        write(p, &encode_png(&f.rgb, f.width, f.height)?)?;
    }
    let columns = (frames.len() as f64).sqrt().ceil() as usize;
    let (w, h, sheet) = contact_sheet(frames, columns.max(1), 320);
    write(&paths[frames.len()], &encode_png(&sheet, w, h)?)?;
    write(&paths[frames.len() + 1], &encode_apng(frames, 250)?)?;
    set.commit().map_err(|e| e.to_string())?;
    Ok(paths)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(minutes: u32, grey: u8) -> Frame {
        Frame {
            minutes,
            width: 40,
            height: 20,
            rgb: vec![grey; 40 * 20 * 3],
            ev100: 10.0,
        }
    }

    #[test]
    fn frame_times_and_bad_steps() {
        assert_eq!(
            frame_minutes(360, 420, 15).unwrap(),
            vec![360, 375, 390, 405, 420]
        );
        assert_eq!(frame_minutes(0, 1425, 15).unwrap().len(), 96);
        assert!(frame_minutes(0, 60, 0).unwrap_err().contains("--every"));
        assert!(
            frame_minutes(0, 60, 24 * 60 + 1)
                .unwrap_err()
                .contains("24 hours")
        );
        assert!(frame_minutes(600, 60, 15).unwrap_err().contains("before"));
        assert_eq!(parse_step("--every", "15m").unwrap(), 15);
        assert_eq!(parse_step("--every", "1h").unwrap(), 60);
        assert_eq!(parse_step("--every", "1h30m").unwrap(), 90);
        assert_eq!(parse_step("--every", "90").unwrap(), 90);
        for bad in ["0", "0m", "-15m", "soon", "", "h"] {
            assert!(parse_step("--every", bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn the_contact_sheet_lays_frames_out_row_by_row() {
        let frames: Vec<Frame> = (0..5).map(|k| frame(600 + 60 * k, 50 * k as u8)).collect();
        let (w, h, sheet) = contact_sheet(&frames, 3, 20);
        // 3 columns of 20 px and 2 rows of 10 px, 4 px gaps.
        assert_eq!((w, h), (3 * 24 + 4, 2 * 14 + 4));
        let at = |x: u32, y: u32| sheet[((y * w + x) * 3) as usize];
        for k in 0..5u32 {
            let (cx, cy) = (k % 3, k / 3);
            assert_eq!(
                at(4 + cx * 24 + 10, 4 + cy * 14 + 5),
                50 * k as u8,
                "frame {k}"
            );
        }
        // The sixth cell is empty (background).
        assert_eq!(at(4 + 2 * 24 + 10, 4 + 14 + 5), 40);
    }

    #[test]
    fn the_animation_decodes_back_to_the_frames() {
        use image::AnimationDecoder;
        let mut frames: Vec<Frame> = (0..3)
            .map(|k| frame(600 + 15 * k, 60 * k as u8 + 10))
            .collect();
        frames[1].rgb[0] = 255;
        let bytes = encode_apng(&frames, 250).unwrap();
        let decoder = image::codecs::png::PngDecoder::new(std::io::Cursor::new(bytes)).unwrap();
        let back: Vec<image::Frame> = decoder
            .apng()
            .unwrap()
            .into_frames()
            .collect::<Result<_, _>>()
            .unwrap();
        assert_eq!(back.len(), 3);
        for (f, b) in frames.iter().zip(&back) {
            let rgb: Vec<u8> = b
                .buffer()
                .pixels()
                .flat_map(|p| [p[0], p[1], p[2]])
                .collect();
            assert_eq!(rgb, f.rgb);
            assert_eq!(b.delay().numer_denom_ms(), (250, 1));
        }
    }

    #[test]
    fn a_failed_write_leaves_no_partial_set() {
        let dir = tempfile::tempdir().unwrap();
        let frames = vec![frame(600, 10), frame(615, 20)];
        // The animation's path is taken by a directory: the set must not appear at all.
        std::fs::create_dir_all(dir.path().join("animation.png")).unwrap();
        assert!(write_lapse(dir.path(), &frames).is_err());
        assert!(!dir.path().join("frame-1000.png").exists());
        assert!(!dir.path().join("contact-sheet.png").exists());
        std::fs::remove_dir(dir.path().join("animation.png")).unwrap();
        let paths = write_lapse(dir.path(), &frames).unwrap();
        assert!(paths.iter().all(|p| p.is_file()));
    }
}
