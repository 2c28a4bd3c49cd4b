//! Relative optical air mass of Kasten & Young 1989 ("Revised optical air mass tables and
//! approximation formula", Applied Optics 28(22), 4735–4738):
//! `m = 1 / (sin h + 0.50572 · (h + 6.07995°)^−1.6364)`, h the apparent solar elevation in
//! degrees. Within 0.5 % of the exact tables down to the horizon, where it gives m ≈ 38. Below the
//! horizon the formula loses meaning (it falls back towards 0 near its pole at −6.08°), so Velum
//! clamps the elevation to [0°, 90°]: callers with the sun below the horizon have no direct beam.

/// Relative optical air mass for apparent elevation `elevation_deg`, clamped to [0°, 90°].
pub fn kasten_young_1989(elevation_deg: f64) -> f64 {
    let h = if elevation_deg.is_finite() {
        elevation_deg.clamp(0.0, 90.0)
    } else {
        0.0
    };
    1.0 / (h.to_radians().sin() + 0.50572 * (h + 6.07995).powf(-1.6364))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kasten_young_table_values() {
        // Zenith: 1 to 1e-3 (the correction term is 0.50572 · 96.08^−1.6364 ≈ 2.9e-4).
        assert!((kasten_young_1989(90.0) - 0.99971).abs() < 1e-4);
        // Plane-parallel limit sec z away from the horizon (curvature and refraction < 0.5 %).
        for h in [30.0f64, 45.0, 60.0] {
            let sec = 1.0 / h.to_radians().sin();
            assert!((kasten_young_1989(h) / sec - 1.0).abs() < 5e-3, "{h}");
        }
        // Horizon: ≈ 38 (the formula's 37.92 against the tables' 38.09).
        let m0 = kasten_young_1989(0.0);
        assert!((m0 - 38.0).abs() < 0.2, "{m0}");
        // Below the horizon: clamped, finite, monotone.
        assert_eq!(kasten_young_1989(-5.9), m0);
        assert!(kasten_young_1989(f64::NAN).is_finite());
    }
}
