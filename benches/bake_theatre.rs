//! The theatre bake of BENCHMARKS.md, phase by phase, in one process: scene setup (atlas,
//! texels, BVH), the full bake (sun, sky, bounces) with each layer's wall time, then a sun-only
//! re-bake one hour later on the cached scene (what the studio does when the time changes).
//! Not a criterion bench (one run of each phase takes seconds to minutes). The scene and the
//! samples are `velum bake`'s flags, from `BAKE_ARGS` (default: the case, Aspendos with
//! the Izenour velum at 10 texels/m, 15 July 2025 16:00, sun 64 + sky 256 + 1 bounce):
//! `BAKE_ARGS="aspendos --texels-per-m 3 --bounces 2" cargo bench --bench bake_theatre`.

use std::time::Instant;

use clap::Parser;
use velum::bake::{BakeScene, bake, rebake_sun};
use velum::cli::bake::LightingArgs;

#[derive(Parser)]
struct Flags {
    #[command(flatten)]
    lighting: LightingArgs,
}

fn main() -> anyhow::Result<()> {
    let args = std::env::var("BAKE_ARGS").unwrap_or_else(|_| {
        "aspendos --hypothesis velum-izenour --site aspendos --date 2025-07-15 --time 16:00 \
         --texels-per-m 10"
            .into()
    });
    let mut argv = vec!["bake_theatre".to_string()];
    argv.extend(args.split_whitespace().map(String::from));
    let l = Flags::try_parse_from(&argv)?.lighting;
    let t = Instant::now();
    let mesh = velum::scene::preset::load_scene(&l.scene, l.hypothesis.as_deref())?;
    let (light, _) = l.light()?;
    let scene_s = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let scene = BakeScene::new(
        &mesh,
        velum::bake::AtlasOptions {
            texels_per_m: l.texels_per_m,
            ..Default::default()
        },
    )?;
    let setup_s = t.elapsed().as_secs_f64();
    let options = l.options();
    let t = Instant::now();
    let mut maps = bake(&scene, &light, &options)?;
    let bake_s = t.elapsed().as_secs_f64();
    println!(
        "{args}\n{} triangles, {} texels; scene + sky {scene_s:.2} s, setup {setup_s:.2} s",
        mesh.triangles.len(),
        scene.texels.texels.len()
    );
    println!(
        "bake (sun {} + sky {} + {} bounce(s) of {}): {bake_s:.2} s = sun {:.2} + sky {:.2} + bounce {:?}",
        options.sun_samples,
        options.sky_samples,
        maps.bounce_iterations,
        options.bounce_samples,
        maps.timings.sun_s,
        maps.timings.sky_s,
        maps.timings.bounce_s
    );
    // One hour later: only the sun layer, on the cached scene.
    let mut later = l.clone();
    later.sky.when.time = later.sky.when.time.map(|t| {
        let h: u32 = t[..2].parse().unwrap_or(16);
        format!("{:02}{}", (h + 1) % 24, &t[2..])
    });
    let (light2, _) = later.light()?;
    let t = Instant::now();
    rebake_sun(&scene, &light2, &options, &mut maps);
    println!(
        "sun-only re-bake one hour later (cached scene): {:.2} s",
        t.elapsed().as_secs_f64()
    );
    Ok(())
}
