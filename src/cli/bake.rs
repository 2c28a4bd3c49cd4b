//! `velum bake SCENE -o DIR` (lightmap layers of a scene under a sky) and `velum illuminance
//! SCENE --points P.csv` (irradiance at points by the baker's own code). The sky flags are
//! `velum probe`'s ([`SkyArgs`]).

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use clap::Args;
use glam::Vec3;
use serde_json::json;

use super::probe::SkyArgs;
use crate::bake::output::{write_lightmaps, write_scene_glb};
use crate::bake::{
    AtlasOptions, BakeOptions, BakeScene, Point, SkyLight, Sparsity, bake, irradiance_at_points,
    lightmap_mesh,
};
use crate::color::luminance;
use crate::io::atomic::write_bytes_atomically;
use crate::io::metadata::Metadata;
use crate::scene::Role;
use crate::scene::preset::load_scene;
use crate::sky::DiscMode;
use crate::sky::probe::{ProbeRequest, make_probe};

/// Scene, samples and bounces shared by `bake` and `illuminance`.
#[derive(Debug, Clone, Args)]
pub struct LightingArgs {
    /// Scene preset (aspendos) or a .glb/.gltf/.obj/.toml path.
    pub scene: String,
    /// Restoration hypothesis of a theatre preset (present-state, velum-izenour, velum-debernardi, roof-lanckoronski).
    #[arg(long)]
    pub hypothesis: Option<String>,
    #[command(flatten)]
    pub sky: SkyArgs,
    /// Lightmap texel density, texels per metre.
    #[arg(long = "texels-per-m", default_value_t = 10.0)]
    pub texels_per_m: f32,
    /// Stratified samples over the solar disc.
    #[arg(long = "sun-samples", default_value_t = 64)]
    pub sun_samples: usize,
    /// Cosine-weighted sky rays.
    #[arg(long = "sky-samples", default_value_t = 256)]
    pub sky_samples: usize,
    /// Gather rays per bounce iteration.
    #[arg(long = "bounce-samples", default_value_t = 256)]
    pub bounce_samples: usize,
    /// Diffuse bounces (0 skips the pass).
    #[arg(long, default_value_t = 1)]
    pub bounces: usize,
    /// Sparse grid stride of the sky layer, texels (1: every texel; see `bake::sparse`).
    #[arg(long = "sky-stride", default_value_t = 2)]
    pub sky_stride: usize,
    /// Sparse grid stride of the bounce layer on its layout, texels (1: every texel; 4 suits
    /// `--bounce-resolution 1`).
    #[arg(long = "bounce-stride", default_value_t = 1)]
    pub bounce_stride: usize,
    /// Monte Carlo allowance of the sparse sky pass: relative standard errors (1/√samples
    /// each) added to its interpolation tolerance (0: refine on noise too; `bake::Sparsity`).
    #[arg(long = "sky-noise", default_value_t = 2.0)]
    pub sky_noise: f32,
    /// Monte Carlo allowance of the sparse bounce pass (as `--sky-noise`).
    #[arg(long = "bounce-noise", default_value_t = 0.0)]
    pub bounce_noise: f32,
    /// Texel density of the bounce gather as a fraction of `--texels-per-m` (1: every lightmap
    /// texel; 1/3: 1/9 of the gathers, interpolated within each chart; `bake::bounce_grid`).
    #[arg(long = "bounce-resolution", default_value_t = 1.0 / 3.0)]
    pub bounce_resolution: f32,
    /// Width of the sky panorama the sky light is sampled from.
    #[arg(long = "sky-width", default_value_t = 512)]
    pub sky_width: usize,
}

impl LightingArgs {
    /// The sky light (sun and disc-less panorama) these flags describe, and its metadata.
    pub fn light(&self) -> Result<(SkyLight, Metadata)> {
        let resolved = self.sky.resolve()?;
        let probe = make_probe(&ProbeRequest {
            conditions: resolved.conditions.clone(),
            model: resolved.model.clone(),
            quality: self.sky.quality,
            width: self.sky_width,
            disc: DiscMode::Omit,
        })?;
        let mut meta = probe.metadata.clone();
        meta.extend(&resolved.metadata);
        Ok((
            SkyLight {
                panorama: probe.panorama,
                sun: probe.sun,
            },
            meta,
        ))
    }

    /// The bake options these flags describe.
    pub fn options(&self) -> BakeOptions {
        let d = BakeOptions::default();
        BakeOptions {
            sun_samples: self.sun_samples,
            sky_samples: self.sky_samples,
            bounce_samples: self.bounce_samples,
            bounces: self.bounces,
            sky_sparsity: Sparsity {
                stride: self.sky_stride,
                noise: self.sky_noise,
                ..d.sky_sparsity
            },
            bounce_sparsity: Sparsity {
                stride: self.bounce_stride,
                noise: self.bounce_noise,
                ..d.bounce_sparsity
            },
            bounce_resolution: self.bounce_resolution,
            ..d
        }
    }
}

/// `velum bake`.
#[derive(Debug, Args)]
pub struct BakeArgs {
    #[command(flatten)]
    pub lighting: LightingArgs,
    /// Output directory (sun/sky/bounce/total .exr and .png, lightmaps.json, scene.glb).
    #[arg(short = 'o', long)]
    pub output: PathBuf,
}

/// Runs `velum bake`.
pub fn run_bake(args: &BakeArgs) -> Result<()> {
    let l = &args.lighting;
    let t0 = std::time::Instant::now();
    let mesh = load_scene(&l.scene, l.hypothesis.as_deref())?;
    let (light, mut meta) = l.light()?;
    let sky_s = t0.elapsed().as_secs_f64();
    let scene = BakeScene::new(
        &mesh,
        AtlasOptions {
            texels_per_m: l.texels_per_m,
            ..AtlasOptions::default()
        },
    )?;
    let setup_s = t0.elapsed().as_secs_f64() - sky_s;
    let options = l.options();
    let maps = bake(&scene, &light, &options)?;
    let bake_s = t0.elapsed().as_secs_f64() - sky_s - setup_s;
    meta.text("scene", l.scene.clone())
        .text(
            "hypothesis",
            l.hypothesis
                .clone()
                .unwrap_or_else(|| "present-state".into()),
        )
        .number("texels_per_m", f64::from(l.texels_per_m))
        .number("sun_samples", options.sun_samples as f64)
        .number("sky_samples", options.sky_samples as f64)
        .number("bounces", options.bounces as f64)
        .number("bounce_resolution", f64::from(options.bounce_resolution));
    let receivers = mesh
        .parts
        .iter()
        .filter(|p| p.role == Role::Receiver)
        .count();
    let report = json!({
        "scene": l.scene, "hypothesis": l.hypothesis, "triangles": mesh.triangles.len(), "receiver_parts": receivers,
        "atlas_width": maps.width, "atlas_height": maps.height, "charts": scene.atlas.charts.len(), "texels": scene.texels.texels.len(),
        "bounce_iterations": maps.bounce_iterations, "sky_s": sky_s, "setup_s": setup_s, "bake_s": bake_s,
        "sun_layer_s": maps.timings.sun_s, "sky_layer_s": maps.timings.sky_s, "bounce_iteration_s": maps.timings.bounce_s,
        "sky_texels_traced": maps.timings.sky_texels_traced, "bounce_texels_traced": maps.timings.bounce_texels_traced,
    });
    write_lightmaps(&args.output, &maps, &meta, &report)?;
    let name = match &l.hypothesis {
        Some(h) => format!("{} ({h})", l.scene),
        None => l.scene.clone(),
    };
    write_scene_glb(
        &args.output,
        &lightmap_mesh(&mesh, &scene.atlas),
        &maps,
        &meta,
        &name,
    )?;
    let bounce_s: Vec<String> = maps
        .timings
        .bounce_s
        .iter()
        .map(|s| format!("{s:.2}"))
        .collect();
    eprintln!(
        "{} triangles, {} charts, {} texels in {}×{}: sun {} + sky {} + {} bounce(s) in {:.2} s (sun layer {:.2} s, sky layer {:.2} s over {} traced texels, bounce [{}] s over {:?}; setup {:.2} s, sky model {:.2} s) → {}",
        mesh.triangles.len(),
        scene.atlas.charts.len(),
        scene.texels.texels.len(),
        maps.width,
        maps.height,
        options.sun_samples,
        options.sky_samples,
        maps.bounce_iterations,
        bake_s,
        maps.timings.sun_s,
        maps.timings.sky_s,
        maps.timings.sky_texels_traced,
        bounce_s.join(", "),
        maps.timings.bounce_texels_traced,
        setup_s,
        sky_s,
        args.output.display()
    );
    Ok(())
}

/// `velum illuminance`.
#[derive(Debug, Args)]
pub struct IlluminanceArgs {
    #[command(flatten)]
    pub lighting: LightingArgs,
    /// CSV with point_id,x,y,z,nx,ny,nz (world frame, metres).
    #[arg(long)]
    pub points: PathBuf,
    /// Output CSV (default standard output).
    #[arg(short = 'o', long)]
    pub output: Option<PathBuf>,
    /// Sky and bounce rays per texel of the source lightmap the points' bounce gathers read (at
    /// `--texels-per-m`; each gather averages hundreds of texels, so their noise averages out).
    /// The points' own sun, sky and gathers take `--sun-samples`, `--sky-samples` and
    /// `--bounce-samples`.
    #[arg(long = "source-samples", default_value_t = 64)]
    pub source_samples: usize,
}

/// Reads `point_id,x,y,z,nx,ny,nz`.
pub fn read_points(path: &std::path::Path) -> Result<Vec<(String, Point)>> {
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_path(path)
        .with_context(|| format!("reading {}", path.display()))?;
    let mut out = Vec::new();
    for (k, rec) in reader.records().enumerate() {
        let rec = rec.with_context(|| format!("{}: row {}", path.display(), k + 2))?;
        if rec.len() < 7 {
            bail!(
                "{}: row {}: {} fields, expected point_id,x,y,z,nx,ny,nz",
                path.display(),
                k + 2,
                rec.len()
            );
        }
        let mut v = [0.0f32; 6];
        for i in 0..6 {
            v[i] = rec[i + 1].parse().with_context(|| {
                format!(
                    "{}: row {}: '{}' is not a number",
                    path.display(),
                    k + 2,
                    &rec[i + 1]
                )
            })?;
        }
        let n = Vec3::new(v[3], v[4], v[5]);
        if !v.iter().all(|x| x.is_finite()) || n.length() < 1e-6 {
            bail!(
                "{}: row {}: expected finite coordinates and a non-zero normal",
                path.display(),
                k + 2
            );
        }
        out.push((
            rec[0].to_string(),
            Point {
                position: Vec3::new(v[0], v[1], v[2]),
                normal: n.normalize(),
            },
        ));
    }
    Ok(out)
}

/// Runs `velum illuminance`.
pub fn run_illuminance(args: &IlluminanceArgs) -> Result<()> {
    let l = &args.lighting;
    let points = read_points(&args.points)?;
    let mesh = load_scene(&l.scene, l.hypothesis.as_deref())?;
    let (light, _) = l.light()?;
    let scene = BakeScene::new(
        &mesh,
        AtlasOptions {
            texels_per_m: l.texels_per_m,
            ..AtlasOptions::default()
        },
    )?;
    let options = l.options();
    // The points gather the first order themselves, from the baked direct layers; the baked
    // bounce layer supplies orders 2 to N, so the bake runs N − 1 iterations (none for N = 1).
    // The bake is only a source for those gathers: `--source-samples` rays per texel.
    let maps = if options.bounces > 0 {
        let fewer = |n: usize| {
            if n == 0 {
                0
            } else {
                args.source_samples.max(1)
            }
        };
        let source = BakeOptions {
            bounces: options.bounces - 1,
            sky_samples: fewer(options.sky_samples),
            bounce_samples: fewer(options.bounce_samples),
            ..options
        };
        Some(bake(&scene, &light, &source)?)
    } else {
        None
    };
    let pts: Vec<Point> = points.iter().map(|p| p.1).collect();
    let e = irradiance_at_points(&scene, &light, &options, &pts, maps.as_ref());
    let mut text =
        String::from("point_id,x,y,z,nx,ny,nz,E_sun_lux,E_sky_lux,E_bounce_lux,E_total_lux\n");
    for ((id, p), [sun, sky, b]) in points.iter().zip(&e) {
        let (es, ek, eb) = (luminance(*sun), luminance(*sky), luminance(*b));
        text.push_str(&format!(
            "{id},{},{},{},{},{},{},{es:.3},{ek:.3},{eb:.3},{:.3}\n",
            p.position.x,
            p.position.y,
            p.position.z,
            p.normal.x,
            p.normal.y,
            p.normal.z,
            es + ek + eb
        ));
    }
    match &args.output {
        Some(path) => write_bytes_atomically(path, text.as_bytes())
            .with_context(|| format!("writing {}", path.display()))?,
        None => print!("{text}"),
    }
    Ok(())
}
