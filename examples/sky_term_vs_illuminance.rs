//! The render's sky term against `velum illuminance`'s sky, part by part: the theatre prepared as
//! `velum render` prepares it (its default PRT and coarse bake), points drawn on receiver
//! triangles (area-weighted, a fixed seed), and at each the sky illuminance three ways —
//! the renderer's (the vertices' transfer interpolated across the triangle, dotted with the
//! sky's SH, `π Σ T_i L_i`), the same 3-band DSR cast from the point itself (the SH band
//! limit alone; and with 5 bands), and the baker's rays at the point (`bake::irradiance_at_points`, bounces 0:
//! the truth). Also what the shader's sky would read from the coarse bake's sky layer at the
//! point's texel. Run: `cargo run --example sky_term_vs_illuminance -- [HH:MM] [YYYY-MM-DD]`
//! (default 16:00 on 2025-07-15, the engine test's instant).

use glam::Vec3;
use velum::bake::{BakeOptions, Point, SkyLight, irradiance_at_points};
use velum::color::luminance;
use velum::panorama::Panorama;
use velum::scene::Role;
use velum::sh::ShBasis;
use velum::studio::headless::{RenderRequest, prepare};
use velum::studio::settings::StudioSettings;

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let time = args.first().map_or("16:00", String::as_str);
    let date = args.get(1).map_or("2025-07-15", String::as_str);
    let (h, m) = time.split_once(':').unwrap_or(("16", "00"));
    let settings = StudioSettings {
        date: date.into(),
        minutes: h.parse::<f64>()? * 60.0 + m.parse::<f64>()?,
        ..StudioSettings::default()
    };
    let request = RenderRequest {
        settings: settings.clone(),
        width: 64,
        height: 64,
        bands: 3,
        timed_frames: 0,
        supersample: 1,
    };
    let t0 = std::time::Instant::now();
    let (variant, sky, _) = prepare(&request)?;
    eprintln!("prepared in {:.1} s", t0.elapsed().as_secs_f64());
    let mesh = &variant.mesh;
    let baked = variant.baked.as_ref().expect("the default bakes");
    let scene = &baked.scene;
    let light = SkyLight {
        panorama: Panorama::from_pixels(sky.width, sky.width / 2, sky.pixels.clone())?,
        sun: sky.sun,
    };
    let sh: Vec<[f64; 3]> = sky.sh.rgb.iter().take(9).copied().collect();
    let dot = |t: &[f32]| -> f64 {
        let rgb = [0, 1, 2].map(|c| {
            t.iter()
                .zip(&sh)
                .map(|(a, l)| f64::from(*a) * l[c])
                .sum::<f64>()
                .max(0.0) as f32
        });
        std::f64::consts::PI * f64::from(luminance(rgb))
    };
    // Points: a fixed low-discrepancy draw over receiver triangles, by area.
    let receivers: Vec<usize> = (0..mesh.triangles.len())
        .filter(|&t| mesh.role(mesh.triangles[t][0] as usize) == Role::Receiver)
        .collect();
    let area = |t: usize| {
        let [a, b, c] = mesh.triangles[t].map(|v| mesh.positions[v as usize]);
        0.5 * (b - a).cross(c - a).length()
    };
    let total: f32 = receivers.iter().map(|&t| area(t)).sum();
    let n_points = 4000usize;
    let mut cumulative = Vec::with_capacity(receivers.len());
    let mut acc = 0.0f32;
    for &t in &receivers {
        acc += area(t);
        cumulative.push(acc);
    }
    let mut samples = Vec::new();
    for k in 0..n_points {
        let x = (k as f32 + 0.5) / n_points as f32 * total;
        let i = cumulative
            .partition_point(|&c| c < x)
            .min(receivers.len() - 1);
        let t = receivers[i];
        // Barycentrics from the R2 sequence, folded into the triangle.
        let (mut u, mut v) = (
            (0.5 + k as f64 * 0.754_877_666).fract() as f32,
            (0.5 + k as f64 * 0.569_840_291).fract() as f32,
        );
        if u + v > 1.0 {
            (u, v) = (1.0 - u, 1.0 - v);
        }
        let w = [1.0 - u - v, u, v];
        let tri = mesh.triangles[t];
        let p = tri.iter().zip(w).fold(Vec3::ZERO, |s, (&vi, wi)| {
            s + mesh.positions[vi as usize] * wi
        });
        let [a, b, c] = tri.map(|v| mesh.positions[v as usize]);
        let n = (b - a).cross(c - a).normalize();
        samples.push((t, w, p, n));
    }
    let points: Vec<Point> = samples
        .iter()
        .map(|&(_, _, p, n)| Point {
            position: p,
            normal: n,
        })
        .collect();
    let options = BakeOptions {
        sun_samples: 1,
        sky_samples: 1024,
        bounces: 0,
        ..settings.bake_options()
    };
    let e = irradiance_at_points(scene, &light, &options, &points, None);
    let basis = ShBasis::new(3)?;
    let basis5 = ShBasis::new(5)?;
    let sh5: Vec<[f64; 3]> = velum::sh::project::project_panorama(&light.panorama, 5)?.rgb;
    let dot5 = |t: &[f32]| -> f64 {
        let rgb = [0, 1, 2].map(|c| {
            t.iter()
                .zip(&sh5)
                .map(|(a, l)| f64::from(*a) * l[c])
                .sum::<f64>()
                .max(0.0) as f32
        });
        std::f64::consts::PI * f64::from(luminance(rgb))
    };
    let mut accum5 = vec![0.0f64; 25];
    let mut tpoint5 = vec![0.0f32; 25];
    let rays = 1024;
    let mut dirs = vec![Vec3::ZERO; rays];
    let mut occ = vec![false; rays];
    let mut accum = vec![0.0f64; 9];
    let mut tpoint = vec![0.0f32; 9];
    // Per part: (count, Σ render, Σ point-DSR, Σ truth, Σ lightmap sky, Σ 5-band point DSR).
    let mut per_part: std::collections::BTreeMap<String, [f64; 6]> = Default::default();
    let mut rows = Vec::new();
    for (k, &(t, w, p, n)) in samples.iter().enumerate() {
        let tri = mesh.triangles[t];
        let mut tv = [0.0f32; 9];
        for (&vi, wi) in tri.iter().zip(w) {
            for (o, c) in tv.iter_mut().zip(variant.transfer.vertex(vi as usize, 0)) {
                *o += wi * c;
            }
        }
        let render = dot(&tv);
        velum::prt::dsr::vertex_transfer(
            scene.caster.as_ref(),
            &basis,
            p + n * scene.texels.epsilon_m,
            n,
            k as u64,
            7,
            &mut dirs,
            &mut occ,
            &mut accum,
            &mut tpoint,
        );
        let point_dsr = dot(&tpoint);
        velum::prt::dsr::vertex_transfer(
            scene.caster.as_ref(),
            &basis5,
            p + n * scene.texels.epsilon_m,
            n,
            k as u64,
            7,
            &mut dirs,
            &mut occ,
            &mut accum5,
            &mut tpoint5,
        );
        let point_dsr5 = dot5(&tpoint5);
        let truth = f64::from(luminance(e[k][1]));
        // The bake's sky layer at the point's texel (nearest texel of the triangle's chart).
        let lm = scene
            .atlas
            .triangle_uv
            .get(t)
            .copied()
            .flatten()
            .map(|uv| {
                let q = uv[0] * w[0] + uv[1] * w[1] + uv[2] * w[2];
                let (x, y) = (
                    (q.x.floor() as usize).min(baked.maps.width - 1),
                    (q.y.floor() as usize).min(baked.maps.height - 1),
                );
                f64::from(luminance(baked.maps.sky[y * baked.maps.width + x]))
            })
            .unwrap_or(f64::NAN);
        let name = mesh.parts[mesh.vertex_part[tri[0] as usize] as usize]
            .name
            .clone();
        let s = per_part.entry(name.clone()).or_default();
        for (o, x) in s
            .iter_mut()
            .zip([1.0, render, point_dsr, truth, lm, point_dsr5])
        {
            *o += x;
        }
        rows.push((name, p, render, point_dsr, truth, lm));
    }
    println!(
        "sky illuminance, lux, mean over points (4,000 by area over the receivers), {date} {time}"
    );
    println!(
        "{:22} {:>5} {:>9} {:>9} {:>9} {:>9}  render/truth  pointDSR/truth  lightmap/truth  pointDSR5/truth",
        "part", "n", "render", "pointDSR", "truth", "lightmap"
    );
    for (name, s) in &per_part {
        let c = s[0];
        println!(
            "{name:22} {c:>5} {:>9.0} {:>9.0} {:>9.0} {:>9.0}  {:>12.3}  {:>14.3}  {:>14.3}  {:>15.3}",
            s[1] / c,
            s[2] / c,
            s[3] / c,
            s[4] / c,
            s[1] / s[3],
            s[2] / s[3],
            s[4] / s[3],
            s[5] / s[3]
        );
    }
    // The stage hall, point by point along its axis.
    println!("stage hall points (x, z): render, point DSR, truth, lightmap");
    for (name, p, r, d, t, l) in &rows {
        if name == "stage_hall" && rows.len() < 100_000 {
            println!(
                "  ({:6.2}, {:7.2})  {r:7.0} {d:7.0} {t:7.0} {l:7.0}",
                p.x, p.z
            );
        }
    }
    // The stage hall floor's vertices.
    println!("stage hall vertices: position, render sky");
    for v in 0..mesh.positions.len() {
        if mesh.parts[mesh.vertex_part[v] as usize].name == "stage_hall" {
            println!(
                "  {:?}  kind {}  {:.0}",
                mesh.positions[v],
                variant.transfer.kind_per_vertex[v],
                dot(variant.transfer.vertex(v, 0))
            );
        }
    }
    Ok(())
}
