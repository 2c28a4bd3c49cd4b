//! Writes the exact occlusion rays of `velum prt SCENE` (default options: DSR for every
//! vertex, 512 cosine-weighted samples, corner-aware offsets) to a binary file, so that another
//! ray tracer can be timed on the same rays: `cargo run --profile bench --example prt_rays --
//! presets/scenes/tiers.toml rays.bin`. It first times Velum's own occlusion of those rays
//! held in memory (three runs, all threads), so both tracers are timed on the same work with no
//! sampling or SH in it. Used by `benches/embree/run.sh`; the file layout is in
//! `benches/embree/occlusion.c`.

use std::io::{BufWriter, Write};
use std::time::Instant;

use glam::Vec3;
use rayon::prelude::*;
use velum::accel::{build, triangles_of};
use velum::offset::ray_origins;
use velum::prt::PrtOptions;
use velum::prt::selfhit::min_hit_distance_m;
use velum::sampling::cosine_directions;
use velum::scene::load;

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [scene, out] = args.as_slice() else {
        anyhow::bail!("usage: prt_rays SCENE OUT.bin");
    };
    let mesh = load(std::path::Path::new(scene))?;
    let options = PrtOptions::default();
    anyhow::ensure!(
        !options.self_hit.ignore_one_ring,
        "the one-ring filter has no counterpart in the dump"
    );
    let origins = ray_origins(&mesh, options.offset);
    let t_min = min_hit_distance_m(&mesh, options.self_hit.min_hit_rel);
    let rays = options.rays;
    // Velum's own answer on these rays, to check the other tracer against.
    let caster = build(
        options.accel,
        triangles_of(&mesh.positions, &mesh.triangles)?,
    )?;
    let filter = velum::accel::RayFilter {
        t_min,
        exclude: &[],
    };
    // Written beside OUT and renamed at the end, so a failure never leaves half a file.
    let partial = format!("{out}.partial");
    let mut w = BufWriter::new(std::fs::File::create(&partial)?);
    let u32s = |w: &mut BufWriter<_>, v: &[u32]| -> std::io::Result<()> {
        v.iter().try_for_each(|x| w.write_all(&x.to_le_bytes()))
    };
    let f32s = |w: &mut BufWriter<_>, v: &[f32]| -> std::io::Result<()> {
        v.iter().try_for_each(|x| w.write_all(&x.to_le_bytes()))
    };
    let (nv, nt) = (mesh.positions.len(), mesh.triangles.len());
    u32s(&mut w, &[nv as u32, nt as u32, rays as u32])?;
    f32s(&mut w, &[t_min])?;
    for p in &mesh.positions {
        f32s(&mut w, &p.to_array())?;
    }
    for t in &mesh.triangles {
        u32s(&mut w, t)?;
    }
    let all: Vec<Vec3> = (0..nv)
        .into_par_iter()
        .flat_map_iter(|v| {
            let mut d = vec![Vec3::ZERO; rays];
            cosine_directions(mesh.normals[v], options.seed, v as u64, &mut d);
            d
        })
        .collect();
    // Velum's occlusion alone on the stored rays (as the other tracer will run them), timed.
    let mut count = 0u64;
    for _ in 0..3 {
        let (w0, c0) = (Instant::now(), cpu_s());
        count = (0..nv)
            .into_par_iter()
            .map_init(
                || vec![false; rays],
                |occluded, v| {
                    let d = &all[v * rays..(v + 1) * rays];
                    caster.occluded_from_filtered(origins[v], d, f32::INFINITY, &filter, occluded);
                    occluded.iter().filter(|&&o| o).count() as u64
                },
            )
            .sum();
        let (wall, cpu) = (w0.elapsed().as_secs_f64(), cpu_s() - c0);
        eprintln!(
            "velum {}: {wall:.3} s wall, {cpu:.3} CPU-s, {:.2} M rays per CPU-s, occluded {count}",
            caster.name(),
            (nv * rays) as f64 / cpu * 1e-6
        );
    }
    for v in 0..nv {
        f32s(&mut w, &origins[v].to_array())?;
        for d in &all[v * rays..(v + 1) * rays] {
            f32s(&mut w, &d.to_array())?;
        }
    }
    w.write_all(&count.to_le_bytes())?;
    w.flush()?;
    drop(w);
    std::fs::rename(&partial, out)?;
    eprintln!("{nv} vertices, {nt} triangles, {rays} rays each, {count} occluded");
    Ok(())
}

/// CPU time of this process (user + system), from `/proc/self/stat` (Linux; 0 elsewhere).
fn cpu_s() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // After the command name's closing parenthesis come fields 3, 4, …: utime and stime are
    // fields 14 and 15, in clock ticks (100 per second on Linux).
    let rest = stat.rsplit_once(')').map_or("", |(_, r)| r);
    let f: Vec<&str> = rest.split_whitespace().collect();
    let tick = |i: usize| f.get(i).and_then(|x| x.parse::<f64>().ok()).unwrap_or(0.0);
    (tick(11) + tick(12)) / 100.0
}
