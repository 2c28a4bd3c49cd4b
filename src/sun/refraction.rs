//! Atmospheric refraction: geometric → apparent elevation.
//!
//! Three models, because users want three different things:
//! - [`Refraction::None`]: geometric positions.
//! - [`Refraction::Spa`]: exactly SPA's rule (Reda & Andreas eq. 42, Sæmundsson/Bennett form,
//!   scaled by pressure/1010 hPa and 283 K/(273 K + T)), applied only while the geometric
//!   elevation is above −0.83337°. Pressure 0 means no refraction. Use it to compare with SPA.
//! - [`Refraction::Continuous`]: the same formula above the cut-off, then tapered smoothly to zero
//!   over [`TAPER_DEG`] below it. SPA's rule makes the apparent sun jump by ~0.6° within one second
//!   as it crosses −0.83337° — visible in a time-lapse; this model has no jump, keeps the apparent
//!   elevation increasing with the geometric one, and is what the renderer uses.

use serde::{Deserialize, Serialize};

use crate::site::Site;

/// SPA's refraction cut-off, geometric elevation in degrees.
pub const SPA_CUTOFF_DEG: f64 = -0.83337;
/// Width of the continuous model's taper below the cut-off, degrees.
pub const TAPER_DEG: f64 = 4.0;
/// Standard air (pressure 1013.25 hPa, temperature 12 °C): ground constants of [`crate::site`].
pub use crate::site::{STANDARD_PRESSURE_HPA, STANDARD_TEMPERATURE_C};

/// How apparent positions are derived from geometric ones.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "lowercase")]
pub enum Refraction {
    /// Geometric positions (no atmosphere).
    None,
    /// SPA's own rule, with its cut-off at −0.83337°.
    Spa {
        pressure_hpa: f64,
        temperature_c: f64,
    },
    /// SPA's formula above the cut-off, smoothly tapered to zero below it.
    Continuous {
        pressure_hpa: f64,
        temperature_c: f64,
    },
}

impl Default for Refraction {
    fn default() -> Self {
        Refraction::Spa {
            pressure_hpa: STANDARD_PRESSURE_HPA,
            temperature_c: STANDARD_TEMPERATURE_C,
        }
    }
}

/// SPA's refraction correction in degrees for a geometric elevation, without any cut-off.
///
/// Finite for elevations above −5.11° (where the formula's pole lies); callers stay above
/// `SPA_CUTOFF_DEG - TAPER_DEG`.
pub fn spa_correction_deg(elevation_deg: f64, pressure_hpa: f64, temperature_c: f64) -> f64 {
    let phase = (elevation_deg + 10.3 / (elevation_deg + 5.11)).to_radians();
    (pressure_hpa / 1010.0) * (283.0 / (273.0 + temperature_c)) * 1.02 / (60.0 * phase.tan())
}

impl Refraction {
    /// SPA's rule with `site`'s air ([`Site::pressure_hpa`], [`Site::temperature_c`]).
    pub fn spa_at(site: &Site) -> Refraction {
        Refraction::Spa {
            pressure_hpa: site.pressure_hpa(),
            temperature_c: site.temperature_c(),
        }
    }
}

impl Refraction {
    /// The refraction correction (apparent − geometric elevation) in degrees.
    pub fn correction_deg(&self, geometric_elevation_deg: f64) -> f64 {
        match *self {
            Refraction::None => 0.0,
            Refraction::Spa {
                pressure_hpa,
                temperature_c,
            } => {
                if pressure_hpa <= 0.0 || geometric_elevation_deg <= SPA_CUTOFF_DEG {
                    0.0
                } else {
                    spa_correction_deg(geometric_elevation_deg, pressure_hpa, temperature_c)
                }
            }
            Refraction::Continuous {
                pressure_hpa,
                temperature_c,
            } => {
                if pressure_hpa <= 0.0 {
                    return 0.0;
                }
                if geometric_elevation_deg >= SPA_CUTOFF_DEG {
                    return spa_correction_deg(
                        geometric_elevation_deg,
                        pressure_hpa,
                        temperature_c,
                    );
                }
                let depth = (SPA_CUTOFF_DEG - geometric_elevation_deg) / TAPER_DEG;
                if depth >= 1.0 {
                    return 0.0;
                }
                // Hold the cut-off value and fade it with a smoothstep: continuous, and flat
                // enough that apparent elevation stays monotonic in the geometric one.
                let at_cutoff = spa_correction_deg(SPA_CUTOFF_DEG, pressure_hpa, temperature_c);
                let s = 1.0 - depth;
                at_cutoff * s * s * (3.0 - 2.0 * s)
            }
        }
    }

    /// Apparent elevation in degrees, never above 90°.
    pub fn apparent_elevation_deg(&self, geometric_elevation_deg: f64) -> f64 {
        (geometric_elevation_deg + self.correction_deg(geometric_elevation_deg)).min(90.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const CONT: Refraction = Refraction::Continuous {
        pressure_hpa: 1013.25,
        temperature_c: 10.0,
    };
    const SPA: Refraction = Refraction::Spa {
        pressure_hpa: 1013.25,
        temperature_c: 10.0,
    };

    #[test]
    fn horizon_refraction_is_about_half_a_degree() {
        // Bennett/Sæmundsson: ~34′ at the horizon at 1010 hPa, 10 °C.
        let r = SPA.correction_deg(0.0);
        assert!((r - 0.48).abs() < 0.03, "{r}");
        assert!(SPA.correction_deg(90.0).abs() < 1e-3);
    }

    #[test]
    fn spa_jumps_at_the_cutoff_and_continuous_does_not() {
        let eps = 1e-9;
        let jump = SPA.apparent_elevation_deg(SPA_CUTOFF_DEG + eps)
            - SPA.apparent_elevation_deg(SPA_CUTOFF_DEG - eps);
        assert!(jump > 0.55, "SPA jump {jump}");
        let step = CONT.apparent_elevation_deg(SPA_CUTOFF_DEG + eps)
            - CONT.apparent_elevation_deg(SPA_CUTOFF_DEG - eps);
        assert!(step.abs() < 1e-6, "continuous step {step}");
    }

    #[test]
    fn continuous_is_monotonic_and_finite_all_the_way_down() {
        let mut last = f64::NEG_INFINITY;
        let mut h = -90.0;
        while h <= 90.0 {
            let a = CONT.apparent_elevation_deg(h);
            assert!(a.is_finite());
            assert!(a >= last - 1e-12, "not monotonic at {h}: {a} < {last}");
            last = a;
            h += 0.001;
        }
        assert_eq!(CONT.correction_deg(SPA_CUTOFF_DEG - TAPER_DEG - 0.1), 0.0);
    }

    #[test]
    fn zero_pressure_means_no_refraction() {
        let r = Refraction::Spa {
            pressure_hpa: 0.0,
            temperature_c: 10.0,
        };
        assert_eq!(r.correction_deg(5.0), 0.0);
    }
}
