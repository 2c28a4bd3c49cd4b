//! Stable evaluation of the real SH basis at any band count.
//!
//! Normalised associated Legendre recurrence (Green 2003, with the normalisation folded into
//! the recurrence so no factorial appears): with `Q_l^m = P̄_l^m / sin^m θ`,
//! `Q_m^m = √((2m+1)/(2m)) Q_{m−1}^{m−1}`, `Q_{m+1}^m = √(2m+3) z Q_m^m`,
//! `Q_l^m = a_lm (z Q_{l−1}^m − b_lm Q_{l−2}^m)`. The azimuthal factor `sin^m θ · (cos mφ, sin mφ)`
//! is `Re/Im (x + iy)^m`, built by complex multiplication: no `atan2`, no `√(1−z²)`, so the poles
//! are exact and values that underflow come out as 0, never NaN. Fast closed forms for
//! bands ≤ 3 agree with the recurrence (tested).

use super::{ShError, coefficient_count, index};

/// Precomputed recurrence factors for `bands` bands.
#[derive(Debug, Clone)]
pub struct ShBasis {
    bands: usize,
    /// `a_lm`, `b_lm` for l ≥ m+2, indexed by `index(l, m)`.
    a: Vec<f64>,
    b: Vec<f64>,
    /// `√((2m+1)/(2m))` for m ≥ 1 (index m).
    diag: Vec<f64>,
}

impl ShBasis {
    /// Factors for `bands` ≥ 1 bands.
    pub fn new(bands: usize) -> Result<ShBasis, ShError> {
        if bands == 0 {
            return Err(ShError::BadBands(bands));
        }
        let n = coefficient_count(bands);
        let mut a = vec![0.0; n];
        let mut b = vec![0.0; n];
        for l in 2..bands {
            for m in 0..=(l - 2) {
                let (lf, mf) = (l as f64, m as f64);
                a[index(l, m as i64)] = ((4.0 * lf * lf - 1.0) / (lf * lf - mf * mf)).sqrt();
                b[index(l, m as i64)] = (((lf - 1.0) * (lf - 1.0) - mf * mf)
                    / (4.0 * (lf - 1.0) * (lf - 1.0) - 1.0))
                    .sqrt();
            }
        }
        let diag = (0..bands)
            .map(|m| {
                if m == 0 {
                    1.0
                } else {
                    ((2 * m + 1) as f64 / (2 * m) as f64).sqrt()
                }
            })
            .collect();
        Ok(ShBasis { bands, a, b, diag })
    }

    /// Band count.
    pub fn bands(&self) -> usize {
        self.bands
    }

    /// Writes `Y_i(d)` for every `i < bands²` into `out` (`d` need not be unit length; a zero
    /// vector is taken as +z).
    pub fn eval(&self, d: [f64; 3], out: &mut [f64]) {
        let n = coefficient_count(self.bands);
        assert!(out.len() >= n, "output slice shorter than bands²");
        let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        let (x, y, z) = if len > 0.0 && len.is_finite() {
            (d[0] / len, d[1] / len, d[2] / len)
        } else {
            (0.0, 0.0, 1.0)
        };
        if self.bands <= 3 {
            closed_form(self.bands, x, y, z, out);
            return;
        }
        const Q00: f64 = 0.282_094_791_773_878_14; // 1/√(4π)
        let sqrt2 = std::f64::consts::SQRT_2;
        // (x + iy)^m, built up as m grows.
        let (mut re, mut im) = (1.0f64, 0.0f64);
        let mut qmm = Q00;
        for m in 0..self.bands {
            if m > 0 {
                qmm *= self.diag[m];
                let r = re * x - im * y;
                im = re * y + im * x;
                re = r;
            }
            let (cm, sm) = if m == 0 {
                (1.0, 0.0)
            } else {
                (sqrt2 * re, sqrt2 * im)
            };
            let mut put = |l: usize, q: f64| {
                if m == 0 {
                    out[index(l, 0)] = q;
                } else {
                    out[index(l, m as i64)] = q * cm;
                    out[index(l, -(m as i64))] = q * sm;
                }
            };
            put(m, qmm);
            if m + 1 < self.bands {
                let mut q_lm2 = qmm;
                let mut q_lm1 = ((2 * m + 3) as f64).sqrt() * z * qmm;
                put(m + 1, q_lm1);
                for l in (m + 2)..self.bands {
                    let i = index(l, m as i64);
                    let q = self.a[i] * (z * q_lm1 - self.b[i] * q_lm2);
                    put(l, q);
                    q_lm2 = q_lm1;
                    q_lm1 = q;
                }
            }
        }
    }

    /// `Y_i(d)` for every `i` as a new vector.
    pub fn values(&self, d: [f64; 3]) -> Vec<f64> {
        let mut out = vec![0.0; coefficient_count(self.bands)];
        self.eval(d, &mut out);
        out
    }
}

/// The closed-form polynomials for bands ≤ 3 (unit `(x, y, z)`), three.js' order and signs.
fn closed_form(bands: usize, x: f64, y: f64, z: f64, out: &mut [f64]) {
    out[0] = 0.282_094_791_773_878_14;
    if bands < 2 {
        return;
    }
    const C1: f64 = 0.488_602_511_902_919_9; // √(3/4π)
    out[1] = C1 * y;
    out[2] = C1 * z;
    out[3] = C1 * x;
    if bands < 3 {
        return;
    }
    const C2: f64 = 1.092_548_430_592_079_1; // √(15/4π)
    const C20: f64 = 0.315_391_565_252_520_05; // √(5/16π)
    const C22: f64 = 0.546_274_215_296_039_6; // √(15/16π)
    out[4] = C2 * x * y;
    out[5] = C2 * y * z;
    out[6] = C20 * (3.0 * z * z - 1.0);
    out[7] = C2 * x * z;
    out[8] = C22 * (x * x - y * y);
}

/// `Y_i(d)` for `bands` bands (convenience; build an [`ShBasis`] once for many directions).
pub fn eval_basis(bands: usize, d: [f64; 3]) -> Result<Vec<f64>, ShError> {
    Ok(ShBasis::new(bands)?.values(d))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The recurrence (forced) and the closed forms agree.
    #[test]
    fn closed_form_matches_recurrence() {
        let basis = ShBasis::new(5).unwrap();
        for d in [
            [0.3, -0.5, 0.81],
            [1.0, 0.0, 0.0],
            [0.0, 0.0, -1.0],
            [-0.2, 0.9, 0.1],
        ] {
            let full = basis.values(d);
            let mut small = vec![0.0; 9];
            let len = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
            let len = len.sqrt();
            closed_form(3, d[0] / len, d[1] / len, d[2] / len, &mut small);
            for i in 0..9 {
                assert!(
                    (full[i] - small[i]).abs() < 1e-15,
                    "{i}: {} vs {}",
                    full[i],
                    small[i]
                );
            }
        }
    }

    /// Addition theorem: Σ_m Y_lm² = (2l+1)/4π, a convention-free check.
    #[test]
    fn addition_theorem_holds_to_high_bands() {
        let basis = ShBasis::new(101).unwrap();
        for d in [[0.3, -0.5, 0.81], [1e-7, 0.0, 1.0], [0.6, 0.8, 0.0]] {
            let v = basis.values(d);
            for l in [0usize, 1, 7, 50, 100] {
                let s: f64 = (-(l as i64)..=l as i64)
                    .map(|m| v[index(l, m)].powi(2))
                    .sum();
                let want = (2 * l + 1) as f64 / (4.0 * std::f64::consts::PI);
                assert!((s / want - 1.0).abs() < 1e-11, "l={l}: {s} vs {want}");
            }
        }
    }

    #[test]
    fn poles_give_zero_not_nan() {
        let basis = ShBasis::new(101).unwrap();
        let t: f64 = 1e-6;
        let v = basis.values([t.sin(), 0.0, t.cos()]);
        assert!(v.iter().all(|x| x.is_finite()));
        assert_eq!(v[index(100, 100)], 0.0);
        assert!(ShBasis::new(0).is_err());
        let z = basis.values([0.0, 0.0, 0.0]);
        assert!(z.iter().all(|x| x.is_finite()));
    }
}
