//! The cloud layer against independent truth: the reference volumetric path tracer
//! (tests/support/cloud_path_tracer.rs) against the δ-Eddington two-stream solution for a thick
//! homogeneous slab, the march's slab base radiance and transmittance against both, and the
//! march against the path tracer on a coarse cumulus probe.

#[path = "support/cloud_path_tracer.rs"]
mod cloud_path_tracer;

use cloud_path_tracer::{Rng, slab_reflectance_transmittance};
use velum::sky::clouds::phase::MEAN_COSINE;

/// Conservative (ω = 1) δ-Eddington two-stream reflectance of a slab of optical depth `tau`,
/// asymmetry `g`, sun at cosine `mu0` (Joseph, Wiscombe & Weinman 1976; the conservative case
/// of Meador & Weaver 1980, eq. for ω₀ = 1): R = [γ₁τ′ + (γ₃ − γ₁μ₀)(1 − e^{−τ′/μ₀})] / (1 + γ₁τ′)
/// with γ₁ = ¾(1 − g′), γ₃ = (2 − 3g′μ₀)/4, δ-scaling f = g², τ′ = (1 − f)τ, g′ = g/(1 + g).
fn delta_eddington_reflectance(tau: f64, g: f64, mu0: f64) -> f64 {
    let f = g * g;
    let tau_p = (1.0 - f) * tau;
    let g_p = g / (1.0 + g);
    let g1 = 0.75 * (1.0 - g_p);
    let g3 = (2.0 - 3.0 * g_p * mu0) / 4.0;
    (g1 * tau_p + (g3 - g1 * mu0) * (1.0 - (-tau_p / mu0).exp())) / (1.0 + g1 * tau_p)
}

#[test]
fn path_tracer_slab_matches_two_stream() {
    let mut rng = Rng::new(3);
    for (tau, mu0) in [(10.0, 0.8), (30.0, 0.5)] {
        let (r, t) = slab_reflectance_transmittance(tau, mu0, 6000, &mut rng);
        // Energy: nothing is absorbed.
        assert!((r + t - 1.0).abs() < 1e-12);
        let r_2s = delta_eddington_reflectance(tau, MEAN_COSINE, mu0);
        // δ-Eddington is good to a few per cent of the flux for thick conservative slabs; MC
        // standard error of R at 6000 photons ≈ 0.6 %.
        assert!(
            (r - r_2s).abs() < 0.04,
            "τ {tau} μ₀ {mu0}: MC R {r:.4}, δ-Eddington {r_2s:.4}"
        );
        assert!(
            ((1.0 - r) / (1.0 - r_2s) - 1.0).abs() < 0.12,
            "τ {tau}: MC T {:.4}, δ-Eddington {:.4}",
            1.0 - r,
            1.0 - r_2s
        );
    }
}

use cloud_path_tracer::CloudPathTracer;
use glam::Vec3;
use velum::io::metadata::Metadata;
use velum::sky::clouds::field::sphere_crossings;
use velum::sky::clouds::{CloudLayer, CloudShape, CloudySky};
use velum::sky::{SkyModel, SunLight};

/// A black sky with a sun of normal illuminance `e` at `elevation_deg` (due south).
struct DarkSky {
    sun: SunLight,
}

impl DarkSky {
    fn new(elevation_deg: f64, e_lux: f64) -> DarkSky {
        let d = velum::sun::world_direction(elevation_deg, 180.0).as_vec3();
        let probe = SunLight::new(d, 1.0, [1.0; 3]);
        let radiance = e_lux / probe.normal_illuminance_lux();
        DarkSky {
            sun: SunLight::new(d, 1.0, [radiance; 3]),
        }
    }
}

impl SkyModel for DarkSky {
    fn name(&self) -> &'static str {
        "dark"
    }
    fn radiance(&self, _: Vec3) -> [f32; 3] {
        [0.0; 3]
    }
    fn sun(&self) -> SunLight {
        self.sun
    }
    fn describe(&self, _: &mut Metadata) {}
}

fn slab(elevation_deg: f64, thickness_m: f64) -> CloudySky {
    CloudySky::new(
        Box::new(DarkSky::new(elevation_deg, 1e5)),
        CloudLayer {
            coverage: 1.0,
            shape: CloudShape::Slab,
            thickness_m,
            ground_albedo: 0.0,
            aerial_distance_m: f64::INFINITY,
            ..CloudLayer::default()
        },
    )
}

/// A thick stratus slab seen from below: the direct sun through it is Beer–Lambert; the path
/// tracer's zenith radiance under it is the diffusion figure 1.25·T·E·μ₀/π (δ-Eddington T; the
/// 1.25 is the Eddington limb shape of the emergent radiance, (1 + 1.5μ)/(1 + 1)); the march's
/// multiple-scattering approximation lands within 35 % of the path tracer.
#[test]
fn slab_base_radiance_and_transmittance() {
    // Beer–Lambert for the direct sun: τ = 0.05 m⁻¹ × 100 m = 5 along the vertical.
    for elevation in [30.0f64, 70.0] {
        let sky = slab(elevation, 100.0);
        let t = sky.sun().luminance_cdm2() / sky.sun_above_clouds().luminance_cdm2();
        // The chord through the spherical shell (1500–1600 m over the ground sphere).
        let d = sky.sun().direction.as_dvec3();
        let chord = sphere_crossings(glam::DVec3::ZERO, d, 1600.0).unwrap().1
            - sphere_crossings(glam::DVec3::ZERO, d, 1500.0).unwrap().1;
        assert!((chord * elevation.to_radians().sin() / 100.0 - 1.0).abs() < 0.01);
        let exact = (-0.05 * chord).exp();
        assert!(
            (t / exact - 1.0).abs() < 2e-3,
            "sun {elevation}°: T {t:e}, e^(−τ/μ₀) {exact:e}"
        );
    }
    let e = 1e5;
    for (elevation, thickness, paths) in [(60.0, 400.0, 6000), (35.0, 1000.0, 6000)] {
        let sky = slab(elevation, thickness);
        let tau = 0.05 * thickness;
        let mu0 = elevation.to_radians().sin();
        let tracer = CloudPathTracer::new(&sky);
        let mut rng = Rng::new(9);
        let (reference, se) = tracer.radiance(Vec3::Y, paths, &mut rng);
        let march = f64::from(sky.radiance(Vec3::Y)[1]);
        let t_2s = 1.0 - delta_eddington_reflectance(tau, MEAN_COSINE, mu0);
        let diffusion = 1.25 * t_2s * e * mu0 / std::f64::consts::PI;
        let what = format!(
            "sun {elevation}° τ {tau}: path tracer {:.0} ± {:.0}, march {march:.0}, 1.25·T·E·μ₀/π {diffusion:.0}",
            reference[1], se[1]
        );
        assert!((reference[1] / diffusion - 1.0).abs() < 0.3, "{what}");
        eprintln!("{what}");
        // The march's diffuse orders are fitted to cumulus probes (BENCHMARKS.md); on a thick
        // homogeneous deck they come out 10–35 % low (measured 11 % at τ 20, 33 % at τ 50).
        assert!((march / reference[1] - 1.0).abs() < 0.35, "{what}");
    }
}

/// The march against the path tracer on a coarse cumulus probe (64 × 32, sun 35°, cover 0.5,
/// the physical clear sky, no aerial perspective): the luminance over the cloud pixels and the
/// diffuse horizontal illuminance agree in the mean, and the pixel-wise relRMSE, less this
/// coarse reference's Monte-Carlo noise, stays within what BENCHMARKS.md states.
#[test]
fn march_agrees_with_the_path_tracer_on_a_cumulus_probe() {
    use velum::color::luminance;
    use velum::panorama::{direction_of, row_solid_angle};
    use velum::sky::SkyConditions;
    use velum::sky::models::build_model;
    use velum::sky::physical::PhysicalQuality;
    let elevation = 35.0;
    let conditions = SkyConditions {
        sun_direction: velum::sun::world_direction(elevation, 180.0).as_vec3(),
        sun_elevation_deg: elevation,
        sun_azimuth_deg: 180.0,
        ..SkyConditions::default()
    };
    let clear = build_model("physical", &conditions, PhysicalQuality::Lut).unwrap();
    let sky = CloudySky::new(
        clear,
        CloudLayer {
            coverage: 0.5,
            aerial_distance_m: f64::INFINITY,
            ..CloudLayer::default()
        },
    );
    let tracer = CloudPathTracer::new(&sky);
    let (w, h) = (64, 32);
    let paths = 96;
    let (mut err2, mut norm2, mut noise2) = (0.0, 0.0, 0.0);
    let (mut sum_march, mut sum_ref) = (0.0, 0.0);
    let (mut e_march, mut e_ref) = (0.0, 0.0);
    let y = |c: [f64; 3]| f64::from(luminance(c.map(|x| x as f32)));
    let mut cloud_pixels = 0;
    for j in 0..h / 2 {
        let omega = row_solid_angle(j, w, h);
        for i in 0..w {
            let d = direction_of(i, j, w, h);
            let march = y(sky.radiance(d).map(f64::from));
            let cloudy =
                velum::sky::clouds::march::transmittance(sky.field(), d, 1e9, 2048) < 0.999;
            let (reference, se) = if cloudy {
                cloud_pixels += 1;
                let (m, s) = tracer.radiance(d, paths, &mut Rng::new((j * w + i) as u64 + 77));
                (y(m), y(s))
            } else {
                (y(sky.clear().radiance(d).map(f64::from)), 0.0)
            };
            e_march += march * omega * f64::from(d.y);
            e_ref += reference * omega * f64::from(d.y);
            if cloudy {
                err2 += (march - reference).powi(2) * omega;
                norm2 += reference.powi(2) * omega;
                noise2 += se.powi(2) * omega;
                sum_march += march * omega;
                sum_ref += reference * omega;
            }
        }
    }
    let rel_rmse = (err2 / norm2).sqrt();
    let noise = (noise2 / norm2).sqrt();
    let what = format!(
        "{cloud_pixels} cloud pixels: relRMSE {:.1} % (MC noise {:.1} %), mean ratio {:.3}, E_d march {e_march:.0} lx, path tracer {e_ref:.0} lx",
        100.0 * rel_rmse,
        100.0 * noise,
        sum_march / sum_ref
    );
    eprintln!("{what}");
    assert!(cloud_pixels > 100, "{what}");
    // The energy: mean luminance over the cloud pixels (measured 1.046) and the diffuse
    // horizontal illuminance (measured +0.3 %).
    assert!((sum_march / sum_ref - 1.0).abs() < 0.08, "{what}");
    assert!((e_march / e_ref - 1.0).abs() < 0.03, "{what}");
    // The model's own error: the reference's Monte-Carlo noise (≈ 29 % at 96 paths a pixel)
    // removed in quadrature (measured 19.4 %; BENCHMARKS.md, 1024 paths: 23.3 %). The light
    // march's midpoint rule (flat terraces, before the density level was interpolated) gave
    // 30 % on this probe.
    let model = (rel_rmse.powi(2) - noise.powi(2)).max(0.0).sqrt();
    assert!(model < 0.27, "model error {:.1} %: {what}", 100.0 * model);
}
