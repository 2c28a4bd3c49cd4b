//! Limb darkening in the baker's sun samples: the weights sum to the sample count (an open disc
//! delivers exactly its mean radiance's irradiance, with or without darkening), and the
//! penumbra behind a straight edge follows the limb-darkened disc's visible fraction — steeper
//! in the middle than the uniform disc's circular segment, by up to 1.8 % of the full sun at
//! a quarter of the way in — not the uniform one.

use glam::Vec3;
use velum::bake::irradiance::{limb_weights, sun_irradiance};
use velum::bake::{AtlasOptions, BakeScene};
use velum::scene::Role;
use velum::scene::generate::plane;
use velum::scene::theatre::shapes::{part, quad};
use velum::sky::SunLight;
use velum::sky::sunlight::LimbDarkening;

/// Visible fraction of the unit disc left of the chord at `s` (radii), radiance `1 − u(1 − μ)`.
fn limb_fraction(s: f64, u: f64) -> f64 {
    let column = |x: f64| {
        let h = (1.0 - x * x).max(0.0).sqrt();
        let n = 400;
        (0..n)
            .map(|j| {
                let y = h * (-1.0 + (j as f64 + 0.5) * 2.0 / n as f64);
                let mu = (1.0 - x * x - y * y).max(0.0).sqrt();
                (1.0 - u * (1.0 - mu)) * 2.0 * h / n as f64
            })
            .sum::<f64>()
    };
    let n = 4000;
    let (mut part_sum, mut total) = (0.0, 0.0);
    for i in 0..n {
        let x = -1.0 + (i as f64 + 0.5) * 2.0 / n as f64;
        let c = column(x);
        total += c;
        if x < s {
            part_sum += c;
        }
    }
    part_sum / total
}

fn uniform_fraction(s: f64) -> f64 {
    let s = s.clamp(-1.0, 1.0);
    ((-s).acos() + s * (1.0 - s * s).sqrt()) / std::f64::consts::PI
}

#[test]
fn limb_weights_sum_to_the_sample_count_and_fall_toward_the_limb() {
    let sun = SunLight::new(Vec3::new(0.3, 0.8, -0.2).normalize(), 1.0, [1e9; 3]);
    for n in [8usize, 64, 256] {
        let mut w = vec![0.0f32; n];
        limb_weights(&sun, 3, 11, &mut w);
        let sum: f32 = w.iter().sum();
        assert!((sum / n as f32 - 1.0).abs() < 1e-5, "n={n}: {sum}");
        let (lo, hi) = w
            .iter()
            .fold((f32::MAX, 0.0f32), |a, &x| (a.0.min(x), a.1.max(x)));
        // Centre 1/(1 − u/3) ≈ 1.23, limb (1 − u)/(1 − u/3) ≈ 0.54 of the mean.
        assert!(hi > 1.1 && lo < 0.8, "n={n}: {lo}..{hi}");
    }
    // An open disc (8 samples: no probe, every sample summed) gives the same irradiance with
    // and without darkening.
    let mesh = plane(4.0, 2);
    let scene = BakeScene::new(
        &mesh,
        AtlasOptions {
            texels_per_m: 1.0,
            ..AtlasOptions::default()
        },
    )
    .unwrap();
    let flat = SunLight {
        limb: LimbDarkening { u: 0.0 },
        ..sun
    };
    let o = Vec3::new(0.2, 1e-3, 0.1);
    for (n, seed) in [(8usize, 1u64), (64, 2), (24, 3)] {
        let dark = sun_irradiance(scene.caster.as_ref(), o, Vec3::Y, &sun, n, seed, 5)[0];
        let even = sun_irradiance(scene.caster.as_ref(), o, Vec3::Y, &flat, n, seed, 5)[0];
        let analytic = (1e9 * sun.solid_angle_sr * f64::from(sun.direction.y)) as f32;
        assert!((dark / even - 1.0).abs() < 1e-4, "n={n}: {dark} vs {even}");
        assert!(
            (dark / analytic - 1.0).abs() < 1e-4,
            "n={n}: {dark} vs {analytic}"
        );
    }
}

#[test]
fn penumbra_follows_the_limb_darkened_disc() {
    let mut mesh = plane(4.0, 2);
    let lid = part(&mut mesh, "lid", Role::Occluder, [0.3; 3]);
    let h = 20.0;
    quad(
        &mut mesh,
        lid,
        [
            Vec3::new(-50.0, h, -50.0),
            Vec3::new(0.0, h, -50.0),
            Vec3::new(0.0, h, 50.0),
            Vec3::new(-50.0, h, 50.0),
        ],
        -Vec3::Y,
    );
    mesh.finish("edge").unwrap();
    let scene = BakeScene::new(
        &mesh,
        AtlasOptions {
            texels_per_m: 1.0,
            ..AtlasOptions::default()
        },
    )
    .unwrap();
    let sun = SunLight::new(Vec3::Y, 1.0, [1.0; 3]);
    assert_eq!(sun.limb.u, 0.56);
    let tan_r = sun.angular_radius_rad.tan();
    let e = |s: f64, k: u64| {
        let x = (s * tan_r * h as f64) as f32;
        let o = Vec3::new(x, 1e-3, 0.3);
        f64::from(sun_irradiance(scene.caster.as_ref(), o, Vec3::Y, &sun, 4096, 7, k)[0])
    };
    let open = e(1.5, 999);
    let (mut worst_limb, mut worst_uniform) = (0.0f64, 0.0f64);
    for k in 0..=24 {
        let s = -1.2 + 2.4 * k as f64 / 24.0;
        let f = e(s, k) / open;
        worst_limb = worst_limb.max((f - limb_fraction(s, 0.56)).abs());
        worst_uniform = worst_uniform.max((f - uniform_fraction(s)).abs());
    }
    eprintln!(
        "penumbra at 4096 samples: vs limb-darkened {worst_limb:.4}, vs uniform {worst_uniform:.4}"
    );
    assert!(
        worst_limb < 0.006,
        "limb-darkened profile off by {worst_limb}"
    );
    assert!(
        worst_uniform > 0.012,
        "profile indistinguishable from the uniform disc"
    );
}
