//! The BVH (single rays, 8-ray packets, ray streams) and the uniform grid against brute force over every
//! triangle, on the stepped-tier mesh: the same occlusion answer for every ray, the same
//! closest hit.
#![allow(clippy::needless_range_loop)]

use glam::Vec3;
use velum::accel::{Bvh, Grid, RayCaster, RayFilter, Traversal, Triangle, triangles_of};
use velum::offset::{OffsetMode, ray_origins};
use velum::scene::generate::{TierOptions, stepped_tiers};

fn brute_occluded(tris: &[Triangle], o: Vec3, d: Vec3) -> bool {
    tris.iter()
        .any(|t| t.intersect(o, d, f32::INFINITY).is_some())
}

fn brute_closest(tris: &[Triangle], o: Vec3, d: Vec3) -> Option<(f32, u32)> {
    let mut best: Option<(f32, u32)> = None;
    for (k, t) in tris.iter().enumerate() {
        if let Some((t, _, _)) = t.intersect(o, d, best.map_or(f32::INFINITY, |b| b.0)) {
            best = Some((t, k as u32));
        }
    }
    best
}

fn hash(k: u32) -> f32 {
    let mut x = k.wrapping_mul(0x9E37_79B9) ^ 0x85EB_CA6B;
    x ^= x >> 16;
    x = x.wrapping_mul(0x7FEB_352D);
    x ^= x >> 15;
    x = x.wrapping_mul(0x846C_A68B);
    x ^= x >> 16;
    (x >> 8) as f32 / (1u32 << 24) as f32
}

#[test]
fn bvh_grid_and_brute_force_agree_ray_for_ray() {
    let mesh = stepped_tiers(&TierOptions {
        tiers: 6,
        segments: 40,
        ..Default::default()
    })
    .unwrap();
    let tris = triangles_of(&mesh.positions, &mesh.triangles).unwrap();
    let bvh = Bvh::build(tris.clone()).unwrap();
    let grid = Grid::build(tris.clone(), 4.0).unwrap();
    let mut occluded = 0;
    let mut n = 0;
    // Crease-safe origins (as PRT uses): no origin lies on a face, so every kernel must agree.
    let origins = ray_origins(&mesh, OffsetMode::CornerAware);
    for v in (0..mesh.positions.len()).step_by(7) {
        let o = origins[v];
        let dirs: Vec<Vec3> = (0..24)
            .map(|k| {
                let s = (v * 24 + k) as u32;
                let d = Vec3::new(
                    hash(3 * s) * 2.0 - 1.0,
                    hash(3 * s + 1) * 2.0 - 1.0,
                    hash(3 * s + 2) * 2.0 - 1.0,
                );
                let d = d.normalize_or(Vec3::Y);
                if d.dot(mesh.normals[v]) < 0.0 { -d } else { d }
            })
            .collect();
        let mut packet = vec![false; dirs.len()];
        bvh.occluded_from(o, &dirs, f32::INFINITY, &mut packet);
        for (k, &d) in dirs.iter().enumerate() {
            let truth = brute_occluded(&tris, o, d);
            assert_eq!(bvh.occluded(o, d, f32::INFINITY), truth, "bvh v={v} k={k}");
            assert_eq!(packet[k], truth, "packet v={v} k={k}");
            assert_eq!(
                grid.occluded(o, d, f32::INFINITY),
                truth,
                "grid v={v} k={k}"
            );
            let want = brute_closest(&tris, o, d);
            for (name, got) in [
                ("bvh", bvh.closest_hit(o, d, f32::INFINITY)),
                ("grid", grid.closest_hit(o, d, f32::INFINITY)),
            ] {
                // Equal, except where two faces lie within float rounding of the origin (a
                // crease vertex offset along its own normal): there the nearest may differ by
                // less than 1e-7 m.
                match (got, want) {
                    (None, None) => {}
                    (Some(h), Some(w)) => assert!(
                        (h.t - w.0).abs() <= 1e-7 + 1e-6 * w.0,
                        "{name} closest v={v} k={k}: {} vs {}",
                        h.t,
                        w.0
                    ),
                    _ => panic!("{name} closest v={v} k={k}: {got:?} vs {want:?}"),
                }
            }
            occluded += usize::from(truth);
            n += 1;
        }
    }
    assert!(occluded > n / 10 && occluded < n, "{occluded}/{n}");
}

#[test]
fn ray_streams_agree_with_brute_force_across_passes_and_partial_packets() {
    // A vertex's whole ray set in one traversal (the default occlusion path): 600 rays are one
    // full 512-ray pass plus a second of 88 (11 packets), and 13 rays end in a partial packet.
    // AVX-512, AVX2 and portable streams, one-packet-at-a-time and single rays, against brute
    // force.
    let mesh = stepped_tiers(&TierOptions {
        tiers: 5,
        segments: 32,
        ..Default::default()
    })
    .unwrap();
    let tris = triangles_of(&mesh.positions, &mesh.triangles).unwrap();
    let kernels = [
        // 16-ray AVX-512 packets where the CPU has them, else 8-ray AVX2.
        ("stream default", Bvh::build(tris.clone()).unwrap()),
        (
            "stream avx2",
            Bvh::build(tris.clone()).unwrap().with_avx512(false),
        ),
        (
            "stream portable",
            Bvh::build(tris.clone()).unwrap().with_simd(false),
        ),
        (
            "packets",
            Bvh::build(tris.clone())
                .unwrap()
                .with_traversal(Traversal::Packets),
        ),
        (
            "single",
            Bvh::build(tris.clone()).unwrap().with_packets(false),
        ),
    ];
    let origins = ray_origins(&mesh, OffsetMode::CornerAware);
    let (mut occluded, mut n) = (0usize, 0usize);
    for v in (0..mesh.positions.len()).step_by(23) {
        for count in [600usize, 13] {
            let mut dirs = vec![Vec3::ZERO; count];
            velum::sampling::cosine_directions(mesh.normals[v], 5, v as u64, &mut dirs);
            let truth: Vec<bool> = dirs
                .iter()
                .map(|&d| brute_occluded(&tris, origins[v], d))
                .collect();
            for (name, bvh) in &kernels {
                // Stale `true`s must be cleared by the caster, not left from the last call.
                let mut got = vec![true; count];
                bvh.occluded_from(origins[v], &dirs, f32::INFINITY, &mut got);
                assert_eq!(got, truth, "{name} v={v} count={count}");
            }
            occluded += truth.iter().filter(|&&t| t).count();
            n += count;
        }
    }
    assert!(occluded > n / 10 && occluded < n * 9 / 10, "{occluded}/{n}");
}

#[test]
fn empty_and_non_finite_inputs_are_refused() {
    assert!(Bvh::build(Vec::new()).is_err());
    assert!(Grid::build(Vec::new(), 4.0).is_err());
    let bad = vec![Triangle::new(
        Vec3::ZERO,
        Vec3::X,
        Vec3::new(f32::NAN, 0.0, 0.0),
    )];
    assert!(Bvh::build(bad.clone()).is_err());
    assert!(Grid::build(bad, 4.0).is_err());
}

#[test]
fn filtered_queries_agree_with_brute_force() {
    // The paper's self-hit heuristics inside every kernel: hits at t <= t_min and on excluded
    // triangles do not count. Origins exactly at the vertices (no offset) make both bite.
    let mesh = stepped_tiers(&TierOptions {
        tiers: 4,
        segments: 24,
        ..Default::default()
    })
    .unwrap();
    let tris = triangles_of(&mesh.positions, &mesh.triangles).unwrap();
    let bvh = Bvh::build(tris.clone()).unwrap();
    let packets = Bvh::build(tris.clone())
        .unwrap()
        .with_traversal(Traversal::Packets);
    let single = Bvh::build(tris.clone()).unwrap().with_packets(false);
    let grid = Grid::build(tris.clone(), 4.0).unwrap();
    let mut disagreements = [0usize; 4];
    let mut changed = 0;
    let mut n = 0;
    for v in (0..mesh.positions.len()).step_by(5) {
        let o = mesh.positions[v];
        // The triangles using this vertex index, and a t_min of a few centimetres.
        let exclude: Vec<u32> = (0..mesh.triangles.len() as u32)
            .filter(|&t| mesh.triangles[t as usize].contains(&(v as u32)))
            .collect();
        let filter = RayFilter {
            t_min: 0.03,
            exclude: &exclude,
        };
        let dirs: Vec<Vec3> = (0..16)
            .map(|k| {
                let s = (v * 16 + k) as u32;
                let d = Vec3::new(
                    hash(3 * s) * 2.0 - 1.0,
                    hash(3 * s + 1) * 2.0 - 1.0,
                    hash(3 * s + 2) * 2.0 - 1.0,
                )
                .normalize_or(Vec3::Y);
                if d.dot(mesh.normals[v]) < 0.0 { -d } else { d }
            })
            .collect();
        for (c, caster) in [&bvh as &dyn RayCaster, &packets, &single, &grid]
            .iter()
            .enumerate()
        {
            let mut got = vec![false; dirs.len()];
            caster.occluded_from_filtered(o, &dirs, f32::INFINITY, &filter, &mut got);
            for (k, &d) in dirs.iter().enumerate() {
                let truth = tris.iter().enumerate().any(|(t, tri)| {
                    !exclude.contains(&(t as u32))
                        && tri.intersect_range(o, d, 0.03, f32::INFINITY).is_some()
                });
                disagreements[c] += usize::from(got[k] != truth);
                if c == 0 {
                    changed += usize::from(truth != brute_occluded(&tris, o, d));
                    n += 1;
                }
            }
        }
    }
    assert_eq!(
        disagreements,
        [0, 0, 0, 0],
        "bvh stream, bvh packets, bvh single, grid"
    );
    // The filter must matter on this scene, or the test proves nothing.
    assert!(changed > n / 50, "{changed}/{n}");
}

#[test]
fn packet_closest_hits_agree_with_single_rays_on_the_theatre() {
    // The bounce gather's kernel: 8-ray closest-hit packets (AVX2 and portable) against the
    // scalar closest hit, on the Aspendos theatre with the velum, rays from points just off the
    // surfaces (as texels cast them) and from random points in the bounds.
    let mesh = velum::scene::preset::load_scene("aspendos", Some("velum-izenour")).unwrap();
    let tris = triangles_of(&mesh.positions, &mesh.triangles).unwrap();
    let kernels = [
        ("avx2", Bvh::build(tris.clone()).unwrap()),
        (
            "portable",
            Bvh::build(tris.clone()).unwrap().with_simd(false),
        ),
    ];
    let single = Bvh::build(tris.clone()).unwrap().with_packets(false);
    let (lo, hi) = mesh.positions.iter().fold(
        (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)),
        |(a, b), p| (a.min(*p), b.max(*p)),
    );
    let (mut hits, mut rays, mut tie_swaps) = (0usize, 0usize, 0usize);
    for i in 0..600u32 {
        let o = if i % 2 == 0 {
            let v = (hash(7 * i) * mesh.positions.len() as f32) as usize % mesh.positions.len();
            mesh.positions[v] + mesh.normals[v] * 0.01
        } else {
            lo + (hi - lo) * Vec3::new(hash(7 * i + 1), hash(7 * i + 2), hash(7 * i + 3))
        };
        // 21 rays: two full packets and a partial one.
        let dirs: Vec<Vec3> = (0..21)
            .map(|k| {
                let s = 1000 + i * 21 + k;
                Vec3::new(
                    hash(3 * s) * 2.0 - 1.0,
                    hash(3 * s + 1) * 2.0 - 1.0,
                    hash(3 * s + 2) * 2.0 - 1.0,
                )
                .normalize_or(Vec3::Y)
            })
            .collect();
        for (name, bvh) in &kernels {
            let mut got = vec![None; dirs.len()];
            bvh.closest_hit_from(o, &dirs, f32::INFINITY, &mut got);
            for (k, &d) in dirs.iter().enumerate() {
                let want = single.closest_hit(o, d, f32::INFINITY);
                match (got[k], want) {
                    (None, None) => {}
                    (Some(g), Some(w)) => {
                        assert!(
                            (g.t - w.t).abs() <= 1e-6 * w.t,
                            "{name} i={i} k={k}: t {} vs {}",
                            g.t,
                            w.t
                        );
                        if g.triangle != w.triangle {
                            // Only a tie may differ: the other triangle is hit at that distance.
                            let other = tris[g.triangle as usize]
                                .intersect(o, d, f32::INFINITY)
                                .expect("packet's triangle is hit");
                            assert!((other.0 - w.t).abs() <= 1e-6 * w.t, "{name} i={i} k={k}");
                            tie_swaps += 1;
                        } else {
                            assert_eq!((g.u, g.v), (w.u, w.v), "{name} i={i} k={k}");
                        }
                        if *name == "avx2" {
                            hits += 1;
                        }
                    }
                    _ => panic!("{name} i={i} k={k}: {:?} vs {want:?}", got[k]),
                }
                if *name == "avx2" {
                    rays += 1;
                }
            }
        }
    }
    // Both outcomes must occur often, or the comparison proves little.
    assert!(hits > rays / 5 && hits < rays * 19 / 20, "{hits}/{rays}");
    assert!(tie_swaps < rays / 100, "{tie_swaps} tie swaps");
}
