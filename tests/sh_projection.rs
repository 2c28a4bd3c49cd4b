//! Projection, reconstruction, rotation, irradiance and exports against independent truth:
//! known closed-form coefficients, direct integration over the panorama, re-projection of a
//! rotated map, and the three.js / Unity evaluation formulas written out independently.
#![allow(clippy::needless_range_loop)]
// Per-coefficient loops read like the formulas they check.

use glam::Vec3;
use std::f64::consts::PI;
use velum::panorama::Panorama;
use velum::sh::export::{evaluate_unity, to_threejs, to_unity};
use velum::sh::irradiance::{cosine_lobe_zonal, irradiance_at};
use velum::sh::project::{CubeFace, cube_direction, project_cube};
use velum::sh::sun::exclude_disc;
use velum::sh::{ShBasis, ShRotation, Window, index, project_panorama};

fn d64(v: Vec3) -> [f64; 3] {
    [f64::from(v.x), f64::from(v.y), f64::from(v.z)]
}

#[test]
fn constant_projects_to_two_root_pi() {
    let p = Panorama::from_fn(256, |_| [1.0, 2.0, 0.5]).unwrap();
    let c = project_panorama(&p, 4).unwrap();
    let want = 2.0 * PI.sqrt();
    for (k, s) in [1.0, 2.0, 0.5].iter().enumerate() {
        assert!((c.rgb[0][k] - want * s).abs() < 1e-9, "{:?}", c.rgb[0]);
    }
    for i in 1..16 {
        assert!(c.rgb[i][0].abs() < 2e-4, "c{i} = {}", c.rgb[i][0]);
    }
}

#[test]
fn clamped_cosine_has_the_known_zonal_coefficients() {
    // max(0, s·z) about the SH polar axis: only m = 0 survives, with the closed-form values.
    let p = Panorama::from_fn(1024, |d| [d.z.max(0.0); 3]).unwrap();
    let c = project_panorama(&p, 9).unwrap();
    for l in 0..9usize {
        for m in -(l as i64)..=l as i64 {
            let want = if m == 0 { cosine_lobe_zonal(l) } else { 0.0 };
            let got = c.rgb[index(l, m)][0];
            assert!((got - want).abs() < 2e-4, "l={l} m={m}: {got} vs {want}");
        }
    }
    // About any other axis n: c_lm = zonal_l √(4π/(2l+1)) Y_lm(n).
    let n = Vec3::new(0.3, 0.8, -0.52).normalize();
    let p = Panorama::from_fn(1024, |d| [d.dot(n).max(0.0); 3]).unwrap();
    let c = project_panorama(&p, 5).unwrap();
    let y = ShBasis::new(5).unwrap().values(d64(n));
    for l in 0..5usize {
        for m in -(l as i64)..=l as i64 {
            let want =
                cosine_lobe_zonal(l) * (4.0 * PI / (2 * l + 1) as f64).sqrt() * y[index(l, m)];
            assert!((c.rgb[index(l, m)][0] - want).abs() < 3e-4, "l={l} m={m}");
        }
    }
}

#[test]
fn delta_projects_to_the_basis_at_its_direction() {
    let mut p = Panorama::black(256).unwrap();
    let (i, j) = (37, 41);
    let omega = p.pixel_solid_angle(j);
    p.pixels_mut()[j * 256 + i] = [(1.0 / omega) as f32; 3];
    let c = project_panorama(&p, 6).unwrap();
    let y = ShBasis::new(6).unwrap().values(d64(p.direction(i, j)));
    for k in 0..36 {
        assert!(
            (c.rgb[k][1] - y[k]).abs() < 1e-5 * (1.0 + y[k].abs()),
            "{k}"
        );
    }
}

#[test]
fn reconstruction_of_a_band_limited_map_is_exact() {
    // A map that is exactly a combination of bands ≤ 3 reconstructs to itself.
    let f = |d: Vec3| {
        1.0 + 0.5 * d.x - 0.25 * d.y * d.z + 0.3 * (3.0 * d.z * d.z - 1.0) + 0.2 * d.x * d.x * d.y
    };
    let p = Panorama::from_fn(512, |d| [f(d); 3]).unwrap();
    let c = project_panorama(&p, 4).unwrap();
    for d in [
        Vec3::new(0.2, 0.9, 0.1),
        Vec3::new(-0.6, -0.2, 0.77),
        Vec3::Z,
    ] {
        let d = d.normalize();
        let got = c.evaluate(d64(d))[0];
        assert!(
            (got - f64::from(f(d))).abs() < 2e-4,
            "{d}: {got} vs {}",
            f(d)
        );
    }
}

#[test]
fn cube_and_equirect_projections_agree() {
    let f = |d: [f64; 3]| {
        let (x, y, z) = (d[0], d[1], d[2]);
        let n = (x * x + y * y + z * z).sqrt();
        ((2.0 * (0.3 * x + 0.8 * y - 0.5 * z) / n).exp()) as f32
    };
    let size = 96;
    let faces: [CubeFace; 6] = std::array::from_fn(|face| CubeFace {
        size,
        pixels: (0..size * size)
            .map(|k| {
                let (i, j) = (k % size, k / size);
                let sc = 2.0 * (i as f64 + 0.5) / size as f64 - 1.0;
                let tc = 2.0 * (j as f64 + 0.5) / size as f64 - 1.0;
                [f(cube_direction(face, sc, tc)); 3]
            })
            .collect(),
    });
    let cube = project_cube(&faces, 4).unwrap();
    let pano = Panorama::from_fn(512, |d| [f(d64(d)); 3]).unwrap();
    let eq = project_panorama(&pano, 4).unwrap();
    for i in 0..16 {
        assert!(
            (cube.rgb[i][0] - eq.rgb[i][0]).abs() < 2e-3 * (1.0 + eq.rgb[0][0].abs()),
            "c{i}: {} vs {}",
            cube.rgb[i][0],
            eq.rgb[i][0]
        );
    }
}

fn rot_y_then_x(a: f64, b: f64) -> [[f64; 3]; 3] {
    let (sa, ca) = a.sin_cos();
    let (sb, cb) = b.sin_cos();
    let ry = [[ca, 0.0, sa], [0.0, 1.0, 0.0], [-sa, 0.0, ca]];
    let rx = [[1.0, 0.0, 0.0], [0.0, cb, -sb], [0.0, sb, cb]];
    let mut r = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            r[i][j] = (0..3).map(|k| rx[i][k] * ry[k][j]).sum();
        }
    }
    r
}

#[test]
fn rotation_matches_reprojection_and_preserves_band_energy() {
    let bands = 6;
    let a = Vec3::new(0.2, 0.7, -0.4).normalize();
    let f = |d: Vec3| {
        [
            (2.0 * d.dot(a)).exp(),
            (1.0 + d.x * d.y).max(0.0),
            d.z.max(0.0),
        ]
    };
    let r = rot_y_then_x(0.9, -0.5);
    let rt = |d: Vec3| {
        // R⁻¹ d = Rᵀ d.
        let v = d64(d);
        Vec3::new(
            (r[0][0] * v[0] + r[1][0] * v[1] + r[2][0] * v[2]) as f32,
            (r[0][1] * v[0] + r[1][1] * v[1] + r[2][1] * v[2]) as f32,
            (r[0][2] * v[0] + r[1][2] * v[1] + r[2][2] * v[2]) as f32,
        )
    };
    let original = project_panorama(&Panorama::from_fn(1024, f).unwrap(), bands).unwrap();
    let turned = project_panorama(&Panorama::from_fn(1024, |d| f(rt(d))).unwrap(), bands).unwrap();
    let rotated = ShRotation::new(r, bands).unwrap().apply(&original).unwrap();
    for i in 0..bands * bands {
        for k in 0..3 {
            assert!(
                (rotated.rgb[i][k] - turned.rgb[i][k]).abs() < 2e-3,
                "c{i}[{k}]: {} vs {}",
                rotated.rgb[i][k],
                turned.rgb[i][k]
            );
        }
    }
    for l in 0..bands {
        let (e0, e1) = (original.band_energy(l), rotated.band_energy(l));
        for k in 0..3 {
            assert!((e0[k] - e1[k]).abs() < 1e-10 * (1.0 + e0[k]), "band {l}");
        }
    }
    // Turning a sky about the up axis: a feature at azimuth 90° (east) goes to 0° (north) for −90°.
    let east = Panorama::from_fn(512, |d| [(8.0 * (d.x - 1.0)).exp(); 3]).unwrap();
    let c = project_panorama(&east, 8).unwrap();
    let turned = ShRotation::about_up(std::f64::consts::FRAC_PI_2, 8)
        .unwrap()
        .apply(&c)
        .unwrap();
    assert!(turned.evaluate([0.0, 0.0, -1.0])[0] > 0.9 * c.evaluate([1.0, 0.0, 0.0])[0]);
}

fn sky(sun: Vec3, with_sun: bool) -> Panorama {
    let cos_r = 0.2666f32.to_radians().cos();
    Panorama::from_fn(1024, move |d| {
        if d.y < 0.0 {
            return [800.0, 700.0, 600.0];
        }
        let mut v = [3000.0 + 6000.0 * (1.0 - d.y), 5000.0 + 3000.0 * d.y, 9000.0];
        let g = d.dot(sun);
        for c in v.iter_mut() {
            *c *= 1.0 + 2.0 * (4.0 * (g - 1.0)).exp();
        }
        if with_sun && g > cos_r {
            v = [1.6e9; 3];
        }
        v
    })
    .unwrap()
}

fn normals(n: usize) -> Vec<Vec3> {
    // Fibonacci sphere.
    (0..n)
        .map(|k| {
            let z = 1.0 - 2.0 * (k as f32 + 0.5) / n as f32;
            let phi = k as f32 * 2.399_963;
            let s = (1.0 - z * z).sqrt();
            Vec3::new(s * phi.cos(), z, s * phi.sin())
        })
        .collect()
}

#[test]
fn nine_coefficient_irradiance_matches_direct_integration_without_the_sun() {
    let sun = Vec3::new(0.4, 0.6, 0.69).normalize();
    let p = sky(sun, false);
    let c = project_panorama(&p, 3).unwrap();
    let mut err = 0.0;
    let mut mean = 0.0;
    for n in normals(64) {
        let e = p.irradiance_on(n)[1];
        let e9 = irradiance_at(&c, d64(n))[1];
        assert!(e9 > 0.0);
        err += (e9 - e).abs();
        mean += e;
    }
    let rel = err / mean;
    eprintln!(
        "smooth sky, 9 coefficients: mean |E9 − E| = {:.2}% of mean E",
        100.0 * rel
    );
    assert!(rel < 0.03, "{rel}");
}

#[test]
fn sun_in_the_sh_fails_and_excluding_it_fixes_irradiance() {
    let sun = Vec3::new(0.4, 0.6, 0.69).normalize();
    let full = sky(sun, true);
    let mut excluded = full.clone();
    let report = exclude_disc(&mut excluded, sun, 0.2666);
    assert!(report.pixels_replaced >= 1);
    let with = project_panorama(&full, 3).unwrap();
    let without = project_panorama(&excluded, 3).unwrap();
    let hann = Window::Hanning { width: 3.0 }.apply(&with);
    // The sun as its own term: its power from the removed pixels, applied as a directional light.
    let sun_power: Vec<f64> = {
        let mut e = 0.0;
        let w = full.width();
        for j in 0..full.height() {
            for i in 0..w {
                let k = j * w + i;
                let diff = f64::from(full.pixels()[k][1] - excluded.pixels()[k][1]);
                e += diff * full.pixel_solid_angle(j);
            }
        }
        vec![e]
    };
    let (mut e_with, mut e_hann, mut e_split, mut mean, mut negative) = (0.0, 0.0, 0.0, 0.0, 0);
    let ns = normals(96);
    for &n in &ns {
        let e = full.irradiance_on(n)[1];
        let a = irradiance_at(&with, d64(n))[1];
        let b = irradiance_at(&hann, d64(n))[1];
        let s = irradiance_at(&without, d64(n))[1] + sun_power[0] * f64::from(n.dot(sun).max(0.0));
        if a < 0.0 {
            negative += 1;
        }
        e_with += (a - e).abs();
        e_hann += (b - e).abs();
        e_split += (s - e).abs();
        mean += e;
    }
    let (rw, rh, rs) = (e_with / mean, e_hann / mean, e_split / mean);
    eprintln!(
        "sunny sky, 9 coefficients: sun inside {:.1}% ({negative}/{} normals negative), Hann {:.1}%, sun excluded + directional {:.2}%",
        100.0 * rw,
        ns.len(),
        100.0 * rh,
        100.0 * rs
    );
    assert!(rw > 0.05, "the sun inside 9 coefficients should fail: {rw}");
    assert!(rh > rw, "Hann should not cure it");
    assert!(rs < 0.03, "{rs}");
}

#[test]
fn exports_read_back_in_each_library_convention() {
    let n = Vec3::new(0.5, 0.6, -0.62).normalize();
    let p = Panorama::from_fn(512, |d| {
        [1.0 + d.dot(n).max(0.0) * 3.0, 2.0 + d.y, 0.5 + 0.4 * d.x]
    })
    .unwrap();
    let c = project_panorama(&p, 3).unwrap();
    // three.js SphericalHarmonics3.getAt(normal) with its own constants, from the 27-float array.
    let sh = to_threejs(&c).unwrap();
    let three_get_at = |d: Vec3| {
        let (x, y, z) = (f64::from(d.x), f64::from(d.y), f64::from(d.z));
        let basis = [
            0.282095,
            0.488603 * y,
            0.488603 * z,
            0.488603 * x,
            1.092548 * x * y,
            1.092548 * y * z,
            0.315392 * (3.0 * z * z - 1.0),
            1.092548 * x * z,
            0.546274 * (x * x - y * y),
        ];
        let mut out = [0.0; 3];
        for i in 0..9 {
            for k in 0..3 {
                out[k] += sh[3 * i + k] * basis[i];
            }
        }
        out
    };
    // Unity: E/π at the mirrored (x → −x) direction.
    let unity = to_unity(&c).unwrap();
    for d in normals(20) {
        let ours = c.evaluate(d64(d));
        let three = three_get_at(d);
        let e = irradiance_at(&c, d64(d));
        let u = evaluate_unity(&unity, [-f64::from(d.x), f64::from(d.y), f64::from(d.z)]);
        for k in 0..3 {
            assert!((ours[k] - three[k]).abs() < 1e-5 * (1.0 + ours[k].abs()));
            assert!(
                (u[k] - e[k] / PI).abs() < 1e-5 * (1.0 + e[k].abs()),
                "{u:?} vs {:?}",
                e
            );
        }
    }
    // Unity's AddAmbientLight convention: a uniform radiance c evaluates to c.
    let amb = project_panorama(&Panorama::from_fn(256, |_| [0.7; 3]).unwrap(), 3).unwrap();
    let u = evaluate_unity(&to_unity(&amb).unwrap(), [0.0, 1.0, 0.0]);
    assert!((u[0] - 0.7).abs() < 1e-4, "{u:?}");
    assert!(to_unity(&project_panorama(&p, 2).unwrap()).is_err());
}
