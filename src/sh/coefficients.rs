//! An RGB SH coefficient vector with its band count and the window applied to it.

use serde::{Deserialize, Serialize};

use super::{ShBasis, ShError, Window, band_of, coefficient_count};

/// RGB radiance (or, after [`crate::sh::irradiance`], irradiance) coefficients in Velum's order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShCoefficients {
    /// Band count (coefficients = bands²).
    pub bands: usize,
    /// The window that was applied (none after projection).
    pub window: Window,
    /// `[r, g, b]` per coefficient, index `l(l+1)+m`.
    pub rgb: Vec<[f64; 3]>,
}

impl ShCoefficients {
    /// All-zero coefficients.
    pub fn zero(bands: usize) -> Result<ShCoefficients, ShError> {
        if bands == 0 {
            return Err(ShError::BadBands(bands));
        }
        Ok(ShCoefficients {
            bands,
            window: Window::None,
            rgb: vec![[0.0; 3]; coefficient_count(bands)],
        })
    }

    /// Wraps a coefficient vector, checking its length and values.
    pub fn from_rgb(bands: usize, rgb: Vec<[f64; 3]>) -> Result<ShCoefficients, ShError> {
        if bands == 0 {
            return Err(ShError::BadBands(bands));
        }
        if rgb.len() != coefficient_count(bands) {
            return Err(ShError::Length {
                got: rgb.len(),
                expected: coefficient_count(bands),
                bands,
            });
        }
        if let Some(v) = rgb.iter().flatten().find(|v| !v.is_finite()) {
            return Err(ShError::NonFinite {
                what: "an SH coefficient",
                value: *v,
            });
        }
        Ok(ShCoefficients {
            bands,
            window: Window::None,
            rgb,
        })
    }

    /// Reconstructed value in direction `d`: Σ_i c_i Y_i(d).
    pub fn evaluate(&self, d: [f64; 3]) -> [f64; 3] {
        let y = ShBasis::new(self.bands).expect("bands ≥ 1").values(d);
        self.dot(&y)
    }

    /// Σ_i c_i y_i for precomputed basis values (or a transfer vector) `y`.
    pub fn dot(&self, y: &[f64]) -> [f64; 3] {
        let mut out = [0.0; 3];
        for (c, v) in self.rgb.iter().zip(y) {
            for k in 0..3 {
                out[k] += c[k] * v;
            }
        }
        out
    }

    /// Energy Σ_m c_lm² of band `l`, per channel (invariant under rotation).
    pub fn band_energy(&self, l: usize) -> [f64; 3] {
        let mut e = [0.0; 3];
        for (i, c) in self.rgb.iter().enumerate() {
            if band_of(i) == l {
                for k in 0..3 {
                    e[k] += c[k] * c[k];
                }
            }
        }
        e
    }

    /// The first `bands` bands (fewer coefficients).
    pub fn truncated(&self, bands: usize) -> ShCoefficients {
        let bands = bands.clamp(1, self.bands);
        ShCoefficients {
            bands,
            window: self.window,
            rgb: self.rgb[..coefficient_count(bands)].to_vec(),
        }
    }
}
