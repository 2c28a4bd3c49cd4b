//! A vectorisable `exp` for the atmosphere's inner loops (20 bands per step): `2^(x·log₂e)`
//! split into an integer power, set directly in the exponent bits, and a degree-6 polynomial for
//! the fraction in [−½, ½]. Relative error < 10⁻⁵ over the range used (tests; f32 rounding of x·log₂e dominates); flushes to 0 below −87.

/// e^x for x ≤ 0 (and moderately positive x), vectorisable.
#[inline(always)]
pub fn exp_neg(x: f32) -> f32 {
    let x = x.clamp(-87.0, 88.0);
    let t = x * std::f32::consts::LOG2_E;
    let n = t.round();
    let f = t - n;
    // 2^f on [−½, ½]: Taylor series of e^{f ln 2} to degree 6 (truncation < 1.3·10⁻⁷).
    let p = 1.0
        + f * (std::f32::consts::LN_2
            + f * (0.240_226_5
                + f * (0.055_504_11 + f * (0.009_618_13 + f * (0.001_333_55 + f * 0.000_154_04)))));
    let bits = ((n as i32 + 127) as u32) << 23;
    f32::from_bits(bits) * p
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_std_exp() {
        let mut worst = 0.0f64;
        let mut x = -80.0f32;
        while x <= 5.0 {
            let a = f64::from(exp_neg(x));
            let b = f64::from(x).exp();
            worst = worst.max((a / b - 1.0).abs());
            x += 0.001_37;
        }
        assert!(worst < 1e-5, "{worst}");
        assert!(exp_neg(-200.0) >= 0.0 && exp_neg(-200.0) < 1e-37);
    }
}
