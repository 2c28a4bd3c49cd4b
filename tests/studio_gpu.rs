//! The studio's wgpu pipeline against the CPU, headless (Mesa's lavapipe where there is no GPU):
//! the per-vertex SH dot product and the lightmap/sun multiply of `shaders/scene.wgsl` read back
//! from the Rgba16Float target at sample pixels and compared with `prt::relight` and the analytic
//! sun term; the sun's shadow against the analytic shadow of a box, and its edge near the camera
//! (view-fitted cascades) against the box's analytic edge; the GPU tone mapping against
//! `hdr::tonemap`. Under `CI=true` a missing adapter fails instead of skipping.

use glam::{Mat4, Vec3, Vec4};
use velum::hdr::tonemap::Operator;
use velum::prt::Transfer;
use velum::prt::format::PrtFile;
use velum::prt::relight::relight;
use velum::scene::{Mesh, Part, Role};
use velum::sh::ShCoefficients;
use velum::studio::gpu::required_by_ci;
use velum::studio::headless::Offscreen;
use velum::studio::render_mesh::RenderMesh;
use velum::studio::renderer::{FrameInputs, Layer};

fn offscreen() -> Option<Offscreen> {
    match Offscreen::new() {
        Ok(o) => {
            eprintln!("adapter: {}", o.adapter());
            Some(o)
        }
        Err(e) if required_by_ci() => panic!("CI=true and no GPU adapter: {e}"),
        Err(e) => {
            eprintln!("skipping: {e}");
            None
        }
    }
}

/// A square of side 2·`half` on the ground (y = 0), centred at the origin, four vertices.
fn ground(half: f32, albedo: [f32; 3], role: Role) -> Mesh {
    let mut m = Mesh::default();
    m.push_part(
        "test",
        Part {
            name: "ground".into(),
            role,
            albedo,
        },
        vec![
            Vec3::new(-half, 0.0, -half),
            Vec3::new(half, 0.0, -half),
            Vec3::new(half, 0.0, half),
            Vec3::new(-half, 0.0, half),
        ],
        Some(vec![Vec3::Y; 4]),
        None,
        vec![[0, 2, 1], [0, 3, 2]],
    )
    .unwrap();
    m.finish("test").unwrap();
    m
}

/// A box from `lo` to `hi` appended to `m` as an occluder.
fn add_box(m: &mut Mesh, lo: Vec3, hi: Vec3) {
    let c = |x: usize, y: usize, z: usize| {
        Vec3::new(
            if x == 0 { lo.x } else { hi.x },
            if y == 0 { lo.y } else { hi.y },
            if z == 0 { lo.z } else { hi.z },
        )
    };
    let mut positions = Vec::new();
    for x in 0..2 {
        for y in 0..2 {
            for z in 0..2 {
                positions.push(c(x, y, z));
            }
        }
    }
    let i = |x: u32, y: u32, z: u32| x * 4 + y * 2 + z;
    let faces = [
        [i(0, 0, 0), i(0, 1, 0), i(0, 1, 1), i(0, 0, 1)],
        [i(1, 0, 0), i(1, 0, 1), i(1, 1, 1), i(1, 1, 0)],
        [i(0, 1, 0), i(1, 1, 0), i(1, 1, 1), i(0, 1, 1)],
        [i(0, 0, 0), i(0, 0, 1), i(1, 0, 1), i(1, 0, 0)],
        [i(0, 0, 0), i(1, 0, 0), i(1, 1, 0), i(0, 1, 0)],
        [i(0, 0, 1), i(0, 1, 1), i(1, 1, 1), i(1, 0, 1)],
    ];
    let triangles = faces
        .iter()
        .flat_map(|f| [[f[0], f[1], f[2]], [f[0], f[2], f[3]]])
        .collect();
    m.push_part(
        "test",
        Part {
            name: "box".into(),
            role: Role::Occluder,
            albedo: [0.5; 3],
        },
        positions,
        None,
        None,
        triangles,
    )
    .unwrap();
    m.finish("test").unwrap();
}

/// Deterministic, distinct transfer vectors (9 coefficients, scalar) per vertex.
fn synthetic_transfer(vertices: usize) -> Transfer {
    let mut coefficients = Vec::new();
    for v in 0..vertices {
        for i in 0..9 {
            let x = ((v * 9 + i) as f32 * 0.618_034).fract();
            coefficients.push(if i == 0 {
                0.5 + 0.3 * x
            } else {
                0.2 * (x - 0.5)
            });
        }
    }
    Transfer {
        bands: 3,
        channels: 1,
        coefficients,
        kind_per_vertex: vec![0; vertices],
    }
}

fn sky_sh() -> Vec<[f32; 3]> {
    (0..9)
        .map(|i| {
            let s = if i == 0 {
                3000.0
            } else {
                400.0 * (1.0 - 0.15 * i as f32)
            };
            [s, s * 1.1, s * 1.3]
        })
        .collect()
}

fn inputs(
    view_proj: Mat4,
    eye: Vec3,
    layer: Layer,
    sun: Option<Vec3>,
    bounds: (Vec3, Vec3),
) -> FrameInputs {
    FrameInputs {
        eye,
        view_proj,
        sun_direction: sun.unwrap_or(Vec3::new(0.0, -1.0, 0.0)),
        sun_angular_radius_rad: 0.004_65,
        sun_irradiance: if sun.is_some() {
            [90_000.0, 88_000.0, 80_000.0]
        } else {
            [0.0; 3]
        },
        sun_radiance: [1.0e9; 3],
        sky_sh: sky_sh(),
        exposure_scale: 1.0 / 20_000.0,
        operator: Operator::Linear,
        layer,
        false_colour_log10_lux: (0.0, 5.0),
        wireframe: false,
        shadow_bounds: bounds,
    }
}

/// The world point on y = 0 seen through pixel (px, py).
fn ground_point(view_proj: Mat4, eye: Vec3, px: f32, py: f32, w: u32, h: u32) -> Vec3 {
    let ndc_x = (px + 0.5) / w as f32 * 2.0 - 1.0;
    let ndc_y = 1.0 - (py + 0.5) / h as f32 * 2.0;
    let far = view_proj.inverse() * Vec4::new(ndc_x, ndc_y, 1.0, 1.0);
    let far = far.truncate() / far.w;
    let d = (far - eye).normalize();
    eye + d * (-eye.y / d.y)
}

/// Barycentric weights of `p` in triangle (a, b, c), or None outside.
fn barycentric(p: Vec3, a: Vec3, b: Vec3, c: Vec3) -> Option<[f32; 3]> {
    let (v0, v1, v2) = (b - a, c - a, p - a);
    let (d00, d01, d11) = (v0.dot(v0), v0.dot(v1), v1.dot(v1));
    let (d20, d21) = (v2.dot(v0), v2.dot(v1));
    let den = d00 * d11 - d01 * d01;
    let v = (d11 * d20 - d01 * d21) / den;
    let w = (d00 * d21 - d01 * d20) / den;
    let u = 1.0 - v - w;
    (u >= 0.0 && v >= 0.0 && w >= 0.0).then_some([u, v, w])
}

#[test]
fn shader_sh_dot_product_matches_cpu_relighting() {
    let Some(mut off) = offscreen() else { return };
    let mesh = ground(10.0, [0.6, 0.5, 0.4], Role::Occluder);
    let transfer = synthetic_transfer(mesh.positions.len());
    // The CPU relighting of the SH/PRT stage on the same vertices.
    let prt = PrtFile {
        bands: 3,
        channels: 1,
        rays: 0,
        bounces: 0,
        convention: String::new(),
        positions: mesh.positions.clone(),
        normals: mesh.normals.clone(),
        albedo: (0..mesh.positions.len()).map(|v| mesh.albedo(v)).collect(),
        kind: vec![0; mesh.positions.len()],
        role: vec![0; mesh.positions.len()],
        triangles: mesh.triangles.clone(),
        coefficients: transfer.coefficients.clone(),
    };
    let sky =
        ShCoefficients::from_rgb(3, sky_sh().iter().map(|c| c.map(f64::from)).collect()).unwrap();
    let cpu = relight(&prt, &sky);
    let render = RenderMesh::new(&mesh, &transfer, None);
    let scene = off.upload_mesh(&render);
    let (w, h) = (96u32, 64u32);
    let eye = Vec3::new(0.3, 12.0, 0.2);
    let camera = velum::studio::camera::Camera::looking(eye, Vec3::new(0.3, 0.0, 0.21));
    let vp = camera.view_proj(w as f32 / h as f32);
    let frame = inputs(vp, eye, Layer::Prt, None, render.bounds);
    let exposure = frame.exposure_scale;
    let shot = off.shoot(&scene, frame, w, h, 0).unwrap();
    let mut checked = 0;
    let mut worst = 0.0f32;
    for (px, py) in [
        (10.0, 10.0),
        (48.0, 32.0),
        (80.0, 50.0),
        (20.0, 55.0),
        (70.0, 8.0),
        (33.0, 40.0),
    ] {
        let p = ground_point(vp, eye, px, py, w, h);
        let hit = mesh.triangles.iter().find_map(|t| {
            let [a, b, c] = t.map(|i| mesh.positions[i as usize]);
            barycentric(p, a, b, c).map(|bc| (t, bc))
        });
        let Some((t, bc)) = hit else { continue };
        let expected: [f32; 3] = std::array::from_fn(|ch| {
            (0..3).map(|k| bc[k] * cpu[t[k] as usize][ch]).sum::<f32>() * exposure
        });
        let got = shot.hdr[(py as u32 * w + px as u32) as usize];
        for ch in 0..3 {
            let rel = (got[ch] - expected[ch]).abs() / expected[ch].abs().max(1e-6);
            worst = worst.max(rel);
        }
        checked += 1;
    }
    assert!(
        checked >= 5,
        "only {checked} sample pixels fell on the square"
    );
    // Half floats carry 11 bits (0.05%); interpolation and rasterisation add a little.
    assert!(
        worst < 0.01,
        "GPU vs CPU relighting: worst relative error {worst}"
    );
}

#[test]
fn sun_term_and_shadow_match_the_analytic_sun() {
    let Some(mut off) = offscreen() else { return };
    let mut mesh = ground(20.0, [0.5, 0.5, 0.5], Role::Receiver);
    // A 2 m cube whose shadow falls towards −X for a sun in the +X half at 45°.
    add_box(
        &mut mesh,
        Vec3::new(-1.0, 0.0, -1.0),
        Vec3::new(1.0, 2.0, 1.0),
    );
    let transfer = synthetic_transfer(mesh.positions.len());
    let render = RenderMesh::new(&mesh, &transfer, None);
    let scene = off.upload_mesh(&render);
    let (w, h) = (128u32, 128u32);
    let eye = Vec3::new(0.0, 40.0, 0.01);
    let camera = velum::studio::camera::Camera::looking(eye, Vec3::ZERO);
    let vp = camera.view_proj(1.0);
    let sun = Vec3::new(1.0, 1.0, 0.0).normalize();
    let frame = inputs(vp, eye, Layer::Sun, Some(sun), render.bounds);
    let exposure = frame.exposure_scale;
    let e_n = frame.sun_irradiance;
    let shot = off.shoot(&scene, frame, w, h, 0).unwrap();
    let cos = sun.y;
    let lit_expected = 0.5 * e_n[1] * cos / std::f32::consts::PI * exposure;
    let (mut lit, mut shadowed) = (0, 0);
    for py in 4..h - 4 {
        for px in 4..w - 4 {
            let p = ground_point(vp, eye, px as f32, py as f32, w, h);
            if p.x.abs() > 19.0 || p.z.abs() > 19.0 {
                continue;
            }
            let on_box = p.x.abs() < 1.2 && p.z.abs() < 1.2;
            // Shadow of the top face: x in [−3, −1] (2 m tall at 45°), |z| < 1, and the box's
            // footprint; keep 0.3 m away from the edges (penumbra of the shadow map's PCF).
            let deep = p.x > -2.7 && p.x < -1.3 && p.z.abs() < 0.7;
            let clear = !(p.x > -3.5 && p.x < 1.5 && p.z.abs() < 1.5);
            let got = shot.hdr[(py * w + px) as usize][1];
            if on_box {
                continue;
            }
            if deep {
                assert!(
                    got < 0.02 * lit_expected,
                    "({:.2}, {:.2}) should be in shadow: {got}",
                    p.x,
                    p.z
                );
                shadowed += 1;
            } else if clear {
                let rel = (got - lit_expected).abs() / lit_expected;
                assert!(
                    rel < 0.01,
                    "({:.2}, {:.2}) lit: {got} vs {lit_expected}",
                    p.x,
                    p.z
                );
                lit += 1;
            }
        }
    }
    assert!(
        shadowed >= 3 && lit > 100,
        "samples: {shadowed} shadowed, {lit} lit"
    );
}

/// The shadow map's edge against the analytic one, seen from 2 m on a scene as large as the
/// theatre (a 300 m ground, whose whole-scene shadow map has 10 cm texels): the straight side
/// of a box's shadow, hard in the live sun term, must be within 3 cm of where the box's edge
/// puts it, and fully dark or fully lit beyond (view-fitted cascades give 1.6 cm texels here).
#[test]
fn shadow_edge_near_the_camera_is_within_3_cm_of_the_analytic_edge() {
    let Some(mut off) = offscreen() else { return };
    let mut mesh = ground(150.0, [0.5, 0.5, 0.5], Role::Receiver);
    add_box(
        &mut mesh,
        Vec3::new(-1.0, 0.0, -1.0),
        Vec3::new(1.0, 2.0, 1.0),
    );
    let transfer = synthetic_transfer(mesh.positions.len());
    let render = RenderMesh::new(&mesh, &transfer, None);
    let scene = off.upload_mesh(&render);
    let (w, h) = (160u32, 160u32);
    // Looking down at the shadow's side z = 1 (the sun in the x–y plane, 45° up from +X: the
    // shadow of the box's top spans x from −3 to −1 and z from −1 to 1).
    let eye = Vec3::new(-2.0, 1.4, 2.6);
    let camera = velum::studio::camera::Camera::looking(eye, Vec3::new(-2.0, 0.0, 1.0));
    let vp = camera.view_proj(1.0);
    let sun = Vec3::new(1.0, 1.0, 0.0).normalize();
    let frame = inputs(vp, eye, Layer::Sun, Some(sun), render.bounds);
    let lit_expected =
        0.5 * frame.sun_irradiance[1] * sun.y / std::f32::consts::PI * frame.exposure_scale;
    let shot = off.shoot(&scene, frame, w, h, 0).unwrap();
    let (mut dark, mut lit, mut worst_m) = (0, 0, 0.0f32);
    for py in 0..h {
        for px in 0..w {
            let p = ground_point(vp, eye, px as f32, py as f32, w, h);
            if !(p.x > -2.6 && p.x < -1.4 && p.z > 0.6 && p.z < 1.4) {
                continue;
            }
            let f = shot.hdr[(py * w + px) as usize][1] / lit_expected;
            // How far from the analytic edge a wrong pixel lies.
            let off_edge = (p.z - 1.0).abs();
            let wrong = if p.z < 1.0 { f > 0.05 } else { f < 0.95 };
            if wrong {
                worst_m = worst_m.max(off_edge);
            } else if off_edge > 0.03 {
                if p.z < 1.0 { dark += 1 } else { lit += 1 }
            }
        }
    }
    assert!(dark > 200 && lit > 200, "samples: {dark} dark, {lit} lit");
    assert!(
        worst_m <= 0.03,
        "a pixel {:.1} cm from the analytic shadow edge is on the wrong side of it",
        100.0 * worst_m
    );
}

#[test]
fn gpu_tone_mapping_matches_cpu_operators() {
    let Some(mut off) = offscreen() else { return };
    let mesh = ground(10.0, [1.0, 1.0, 1.0], Role::Occluder);
    // Transfer = (1/π)·Y_0-only so the exit radiance is flat: sky = T_0 L_0.
    let mut transfer = synthetic_transfer(mesh.positions.len());
    for (k, c) in transfer.coefficients.iter_mut().enumerate() {
        *c = if k % 9 == 0 { 1.0 } else { 0.0 };
    }
    let render = RenderMesh::new(&mesh, &transfer, None);
    let scene = off.upload_mesh(&render);
    let eye = Vec3::new(0.0, 5.0, 0.01);
    let vp = velum::studio::camera::Camera::looking(eye, Vec3::ZERO).view_proj(1.0);
    for op in [
        Operator::Linear,
        Operator::Reinhard,
        Operator::Aces,
        Operator::Agx,
    ] {
        for exposed in [0.05f32, 0.18, 0.6, 2.0] {
            let mut frame = inputs(vp, eye, Layer::Prt, None, render.bounds);
            frame.sky_sh = vec![[1.0, 0.5, 0.25]];
            frame.exposure_scale = exposed;
            frame.operator = op;
            let shot = off.shoot(&scene, frame, 16, 16, 0).unwrap();
            let px = &shot.rgba8[(8 * 16 + 8) * 4..(8 * 16 + 8) * 4 + 3];
            let cpu = velum::hdr::tonemap::tonemap_to_srgb8(
                &[[exposed, exposed * 0.5, exposed * 0.25]],
                1.0,
                op,
            );
            for c in 0..3 {
                let d = (i32::from(px[c]) - i32::from(cpu[c])).abs();
                assert!(
                    d <= 1,
                    "{} at {exposed}: GPU {px:?} vs CPU {cpu:?}",
                    op.name()
                );
            }
        }
    }
}

#[test]
fn false_colour_layer_shows_the_keys_colours() {
    // A flat ground under a zenith sun and no sky: every pixel receives exactly E_n lux. The
    // viewport's bytes must be the key's colour of that illuminance (`hdr::false_colour`, what
    // the legends draw), also where no light arrives at all (the key's first colour).
    let Some(mut off) = offscreen() else { return };
    let mesh = ground(10.0, [0.5, 0.5, 0.5], Role::Receiver);
    let mut transfer = synthetic_transfer(mesh.positions.len());
    transfer.coefficients.iter_mut().for_each(|c| *c = 0.0);
    let render = RenderMesh::new(&mesh, &transfer, None);
    let scene = off.upload_mesh(&render);
    let (w, h) = (32u32, 32u32);
    let eye = Vec3::new(0.0, 12.0, 0.01);
    let vp = velum::studio::camera::Camera::looking(eye, Vec3::ZERO).view_proj(1.0);
    for lux in [0.0f32, 3.0, 500.0, 5e3, 2e4, 6e4, 1e5] {
        let mut frame = inputs(vp, eye, Layer::FalseColour, Some(Vec3::Y), render.bounds);
        frame.false_colour_log10_lux = velum::hdr::false_colour::LOG10_LUX_RANGE;
        frame.sun_irradiance = [lux; 3];
        if lux == 0.0 {
            frame.sun_direction = Vec3::new(0.0, -1.0, 0.0);
        }
        let shot = off.shoot(&scene, frame, w, h, 0).unwrap();
        let k = 4 * (h / 2 * w + w / 2) as usize;
        let got = [shot.rgba8[k], shot.rgba8[k + 1], shot.rgba8[k + 2]];
        let want = velum::hdr::false_colour::false_colour_srgb8(f64::from(lux));
        let off_by = got.iter().zip(want).map(|(a, b)| a.abs_diff(b)).max();
        assert!(
            off_by <= Some(2),
            "{lux} lx: viewport {got:?}, key {want:?}"
        );
    }
}

#[test]
fn receivers_show_the_baked_sky_layer_relit_by_the_transfer() {
    // A receiver square open to a uniform sky of radiance L: the bake's sky layer there is
    // π L exactly (every ray escapes), so the sky term the shader shows is L · albedo under the
    // baked sky, whatever the transfer says, and 2 L · albedo under a sky twice as bright (the
    // relighting ratio Σ T L(now) / Σ T L(baked) of the vertex's own transfer). The synthetic
    // transfer alone (`SkyTerm::Transfer`) reads something else.
    use std::sync::Arc;
    use velum::bake::{BakeOptions, SkyLight};
    use velum::panorama::Panorama;
    use velum::sky::SunLight;
    use velum::studio::jobs::{Job, bake_layers};
    let Some(mut off) = offscreen() else { return };
    let albedo = [0.6f32, 0.5, 0.4];
    let radiance = [1000.0f32, 1100.0, 1300.0];
    let mesh = Arc::new(ground(10.0, albedo, Role::Receiver));
    let light = SkyLight {
        panorama: Panorama::from_fn(64, |_| radiance).unwrap(),
        sun: SunLight::new(Vec3::new(0.0, -1.0, 0.0), 1.0, [0.0; 3]),
    };
    let options = BakeOptions {
        sun_samples: 1,
        sky_samples: 16,
        bounces: 0,
        ..BakeOptions::default()
    };
    let baked = Job::spawn("bake", {
        let mesh = mesh.clone();
        move |p| bake_layers(&mesh, &light, 1.0, &options, None, p)
    })
    .wait()
    .unwrap();
    let baked_sh = baked.sky_sh.clone().expect("the bake traced the sky");
    let transfer = synthetic_transfer(mesh.positions.len());
    let render = RenderMesh::new(&mesh, &transfer, Some(&baked.scene.atlas));
    let mut scene =
        off.renderer
            .upload_with_lightmaps(&off.gpu.device, &off.gpu.queue, &render, Some(&baked));
    assert!(scene.sky_from_lightmap());
    let (w, h) = (96u32, 64u32);
    let eye = Vec3::new(0.3, 12.0, 0.2);
    let camera = velum::studio::camera::Camera::looking(eye, Vec3::new(0.3, 0.0, 0.21));
    let vp = camera.view_proj(w as f32 / h as f32);
    let pixels = [(20u32, 20u32), (48, 32), (70, 44), (30, 45)];
    let shoot = |off: &mut Offscreen, scene: &_, scale: f32| {
        let frame = FrameInputs {
            sky_sh: baked_sh.iter().map(|c| c.map(|v| v * scale)).collect(),
            ..inputs(vp, eye, Layer::Prt, None, render.bounds)
        };
        let exposure = frame.exposure_scale;
        let shot = off.shoot(scene, frame, w, h, 0).unwrap();
        pixels.map(|(x, y)| {
            let p = shot.hdr[(y * w + x) as usize];
            [0, 1, 2].map(|c| p[c] / exposure)
        })
    };
    for scale in [1.0f32, 2.0] {
        for (k, got) in shoot(&mut off, &scene, scale).iter().enumerate() {
            for c in 0..3 {
                let expected = albedo[c] * radiance[c] * scale;
                assert!(
                    (got[c] / expected - 1.0).abs() < 0.01,
                    "sky × {scale}, pixel {:?}, channel {c}: {} cd/m² vs albedo · L = {expected}",
                    pixels[k],
                    got[c]
                );
            }
        }
    }
    scene.drop_sky_lightmap();
    let transfer_only = shoot(&mut off, &scene, 1.0);
    let off_by = (transfer_only[1][1] / (albedo[1] * radiance[1]) - 1.0).abs();
    assert!(
        off_by > 0.1,
        "the synthetic transfer alone reads within {off_by} of the sky layer: the test cannot tell them apart"
    );
}
