//! PRT throughput on the stepped-tier mesh: DUO on 286,400 triangles (closed form), DSR with
//! 512 rays per vertex on the 76,800-triangle mesh for a fixed subset of vertices (every 64th:
//! the full run is in BENCHMARKS.md from `velum prt --json`), BVH packets vs single rays vs the
//! uniform grid on the same rays, structure builds, the crease-safe ray origins, and relighting.
#![allow(clippy::needless_range_loop)]

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use glam::Vec3;
use rayon::prelude::*;
use std::hint::black_box;
use velum::accel::{AccelKind, Bvh, Grid, build, triangles_of};
use velum::offset::{OffsetMode, ray_origins};
use velum::prt::dsr::vertex_transfer;
use velum::prt::format::PrtFile;
use velum::prt::relight::relight;
use velum::prt::{PrtOptions, TransferKind, compute};
use velum::scene::generate::{TierOptions, stepped_tiers};
use velum::sh::{ShBasis, ShCoefficients};

fn prt(c: &mut Criterion) {
    let mut g = c.benchmark_group("prt");
    g.sample_size(10);
    let big = stepped_tiers(&TierOptions {
        segments: 1790,
        ..Default::default()
    })
    .unwrap();
    assert_eq!(big.triangles.len(), 286_400);
    g.throughput(Throughput::Elements(big.positions.len() as u64));
    g.bench_function("duo-286400-tris", |b| {
        b.iter(|| {
            compute(
                black_box(&big),
                &PrtOptions {
                    transfer: TransferKind::Duo,
                    ..Default::default()
                },
            )
            .unwrap()
        })
    });
    let mesh = stepped_tiers(&TierOptions::default()).unwrap();
    let tris = triangles_of(&mesh.positions, &mesh.triangles).unwrap();
    g.throughput(Throughput::Elements(tris.len() as u64));
    g.bench_function("build-bvh-76800", |b| {
        b.iter(|| Bvh::build(black_box(tris.clone())).unwrap())
    });
    g.bench_function("build-grid-76800", |b| {
        b.iter(|| Grid::build(black_box(tris.clone()), 4.0).unwrap())
    });
    // The crease-safe ray origins (welding, face-normal sums, T-junctions: sequential; then the
    // offsets on all threads).
    g.throughput(Throughput::Elements(mesh.positions.len() as u64));
    g.bench_function("ray-origins-corner-aware-76800", |b| {
        b.iter(|| ray_origins(black_box(&mesh), OffsetMode::CornerAware))
    });
    let origins = ray_origins(&mesh, OffsetMode::CornerAware);
    let subset: Vec<usize> = (0..mesh.positions.len()).step_by(64).collect();
    let rays = 512;
    g.throughput(Throughput::Elements((subset.len() * rays) as u64));
    let basis = ShBasis::new(3).unwrap();
    for kind in [
        AccelKind::Bvh,
        AccelKind::BvhPackets,
        AccelKind::BvhSingle,
        AccelKind::Grid,
    ] {
        let caster = build(kind, tris.clone()).unwrap();
        g.bench_function(
            format!("dsr-512-rays-every-64th-vertex/{}", caster.name()),
            |b| {
                b.iter(|| {
                    subset
                        .par_iter()
                        .map_init(
                            || {
                                (
                                    vec![Vec3::ZERO; rays],
                                    vec![false; rays],
                                    vec![0.0; 9],
                                    vec![0.0f32; 9],
                                )
                            },
                            |(d, o, a, t), &v| {
                                vertex_transfer(
                                    caster.as_ref(),
                                    &basis,
                                    origins[v],
                                    mesh.normals[v],
                                    v as u64,
                                    1,
                                    d,
                                    o,
                                    a,
                                    t,
                                )
                            },
                        )
                        .sum::<usize>()
                })
            },
        );
    }
    let (transfer, _) = compute(
        &big,
        &PrtOptions {
            transfer: TransferKind::Duo,
            ..Default::default()
        },
    )
    .unwrap();
    let file = PrtFile {
        bands: 3,
        channels: 1,
        rays: 0,
        bounces: 0,
        convention: String::new(),
        positions: big.positions.clone(),
        normals: big.normals.clone(),
        albedo: vec![[0.5; 3]; big.positions.len()],
        kind: transfer.kind_per_vertex.clone(),
        role: vec![0; big.positions.len()],
        triangles: Vec::new(),
        coefficients: transfer.coefficients,
    };
    let sky =
        ShCoefficients::from_rgb(3, (0..9).map(|i| [1.0 / (1 + i) as f64; 3]).collect()).unwrap();
    g.throughput(Throughput::Elements(big.positions.len() as u64));
    g.bench_function("relight-286400-tris", |b| {
        b.iter(|| relight(black_box(&file), &sky))
    });
    g.finish();
}

criterion_group!(benches, prt);
criterion_main!(benches);
