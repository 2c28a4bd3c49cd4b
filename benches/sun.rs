//! Solar-position throughput: SPA and Grena3, one and two threads, and a year of hourly
//! positions for one site. Figures go to BENCHMARKS.md.

use chrono::{Duration, TimeZone, Utc};
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use rayon::prelude::*;
use std::hint::black_box;
use velum::sun::{Algorithm, Observer, SunOptions, solar_position};

fn instants(n: usize) -> Vec<chrono::DateTime<Utc>> {
    let start = Utc.with_ymd_and_hms(2025, 1, 1, 0, 0, 0).unwrap();
    (0..n).map(|i| start + Duration::hours(i as i64)).collect()
}

const ASPENDOS: Observer = Observer {
    latitude_deg: 36.9387,
    longitude_deg: 31.1722,
    elevation_m: 40.0,
};

fn positions(c: &mut Criterion) {
    let year = instants(8760);
    let mut group = c.benchmark_group("sun");
    group.throughput(Throughput::Elements(year.len() as u64));
    for algorithm in [Algorithm::Spa, Algorithm::Grena3] {
        let options = SunOptions {
            algorithm,
            delta_t_s: Some(69.0),
            ..SunOptions::default()
        };
        for threads in [1usize, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let id = BenchmarkId::new(
                format!("{algorithm:?}/year-hourly-8760"),
                format!("{threads}-thread"),
            );
            group.bench_function(id, |b| {
                b.iter(|| {
                    pool.install(|| {
                        year.par_iter()
                            .map(|t| {
                                solar_position(black_box(t), &ASPENDOS, &options)
                                    .unwrap()
                                    .zenith_deg
                            })
                            .sum::<f64>()
                    })
                })
            });
        }
    }
    // The bare crate on the same inputs: Velum's overhead (ΔT, nutation for the equation of
    // time, refraction, direction) is the difference.
    group.bench_function("solar-positioning-crate/year-hourly-8760/1-thread", |b| {
        let spa = solar_positioning::SolarPositions::new();
        let location = solar_positioning::Location {
            latitude: ASPENDOS.latitude_deg,
            longitude: ASPENDOS.longitude_deg,
        };
        b.iter(|| {
            year.iter()
                .map(|t| {
                    spa.at(black_box(t), location, 40.0, 69.0, None)
                        .unwrap()
                        .zenith_angle()
                })
                .sum::<f64>()
        })
    });
    // Default options: ΔT estimated per call, as `velum sun` does.
    group.bench_function("Spa/year-hourly-8760/estimated-delta-t", |b| {
        b.iter(|| {
            year.iter()
                .map(|t| {
                    solar_position(black_box(t), &ASPENDOS, &SunOptions::default())
                        .unwrap()
                        .zenith_deg
                })
                .sum::<f64>()
        })
    });
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).measurement_time(std::time::Duration::from_secs(4));
    targets = positions
}
criterion_main!(benches);
