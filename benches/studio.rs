//! The studio's CPU side of a time change: the preview probe and its SH (what a drag of the
//! time slider recomputes; goal ≤ 100 ms), and laying out the theatre for the GPU. The GPU
//! frame time is measured by `velum render --bench N` (BENCHMARKS.md), not here: on lavapipe it
//! is CPU time of the rasteriser and would fight criterion's threads.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use velum::prt::duo::duo_transfer;
use velum::scene::preset::load_scene;
use velum::studio::render_mesh::RenderMesh;
use velum::studio::settings::StudioSettings;
use velum::studio::sky_light::{LiveSky, PREVIEW_WIDTH};

fn sky_change(c: &mut Criterion) {
    let mut group = c.benchmark_group("studio");
    group.sample_size(20);
    for (model, minutes) in [("physical", 15.0 * 60.0), ("hosek", 15.0 * 60.0)] {
        let settings = StudioSettings {
            model: Some(model.into()),
            minutes,
            ..StudioSettings::default()
        };
        let sky = settings.resolve_sky().expect("bundled settings resolve");
        group.bench_function(
            format!("sky change {model} {PREVIEW_WIDTH}x{}", PREVIEW_WIDTH / 2),
            |b| b.iter(|| black_box(LiveSky::compute(&sky, PREVIEW_WIDTH, 3).unwrap())),
        );
    }
    let mesh = load_scene("aspendos", Some("velum-izenour")).unwrap();
    let transfer = duo_transfer(&mesh.normals, 3);
    group.bench_function("layout aspendos velum-izenour", |b| {
        b.iter(|| black_box(RenderMesh::new(&mesh, &transfer, None)))
    });
    group.finish();
}

criterion_group!(benches, sky_change);
criterion_main!(benches);
