//! The equation of time (SPA appendix A.1): apparent minus mean solar time, in minutes.

use super::nutation::Nutation;

/// The Sun's mean longitude M in degrees for Julian ephemeris millennium `jme` (SPA eq. A.2).
pub fn sun_mean_longitude_deg(jme: f64) -> f64 {
    let m = 280.466_456_7
        + 360_007.698_277_9 * jme
        + 0.030_320_28 * jme.powi(2)
        + jme.powi(3) / 49_931.0
        - jme.powi(4) / 15_300.0
        - jme.powi(5) / 2_000_000.0;
    m.rem_euclid(360.0)
}

/// Equation of time in minutes, in (−20, 20], from the mean longitude, the geocentric right
/// ascension α (degrees) and the nutation (SPA eq. A.1: E = M − 0.0057183° − α + Δψ·cos ε).
pub fn equation_of_time_min(jme: f64, right_ascension_deg: f64, nutation: &Nutation) -> f64 {
    let e_deg = sun_mean_longitude_deg(jme) - 0.005_718_3 - right_ascension_deg
        + nutation.longitude_deg * nutation.true_obliquity_deg.to_radians().cos();
    let minutes = 4.0 * e_deg;
    // Reduce to the principal branch: E is small, the wrap comes only from M and α in 0…360°.
    let wrapped = (minutes + 720.0).rem_euclid(1440.0) - 720.0;
    if wrapped <= -720.0 {
        wrapped + 1440.0
    } else {
        wrapped
    }
}
