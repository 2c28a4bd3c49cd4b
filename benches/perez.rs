//! Perez all-weather sky speed: one 2048×1024 probe from measured DNI/DHI, and a day of hourly
//! probes at width 256 (24 steps, parallel across steps as `velum probe --from … --to …`).

use criterion::{Criterion, criterion_group, criterion_main};
use rayon::prelude::*;
use velum::sky::perez::MeasuredSky;
use velum::sky::probe::{ProbeQuality, ProbeRequest, make_probe};
use velum::sky::{DiscMode, SkyConditions};

fn request(elevation: f64, width: usize, dni: f64, dhi: f64) -> ProbeRequest {
    ProbeRequest {
        conditions: SkyConditions {
            sun_direction: velum::sun::world_direction(elevation, 140.0).as_vec3(),
            sun_elevation_deg: elevation,
            sun_azimuth_deg: 140.0,
            measured: Some(MeasuredSky {
                dni_wm2: Some(dni),
                dhi_wm2: Some(dhi),
                source: "bench".into(),
                ..MeasuredSky::default()
            }),
            ..SkyConditions::default()
        },
        model: "perez".into(),
        quality: ProbeQuality::Standard,
        width,
        disc: DiscMode::Burn,
    }
}

fn perez(c: &mut Criterion) {
    let mut group = c.benchmark_group("perez");
    group.sample_size(10);
    group.bench_function("probe-2048x1024", |b| {
        let r = request(50.0, 2048, 750.0, 110.0);
        b.iter(|| make_probe(&r).unwrap())
    });
    group.bench_function("probe-512x256", |b| {
        let r = request(50.0, 512, 750.0, 110.0);
        b.iter(|| make_probe(&r).unwrap())
    });
    // A June day: 24 hours, night hours dark, daylight hours with a clear-sky profile.
    let day: Vec<ProbeRequest> = (0..24)
        .map(|h| {
            let x = (std::f64::consts::PI * (h as f64 - 4.5) / 15.0).sin();
            let el = 75.0 * x;
            let (dni, dhi) = if el > 0.0 {
                (850.0 * x.sqrt(), 60.0 + 50.0 * x)
            } else {
                (0.0, 0.0)
            };
            request(el, 256, dni, dhi)
        })
        .collect();
    group.bench_function("day-24-probes-256x128", |b| {
        b.iter(|| {
            day.par_iter()
                .map(|r| make_probe(r).unwrap().illuminance.e_total_lux)
                .sum::<f64>()
        })
    });
    group.finish();
}

criterion_group!(benches, perez);
criterion_main!(benches);
