//! SH throughput: projection of a 2048×1024 probe (3 and 9 bands), basis evaluation at l = 100,
//! rotation of 9 bands. Figures go to BENCHMARKS.md.
#![allow(clippy::needless_range_loop)]

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;
use velum::panorama::Panorama;
use velum::sh::{ShBasis, ShRotation, project_panorama};

fn sh(c: &mut Criterion) {
    let probe = Panorama::from_fn(2048, |d| {
        [1.0 + d.y.max(0.0) * 3.0, 2.0 + d.x, (3.0 * d.z).exp()]
    })
    .unwrap();
    let mut g = c.benchmark_group("sh");
    g.sample_size(20);
    g.throughput(Throughput::Elements((2048 * 1024) as u64));
    g.bench_function("project-2048x1024-3-bands", |b| {
        b.iter(|| project_panorama(black_box(&probe), 3).unwrap())
    });
    g.bench_function("project-2048x1024-9-bands", |b| {
        b.iter(|| project_panorama(black_box(&probe), 9).unwrap())
    });
    g.throughput(Throughput::Elements(1));
    let basis = ShBasis::new(101).unwrap();
    let mut out = vec![0.0; 101 * 101];
    g.bench_function("basis-101-bands", |b| {
        b.iter(|| basis.eval(black_box([0.3, 0.5, 0.81]), &mut out))
    });
    let c9 = project_panorama(&Panorama::from_fn(256, |d| [d.x.max(0.0); 3]).unwrap(), 9).unwrap();
    g.bench_function("rotation-build-and-apply-9-bands", |b| {
        b.iter(|| {
            ShRotation::about_up(black_box(0.7), 9)
                .unwrap()
                .apply(&c9)
                .unwrap()
        })
    });
    g.finish();
}

criterion_group!(benches, sh);
criterion_main!(benches);
