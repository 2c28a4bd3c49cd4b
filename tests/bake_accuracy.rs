//! The baker against analytic truth: uniform sky on a plane (E = πL), a concave corner (half
//! the cosine-weighted sky), a closed box (dark inside), the penumbra of a straight edge (the
//! circular-segment fraction of the disc), the white furnace (ρ/(1−ρ) of bounced light), no
//! leak under a wall on the ground, and clear errors for unbakeable input.

use glam::Vec3;
use velum::bake::irradiance::{SkyLight, sun_visible_fraction};
use velum::bake::{
    AtlasError, AtlasOptions, BakeError, BakeOptions, BakeScene, Point, bake, bake_bounces,
    irradiance_at_points,
};
use velum::color::luminance;
use velum::panorama::Panorama;
use velum::scene::generate::{corner, plane};
use velum::scene::theatre::shapes::{cuboid, part, quad};
use velum::scene::{Mesh, Role};
use velum::sky::SunLight;

const L: f32 = 1000.0;

fn uniform_sky() -> Panorama {
    Panorama::from_fn(64, |_| [L; 3]).unwrap()
}

fn dark_sun() -> SunLight {
    SunLight::dark(Vec3::Y, 1.0)
}

fn options(sun: usize, sky: usize, bounces: usize) -> BakeOptions {
    BakeOptions {
        sun_samples: sun,
        sky_samples: sky,
        bounce_samples: 64,
        bounces,
        ..BakeOptions::default()
    }
}

fn density(t: f32) -> AtlasOptions {
    AtlasOptions {
        texels_per_m: t,
        ..AtlasOptions::default()
    }
}

#[test]
fn ground_plane_under_a_uniform_sky_has_pi_l() {
    let mesh = plane(20.0, 4);
    let scene = BakeScene::new(&mesh, density(1.0)).unwrap();
    let light = SkyLight {
        panorama: uniform_sky(),
        sun: dark_sun(),
    };
    let maps = bake(&scene, &light, &options(0, 64, 0)).unwrap();
    assert!(scene.texels.texels.len() >= 400);
    for t in &scene.texels.texels {
        let e = luminance(maps.sky[t.pixel as usize]);
        assert!((e / (std::f32::consts::PI * L) - 1.0).abs() < 1e-3, "{e}");
    }
    // The same through the points API.
    let p = [Point {
        position: Vec3::new(1.0, 0.0, 2.0),
        normal: Vec3::Y,
    }];
    let e = irradiance_at_points(&scene, &light, &options(0, 64, 0), &p, None);
    assert!((luminance(e[0][1]) / (std::f32::consts::PI * L) - 1.0).abs() < 1e-3);
}

#[test]
fn concave_corner_sees_half_the_sky() {
    let mesh = corner(10.0, 8);
    let scene = BakeScene::new(&mesh, density(2.0)).unwrap();
    let light = SkyLight {
        panorama: uniform_sky(),
        sun: dark_sun(),
    };
    let maps = bake(&scene, &light, &options(0, 256, 0)).unwrap();
    let on_crease: Vec<f32> = scene
        .texels
        .texels
        .iter()
        .filter(|t| {
            t.position.x.abs() < 2.0 && t.position.y.abs() < 1e-3 && t.position.z.abs() < 1e-3
        })
        .map(|t| luminance(maps.sky[t.pixel as usize]) / (std::f32::consts::PI * L))
        .collect();
    assert!(on_crease.len() >= 8, "{} crease texels", on_crease.len());
    for v in &on_crease {
        assert!(
            (v - 0.5).abs() < 1.5 / 256f32.sqrt() * 0.5 + 0.01,
            "crease texel sees {v} of the sky"
        );
    }
}

fn closed_box(mesh: &mut Mesh, min: Vec3, max: Vec3, role: Role, albedo: f32, inward: bool) {
    let p = part(mesh, "box", role, [albedo; 3]);
    if !inward {
        cuboid(mesh, p, min, max, false);
        return;
    }
    let c = (min + max) * 0.5;
    let v = |x: bool, y: bool, z: bool| {
        Vec3::new(
            if x { max.x } else { min.x },
            if y { max.y } else { min.y },
            if z { max.z } else { min.z },
        )
    };
    let faces = [
        [
            v(true, false, false),
            v(true, true, false),
            v(true, true, true),
            v(true, false, true),
        ],
        [
            v(false, false, false),
            v(false, false, true),
            v(false, true, true),
            v(false, true, false),
        ],
        [
            v(false, true, false),
            v(false, true, true),
            v(true, true, true),
            v(true, true, false),
        ],
        [
            v(false, false, false),
            v(true, false, false),
            v(true, false, true),
            v(false, false, true),
        ],
        [
            v(false, false, true),
            v(true, false, true),
            v(true, true, true),
            v(false, true, true),
        ],
        [
            v(false, false, false),
            v(false, true, false),
            v(true, true, false),
            v(true, false, false),
        ],
    ];
    for q in faces {
        let fc = (q[0] + q[1] + q[2] + q[3]) * 0.25;
        quad(mesh, p, q, c - fc);
    }
}

#[test]
fn closed_box_stays_dark_inside() {
    let mut mesh = Mesh::default();
    closed_box(
        &mut mesh,
        Vec3::new(-2.0, 0.0, -2.0),
        Vec3::new(2.0, 3.0, 2.0),
        Role::Receiver,
        0.5,
        false,
    );
    let inner = part(&mut mesh, "inner_floor", Role::Receiver, [0.5; 3]);
    quad(
        &mut mesh,
        inner,
        [
            Vec3::new(-1.0, 1.0, -1.0),
            Vec3::new(1.0, 1.0, -1.0),
            Vec3::new(1.0, 1.0, 1.0),
            Vec3::new(-1.0, 1.0, 1.0),
        ],
        Vec3::Y,
    );
    mesh.finish("box").unwrap();
    let sun = SunLight::new(Vec3::new(0.5, 0.7, -0.3).normalize(), 1.0, [1.6e9; 3]);
    let light = SkyLight {
        panorama: uniform_sky(),
        sun,
    };
    let scene = BakeScene::new(&mesh, density(4.0)).unwrap();
    let maps = bake(&scene, &light, &options(16, 64, 1)).unwrap();
    let total = maps.total();
    let inner_part = mesh.parts.len() as u32 - 1;
    let (mut inside, mut outside) = (0.0f32, 0.0f32);
    for t in &scene.texels.texels {
        let v = mesh.triangles[t.triangle as usize][0] as usize;
        let e = luminance(total[t.pixel as usize]);
        if mesh.vertex_part[v] == inner_part {
            inside = inside.max(e);
        } else if t.normal.y > 0.9 {
            outside = outside.max(e);
        }
    }
    assert!(outside > 5e4, "{outside}");
    assert!(
        inside < 1e-4 * outside,
        "inside {inside} lux vs outside {outside} lux"
    );
}

/// Visible fraction of a uniform disc whose centre is `s` radii inside the lit side of an edge.
fn segment_fraction(s: f64) -> f64 {
    let s = s.clamp(-1.0, 1.0);
    ((-s).acos() + s * (1.0 - s * s).sqrt()) / std::f64::consts::PI
}

#[test]
fn penumbra_behind_a_straight_edge_matches_the_circular_segment() {
    let mut mesh = plane(4.0, 2);
    let lid = part(&mut mesh, "lid", Role::Occluder, [0.3; 3]);
    let h = 20.0;
    quad(
        &mut mesh,
        lid,
        [
            Vec3::new(-50.0, h, -50.0),
            Vec3::new(0.0, h, -50.0),
            Vec3::new(0.0, h, 50.0),
            Vec3::new(-50.0, h, 50.0),
        ],
        -Vec3::Y,
    );
    mesh.finish("edge").unwrap();
    let scene = BakeScene::new(&mesh, density(1.0)).unwrap();
    let sun = SunLight::new(Vec3::Y, 1.0, [1.0; 3]);
    let tan_r = (sun.angular_radius_rad).tan();
    let mut worst = 0.0f64;
    for k in 0..=48 {
        let s = -1.2 + 2.4 * k as f64 / 48.0;
        let x = (s * tan_r * h as f64) as f32;
        let f = sun_visible_fraction(
            scene.caster.as_ref(),
            Vec3::new(x, 1e-3, 0.3),
            &sun,
            64,
            7,
            k,
        );
        worst = worst.max((f64::from(f) - segment_fraction(s)).abs());
    }
    // Penumbra width 2 tan r · h = 0.0093 × occluder distance.
    assert!((2.0 * tan_r - 0.0093).abs() < 0.0002);
    eprintln!("worst penumbra error at 64 samples: {worst:.4}");
    assert!(worst < 0.05, "worst penumbra error {worst}");
}

#[test]
fn white_furnace_bounces_converge_to_rho_over_one_minus_rho() {
    let rho = 0.5f32;
    let mut mesh = Mesh::default();
    closed_box(
        &mut mesh,
        Vec3::splat(-1.0),
        Vec3::splat(1.0),
        Role::Receiver,
        rho,
        true,
    );
    mesh.finish("furnace").unwrap();
    let scene = BakeScene::new(&mesh, density(3.0)).unwrap();
    let e0 = 100.0f32;
    let direct = vec![[e0; 3]; scene.atlas.width * scene.atlas.height];
    let o = BakeOptions {
        bounce_samples: 128,
        bounces: 40,
        tolerance: 1e-4,
        ..BakeOptions::default()
    };
    let (bounce, runs) = bake_bounces(&scene, &direct, None, &o);
    let mean = scene
        .texels
        .texels
        .iter()
        .map(|t| luminance(bounce[t.pixel as usize]))
        .sum::<f32>()
        / scene.texels.texels.len() as f32;
    let expect = e0 * rho / (1.0 - rho);
    assert!(runs > 5, "{runs} iterations");
    assert!(
        (mean / expect - 1.0).abs() < 0.02,
        "bounce {mean} vs {expect}"
    );
    let none = bake_bounces(&scene, &direct, None, &BakeOptions { bounces: 0, ..o });
    assert_eq!(none.1, 0);
}

#[test]
fn no_light_leaks_under_a_wall_on_the_ground() {
    let mut mesh = plane(10.0, 4);
    let wall = part(&mut mesh, "wall", Role::Occluder, [0.3; 3]);
    cuboid(
        &mut mesh,
        wall,
        Vec3::new(-0.5, 0.0, -5.0),
        Vec3::new(0.5, 3.0, 5.0),
        true,
    );
    mesh.finish("wall").unwrap();
    let sun = SunLight::new(Vec3::new(0.6, 0.8, 0.0).normalize(), 1.0, [1.6e9; 3]);
    let light = SkyLight {
        panorama: uniform_sky(),
        sun,
    };
    let scene = BakeScene::new(&mesh, density(10.0)).unwrap();
    let maps = bake(&scene, &light, &options(16, 64, 0)).unwrap();
    let mut under = 0;
    for t in &scene.texels.texels {
        // The ground's texels only (the wall, an occluder, is lightmapped too).
        if mesh.role(mesh.triangles[t.triangle as usize][0] as usize) != Role::Receiver {
            continue;
        }
        if t.position.x.abs() < 0.45 && t.position.z.abs() < 4.0 {
            under += 1;
            let (s, k) = (
                luminance(maps.sun[t.pixel as usize]),
                luminance(maps.sky[t.pixel as usize]),
            );
            assert!(
                s == 0.0 && k < 1e-3 * L,
                "texel under the wall at {}: sun {s}, sky {k}",
                t.position
            );
        }
    }
    assert!(under > 100);
}

#[test]
fn unbakeable_input_gets_clear_errors() {
    // An occluder is lightmapped too (every exported surface needs light), at a quarter of
    // the receivers' density: a 2 m plane at 8 texels/m is about 2 × 2 texels a side of gutter
    // plus 4 × 4 inside, a receiver 16 × 16.
    let mut mesh = plane(2.0, 1);
    mesh.parts[0].role = Role::Occluder;
    let occluder = BakeScene::new(&mesh, density(8.0)).unwrap();
    let receiver = BakeScene::new(&plane(2.0, 1), density(8.0)).unwrap();
    assert!(occluder.atlas.triangle_uv.iter().all(Option::is_some));
    let (o, r) = (occluder.texels.texels.len(), receiver.texels.texels.len());
    assert!((9..=64).contains(&o) && (200..=500).contains(&r), "{o} {r}");
    let mut empty = plane(2.0, 1);
    empty.triangles.clear();
    assert!(matches!(
        BakeScene::new(&empty, density(1.0)).err().unwrap(),
        BakeError::Atlas(AtlasError::NoReceivers)
    ));
    let mesh = plane(2.0, 1);
    assert!(matches!(
        BakeScene::new(&mesh, density(0.0)).err().unwrap(),
        BakeError::Atlas(AtlasError::Density(_))
    ));
    let e = BakeScene::new(&plane(5000.0, 1), density(10.0))
        .err()
        .unwrap();
    assert!(e.to_string().contains("texels-per-m"), "{e}");
}

#[test]
fn cli_bake_and_illuminance_on_the_theatre() {
    let dir = tempfile::tempdir().unwrap();
    let exe = env!("CARGO_BIN_EXE_velum");
    let sky = [
        "--site",
        "aspendos",
        "--date",
        "2025-07-15",
        "--time",
        "07:30",
        "--sky-width",
        "64",
    ];
    let out = dir.path().join("maps");
    let status = std::process::Command::new(exe)
        .args([
            "bake",
            "aspendos",
            "--hypothesis",
            "velum-izenour",
            "--texels-per-m",
            "0.5",
            "--sun-samples",
            "4",
            "--sky-samples",
            "8",
            "--bounce-samples",
            "4",
            "--bounces",
            "1",
            "-o",
        ])
        .arg(&out)
        .args(sky)
        .output()
        .unwrap();
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );
    for f in [
        "sun.exr",
        "sky.exr",
        "bounce.exr",
        "total.exr",
        "total.png",
        "lightmaps.json",
    ] {
        assert!(out.join(f).exists(), "{f}");
    }
    let bad = std::process::Command::new(exe)
        .args(["bake", "aspendos", "--hypothesis", "nope", "-o"])
        .arg(&out)
        .args(sky)
        .output()
        .unwrap();
    assert!(
        !bad.status.success() && String::from_utf8_lossy(&bad.stderr).contains("roof-lanckoronski")
    );
    // Along the axis at 07:30 the stage building shades the low rows, not the top ones.
    let points = dir.path().join("p.csv");
    std::fs::write(
        &points,
        "point_id,x,y,z,nx,ny,nz\nlow,-13.0,0.4,0,0,1,0\ntop,-44.675,17.3,0,0,1,0\n",
    )
    .unwrap();
    let res = std::process::Command::new(exe)
        .args(["illuminance", "aspendos", "--points"])
        .arg(&points)
        .args(["--texels-per-m", "0.5", "--bounces", "0"])
        .args(sky)
        .output()
        .unwrap();
    assert!(
        res.status.success(),
        "{}",
        String::from_utf8_lossy(&res.stderr)
    );
    let text = String::from_utf8(res.stdout).unwrap();
    let sun: Vec<f64> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(7).unwrap().parse().unwrap())
        .collect();
    assert!(sun[0] == 0.0 && sun[1] > 1e4, "{text}");
    // The standard error column (and the batches) come after the old columns, and the default
    // target (1 % of the total, planned from a pilot of 16 batches) is about met unless the
    // cap was reached (131072 / 256 = 512 batches, a discarded pilot of 16 among them).
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    assert_eq!(header[10], "E_total_lux", "{text}");
    assert_eq!(
        &header[11..],
        ["E_total_std_error_lux", "batches"],
        "{text}"
    );
    for line in text.lines().skip(1) {
        let f: Vec<f64> = line
            .split(',')
            .skip(1)
            .map(|v| v.parse().unwrap())
            .collect();
        let (total, se, batches) = (f[9], f[10], f[11]);
        assert!(
            se >= 0.0 && (se <= 0.015 * total + 1e-3 || batches >= 496.0),
            "{line}"
        );
    }
    let bad = std::process::Command::new(exe)
        .args(["illuminance", "aspendos", "--points"])
        .arg(&points)
        .args(["--target-error", "2"])
        .args(sky)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(
        !bad.status.success() && err.contains("--target-error 2"),
        "{err}"
    );
}

#[test]
fn sun_only_rebake_reuses_the_scene_and_matches_a_fresh_bake() {
    let mut mesh = plane(6.0, 2);
    let wall = part(&mut mesh, "wall", Role::Occluder, [0.3; 3]);
    cuboid(
        &mut mesh,
        wall,
        Vec3::new(-0.5, 0.0, -3.0),
        Vec3::new(0.5, 2.0, 3.0),
        true,
    );
    mesh.finish("rebake").unwrap();
    let scene = BakeScene::new(&mesh, density(4.0)).unwrap();
    let morning = SkyLight {
        panorama: uniform_sky(),
        sun: SunLight::new(Vec3::new(0.8, 0.6, 0.0).normalize(), 1.0, [1e9; 3]),
    };
    let evening = SkyLight {
        panorama: uniform_sky(),
        sun: SunLight::new(Vec3::new(-0.8, 0.6, 0.0).normalize(), 1.0, [1e9; 3]),
    };
    let o = options(16, 16, 0);
    let mut maps = bake(&scene, &morning, &o).unwrap();
    let sky_before = maps.sky.clone();
    velum::bake::rebake_sun(&scene, &evening, &o, &mut maps);
    let fresh = bake(&scene, &evening, &o).unwrap();
    assert_eq!(maps.sun, fresh.sun);
    assert_eq!(maps.sky, sky_before);
    // The shadow moved to the other side of the wall.
    let lit = |m: &[[f32; 3]], x: f32| {
        scene
            .texels
            .texels
            .iter()
            .filter(|t| (t.position.x - x).abs() < 0.2 && t.position.z.abs() < 2.0)
            .all(|t| luminance(m[t.pixel as usize]) > 0.0)
    };
    assert!(
        lit(&bake(&scene, &morning, &o).unwrap().sun, 1.5)
            && !lit(&maps.sun, 1.5)
            && lit(&maps.sun, -1.5)
    );
}

#[test]
fn cli_shade_study_lists_every_hypothesis() {
    let exe = env!("CARGO_BIN_EXE_velum");
    let res = std::process::Command::new(exe)
        .args([
            "shade-study",
            "aspendos",
            "--site",
            "aspendos",
            "--date",
            "2025-07-15",
            "--from",
            "11:00",
            "--to",
            "11:00",
        ])
        .args([
            "--texels-per-m",
            "0.3",
            "--sun-samples",
            "4",
            "--sky-samples",
            "4",
            "--sky-width",
            "32",
        ])
        .output()
        .unwrap();
    assert!(
        res.status.success(),
        "{}",
        String::from_utf8_lossy(&res.stderr)
    );
    let text = String::from_utf8(res.stdout).unwrap();
    let rows: Vec<Vec<String>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    assert_eq!(rows.len(), 4, "{text}");
    let frac = |h: &str| {
        rows.iter().find(|r| r[1] == h).unwrap()[2]
            .parse::<f64>()
            .unwrap()
    };
    // The velum shades the audience at late morning; the bare cavea is mostly in sun.
    assert!(
        frac("present-state") > 0.5 && frac("velum-izenour") < frac("present-state"),
        "{text}"
    );
}

/// The lightmap read as the studio's shader reads it: bilinear at a point's UV (texel units,
/// texel centres at +0.5).
fn lightmap_at(scene: &BakeScene, image: &[[f32; 3]], triangle: usize, bary: [f32; 3]) -> f32 {
    let uv = scene.atlas.triangle_uv[triangle].unwrap();
    let p = uv[0] * bary[0] + uv[1] * bary[1] + uv[2] * bary[2] - glam::Vec2::splat(0.5);
    let (w, h) = (scene.atlas.width, scene.atlas.height);
    let (x0, y0) = (p.x.floor(), p.y.floor());
    let (fx, fy) = (p.x - x0, p.y - y0);
    let at = |x: f32, y: f32| {
        let (x, y) = (
            (x as i64).clamp(0, w as i64 - 1) as usize,
            (y as i64).clamp(0, h as i64 - 1) as usize,
        );
        luminance(image[y * w + x])
    };
    (at(x0, y0) * (1.0 - fx) + at(x0 + 1.0, y0) * fx) * (1.0 - fy)
        + (at(x0, y0 + 1.0) * (1.0 - fx) + at(x0 + 1.0, y0 + 1.0) * fx) * fy
}

/// Chart seams: a floor of two planes folded by 1° along x = 0 (two charts, each plane one), in
/// 0.5 m cells, beside a long wall 1 m high, under a uniform sky. Read bilinearly through the
/// lightmap, as the studio reads it, the sky irradiance crosses the seam continuously and follows
/// the 2-D strip's closed form E = πL (1 + z/√(z² + H²)) / 2 at distance z from a wall H above
/// the floor (the wall takes (1 − z/√(z² + H²))/2 of the horizontal view; the 1° tilt changes
/// the sky seen by 0.01 %).
#[test]
fn lightmap_is_continuous_across_chart_seams() {
    // tan 1°: the floor's rise per metre from the fold.
    const FOLD: f32 = 0.017_455;
    let mut mesh = Mesh::default();
    let floor = part(&mut mesh, "floor", Role::Receiver, [0.5; 3]);
    for i in 0..12 {
        for j in 0..8 {
            let (x, z) = (-3.0 + 0.5 * i as f32, 0.5 * j as f32);
            let at = |x: f32, z: f32| Vec3::new(x, FOLD * x.abs(), z);
            quad(
                &mut mesh,
                floor,
                [
                    at(x, z),
                    at(x + 0.5, z),
                    at(x + 0.5, z + 0.5),
                    at(x, z + 0.5),
                ],
                Vec3::Y,
            );
        }
    }
    let wall = part(&mut mesh, "wall", Role::Occluder, [0.3; 3]);
    quad(
        &mut mesh,
        wall,
        [
            Vec3::new(-60.0, 0.0, 0.0),
            Vec3::new(60.0, 0.0, 0.0),
            Vec3::new(60.0, 1.0, 0.0),
            Vec3::new(-60.0, 1.0, 0.0),
        ],
        Vec3::Z,
    );
    mesh.finish("seams").unwrap();
    // Charts not bent by more than half a degree: the fold is a seam.
    let atlas = AtlasOptions {
        texels_per_m: 10.0,
        max_chart_angle_deg: 0.5,
        ..AtlasOptions::default()
    };
    let scene = BakeScene::new(&mesh, atlas).unwrap();
    let floor_charts: std::collections::HashSet<u32> = (0..mesh.triangles.len())
        .filter(|&t| mesh.vertex_part[mesh.triangles[t][0] as usize] == floor)
        .map(|t| scene.chart_of_triangle[t])
        .collect();
    assert_eq!(floor_charts.len(), 2, "{floor_charts:?}");
    let light = SkyLight {
        panorama: uniform_sky(),
        sun: dark_sun(),
    };
    let mut o = options(0, 1024, 0);
    o.sky_sparsity.stride = 1;
    let maps = bake(&scene, &light, &o).unwrap();
    let (mut seams, mut worst) = (0, 0.0f32);
    for z in [0.3f32, 0.55, 1.0, 1.45, 2.0, 3.05] {
        let mut previous_chart = None;
        for k in 0..=560 {
            let x = -2.8 + 0.01 * k as f32;
            let h = 1.0 - FOLD * x.abs();
            let expected = std::f32::consts::PI * L * 0.5 * (1.0 + z / (z * z + h * h).sqrt());
            let Some(hit) = scene
                .caster
                .closest_hit(Vec3::new(x, 1.0, z), Vec3::NEG_Y, 2.0)
            else {
                panic!("no floor at {x}, {z}");
            };
            let t = hit.triangle as usize;
            let chart = scene.chart_of_triangle[t];
            if previous_chart.is_some_and(|c| c != chart) {
                seams += 1;
            }
            previous_chart = Some(chart);
            let e = lightmap_at(&scene, &maps.sky, t, [1.0 - hit.u - hit.v, hit.u, hit.v]);
            let rel = (e / expected - 1.0).abs();
            assert!(
                rel < 0.03,
                "({x:.2}, {z:.2}), chart {chart}: {e:.0} lx, expected {expected:.0} lx"
            );
            worst = worst.max(rel);
        }
    }
    assert!(seams >= 6, "the lines crossed {seams} seams");
    eprintln!(
        "worst {:.2} % off the strip's closed form, {seams} seams crossed",
        100.0 * worst
    );
}
