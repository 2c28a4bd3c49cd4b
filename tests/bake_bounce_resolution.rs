//! The bounce layer gathered on a coarser texel layout (`BakeOptions::bounce_resolution`)
//! against analytic truth: the light a floor receives from a uniformly lit wall standing on it is
//! ρ·E_wall·F, F the view factor from the floor element to the wall rectangle (computed here by
//! quadrature of cos θ₁ cos θ₂ / (π r²), nothing of the baker); and the white furnace (a closed
//! box converges to ρ/(1−ρ) of its direct light) at every resolution; a resolution of
//! zero, below or NaN refused by name.

use glam::Vec3;
use velum::bake::{AtlasOptions, BakeOptions, BakeScene, bake_bounces};
use velum::color::luminance;
use velum::scene::generate::corner;

const SIDE_M: f32 = 6.0;
const E_WALL: f32 = 1000.0;
const RHO_WALL: f32 = 0.5;

/// View factor from a floor element at (x0, 0, z0), normal +y, to the wall x ∈ [−3, 3],
/// y ∈ [0, 6], z = 0 (normal +z): midpoint quadrature of y z0 / (π r⁴).
fn view_factor_to_wall(x0: f64, z0: f64) -> f64 {
    let (n, h) = (240usize, f64::from(SIDE_M) / 2.0);
    let d = f64::from(SIDE_M) / n as f64;
    let mut sum = 0.0;
    for i in 0..n {
        let x = -h + (i as f64 + 0.5) * d - x0;
        for j in 0..n {
            let y = (j as f64 + 0.5) * d;
            let r2 = x * x + y * y + z0 * z0;
            sum += y * z0 / (std::f64::consts::PI * r2 * r2);
        }
    }
    sum * d * d
}

#[test]
fn floor_next_to_a_lit_wall_receives_rho_e_times_the_view_factor() {
    let mut mesh = corner(SIDE_M, 4);
    mesh.parts[1].albedo = [RHO_WALL; 3];
    let scene = BakeScene::new(
        &mesh,
        AtlasOptions {
            texels_per_m: 8.0,
            ..AtlasOptions::default()
        },
    )
    .unwrap();
    // Direct light on the wall only (its texels face +z), none on the floor.
    let mut direct = vec![[0.0f32; 3]; scene.atlas.width * scene.atlas.height];
    for t in &scene.texels.texels {
        if t.normal.z > 0.9 {
            direct[t.pixel as usize] = [E_WALL; 3];
        }
    }
    for resolution in [0.25f32, 0.5] {
        let options = BakeOptions {
            bounce_samples: 1024,
            bounces: 1,
            bounce_resolution: resolution,
            ..BakeOptions::default()
        };
        let (bounce, runs) = bake_bounces(&scene, &direct, None, &options);
        assert_eq!(runs, 1);
        // Floor texels in the middle third across, binned by distance from the wall.
        let floor: Vec<(Vec3, f32)> = scene
            .texels
            .texels
            .iter()
            .filter(|t| t.normal.y > 0.9 && t.position.x.abs() < 2.0)
            .map(|t| (t.position, luminance(bounce[t.pixel as usize])))
            .collect();
        let (mut got_all, mut want_all) = (0.0f64, 0.0f64);
        for bin in 1..8 {
            let (z0, z1) = (0.5 * bin as f32, 0.5 * (bin + 1) as f32);
            let inside: Vec<&(Vec3, f32)> = floor
                .iter()
                .filter(|(p, _)| p.z >= z0 && p.z < z1)
                .collect();
            assert!(inside.len() > 100, "{} texels in bin {bin}", inside.len());
            let got = inside.iter().map(|(_, e)| f64::from(*e)).sum::<f64>() / inside.len() as f64;
            let want = inside
                .iter()
                .map(|(p, _)| {
                    f64::from(RHO_WALL * E_WALL)
                        * view_factor_to_wall(f64::from(p.x), f64::from(p.z))
                })
                .sum::<f64>()
                / inside.len() as f64;
            assert!(
                (got / want - 1.0).abs() < 0.05,
                "resolution {resolution}, z {z0}–{z1} m: bounce {got:.2} lux vs ρ·E·F {want:.2}"
            );
            got_all += got;
            want_all += want;
        }
        assert!(
            (got_all / want_all - 1.0).abs() < 0.02,
            "resolution {resolution}: mean {got_all} vs {want_all}"
        );
    }
}

#[test]
fn white_furnace_converges_at_every_bounce_resolution() {
    let rho = 0.5f32;
    let mut mesh = velum::scene::Mesh::default();
    let p = velum::scene::theatre::shapes::part(
        &mut mesh,
        "box",
        velum::scene::Role::Receiver,
        [rho; 3],
    );
    // A closed 2 m box seen from inside: every gather ray hits a wall.
    let (lo, hi) = (Vec3::splat(-1.0), Vec3::splat(1.0));
    for axis in 0..3 {
        for side in [lo, hi] {
            let inward = if side == lo { 1.0 } else { -1.0 };
            let mut n = Vec3::ZERO;
            n[axis] = inward;
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            let corner_at = |a: f32, b: f32| {
                let mut c = side;
                c[u] = a;
                c[v] = b;
                c
            };
            velum::scene::theatre::shapes::quad(
                &mut mesh,
                p,
                [
                    corner_at(-1.0, -1.0),
                    corner_at(1.0, -1.0),
                    corner_at(1.0, 1.0),
                    corner_at(-1.0, 1.0),
                ],
                n,
            );
        }
    }
    mesh.finish("furnace").unwrap();
    let scene = BakeScene::new(
        &mesh,
        AtlasOptions {
            texels_per_m: 6.0,
            ..AtlasOptions::default()
        },
    )
    .unwrap();
    let e0 = 100.0f32;
    let direct = vec![[e0; 3]; scene.atlas.width * scene.atlas.height];
    let expect = e0 * rho / (1.0 - rho);
    for resolution in [1.0f32, 0.5, 0.25] {
        let o = BakeOptions {
            bounce_samples: 64,
            bounces: 40,
            tolerance: 1e-4,
            bounce_resolution: resolution,
            ..BakeOptions::default()
        };
        let (bounce, runs) = bake_bounces(&scene, &direct, None, &o);
        assert!(runs > 5, "{runs} iterations");
        for t in &scene.texels.texels {
            let e = luminance(bounce[t.pixel as usize]);
            assert!(
                (e / expect - 1.0).abs() < 0.02,
                "resolution {resolution}: bounce {e} vs {expect} at {}",
                t.position
            );
        }
    }
}

#[test]
fn a_bounce_resolution_that_is_not_positive_is_refused_by_name() {
    let mesh = corner(2.0, 1);
    let scene = BakeScene::new(&mesh, AtlasOptions::default()).unwrap();
    let light = velum::bake::SkyLight {
        panorama: velum::panorama::Panorama::from_fn(16, |_| [1.0; 3]).unwrap(),
        sun: velum::sky::SunLight::dark(Vec3::Y, 1.0),
    };
    for bad in [0.0f32, -0.5, f32::NAN] {
        let options = BakeOptions {
            sun_samples: 0,
            sky_samples: 4,
            bounce_samples: 4,
            bounce_resolution: bad,
            ..BakeOptions::default()
        };
        match velum::bake::bake(&scene, &light, &options) {
            Err(velum::bake::BakeError::Options(m)) => {
                assert!(m.contains("bounce resolution"), "{m}")
            }
            other => panic!("{bad}: {:?}", other.map(|m| m.bounce_iterations)),
        }
    }
    // Above 1 is the lightmap's own texels, not an error.
    let options = BakeOptions {
        sun_samples: 0,
        sky_samples: 4,
        bounce_samples: 4,
        bounce_resolution: 2.0,
        ..BakeOptions::default()
    };
    assert_eq!(
        velum::bake::bake(&scene, &light, &options)
            .unwrap()
            .bounce_iterations,
        1
    );
}
