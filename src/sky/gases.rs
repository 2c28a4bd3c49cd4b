//! Absorption by water vapour and oxygen in the visible: Leckner's (1978) band transmittances as
//! tabulated in SPCTRAL2 (Bird & Riordan 1986, NREL TR-215-2436, Table 1 and eqs. 2-8, 2-11),
//! folded into one Beer–Lambert optical depth per 20 nm band of [`super::atmosphere`].
//!
//! The laws are `T_w = exp(−0.2385 a_w w m / (1 + 20.07 a_w w m)^0.45)` (precipitable water `w`
//! in cm) and `T_u = exp(−1.41 a_u m / (1 + 118.3 a_u m)^0.45)` (uniformly mixed gases, O₂ here),
//! `m` the air mass. Between the table's wavelengths the transmittance is linear (as a trapezoid
//! integration of SPCTRAL2's spectrum would take it); a band's value is the mean over its 20 nm.
//! Because the laws saturate, the optical depth of a band is the one that gives the band's mean
//! transmittance at [`super::atmosphere::GAS_REFERENCE_AIR_MASS`]. Knows nothing of the sky.

use super::atmosphere::{BAND_NM, FIRST_BAND_NM, GAS_REFERENCE_AIR_MASS, NL};

/// `(wavelength nm, a_w (cm⁻¹), a_u)` from SPCTRAL2's table, 550–800 nm (zero below 550 nm).
const LECKNER: [(f64, f64, f64); 18] = [
    (550.0, 0.0, 0.0),
    (570.0, 0.0, 0.0),
    (593.0, 0.075, 0.0),
    (610.0, 0.0, 0.0),
    (630.0, 0.0, 0.0),
    (656.0, 0.0, 0.0),
    (667.6, 0.0, 0.0),
    (690.0, 0.016, 0.15),
    (710.0, 0.0125, 0.0),
    (718.0, 1.8, 0.0),
    (724.4, 2.5, 0.0),
    (740.0, 0.061, 0.0),
    (752.5, 0.0008, 0.0),
    (757.5, 0.0001, 0.0),
    (762.5, 1e-5, 4.0),
    (767.5, 1e-5, 0.35),
    (780.0, 0.0006, 0.0),
    (800.0, 0.036, 0.0),
];

/// Water-vapour transmittance of Leckner's law for coefficient `a_w`, `water_cm`, air mass `m`.
pub fn water_transmittance(a_w: f64, water_cm: f64, air_mass: f64) -> f64 {
    let x = a_w * water_cm * air_mass;
    (-0.2385 * x / (1.0 + 20.07 * x).powf(0.45)).exp()
}

/// Mixed-gas (oxygen) transmittance of Leckner's law for coefficient `a_u`, air mass `m`.
pub fn mixed_gas_transmittance(a_u: f64, air_mass: f64) -> f64 {
    let x = a_u * air_mass;
    (-1.41 * x / (1.0 + 118.3 * x).powf(0.45)).exp()
}

/// Mean over `[lo, hi)` nm of a transmittance given at the table's wavelengths, linear between.
fn band_mean(lo: f64, hi: f64, at_node: impl Fn(f64, f64) -> f64) -> f64 {
    let samples = 200;
    let mut sum = 0.0;
    for s in 0..samples {
        let nm = lo + (hi - lo) * (s as f64 + 0.5) / samples as f64;
        let t = if nm <= LECKNER[0].0 || nm >= LECKNER[LECKNER.len() - 1].0 {
            let n = if nm <= LECKNER[0].0 {
                LECKNER[0]
            } else {
                LECKNER[LECKNER.len() - 1]
            };
            at_node(n.1, n.2)
        } else {
            let k = LECKNER.partition_point(|n| n.0 <= nm);
            let (a, b) = (LECKNER[k - 1], LECKNER[k]);
            let f = (nm - a.0) / (b.0 - a.0);
            at_node(a.1, a.2) * (1.0 - f) + at_node(b.1, b.2) * f
        };
        sum += t;
    }
    sum / samples as f64
}

/// Vertical optical depths per band `(water vapour, oxygen)` for `water_cm` of precipitable water.
pub fn band_optical_depths(water_cm: f64) -> ([f64; NL], [f64; NL]) {
    let m = GAS_REFERENCE_AIR_MASS;
    let w = water_cm.max(0.0);
    let mut water = [0.0; NL];
    let mut oxygen = [0.0; NL];
    for k in 0..NL {
        let lo = FIRST_BAND_NM + BAND_NM * k as f64;
        let hi = lo + BAND_NM;
        let tw = band_mean(lo, hi, |a_w, _| water_transmittance(a_w, w, m));
        let tu = band_mean(lo, hi, |_, a_u| mixed_gas_transmittance(a_u, m));
        water[k] = -tw.max(1e-12).ln() / m;
        oxygen[k] = -tu.max(1e-12).ln() / m;
    }
    (water, oxygen)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn absorption_lies_in_the_known_bands_only() {
        let (water, oxygen) = band_optical_depths(1.4);
        for k in 0..NL {
            let lo = FIRST_BAND_NM + BAND_NM * k as f64;
            // Nothing below 560 nm (water) or 660 nm (oxygen's B band ramps up from 667.6 nm).
            if lo + BAND_NM <= 560.0 {
                assert_eq!(water[k], 0.0, "band {lo}");
            }
            if lo + BAND_NM <= 660.0 {
                assert_eq!(oxygen[k], 0.0, "band {lo}");
            }
            assert!(water[k].is_finite() && water[k] >= 0.0);
            assert!(oxygen[k].is_finite() && oxygen[k] >= 0.0);
        }
        // The bands holding 687 nm (B) and 762 nm (A) are oxygen's strongest two.
        let mut order: Vec<usize> = (0..NL).collect();
        order.sort_by(|a, b| oxygen[*b].total_cmp(&oxygen[*a]));
        let mut top = [order[0], order[1]];
        top.sort();
        assert_eq!(top, [15, 19], "{oxygen:?}");
        // The 720 nm water band is the strongest in the visible.
        let strongest = (0..NL)
            .max_by(|a, b| water[*a].total_cmp(&water[*b]))
            .unwrap();
        assert_eq!(FIRST_BAND_NM + BAND_NM * strongest as f64, 720.0);
    }

    #[test]
    fn laws_reduce_to_beer_lambert_when_weak_and_grow_with_water() {
        // Weak absorption: T → exp(−0.2385 a w m) and exp(−1.41 a m).
        let t = water_transmittance(1e-6, 1.0, 1.0);
        assert!(((1.0 - t) / (0.2385e-6) - 1.0).abs() < 1e-4);
        let t = mixed_gas_transmittance(1e-7, 1.0);
        assert!(((1.0 - t) / (1.41e-7) - 1.0).abs() < 1e-4);
        let (dry, _) = band_optical_depths(0.5);
        let (wet, _) = band_optical_depths(4.0);
        assert!(wet[17] > dry[17] && dry[17] > 0.0);
        let (none, _) = band_optical_depths(0.0);
        assert!(none.iter().all(|v| *v == 0.0));
    }
}
