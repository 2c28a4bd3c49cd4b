//! `velum bake SCENE -o DIR`: lightmap layers of a scene under a sky, and the lighting flags
//! (`LightingArgs`) it shares with `velum illuminance` (`cli/illuminance.rs`). The sky flags are
//! `velum probe`'s ([`SkyArgs`]).

use std::path::PathBuf;

use anyhow::{Result, bail};
use clap::Args;
use serde_json::json;

use super::probe::SkyArgs;
use super::progress::progress_bar;
use crate::bake::output::{bake_file_names, write_lightmaps, write_scene_glb};
use crate::bake::{
    Addition, AtlasOptions, BakeOptions, BakeScene, SkyLight, Sparsity, bake_hypothesis, bake_with,
    lightmap_mesh,
};
use crate::control::Control;
use crate::export::probe::probe_request;
use crate::io::atomic::OutputSet;
use crate::io::clobber::Outputs;
use crate::io::metadata::Metadata;
use crate::scene::Role;
use crate::scene::preset::{load_scene_at, theatre_preset};
use crate::sky::DiscMode;
use crate::sky::probe::make_probe;

/// Samples over the solar disc per texel unless `--sun-samples` says otherwise.
pub const TEXEL_SUN_SAMPLES: usize = 64;
/// Samples over the solar disc per batch of a point (`velum illuminance`).
pub const POINT_SUN_SAMPLES: usize = 1024;

/// Scene, samples and bounces shared by `bake` and `illuminance`.
#[derive(Debug, Clone, Args)]
pub struct LightingArgs {
    /// Scene preset (aspendos) or a .glb/.gltf/.obj/.toml path.
    pub scene: String,
    /// Restoration hypothesis of a theatre preset (present-state, velum-izenour, velum-debernardi, roof-lanckoronski); `velum bake` also takes several (`a,b`, or `all`), derived from the present state's bake.
    #[arg(long)]
    pub hypothesis: Option<String>,
    /// Level of detail of a theatre preset: preview (about a third of the fine counts) or full
    /// (over the preset's `lod`).
    #[arg(long)]
    pub lod: Option<crate::scene::theatre::Lod>,
    #[command(flatten)]
    pub sky: SkyArgs,
    /// Lightmap texel density, texels per metre.
    #[arg(long = "texels-per-m", default_value_t = 10.0)]
    pub texels_per_m: f32,
    /// Stratified samples over the solar disc (default 64 per texel; `velum illuminance`:
    /// 1024 per batch, since only points in a penumbra trace them all and there the sun's
    /// edge is the noisiest part of a point's light).
    #[arg(long = "sun-samples")]
    pub sun_samples: Option<usize>,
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
        crate::sky::probe::check_width(self.sky_width, "--sky-width")?;
        let resolved = self.sky.request().resolve()?;
        let probe = make_probe(&probe_request(
            &resolved,
            self.sky.quality,
            self.sky_width,
            DiscMode::Omit,
        ))?;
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

    /// Refuses sample counts, strides, noise allowances and sky widths that would give an
    /// all-zero layer, a meaningless one or unbounded work, naming the flag; then the
    /// library's own check of the options.
    pub fn check(&self) -> Result<()> {
        let max = crate::bake::MAX_SAMPLES;
        for (flag, n) in [
            ("--sun-samples", self.sun_samples()),
            ("--sky-samples", self.sky_samples),
            ("--bounce-samples", self.bounce_samples),
        ] {
            if n == 0 || n > max {
                bail!(
                    "{flag} {n}: expected 1 to {max} samples per texel (0 gives an all-zero layer)"
                );
            }
        }
        if self.bounces > crate::bake::MAX_BOUNCES {
            bail!(
                "--bounces {}: expected 0 to {}",
                self.bounces,
                crate::bake::MAX_BOUNCES
            );
        }
        for (flag, stride) in [
            ("--sky-stride", self.sky_stride),
            ("--bounce-stride", self.bounce_stride),
        ] {
            if stride == 0 || stride > 64 {
                bail!("{flag} {stride}: expected 1 (every texel) to 64 texels");
            }
        }
        for (flag, noise) in [
            ("--sky-noise", self.sky_noise),
            ("--bounce-noise", self.bounce_noise),
        ] {
            if !(noise.is_finite() && noise >= 0.0) {
                bail!("{flag} {noise}: expected a finite allowance ≥ 0 (relative standard errors)");
            }
        }
        if !(self.bounce_resolution.is_finite() && self.bounce_resolution > 0.0) {
            bail!(
                "--bounce-resolution {}: expected a positive fraction of --texels-per-m",
                self.bounce_resolution
            );
        }
        let max_width = crate::sky::probe::MAX_PROBE_WIDTH;
        if self.sky_width < 8 || !self.sky_width.is_multiple_of(2) || self.sky_width > max_width {
            bail!(
                "--sky-width {}: expected an even number of pixels from 8 to {max_width}",
                self.sky_width
            );
        }
        if !(self.texels_per_m.is_finite() && self.texels_per_m > 0.0) {
            bail!(
                "--texels-per-m {}: expected a positive texel density",
                self.texels_per_m
            );
        }
        self.options().check()?;
        Ok(())
    }

    /// `--sun-samples`, or a texel's default (64).
    pub fn sun_samples(&self) -> usize {
        self.sun_samples.unwrap_or(TEXEL_SUN_SAMPLES)
    }

    /// The bake options these flags describe.
    pub fn options(&self) -> BakeOptions {
        let d = BakeOptions::default();
        BakeOptions {
            sun_samples: self.sun_samples(),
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
    /// Output directory (sun/sky/bounce/total .exr and .png, lightmaps.json, scene.glb); with
    /// several hypotheses (`--hypothesis a,b` or `all`), one subdirectory each.
    #[arg(short = 'o', long)]
    pub output: PathBuf,
    /// No progress bar (the summary lines stay).
    #[arg(long)]
    pub quiet: bool,
}

/// Runs `bake` under a bar that follows its fraction done (hidden with `--quiet`, and by
/// indicatif when stderr is not a terminal), cleared when it returns.
fn with_bar<T>(quiet: bool, what: &str, bake: impl FnOnce(Control) -> T) -> T {
    const STEPS: f64 = 1000.0;
    let bar = progress_bar(
        quiet,
        STEPS as u64,
        "{msg} {bar:40} {percent:>3} %, {elapsed} elapsed, ETA {eta}",
    );
    bar.set_message(what.to_string());
    let follow = |fraction: f32| bar.set_position((f64::from(fraction) * STEPS) as u64);
    let out = bake(Control {
        cancel: None,
        progress: Some(&follow),
    });
    bar.finish_and_clear();
    out
}

/// The hypotheses `--hypothesis` names: one (or none), a comma-separated list, or `all` of a
/// theatre preset's.
fn hypotheses(l: &LightingArgs) -> Result<Vec<Option<String>>> {
    let Some(h) = &l.hypothesis else {
        return Ok(vec![None]);
    };
    if h == "all" {
        let Some(p) = theatre_preset(&l.scene)? else {
            bail!("--hypothesis all: {} is not a theatre preset", l.scene);
        };
        return Ok(p.hypothesis.keys().cloned().map(Some).collect());
    }
    Ok(h.split(',').map(|s| Some(s.trim().to_string())).collect())
}

/// Runs `velum bake`: one scene, or several hypotheses, each derived from the present state's
/// bake where it is that plus parts (`bake::incremental`; the same layers as a full bake).
pub fn run_bake(args: &BakeArgs) -> Result<()> {
    let l = &args.lighting;
    l.check()?;
    let names = hypotheses(l)?;
    let single = names.len() == 1;
    let dirs: Vec<std::path::PathBuf> = if single {
        vec![args.output.clone()]
    } else {
        names
            .iter()
            .map(|h| args.output.join(h.as_deref().unwrap_or("scene")))
            .collect()
    };
    let mut planned = Outputs::new();
    for dir in &dirs {
        planned.in_dir("-o", dir, bake_file_names());
    }
    planned.check(&lighting_inputs(l))?;
    let base_mesh = load_scene_at(
        &l.scene,
        if single { names[0].as_deref() } else { None },
        l.lod,
    )?;
    let meshes = if single {
        Vec::new()
    } else {
        names
            .iter()
            .map(|h| load_scene_at(&l.scene, h.as_deref(), l.lod))
            .collect::<Result<Vec<_>, _>>()?
    };
    let t0 = std::time::Instant::now();
    let (light, meta) = l.light()?;
    let sky_s = t0.elapsed().as_secs_f64();
    let atlas = AtlasOptions {
        texels_per_m: l.texels_per_m,
        ..AtlasOptions::default()
    };
    let options = l.options();
    let t = std::time::Instant::now();
    let base = BakeScene::new(&base_mesh, atlas)?;
    let setup_s = t.elapsed().as_secs_f64();
    let t = std::time::Instant::now();
    let what = names[0].as_deref().filter(|_| single);
    let base_maps = with_bar(args.quiet, what.unwrap_or("present state"), |control| {
        bake_with(&base, &light, &options, control)
    })?;
    let bake_s = t.elapsed().as_secs_f64();
    let own = |hypothesis: Option<String>| Baked {
        hypothesis,
        derived: None,
        setup_s,
        bake_s,
    };
    // Every hypothesis's files are one set: written all, or (on an error or a signal) none.
    let set = OutputSet::open();
    if single {
        let done = own(names[0].clone());
        write_bake(
            &args.output,
            l,
            &base_mesh,
            &base,
            &base_maps,
            &meta,
            sky_s,
            &done,
        )?;
        set.commit()?;
        return Ok(());
    }
    eprintln!(
        "present state (the base): {} texels baked in {bake_s:.2} s (setup {setup_s:.2} s)",
        base.texels.texels.len()
    );
    for (h, mesh) in names.iter().zip(&meshes) {
        let dir = args.output.join(h.as_deref().unwrap_or("scene"));
        if mesh.triangles.len() == base_mesh.triangles.len() && Addition::new(&base, mesh).is_ok() {
            // The present state itself: the base's bake.
            let done = own(h.clone());
            write_bake(&dir, l, mesh, &base, &base_maps, &meta, sky_s, &done)?;
            continue;
        }
        let t = std::time::Instant::now();
        let hb = with_bar(args.quiet, h.as_deref().unwrap_or("scene"), |control| {
            bake_hypothesis(&base, &base_maps, mesh, &light, &options, control)
        })?;
        let done = Baked {
            hypothesis: h.clone(),
            derived: Some(hb.full_bake_reason.clone()),
            setup_s: 0.0,
            bake_s: t.elapsed().as_secs_f64(),
        };
        if let Some(why) = &hb.full_bake_reason {
            eprintln!("{}: baked in full: {why}", h.as_deref().unwrap_or("scene"));
        }
        write_bake(&dir, l, mesh, &hb.scene, &hb.maps, &meta, sky_s, &done)?;
    }
    set.commit()?;
    Ok(())
}

/// The files the scene and sky flags read: the scene file when it names one (a preset name
/// reads only bundled data), --epw, and --site/--weather files.
pub fn lighting_inputs(l: &LightingArgs) -> Vec<std::path::PathBuf> {
    let mut inputs = super::named_files([Some(l.scene.as_str())]);
    inputs.extend(super::probe::sky_inputs(&l.sky));
    inputs
}

/// How one bake of `velum bake` was made.
struct Baked {
    /// Its hypothesis.
    hypothesis: Option<String>,
    /// `None`: a bake of its own; `Some(None)`: derived from the present state's bake;
    /// `Some(Some(why))`: baked in full because it could not be.
    derived: Option<Option<String>>,
    /// Atlas, texels and caster (0 when derived: inside `bake_s`).
    setup_s: f64,
    /// The layers.
    bake_s: f64,
}

/// Writes one bake's layers, report and `.glb` into `dir`, and its summary line.
#[allow(clippy::too_many_arguments)]
fn write_bake(
    dir: &std::path::Path,
    l: &LightingArgs,
    mesh: &crate::scene::Mesh,
    scene: &BakeScene,
    maps: &crate::bake::Lightmaps,
    meta: &Metadata,
    sky_s: f64,
    done: &Baked,
) -> Result<()> {
    let options = l.options();
    let (setup_s, bake_s) = (done.setup_s, done.bake_s);
    let mut meta = meta.clone();
    meta.text("scene", l.scene.clone())
        .text(
            "hypothesis",
            done.hypothesis
                .clone()
                .unwrap_or_else(|| "present-state".into()),
        )
        .number("texels_per_m", f64::from(l.texels_per_m))
        .number("sun_samples", options.sun_samples as f64)
        .number("sky_samples", options.sky_samples as f64)
        .number("bounces", options.bounces as f64)
        .number("bounce_resolution", f64::from(options.bounce_resolution))
        .number(
            "bounce_record_spacing",
            f64::from(options.bounce_record_spacing),
        );
    let receivers = mesh
        .parts
        .iter()
        .filter(|p| p.role == Role::Receiver)
        .count();
    let t = &maps.timings;
    let texels = scene.texels.texels.len();
    let report = json!({
        "scene": l.scene, "hypothesis": done.hypothesis, "triangles": mesh.triangles.len(), "receiver_parts": receivers,
        "atlas_width": maps.width, "atlas_height": maps.height, "charts": scene.atlas.charts.len(), "texels": texels,
        "bounce_iterations": maps.bounce_iterations, "sky_s": sky_s, "setup_s": setup_s, "bake_s": bake_s,
        "sun_layer_s": t.sun_s, "sky_layer_s": t.sky_s, "bounce_iteration_s": t.bounce_s,
        "sky_texels_traced": t.sky_texels_traced, "bounce_texels_traced": t.bounce_texels_traced,
        "derived_from_present_state": matches!(done.derived, Some(None)),
        "full_bake_reason": done.derived.clone().flatten(),
        "sun_texels_reused": t.sun_texels_reused, "sun_texels_recomputed": texels - t.sun_texels_reused,
        "sky_texels_reused": t.sky_texels_reused, "sky_texels_recomputed": t.sky_texels_traced - t.sky_texels_reused,
    });
    write_lightmaps(dir, maps, &meta, &report)?;
    let name = match &done.hypothesis {
        Some(h) => format!("{} ({h})", l.scene),
        None => l.scene.clone(),
    };
    let hypothesis = done.hypothesis.as_deref().unwrap_or("present-state");
    write_scene_glb(
        dir,
        &lightmap_mesh(mesh, &scene.atlas),
        maps,
        &meta,
        &name,
        hypothesis,
    )?;
    let bounce_s: Vec<String> = t.bounce_s.iter().map(|s| format!("{s:.2}")).collect();
    let derived = match &done.derived {
        Some(None) => format!(
            "; derived from the present state: sun reused at {} of {texels} texels, sky at {} of {} traced",
            t.sun_texels_reused, t.sky_texels_reused, t.sky_texels_traced
        ),
        _ => String::new(),
    };
    eprintln!(
        "{} triangles, {} charts, {texels} texels in {}×{}: sun {} + sky {} + {} bounce(s) in {:.2} s (sun layer {:.2} s, sky layer {:.2} s over {} traced texels, bounce [{}] s over {:?}; setup {:.2} s, sky model {:.2} s{derived}) → {}",
        mesh.triangles.len(),
        scene.atlas.charts.len(),
        maps.width,
        maps.height,
        options.sun_samples,
        options.sky_samples,
        maps.bounce_iterations,
        bake_s,
        t.sun_s,
        t.sky_s,
        t.sky_texels_traced,
        bounce_s.join(", "),
        t.bounce_texels_traced,
        setup_s,
        sky_s,
        dir.display()
    );
    Ok(())
}
