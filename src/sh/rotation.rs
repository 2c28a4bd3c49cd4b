//! Rotation of SH coefficients of any band count (Ivanic & Ruedenberg 1996, with the 1998
//! errata): band-`l` matrices built by recurrence from band 1, which is the 3×3 rotation itself
//! in the order (y, z, x). `Y(R s) = M Y(s)` band by band, so the coefficients of the rotated
//! map `f(R⁻¹ s)` (a feature at `d` moves to `R d`) are `M c`. A sky turns without re-projecting.

use super::{ShCoefficients, ShError, index};

/// Per-band rotation matrices for a 3×3 rotation.
#[derive(Debug, Clone)]
pub struct ShRotation {
    bands: usize,
    /// Band `l`: (2l+1)² entries, row-major, index `(m + l, n + l)`.
    matrices: Vec<Vec<f64>>,
}

struct Band<'a> {
    l: i64,
    m: &'a [f64],
}

impl Band<'_> {
    fn get(&self, a: i64, b: i64) -> f64 {
        let size = 2 * self.l + 1;
        self.m[((a + self.l) * size + (b + self.l)) as usize]
    }
}

impl ShRotation {
    /// Rotation matrices up to `bands` bands for the row-major rotation matrix `r`
    /// (`r · v` rotates a world vector). `r` must be orthonormal with determinant +1.
    pub fn new(r: [[f64; 3]; 3], bands: usize) -> Result<ShRotation, ShError> {
        if bands == 0 {
            return Err(ShError::BadBands(bands));
        }
        if let Some(v) = r.iter().flatten().find(|v| !v.is_finite()) {
            return Err(ShError::NonFinite {
                what: "a rotation matrix entry",
                value: *v,
            });
        }
        let mut matrices = vec![vec![1.0]];
        if bands > 1 {
            // Order (y, z, x) ↔ m = (−1, 0, 1).
            let perm = [1usize, 2, 0];
            let mut m1 = vec![0.0; 9];
            for i in 0..3 {
                for j in 0..3 {
                    m1[i * 3 + j] = r[perm[i]][perm[j]];
                }
            }
            matrices.push(m1);
        }
        for l in 2..bands as i64 {
            let size = (2 * l + 1) as usize;
            let mut out = vec![0.0; size * size];
            {
                let r1 = Band {
                    l: 1,
                    m: &matrices[1],
                };
                let prev = Band {
                    l: l - 1,
                    m: &matrices[(l - 1) as usize],
                };
                for m in -l..=l {
                    for n in -l..=l {
                        out[((m + l) as usize) * size + (n + l) as usize] =
                            entry(&r1, &prev, l, m, n);
                    }
                }
            }
            matrices.push(out);
        }
        Ok(ShRotation { bands, matrices })
    }

    /// Rotation about the world +Y (up) axis by `angle_rad`, counter-clockwise seen from above
    /// (x → −z): turning a sky's azimuth.
    pub fn about_up(angle_rad: f64, bands: usize) -> Result<ShRotation, ShError> {
        let (s, c) = angle_rad.sin_cos();
        ShRotation::new([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]], bands)
    }

    /// Band count.
    pub fn bands(&self) -> usize {
        self.bands
    }

    /// Matrix entry `M^l_{mn}`.
    pub fn entry(&self, l: usize, m: i64, n: i64) -> f64 {
        let li = l as i64;
        let size = 2 * li + 1;
        self.matrices[l][((m + li) * size + (n + li)) as usize]
    }

    /// Applies the rotation to a vector of `bands²` scalars (in place on a copy).
    pub fn apply_scalar(&self, c: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; c.len()];
        for l in 0..self.bands.min(((c.len() as f64).sqrt()) as usize) {
            let li = l as i64;
            for m in -li..=li {
                let mut s = 0.0;
                for n in -li..=li {
                    s += self.entry(l, m, n) * c[index(l, n)];
                }
                out[index(l, m)] = s;
            }
        }
        out
    }

    /// Coefficients of the rotated map (bands beyond this rotation's are refused).
    pub fn apply(&self, c: &ShCoefficients) -> Result<ShCoefficients, ShError> {
        if c.bands > self.bands {
            return Err(ShError::Length {
                got: c.bands * c.bands,
                expected: self.bands * self.bands,
                bands: self.bands,
            });
        }
        let mut out = c.clone();
        for k in 0..3 {
            let ch: Vec<f64> = c.rgb.iter().map(|v| v[k]).collect();
            let r = self.apply_scalar(&ch);
            for (o, v) in out.rgb.iter_mut().zip(r) {
                o[k] = v;
            }
        }
        Ok(out)
    }
}

fn p(i: i64, a: i64, b: i64, l: i64, r1: &Band, prev: &Band) -> f64 {
    if b == l {
        r1.get(i, 1) * prev.get(a, l - 1) - r1.get(i, -1) * prev.get(a, -l + 1)
    } else if b == -l {
        r1.get(i, 1) * prev.get(a, -l + 1) + r1.get(i, -1) * prev.get(a, l - 1)
    } else {
        r1.get(i, 0) * prev.get(a, b)
    }
}

fn entry(r1: &Band, prev: &Band, l: i64, m: i64, n: i64) -> f64 {
    let d = if m == 0 { 1.0 } else { 0.0 };
    let denom = if n.abs() == l {
        (2 * l * (2 * l - 1)) as f64
    } else {
        ((l + n) * (l - n)) as f64
    };
    let am = m.abs();
    let u = (((l + m) * (l - m)) as f64 / denom).sqrt();
    let v = 0.5 * ((1.0 + d) * ((l + am - 1) * (l + am)) as f64 / denom).sqrt() * (1.0 - 2.0 * d);
    let w = -0.5 * (((l - am - 1) * (l - am)) as f64 / denom).sqrt() * (1.0 - d);
    let mut total = 0.0;
    if u != 0.0 {
        total += u * p(0, m, n, l, r1, prev);
    }
    if v != 0.0 {
        let vv = if m == 0 {
            p(1, 1, n, l, r1, prev) + p(-1, -1, n, l, r1, prev)
        } else if m > 0 {
            let d1: f64 = if m == 1 { 1.0 } else { 0.0 };
            p(1, m - 1, n, l, r1, prev) * (1.0 + d1).sqrt()
                - p(-1, -m + 1, n, l, r1, prev) * (1.0 - d1)
        } else {
            let d1: f64 = if m == -1 { 1.0 } else { 0.0 };
            p(1, m + 1, n, l, r1, prev) * (1.0 - d1)
                + p(-1, -m - 1, n, l, r1, prev) * (1.0 + d1).sqrt()
        };
        total += v * vv;
    }
    if w != 0.0 {
        let ww = if m > 0 {
            p(1, m + 1, n, l, r1, prev) + p(-1, -m - 1, n, l, r1, prev)
        } else {
            p(1, m - 1, n, l, r1, prev) - p(-1, -m + 1, n, l, r1, prev)
        };
        total += w * ww;
    }
    total
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sh::ShBasis;

    fn rot(axis: [f64; 3], angle: f64) -> [[f64; 3]; 3] {
        let n = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
        let (x, y, z) = (axis[0] / n, axis[1] / n, axis[2] / n);
        let (s, c) = angle.sin_cos();
        let t = 1.0 - c;
        [
            [t * x * x + c, t * x * y - s * z, t * x * z + s * y],
            [t * x * y + s * z, t * y * y + c, t * y * z - s * x],
            [t * x * z - s * y, t * y * z + s * x, t * z * z + c],
        ]
    }

    /// Y(R s) = M Y(s) to 1e-12 for every band up to 12.
    #[test]
    fn rotation_reproduces_rotated_basis() {
        let bands = 13;
        let r = rot([0.3, -0.7, 0.5], 1.234);
        let rotation = ShRotation::new(r, bands).unwrap();
        let basis = ShBasis::new(bands).unwrap();
        for s in [[0.2, 0.5, -0.84], [0.9, -0.1, 0.3], [0.0, 0.0, 1.0]] {
            let rs = [
                r[0][0] * s[0] + r[0][1] * s[1] + r[0][2] * s[2],
                r[1][0] * s[0] + r[1][1] * s[1] + r[1][2] * s[2],
                r[2][0] * s[0] + r[2][1] * s[1] + r[2][2] * s[2],
            ];
            let want = basis.values(rs);
            let got = rotation.apply_scalar(&basis.values(s));
            for i in 0..want.len() {
                assert!(
                    (want[i] - got[i]).abs() < 1e-12,
                    "i={i}: {} vs {}",
                    got[i],
                    want[i]
                );
            }
        }
    }
}
