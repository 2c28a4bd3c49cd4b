//! PRT against analytic truth: DUO on a plane is the cosine lobe, DSR = DUO on a convex sphere,
//! the visible fraction is 0.5 at the bottom of a hemispherical bowl and on a 90° crease, Monte
//! Carlo error falls with the ray count, threads and structures do not change a bit, interreflection
//! adds light, and relighting matches brute-force integration of sky × cosine × visibility.
#![allow(clippy::needless_range_loop)]
// Per-channel and per-coefficient loops read like the formulas they check.

use glam::Vec3;
use velum::accel::{AccelKind, Bvh, RayCaster, triangles_of};
use velum::offset::{OffsetMode, ray_origins};
use velum::prt::{PrtOptions, TransferKind, compute};
use velum::sampling::cosine_directions;
use velum::scene::Mesh;
use velum::scene::generate::{TierOptions, bowl, corner, plane, sphere, stepped_tiers};
use velum::sh::{ShBasis, cosine_lobe_a, index};

const Y00: f64 = 0.282_094_791_773_878_14;

fn opts(rays: usize, transfer: TransferKind) -> PrtOptions {
    PrtOptions {
        rays,
        transfer,
        ..PrtOptions::default()
    }
}

fn visible_fraction(t: &[f32]) -> f64 {
    f64::from(t[0]) / Y00
}

#[test]
fn duo_on_a_plane_is_the_cosine_lobe_and_dsr_agrees() {
    let m = plane(2.0, 4);
    let (duo, _) = compute(&m, &opts(512, TransferKind::Duo)).unwrap();
    let y = ShBasis::new(3).unwrap().values([0.0, 1.0, 0.0]);
    for i in 0..9 {
        let l = (i as f64).sqrt() as usize;
        let want = cosine_lobe_a(l) / std::f64::consts::PI * y[i];
        assert!((f64::from(duo.vertex(0, 0)[i]) - want).abs() < 1e-7, "{i}");
    }
    let (dsr, report) = compute(&m, &opts(512, TransferKind::Dsr)).unwrap();
    assert_eq!(report.rays, (m.positions.len() * 512) as u64);
    for v in 0..m.positions.len() {
        for i in 0..9 {
            assert!(
                (dsr.vertex(v, 0)[i] - duo.vertex(v, 0)[i]).abs() < 4e-3,
                "v={v} i={i}"
            );
        }
    }
}

#[test]
fn dsr_equals_duo_on_a_convex_sphere() {
    let m = sphere(1.0, 24, 48);
    let (duo, _) = compute(&m, &opts(256, TransferKind::Duo)).unwrap();
    let (dsr, report) = compute(&m, &opts(512, TransferKind::Dsr)).unwrap();
    let mut worst = 0.0f32;
    for v in 0..m.positions.len() {
        for i in 0..9 {
            worst = worst.max((dsr.vertex(v, 0)[i] - duo.vertex(v, 0)[i]).abs());
        }
    }
    eprintln!(
        "sphere: max |DSR − DUO| = {worst:e} at 512 rays; mean visibility {}",
        report.mean_visibility
    );
    // Nothing is occluded, so what is left is the Monte Carlo error of 512 stratified rays.
    assert_eq!(report.mean_visibility, 1.0);
    assert!(worst < 7e-3, "{worst}");
}

#[test]
fn bowl_bottom_sees_half_the_cosine_weighted_sky() {
    // From the bottom of a hemisphere of radius R the rim is 45° off the zenith: sin²45° = 0.5.
    let m = bowl(1.0, 32, 96);
    let (t, _) = compute(&m, &opts(2048, TransferKind::Dsr)).unwrap();
    let f = visible_fraction(t.vertex(0, 0));
    eprintln!("bowl bottom: visible fraction {f:.4} (analytic 0.5, 2048 rays)");
    assert!((f - 0.5).abs() < 0.015, "{f}");
}

fn crease_vertex(m: &Mesh, normal: Vec3) -> usize {
    (0..m.positions.len())
        .find(|&v| {
            m.positions[v].y.abs() < 1e-6
                && m.positions[v].z.abs() < 1e-6
                && m.positions[v].x.abs() < 0.2
                && m.normals[v].dot(normal) > 0.99
        })
        .expect("crease vertex")
}

#[test]
fn concave_corner_crease_sees_exactly_half() {
    let m = corner(40.0, 8);
    let rays = 1024;
    let floor_v = crease_vertex(&m, Vec3::Y);
    let wall_v = crease_vertex(&m, Vec3::Z);
    let (t, _) = compute(&m, &opts(rays, TransferKind::Dsr)).unwrap();
    let naive = compute(
        &m,
        &PrtOptions {
            offset: OffsetMode::Normal,
            ..opts(rays, TransferKind::Dsr)
        },
    )
    .unwrap()
    .0;
    let tol = 1.5 / (rays as f64).sqrt();
    for v in [floor_v, wall_v] {
        let f = visible_fraction(t.vertex(v, 0));
        eprintln!(
            "corner crease vertex {v}: corner-aware offset {f:.4}, naive offset along the normal {:.4} (analytic 0.5 minus the finite wall's gap)",
            visible_fraction(naive.vertex(v, 0))
        );
        // A 40 m wall and floor seen from the crease: the finite size lets through well under 1 %.
        assert!((f - 0.5).abs() < tol, "{f}");
    }
}

/// A floor of `n × n` quads meeting a wall made of a single quad: the floor's crease vertices
/// lie on the wall's bottom edge without being its corners (a T-junction), so welding by
/// position does not see the wall.
fn t_junction_corner(size_m: f32, n: usize) -> Mesh {
    use velum::scene::{Part, Role};
    let h = size_m / 2.0;
    let mut m = Mesh::default();
    let mut floor = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            let (a, t) = (i as f32 / n as f32, j as f32 / n as f32);
            floor.push(Vec3::new(-h + a * size_m, 0.0, t * size_m));
        }
    }
    let mut tris = Vec::new();
    for j in 0..n as u32 {
        for i in 0..n as u32 {
            let k = j * (n as u32 + 1) + i;
            let up = k + n as u32 + 1;
            tris.push([k, up, k + 1]);
            tris.push([k + 1, up, up + 1]);
        }
    }
    let part = |name: &str| Part {
        name: name.into(),
        role: Role::Receiver,
        albedo: [0.5; 3],
    };
    let count = floor.len();
    m.push_part(
        "t-junction",
        part("floor"),
        floor,
        Some(vec![Vec3::Y; count]),
        None,
        tris,
    )
    .unwrap();
    let wall = vec![
        Vec3::new(-h, 0.0, 0.0),
        Vec3::new(h, 0.0, 0.0),
        Vec3::new(h, size_m, 0.0),
        Vec3::new(-h, size_m, 0.0),
    ];
    m.push_part(
        "t-junction",
        part("wall"),
        wall,
        Some(vec![Vec3::Z; 4]),
        None,
        vec![[0, 1, 2], [0, 2, 3]],
    )
    .unwrap();
    m.finish("t-junction").unwrap();
    m
}

#[test]
fn a_crease_vertex_on_a_t_junction_sees_half_and_the_kernels_agree() {
    let m = t_junction_corner(40.0, 8);
    let v = crease_vertex(&m, Vec3::Y);
    // The vertex is on the wall's edge but is none of its corners.
    assert!(m.triangles.iter().all(|t| {
        t.iter()
            .all(|&i| i as usize == v || m.positions[i as usize] != m.positions[v])
            || m.normals[t[0] as usize] == Vec3::Y
    }));
    let rays = 1024;
    let origins = ray_origins(&m, OffsetMode::CornerAware);
    assert!(
        origins[v].z > 0.0,
        "the origin {:?} must leave the wall's plane z = 0 on the floor's side",
        origins[v]
    );
    let mut fractions = Vec::new();
    for accel in [AccelKind::Bvh, AccelKind::Grid] {
        let (t, _) = compute(
            &m,
            &PrtOptions {
                accel,
                ..opts(rays, TransferKind::Dsr)
            },
        )
        .unwrap();
        fractions.push(visible_fraction(t.vertex(v, 0)));
    }
    eprintln!(
        "T-junction crease: visible fraction BVH {:.4}, grid {:.4} (analytic 0.5 minus the finite wall's gap)",
        fractions[0], fractions[1]
    );
    assert_eq!(fractions[0], fractions[1]);
    assert!(
        (fractions[0] - 0.5).abs() < 1.5 / (rays as f64).sqrt(),
        "{fractions:?}"
    );
}

#[test]
fn monte_carlo_error_falls_with_the_ray_count() {
    let m = stepped_tiers(&TierOptions {
        tiers: 4,
        segments: 12,
        ..Default::default()
    })
    .unwrap();
    let reference = compute(&m, &opts(8192, TransferKind::Dsr)).unwrap().0;
    let mut errors = Vec::new();
    for rays in [32usize, 128, 512] {
        let t = compute(
            &m,
            &PrtOptions {
                seed: 77,
                ..opts(rays, TransferKind::Dsr)
            },
        )
        .unwrap()
        .0;
        let mut sq = 0.0f64;
        for (a, b) in t.coefficients.iter().zip(&reference.coefficients) {
            sq += f64::from(a - b).powi(2);
        }
        let rms = (sq / t.coefficients.len() as f64).sqrt();
        eprintln!("rays {rays:4}: RMS transfer error vs 8192 rays {rms:.2e}");
        errors.push(rms);
    }
    // 1/√N would give 2× per 4× rays; stratification does at least that.
    assert!(
        errors[1] < errors[0] / 1.8 && errors[2] < errors[1] / 1.8,
        "{errors:?}"
    );
}

#[test]
fn one_and_two_threads_and_both_structures_give_the_same_bits() {
    let m = stepped_tiers(&TierOptions {
        tiers: 4,
        segments: 16,
        ..Default::default()
    })
    .unwrap();
    let run = |threads: usize, accel: AccelKind| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            compute(
                &m,
                &PrtOptions {
                    accel,
                    ..opts(128, TransferKind::Dsr)
                },
            )
            .unwrap()
            .0
        })
    };
    let a = run(1, AccelKind::Bvh);
    let b = run(2, AccelKind::Bvh);
    assert_eq!(a.coefficients, b.coefficients);
    let g = run(2, AccelKind::Grid);
    let differing = a
        .coefficients
        .chunks(9)
        .zip(g.coefficients.chunks(9))
        .filter(|(x, y)| x != y)
        .count();
    assert_eq!(
        differing, 0,
        "{differing} vertices differ between BVH and grid"
    );
}

#[test]
fn interreflection_adds_light_and_vanishes_for_black_neighbours() {
    let mut m = corner(4.0, 6);
    let dsr = compute(&m, &opts(256, TransferKind::Dsr)).unwrap().0;
    let dsi = compute(
        &m,
        &PrtOptions {
            bounces: 2,
            ..opts(256, TransferKind::Dsi)
        },
    )
    .unwrap()
    .0;
    assert_eq!(dsi.channels, 3);
    let v = crease_vertex(&m, Vec3::Y);
    assert!(
        dsi.vertex(v, 0)[0] > dsr.vertex(v, 0)[0] * 1.05,
        "{} vs {}",
        dsi.vertex(v, 0)[0],
        dsr.vertex(v, 0)[0]
    );
    for p in &mut m.parts {
        p.albedo = [0.0; 3];
    }
    let black = compute(
        &m,
        &PrtOptions {
            bounces: 1,
            ..opts(256, TransferKind::Dsi)
        },
    )
    .unwrap()
    .0;
    for vtx in 0..m.positions.len() {
        for c in 0..3 {
            assert_eq!(black.vertex(vtx, c), dsr.vertex(vtx, 0));
        }
    }
}

#[test]
fn relit_vertices_match_brute_force_sky_times_cosine_times_visibility() {
    let m = stepped_tiers(&TierOptions {
        tiers: 5,
        segments: 16,
        ..Default::default()
    })
    .unwrap();
    // A smooth sky with a bright region, and its exact SH to 6 bands by dense quadrature.
    let sky = |d: Vec3| -> [f64; 3] {
        if d.y < 0.0 {
            return [0.3, 0.3, 0.3];
        }
        let g = f64::from(d.dot(Vec3::new(0.5, 0.6, 0.62).normalize()));
        [1.0 + 2.0 * g.max(0.0).powi(2), 1.5 + f64::from(d.y), 2.5]
    };
    let bands = 6;
    let pano = velum::panorama::Panorama::from_fn(512, |d| {
        let s = sky(d);
        [s[0] as f32, s[1] as f32, s[2] as f32]
    })
    .unwrap();
    let sh = velum::sh::project_panorama(&pano, bands).unwrap();
    let (transfer, _) = compute(
        &m,
        &PrtOptions {
            bands,
            ..opts(1024, TransferKind::Dsr)
        },
    )
    .unwrap();
    let tris = triangles_of(&m.positions, &m.triangles).unwrap();
    let bvh = Bvh::build(tris).unwrap();
    let origins = ray_origins(&m, OffsetMode::CornerAware);
    let (mut err, mut sum) = (0.0, 0.0);
    let n = 4096;
    let mut dirs = vec![Vec3::ZERO; n];
    for v in (0..m.positions.len()).step_by(5) {
        // Brute force with independent samples (another seed, 4× the rays).
        cosine_directions(m.normals[v], 0xABCDEF, v as u64, &mut dirs);
        let mut direct = [0.0f64; 3];
        for d in &dirs {
            if !bvh.occluded(origins[v], *d, f32::INFINITY) {
                let s = sky(*d);
                for c in 0..3 {
                    direct[c] += s[c] / n as f64;
                }
            }
        }
        let t = transfer.vertex(v, 0);
        for c in 0..3 {
            let relit: f64 = (0..bands * bands)
                .map(|i| f64::from(t[i]) * sh.rgb[i][c])
                .sum();
            err += (relit - direct[c]).abs();
            sum += direct[c];
        }
    }
    let rel = err / sum;
    eprintln!(
        "relit vs brute force (6 bands, 1024 rays vs 4096): mean |error| {:.2}% of the mean",
        100.0 * rel
    );
    assert!(rel < 0.03, "{rel}");
    let _ = index(0, 0);
}

#[test]
fn auto_gives_occluders_duo_and_receivers_shadows_from_them() {
    let mut m = corner(20.0, 6);
    m.parts[1].role = velum::scene::Role::Occluder; // the wall
    let (auto, report) = compute(&m, &opts(256, TransferKind::Auto)).unwrap();
    let (duo, _) = compute(&m, &opts(256, TransferKind::Duo)).unwrap();
    assert_eq!(report.occluders + report.receivers, m.positions.len());
    assert!(report.occluders > 0);
    for v in 0..m.positions.len() {
        if m.role(v) == velum::scene::Role::Occluder {
            assert_eq!(auto.vertex(v, 0), duo.vertex(v, 0), "occluder {v} gets DUO");
            assert_eq!(auto.kind_per_vertex[v], 0);
        } else {
            assert_eq!(auto.kind_per_vertex[v], 1);
        }
    }
    // The occluding wall still shadows the floor: half the sky at the crease.
    let f = visible_fraction(auto.vertex(crease_vertex(&m, Vec3::Y), 0));
    assert!((f - 0.5).abs() < 0.05, "{f}");
}
