//! Report generator (minutes): the physical-vs-reference matrix of BENCHMARKS.md (issue 3,
//! "δ-Eddington-scaled aerosol …", "Aerosol optics from OPAC …"): the physical model against the
//! reference spectral path tracer in five directions and over the whole sky, sun 30° / 60°,
//! turbidity 2 / 3 / 5 / 8. Prints a Markdown table. Run with
//! `cargo run --profile bench --example physical_vs_reference`.

use velum::panorama::Panorama;
use velum::sky::compare::score;
use velum::sky::models::build_model;
use velum::sky::physical::PhysicalQuality;
use velum::sky::reference::{ReferenceSettings, ReferenceSky};
use velum::sky::{SkyConditions, render_sky};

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

fn main() {
    // The matrix of BENCHMARKS.md ("δ-Eddington-scaled aerosol …", "Aerosol optics from
    // OPAC …"): sun 30° / 60°, turbidity 2 / 3 / 5 / 8, observer 40 m, albedo 0.2, 1.0163 AU. Five directions marched by the
    // physical model (quality, 40 steps) against the reference at 200,000 paths each (seed 5,
    // streams 17…), then whole-sky scores of the LUT mode on 32 × 16 panoramas against a
    // 3000-path reference (seed 11).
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
