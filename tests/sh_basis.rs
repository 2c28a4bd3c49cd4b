//! The SH basis against independent truth: a 60-digit mpmath reference (tests/data/
//! make_sh_reference.py, from mpmath's complex spherharm, not Velum's recurrence) up to l = 100
//! near both poles, and orthonormality by Gauss–Legendre × uniform-φ quadrature.
#![allow(clippy::needless_range_loop)]

use velum::sh::{ShBasis, index};

#[test]
fn basis_matches_the_mpmath_reference_to_high_bands_and_near_the_poles() {
    let text = include_str!("data/sh_reference_mpmath.csv");
    let basis = ShBasis::new(101).unwrap();
    let mut checked = 0;
    let mut worst_low = 0.0f64;
    let mut worst_high = 0.0f64;
    for line in text.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let d = [
            f[0].parse().unwrap(),
            f[1].parse().unwrap(),
            f[2].parse().unwrap(),
        ];
        let l: usize = f[3].parse().unwrap();
        let m: i64 = f[4].parse().unwrap();
        let want: f64 = f[5].parse().unwrap();
        let got = basis.values(d)[index(l, m)];
        assert!(got.is_finite(), "l={l} m={m}: {got}");
        let scale = ((2 * l + 1) as f64 / (4.0 * std::f64::consts::PI)).sqrt();
        if want.abs() < f64::MIN_POSITIVE {
            // Below the smallest normal double: 0 (or a denormal), never NaN.
            assert!(got.abs() < 1e-300, "l={l} m={m}: {got} should underflow");
        } else if l <= 8 {
            let err = (got - want).abs();
            assert!(
                err <= 1e-13 * want.abs() + 1e-15,
                "l={l} m={m} d={d:?}: {got} vs {want}"
            );
            worst_low = worst_low.max(err);
        } else {
            // Relative 1e-10 where the value is not a near-zero of an oscillating function.
            let rel = (got - want).abs() / want.abs();
            let abs = (got - want).abs() / scale;
            assert!(
                rel < 1e-10 || abs < 1e-13,
                "l={l} m={m} d={d:?}: {got} vs {want} (rel {rel:e})"
            );
            if want.abs() > 1e-3 * scale || want.abs() < 1e-250 {
                worst_high = worst_high.max(rel);
            }
        }
        checked += 1;
    }
    assert!(checked > 400, "{checked}");
    eprintln!(
        "l ≤ 8 worst abs error {worst_low:e}; l = 30..100 worst relative error {worst_high:e}"
    );
}

/// Gauss–Legendre nodes and weights on [−1, 1] by Newton iteration.
fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    (0..n)
        .map(|k| {
            let mut x = (std::f64::consts::PI * (k as f64 + 0.75) / (n as f64 + 0.5)).cos();
            let mut dp = 0.0;
            for _ in 0..100 {
                let (mut p0, mut p1) = (1.0, x);
                for j in 2..=n {
                    let p2 = ((2 * j - 1) as f64 * x * p1 - (j - 1) as f64 * p0) / j as f64;
                    p0 = p1;
                    p1 = p2;
                }
                dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                let dx = p1 / dp;
                x -= dx;
                if dx.abs() < 1e-16 {
                    break;
                }
            }
            (x, 2.0 / ((1.0 - x * x) * dp * dp))
        })
        .collect()
}

#[test]
fn basis_is_orthonormal_by_exact_quadrature() {
    let bands = 9;
    let n = bands * bands;
    let basis = ShBasis::new(bands).unwrap();
    let nodes = gauss_legendre(bands + 1);
    let nphi = 2 * bands + 1;
    let mut gram = vec![0.0; n * n];
    let mut y = vec![0.0; n];
    for &(z, wz) in &nodes {
        let s = (1.0 - z * z).sqrt();
        for k in 0..nphi {
            let phi = std::f64::consts::TAU * (k as f64 + 0.3) / nphi as f64;
            basis.eval([s * phi.cos(), s * phi.sin(), z], &mut y);
            let w = wz * std::f64::consts::TAU / nphi as f64;
            for i in 0..n {
                for j in 0..n {
                    gram[i * n + j] += w * y[i] * y[j];
                }
            }
        }
    }
    for i in 0..n {
        for j in 0..n {
            let want = if i == j { 1.0 } else { 0.0 };
            assert!(
                (gram[i * n + j] - want).abs() < 1e-12,
                "<Y{i}, Y{j}> = {}",
                gram[i * n + j]
            );
        }
    }
}

#[test]
fn basis_follows_design_signs() {
    // docs/ARCHITECTURE.md, "SH basis": Y1 = 0.488603 y, Y2 = 0.488603 z, Y3 = 0.488603 x (no Condon–Shortley phase).
    let b = ShBasis::new(3).unwrap();
    let at = |d| b.values(d);
    assert!((at([0.0, 1.0, 0.0])[1] - 0.488603).abs() < 1e-6);
    assert!((at([0.0, 0.0, 1.0])[2] - 0.488603).abs() < 1e-6);
    assert!((at([1.0, 0.0, 0.0])[3] - 0.488603).abs() < 1e-6);
    assert!((at([0.0, 0.0, 1.0])[0] - 0.282095).abs() < 1e-6);
    assert!((at([0.0, 0.0, 1.0])[6] - 0.630783).abs() < 1e-6);
}
