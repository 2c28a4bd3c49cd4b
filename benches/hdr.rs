//! HDR throughput: merging 7 brackets at 4096×2048 with a given response and with response
//! recovery included, the recovery alone, and tone mapping 4096×2048. Figures go to
//! BENCHMARKS.md.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use velum::hdr::brackets::{render_bracket, shutter_time_s};
use velum::hdr::exposure::exposure_scale;
use velum::hdr::ldr::LdrImage;
use velum::hdr::merge::{Weighting, merge};
use velum::hdr::response::{RecoverOptions, Response, recover_debevec};
use velum::hdr::tonemap::{Operator, tonemap_to_srgb8};
use velum::panorama::Panorama;

const W: usize = 4096;

/// A sky with a sun (≈10⁷ dynamic range) at 4096×2048.
fn probe() -> Vec<[f32; 3]> {
    let sun = glam::Vec3::new(0.35, 0.6, 0.72).normalize();
    Panorama::from_fn(W, |d| {
        let cos = d.dot(sun).clamp(-1.0, 1.0);
        if cos > 0.999_989 {
            return [1.5e9, 1.45e9, 1.35e9];
        }
        if d.y < 0.0 {
            let t = 1.0 + 0.3 * (d.x * 40.0).sin() * (d.z * 30.0).cos();
            return [2000.0 * t, 1800.0 * t, 1500.0 * t];
        }
        let g = cos.acos();
        let l = 2500.0
            * (1.0 + 0.8 * (1.0 - d.y).powi(3))
            * (1.0 + 8.0 * (-g / 0.3).exp() + 400.0 * (-g / 0.03).exp());
        [0.55 * l, 0.8 * l, 1.35 * l]
    })
    .unwrap()
    .pixels()
    .to_vec()
}

fn hdr(c: &mut Criterion) {
    let pixels = probe();
    let evs: Vec<f64> = (0..7).map(|k| 10.0 + 3.5 * k as f64).collect();
    let times: Vec<f64> = evs
        .iter()
        .map(|ev| shutter_time_s(*ev, 8.0, 100.0))
        .collect();
    let brackets: Vec<LdrImage> = evs
        .iter()
        .map(|ev| {
            LdrImage::from_u8(
                "b",
                W,
                W / 2,
                render_bracket(&pixels, *ev, &Response::FILMIC),
            )
        })
        .collect();
    let refs: Vec<&LdrImage> = brackets.iter().collect();
    let codes: Vec<&[u8]> = brackets
        .iter()
        .map(|b| match &b.codes {
            velum::hdr::ldr::Codes::U8(v) => v.as_slice(),
            velum::hdr::ldr::Codes::U16(_) => unreachable!(),
        })
        .collect();
    let curve = Response::FILMIC.table();
    let mut group = c.benchmark_group("hdr");
    group.sample_size(10);
    group.bench_function("merge-7x4096x2048/given-response", |b| {
        b.iter(|| {
            merge(black_box(&refs), &times, &curve, Weighting::Hat)
                .unwrap()
                .pixels
                .len()
        })
    });
    group.bench_function("recover-debevec-7x4096x2048/2000-samples", |b| {
        b.iter(|| recover_debevec(black_box(&codes), &times, &RecoverOptions::default()).unwrap())
    });
    group.bench_function("merge-7x4096x2048/with-recovery", |b| {
        b.iter(|| {
            let curve =
                recover_debevec(black_box(&codes), &times, &RecoverOptions::default()).unwrap();
            merge(&refs, &times, &curve, Weighting::Hat)
                .unwrap()
                .pixels
                .len()
        })
    });
    let scale = exposure_scale(14.0) as f32;
    for op in [Operator::Aces, Operator::Agx] {
        group.bench_function(format!("tonemap-4096x2048/{}", op.name()), |b| {
            b.iter(|| tonemap_to_srgb8(black_box(&pixels), scale, op).len())
        });
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().measurement_time(std::time::Duration::from_secs(5));
    targets = hdr
}
criterion_main!(benches);
