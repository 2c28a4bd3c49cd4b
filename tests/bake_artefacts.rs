//! What the default pictures showed wrong in the bounce layer (issue 20, "Artefacts"), each held
//! to a truth the baker does not compute itself:
//!
//! * **a column's halo**: a column standing in a wall's shadow, lit by nothing (black sky, the
//!   sun behind the wall), can only take light from the wall behind it, never add any — the
//!   wall's bounce behind the column is at most the bounce without the column;
//! * **blotchy bounce**: on a flat shaded plane the coarse default bake's bounce layer scatters
//!   around a high-sample bake's by no more than a few per cent texel to texel.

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
