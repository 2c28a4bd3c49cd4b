//! Projection onto the SH basis: `c_i = ∫ L(s) Y_i(s) ds`, summed over pixels with their exact
//! solid angles (equirect rows from [`Panorama::pixel_solid_angle`]; cube texels from the
//! closed-form area element `atan(xy / √(x²+y²+1))`), accumulated in f64, rows in parallel.
//! Also the reverse: reconstruction of a panorama from coefficients.

use rayon::prelude::*;

use super::{ShBasis, ShCoefficients, ShError, coefficient_count};
use crate::panorama::Panorama;

/// Projects an equirect panorama onto `bands` bands.
pub fn project_panorama(p: &Panorama, bands: usize) -> Result<ShCoefficients, ShError> {
    let basis = ShBasis::new(bands)?;
    let (w, h) = (p.width(), p.height());
    let n = coefficient_count(bands);
    // Column azimuths once: sin A, cos A.
    let cols: Vec<(f64, f64)> = (0..w)
        .map(|i| (std::f64::consts::TAU * (i as f64 + 0.5) / w as f64).sin_cos())
        .collect();
    let rows: Vec<Vec<[f64; 3]>> = (0..h)
        .into_par_iter()
        .map(|j| {
            let elevation =
                std::f64::consts::FRAC_PI_2 - std::f64::consts::PI * (j as f64 + 0.5) / h as f64;
            let (sh, ch) = elevation.sin_cos();
            let row = &p.pixels()[j * w..(j + 1) * w];
            let mut acc = vec![[0.0f64; 3]; n];
            if bands <= 3 {
                project_row_fast(bands, row, &cols, sh, ch, &mut acc);
            } else {
                let mut y = vec![0.0; n];
                for (px, &(sa, ca)) in row.iter().zip(&cols) {
                    basis.eval([ch * sa, sh, -ch * ca], &mut y);
                    for (a, yi) in acc.iter_mut().zip(&y) {
                        for c in 0..3 {
                            a[c] += f64::from(px[c]) * yi;
                        }
                    }
                }
            }
            let omega = p.pixel_solid_angle(j);
            for a in acc.iter_mut() {
                for c in a.iter_mut() {
                    *c *= omega;
                }
            }
            acc
        })
        .collect();
    let mut rgb = vec![[0.0f64; 3]; n];
    for r in rows {
        for (o, a) in rgb.iter_mut().zip(r) {
            for c in 0..3 {
                o[c] += a[c];
            }
        }
    }
    ShCoefficients::from_rgb(bands, rgb)
}

/// One row, bands ≤ 3, closed-form basis (the hot path of `velum sh project`).
fn project_row_fast(
    bands: usize,
    row: &[[f32; 3]],
    cols: &[(f64, f64)],
    sh: f64,
    ch: f64,
    acc: &mut [[f64; 3]],
) {
    let mut y = [0.0f64; 9];
    let mut sums = [[0.0f64; 3]; 9];
    let n = bands * bands;
    for (px, &(sa, ca)) in row.iter().zip(cols) {
        let (x, yy, z) = (ch * sa, sh, -ch * ca);
        y[0] = 0.282_094_791_773_878_14;
        y[1] = 0.488_602_511_902_919_9 * yy;
        y[2] = 0.488_602_511_902_919_9 * z;
        y[3] = 0.488_602_511_902_919_9 * x;
        y[4] = 1.092_548_430_592_079_1 * x * yy;
        y[5] = 1.092_548_430_592_079_1 * yy * z;
        y[6] = 0.315_391_565_252_520_05 * (3.0 * z * z - 1.0);
        y[7] = 1.092_548_430_592_079_1 * x * z;
        y[8] = 0.546_274_215_296_039_6 * (x * x - yy * yy);
        let l = [f64::from(px[0]), f64::from(px[1]), f64::from(px[2])];
        for i in 0..n {
            sums[i][0] += l[0] * y[i];
            sums[i][1] += l[1] * y[i];
            sums[i][2] += l[2] * y[i];
        }
    }
    acc[..n].copy_from_slice(&sums[..n]);
}

/// A square cube-map face of linear RGB, row-major from the top.
#[derive(Debug, Clone)]
pub struct CubeFace {
    /// Edge length in texels.
    pub size: usize,
    /// `size²` texels.
    pub pixels: Vec<[f32; 3]>,
}

/// Direction of face `face` (order +X, −X, +Y, −Y, +Z, −Z; OpenGL cube-map orientation) at
/// face coordinates `(sc, tc)` in [−1, 1] (sc to the right, tc downwards).
pub fn cube_direction(face: usize, sc: f64, tc: f64) -> [f64; 3] {
    match face {
        0 => [1.0, -tc, -sc],
        1 => [-1.0, -tc, sc],
        2 => [sc, 1.0, tc],
        3 => [sc, -1.0, -tc],
        4 => [sc, -tc, 1.0],
        _ => [-sc, -tc, -1.0],
    }
}

/// Exact solid angle of the face rectangle [x0, x1] × [y0, y1] (face plane at distance 1).
pub fn cube_texel_solid_angle(x0: f64, y0: f64, x1: f64, y1: f64) -> f64 {
    let f = |x: f64, y: f64| (x * y / (x * x + y * y + 1.0).sqrt()).atan();
    f(x1, y1) - f(x0, y1) - f(x1, y0) + f(x0, y0)
}

/// Projects six cube faces (+X, −X, +Y, −Y, +Z, −Z; see [`cube_direction`]) onto `bands` bands.
pub fn project_cube(faces: &[CubeFace; 6], bands: usize) -> Result<ShCoefficients, ShError> {
    let basis = ShBasis::new(bands)?;
    let size = faces[0].size;
    for (k, f) in faces.iter().enumerate() {
        if f.size != size || f.pixels.len() != size * size || size == 0 {
            return Err(ShError::CubeFace {
                face: k,
                width: f.size,
                height: f.pixels.len() / f.size.max(1),
                expected: size,
            });
        }
    }
    let n = coefficient_count(bands);
    let parts: Vec<Vec<[f64; 3]>> = (0..6 * size)
        .into_par_iter()
        .map(|fj| {
            let (face, j) = (fj / size, fj % size);
            let edge = |k: usize| 2.0 * k as f64 / size as f64 - 1.0;
            let mut acc = vec![[0.0f64; 3]; n];
            let mut y = vec![0.0; n];
            for i in 0..size {
                let omega = cube_texel_solid_angle(edge(i), edge(j), edge(i + 1), edge(j + 1));
                let sc = 0.5 * (edge(i) + edge(i + 1));
                let tc = 0.5 * (edge(j) + edge(j + 1));
                basis.eval(cube_direction(face, sc, tc), &mut y);
                let px = faces[face].pixels[j * size + i];
                for (a, yi) in acc.iter_mut().zip(&y) {
                    for c in 0..3 {
                        a[c] += f64::from(px[c]) * yi * omega;
                    }
                }
            }
            acc
        })
        .collect();
    let mut rgb = vec![[0.0f64; 3]; n];
    for r in parts {
        for (o, a) in rgb.iter_mut().zip(r) {
            for c in 0..3 {
                o[c] += a[c];
            }
        }
    }
    ShCoefficients::from_rgb(bands, rgb)
}

/// Reconstructs a `width`-wide panorama from coefficients (for previews and checks).
pub fn reconstruct_panorama(c: &ShCoefficients, width: usize) -> Option<Panorama> {
    let basis = ShBasis::new(c.bands).ok()?;
    Panorama::from_fn(width, |d| {
        let y = basis.values([f64::from(d.x), f64::from(d.y), f64::from(d.z)]);
        let v = c.dot(&y);
        [v[0] as f32, v[1] as f32, v[2] as f32]
    })
    .ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cube_faces_cover_the_sphere() {
        let n = 16;
        let mut total = 0.0;
        for j in 0..n {
            for i in 0..n {
                let e = |k: usize| 2.0 * k as f64 / n as f64 - 1.0;
                total += cube_texel_solid_angle(e(i), e(j), e(i + 1), e(j + 1));
            }
        }
        assert!((6.0 * total - 4.0 * std::f64::consts::PI).abs() < 1e-12);
    }
}
