//! What the default pictures showed wrong in the bounce layer (issue 20, "Artefacts"), each held
//! to a truth the baker does not compute itself:
//!
//! * **a column's halo**: a column standing in a wall's shadow, lit by nothing (black sky, the
//!   sun behind the wall), can only take light from the wall behind it, never add any — the
//!   wall's bounce behind the column is at most the bounce without the column;
//! * **blotchy bounce**: on a flat shaded plane the coarse bake's bounce layer through the
//!   irradiance cache scatters around a high-sample bake's less than a gather at every texel.

use glam::Vec3;
use velum::bake::irradiance::SkyLight;
use velum::bake::{AtlasOptions, BakeOptions, BakeScene, bake};
use velum::color::luminance;
use velum::panorama::Panorama;
use velum::scene::theatre::shapes::{cuboid, part, quad};
use velum::scene::{Mesh, Role};
use velum::sky::SunLight;

/// The sun from +x (behind the wall) at 50° elevation, 1 AU, 100 klx normal.
fn sun_behind_the_wall() -> SunLight {
    let el = 50f32.to_radians();
    let direction = Vec3::new(el.cos(), el.sin(), 0.0);
    let unit = SunLight::new(direction, 1.0, [1.0; 3]);
    let l = 1.0e5 / unit.solid_angle_sr;
    SunLight::new(direction, 1.0, [l; 3])
}

/// A 24 m square ground (receiver, ρ 0.3) with a 10 m wall (receiver, facing −x) along x = 0 and,
/// if asked, a marble column (occluder, ρ 0.7) 0.4 m in front of it.
fn wall_scene(column: bool) -> Mesh {
    let mut mesh = Mesh::default();
    let ground = part(&mut mesh, "ground", Role::Receiver, [0.3; 3]);
    quad(
        &mut mesh,
        ground,
        [
            Vec3::new(-24.0, 0.0, -12.0),
            Vec3::new(-24.0, 0.0, 12.0),
            Vec3::new(0.0, 0.0, 12.0),
            Vec3::new(0.0, 0.0, -12.0),
        ],
        Vec3::Y,
    );
    let wall = part(&mut mesh, "wall", Role::Receiver, [0.3; 3]);
    cuboid(
        &mut mesh,
        wall,
        Vec3::new(0.0, 0.0, -12.0),
        Vec3::new(1.0, 10.0, 12.0),
        true,
    );
    if column {
        let c = part(&mut mesh, "column", Role::Occluder, [0.7; 3]);
        cuboid(
            &mut mesh,
            c,
            Vec3::new(-1.0, 0.0, -0.3),
            Vec3::new(-0.4, 8.0, 0.3),
            true,
        );
    }
    mesh.finish("wall").unwrap();
    mesh
}

/// Mean bounce luminance over the wall's front texels behind the column's place
/// (|z| < 0.6 m, 1–7 m up), and their count.
fn bounce_behind_the_column(column: bool) -> (f64, usize) {
    let mesh = wall_scene(column);
    let scene = BakeScene::new(
        &mesh,
        AtlasOptions {
            texels_per_m: 4.0,
            ..AtlasOptions::default()
        },
    )
    .unwrap();
    let light = SkyLight {
        panorama: Panorama::from_fn(64, |_| [0.0; 3]).unwrap(),
        sun: sun_behind_the_wall(),
    };
    let options = BakeOptions {
        sun_samples: 16,
        sky_samples: 1,
        bounce_samples: 512,
        bounces: 1,
        ..BakeOptions::default()
    };
    let maps = bake(&scene, &light, &options).unwrap();
    let (mut sum, mut n) = (0.0f64, 0usize);
    for t in &scene.texels.texels {
        let p = t.position;
        if t.normal.x < -0.99 && p.x.abs() < 1e-3 && p.z.abs() < 0.6 && (1.0..7.0).contains(&p.y) {
            sum += f64::from(luminance(maps.bounce[t.pixel as usize]));
            n += 1;
        }
    }
    (sum / n.max(1) as f64, n)
}

#[test]
fn an_unlit_column_adds_no_light_to_the_wall_behind_it() {
    let (without, n0) = bounce_behind_the_column(false);
    let (with, n1) = bounce_behind_the_column(true);
    assert!(n0 > 50 && n1 > 50, "{n0} {n1} texels");
    // The ground beyond the wall's 8.4 m shadow lights the wall: a few hundred lux.
    assert!(without > 50.0, "{without} lx without the column");
    eprintln!("wall behind the column: {with:.0} lx with it, {without:.0} lx without");
    // The column hides some of the lit ground and reflects nothing (it has no light), so the
    // wall behind it can only lose light; 5 % for the two bakes' noise.
    assert!(
        with <= 1.05 * without,
        "the wall behind an unlit column takes {with:.0} lx of bounce, {without:.0} lx without the column"
    );
}

/// A 40 m square ground (receiver, ρ 0.3) under a uniform sky and a sun from the west at 50°,
/// with a 12 × 20 m roof slab (occluder) 3 m over it and an 8 m wall 6 m east of it facing the
/// sun: the ground under the roof is in shade, lit mostly by the sunlit wall (as the cavea's
/// shaded risers are by the sunlit stage building).
fn shelter() -> (Mesh, SkyLight) {
    let mut mesh = Mesh::default();
    let ground = part(&mut mesh, "ground", Role::Receiver, [0.3; 3]);
    quad(
        &mut mesh,
        ground,
        [
            Vec3::new(-20.0, 0.0, -20.0),
            Vec3::new(-20.0, 0.0, 20.0),
            Vec3::new(20.0, 0.0, 20.0),
            Vec3::new(20.0, 0.0, -20.0),
        ],
        Vec3::Y,
    );
    let roof = part(&mut mesh, "roof", Role::Occluder, [0.3; 3]);
    cuboid(
        &mut mesh,
        roof,
        Vec3::new(-14.0, 3.0, -10.0),
        Vec3::new(-2.0, 3.3, 10.0),
        false,
    );
    // A sunlit wall east of the shelter, the light its shade sees under the roof's edge.
    let wall = part(&mut mesh, "wall", Role::Receiver, [0.3; 3]);
    cuboid(
        &mut mesh,
        wall,
        Vec3::new(4.0, 0.0, -20.0),
        Vec3::new(5.0, 8.0, 20.0),
        true,
    );
    mesh.finish("shelter").unwrap();
    let el = 50f32.to_radians();
    let direction = Vec3::new(-el.cos(), el.sin(), 0.0);
    let unit = SunLight::new(direction, 1.0, [1.0; 3]);
    let sun = SunLight::new(direction, 1.0, [1.0e5 / unit.solid_angle_sr; 3]);
    let light = SkyLight {
        panorama: Panorama::from_fn(64, |_| [1000.0; 3]).unwrap(),
        sun,
    };
    (mesh, light)
}

/// The bounce layer's luminance at the ground's texels deep in the shelter's shade
/// (−11 < x < −3 on the roof's side of its shadow, |z| < 7), baked with `options`.
fn sheltered_bounce(scene: &BakeScene, light: &SkyLight, options: &BakeOptions) -> Vec<f64> {
    let maps = bake(scene, light, options).unwrap();
    scene
        .texels
        .texels
        .iter()
        .filter(|t| {
            let p = t.position;
            t.normal.y > 0.99 && p.y.abs() < 1e-3 && (-11.0..-3.0).contains(&p.x) && p.z.abs() < 7.0
        })
        .map(|t| f64::from(luminance(maps.bounce[t.pixel as usize])))
        .collect()
}

#[test]
fn the_default_coarse_bounce_is_smooth_in_the_shade() {
    // The default picture's bake (1 texel/m, 256 gather rays, one bounce: the studio's and
    // `velum render`'s `bake_options`), and the same through the irradiance cache with records
    // 1.5 texels apart, against a 4096-ray gather at every texel: the texel-to-texel scatter
    // around it (noise and the cache's interpolation both, and the reference's own ≈ 2.7 %)
    // is what shows as blotches. Measured: 256 rays at every texel scatter by 10.6 % here, the
    // cache's fit over its records by 8.8 % (the shade's bounce falls by about 3× from the
    // roof's edge inwards, which the fit only partly follows).
    let (mesh, light) = shelter();
    let scene = BakeScene::new(
        &mesh,
        AtlasOptions {
            texels_per_m: 1.0,
            ..AtlasOptions::default()
        },
    )
    .unwrap();
    let default = velum::studio::settings::StudioSettings::default().bake_options();
    let reference = BakeOptions {
        bounce_samples: 4096,
        bounce_record_spacing: 0.0,
        ..default
    };
    let truth = sheltered_bounce(&scene, &light, &reference);
    let rms = |values: &[f64]| {
        let s: f64 = values
            .iter()
            .zip(&truth)
            .map(|(v, t)| (v / t - 1.0).powi(2))
            .sum();
        (s / values.len() as f64).sqrt()
    };
    let mean = truth.iter().sum::<f64>() / truth.len() as f64;
    assert!(truth.len() > 80, "{} texels in the shade", truth.len());
    // Bounce-dominated: the sunlit ground's reflection, thousands of lux.
    assert!(mean > 1000.0, "{mean} lx of bounce in the shade");
    let per_texel = sheltered_bounce(
        &scene,
        &light,
        &BakeOptions {
            bounce_record_spacing: 0.0,
            ..default
        },
    );
    let cached = sheltered_bounce(
        &scene,
        &light,
        &BakeOptions {
            bounce_record_spacing: 1.5,
            ..default
        },
    );
    let (before, after) = (rms(&per_texel), rms(&cached));
    eprintln!(
        "shade's bounce {mean:.0} lx; scatter around 4096 rays: {:.1} % with 256 rays a texel, {:.1} % through the cache",
        100.0 * before,
        100.0 * after
    );
    assert!(
        after < 0.095,
        "the cached bounce scatters by {:.1} % texel to texel around a 4096-ray bake",
        100.0 * after
    );
}
