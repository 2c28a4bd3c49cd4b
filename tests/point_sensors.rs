//! Point sensors (`velum illuminance`, `bake::sample_points`) against analytic truth and their
//! own stated error: under a uniform sky of radiance L an open horizontal point has E = πL; a
//! bright cap seen past an occluder adds π (L_cap − L) sin²α cos θ; under
//! an opaque disc of radius r at height h, a ground point a off its axis has
//! E = πL(1 − F), F = ½(1 − (h² + a² − r²)/√((h² + a² + r²)² − 4a²r²)) (Howell's catalogue,
//! differential element to a parallel disc) — within the reported standard error; and over
//! runs with different seeds, under a sun with a penumbra, sky and a bounce, the spread of the
//! estimates matches the reported standard errors.

use glam::Vec3;
use velum::bake::irradiance::SkyLight;
use velum::bake::{
    AtlasOptions, BakeOptions, BakeScene, Point, PointSampling, bake, sample_points,
};
use velum::panorama::Panorama;
use velum::scene::generate::plane;
use velum::scene::theatre::shapes::{part, quad};
use velum::scene::{Mesh, Role};
use velum::sky::SunLight;

const L: f32 = 1000.0;
const PI: f64 = std::f64::consts::PI;

fn uniform() -> SkyLight {
    SkyLight {
        panorama: Panorama::from_fn(64, |_| [L; 3]).unwrap(),
        sun: SunLight::dark(Vec3::Y, 1.0),
    }
}

fn density(t: f32) -> AtlasOptions {
    AtlasOptions {
        texels_per_m: t,
        ..AtlasOptions::default()
    }
}

/// An opaque horizontal disc (a 96-gon of the disc's area) centred on the y axis.
fn add_disc(mesh: &mut Mesh, radius_m: f32, height_m: f32) {
    let n = 96;
    let step = 2.0 * std::f32::consts::PI / n as f32;
    let r = radius_m * (step / step.sin()).sqrt();
    let p = part(mesh, "disc", Role::Occluder, [0.5; 3]);
    let base = mesh.positions.len() as u32;
    mesh.positions.push(Vec3::new(0.0, height_m, 0.0));
    for k in 0..n {
        let a = k as f32 * step;
        mesh.positions
            .push(Vec3::new(r * a.cos(), height_m, r * a.sin()));
    }
    for _ in 0..=n {
        mesh.normals.push(-Vec3::Y);
        mesh.vertex_part.push(p);
    }
    for k in 0..n as u32 {
        mesh.triangles
            .push([base, base + 1 + (k + 1) % n as u32, base + 1 + k]);
    }
}

fn disc_blocked(a: f64, h: f64, r: f64) -> f64 {
    let (a2, h2, r2) = (a * a, h * h, r * r);
    0.5 * (1.0 - (h2 + a2 - r2) / ((h2 + a2 + r2).powi(2) - 4.0 * a2 * r2).sqrt())
}

fn up(x: f32, z: f32) -> Point {
    Point {
        position: Vec3::new(x, 0.0, z),
        normal: Vec3::Y,
    }
}

#[test]
fn open_point_under_a_uniform_sky_has_pi_l() {
    let mesh = plane(20.0, 4);
    let scene = BakeScene::new(&mesh, density(1.0)).unwrap();
    let o = BakeOptions {
        bounces: 0,
        ..BakeOptions::default()
    };
    let e = sample_points(
        &scene,
        &uniform(),
        &o,
        &PointSampling::default(),
        &[up(0.3, -1.2)],
        None,
    )[0];
    let want = PI * f64::from(L);
    // Every ray sees L. The sky is drawn by brightness as well as by the cosine
    // (`bake::sky_guide`), whose coarse table's cosine is a cell's, not the ray's, so the
    // batches scatter a little (no longer exactly πL each): within 3 stated errors and 0.2 %,
    // the error under 0.1 %, and the pilot is enough.
    assert!(
        (e.total_lux() - want).abs() <= 3.0 * e.std_error_lux
            && (e.total_lux() / want - 1.0).abs() < 2e-3,
        "{e:?}"
    );
    assert!(e.std_error_lux <= 1e-3 * want, "{e:?}");
    assert_eq!(e.batches, PointSampling::default().min_batches);
}

/// Ground points under a disc: each within 4 standard errors of the view-factor answer, the
/// errors' RMS in units of the reported standard error between 1/1.5 and 1.5 (honest), and the
/// default target (1 %) about met (the number of batches is planned from the pilot's spread,
/// so the final error scatters around the target: within 1.5 times it).
#[test]
fn points_under_a_disc_have_the_view_factor_answer_within_their_stated_error() {
    let (r, h) = (2.0f32, 1.5f32);
    let mut mesh = plane(16.0, 8);
    add_disc(&mut mesh, r, h);
    mesh.finish("disc").unwrap();
    let scene = BakeScene::new(&mesh, density(2.0)).unwrap();
    let o = BakeOptions {
        sun_samples: 0,
        bounces: 0,
        ..BakeOptions::default()
    };
    let sampling = PointSampling::default();
    let points: Vec<Point> = (0..48)
        .map(|k| {
            let a = 3.5 * k as f32 / 47.0;
            let phi = 2.4 * k as f32;
            up(a * phi.cos(), a * phi.sin())
        })
        .collect();
    let got = sample_points(&scene, &uniform(), &o, &sampling, &points, None);
    let (mut z2, mut far) = (0.0, Vec::new());
    for (p, e) in points.iter().zip(&got) {
        let a = f64::from(p.position.x.hypot(p.position.z));
        let want = PI * f64::from(L) * (1.0 - disc_blocked(a, f64::from(h), f64::from(r)));
        let z = (e.total_lux() - want) / e.std_error_lux;
        z2 += z * z;
        eprintln!(
            "a = {a:.2} m: {:.1} ± {:.1} lux ({} batches) vs {want:.1} (z = {z:+.2})",
            e.total_lux(),
            e.std_error_lux,
            e.batches
        );
        if z.abs() >= 4.0 {
            far.push(format!("a = {a:.2} m: {e:?} vs {want:.1} lux (z = {z:.2})"));
        }
        assert!(
            e.std_error_lux <= 1.5 * sampling.target_rel_error * e.total_lux()
                || e.batches + e.discarded_batches >= sampling.max_batches,
            "{e:?}"
        );
    }
    let rms = (z2 / points.len() as f64).sqrt();
    eprintln!("under the disc: RMS error / stated standard error = {rms:.3}");
    assert!(far.is_empty(), "{far:#?}");
    assert!((1.0 / 1.5..=1.5).contains(&rms), "RMS z {rms}");
}

/// A sun low enough for a wall's penumbra to cross the points, the sky and one bounce (the
/// baked source fixed, so the batches' spread is all the sampling there is): over 16 seeds, the
/// standard deviation of each point's estimates against its mean reported standard error —
/// pooled over the points, the ratio is within a factor 1.5.
#[test]
fn reported_standard_errors_match_the_spread_over_seeds() {
    let mut mesh = plane(16.0, 8);
    let wall = part(&mut mesh, "wall", Role::Receiver, [0.6; 3]);
    quad(
        &mut mesh,
        wall,
        [
            Vec3::new(-8.0, 0.0, 0.0),
            Vec3::new(-8.0, 4.0, 0.0),
            Vec3::new(8.0, 4.0, 0.0),
            Vec3::new(8.0, 0.0, 0.0),
        ],
        Vec3::Z,
    );
    mesh.finish("wall").unwrap();
    let scene = BakeScene::new(&mesh, density(2.0)).unwrap();
    // The sun 30° up behind the wall (towards −z): the wall shades the ground in front of it
    // (+z) out to z ≈ 4 · 0.84 / 0.5 ≈ 6.7 m, with a penumbra of ≈ 8 cm there.
    let sun_dir = Vec3::new(0.2, 0.5, -0.84).normalize();
    let light = SkyLight {
        panorama: Panorama::from_fn(64, |d| {
            let g = 1.0 + 3.0 * d.dot(sun_dir).max(0.0).powi(4);
            [0.6 * L * g, 0.8 * L * g, L * g]
        })
        .unwrap(),
        sun: SunLight::new(sun_dir, 1.0, [1.5e9, 1.5e9, 1.4e9]),
    };
    let o = BakeOptions {
        bounces: 1,
        bounce_samples: 64,
        ..BakeOptions::default()
    };
    let maps = bake(
        &scene,
        &light,
        &BakeOptions {
            bounces: 0,
            sky_samples: 64,
            ..o
        },
    )
    .unwrap();
    // Points in the wall's shadow, across its edge and in the sun.
    let points: Vec<Point> = (0..24)
        .map(|k| up(-2.0 + 0.17 * k as f32, 0.5 + 0.3 * k as f32))
        .collect();
    let sampling = PointSampling {
        min_batches: 8,
        max_batches: 16,
        target_rel_error: 0.0,
    };
    let seeds = 16;
    let runs: Vec<Vec<(f64, f64)>> = (0..seeds)
        .map(|s| {
            let o = BakeOptions {
                seed: 1000 + s as u64,
                ..o
            };
            sample_points(&scene, &light, &o, &sampling, &points, Some(&maps))
                .iter()
                .map(|e| (e.total_lux(), e.std_error_lux))
                .collect()
        })
        .collect();
    let (mut spread2, mut stated2) = (0.0, 0.0);
    for k in 0..points.len() {
        let mean = runs.iter().map(|r| r[k].0).sum::<f64>() / seeds as f64;
        let var = runs.iter().map(|r| (r[k].0 - mean).powi(2)).sum::<f64>() / (seeds - 1) as f64;
        spread2 += var;
        stated2 += runs.iter().map(|r| r[k].1.powi(2)).sum::<f64>() / seeds as f64;
    }
    let ratio = (spread2 / stated2).sqrt();
    eprintln!(
        "spread over {seeds} seeds / stated standard error, pooled over {} points: {ratio:.3}",
        points.len()
    );
    assert!(stated2 > 0.0);
    assert!((1.0 / 1.5..=1.5).contains(&ratio), "ratio {ratio}");
}

/// Mostly blocked sky whose open part holds a bright cap (the awning's case, `sky_guide`): an
/// opaque disc of radius 3 m at 2 m over the points hides the zenith, and a 30× brighter cap of
/// half-angle 8° sits 75° from the zenith on the open side. The answer is analytic:
/// `E = π L (1 − F) + (L_cap − L) π sin²α cos θ` (the disc's view factor as above; a uniform
/// circular source wholly above the horizon and unblocked). Each point, sampled to a tight
/// target so the guided second pilot is used, is within 3 stated standard errors and 1.5 %
/// (the panorama's pixels at the cap's rim) of it; over 12 seeds the spread of each point's
/// estimates matches its stated standard errors within a factor 1.6, pooled.
#[test]
fn a_bright_cap_seen_past_an_occluder_has_the_analytic_answer_and_honest_errors() {
    let (r, h) = (3.0f32, 2.0f32);
    let (l0, l1) = (1000.0f32, 30_000.0f32);
    let (theta, alpha) = (75f64.to_radians(), 8f64.to_radians());
    let s = Vec3::new(theta.sin() as f32, theta.cos() as f32, 0.0);
    let cos_alpha = alpha.cos() as f32;
    let light = SkyLight {
        panorama: Panorama::from_fn(512, |d| {
            if d.dot(s) > cos_alpha {
                [l1; 3]
            } else {
                [l0; 3]
            }
        })
        .unwrap(),
        sun: SunLight::dark(Vec3::Y, 1.0),
    };
    let mut mesh = plane(16.0, 8);
    add_disc(&mut mesh, r, h);
    mesh.finish("disc").unwrap();
    let scene = BakeScene::new(&mesh, density(2.0)).unwrap();
    let sampling = PointSampling {
        target_rel_error: 0.003,
        ..PointSampling::default()
    };
    // Offsets towards the cap (+x), so the disc's near rim is at most 56° from the zenith.
    let offsets = [0.0f32, 1.0, 2.0, 2.5];
    let points: Vec<Point> = offsets.iter().map(|&a| up(a, 0.0)).collect();
    let cap = f64::from(l1 - l0) * PI * alpha.sin().powi(2) * theta.cos();
    let want: Vec<f64> = offsets
        .iter()
        .map(|&a| {
            PI * f64::from(l0) * (1.0 - disc_blocked(f64::from(a), f64::from(h), f64::from(r)))
                + cap
        })
        .collect();
    let runs: Vec<Vec<(f64, f64)>> = (0..12u64)
        .map(|seed| {
            let o = BakeOptions {
                sun_samples: 0,
                sky_samples: 64,
                bounces: 0,
                seed: 1000 + seed,
                ..BakeOptions::default()
            };
            sample_points(&scene, &light, &o, &sampling, &points, None)
                .iter()
                .map(|e| (e.total_lux(), e.std_error_lux))
                .collect()
        })
        .collect();
    let (mut var_ratio, mut far) = (0.0, Vec::new());
    for (k, w) in want.iter().enumerate() {
        let est: Vec<f64> = runs.iter().map(|r| r[k].0).collect();
        let se: Vec<f64> = runs.iter().map(|r| r[k].1).collect();
        let m = est.iter().sum::<f64>() / est.len() as f64;
        let sd = (est.iter().map(|e| (e - m).powi(2)).sum::<f64>() / (est.len() - 1) as f64).sqrt();
        let se_mean = (se.iter().map(|s| s * s).sum::<f64>() / se.len() as f64).sqrt();
        var_ratio += (sd / se_mean).powi(2);
        eprintln!(
            "a = {} m: mean {m:.1} lux vs {w:.1} analytic; spread {sd:.2} vs stated {se_mean:.2}",
            offsets[k]
        );
        for (e, s) in est.iter().zip(&se) {
            if (e - w).abs() > 3.0 * s + 0.015 * w {
                far.push(format!("a = {}: {e:.1} ± {s:.1} vs {w:.1}", offsets[k]));
            }
        }
    }
    let ratio = (var_ratio / want.len() as f64).sqrt();
    eprintln!("bright cap: spread over seeds / stated standard error = {ratio:.3}");
    assert!(far.len() <= 2, "{far:#?}");
    assert!(
        (1.0 / 1.6..=1.6).contains(&ratio),
        "spread / stated {ratio}"
    );
}

/// The awning's sliver (`bake::sky_guide::NEAR_CELLS`): under a wide opaque disc 0.6 m up, a
/// point sees only a band of sky a few degrees above the horizon (E = πL(1 − F), 1 − F ≈ 1 %
/// under the centre), which cosine and brightness rays hit at a few places along its length.
/// At the defaults every point is within 4 stated standard errors of the view-factor answer
/// and its standard error within the 1 % target (`velum illuminance`'s promise) unless it ran
/// to the cap. The open table must not be used here: built from the pilot's few band rays it
/// covered only parts of the band, and three points stopped after 16 batches 14–26 % low
/// with a stated error under 1 % (z = −18 to −45), until `bake::points` checked that each
/// half of the pilot's open light lies in the table the other half builds. The errors' RMS
/// in stated errors is held within 2 (measured 1.39 at the 512-batch cap, 1.60 at 256: the
/// band's rare rays leave the stated error a little short, or the estimate a little low —
/// most points are below the answer).
#[test]
fn a_thin_band_of_sky_under_a_wide_low_disc_meets_the_target_with_honest_errors() {
    let (r, h) = (6.0f32, 0.6f32);
    let mut mesh = plane(16.0, 8);
    add_disc(&mut mesh, r, h);
    mesh.finish("disc").unwrap();
    let scene = BakeScene::new(&mesh, density(2.0)).unwrap();
    let o = BakeOptions {
        sun_samples: 0,
        bounces: 0,
        ..BakeOptions::default()
    };
    let sampling = PointSampling::default();
    let points: Vec<Point> = (0..12)
        .map(|k| {
            let a = 3.0 * k as f32 / 11.0;
            let phi = 2.4 * k as f32;
            up(a * phi.cos(), a * phi.sin())
        })
        .collect();
    let got = sample_points(&scene, &uniform(), &o, &sampling, &points, None);
    let (mut z2, mut bad) = (0.0, Vec::new());
    for (p, e) in points.iter().zip(&got) {
        let a = f64::from(p.position.x.hypot(p.position.z));
        let want = PI * f64::from(L) * (1.0 - disc_blocked(a, f64::from(h), f64::from(r)));
        let z = (e.total_lux() - want) / e.std_error_lux;
        z2 += z * z;
        eprintln!(
            "a = {a:.2} m: {:.2} ± {:.2} lux ({} batches, {} discarded) vs {want:.2} (z = {z:+.2})",
            e.total_lux(),
            e.std_error_lux,
            e.batches,
            e.discarded_batches
        );
        let capped = e.batches + e.discarded_batches >= sampling.max_batches;
        if z.abs() >= 4.0
            || !(e.std_error_lux <= sampling.target_rel_error * e.total_lux() || capped)
        {
            bad.push(format!("a = {a:.2} m: {e:?} vs {want:.2} lux (z = {z:.2})"));
        }
    }
    let rms = (z2 / points.len() as f64).sqrt();
    eprintln!("thin band: RMS error / stated standard error = {rms:.3}");
    assert!(bad.is_empty(), "{bad:#?}");
    assert!((1.0 / 2.0..=2.0).contains(&rms), "RMS z {rms}");
}
