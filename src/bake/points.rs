//! Irradiance at given points (`velum illuminance`'s sensors), by the baker's own functions:
//! the sun and sky from the point, the bounce gathered from a bake of the same scene and light.

use glam::Vec3;
use rayon::prelude::*;

use super::bounce;
use super::irradiance::{self, SkyLight};
use super::lightmaps::Lightmaps;
use super::options::BakeOptions;
use super::scene::BakeScene;

/// A point to evaluate (`velum illuminance`): position and unit normal, world frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point {
    /// Metres.
    pub position: Vec3,
    /// Unit normal.
    pub normal: Vec3,
}

/// Irradiance at points, by the baker's own functions: (sun, sky, bounce) per point. The bounce
/// term gathers from `maps` (a bake of the same scene and light) when given: the first order
/// from its sun and sky layers, orders 2 to `options.bounces` from its bounce layer, which
/// should therefore hold `options.bounces − 1` iterations (`velum illuminance` bakes so).
pub fn irradiance_at_points(
    scene: &BakeScene,
    light: &SkyLight,
    options: &BakeOptions,
    points: &[Point],
    maps: Option<&Lightmaps>,
) -> Vec<[[f32; 3]; 3]> {
    let eps = scene.texels.epsilon_m;
    let direct_total = maps.map(|m| {
        (0..m.sun.len())
            .map(|i| [0, 1, 2].map(|c| m.sun[i][c] + m.sky[i][c]))
            .collect::<Vec<_>>()
    });
    points
        .par_iter()
        .enumerate()
        .map(|(k, p)| {
            let id = k as u64 | (1u64 << 40);
            let origin = p.position + p.normal * eps;
            let sun = irradiance::sun_irradiance(
                scene.caster.as_ref(),
                origin,
                p.normal,
                &light.sun,
                options.sun_samples,
                options.seed,
                id,
            );
            let sky = irradiance::sky_irradiance(
                scene.caster.as_ref(),
                origin,
                p.normal,
                &light.panorama,
                options.sky_samples,
                options.seed,
                id,
            );
            let bounce = match (maps, &direct_total) {
                (Some(m), Some(direct)) if options.bounces > 0 => {
                    // First-order gather from the baked direct light, then the baked bounce for the rest.
                    let e_sky_up = light.panorama.irradiance_on(Vec3::Y).map(|c| c as f32);
                    let src = bounce::BounceSource {
                        irradiance: direct,
                        sky: Some((light, e_sky_up)),
                    };
                    let mut b = bounce::gather(
                        scene,
                        origin,
                        p.normal,
                        &src,
                        options.bounce_samples,
                        options.seed,
                        id,
                    );
                    if options.bounces > 1 {
                        let src2 = bounce::BounceSource {
                            irradiance: &m.bounce,
                            sky: None,
                        };
                        let b2 = bounce::gather(
                            scene,
                            origin,
                            p.normal,
                            &src2,
                            options.bounce_samples,
                            options.seed ^ 0x77,
                            id,
                        );
                        for c in 0..3 {
                            b[c] += b2[c];
                        }
                    }
                    b
                }
                _ => [0.0; 3],
            };
            [sun, sky, bounce]
        })
        .collect()
}
