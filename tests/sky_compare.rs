//! Every sky model scored against the reference spectral path tracer (all scattering orders)
//! with `velum::sky::compare::score`, each against a stated bound; and, ignored by default, the
//! per-model error table of BENCHMARKS.md (`cargo test --release --test sky_compare -- --ignored
//! --nocapture`).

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

#[test]
fn every_model_is_within_its_stated_error_of_the_reference() {
    // Sun 30° high, turbidity 3; a 32 × 16 reference (256 sky pixels) at 3000 paths each, whose
    // own Monte Carlo noise is ≈ 7 % relRMSE and 0.017 mean Δu′v′ (against a second seed, below;
    // the pixels just outside the 2° aureole cut dominate it).
    let c = conditions(30.0, 3.0);
    let truth = reference(&c, 32, 3000);
    let again = {
        let sky = ReferenceSky::new(
            &c,
            ReferenceSettings {
                paths: 3000,
                max_events: 64,
                seed: 12,
            },
        );
        render_sky(&sky, 32).unwrap()
    };
    let noise = score(&again, &truth, c.sun_direction).unwrap();
    eprintln!("reference vs itself (second seed): {noise:?}");
    assert!(noise.rel_rmse_luminance < 0.10, "{noise:?}");
    // Stated bounds: relRMSE of luminance, |horizontal illuminance error|, mean Δu′v′ (measured
    // values in BENCHMARKS.md, "Sky models against the reference"; bounds above them with margin
    // for the reference's noise). Physical, OPAC continental-average aerosol (2026-12-13):
    // LUT relRMSE 11.6 %, E −3.6 %, Δu′v′ 0.0105; quality 11.6 %, −3.3 %, 0.0106.
    let bounds = [
        ("physical (LUT)", 0.16, 0.05, 0.02),
        ("physical (quality)", 0.16, 0.05, 0.02),
        ("hosek", 0.80, 0.30, 0.03),
        ("hosek-spectral", 0.80, 0.30, 0.03),
        ("preetham", 0.85, 0.30, 0.03),
        ("cie (type 12)", 0.70, 0.30, 0.04),
    ];
    for ((label, s), (b_label, rmse, e, duv)) in scores(&c, &truth).iter().zip(bounds) {
        assert_eq!(*label, b_label);
        eprintln!(
            "{label:20} relRMSE {:.3} (horizon {:.3})  E {:+.3}  Δu′v′ mean {:.4} p95 {:.4}",
            s.rel_rmse_luminance,
            s.rel_rmse_horizon,
            s.horizontal_illuminance_rel_error,
            s.mean_delta_uv,
            s.p95_delta_uv
        );
        assert!(s.rel_rmse_luminance < rmse, "{label}: {s:?}");
        assert!(
            s.horizontal_illuminance_rel_error.abs() < e,
            "{label}: {s:?}"
        );
        assert!(s.mean_delta_uv < duv, "{label}: {s:?}");
    }
}

#[test]
#[ignore = "minutes: the per-model table of BENCHMARKS.md"]
fn per_model_error_table() {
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

#[test]
#[ignore = "minutes: the physical-vs-reference matrix of BENCHMARKS.md (issue 3)"]
fn physical_vs_reference_matrix() {
    // The matrix of BENCHMARKS.md ("δ-Eddington-scaled aerosol …", "Aerosol optics from
    // OPAC …"): sun 30° / 60°, turbidity 2 / 3 / 5 / 8, observer 40 m, albedo 0.2, 1.0163 AU. Five directions marched by the
    // physical model (quality, 40 steps) against the reference at 200,000 paths each (seed 5,
    // streams 17…), then whole-sky scores of the LUT mode on 32 × 16 panoramas against a
    // 3000-path reference (seed 11). Run with
    // `cargo test --profile bench --test sky_compare -- --ignored --nocapture matrix`.
    use glam::Vec3A;
    use velum::sky::physical::PhysicalSky;
    // (label, elevation, azimuth from the sun), degrees.
    let directions = [
        ("zenith", 90.0f32, 0.0f32),
        ("el 45°, az 90°", 45.0, 90.0),
        ("el 45°, anti-sun", 45.0, 180.0),
        ("el 5°, az 90°", 5.0, 90.0),
        ("el 10°, az 25°", 10.0, 25.0),
    ];
    println!(
        "| sun, T | {} | relRMSE Y | relRMSE h < 10° | E_sky |",
        directions.map(|d| d.0).join(" | ")
    );
    for elevation in [30.0, 60.0] {
        for turbidity in [2.0, 3.0, 5.0, 8.0] {
            let c = SkyConditions {
                sun_direction: velum::sun::world_direction(elevation, 180.0).as_vec3(),
                sun_elevation_deg: elevation,
                sun_azimuth_deg: 180.0,
                turbidity,
                ground_albedo: 0.2,
                altitude_m: 40.0,
                earth_sun_distance_au: 1.0163,
                ..SkyConditions::default()
            };
            let physical = PhysicalSky::new(&c, PhysicalQuality::Quality).unwrap();
            let tracer = ReferenceSky::new(
                &c,
                ReferenceSettings {
                    paths: 200_000,
                    max_events: 64,
                    seed: 5,
                },
            );
            let atm = physical.tables().atmosphere.clone();
            let cells: Vec<String> = directions
                .iter()
                .enumerate()
                .map(|(i, &(_, el, az))| {
                    let (el, az) = (el.to_radians(), az.to_radians());
                    // Local frame: y up, the sun along +x.
                    let d = Vec3A::new(el.cos() * az.cos(), el.sin(), el.cos() * az.sin());
                    let ours = atm.to_xyz(&physical.march(d, 40))[1];
                    let truth = atm.to_xyz(&tracer.radiance(d, 17 + i as u64))[1];
                    format!("{:+.1} %", 100.0 * (ours / truth - 1.0))
                })
                .collect();
            let truth = reference(&c, 32, 3000);
            let lut = build_model("physical", &c, PhysicalQuality::Lut).unwrap();
            let p = render_sky(lut.as_ref(), 32).unwrap();
            let s = score(&p, &truth, c.sun_direction).unwrap();
            println!(
                "| {elevation}°, {turbidity} | {} | {:.1} % | {:.1} % | {:+.1} % |",
                cells.join(" | "),
                100.0 * s.rel_rmse_luminance,
                100.0 * s.rel_rmse_horizon,
                100.0 * s.horizontal_illuminance_rel_error
            );
        }
    }
}
