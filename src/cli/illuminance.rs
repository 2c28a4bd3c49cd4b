//! `velum illuminance SCENE --points P.csv`: irradiance at points by the baker's own code
//! (`bake::sample_points`), each point sampled in independent batches to a target standard
//! error. Its lighting flags are `velum bake`'s ([`LightingArgs`]).

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use clap::Args;
use glam::Vec3;

use super::bake::{LightingArgs, POINT_SUN_SAMPLES, lighting_inputs};
use crate::bake::{
    AtlasOptions, BakeOptions, BakeScene, Point, PointSampling, bake, sample_points,
};
use crate::color::luminance;
use crate::io::atomic::write_bytes_atomically;
use crate::io::clobber::Outputs;
use crate::scene::preset::load_scene_at;

/// Samples over the solar disc per texel unless `--sun-samples` says otherwise.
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
    /// Target standard error of each point's total, as a fraction of it: each point takes a
    /// pilot of 16 batches of `--sun-samples`, `--sky-samples` and `--bounce-samples`, then as
    /// many as the pilot's spread says this needs (0: always `--max-samples`).
    #[arg(long = "target-error", default_value_t = PointSampling::default().target_rel_error)]
    pub target_error: f64,
    /// Most sky rays per point (batches of `--sky-samples`, a discarded pilot's included; the
    /// sun and gather samples grow with the batches).
    #[arg(long = "max-samples", default_value_t = 131_072)]
    pub max_samples: usize,
}

/// CPU seconds this process has used (user + system, all threads), where the system says
/// (Linux's `/proc/self/stat`, in its fixed 100 ticks a second); `None` elsewhere.
fn process_cpu_s() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the command's closing parenthesis: state is field 3, utime 14, stime 15.
    let rest = &stat[stat.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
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
    if out.is_empty() {
        bail!(
            "{}: no points: expected a header point_id,x,y,z,nx,ny,nz and at least one row",
            path.display()
        );
    }
    Ok(out)
}

/// Runs `velum illuminance`.
pub fn run_illuminance(args: &IlluminanceArgs) -> Result<()> {
    let l = &args.lighting;
    l.check()?;
    if args.source_samples == 0 || args.source_samples > crate::bake::MAX_SAMPLES {
        bail!(
            "--source-samples {}: expected 1 to {} rays per texel",
            args.source_samples,
            crate::bake::MAX_SAMPLES
        );
    }
    if !(args.target_error.is_finite() && (0.0..1.0).contains(&args.target_error)) {
        bail!(
            "--target-error {}: expected a fraction of each point's total in [0, 1) (0.01 = 1 %)",
            args.target_error
        );
    }
    let min_batches = PointSampling::default().min_batches;
    let max_batches = args.max_samples / l.sky_samples.max(1);
    if max_batches < min_batches || args.max_samples > crate::bake::MAX_SAMPLES * 64 {
        bail!(
            "--max-samples {}: expected {} to {} sky rays per point (at least {min_batches} batches of --sky-samples {})",
            args.max_samples,
            min_batches * l.sky_samples,
            crate::bake::MAX_SAMPLES * 64,
            l.sky_samples
        );
    }
    let sampling = PointSampling {
        min_batches,
        max_batches,
        target_rel_error: args.target_error,
    };
    let mut inputs = lighting_inputs(l);
    inputs.push(args.points.clone());
    Outputs::new()
        .maybe("-o", args.output.as_ref())
        .check(&inputs)?;
    let points = read_points(&args.points)?;
    let mesh = load_scene_at(&l.scene, l.hypothesis.as_deref(), l.lod)?;
    let (light, _) = l.light()?;
    let scene = BakeScene::new(
        &mesh,
        AtlasOptions {
            texels_per_m: l.texels_per_m,
            ..AtlasOptions::default()
        },
    )?;
    // The source bake takes a texel's sun samples; the points' batches their own.
    let source_options = l.options();
    let options = BakeOptions {
        sun_samples: l.sun_samples.unwrap_or(POINT_SUN_SAMPLES),
        ..source_options
    };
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
            sun_samples: source_options.sun_samples,
            sky_samples: fewer(options.sky_samples),
            bounce_samples: fewer(options.bounce_samples),
            ..options
        };
        Some(bake(&scene, &light, &source)?)
    } else {
        None
    };
    let pts: Vec<Point> = points.iter().map(|p| p.1).collect();
    let (started, cpu0) = (std::time::Instant::now(), process_cpu_s());
    let e = sample_points(&scene, &light, &options, &sampling, &pts, maps.as_ref());
    let points_s = started.elapsed().as_secs_f64();
    let points_cpu = process_cpu_s().zip(cpu0).map(|(b, a)| b - a);
    let mut text = String::from(
        "point_id,x,y,z,nx,ny,nz,E_sun_lux,E_sky_lux,E_bounce_lux,E_total_lux,E_total_std_error_lux,batches\n",
    );
    for ((id, p), est) in points.iter().zip(&e) {
        let [sun, sky, b] = &est.layers;
        let (es, ek, eb) = (luminance(*sun), luminance(*sky), luminance(*b));
        text.push_str(&format!(
            "{id},{},{},{},{},{},{},{es:.3},{ek:.3},{eb:.3},{:.3},{:.3},{}\n",
            p.position.x,
            p.position.y,
            p.position.z,
            p.normal.x,
            p.normal.y,
            p.normal.z,
            es + ek + eb,
            est.std_error_lux,
            est.batches
        ));
    }
    let batches: usize = e.iter().map(|p| p.batches).sum();
    let discarded: usize = e.iter().map(|p| p.discarded_batches).sum();
    let restarted = e.iter().filter(|p| p.discarded_batches > 0).count();
    let worst = e
        .iter()
        .map(|p| p.std_error_lux / p.total_lux().max(1e-30))
        .fold(0.0f64, f64::max);
    // With -o, a summary on stderr (on standard output the CSV is all there is).
    if args.output.is_some() {
        let cpu = points_cpu.map_or(String::new(), |c| format!(" ({c:.3} CPU-s)"));
        eprintln!(
            "{} points in {points_s:.3} s{cpu}: {batches} batches of {} sun, {} sky, {} gather samples \
             (and {discarded} pilot batches discarded at the {restarted} points given an open \
             table); largest standard error {:.2} % of the point's total",
            e.len(),
            options.sun_samples,
            options.sky_samples,
            if options.bounces > 0 {
                options.bounce_samples
            } else {
                0
            },
            100.0 * worst
        );
    }
    match &args.output {
        Some(path) => write_bytes_atomically(path, text.as_bytes())
            .with_context(|| format!("writing {}", path.display()))?,
        None => super::stdout::write_all(text.as_bytes())?,
    }
    Ok(())
}
