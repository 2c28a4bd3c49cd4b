//! Every sky model scored against the reference spectral path tracer (all scattering orders)
//! with `velum::sky::compare::score`, each against a stated bound. The reports of BENCHMARKS.md
//! (per-model error table, physical-vs-reference matrix) are the examples `sky_model_errors` and
//! `physical_vs_reference`.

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
