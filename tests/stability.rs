//! Property-based stability across the stages (issue 8): random valid inputs never give NaN,
//! Inf or negative radiance; energy is conserved where it must be; monotonic where physics
//! demands it. The sun's own property test is `tests/sun_extremes.rs::never_nan_anywhere_in_range`
//! and the baker's white furnace `tests/bake_accuracy.rs`; they are not repeated here. Case
//! counts are small where a case builds tables (physical sky) so the suite stays fast.

use glam::Vec3;
use proptest::prelude::*;
use velum::accel::{AccelKind, build, triangles_of};
use velum::bake::{AtlasOptions, BakeOptions, BakeScene, Point, SkyLight, irradiance_at_points};
use velum::hdr::brackets::{render_bracket, shutter_time_s};
use velum::hdr::ldr::LdrImage;
use velum::hdr::merge::{Weighting, merge};
use velum::hdr::response::Response;
use velum::panorama::Panorama;
use velum::prt::{PrtOptions, TransferKind, compute};
use velum::scene::{Mesh, Part, Role};
use velum::sh::project_panorama;
use velum::sky::models::build_model;
use velum::sky::physical::PhysicalQuality;
use velum::sky::{SkyConditions, SunLight};
use velum::sun::world_direction;

fn conditions(el: f64, az: f64, t: f64, albedo: f64, altitude_m: f64) -> SkyConditions {
    SkyConditions {
        sun_direction: world_direction(el, az).as_vec3(),
        sun_elevation_deg: el,
        sun_azimuth_deg: az,
        turbidity: t,
        ground_albedo: albedo,
        altitude_m,
        ..SkyConditions::default()
    }
}

fn good(rgb: [f32; 3]) -> bool {
    rgb.iter().all(|v| v.is_finite() && *v >= 0.0)
}

fn dir(el: f64, az: f64) -> Vec3 {
    world_direction(el, az).as_vec3()
}

proptest! {
    #![proptest_config(ProptestConfig { failure_persistence: None, ..ProptestConfig::with_cases(48) })]

    /// Analytic skies: finite, non-negative radiance everywhere above the horizon, any sun ≥ 0°.
    #[test]
    fn analytic_skies_are_finite_and_non_negative(
        el in 0.0f64..=90.0, az in 0.0f64..360.0, t in 1.7f64..=10.0, albedo in 0.0f64..=1.0,
        cie_type in 1u8..=15, view_el in 0.0f64..=90.0, view_az in 0.0f64..360.0,
    ) {
        let mut c = conditions(el, az, t, albedo, 0.0);
        c.cie_type = cie_type;
        for model in ["hosek", "hosek-spectral", "preetham", "cie"] {
            let m = build_model(model, &c, PhysicalQuality::Lut).unwrap();
            for d in [dir(view_el, view_az), m.sun().direction, Vec3::Y, dir(0.0, view_az)] {
                let d = if d.y < 0.0 { Vec3::new(d.x, 0.0, d.z).normalize() } else { d };
                prop_assert!(good(m.radiance(d)), "{} {:?}", model, m.radiance(d));
            }
            prop_assert!(m.sun().radiance_rgb.iter().all(|v| v.is_finite() && *v >= 0.0));
        }
    }

    /// More turbidity, dimmer direct sun (Beer–Lambert on aerosol), for every model that has it.
    #[test]
    fn more_turbidity_dims_the_direct_sun(
        el in 2.0f64..=90.0, t1 in 1.7f64..=9.5, dt in 0.2f64..=3.0,
    ) {
        let t2 = (t1 + dt).min(10.0);
        for model in ["hosek", "hosek-spectral", "preetham"] {
            let a = build_model(model, &conditions(el, 180.0, t1, 0.2, 0.0), PhysicalQuality::Lut)
                .unwrap().sun().normal_illuminance_lux();
            let b = build_model(model, &conditions(el, 180.0, t2, 0.2, 0.0), PhysicalQuality::Lut)
                .unwrap().sun().normal_illuminance_lux();
            prop_assert!(b < a, "{}: T {} → {} lux, T {} → {} lux", model, t1, a, t2, b);
        }
    }

    /// SH projection of a constant: c₀ = 2√π·L and nothing else, at any band count.
    #[test]
    fn sh_of_a_constant_is_the_constant(level in 0.0f32..1.0e6, bands in 1usize..=12) {
        let p = Panorama::from_fn(128, |_| [level, 0.5 * level, 0.25 * level]).unwrap();
        let c = project_panorama(&p, bands).unwrap();
        let c0 = 2.0 * std::f64::consts::PI.sqrt() * f64::from(level);
        prop_assert!((c.rgb[0][0] - c0).abs() <= 1e-6 * c0 + 1e-9);
        for v in &c.rgb[1..] {
            prop_assert!(v[0].abs() <= 1e-3 * c0 + 1e-9, "{:?}", v);
        }
    }

    /// Merging any positive radiance bracketed anywhere gives finite, non-negative pixels.
    #[test]
    fn merge_is_finite_and_non_negative(
        seed in 0u64..u64::MAX, ev0 in -6.0f64..30.0, n in 1usize..6, spacing in 0.5f64..4.0,
    ) {
        let mut s = seed;
        let mut next = || {
            s = s.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
            ((s >> 11) as f64 / (1u64 << 53) as f64) as f32
        };
        let pixels: Vec<[f32; 3]> = (0..64)
            .map(|_| [0, 1, 2].map(|_| 10f32.powf(-3.0 + 13.0 * next())))
            .collect();
        let evs: Vec<f64> = (0..n).map(|k| ev0 + spacing * k as f64).collect();
        let images: Vec<LdrImage> = evs.iter().map(|&ev| {
            LdrImage::from_u8("b", 8, 8, render_bracket(&pixels, ev, &Response::FILMIC))
        }).collect();
        let times: Vec<f64> = evs.iter().map(|&ev| shutter_time_s(ev, 8.0, 100.0)).collect();
        let refs: Vec<&LdrImage> = images.iter().collect();
        let m = merge(&refs, &times, &Response::FILMIC.table(), Weighting::Hat).unwrap();
        prop_assert!(m.pixels.iter().all(|p| good(*p)));
    }
}

proptest! {
    #![proptest_config(ProptestConfig { failure_persistence: None, ..ProptestConfig::with_cases(6) })]

    /// The physical sky (tables built per case, hence few cases): finite and non-negative from
    /// night (−18°) to noon, turbidity 1–10, albedo 0–1, altitude 0–15 km.
    #[test]
    fn physical_sky_is_finite_and_non_negative(
        el in -18.0f64..=90.0, t in 1.0f64..=10.0, albedo in 0.0f64..=1.0,
        altitude in 0.0f64..=15_000.0, view_el in 0.0f64..=90.0, view_az in 0.0f64..360.0,
    ) {
        let m = build_model("physical", &conditions(el, 200.0, t, albedo, altitude), PhysicalQuality::Lut)
            .unwrap();
        for d in [dir(view_el, view_az), Vec3::Y, dir(0.0, 200.0), dir(el.max(0.0), 200.0)] {
            prop_assert!(good(m.radiance(d)), "{:?}", m.radiance(d));
        }
        prop_assert!(m.sun().radiance_rgb.iter().all(|v| v.is_finite() && *v >= 0.0));
    }
}

fn soup(seed: u64, n: usize) -> Mesh {
    let mut s = seed | 1;
    let mut next = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f32 / (1u64 << 53) as f32
    };
    let mut positions = Vec::new();
    for _ in 0..3 * n {
        positions.push(Vec3::new(
            4.0 * next() - 2.0,
            2.0 * next(),
            4.0 * next() - 2.0,
        ));
    }
    let mut m = Mesh::default();
    let floor = [
        Vec3::new(-3.0, 0.0, -3.0),
        Vec3::new(-3.0, 0.0, 3.0),
        Vec3::new(3.0, 0.0, 3.0),
        Vec3::new(3.0, 0.0, -3.0),
    ];
    m.push_part(
        "floor",
        Part {
            name: "floor".into(),
            role: Role::Receiver,
            albedo: [0.5; 3],
        },
        floor.to_vec(),
        Some(vec![Vec3::Y; 4]),
        None,
        vec![[0, 1, 2], [0, 2, 3]],
    )
    .unwrap();
    let tris = (0..n as u32)
        .map(|k| [3 * k, 3 * k + 1, 3 * k + 2])
        .collect();
    m.push_part(
        "soup",
        Part {
            name: "soup".into(),
            role: Role::Receiver,
            albedo: [0.8, 0.6, 0.4],
        },
        positions,
        None,
        None,
        tris,
    )
    .unwrap();
    m.finish("soup").unwrap();
    m
}

proptest! {
    #![proptest_config(ProptestConfig { failure_persistence: None, ..ProptestConfig::with_cases(12) })]

    /// PRT over random triangle soups: finite transfer; shadowing can only remove light, so
    /// DSR's T₀ lies in [0, Y₀] (DUO's), and interreflection only adds (DSI ≥ DSR per channel).
    #[test]
    fn prt_transfer_is_finite_and_bounded(seed in 1u64..u64::MAX, n in 1usize..24) {
        let m = soup(seed, n);
        let o = PrtOptions { rays: 32, transfer: TransferKind::Dsr, ..PrtOptions::default() };
        let (dsr, _) = compute(&m, &o).unwrap();
        let (dsi, _) = compute(&m, &PrtOptions { transfer: TransferKind::Dsi, bounces: 1, ..o }).unwrap();
        let y0 = 0.282_094_8f32;
        for v in 0..m.positions.len() {
            let t0 = dsr.vertex(v, 0)[0];
            prop_assert!(t0.is_finite() && (-1e-6..=y0 + 1e-5).contains(&t0), "vertex {} T0 {}", v, t0);
            for c in 0..3 {
                prop_assert!(dsi.vertex(v, c).iter().all(|x| x.is_finite()));
                prop_assert!(dsi.vertex(v, c)[0] >= t0 - 1e-6);
            }
        }
        // Both structures agree ray for ray on the same soup.
        let grid = compute(&m, &PrtOptions { accel: AccelKind::Grid, ..o }).unwrap().0;
        prop_assert_eq!(&grid.coefficients, &dsr.coefficients);
        let caster = build(AccelKind::Bvh, triangles_of(&m.positions, &m.triangles).unwrap()).unwrap();
        prop_assert!(!caster.occluded(Vec3::new(0.0, 3.0, 0.0), Vec3::Y, 10.0));
    }

    /// Baked irradiance at random points of a random soup under a random sun: finite,
    /// non-negative, and never above the unoccluded light (sun: E_n times the cosine at the disc's
    /// nearest edge; sky: the panorama's own irradiance, up to the stratified estimate's noise).
    #[test]
    fn baked_irradiance_is_finite_non_negative_and_bounded(
        seed in 1u64..u64::MAX, n in 1usize..12, el in -5.0f64..90.0, az in 0.0f64..360.0,
    ) {
        let m = soup(seed, n);
        let scene = BakeScene::new(&m, AtlasOptions { texels_per_m: 2.0, ..AtlasOptions::default() }).unwrap();
        let sky = Panorama::from_fn(32, |d| if d.y >= 0.0 { [1.0, 2.0, 3.0] } else { [0.1; 3] }).unwrap();
        let sun_dir = world_direction(el, az).as_vec3();
        let sun = if el > 0.0 { SunLight::new(sun_dir, 1.0, [1.0e9; 3]) } else { SunLight::dark(sun_dir, 1.0) };
        let light = SkyLight { panorama: sky, sun };
        let o = BakeOptions { sun_samples: 4, sky_samples: 64, bounces: 0, ..BakeOptions::default() };
        let points: Vec<Point> = (0..8).map(|k| Point {
            position: Vec3::new(-2.5 + 0.6 * k as f32, 0.0, 0.3 * k as f32 - 1.0),
            normal: Vec3::Y,
        }).collect();
        for (p, e) in points.iter().zip(irradiance_at_points(&scene, &light, &o, &points, None)) {
            // The disc's nearest edge to the normal can be up to its radius closer than its centre.
            let cos_max = (p.normal.dot(light.sun.direction).max(0.0) as f64
                + light.sun.angular_radius_rad)
                .min(1.0);
            let sun_max = light.sun.normal_irradiance_rgb().map(|e| e * cos_max);
            let sky_max = light.panorama.irradiance_on(p.normal);
            for c in 0..3 {
                prop_assert!(e[0][c].is_finite() && e[0][c] >= 0.0 && e[1][c].is_finite() && e[1][c] >= 0.0);
                prop_assert!(f64::from(e[0][c]) <= sun_max[c] * 1.001 + 1e-3, "sun {} > {}", e[0][c], sun_max[c]);
                prop_assert!(f64::from(e[1][c]) <= sky_max[c] * 1.05, "sky {} > {}", e[1][c], sky_max[c]);
            }
        }
    }
}
