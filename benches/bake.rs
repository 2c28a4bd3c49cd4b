//! Lightmap baker on a small cavea (stepped tiers, 8 tiers × 96 segments, 3 texels/m) under a
//! summer-afternoon-like sun and a uniform sky: the sun layer (64 samples, rim-and-centre probe),
//! the sky layer (256 samples) sparse (the default) and dense, one bounce gather (256 samples)
//! on the coarse bounce layout (the default: a third of the texel density) and at full
//! resolution, sparse and dense. The theatre figures are in BENCHMARKS.md from `velum bake`.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use glam::Vec3;
use std::hint::black_box;
use velum::bake::irradiance::SkyLight;
use velum::bake::{AtlasOptions, BakeOptions, BakeScene, Sparsity, bake, bake_bounces, bake_sun};
use velum::panorama::Panorama;
use velum::scene::generate::{TierOptions, stepped_tiers};
use velum::sky::SunLight;

fn baker(c: &mut Criterion) {
    let mesh = stepped_tiers(&TierOptions {
        tiers: 8,
        segments: 96,
        ..Default::default()
    })
    .unwrap();
    let scene = BakeScene::new(
        &mesh,
        AtlasOptions {
            texels_per_m: 3.0,
            ..AtlasOptions::default()
        },
    )
    .unwrap();
    let light = SkyLight {
        panorama: Panorama::from_fn(128, |d| [3000.0 + 2000.0 * d.y.max(0.0); 3]).unwrap(),
        sun: SunLight::new(Vec3::new(-0.5, 0.6, 0.3).normalize(), 1.0, [1.6e9; 3]),
    };
    let dense = Sparsity {
        stride: 1,
        tolerance: 0.0,
        noise: 0.0,
    };
    let o = BakeOptions {
        bounces: 0,
        ..BakeOptions::default()
    };
    let mut g = c.benchmark_group("bake");
    g.sample_size(10);
    g.throughput(Throughput::Elements(scene.texels.texels.len() as u64));
    g.bench_function("sun-64", |b| {
        b.iter(|| bake_sun(black_box(&scene), &light, &o))
    });
    let sky_only = BakeOptions {
        sun_samples: 0,
        ..o
    };
    g.bench_function("sky-256-sparse", |b| {
        b.iter(|| bake(black_box(&scene), &light, &sky_only).unwrap())
    });
    let sky_dense = BakeOptions {
        sky_sparsity: dense,
        ..sky_only
    };
    g.bench_function("sky-256-dense", |b| {
        b.iter(|| bake(black_box(&scene), &light, &sky_dense).unwrap())
    });
    let direct = bake(&scene, &light, &o).unwrap().total();
    let one = BakeOptions { bounces: 1, ..o };
    g.bench_function("bounce-256-coarse", |b| {
        b.iter(|| bake_bounces(black_box(&scene), &direct, Some(&light), &one))
    });
    let one_full = BakeOptions {
        bounce_resolution: 1.0,
        bounce_sparsity: Sparsity {
            stride: 4,
            ..o.bounce_sparsity
        },
        ..one
    };
    g.bench_function("bounce-256-sparse", |b| {
        b.iter(|| bake_bounces(black_box(&scene), &direct, Some(&light), &one_full))
    });
    let one_dense = BakeOptions {
        bounce_sparsity: dense,
        ..one_full
    };
    g.bench_function("bounce-256-dense", |b| {
        b.iter(|| bake_bounces(black_box(&scene), &direct, Some(&light), &one_dense))
    });
    g.finish();
}

criterion_group!(benches, baker);
criterion_main!(benches);
