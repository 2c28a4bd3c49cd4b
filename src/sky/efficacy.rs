//! Perez luminous efficacy (Perez, Ineichen, Seals, Michalsky & Stewart 1990, "Modeling
//! daylight availability and irradiance components from direct and global irradiance", Solar
//! Energy 44(5):271–289, Table 4): lumens per watt of the global horizontal, direct normal and
//! diffuse horizontal irradiance, from the sky clearness ε, brightness Δ, solar zenith Z and
//! the atmospheric precipitable water W (cm).
//!
//! Per ε bin (the same eight bins as the all-weather sky, [`super::perez::CLEARNESS_BIN_EDGES`]):
//! - global and diffuse: `K = a + b·W + c·cos Z + d·ln Δ`;
//! - direct: `K = max(0, a + b·W + c·exp(5.73·Z − 5) + d·Δ)`, Z in radians.
//!
//! The coefficients are the published table as Radiance's `gendaylit.c` lists it.

use super::perez::clearness_bin;

/// Coefficients `[a, b, c, d]` per ε bin for the global horizontal efficacy.
pub const GLOBAL: [[f64; 4]; 8] = [
    [96.63, -0.47, 11.50, -9.16],
    [107.54, 0.79, 1.79, -1.19],
    [98.73, 0.70, 4.40, -6.95],
    [92.72, 0.56, 8.36, -8.31],
    [86.73, 0.98, 7.10, -10.94],
    [88.34, 1.39, 6.06, -7.60],
    [78.63, 1.47, 4.93, -11.37],
    [99.65, 1.86, -4.46, -3.15],
];

/// Coefficients `[a, b, c, d]` per ε bin for the direct normal efficacy.
pub const DIRECT: [[f64; 4]; 8] = [
    [57.20, -4.55, -2.98, 117.12],
    [98.99, -3.46, -1.21, 12.38],
    [109.83, -4.90, -1.71, -8.81],
    [110.34, -5.84, -1.99, -4.56],
    [106.36, -3.97, -1.75, -6.16],
    [107.19, -1.25, -1.51, -26.73],
    [105.75, 0.77, -1.26, -34.44],
    [101.18, 1.58, -1.10, -8.29],
];

/// Coefficients `[a, b, c, d]` per ε bin for the diffuse horizontal efficacy.
pub const DIFFUSE: [[f64; 4]; 8] = [
    [97.24, -0.46, 12.00, -8.91],
    [107.22, 1.15, 0.59, -3.95],
    [104.97, 2.96, -5.53, -8.77],
    [102.39, 5.59, -13.95, -13.90],
    [100.71, 5.94, -22.75, -23.74],
    [106.42, 3.83, -36.15, -28.83],
    [141.88, 1.90, -53.24, -14.03],
    [152.23, 0.35, -45.27, -7.98],
];

/// Precipitable water when nothing better is known, cm (gendaylit's default).
pub const DEFAULT_PRECIPITABLE_WATER_CM: f64 = 2.0;

/// Precipitable water from the surface dew point, cm: `W = exp(0.07·T_d − 0.075)` (Perez 1990,
/// after Wright, Perez & Michalsky 1989), floored at 0.2 cm.
pub fn precipitable_water_from_dew_point_cm(dew_point_c: f64) -> f64 {
    (0.07 * dew_point_c - 0.075).exp().max(0.2)
}

/// The state the efficacies depend on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EfficacyInputs {
    /// Sky clearness ε (≥ 1).
    pub clearness: f64,
    /// Sky brightness Δ (> 0).
    pub brightness: f64,
    /// Solar zenith angle, radians.
    pub zenith_rad: f64,
    /// Precipitable water, cm.
    pub precipitable_water_cm: f64,
}

impl EfficacyInputs {
    fn bin(&self) -> usize {
        clearness_bin(self.clearness)
    }

    /// Global horizontal luminous efficacy, lm/W.
    pub fn global_lm_per_w(&self) -> f64 {
        let [a, b, c, d] = GLOBAL[self.bin()];
        a + b * self.precipitable_water_cm
            + c * self.zenith_rad.cos()
            + d * self.brightness.max(1e-6).ln()
    }

    /// Diffuse horizontal luminous efficacy, lm/W.
    pub fn diffuse_lm_per_w(&self) -> f64 {
        let [a, b, c, d] = DIFFUSE[self.bin()];
        a + b * self.precipitable_water_cm
            + c * self.zenith_rad.cos()
            + d * self.brightness.max(1e-6).ln()
    }

    /// Direct normal luminous efficacy, lm/W (never negative).
    pub fn direct_lm_per_w(&self) -> f64 {
        let [a, b, c, d] = DIRECT[self.bin()];
        (a + b * self.precipitable_water_cm
            + c * (5.73 * self.zenith_rad - 5.0).exp()
            + d * self.brightness)
            .max(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hand_computed_clear_sky_efficacies() {
        // ε = 5 (bin 7), Δ = 0.15, Z = 30° = 0.523599 rad, W = 2 cm.
        let e = EfficacyInputs {
            clearness: 5.0,
            brightness: 0.15,
            zenith_rad: 30f64.to_radians(),
            precipitable_water_cm: 2.0,
        };
        // Global: 78.63 + 1.47·2 + 4.93·0.866025 − 11.37·ln 0.15 (= −1.897120)
        //       = 78.63 + 2.94 + 4.269505 + 21.570254 = 107.409759
        assert!((e.global_lm_per_w() - 107.409759).abs() < 1e-5);
        // Diffuse: 141.88 + 3.80 − 53.24·0.866025 − 14.03·(−1.897120)
        //        = 141.88 + 3.80 − 46.107191 + 26.616592 = 126.189401
        assert!((e.diffuse_lm_per_w() - 126.189401).abs() < 1e-5);
        // Direct: 105.75 + 1.54 − 1.26·exp(5.73·0.523599 − 5) − 34.44·0.15
        //   exp(3.000222 − 5) = exp(−1.999778) = 0.135365
        //   = 105.75 + 1.54 − 0.170560 − 5.166 = 101.953440
        assert!((e.direct_lm_per_w() - 101.953440).abs() < 1e-4);
    }

    #[test]
    fn efficacies_lie_in_the_daylight_range() {
        for eps in [1.0, 1.1, 1.3, 1.7, 2.2, 3.5, 5.0, 8.0] {
            for z_deg in [0.0, 30.0, 60.0, 80.0] {
                for delta in [0.08, 0.15, 0.3] {
                    let e = EfficacyInputs {
                        clearness: eps,
                        brightness: delta,
                        zenith_rad: f64::to_radians(z_deg),
                        precipitable_water_cm: 2.0,
                    };
                    // Global: the familiar ~100–130 lm/W of daylight. Diffuse: higher for dark,
                    // clear (blue) skies, up to ~180 lm/W at Δ = 0.08 and low sun.
                    let k = e.global_lm_per_w();
                    assert!((95.0..135.0).contains(&k), "{eps} {z_deg} {delta}: {k}");
                    let k = e.diffuse_lm_per_w();
                    assert!((100.0..185.0).contains(&k), "{eps} {z_deg} {delta}: {k}");
                    let k = e.direct_lm_per_w();
                    assert!((0.0..=130.0).contains(&k), "{eps} {z_deg} {delta}: {k}");
                }
            }
        }
    }
}
