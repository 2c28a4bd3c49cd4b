//! Physical sky speed: cold (all tables built afresh, not taken from the process's cache), only
//! the sun moved (atmosphere tables reused), quality mode (every pixel marched, fresh tables),
//! and the cloud layer, for a 2048×1024 panorama.

use std::hint::black_box;
use std::sync::Arc;

use criterion::{Criterion, criterion_group, criterion_main};
use velum::sky::atmosphere::Atmosphere;
use velum::sky::physical::{AtmosphereTables, PhysicalQuality, PhysicalSky};
use velum::sky::probe::{ProbeQuality, ProbeRequest, make_probe};
use velum::sky::{DiscMode, SkyConditions, render_panorama};

fn conditions(elevation: f64) -> SkyConditions {
    SkyConditions {
        sun_direction: velum::sun::world_direction(elevation, 120.0).as_vec3(),
        sun_elevation_deg: elevation,
        sun_azimuth_deg: 120.0,
        ..SkyConditions::default()
    }
}

fn physical(c: &mut Criterion) {
    let mut group = c.benchmark_group("sky-physical-2048x1024");
    group.sample_size(10);
    group.bench_function("atmosphere-tables", |b| {
        b.iter(|| AtmosphereTables::new(Atmosphere::new(black_box(&conditions(30.0)))))
    });
    group.bench_function("lut-cold", |b| {
        b.iter(|| {
            let c = conditions(30.0);
            let tables = Arc::new(AtmosphereTables::new(Atmosphere::new(black_box(&c))));
            let sky = PhysicalSky::with_tables(tables, &c, PhysicalQuality::Lut).unwrap();
            render_panorama(&sky, 2048, 0.2, DiscMode::Burn).unwrap()
        })
    });
    let tables = Arc::new(AtmosphereTables::new(Atmosphere::new(&conditions(30.0))));
    let mut elevation = 10.0;
    group.bench_function("lut-sun-moved", |b| {
        b.iter(|| {
            elevation = if elevation > 60.0 {
                10.0
            } else {
                elevation + 1.0
            };
            let sky = PhysicalSky::with_tables(
                Arc::clone(&tables),
                &conditions(elevation),
                PhysicalQuality::Lut,
            )
            .unwrap();
            render_panorama(&sky, 2048, 0.2, DiscMode::Burn).unwrap()
        })
    });
    group.bench_function("quality-cold", |b| {
        b.iter(|| {
            let c = conditions(30.0);
            let tables = Arc::new(AtmosphereTables::new(Atmosphere::new(black_box(&c))));
            let sky = PhysicalSky::with_tables(tables, &c, PhysicalQuality::Quality).unwrap();
            render_panorama(&sky, 2048, 0.2, DiscMode::Burn).unwrap()
        })
    });
    group.bench_function("clouds-draft", |b| {
        b.iter(|| {
            let request = ProbeRequest {
                conditions: SkyConditions {
                    cloud_cover: 0.5,
                    ..conditions(30.0)
                },
                model: "physical".into(),
                quality: ProbeQuality::Draft,
                width: 2048,
                disc: DiscMode::Burn,
            };
            make_probe(&request).unwrap()
        })
    });
    group.finish();
}

criterion_group!(benches, physical);
criterion_main!(benches);
