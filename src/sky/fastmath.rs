//! Fast f32 kernels for the analytic skies' pixel loops: branch-free and inlined, so that a
//! row loop built from them vectorises (the library's `expf`/`acosf` are calls that stop it).
//!
//! `exp` by Cody–Waite reduction `x = n·ln 2 + r`, |r| ≤ ln 2 / 2, a degree-6 Taylor polynomial
//! for `eʳ` (truncation ≤ 1.3·10⁻⁷ relative) and `2ⁿ` from the exponent bits; inputs are
//! clamped to [−87, 88] (results from 1.6·10⁻³⁸ to 1.65·10³⁸), relative error ≈ 3·10⁻⁷.
//!
//! `acos` by Abramowitz & Stegun 4.4.46 (Hastings): `acos x = √(1 − x) · Σ₀⁷ aₖ xᵏ` on [0, 1],
//! absolute error ≤ 2·10⁻⁸ rad, and `acos(−x) = π − acos x`. In f32 the error is f32 rounding
//! (≈ 2·10⁻⁷ rad), several times cheaper than the library call.

/// Hastings' coefficients a₀…a₇ (published to 10 digits: 1.5707963050, −0.2145988016,
/// 0.0889789874, −0.0501743046, 0.0308918810, −0.0170881256, 0.0066700901, −0.0012624911),
/// rounded to f32 (a₀ is π/2 to f32 precision).
const A: [f32; 8] = [
    std::f32::consts::FRAC_PI_2,
    -0.214_598_8,
    0.088_978_99,
    -0.050_174_303,
    0.030_891_88,
    -0.017_088_126,
    0.006_670_09,
    -0.001_262_491_1,
];

/// `eˣ` for x clamped to [−87, 88].
#[inline(always)]
pub fn exp(x: f32) -> f32 {
    const LOG2E: f32 = std::f32::consts::LOG2_E;
    const LN2_HI: f32 = 0.693_145_75;
    const LN2_LO: f32 = 1.428_606_8e-6;
    // 1.5·2²³: adding and subtracting it rounds to the nearest integer.
    const ROUND: f32 = 12_582_912.0;
    let x = x.clamp(-87.0, 88.0);
    let n = (x * LOG2E + ROUND) - ROUND;
    let r = (x - n * LN2_HI) - n * LN2_LO;
    let p = 1.0
        + r * (1.0
            + r * (0.5
                + r * (1.0 / 6.0 + r * (1.0 / 24.0 + r * (1.0 / 120.0 + r * (1.0 / 720.0))))));
    let scale = f32::from_bits(((n as i32 + 127) as u32) << 23);
    p * scale
}

/// `acos(x)` for x in [−1, 1] (clamped), radians.
#[inline(always)]
pub fn acos(x: f32) -> f32 {
    let x = x.clamp(-1.0, 1.0);
    let ax = x.abs();
    let p = A[0]
        + ax * (A[1]
            + ax * (A[2] + ax * (A[3] + ax * (A[4] + ax * (A[5] + ax * (A[6] + ax * A[7]))))));
    let r = (1.0 - ax).sqrt() * p;
    if x < 0.0 { std::f32::consts::PI - r } else { r }
}

#[cfg(test)]
mod tests {
    #[test]
    fn exp_matches_the_library() {
        let mut worst = 0.0f64;
        for k in 0..=400_000 {
            let x = -87.0 + 175.0 * k as f64 / 400_000.0;
            let got = f64::from(super::exp(x as f32));
            let want = (x as f32 as f64).exp();
            worst = worst.max((got / want - 1.0).abs());
        }
        assert!(worst < 1e-6, "{worst}");
        assert_eq!(super::exp(0.0), 1.0);
        assert!(super::exp(-1000.0) >= 0.0 && super::exp(-1000.0) < 1e-37);
        assert!(super::exp(1000.0).is_finite());
    }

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
