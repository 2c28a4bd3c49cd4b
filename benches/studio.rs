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
    for model in ["physical", "hosek"] {
        // Each iteration is a different instant: the slider's hours on two dates half a year
        // apart (perihelion and aphelion side), so no per-instant result can be reused; what a
        // date or time change leaves alone (the physical model's atmosphere tables) may be.
        let skies: Vec<_> = ["2025-06-21", "2025-12-21"]
            .iter()
            .flat_map(|date| {
                (9..=15).map(move |hour| StudioSettings {
                    model: Some(model.into()),
                    date: (*date).into(),
                    minutes: f64::from(hour) * 60.0,
                    ..StudioSettings::default()
                })
            })
            .map(|s| s.resolve_sky().expect("bundled settings resolve"))
            .collect();
        let mut next = 0;
        group.bench_function(
            format!("sky change {model} {PREVIEW_WIDTH}x{}", PREVIEW_WIDTH / 2),
            |b| {
                b.iter(|| {
                    next = (next + 1) % skies.len();
                    black_box(LiveSky::compute(&skies[next], PREVIEW_WIDTH, 3).unwrap())
                })
            },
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
