//! Report generator (minutes): the per-model error table of BENCHMARKS.md ("Sky models against
//! the reference path tracer"): every sky model scored against the reference spectral path
//! tracer at sun 10°, 30° and 60°, turbidity 3, on 64 × 32 panoramas at 6000 paths, with each
//! model's time for a 2048 × 1024 panorama. Prints a Markdown table. Run with
//! `cargo run --release --example sky_model_errors`. The bounds themselves are asserted by
//! `tests/sky_compare.rs`.

use std::time::Instant;

use velum::panorama::Panorama;
use velum::sky::compare::{SkyScore, score};
use velum::sky::models::build_model;
use velum::sky::physical::PhysicalQuality;
use velum::sky::reference::{ReferenceSettings, ReferenceSky};
use velum::sky::{SkyConditions, render_sky};

fn conditions(elevation_deg: f64, turbidity: f64) -> SkyConditions {
    SkyConditions {
        sun_direction: velum::sun::world_direction(elevation_deg, 160.0).as_vec3(),
        sun_elevation_deg: elevation_deg,
        sun_azimuth_deg: 160.0,
        turbidity,
        ground_albedo: 0.2,
        ..SkyConditions::default()
    }
}

fn reference(c: &SkyConditions, width: usize, paths: usize) -> Panorama {
    let sky = ReferenceSky::new(
        c,
        ReferenceSettings {
            paths,
            max_events: 64,
            seed: 11,
        },
    );
    render_sky(&sky, width).unwrap()
}

/// The models scored: (label, model name, physical quality).
const MODELS: [(&str, &str, PhysicalQuality); 6] = [
    ("physical (LUT)", "physical", PhysicalQuality::Lut),
    ("physical (quality)", "physical", PhysicalQuality::Quality),
    ("hosek", "hosek", PhysicalQuality::Lut),
    ("hosek-spectral", "hosek-spectral", PhysicalQuality::Lut),
    ("preetham", "preetham", PhysicalQuality::Lut),
    ("cie (type 12)", "cie", PhysicalQuality::Lut),
];

fn scores(c: &SkyConditions, reference: &Panorama) -> Vec<(&'static str, SkyScore)> {
    MODELS
        .iter()
        .map(|(label, name, quality)| {
            let model = build_model(name, c, *quality).unwrap();
            let p = render_sky(model.as_ref(), reference.width()).unwrap();
            (*label, score(&p, reference, c.sun_direction).unwrap())
        })
        .collect()
}

fn main() {
    println!(
        "| sun | model | relRMSE Y | relRMSE Y, h < 10° | E_sky error | mean Δu′v′ | p95 Δu′v′ | ms / 2048×1024 |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    for elevation in [10.0, 30.0, 60.0] {
        let c = conditions(elevation, 3.0);
        let truth = reference(&c, 64, 6000);
        for (label, s) in scores(&c, &truth) {
            let (_, name, quality) = MODELS.iter().find(|m| m.0 == label).unwrap();
            let start = Instant::now();
            let model = build_model(name, &c, *quality).unwrap();
            let _ =
                velum::sky::render_panorama(model.as_ref(), 2048, 0.2, velum::sky::DiscMode::Burn)
                    .unwrap();
            let ms = start.elapsed().as_secs_f64() * 1e3;
            println!(
                "| {elevation}° | {label} | {:.1} % | {:.1} % | {:+.1} % | {:.4} | {:.4} | {ms:.0} |",
                100.0 * s.rel_rmse_luminance,
                100.0 * s.rel_rmse_horizon,
                100.0 * s.horizontal_illuminance_rel_error,
                s.mean_delta_uv,
                s.p95_delta_uv
            );
        }
    }
}
