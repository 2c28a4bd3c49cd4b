//! Windowing against ringing: multiply band `l` by a factor that falls to 0 at the cut-off.
//!
//! Hann `(1 + cos(π l / W)) / 2` and Lanczos σ-factors `sinc(l / W)` (Sloan, "Stupid SH Tricks"
//! 2008), zero from `l ≥ W`. The default width is the band count, so the last band is damped but
//! kept. Windows help radiance SH at higher orders; on 9-coefficient irradiance with a sun in the
//! map they make things worse (notes/prt.md §4), which is why the sun is excluded instead.

use serde::{Deserialize, Serialize};

use super::{ShCoefficients, band_of};

/// A band window, recorded with the coefficients it was applied to.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum Window {
    /// No window.
    #[default]
    None,
    /// Hann window of width `width` (bands).
    Hanning { width: f64 },
    /// Lanczos σ-factors of width `width` (bands).
    Lanczos { width: f64 },
}

impl Window {
    /// Factor for band `l`.
    pub fn factor(&self, l: usize) -> f64 {
        let l = l as f64;
        match *self {
            Window::None => 1.0,
            Window::Hanning { width } => {
                if l >= width {
                    0.0
                } else {
                    0.5 * (1.0 + (std::f64::consts::PI * l / width).cos())
                }
            }
            Window::Lanczos { width } => {
                if l == 0.0 {
                    1.0
                } else if l >= width {
                    0.0
                } else {
                    let x = std::f64::consts::PI * l / width;
                    x.sin() / x
                }
            }
        }
    }

    /// Applies the window to `c` (which must not already carry one) and records it.
    pub fn apply(&self, c: &ShCoefficients) -> ShCoefficients {
        let mut out = c.clone();
        for (i, v) in out.rgb.iter_mut().enumerate() {
            let f = self.factor(band_of(i));
            for k in v.iter_mut() {
                *k *= f;
            }
        }
        out.window = *self;
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn windows_start_at_one_and_end_at_zero() {
        for w in [
            Window::Hanning { width: 3.0 },
            Window::Lanczos { width: 3.0 },
        ] {
            assert_eq!(w.factor(0), 1.0);
            assert!(w.factor(1) < 1.0 && w.factor(1) > w.factor(2));
            assert_eq!(w.factor(3), 0.0);
        }
        assert!((Window::Hanning { width: 3.0 }.factor(1) - 0.75).abs() < 1e-15);
        assert_eq!(Window::None.factor(7), 1.0);
    }
}
