//! Bake stage: texel density, sun and sky samples and bounces against a high-sample reference
//! at sensor points (receiver triangle centroids, face normals), with the bake's time.
//!
//! * `texel density`: the lightmap itself, read at each sensor's nearest texel of the same
//!   orientation (what a viewer shows), total irradiance, against the reference computed at
//!   the sensor point.
//! * `sun samples`, `sky samples`: that layer at the sensor points by the baker's own
//!   functions ([`irradiance_at_points`]) against the reference's same layer (penumbra noise,
//!   sky-visibility noise).
//! * `bounces`: total irradiance (sun + sky + bounced) at the sensors against the reference's
//!   (3 bounces).
//!
//! Error: relative RMS of irradiance luminance (lux) over the sensors. Time: one whole bake
//! (atlas, texels, BVH and every layer) at that setting. The sun is low in the north-north-west
//! so the wall across the bowl's mouth throws a penumbra over the floor and the first tiers.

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

/// Every `stride`-th receiver triangle's centroid and face normal.
pub fn sensors(mesh: &Mesh, count: usize) -> Vec<Point> {
    let receivers: Vec<&[u32; 3]> = mesh
        .triangles
        .iter()
        .filter(|t| mesh.role(t[0] as usize) == Role::Receiver)
        .collect();
    let stride = (receivers.len() / count.max(1)).max(1);
    receivers
        .iter()
        .step_by(stride)
        .map(|t| {
            let [a, b, c] = t.map(|i| mesh.positions[i as usize]);
            Point {
                position: (a + b + c) / 3.0,
                normal: crate::bake::atlas::face_normal(&mesh.positions, &mesh.normals, **t),
            }
        })
        .collect()
}

/// Total irradiance luminance of the nearest texel facing like `p`.
fn lightmap_at(scene: &BakeScene, maps: &Lightmaps, total: &[[f32; 3]], p: &Point) -> f64 {
    let mut best = (f32::INFINITY, 0.0);
    for t in &scene.texels.texels {
        if t.normal.dot(p.normal) < 0.9 {
            continue;
        }
        let d = t.position.distance_squared(p.position);
        if d < best.0 {
            best = (d, f64::from(luminance(total[t.pixel as usize])));
        }
    }
    debug_assert_eq!(total.len(), maps.width * maps.height);
    best.1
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
    let points = sensors(&mesh, if q { 40 } else { 200 });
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
    let timed_bake = |t: f32, o: &BakeOptions| -> Result<(BakeScene, Lightmaps, f64), TradeoffError> {
        let start = std::time::Instant::now();
        let scene = BakeScene::new(&mesh, density(t)).map_err(err)?;
        let maps = bake(&scene, &light, o).map_err(err)?;
        Ok((scene, maps, start.elapsed().as_secs_f64()))
    };
    let mut rows = Vec::new();
    let row = |series: &str, setting: String, knob: f64, time_s: f64, error: f64, texels: usize| Row {
        stage: "bake",
        series: series.into(),
        setting,
        knob_value: knob,
        time_s,
        error,
        metric: "relative RMS irradiance error at sensor points vs high-sample reference",
        extra: vec![("texels", texels as f64)],
    };
    let densities: &[f32] = if q { &[0.25, 0.5, 1.0, 2.0] } else { &[0.25, 0.5, 1.0, 2.0, 4.0, 8.0] };
    for &t in densities {
        let (scene, maps, s) = timed_bake(t, &mid)?;
        let total = maps.total();
        let got: Vec<f64> = points.iter().map(|p| lightmap_at(&scene, &maps, &total, p)).collect();
        rows.push(row(
            "texel density",
            format!("texels_per_m={t}"),
            f64::from(t),
            s,
            relative_rms(&got, &ref_total),
            scene.texels.texels.len(),
        ));
    }
    let work_density = 1.0;
    let counts: &[usize] = if q { &[1, 4, 16, 64] } else { &[1, 4, 16, 64, 256] };
    for (series, k) in [("sun samples", 0usize), ("sky samples", 1)] {
        let ref_layer = layer(&reference, Some(k));
        for &n in counts {
            let n = if k == 1 { n * 4 } else { n };
            let o = if k == 0 {
                BakeOptions { sun_samples: n, bounces: 0, ..mid }
            } else {
                BakeOptions { sky_samples: n, bounces: 0, ..mid }
            };
            let (scene, _, s) = timed_bake(work_density, &o)?;
            let got = layer(&irradiance_at_points(&scene, &light, &o, &points, None), Some(k));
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
        let got = layer(&irradiance_at_points(&scene, &light, &o, &points, Some(&maps)), None);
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
            "{} sensor points ({sensors_lit} in direct sun) on the receivers of a {}-triangle \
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
