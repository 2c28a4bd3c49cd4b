//! Fast f32 kernels for the analytic skies' pixel loops.
//!
//! `acos` by Abramowitz & Stegun 4.4.46 (Hastings): `acos x = √(1 − x) · Σ₀⁷ aₖ xᵏ` on [0, 1],
//! absolute error ≤ 2·10⁻⁸ rad, and `acos(−x) = π − acos x`. In f32 the error is f32 rounding
//! (≈ 2·10⁻⁷ rad), several times cheaper than the library call.

/// Hastings' coefficients a₀…a₇.
const A: [f32; 8] = [
    1.570_796_305_0,
    -0.214_598_801_6,
    0.088_978_987_4,
    -0.050_174_304_6,
    0.030_891_881_0,
    -0.017_088_125_6,
    0.006_670_090_1,
    -0.001_262_491_1,
];

/// `acos(x)` for x in [−1, 1] (clamped), radians.
#[inline(always)]
pub fn acos(x: f32) -> f32 {
    let x = x.clamp(-1.0, 1.0);
    let ax = x.abs();
    let p = A[0]
        + ax * (A[1] + ax * (A[2] + ax * (A[3] + ax * (A[4] + ax * (A[5] + ax * (A[6] + ax * A[7]))))));
    let r = (1.0 - ax).sqrt() * p;
    if x < 0.0 { std::f32::consts::PI - r } else { r }
}

#[cfg(test)]
mod tests {
    #[test]
    fn acos_matches_the_library_to_f32_rounding() {
        let mut worst = 0.0f64;
        for k in 0..=200_000 {
            let x = -1.0 + 2.0 * k as f64 / 200_000.0;
            let got = f64::from(super::acos(x as f32));
            worst = worst.max((got - (x as f32 as f64).acos()).abs());
        }
        assert!(worst < 1e-6, "{worst}");
        assert_eq!(super::acos(1.0), 0.0);
        assert!((super::acos(-1.0) - std::f32::consts::PI).abs() < 1e-6);
    }
}
