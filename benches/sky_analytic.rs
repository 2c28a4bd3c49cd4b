//! Analytic skies: a 2048×1024 panorama per model (Hosek–Wilkie RGB and spectral, Preetham, CIE
//! clear and overcast), on all cores, in two forms: the sky only (`render_sky`: the model's
//! row-wise evaluation over the upper half, lower half black) and the full `render_panorama`
//! (plus the ground's irradiance integral and the burnt-in disc). A constant sky gives the frame's own cost
//! (directions, parallel fill), and `new` the per-conditions set-up. Figures go to BENCHMARKS.md.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use glam::Vec3;
use std::hint::black_box;
use std::time::Duration;
use velum::io::metadata::Metadata;
use velum::sky::cie::CieSky;
use velum::sky::hosek::{HosekVariant, HosekWilkie};
use velum::sky::preetham::Preetham;
use velum::sky::{DiscMode, SkyConditions, SkyModel, SunLight, render_panorama, render_sky};
use velum::sun::world_direction;

const WIDTH: usize = 2048;

/// A constant sky: the cost of the frame without a model.
struct Constant(SunLight);

impl SkyModel for Constant {
    fn name(&self) -> &'static str {
        "constant"
    }
    fn radiance(&self, _: Vec3) -> [f32; 3] {
        [1.0, 2.0, 3.0]
    }
    fn sun(&self) -> SunLight {
        self.0
    }
    fn describe(&self, m: &mut Metadata) {
        m.text("model", "constant");
    }
}

fn morning() -> SkyConditions {
    SkyConditions {
        sun_direction: world_direction(45.0, 95.0).as_vec3(),
        sun_elevation_deg: 45.0,
        sun_azimuth_deg: 95.0,
        turbidity: 3.0,
        ground_albedo: 0.2,
        ..SkyConditions::default()
    }
}

fn models(c: &SkyConditions) -> Vec<(&'static str, Box<dyn SkyModel>)> {
    let mut clear = c.clone();
    clear.cie_type = 12;
    let mut overcast = c.clone();
    overcast.cie_type = 1;
    vec![
        (
            "constant",
            Box::new(Constant(SunLight::dark(c.sun_direction, 1.0))),
        ),
        (
            "hosek",
            Box::new(HosekWilkie::new(c, HosekVariant::Rgb).unwrap()),
        ),
        (
            "hosek-spectral",
            Box::new(HosekWilkie::new(c, HosekVariant::Spectral).unwrap()),
        ),
        ("preetham", Box::new(Preetham::new(c).unwrap())),
        ("cie-12", Box::new(CieSky::new(&clear).unwrap())),
        ("cie-1", Box::new(CieSky::new(&overcast).unwrap())),
    ]
}

fn panoramas(c: &mut Criterion) {
    let conditions = morning();
    let mut group = c.benchmark_group("sky_analytic");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3));
    for (name, model) in models(&conditions) {
        let model = model.as_ref();
        group.bench_function(BenchmarkId::new("sky-only-2048x1024", name), |b| {
            b.iter(|| render_sky(model, WIDTH).unwrap())
        });
        group.bench_function(BenchmarkId::new("render-2048x1024", name), |b| {
            b.iter(|| render_panorama(model, WIDTH, 0.2, DiscMode::Burn).unwrap())
        });
    }
    let mut clear = conditions.clone();
    clear.cie_type = 12;
    group.bench_function("new/hosek", |b| {
        b.iter(|| HosekWilkie::new(black_box(&conditions), HosekVariant::Rgb).unwrap())
    });
    group.bench_function("new/hosek-spectral", |b| {
        b.iter(|| HosekWilkie::new(black_box(&conditions), HosekVariant::Spectral).unwrap())
    });
    group.bench_function("new/preetham", |b| {
        b.iter(|| Preetham::new(black_box(&conditions)).unwrap())
    });
    group.bench_function("new/cie-12", |b| {
        b.iter(|| CieSky::new(black_box(&clear)).unwrap())
    });
    group.finish();
}

criterion_group!(benches, panoramas);
criterion_main!(benches);
