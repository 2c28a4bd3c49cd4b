//! Bake stage: texel density, sun and sky samples and bounces against a high-sample reference
//! at sensor points (receiver triangle centroids, face normals), with the bake's time.
//!
//! * `texel density (sun layer)`: the lightmap itself, read at the texel nearest each sensor on
//!   its own triangle (what a viewer shows), against the reference computed at the sensor
//!   point; the direct-sun layer, whose shadow edges are what density resolves (the sky and
//!   bounce layers vary slowly, and their sample noise would hide the trend).
//! * `sun samples`, `sky samples`: that layer at the sensor points by the baker's own
//!   functions ([`irradiance_at_points`]) against the reference's same layer (penumbra noise,
//!   sky-visibility noise).
//! * `bounces`: total irradiance (sun + sky + bounced) at the sensors against the reference's
//!   (3 bounces).
//!
//! Error: relative RMS of irradiance luminance (lux) over the sensors. Time: one whole bake
//! (atlas, texels, BVH and every layer) at that setting. The sun is low in the north-north-west
//! so the wall across the bowl's mouth throws a penumbra over the floor and the first tiers.

use glam::Vec3;

use super::score::relative_rms;
use super::{Row, Stage, StageReport, TradeoffError, TradeoffOptions};
use crate::bake::{
    AtlasOptions, BakeOptions, BakeScene, Lightmaps, Point, SkyLight, bake, irradiance_at_points,
};
use crate::color::luminance;
use crate::scene::{Mesh, Role};
use crate::sky::probe::{ProbeQuality, ProbeRequest, make_probe};
use crate::sky::{DiscMode, SkyConditions};

fn err(e: impl std::fmt::Display) -> TradeoffError {
    TradeoffError::stage(Stage::Bake, e)
}

/// Radical inverse of `k` in base `b` (Halton).
fn radical_inverse(mut k: usize, b: usize) -> f32 {
    let (mut f, mut r) = (1.0f64, 0.0f64);
    while k > 0 {
        f /= b as f64;
        r += f * (k % b) as f64;
        k /= b;
    }
    r as f32
}

/// `count` sensor points spread uniformly by area over the receivers (stratified over the
/// cumulative area, Halton within each triangle), with face normals and triangle indices, so
/// the RMS over them is an area average.
pub fn sensors(mesh: &Mesh, count: usize) -> (Vec<Point>, Vec<u32>) {
    let receivers: Vec<usize> = (0..mesh.triangles.len())
        .filter(|&k| mesh.role(mesh.triangles[k][0] as usize) == Role::Receiver)
        .collect();
    let corners = |k: usize| mesh.triangles[k].map(|i| mesh.positions[i as usize]);
    let mut cumulative = Vec::with_capacity(receivers.len());
    let mut total = 0.0f64;
    for &k in &receivers {
        let [a, b, c] = corners(k);
        total += f64::from((b - a).cross(c - a).length()) / 2.0;
        cumulative.push(total);
    }
    (0..count)
        .filter_map(|s| {
            let u = (s as f64 + 0.5) / count as f64 * total;
            let pick = cumulative
                .partition_point(|&c| c < u)
                .min(receivers.len().checked_sub(1)?);
            let k = receivers[pick];
            let [a, b, c] = corners(k);
            let (r1, r2) = (radical_inverse(s + 1, 2).sqrt(), radical_inverse(s + 1, 3));
            let p = Point {
                position: a * (1.0 - r1) + b * (r1 * (1.0 - r2)) + c * (r1 * r2),
                normal: crate::bake::atlas::face_normal(
                    &mesh.positions,
                    &mesh.normals,
                    mesh.triangles[k],
                ),
            };
            Some((p, k as u32))
        })
        .unzip()
}

/// Luminance of `layer` at the texel nearest to sensor `p` on the sensor's own triangle (what
/// a viewer samples there), or, where that triangle got no texel of its own, at the nearest
/// texel facing the same way.
fn lightmap_at(scene: &BakeScene, layer: &[[f32; 3]], p: &Point, triangle: u32) -> f64 {
    let mut own = (f32::INFINITY, None);
    let mut any = (f32::INFINITY, None);
    for t in &scene.texels.texels {
        let d = t.position.distance_squared(p.position);
        if t.triangle == triangle && d < own.0 {
            own = (d, Some(t.pixel));
        }
        if t.normal.dot(p.normal) >= 0.9 && d < any.0 {
            any = (d, Some(t.pixel));
        }
    }
    own.1
        .or(any.1)
        .map_or(0.0, |px| f64::from(luminance(layer[px as usize])))
}

/// Measures the bake stage.
pub fn measure(options: &TradeoffOptions) -> Result<StageReport, TradeoffError> {
    let q = options.quick;
    let mesh = super::scene(options).map_err(err)?;
    let (el, az) = (14.0, 340.0);
    let conditions = SkyConditions {
        sun_direction: crate::sun::world_direction(el, az).as_vec3(),
        sun_elevation_deg: el,
        sun_azimuth_deg: az,
        ..SkyConditions::default()
    };
    let probe = make_probe(&ProbeRequest {
        conditions,
        model: "physical".into(),
        quality: ProbeQuality::Standard,
        width: 128,
        disc: DiscMode::Omit,
    })
    .map_err(err)?;
    let light = SkyLight {
        panorama: probe.panorama,
        sun: probe.sun,
    };
    let (points, sensor_triangles) = sensors(&mesh, if q { 600 } else { 3000 });
    let density = |t: f32| AtlasOptions {
        texels_per_m: t,
        ..AtlasOptions::default()
    };
    let reference_options = if q {
        BakeOptions {
            sun_samples: 256,
            sky_samples: 1024,
            bounce_samples: 256,
            bounces: 3,
            ..BakeOptions::default()
        }
    } else {
        BakeOptions {
            sun_samples: 1024,
            sky_samples: 4096,
            bounce_samples: 1024,
            bounces: 3,
            ..BakeOptions::default()
        }
    };
    let ref_density = if q { 2.0 } else { 4.0 };
    let ref_scene = BakeScene::new(&mesh, density(ref_density)).map_err(err)?;
    let ref_maps = bake(&ref_scene, &light, &reference_options).map_err(err)?;
    let reference = irradiance_at_points(
        &ref_scene,
        &light,
        &reference_options,
        &points,
        Some(&ref_maps),
    );
    // Sensors a viewer can see: those that receive at least 1 % of the open sky's horizontal
    // irradiance. Points in the closed cavities under the seating (the floor and wall run on
    // behind the tiers) are dark in every bake and would only measure light leaking.
    let e_open = f64::from(luminance(
        light.panorama.irradiance_on(Vec3::Y).map(|c| c as f32),
    ));
    let seen: Vec<usize> = (0..points.len())
        .filter(|&k| f64::from(luminance(reference[k][1])) > 0.01 * e_open)
        .collect();
    let points: Vec<Point> = seen.iter().map(|&k| points[k]).collect();
    let sensor_triangles: Vec<u32> = seen.iter().map(|&k| sensor_triangles[k]).collect();
    let reference: Vec<[[f32; 3]; 3]> = seen.iter().map(|&k| reference[k]).collect();
    let layer = |v: &[[[f32; 3]; 3]], k: Option<usize>| -> Vec<f64> {
        v.iter()
            .map(|l| {
                let rgb = match k {
                    Some(k) => l[k],
                    None => [0, 1, 2].map(|c| l[0][c] + l[1][c] + l[2][c]),
                };
                f64::from(luminance(rgb))
            })
            .collect()
    };
    let ref_total = layer(&reference, None);
    let mid = BakeOptions {
        sun_samples: 64,
        sky_samples: 256,
        bounce_samples: 64,
        bounces: 1,
        ..BakeOptions::default()
    };
    let timed_bake =
        |t: f32, o: &BakeOptions| -> Result<(BakeScene, Lightmaps, f64), TradeoffError> {
            let start = std::time::Instant::now();
            let scene = BakeScene::new(&mesh, density(t)).map_err(err)?;
            let maps = bake(&scene, &light, o).map_err(err)?;
            Ok((scene, maps, start.elapsed().as_secs_f64()))
        };
    let mut rows = Vec::new();
    let row =
        |series: &str, setting: String, knob: f64, time_s: f64, error: f64, texels: usize| Row {
            stage: "bake",
            series: series.into(),
            setting,
            knob_value: knob,
            time_s,
            error,
            metric: "relative RMS irradiance error at sensor points vs high-sample reference",
            extra: vec![("texels", texels as f64)],
        };
    let densities: &[f32] = if q {
        &[0.25, 0.5, 1.0, 2.0]
    } else {
        &[0.25, 0.5, 1.0, 2.0, 4.0, 8.0]
    };
    let ref_sun = layer(&reference, Some(0));
    for &t in densities {
        let (scene, maps, s) = timed_bake(t, &mid)?;
        let got: Vec<f64> = points
            .iter()
            .zip(&sensor_triangles)
            .map(|(p, k)| lightmap_at(&scene, &maps.sun, p, *k))
            .collect();
        rows.push(row(
            "texel density (sun layer)",
            format!("texels_per_m={t}"),
            f64::from(t),
            s,
            relative_rms(&got, &ref_sun),
            scene.texels.texels.len(),
        ));
    }
    let work_density = 1.0;
    let counts: &[usize] = if q {
        &[1, 4, 16, 64]
    } else {
        &[1, 4, 16, 64, 256]
    };
    for (series, k) in [("sun samples", 0usize), ("sky samples", 1)] {
        let ref_layer = layer(&reference, Some(k));
        for &n in counts {
            let n = if k == 1 { n * 4 } else { n };
            let o = if k == 0 {
                BakeOptions {
                    sun_samples: n,
                    bounces: 0,
                    ..mid
                }
            } else {
                BakeOptions {
                    sky_samples: n,
                    bounces: 0,
                    ..mid
                }
            };
            let (scene, _, s) = timed_bake(work_density, &o)?;
            let got = layer(
                &irradiance_at_points(&scene, &light, &o, &points, None),
                Some(k),
            );
            rows.push(row(
                series,
                format!("{}={n}", series.replace(' ', "_")),
                n as f64,
                s,
                relative_rms(&got, &ref_layer),
                scene.texels.texels.len(),
            ));
        }
    }
    for bounces in 0..=3usize {
        let o = BakeOptions { bounces, ..mid };
        let (scene, maps, s) = timed_bake(work_density, &o)?;
        let got = layer(
            &irradiance_at_points(&scene, &light, &o, &points, Some(&maps)),
            None,
        );
        rows.push(row(
            "bounces",
            format!("bounces={bounces}"),
            bounces as f64,
            s,
            relative_rms(&got, &ref_total),
            scene.texels.texels.len(),
        ));
    }
    let sensors_lit = reference.iter().filter(|l| luminance(l[0]) > 0.0).count();
    Ok(StageReport {
        stage: Stage::Bake,
        reference: format!(
            "{} sensor points ({sensors_lit} in direct sun) on the visible receivers of a {}-triangle \
             scene, sun {el}° high at azimuth {az}°; reference: {} sun, {} sky, {} bounce \
             samples, 3 bounces, {ref_density} texels/m; others at 64/256/64, 1 bounce, 1 texel/m \
             unless swept; time is a whole bake",
            points.len(),
            mesh.triangles.len(),
            reference_options.sun_samples,
            reference_options.sky_samples,
            reference_options.bounce_samples,
        ),
        rows,
        notes: vec![
            "bounces = 0 runs no bounce pass (bake_bounces returns before casting a ray): its \
             time is the direct layers' alone."
                .into(),
        ],
    })
}
